"""CLI behaviour: bad input ends in one error line on stderr and exit status 2, never a
traceback; ``--help`` works for ``jaxwheel`` and every registered sub-command and
explains units.

The sub-commands are those :func:`jaxwheel.cli.build_parser` registers from
:data:`jaxwheel.cli.COMMANDS`, so these tests cover every one of them.
"""

from __future__ import annotations

import argparse
import re
import sys
import types

import pytest

from jaxwheel import cli

#: Unit notation a help text must use somewhere (brackets as in "[m]", or SI words).
UNIT_PATTERN = re.compile(
    r"\[(m|mm|N|kN|Pa|kPa|kg|deg|°|rad|N·m|N m|m/s²|m/s\^2|-)\]|\bSI\b|m/s²|\bkg\b|\bPa\b"
)


def _subcommands() -> dict[str, argparse.ArgumentParser]:
    parser = cli.build_parser()
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


SUBCOMMANDS = _subcommands()


def _main(argv, capsys):
    """Run ``jaxwheel argv``; return (exit status, stdout, stderr)."""
    try:
        code = cli.main(argv)
    except SystemExit as exc:  # argparse: --help (0) and usage errors (2)
        code = exc.code if isinstance(exc.code, int) else 1
    out, err = capsys.readouterr()
    return code, out, err


def _assert_one_error_line(err: str, *fragments: str) -> None:
    assert "Traceback" not in err, err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    errors = [ln for ln in lines if "error:" in ln]
    assert len(errors) == 1, err
    # argparse may print its usage line(s) above the error; nothing else may be there.
    assert all(ln.startswith(("usage:", " ")) for ln in lines if ln not in errors), err
    for fragment in fragments:
        assert fragment in errors[0], (fragment, errors[0])


def test_top_level_help_mentions_units(capsys):
    code, out, err = _main(["--help"], capsys)
    assert code == 0 and err == ""
    assert UNIT_PATTERN.search(out), out
    for name in SUBCOMMANDS:
        assert name in out


def test_missing_command(capsys):
    code, _, err = _main([], capsys)
    assert code == 2
    _assert_one_error_line(err, "required")


def test_unknown_command(capsys):
    code, _, err = _main(["no-such-command"], capsys)
    assert code == 2
    _assert_one_error_line(err, "no-such-command")


def test_registered_commands_are_the_known_modules():
    """Every registered sub-command comes from a module listed in COMMANDS, one each."""
    assert set(SUBCOMMANDS) == {"paper", "sweep", "optimize-pressure", "design", "fit", "predict"}
    modules = {m.__name__ for m in cli.COMMANDS}
    assert len(modules) == len(SUBCOMMANDS)
    for name, sub in SUBCOMMANDS.items():
        func = sub.get_default("func")
        assert callable(func), name
        assert func.__module__ in modules, (name, func.__module__)


@pytest.mark.parametrize("name", sorted(SUBCOMMANDS))
def test_subcommand_help_mentions_units(name, capsys):
    code, out, err = _main([name, "--help"], capsys)
    assert code == 0 and "Traceback" not in err
    assert UNIT_PATTERN.search(out), out


@pytest.mark.parametrize("name", sorted(SUBCOMMANDS))
def test_subcommand_unknown_option(name, capsys):
    code, _, err = _main([name, "--no-such-option", "1"], capsys)
    assert code == 2
    _assert_one_error_line(err)
    # argparse names the unknown option, or first the required arguments it misses.
    assert "--no-such-option" in err or "required" in err, err


def _numeric_options() -> list[tuple[str, str, str]]:
    out = []
    for name, sub in sorted(SUBCOMMANDS.items()):
        for action in sub._actions:
            if action.option_strings and action.type in (float, int):
                out.append((name, action.option_strings[-1], action.type.__name__))
    return out


@pytest.mark.parametrize(("name", "option", "kind"), _numeric_options())
def test_subcommand_non_numeric_value(name, option, kind, capsys):
    """A word where a number is expected: argparse's one-line usage error, status 2."""
    sub = SUBCOMMANDS[name]
    action = next(a for a in sub._actions if option in a.option_strings)
    nargs = action.nargs if isinstance(action.nargs, int) else 1
    code, _, err = _main([name, option, *(["twelve"] * nargs)], capsys)
    assert code == 2
    _assert_one_error_line(err, option, "twelve")


# --- the dispatcher: errors raised by a command's run() --------------------------------


