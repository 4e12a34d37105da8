"""``jaxwheel sweep``'s outputs: the ``jaxwheel-sweep/2`` record, its table and CSV.

The quantity names are ``jaxwheel predict``'s: ``drawbar_N`` [N], ``torque_Nm`` [N·m],
``sinkage_m`` [m], ``lateral_N`` [N] (3-D), and ``eta`` [-]; ``valid`` and ``reasons``
(the codes of :data:`jaxwheel.REASONS`) per point. Lists are indexed [slip], or
[slip_angle][slip] with ``--slip-angles``.
"""

from __future__ import annotations

import csv
import json
import math
import os

import numpy as np

import jaxwheel as jw

from ._case import describe_wheel, readings_record, wheel_record

#: Record name -> the :class:`jaxwheel.Performance` field.
QUANTITIES = {"drawbar_N": "DP", "torque_Nm": "T", "eta": "eta", "sinkage_m": "z", "lateral_N": "Fy"}
SCHEMA = "jaxwheel-sweep/2"


def _reasons(flags: dict, index) -> list[str]:
    return jw.reason_codes({k: bool(v[index]) for k, v in flags.items()})


def _nested(a: np.ndarray):
    return jw.json_ready(np.asarray(a).tolist())


def sweep_record(sc, lc, options, wheels, slips, betas, res, rover) -> dict:
    """The ``jaxwheel-sweep/2`` record (JSON-ready)."""
    names = [q for q in QUANTITIES if q != "lateral_N" or betas is not None]
    results = []
    for i, w in enumerate(wheels):
        flags = {k: v[i] for k, v in res["flags"].items()}
        reasons = np.empty(res["valid"][i].shape, dtype=object)
        for index in np.ndindex(reasons.shape):
            reasons[index] = _reasons(flags, index)
        entry = {"wheel": wheel_record(w)}
        entry.update({q: _nested(res[q][i]) for q in names})
        entry["valid"] = np.asarray(res["valid"][i]).tolist()
        entry["reasons"] = reasons.tolist()
        if rover is not None:
            entry["rover"] = rover[i]
        results.append(entry)
    record = {
        "schema": SCHEMA,
        "case": {
            "soil": sc.record,
            "load": lc.record,
            "readings": readings_record(options),
            "model_options": options.as_dict(),
        },
        "slip": [float(s) for s in slips],
    }
    if betas is not None:
        record["slip_angle_deg"] = [float(math.degrees(b)) for b in betas]
    record["units"] = {
        "drawbar_N": "N",
        "torque_Nm": "N m",
        "eta": "-",
        "sinkage_m": "m",
        "lateral_N": "N",
        "energy_J_per_m": "J/m",
        "steepest_slope_deg": "deg",
    }
    record["results"] = results
    return jw.json_ready(record)


def _point(res: dict, a: int | None, j: int):
    """The value of quantity q at slip j (slip angle a, None without angles)."""
    return lambda q: res[q][j] if a is None else res[q][a][j]


def _f(x, spec: str) -> str:
    width = int(spec.split(".")[0] or 0)
    return "-".rjust(width) if x is None else format(x, spec)


def _rover_line(r: dict) -> str:
    slope = r["steepest_slope_deg"]
    slope_s = "none (DP < 0 on flat ground)" if slope is None else f"{slope:.2f} deg"
    if not r["reachable"]:
        op = f"DP_req = {r['drawbar_required_N']:.4g} N not reached at slip <= 1"
    else:
        op = (
            f"operating slip {r['operating_slip']:.4f} at DP_req = {r['drawbar_required_N']:.4g} N "
            f"(eta {_f(r['eta'], '.4f')}, torque {_f(r['torque_Nm'], '.4g')} N m), "
            f"energy {_f(r['energy_J_per_m'], '.5g')} J/m"
        )
    return f"  rover: {op}; steepest slope at slip <= {r['max_slip']:g}: {slope_s}"


def print_table(record: dict) -> None:
    """The sweep as text: the case, then per wheel a block over slip (per slip angle)."""
    from jaxwheel import optimize as opt

    case = record["case"]
    soil = case["soil"].get("name") or case["soil"].get("file")
    r = case["readings"]
    load = case["load"]
    text = (
        f"rover {load['rover_mass_kg']:g} kg on {load['wheels']} wheels, slope {load['slope_deg']:g} deg"
        if "wheels" in load
        else f"{load['mass_kg']:g} kg per wheel"
    )
    print(
        f"jaxwheel sweep: soil {soil}, {text}, g = {load['gravity_m_s2']:g} m/s^2: W = {load['W_N']:.6g} N, "
        f"DP_req = {load['drawbar_required_N']:.6g} N per wheel; readings {r['name']} "
        f"(torque {r['torque']}, braking {r['braking']})"
    )
    angles = record.get("slip_angle_deg")
    for k, res in enumerate(record["results"]):
        print(f"wheel {k + 1}: {describe_wheel(opt.wheel_from_json(res['wheel']))}")
        for a, angle in enumerate(angles or [None]):
            if angle is not None:
                print(f"  slip angle {angle:g} deg")
            print(f"  {'slip':>7} {'DP [N]':>10} {'T [N m]':>10} {'eta':>8} {'z [mm]':>8}  valid")
            for j, s in enumerate(record["slip"]):
                at = _point(res, a if angle is not None else None, j)
                z = at("sinkage_m")
                ok = at("valid")
                why = "yes" if ok else "no: " + ", ".join(at("reasons"))
                print(
                    f"  {s:7.3f} {_f(at('drawbar_N'), '10.4f')} {_f(at('torque_Nm'), '10.4f')} "
                    f"{_f(at('eta'), '8.4f')} {_f(None if z is None else 1e3 * z, '8.2f')}  {why}"
                )
        if "rover" in res:
            print(_rover_line(res["rover"]))


def write_json(path: str, record: dict) -> None:
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(json.dumps(record, indent=1, allow_nan=False) + "\n")
    print(f"wrote {path}")


def write_csv(path: str, record: dict) -> None:
    """One row per wheel, slip angle and slip; the wheel columns are ``jaxwheel fit``'s
    (``D_m``, ``b_m``, ``pressure_Pa``), so a sweep reads back as test data."""
    names = [q for q in QUANTITIES if q in record["results"][0]]
    angles = record.get("slip_angle_deg")
    cols = (
        [
            "wheel",
            "D_m",
            "b_m",
            "pressure_Pa",
            "h_m",
            "k_e",
            "rigid",
            "grousers",
            "grouser_height_m",
            "load_N",
        ]
        + (["slip_angle_deg"] if angles else [])
        + ["slip", *names, "valid", "reasons"]
    )
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w", newline="", encoding="utf-8") as fh:
        out = csv.writer(fh)
        out.writerow(cols)
        W = record["case"]["load"]["W_N"]
        for k, res in enumerate(record["results"]):
            w = res["wheel"]
            head = [
                k + 1,
                w["D"],
                w["b"],
                "" if w["rigid"] else w["P_w"],
                w.get("h", ""),
                w.get("k_e", ""),
                int(w["rigid"]),
                w["grouser_count"],
                w["grouser_height"],
                W,
            ]
            for a, angle in enumerate(angles or [None]):
                for j, s in enumerate(record["slip"]):
                    at = _point(res, a if angle is not None else None, j)
                    vals = ["" if at(q) is None else repr(at(q)) for q in names]
                    row = (
                        head
                        + ([angle] if angles else [])
                        + [s, *vals, int(at("valid")), " ".join(at("reasons"))]
                    )
                    out.writerow(row)
    print(f"wrote {path}")
