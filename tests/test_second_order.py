"""Second order through the solves: reverse over reverse works; forward mode does not.

``jax.custom_vjp`` (the implicit-function backward pass of both solves) has no JVP rule,
so ``jax.jacfwd``/``jax.hessian`` (forward over reverse) stop with JAX's error, while
``jax.jacrev(jax.jacrev(f))`` differentiates the backward pass itself. The README gives
the recipe; here it is checked against central differences of the exact gradient.
"""

from __future__ import annotations

import jax
import numpy as np
import pytest

import jaxwheel as jw

SOIL, WHEELS, LOAD = jw.paper_case()
# A small rule and scan: this test is about the AD machinery, and compile time dominates.
TREAD = jw.ModelOptions(torque="tread", quad_order=8, scan_points=8, refine_steps=8)


def eta(P_w):
    wheel = WHEELS[2].replace(P_w=P_w)
    st = jw.solve_static(SOIL, wheel, LOAD, TREAD)
    return jw.solve_dynamic(SOIL, wheel, LOAD, st, 0.2, TREAD).eta


def test_reverse_over_reverse_matches_differences_of_the_gradient():
    P = 5000.0
    second = float(jax.jit(jax.jacrev(jax.jacrev(eta)))(P))
    grad = jax.jit(jax.grad(eta))
    h = 5.0  # Pa; the gradient is smooth on this scale (no flag changes between P ± h)
    fd = (float(grad(P + h)) - float(grad(P - h))) / (2 * h)
    assert np.isfinite(second) and second != 0.0
    np.testing.assert_allclose(second, fd, rtol=1e-5)


def test_forward_mode_is_refused_with_jax_error():
    with pytest.raises(TypeError, match="can't apply forward-mode autodiff"):
        jax.jacfwd(eta)(5000.0)
