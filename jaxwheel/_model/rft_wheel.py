"""RFT forces on a rigid wheel at a given sinkage: the rim and both side faces by fixed
Gauss–Legendre quadrature (docs/model.md, "Resistive-force theory").

Wheel frame x forward, y left (the axle), z up, origin on the axle; r the radius, b the
width, z the sinkage of the lowest rim point below the free surface, cos θ_e = 1 − z/r
(0 ≤ z ≤ 2r). Depth below the surface of a point at height p_z: d = p_z,s − p_z with
the surface at p_z,s = −r cos θ_e.

* Rim, θ from the bottom (forward positive): p = r(sin θ, y, −cos θ), n̂ = p/r with y
  dropped, d = r(cos θ − cos θ_e), dA = r dθ dy. The integrand does not depend on y
  (ω ∥ ŷ), so F_rim = ξ_n r² b ∫ σ(θ) (cos θ − cos θ_e) dθ; the y-lever averages out of
  the moments. The arc is split where the smoothed leading-edge switch starts and ends,
  θ_ε and −θ_ε (:func:`jaxwheel._model.rft.rim_switch_angle`), and at 0: [θ_ε, 0],
  [0, −θ_ε] and [−θ_ε, θ_e] each carry ``order`` points, the trailing rest (weight 0) none.
* Side faces y = ±b/2, n̂ = ±ŷ: the circular segment below the surface is mapped
  smoothly, p_z = −r cos φ, p_x = r sin φ · t, φ ∈ [0, θ_e], t ∈ [−1, 1],
  dA = r² sin²φ dφ dt, d = r(cos φ − cos θ_e): ``order`` × ``order`` points a face.

Outputs are the soil's force F and moment M = Σ p × dF about the axle centre; the driving
torque is T = −M_y, the aligning moment M_z = Σ (p_x dF_y − p_y dF_x).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

from .._numerics.quadrature import gauss_legendre, section_nodes
from .._pytree import pytree_dataclass
from .rft import SMOOTHING, element_stress, rim_switch_angle, wheel_velocity, xi_n


@pytree_dataclass
class RftForces:
    """The soil's forces [N] and moments [N·m] on the wheel (module docstring).

    Attributes:
        F: (F_x, F_y, F_z) in the wheel frame: F_x along the heading (drawbar pull),
            F_y lateral (positive for positive β), F_z vertical.
        M: moments about the axle centre; T = −M_y is the driving torque.
        F_rim, F_faces: F of the rim and of both side faces together.
        M_rim, M_faces: their moments.
    """

    F: jax.Array
    M: jax.Array
    F_rim: jax.Array
    F_faces: jax.Array
    M_rim: jax.Array
    M_faces: jax.Array

    @property
    def T(self) -> jax.Array:
        return -self.M[..., 1]


def _rim(cos_e, theta_e, slip, beta, mu_s, order, smoothing, kappa):
    """(∫ σ d dθ, ∫ p × σ d dθ) of the rim per unit ξ_n r² b (and r³ b), p in units of r."""
    th_eps = rim_switch_angle(1.0 - cos_e, slip, beta, smoothing[0])
    zero = jnp.zeros_like(theta_e)
    th_plus = jnp.minimum(-th_eps, theta_e)
    t1, w1 = section_nodes(th_eps, zero, order)
    t2, w2 = section_nodes(zero, th_plus, order)
    t3, w3 = section_nodes(th_plus, theta_e, order)
    theta, w = jnp.concatenate([t1, t2, t3]), jnp.concatenate([w1, w2, w3])
    p = jnp.stack([jnp.sin(theta), jnp.zeros_like(theta), -jnp.cos(theta)], axis=-1)
    sig = element_stress(p, wheel_velocity(p, slip, beta), mu_s, smoothing, kappa)
    wd = (w * (jnp.cos(theta) - cos_e))[:, None]
    return jnp.sum(wd * sig, axis=0), jnp.sum(wd * jnp.cross(p, sig), axis=0)


def _faces(cos_e, theta_e, half_b, slip, beta, mu_s, order, smoothing, kappa):
    """(∫ σ d dA, ∫ p × σ d dA) of both side faces per unit ξ_n r³ (r⁴), p in units of r."""
    u, wu = gauss_legendre(order)
    dtype = cos_e.dtype
    u, wu = jnp.asarray(u, dtype), jnp.asarray(wu, dtype)
    phi, wphi = theta_e * u, theta_e * wu
    t, wt = 2.0 * u - 1.0, 2.0 * wu
    P, T = jnp.meshgrid(phi, t, indexing="ij")
    wgt = (wphi[:, None] * wt[None, :]) * jnp.sin(P) ** 2 * (jnp.cos(P) - cos_e)
    px, pz = jnp.sin(P) * T, -jnp.cos(P)
    F = jnp.zeros(3, dtype)
    M = jnp.zeros(3, dtype)
    for side in (1.0, -1.0):
        p = jnp.stack([px, jnp.full_like(px, side * half_b), pz], axis=-1)
        n = jnp.broadcast_to(jnp.asarray([0.0, side, 0.0], dtype), p.shape)
        sig = element_stress(n, wheel_velocity(p, slip, beta), mu_s, smoothing, kappa)
        F = F + jnp.sum(wgt[..., None] * sig, axis=(0, 1))
        M = M + jnp.sum(wgt[..., None] * jnp.cross(p, sig), axis=(0, 1))
    return F, M


def rft_forces(
    z, soil, wheel, slip, beta, order: int, smoothing=SMOOTHING, ploughing: str = "none"
) -> RftForces:
    """The soil's RFT force and moment on a rigid wheel at sinkage ``z`` [m] (one lane).

    ``soil`` gives γ = ρ g, φ (ξ_n, :func:`jaxwheel._model.rft.xi_n`) and μ_s = ``soil.mu_surf``;
    ``wheel`` r and b; ``slip`` s ∈ [−1, 1] against the carriage speed and ``beta`` the
    slip angle [rad]. ``order``: Gauss–Legendre points per rim panel and per face axis;
    ``ploughing``: ``"none"`` or ``"heave-friction"`` (:func:`jaxwheel._model.rft.heave_traction`).
    """
    dtype = jnp.result_type(z)
    r, b = jnp.asarray(wheel.r, dtype), jnp.asarray(wheel.b, dtype)
    slip, beta = jnp.asarray(slip, dtype), jnp.asarray(beta, dtype)
    cos_e = jnp.clip(1.0 - z / r, -1.0, 1.0)
    theta_e = jnp.arccos(cos_e)
    xi = xi_n(jnp.asarray(soil.gamma, dtype), jnp.asarray(soil.phi, dtype))
    mu_s = jnp.asarray(soil.mu_surf, dtype)
    phi = jnp.asarray(soil.phi, dtype)
    kappa = jnp.tan(0.25 * jnp.pi - 0.5 * phi) if ploughing == "heave-friction" else None
    f_rim, m_rim = _rim(cos_e, theta_e, slip, beta, mu_s, order, smoothing, kappa)
    f_fc, m_fc = _faces(cos_e, theta_e, 0.5 * b / r, slip, beta, mu_s, order, smoothing, kappa)
    F_rim, M_rim = xi * r**2 * b * f_rim, xi * r**3 * b * m_rim
    F_fc, M_fc = xi * r**3 * f_fc, xi * r**4 * m_fc
    return RftForces(F=F_rim + F_fc, M=M_rim + M_fc, F_rim=F_rim, F_faces=F_fc, M_rim=M_rim, M_faces=M_fc)
