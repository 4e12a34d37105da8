"""The CLI's persistent compilation cache (jaxwheel/_cache.py) and its program store
(_program_store.py, _vjp_pair.py, _beside_xla.py): where it goes, how to turn it off,
and that the library import leaves JAX's settings alone."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import jax
import numpy as np
import pytest

from jaxwheel import _beside_xla, _cache, _program_store

KEYS = (
    "jax_compilation_cache_dir",
    "jax_persistent_cache_min_compile_time_secs",
    "jax_persistent_cache_min_entry_size_bytes",
)


@pytest.fixture
def restore_jax_config(monkeypatch):
    """Record the cache settings instead of applying them: once JAX's persistent cache is
    initialised in a process it stays on (resetting the config does not undo it), and the
    rest of the suite must not write compiled programs into a deleted temp folder."""
    recorded: dict = {}
    real_update = jax.config.update

    def update(key, value):
        if key in KEYS:
            recorded[key] = value
        else:
            real_update(key, value)

    monkeypatch.setattr(jax.config, "update", update)
    return recorded


def test_cache_goes_to_xdg_cache_home(tmp_path, monkeypatch, restore_jax_config):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.delenv(_cache.NO_CACHE_ENV, raising=False)
    path = _cache.enable_compilation_cache()
    assert path == tmp_path / "jaxwheel" and path.is_dir()
    assert restore_jax_config["jax_compilation_cache_dir"] == str(path)
    assert restore_jax_config["jax_persistent_cache_min_compile_time_secs"] == 0.0


def test_cache_defaults_to_home_cache(tmp_path, monkeypatch):
    monkeypatch.delenv("XDG_CACHE_HOME", raising=False)
    monkeypatch.setenv("HOME", str(tmp_path))
    assert _cache.cache_directory() == tmp_path / ".cache" / "jaxwheel"
    monkeypatch.setenv("XDG_CACHE_HOME", "relative/dir")  # not absolute: ignored (XDG spec)
    assert _cache.cache_directory() == tmp_path / ".cache" / "jaxwheel"


@pytest.mark.parametrize("value, off", [("1", True), ("yes", True), ("0", False), ("", False)])
def test_no_cache_switch(tmp_path, monkeypatch, restore_jax_config, value, off):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.setenv(_cache.NO_CACHE_ENV, value)
    path = _cache.enable_compilation_cache()
    assert (path is None) == off
    assert ("jax_compilation_cache_dir" not in restore_jax_config) == off


def test_import_sets_no_cache_and_no_x64():
    code = (
        "import jax, jaxwheel, sys; "
        "assert jax.config.jax_compilation_cache_dir is None; "
        "assert not jax.config.jax_enable_x64; "
        "assert 'matplotlib' not in sys.modules"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=str(Path(__file__).parents[1]))


PROGRAM_SCRIPT = """
import functools, sys
import jax, numpy as np
from jaxwheel import _cache, _program_store

assert _cache.enable_compilation_cache() is not None
jax.config.update("jax_enable_x64", True)
TRACES = [0]


@functools.partial(jax.jit, static_argnames=("k",))
def f(x, y, *, k):
    TRACES[0] += 1
    return {"a": jnp_sum(x * y) ** k, "b": (x - y,)}


def jnp_sum(v):
    return jax.numpy.sum(jax.numpy.sin(v))


