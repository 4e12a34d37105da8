"""Quadrature rows of the contact patch: the sections of Table 1, cut at the zeros of j.

τ = sign(j)(c + σ tan φ)(1 − e^{−|j|/k}) (eq 10) has a second-derivative jump where the
shear displacement j changes sign, and for k ≪ r θ_f a near-step of width ~k there; one
Gauss–Legendre rule across it converges only algebraically. Braking, j changes sign
inside the sections, so each section of :func:`jaxwheel._model.stress.contact_sections` is cut
at its zeros of j and every row (piece) has a smooth integrand (docs/model.md, "Shear
reversal under braking"). Written with the shear rates (α, β) of

    j_arc  = r_s [α (θ_f − θ) − β (sin θ_f − sin θ)]                         (eq 11)
    j_flat = j_arc(θ_t) + (α − β)(r sin θ_t − (r − δ_t) tan θ)                (eq 12)

— (α, β) = (1, 1 − s) (eq 11), (1 + s, 1) for ``braking="kinematic"`` and s < 0, and
(a, c_x) for τ_x of the 3-D wheel (:func:`jaxwheel._model.lateral.slip_kinematics`); at
β = 0 these coincide, so the 3-D path cuts where the seed path does. With β ≤ α
(driving) j > 0 on every section and nothing is cut.

Zeros: the flat's j is monotone in tan θ (closed form); j_arc/r_s = g(θ_f) − g(θ) with
g(θ) = αθ − β sin θ is concave on θ > 0 (front arc: one zero at most, on its rising
branch) and convex on θ < 0 (rear arc: at most one zero on each side of its minimum at
−acos(α/β)); Newton from the side where j > 0 resp. < 0 approaches each monotonically.

The row table has a fixed shape (jit/vmap): every cut is always made, at a clipped
angle, so a section without a zero gets zero-length rows, which integrate to exactly 0
and leave the rule of the uncut section unchanged. Rows, in θ order:

    rear arc  [θ_r', q₁] (nodes clustered at θ_r), [q₁, q₂], [q₂, −θ_t]
    flat      [−θ_t, θ₀], [θ₀, θ_t]
    front     [θ_t, c₁], [c₁, θ_m'] (σ_r), [θ_m', c₂], [c₂, θ_f] (σ_f, clustered at θ_f)

with c₁ = min(θ_j, θ_m'), c₂ = max(θ_j, θ_m'); where the front arc has no zero θ_j is the
middle of [θ_m', θ_f] (a composite rule there, as before the flat and rear cuts).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

from .._numerics.trig import TrigFunctions
from .._params.options import ModelOptions
from .._params.wheel import Wheel
from .grousers import shear_radius
from .stress import (
    FLAT,
    FRONT_BEFORE_PEAK,
    FRONT_BEYOND_PEAK,
    REAR_ARC,
    SINGULAR_END,
    ContactGeometry,
    contact_sections,
)

#: Newton steps of the arc zeros (monotone, quadratic once near a simple zero).
NEWTON_STEPS = 8


def shear_rates(slip: jax.Array, options: ModelOptions) -> tuple[jax.Array, jax.Array]:
    """(α, β) [-] of the seed model's j (eq 11; braked-wheel form for s < 0 under
    ``braking="kinematic"``), the rates the rows are cut by (module docstring)."""
    one = jnp.ones_like(slip)
    if options.braking == "kinematic":
        return jnp.where(slip < 0, 1.0 + slip, one), jnp.where(slip < 0, one, 1.0 - slip)
    return one, 1.0 - slip


def _j_arc_over_r(theta, g: ContactGeometry, rates, trig: TrigFunctions):
    """j_arc / r_s (eq 11), with sin θ_f − sin θ free of cancellation."""
    alpha, beta = rates
    tf = g.theta_f
    return alpha * (tf - theta) - beta * 2.0 * trig.cos(0.5 * (tf + theta)) * trig.sin(0.5 * (tf - theta))


def _newton(f, slope, start, lo, hi, sign):
    """Newton steps from ``start``, clipped to [lo, hi]; no step where the slope has not
    the branch's ``sign`` (a lane without that zero: its result is not used)."""

    def step(_, th):
        d = slope(th)
        ok = sign * d > 0
        return jnp.clip(th - jnp.where(ok, f(th) / jnp.where(ok, d, 1.0), 0.0), lo, hi)

    return jax.lax.fori_loop(0, NEWTON_STEPS, step, start)


def front_shear_reversal(g: ContactGeometry, rates, trig: TrigFunctions) -> tuple[jax.Array, jax.Array]:
    """Angle θ_j ∈ (θ_t, θ_f) where j (eq 11) changes sign on the front arc, and a flag.

    j/r_s is concave on θ > 0 and vanishes at θ_f, so it changes sign inside the arc
    exactly when β > α, it is positive next to θ_f (α > β cos θ_f) and negative at θ_t;
    then there is one zero, on its rising branch, which Newton from θ_t approaches
    monotonically. Where there is none, θ_j is θ_f and the flag False.
    """
    alpha, beta = rates
    tf, tt = g.theta_f, g.theta_t

    def f(th):
        return _j_arc_over_r(th, g, rates, trig)

    reverses = (beta > alpha) & (alpha > beta * trig.cos(tf)) & (f(tt) < 0) & (tf > tt)
    theta_j = _newton(f, lambda th: beta * trig.cos(th) - alpha, tt, tt, tf, 1.0)
    return jnp.where(reverses, theta_j, tf), reverses


