"""CLI start-up: wall time of each command cold and warm against a bare ``import jaxwheel``.

    python -m benchmarks.cli_startup [--reps 2] [--json PATH]

Every figure is a fresh ``python`` process started from the current directory (run it
from the checkout's root, so that its ``jaxwheel`` is the one measured), timed by wall
clock from spawn to exit:

* **bare import**: ``python -c "import jaxwheel"``, best of ``reps`` runs taken before
  and after the commands (the denominator of every ratio);
* **cold**: the command with ``JAXWHEEL_NO_CACHE`` unset and ``XDG_CACHE_HOME`` pointed at
  a new, empty temporary directory, so the persistent compilation cache starts empty;
* **warm**: the same command again (``reps`` times, best kept) with the same cache dir.

The commands are issue 11's: ``optimize-pressure --preset paper --slip 0.2 --torque tread
--bounds 1000 30000`` and ``paper --out <tmp>``, run as ``python -m jaxwheel.cli ...``.
"""

from __future__ import annotations

import argparse
import json
import os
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


def _env(cache_home: str | None) -> dict:
    env = dict(os.environ)
    env.pop("JAXWHEEL_NO_CACHE", None)
    env["PYTHONPATH"] = os.pathsep.join([os.getcwd(), env.get("PYTHONPATH", "")])
    if cache_home is not None:
        env["XDG_CACHE_HOME"] = cache_home
    return env


def wall(argv: list[str], env: dict) -> float:
    """Seconds from spawn to exit of one process; raises if it fails."""
    t0 = time.perf_counter()
    proc = subprocess.run(argv, env=env, capture_output=True, text=True)
    dt = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(argv)} failed ({proc.returncode}):\n{proc.stderr[-2000:]}")
    return dt


def _cli(name: str, out_dir: str) -> list[str]:
    return [sys.executable, "-m", "jaxwheel.cli", *(a.format(out=out_dir) for a in COMMANDS[name])]


def _command(name: str, reps: int, tmp: str) -> dict:
    cache = tempfile.mkdtemp(prefix=f"cache-{name}-", dir=tmp)
    env = _env(cache)
    cold = wall(_cli(name, tempfile.mkdtemp(dir=tmp)), env)
    warm = [wall(_cli(name, tempfile.mkdtemp(dir=tmp)), env) for _ in range(reps)]
    cache_files = sum(len(files) for _, _, files in os.walk(cache))
    return dict(command=" ".join(["python -m jaxwheel.cli", *COMMANDS[name]]), cold_s=cold,
                warm_s=min(warm), warm_runs_s=warm, cache_files=cache_files)  # fmt: skip


def measure(reps: int = 2) -> dict:
    """Bare import and every command cold and warm; ratios against the best bare import."""
    with tempfile.TemporaryDirectory(prefix="jaxwheel-cli-") as tmp:
        env = _env(tempfile.mkdtemp(prefix="cache-bare-", dir=tmp))
        bare = [wall(BARE_IMPORT, env) for _ in range(reps)]
        cmds = {name: _command(name, reps, tmp) for name in COMMANDS}
        bare += [wall(BARE_IMPORT, env) for _ in range(reps)]
    base = min(bare)
    for c in cmds.values():
        c["cold_over_import"] = c["cold_s"] / base
        c["warm_over_import"] = c["warm_s"] / base
    return dict(bare_import_s=base, bare_import_runs_s=bare, commands=cmds, load_avg=os.getloadavg())


def markdown(res: dict) -> str:
    """A Markdown table of :func:`measure`'s result."""
    rows = [
        "| command | cold s | × bare import | warm s | × bare import |",
        "|---|---:|---:|---:|---:|",
        f'| `python -c "import jaxwheel"` (bare import) | {res["bare_import_s"]:.2f} | ×1 | — | — |',
    ]
    for c in res["commands"].values():
        rows.append(
            f"| `{c['command']}` | {c['cold_s']:.2f} | ×{c['cold_over_import']:.1f}"
            f" | {c['warm_s']:.2f} | ×{c['warm_over_import']:.1f} |"
        )
    return "\n".join(rows)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m benchmarks.cli_startup", description=__doc__.split("\n\n")[0]
    )
    ap.add_argument("--reps", type=int, default=2, help="bare-import runs before and after; warm runs")
    ap.add_argument("--json", metavar="PATH")
    args = ap.parse_args(argv)
    load0 = os.getloadavg()
    res = measure(args.reps) | dict(load_avg_start=load0)
    print(f"load average {load0[0]:.1f} → {res['load_avg'][0]:.1f}")
    print(markdown(res))
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(res, fh, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
