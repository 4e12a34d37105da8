"""The case options shared by the wheel commands (jaxwheel.cli._case, ._load).

Bad input: one line on stderr, exit status 2, and nothing written, for every case the
options can get wrong; these all fail before any model is compiled. Then how the
readings, the wheel record and the load are resolved from the options.
"""

from __future__ import annotations

import json
import math
import pathlib

import pytest

import jaxwheel as jw
from jaxwheel import cli
from jaxwheel.cli._case import options_from_args, read_wheel_file, wheels_from_args
from jaxwheel.cli._load import load_from_args


def _write(path, record) -> str:
    if path.parent.exists():
        path.write_text(json.dumps(record))
    return str(path)


WHEEL = {"D": 0.2, "b": 0.1, "rigid": False, "P_w": 5000.0, "h": 0.05, "k_e": 7.0,
         "grouser_height": 0.0, "grouser_count": 0}  # fmt: skip


def _bad_cases(tmp):
    other = _write(tmp / "predict.json", {"schema": "jaxwheel-predict/1", "rows": []})
    partial = _write(tmp / "partial.json", {"schema": "jaxwheel-wheel/1", "wheel": {"D": 0.2, "b": 0.1,
                     "rigid": False, "P_w": 5000.0}})  # fmt: skip
    sweep = ["sweep", "--pressure", "5000", "--no-rover-figures"]
    design = ["design", "--vary", "P_w=1000:20000"]
    return {
        "unknown --set field": (sweep + ["--set", "k_q=3"], "k_q"),
        "--set not a number": (sweep + ["--set", "c=abc"], "abc"),
        "unknown --vary field": (["design", "--vary", "width=0.1:0.2"], "width"),
        "negative mass": (sweep + ["--mass", "-1"], "--mass"),
        "non-finite load": (sweep + ["--load", "nan"], "--load"),
        "negative rover mass": (sweep + ["--rover-mass", "-20", "--wheels", "4"], "--rover-mass"),
        "negative diameter": (sweep + ["--D", "-0.2"], "--D"),
        "infinite width": (sweep + ["--b", "inf"], "--b"),
        "negative pressure": (["sweep", "--pressure", "-5000"], "--pressure"),
        "slope of 90 deg": (sweep + ["--rover-mass", "20", "--wheels", "4", "--slope", "90"], "--slope"),
        "h > r": (sweep + ["--D", "0.2", "--h", "0.15"], "h"),
        "--wheels 0": (sweep + ["--rover-mass", "20", "--wheels", "0"], "--wheels"),
        "a JSON of another schema (--wheel)": (["sweep", "--wheel", other], "jaxwheel-predict/1"),
        "a JSON of another schema (--soil)": (sweep + ["--soil", other], "jaxwheel-predict/1"),
        "a wheel JSON missing a field": (["sweep", "--wheel", partial], "grouser_height"),
        "a range with LO >= HI (--vary)": (["design", "--vary", "D=0.3:0.1"], "D=0.3:0.1"),
        "a range with LO >= HI (--bounds)": (["optimize-pressure", "--bounds", "2000", "1000"], "bounds"),
        "rover options with --mass": (
            sweep + ["--rover-mass", "20", "--wheels", "4", "--mass", "5"],
            "--mass",
        ),
        "rover without --wheels": (sweep + ["--rover-mass", "20"], "--wheels"),
        "--rigid with --pressure": (["sweep", "--rigid", "--pressure", "5000"], "rigid"),
        "a flexible wheel without pressure": (["sweep", "--D", "0.2"], "--pressure"),
        "--slip-angles on a 2-D soil": (sweep + ["--slip-angles", "5"], "3-D"),
        "a slip outside [-1, 1]": (sweep + ["--slips", "1.5"], "--slips"),
        "an unknown library soil": (sweep + ["--soil", "mud"], "mud"),
        "--max-slip above 1": (design + ["--max-slip", "1.5"], "--max-slip"),
        "--plot with one varied field": (design + ["--plot", str(tmp / "x.png")], "--plot"),
        "--rigid in optimize-pressure": (["optimize-pressure", "--rigid"], "rigid"),
        "too many wheels": (
            [
                "sweep",
                "--pressure",
                *[str(1000 + i) for i in range(101)],
                "--D",
                *[f"{0.1 + 0.001 * i:.3f}" for i in range(100)],
            ],
            "10000",
        ),  # fmt: skip
    }


