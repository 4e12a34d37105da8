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
W(θ): found on a θ grid refined around the first sign change of the margin
max_s DP(s; W(θ)) − DP_req(θ).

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

from ._objectives import EnergyAtDrawbar, drawbar_record

#: Largest slope searched [rad] (89.9°: the load W = M g cos θ / N stays positive).
MAX_SLOPE = math.radians(89.9)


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


def _batch(wheel: Wheel) -> tuple[Wheel, int]:
    """The wheel with every float field a 1-D batch (scalars: one wheel)."""
    shape = jnp.broadcast_shapes(*[np.shape(x) for x in jax.tree_util.tree_leaves(wheel)])
    if len(shape) > 1:
        raise ValueError(f"wheel fields must be scalars or 1-D (a batch of wheels), got shape {shape}")
    n = shape[0] if shape else 1
    return jax.tree_util.tree_map(lambda x: np.broadcast_to(np.asarray(x, float), (n,)), wheel), n


def _tree_where(c, t, f):
    return jax.tree_util.tree_map(lambda a, b: jnp.where(c, a, b), t, f)


def _pick(tree, i):
    return jax.tree_util.tree_map(lambda x: x[i], tree)


def _illinois_point(a, b, ga, gb):
    """The next point of an Illinois step in [a, b] (``_solver.bracket.refine``)."""
    den = gb - ga
    x = jnp.where(den > 0, b - gb * (b - a) / jnp.where(den > 0, den, 1.0), 0.5 * (a + b))
    return jnp.clip(x, jnp.minimum(a, b), jnp.maximum(a, b))


def _illinois_update(bracket, x, gx, p):
    """The bracket (a, b, g(a), g(b), last, found, perf(a), perf(b)) after the
    evaluation g(x) = ``gx`` with performance ``p`` (``_solver.bracket.refine``: the end
    kept twice in a row has its residual halved)."""
    a, b, ga, gb, last, found, pa, pb = bracket
    up = gx >= 0
    return (
        jnp.where(up, a, x),
        jnp.where(up, x, b),
        jnp.where(up, jnp.where(last == 1, 0.5 * ga, ga), gx),
        jnp.where(up, gx, jnp.where(last == -1, 0.5 * gb, gb)),
        jnp.where(up, 1, -1),
        found,
        _tree_where(up, pa, p),
        _tree_where(up, p, pb),
    )


def _first_cell(xs, gs, ps, last):
    """The bracket of the scan's first cell with g(a) < 0 ≤ g(b) (``_solver.bracket.first_cell``)."""
    nonneg = gs >= 0
    first = jnp.argmax(nonneg)
    i0 = jnp.maximum(first - 1, 0)
    found = jnp.any(nonneg) & jnp.all(jnp.isfinite(gs))
    return xs[i0], xs[first], gs[i0], gs[first], jnp.zeros_like(last), found, _pick(ps, i0), _pick(ps, first)


def _drawbar_root(soil, wheel, load, static, dp_req, options, scan_points: int, refine_steps: int):
    """(s*, found, Performance at s*, Performance at s = 1) of one wheel: the smallest
    s ∈ [0, 1] with DP(s) = DP_req, with one traced copy of the dynamic solve.

    The steps of :func:`jaxwheel.first_root` on DP(s) − DP_req (``scan_points`` slips
    evenly spaced on [0, 1], the first cell with a sign change, ``refine_steps``
    Illinois steps in it), the same points in the same order, run as one loop that
    evaluates the model once an iteration: iteration k < ``scan_points`` evaluates the
    scan's k-th slip, the later ones the Illinois points. The loop keeps the
    performance of each bracket end, so s* (an end) needs no evaluation of its own.
    Not differentiable (no implicit VJP): the rover figures.
    """
    dtype = jnp.result_type(wheel.D)
    xs = jnp.asarray(np.linspace(0.0, 1.0, scan_points), dtype)  # lo + (hi − lo) t, lo = 0, hi = 1

    def perf(s):
        return jw.solve_dynamic(soil, wheel, load, static, s, options)

    def step(k, state):
        bracket, gs, ps = state
        scanning = k < scan_points
        i = jnp.minimum(k, scan_points - 1)
        x = jnp.where(scanning, xs[i], _illinois_point(*bracket[:4]))
        p = perf(x)
        gx = p.DP - dp_req
        gs = jnp.where(scanning, gs.at[i].set(gx), gs)
        ps = _tree_where(scanning, jax.tree_util.tree_map(lambda t, v: t.at[i].set(v), ps, p), ps)
        # After the scan's last point its first cell; then the Illinois steps.
        cell = _first_cell(xs, gs, ps, bracket[4])
        new = _tree_where(scanning, bracket, _illinois_update(bracket, x, gx, p))
        return _tree_where(k == scan_points - 1, cell, new), gs, ps

    shapes = jax.eval_shape(perf, xs[0])
    ps = jax.tree_util.tree_map(lambda x: jnp.zeros((scan_points, *x.shape), x.dtype), shapes)
    zero, p0 = jnp.zeros((), dtype), _pick(ps, 0)
    bracket = (zero, zero, zero, zero, jnp.zeros((), int), jnp.zeros((), bool), p0, p0)
    state = (bracket, jnp.zeros((scan_points,), dtype), ps)
    (a, b, ga, gb, _, found, pa, pb), _, ps = jax.lax.fori_loop(0, scan_points + refine_steps, step, state)
    lower = jnp.abs(ga) < jnp.abs(gb)
    p_hi = _pick(ps, scan_points - 1)  # s = 1, the scan's last point
    s_star = jnp.where(found, jnp.where(lower, a, b), xs[-1])
    return s_star, found, _tree_where(found, _tree_where(lower, pa, pb), p_hi), p_hi


