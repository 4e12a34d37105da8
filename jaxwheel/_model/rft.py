"""Granular resistive-force theory (RFT) on a rigid wheel: element stress and wheel forces.

Three-dimensional RFT (Agarwal, Goldman & Kamrin 2023, PNAS 120(4) e2214017120) gives
each surface element of a body in dry granular media a stress proportional to its depth
d below the free surface, set by its unit outward normal n̂ and its direction of motion
v̂ alone (rate independent):

    dF = ξ_n α(n̂, v̂) d dA          for leading elements (n̂·v̂ ≥ 0), else 0.

The generic response, in vector form (wheel frame: x forward, y left, z up; ẑ up):

    n' = sign(n_z) n̂  (sign(0) = +1),   x1 = −v̂_z,  x2 = |n_z|,  x3 = −n'·v̂
    f_j = Σ_k c_jk T_k(x1, x2, x3)      (the 20 monomials of degree ≤ 3, :data:`MONOMIALS`)
    α_gen = −f1 n' + f2 v̂ − f3 ẑ

This is the reference implementation's
local-frame form (KKKobefeng/3D-RFT, ``src/findAngles.m`` and ``src/findAlpha.m``:
x1 = sin γ, x2 = cos β, x3 = cos ψ cos γ sin β + sin γ cos β and
α = (f1 sin β cos ψ + f2 cos γ) r̂ + f1 sin β sin ψ θ̂ − (f1 cos β + f2 sin γ + f3) ẑ)
with the angles eliminated: sin β cos ψ = −n'·r̂, sin β sin ψ = −n'·θ̂, cos β = n'_z,
sin γ = −v̂_z and cos γ = |v̂_h|. The vector form is also its continuous limit where that
code sets ψ = 0 for a normal orthogonal to the horizontal velocity (a vertical plate moved
in its own plane), a case the angle form leaves discontinuous.
The system-specific stress (``src/findAlpha.m``) is compressive along −n̂ with magnitude
|α_gen·n̂|, and its tangential part α_t = α_gen − (α_gen·n̂)n̂, turned to oppose the motion,
is capped by interface friction:

    α = −|α_gen·n̂| n̂ − sgn(α_t·v̂) min(μ_s |α_gen·n̂|, |α_t|) α_t/|α_t|
    ξ_n = ρ g (894 μ³ − 386 μ² + 89 μ),   μ = tan φ (internal friction)

(``main.m`` of the same repository; ρ g is :attr:`jaxwheel.Soil.gamma`). The coefficients
c_jk are ``src/findFit.m``'s ``c1k``, ``c2k``, ``c3k`` (MIT licence, Copyright 2023
Hanneszz), the 3-D fit of Agarwal et al. 2023.

Smoothing (where a gradient passes), :data:`SMOOTHING`:

* leading edge: H(c) = S(c/ε_c + 1/2), c = n̂·v̂, S the quintic smoothstep (0 below 0,
  1 above 1): 0 for c ≤ −ε_c/2, 1 for c ≥ ε_c/2 and 1/2 at c = 0. Centred, so that it
  takes the mean of the two one-sided limits where a whole face moves in its own plane:
  the rim at β = 90° (the reference code's n̂·v̂ ≥ −10⁻¹² keeps front and rear there,
  where at 89.9° it keeps the front alone), the side faces at β = 0;
* sgn(α_t·v̂) → tanh(α_t·v̂ / (ε_s |α_gen|)) (→ 0 with α_t, so the traction stays smooth
  where α_t vanishes);
* min(a, b) → (a + b − √((a − b)² + 4 ε_m² a b))/2;
* |α_gen·n̂| → (α_gen·n̂) tanh(α_gen·n̂/ε_a) (the generic fit gives α_gen·n̂ > 0, tension,
  on some nearly tangential leading elements, where the reference code takes |·|).
"""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np

#: (ε_c, ε_s, ε_m, ε_a) of the smoothed leading-edge switch, orientation sign, friction
#: cap and normal magnitude |α_gen·n̂|.
SMOOTHING: tuple[float, float, float, float] = (0.01, 0.05, 0.05, 0.005)

#: The 20 monomials T_k of ``src/findFit.m`` in its order, as exponents of (x1, x2, x3).
MONOMIALS: tuple[tuple[int, int, int], ...] = (
    (0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1), (2, 0, 0), (0, 2, 0), (0, 0, 2),
    (1, 1, 0), (0, 1, 1), (1, 0, 1), (3, 0, 0), (0, 3, 0), (0, 0, 3), (1, 2, 0),
    (2, 1, 0), (0, 1, 2), (0, 2, 1), (2, 0, 1), (1, 0, 2), (1, 1, 1),
)  # fmt: skip

