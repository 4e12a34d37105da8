"""Static and dynamic force balances, Bekker's closed form, the paper case's static states."""

from __future__ import annotations

import math

import jax
import numpy as np
import pytest
import robust_reference as ref
from scipy import integrate

import jaxwheel as jw

SLIPS = np.array([-1.0, -0.5, 0.0, 0.3, 1.0])
SOIL_FIELDS = ("c", "phi", "k_c", "k_phi", "n", "k")


def _static_args(soil, P_w, D=0.2, b=0.1):
    """(c, φ, k_c, k_φ, n, D, b, P_w) of robust_reference.static_load."""
    return (*(float(getattr(soil, k)) for k in SOIL_FIELDS[:5]), D, b, P_w)


#: Independent F_z (adaptive quad) at the returned θ_f against W: measured ≤ 1.5e-15.
FZ_TOL = 1e-10


@pytest.mark.parametrize("P_w", [5000.0, 10000.0])
def test_static_balance_holds(soil, load, P_w):
    wheel = jw.paper_wheel(P_w)
    st = jw.static_state(soil, wheel, load)
    assert bool(st.feasible) and not bool(st.rigid)
    # eqs 1–4 at the returned θ_t by the independent numpy model (tests/robust_reference.py)
    F = float(ref.static_load(float(st.theta_t), *_static_args(soil, P_w)))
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
        # The sinkage is the *smallest* root: F_z − W < 0 on a fine grid of θ_f ∈ (θ_t, θ_f)
        # (the same independent F_z, Gauss–Legendre with edge substitution).
        below = np.linspace(geo[1], geo[0], 802)[1:-1]
        soil_lane = (soil_t, float(soil.lam), float(soil.a_0), float(soil.a_1), 0.2, 0.1, *geo[1:], float(s))
        F = ref.vertical_force_grid(below, *soil_lane, braking=braking)
        assert np.all(F < W), (k, below[F >= W][:3])
    assert max(rels) <= FZ_TOL, rels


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
    """max_load (256-point scan) against a 20001-point scan of the independent F_z0 over θ_t."""
    wheel = jw.paper_wheel(1250.0)
    st = jw.static_state(soil, wheel, jw.Load(49.05))
    th = np.linspace(math.radians(0.5), math.pi / 2, 20001)
    F = ref.static_load(th, *_static_args(soil, 1250.0))  # the independent numpy eqs 1–4
    fine = F.max()
    assert float(st.max_load) <= fine * (1 + 1e-12)
    assert float(st.max_load) >= fine * (1 - 1e-4)
    # and the notes' bound: the flat section alone carries at most P_w b D
    assert fine >= 1250.0 * 0.1 * 0.2


# --- the smallest root where F_z is not monotone in the sinkage -------------------------

#: Rigid wheels, braking, cohesive soils of the published ranges (found by a random search
#: of the property tests' domain with the independent F_z). "bump": F_z rises to 1.529 N
#: at θ_f = 5.3°, turns negative (−458 N: the braking shear pulls the front arc down) and
#: rises again past W near θ_f = 54.6°. "deep": F_z has a maximum below the axle (253.2 kN
#: at θ_f = 82.9°), falls to 237.0 kN and rises to 255.8 kN at θ_f = 90°. "missed": the
#: maximum (54.85 kN at 85.8°) lies above F_z at the axle (50.57 kN).
#: The deep and missed lanes carry more than the property tests' loads (W ≤ 10 kN): such
#: curves need a large wheel deep in a stiff soil. "dip" (a property-test draw): F_z
#: crosses W = 1.314 N at θ_f = 7.07°, falls back below it at 8.31° and crosses again at
#: 13.2°; between the scan points around 13.2° the residual first falls, then rises.
NON_MONOTONE = {
    "bump": (
        dict(c=66700.71, phi=0.3218995, k_c=26787.87, k_phi=50379.55, n=1.261956, k=0.03074325,
             lam=0.3672154, a_0=0.3054504, a_1=0.1993211),
        0.6610488, 0.6128890, -0.9167370,
    ),
    "deep": (
        dict(c=60397.35, phi=0.7531923, k_c=64954.70, k_phi=291887.1, n=1.145581, k=0.01210469,
             lam=0.4980931, a_0=0.4444440, a_1=0.1018670),
        1.482731, 1.098929, -0.3337509,
    ),
    "missed": (
        dict(c=51556.93, phi=0.5810618, k_c=11236.97, k_phi=73264.89, n=1.374943, k=0.03063262,
             lam=0.4036934, a_0=0.4653405, a_1=0.08877257),
        1.408885, 0.8049332, -0.3798646,
    ),
    "dip": (
        dict(c=32147.77, phi=0.6846954, k_c=6207.214, k_phi=236772.3, n=1.5, k=0.01,
             lam=0.3324840, a_0=0.40799, a_1=0.1605944),
        1.0, 0.6662445, -0.1448793,
    ),
}  # fmt: skip
#: (case, W [N], the library returns the smallest root); the loads below the first maximum
#: give two or three roots (bump) or one root on a non-monotone curve (deep).
LANES = [
    ("bump", 0.76, True),
    ("bump", 1.2, True),
    ("deep", 126600.0, True),
    ("deep", 227900.0, True),
    ("bump", 1.513, False),
    ("deep", 250690.0, False),
    ("missed", 52700.0, False),
    ("dip", 1.314105, False),
]
THETA_FINE = np.linspace(0.0, math.pi / 2, 20001)[1:]


