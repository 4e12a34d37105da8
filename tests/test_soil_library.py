"""The published-soil library: every record builds a valid Soil, its SI values are the
published values converted (checked with this file's own unit table), assumed values are
declared, and the model runs on every soil with a flexible and a rigid wheel."""

from __future__ import annotations

import dataclasses
import doctest
import math

import jax
import numpy as np
import pytest
import robust_reference as ref

import jaxwheel as jw
from jaxwheel._params import soil_library as lib

# Independent unit table: factor from the published unit to the record's unit
# (SI, φ in degrees). Written here, not imported, so the conversion is checked.
TO_RECORD_UNITS = {
    "-": 1.0,
    "Pa": 1.0,
    "kPa": 1e3,
    "N/m^(n+1)": 1.0,
    "kN/m^(n+1)": 1e3,
    "N/m^(n+2)": 1.0,
    "kN/m^(n+2)": 1e3,
    "m": 1.0,
    "cm": 1e-2,
    "deg": 1.0,
}
# Which published units may describe which field (a k_c given in N/m^(n+2) is a slip).
UNITS_OF_FIELD = {
    "c": {"Pa", "kPa"},
    "phi_deg": {"deg"},
    "k_c": {"N/m^(n+1)", "kN/m^(n+1)"},
    "k_phi": {"N/m^(n+2)", "kN/m^(n+2)"},
    "n": {"-"},
    "k": {"m", "cm"},
    "lam": {"-"},
    "a_0": {"-"},
    "a_1": {"-"},
}
REQUIRED = ("wong_dry_sand", "lete_sand", "clayey_soil", "snow_us", "lunar_regolith_simulant")
NAMES = tuple(lib.SOILS)


def test_issue_soils_present():
    for name in REQUIRED:
        assert name in lib.SOILS
    assert jw.SOILS is lib.SOILS


@pytest.mark.parametrize("name", NAMES)
def test_entry_builds_valid_soil(name):
    rec = lib.SOILS[name]
    assert rec.name == name
    soil = rec.soil()
    assert isinstance(soil, jw.Soil)
    soil.validate()  # raises on a non-physical value
    assert math.isclose(float(soil.phi), rec.phi_deg * math.pi / 180.0, rel_tol=1e-15)
    preset = jw.soil_preset(name)
    for f in dataclasses.fields(jw.Soil):
        assert float(getattr(preset, f.name)) == float(getattr(soil, f.name))


def test_unknown_soil_names_the_library():
    with pytest.raises(ValueError, match="wong_dry_sand"):
        jw.soil_preset("quicksand")


@pytest.mark.parametrize("name", NAMES)
def test_every_field_published_or_assumed(name):
    rec = lib.SOILS[name]
    published = [f for f, _, _ in rec.published]
    assert len(published) == len(set(published)), "a field is published twice"
    assert set(published).isdisjoint(rec.assumed), "a field is both published and assumed"
    assert set(published) | set(rec.assumed) == set(lib.SOIL_FIELDS)
    assert rec.source.strip()
    if rec.assumed:
        # Each assumption is explained: its name and its value appear in the notes.
        for field in rec.assumed:
            assert f"{field} = {getattr(rec, field):g}" in rec.notes, field


@pytest.mark.parametrize("name", NAMES)
def test_published_values_convert_to_the_record(name):
    rec = lib.SOILS[name]
    assert rec.published
    for field, value, unit in rec.published:
        assert unit in UNITS_OF_FIELD[field], (field, unit)
        expected = value * TO_RECORD_UNITS[unit]
        assert math.isclose(getattr(rec, field), expected, rel_tol=1e-12), (field, value, unit)


def test_lete_sand_conversion_from_kN():
    """Wong prints LETE sand's k_φ as 5301 kN/m^(n+2) and k_c as 102 kN/m^(n+1)."""
    rec = lib.SOILS["lete_sand"]
    pub = {f: (v, u) for f, v, u in rec.published}
    assert pub["k_phi"] == (5301.0, "kN/m^(n+2)")
    assert pub["k_c"] == (102.0, "kN/m^(n+1)")
    assert pub["c"] == (1.3, "kPa")
    assert rec.k_phi == pytest.approx(5301.0 * 1000.0, rel=1e-15)
    assert rec.k_c == pytest.approx(102.0 * 1000.0, rel=1e-15)
    assert rec.c == pytest.approx(1.3 * 1000.0, rel=1e-15)


def test_lunar_soil_k_from_cm():
    rec = lib.SOILS["lunar_soil_nominal"]
    pub = {f: (v, u) for f, v, u in rec.published}
    assert pub["k"] == (1.8, "cm")
    assert rec.k == pytest.approx(0.018, rel=1e-15)


def test_seed_soil_is_the_ishigami_simulant_but_for_k():
    """The notes say the seed paper's Table 2 soil is Ishigami et al.'s simulant with k = 0.02 m."""
    a, b = lib.SOILS["paper"], lib.SOILS["lunar_regolith_simulant"]
    for f in ("c", "phi_deg", "k_c", "k_phi", "n", "a_0", "a_1"):
        assert getattr(a, f) == getattr(b, f), f
    assert (a.k, b.k) == (0.02, 0.036)
    seed = jw.paper_soil()
    for f in dataclasses.fields(jw.Soil):
        assert float(getattr(seed, f.name)) == pytest.approx(float(getattr(a.soil(), f.name)), rel=1e-15)


