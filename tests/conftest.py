"""Test configuration: float64 on (the library never does this itself), shared cases.

Compiled functions are shared across tests through module-level jitted callables and
session-scoped fixtures: JAX compile time dominates the suite on 2 cores.
"""

from __future__ import annotations

import math
import os
import shutil
import tempfile
from pathlib import Path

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
# Locations with each operation's source line, not its whole traceback, as the CLI lowers
# (cli.main sets it for the process anyway): smaller modules to lower and compile.
jax.config.update("jax_include_full_tracebacks_in_locations", False)
# The CLI tests call main() in-process: keep its compilation cache out of the user's home.
os.environ.setdefault("JAXWHEEL_NO_CACHE", "1")
#: The suite's own persistent compilation cache, kept between runs and shared by the
#: pytest-xdist workers (they inherit its folder from the controller): a program compiled
#: in an earlier run, in an earlier module (modules drop their compiled programs, below) or
#: on the other worker is read back instead of compiled. Its entries are keyed by the
#: program (its debug locations stripped: not by the checkout's path), the compile options
#: (which name an XLA cache inside the folder: entries copied elsewhere are not read) and
#: the versions, so a changed program is compiled afresh. The folder is
#: ``<XDG_CACHE_HOME or ~/.cache>/jaxwheel-tests``, or JAXWHEEL_TEST_JIT_CACHE=<folder>;
#: JAXWHEEL_TEST_JIT_CACHE=fresh gives a temporary folder removed when the run ends
#: (every program compiled, as on a machine's first run). JAX loads and runs what it
#: finds there, so the folder is created with mode 0700 and used only while it is
#: private, as the CLI's cache (jaxwheel.cli._runtime.private_files); otherwise the run
#: uses a fresh one.
TEST_JIT_CACHE_ENV = "JAXWHEEL_TEST_JIT_CACHE"
#: Beyond this size the folder's oldest entries are deleted when a run starts, down to
#: half of it (a full run writes about 0.1 GB).
TEST_JIT_CACHE_BYTES = 2**30

import pytest  # noqa: E402

import jaxwheel as jw  # noqa: E402


def pytest_configure(config):
    if os.environ.get(COMPILE_LOG_ENV):
        jax.monitoring.register_event_duration_secs_listener(_on_duration)
    if not hasattr(config, "workerinput"):  # the controller (or a run without xdist)
        folder, config._jaxwheel_jit_cache_owner = _suite_cache_folder()
        os.environ[TEST_JIT_CACHE_ENV] = folder
    jax.config.update("jax_compilation_cache_dir", os.environ[TEST_JIT_CACHE_ENV])
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)
    jax.config.update("jax_persistent_cache_min_entry_size_bytes", 0)


def _suite_cache_folder() -> tuple[str, bool]:
    """(the folder of the suite's compilation cache, whether this run removes it at its end)."""
    from jaxwheel.cli._runtime.cache import cache_directory
    from jaxwheel.cli._runtime.private_files import private_directory

    chosen = os.environ.get(TEST_JIT_CACHE_ENV, "")
    if chosen != "fresh":
        folder = Path(chosen) if chosen else cache_directory().parent / "jaxwheel-tests"
        if private_directory(folder):  # else a CacheWarning, and a fresh folder
            _prune(folder)
            return str(folder), False
    return tempfile.mkdtemp(prefix="jaxwheel-test-jit-"), True


def _prune(folder: Path) -> None:
    """Delete the oldest entries of ``folder`` while it holds more than half of
    TEST_JIT_CACHE_BYTES, once it holds more than TEST_JIT_CACHE_BYTES."""
    entries = [(f.stat(), f) for f in folder.iterdir() if f.is_file() and not f.is_symlink()]
    size = sum(st.st_size for st, _ in entries)
    if size <= TEST_JIT_CACHE_BYTES:
        return
    for st, f in sorted(entries, key=lambda e: e[0].st_mtime):
        if size <= TEST_JIT_CACHE_BYTES // 2:
            break
        f.unlink(missing_ok=True)
        size -= st.st_size


def pytest_unconfigure(config):
    if getattr(config, "_jaxwheel_jit_cache_owner", False):
        shutil.rmtree(os.environ.pop(TEST_JIT_CACHE_ENV), ignore_errors=True)


#: Test files in order of measured cost, heaviest first (-n 0 wall time and compilations
#: per file, JAXWHEEL_TEST_COMPILE_LOG below, and the full run's slowest tests).
#: pytest-xdist hands whole files to the two workers in
#: collection order (--dist loadfile --no-loadscope-reorder, pyproject.toml; its default
#: orders files by their number of tests, which put heavy files of few tests, such as
#: a single subprocess run, last): heavy files start first and light ones fill the end,
#: so neither worker is left alone with a long file. Files not named follow, in name order.
HEAVY_FIRST = (
    "test_docs_design.py",
    "test_lateral.py",
    "test_optimize_pressure.py",
    "test_grousers.py",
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
    "test_cli_fit_wheels.py",
    "test_trig.py",
    "test_properties.py",
    "test_core_gradients.py",
    "test_float32_3d.py",
    "test_fit3d.py",
    "test_cli_fit3d.py",
    "test_optimize_independent.py",
    "test_cache.py",
    "test_rft_cli.py",
    "test_benchmarks_agree.py",
)


