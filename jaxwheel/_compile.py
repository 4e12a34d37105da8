"""``jit``: ``jax.jit`` with the XLA compile options of every jaxwheel program.

XLA's CPU backend (the jaxlib 0.10 measured here) hands reductions to YNNPACK fusions. A
YNNPACK fusion takes its operands from memory, so every quadrature row's σ, j and τ
were written out and read back before the Gauss sums: the force integrals ran at
memory speed. ``xla_cpu_experimental_ynn_fusion_type=""`` (no YNNPACK fusion types)
lets XLA fuse each row's whole chain into its reduction; the default sweep ran
×1.45–1.67 faster in the same process, with the same values to rounding (benchmarks/RESULTS.md, "Fusion").

The option is passed per program (``jax.jit(..., compiler_options=...)``), never
through ``XLA_FLAGS``: the user's other programs keep XLA's defaults. A jaxlib that
does not know the option (older ones) gets none, found by compiling one scalar
program at the first call (not at import). ``JAXWHEEL_XLA_DEFAULTS=1`` turns the
option off (e.g. to compare).
"""

from __future__ import annotations

import functools
import os

import jax

#: The options tried, in XLA's DebugOptions names.
FUSION_OPTIONS = {"xla_cpu_experimental_ynn_fusion_type": ""}


@functools.cache
def compiler_options() -> dict[str, str]:
    """The options this jaxlib accepts: :data:`FUSION_OPTIONS`, or {} (see module docstring)."""
    if os.environ.get("JAXWHEEL_XLA_DEFAULTS") == "1":
        return {}
    try:
        jax.jit(lambda x: x + 1.0, compiler_options=FUSION_OPTIONS).lower(1.0).compile()
    except Exception:  # an unknown option (INVALID_ARGUMENT) or no compiler_options argument
        return {}
    return dict(FUSION_OPTIONS)


class _LazyJit:
    """``jax.jit(fun, compiler_options=compiler_options(), **kwargs)``, built at first use
    (the probe compiles, so it must not run at import). Attributes (``lower``,
    ``_cache_size``, ...) are the jitted function's."""

    def __init__(self, fun, kwargs):
        self._fun, self._kwargs, self._jitted, self._plain = fun, kwargs, None, None
        functools.update_wrapper(self, fun)

    def _get(self):
        if self._jitted is None:
            self._jitted = jax.jit(self._fun, compiler_options=compiler_options(), **self._kwargs)
        return self._jitted

    def _nested(self):
        # JAX refuses compiler_options on a jit traced inside another transformation
        # ("can only be passed to top-level jax.jit"); there the outer program's options
        # apply (wrap it in jaxwheel.jit to get them).
        if self._plain is None:
            self._plain = jax.jit(self._fun, **self._kwargs)
        return self._plain

    def __call__(self, *args, **kwargs):
        traced = any(isinstance(x, jax.core.Tracer) for x in jax.tree_util.tree_leaves((args, kwargs)))
        return (self._nested() if traced else self._get())(*args, **kwargs)

    def __getattr__(self, name):
        if name.startswith("__"):
            raise AttributeError(name)
        return getattr(self._get(), name)


def jit(fun=None, **kwargs):
    """``jax.jit`` with :func:`compiler_options`; usable as ``@jit`` or ``@jit(static_argnames=...)``."""
    if fun is None:
        return lambda f: _LazyJit(f, kwargs)
    return _LazyJit(fun, kwargs)
