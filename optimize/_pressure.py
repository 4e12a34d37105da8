"""Gradient search for the wheel design that maximises tractive efficiency.

:func:`optimal_pressure` finds the wheel pressure P_w ∈ [P_min, P_max] that maximises an
objective of :mod:`optimize._objectives` subject to the constraints of
:mod:`optimize._constraints`, in four stages:

1. **Coarse scan.** ``n_scan`` log-spaced pressures across the bounds, evaluated in
   vmapped batches: objective, flags and rigidity of each.
2. **Pieces and starts.** Admissible scan points form runs; a run also ends where the
   model switches between the flexible and the rigid wheel (the rigid cut θ_t = 0.5°,
   where η jumps, Sec 3.1), so the objective is smooth on each run. The local maxima of
   the scan within the runs, best first, are the starts (multi-start: ``n_starts`` of
   them; if there are fewer maxima, the next-best admissible scan points fill in).
3. **Constraint boundaries.** Where a start's run ends inside the bounds, a bisection in
   log P_w between its last admissible scan point and the first inadmissible one
   locates the boundary (``boundary_steps`` halvings of a scan cell) and names the
   constraint that fails beyond it. The admissible interval of each start is thus known.
4. **Gradient ascent.** On u = log P_w (positivity by reparametrisation), one jitted
   optax step (:func:`sign_step`, an Rprop variant, vmapped over the starts) uses the
   exact gradient dη/du from the implicitly differentiated solvers and projects u back
   onto its start's admissible interval. Rprop steps by the sign of the gradient,
   growing the step while the sign holds and halving it when it flips, so it needs no
   learning-rate tuning across objectives whose gradients differ by orders of
   magnitude. The loop stops when no start moves by ``tol`` in u, or after
   ``max_iter`` steps.

The answer is the best admissible point the ascent evaluated. Constraints named at its
interval edge are *active*. When no scan point is admissible, the result says which
constraints fail where and carries no optimum (``valid = False``, ``design = None``).

Model evaluations are counted honestly: one evaluation is one static plus one dynamic
solve at one slip (an objective costs ``objective.cost`` of them); every lane computed
counts, padding included; a value-and-gradient call counts as two evaluations (the
reverse pass through the implicit solves costs less than another forward solve, so this
over-counts).

:func:`optimal_design` runs the same loop jointly over several wheel fields (P_w, D, b,
h) in a log box, with seeded random samples for the starts and the quadratic exterior
penalty of :mod:`optimize._constraints` for the constraints (no box-shaped admissible
set exists there to project onto).
"""

from __future__ import annotations

import collections
import dataclasses
import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any, NamedTuple

import jax
import jax.numpy as jnp
import numpy as np
import optax

from jaxwheel import Load, ModelOptions, Soil, Wheel, cast_tree, common_dtype, validate_inputs

from ._constraints import CONSTRAINTS, admissible, margins, penalty, satisfied, violated
from ._objectives import Objective, ObjectiveEval

DEFAULT_OPTIONS = ModelOptions()

#: Wheel fields the optimisers may vary (all positive: optimised as logarithms).
FIELDS: tuple[str, ...] = ("P_w", "D", "b", "h")

#: Step factors of the sign-based optax step: grow while the gradient keeps its sign,
#: halve when it flips. In one dimension this brackets the stationary point like a
#: bisection on the sign of dη/du, and runs up to a constraint in a few growing steps.
STEP_GROW, STEP_SHRINK = 1.2, 0.5

#: Times each jitted function was traced (a retrace check for tests).
TRACE_COUNTS: collections.Counter[str] = collections.Counter()


class _SignStepState(NamedTuple):
    step: Any
    prev: Any


def sign_step(
    initial: float = 1.0, grow: float = STEP_GROW, shrink: float = STEP_SHRINK, max_step: float = 8.0
) -> optax.GradientTransformation:
    """Rprop without the idle step: an optax transformation for minimisation.

    Per coordinate, the step size s grows by ``grow`` while the gradient keeps its sign
    and shrinks by ``shrink`` when it flips; the update is −s·sign(g), also right after a
    flip (``optax.rprop`` idles one step there and applies the previous direction, which
    delays every move by one iteration). Scale-free: only the sign of g is used, so one
    setting serves objectives whose gradients differ by orders of magnitude.
    """

    def init(params):
        return _SignStepState(
            step=jax.tree_util.tree_map(lambda p: jnp.full_like(p, initial), params),
            prev=jax.tree_util.tree_map(jnp.zeros_like, params),
        )

    def update(grads, state, params=None):
        del params

        def new_step(g, prev, s):
            prod = g * prev
            return jnp.clip(jnp.where(prod > 0, s * grow, jnp.where(prod < 0, s * shrink, s)), 0.0, max_step)

        step = jax.tree_util.tree_map(new_step, grads, state.prev, state.step)
        updates = jax.tree_util.tree_map(lambda g, s: -s * jnp.sign(g), grads, step)
        return updates, _SignStepState(step=step, prev=grads)

    return optax.GradientTransformation(init, update)


