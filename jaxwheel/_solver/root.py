"""First root of a scalar residual on a bracket, with an implicit-function-theorem VJP.

Forward: a coarse scan of ``scan_points`` points on [lo, hi] finds the first point where
the residual g(x, args) ≥ 0 (the residuals here start negative at lo: the soil carries
less than the load), then ``refine_steps`` fixed Illinois (modified regula falsi) steps
refine the root inside that cell, keeping it bracketed. On the smooth residuals here 12
steps reach the root to rounding (bisection would need ~56: benchmarks/RESULTS.md).
The cost is the same for every lane of a ``vmap`` (no data-dependent while loop;
optimistix ``_solver/bisection.py`` for the idea). A lane without a sign change returns
``found = False`` and the placeholder x = hi, never an exception. The staged finders
:func:`first_root_secant` (the dynamic solve's default) and :func:`first_root_newton` keep
the scan and refine with safeguarded secant or Newton steps, first on a cheaper residual.

Backward: at the solution x*(args), g(x*, args) = 0, so dx*/dargs = −(∂g/∂x)⁻¹ ∂g/∂args.
The VJP is λ = −x̄ / ∂g/∂x followed by the VJP of g with respect to ``args``; the
iterations are never differentiated (jaxopt ``implicit_diff``; optimistix ``_ad.py``).
``jax.custom_vjp`` rules out forward mode (``jax.jvp``/``jacfwd``) through the solve.

The residual must be a module-level function ``residual(x, args, options)`` that closes
over no arrays; ``options`` is hashable and static.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

Residual = Callable[[jax.Array, Any, Any], jax.Array]


def _scan(residual, options, scan_points, lo, hi, args):
    """The first cell [a, b] of a ``scan_points`` scan of [lo, hi] with g(a) < 0 ≤ g(b)."""
    t = jnp.asarray(np.linspace(0.0, 1.0, scan_points), dtype=lo.dtype)
    xs = lo + (hi - lo) * t
    return first_cell(xs, jax.vmap(lambda x: residual(x, args, options))(xs))


def first_cell(xs, gs):
    """(a, b, g(a), g(b), found): the first cell of a scan (points ``xs``, increasing;
    residuals ``gs``) with g(a) < 0 ≤ g(b). ``found`` needs a non-negative point and
    every residual finite."""
    nonneg = gs >= 0
    found = jnp.any(nonneg) & jnp.all(jnp.isfinite(gs))
    first = jnp.argmax(nonneg)  # index of the first g >= 0 (0 when none)
    # The root lies in [xs[first-1], xs[first]]; if the very first point is already
    # non-negative the root is lo itself (degenerate bracket).
    i0 = jnp.maximum(first - 1, 0)
    return xs[i0], xs[first], gs[i0], gs[first], found


def _bracket_and_refine(residual, options, scan_points, refine_steps, lo, hi, args):
    cell = _scan(residual, options, scan_points, lo, hi, args)
    return _refine(residual, options, refine_steps, *cell, hi, args)


def _refine(residual, options, refine_steps, a, b, ga, gb, found, hi, args):
    """``refine_steps`` Illinois steps in the cell [a, b]: (x, found), x = hi if not found."""

    def step(_, state):
        # Illinois (modified regula falsi): keeps the bracket g(a) < 0 <= g(b) and halves
        # the residual of an end kept twice in a row, which makes it superlinear on a
        # smooth cell where plain regula falsi would stall at one end.
        a, b, ga, gb, last = state
        den = gb - ga
        x = jnp.where(den > 0, b - gb * (b - a) / jnp.where(den > 0, den, 1.0), 0.5 * (a + b))
        x = jnp.clip(x, jnp.minimum(a, b), jnp.maximum(a, b))
        gx = residual(x, args, options)
        up = gx >= 0
        new_a = jnp.where(up, a, x)
        new_ga = jnp.where(up, jnp.where(last == 1, 0.5 * ga, ga), gx)
        new_b = jnp.where(up, x, b)
        new_gb = jnp.where(up, gx, jnp.where(last == -1, 0.5 * gb, gb))
        return new_a, new_b, new_ga, new_gb, jnp.where(up, 1, -1)

    a, b, ga, gb, _ = jax.lax.fori_loop(0, refine_steps, step, (a, b, ga, gb, jnp.asarray(0)))
    # (The halved residuals are scaled copies; their sizes still rank the two ends.)
    x = jnp.where(jnp.abs(ga) < jnp.abs(gb), a, b)
    return jnp.where(found, x, hi), found


def _newton_in_cell(residual, options, steps, a, b, x, lo, g_lo, first_cell, args):
    """``steps`` safeguarded Newton steps from x in the bracket [a, b]; the estimate.

    Every evaluation narrows the bracket (g < 0: new lower end; g ≥ 0: new upper end); a
    step that leaves it, or meets a non-positive slope, bisects it instead. In the first
    cell (``first_cell``: a = lo) the step is Newton on ln(g − g_lo) against ln(x − lo).
    Returns the last Newton step, or the best evaluated iterate when the last step was
    a bisection (so a late fallback cannot throw a converged root away).
    """
    # Slack of a few ulps for the bracket test: at the root to rounding a Newton step can
    # land an ulp outside the closed bracket, and must not turn into a bisection there.
    slack = 4 * jnp.finfo(x.dtype).eps * (jnp.abs(a) + jnp.abs(b))

    def step(_, state):
        a, b, x, best_x, best_g, _ = state
        g, dg = jax.jvp(lambda x_: residual(x_, args, options), (x,), (jnp.ones_like(x),))
        better = jnp.abs(g) < best_g  # False for a NaN g
        best_x, best_g = jnp.where(better, x, best_x), jnp.where(better, jnp.abs(g), best_g)
        up = g >= 0
        a = jnp.where(up, a, x)
        b = jnp.where(up, x, b)
        ok = (dg > 0) & jnp.isfinite(dg) & jnp.isfinite(g)
        x_lin = x - g / jnp.where(ok, dg, 1.0)
        # Log-log Newton: ln G = ln(g − g_lo), t = ln(x − lo); dt = −(ln G − ln(−g_lo)) / (d ln G/dt).
        G = g - g_lo
        pos = first_cell & ok & (G > 0) & (x > lo)
        slope = (x - lo) * dg / jnp.where(pos, G, 1.0)
        dt = -(jnp.log(jnp.where(pos, G, 1.0)) - jnp.log(jnp.where(pos, -g_lo, 1.0))) / slope
        x_log = lo + (x - lo) * jnp.exp(jnp.clip(dt, -80.0, 80.0))
        x_new = jnp.where(pos, x_log, x_lin)
        inside = ok & (x_new >= a - slack) & (x_new <= b + slack)
        x_next = jnp.where(inside, jnp.clip(x_new, a, b), 0.5 * (a + b))
        return a, b, x_next, best_x, best_g, inside

    inf = jnp.asarray(jnp.inf, x.dtype)
    state = (a, b, x, x, inf, jnp.asarray(True))
    _, _, x, best_x, best_g, newton = jax.lax.fori_loop(0, steps, step, state)
    return jnp.where(newton | ~jnp.isfinite(best_g), x, best_x)


def _bracket_and_newton(
    residual, options, scan_points, newton_steps, lo, hi, args, coarse=None, coarse_steps=0
):
    # Two stages when ``coarse`` is given: the scan and ``coarse_steps`` Newton steps on a
    # cheaper residual (e.g. a lower quadrature order) find the cell and the root of that
    # residual; ``newton_steps`` steps on the residual itself then polish it, bracketed by
    # the scan cell widened by 1e-3 of a cell each side (the cheap residual may put a root
    # next to a scan point on the wrong side of it).
    cheap = options if coarse is None else coarse
    a, b, ga, gb, found = _scan(residual, cheap, scan_points, lo, hi, args)
    # In the first cell (a = lo) the residual here grows like a power of (x − lo) from
    # g(lo) (the loads: F ~ u^m at small rut depth, g(lo) = −W), and the root can lie
    # decades below b; there Newton runs on log(g − g(lo)) against log(x − lo), where a
    # power law is a straight line, so one step from b lands next to the root. In the
    # other cells it is plain Newton in x from the secant point of the cell.
    g_lo = jnp.where(a > lo, 0.0, ga)  # g(lo) when the cell starts at lo
    first_cell = (a <= lo) & (ga < 0)
    den = gb - ga
    secant = b - gb * (b - a) / jnp.where(den > 0, den, 1.0)
    x = jnp.clip(jnp.where(first_cell | ~(den > 0), b, secant), a, b)
    if coarse_steps:
        x = _newton_in_cell(residual, cheap, coarse_steps, a, b, x, lo, g_lo, first_cell, args)
    if coarse is not None:
        pad = 1e-3 * (hi - lo) / (scan_points - 1)
        a = jnp.where(a > lo, jnp.maximum(a - pad, lo), a)
        b = jnp.minimum(b + pad, hi)
    x = _newton_in_cell(residual, options, newton_steps, a, b, x, lo, g_lo, first_cell, args)
    return jnp.where(found, x, hi), found


#: The power of the residual's growth from g(lo) assumed by the first secant step of the
#: first cell, g − g(lo) ∝ (x − lo)^p (the dynamic solve: F_z ∝ u^m with u ∝ x⁴ and
#: m ≈ n … n + ½, so p ≈ 4n … 4n + 2, at most ≈ 8.4 in the tested domain n ≤ 1.6). Only
#: the first step uses it; the next ones take the slope of the log-log line through two
#: evaluations. Taken from the top of that range: a power above the true one stops short
#: of the root (harmless), one below it overshoots, possibly to where g − g(lo) is below
#: rounding (then the bracket is bisected geometrically until it is not).
FIRST_CELL_POWER = 8.0


def _secant_coordinates(x, g, lo, g_lo, log_lane):
    """(φ, ψ, usable) of the secant steps: (x, g) itself, or, in the first cell
    (``log_lane``), (ln(x − lo), ln(g − g_lo) − ln(−g_lo)), where a power law from lo is a
    straight line with its root at ψ = 0; ``usable`` is False where the logarithm of a
    log lane is undefined (x ≤ lo or g ≤ g_lo)."""
    G = g - g_lo
    ok = (x > lo) & (G > 0) & (g_lo < 0)
    phi = jnp.where(log_lane, jnp.log(jnp.where(ok, x - lo, 1.0)), x)
    psi = jnp.where(log_lane, jnp.log(jnp.where(ok, G, 1.0)) - jnp.log(jnp.where(ok, -g_lo, 1.0)), g)
    return phi, psi, ~log_lane | ok


def _secant_target(phi, psi, slope, lo, log_lane):
    """x of the secant (or chord) step φ − ψ / slope, mapped back from log coordinates."""
    phi_new = phi - psi / slope
    return jnp.where(log_lane, lo + jnp.exp(jnp.clip(phi_new, -745.0, 80.0)), phi_new)


def _secant_in_cell(residual, options, steps, a, b, x, prev, slope, lo, g_lo, log_lane, args):
    """``steps`` safeguarded secant steps from x in the bracket [a, b]: plain evaluations.

    Each step evaluates g at x, narrows the bracket with it, and moves to the root of the
    line through the last two evaluations (``prev`` = (φ, ψ, usable) of the one before; in
    log coordinates on a first-cell lane, :func:`_secant_coordinates`); without a usable
    pair it keeps the last slope (a chord step), and a step that leaves the bracket, or a
    slope that is not positive, bisects the bracket instead (geometrically on a log
    lane). Superlinear (order 1.6) on a smooth cell, one plain evaluation a step (a
    Newton step costs a JVP, 2–3 of them).
    Returns (the next estimate, the last (φ, ψ, usable), the last slope, best iterate).
    """
    slack = 4 * jnp.finfo(x.dtype).eps * (jnp.abs(a) + jnp.abs(b))

    def step(_, state):
        a, b, x, (phi_p, psi_p, use_p), slope, best_x, best_g, _ = state
        g = residual(x, args, options)
        better = jnp.abs(g) < best_g  # False for a NaN g
        best_x, best_g = jnp.where(better, x, best_x), jnp.where(better, jnp.abs(g), best_g)
        up = g >= 0
        a = jnp.where(up, a, x)
        b = jnp.where(up, x, b)
        phi, psi, use = _secant_coordinates(x, g, lo, g_lo, log_lane)
        d_phi = phi - phi_p
        # A fresh slope only from points more than a few ulps apart: two iterates at the
        # root to rounding give a slope of noise, which the next (chord) step would use.
        apart = jnp.abs(d_phi) > 16 * jnp.finfo(x.dtype).eps * (jnp.abs(phi) + jnp.abs(phi_p))
        fresh = jnp.where(use & use_p & apart, (psi - psi_p) / jnp.where(apart, d_phi, 1.0), slope)
        slope = jnp.where((fresh > 0) & jnp.isfinite(fresh), fresh, slope)
        ok = use & (slope > 0) & jnp.isfinite(slope) & jnp.isfinite(g)
        x_new = _secant_target(phi, psi, jnp.where(ok, slope, 1.0), lo, log_lane)
        inside = ok & (x_new >= a - slack) & (x_new <= b + slack)
        # Bisection: geometric on a log lane once a point below the root is known (the
        # root may lie decades below b there), arithmetic otherwise.
        geometric = log_lane & (a > lo)
        mid = jnp.where(
            geometric, lo + jnp.sqrt(jnp.where(geometric, (a - lo) * (b - lo), 0.0)), 0.5 * (a + b)
        )
        x_next = jnp.where(inside, jnp.clip(x_new, a, b), mid)
        return a, b, x_next, (phi, psi, use), slope, best_x, best_g, inside

    inf = jnp.asarray(jnp.inf, x.dtype)
    state = (a, b, x, prev, slope, x, inf, jnp.asarray(True))
    _, _, x, prev, slope, best_x, best_g, secant = jax.lax.fori_loop(0, steps, step, state)
    estimate = jnp.where(secant | ~jnp.isfinite(best_g), x, best_x)
    return estimate, prev, slope


def _bracket_and_secant(residual, options, scan_points, steps, lo, hi, args, coarse, coarse_steps):
    # The stages of _bracket_and_newton with secant steps: the scan and ``coarse_steps``
    # steps on the cheap residual, then ``steps`` on the residual itself in the scan cell
    # widened by 1e-3 of a cell; the first of those is a chord step with the cheap
    # residual's last slope (a secant through one cheap and one exact value would carry
    # their difference into the slope).
    cheap = options if coarse is None else coarse
    a, b, ga, gb, found = _scan(residual, cheap, scan_points, lo, hi, args)
    g_lo = jnp.where(a > lo, 0.0, ga)
    log_lane = (a <= lo) & (ga < 0)
    den = gb - ga
    cell = den > 0
    # First step: in the first cell from b along the assumed power law; elsewhere the
    # secant point of the cell (regula falsi), the line through its two ends.
    phi_b, psi_b, use_b = _secant_coordinates(b, gb, lo, g_lo, log_lane)
    slope0 = jnp.where(log_lane, FIRST_CELL_POWER, jnp.where(cell, den / jnp.where(b > a, b - a, 1.0), 1.0))
    x = jnp.where(cell & use_b, _secant_target(phi_b, psi_b, slope0, lo, log_lane), b)
    x = jnp.clip(jnp.where(jnp.isfinite(x), x, b), a, b)
    prev = (phi_b, psi_b, use_b & cell)
    if coarse_steps:
        x, prev, slope0 = _secant_in_cell(
            residual, cheap, coarse_steps, a, b, x, prev, slope0, lo, g_lo, log_lane, args
        )
    if coarse is not None:
        pad = 1e-3 * (hi - lo) / (scan_points - 1)
        a = jnp.where(a > lo, jnp.maximum(a - pad, lo), a)
        b = jnp.minimum(b + pad, hi)
        prev = (prev[0], prev[1], jnp.zeros_like(prev[2]))  # a cheap value: chord first
    x, _, _ = _secant_in_cell(residual, options, steps, a, b, x, prev, slope0, lo, g_lo, log_lane, args)
    return jnp.where(found, x, hi), found


@functools.partial(jax.custom_vjp, nondiff_argnums=(0, 1, 2, 3))
def first_root(
    residual: Residual,
    options: Any,
    scan_points: int,
    refine_steps: int,
    lo: jax.Array,
    hi: jax.Array,
    args: Any,
) -> tuple[jax.Array, jax.Array]:
    """Smallest x in [lo, hi] with residual(x, args, options) = 0, and a found flag.

    Returns ``(x, found)``. Where ``found`` is False, ``x`` is the placeholder ``hi``
    (finite, so that downstream code and gradients stay NaN-free; mask the result).
    Reverse-mode differentiable in ``args`` by the implicit function theorem; the
    cotangent of ``lo`` and ``hi`` is zero (the root is interior to its bracket).
    """
    return _bracket_and_refine(residual, options, scan_points, refine_steps, lo, hi, args)


def _first_root_fwd(residual, options, scan_points, refine_steps, lo, hi, args):
    x, found = _bracket_and_refine(residual, options, scan_points, refine_steps, lo, hi, args)
    return (x, found), (x, found, lo, hi, args)


def _first_root_bwd(residual, options, scan_points, refine_steps, saved, cotangents):
    x, found, lo, hi, args = saved
    args_bar = _implicit_args_bar(residual, options, x, found, args, cotangents[0])
    return jnp.zeros_like(lo), jnp.zeros_like(hi), args_bar


def _implicit_args_bar(residual, options, x, found, args, x_bar):
    """The cotangent of ``args`` for the root x (implicit function theorem; zero where not found)."""
    # One VJP of g at the solution gives both ∂g/∂x and ∂g/∂args (cotangent 1); the
    # implicit function theorem then scales the latter by λ = −x̄ / (∂g/∂x).
    _, vjp_g = jax.vjp(lambda x_, a_: residual(x_, a_, options), x, args)
    g_x, g_args = vjp_g(jnp.ones_like(x))
    ok = found & (g_x != 0) & jnp.isfinite(g_x)
    lam = jnp.where(ok, -x_bar / jnp.where(ok, g_x, 1.0), 0.0)
    # Boolean leaves of ``args`` (flags) have float0 cotangents: pass them through.
    return jax.tree_util.tree_map(lambda t: t if t.dtype == jax.dtypes.float0 else lam * t, g_args)


first_root.defvjp(_first_root_fwd, _first_root_bwd)


@functools.partial(jax.custom_vjp, nondiff_argnums=(0, 1, 2))
def first_root_of_scan(
    residual: Residual, options: Any, refine_steps: int, xs: jax.Array, gs: jax.Array, args: Any
) -> tuple[jax.Array, jax.Array]:
    """:func:`first_root` on a scan already evaluated: ``xs`` the scan points (increasing,
    xs[-1] the bracket's upper end) and ``gs`` = residual(xs, args, options).

    For a caller that needs the scan's values for something else too (the static solve's
    largest load, :func:`jaxwheel.solve_static`), so the residual is evaluated once at
    each point. The same cell, Illinois steps, outputs and implicit VJP as
    :func:`first_root`; the cotangents of ``xs`` and ``gs`` are zero (the root depends on
    the scan only through which cell it picks).
    """
    return _refine(residual, options, refine_steps, *first_cell(xs, gs), xs[-1], args)


def _first_root_of_scan_fwd(residual, options, refine_steps, xs, gs, args):
    x, found = _refine(residual, options, refine_steps, *first_cell(xs, gs), xs[-1], args)
    return (x, found), (x, found, xs, gs, args)


def _first_root_of_scan_bwd(residual, options, refine_steps, saved, cotangents):
    x, found, xs, gs, args = saved
    args_bar = _implicit_args_bar(residual, options, x, found, args, cotangents[0])
    return jnp.zeros_like(xs), jnp.zeros_like(gs), args_bar


first_root_of_scan.defvjp(_first_root_of_scan_fwd, _first_root_of_scan_bwd)


@functools.partial(jax.custom_vjp, nondiff_argnums=(0, 1, 2, 3, 7, 8))
def first_root_newton(
    residual: Residual,
    options: Any,
    scan_points: int,
    newton_steps: int,
    lo: jax.Array,
    hi: jax.Array,
    args: Any,
    coarse: Any = None,
    coarse_steps: int = 0,
) -> tuple[jax.Array, jax.Array]:
    """Smallest x in [lo, hi] with residual(x, args, options) = 0, and a found flag.

    Like :func:`first_root` (same bracket scan, same outputs, same implicit VJP), but the
    cell is refined by safeguarded Newton steps, the derivative from a JVP of the
    residual, instead of Illinois steps: a step that leaves the bracket (or meets a
    non-positive slope) bisects it, and every evaluation narrows the bracket, so the root
    stays the one in the first cell with a sign change. In the first cell, where the
    residual grows like a power of x − lo, the step is Newton on log(g − g(lo)) against
    log(x − lo). Each step costs one forward-mode evaluation (for the dynamic residual
    2.3× the transcendentals and 3.3× the flops of a plain one, which is why
    :func:`first_root_secant` is the default there) and converges quadratically
    (docs/model.md, Solvers).

    ``coarse``, if given, is passed to the residual instead of ``options`` for the scan
    and ``coarse_steps`` Newton steps (a cheaper residual, e.g. a lower quadrature order,
    that only has to find the cell and come close to the root); ``newton_steps`` steps on
    the residual with ``options`` then polish the root, bracketed by the scan cell widened
    by 1e-3 of a cell each side. ``lo`` must be finite; the residual differentiable in x.
    """
    return _bracket_and_newton(
        residual, options, scan_points, newton_steps, lo, hi, args, coarse, coarse_steps
    )


@functools.partial(jax.custom_vjp, nondiff_argnums=(0, 1, 2, 3, 7, 8))
def first_root_secant(
    residual: Residual,
    options: Any,
    scan_points: int,
    secant_steps: int,
    lo: jax.Array,
    hi: jax.Array,
    args: Any,
    coarse: Any = None,
    coarse_steps: int = 0,
) -> tuple[jax.Array, jax.Array]:
    """Smallest x in [lo, hi] with residual(x, args, options) = 0, and a found flag.

    The stages of :func:`first_root_newton` (the same scan, ``coarse`` residual and
    widened cell; the same outputs and implicit VJP) with safeguarded secant steps
    instead of Newton steps: each step is one plain evaluation of the residual (a Newton
    step's JVP costs 2–3), the line through the last two evaluations gives the next
    point (order ≈ 1.6), every evaluation narrows the bracket, and a step that leaves it
    bisects it, so the root stays the one in the first cell with a sign change. In the
    first cell the steps run on ln(g − g(lo)) against ln(x − lo), where a power law is a
    straight line; the first of them assumes the power :data:`FIRST_CELL_POWER`. The
    first step on the exact residual is a chord step with the coarse residual's slope.
    """
    return _bracket_and_secant(
        residual, options, scan_points, secant_steps, lo, hi, args, coarse, coarse_steps
    )


def _staged_vjp(stages):
    """(fwd, bwd) of a staged root finder ``stages(residual, options, scan_points, steps,
    lo, hi, args, coarse, coarse_steps)``: its forward pass, and the implicit VJP of
    :func:`first_root` (the iterations are never differentiated)."""

    def fwd(residual, options, scan_points, steps, lo, hi, args, coarse, coarse_steps):
        x, found = stages(residual, options, scan_points, steps, lo, hi, args, coarse, coarse_steps)
        return (x, found), (x, found, lo, hi, args)

    def bwd(residual, options, scan_points, steps, coarse, coarse_steps, saved, cotangents):
        return _first_root_bwd(residual, options, scan_points, steps, saved, cotangents)

    return fwd, bwd


first_root_newton.defvjp(*_staged_vjp(_bracket_and_newton))
first_root_secant.defvjp(*_staged_vjp(_bracket_and_secant))
