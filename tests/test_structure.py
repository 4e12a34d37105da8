"""The source's structure, read from the code itself (no import runs here).

* no import cycle among the modules of ``jaxwheel`` and ``jaxwheel.optimize``, counting
  imports inside functions too (a deferred import is still a dependency);
* no discovery by ``importlib``: every module is named where it is used;
* process state stays in the command line: no module outside ``jaxwheel/cli/`` starts a
  thread, forks a process or keeps a context variable;
* functions within 80 lines and modules within 500 (one concept per module);
* every module is named in its code map: ``jaxwheel/``'s in docs/model.md, ``optimize/``'s
  in docs/development.md (package ``__init__`` files aside), and every field of
  ``ModelOptions`` is a row of docs/model.md's options table, with its default.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _module_name(path: Path) -> tuple[str, bool]:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[0] == "optimize":
        parts = ["jaxwheel", "optimize", *parts[1:]]
    is_package = parts[-1] == "__init__"
    return ".".join(parts[:-1] if is_package else parts), is_package


SOURCES = {
    _module_name(p)[0]: (p, _module_name(p)[1], ast.parse(p.read_text()))
    for folder in ("jaxwheel", "optimize")
    for p in sorted((ROOT / folder).rglob("*.py"))
    if "optimize" not in p.relative_to(ROOT).parts[1:2]  # a checkout's jaxwheel/optimize link
}


def _imports(name: str) -> set[str]:
    """The package's modules that module ``name`` imports, anywhere in its body."""
    _, is_package, tree = SOURCES[name]
    here = name if is_package else name.rsplit(".", 1)[0]
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = here.split(".")[: len(here.split(".")) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            out |= {t for t in (target, *(f"{target}.{a.name}" for a in node.names)) if t in SOURCES}
        elif isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name in SOURCES}
    return out - {name}


def test_no_import_cycle():
    graph = {name: _imports(name) for name in SOURCES}
    # An __init__ re-exporting its own submodules is the package, not a cycle through it.
    for name, (_, is_package, _) in SOURCES.items():
        if is_package:
            graph[name] = {m for m in graph[name] if not m.startswith(name + ".")}
    state: dict[str, int] = {}
    cycles = []

    def visit(node, stack):
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                cycles.append(stack[stack.index(nxt) :] + [nxt])
            elif nxt not in state:
                visit(nxt, stack)
        stack.pop()
        state[node] = 2

    for name in sorted(graph):
        if name not in state:
            visit(name, [])
    assert cycles == []


def _calls(tree: ast.AST, module: str, attrs: tuple[str, ...]) -> list[int]:
    """Lines that use ``module.attr`` or import ``attr`` from ``module``."""
    lines = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id == module:
            if node.attr in attrs:
                lines.append(node.lineno)
        elif isinstance(node, ast.ImportFrom) and node.module == module:
            if any(a.name in attrs for a in node.names):
                lines.append(node.lineno)
    return lines


def test_no_importlib_discovery():
    users = [
        f"{p.relative_to(ROOT)}:{n.lineno}"
        for p, _, tree in SOURCES.values()
        for n in ast.walk(tree)
        if isinstance(n, ast.Import | ast.ImportFrom)
        and any((getattr(n, "module", None) or a.name).startswith("importlib") for a in n.names)
    ]
    assert users == []


#: What only the process owner may do: start a thread, fork, keep trace-time global state.
PROCESS_STATE = (("threading", ("Thread",)), ("os", ("fork",)), ("contextvars", ("ContextVar",)))


def test_process_state_only_in_the_command_line():
    found = []
    for name, (path, _, tree) in SOURCES.items():
        if name == "jaxwheel.cli" or name.startswith("jaxwheel.cli."):
            continue
        for module, attrs in PROCESS_STATE:
            found += [f"{path.relative_to(ROOT)}:{line}" for line in _calls(tree, module, attrs)]
    assert found == []


def test_functions_fit_on_a_screen_and_modules_hold_one_concept():
    long = [
        f"{path.relative_to(ROOT)}:{n.name} ({n.end_lineno - n.lineno + 1} lines)"
        for path, _, tree in SOURCES.values()
        for n in ast.walk(tree)
        if isinstance(n, ast.FunctionDef | ast.AsyncFunctionDef) and n.end_lineno - n.lineno + 1 > 80
    ]
    assert long == []
    big = [str(p.relative_to(ROOT)) for p, _, _ in SOURCES.values() if len(p.read_text().splitlines()) > 500]
    assert big == []


def test_every_module_is_in_its_code_map():
    maps = {"jaxwheel": ROOT / "docs" / "model.md", "optimize": ROOT / "docs" / "development.md"}
    missing = [
        str(path.relative_to(ROOT))
        for path, _, _ in SOURCES.values()
        if path.name != "__init__.py"
        and f"{path.name}`" not in maps[path.relative_to(ROOT).parts[0]].read_text()
    ]
    assert missing == []


def test_the_options_table_lists_every_option_with_its_default():
    import dataclasses
    import re

    from jaxwheel import ModelOptions

    text = (ROOT / "docs" / "model.md").read_text()
    table = text[text.index("## Options") : text.index("## Solvers")]
    rows = dict(re.findall(r"^\| `(\w+)` \| [^|]+ \| `?([^|`]+)`? \|", table, re.M))
    shown = {
        f.name: (f'"{f.default}"' if isinstance(f.default, str) else str(f.default))
        for f in dataclasses.fields(ModelOptions)
    }
    assert rows == shown
