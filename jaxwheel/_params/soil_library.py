"""Published soils, SI units, each with its source beside the values.

Every :class:`SoilRecord` keeps two things apart:

* ``published``: the values exactly as the source prints them, with the source's own
  units (e.g. ``("k_phi", 5301.0, "kN/m^(n+2)")``). These are what was checked against
  the reproductions named in ``notes``.
* the SI fields (``c`` [Pa], ``k_c`` [N/m^(n+1)], ``k_phi`` [N/m^(n+2)], ``k`` [m]; only
  ``phi_deg`` stays in degrees): the published values converted at this boundary
  (kN/m^(n+1) → ×1e3 N/m^(n+1), kN/m^(n+2) → ×1e3 N/m^(n+2), kPa → ×1e3 Pa, cm → ×1e-2 m).

Fields that the source does not give are listed in ``assumed``; their values are
modelling choices, explained in ``notes``, not published data. The Bekker tables
(Wong's Table 2.3) give n, k_c, k_φ, c, φ only; the shear modulus k, the rebound ratio
λ and the stress-peak parameters a_0, a_1 then come from the defaults below.

Assumed defaults (used wherever a source is silent):

* λ = 0.1 and a_0 = 0.4, a_1 = 0.15: the seed paper's Table 2 values. The seed paper
  (after eq 8) says a_0 ≈ 0.4 and 0 ≤ a_1 ≤ 0.3 are "generally assumed". Wong & Reece
  (1967) used c_1 = 0.43, c_2 = 0.32 (compact sand) and 0.18, 0.32 (loose sand) in
  θ_m = (c_1 + c_2 s) θ_f, as reproduced in jcmadsen/pyTerramechanics (plot_WongReece.py)
  and melanz/wheel-soil (0.43, 0.32); those are fits to their sands and wheels, not soil
  constants, so they are not carried over to other soils.
* k (Janosi–Hanamoto shear modulus): chosen per soil type and stated in each record.

Reference: J. Y. Wong, *Theory of Ground Vehicles*, 4th ed., Wiley, 2008, Table 2.3
(Bekker-model terrain values; "Table 2.3" is the number two reproductions cite). The
book itself was not available here; its values were checked against independent public
reproductions, named in each record's ``notes``.
"""

from __future__ import annotations

import dataclasses
import math

from .soil import Soil

#: Fields of :class:`Soil` a record must account for (published or assumed).
SOIL_FIELDS: tuple[str, ...] = ("c", "phi_deg", "k_c", "k_phi", "n", "k", "lam", "a_0", "a_1")


@dataclasses.dataclass(frozen=True)
class SoilRecord:
    """One published soil. SI units except ``phi_deg`` (degrees); ``source`` cites it.

    Attributes:
        name: library key.
        c: cohesion [Pa].
        phi_deg: internal friction angle [deg].
        k_c: cohesive Bekker modulus [N/m^(n+1)].
        k_phi: frictional Bekker modulus [N/m^(n+2)].
        n: sinkage exponent [-].
        k: shear deformation modulus [m].
        lam: rebound ratio λ of the rear exit angle [-].
        a_0, a_1: stress-peak parameters of θ_m = (a_0 + a_1 s) θ_f [-].
        source: publication (author, year, title, table).
        notes: where the values were verified, disagreements, and why each assumed
            value was chosen.
        published: ``(field, value, unit)`` triples exactly as the source prints them.
        assumed: fields whose value is a modelling choice, not published.
    """

    name: str
    c: float
    phi_deg: float
    k_c: float
    k_phi: float
    n: float
    k: float
    lam: float
    a_0: float
    a_1: float
    source: str
    notes: str = ""
    published: tuple[tuple[str, float, str], ...] = ()
    assumed: tuple[str, ...] = ()

    def soil(self) -> Soil:
        """The :class:`Soil` of this record (φ converted to radians)."""
        return Soil(
            c=self.c,
            phi=math.radians(self.phi_deg),
            k_c=self.k_c,
            k_phi=self.k_phi,
            n=self.n,
            k=self.k,
            lam=self.lam,
            a_0=self.a_0,
            a_1=self.a_1,
        )


