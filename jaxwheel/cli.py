"""The ``jaxwheel`` command line.

Each sub-command lives in its own module, which defines ``register(subparsers)``: it adds
its parser and sets ``func`` (called with the parsed arguments; returns an exit code).
A bad argument or input file ends with a one-line message on stderr and exit status 2,
never a traceback. The CLI (not the library) switches JAX to float64.
"""

from __future__ import annotations

import argparse
import importlib
import sys

#: sub-command modules, in the order ``--help`` lists them.
COMMAND_MODULES = (
    "jaxwheel._cli_paper",
    "optimize._cli_pressure",
    "optimize._cli_fit",
)


class UsageError(ValueError):
    """A user error the CLI reports in one line (exit status 2)."""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="jaxwheel",
        description="Differentiable terramechanics of flexible and rigid rover wheels "
        "(SI units: m, N, Pa, N·m; angles in degrees on the command line).",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in COMMAND_MODULES:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as err:
            if err.name != name:
                raise
            continue  # a sub-command not built yet
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    importlib.import_module("jaxwheel._cache").enable_compilation_cache()  # before any compile
    import jax

    jax.config.update("jax_enable_x64", True)
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except (ValueError, FileNotFoundError, IsADirectoryError, PermissionError) as err:
        print(f"jaxwheel {args.command}: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
