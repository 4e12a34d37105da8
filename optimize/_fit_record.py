"""Rebuild a fitted model from its ``jaxwheel-fit/1`` record: :func:`read_fit`.

The record (``jaxwheel fit --json``, :meth:`Fit3DResult.to_json`, or a 2-D
:meth:`FitResult.to_json` with the wheel added) carries ``soil``, ``wheel`` and
``model_options``; ``model`` is ``"3d"`` for the 3-D fit and absent (the seed model) for
the 2-D one.
"""

from __future__ import annotations

import dataclasses
import json
import os

import jaxwheel as jw

from ._wheel_json import wheel_from_json

FIT_SCHEMA = "jaxwheel-fit/1"
_SOIL_FIELDS = tuple(f.name for f in dataclasses.fields(jw.Soil))
_OPTION_FIELDS = tuple(f.name for f in dataclasses.fields(jw.ModelOptions))


@dataclasses.dataclass(frozen=True)
class FittedModel:
    """A model rebuilt from a fit record: ``soil``, ``wheel``, ``options`` and the
    ``record`` itself (``model`` is ``"3d"`` or ``"2d"``)."""

    soil: jw.Soil
    wheel: jw.Wheel
    options: jw.ModelOptions
    model: str
    record: dict


def fitted_model(record: object, source: str = "<record>") -> FittedModel:
    """The model of a ``jaxwheel-fit/1`` record (``ValueError`` naming ``source``)."""
    if not isinstance(record, dict) or record.get("schema") != FIT_SCHEMA:
        got = record.get("schema") if isinstance(record, dict) else type(record).__name__
        raise ValueError(
            f"{source}: schema {got!r} is not {FIT_SCHEMA!r} (write one with `jaxwheel fit --json`)"
        )
    missing = [k for k in ("soil", "wheel", "model_options") if k not in record]
    if missing:
        raise ValueError(
            f"{source}: the {FIT_SCHEMA} record lacks {', '.join(missing)} (needed to rebuild the model)"
        )
    model = record.get("model", "2d")
    if model not in ("2d", "3d"):
        raise ValueError(f"{source}: model = {model!r}; valid: '2d', '3d'")
    return FittedModel(
        soil=_soil(record["soil"], source),
        wheel=wheel_from_json(record["wheel"], f"{source}: wheel"),
        options=_options(record["model_options"], source),
        model=model,
        record=record,
    )


def _soil(obj, source) -> jw.Soil:
    if not isinstance(obj, dict):
        raise ValueError(f"{source}: soil must be an object of soil fields")
    unknown = sorted(set(obj) - set(_SOIL_FIELDS))
    if unknown:
        raise ValueError(
            f"{source}: soil: unknown field(s) {', '.join(unknown)}; known: {' '.join(_SOIL_FIELDS)}"
        )
    for k, v in obj.items():
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ValueError(f"{source}: soil.{k} = {v!r} is not a number")
    try:
        return jw.Soil(**{k: float(v) for k, v in obj.items()})
    except TypeError as err:  # a required field is missing
        raise ValueError(f"{source}: soil: {err}") from None


def _options(obj, source) -> jw.ModelOptions:
    if not isinstance(obj, dict):
        raise ValueError(f"{source}: model_options must be an object")
    unknown = sorted(set(obj) - set(_OPTION_FIELDS))
    if unknown:
        raise ValueError(f"{source}: model_options: unknown option(s) {', '.join(unknown)}")
    try:
        return jw.ModelOptions(**obj)
    except ValueError as err:
        raise ValueError(f"{source}: {err}") from None


def read_fit(path: str | os.PathLike) -> FittedModel:
    """Read a ``jaxwheel-fit/1`` JSON file and rebuild its model.

    Raises:
        FileNotFoundError: no such file.
        ValueError: not JSON, another schema, or a record that cannot rebuild the model
            (one line naming the file).
    """
    path_s = os.fspath(path)
    with open(path_s, encoding="utf-8") as fh:
        text = fh.read()
    try:
        record = json.loads(text)
    except json.JSONDecodeError as err:
        raise ValueError(f"{path_s}: not a JSON file ({err.msg} at line {err.lineno})") from None
    return fitted_model(record, path_s)
