"""Linearised inference at the 3-D fit's result: standard errors and identifiability.

:func:`fit_3d` minimises a weighted sum of squares (module docstring of ``_fit3d.py``):
L = Σ_iq w_q (m_iq − y_iq)² over the measured rows the model solves, with
w_q = 1 / (n_Q · n_q · var_q) (n_Q measured quantities, n_q rows of quantity q, var_q the
data variance of q): the weights make newtons and metres comparable, they are not the
inverse noise variances. The 2-D fit's reading (``_fit.py``, stage 3) is kept for the
noise: σ given per row where the data carry a σ column, otherwise one σ_q per quantity
from the residuals, σ_q² = SSR_q / (m_q − p·m_q/m) (degrees of freedom shared out by
count). With W = diag(w) and Σ = diag(σ²) the linearised covariance of this estimator is
the sandwich Cov = A⁻¹ JᵀWΣWJ A⁻¹, A = JᵀWJ (Seber & Wild 1989, §2.1.4; it equals the
2-D fit's (JᵀΣ⁻¹J)⁻¹ when W ∝ Σ⁻¹). J = ∂m/∂θ in the physical fields θ, exact, by one
reverse-mode VJP per output and row (the solvers' implicit VJPs; no forward mode).

The null-space, conditioning and correlation analysis is the 2-D fit's
(:func:`optimize._identifiability.identifiability`, thresholds of :class:`FitOptions`),
on A. Two notes are the 3-D fit's own: a field at the edge of its :data:`BOUNDS_3D` map,
and a fit stopped short of the least-squares optimum (Adam runs a fixed number of steps):
a Gauss–Newton step from the returned soil that moves a parameter by more than one
standard error says the standard errors describe the curvature there, not an optimum.
"""

from __future__ import annotations

import dataclasses
import math

import jax
import jax.numpy as jnp
import numpy as np

import jaxwheel as jw

from ._data import MODEL_FIELD, WheelData
from ._identifiability import identifiability, scaled_condition

#: A σ_q estimated from residuals is floored at this fraction of the RMS of the data of
#: q (as the 2-D fit does): exact synthetic data give σ_q → 0, not a division by zero.
SIGMA_FLOOR = 1e-10
#: A Gauss–Newton step larger than this many standard errors is reported.
STEP_WARN = 1.0


@dataclasses.dataclass(frozen=True)
class Inference3D:
    """Standard errors and identifiability of a 3-D fit (see the module docstring)."""

    stderr: dict[str, float]
    correlation: np.ndarray
    covariance: np.ndarray
    condition_number: float
    sigma: dict[str, float | None]
    dof: int
    gauss_newton_step: dict[str, float]
    non_identifiable: tuple[str, ...]
    notes: tuple[str, ...]


@jw.jit(static_argnames=("quantities", "options"))
def rows_and_jacobian(soil, wheel, W, slip, beta, quantities, options):
    """Per row: outputs (n, Q), their derivatives w.r.t. every soil field (n, Q, F; F in
    :class:`jaxwheel.Soil` field order) and validity (n,).

    Every field, whatever is fitted: one compile serves every choice of fitted fields,
    and the cost is Q backward passes per row either way.
    """
    fields = tuple(f.name for f in dataclasses.fields(jw.Soil))
    vec = jnp.stack([jnp.asarray(getattr(soil, f), W.dtype) for f in fields])

    def row(w, s, b):
        def f(v):
            sl = jw.Soil(**{name: v[k] for k, name in enumerate(fields)})
            load = jw.Load(w)
            st = jw.solve_static(sl, wheel, load, options)
            p = jw.solve_dynamic(sl, wheel, load, st, s, options, slip_angle=b)
            return jnp.stack([getattr(p, MODEL_FIELD[q]) for q in quantities]), p.valid

        y, vjp, ok = jax.vjp(f, vec, has_aux=True)
        (J,) = jax.vmap(vjp)(jnp.eye(len(quantities), dtype=y.dtype))
        return y, J, ok

    return jax.vmap(row)(W, slip, beta)


def _noise(data: WheelData, quantities, res, used, p):
    """σ per residual (given, or σ_q from the residuals) and σ_q per quantity (None where
    given per row); ``nan`` where m ≤ p leaves no degrees of freedom."""
    m = int(used.sum())
    sig = np.full(res.shape, np.nan)
    sigma_q: dict[str, float | None] = {}
    for j, q in enumerate(quantities):
        sel = used[:, j]
        if not sel.any():
            continue
        given = data.sigma.get(q)
        if given is not None and np.all(np.isfinite(given[sel])):
            sig[sel, j] = given[sel]
            sigma_q[q] = None
            continue
        m_q = int(sel.sum())
        dof_q = m_q - p * m_q / m
        floor = SIGMA_FLOOR * float(np.sqrt(np.mean(data.values[q][sel] ** 2)))
        s = math.sqrt(float(np.sum(res[sel, j] ** 2)) / dof_q) if dof_q > 0 else math.nan
        sig[sel, j] = sigma_q[q] = max(s, floor) if math.isfinite(s) else math.nan
    return sig, sigma_q


