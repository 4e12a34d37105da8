"""Parameter maps of the fit: unconstrained coordinates u ↔ physical soil parameters.

The positive parameters k_c, k_phi, c, k are log-parametrised (so k_c ≥ 0 is kept
positive too); n ∈ (0, 3) (eq 2's factor 3 − n), phi ∈ (0, π/2) and lam ∈ (0, 1) by a
logistic map; the stress-peak pair keeps a_0 ± |a_1| ∈ (0, 1) (θ_m within the contact
patch for every slip, eq 8): with both fitted, a_0 − a_1 and a_0 + a_1 are each a
logistic of one coordinate; with a_1 alone, a_1 = m·tanh(u) with m = min(a_0, 1 − a_0);
with a_0 alone, a_0 = |a_1| + (1 − 2|a_1|)·σ(u).

The forward map is written once in ``jnp`` (one logistic, :func:`jax.nn.sigmoid`); its
Jacobian G = d(fitted physical)/du comes from :func:`jax.jacfwd`.

Every u maps inside the parameter's valid range (:data:`jaxwheel.PARAMETER_RANGES`), in
floating point too. In float64 σ(u) rounds to exactly 1 for u ≳ 37 and to 0 for
u ≲ −709 (17 and −88 in float32), tanh(u) to ±1 for |u| ≳ 19 (10), which would put φ on 0
or π/2 and n on 3, outside their open ranges (a Gauss–Newton step on a parameter pushed
against its bound can jump that far: the model is flat there). So the logistic
fraction σ(u) is held in [δ, 1 − δ] and tanh(u) in [−(1 − δ), 1 − δ], δ = 4 ε of the
dtype (8.9e-16 in float64), and a log coordinate in [−L, L],
L = min(700, 0.99 |ln(smallest normal)|) (86.5 in float32), so that e^u stays a
positive normal number (XLA's CPU code flushes subnormals to zero) and finite.
Beyond those points the map is flat (zero derivative): an optimiser step that overshoots
lands on the edge of the range, which :meth:`ParamMap.edge_fractions` reports, never
outside it.
"""

from __future__ import annotations

import math

import jax
import jax.numpy as jnp
import numpy as np

import jaxwheel as jw

#: Soil parameter names, the vector order used throughout (CLI, JSON, Python).
PARAM_NAMES: tuple[str, ...] = ("k_c", "k_phi", "n", "c", "phi", "k", "lam", "a_0", "a_1")
#: Fitted by default.
DEFAULT_PARAMS: tuple[str, ...] = ("k_c", "k_phi", "a_1")
#: SI unit of each parameter (phi in rad).
PARAM_UNITS: dict[str, str] = {
    "k_c": "N/m^(n+1)",
    "k_phi": "N/m^(n+2)",
    "n": "-",
    "c": "Pa",
    "phi": "rad",
    "k": "m",
    "lam": "-",
    "a_0": "-",
    "a_1": "-",
}
_LOG = ("k_c", "k_phi", "c", "k")
#: n < 3: eq 2's factor (3 − n) (and the rigid closed form) change sign at n = 3.
_INTERVAL = {"n": (0.0, 3.0), "phi": (0.0, math.pi / 2), "lam": (0.0, 1.0)}
#: Fraction of a bound kept clear when a guess on the bound is mapped to u.
_EDGE = 1e-6
_IDX = {n: i for i, n in enumerate(PARAM_NAMES)}


def _logit(t: float) -> float:
    t = min(max(t, _EDGE), 1 - _EDGE)
    return math.log(t / (1 - t))


def _margins(dtype) -> tuple[float, float]:
    """(δ, L) of the module docstring for ``dtype``: the saturating maps' fraction kept
    clear of each end, and the largest |u| of a log coordinate."""
    fi = jnp.finfo(dtype)
    return 4.0 * float(fi.eps), min(700.0, -0.99 * math.log(float(fi.tiny)))


