"""Property-based tests (Hypothesis) over the realistic domain of the model.

Soils are drawn from the ranges of published soils (Wong, *Theory of Ground Vehicles*,
Table 2.1; Bekker 1969): n 0.5–1.6, k_c 0–1e5 N/m^(n+1), k_φ 5e4–6e6 N/m^(n+2)
(log-uniform), c 0–70 kPa, φ 10–45°, k 5–50 mm, λ 0–0.5, a_0 0.3–0.5, a_1 0–0.3.
Wheels: D 0.05–2 m (log-uniform), b = 0.1–1 D, P_w 300 Pa–100 kPa (log-uniform),
h = 0.1–0.6 r, k_e 0–10; loads W 1 N–10 kN (log-uniform); slip in [−1, 1].

Each example draws a batch of ``BATCH`` designs evaluated in ONE ``jw.performance``
call, so every property shares the same two compiled functions (flexible and rigid
wheels, shape ``(BATCH,)``). Draws are derandomised, but Hypothesis also draws constants
found in the local modules imported so far (``jaxwheel``, ``optimize``, ``benchmarks``; not
the test files), and which of them a pytest-xdist worker has imported depends on the
files it ran before: two runs may draw different examples, so each property must hold
for every draw of its domain. On a failure Hypothesis writes the example as an
``@example`` patch under ``.hypothesis/patches/`` (the printed one may be abridged), to
replay it. The number of examples of each property is in its ``@settings``.

What is checked against the independent numpy/scipy model in ``robust_reference.py``:
the static flags (feasible, rigid, bottomed out), δ_t and max_load (the largest load
on the library's documented scan, and never above the true maximum), the dynamic flag
(an F_z = W root below the axle), F_z at the solved θ_f. Draws whose load lies within
the resolution band of the library's coarse bracket scan are left out of the flag checks
and counted (``MAX_BAND``: none fall in it); lanes where a root pair lies inside one cell
of the dynamic scan are pinned by strict xfails in ``tests/test_core_balance.py``.
"""

from __future__ import annotations

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest
import robust_reference as ref
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

import jaxwheel as jw

BATCH = 48
#: Lanes per example on which the independent F_z quadrature must actually run (the rest
#: lack a static or dynamic root).
MIN_QUAD = BATCH // 4
#: Independent F_z at the library's θ_f against W, relative to the size of the terms F_z
#: sums (_check_dynamic_flag): measured at most 5.9e-6 driving and 7.0e-5 braking (shear
#: reversals included) over the examples.
FZ_TOL_DRIVING = 1e-5
FZ_TOL_BRAKING = 2e-4
#: Lanes per example in the dynamic scan's resolution band (left out of the flag check):
#: measured 0 of 48 in every example of both properties; the band's width beyond its ±1e-3
#: margins (the true maximum of F_z above the scan's largest value) is 0 on every lane, as
#: F_z rises to the axle there. Lanes where it does not: tests/test_core_balance.py.
MAX_BAND = 2
#: Points in each of the two brackets of the library's static scan, whose largest value
#: ``max_load`` is (``StaticState.max_load``: a 2 × 128-point scan of θ_t split at the kink).
STATIC_SCAN_POINTS = 128
OPTIONS = jw.ModelOptions()
#: Scan points of the static checks' exclusion band: coarser than the library's 2 × 128-point
#: static scan, so the band excluded is a superset of the library's (the value the static
#: checks used before the dynamic scan became 12 points).
STATIC_BAND_POINTS = 32
# Large examples on purpose: many designs per example share one compiled batched call.
# No shrinking: each run of a batch costs a batched model call plus the reference, and
# a failure already names its lane and values.
SETTINGS = dict(
    derandomize=True,
    deadline=None,
    phases=[Phase.explicit, Phase.reuse, Phase.generate],
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.large_base_example, HealthCheck.data_too_large],
)
SOIL_FIELDS = ("c", "phi", "k_c", "k_phi", "n", "k", "lam", "a_0", "a_1")


def _floats(lo: float, hi: float) -> st.SearchStrategy[float]:
    # No subnormals: XLA on CPU flushes them to zero, so a slip of −1e-310 is s = 0 to the
    # library (driving) but s < 0 to numpy; such values carry no physics anyway.
    return st.floats(lo, hi, allow_subnormal=False)


def _log_uniform(lo: float, hi: float) -> st.SearchStrategy[float]:
    return _floats(math.log10(lo), math.log10(hi)).map(lambda e: 10.0**e)


SOIL_ST = st.fixed_dictionaries(
    dict(
        c=_floats(0.0, 70e3),
        phi=_floats(10.0, 45.0).map(math.radians),
        k_c=_floats(0.0, 1e5),
        k_phi=_log_uniform(5e4, 6e6),
        n=_floats(0.5, 1.6),
        k=_floats(0.005, 0.05),
        lam=_floats(0.0, 0.5),
        a_0=_floats(0.3, 0.5),
        a_1=_floats(0.0, 0.3),
    )
)
DESIGN_ST = st.fixed_dictionaries(
    dict(
        soil=SOIL_ST,
        D=_log_uniform(0.05, 2.0),
        b_over_D=_floats(0.1, 1.0),
        P_w=_log_uniform(300.0, 1e5),
        h_over_r=_floats(0.1, 0.6),
        k_e=_floats(0.0, 10.0),
        W=_log_uniform(1.0, 1e4),
    )
)
#: Hypothesis caps the size of one example; 16 designs × 3 slips fill a batch of 48.
N_DESIGNS, N_SLIPS = 16, 3
LANES_ST = st.lists(
    st.tuples(DESIGN_ST, st.lists(_floats(-1.0, 1.0), min_size=N_SLIPS, max_size=N_SLIPS)),
    min_size=N_DESIGNS,
    max_size=N_DESIGNS,
).map(lambda rows: [{**d, "slip": s} for d, slips in rows for s in slips])


