"""Single-wheel test data: the CSV format and an in-memory container.

A single-wheel testbed run gives, at a commanded slip, the vertical load and some of
drawbar pull, driving torque and sinkage. One row per steady-state run:

    slip,load_N,drawbar_N,torque_Nm,sinkage_m,sigma_drawbar_N,sigma_torque_Nm,sigma_sinkage_m

- ``slip`` (required): slip ratio s ∈ [−1, 1] (seed paper eq 9; s = −1 is a locked wheel
  in the test rig's convention, read correctly under ``braking="kinematic"``).
- ``load_N``: vertical load W [N] of that run, > 0. Optional when the caller gives one
  load for all rows; an empty cell also takes the caller's load.
- ``drawbar_N`` [N], ``torque_Nm`` [N·m], ``sinkage_m`` [m] or ``sinkage_mm`` [mm]: the
  measurements, any subset (at least one column). Sinkage is the axle's descent from
  where the unloaded wheel touches the surface: the sinkage z of the undeformed wheel
  circle (not the rut depth z − δ_t of a flexible wheel).
- 3-D columns: ``slip_angle_deg`` (slip angle β [deg] ∈ [−90, 90], default 0; stored
  in radians) and ``lateral_N`` (the soil's lateral force on the wheel [N], positive for
  positive β, with ``sigma_lateral_N``).
- wheel columns, for data of several wheels: ``D_m`` [m], ``b_m`` [m], ``pressure_Pa``
  [Pa] (> 0; an empty cell or a missing column: the caller's wheel), kept per row in
  :attr:`WheelData.wheels` (:func:`optimize.split_by_wheel` groups the rows).
- ``sigma_drawbar_N``, ``sigma_torque_Nm``, ``sigma_sinkage_m`` (or ``sigma_sinkage_mm``):
  optional standard deviations of the measurements, > 0. A quantity has σ on every
  measured row or on none (then the fit estimates it from its residuals).

An empty cell is a missing measurement. Lines that start with ``#`` are comments.
Anything else that is not this format is an error: :func:`read_csv` raises one
``ValueError`` whose one-line message names the file, the line and the column, and
returns nothing.
"""

from __future__ import annotations

import csv
import dataclasses
import math
import os
from collections.abc import Mapping, Sequence

import numpy as np
from numpy.typing import ArrayLike

#: The measured quantities, in the order used everywhere (residuals, JSON, plots).
QUANTITIES: tuple[str, ...] = ("drawbar_N", "torque_Nm", "sinkage_m", "lateral_N")
#: The :class:`jaxwheel.Performance` field each measured quantity is compared with.
MODEL_FIELD: dict[str, str] = {"drawbar_N": "DP", "torque_Nm": "T", "sinkage_m": "z", "lateral_N": "Fy"}
#: The quantities :func:`optimize.fit_soil` fits (the slip-angle-0 model has no lateral force).
FIT_QUANTITIES: tuple[str, ...] = ("drawbar_N", "torque_Nm", "sinkage_m")

#: Column names accepted in a CSV header, with the factor to SI.
_COLUMNS: dict[str, tuple[str, float]] = {
    "slip": ("slip", 1.0),
    "load_N": ("load_N", 1.0),
    "drawbar_N": ("drawbar_N", 1.0),
    "torque_Nm": ("torque_Nm", 1.0),
    "sinkage_m": ("sinkage_m", 1.0),
    "sinkage_mm": ("sinkage_m", 1e-3),
    "slip_angle_deg": ("slip_angle", math.pi / 180),
    "lateral_N": ("lateral_N", 1.0),
    "sigma_lateral_N": ("sigma_lateral_N", 1.0),
    "sigma_drawbar_N": ("sigma_drawbar_N", 1.0),
    "sigma_torque_Nm": ("sigma_torque_Nm", 1.0),
    "sigma_sinkage_m": ("sigma_sinkage_m", 1.0),
    "sigma_sinkage_mm": ("sigma_sinkage_m", 1e-3),
    "D_m": ("D", 1.0),
    "b_m": ("b", 1.0),
    "pressure_Pa": ("P_w", 1.0),
}
#: Per-row wheel fields of the CSV (:data:`_COLUMNS` names D_m, b_m, pressure_Pa).
WHEEL_COLUMNS: tuple[str, ...] = ("D", "b", "P_w")


def _sigma_name(quantity: str) -> str:
    return "sigma_" + quantity


