"""Soil identification (optimize.fit_soil): recovery, uncertainty coverage, identifiability, CSV input.

Compile time dominates: every fit here uses one of two compiled model functions (a flexible
and a rigid wheel), 16 rows each, whatever parameters are fitted.
"""

from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np
import pytest
from jaxwheel.optimize import (
    FitOptions,
    IdentifiabilityWarning,
    WheelData,
    fit_soil,
    read_csv,
    synthetic_data,
    write_csv,
)

import jaxwheel as jw

SLIPS8 = np.array([-0.6, -0.3, -0.1, 0.05, 0.2, 0.4, 0.6, 0.9])
#: LM only, from the given start (the multi-start phase is tested once, in the flexible case).
FAST = FitOptions(n_starts=1, adam_steps=0)
ALL = ("drawbar_N", "torque_Nm", "sinkage_m")


def _truth(soil, names):
    return {n: float(np.asarray(getattr(soil, n))) for n in names}


def _only(data: WheelData, quantities) -> WheelData:
    return dataclasses.replace(
        data,
        values={q: data.values[q] for q in quantities},
        sigma={q: data.sigma[q] for q in quantities if q in data.sigma},
    )


@pytest.fixture(scope="module")
def flex():
    """P_w = 10 kPa at 60 and 80 N: flexible at both loads (θ_t ≈ 5°, 10°), with the
    stress peak θ_m ahead of the flat section so that a_1 acts on the data."""
    wheel = jw.paper_wheel(10000.0)
    soil = jw.paper_soil()
    data = synthetic_data(soil, wheel, [60.0, 80.0], SLIPS8, quantities=ALL)
    st = jw.static_state(soil, wheel, jw.Load(W=np.array([60.0, 80.0])))
    assert not np.any(np.asarray(st.rigid)), "test design: both loads must give a flexible wheel"
    return soil, wheel, data


@pytest.fixture(scope="module")
def rigid_pair():
    """Two rigid wheels of widths 0.1 and 0.05 m (8 slips each). One width alone cannot
    separate k_c from k_phi: a rigid wheel sees only k_c/b + k_phi (eqs 2, 5)."""
    soil = jw.paper_soil()
    wheels = [jw.Wheel.rigid_wheel(D=0.2, b=0.1), jw.Wheel.rigid_wheel(D=0.2, b=0.05)]
    datas = [synthetic_data(soil, w, [49.05], SLIPS8, quantities=ALL) for w in wheels]
    return soil, wheels, datas


def test_flexible_noiseless_recovery_multistart(flex):
    soil, wheel, data = flex
    truth = _truth(soil, ("k_c", "k_phi", "a_1"))
    guess = soil.replace(k_c=3000.0, k_phi=5.0e5, a_1=0.02)
    fit = fit_soil(data, wheel, guess, options=FitOptions(n_starts=3, adam_steps=20, lm_starts=2))
    assert fit.converged, fit.message
    for name, value in truth.items():
        assert abs(fit.params[name] / value - 1) < 1e-4, (name, fit.params[name], value)
    assert fit.non_identifiable == ()
    assert set(fit.rms) == set(ALL) and all(v < 1e-6 for v in fit.rms.values())
    js = fit.to_json()
    assert js["schema"] == "jaxwheel-fit/1" and js["n_rows"] == 16
    assert list(js["params"]) == ["k_c", "k_phi", "a_1"]
    assert np.asarray(js["correlation"]).shape == (3, 3)


def test_rigid_noiseless_recovery_two_widths(rigid_pair):
    soil, wheels, datas = rigid_pair
    truth = _truth(soil, ("k_c", "k_phi", "a_1"))
    guess = soil.replace(k_c=2500.0, k_phi=6.0e5, a_1=0.05)
    fit = fit_soil(datas, wheels, guess, options=FAST)
    assert fit.converged, fit.message
    for name, value in truth.items():
        assert abs(fit.params[name] / value - 1) < 1e-4, (name, fit.params[name], value)
    assert fit.non_identifiable == ()