#: Opt-in compile accounting: JAXWHEEL_TEST_COMPILE_LOG=<file> appends one JSON line per
#: test file (per worker) with its XLA compilations (jax.monitoring's backend-compile
#: events less the persistent-cache hits), their seconds, the cache hits, the tracing
#: and lowering seconds and the file's wall time. The counts do not depend on the
#: machine's load, the seconds do. Compilations in subprocesses are not counted.
COMPILE_LOG_ENV = "JAXWHEEL_TEST_COMPILE_LOG"
_COMPILE_EVENTS = {
    "/jax/core/compile/backend_compile_duration": "backend",
    "/jax/compilation_cache/cache_retrieval_time_sec": "cache_hit",
    "/jax/core/compile/jaxpr_trace_duration": "trace",
    "/jax/core/compile/jaxpr_to_mlir_module_duration": "lower",
}
_compile_totals: dict[str, list[float]] = {k: [0, 0.0] for k in _COMPILE_EVENTS.values()}
_compile_per_file: dict[str, dict[str, float]] = {}


_compile_programs: list[tuple[str, str, float]] = []  # (event key, program name, seconds)


def _on_duration(event, duration, **kwargs):
    key = _COMPILE_EVENTS.get(event)
    if key is not None:
        _compile_totals[key][0] += 1
        _compile_totals[key][1] += duration
        _compile_programs.append((key, str(kwargs.get("fun_name", "?")), duration))


def _compile_snapshot():
    return {k: tuple(v) for k, v in _compile_totals.items()}


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_protocol(item, nextitem):
    if COMPILE_LOG_ENV not in os.environ:
        yield
        return
    import time

    before, start, first = _compile_snapshot(), time.perf_counter(), len(_compile_programs)
    yield
    after, row = _compile_snapshot(), _compile_per_file.setdefault(item.path.name, {"tests": 0})
    programs = row.setdefault("programs", {})
    for key, name, secs in _compile_programs[first:]:
        if key in ("backend", "trace"):
            n, total = programs.get(f"{key} {name}", (0, 0.0))
            programs[f"{key} {name}"] = (n + 1, total + secs)
    row["tests"] += 1
    row["wall_s"] = row.get("wall_s", 0.0) + time.perf_counter() - start
    for key in _COMPILE_EVENTS.values():
        row[f"{key}_n"] = row.get(f"{key}_n", 0) + after[key][0] - before[key][0]
        row[f"{key}_s"] = row.get(f"{key}_s", 0.0) + after[key][1] - before[key][1]


def pytest_sessionfinish(session):
    path = os.environ.get(COMPILE_LOG_ENV)
    if not path or not _compile_per_file:
        return
    import json

    with open(path, "a") as f:
        for name, row in _compile_per_file.items():
            row["compiles"] = row["backend_n"] - row["cache_hit_n"]
            top = sorted(row.pop("programs").items(), key=lambda kv: -kv[1][1])[:12]
            out = {"file": name, **{k: round(v, 3) for k, v in row.items()}}
            f.write(json.dumps({**out, "top": [[k, n, round(v, 2)] for k, (n, v) in top]}) + "\n")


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


#: Resident memory (GiB) of a worker above which its compiled programs are dropped after a
#: module (_release_compiled_programs). JAXWHEEL_TEST_RELEASE_GIB overrides it (0: after
#: every module).
RELEASE_GIB = float(os.environ.get("JAXWHEEL_TEST_RELEASE_GIB", "3"))


def _resident_gib() -> float:
    """This process's resident memory now (Linux /proc; elsewhere +inf: always release)."""
    try:
        with open("/proc/self/statm") as f:
            pages = int(f.read().split()[1])
    except (OSError, IndexError, ValueError):
        return math.inf
    return pages * os.sysconf("SC_PAGE_SIZE") / 2**30


@pytest.fixture(autouse=True, scope="module")
def _release_compiled_programs():
    """Drop JAX's compiled programs after a test module once this worker holds more than
    RELEASE_GIB of memory.

    Functions shared within a module stay compiled for its tests, and the library's own
    jitted functions (jw.performance, jw.sweep, ...) stay compiled for later modules
    while memory allows: dropped, each is traced and lowered again by the next module
    that calls it (its executable is read back from the suite's persistent cache).
    Across modules the suite compiles several hundred large programs (3-D forces,
    Hessians, property batches), and holding all of them made XLA abort while compiling
    late in a full run on this 2-core, 24 GiB machine (each module alone passes): past
    the bound they are dropped.
    """
    yield
    if _resident_gib() <= RELEASE_GIB:
        return
    import gc

    jax.clear_caches()
    gc.collect()
