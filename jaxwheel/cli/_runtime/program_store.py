"""The CLI's store of compiled programs: traced once, loaded on every later run.

JAX's persistent cache keeps compiled executables keyed by the lowered program, so a
warm run still traces every function in Python and lowers it to StableHLO before it
can look the executable up: for the CLI's programs (the value and gradient of a static
and a dynamic solve) that is 1–3 s a program, more than the lookup saves.
:func:`cached_call` keeps the compiled executable itself (``jax.experimental.
serialize_executable``) in ``<cache>/programs``, keyed by everything that decides the
trace: the function, the source of the packages it is built from, the library
versions, the backend and JAX's numeric settings, the static arguments and the
structure, shapes and dtypes of the array arguments. A warm run loads the executable
and calls it: no tracing, no lowering.

:func:`cached_call` is a :data:`jaxwheel.Runner`: the CLI passes it to the library as
``runner=``; the library itself never keeps programs. The store is on only where
:func:`jaxwheel.cli._runtime.cache.enable_compilation_cache` turned it on.

A stored executable is a pickle, and unpickling runs code: a file planted in the folder
would be code run by the next command. So a file is loaded only when, checked on the
opened descriptor (no symlink followed), it is a regular file owned by this user and
writable by no one else (:mod:`jaxwheel.cli._runtime.private_files`); anything else is
skipped with a warning and the program is compiled instead.
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path

from .private_files import read_private_file

_PROGRAM_DIR: list[Path | None] = [None]  # set by use_folder (enable_compilation_cache)
#: Most executables kept in the program folder; beyond it the oldest go (each source
#: edit keys new ones, and an executable is megabytes).
MAX_PROGRAMS = 64
_PROGRAMS: dict[str, object] = {}  # key -> the loaded executable
_FINGERPRINT: dict[tuple[str, ...], str] = {}


def use_folder(folder: Path | None) -> None:
    """Keep programs in ``folder`` from now on (None: keep none). Called by
    :func:`jaxwheel.cli._runtime.cache.enable_compilation_cache`, which makes the folder."""
    _PROGRAM_DIR[0] = folder
    _PROGRAMS.clear()


def _source_fingerprint(folders: tuple[str, ...]) -> str:
    """SHA-256 of every ``.py`` file under ``folders`` (relative path and content)."""
    if folders not in _FINGERPRINT:
        import hashlib

        h = hashlib.sha256()
        for folder in folders:
            for f in sorted(Path(folder).rglob("*.py")):
                h.update(str(f.relative_to(folder)).encode() + b"\0" + f.read_bytes() + b"\0")
        _FINGERPRINT[folders] = h.hexdigest()
    return _FINGERPRINT[folders]


def _versions() -> str:
    import sys

    import jax
    import jaxlib
    import numpy as np

    versions = [f"python {sys.version}", f"jax {jax.__version__}", f"jaxlib {jaxlib.__version__}"]
    versions.append(f"numpy {np.__version__}")
    # Not optax's: the optimisers import it at their first step, and a key must not change
    # within a run; the programs with optax code in them name its version in their own
    # static key (optimize._ascent).
    device = jax.devices()[0]
    versions.append(f"{device.platform} {device.device_kind}")
    flags = ("jax_enable_x64", "jax_default_matmul_precision", "jax_numpy_rank_promotion")
    for flag in (*flags, "jax_include_full_tracebacks_in_locations"):
        versions.append(f"{flag} {getattr(jax.config, flag)}")
    # The compile options (jaxwheel.compiler_options) change the executable too.
    versions.append(f"JAXWHEEL_XLA_DEFAULTS {os.environ.get('JAXWHEEL_XLA_DEFAULTS', '')}")
    return "; ".join(versions)


_AVAL_TEXT: dict[tuple, str] = {}  # the array leaves' abstract values -> their text


def program_key(fn, static_key: str, leaves: list, in_tree) -> str:
    """The key of ``fn``'s executable for these static arguments and array leaves
    (module docstring: what decides the trace)."""
    import hashlib
    import sys

    import jax

    import jaxwheel

    here = {str(Path(jaxwheel.__file__).parent)}
    module_file = getattr(sys.modules.get(fn.__module__), "__file__", None)
    if module_file:  # optimize/ lives outside the jaxwheel folder in a checkout
        here.add(str(Path(module_file).parent))
    # A search calls one program dozens of times: the leaves' text is kept per process
    # (writing it costs a millisecond a call, the abstract values a few microseconds).
    avals = tuple(jax.typeof(x) for x in leaves)
    if avals not in _AVAL_TEXT:
        _AVAL_TEXT[avals] = repr([repr(a) for a in avals])
    parts = [
        f"{fn.__module__}.{fn.__qualname__}",
        _source_fingerprint(tuple(sorted(here))),
        _versions(),
        static_key,
        str(in_tree),
        _AVAL_TEXT[avals],
    ]
    return hashlib.sha256("\n".join(parts).encode()).hexdigest()


def _named(program, fn, key: str):
    """``program`` named ``<fn>_<key prefix>``: JAX's cache keys start with the module
    name, so no entry JAX holds can match it (:func:`_fresh_compile`)."""
    program.__name__ = program.__qualname__ = f"{fn.__name__}_{key[:16]}"
    return program


@contextlib.contextmanager
def _no_jax_cache_copy():
    """Inside: JAX's persistent cache writes no entry (its minimum compile time is
    infinity), for programs this store keeps itself (:func:`_fresh_compile`)."""
    import jax

    setting = "jax_persistent_cache_min_compile_time_secs"
    previous = getattr(jax.config, setting)
    jax.config.update(setting, float("inf"))
    try:
        yield
    finally:
        jax.config.update(setting, previous)


def _fresh_compile(key: str, fn, args: tuple, static: dict):
    """``fn(*args, **static)`` traced and compiled now, never read from or written to JAX's
    persistent cache.

    An executable that JAX's persistent cache loaded serialises incompletely on CPU (its
    reloaded copy fails: "Function ... not found"), so only a fresh compilation may be
    stored here, and a copy in JAX's cache would never be read: a later run loads this
    store's copy before anything is lowered. So JAX's cache is kept out of this one
    compilation: it writes no entry (minimum compile time infinity for the call), and it
    finds none to read, the program being lowered under a name of its own,
    ``jit_<fn>_<key>`` (JAX's cache keys start with the module name).
    """
    from ... import _compile

    def program(*xs):
        return fn(*xs, **static)

    with _no_jax_cache_copy():
        # The function's own compile profile ("latency" for the optimiser's programs):
        # ``program`` calls ``fn`` traced, where only the outer program's options apply.
        profile = getattr(fn, "profile", "throughput")
        return _compile.jit(_named(program, fn, key), profile=profile).lower(*args).compile()


def _load(key: str):
    """The stored executable ``key``, or None when there is none, it cannot be read, or it
    is not a private file of this user's (module docstring)."""
    import pickle

    from jax.experimental import serialize_executable

    path = _PROGRAM_DIR[0] / f"{key}.pickle"
    data = read_private_file(path)
    if data is None:
        return None
    try:
        return serialize_executable.deserialize_and_load(*pickle.loads(data))
    except Exception:  # a damaged or foreign entry: compiled again and overwritten
        return None


def _store(key: str, compiled) -> None:
    """Keep ``compiled`` (a fresh compilation: :func:`_fresh_compile`) as ``key`` in the
    program folder, written private (mode 0600) under a temporary name, then renamed."""
    import pickle

    from jax.experimental import serialize_executable

    try:
        blob = pickle.dumps(serialize_executable.serialize(compiled))
    except Exception:  # a backend without executable serialisation
        return
    folder = _PROGRAM_DIR[0]
    path = folder / f"{key}.pickle"
    tmp = path.with_suffix(f".tmp{os.getpid()}")
    try:
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW, 0o600)
        with os.fdopen(fd, "wb") as f:
            f.write(blob)
        os.replace(tmp, path)
        _prune(folder)
    except OSError:
        pass  # a read-only cache: the program still runs, it is compiled again next time


