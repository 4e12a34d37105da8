"""The wheel at a slip angle β: shear displacement in the wheel frame, longitudinal and
lateral shear stress, and their forces and aligning moment (docs/model.md, "The 3-D wheel").

Kinematics (Ishigami et al. 2007, J. Field Robotics 24(3), Sec 3; the slip s is measured
against the carriage speed V along the track, as the CMU testbed defines it). In the
wheel frame the ground moves at V cos β forward and V sin β sideways, the rim at rω.
A rim point that entered the soil at θ_f has slid, at angle θ,

    j_x = r[a (θ_f − θ) − c_x (sin θ_f − sin θ)],   j_y = r c_y (θ_f − θ)        (arcs)
    j_x = j_x(θ_t) + (a − c_x) d,  j_y = j_y(θ_t) + c_y d,  d = r sin θ_t − (r − δ_t) tan θ   (flat)

with the clock of eq 11 (dt = dθ/ω): a = 1, c_x = (1 − s) cos β, c_y = (1 − s) sin β
(V/(rω) = 1 − s); and with the braked-wheel clock of ``braking="kinematic"`` for s < 0
(dt = r dθ/V): a = 1 + s, c_x = cos β, c_y = sin β (rω/V = 1 + s, s = −1 locked). With
Ishigami's own slip (against V cos β) c_y reads (1 − s_I) tan β; against the track
speed it is (1 − s) sin β, finite up to β = 90°. At β = 0 these are eqs 11 and 12.
The flat section shears sideways like the arcs: its soil slides across the tread at
V sin β while the tread crosses it, so j_y grows linearly with the distance along it.

Shear laws (``ModelOptions.lateral``), with τ_max = c + σ tan φ:

    "ishigami":  τ_x = τ_max m(j_x),  τ_y = τ_max m(j_y),  m(j) = sign(j)(1 − e^{−|j|/k})
    "isotropic": τ = τ_max (1 − e^{−|j|/k}) j/|j|,  |j| = √(j_x² + j_y²)

Ishigami et al. use k_x, k_y; here k_y = k (one modulus, an isotropic soil). Forces: the
seed model's eqs 13–15 and 19 with τ_x, plus

    F_y = rb∫_arcs τ_y dθ + (r − δ_t) b∫_flat τ_y/cos²θ dθ
    M_z = rb∫_arcs τ_y r sin θ dθ + (r − δ_t)² b∫_flat τ_y tan θ/cos²θ dθ

(M_z = ∫ x dF_y, x the distance ahead of the axle). F_y is the soil's force on the wheel,
positive for positive β (the CMU sign), odd in β; F_x, F_z, T are even in β.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

from .._numerics.safe import shear_mobilisation
from .._numerics.trig import TrigFunctions, functions
from .._params.options import ModelOptions
from .._params.soil import Soil
from .._params.wheel import Wheel
from .._pytree import pytree_dataclass
from .forces import SectionForces, assemble_sections, contact_integrals, normal_force
from .grousers import shear_radius
from .stress import ContactGeometry


@pytree_dataclass
class LateralForces:
    """Forces of the 3-D wheel: the seed model's sections with τ_x, and the lateral shear.

    Attributes:
        sections: F_z, H, T, R_c by section (eqs 13–15, 19) with the wheel-frame τ_x.
        Fy_shear: lateral force of the lateral shear stress [N].
        Mz_shear: its moment about the vertical axis through the axle [N·m].
    """

    sections: SectionForces
    Fy_shear: jax.Array
    Mz_shear: jax.Array


def slip_kinematics(slip: jax.Array, beta: jax.Array, options: ModelOptions):
    """(a, c_x, c_y) of the wheel-frame shear displacement (module docstring)."""
    trig = functions(options.trig)
    one = jnp.ones_like(slip)
    cb, sb = trig.cos(beta), trig.sin(beta)
    drive = (one, (1.0 - slip) * cb, (1.0 - slip) * sb)
    if options.braking == "paper":
        return drive
    brake = (1.0 + slip, cb * one, sb * one)
    return tuple(jnp.where(slip < 0, b, d) for b, d in zip(brake, drive, strict=True))


def displacement_arc(
    theta, g: ContactGeometry, wheel: Wheel, kin, trig: TrigFunctions
) -> tuple[jax.Array, jax.Array]:
    """(j_x, j_y) [m] on the arcs (r: the shear radius r_s of :mod:`jaxwheel._model.grousers`;
    ``trig``: the program's sin, :func:`jaxwheel._numerics.trig.functions`)."""
    a, c_x, c_y = kin
    d_theta = g.theta_f - theta
    r_s = shear_radius(wheel)
    return (
        r_s * (a * d_theta - c_x * (trig.sin(g.theta_f) - trig.sin(theta))),
        r_s * c_y * d_theta,
    )


def displacement_flat(
    theta, g: ContactGeometry, wheel: Wheel, kin, trig: TrigFunctions
) -> tuple[jax.Array, jax.Array]:
    """(j_x, j_y) [m] on the flat section: the arc's value at θ_t plus the slide along it."""
    a, c_x, c_y = kin
    jx_t, jy_t = displacement_arc(g.theta_t, g, wheel, kin, trig)
    d = wheel.r * trig.sin(g.theta_t) - (wheel.r - g.delta_t) * trig.tan(theta)
    return jx_t + (a - c_x) * d, jy_t + c_y * d


def shear_stresses(sigma, j_x, j_y, soil: Soil, options: ModelOptions) -> tuple[jax.Array, jax.Array]:
    """(τ_x, τ_y) [Pa] by the law ``options.lateral`` (module docstring)."""
    tau_max = soil.c + sigma * functions(options.trig).tan(soil.phi)
    if options.lateral == "isotropic":
        jn2 = j_x**2 + j_y**2
        pos = jn2 > 0
        jn = jnp.sqrt(jnp.where(pos, jn2, 1.0))  # double where: finite gradient at |j| = 0
        ratio = jnp.where(pos, -jnp.expm1(-jn / soil.k) / jn, 1.0 / soil.k)
        return tau_max * ratio * j_x, tau_max * ratio * j_y
    return tau_max * shear_mobilisation(j_x, soil.k), tau_max * shear_mobilisation(j_y, soil.k)


def _shear_3d(g: ContactGeometry, wheel: Wheel, kin, options: ModelOptions):
    """The 3-D model's shear for :func:`jaxwheel._model.forces.contact_integrals`: (τ_x, τ_y)
    from the displacements at slip kinematics ``kin`` (the seed model's j is unused)."""

    def shear(on_flat, theta, sigma, _j_seed, soil, trig):
        disp = displacement_flat if on_flat else displacement_arc
        return shear_stresses(sigma, *disp(theta, g, wheel, kin, trig), soil, options)

    return shear


def lateral_forces(
    g: ContactGeometry, soil: Soil, wheel: Wheel, beta: jax.Array, options: ModelOptions
) -> LateralForces:
    """Section forces (τ_x) and the lateral shear force and moment at slip angle β [rad].

    The seed model's integration (:func:`jaxwheel._model.forces.contact_integrals`: the same
    quadrature rows, cut at the zeros of j_x, and the same normal stress) with the 3-D
    model's shear stresses; τ_y adds the F_y and M_z integrals. At β = 0, j_x and the
    rows are the seed model's, so the forces are too.
    """
    r, b = wheel.r, wheel.b
    kin = slip_kinematics(g.slip, beta, options)
    sums = contact_integrals(g, soil, wheel, options, kin[:2], _shear_3d(g, wheel, kin, options))
    lever_flat = r - g.delta_t
    return LateralForces(
        sections=assemble_sections(sums, g, wheel, options),
        Fy_shear=r * b * sums["fy"] + lever_flat * b * sums["flat_fy"],
        Mz_shear=r * r * b * sums["mz"] + lever_flat**2 * b * sums["flat_mz"],
    )


def lateral_vertical_force(
    g: ContactGeometry, soil: Soil, wheel: Wheel, beta: jax.Array, options: ModelOptions
) -> jax.Array:
    """F_z [N] of the 3-D model at slip angle β, the residual of its dynamic solve:
    :func:`lateral_forces`' ``sections.Fz`` (the same sums) without the integrals F_z
    does not need (the flat's shear, H, R_c, T, F_y, M_z;
    :func:`jaxwheel._model.forces.vertical_force` for the seed model's)."""
    kin = slip_kinematics(g.slip, beta, options)
    shear = _shear_3d(g, wheel, kin, options)
    return normal_force(
        contact_integrals(g, soil, wheel, options, kin[:2], shear, normal_only=True), g, wheel
    )