def rear_shear_reversals(g: ContactGeometry, rates, trig: TrigFunctions) -> tuple[jax.Array, jax.Array]:
    """Cuts q₁ ≤ q₂ of the rear arc [θ_r', −θ_t] at the zeros of j (eq 11) there.

    j/r_s is convex on θ < 0 with its minimum at θ_min = −acos(α/β) (clipped to the arc;
    β > α), so it has at most one zero on each side: on the falling branch where
    j(θ_r') > 0 > j(θ_min) (Newton from θ_r'), on the rising one where j(−θ_t) > 0 >
    j(θ_min) (Newton from −θ_t). q₁ is the first zero and q₂ the second; a missing
    zero is −θ_t, so an uncut arc is one row [θ_r', −θ_t] as before.
    """
    alpha, beta = rates
    lo, hi = g.theta_rear, -g.theta_t
    brakes = beta > alpha
    ratio = jnp.where(brakes, alpha / jnp.where(brakes, beta, 1.0), 0.0)  # in [0, 1) braking
    t_min = jnp.clip(-jnp.arccos(ratio), lo, hi)  # (no arccos at 1: finite gradients driving)

    def f(th):
        return _j_arc_over_r(th, g, rates, trig)

    f_min = f(t_min)
    falls = brakes & (f(lo) > 0) & (f_min < 0)
    rises = brakes & (f(hi) > 0) & (f_min < 0)
    ends = jnp.stack([lo, hi])
    bounds = (jnp.stack([lo, t_min]), jnp.stack([t_min, hi]))
    zeros = _newton(f, lambda th: beta * trig.cos(th) - alpha, ends, *bounds, jnp.array([-1.0, 1.0]))
    q1 = jnp.where(falls, zeros[0], jnp.where(rises, zeros[1], hi))
    q2 = jnp.where(falls & rises, zeros[1], hi)
    return q1, q2


def flat_shear_reversal(g: ContactGeometry, wheel: Wheel, rates, trig: TrigFunctions) -> jax.Array:
    """θ₀ ∈ [−θ_t, θ_t] where j (eq 12) changes sign on the flat section (closed form).

    j_flat = j_t + m (r sin θ_t − (r − δ_t) tan θ), m = α − β, is monotone in tan θ
    (rising for m < 0, braking; for m ≥ 0 j ≥ j_t > 0), so it changes sign exactly when
    j(−θ_t) < 0 < j_t, at θ₀ = atan((j_t + m r sin θ_t) / (m (r − δ_t))). Where it does
    not, θ₀ = θ_t (the first flat row is then the whole flat).
    """
    alpha, beta = rates
    r, tt = wheel.r, g.theta_t
    m = alpha - beta
    j_t = shear_radius(wheel) * _j_arc_over_r(tt, g, rates, trig)  # eq 11 at θ_t
    lever = r - g.delta_t
    reverses = (m < 0) & (j_t > 0) & (j_t + m * (r * trig.sin(tt) + lever * trig.tan(tt)) < 0)
    theta_0 = jnp.arctan((j_t + m * r * trig.sin(tt)) / jnp.where(reverses, m * lever, 1.0))
    return jnp.where(reverses, jnp.clip(theta_0, -tt, tt), tt)


#: (section code, θ_lo, θ_hi, clustered end, Gauss–Legendre order) of one row.
Row = tuple[int, jax.Array, jax.Array, "str | None", int]


def reversal_order(order: int) -> int:
    """Gauss–Legendre order of the arc rows that only a reversal gives non-zero length
    (the second and third rear-arc rows, the second front row before θ_m): a third of
    ``order``, at least 4. Such a row is a short piece with a smooth integrand; a third
    cost nothing measurable in accuracy (docs/model.md, "Shear reversal under braking")."""
    return max(4, order // 3)


def quadrature_rows(
    g: ContactGeometry, wheel: Wheel, rates, order: int, trig: TrigFunctions
) -> tuple[Row, ...]:
    """The quadrature rows, in θ order (module docstring): the one row table of the force
    integrals, the 3-D path and the stress profile.

    ``rates`` = (α, β) of j (eq 11); ``code`` (a Python int) says which stress law and
    which j apply (:func:`jaxwheel._model.stress.section_stress`). The rows an uncut section
    has (the first of each section and both front rows beyond θ_m') take ``order``
    points, so without a reversal the rule is the uncut one; the arc rows only a
    reversal opens take :func:`reversal_order` points (the flat's second row, which the
    dynamic residual F_z does not need, keeps ``order``). ``trig``: the program's sin, cos,
    tan (:func:`jaxwheel._numerics.trig.functions`).
    """
    limits = {code: (lo, hi) for code, lo, hi in contact_sections(g)}
    rear_lo, rear_hi = limits[REAR_ARC]
    tt, tm, tf = g.theta_t, g.theta_m_front, g.theta_f
    q1, q2 = rear_shear_reversals(g, rates, trig)
    theta_0 = flat_shear_reversal(g, wheel, rates, trig)
    theta_j, reverses = front_shear_reversal(g, rates, trig)
    cut = jnp.where(reverses, theta_j, 0.5 * (tm + tf))
    c1, c2 = jnp.minimum(cut, tm), jnp.maximum(cut, tm)
    low = reversal_order(order)
    return (
        (REAR_ARC, rear_lo, q1, SINGULAR_END[REAR_ARC], order),
        (REAR_ARC, q1, q2, None, low),
        (REAR_ARC, q2, rear_hi, None, low),
        (FLAT, -tt, theta_0, None, order),
        (FLAT, theta_0, tt, None, order),
        (FRONT_BEFORE_PEAK, tt, c1, None, order),
        (FRONT_BEFORE_PEAK, c1, tm, None, low),
        (FRONT_BEYOND_PEAK, tm, c2, None, order),
        (FRONT_BEYOND_PEAK, c2, tf, SINGULAR_END[FRONT_BEYOND_PEAK], order),
    )
