"""The seed paper's simulation study (Sec 4, Table 2), run through the public API.

:func:`run_study` solves the static state of the four Table 2 wheels
(P_w = 1250, 2500, 5000, 10000 Pa) with :func:`jaxwheel.static_state`, sweeps slip
0.00…1.00 in steps of 0.05 (and −1.00…−0.05 with ``braking=True``) with
:func:`jaxwheel.sweep`, and reads the stress profiles at one slip with
:func:`jaxwheel._profile.stress_profile`. Every number the ``jaxwheel paper`` command
writes comes from these calls; this module only converts them to numpy, explains the
cases the model cannot solve, and writes the CSV and JSON files (schema
``jaxwheel-sweep/1``: SI units, ``null`` for a value that does not exist, never NaN).
"""

from __future__ import annotations

import csv
import dataclasses
import json
import math
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from ._batched import static_state as jw_static_state
from ._batched import sweep as jw_sweep
from ._load import Load, gravity_value
from ._options import ModelOptions
from ._presets import PAPER_PRESSURES, paper_soil, paper_wheel
from ._profile import StressProfile, stress_profile
from ._soil import SOIL_3D_FIELDS

SCHEMA = "jaxwheel-sweep/1"
#: Table 2's wheel load as a mass [kg]; W = mass × g.
PAPER_MASS_KG = 5.0
#: Static quantities in the JSON / CSV, with units.
STATIC_FIELDS = {"delta_t": "m", "l_t": "m", "theta_t_deg": "deg", "z0": "m", "max_load": "N"}
#: Sweep quantities in the JSON / CSV (schema order), with units.
SWEEP_FIELDS = {
    "z": "m",
    "z_flat": "m",
    "DP": "N",
    "T": "N*m",
    "eta": "-",
    "H": "N",
    "R": "N",
    "R_w": "N",
    "R_c": "N",
    "Fz": "N",
    "theta_f": "rad",
    "theta_r": "rad",
    "theta_m": "rad",
}
#: Per-slip validity flags kept next to the numbers.
FLAG_FIELDS = ("static_feasible", "dynamic_found", "bottomed_out", "eta_exceeds_one", "braking")


