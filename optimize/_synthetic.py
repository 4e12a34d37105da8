"""Synthetic single-wheel test data from known soil parameters (for tests and demos).

Given a true soil, a wheel, loads and slips, the model (:func:`jaxwheel.performance`)
gives drawbar pull, torque and sinkage at every (load, slip) pair; seeded Gaussian
noise is added and, if asked, written with its σ in the CSV format of
:mod:`optimize._data`. The fit then has a known answer to recover.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence

import numpy as np
from numpy.typing import ArrayLike

import jaxwheel as jw

from ._data import MODEL_FIELD, QUANTITIES, WheelData, write_csv


def synthetic_data(
    soil: jw.Soil,
    wheel: jw.Wheel,
    loads: ArrayLike,
    slips: ArrayLike,
    *,
    quantities: Sequence[str] = QUANTITIES,
    noise: Mapping[str, float] | None = None,
    rel_noise: float | Mapping[str, float] | None = None,
    seed: int = 0,
    options: jw.ModelOptions = jw.ModelOptions(),  # noqa: B008 (frozen, hashable)
    with_sigma: bool = True,
    path: str | os.PathLike | None = None,
) -> WheelData:
    """Model predictions at every load × slip, with optional seeded Gaussian noise.

    Args:
        soil: the true soil (SI, radians).
        wheel: the test wheel.
        loads: vertical loads W [N] (a number or a 1-D array).
        slips: slips s ∈ [−1, 1] (1-D). The rows are every load with every slip,
            load-major.
        quantities: which of ``drawbar_N``, ``torque_Nm``, ``sinkage_m`` to produce.
        noise: absolute noise σ per quantity [SI] (e.g. ``{"drawbar_N": 0.5}``).
        rel_noise: noise σ as a fraction of the quantity's RMS value over the data set
            (one number for all quantities, or per quantity). Adds to nothing given in
            ``noise`` for the same quantity (give one or the other).
        seed: seed of ``numpy.random.default_rng``.
        options: model readings (torque, braking).
        with_sigma: store σ with the data (the CSV gets ``sigma_*`` columns) for every
            noisy quantity; ``False`` leaves σ unknown to the fit.
        path: if given, also write the data there as CSV.

    Returns:
        The :class:`WheelData` (source ``"<synthetic>"`` or ``path``).

    Raises:
        ValueError: a quantity name that is not known, noise for a quantity given twice
            or < 0, or a (load, slip) where the model has no valid solution (the
            message names them and the reasons).

    >>> import jaxwheel as jw
    >>> d = synthetic_data(jw.paper_soil(), jw.Wheel.rigid_wheel(0.2, 0.1), 50.0, [0.0, 0.5],
    ...                    quantities=("drawbar_N",), rel_noise=0.02, seed=1)
    >>> d.n_rows, sorted(d.sigma)
    (2, ['drawbar_N'])
    """
    quantities = _checked_quantities(quantities)
    W, s = _design_rows(loads, slips)
    clean = _clean_values(soil, wheel, W, s, quantities, options)
    sigma = _noise_sigmas(clean, quantities, noise, rel_noise)
    rng = np.random.default_rng(seed)
    values, sig_rows = {}, {}
    for q in quantities:  # fixed order: the same seed gives the same draws
        e = rng.standard_normal(W.size)
        values[q] = clean[q] + sigma.get(q, 0.0) * e
        if with_sigma and sigma.get(q, 0.0) > 0:
            sig_rows[q] = np.full(W.size, sigma[q])
    data = WheelData.from_arrays(
        s,
        W,
        **values,
        **{f"sigma_{q}": v for q, v in sig_rows.items()},
        source="<synthetic>" if path is None else os.fspath(path),
    )
    if path is not None:
        write_csv(data, path, comments=_provenance(soil, wheel, seed, options))
    return data


def _checked_quantities(quantities: Sequence[str]) -> tuple[str, ...]:
    quantities = tuple(quantities)
    bad = [q for q in quantities if q not in QUANTITIES]
    if bad or not quantities:
        raise ValueError(f"quantities = {list(quantities)!r}: unknown {bad}; valid: {list(QUANTITIES)}")
    return quantities


def _design_rows(loads: ArrayLike, slips: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Every load with every slip, load-major: (W, s) per row."""
    loads = np.atleast_1d(np.asarray(loads, np.float64))
    slips = np.atleast_1d(np.asarray(slips, np.float64))
    if loads.ndim != 1 or slips.ndim != 1:
        raise ValueError("synthetic_data: loads and slips must be numbers or 1-D arrays")
    return np.repeat(loads, slips.size), np.tile(slips, loads.size)


def _clean_values(soil, wheel, W, s, quantities, options) -> dict[str, np.ndarray]:
    """The model's noise-free value of each quantity per row; every row must be valid."""
    perf = jw.performance(soil, wheel, jw.Load(W=W), s, options)
    valid = np.asarray(perf.validity.valid)
    if not np.all(valid):
        i = int(np.argmax(~valid))
        one = jw.performance(soil, wheel, jw.Load(W=float(W[i])), float(s[i]), options)
        raise ValueError(
            f"synthetic_data: the model has no valid result at load {W[i]!r} N, slip {s[i]!r} "
            f"({int((~valid).sum())} of {valid.size} points): {'; '.join(one.validity.reasons())}"
        )
    return {q: np.asarray(getattr(perf, MODEL_FIELD[q]), np.float64) for q in quantities}


def _noise_sigmas(clean, quantities, noise, rel_noise) -> dict[str, float]:
    """σ per quantity from absolute ``noise`` or ``rel_noise`` × the quantity's RMS."""
    sigma: dict[str, float] = {}
    for q, v in (noise or {}).items():
        if q not in quantities:
            raise ValueError(f"noise given for {q!r}, which is not among quantities {list(quantities)}")
        sigma[q] = float(v)
    if rel_noise is not None:
        rel = rel_noise if isinstance(rel_noise, Mapping) else {q: rel_noise for q in quantities}
        for q, f in rel.items():
            if q in sigma:
                raise ValueError(f"noise for {q!r} given both as noise and as rel_noise")
            if q not in quantities:
                raise ValueError(
                    f"rel_noise given for {q!r}, which is not among quantities {list(quantities)}"
                )
            sigma[q] = float(f) * float(np.sqrt(np.mean(clean[q] ** 2)))
    for q, v in sigma.items():
        if not (np.isfinite(v) and v >= 0):
            raise ValueError(f"noise σ for {q!r} = {v!r} is outside the valid range [0, inf)")
    return sigma


def _provenance(soil, wheel, seed, options) -> list[str]:
    """The CSV comment lines saying how the data were made."""
    return [
        "synthetic single-wheel data (optimize.synthetic_data), seed " + str(seed),
        "true soil: "
        + ", ".join(
            f"{k}={float(np.asarray(getattr(soil, k)))!r}"
            for k in ("k_c", "k_phi", "n", "c", "phi", "k", "lam", "a_0", "a_1")
        ),
        f"wheel: D={float(np.asarray(wheel.D))!r} b={float(np.asarray(wheel.b))!r} "
        + ("rigid" if wheel.rigid else f"P_w={float(np.asarray(wheel.P_w))!r}"),
        f"options: torque={options.torque} braking={options.braking}",
    ]
