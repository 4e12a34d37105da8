"""Fixed Gauss–Legendre against adaptive quadrature of an independent scalar stress field.

The reference below re-reads Table 1 and eqs 5–19 (docs/model.md readings) as plain
Python scalars and integrates with ``scipy.integrate.quad`` split at the section
boundaries, at the sinkage the library solved. Default order must agree to 1e-8.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate

import jaxwheel as jw


def reference_forces(soil, wheel, st, theta_f, s, braking, torque):
    c, phi, kc, kphi, n, k = (float(x) for x in (soil.c, soil.phi, soil.k_c, soil.k_phi, soil.n, soil.k))
    lam, a0, a1 = float(soil.lam), float(soil.a_0), float(soil.a_1)
    D, b = float(wheel.D), float(wheel.b)
    r = D / 2
    tt, dt, lt = float(st.theta_t), float(st.delta_t), float(st.l_t)
    z = r * (1 - math.cos(theta_f))
    tr = -math.acos(1 - lam * z / r)
    tm = (a0 + a1 * s) * theta_f
    sm = r**n * (kc / b + kphi)

    def pw(x):
        return x**n if x > 0 else 0.0

    def sigma(t):  # Table 1 as one field
        if t >= tt:
            if t >= tm:
                return sm * pw(math.cos(t) - math.cos(theta_f))
            return sm * pw(math.cos(theta_f - (t - tr) * (theta_f - tm) / (tm - tr)) - math.cos(theta_f))
        if t >= -tt:
            L = min(lt, b)
            return (kc / L + kphi) * pw(z - dt)
        return sm * pw(math.cos(theta_f - (t - tr) * (theta_f - tm) / (tm - tr)) - math.cos(theta_f))

    def j_arc(t):
        if braking == "kinematic" and s < 0:
            return r * ((1 + s) * (theta_f - t) - (math.sin(theta_f) - math.sin(t)))
        return r * (theta_f - t - (1 - s) * (math.sin(theta_f) - math.sin(t)))

    def j(t):
        if abs(t) >= tt:
            return j_arc(t)
        return j_arc(tt) + s * (r * math.sin(tt) - (r - dt) * math.tan(t))

    def tau(t):
        jj = j(t)
        return math.copysign(1.0, jj) * (c + sigma(t) * math.tan(phi)) * (1 - math.exp(-abs(jj) / k))

    def q(f, lo, hi):
        if hi <= lo:
            return 0.0
        pts = [p for p in (tm,) if lo < p < hi]
        val, _ = integrate.quad(f, lo, hi, points=pts or None, epsabs=0, epsrel=1e-13, limit=500)
        return val

    front = (tt, theta_f)
    rear = (tr, -tt) if tr < -tt else (0.0, 0.0)
    Fz = (
        r
        * b
        * (
            q(lambda t: tau(t) * math.sin(t) + sigma(t) * math.cos(t), *front)
            + q(lambda t: tau(t) * math.sin(t) + sigma(t) * math.cos(t), *rear)
        )
    )
    sig_t = sigma(0.0) if tt > 0 else 0.0
    Fz += sig_t * b * lt
    flat_shear = q(lambda t: tau(t) / math.cos(t) ** 2, -tt, tt)
    H = (
        r * b * q(lambda t: tau(t) * math.cos(t), *front)
        + (r - dt) * b * flat_shear
        + r * b * q(lambda t: tau(t) * math.cos(t) - sigma(t) * math.sin(t), *rear)
    )
    Rc = r * b * q(lambda t: sigma(t) * math.sin(t), *front)
    lever = r if torque == "tread" else r - dt
    T = r * r * b * (q(tau, *front) + q(tau, *rear)) + lever * (r - dt) * b * flat_shear
    if tt > 0 and not wheel.rigid:
        td = math.degrees(tt)
        eps = 1 - math.exp(-float(wheel.k_e) * dt / float(wheel.h))
        Rw = (
            3.581 * b * D**2 * float(wheel.P_w) * eps * (0.0349 * td - math.sin(2 * tt)) / (td * (D - 2 * dt))
        )
    else:
        Rw = 0.0
    return dict(Fz=Fz, H=H, R_c=Rc, T=T, DP=H - Rc - Rw, R_w=Rw)


CASES = [
    ("flexible", 5000.0, 0.3, "paper"),
    ("flexible", 5000.0, -0.6, "paper"),
    ("flexible", 5000.0, -1.0, "kinematic"),
    ("nearly_rigid", 10000.0, 0.3, "paper"),
    ("nearly_rigid", 10000.0, -0.5, "kinematic"),
    ("rigid", None, 0.8, "paper"),
    ("rigid", None, -0.4, "paper"),
    ("rigid", None, -1.0, "kinematic"),
]


@pytest.mark.parametrize("kind,P_w,s,braking", CASES)
@pytest.mark.parametrize("torque", ["paper", "tread"])
def test_default_quadrature_matches_adaptive(soil, load, kind, P_w, s, braking, torque):
    wheel = jw.Wheel.rigid_wheel(0.2, 0.1) if P_w is None else jw.paper_wheel(P_w)
    p = jw.performance(soil, wheel, load, s, jw.ModelOptions(braking=braking, torque=torque))
    assert bool(p.validity.dynamic_equilibrium)
    ref = reference_forces(soil, wheel, p.static, float(p.theta_f), s, braking, torque)
    for key, val in ref.items():
        got = float(getattr(p, key))
        assert got == pytest.approx(val, rel=1e-8, abs=1e-10 * float(load.W)), key


def test_table1_both_columns_are_exercised(soil, load):
    """θ_m ≤ θ_t (strong flat, rear arc absent) and θ_m > θ_t with a rear arc."""
    a = jw.performance(soil, jw.paper_wheel(5000.0), load, 0.3)
    assert float(a.theta_m) <= float(a.static.theta_t)
    assert float(a.theta_r) > -float(a.static.theta_t)  # λz < δ_t: no rear arc
    assert float(a.sections.Fz_rear) == 0.0
    b = jw.performance(soil, jw.paper_wheel(10000.0), load, 0.3)
    assert float(b.theta_m) > float(b.static.theta_t)
    assert float(b.theta_r) < -float(b.static.theta_t)
    assert float(b.sections.Fz_rear) > 0.0


def test_higher_order_converges_to_same_answer(soil, load):
    """Order 24 (default) and 96 agree to 1e-12 on the paper soil (n = 1, smooth integrands)."""
    w = jw.paper_wheel(5000.0)
    a = jw.sweep(soil, w, load, np.array([0.1, 0.6]))
    b = jw.sweep(soil, w, load, np.array([0.1, 0.6]), jw.ModelOptions(quad_order=96))
    np.testing.assert_allclose(np.asarray(a.DP), np.asarray(b.DP), rtol=1e-12)
    np.testing.assert_allclose(np.asarray(a.T), np.asarray(b.T), rtol=1e-12)
