"""The ``jaxwheel`` command line: one package that owns every sub-command.

Each sub-command is a module of this package with ``register(subparsers)`` (it adds its
parser and sets ``func``, called with the parsed arguments and returning an exit code)
and is listed in :data:`COMMANDS`:

- ``paper`` (:mod:`.paper`): the seed paper's Table 2 study;
- ``optimize-pressure`` (:mod:`.optimize_pressure`): the wheel pressure of best η;
- ``fit`` (:mod:`.fit`): soil parameters from single-wheel test data.

Options several sub-commands share live in :mod:`._common`. A bad argument or input file
ends with a one-line message on stderr and exit status 2, never a traceback. The CLI
(not the library) switches JAX to float64. ``python -m jaxwheel.cli`` runs it too.
"""

from __future__ import annotations

import argparse
import sys

from . import fit, optimize_pressure, paper
from ._common import UsageError as UsageError

#: The sub-command modules, in the order ``--help`` lists them.
COMMANDS = (paper, optimize_pressure, fit)


def build_parser() -> argparse.ArgumentParser:
    """The parser of ``jaxwheel`` with every module of :data:`COMMANDS` registered."""
    parser = argparse.ArgumentParser(
        prog="jaxwheel",
        description="Differentiable terramechanics of flexible and rigid rover wheels "
        "(SI units: m, N, Pa, N·m; angles in degrees on the command line).",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for module in COMMANDS:
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run ``jaxwheel argv``; returns the exit status (0 success, 1 no result, 2 bad input)."""
    from jaxwheel._cache import enable_compilation_cache

    enable_compilation_cache()  # before any compilation (off with JAXWHEEL_NO_CACHE=1)
    import jax

    jax.config.update("jax_enable_x64", True)
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except (ValueError, FileNotFoundError, IsADirectoryError, PermissionError) as err:
        print(f"jaxwheel {args.command}: error: {err}", file=sys.stderr)
        return 2
