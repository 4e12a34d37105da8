"""Files a later command loads and runs: only those private to this user.

The CLI's caches hold compiled programs (the program store's are pickles, and
unpickling runs code), and ``XDG_CACHE_HOME`` may point at a shared folder. A folder is
used only while it is a directory, not a symlink, owned by this user and writable by no
one else; a file is read only when, checked on the opened descriptor without following
a symlink, it is a regular file owned by this user and writable by no one else.
Anything else is skipped with a :class:`CacheWarning`.
"""

from __future__ import annotations

import os
import stat
import warnings
from pathlib import Path


class CacheWarning(UserWarning):
    """A cache folder or file that is not private to this user was skipped."""


def _private(st: os.stat_result, kind) -> bool:
    """Of ``kind`` (``stat.S_ISDIR`` or ``S_ISREG``), owned by this user, writable by no one else."""
    return kind(st.st_mode) and st.st_uid == os.getuid() and not st.st_mode & (stat.S_IWGRP | stat.S_IWOTH)


def private_directory(path: Path) -> bool:
    """Create ``path`` (mode 0700, parents as needed) and say whether it may be used: a
    directory, not a symlink, owned by this user and writable by no one else. A folder
    that is not warns (:class:`CacheWarning`)."""
    try:
        path.mkdir(mode=0o700, parents=True, exist_ok=True)
        st = os.lstat(path)
    except OSError:
        return False
    if _private(st, stat.S_ISDIR):
        return True
    warnings.warn(
        f"jaxwheel cache: {path} is not a private directory of this user "
        "(a symlink, another owner, or writable by group or others): the cache is off",
        CacheWarning,
        stacklevel=2,
    )
    return False


def read_private_file(path: Path) -> bytes | None:
    """The bytes of ``path`` if it is a regular file owned by this user and writable by no
    one else, checked on the opened descriptor without following a symlink; None when
    there is no such file (a file that exists but is not private warns)."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        return None
    except OSError:  # a symlink (ELOOP) or an unreadable entry
        warnings.warn(f"jaxwheel cache: skipped {path} (a symlink or unreadable)", CacheWarning, stacklevel=2)
        return None
    with os.fdopen(fd, "rb") as f:
        if not _private(os.fstat(f.fileno()), stat.S_ISREG):
            warnings.warn(
                f"jaxwheel cache: skipped {path} (not a regular file of this user's, "
                "or writable by group or others)",
                CacheWarning,
                stacklevel=2,
            )
            return None
        return f.read()
