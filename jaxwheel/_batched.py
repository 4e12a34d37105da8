"""The batched convenience layer: static state, performance, slip sweeps (jit-compiled).

These stand on the per-lane core (:func:`jaxwheel.solve_static`,
:func:`jaxwheel.solve_dynamic`), as a user's own ``jit``/``vmap`` code would. Every
entry point

1. validates concrete inputs eagerly (``ValueError`` naming field, value and range);
   traced inputs skip this and are flagged in the result instead;
2. casts every leaf to one floating dtype, the result type of the inputs (float32 in,
   float32 out; the library never switches x64 on);
3. broadcasts soils, wheels and loads over their leading axes, flattens the batch and
   vmaps the model over it (``chunk_size`` bounds memory with ``jax.lax.map``);
4. compiles once per shape, dtype and :class:`ModelOptions`.
"""

from __future__ import annotations

import dataclasses
import math

import jax
import jax.numpy as jnp
import numpy as np
from jax.typing import ArrayLike

from ._compile import jit
from ._model.dynamic import Performance, solve_dynamic
from ._model.static import StaticState, solve_static
from ._params.inputs import (
    SLIP_ANGLE_RANGE,
    cast_tree,
    check_numeric,
    common_dtype,
    prepare_inputs,
    validate_inputs,
)
from ._params.load import Load
from ._params.options import DEFAULT_OPTIONS, POLYNOMIAL_TRIG_POINTS, ModelOptions
from ._params.ranges import check_range, is_concrete
from ._params.soil import Soil
from ._params.wheel import Wheel


def _flatten_batch(tree):
    """Broadcast every leaf to the common batch shape and flatten it to one axis."""
    leaves = jax.tree_util.tree_leaves(tree)
    shape = jnp.broadcast_shapes(*[jnp.shape(x) for x in leaves])
    size = math.prod(shape)
    flat = jax.tree_util.tree_map(lambda x: jnp.broadcast_to(x, shape).reshape(size), tree)
    return flat, shape


def _unflatten(tree, shape):
    return jax.tree_util.tree_map(lambda x: x.reshape(shape + x.shape[1:]), tree)


def _batch_size(tree) -> int:
    """Number of lanes the leaves of ``tree`` broadcast to."""
    return math.prod(jnp.broadcast_shapes(*[jnp.shape(x) for x in jax.tree_util.tree_leaves(tree)]))


def _resolve_trig(options: ModelOptions, n_points: int) -> ModelOptions:
    """``trig="auto"`` made concrete for a call of ``n_points`` lanes (ModelOptions.trig):
    a small program compiles faster with XLA's sin/cos, a large one runs faster with the
    polynomials. The jitted cores take the resolved options as a static argument, so each
    choice is its own program."""
    if options.trig != "auto":
        return options
    kind = "polynomial" if n_points >= POLYNOMIAL_TRIG_POINTS else "xla"
    return dataclasses.replace(options, trig=kind)


def _map(fn, xs, chunk_size):
    if chunk_size is None:
        return jax.vmap(fn)(xs)
    return jax.lax.map(fn, xs, batch_size=chunk_size)


def _with_masked_static(out: Performance) -> Performance:
    # The per-lane core keeps finite placeholders for gradients; the public result NaNs them.
    return dataclasses.replace(out, static=out.static.masked())


@jit(static_argnames=("options",))
def _static_core(soil, wheel, load, options):
    (soil, wheel, load), shape = _flatten_batch((soil, wheel, load))
    out = jax.vmap(lambda s, w, l: solve_static(s, w, l, options).masked())(soil, wheel, load)
    return _unflatten(out, shape)


@jit(static_argnames=("options", "chunk_size"))
def _performance_core(soil, wheel, load, slip, beta, options, chunk_size):
    (soil, wheel, load, slip, beta), shape = _flatten_batch((soil, wheel, load, slip, beta))

    def one(i):
        s, w, l, sl, be = jax.tree_util.tree_map(lambda x: x[i], (soil, wheel, load, slip, beta))
        st = solve_static(s, w, l, options)
        return _with_masked_static(solve_dynamic(s, w, l, st, sl, options, slip_angle=be))

    out = _map(one, jnp.arange(slip.shape[0]), chunk_size)
    return _unflatten(out, shape)


@jit(static_argnames=("options", "chunk_size"))
def _sweep_core(soil, wheel, load, slip, beta, options, chunk_size):
    (soil, wheel, load), shape = _flatten_batch((soil, wheel, load))
    # The static solve is chunked too (chunk_size designs at a time): its 256-point scans,
    # unchunked over 5·10⁴ designs, held most of a 10⁶-point sweep's memory
    # (benchmarks/RESULTS.md, memory).
    statics = _map(lambda dsg: solve_static(*dsg, options), (soil, wheel, load), chunk_size)
    n_slip = slip.shape[0]
    n_points = statics.z0.shape[0] * n_slip

    def one(i):
        d, k = i // n_slip, i % n_slip
        s, w, l, st = jax.tree_util.tree_map(lambda x: x[d], (soil, wheel, load, statics))
        return _with_masked_static(solve_dynamic(s, w, l, st, slip[k], options, slip_angle=beta[k]))

    out = _map(one, jnp.arange(n_points), chunk_size)
    return _unflatten(out, shape + (n_slip,))


