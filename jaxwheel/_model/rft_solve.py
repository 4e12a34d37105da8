"""Sinkage of a rigid wheel on an RFT soil from the vertical balance F_z(z) = W.

The unknown z ∈ [0, D] is solved as x ∈ [0, 1], z = D x² (F_z ~ z^{3/2} near 0 becomes
~x³, and the scan is fine near the surface), by the dynamic solve's root finder
(:func:`jaxwheel.first_root_secant` or the one ``ModelOptions.solver`` names, its scan
and first steps at ``coarse_order``) and differentiated implicitly through
:func:`jaxwheel._solver.implicit.solve_and_evaluate`, as the Wong–Reece model is
(:mod:`jaxwheel._model.dynamic`). A lane whose scan finds no sign change (the buried wheel
still carries less than W) returns ``dynamic_found = False``; a root whose balance misses
W by more than √ε·W is reported as not found.
"""

from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp

from .._solver.implicit import solve_and_evaluate
from .._solver.root import first_root_on_unit_interval
from .forces import SectionForces
from .performance import Performance, efficiency_and_flags, lane_flags
from .rft_wheel import rft_forces


def check_rft_wheel(wheel) -> None:
    """Refuse a flexible wheel on an RFT soil (``Wheel.rigid`` is static: this runs at trace)."""
    if not wheel.rigid:
        raise ValueError(
            "ModelOptions(stress='rft') models a rigid wheel only; got a flexible wheel "
            "(Wheel.rigid = False): use Wheel.rigid_wheel(D, b)"
        )


def _evaluate(x, args, options):
    """(F_z − W, RftForces) at the solver's variable x (z = D x²)."""
    soil, wheel, load, slip, beta = args
    z = wheel.D * x**2
    out = rft_forces(z, soil, wheel, slip, beta, options.quad_order, ploughing=options.ploughing)
    return out.F[2] - load.W, (z, out)


def _residual(x, args, options):
    return _evaluate(x, args, options)[0]


def _find(args, options):
    return first_root_on_unit_interval(_residual, options, args, jnp.result_type(args[1].D))


def _sections(out, dtype):
    """SectionForces under RFT: ``front`` is the rim, ``flat`` the two side faces, no rear."""
    zero = jnp.zeros((), dtype)
    return SectionForces(
        Fz_front=out.F_rim[2], Fz_flat=out.F_faces[2], Fz_rear=zero,
        H_front=out.F_rim[0], H_flat=out.F_faces[0], H_rear=zero,
        T_front=-out.M_rim[1], T_flat=-out.M_faces[1], T_rear=zero, R_c=zero,
    )  # fmt: skip


def solve_rft(soil, wheel, load, static, slip, options, beta):
    """:func:`jaxwheel.solve_dynamic` under ``ModelOptions(stress="rft")`` (one lane).

    Performance fields: z the sinkage, DP = H = F_x (the net longitudinal force; R_c,
    R_w, R are 0: RFT does not split thrust from resistance), Fy, Fz, T = −M_y, Mz =
    Σ(p_x dF_y − p_y dF_x) (side faces included), θ_f = θ_e and θ_r = −θ_e the edges of
    the immersed arc, z_flat = z, θ_m = NaN (no stress peak), η as eq 18.
    """
    check_rft_wheel(wheel)
    dtype = jnp.result_type(wheel.D)
    args = (soil, wheel, load, slip, beta)
    _, found, (z, out) = solve_and_evaluate(_find, _evaluate, options, args)
    found = found & (jnp.abs(out.F[2] - load.W) <= jnp.sqrt(jnp.finfo(dtype).eps) * load.W)
    DP, T = out.F[0], out.T
    eta, no_power, exceeds = efficiency_and_flags(DP, T, slip, wheel.r)
    feasible = dataclasses.replace(static, feasible=jnp.asarray(True), bottomed_out=jnp.asarray(False))
    validity = lane_flags(soil, wheel, load, feasible, slip, beta, found, exceeds, no_power)
    nan = jnp.asarray(jnp.nan, dtype)
    m = lambda x: jnp.where(found, x, nan)  # noqa: E731
    theta_e = jnp.arccos(jnp.clip(1.0 - z / wheel.r, -1.0, 1.0))
    zero = jnp.zeros((), dtype)
    return Performance(
        slip=slip, z=m(z), z_flat=m(z), theta_f=m(theta_e), theta_r=m(-theta_e), theta_m=nan,
        Fz=m(out.F[2]), H=m(DP), R_c=m(zero), R_w=m(zero), R=m(zero), DP=m(DP), T=m(T),
        eta=jnp.where(found, eta, nan), slip_angle=beta, Fy=m(out.F[1]), Mz=m(out.M[2]),
        sections=jax.tree_util.tree_map(m, _sections(out, dtype)), static=static, validity=validity,
    )  # fmt: skip
