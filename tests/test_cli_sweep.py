"""`jaxwheel sweep`: its numbers are the Python API's (jaxwheel.sweep and the rover figures
of jaxwheel.optimize) to 1e-12, its record is jaxwheel-sweep/2, and a soil fitted by
`jaxwheel fit --json` gives back the fit's own predictions.

All runs in-process (``jaxwheel.cli.main``): one compiled sweep program per wheel kind.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
from pathlib import Path

import numpy as np
import pytest

import jaxwheel as jw
from jaxwheel import cli
from jaxwheel import optimize as opt

CONSISTENT = jw.ModelOptions(torque="tread", braking="kinematic")
SLIPS = [-0.3, 0.0, 0.1, 0.3, 0.6]
PRESSURES = [1500.0, 5000.0, 10000.0]
GOLDEN = Path(__file__).parent / "golden"
DATA = Path(__file__).parent.parent / "data" / "cmu_smooth_wheel_beta0.csv"


def _run(argv, capsys):
    code = cli.main(argv)
    out, err = capsys.readouterr()
    assert code == 0, err
    return out


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    """The folder of one sweep run (3 wheels, 5 slips, rover figures, every output file),
    with what it printed in ``printed.txt``."""
    tmp = tmp_path_factory.mktemp("sweep")
    argv = ["sweep", "--pressure", *map(str, PRESSURES), "--slips", *map(str, SLIPS),
            "--rover-mass", "20", "--wheels", "4", "--slope", "5", "--json", str(tmp / "s.json"),
            "--csv", str(tmp / "s.csv"), "--plot", str(tmp / "s.png")]  # fmt: skip
    text = io.StringIO()
    with contextlib.redirect_stdout(text):
        assert cli.main(argv) == 0
    (tmp / "printed.txt").write_text(text.getvalue())
    return tmp


def test_sweep_numbers_equal_the_python_api(swept):
    record = json.loads((swept / "s.json").read_text())
    assert record["schema"] == "jaxwheel-sweep/2" and record["slip"] == SLIPS
    assert record["case"]["readings"] == {"name": "consistent", "torque": "tread", "braking": "kinematic"}
    rover = opt.Rover(20.0, 4, 9.81)
    load = rover.load(np.radians(5.0))
    assert record["case"]["load"]["W_N"] == pytest.approx(float(load.W), rel=1e-15)
    out = jw.sweep(jw.paper_soil(), jw.paper_wheel(np.array(PRESSURES)[:, None]), load, SLIPS, CONSISTENT)
    wheels = jw.paper_wheel(np.array(PRESSURES))
    op = opt.operating_point(jw.paper_soil(), wheels, load, rover.drawbar_required(np.radians(5.0)),
                             CONSISTENT, wheels=4)  # fmt: skip
    theta = np.degrees(opt.steepest_slope(jw.paper_soil(), wheels, rover, CONSISTENT))
    for i, res in enumerate(record["results"]):
        assert res["wheel"] == opt.wheel_to_json(jw.paper_wheel(PRESSURES[i]))
        for name, field in (("drawbar_N", "DP"), ("torque_Nm", "T"), ("eta", "eta"), ("sinkage_m", "z")):
            got = np.array([np.nan if v is None else v for v in res[name]], float)
            np.testing.assert_allclose(got, np.asarray(getattr(out, field))[i, 0], rtol=1e-12, atol=0)
        assert res["valid"] == np.asarray(out.valid)[i, 0].tolist()
        for key, ref in (("operating_slip", op["slip"][i]), ("energy_J_per_m", op["energy_J_per_m"][i]),
                         ("steepest_slope_deg", theta[i])):  # fmt: skip
            ref = float(ref)
            assert res["rover"][key] == (None if np.isnan(ref) else pytest.approx(ref, rel=1e-12))
    # braking points: eta is not applicable there, and says so
    assert record["results"][1]["eta"][0] is None and "braking" in record["results"][1]["reasons"][0]


def test_sweep_csv_table_and_plot(swept):
    with (swept / "s.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == len(PRESSURES) * len(SLIPS)
    assert {r["pressure_Pa"] for r in rows} == {repr(p) for p in PRESSURES}
    assert (swept / "s.png").stat().st_size > 10_000
    # The table: the case line, per wheel its line, a header, a row per slip and the rover
    # line, then one line per file written.
    out = (swept / "printed.txt").read_text()
    assert "readings consistent (torque tread, braking kinematic)" in out.splitlines()[0]
    assert out.count("\n") == 1 + len(PRESSURES) * (3 + len(SLIPS)) + 3
    assert out.count("\n  rover: ") == len(PRESSURES)
    for name in ("s.csv", "s.json", "s.png"):
        assert f"wrote {swept / name}" in out


def test_a_fitted_soil_file_reproduces_the_fit(capsys, tmp_path):
    """`--soil FIT.json` (tests/golden/fit.json, written by `jaxwheel fit --json` on the
    CMU runs) with the fit's wheel: the sweep at each row's slip and load gives the
    fit's residuals back (its RMS per quantity, 1e-9)."""
    fit = json.loads((GOLDEN / "fit.json").read_text())
    wheel = tmp_path / "wheel.json"
    wheel.write_text(json.dumps({"schema": "jaxwheel-wheel/1", "wheel": fit["wheel"]}))
    data = opt.read_csv(DATA)
    res = {"drawbar_N": [], "sinkage_m": []}
    for k in range(data.n_rows):
        path = tmp_path / f"row{k}.json"
        _run(["sweep", "--soil", str(GOLDEN / "fit.json"), "--wheel", str(wheel), "--load",
              repr(float(data.load_N[k])), "--slips", repr(float(data.slip[k])), "--no-rover-figures",
              "--json", str(path)], capsys)  # fmt: skip
        r = json.loads(path.read_text())
        assert r["case"]["readings"]["name"] == "consistent"  # the file's own readings
        assert "rover" not in r["results"][0]  # --no-rover-figures
        for q in res:
            res[q].append(r["results"][0][q][0] - data.values[q][k])
    for q, resid in res.items():
        rms = float(np.sqrt(np.mean(np.square(resid))))
        assert rms == pytest.approx(fit["rms"][q], rel=1e-9)


