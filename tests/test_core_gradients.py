"""Reverse-mode gradients through both implicit solves against central finite differences."""

from __future__ import annotations

import dataclasses
import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from jax.test_util import check_grads

import jaxwheel as jw

SLIP = 0.3
OUTPUTS = ("z", "DP", "T", "eta")


@jax.jit
def _outputs(soil, wheel, load):
    p = jw.performance(soil, wheel, load, SLIP)
    return jnp.stack([getattr(p, k) for k in OUTPUTS])


#: The Jacobian of _outputs jitted whole: one program per wheel kind (jacrev of the jitted
#: function compiles a forward and a backward program for each).
_JACOBIAN = jax.jit(jax.jacrev(_outputs, argnums=(0, 1, 2)))


def _fields(obj):
    return [f.name for f in dataclasses.fields(obj) if not f.metadata.get("static")]


def _fd(fn, soil, wheel, load, which, name, rel_step=1e-5):
    objs = {"soil": soil, "wheel": wheel, "load": load}
    x = float(getattr(objs[which], name))
    h = rel_step * abs(x) if x != 0 else 1e-7
    up = dict(objs, **{which: dataclasses.replace(objs[which], **{name: x + h})})
    dn = dict(objs, **{which: dataclasses.replace(objs[which], **{name: x - h})})
    return (np.asarray(fn(**up)) - np.asarray(fn(**dn))) / (2 * h), x


WHEELS = {
    "flexible_5000": lambda: jw.paper_wheel(5000.0),
    "flexible_10000": lambda: jw.paper_wheel(10000.0),  # θ_m > θ_t and a rear arc
    "rigid": lambda: jw.Wheel.rigid_wheel(0.2, 0.1),
}


@pytest.mark.parametrize("case", list(WHEELS))
def test_reverse_gradients_match_central_differences(soil, load, case):
    wheel = WHEELS[case]()
    fn = _outputs
    val = np.asarray(fn(soil, wheel, load))
    assert np.all(np.isfinite(val))
    jac = _JACOBIAN(soil, wheel, load)
    checked = 0
    for which, obj, jac_obj in zip(("soil", "wheel", "load"), (soil, wheel, load), jac, strict=True):
        for name in _fields(obj):
            g = np.asarray(getattr(jac_obj, name))
            assert np.all(np.isfinite(g)), (which, name)
            if wheel.rigid and name in ("P_w", "h", "k_e"):
                assert np.all(g == 0.0), name  # these do not enter a rigid wheel
                continue
            if which == "soil" and name in jw.SOIL_3D_FIELDS:
                # n_1, gamma: the 3-D model's, not read by the seed model (gamma = 0 is its
                # lower bound, so no central difference); tests/test_lateral.py checks them.
                assert np.all(g == 0.0), name
                continue
            if name == "grouser_height" and wheel.grouser_count == 0:
                # A smooth wheel does not read it (and it must stay 0 there, so there is
                # no central difference); tests/test_grousers.py checks it with grousers.
                assert np.all(g == 0.0), name
                continue
            fd, x = _fd(fn, soil, wheel, load, which, name)
            # absolute floor: FD round-off ~ 1e-16 |f| / (1e-5 |x|)
            atol = 1e-9 * np.abs(val) / max(abs(x), 1e-12)
            bad = np.abs(g - fd) > 1e-6 * np.abs(fd) + atol
            assert not np.any(bad), f"{case}: d{OUTPUTS}/d{which}.{name}: AD {g} vs FD {fd}"
            checked += 1
    assert checked == (12 if wheel.rigid else 15)  # every float field (rigid: no P_w, h, k_e)


@pytest.mark.parametrize("case", ["flexible_10000"])
def test_check_grads_reverse_mode(soil, load, case):
    wheel = WHEELS[case]()

    def dp_of_soil(c, k_phi, phi, a_1):
        s = soil.replace(c=c, k_phi=k_phi, phi=phi, a_1=a_1)
        return jw.performance(s, wheel, load, SLIP).DP

    args = (jnp.asarray(800.0), jnp.asarray(8.14e5), jnp.asarray(math.radians(37.2)), jnp.asarray(0.15))
    check_grads(dp_of_soil, args, order=1, modes=["rev"], eps=1e-6, rtol=1e-5, atol=1e-8)


def test_gradient_of_static_deflection(soil, load):
    """dδ_t/dP_w through the static custom_vjp against central differences."""
    wheel = jw.paper_wheel(5000.0)
    f = jax.jit(lambda P: jw.static_state(soil, wheel.replace(P_w=P), load).delta_t)
    g = float(jax.jit(jax.grad(f))(5000.0))
    fd = (float(f(5000.0 + 0.05)) - float(f(5000.0 - 0.05))) / 0.1
    assert g < 0  # a stiffer wheel deflects less
    assert g == pytest.approx(fd, rel=1e-6)
