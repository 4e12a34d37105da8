"""The ``jaxwheel`` command line: one package that owns every sub-command.

Each sub-command is a module of this package with ``register(subparsers)`` (it adds its
parser and sets ``func``, called with the parsed arguments and returning an exit code)
and is listed in :data:`COMMAND_MODULES` (``COMMANDS``: the modules themselves):

- ``paper`` (:mod:`.paper`): the seed paper's Table 2 study;
- ``optimize-pressure`` (:mod:`.optimize_pressure`): the wheel pressure of best η;
- ``fit`` (:mod:`.fit`): soil parameters from single-wheel test data (2-D or 3-D model);
- ``predict`` (:mod:`.predict`): a fitted model on data rows.

Options several sub-commands share live in :mod:`._common`. A bad argument or input file
ends with a one-line message on stderr and exit status 2, never a traceback. The CLI
(not the library) switches JAX to float64. ``python -m jaxwheel.cli`` runs it too.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from ._common import UsageError as UsageError

#: Sub-command name → its module in this package, in the order ``--help`` lists them.
#: A module is imported when its sub-command is registered: a run registers only its
#: own (``paper`` then imports neither ``jaxwheel.optimize`` nor optax).
COMMAND_MODULES = {
    "paper": "paper",
    "optimize-pressure": "optimize_pressure",
    "fit": "fit",
    "predict": "predict",
}


def _module(command: str):
    return importlib.import_module(f".{COMMAND_MODULES[command]}", __name__)


def __getattr__(name: str):
    # COMMANDS, the sub-command modules in --help order, imported on first use.
    if name == "COMMANDS":
        return tuple(_module(c) for c in COMMAND_MODULES)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The parser of ``jaxwheel`` with every sub-command registered (``only``: just that
    one, for a run of it: the others' modules are not imported)."""
    parser = argparse.ArgumentParser(
        prog="jaxwheel",
        description="Differentiable terramechanics of flexible and rigid rover wheels "
        "(SI units: m, N, Pa, N·m; angles in degrees on the command line).",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for command in COMMAND_MODULES if only is None else (only,):
        _module(command).register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run ``jaxwheel argv``; returns the exit status (0 success, 1 no result, 2 bad input).

    Returns once the programs compiled for the command are written to the CLI's store
    (they are written on threads of their own while the command goes on)."""
    from jaxwheel.cli._runtime.cache import enable_compilation_cache
    from jaxwheel.cli._runtime.program_store import wait_for_stores

    enable_compilation_cache()  # before any compilation (off with JAXWHEEL_NO_CACHE=1)
    import jax

    jax.config.update("jax_enable_x64", True)
    argv = sys.argv[1:] if argv is None else list(argv)
    # A run of a sub-command parses with that one registered; anything else (--help, no
    # command, a wrong name) with all of them, so the usage lists every choice.
    parser = build_parser(argv[0] if argv and argv[0] in COMMAND_MODULES else None)
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except (ValueError, FileNotFoundError, IsADirectoryError, PermissionError) as err:
        print(f"jaxwheel {args.command}: error: {err}", file=sys.stderr)
        return 2
    finally:
        wait_for_stores()


def console_main() -> None:
    """The ``jaxwheel`` command (and ``python -m jaxwheel.cli``): :func:`main`, then an
    immediate exit with its status.

    After the answer is written, JAX's exit handler (``jax._src.api.clean_up``: clearing
    the backends and the caches) takes 0.5–0.7 s once a backend has started (measured on
    a one-op program; 0.3–0.4 s after a bare ``import jax``): a fifth of a warm
    ``optimize-pressure``. So the command waits for JAX's pending effects
    (``jax.effects_barrier``, what JAX's other exit handler does), flushes its streams
    and leaves with ``os._exit``. Everything the command writes is written and closed by
    then: its files are written whole, and the compilation caches when a program is
    compiled. ``main`` itself, which tests and scripts call, returns as usual; an
    exception out of ``main`` exits the usual way too.
    """
    import os

    code = main()
    if "jax" in sys.modules:
        sys.modules["jax"].effects_barrier()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):  # a closed pipe (e.g. `| head`) or stream
            pass
    os._exit(code)