x, y = np.linspace(0.1, 1.0, 5), np.float64(0.3)
got = _program_store.cached_call(f, (x, y), dict(k=3), "k=3")
traced = TRACES[0]
want = f(x, y, k=3)
same = all(np.array_equal(a, b) for a, b in zip(jax.tree.leaves(got), jax.tree.leaves(want)))
_program_store.wait_for_stores()  # the store writes on a thread of its own
stored = len(list((_cache.cache_directory() / "programs").glob("*.pickle")))
# JAX's own cache keeps no second copy of the stored program (named jit_f_<key>; the
# plain call above is jit_f).
copies = len(list(_cache.cache_directory().glob("jit_f_*")))
print(traced, same, stored, copies)
"""


def test_cached_call_keeps_the_compiled_program_between_processes(tmp_path):
    """A second process runs the stored executable without tracing, with the same values
    as a plain call; JAX's persistent cache holds no copy of it; without the cache
    (JAXWHEEL_NO_CACHE) the call is a plain one."""
    script = tmp_path / "program.py"
    script.write_text(PROGRAM_SCRIPT)
    env = {k: v for k, v in __import__("os").environ.items() if k != _cache.NO_CACHE_ENV}
    env["XDG_CACHE_HOME"] = str(tmp_path / "cache")
    env["PYTHONPATH"] = str(Path(__file__).parents[1])

    def run(**extra):
        out = subprocess.run([sys.executable, str(script)], env=env | extra, capture_output=True,
                             text=True, timeout=300, cwd=str(tmp_path))  # fmt: skip
        assert out.returncode == 0, out.stderr[-2000:]
        return out.stdout.split()

    assert run() == ["1", "True", "1", "0"]  # traced and compiled once, stored
    assert run() == ["0", "True", "1", "0"]  # loaded: not traced
    # A stored program lost (deleted, or a run killed before it was written): the next
    # run compiles it afresh and stores it again, so the one after loads it.
    for f in (tmp_path / "cache" / "jaxwheel" / "programs").glob("*.pickle"):
        f.unlink()
    assert run() == ["1", "True", "1", "0"]
    assert run() == ["0", "True", "1", "0"]
    with pytest.raises(AssertionError):  # JAXWHEEL_NO_CACHE: enable returns None
        run(**{_cache.NO_CACHE_ENV: "1"})


def test_beside_xla_runs_its_task_once_on_a_thread_or_at_join():
    """``run_beside_xla``: a task starts on its own thread at the next compilation or load
    (``_start_waiting_tasks``) and ``join`` waits for it; with none, ``join`` runs it in
    the caller's thread. Either way it runs exactly once."""
    import threading

    ran: list[str] = []

    def task():
        ran.append(threading.current_thread().name)

    started = _beside_xla.run_beside_xla(task)
    _beside_xla._start_waiting_tasks()  # what a compilation or a load does first
    started.join()
    started.join()
    assert ran == ["jaxwheel-beside-xla"]

    ran.clear()
    inline = _beside_xla.run_beside_xla(task)
    inline.join()  # no compilation came: it runs here
    _beside_xla._start_waiting_tasks()  # and does not run again later
    inline.join()
    assert ran == [threading.current_thread().name]
    assert not _beside_xla._WAITING


def test_a_program_is_written_on_a_thread_and_waited_for(tmp_path, monkeypatch):
    """``_store_soon`` writes the executable on a thread of its own, into the folder the
    store had when it was called; ``wait_for_stores`` returns once it is written, and the
    written program loads and gives the same values."""
    import jax
    import jax.numpy as jnp

    compiled = jax.jit(lambda v: jnp.sin(v) * 2.0).lower(np.ones(3)).compile()
    first, second = tmp_path / "first", tmp_path / "second"
    first.mkdir()
    second.mkdir()
    key = "k" * 64
    monkeypatch.setattr(_program_store, "_PROGRAM_DIR", [first])
    _program_store._store_soon(key, compiled)
    _program_store._PROGRAM_DIR[0] = second  # moved meanwhile: the write keeps its folder
    _program_store.wait_for_stores()
    assert not _program_store._STORING
    assert [f.name for f in first.iterdir()] == [f"{key}.pickle"]  # whole: no temporary file left
    assert not list(second.iterdir())
    _program_store._PROGRAM_DIR[0] = first
    loaded = _program_store._load(key)
    np.testing.assert_array_equal(loaded(np.ones(3)), compiled(np.ones(3)))


PAIR_SCRIPT = """
import sys
import jax, jax.numpy as jnp, numpy as np
from jaxwheel import _cache, _program_store, _vjp_pair

if sys.argv[1] == "store":
    assert _cache.enable_compilation_cache() is not None
jax.config.update("jax_enable_x64", True)
TRACES = [0]


def forward(x, y, *, structure, k):
    TRACES[0] += 1
    value, vjp = jax.vjp(lambda x: (jnp.sin(x) * y) ** k, x)
    residuals, structure.treedef = jax.tree_util.tree_flatten(vjp)
    return value, jnp.sum(x), residuals


def backward(residuals, cotangent, *, structure, k):
    (grad,) = jax.tree_util.tree_unflatten(structure.treedef, residuals)(cotangent)
    return grad


def f(x, y, k):
    return jnp.sum((jnp.sin(x) * y) ** k)


out = []
for y in (0.3, 0.7):  # the same shapes: one pair of programs
    x, y = np.linspace(0.1, 1.0, 5), np.float64(y)
    fwd, bwd = _vjp_pair.compiled_vjp_pair(forward, backward, (x, y), dict(k=3), "k=3")
    value, total, residuals = fwd(x, y)
    grad = bwd(residuals, np.ones_like(value))
    want_value, want_grad = jax.value_and_grad(f)(x, y, 3)
    out.append(bool(np.isclose(np.sum(value), want_value, rtol=1e-14, atol=0)))
    out.append(bool(np.allclose(grad, want_grad, rtol=1e-14, atol=0)))
_program_store.wait_for_stores()  # the store writes on threads of their own
stored = len(list((_cache.cache_directory() / "programs").glob("*.pickle")))  # none without the store
print(TRACES[0], all(out), stored)
"""


