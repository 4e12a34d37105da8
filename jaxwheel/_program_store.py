"""The CLI's store of compiled programs: traced once, loaded on every later run (issue 11).

JAX's persistent cache keeps compiled executables keyed by the lowered program, so a
warm run still traces every function in Python and lowers it to StableHLO before it
can look the executable up: for the CLI's programs (the value and gradient of a static
and a dynamic solve) that is 1–3 s a program, more than the lookup saves.
:func:`cached_call` keeps the compiled executable itself (``jax.experimental.
serialize_executable``) in ``<cache>/programs``, keyed by everything that decides the
trace: the function, the source of the packages it is built from, the library
versions, the backend and JAX's numeric settings, the static arguments and the
structure, shapes and dtypes of the array arguments. A warm run loads the executable
and calls it: no tracing, no lowering. The store is on only where
:func:`jaxwheel._cache.enable_compilation_cache` turned it on (the CLI does); a gradient
kept as two programs is :mod:`jaxwheel._vjp_pair`'s.
"""

from __future__ import annotations

import contextlib
import os
import threading
from pathlib import Path

from ._beside_xla import _start_waiting_tasks

_PROGRAM_DIR: list[Path | None] = [None]  # set by use_folder (enable_compilation_cache)
#: Most executables kept in the program folder; beyond it the oldest go (each source
#: edit keys new ones, and an executable is megabytes).
MAX_PROGRAMS = 64
_PROGRAMS: dict[str, object] = {}  # key -> the loaded executable (None: run plain)
_FINGERPRINT: dict[tuple[str, ...], str] = {}


def use_folder(folder: Path | None) -> None:
    """Keep programs in ``folder`` from now on (None: keep none). Called by
    :func:`jaxwheel._cache.enable_compilation_cache`, which makes the folder."""
    _PROGRAM_DIR[0] = folder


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
    optax = sys.modules.get("optax")
    if optax is not None:
        versions.append(f"optax {optax.__version__}")
    device = jax.devices()[0]
    versions.append(f"{device.platform} {device.device_kind}")
    for flag in ("jax_enable_x64", "jax_default_matmul_precision", "jax_numpy_rank_promotion"):
        versions.append(f"{flag} {getattr(jax.config, flag)}")
    return "; ".join(versions)


def _program_key(fn, static_key: str, leaves: list, in_tree) -> str:
    import hashlib
    import sys

    import jax

    import jaxwheel

    here = {str(Path(jaxwheel.__file__).parent)}
    module_file = getattr(sys.modules.get(fn.__module__), "__file__", None)
    if module_file:  # optimize/ lives outside the jaxwheel folder in a checkout
        here.add(str(Path(module_file).parent))
    parts = [
        f"{fn.__module__}.{fn.__qualname__}",
        _source_fingerprint(tuple(sorted(here))),
        _versions(),
        static_key,
        str(in_tree),
        repr([repr(jax.typeof(x)) for x in leaves]),
    ]
    return hashlib.sha256("\n".join(parts).encode()).hexdigest()


def _named(program, fn, key: str):
    """``program`` named ``<fn>_<key prefix>``: JAX's cache keys start with the module
    name, so no entry JAX holds can match it (:func:`_fresh_compile`)."""
    program.__name__ = program.__qualname__ = f"{fn.__name__}_{key[:16]}"
    return program


@contextlib.contextmanager
def _no_jax_cache_copy(active: bool = True):
    """Inside: JAX's persistent cache writes no entry (its minimum compile time is
    infinity), for programs this store keeps itself (:func:`_fresh_compile`)."""
    import jax

    setting = "jax_persistent_cache_min_compile_time_secs"
    previous = getattr(jax.config, setting)
    if active:
        jax.config.update(setting, float("inf"))
    try:
        yield
    finally:
        if active:
            jax.config.update(setting, previous)


def _fresh_compile(key: str, fn, args: tuple, static: dict):
    """``fn(*args, **static)`` traced and compiled now, never read from or written to JAX's
    persistent cache.

    An executable that JAX's persistent cache loaded serialises incompletely on CPU (its
    reloaded copy fails: "Function ... not found"), so only a fresh compilation may be
    stored here, and a copy in JAX's cache would never be read: a later run loads this
    store's copy before anything is lowered. So JAX's cache is kept out of this one
    compilation: the minimum compile time of an entry it writes is set to infinity for
    the call (on the optimiser's program that write cost 0.29 s serialising and 0.07 s
    compressing a 3.7 MB executable; benchmarks/RESULTS.md, "session 9"), and JAX finds
    no entry to read: the program is lowered under a name of its own, ``jit_<fn>_<key>``
    (JAX's cache keys start with the module name), and no entry is ever written under
    such a name. (Sessions 7–8 let JAX write its copy too, and compiled once more when a
    run had stopped between the two writes.)
    """
    from ._compile import jit

    def program(*xs):
        return fn(*xs, **static)

    with _no_jax_cache_copy():
        # The function's own compile profile ("latency" for the optimiser's programs):
        # ``program`` calls ``fn`` traced, where only the outer program's options apply.
        lowered = jit(_named(program, fn, key), profile=getattr(fn, "profile", "throughput")).lower(*args)
        _start_waiting_tasks()  # XLA's compilation releases the GIL
        return lowered.compile()