def _batch(designs: list[dict], rigid: bool):
    """Soil, Wheel, Load and slip arrays of shape (BATCH,) from a list of drawn designs."""
    col = lambda f: np.array([f(d) for d in designs], dtype=float)  # noqa: E731
    soil = jw.Soil(**{k: col(lambda d, k=k: d["soil"][k]) for k in SOIL_FIELDS})
    D = col(lambda d: d["D"])
    b = D * col(lambda d: d["b_over_D"])
    if rigid:
        wheel = jw.Wheel.rigid_wheel(D=D, b=b)
    else:
        wheel = jw.Wheel(
            D=D,
            b=b,
            P_w=col(lambda d: d["P_w"]),
            h=D / 2 * col(lambda d: d["h_over_r"]),
            k_e=col(lambda d: d["k_e"]),
        )
    return soil, wheel, jw.Load(W=col(lambda d: d["W"])), col(lambda d: d["slip"])


def _np(tree):
    return jax.tree_util.tree_map(np.asarray, tree)


def _lane_args(soil, wheel, i):
    s = {k: float(np.asarray(getattr(soil, k))[i]) for k in SOIL_FIELDS}
    D, b = float(wheel.D[i]), float(wheel.b[i])
    return s, D, b


def _outputs(p) -> dict[str, np.ndarray]:
    """Every numeric output leaf (forces, angles, sections, static state) by path."""
    fields = {k: v for k, v in p.__dict__.items() if k != "validity"}
    return {jax.tree_util.keystr(k): np.asarray(v) for k, v in jax.tree_util.tree_leaves_with_path(fields)}


def _check_finite_and_balanced(p, load, slip):
    v = p.validity
    valid = np.asarray(p.valid)
    for key, x in _outputs(p).items():
        if x.dtype == bool:
            continue
        if key == "['eta']":
            # η is a driving efficiency: a number for s ≥ 0, NaN (flagged "braking") for s < 0.
            assert np.all(np.isfinite(x[valid & (slip >= 0)])), key
            assert np.all(np.isnan(x[slip < 0])) and np.all(np.asarray(v.braking) == (slip < 0))
            continue
        assert np.all(np.isfinite(x[valid])), (key, np.flatnonzero(~np.isfinite(x) & valid))
    answered = np.asarray(v.static_equilibrium & v.dynamic_equilibrium)
    W = np.asarray(load.W)
    # The dynamic solve's root: F_z = W to 1e-8 relative wherever it is reported.
    rel = np.abs(np.asarray(p.Fz) - W) / W
    assert np.all(rel[answered] <= 1e-8), rel[answered].max()
    # Numbers where both equilibria exist, NaN (explained by a flag) elsewhere.
    assert np.all(np.isfinite(np.asarray(p.DP)) == answered)
    eta = np.asarray(p.eta)
    driving = answered & (slip >= 0)
    np.testing.assert_array_equal(np.asarray(v.eta_exceeds_one)[driving], eta[driving] > 1.0)
    assert not np.any(np.asarray(v.eta_exceeds_one)[~answered])
    np.testing.assert_array_equal(np.asarray(v.slip_in_range), np.abs(slip) <= 1)


def _static_scan_points(D: float, b: float) -> np.ndarray:
    """θ_t of the library's static scan: ``STATIC_SCAN_POINTS`` points on [0.5°, θ_kink]
    and on [θ_kink, 90°], θ_kink = asin(b/D) (l_t = b; 90° for b ≥ D)."""
    kink = min(max(math.asin(min(b / D, 1.0)), ref.RIGID_CUT), math.pi / 2)
    brackets = ((ref.RIGID_CUT, kink), (kink, math.pi / 2))
    return np.concatenate([np.linspace(lo, hi, STATIC_SCAN_POINTS) for lo, hi in brackets])


def _scan_band(values_on_scan: np.ndarray, fine_max: float) -> tuple[float, float]:
    """Loads W for which a bracket scan may miss an existing root: between the largest
    value the library's coarse scan sees and the true maximum (with a 1e-3 margin)."""
    return max(values_on_scan.max(), 0.0) * (1 - 1e-3), fine_max * (1 + 1e-3)


