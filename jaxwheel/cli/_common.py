"""Option helpers shared by the sub-commands, and the CLI's one error type.

Each option that several sub-commands take (``--gravity``, ``--torque``,
``--braking-model``) is defined once here, so its name, choices, default and help read
the same everywhere.
"""

from __future__ import annotations

import argparse

import jaxwheel as jw


class UsageError(ValueError):
    """A user error the CLI reports in one line (exit status 2)."""


def add_gravity(parser: argparse.ArgumentParser, load: str = "") -> None:
    """``--gravity G``: a named body or a value in m/s² (``load``: how W follows from g)."""
    bodies = ", ".join(f"{k} ({v} m/s²)" for k, v in jw.GRAVITY.items())
    parser.add_argument(
        "--gravity",
        default="earth",
        metavar="G",
        help=f"gravity: {bodies} or a value in m/s²{'; ' + load if load else ''} (default: earth)",
    )


def add_torque(parser: argparse.ArgumentParser, default: str | None = "paper") -> None:
    """``--torque paper|tread``: the reading of eq 19 (``default`` None: from --readings)."""
    parser.add_argument(
        "--torque",
        choices=jw.TORQUE_OPTIONS,
        default=default,
        help="eq 19 reading: 'paper' = as printed (flat-section shear lever r − δ_t; can give η > 1), "
        f"'tread' = lever r, consistent with eq 12 (default: {default or 'from --readings'})",
    )


def add_braking_model(
    parser: argparse.ArgumentParser, default: str | None = "paper", default_text: str = "paper"
) -> None:
    """``--braking-model paper|kinematic``: the reading of eq 11 for s < 0 (``default``
    None: the sub-command picks one, as ``default_text`` says)."""
    parser.add_argument(
        "--braking-model",
        choices=jw.BRAKING_OPTIONS,
        default=default,
        help="eq 11 for s < 0: 'paper' = factor (1 − s) as printed; 'kinematic' = braked-wheel form, "
        f"s = −1 is a locked wheel (default: {default_text})",
    )