# Steps on v = (u − u_start)/scale: the first step is one scale (half a scan cell for
# P_w). Module-level so that the jitted step sees the same transformation every call.
_OPTIMIZER = sign_step()

Progress = Callable[[str, int, int, float | None], None]


# --------------------------------------------------------------------------- jitted core


def _design(wheel: Wheel, u: jax.Array) -> Wheel:
    # Every search works on all of FIELDS (log values); a field held fixed has a
    # degenerate box. So the 1-D pressure search and the joint search share one
    # compilation per objective type, options and dtype.
    return wheel.replace(**{f: jnp.exp(u[i]) for i, f in enumerate(FIELDS)})


@jax.jit(static_argnames=("options",))
def _evaluate_batch(objective, soil, wheel, load, u, options):
    """Objective and constraint data at each row of u (shape (L, 4): log P_w, D, b, h)."""
    TRACE_COUNTS["evaluate_batch"] += 1

    def one(ui):
        ev = objective.evaluate(soil, _design(wheel, ui), load, options)
        return ev, admissible(ev)

    return jax.vmap(one)(u)


def _neg_merit(v, u_ref, scale, objective, soil, wheel, load, weight, options):
    u = u_ref + scale * v
    ev = objective.evaluate(soil, _design(wheel, u), load, options)
    # Outside the admissible set the value can be NaN; it is replaced by 0 there so the
    # penalty alone steers. The core computes such lanes on finite placeholders, so the
    # zero cotangent stays finite.
    value = jnp.where(jnp.isfinite(ev.value), ev.value, 0.0)
    merit = value - weight * penalty(ev)
    return -merit, (ev, admissible(ev))


@jax.jit(static_argnames=("options",))
def _ascent_step(v, opt_state, u_ref, scale, v_lo, v_hi, objective, soil, wheel, load, weight, options):
    """One projected optax step for every start (rows of v), value and gradient at v."""
    TRACE_COUNTS["ascent_step"] += 1

    def f(vi, ui, si):
        return _neg_merit(vi, ui, si, objective, soil, wheel, load, weight, options)

    (neg, (ev, ok)), grad = jax.vmap(jax.value_and_grad(f, has_aux=True))(v, u_ref, scale)
    # A non-finite gradient (a lane outside every equilibrium) must not turn the iterate
    # into NaN: that lane then holds still.
    grad = jnp.where(jnp.isfinite(grad), grad, 0.0)
    updates, opt_state = jax.vmap(_OPTIMIZER.update)(grad, opt_state, v)
    v_new = jnp.clip(optax.apply_updates(v, updates), v_lo, v_hi)  # projection
    return v_new, opt_state, -neg, grad, ev, ok


# --------------------------------------------------------------------------- result


