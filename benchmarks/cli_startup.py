"""CLI start-up: wall time of each command cold and warm against a bare ``import jaxwheel``.

    python -m benchmarks.cli_startup [--reps 2] [--cold-reps 1] [--json PATH] [--baseline DIR ...]

Every figure is a fresh ``python`` process started from the current directory (run it
from the checkout's root, so that its ``jaxwheel`` is the one measured), timed by wall
clock from spawn to exit, with the CPU seconds (user + system) it used beside it (on a
machine shared with other work the CPU time moves less than the wall time):

* **bare import**: ``python -c "import jaxwheel"``, best of ``reps`` runs taken before
  and after the commands (the denominator of every ratio);
* **cold**: the command with ``JAXWHEEL_NO_CACHE`` unset and ``XDG_CACHE_HOME`` pointed at
  a new, empty temporary directory, so the persistent compilation cache starts empty;
* **warm**: the same command again (``reps`` times, best kept) with the same cache dir.

With ``--cold-reps N`` each checkout runs the cold command N times, each with a new empty
cache directory, interleaved; the best is reported (and the median beside it in the JSON
and the table), and the warm runs use the first run's cache.

The commands are issue 11's: ``optimize-pressure --preset paper --slip 0.2 --torque tread
--bounds 1000 30000`` and ``paper --out <tmp>``, run as ``python -m jaxwheel.cli ...``.

``--baseline DIR`` measures another checkout (e.g. the commit before a change, unpacked
with ``git archive``) in the same run, each of its runs next to the same run of this
one, so that before and after see the same machine load; its ratios are against its
own bare import.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

#: Command name → arguments after ``python -m jaxwheel.cli`` ("{out}": a fresh temp dir).
COMMANDS = {
    "optimize-pressure": [
        "optimize-pressure",
        *("--preset", "paper", "--slip", "0.2", "--torque", "tread", "--bounds", "1000", "30000"),
    ],
    "paper": ["paper", "--out", "{out}"],
}
BARE_IMPORT = [sys.executable, "-c", "import jaxwheel"]


def _link_optimize(root: str) -> None:
    """Make ``root``'s own optimize/ folder its ``jaxwheel.optimize``.

    The editable install maps ``jaxwheel.optimize`` to *this* checkout's optimize/ folder
    (pyproject.toml's package-dir), and that mapping outlives PYTHONPATH: without a
    ``jaxwheel/optimize`` in the baseline, its ``jaxwheel`` would import this checkout's
    ``optimize``. A symbolic link in the baseline's ``jaxwheel/`` is found first.
    """
    link = os.path.join(root, "jaxwheel", "optimize")
    if os.path.isdir(os.path.join(root, "optimize")) and not os.path.exists(link):
        os.symlink(os.path.join(root, "optimize"), link)


def _env(cache_home: str | None, root: str | None = None) -> dict:
    env = dict(os.environ)
    env.pop("JAXWHEEL_NO_CACHE", None)
    env["PYTHONPATH"] = os.pathsep.join([root or os.getcwd(), env.get("PYTHONPATH", "")])
    if cache_home is not None:
        env["XDG_CACHE_HOME"] = cache_home
    return env


def _cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def timed(argv: list[str], env: dict, cwd: str | None = None) -> tuple[float, float]:
    """(wall seconds from spawn to exit, CPU seconds) of one process; raises if it fails."""
    c0, t0 = _cpu(), time.perf_counter()
    proc = subprocess.run(argv, env=env, capture_output=True, text=True, cwd=cwd)
    dt, dc = time.perf_counter() - t0, _cpu() - c0
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(argv)} failed ({proc.returncode}):\n{proc.stderr[-2000:]}")
    return dt, dc


def wall(argv: list[str], env: dict, cwd: str | None = None) -> float:
    """Seconds from spawn to exit of one process; raises if it fails."""
    return timed(argv, env, cwd)[0]


def _cli(name: str, out_dir: str) -> list[str]:
    return [sys.executable, "-m", "jaxwheel.cli", *(a.format(out=out_dir) for a in COMMANDS[name])]


def _best(runs: list[tuple[float, float]]) -> tuple[float, float]:
    """The run of least wall time: (wall, cpu)."""
    return min(runs)


def _command(name: str, reps: int, tmp: str, roots: list[str | None], cold_reps: int = 1) -> list[dict]:
    """``cold_reps`` cold runs (each with an empty cache), then ``reps`` warm runs (on the
    first cold run's cache) of one command in each checkout, interleaved."""
    caches = [[tempfile.mkdtemp(prefix=f"cache-{name}-", dir=tmp) for _ in range(cold_reps)] for _ in roots]
    colds: list[list] = [[] for _ in roots]
    for k in range(cold_reps):
        for i, r in enumerate(roots):
            colds[i].append(timed(_cli(name, tempfile.mkdtemp(dir=tmp)), _env(caches[i][k], r), r))
    envs = [_env(c[0], r) for c, r in zip(caches, roots, strict=True)]
    warm: list[list] = [[] for _ in roots]
    for _ in range(reps):
        for i, (e, r) in enumerate(zip(envs, roots, strict=True)):
            warm[i].append(timed(_cli(name, tempfile.mkdtemp(dir=tmp)), e, r))
    out = []
    for i, cache in enumerate(caches):
        files = sum(len(f) for _, _, f in os.walk(cache[0]))
        w, wc = _best(warm[i])
        c, cc = _best(colds[i])
        out.append(dict(command=" ".join(["python -m jaxwheel.cli", *COMMANDS[name]]), cold_s=c,
                        cold_cpu_s=cc, cold_runs_s=[x[0] for x in colds[i]],
                        cold_median_s=statistics.median(x[0] for x in colds[i]), warm_s=w, warm_cpu_s=wc,
                        warm_runs_s=[x[0] for x in warm[i]], cache_files=files))  # fmt: skip
    return out


def _bare(reps: int, tmp: str, roots: list[str | None]) -> list[list]:
    runs: list[list] = [[] for _ in roots]
    for _ in range(reps):
        for i, r in enumerate(roots):
            runs[i].append(timed(BARE_IMPORT, _env(tempfile.mkdtemp(prefix="cache-bare-", dir=tmp), r), r))
    return runs


def measure(reps: int = 2, baselines: list[str] | None = None, cold_reps: int = 1) -> dict:
    """Bare import and every command cold and warm; ratios against the best bare import.

    With ``baselines``, each of those checkouts is measured too, interleaved with this
    one; its result is under ``baselines[DIR]`` in the same form.
    """
    roots: list[str | None] = [None, *(os.path.abspath(b) for b in baselines or [])]
    for root in roots[1:]:
        _link_optimize(root)
    with tempfile.TemporaryDirectory(prefix="jaxwheel-cli-") as tmp:
        bare = _bare(reps, tmp, roots)
        cmds = {name: _command(name, reps, tmp, roots, cold_reps) for name in COMMANDS}
        bare = [a + b for a, b in zip(bare, _bare(reps, tmp, roots), strict=True)]
    results = []
    for i, _root in enumerate(roots):
        base, base_cpu = _best(bare[i])
        res = dict(bare_import_s=base, bare_import_cpu_s=base_cpu, bare_import_runs_s=[x[0] for x in bare[i]],
                   commands={name: c[i] for name, c in cmds.items()})  # fmt: skip
        for c in res["commands"].values():
            c["cold_over_import"] = c["cold_s"] / base
            c["warm_over_import"] = c["warm_s"] / base
            c["cold_cpu_over_import"] = c["cold_cpu_s"] / base_cpu
            c["warm_cpu_over_import"] = c["warm_cpu_s"] / base_cpu
        results.append(res)
    out = results[0] | dict(load_avg=os.getloadavg())
    if baselines:
        out["baselines"] = {r: res for r, res in zip(roots[1:], results[1:], strict=True)}
    return out


def markdown(res: dict, label: str = "") -> str:
    """A Markdown table of :func:`measure`'s result (wall seconds, CPU seconds in brackets)."""
    tag = f" {label}" if label else ""
    rows = [
        "| command | cold s (CPU s) | cold median s | × bare import (CPU) | warm s (CPU s)"
        " | × bare import (CPU) |",
        "|---|---:|---:|---:|---:|---:|",
        f'| `python -c "import jaxwheel"` (bare import){tag} | {res["bare_import_s"]:.2f}'
        f" ({res['bare_import_cpu_s']:.2f}) | — | ×1 | — | — |",
    ]
    for c in res["commands"].values():
        rows.append(
            f"| `{c['command']}`{tag} | {c['cold_s']:.2f} ({c['cold_cpu_s']:.2f})"
            f" | {c.get('cold_median_s', c['cold_s']):.2f}"
            f" | ×{c['cold_over_import']:.1f} (×{c['cold_cpu_over_import']:.1f})"
            f" | {c['warm_s']:.2f} ({c['warm_cpu_s']:.2f})"
            f" | ×{c['warm_over_import']:.1f} (×{c['warm_cpu_over_import']:.1f}) |"
        )
    return "\n".join(rows)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m benchmarks.cli_startup", description=__doc__.split("\n\n")[0]
    )
    ap.add_argument("--reps", type=int, default=2, help="bare-import runs before and after; warm runs")
    ap.add_argument("--cold-reps", type=int, default=1, help="cold runs, each with an empty cache")
    ap.add_argument("--json", metavar="PATH")
    ap.add_argument("--baseline", metavar="DIR", action="append", default=[],
                    help="another checkout to measure in the same run (interleaved)")  # fmt: skip
    args = ap.parse_args(argv)
    load0 = os.getloadavg()
    res = measure(args.reps, args.baseline, args.cold_reps) | dict(load_avg_start=load0)
    print(f"load average {load0[0]:.1f} → {res['load_avg'][0]:.1f}")
    print(markdown(res))
    for root, base in res.get("baselines", {}).items():
        print(f"\nbaseline {root}:")
        print(markdown(base, "(baseline)"))
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(res, fh, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
