"""The 2-D fit at the edges: rows on a validity edge at the optimum are named, and the
parameter map keeps every parameter inside its valid range.

The CMU rigid-wheel fit (tests/golden/fit.json, docs/fitting.md) ends with the row at
W = 26.1 N, s = 0.5 on the edge of static equilibrium: the fitted soil carries at most
that load (the rigid wheel's static sinkage reaches the axle). Levenberg–Marquardt
refuses every step that leaves a row without a model value, so the minimum is held by
that edge, and the fit must say so. The edge itself is checked independently with the
public :func:`jaxwheel.performance`: the row is feasible at the fitted soil and loses
its static equilibrium when k_phi is lowered by 1e-6 relative.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import jax.numpy as jnp
import numpy as np
import pytest
from jaxwheel.optimize import (
    FitOptions,
    IdentifiabilityWarning,
    WheelData,
    fit_soil,
    read_csv,
    synthetic_data,
)
from jaxwheel.optimize._fit import _row_edge_notes
from jaxwheel.optimize._param_maps import PARAM_NAMES, ParamMap, _physical_and_jacobian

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


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
@pytest.mark.parametrize(
    "names", [PARAM_NAMES, ("phi", "n", "lam", "a_1"), ("k", "a_0"), ("k_c", "k_phi", "c")]
)
def test_parameter_map_stays_in_range(names, dtype):
    """Every coordinate, however far out, maps to a soil that ``jw.Soil`` accepts, with a
    finite Jacobian: a saturated logistic (σ(−800) = 0 gave φ = 0.0, σ(40) = 1 gave
    n = 3.0 in float64) lands δ inside the open range instead."""
    base = np.asarray([float(np.asarray(getattr(jw.paper_soil(), n))) for n in PARAM_NAMES])
    pmap = ParamMap(tuple(names), base)
    for far in (-1e4, -800.0, -40.0, -20.0, 0.0, 20.0, 40.0, 800.0, 1e4):
        for sign in (1.0, -1.0):
            u = far * np.where(np.arange(len(names)) % 2, -sign, sign)
            vec, G = _physical_and_jacobian(jnp.asarray(u, dtype), jnp.asarray(base, dtype), pmap.names)
            assert np.all(np.isfinite(np.asarray(G))), (far, sign)
            jw.Soil(**{n: float(v) for n, v in zip(PARAM_NAMES, np.asarray(vec), strict=True)})


def test_fit_driven_to_phi_zero_ends_with_a_result():
    """Drawbar pull 7 N below what any φ > 0 gives: the Gauss–Newton step from φ = 0.02
    overshoots to u ≈ −10³, where σ(u) = 0 put φ on 0.0 and the fit stopped with
    "Soil.phi = 0.0 rad is outside the valid range" (measured before the map was bounded).
    Now it ends on the edge of φ's range, says so, and returns a valid soil."""
    soil = jw.paper_soil().replace(phi=0.02)
    wheel = jw.Wheel.rigid_wheel(D=0.2, b=0.1)
    slips = np.array([-0.6, -0.3, -0.1, 0.05, 0.2, 0.4, 0.6, 0.9])
    d0 = synthetic_data(soil, wheel, [49.05], slips, quantities=("drawbar_N",))
    data = dataclasses.replace(d0, values={"drawbar_N": d0.values["drawbar_N"] - 7.0}, sigma={})
    with pytest.warns(IdentifiabilityWarning, match="phi"):
        fit = fit_soil(data, wheel, soil, params=("phi",), options=FitOptions(n_starts=1, adam_steps=0))
    assert 0.0 < fit.params["phi"] < 1e-12
    assert any(w.startswith("phi ran to the edge of its range") for w in fit.warnings), fit.warnings
    fit.soil.validate()
    assert np.isfinite(fit.cost) and all(np.isfinite(fit.model["drawbar_N"]))
