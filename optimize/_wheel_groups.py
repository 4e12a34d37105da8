"""Data of several wheels: rows grouped by wheel (:func:`split_by_wheel`), data sets joined.

A CSV with the wheel columns ``D_m``, ``b_m``, ``pressure_Pa`` (:func:`optimize.read_csv`)
holds the runs of several wheels; :func:`optimize.fit_soil` takes one data set per
wheel. Two rigid widths are what separates k_c from k_φ (Bekker's plate method: the
model of a rigid wheel sees them only through k_c/b + k_φ).
"""

from __future__ import annotations

import numpy as np

import jaxwheel as jw

from ._data import QUANTITIES, WheelData


def split_by_wheel(data: WheelData, wheel: jw.Wheel) -> tuple[list[WheelData], list[jw.Wheel]]:
    """The data sets of each wheel and the wheels, in order of first appearance.

    A row's wheel is ``wheel`` with the row's ``D``, ``b`` and ``P_w`` where
    ``data.wheels`` gives them (NaN or absent: ``wheel``'s); a row with a pressure is a
    flexible wheel of that pressure. Data without wheel columns is one group.

    >>> import jaxwheel as jw
    >>> d = WheelData.from_arrays([0.1, 0.2, 0.3], 40.0, drawbar_N=[1.0, 2.0, 3.0])
    >>> import dataclasses
    >>> d = dataclasses.replace(d, wheels={"b": np.array([0.05, 0.1, 0.05])})
    >>> sets, wheels = split_by_wheel(d, jw.Wheel.rigid_wheel(0.2, 0.1))
    >>> [s.n_rows for s in sets], [float(w.b) for w in wheels]
    ([2, 1], [0.05, 0.1])
    """
    if not data.wheels:
        return [data], [wheel]
    n = data.n_rows
    cols = {f: np.asarray(data.wheels.get(f, np.full(n, np.nan)), float) for f in ("D", "b", "P_w")}
    keys = []
    for i in range(n):
        keys.append(tuple(None if np.isnan(cols[f][i]) else float(cols[f][i]) for f in ("D", "b", "P_w")))
    sets, wheels = [], []
    for key in dict.fromkeys(keys):
        D, b, P_w = key
        w = wheel.replace(**{k: v for k, v in (("D", D), ("b", b)) if v is not None})
        if P_w is not None:
            w = jw.Wheel(D=w.D, b=w.b, P_w=P_w, h=w.h, k_e=w.k_e, grouser_height=w.grouser_height,
                         grouser_count=w.grouser_count)  # fmt: skip
        sub = data.select(np.array([k == key for k in keys]))
        sets.append(sub)
        wheels.append(w)
    return sets, wheels


def as_list(x, kind):
    """``x`` as a non-empty list of ``kind`` (one ``kind`` becomes a list of one)."""
    if isinstance(x, kind):
        return [x]
    x = list(x)
    if not x or not all(isinstance(e, kind) for e in x):
        raise TypeError(f"expected a {kind.__name__} or a non-empty sequence of them")
    return x


def concat_data(datas: list[WheelData]) -> WheelData:
    """The rows of several data sets, in order (σ given in all or in none per quantity)."""
    if len(datas) == 1:
        return datas[0]
    quantities = [q for q in QUANTITIES if any(q in d.values for d in datas)]
    n = [d.n_rows for d in datas]

    def cat(get):
        return np.concatenate([get(d, k) for d, k in zip(datas, n, strict=True)])

    values = {q: cat(lambda d, k, q=q: d.values.get(q, np.full(k, np.nan))) for q in quantities}
    sigma = {}
    for q in quantities:
        has = [q in d.sigma for d in datas if q in d.values]
        if any(has) and not all(has):
            raise ValueError(
                f"sigma_{q} is given in some data sets but not in others: give it in all or none"
            )
        if all(has) and has:
            sigma[q] = cat(lambda d, k, q=q: d.sigma.get(q, np.full(k, np.nan)))
    return WheelData(
        slip=cat(lambda d, k: d.slip),
        load_N=cat(lambda d, k: d.load_N),
        values=values,
        sigma=sigma,
        source="+".join(d.source for d in datas),
    )
