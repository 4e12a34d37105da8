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
