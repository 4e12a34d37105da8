"""jaxwheel._trig: the polynomial sin/cos/tan of the integrands, against NumPy's libm."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxwheel import _trig

_sin = jax.jit(_trig.sin)
_cos = jax.jit(_trig.cos)
_tan = jax.jit(_trig.tan)


def _grid(dtype):
    rng = np.random.default_rng(1)
    # the model's angles (|θ| ≤ 2π), the quadrant boundaries ±kπ/4 and their neighbours,
    # tiny half-angles (full relative precision needed), and a few large arguments
    wide = rng.uniform(-2 * np.pi, 2 * np.pi, 20_000)
    edges = np.concatenate([np.arange(-8, 9) * np.pi / 4 + d for d in (-1e-9, 0.0, 1e-9)])
    tiny = np.concatenate([10.0 ** rng.uniform(-30, -1, 2000), -(10.0 ** rng.uniform(-30, -1, 2000))])
    large = rng.uniform(-1e4, 1e4, 2000)
    return np.concatenate([wide, edges, tiny, large]).astype(dtype)


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_sin_cos_match_libm(dtype):
    x = _grid(dtype)
    x64 = x.astype(np.float64)  # the exact value of each float32 input
    eps = np.finfo(dtype).eps
    for f, ref in ((_sin, np.sin), (_cos, np.cos)):
        y = f(jnp.asarray(x))
        assert y.dtype == dtype  # dtype follows the input
        err = np.abs(np.asarray(y, np.float64) - ref(x64))
        # absolute: within about an ulp of 1 everywhere
        assert err.max() <= 2.0 * eps, (f, err.max() / eps)
    # relative: full precision where no reduction happens (|x| < π/4), e.g. small h
    small = (np.abs(x64) < np.pi / 4) & (x64 != 0.0)
    rel = np.abs(np.asarray(_sin(jnp.asarray(x[small])), np.float64) / np.sin(x64[small]) - 1.0)
    assert rel.max() <= 2.0 * eps, rel.max() / eps
    assert small.sum() > 4000  # the relative check did run on the tiny arguments


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_tan_matches_libm(dtype):
    x = np.random.default_rng(2).uniform(-1.5, 1.5, 20_000).astype(dtype)
    x64 = x.astype(np.float64)
    rel = np.abs(np.asarray(_tan(jnp.asarray(x)), np.float64) / np.tan(x64) - 1.0)
    assert rel.max() <= 8.0 * np.finfo(dtype).eps


def test_non_finite_inputs_give_nan():
    y = _sin(jnp.array([np.nan, np.inf, -np.inf]))
    assert np.isnan(np.asarray(y)).all()


def test_derivatives_are_exact_to_second_order():
    x = jnp.linspace(-6.0, 6.0, 101)
    d_sin = jax.vmap(jax.grad(_trig.sin))(x)
    d_cos = jax.vmap(jax.grad(_trig.cos))(x)
    dd_sin = jax.vmap(jax.grad(jax.grad(_trig.sin)))(x)
    np.testing.assert_allclose(d_sin, np.cos(x), rtol=0, atol=4e-16)
    np.testing.assert_allclose(d_cos, -np.sin(x), rtol=0, atol=4e-16)
    np.testing.assert_allclose(dd_sin, -np.sin(x), rtol=0, atol=4e-16)
    # forward mode too (the JVP rule, not the polynomial's derivative)
    _, t = jax.jvp(_trig.cos, (x,), (jnp.ones_like(x),))
    np.testing.assert_allclose(t, -np.sin(x), rtol=0, atol=4e-16)