# Public reproductions of Wong's Table 2.3 that the Wong entries were checked against.
# (The code-search index returns these files without naming every repository; they are
# identified by what they contain. Each record says which of them hold its row.)
_WONG_SOURCE = (
    "J. Y. Wong (2008), Theory of Ground Vehicles, 4th ed., Wiley, Table 2.3 "
    "(terrain values compiled by Wong)"
)
_R_PYCHRONO = (
    "[R1] a PyChrono script defining Soil_Params(terrain_id) with 23 terrains, each 'from "
    '"Theory of Ground Vehicles", Wong et al., 2008\' (n, k_c, k_phi, c, phi; its K is its own)'
)
_R_WONGLIST = (
    "[R2] a Python soil list whose source string is 'Wong, Theory of Ground Vehicles, "
    "Table 2.3 (Bekker values); K: Wong's typical shear moduli'"
)
_R_PRESETS = (
    "[R3] a Python SOIL_PRESETS dict citing 'Wong, Theory of Ground Vehicles (4th ed., 2008), "
    "Table 2.3' (k_c, k_phi, n only)"
)
_R_GAZEBO = (
    "[R4] a Gazebo plugin apply_single_wheel_terramechanic_model.cpp, rows 'from Ding et al. (2015), table I'"
)
_R_JS = (
    "[R5] a JavaScript SOILS table citing Wong, Terramechanics and Off-Road Vehicle "
    "Engineering, 2nd ed. (2009)"
)
_R_CHRONO = (
    "[R6] projectchrono/chrono C++ vehicle tests and demos (WVP soft-soil traction test: "
    "'LETE sand' and 'loose sand')"
)


def _checked(*refs: str) -> str:
    return "Verified against public reproductions: " + "; ".join(refs) + "."


_ASSUMED_DEFAULTS = (
    "Assumed, not in the source: lam = 0.1, a_0 = 0.4, a_1 = 0.15 (the seed paper's "
    "Table 2 values; see the module docstring)."
)


def _wong(
    name: str,
    label: str,
    *,
    published: tuple[float, float, float, float, float],
    n: float,
    k_c: float,
    k_phi: float,
    c: float,
    phi_deg: float,
    k: float,
    k_reason: str,
    check: str,
) -> SoilRecord:
    """A row of Wong's Table 2.3.

    ``published`` is the row as printed, (n, k_c [kN/m^(n+1)], k_φ [kN/m^(n+2)],
    c [kPa], φ [deg]); the SI values are written out separately (not computed from it),
    so the test that converts one into the other catches a transcription slip.
    """
    pn, pkc, pkphi, pc, pphi = published
    return SoilRecord(
        name=name,
        c=c,
        phi_deg=phi_deg,
        k_c=k_c,
        k_phi=k_phi,
        n=n,
        k=k,
        lam=0.1,
        a_0=0.4,
        a_1=0.15,
        source=f"{_WONG_SOURCE}: {label}.",
        notes=f"{check} Table 2.3 gives n, k_c, k_phi, c, phi only. k = {k:g} m is assumed: "
        f"{k_reason} {_ASSUMED_DEFAULTS}",
        published=(
            ("n", pn, "-"),
            ("k_c", pkc, "kN/m^(n+1)"),
            ("k_phi", pkphi, "kN/m^(n+2)"),
            ("c", pc, "kPa"),
            ("phi_deg", pphi, "deg"),
        ),
        assumed=("k", "lam", "a_0", "a_1"),
    )


