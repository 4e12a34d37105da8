"""First root of a scalar residual on a bracket, with an implicit-function-theorem VJP.

Forward: the finders of :mod:`jaxwheel._solver.bracket` (a coarse scan for the first
cell with a sign change, then fixed Illinois, Newton or secant steps inside it). A lane
without a sign change returns ``found = False`` and the placeholder x = hi, never an
exception.

Backward: at the solution x*(args), g(x*, args) = 0, so dx*/dargs = −(∂g/∂x)⁻¹ ∂g/∂args.
One VJP of g at x* gives ∂g/∂x and ∂g/∂args; the cotangent of ``args`` is λ ∂g/∂args with
λ = −x̄ / ∂g/∂x (:func:`jaxwheel._solver.implicit.implicit_multiplier`, the one place
that writes it); the iterations are never differentiated (jaxopt ``implicit_diff``;
optimistix ``_ad.py``). ``jax.custom_vjp`` rules out forward mode (``jax.jvp``/``jacfwd``)
through the solve. The backward pass calls the residual with the same static
``options`` as the forward pass, so it traces the same model (e.g. the same trig kernels).

The residual must be a module-level function ``residual(x, args, options)`` that closes
over no arrays; ``options`` is hashable and static.
"""

from __future__ import annotations

import dataclasses
import functools
from typing import Any

import jax
import jax.numpy as jnp

from .bracket import Residual, bracket_and_newton, bracket_and_refine, bracket_and_secant, first_cell, refine
from .implicit import implicit_cotangent, implicit_multiplier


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
    return bracket_and_refine(residual, options, scan_points, refine_steps, lo, hi, args)


def _first_root_fwd(residual, options, scan_points, refine_steps, lo, hi, args):
    x, found = bracket_and_refine(residual, options, scan_points, refine_steps, lo, hi, args)
    return (x, found), (x, found, lo, hi, args)


def _first_root_bwd(residual, options, scan_points, refine_steps, saved, cotangents):
    x, found, lo, hi, args = saved
    args_bar = _implicit_args_bar(residual, options, x, found, args, cotangents[0])
    return jnp.zeros_like(lo), jnp.zeros_like(hi), args_bar


def _implicit_args_bar(residual, options, x, found, args, x_bar):
    """The cotangent of ``args`` for the root x (implicit function theorem; zero where not found)."""
    # One VJP of g at the solution gives both ∂g/∂x and ∂g/∂args (cotangent 1).
    _, vjp_g = jax.vjp(lambda x_, a_: residual(x_, a_, options), x, args)
    g_x, g_args = vjp_g(jnp.ones_like(x))
    return implicit_cotangent(implicit_multiplier(x_bar, g_x, found), g_args)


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
    return refine(residual, options, refine_steps, *first_cell(xs, gs), xs[-1], args)


def _first_root_of_scan_fwd(residual, options, refine_steps, xs, gs, args):
    x, found = refine(residual, options, refine_steps, *first_cell(xs, gs), xs[-1], args)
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
    return bracket_and_newton(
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
    return bracket_and_secant(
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


first_root_newton.defvjp(*_staged_vjp(bracket_and_newton))
first_root_secant.defvjp(*_staged_vjp(bracket_and_secant))


def first_root_on_unit_interval(residual: Residual, options, args, dtype) -> tuple[jax.Array, jax.Array]:
    """(x, found): the smallest root in [0, 1] of ``residual(x, args, options)`` by the
    finder ``options.solver`` names (:class:`jaxwheel.ModelOptions`).

    ``"secant"`` and ``"newton"`` quadrature by need: the scan and their first steps at
    ``coarse_order``, the polishing steps (and every reported force) at ``quad_order``;
    ``"illinois"`` is :func:`first_root` at ``quad_order`` throughout. ``dtype`` is the
    bracket's (the wheel's float type). Every model's sinkage solve picks its finder here.
    """
    zero, one = jnp.zeros((), dtype), jnp.ones((), dtype)
    if options.solver in ("secant", "newton"):
        coarse = dataclasses.replace(options, quad_order=min(options.coarse_order, options.quad_order))
        find, steps, coarse_steps = {
            "secant": (first_root_secant, options.secant_steps, options.secant_coarse_steps),
            "newton": (first_root_newton, options.newton_steps, options.coarse_steps),
        }[options.solver]
        return find(residual, options, options.scan_points, steps, zero, one, args, coarse, coarse_steps)
    return first_root(residual, options, options.scan_points, options.refine_steps, zero, one, args)
