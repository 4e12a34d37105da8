"""benchmarks/RESULTS.md and the README's performance table are generated from
benchmarks/results.json (``python -m benchmarks.report``): neither is edited by hand,
and neither drifts from the recorded run."""

from __future__ import annotations

import json
from pathlib import Path

from benchmarks import report

ROOT = Path(__file__).resolve().parents[1]


def _result() -> dict:
    return json.loads((ROOT / "benchmarks" / "results.json").read_text())


def test_results_md_is_the_report_of_results_json():
    assert (ROOT / "benchmarks" / "RESULTS.md").read_text() == report.render(_result())


def test_readme_performance_table_is_the_reports_summary():
    readme = (ROOT / "README.md").read_text()
    assert report.with_readme_block(readme, _result()) == readme
    res = _result()
    for key in ("commit", "date", "machine", "load_before", "versions"):
        assert res[key], key  # the conditions a ratio needs
