"""The README and the guides in docs/ show what the software does.

Every ```python block of README.md and docs/*.md runs; the blocks of one page run in
order in one namespace, from the repository root. A block that prints must be followed by
a ```text block with its output (docs/development.md, "Examples in the documents"): the
words are compared exactly, each number to a relative tolerance of ``RTOL``. The shown
outputs are regression guards on the documents (they were produced by running the
blocks), not independent references; the references are in the other test modules.
"""

from __future__ import annotations

import contextlib
import io
import math
import os
import pathlib
import re

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
PAGES = [README, *sorted((ROOT / "docs").glob("*.md"))]
#: Relative tolerance of a number shown in a page's output (they are printed rounded).
RTOL = 1e-3
_FENCE = re.compile(r"^```(\w*)[^\n]*\n(.*?)^```[ \t]*$", re.M | re.S)
_NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")
_DIARY = re.compile(r"sessions? [0-9]+|the brief|issue #?[0-9]+|tried, not adopted", re.I)


def _examples(page: pathlib.Path) -> list[tuple[str, str | None, int]]:
    """(code, expected output or None, line) of each python block of ``page``."""
    text = page.read_text()
    blocks = list(_FENCE.finditer(text))
    out = []
    for i, m in enumerate(blocks):
        if m.group(1) != "python":
            continue
        expected = None
        nxt = blocks[i + 1] if i + 1 < len(blocks) else None
        if nxt is not None and nxt.group(1) == "text" and not text[m.end() : nxt.start()].strip():
            expected = nxt.group(2)
        out.append((m.group(2), expected, text.count("\n", 0, m.start()) + 1))
    return out


def _rel(page: pathlib.Path) -> str:
    return str(page.relative_to(ROOT))


def _same(shown: str, got: str) -> str | None:
    """None when ``got`` is ``shown`` (words exact, numbers to RTOL), else why not."""
    a, b = shown.strip().splitlines(), got.strip().splitlines()
    if len(a) != len(b):
        return f"{len(b)} lines printed, {len(a)} shown"
    for la, lb in zip(a, b, strict=True):
        if _NUMBER.sub("#", la).split() != _NUMBER.sub("#", lb).split():
            return f"printed {lb!r}, shown {la!r}"
        for xa, xb in zip(_NUMBER.findall(la), _NUMBER.findall(lb), strict=True):
            fa, fb = float(xa), float(xb)
            if not math.isclose(fa, fb, rel_tol=RTOL, abs_tol=0.0):
                return f"printed {lb!r}, shown {la!r}: {xb} is not {xa} to {RTOL:g}"
    return None


_RUN = [p for p in PAGES if _examples(p)]


@pytest.mark.parametrize("page", _RUN, ids=_rel)
def test_page_examples_run_and_print_what_they_show(page, monkeypatch):
    monkeypatch.chdir(ROOT)  # pages name data files relative to the repository root
    namespace: dict = {"__name__": "__docs__"}
    for code, expected, line in _examples(page):
        where = f"{_rel(page)}, block at line {line}"
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            exec(compile(code, where, "exec"), namespace)
        printed = buf.getvalue()
        if expected is None:
            assert not printed.strip(), f"{where} prints but shows no ```text output"
            continue
        why = _same(expected, printed)
        assert why is None, f"{where}: {why}"


def test_compare_tolerates_rounding_only():
    """The comparison can fail: a changed word or a number off by more than RTOL."""
    assert _same("eta = 0.6743, active: ()", "eta = 0.67431, active: ()") is None
    assert _same("eta = 0.6743", "eta = 0.6843") is not None
    assert _same("valid: True", "valid: False") is not None
    assert _same("a\nb", "a") is not None


def test_readme_quick_example_and_setup_commands():
    text = README.read_text()
    assert len(text.splitlines()) <= 200
    assert "pip install -e . && jaxwheel paper" in text
    assert 'pip install -e ".[test]" && pytest' in text
    code, expected, _ = _examples(README)[0]
    assert 10 <= len(code.strip().splitlines()) <= 25
    assert expected and "delta_t =" in expected and "valid: True" in expected


@pytest.mark.parametrize("page", PAGES, ids=_rel)
def test_page_describes_the_software_not_its_history(page):
    hits = [m.group(0) for m in _DIARY.finditer(page.read_text())]
    assert not hits, f"{_rel(page)}: {hits}"


def test_sources_describe_the_software_not_its_history():
    """Docstrings and comments of the library, the benchmarks and the tests hold no
    work-diary words either (this file's pattern itself aside)."""
    here = pathlib.Path(__file__).resolve()
    hits = []
    for folder in ("jaxwheel", "optimize", "benchmarks", "tests"):
        for path in sorted((ROOT / folder).rglob("*.py")):
            if path.resolve() == here:
                continue
            for i, line in enumerate(path.read_text().splitlines(), 1):
                hits += [f"{_rel(path)}:{i}: {m.group(0)}" for m in _DIARY.finditer(line)]
    assert not hits, hits


def _heading_anchors(page: pathlib.Path) -> set[str]:
    """The anchors GitHub gives the headings of ``page``: lower case, punctuation other
    than hyphens dropped, spaces as hyphens, a repeated heading suffixed -1, -2, …"""
    anchors, seen, fenced = set(), {}, False
    for line in page.read_text().splitlines():
        if line.startswith("```"):
            fenced = not fenced
        heading = None if fenced else re.match(r"#{1,6}\s+(.*?)\s*#*\s*$", line)
        if heading:
            slug = re.sub(r"[^\w\- ]", "", heading.group(1).strip().lower()).replace(" ", "-")
            anchors.add(f"{slug}-{seen[slug]}" if slug in seen else slug)
            seen[slug] = seen.get(slug, 0) + 1
    return anchors


@pytest.mark.parametrize("page", PAGES, ids=_rel)
def test_relative_links_resolve(page):
    """Every relative link names a file that exists and, where it names a heading, a
    heading of that page."""
    text = page.read_text()
    for target, anchor in re.findall(r"\]\(([^)#\s]*)(?:#([^)\s]*))?\)", text):
        if "://" in target or (not target and not anchor):
            continue
        dest = page.parent / target if target else page
        assert os.path.exists(dest), f"{_rel(page)} links to missing {target}"
        if anchor and dest.suffix == ".md":
            assert anchor in _heading_anchors(dest), (
                f"{_rel(page)} links to missing heading {target}#{anchor}"
            )
