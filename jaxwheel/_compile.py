"""``jit``: ``jax.jit`` with the XLA compile options of every jaxwheel program.

XLA's CPU backend (the jaxlib 0.10 measured here) hands reductions to YNNPACK fusions. A
YNNPACK fusion takes its operands from memory, so every quadrature row's σ, j and τ
were written out and read back before the Gauss sums: the force integrals ran at
memory speed. ``xla_cpu_experimental_ynn_fusion_type=""`` (no YNNPACK fusion types)
lets XLA fuse each row's whole chain into its reduction; the default sweep ran
×1.45–1.67 faster in the same process, with the same values to rounding
(docs/development.md, "Compiler options per program").

The option is passed per program (``jax.jit(..., compiler_options=...)``), never
through ``XLA_FLAGS``: the user's other programs keep XLA's defaults. A jaxlib that
does not know the option (older ones) gets none, found by compiling one scalar
program at the first call (not at import). ``JAXWHEEL_XLA_DEFAULTS=1`` turns the
option off (e.g. to compare).

**Two compile profiles.** A program is compiled for *throughput* (the default: the
options above, XLA's optimising pipeline) or for *latency*: ``jit(fun,
profile="latency")`` adds :data:`LATENCY_OPTIONS`, XLA's legacy loop emitters instead
of its MLIR fusion emitters and LLVM at -O0. On a vmapped value-and-gradient program
of the optimiser's kind that cut XLA's compilation from 9.3 s to 5.6 s (it runs in 1.65
instead of 1.13 ms a call), and on a 10⁴-point sweep from 4.3 s to 2.0 s, but that sweep
then ran 218 µs a point instead of 40 (docs/development.md, "Compile profiles"). So
"latency" is for programs that run few lanes a few times, where compilation is the
whole cost: the optimiser's and the CLI applications'
programs (``optimize``, ``jaxwheel.apps``). The library's sweeps stay "throughput".
"""

from __future__ import annotations

import functools
import os
from collections.abc import Callable
from typing import Any

import jax

#: The options tried, in XLA's DebugOptions names.
FUSION_OPTIONS = {"xla_cpu_experimental_ynn_fusion_type": ""}
#: What the "latency" profile adds: XLA's legacy (pre-MLIR) elemental loop emitters,
#: cheaper to compile and slower to run, and no LLVM optimisation passes.
LATENCY_OPTIONS = {"xla_cpu_use_fusion_emitters": False, "xla_backend_optimization_level": 0}
#: The compile profiles of :func:`jit` (module docstring).
PROFILES = ("throughput", "latency")


def _accepted(options: dict) -> bool:
    """Whether this jaxlib compiles a scalar program with ``options`` (run at first use)."""
    try:
        jax.jit(lambda x: x + 1.0, compiler_options=options).lower(1.0).compile()
    except Exception:  # an unknown option (INVALID_ARGUMENT) or no compiler_options argument
        return False
    return True


@functools.cache
def compiler_options(profile: str = "throughput") -> dict:
    """The options this jaxlib accepts for ``profile``: :data:`FUSION_OPTIONS` (or {}),
    plus :data:`LATENCY_OPTIONS` for "latency" where accepted (module docstring)."""
    if profile not in PROFILES:
        raise ValueError(f"compiler_options: profile = {profile!r} is not one of {PROFILES}")
    if os.environ.get("JAXWHEEL_XLA_DEFAULTS") == "1":
        return {}
    options = dict(FUSION_OPTIONS) if _accepted(FUSION_OPTIONS) else {}
    if profile == "latency" and _accepted({**options, **LATENCY_OPTIONS}):
        options.update(LATENCY_OPTIONS)
    return options


class _LazyJit:
    """``jax.jit(fun, compiler_options=compiler_options(profile), **kwargs)``, built at
    first use (the probe compiles, so it must not run at import). Attributes (``lower``,
    ``_cache_size``, ...) are the jitted function's; ``profile`` is the compile profile."""

    def __init__(self, fun, kwargs, profile="throughput"):
        if profile not in PROFILES:
            raise ValueError(f"jit: profile = {profile!r} is not one of {PROFILES}")
        self._fun, self._kwargs, self._jitted, self._plain = fun, kwargs, None, None
        self.profile = profile
        functools.update_wrapper(self, fun)

    def _get(self):
        if self._jitted is None:
            self._jitted = jax.jit(self._fun, compiler_options=compiler_options(self.profile), **self._kwargs)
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


def jit(fun=None, *, profile: str = "throughput", **kwargs):
    """``jax.jit`` with :func:`compiler_options` of ``profile`` ("throughput", the default,
    or "latency": module docstring); usable as ``@jit`` or ``@jit(static_argnames=...)``."""
    if fun is None:
        return lambda f: _LazyJit(f, kwargs, profile)
    return _LazyJit(fun, kwargs, profile)


#: ``runner(fn, args, static, static_key)``: computes ``fn(*args, **static)`` for a
#: jitted ``fn``. The searches, the stress profile and the paper study take one as
#: ``runner=`` (as diffrax takes ``adjoint=``), so that a process owner can decide how a
#: program is compiled or loaded (the CLI keeps compiled executables between runs);
#: every runner must return what :func:`direct_call` returns. ``static_key`` is a text
#: that identifies ``static`` across processes (None: it cannot be keyed).
Runner = Callable[[Callable[..., Any], tuple, dict, "str | None"], Any]


def direct_call(
    fn: Callable[..., Any], args: tuple, static: dict | None = None, static_key: str | None = None
):
    """The default :data:`Runner`: ``fn(*args, **static)``, compiled by ``jax.jit`` as usual."""
    del static_key  # a plain call needs no name across processes
    return fn(*args, **(static or {}))
