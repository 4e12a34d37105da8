"""NaN-safe elementary functions (the double-``where`` trick).

``jnp.where`` selects values but differentiates both branches; a branch that is
NaN or infinite at an unselected point poisons the gradient (0 × inf = NaN). Each
helper below first moves the argument of the dangerous branch to a harmless value,
then selects (jax-md ``util.safe_mask``; JAX FAQ "gradients contain NaN where using
where").
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
from jax.typing import ArrayLike


def safe_pow(x: ArrayLike, p: ArrayLike) -> jax.Array:
    """x^p for x > 0 and 0 for x ≤ 0, with a finite gradient at x = 0 (also for p < 1).

    Used for Bekker's (depth)^n, which is zero where the soil is not loaded.
    """
    x = jnp.asarray(x)
    positive = x > 0
    x_safe = jnp.where(positive, x, jnp.ones_like(x))
    # exp(p log x), not x**p: XLA's CPU pow costs as much as three exps (a libm call),
    # and this form's derivatives are y·p/x and y·log x, with no second pow. Its
    # rounding error grows like |p log x| ε, ≤ 50 ε for the depths this model meets.
    return jnp.where(positive, jnp.exp(p * jnp.log(x_safe)), jnp.zeros_like(x))


def safe_div(num: ArrayLike, den: ArrayLike, fill: ArrayLike = 0.0) -> jax.Array:
    """num / den where den ≠ 0, ``fill`` elsewhere, with finite gradients."""
    den = jnp.asarray(den)
    nonzero = den != 0
    den_safe = jnp.where(nonzero, den, jnp.ones_like(den))
    return jnp.where(nonzero, num / den_safe, fill)


def safe_sqrt(x: ArrayLike) -> jax.Array:
    """√x for x > 0, 0 for x ≤ 0; finite gradient at 0."""
    return safe_pow(x, 0.5)


def shear_mobilisation(j: ArrayLike, k: ArrayLike) -> jax.Array:
    """sign(j)·(1 − exp(−|j|/k)), odd in j and smooth through j = 0 (slope 1/k).

    The exponent is −|j|/k ≤ 0, so nothing overflows for either sign.
    """
    j = jnp.asarray(j)
    # |j| by where, not abs/maximum: JAX splits the derivative of max(j, 0) at j = 0 into
    # halves, which would halve the slope 1/k exactly where a slip angle β = 0 puts every
    # lateral displacement (d F_y / d β at β = 0 came out half the finite difference).
    # One expm1 of −|j|/k ≤ 0 serves both signs (never overflows; one transcendental a
    # node instead of two where-selected branches).
    positive = j >= 0
    mobilised = -jnp.expm1(-jnp.where(positive, j, -j) / k)
    return jnp.where(positive, mobilised, -mobilised)
