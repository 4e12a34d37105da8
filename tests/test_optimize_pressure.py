"""The P_w search (optimize.optimal_pressure) against brute force, on constraints, and
without retracing.

References are dense grids of 400 log-spaced pressures of the same objective (case A's
grid comes from the public jw.performance, independent of optimize/; the others are
evaluated where the maximum lies: every 20th point, then every point between the coarse
best's neighbours), a 2-D grid for the joint search, and central finite differences for
the implicit gradient. Compilations
are shared: every tread-torque η-at-slip run below reuses one compiled evaluator and
one compiled optimiser step.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from jaxwheel.optimize import (
    EtaAtDrawbar,
    EtaAtSlip,
    MeanEtaOverBand,
    _evaluation,
    objective_curve,
    optimal_design,
    optimal_pressure,
)

import jaxwheel as jw

BOUNDS = (1.0e3, 2.0e4)
GRID = np.geomspace(*BOUNDS, 400)
GRID_STEP = GRID[1] / GRID[0] - 1.0  # relative spacing of the reference grid
TREAD = jw.ModelOptions(torque="tread")
PAPER = jw.ModelOptions(torque="paper")


def soft_soil() -> jw.Soil:
    """Table 2's soil made softer and less cohesive (half k_φ, half c): a second soil."""
    s = jw.paper_soil()
    return dataclasses.replace(s, k_phi=0.5 * s.k_phi, c=400.0)


def load_of(gravity: str) -> jw.Load:
    return jw.Load.from_mass(5.0, gravity)


def grid_best(curve) -> tuple[int, float]:
    value = np.where(curve["admissible"], curve["eta"], -np.inf)
    j = int(np.argmax(value))
    return j, float(value[j])


COARSE = 20  # the dense grid's coarse pass: every 20th pressure (and the upper bound)


def dense_grid_near_best(soil, wheel, load, objective, options):
    """objective_curve on GRID where its maximum lies: ``(curve, j)``, the curve on
    GRID[lo:hi] and the index of its best admissible point in it.

    The coarse pass (every COARSE-th pressure) must rise then fall over its admissible
    points (asserted); the dense maximum then lies between the coarse best's neighbours,
    and that window of GRID is evaluated in full: the 400-point reference at a sixth of
    the evaluations.
    """
    idx = np.r_[np.arange(0, GRID.size, COARSE), GRID.size - 1]
    coarse = objective_curve(soil, wheel, load, objective, GRID[idx], options=options)
    v = coarse["eta"][coarse["admissible"]]
    steps = np.sign(np.diff(v))
    falls = np.flatnonzero(steps < 0)
    assert v.size >= 2 and (falls.size == 0 or np.all(steps[falls[0] :] <= 0)), v  # one peak
    jc, _ = grid_best(coarse)
    lo, hi = idx[max(jc - 1, 0)], idx[min(jc + 1, idx.size - 1)] + 1
    curve = objective_curve(soil, wheel, load, objective, GRID[lo:hi], options=options)
    j, _ = grid_best(curve)
    assert 0 < j < hi - lo - 1, (lo, hi, j)  # inside the window, not on its edge
    return curve, j, lo


def public_grid_eta_at_slip(soil, wheel, load, slip, options):
    """η(P_w) at one slip and its admissibility from the public API alone."""
    p = jw.performance(soil, wheel.replace(P_w=GRID), load, slip, options)
    ok = np.asarray(p.valid) & np.isfinite(np.asarray(p.eta))
    return {"eta": np.asarray(p.eta), "admissible": ok}


CASES = {
    # soil, load, objective: two soils, three loads, three objectives.
    "A: paper soil, earth, eta at s=0.2": (jw.paper_soil, "earth", EtaAtSlip(0.2)),
    "B: soft soil, mars, mean eta over s in [0.1, 0.4]": (soft_soil, "mars", MeanEtaOverBand(0.1, 0.4)),
    "C: paper soil, moon, eta at DP = 2 N": (jw.paper_soil, "moon", EtaAtDrawbar(2.0)),
}