#: c1k, c2k, c3k of KKKobefeng/3D-RFT ``src/findFit.m`` (rows f1, f2, f3), dimensionless.
COEFFICIENTS = np.array(
    [
        [0.00212, -0.02320, -0.20890, -0.43083, -0.00259, 0.48872, -0.00415, 0.07204, -0.02750, -0.08772,
         0.01992, -0.45961, 0.40799, -0.10107, -0.06576, 0.05664, -0.09269, 0.01892, 0.01033, 0.15120],
        [-0.06796, -0.10941, 0.04725, -0.06914, -0.05835, -0.65880, -0.11985, -0.25739, -0.26834, 0.02692,
         -0.00736, 0.63758, 0.08997, 0.21069, 0.04748, 0.20406, 0.18589, 0.04934, 0.13527, -0.33207],
        [-0.02634, -0.03436, 0.45256, 0.00835, 0.02553, -1.31290, -0.05532, 0.06790, -0.16404, 0.02287,
         0.02927, 0.95406, -0.00131, -0.11028, 0.01487, -0.02730, 0.10911, -0.04097, 0.07881, -0.27519],
    ]
)  # fmt: skip


def xi_n(gamma, phi):
    """ξ_n = γ (894 μ³ − 386 μ² + 89 μ) [N/m³], μ = tan φ, γ = ρ g [N/m³] (module docstring)."""
    mu = jnp.tan(phi)
    return gamma * mu * (89.0 + mu * (-386.0 + 894.0 * mu))


def _dot(a, b):
    return jnp.sum(a * b, axis=-1)


def _safe_norm(a):
    """(|a|, a/|a|) with 0 and a zero vector where a = 0 (finite gradients)."""
    sq = _dot(a, a)
    pos = sq > 0
    norm = jnp.where(pos, jnp.sqrt(jnp.where(pos, sq, 1.0)), 0.0)
    return norm, a / jnp.where(pos, norm, 1.0)[..., None]


def smoothstep(t):
    """The quintic smoothstep 6t⁵ − 15t⁴ + 10t³ on [0, 1], 0 below and 1 above (C²)."""
    t = jnp.clip(t, 0.0, 1.0)
    return t**3 * (10.0 + t * (-15.0 + 6.0 * t))


def smooth_min(a, b, eps):
    """(a + b − √((a − b)² + 4ε² a b))/2 for a, b ≥ 0: min(a, b), low by at most ε min(a, b)
    (at a = b), and exactly 0 where a or b is 0 (so min(μσ, |α_t|) t̂ stays smooth where
    α_t → 0)."""
    return 0.5 * (a + b - jnp.sqrt((a - b) ** 2 + 4.0 * eps * eps * a * b))


def generic_alpha(n, v_hat):
    """α_gen(n̂, v̂) (module docstring), shape (..., 3); dimensionless."""
    dtype = n.dtype
    s = jnp.where(n[..., 2] >= 0, 1.0, -1.0).astype(dtype)
    n1 = s[..., None] * n
    x = (-v_hat[..., 2], jnp.abs(n[..., 2]), -_dot(n1, v_hat))
    terms = jnp.stack([x[0] ** i * x[1] ** j * x[2] ** k for i, j, k in MONOMIALS], axis=-1)
    f = terms @ jnp.asarray(COEFFICIENTS.T, dtype)
    ez = jnp.asarray([0.0, 0.0, 1.0], dtype)
    return -f[..., 0:1] * n1 + f[..., 1:2] * v_hat - f[..., 2:3] * ez


def heave_traction(n, c, normal, mu_s, kappa, eps):
    """The ``ploughing="heave-friction"`` traction μ_s σ κ c₊ ẑ_t [per ξ_n d] (docs/model.md).

    A face pushed into the soil at normal speed v·n̂ fails it as a Rankine passive wedge,
    whose slip plane rises at π/4 − φ/2 to the horizontal: the wedge soil rises along the
    face at κ (v·n̂), κ = tan(π/4 − φ/2), relative to it, and its interface friction drags
    the face along that rise, ẑ_t = ẑ − n_z n̂ (zero on a horizontal face). c₊ is the
    smoothed positive part of c = n̂·v̂; the total tangential traction is then capped at
    μ_s σ.
    """
    ez = jnp.asarray([0.0, 0.0, 1.0], n.dtype)
    z_t = ez - n[..., 2:3] * n
    c_pos = 0.5 * (c + jnp.sqrt(c * c + eps * eps))
    return (mu_s * normal * kappa * c_pos)[..., None] * z_t


