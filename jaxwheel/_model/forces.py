"""Wheel forces and torque from the stress field (eqs 13–17, 19) and the flexing
resistance R_w (eq 16, Wong's form).

Each quadrature row of :func:`jaxwheel._model.rows.quadrature_rows` (the contact sections, the
front arc split at θ_m where σ has a kink, every section cut at the zeros of j where τ
has one) is integrated with its own fixed Gauss–Legendre rule
(:mod:`jaxwheel._numerics.quadrature`), so each integrand is smooth on its interval; the 3-D
wheel (:mod:`jaxwheel._model.lateral`) integrates the same rows with its own shear stresses.
With docs/model.md's readings (front integrals over [θ_t, θ_f]):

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
import numpy as np

from .._numerics.quadrature import gauss_legendre
from .._numerics.safe import safe_div
from .._numerics.trig import TrigFunctions, functions
from .._params.options import ModelOptions
from .._params.soil import Soil
from .._params.wheel import Wheel
from .._pytree import pytree_dataclass
from .rows import quadrature_rows, shear_rates
from .stress import (
    FLAT,
    REAR_ARC,
    ContactGeometry,
    arc_normal_stress,
    arc_stress_coefficients,
    section_stress,
    shear_displacement_arc,
    shear_stress,
    sigma_flat,
)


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


def _block_nodes(rows, order: int, dtype):
    """Nodes θ and weights w, shape (rows, order), of rows of one Gauss–Legendre order.

    Row by row these are :func:`jaxwheel._numerics.quadrature.section_nodes` (the same values,
    bitwise): θ = O + S·U and w = (b − a)·V with origin O, signed span S and the constant
    node pattern U, V of the row's clustering (U = u, V = w_GL plain; U = u², V = 2u w_GL
    clustered, O = b and S = −(b − a) at the upper end). The limits are stacked per
    lane and broadcast against the constant pattern: no node array is concatenated.
    """
    u, wq = gauss_legendre(order)
    pattern_u, pattern_w, origin, span, length = [], [], [], [], []
    for _code, lo, hi, end, _order in rows:
        length.append(hi - lo)
        pattern_u.append(u if end is None else u**2)
        pattern_w.append(wq if end is None else 2.0 * u * wq)
        origin.append(hi if end == "b" else lo)
        span.append(-(hi - lo) if end == "b" else hi - lo)
    as_column = lambda xs: jnp.stack(xs)[:, None]  # noqa: E731
    theta = as_column(origin) + as_column(span) * jnp.asarray(np.stack(pattern_u), dtype)
    return theta, as_column(length) * jnp.asarray(np.stack(pattern_w), dtype)


def _row_blocks(rows):
    """The rows grouped into blocks of one kind (flat or arc) and one order, in row order."""
    blocks: dict[tuple[bool, int], list] = {}
    for row in rows:
        blocks.setdefault((row[0] == FLAT, row[4]), []).append(row)
    return blocks


def seed_shear(on_flat, theta, sigma, j, soil, trig):
    """The seed model's shear stress at the nodes: (τ,) (eq 10)."""
    return (shear_stress(sigma, j, soil, trig),)


