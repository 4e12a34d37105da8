"""The dynamic solve's solvers (12-point scan at order 8, then secant steps (the default)
or Newton steps at order 8 and at order 24; docs/model.md, Solvers) against closed forms
and against the former Illinois solver."""

from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxwheel as jw

ILLINOIS = jw.ModelOptions(solver="illinois", scan_points=32)
#: The two staged root finders with their default step counts (fine, coarse).
FINDERS = {
    "secant": (jw.first_root_secant, 3, 6),
    "newton": (jw.first_root_newton, 2, 6),
}


@dataclasses.dataclass(frozen=True)
class _Perturb:
    """Static options of the test residual: the size of a smooth perturbation."""

    eps: float


def _cubic(x, args, options):
    # g(x) = x³ + p x − q (one real root for p > 0), plus eps·sin(7x) in the "coarse"
    # residual: a cheap approximation whose root differs from the exact one by ~eps.
    p, q = args
    return x**3 + p * x - q + options.eps * jnp.sin(7.0 * x)


def _cubic_root(p, q):
    r = np.roots([1.0, 0.0, p, -q])
    return float(r[np.argmin(np.abs(r.imag))].real)


@pytest.mark.parametrize("finder", list(FINDERS))
@pytest.mark.parametrize("eps", [0.0, 1e-5, 1e-3])
def test_polish_reaches_the_exact_root_from_a_perturbed_scan(eps, finder):
    root, fine, coarse = FINDERS[finder]
    p, q = jnp.asarray(0.7), jnp.asarray(0.9)
    x, found = root(
        _cubic, _Perturb(0.0), 12, fine, jnp.asarray(0.0), jnp.asarray(2.0), (p, q), _Perturb(eps), coarse
    )
    assert bool(found)
    assert float(x) == pytest.approx(_cubic_root(0.7, 0.9), rel=1e-14)


@pytest.mark.parametrize("finder", list(FINDERS))
def test_polish_gradient_is_the_implicit_derivative(finder):
    # dx/dq = 1 / g'(x) = 1 / (3x² + p), dx/dp = −x / (3x² + p), at the exact root.
    find, fine, coarse = FINDERS[finder]

    def root(p, q):
        return find(
            _cubic,
            _Perturb(0.0),
            12,
            fine,
            jnp.asarray(0.0),
            jnp.asarray(2.0),
            (p, q),
            _Perturb(1e-4),
            coarse,
        )[0]

    gp, gq = jax.grad(root, argnums=(0, 1))(jnp.asarray(0.7), jnp.asarray(0.9))
    x = _cubic_root(0.7, 0.9)
    assert float(gq) == pytest.approx(1.0 / (3 * x**2 + 0.7), rel=1e-12)
    assert float(gp) == pytest.approx(-x / (3 * x**2 + 0.7), rel=1e-12)


def _two_humps(x, args, options):
    # −(x − a)(x − b): negative at 0, non-negative on [a, b]; the first root is a.
    a, b = args
    return -(x - a) * (x - b) + options.eps * x


@pytest.mark.parametrize("finder", list(FINDERS))
def test_returns_the_smallest_of_two_roots(finder):
    root, fine, coarse = FINDERS[finder]
    x, found = root(
        _two_humps,
        _Perturb(0.0),
        12,
        fine,
        jnp.asarray(0.0),
        jnp.asarray(1.0),
        (jnp.asarray(0.31), jnp.asarray(0.74)),
        _Perturb(1e-6),
        coarse,
    )
    assert bool(found) and float(x) == pytest.approx(0.31, rel=1e-14)


@pytest.mark.parametrize("finder", list(FINDERS))
def test_no_sign_change_is_not_found(finder):
    root, fine, _ = FINDERS[finder]
    x, found = root(
        _two_humps,
        _Perturb(0.0),
        12,
        fine,
        jnp.asarray(0.0),
        jnp.asarray(1.0),
        (jnp.asarray(1.5), jnp.asarray(1.7)),
    )
    assert not bool(found) and float(x) == 1.0  # the documented placeholder hi


def _power_law(x, args, options):
    # A x^p (1 + x) − W: from g(0) = −W like the loads of the dynamic solve, with its
    # root decades below the first scan point 1/11 (the first cell); the "coarse"
    # residual has A (1 + eps).
    a, p, w = args
    return a * (1.0 + options.eps) * x**p * (1.0 + x) - w


