"""Persistent JAX compilation cache for the command line (issue 11: CLI start-up).

Every CLI command is dominated by XLA compilation, paid again on every run. JAX can keep
compiled programs on disk between processes; :func:`enable_compilation_cache` points it
at the user's cache directory, ``$XDG_CACHE_HOME/jaxwheel`` or else
``~/.cache/jaxwheel``. ``JAXWHEEL_NO_CACHE=1`` turns it off. The library itself never
calls this (``import jaxwheel`` changes no JAX setting); the CLI does, in ``main`` before
anything is compiled.

JAX's cache is keyed by the lowered program, so a warm run still traces and lowers each
function before the lookup (1–3 s for the CLI's big programs). The CLI's program store
(:mod:`jaxwheel._program_store`, in ``<cache>/programs``, turned on here) keeps the
compiled executables themselves: a warm run loads and calls them, with nothing traced.
"""

from __future__ import annotations

import os
from pathlib import Path

from . import _program_store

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
    _program_store.use_folder(None)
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
        _program_store.use_folder(path / "programs")
    except OSError:
        pass
    return path
