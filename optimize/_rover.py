"""Rover-level figures: a rover's mass on N wheels, on a slope; its operating point,
energy per metre and the steepest slope it climbs.

A rover of mass M [kg] on N driven wheels, on a slope θ under gravity g, puts on each
wheel the load and asks of it the drawbar pull (quasi-static climb, the load shared
equally)

    W = M g cos θ / N,     DP_req = M g sin θ / N.

Its **operating slip** s* is the smallest s ∈ [0, 1] with DP(s) = DP_req (as
:class:`optimize.EtaAtDrawbar`); there the rover spends the energy per metre travelled
E = N·T/(r(1 − s*)) [J/m] (:func:`optimize.energy_per_metre`). The **steepest slope**
is the largest θ at which some slip s ≤ ``max_slip`` delivers DP(s) ≥ DP_req(θ) with
W(θ): found on a θ grid, then by bisection of the bracket of the first sign change of
the margin max_s DP(s; W(θ)) − DP_req(θ). All of it runs as one compiled program
(:mod:`optimize._rover_program`).

References: Wong, *Theory of Ground Vehicles* (drawbar pull on a slope, tractive
performance); the seed paper (eqs 9, 17–19).
"""

from __future__ import annotations

import dataclasses
import math

import jax
import jax.numpy as jnp
import numpy as np

import jaxwheel as jw
from jaxwheel import Load, ModelOptions, Runner, Soil, Wheel, direct_call

from ._objectives import EnergyAtDrawbar
from ._rover_program import MAX_SLOPE, Plan, rover_program


