"""The golden optima and the golden paper report against the SciPy reference (no golden as truth).

``tests/golden/`` holds files the code wrote (regression guards, test_golden_outputs.py).
Here their numbers are recomputed without the code that wrote them, from
``benchmarks/scipy_reference.py`` (adaptive quadrature and Brent roots, no jaxwheel
import), with the case and options each file records (not today's CLI defaults):

* ``opt_drawbar_paper.json`` (η at DP = 10 N, torque ``paper``): the operating slip is
  the smallest root of DP(s) = DP_req (scan, then brentq); the bottomed-out boundary
  P_b (δ_t(P_b) = h) by brentq in P_w; on a grid of admissible P_w ∈ [P_b, P_max] η*(P_w)
  never exceeds the optimum, so P_w_opt sits on P_b; the gradient against central
  differences of η*(P_w); the margins from their definitions (optimize/_constraints.py),
  max_load as the maximum of F_z0(θ_t) over θ_t ∈ [0.5°, 90°] (bounded Brent).
* ``opt_tread.json`` (η at s = 0.2, torque ``tread``): a grid over the bounds, then Brent
  on the best cell; the margins and the (zero) gradient by central differences.
* ``paper/paper_report.md``: the verdicts and the numbers quoted in the details of eight
  claims, judged here from the reference's numbers with the report's printed rules.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
from scipy import optimize

import jaxwheel as jw
from benchmarks import scipy_reference as spref
from benchmarks.common import RIGID_CUT, SOIL_FIELDS, Options

GOLDEN = Path(__file__).parent / "golden"
SOIL = {f: float(getattr(jw.paper_soil(), f)) for f in SOIL_FIELDS}


#: quad's roundoff notes at the reference's 1e-12 tolerance.
pytestmark = pytest.mark.filterwarnings("ignore::scipy.integrate.IntegrationWarning")


def _wheel(case: dict, P_w: float) -> dict:
    w = case["wheel"]
    if "D" in w:  # the wheel record of a jaxwheel-optimum/2 file
        return dict(D=w["D"], b=w["b"], h=w["h"], k_e=w["k_e"], P_w=P_w, rigid=False)
    return dict(D=w["D_m"], b=w["b_m"], h=w["h_m"], k_e=w["k_e"], P_w=P_w, rigid=False)


def _case_of(g: dict) -> tuple[dict, float, Options]:
    """The wheel, the load W [N] and the readings a golden optimum records."""
    r = g["readings"]
    return {"wheel": g["wheel"]}, g["case"]["load"]["W_N"], Options(torque=r["torque"], braking=r["braking"])


def _max_load(wheel: dict) -> float:
    """max over θ_t ∈ [0.5°, 90°] of F_z0(θ_t): a 2001-point scan, then bounded Brent."""
    ts = np.linspace(RIGID_CUT, math.pi / 2, 2001)
    k = int(np.argmax([spref.static_load(t, SOIL, wheel) for t in ts]))
    lo, hi = ts[max(k - 1, 0)], ts[min(k + 1, ts.size - 1)]
    res = optimize.minimize_scalar(
        lambda t: -spref.static_load(t, SOIL, wheel),
        bounds=(lo, hi),
        method="bounded",
        options={"xatol": 1e-12},
    )
    return -float(res.fun)


def _first_root(f, n: int = 17) -> float:
    """Smallest s ∈ [0, 1] with f(s) = 0, f rising through it: a scan, then brentq."""
    ss = np.linspace(0.0, 1.0, n)
    fs = [f(s) for s in ss]
    i = next(i for i, v in enumerate(fs) if v >= 0)
    return 0.0 if i == 0 else optimize.brentq(f, ss[i - 1], ss[i], xtol=1e-15, rtol=1e-15)


def _golden(name: str) -> dict:
    return json.loads((GOLDEN / name).read_text(encoding="utf-8"))


def _dp_required(g: dict) -> float:
    return float(re.search(r"DP = ([0-9.eE+-]+) N", g["objective_description"]).group(1))


class _Drawbar:
    """η at the smallest slip with DP = DP_req, for the case of a golden optimum."""

    def __init__(self, g: dict):
        self.case, self.W, self.opts = _case_of(g)
        self.dp = _dp_required(g)

    def state(self, P_w: float):
        w = _wheel(self.case, P_w)
        st = spref.solve_static(SOIL, w, self.W, self.opts)
        perf = lambda s: spref.performance(SOIL, w, self.W, s, self.opts, static=st)  # noqa: E731
        s_star = _first_root(lambda s: perf(s)["DP"] - self.dp)
        return w, st, s_star, perf

    def eta(self, P_w: float) -> float:
        _, _, s_star, perf = self.state(P_w)
        return perf(s_star)["eta"]


def test_drawbar_optimum_sits_on_the_bottoming_boundary():
    g = _golden("opt_drawbar_paper.json")
    assert g["objective_name"] == "eta_at_drawbar" and g["active_constraints"] == ["bottomed_out"]
    ref = _Drawbar(g)
    P = g["P_w_opt"]
    w, st, s_star, perf = ref.state(P)
    p = perf(s_star)
    # Operating point: measured |Δs*| = 2.5e-16, |Δη| = 2.4e-15.
    assert abs(s_star - g["operating_slip"]) < 1e-12
    assert p["dynamic_equilibrium"] and abs(p["DP"] - ref.dp) < 1e-10
    assert abs(p["eta"] - g["eta"]) < 1e-12
    # The boundary δ_t(P_b) = h; the optimum is admissible and on it (measured P − P_b = 0.0027 Pa).
    P_b = optimize.brentq(
        lambda x: spref.solve_static(SOIL, _wheel(ref.case, x), ref.W, ref.opts)["delta_t"] - w["h"],
        0.9 * P,  # a bracket brentq checks (a sign change); below ~0.5 P no static equilibrium
        1.1 * P,
        xtol=1e-10,
        rtol=1e-15,
    )
    assert 0.0 <= P - P_b < 1e-5 * P_b, (P, P_b)
    # Brute force: η* on admissible P_w never beats the optimum, and falls away from it.
    lo, hi = g["bounds"]["P_w"]
    assert lo < P_b
    grid = np.geomspace(P_b, hi, 10)[1:]
    etas = np.array([ref.eta(x) for x in grid])
    assert np.all(etas < g["eta"] - 1e-3), etas
    # Gradient: central differences (h = 0.1 Pa) of η*(P_w); measured rel. difference 9e-8.
    h = 0.1
    fd = (ref.eta(P + h) - ref.eta(P - h)) / (2 * h)
    assert fd == pytest.approx(g["gradient"]["P_w"], rel=1e-6)
    # Margins from their definitions.
    m = g["margins"]
    assert m["bottomed_out"] == pytest.approx((w["h"] - st["delta_t"]) / w["h"], rel=1e-6, abs=1e-12)
    assert m["eta_exceeds_one"] == pytest.approx(1.0 - p["eta"], abs=1e-12)
    assert m["drawbar_reachable"] == pytest.approx((perf(1.0)["DP"] - ref.dp) / ref.W, abs=1e-12)
    assert m["dynamic_equilibrium"] == 1.0
    _assert_static_margin(m, _max_load(w), ref.W)


def _assert_static_margin(m: dict, max_load: float, W: float) -> None:
    """The library's max_load is the best of a 2 × 128-point θ_t scan: at most the true
    maximum, below it by the scan's resolution (measured 3.2e-6 and 2.1e-6 of W)."""
    true_margin = (max_load - W) / W
    assert 0.0 <= true_margin - m["static_equilibrium"] < 3e-5, (true_margin, m["static_equilibrium"])


