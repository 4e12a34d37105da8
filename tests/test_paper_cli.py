"""``jaxwheel paper`` end to end on a reduced slip grid, its JSON schema, figures and report,
the stress-profile helper, and the claim-judging logic on synthetic numbers.

The command runs once per module (``--slip-step 0.25 --braking``: 5 driving and 4
braking slips); later calls of ``jw.sweep`` / ``jw.static_state`` / ``jw.performance``
with the same shapes reuse its compiled functions.
"""

from __future__ import annotations

import contextlib
import io
import json
import math

import numpy as np
import pytest

import jaxwheel as jw
from jaxwheel import cli, stress_profile
from jaxwheel.apps.paper import checks, claims, study
from jaxwheel.apps.paper.plots import FIGURES
from jaxwheel.apps.paper.study import SWEEP_FIELDS, PaperStudy, WheelCase

STEP = 0.25
DRIVING = [0.0, 0.25, 0.5, 0.75, 1.0]
BRAKING = [-1.0, -0.75, -0.5, -0.25]
STATIC_KEYS = {"delta_t", "l_t", "theta_t_deg", "z0", "rigid", "feasible", "bottomed_out", "note"}
SWEEP_KEYS = {
    "z",
    "z_flat",
    "DP",
    "T",
    "eta",
    "H",
    "R",
    "R_w",
    "R_c",
    "Fz",
    "theta_f",
    "theta_r",
    "theta_m",
    "valid",
}


def _run(argv):
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        rc = cli.main(argv)
    return rc, buf.getvalue()


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    json_path = out / "elsewhere" / "sweep.json"
    rc, text = _run(
        ["paper", "--out", str(out), "--slip-step", str(STEP), "--braking", "--json", str(json_path)]
    )
    assert rc == 0, text
    return out, text


def _no_nan(text: str):
    def refuse(name):
        raise AssertionError(f"JSON contains the non-standard constant {name}")

    return json.loads(text, parse_constant=refuse)


@pytest.fixture(scope="module")
def doc(run_dir):
    out, _ = run_dir
    assert not (out / "paper_sweep.json").exists()  # --json puts it elsewhere
    return _no_nan((out / "elsewhere" / "sweep.json").read_text(encoding="utf-8"))


def test_prints_progress_and_static_table(run_dir):
    _, text = run_dir
    for stage in ("static solve", "sweep", "stress profiles", "figures", "report"):
        assert f"jaxwheel paper: {stage}" in text
    assert "P_w [Pa]" in text and "δ_t [mm]" in text
    # every wheel has a table row, the infeasible one with its reason
    for p in ("1250", "2500", "5000", "10000"):
        assert any(line.split()[:1] == [p] for line in text.splitlines())
    assert "no static equilibrium" in text and "bottomed out" in text


def test_figures_are_nonempty_pngs(run_dir):
    import matplotlib.image as mpimg

    out, _ = run_dir
    for name in FIGURES:
        path = out / name
        data = path.read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n", name
        img = mpimg.imread(path)
        assert img.shape[0] > 200 and img.shape[1] > 200
        # not a blank canvas: a plot inks a good share of the pixels, in several colours
        rgb = img[::3, ::3, :3]
        inked = np.any(rgb < 0.9, axis=-1)
        assert inked.mean() > 0.02, name
        assert len({tuple(c) for c in np.round(rgb[inked], 1)}) > 5, name


def test_no_figures_writes_everything_else_alike(run_dir, tmp_path):
    """``--no-figures``: no PNG, and the same tables, CSV files and JSON values."""
    out, text = run_dir
    json_path = tmp_path / "sweep.json"
    argv = ["paper", "--out", str(tmp_path), "--slip-step", str(STEP), "--braking", "--json", str(json_path)]
    rc, lean = _run([*argv, "--no-figures"])
    assert rc == 0, lean
    assert not list(tmp_path.glob("*.png")) and "figures:" not in lean and "figures:" in text
    for name in ("static.csv", "sweep.csv"):
        assert (tmp_path / name).read_text() == (out / name).read_text(), name
    ours, theirs = (
        json.loads(json_path.read_text()),
        json.loads((out / "elsewhere" / "sweep.json").read_text()),
    )
    assert ours["meta"]["command"].endswith("--no-figures")
    ours["meta"].pop("command"), theirs["meta"].pop("command")
    assert ours == theirs
    assert (tmp_path / "paper_report.md").is_file()


