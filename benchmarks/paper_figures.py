"""``jaxwheel paper``'s six figures: each one's cost, and the two-process split's balance.

    python -m benchmarks.paper_figures [--reps 3]

In one process, after the study is computed and a first round of figures has warmed
matplotlib up: each figure's wall time, drawn in one process (``reps`` rounds, the best
kept), then ``reps`` runs of the split that ``jaxwheel paper`` uses
(:data:`jaxwheel.apps.paper.plots.SECOND_PROCESS` in a forked child, the others here):
the whole, this process's share and the child's share. A balanced split has the two
shares about equal; the whole is then about half the sum of the figures.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from benchmarks._harness import block  # noqa: F401 - float64 on, as the CLI runs


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=3)
    args = ap.parse_args(argv)

    from jaxwheel.apps.paper import plots
    from jaxwheel.apps.paper.study import run_study
    from jaxwheel.cli._runtime import two_processes as _two_processes

    study = run_study()
    out = Path(tempfile.mkdtemp())
    makers = plots.MAKERS
    plots.make_figures(study, out)  # matplotlib's first-use costs out of the way
    best = {name: float("inf") for name in makers}
    for _ in range(args.reps):
        for name, make in makers.items():
            t0 = time.perf_counter()
            make(study, out / name)
            best[name] = min(best[name], time.perf_counter() - t0)
    print("each figure in one process, best of", args.reps)
    for name, t in best.items():
        side = "child" if name in plots.SECOND_PROCESS else "here"
        print(f"  {name:24s} {t:5.2f} s  ({side})")
    here_sum = sum(t for n, t in best.items() if n not in plots.SECOND_PROCESS)
    there_sum = sum(t for n, t in best.items() if n in plots.SECOND_PROCESS)
    print(f"  sum {here_sum + there_sum:.2f} s: here {here_sum:.2f} s, child {there_sum:.2f} s")

    log = out / "child_seconds.txt"
    here_jobs = [name for name in plots.FIGURES if name not in plots.SECOND_PROCESS]
    for rep in range(args.reps):
        shares = {}

        def run_here(shares=shares):
            t0 = time.perf_counter()
            for name in here_jobs:
                makers[name](study, out / name)
            shares["here"] = time.perf_counter() - t0

        def run_there():
            t0 = time.perf_counter()
            for name in plots.SECOND_PROCESS:
                makers[name](study, out / name)
            log.write_text(repr(time.perf_counter() - t0))

        t0 = time.perf_counter()
        split = _two_processes.run_in_two_processes([run_here], [run_there])
        whole = time.perf_counter() - t0
        child = float(log.read_text()) if split else float("nan")
        print(
            f"split run {rep + 1}: whole {whole:.2f} s, here {shares['here']:.2f} s, "
            f"child {child:.2f} s{'' if split else ' (no fork here: all in one process)'}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
