"""The vocabulary of the paper's claims: checks, claims, verdicts, reading rules, and the
helpers every claim uses to look up and compare numbers of a :class:`PaperStudy`.

Each claim is a conjunction of atomic checks. A check is ``True`` (the numbers satisfy
it), ``False`` (they contradict it) or ``None`` (a number it needs does not exist, e.g.
the wheel has no static equilibrium). The claim's verdict follows mechanically:

* **does not hold** if any check is ``False`` (one counterexample refutes it);
* **cannot be evaluated** if no check is ``False`` but some check is ``None``;
* **holds** if every check is ``True``.

Numbers from a lane the library flags as not valid (bottomed out, η > 1) are used as
computed, and the claim lists that as a caveat. The words of the paper are read with
fixed rules, stated in :data:`RULES` and printed in the report; none of them was chosen
to make a verdict come out one way:

* "about X" / "around X" means X to the precision it is quoted with: within half a unit
  of its last digit (η "about 30 %" → [25 %, 35 %); R_w "around 20 N" → [15 N, 25 N);
  "s ≈ 0.3 ~ 0.4" → [0.25, 0.45]; "0 mm" → below 0.5 mm).
* "almost constant" means a range (max − min) below 5 % of the mean over the slip grid.
* "significantly negative" and "not notable" compare with 10 % of the wheel load W.
* "increases with slip" means no decrease between grid slips and a net rise.
* Differences below 1e-9 (in the quantity's SI unit) are ties.
* "at every slip" means every driving slip of the grid, 0 … 1.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

import numpy as np

from .notes import slip_ranges
from .study import PaperStudy, WheelCase

HOLDS = "holds"
FAILS = "does not hold"
UNKNOWN = "cannot be evaluated"
#: The verdicts, in the order the report counts them.
VERDICTS = (HOLDS, FAILS, UNKNOWN)

#: Relative range below which a curve counts as "almost constant".
ALMOST_CONSTANT = 0.05
#: Fraction of W above which a force counts as significant (and below which "not notable").
SIGNIFICANT_FRACTION = 0.10
#: Differences below this (SI units) are ties.
TIE = 1e-9

RULES = (
    '"about X" means X to its quoted precision: within half a unit of its last digit '
    '(η "about 30 %" → [25 %, 35 %); R_w "around 20 N" → [15 N, 25 N); "s ≈ 0.3–0.4" → [0.25, 0.45]; '
    '"0 mm" → δ_t < 0.5 mm).',
    f'"almost constant": range (max − min) below {100 * ALMOST_CONSTANT:g} % of the mean over the slip grid.',
    f'"significantly negative" / "not notable": compared with {100 * SIGNIFICANT_FRACTION:g} % of the wheel '
    "load W.",
    '"increases with slip": no decrease between neighbouring grid slips and a net rise from s = 0 to s = 1.',
    '"at every slip": every driving slip of the grid, 0 … 1; "s > 0.3" excludes 0.30.',
    f"Differences below {TIE:g} (SI units) are ties. Numbers flagged not valid (bottomed out, η > 1) are "
    "used as computed and listed as caveats.",
    "A claim does not hold if any of its checks fails; it cannot be evaluated if none fails but a "
    "number it needs does not exist; otherwise it holds.",
)


@dataclasses.dataclass(frozen=True)
class Check:
    """One atomic proposition and the numbers that decide it."""

    text: str
    status: bool | None
    detail: str


@dataclasses.dataclass(frozen=True)
class Claim:
    """One claim of Sec 4.2 with its checks (the verdict follows from them)."""

    key: str
    section: str
    paper: str
    checks: tuple[Check, ...]
    caveats: tuple[str, ...] = ()
    remarks: tuple[str, ...] = ()

    @property
    def verdict(self) -> str:
        statuses = [c.status for c in self.checks]
        if any(s is False for s in statuses):
            return FAILS
        if any(s is None for s in statuses):
            return UNKNOWN
        return HOLDS

    @property
    def summary(self) -> str:
        """The deciding numbers in one line: the failing checks, else the missing, else all."""
        for wanted in (False, None):
            hits = [c for c in self.checks if c.status is wanted]
            if hits:
                text = "; ".join(f"{c.text}: {c.detail}" for c in hits)
                held = sum(c.status is True for c in self.checks)
                if wanted is None and held:
                    text += " (the other check holds)" if held == 1 else f" (the other {held} checks hold)"
                return text
        return "; ".join(f"{c.text}: {c.detail}" for c in self.checks)


def pa(p: float) -> str:
    """'P_w = 2500': how the claims name a wheel."""
    return f"P_w = {p:g}"


def find_case(study: PaperStudy, p: float) -> WheelCase | None:
    """The wheel of pressure ``p``, or None when it was not part of the run."""
    try:
        return study.case(p)
    except KeyError:
        return None


def why_missing(study: PaperStudy, case: WheelCase | None, p: float, q: str = "z") -> str | None:
    """Why wheel ``p`` has no numbers for quantity ``q`` (None if every slip has one)."""
    if case is None:
        return f"{pa(p)} Pa was not part of this run"
    if not case.solved:
        return (
            f"{pa(p)} Pa has no static equilibrium "
            f"(it carries at most {case.static['max_load']:.1f} N < W = {study.W:.2f} N)"
        )
    missing = ~np.isfinite(case.sweep[q])
    if missing.any():
        return f"{pa(p)} Pa has no dynamic sinkage below the axle at s = {slip_ranges(study.slip, missing)}"
    return None


def series(study: PaperStudy, p: float, q: str) -> tuple[np.ndarray | None, str | None]:
    """Quantity ``q`` of wheel ``p`` over the driving slips, or (None, why it is missing)."""
    case = find_case(study, p)
    why = why_missing(study, case, p, q)
    return (None, why) if why else (case.sweep[q], None)


def fmt(x: float, unit: str = "", digits: int = 3) -> str:
    """A number of a check's detail with its unit (SI in, mm and % converted)."""
    if not math.isfinite(x):
        return "—"
    if unit == "mm":
        v = 1e3 * x
        return f"{v:.{digits}g} mm" if abs(v) < 1 else f"{v:.2f} mm"
    if unit == "%":
        return f"{100 * x:.1f} %"
    s = f"{x:#.{digits}g}" if 1e-3 <= abs(x) < 1000 else f"{x:.{digits}g}"
    return f"{s} {unit}".strip()


