"""Panel titles placed by hand against placed by matplotlib: the paper figures' CPU time.

    python -m benchmarks.figure_titles [--rounds 16]

In one process, after the study is computed and a first round of figures has warmed
matplotlib up, the six paper figures are drawn ``rounds`` times with each kind of title,
alternating which goes first: ``placed`` (:func:`jaxwheel.apps.paper.plots._panel_title`,
``y=1.0``) and ``auto`` (``set_title`` without ``y``, so matplotlib positions the title at
every draw, measuring the y tick labels first). Prints the median and least CPU seconds
of the six each way; CPU time, not wall time, because this machine is shared.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from benchmarks._harness import block  # noqa: F401 - float64 on, as the CLI runs


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=16)
    args = ap.parse_args(argv)

    from jaxwheel.apps.paper import plots
    from jaxwheel.apps.paper.study import run_study

    study = run_study()
    out = Path(tempfile.mkdtemp())
    placed = plots._panel_title

    def auto(ax, text):
        ax.set_title(text, fontsize=9)

    figures = tuple(plots.MAKERS.values())
    plots.make_figures(study, out)  # warm-up
    cpu: dict[str, list[float]] = {"auto": [], "placed": []}
    try:
        for i in range(args.rounds):
            order = (("placed", placed), ("auto", auto))
            for name, title in order if i % 2 == 0 else order[::-1]:
                plots._panel_title = title
                c0 = time.process_time()
                for figure in figures:
                    figure(study, out / "figure.png")
                cpu[name].append(time.process_time() - c0)
    finally:
        plots._panel_title = placed
    for name, times in cpu.items():
        median, least = statistics.median(times), min(times)
        print(f"{name:7s} the six figures, CPU s: median {median:.3f}, least {least:.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