def test_slip_optimum_is_the_grid_and_brent_maximum():
    g = _golden("opt_tread.json")
    assert g["objective_name"] == "eta_at_slip" and g["active_constraints"] == []
    (case, W, opts), s = _case_of(g), g["operating_slip"]

    def point(P_w):
        w = _wheel(case, P_w)
        st = spref.solve_static(SOIL, w, W, opts)
        return w, st, spref.performance(SOIL, w, W, s, opts, static=st)

    def admissible_eta(P_w):
        w, st, p = point(P_w)
        ok = st["feasible"] and st["delta_t"] <= w["h"] and p["dynamic_equilibrium"] and p["eta"] <= 1
        return p["eta"] if ok else -math.inf

    grid = np.geomspace(*g["bounds"]["P_w"], 24)
    etas = np.array([admissible_eta(x) for x in grid])
    k = int(np.argmax(etas))
    assert 0 < k < grid.size - 1  # an interior optimum
    cell = tuple(grid[k - 1 : k + 2])
    best = optimize.minimize_scalar(lambda x: -admissible_eta(x), bracket=cell, tol=1e-10)
    # A flat optimum (η'' ≈ −2.7e-8 1/Pa²): measured |ΔP_w| = 0.018 Pa, the golden η below
    # the reference's maximum by 4.4e-12.
    assert g["P_w_opt"] == pytest.approx(best.x, abs=0.5)
    assert 0.0 <= -best.fun - g["eta"] < 1e-10
    w, st, p = point(g["P_w_opt"])
    assert g["eta"] == pytest.approx(p["eta"], abs=1e-12)
    # Gradient ≈ 0 up to cancellation: central differences (h = 1 Pa), measured |Δ| = 2.6e-13 1/Pa.
    fd = (point(g["P_w_opt"] + 1.0)[2]["eta"] - point(g["P_w_opt"] - 1.0)[2]["eta"]) / 2.0
    assert abs(fd - g["gradient"]["P_w"]) < 5e-12, (fd, g["gradient"]["P_w"])
    m = g["margins"]
    assert m["bottomed_out"] == pytest.approx((w["h"] - st["delta_t"]) / w["h"], abs=1e-12)
    assert m["eta_exceeds_one"] == pytest.approx(1.0 - p["eta"], abs=1e-12)
    # EtaAtSlip has no pull to reach: its margin is W/W by definition.
    assert m["drawbar_reachable"] == 1.0 and m["dynamic_equilibrium"] == 1.0
    _assert_static_margin(m, _max_load(w), W)


