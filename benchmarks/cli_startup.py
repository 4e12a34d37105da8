"""CLI start-up: wall time of ``jaxwheel paper`` (with and without its figures),
``jaxwheel optimize-pressure`` and ``jaxwheel sweep`` (3 wheels × 21 slips with the
rover figures), cold and warm, against a bare ``import jaxwheel``.

Every figure is a fresh ``python`` process started from the current directory (run from
the checkout's root, so that its ``jaxwheel`` is the one measured), timed from spawn to
exit, with the CPU seconds (user + system) it used beside it:

* **bare import**: ``python -c "import jaxwheel"``, the better of two runs before the
  commands (the denominator of every ratio); the better of two after them is reported
  beside it, to show when the machine's speed moved during the run;
* **cold**: the command with ``XDG_CACHE_HOME`` pointed at a new, empty temporary
  directory (``JAXWHEEL_NO_CACHE`` unset), so that every cache starts empty;
* **warm**: a run that follows an identical run, the same command again on that cache;
  the median of :data:`WARM_RUNS` such runs (one run's wall time on this shared machine
  moves by ±20 %, most of it in loading the stored programs).

The targets are warm ≤ 2.5× and cold ≤ 10× the bare import. ``import_breakdown`` splits
one bare import into NumPy, JAX and jaxwheel's own modules (``python -X importtime``).

    python -m benchmarks.cli_startup [--baseline DIR ...]

``--baseline DIR`` also measures another checkout, each of its runs next to the same run
of this one (so that both see the same machine load); its ratios are against its own
bare import.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time

#: Command name → arguments after ``python -m jaxwheel.cli`` ("{out}": a temp dir).
COMMANDS = {
    "optimize-pressure": [
        "optimize-pressure",
        *("--preset", "paper", "--slip", "0.2", "--torque", "tread", "--bounds", "1000", "30000"),
    ],
    "paper": ["paper", "--out", "{out}"],
    # The same study without its six figures: what matplotlib costs of the run above.
    "paper --no-figures": ["paper", "--out", "{out}", "--no-figures"],
    # 3 wheels x 21 slips (the default slips) with the rover figures of a 20 kg rover on
    # four wheels on a 10° slope (operating point, energy per metre, steepest slope).
    "sweep": [
        "sweep",
        *("--D", "0.2", "--b", "0.1", "--pressure", "3000", "5000", "10000"),
        *("--rover-mass", "20", "--wheels", "4", "--slope", "10"),
    ],
}
BARE_IMPORT = [sys.executable, "-c", "import jaxwheel"]
#: Warm runs per command (each after an identical run); the median is reported.
WARM_RUNS = 3
TARGETS = dict(warm=2.5, cold=10.0)


def _env(cache_home: str, root: str | None = None) -> dict:
    env = dict(os.environ)
    env.pop("JAXWHEEL_NO_CACHE", None)
    env["PYTHONPATH"] = os.pathsep.join([root or os.getcwd(), env.get("PYTHONPATH", "")])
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


def _cli(name: str, out_dir: str) -> list[str]:
    return [sys.executable, "-m", "jaxwheel.cli", *(a.format(out=out_dir) for a in COMMANDS[name])]


def _command(name: str, tmp: str, roots: list[str | None]) -> list[dict]:
    """1 + WARM_RUNS identical runs of one command per checkout on a new empty cache: the
    first is cold, the others warm (their median by wall time is reported)."""
    dirs = [(tempfile.mkdtemp(dir=tmp), tempfile.mkdtemp(dir=tmp)) for _ in roots]
    runs: list[list] = [[] for _ in roots]
    for _ in range(1 + WARM_RUNS):
        for i, (r, (cache, out)) in enumerate(zip(roots, dirs, strict=True)):
            runs[i].append(timed(_cli(name, out), _env(cache, r), r))
    out = []
    for cold, *warm in runs:
        median = sorted(warm)[len(warm) // 2]
        out.append(
            dict(
                name=name,
                command=" ".join(["jaxwheel", *COMMANDS[name]]),
                cold_s=cold[0],
                cold_cpu_s=cold[1],
                warm_s=median[0],
                warm_cpu_s=median[1],
                warm_runs_s=[w[0] for w in warm],
            )
        )
    return out


def _bare(tmp: str, roots: list[str | None]) -> list[tuple[float, float]]:
    """The better of two bare imports of each checkout, (wall, cpu)."""
    runs: list[list] = [[] for _ in roots]
    for _ in range(2):
        for i, r in enumerate(roots):
            runs[i].append(timed(BARE_IMPORT, _env(tempfile.mkdtemp(dir=tmp), r), r))
    return [min(x) for x in runs]


def import_breakdown() -> dict[str, float]:
    """Seconds of one ``import jaxwheel`` (``python -X importtime``): the whole, JAX and
    NumPy (each with what it imports itself), and jaxwheel's own modules (the rest).

    A module's line follows those of the modules it imported, which are indented deeper;
    each module is imported once, so its cumulative time leaves out what was already in."""
    proc = subprocess.run(
        [sys.executable, "-X", "importtime", "-c", "import jaxwheel"],
        capture_output=True,
        text=True,
        check=True,
    )
    rows = []  # (name, indent, cumulative s)
    for line in proc.stderr.splitlines():
        if line.startswith("import time:") and "imported package" not in line:
            _self, cum, name = line[len("import time:") :].split("|")
            rows.append((name.strip(), len(name) - len(name.lstrip()), int(cum) * 1e-6))
    inside: dict[str, set[str]] = {}
    for i, (name, indent, _) in enumerate(rows):
        j, inside[name] = i - 1, set()
        while j >= 0 and rows[j][1] > indent:
            inside[name].add(rows[j][0])
            j -= 1
    cum = {name: c for name, _, c in rows}
    deps = [m for m in ("numpy", "jax") if m in cum]
    outer = [m for m in deps if not any(m in inside[o] for o in deps if o != m)]
    total = cum.get("jaxwheel", 0.0)
    return dict(total_s=total, jax_s=cum.get("jax", 0.0), numpy_s=cum.get("numpy", 0.0),
                jaxwheel_own_s=total - sum(cum[m] for m in outer))  # fmt: skip


def measure(baselines: list[str] | None = None) -> dict:
    """Bare import, then every command cold and warm; ratios against the bare import.

    With ``baselines``, those checkouts are measured too, interleaved with this one;
    each result is under ``baselines[DIR]`` in the same form.
    """
    roots: list[str | None] = [None, *(os.path.abspath(b) for b in baselines or [])]
    with tempfile.TemporaryDirectory(prefix="jaxwheel-cli-") as tmp:
        before = _bare(tmp, roots)
        cmds = {name: _command(name, tmp, roots) for name in COMMANDS}
        after = _bare(tmp, roots)
    # The denominator is the better of two bare imports before the commands (the targets'
    # definition); the better of two after them is kept beside it, so that a report shows
    # when a passing slowdown of this shared machine moved the denominator.
    bare = before
    results = []
    for i, (base, base_cpu) in enumerate(bare):
        commands = [c[i] for c in cmds.values()]
        for c in commands:
            c["cold_over_import"] = c["cold_s"] / base
            c["warm_over_import"] = c["warm_s"] / base
        results.append(dict(bare_import_s=base, bare_import_cpu_s=base_cpu, bare_import_after_s=after[i][0],
                            commands=commands))  # fmt: skip
    out = results[0] | dict(targets=TARGETS, import_breakdown=import_breakdown())
    if baselines:
        out["baselines"] = dict(zip(roots[1:], results[1:], strict=True))
    for c in out["commands"]:
        print(f"  jaxwheel {c['name']}: cold {c['cold_s']:.1f} s (×{c['cold_over_import']:.1f}),"
              f" warm {c['warm_s']:.1f} s (×{c['warm_over_import']:.1f}) against import {bare[0][0]:.2f} s",
              flush=True)  # fmt: skip
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m benchmarks.cli_startup", description=__doc__.split("\n\n")[0]
    )
    ap.add_argument("--json", metavar="PATH")
    ap.add_argument("--baseline", metavar="DIR", action="append", default=[],
                    help="another checkout to measure in the same run (interleaved)")  # fmt: skip
    args = ap.parse_args(argv)
    res = measure(args.baseline)
    for root, base in res.get("baselines", {}).items():
        ratios = (f"{c['command'].split(' --')[0]} ×{c['cold_over_import']:.1f} cold,"
                  f" ×{c['warm_over_import']:.1f} warm" for c in base["commands"])  # fmt: skip
        print(f"baseline {root}: import {base['bare_import_s']:.2f} s; " + "; ".join(ratios))
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(res, fh, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