@dataclasses.dataclass(frozen=True)
class WheelData:
    """Single-wheel test data held in memory, SI units, one entry per run.

    Missing values are NaN. Build it with :meth:`WheelData.from_arrays` (checks the
    values) or :func:`read_csv`.

    Attributes:
        slip: slip ratio s per row [-], in [−1, 1].
        load_N: vertical load W per row [N], > 0.
        values: measured value per quantity name (``QUANTITIES``) present [SI]; NaN =
            not measured on that row.
        sigma: measurement standard deviation per quantity that has one [SI]; a
            quantity absent here has unknown σ (estimated by the fit).
        source: where the data came from (a file name, or ``"<memory>"``).
        slip_angle: β per row [rad]; None = 0 on every row.
        wheels: per-row wheel fields (``D``, ``b`` [m], ``P_w`` [Pa]; NaN = the
            caller's wheel) of data from several wheels; None = one wheel.
    """

    slip: np.ndarray
    load_N: np.ndarray
    values: Mapping[str, np.ndarray]
    sigma: Mapping[str, np.ndarray]
    source: str = "<memory>"
    slip_angle: np.ndarray | None = None
    wheels: Mapping[str, np.ndarray] | None = None

    @property
    def n_rows(self) -> int:
        return int(self.slip.shape[0])

    @property
    def quantities(self) -> tuple[str, ...]:
        """The measured quantities present, in ``QUANTITIES`` order."""
        return tuple(q for q in QUANTITIES if q in self.values)

    def n_measured(self, quantity: str) -> int:
        return int(np.sum(np.isfinite(self.values[quantity])))

    @classmethod
    def from_arrays(
        cls,
        slip: ArrayLike,
        load_N: ArrayLike,
        *,
        drawbar_N: ArrayLike | None = None,
        torque_Nm: ArrayLike | None = None,
        sinkage_m: ArrayLike | None = None,
        sigma_drawbar_N: ArrayLike | None = None,
        sigma_torque_Nm: ArrayLike | None = None,
        sigma_sinkage_m: ArrayLike | None = None,
        source: str = "<memory>",
        lateral_N: ArrayLike | None = None,
        sigma_lateral_N: ArrayLike | None = None,
        slip_angle: ArrayLike | None = None,
    ) -> WheelData:
        """Data already in memory (SI units; NaN = missing measurement).

        ``load_N`` is one load for every row or one per row; every other argument is one
        value per row (σ may also be one value for all rows).

        Raises:
            ValueError: naming the argument, the row and the value, for a slip outside
                [−1, 1], a load ≤ 0, a σ ≤ 0, a σ missing where its quantity is
                measured, no measurement at all, or arrays of different lengths.

        >>> d = WheelData.from_arrays([0.1, 0.3], 50.0, drawbar_N=[2.0, 5.0])
        >>> d.n_rows, d.quantities
        (2, ('drawbar_N',))
        """
        slip = np.atleast_1d(np.asarray(slip, dtype=np.float64))
        if slip.ndim != 1 or slip.size == 0:
            raise ValueError(f"WheelData: slip must be a non-empty 1-D array, got shape {slip.shape}")
        load = _per_row("load_N", load_N, slip.shape[0])
        _check_operating_point(slip, load)
        if slip_angle is not None:
            slip_angle = _checked_slip_angle(_per_row("slip_angle", slip_angle, slip.shape[0]))
        given = dict(drawbar_N=drawbar_N, torque_Nm=torque_Nm, sinkage_m=sinkage_m, lateral_N=lateral_N)
        sig = dict(
            drawbar_N=sigma_drawbar_N,
            torque_Nm=sigma_torque_Nm,
            sinkage_m=sigma_sinkage_m,
            lateral_N=sigma_lateral_N,
        )
        values, sigma = _measurements(given, sig, slip.shape[0])
        return cls(slip=slip, load_N=load, values=values, sigma=sigma, source=source, slip_angle=slip_angle)

    def select(self, mask: ArrayLike) -> WheelData:
        """The rows where ``mask`` is true (a boolean array over rows)."""
        m = np.asarray(mask, bool)
        return dataclasses.replace(
            self,
            slip=self.slip[m],
            load_N=self.load_N[m],
            values={q: v[m] for q, v in self.values.items()},
            sigma={q: v[m] for q, v in self.sigma.items()},
            slip_angle=None if self.slip_angle is None else self.slip_angle[m],
            wheels=None if self.wheels is None else {f: v[m] for f, v in self.wheels.items()},
        )