def test_the_commands_figures_are_those_of_make_figures(run_dir, tmp_path):
    """The figures ``jaxwheel paper`` wrote are byte for byte those :func:`make_figures`
    draws from a study computed again: the drawing is deterministic."""
    from jaxwheel.apps.paper.plots import make_figures

    out, _ = run_dir
    again = study.run_study(slip_step=STEP, braking=True)
    files = make_figures(again, tmp_path)
    assert [p.name for p in files] == list(FIGURES)
    for name in FIGURES:
        assert (tmp_path / name).read_bytes() == (out / name).read_bytes(), name


def _check_value(v):
    assert v is None or (isinstance(v, float) and math.isfinite(v)), v


def _check_sweep_block(block, n):
    assert SWEEP_KEYS <= set(block), SWEEP_KEYS - set(block)
    for q in SWEEP_KEYS - {"valid"}:
        assert isinstance(block[q], list) and len(block[q]) == n, q
        for v in block[q]:
            _check_value(v)
    assert len(block["valid"]) == n and all(isinstance(v, bool) for v in block["valid"])
    assert isinstance(block["note"], str)


def test_json_schema(doc):
    assert doc["schema"] == "jaxwheel-sweep/1"
    assert isinstance(doc["meta"], dict)
    assert doc["meta"]["W_N"] == pytest.approx(5.0 * 9.81)
    assert doc["meta"]["torque"] == "paper"
    assert doc["P_w"] == [1250.0, 2500.0, 5000.0, 10000.0]
    assert doc["slip"] == pytest.approx(DRIVING, abs=1e-12)
    assert doc["slip_braking"] == pytest.approx(BRAKING, abs=1e-12)
    keys = {str(int(p)) for p in doc["P_w"]}
    assert set(doc["static"]) == keys and set(doc["sweep"]) == keys and set(doc["sweep_braking"]) == keys
    for k in keys:
        st = doc["static"][k]
        assert STATIC_KEYS <= set(st)
        for q in ("delta_t", "l_t", "theta_t_deg", "z0"):
            _check_value(st[q])
        assert isinstance(st["feasible"], bool) and isinstance(st["note"], str)
        _check_sweep_block(doc["sweep"][k], len(DRIVING))
        _check_sweep_block(doc["sweep_braking"][k], len(BRAKING))


def _to_np(values):
    return np.array([np.nan if v is None else v for v in values], float)


def _same(cli, lib, err_msg=""):
    # The CLI's study is one program compiled for latency (jaxwheel._compile), the
    # library's sweep another compiled for throughput: the same equations and solver
    # steps, different code generation, so the values agree to rounding (2e-16 seen),
    # not bit for bit. NaN (JSON null) must sit on the same lanes.
    np.testing.assert_allclose(cli, lib, rtol=1e-13, atol=0.0, equal_nan=True, err_msg=err_msg)


def test_json_values_are_the_library_values(doc):
    soil, _, load = jw.paper_case()
    wheel = jw.paper_wheel(np.asarray(jw.PAPER_PRESSURES))
    slips = np.asarray(BRAKING + DRIVING)
    out = jw.sweep(soil, wheel, load, slips)
    st = jw.static_state(soil, wheel, load)
    nb = len(BRAKING)
    for i, p in enumerate(jw.PAPER_PRESSURES):
        key = str(int(p))
        for q in SWEEP_FIELDS:
            lib = np.asarray(getattr(out, q))
            _same(_to_np(doc["sweep"][key][q]), lib[i, nb:], err_msg=f"{key} {q}")
            _same(_to_np(doc["sweep_braking"][key][q]), lib[i, :nb], err_msg=f"{key} {q}")
        assert doc["sweep"][key]["valid"] == [bool(v) for v in np.asarray(out.valid)[i, nb:]]
        static = doc["static"][key]
        _same(_to_np([static["delta_t"]]), np.asarray(st.delta_t)[i : i + 1])
        _same(_to_np([static["theta_t_deg"]]), np.degrees(np.asarray(st.theta_t))[i : i + 1])
    # one number spelled out: DP of the P_w = 5000 Pa wheel at s = 0.5
    np.testing.assert_allclose(doc["sweep"]["5000"]["DP"][2], float(out.DP[2, nb + 2]), rtol=1e-13)