# --------------------------------------------------------------------------- the paper report

REPORT = GOLDEN / "paper" / "paper_report.md"
STATUS = {"holds": True, "fails": False, "n/a": None}
TIE = 1e-9  # the report's printed rule: differences below 1e-9 (SI) are ties
NUMBER = re.compile(r"-?\d+(?:\.\d+)?(?:e[-+]?\d+)?")


def _report() -> tuple[dict, dict]:
    """The run's settings (from the report's command and run lines) and, per claim key,
    (verdict, [(status, check text, detail)])."""
    text = REPORT.read_text(encoding="utf-8")
    command = re.search(r"Generated by `jaxwheel paper ([^`]*)`", text).group(1)
    flags = dict(re.findall(r"--([a-z-]+) (\S+)", command))
    run = {
        "torque": flags["torque"],
        "braking": flags["braking-model"],
        "step": float(flags["slip-step"]),
        "W": float(re.search(r"W = [0-9.]+ kg × g = ([0-9.]+) N", text).group(1)),
    }
    claims = {}
    for block in text.split("\n### ")[1:]:
        head, *lines = block.split("\n")
        key, verdict = re.match(r"\d+\. (\w+) \([0-9.]+\): (.+)$", head).groups()
        checks = []
        for line in lines:
            m = re.match(r"- \*\*(holds|fails|n/a)\*\*: (.+?) — (.+)$", line)
            if m:
                checks.append((STATUS[m.group(1)], m.group(2), m.group(3)))
        claims[key] = (verdict, checks)
    return run, claims