def _check_dynamic_flag(p, soil, wheel, load, slip, i, checked):
    """dynamic_equilibrium ⟺ max_θf F_z(θ_f) ≥ W on θ_f ∈ [θ_t, π/2] (independent F_z)."""
    s, D, b = _lane_args(soil, wheel, i)
    soil_t = tuple(s[k] for k in ("c", "phi", "k_c", "k_phi", "n", "k"))
    st_ = p.static
    tt, dt, lt = float(st_.theta_t[i]), float(st_.delta_t[i]), float(st_.l_t[i])
    W = float(load.W[i])
    geo = (soil_t, s["lam"], s["a_0"], s["a_1"], D, b, tt, dt, lt, float(slip[i]))
    fine = ref.vertical_force_grid(np.linspace(tt, math.pi / 2, 401)[1:], *geo)
    # The library scans the rut depth u = (r − δ_t) x⁴ on x = linspace(0, 1, scan_points).
    x = np.linspace(0.0, 1.0, OPTIONS.scan_points)[1:]
    theta_scan = np.arccos(np.clip(1 - (dt + (D / 2 - dt) * x**4) / (D / 2), -1, 1))
    scan = ref.vertical_force_grid(theta_scan, *geo)
    lo, hi = _scan_band(scan, fine.max())
    found = bool(p.validity.dynamic_equilibrium[i])
    if not lo <= W <= hi:
        assert found == (fine.max() >= W), (i, found, fine.max(), W)
        checked["dynamic"] += 1
    else:
        checked["band"] += 1
    # The band's width beyond its 1e-3 margins: how far the true maximum of F_z lies above
    # the largest value the scan sees (0 where F_z is monotone: both are F_z at the axle).
    if fine.max() > 0:
        checked["gap"] = max(checked["gap"], 1 - max(scan.max(), 0.0) / fine.max())
    if found:
        # F_z at the library's θ_f by adaptive quadrature, relative to the size of the
        # terms it sums: the section forces and the arcs' ∫(|τ sin θ| + |σ cos θ|) (braking
        # on a cohesive soil the shear pulls the front arc down, and W can be a small
        # difference of large section forces, or of large terms within one section: c =
        # 61 kPa, W = 1 N, terms of 2e4 N), shear reversals included (the library cuts
        # every section at the zeros of j).
        theta_f = float(p.theta_f[i])
        Fz = ref.vertical_force_quad(theta_f, *geo)
        size = ref.patch_forces_quad(theta_f, *geo, kinds=("Fz_abs",))["Fz_abs"]
        sec = p.sections
        scale = abs(float(sec.Fz_front[i])) + abs(float(sec.Fz_flat[i])) + abs(float(sec.Fz_rear[i]))
        err = abs(Fz - W) / max(scale, W, size)
        key = "err_drive" if slip[i] >= 0 else "err_brake"
        checked[key] = max(checked[key], err)
        assert err <= (FZ_TOL_DRIVING if slip[i] >= 0 else FZ_TOL_BRAKING), repr(
            (i, Fz, W, scale, s, D, b, float(slip[i]), tt, dt, lt)
        )
        checked["quad"] += 1


def _check_counts(checked):
    """The draws exercise the checks (not skip them), and the lanes left out of the dynamic
    flag's check (in the scan's resolution band) stay few."""
    assert checked["static"] >= BATCH // 2 and checked["dynamic"] >= BATCH // 4, checked
    assert checked["quad"] >= MIN_QUAD, checked
    assert checked["band"] <= MAX_BAND, checked


@settings(max_examples=6, **SETTINGS)
@given(LANES_ST)
def test_flexible_wheels(designs):
    """Flexible wheels (6 examples × 16 designs × 3 slips): finite outputs where valid, F_z = W,
    and every flag against the independent model."""
    soil, wheel, load, slip = _batch(designs, rigid=False)
    p = _np(jw.performance(soil, wheel, load, slip))
    _check_finite_and_balanced(p, load, slip)
    v = p.validity
    checked = dict(static=0, dynamic=0, quad=0, band=0, gap=0.0, err_drive=0.0, err_brake=0.0)
    for i in range(BATCH):
        s, D, b = _lane_args(soil, wheel, i)
        W, P_w, h = float(load.W[i]), float(wheel.P_w[i]), float(wheel.h[i])
        args = (s["c"], s["phi"], s["k_c"], s["k_phi"], s["n"], D, b, P_w)
        r = ref.flexible_static(W, *args)
        scan = ref.static_load(np.linspace(ref.RIGID_CUT, math.pi / 2, STATIC_BAND_POINTS), *args)
        lo, hi = _scan_band(scan, r["max_load"])
        in_band = lo <= W <= hi and not r["rigid"]
        if r["margin"] > 1e-6 and not in_band:
            assert bool(v.rigid[i]) == r["rigid"], i
            assert bool(v.static_equilibrium[i]) == r["feasible"], (i, r)
            checked["static"] += 1
        if not r["rigid"] and not bool(v.rigid[i]):
            # max_load: the largest F_z0 on the library's scan (the independent F_z0 on the
            # same points), never above the true maximum (the reference's refined one).
            ml = float(p.static.max_load[i])
            on_scan = float(ref.static_load(_static_scan_points(D, b), *args).max())
            assert on_scan * (1 - 1e-9) <= ml <= r["max_load"] * (1 + 1e-9), (i, ml, on_scan, r["max_load"])
            no_root = not math.isfinite(r["theta_t"])
            if not bool(v.static_equilibrium[i]) and not in_band and no_root:
                # The reason text points at max_load: it must explain the flag where there is
                # no root at all (a root whose static sinkage reaches the axle is infeasible
                # too: test_static_equilibrium_near_max_load_is_found).
                assert ml < W
        # Where F_z0 − W changes sign again within one cell of a coarse scan, a scan can step
        # over the first window (test_static_solve_returns_the_smallest_root, now fixed by
        # the 2 x 128-point scan); δ_t is not compared there.
        signs = np.flatnonzero(
            np.diff(np.sign(ref.static_load(np.linspace(ref.RIGID_CUT, math.pi / 2, 4001), *args) - W))
        )
        cell = (math.pi / 2 - ref.RIGID_CUT) / (STATIC_BAND_POINTS - 1)
        narrow_first = signs.size > 1 and (signs[1] - signs[0]) * (math.pi / 2 - ref.RIGID_CUT) / 4000 < cell
        if (
            bool(v.static_equilibrium[i])
            and not bool(v.rigid[i])
            and not math.isnan(r["delta_t"])
            and not narrow_first
        ):
            assert float(p.static.delta_t[i]) == pytest.approx(r["delta_t"], rel=1e-9), repr(
                (i, W, s, D, b, P_w)
            )
            if abs(r["delta_t"] - h) > 1e-9 * h:
                assert bool(v.bottomed_out[i]) == (r["delta_t"] > h)
        if bool(v.rigid[i]):
            assert not bool(v.bottomed_out[i])
        if bool(v.static_equilibrium[i]):
            _check_dynamic_flag(p, soil, wheel, load, slip, i, checked)
    _check_counts(checked)


