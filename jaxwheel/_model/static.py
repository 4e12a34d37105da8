"""Static deflection and sinkage (seed paper Sec 3.1, eqs 1–4, as read in docs/model.md).

At rest the load W is carried by the flat section (F_w = P_w b l_t) and by the two
circular arcs beside it (2 F_s):

    F_z0(δ_t) = P_w b l_t + 2 F_s                                         (eq 1)
    F_s = b (k_c/l_t + k_φ) √D (z0+δ_t)^(n−1)
          × {(3−n)[(z0+δ_t)^{3/2} − δ_t^{3/2}] − 3 z0 √δ_t} / 3            (eq 2, corrected)
    l_t = 2 √(D δ_t − δ_t²) = 2 r sin θ_t,  cos θ_t = 1 − δ_t/r            (eq 3)
    z0  = (P_w / (k_c/L + k_φ))^{1/n},  L = min(l_t, b)                    (eq 4)

The unknown is solved as the deflection angle θ_t ∈ [0.5°, 90°] (a scan uniform in θ_t
resolves small deflections well), by :func:`jaxwheel.first_root`'s cell and Illinois
steps, in two brackets split at the kink of F_z0 where l_t = b (eq 4), 128 scan points
each (one scan, :func:`static_scan`, also gives the largest load). If the
residual is already non-negative at θ_t = 0.5°, the smallest root lies below the cut and
the wheel is rigid (Sec 3.1): δ_t = l_t = θ_t = 0 and z0 is Bekker's closed form with
both arcs loaded,

    z0 = [3 W / (2 (3−n) b k √D)]^{2/(2n+1)},  k = k_c/b + k_φ.

The flat section carries at most P_w b D; when no δ_t ≤ r balances W there is no static
equilibrium (``feasible = False`` and ``max_load`` says how much the wheel can carry).
"""

from __future__ import annotations

import dataclasses
import math

import jax
import jax.numpy as jnp
import numpy as np

from .._numerics.safe import safe_div, safe_pow, safe_sqrt
from .._numerics.trig import XLA, TrigFunctions, functions
from .._params.load import Load
from .._params.options import DEFAULT_OPTIONS, ModelOptions
from .._params.soil import Soil
from .._params.wheel import Wheel
from .._pytree import pytree_dataclass
from .._solver.root import first_root_of_scan
from .bekker import bekker_modulus, rigid_max_load, rigid_static_sinkage

#: Deflection angle below which the wheel counts as rigid (Sec 3.1) [rad].
RIGID_CUT_RAD = math.radians(0.5)
#: Scan points per bracket of the static root find and of the largest-load scan. The
#: static solve runs once per design, so a fine scan is cheap; it must resolve root
#: windows narrower than a degree (a coarser scan stepped over them, tests/test_properties.py).
STATIC_SCAN_POINTS = 128


@pytree_dataclass
class StaticState:
    """Result of the static solve. Lengths in m, angles in rad, forces in N.

    Attributes:
        delta_t: wheel deflection δ_t (0 for a rigid wheel).
        l_t: flat-section length l_t (eq 3).
        theta_t: half-angle θ_t of the flat section, cos θ_t = 1 − δ_t/r.
        z0: static depth of the flat section (flexible) or static sinkage (rigid) (eq 4).
        rigid: the wheel is rigid (asked for, or θ_t < 0.5°).
        feasible: a static equilibrium exists (otherwise the lengths are NaN in the
            public result).
        bottomed_out: δ_t > h: the deflection exceeds the deformable section height.
        max_load: the largest load F_z0 this wheel reaches for δ_t ≤ r (flexible: maximum
            of a 2 × 128-point scan of θ_t split at the kink l_t = b; rigid, also rigid by
            the cut: the load that sinks it to the axle).
    """

    delta_t: jax.Array
    l_t: jax.Array
    theta_t: jax.Array
    z0: jax.Array
    rigid: jax.Array
    feasible: jax.Array
    bottomed_out: jax.Array
    max_load: jax.Array

    @property
    def sinkage(self) -> jax.Array:
        """Static sinkage of the undeformed wheel circle, z0 + δ_t [m]."""
        return self.z0 + self.delta_t

    def masked(self) -> StaticState:
        """NaN in the length/angle fields of lanes without a static equilibrium.

        :func:`solve_static` keeps finite placeholders there (downstream code and
        gradients need finite values in every lane); public results are masked.
        """
        nan = jnp.asarray(jnp.nan, self.z0.dtype)
        m = lambda x: jnp.where(self.feasible, x, nan)  # noqa: E731
        return dataclasses.replace(
            self, delta_t=m(self.delta_t), l_t=m(self.l_t), theta_t=m(self.theta_t), z0=m(self.z0)
        )


