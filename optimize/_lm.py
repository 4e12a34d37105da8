"""Levenberg–Marquardt for small dense least-squares problems, on the host.

Minimises S(u) = ½ ‖r(u)‖² given a function returning r and J = dr/du. Marquardt's
diagonal scaling (the running maximum of diag JᵀJ), Nielsen's damping update, and
MINPACK's stopping tests (gtol on the cosines between r and the columns of J, ftol on
the relative decrease, xtol on the step). ``tests/test_fit.py`` checks that it finds
the minimiser ``scipy.optimize.least_squares(method="lm")`` (MINPACK) finds.

Why no library solver: the allowed dependencies have no maintained JAX
Levenberg–Marquardt (optax has none, jaxopt is archived, optimistix is not a
dependency), and scipy's MINPACK cannot take the fit's exact Jacobian together with
its "no model solution here" answer (a trial step where the model has no equilibrium
is a rejected step with infinite cost, not an error). The problem has a handful of
parameters, so the solve is a p×p dense system.

References: Levenberg (1944), Marquardt (1963); Nielsen (1999) "Damping parameter in
Marquardt's method", IMM-REP-1999-05; Moré (1978), the MINPACK tests.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

#: ``fun(u) -> (r, J)``: residuals (m,) and their Jacobian (m, p).
Residuals = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]


def finite(r: np.ndarray, J: np.ndarray) -> bool:
    return bool(np.all(np.isfinite(r)) and np.all(np.isfinite(J)))


def cost(r: np.ndarray, J: np.ndarray) -> float:
    """S = ½ rᵀr, or inf where the model has no solution or a wild trial step overflows."""
    if not finite(r, J):
        return math.inf
    with np.errstate(over="ignore", invalid="ignore"):
        c = 0.5 * float(r @ r)
        finite_grad = bool(np.all(np.isfinite(J.T @ r)))
    return c if (math.isfinite(c) and finite_grad) else math.inf


def _converged_at_start(cost_: float, A, g, gtol: float) -> str | None:
    """The zero-residual and gtol tests at the current point (None: go on)."""
    rnorm = math.sqrt(2 * cost_)
    if rnorm == 0.0:
        return "zero residual"
    colnorm = np.sqrt(np.diag(A))
    with np.errstate(divide="ignore", invalid="ignore"):
        cosines = np.where(colnorm > 0, np.abs(g) / (colnorm * rnorm), 0.0)
    if float(np.max(cosines)) <= gtol:
        return "gradient tolerance (gtol)"
    return None


def levenberg_marquardt(
    fun: Residuals, u0: np.ndarray, max_iter: int, gtol: float, ftol: float, xtol: float
) -> tuple[np.ndarray, float, bool, str, int]:
    """LM from ``u0``. Returns (u, S, converged, why, iterations)."""
    r, J = fun(u0)
    S = cost(r, J)
    if not math.isfinite(S):
        return u0, math.inf, False, "model has no solution at the start", 0
    u = np.asarray(u0, np.float64)
    A, g = J.T @ J, J.T @ r
    D = np.maximum(np.diag(A), 1e-300)
    mu = 1e-3 * float(np.max(D))
    nu = 2.0
    for it in range(1, max_iter + 1):
        D = np.maximum(D, np.diag(A))
        why = _converged_at_start(S, A, g, gtol)
        if why is not None:
            return u, S, True, why, it - 1
        try:
            h = np.linalg.solve(A + mu * np.diag(D), -g)
        except np.linalg.LinAlgError:
            mu *= nu
            nu *= 2
            continue
        if np.linalg.norm(h) <= xtol * (np.linalg.norm(u) + xtol):
            return u, S, True, "step tolerance (xtol)", it - 1
        r_new, J_new = fun(u + h)
        S_new = cost(r_new, J_new)
        predicted = 0.5 * float(h @ (mu * D * h - g))
        rho = (S - S_new) / predicted if predicted > 0 else -1.0
        if rho > 0:
            small = (S - S_new) <= ftol * S
            u, r, J, S = u + h, r_new, J_new, S_new
            A, g = J.T @ J, J.T @ r
            mu *= max(1.0 / 3.0, 1.0 - (2.0 * rho - 1.0) ** 3)
            nu = 2.0
            if small:
                return u, S, True, "cost tolerance (ftol)", it
        else:
            mu *= nu
            nu *= 2.0
            if not math.isfinite(mu) or mu > 1e300:
                return u, S, False, "damping overflow", it
    return u, S, False, f"iteration limit ({max_iter})", max_iter
