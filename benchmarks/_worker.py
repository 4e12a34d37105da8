"""Subprocess tasks of :mod:`benchmarks.run` (fresh process per configuration).

    python -m benchmarks._worker memory  '{"points": 1000000, "chunk": 1000}'
    python -m benchmarks._worker devices '{"points": 20000, "reps": 3, "check_vma": true}'

Prints one JSON line. ``memory`` reports the peak resident set (VmHWM of
/proc/self/status, the high-water mark over the whole process) of one jw.sweep, and the
same after the imports, so the increment is visible. ``devices`` needs
``XLA_FLAGS=--xla_force_host_platform_device_count=2`` and times one sweep sharded with
``jax.shard_map`` over 1 and then 2 devices, interleaved.
"""

from __future__ import annotations

import json
import os
import sys
import time


def _vm(key: str) -> float:
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith(key + ":"):
                return float(line.split()[1]) / 1024.0  # kB → MB
    raise KeyError(key)


def memory(points: int, chunk: int | None) -> dict:
    import jax

    jax.config.update("jax_enable_x64", True)
    import numpy as np

    import jaxwheel as jw

    from . import agree, cases
    from . import numpy_reference as npref

    b = cases.batch(points)
    base = _vm("VmHWM")
    t0 = time.perf_counter()
    out = jw.sweep(b.soil, b.wheel, b.load, b.slips, chunk_size=chunk)
    jax.block_until_ready(out)
    wall = time.perf_counter() - t0
    host = {
        f: np.asarray(getattr(out, f)) for f in ("z", "DP", "T", "eta")
    }  # results on the host, as a user takes them
    peak = _vm("VmHWM")
    # Agreement on a few designs (after the peak is read, so it does not count).
    rows = np.arange(0, int(np.size(b.load.W)), max(1, int(np.size(b.load.W)) // 50))
    sub = cases.Batch(
        b.soil,
        b.wheel.replace(P_w=np.asarray(b.wheel.P_w)[rows]),
        jw.Load(W=np.asarray(b.load.W)[rows]),
        b.slips,
    )
    with np.errstate(all="ignore"):
        ref = npref.sweep(
            cases.plain_soil(sub.soil), cases.plain_wheel(sub.wheel), np.asarray(sub.load.W), sub.slips
        )
    sel = jax.tree_util.tree_map(lambda x: np.asarray(x)[rows], out)
    # Every lane, braking included: the peer runs the same algorithm (the arc cut at the
    # zero of j(θ) too), and the same default options.
    err = agree.check("numpy", agree.errors(sel, ref, np.asarray(sub.load.W), 0.1))
    del host
    return dict(
        points=b.n_points,
        chunk=chunk,
        peak_rss_mb=peak,
        base_rss_mb=base,
        wall_s_including_compile=wall,
        points_per_s=b.n_points / wall,
        numpy_max_rel_err=err,
        numpy_agreement_points=int(rows.size * b.slips.size),
    )


def devices(points: int, reps: int, check_vma: bool = True) -> dict:
    import jax

    jax.config.update("jax_enable_x64", True)
    import numpy as np
    from jax.sharding import Mesh, NamedSharding
    from jax.sharding import PartitionSpec as P

    import jaxwheel as jw

    from . import cases

    n_dev = jax.device_count()
    if n_dev < 2:
        raise RuntimeError(
            f"need 2 devices, have {n_dev}: set XLA_FLAGS=--xla_force_host_platform_device_count=2"
        )
    b = cases.batch(points)
    soil, slips = b.soil, b.slips

    def local(P_w, W):
        # Each device sweeps its own designs; validation is skipped for tracers.
        wheel = jw.Wheel(D=0.2, b=0.1, P_w=P_w, h=0.05, k_e=7.0)
        return jw.sweep(soil, wheel, jw.Load(W=W), slips)

    fns, inputs = {}, {}
    for k in (1, 2):
        mesh = Mesh(np.array(jax.devices()[:k]), ("d",))
        spec = NamedSharding(mesh, P("d"))
        inputs[k] = (
            jax.device_put(np.asarray(b.wheel.P_w), spec),
            jax.device_put(np.asarray(b.load.W), spec),
        )
        fns[k] = jax.jit(
            jax.shard_map(local, mesh=mesh, in_specs=(P("d"), P("d")), out_specs=P("d"), check_vma=check_vma)
        )
    compile_s = {}
    outs = {}
    for k in (1, 2):
        t0 = time.perf_counter()
        outs[k] = jax.block_until_ready(fns[k](*inputs[k]))
        compile_s[k] = time.perf_counter() - t0
    same = bool(
        np.allclose(np.asarray(outs[1].DP), np.asarray(outs[2].DP), rtol=1e-12, atol=0, equal_nan=True)
    )
    times = {1: [], 2: []}
    cpu = {1: [], 2: []}
    for _ in range(reps):
        for k in (1, 2):
            c0 = os.times()
            t0 = time.perf_counter()
            jax.block_until_ready(fns[k](*inputs[k]))
            dt = time.perf_counter() - t0
            c1 = os.times()
            times[k].append(dt)
            cpu[k].append((c1.user - c0.user + c1.system - c0.system) / dt)
    best = {k: min(v) for k, v in times.items()}
    return dict(
        points=b.n_points,
        devices=n_dev,
        best_s_1=best[1],
        best_s_2=best[2],
        points_per_s_1=b.n_points / best[1],
        points_per_s_2=b.n_points / best[2],
        scaling=best[1] / best[2],
        cpu_util_1=max(cpu[1]),
        cpu_util_2=max(cpu[2]),
        first_call_s_1=compile_s[1],
        first_call_s_2=compile_s[2],
        results_identical=same,
        check_vma=check_vma,
        load_avg=os.getloadavg(),
    )


def main() -> int:
    task, args = sys.argv[1], json.loads(sys.argv[2])
    out = {"memory": memory, "devices": devices}[task](**args)
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