@pytest.mark.parametrize("name", list(CASES))
def test_optimum_matches_dense_grid(name):
    make_soil, gravity, objective = CASES[name]
    soil, wheel, load = make_soil(), jw.paper_wheel(5000.0), load_of(gravity)
    res = optimal_pressure(soil, wheel, load, objective, BOUNDS, options=TREAD)
    if name.startswith("A"):
        curve, lo = public_grid_eta_at_slip(soil, wheel, load, objective.slip, TREAD), 0
        j, best = grid_best(curve)
    else:
        curve, j, lo = dense_grid_near_best(soil, wheel, load, objective, TREAD)
        best = float(curve["eta"][j])
    assert res.valid and res.validity["bottomed_out"] and res.validity["eta_exceeds_one"]
    # An interior optimum in all three cases: the grid maximum has admissible neighbours.
    assert curve["admissible"][j - 1] and curve["admissible"][j + 1]
    assert res.active_constraints == ()
    assert abs(res.P_w_opt / GRID[lo + j] - 1.0) <= max(0.01, GRID_STEP)
    assert abs(res.eta - best) <= 1e-4
    assert res.eta >= best - 1e-7  # the gradient loop does not lose to the grid
    assert res.evaluations < GRID.size * objective.cost
    assert abs(res.gradient["P_w"]) * res.P_w_opt < 1e-3  # stationary: dη/dlog P_w ≈ 0


def test_optimum_on_bottoming_constraint():
    """A wheel with a thin deformable section (h = 10 mm): the best design bottoms out
    unless P_w is raised to the point where δ_t = h; the result names that constraint."""
    soil, load = jw.paper_soil(), load_of("earth")
    wheel = jw.paper_wheel(5000.0).replace(h=0.01)
    objective = EtaAtSlip(0.2)
    res = optimal_pressure(soil, wheel, load, objective, BOUNDS, options=TREAD)
    curve, j, lo = dense_grid_near_best(soil, wheel, load, objective, TREAD)
    best, grid = float(curve["eta"][j]), GRID[lo:]
    assert res.valid
    assert res.active_constraints == ("bottomed_out",)
    assert 0.0 <= res.margins["bottomed_out"] < 1e-4
    # The constraint binds: the next lower grid pressure bottoms out, and η would rise there.
    assert not curve["bottomed_out"][j - 1] and curve["bottomed_out"][j]
    assert curve["eta"][j - 1] > curve["eta"][j]
    assert res.gradient["P_w"] < 0.0
    assert grid[j - 1] <= res.P_w_opt <= grid[j]  # within one grid step, on the feasible side
    assert best - 1e-7 <= res.eta <= best + 0.01


def test_paper_torque_optimum_on_power_balance():
    """torque="paper": η rises towards η > 1 as the wheel deflects (docs/model.md), so the
    search runs into the power-balance constraint η ≤ 1 and says so."""
    soil, wheel, load = jw.paper_soil(), jw.paper_wheel(5000.0), load_of("earth")
    objective = EtaAtSlip(0.2)
    res = optimal_pressure(soil, wheel, load, objective, BOUNDS, options=PAPER)
    curve, j, lo = dense_grid_near_best(soil, wheel, load, objective, PAPER)
    best, grid = float(curve["eta"][j]), GRID[lo:]
    assert res.valid and res.torque == "paper"
    assert res.active_constraints == ("eta_exceeds_one",)
    assert 1.0 - 1e-4 <= res.eta <= 1.0
    assert not curve["eta_exceeds_one"][j - 1]  # the next lower grid pressure has η > 1
    assert grid[j - 1] <= res.P_w_opt <= grid[j]
    assert res.eta >= best


def test_no_admissible_design_in_bounds():
    """At g = 9.81 no pressure below ~2.4 kPa carries the 49 N load (paper case)."""
    soil, wheel, load = jw.paper_soil(), jw.paper_wheel(5000.0), load_of("earth")
    res = optimal_pressure(soil, wheel, load, EtaAtSlip(0.2), (500.0, 2000.0), options=TREAD)
    assert not res.valid
    assert res.P_w_opt is None and res.eta is None and res.design is None
    assert res.active_constraints == () and res.iterations == 0
    assert "static_equilibrium" in res.message
    record = json.loads(json.dumps(res.to_json(), allow_nan=False))
    assert record["schema"] == "jaxwheel-optimum/2"
    assert record["P_w_opt"] is None and record["valid"] is False
    # The scan really saw no admissible point, and the model agrees (public API).
    st = jw.static_state(soil, wheel.replace(P_w=np.geomspace(500.0, 2000.0, 16)), load)
    assert not np.asarray(st.feasible).any() and not res.scan["admissible"].any()


def test_implicit_gradient_matches_finite_difference():
    """dη(s*)/dP_w at a bound (where the loop stops with a non-zero gradient), for the
    drawbar objective whose slip s* is itself an implicit root: central differences."""
    soil, wheel, load = jw.paper_soil(), jw.paper_wheel(5000.0), load_of("moon")
    objective = EtaAtDrawbar(2.0)
    res = optimal_pressure(soil, wheel, load, objective, (1500.0, 3000.0), options=TREAD)
    assert res.valid and res.active_constraints == ("P_w_min",)
    p0 = res.P_w_opt
    h = 1e-4 * p0
    # Padded to four lanes: the same compiled evaluator as the search.
    vals = objective_curve(soil, wheel, load, objective, [p0 - h, p0 + h, p0, p0], options=TREAD)
    fd = (vals["eta"][1] - vals["eta"][0]) / (2 * h)
    assert fd < 0
    np.testing.assert_allclose(res.gradient["P_w"], fd, rtol=2e-4)
    np.testing.assert_allclose(vals["eta"][2], res.eta, rtol=1e-12)