def _operating_one(objective, soil, wheel, load, options):
    """One wheel's operating point: (its :class:`ObjectiveEval`, the torque T there [N·m])
    (:class:`EnergyAtDrawbar`'s evaluation, the root by :func:`_drawbar_root`)."""
    static = jw.solve_static(soil, wheel, load, options)
    dp_req = jnp.asarray(objective.DP_required, jnp.result_type(wheel.D))
    s, found, p, p_hi = _drawbar_root(
        soil, wheel, load, static, dp_req, options, objective.scan_points, objective.refine_steps
    )
    ev = drawbar_record(static, wheel, load, s, found, p, p_hi.DP - dp_req, objective.wheels)
    return dataclasses.replace(ev, energy_J_per_m=objective.wheels * ev.energy_J_per_m), p.T


def _slope_margin(soil, wheels, weight, thetas, slips, options):
    """max over the slips (valid lanes) of DP(s; W(θ)) − DP_req(θ), per wheel and θ:
    ``weight`` = M g / N [N], ``thetas`` (wheels, K) [rad]; (wheels, K)."""
    w2 = jax.tree_util.tree_map(lambda x: x[:, None], wheels)
    load = Load(W=weight * jnp.cos(thetas))
    out = jw.sweep(soil, w2, load, slips, options)
    dp = jnp.where(out.valid, out.DP, -jnp.inf)
    return jnp.max(dp, axis=-1) - weight * jnp.sin(thetas)


def _first_crossing(theta, margin):
    """Per row: the bracket [θ_j, θ_j+1] of the first sign change (margin ≥ 0 then < 0),
    and whether the margin is ≥ 0 at the row's start."""
    ok = margin >= 0
    down = ok[:, :-1] & ~ok[:, 1:]
    j = jnp.where(down.any(axis=1), jnp.argmax(down, axis=1), theta.shape[1] - 2)[:, None]
    return jnp.take_along_axis(theta, j, 1)[:, 0], jnp.take_along_axis(theta, j + 1, 1)[:, 0], ok[:, 0]


def _slope_search(soil, wheels, weight, grid, inner, slips, rounds: int, options):
    """θ* of each wheel (:func:`steepest_slope`): the margin on the slopes ``grid`` (K,
    [0, 89.9°]), then ``rounds`` times on K slopes across the bracket of the first sign
    change (``inner``: the K − 2 inner points of [0, 1]), as one loop (one traced copy
    of the sweep)."""
    n = jax.tree_util.tree_leaves(wheels)[0].shape[0]
    theta0 = jnp.broadcast_to(grid, (n, grid.shape[0]))

    def body(i, state):
        lo, hi, flat_ok, climbs_all = state
        refined = jnp.concatenate(
            [lo[:, None], lo[:, None] + (hi - lo)[:, None] * inner[None], hi[:, None]], 1
        )
        theta = jnp.where(i == 0, theta0, refined)
        m = _slope_margin(soil, wheels, weight, theta, slips, options)
        # the bracket's low end holds by construction after the first round
        m = m.at[:, 0].set(jnp.where(i == 0, m[:, 0], jnp.maximum(m[:, 0], 0.0)))
        new_lo, new_hi, ok0 = _first_crossing(theta, m)
        first = i == 0
        return (
            new_lo,
            new_hi,
            jnp.where(first, ok0, flat_ok),
            jnp.where(first, (m >= 0).all(axis=1), climbs_all),
        )

    false = jnp.zeros((n,), bool)
    zero = jnp.zeros((n,), grid.dtype)
    lo, _, flat_ok, climbs_all = jax.lax.fori_loop(0, rounds + 1, body, (zero, zero, false, false))
    return jnp.where(~flat_ok, jnp.nan, jnp.where(climbs_all, MAX_SLOPE, lo))


