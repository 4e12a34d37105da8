"""The CLI's cache root and program store (jaxwheel/cli/_runtime/cache.py,
program_store.py): where it goes, how to turn it off, what it loads (only private files
of this user's), when a stored program is invalidated, and that the library import
leaves JAX's settings alone."""

from __future__ import annotations

import os
import subprocess
import sys
import warnings
from pathlib import Path

import jax
import numpy as np
import pytest

from jaxwheel.cli._runtime import cache as _cache
from jaxwheel.cli._runtime import program_store as _program_store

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
from jaxwheel.cli._runtime import cache as _cache, program_store as _program_store

root = _cache.enable_compilation_cache()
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
folder = _cache.cache_directory()
stored = len(list((folder / "programs").glob("*.pickle")))
# JAX's own cache keeps no second copy of the stored program (named jit_f_<key>; the
# plain call above is jit_f).
copies = len(list(folder.glob("jit_f_*")))
print(root is not None, _program_store.store_enabled(), traced, same, stored, copies)
"""


def _script_runner(tmp_path, name, text):
    script = tmp_path / f"{name}.py"
    script.write_text(text)
    env = {k: v for k, v in os.environ.items() if k != _cache.NO_CACHE_ENV}
    env["XDG_CACHE_HOME"] = str(tmp_path / "cache")
    env["PYTHONPATH"] = str(Path(__file__).parents[1])

    def run(*args, **extra):
        # No time limit: a loaded machine slows a compile, it must not fail the test.
        out = subprocess.run([sys.executable, str(script), *args], env=env | extra, capture_output=True,
                             text=True, cwd=str(tmp_path))  # fmt: skip
        assert out.returncode == 0, out.stderr[-2000:]
        return out.stdout.split()

    return run


def test_cached_call_keeps_the_compiled_program_between_processes(tmp_path):
    """A second process runs the stored executable without tracing, with the same values
    as a plain call; JAX's persistent cache holds no copy of it; a lost program is
    compiled and stored again; without the cache (JAXWHEEL_NO_CACHE) ``cached_call`` is
    a plain call that stores nothing."""
    run = _script_runner(tmp_path, "program", PROGRAM_SCRIPT)
    assert run() == ["True", "True", "1", "True", "1", "0"]  # traced and compiled once, stored
    assert run() == ["True", "True", "0", "True", "1", "0"]  # loaded: not traced
    for f in (tmp_path / "cache" / "jaxwheel" / "programs").glob("*.pickle"):
        f.unlink()
    assert run() == ["True", "True", "1", "True", "1", "0"]
    assert run() == ["True", "True", "0", "True", "1", "0"]
    # Cache off: enable returns None, the store is off, the call traces and stores nothing
    # new (the one program stored above stays).
    assert run(**{_cache.NO_CACHE_ENV: "1"}) == ["False", "False", "1", "True", "1", "0"]


@pytest.fixture
def stored_program(tmp_path, monkeypatch):
    """A compiled program written by the store as key ``k…`` into a private folder."""
    import jax.numpy as jnp

    folder = tmp_path / "programs"
    assert _cache.private_directory(folder)
    key = "k" * 64
    # Compiled as the store compiles (never read from JAX's persistent cache, whose loaded
    # executables serialise incompletely on CPU): the suite's cache may already hold it.
    compiled = _program_store._fresh_compile(key, jax.jit(lambda v: jnp.cos(v) + 1.0), (np.ones(3),), {})
    monkeypatch.setattr(_program_store, "_PROGRAM_DIR", [folder])
    _program_store._store(key, compiled)
    return folder, key, compiled


def test_a_private_stored_program_loads(stored_program):
    folder, key, compiled = stored_program
    path = folder / f"{key}.pickle"
    assert os.stat(path).st_mode & 0o777 == 0o600
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        loaded = _program_store._load(key)
    np.testing.assert_array_equal(loaded(np.ones(3)), compiled(np.ones(3)))


def test_a_group_writable_program_is_not_loaded(stored_program):
    folder, key, _ = stored_program
    os.chmod(folder / f"{key}.pickle", 0o660)
    with pytest.warns(_cache.CacheWarning, match="writable by group or others"):
        assert _program_store._load(key) is None


def test_a_symlinked_program_is_not_loaded(stored_program):
    folder, key, _ = stored_program
    target = folder.parent / "elsewhere.pickle"
    (folder / f"{key}.pickle").rename(target)  # a private file, reached through a link
    (folder / f"{key}.pickle").symlink_to(target)
    with pytest.warns(_cache.CacheWarning, match="symlink"):
        assert _program_store._load(key) is None


def test_a_shared_cache_root_is_not_used(tmp_path, monkeypatch, restore_jax_config):
    """A root writable by group or others, or a symlink, turns both caches off with a
    warning; a new root is created with mode 0700."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.delenv(_cache.NO_CACHE_ENV, raising=False)
    root = _cache.enable_compilation_cache()
    assert root is not None and os.stat(root).st_mode & 0o777 == 0o700
    os.chmod(root, 0o777)
    with pytest.warns(_cache.CacheWarning, match="not a private directory"):
        assert _cache.enable_compilation_cache() is None
    assert not _program_store.store_enabled()
    os.chmod(root, 0o700)
    root.rename(tmp_path / "real")
    root.symlink_to(tmp_path / "real")
    with pytest.warns(_cache.CacheWarning, match="not a private directory"):
        assert _cache.enable_compilation_cache() is None


