"""The CLI's files are unchanged by refactoring: outputs compared with files written before.

``tests/golden/`` holds the outputs of these commands, on this project's CPU machine:

    jaxwheel paper --out paper --slip-step 0.25
    jaxwheel optimize-pressure --preset paper --slip 0.2 --torque tread --bounds 1000 30000 \
        --json opt_tread.json
    jaxwheel optimize-pressure --preset paper --drawbar 10 --torque paper --json opt_drawbar_paper.json
    jaxwheel fit data/cmu_smooth_wheel_beta0.csv --D 0.116 --b 0.05 --rigid \
        --params k_phi n c phi k a_0 a_1 --set k_c=0 phi=29 --braking-model kinematic \
        --starts 2 --json fit.json --quiet
    jaxwheel fit tests/golden/synthetic_flex.csv --D 0.2 --b 0.1 --pressure 10000 \
        --params k_c k_phi a_1 --readings paper --starts 2 --json fit_synthetic.json --quiet

(``synthetic_flex.csv``: ``optimize.synthetic_data`` of the paper soil, P_w = 10 kPa at 60
and 80 N, 8 slips −0.6…0.8, DP, T and z with 2 % seeded noise, under ``synthetic_data``'s
readings, the paper's: so its fit names ``--readings paper``.) The ``paper`` files are the
oldest (commit 5d45d48's code); the others were last written by the commits that changed
their records deliberately (``git log tests/golden/`` says which and why). One field was
edited by hand since: the recorded option ``secant_coarse_steps`` (6 → 7, the default's
change, which moved no number beyond these tolerances).

Every number must agree to 1e-12 relative (text between numbers exactly), except the
wall-clock ``seconds`` of the optimiser and the gradient at an optimum, which is zero up to
cancellation (−5e-10 1/Pa from terms of ~1e-4 1/Pa): it is held to 1e-16 1/Pa absolute,
1e-12 of the scale of its terms, and the constraint margins (dimensionless, zero on an
active constraint) to 1e-12 absolute. XLA may fuse a refactored
expression differently, which moves results at the 1e-16 level.

A least-squares fit is determined to 1e-12 only in its cost: at a minimum the cost is flat,
so a 1e-16 change of the model moves the point where the solver stops (and which stopping
test fires first) by up to √ε·cond in the parameters. The fits are therefore held to
1e-12 in ``cost`` and ``chi2_reduced``, to 1e-7 relative in every other number (the CMU fit
is ill-conditioned: JᵀWJ's scaled eigenvalues span 1.9e-5 … 6.3, k_phi and n correlate at
+0.9992), and ``message`` (which tolerance stopped the solver) is not compared.
A deliberate change of the model's numbers regenerates these files in its own commit, saying why.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import re
from pathlib import Path

import pytest

from jaxwheel.cli import main

GOLDEN = Path(__file__).parent / "golden"
DATA = Path(__file__).parent.parent / "data" / "cmu_smooth_wheel_beta0.csv"
RTOL = 1e-12
#: Fields that measure the machine, not the model (or, for a fit, which stopping test fired).
VOLATILE_KEYS = {"seconds", "message"}
#: Fit fields determined to rounding (the cost at a flat minimum); the rest to FIT_RTOL.
FIT_EXACT_KEYS = {"cost", "chi2_reduced"}
FIT_RTOL = 1e-7
#: Fields that are zero up to cancellation, with their absolute tolerance. ``margins`` are
#: dimensionless O(1) fractions (e.g. (h − δ_t)/h) and zero on an active constraint: 3e-6
#: there is a difference of two O(1) numbers, so its rounding is 1e-12 absolute, not relative.
ABS_TOL = {"gradient": 1e-16, "margins": 1e-12}
#: Fields holding a file path: only the file name is compared (the clone lives anywhere).
PATH_KEYS = {"data"}
NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")


def _close(a: float, b: float, where: str, atol: float = 0.0, rtol: float = RTOL) -> None:
    if math.isnan(a) and math.isnan(b):
        return
    assert a == b or abs(a - b) <= rtol * max(abs(a), abs(b)) + atol, f"{where}: {a!r} != {b!r}"


def _compare_fit_json(new: dict, old: dict) -> None:
    assert set(new) == set(old), f"keys {set(new) ^ set(old)}"
    for key in old:
        exact = key in FIT_EXACT_KEYS
        _compare_json({key: new[key]}, {key: old[key]}, rtol=RTOL if exact else FIT_RTOL)


def _compare_json(new, old, where: str = "$", atol: float = 0.0, rtol: float = RTOL) -> None:
    if isinstance(old, dict):
        assert isinstance(new, dict) and set(new) == set(old), f"{where}: keys {set(new) ^ set(old)}"
        for key in old:
            if key in PATH_KEYS:
                assert Path(new[key]).name == Path(old[key]).name, f"{where}.{key}"
            elif key not in VOLATILE_KEYS:
                path = f"{where}.{key}"
                tol = ABS_TOL.get(key, atol)
                _compare_json(new[key], old[key], path, tol, rtol)
    elif isinstance(old, list):
        assert isinstance(new, list) and len(new) == len(old), f"{where}: length"
        for i, (a, b) in enumerate(zip(new, old, strict=True)):
            _compare_json(a, b, f"{where}[{i}]", atol, rtol)
    elif isinstance(old, bool) or old is None or isinstance(old, str):
        assert new == old, f"{where}: {new!r} != {old!r}"
    else:
        assert isinstance(new, (int, float)) and not isinstance(new, bool), f"{where}: {new!r}"
        _close(float(new), float(old), where, atol, rtol)


def _compare_text(new: str, old: str, name: str) -> None:
    """Text equal between the numbers, numbers equal to RTOL."""
    assert NUMBER.split(new) == NUMBER.split(old), f"{name}: text differs"
    for i, (a, b) in enumerate(zip(NUMBER.findall(new), NUMBER.findall(old), strict=True)):
        _close(float(a), float(b), f"{name} number {i}")


def _run(argv: list[str]) -> None:
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        assert main(argv) == 0


@pytest.fixture(scope="module")
def paper_dir(tmp_path_factory):
    # Run from the folder above with ``--out paper``: the report records its command line.
    base = tmp_path_factory.mktemp("golden_paper")
    with contextlib.chdir(base):
        _run(["paper", "--out", "paper", "--slip-step", "0.25"])
    return base / "paper"


@pytest.mark.parametrize("name", ["paper_report.md", "static.csv", "sweep.csv"])
def test_paper_text_outputs_unchanged(paper_dir, name):
    new = (paper_dir / name).read_text(encoding="utf-8")
    old = (GOLDEN / "paper" / name).read_text(encoding="utf-8")
    _compare_text(new, old, name)


def test_paper_json_unchanged(paper_dir):
    new = json.loads((paper_dir / "paper_sweep.json").read_text(encoding="utf-8"))
    old = json.loads((GOLDEN / "paper" / "paper_sweep.json").read_text(encoding="utf-8"))
    _compare_json(new, old)


@pytest.mark.parametrize(
    ("golden", "argv"),
    [
        ("opt_tread.json", ["--slip", "0.2", "--torque", "tread", "--bounds", "1000", "30000"]),
        ("opt_drawbar_paper.json", ["--drawbar", "10", "--torque", "paper"]),
    ],
)
def test_optimize_pressure_json_unchanged(tmp_path, golden, argv):
    out = tmp_path / golden
    _run(["optimize-pressure", "--preset", "paper", *argv, "--json", str(out)])
    _compare_json(json.loads(out.read_text()), json.loads((GOLDEN / golden).read_text()))


def test_cmu_fit_json_unchanged(tmp_path):
    out = tmp_path / "fit.json"
    argv = ["fit", str(DATA), "--D", "0.116", "--b", "0.05", "--rigid"]
    argv += ["--params", "k_phi", "n", "c", "phi", "k", "a_0", "a_1", "--set", "k_c=0", "phi=29"]
    argv += ["--braking-model", "kinematic", "--starts", "2", "--json", str(out), "--quiet"]
    _run(argv)
    _compare_fit_json(json.loads(out.read_text()), json.loads((GOLDEN / "fit.json").read_text()))


def test_synthetic_fit_json_unchanged(tmp_path):
    out = tmp_path / "fit_synthetic.json"
    argv = ["fit", str(GOLDEN / "synthetic_flex.csv"), "--D", "0.2", "--b", "0.1", "--pressure", "10000"]
    argv += ["--params", "k_c", "k_phi", "a_1", "--readings", "paper"]  # the readings of its data
    argv += ["--starts", "2", "--json", str(out), "--quiet"]
    _run(argv)
    _compare_fit_json(json.loads(out.read_text()), json.loads((GOLDEN / "fit_synthetic.json").read_text()))