def _physical(u: jax.Array, base: jax.Array, names: tuple[str, ...]) -> jax.Array:
    """The physical soil vector (9,) at coordinates u of the fitted ``names``, inside
    every parameter's valid range (the clips of the module docstring)."""
    delta, big = _margins(u.dtype)

    def sig(x):
        return jnp.clip(jax.nn.sigmoid(x), delta, 1.0 - delta)

    vec = base
    pos = {n: k for k, n in enumerate(names)}
    for k, name in enumerate(names):
        if name in _LOG:  # a wild trial step is clipped: the model rejects it
            vec = vec.at[_IDX[name]].set(jnp.exp(jnp.clip(u[k], -big, big)))
        elif name in _INTERVAL:
            lo, hi = _INTERVAL[name]
            vec = vec.at[_IDX[name]].set(lo + (hi - lo) * sig(u[k]))
    if "a_0" in pos and "a_1" in pos:
        lo_, hi_ = sig(u[pos["a_0"]]), sig(u[pos["a_1"]])  # a_0 − a_1, a_0 + a_1
        vec = vec.at[_IDX["a_0"]].set((lo_ + hi_) / 2).at[_IDX["a_1"]].set((hi_ - lo_) / 2)
    elif "a_1" in pos:
        a_0 = base[_IDX["a_0"]]
        t = jnp.clip(jnp.tanh(u[pos["a_1"]]), delta - 1.0, 1.0 - delta)
        vec = vec.at[_IDX["a_1"]].set(jnp.minimum(a_0, 1 - a_0) * t)
    elif "a_0" in pos:
        a1 = jnp.abs(base[_IDX["a_1"]])
        vec = vec.at[_IDX["a_0"]].set(a1 + (1 - 2 * a1) * sig(u[pos["a_0"]]))
    return vec


@jw.jit(static_argnames=("names",))
def _physical_and_jacobian(u, base, names):
    cols = np.asarray([_IDX[n] for n in names])
    vec = _physical(u, base, names)
    G = jax.jacfwd(_physical)(u, base, names)[cols]
    return vec, G


class ParamMap:
    """The map of one fit: the fitted ``names``, the other fields held at ``base``."""

    def __init__(self, names: tuple[str, ...], base: np.ndarray):
        self.names = names
        self.base = base
        self.cols = np.asarray([_IDX[n] for n in names])

    def to_u(self, vec: np.ndarray) -> np.ndarray:
        """Coordinates u of a physical vector (a bound is kept ``_EDGE`` clear)."""
        return np.asarray([self._coordinate(name, float(vec[_IDX[name]]), vec) for name in self.names])

    def _coordinate(self, name: str, v: float, vec: np.ndarray) -> float:
        if name in _LOG:
            if not v > 0:
                raise ValueError(
                    f"soil_guess.{name} = {v!r}: a fitted {name} is log-parametrised and "
                    f"needs a starting value > 0 (use --set {name}=VALUE)"
                )
            return math.log(v)
        if name in _INTERVAL:
            lo, hi = _INTERVAL[name]
            return _logit((v - lo) / (hi - lo))
        if name == "a_0":
            a_1 = float(vec[_IDX["a_1"]])
            if "a_1" in self.names:
                return _logit(v - a_1)
            width = 1 - 2 * abs(a_1)
            if width <= 0:
                raise ValueError(f"a_0 cannot be fitted with |a_1| = {abs(a_1)!r} >= 0.5 fixed")
            return _logit((v - abs(a_1)) / width)
        a_0 = float(vec[_IDX["a_0"]])  # a_1
        if "a_0" in self.names:
            return _logit(a_0 + v)
        m = min(a_0, 1 - a_0)
        if m <= 0:
            raise ValueError(f"a_1 cannot be fitted with a_0 = {a_0!r} fixed (needs 0 < a_0 < 1)")
        return math.atanh(min(max(v / m, -1 + _EDGE), 1 - _EDGE))

    def from_u(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Physical soil vector (9,) and G = d(fitted physical)/du (p×p), float64."""
        dtype = jnp.result_type(float)
        vec, G = _physical_and_jacobian(jnp.asarray(u, dtype), jnp.asarray(self.base, dtype), self.names)
        return np.asarray(vec, np.float64), np.asarray(G, np.float64)

    def edge_fractions(self, u: np.ndarray) -> dict[str, float]:
        """How close each fitted coordinate sits to a bound, as a fraction of its range (0 =
        on the bound). Log parameters: value / starting value (0 = driven to zero)."""
        out = {}
        for k, name in enumerate(self.names):
            x = float(u[k])
            if name in _LOG:
                out[name] = (
                    math.exp(min(x, 700.0)) / self.base[_IDX[name]] * 1e2
                )  # 1e-4 <=> 1e-6 of the start
            elif name == "a_1" and "a_0" not in self.names:
                out[name] = 1.0 - abs(math.tanh(x))
            else:
                t = float(jax.nn.sigmoid(x))
                out[name] = min(t, 1.0 - t)
        if "a_0" in self.names and "a_1" in self.names:
            # The pair's coordinates are a_0 − a_1 and a_0 + a_1: name both at either edge.
            f = min(out["a_0"], out["a_1"])
            out["a_0"] = out["a_1"] = f
        return out
