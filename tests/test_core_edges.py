"""Values and gradients stay finite at the model's edges (slip ends, θ_m crossing θ_t, the
rear arc appearing) and in a batch with an infeasible lane."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxwheel as jw

SLIPS = np.array([0.0, 0.2, 0.5, 1.0])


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