@settings(max_examples=6, **SETTINGS)
@given(LANES_ST)
def test_rigid_wheels(designs):
    """Rigid wheels (6 examples × 16 designs × 3 slips): Bekker's closed-form static sinkage, its
    feasibility (z0 < r), the dynamic flag and F_z = W against the independent model."""
    soil, wheel, load, slip = _batch(designs, rigid=True)
    p = _np(jw.performance(soil, wheel, load, slip))
    _check_finite_and_balanced(p, load, slip)
    v = p.validity
    assert np.all(np.asarray(v.rigid)) and not np.any(np.asarray(v.bottomed_out))
    checked = dict(static=0, dynamic=0, quad=0, band=0, gap=0.0, err_drive=0.0, err_brake=0.0)
    for i in range(BATCH):
        s, D, b = _lane_args(soil, wheel, i)
        W = float(load.W[i])
        W_max = ref.rigid_max_load(s["k_c"], s["k_phi"], s["n"], D, b)
        assert float(p.static.max_load[i]) == pytest.approx(W_max, rel=1e-12)
        if abs(W - W_max) > 1e-9 * W:
            assert bool(v.static_equilibrium[i]) == (W < W_max)
            checked["static"] += 1
        if bool(v.static_equilibrium[i]):
            z0 = ref.rigid_sinkage(W, s["k_c"], s["k_phi"], s["n"], D, b)
            assert float(p.static.z0[i]) == pytest.approx(z0, rel=1e-12)
            _check_dynamic_flag(p, soil, wheel, load, slip, i, checked)
    assert checked["static"] == BATCH
    _check_counts(checked)


def _dp_objective(soil, wheel, load, slip):
    p = jw.performance(soil, wheel, load, slip)
    keep = p.valid
    driving = keep & (slip >= 0)
    value = p.DP + p.T + 100.0 * p.z + p.R
    return jnp.sum(jnp.where(keep, value, 0.0)) + jnp.sum(jnp.where(driving, p.eta, 0.0)), keep


_value_and_grad = jax.value_and_grad(_dp_objective, argnums=(0, 1, 2, 3), has_aux=True)


@settings(max_examples=2, **SETTINGS)
@given(LANES_ST)
def test_gradients_finite_on_valid_results(designs):
    """Reverse-mode gradients (2 examples × 16 flexible designs × 3 slips) of DP, T, z, R, η with
    respect to every soil, wheel and load field and the slip are finite on valid lanes, λ = 0
    included (its NaN-safe square root: ``test_gradient_at_zero_rebound_is_finite``)."""
    soil, wheel, load, slip = _batch(designs, rigid=False)
    (value, keep), grads = _value_and_grad(soil, wheel, load, jnp.asarray(slip))
    keep = np.asarray(keep)
    assert np.isfinite(float(value)) and keep.sum() >= 4
    for path, g in jax.tree_util.tree_leaves_with_path(grads):
        # Fields left at their scalar default (the 3-D soil fields, grouser_height) get one
        # gradient summed over the batch: finite as a whole.
        g = np.broadcast_to(np.asarray(g), keep.shape)
        assert np.all(np.isfinite(g[keep])), (
            jax.tree_util.keystr(path),
            np.flatnonzero(~np.isfinite(g) & keep),
        )


# --- monotonicity ---------------------------------------------------------------------

DESIGNS_PER_ROW = BATCH // 4


def _rows(designs: list[dict], key: str, values: list[list[float]]) -> list[dict]:
    """Each design repeated 4 times with ``key`` set to its 4 sorted values (48 lanes)."""
    out = []
    for d, vals in zip(designs, values, strict=True):
        for x in sorted(vals):
            out.append({**d, key: x})
    return out


COHESIONLESS_ST = DESIGN_ST.map(lambda d: {**d, "soil": {**d["soil"], "c": 0.0, "a_1": 0.0}, "slip": 0.0})


