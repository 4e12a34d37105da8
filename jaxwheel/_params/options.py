"""Static model options (readings of the paper that are choices, docs/model.md)."""

from __future__ import annotations

import dataclasses

TORQUE_OPTIONS = ("paper", "tread")
BRAKING_OPTIONS = ("paper", "kinematic")
LATERAL_OPTIONS = ("none", "ishigami", "isotropic")
#: Options of the 3-D model (slip angle, docs/model.md "The 3-D wheel"). At their
#: defaults the model is the seed model; :meth:`ModelOptions.as_dict` omits them there.
OPTIONS_3D = ("lateral", "bulldozing", "slip_sinkage")
SOLVER_OPTIONS = ("secant", "newton", "illinois")
#: Soil models of the rigid wheel: the seed paper's Wong–Reece stresses (Bekker normal
#: stress, Janosi–Hanamoto shear) or granular resistive-force theory (docs/model.md,
#: "Resistive-force theory"; rigid wheels only).
STRESS_OPTIONS = ("wong-reece", "rft")
#: Ploughing-face mechanisms of the RFT model (docs/model.md, "Resistive-force theory").
PLOUGHING_OPTIONS = ("none", "heave-friction")
#: How sin/cos/tan are computed (jaxwheel._numerics.trig): "auto" lets the batched layer choose by
#: batch size (:data:`POLYNOMIAL_TRIG_POINTS`); a per-lane call with "auto" uses "xla".
TRIG_OPTIONS = ("auto", "xla", "polynomial")
#: Batched calls with at least this many points trace the polynomial trig under
#: ``trig="auto"``: the one-shot break-even, where the run time the polynomials save
#: (48 → 29 µs a point in float64) has paid for the compile time they add (11 s for a
#: sweep program), measured at 5.7·10⁵ points (docs/development.md, "Trig per program").
#: A program run again, or loaded from a compilation cache, is worth
#: ``trig="polynomial"`` at any size.
POLYNOMIAL_TRIG_POINTS = 500_000
#: Options of the 3-D model: :meth:`ModelOptions.as_dict` omits them at their defaults, so
#: records of the seed model keep the keys they always had. ``trig`` changes no value
#: (beyond rounding), only speed, so it is left out at its default too.
_OMIT_AT_DEFAULT = (*OPTIONS_3D, "trig", "stress", "ploughing")