def _per_row(name: str, x: ArrayLike, n: int) -> np.ndarray:
    """``x`` as one float64 value per row (a scalar is repeated on every row)."""
    a = np.asarray(x, dtype=np.float64)
    if a.ndim == 0:
        a = np.full(n, float(a))
    if a.shape != (n,):
        raise ValueError(f"WheelData: {name} has shape {a.shape}, expected ({n},) like slip")
    return a


def _bad_row(name: str, a: np.ndarray, mask: np.ndarray, what: str) -> ValueError:
    """The error naming the first bad row of ``a``."""
    i = int(np.argmax(mask))
    return ValueError(f"WheelData: {name}[{i}] = {float(a[i])!r} {what}")


def _check_operating_point(slip: np.ndarray, load: np.ndarray) -> None:
    """Finite slip in [−1, 1] (eq 9) and finite load > 0 on every row."""
    for name, a in (("slip", slip), ("load_N", load)):
        if np.any(~np.isfinite(a)):
            raise _bad_row(name, a, ~np.isfinite(a), "is not a finite number")
    if np.any((slip < -1.0) | (slip > 1.0)):
        raise _bad_row("slip", slip, (slip < -1.0) | (slip > 1.0), "is outside the valid range [-1, 1]")
    if np.any(load <= 0.0):
        raise _bad_row("load_N", load, load <= 0.0, "is outside the valid range (0, inf) N")


#: Measured slip angles past ±90° by at most this much [deg] are clamped to ±90° (a rig's
#: yaw scatters about its set angle: the CMU rows reach 90.07°); further out is an error.
SLIP_ANGLE_TOLERANCE_DEG = 0.5


class SlipAngleClampedWarning(UserWarning):
    """Slip angles within :data:`SLIP_ANGLE_TOLERANCE_DEG` past ±90° were clamped to ±90°."""


def _checked_slip_angle(beta: np.ndarray) -> np.ndarray:
    """β per row, rows within the tolerance past ±π/2 clamped to ±π/2 (one warning).

    Clamping is not a mirror symmetry: a driven wheel at 90.04° is not the wheel at
    89.96° reflected; the row is the measured one at the nearest angle the model takes,
    and each row keeps its own measured load."""
    limit = math.pi / 2 + math.radians(SLIP_ANGLE_TOLERANCE_DEG)
    bad = ~np.isfinite(beta) | (np.abs(beta) > limit)
    if np.any(bad):
        raise _bad_row(
            "slip_angle", beta, bad,
            f"rad is outside the valid range [-pi/2, pi/2] (by more than {SLIP_ANGLE_TOLERANCE_DEG} deg)",
        )  # fmt: skip
    past = np.abs(beta) > math.pi / 2
    if np.any(past):
        import warnings

        worst = float(np.rad2deg(np.max(np.abs(beta[past]))))
        warnings.warn(
            f"{int(past.sum())} slip angle(s) past ±90° (up to {worst:.3f}°) clamped to ±90° "
            f"(tolerance {SLIP_ANGLE_TOLERANCE_DEG}°)",
            SlipAngleClampedWarning,
            stacklevel=3,
        )
        beta = np.clip(beta, -math.pi / 2, math.pi / 2)
    return beta


def _measurements(given: dict, sig: dict, n: int) -> tuple[dict, dict]:
    """Values and σ per measured quantity; σ must be > 0 on every measured row or absent."""
    values, sigma = {}, {}
    for q in QUANTITIES:
        if given[q] is None:
            if sig[q] is not None:
                raise ValueError(f"WheelData: sigma_{q} given without {q}")
            continue
        v = _per_row(q, given[q], n)
        if np.any(np.isinf(v)):
            raise _bad_row(q, v, np.isinf(v), "is not finite (use NaN for a missing value)")
        values[q] = v
        if sig[q] is not None:
            sigma[q] = _checked_sigma(q, v, _per_row(_sigma_name(q), sig[q], n))
    if not values or not any(np.any(np.isfinite(v)) for v in values.values()):
        raise ValueError("WheelData: no measurement: give at least one of drawbar_N, torque_Nm, sinkage_m")
    return values, sigma


def _checked_sigma(q: str, v: np.ndarray, s: np.ndarray) -> np.ndarray:
    measured = np.isfinite(v)
    if np.any(measured & ~np.isfinite(s)):
        raise _bad_row(
            _sigma_name(q),
            s,
            measured & ~np.isfinite(s),
            f"is missing where {q} is measured (give sigma on every measured row or on none)",
        )
    if np.any(measured & (s <= 0.0)):
        raise _bad_row(_sigma_name(q), s, measured & (s <= 0.0), "is outside the valid range (0, inf)")
    return np.where(measured, s, np.nan)