def test_null_where_a_value_does_not_exist(doc):
    # P_w = 1250 Pa has no static equilibrium at g = 9.81 (max load ≈ 25 N < 49 N)
    st = doc["static"]["1250"]
    assert st["feasible"] is False
    assert st["delta_t"] is None and st["z0"] is None and st["theta_t_deg"] is None
    assert "no static equilibrium" in st["note"]
    sw = doc["sweep"]["1250"]
    assert all(v is None for q in SWEEP_KEYS - {"valid"} for v in sw[q])
    assert not any(sw["valid"]) and "no static equilibrium" in sw["note"]
    # η is a driving efficiency: null for every braking slip, with the reason
    for k in ("2500", "5000", "10000"):
        assert all(v is None for v in doc["sweep_braking"][k]["eta"])
        assert all(v is not None for v in doc["sweep_braking"][k]["DP"])
        assert "braking" in doc["sweep_braking"][k]["note"]
    # bottomed-out wheel: numbers exist but are flagged
    assert doc["static"]["2500"]["bottomed_out"] is True
    assert not any(doc["sweep"]["2500"]["valid"]) and "bottomed out" in doc["sweep"]["2500"]["note"]


def test_csv_files(run_dir):
    import csv

    out, _ = run_dir
    rows = list(csv.DictReader((out / "static.csv").read_text(encoding="utf-8").splitlines()))
    assert [r["P_w_Pa"] for r in rows] == ["1250", "2500", "5000", "10000"]
    assert rows[0]["delta_t_m"] == "" and "no static equilibrium" in rows[0]["note"]
    sweep = list(csv.DictReader((out / "sweep.csv").read_text(encoding="utf-8").splitlines()))
    assert len(sweep) == 4 * (len(DRIVING) + len(BRAKING))
    assert all(r["DP_N"] == "" for r in sweep if r["P_w_Pa"] == "1250")


def test_report_contains_verdicts(run_dir):
    out, text = run_dir
    report = (out / "paper_report.md").read_text(encoding="utf-8")
    table = [
        line for line in report.splitlines() if line.startswith("| ") and line.split("|")[1].strip().isdigit()
    ]
    verdict_rows = [
        r for r in table if any(v in r for v in ("holds", "does not hold", "cannot be evaluated"))
    ]
    assert len(verdict_rows) == len(claims.CLAIMS)
    assert "no static equilibrium" in report
    # the P_w = 1250 Pa claim needs numbers that do not exist
    assert "### 7. dp_lowest (4.2.2): cannot be evaluated" in report
    assert "report: 15 claims" in text


def _closed_trapezoid(th, f, hi):
    """Trapezoid rule over [th[0], hi]: a section's samples (half-open on the right) and
    its end value at ``hi`` extrapolated linearly from the last two, so the rule keeps its
    O(h²) error instead of losing the last interval (O(h))."""
    if hi > th[-1]:
        f_end = f[-1] + (f[-1] - f[-2]) * (hi - th[-1]) / (th[-1] - th[-2])
        th, f = np.append(th, hi), np.append(f, f_end)
    return np.trapezoid(f, th)


#: Closed-trapezoid integrals of the 6000-point profile against W and H: measured at most
#: 7.9e-9 (F_z) and 1.1e-8 (H), P_w = 10000 Pa; O(h²), 1.8e-7 at 1500 points.
PROFILE_TOL = 5e-8


def test_stress_profile_integrates_to_the_load(run_dir):
    """Independent check: trapezoid integrals of the profile reproduce F_z = W and H."""
    soil, wheels, load = jw.paper_case()
    for wheel in wheels[2:]:  # P_w = 5000 (no rear arc) and 10000 (rear arc in contact)
        prof = stress_profile(soil, wheel, load, 0.3, n_points=6000)
        assert prof.solved
        res = prof.result
        r, b = float(wheel.r), float(wheel.b)
        dt, lt = float(res.static.delta_t), float(res.static.l_t)
        Fz, H = 0.0, 0.0
        for code in np.unique(prof.section):
            sel = np.flatnonzero(prof.section == code)
            th, sg, ta = prof.theta[sel], prof.sigma[sel], prof.tau[sel]
            hi = (
                prof.theta[sel[-1] + 1] if sel[-1] + 1 < prof.theta.size else th[-1]
            )  # the next section's start
            if code == 1:  # flat: uniform σ_t over l_t, shear over x = (r − δ_t) tan θ
                assert np.ptp(sg) == 0.0
                Fz += sg[0] * b * lt
                H += (r - dt) * b * _closed_trapezoid(th, ta / np.cos(th) ** 2, hi)
            else:
                Fz += r * b * _closed_trapezoid(th, ta * np.sin(th) + sg * np.cos(th), hi)
                extra = -sg * np.sin(th) if code == 0 else 0.0
                H += r * b * _closed_trapezoid(th, ta * np.cos(th) + extra, hi)
        assert Fz == pytest.approx(float(load.W), rel=PROFILE_TOL)
        assert H == pytest.approx(float(res.H), rel=PROFILE_TOL)
        assert prof.theta[0] == pytest.approx(prof.theta_r if prof.has_rear_arc else -prof.theta_t)
        assert prof.theta[-1] == pytest.approx(prof.theta_f)
    unsolved = stress_profile(soil, wheels[0], load, 0.3)
    assert not unsolved.solved and "no static equilibrium" in unsolved.result.validity.reasons()[0]