@pytest.fixture(scope="module")
def non_monotone():
    """One batched call over every lane (one compilation), and the fine independent F_z."""
    cols = lambda f: np.array([f(*NON_MONOTONE[c]) for c, _, _ in LANES])  # noqa: E731
    soil = jw.Soil(**{k: cols(lambda kw, *_, k=k: kw[k]) for k in NON_MONOTONE["bump"][0]})
    wheel = jw.Wheel.rigid_wheel(D=cols(lambda kw, D, b, s: D), b=cols(lambda kw, D, b, s: b))
    slip = cols(lambda kw, D, b, s: s)
    p = jw.performance(soil, wheel, jw.Load(W=np.array([W for _, W, _ in LANES])), slip)
    fine = {}
    for name, (kw, D, b, s) in NON_MONOTONE.items():
        soil_t = tuple(kw[k] for k in SOIL_FIELDS)
        geo = (soil_t, kw["lam"], kw["a_0"], kw["a_1"], D, b, 0.0, 0.0, 0.0, s)
        fine[name] = (ref.vertical_force_grid(THETA_FINE, *geo), geo)
    return jax.tree_util.tree_map(np.asarray, p), fine


def _lane_roots(non_monotone, i):
    p, fine = non_monotone
    name, W, _ = LANES[i]
    F, geo = fine[name]
    return p, ref.sign_changes(THETA_FINE, F, W), F, geo


@pytest.mark.parametrize("i", [i for i, lane in enumerate(LANES) if lane[2]])
def test_smallest_root_where_fz_is_not_monotone(non_monotone, i):
    """The root returned is the first sign change of F_z − W on a 20000-point grid of the
    independent F_z (not only a root): F_z rises and falls below the axle on these lanes."""
    p, roots, F, geo = _lane_roots(non_monotone, i)
    name, W, _ = LANES[i]
    assert np.any(np.diff(F) < 0) and np.any(np.diff(F) > 0), name  # not monotone
    assert bool(p.validity.dynamic_equilibrium[i]) and roots.size >= 1
    assert float(p.theta_f[i]) == pytest.approx(roots[0], abs=np.diff(THETA_FINE)[0])
    assert ref.vertical_force_quad(float(p.theta_f[i]), *geo) == pytest.approx(W, rel=1e-6)
    if name == "bump":
        assert roots.size == 3  # the later roots are the ones a coarse scan could return


@pytest.mark.xfail(strict=True, reason="a root window narrower than a cell of the 12-point dynamic scan")
@pytest.mark.parametrize("i", [i for i, lane in enumerate(LANES) if not lane[2]])
def test_root_window_within_one_scan_cell_is_missed(non_monotone, i):
    """Known limitation (docs/model.md, "The smallest root"): where F_z − W changes sign
    twice between two scan points, the scan steps over that window. "bump" at W = 1.513 N
    (window θ_f 5.02°–5.53°, between the scan points 2.7° and 6.0°) returns the root at
    54.6° instead of 5.02°; "deep" at W = 250.69 kN (window 81.5°–83.9°) returns 89.2°
    instead of 81.5°; "missed" at W = 52.7 kN (window 82.0°–88.9°, above F_z at every
    scan point) reports no dynamic equilibrium; "dip" (window 7.07°–8.31°) returns the
    root at 13.2°. Strict: turns red when the scan resolves them."""
    p, roots, F, _ = _lane_roots(non_monotone, i)
    assert roots.size >= 2 and F.max() >= LANES[i][1]
    assert bool(p.validity.dynamic_equilibrium[i])
    assert float(p.theta_f[i]) == pytest.approx(roots[0], abs=np.diff(THETA_FINE)[0])


def test_root_in_a_cell_where_the_residual_dips_converges(non_monotone):
    """In the scan cell of the root the "dip" lane's residual first falls (to −0.42 N from
    −0.35 N), then rises through 0: the secant steps bisect where the residual fell between
    two iterates, and the root returned balances the independent F_z. It is the third root
    (the first window lies within one scan cell: the xfail above)."""
    i = next(k for k, lane in enumerate(LANES) if lane[0] == "dip")
    p, roots, F, geo = _lane_roots(non_monotone, i)
    W = LANES[i][1]
    assert bool(p.validity.dynamic_equilibrium[i]) and roots.size == 3
    assert float(p.theta_f[i]) == pytest.approx(roots[2], abs=np.diff(THETA_FINE)[0])
    assert ref.vertical_force_quad(float(p.theta_f[i]), *geo) == pytest.approx(W, rel=1e-6)