def flat_length_scale(wheel: Wheel, l_t: jax.Array) -> jax.Array:
    """L = min(l_t, b): the smaller dimension of the flat patch (eqs 4, 5)."""
    return jnp.minimum(l_t, wheel.b)


def flat_patch(
    theta_t: jax.Array, soil: Soil, wheel: Wheel, trig: TrigFunctions
) -> tuple[jax.Array, jax.Array, jax.Array]:
    """δ_t, l_t and z0 [m] of a flat section of half-angle θ_t [rad] (eqs 3, 4), with the
    program's sin ``trig`` (:func:`jaxwheel._numerics.trig.functions`).

    δ_t = r(1 − cos θ_t) = 2r sin²(θ_t/2) (no cancellation at small θ_t),
    l_t = 2r sin θ_t, z0 = (P_w / (k_c/L + k_φ))^{1/n} with L = min(l_t, b).
    """
    r = wheel.r
    delta_t = 2.0 * r * trig.sin(0.5 * theta_t) ** 2
    l_t = 2.0 * r * trig.sin(theta_t)
    L = flat_length_scale(wheel, l_t)
    z0 = safe_pow(safe_div(wheel.P_w, bekker_modulus(soil, L)), 1.0 / soil.n)
    return delta_t, l_t, z0


def arc_bracket(z0: jax.Array, delta: jax.Array, n: jax.Array) -> jax.Array:
    """{(3−n)[(z0+δ)^{3/2} − δ^{3/2}] − 3 z0 √δ} / 3 [m^{3/2}] (eq 2), without cancellation.

    With a = z0 + δ, a^{3/2} − δ^{3/2} = z0 (a + √(aδ) + δ)/(√a + √δ), and
    √(aδ) = δ + √δ z0/(√a + √δ), so that

        bracket = z0 [3(1 − n) δ + (3 − n) z0 − n √δ z0/(√a + √δ)] / (3 (√a + √δ)),

    the same number, but for z0 ≪ δ the printed form subtracts two terms that agree in
    their leading order (exactly so for n = 1), which cost float32 every digit of the
    arcs' load (docs/model.md, "float32"). z0 > 0 (eq 4 with P_w > 0).
    """
    root_a, root_d = safe_sqrt(z0 + delta), safe_sqrt(delta)
    s = root_a + root_d
    inner = 3.0 * (1.0 - n) * delta + (3.0 - n) * z0 - n * root_d * safe_div(z0, s)
    return safe_div(z0 * inner, 3.0 * s)


def static_load(theta_t: jax.Array, soil: Soil, wheel: Wheel, trig: TrigFunctions = XLA) -> jax.Array:
    """F_z0 [N] at deflection angle θ_t [rad] (eqs 1–4). θ_t must be > 0. ``trig``: the
    sin of the program (:func:`jaxwheel._numerics.trig.functions`; XLA's when omitted, as
    for a call on its own)."""
    delta, l_t, z0 = flat_patch(theta_t, soil, wheel, trig)
    n = soil.n
    zd = z0 + delta
    bracket = arc_bracket(z0, delta, n)
    F_s = wheel.b * bekker_modulus(soil, l_t) * jnp.sqrt(wheel.D) * safe_pow(zd, n - 1.0) * bracket
    return wheel.P_w * wheel.b * l_t + 2.0 * F_s


def _static_residual(theta_t, args, options):
    soil, wheel, load = args
    return static_load(theta_t, soil, wheel, functions(options.trig)) - load.W


def kink_angle(wheel: Wheel) -> jax.Array:
    """θ_t at which l_t = b (eq 4 switches from L = l_t to L = b): F_z0 has a kink there.

    Clipped to [0.5°, 90°]; it splits the static scan so that the kink is a scan point.
    For b ≥ D there is no kink below 90° (l_t ≤ D ≤ b): the angle is 90°, with zero
    derivative. arcsin'(1) is infinite, so at b = D the arcsin branch is moved off 1
    before the select (the double ``where`` of :mod:`jaxwheel._numerics.safe`); else
    0 × ∞ made the gradients in D and b NaN there.
    """
    ratio = wheel.b / wheel.D
    below = ratio < 1.0
    angle = jnp.where(below, jnp.arcsin(jnp.where(below, ratio, 0.0)), np.pi / 2)
    return jnp.clip(angle, RIGID_CUT_RAD, np.pi / 2)