@jw.jit(static_argnames=("options", "rounds", "parts"))
def _rover_program(objective, soil, wheels, load, slope, *, options, rounds, parts):
    """The rover figures of a batch of wheels as one program: ``parts`` names which,
    "operating" (:func:`operating_point`: per wheel its ObjectiveEval and torque) and
    "slope" (:func:`steepest_slope`: θ* per wheel); None for a part not asked for."""
    op = None
    if "operating" in parts:
        op = jax.vmap(lambda w: _operating_one(objective, soil, w, load, options))(wheels)
    theta = None
    if "slope" in parts:
        theta = _slope_search(soil, wheels, *slope, rounds, options)
    return op, theta


def _operating_dict(ev, torque) -> dict[str, np.ndarray]:
    found = np.asarray(ev.drawbar_reachable)
    nan = np.where(found, 1.0, np.nan)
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


def _slope_inputs(rover: Rover, max_slip: float, n_slips: int, n_theta: int, rounds: int):
    """(weight M g / N [N], the first round's slopes [rad], the inner points of the later
    rounds' brackets, the slips), checked."""
    if not (0.0 < float(max_slip) <= 1.0):
        raise ValueError(f"max_slip = {max_slip!r} is outside the valid range (0, 1]")
    for name, v, lo in (("n_slips", n_slips, 2), ("n_theta", n_theta, 3), ("rounds", rounds, 0)):
        if not isinstance(v, int) or not lo <= v <= 256:
            raise ValueError(f"steepest_slope: {name} = {v!r} is outside the valid range [{lo}, 256]")
    weight = np.asarray(rover.mass * rover.gravity / rover.wheels, float)
    grid, inner = np.linspace(0.0, MAX_SLOPE, n_theta), np.linspace(0, 1, n_theta)[1:-1]
    return weight, grid, inner, np.linspace(0.0, float(max_slip), n_slips)


def _run(runner, objective, soil, batch, load, slope, rounds, parts, options):
    args = (objective, soil, batch, load, slope)
    static = dict(options=options, rounds=rounds, parts=parts)
    return runner(_rover_program, args, static, repr((options, rounds, parts)))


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
    batch, _ = _batch(wheel)
    (ev, torque), _ = _run(runner, objective, soil, batch, load, None, 0, ("operating",), options)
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
    rounds: int = 4,
    runner: Runner = direct_call,
) -> np.ndarray:
    """The steepest slope θ* [rad] each wheel (scalar or 1-D batch) climbs on ``rover``.

    θ* is the largest θ at which DP(s) ≥ M g sin θ / N for some of ``n_slips`` slips
    evenly spaced in [0, ``max_slip``] (``max_slip`` included) under W = M g cos θ / N,
    the model valid there. Found on ``n_theta`` slopes in [0, 89.9°], then ``rounds``
    times on ``n_theta`` slopes across the bracket of the first sign change (the
    bracket shrinks by n_theta + 1 a round: about 3e-4° with the defaults). NaN where
    the wheel does not reach DP ≥ 0 on flat ground; 89.9° when it climbs everything
    searched. The whole search is one compiled program.
    """
    slope = _slope_inputs(rover, max_slip, n_slips, n_theta, rounds)
    load = rover.load(0.0)
    jw.validate_inputs(soil, wheel, load)
    batch, _ = _batch(wheel)
    _, theta = _run(runner, None, soil, batch, load, slope, rounds, ("slope",), options)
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
    rounds: int = 4,
    runner: Runner = direct_call,
) -> dict[str, np.ndarray]:
    """:func:`operating_point` of each wheel under ``load`` with ``drawbar_required``
    [N] (those of ``rover`` on its slope: :meth:`Rover.load`, :meth:`Rover.drawbar_required`)
    and its :func:`steepest_slope` on ``rover`` (``"steepest_slope"`` [rad]), computed
    by one compiled program: the same numbers as the two functions."""
    objective = EnergyAtDrawbar(float(drawbar_required), wheels=rover.wheels)
    inputs = _slope_inputs(rover, max_slip, n_slips, n_theta, rounds)
    jw.validate_inputs(soil, wheel, load)
    jw.validate_inputs(soil, wheel, rover.load(0.0))
    batch, _ = _batch(wheel)
    both = ("operating", "slope")
    (ev, torque), theta = _run(runner, objective, soil, batch, load, inputs, rounds, both, options)
    return _operating_dict(ev, torque) | {"steepest_slope": np.asarray(theta)}
