"""Running the two baselines on a benchmark batch: the SciPy reference and the NumPy peer."""

from __future__ import annotations

import time
import warnings

import numpy as np

from . import agree, cases
from . import numpy_reference as npref
from . import scipy_reference as spref


def scipy_rows(b: cases.Batch, n_points: int, seed: int = 1) -> np.ndarray:
    """Designs of the batch for the SciPy subsample (whole slip rows, static once per design)."""
    n_d = int(np.size(b.load.W))
    per = b.slips.size
    k = max(1, min(n_d, n_points // per))
    return np.sort(np.random.default_rng(seed).choice(n_d, size=k, replace=False))


def run_scipy(b: cases.Batch, rows, options: spref.Options) -> tuple[dict, float]:
    """SciPy reference on designs ``rows`` of the batch: (fields as arrays, seconds)."""
    res = {f: [] for f in agree.OUTPUT_FIELDS + agree.STATIC_FIELDS}
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # quad's roundoff notes at the 1e-12 tolerance
        for i in rows:
            s, w, W = cases.design(b, int(i))
            for p in spref.sweep(s, w, W, b.slips, options):
                for f in res:
                    res[f].append(p[f])
    dt = time.perf_counter() - t0
    shape = (len(rows), b.slips.size) if np.ndim(b.load.W) else (b.slips.size,)
    return {f: np.asarray(v, float).reshape(shape) for f, v in res.items()}, dt


def run_numpy(b: cases.Batch, options, chunk=None) -> dict:
    """The vectorised NumPy peer on the whole batch (optionally in chunks of points)."""
    with np.errstate(all="ignore"):
        out = npref.sweep(
            cases.plain_soil(b.soil),
            cases.plain_wheel(b.wheel),
            np.asarray(b.load.W),
            b.slips,
            options,
            chunk,
        )
    if not np.ndim(b.load.W):
        out = {k: v[0] for k, v in out.items()}
    return out
