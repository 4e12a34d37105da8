"""Where ``import jaxwheel`` spends its time, and what one dependency's version costs.

    python -m benchmarks.import_cost [--reps 5] [--alt-path DIR] [--json PATH]

Each run is a fresh ``python -X importtime -c "import jaxwheel"`` process (started from the
current directory, so run it from the checkout's root), timed by wall clock from spawn to
exit. From the ``-X importtime`` lines it sums the cumulative time of the top-level
imports that matter here: ``numpy``, ``ml_dtypes``, ``jax`` (without ``ml_dtypes``, which
it imports first) and ``jaxwheel``'s own modules (the rest). ``-X importtime`` itself
adds a little, so the wall times are what to compare.

``--alt-path DIR`` runs every second process with ``DIR`` first on ``PYTHONPATH``: a folder
with another version of a dependency (``pip install --no-deps --target DIR ml_dtypes==0.7.0``),
interleaved with the installed one, so both see the same machine load. Each process
prints the version of ``ml_dtypes`` it imported, so a wrong path cannot pass unnoticed.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

CODE = "import jaxwheel, ml_dtypes, numpy; print(ml_dtypes.__version__, numpy.__version__)"


def _cumulative_us(stderr: str) -> dict[str, int]:
    """Cumulative µs of each module, by name, where it was imported (each is imported once)."""
    out: dict[str, int] = {}
    for line in stderr.splitlines():
        if not line.startswith("import time:") or "imported package" in line:
            continue
        _self, cumulative, name = line[len("import time:") :].split("|")
        out[name.strip()] = int(cumulative)
    return out


def one_run(alt_path: str | None) -> dict:
    env = dict(os.environ)
    if alt_path:
        env["PYTHONPATH"] = alt_path + os.pathsep + env.get("PYTHONPATH", "")
    t0 = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, "-X", "importtime", "-c", CODE], env=env, capture_output=True, text=True, check=True
    )
    wall = time.perf_counter() - t0
    ml_version, np_version = proc.stdout.split()
    cum = _cumulative_us(proc.stderr)
    ml = cum.get("ml_dtypes", 0)
    jax = cum.get("jax", 0)
    total = cum.get("jaxwheel", 0)
    return {
        "wall_s": wall,
        "ml_dtypes": ml_version,
        "numpy": np_version,
        "numpy_s": cum.get("numpy", 0) / 1e6,
        "ml_dtypes_s": ml / 1e6,
        # jax imports ml_dtypes inside its own import (jax._src.dtypes), so it is in jax's sum
        "jax_without_ml_dtypes_s": (jax - ml) / 1e6,
        "jaxwheel_own_s": (total - jax) / 1e6,
    }


def summarise(runs: list[dict]) -> dict:
    keys = ["wall_s", "numpy_s", "ml_dtypes_s", "jax_without_ml_dtypes_s", "jaxwheel_own_s"]
    return {
        "ml_dtypes": sorted({r["ml_dtypes"] for r in runs}),
        "numpy": sorted({r["numpy"] for r in runs}),
        **{f"median_{k}": statistics.median(r[k] for r in runs) for k in keys},
        "wall_runs_s": [round(r["wall_s"], 3) for r in runs],
        "runs": runs,
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=5, help="processes per variant")
    ap.add_argument("--alt-path", default=None, help="a folder put first on PYTHONPATH in every second run")
    ap.add_argument("--json", default=None, metavar="PATH")
    args = ap.parse_args(argv)
    variants = {"installed": None}
    if args.alt_path:
        variants["alt"] = args.alt_path
    runs: dict[str, list[dict]] = {k: [] for k in variants}
    load_start = os.getloadavg()
    for _ in range(args.reps):
        for name, path in variants.items():
            runs[name].append(one_run(path))
    result = {
        "load_avg_start": load_start,
        "load_avg": os.getloadavg(),
        **{name: summarise(r) for name, r in runs.items()},
    }
    print(f"load average {load_start[0]:.1f} → {result['load_avg'][0]:.1f}")
    print(
        "| variant | ml_dtypes | numpy | wall s, median (runs) | numpy s | ml_dtypes s "
        "| jax s (without it) | jaxwheel s |"
    )
    print("|---|---|---|---|---:|---:|---:|---:|")
    for name in variants:
        s = result[name]
        print(
            f"| {name} | {', '.join(s['ml_dtypes'])} | {', '.join(s['numpy'])} | "
            f"{s['median_wall_s']:.2f} ({', '.join(f'{w:.2f}' for w in s['wall_runs_s'])}) | "
            f"{s['median_numpy_s']:.3f} | {s['median_ml_dtypes_s']:.3f} | "
            f"{s['median_jax_without_ml_dtypes_s']:.3f} | {s['median_jaxwheel_own_s']:.3f} |"
        )
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(result, fh, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
