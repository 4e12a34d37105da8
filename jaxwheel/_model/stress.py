"""Normal stress σ(θ), shear displacement j(θ) and shear stress τ(θ) (eqs 5–12, Table 1).

θ is measured from the downward vertical through the axle, positive toward the front.
Contact sections (docs/model.md, Table 1 read as one field; :func:`contact_sections` and
:func:`section_stress` are the one place that says which law applies where):

    front arc   θ_t ≤ θ ≤ θ_f : σ_f on [θ_m, θ_f], σ_r on [θ_t, θ_m) when θ_m > θ_t
    flat        −θ_t ≤ θ < θ_t : σ_t (uniform)
    rear arc    θ_r ≤ θ < −θ_t : σ_r (present only when θ_r < −θ_t, i.e. λz > δ_t)

    σ_f = σ_m (cos θ − cos θ_f)^n,                     σ_m = r^n (k_c/b + k_φ)   (eq 5)
    σ_r = σ_m {cos[θ_f − (θ − θ_r)(θ_f − θ_m)/(θ_m − θ_r)] − cos θ_f}^n           (eq 5, Wong–Reece sign)
    σ_t = (k_c/L + k_φ)(z − δ_t)^n,  L = min(l_t, b)                             (eq 5)
    θ_f = acos(1 − z/r),  θ_r = −acos(1 − λz/r),  θ_m = (a_0 + a_1 s) θ_f        (eqs 6–8)

    j_arc  = r[θ_f − θ − (1 − s)(sin θ_f − sin θ)]                               (eq 11)
    j_flat = j_arc(θ_t) + s (r sin θ_t − (r − δ_t) tan θ)                         (eq 12)
    τ = sign(j)(c + σ tan φ)(1 − exp(−|j|/k))                                    (eq 10)

With ``braking="kinematic"`` and s < 0, eq 11 becomes the braked-wheel form
j = r[(1+s)(θ_f − θ) − (sin θ_f − sin θ)] (eq 11 rescaled by rω/v), whose s = −1 is a
locked wheel; eq 12 keeps its form with that j(θ_t).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

from .._numerics.safe import safe_div, safe_pow, safe_sqrt, shear_mobilisation
from .._numerics.trig import TrigFunctions, functions
from .._params.options import ModelOptions
from .._params.soil import Soil
from .._params.wheel import Wheel
from .._pytree import pytree_dataclass
from .bekker import bekker_modulus
from .grousers import shear_radius


@pytree_dataclass
class ContactGeometry:
    """Angles [rad] and depths [m] of one dynamic contact patch.

    Attributes:
        z: sinkage of the undeformed wheel circle.
        z_flat: rut depth z − δ_t, the depth of the flat section (= z for a rigid wheel).
        theta_f: entry angle (eq 6).
        theta_r: exit angle, negative (eq 7).
        theta_m: angle of the normal-stress peak (eq 8).
        theta_t: half-angle of the flat section (static solve).
        delta_t: deflection (static solve).
        l_t: flat length (static solve).
        slip: slip ratio s.
    """

    z: jax.Array
    z_flat: jax.Array
    theta_f: jax.Array
    theta_r: jax.Array
    theta_m: jax.Array
    theta_t: jax.Array
    delta_t: jax.Array
    l_t: jax.Array
    slip: jax.Array

    @property
    def theta_m_front(self) -> jax.Array:
        """θ_m clipped to the front arc [θ_t, θ_f]: where σ_r hands over to σ_f there."""
        return jnp.clip(self.theta_m, self.theta_t, self.theta_f)

    @property
    def theta_rear(self) -> jax.Array:
        """Lower limit of the rear arc: θ_r if the rear arc exists, else −θ_t (zero length)."""
        return jnp.minimum(self.theta_r, -self.theta_t)

    @property
    def has_rear_arc(self) -> jax.Array:
        return self.theta_r < -self.theta_t


def contact_geometry(z_flat: jax.Array, soil: Soil, wheel: Wheel, static, slip) -> ContactGeometry:
    """Contact angles for rut depth z − δ_t (the dynamic solve's unknown), eqs 6–8.

    The angles use 1 − cos θ = 2 sin²(θ/2), i.e. θ_f = 2 asin √(z/2r), which keeps full
    relative precision for small sinkage where acos(1 − z/r) would not.
    """
    r = wheel.r
    z = static.delta_t + z_flat
    theta_f = 2.0 * jnp.arcsin(jnp.sqrt(jnp.clip(z / (2.0 * r), 0.0, 1.0)))
    # safe_sqrt: finite gradient at λz = 0 (see docs/model.md on ∂/∂λ at λ = 0)
    theta_r = -2.0 * jnp.arcsin(safe_sqrt(jnp.clip(soil.lam * z / (2.0 * r), 0.0, 1.0)))
    theta_m = (soil.a_0 + soil.a_1 * slip) * theta_f
    return ContactGeometry(
        z=z,
        z_flat=z_flat,
        theta_f=theta_f,
        theta_r=theta_r,
        theta_m=theta_m,
        theta_t=static.theta_t,
        delta_t=static.delta_t,
        l_t=static.l_t,
        slip=slip,
    )


def peak_stress(soil: Soil, wheel: Wheel) -> jax.Array:
    """σ_m = r^n (k_c/b + k_φ) [Pa] (eq 5)."""
    return wheel.r**soil.n * bekker_modulus(soil, wheel.b)


def arc_normal_stress(
    theta, centre, scale, g: ContactGeometry, soil: Soil, wheel: Wheel, trig: TrigFunctions
) -> jax.Array:
    """σ [Pa] on the arcs, both laws of eq 5 in one: σ_m (cos θ_e − cos θ_f)^n at the angle
    θ_e = θ_f − d, d = (θ − centre)·scale (:func:`arc_stress_coefficients`).

    cos θ_e − cos θ_f = 2 sin(θ_f − d/2) sin(d/2) is written with d itself (forming θ_e
    and subtracting θ_f again would lose d's digits where d is small: at θ_f for σ_f,
    at θ_r for σ_r). ``centre`` and ``scale`` broadcast against θ, so the force integrals
    evaluate the rows of both laws as one block (:func:`jaxwheel._model.forces.contact_integrals`).
    ``trig``: the program's sin, cos, tan (:func:`jaxwheel._numerics.trig.functions`).
    """
    d = (theta - centre) * scale  # θ_f minus the angle whose σ_f this point takes
    cos_diff = 2.0 * trig.sin(g.theta_f - 0.5 * d) * trig.sin(0.5 * d)
    return peak_stress(soil, wheel) * safe_pow(cos_diff, soil.n)


def arc_stress_coefficients(code: int, g: ContactGeometry) -> tuple[jax.Array, jax.Array]:
    """(centre, scale) of :func:`arc_normal_stress` for arc section ``code``.

    σ_f beyond the peak: d = θ_f − θ, i.e. (θ_f, −1). σ_r before it and on the rear arc
    (Wong–Reece): d = (θ − θ_r)(θ_f − θ_m)/(θ_m − θ_r), i.e. (θ_r, that ratio).
    """
    if code == FRONT_BEYOND_PEAK:
        return g.theta_f, -jnp.ones_like(g.theta_f)
    return g.theta_r, safe_div(g.theta_f - g.theta_m, g.theta_m - g.theta_r)


def sigma_front(theta, g: ContactGeometry, soil: Soil, wheel: Wheel, trig: TrigFunctions) -> jax.Array:
    """σ_f(θ) = σ_m (cos θ − cos θ_f)^n [Pa], the stress ahead of the peak (eq 5)."""
    return arc_normal_stress(theta, *arc_stress_coefficients(FRONT_BEYOND_PEAK, g), g, soil, wheel, trig)


def sigma_rear(theta, g: ContactGeometry, soil: Soil, wheel: Wheel, trig: TrigFunctions) -> jax.Array:
    """σ_r(θ) [Pa], the stress behind the peak, Wong–Reece form (eq 5 with its sign): the
    σ_f of the angle θ_f − (θ − θ_r)(θ_f − θ_m)/(θ_m − θ_r) (:func:`arc_normal_stress`)."""
    return arc_normal_stress(theta, *arc_stress_coefficients(REAR_ARC, g), g, soil, wheel, trig)


def sigma_flat(g: ContactGeometry, soil: Soil, wheel: Wheel) -> jax.Array:
    """σ_t [Pa], uniform on the flat section; 0 for a rigid wheel (l_t = 0) (eq 5)."""
    modulus = bekker_modulus(soil, jnp.minimum(g.l_t, wheel.b))  # L = min(l_t, b), eq 4
    return jnp.where(g.l_t > 0, modulus, 0.0) * safe_pow(g.z_flat, soil.n)


def shear_displacement_arc(theta, g: ContactGeometry, wheel: Wheel, options: ModelOptions) -> jax.Array:
    """j(θ) [m] on the arcs (eq 11; braked-wheel form for s < 0 under ``kinematic``);
    r is the shear radius r_s = r + h_g of a grousered wheel (:mod:`jaxwheel._model.grousers`)."""
    return _arc_displacement(0.5 * (g.theta_f - theta), g, wheel, options)


def _arc_displacement(h, g: ContactGeometry, wheel: Wheel, options: ModelOptions) -> jax.Array:
    """j [m] of eq 11 at the angle θ = θ_f − 2h, written in h = (θ_f − θ)/2.

    With m = (θ_f + θ)/2 = θ_f − h: θ_f − θ = 2h, sin θ_f − sin θ = 2 cos m sin h, and
    their difference 2(h − sin h) + 4 sin h sin²(m/2), each term free of cancellation
    (at small slip the printed form subtracts two nearly equal numbers; docs/model.md,
    "float32"): j_paper/r = base + s (sin θ_f − sin θ), j_braked/r = base + s (θ_f − θ).
    """
    trig = functions(options.trig)
    r = shear_radius(wheel)
    s = g.slip
    sin_h = trig.sin(h)
    d_theta = 2.0 * h
    d_sin = 2.0 * trig.cos(g.theta_f - h) * sin_h
    base = 2.0 * _h_minus_sin(h, trig) + 4.0 * sin_h * trig.sin(0.5 * (g.theta_f - h)) ** 2
    j_paper = r * (base + s * d_sin)
    if options.braking == "paper":
        return j_paper
    j_braked = r * (base + s * d_theta)
    return jnp.where(s < 0, j_braked, j_paper)


def _h_minus_sin(h, trig: TrigFunctions):
    """h − sin h without cancellation: its Taylor series h³/3! − h⁵/5! + … (Horner, to
    h¹⁹, truncation below 1e-17 relative) for |h| < 1, the plain difference beyond
    (where it loses at most a factor 6/h² ≤ 6 of relative precision)."""
    h2 = h * h
    series = jnp.ones_like(h)
    for k in range(9, 1, -1):  # 1 − h²/(4·5)(1 − h²/(6·7)(… (1 − h²/(18·19))))
        series = 1.0 - h2 / (2.0 * k * (2.0 * k + 1.0)) * series
    small = jnp.abs(h) < 1.0
    return jnp.where(small, h * h2 / 6.0 * series, h - trig.sin(h))


def shear_displacement_flat(theta, g: ContactGeometry, wheel: Wheel, options: ModelOptions) -> jax.Array:
    """j(θ) [m] on the flat section (eq 12): j(θ_t) plus the slip of the tread along it."""
    trig = functions(options.trig)
    r = wheel.r
    j_t = _arc_displacement(_front_half_span(g, wheel, trig), g, wheel, options)
    return j_t + g.slip * (r * trig.sin(g.theta_t) - (r - g.delta_t) * trig.tan(theta))


def _front_half_span(g: ContactGeometry, wheel: Wheel, trig: TrigFunctions) -> jax.Array:
    """(θ_f − θ_t)/2 [rad] from the rut depth itself, not as a difference of the angles.

    sin²(θ_f/2) − sin²(θ_t/2) = (z − δ_t)/(2r) (eqs 3, 6) and sin²A − sin²B =
    sin(A + B) sin(A − B) give sin((θ_f − θ_t)/2) = (z − δ_t) / (2r sin((θ_f + θ_t)/2)).
    Where the front arc is short (a deep flat section) θ_f − θ_t would keep only the
    digits its two nearly equal operands do not share, and j(θ_t) carries the whole flat.
    """
    den = 2.0 * wheel.r * trig.sin(0.5 * (g.theta_f + g.theta_t))
    return jnp.arcsin(jnp.clip(safe_div(g.z_flat, den), 0.0, 1.0))


def shear_stress(sigma, j, soil: Soil, trig: TrigFunctions) -> jax.Array:
    """τ = sign(j)(c + σ tan φ)(1 − exp(−|j|/k)) [Pa] (eq 10, odd in j)."""
    return (soil.c + sigma * trig.tan(soil.phi)) * shear_mobilisation(j, soil.k)


#: Section codes, in θ order from the rear end of contact to θ_f (Table 1).
REAR_ARC, FLAT, FRONT_BEFORE_PEAK, FRONT_BEYOND_PEAK = 0, 1, 2, 3
#: Their names, indexed by code.
SECTION_NAMES: tuple[str, ...] = ("rear arc", "flat", "front arc (sigma_r)", "front arc (sigma_f)")
#: The patch end at which each section's stress falls to zero like (distance)^n (for
#: clustered quadrature nodes, :func:`jaxwheel._numerics.quadrature.section_nodes`), or None.
SINGULAR_END: dict[int, str | None] = {
    REAR_ARC: "a",
    FLAT: None,
    FRONT_BEFORE_PEAK: None,
    FRONT_BEYOND_PEAK: "b",
}


#: The section codes of :func:`contact_sections`, in θ order.
SECTION_ORDER: tuple[int, ...] = (REAR_ARC, FLAT, FRONT_BEFORE_PEAK, FRONT_BEYOND_PEAK)


def contact_sections(g: ContactGeometry) -> tuple[tuple[int, jax.Array, jax.Array], ...]:
    """(code, θ_lo, θ_hi) of each contact section, in θ order (Table 1 as one field;
    the codes are :data:`SECTION_ORDER`).

    rear arc [θ_r', −θ_t], flat [−θ_t, θ_t], front arc before the peak [θ_t, θ_m'] and
    beyond it [θ_m', θ_f], with θ_r' = min(θ_r, −θ_t) and θ_m' = clip(θ_m, θ_t, θ_f): a
    section that is absent has zero length.
    """
    tm = g.theta_m_front
    limits = ((g.theta_rear, -g.theta_t), (-g.theta_t, g.theta_t), (g.theta_t, tm), (tm, g.theta_f))
    return tuple((code, lo, hi) for code, (lo, hi) in zip(SECTION_ORDER, limits, strict=True))


def section_stress(
    code: int, theta: jax.Array, g: ContactGeometry, soil: Soil, wheel: Wheel, options: ModelOptions
) -> tuple[jax.Array, jax.Array]:
    """Normal stress σ [Pa] and shear displacement j [m] at angles θ of section ``code``.

    σ_f beyond the peak, σ_r before it and on the rear arc, σ_t on the flat; j from
    eq 11 on the arcs and eq 12 on the flat. ``code`` is a Python int (static).
    """
    if code == FLAT:
        sigma = jnp.broadcast_to(sigma_flat(g, soil, wheel), jnp.shape(theta))
        return sigma, shear_displacement_flat(theta, g, wheel, options)
    law = sigma_front if code == FRONT_BEYOND_PEAK else sigma_rear
    sigma = law(theta, g, soil, wheel, functions(options.trig))
    return sigma, shear_displacement_arc(theta, g, wheel, options)
