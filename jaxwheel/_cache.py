"""Persistent JAX compilation cache for the command line (issue 11: CLI start-up).

Every CLI command is dominated by XLA compilation, paid again on every run. JAX can keep
compiled programs on disk between processes; :func:`enable_compilation_cache` points it
at the user's cache directory, ``$XDG_CACHE_HOME/jaxwheel`` or else
``~/.cache/jaxwheel``. ``JAXWHEEL_NO_CACHE=1`` turns it off. The library itself never
calls this (``import jaxwheel`` changes no JAX setting); the CLI does, in ``main`` before
anything is compiled.

JAX's cache is keyed by the lowered program, so a warm run still traces and lowers each
function before the lookup (1–3 s for the CLI's big programs). :func:`cached_call` also
keeps the compiled executable of a call in ``<cache>/programs``, keyed by the function,
the source of the packages, the versions and settings and the arguments' structure,
shapes and dtypes: a warm run loads it and calls it, with nothing traced.
"""

from __future__ import annotations

import contextlib
import os
import threading
from collections.abc import Callable
from pathlib import Path

#: Environment variable that turns the cache off when set to a non-empty value other than "0".
NO_CACHE_ENV = "JAXWHEEL_NO_CACHE"


def cache_directory() -> Path:
    """``$XDG_CACHE_HOME/jaxwheel`` if XDG_CACHE_HOME is set (and absolute), else ``~/.cache/jaxwheel``."""
    xdg = os.environ.get("XDG_CACHE_HOME", "")
    base = Path(xdg) if xdg and os.path.isabs(xdg) else Path.home() / ".cache"
    return base / "jaxwheel"


def cache_disabled() -> bool:
    """True when ``JAXWHEEL_NO_CACHE`` is set to anything but "", "0"."""
    return os.environ.get(NO_CACHE_ENV, "") not in ("", "0")


def enable_compilation_cache() -> Path | None:
    """Turn on JAX's persistent compilation cache in :func:`cache_directory`.

    Returns the directory, or None when ``JAXWHEEL_NO_CACHE`` is set or the directory
    cannot be created (the CLI then compiles as before; a cache is never required).
    Every compiled program is kept, however quick its compilation: the CLI's many small
    programs add up.
    """
    _PROGRAM_DIR[0] = None
    if cache_disabled():
        return None
    path = cache_directory()
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError:
        return None
    import jax

    jax.config.update("jax_compilation_cache_dir", str(path))
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)
    jax.config.update("jax_persistent_cache_min_entry_size_bytes", 0)
    try:
        (path / "programs").mkdir(exist_ok=True)
        _PROGRAM_DIR[0] = path / "programs"
    except OSError:
        pass
    return path


# --- Compiled programs, traced once (issue 11): what the compilation cache leaves. ---
#
# JAX's persistent cache keeps compiled executables keyed by the lowered program, so a
# warm run still traces every function in Python and lowers it to StableHLO before it
# can look the executable up: for the CLI's programs (the value and gradient of a static
# and a dynamic solve) that is 1–3 s a program, more than the lookup saves.
# :func:`cached_call` keeps the compiled executable itself (``jax.experimental.
# serialize_executable``) in ``<cache>/programs``, keyed by everything that decides the
# trace: the function, the source of the packages it is built from, the library
# versions, the backend and JAX's numeric settings, the static arguments and the
# structure, shapes and dtypes of the array arguments. A warm run loads the executable
# and calls it: no tracing, no lowering.

_PROGRAM_DIR: list[Path | None] = [None]  # set by enable_compilation_cache
#: Most executables kept in the program folder; beyond it the oldest go (each source
#: edit keys new ones, and an executable is megabytes).
MAX_PROGRAMS = 64
_PROGRAMS: dict[str, object] = {}  # key -> the loaded executable (None: run plain)
_FINGERPRINT: dict[tuple[str, ...], str] = {}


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


# --- Work for the time XLA spends compiling or loading a program ---
#
# XLA compiles a program, and loads a stored one, in C++ with the GIL released: for the
# CLI's programs that is 0.6–4 s in which a second thread runs at full speed. Started
# earlier, beside the tracing (pure Python), such a thread only shares the GIL: importing
# matplotlib took 2.5 s instead of 0.7 s next to a busy Python thread.


