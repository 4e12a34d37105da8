"""docs/design.md runs as shown: each ``$ jaxwheel ...`` command of its console blocks,
in order, in one folder (with the repository's data/), its printed output compared with
the text block after it (words exactly, numbers to 1e-3 relative or 1e-6 absolute: a
gradient at an interior optimum is zero up to cancellation, ~1e-9, and moves with the
compiler's roundings; the wall-clock ``time`` line is not compared). A regression guard on
the page, not a reference.
"""

from __future__ import annotations

import contextlib
import io
import math
import re
import shlex
from pathlib import Path

from jaxwheel import cli

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "design.md"
_FENCE = re.compile(r"^```(\w*)[^\n]*\n(.*?)^```[ \t]*$", re.M | re.S)
_NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")
RTOL = 1e-3


def _commands() -> list[tuple[list[str], str]]:
    blocks = list(_FENCE.finditer(PAGE.read_text()))
    out = []
    for i, m in enumerate(blocks):
        if m.group(1) != "console":
            continue
        text = m.group(2).replace("\\\n", " ")
        for line in text.splitlines():
            if line.startswith("$ jaxwheel "):
                out.append((shlex.split(line[2:])[1:], blocks[i + 1].group(2)))
    return out


def _same(shown: str, got: str) -> None:
    keep = [ln for ln in shown.strip().splitlines() if "(with compilation)" not in ln]
    have = [ln for ln in got.strip().splitlines() if "(with compilation)" not in ln]
    assert len(keep) == len(have), (keep, have)
    for a, b in zip(keep, have, strict=True):
        assert _NUMBER.sub("#", a).split() == _NUMBER.sub("#", b).split(), (a, b)
        for x, y in zip(_NUMBER.findall(a), _NUMBER.findall(b), strict=True):
            assert math.isclose(float(x), float(y), rel_tol=RTOL, abs_tol=1e-6), (a, b)


def test_the_design_guide_runs_as_shown(tmp_path, monkeypatch):
    commands = _commands()
    assert [c[0][0] for c in commands] == ["fit", "design", "sweep"]
    (tmp_path / "data").symlink_to(ROOT / "data")
    monkeypatch.chdir(tmp_path)
    for argv, shown in commands:
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(io.StringIO()):
            assert cli.main(argv) == 0, argv
        _same(shown, buf.getvalue())
    assert (tmp_path / "design.png").stat().st_size > 10_000 and (tmp_path / "sweep.png").exists()


def test_the_readme_links_the_guide():
    assert "docs/design.md" in (ROOT / "README.md").read_text()
