"""Agreement of a baseline with jaxwheel: the gate every timing passes first.

Error of a quantity: |a − b| / max(|b|, 1e-3 · scale), with scale the natural size of
the quantity (W for forces, W·r for torque, r for depths, 1 for angles and η). That is
the plain relative error, except for values under 0.1 % of their scale (a drawbar pull
crossing zero), where it is relative to that floor. NaN must sit in the same lanes.
"""

from __future__ import annotations

import numpy as np

from .common import OUTPUT_FIELDS, STATIC_FIELDS

TOLERANCE = 1e-6
#: Braking lanes against the SciPy reference only: τ has a kink where the shear
#: displacement j(θ) changes sign inside a section (braking slip), which the fixed
#: Gauss–Legendre rule (jaxwheel and the NumPy peer alike) resolves only algebraically;
#: at quad_order = 24 that costs up to ~5e-5 in H and T (RESULTS.md, accuracy table).
BRAKING_TOLERANCE = 1e-4
#: The NumPy peer against jaxwheel (float64, CPU), driving and braking lanes alike: it
#: runs the same rules (the front arc cut at θ_m and at the zero of j) and the same root
#: finders, so the two agree to rounding: measured at most 4.0e-13 (T, braking lanes of
#: ``cases.batch(10_000)``; 1.8e-13 driving), for the Newton and the Illinois solver; with
#: the secant solver (the default) 2.8e-13 (T, kinematic braking) and 2.1e-13 (DP, driving).
NUMPY_TOLERANCE = 1e-12
_FORCES = ("Fz", "H", "R_c", "R_w", "R", "DP")


def _scale(field: str, W: np.ndarray, r: np.ndarray) -> np.ndarray:
    if field in _FORCES:
        return W
    if field == "T":
        return W * r
    if field in ("z", "delta_t", "l_t", "z0"):
        return r
    return np.ones_like(W)


def errors(jw_out, ref: dict, W, r, rows=None, cols=None) -> dict[str, float]:
    """Largest error per field of ``ref`` (arrays (D, S) or (S,)) against jaxwheel's
    Performance ``jw_out`` restricted to design ``rows`` and slip columns ``cols`` (a
    boolean mask over the last axis). Raises on a NaN-pattern mismatch."""
    out = {}
    for field in OUTPUT_FIELDS + STATIC_FIELDS:
        a = np.asarray(getattr(jw_out, field) if field in OUTPUT_FIELDS else getattr(jw_out.static, field))
        if rows is not None:
            a = a[rows]
        b = np.asarray(ref[field], float).reshape(a.shape)
        if cols is not None:
            a, b = a[..., cols], b[..., cols]
        nan_a, nan_b = np.isnan(a), np.isnan(b)
        if not np.array_equal(nan_a, nan_b):
            raise AssertionError(
                f"{field}: NaN in different lanes ({nan_a.sum()} jaxwheel, {nan_b.sum()} reference)"
            )
        Wb = np.broadcast_to(
            np.asarray(W, float).reshape(np.shape(W) + (1,) * (a.ndim - np.ndim(W))), a.shape
        )
        rb = np.broadcast_to(
            np.asarray(r, float).reshape(np.shape(r) + (1,) * (a.ndim - np.ndim(r))), a.shape
        )
        ok = ~nan_a
        if not ok.any():
            out[field] = 0.0
            continue
        floor = 1e-3 * _scale(field, Wb, rb)
        err = np.abs(a - b)[ok] / np.maximum(np.abs(b[ok]), floor[ok])
        out[field] = float(err.max())
    return out


def check(name: str, errs: dict[str, float], tol: float = TOLERANCE) -> float:
    """Raise unless every error is within ``tol``; return the largest."""
    worst = max(errs, key=errs.get)
    if errs[worst] > tol:
        raise AssertionError(
            f"{name} disagrees with jaxwheel: {worst} off by {errs[worst]:.2e} > {tol:g} ({errs})"
        )
    return errs[worst]