@dataclasses.dataclass(frozen=True)
class OptimumResult:
    """Outcome of a design search. SI units (Pa, m); objectives are η [-].

    Attributes:
        objective_name: ``eta_at_slip``, ``mean_eta_over_band`` or ``eta_at_drawbar``.
        objective_description: the objective in words, with its parameters.
        torque: the torque reading used (``"paper"`` or ``"tread"``).
        fields: the wheel fields optimised.
        bounds: field -> (lower, upper) bounds searched.
        valid: an admissible optimum was found. If False, ``design`` and ``objective``
            are None and ``message`` says why.
        design: field -> optimal value (None if not valid).
        objective: objective value at the optimum (None if not valid).
        gradient: field -> d objective / d field at the optimum [1/unit] (non-zero at an
            optimum on a constraint or bound: the objective would improve beyond it).
        operating_slip: the slip of the objective at the optimum (s*, for a drawbar pull).
        iterations: gradient steps taken (the same for every start).
        evaluations: model evaluations spent, all stages (see module docstring).
        active_constraints: constraints (and ``P_w_min``-style bounds, ``rigid_cut``)
            the optimum sits on.
        margins: constraint margins at the optimum (≥ 0 admissible).
        validity: the model's flags at the optimum (constraint -> holds, and ``rigid``).
        starts: the start values of the fields, one row per start.
        history: ``x`` (iterations, starts, fields), ``objective`` (iterations, starts),
            ``admissible`` (iterations, starts), one entry per evaluated iterate.
        scan: ``x`` (points, fields), ``objective``, ``admissible``, ``violated`` (names
            per point) of the coarse stage.
        message: a one-line summary.
    """

    objective_name: str
    objective_description: str
    torque: str
    fields: tuple[str, ...]
    bounds: dict[str, tuple[float, float]]
    valid: bool
    design: dict[str, float] | None
    objective: float | None
    gradient: dict[str, float] | None
    operating_slip: float | None
    iterations: int
    evaluations: int
    active_constraints: tuple[str, ...]
    margins: dict[str, float] | None
    validity: dict[str, bool] | None
    starts: np.ndarray
    history: dict[str, np.ndarray]
    scan: dict[str, Any]
    message: str

    @property
    def P_w_opt(self) -> float | None:
        """The optimal wheel pressure [Pa], or None when no admissible design exists."""
        return None if self.design is None else self.design.get("P_w")

    def to_json(self) -> dict[str, Any]:
        """The ``jaxwheel-optimum/1`` record (JSON-ready: None and non-finite numbers
        become null)."""
        return _json_ready(
            {
                "schema": "jaxwheel-optimum/1",
                "P_w_opt": self.P_w_opt,
                "objective": self.objective,
                "objective_name": self.objective_name,
                "objective_description": self.objective_description,
                "iterations": self.iterations,
                "evaluations": self.evaluations,
                "active_constraints": list(self.active_constraints),
                "valid": self.valid,
                "torque": self.torque,
                "design": self.design,
                "gradient": self.gradient,
                "operating_slip": self.operating_slip,
                "bounds": {k: list(v) for k, v in self.bounds.items()},
                "margins": self.margins,
                "message": self.message,
            }
        )


def _json_ready(x):
    if isinstance(x, dict):
        return {k: _json_ready(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_json_ready(v) for v in x]
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


# --------------------------------------------------------------------------- helpers


def _no_optimum(common: dict, evaluations: int, n_fields: int, message: str) -> OptimumResult:
    """The result when no design in the bounds is admissible: flags and a message, no number."""
    return OptimumResult(
        **common,
        valid=False,
        design=None,
        objective=None,
        gradient=None,
        operating_slip=None,
        iterations=0,
        evaluations=evaluations,
        active_constraints=(),
        margins=None,
        validity=None,
        starts=np.zeros((0, n_fields)),
        history={},
        message=message,
    )


def _prepare(soil, wheel, load, objective, options, torque):
    if not hasattr(objective, "evaluate") or not hasattr(objective, "cost"):
        raise TypeError(f"objective must be one of optimize's objectives, got {type(objective).__name__}")
    validate_inputs(soil, wheel, load, None)
    if wheel.rigid:
        raise ValueError("wheel.rigid = True: a rigid wheel has no pressure P_w to optimise")
    for name, tree in (("soil", soil), ("wheel", wheel), ("load", load)):
        for leaf in jax.tree_util.tree_leaves(tree):
            if np.ndim(leaf) != 0:
                raise ValueError(f"{name} must have scalar fields (one design), got shape {np.shape(leaf)}")
    if torque is not None:
        options = dataclasses.replace(options, torque=torque)
    dtype = common_dtype(soil, wheel, load)
    return (
        cast_tree(soil, dtype),
        cast_tree(wheel, dtype),
        cast_tree(load, dtype),
        cast_tree(objective, dtype),
        options,
        dtype,
    )


def _check_bounds(name: str, lo: float, hi: float) -> tuple[float, float]:
    lo, hi = float(lo), float(hi)
    if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 < lo < hi):
        raise ValueError(f"bounds for {name} = ({lo!r}, {hi!r}): need finite 0 < lower < upper")
    return lo, hi


