"""Vectorised first-root finders of the NumPy peer: jaxwheel's three solvers, lane by lane.

All start from the same scan: ``scan_points`` points on [lo, hi] find the first cell
[a, b] with g(a) < 0 ≤ g(b) (``found`` False where there is none, x = hi then). Then

* :func:`first_root` (jaxwheel ``first_root``): ``refine_steps`` fixed Illinois
  (modified regula falsi) steps;
* :func:`first_root_newton` (jaxwheel ``first_root_newton``): the scan and
  ``coarse_steps`` safeguarded Newton steps on a cheap residual, then ``newton_steps``
  on the full one in the scan cell widened by 1e-3 of a cell each side. The derivative
  comes with the value from ``g_dg(x) -> (g, dg/dx)`` (forward-mode dual numbers,
  :mod:`benchmarks._dual`). Every evaluation narrows the bracket; a step that leaves it
  by more than 4 ulps, or meets a non-positive slope, bisects instead; in the first cell
  the step is Newton on ln(g − g(lo)) against ln(x − lo); the result is the last Newton
  step, or the best evaluated iterate after a bisection (jaxwheel/_root.py, docs/model.md
  "Solvers");
* :func:`first_root_secant` (jaxwheel ``first_root_secant``, its default): the stages of
  the Newton finder with safeguarded secant steps, plain evaluations of g only: the line
  through the last two evaluations (in ln(g − g(lo)) against ln(x − lo) on a first-cell
  lane) gives the next point; the first step goes from b with the power
  :data:`FIRST_CELL_POWER` on a first-cell lane, to the regula-falsi point elsewhere; the
  first step on the full residual is a chord step with the cheap residual's last slope;
  a step out of the bracket (4 ulps slack) bisects it, geometrically on a log lane; the
  result is the last secant step, or the best evaluated iterate after a bisection.

Every lane does the same number of evaluations (no lane stops early), as under ``vmap``.
"""

from __future__ import annotations

import numpy as np


def _scan(g, lo, hi, scan_points, with_g_lo=False):
    """First cell [a, b] of a ``scan_points`` scan with g(a) < 0 ≤ g(b); (a, b, ga, gb, found),
    and g(lo) (the scan's first value) after them with ``with_g_lo``."""
    t = np.linspace(0.0, 1.0, scan_points)
    xs = lo[:, None] + (hi - lo)[:, None] * t
    gs = np.stack([g(xs[:, i]) for i in range(scan_points)], axis=1)
    nonneg = gs >= 0
    found = nonneg.any(axis=1) & np.isfinite(gs).all(axis=1)
    first = np.argmax(nonneg, axis=1)
    rows = np.arange(lo.shape[0])
    i0 = np.maximum(first - 1, 0)
    cell = (xs[rows, i0], xs[rows, first], gs[rows, i0], gs[rows, first], found)
    return (*cell, gs[:, 0]) if with_g_lo else cell


def first_root(g, lo, hi, scan_points, refine_steps):
    """Scan + ``refine_steps`` Illinois steps; (x, found)."""
    a, b, ga, gb, found = _scan(g, lo, hi, scan_points)
    last = np.zeros_like(a)
    for _ in range(refine_steps):
        den = gb - ga
        with np.errstate(divide="ignore", invalid="ignore"):
            x = np.where(den > 0, b - gb * (b - a) / np.where(den > 0, den, 1.0), 0.5 * (a + b))
        x = np.clip(x, np.minimum(a, b), np.maximum(a, b))
        gx = g(x)
        up = gx >= 0
        a, ga, b, gb = (
            np.where(up, a, x),
            np.where(up, np.where(last == 1, 0.5 * ga, ga), gx),
            np.where(up, x, b),
            np.where(up, gx, np.where(last == -1, 0.5 * gb, gb)),
        )
        last = np.where(up, 1.0, -1.0)
    x = np.where(np.abs(ga) < np.abs(gb), a, b)
    return np.where(found, x, hi), found


