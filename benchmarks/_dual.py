"""Forward-mode dual numbers over NumPy arrays: the NumPy peer's JVP.

A :class:`Dual` holds a value v and a tangent d (arrays of one shape) and carries
f(v + d ε) = f(v) + f'(v) d ε through the NumPy operations the peer's residual uses:
arithmetic, ``**`` with a constant exponent, the ufuncs sin, cos, tan, arcsin, arccos, arctan, sqrt, exp,
expm1, log, power, maximum, minimum (through ``__array_ufunc__``), and ``np.where``,
``np.clip``, ``np.sum``, ``np.broadcast_to``, ``np.stack`` (through ``__array_function__``).
Comparisons and predicates (``>``, ``np.isfinite``) act on the value. One evaluation of
a residual on Duals gives g and dg/dx together, as ``jax.jvp`` does for jaxwheel; an
operand that is a plain array contributes no tangent (no work is spent on it).

Derivative conventions follow JAX's where the peer must agree with it: ``where`` and
``clip`` pass the tangent of the selected branch (``clip`` the tangent of x strictly
inside the limits, of the limit otherwise).
"""

from __future__ import annotations

import numpy as np


def _parts(x):
    """(value, tangent or None) of a Dual or a plain operand."""
    return (x.v, x.d) if isinstance(x, Dual) else (x, None)


def _add(da, db):
    if da is None:
        return db
    return da if db is None else da + db


def _scale(d, f):
    return None if d is None else d * f


def _make(v, d):
    return Dual(v, np.zeros_like(v) if d is None else np.broadcast_to(d, np.shape(v)))


class Dual:
    """v + d ε with ε² = 0, elementwise over arrays."""

    __slots__ = ("v", "d")

    def __init__(self, v, d):
        self.v, self.d = v, d

    # -- array-like surface -------------------------------------------------------
    @property
    def shape(self):
        return np.shape(self.v)

    @property
    def ndim(self):
        return np.ndim(self.v)

    def __getitem__(self, key):
        return Dual(self.v[key], self.d[key])

    # -- arithmetic ---------------------------------------------------------------
    def __add__(self, o):
        ov, od = _parts(o)
        return _make(self.v + ov, _add(self.d, od))

    __radd__ = __add__

    def __sub__(self, o):
        ov, od = _parts(o)
        return _make(self.v - ov, _add(self.d, None if od is None else -od))

    def __rsub__(self, o):
        return _make(o - self.v, -self.d)

    def __mul__(self, o):
        ov, od = _parts(o)
        return _make(self.v * ov, _add(self.d * ov, _scale(od, self.v)))

    __rmul__ = __mul__

    def __truediv__(self, o):
        ov, od = _parts(o)
        q = self.v / ov
        return _make(q, _add(self.d / ov, None if od is None else -od * q / ov))

    def __rtruediv__(self, o):
        q = o / self.v
        return _make(q, -self.d * q / self.v)

    def __neg__(self):
        return Dual(-self.v, -self.d)

    def __pow__(self, p):
        if isinstance(p, Dual):
            raise TypeError("Dual ** Dual is not needed by the peer")
        if np.isscalar(p) and p == 2:
            return Dual(self.v * self.v, 2.0 * self.v * self.d)
        if np.isscalar(p) and p == 4:
            v2 = self.v * self.v
            return Dual(v2 * v2, 4.0 * v2 * self.v * self.d)
        vp = np.power(self.v, p)
        return _make(vp, p * np.power(self.v, p - 1) * self.d)

    # -- comparisons act on the value ---------------------------------------------
    def __lt__(self, o):
        return self.v < _parts(o)[0]

    def __le__(self, o):
        return self.v <= _parts(o)[0]

    def __gt__(self, o):
        return self.v > _parts(o)[0]

    def __ge__(self, o):
        return self.v >= _parts(o)[0]

    def __eq__(self, o):
        return self.v == _parts(o)[0]

    def __ne__(self, o):
        return self.v != _parts(o)[0]

    __hash__ = None

    # -- NumPy protocols ----------------------------------------------------------
    def __array_ufunc__(self, ufunc, method, *inputs, **kwargs):
        if method != "__call__" or kwargs:
            return NotImplemented
        rule = _UFUNCS.get(ufunc)
        if rule is None:
            # Predicates and comparisons: evaluate on the values.
            if ufunc in _ON_VALUES:
                return ufunc(*(_parts(x)[0] for x in inputs))
            return NotImplemented
        return rule(*inputs)

    def __array_function__(self, func, types, args, kwargs):
        rule = _FUNCTIONS.get(func)
        if rule is None:
            return NotImplemented
        return rule(*args, **kwargs)


