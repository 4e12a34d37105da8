"""Grousers: shear at the tip circle r_s = r + h_g (Ding et al. 2011; docs/model.md, "Grousers").

The reference below integrates the seed model's stress field with plain math and
scipy.integrate.quad, shear displacement on the arcs taken at r_s, without calling the
library's stress functions.
"""

from __future__ import annotations

import functools
import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from scipy import integrate

import jaxwheel as jw

SOIL, WHEELS, LOAD = jw.paper_case()
FLEX = WHEELS[2]  # P_w = 5000 Pa
H_G = 0.005
GROUSERED = {
    "flexible": FLEX.replace(grouser_height=H_G, grouser_count=16),
    "rigid": jw.Wheel.rigid_wheel(FLEX.D, FLEX.b, grouser_height=H_G, grouser_count=16),
}
OPTS_3D = jw.ModelOptions(lateral="ishigami", bulldozing=True, slip_sinkage=True, braking="kinematic")
SOIL3 = SOIL.replace(n_1=0.3, gamma=1.33e3 * 9.81)
KEYS = ("z", "DP", "T", "Fy", "Mz")


def _reference(z, soil, wheel, static, s):
    """Fz, H, R_c, T of the seed model's field with j on the arcs at r_s = r + h_g."""
    r, b = float(wheel.D) / 2, float(wheel.b)
    r_s = r + float(wheel.grouser_height)
    names = ("c", "phi", "k_c", "k_phi", "n", "k", "lam")
    c, phi, kc, kphi, n, k, lam = (float(getattr(soil, f)) for f in names)
    a0, a1 = float(soil.a_0), float(soil.a_1)
    dt, tt, lt = float(static.delta_t), float(static.theta_t), float(static.l_t)
    tf, tr = math.acos(1 - z / r), -math.acos(1 - lam * z / r)
    tm = (a0 + a1 * s) * tf
    sm = r**n * (kc / b + kphi)
    sig_t = (kc / min(lt, b) + kphi) * (z - dt) ** n if lt > 0 else 0.0
    tm_c, t_rear = min(max(tm, tt), tf), min(tr, -tt)

    def sigma(t):
        if -tt <= t < tt:
            return sig_t
        if t >= tm_c:
            return sm * max(math.cos(t) - math.cos(tf), 0.0) ** n
        eq = tf - (t - tr) * (tf - tm) / (tm - tr)
        return sm * max(math.cos(eq) - math.cos(tf), 0.0) ** n

    def j(t):
        if -tt <= t < tt:
            return j(tt) + s * (r * math.sin(tt) - (r - dt) * math.tan(t))
        return r_s * (tf - t - (1 - s) * (math.sin(tf) - math.sin(t)))

    def tau(t):
        jt = j(t)
        return (c + sigma(t) * math.tan(phi)) * math.copysign(1 - math.exp(-abs(jt) / k), jt)

    def q(f, lo, hi):
        return integrate.quad(f, lo, hi, epsabs=1e-12, epsrel=1e-11, limit=400)[0] if hi > lo else 0.0

    arcs, front = [(t_rear, -tt), (tt, tm_c), (tm_c, tf)], [(tt, tm_c), (tm_c, tf)]
    Fz = sum(r * b * q(lambda t: tau(t) * math.sin(t) + sigma(t) * math.cos(t), *p) for p in arcs)
    flat_tau = q(lambda t: tau(t) / math.cos(t) ** 2, -tt, tt)
    H = sum(r * b * q(lambda t: tau(t) * math.cos(t), *p) for p in arcs) + (r - dt) * b * flat_tau
    H -= r * b * q(lambda t: sigma(t) * math.sin(t), *arcs[0])
    T = sum(r * r * b * q(tau, *p) for p in arcs) + (r - dt) ** 2 * b * flat_tau
    R_c = sum(r * b * q(lambda t: sigma(t) * math.sin(t), *p) for p in front)
    return dict(Fz=Fz + sig_t * b * lt, H=H, R_c=R_c, T=T)


@jax.jit
def _sections(z_flat, soil, wheel, static, s):
    g = jw.contact_geometry(z_flat, soil, wheel, static, s)
    sec = jw.section_forces(g, soil, wheel, jw.ModelOptions(quad_order=64))
    return dict(Fz=sec.Fz, H=sec.H, R_c=sec.R_c, T=sec.T)


@pytest.mark.parametrize("case", list(GROUSERED))
@pytest.mark.parametrize("s", [0.3, 0.8])
def test_forces_match_adaptive_quadrature(case, s):
    wheel = GROUSERED[case]
    st = jw.solve_static(SOIL, wheel, LOAD)
    z_flat = 0.006
    got = _sections(z_flat, SOIL, wheel, st, s)
    ref = _reference(float(st.delta_t) + z_flat, SOIL, wheel, st, s)
    for key, want in ref.items():
        assert abs(float(got[key]) - want) <= 1e-8 * max(1.0, abs(want)), (key, float(got[key]), want)


