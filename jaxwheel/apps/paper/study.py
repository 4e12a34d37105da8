"""The seed paper's simulation study (Sec 4, Table 2), run through the public API.

:func:`run_study` solves the static state of the four Table 2 wheels
(P_w = 1250, 2500, 5000, 10000 Pa) with :func:`jaxwheel.static_state`, sweeps slip
0.00…1.00 in steps of 0.05 (and −1.00…−0.05 with ``braking=True``) with
:func:`jaxwheel.sweep`, and reads the stress profiles at one slip with
:func:`jaxwheel.stress_profile`. Every number the ``jaxwheel paper`` command writes comes
from these calls; this module only converts them to numpy. Why a case has no numbers is
told in :mod:`.notes`, the files are written by :mod:`.export`.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Sequence

import jax
import numpy as np

import jaxwheel as jw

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
FLAG_FIELDS = ("static_equilibrium", "dynamic_equilibrium", "bottomed_out", "eta_exceeds_one", "braking")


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
    profile: jw.StressProfile | None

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
    options: jw.ModelOptions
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


@dataclasses.dataclass(frozen=True)
class _Setup:
    """The inputs of the study's library calls."""

    soil: jw.Soil
    wheels: jw.Wheel  # one Wheel whose P_w carries the batch axis
    load: jw.Load
    options: jw.ModelOptions
    gravity: float
    pressures: np.ndarray
    slip: np.ndarray
    slip_braking: np.ndarray
    runner: jw.Runner

    @property
    def all_slips(self) -> np.ndarray:
        """Braking and driving slips together: one sweep, one compilation."""
        return np.concatenate([self.slip_braking, self.slip])


def _setup(gravity, torque, braking, braking_model, stress_slip, slip_step, pressures, runner) -> _Setup:
    options = jw.ModelOptions(torque=torque, braking=braking_model)
    if not (-1.0 <= stress_slip <= 1.0):
        raise ValueError(f"stress slip = {stress_slip!r} is outside the valid range [-1, 1]")
    g = jw.gravity_value(gravity)
    slips, slips_b = slip_grid(slip_step, braking)
    P = np.asarray(pressures, float)
    return _Setup(
        soil=jw.paper_soil(),
        wheels=jw.paper_wheel(P),
        load=jw.Load(W=PAPER_MASS_KG * g),
        options=options,
        gravity=g,
        pressures=P,
        slip=slips,
        slip_braking=slips_b,
        runner=runner,
    )


@jw.jit(static_argnames=("options",), profile="latency")
def _study_core(soil, wheels, load, slips, options):
    """``jw.static_state`` and ``jw.sweep`` of the study as one compiled program.

    The inputs were validated eagerly (:func:`_validate`); traced, the library calls
    skip their own checks and compute the same numbers. One program instead of two, and
    one a process owner can keep compiled between runs (``runner``, :data:`jaxwheel.Runner`).
    The static state is the sweep's own (every slip of a design carries the same masked
    ``solve_static``), not a second static solve traced and compiled beside it.
    """
    out = jw.sweep(soil, wheels, load, slips, options)
    return jax.tree_util.tree_map(lambda x: x[..., 0], out.static), out


def _solve(setup: _Setup):
    """The static state and the sweep over ``setup.all_slips`` (inputs checked eagerly first)."""
    jw.validate_inputs(setup.soil, setup.wheels, setup.load, setup.all_slips)
    return setup.runner(
        _study_core,
        (setup.soil, setup.wheels, setup.load, np.asarray(setup.all_slips, float)),
        dict(options=setup.options),
        repr(setup.options),
    )


def _static_numpy(st) -> dict:
    """The static state of every wheel as numpy arrays (θ_t in degrees)."""
    return {
        "delta_t": np.asarray(st.delta_t),
        "l_t": np.asarray(st.l_t),
        "theta_t_deg": np.degrees(np.asarray(st.theta_t)),
        "z0": np.asarray(st.z0),
        "max_load": np.asarray(st.max_load),
        "rigid": np.asarray(st.rigid),
        "feasible": np.asarray(st.feasible),
        "bottomed_out": np.asarray(st.bottomed_out),
    }


def _lane(out, i: int, k: int):
    """Lane (wheel i, slip k) of a sweep result held in numpy, as a scalar Performance."""
    return jax.tree_util.tree_map(lambda x: x[i, k], out)


def _profile(setup: _Setup, out, i: int, stress_slip: float) -> jw.StressProfile:
    """Wheel i's stress profile at ``stress_slip``, read from the sweep when it holds that slip."""
    all_slips = setup.all_slips
    wheel_i = jw.paper_wheel(float(setup.pressures[i]))
    on_grid = np.flatnonzero(np.isclose(all_slips, stress_slip, rtol=0, atol=1e-12))
    if on_grid.size:
        # The sweep already holds this slip: read that lane instead of solving again.
        k = int(on_grid[0])
        lane = _lane(out, i, k)
        return jw.stress_profile(
            setup.soil,
            wheel_i,
            setup.load,
            float(all_slips[k]),
            setup.options,
            result=lane,
            runner=setup.runner,
        )
    return jw.stress_profile(setup.soil, wheel_i, setup.load, stress_slip, setup.options, runner=setup.runner)


