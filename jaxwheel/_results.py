"""One vocabulary of outcomes: the codes, short labels and messages of every flag.

optimistix keeps its result codes and their messages in one table (``RESULTS``) used by
every solver; here :data:`REASONS` plays that part for the model's validity flags, the
optimiser's constraints and the fit's row notes. Results carry boolean flags
(:class:`jaxwheel.Validity`); text is made from these codes at the edge (reports, CLI,
CSV), so the same condition reads the same everywhere.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping


@dataclasses.dataclass(frozen=True)
class Reason:
    """An outcome the model, the optimiser or the fit reports.

    Attributes:
        code: stable identifier (also the constraint name where one exists).
        label: a few words, for tables and CSV cells.
        message: one sentence, for reports and error lines.
        fault: True when the number it flags is not valid (False: information only).
    """

    code: str
    label: str
    message: str
    fault: bool = True


_ALL = (
    Reason(
        "static_infeasible_rigid",
        "no static equilibrium",
        "no static equilibrium: as a rigid wheel it would sink to its axle (z0 >= r)",
    ),
    Reason(
        "static_infeasible",
        "no static equilibrium",
        "no static equilibrium: the wheel cannot carry the load with its static sinkage "
        "above the axle (see StaticState.max_load)",
    ),
    Reason(
        "dynamic_not_found",
        "no dynamic sinkage in range",
        "no dynamic equilibrium in the sinkage range searched: z <= r (below the axle) for the "
        "seed model, z <= D (the wheel buried to its top) for the 3-D model (ModelOptions.lateral set)",
    ),
    Reason(
        "bottomed_out", "bottomed out", "bottomed out: deflection delta_t exceeds the deformable height h"
    ),
    Reason(
        "eta_exceeds_one",
        "eta > 1",
        "eta > 1: power balance violated (torque option 'paper', see docs/model.md)",
    ),
    Reason("slip_out_of_range", "slip outside [-1, 1]", "slip outside [-1, 1]"),
    Reason(
        "params_out_of_range",
        "parameter out of range",
        "a soil, wheel or load parameter is outside its valid range (traced input)",
    ),
    Reason(
        "slip_angle_out_of_range",
        "slip angle outside [-90, 90] deg",
        "slip angle outside [-pi/2, pi/2] rad (traced input)",
    ),
    Reason(
        "outside_tested_domain",
        "outside the tested domain",
        "an input lies outside the domain the tests cover (jaxwheel.TESTED_DOMAIN, docs/model.md)",
        fault=False,
    ),
    Reason(
        "eta_undefined",
        "eta undefined (T <= 0)",
        "no axle power (T <= 0): tractive efficiency undefined",
        fault=False,
    ),
    Reason(
        "braking",
        "braking: eta not applicable",
        "braking slip: tractive efficiency not applicable",
        fault=False,
    ),
    Reason(
        "drawbar_unreachable",
        "drawbar pull not reached",
        "required drawbar pull not reached for any slip <= 1",
    ),
    Reason("objective_undefined", "objective undefined", "the model gives no objective value"),
    Reason(
        "rigid_cut",
        "rigid cut",
        "rigid cut (theta_t = 0.5 deg): the model switches to the rigid wheel here",
        fault=False,
    ),
)

#: Every reason by code.
REASONS: Mapping[str, Reason] = {r.code: r for r in _ALL}


def reason_codes(flags: Mapping[str, bool]) -> list[str]:
    """The codes explaining one result, from its :class:`Validity` flags (by field name).

    A failed static equilibrium is the root cause: the dynamic solve is then not
    reported separately. ``eta_undefined`` and ``braking`` (information) come last. Flags that a record does
    not keep count as good (``rigid`` as False: both static codes share one label).
    """
    out = []
    if not flags["static_feasible"]:
        out.append("static_infeasible_rigid" if flags.get("rigid", False) else "static_infeasible")
    elif not flags["dynamic_found"]:
        out.append("dynamic_not_found")
    if flags["bottomed_out"]:
        out.append("bottomed_out")
    if flags["eta_exceeds_one"]:
        out.append("eta_exceeds_one")
    if not flags.get("slip_in_range", True):
        out.append("slip_out_of_range")
    if not flags.get("params_in_range", True):
        out.append("params_out_of_range")
    if not flags.get("slip_angle_in_range", True):
        out.append("slip_angle_out_of_range")
    if not flags.get("in_tested_domain", True):
        out.append("outside_tested_domain")
    if flags.get("eta_undefined", False):
        out.append("eta_undefined")
    if flags["braking"]:
        out.append("braking")
    return out


def messages(codes: list[str]) -> list[str]:
    """The sentences for ``codes``."""
    return [REASONS[c].message for c in codes]


def labels(codes: list[str]) -> list[str]:
    """The short labels for ``codes``."""
    return [REASONS[c].label for c in codes]