def _edge_notes(names, values, starts, bounds) -> list[str]:
    """Fields at the edge of their map (the 2-D fit's test: 1e-4 of the interval, or a
    log field driven below 1e-6 of its start)."""
    notes = []
    for name, v, v0 in zip(names, values, starts, strict=True):
        kind = bounds[name]
        if kind[0] == "log":
            edge = v / v0 < 1e-6
        else:
            t = (v - kind[1]) / (kind[2] - kind[1])
            edge = min(t, 1.0 - t) < 1e-4
        if edge:
            notes.append(
                f"{name} ran to the edge of its range ({v:.4g}): the data push it against a bound "
                "of the parametrisation; its linearised stderr is not reliable there"
            )
    return notes


def _gauss_newton_step(names, Jw, rw, stderr) -> tuple[dict[str, float], list[str]]:
    """The minimum-norm Gauss–Newton step from the result, per parameter in standard
    errors (columns scaled to unit norm, so the null directions of J do not move it)."""
    d = np.linalg.norm(Jw, axis=0)
    d = np.where(d > 0, d, 1.0)
    step = np.linalg.lstsq(Jw / d, -rw, rcond=1e-10)[0] / d
    with np.errstate(invalid="ignore", divide="ignore"):
        z = np.abs(step) / np.asarray([stderr[n] for n in names])
    out = {n: float(z[k]) for k, n in enumerate(names)}
    far = [f"{n} by {z[k]:.3g}" for k, n in enumerate(names) if np.isfinite(z[k]) and z[k] > STEP_WARN]
    notes = []
    if far:
        notes.append(
            "the fit stopped short of the least-squares optimum: a Gauss–Newton step from it "
            f"moves {', '.join(far)} standard errors (more steps would move them; the "
            "standard errors describe the curvature at this soil)"
        )
    return out, notes


def infer_3d(data, wheel, soil, start, names, options, quantities, bounds, opts) -> Inference3D:
    """Standard errors, correlations and identifiability notes at ``soil`` (module docstring).

    ``start`` is the starting soil (the scale of the zero-column test), ``opts`` the
    :class:`FitOptions` thresholds, ``bounds`` the :data:`BOUNDS_3D` maps.
    """
    dtype = jnp.result_type(float)
    beta = np.zeros_like(data.slip) if data.slip_angle is None else data.slip_angle
    y_m, J, ok = rows_and_jacobian(
        soil, wheel, *(jnp.asarray(x, dtype) for x in (data.load_N, data.slip, beta)),
        tuple(quantities), options,
    )  # fmt: skip
    fields = [f.name for f in dataclasses.fields(jw.Soil)]
    J = np.asarray(J, np.float64)[:, :, [fields.index(n) for n in names]]
    y_m, ok = np.asarray(y_m, np.float64), np.asarray(ok)
    y = np.stack([data.values.get(q, np.full(data.n_rows, np.nan)) for q in quantities], axis=1)
    used = np.isfinite(y) & ok[:, None] & np.isfinite(y_m) & np.all(np.isfinite(J), axis=2)
    res = np.where(used, y_m - np.where(used, y, 0.0), 0.0)
    p = len(names)
    sig, sigma_q = _noise(data, quantities, res, used, p)
    with np.errstate(invalid="ignore"):
        var = np.array([np.var(y[np.isfinite(y[:, j]), j]) if np.isfinite(y[:, j]).sum() > 1 else 1.0
                        for j in range(len(quantities))])  # fmt: skip
    var = np.where(np.isfinite(var) & (var > 0), var, 1.0)  # the fit's own scale (_fit3d._arrays)
    n_q = used.sum(axis=0)
    w = 1.0 / (np.maximum((n_q > 0).sum(), 1) * np.maximum(n_q, 1) * var)
    iq = np.nonzero(used)
    wi = w[iq[1]]
    Jw = np.sqrt(wi)[:, None] * J[iq]
    values = np.asarray([float(np.asarray(getattr(soil, n))) for n in names])
    base = np.asarray([float(np.asarray(getattr(start, n))) for n in names])
    stderr, corr, cov, flagged, notes = identifiability(
        names, Jw, values, base, opts, fields=names, meat=wi * sig[iq] ** 2
    )
    stderr_d = {n: float(stderr[k]) for k, n in enumerate(names)}
    step, step_notes = _gauss_newton_step(names, Jw, np.sqrt(wi) * res[iq], stderr_d)
    m = int(used.sum())
    if m <= p:
        notes.append(f"{m} measurements for {p} parameters: σ cannot be estimated, no standard errors")
    notes += _edge_notes(names, values, base, bounds) + step_notes
    return Inference3D(
        stderr=stderr_d,
        correlation=corr,
        covariance=cov,
        condition_number=scaled_condition(Jw) if m else math.inf,
        sigma=sigma_q,
        dof=m - p,
        gauss_newton_step=step,
        non_identifiable=flagged,
        notes=tuple(notes),
    )
