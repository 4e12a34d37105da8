"""jaxwheel._numerics.trig: the polynomial sin/cos/tan against NumPy's libm, and the per-program
choice between them and XLA's (ModelOptions.trig)."""

from __future__ import annotations

import collections

import jax
import jax.extend
import jax.numpy as jnp
import numpy as np
import pytest

import jaxwheel as jw
from jaxwheel._batched import _resolve_trig
from jaxwheel._numerics import trig as _trig
from jaxwheel._params.options import POLYNOMIAL_TRIG_POINTS

_sin = jax.jit(_trig.poly_sin)
_cos = jax.jit(_trig.poly_cos)
_tan = jax.jit(_trig.poly_tan)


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
    d_sin = jax.vmap(jax.grad(_trig.poly_sin))(x)
    d_cos = jax.vmap(jax.grad(_trig.poly_cos))(x)
    dd_sin = jax.vmap(jax.grad(jax.grad(_trig.poly_sin)))(x)
    np.testing.assert_allclose(d_sin, np.cos(x), rtol=0, atol=4e-16)
    np.testing.assert_allclose(d_cos, -np.sin(x), rtol=0, atol=4e-16)
    np.testing.assert_allclose(dd_sin, -np.sin(x), rtol=0, atol=4e-16)
    # forward mode too (the JVP rule, not the polynomial's derivative)
    _, t = jax.jvp(_trig.poly_cos, (x,), (jnp.ones_like(x),))
    np.testing.assert_allclose(t, -np.sin(x), rtol=0, atol=4e-16)


# --- the per-program choice (ModelOptions.trig) ------------------------------------------


def _primitive_counts(closed_jaxpr) -> collections.Counter:
    """Primitive names in a jaxpr and every jaxpr nested in its equations' parameters."""
    counts: collections.Counter = collections.Counter()

    def walk(jaxpr):
        for eqn in jaxpr.eqns:
            counts[eqn.primitive.name] += 1
            for value in eqn.params.values():
                for sub in value if isinstance(value, (tuple, list)) else (value,):
                    if isinstance(sub, jax.extend.core.ClosedJaxpr):
                        walk(sub.jaxpr)
                    elif isinstance(sub, jax.extend.core.Jaxpr):
                        walk(sub)

    walk(closed_jaxpr.jaxpr)
    return counts


def test_functions_name_the_kernels_of_each_kind():
    # No trace-time state: the kind maps to its functions, and a trace holds what it calls.
    assert _trig.functions("xla") is _trig.XLA and _trig.functions("auto") is _trig.XLA
    assert _trig.functions("polynomial") is _trig.POLYNOMIAL
    xla = _primitive_counts(jax.make_jaxpr(_trig.XLA.sin)(1.0))
    poly = _primitive_counts(jax.make_jaxpr(_trig.POLYNOMIAL.sin)(1.0))
    assert xla["sin"] == 1 and xla["custom_jvp_call"] == 0
    assert poly["sin"] == 0 and poly["custom_jvp_call"] == 1
    with pytest.raises(ValueError, match="trig kind = 'fast'"):
        _trig.functions("fast")
    with pytest.raises(ValueError, match="ModelOptions.trig = 'fast'"):
        jw.ModelOptions(trig="fast")


@pytest.mark.parametrize("lateral", ["none", "ishigami"])
def test_solves_and_their_gradients_trace_the_kind_their_options_name(lateral):
    """The static and dynamic solves (the 3-D model with bulldozing too), forward and
    backward: the custom VJPs' backward passes trace with the solve's own options, so a
    polynomial program holds no XLA sin, cos or tan, and "auto" in a per-lane call is XLA's."""
    soil, wheels, load = jw.paper_case()
    counts = {}
    for kind in ("xla", "polynomial", "auto"):
        o = jw.ModelOptions(trig=kind, lateral=lateral, bulldozing=lateral != "none")

        def dp(p_w, o=o):
            w = wheels[2].replace(P_w=p_w)
            st = jw.solve_static(soil, w, load, o)
            return jw.solve_dynamic(soil, w, load, st, 0.3, o, slip_angle=0.1).DP

        counts[kind] = _primitive_counts(jax.make_jaxpr(jax.grad(dp))(5000.0))
    for kind in ("xla", "auto"):
        assert counts[kind]["sin"] > 50 and counts[kind]["custom_jvp_call"] == 0
    assert sum(counts["polynomial"][p] for p in ("sin", "cos", "tan")) == 0
    assert counts["polynomial"]["custom_jvp_call"] > 50


