"""Helpers for writing results as records (JSON, CSV, tables): one copy each.

Used by the applications (the paper study's exports), by ``jaxwheel.optimize``'s result
records and by the reports: a number the model cannot give is written as JSON ``null``
(an empty CSV cell), never as the non-standard ``NaN``; runs of grid points are reported
as index ranges.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike


def finite_or_none(x: Any) -> float | None:
    """``float(x)`` if finite, else None (JSON null, empty CSV cell) for NaN / ±inf."""
    x = float(x)
    return x if math.isfinite(x) else None


def json_ready(x: Any) -> Any:
    """``x`` with every non-finite float, in nested dicts, lists and tuples, as None."""
    if isinstance(x, dict):
        return {k: json_ready(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [json_ready(v) for v in x]
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def true_runs(mask: ArrayLike, split_at: ArrayLike | None = None) -> list[tuple[int, int]]:
    """Maximal index ranges [a, b] (inclusive) where ``mask`` holds.

    With ``split_at`` (one value per index), a run also ends where that value changes,
    e.g. where a grid of designs crosses the rigid cut.

    >>> true_runs([False, True, True, False, True])
    [(1, 2), (4, 4)]
    """
    mask = np.asarray(mask, bool)
    key = np.zeros(mask.size, int) if split_at is None else np.asarray(split_at)
    runs, a = [], None
    for j in range(mask.size):
        if mask[j] and a is not None and key[j] == key[a]:
            continue
        if a is not None:
            runs.append((a, j - 1))
            a = None
        if mask[j]:
            a = j
    if a is not None:
        runs.append((a, mask.size - 1))
    return runs