@pytest.mark.parametrize("rigid", [False, True], ids=["flexible", "rigid"])
@settings(max_examples=5, **SETTINGS)
@given(
    designs=st.lists(COHESIONLESS_ST, min_size=DESIGNS_PER_ROW, max_size=DESIGNS_PER_ROW),
    slips=st.lists(
        st.lists(_floats(0.0, 1.0), min_size=4, max_size=4),
        min_size=DESIGNS_PER_ROW,
        max_size=DESIGNS_PER_ROW,
    ),
)
def test_drawbar_pull_rises_with_slip(rigid, designs, slips):
    """DP(s) is non-decreasing for driving slips 0 ≤ s ≤ 1 (5 examples × 12 designs × 4
    slips, each of flexible and rigid wheels) on cohesionless soils with a_1 = 0, except
    where the independent quadrature of eqs 13–15 at the library's θ_f falls as well.

    Not in general: with a_1 > 0 the stress peak θ_m = (a_0 + a_1 s) θ_f moves toward
    the entry with slip, and with c > 0 the shear lift reduces the sinkage and the
    cohesive thrust with it; both make DP fall with slip in ~10% of the published-range
    draws. On these soils too, where the shear is saturated (j ≫ k over the patch) H
    stops growing with slip, and the shear lift's small loss of sinkage makes H and DP
    fall, by ~1e-4 (e.g. φ = 45°, k = 16 mm, z = 0.9 r: DP 3826.51 → 3826.20 N from
    s = 0.16 to 0.99). That is the model's equations (the library agrees with the
    independent quadrature there, see also ``test_drawbar_pull_can_fall_with_slip``),
    not a bug; every fall is checked against the quadrature.
    """
    soil, wheel, load, slip = _batch(_rows(designs, "slip", slips), rigid=rigid)
    p = _np(jw.performance(soil, wheel, load, slip))
    DP = np.asarray(p.DP).reshape(DESIGNS_PER_ROW, 4)
    ok = np.asarray(p.valid).reshape(DESIGNS_PER_ROW, 4)
    rows = 0
    for i in range(DESIGNS_PER_ROW):
        lanes = 4 * i + np.flatnonzero(ok[i])
        if lanes.size < 2:
            continue
        rows += 1
        dp = DP[i][ok[i]]
        for j in np.flatnonzero(np.diff(dp) < -1e-9 * np.abs(dp).max()):
            # A fall: the independent H − R_c at both lanes (R_w is the static state's,
            # the same at every slip) falls by as much, to the 1e-6 of the forces' check.
            (h0, r0), (h1, r1) = (
                _reference_traction(p, soil, wheel, load, slip, k) for k in lanes[j : j + 2]
            )
            fall = (h1 - r1) - (h0 - r0)
            assert fall < 0 and abs(dp[j + 1] - dp[j] - fall) <= 1e-6 * (h0 + r0), (i, dp, fall)
    assert rows >= DESIGNS_PER_ROW // 6  # not vacuous (about half the random rows are valid)


def _reference_traction(p, soil, wheel, load, slip, k) -> tuple[float, float]:
    """(H, R_c) of lane ``k`` by the independent quadrature at the library's θ_f (and
    its static state), after checking F_z = W, H and R_c against the library to 1e-6."""
    s, D, b = _lane_args(soil, wheel, k)
    soil_t = tuple(s[f] for f in ("c", "phi", "k_c", "k_phi", "n", "k"))
    st_ = p.static
    tt, dt, lt = (
        (0.0, 0.0, 0.0)
        if bool(p.validity.rigid[k])
        else (float(st_.theta_t[k]), float(st_.delta_t[k]), float(st_.l_t[k]))
    )
    q = ref.patch_forces_quad(
        float(p.theta_f[k]), soil_t, s["lam"], s["a_0"], s["a_1"], D, b, tt, dt, lt, float(slip[k])
    )
    assert q["Fz"] == pytest.approx(float(load.W[k]), rel=1e-6), k
    assert q["H"] == pytest.approx(float(p.H[k]), rel=1e-6), k
    assert q["R_c"] == pytest.approx(float(p.R_c[k]), rel=1e-6), k
    return q["H"], q["R_c"]


def _loads_between(d: dict, fractions: list[float], rigid: bool) -> list[float] | None:
    """Loads spread over the range where the wheel has a static equilibrium on the branch
    under test (independent model): rigid, (0, W_max); flexible, (F_z0(0.5°), max F_z0)."""
    s = d["soil"]
    D, b = d["D"], d["D"] * d["b_over_D"]
    if rigid:
        lo, hi = 0.0, ref.rigid_max_load(s["k_c"], s["k_phi"], s["n"], D, b)
    else:
        r = ref.flexible_static(1.0, s["c"], s["phi"], s["k_c"], s["k_phi"], s["n"], D, b, d["P_w"])
        lo, hi = r["F_cut"], r["max_load"]
        if not hi > lo * (1 + 1e-3):
            return None  # rigid by the cut at every load it can carry
    return [lo + (hi - lo) * f for f in sorted(fractions)]


