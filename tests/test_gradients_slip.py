"""Reverse-mode gradients against central differences (float64) at braking slip and with
respect to slip itself (test_core_gradients.py covers s = 0.3 only)."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxwheel as jw

SOIL = jw.paper_soil()
LOAD = jw.Load(W=5.0 * 9.81)
WHEEL = jw.paper_wheel(10000.0)  # θ_m > θ_t and a rear arc
OUTPUTS = ("z", "DP", "T")


@jax.jit
def _out(slip, c, k_phi):
    p = jw.performance(SOIL.replace(c=c, k_phi=k_phi), WHEEL, LOAD, slip)
    return jnp.stack([getattr(p, k) for k in OUTPUTS])


_JAC = jax.jit(jax.jacrev(_out, argnums=(0, 1, 2)))


@pytest.mark.parametrize("slip", [-0.6, -0.3, 0.3, 0.7])
def test_gradients_wrt_slip_and_soil_match_central_differences(slip):
    x = (slip, 800.0, 8.14e5)
    jac = [np.asarray(g) for g in _JAC(*x)]
    val = np.asarray(_out(*x))
    for i in range(3):
        h = 1e-6 if i == 0 else 1e-5 * x[i]
        up = list(x)
        dn = list(x)
        up[i] += h
        dn[i] -= h
        fd = (np.asarray(_out(*up)) - np.asarray(_out(*dn))) / (2 * h)
        atol = 1e-9 * np.abs(val) / max(abs(x[i]), 1e-3)
        assert np.all(np.abs(jac[i] - fd) <= 1e-6 * np.abs(fd) + atol), (slip, i, jac[i], fd)
