"""The optimiser's objectives against references built without the objective code.

* ``MeanEtaOverBand``: its Gauss–Legendre band mean against an adaptive
  ``scipy.integrate.quad`` of η(s) = ``jw.performance(...).eta`` over the band, divided by
  the band width (the model is the library's; the slip integral is independent).
* ``EtaAtDrawbar``: at the returned operating slip s*, ``jw.performance`` gives
  DP(s*) = DP_required, η(s*) is the objective's value, and DP < DP_required on a grid of
  slips below s* (s* is the *smallest* root).
"""

from __future__ import annotations

import warnings

import jax
import numpy as np
import pytest
from jaxwheel.optimize import EtaAtDrawbar, EtaAtSlip, MeanEtaOverBand
from scipy import integrate

import jaxwheel as jw

SOIL = jw.paper_soil()
LOAD = jw.Load(W=5.0 * 9.81)
OPTIONS = jw.ModelOptions(torque="tread")
#: |DP(s*) − DP_req| / W: measured ≤ 4e-17.
DP_TOL = 1e-10
WHEELS = {"flexible_5000": jw.paper_wheel(5000.0), "nearly_rigid_10000": jw.paper_wheel(10000.0)}


@jax.jit
def _perf(wheel, slip):
    p = jw.performance(SOIL, wheel, LOAD, slip, OPTIONS)
    return p.eta, p.DP


@jax.jit
def _evaluate(objective, wheel):
    """One objective evaluation; an objective is a pytree, so a new band or DP reuses it."""
    return objective.evaluate(SOIL, wheel, LOAD, OPTIONS)


def _eta(wheel, s):
    return float(_perf(wheel, s)[0])


def _dp(wheel, s):
    return float(_perf(wheel, s)[1])


#: Band -> tolerance on the 8-point band mean: measured 5.4e-10 on [0.1, 0.4]; on the wide
#: band [0.05, 0.8] the 8-point rule itself is the limit (6.8e-6 flexible, 5.6e-6 nearly
#: rigid). Held to ~10x each.
BANDS = {(0.1, 0.4): 5e-9, (0.05, 0.8): 7e-5}


@pytest.mark.parametrize("band", list(BANDS))
@pytest.mark.parametrize("case", list(WHEELS))
def test_band_mean_matches_adaptive_quadrature_of_eta(case, band):
    wheel = WHEELS[case]
    s0, s1 = band
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        integral, err = integrate.quad(lambda s: _eta(wheel, s), s0, s1, epsabs=0.0, epsrel=1e-11, limit=100)
    reference = integral / (s1 - s0)
    value = float(_evaluate(MeanEtaOverBand(s0, s1), wheel).eta)
    rel = abs(value - reference) / abs(reference)
    assert rel <= BANDS[band], (value, reference, rel)


@pytest.mark.parametrize("dp_required", [2.0, 8.0])
@pytest.mark.parametrize("case", list(WHEELS))
def test_eta_at_drawbar_operates_at_the_required_pull(case, dp_required):
    wheel = WHEELS[case]
    ev = _evaluate(EtaAtDrawbar(dp_required), wheel)
    s_star = float(ev.slip)
    assert bool(ev.drawbar_reachable) and 0.0 < s_star < 1.0
    W = float(LOAD.W)
    dp = _dp(wheel, s_star)
    assert abs(dp - dp_required) <= DP_TOL * W, (s_star, dp, dp_required)
    assert float(ev.eta) == pytest.approx(_eta(wheel, s_star), rel=1e-12)
    below = np.linspace(0.0, s_star, 12)[:-1]
    assert all(_dp(wheel, s) < dp_required for s in below)  # the smallest root
    # and consistent with EtaAtSlip at s*
    assert float(_evaluate(EtaAtSlip(s_star), wheel).eta) == pytest.approx(float(ev.eta), rel=1e-12)