class _Batcher:
    """Evaluates rows of u in fixed-size batches (one compilation), counting lanes."""

    def __init__(self, lanes, objective, soil, wheel, load, fields, options, dtype):
        self.lanes = lanes
        self.args = (objective, soil, wheel, load)
        self.fields = fields
        self.index = [FIELDS.index(f) for f in fields]
        self.base = np.log([float(getattr(wheel, f)) for f in FIELDS])
        self.options = options
        self.dtype = dtype
        self.lanes_computed = 0

    def full(self, u: np.ndarray, fill: np.ndarray | None = None) -> np.ndarray:
        """Rows of the optimised fields embedded in rows of all FIELDS."""
        u = np.asarray(u, float).reshape(-1, len(self.fields))
        out = np.tile(self.base if fill is None else fill, (u.shape[0], 1))
        out[:, self.index] = u
        return out

    def __call__(self, u: np.ndarray) -> tuple[ObjectiveEval, np.ndarray]:
        u = self.full(u)
        n = u.shape[0]
        pad = (-n) % self.lanes
        if pad:
            u = np.concatenate([u, np.repeat(u[-1:], pad, axis=0)])
        outs = []
        for k in range(0, u.shape[0], self.lanes):
            chunk = jnp.asarray(u[k : k + self.lanes], self.dtype)
            outs.append(_evaluate_batch(*self.args, chunk, options=self.options))
            self.lanes_computed += self.lanes
        ev, ok = jax.tree_util.tree_map(lambda *xs: np.concatenate([np.asarray(x) for x in xs])[:n], *outs)
        return ev, ok


def _ascent(
    batcher: _Batcher,
    u_start: np.ndarray,
    u_lo: np.ndarray,
    u_hi: np.ndarray,
    scale: np.ndarray,
    weight: float,
    max_iter: int,
    tol: float,
    callback: Progress | None,
):
    """The projected optax loop, all starts together. Returns the history.

    ``u_start``, ``u_lo``, ``u_hi`` and ``scale`` have one row per start and one column
    per optimised field; the fixed fields ride along with a zero-width box.
    """
    objective, soil, wheel, load = batcher.args
    dtype = batcher.dtype
    idx = batcher.index
    K = u_start.shape[0]
    full_ref = batcher.full(u_start)
    full_scale = batcher.full(scale, fill=np.ones(len(FIELDS)))
    full_vlo = batcher.full((u_lo - u_start) / scale, fill=np.zeros(len(FIELDS)))
    full_vhi = batcher.full((u_hi - u_start) / scale, fill=np.zeros(len(FIELDS)))
    v = jnp.zeros((K, len(FIELDS)), dtype)
    u_ref, sc = jnp.asarray(full_ref, dtype), jnp.asarray(full_scale, dtype)
    v_lo, v_hi = jnp.asarray(full_vlo, dtype), jnp.asarray(full_vhi, dtype)
    state = jax.vmap(_OPTIMIZER.init)(v)
    w = jnp.asarray(weight, dtype)
    hist = collections.defaultdict(list)
    for it in range(max_iter):
        v_new, state, merit, grad, ev, ok = _ascent_step(
            v, state, u_ref, sc, v_lo, v_hi, objective, soil, wheel, load, w, options=batcher.options
        )
        hist["u"].append(np.asarray(u_ref + sc * v)[:, idx])
        hist["value"].append(np.asarray(ev.value))
        hist["ok"].append(np.asarray(ok))
        hist["grad_u"].append((-np.asarray(grad) / full_scale)[:, idx])  # d merit / du
        hist["ev"].append(jax.tree_util.tree_map(np.asarray, ev))
        move = float(np.max(np.abs(np.asarray(v_new - v) * full_scale)))
        v = v_new
        if callback is not None:
            vals = np.where(hist["ok"][-1], hist["value"][-1], -np.inf)
            callback("ascent", it + 1, max_iter, float(np.max(vals)) if np.isfinite(vals).any() else None)
        # Sign steps never idle, so a quiet step means converged, or pinned on a bound
        # by the projection.
        if move < tol:
            break
    return {k: (np.stack(x) if k != "ev" else x) for k, x in hist.items()}


def _runs(ok: np.ndarray, rigid: np.ndarray) -> list[tuple[int, int]]:
    """Maximal index ranges [a, b] of admissible points with one rigidity."""
    runs, a = [], None
    for j in range(len(ok)):
        if ok[j] and a is not None and rigid[j] == rigid[a]:
            continue
        if a is not None:
            runs.append((a, j - 1))
            a = None
        if ok[j]:
            a = j
    if a is not None:
        runs.append((a, len(ok) - 1))
    return runs


def _spans(x: np.ndarray, mask: np.ndarray) -> list[tuple[float, float]]:
    out, a = [], None
    for j, m in enumerate(mask):
        if m and a is None:
            a = j
        if not m and a is not None:
            out.append((float(x[a]), float(x[j - 1])))
            a = None
    if a is not None:
        out.append((float(x[a]), float(x[-1])))
    return out


