"""Composition with JAX transformations, dtype, edge cases, batches with bad lanes."""

from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxwheel as jw
from jaxwheel import _batched

SLIPS = np.array([0.0, 0.2, 0.5, 1.0])


def _dp(soil, wheel, load, s):
    return jw.performance(soil, wheel, load, s).DP


def test_eager_jit_vmap_sweep_agree(soil, flexible_wheel, load):
    sweep = jw.sweep(soil, flexible_wheel, load, SLIPS)
    jitted = jax.jit(_dp)
    vmapped = jax.vmap(lambda s: _dp(soil, flexible_wheel, load, s))(jnp.asarray(SLIPS))
    for i, s in enumerate(SLIPS):
        assert float(jitted(soil, flexible_wheel, load, s)) == pytest.approx(float(sweep.DP[i]), rel=1e-12)
    np.testing.assert_allclose(np.asarray(vmapped), np.asarray(sweep.DP), rtol=1e-12)
    eager = float(jw.performance(soil, flexible_wheel, load, 0.5).DP)  # no user-level transform
    assert eager == pytest.approx(float(sweep.DP[2]), rel=1e-12)


def test_grad_of_jit_equals_jit_of_grad_and_vmap_of_grad(soil, flexible_wheel, load):
    f = lambda kphi, s: _dp(soil.replace(k_phi=kphi), flexible_wheel, load, s)  # noqa: E731
    g1 = jax.grad(jax.jit(f))(8.14e5, 0.4)
    g2 = jax.jit(jax.grad(f))(8.14e5, 0.4)
    assert float(g1) == pytest.approx(float(g2), rel=1e-12)
    gv = jax.vmap(jax.grad(f), in_axes=(None, 0))(8.14e5, jnp.asarray(SLIPS))
    loop = [float(jax.jit(jax.grad(f))(8.14e5, s)) for s in SLIPS]
    np.testing.assert_allclose(np.asarray(gv), loop, rtol=1e-12)


def test_repeated_sweep_does_not_recompile(soil, flexible_wheel, load):
    jw.sweep(soil, flexible_wheel, load, SLIPS)
    before = _batched._sweep_core._cache_size()
    other = soil.replace(c=900.0, k_phi=7.0e5)
    jw.sweep(other, flexible_wheel.replace(P_w=6000.0), jw.Load(40.0), SLIPS + 0.01 * (SLIPS < 1))
    assert _batched._sweep_core._cache_size() == before


def test_float32_follows_input_and_is_close_to_float64(soil, flexible_wheel, load):
    f32 = lambda obj: jax.tree_util.tree_map(lambda x: np.float32(x), obj)  # noqa: E731
    p32 = jw.sweep(f32(soil), f32(flexible_wheel), f32(load), SLIPS.astype(np.float32))
    p64 = jw.sweep(soil, flexible_wheel, load, SLIPS)
    assert p32.DP.dtype == jnp.float32 and p32.z.dtype == jnp.float32
    assert p64.DP.dtype == jnp.float64
    for key in ("z", "DP", "T", "Fz"):
        a, b = np.asarray(getattr(p32, key), np.float64), np.asarray(getattr(p64, key))
        np.testing.assert_allclose(a, b, rtol=1e-4, atol=1e-4 * np.max(np.abs(b)), err_msg=key)
    eta32, eta64 = np.asarray(p32.eta[:-1], np.float64), np.asarray(p64.eta[:-1])
    np.testing.assert_allclose(eta32, eta64, rtol=1e-4, atol=1e-5)


@jax.jit(static_argnames=("options",))
def _grads_over_slips(soil, wheel, load, slips, options):
    """Gradients of z + DP + T + η w.r.t. every field, vmapped over three slips (one compile
    shared by the edge tests)."""

    def f(soil, wheel, load, s):
        p = jw.performance(soil, wheel, load, s, options)
        eta = jnp.where(jnp.isnan(p.eta), 0.0, p.eta)
        return p.z + p.DP + p.T + eta

    return jax.vmap(jax.grad(f, argnums=(0, 1, 2)), in_axes=(None, None, None, 0))(soil, wheel, load, slips)


def _all_finite(tree):
    return all(bool(np.all(np.isfinite(np.asarray(x)))) for x in jax.tree_util.tree_leaves(tree))


@pytest.mark.parametrize("braking", ["paper", "kinematic"])
@pytest.mark.parametrize("kind", ["flexible", "rigid"])
def test_values_and_gradients_finite_at_slip_ends(soil, load, braking, kind):
    wheel = jw.paper_wheel(5000.0) if kind == "flexible" else jw.Wheel.rigid_wheel(0.2, 0.1)
    opts = jw.ModelOptions(braking=braking)
    ends = jnp.asarray([0.0, 1.0, -1.0])
    p = jw.performance(soil, wheel, load, ends, opts)
    for key in ("z", "DP", "T", "H", "R", "Fz"):
        assert np.all(np.isfinite(np.asarray(getattr(p, key)))), key
    np.testing.assert_array_equal(np.isnan(np.asarray(p.eta)), [False, False, True])
    if (kind, braking) in (("flexible", "paper"), ("rigid", "kinematic")):
        # gradients: two of the four combinations (each is a separate compilation)
        grads = _grads_over_slips(soil, wheel, load, ends, opts)
        assert _all_finite(grads if kind == "flexible" else grads[0])


