"""Measurement 6: multi-device scaling, one sweep sharded with ``jax.shard_map`` over 1 and
2 host CPU devices (``--xla_force_host_platform_device_count=2``, in a subprocess)."""

from __future__ import annotations

import os

from ._harness import child


def multi_device(points: int, reps: int) -> dict:
    """Points per second on 1 and 2 devices and their ratio (:mod:`benchmarks._worker`)."""
    flags = (os.environ.get("XLA_FLAGS", "") + " --xla_force_host_platform_device_count=2").strip()
    r = child("devices", dict(points=points, reps=reps), {"XLA_FLAGS": flags})
    print(
        f"  {points} pts: 1 device {r['points_per_s_1']:.0f}/s, 2 devices {r['points_per_s_2']:.0f}/s,"
        f" scaling {r['scaling']:.2f}x (process CPU use {r['cpu_util_1']:.2f} / {r['cpu_util_2']:.2f} cores)",
        flush=True,
    )
    return r
