"""Fixed Gauss–Legendre quadrature on moving limits.

The nodes and weights are numpy float64 constants (``numpy.polynomial.legendre.leggauss``),
cast to the integrand's dtype where used: they are never pytree leaves. The section
limits a, b are ordinary traced values, so d/da and d/db of an integral come out of
plain reverse-mode AD (Leibniz's rule for free), and a section of zero length
(a = b) integrates to exactly zero.
"""

from __future__ import annotations

import functools
from collections.abc import Callable

import jax
import jax.numpy as jnp
import numpy as np
from jax.typing import ArrayLike


@functools.cache
def gauss_legendre(order: int) -> tuple[np.ndarray, np.ndarray]:
    """Nodes and weights of the ``order``-point Gauss–Legendre rule on [0, 1] (float64)."""
    x, w = np.polynomial.legendre.leggauss(order)
    return (x + 1.0) / 2.0, w / 2.0


def section_nodes(
    a: ArrayLike, b: ArrayLike, order: int, singular_end: str | None = None
) -> tuple[jax.Array, jax.Array]:
    """Nodes θ_i on [a, b] and weights w_i with ∫_a^b f dθ ≈ Σ w_i f(θ_i).

    ``a`` and ``b`` are scalars. With ``singular_end=None`` this is the plain rule, exact
    for polynomials of degree 2·order − 1. Bekker's stress (cos θ − cos θ_f)^n behaves
    like (θ_f − θ)^n at the edge of the contact patch, which for non-integer n spoils
    the spectral convergence of Gauss–Legendre. ``singular_end="b"`` (or ``"a"``)
    substitutes θ = b − (b − a) v² (or a + (b − a) v²), v ∈ [0, 1], which turns
    (b − θ)^n dθ into 2 (b − a)^{n+1} v^{2n+1} dv: a polynomial for n = 0.5 and n = 1,
    and a much smoother integrand for other n (docs/model.md, quadrature study).
    """
    u, w = gauss_legendre(order)
    a = jnp.asarray(a)
    b = jnp.asarray(b)
    dtype = jnp.result_type(a, b)
    u = jnp.asarray(u, dtype)
    w = jnp.asarray(w, dtype)
    if singular_end is None:
        return a + (b - a) * u, (b - a) * w
    if singular_end == "b":
        return b - (b - a) * u**2, 2.0 * (b - a) * u * w
    if singular_end == "a":
        return a + (b - a) * u**2, 2.0 * (b - a) * u * w
    raise ValueError(f"singular_end = {singular_end!r}; valid: None, 'a', 'b'")


def integrate(f: Callable[[jax.Array], jax.Array], a: ArrayLike, b: ArrayLike, order: int) -> jax.Array:
    """∫_a^b f(θ) dθ by the fixed ``order``-point Gauss–Legendre rule. ``f`` is vectorised."""
    theta, w = section_nodes(a, b, order)
    return jnp.sum(w * f(theta))