@pytest.mark.parametrize("rigid", [False, True], ids=["flexible", "rigid"])
@settings(max_examples=5, **SETTINGS)
@given(
    designs=st.lists(
        DESIGN_ST.map(lambda d: {**d, "slip": 0.2}), min_size=DESIGNS_PER_ROW, max_size=DESIGNS_PER_ROW
    ),
    fractions=st.lists(
        st.lists(_floats(0.01, 0.95), min_size=4, max_size=4),
        min_size=DESIGNS_PER_ROW,
        max_size=DESIGNS_PER_ROW,
    ),
)
def test_sinkage_rises_with_load(rigid, designs, fractions):
    """Static sinkage rises with the load W (5 examples × 12 designs × 4 loads each,
    spread over the loads the wheel can carry).

    Rigid wheels: static sinkage (Bekker's closed form) and the dynamic sinkage z at
    fixed slip (the smallest root of F_z = W moves up with W). Flexible wheels: the
    static sinkage z0 + δ_t within the flexible branch. Across the 0.5° rigid cut it
    jumps *down* (see ``test_static_sinkage_jumps_at_the_rigid_cut``).
    """
    rows_in = []
    for d, f in zip(designs, fractions, strict=True):
        loads = _loads_between(d, f, rigid)
        rows_in.append((d, loads if loads is not None else [d["W"]] * 4))
    lanes = [{**d, "W": W} for d, loads in rows_in for W in loads]
    soil, wheel, load, slip = _batch(lanes, rigid=rigid)
    p = _np(jw.performance(soil, wheel, load, slip))
    shape = (DESIGNS_PER_ROW, 4)
    W = np.asarray(load.W).reshape(shape)
    sink = (np.asarray(p.static.z0) + np.asarray(p.static.delta_t)).reshape(shape)
    feasible = np.asarray(p.static.feasible).reshape(shape)
    branch = np.asarray(p.static.rigid).reshape(shape) == rigid
    z = np.asarray(p.z).reshape(shape)
    answered = np.asarray(p.validity.static_equilibrium & p.validity.dynamic_equilibrium).reshape(shape)
    rows = 0
    for i in range(DESIGNS_PER_ROW):
        m = feasible[i] & branch[i]
        if m.sum() >= 2:
            rows += 1
            assert np.all(np.diff(sink[i][m]) >= 0), (i, W[i], sink[i])
        if rigid and answered[i].sum() >= 2:
            assert np.all(np.diff(z[i][answered[i]]) >= 0), (i, W[i], z[i])
    assert rows >= DESIGNS_PER_ROW // 6, rows  # not vacuous


# --- what the model genuinely does, pinned with the independent reference --------------


def _single(
    soil_kw: dict, D: float, b: float, W: float, slips: list[float], rigid: bool = True, P_w: float = 1e4
):
    """Evaluate one design at a few slips, padded to BATCH lanes (reuses the compiled call)."""
    designs = [
        dict(soil=soil_kw, D=D, b_over_D=b / D, P_w=P_w, h_over_r=0.5, k_e=7.0, W=W, slip=s) for s in slips
    ]
    designs += [designs[0]] * (BATCH - len(designs))
    soil, wheel, load, slip = _batch(designs, rigid=rigid)
    return _np(jw.performance(soil, wheel, load, slip))


def test_drawbar_pull_can_fall_with_slip():
    """Two published-range designs where DP falls as slip rises, and the independent
    quadrature of eqs 13–15 at the library's θ_f agrees: this is the model, not a bug."""
    cases = [
        # a_1 > 0, deep sinkage (z ≈ 0.9 r): the peak moves toward the entry, H falls.
        (
            dict(
                c=40569.2,
                phi=0.784553,
                k_c=17551.8,
                k_phi=86996.4,
                n=0.682188,
                k=0.0083776,
                lam=0.115247,
                a_0=0.392212,
                a_1=0.278076,
            ),
            0.285451,
            0.160602,
            2107.25,
            [0.0, 0.05],
        ),
        # a_1 = 0, c = 55 kPa: shear lift cuts the sinkage, the cohesive thrust falls with it.
        (
            dict(
                c=55162.8,
                phi=0.427551,
                k_c=33378.8,
                k_phi=91797.6,
                n=1.361248,
                k=0.0453937,
                lam=0.471726,
                a_0=0.461096,
                a_1=0.0,
            ),
            1.944251,
            1.903145,
            12.6212,
            [0.25, 0.30],
        ),
    ]
    for soil_kw, D, b, W, slips in cases:
        p = _single(soil_kw, D, b, W, slips)
        assert bool(p.valid[0]) and bool(p.valid[1])
        assert float(p.DP[1]) < float(p.DP[0]), (soil_kw, p.DP[:2])
        soil_t = tuple(soil_kw[k] for k in ("c", "phi", "k_c", "k_phi", "n", "k"))
        for j in range(2):
            q = ref.patch_forces_quad(
                float(p.theta_f[j]),
                soil_t,
                soil_kw["lam"],
                soil_kw["a_0"],
                soil_kw["a_1"],
                D,
                b,
                0.0,
                0.0,
                0.0,
                slips[j],
            )
            assert q["Fz"] == pytest.approx(W, rel=1e-6)
            assert q["H"] == pytest.approx(float(p.H[j]), rel=1e-6)
            assert q["R_c"] == pytest.approx(float(p.R_c[j]), rel=1e-6)
        dDP_ref = (q["H"] - q["R_c"]) - (float(p.H[0]) - float(p.R_c[0]))
        assert dDP_ref < 0