def test_program_key_changes_with_source_versions_flags_and_arguments(monkeypatch):
    """The key of a stored program changes whenever what decides the trace changes: the
    source of the packages, the library versions and JAX's flags, the compile options,
    the static key, and the shapes or dtypes of the arguments."""
    f = jax.jit(lambda x: x + 1.0)
    leaves, tree = jax.tree_util.tree_flatten((np.ones(3),))
    base = _program_store.program_key(f, "s", leaves, tree)
    assert _program_store.program_key(f, "s", leaves, tree) == base  # deterministic
    assert _program_store.program_key(f, "t", leaves, tree) != base
    leaves32, _ = jax.tree_util.tree_flatten((np.ones(3, np.float32),))
    assert _program_store.program_key(f, "s", leaves32, tree) != base
    leaves4, _ = jax.tree_util.tree_flatten((np.ones(4),))
    assert _program_store.program_key(f, "s", leaves4, tree) != base
    monkeypatch.setenv("JAXWHEEL_XLA_DEFAULTS", "1")
    assert _program_store.program_key(f, "s", leaves, tree) != base
    monkeypatch.delenv("JAXWHEEL_XLA_DEFAULTS")
    real_versions = _program_store._versions
    monkeypatch.setattr(_program_store, "_versions", lambda: real_versions() + "; jax 0.0.1")
    assert _program_store.program_key(f, "s", leaves, tree) != base
    monkeypatch.setattr(_program_store, "_versions", real_versions)
    monkeypatch.setattr(_program_store, "_source_fingerprint", lambda folders: "edited")
    assert _program_store.program_key(f, "s", leaves, tree) != base


def test_program_key_does_not_change_when_optax_is_imported(monkeypatch):
    """The optimisers import optax at their first step, in the middle of a run: the key of
    a program called before and after must be the same (a changed key would compile the
    program a second time). The optax steps name optax's version in their static key."""
    with monkeypatch.context() as m:  # as before the first step: optax not imported
        m.delitem(sys.modules, "optax", raising=False)
        before = _program_store._versions()
    import optax  # noqa: F401

    assert _program_store._versions() == before


def test_source_fingerprint_follows_an_edit(tmp_path):
    (tmp_path / "a.py").write_text("x = 1\n")
    first = _program_store._source_fingerprint((str(tmp_path),))
    _program_store._FINGERPRINT.clear()
    (tmp_path / "a.py").write_text("x = 2\n")
    assert _program_store._source_fingerprint((str(tmp_path),)) != first
    _program_store._FINGERPRINT.clear()


def test_the_oldest_programs_go_beyond_max_programs(tmp_path, monkeypatch):
    monkeypatch.setattr(_program_store, "MAX_PROGRAMS", 3)
    for i in range(5):
        f = tmp_path / f"{i}.pickle"
        f.write_bytes(b"x")
        os.utime(f, ns=(10**9 * (i + 1), 10**9 * (i + 1)))
    _program_store._prune(tmp_path)
    assert sorted(f.name for f in tmp_path.glob("*.pickle")) == ["2.pickle", "3.pickle", "4.pickle"]


