"""Grousers: the soil is sheared at the grouser-tip circle (docs/model.md, "Grousers").

Ding et al. (2011, J. Terramechanics 48(1), 27–45) replace the wheel radius in the shear
displacement by an effective shearing radius r_s = r + λ_s h_g (grouser height h_g,
0 ≤ λ_s ≤ 1 fitted to their wheels); the CMU 3-D terramechanics model of the grousered
K10-mini wheel uses r_s = r + h_g (data README, ``set_rover_params.m``), λ_s = 1, which
is the reading here: soil trapped between the grousers turns with the wheel, and the
shear surface is the tip circle. On the arcs of every shear law (eq 11, its braked form,
and the 3-D wheel's j_x, j_y)

    j = r_s [a (θ_f − θ) − c_x (sin θ_f − sin θ)],   j_y = r_s c_y (θ_f − θ)

with the slip s read as Ding et al.'s slip of the tip circle, s = 1 − v/(r_s ω). The
contact geometry (θ_f, θ_r from the sinkage of the rim circle r), the normal stress and
the force integrals stay those of the smooth wheel of radius r; the flat section's slide
term keeps its geometric distance (eq 12). With no grousers r_s = r exactly and the
model's graph is the seed model's (the branch is static).

``Wheel.grouser_count`` N is structural (a static int): in this phase-averaged reading
of dense grousers it only says whether the wheel has grousers (N = 0: smooth, and
``grouser_height`` must be 0). Nothing here depends on N otherwise; a float leaf with a
zero derivative everywhere would only invite fitting it.
"""

from __future__ import annotations

import jax

from .._params.wheel import Wheel


def has_grousers(wheel: Wheel) -> bool:
    """Whether the wheel carries grousers (static: ``grouser_count > 0``)."""
    return wheel.grouser_count > 0


def shear_radius(wheel: Wheel) -> jax.Array:
    """r_s [m]: the radius at which the rim shears the soil, r + h_g with grousers, else r.

    >>> import jaxwheel as jw
    >>> round(float(jw.shear_radius(jw.Wheel.rigid_wheel(0.116, 0.05, 0.005, 12))), 6)
    0.063
    """
    if has_grousers(wheel):
        return wheel.r + wheel.grouser_height
    return wheel.r
