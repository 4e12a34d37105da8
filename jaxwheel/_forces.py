"""Wheel forces and torque from the stress field (eqs 13–17, 19) and the flexing
resistance R_w (eq 16, Wong's form).

Each contact section is integrated with its own fixed Gauss–Legendre rule
(:mod:`jaxwheel._quadrature`); the front arc is split at θ_m, where σ has a kink, so
each integrand is smooth on its interval. With docs/model.md's readings (front integrals
over [θ_t, θ_f]):

    F_z = rb∫_front (τ sinθ + σ cosθ) + σ_t b l_t + rb∫_rear (τ sinθ + σ cosθ)     (eq 13)
    H   = rb∫_front τ cosθ + (r−δ_t) b ∫_flat τ/cos²θ + rb∫_rear (τ cosθ − σ sinθ)  (eq 14)
    R   = R_c + R_w,  R_c = rb∫_front σ sinθ                                        (eq 15)
    R_w = 3.581 b D² P_w ε (0.0349 θ_t° − sin 2θ_t) / (θ_t° (D − 2δ_t))             (eq 16)
    DP  = H − R                                                                     (eq 17)
    η   = DP (1 − s) r / T                                                          (eq 18)
    T   = r²b∫_front τ + ℓ (r−δ_t) b ∫_flat τ/cos²θ
          + (r−δ_t)² b ∫_flat σ_t tanθ/cos²θ + r²b∫_rear τ                          (eq 19)

with ε = 1 − exp(−k_e δ_t/h) and the flat-shear lever ℓ = r − δ_t (``torque="paper"``,
as printed) or ℓ = r (``torque="tread"``).
"""

from __future__ import annotations

import math

import jax
import jax.numpy as jnp

from ._numerics import safe_div
from ._options import ModelOptions
from ._pytree import pytree_dataclass
from ._quadrature import section_nodes
from ._soil import Soil
from ._stress import (
    FLAT,
    FRONT_BEFORE_PEAK,
    FRONT_BEYOND_PEAK,
    REAR_ARC,
    SINGULAR_END,
    ContactGeometry,
    contact_sections,
    front_shear_reversal,
    section_stress,
    shear_stress,
    sigma_flat,
)
from ._wheel import Wheel


@pytree_dataclass
class SectionForces:
    """Forces [N] and torques [N·m] by contact section.

    ``front`` is the whole front arc θ_t…θ_f, ``flat`` the deflected section, ``rear``
    the rear arc (zero when absent). R_c is the front arc's compaction resistance.
    """

    Fz_front: jax.Array
    Fz_flat: jax.Array
    Fz_rear: jax.Array
    H_front: jax.Array
    H_flat: jax.Array
    H_rear: jax.Array
    T_front: jax.Array
    T_flat: jax.Array
    T_rear: jax.Array
    R_c: jax.Array

    @property
    def Fz(self) -> jax.Array:
        return self.Fz_front + self.Fz_flat + self.Fz_rear

    @property
    def H(self) -> jax.Array:
        return self.H_front + self.H_flat + self.H_rear

    @property
    def T(self) -> jax.Array:
        return self.T_front + self.T_flat + self.T_rear


def _arc_pieces(g, options):
    """Limits (lo, hi) and clustering of the four arc rows of :func:`_arc_integrals`.

    The sections of :func:`contact_sections`, with the front arc cut once more: at the
    zero θ_j of the shear displacement (:func:`front_shear_reversal`; braking only),
    where τ has a second-derivative jump and, for k ≪ rθ_f, a near-step, so that each
    row's integrand is smooth and Gauss–Legendre converges spectrally on it. Without a
    reversal the cut falls at the middle of [θ_m', θ_f] (a composite rule, never less
    exact). Rows: 0 = [p₂, θ_f] (σ_f, nodes clustered at θ_f), 1 = [θ_t, p₁] (σ_r),
    2 = rear arc (σ_r, clustered at θ_r), 3 = [p₁, p₂] (σ_f when it lies beyond θ_m',
    else σ_r), with p₁ = min(θ_m', θ_j'), p₂ = max(θ_m', θ_j').
    """
    limits = {code: (lo, hi) for code, lo, hi in contact_sections(g)}
    tm, tf = limits[FRONT_BEYOND_PEAK]
    theta_j, reverses = front_shear_reversal(g, options)
    cut = jnp.where(reverses, theta_j, 0.5 * (tm + tf))
    p1, p2 = jnp.minimum(tm, cut), jnp.maximum(tm, cut)
    rows = (
        (p2, tf, SINGULAR_END[FRONT_BEYOND_PEAK]),
        (limits[FRONT_BEFORE_PEAK][0], p1, SINGULAR_END[FRONT_BEFORE_PEAK]),
        (*limits[REAR_ARC], SINGULAR_END[REAR_ARC]),
        (p1, p2, None),
    )
    return rows, cut >= tm