@dataclasses.dataclass(frozen=True)
class ModelOptions:
    """Structural choices; hashable, passed as a static argument.

    Attributes:
        torque: ``"paper"``: eq 19 as printed (flat-section shear with lever r − δ_t);
            ``"tread"``: lever r, consistent with the tread kinematics of eq 12 (η ≤ 1).
        braking: ``"paper"``: eq 11 with factor (1 − s) for every s; ``"kinematic"``: for
            s < 0 the braked-wheel displacement j = r[(1+s)(θ_f−θ) − (sin θ_f − sin θ)],
            so s = −1 is a locked wheel.
        quad_order: Gauss–Legendre points per contact section (see docs/model.md for the
            convergence study behind the default).
        solver: refinement of the dynamic solve's scan cell: ``"secant"`` (safeguarded
            secant steps, one plain residual evaluation each,
            :func:`jaxwheel.first_root_secant`; the default), ``"newton"`` (safeguarded
            Newton with the derivative from a JVP, :func:`jaxwheel.first_root_newton`)
            or ``"illinois"`` (bracketed regula falsi, :func:`jaxwheel.first_root`; use it
            with ``scan_points=32``). docs/model.md, Solvers.
        scan_points: points of the dynamic solve's coarse bracket scan before the
            refinement.
        coarse_order: Gauss–Legendre points per section of the dynamic solve's bracket
            scan and first ``coarse_steps`` Newton steps with ``solver="newton"`` (they
            only have to find the cell and come near the root; the last ``newton_steps``
            steps and every reported force use ``quad_order``).
        coarse_steps: Newton steps at ``coarse_order`` after the scan (``"newton"``).
        secant_coarse_steps: secant steps at ``coarse_order`` after the scan
            (``"secant"``).
        secant_steps: secant steps at ``quad_order`` that end the dynamic solve with
            ``solver="secant"`` (the first a chord step with the coarse slope).
        refine_steps: Illinois (bracketed regula falsi) steps after a scan (fixed cost
            under vmap): the static solve, and the dynamic one with ``solver="illinois"``.
        newton_steps: safeguarded Newton steps at ``quad_order`` that end the dynamic
            solve with ``solver="newton"`` (fixed cost under vmap).
        lateral: shear law of the 3-D wheel (docs/model.md, "The 3-D wheel"): ``"none"``
            (the seed model: no lateral force, the slip angle must be 0); ``"ishigami"``
            (Ishigami et al. 2007: longitudinal and lateral shear mobilised independently,
            k_y = k); ``"isotropic"`` (one Janosi–Hanamoto law on the magnitude of the
            shear-displacement vector, directed along it).
        bulldozing: add Ishigami et al. 2007's side-wall (bulldozing) force from Hegedus'
            bulldozing resistance to F_y and M_z (needs ``lateral`` other than "none").
        slip_sinkage: Ding et al. 2011's slip-dependent sinkage exponent
            n(s) = n + n_1 (√(s² + ε²) − ε) in the dynamic solve (ε = 0.01).
        trig: how sin, cos and tan are computed (the values agree to rounding):
            ``"xla"`` (``jnp.sin`` etc.: quick to compile), ``"polynomial"``
            (jaxwheel._numerics.trig's kernels: a 10⁴-point sweep runs ×1.7 faster and compiles
            in twice the time) or
            ``"auto"`` (the batched layer picks "polynomial" from
            :data:`POLYNOMIAL_TRIG_POINTS` points up, else "xla"; a per-lane call
            with "auto" uses "xla").
        stress: the soil model, ``"wong-reece"`` (the seed paper's, default) or ``"rft"``
            (3-D granular resistive-force theory on a rigid wheel's rim and side faces,
            :mod:`jaxwheel._model.rft`; it reads the soil's ``gamma``, ``phi`` and ``mu_surf``
            only, takes the slip angle by itself and ignores ``torque`` and ``braking``,
            readings of the Wong–Reece model). ``quad_order`` is then the points per rim
            panel and per side-face axis.
        ploughing: the RFT model's mechanism for the face that ploughs: ``"none"`` or
            ``"heave-friction"`` (docs/model.md, "Resistive-force theory").
    """

    torque: str = "paper"
    braking: str = "paper"
    quad_order: int = 24
    solver: str = "secant"
    scan_points: int = 12
    refine_steps: int = 12
    lateral: str = "none"
    bulldozing: bool = False
    slip_sinkage: bool = False
    newton_steps: int = 2
    coarse_order: int = 8
    coarse_steps: int = 6
    secant_coarse_steps: int = 7
    secant_steps: int = 3
    trig: str = "auto"
    stress: str = "wong-reece"
    ploughing: str = "none"

    def __post_init__(self) -> None:
        if self.torque not in TORQUE_OPTIONS:
            raise ValueError(f"ModelOptions.torque = {self.torque!r}; valid: {TORQUE_OPTIONS}")
        if self.braking not in BRAKING_OPTIONS:
            raise ValueError(f"ModelOptions.braking = {self.braking!r}; valid: {BRAKING_OPTIONS}")
        if self.lateral not in LATERAL_OPTIONS:
            raise ValueError(f"ModelOptions.lateral = {self.lateral!r}; valid: {LATERAL_OPTIONS}")
        for name in ("bulldozing", "slip_sinkage"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"ModelOptions.{name} = {getattr(self, name)!r}; valid: True, False")
        if self.bulldozing and self.lateral == "none":
            raise ValueError("ModelOptions.bulldozing = True needs lateral = 'ishigami' or 'isotropic'")
        if self.trig not in TRIG_OPTIONS:
            raise ValueError(f"ModelOptions.trig = {self.trig!r}; valid: {TRIG_OPTIONS}")
        if self.stress not in STRESS_OPTIONS:
            raise ValueError(f"ModelOptions.stress = {self.stress!r}; valid: {STRESS_OPTIONS}")
        if self.ploughing not in PLOUGHING_OPTIONS:
            raise ValueError(f"ModelOptions.ploughing = {self.ploughing!r}; valid: {PLOUGHING_OPTIONS}")
        if self.ploughing != "none" and self.stress != "rft":
            raise ValueError(f"ModelOptions.ploughing = {self.ploughing!r} needs stress = 'rft'")
        if self.stress == "rft" and (self.lateral != "none" or self.bulldozing or self.slip_sinkage):
            raise ValueError(
                "ModelOptions.stress = 'rft' is 3-D by itself: lateral, bulldozing and slip_sinkage "
                f"must stay at their defaults (got lateral={self.lateral!r}, bulldozing={self.bulldozing}, "
                f"slip_sinkage={self.slip_sinkage})"
            )
        if self.solver not in SOLVER_OPTIONS:
            raise ValueError(f"ModelOptions.solver = {self.solver!r}; valid: {SOLVER_OPTIONS}")
        for name, lo in (
            ("quad_order", 2),
            ("coarse_order", 2),
            ("scan_points", 4),
            ("refine_steps", 2),
            ("newton_steps", 1),
            ("coarse_steps", 0),
            ("secant_coarse_steps", 0),
            ("secant_steps", 1),
        ):
            v = getattr(self, name)
            if not isinstance(v, int) or v < lo or v > 4096:
                raise ValueError(f"ModelOptions.{name} = {v!r} is outside the valid range [{lo}, 4096]")

    def as_dict(self) -> dict:
        """The options as a dict, without the 3-D options that are at their defaults (so
        seed-model outputs keep the keys they always had)."""
        out = dataclasses.asdict(self)
        for f in dataclasses.fields(self):
            if f.name in _OMIT_AT_DEFAULT and out[f.name] == f.default:
                del out[f.name]
        return out


#: The default options (the paper's readings, the default solver sizes).
DEFAULT_OPTIONS = ModelOptions()