def _err(path: str, line: int, column: str, msg: str) -> ValueError:
    """The one-line message: ``FILE: line L, column C: what is wrong``."""
    return ValueError(f"{path}: line {line}, column {column}: {msg}")


def _col(header: Sequence[str], name: str) -> str:
    """A column as '3 (load_N)' when it is in the header, else as its name."""
    return f"{list(header).index(name) + 1} ({name})" if name in header else f"({name})"


def _header(path_s: str, lines, load_N: float | None):
    """Check the header row: (line number, column names, canonical -> name, measured)."""
    hline, header = lines[0]
    header = [h.strip() for h in header]
    for ci, h in enumerate(header):
        try:
            float(h)
        except ValueError:
            continue
        raise _err(
            path_s,
            hline,
            str(ci + 1),
            f"no header row (found the number {h!r}); the first line must name the columns, "
            f"e.g. 'slip,load_N,drawbar_N'",
        )
    seen: dict[str, str] = {}
    for ci, h in enumerate(header):
        where = f"{ci + 1} ({h})"
        if h not in _COLUMNS:
            raise _err(path_s, hline, where, f"unknown column {h!r}; known columns: {', '.join(_COLUMNS)}")
        canon = _COLUMNS[h][0]
        if canon in seen:
            raise _err(path_s, hline, where, f"duplicate column (same quantity as {seen[canon]!r})")
        seen[canon] = h
    if "slip" not in seen:
        raise _err(path_s, hline, "(slip)", "required column 'slip' is missing from the header")
    measured = [q for q in QUANTITIES if q in seen]
    if not measured:
        raise _err(
            path_s,
            hline,
            "(drawbar_N|torque_Nm|sinkage_m)",
            "no measurement column: give at least one of drawbar_N, torque_Nm, sinkage_m, sinkage_mm",
        )
    for q in QUANTITIES:
        if _sigma_name(q) in seen and q not in seen:
            raise _err(
                path_s, hline, _col(header, seen[_sigma_name(q)]), f"sigma column without its quantity {q!r}"
            )
    if "load_N" not in seen and load_N is None:
        raise _err(
            path_s, hline, "(load_N)", "required column 'load_N' is missing (or give one load for all rows)"
        )

    return hline, header, seen, measured


def _cell(path_s: str, i: int, header, name: str, cell: str, load_N: float | None) -> float:
    """One cell of data row ``i`` (line number) as a number in the column's unit."""
    col = _col(header, name)
    cell = cell.strip()
    if cell == "":
        value = math.nan
    else:
        try:
            value = float(cell)
        except ValueError:
            raise _err(path_s, i, col, f"{cell!r} is not a number") from None
        if not math.isfinite(value):
            raise _err(path_s, i, col, f"{cell!r} is not a finite number (leave missing cells empty)")
    canon = _COLUMNS[name][0]
    if canon == "slip":
        if math.isnan(value):
            raise _err(path_s, i, col, "empty cell: every row needs a slip")
        if not -1.0 <= value <= 1.0:
            raise _err(path_s, i, col, f"slip = {value!r} is outside the valid range [-1, 1]")
    elif canon == "load_N":
        if math.isnan(value):
            if load_N is None:
                raise _err(path_s, i, col, "empty cell and no load given for all rows")
            value = float(load_N)
        if value <= 0.0:
            raise _err(path_s, i, col, f"load = {value!r} N is outside the valid range (0, inf) N")
    elif canon == "slip_angle":
        if math.isnan(value):
            raise _err(path_s, i, col, "empty cell: every row needs a slip angle (0 for straight running)")
        if not abs(value) <= 90.0 + SLIP_ANGLE_TOLERANCE_DEG:  # clamped with a note (_checked_slip_angle)
            raise _err(
                path_s, i, col,
                f"slip angle = {value!r} deg is outside the valid range [-90, 90] deg "
                f"(accepted up to {SLIP_ANGLE_TOLERANCE_DEG} deg past it, and clamped)",
            )  # fmt: skip
    elif canon in WHEEL_COLUMNS and not math.isnan(value) and value <= 0.0:
        raise _err(path_s, i, col, f"{name} = {value!r} is outside the valid range (0, inf)")
    elif canon.startswith("sigma_") and not math.isnan(value) and value <= 0.0:
        raise _err(path_s, i, col, f"sigma = {value!r} is outside the valid range (0, inf)")
    return value