@pytest.mark.parametrize("finder", list(FINDERS))
@pytest.mark.parametrize("p", [1.5, 4.0, 9.0])
def test_first_cell_root_decades_below_the_scan(finder, p):
    find, fine, coarse = FINDERS[finder]
    x_star, w = 3e-7, 2.0
    a = w / (x_star**p * (1.0 + x_star))
    args = (jnp.asarray(a), jnp.asarray(p), jnp.asarray(w))
    x, found = find(
        _power_law, _Perturb(0.0), 12, fine, jnp.asarray(0.0), jnp.asarray(1.0), args, _Perturb(1e-3), coarse
    )
    assert bool(found)
    assert float(x) == pytest.approx(x_star, rel=1e-13)


@jax.jit
def _paper_sweeps(soil, wheels, load, slips):
    # The paper's braking reading only (two programs: compile time dominates the suite).
    return {
        name: jax.vmap(lambda w, o=o: jw.sweep(soil, w, load, slips, options=o))(wheels)
        for name, o in (
            ("secant", jw.ModelOptions()),
            ("newton", jw.ModelOptions(solver="newton")),
            ("illinois", ILLINOIS),
        )
    }


def test_default_solver_matches_the_former_solvers_on_the_paper_wheels(paper):
    soil, wheels, load = paper
    stacked = jax.tree_util.tree_map(lambda *a: jnp.stack([jnp.asarray(x, float) for x in a]), *wheels)
    out = _paper_sweeps(soil, stacked, load, jnp.linspace(-0.6, 0.95, 16))
    new = out["secant"]
    assert np.asarray(new.valid).sum() >= 32
    for former in ("newton", "illinois"):
        old = out[former]
        np.testing.assert_array_equal(np.asarray(new.valid), np.asarray(old.valid))
        for f in ("z", "DP", "T", "Fz"):
            a, b = np.asarray(getattr(new, f)), np.asarray(getattr(old, f))
            scale = np.maximum(np.abs(b), float(load.W) * 1e-3)
            assert np.nanmax(np.abs(a - b) / scale) < 1e-12, (former, f)


def test_braking_lane_with_a_convex_cell_is_solved():
    # A lane the 12-point scan + 5 Newton steps missed (tests/test_properties.py found it):
    # braking on a cohesive soil with a light load, F_z first falls to about −1 kN, then
    # crosses W inside one strongly convex scan cell. The former 32-point Illinois solver
    # solves it; the default must give the same root.
    soil = jw.Soil(
        c=22050.822962036946,
        phi=0.6108652381980153,
        k_c=1.4661494590607658e-189,
        k_phi=104315.34716752605,
        n=1.3,
        k=0.006844057201552825,
        lam=0.025,
        a_0=0.3348312376252657,
        a_1=0.11201882165446572,
    )
    D = 1.023292992280754
    wheel = jw.Wheel(
        D=D, b=0.99 * D, P_w=47430.043761329434, h=D / 2 * 0.4923352673247343, k_e=3.6151523720669975e-255
    )
    load = jw.Load(W=1.7538862853741009)
    old = jw.performance(soil, wheel, load, -0.48553530516096577, options=ILLINOIS)
    assert bool(old.valid)
    for solver in ("secant", "newton"):
        new = jw.performance(soil, wheel, load, -0.48553530516096577, options=jw.ModelOptions(solver=solver))
        assert bool(new.valid), solver
        assert float(new.z) == pytest.approx(float(old.z), rel=1e-12), solver
        assert abs(float(new.Fz) - 1.7538862853741009) <= 1e-10 * 1.7538862853741009, solver


def test_driving_lane_with_a_steep_power_law_cell_is_solved():
    # A lane 12 + 6 coarse secant steps left 2.1e-8 W from balance (above the check's
    # sqrt(eps) W: "not found"; tests/test_properties.py found it): a light load on a large
    # wheel in a stiff soil, F_z rising by 10^6 over the scan, steeply convex across the
    # second cell. The 32-point Illinois solver solves it; the default gives the same root.
    soil = jw.Soil(
        c=17065.97480864195,
        phi=0.5868713367777563,
        k_c=215.07265029026007,
        k_phi=2923516.9824715136,
        n=1.261541176139481,
        k=0.013225160659984275,
        lam=0.10274119245631266,
        a_0=0.35194126449018237,
        a_1=0.06589380993005713,
    )
    D = 1.3156619582633726
    h = D / 2 * 0.43767978970810006
    wheel = jw.Wheel(D=D, b=0.7452724199799142 * D, P_w=326.3816966254236, h=h, k_e=0.0)
    load, slip = jw.Load(W=1.0), 6.458227736921931e-08
    old = jw.performance(soil, wheel, load, slip, options=ILLINOIS)
    new = jw.performance(soil, wheel, load, slip)
    assert bool(old.valid) and bool(new.valid)
    assert float(new.z) == pytest.approx(float(old.z), rel=1e-12)
    assert abs(float(new.Fz) - 1.0) <= 1e-10