SOILS: dict[str, SoilRecord] = {
    "paper": SoilRecord(
        name="paper",
        c=800.0,
        phi_deg=37.2,
        k_c=1.37e3,
        k_phi=8.14e5,
        n=1.0,
        k=0.02,
        lam=0.1,
        a_0=0.4,
        a_1=0.15,
        source="Seed paper, 'Modeling of Flexible and Rigid Wheels for Exploration Rover on "
        "Rough Terrain', Table 2 (values as printed).",
        notes="All nine values are printed in the seed paper's Table 2. c, phi, k_c, k_phi, "
        "n, a_0, a_1 coincide with the lunar regolith simulant of Ishigami et al. (2007) "
        "(entry 'lunar_regolith_simulant'); the seed paper's k = 0.02 m and lam = 0.1 differ "
        "from the k_x(beta = 0) = 0.036 m attributed to Ishigami et al.",
        published=(
            ("c", 800.0, "Pa"),
            ("phi_deg", 37.2, "deg"),
            ("k_c", 1.37e3, "N/m^(n+1)"),
            ("k_phi", 8.14e5, "N/m^(n+2)"),
            ("n", 1.0, "-"),
            ("k", 0.02, "m"),
            ("lam", 0.1, "-"),
            ("a_0", 0.4, "-"),
            ("a_1", 0.15, "-"),
        ),
        assumed=(),
    ),
    "wong_dry_sand": _wong(
        "wong_dry_sand",
        "dry sand (Land Locomotion Laboratory, LLL)",
        published=(1.1, 0.99, 1528.43, 1.04, 28.0),
        n=1.1,
        k_c=990.0,
        k_phi=1_528_430.0,
        c=1040.0,
        phi_deg=28.0,
        k=0.025,
        k_reason="the loose-sand end of the 10-25 mm range quoted for sand in R4 ('10: firm "
        "sand - 25: loose sand'); R2, R5 and R6 use 0.025 m for this soil, R1 and R4 0.02 and "
        "0.01 m.",
        check=_checked(_R_PYCHRONO, _R_WONGLIST, _R_PRESETS, _R_GAZEBO, _R_JS, _R_CHRONO)
        + " All agree on the five values (R4 'Dry_sand', R6 'loose sand').",
    ),
    "lete_sand": _wong(
        "lete_sand",
        "LETE sand (Wong)",
        published=(0.79, 102.0, 5301.0, 1.3, 31.1),
        n=0.79,
        k_c=102_000.0,
        k_phi=5_301_000.0,
        c=1300.0,
        phi_deg=31.1,
        k=0.012,
        k_reason="the value Project Chrono pairs with LETE sand in its vehicle demos "
        "('Deformable terrain properties (LETE sand)', K = 1.2e-2 m; not checked against a "
        "publication).",
        check=_checked(_R_PYCHRONO, _R_CHRONO)
        + " Sources disagree on n: the PyChrono table gives 0.79, while the projectchrono/chrono "
        "C++ vehicle demos and tests ('Deformable terrain properties (LETE sand)': Kphi 5301e3, "
        "Kc 102e3, n 0.793, c 1.3e3, phi 31.1) use n = 0.793. 0.79 is kept as the table value; "
        "k_c, k_phi, c, phi agree in all reproductions.",
    ),
    "sandy_loam": _wong(
        "sandy_loam",
        "sandy loam, 15% moisture (LLL)",
        published=(0.7, 5.27, 1515.04, 1.72, 29.0),
        n=0.7,
        k_c=5270.0,
        k_phi=1_515_040.0,
        c=1720.0,
        phi_deg=29.0,
        k=0.025,
        k_reason="as for dry sand (loose granular soil, 2.5 cm); R2 uses 0.025 m, R1 0.02 m.",
        check=_checked(_R_PYCHRONO, _R_WONGLIST, _R_PRESETS)
        + " n, k_c, k_phi also in a MATLAB drive-wheel analysis ('sandy loam #2', n 0.7, "
        "k_c 5270, k_phi 1515040); one reproduction mislabels this row 'LETE sandy loam'.",
    ),
    "sandy_loam_michigan": _wong(
        "sandy_loam_michigan",
        "sandy loam, 11% moisture (Michigan; Strong, Buchele)",
        published=(0.9, 52.53, 1127.97, 4.83, 20.0),
        n=0.9,
        k_c=52_530.0,
        k_phi=1_127_970.0,
        c=4830.0,
        phi_deg=20.0,
        k=0.025,
        k_reason="as for the other sandy loam; R5 uses 0.025 m, R1 0.02 m.",
        check=_checked(_R_PYCHRONO, _R_JS) + " (R5 row 'Sandy loam (Michigan)').",
    ),
    "clayey_soil": _wong(
        "clayey_soil",
        "clayey soil, 38% moisture (Thailand)",
        published=(0.5, 13.19, 692.15, 4.14, 13.0),
        n=0.5,
        k_c=13_190.0,
        k_phi=692_150.0,
        c=4140.0,
        phi_deg=13.0,
        k=0.01,
        k_reason="reproductions differ (0.006 m in R4, 0.010 m in R2 and R5, 0.02 m in R1); "
        "0.01 m is taken as a middle value for a moist clay that is not at maximum compaction.",
        check=_checked(_R_PYCHRONO, _R_WONGLIST, _R_PRESETS, _R_GAZEBO, _R_JS) + " (R4 row 'Clay').",
    ),
    "heavy_clay": _wong(
        "heavy_clay",
        "heavy clay, 25% moisture (WES)",
        published=(0.13, 12.70, 1555.95, 68.95, 34.0),
        n=0.13,
        k_c=12_700.0,
        k_phi=1_555_950.0,
        c=68_950.0,
        phi_deg=34.0,
        k=0.006,
        k_reason="0.6 cm, the value both R1 and R2 pair with this row.",
        check=_checked(_R_PYCHRONO, _R_WONGLIST),
    ),
    "lean_clay": _wong(
        "lean_clay",
        "lean clay, 22% moisture (WES)",
        published=(0.2, 16.43, 1724.69, 68.95, 20.0),
        n=0.2,
        k_c=16_430.0,
        k_phi=1_724_690.0,
        c=68_950.0,
        phi_deg=20.0,
        k=0.006,
        k_reason="0.6 cm, the value both R1 and R2 pair with this row.",
        check=_checked(_R_PYCHRONO, _R_WONGLIST),
    ),
    "snow_us": _wong(
        "snow_us",
        "snow (U.S.)",
        published=(1.6, 4.37, 196.72, 1.03, 19.7),
        n=1.6,
        k_c=4370.0,
        k_phi=196_720.0,
        c=1030.0,
        phi_deg=19.7,
        k=0.03,
        k_reason="R1's value for snow; R2 uses 0.04 m. No published K for this snow was found.",
        check=_checked(_R_PYCHRONO, _R_WONGLIST),
    ),
    "lunar_regolith_simulant": SoilRecord(
        name="lunar_regolith_simulant",
        c=800.0,
        phi_deg=37.2,
        k_c=1.37e3,
        k_phi=8.14e5,
        n=1.0,
        k=0.036,
        lam=0.1,
        a_0=0.40,
        a_1=0.15,
        source="G. Ishigami, A. Miwa, K. Nagatani, K. Yoshida (2007), 'Terramechanics-based "
        "model for steering maneuver of planetary exploration rovers on loose soil', Journal "
        "of Field Robotics, soil-parameter table (lunar regolith simulant).",
        notes="Verified against two independent implementations of Ishigami et al.: "
        "nealseegmiller/wmrde MATLAB/demo/model/wgcParams.m (case 'ishigamiWgc': c 0.8 kPa, "
        "phi 37.2 deg, k_c 1.37e3, k_phi 8.14e5, n 1.0, a_0 0.4, a_1 0.15, and the commented "
        "'%Ishigami' k_x = 0.043 beta + 0.036, k_y = 0.020 beta + 0.013 [m]; the model is "
        "MATLAB/wheelgroundcontact/ishigamiWgc.m, 'ref. Ishigami et al., Terramechanics-based "
        "model for steering maneuver ...') and mmbaxter484/Mars-Terrain-Simulator "
        "terramechanics_model.m ('Lunar Simulant': the same values, k_x = 0.043 beta + 0.036, "
        "k_y = 0.02); a third Python script 'as described by Ishigami' agrees on c, phi, k_c, "
        "k_phi, n, a_0, a_1. The paper's own table was not available. k = 0.036 m is the "
        "longitudinal modulus k_x at slip angle beta = 0 (published as a function of beta). "
        "The seed paper's Table 2 uses the same c, phi, k_c, k_phi, n, a_0, a_1 but k = 0.02 m. "
        "Assumed, not verified: lam = 0.1 (the seed paper's value; the two implementations use "
        "a wheel sinkage ratio of 0.9 and 1.0 and disagree).",
        published=(
            ("c", 0.8, "kPa"),
            ("phi_deg", 37.2, "deg"),
            ("k_c", 1.37e3, "N/m^(n+1)"),
            ("k_phi", 8.14e5, "N/m^(n+2)"),
            ("n", 1.0, "-"),
            ("k", 0.036, "m"),
            ("a_0", 0.40, "-"),
            ("a_1", 0.15, "-"),
        ),
        assumed=("lam",),
    ),
    "lunar_soil_nominal": SoilRecord(
        name="lunar_soil_nominal",
        c=170.0,
        phi_deg=35.0,
        k_c=1.4e3,
        k_phi=820e3,
        n=1.0,
        k=0.018,
        lam=0.1,
        a_0=0.4,
        a_1=0.15,
        source="Apollo-era nominal lunar soil used for Lunar Roving Vehicle mobility analysis "
        "(attributed to Bekker and Costes et al.), as tabulated by Ding et al. (2015), "
        "Table I ('Lunar soil').",
        notes="Verified against: a Gazebo terramechanics plugin "
        "(apply_single_wheel_terramechanic_model.cpp, 'Lunar_soil', 'from Ding et al. (2015), "
        "table I': k_c 1.4e3, k_phi 820e3, n 1.0, c 0.17e3 (range 0.1-2.7 kPa), phi 35 (range "
        "25-50 deg), K 18e-3); a rover-constants module citing the NASA lunar terrain vehicle "
        "white paper NTRS 20220010732 (k_c 1400, k_phi 820000, n 1.0, cohesion 170 Pa; K from "
        "its design spec, 1.0-1.8 cm, 1.8 cm used); the PyChrono Soil_Params script "
        "('Lunar Nominal Soil': 820e3, 1.4e3, 1, 0.17e3, "
        "35). Sources disagree on phi (35 deg in Ding's table and the PyChrono script, 30 and "
        "33 deg in two rover scripts) and on K (0.018 m in Ding's table and the NASA-based "
        "constants, 0.01 m in the PyChrono script); 35 deg and 0.018 m are kept. The primary "
        "Apollo reports were not available. " + _ASSUMED_DEFAULTS,
        published=(
            ("n", 1.0, "-"),
            ("k_c", 1.4, "kN/m^(n+1)"),
            ("k_phi", 820.0, "kN/m^(n+2)"),
            ("c", 0.17, "kPa"),
            ("phi_deg", 35.0, "deg"),
            ("k", 1.8, "cm"),
        ),
        assumed=("lam", "a_0", "a_1"),
    ),
}