def test_joint_design_beats_pressure_alone_and_matches_grid():
    """P_w and width b together (b ∈ [5, 20] cm): the same compiled loop, checked on a
    60 × 24 grid; a wider wheel helps, so b ends on its bound."""
    soil, wheel, load = jw.paper_soil(), jw.paper_wheel(5000.0), load_of("earth")
    objective = EtaAtSlip(0.2)
    before = dict(_evaluation.TRACE_COUNTS)
    res = optimal_design(soil, wheel, load, objective, {"P_w": BOUNDS, "b": (0.05, 0.2)}, options=TREAD)
    one_d = optimal_pressure(soil, wheel, load, objective, BOUNDS, options=TREAD)
    best = -np.inf
    for b in np.geomspace(0.05, 0.2, 24):
        c = objective_curve(
            soil, wheel.replace(b=b), load, objective, np.geomspace(*BOUNDS, 60), options=TREAD
        )
        best = max(best, grid_best(c)[1])
    assert res.valid and set(res.design) == {"P_w", "b"}
    assert "b_max" in res.active_constraints
    assert res.eta >= best - 1e-6
    assert res.eta > one_d.eta  # b = 0.1 m is inside the box
    assert res.evaluations < 60 * 24 * objective.cost
    if before.get("merit_and_gradient"):
        assert _evaluation.TRACE_COUNTS == before  # 1-D and joint share one compilation


def test_optimiser_step_does_not_retrace():
    """New slip, bounds, soil, load, starts: numbers are data, nothing is traced again."""
    soil, wheel = jw.paper_soil(), jw.paper_wheel(5000.0)
    optimal_pressure(soil, wheel, load_of("earth"), EtaAtSlip(0.2), BOUNDS, options=TREAD)
    before = dict(_evaluation.TRACE_COUNTS)
    # one objective program for the scan, the bisection and the ascent; the optax step
    assert before["merit_and_gradient"] >= 1 and before["projected_update"] >= 1
    assert "evaluate_batch" not in before and "ascent_step" not in before
    res = optimal_pressure(
        soft_soil(), wheel, load_of("mars"), EtaAtSlip(0.35), (800.0, 9000.0), options=TREAD
    )
    res2 = optimal_pressure(soil, wheel.replace(h=0.03), jw.Load(30.0), EtaAtSlip(0.1), BOUNDS, options=TREAD)
    assert res.valid and res2.valid and res.iterations > 1 and res2.iterations > 1
    assert dict(_evaluation.TRACE_COUNTS) == before


def test_bad_input_names_the_parameter():
    soil, wheel, load = jw.paper_soil(), jw.paper_wheel(5000.0), load_of("earth")
    with pytest.raises(ValueError, match="bounds for P_w"):
        optimal_pressure(soil, wheel, load, EtaAtSlip(0.2), (2000.0, 1000.0))
    with pytest.raises(ValueError, match="EtaAtSlip.slip"):
        EtaAtSlip(-0.1)  # validated on construction
    with pytest.raises(ValueError, match="s1 = "):
        MeanEtaOverBand(0.4, 0.1)
    with pytest.raises(ValueError, match="rigid"):
        optimal_pressure(soil, jw.Wheel.rigid_wheel(0.2, 0.1), load, EtaAtSlip(0.2))


