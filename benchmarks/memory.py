"""Measurement 5: peak memory (VmHWM of a fresh subprocess) against batch size and
``chunk_size``, including 10⁶ points in chunks (:mod:`benchmarks._worker` ``memory``)."""

from __future__ import annotations

from ._harness import child

#: (points, chunk_size) of the full run and of the quick run.
FULL_CONFIGS = ((1_000, None), (10_000, None), (10_000, 1_000), (100_000, 1_000), (1_000_000, 1_000))
QUICK_CONFIGS = ((10_000, None), (10_000, 1_000))


def memory(configs=FULL_CONFIGS) -> list[dict]:
    """One row per (points, chunk) of ``configs``, each from its own process."""
    rows = []
    for n, chunk in configs:
        r = child("memory", dict(points=n, chunk=chunk))
        rows.append(r)
        print(
            f"  {n:>8} pts, chunk {chunk!s:>6}: peak RSS {r['peak_rss_mb']:7.0f} MB"
            f" (after imports {r['base_rss_mb']:.0f} MB),"
            f" {r['points_per_s']:.0f} pts/s",
            flush=True,
        )
    return rows


def million_point_row(big: dict, ref_row: dict) -> dict:
    """The 10⁶-point throughput row from the memory run (one call, compile included);
    the baselines' rates are those of ``ref_row`` (NumPy and SciPy rates are flat in N)."""
    row = dict(
        points=big["points"],
        chunk_size=big["chunk"],
        jw_points_per_s=big["points_per_s"],
        jw_time_includes_compile=True,
        numpy_points_per_s=ref_row["numpy_points_per_s"],
        numpy_timed=False,
        numpy_max_rel_err=big["numpy_max_rel_err"],
        scipy_points_per_s=ref_row["scipy_points_per_s"],
        scipy_timed=False,
    )
    row["speedup_vs_scipy"] = row["jw_points_per_s"] / row["scipy_points_per_s"]
    row["speedup_vs_numpy"] = row["jw_points_per_s"] / row["numpy_points_per_s"]
    return row