def _newton_in_cell(g_dg, steps, a, b, x, lo, g_lo, first_cell):
    """``steps`` safeguarded Newton steps from x in [a, b] (jaxwheel ``_newton_in_cell``)."""
    slack = 4 * np.finfo(float).eps * (np.abs(a) + np.abs(b))
    best_x, best_g = x, np.full_like(x, np.inf)
    newton = np.ones(x.shape, bool)
    for _ in range(steps):
        g, dg = g_dg(x)
        better = np.abs(g) < best_g
        best_x, best_g = np.where(better, x, best_x), np.where(better, np.abs(g), best_g)
        up = g >= 0
        a, b = np.where(up, a, x), np.where(up, x, b)
        ok = (dg > 0) & np.isfinite(dg) & np.isfinite(g)
        x_lin = x - g / np.where(ok, dg, 1.0)
        # Log-log Newton in the first cell: ln G = ln(g − g_lo) against t = ln(x − lo).
        G = g - g_lo
        pos = first_cell & ok & (G > 0) & (x > lo)
        slope = (x - lo) * dg / np.where(pos, G, 1.0)
        dt = -(np.log(np.where(pos, G, 1.0)) - np.log(np.where(pos, -g_lo, 1.0))) / slope
        x_log = lo + (x - lo) * np.exp(np.clip(dt, -80.0, 80.0))
        x_new = np.where(pos, x_log, x_lin)
        newton = ok & (x_new >= a - slack) & (x_new <= b + slack)
        x = np.where(newton, np.clip(x_new, a, b), 0.5 * (a + b))
    return np.where(newton | ~np.isfinite(best_g), x, best_x)


def first_root_newton(g_dg, lo, hi, scan_points, newton_steps, coarse_g, coarse_g_dg, coarse_steps):
    """Scan and ``coarse_steps`` Newton steps on ``coarse_g``, then ``newton_steps`` on
    ``g_dg`` in the widened scan cell (jaxwheel ``_solver.bracket.bracket_and_newton``); (x, found)."""
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        a, b, ga, gb, found = _scan(coarse_g, lo, hi, scan_points)
        g_lo = np.where(a > lo, 0.0, ga)  # g(lo) when the cell starts at lo
        first_cell = (a <= lo) & (ga < 0)
        den = gb - ga
        secant = b - gb * (b - a) / np.where(den > 0, den, 1.0)
        x = np.clip(np.where(first_cell | ~(den > 0), b, secant), a, b)
        if coarse_steps:
            x = _newton_in_cell(coarse_g_dg, coarse_steps, a, b, x, lo, g_lo, first_cell)
        pad = 1e-3 * (hi - lo) / (scan_points - 1)
        a = np.where(a > lo, np.maximum(a - pad, lo), a)
        b = np.minimum(b + pad, hi)
        x = _newton_in_cell(g_dg, newton_steps, a, b, x, lo, g_lo, first_cell)
    return np.where(found, x, hi), found


#: jaxwheel ``FIRST_CELL_POWER``: the power of g − g(lo) ∝ (x − lo)^p assumed by the first
#: secant step of a first-cell lane (jaxwheel/_root.py says why 8).
FIRST_CELL_POWER = 8.0


def _secant_coordinates(x, g, lo, g_lo, log_lane):
    """(φ, ψ, usable): (x, g), or (ln(x − lo), ln(g − g_lo) − ln(−g_lo)) on a log lane
    (jaxwheel ``_secant_coordinates``)."""
    G = g - g_lo
    ok = (x > lo) & (G > 0) & (g_lo < 0)
    phi = np.where(log_lane, np.log(np.where(ok, x - lo, 1.0)), x)
    psi = np.where(log_lane, np.log(np.where(ok, G, 1.0)) - np.log(np.where(ok, -g_lo, 1.0)), g)
    return phi, psi, ~log_lane | ok


def _secant_target(phi, psi, slope, lo, log_lane):
    """x of the step φ − ψ / slope, mapped back from log coordinates (jaxwheel ``_secant_target``)."""
    phi_new = phi - psi / slope
    return np.where(log_lane, lo + np.exp(np.clip(phi_new, -745.0, 80.0)), phi_new)