def test_shear_radius_and_off_is_the_seed_model():
    assert float(jw.shear_radius(GROUSERED["flexible"])) == pytest.approx(0.1 + H_G, abs=1e-15)
    assert jw.shear_radius(FLEX) is FLEX.r or float(jw.shear_radius(FLEX)) == float(FLEX.r)
    slips = np.array([-0.5, 0.0, 0.3, 0.9])
    off = FLEX.replace(grouser_height=0.0, grouser_count=0)
    for opts, kw in ((jw.DEFAULT_OPTIONS, {}), (OPTS_3D, dict(slip_angle=0.4))):
        soil = SOIL3 if kw else SOIL
        a, b = jw.sweep(soil, FLEX, LOAD, slips, opts, **kw), jw.sweep(soil, off, LOAD, slips, opts, **kw)
        for key in KEYS:
            np.testing.assert_allclose(getattr(b, key), getattr(a, key), rtol=1e-12, atol=1e-12)
    # Continuity: a vanishing grouser height gives the smooth wheel.
    tiny = jw.sweep(SOIL, FLEX.replace(grouser_height=1e-13, grouser_count=8), LOAD, slips)
    base = jw.sweep(SOIL, FLEX, LOAD, slips)
    for key in ("z", "DP", "T"):
        np.testing.assert_allclose(getattr(tiny, key), getattr(base, key), rtol=1e-9)


def test_count_is_structural_and_taller_grousers_pull_more():
    # Four lanes (0.6 twice), as in test_shear_radius_and_off_is_the_seed_model: the same
    # compiled sweeps for the smooth wheel and for 8 grousers.
    slips = np.array([0.1, 0.3, 0.6, 0.6])
    a = jw.sweep(SOIL, FLEX.replace(grouser_height=H_G, grouser_count=8), LOAD, slips)
    b = jw.sweep(SOIL, FLEX.replace(grouser_height=H_G, grouser_count=32), LOAD, slips)
    np.testing.assert_array_equal(a.DP, b.DP)  # N > 0 only switches the model on
    taller = (FLEX.replace(grouser_height=h, grouser_count=8) for h in (0.002, 0.01))
    dps = [jw.sweep(SOIL, w, LOAD, slips).DP for w in taller]
    base = jw.sweep(SOIL, FLEX, LOAD, slips).DP
    assert np.all(base < dps[0]) and np.all(dps[0] < dps[1])  # j grows with r_s at fixed s
    assert np.all(np.asarray(a.valid))


@functools.cache
def _outputs(opts):
    @jax.jit
    def f(soil, wheel):
        kw = dict(slip_angle=0.4) if opts.lateral != "none" else {}
        p = jw.performance(soil, wheel, LOAD, 0.3, opts, **kw)
        return jnp.stack([getattr(p, k) for k in KEYS])

    return f


@pytest.mark.parametrize("case", list(GROUSERED))
@pytest.mark.parametrize("three_d", [False, True])
def test_gradients_match_finite_differences(case, three_d):
    wheel, opts = GROUSERED[case], (OPTS_3D if three_d else jw.DEFAULT_OPTIONS)
    soil = SOIL3 if three_d else SOIL
    f = _outputs(opts)
    # jacrev of the jitted f (a forward and a backward program, f's trace reused) compiles
    # in about half the time of jax.jit(jax.jacrev(f)), one program traced anew.
    g_soil, g_wheel = jax.jacrev(f, argnums=(0, 1))(soil, wheel)
    names = ["grouser_height", "D", "b"] + ([] if wheel.rigid else ["P_w"])
    for name in names:
        x = float(getattr(wheel, name))
        dx = 1e-6 * x
        up = np.asarray(f(soil, wheel.replace(**{name: x + dx})))
        dn = np.asarray(f(soil, wheel.replace(**{name: x - dx})))
        fd = (up - dn) / (2 * dx)
        got = np.asarray(getattr(g_wheel, name))
        assert np.all(np.isfinite(got)), name
        np.testing.assert_allclose(got, fd, rtol=2e-5, atol=1e-6 * max(np.abs(fd).max(), 1e-12), err_msg=name)
    for name in ("c", "phi", "k"):
        x = float(getattr(soil, name))
        dx = 1e-6 * x
        up = np.asarray(f(soil.replace(**{name: x + dx}), wheel))
        fd = (up - np.asarray(f(soil.replace(**{name: x - dx}), wheel))) / (2 * dx)
        got = np.asarray(getattr(g_soil, name))
        np.testing.assert_allclose(got, fd, rtol=2e-5, atol=1e-6 * max(np.abs(fd).max(), 1e-12), err_msg=name)


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        (dict(grouser_count=16, grouser_height=0.0), r"grouser_height = 0\.0 m is outside .*\(0, r\)"),
        (dict(grouser_count=16, grouser_height=-0.01), r"grouser_height = -0\.01 m is outside .*\(0, r\)"),
        (dict(grouser_count=16, grouser_height=0.1), r"grouser_height = 0\.1 m .*\(0, r\) = \(0, 0\.1\) m"),
        (dict(grouser_count=16, grouser_height=math.inf), r"grouser_height = inf m"),
        (dict(grouser_height=0.005), r"grouser_height = 0\.005 m needs grouser_count > 0"),
        (dict(grouser_count=-1, grouser_height=0.005), r"grouser_count = -1 must be an int >= 0"),
        (dict(grouser_count=16.0, grouser_height=0.005), r"grouser_count = 16\.0 must be an int >= 0"),
    ],
)
def test_bad_grouser_input_raises(kw, match):
    with pytest.raises(ValueError, match=match):
        FLEX.replace(**kw)


def test_traced_grouser_height_is_flagged():
    wheel = GROUSERED["rigid"]
    st = jw.solve_static(SOIL, wheel, LOAD)

    @jax.jit
    def flag(h):
        return jw.solve_dynamic(SOIL, wheel.replace(grouser_height=h), LOAD, st, 0.3).validity

    assert bool(flag(0.005).params_in_range)
    assert not bool(flag(0.2).params_in_range) and not bool(flag(0.0).params_in_range)
