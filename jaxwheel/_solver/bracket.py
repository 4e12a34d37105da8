"""Forward root finders: the first root of a scalar residual on a bracket.

A coarse scan of ``scan_points`` points on [lo, hi] finds the first cell where the
residual g(x, args, options) turns non-negative (the residuals here start negative at
lo: the soil carries less than the load), and fixed-count steps refine the root inside
that cell, keeping it bracketed:

* :func:`bracket_and_refine`: Illinois (modified regula falsi) steps. On the smooth
  residuals here 12 steps reach the root to rounding (bisection would need ~56).
* :func:`bracket_and_newton`: safeguarded Newton steps (the slope from a JVP), in the
  first cell on ln(g − g(lo)) against ln(x − lo), where a power law is a straight line.
* :func:`bracket_and_secant`: the same stages with safeguarded secant steps, one plain
  evaluation a step (the dynamic solve's default). Its scan and first secant steps run
  as one loop over one traced copy of the residual (:func:`scan_then_secant`): the same
  points in the same order as a vmapped scan followed by a loop, with one copy of the
  model fewer in the program (docs/development.md, "One traced copy of the model per
  solver stage").

The staged finders may run the scan and their first steps on a cheaper residual
(``coarse`` options, e.g. a lower quadrature order) and polish on the residual itself.
The cost is the same for every lane of a ``vmap`` (no data-dependent while loop;
optimistix ``_solver/bisection.py`` for the idea). A lane without a sign change returns
``found = False`` and the placeholder x = hi, never an exception. Every loop carry
starts from values derived from the lane's data, so the finders keep the varying-axes
typing of ``jax.shard_map``.

These functions are not differentiable through their iterations:
:mod:`jaxwheel._solver.root` wraps them in ``jax.custom_vjp`` with the implicit VJP.
The residual is a module-level function ``residual(x, args, options)`` that closes over
no arrays; ``options`` is hashable and static.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

Residual = Callable[[jax.Array, Any, Any], jax.Array]


def scan(residual, options, scan_points, lo, hi, args):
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


def bracket_and_refine(residual, options, scan_points, refine_steps, lo, hi, args):
    """The scan's first cell refined by ``refine_steps`` Illinois steps: (x, found)."""
    cell = scan(residual, options, scan_points, lo, hi, args)
    return refine(residual, options, refine_steps, *cell, hi, args)


def refine(residual, options, refine_steps, a, b, ga, gb, found, hi, args):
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

    # ``last`` (the end the previous step kept: 1 upper, −1 lower, 0 none yet) starts from
    # the lane's data, as its later values do (``shard_map``'s varying-axes typing).
    last = jnp.zeros_like(ga, dtype=int)
    a, b, ga, gb, _ = jax.lax.fori_loop(0, refine_steps, step, (a, b, ga, gb, last))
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

    state = (a, b, x, x, jnp.full_like(x, jnp.inf), jnp.ones_like(x, dtype=bool))
    _, _, x, best_x, best_g, newton = jax.lax.fori_loop(0, steps, step, state)
    return jnp.where(newton | ~jnp.isfinite(best_g), x, best_x)


def bracket_and_newton(
    residual, options, scan_points, newton_steps, lo, hi, args, coarse=None, coarse_steps=0
):
    """The scan's first cell refined by safeguarded Newton steps: (x, found)
    (:func:`jaxwheel.first_root_newton` is this with the implicit VJP)."""
    # Two stages when ``coarse`` is given: the scan and ``coarse_steps`` Newton steps on a
    # cheaper residual (e.g. a lower quadrature order) find the cell and the root of that
    # residual; ``newton_steps`` steps on the residual itself then polish it, bracketed by
    # the scan cell widened by 1e-3 of a cell each side (the cheap residual may put a root
    # next to a scan point on the wrong side of it).
    cheap = options if coarse is None else coarse
    a, b, ga, gb, found = scan(residual, cheap, scan_points, lo, hi, args)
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