def soil_preset(name: str) -> Soil:
    """The :class:`Soil` of a library entry (``SOILS[name]``)."""
    try:
        return SOILS[name].soil()
    except KeyError:
        raise ValueError(f"soil = {name!r} is not in the library; known: {sorted(SOILS)}") from None


def _fmt(value: float) -> str:
    return f"{value:.6g}"


def soil_table_markdown() -> str:
    """A markdown table of the library: SI values, source, assumed values marked ``*``.

    >>> print(soil_table_markdown().splitlines()[0][:29])
    | key | n | k_c [N/m^(n+1)] |
    """
    columns = (
        ("n", "n"),
        ("k_c", "k_c [N/m^(n+1)]"),
        ("k_phi", "k_φ [N/m^(n+2)]"),
        ("c", "c [Pa]"),
        ("phi_deg", "φ [°]"),
        ("k", "k [m]"),
        ("lam", "λ"),
        ("a_0", "a_0"),
        ("a_1", "a_1"),
    )
    header = "| key | " + " | ".join(title for _, title in columns) + " | source |"
    rule = "|" + "---|" * (len(columns) + 2)
    rows = [header, rule]
    for key, rec in SOILS.items():
        cells = []
        for field, _ in columns:
            mark = "*" if field in rec.assumed else ""
            cells.append(_fmt(getattr(rec, field)) + mark)
        source = rec.source.replace("|", "/")
        rows.append(f"| `{key}` | " + " | ".join(cells) + f" | {source} |")
    rows.append("")
    rows.append(
        "`*` assumed, not published: a modelling choice explained in the record's `notes` "
        "(jaxwheel/_soil_library.py). Unmarked values are the source's, converted to SI."
    )
    return "\n".join(rows)