def test_slip_angles_with_a_3d_soil_file(capsys, tmp_path):
    """A fit record of the 3-D model as --soil: the sweep runs over slip angles, lists
    indexed [slip_angle][slip], equal to jaxwheel.sweep with slip_angle to 1e-12 (the
    points evaluated in the rover figures' program)."""
    fit = json.loads((GOLDEN / "fit.json").read_text())
    fit["model"] = "3d"
    fit["model_options"].update(lateral="ishigami")
    soil_file = tmp_path / "fit3d.json"
    soil_file.write_text(json.dumps(fit))
    out = tmp_path / "s3.json"
    _run(
        [
            "sweep",
            "--soil",
            str(soil_file),
            "--wheel",
            str(soil_file),
            "--load",
            "20",
            "--slip-angles",
            "0",
            "10",
            "--slips",
            "0.2",
            "0.5",
            "--json",
            str(out),
        ],
        capsys,
    )
    record = json.loads(out.read_text())
    model = opt.read_fit(soil_file)
    # With the rover figures the table's points run in their program (slip angles included).
    assert record["results"][0]["rover"]["operating_slip"] is not None
    assert record["slip_angle_deg"] == [0.0, 10.0]
    assert record["case"]["model_options"]["lateral"] == "ishigami"
    res = record["results"][0]
    for a, beta in enumerate((0.0, 10.0)):
        ref = jw.sweep(
            model.soil, model.wheel, jw.Load(20.0), [0.2, 0.5], model.options, slip_angle=np.radians(beta)
        )
        for name, field in (("drawbar_N", "DP"), ("lateral_N", "Fy"), ("sinkage_m", "z")):
            np.testing.assert_allclose(res[name][a], np.asarray(getattr(ref, field)), rtol=1e-12, atol=1e-300)
    assert res["lateral_N"][0][0] == pytest.approx(0.0, abs=1e-12) and abs(res["lateral_N"][1][0]) > 0.1
