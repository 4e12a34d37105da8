"""The rover figures' search, as one compiled loop (:func:`rover_program`).

:func:`optimize.rover_figures`, :func:`optimize.operating_point` and
:func:`optimize.steepest_slope` are one program whose loop evaluates one traced copy of
the dynamic solve (a batch of ``lanes`` slips at one load) an iteration: the points
known beforehand (a sweep table, the operating root's scan), the operating root's
Illinois points (:func:`jaxwheel.first_root`'s steps, the same points in the same
order), then the slope search (a grid of slopes, then bisections of the bracket of its
first sign change). A stored executable loads in time proportional to its HLO, so one
copy of the model is the program's warm-start cost (docs/development.md, "The rover
figures are one loop over one copy of the model").
"""

from __future__ import annotations

import dataclasses
import math

import jax
import jax.numpy as jnp
import numpy as np

import jaxwheel as jw
from jaxwheel import Load

from ._objectives import drawbar_record

#: Largest slope searched [rad] (89.9°: the load W = M g cos θ / N stays positive).
MAX_SLOPE = math.radians(89.9)


def _tree_where(c, t, f):
    return jax.tree_util.tree_map(lambda a, b: jnp.where(c, a, b), t, f)


def _pick(tree, i):
    return jax.tree_util.tree_map(lambda x: x[i], tree)


def _illinois_point(a, b, ga, gb):
    """The next point of an Illinois step in [a, b] (``_solver.bracket.refine``)."""
    den = gb - ga
    x = jnp.where(den > 0, b - gb * (b - a) / jnp.where(den > 0, den, 1.0), 0.5 * (a + b))
    return jnp.clip(x, jnp.minimum(a, b), jnp.maximum(a, b))


def _illinois_update(bracket, x, gx, ix):
    """The bracket (a, b, g(a), g(b), last, found, i(a), i(b)) after the evaluation g(x) =
    ``gx``, ``ix`` naming where that evaluation is kept (``_solver.bracket.refine``: the
    end kept twice in a row has its residual halved)."""
    a, b, ga, gb, last, found, ia, ib = bracket
    up = gx >= 0
    return (
        jnp.where(up, a, x),
        jnp.where(up, x, b),
        jnp.where(up, jnp.where(last == 1, 0.5 * ga, ga), gx),
        jnp.where(up, gx, jnp.where(last == -1, 0.5 * gb, gb)),
        jnp.where(up, 1, -1),
        found,
        jnp.where(up, ia, ix),
        jnp.where(up, ix, ib),
    )


def _first_cell(xs, gs, last):
    """The bracket of the scan's first cell with g(a) < 0 ≤ g(b), its ends named by their
    scan index (``_solver.bracket.first_cell``)."""
    nonneg = gs >= 0
    first = jnp.argmax(nonneg)
    i0 = jnp.maximum(first - 1, 0)
    found = jnp.any(nonneg) & jnp.all(jnp.isfinite(gs))
    return xs[i0], xs[first], gs[i0], gs[first], jnp.zeros_like(last), found, i0, first


