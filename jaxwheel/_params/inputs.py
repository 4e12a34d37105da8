"""Preparing inputs for the model: eager validation, one floating dtype for every leaf.

The batched layer (:mod:`jaxwheel._batched`) and clients that call the per-lane core
themselves (optimisers, fits, benchmarks) share these steps:

1. :func:`validate_inputs`: concrete, non-physical input raises ``ValueError`` naming the
   quantity, its value and the valid range (one table, :mod:`jaxwheel._params.ranges`); traced
   input is skipped here and flagged in the result's :class:`Validity` instead;
2. :func:`common_dtype` and :func:`cast_tree`: every leaf cast to the result type of the
   inputs (float32 in, float32 out; the library never switches x64 on).
"""

from __future__ import annotations

import math
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
from jax.typing import ArrayLike

from .load import Load
from .ranges import check_eager, check_range
from .soil import Soil
from .wheel import Wheel

#: Valid range of the slip ratio s (eq 9).
SLIP_RANGE = (-1.0, 1.0)
#: Valid range of the slip angle β [rad] of the 3-D model, closed: [−90°, 90°].
SLIP_ANGLE_RANGE = (-math.pi / 2, math.pi / 2)


def validate_inputs(soil: Soil, wheel: Wheel, load: Load, slip: ArrayLike | None = None) -> None:
    """Raise ``TypeError``/``ValueError`` for wrong types or concrete values out of range.

    Checks every row of the parameter-range table, including those that need two
    objects (k_c/b + k_φ > 0 needs the soil and the wheel width), and the slip s ∈
    [−1, 1]. Traced leaves are skipped (see ``Validity.params_in_range``).
    """
    for obj, cls, arg in ((soil, Soil, "soil"), (wheel, Wheel, "wheel"), (load, Load, "load")):
        if not isinstance(obj, cls):
            raise TypeError(f"{arg}: expected a jaxwheel.{cls.__name__}, got {type(obj).__name__}")
    check_eager(soil, wheel, load)
    if slip is not None:
        check_numeric("slip", slip)
        check_range("", "slip", slip, lo=SLIP_RANGE[0], hi=SLIP_RANGE[1])


def check_numeric(name: str, value: Any) -> None:
    """``TypeError`` unless ``value`` is a number or an array of numbers (not a string).

    A slip given as ``"0.2"`` would otherwise reach ``jnp.asarray`` and fail with numpy's
    "data type '.2' not understood".
    """
    if isinstance(value, (jax.Array, jax.core.Tracer)):
        return
    kind = np.asarray(value, dtype=object if isinstance(value, (list, tuple)) else None).dtype.kind
    texts = isinstance(value, (str, bytes)) or kind in "SUa"
    if kind == "O":
        texts = any(isinstance(v, (str, bytes)) for v in np.ravel(np.asarray(value, dtype=object)))
    if texts:
        raise TypeError(f"{name} = {value!r} must be a number or an array of numbers, not text")


def common_dtype(*trees: Any) -> jnp.dtype:
    """The floating result type of every leaf of ``trees`` (a float type for int input)."""
    leaves = [x for t in trees for x in jax.tree_util.tree_leaves(t)]
    dtype = jnp.result_type(*leaves)
    if not jnp.issubdtype(dtype, jnp.floating):
        dtype = jnp.result_type(float)
    return dtype


def cast_tree(tree: Any, dtype: Any) -> Any:
    """Every leaf of ``tree`` as a JAX array of ``dtype``."""
    return jax.tree_util.tree_map(lambda x: as_array(x, dtype), tree)


def as_array(x: Any, dtype: Any) -> jax.Array:
    """``x`` as a JAX array of ``dtype``.

    A Python or NumPy number is cast on the host and then placed on the device: JAX casts
    it by dispatching ``convert_element_type``, which a fresh process must lower and
    compile first (0.1 s of a warm ``jaxwheel optimize-pressure``). A JAX array or a
    tracer is cast by JAX, and so is anything asked for in a dtype this process does not
    hold (float64 without x64): JAX warns of the truncation.
    """
    if isinstance(x, jax.Array) or jax.dtypes.canonicalize_dtype(dtype) != np.dtype(dtype):
        return jnp.asarray(x, dtype)
    return jax.device_put(np.asarray(x, dtype))


def prepare_inputs(
    soil: Soil, wheel: Wheel, load: Load, slip: ArrayLike
) -> tuple[Soil, Wheel, Load, jax.Array]:
    """:func:`validate_inputs`, then every leaf and the slip cast to their common dtype."""
    validate_inputs(soil, wheel, load, slip)
    dtype = common_dtype(soil, wheel, load, slip)
    return cast_tree(soil, dtype), cast_tree(wheel, dtype), cast_tree(load, dtype), as_array(slip, dtype)