def _sweep_numpy(out) -> tuple[dict, dict, np.ndarray]:
    """The sweep's quantities, flags and validity as numpy arrays of shape (wheels, slips)."""
    arrays = {name: np.asarray(getattr(out, name)) for name in SWEEP_FIELDS}
    flags = {name: np.asarray(getattr(out.validity, name)) for name in FLAG_FIELDS}
    return arrays, flags, np.asarray(out.valid)


def _case(setup: _Setup, static: dict, out, swept, i: int, stress_slip: float) -> WheelCase:
    """Wheel i of the batch as a :class:`WheelCase` (driving and braking slips apart)."""
    nb = setup.slip_braking.size
    braking = nb > 0
    arrays = {k: v[i] for k, v in swept[0].items()}
    flags = {k: v[i] for k, v in swept[1].items()}
    valid = swept[2][i]
    return WheelCase(
        P_w=float(setup.pressures[i]),
        static={k: (bool(v[i]) if v.dtype == bool else float(v[i])) for k, v in static.items()},
        sweep={k: v[nb:] for k, v in arrays.items()},
        flags={k: v[nb:] for k, v in flags.items()},
        valid=valid[nb:],
        sweep_braking={k: v[:nb] for k, v in arrays.items()} if braking else None,
        flags_braking={k: v[:nb] for k, v in flags.items()} if braking else None,
        valid_braking=valid[:nb] if braking else None,
        profile=_profile(setup, out, i, stress_slip),
    )


def run_study(
    gravity: str | float = "earth",
    torque: str = "paper",
    braking: bool = False,
    braking_model: str = "paper",
    stress_slip: float = 0.3,
    slip_step: float = 0.05,
    pressures: Sequence[float] = jw.PAPER_PRESSURES,
    progress: Callable[[str], None] | None = None,
    runner: jw.Runner = jw.direct_call,
) -> PaperStudy:
    """Run Table 2 over the slip grid through ``jw.static_state`` and ``jw.sweep``.

    Args:
        gravity: ``earth`` (9.81), ``mars`` (3.71), ``moon`` (1.62) or m/s²; W = 5.0 kg × g.
        torque: ``paper`` (eq 19 as printed) or ``tread`` (see :class:`jaxwheel.ModelOptions`).
        braking: also sweep braking slips −1.00 … −step.
        braking_model: ``paper`` or ``kinematic`` reading of eq 11 for s < 0.
        stress_slip: slip of the stress profiles (fig 3), in [−1, 1].
        slip_step: spacing of the slip grid (0.05 in the paper).
        pressures: wheel pressures P_w [Pa].
        progress: called with one line per stage.
        runner: how the study's programs are run (:data:`jaxwheel.Runner`; the CLI's
            keeps them compiled between runs).

    Returns:
        A :class:`PaperStudy`.
    """
    say = progress or (lambda _line: None)
    setup = _setup(gravity, torque, braking, braking_model, stress_slip, slip_step, pressures, runner)
    W, n = float(setup.load.W), len(setup.pressures)
    timings = {}

    t0 = time.perf_counter()
    st, out = _solve(setup)  # one program: the static solve and the sweep
    static = _static_numpy(st)
    timings["static"] = time.perf_counter() - t0
    g = setup.gravity
    say(f"static solve: {n} wheels, W = {W:.2f} N (g = {g:g} m/s²)  {timings['static']:.1f} s")

    t0 = time.perf_counter()
    out = jax.tree_util.tree_map(np.asarray, out)  # lanes are read on the host below
    swept = _sweep_numpy(out)
    timings["sweep"] = time.perf_counter() - t0
    say(
        f"sweep: {n} wheels × {setup.all_slips.size} slips ({torque} torque, {braking_model} braking)"
        f"  {timings['sweep']:.1f} s"
    )

    t0 = time.perf_counter()
    cases = [_case(setup, static, out, swept, i, stress_slip) for i in range(n)]
    timings["profiles"] = time.perf_counter() - t0
    say(f"stress profiles at s = {stress_slip:g}  {timings['profiles']:.1f} s")
    w0 = jw.paper_wheel(float(setup.pressures[0]))
    return PaperStudy(
        cases=cases,
        slip=setup.slip,
        slip_braking=setup.slip_braking,
        gravity=g,
        W=W,
        options=setup.options,
        stress_slip=float(stress_slip),
        wheel_params={"D": float(w0.D), "b": float(w0.b), "h": float(w0.h), "k_e": float(w0.k_e)},
        # The seed model's soil fields only: the 3-D fields (jaxwheel.SOIL_3D_FIELDS) are off here.
        soil_params={
            f.name: float(getattr(setup.soil, f.name))
            for f in dataclasses.fields(setup.soil)
            if f.name not in jw.SOIL_3D_FIELDS
        },
        timings=timings,
    )