def slip_grid(step: float = 0.05, braking: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Driving slips 0…1 and (``braking``) braking slips −1…−step, in steps of ``step``.

    Raises:
        ValueError: if ``step`` is not in (0, 0.5] or does not divide 1 into whole steps.
    """
    if not (0.0 < step <= 0.5) or not math.isfinite(step):
        raise ValueError(f"slip step = {step!r} is outside the valid range (0, 0.5]")
    n = round(1.0 / step)
    if abs(n * step - 1.0) > 1e-9:
        raise ValueError(f"slip step = {step!r} must divide 1 into whole steps (e.g. 0.05, 0.1, 0.25)")
    driving = np.round(np.arange(n + 1) / n, 12)
    brakes = -driving[::-1][:-1] if braking else np.zeros(0)
    return driving, brakes


@dataclasses.dataclass(frozen=True)
class WheelCase:
    """One wheel of the study: its static state and its sweep over slip (numpy)."""

    P_w: float
    static: dict  # field -> float (NaN where it does not exist), plus bool flags
    sweep: dict  # field -> (S,) float array
    flags: dict  # flag -> (S,) bool array
    valid: np.ndarray  # (S,) bool
    sweep_braking: dict | None
    flags_braking: dict | None
    valid_braking: np.ndarray | None
    profile: StressProfile | None

    @property
    def label(self) -> str:
        return f"P_w = {self.P_w:g} Pa"

    @property
    def solved(self) -> bool:
        """Whether the static state exists (the sweep then has numbers)."""
        return bool(self.static["feasible"])


@dataclasses.dataclass(frozen=True)
class PaperStudy:
    """Everything ``jaxwheel paper`` computes, as numpy (SI units)."""

    cases: list[WheelCase]
    slip: np.ndarray
    slip_braking: np.ndarray
    gravity: float
    W: float
    options: ModelOptions
    stress_slip: float
    wheel_params: dict
    soil_params: dict
    timings: dict

    @property
    def pressures(self) -> list[float]:
        return [c.P_w for c in self.cases]

    @property
    def mass_text(self) -> str:
        return f"{PAPER_MASS_KG:.1f} kg × g"

    def case(self, P_w: float) -> WheelCase:
        for c in self.cases:
            if c.P_w == P_w:
                return c
        raise KeyError(P_w)


def _np(x) -> np.ndarray:
    return np.asarray(x)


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


def slip_ranges(slips: np.ndarray, mask: np.ndarray) -> str:
    """'0.20–0.50, 0.70' for the runs of consecutive grid slips where ``mask`` is set."""
    idx = np.flatnonzero(mask)
    if idx.size == 0:
        return ""
    runs, start = [], idx[0]
    for a, b in zip(idx, np.append(idx[1:], -10), strict=True):
        if b != a + 1:
            runs.append((start, a))
            start = b
    return ", ".join(f"{slips[i]:.2f}" if i == k else f"{slips[i]:.2f}–{slips[k]:.2f}" for i, k in runs)


def sweep_note(case: WheelCase, slips: np.ndarray, braking: bool, W: float, h: float) -> str:
    """Why some sweep values are null or flagged, for one wheel ('' when all are valid)."""
    notes = []
    base = static_note(case.static, W, h)
    if base:
        notes.append(base)
    if not case.solved:
        return "; ".join(notes)
    flags = case.flags_braking if braking else case.flags
    lost = ~flags["dynamic_found"]
    if lost.any():
        notes.append(f"no dynamic sinkage below the axle at s = {slip_ranges(slips, lost)}: values null")
    eta1 = flags["eta_exceeds_one"]
    if eta1.any():
        notes.append(f"eta > 1 (power balance violated) at s = {slip_ranges(slips, eta1)}: flagged not valid")
    if braking:
        notes.append("eta is null for braking slip (eq 18 is a driving efficiency)")
    return "; ".join(notes)


def run_study(
    gravity: str | float = "earth",
    torque: str = "paper",
    braking: bool = False,
    braking_model: str = "paper",
    stress_slip: float = 0.3,
    slip_step: float = 0.05,
    pressures: Sequence[float] = PAPER_PRESSURES,
    progress: Callable[[str], None] | None = None,
) -> PaperStudy:
    """Run Table 2 over the slip grid through ``jw.static_state`` and ``jw.sweep``.

    Args:
        gravity: ``earth`` (9.81), ``mars`` (3.71), ``moon`` (1.62) or m/s²; W = 5.0 kg × g.
        torque: ``paper`` (eq 19 as printed) or ``tread`` (see :class:`ModelOptions`).
        braking: also sweep braking slips −1.00 … −step.
        braking_model: ``paper`` or ``kinematic`` reading of eq 11 for s < 0.
        stress_slip: slip of the stress profiles (fig 3), in [−1, 1].
        slip_step: spacing of the slip grid (0.05 in the paper).
        pressures: wheel pressures P_w [Pa].
        progress: called with one line per stage.

    Returns:
        A :class:`PaperStudy`.
    """
    say = progress or (lambda _line: None)
    options = ModelOptions(torque=torque, braking=braking_model)
    if not (-1.0 <= stress_slip <= 1.0):
        raise ValueError(f"stress slip = {stress_slip!r} is outside the valid range [-1, 1]")
    g = gravity_value(gravity)
    slips, slips_b = slip_grid(slip_step, braking)
    soil = paper_soil()
    P = np.asarray(pressures, float)
    wheels = paper_wheel(P)  # one Wheel whose P_w carries the batch axis
    load = Load(W=PAPER_MASS_KG * g)
    W = float(load.W)
    timings = {}

    t0 = time.perf_counter()
    st = jw_static_state(soil, wheels, load, options)
    static = {
        "delta_t": _np(st.delta_t),
        "l_t": _np(st.l_t),
        "theta_t_deg": np.degrees(_np(st.theta_t)),
        "z0": _np(st.z0),
        "max_load": _np(st.max_load),
        "rigid": _np(st.rigid),
        "feasible": _np(st.feasible),
        "bottomed_out": _np(st.bottomed_out),
    }
    timings["static"] = time.perf_counter() - t0
    say(f"static solve: {len(P)} wheels, W = {W:.2f} N (g = {g:g} m/s²)  {timings['static']:.1f} s")

    # One sweep over braking and driving slips together: one compilation.
    t0 = time.perf_counter()
    all_slips = np.concatenate([slips_b, slips])
    out = jw_sweep(soil, wheels, load, all_slips, options)
    arrays = {name: _np(getattr(out, name)) for name in SWEEP_FIELDS}
    flags = {name: _np(getattr(out.validity, name)) for name in FLAG_FIELDS}
    valid = _np(out.valid)
    timings["sweep"] = time.perf_counter() - t0
    say(
        f"sweep: {len(P)} wheels × {all_slips.size} slips ({torque} torque, {braking_model} braking)"
        f"  {timings['sweep']:.1f} s"
    )

    t0 = time.perf_counter()
    nb = slips_b.size
    on_grid = np.flatnonzero(np.isclose(all_slips, stress_slip, rtol=0, atol=1e-12))
    cases = []
    for i, p in enumerate(P):
        wheel_i = paper_wheel(float(p))
        if on_grid.size:
            # The sweep already holds this slip: read that lane instead of solving again.
            k = int(on_grid[0])
            lane = _lane(out, i, k)
            prof = stress_profile(soil, wheel_i, load, float(all_slips[k]), options, result=lane)
        else:
            prof = stress_profile(soil, wheel_i, load, stress_slip, options)
        cases.append(
            WheelCase(
                P_w=float(p),
                static={k: (bool(v[i]) if v.dtype == bool else float(v[i])) for k, v in static.items()},
                sweep={k: v[i, nb:] for k, v in arrays.items()},
                flags={k: v[i, nb:] for k, v in flags.items()},
                valid=valid[i, nb:],
                sweep_braking={k: v[i, :nb] for k, v in arrays.items()} if braking else None,
                flags_braking={k: v[i, :nb] for k, v in flags.items()} if braking else None,
                valid_braking=valid[i, :nb] if braking else None,
                profile=prof,
            )
        )
    timings["profiles"] = time.perf_counter() - t0
    say(f"stress profiles at s = {stress_slip:g}  {timings['profiles']:.1f} s")
    w0 = paper_wheel(float(P[0]))
    return PaperStudy(
        cases=cases,
        slip=slips,
        slip_braking=slips_b,
        gravity=g,
        W=W,
        options=options,
        stress_slip=float(stress_slip),
        wheel_params={"D": float(w0.D), "b": float(w0.b), "h": float(w0.h), "k_e": float(w0.k_e)},
        soil_params={
            f.name: float(getattr(soil, f.name))
            for f in dataclasses.fields(soil)
            if f.name not in SOIL_3D_FIELDS
        },
        timings=timings,
    )


def _lane(out, i: int, k: int):
    """Lane (wheel i, slip k) of a sweep result, as a scalar Performance."""
    import jax

    return jax.tree_util.tree_map(lambda x: x[i, k], out)


# ---------------------------------------------------------------------------------------
# Files: static.csv, sweep.csv, JSON.


def _column(name: str, unit: str) -> str:
    """CSV column name with its unit (dimensionless and degree fields keep their name)."""
    if unit == "-" or name.endswith("_deg"):
        return name
    return f"{name}_{unit.replace('*', '')}"


def _num(x) -> float | None:
    """A finite float, or None (JSON null) for NaN / inf."""
    x = float(x)
    return x if math.isfinite(x) else None


def table_rows(study: PaperStudy) -> list[dict]:
    """The static results, one dict per wheel (NaN where a value does not exist)."""
    rows = []
    h = study.wheel_params["h"]
    for c in study.cases:
        s = c.static
        if not s["feasible"]:
            state = "no equilibrium"
        elif s["bottomed_out"]:
            state = "bottomed out"
        elif s["rigid"]:
            state = "rigid"
        else:
            state = "flexible"
        rows.append({"P_w": c.P_w, "state": state, **s, "note": static_note(s, study.W, h)})
    return rows


def format_static_table(study: PaperStudy) -> str:
    """The static table as fixed-width text (mm, degrees, N)."""

    def f(x, scale=1.0, fmt=".2f"):
        return "—" if not math.isfinite(x) else format(x * scale, fmt)

    head = f"{'P_w [Pa]':>9} {'δ_t [mm]':>9} {'l_t [mm]':>9} {'θ_t [°]':>8} "
    head += f"{'z0 [mm]':>8} {'max W [N]':>10}  state"
    lines = [head, "-" * len(head)]
    for r in table_rows(study):
        state = r["note"] or r["state"]  # the note names the state and says why
        lines.append(
            f"{r['P_w']:>9.0f} {f(r['delta_t'], 1e3, '.3f'):>9} {f(r['l_t'], 1e3):>9} "
            f"{f(r['theta_t_deg'], 1, '.3f'):>8} {f(r['z0'], 1e3):>8} "
            f"{f(r['max_load'], 1, '.1f'):>10}  {state}"
        )
    return "\n".join(lines)


def write_static_csv(study: PaperStudy, path: Path) -> None:
    cols = ["P_w_Pa", "state", "feasible", "rigid", "bottomed_out"]
    cols += [_column(k, u) for k, u in STATIC_FIELDS.items()] + ["note"]
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        for r in table_rows(study):
            nums = ["" if _num(r[k]) is None else repr(_num(r[k])) for k in STATIC_FIELDS]
            w.writerow(
                [f"{r['P_w']:g}", r["state"], r["feasible"], r["rigid"], r["bottomed_out"], *nums, r["note"]]
            )


def _reasons(flags: dict, k: int) -> str:
    out = []
    if not flags["static_feasible"][k]:
        out.append("no static equilibrium")
    elif not flags["dynamic_found"][k]:
        out.append("no dynamic sinkage below the axle")
    if flags["bottomed_out"][k]:
        out.append("bottomed out")
    if flags["eta_exceeds_one"][k]:
        out.append("eta > 1")
    if flags["braking"][k]:
        out.append("braking: eta not applicable")
    return "; ".join(out)


def write_sweep_csv(study: PaperStudy, path: Path) -> None:
    """Long format: one row per wheel and slip (braking rows first when present)."""
    cols = ["P_w_Pa", "slip"] + [_column(k, u) for k, u in SWEEP_FIELDS.items()] + ["valid", "reasons"]
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        for c in study.cases:
            parts = []
            if c.sweep_braking is not None:
                parts.append((study.slip_braking, c.sweep_braking, c.flags_braking, c.valid_braking))
            parts.append((study.slip, c.sweep, c.flags, c.valid))
            for slips, sw, fl, valid in parts:
                for k, s in enumerate(slips):
                    nums = ["" if _num(sw[q][k]) is None else repr(_num(sw[q][k])) for q in SWEEP_FIELDS]
                    w.writerow([f"{c.P_w:g}", f"{s:.2f}", *nums, bool(valid[k]), _reasons(fl, k)])


def _sweep_json(case: WheelCase, slips, braking: bool, study: PaperStudy) -> dict:
    sw = case.sweep_braking if braking else case.sweep
    fl = case.flags_braking if braking else case.flags
    valid = case.valid_braking if braking else case.valid
    d = {q: [_num(v) for v in sw[q]] for q in SWEEP_FIELDS}
    d["valid"] = [bool(v) for v in valid]
    # Without a static state the per-slip flags describe nothing: null, the note says why.
    d["flags"] = {
        f: [bool(v) for v in fl[f]] if case.solved else None
        for f in ("dynamic_found", "bottomed_out", "eta_exceeds_one")
    }
    d["note"] = sweep_note(case, slips, braking, study.W, study.wheel_params["h"])
    return d


def to_json(study: PaperStudy, command: str = "") -> dict:
    """The ``jaxwheel-sweep/1`` document (SI units; None for values that do not exist)."""
    from . import __version__

    key = lambda p: str(int(round(p)))  # noqa: E731
    doc = {
        "schema": SCHEMA,
        "meta": {
            "generator": f"jaxwheel {__version__}",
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
            "units": {**{k: v for k, v in STATIC_FIELDS.items()}, **SWEEP_FIELDS, "P_w": "Pa", "slip": "-"},
            "conventions": (
                "z: sinkage of the undeformed wheel circle; z_flat = z - delta_t (rut depth); "
                "z0: static depth of the flat section (flexible) or static sinkage (rigid); "
                "angles from the downward vertical, positive forward, theta_r < 0; "
                "null: the value does not exist (see note)"
            ),
        },
        "P_w": [float(p) for p in study.pressures],
        "slip": [float(s) for s in study.slip],
        "static": {},
        "sweep": {},
    }
    for c in study.cases:
        s = c.static
        doc["static"][key(c.P_w)] = {
            "delta_t": _num(s["delta_t"]),
            "l_t": _num(s["l_t"]),
            "theta_t_deg": _num(s["theta_t_deg"]),
            "z0": _num(s["z0"]),
            "rigid": bool(s["rigid"]) if s["feasible"] else None,
            "feasible": bool(s["feasible"]),
            "bottomed_out": bool(s["bottomed_out"]) if s["feasible"] else None,
            "max_load": _num(s["max_load"]),
            "note": static_note(s, study.W, study.wheel_params["h"]),
        }
        doc["sweep"][key(c.P_w)] = _sweep_json(c, study.slip, False, study)
    if study.slip_braking.size:
        doc["slip_braking"] = [float(s) for s in study.slip_braking]
        doc["sweep_braking"] = {
            key(c.P_w): _sweep_json(c, study.slip_braking, True, study) for c in study.cases
        }
    return doc


def write_json(study: PaperStudy, path: Path, command: str = "") -> None:
    """Write :func:`to_json`; ``allow_nan=False`` guarantees no NaN reaches the file."""
    text = json.dumps(to_json(study, command), indent=1, allow_nan=False)
    Path(path).write_text(text + "\n", encoding="utf-8")
