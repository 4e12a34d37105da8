"""One lane's traction performance: the result record, η and the validity flags.

Shared by the two soil models' dynamic solves (:mod:`jaxwheel._model.dynamic`, the
Wong–Reece model; :mod:`jaxwheel._model.rft_solve`, resistive-force theory), so that
both report the same quantities under the same flags.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

from .._outcomes import Validity
from .._params.ranges import TESTED_DOMAIN, in_range
from .._pytree import pytree_dataclass
from .forces import SectionForces, tractive_efficiency
from .static import StaticState


@pytree_dataclass
class Performance:
    """Wheel performance at one slip (or a batch of them). SI units: m, rad, N, N·m.

    Attributes:
        slip: slip ratio s (eq 9).
        z: dynamic sinkage of the undeformed circle.
        z_flat: rut depth z − δ_t (depth of the flat section).
        theta_f, theta_r, theta_m: entry, exit (negative) and peak-stress angles.
        Fz: vertical force (eq 13), equal to W at the solution.
        H: thrust (eq 14).
        R_c: compaction resistance of the front arc (eq 15).
        R_w: flexing resistance (eq 16).
        R: total resistance R_c + R_w (eq 15).
        DP: drawbar pull H − R (eq 17).
        T: driving torque (eq 19).
        eta: tractive efficiency (eq 18); NaN for braking slip (see ``validity.braking``)
            and where T ≤ 0 (``validity.eta_undefined``).
        slip_angle: slip angle β [rad] (the 3-D model; 0 for the seed model).
        Fy: lateral force of the soil on the wheel [N], positive for positive β (0 unless
            ``ModelOptions.lateral`` is set).
        Mz: aligning moment about the vertical axis through the axle [N·m], ∫ x dF_y with
            x ahead of the axle.
        sections: forces and torques by contact section.
        static: the static state the dynamic solve used.
        validity: flags; NaN fields are always explained here.
    """

    slip: jax.Array
    z: jax.Array
    z_flat: jax.Array
    theta_f: jax.Array
    theta_r: jax.Array
    theta_m: jax.Array
    Fz: jax.Array
    H: jax.Array
    R_c: jax.Array
    R_w: jax.Array
    R: jax.Array
    DP: jax.Array
    T: jax.Array
    eta: jax.Array
    slip_angle: jax.Array
    Fy: jax.Array
    Mz: jax.Array
    sections: SectionForces
    static: StaticState
    validity: Validity

    @property
    def valid(self) -> jax.Array:
        return self.validity.valid


def efficiency_and_flags(DP, T, slip, r) -> tuple[jax.Array, jax.Array, jax.Array]:
    """(η, no axle power, η > 1) of one lane: η (eq 18) where it is defined, else NaN.

    η = DP (1 − s) r / T is a driving efficiency: NaN for braking slip (s < 0), and NaN
    where no axle power goes in (T ≤ 0; at s = 0 on stiff clay T is zero to rounding, and
    the ratio's sign and size would be the rounding's), which is not a power-balance
    fault. η > 1 is (``Validity.eta_exceeds_one``).
    """
    driving = slip >= 0
    no_power = driving & ~(T > 0)
    eta = tractive_efficiency(DP, T, slip, r)
    exceeds = driving & ~no_power & (eta > 1.0)
    return jnp.where(driving & ~no_power, eta, jnp.nan), no_power, exceeds


def lane_flags(soil, wheel, load, static, slip, beta, found, eta_exceeds, no_power) -> Validity:
    """The lane's validity record (docs/model.md, "Validity flags")."""
    return Validity(
        static_equilibrium=static.feasible,
        dynamic_equilibrium=found & static.feasible,  # no dynamic state without a static one
        rigid=static.rigid,
        bottomed_out=static.bottomed_out,
        eta_exceeds_one=eta_exceeds & static.feasible & found,
        slip_in_range=(slip >= -1.0) & (slip <= 1.0),
        braking=slip < 0,
        params_in_range=in_range(soil, wheel, load),
        in_tested_domain=in_range(soil, wheel, load, TESTED_DOMAIN),
        slip_angle_in_range=(beta >= -0.5 * jnp.pi) & (beta <= 0.5 * jnp.pi),
        eta_undefined=no_power & static.feasible & found,
    )
