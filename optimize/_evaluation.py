"""The one compiled objective program of the searches: inputs, design vectors, batches.

Every search works on all of :data:`FIELDS` as logarithms u (a field held fixed has a
degenerate box), so the 1-D pressure search and the joint search share one compilation
per objective type, options, dtype and lane count. Every stage (the scan, the boundary
bisection, the ascent) runs the same program, :func:`_merit_and_gradient`: the value and
exact gradient of the merit with the objective's data, at one row of u per lane, run
through the search's ``runner`` (:data:`jaxwheel.Runner`; the CLI's keeps the compiled
program between runs). A stage that needs no gradient still computes it: it shares the
stages' one compilation, and a lane costs milliseconds.

Model evaluations are counted honestly: every lane computed counts, padding included,
and a lane is a value and a gradient, counted as two evaluations (the reverse pass
through the implicit solves costs less than another forward solve, so this
over-counts; see :mod:`optimize._search1d`).
"""

from __future__ import annotations

import collections
import dataclasses
import math
from collections.abc import Callable

import jax
import jax.numpy as jnp
import numpy as np

import jaxwheel as jw
from jaxwheel import ModelOptions, Runner, Wheel, cast_tree, common_dtype, direct_call, validate_inputs

from ._constraints import admissible, penalty
from ._objectives import ObjectiveEval

DEFAULT_OPTIONS = ModelOptions()

#: Wheel fields the optimisers may vary (all positive: optimised as logarithms).
FIELDS: tuple[str, ...] = ("P_w", "D", "b", "h")

#: Times each jitted function was traced (a retrace check for tests).
TRACE_COUNTS: collections.Counter[str] = collections.Counter()

#: ``callback(stage, done, total, best)``: progress of a search.
Progress = Callable[[str, int, int, float | None], None]


def design(wheel: Wheel, u: jax.Array) -> Wheel:
    """The wheel with every field of :data:`FIELDS` set to exp(u[i])."""
    return wheel.replace(**{f: jnp.exp(u[i]) for i, f in enumerate(FIELDS)})


def _neg_merit(v, u_ref, scale, objective, soil, wheel, load, limits, weight, options):
    u = u_ref + scale * v
    ev = objective.evaluate(soil, design(wheel, u), load, options)
    ev = dataclasses.replace(ev, max_sinkage=limits[0], max_slip=limits[1])
    # Outside the admissible set the score can be NaN; it is replaced by 0 there so the
    # penalty alone steers. The core computes such lanes on finite placeholders, so the
    # zero cotangent stays finite.
    value = jnp.where(jnp.isfinite(ev.score), ev.score, 0.0)
    merit = value - weight * penalty(ev)
    return -merit, (ev, admissible(ev))


@jw.jit(static_argnames=("options",), profile="latency")
def _merit_and_gradient(v, u_ref, scale, problem, weight, *, options):
    """Per lane (rows of v): the merit (score − weight·penalty) at u = u_ref + scale·v,
    its exact gradient d(−merit)/dv, the objective's data and admissibility: (merit,
    gradient, evaluation, admissible). ``problem`` = (objective, soil, wheel, load,
    limits), limits = (max_sinkage [m], max_slip [-]).
    Compiled once per objective type, options, dtype and lane count; "latency" profile
    (few lanes, a few dozen calls: compilation is the cost). A non-finite gradient (a
    lane outside every equilibrium) is returned as 0, so that an ascent iterate holds
    still there instead of turning into NaN."""
    TRACE_COUNTS["merit_and_gradient"] += 1
    objective, soil, wheel, load, limits = problem

    def lanes(v):
        def f(vi, ui, si):
            return _neg_merit(vi, ui, si, objective, soil, wheel, load, limits, weight, options)

        return jax.vmap(f)(v, u_ref, scale)

    neg, vjp, (ev, ok) = jax.vjp(lanes, v, has_aux=True)
    (grad,) = vjp(jnp.ones_like(neg))  # the lanes are independent: one VJP gives every row
    return -neg, jnp.where(jnp.isfinite(grad), grad, 0.0), ev, ok


def prepare(soil, wheel, load, objective, options, torque, fields=FIELDS):
    """Eager checks (inputs, objective, one design) and the common dtype cast; a rigid
    wheel only where ``fields`` (those varied) leave out P_w."""
    if not hasattr(objective, "evaluate") or not hasattr(objective, "cost"):
        raise TypeError(f"objective must be one of optimize's objectives, got {type(objective).__name__}")
    objective.validate()
    validate_inputs(soil, wheel, load, None)
    if wheel.rigid and "P_w" in fields:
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


