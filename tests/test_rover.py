"""Rover-level figures (optimize.Rover, energy_per_metre, operating_point, steepest_slope)
against hand-computed cases and against the public sweep.

The formulas: W = M g cos θ / N and DP_req = M g sin θ / N (quasi-static climb, the load
shared equally), E = N T / (r (1 − s)) (axle work per metre of travel). The operating
point and the steepest slope are checked with :func:`jaxwheel.performance` /
:func:`jaxwheel.sweep` alone, not with the code that found them.
"""

from __future__ import annotations

import math

import jax
import numpy as np
import pytest
from jaxwheel.optimize import Rover, energy_per_metre, operating_point, rover_figures, steepest_slope

import jaxwheel as jw

OPTIONS = jw.ModelOptions(torque="tread", braking="kinematic")
SOIL = jw.paper_soil()


def test_rover_load_and_drawbar_by_hand():
    # 20 kg on 4 wheels on Mars (3.71 m/s²), 15°: M g = 74.2 N.
    r = Rover(mass=20.0, wheels=4, gravity=3.71)
    theta = math.radians(15.0)
    assert r.wheel_load(theta) == pytest.approx(74.2 * 0.9659258262890683 / 4, rel=1e-14)
    assert r.drawbar_required(theta) == pytest.approx(74.2 * 0.25881904510252074 / 4, rel=1e-14)
    assert r.wheel_load(0.0) == pytest.approx(18.55) and r.drawbar_required(0.0) == 0.0
    # 30°: sin = 1/2 exactly.
    assert r.drawbar_required(math.pi / 6) == pytest.approx(9.275, rel=1e-14)


@pytest.mark.parametrize("bad", [dict(mass=-1.0), dict(mass=math.nan), dict(wheels=0), dict(gravity=0.0)])
def test_rover_refuses_bad_values(bad):
    args = dict(mass=20.0, wheels=4, gravity=9.81) | bad
    with pytest.raises(ValueError, match=next(iter(bad))):
        Rover(**args)


def test_rover_refuses_a_slope_of_90_degrees():
    with pytest.raises(ValueError, match="slope"):
        Rover(20.0, 4).wheel_load(math.pi / 2)


def test_energy_per_metre_by_hand():
    # 4 wheels, T = 2 N·m, r = 0.1 m, s = 0.2: 4·2/(0.1·0.8) = 100 J/m; free rolling s = 0:
    # T/r per wheel, the rolling-resistance force.
    assert float(energy_per_metre(2.0, 0.1, 0.2, wheels=4)) == pytest.approx(100.0, rel=1e-15)
    assert float(energy_per_metre(0.5, 0.25, 0.0)) == pytest.approx(2.0, rel=1e-15)
    assert math.isinf(float(energy_per_metre(1.0, 0.1, 1.0)))


WHEELS = jw.paper_wheel(np.array([3000.0, 8000.0]))
ROVER = Rover(mass=20.0, wheels=4, gravity=9.81)


@pytest.fixture(scope="module")
def slopes():
    return steepest_slope(SOIL, WHEELS, ROVER, OPTIONS, max_slip=0.6)


def test_operating_point_delivers_the_required_drawbar(slopes):
    theta = math.radians(10.0)
    load, dp_req = ROVER.load(theta), ROVER.drawbar_required(theta)
    op = operating_point(SOIL, WHEELS, load, dp_req, OPTIONS, wheels=ROVER.wheels)
    assert op["reachable"].all() and op["valid"].all()
    p = jw.performance(SOIL, WHEELS, load, op["slip"], OPTIONS)
    np.testing.assert_allclose(np.asarray(p.DP), dp_req, rtol=1e-8)
    np.testing.assert_allclose(op["torque_Nm"], np.asarray(p.T), rtol=1e-10)
    by_hand = ROVER.wheels * np.asarray(p.T) / (0.1 * (1.0 - op["slip"]))
    np.testing.assert_allclose(op["energy_J_per_m"], by_hand, rtol=1e-10)
    # the smallest such slip: a finer grid below s* stays short of DP_req
    grid = jw.sweep(SOIL, jw.paper_wheel(np.array([3000.0, 8000.0])[:, None]), load,
                    np.linspace(0.0, 1.0, 201), OPTIONS)  # fmt: skip
    for i in range(2):
        below = np.linspace(0.0, 1.0, 201) < op["slip"][i] - 1e-3
        assert (np.asarray(grid.DP)[i, 0][below] < dp_req).all()