def test_residual_force_is_the_sections_vertical_force(paper):
    """The dynamic residual's F_z (``vertical_force``: only the integrals F_z needs) is
    ``section_forces``' F_z, on flexible, rigid, driving and braking lanes and on rut
    depths from shallow to the sinkage limit: the skipped integrals feed no F_z term."""
    from jaxwheel._model.dynamic import rut_depth
    from jaxwheel._model.forces import section_forces, vertical_force
    from jaxwheel._model.stress import contact_geometry

    soil, wheels, load = paper
    options = jw.ModelOptions()

    def both(wheel, x, slip):
        static = jw.solve_static(soil, wheel, load, options)
        g = contact_geometry(rut_depth(x, wheel, static, options), soil, wheel, static, slip)
        return vertical_force(g, soil, wheel, options), section_forces(g, soil, wheel, options).Fz

    x = jnp.asarray([0.2, 0.5, 0.8, 1.0])
    slips = jnp.asarray([-0.6, -0.1, 0.0, 0.3, 0.9])
    for wheel in (wheels[1], wheels[2], jw.Wheel.rigid_wheel(0.2, 0.1)):
        f = jax.jit(jax.vmap(jax.vmap(lambda xi, si, w=wheel: both(w, xi, si), (None, 0)), (0, None)))
        fz_residual, fz_sections = (np.asarray(v) for v in f(x, slips))
        assert np.all(np.isfinite(fz_sections)) and np.all(fz_sections > 0)
        np.testing.assert_allclose(fz_residual, fz_sections, rtol=1e-14, atol=0.0)


def test_3d_residual_force_is_the_sections_vertical_force(paper):
    """The same for the 3-D model at slip angles 0 … 60°: ``lateral_vertical_force`` is
    ``lateral_forces``' ``sections.Fz`` (both lateral laws)."""
    from jaxwheel._model.dynamic import rut_depth
    from jaxwheel._model.lateral import lateral_forces, lateral_vertical_force
    from jaxwheel._model.stress import contact_geometry

    soil, wheels, load = paper
    x = jnp.asarray([0.3, 0.7, 1.0])
    slips = jnp.asarray([-0.4, 0.0, 0.5])
    betas = jnp.asarray([0.0, 0.4, 1.05])
    for lateral in ("isotropic", "ishigami"):
        options = jw.ModelOptions(lateral=lateral)

        def both(xi, si, bi, wheel=wheels[2], options=options):
            static = jw.solve_static(soil, wheel, load, options)
            g = contact_geometry(rut_depth(xi, wheel, static, options), soil, wheel, static, si)
            fz = lateral_vertical_force(g, soil, wheel, bi, options)
            return fz, lateral_forces(g, soil, wheel, bi, options).sections.Fz

        grid = [a.ravel() for a in jnp.meshgrid(x, slips, betas, indexing="ij")]
        fz_residual, fz_sections = (np.asarray(v) for v in jax.jit(jax.vmap(both))(*grid))
        assert np.all(np.isfinite(fz_sections)) and np.all(fz_sections > 0)
        np.testing.assert_allclose(fz_residual, fz_sections, rtol=1e-14, atol=0.0)


def _cubic_find(args, options):
    return jw.first_root_secant(_cubic, options, 12, 8, jnp.asarray(0.0), jnp.asarray(2.0), args)


def _cubic_outputs(x, args, options):
    # g = the cubic residual; outputs y = (x² q, p + x): both depend on x and on the args.
    p, q = args
    return _cubic(x, args, options), (x**2 * q, p + x)


