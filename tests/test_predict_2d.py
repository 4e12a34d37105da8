"""``jaxwheel predict`` with a 2-D fit record (a flexible wheel, no ``model`` key).

The record is tests/golden/fit_synthetic.json (``jaxwheel fit`` of synthetic_flex.csv,
P_w = 10 kPa); predict on that CSV must give, row by row, what the Python API gives for
the recorded soil, wheel and model options (:func:`jaxwheel.performance`, one batched
call), and the RMS residuals the fit recorded on the same rows.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import jaxwheel as jw
from jaxwheel import cli

GOLDEN = Path(__file__).parent / "golden"
FIT = GOLDEN / "fit_synthetic.json"
DATA = GOLDEN / "synthetic_flex.csv"
FIELD = {"drawbar_N": "DP", "torque_Nm": "T", "sinkage_m": "z"}


def test_predict_a_flexible_2d_fit_matches_the_python_api(tmp_path, capsys):
    record = json.loads(FIT.read_text(encoding="utf-8"))
    assert "model" not in record and not record["wheel"]["rigid"]
    out = tmp_path / "predict.json"
    assert cli.main(["predict", str(DATA), "--fit", str(FIT), "--json", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "2D model" in printed and "0 of 16 rows the model cannot solve" in printed
    pred = json.loads(out.read_text(encoding="utf-8"))
    data = np.genfromtxt(DATA, delimiter=",", names=True)
    rows = pred["rows"]
    assert pred["schema"] == "jaxwheel-predict/1" and pred["n_rows"] == len(rows) == data.size
    np.testing.assert_array_equal([r["slip"] for r in rows], data["slip"])
    np.testing.assert_array_equal([r["load_N"] for r in rows], data["load_N"])
    assert all(r["valid"] and r["slip_angle_deg"] == 0.0 and r["lateral_N"] == 0.0 for r in rows)

    w = record["wheel"]
    wheel = jw.Wheel(D=w["D"], b=w["b"], P_w=w["P_w"], h=w["h"], k_e=w["k_e"])
    options = jw.ModelOptions(**record["model_options"])
    p = jw.performance(jw.Soil(**record["soil"]), wheel, jw.Load(W=data["load_N"]), data["slip"], options)
    assert bool(np.all(np.asarray(p.validity.valid)))
    for q, field in FIELD.items():
        expect = np.asarray(getattr(p, field))
        # The same model, soil and options: equal to rounding.
        np.testing.assert_allclose([r[q] for r in rows], expect, rtol=1e-12, atol=0)
        rms = float(np.sqrt(np.mean((expect - data[q]) ** 2)))
        assert pred["rms"][q] == pytest.approx(rms, rel=1e-12)
        assert pred["rms"][q] == pytest.approx(record["rms"][q], rel=1e-9)
        assert pred["n_used"][q] == data.size