def _secant_step(state, g, lo, g_lo, log_lane, tols):
    """One safeguarded secant step of :func:`_secant_in_cell` from the evaluation g = g(x):
    the bracket narrowed by it, the next point, the last coordinates and slope, the best
    iterate so far and whether the step was a secant one (not a bisection). ``tols`` =
    (:func:`_slack`, :func:`_fall_tolerance`)."""
    a, b, x, (phi_p, psi_p, use_p), slope, best_x, best_g, _ = state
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
    paired = use & use_p & apart
    fresh = jnp.where(paired, (psi - psi_p) / jnp.where(apart, d_phi, 1.0), slope)
    slope = jnp.where((fresh > 0) & jnp.isfinite(fresh), fresh, slope)
    # A residual that falls towards larger x below the root (a dip in the cell), by more
    # than rounding: a chord step with the earlier slope would creep down the dip by
    # |g|/slope a step, so the bracket is bisected instead.
    slack, fall_tol = tols
    change = jnp.where(log_lane, -g_lo * (jnp.exp(psi) - jnp.exp(psi_p)), psi - psi_p)
    dip = paired & (fresh <= 0) & (g < 0) & (jnp.abs(change) > fall_tol)
    ok = use & (slope > 0) & jnp.isfinite(slope) & jnp.isfinite(g) & ~dip
    x_new = _secant_target(phi, psi, jnp.where(ok, slope, 1.0), lo, log_lane)
    inside = ok & (x_new >= a - slack) & (x_new <= b + slack)
    # Bisection: geometric on a log lane once a point below the root is known (the
    # root may lie decades below b there), arithmetic otherwise.
    geometric = log_lane & (a > lo)
    mid = jnp.where(geometric, lo + jnp.sqrt(jnp.where(geometric, (a - lo) * (b - lo), 0.0)), 0.5 * (a + b))
    x_next = jnp.where(inside, jnp.clip(x_new, a, b), mid)
    return a, b, x_next, (phi, psi, use), slope, best_x, best_g, inside


def _secant_state(a, b, x, prev, slope):
    """The state of :func:`_secant_step` before its first step from x in [a, b]."""
    return (a, b, x, prev, slope, x, jnp.full_like(x, jnp.inf), jnp.ones_like(x, dtype=bool))


def _secant_result(state):
    """(the estimate, the last (φ, ψ, usable), the last slope) of a run of secant steps:
    the last step's point, or the best evaluated iterate when the last step was a
    bisection (a late fallback cannot throw a converged root away)."""
    _, _, x, prev, slope, best_x, best_g, secant = state
    return jnp.where(secant | ~jnp.isfinite(best_g), x, best_x), prev, slope


def _slack(a, b):
    """A few ulps of the bracket test: at the root to rounding a step can land an ulp
    outside the closed bracket, and must not turn into a bisection there."""
    return 4 * jnp.finfo(a.dtype).eps * (jnp.abs(a) + jnp.abs(b))


def _fall_tolerance(g_scale):
    """√ε |g(lo)|: the least fall of the residual between two iterates that counts as a
    dip of :func:`_secant_step` (the balance check's tolerance; rounding falls are far
    smaller). g(lo) is the residual's scale (−W for the sinkage solves)."""
    return jnp.sqrt(jnp.finfo(g_scale.dtype).eps) * jnp.abs(g_scale)


def _secant_in_cell(residual, options, steps, a, b, x, prev, slope, lo, g_lo, log_lane, fall_tol, args):
    """``steps`` safeguarded secant steps from x in the bracket [a, b]: plain evaluations.

    Each step evaluates g at x, narrows the bracket with it, and moves to the root of the
    line through the last two evaluations (``prev`` = (φ, ψ, usable) of the one before; in
    log coordinates on a first-cell lane, :func:`_secant_coordinates`); without a usable
    pair it keeps the last slope (a chord step), and a step that leaves the bracket, a
    slope that is not positive, or a residual that fell between two iterates below the
    root (by more than ``fall_tol``, :func:`_fall_tolerance`) bisects the bracket instead
    (geometrically on a log lane). Superlinear (order 1.6) on a smooth cell, one plain
    evaluation a step (a Newton step costs a JVP, 2–3 of them).
    Returns (the next estimate, the last (φ, ψ, usable), the last slope).
    """
    tols = (_slack(a, b), fall_tol)

    def step(_, state):
        return _secant_step(state, residual(state[2], args, options), lo, g_lo, log_lane, tols)

    state = jax.lax.fori_loop(0, steps, step, _secant_state(a, b, x, prev, slope))
    return _secant_result(state)


def _first_secant_point(a, b, ga, gb, lo):
    """From the scan's cell [a, b]: (x, (φ, ψ, usable) of b, slope, g(lo), log lane), the
    start of the secant steps. In the first cell (a log lane) the step runs from b along
    the assumed power law; elsewhere it is the secant point of the cell (regula falsi)."""
    g_lo = jnp.where(a > lo, 0.0, ga)
    log_lane = (a <= lo) & (ga < 0)
    den = gb - ga
    cell = den > 0
    phi_b, psi_b, use_b = _secant_coordinates(b, gb, lo, g_lo, log_lane)
    slope = jnp.where(log_lane, FIRST_CELL_POWER, jnp.where(cell, den / jnp.where(b > a, b - a, 1.0), 1.0))
    x = jnp.where(cell & use_b, _secant_target(phi_b, psi_b, slope, lo, log_lane), b)
    x = jnp.clip(jnp.where(jnp.isfinite(x), x, b), a, b)
    return x, (phi_b, psi_b, use_b & cell), slope, g_lo, log_lane


