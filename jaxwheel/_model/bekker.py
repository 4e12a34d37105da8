"""Bekker's pressure–sinkage law: p = (k_c/L + k_φ) z^n (Bekker 1969; seed paper eqs 2, 4, 5).

The one place where the modulus k_c/L + k_φ [N/m^(n+2)] is written, and the closed forms
that follow from it for a rigid wheel with both arcs loaded (Sec 3.1):

    z0 = [3 W / (2 (3−n) b k √D)]^{2/(2n+1)},   k = k_c/b + k_φ       (static sinkage)
    W_max = 2 (3−n) b k √D r^{(2n+1)/2} / 3                             (z0 = r, the axle)
"""

from __future__ import annotations

from typing import Any

import jax
import jax.numpy as jnp

from .._numerics.safe import safe_div


def bekker_modulus(soil: Any, length: Any, xp: Any = jnp) -> jax.Array:
    """k_c/L + k_φ [N/m^(n+2)] for a loaded patch whose smaller dimension is L [m].

    With ``xp=jax.numpy`` (the model) L = 0 gives k_φ with finite gradients (a rigid
    wheel's flat section of zero length carries nothing anyway); ``xp=numpy`` serves the
    eager range checks, which only pass L > 0.
    """
    if xp is jnp:
        return safe_div(soil.k_c, length, fill=0.0) + soil.k_phi
    return soil.k_c / length + soil.k_phi


def rigid_static_sinkage(soil: Any, wheel: Any, load: Any) -> jax.Array:
    """Bekker's static sinkage with both arcs loaded, 2 F_s(z0, δ = 0) = W [m]."""
    k = bekker_modulus(soil, wheel.b)
    n = soil.n
    return (3.0 * load.W / (2.0 * (3.0 - n) * wheel.b * k * jnp.sqrt(wheel.D))) ** (2.0 / (2.0 * n + 1.0))


def rigid_max_load(soil: Any, wheel: Any) -> jax.Array:
    """The load at which the rigid static sinkage reaches the axle, z0 = r [N]."""
    k = bekker_modulus(soil, wheel.b)
    n = soil.n
    return 2.0 * (3.0 - n) * wheel.b * k * jnp.sqrt(wheel.D) * wheel.r ** ((2.0 * n + 1.0) / 2.0) / 3.0
