"""Dynamic sinkage and traction performance at one slip (Sec 4.1, eqs 13–19).

Step 3 of Sec 4.1: with δ_t, l_t, θ_t fixed by the static solve, the dynamic sinkage
is the smallest z ∈ [δ_t, z_max] with F_z(z) = W (the paper's "increase z from z0");
z_max = r (below the axle, θ_f ≤ 90°) for the seed model and z_max = D (the wheel
buried to its top, θ_f ≤ 180°) for the 3-D model (``ModelOptions.lateral`` set), whose
CMU rows at β = 90° sink deeper than r (:func:`sinkage_limit`). The
unknown is the rut depth u = z − δ_t = (z_max − δ_t) x⁴ with x ∈ [0, 1], solved for x by
:func:`jaxwheel.first_root_secant` (the default; :func:`jaxwheel.first_root_newton` with
``solver="newton"``, :func:`jaxwheel.first_root` with ``solver="illinois"``) and
differentiated implicitly. Solving for u itself
(not for z or θ_f) keeps the flat-section stress (k_c/L + k_φ) u^n exact when u is far
below the resolution of z (stiff clays with small n give u ~ 1e-20 m); the x⁴ map makes
the coarse scan fine near u = 0 and still covers the whole range up to z_max. As a
safety net, a root whose balance |F_z − W| exceeds √ε·W is reported as not found. Then the forces follow
(eqs 14–17) and the tractive efficiency η = DP (1 − s) r / T (eq 18) for 0 ≤ s ≤ 1.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

from .._numerics.trig import functions
from .._params.load import Load
from .._params.options import DEFAULT_OPTIONS, ModelOptions
from .._params.soil import Soil
from .._params.wheel import Wheel
from .._solver.implicit import solve_and_evaluate
from .._solver.root import first_root_on_unit_interval
from .bulldozing import bulldozing_force
from .forces import (
    drawbar_pull,
    flexing_resistance,
    section_forces,
    total_resistance,
    vertical_force,
)
from .lateral import lateral_forces, lateral_vertical_force, slip_kinematics
from .performance import Performance, efficiency_and_flags, lane_flags
from .rft_solve import solve_rft
from .slip_sinkage import dynamic_soil
from .static import StaticState
from .stress import contact_geometry


def sinkage_limit(wheel: Wheel, options: ModelOptions = DEFAULT_OPTIONS) -> jax.Array:
    """z_max [m], the deepest sinkage the dynamic solve searches.

    Seed model: r, the axle (θ_f ≤ 90°, the paper's range). 3-D model: D = 2r, the
    wheel buried to its top (θ_f ≤ 180°): every formula on the path holds for θ_f past
    90° (docs/model.md, "The 3-D wheel", deep sinkage), and beyond z = D the soil
    surface lies above the wheel, where no entry angle exists. With λ ≤ 1 (its valid
    range) λz/r ≤ 2, so θ_r = −acos(1 − λz/r) stays defined up to z_max.
    """
    return wheel.r if options.lateral == "none" else 2.0 * wheel.r


def rut_depth(
    x: jax.Array, wheel: Wheel, static: StaticState, options: ModelOptions = DEFAULT_OPTIONS
) -> jax.Array:
    """u = (z_max − δ_t) x⁴ [m]: the solver's variable x ∈ [0, 1] mapped to the rut depth
    (z_max: :func:`sinkage_limit`)."""
    return (sinkage_limit(wheel, options) - static.delta_t) * x**4


def _forces(g, soil, wheel, beta, options):
    """(section forces, F_y, M_z): the seed model's, or the 3-D model's at slip angle β."""
    if options.lateral == "none":
        zero = jnp.zeros_like(g.z)
        return section_forces(g, soil, wheel, options), zero, zero
    lat = lateral_forces(g, soil, wheel, beta, options)
    Fy, Mz = lat.Fy_shear, lat.Mz_shear
    if options.bulldozing:
        F_u, M_u = bulldozing_force(g, soil, wheel, slip_kinematics(g.slip, beta, options)[2], options)
        Fy, Mz = Fy + F_u, Mz + M_u
    return lat.sections, Fy, Mz


def _dynamic_residual(x, args, options):
    # The seed model's residual takes no slip angle (its graph stays the seed's).
    soil, wheel, load, static, slip, *beta = args
    g = contact_geometry(rut_depth(x, wheel, static, options), soil, wheel, static, slip)
    if options.lateral == "none":
        return vertical_force(g, soil, wheel, options) - load.W
    return lateral_vertical_force(g, soil, wheel, beta[0], options) - load.W


def _solve_rut_variable(args, options):
    """x ∈ [0, 1] of the smallest root of F_z = W (rut depth u = (z_max − δ_t) x⁴), found flag.

    ``args`` = (soil, wheel, load, static, slip[, β]): :func:`_dynamic_residual`'s."""
    return first_root_on_unit_interval(_dynamic_residual, options, args, jnp.result_type(args[1].D))


def _contact_state(x, args, options):
    """(F_z − W, (geometry, section forces, F_y, M_z)) at the solver's variable x: the
    residual the root finder zeroes, evaluated with every force (:func:`solve_and_evaluate`)."""
    soil, wheel, load, static, slip, *beta = args
    beta = beta[0] if beta else jnp.zeros_like(slip)
    g = contact_geometry(rut_depth(x, wheel, static, options), soil, wheel, static, slip)
    sec, Fy, Mz = _forces(g, soil, wheel, beta, options)
    return sec.Fz - load.W, (g, sec, Fy, Mz)


def solve_dynamic(
    soil: Soil,
    wheel: Wheel,
    load: Load,
    static: StaticState,
    slip: jax.Array,
    options: ModelOptions = DEFAULT_OPTIONS,
    *,
    slip_angle: jax.Array = 0.0,
) -> Performance:
    """Dynamic sinkage, forces, torque and η of one lane at one scalar slip (Sec 4.1).

    The per-lane core: plain JAX (not jitted, not validated), vmappable and reverse-mode
    differentiable in every float field and in ``slip`` (implicit differentiation; no
    forward mode through ``jax.custom_vjp``). ``static`` is the unmasked result of
    :func:`jaxwheel.solve_static` for the same soil, wheel and load; the returned
    ``static`` is that same state (mask it with :meth:`StaticState.masked` to show it).
    Quantities the model cannot give are NaN and explained by ``validity``.
    :func:`jaxwheel.performance` and :func:`jaxwheel.sweep` are the validated, batched,
    jitted layer on top.

    ``slip_angle`` β [rad] ∈ [−π/2, π/2] needs ``options.lateral`` other than "none"
    or ``options.stress = "rft"`` (the seed model ignores it; RFT refuses a flexible
    wheel with ``ValueError``); out-of-range traced β is flagged
    (``validity.slip_angle_in_range``). With ``options.slip_sinkage`` the dynamic solve
    uses Ding et al.'s exponent n(s); ``static`` stays the solve at n.

    >>> import jaxwheel as jw
    >>> soil, wheels, load = jw.paper_case()
    >>> st = jw.solve_static(soil, wheels[2], load)
    >>> p = jw.solve_dynamic(soil, wheels[2], load, st, 0.3)
    >>> bool(p.valid)
    True
    """
    dtype = jnp.result_type(wheel.D)
    slip = jnp.asarray(slip, dtype)
    beta = jnp.asarray(slip_angle, dtype)
    if options.stress == "rft":  # docs/model.md, "Resistive-force theory"
        return solve_rft(soil, wheel, load, static, slip, options, beta)
    soil = dynamic_soil(soil, slip, options)
    # The seed model's solve takes no slip angle (its graph stays the seed's).
    args = (soil, wheel, load, static, slip) + ((beta,) if options.lateral != "none" else ())
    _, found, (g, sec, Fy, Mz) = solve_and_evaluate(_solve_rut_variable, _contact_state, options, args)
    balance_tol = jnp.sqrt(jnp.finfo(dtype).eps) * load.W
    found = found & (jnp.abs(sec.Fz - load.W) <= balance_tol)
    R_w = flexing_resistance(wheel, static.theta_t, static.delta_t, functions(options.trig))
    R = total_resistance(sec.R_c, R_w)
    DP = drawbar_pull(sec.H, R)
    T = sec.T
    eta, no_power, eta_exceeds = efficiency_and_flags(DP, T, slip, wheel.r)
    validity = lane_flags(soil, wheel, load, static, slip, beta, found, eta_exceeds, no_power)
    ok = static.feasible & found
    nan = jnp.asarray(jnp.nan, dtype)
    m = lambda x: jnp.where(ok, x, nan)  # noqa: E731
    return Performance(
        slip=slip,
        z=m(g.z),
        z_flat=m(g.z_flat),
        theta_f=m(g.theta_f),
        theta_r=m(g.theta_r),
        theta_m=m(g.theta_m),
        Fz=m(sec.Fz),
        H=m(sec.H),
        R_c=m(sec.R_c),
        R_w=m(R_w),
        R=m(R),
        DP=m(DP),
        T=m(T),
        eta=jnp.where(ok, eta, nan),
        slip_angle=beta,
        Fy=m(Fy),
        Mz=m(Mz),
        sections=jax.tree_util.tree_map(m, sec),
        static=static,
        validity=validity,
    )