def test_rigid_one_width_flags_k_c_k_phi(rigid_pair):
    """From one rigid width, k_c and k_phi enter only as k_c/b + k_phi: the fit must say so
    (singular JᵀWJ, infinite standard errors) instead of reporting numbers for them."""
    soil, wheels, datas = rigid_pair
    with pytest.warns(IdentifiabilityWarning, match="k_c, k_phi"):
        fit = fit_soil(datas[0], wheels[0], soil.replace(k_c=2500.0, a_1=0.05), options=FAST)
    assert set(fit.non_identifiable) == {"k_c", "k_phi"}
    assert math.isinf(fit.stderr["k_c"]) and math.isinf(fit.stderr["k_phi"])
    assert math.isfinite(fit.stderr["a_1"])
    # What the data do fix is the combined modulus k_c/b + k_phi and a_1.
    b = 0.1
    k_fit = fit.params["k_c"] / b + fit.params["k_phi"]
    assert abs(k_fit / (1.37e3 / b + 8.14e5) - 1) < 1e-6
    assert abs(fit.params["a_1"] / 0.15 - 1) < 1e-4


def _fit_coverage_script():
    """docs/scripts/fit_coverage.py, the 40-draw coverage study, as a module."""
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "docs" / "scripts" / "fit_coverage.py"
    spec = importlib.util.spec_from_file_location("fit_coverage", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_standard_errors_on_the_first_draws_of_the_coverage_study():
    """docs/scripts/fit_coverage.py (2 % noise, σ estimated from the residuals, k_c, k_phi,
    a_1 from two rigid widths: 40 draws, within 2 SE ≥ 33 and mean z² in [0.5, 1.7]) on
    its first 8 draws.

    z = (fit − truth)/SE: with right SE the 24 scores have mean z² ≈ 1 (≈ χ²₂₄/24 were
    they independent: in [0.4, 1.9] with probability 0.99); SE twice too large give
    ≈ 0.25, half as large ≈ 4, and both fail. No |z| beyond 3.5 (P ≈ 5e-4 each).
    """
    z = _fit_coverage_script().standard_scores(8)
    scores = np.concatenate(list(z.values()))
    assert scores.shape == (24,) and np.all(np.isfinite(scores))
    assert np.max(np.abs(scores)) <= 3.5, z
    assert 0.4 <= float(np.mean(scores**2)) <= 1.9, z


LARGE = ("k_phi", "n", "c", "phi", "k")


@pytest.fixture(scope="module")
def one_load(flex):
    """A single-wheel campaign at one load, 16 slips, noiseless."""
    soil, wheel, _ = flex
    return soil, wheel, synthetic_data(soil, wheel, [70.0], np.linspace(-0.6, 0.9, 16), quantities=ALL)


def test_large_set_from_all_quantities(one_load):
    soil, wheel, data = one_load
    guess = soil.replace(k_phi=6.5e5, n=1.1, c=600.0, phi=math.radians(33.0), k=0.025)
    with warnings.catch_warnings():
        # k_phi and n are strongly correlated (the classic Bekker trade-off): a warning, not a flag.
        warnings.simplefilter("ignore", IdentifiabilityWarning)
        fit = fit_soil(data, wheel, guess, params=LARGE, options=FAST)
    assert fit.converged, fit.message
    for name, value in _truth(soil, LARGE).items():
        assert abs(fit.params[name] / value - 1) < 1e-5, (name, fit.params[name], value)
    assert fit.non_identifiable == ()


def test_large_set_from_drawbar_pull_alone_is_flagged(one_load):
    soil, wheel, data = one_load
    dp = _only(data, ("drawbar_N",))
    with pytest.warns(IdentifiabilityWarning) as record:
        fit = fit_soil(dp, wheel, soil, params=LARGE, options=FAST)
    assert len(fit.non_identifiable) >= 2, fit.warnings
    text = " ".join(str(w.message) for w in record)
    for name in fit.non_identifiable:
        assert name in text
    # The same parameters with sinkage and torque as well are not flagged (previous test).
    full = fit_soil(data, wheel, soil, params=LARGE, options=FAST, warn=False)
    assert full.non_identifiable == ()


def test_csv_round_trip_and_missing_cells(tmp_path, flex):
    soil, wheel, data = flex
    d = synthetic_data(soil, wheel, [60.0, 80.0], SLIPS8, quantities=ALL, noise={"drawbar_N": 0.1}, seed=3)
    path = tmp_path / "d.csv"
    write_csv(d, path, comments=["test"])
    back = read_csv(path)
    np.testing.assert_array_equal(back.slip, d.slip)
    for q in ALL:
        np.testing.assert_array_equal(back.values[q], d.values[q])
    np.testing.assert_array_equal(back.sigma["drawbar_N"], d.sigma["drawbar_N"])
    assert "torque_Nm" not in back.sigma
    # Empty cells: a missing measurement; a missing load takes the caller's; sinkage in mm.
    p2 = tmp_path / "e.csv"
    p2.write_text("slip,load_N,drawbar_N,sinkage_mm\n0.1,,1.5,12\n0.2,40,,13\n")
    e = read_csv(p2, load_N=50.0)
    np.testing.assert_array_equal(e.load_N, [50.0, 40.0])
    assert math.isnan(e.values["drawbar_N"][1])
    np.testing.assert_allclose(e.values["sinkage_m"], [0.012, 0.013])


BAD_CSV = [
    ("no header", "0.1,50,2.0\n0.2,50,3.0\n", 1, "1"),
    ("unknown column", "slip,load_N,drawbar\n0.1,50,2.0\n", 1, "3 (drawbar)"),
    ("missing slip", "load_N,drawbar_N\n50,2.0\n", 1, "(slip)"),
    ("non-numeric cell", "slip,load_N,drawbar_N\n0.1,50,2.0\n0.2,50,abc\n", 3, "3 (drawbar_N)"),
    ("slip outside [-1, 1]", "slip,load_N,drawbar_N\n0.1,50,2.0\n1.5,50,3.0\n", 3, "1 (slip)"),
    ("negative load", "slip,load_N,drawbar_N\n0.1,-50,2.0\n", 2, "2 (load_N)"),
    ("short row", "slip,load_N,drawbar_N\n0.1,50\n", 2, "3"),
    (
        "sigma missing where measured",
        "slip,load_N,drawbar_N,sigma_drawbar_N\n0.1,50,2,0.1\n0.2,50,3,\n",
        3,
        "4 (sigma_drawbar_N)",
    ),
    ("no load", "slip,drawbar_N\n0.1,2.0\n", 1, "(load_N)"),
]


@pytest.mark.parametrize(("case", "text", "line", "column"), BAD_CSV, ids=[c[0] for c in BAD_CSV])
def test_malformed_csv(tmp_path, case, text, line, column):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(ValueError) as err:
        read_csv(path)
    msg = str(err.value)
    assert "\n" not in msg
    assert msg.startswith(f"{path}: line {line}, column {column}: "), msg


def test_in_memory_entry_point_checks():
    d = WheelData.from_arrays([0.0, 0.5], 40.0, drawbar_N=[1.0, np.nan], sinkage_m=[0.01, 0.012])
    assert d.n_rows == 2 and d.quantities == ("drawbar_N", "sinkage_m") and d.n_measured("drawbar_N") == 1
    with pytest.raises(ValueError, match=r"slip\[1\] = 1.2"):
        WheelData.from_arrays([0.0, 1.2], 40.0, drawbar_N=[1.0, 2.0])
    with pytest.raises(ValueError, match=r"load_N\[0\] = -1.0"):
        WheelData.from_arrays([0.0], -1.0, drawbar_N=[1.0])
    with pytest.raises(ValueError, match="no measurement"):
        WheelData.from_arrays([0.0], 10.0)


def test_bad_fit_arguments(flex):
    soil, wheel, data = flex
    with pytest.raises(ValueError, match="unknown name"):
        fit_soil(data, wheel, soil, params=("k_c", "kphi"))
    with pytest.raises(ValueError, match="needs a starting value > 0"):
        fit_soil(data, wheel, soil.replace(c=0.0), params=("c",))


def test_cli_fit_json_and_table(tmp_path, flex, capsys):
    from jaxwheel.cli import main

    soil, wheel, data = flex
    path, out = tmp_path / "flex.csv", tmp_path / "fit.json"
    write_csv(data, path)
    argv = ["fit", str(path), "--D", "0.2", "--b", "0.1", "--pressure", "10000", "--starts", "1"]
    argv += ["--params", "k_phi", "a_1", "--set", "k_phi=7e5", "phi=37.2", "--json", str(out)]
    argv += ["--readings", "paper"]  # the readings the synthetic data were made with
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "k_phi" in text and "±" not in text and "converged: True" in text
    import json

    js = json.loads(out.read_text())
    assert js["schema"] == "jaxwheel-fit/1"
    assert set(js) >= {"params", "stderr", "correlation", "rms", "converged", "n_rows"}
    assert abs(js["params"]["k_phi"] / 8.14e5 - 1) < 1e-4 and js["n_rows"] == 16
    assert abs(js["soil"]["phi"] - math.radians(37.2)) < 1e-12  # --set phi is in degrees


@pytest.mark.parametrize(
    ("extra", "needle"),
    [
        (["--set", "phi"], "NAME=VALUE"),
        (["--params", "kc"], "unknown parameter 'kc'"),
        (["--set", "a_1=0.9"], "a_0"),
    ],
)
def test_cli_fit_bad_arguments(tmp_path, capsys, extra, needle):
    from jaxwheel.cli import main

    path = tmp_path / "d.csv"
    path.write_text("slip,load_N,drawbar_N\n0.1,50,2\n0.3,50,4\n")
    assert main(["fit", str(path), "--D", "0.2", "--b", "0.1", "--rigid", *extra]) == 2
    err = capsys.readouterr().err
    assert needle in err and err.count("\n") == 1


def test_jacobian_matches_finite_differences(flex):
    """The fit's exact derivatives (implicit VJPs through both solves) against central
    differences of the same model outputs, for every soil field."""
    from jaxwheel.optimize._fit_problem import PARAM_NAMES, _outputs_and_jacobian, _row_wheels

    soil, wheel, data = flex
    vec = np.asarray([float(np.asarray(getattr(soil, n))) for n in PARAM_NAMES])
    rw = _row_wheels([wheel], [16], 16)
    opts = jw.ModelOptions()
    y, J, *_ = _outputs_and_jacobian(vec, rw, data.load_N, data.slip, opts)
    J = np.asarray(J)
    for i, name in enumerate(PARAM_NAMES):
        h = 1e-6 * max(abs(vec[i]), 1e-3)
        up, dn = vec.copy(), vec.copy()
        up[i] += h
        dn[i] -= h
        fd = (
            np.asarray(_outputs_and_jacobian(up, rw, data.load_N, data.slip, opts)[0])
            - np.asarray(_outputs_and_jacobian(dn, rw, data.load_N, data.slip, opts)[0])
        ) / (2 * h)
        scale = np.max(np.abs(J[:, :, i]), axis=0) + 1e-300
        err = np.max(np.abs(fd - J[:, :, i]), axis=0) / scale
        assert np.all(err < 1e-5), (name, err)


def test_optimum_agrees_with_scipy_least_squares(rigid_pair):
    """An independent optimiser (scipy MINPACK LM, finite-difference Jacobian) on the same
    weighted residuals finds the same minimum as fit_soil on noisy data."""
    from scipy.optimize import least_squares

    soil, wheels, _ = rigid_pair
    datas = [
        synthetic_data(soil, w, [49.05], SLIPS8, quantities=ALL, rel_noise=0.02, seed=7 + i)
        for i, w in enumerate(wheels)
    ]
    # Parameters whose optimum lies inside their range (scipy's LM is unconstrained).
    names = ["k_phi", "n", "phi", "a_1"]
    fit = fit_soil(datas, wheels, soil.replace(k_phi=7e5), params=names, options=FAST, warn=False)
    assert fit.converged and all(np.isfinite(list(fit.stderr.values())))

    def residuals(x):
        trial = soil.replace(**dict(zip(names, x, strict=True)))
        out = []
        for d, w in zip(datas, wheels, strict=True):
            p = jw.performance(trial, w, jw.Load(W=d.load_N), d.slip)
            for q, field in (("drawbar_N", p.DP), ("torque_Nm", p.T), ("sinkage_m", p.z)):
                out.append((np.asarray(field) - d.values[q]) / d.sigma[q])
        return np.concatenate(out)

    x0 = np.array([float(np.asarray(getattr(soil, n))) for n in names])
    ref = least_squares(residuals, x0, method="lm", x_scale=np.abs(x0), xtol=1e-12, ftol=1e-12)
    assert abs(0.5 * float(ref.fun @ ref.fun) - fit.cost) <= 1e-6 * fit.cost
    for k, n in enumerate(names):
        assert abs(ref.x[k] - fit.params[n]) <= 1e-3 * fit.stderr[n], (n, ref.x[k], fit.params[n])


def test_fits_share_one_compilation(flex, one_load):
    """Fits of other data, other parameter sets and the CLI reuse the compiled model
    (one compile per wheel kind, row bucket and model options)."""
    from jaxwheel.optimize._fit_problem import _outputs_and_jacobian

    soil, wheel, data = flex
    fit_soil(data, wheel, soil.replace(k_phi=7e5), params=("k_phi",), options=FAST)  # compiled here
    before = _outputs_and_jacobian._cache_size()
    fit_soil(data, wheel, soil.replace(k_phi=7e5), params=("k_phi", "phi"), options=FAST)
    fit_soil(one_load[2], wheel, soil.replace(n=1.2), params=("n", "k", "a_0"), options=FAST)
    assert _outputs_and_jacobian._cache_size() == before


def test_levenberg_marquardt_matches_minpack():
    """The fit's LM (optimize._lm) finds MINPACK's minimiser (scipy's least_squares,
    method="lm") on a small nonlinear problem: a two-exponential decay, exact Jacobian."""
    from jaxwheel.optimize._lm import levenberg_marquardt
    from scipy.optimize import least_squares

    t = np.linspace(0.0, 4.0, 25)
    rng = np.random.default_rng(3)
    y = 2.0 * np.exp(-1.3 * t) + 0.5 * np.exp(-0.2 * t) + 0.01 * rng.standard_normal(t.size)

    def r(x):
        return x[0] * np.exp(-x[1] * t) + x[2] * np.exp(-x[3] * t) - y

    def jac(x):
        e1, e2 = np.exp(-x[1] * t), np.exp(-x[3] * t)
        return np.stack([e1, -x[0] * t * e1, e2, -x[2] * t * e2], axis=1)

    x0 = np.array([1.0, 1.0, 1.0, 0.1])
    u, S, ok, why, _its = levenberg_marquardt(lambda x: (r(x), jac(x)), x0, 200, 1e-10, 1e-14, 1e-12)
    ref = least_squares(r, x0, jac=jac, method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15)
    assert ok, why
    np.testing.assert_allclose(u, ref.x, rtol=1e-8)
    assert abs(S - 0.5 * float(ref.fun @ ref.fun)) <= 1e-12 * S
