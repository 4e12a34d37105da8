"""The case options every wheel-evaluating sub-command shares: wheel, soil and readings.

Defined once here (their names, units, defaults and help), parsed into library objects,
and described by one record each for the JSON outputs:

- **wheel**: ``--D M --b M --pressure PA --h M --k-e K`` or ``--rigid``, ``--grousers N
  --grouser-height M``, or ``--wheel FILE.json`` (any record holding one wheel record;
  the flags given beside it override its fields). The wheel record is
  :func:`optimize.wheel_to_json`'s object: every field of :class:`jaxwheel.Wheel`, SI
  units (``D``, ``b``, ``h``, ``grouser_height`` [m], ``P_w`` [Pa], ``k_e`` [-],
  ``grouser_count``, ``rigid``; a rigid wheel has no ``P_w``, ``h``, ``k_e``);
- **soil**: ``--soil NAME`` (a library soil) or ``--soil FILE.json`` (the soil and model
  options of a ``jaxwheel fit --json`` record), then ``--set FIELD=VALUE`` (SI, φ in
  degrees);
- **readings**: ``--readings paper|consistent`` (consistent: torque ``tread`` and
  braking ``kinematic``; the default of every command except ``paper``), ``--torque``
  and ``--braking-model`` override a part; a soil file's recorded readings win over the
  default.

The load options (mass, load, rover) are :mod:`._load`'s.
"""

from __future__ import annotations

import dataclasses
import itertools
import json
import math
import os

import jaxwheel as jw

from ._common import UsageError

#: Wheel field -> (flag, unit, help), in the order of the wheel record.
WHEEL_FLAGS: dict[str, tuple[str, str, str]] = {
    "D": ("--D", "M", "wheel diameter D [m]"),
    "b": ("--b", "M", "wheel width b [m]"),
    "P_w": ("--pressure", "PA", "wheel pressure P_w [Pa] of a flexible wheel (eq 1)"),
    "h": ("--h", "M", "deformable section height h [m] (flexible; bottoming-out limit)"),
    "k_e": ("--k-e", "K", "flexing parameter k_e [-] (flexible, eq 16)"),
    "grouser_height": ("--grouser-height", "M", "grouser height h_g [m] above the rim, 0 < h_g < r"),
    "grouser_count": ("--grousers", "N", "number of grousers (default none)"),
}
#: The seed paper's wheel (Table 2): the default of the fields no option or file gives.
PAPER_WHEEL = {"D": 0.20, "b": 0.10, "h": 0.05, "k_e": 7.0, "grouser_height": 0.0, "grouser_count": 0}
#: The same without a size: D and b must be given (a test wheel's).
NO_SIZE = {k: v for k, v in PAPER_WHEEL.items() if k not in ("D", "b")}
#: Records whose ``wheel`` is one wheel record, readable by ``--wheel``.
WHEEL_SCHEMAS = ("jaxwheel-fit/1", "jaxwheel-optimum/2", "jaxwheel-wheel/1")
#: Fields every wheel record carries (a flexible one also P_w, h, k_e).
RECORD_FIELDS = ("D", "b", "rigid", "grouser_height", "grouser_count")
READINGS = {"paper": ("paper", "paper"), "consistent": ("tread", "kinematic")}
SOIL_FIELDS = tuple(f.name for f in dataclasses.fields(jw.Soil))


def dest(field: str) -> str:
    """The argparse destination of a wheel field's flag."""
    return WHEEL_FLAGS[field][0].lstrip("-").replace("-", "_")


def add_wheel(parser, *, multi: bool = False, grousers: bool = True, pressure: bool = True) -> None:
    """The wheel options (``multi``: each field flag takes several values)."""
    g = parser.add_argument_group("wheel (SI units; default: the seed paper's wheel, Table 2)")
    g.add_argument(
        "--wheel",
        metavar="FILE.json",
        help="the wheel of a record (fit, optimize-pressure, "
        "design or sweep --json); the flags below override its fields",
    )
    for field, (flag, metavar, text) in WHEEL_FLAGS.items():
        if (field == "P_w" and not pressure) or (field.startswith("grouser") and not grousers):
            continue
        kind = int if field == "grouser_count" else float
        more = " (several values: every combination)" if multi else ""
        g.add_argument(flag, type=kind, nargs="+" if multi else None, metavar=metavar, help=text + more)
    g.add_argument("--rigid", action="store_true", help="a rigid wheel (no P_w, h, k_e)")


def _check_json_record(path: str) -> dict:
    try:
        with open(path, encoding="utf-8") as fh:
            record = json.load(fh)
    except json.JSONDecodeError as err:
        raise UsageError(f"{path}: not a JSON file ({err.msg} at line {err.lineno})") from None
    if not isinstance(record, dict):
        raise UsageError(f"{path}: expected a JSON object")
    return record