def _secant_in_cell(g_fn, steps, a, b, x, prev, slope, lo, g_lo, log_lane, fall_tol):
    """``steps`` safeguarded secant steps from x in [a, b], plain evaluations (jaxwheel
    ``_secant_in_cell``); (estimate, last (φ, ψ, usable), last slope)."""
    slack = 4 * np.finfo(float).eps * (np.abs(a) + np.abs(b))
    phi_p, psi_p, use_p = prev
    best_x, best_g = x, np.full_like(x, np.inf)
    secant = np.ones(x.shape, bool)
    for _ in range(steps):
        g = g_fn(x)
        better = np.abs(g) < best_g  # False for a NaN g
        best_x, best_g = np.where(better, x, best_x), np.where(better, np.abs(g), best_g)
        up = g >= 0
        a, b = np.where(up, a, x), np.where(up, x, b)
        phi, psi, use = _secant_coordinates(x, g, lo, g_lo, log_lane)
        d_phi = phi - phi_p
        # A fresh slope only from points more than a few ulps apart: two iterates at the
        # root to rounding give a slope of noise, which the next (chord) step would use.
        apart = np.abs(d_phi) > 16 * np.finfo(x.dtype).eps * (np.abs(phi) + np.abs(phi_p))
        paired = use & use_p & apart
        fresh = np.where(paired, (psi - psi_p) / np.where(apart, d_phi, 1.0), slope)
        slope = np.where((fresh > 0) & np.isfinite(fresh), fresh, slope)
        # A dip: the residual falls towards larger x below the root, by more than rounding.
        change = np.where(log_lane, -g_lo * (np.exp(psi) - np.exp(psi_p)), psi - psi_p)
        dip = paired & (fresh <= 0) & (g < 0) & (np.abs(change) > fall_tol)
        ok = use & (slope > 0) & np.isfinite(slope) & np.isfinite(g) & ~dip
        x_new = _secant_target(phi, psi, np.where(ok, slope, 1.0), lo, log_lane)
        secant = ok & (x_new >= a - slack) & (x_new <= b + slack)
        # Bisection: geometric on a log lane once a point below the root is known.
        geometric = log_lane & (a > lo)
        mid = np.where(geometric, lo + np.sqrt(np.where(geometric, (a - lo) * (b - lo), 0.0)), 0.5 * (a + b))
        x = np.where(secant, np.clip(x_new, a, b), mid)
        phi_p, psi_p, use_p = phi, psi, use
    estimate = np.where(secant | ~np.isfinite(best_g), x, best_x)
    return estimate, (phi_p, psi_p, use_p), slope


def first_root_secant(g, lo, hi, scan_points, secant_steps, coarse_g, coarse_steps):
    """Scan and ``coarse_steps`` secant steps on ``coarse_g``, then ``secant_steps`` on
    ``g`` in the widened scan cell, the first a chord step with the coarse slope
    (jaxwheel ``_solver.bracket.bracket_and_secant``); plain evaluations only; (x, found)."""
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        a, b, ga, gb, found, g_scan_lo = _scan(coarse_g, lo, hi, scan_points, with_g_lo=True)
        g_lo = np.where(a > lo, 0.0, ga)  # g(lo) when the cell starts at lo
        # The least fall that counts as a dip: √ε |g(lo)| (jaxwheel ``_fall_tolerance``).
        fall_tol = np.sqrt(np.finfo(float).eps) * np.abs(g_scan_lo)
        log_lane = (a <= lo) & (ga < 0)
        den = gb - ga
        cell = den > 0
        # First step: from b along the assumed power law on a log lane, else regula falsi.
        phi_b, psi_b, use_b = _secant_coordinates(b, gb, lo, g_lo, log_lane)
        slope = np.where(log_lane, FIRST_CELL_POWER, np.where(cell, den / np.where(b > a, b - a, 1.0), 1.0))
        x = np.where(cell & use_b, _secant_target(phi_b, psi_b, slope, lo, log_lane), b)
        x = np.clip(np.where(np.isfinite(x), x, b), a, b)
        prev = (phi_b, psi_b, use_b & cell)
        if coarse_steps:
            x, prev, slope = _secant_in_cell(
                coarse_g, coarse_steps, a, b, x, prev, slope, lo, g_lo, log_lane, fall_tol
            )
        pad = 1e-3 * (hi - lo) / (scan_points - 1)
        a = np.where(a > lo, np.maximum(a - pad, lo), a)
        b = np.minimum(b + pad, hi)
        prev = (prev[0], prev[1], np.zeros_like(prev[2]))  # a coarse value: chord first
        x, _, _ = _secant_in_cell(g, secant_steps, a, b, x, prev, slope, lo, g_lo, log_lane, fall_tol)
    return np.where(found, x, hi), found