def _add_command(monkeypatch, command: str, module: types.ModuleType) -> None:
    """Register ``module`` as the sub-command ``command`` the way the CLI finds its own:
    a loader in ``cli.COMMAND_LOADERS`` that returns the module."""
    monkeypatch.setitem(cli.COMMAND_LOADERS, command, lambda: module)


def _fake_module(exc: Exception) -> types.ModuleType:
    module = types.ModuleType("robust_fake_cli")

    def run(args):
        raise exc

    def register(subparsers):
        p = subparsers.add_parser("fake", help="a command that fails (units: m)")
        p.set_defaults(func=run)

    module.register = register
    return module


@pytest.mark.parametrize(
    "exc",
    [
        ValueError("Wheel.D = -0.2 m is outside the valid range (0, inf) m (finite values only)"),
        FileNotFoundError(2, "No such file or directory", "missing.csv"),
        IsADirectoryError(21, "Is a directory", "/tmp"),
    ],
    ids=["ValueError", "FileNotFoundError", "IsADirectoryError"],
)
def test_run_errors_become_one_line_and_status_2(exc, capsys, monkeypatch):
    _add_command(monkeypatch, "fake", _fake_module(exc))
    code, out, err = _main(["fake"], capsys)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith("jaxwheel fake: error: ")
    assert str(exc) in err


def test_library_validation_message_reaches_the_user(capsys, monkeypatch):
    """The ValueError the library raises for a bad parameter is what the CLI prints."""
    import jaxwheel as jw

    def run(args):
        jw.Wheel(D=-0.2, b=0.1, P_w=5000.0)
        return 0

    module = types.ModuleType("robust_fake_cli2")
    module.register = lambda sub: sub.add_parser("wheel", help="[m]").set_defaults(func=run)
    _add_command(monkeypatch, "wheel", module)
    code, _, err = _main(["wheel"], capsys)
    assert code == 2
    msg = "Wheel.D = -0.2 m is outside the valid range (0, inf) m (finite values only)"
    assert err == f"jaxwheel wheel: error: {msg}\n"


# --- the sub-commands that exist: bad values and files ------------------------------


@pytest.mark.parametrize("argv", [["--stress-slip", "5"], ["--gravity", "jupiter"]])
def test_paper_bad_values(argv, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, _, err = _main(["paper", "--out", str(tmp_path / "out"), *argv], capsys)
    assert code == 2
    _assert_one_error_line(err, argv[1])


@pytest.mark.parametrize("argv", [["--mass", "-1"], ["--mass", "nan"]])
def test_optimize_pressure_bad_values(argv, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, _, err = _main(["optimize-pressure", *argv], capsys)
    assert code == 2
    _assert_one_error_line(err, argv[0])


def test_fit_missing_and_bad_files(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    missing = tmp_path / "missing.csv"
    code, _, err = _main(["fit", str(missing), "--D", "0.2", "--b", "0.1", "--rigid"], capsys)
    assert code == 2
    _assert_one_error_line(err, "missing.csv")
    garbage = tmp_path / "garbage.csv"
    garbage.write_text("this is not,a test data file\n1,2,3,4\n")
    code, _, err = _main(["fit", str(garbage), "--D", "0.2", "--b", "0.1", "--rigid"], capsys)
    assert code == 2
    _assert_one_error_line(err)
    code, _, err = _main(["fit", str(tmp_path), "--D", "0.2", "--b", "0.1", "--rigid"], capsys)
    assert code == 2
    _assert_one_error_line(err)


def test_the_command_exits_with_main_status_and_flushed_output(tmp_path):
    """``python -m jaxwheel.cli`` (the ``jaxwheel`` script's entry, ``console_main``)
    leaves by ``os._exit`` after ``main``: the status is main's and stderr is complete."""
    import os
    import subprocess
    from pathlib import Path

    env = dict(os.environ, JAXWHEEL_NO_CACHE="1", PYTHONPATH=str(Path(__file__).parents[1]))
    argv = [sys.executable, "-m", "jaxwheel.cli", "optimize-pressure", "--preset", "paper"]
    bad = subprocess.run(argv + ["--bounds", "2000", "1000"], env=env, capture_output=True, text=True,
                         cwd=str(tmp_path))  # fmt: skip
    assert bad.returncode == 2
    assert bad.stderr.strip().endswith("need finite 0 < lower < upper") and bad.stdout == ""
    # --help leaves through argparse's SystemExit (the usual exit), status 0, text on stdout
    helped = subprocess.run(argv + ["--help"], env=env, capture_output=True, text=True,
                            cwd=str(tmp_path))  # fmt: skip
    assert helped.returncode == 0 and "--bounds" in helped.stdout
