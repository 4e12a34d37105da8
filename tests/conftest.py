"""Test configuration: float64 on (the library never does this itself), shared cases.

Compiled functions are shared across tests through module-level jitted callables and
session-scoped fixtures: JAX compile time dominates the suite on 2 cores.
"""

from __future__ import annotations

import math
import os
import shutil
import tempfile

# XLA's CPU compilation is most of the suite's time (~80 %, measured with jax.monitoring's
# compile events), and the tests' small grids run in milliseconds: compile with LLVM's
# cheap pipeline (about half the compile time; the values agree with an optimised build
# to rounding: the golden tests hold at 1e-12) and XLA's legacy loop emitters, the
# "latency" profile of jaxwheel._compile for every program (test_solver.py and
# test_gradients_slip.py: 67 s -> 43 s). Set before JAX starts its CPU backend; a
# user's own XLA_FLAGS come first and JAXWHEEL_TEST_FULL_OPT=1 keeps XLA's defaults
# (the code generation users' sweeps get: run it so before a release).
FAST_COMPILE_FLAGS = (
    "--xla_backend_optimization_level=0 --xla_llvm_disable_expensive_passes=true"
    " --xla_cpu_use_fusion_emitters=false"
)
if not os.environ.get("JAXWHEEL_TEST_FULL_OPT"):
    os.environ["XLA_FLAGS"] = f"{os.environ.get('XLA_FLAGS', '')} {FAST_COMPILE_FLAGS}".strip()

import jax  # noqa: E402

jax.config.update("jax_enable_x64", True)
# The CLI tests call main() in-process: keep its compilation cache out of the user's home.
os.environ.setdefault("JAXWHEEL_NO_CACHE", "1")
#: The suite's own persistent compilation cache, one temporary folder per run shared by
#: the pytest-xdist workers (they inherit it from the controller): modules drop their
#: compiled programs (below), and a program compiled again in a later module or on the
#: other worker is read back instead of compiled. Removed when the run ends.
TEST_JIT_CACHE_ENV = "JAXWHEEL_TEST_JIT_CACHE"

import pytest  # noqa: E402

import jaxwheel as jw  # noqa: E402


def pytest_configure(config):
    if TEST_JIT_CACHE_ENV not in os.environ:  # the controller (or a run without xdist)
        os.environ[TEST_JIT_CACHE_ENV] = tempfile.mkdtemp(prefix="jaxwheel-test-jit-")
        config._jaxwheel_jit_cache_owner = True
    jax.config.update("jax_compilation_cache_dir", os.environ[TEST_JIT_CACHE_ENV])
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)
    jax.config.update("jax_persistent_cache_min_entry_size_bytes", 0)


def pytest_unconfigure(config):
    if getattr(config, "_jaxwheel_jit_cache_owner", False):
        shutil.rmtree(os.environ.pop(TEST_JIT_CACHE_ENV), ignore_errors=True)


#: Test files in order of measured cost, heaviest first (-n 0 --durations per file, and
#: the full run's slowest tests). pytest-xdist hands whole files to the two workers in
#: collection order (--dist loadfile --no-loadscope-reorder, pyproject.toml; its default
#: orders files by their number of tests, which put heavy files of few tests, such as
#: a single subprocess run, last): heavy files start first and light ones fill the end,
#: so neither worker is left alone with a long file. Files not named follow, in name order.
HEAVY_FIRST = (
    "test_docs_design.py",
    "test_optimize_pressure.py",
    "test_grousers.py",
    "test_lateral.py",
    "test_golden_outputs.py",
    "test_docs_examples.py",
    "test_core_transforms.py",
    "test_core_edges.py",
    "test_solver.py",
    "test_fit.py",
    "test_cli_design.py",
    "test_cli_sweep.py",
    "test_rover.py",
    "test_rft.py",
    "test_xla_defaults.py",
    "test_second_order.py",
    "test_rft_cli.py",
    "test_cli_fit_wheels.py",
    "test_trig.py",
    "test_cli_fit3d.py",
    "test_properties.py",
    "test_core_gradients.py",
    "test_float32_3d.py",
    "test_fit3d.py",
    "test_optimize_independent.py",
    "test_cache.py",
    "test_benchmarks_agree.py",
)


def pytest_collection_modifyitems(session, config, items):
    rank = {name: i for i, name in enumerate(HEAVY_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))  # stable: in-file order kept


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
