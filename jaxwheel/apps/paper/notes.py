"""Why a number of the paper study is missing or flagged, in words.

The flags come from the library (:class:`jaxwheel.Validity`, :class:`jaxwheel.StaticState`);
this module turns them into the notes of the tables, the CSV ``reasons`` column and the
JSON ``note`` fields. Slip ranges are written as runs of consecutive grid slips.
"""

from __future__ import annotations

import numpy as np

import jaxwheel as jw

from .study import WheelCase


def slip_ranges(slips: np.ndarray, mask: np.ndarray) -> str:
    """'0.20–0.50, 0.70' for the runs of consecutive grid slips where ``mask`` is set."""
    runs = jw.true_runs(mask)
    return ", ".join(f"{slips[i]:.2f}" if i == k else f"{slips[i]:.2f}–{slips[k]:.2f}" for i, k in runs)


def static_note(case_static: dict, W: float, h: float) -> str:
    """Why a static state is missing or not valid ('' when it is fine)."""
    if not case_static["feasible"]:
        return (
            f"no static equilibrium: the wheel carries at most {case_static['max_load']:.1f} N "
            f"< W = {W:.2f} N; every quantity is null"
        )
    if case_static["bottomed_out"]:
        return (
            f"bottomed out: delta_t = {1e3 * case_static['delta_t']:.1f} mm > h = {1e3 * h:.0f} mm; "
            "numbers are computed but not valid"
        )
    if case_static["rigid"]:
        return "rigid: theta_t < 0.5 deg, no flat section (delta_t = l_t = theta_t = 0)"
    return ""


def static_state_name(case_static: dict) -> str:
    """The wheel's static state in one or two words."""
    if not case_static["feasible"]:
        return "no equilibrium"
    if case_static["bottomed_out"]:
        return "bottomed out"
    if case_static["rigid"]:
        return "rigid"
    return "flexible"


def sweep_note(case: WheelCase, slips: np.ndarray, braking: bool, W: float, h: float) -> str:
    """Why some sweep values are null or flagged, for one wheel ('' when all are valid)."""
    notes = []
    base = static_note(case.static, W, h)
    if base:
        notes.append(base)
    if not case.solved:
        return "; ".join(notes)
    flags = case.flags_braking if braking else case.flags
    lost = ~flags["dynamic_equilibrium"]
    if lost.any():
        notes.append(f"no dynamic sinkage below the axle at s = {slip_ranges(slips, lost)}: values null")
    eta1 = flags["eta_exceeds_one"]
    if eta1.any():
        notes.append(f"eta > 1 (power balance violated) at s = {slip_ranges(slips, eta1)}: flagged not valid")
    if braking:
        notes.append("eta is null for braking slip (eq 18 is a driving efficiency)")
    return "; ".join(notes)


def lane_reasons(flags: dict, k: int) -> str:
    """Why slip k of a sweep is not valid ('' when it is), for the CSV ``reasons`` column:
    the labels of :data:`jaxwheel.REASONS`."""
    codes = jw.reason_codes({name: bool(v[k]) for name, v in flags.items()})
    return "; ".join(jw.REASONS[c].label for c in codes)
