"""sin, cos and tan of the stress integrands: XLA's, or polynomials XLA can vectorise.

Two implementations, chosen per program by ``ModelOptions.trig``:

* ``"xla"``: ``jnp.sin``/``cos``/``tan``, one HLO operation each: cheap to compile,
  about 7 ns an element to run in float64 on XLA's CPU backend;
* ``"polynomial"``: the functions below, a few dozen fused operations each: sin + cos
  ×4 faster an element, a 10⁴-point sweep ×1.7 faster to run, but twice the compile
  time of a solve (docs/performance.md), so they pay off only on large batches.

The choice is passed explicitly: :func:`functions` maps a kind to a
:class:`TrigFunctions` (``sin``, ``cos``, ``tan``); the model's functions that take
``options`` look it up from ``options.trig``, and hand it as an argument (``trig``) to
the helpers that do not. There is no trace-time global state: a traced program uses the
kernels its static options name, and nothing else. ``"auto"`` is resolved by the batched
layer (:func:`jaxwheel.sweep` and friends choose by batch size); a per-lane call with
``"auto"`` uses XLA's functions. The backward pass of a solve traces with the same
options as its forward pass (the custom VJPs call the residual with the solve's own
``options``), so under ``jax.grad`` a ``"polynomial"`` program holds no XLA sin, cos or
tan at all (tests/test_trig.py counts them).

The polynomials:

On XLA's CPU backend ``jnp.sin`` and ``jnp.cos`` cost about 7 ns an element in float64
(``exp`` 2 ns, a fused add 0.9 ns; docs/performance.md, "trig"), and the
contact integrals take about ten of them per quadrature node: they were most of the
dynamic solve's time. The functions here compute the same values from a Cody–Waite
reduction by π/2 and the Taylor polynomials of sin and cos on [−π/4, π/4], all in
fused multiply-adds that XLA vectorises, and sin and cos of one argument share the
reduction (XLA merges the identical subexpressions).

Accuracy: the polynomials' truncation is below 1e-19 relative in float64 and 2e-9 in
float32 (its ulp is 6e-8); the reduction
r = x − k·π/2, with π/2 split into three parts, is exact to within an ulp of r for
|x| < 1e5 (k < 2¹⁶), far beyond the model's angles (|θ| ≤ 2π). The result is within
an ulp or so of the correctly rounded value in absolute terms, and of full relative
precision where the reduction is trivial (|x| < π/4, e.g. the small half-angles of
the shear displacement); near a zero x ≈ kπ, k ≠ 0, it keeps the absolute accuracy
only (tests/test_trig.py measures both against NumPy's libm).

Derivatives are exact: d sin = cos dx and d cos = −sin dx through ``jax.custom_jvp``
(not the polynomial's derivative, which would be one term less accurate), and they
compose to any order in reverse mode.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import NamedTuple

import jax
import jax.numpy as jnp

from .._params.options import TRIG_OPTIONS

# π/2 = PIO2_1 + PIO2_2 + PIO2_3: float64 parts with trailing zero bits, so k·PIO2_1
# and k·PIO2_2 are exact for k < 2²⁰ (fdlibm's __kernel_rem_pio2 constants).
_PIO2_F64 = (1.57079632673412561417e00, 6.07710050650619224932e-11, 2.02226624871116645580e-21)
# The float32 split (Cephes sinf, scaled from π/4 to π/2): 8, 12 and 24 significant bits.
_PIO2_F32 = (1.5703125, 4.837512969970703125e-4, 7.54978995489188216e-8)


def _taylor(kind: str, terms: int) -> tuple[float, ...]:
    """Coefficients in r² of sin(r)/r (``kind="sin"``) or cos(r), highest power first."""
    first = 1 if kind == "sin" else 0
    return tuple((-1) ** k / math.factorial(2 * k + first) for k in range(terms))[::-1]


# Terms needed on |r| ≤ π/4: the first omitted term of sin, (π/4)^19/19! = 8e-20
# (float64) and (π/4)^11/11! = 2e-9 (float32); of cos (π/4)^18/18! = 2e-18 and
# (π/4)^12/12! = 1.2e-10.
_COEFFS = {
    jnp.dtype("float64"): (_taylor("sin", 9), _taylor("cos", 9), _PIO2_F64),
    jnp.dtype("float32"): (_taylor("sin", 5), _taylor("cos", 6), _PIO2_F32),
}


def _horner(coeffs, r2):
    p = jnp.full_like(r2, coeffs[0])
    for a in coeffs[1:]:
        p = p * r2 + a
    return p


def _sincos_raw(x: jax.Array) -> tuple[jax.Array, jax.Array]:
    """(sin x, cos x) by reduction to r = x − kπ/2, |r| ≤ π/4, and the quadrant k mod 4."""
    x = jnp.asarray(x)
    if not jnp.issubdtype(x.dtype, jnp.floating):
        x = x.astype(jnp.result_type(float))
    if x.dtype not in _COEFFS:  # float16/bfloat16: XLA's own (no speed to gain there)
        return jnp.sin(x), jnp.cos(x)
    c_sin, c_cos, (p1, p2, p3) = _COEFFS[x.dtype]
    k = jnp.round(x * (2.0 / math.pi))
    r = ((x - k * p1) - k * p2) - k * p3
    r2 = r * r
    s = r * _horner(c_sin, r2)
    c = _horner(c_cos, r2)
    q = k.astype(jnp.int32)
    odd = (q & 1) == 1
    sin = jnp.where(odd, c, s)
    cos = jnp.where(odd, s, c)
    # quadrant q: sin = (s, c, −s, −c), cos = (c, −s, −c, s)
    sin = jnp.where((q & 2) == 2, -sin, sin)
    cos = jnp.where(((q + 1) & 2) == 2, -cos, cos)
    return sin, cos


@jax.custom_jvp
def poly_sin(x: jax.Array) -> jax.Array:
    """sin x by the polynomial kernel (module docstring: accuracy and cost)."""
    return _sincos_raw(x)[0]


@jax.custom_jvp
def poly_cos(x: jax.Array) -> jax.Array:
    """cos x by the polynomial kernel (module docstring: accuracy and cost)."""
    return _sincos_raw(x)[1]


@poly_sin.defjvp
def _sin_jvp(primals, tangents):
    (x,), (dx,) = primals, tangents
    return poly_sin(x), poly_cos(x) * dx


@poly_cos.defjvp
def _cos_jvp(primals, tangents):
    (x,), (dx,) = primals, tangents
    return poly_cos(x), -poly_sin(x) * dx


def poly_tan(x: jax.Array) -> jax.Array:
    """tan x = sin x / cos x by the polynomial kernel (|x| < π/2 in this library's uses)."""
    return poly_sin(x) / poly_cos(x)


class TrigFunctions(NamedTuple):
    """The sin, cos and tan a program is traced with (:func:`functions`)."""

    sin: Callable[[jax.Array], jax.Array]
    cos: Callable[[jax.Array], jax.Array]
    tan: Callable[[jax.Array], jax.Array]


#: XLA's functions (``trig="xla"``, and ``"auto"`` in a per-lane call).
XLA = TrigFunctions(jnp.sin, jnp.cos, jnp.tan)
#: The polynomial kernels (``trig="polynomial"``).
POLYNOMIAL = TrigFunctions(poly_sin, poly_cos, poly_tan)


def functions(kind: str) -> TrigFunctions:
    """The sin, cos and tan of ``kind``: :data:`POLYNOMIAL` for ``"polynomial"``,
    :data:`XLA` for ``"xla"`` and for ``"auto"`` (which the batched layer resolves
    before it traces; a per-lane call that keeps it gets XLA's)."""
    if kind == "polynomial":
        return POLYNOMIAL
    if kind in ("xla", "auto"):
        return XLA
    raise ValueError(f"trig kind = {kind!r}; valid: {TRIG_OPTIONS}")