def test_auto_picks_by_batch_size():
    auto = jw.ModelOptions()
    n = POLYNOMIAL_TRIG_POINTS
    assert _resolve_trig(auto, n - 1).trig == "xla"
    assert _resolve_trig(auto, n).trig == "polynomial"
    for kind in ("xla", "polynomial"):  # an explicit choice is kept at any size
        assert _resolve_trig(jw.ModelOptions(trig=kind), 1).trig == kind
        assert _resolve_trig(jw.ModelOptions(trig=kind), 10 * n).trig == kind
    # trig changes no value, so the records of a run keep the keys they had
    assert "trig" not in auto.as_dict()


def test_kinds_agree_on_the_model():
    """The same sweep traced with each kind: flexible and rigid wheels, driving and
    braking (both readings' shared code path), bottomed-out lanes included."""
    soil, _, load = jw.paper_case()
    wheel = jw.paper_wheel(np.array([3000.0, 5000.0, 30000.0]))
    slips = np.array([-0.8, -0.3, -0.05, 0.0, 0.1, 0.3, 0.6, 0.9])
    out = {k: jw.sweep(soil, wheel, load, slips, jw.ModelOptions(trig=k)) for k in ("xla", "polynomial")}
    a, b = out["xla"], out["polynomial"]
    assert np.array_equal(np.asarray(a.valid), np.asarray(b.valid)) and np.asarray(a.valid).sum() >= 12
    for name in ("z", "DP", "T", "eta", "Fz"):
        x, y = np.asarray(getattr(a, name)), np.asarray(getattr(b, name))
        assert np.array_equal(np.isnan(x), np.isnan(y)), name
        ok = ~np.isnan(x)
        scale = np.maximum(np.abs(x[ok]), 1e-3 * float(load.W))
        assert np.max(np.abs(x[ok] - y[ok]) / scale) <= 1e-12, name


def test_polynomial_kind_gradients_match_xla_and_differences():
    """End to end through both implicit solves: the gradient of Σ (η + DP/W) over driving
    and braking slips with respect to P_w, k_φ and n, traced with the polynomials, equals
    the one traced with XLA's sin/cos (their custom_jvp derivatives are exact) and central
    differences of the polynomial program's own values."""
    soil, wheels, load = jw.paper_case()
    slips = jnp.asarray([-0.3, 0.2, 0.6])

    def total(p, options):
        w, so = wheels[2].replace(P_w=p[0]), soil.replace(k_phi=p[1], n=p[2])
        st = jw.solve_static(so, w, load, options)
        out = jax.vmap(lambda s: jw.solve_dynamic(so, w, load, st, s, options))(slips)
        return jnp.nansum(out.eta) + jnp.sum(out.DP) / load.W

    p0 = jnp.asarray([5000.0, float(soil.k_phi), float(soil.n)])

    def program(kind):
        return jax.jit(jax.value_and_grad(lambda p: total(p, jw.ModelOptions(trig=kind))))

    programs = {k: program(k) for k in ("xla", "polynomial")}
    (v_x, g_x), (v_p, g_p) = programs["xla"](p0), programs["polynomial"](p0)
    assert np.all(np.isfinite(np.asarray(g_p))) and np.all(np.asarray(g_p) != 0.0)
    assert float(v_p) == pytest.approx(float(v_x), rel=1e-12)
    np.testing.assert_allclose(np.asarray(g_p), np.asarray(g_x), rtol=1e-9)
    for i in range(3):
        h = 1e-5 * float(p0[i])
        e = jnp.zeros(3).at[i].set(h)
        fd = (float(programs["polynomial"](p0 + e)[0]) - float(programs["polynomial"](p0 - e)[0])) / (2 * h)
        assert float(g_p[i]) == pytest.approx(fd, rel=1e-6), i
