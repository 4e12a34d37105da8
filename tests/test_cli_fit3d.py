"""``jaxwheel fit --model 3d`` → ``jaxwheel predict --fit`` end to end on a slice of the
CMU smooth-wheel data (a grousered wheel: its record carries the grousers, and predict
rebuilds it), and the bad inputs of both: one error line, exit status 2, nothing written.
The fit's printed table and warnings are its JSON record's."""

from __future__ import annotations

import contextlib
import csv
import io
import json
import math
from pathlib import Path

import numpy as np
import pytest

from jaxwheel import cli
from jaxwheel import optimize as opt

ROOT = Path(__file__).resolve().parents[1]
CMU = ROOT / "data" / "cmu_smooth_wheel_3d.csv"
WHEEL_ARGS = ["--D", "0.116", "--b", "0.05", "--rigid"]


def _main(argv, capsys):
    try:
        code = cli.main([str(a) for a in argv])
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else 1
    out, err = capsys.readouterr()
    return code, out, err


def _one_error_line(err: str, fragment: str) -> None:
    assert "Traceback" not in err, err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and "error:" in lines[0], err
    assert fragment in lines[0], (fragment, lines[0])


@pytest.fixture(scope="module")
def cmu_slice(tmp_path_factory) -> Path:
    """Every 24th CMU row (8 rows: slip −1 … 0.9, β = 0 … 90°)."""
    rows = list(csv.reader(CMU.read_text().splitlines()))
    path = tmp_path_factory.mktemp("cmu") / "slice.csv"
    with open(path, "w", newline="") as fh:
        csv.writer(fh).writerows([rows[0], *rows[1::24]])
    return path


#: The wheel of the module's one fit: the CMU wheel with 20 grousers of 5 mm (the smooth
#: wheel's 3-D fit is tests/test_fit3d.py's; one fit here keeps the module to one compiled
#: fit program).
GROUSERS = {"grouser_height": 0.005, "grouser_count": 20}
GROUSER_ARGS = ["--grousers", "20", "--grouser-height", "0.005"]


@pytest.fixture(scope="module")
def fit_run(cmu_slice, tmp_path_factory) -> tuple[Path, str]:
    """The 3-D fit of the slice (3 steps) with a grousered wheel: its JSON path and what it
    printed."""
    out = tmp_path_factory.mktemp("fit") / "fit3d.json"
    text = io.StringIO()
    argv = ["fit", str(cmu_slice), "--model", "3d", *WHEEL_ARGS, *GROUSER_ARGS, "--steps", "3"]
    with contextlib.redirect_stdout(text):
        code = cli.main([*argv, "--json", str(out)])
    assert code == 0
    return out, text.getvalue()


@pytest.fixture(scope="module")
def fit_json(fit_run) -> Path:
    return fit_run[0]


def test_fit_3d_prints_and_records_the_identifiability(fit_run):
    """Standard errors, correlations, condition number and warnings: printed, and in the
    record (new keys beside the old ones); 3 steps from the start is far from the
    optimum, and the record says so."""
    path, printed = fit_run
    record = json.loads(path.read_text())
    names = list(opt.DEFAULT_PARAMS_3D)
    assert list(record["stderr"]) == names and list(record["gauss_newton_step"]) == names
    corr = np.array(record["correlation"], dtype=float)  # None (infinite stderr) -> nan
    assert corr.shape == (len(names), len(names))
    np.testing.assert_allclose(corr, corr.T, rtol=0, atol=1e-12)
    assert record["condition_number"] is None or record["condition_number"] >= 1.0
    assert record["dof"] > 0 and set(record["sigma"]) == {"drawbar_N", "lateral_N", "sinkage_m"}
    assert isinstance(record["non_identifiable"], list)
    assert any("stopped short of the least-squares optimum" in w for w in record["warnings"])
    lines = printed.splitlines()
    assert "stderr" in lines[1] and "condition number" in printed and "correlation:" in printed
    for name in names:  # the table row: value and stderr as the record has them
        row = next(ln.split() for ln in lines if ln.split()[:1] == [name])
        se = record["stderr"][name]
        assert float(row[1]) == pytest.approx(record["params"][name], rel=1e-5)
        assert float(row[2]) == pytest.approx(math.inf if se is None else se, rel=1e-3)
    for w in record["warnings"]:
        assert f"warning: {w}" in lines


