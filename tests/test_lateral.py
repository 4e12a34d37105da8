"""The 3-D wheel (slip angle β): lateral shear, bulldozing, slip-sinkage.

The reference integrals below are written from docs/model.md ("The 3-D wheel") with
plain math and scipy.integrate.quad, without calling the library's stress functions.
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
RIGID = jw.Wheel.rigid_wheel(FLEX.D, FLEX.b)
GAMMA = 1.33e3 * 9.81
SOIL3 = SOIL.replace(n_1=0.3, gamma=GAMMA)
OPTS = {
    lat: jw.ModelOptions(lateral=lat, bulldozing=True, slip_sinkage=True, braking="kinematic")
    for lat in ("ishigami", "isotropic")
}


# ----------------------------------------------------------------------------------
# An independent reference of the stress field and its integrals.


def _reference(z, soil, wheel, static, s, beta, lateral, braking):
    r, b = float(wheel.D) / 2, float(wheel.b)
    r_s = r + float(wheel.grouser_height)  # grousers: shear at the tip circle (0 when none)
    c, phi, kc, kphi, n, k, lam = (
        float(getattr(soil, f)) for f in ("c", "phi", "k_c", "k_phi", "n", "k", "lam")
    )
    a0, a1 = float(soil.a_0), float(soil.a_1)
    dt, tt, lt = float(static.delta_t), float(static.theta_t), float(static.l_t)
    tf = math.acos(1 - z / r)
    tr = -math.acos(1 - lam * z / r)
    tm = (a0 + a1 * s) * tf
    sm = r**n * (kc / b + kphi)
    L = min(lt, b) if lt > 0 else 1.0
    sig_t = (kc / L + kphi) * (z - dt) ** n if lt > 0 else 0.0
    tm_c = min(max(tm, tt), tf)
    t_rear = min(tr, -tt)

    def sigma(t):
        if -tt <= t < tt:
            return sig_t
        if t >= tm_c:
            return sm * max(math.cos(t) - math.cos(tf), 0.0) ** n
        eq = tf - (t - tr) * (tf - tm) / (tm - tr)
        return sm * max(math.cos(eq) - math.cos(tf), 0.0) ** n

    if braking == "kinematic" and s < 0:
        a, cx, cy = 1 + s, math.cos(beta), math.sin(beta)
    else:
        a, cx, cy = 1.0, (1 - s) * math.cos(beta), (1 - s) * math.sin(beta)

    def disp(t):
        if -tt <= t < tt:
            jx0, jy0 = disp(tt)
            d = r * math.sin(tt) - (r - dt) * math.tan(t)
            return jx0 + (a - cx) * d, jy0 + cy * d
        return r_s * (a * (tf - t) - cx * (math.sin(tf) - math.sin(t))), r_s * cy * (tf - t)

    def taus(t):
        sg = sigma(t)
        tmax = c + sg * math.tan(phi)
        jx, jy = disp(t)
        if lateral == "isotropic":
            jn = math.hypot(jx, jy)
            f = (1 - math.exp(-jn / k)) / jn if jn > 0 else 1 / k
            return sg, tmax * f * jx, tmax * f * jy
        m = lambda j: math.copysign(1 - math.exp(-abs(j) / k), j)  # noqa: E731
        return sg, tmax * m(jx), tmax * m(jy)

    def q(f, lo, hi):
        return integrate.quad(f, lo, hi, epsabs=1e-12, epsrel=1e-11, limit=400)[0] if hi > lo else 0.0

    arcs = [(t_rear, -tt), (tt, tm_c), (tm_c, tf)]
    front = arcs[1:]
    out = {}
    out["Fz"] = sum(
        r * b * q(lambda t: taus(t)[1] * math.sin(t) + taus(t)[0] * math.cos(t), *p) for p in arcs
    )
    out["Fz"] += sig_t * b * lt
    flat_x = q(lambda t: taus(t)[1] / math.cos(t) ** 2, -tt, tt)
    out["H"] = sum(r * b * q(lambda t: taus(t)[1] * math.cos(t), *p) for p in arcs) + (r - dt) * b * flat_x
    out["H"] -= r * b * q(lambda t: taus(t)[0] * math.sin(t), *arcs[0])
    out["R_c"] = sum(r * b * q(lambda t: taus(t)[0] * math.sin(t), *p) for p in front)
    out["Fy"] = sum(r * b * q(lambda t: taus(t)[2], *p) for p in arcs)
    out["Fy"] += (r - dt) * b * q(lambda t: taus(t)[2] / math.cos(t) ** 2, -tt, tt)
    out["Mz"] = sum(r * r * b * q(lambda t: taus(t)[2] * math.sin(t), *p) for p in arcs)
    out["Mz"] += (r - dt) ** 2 * b * q(lambda t: taus(t)[2] * math.tan(t) / math.cos(t) ** 2, -tt, tt)
    # eq 19 with the wheel-frame τ_x (torque="paper": the flat's shear on the lever r − δ_t;
    # the σ_t tan θ moment of the flat integrates to zero and is left out).
    out["T"] = sum(r * r * b * q(lambda t: taus(t)[1], *p) for p in arcs) + (r - dt) ** 2 * b * flat_x
    # Bulldozing (Hegedus via Ishigami), mobilised by j_y of the rim.
    xc = math.pi / 4 - phi / 2
    d1 = 1 / math.tan(xc) + math.tan(xc + phi)
    d2 = 1 / math.tan(xc) + math.tan(phi) / math.tan(xc) ** 2
    gam = float(soil.gamma)

    def bull(t):
        h = r * (math.cos(t) - math.cos(tf))
        jy = r_s * cy * (tf - t)
        return (
            d1
            * (c * h + d2 * gam * h * h / 2)
            * (r - h * math.cos(t))
            * math.copysign(1 - math.exp(-abs(jy) / k), jy)
        )

    out["F_u"] = q(bull, t_rear, tf)
    out["M_u"] = q(lambda t: bull(t) * r * math.sin(t), t_rear, tf)
    return out


@functools.cache
def _library_forces(lateral, braking, rigid, quad_order=64):
    opts = jw.ModelOptions(lateral=lateral, braking=braking, quad_order=quad_order)

    @jax.jit
    def f(z_flat, soil, wheel, static, s, beta):
        g = jw.contact_geometry(z_flat, soil, wheel, static, s)
        lat = jw.lateral_forces(g, soil, wheel, beta, opts)
        cy = jnp.where((s < 0) & (braking == "kinematic"), jnp.sin(beta), (1 - s) * jnp.sin(beta))
        F_u, M_u = jw.bulldozing_force(g, soil, wheel, cy, opts)
        sec = lat.sections
        return dict(
            Fz=sec.Fz, H=sec.H, R_c=sec.R_c, Fy=lat.Fy_shear, Mz=lat.Mz_shear, F_u=F_u, M_u=M_u, T=sec.T
        )

    return f


@pytest.mark.parametrize("lateral", ["ishigami", "isotropic"])
@pytest.mark.parametrize(
    ("rigid", "s", "beta_deg", "braking"),
    [
        (False, 0.3, 20.0, "paper"),
        (True, 0.6, 75.0, "paper"),
        (True, -0.5, -40.0, "kinematic"),
        (False, 0.1, 90.0, "paper"),
        ("grousers", 0.3, 30.0, "paper"),
    ],
)
def test_forces_match_adaptive_quadrature(lateral, rigid, s, beta_deg, braking):
    wheel = RIGID if rigid is True else FLEX
    if rigid == "grousers":
        wheel = FLEX.replace(grouser_height=0.005, grouser_count=16)
    st = jw.solve_static(SOIL3, wheel, LOAD)
    z_flat = 0.6 * float(wheel.D) / 2 * 0.1  # a fixed rut depth (6 % of r)
    beta = math.radians(beta_deg)
    got = _library_forces(lateral, braking, rigid)(z_flat, SOIL3, wheel, st, s, beta)
    ref = _reference(float(st.delta_t) + z_flat, SOIL3, wheel, st, s, beta, lateral, braking)
    for key, want in ref.items():
        if key == "T" and rigid == "grousers":
            continue  # the reference's T takes the rim's lever r, the library the tip's
        assert abs(float(got[key]) - want) <= 1e-8 * max(1.0, abs(want)), (key, float(got[key]), want)


#: The default quad_order (24) against adaptive quadrature at a fixed rut depth, relative
#: to max(1 N, |value|) (1 N·m for T, M_z): measured at most 8.7e-11 (R_c, n = 0.7;
#: 2e-15 at n = 1, where every integrand is smooth).
DEFAULT_ORDER_TOL = 1e-9


@pytest.mark.parametrize("n", [1.0, 0.7])
@pytest.mark.parametrize("lateral", ["ishigami", "isotropic"])
@pytest.mark.parametrize(("rigid", "s", "beta_deg"), [(False, 0.3, 20.0), (True, -0.5, -40.0)])
def test_default_quad_order_matches_adaptive_quadrature(n, lateral, rigid, s, beta_deg):
    """T, M_z, F_y and the other forces at β ≠ 0 with the default 24-point rules (n = 0.7:
    σ_f ∝ (θ_f − θ)^0.7 at the entry edge)."""
    wheel = RIGID if rigid else FLEX
    braking = "kinematic" if s < 0 else "paper"
    soil = SOIL3.replace(n=n)
    st = jw.solve_static(soil, wheel, LOAD)
    z_flat = 0.06 * float(wheel.D) / 2
    beta = math.radians(beta_deg)
    order = jw.ModelOptions().quad_order
    got = _library_forces(lateral, braking, rigid, order)(z_flat, soil, wheel, st, s, beta)
    ref = _reference(float(st.delta_t) + z_flat, soil, wheel, st, s, beta, lateral, braking)
    errs = {key: abs(float(got[key]) - want) / max(1.0, abs(want)) for key, want in ref.items()}
    assert max(errs.values()) <= DEFAULT_ORDER_TOL, errs


# ----------------------------------------------------------------------------------
# The solve: seed model at β = 0, symmetry, gradients, flags.


def _j_changes_sign_inside_a_section(out, k, soil, wheel, braking) -> bool:
    """Does j (eqs 11, 12) change sign inside the rear arc, the flat or the front arc of
    lane k (sampled; docs/model.md's formulas, not the library's)?"""
    r, s = float(wheel.D) / 2, float(SLIPS_B0[k])
    tf, tt, dt, z = (
        float(np.asarray(x)[k]) for x in (out.theta_f, out.static.theta_t, out.static.delta_t, out.z)
    )
    tr = -2 * math.asin(math.sqrt(min(float(soil.lam) * z / (2 * r), 1.0)))
    a, c = (1 + s, 1.0) if (s < 0 and braking == "kinematic") else (1.0, 1 - s)

    def j_arc(th):
        return r * (a * (tf - th) - c * (np.sin(tf) - np.sin(th)))

    sections = [j_arc(np.linspace(tt, tf, 4001)[:-1]), j_arc(np.linspace(tr, -tt, 4001)[1:])]
    th = np.linspace(-tt, tt, 4001)
    sections.append(j_arc(tt) + s * (r * math.sin(tt) - (r - dt) * np.tan(th)))
    return any(j.size and j.min() < 0 < j.max() for j in sections)


SLIPS_B0 = np.array([-0.8, -0.5, -0.1, 0.0, 0.3, 0.9])


def test_beta_zero_is_the_seed_model():
    """At β = 0 the 3-D path is the seed model to 1e-12, also braking where j changes sign
    inside a section (the same quadrature rows, cut at its zeros): a rigid wheel under a
    heavy load and a deep flexible wheel on LETE sand (n = 0.79)."""
    lete = jw.SOILS["lete_sand"].soil()
    deep = jw.Wheel(D=0.2, b=0.1, P_w=20000.0, h=0.05, k_e=7.0)
    cases = [
        (SOIL, FLEX, LOAD),
        (SOIL, RIGID, LOAD),
        (lete, RIGID, jw.Load(W=4000.0)),
        (lete, deep, jw.Load(W=380.0)),
    ]
    # Each braking reading with one of the two shear laws (both reduce to eq 10 at β = 0;
    # pairing them keeps the compiled programs to 8, not 12: compile time is the cost).
    for soil, wheel, load in cases:
        for braking, lat in (("paper", "ishigami"), ("kinematic", "isotropic")):
            ref = jw.sweep(soil, wheel, load, SLIPS_B0, jw.ModelOptions(braking=braking))
            if soil is lete:
                assert any(_j_changes_sign_inside_a_section(ref, k, soil, wheel, braking) for k in range(3))
            opts = jw.ModelOptions(lateral=lat, bulldozing=True, slip_sinkage=True, braking=braking)
            got = jw.sweep(soil, wheel, load, SLIPS_B0, opts, slip_angle=0.0)
            for name in ("z", "DP", "H", "R", "T", "Fz"):
                np.testing.assert_allclose(getattr(got, name), getattr(ref, name), rtol=1e-12, atol=1e-14)
            np.testing.assert_array_equal(got.Fy, 0.0)
            np.testing.assert_array_equal(got.Mz, 0.0)
    # The seed path itself reports F_y = M_z = 0.
    np.testing.assert_array_equal(jw.performance(SOIL, FLEX, LOAD, 0.3).Fy, 0.0)


@functools.cache
def _solve(lateral, rigid):
    """(z, DP, F_y, M_z, T) as a function of the soil, W, the slip and β, and its Jacobian
    (cached on both arguments as given: every caller passes ``rigid``, so one pair of
    compiled functions serves each case)."""
    opts, wheel = OPTS[lateral], (RIGID if rigid else FLEX)

    def f(soil, W, s, beta):
        load = jw.Load(W=W)
        st = jw.solve_static(soil, wheel, load, opts)
        p = jw.solve_dynamic(soil, wheel, load, st, s, opts, slip_angle=beta)
        return jnp.stack([p.z, p.DP, p.Fy, p.Mz, p.T])

    return jax.jit(f), jax.jit(jax.jacrev(f, argnums=(0, 1, 2, 3)))


@pytest.mark.parametrize("lateral", ["ishigami", "isotropic"])
def test_odd_and_even_in_beta(lateral):
    f, _ = _solve(lateral, False)
    W = float(LOAD.W)
    for beta in (0.2, 1.0, math.pi / 2):
        for s in (-0.6, 0.4):
            plus, minus = np.asarray(f(SOIL3, W, s, beta)), np.asarray(f(SOIL3, W, s, -beta))
            np.testing.assert_allclose(minus[[0, 1, 4]], plus[[0, 1, 4]], rtol=1e-12)
            np.testing.assert_allclose(minus[[2, 3]], -plus[[2, 3]], rtol=1e-12)
            assert np.all(np.isfinite(plus)) and plus[2] > 0


@pytest.mark.parametrize("lateral", ["ishigami", "isotropic"])
@pytest.mark.parametrize(("beta", "s"), [(0.0, 0.3), (0.7, -0.4), (math.pi / 2 - 1e-3, 0.5), (0.3, 0.0)])
def test_gradients_match_finite_differences(lateral, beta, s):
    f, jac = _solve(lateral, False)
    W = float(LOAD.W)
    j_soil, _, _, j_beta = jac(SOIL3, W, s, beta)
    h = 1e-6
    fd = (np.asarray(f(SOIL3, W, s, beta + h)) - np.asarray(f(SOIL3, W, s, beta - h))) / (2 * h)
    np.testing.assert_allclose(np.asarray(j_beta), fd, rtol=2e-5, atol=1e-6 * np.abs(fd).max())
    for name in ("c", "phi", "k_phi", "n", "k", "a_0", "n_1", "gamma"):
        x = float(getattr(SOIL3, name))
        dx = h * max(abs(x), 1e-3)
        up = np.asarray(f(SOIL3.replace(**{name: x + dx}), W, s, beta))
        dn = np.asarray(f(SOIL3.replace(**{name: x - dx}), W, s, beta))
        fd = (up - dn) / (2 * dx)
        got = np.asarray(getattr(j_soil, name))
        np.testing.assert_allclose(got, fd, rtol=2e-5, atol=1e-6 * max(np.abs(fd).max(), 1e-12), err_msg=name)


@pytest.mark.parametrize(("lateral", "rigid", "s"), [("ishigami", False, 0.3), ("isotropic", True, -0.4)])
def test_gradients_in_slip_load_k_c_and_a_1_match_finite_differences(lateral, rigid, s):
    """∂/∂s, ∂/∂W, ∂/∂k_c, ∂/∂a_1 of the 3-D solve (β = 0.5) against central differences,
    the flexible wheel and a rigid wheel below its axle (z < r)."""
    f, jac = _solve(lateral, rigid)
    W, beta = float(LOAD.W), 0.5
    base = np.asarray(f(SOIL3, W, s, beta))
    assert np.all(np.isfinite(base)) and base[0] < float(FLEX.D) / 2
    j_soil, j_W, j_s, _ = jac(SOIL3, W, s, beta)
    tol = lambda fd: dict(rtol=2e-5, atol=1e-6 * max(np.abs(fd).max(), 1e-12))  # noqa: E731
    for name, got, shift in (
        ("slip", j_s, lambda d: (SOIL3, W, s + d)),
        ("W", j_W, lambda d: (SOIL3, W + d, s)),
        ("k_c", j_soil.k_c, lambda d: (SOIL3.replace(k_c=float(SOIL3.k_c) + d), W, s)),
        ("a_1", j_soil.a_1, lambda d: (SOIL3.replace(a_1=float(SOIL3.a_1) + d), W, s)),
    ):
        x = {"slip": s, "W": W, "k_c": float(SOIL3.k_c), "a_1": float(SOIL3.a_1)}[name]
        dx = 1e-6 * max(abs(x), 1e-3)
        fd = (np.asarray(f(*shift(dx), beta)) - np.asarray(f(*shift(-dx), beta))) / (2 * dx)
        np.testing.assert_allclose(np.asarray(got), fd, **tol(fd), err_msg=name)


def test_slip_angle_range_is_checked_eagerly_and_flagged_traced():
    opts = jw.ModelOptions(lateral="ishigami")
    with pytest.raises(
        ValueError, match=r"slip_angle = 1\.6.* rad is outside the valid range \[-1\.5708, 1\.5708\]"
    ):
        jw.performance(SOIL, FLEX, LOAD, 0.3, opts, slip_angle=1.6)
    with pytest.raises(ValueError, match="lateral"):
        jw.performance(SOIL, FLEX, LOAD, 0.3, slip_angle=0.2)
    ok = jw.performance(SOIL, FLEX, LOAD, 0.3, opts, slip_angle=math.pi / 2)
    assert bool(ok.valid)
    st = jw.solve_static(SOIL, FLEX, LOAD)
    flag = jax.jit(lambda b: jw.solve_dynamic(SOIL, FLEX, LOAD, st, 0.3, opts, slip_angle=b).validity)(2.0)
    assert not bool(flag.slip_angle_in_range) and not bool(flag.valid)
    assert "slip_angle_in_range" in flag.codes()


def test_slip_sinkage_raises_sinkage_and_is_off_at_n1_zero():
    opts_on = jw.ModelOptions(slip_sinkage=True)
    slips = np.array([0.0, 0.5])
    base = jw.sweep(SOIL, FLEX, LOAD, slips)
    np.testing.assert_array_equal(jw.sweep(SOIL, FLEX, LOAD, slips, opts_on).z, base.z)
    deeper = jw.sweep(SOIL.replace(n_1=0.3), FLEX, LOAD, slips, opts_on)
    assert float(deeper.z[0]) == float(base.z[0]) and float(deeper.z[1]) > float(base.z[1])
    g = jax.grad(lambda s: jw.sinkage_exponent(SOIL3, s))(0.0)
    assert float(g) == 0.0  # smooth through s = 0


# ----------------------------------------------------------------------------------
# Deep sinkage: the 3-D model's dynamic solve reaches past the axle (z ≤ D, θ_f ≤ 180°).

# A rigid wheel under 400 N (static sinkage 40 mm of r = 100 mm) in the paper soil with a
# strong slip-sinkage law (n_1 = 0.5: n(0.5) ≈ 1.49) sinks past its axle at s = 0.5.
DEEP_SOIL = SOIL.replace(n_1=0.5, gamma=GAMMA)
DEEP_LOAD = jw.Load(W=400.0)
DEEP_OPTS = jw.ModelOptions(lateral="ishigami", bulldozing=True, slip_sinkage=True)


@functools.cache
def _deep_solve():
    def f(soil, beta, s):
        st = jw.solve_static(soil, RIGID, DEEP_LOAD, DEEP_OPTS)
        p = jw.solve_dynamic(soil, RIGID, DEEP_LOAD, st, s, DEEP_OPTS, slip_angle=beta)
        return jnp.stack([p.z, p.DP, p.Fy, p.Mz, p.T])

    return jax.jit(f), jax.jit(jax.jacrev(f, argnums=(0, 1)))


def test_deep_sinkage_past_the_axle_balances_the_load():
    """z > r solved; F_z = W and F_y by the adaptive-quadrature reference at that z."""
    s, beta = 0.5, 0.4
    p = jw.performance(DEEP_SOIL, RIGID, DEEP_LOAD, s, DEEP_OPTS, slip_angle=beta)
    r = float(RIGID.D) / 2
    assert bool(p.valid), p.validity.reasons()
    assert r < float(p.z) < 2 * r and float(p.theta_f) > math.pi / 2
    eps = 0.01  # n(s) of docs/model.md, written out here
    n_s = float(DEEP_SOIL.n) + float(DEEP_SOIL.n_1) * (math.hypot(s, eps) - eps)
    ref = _reference(float(p.z), DEEP_SOIL.replace(n=n_s), RIGID, p.static, s, beta, "ishigami", "paper")
    W = float(DEEP_LOAD.W)
    assert abs(ref["Fz"] - W) <= 1e-9 * W, (ref["Fz"], W)
    assert abs(ref["Fy"] + ref["F_u"] - float(p.Fy)) <= 1e-8 * abs(float(p.Fy))
    assert abs(ref["H"] - float(p.H)) <= 1e-8 * max(1.0, abs(ref["H"]))


def test_deep_sinkage_gradients_match_finite_differences():
    f, jac = _deep_solve()
    beta, s = 0.4, 0.5
    assert float(f(DEEP_SOIL, beta, s)[0]) > float(RIGID.D) / 2
    j_soil, j_beta = jac(DEEP_SOIL, beta, s)
    h = 1e-6
    fd = (np.asarray(f(DEEP_SOIL, beta + h, s)) - np.asarray(f(DEEP_SOIL, beta - h, s))) / (2 * h)
    np.testing.assert_allclose(np.asarray(j_beta), fd, rtol=2e-5, atol=1e-6 * np.abs(fd).max())
    for name in ("c", "phi", "k_phi", "n", "n_1", "k", "a_0", "lam"):
        x = float(getattr(DEEP_SOIL, name))
        dx = h * max(abs(x), 1e-3)
        up = np.asarray(f(DEEP_SOIL.replace(**{name: x + dx}), beta, s))
        dn = np.asarray(f(DEEP_SOIL.replace(**{name: x - dx}), beta, s))
        fd = (up - dn) / (2 * dx)
        got = np.asarray(getattr(j_soil, name))
        assert np.all(np.isfinite(got)), name
        np.testing.assert_allclose(got, fd, rtol=2e-5, atol=1e-6 * max(np.abs(fd).max(), 1e-12), err_msg=name)


def test_seed_model_still_stops_at_the_axle():
    """The same lane without the 3-D options: no root with z ≤ r, flagged, NaN numbers."""
    p = jw.performance(DEEP_SOIL, RIGID, DEEP_LOAD, 0.5, jw.ModelOptions(slip_sinkage=True))
    assert bool(p.validity.static_equilibrium) and not bool(p.validity.dynamic_equilibrium)
    assert p.validity.codes() == ["dynamic_equilibrium"] and np.isnan(float(p.z))
    assert "z <= r" in p.validity.reasons()[0]
