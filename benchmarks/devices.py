"""Measurement 6: multi-device scaling, one sweep sharded with ``jax.shard_map`` over 1 and
2 host CPU devices (``--xla_force_host_platform_device_count=2``, in a subprocess)."""

from __future__ import annotations

import os

from ._harness import child


def multi_device(points: int, reps: int) -> dict:
    """Points per second on 1 and 2 devices and their ratio (:mod:`benchmarks._worker`).

    If the sharded sweep fails under ``shard_map``'s default check of varying manual axes
    (``check_vma``), the error (its first line naming an Error) is recorded and shown in
    the report, and the measurement is taken again with ``check_vma=False``."""
    flags = (os.environ.get("XLA_FLAGS", "") + " --xla_force_host_platform_device_count=2").strip()
    error = None
    for check_vma in (True, False):
        try:
            r = child("devices", dict(points=points, reps=reps, check_vma=check_vma), {"XLA_FLAGS": flags})
            break
        except RuntimeError as exc:
            lines = [line for line in str(exc).splitlines() if line.strip()]
            error = next((line.strip() for line in lines if "Error:" in line), lines[-1])
            print(f"  sharded sweep failed with check_vma={check_vma}: {error}", flush=True)
            if not check_vma:
                return dict(points=points, error=error)
    r["error_with_check_vma"] = error
    print(
        f"  {points} pts: 1 device {r['points_per_s_1']:.0f}/s, 2 devices {r['points_per_s_2']:.0f}/s,"
        f" scaling {r['scaling']:.2f}x (process CPU use {r['cpu_util_1']:.2f} / {r['cpu_util_2']:.2f} cores)",
        flush=True,
    )
    return r