class BesideXla:
    """A task that runs on a thread from the next compilation or load of a stored program
    (:func:`run_beside_xla`); :meth:`join` waits for it, or runs it here if none came."""

    def __init__(self, task: Callable[[], None]):
        self._task = task
        self._thread: threading.Thread | None = None
        self._ran_here = False
        self._lock = threading.Lock()

    def start(self) -> None:
        with self._lock:
            if self._thread is None and not self._ran_here:
                self._thread = threading.Thread(target=self._task, name="jaxwheel-beside-xla", daemon=True)
                self._thread.start()

    def join(self) -> None:
        with self._lock:
            run_here = self._thread is None and not self._ran_here
            self._ran_here = self._ran_here or run_here
        if run_here:  # no compilation or load came (no cache, or all of it in memory)
            with _WAITING_LOCK:
                if self in _WAITING:
                    _WAITING.remove(self)
            self._task()
        elif self._thread is not None:
            self._thread.join()


_WAITING: list[BesideXla] = []
_WAITING_LOCK = threading.Lock()  # compiled_vjp_pair loads its two programs on two threads


def run_beside_xla(task: Callable[[], None]) -> BesideXla:
    """Run ``task`` (no arguments; it must not raise) on a thread while :func:`cached_call`
    next compiles or loads a program; ``join()`` the handle before using its result."""
    handle = BesideXla(task)
    with _WAITING_LOCK:
        _WAITING.append(handle)
    return handle


def _start_waiting_tasks() -> None:
    with _WAITING_LOCK:
        waiting = list(_WAITING)
        _WAITING.clear()
    for handle in waiting:
        handle.start()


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


# --- A gradient as two programs compiled at once (issue 11: cold CLI start-up) ---
#
# XLA compiles one program on one core; two programs compile side by side on two (the
# optimiser's gradient program beside a forward program: 4.4 s for both against
# 5.7–7.1 s one after the other). ``compiled_vjp_pair`` splits a value and its gradient
# into a forward program, which returns the VJP's residuals as arrays, and a backward
# program, which applies the VJP to them: the forward compiles on a second thread while
# the backward is traced and compiled here.


class VjpStructure:
    """The tree structure of the forward program's VJP (``treedef``, a ``jax.tree_util``
    treedef) and the layout of its packed residuals (:func:`_pack`), recorded while the
    forward program is traced and read while the backward one is."""

    treedef = None
    dtypes: tuple[str, ...] = ()
    layout: tuple = ()


_PAIRS: dict[str, tuple] = {}  # forward key -> (forward executable, backward executable)


def _pack(residuals, structure: VjpStructure) -> tuple:
    """The residual arrays as one flat array per dtype (their layout in ``structure``).

    A call of a compiled program costs Python time per argument and result (tens of
    microseconds each); the optimiser's VJP has over 600 residuals."""
    import jax.numpy as jnp

    groups: dict[str, list] = {}
    layout = []
    for r in residuals:
        group = groups.setdefault(str(r.dtype), [])
        layout.append((str(r.dtype), len(group), r.shape))
        group.append(jnp.ravel(r))
    structure.dtypes = tuple(sorted(groups))
    structure.layout = tuple(layout)
    return tuple(jnp.concatenate(groups[d]) for d in structure.dtypes)


def _unpack(packed: tuple, structure: VjpStructure) -> list:
    """The residual arrays of :func:`_pack`, in their order and shapes."""
    import math

    starts: dict[str, list[int]] = {d: [0] for d in structure.dtypes}
    for dtype, _, shape in structure.layout:
        starts[dtype].append(starts[dtype][-1] + math.prod(shape))
    flat = dict(zip(structure.dtypes, packed, strict=True))
    return [
        flat[dtype][starts[dtype][i] : starts[dtype][i + 1]].reshape(shape)
        for dtype, i, shape in structure.layout
    ]