def _unary(f, df):
    def rule(x):
        v = f(x.v)
        return Dual(v, df(x.v, v) * x.d)

    return rule


def _power(x, p):
    if isinstance(p, Dual):
        raise TypeError("power with a Dual exponent is not needed by the peer")
    if isinstance(x, Dual):
        return x**p
    return np.power(x, p)


def _select(cond_of_values):
    def rule(a, b):
        av, ad = _parts(a)
        bv, bd = _parts(b)
        take_a = cond_of_values(av, bv)
        v = np.where(take_a, av, bv)
        d = np.where(take_a, 0.0 if ad is None else ad, 0.0 if bd is None else bd)
        return Dual(v, np.broadcast_to(d, np.shape(v)))

    return rule


_UFUNCS = {
    np.add: lambda a, b: a + b if isinstance(a, Dual) else b + a,
    np.subtract: lambda a, b: a - b if isinstance(a, Dual) else b.__rsub__(a),
    np.multiply: lambda a, b: a * b if isinstance(a, Dual) else b * a,
    np.true_divide: lambda a, b: a / b if isinstance(a, Dual) else b.__rtruediv__(a),
    np.negative: lambda x: -x,
    np.sin: _unary(np.sin, lambda v, _: np.cos(v)),
    np.cos: _unary(np.cos, lambda v, _: -np.sin(v)),
    np.tan: _unary(np.tan, lambda v, _: 1.0 / np.cos(v) ** 2),
    np.arcsin: _unary(np.arcsin, lambda v, _: 1.0 / np.sqrt(1.0 - v * v)),
    np.arccos: _unary(np.arccos, lambda v, _: -1.0 / np.sqrt(1.0 - v * v)),
    np.arctan: _unary(np.arctan, lambda v, _: 1.0 / (1.0 + v * v)),
    np.sqrt: _unary(np.sqrt, lambda _, s: 0.5 / s),
    np.exp: _unary(np.exp, lambda _, e: e),
    np.expm1: _unary(np.expm1, lambda v, _: np.exp(v)),
    np.log: _unary(np.log, lambda v, _: 1.0 / v),
    np.power: _power,
    np.maximum: _select(lambda a, b: a >= b),
    np.minimum: _select(lambda a, b: a <= b),
}
_ON_VALUES = (
    np.isfinite,
    np.isnan,
    np.greater,
    np.greater_equal,
    np.less,
    np.less_equal,
    np.equal,
    np.not_equal,
)


def _where(cond, a, b):
    av, ad = _parts(a)
    bv, bd = _parts(b)
    v = np.where(cond, av, bv)
    if ad is None and bd is None:
        return v
    d = np.where(cond, 0.0 if ad is None else ad, 0.0 if bd is None else bd)
    return Dual(v, np.broadcast_to(d, np.shape(v)))


def _clip(x, lo, hi):
    # min(max(x, lo), hi), the tangent of whichever is selected (JAX's clip, ties aside).
    return _select(lambda a, b: a <= b)(_select(lambda a, b: a >= b)(x, lo), hi)


def _sum(x, axis=None):
    return Dual(np.sum(x.v, axis=axis), np.sum(x.d, axis=axis))


def _broadcast_to(x, shape):
    return Dual(np.broadcast_to(x.v, shape), np.broadcast_to(x.d, shape))


def _stack(xs, axis=0):
    xs = [x if isinstance(x, Dual) else Dual(x, np.zeros_like(x)) for x in xs]
    return Dual(np.stack([x.v for x in xs], axis=axis), np.stack([x.d for x in xs], axis=axis))


_FUNCTIONS = {
    np.where: _where,
    np.clip: _clip,
    np.sum: _sum,
    np.broadcast_to: _broadcast_to,
    np.stack: _stack,
}


def value_and_derivative(f, x):
    """(f(x), f'(x)) elementwise for an elementwise f built from the operations above."""
    out = f(Dual(x, np.ones_like(x)))
    if not isinstance(out, Dual):  # f does not depend on x
        return out, np.zeros_like(out)
    return out.v, out.d
