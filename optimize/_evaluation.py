"""The compiled design evaluation shared by the searches: inputs, design vectors, batches.

Every search works on all of :data:`FIELDS` as logarithms u (a field held fixed has a
degenerate box), so the 1-D pressure search and the joint search share one compilation
per objective type, options and dtype. Model evaluations are counted honestly: every
lane computed counts, padding included (see :mod:`optimize._search1d`).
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
from jaxwheel import ModelOptions, Wheel, cached_call, cast_tree, common_dtype, validate_inputs

from ._constraints import admissible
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


@jw.jit(static_argnames=("options",), profile="latency")
def _evaluate_batch(objective, soil, wheel, load, u, options):
    """Objective and constraint data at each row of u (shape (L, 4): log P_w, D, b, h)."""
    TRACE_COUNTS["evaluate_batch"] += 1

    def one(ui):
        ev = objective.evaluate(soil, design(wheel, ui), load, options)
        return ev, admissible(ev)

    return jax.vmap(one)(u)


def prepare(soil, wheel, load, objective, options, torque):
    """Eager checks (inputs, objective, one design) and the common dtype cast."""
    if not hasattr(objective, "evaluate") or not hasattr(objective, "cost"):
        raise TypeError(f"objective must be one of optimize's objectives, got {type(objective).__name__}")
    objective.validate()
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
            outs.append(
                cached_call(
                    _evaluate_batch, (*self.args, chunk), dict(options=self.options), repr(self.options)
                )
            )
            self.lanes_computed += self.lanes
        ev, ok = jax.tree_util.tree_map(lambda *xs: np.concatenate([np.asarray(x) for x in xs])[:n], *outs)
        return ev, ok