def test_static_sinkage_jumps_at_the_rigid_cut():
    """Across the 0.5° cut (Sec 3.1) the static sinkage is discontinuous in W.

    Below the cut the wheel is rigid (Bekker's sinkage with k = k_c/b + k_φ); just above
    it eq 4 gives z0 with k_c/l_t, l_t ≈ 2 r sin 0.5° ≪ b, so z0 is much smaller. The
    independent static model shows the same jump: it is the paper's rule, not a bug.
    """
    soil_kw = dict(c=1000.0, phi=0.6, k_c=5e4, k_phi=5e5, n=1.0, k=0.02, lam=0.1, a_0=0.4, a_1=0.1)
    D, b, P_w = 0.2, 0.1, 3e4
    args = (1000.0, 0.6, 5e4, 5e5, 1.0, D, b, P_w)
    F_cut = float(ref.static_load(ref.RIGID_CUT, *args))
    below, above = F_cut * (1 - 1e-3), F_cut * (1 + 1e-3)
    p = _single(soil_kw, D, b, below, [0.1], rigid=False, P_w=P_w)
    q = _single(soil_kw, D, b, above, [0.1], rigid=False, P_w=P_w)
    assert bool(p.static.rigid[0]) and not bool(q.static.rigid[0])
    z_below = float(p.static.z0[0] + p.static.delta_t[0])
    z_above = float(q.static.z0[0] + q.static.delta_t[0])
    z_below_ref = ref.rigid_sinkage(below, 5e4, 5e5, 1.0, D, b)
    r = ref.flexible_static(above, *args)
    z_above_ref = (P_w / (5e4 / (2 * (D / 2) * math.sin(r["theta_t"])) + 5e5)) + r["delta_t"]
    assert z_below == pytest.approx(z_below_ref, rel=1e-9)
    assert z_above == pytest.approx(z_above_ref, rel=1e-6)
    assert z_above < 0.5 * z_below  # a 0.2 % heavier load sinks the wheel less than half as deep


# --- edge cases the library once got wrong, held by regression tests -------------------


def test_static_equilibrium_near_max_load_is_found():
    """W = 133 N lies below the largest static load (135.75 N by the independent model),
    just under the narrow peak of F_z0 at l_t = b. A 32-point scan once stepped over it;
    the static scan now has 2 × 128 points split at that kink, and finds the root. That
    equilibrium's static sinkage z0 + δ_t (77 mm) is below the axle of this small wheel
    (r = 38.8 mm), so the state is reported infeasible for that reason, with max_load ≥ W."""

    soil = jw.Soil(
        c=1000.0,
        phi=math.radians(30),
        k_c=10698.73,
        k_phi=77925.62,
        n=0.919439,
        k=0.02,
        lam=0.1,
        a_0=0.4,
        a_1=0.1,
    )
    wheel = jw.Wheel(D=0.0775431, b=0.0219480, P_w=55363.24, h=0.03)  # h < r (h/r ≤ 1)
    r = ref.flexible_static(
        133.0, 1000.0, math.radians(30), 10698.73, 77925.62, 0.919439, 0.0775431, 0.0219480, 55363.24
    )
    # the reference finds the root (and, like the library, puts its sinkage below the axle)
    assert not r["rigid"] and math.isfinite(r["theta_t"]) and not r["feasible"]
    raw = jw.solve_static(soil, wheel, jw.Load(133.0), jw.ModelOptions())
    assert float(raw.delta_t) == pytest.approx(r["delta_t"], rel=1e-6)
    assert float(raw.z0) + float(raw.delta_t) > 0.0775431 / 2
    st_ = jw.static_state(soil, wheel, jw.Load(133.0))
    assert not bool(st_.feasible)
    assert float(st_.max_load) >= 133.0


def test_infeasible_rigid_by_cut_reports_the_load_it_can_carry():
    """A stiff wheel (P_w = 100 kPa) on soft soil is rigid by the cut; Bekker's sinkage
    exceeds r, so there is no static equilibrium, and max_load is the rigid wheel's."""
    soil = jw.paper_soil().replace(k_c=0.0, k_phi=2e4)
    st_ = jw.static_state(soil, jw.Wheel(D=0.2, b=0.1, P_w=1e5), jw.Load(49.05))
    assert bool(st_.rigid) and not bool(st_.feasible)
    assert float(st_.max_load) < 49.05


def test_gradient_at_zero_rebound_is_finite():
    """λ = 0 (no rebound) is valid input. For the paper's flexible wheel there is no rear
    arc (λz < δ_t for small λ), so ∂DP/∂λ = 0 exactly (once NaN, from the infinite
    derivative of √(λz) at λ = 0 multiplying a zero; now a safe square root)."""
    paper = dict(
        c=800.0, phi=math.radians(37.2), k_c=1.37e3, k_phi=8.14e5, n=1.0, k=0.02, lam=0.0, a_0=0.4, a_1=0.15
    )
    lane = dict(soil=paper, D=0.2, b_over_D=0.5, P_w=5000.0, h_over_r=0.5, k_e=7.0, W=49.05, slip=0.3)
    soil, wheel, load, slip = _batch([lane] * BATCH, rigid=False)  # the compiled batched gradient
    (_, keep), grads = _value_and_grad(soil, wheel, load, jnp.asarray(slip))
    assert np.all(np.asarray(keep))
    assert np.all(np.isfinite(np.asarray(grads[0].lam)))
    assert np.all(np.asarray(grads[0].lam) == 0.0)


