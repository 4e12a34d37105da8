"""One declarative table of parameter ranges: the eager ``ValueError`` and the traced flag.

Each :class:`ParameterRange` names a quantity (a field, or a combination such as
k_c/b + k_φ), its unit, its valid interval and which objects it needs. The same row
drives both tiers of validation (docs/model.md, "Validity"):

* :func:`check_eager` raises ``ValueError`` naming the quantity, the offending value and
  the interval, for concrete input (outside jit; :func:`check_range` is the single
  check it makes, usable on any named value);
* :func:`in_range` returns the traced boolean that ``Validity.params_in_range`` carries
  (inside jit/vmap/grad nothing can raise).

Why each range: φ ∈ (0, π/2) keeps tan φ finite (eq 10); n ∈ (0, 3) keeps the factor
3 − n of eq 2 and of Bekker's rigid sinkage positive; λ ∈ [0, 1] (eq 7); a_0 ± |a_1| in
[0, 1] keeps θ_m = (a_0 + a_1 s) θ_f inside [0, θ_f] for every s ∈ [−1, 1] (eq 8);
k_c/b + k_φ > 0 keeps σ_m positive (eq 5); a flexible wheel's flat patch can be much
shorter than b, so it needs k_c ≥ 0 (eq 4) and k_c/max(D, b) + k_φ > 0 (eq 2, l_t ≤ D).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

from .._model.bekker import bekker_modulus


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


INF = math.inf


@dataclasses.dataclass(frozen=True)
class ParameterRange:
    """A quantity of the inputs and its valid interval.

    Attributes:
        owner: the class named in messages (``Soil``, ``Wheel``, ``Load``).
        name: the quantity as messages name it (a field, or an expression).
        value: ``value(xp, soil, wheel, load) -> array``; ``xp`` is numpy or jax.numpy.
            Objects a row does not need are passed as ``None``.
        lo, hi, lo_open, hi_open: the interval.
        unit: unit of the quantity, for messages.
        needs: which of ``soil``, ``wheel``, ``load`` the value reads.
        flexible_only: the range applies to flexible wheels only.
        grousers: the range applies to wheels with grousers only (True), without them
            only (False), or to every wheel (None); ``Wheel.grouser_count`` is static.
        message: for a row whose plain "value outside range" text would mislead, builds
            the eager error text from the views and the mask of bad elements.
    """

    owner: str
    name: str
    value: Callable[..., Any]
    lo: float = -INF
    hi: float = INF
    lo_open: bool = False
    hi_open: bool = False
    unit: str = ""
    needs: tuple[str, ...] = ("soil",)
    flexible_only: bool = False
    grousers: bool | None = None
    message: Callable[..., str] | None = None


def _field(owner: str, name: str, **kw) -> ParameterRange:
    obj = owner.lower()
    return ParameterRange(
        owner,
        name,
        lambda xp, s, w, l: getattr({"soil": s, "wheel": w, "load": l}[obj], name),
        needs=(obj,),
        **kw,
    )


#: Every range the inputs must satisfy (the order is the order of the checks).
PARAMETER_RANGES: tuple[ParameterRange, ...] = (
    _field("Soil", "c", lo=0.0, unit="Pa"),
    _field("Soil", "phi", lo=0.0, hi=math.pi / 2, lo_open=True, hi_open=True, unit="rad"),
    _field("Soil", "k_c", unit="N/m^(n+1)"),
    _field("Soil", "k_phi", unit="N/m^(n+2)"),
    # k_c/b + k_φ > 0 for some width b > 0 needs k_c > 0 or k_φ > 0.
    ParameterRange(
        "Soil",
        "max(k_c, k_phi)",
        lambda xp, s, w, l: xp.maximum(s.k_c, s.k_phi),
        lo=0.0,
        lo_open=True,
        message=lambda s, w, l, bad: _both_moduli_message(s, w, l, bad),
    ),
    _field("Soil", "n", lo=0.0, hi=3.0, lo_open=True, hi_open=True),
    _field("Soil", "k", lo=0.0, lo_open=True, unit="m"),
    _field("Soil", "lam", lo=0.0, hi=1.0),
    _field("Soil", "a_0", lo=0.0, hi=1.0),
    _field("Soil", "a_1", lo=-1.0, hi=1.0),
    ParameterRange("Soil", "a_0 + |a_1|", lambda xp, s, w, l: xp.abs(s.a_1) + s.a_0, hi=1.0),
    ParameterRange("Soil", "a_0 - |a_1|", lambda xp, s, w, l: s.a_0 - xp.abs(s.a_1), lo=0.0),
    # 3-D model (docs/model.md, "The 3-D wheel"): n(s) = n + n_1 (√(s² + ε²) − ε) lies
    # between n and n + n_1 for |s| ≤ 1, so both ends must keep n in (0, 3).
    _field("Soil", "n_1"),
    ParameterRange(
        "Soil", "n + n_1", lambda xp, s, w, l: s.n + s.n_1, lo=0.0, hi=3.0, lo_open=True, hi_open=True
    ),
    _field("Soil", "gamma", lo=0.0, unit="N/m^3"),
    _field("Soil", "mu_surf", lo=0.0),
    _field("Wheel", "D", lo=0.0, lo_open=True, unit="m"),
    _field("Wheel", "b", lo=0.0, lo_open=True, unit="m"),
    _field("Wheel", "P_w", lo=0.0, lo_open=True, unit="Pa", flexible_only=True),
    _field("Wheel", "h", lo=0.0, lo_open=True, unit="m"),
    # A deformable section deeper than the radius is no wheel (eq 16, bottoming at δ_t = h).
    ParameterRange(
        "Wheel",
        "h/r (deformable height over radius)",
        lambda xp, s, w, l: w.h / (w.D / 2),
        lo=0.0,
        hi=1.0,
        needs=("wheel",),
        flexible_only=True,
    ),
    _field("Wheel", "k_e", lo=0.0),
    # Grousers (docs/model.md, "Grousers"): a height in (0, r) when the wheel has them
    # (r_s = r + h_g; a grouser as tall as the rim radius is not a tread), none without.
    ParameterRange(
        "Wheel",
        "grouser_height/r",
        lambda xp, s, w, l: w.grouser_height / (w.D / 2),
        lo=0.0,
        hi=1.0,
        lo_open=True,
        hi_open=True,
        needs=("wheel",),
        grousers=True,
        message=lambda s, w, l, bad: _grouser_height_message(w, bad),
    ),
    ParameterRange(
        "Wheel",
        "grouser_height (no grousers)",
        lambda xp, s, w, l: w.grouser_height,
        lo=0.0,
        hi=0.0,
        unit="m",
        needs=("wheel",),
        grousers=False,
        message=lambda s, w, l, bad: (
            f"Wheel.grouser_height = {_fmt(np.broadcast_to(w.grouser_height, bad.shape)[bad])} m "
            "needs grouser_count > 0; with grouser_count = 0 (no grousers) the valid range is [0, 0] m"
        ),
    ),
    _field("Load", "W", lo=0.0, lo_open=True, unit="N"),
    ParameterRange(
        "Soil",
        "k_c/b + k_phi",
        lambda xp, s, w, l: bekker_modulus(s, w.b, xp),
        lo=0.0,
        lo_open=True,
        unit="N/m^(n+2)",
        needs=("soil", "wheel"),
    ),
    ParameterRange(
        "Soil",
        "k_c (flexible wheel)",
        lambda xp, s, w, l: s.k_c,
        lo=0.0,
        unit="N/m^(n+1)",
        needs=("soil", "wheel"),
        flexible_only=True,
    ),
    ParameterRange(
        "Soil",
        "k_c/max(D, b) + k_phi (flexible wheel)",
        lambda xp, s, w, l: bekker_modulus(s, xp.maximum(w.D, w.b), xp),
        lo=0.0,
        lo_open=True,
        unit="N/m^(n+2)",
        needs=("soil", "wheel"),
        flexible_only=True,
    ),
)


_DEG = math.pi / 180

#: The domain the test suite covers (docs/model.md, "The domain the tests cover": the
#: ranges of the published soils, Wong's Table 2.3, and the wheels and loads the property
#: tests draw). Outside it the equations still give numbers, but no test has held them
#: to an independent reference, and the model's assumptions may not hold (φ = 89.9°
#: gives tan φ ≈ 600 and a drawbar pull of 120 W): ``Validity.in_tested_domain`` says
#: so, as information (``valid`` does not depend on it).
TESTED_DOMAIN: tuple[ParameterRange, ...] = (
    _field("Soil", "phi", lo=10 * _DEG, hi=45 * _DEG, unit="rad"),
    _field("Soil", "n", lo=0.5, hi=1.6),
    _field("Soil", "c", lo=0.0, hi=7e4, unit="Pa"),
    _field("Soil", "k", lo=5e-3, hi=5e-2, unit="m"),
    _field("Soil", "lam", lo=0.0, hi=0.5),
    _field("Soil", "k_c", lo=0.0, hi=1e5, unit="N/m^(n+1)"),
    _field("Soil", "k_phi", lo=5e4, hi=6e6, unit="N/m^(n+2)"),
    _field("Wheel", "D", lo=0.05, hi=2.0, unit="m"),
    ParameterRange("Wheel", "b/D", lambda xp, s, w, l: w.b / w.D, lo=0.1, hi=1.0, needs=("wheel",)),
    _field("Wheel", "P_w", lo=300.0, hi=1e5, unit="Pa", flexible_only=True),
    _field("Load", "W", lo=1.0, hi=1e4, unit="N"),
)


def _applies(row: ParameterRange, objs: dict[str, Any], rigid: bool | None) -> bool:
    if any(objs.get(name) is None for name in row.needs):
        return False
    if row.grousers is not None and row.grousers != _has_grousers(objs["wheel"]):
        return False
    return not (row.flexible_only and rigid is not False)


def _has_grousers(wheel: Any) -> bool:
    return wheel is not None and wheel.grouser_count > 0


def _out_of_range(row: ParameterRange, v: np.ndarray) -> np.ndarray:
    good = (v > row.lo) if row.lo_open else (v >= row.lo)
    good &= (v < row.hi) if row.hi_open else (v <= row.hi)
    return ~good


class _TracedLeaf(Exception):
    """Raised by :class:`_NumpyView` for a traced leaf: the row is left to the traced flag."""


class _NumpyView:
    """Attribute view of a parameter object whose concrete leaves read as float64 numpy."""

    def __init__(self, obj: Any):
        self._obj = obj

    def __getattr__(self, name: str) -> np.ndarray:
        value = getattr(self._obj, name)
        if not is_concrete(value):
            raise _TracedLeaf(name)
        return np.asarray(value, dtype=np.float64)


def check_eager(soil: Any = None, wheel: Any = None, load: Any = None) -> None:
    """Raise ``ValueError`` for the first concrete quantity out of its range.

    Rows whose objects are not given are skipped, and so are rows that read a traced
    field (inside jit/vmap the result's ``params_in_range`` flag reports instead), so
    concrete fields are checked even when others are traced.
    """
    objs = {"soil": soil, "wheel": wheel, "load": load}
    views = {k: None if v is None else _NumpyView(v) for k, v in objs.items()}
    rigid = None if wheel is None else bool(wheel.rigid)
    for row in PARAMETER_RANGES:
        if not _applies(row, objs, rigid):
            continue
        try:
            value = row.value(np, views["soil"], views["wheel"], views["load"])
        except _TracedLeaf:
            continue
        if row.message is not None:
            bad = _out_of_range(row, np.asarray(value))
            if np.any(bad):
                raise ValueError(row.message(views["soil"], views["wheel"], views["load"], bad))
            continue
        check_range(
            row.owner,
            row.name,
            value,
            lo=row.lo,
            hi=row.hi,
            lo_open=row.lo_open,
            hi_open=row.hi_open,
            unit=row.unit,
        )


def _both_moduli_message(s: Any, w: Any, l: Any, bad: np.ndarray) -> str:
    kc, kphi = np.broadcast_arrays(s.k_c, s.k_phi)
    return (
        f"Soil.k_c = {_fmt(kc[bad])} N/m^(n+1) and Soil.k_phi = {_fmt(kphi[bad])} N/m^(n+2) "
        "make the Bekker pressure (k_c/b + k_phi) z^n non-positive for every width b; "
        "valid range: k_c > 0 or k_phi > 0"
    )


def _grouser_height_message(w: Any, bad: np.ndarray) -> str:
    h, r = np.broadcast_arrays(w.grouser_height, np.asarray(w.D) / 2)
    return (
        f"Wheel.grouser_height = {_fmt(h[bad])} m is outside the valid range (0, r) = "
        f"(0, {_fmt(r[bad])}) m with grouser_count = {w._obj.grouser_count} "
        "(r = D/2; grouser_count = 0 for a smooth wheel)"
    )


def in_range(
    soil: Any, wheel: Any, load: Any, rows: tuple[ParameterRange, ...] = PARAMETER_RANGES
) -> jax.Array:
    """Traced counterpart of :func:`check_eager`: True where every quantity is finite and
    in its range (``Validity.params_in_range``; with ``rows=TESTED_DOMAIN``,
    ``Validity.in_tested_domain``)."""
    ok = jnp.asarray(True)
    for row in rows:
        if row.flexible_only and wheel.rigid:
            continue
        if row.grousers is not None and row.grousers != _has_grousers(wheel):
            continue
        v = row.value(jnp, soil, wheel, load)
        good = jnp.isfinite(v)
        if math.isfinite(row.lo):
            good = good & ((v > row.lo) if row.lo_open else (v >= row.lo))
        if math.isfinite(row.hi):
            good = good & ((v < row.hi) if row.hi_open else (v <= row.hi))
        ok = ok & good
    return ok
