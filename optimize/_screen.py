"""Multi-start screening of the fit: optax Adam on the exact gradient ∇S = J_uᵀ r.

A first-order method only screens the basin (it is slow on the ill-conditioned valleys
these fits have); Levenberg–Marquardt (:mod:`optimize._lm`) then refines the best
starts. Where the model has no solution (NaN) a step backtracks toward the last good
point. The loop stays on the host: each step needs the model's residuals, gathered from
the compiled outputs on the host, and a backtracking decision on them.
"""

from __future__ import annotations

import functools
import math
from typing import TYPE_CHECKING

import jax.numpy as jnp
import numpy as np

import jaxwheel as jw

from ._fit_problem import Problem
from ._lm import cost as _cost

if TYPE_CHECKING:  # imported where a step is built or run (a sweep never loads optax)
    pass


@functools.lru_cache(maxsize=8)
def _adam(lr: float):
    import optax

    opt = optax.adam(lr)

    @jw.jit
    def step(grad, state, u):
        updates, state = opt.update(grad, state, u)
        return optax.apply_updates(u, updates), state

    return opt, step


def adam_phase(prob: Problem, u0: np.ndarray, opts) -> tuple[np.ndarray, float]:
    """optax Adam on the exact gradient ∇S = J_uᵀ r; returns the best point seen and S."""
    r, Ju, *_ = prob.at_u(u0)
    best_u, best_cost = u0, _cost(r, Ju)
    if not math.isfinite(best_cost):
        return u0, math.inf
    if opts.adam_steps == 0:
        return best_u, best_cost
    opt, step = _adam(float(opts.adam_lr))
    dtype = jnp.result_type(float)
    u = jnp.asarray(u0, dtype)
    state = opt.init(u)
    prev = np.asarray(u0)
    for _ in range(opts.adam_steps):
        grad = Ju.T @ r
        u, state = step(jnp.asarray(grad, dtype), state, u)
        cand = np.asarray(u, np.float64)
        for _back in range(6):  # backtrack toward the last good point where the model fails
            r, Ju, *_ = prob.at_u(cand)
            if math.isfinite(_cost(r, Ju)):
                break
            cand = 0.5 * (prev + cand)
        else:
            break
        u = jnp.asarray(cand, dtype)
        prev = cand
        cost = _cost(r, Ju)
        if cost < best_cost:
            best_u, best_cost = cand, cost
    return best_u, best_cost
