"""The claims of the seed paper's Sec 4.2 (4.2.1 – 4.2.4), judged by code from the computed numbers.

Each claim function reads the numbers of a :class:`PaperStudy` and returns a
:class:`.checks.Claim`: a conjunction of atomic checks whose verdict follows mechanically
(see :mod:`.checks` for the rules that read the paper's words).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .checks import (
    ALMOST_CONSTANT,
    SIGNIFICANT_FRACTION,
    TIE,
    Check,
    Claim,
    at_slip,
    caveats,
    compare_everywhere,
    find_case,
    fmt,
    pa,
    rel_range,
    series,
    why_missing,
)
from .notes import slip_ranges
from .study import PaperStudy


def claim_deflection(study: PaperStudy) -> Claim:
    checks = []
    P = sorted(study.pressures)
    for lo, hi in zip(P[:-1], P[1:], strict=True):
        text = f"δ_t({pa(lo)}) > δ_t({pa(hi)})"
        a, b = find_case(study, lo), find_case(study, hi)
        missing = [why_missing(study, c, p) for c, p in ((a, lo), (b, hi)) if c is None or not c.solved]
        if missing:
            checks.append(Check(text, None, "; ".join(missing)))
            continue
        da, db = a.static["delta_t"], b.static["delta_t"]
        checks.append(Check(text, bool(da - db > TIE), f"{fmt(da, 'mm')} vs {fmt(db, 'mm')}"))
    return Claim(
        "deflection",
        "4.2.1",
        "the wheel deflection increases as the wheel pressure decreases",
        tuple(checks),
        caveats(study, P, False),
    )


def _sinkage_vs_pressure(study: PaperStudy, q: str, key: str, what: str) -> Claim:
    P = sorted(study.pressures)
    checks = [compare_everywhere(study, lo, hi, q, "mm", "<") for lo, hi in zip(P[:-1], P[1:], strict=True)]
    return Claim(
        key,
        "4.2.1",
        f"the wheel sinkage decreases with decreasing the wheel pressure — read as {what}",
        tuple(checks),
        caveats(study, P, False),
    )


def claim_sinkage_rut(study: PaperStudy) -> Claim:
    return _sinkage_vs_pressure(study, "z_flat", "sinkage_rut", "the rut depth z − δ_t, at every slip")


def claim_sinkage_circle(study: PaperStudy) -> Claim:
    return _sinkage_vs_pressure(
        study, "z", "sinkage_circle", "the sinkage z of the undeformed circle, at every slip"
    )


def claim_rigid(study: PaperStudy) -> Claim:
    p_max = max(study.pressures)
    c = find_case(study, p_max)
    checks = []
    if c is None or not c.solved:
        why = why_missing(study, c, p_max)
        checks += [Check(f"{pa(p_max)} Pa is rigid (θ_t < 0.5°)", None, why)]
        checks += [Check(f"δ_t({pa(p_max)}) is 0 mm (< 0.5 mm)", None, why)]
    else:
        s = c.static
        checks.append(
            Check(
                f"{pa(p_max)} Pa is rigid (θ_t < 0.5°, the paper's own cut, Sec 3.1)",
                bool(s["rigid"]),
                f"θ_t = {s['theta_t_deg']:.3f}°, δ_t = {fmt(s['delta_t'], 'mm')}",
            )
        )
        checks.append(
            Check(
                f"δ_t({pa(p_max)}) is 0 mm (< 0.5 mm)",
                bool(s["delta_t"] < 0.5e-3),
                f"δ_t = {fmt(s['delta_t'], 'mm')}",
            )
        )
    for p in sorted(study.pressures)[:-1]:
        o = find_case(study, p)
        text = f"{pa(p)} Pa is flexible"
        if o is None or not o.solved:
            checks.append(Check(text, None, why_missing(study, o, p)))
        else:
            checks.append(Check(text, not o.static["rigid"], f"θ_t = {o.static['theta_t_deg']:.2f}°"))
    return Claim(
        "rigid",
        "4.2.1",
        'the wheel having P_w = 10000 Pa can be assumed as "rigid wheel" since its deflection is 0 mm, '
        'while others are "flexible wheels"',
        tuple(checks),
    )


def claim_sinkage_slip(study: PaperStudy) -> Claim:
    p_max = max(study.pressures)
    checks = []
    z, why = series(study, p_max, "z")
    text = f"z({pa(p_max)}) rises with slip"
    if why:
        checks.append(Check(text, None, why))
    else:
        rises = bool(np.all(np.diff(z) > -TIE) and z[-1] - z[0] > TIE)
        checks.append(
            Check(
                text,
                rises,
                f"z = {fmt(z[0], 'mm')} at s = 0 → {fmt(z[-1], 'mm')} at s = 1 "
                f"({100 * (z[-1] / z[0] - 1):+.1f} %)",
            )
        )
    for p in sorted(study.pressures)[:-1]:
        z, why = series(study, p, "z")
        text = f"z({pa(p)}) almost constant over slip"
        if why:
            checks.append(Check(text, None, why))
        else:
            rr = rel_range(z)
            checks.append(
                Check(
                    text, rr < ALMOST_CONSTANT, f"range {100 * rr:.2f} % of the mean {fmt(np.mean(z), 'mm')}"
                )
            )
    return Claim(
        "sinkage_slip",
        "4.2.1",
        "the wheel sinkage of the most rigid wheel increases as the slip ratio increases ... the sinkage of "
        "the other wheels are almost constant regardless of slip ratio",
        tuple(checks),
        caveats(study, study.pressures, False),
    )


def claim_dp_slip(study: PaperStudy) -> Claim:
    checks = []
    for p in sorted(study.pressures):
        dp, why = series(study, p, "DP")
        text = f"DP({pa(p)}) increases with slip"
        if why:
            checks.append(Check(text, None, why))
            continue
        steps = np.diff(dp)
        ok = bool(np.all(steps > -TIE) and dp[-1] - dp[0] > TIE)
        detail = f"{fmt(dp[0], 'N')} at s = 0 → {fmt(dp[-1], 'N')} at s = 1"
        if not ok:
            detail += f"; decreases after s = {slip_ranges(study.slip[:-1], steps <= -TIE)}"
        checks.append(Check(text, ok, detail))
    return Claim(
        "dp_slip",
        "4.2.2",
        "the drawbar pull increases as the slip ratio increases regardless of the wheel pressure",
        tuple(checks),
        caveats(study, study.pressures, False),
    )


def claim_dp_lowest(study: PaperStudy) -> Claim:
    p_min = min(study.pressures)
    limit = SIGNIFICANT_FRACTION * study.W
    dp, why = series(study, p_min, "DP")
    rw, why_rw = series(study, p_min, "R_w")
    checks = [
        Check(
            f"DP({pa(p_min)}) at s = 0 significantly negative "
            f"(< −{limit:.2f} N = −{100 * SIGNIFICANT_FRACTION:g} % of W)",
            None if why else bool(dp[0] < -limit),
            why or f"DP = {fmt(dp[0], 'N')}",
        ),
        Check(
            f"R_w({pa(p_min)}) around 20 N (15 N ≤ |R_w| < 25 N)",
            None if why_rw else bool(15.0 <= abs(rw[0]) < 25.0),
            why_rw or f"R_w = {fmt(rw[0], 'N')}",
        ),
    ]
    remarks = []
    solved = [c for c in study.cases if c.solved and np.isfinite(c.sweep["R_w"][0])]
    alike = [c.P_w for c in solved if c.sweep["DP"][0] < -limit and 15.0 <= abs(c.sweep["R_w"][0]) < 25.0]
    if alike:
        remarks.append(
            "The pattern the paper describes (DP at s = 0 below −10 % of W and R_w around 20 N) appears at "
            + ", ".join(f"{pa(p)} Pa" for p in alike)
            + "."
        )
    if solved:
        remarks.append(
            "Computed R_w of the wheels that have numbers: "
            + ", ".join(f"{pa(c.P_w)}: {fmt(c.sweep['R_w'][0], 'N', 4)}" for c in solved)
            + "; DP at s = 0: "
            + ", ".join(f"{pa(c.P_w)}: {fmt(c.sweep['DP'][0], 'N', 4)}" for c in solved)
            + "."
        )
    return Claim(
        "dp_lowest",
        "4.2.2",
        "the wheel with the lowest wheel pressure generates relatively small drawbar pull, in particular, "
        "the drawbar pull at low slip ratio takes significantly negative value ... attributable to the "
        "resistance "
        "force due to the wheel deflection that is calculated around -20 N",
        tuple(checks),
        caveats(study, [p_min], False),
        tuple(remarks),
    )


def claim_dp_positive(study: PaperStudy, pressures=(2500.0, 5000.0)) -> Claim:
    checks = []
    for p in pressures:
        dp, why = series(study, p, "DP")
        text = f"DP({pa(p)}) > 0 at every slip"
        if why:
            checks.append(Check(text, None, why))
            continue
        bad = dp <= TIE
        k = int(np.argmin(dp))
        detail = f"smallest DP = {fmt(dp[k], 'N')} at {at_slip(study, k)}"
        if bad.any():
            detail = f"DP ≤ 0 at s = {slip_ranges(study.slip, bad)}; " + detail
        checks.append(Check(text, not bool(bad.any()), detail))
    return Claim(
        "dp_positive",
        "4.2.2",
        "the wheels with P_w = 2500 and P_w = 5000 Pa generate positive drawbar pull regardless of slip "
        "ratio",
        tuple(checks),
        caveats(study, pressures, False),
    )


def claim_rw_small(study: PaperStudy, pressures=(2500.0, 5000.0)) -> Claim:
    limit = SIGNIFICANT_FRACTION * study.W
    checks = []
    for p in pressures:
        rw, why = series(study, p, "R_w")
        text = f"|R_w({pa(p)})| not notable (< {limit:.2f} N = {100 * SIGNIFICANT_FRACTION:g} % of W)"
        checks.append(
            Check(text, None if why else bool(abs(rw[0]) < limit), why or f"R_w = {fmt(rw[0], 'N')}")
        )
    return Claim(
        "rw_small",
        "4.2.2",
        "the resistance force due to the wheel deflection is not notable for these semi-flexible wheels "
        "(P_w = 2500 and 5000 Pa)",
        tuple(checks),
        caveats(study, pressures, False),
    )


def claim_dp_semi_beats(study: PaperStudy, pressures=(2500.0, 5000.0), others=(1250.0, 10000.0)) -> Claim:
    checks = [compare_everywhere(study, p, o, "DP", "N", ">") for p in pressures for o in others]
    return Claim(
        "dp_semi_beats",
        "4.2.2",
        "the gross net traction [of P_w = 2500 and 5000 Pa] becomes large as compared to the rigid wheel or "
        "the wheel with P_w = 1250 Pa (read: larger DP at every slip)",
        tuple(checks),
        caveats(study, tuple(pressures) + tuple(others), False),
    )


def claim_dp_max(study: PaperStudy, best: float = 2500.0) -> Claim:
    others = [p for p in sorted(study.pressures) if p != best]
    checks = [compare_everywhere(study, best, o, "DP", "N", ">=") for o in others]
    return Claim(
        "dp_max",
        "4.2.2",
        "the wheel with P_w = 2500 Pa has a maximum drawbar pull in every slip ratio as compared to the "
        "other wheels",
        tuple(checks),
        caveats(study, study.pressures, False),
    )


def claim_torque_rigid_lowest(study: PaperStudy, rigid: float = 10000.0, s_min: float = 0.3) -> Claim:
    mask = study.slip > s_min + TIE
    others = [p for p in sorted(study.pressures) if p != rigid]
    checks = [compare_everywhere(study, rigid, o, "T", "N·m", "<", mask) for o in others]
    return Claim(
        "torque_rigid_lowest",
        "4.2.3",
        "the resistance torque of the rigid wheel (P_w = 10000 Pa) is the lowest in slip ratio of over 0.3",
        tuple(checks),
        caveats(study, study.pressures, True),
    )


def claim_torque_soft_high(study: PaperStudy, soft=(1250.0, 2500.0), rigid: float = 10000.0) -> Claim:
    mask = study.slip > 0.3 + TIE
    checks = [compare_everywhere(study, p, rigid, "T", "N·m", ">", mask) for p in soft]
    return Claim(
        "torque_soft_high",
        "4.2.3",
        "the other flexible wheel (P_w = 1250 and 2500 Pa) generates relatively high resistance torque "
        "(read: above the rigid wheel's for s > 0.3)",
        tuple(checks),
        caveats(study, tuple(soft) + (rigid,), True),
    )


def claim_eta_max(study: PaperStudy, best: float = 2500.0) -> Claim:
    others = [p for p in sorted(study.pressures) if p != best]
    checks = [compare_everywhere(study, best, o, "eta", "%", ">=") for o in others]
    return Claim(
        "eta_max",
        "4.2.4",
        "the tractive efficiency has a maximum curve at P_w = 2500 Pa at every slip ratio",
        tuple(checks),
        caveats(study, study.pressures, True),
    )


def claim_eta_peaks(study: PaperStudy, pressures=(1250.0, 10000.0)) -> Claim:
    checks = []
    peaks = {}
    for p in pressures:
        eta, why = series(study, p, "eta")
        if why:
            checks.append(Check(f"peak η({pa(p)}) about 30 % (25 % ≤ η < 35 %)", None, why))
            checks.append(Check(f"peak of η({pa(p)}) at s ≈ 0.3–0.4 (0.25 ≤ s ≤ 0.45)", None, why))
            continue
        k = int(np.argmax(eta))
        peaks[p] = eta
        checks.append(
            Check(
                f"peak η({pa(p)}) about 30 % (25 % ≤ η < 35 %)",
                bool(0.25 <= eta[k] < 0.35),
                f"peak η = {fmt(eta[k], '%')}",
            )
        )
        s = float(study.slip[k])
        checks.append(
            Check(
                f"peak of η({pa(p)}) at s ≈ 0.3–0.4 (0.25 ≤ s ≤ 0.45)",
                bool(0.25 - TIE <= s <= 0.45 + TIE),
                f"at s = {s:.2f}",
            )
        )
    remarks = []
    alike = []
    for c in study.cases:
        eta = c.sweep["eta"]
        if c.solved and np.isfinite(eta).any():
            k = int(np.nanargmax(eta))
            if 0.25 <= eta[k] < 0.35 and 0.25 - TIE <= study.slip[k] <= 0.45 + TIE:
                alike.append(f"{pa(c.P_w)} Pa ({fmt(eta[k], '%')} at s = {study.slip[k]:.2f})")
    remarks.append(
        "Wheels whose η peaks at about 30 % at s ≈ 0.3–0.4 in this run: " + (", ".join(alike) or "none") + "."
    )
    text = f"η({pa(pressures[0])}) and η({pa(pressures[1])}) almost equivalent (peaks within 5 points)"
    if len(peaks) == 2:
        a, b = (float(np.max(peaks[p])) for p in pressures)
        checks.append(Check(text, abs(a - b) < 0.05, f"peaks {fmt(a, '%')} vs {fmt(b, '%')}"))
    else:
        missing = [why_missing(study, find_case(study, p), p, "eta") for p in pressures if p not in peaks]
        checks.append(Check(text, None, "; ".join(m for m in missing if m)))
    return Claim(
        "eta_peaks",
        "4.2.4",
        "comparing the wheels with P_w = 1250 and 10000 Pa, the characteristics curves for the tractive "
        "efficiency are almost equivalent: the peak value is about η = 30 % at slip ratio of around "
        "0.3 ~ 0.4",
        tuple(checks),
        caveats(study, pressures, True),
        tuple(remarks),
    )


#: Every claim, in the order of Sec 4.2.
CLAIMS: tuple[Callable[[PaperStudy], Claim], ...] = (
    claim_deflection,
    claim_sinkage_rut,
    claim_sinkage_circle,
    claim_rigid,
    claim_sinkage_slip,
    claim_dp_slip,
    claim_dp_lowest,
    claim_dp_positive,
    claim_rw_small,
    claim_dp_semi_beats,
    claim_dp_max,
    claim_torque_rigid_lowest,
    claim_torque_soft_high,
    claim_eta_max,
    claim_eta_peaks,
)


def judge(study: PaperStudy) -> list[Claim]:
    """All claims of Sec 4.2 judged on ``study``."""
    return [f(study) for f in CLAIMS]