@pytest.mark.parametrize("name", NAMES)
def test_units_plausible(name):
    """Order-of-magnitude checks that catch a missed kN → N or kPa → Pa conversion."""
    rec = lib.SOILS[name]
    b = 0.1
    modulus = rec.k_c / b + rec.k_phi
    assert modulus > 0.0
    # Bekker plate pressure at 2 cm sinkage: from soft snow (~0.5 kPa) to clay (~1 MPa).
    p = modulus * 0.02**rec.n
    assert 100.0 < p < 5e6, p
    assert 0.0 <= rec.c < 1e5
    assert 5.0 < rec.phi_deg < 50.0
    assert 1e-3 <= rec.k <= 0.1
    assert 0.0 < rec.n <= 2.0


def test_markdown_table_lists_every_soil_with_marks():
    text = lib.soil_table_markdown()
    rows = [line for line in text.splitlines() if line.startswith("| `")]
    assert len(rows) == len(lib.SOILS)
    header = text.splitlines()[0]
    n_cols = header.count("|")
    columns = ("n", "k_c", "k_phi", "c", "phi_deg", "k", "lam", "a_0", "a_1")
    for row, (name, rec) in zip(rows, lib.SOILS.items(), strict=True):
        assert row.count("|") == n_cols
        cells = [c.strip() for c in row.strip("|").split("|")]
        assert cells[0] == f"`{name}`"
        for cell, field in zip(cells[1:10], columns, strict=True):
            assumed = field in rec.assumed
            assert cell.endswith("*") == assumed, (name, field, cell)
            assert float(cell.rstrip("*")) == pytest.approx(getattr(rec, field), rel=1e-5)
        assert cells[10] == rec.source.replace("|", "/")
    assert "assumed" in text.splitlines()[-1]


def test_module_doctests():
    result = doctest.testmod(lib, verbose=False)
    assert result.attempted > 0 and result.failed == 0


# --- the model on every soil: one jitted evaluation per wheel kind, all soils batched ---


@pytest.fixture(scope="module")
def library_results():
    soils = [lib.SOILS[n].soil() for n in NAMES]
    batch = jax.tree_util.tree_map(lambda *xs: np.array(xs, dtype=np.float64), *soils)
    load = jw.Load(W=5.0 * 9.81)
    wheels = {"flexible": jw.paper_wheel(5000.0), "rigid": jw.Wheel.rigid_wheel(D=0.2, b=0.1)}
    return load, {kind: jw.performance(batch, w, load, 0.2) for kind, w in wheels.items()}


# Stiff clays with small n (heavy/lean clay, n <= 0.2) have rut depths ~1e-20 m, below the
# float64 resolution of z; the dynamic solve works in the rut depth itself, and the balance
# is checked below like every other lane. F_z by the independent quadrature against W,
# relative to the section forces: measured at most 2.9e-8 (heavy clay, rigid wheel).
FZ_TOL = 1e-7
_LANES = [pytest.param(name, kind, id=f"{name}-{kind}") for kind in ("flexible", "rigid") for name in NAMES]


@pytest.mark.parametrize("name, kind", _LANES)
def test_performance_on_every_soil_is_finite_or_flagged(library_results, name, kind):
    """Slip 0.2, the seed paper's 5000 Pa wheel and a rigid wheel, W = 5 kg × 9.81."""
    load, results = library_results
    p = results[kind]
    assert p.z.shape == (len(NAMES),)
    i = NAMES.index(name)
    lane = jax.tree_util.tree_map(lambda x: x[i], p)
    values = [float(getattr(lane, f)) for f in ("z", "Fz", "H", "R", "DP", "T", "eta")]
    if kind == "rigid":
        assert bool(lane.validity.rigid)
    if bool(lane.valid):
        assert all(math.isfinite(v) for v in values), values
        # Independent of the solver: F_z at its θ_f by adaptive quadrature of eq 13
        # (tests/robust_reference.py), relative to the section forces, against W.
        soil = lib.SOILS[name].soil()
        soil_t = tuple(float(getattr(soil, k)) for k in ("c", "phi", "k_c", "k_phi", "n", "k"))
        st = lane.static
        Fz = ref.vertical_force_quad(
            float(lane.theta_f), soil_t, float(soil.lam), float(soil.a_0), float(soil.a_1), 0.2, 0.1,
            float(st.theta_t), float(st.delta_t), float(st.l_t), 0.2, rut=float(lane.z_flat),
        )  # fmt: skip
        sec = lane.sections
        scale = max(sum(abs(float(x)) for x in (sec.Fz_front, sec.Fz_flat, sec.Fz_rear)), load.W)
        assert abs(Fz - load.W) <= FZ_TOL * scale, (Fz, float(lane.Fz))
    else:
        assert lane.validity.reasons(), "invalid without a reason"
        if not all(math.isfinite(v) for v in values):
            # NaN only where the flags say that no equilibrium exists.
            assert not (bool(lane.validity.static_equilibrium) and bool(lane.validity.dynamic_equilibrium))


def test_seed_soil_cases_are_valid(library_results):
    _, results = library_results
    i = NAMES.index("paper")
    assert bool(results["flexible"].valid[i]) and bool(results["rigid"].valid[i])