def element_stress(n, v, mu_s, smoothing=SMOOTHING, kappa=None):
    """α(n̂, v) × H(n̂·v̂): the stress per unit ξ_n and depth [-], shape (..., 3).

    ``n``: unit outward normals; ``v``: velocities (any scale: RFT is rate independent);
    ``mu_s``: interface friction μ_s. ``smoothing`` = (ε_c, ε_s, ε_m, ε_a); ε = 0 for any of
    them gives the sharp switch (no gradient through it). ``kappa``: None, or the
    heave ratio κ of :func:`heave_traction` (``ploughing="heave-friction"``).
    """
    eps_c, eps_s, eps_m, eps_a = smoothing
    _, v_hat = _safe_norm(v)
    alpha = generic_alpha(n, v_hat)
    a_n = _dot(alpha, n)
    normal = a_n * jnp.tanh(a_n / eps_a) if eps_a > 0 else jnp.abs(a_n)
    t_norm, t_hat = _safe_norm(alpha - a_n[..., None] * n)
    along = _dot(alpha - a_n[..., None] * n, v_hat)
    if eps_s > 0:
        orient = -jnp.tanh(along / (eps_s * _safe_norm(alpha)[0]))
    else:
        orient = -jnp.where(along > 0, 1.0, -1.0)
    cap = smooth_min(mu_s * normal, t_norm, eps_m) if eps_m > 0 else jnp.minimum(mu_s * normal, t_norm)
    c = _dot(n, v_hat)
    lead = smoothstep(c / eps_c + 0.5) if eps_c > 0 else (c >= -1e-12).astype(n.dtype)
    tangential = (orient * cap)[..., None] * t_hat
    if kappa is not None:
        tangential = tangential + heave_traction(n, c, normal, mu_s, kappa, eps_c)
        size, unit = _safe_norm(tangential)
        limit = smooth_min(size, mu_s * normal, eps_m) if eps_m > 0 else jnp.minimum(size, mu_s * normal)
        tangential = limit[..., None] * unit
    return lead[..., None] * (-normal[..., None] * n + tangential)


def wheel_velocity(points, slip, beta):
    """Velocities of wheel points (..., 3) [in units of max(rω, V)]: V_c + ω × p.

    The carriage moves at V along the track, the wheel yawed by β to it: V_c = V (cos β,
    −sin β, 0) in the wheel frame (positive β gives a positive lateral soil force, the
    CMU sign); the wheel spins at ω about +y. The slip is measured against V
    (s = (rω − V)/max(rω, V)): rω = 1, V = 1 − s for s ≥ 0; V = 1, rω = 1 + s for s < 0.
    ``points`` are in units of r. ω × p = ω (p_z, 0, −p_x).
    """
    V = jnp.where(slip >= 0, 1.0 - slip, 1.0)
    w = jnp.where(slip >= 0, 1.0, 1.0 + slip)
    vx = V * jnp.cos(beta) + w * points[..., 2]
    vy = jnp.broadcast_to(-V * jnp.sin(beta), vx.shape)
    vz = -w * points[..., 0]
    return jnp.stack([vx, vy, vz], axis=-1)


def rim_switch_angle(z_r, slip, beta, eps_c):
    """θ_ε ≤ 0 [rad], where the rim's leading-edge variable c = n̂·v̂ equals −ε_c/2 (and
    −θ_ε where it equals +ε_c/2: c is odd in θ).

    On the rim (angle θ from the bottom, forward positive; n̂ = (sin θ, 0, −cos θ))
    c = V cos β sin θ/|v| with |v|² = V² + (rω)² − 2 V rω cos β cos θ, so c² |v|² = V²
    cos²β sin²θ is a quadratic in u = cos θ. Clamped to the rear edge −θ_e (z_r = z/r);
    −θ_e when the whole rear arc lies in the band (cos β ≈ 0).
    """
    eps_c = 0.5 * eps_c
    V = jnp.where(slip >= 0, 1.0 - slip, 1.0)
    w = jnp.where(slip >= 0, 1.0, 1.0 + slip)
    theta_e = jnp.arccos(jnp.clip(1.0 - z_r, -1.0, 1.0))
    a = (V * jnp.cos(beta)) ** 2
    B, A, e2 = V * w * jnp.cos(beta), V**2 + w**2, eps_c**2
    # a u² − 2 e² B u + (e² A − a) = 0; the larger root is the one nearest the bottom.
    disc = e2 * e2 * B * B - a * (e2 * A - a)
    ok = (a > 0) & (disc >= 0)
    u = (e2 * B + jnp.sqrt(jnp.where(ok, disc, 0.0))) / jnp.where(ok, a, 1.0)
    theta = -jnp.arccos(jnp.clip(u, -1.0, 1.0))
    theta = jnp.where(ok & (u < 1.0), theta, -theta_e)
    return jnp.maximum(theta, -theta_e)
