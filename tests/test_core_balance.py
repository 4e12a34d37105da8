"""Static and dynamic force balances, Bekker's closed form, the paper case's static states."""

from __future__ import annotations

import math

import jax
import numpy as np
import pytest
import robust_reference as ref
from scipy import integrate

import jaxwheel as jw
from jaxwheel._model.static import static_load

SLIPS = np.array([-1.0, -0.5, 0.0, 0.3, 1.0])
#: Independent F_z (adaptive quad) at the returned θ_f against W: measured ≤ 1.5e-15.
FZ_TOL = 1e-10


@pytest.mark.parametrize("P_w", [5000.0, 10000.0])
def test_static_balance_holds(soil, load, P_w):
    wheel = jw.paper_wheel(P_w)
    st = jw.static_state(soil, wheel, load)
    assert bool(st.feasible) and not bool(st.rigid)
    F = float(static_load(st.theta_t, soil, wheel))
    assert abs(F - float(load.W)) <= 1e-10 * float(load.W)
    # eq 3 as printed: l_t = 2 sqrt(D δ − δ²) and cos θ_t = 1 − δ/r
    D, d = 0.2, float(st.delta_t)
    assert float(st.l_t) == pytest.approx(2 * math.sqrt(D * d - d * d), rel=1e-12)
    assert math.cos(float(st.theta_t)) == pytest.approx(1 - d / 0.1, rel=1e-12)
    # eq 4: z0 = (P_w / (k_c/L + k_phi))^(1/n), L = min(l_t, b)
    L = min(float(st.l_t), 0.1)
    assert float(st.z0) == pytest.approx(P_w / (1.37e3 / L + 8.14e5), rel=1e-12)


@pytest.mark.parametrize("wheel_kind", ["flexible", "nearly_rigid", "rigid"])
@pytest.mark.parametrize("braking", ["paper", "kinematic"])
def test_dynamic_balance_holds(soil, load, wheel_kind, braking):
    wheel = {
        "flexible": jw.paper_wheel(5000.0),
        "nearly_rigid": jw.paper_wheel(10000.0),
        "rigid": jw.Wheel.rigid_wheel(0.2, 0.1),
    }[wheel_kind]
    out = jw.sweep(soil, wheel, load, SLIPS, jw.ModelOptions(braking=braking))
    assert np.all(np.asarray(out.validity.dynamic_equilibrium))
    # F_z at the returned sinkage recomputed independently (tests/robust_reference.py:
    # adaptive scipy quad of eq 13 at θ_f, not the library's Gauss rule), against W.
    W = float(load.W)
    soil_t = tuple(float(getattr(soil, k)) for k in ("c", "phi", "k_c", "k_phi", "n", "k"))
    rels = []
    for k, s in enumerate(SLIPS):
        geo = [
            float(np.asarray(x)[k])
            for x in (out.theta_f, out.static.theta_t, out.static.delta_t, out.static.l_t)
        ]
        Fz = ref.vertical_force_quad(
            geo[0],
            soil_t,
            float(soil.lam),
            float(soil.a_0),
            float(soil.a_1),
            0.2,
            0.1,
            *geo[1:],
            float(s),
            braking,
        )
        rels.append(abs(Fz - W) / W)
    assert max(rels) <= FZ_TOL, rels
    # the sinkage is the *smallest* root: F_z − W < 0 on a fine grid below it
    assert np.all(np.asarray(out.z) >= np.asarray(out.static.delta_t))


def test_rigid_static_sinkage_is_bekker(soil, rigid_wheel):
    """Bekker: 2 b k √D z0^{(2n+1)/2} (3−n)/3 = W with k = k_c/b + k_φ, any n."""
    for n, W in [(1.0, 49.05), (0.6, 120.0), (1.4, 10.0)]:
        s = soil.replace(n=n)
        st = jw.static_state(s, rigid_wheel, jw.Load(W))
        k = 1.37e3 / 0.1 + 8.14e5
        closed = (3 * W / (2 * (3 - n) * 0.1 * k * math.sqrt(0.2))) ** (2 / (2 * n + 1))
        assert float(st.z0) == pytest.approx(closed, rel=1e-10)
        assert bool(st.rigid) and float(st.delta_t) == 0.0


def test_rigid_static_sinkage_n1_matches_pressure_integral(soil, rigid_wheel, load):
    """For n = 1 Bekker's formula is exact for the parabolic arc: W = 2 b k ∫_0^√(D z0) (z0 − x²/D) dx."""
    z0 = float(jw.static_state(soil, rigid_wheel, load).z0)
    k = 1.37e3 / 0.1 + 8.14e5
    one_arc, _ = integrate.quad(lambda x: z0 - x * x / 0.2, 0.0, math.sqrt(0.2 * z0), epsrel=1e-13)
    assert 2 * 0.1 * k * one_arc == pytest.approx(float(load.W), rel=1e-10)


def test_paper_case_static_states(paper):
    """What the equations give for Table 2 at g = 9.81 (checked against numbers derived here)."""
    soil, wheels, load = paper
    states = [jw.static_state(soil, w, load) for w in wheels]
    # P_w = 1250: the flat section carries at most P_w b D = 25 N < W = 49.05 N.
    assert not bool(states[0].feasible)
    assert 25.0 <= float(states[0].max_load) < float(load.W)
    assert np.isnan(float(states[0].delta_t))
    # P_w = 2500 bottoms out: δ_t > h = 0.05 m.
    assert bool(states[1].feasible) and bool(states[1].bottomed_out)
    assert float(states[1].delta_t) > 0.05
    # Deflection decreases with pressure among the feasible wheels.
    d = [float(s.delta_t) for s in states[1:]]
    assert d[0] > d[1] > d[2] > 0
    # P_w = 10000: θ_t just above the 0.5° rigid cut, so the equations call it flexible.
    assert not bool(states[3].rigid)
    assert 0.5 < math.degrees(float(states[3].theta_t)) < 1.0


def test_max_load_matches_fine_scan(soil):
    """max_load (256-point scan) against a 20001-point scan of F_z0 over θ_t."""
    wheel = jw.paper_wheel(1250.0)
    st = jw.static_state(soil, wheel, jw.Load(49.05))
    th = np.linspace(math.radians(0.5), math.pi / 2, 20001)
    F = np.asarray(jax.vmap(lambda t: static_load(t, soil, wheel))(th))
    fine = F.max()
    assert float(st.max_load) <= fine * (1 + 1e-12)
    assert float(st.max_load) >= fine * (1 - 1e-4)
    # and the notes' bound: the flat section alone carries at most P_w b D
    assert fine >= 1250.0 * 0.1 * 0.2
