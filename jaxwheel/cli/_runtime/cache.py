"""The CLI's cache root: JAX's persistent compilation cache and the program store.

Every CLI command is dominated by XLA compilation, paid again on every run. JAX can keep
compiled programs on disk between processes; :func:`enable_compilation_cache` points it
at ``$XDG_CACHE_HOME/jaxwheel`` or else ``~/.cache/jaxwheel``, and turns on the CLI's
program store (:mod:`jaxwheel.cli._runtime.program_store`) in ``<root>/programs``.
``JAXWHEEL_NO_CACHE=1`` turns both off. The library never calls this (``import
jaxwheel`` changes no JAX setting); the CLI does, in ``main`` before anything compiles.

Both caches hold files that a later command loads and runs (the program store's are
pickles), and ``XDG_CACHE_HOME`` may point at a shared folder. So the root is created
with mode 0700 and used only while it is a directory (not a symlink) owned by this user
and writable by no one else (:mod:`jaxwheel.cli._runtime.private_files`); the program
folder likewise. Otherwise both caches stay off, with a :class:`CacheWarning`, and the command compiles
as it would without a cache.
"""

from __future__ import annotations

import os
from pathlib import Path

from . import program_store as _program_store
from .private_files import CacheWarning as CacheWarning
from .private_files import private_directory as private_directory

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
    """Turn on JAX's persistent compilation cache and the program store in
    :func:`cache_directory`.

    Returns the root, or None when ``JAXWHEEL_NO_CACHE`` is set or the root cannot be
    created or is not private (module docstring): the CLI then compiles as it would
    without a cache. Every compiled program is kept, however quick its compilation: the
    CLI's many small programs add up.
    """
    _program_store.use_folder(None)
    if cache_disabled():
        return None
    path = cache_directory()
    if not private_directory(path):
        return None
    import jax

    jax.config.update("jax_compilation_cache_dir", str(path))
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)
    jax.config.update("jax_persistent_cache_min_entry_size_bytes", 0)
    if private_directory(path / "programs"):
        _program_store.use_folder(path / "programs")
    return path