def _slip_angle(slip_angle: ArrayLike, slip: jax.Array, options: ModelOptions) -> jax.Array:
    """β checked eagerly (range, and that the seed model is not asked for one) and cast
    to the dtype of the other inputs."""
    check_range("", "slip_angle", slip_angle, lo=SLIP_ANGLE_RANGE[0], hi=SLIP_ANGLE_RANGE[1], unit="rad")
    three_d = options.lateral != "none" or options.stress == "rft"
    if not three_d and is_concrete(slip_angle) and np.any(np.asarray(slip_angle) != 0):
        raise ValueError("slip_angle != 0 needs a 3-D model: ModelOptions(lateral='ishigami' or 'isotropic')")
    return jnp.asarray(slip_angle, slip.dtype)


def static_state(
    soil: Soil, wheel: Wheel, load: Load, options: ModelOptions = DEFAULT_OPTIONS
) -> StaticState:
    """Static deflection δ_t, flat length l_t, angle θ_t and sinkage z0 (Sec 3.1, eqs 1–4).

    Fields of ``soil``, ``wheel`` and ``load`` may carry leading batch axes; they
    broadcast together. Lanes without a static equilibrium have ``feasible = False`` and
    NaN lengths; ``max_load`` [N] says how much that wheel can carry.

    Args:
        soil: terrain parameters (SI, radians).
        wheel: wheel parameters (SI).
        load: vertical load W [N].
        options: static model options.

    Returns:
        A :class:`StaticState` with the batch shape.

    >>> import math, jaxwheel as jw
    >>> soil, wheels, load = jw.paper_case()
    >>> st = jw.static_state(soil, wheels[2], load)   # P_w = 5000 Pa
    >>> bool(st.feasible), bool(st.rigid)
    (True, False)
    """
    validate_inputs(soil, wheel, load)
    dtype = common_dtype(soil, wheel, load)
    options = _resolve_trig(options, _batch_size((soil, wheel, load)))
    return _static_core(cast_tree(soil, dtype), cast_tree(wheel, dtype), cast_tree(load, dtype), options)


def performance(
    soil: Soil,
    wheel: Wheel,
    load: Load,
    slip: ArrayLike,
    options: ModelOptions = DEFAULT_OPTIONS,
    *,
    slip_angle: ArrayLike = 0.0,
    chunk_size: int | None = None,
) -> Performance:
    """Dynamic sinkage, forces, torque and tractive efficiency at slip ``s``.

    Elementwise: ``slip`` broadcasts with the batch axes of ``soil``, ``wheel`` and
    ``load``. For the outer product of designs × a slip vector use :func:`sweep`.
    Reverse-mode differentiable in every float field (implicit differentiation through
    both solves; forward mode is not available through ``jax.custom_vjp``).

    Args:
        soil, wheel, load: the case (SI units).
        slip: slip ratio s ∈ [−1, 1] (eq 9).
        options: torque/braking readings, quadrature order, solver sizes, 3-D model.
        slip_angle: slip angle β [rad] ∈ [−π/2, π/2], broadcasting like ``slip``; needs
            ``options.lateral`` other than "none" unless 0 (docs/model.md, "The 3-D wheel").
        chunk_size: evaluate the flattened batch in chunks of this many points.

    >>> import jaxwheel as jw
    >>> soil, wheels, load = jw.paper_case()
    >>> p = jw.performance(soil, wheels[2], load, 0.3)
    >>> bool(p.valid), bool(abs(p.Fz - load.W) < 1e-6 * load.W)
    (True, True)
    """
    soil, wheel, load, slip = prepare_inputs(soil, wheel, load, slip)
    beta = _slip_angle(slip_angle, slip, options)
    options = _resolve_trig(options, _batch_size((soil, wheel, load, slip, beta)))
    return _performance_core(soil, wheel, load, slip, beta, options, chunk_size)


def sweep(
    soil: Soil,
    wheel: Wheel,
    load: Load,
    slip: ArrayLike,
    options: ModelOptions = DEFAULT_OPTIONS,
    *,
    slip_angle: ArrayLike = 0.0,
    chunk_size: int | None = None,
) -> Performance:
    """Performance over a 1-D vector of slips for every design in the batch.

    The designs (leading axes of ``soil``, ``wheel``, ``load``, broadcast together) are
    solved statically once each; the result has shape ``batch_shape + (len(slip),)``.
    ``chunk_size`` evaluates the design × slip points, and the static solves of the
    designs, in chunks of that many (bounded memory: 10⁶ points peak at about 1 GB with
    ``chunk_size=1000``, benchmarks/RESULTS.md). One compilation per shape, dtype and options. ``slip_angle``
    [rad] is a scalar or a vector the length of ``slip`` (one β per slip point).

    >>> import numpy as np, jaxwheel as jw
    >>> soil, wheels, load = jw.paper_case()
    >>> out = jw.sweep(soil, wheels[2], load, np.linspace(0.0, 1.0, 5))
    >>> out.DP.shape
    (5,)
    """
    check_numeric("slip", slip)
    slip = jnp.asarray(slip)
    if slip.ndim != 1 or slip.size == 0:
        raise ValueError(f"sweep: slip must be a non-empty 1-D vector, got shape {slip.shape}")
    soil, wheel, load, slip = prepare_inputs(soil, wheel, load, slip)
    beta = _slip_angle(slip_angle, slip, options)
    if beta.ndim > 1 or (beta.ndim == 1 and beta.shape != slip.shape):
        raise ValueError(f"sweep: slip_angle must be a scalar or of shape {slip.shape}, got {beta.shape}")
    beta = jnp.broadcast_to(beta, slip.shape)
    options = _resolve_trig(options, _batch_size((soil, wheel, load)) * slip.shape[0])
    return _sweep_core(soil, wheel, load, slip, beta, options, chunk_size)
