"""The paper study's files: ``static.csv``, ``sweep.csv`` and the ``jaxwheel-sweep/1`` JSON.

SI units throughout; a value that does not exist is an empty CSV cell or a JSON ``null``,
never NaN, and a note says why.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import jaxwheel as jw

from .notes import lane_reasons, static_note, sweep_note
from .study import PAPER_MASS_KG, STATIC_FIELDS, SWEEP_FIELDS, PaperStudy, WheelCase
from .tables import table_rows

SCHEMA = "jaxwheel-sweep/1"
#: The JSON's conventions, stated in its ``meta``.
CONVENTIONS = (
    "z: sinkage of the undeformed wheel circle; z_flat = z - delta_t (rut depth); "
    "z0: static depth of the flat section (flexible) or static sinkage (rigid); "
    "angles from the downward vertical, positive forward, theta_r < 0; "
    "null: the value does not exist (see note)"
)


finite_or_none = jw.finite_or_none


def _csv_number(x) -> str:
    v = finite_or_none(x)
    return "" if v is None else repr(v)


def _column(name: str, unit: str) -> str:
    """CSV column name with its unit (dimensionless and degree fields keep their name)."""
    if unit == "-" or name.endswith("_deg"):
        return name
    return f"{name}_{unit.replace('*', '')}"


def write_static_csv(study: PaperStudy, path: Path) -> None:
    """One row per wheel: state, flags, the static quantities and the note."""
    cols = ["P_w_Pa", "state", "feasible", "rigid", "bottomed_out"]
    cols += [_column(k, u) for k, u in STATIC_FIELDS.items()] + ["note"]
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        for r in table_rows(study):
            nums = [_csv_number(r[k]) for k in STATIC_FIELDS]
            w.writerow(
                [f"{r['P_w']:g}", r["state"], r["feasible"], r["rigid"], r["bottomed_out"], *nums, r["note"]]
            )


def _sweep_parts(study: PaperStudy, c: WheelCase) -> list[tuple]:
    """(slips, quantities, flags, valid) of a wheel: braking first when present, then driving."""
    parts = []
    if c.sweep_braking is not None:
        parts.append((study.slip_braking, c.sweep_braking, c.flags_braking, c.valid_braking))
    parts.append((study.slip, c.sweep, c.flags, c.valid))
    return parts


def write_sweep_csv(study: PaperStudy, path: Path) -> None:
    """Long format: one row per wheel and slip (braking rows first when present)."""
    cols = ["P_w_Pa", "slip"] + [_column(k, u) for k, u in SWEEP_FIELDS.items()] + ["valid", "reasons"]
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        for c in study.cases:
            for slips, sw, fl, valid in _sweep_parts(study, c):
                for k, s in enumerate(slips):
                    nums = [_csv_number(sw[q][k]) for q in SWEEP_FIELDS]
                    w.writerow([f"{c.P_w:g}", f"{s:.2f}", *nums, bool(valid[k]), lane_reasons(fl, k)])


def _sweep_json(case: WheelCase, slips, braking: bool, study: PaperStudy) -> dict:
    sw = case.sweep_braking if braking else case.sweep
    fl = case.flags_braking if braking else case.flags
    valid = case.valid_braking if braking else case.valid
    d = {q: [finite_or_none(v) for v in sw[q]] for q in SWEEP_FIELDS}
    d["valid"] = [bool(v) for v in valid]
    # Without a static state the per-slip flags describe nothing: null, the note says why.
    d["flags"] = {
        f: [bool(v) for v in fl[f]] if case.solved else None
        for f in ("dynamic_equilibrium", "bottomed_out", "eta_exceeds_one")
    }
    d["note"] = sweep_note(case, slips, braking, study.W, study.wheel_params["h"])
    return d


def _static_json(case: WheelCase, study: PaperStudy) -> dict:
    s = case.static
    return {
        "delta_t": finite_or_none(s["delta_t"]),
        "l_t": finite_or_none(s["l_t"]),
        "theta_t_deg": finite_or_none(s["theta_t_deg"]),
        "z0": finite_or_none(s["z0"]),
        "rigid": bool(s["rigid"]) if s["feasible"] else None,
        "feasible": bool(s["feasible"]),
        "bottomed_out": bool(s["bottomed_out"]) if s["feasible"] else None,
        "max_load": finite_or_none(s["max_load"]),
        "note": static_note(s, study.W, study.wheel_params["h"]),
    }


def _meta(study: PaperStudy, command: str) -> dict:
    return {
        "generator": f"jaxwheel {jw.__version__}",
        "command": command,
        "gravity_m_s2": study.gravity,
        "mass_kg": PAPER_MASS_KG,
        "W_N": study.W,
        "torque": study.options.torque,
        "braking_model": study.options.braking,
        "quad_order": study.options.quad_order,
        "stress_slip": study.stress_slip,
        "soil": study.soil_params,
        "wheel": study.wheel_params,
        "units": {**STATIC_FIELDS, **SWEEP_FIELDS, "P_w": "Pa", "slip": "-"},
        "conventions": CONVENTIONS,
    }


def _key(P_w: float) -> str:
    """A wheel's key in the JSON: its pressure as an integer."""
    return str(int(round(P_w)))


def to_json(study: PaperStudy, command: str = "") -> dict:
    """The ``jaxwheel-sweep/1`` document (SI units; None for values that do not exist)."""
    doc = {
        "schema": SCHEMA,
        "meta": _meta(study, command),
        "P_w": [float(p) for p in study.pressures],
        "slip": [float(s) for s in study.slip],
        "static": {_key(c.P_w): _static_json(c, study) for c in study.cases},
        "sweep": {_key(c.P_w): _sweep_json(c, study.slip, False, study) for c in study.cases},
    }
    if study.slip_braking.size:
        doc["slip_braking"] = [float(s) for s in study.slip_braking]
        doc["sweep_braking"] = {
            _key(c.P_w): _sweep_json(c, study.slip_braking, True, study) for c in study.cases
        }
    return doc


def write_json(study: PaperStudy, path: Path, command: str = "") -> None:
    """Write :func:`to_json`; ``allow_nan=False`` guarantees no NaN reaches the file."""
    text = json.dumps(to_json(study, command), indent=1, allow_nan=False)
    Path(path).write_text(text + "\n", encoding="utf-8")
