"""Linearised inference at a fit's optimum: covariance and what the data cannot tell apart.

Cov(θ) = (J_θᵀ W J_θ)⁻¹ with J_θ the Jacobian with respect to the physical parameters
(Gauss–Newton; linearised, so the standard errors are first-order). A fit whose weights
W are not the inverse noise variances Σ⁻¹ (the 3-D fit weighs each quantity by its data
variance) passes ``meat`` = diag(WΣ) and gets the sandwich
Cov(θ) = A⁻¹ (J_θᵀ W Σ W J_θ) A⁻¹, A = J_θᵀ W J_θ, which is the same formula when
W = Σ⁻¹ (Seber & Wild 1989, "Nonlinear regression", §2.1.4). Directions the data
do not determine (JᵀWJ singular or ill-conditioned after scaling to unit diagonal; a
parameter with no effect; |correlation| above ``corr_warn``) are named in plain words;
parameters on a null direction get an infinite standard error, never a made-up number.

Reference: Bates & Watts (1988) "Nonlinear regression analysis", ch. 2.
"""

from __future__ import annotations

import numpy as np

from ._param_maps import PARAM_NAMES


class IdentifiabilityWarning(UserWarning):
    """The data cannot tell some fitted parameters apart (see ``FitResult.warnings``)."""


def _dead_columns(names, d, base_cols):
    """Parameters that move no prediction: a (numerically) zero column of J.

    Relative test: d_j times the parameter's scale (its starting value; 1 where that is
    0) against the largest such term.
    """
    scale = np.where(base_cols != 0, np.abs(base_cols), 1.0)
    mag = d * scale
    dead = mag <= 1e-12 * max(float(np.max(mag)), 1e-300)
    notes = [
        f"{names[j]} has no effect on the data (its derivative is zero at every measured point)"
        for j in np.flatnonzero(dead)
    ]
    return dead, notes


def _scaled_inverse(names, A, d, live, opts, infinite, flagged, notes):
    """Pseudo-inverse of JᵀWJ on the live parameters from the eigen-decomposition of JᵀWJ
    scaled to unit diagonal; null and weak directions named (``infinite``, ``flagged``,
    ``notes`` are updated)."""
    dl = d[live]
    C = A[np.ix_(live, live)] / np.outer(dl, dl)
    lam, V = np.linalg.eigh(C)
    null = lam <= opts.null_tol * max(float(lam[-1]), 1e-300)
    weak = (lam <= opts.cond_warn * max(float(lam[-1]), 1e-300)) & ~null
    inv = np.where(null, 0.0, 1.0 / np.where(null, 1.0, lam))
    for k in np.flatnonzero(null):
        involved = [names[live[j]] for j in np.flatnonzero(np.abs(V[:, k]) > 0.1)]
        notes.append(
            f"the data cannot tell {', '.join(involved)} apart: JᵀWJ is singular "
            f"(scaled eigenvalue {lam[k]:.1e}); their standard errors are infinite"
        )
        flagged.update(involved)
        for j in np.flatnonzero(np.abs(V[:, k]) > 0.1):
            infinite[live[j]] = True
    for k in np.flatnonzero(weak):
        involved = [names[live[j]] for j in np.flatnonzero(np.abs(V[:, k]) > 0.3)]
        notes.append(
            f"the data barely determine the combination of {', '.join(involved)} "
            f"(JᵀWJ ill-conditioned: scaled eigenvalue {lam[k]:.1e} of {lam[-1]:.2g})"
        )
        flagged.update(involved)
    return (V * inv) @ V.T / np.outer(dl, dl)


def _stderr_and_correlation(cov, infinite):
    cov[infinite, :] = np.nan
    cov[:, infinite] = np.nan
    var = np.diag(cov).copy()
    stderr = np.where(infinite, np.inf, np.sqrt(np.maximum(var, 0.0)))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(stderr, stderr)
    corr[infinite, :] = np.nan
    corr[:, infinite] = np.nan
    np.fill_diagonal(corr, np.where(infinite, np.nan, 1.0))
    return stderr, corr


def _value_notes(names, stderr, corr, values, opts, flagged, notes):
    """Parameters undetermined at this noise level, and strongly correlated pairs."""
    p = len(names)
    for j in range(p):
        v = abs(float(values[j]))
        if np.isfinite(stderr[j]) and v > 0 and stderr[j] > v and names[j] not in flagged:
            notes.append(
                f"{names[j]} is undetermined at this noise level "
                f"(stderr {stderr[j]:.3g} exceeds |value| {v:.3g})"
            )
            flagged.add(names[j])
    for i in range(p):
        for j in range(i + 1, p):
            if np.isfinite(corr[i, j]) and abs(corr[i, j]) > opts.corr_warn:
                notes.append(
                    f"{names[i]} and {names[j]} are strongly correlated in these data "
                    f"(correlation {corr[i, j]:+.4f}): their values trade off along a valley"
                )


def scaled_condition(Jp) -> float:
    """Condition number λ_max/λ_min of JᵀWJ scaled to unit diagonal (the correlation-form
    curvature, free of the parameters' units); ``inf`` when a column of J is zero or the
    scaled matrix is singular. ``Jp`` is W^½ J_θ (m, p)."""
    A = Jp.T @ Jp
    d = np.sqrt(np.diag(A))
    if not np.all(d > 0):
        return float("inf")
    lam = np.linalg.eigvalsh(A / np.outer(d, d))
    return float(lam[-1] / lam[0]) if lam[0] > 0 else float("inf")


def identifiability(names, Jp, vec, base, opts, *, fields=PARAM_NAMES, meat=None):
    """Covariance from JᵀWJ (physical params), with a null-space and correlation analysis.

    Args:
        names: the fitted parameters (columns of ``Jp``).
        Jp: W^½ J_θ, the weighted residuals' Jacobian (m, p).
        vec, base: values at the optimum and at the start, indexed as ``fields``.
        opts: ``null_tol``, ``cond_warn``, ``corr_warn`` (:class:`FitOptions`).
        fields: the names of the entries of ``vec`` and ``base`` (default the 2-D soil
            vector :data:`PARAM_NAMES`).
        meat: per-residual w_i σ_i² (m,) for the sandwich covariance; ``None`` when the
            weights are the inverse noise variances (w_i σ_i² = 1).

    Returns (stderr, correlation, covariance, flagged names, notes).
    """
    p = len(names)
    A = Jp.T @ Jp
    d = np.sqrt(np.diag(A))
    cols = [list(fields).index(n) for n in names]
    dead, notes = _dead_columns(names, d, base[cols])
    flagged: set[str] = {names[j] for j in np.flatnonzero(dead)}
    infinite = dead.copy()
    live = np.flatnonzero(~dead)
    cov = np.full((p, p), np.nan)
    if live.size:
        inv = _scaled_inverse(names, A, d, live, opts, infinite, flagged, notes)
        if meat is not None:  # the sandwich A⁻¹ B A⁻¹, B = (J W^½)ᵀ diag(wσ²) (W^½ J)
            Jl = Jp[:, live]
            inv = inv @ ((Jl * meat[:, None]).T @ Jl) @ inv
        cov[np.ix_(live, live)] = inv
    stderr, corr = _stderr_and_correlation(cov, infinite)
    _value_notes(names, stderr, corr, vec[cols], opts, flagged, notes)
    cov[infinite, infinite] = np.inf
    return stderr, corr, cov, tuple(n for n in names if n in flagged), notes