def test_cli_optimize_pressure(tmp_path, capsys):
    """`jaxwheel optimize-pressure`: table, JSON (jaxwheel-optimum/1), plot, exit codes."""
    from jaxwheel import cli

    out_json, out_png = tmp_path / "opt.json", tmp_path / "opt.png"
    argv = ["optimize-pressure", "--preset", "paper", "--torque", "tread", "--slip", "0.2", "--quiet"]
    rc = cli.main(argv + ["--json", str(out_json), "--plot", str(out_png)])
    text = capsys.readouterr().out
    assert rc == 0 and "active constraints" in text and "P_w*" in text
    record = json.loads(out_json.read_text())
    expected = {"schema", "P_w_opt", "eta", "quantity", "objective_name", "iterations", "evaluations"}
    assert expected | {"active_constraints", "valid", "readings", "wheel", "case"} <= set(record)
    assert record["schema"] == "jaxwheel-optimum/2" and record["readings"]["torque"] == "tread"
    assert record["valid"] is True and record["objective_name"] == "eta_at_slip"
    assert isinstance(record["active_constraints"], list) and isinstance(record["evaluations"], int)
    soil, wheel, load = jw.paper_soil(), jw.paper_wheel(5000.0), load_of("earth")
    res = optimal_pressure(soil, wheel, load, EtaAtSlip(0.2), BOUNDS, options=TREAD)
    assert record["P_w_opt"] == pytest.approx(res.P_w_opt, rel=1e-12)
    assert out_png.stat().st_size > 10_000
    # The rover figures come with a rover only: one wheel's 5 kg as a rover of one wheel
    # is the same case (W = 49.05 N, DP_req = 0), so the same optimum, and its figures.
    assert record["rover"] is None and "rover:" not in text
    rc = cli.main(argv + ["--rover-mass", "5", "--wheels", "1", "--json", str(out_json)])
    text, rover_record = capsys.readouterr().out, json.loads(out_json.read_text())
    assert rc == 0 and rover_record["P_w_opt"] == pytest.approx(res.P_w_opt, rel=1e-12)
    assert "rover: steepest slope" in text and rover_record["rover"]["drawbar_required_N"] == 0.0
    assert 0.0 < rover_record["rover"]["steepest_slope_deg"] < 90.0
    # No admissible design: exit status 1, null optimum; bad input: one line, status 2.
    rc = cli.main(argv + ["--bounds", "500", "2000", "--json", str(out_json)])
    assert rc == 1 and json.loads(out_json.read_text())["P_w_opt"] is None
    assert "no admissible design" in capsys.readouterr().out
    assert cli.main(argv + ["--bounds", "2000", "1000"]) == 2
    assert "bounds for P_w" in capsys.readouterr().err


def test_cli_explains_an_optimum_on_the_power_balance():
    """An optimum at eta = 1 (torque 'paper', on eta_exceeds_one) is said to be the model's
    ceiling, with the tread reading named; other optima get no such note."""
    from types import SimpleNamespace

    from jaxwheel.cli.optimize_pressure import _power_balance_note

    on_paper = _power_balance_note(SimpleNamespace(active_constraints=("eta_exceeds_one",), torque="paper"))
    assert "eta = 1" in on_paper and "--torque tread" in on_paper
    on_tread = _power_balance_note(SimpleNamespace(active_constraints=("eta_exceeds_one",), torque="tread"))
    assert "eta = 1" in on_tread and "--torque tread" not in on_tread
    assert _power_balance_note(SimpleNamespace(active_constraints=(), torque="paper")) == ""


STORE_SEARCH = """
import json, sys
import jax
from jaxwheel.cli._runtime import cache as _cache, program_store as _program_store
assert _cache.enable_compilation_cache() is not None  # the CLI's program store
jax.config.update("jax_enable_x64", True)
import jaxwheel as jw
from jaxwheel.optimize import EtaAtSlip, optimal_pressure
res = optimal_pressure(jw.paper_soil(), jw.paper_wheel(5000.0), jw.Load(49.05), EtaAtSlip(0.2),
                       (1.0e3, 2.0e4), options=jw.ModelOptions(torque="tread"),
                       runner=_program_store.cached_call)  # fmt: skip
assert _program_store.store_enabled()
print(json.dumps([res.design["P_w"], res.eta, res.evaluations, res.valid]))
"""


def test_search_through_the_program_store_equals_the_direct_search(tmp_path):
    """The CLI's runner (the program store, ``runner=cached_call``) and the default
    (``jw.direct_call``) run the same program: the same search gives the same answer
    either way (1e-12) and counts the same evaluations."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    script = tmp_path / "search.py"
    script.write_text(STORE_SEARCH)
    env = {k: v for k, v in os.environ.items() if k != "JAXWHEEL_NO_CACHE"}
    env["XDG_CACHE_HOME"] = str(tmp_path / "cache")
    env["PYTHONPATH"] = str(Path(__file__).parents[1])
    # No time limit: a cold run's time depends on the machine's load, the outcome must not.
    out = subprocess.run([sys.executable, str(script)], env=env, capture_output=True, text=True,
                         cwd=str(tmp_path))  # fmt: skip
    assert out.returncode == 0, out.stderr[-2000:]
    P_w, objective, evaluations, valid = json.loads(out.stdout.strip().splitlines()[-1])
    res = optimal_pressure(jw.paper_soil(), jw.paper_wheel(5000.0), jw.Load(49.05), EtaAtSlip(0.2), BOUNDS,
                           options=TREAD)  # fmt: skip
    assert valid and res.valid
    assert P_w == pytest.approx(res.design["P_w"], rel=1e-12)
    assert objective == pytest.approx(res.eta, rel=1e-12)
    assert evaluations == res.evaluations