def test_solve_and_evaluate_gradient_is_the_closed_form():
    """One VJP of the outputs gives their total derivative through the root (the implicit
    function theorem, jaxwheel._solver.implicit): against dx/dp = −x/g', dx/dq = 1/g', g' = 3x² + p."""
    from jaxwheel._solver.implicit import solve_and_evaluate

    def objective(p, q):
        x, found, (y1, y2) = solve_and_evaluate(_cubic_find, _cubic_outputs, _Perturb(0.0), (p, q))
        return 2.0 * y1 + 3.0 * y2 + 5.0 * x

    p, q = 0.7, 0.9
    x = _cubic_root(p, q)
    dxdp, dxdq = -x / (3 * x**2 + p), 1.0 / (3 * x**2 + p)
    # d/dp [2 x² q + 3 (p + x) + 5 x] and d/dq likewise, with x = x(p, q).
    want_p = 2 * 2 * x * q * dxdp + 3 * (1 + dxdp) + 5 * dxdp
    want_q = 2 * (x**2 + 2 * x * q * dxdq) + 3 * dxdq + 5 * dxdq
    gp, gq = jax.grad(objective, argnums=(0, 1))(jnp.asarray(p), jnp.asarray(q))
    assert float(gp) == pytest.approx(want_p, rel=1e-12)
    assert float(gq) == pytest.approx(want_q, rel=1e-12)
    # The same under vmap (the dynamic solve's lanes) and reverse over reverse.
    ps, qs = jnp.asarray([0.7, 1.3]), jnp.asarray([0.9, 0.4])
    gps, _ = jax.vmap(jax.grad(objective, argnums=(0, 1)))(ps, qs)
    assert float(gps[0]) == pytest.approx(want_p, rel=1e-12)
    h = jax.jacrev(jax.grad(objective))(jnp.asarray(p), jnp.asarray(q))
    step = 1e-5
    fd = (jax.grad(objective)(p + step, q) - jax.grad(objective)(p - step, q)) / (2 * step)
    assert float(h) == pytest.approx(float(fd), rel=1e-7)


def test_solve_and_evaluate_without_a_root_passes_only_the_outputs_partials():
    """No sign change: the placeholder x = hi carries no root gradient; the outputs keep
    their partial derivatives at it (y2 = p + x: dy2/dp = 1, dy1/dq = x² = 4)."""
    from jaxwheel._solver.implicit import solve_and_evaluate

    def y(p, q):
        x, found, (y1, y2) = solve_and_evaluate(_cubic_find, _cubic_outputs, _Perturb(0.0), (p, q))
        return y1 + y2, found

    (gp, gq), found = jax.grad(y, argnums=(0, 1), has_aux=True)(jnp.asarray(0.5), jnp.asarray(20.0))
    assert not bool(found)
    assert float(gp) == 1.0 and float(gq) == 4.0


def _one_vjp(args, options):
    from jaxwheel._model.dynamic import _contact_state, _solve_rut_variable
    from jaxwheel._solver.implicit import solve_and_evaluate

    return solve_and_evaluate(_solve_rut_variable, _contact_state, options, args)


def test_dynamic_gradient_matches_the_separate_implicit_solve(paper):
    """The dynamic solve's one-VJP gradient (solve_and_evaluate) equals the gradient of the
    root finder's own implicit VJP followed by the forces differentiated separately (an
    independent construction of the same gradient), on every Performance output, 2-D and 3-D."""
    from jaxwheel._model.dynamic import _contact_state, _solve_rut_variable

    soil, wheels, load = paper
    wheel = wheels[2]
    slips = jnp.asarray([-0.4, 0.1, 0.6])

    def separate(args, options):
        x, found = _solve_rut_variable(args, options)  # the finder's custom VJP
        return x, found, _contact_state(x, args, options)[1]

    for options, beta in ((jw.ModelOptions(), None), (jw.ModelOptions(lateral="ishigami"), 0.35)):

        def total(params, solve, options=options, beta=beta):
            P, k_phi, n = params
            w, so = wheel.replace(P_w=P), soil.replace(k_phi=k_phi, n=n)
            static = jw.solve_static(so, w, load, options)

            def lane(s):
                args = (so, w, load, static, s) + (() if beta is None else (jnp.asarray(beta),))
                _, _, (g, sec, Fy, Mz) = solve(args, options)
                return g.z * 1e3 + sec.H + sec.T + sec.R_c + Fy + Mz

            return jnp.sum(jax.vmap(lane)(slips))

        x0 = (jnp.asarray(5000.0), soil.k_phi, soil.n)
        g_new = jax.jit(jax.grad(lambda p, total=total: total(p, _one_vjp)))(x0)
        g_old = jax.jit(jax.grad(lambda p, total=total: total(p, separate)))(x0)
        for a, b in zip(g_new, g_old, strict=True):
            assert np.isfinite(float(b)) and float(b) != 0.0
            assert float(a) == pytest.approx(float(b), rel=1e-12)
