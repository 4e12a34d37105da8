"""Composition with JAX transformations: eager = jit = vmap, grad of jit, no retracing, dtype,
broadcasting, chunking, the result pytree (edge cases and bad lanes: test_core_edges.py)."""

from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxwheel as jw
from jaxwheel import _batched

SLIPS = np.array([0.0, 0.2, 0.5, 1.0])


def _dp(soil, wheel, load, s):
    return jw.performance(soil, wheel, load, s).DP


def test_eager_jit_vmap_sweep_agree(soil, flexible_wheel, load):
    sweep = jw.sweep(soil, flexible_wheel, load, SLIPS)
    jitted = jax.jit(_dp)
    vmapped = jax.vmap(lambda s: _dp(soil, flexible_wheel, load, s))(jnp.asarray(SLIPS))
    for i, s in enumerate(SLIPS):
        assert float(jitted(soil, flexible_wheel, load, s)) == pytest.approx(float(sweep.DP[i]), rel=1e-12)
    np.testing.assert_allclose(np.asarray(vmapped), np.asarray(sweep.DP), rtol=1e-12)
    eager = float(jw.performance(soil, flexible_wheel, load, 0.5).DP)  # no user-level transform
    assert eager == pytest.approx(float(sweep.DP[2]), rel=1e-12)


def test_grad_of_jit_equals_jit_of_grad_and_vmap_of_grad(soil, flexible_wheel, load):
    f = lambda kphi, s: _dp(soil.replace(k_phi=kphi), flexible_wheel, load, s)  # noqa: E731
    jit_of_grad = jax.jit(jax.grad(f))  # one compilation for the scalar calls below
    g1 = jax.grad(jax.jit(f))(8.14e5, 0.4)
    g2 = jit_of_grad(8.14e5, 0.4)
    assert float(g1) == pytest.approx(float(g2), rel=1e-12)
    gv = jax.vmap(jax.grad(f), in_axes=(None, 0))(8.14e5, jnp.asarray(SLIPS))
    loop = [float(jit_of_grad(8.14e5, float(s))) for s in SLIPS]
    np.testing.assert_allclose(np.asarray(gv), loop, rtol=1e-12)


def test_repeated_sweep_does_not_recompile(soil, flexible_wheel, load):
    jw.sweep(soil, flexible_wheel, load, SLIPS)
    before = _batched._sweep_core._cache_size()
    other = soil.replace(c=900.0, k_phi=7.0e5)
    jw.sweep(other, flexible_wheel.replace(P_w=6000.0), jw.Load(40.0), SLIPS + 0.01 * (SLIPS < 1))
    assert _batched._sweep_core._cache_size() == before


def test_float32_follows_input_and_is_close_to_float64(soil, flexible_wheel, load):
    f32 = lambda obj: jax.tree_util.tree_map(lambda x: np.float32(x), obj)  # noqa: E731
    p32 = jw.sweep(f32(soil), f32(flexible_wheel), f32(load), SLIPS.astype(np.float32))
    p64 = jw.sweep(soil, flexible_wheel, load, SLIPS)
    assert p32.DP.dtype == jnp.float32 and p32.z.dtype == jnp.float32
    assert p64.DP.dtype == jnp.float64
    for key in ("z", "DP", "T", "Fz"):
        a, b = np.asarray(getattr(p32, key), np.float64), np.asarray(getattr(p64, key))
        np.testing.assert_allclose(a, b, rtol=1e-4, atol=1e-4 * np.max(np.abs(b)), err_msg=key)
    eta32, eta64 = np.asarray(p32.eta[:-1], np.float64), np.asarray(p64.eta[:-1])
    np.testing.assert_allclose(eta32, eta64, rtol=1e-4, atol=1e-5)


def test_soils_and_loads_broadcast(soil, flexible_wheel):
    soils = soil.replace(k_phi=np.array([6e5, 8.14e5]))
    loads = jw.Load(W=np.array([[30.0], [45.0], [60.0]]))
    out = jw.sweep(soils, flexible_wheel, loads, SLIPS)
    assert out.z.shape == (3, 2, len(SLIPS))
    single = jw.sweep(soil.replace(k_phi=6e5), flexible_wheel, jw.Load(45.0), SLIPS)
    np.testing.assert_allclose(np.asarray(out.z[1, 0]), np.asarray(single.z), rtol=1e-12)
    # sinkage rises with load, and drops with a stiffer soil
    assert np.all(np.diff(np.asarray(out.z), axis=0) > 0)
    assert np.all(np.asarray(out.z[:, 1]) < np.asarray(out.z[:, 0]))


def test_chunked_sweep_equals_unchunked(soil, flexible_wheel, load):
    a = jw.sweep(soil, flexible_wheel, load, SLIPS)
    b = jw.sweep(soil, flexible_wheel, load, SLIPS, chunk_size=3)
    np.testing.assert_allclose(np.asarray(a.DP), np.asarray(b.DP), rtol=1e-14)


def test_result_is_a_pytree_with_flags(soil, flexible_wheel, load):
    p = jw.performance(soil, flexible_wheel, load, 0.3)
    names = {f.name for f in dataclasses.fields(p)}
    assert {"z", "z_flat", "DP", "T", "eta", "validity", "sections", "static"} <= names
    assert float(p.z_flat) == pytest.approx(float(p.z - p.static.delta_t))
    sec = p.sections
    assert float(sec.Fz) == pytest.approx(float(p.Fz), rel=1e-14)
    assert float(p.DP) == pytest.approx(float(sec.H - sec.R_c - p.R_w), rel=1e-12)
    assert p.validity.reasons() == []


_CAST_IN_A_FRESH_PROCESS = """
import warnings
import jax
import numpy as np
import jaxwheel as jw
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    narrow = jw.cast_tree(1.0, np.float64)  # x64 off: float32, and JAX's warning
print(narrow.dtype, any("float64" in str(w.message) for w in caught))
jax.config.update("jax_enable_x64", True)
soil = jw.soil_preset("paper")
ones32 = jax.numpy.ones(2, np.float32)
with jax.log_compiles(True):
    out = jw.cast_tree((soil, 2.0, np.float32(3.0), [1.0, 2.0], ones32), np.float64)
print(sorted({str(x.dtype) for x in jax.tree_util.tree_leaves(out)}))
"""


def test_cast_tree_casts_numbers_on_the_host():
    """Python and NumPy numbers are cast by NumPy and placed on the device; only the JAX
    array is cast by JAX. JAX's own cast of a Python number compiles a program
    (``convert_element_type``) in a fresh process, so that process compiles exactly one.
    A dtype the process cannot hold (float64 without x64) is still JAX's to truncate,
    with its warning."""
    import subprocess
    import sys

    code = _CAST_IN_A_FRESH_PROCESS
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split("\n")[:2] == ["float32 True", "['float64']"], out.stdout
    assert out.stderr.count("Finished XLA compilation") == 1, out.stderr
