"""A wheel as a JSON object and back (the ``wheel`` of a ``jaxwheel-fit/1`` record).

``{"D": m, "b": m, "rigid": bool}``, and for a flexible wheel ``P_w`` [Pa], ``h`` [m],
``k_e`` [-]. Any other float field of :class:`jaxwheel.Wheel` is written too, so a wheel
that gains fields keeps them through the round trip.
"""

from __future__ import annotations

import dataclasses

import numpy as np

import jaxwheel as jw

_FLEXIBLE = ("P_w", "h", "k_e")


def _fields() -> tuple[str, ...]:
    return tuple(f.name for f in dataclasses.fields(jw.Wheel) if f.name != "rigid")


def _static_ints() -> tuple[str, ...]:
    """Static integer fields (e.g. ``grouser_count``): written and read as JSON integers."""
    return tuple(
        f.name for f in dataclasses.fields(jw.Wheel) if f.metadata.get("static") and f.name != "rigid"
    )


def wheel_to_json(wheel: jw.Wheel) -> dict:
    """The JSON object of a (concrete, scalar) wheel."""
    out = {"D": float(np.asarray(wheel.D)), "b": float(np.asarray(wheel.b)), "rigid": bool(wheel.rigid)}
    for name in _fields():
        if name in ("D", "b") or (wheel.rigid and name in _FLEXIBLE):
            continue
        value = getattr(wheel, name)
        out[name] = int(value) if name in _static_ints() else float(np.asarray(value))
    return out


def wheel_from_json(obj: dict, where: str = "wheel") -> jw.Wheel:
    """The wheel of :func:`wheel_to_json`'s object (``ValueError`` naming ``where``)."""
    if not isinstance(obj, dict):
        raise ValueError(f"{where}: expected an object with D, b and rigid")
    unknown = sorted(set(obj) - {"rigid", *_fields()})
    if unknown:
        raise ValueError(
            f"{where}: unknown field(s) {', '.join(unknown)}; known: rigid {' '.join(_fields())}"
        )
    missing = [k for k in ("D", "b", "rigid") if k not in obj]
    if missing:
        raise ValueError(f"{where}: missing field(s) {', '.join(missing)}")
    values = {}
    for k, v in obj.items():
        if k == "rigid":
            continue
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ValueError(f"{where}.{k} = {v!r} is not a number")
        if k in _static_ints():
            if not isinstance(v, int):
                raise ValueError(f"{where}.{k} = {v!r} must be an integer")
            values[k] = v
        else:
            values[k] = float(v)
    if obj["rigid"] is True:
        extra = {k: v for k, v in values.items() if k not in ("D", "b", *_FLEXIBLE)}
        wheel = jw.Wheel.rigid_wheel(values["D"], values["b"])
        return wheel.replace(**extra) if extra else wheel
    if obj["rigid"] is not False:
        raise ValueError(f"{where}.rigid = {obj['rigid']!r} must be true or false")
    if "P_w" not in values:
        raise ValueError(f"{where}: a flexible wheel needs P_w")
    return jw.Wheel(**values)
