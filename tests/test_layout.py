"""The package layout holds: the core stays light and the layers import one way.

``import jaxwheel`` (the physics core) pulls neither matplotlib nor ``jaxwheel.optimize``
nor the applications and the CLI (``jaxwheel.apps``, ``jaxwheel.cli``); ``jaxwheel.optimize``
never imports the CLI or the applications (no cycle); the CLI loads matplotlib only when a
figure is drawn. Each check runs in a fresh interpreter, so modules other tests loaded
do not hide an import.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _loaded_after(statement: str) -> set[str]:
    """The top-level and sub-package module names loaded by ``statement`` in a fresh interpreter."""
    code = f"import sys\n{statement}\nprint('\\n'.join(sorted(sys.modules)))"
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True
    ).stdout
    return set(out.split())


def _hits(modules: set[str], forbidden: tuple[str, ...]) -> list[str]:
    return sorted(m for m in modules if any(m == f or m.startswith(f + ".") for f in forbidden))


@pytest.mark.parametrize(
    ("statement", "forbidden"),
    [
        ("import jaxwheel", ("matplotlib", "jaxwheel.optimize", "jaxwheel.apps", "jaxwheel.cli")),
        ("import jaxwheel.optimize", ("matplotlib", "jaxwheel.apps", "jaxwheel.cli")),
        ("import jaxwheel.cli", ("matplotlib", "jaxwheel.apps.paper.plots")),
        ("import jaxwheel.apps.paper", ("matplotlib", "jaxwheel.optimize", "jaxwheel.cli")),
    ],
)
def test_imports_stay_light(statement, forbidden):
    assert _hits(_loaded_after(statement), forbidden) == []


def test_the_cli_is_the_package_the_entry_point_names():
    import tomllib

    import jaxwheel.cli

    scripts = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]
    # console_main runs main and exits at once (jaxwheel.cli); main is what tests call
    assert scripts["jaxwheel"] == "jaxwheel.cli:console_main"
    assert hasattr(jaxwheel.cli, "__path__") and callable(jaxwheel.cli.main)
    assert callable(jaxwheel.cli.console_main)


def test_optimize_installs_under_the_jaxwheel_name_only():
    """The optimize/ folder is the package ``jaxwheel.optimize``; imported by its folder
    name (from a checkout's root) it refuses, so no second copy of its classes exists."""
    import tomllib

    cfg = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    assert cfg["package-dir"] == {"jaxwheel.optimize": "optimize"}
    assert "optimize" not in cfg["packages"] and "benchmarks" not in cfg["packages"]
    proc = subprocess.run([sys.executable, "-c", "import optimize"], cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode != 0 and "jaxwheel.optimize" in proc.stderr