def read_wheel_file(path: str) -> jw.Wheel:
    """The wheel of a record file; every field of the wheel record must be there."""
    from jaxwheel import optimize as opt

    record = _check_json_record(path)
    schema = record.get("schema")
    obj = record.get("wheel")
    if schema == "jaxwheel-sweep/2" and len(record.get("results", [])) == 1:
        obj = record["results"][0].get("wheel")
    elif schema not in WHEEL_SCHEMAS:
        raise UsageError(
            f"{path}: schema {schema!r} holds no wheel record; expected one of "
            f"{', '.join(WHEEL_SCHEMAS)} or a jaxwheel-sweep/2 of one wheel"
        )
    if not isinstance(obj, dict):
        raise UsageError(f"{path}: no wheel record (an object 'wheel')")
    need = RECORD_FIELDS + (() if obj.get("rigid") is True else ("P_w", "h", "k_e"))
    missing = [k for k in need if k not in obj]
    if missing:
        raise UsageError(f"{path}: the wheel record lacks {', '.join(missing)}")
    return opt.wheel_from_json(obj, f"{path}: wheel")


def _given(args, field: str):
    return getattr(args, dest(field), None)


def _values(args, field: str, base: dict) -> list:
    v = _given(args, field)
    if v is None:
        return [base.get(field)]
    return list(v) if isinstance(v, list) else [v]


def _check_positive(field: str, values: list) -> None:
    flag, _, text = WHEEL_FLAGS[field]
    for v in values:
        if v is None:
            continue
        low_ok = v >= 0 if field.startswith("grouser") else v > 0
        if not (math.isfinite(v) and low_ok):
            raise UsageError(
                f"{flag} = {v!r}: {text.split(' [')[0]} must be a "
                f"{'non-negative' if field.startswith('grouser') else 'positive'} finite number"
            )


def _base(args, defaults: dict | None) -> tuple[dict, bool]:
    """The wheel fields before the flags: the --wheel file's, else the defaults."""
    from jaxwheel import optimize as opt

    if getattr(args, "wheel", None):
        rec = opt.wheel_to_json(read_wheel_file(args.wheel))
        return rec, bool(rec["rigid"])
    return dict(defaults or {}), False


def wheels_from_args(
    args, defaults: dict | None = PAPER_WHEEL, *, need_pressure: bool = True, limit: int = 10_000
) -> list[jw.Wheel]:
    """Every wheel the options name (the Cartesian product of the fields' values).

    ``defaults``: the fields no option or file gives (:data:`NO_SIZE`: D and b required);
    ``need_pressure``: a flexible wheel must have P_w (False: P_w is a search variable,
    5000 Pa stands in).
    """
    base, file_rigid = _base(args, defaults)
    rigid = bool(getattr(args, "rigid", False)) or (file_rigid and _given(args, "P_w") is None)
    if rigid:
        for field in ("P_w", "h", "k_e"):
            if _given(args, field) is not None:
                raise UsageError(f"{WHEEL_FLAGS[field][0]} does not apply to a rigid wheel (--rigid)")
    fields = ("D", "b", "grouser_height", "grouser_count") + (() if rigid else ("P_w", "h", "k_e"))
    values = {f: _values(args, f, base) for f in fields}
    if not rigid and values["P_w"] == [None]:
        if need_pressure:
            raise UsageError("the wheel needs --pressure PA (a flexible wheel) or --rigid")
        values["P_w"] = [5000.0]
    for f in fields:
        if values[f] == [None]:
            raise UsageError(f"the wheel needs {WHEEL_FLAGS[f][0]} ({WHEEL_FLAGS[f][2]})")
        _check_positive(f, values[f])
    count = math.prod(len(v) for v in values.values())
    if count > limit:
        raise UsageError(f"the wheel options give {count} wheels (every combination), more than {limit}")
    wheels = []
    for combo in itertools.product(*values.values()):
        w = dict(zip(values, combo, strict=True))
        w["grouser_count"] = int(w["grouser_count"])
        if (w["grouser_count"] > 0) != (w["grouser_height"] > 0):
            raise UsageError(
                f"--grousers = {w['grouser_count']} and --grouser-height = {w['grouser_height']!r} m: "
                "give both (a count >= 1 and a height in (0, r)) or neither"
            )
        if rigid:
            wheels.append(jw.Wheel.rigid_wheel(**w))
        else:
            wheels.append(jw.Wheel(**w))  # validated by Wheel (e.g. h < r)
    return wheels


def add_soil(parser, *, default_text: str = "paper (Table 2)") -> None:
    """``--soil NAME|FILE.json`` and ``--set FIELD=VALUE``."""
    g = parser.add_argument_group("soil")
    g.add_argument(
        "--soil",
        default=None,
        metavar="NAME|FILE.json",
        help=f"a library soil ({', '.join(jw.SOILS)}) or the soil of a `jaxwheel fit "
        f"--json` record (a name ending in .json; default: {default_text})",
    )
    g.add_argument(
        "--set",
        nargs="+",
        action="extend",
        default=[],
        metavar="FIELD=VALUE",
        help=f"change a soil field (SI; phi in degrees): {' '.join(SOIL_FIELDS)}",
    )


