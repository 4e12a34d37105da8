"""`jaxwheel fit` on runs of several wheels: per-row wheel columns (D_m, b_m, pressure_Pa).

Synthetic rigid-wheel runs of two widths (the model's own predictions with 1 % seeded
noise, the consistent readings): the fit recovers k_c and k_phi separately, as Bekker's
two-plate method intends, because a rigid wheel of width b sees them only as
k_c/b + k_phi. The same runs of one width leave the pair flagged as the data cannot tell
them apart.
"""

from __future__ import annotations

import csv
import json

import numpy as np
from jaxwheel.optimize import synthetic_data, write_csv

import jaxwheel as jw
from jaxwheel import cli

CONSISTENT = jw.ModelOptions(torque="tread", braking="kinematic")
SOIL = jw.paper_soil()
SLIPS = np.array([-0.5, -0.2, 0.05, 0.2, 0.4, 0.7])
WIDTHS = (0.1, 0.05)


def _csv(tmp_path, widths) -> str:
    """The runs of each width in one CSV with a b_m column."""
    rows, header = [], None
    for b in widths:
        wheel = jw.Wheel.rigid_wheel(D=0.2, b=b)
        d = synthetic_data(SOIL, wheel, [40.0], SLIPS, quantities=("drawbar_N", "torque_Nm", "sinkage_m"),
                           rel_noise=0.01, seed=int(b * 100), options=CONSISTENT)  # fmt: skip
        part = tmp_path / f"b{b}.csv"
        write_csv(d, part)
        with part.open() as fh:
            reader = list(csv.reader(fh))
        header = [*reader[0], "b_m"]
        rows += [[*r, repr(b)] for r in reader[1:]]
    path = tmp_path / "runs.csv"
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        w.writerows(rows)
    return str(path)


def _fit(tmp_path, widths, capsys) -> dict:
    out = tmp_path / "fit.json"
    argv = ["fit", _csv(tmp_path, widths), "--D", "0.2", "--rigid", "--params", "k_c", "k_phi", "a_1",
            "--set", "k_c=3000", "k_phi=6e5", "--starts", "2", "--quiet", "--json", str(out)]  # fmt: skip
    code = cli.main(argv)
    text, err = capsys.readouterr()
    assert code == 0, err
    return json.loads(out.read_text()), text


def test_two_widths_separate_k_c_from_k_phi(tmp_path, capsys):
    record, text = _fit(tmp_path, WIDTHS, capsys)
    assert "of 2 wheels" in text and record["non_identifiable"] == []
    assert [w["b"] for w in record["wheels"]] == list(WIDTHS)
    for name in ("k_c", "k_phi"):
        truth = float(getattr(SOIL, name))
        got, se = record["params"][name], record["stderr"][name]
        assert abs(got - truth) <= max(4 * se, 0.05 * truth), (name, got, se, truth)
        assert se < 0.5 * truth


def test_one_width_stays_flagged(tmp_path, capsys):
    record, text = _fit(tmp_path, WIDTHS[:1], capsys)
    assert set(record["non_identifiable"]) >= {"k_c", "k_phi"}
    assert "wheels" not in record and record["wheel"]["b"] == WIDTHS[0]