def _bisect(fn, lo, hi, steps=60):
    flo = fn(lo)
    for _ in range(steps):
        mid = 0.5 * (lo + hi)
        if (fn(mid) > 0) == (flo > 0):
            lo, flo = mid, fn(mid)
        else:
            hi = mid
    return 0.5 * (lo + hi)


def test_finite_where_theta_m_crosses_theta_t(soil, load):
    wheel = jw.paper_wheel(5000.0)

    def gap(a0):
        p = jw.performance(soil.replace(a_0=a0, a_1=0.0), wheel, load, 0.0)
        return float(p.theta_m - p.static.theta_t)

    assert gap(0.3) < 0 < gap(0.99)
    a0 = _bisect(gap, 0.3, 0.99)
    s = soil.replace(a_0=a0, a_1=0.0)
    assert abs(gap(a0)) < 1e-9
    assert _all_finite(_grads_over_slips(s, wheel, load, jnp.asarray([0.0, 0.5, 1.0]), jw.ModelOptions()))


def test_finite_where_rear_arc_appears(soil, load):
    wheel = jw.paper_wheel(5000.0)

    def gap(lam):
        p = jw.performance(soil.replace(lam=lam), wheel, load, 0.3)
        return float(-p.theta_r - p.static.theta_t)  # > 0: rear arc exists

    assert gap(0.1) < 0 < gap(0.95)
    lam = _bisect(gap, 0.1, 0.95)
    assert abs(gap(lam)) < 1e-9
    slips = jnp.asarray([0.3, 0.3, 0.3])
    assert _all_finite(_grads_over_slips(soil.replace(lam=lam), wheel, load, slips, jw.ModelOptions()))


def test_batch_with_infeasible_lane(soil, load):
    pressures = np.array([1250.0, 5000.0, 10000.0])
    batch = jw.sweep(soil, jw.paper_wheel(pressures), load, SLIPS)
    assert batch.DP.shape == (3, len(SLIPS))
    v = batch.validity
    assert not np.any(np.asarray(v.static_equilibrium[0])) and np.all(np.asarray(v.static_equilibrium[1:]))
    assert np.all(np.isnan(np.asarray(batch.DP[0])))
    for i in (1, 2):
        single = jw.sweep(soil, jw.paper_wheel(float(pressures[i])), load, SLIPS)
        np.testing.assert_allclose(np.asarray(batch.DP[i]), np.asarray(single.DP), rtol=1e-12)
        np.testing.assert_allclose(np.asarray(batch.T[i]), np.asarray(single.T), rtol=1e-12)

    # a gradient of a masked batch objective stays finite in every lane
    def objective(P):
        out = jw.sweep(soil, jw.paper_wheel(P), load, SLIPS)
        return jnp.sum(jnp.where(out.valid, out.DP, 0.0))

    assert np.all(np.isfinite(np.asarray(jax.grad(objective)(jnp.asarray(pressures)))))


def test_soils_and_loads_broadcast(soil, flexible_wheel):
    soils = soil.replace(k_phi=np.array([6e5, 8.14e5]))
    loads = jw.Load(W=np.array([[30.0], [45.0], [60.0]]))
    out = jw.sweep(soils, flexible_wheel, loads, SLIPS)
    assert out.z.shape == (3, 2, len(SLIPS))
    single = jw.sweep(soil.replace(k_phi=6e5), flexible_wheel, jw.Load(45.0), SLIPS)
    np.testing.assert_allclose(np.asarray(out.z[1, 0]), np.asarray(single.z), rtol=1e-12)
    # sinkage rises with load, and drops with a stiffer soil
    assert np.all(np.diff(np.asarray(out.z), axis=0) > 0)
    assert np.all(np.asarray(out.z[:, 1]) < np.asarray(out.z[:, 0]))


def test_chunked_sweep_equals_unchunked(soil, flexible_wheel, load):
    a = jw.sweep(soil, flexible_wheel, load, SLIPS)
    b = jw.sweep(soil, flexible_wheel, load, SLIPS, chunk_size=3)
    np.testing.assert_allclose(np.asarray(a.DP), np.asarray(b.DP), rtol=1e-14)


def test_result_is_a_pytree_with_flags(soil, flexible_wheel, load):
    p = jw.performance(soil, flexible_wheel, load, 0.3)
    names = {f.name for f in dataclasses.fields(p)}
    assert {"z", "z_flat", "DP", "T", "eta", "validity", "sections", "static"} <= names
    assert float(p.z_flat) == pytest.approx(float(p.z - p.static.delta_t))
    sec = p.sections
    assert float(sec.Fz) == pytest.approx(float(p.Fz), rel=1e-14)
    assert float(p.DP) == pytest.approx(float(sec.H - sec.R_c - p.R_w), rel=1e-12)
    assert p.validity.reasons() == []