def test_stress_profile_from_a_sweep_lane_matches_a_fresh_solve(run_dir):
    import jax

    soil, wheels, load = jw.paper_case()
    wheel = jw.paper_wheel(np.asarray(jw.PAPER_PRESSURES))
    out = jw.sweep(soil, wheel, load, np.asarray(BRAKING + DRIVING))
    k = len(BRAKING) + 1  # s = 0.25
    lane = jax.tree_util.tree_map(lambda x: x[2, k], out)
    from_lane = stress_profile(soil, wheels[2], load, 0.25, result=lane)
    fresh = stress_profile(soil, wheels[2], load, 0.25)
    np.testing.assert_allclose(from_lane.sigma, fresh.sigma, rtol=1e-10)
    np.testing.assert_allclose(from_lane.tau, fresh.tau, rtol=1e-10, atol=1e-9)
    with pytest.raises(ValueError, match="slip"):
        stress_profile(soil, wheels[2], load, 0.5, result=lane)


@pytest.mark.parametrize(
    "argv, fragment",
    [
        (["--gravity", "jupiterx"], "gravity"),
        (["--slip-step", "0.3"], "slip step"),
        (["--stress-slip", "1.5"], "--stress-slip"),
    ],
)
def test_bad_input_is_a_one_line_error(tmp_path, capsys, argv, fragment):
    rc = cli.main(["paper", "--out", str(tmp_path / "x"), *argv])
    err = capsys.readouterr().err
    assert rc == 2 and fragment in err and len(err.strip().splitlines()) == 1


def test_help_explains_units():
    parser = cli.build_parser()
    sub = next(a for a in parser._actions if a.dest == "command").choices["paper"]
    text = sub.format_help()
    for unit in ("m/s²", "[mm]", "[N]", "[kPa]", "[deg]", "[%]", "Pa"):
        assert unit in text, unit


# ---------------------------------------------------------------------------------------
# The judging logic on synthetic numbers (no model involved): verdicts must follow.


def _case(p, dp=None, z=None, T=None, eta=None, R_w=0.0, feasible=True, rigid=False, delta_t=1e-3, n=5):
    nan = np.full(n, np.nan)
    sweep = {q: nan.copy() for q in SWEEP_FIELDS}
    if feasible:
        for q, v in (("DP", dp), ("z", z), ("T", T), ("eta", eta)):
            sweep[q] = np.asarray(v if v is not None else np.linspace(1.0, 2.0, n), float)
        sweep["z_flat"] = sweep["z"] - delta_t
        sweep["R_w"] = np.full(n, R_w)
    flags = {f: np.zeros(n, bool) for f in study.FLAG_FIELDS}
    flags["static_equilibrium"][:] = feasible
    flags["dynamic_equilibrium"][:] = True
    static = {
        "delta_t": delta_t if feasible else np.nan,
        "l_t": 0.01,
        "theta_t_deg": 0.0 if rigid else 5.0,
        "z0": 0.01,
        "max_load": 100.0 if feasible else 20.0,
        "rigid": rigid,
        "feasible": feasible,
        "bottomed_out": False,
    }
    return WheelCase(p, static, sweep, flags, np.full(n, feasible), None, None, None, None)


def _study(cases, n=5):
    return PaperStudy(
        cases=cases,
        slip=np.linspace(0.0, 1.0, n),
        slip_braking=np.zeros(0),
        gravity=9.81,
        W=49.05,
        options=jw.ModelOptions(),
        stress_slip=0.3,
        wheel_params={"D": 0.2, "b": 0.1, "h": 0.05, "k_e": 7.0},
        soil_params={},
        timings={},
    )