def _prune(folder: Path) -> None:
    """Delete the least recently written executables beyond :data:`MAX_PROGRAMS`."""
    entries = sorted(folder.glob("*.pickle"), key=lambda f: f.stat().st_mtime)
    for f in entries[: max(0, len(entries) - MAX_PROGRAMS)]:
        f.unlink(missing_ok=True)


def store_enabled() -> bool:
    """Whether :func:`cached_call` keeps programs on disk in this process: a folder is
    set, and JAX's own cache points at the same root (a test that records the settings
    instead of applying them leaves this off)."""
    import jax

    d = _PROGRAM_DIR[0]
    return d is not None and jax.config.jax_compilation_cache_dir == str(d.parent)


def cached_call(fn, args: tuple, static: dict | None = None, static_key: str | None = None):
    """``fn(*args, **static)`` through an executable kept on disk between processes: a
    :data:`jaxwheel.Runner`.

    ``fn`` is a jitted function, ``args`` its array arguments (pytrees of arrays),
    ``static`` its static keyword arguments and ``static_key`` a text that identifies
    them across processes (e.g. their ``repr`` where it is stable); ``static_key=None``
    means the call cannot be keyed and runs as a plain call. Without the store (not
    enabled, or ``JAXWHEEL_NO_CACHE``) it is a plain call too. The values are the same:
    the executable is the one ``jax.jit`` compiles for this call, stored and read back.
    """
    static = static or {}
    if static_key is None or not store_enabled():
        return fn(*args, **static)
    import jax

    leaves, in_tree = jax.tree_util.tree_flatten(args)
    key = program_key(fn, static_key, leaves, in_tree)
    if key not in _PROGRAMS:
        compiled = _load(key)
        if compiled is None:
            compiled = _fresh_compile(key, fn, args, static)
            _store(key, compiled)
        _PROGRAMS[key] = compiled
    try:
        return _PROGRAMS[key](*args)
    except Exception:  # noqa: BLE001 - an executable that loads but does not run
        # (e.g. a store written by another build): drop it and run the plain jit path, so
        # a damaged cache costs a compilation, never a failed command.
        _PROGRAMS.pop(key, None)
        (_PROGRAM_DIR[0] / f"{key}.pickle").unlink(missing_ok=True)
        return fn(*args, **static)