def _index(tree, i):
    return jax.tree_util.tree_map(lambda x: np.asarray(x)[i], tree)


def _scalar_dict(d: Mapping[str, Any]) -> dict:
    return {k: (bool(v) if np.asarray(v).dtype == bool else float(v)) for k, v in d.items()}


# --------------------------------------------------------------------------- P_w search


def optimal_pressure(
    soil: Soil,
    wheel: Wheel,
    load: Load,
    objective: Objective,
    bounds: tuple[float, float] = (1.0e3, 2.0e4),
    *,
    options: ModelOptions = DEFAULT_OPTIONS,
    torque: str | None = None,
    n_scan: int = 32,
    n_starts: int = 2,
    boundary_steps: int = 16,
    max_iter: int = 100,
    tol: float = 1e-5,
    callback: Progress | None = None,
) -> OptimumResult:
    """The wheel pressure P_w ∈ ``bounds`` [Pa] that maximises ``objective``.

    See the module docstring for the method (coarse scan, pieces split at the rigid cut,
    bisection to the constraint boundaries, projected multi-start optax ascent on
    log P_w with exact implicit gradients).

    Args:
        soil, wheel, load: the case (scalar fields, SI units); ``wheel.P_w`` is ignored.
        objective: :class:`EtaAtSlip`, :class:`MeanEtaOverBand` or :class:`EtaAtDrawbar`.
        bounds: (P_min, P_max) [Pa], 0 < P_min < P_max.
        options: model options; ``torque`` overrides ``options.torque`` if given.
        n_scan: coarse scan points (≥ 4), log-spaced across the bounds.
        n_starts: starts of the gradient loop (≥ 1).
        boundary_steps: bisection steps per constraint boundary (a scan cell / 2^steps).
        max_iter: most gradient steps.
        tol: the loop stops when every start moves less than this in log P_w.
        callback: ``callback(stage, done, total, best)`` for progress lines
            (stages ``"scan"``, ``"boundaries"``, ``"ascent"``).

    Returns:
        An :class:`OptimumResult`; ``result.P_w_opt`` is None when no admissible design
        exists in the bounds.

    >>> import jaxwheel as jw
    >>> from optimize import EtaAtSlip, optimal_pressure
    >>> soil, wheels, load = jw.paper_case()
    >>> res = optimal_pressure(soil, wheels[2], load, EtaAtSlip(0.2), (3e3, 1e4), torque="tread")
    >>> res.valid and 3e3 < res.P_w_opt < 1e4
    True
    """
    p_lo, p_hi = _check_bounds("P_w", *bounds)
    for name, v, lo in (
        ("n_scan", n_scan, 4),
        ("n_starts", n_starts, 1),
        ("boundary_steps", boundary_steps, 1),
    ):
        if not isinstance(v, int) or not lo <= v <= 4096:
            raise ValueError(f"optimal_pressure: {name} = {v!r} is outside the valid range [{lo}, 4096]")
    soil, wheel, load, objective, options, dtype = _prepare(soil, wheel, load, objective, options, torque)
    fields = ("P_w",)
    lanes = 2 * n_starts
    batch = _Batcher(lanes, objective, soil, wheel, load, fields, options, dtype)
    cost = objective.cost

    # 1. Coarse scan.
    u_scan = np.linspace(math.log(p_lo), math.log(p_hi), n_scan)
    ev_scan, ok_scan = batch(u_scan[:, None])
    if callback is not None:
        callback("scan", n_scan, n_scan, None)
    value_scan = np.asarray(ev_scan.value)
    rigid_scan = np.asarray(ev_scan.rigid)
    names_scan = [violated(ev_scan, j) for j in range(n_scan)]
    scan = {
        "x": np.exp(u_scan)[:, None],
        "objective": value_scan,
        "admissible": ok_scan,
        "rigid": rigid_scan,
        "violated": names_scan,
    }
    common = dict(
        objective_name=objective.name,
        objective_description=objective.describe(),
        torque=options.torque,
        fields=fields,
        bounds={"P_w": (p_lo, p_hi)},
        scan=scan,
    )

    runs = _runs(ok_scan, rigid_scan)
    if not runs:
        fails: dict[str, list] = {}
        for name in list(CONSTRAINTS) + ["objective_undefined"]:
            mask = np.array([name in n for n in names_scan])
            if mask.any():
                fails[name] = _spans(np.exp(u_scan), mask)
        parts = [
            f"{k} fails for P_w in " + ", ".join(f"[{a:.4g}, {b:.4g}]" for a, b in v)
            for k, v in fails.items()
        ]
        return _no_optimum(
            common,
            batch.lanes_computed * cost,
            1,
            f"no admissible design for P_w in [{p_lo:.4g}, {p_hi:.4g}] Pa "
            f"(scan of {n_scan} points): " + "; ".join(parts),
        )

    # 2. Starts: local maxima of the scan within each run, best first.
    run_of = {j: r for r in runs for j in range(r[0], r[1] + 1)}
    maxima = [
        j
        for (a, b) in runs
        for j in range(a, b + 1)
        if (j == a or value_scan[j] >= value_scan[j - 1]) and (j == b or value_scan[j] >= value_scan[j + 1])
    ]
    order = sorted(maxima, key=lambda j: -value_scan[j])
    rest = sorted((j for j in run_of if j not in maxima), key=lambda j: -value_scan[j])
    chosen = (order + rest)[:n_starts]
    chosen += [chosen[0]] * (n_starts - len(chosen))  # too few admissible points: repeat

    # 3. Constraint boundaries of the runs that hold a start.
    edges: dict[tuple[int, int], tuple[float, tuple[str, ...]]] = {}
    needed = []
    for j in chosen:
        a, b = run_of[j]
        if a == 0:
            edges[(a, -1)] = (u_scan[0], ("P_w_min",))
        else:
            needed.append((a, a - 1))
        if b == n_scan - 1:
            edges[(b, +1)] = (u_scan[-1], ("P_w_max",))
        else:
            needed.append((b, b + 1))
    needed = list(dict.fromkeys(needed))
    if needed:
        inside = np.array([u_scan[i] for i, _ in needed])
        outside = np.array([u_scan[o] for _, o in needed])
        piece = np.array([rigid_scan[i] for i, _ in needed])
        out_ev = [_index(ev_scan, o) for _, o in needed]
        for step in range(boundary_steps):
            mid = 0.5 * (inside + outside)
            ev_mid, ok_mid = batch(mid[:, None])
            good = ok_mid & (np.asarray(ev_mid.rigid) == piece)
            for k in np.nonzero(~good)[0]:
                out_ev[k] = _index(ev_mid, k)
            inside = np.where(good, mid, inside)
            outside = np.where(good, outside, mid)
            if callback is not None:
                callback("boundaries", step + 1, boundary_steps, None)
        for k, (i, o) in enumerate(needed):
            names = violated(out_ev[k])
            if not names and bool(np.asarray(out_ev[k].rigid)) != bool(piece[k]):
                names = ["rigid_cut"]
            edges[(i, 1 if o > i else -1)] = (float(inside[k]), tuple(names))

    lo_edge = [edges[(run_of[j][0], -1)] for j in chosen]
    hi_edge = [edges[(run_of[j][1], +1)] for j in chosen]
    u_lo = np.array([[e[0]] for e in lo_edge])
    u_hi = np.array([[e[0]] for e in hi_edge])
    u_start = np.clip(np.array([[u_scan[j]] for j in chosen]), u_lo, u_hi)

    # 4. Projected multi-start ascent. Step scale: half a scan cell in log P_w.
    cell = (u_scan[-1] - u_scan[0]) / (n_scan - 1)
    scale = np.full((n_starts, 1), 0.5 * cell)
    hist = _ascent(batch, u_start, u_lo, u_hi, scale, 0.0, max_iter, tol, callback)
    iterations = hist["u"].shape[0]
    evaluations = (batch.lanes_computed + 2 * iterations * n_starts) * cost

    value = np.where(hist["ok"], hist["value"], -np.inf)
    if not np.isfinite(value).any():  # the ascent met no admissible point (cannot
        # happen with admissible starts, kept as a guard): report the failure.
        return OptimumResult(
            **common,
            valid=False,
            design=None,
            objective=None,
            gradient=None,
            operating_slip=None,
            iterations=iterations,
            evaluations=evaluations,
            active_constraints=(),
            margins=None,
            validity=None,
            starts=np.exp(u_start),
            history=_public_history(hist),
            message="the gradient loop met no admissible design",
        )
    it, k = np.unravel_index(np.argmax(value), value.shape)
    u_best = hist["u"][it, k, 0]
    ev_best = _index(hist["ev"][it], k)
    atol = max(10 * tol, 1e-9)
    active: list[str] = []
    if abs(u_best - u_lo[k, 0]) <= atol:
        active += lo_edge[k][1]
    if abs(u_best - u_hi[k, 0]) <= atol:
        active += hi_edge[k][1]
    p_best = float(math.exp(u_best))
    grad_u = float(hist["grad_u"][it, k, 0])
    flags = _scalar_dict(satisfied(ev_best))
    flags["rigid"] = bool(ev_best.rigid)
    obj = float(ev_best.value)
    on = f"; on {', '.join(active)}" if active else ""
    return OptimumResult(
        **common,
        valid=True,
        design={"P_w": p_best},
        objective=obj,
        gradient={"P_w": grad_u / p_best},
        operating_slip=float(ev_best.slip),
        iterations=iterations,
        evaluations=evaluations,
        active_constraints=tuple(dict.fromkeys(active)),
        margins=_scalar_dict(margins(ev_best)),
        validity=flags,
        starts=np.exp(u_start),
        history=_public_history(hist),
        message=f"{objective.name} = {obj:.6g} at P_w = {p_best:.6g} Pa{on}",
    )


