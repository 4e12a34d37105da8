"""Implicit differentiation of a root: the multiplier, and a root with its outputs in one VJP.

At a root x*(a) of g(x, a) = 0 the implicit function theorem gives
dx*/da = −(∂g/∂x)⁻¹ ∂g/∂a, so a cotangent x̄ of x* becomes the cotangent λ ∂g/∂a of a with

    λ = −x̄ / (∂g/∂x),

:func:`implicit_multiplier`, the one place it is written (the root finders of
:mod:`jaxwheel._solver.root` use it too), taken as 0 where the root was not found or
∂g/∂x is zero or not finite; :func:`implicit_cotangent` applies it leaf by leaf.

A solve x*(a) with g(x*, a) = 0 is usually followed by outputs y = h(x*, a) evaluated at
the root (the dynamic solve: the section forces at the rut depth, of which g = F_z − W
is one). Differentiating the root finder's implicit VJP and h separately linearises g
twice at the same point: once in the finder's backward pass, once inside h, which
computes F_z again. :func:`solve_and_evaluate` instead linearises h once and takes both
cotangents from it (docs/model.md, "Solvers"):

    ȳ·dy/da = ȳ·∂h/∂a + x̄_tot·dx*/da,   x̄_tot = x̄ + ȳ·∂h/∂x,
    dx*/da = −(∂g/∂x)⁻¹ ∂g/∂a,

where ∂g/∂x and ∂g/∂a come from the same VJP of h with the cotangent 1 on g and 0 on y.
The two cotangents run as one batch (``jax.vmap`` of the VJP), so the transposed program
is traced once. The iterations of the finder are never differentiated (the implicit
function theorem; jaxopt ``implicit_diff``, optimistix ``_ad.py``), and forward mode is
ruled out as for every ``jax.custom_vjp``.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

#: ``find(args, options) -> (x, found)``: the root finder (not differentiated).
Finder = Callable[[Any, Any], tuple[jax.Array, jax.Array]]
#: ``evaluate(x, args, options) -> (g, outputs)``: the residual g(x, args) (zero at the
#: root ``find`` returns) and the outputs at x.
Evaluator = Callable[[jax.Array, Any, Any], tuple[jax.Array, Any]]


def implicit_multiplier(x_bar: jax.Array, g_x: jax.Array, found: jax.Array) -> jax.Array:
    """λ = −x̄ / (∂g/∂x) (module docstring), 0 where ``found`` is False or ∂g/∂x is zero or
    not finite: such a root contributes no gradient (never a NaN)."""
    ok = found & (g_x != 0) & jnp.isfinite(g_x)
    return jnp.where(ok, -x_bar / jnp.where(ok, g_x, 1.0), 0.0)


def _float0(t) -> bool:
    return t.dtype == jax.dtypes.float0


def implicit_cotangent(lam: jax.Array, g_args: Any, direct: Any = None) -> Any:
    """The cotangent of ``args``: ``direct`` + λ ∂g/∂args, leaf by leaf (``direct`` = 0 when
    omitted). Leaves without a tangent space (boolean flags: float0 cotangents) pass
    through ``g_args`` unchanged."""
    if direct is None:
        return jax.tree_util.tree_map(lambda t: t if _float0(t) else lam * t, g_args)
    return jax.tree_util.tree_map(lambda d, t: t if _float0(t) else d + lam * t, direct, g_args)


def _row(t, i: int):
    """Row ``i`` of a leaf of a VJP batched over two cotangents (a float0 leaf: its zero)."""
    return np.zeros(t.shape[1:], jax.dtypes.float0) if _float0(t) else t[i]


@functools.partial(jax.custom_vjp, nondiff_argnums=(0, 1, 2))
def solve_and_evaluate(find: Finder, evaluate: Evaluator, options: Any, args: Any):
    """(x*, found, outputs): x* from ``find(args, options)`` and ``evaluate``'s outputs at it.

    ``find`` and ``evaluate`` are module-level functions closing over no arrays and
    ``options`` is static (hashable). ``evaluate``'s residual must be the residual whose
    root ``find`` returns, to rounding: its derivative ∂g/∂x is the one the implicit
    function theorem divides by. Where ``found`` is False, or ∂g/∂x is zero or not
    finite, the root contributes no gradient (the outputs keep their own partial
    derivatives at the placeholder x; mask them as :func:`jaxwheel.solve_dynamic` does).
    Reverse-mode differentiable in the float leaves of ``args``.
    """
    x, found = find(args, options)
    return x, found, evaluate(x, args, options)[1]


def _solve_and_evaluate_fwd(find, evaluate, options, args):
    x, found = find(args, options)
    (g, outputs), vjp_h = jax.vjp(lambda x_, a_: evaluate(x_, a_, options), x, args)
    return (x, found, outputs), (found, g, vjp_h)


def _solve_and_evaluate_bwd(find, evaluate, options, saved, cotangents):
    found, g, vjp_h = saved
    x_bar, _, y_bar = cotangents
    # Row 0: the outputs' cotangent (g's zero); row 1: g's unit cotangent (the outputs' zero).
    g_rows = jnp.stack([jnp.zeros_like(g), jnp.ones_like(g)])
    # (custom_vjp hands the bwd rule instantiated zeros, never symbolic ones.)
    y_rows = jax.tree_util.tree_map(lambda t: jnp.stack([t, jnp.zeros_like(t)]), y_bar)
    xs_bar, as_bar = jax.vmap(vjp_h)((g_rows, y_rows))
    direct, through_g = (jax.tree_util.tree_map(lambda t, i=i: _row(t, i), as_bar) for i in (0, 1))
    lam = implicit_multiplier(x_bar + xs_bar[0], xs_bar[1], found)  # x̄_tot = x̄ + ȳ·∂h/∂x
    args_bar = implicit_cotangent(lam, through_g, direct)
    return (args_bar,)


solve_and_evaluate.defvjp(_solve_and_evaluate_fwd, _solve_and_evaluate_bwd)