def read_csv(path: str | os.PathLike, load_N: float | None = None) -> WheelData:
    """Read single-wheel test data from a CSV file with a header row (format above).

    Args:
        path: the CSV file.
        load_N: one load W [N] for rows without a ``load_N`` column or with an empty
            ``load_N`` cell. Rows with a load of their own keep it.

    Returns:
        A :class:`WheelData` in SI units.

    Raises:
        ValueError: a one-line message ``FILE: line L, column C (NAME): what is wrong`` for
            a missing header, an unknown, duplicated or missing required column, a row
            with the wrong number of cells, a non-numeric or non-finite cell, a slip
            outside [−1, 1], a load or σ ≤ 0, a σ missing where its quantity is measured,
            or a row without a load.
        FileNotFoundError: no such file.
    """
    path_s = os.fspath(path)
    if load_N is not None and not (math.isfinite(load_N) and load_N > 0):
        raise ValueError(f"load_N = {load_N!r} N is outside the valid range (0, inf) N")
    with open(path_s, newline="", encoding="utf-8-sig") as fh:
        lines = list(enumerate(csv.reader(fh), start=1))
    # Drop blank and comment lines; keep line numbers for the messages.
    lines = [(i, row) for i, row in lines if row and any(c.strip() for c in row)]
    lines = [(i, row) for i, row in lines if not row[0].lstrip().startswith("#")]
    if not lines:
        raise _err(
            path_s,
            1,
            "1",
            "empty file: expected a header row naming the columns, e.g. 'slip,load_N,drawbar_N'",
        )
    hline, header, seen, measured = _header(path_s, lines, load_N)
    body = lines[1:]
    if not body:
        raise _err(path_s, hline, "1", "no data rows after the header")
    cols: dict[str, list[float]] = {seen[c]: [] for c in seen}
    for i, row in body:
        if len(row) != len(header):
            ci = min(len(row), len(header)) + 1
            raise _err(path_s, i, str(ci), f"{len(row)} cells, but the header has {len(header)} columns")
        for name, cell in zip(header, row, strict=True):
            value = _cell(path_s, i, header, name, cell, load_N)
            cols[name].append(value * _COLUMNS[name][1])
    # A σ column must cover every row where its quantity is measured.
    for q in measured:
        sname = _sigma_name(q)
        if sname not in seen:
            continue
        for (i, _), v, s in zip(body, cols[seen[q]], cols[seen[sname]], strict=True):
            if not math.isnan(v) and math.isnan(s):
                raise _err(
                    path_s,
                    i,
                    _col(header, seen[sname]),
                    f"empty sigma where {seen[q]} is measured (give sigma on every measured row or on none)",
                )
    n = len(body)
    arrays = {canon: np.asarray(cols[name], np.float64) for canon, name in seen.items()}
    load = arrays.get("load_N", np.full(n, float(load_N) if load_N is not None else math.nan))
    if not any(np.any(np.isfinite(arrays[q])) for q in measured):
        raise _err(path_s, body[0][0], _col(header, seen[measured[0]]), "no measured value in any row")
    data = WheelData.from_arrays(
        arrays["slip"],
        load,
        **{q: arrays[q] for q in measured},
        **{_sigma_name(q): arrays[_sigma_name(q)] for q in measured if _sigma_name(q) in arrays},
        source=path_s,
        slip_angle=arrays.get("slip_angle"),
    )
    wheels = {f: arrays[f] for f in WHEEL_COLUMNS if f in arrays}
    return dataclasses.replace(data, wheels=wheels) if wheels else data


def write_csv(data: WheelData, path: str | os.PathLike, *, comments: Sequence[str] = ()) -> None:
    """Write ``data`` in the format :func:`read_csv` reads (SI columns, empty = missing).

    Args:
        data: the rows.
        path: output file.
        comments: lines written first as ``# ...`` comments (provenance).
    """
    names = [
        "slip",
        *(("slip_angle_deg",) if data.slip_angle is not None else ()),
        "load_N",
        *data.quantities,
        *(_sigma_name(q) for q in data.quantities if q in data.sigma),
    ]
    columns = {"slip": data.slip, "load_N": data.load_N}
    if data.slip_angle is not None:
        columns["slip_angle_deg"] = np.rad2deg(data.slip_angle)
    columns.update(data.values)
    columns.update({_sigma_name(q): s for q, s in data.sigma.items()})
    with open(os.fspath(path), "w", newline="", encoding="utf-8") as fh:
        for c in comments:
            fh.write(f"# {c}\n")
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(names)
        for i in range(data.n_rows):
            w.writerow(["" if not np.isfinite(columns[k][i]) else repr(float(columns[k][i])) for k in names])