def test_steepest_slope_is_the_limit_of_the_public_sweep(slopes):
    """At θ*, the best DP over slips ≤ 0.6 equals M g sin θ*/N (the sweep at W(θ*));
    0.2° steeper it falls short, 0.2° gentler it is met."""
    assert np.isfinite(slopes).all() and (slopes > math.radians(5)).all()
    slips = np.linspace(0.0, 0.6, 13)
    for i, theta in enumerate(slopes):
        w = jw.paper_wheel(float(WHEELS.P_w[i]))
        for d, met in ((-math.radians(0.2), True), (math.radians(0.2), False)):
            out = jw.sweep(SOIL, w, ROVER.load(theta + d), slips, OPTIONS)
            best = float(np.max(np.where(np.asarray(out.valid), np.asarray(out.DP), -np.inf)))
            assert (best >= ROVER.drawbar_required(theta + d)) is met
        out = jw.sweep(SOIL, w, ROVER.load(theta), slips, OPTIONS)
        best = float(np.max(np.where(np.asarray(out.valid), np.asarray(out.DP), -np.inf)))
        assert best == pytest.approx(ROVER.drawbar_required(theta), rel=1e-4)
    # the softer wheel has the better traction on this soil
    assert slopes[0] > slopes[1]


def test_a_hand_computed_slope_limit(slopes):
    """If the best drawbar over slips were a fixed fraction μ of W, tan θ* = μ. For these
    wheels DP_max/W varies with W, so the check is the fixed point itself: with μ(θ) the
    sweep's DP_max/W at W(θ*), θ* = atan μ(θ*) (the default slips, 13 in [0, 0.6])."""
    for i, theta in enumerate(slopes):
        w = jw.paper_wheel(float(WHEELS.P_w[i]))
        out = jw.sweep(SOIL, w, ROVER.load(theta), np.linspace(0.0, 0.6, 13), OPTIONS)
        mu = float(np.max(np.asarray(out.DP))) / ROVER.wheel_load(theta)
        assert theta == pytest.approx(math.atan(mu), abs=2e-5)


@pytest.mark.parametrize(
    "bad, match",
    [
        (dict(slips=np.zeros((2, 2))), "slips"),
        (dict(slips=[0.2, 1.5]), "slips"),
        (dict(slips=[0.2], slip_angle=2.0), "slip_angle"),
        (dict(bisections=65), "bisections"),
        (dict(n_theta=2), "n_theta"),
        (dict(max_slip=0.0), "max_slip"),
    ],
)
def test_rover_figures_refuse_bad_options(bad, match):
    """Checked before anything is traced: the message names the option."""
    theta = math.radians(10.0)
    with pytest.raises(ValueError, match=match):
        rover_figures(SOIL, WHEELS, ROVER.load(theta), ROVER.drawbar_required(theta), ROVER, OPTIONS, **bad)


def test_rover_figures_sweep_is_the_public_sweep():
    """``rover_figures(..., slips=)`` evaluates the sweep's points in its own loop: every
    leaf of the Performance (forces, sinkage, masked static state, each validity flag)
    equals :func:`jaxwheel.sweep`'s to 1e-12, NaN where it has NaN. The softest wheel has
    no static equilibrium under this load (its row is NaN and flagged)."""
    theta = math.radians(10.0)
    pressures = np.array([1250.0, 3000.0, 8000.0])
    slips = np.array([-0.2, 0.0, 0.1, 0.3, 0.6, 1.0])
    case = (SOIL, jw.paper_wheel(pressures), ROVER.load(theta), ROVER.drawbar_required(theta), ROVER, OPTIONS)
    out = rover_figures(*case, slips=slips)
    ref = jw.sweep(SOIL, jw.paper_wheel(pressures[:, None]), ROVER.load(theta), slips, OPTIONS)
    got_leaves, got_tree = jax.tree_util.tree_flatten(out["sweep"])
    ref_leaves, ref_tree = jax.tree_util.tree_flatten(ref)
    assert got_tree == ref_tree
    for got, want in zip(got_leaves, ref_leaves, strict=True):
        got, want = np.asarray(got), np.broadcast_to(np.asarray(want)[:, 0], np.shape(got))
        if got.dtype == bool:
            assert (got == want).all()
        else:
            np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-300)
    valid = np.asarray(out["sweep"].valid)
    assert not valid[0].any() and valid[1:].all()
    assert np.isnan(np.asarray(out["sweep"].static.z0)[0]).all()


def test_float32_inputs_give_float32_figures_close_to_float64():
    """The figures follow the inputs' float type (tests run with x64 on): float32 soil,
    wheels and load give float32 arrays, within the library's float32 bound (1e-5,
    docs/model.md) of the float64 figures; the same reachability and validity."""
    theta = math.radians(10.0)
    f32 = lambda tree: jax.tree_util.tree_map(np.float32, tree)  # noqa: E731
    load, dp_req = ROVER.load(theta), ROVER.drawbar_required(theta)
    ref = rover_figures(SOIL, WHEELS, load, dp_req, ROVER, OPTIONS)
    got = rover_figures(f32(SOIL), f32(WHEELS), f32(load), dp_req, ROVER, OPTIONS)
    for key in ("slip", "torque_Nm", "eta", "energy_J_per_m", "steepest_slope"):
        assert got[key].dtype == np.float32, key
        np.testing.assert_allclose(got[key], ref[key], rtol=1e-5, err_msg=key)
    assert (got["valid"] == ref["valid"]).all() and (got["reachable"] == ref["reachable"]).all()
