"""Slip-dependent sinkage exponent (Ding et al. 2011), an option of the dynamic solve.

Ding, Gao, Deng, Iagnemma, 2011, "Experimental study and analysis on driving wheels'
performance for planetary exploration rovers moving in deformable soil", J.
Terramechanics 48(1): the sinkage exponent of the Wong–Reece stress rises with slip,
n = n_0 + n_1 |s|. Here n_0 is ``Soil.n`` (the static solve keeps it: a wheel at rest
has no slip) and |s| is smoothed as √(s² + ε²) − ε, ε = 0.01, so that n(0) = n exactly
and the exponent is differentiable at s = 0 (docs/model.md, "The 3-D wheel").
"""

from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp

from .._params.options import ModelOptions
from .._params.soil import Soil

#: Smoothing width ε of |s| in n(s) = n + n_1 (√(s² + ε²) − ε).
SLIP_SINKAGE_EPS = 0.01


def sinkage_exponent(soil: Soil, slip: jax.Array) -> jax.Array:
    """n(s) = n + n_1 (√(s² + ε²) − ε) [-]."""
    eps = SLIP_SINKAGE_EPS
    return soil.n + soil.n_1 * (jnp.sqrt(slip**2 + eps**2) - eps)


def dynamic_soil(soil: Soil, slip: jax.Array, options: ModelOptions) -> Soil:
    """The soil of the dynamic solve: ``soil`` itself, or with n(s) under ``slip_sinkage``.

    Built without the constructor's eager check (the core never raises; an n(s)
    outside (0, 3) is flagged by the range table's row ``n + n_1``).
    """
    if not options.slip_sinkage:
        return soil
    leaves = {f.name: getattr(soil, f.name) for f in dataclasses.fields(soil)}
    leaves["n"] = sinkage_exponent(soil, slip)
    treedef = jax.tree_util.tree_structure(soil)
    return jax.tree_util.tree_unflatten(treedef, [leaves[f.name] for f in dataclasses.fields(soil)])