def _public_history(hist) -> dict[str, np.ndarray]:
    if not hist:
        return {}
    return {"x": np.exp(hist["u"]), "objective": hist["value"], "admissible": hist["ok"]}


# --------------------------------------------------------------------------- joint search


def optimal_design(
    soil: Soil,
    wheel: Wheel,
    load: Load,
    objective: Objective,
    bounds: Mapping[str, tuple[float, float]],
    *,
    options: ModelOptions = DEFAULT_OPTIONS,
    torque: str | None = None,
    n_samples: int = 64,
    n_starts: int = 2,
    seed: int = 0,
    penalty_weight: float = 100.0,
    max_iter: int = 100,
    tol: float = 1e-5,
    active_tol: float = 1e-3,
    callback: Progress | None = None,
) -> OptimumResult:
    """Maximise ``objective`` jointly over several wheel fields within a box.

    Fields (any of ``P_w``, ``D``, ``b``, ``h``; SI units) are optimised as logarithms,
    projected onto the box ``bounds``. Starts: the best admissible of ``n_samples``
    log-uniform random designs (``numpy.random.default_rng(seed)``). Constraints: the
    quadratic exterior penalty ``penalty_weight`` × Σ min(0, m_i)² on the margins of
    :mod:`optimize._constraints`; only admissible iterates are candidates, so the
    answer is admissible, but on a curved constraint it lies within about one final
    step (≈ ``tol`` in log units) inside it. A constraint is named active when its
    margin is below ``active_tol``; a bound when the optimum sits on it.

    Args:
        soil, wheel, load: the case; fields of ``wheel`` not in ``bounds`` stay fixed.
        objective: one of :mod:`optimize._objectives`.
        bounds: field -> (lower, upper), 0 < lower < upper.
        options, torque: model options (``torque`` overrides).
        n_samples, n_starts, seed: the random start stage.
        penalty_weight: ρ of the exterior penalty (η is O(1), margins dimensionless).
        max_iter, tol: the optax loop (stop when every start moves < ``tol`` in log).
        active_tol: margin below which a constraint counts as active.
        callback: progress callback, as in :func:`optimal_pressure`.
    """
    if not bounds:
        raise ValueError("optimal_design: bounds must name at least one field of " + str(FIELDS))
    fields = tuple(f for f in FIELDS if f in bounds)
    unknown = sorted(set(bounds) - set(FIELDS))
    if unknown:
        raise ValueError(f"optimal_design: bounds name unknown fields {unknown}; valid: {FIELDS}")
    box = {f: _check_bounds(f, *bounds[f]) for f in fields}
    for name, v, lo in (("n_samples", n_samples, 1), ("n_starts", n_starts, 1)):
        if not isinstance(v, int) or not lo <= v <= 100000:
            raise ValueError(f"optimal_design: {name} = {v!r} is outside the valid range [{lo}, 100000]")
    soil, wheel, load, objective, options, dtype = _prepare(soil, wheel, load, objective, options, torque)
    lanes = 2 * n_starts
    batch = _Batcher(lanes, objective, soil, wheel, load, fields, options, dtype)
    cost = objective.cost
    lo = np.log([box[f][0] for f in fields])
    hi = np.log([box[f][1] for f in fields])
    rng = np.random.default_rng(seed)
    u_s = lo + (hi - lo) * rng.random((n_samples, len(fields)))
    ev_s, ok_s = batch(u_s)
    if callback is not None:
        callback("scan", n_samples, n_samples, None)
    value_s = np.asarray(ev_s.value)
    names_s = [violated(ev_s, j) for j in range(n_samples)]
    scan = {"x": np.exp(u_s), "objective": value_s, "admissible": ok_s, "violated": names_s}
    common = dict(
        objective_name=objective.name,
        objective_description=objective.describe(),
        torque=options.torque,
        fields=fields,
        bounds=box,
        scan=scan,
    )
    good = np.nonzero(ok_s)[0]
    if good.size == 0:
        counts = collections.Counter(n for ns in names_s for n in ns)
        return _no_optimum(
            common,
            batch.lanes_computed * cost,
            len(fields),
            f"no admissible design among {n_samples} samples of the box: "
            + ", ".join(f"{k} fails at {v}" for k, v in counts.items()),
        )
    chosen = list(good[np.argsort(-value_s[good])][:n_starts])
    chosen += [chosen[0]] * (n_starts - len(chosen))
    u_start = u_s[chosen]
    scale = np.tile((hi - lo) / 8.0, (n_starts, 1))
    hist = _ascent(
        batch, u_start, np.tile(lo, (n_starts, 1)), np.tile(hi, (n_starts, 1)), scale, penalty_weight,
        max_iter, tol, callback,
    )  # fmt: skip
    iterations = hist["u"].shape[0]
    evaluations = (batch.lanes_computed + 2 * iterations * n_starts) * cost
    value = np.where(hist["ok"], hist["value"], -np.inf)
    it, k = np.unravel_index(np.argmax(value), value.shape)
    if not np.isfinite(value[it, k]):
        raise AssertionError("unreachable: the starts are admissible")  # pragma: no cover
    u_best = hist["u"][it, k]
    ev_best = _index(hist["ev"][it], k)
    active = []
    for i, f in enumerate(fields):
        if abs(u_best[i] - lo[i]) <= max(10 * tol, 1e-9):
            active.append(f"{f}_min")
        if abs(u_best[i] - hi[i]) <= max(10 * tol, 1e-9):
            active.append(f"{f}_max")
    m = _scalar_dict(margins(ev_best))
    active += [name for name in CONSTRAINTS if name != "dynamic_equilibrium" and m[name] < active_tol]
    x_best = np.exp(u_best)
    design = {f: float(x_best[i]) for i, f in enumerate(fields)}
    grad = {f: float(hist["grad_u"][it, k, i] / x_best[i]) for i, f in enumerate(fields)}
    flags = _scalar_dict(satisfied(ev_best))
    flags["rigid"] = bool(ev_best.rigid)
    obj = float(ev_best.value)
    return OptimumResult(
        **common,
        valid=True,
        design=design,
        objective=obj,
        gradient=grad,
        operating_slip=float(ev_best.slip),
        iterations=iterations,
        evaluations=evaluations,
        active_constraints=tuple(active),
        margins=m,
        validity=flags,
        starts=np.exp(u_start),
        history=_public_history(hist),
        message=f"{objective.name} = {obj:.6g} at "
        + ", ".join(f"{f} = {v:.6g}" for f, v in design.items())
        + (f"; on {', '.join(active)}" if active else ""),
    )


def objective_curve(
    soil: Soil,
    wheel: Wheel,
    load: Load,
    objective: Objective,
    pressures: Sequence[float],
    *,
    options: ModelOptions = DEFAULT_OPTIONS,
    torque: str | None = None,
    lanes: int = 4,
) -> dict[str, np.ndarray]:
    """The objective and the constraint flags at each pressure [Pa] (for plots, checks).

    Returns arrays ``P_w``, ``objective``, ``admissible``, ``rigid`` and one boolean
    array per constraint name (True: holds).
    """
    soil, wheel, load, objective, options, dtype = _prepare(soil, wheel, load, objective, options, torque)
    batch = _Batcher(lanes, objective, soil, wheel, load, ("P_w",), options, dtype)
    p = np.asarray(pressures, float)
    if p.ndim != 1 or not np.all(p > 0):
        raise ValueError("objective_curve: pressures must be a 1-D vector of positive values [Pa]")
    ev, ok = batch(np.log(p)[:, None])
    out = {"P_w": p, "objective": np.asarray(ev.value), "admissible": ok, "rigid": np.asarray(ev.rigid)}
    out.update({k: np.asarray(v) for k, v in satisfied(ev).items()})
    return out