CASES = sorted(_bad_cases(pathlib.Path("/nonexistent")))


@pytest.mark.parametrize("case", CASES)
def test_bad_input_is_one_line_exit_2_nothing_written(case, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    argv, fragment = _bad_cases(tmp_path)[case]
    out_json = tmp_path / "out" / "result.json"
    code = cli.main([*argv, "--json", str(out_json)])
    out, err = capsys.readouterr()
    assert code == 2, (case, out, err)
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in err, err
    assert lines[0].startswith(f"jaxwheel {argv[0]}: error: ") and fragment in lines[0], lines[0]
    assert not (tmp_path / "out").exists() and not (tmp_path / "x.png").exists()


def _args(argv):
    parser = cli.build_parser(argv[0])
    return parser.parse_args(argv)


def test_readings_default_consistent_overrides_and_soil_file():
    args = _args(["sweep", "--pressure", "5000"])
    assert (options_from_args(args).torque, options_from_args(args).braking) == ("tread", "kinematic")
    args = _args(["sweep", "--pressure", "5000", "--readings", "paper", "--torque", "tread"])
    assert (options_from_args(args).torque, options_from_args(args).braking) == ("tread", "paper")
    # a soil file's recorded readings win over the default, not over an explicit option
    recorded = jw.ModelOptions(torque="paper", braking="paper", lateral="ishigami")
    args = _args(["sweep", "--pressure", "5000"])
    assert options_from_args(args, recorded) == recorded
    args = _args(["sweep", "--pressure", "5000", "--readings", "consistent"])
    got = options_from_args(args, recorded)
    assert (got.torque, got.braking, got.lateral) == ("tread", "kinematic", "ishigami")
    # the paper study keeps the paper's readings by default
    paper = cli.build_parser("paper").parse_args(["paper"])
    assert paper.torque in (None, "paper")


def test_wheel_record_round_trip_and_overrides(tmp_path):
    path = _write(tmp_path / "w.json", {"schema": "jaxwheel-wheel/1", "wheel": WHEEL})
    wheel = read_wheel_file(path)
    assert wheel == jw.Wheel(D=0.2, b=0.1, P_w=5000.0, h=0.05, k_e=7.0)
    (w,) = wheels_from_args(_args(["sweep", "--wheel", path, "--b", "0.15"]))
    assert float(w.b) == 0.15 and float(w.P_w) == 5000.0
    ws = wheels_from_args(_args(["sweep", "--pressure", "3000", "5000", "--D", "0.2", "0.3"]))
    assert [(float(w.D), float(w.P_w)) for w in ws] == [
        (0.2, 3000.0),
        (0.2, 5000.0),
        (0.3, 3000.0),
        (0.3, 5000.0),
    ]
    rigid = {"D": 0.116, "b": 0.05, "rigid": True, "grouser_height": 0.0, "grouser_count": 0}
    path = _write(tmp_path / "r.json", {"schema": "jaxwheel-fit/1", "wheel": rigid})
    assert read_wheel_file(path) == jw.Wheel.rigid_wheel(0.116, 0.05)


def test_rover_load_in_the_case():
    lc = load_from_args(_args(["sweep", "--pressure", "5000", "--rover-mass", "20", "--wheels", "4",
                               "--gravity", "mars", "--slope", "15"]))  # fmt: skip
    assert lc.W == pytest.approx(20 * 3.71 * math.cos(math.radians(15)) / 4, rel=1e-14)
    assert lc.drawbar_required == pytest.approx(20 * 3.71 * math.sin(math.radians(15)) / 4, rel=1e-14)
    assert lc.record["wheels"] == 4 and lc.record["slope_deg"] == 15.0
    one = load_from_args(_args(["sweep", "--pressure", "5000", "--load", "30"]))
    assert one.W == 30.0 and one.drawbar_required == 0.0 and one.rover.wheels == 1
    default = load_from_args(_args(["sweep", "--pressure", "5000"]))
    assert default.W == pytest.approx(5.0 * 9.81)
