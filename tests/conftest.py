"""Test configuration: float64 on (the library never does this itself), shared cases.

Compiled functions are shared across tests through module-level jitted callables and
session-scoped fixtures: JAX compile time dominates the suite on 2 cores.
"""

from __future__ import annotations

import math
import os

import jax

jax.config.update("jax_enable_x64", True)
# The CLI tests call main() in-process: keep its compilation cache out of the user's home.
os.environ.setdefault("JAXWHEEL_NO_CACHE", "1")

import pytest  # noqa: E402

import jaxwheel as jw  # noqa: E402


@pytest.fixture(scope="session")
def paper():
    """Table 2's soil, four wheels and load (g = 9.81)."""
    return jw.paper_case()


@pytest.fixture(scope="session")
def soil():
    return jw.paper_soil()


@pytest.fixture(scope="session")
def flexible_wheel():
    """P_w = 5000 Pa: clearly flexible, not bottomed out (θ_t ≈ 25°)."""
    return jw.paper_wheel(5000.0)


@pytest.fixture(scope="session")
def rigid_wheel():
    return jw.Wheel.rigid_wheel(D=0.2, b=0.1)


@pytest.fixture(scope="session")
def load():
    return jw.Load(W=5.0 * 9.81)


def deg(x: float) -> float:
    return math.radians(x)


@pytest.fixture(autouse=True, scope="module")
def _release_compiled_programs():
    """Drop JAX's compiled programs after each test module.

    Functions shared within a module stay compiled for its tests; across modules the
    suite compiles several hundred large programs (3-D forces, Hessians, property
    batches), and holding all of them made XLA abort while compiling late in a full run
    on this 2-core, 24 GiB machine (each module alone passes).
    """
    yield
    import gc

    jax.clear_caches()
    gc.collect()
