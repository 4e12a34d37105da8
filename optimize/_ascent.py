"""The projected multi-start ascent: a host loop of two compiled, vmapped programs.

All starts step together (vmapped) on v = (u − u_start)/scale, u the logarithms of
:data:`optimize._evaluation.FIELDS`. Each step takes the exact gradient of the merit
η − ρ·penalty (the implicitly differentiated solvers) from the searches' one objective
program (:meth:`optimize._evaluation.Batcher.merit_and_gradient`, the scan's and the
bisection's too), then applies the injected optax transformation and projects v back
onto the start's box [v_lo, v_hi] in a small program of its own. The loop stops
when no start moves by ``tol`` in u, or after ``max_iter`` steps; every evaluated
iterate is kept in the history.

The loop runs on the host around the two jitted programs. A ``lax.while_loop`` would
keep the whole loop in one compiled program, but XLA then compiles the step's gradient
with other roundings: at an interior optimum, where dη/du cancels to ~1e-10, the reported
gradient moved by 4e-12 relative, against outputs held to 1e-12.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import jax
import jax.numpy as jnp
import numpy as np

import jaxwheel as jw

from ._evaluation import FIELDS, TRACE_COUNTS, Batcher, Progress
from ._step import default_optimizer

if TYPE_CHECKING:  # imported where a step is built or run (a sweep never loads optax)
    import optax


@jw.jit(static_argnames=("optimizer",), profile="latency")
def _projected_update(grad, opt_state, v, v_lo, v_hi, *, optimizer):
    """One optax step of every start (rows of v) on the gradient ``grad``, projected onto
    [v_lo, v_hi]: (the new v, the new optimizer state)."""
    import optax

    TRACE_COUNTS["projected_update"] += 1
    updates, opt_state = jax.vmap(optimizer.update)(grad, opt_state, v)
    return jnp.clip(optax.apply_updates(v, updates), v_lo, v_hi), opt_state


@jw.jit(static_argnames=("optimizer",), profile="latency")
def _init_state(v, *, optimizer):
    """The optimizer state of every start (rows of v): one small compiled program."""
    return jax.vmap(optimizer.init)(v)


def ascent(
    batcher: Batcher,
    u_start: np.ndarray,
    u_lo: np.ndarray,
    u_hi: np.ndarray,
    scale: np.ndarray,
    weight: float,
    max_iter: int,
    tol: float,
    callback: Progress | None,
    optimizer: optax.GradientTransformation,
) -> dict:
    """The projected optax loop, all starts together. Returns the history.

    ``u_start``, ``u_lo``, ``u_hi`` and ``scale`` have one row per start and one column
    per optimised field; the fixed fields ride along with a zero-width box. History:
    ``u`` (iterations, starts, fields), ``score`` (the objective's, maximised), ``ok``
    (iterations, starts),
    ``grad_u`` (d merit / du), ``ev`` (the evaluations, leaves (iterations, starts)).
    """
    dtype = batcher.dtype
    idx = batcher.index
    full_scale = batcher.full(scale, fill=np.ones(len(FIELDS)))
    # Host arrays: the loop's own arithmetic (iterates, moves) runs in numpy, the same
    # IEEE operations without one small compiled program per jnp operation.
    u_ref = batcher.full(u_start).astype(dtype)
    sc = full_scale.astype(dtype)
    v_lo = batcher.full((u_lo - u_start) / scale, fill=np.zeros(len(FIELDS))).astype(dtype)
    v_hi = batcher.full((u_hi - u_start) / scale, fill=np.zeros(len(FIELDS))).astype(dtype)
    v = np.zeros_like(u_ref)
    w = np.asarray(weight, dtype)
    static = dict(optimizer=optimizer)
    # The default step rule is one object per process; another transformation has no
    # name that holds across processes, so its programs are compiled as usual. The key
    # names optax's version: these programs hold its code (optax.apply_updates).
    import optax

    static_key = f"default optimizer, optax {optax.__version__}" if optimizer is default_optimizer() else None
    state = batcher.runner(_init_state, (v,), static, static_key)
    hist: dict[str, list] = {"u": [], "score": [], "ok": [], "grad_u": [], "ev": []}
    for it in range(max_iter):
        _merit, grad, ev, ok = batcher.merit_and_gradient(v, u_ref, sc, w)
        v_new, state = batcher.runner(_projected_update, (grad, state, v, v_lo, v_hi), static, static_key)
        v_new = np.asarray(v_new)
        hist["u"].append((u_ref + sc * v)[:, idx])
        hist["score"].append(np.asarray(ev.score))
        hist["ok"].append(np.asarray(ok))
        hist["grad_u"].append((-np.asarray(grad) / full_scale)[:, idx])  # d merit / du
        hist["ev"].append(jax.tree_util.tree_map(np.asarray, ev))
        move = float(np.max(np.abs((v_new - v) * full_scale)))
        v = v_new
        if callback is not None:
            vals = np.where(hist["ok"][-1], hist["score"][-1], -np.inf)
            callback("ascent", it + 1, max_iter, float(np.max(vals)) if np.isfinite(vals).any() else None)
        # Sign steps never idle, so a quiet step means converged, or pinned on a bound
        # by the projection.
        if move < tol:
            break
    out = {k: np.stack(x) for k, x in hist.items() if k != "ev"}
    out["ev"] = jax.tree_util.tree_map(lambda *xs: np.stack(xs), *hist["ev"])
    return out