def test_a_stored_program_is_written_whole_and_loads(tmp_path, monkeypatch):
    """``_store`` writes the executable into the program folder under its key (no
    temporary file left), and the written program loads and gives the same values."""
    import jax
    import jax.numpy as jnp

    key = "k" * 64
    compiled = _program_store._fresh_compile(key, jax.jit(lambda v: jnp.sin(v) * 2.0), (np.ones(3),), {})
    monkeypatch.setattr(_program_store, "_PROGRAM_DIR", [tmp_path])
    _program_store._store(key, compiled)
    assert [f.name for f in tmp_path.iterdir()] == [f"{key}.pickle"]
    loaded = _program_store._load(key)
    np.testing.assert_array_equal(loaded(np.ones(3)), compiled(np.ones(3)))


PROFILE_SCRIPT = """
import sys
import jax, numpy as np
import jaxwheel as jw
from jaxwheel.cli._runtime import cache as _cache, program_store as _program_store

if sys.argv[1] == "store":
    assert _cache.enable_compilation_cache() is not None
jax.config.update("jax_enable_x64", True)
soil, wheels, load = jw.paper_case()
runner = _program_store.cached_call if sys.argv[1] == "store" else jw.direct_call
prof = jw.stress_profile(soil, wheels[2], load, 0.3, runner=runner)
np.save(sys.argv[2], np.concatenate([prof.theta, prof.sigma, prof.tau, prof.j,
        [prof.theta_r, prof.theta_t, prof.theta_m, prof.theta_f]]))
print(len(list((_cache.cache_directory() / "programs").glob("*.pickle"))))
"""


def test_stress_profile_through_the_program_store_gives_the_plain_values(tmp_path):
    """``jw.stress_profile``'s two programs through the CLI's runner (a warm ``jaxwheel
    paper`` loads them): stored by a first process, loaded by a second, the samples and
    section limits equal, bit for bit, those of a process without the store."""
    script = tmp_path / "profile.py"
    script.write_text(PROFILE_SCRIPT)
    env = {k: v for k, v in __import__("os").environ.items() if k != _cache.NO_CACHE_ENV}
    env["XDG_CACHE_HOME"] = str(tmp_path / "cache")
    env["PYTHONPATH"] = str(Path(__file__).parents[1])

    def run(mode, name):
        out = subprocess.run([sys.executable, str(script), mode, str(tmp_path / name)], env=env,
                             capture_output=True, text=True, cwd=str(tmp_path))  # fmt: skip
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


def test_the_suites_cache_drops_its_oldest_entries_beyond_its_bound(tmp_path, monkeypatch):
    """tests/conftest.py's own compilation cache: past TEST_JIT_CACHE_BYTES its oldest
    entries go, down to half the bound; below the bound nothing is touched."""
    import conftest

    monkeypatch.setattr(conftest, "TEST_JIT_CACHE_BYTES", 1000)
    for i in range(6):  # 6 × 300 bytes, entry 0 the oldest
        f = tmp_path / f"entry{i}-cache"
        f.write_bytes(b"x" * 300)
        os.utime(f, (1_000_000 + i, 1_000_000 + i))
    conftest._prune(tmp_path)  # 1800 bytes, down to at most 500: the newest stays
    assert [f.name for f in tmp_path.iterdir()] == ["entry5-cache"]
    for i in (6, 7):
        (tmp_path / f"entry{i}-cache").write_bytes(b"x" * 300)
    conftest._prune(tmp_path)  # 900 bytes: within the bound, untouched
    assert len(list(tmp_path.iterdir())) == 3


def test_the_suites_cache_is_used_only_while_private(tmp_path, monkeypatch):
    """A JAXWHEEL_TEST_JIT_CACHE folder writable by its group is not used (JAX would run
    what it finds there): the run gets a fresh folder of its own, removed at its end."""
    import conftest

    shared = tmp_path / "shared"
    shared.mkdir()
    os.chmod(shared, 0o770)
    monkeypatch.setenv(conftest.TEST_JIT_CACHE_ENV, str(shared))
    with pytest.warns(_cache.CacheWarning, match="writable by group or others"):
        folder, remove_at_end = conftest._suite_cache_folder()
    assert folder != str(shared) and remove_at_end and os.stat(folder).st_mode & 0o777 == 0o700
    os.rmdir(folder)
    os.chmod(shared, 0o700)
    assert conftest._suite_cache_folder() == (str(shared), False)
