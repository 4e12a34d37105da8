"""Measurement 1: throughput (slip points per second) against the SciPy reference and the
NumPy peer, each batch gated by agreement to 1e-6 before its timings count.

A point is the full dynamic sinkage solve plus all forces.
"""

from __future__ import annotations

import time

import numpy as np

import jaxwheel as jw

from . import agree, cases
from ._harness import block, interleaved
from .baselines import run_numpy, run_scipy, scipy_rows

#: Batches (points) of the full run; quick mode runs QUICK_BATCHES.
FULL_BATCHES = (1, 21, 1_000, 10_000, 100_000)  # 10⁶ runs in the memory subprocess
QUICK_BATCHES = (21, 10_000)
#: Largest batch run unchunked (10⁴ points already take ~1.3 GB, see RESULTS.md).
UNCHUNKED_MAX = 10_000
CHUNK = 10_000
#: NumPy is timed up to this batch (its rate is flat in N beyond 10³); above it, the
#: ratio uses the rate at this batch and says so.
NUMPY_MAX = 100_000
SCIPY_POINTS = {True: 40, False: 200}


def _scipy_gate(b: cases.Batch, out, quick: bool, opts) -> dict:
    """Agreement with the SciPy reference on a subsample of whole slip rows, and its time."""
    rows = scipy_rows(b, SCIPY_POINTS[quick])
    ref_sp, t_sp = run_scipy(b, rows, opts)
    sub = rows if np.ndim(b.load.W) else None
    W = np.asarray(b.load.W, float)
    Wsub = W[sub] if sub is not None else W
    r = float(np.asarray(b.wheel.r))
    drive = b.slips >= 0
    row = dict(scipy_points=int(ref_sp["z"].size))
    row["scipy_max_rel_err"] = agree.check("scipy", agree.errors(out, ref_sp, Wsub, r, sub, drive))
    if (~drive).any():
        row["scipy_max_rel_err_braking"] = agree.check(
            "scipy (braking lanes)",
            agree.errors(out, ref_sp, Wsub, r, sub, ~drive),
            agree.BRAKING_TOLERANCE,
        )
    row["scipy_s_per_point"] = t_sp / ref_sp["z"].size
    return row


def _numpy_gate(b: cases.Batch, out, opts, chunk) -> tuple[dict, float]:
    """Agreement with the NumPy peer on every point (chunked like jaxwheel), and its time."""
    t0 = time.perf_counter()
    ref_np = run_numpy(b, opts, chunk)
    t_first = time.perf_counter() - t0
    return numpy_agreement(b, out, ref_np), t_first


def numpy_agreement(b: cases.Batch, out, ref_np: dict) -> dict:
    """Driving and braking lanes, each to agree.NUMPY_TOLERANCE (the peer runs the same
    algorithm, the front arc's cut at the zero of j(θ) under braking included)."""
    W = np.asarray(b.load.W, float)
    r = float(np.asarray(b.wheel.r))
    drive = b.slips >= 0
    tol = agree.NUMPY_TOLERANCE
    row = dict(numpy_max_rel_err=agree.check("numpy", agree.errors(out, ref_np, W, r, None, drive), tol))
    if (~drive).any():
        errs = agree.errors(out, ref_np, W, r, None, ~drive)
        row["numpy_max_rel_err_braking"] = agree.check("numpy (braking lanes)", errs, tol)
    return row


def _reps_for(n_points: int, quick: bool, reps: int) -> int:
    if n_points <= 1_000:
        return reps
    return 1 if quick or n_points > 10_000 else 2


def _print_row(row: dict, timed_numpy: bool) -> None:
    print(
        f"  {row['points']:>8} pts: jaxwheel {row['jw_points_per_s']:9.0f}/s"
        f"  numpy {row['numpy_points_per_s']:8.0f}/s"
        f"{'' if timed_numpy else ' (rate at ' + str(NUMPY_MAX) + ')'}"
        f"  scipy {row['scipy_points_per_s']:7.0f}/s"
        f"  ×scipy {row['speedup_vs_scipy']:6.1f}  ×numpy {row['speedup_vs_numpy']:5.2f}"
        f"  (agree: scipy {row['scipy_max_rel_err']:.1e},"
        f" braking {row.get('scipy_max_rel_err_braking', 0):.1e},"
        f" numpy {row.get('numpy_max_rel_err', float('nan')):.1e})",
        flush=True,
    )


def _one_batch(n: int, quick: bool, reps: int, opts, numpy_rate_at_max):
    b = cases.batch(n)
    chunk = None if b.n_points <= UNCHUNKED_MAX else CHUNK

    def f():
        return block(jw.sweep(b.soil, b.wheel, b.load, b.slips, chunk_size=chunk))

    t0 = time.perf_counter()
    out = f()
    first = time.perf_counter() - t0
    row = dict(points=b.n_points, chunk_size=chunk, jw_first_call_s=first)
    row |= _scipy_gate(b, out, quick, opts)
    timed_numpy = b.n_points <= NUMPY_MAX
    fns = {"jw": f}
    if timed_numpy:
        gate, t_np_first = _numpy_gate(b, out, opts, chunk)
        row |= gate
        if b.n_points <= 10_000:
            fns["np"] = lambda: run_numpy(b, opts)
    del out
    t = interleaved(fns, _reps_for(b.n_points, quick, reps))
    jw_best = t["jw"]["best"]
    row.update(jw_best_s=jw_best, jw_median_s=t["jw"]["median"], jw_points_per_s=b.n_points / jw_best)
    row["compile_s"] = max(first - jw_best, 0.0)
    if timed_numpy:
        np_best = min(t["np"]["best"], t_np_first) if "np" in t else t_np_first
        row.update(numpy_best_s=np_best, numpy_points_per_s=b.n_points / np_best, numpy_timed=True)
    else:
        row.update(numpy_points_per_s=numpy_rate_at_max, numpy_timed=False)
    row["scipy_points_per_s"] = 1.0 / row["scipy_s_per_point"]
    row["speedup_vs_scipy"] = row["jw_points_per_s"] / row["scipy_points_per_s"]
    row["speedup_vs_numpy"] = row["jw_points_per_s"] / row["numpy_points_per_s"]
    _print_row(row, timed_numpy)
    return row


def throughput(batches, quick: bool, reps: int) -> list[dict]:
    """One row per batch size (schema jaxwheel-bench/1, ``throughput``)."""
    rows_out = []
    opts = cases.ref_options(jw.ModelOptions())
    numpy_rate_at_max = None
    for n in batches:
        row = _one_batch(n, quick, reps, opts, numpy_rate_at_max)
        if row["numpy_timed"]:
            numpy_rate_at_max = row["numpy_points_per_s"]
        rows_out.append(row)
    return rows_out