def check_limits(max_sinkage: float, max_slip: float) -> tuple[float, float]:
    """The design limits as floats (inf: none); a ValueError unless positive (not NaN)."""
    out = []
    for name, v in (("max_sinkage", max_sinkage), ("max_slip", max_slip)):
        v = float(v)
        if not v > 0.0:
            raise ValueError(f"{name} = {v!r} must be positive (inf: no limit)")
        out.append(v)
    return out[0], out[1]


def check_bounds(name: str, lo: float, hi: float) -> tuple[float, float]:
    """(lo, hi) as floats; a ValueError naming ``name`` unless 0 < lo < hi, finite."""
    lo, hi = float(lo), float(hi)
    if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 < lo < hi):
        raise ValueError(f"bounds for {name} = ({lo!r}, {hi!r}): need finite 0 < lower < upper")
    return lo, hi


def index(tree, i):
    """Entry ``i`` (an index or a tuple of them) of every leaf, as numpy."""
    return jax.tree_util.tree_map(lambda x: np.asarray(x)[i], tree)


class Batcher:
    """Runs :func:`_merit_and_gradient` on ``lanes`` rows at a time (one compilation),
    counting the lanes computed."""

    def __init__(
        self,
        lanes,
        objective,
        soil,
        wheel,
        load,
        fields,
        options,
        dtype,
        runner: Runner = direct_call,
        limits: tuple[float, float] = (math.inf, math.inf),
    ):
        self.lanes = lanes
        self.runner = runner
        limits = tuple(np.asarray(x, dtype) for x in check_limits(*limits))
        self.args = (objective, soil, wheel, load, limits)
        self.fields = fields
        self.index = [FIELDS.index(f) for f in fields]
        self.base = np.log([float(getattr(wheel, f)) for f in FIELDS])
        self.options = options
        self.dtype = dtype
        self.lanes_computed = 0

    @property
    def evaluations(self) -> int:
        """Model evaluations so far: two a lane (a value and a gradient) times the
        objective's cost (module docstring)."""
        return 2 * self.lanes_computed * self.args[0].cost

    def full(self, u: np.ndarray, fill: np.ndarray | None = None) -> np.ndarray:
        """Rows of the optimised fields embedded in rows of all FIELDS."""
        u = np.asarray(u, float).reshape(-1, len(self.fields))
        out = np.tile(self.base if fill is None else fill, (u.shape[0], 1))
        out[:, self.index] = u
        return out

    def merit_and_gradient(self, v, u_ref, scale, weight):
        """The merit and its gradient on ``lanes`` rows (arrays of the batch dtype):
        (merit, gradient, evaluation, admissible), by :func:`_merit_and_gradient` through
        the batch's runner."""
        if np.shape(v)[0] != self.lanes:  # one lane count, one compiled program
            raise ValueError(f"Batcher: {np.shape(v)[0]} rows given, the program runs {self.lanes} lanes")
        self.lanes_computed += self.lanes
        args = (v, u_ref, scale, self.args, weight)
        return self.runner(_merit_and_gradient, args, dict(options=self.options), repr(self.options))

    def __call__(self, u: np.ndarray) -> tuple[ObjectiveEval, np.ndarray]:
        """The objective's data and admissibility at each row of the optimised fields."""
        u = self.full(u)
        n = u.shape[0]
        pad = (-n) % self.lanes
        if pad:
            u = np.concatenate([u, np.repeat(u[-1:], pad, axis=0)])
        u = u.astype(self.dtype)
        # At v = 0 and scale 1, u_ref + scale·v is u_ref exactly: the rows themselves.
        shape = (self.lanes, len(FIELDS))
        zeros, ones = np.zeros(shape, self.dtype), np.ones(shape, self.dtype)
        weight = np.zeros((), self.dtype)
        outs = []
        for k in range(0, u.shape[0], self.lanes):
            _, _, ev, ok = self.merit_and_gradient(zeros, u[k : k + self.lanes], ones, weight)
            outs.append((ev, ok))
        ev, ok = jax.tree_util.tree_map(lambda *xs: np.concatenate([np.asarray(x) for x in xs])[:n], *outs)
        return ev, ok