def _lane_zero(args, dtype):
    """0 of ``dtype`` that varies as the lane's data do (every inexact leaf of ``args``),
    to start loop carries that ``jax.shard_map``'s varying-axes typing must see as the
    lane's (``where(x == x, 0, 0)``: zero also for a NaN or infinite leaf)."""
    zero = jnp.zeros((), dtype)
    for leaf in jax.tree_util.tree_leaves(args):
        if jnp.issubdtype(jnp.result_type(leaf), jnp.inexact) and jnp.ndim(leaf) == 0:
            zero = zero + jnp.where(leaf == leaf, 0.0, 0.0).astype(dtype)
    return zero


def scan_then_secant(residual, options, scan_points, steps, lo, hi, args):
    """The scan of :func:`scan` and ``steps`` secant steps (:func:`_secant_in_cell`) in its
    first cell as one loop over one traced copy of the residual: iteration k <
    ``scan_points`` evaluates the k-th scan point (the same points, in order), the later
    ones the secant points. Returns the cell (a, b, g(a), g(b), found), the estimate,
    the last (φ, ψ, usable), the slope, g(lo) of the secant coordinates, the log-lane flag
    and the dip tolerance (:func:`_fall_tolerance` of the scan's g(lo)): the values of
    :func:`scan` followed by :func:`_secant_in_cell`, with the model traced once instead
    of twice (a vmapped scan and a loop body)."""
    dtype = lo.dtype
    xs = lo + (hi - lo) * jnp.asarray(np.linspace(0.0, 1.0, scan_points), dtype=dtype)
    zero = _lane_zero(args, dtype) + lo
    false = zero != zero
    cell0 = (zero, zero, zero, zero, false)
    start0 = (zero, (zero, zero, false), zero, zero, false)
    carry0 = (
        zero + jnp.zeros((scan_points,), dtype),
        cell0,
        start0,
        _secant_state(zero, zero, zero, start0[1], zero),
        (zero, zero),
    )

    def body(k, carry):
        gs, cell, start, sec, tols = carry
        scanning = k < scan_points
        i = jnp.minimum(k, scan_points - 1)
        g = residual(jnp.where(scanning, xs[i], sec[2]), args, options)
        gs = jnp.where(scanning, gs.at[i].set(g), gs)
        stepped = _secant_step(sec, g, lo, start[3], start[4], tols)  # (g(lo), log lane)
        sec = jax.tree_util.tree_map(lambda old, new: jnp.where(scanning, old, new), sec, stepped)
        # After the scan's last point: its first cell and the state of the first step.
        new_cell = first_cell(xs, gs)
        a, b, ga, gb, _ = new_cell
        new_start = _first_secant_point(a, b, ga, gb, lo)
        new_sec = _secant_state(a, b, new_start[0], new_start[1], new_start[2])
        ends = k == scan_points - 1
        pick = lambda new, old: jax.tree_util.tree_map(lambda n, o: jnp.where(ends, n, o), new, old)  # noqa: E731
        new_tols = (_slack(a, b), _fall_tolerance(gs[0]))
        return gs, pick(new_cell, cell), pick(new_start, start), pick(new_sec, sec), pick(new_tols, tols)

    _, cell, start, sec, tols = jax.lax.fori_loop(0, scan_points + steps, body, carry0)
    x, prev, slope = _secant_result(sec) if steps else (start[0], start[1], start[2])
    return cell, x, prev, slope, start[3], start[4], tols[1]


def bracket_and_secant(residual, options, scan_points, steps, lo, hi, args, coarse, coarse_steps):
    """The scan's first cell refined by safeguarded secant steps: (x, found)
    (:func:`jaxwheel.first_root_secant` is this with the implicit VJP)."""
    # The stages of bracket_and_newton with secant steps: the scan and ``coarse_steps``
    # steps on the cheap residual (one loop: :func:`scan_then_secant`), then ``steps`` on
    # the residual itself in the scan cell widened by 1e-3 of a cell; the first of those is
    # a chord step with the cheap residual's last slope (a secant through one cheap and
    # one exact value would carry their difference into the slope).
    cheap = options if coarse is None else coarse
    (a, b, _, _, found), x, prev, slope0, g_lo, log_lane, fall_tol = scan_then_secant(
        residual, cheap, scan_points, coarse_steps, lo, hi, args
    )
    if coarse is not None:
        pad = 1e-3 * (hi - lo) / (scan_points - 1)
        a = jnp.where(a > lo, jnp.maximum(a - pad, lo), a)
        b = jnp.minimum(b + pad, hi)
        prev = (prev[0], prev[1], jnp.zeros_like(prev[2]))  # a cheap value: chord first
    x, _, _ = _secant_in_cell(
        residual, options, steps, a, b, x, prev, slope0, lo, g_lo, log_lane, fall_tol, args
    )
    return jnp.where(found, x, hi), found
