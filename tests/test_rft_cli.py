"""RFT at the command line and real data as it comes: ``fit --model 3d --stress rft``,
``predict --soil-density --friction-angle`` (no fit) and slip angles just past ±90°. (The
Wong–Reece 3-D fit's note on rows at s = 0 under ``braking="kinematic"`` is checked on
its fit in tests/test_fit3d.py.)"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest

from jaxwheel import cli
from jaxwheel import optimize as opt

ROOT = Path(__file__).resolve().parents[1]
CMU = ROOT / "data" / "cmu_smooth_wheel_3d.csv"
WHEEL = ["--D", "0.116", "--b", "0.05"]


@pytest.fixture(scope="module")
def cmu_slice(tmp_path_factory) -> Path:
    """Every 24th CMU row (8 rows: slip −1 … 0.9, β = 0 … 90°)."""
    rows = list(csv.reader(CMU.read_text().splitlines()))
    path = tmp_path_factory.mktemp("cmu") / "slice.csv"
    with open(path, "w", newline="") as fh:
        csv.writer(fh).writerows([rows[0], *rows[1::24]])
    return path


def test_fit_rft_then_predict(cmu_slice, tmp_path, capsys):
    fit_json = tmp_path / "fit.json"
    argv = ["fit", cmu_slice, "--model", "3d", "--stress", "rft", *WHEEL, "--rigid", "--steps", "2"]
    assert cli.main([str(a) for a in [*argv, "--braking-model", "kinematic", "--json", fit_json]]) == 0
    out = capsys.readouterr().out
    assert "RFT does not use them" in out and "mu_surf" in out and "correlation" in out
    rec = json.loads(fit_json.read_text())
    assert rec["model_options"]["stress"] == "rft" and set(rec["params"]) == {"phi", "mu_surf"}
    assert all(math.isfinite(rec["stderr"][k]) for k in rec["params"])
    pred_json = tmp_path / "pred.json"
    assert cli.main(["predict", str(cmu_slice), "--fit", str(fit_json), "--json", str(pred_json)]) == 0
    rows = json.loads(pred_json.read_text())["rows"]
    assert len(rows) == 8 and all(r["valid"] for r in rows)


def test_predict_without_a_fit(cmu_slice, tmp_path, capsys):
    pred_json = tmp_path / "pred.json"
    argv = ["predict", cmu_slice, "--soil-density", "1330", "--friction-angle", "29", *WHEEL]
    assert cli.main([str(a) for a in [*argv, "--json", pred_json]]) == 0
    rec = json.loads(pred_json.read_text())
    assert rec["n_invalid"] == 0 and rec["rms"]["sinkage_m"] is not None
    # A wheel dragged sideways sinks deeper than one rolling straight, by RFT's structure.
    z = {round(r["slip_angle_deg"]): r["sinkage_m"] for r in rec["rows"]}
    assert z[90] > z[0]


def test_predict_without_a_fit_needs_the_wheel(cmu_slice, capsys):
    code = cli.main(["predict", str(cmu_slice), "--soil-density", "1330", "--friction-angle", "29"])
    assert code == 2 and "--soil-density needs --D --b" in capsys.readouterr().err


def test_slip_angle_just_past_90_is_clamped(tmp_path):
    path = tmp_path / "d.csv"
    path.write_text("slip,slip_angle_deg,load_N,lateral_N\n0.1,90.04,20,5\n0.1,-90.3,20,-5\n0.2,45,20,3\n")
    with pytest.warns(opt.SlipAngleClampedWarning, match="2 slip angle"):
        d = opt.read_csv(path)
    np.testing.assert_array_equal(d.slip_angle, [math.pi / 2, -math.pi / 2, math.radians(45.0)])
    np.testing.assert_array_equal(d.load_N, [20.0, 20.0, 20.0])  # each row keeps its own load
    path.write_text("slip,slip_angle_deg,load_N,lateral_N\n0.1,90.6,20,5\n")
    with pytest.raises(ValueError, match="outside the valid range"):
        opt.read_csv(path)
    with pytest.raises(ValueError, match="slip_angle"):
        opt.WheelData.from_arrays([0.1], 20.0, lateral_N=[1.0], slip_angle=[math.radians(90.6)])
