"""jaxwheel.jit: the library's compile options, top level and nested, same values."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

import jaxwheel as jw
from jaxwheel import _compile


def _integrand_sum(x):
    # the pattern the option is for: transcendental chains summed along the last axis
    return jnp.sum(jnp.exp(-x) * jnp.sin(x) ** 2, axis=-1)


def test_options_are_probed_and_can_be_turned_off(monkeypatch):
    opts = jw.compiler_options()
    assert opts in ({}, _compile.FUSION_OPTIONS)  # {} only for a jaxlib without the option
    _compile.compiler_options.cache_clear()
    monkeypatch.setenv("JAXWHEEL_XLA_DEFAULTS", "1")
    try:
        assert _compile.compiler_options() == {}
    finally:
        monkeypatch.delenv("JAXWHEEL_XLA_DEFAULTS")
        _compile.compiler_options.cache_clear()
    assert _compile.compiler_options() == opts


def test_top_level_and_nested_calls_agree_with_jax_jit():
    x = jnp.linspace(0.0, 3.0, 4 * 33).reshape(4, 33)
    fast = jw.jit(_integrand_sum)
    plain = jax.jit(_integrand_sum)(x)
    np.testing.assert_allclose(fast(x), plain, rtol=1e-14)
    # inside another jit, under vmap and under grad JAX refuses compiler_options on the
    # inner jit: jaxwheel.jit falls back to the outer program's options
    np.testing.assert_allclose(jax.jit(lambda y: fast(y) * 2.0)(x), 2.0 * plain, rtol=1e-14)
    np.testing.assert_allclose(jax.vmap(fast)(x), plain, rtol=1e-14)
    g = jax.grad(lambda y: jnp.sum(fast(y)))(x)
    np.testing.assert_allclose(g, jax.grad(lambda y: jnp.sum(_integrand_sum(y)))(x), rtol=1e-13)


def test_decorator_forms_keep_static_arguments():
    @jw.jit(static_argnames=("power",))
    def f(x, power):
        return x**power

    assert float(f(jnp.asarray(2.0), power=3)) == 8.0
    assert f.__name__ == "f"


def test_latency_profile_adds_its_options_and_keeps_the_values():
    throughput = _compile.compiler_options("throughput")
    latency = _compile.compiler_options("latency")
    assert latency in (throughput, {**throughput, **_compile.LATENCY_OPTIONS})  # the first: an older jaxlib
    x = jnp.linspace(0.0, 3.0, 4 * 33).reshape(4, 33)
    fast = jw.jit(_integrand_sum, profile="latency")
    assert fast.profile == "latency" and jw.jit(_integrand_sum).profile == "throughput"
    np.testing.assert_allclose(fast(x), jax.jit(_integrand_sum)(x), rtol=1e-14)
    # an unknown profile names the parameter, its value and the valid ones
    for call in (lambda: jw.jit(_integrand_sum, profile="fast"), lambda: _compile.compiler_options("fast")):
        try:
            call()
        except ValueError as e:
            assert "profile = 'fast'" in str(e) and "latency" in str(e)
        else:
            raise AssertionError("an unknown profile was accepted")


def test_cached_programs_compile_with_their_functions_profile(monkeypatch):
    from jaxwheel.cli._runtime import program_store as _program_store

    seen = []
    real_jit = _compile.jit

    def recording_jit(fun=None, **kwargs):
        seen.append(kwargs.get("profile"))
        return real_jit(fun, **kwargs)

    monkeypatch.setattr(_compile, "jit", recording_jit)
    fn = jw.jit(_integrand_sum, profile="latency")
    compiled = _program_store._fresh_compile("0" * 64, fn, (jnp.ones((2, 3)),), {})
    assert seen == ["latency"]
    np.testing.assert_allclose(compiled(jnp.ones((2, 3))), _integrand_sum(jnp.ones((2, 3))), rtol=1e-14)
