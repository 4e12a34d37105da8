"""The golden 2-D fits' inference recomputed without the fit code (tests/golden/fit*.json).

``fit.json`` (the CMU rigid wheel, σ estimated) and ``fit_synthetic.json`` (a flexible
wheel, σ given per row) are the fit command's own output, held by test_golden_outputs.py
as regression guards. Here their correlation, standard errors, σ, dof, cost and χ²_red
are recomputed at the recorded optimum from the residuals of the public
:func:`jaxwheel.performance` (one batched call: the optimum and its ± perturbations) and
a central-difference Jacobian in the physical parameters, with the data read by numpy and
the wheel, soil and model options the file records:

    r_i = (m_q(θ; W_i, s_i) − y_iq) / σ_iq,   J = ∂r/∂θ (central differences, h = 1e-6 |θ_j|)
    σ_q² = SSR_q / (m_q − p m_q / m)   (a quantity without σ),   Cov = (JᵀJ)⁻¹
    cost = ½ Σ r²,  dof = m − p,  χ²_red = 2 cost / dof  (only when every σ is given).

This is the computation of test_fit3d.py for the 3-D fit, written out in numpy.

The CMU optimum puts one row (W = 26.1 N, s = 0.5) on the edge of static equilibrium: a
1e-6 relative decrease of k_phi (or increase of n) leaves it without one (the rigid wheel
sinks to the axle), so those columns use a one-sided difference there (steps of 1e-5 |θ|
leave some row without a value on both sides).
"""

from __future__ import annotations

import json
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxwheel as jw

GOLDEN = Path(__file__).parent / "golden"
FIELD = {"drawbar_N": "DP", "torque_Nm": "T", "sinkage_m": "z"}
REL_STEP = 1e-6


@jax.jit(static_argnames=("options",))
def _model(soil, wheel, W, slip, options):
    p = jw.performance(soil, wheel, jw.Load(W=W), slip, options)
    return jnp.stack([p.DP, p.T, p.z], axis=-1)


def _case(name: str):
    g = json.loads((GOLDEN / name).read_text(encoding="utf-8"))
    data = np.genfromtxt((GOLDEN / g["data"]).resolve(), delimiter=",", names=True)
    w = g["wheel"]
    if w["rigid"]:
        wheel = jw.Wheel.rigid_wheel(w["D"], w["b"])
    else:
        wheel = jw.Wheel(D=w["D"], b=w["b"], P_w=w["P_w"], h=w["h"], k_e=w["k_e"])
    return g, data, wheel, jw.ModelOptions(**g["model_options"])


def _derivative(f: np.ndarray, f0: np.ndarray, h: float) -> np.ndarray:
    """Central difference (f(+h) − f(−h)) / 2h from rows f[0..3] = f(+h), f(−h), f(+2h),
    f(−2h); where one side has no model value (a row on the static-equilibrium edge), the
    one-sided second-order difference on the other, ±(−3 f(0) + 4 f(±h) − f(±2h)) / 2h."""
    central = (f[0] - f[1]) / (2 * h)
    forward = (-3 * f0 + 4 * f[0] - f[2]) / (2 * h)
    backward = (3 * f0 - 4 * f[1] + f[3]) / (2 * h)
    return np.where(np.isfinite(central), central, np.where(np.isfinite(forward), forward, backward))


def _independent(name: str):
    """(golden, names, residual blocks per quantity, J (m, p), σ per quantity or None)."""
    g, data, wheel, options = _case(name)
    names = list(g["params"])
    theta = np.array([g["soil"][n] for n in names])
    steps = REL_STEP * np.abs(theta)
    # Soil lanes: the optimum, then θ_j + k h_j for k = 1, −1, 2, −2.
    ks = (1, -1, 2, -2)
    lanes = np.tile(theta, (1 + len(ks) * len(names), 1))
    for j, h in enumerate(steps):
        for i, k in enumerate(ks):
            lanes[1 + len(ks) * j + i, j] += k * h
    fields = {f: np.full((lanes.shape[0], 1), float(v)) for f, v in g["soil"].items()}
    for j, n in enumerate(names):
        fields[n] = lanes[:, j : j + 1]
    y = np.asarray(_model(jw.Soil(**fields), wheel, data["load_N"], data["slip"], options))
    qs = [q for q in FIELD if q in data.dtype.names]
    res, jac, sig = [], [], {}
    for q in qs:
        col = list(FIELD).index(q)
        res.append(y[0, :, col] - data[q])
        jac.append(
            np.stack(
                [
                    _derivative(y[1 + len(ks) * j :, :, col], y[0, :, col], steps[j])
                    for j in range(len(names))
                ],
                axis=1,
            )
        )
    m, p = sum(r.size for r in res), len(names)
    rw, Jw = [], []
    for q, r, J in zip(qs, res, jac, strict=True):
        if f"sigma_{q}" in data.dtype.names:
            s = data[f"sigma_{q}"]
            sig[q] = None
        else:
            s = np.full(r.size, np.sqrt(np.sum(r**2) / (r.size - p * r.size / m)))
            sig[q] = float(s[0])
        rw.append(r / s)
        Jw.append(J / s[:, None])
    return g, names, np.concatenate(rw), np.concatenate(Jw), sig


def _covariance(J: np.ndarray) -> np.ndarray:
    """(JᵀJ)⁻¹, inverted in the unit-diagonal scaling (the CMU JᵀJ spans 12 decades)."""
    A = J.T @ J
    d = np.sqrt(np.diag(A))
    return np.linalg.inv(A / np.outer(d, d)) / np.outer(d, d)


@pytest.mark.parametrize(
    "name, corr_atol, se_rtol",
    [
        # σ given per row, well conditioned: measured |Δcorr| 1.5e-9, stderr 2.6e-9 relative.
        ("fit_synthetic.json", 2e-8, 3e-8),
        # The CMU fit: JᵀWJ's scaled eigenvalues span 1.9e-5 … 6.3 (k_phi, n correlate at
        # +0.9992), so the differences' rounding (~1e-10 of J) is amplified: measured
        # |Δcorr| 1.3e-5, stderr 1.7e-5 relative (8.5e-5 with h = 1e-7 |θ|: rounding-limited).
        ("fit.json", 1e-4, 1e-4),
    ],
)
def test_fit_inference_matches_an_independent_computation(name, corr_atol, se_rtol):
    g, names, r, J, sig = _independent(name)
    m, p = r.size, len(names)
    assert g["dof"] == m - p
    assert g["n_rows"] * len(sig) == m
    cost = 0.5 * float(r @ r)
    assert g["cost"] == pytest.approx(cost, rel=1e-9)
    if all(s is None for s in sig.values()):
        assert g["chi2_reduced"] == pytest.approx(2 * cost / (m - p), rel=1e-9)
    else:
        assert g["chi2_reduced"] is None  # σ from the residuals: χ²_red is 1 by construction
    for q, s in sig.items():
        if s is None:
            assert g["sigma"][q] is None
        else:
            assert g["sigma"][q] == pytest.approx(s, rel=1e-9)
    cov = _covariance(J)
    se = np.sqrt(np.diag(cov))
    np.testing.assert_allclose([g["stderr"][n] for n in names], se, rtol=se_rtol)
    np.testing.assert_allclose(np.array(g["correlation"]), cov / np.outer(se, se), rtol=0, atol=corr_atol)