def _arc_integrals(g, soil, wheel, options):
    """Per-row integrals over the four arc rows of :func:`_arc_pieces`, as one (4, q) batch.

    One batch instead of four calls keeps the traced graph (and compile time) small;
    each stress law is evaluated only on its own rows (row 3 takes the law of the side
    of θ_m' it lies on). Returns ∫(τ sinθ + σ cosθ), ∫τ cosθ, ∫σ sinθ, ∫τ, each of
    shape (4,); rows 0, 1, 3 are the front arc, row 2 the rear arc.
    """
    rows, middle_beyond_peak = _arc_pieces(g, options)
    pieces = [section_nodes(lo, hi, options.quad_order, end) for lo, hi, end in rows]
    theta = jnp.stack([p[0] for p in pieces])
    w = jnp.stack([p[1] for p in pieces])
    sig_f, j_f = section_stress(FRONT_BEYOND_PEAK, theta[0::3], g, soil, wheel, options)  # rows 0, 3
    sig_r, j_r = section_stress(FRONT_BEFORE_PEAK, theta[1:], g, soil, wheel, options)  # rows 1, 2, 3
    sig_mid = jnp.where(middle_beyond_peak, sig_f[1], sig_r[2])
    sigma = jnp.stack([sig_f[0], sig_r[0], sig_r[1], sig_mid])
    j = jnp.stack([j_f[0], j_r[0], j_r[1], j_f[1]])  # eq 11 on every arc row
    tau = shear_stress(sigma, j, soil)
    s, c = jnp.sin(theta), jnp.cos(theta)
    return (
        jnp.sum(w * (tau * s + sigma * c), axis=1),
        jnp.sum(w * tau * c, axis=1),
        jnp.sum(w * sigma * s, axis=1),
        jnp.sum(w * tau, axis=1),
    )


def vertical_force(g: ContactGeometry, soil: Soil, wheel: Wheel, options: ModelOptions) -> jax.Array:
    """F_z [N] (eq 13): the residual of the dynamic solve needs only this."""
    return section_forces(g, soil, wheel, options).Fz


def section_forces(g: ContactGeometry, soil: Soil, wheel: Wheel, options: ModelOptions) -> SectionForces:
    """All stress integrals of eqs 13–15 and 19, by section."""
    r, b = wheel.r, wheel.b
    # Front arc: σ_f beyond the peak, σ_r between θ_t and the peak (Table 1, θ_m > θ_t);
    # rear arc θ_r … −θ_t (zero length when λz ≤ δ_t).
    fz, hx, sx, ts = _arc_integrals(g, soil, wheel, options)
    fp = (fz[0] + fz[3], hx[0] + hx[3], sx[0] + sx[3], ts[0] + ts[3])
    fr = (fz[1], hx[1], sx[1], ts[1])
    rr = (fz[2], hx[2], sx[2], ts[2])

    # Flat section: x = (r − δ_t) tanθ, dx = (r − δ_t)/cos²θ dθ.
    theta, w = section_nodes(-g.theta_t, g.theta_t, options.quad_order)
    sig_t = sigma_flat(g, soil, wheel)  # uniform: a scalar keeps the flat moment exact
    _, j_t = section_stress(FLAT, theta, g, soil, wheel, options)
    tau_t = shear_stress(sig_t, j_t, soil)
    sec2 = 1.0 / jnp.cos(theta) ** 2
    flat_shear = jnp.sum(w * tau_t * sec2)
    flat_moment = jnp.sum(w * sig_t * jnp.tan(theta) * sec2)  # zero by symmetry; kept as printed
    lever_flat = r - g.delta_t
    lever_shear = r if options.torque == "tread" else lever_flat

    return SectionForces(
        Fz_front=r * b * (fp[0] + fr[0]),
        Fz_flat=sig_t * b * g.l_t,
        Fz_rear=r * b * rr[0],
        H_front=r * b * (fp[1] + fr[1]),
        H_flat=lever_flat * b * flat_shear,
        H_rear=r * b * (rr[1] - rr[2]),
        T_front=r * r * b * (fp[3] + fr[3]),
        T_flat=lever_shear * lever_flat * b * flat_shear + lever_flat**2 * b * flat_moment,
        T_rear=r * r * b * rr[3],
        R_c=r * b * (fp[2] + fr[2]),
    )


def flexing_resistance(wheel: Wheel, theta_t: jax.Array, delta_t: jax.Array) -> jax.Array:
    """R_w [N] (eq 16, Wong's form; θ_t in degrees where printed so, 0 for rigid)."""
    theta_deg = theta_t * (180.0 / math.pi)
    eps = 1.0 - jnp.exp(-wheel.k_e * delta_t / wheel.h)
    num = 3.581 * wheel.b * wheel.D**2 * wheel.P_w * eps * (0.0349 * theta_deg - jnp.sin(2.0 * theta_t))
    den = theta_deg * (wheel.D - 2.0 * delta_t)
    if wheel.rigid:
        return jnp.zeros_like(theta_t)
    return jnp.where(theta_t > 0, safe_div(num, den), 0.0)


def total_resistance(R_c: jax.Array, R_w: jax.Array) -> jax.Array:
    """R = R_c + R_w [N]: compaction plus flexing resistance (eq 15)."""
    return R_c + R_w


def drawbar_pull(H: jax.Array, R: jax.Array) -> jax.Array:
    """DP = H − R [N]: thrust less total resistance (eq 17)."""
    return H - R


def tractive_efficiency(DP: jax.Array, T: jax.Array, slip: jax.Array, r: jax.Array) -> jax.Array:
    """η = DP (1 − s) r / T [-] (eq 18): drawbar power over axle power, DP v / (T ω) with
    v = (1 − s) r ω (eq 9). Meaningful for driving slip 0 ≤ s ≤ 1; 0 where T = 0."""
    return safe_div(DP * (1.0 - slip) * r, T, fill=0.0)