def contact_integrals(g, soil, wheel, options, rates, shear=seed_shear, normal_only=False) -> dict:
    """The stress integrals over the quadrature rows, cut at the zeros of j(θ) of rates
    (α, β) (:mod:`jaxwheel._model.rows`), each row with its own ``quad_order``-point rule.

    ``shear(on_flat, θ, σ, j, soil, trig)`` gives the shear stresses at the nodes of the
    arcs (``on_flat`` False) or of the flat (``trig``: the sin, cos, tan of ``options.trig``,
    :func:`jaxwheel._numerics.trig.functions`): (τ,) for the seed model, (τ_x, τ_y) for the
    3-D wheel, whose τ_y adds the lateral integrals. σ is :func:`arc_normal_stress` on the
    arcs (both laws of eq 5 in one formula) and σ_t on the flat; j is eq 11 on the arcs
    and eq 12 on the flat. Rows of one kind and order are one block of shape
    (rows, order) (:func:`_block_nodes`), so the traced graph has one stress chain per
    block (three at most) and never concatenates node arrays: XLA fuses each chain into
    a few passes, where concatenated rows materialised every intermediate (the
    evaluation was memory-bound; docs/development.md). Returns, for the
    front and the rear arc, ∫(τ sinθ + σ cosθ), ∫τ cosθ, ∫σ sinθ, ∫τ; on the flat
    ∫τ/cos²θ and ∫σ_t tanθ/cos²θ, and σ_t; with τ_y also ∫τ_y, ∫τ_y sinθ (both arcs)
    and ∫τ_y/cos²θ, ∫τ_y tanθ/cos²θ (flat).

    ``normal_only`` computes only what F_z needs (the root finds' residual): the arcs'
    ∫(τ sinθ + σ cosθ) and σ_t; the flat's shear (which has no vertical component) and
    the other integrals are skipped. The sums it keeps are the same operations.
    """
    trig = functions(options.trig)
    rows = quadrature_rows(g, wheel, rates, options.quad_order, trig)
    dtype = jnp.result_type(g.theta_f)
    sig_t = sigma_flat(g, soil, wheel)  # uniform over the flat
    zero = jnp.zeros_like(sig_t)
    keys = ("fz",) if normal_only else ("fz", "hx", "sx", "ts")
    out = {k + side: zero for k in keys for side in ("_rear", "_front")}
    lat = dict(fy=zero, mz=zero, flat_fy=zero, flat_mz=zero)
    flat_shear = zero
    for (on_flat, order), block in _row_blocks(rows).items():
        if on_flat and normal_only:  # the flat's F_z is σ_t b l_t: no nodes needed
            continue
        theta, w = _block_nodes(block, order, dtype)
        if on_flat:
            # x = (r − δ_t) tanθ, dx = (r − δ_t)/cos²θ dθ; σ_t uniform.
            _, j = section_stress(FLAT, theta, g, soil, wheel, options)
            taus = shear(True, theta, jnp.broadcast_to(sig_t, theta.shape), j, soil, trig)
            sec2 = w / trig.cos(theta) ** 2
            flat_shear = flat_shear + jnp.sum(sec2 * taus[0])
            if len(taus) > 1:  # lateral shear (3-D wheel)
                lat["flat_fy"] = lat["flat_fy"] + jnp.sum(sec2 * taus[1])
                lat["flat_mz"] = lat["flat_mz"] + jnp.sum(sec2 * taus[1] * trig.tan(theta))
            continue
        coeffs = [arc_stress_coefficients(row[0], g) for row in block]
        centre, scale = (jnp.stack([c[i] for c in coeffs])[:, None] for i in (0, 1))
        sigma = arc_normal_stress(theta, centre, scale, g, soil, wheel, trig)
        j = shear_displacement_arc(theta, g, wheel, options)
        taus = shear(False, theta, sigma, j, soil, trig)
        s, c = trig.sin(theta), trig.cos(theta)
        rear = np.array([row[0] == REAR_ARC for row in block])
        integrands = (taus[0] * s + sigma * c, taus[0] * c, sigma * s, taus[0])
        for key, f in zip(keys, integrands[: len(keys)], strict=True):
            per_row = jnp.sum(w * f, axis=-1)
            if rear.any():
                out[key + "_rear"] = out[key + "_rear"] + jnp.sum(per_row[np.flatnonzero(rear)])
            if not rear.all():
                out[key + "_front"] = out[key + "_front"] + jnp.sum(per_row[np.flatnonzero(~rear)])
        if len(taus) > 1 and not normal_only:
            lat["fy"] = lat["fy"] + jnp.sum(w * taus[1])
            lat["mz"] = lat["mz"] + jnp.sum(w * taus[1] * s)
    # The flat's normal-stress moment about the axle, ∫σ_t tanθ/cos²θ dθ over [−θ_t, θ_t], is
    # σ_t [tan²θ/2] = 0 exactly (σ_t uniform): taken as 0, not as its Gauss sum, whose
    # rounding residue ~ε σ_t tan²θ_t was the largest float32 error of T (docs/model.md).
    out.update(flat_shear=flat_shear, flat_moment=zero, sig_t=sig_t)
    if normal_only:
        return {k: out[k] for k in ("fz_front", "fz_rear", "sig_t")}
    if shear is not seed_shear:
        out.update(lat)
    return out


def assemble_sections(sums: dict, g: ContactGeometry, wheel: Wheel, options: ModelOptions) -> SectionForces:
    """F_z, H, T by section and R_c (eqs 13–15, 19) from :func:`contact_integrals`."""
    r, b = wheel.r, wheel.b
    lever_flat = r - g.delta_t
    lever_shear = r if options.torque == "tread" else lever_flat
    flat_shear = sums["flat_shear"]
    return SectionForces(
        Fz_front=r * b * sums["fz_front"],
        Fz_flat=sums["sig_t"] * b * g.l_t,
        Fz_rear=r * b * sums["fz_rear"],
        H_front=r * b * sums["hx_front"],
        H_flat=lever_flat * b * flat_shear,
        H_rear=r * b * (sums["hx_rear"] - sums["sx_rear"]),
        T_front=r * r * b * sums["ts_front"],
        T_flat=lever_shear * lever_flat * b * flat_shear + lever_flat**2 * b * sums["flat_moment"],
        T_rear=r * r * b * sums["ts_rear"],
        R_c=r * b * sums["sx_front"],
    )


def vertical_force(g: ContactGeometry, soil: Soil, wheel: Wheel, options: ModelOptions) -> jax.Array:
    """F_z [N] (eq 13), the residual of the dynamic solve: :func:`section_forces`' F_z
    (front + flat + rear, the same sums) without the integrals F_z does not need."""
    sums = contact_integrals(g, soil, wheel, options, shear_rates(g.slip, options), normal_only=True)
    return normal_force(sums, g, wheel)


def normal_force(sums: dict, g: ContactGeometry, wheel: Wheel) -> jax.Array:
    """F_z = F_z,front + F_z,flat + F_z,rear [N] (eq 13) from :func:`contact_integrals`'
    sums, in :class:`SectionForces`' order of terms (so the residuals' F_z is theirs)."""
    r, b = wheel.r, wheel.b
    return r * b * sums["fz_front"] + sums["sig_t"] * b * g.l_t + r * b * sums["fz_rear"]


def section_forces(g: ContactGeometry, soil: Soil, wheel: Wheel, options: ModelOptions) -> SectionForces:
    """All stress integrals of eqs 13–15 and 19, by section (the seed model's j, eq 11–12)."""
    sums = contact_integrals(g, soil, wheel, options, shear_rates(g.slip, options))
    return assemble_sections(sums, g, wheel, options)


def flexing_resistance(
    wheel: Wheel, theta_t: jax.Array, delta_t: jax.Array, trig: TrigFunctions
) -> jax.Array:
    """R_w [N] (eq 16, Wong's form; θ_t in degrees where printed so, 0 for rigid); ``trig``:
    the program's sin (:func:`jaxwheel._numerics.trig.functions`)."""
    theta_deg = theta_t * (180.0 / math.pi)
    eps = 1.0 - jnp.exp(-wheel.k_e * delta_t / wheel.h)
    num = 3.581 * wheel.b * wheel.D**2 * wheel.P_w * eps * (0.0349 * theta_deg - trig.sin(2.0 * theta_t))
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
