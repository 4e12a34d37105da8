"""The ``jaxwheel`` command line: one package that owns every sub-command.

Each sub-command is a module of this package with ``register(subparsers)`` (it adds its
parser and sets ``func``, called with the parsed arguments and returning an exit code),
imported by its own function in :data:`COMMAND_LOADERS` (``COMMANDS``: the modules
themselves):

- ``paper`` (:mod:`.paper`): the seed paper's Table 2 study;
- ``sweep`` (:mod:`.sweep`): drawbar pull, torque, η, sinkage and validity over slip;
- ``optimize-pressure`` (:mod:`.optimize_pressure`): the wheel pressure of best η;
- ``design`` (:mod:`.design`): the joint search over P_w, D, b and h;
- ``fit`` (:mod:`.fit`): soil parameters from single-wheel test data (2-D or 3-D model);
- ``predict`` (:mod:`.predict`): a fitted model on data rows.

The case options the wheel-evaluating commands share (wheel, soil, load or rover,
readings) and their records live in :mod:`._case` and :mod:`._load`; other shared
options in :mod:`._common`. A bad argument or input file ends with a one-line message on
stderr and exit status 2, never a traceback. The CLI (not the library) switches JAX to
float64. ``python -m jaxwheel.cli`` runs it too.
"""

from __future__ import annotations

import argparse
import sys

from ._common import UsageError as UsageError


def _paper():
    from . import paper

    return paper


def _sweep():
    from . import sweep

    return sweep


def _optimize_pressure():
    from . import optimize_pressure

    return optimize_pressure


def _design():
    from . import design

    return design


def _fit():
    from . import fit

    return fit


def _predict():
    from . import predict

    return predict


#: Sub-command name → the function that imports its module, in the order ``--help``
#: lists them. A module is imported when its sub-command is registered: a run registers
#: only its own (``paper`` then imports neither ``jaxwheel.optimize`` nor optax).
COMMAND_LOADERS = {
    "paper": _paper,
    "sweep": _sweep,
    "optimize-pressure": _optimize_pressure,
    "design": _design,
    "fit": _fit,
    "predict": _predict,
}


def __getattr__(name: str):
    # COMMANDS, the sub-command modules in --help order, imported on first use.
    if name == "COMMANDS":
        return tuple(load() for load in COMMAND_LOADERS.values())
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
    for command in COMMAND_LOADERS if only is None else (only,):
        COMMAND_LOADERS[command]().register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run ``jaxwheel argv``; returns the exit status (0 success, 1 no result, 2 bad input)."""
    from jaxwheel.cli._runtime.cache import enable_compilation_cache

    enable_compilation_cache()  # before any compilation (off with JAXWHEEL_NO_CACHE=1)
    import jax

    jax.config.update("jax_enable_x64", True)
    # MLIR locations with the source line of each operation only, not its whole Python
    # traceback: the tracebacks are a tenth to a sixth of a stored program's bytes, and
    # loading a program is most of a warm run (docs/development.md, "One traced copy of
    # the model per solver stage").
    jax.config.update("jax_include_full_tracebacks_in_locations", False)
    argv = sys.argv[1:] if argv is None else list(argv)
    # A run of a sub-command parses with that one registered; anything else (--help, no
    # command, a wrong name) with all of them, so the usage lists every choice.
    parser = build_parser(argv[0] if argv and argv[0] in COMMAND_LOADERS else None)
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except (ValueError, FileNotFoundError, IsADirectoryError, PermissionError) as err:
        print(f"jaxwheel {args.command}: error: {err}", file=sys.stderr)
        return 2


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
