"""Edges a new user finds: each gives a clear error or an honest flag."""

from __future__ import annotations

import math

import numpy as np
import pytest

import jaxwheel as jw


def test_deformable_height_deeper_than_the_radius_is_refused():
    with pytest.raises(ValueError, match=r"Wheel\.h/r .* = 2\.0 is outside the valid range \[0, 1\]"):
        jw.Wheel(D=0.2, b=0.1, P_w=5000.0, h=0.2)
    jw.Wheel.rigid_wheel(D=0.05, b=0.02)  # h does not enter a rigid wheel's model


def test_empty_slip_vector_is_refused(paper):
    soil, wheels, load = paper
    with pytest.raises(ValueError, match="non-empty 1-D vector, got shape \\(0,\\)"):
        jw.sweep(soil, wheels[2], load, np.zeros(0))


@pytest.mark.parametrize("slip", ["0.2", ["0.1", "0.2"], np.array(["0.2"])])
def test_slip_given_as_text_is_refused(paper, slip):
    soil, wheels, load = paper
    with pytest.raises(TypeError, match="slip = .* must be a number or an array of numbers, not text"):
        jw.performance(soil, wheels[2], load, slip)


def test_outside_the_tested_domain_is_flagged_not_hidden(paper):
    """φ = 89.9° is a valid friction angle of the equations (tan φ finite) but no published
    soil and no test: the result says so (information), and names the reason."""
    soil, wheels, load = paper
    inside = jw.performance(soil, wheels[2], load, 0.3)
    assert bool(inside.validity.in_tested_domain) and inside.validity.reasons() == []
    steep = jw.performance(soil.replace(phi=math.radians(89.9)), wheels[2], load, 0.3)
    assert not bool(steep.validity.in_tested_domain)
    assert steep.validity.codes() == ["in_tested_domain"]
    assert float(steep.DP) > 10 * float(load.W)  # what the equations give there


#: Tested-domain rows of quantities the valid-range table bounds only through their parts:
#: b/D ∈ (0, ∞) follows from the rows D ∈ (0, ∞) and b ∈ (0, ∞).
DERIVED_VALID = {("Wheel", "b/D"): ((("Wheel", "D"), ("Wheel", "b")), 0.0, math.inf)}


def test_tested_domain_rows_are_inside_the_valid_ranges():
    """Every tested-domain row names a quantity of the valid-range table, or a ratio of two
    of them (listed in DERIVED_VALID), with an interval inside the valid one (the tested
    domain is a subset of the valid domain)."""
    valid = {(r.owner, r.name): r for r in jw.PARAMETER_RANGES}
    missing = set()
    for row in jw.TESTED_DOMAIN:
        key = (row.owner, row.name)
        if key in valid:
            lo, hi = valid[key].lo, valid[key].hi
        else:
            missing.add(key)
            parts, lo, hi = DERIVED_VALID[key]
            assert all(p in valid and valid[p].lo == 0.0 and valid[p].hi == math.inf for p in parts)
        assert lo <= row.lo and row.hi <= hi, row.name
    assert missing == set(DERIVED_VALID)  # no row left unchecked, no stale exemption
