"""sin, cos and tan of the stress integrands: XLA's, or polynomials XLA can vectorise.

Two implementations, chosen per program (``ModelOptions.trig``, :func:`trig_kind`):

* ``"xla"``: ``jnp.sin``/``cos``/``tan``, one HLO operation each: cheap to compile,
  about 7 ns an element to run in float64 on XLA's CPU backend;
* ``"polynomial"``: the functions below, a few dozen fused operations each: sin + cos
  ×4 faster an element, a 10⁴-point sweep ×1.7 faster to run, but twice the compile
  time of a solve (benchmarks/RESULTS.md), so they pay off only on large
  batches.

:func:`sin`, :func:`cos` and :func:`tan` read the kind at trace time from a context
variable (default ``"xla"``) that the per-lane core sets from ``options.trig``
(:func:`follows_options`). A traced program keeps the kind it was traced with, and JAX
reuses the trace of one function object with the same static arguments, so the jitted
layers take the resolved ``options`` as a static argument: each kind is its own
program. (A user's own jitted function that passes ``trig="auto"`` options keeps the
kind of its first trace; both kinds give the same values to rounding.) Under
``jax.grad`` a little of the backward pass is traced after the per-lane function has
returned and takes the enclosing kind: with ``trig="polynomial"`` the gradient of one
solve holds 4 XLA sin and 4 cos against 352 polynomial calls.

The polynomials:

On XLA's CPU backend ``jnp.sin`` and ``jnp.cos`` cost about 7 ns an element in float64
(``exp`` 2 ns, a fused add 0.9 ns; benchmarks/RESULTS.md, "Transcendentals"), and the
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

import contextlib
import contextvars
import functools
import inspect
import math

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


#: The kinds: "xla" (jnp's functions) and "polynomial" (the kernels above); the options
#: add "auto" (ModelOptions.trig).
TRIG_KINDS = tuple(k for k in TRIG_OPTIONS if k != "auto")
_KIND = contextvars.ContextVar("jaxwheel_trig_kind", default="xla")


@contextlib.contextmanager
def trig_kind(kind: str):
    """Trace the model's sin/cos/tan with ``kind`` ("xla" or "polynomial") inside the block.

    The choice is made at trace time: wrap the tracing (the first call of a jitted
    function, or the function jitted), not a call of a compiled program. "auto" leaves
    the enclosing choice (default "xla") in place.
    """
    if kind == "auto":
        yield
        return
    if kind not in TRIG_KINDS:
        raise ValueError(f"trig kind = {kind!r}; valid: {TRIG_OPTIONS}")
    token = _KIND.set(kind)
    try:
        yield
    finally:
        _KIND.reset(token)


def current_kind() -> str:
    """The kind sin/cos/tan trace with here ("xla" or "polynomial")."""
    return _KIND.get()


def sin(x: jax.Array) -> jax.Array:
    """sin x, by the kind in force at trace time (:func:`trig_kind`)."""
    return poly_sin(x) if _KIND.get() == "polynomial" else jnp.sin(x)


def cos(x: jax.Array) -> jax.Array:
    """cos x, by the kind in force at trace time (:func:`trig_kind`)."""
    return poly_cos(x) if _KIND.get() == "polynomial" else jnp.cos(x)


def tan(x: jax.Array) -> jax.Array:
    """tan x, by the kind in force at trace time (:func:`trig_kind`)."""
    return poly_tan(x) if _KIND.get() == "polynomial" else jnp.tan(x)


def follows_options(fn):
    """Decorate a per-lane function with an ``options`` parameter so that it traces
    under ``trig_kind(options.trig)`` (its default options when the call omits them)."""
    signature = inspect.signature(fn)
    default = signature.parameters["options"].default

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        bound = signature.bind_partial(*args, **kwargs).arguments
        options = bound.get("options", default)
        with trig_kind(getattr(options, "trig", "auto")):
            return fn(*args, **kwargs)

    return wrapper