@pytest.mark.parametrize("mode", ["store", "plain"])
def test_compiled_vjp_pair_gives_value_and_gradient_and_keeps_both_programs(tmp_path, mode):
    """``compiled_vjp_pair``: the forward program's value and the backward program's
    gradient equal ``jax.value_and_grad`` (1e-14); a second call with other values of the
    same shapes traces nothing; with the CLI's cache on, both programs are stored and a
    second process loads them without tracing."""
    script = tmp_path / "pair.py"
    script.write_text(PAIR_SCRIPT)
    env = {k: v for k, v in __import__("os").environ.items() if k != _cache.NO_CACHE_ENV}
    env["XDG_CACHE_HOME"] = str(tmp_path / "cache")
    env["PYTHONPATH"] = str(Path(__file__).parents[1])

    def run():
        out = subprocess.run([sys.executable, str(script), mode], env=env, capture_output=True,
                             text=True, timeout=300, cwd=str(tmp_path))  # fmt: skip
        assert out.returncode == 0, out.stderr[-2000:]
        return out.stdout.split()

    if mode == "store":
        assert run() == ["1", "True", "2"]  # traced once for both calls; two programs stored
        assert run() == ["0", "True", "2"]  # loaded: nothing traced
    else:
        assert run() == ["1", "True", "0"]


PROFILE_SCRIPT = """
import sys
import jax, numpy as np
import jaxwheel as jw
from jaxwheel import _cache, _program_store

if sys.argv[1] == "store":
    assert _cache.enable_compilation_cache() is not None
jax.config.update("jax_enable_x64", True)
soil, wheels, load = jw.paper_case()
prof = jw.stress_profile(soil, wheels[2], load, 0.3)
np.save(sys.argv[2], np.concatenate([prof.theta, prof.sigma, prof.tau, prof.j,
        [prof.theta_r, prof.theta_t, prof.theta_m, prof.theta_f]]))
_program_store.wait_for_stores()
print(len(list((_cache.cache_directory() / "programs").glob("*.pickle"))))
"""


def test_stress_profile_through_the_program_store_gives_the_plain_values(tmp_path):
    """``jw.stress_profile``'s two programs go through the CLI's store (a warm ``jaxwheel
    paper`` loads them): stored by a first process, loaded by a second, the samples and
    section limits equal, bit for bit, those of a process without the store."""
    script = tmp_path / "profile.py"
    script.write_text(PROFILE_SCRIPT)
    env = {k: v for k, v in __import__("os").environ.items() if k != _cache.NO_CACHE_ENV}
    env["XDG_CACHE_HOME"] = str(tmp_path / "cache")
    env["PYTHONPATH"] = str(Path(__file__).parents[1])

    def run(mode, name):
        out = subprocess.run([sys.executable, str(script), mode, str(tmp_path / name)], env=env,
                             capture_output=True, text=True, timeout=300, cwd=str(tmp_path))  # fmt: skip
        assert out.returncode == 0, out.stderr[-2000:]
        return out.stdout.split(), np.load(tmp_path / f"{name}.npy")

    stored, cold = run("store", "cold")
    assert stored == ["2"]  # the geometry and the stresses
    programs = tmp_path / "cache" / "jaxwheel" / "programs"
    written = {f.name: f.stat().st_mtime_ns for f in programs.glob("*.pickle")}
    again, warm = run("store", "warm")
    assert again == ["2"]
    # Loaded, not compiled again: a fresh compilation would have written its program anew.
    assert {f.name: f.stat().st_mtime_ns for f in programs.glob("*.pickle")} == written
    _, plain = run("plain", "plain")
    assert cold.size > 240 and np.array_equal(cold, plain) and np.array_equal(warm, plain)