@pytest.fixture(scope="module")
def reference():
    """The report's run recomputed by the SciPy reference: per P_w, the static state,
    max_load and the sweep over the report's slip grid (numpy arrays per quantity)."""
    run, claims = _report()
    opts = Options(torque=run["torque"], braking=run["braking"])
    slips = np.round(np.arange(0.0, 1.0 + 1e-12, run["step"]), 12)
    case = {"wheel": {"D_m": 0.2, "b_m": 0.1, "h_m": 0.05, "k_e": 7.0}}  # Table 2
    wheels = {}
    for P in jw.PAPER_PRESSURES:
        w = _wheel(case, float(P))
        st = spref.solve_static(SOIL, w, run["W"], opts)
        rows = [spref.performance(SOIL, w, run["W"], float(s), opts, static=st) for s in slips]
        sweep = {q: np.array([r[q] for r in rows]) for q in ("z", "DP", "T", "eta", "R_w")}
        wheels[float(P)] = dict(static=st, max_load=_max_load(w), sweep=sweep, h=w["h"])
    return run, claims, slips, wheels


def _verdict(statuses) -> str:
    """The report's printed rule: a failed check refutes; else a missing one leaves it open."""
    if any(s is not None and not s for s in statuses):
        return "does not hold"
    return "cannot be evaluated" if any(s is None for s in statuses) else "holds"


def _assert_quoted(detail: str, values) -> None:
    """The numbers of a check's detail, in order, equal ``values`` to half a unit of their
    last printed digit (the report rounds; the reference agrees with the library to ~1e-10)."""
    printed = NUMBER.findall(detail)
    assert len(printed) == len(values), (detail, values)
    for text, v in zip(printed, values, strict=True):
        decimals = len(text.split(".")[1].split("e")[0]) if "." in text else 0
        unit = 10.0 ** (-decimals) * (10.0 ** int(text.split("e")[1]) if "e" in text else 1.0)
        sig = abs(float(text))  # %g-style: a few significant digits of a small number
        assert abs(float(text) - v) <= 0.5 * unit + 1e-9 * max(sig, 1.0), (detail, text, v)


def _judge(ref, key):
    """The report's check list of claim ``key`` and the reference's statuses and numbers."""
    run, claims, slips, wheels = ref
    verdict, checks = claims[key]
    return verdict, checks, slips, wheels, run