def test_fit_3d_json_then_predict(cmu_slice, fit_json, tmp_path, capsys):
    record = json.loads(fit_json.read_text())
    assert record["schema"] == "jaxwheel-fit/1" and record["model"] == "3d"
    assert list(record["params"]) == list(opt.DEFAULT_PARAMS_3D)
    assert (
        record["model_options"]["lateral"] == "ishigami" and record["model_options"]["braking"] == "kinematic"
    )
    # Every wheel field, the grousers included (--grousers/--grouser-height), so predict
    # rebuilds the same wheel.
    assert record["wheel"] == {"D": 0.116, "b": 0.05, "rigid": True, **GROUSERS}
    rebuilt = opt.fitted_model(record).wheel
    assert float(rebuilt.grouser_height) == 0.005 and rebuilt.grouser_count == 20
    out = tmp_path / "predict.json"
    code, stdout, err = _main(["predict", cmu_slice, "--fit", fit_json, "--json", out], capsys)
    assert code == 0, err
    pred = json.loads(out.read_text())
    data = opt.read_csv(cmu_slice)
    assert pred["schema"] == "jaxwheel-predict/1" and len(pred["rows"]) == data.n_rows
    np.testing.assert_array_equal([r["slip"] for r in pred["rows"]], data.slip)
    np.testing.assert_allclose([r["slip_angle_deg"] for r in pred["rows"]], np.rad2deg(data.slip_angle))
    assert set(pred["rms"]) == {"drawbar_N", "lateral_N", "sinkage_m"}
    # The same numbers as the fit reported on its own rows (the model is rebuilt exactly).
    for q, v in record["rms"].items():
        assert pred["rms"][q] == pytest.approx(v, rel=1e-12)
    for row in pred["rows"]:
        assert ("reasons" in row) == (not row["valid"])


def _write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return path


BAD_BETA = "slip,slip_angle_deg,load_N,lateral_N\n0.1,45,20,3\n0.2,95,20,3\n"
BAD_COLUMN = "slip,slip_angle_deg,load_N,lateral_N,yaw_rate\n0.1,45,20,3,1\n"


@pytest.mark.parametrize(
    ("case", "fragment"),
    [
        ("beta_fit", "slip angle = 95.0 deg is outside the valid range [-90, 90] deg"),
        ("beta_predict", "slip angle = 95.0 deg is outside the valid range [-90, 90] deg"),
        ("column_fit", "unknown column 'yaw_rate'"),
        ("column_predict", "unknown column 'yaw_rate'"),
        ("schema", "schema 'jaxwheel-optimum/1' is not 'jaxwheel-fit/1'"),
        ("not_json", "not a JSON file"),
        ("missing_fit", "No such file"),
        ("missing_data_predict", "No such file"),
        ("missing_data_fit", "No such file"),
        ("param", "unknown parameter 'n_2'"),
    ],
)
def test_bad_input(case, fragment, cmu_slice, fit_json, tmp_path, capsys):
    beta = _write(tmp_path, "beta.csv", BAD_BETA)
    column = _write(tmp_path, "column.csv", BAD_COLUMN)
    wrong = _write(tmp_path, "wrong.json", '{"schema": "jaxwheel-optimum/1"}')
    garbage = _write(tmp_path, "garbage.json", "slip,load_N\n")
    out = tmp_path / "out.json"
    fit = ["fit", "--model", "3d", *WHEEL_ARGS, "--steps", "1", "--json", out]
    argv = {
        "beta_fit": [*fit, beta],
        "beta_predict": ["predict", beta, "--fit", fit_json, "--json", out],
        "column_fit": [*fit, column],
        "column_predict": ["predict", column, "--fit", fit_json, "--json", out],
        "schema": ["predict", cmu_slice, "--fit", wrong, "--json", out],
        "not_json": ["predict", cmu_slice, "--fit", garbage, "--json", out],
        "missing_fit": ["predict", cmu_slice, "--fit", tmp_path / "nope.json", "--json", out],
        "missing_data_predict": ["predict", tmp_path / "nope.csv", "--fit", fit_json, "--json", out],
        "missing_data_fit": [*fit, tmp_path / "nope.csv"],
        "param": [*fit, cmu_slice, "--params", "n_2"],
    }[case]
    code, stdout, err = _main(argv, capsys)
    assert code == 2
    _one_error_line(err, fragment)
    assert not out.exists()
    assert "wrote" not in stdout


def test_predict_a_2d_fit_on_3d_rows_is_refused(cmu_slice, fit_json, tmp_path, capsys):
    record = json.loads(fit_json.read_text())
    record["model_options"] = {"braking": "kinematic"}
    record["model"] = "2d"
    two_d = _write(tmp_path, "fit2d.json", json.dumps(record))
    out = tmp_path / "out.json"
    code, _, err = _main(["predict", cmu_slice, "--fit", two_d, "--json", out], capsys)
    assert code == 2 and not out.exists()
    _one_error_line(err, "fit of the 2-D model")


@pytest.mark.parametrize(
    ("extra", "fragment"),
    [
        (["--model", "3d", "--grousers", "20"], "--grouser-height"),
        (["--model", "3d", "--grousers", "20", "--grouser-height", "0.07"], "grouser_height"),
        (["--grousers", "20", "--grouser-height", "0.005"], "--model 3d"),
    ],
)
def test_bad_grouser_arguments(cmu_slice, tmp_path, capsys, extra, fragment):
    out = tmp_path / "never.json"
    code, _, err = _main(["fit", cmu_slice, *WHEEL_ARGS, *extra, "--json", out], capsys)
    assert code == 2 and not out.exists()
    _one_error_line(err, fragment)
