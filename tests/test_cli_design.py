"""`jaxwheel design` against brute-force grids of the public API, and its record.

The references are η(s = 0.2) of :func:`jaxwheel.performance` over log grids of the same
box, admissible where the model's own flags say valid (static and dynamic equilibrium,
no bottoming out, η ≤ 1): no code of the optimiser is involved. The optimum must reach
99 % of the grid's best (the optimiser may beat the grid). Every run shares one
compiled objective program (η at a slip, two starts).
"""

from __future__ import annotations

import contextlib
import functools
import io
import itertools
import json

import numpy as np
import pytest

import jaxwheel as jw
from jaxwheel import cli

CONSISTENT = jw.ModelOptions(torque="tread", braking="kinematic")
SOIL = jw.paper_soil()
LOAD = jw.Load(W=5.0 * 9.81)
BOX = {"P_w": (1500.0, 20000.0), "D": (0.15, 0.3), "b": (0.06, 0.16)}
FLAGS = {"P_w": "P_w", "D": "D", "b": "b"}


#: The brute-force grids: n log-spaced points per varied field, the others at the paper
#: wheel's values.
GRIDS = {("P_w", "b"): 40, ("P_w", "D", "b"): 14}


@functools.cache
def _grid_best() -> dict[tuple[str, ...], float]:
    """The best admissible η(0.2) on each grid of GRIDS, all grids in one
    :func:`jaxwheel.performance` call (one compiled program)."""
    wheels = []
    for fields, n in GRIDS.items():
        axes = [np.geomspace(*BOX[f], n) for f in fields]
        pts = np.array(list(itertools.product(*axes)))
        full = {f: np.full(len(pts), float(getattr(jw.paper_wheel(5000.0), f))) for f in BOX}
        full.update({f: pts[:, i] for i, f in enumerate(fields)})
        wheels.append(full)
    sizes = [len(w["P_w"]) for w in wheels]
    stacked = {f: np.concatenate([w[f] for w in wheels]) for f in BOX}
    p = jw.performance(SOIL, jw.paper_wheel(5000.0).replace(**stacked), LOAD, 0.2, CONSISTENT)
    eta = np.where(np.asarray(p.valid) & np.isfinite(np.asarray(p.eta)), np.asarray(p.eta), -np.inf)
    parts = np.split(eta, np.cumsum(sizes)[:-1])
    return {fields: float(np.max(part)) for fields, part in zip(GRIDS, parts, strict=True)}


def _design(fields, tmp_path, extra=()):
    out = tmp_path / "design.json"
    vary = [f"{f}={BOX[f][0]}:{BOX[f][1]}" for f in fields]
    argv = [
        "design",
        "--vary",
        *vary,
        "--slip",
        "0.2",
        "--samples",
        "24",
        "--quiet",
        "--json",
        str(out),
        *extra,
    ]
    text = io.StringIO()
    with contextlib.redirect_stdout(text):
        assert cli.main(argv) == 0, argv
    return json.loads(out.read_text()), text.getvalue()


@pytest.fixture(scope="module")
def designs(tmp_path_factory):
    """One `jaxwheel design` run per set of varied fields: (record, printed text, folder);
    the (P_w, b) run also writes its plot."""
    out = {}
    for fields in GRIDS:
        tmp = tmp_path_factory.mktemp("design")
        extra = ["--plot", str(tmp / "design.png"), "--plot-points", "6"] if len(fields) == 2 else []
        out[fields] = (*_design(fields, tmp, extra), tmp)
    return out


@pytest.mark.parametrize("fields", list(GRIDS))
def test_design_reaches_the_brute_force_grid(fields, designs):
    record, text, _ = designs[fields]
    best = _grid_best()[fields]
    assert record["valid"] and record["quantity"] == "eta"
    assert record["eta"] >= 0.99 * best, (record["eta"], best)
    # the optimum is the design it reports: the public API at its wheel record agrees
    w = record["wheel"]
    wheel = jw.Wheel(D=w["D"], b=w["b"], P_w=w["P_w"], h=w["h"], k_e=w["k_e"])
    p = jw.performance(SOIL, wheel, LOAD, 0.2, CONSISTENT)
    assert bool(p.valid) and float(p.eta) == pytest.approx(record["eta"], rel=1e-9)
    for f in fields:
        assert w[f] == pytest.approx(record["design"][f], rel=1e-15)
    assert "box log-centre" in text and "operating slip" in text and "active" in text
    assert "readings consistent (torque tread, braking kinematic)" in text


def test_design_json_is_a_wheel_for_sweep_and_the_plot(designs, tmp_path, capsys):
    record, text, folder = designs[("P_w", "b")]
    assert record["schema"] == "jaxwheel-optimum/2" and (folder / "design.png").stat().st_size > 10_000
    assert set(record["centre"]) == {"design", "eta", "admissible", "violated"}
    cli.main(["sweep", "--wheel", str(folder / "design.json"), "--slips", "0.2", "--no-rover-figures",
              "--json", str(tmp_path / "sweep.json")])  # fmt: skip
    capsys.readouterr()
    sweep = json.loads((tmp_path / "sweep.json").read_text())
    assert sweep["results"][0]["wheel"] == record["wheel"]
    assert sweep["results"][0]["eta"][0] == pytest.approx(record["eta"], rel=1e-9)