def parse_set(
    items: list[str], names: tuple[str, ...] = SOIL_FIELDS, flag: str = "--set"
) -> dict[str, float]:
    """``NAME=VALUE`` items as SI values (φ given in degrees)."""
    out: dict[str, float] = {}
    for item in items:
        name, sep, value = item.partition("=")
        name = name.strip()
        if not sep or name not in names:
            raise UsageError(f"{flag} {item!r}: expected NAME=VALUE with NAME one of {' '.join(names)}")
        try:
            v = float(value)
        except ValueError:
            raise UsageError(f"{flag} {item!r}: {value!r} is not a number") from None
        if not math.isfinite(v):
            raise UsageError(f"{flag} {item!r}: the value must be finite")
        out[name] = math.radians(v) if name == "phi" else v
    return out


@dataclasses.dataclass(frozen=True)
class SoilCase:
    """The soil of the options, the model options a soil file recorded, and the record."""

    soil: jw.Soil
    file_options: jw.ModelOptions | None
    record: dict


def soil_from_args(args) -> SoilCase:
    """The soil: a library soil or a fit record's, with ``--set`` applied."""
    from jaxwheel import optimize as opt

    name = args.soil or "paper"
    file_options = None
    if name.endswith(".json"):
        try:
            model = opt.read_fit(name)
        except ValueError as err:
            raise UsageError(str(err)) from None
        soil, file_options = model.soil, model.options
        source = {"file": os.fspath(name), "model": model.model}
    else:
        soil, source = jw.soil_preset(name), {"name": name}
    changes = parse_set(args.set)
    if changes:
        soil = soil.replace(**changes)  # validated by Soil
    values = {f: float(getattr(soil, f)) for f in SOIL_FIELDS}
    return SoilCase(soil, file_options, {**source, "set": dict(changes), "values": values})


def add_readings(parser, *, default: str = "consistent") -> None:
    """``--readings``, ``--torque``, ``--braking-model`` (``default``: the command's)."""
    g = parser.add_argument_group("readings of the model (docs/model.md)")
    g.add_argument(
        "--readings",
        choices=tuple(READINGS),
        default=None,
        help="'consistent' = torque tread + braking kinematic (eta <= 1, s = -1 a locked wheel); "
        f"'paper' = the paper as printed (default: {default}, or a soil file's own)",
    )
    g.add_argument(
        "--torque",
        choices=jw.TORQUE_OPTIONS,
        default=None,
        help="eq 19: 'paper' (lever r - delta_t, can give eta > 1) or 'tread' (lever r); "
        "overrides --readings",
    )
    g.add_argument(
        "--braking-model",
        choices=jw.BRAKING_OPTIONS,
        default=None,
        help="eq 11 for s < 0: 'paper' or 'kinematic'; overrides --readings",
    )
    parser.set_defaults(readings_default=default)


def readings_name(torque: str, braking: str) -> str:
    """'consistent', 'paper' or 'custom' (a mix of the two)."""
    for name, pair in READINGS.items():
        if pair == (torque, braking):
            return name
    return "custom"


def readings_text(torque: str, braking: str) -> str:
    """The readings in words, e.g. 'consistent (torque tread, braking kinematic)'."""
    return f"{readings_name(torque, braking)} (torque {torque}, braking {braking})"


def options_from_args(
    args, file_options: jw.ModelOptions | None = None, base: jw.ModelOptions = jw.DEFAULT_OPTIONS
) -> jw.ModelOptions:
    """The model options: ``base`` (or the soil file's), the readings, the overrides."""
    options = file_options or base
    if args.readings is not None or file_options is None:
        torque, braking = READINGS[args.readings or args.readings_default]
        options = dataclasses.replace(options, torque=torque, braking=braking)
    return dataclasses.replace(
        options, torque=args.torque or options.torque, braking=args.braking_model or options.braking
    )


def readings_record(options: jw.ModelOptions) -> dict:
    """The readings as written in records: name, torque, braking."""
    return {
        "name": readings_name(options.torque, options.braking),
        "torque": options.torque,
        "braking": options.braking,
    }


def wheel_record(wheel: jw.Wheel) -> dict:
    """The one wheel record (:func:`optimize.wheel_to_json`)."""
    from jaxwheel import optimize as opt

    return opt.wheel_to_json(wheel)


def describe_wheel(wheel: jw.Wheel) -> str:
    """The wheel in one line (SI)."""
    r = wheel_record(wheel)
    text = f"D = {r['D']:g} m, b = {r['b']:g} m, " + (
        "rigid" if r["rigid"] else f"P_w = {r['P_w']:g} Pa, h = {r['h']:g} m, k_e = {r['k_e']:g}"
    )
    if r.get("grouser_count"):
        text += f", {r['grouser_count']} grousers of {r['grouser_height']:g} m"
    return text
