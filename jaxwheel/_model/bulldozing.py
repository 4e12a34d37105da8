"""Side-wall (bulldozing) force of a wheel at a slip angle (docs/model.md, "The 3-D wheel").

Ishigami et al. 2007 (J. Field Robotics 24(3), eqs for F_u) after Hegedus' bulldozing
resistance: the side face of the sinking wheel pushes the soil ahead of it sideways,

    F_u = ∫_{θ_r'}^{θ_f} R_b(h(θ)) (r − h(θ) cos θ) dθ,   h(θ) = r (cos θ − cos θ_f)
    R_b(h) = D_1 (c h + D_2 γ h²/2)
    D_1 = cot X_c + tan(X_c + φ),  D_2 = cot X_c + cot² X_c / cot φ,  X_c = π/4 − φ/2

with γ = ρ g the soil's unit weight (``Soil.gamma``). Ishigami et al. apply F_u on the
side toward which the wheel slides (a sign of the lateral velocity). Here each element
is mobilised by the Janosi–Hanamoto factor of the lateral displacement of the rim there,
m(j_y(θ)) = sign(j_y)(1 − e^{−|j_y|/k}), j_y = r c_y (θ_f − θ): this reading keeps F_u
odd in β, zero at β = 0 and differentiable through it (no sign(β) kink). Its moment is
M_u = ∫ (same integrand) r sin θ dθ (lever: the element's distance ahead of the axle).

Left out: the side face is the undeformed disc (a flexible wheel's flattened cap is not
removed); the passive wedge does not change the sinkage (no vertical component).
"""

from __future__ import annotations

import math

import jax
import jax.numpy as jnp

from .._numerics.quadrature import section_nodes
from .._numerics.safe import safe_pow, shear_mobilisation
from .._numerics.trig import TrigFunctions, functions
from .._params.options import ModelOptions
from .._params.soil import Soil
from .._params.wheel import Wheel
from .grousers import shear_radius
from .stress import ContactGeometry


def bulldozing_coefficients(phi: jax.Array, trig: TrigFunctions) -> tuple[jax.Array, jax.Array]:
    """(D_1, D_2) [-] of Hegedus' bulldozing resistance (``trig``: the program's tan,
    :func:`jaxwheel._numerics.trig.functions`)."""
    x_c = math.pi / 4 - phi / 2
    cot_x = 1.0 / trig.tan(x_c)
    return cot_x + trig.tan(x_c + phi), cot_x + cot_x**2 * trig.tan(phi)


def bulldozing_force(
    g: ContactGeometry, soil: Soil, wheel: Wheel, c_y: jax.Array, options: ModelOptions
) -> tuple[jax.Array, jax.Array]:
    """(F_u [N], M_u [N·m]) of the side wall; ``c_y`` is the lateral slide rate (see
    :func:`jaxwheel._model.lateral.slip_kinematics`)."""
    trig = functions(options.trig)
    r = wheel.r
    theta, w = section_nodes(g.theta_rear, g.theta_f, options.quad_order)
    h = r * 2.0 * trig.sin(0.5 * (g.theta_f + theta)) * trig.sin(0.5 * (g.theta_f - theta))
    h = safe_pow(h, 1.0)  # depth ≥ 0
    d1, d2 = bulldozing_coefficients(soil.phi, trig)
    r_b = d1 * (soil.c * h + d2 * soil.gamma * h**2 / 2.0)
    m = shear_mobilisation(shear_radius(wheel) * c_y * (g.theta_f - theta), soil.k)  # j_y of the rim
    dens = r_b * (r - h * trig.cos(theta)) * m
    return jnp.sum(w * dens), jnp.sum(w * dens * r * trig.sin(theta))