@dataclasses.dataclass(frozen=True)
class Rover:
    """A rover: total mass [kg] on ``wheels`` equal driven wheels, under ``gravity`` [m/s²].

    >>> r = Rover(mass=20.0, wheels=4, gravity=3.71)
    >>> round(r.wheel_load(0.0), 4), round(r.drawbar_required(math.pi / 6), 4)
    (18.55, 9.275)
    """

    mass: float
    wheels: int
    gravity: float = 9.81

    def __post_init__(self) -> None:
        if isinstance(self.wheels, bool) or not isinstance(self.wheels, int) or self.wheels < 1:
            raise ValueError(f"Rover.wheels = {self.wheels!r} must be an int >= 1")
        for name in ("mass", "gravity"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not (math.isfinite(v) and v > 0):
                unit = "kg" if name == "mass" else "m/s^2"
                raise ValueError(f"Rover.{name} = {v!r} {unit} must be a positive finite number")

    @staticmethod
    def check_slope(slope: float) -> float:
        """The slope [rad] as a float; ValueError unless 0 ≤ θ < π/2."""
        slope = float(slope)
        if not (0.0 <= slope < math.pi / 2):
            raise ValueError(f"slope = {math.degrees(slope)!r} deg is outside the valid range [0, 90) deg")
        return slope

    def wheel_load(self, slope: float = 0.0) -> float:
        """W = M g cos θ / N [N] on each wheel on the slope θ [rad]."""
        return self.mass * self.gravity * math.cos(self.check_slope(slope)) / self.wheels

    def drawbar_required(self, slope: float = 0.0) -> float:
        """DP_req = M g sin θ / N [N] of each wheel on the slope θ [rad]."""
        return self.mass * self.gravity * math.sin(self.check_slope(slope)) / self.wheels

    def load(self, slope: float = 0.0) -> Load:
        """The per-wheel :class:`jaxwheel.Load` on the slope θ [rad]."""
        return Load(W=self.wheel_load(slope))


def _batch(wheel: Wheel, dtype) -> Wheel:
    """The wheel with every float field a 1-D batch of ``dtype`` (scalars: one wheel)."""
    shape = jnp.broadcast_shapes(*[np.shape(x) for x in jax.tree_util.tree_leaves(wheel)])
    if len(shape) > 1:
        raise ValueError(f"wheel fields must be scalars or 1-D (a batch of wheels), got shape {shape}")
    n = shape[0] if shape else 1
    return jax.tree_util.tree_map(lambda x: jnp.broadcast_to(jnp.asarray(x, dtype), (n,)), wheel)


def _operating_dict(ev, torque) -> dict[str, np.ndarray]:
    found = np.asarray(ev.drawbar_reachable)
    nan = np.where(found, 1.0, np.nan).astype(np.asarray(ev.slip).dtype)  # the inputs' float type
    valid = found & np.asarray(ev.validity.valid)
    return {
        "slip": np.asarray(ev.slip) * nan,
        "torque_Nm": np.asarray(torque) * nan,
        "eta": np.asarray(ev.eta) * nan,
        "sinkage_m": np.asarray(ev.sinkage) * nan,
        "energy_J_per_m": np.asarray(ev.energy_J_per_m) * nan,
        "reachable": found,
        "valid": np.asarray(valid),
    }


def _slope_inputs(rover: Rover, max_slip: float, n_slips: int, n_theta: int, bisections: int):
    """(weight M g / N [N], the grid's slopes [rad], the slips), checked."""
    if not (0.0 < float(max_slip) <= 1.0):
        raise ValueError(f"max_slip = {max_slip!r} is outside the valid range (0, 1]")
    for name, v, lo, hi in (
        ("n_slips", n_slips, 2, 256),
        ("n_theta", n_theta, 3, 256),
        ("bisections", bisections, 0, 64),
    ):
        if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
            raise ValueError(f"steepest_slope: {name} = {v!r} is outside the valid range [{lo}, {hi}]")
    weight = np.asarray(rover.mass * rover.gravity / rover.wheels, float)
    return weight, np.linspace(0.0, MAX_SLOPE, n_theta), np.linspace(0.0, float(max_slip), n_slips)


def _run(runner, objective, soil, wheel, load, slope, table, plan: Plan, options):
    """:func:`rover_program` of the wheel batch, every array in the case's float type
    (that of ``soil``, ``wheel`` and ``load``: float32 input gives float32 figures)."""
    dtype = jw.common_dtype(soil, wheel, load)
    cast = lambda tree: jw.cast_tree(tree, dtype)  # noqa: E731
    args = (cast(objective), cast(soil), _batch(wheel, dtype), cast(load), cast(slope), cast(table))
    static = dict(options=options, plan=plan)
    return runner(rover_program, args, static, repr((options, plan)))


def _table_inputs(slips, slip_angle):
    """(slips, slip angles) of a table asked of :func:`rover_figures`, checked, or empty."""
    if slips is None:
        return np.zeros(0), np.zeros(0)
    s = np.asarray(slips, float)
    if s.ndim != 1 or s.size == 0 or not np.all(np.isfinite(s)) or np.any(np.abs(s) > 1.0):
        raise ValueError(f"rover_figures: slips = {slips!r} must be a non-empty 1-D vector in [-1, 1]")
    b = np.broadcast_to(np.asarray(slip_angle, float), s.shape)
    if not np.all(np.isfinite(b)) or np.any(np.abs(b) > math.pi / 2):
        raise ValueError(
            f"rover_figures: slip_angle = {slip_angle!r} is outside the valid range [-pi/2, pi/2] rad"
        )
    return s, np.array(b)


def operating_point(
    soil: Soil,
    wheel: Wheel,
    load: Load,
    drawbar_required: float,
    options: ModelOptions = jw.DEFAULT_OPTIONS,
    *,
    wheels: int = 1,
    runner: Runner = direct_call,
) -> dict[str, np.ndarray]:
    """The operating point of each wheel (a scalar wheel or a 1-D batch of wheels).

    The root is found as :class:`EnergyAtDrawbar` finds it (its ``scan_points`` slips
    evenly spaced on [0, 1], the first cell with DP ≥ DP_req, ``refine_steps`` Illinois
    steps), the performance at s* kept from the search.

    Args:
        soil, wheel, load: the case (SI); ``load`` per wheel.
        drawbar_required: DP_req [N] per wheel (≥ 0).
        options: model options.
        wheels: N, the wheels of the rover (the energy is the rover's).
        runner: how the compiled program is run (:data:`jaxwheel.Runner`).

    Returns:
        Arrays, one entry per wheel: ``slip`` (s*, NaN where DP_req is not reached at
        s ≤ 1), ``torque_Nm``, ``eta``, ``sinkage_m``, ``energy_J_per_m`` (of the
        rover, :func:`optimize.energy_per_metre`), ``reachable``, ``valid`` (the model's
        flags at s* and reachable).
    """
    objective = EnergyAtDrawbar(float(drawbar_required), wheels=wheels)
    jw.validate_inputs(soil, wheel, load)
    plan = Plan(
        operating=True, slope=False, scan_points=objective.scan_points, refine_steps=objective.refine_steps
    )
    (ev, torque), _, _ = _run(
        runner, objective, soil, wheel, load, None, _table_inputs(None, 0.0), plan, options
    )
    return _operating_dict(ev, torque)


def steepest_slope(
    soil: Soil,
    wheel: Wheel,
    rover: Rover,
    options: ModelOptions = jw.DEFAULT_OPTIONS,
    *,
    max_slip: float = 0.6,
    n_slips: int = 13,
    n_theta: int = 12,
    bisections: int = 16,
    runner: Runner = direct_call,
) -> np.ndarray:
    """The steepest slope θ* [rad] each wheel (scalar or 1-D batch) climbs on ``rover``.

    θ* is the largest θ at which DP(s) ≥ M g sin θ / N for some of ``n_slips`` slips
    evenly spaced in [0, ``max_slip``] (``max_slip`` included) under W = M g cos θ / N,
    the model valid there. Found on ``n_theta`` slopes in [0, 89.9°], then by
    ``bisections`` bisections of the bracket of the first sign change (89.9°/(n_theta − 1)
    halved each time: about 1.2e-4° with the defaults); θ* is the bracket's lower end.
    NaN where the wheel does not reach DP ≥ 0 on flat ground; 89.9° when it climbs every
    slope of the grid. The whole search is one compiled program.
    """
    slope = _slope_inputs(rover, max_slip, n_slips, n_theta, bisections)
    load = rover.load(0.0)
    jw.validate_inputs(soil, wheel, load)
    plan = Plan(operating=False, slope=True, n_slips=n_slips, n_theta=n_theta, bisections=bisections)
    _, theta, _ = _run(runner, None, soil, wheel, load, slope, _table_inputs(None, 0.0), plan, options)
    return np.asarray(theta)


def rover_figures(
    soil: Soil,
    wheel: Wheel,
    load: Load,
    drawbar_required: float,
    rover: Rover,
    options: ModelOptions = jw.DEFAULT_OPTIONS,
    *,
    max_slip: float = 0.6,
    n_slips: int = 13,
    n_theta: int = 12,
    bisections: int = 16,
    slips: np.ndarray | None = None,
    slip_angle: float | np.ndarray = 0.0,
    runner: Runner = direct_call,
) -> dict:
    """:func:`operating_point` of each wheel under ``load`` with ``drawbar_required``
    [N] (those of ``rover`` on its slope: :meth:`Rover.load`, :meth:`Rover.drawbar_required`)
    and its :func:`steepest_slope` on ``rover`` (``"steepest_slope"`` [rad]), computed
    by one compiled program: the numbers of the two functions.

    ``slips`` (a 1-D vector in [−1, 1], with ``slip_angle`` [rad] a scalar or one per
    slip) adds ``"sweep"``: the :class:`jaxwheel.Performance` of each wheel under
    ``load`` at those slips, shape (wheels, len(slips)), the numbers of
    :func:`jaxwheel.sweep` (to rounding), evaluated by the same program and its one
    traced copy of the model.
    """
    objective = EnergyAtDrawbar(float(drawbar_required), wheels=rover.wheels)
    slope = _slope_inputs(rover, max_slip, n_slips, n_theta, bisections)
    table = _table_inputs(slips, slip_angle)
    jw.validate_inputs(soil, wheel, load)
    jw.validate_inputs(soil, wheel, rover.load(0.0))
    plan = Plan(
        operating=True,
        slope=True,
        n_table=table[0].shape[0],
        scan_points=objective.scan_points,
        refine_steps=objective.refine_steps,
        n_slips=n_slips,
        n_theta=n_theta,
        bisections=bisections,
    )
    (ev, torque), theta, perf = _run(runner, objective, soil, wheel, load, slope, table, plan, options)
    out = _operating_dict(ev, torque) | {"steepest_slope": np.asarray(theta)}
    if slips is not None:
        out["sweep"] = perf
    return out