def test_static_solve_returns_the_smallest_root():
    """F_z0(θ_t) − W changes sign at θ_t = 6.30°, 7.48° and 10.48° (a local maximum of
    F_z0 where l_t = b switches eq 4's L); the smallest root (docs/model.md) is 6.30°,
    δ_t = 4.65 mm. A 32-point scan (points at 5.9° and 8.7°, both below W) once
    returned the root at 10.48° (δ_t = 12.8 mm); the 2 × 128-point scan finds 6.30°."""
    kw = dict(
        c=0.5,
        phi=0.593412,
        k_c=37942.62,
        k_phi=94778.04,
        n=1.41925,
        k=0.0462731,
        lam=0.0,
        a_0=0.31061,
        a_1=0.0563149,
    )
    D, b, P_w, W = 1.5357536, 0.1802830, 10991.64, 850.578
    r = ref.flexible_static(W, kw["c"], kw["phi"], kw["k_c"], kw["k_phi"], kw["n"], D, b, P_w)
    assert r["delta_t"] == pytest.approx(4.65e-3, rel=1e-2)
    st_ = jw.static_state(jw.Soil(**kw), jw.Wheel(D=D, b=b, P_w=P_w), jw.Load(W))
    assert float(st_.delta_t) == pytest.approx(r["delta_t"], rel=1e-6)


def test_braking_quadrature_resolves_the_shear_reversal():
    """Braking (s = −0.65), rigid wheel D = 1.41 m, k = 7.8 mm: j changes sign inside the
    front arc and τ flips over Δθ ≈ k/r ≈ 0.01 rad. With one 24-point rule across the
    reversal F_z at the library's solution was 295.20 N by adaptive quadrature, not
    W = 293.75 N (once a strict xfail); the arc is now split at the zero of j
    (``front_shear_reversal``): 3e-7. The boundary layer of width ~k/r beside θ_j
    still limits it (nodes are not clustered there)."""
    kw = dict(
        c=40973.66,
        phi=0.2609907,
        k_c=1.5,
        k_phi=116393.0,
        n=1.244798,
        k=0.00776266,
        lam=0.0,
        a_0=0.37234,
        a_1=1e-5,
    )
    D, b, W, s = 1.4125375, 0.2553498, 293.7489, -0.6546362
    p = _single(kw, D, b, W, [s])
    soil_t = tuple(kw[k] for k in ("c", "phi", "k_c", "k_phi", "n", "k"))
    Fz = ref.vertical_force_quad(
        float(p.theta_f[0]), soil_t, kw["lam"], kw["a_0"], kw["a_1"], D, b, 0.0, 0.0, 0.0, s
    )
    assert Fz == pytest.approx(W, rel=1e-6)  # 3e-7 (split at θ_j); once 5e-3


def test_gradients_at_b_equal_to_D():
    """A valid flexible lane with b = D (the edge of b/D ≤ 1, found by the property test
    above): the gradients in D and b are finite. They were NaN: the static scan's kink
    angle arcsin(b/D) has an infinite derivative at b/D = 1 (``static.kink_angle``)."""
    soil_kw = dict(
        k_phi=1e5, a_1=0.0535, k=0.0297, n=1.52, k_c=2.00001, c=40173.0, a_0=0.459, lam=0.3, phi=0.633
    )
    lane = dict(soil=soil_kw, D=0.3025, b_over_D=1.0, P_w=2987.3, h_over_r=0.1507, k_e=1.0, W=1.0)
    soil, wheel, load, slip = _batch([{**lane, "slip": s} for s in (0.02, 0.3)], rigid=False)
    (value, keep), grads = _value_and_grad(soil, wheel, load, jnp.asarray(slip))
    assert np.all(np.asarray(keep)) and np.isfinite(float(value))
    g_D, g_b = np.asarray(grads[1].D), np.asarray(grads[1].b)
    assert np.all(np.isfinite(g_D)) and np.all(np.isfinite(g_b))
    # Against one-sided differences from inside b/D ≤ 1 (D up, b down), per lane.
    h = 1e-6 * lane["D"]
    f0 = np.asarray(_dp_lanes(soil, wheel, load, slip))
    fd_D = (np.asarray(_dp_lanes(soil, wheel.replace(D=wheel.D + h), load, slip)) - f0) / h
    fd_b = (f0 - np.asarray(_dp_lanes(soil, wheel.replace(b=wheel.b - h), load, slip))) / h
    np.testing.assert_allclose(g_D, fd_D, rtol=1e-4, atol=1e-6 * np.max(np.abs(fd_D)))
    np.testing.assert_allclose(g_b, fd_b, rtol=1e-4, atol=1e-6 * np.max(np.abs(fd_b)))


def _dp_lanes(soil, wheel, load, slip):
    """``_dp_objective``'s summand per lane (its gradient in a per-lane field is this
    lane's derivative)."""
    p = jw.performance(soil, wheel, load, slip)
    return p.DP + p.T + 100.0 * p.z + p.R + jnp.where(slip >= 0, p.eta, 0.0)