def _brackets(wheel: Wheel, dtype):
    cut = jnp.asarray(RIGID_CUT_RAD, dtype)
    return ((cut, kink_angle(wheel)), (kink_angle(wheel), jnp.asarray(np.pi / 2, dtype)))


def static_scan(soil: Soil, wheel: Wheel, trig: TrigFunctions) -> tuple[jax.Array, jax.Array]:
    """(θ_t, F_z0(θ_t)): the static scan, :data:`STATIC_SCAN_POINTS` points in each of the
    two brackets split at the kink l_t = b, shape (2, STATIC_SCAN_POINTS). Both the root
    find (its first cell) and the largest load (its maximum) read it (``trig``: the
    program's sin)."""
    dtype = jnp.result_type(wheel.D)
    t = jnp.asarray(np.linspace(0.0, 1.0, STATIC_SCAN_POINTS), dtype)
    thetas = jnp.stack([a + (b - a) * t for a, b in _brackets(wheel, dtype)])
    return thetas, jax.vmap(jax.vmap(lambda th: static_load(th, soil, wheel, trig)))(thetas)


def solve_static(
    soil: Soil, wheel: Wheel, load: Load, options: ModelOptions = DEFAULT_OPTIONS
) -> StaticState:
    """Static state of one lane (scalar fields): the per-lane core of Sec 3.1.

    Plain JAX: not jitted, not validated, vmappable and reverse-mode differentiable in
    every float field (implicit differentiation through the root find; forward mode is
    not available through ``jax.custom_vjp``). Where no static equilibrium exists,
    ``feasible`` is False and the lengths hold finite placeholders (the rigid state) so
    that downstream code and gradients stay NaN-free: call :meth:`StaticState.masked`
    before showing them. :func:`jaxwheel.static_state` is the validated, batched,
    jitted convenience on top.

    >>> import jaxwheel as jw
    >>> soil, wheels, load = jw.paper_case()
    >>> bool(jw.solve_static(soil, wheels[2], load).feasible)
    True
    """
    trig = functions(options.trig)
    dtype = jnp.result_type(wheel.D)
    zero = jnp.zeros((), dtype)
    z0_rigid = rigid_static_sinkage(soil, wheel, load)
    rigid_ok = z0_rigid < wheel.r
    if wheel.rigid:
        return StaticState(
            delta_t=zero,
            l_t=zero,
            theta_t=zero,
            z0=z0_rigid,
            rigid=jnp.ones((), bool),
            feasible=rigid_ok,
            bottomed_out=jnp.zeros((), bool),
            max_load=rigid_max_load(soil, wheel),
        )
    args = (soil, wheel, load)
    # One scan serves the rigidity test, both brackets' first cells and the largest load.
    thetas, loads = static_scan(soil, wheel, trig)
    # The residual at the cut (the scan's first point) decides rigidity: F_z0 → 0 as
    # θ_t → 0 (k_c ≥ 0), so a non-negative residual here means the smallest root lies
    # below 0.5°.
    below_cut = loads[0, 0] - load.W >= 0

    # The smallest root: first in [0.5°, θ_kink], else in [θ_kink, 90°]; the Illinois
    # steps run on both brackets as one batch.
    def root(xs, fz):
        return first_root_of_scan(_static_residual, options, options.refine_steps, xs, fz - load.W, args)

    (theta_1, theta_2), (found_1, found_2) = jax.vmap(root)(thetas, loads)
    theta_t = jnp.where(found_1, theta_1, theta_2)
    found = found_1 | found_2
    rigid = below_cut
    flexible = (~below_cut) & found
    theta_t = jnp.where(flexible, theta_t, zero)
    r = wheel.r
    delta_t, l_t, z0_flex = flat_patch(theta_t, soil, wheel, trig)
    z0 = jnp.where(flexible, z0_flex, z0_rigid)
    # The static sinkage of the circle must stay above the axle (as for a rigid wheel).
    feasible = (flexible & (z0_flex + delta_t < r)) | (rigid & rigid_ok)
    return StaticState(
        delta_t=delta_t,
        l_t=l_t,
        theta_t=theta_t,
        z0=z0,
        rigid=rigid,
        feasible=feasible,
        bottomed_out=flexible & (delta_t > wheel.h),
        max_load=jnp.where(rigid, rigid_max_load(soil, wheel), jnp.max(loads)),
    )
