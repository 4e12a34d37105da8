"""Eager (outside-jit) validation of concrete inputs.

Two tiers (see docs/model.md, "Validity"): concrete, non-physical input raises a
``ValueError`` naming the field, its value and the valid range; traced input is not
checked here (it cannot be) and is reported through the result's validity flags.
"""

from __future__ import annotations

import math
from typing import Any

import jax
import numpy as np


def is_concrete(x: Any) -> bool:
    """True when ``x`` is a concrete number or array (not a tracer, not a placeholder)."""
    if isinstance(x, jax.core.Tracer):
        return False
    if isinstance(x, (bool, int, float, np.number, np.ndarray, jax.Array)):
        return True
    return False


def all_concrete(*xs: Any) -> bool:
    return all(is_concrete(x) for x in xs)


def as_numpy(x: Any) -> np.ndarray:
    return np.asarray(x, dtype=np.float64)


def _fmt(values: np.ndarray) -> str:
    flat = values.ravel()
    if flat.size == 1:
        return repr(float(flat[0]))
    return np.array2string(flat[:6], precision=6) + (" ..." if flat.size > 6 else "")


def check_range(
    owner: str,
    name: str,
    value: Any,
    *,
    lo: float = -math.inf,
    hi: float = math.inf,
    lo_open: bool = False,
    hi_open: bool = False,
    unit: str = "",
) -> None:
    """Raise ``ValueError`` unless every element of ``value`` is finite and in range.

    The message names ``owner.name`` (``name`` alone when ``owner`` is empty), the
    offending value(s) and the valid range. Traced values are skipped (they are flagged
    inside the model instead).
    """
    if not is_concrete(value):
        return
    v = as_numpy(value)
    bad = ~np.isfinite(v)
    if np.isfinite(lo):
        bad |= (v <= lo) if lo_open else (v < lo)
    if np.isfinite(hi):
        bad |= (v >= hi) if hi_open else (v > hi)
    if np.any(bad):
        raise ValueError(
            f"{owner + '.' if owner else ''}{name} = {_fmt(v[bad])}{' ' + unit if unit else ''} "
            f"is outside the valid range {format_range(lo, hi, lo_open, hi_open, unit)} (finite values only)"
        )


def format_range(lo: float, hi: float, lo_open: bool = False, hi_open: bool = False, unit: str = "") -> str:
    """Interval notation, e.g. ``(0, 1.5708) rad`` or ``[0, inf) Pa`` (an infinite end is open)."""
    left = "(" if (lo_open or not np.isfinite(lo)) else "["
    right = ")" if (hi_open or not np.isfinite(hi)) else "]"
    lo_s = "-inf" if not np.isfinite(lo) else f"{lo:g}"
    hi_s = "inf" if not np.isfinite(hi) else f"{hi:g}"
    return f"{left}{lo_s}, {hi_s}{right}" + (f" {unit}" if unit else "")