def at_slip(study: PaperStudy, k: int) -> str:
    return f"s = {study.slip[k]:.2f}"


def compare_everywhere(
    study: PaperStudy,
    p_a: float,
    p_b: float,
    q: str,
    unit: str,
    relation: str,
    mask: np.ndarray | None = None,
) -> Check:
    """Check q(p_a) `relation` q(p_b) at every slip of ``mask`` (relation: '>', '>=', '<')."""
    words = {">": "above", ">=": "at least", "<": "below"}[relation]
    text = f"{q}({pa(p_a)}) {words} {q}({pa(p_b)})"
    a, why_a = series(study, p_a, q)
    b, why_b = series(study, p_b, q)
    if why_a or why_b:
        return Check(text, None, "; ".join(w for w in (why_a, why_b) if w))
    sel = np.ones(a.shape, bool) if mask is None else mask
    d = a - b
    ok = {">": d > TIE, ">=": d > -TIE, "<": d < -TIE}[relation] | ~sel
    if ok.all():
        k = int(np.argmin(np.abs(d) + np.where(sel, 0, np.inf)))
        return Check(
            text,
            True,
            f"at every slip considered; smallest gap at {at_slip(study, k)}: "
            f"{fmt(a[k], unit)} vs {fmt(b[k], unit)}",
        )
    bad = ~ok
    k = int(np.flatnonzero(bad)[0])
    return Check(
        text,
        False,
        f"fails at s = {slip_ranges(study.slip, bad)}; "
        f"e.g. {at_slip(study, k)}: {fmt(a[k], unit)} vs {fmt(b[k], unit)}",
    )


def caveats(study: PaperStudy, pressures: Sequence[float], power: bool) -> tuple[str, ...]:
    """Validity caveats of the lanes a claim uses (``power``: it uses T or η)."""
    out = []
    for p in pressures:
        c = find_case(study, p)
        if c is None or not c.solved:
            continue
        if c.static["bottomed_out"]:
            out.append(
                f"{pa(p)} Pa is bottomed out (δ_t = {1e3 * c.static['delta_t']:.1f} mm > h = "
                f"{1e3 * study.wheel_params['h']:.0f} mm): its numbers are computed but flagged not valid."
            )
        eta1 = c.flags["eta_exceeds_one"]
        if power and eta1.any():
            out.append(
                f"{pa(p)} Pa has η > 1 at s = {slip_ranges(study.slip, eta1)} (torque option "
                f"'{study.options.torque}'): power balance violated, flagged not valid."
            )
    return tuple(out)


def rel_range(x: np.ndarray) -> float:
    """(max − min) / |mean|: the "almost constant" measure."""
    return float((np.max(x) - np.min(x)) / abs(np.mean(x)))


def verdict_counts(claims: Sequence[Claim]) -> dict[str, int]:
    """How many claims hold, do not hold and cannot be evaluated (keys: :data:`VERDICTS`)."""
    return {v: sum(c.verdict == v for c in claims) for v in VERDICTS}