def test_verdicts_follow_from_the_numbers():
    up = np.linspace(1.0, 5.0, 5)
    good = _study([_case(p, dp=up * k) for k, p in enumerate(jw.PAPER_PRESSURES, 1)])
    assert claims.claim_dp_slip(good).verdict == checks.HOLDS
    dips = [_case(p, dp=up) for p in jw.PAPER_PRESSURES]
    dips[1] = _case(2500.0, dp=[1.0, 2.0, 1.5, 3.0, 4.0])
    assert claims.claim_dp_slip(_study(dips)).verdict == checks.FAILS
    missing = [_case(p, dp=up) for p in jw.PAPER_PRESSURES]
    missing[0] = _case(1250.0, feasible=False)
    claim = claims.claim_dp_slip(_study(missing))
    assert claim.verdict == checks.UNKNOWN and "no static equilibrium" in claim.summary

    # P_w = 2500 best at every slip → holds; beaten once → does not hold
    cases = [_case(p, dp=up) for p in jw.PAPER_PRESSURES]
    cases[1] = _case(2500.0, dp=up + 1.0)
    assert claims.claim_dp_max(_study(cases)).verdict == checks.HOLDS
    cases[2] = _case(5000.0, dp=[1.0, 2.0, 3.0, 10.0, 5.0])
    assert "s = 0.75" in claims.claim_dp_max(_study(cases)).summary

    # η peaks: 30 % at s = 0.25 for both → holds; 36 % → does not hold
    eta = np.array([0.0, 0.30, 0.2, 0.1, 0.0])
    cases = [_case(p, eta=eta) for p in jw.PAPER_PRESSURES]
    assert claims.claim_eta_peaks(_study(cases)).verdict == checks.HOLDS
    cases[3] = _case(10000.0, eta=eta * 1.2)
    assert claims.claim_eta_peaks(_study(cases)).verdict == checks.FAILS

    # sinkage: rigid wheel rising, others constant → holds
    cases = [_case(p, z=np.full(5, 0.01)) for p in jw.PAPER_PRESSURES[:3]]
    cases.append(_case(10000.0, z=np.linspace(0.010, 0.012, 5)))
    assert claims.claim_sinkage_slip(_study(cases)).verdict == checks.HOLDS
    cases[0] = _case(1250.0, z=np.linspace(0.010, 0.012, 5))  # 20 % range: not constant
    assert claims.claim_sinkage_slip(_study(cases)).verdict == checks.FAILS


def test_rigid_claim_uses_the_rigid_flag():
    cases = [_case(p) for p in jw.PAPER_PRESSURES[:3]] + [_case(10000.0, rigid=True, delta_t=0.0)]
    assert claims.claim_rigid(_study(cases)).verdict == checks.HOLDS
    cases[3] = _case(10000.0, rigid=False, delta_t=1e-5)
    claim = claims.claim_rigid(_study(cases))
    assert claim.verdict == checks.FAILS and "θ_t" in claim.summary


def _layout_faults(fig) -> list[str]:
    """What of a drawn figure leaves the canvas or runs into another part: the figure's
    tight box (every label, title, legend and text) against the canvas, and the panels'
    tight boxes (each with its tick labels, labels, title and legend), the title above
    all and the figure's legends against each other."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from jaxwheel.apps.paper.plots import DPI

    fig.set_dpi(DPI)  # as saved
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    renderer = canvas.get_renderer()
    w, h = fig.get_size_inches()
    box = fig.get_tightbbox(renderer)  # inches
    tol = 0.01
    faults = []
    if box.x0 < -tol or box.y0 < -tol or box.x1 > w + tol or box.y1 > h + tol:
        faults.append(f"drawn parts {box} leave the {w} × {h} in canvas")
    parts = [(f"panel {i}", ax.get_tightbbox(renderer)) for i, ax in enumerate(fig.axes) if ax.get_visible()]
    if fig._suptitle is not None:
        parts.append(("title", fig._suptitle.get_window_extent(renderer)))
    parts += [(f"figure legend {i}", leg.get_window_extent(renderer)) for i, leg in enumerate(fig.legends)]
    for i, (name_a, a) in enumerate(parts):
        for name_b, b in parts[i + 1 :]:
            if a.overlaps(b):
                faults.append(f"{name_a} {a} runs into {name_b} {b}")
    return faults


@pytest.mark.parametrize("gravity", ["earth", "moon"])
def test_figure_layout_keeps_every_part_on_the_canvas_and_apart(monkeypatch, gravity):
    """The figures' fixed margins (plots._figure) hold what the study puts in them: on
    Earth (a wheel without equilibrium, a bottomed-out one, η > 1 circles) and on the
    Moon (every wheel solved), braking slips included, nothing leaves the canvas and no
    panel's labels, title or legend run into another's."""
    from jaxwheel.apps.paper import plots

    drawn = {}
    monkeypatch.setattr(plots, "_save", lambda fig, path: drawn.__setitem__(path.name, fig))
    result = study.run_study(slip_step=STEP, braking=True, gravity=gravity)
    plots.make_figures(result, "unused")
    assert sorted(drawn) == sorted(FIGURES)
    faults = {name: _layout_faults(fig) for name, fig in drawn.items()}
    assert not any(faults.values()), faults