def _compile_pair(keys, forward, backward, args, static):
    """(forward, backward) executables, compiled now: the forward on a second thread.

    With the store on, each is handed to it (:func:`_store_soon`) as soon as it is
    compiled: the forward's serialisation then runs while the backward still compiles."""
    import jax

    from ._compile import jit

    structure = VjpStructure()

    def forward_program(*xs):
        *outs, residuals = forward(*xs, structure=structure, **static)
        return (*outs, _pack(residuals, structure))

    def backward_program(packed, cotangent):
        return backward(_unpack(packed, structure), cotangent, structure=structure, **static)

    _named(forward_program, forward, keys[0])
    _named(backward_program, backward, keys[1])
    # With the store on, it keeps both: no second copy in JAX's cache (_fresh_compile).
    with _no_jax_cache_copy(active=_enabled()):
        lowered = jit(forward_program, profile=getattr(forward, "profile", "throughput")).lower(*args)
        _start_waiting_tasks()
        done: dict = {}

        def compile_forward():
            try:
                done["forward"] = lowered.compile()
                if _enabled():
                    _store_soon(keys[0], done["forward"])
            except BaseException as error:  # noqa: BLE001 - raised again below
                done["error"] = error

        thread = threading.Thread(target=compile_forward, name="jaxwheel-compile-forward", daemon=True)
        thread.start()
        try:
            out = lowered.out_info  # (value, ..., packed residuals) as shapes and dtypes
            avals = jax.tree_util.tree_map(
                lambda o: jax.ShapeDtypeStruct(o.shape, o.dtype), (out[-1], out[0])
            )
            jitted = jit(backward_program, profile=getattr(backward, "profile", "throughput"))
            compiled_backward = jitted.lower(*avals).compile()
            if _enabled():
                _store_soon(keys[1], compiled_backward)
        finally:
            thread.join()
    if "error" in done:
        raise done["error"]
    return done["forward"], compiled_backward


def compiled_vjp_pair(forward, backward, args: tuple, static: dict, static_key: str):
    """The executables of a value and its gradient, as two programs compiled side by side.

    ``forward(*args, structure, **static)`` returns a tuple whose first entry is the value
    (an array: the outputs the VJP is taken of) and whose last is the flat list of the
    VJP's residual arrays, with their tree structure recorded in ``structure.treedef``
    (a :class:`VjpStructure`); ``backward(residuals, cotangent, structure, **static)``
    rebuilds the VJP from them and applies it to ``cotangent`` (shaped like the value).
    Returns (forward executable, called with ``args``; backward executable, called with
    (residuals, cotangent)), kept for the process and, with the CLI's cache on, in its
    store (one key each, the backward's derived from the forward's). Both are compiled
    at once, the forward on a second thread (module comment above); stored, both are
    loaded, the backward on a second thread. ``static_key`` identifies ``static`` across
    processes, as for :func:`cached_call`.
    """
    import hashlib

    import jax

    leaves, in_tree = jax.tree_util.tree_flatten(args)
    key = _program_key(forward, static_key, leaves, in_tree)
    if key in _PAIRS:
        return _PAIRS[key]
    keys = (
        key,
        hashlib.sha256(f"{key}\nbackward {backward.__module__}.{backward.__qualname__}".encode()).hexdigest(),
    )
    pair = None
    if _enabled():
        loaded: dict = {}
        thread = threading.Thread(target=lambda: loaded.update(backward=_load(keys[1])), daemon=True)
        thread.start()
        loaded["forward"] = _load(keys[0])
        thread.join()
        if loaded["forward"] is not None and loaded.get("backward") is not None:
            pair = (loaded["forward"], loaded["backward"])
    if pair is None:
        pair = _compile_pair(keys, forward, backward, args, static)  # and stored (_store_soon)
    _PAIRS[key] = pair
    return pair


def _prune(folder: Path) -> None:
    """Delete the least recently written executables beyond :data:`MAX_PROGRAMS`."""
    entries = sorted(folder.glob("*.pickle"), key=lambda f: f.stat().st_mtime)
    for f in entries[: max(0, len(entries) - MAX_PROGRAMS)]:
        f.unlink(missing_ok=True)


def program_store_enabled() -> bool:
    """Whether :func:`cached_call` and :func:`compiled_vjp_pair` keep compiled programs
    on disk in this process (the CLI turns the store on: :func:`enable_compilation_cache`)."""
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
    (:func:`enable_compilation_cache` not called, or ``JAXWHEEL_NO_CACHE``) it is a plain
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