def _load(key: str):
    """The stored executable ``key`` (its GIL-free load starts the waiting tasks), or None
    when there is none or it cannot be read."""
    import pickle

    from jax.experimental import serialize_executable

    path = _PROGRAM_DIR[0] / f"{key}.pickle"
    if not path.exists():
        return None
    try:
        blob = pickle.loads(path.read_bytes())
        _start_waiting_tasks()  # loading releases the GIL
        return serialize_executable.deserialize_and_load(*blob)
    except Exception:  # a damaged or foreign entry: compiled again and overwritten
        return None


def _store(key: str, compiled, folder: Path) -> None:
    """Keep ``compiled`` (a fresh compilation: :func:`_fresh_compile`) as ``key`` in ``folder``."""
    import pickle

    from jax.experimental import serialize_executable

    try:
        blob = pickle.dumps(serialize_executable.serialize(compiled))
    except Exception:  # a backend without executable serialisation
        return
    path = folder / f"{key}.pickle"
    tmp = path.with_suffix(f".tmp{os.getpid()}-{threading.get_ident()}")
    try:
        tmp.write_bytes(blob)
        os.replace(tmp, path)
        _prune(path.parent)
    except OSError:
        pass  # a read-only cache: the program still runs, it is compiled again next time


_STORING: list[threading.Thread] = []  # executables being written (_store_soon)
_STORING_LOCK = threading.Lock()


def _store_soon(key: str, compiled) -> None:
    """:func:`_store` on a thread of its own, while the program already runs.

    Writing the optimiser's program (3.7 MB) takes 0.3–0.5 s and holds the GIL for most
    of it (``python -m benchmarks.store_gil``: a Python loop beside it ran at 13–15 % of
    its speed), while XLA's compilation releases it. So a write gains where it overlaps a
    compilation: the pair's forward program is written while the backward one compiles
    (:func:`_compile_pair`); beside Python work it only takes turns with it. The CLI's
    ``main`` waits for the writes (:func:`wait_for_stores`) before it returns; the thread
    is not a daemon, so a script's normal exit waits for it too."""
    folder = _PROGRAM_DIR[0]  # as it is now: a test may point the store elsewhere meanwhile
    thread = threading.Thread(target=_store, args=(key, compiled, folder), name=f"jaxwheel-store-{key[:8]}")
    with _STORING_LOCK:
        _STORING.append(thread)
    thread.start()


def wait_for_stores() -> None:
    """Return once every executable handed to the program store has been written."""
    with _STORING_LOCK:
        threads = list(_STORING)
        _STORING.clear()
    for thread in threads:
        thread.join()


def _load_or_compile(key: str, fn, args: tuple, static: dict):
    """The executable of ``fn(*args, **static)``: read from the program folder, or
    traced and compiled now (and written to it on a thread of its own)."""
    compiled = _load(key)
    if compiled is None:
        compiled = _fresh_compile(key, fn, args, static)
        _store_soon(key, compiled)
    return compiled


def _prune(folder: Path) -> None:
    """Delete the least recently written executables beyond :data:`MAX_PROGRAMS`."""
    entries = sorted(folder.glob("*.pickle"), key=lambda f: f.stat().st_mtime)
    for f in entries[: max(0, len(entries) - MAX_PROGRAMS)]:
        f.unlink(missing_ok=True)


def program_store_enabled() -> bool:
    """Whether :func:`cached_call` and :func:`jaxwheel.compiled_vjp_pair` keep compiled
    programs on disk in this process (the CLI turns the store on:
    :func:`jaxwheel.enable_compilation_cache`)."""
    return _enabled()


def _enabled() -> bool:
    # Only while JAX's own cache points at ours (a test that records the settings instead
    # of applying them leaves this off).
    import jax

    d = _PROGRAM_DIR[0]
    return d is not None and jax.config.jax_compilation_cache_dir == str(d.parent)


def cached_call(fn, args: tuple, static: dict | None = None, static_key: str | None = None):
    """``fn(*args, **static)`` through an executable kept on disk between processes.

    ``fn`` is a jitted function, ``args`` its array arguments (pytrees of arrays),
    ``static`` its static keyword arguments and ``static_key`` a text that identifies
    them across processes (e.g. their ``repr`` where it is stable); ``static_key=None``
    means the call cannot be keyed and runs as a plain call. Without the cache
    (:func:`jaxwheel.enable_compilation_cache` not called, or ``JAXWHEEL_NO_CACHE``) it is a plain
    call too. The values are the same: the executable is the one ``jax.jit`` compiles
    for this call, stored and read back.
    """
    static = static or {}
    if static_key is None or not _enabled():
        return fn(*args, **static)
    import jax

    leaves, in_tree = jax.tree_util.tree_flatten(args)
    key = _program_key(fn, static_key, leaves, in_tree)
    if key not in _PROGRAMS:
        _PROGRAMS[key] = _load_or_compile(key, fn, args, static)
    try:
        return _PROGRAMS[key](*args)
    except Exception:  # noqa: BLE001 - an executable that loads but does not run
        # (e.g. a store written by another build): drop it and run the plain jit path, so
        # a damaged cache costs a compilation, never a failed command.
        _PROGRAMS.pop(key, None)
        (_PROGRAM_DIR[0] / f"{key}.pickle").unlink(missing_ok=True)
        return fn(*args, **static)