def test_report_static_and_drawbar_claims(reference):
    verdict, checks, slips, wh, run = _judge(reference, "deflection")
    assert not wh[1250.0]["static"]["feasible"]  # 1250 Pa: no static equilibrium at W
    assert wh[1250.0]["max_load"] < run["W"]
    d = {P: wh[P]["static"]["delta_t"] for P in (2500.0, 5000.0, 10000.0)}
    expect = [None, d[2500.0] - d[5000.0] > TIE, d[5000.0] - d[10000.0] > TIE]
    assert [c[0] for c in checks] == expect and verdict == _verdict(expect)
    _assert_quoted(checks[0][2], [1250, 25.1, 49.05])
    assert abs(wh[1250.0]["max_load"] - 25.1) < 0.05
    _assert_quoted(checks[1][2], [1e3 * d[2500.0], 1e3 * d[5000.0]])
    _assert_quoted(checks[2][2], [1e3 * d[5000.0], 1e3 * d[10000.0]])

    verdict, checks, *_ = _judge(reference, "rigid")
    th = {P: math.degrees(wh[P]["static"]["theta_t"]) for P in (2500.0, 5000.0, 10000.0)}
    expect = [
        th[10000.0] < math.degrees(RIGID_CUT),
        d[10000.0] < 0.5e-3,
        None,
        th[2500.0] >= math.degrees(RIGID_CUT),
        th[5000.0] >= math.degrees(RIGID_CUT),
    ]
    assert [c[0] for c in checks] == expect and verdict == _verdict(expect) == "does not hold"
    _assert_quoted(checks[0][2], [th[10000.0], 1e3 * d[10000.0]])
    _assert_quoted(checks[3][2], [th[2500.0]])

    verdict, checks, *_ = _judge(reference, "dp_positive")
    dp = {P: wh[P]["sweep"]["DP"] for P in (2500.0, 5000.0, 10000.0)}
    expect = [bool(np.all(dp[P] > TIE)) for P in (2500.0, 5000.0)]
    assert [c[0] for c in checks] == expect and verdict == _verdict(expect)
    k = int(np.argmin(dp[2500.0]))
    _assert_quoted(checks[0][2], [0, slips[k], dp[2500.0][k], slips[k]])  # "DP ≤ 0 at s = …"
    _assert_quoted(checks[1][2], [dp[5000.0].min(), slips[int(np.argmin(dp[5000.0]))]])

    verdict, checks, *_ = _judge(reference, "dp_slip")
    expect = [None] + [
        bool(np.all(np.diff(dp[P]) > -TIE) and dp[P][-1] - dp[P][0] > TIE) for P in (2500.0, 5000.0, 10000.0)
    ]
    assert [c[0] for c in checks] == expect and verdict == _verdict(expect)
    for c, P in zip(checks[1:], (2500.0, 5000.0, 10000.0), strict=True):
        _assert_quoted(c[2], [dp[P][0], 0, dp[P][-1], 1])

    verdict, checks, *_ = _judge(reference, "rw_small")
    rw = {P: wh[P]["sweep"]["R_w"][0] for P in (2500.0, 5000.0)}
    expect = [abs(rw[P]) < 0.1 * run["W"] for P in (2500.0, 5000.0)]
    assert [c[0] for c in checks] == expect and verdict == _verdict(expect) == "does not hold"
    for c, P in zip(checks, (2500.0, 5000.0), strict=True):
        _assert_quoted(c[2], [rw[P]])


def test_report_torque_and_efficiency_claims(reference):
    verdict, checks, slips, wh, run = _judge(reference, "torque_rigid_lowest")
    T = {P: wh[P]["sweep"]["T"] for P in (2500.0, 5000.0, 10000.0)}
    over = slips > 0.3 + TIE
    fails = {P: over & ~(T[10000.0] - T[P] < -TIE) for P in (2500.0, 5000.0)}
    expect = [None] + [not fails[P].any() for P in (2500.0, 5000.0)]
    assert [c[0] for c in checks] == expect and verdict == _verdict(expect) == "does not hold"
    bad = np.flatnonzero(fails[2500.0])
    k = bad[0]
    _assert_quoted(checks[1][2], [slips[bad[0]], slips[bad[-1]], slips[k], T[10000.0][k], T[2500.0][k]])

    verdict, checks, *_ = _judge(reference, "eta_max")
    eta = {P: wh[P]["sweep"]["eta"] for P in (2500.0, 5000.0, 10000.0)}
    fails = {P: ~(eta[2500.0] - eta[P] > -TIE) for P in (5000.0, 10000.0)}
    expect = [None] + [not fails[P].any() for P in (5000.0, 10000.0)]
    assert [c[0] for c in checks] == expect and verdict == _verdict(expect) == "does not hold"
    for c, P in zip(checks[1:], (5000.0, 10000.0), strict=True):
        bad = np.flatnonzero(fails[P])
        k = bad[0]
        values = [slips[bad[0]]] + ([slips[bad[-1]]] if bad.size > 1 else [])
        _assert_quoted(c[2], values + [slips[k], 100 * eta[2500.0][k], 100 * eta[P][k]])

    verdict, checks, *_ = _judge(reference, "eta_peaks")
    e = eta[10000.0]
    k = int(np.argmax(e))
    expect = [None, None, bool(0.25 <= e[k] < 0.35), bool(0.25 - TIE <= slips[k] <= 0.45 + TIE), None]
    assert [c[0] for c in checks] == expect and verdict == _verdict(expect)
    _assert_quoted(checks[2][2], [100 * e[k]])
    _assert_quoted(checks[3][2], [slips[k]])