@dataclasses.dataclass(frozen=True)
class Plan:
    """The static shape of one rover program (:func:`_figures_one`).

    Each iteration of its loop evaluates ``lanes`` dynamic solves at one load. First, at
    the case load, the points known beforehand (``fixed_rounds`` iterations): the
    ``n_table`` points of a sweep table, then the operating root's ``scan_points`` slips
    evenly spaced on [0, 1]. Then, at the case load, the operating root's
    ``refine_steps`` Illinois points, one an iteration. Then the slope search, at one
    slope's load an iteration: its ``n_slips`` slips at the ``n_theta`` slopes of its
    grid, then at one bisection of the bracket of the first sign change a time. One load
    per iteration keeps the traced model's static state one value, not a choice per lane.
    """

    operating: bool
    slope: bool
    n_table: int = 0
    scan_points: int = 0
    refine_steps: int = 0
    n_slips: int = 0
    n_theta: int = 0
    bisections: int = 0

    @property
    def n_fixed(self) -> int:
        return self.n_table + (self.scan_points if self.operating else 0)

    @property
    def lanes(self) -> int:
        return self.n_slips if self.slope else 1

    @property
    def fixed_rounds(self) -> int:
        return -(-self.n_fixed // self.lanes)

    @property
    def slope_start(self) -> int:
        return self.fixed_rounds + (self.refine_steps if self.operating else 0)

    @property
    def iterations(self) -> int:
        return self.slope_start + (self.n_theta + self.bisections if self.slope else 0)


def _fixed_points(plan: Plan, table_slips, table_betas, dtype):
    """(slips, slip angles) of the fixed rounds' lanes: the table's points, the operating
    scan's (as :func:`jaxwheel.first_root` places them), padded with the last point to
    ``fixed_rounds`` × ``lanes`` (the padding is evaluated and not used)."""
    scan = np.linspace(0.0, 1.0, plan.scan_points) if plan.operating else np.zeros(0)
    s = jnp.concatenate([jnp.asarray(table_slips, dtype), jnp.asarray(scan, dtype)])
    b = jnp.concatenate([jnp.asarray(table_betas, dtype), jnp.zeros(scan.shape, dtype)])
    pad = plan.fixed_rounds * plan.lanes - plan.n_fixed
    return jnp.concatenate([s, jnp.repeat(s[-1:], pad)]), jnp.concatenate([b, jnp.repeat(b[-1:], pad)])


def _bracket_after_grid(margins, grid):
    """The bracket [θ_j, θ_j+1] of the grid's first sign change (margin ≥ 0 then < 0),
    the last cell where there is none; whether the margin is ≥ 0 at θ = 0 and everywhere."""
    ok = margins >= 0
    down = ok[:-1] & ~ok[1:]
    j = jnp.where(down.any(), jnp.argmax(down), grid.shape[0] - 2)
    return grid[j], grid[j + 1], ok[0], ok.all()


def _slope_update(plan: Plan, j, theta, margin, slope_state, grid):
    """The slope search after the margin at θ of its j-th evaluation: stored while on the
    grid, then the grid's bracket, then one bisection of it per evaluation."""
    margins, lo, hi, flat_ok, climbs_all = slope_state
    on_grid = (j >= 0) & (j < plan.n_theta)
    margins = jnp.where(on_grid, margins.at[jnp.clip(j, 0, plan.n_theta - 1)].set(margin), margins)
    after_grid = _bracket_after_grid(margins, grid)
    first = j == plan.n_theta - 1
    bisecting = (j >= plan.n_theta) & (j < plan.n_theta + plan.bisections)
    up = margin >= 0
    lo = jnp.where(first, after_grid[0], jnp.where(bisecting & up, theta, lo))
    hi = jnp.where(first, after_grid[1], jnp.where(bisecting & ~up, theta, hi))
    flat_ok = jnp.where(first, after_grid[2], flat_ok)
    climbs_all = jnp.where(first, after_grid[3], climbs_all)
    return margins, lo, hi, flat_ok, climbs_all


def _lane_inputs(plan: Plan, k, fixed, slope_slips, x):
    """The lanes' slips and slip angles in iteration k, and whether the iteration runs at
    the case load (else at the slope search's): the fixed points, the Illinois point
    ``x`` in every lane, or the slope search's slips (:class:`Plan`)."""
    lanes = plan.lanes
    later = jnp.broadcast_to(x, (lanes,))
    if plan.slope:
        later = jnp.where(k < plan.slope_start, later, slope_slips)
    if plan.fixed_rounds == 0:
        return later, jnp.zeros_like(later), k < plan.slope_start
    idx = jnp.minimum(k, plan.fixed_rounds - 1) * lanes + jnp.arange(lanes)
    in_fixed = k < plan.fixed_rounds
    s = jnp.where(in_fixed, fixed[0][idx], later)
    b = jnp.where(in_fixed, fixed[1][idx], jnp.zeros_like(later))
    return s, b, k < plan.slope_start


def _operating_update(plan: Plan, k, bracket, scan_dp, x, p_dp, dp_req, xs):
    """The operating root's bracket after iteration k (:func:`jaxwheel.first_root`'s
    steps): the scan's first cell once its points are in, then one Illinois step at the
    point ``x`` (drawbar pull ``p_dp``) per later iteration. An end is named by where its
    evaluation is kept: its scan index i, or −1 − j for the j-th Illinois point."""
    cell = _first_cell(xs, scan_dp - dp_req, bracket[4])
    j = k - plan.fixed_rounds
    step = _illinois_update(bracket, x, p_dp - dp_req, -1 - j)
    refining = (j >= 0) & (j < plan.refine_steps)
    return _tree_where(k == plan.fixed_rounds - 1, cell, _tree_where(refining, step, bracket))


def _figures_one(objective, soil, wheel, load, slope, table, plan: Plan, options):
    """One wheel's rover figures as one loop over one traced copy of the dynamic solve
    (a ``plan.lanes``-lane batch an iteration; :class:`Plan`): (ObjectiveEval and torque
    at the operating slip or None, θ* or None, the table's Performance or None).

    The loop carries the brackets' scalars and the evaluations at the case load, row k
    for iteration k (the slope search's iterations write a spare row), so no select over
    a whole Performance is traced in the loop; a bracket end is named by the evaluation
    it is, and picked once after the loop."""
    dtype = jnp.result_type(wheel.D)
    weight, grid, slope_slips = slope if plan.slope else (jnp.ones((), dtype), jnp.zeros(2, dtype), None)
    dp_req = jnp.asarray(objective.DP_required if plan.operating else 0.0, dtype)
    fixed = _fixed_points(plan, *table, dtype) if plan.n_fixed else None
    xs = jnp.asarray(np.linspace(0.0, 1.0, max(plan.scan_points, 2)), dtype)
    scan_at = plan.n_table + np.arange(plan.scan_points)  # the scan's places among the fixed points

    def lanes_at(theta, s, b, at_case):
        # One static solve an iteration, at the iteration's load: a choice between two
        # solved states (the case's and the slope's) traced both into the loop, 21.3k HLO
        # instructions against 19.2k (3 wheels with a 21-slip table).
        w = Load(W=jnp.where(at_case, load.W, weight * jnp.cos(theta)) if plan.slope else load.W)
        st = jw.solve_static(soil, wheel, w, options)
        return jax.vmap(lambda s, b: jw.solve_dynamic(soil, wheel, w, st, s, options, slip_angle=b))(s, b)

    def body(state, k):
        fixed_perf, bracket, slope_state = state
        j = k - plan.slope_start
        _, lo, hi, _, _ = slope_state
        theta = jnp.where(j < plan.n_theta, grid[jnp.clip(j, 0, grid.shape[0] - 1)], 0.5 * (lo + hi))
        x = _illinois_point(*bracket[:4])
        s, b, at_case = _lane_inputs(plan, k, fixed, slope_slips, x)
        perf = lanes_at(theta, s, b, at_case)
        if plan.n_fixed:
            row = jnp.minimum(k, plan.slope_start)  # the slope search's rounds: the spare row
            fixed_perf = jax.tree_util.tree_map(lambda t, v: t.at[row].set(v), fixed_perf, perf)
        if plan.operating:
            scan_dp = fixed_perf.DP.reshape(-1)[scan_at]
            bracket = _operating_update(plan, k, bracket, scan_dp, x, perf.DP[0], dp_req, xs)
        if plan.slope:
            dp = jnp.where(perf.valid[: plan.n_slips], perf.DP[: plan.n_slips], -jnp.inf)
            margin = jnp.max(dp) - weight * jnp.sin(theta)
            slope_state = _slope_update(plan, j, theta, margin, slope_state, grid)
        return (fixed_perf, bracket, slope_state), None

    shapes = jax.eval_shape(lambda: lanes_at(grid[0], xs[:1], xs[:1], jnp.ones((), bool)))
    rows = plan.slope_start + 1 if plan.n_fixed else 0
    fixed_perf = jax.tree_util.tree_map(
        lambda t: jnp.zeros((rows, plan.lanes, *t.shape[1:]), t.dtype), shapes
    )
    zero, none = jnp.zeros((), dtype), jnp.zeros((), int)
    bracket = (zero, zero, zero, zero, none, jnp.zeros((), bool), none, none)
    false = jnp.zeros((), bool)
    slope_state = (jnp.zeros(max(plan.n_theta, 2), dtype), zero, zero, false, false)
    state, _ = jax.lax.scan(body, (fixed_perf, bracket, slope_state), jnp.arange(plan.iterations))
    return _figures_results(objective, wheel, load, state, plan, dp_req, xs)


def _figures_results(objective, wheel, load, state, plan: Plan, dp_req, xs):
    """(operating point, θ*, table) from the loop's final state (:func:`_figures_one`)."""
    fixed_perf, (a, b, ga, gb, _, found, ia, ib), (_, lo, _, flat_ok, climbs_all) = state
    # Every evaluation at the case load, flat: fixed point i at i, Illinois point j at
    # (fixed_rounds + j) · lanes (lane 0 of its row).
    flat = jax.tree_util.tree_map(lambda t: t.reshape(-1, *t.shape[2:]), fixed_perf)
    op = theta = table = None
    if plan.operating:
        i_hi = plan.n_table + plan.scan_points - 1  # s = 1, the scan's last point
        p_hi = _pick(flat, i_hi)
        lower = jnp.abs(ga) < jnp.abs(gb)
        end = jnp.where(lower, ia, ib)  # scan index i ≥ 0, or the Illinois point −1 − i
        at = jnp.where(end >= 0, plan.n_table + end, (plan.fixed_rounds - 1 - end) * plan.lanes)
        s_star = jnp.where(found, jnp.where(lower, a, b), xs[-1])
        p = _pick(flat, jnp.where(found, at, i_hi))
        static_case = p_hi.static  # the static solve at the case load (unmasked), as every fixed point's
        ev = drawbar_record(static_case, wheel, load, s_star, found, p, p_hi.DP - dp_req, objective.wheels)
        op = dataclasses.replace(ev, energy_J_per_m=objective.wheels * ev.energy_J_per_m), p.T
    if plan.slope:
        theta = jnp.where(~flat_ok, jnp.nan, jnp.where(climbs_all, MAX_SLOPE, lo))
    if plan.n_table:
        table = jax.tree_util.tree_map(lambda t: t[: plan.n_table], flat)
        table = dataclasses.replace(table, static=table.static.masked())  # as the public sweep
    return op, theta, table


@jw.jit(static_argnames=("options", "plan"))
def rover_program(objective, soil, wheels, load, slope, table, *, options, plan):
    """The rover figures of a batch of wheels as one program (:func:`_figures_one` per
    wheel): per wheel its operating point (ObjectiveEval, torque), θ* and table; None for
    a part ``plan`` leaves out."""
    return jax.vmap(lambda w: _figures_one(objective, soil, w, load, slope, table, plan, options))(wheels)
