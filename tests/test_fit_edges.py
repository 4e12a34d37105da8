"""The 2-D fit at the edges: rows on a validity edge at the optimum are named.

The CMU rigid-wheel fit (tests/golden/fit.json, docs/fitting.md) ends with the row at
W = 26.1 N, s = 0.5 on the edge of static equilibrium: the fitted soil carries at most
that load (the rigid wheel's static sinkage reaches the axle). Levenberg–Marquardt
refuses every step that leaves a row without a model value, so the minimum is held by
that edge, and the fit must say so. The edge itself is checked independently with the
public :func:`jaxwheel.performance`: the row is feasible at the fitted soil and loses
its static equilibrium when k_phi is lowered by 1e-6 relative.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from jaxwheel.optimize import FitOptions, IdentifiabilityWarning, WheelData, fit_soil, read_csv
from jaxwheel.optimize._fit import _row_edge_notes

import jaxwheel as jw

ROOT = Path(__file__).parent.parent
GOLDEN = json.loads((ROOT / "tests" / "golden" / "fit.json").read_text(encoding="utf-8"))
CMU = ROOT / "data" / "cmu_smooth_wheel_beta0.csv"
CMU_WHEEL = jw.Wheel.rigid_wheel(D=0.116, b=0.05)


@pytest.fixture(scope="module")
def cmu_fit():
    """LM from the recorded CMU optimum (its parameters and readings), one start."""
    data = read_csv(CMU)
    options = jw.ModelOptions(**GOLDEN["model_options"])
    with pytest.warns(IdentifiabilityWarning, match="edge of static_equilibrium"):
        fit = fit_soil(
            data,
            CMU_WHEEL,
            jw.Soil(**GOLDEN["soil"]),
            params=list(GOLDEN["params"]),
            options=FitOptions(n_starts=1, adam_steps=0),
            model_options=options,
        )
    return data, options, fit


def test_cmu_row_on_static_edge_is_named(cmu_fit):
    data, options, fit = cmu_fit
    edge = [w for w in fit.warnings if "sits on the edge" in w]
    assert len(edge) == 1, fit.warnings
    i = int(np.argmax(data.load_N))  # the heaviest run: 26.1 N at s = 0.4997
    assert edge[0].startswith(f"row {i} (load 26.1 N, slip 0.4997) sits on the edge of static_equilibrium")
    # Independently: feasible at the fitted soil, not with k_phi 1e-6 lower.
    W = jw.Load(W=np.array([data.load_N[i]]))
    s = np.array([data.slip[i]])
    at = jw.performance(fit.soil, CMU_WHEEL, W, s, options)
    below = jw.performance(fit.soil.replace(k_phi=fit.params["k_phi"] * (1 - 1e-6)), CMU_WHEEL, W, s, options)
    assert bool(at.validity.static_equilibrium[0]) and not bool(below.validity.static_equilibrium[0])
    margin = (float(at.static.max_load[0]) - data.load_N[i]) / data.load_N[i]
    assert 0 <= margin < 1e-10 and "zero to rounding" in edge[0]
    assert fit.row_valid[i]  # on the edge, not over it


def test_edge_notes_per_condition_and_tolerance():
    """Each of the three smooth edges is named at its row; a margin at or above the
    tolerance, or a row whose condition already fails, is not an edge note."""
    data = WheelData.from_arrays(
        np.array([0.1, 0.2, 0.3, 0.4]), np.array([10.0, 20.0, 30.0, 40.0]), drawbar_N=np.zeros(4)
    )
    # flags: static_equilibrium, dynamic_equilibrium, bottomed_out, eta_exceeds_one
    flags = np.array([[True, True, False, False]] * 4)
    flags[3, 2] = True  # row 3 has bottomed out: the row notes' business
    margins = np.ones((4, 3))
    margins[0, 0] = 2e-4  # static
    margins[1, 1] = 5e-4  # bottoming
    margins[2, 2] = 1e-3  # eta, at the tolerance: not an edge
    margins[3, 1] = -0.1
    notes = _row_edge_notes(data, flags, margins, 1e-3)
    assert len(notes) == 2
    assert notes[0].startswith("row 0 (load 10 N, slip 0.1) sits on the edge of static_equilibrium")
    assert "(max_load - W)/W = 0.0002; tolerance 0.001" in notes[0]
    assert notes[1].startswith("row 1 (load 20 N, slip 0.2) sits on the edge of bottomed_out")
    assert _row_edge_notes(data, flags, margins, 3e-3)[-1].startswith("row 2 (load 30 N, slip 0.3)")
