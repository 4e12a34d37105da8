"""The step rule of the design searches: a sign-based optax transformation (Rprop variant).

The searches take any ``optax.GradientTransformation`` as ``optimizer=`` (optax style:
the caller injects the transformation, a chain if it likes); :func:`default_optimizer`
builds the one they use when none is given.
"""

from __future__ import annotations

import functools
from typing import TYPE_CHECKING, Any, NamedTuple

import jax
import jax.numpy as jnp

if TYPE_CHECKING:  # imported where a step is built or run (a sweep never loads optax)
    import optax

#: Step factors of the sign-based optax step: grow while the gradient keeps its sign,
#: halve when it flips. In one dimension this brackets the stationary point like a
#: bisection on the sign of dη/du, and runs up to a constraint in a few growing steps.
STEP_GROW, STEP_SHRINK = 1.2, 0.5


class SignStepState(NamedTuple):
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
        return SignStepState(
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
        return updates, SignStepState(step=step, prev=grads)

    import optax

    return optax.GradientTransformation(init, update)


@functools.cache
def default_optimizer() -> optax.GradientTransformation:
    """The searches' default step rule: :func:`sign_step` with its default factors.

    The searches step on v = (u − u_start)/scale, so the first step is one scale (half a
    scan cell for P_w). Cached: the compiled optax step takes the transformation as a
    static argument, so every call that uses the default shares one compilation.
    """
    return sign_step()
