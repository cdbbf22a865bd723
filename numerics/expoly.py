"""Exponential polynomials  f(s) = sum_m P_m(s) e^(m s)  with exact exponent keys.

The eigenfunction varphi (eq. phi def text), the adjoint phi (eq. adjoint def), their conjugates
and the deflection ell_c (eq. ell solution app) are all of this form, and the set is closed under
sums, products, d/ds, int_0^s and conjugation (s real).  So every quadrature of eqs. (alpha beta
gamma quad) and (xi quad), nested ones included, has a closed form with no quadrature error.

An exponent m is stored as an integer vector over a fixed :class:`Basis` (for the filament:
k1, k2, conj k1, conj k2, i kappa), never as a float: terms whose exponents coincide (e.g. a mode
times its conjugate, or e^(k s) e^(-k s)) merge exactly, and m = 0 is decided exactly.  Only the
basis values are numbers, held at the working precision the basis was built at.

Arithmetic happens at the caller's mpmath precision; build the basis and all polynomials inside
one ``mp.workdps(...)`` block.

The algebra is generic over the scalar type: the few scalar operations it needs (the basis value
type, exact-zero test, conjugation, exp, summation, exact rationals, the moments J_k(m)) are methods
of the :class:`Basis`.  :class:`Basis` does them in mpmath; :class:`numerics.balls.BallBasis`
overrides them with rigorous acb ball arithmetic, so the same ExpPoly serves both routes.
"""
from __future__ import annotations

import math
import operator
from fractions import Fraction

from mpmath import mp

__all__ = ["Basis", "ExpPoly", "moment"]

# Below this |m|, int_0^1 s^k e^(m s) ds is summed as a power series: the closed form divides by
# m^(k+1) and loses about (k+1) log10(1/|m|) digits to cancellation.
_SERIES_RADIUS = 1


class Basis:
    """Numeric values b_0..b_{n-1} of the exponent basis and how conjugation permutes them.

    ``conj_map[i] = (j, sign)`` means conj(b_i) = sign * b_j.  An exponent key is a tuple of n
    integers a, meaning m = sum_i a_i b_i.

    The scalar hooks below (mpmath here) are everything ExpPoly and the tree evaluator need to
    know about the coefficient type; a subclass replaces them for another scalar type.

    >>> with mp.workdps(15):
    ...     B = Basis([mp.mpc(1, 2), mp.mpc(1, -2), mp.mpc(0, 3)], [(1, 1), (0, 1), (2, -1)])
    ...     B.value((1, 1, 0)), B.conj_key((2, 0, 1))
    (mpc(real='2.0', imag='0.0'), (0, 2, -1))
    """

    # -- scalar hooks ---------------------------------------------------------------------------
    number = staticmethod(mp.mpc)        # a basis value
    scalar = staticmethod(mp.mpf)        # a real scalar from an integer (divisors, 0, 1)
    coerce = None                        # applied to every stored coefficient (None: as given)
    is_zero = staticmethod(operator.not_)   # exact zero: such coefficients are dropped
    conj = staticmethod(mp.conj)
    exp = staticmethod(mp.exp)
    fsum = staticmethod(mp.fsum)         # sum of an iterable (0 if empty)

    @staticmethod
    def rational(fr):
        """The exact rational fr (a Fraction) as a scalar."""
        return mp.mpf(fr.numerator) / fr.denominator if fr.denominator != 1 else mp.mpf(fr.numerator)

    @staticmethod
    def imag_unit():
        return mp.mpc(0, 1)

    @staticmethod
    def point(s):
        """An evaluation point s as a scalar."""
        return s if isinstance(s, (mp.mpf, mp.mpc)) else mp.mpf(s)

    def moment(self, key, k):
        """J_k(m) = int_0^1 s^k e^(m s) ds (:func:`moment`)."""
        return moment(self, key, k)

    # -------------------------------------------------------------------------------------------
    def __init__(self, values, conj_map, names=None):
        self.values = [self.number(v) for v in values]
        self.conj_map = list(conj_map)
        self.names = list(names) if names else ["b%d" % i for i in range(len(self.values))]
        self.n = len(self.values)
        self.zero = (0,) * self.n
        self._value = {}
        self._exp = {}
        self._moments = {}
        self._exp_extra = {}

    def unit(self, i, sign=1):
        """The key of the exponent sign * b_i."""
        key = [0] * self.n
        key[i] = sign
        return tuple(key)

    def value(self, key):
        """m = sum_i key_i b_i at the working precision (cached)."""
        v = self._value.get(key)
        if v is None:
            v = self.fsum(a * b for a, b in zip(key, self.values) if a) if any(key) else self.number(0)
            self._value[key] = v
        return v

    def exp1(self, key):
        """e^m, i.e. e^(m s) at the tip s = 1 (cached: every definite integral needs it)."""
        v = self._exp.get(key)
        if v is None:
            v = self.exp(self.value(key))
            self._exp[key] = v
        return v

    def exp_extra(self, key):
        """e^m at the current (raised) mpmath precision, cached per precision."""
        k = (key, mp.prec)
        v = self._exp_extra.get(k)
        if v is None:
            v = self._exp_extra[k] = mp.exp(self.value(key))
        return v

    def conj_key(self, key):
        """Key of conj(m) for real s: conj(sum a_i b_i) = sum a_i sign_i b_{j(i)}."""
        out = [0] * self.n
        for i, a in enumerate(key):
            if a:
                j, sign = self.conj_map[i]
                out[j] += sign * a
        return tuple(out)


def _padd(p, q):
    if len(p) < len(q):
        p, q = q, p
    out = list(p)
    for i, c in enumerate(q):
        out[i] += c
    return out


def _pmul(p, q):
    out = [0] * (len(p) + len(q) - 1)
    for i, a in enumerate(p):
        if not a:
            continue
        for j, b in enumerate(q):
            out[i + j] += a * b
    return out


class ExpPoly:
    """sum over exponent keys m of P_m(s) e^(m s); ``terms[key]`` = ascending coefficients of P_m.

    A real example: int_0^1 s e^(-s) e^(2 s) ds = int_0^1 s e^s ds = 1.

    >>> with mp.workdps(20):
    ...     B = Basis([1], [(0, 1)])
    ...     f = ExpPoly(B, {(-1,): [0, 1]}) * ExpPoly(B, {(2,): [1]})
    ...     f.integral01().real
    mpf('1.0')
    """

    __slots__ = ("basis", "terms")

    def __init__(self, basis: Basis, terms=None):
        self.basis = basis
        self.terms = {}
        conv, is_zero = basis.coerce, basis.is_zero
        for key, poly in (terms or {}).items():
            poly = list(poly) if conv is None else [conv(c) for c in poly]
            while len(poly) > 1 and is_zero(poly[-1]):
                poly.pop()
            if len(poly) > 1 or not is_zero(poly[0]):
                self.terms[tuple(key)] = poly

    # -- construction -------------------------------------------------------------------------
    @classmethod
    def constant(cls, basis, c):
        """The constant function c."""
        return cls(basis, {basis.zero: [c]})

    @classmethod
    def monomial(cls, basis, c, k=0, key=None):
        """c s^k e^(m s) for the exponent key m (default 0)."""
        return cls(basis, {key if key is not None else basis.zero: [0] * k + [c]})

    @classmethod
    def from_modes(cls, basis, keys, coefs):
        """sum_j coefs[j] e^(m_j s), the form of varphi and phi (eq. phi def text, adjoint def)."""
        f = cls(basis)
        for key, c in zip(keys, coefs):
            f.terms[key] = _padd(f.terms.get(key, [0]), [c])
        return cls(basis, f.terms)

    # -- algebra ------------------------------------------------------------------------------
    def _coerce(self, other):
        if isinstance(other, ExpPoly):
            return other
        return ExpPoly.constant(self.basis, other)

    def __add__(self, other):
        other = self._coerce(other)
        terms = dict(self.terms)
        for key, poly in other.terms.items():
            terms[key] = _padd(terms[key], poly) if key in terms else list(poly)
        return ExpPoly(self.basis, terms)

    __radd__ = __add__

    def __neg__(self):
        return ExpPoly(self.basis, {k: [-c for c in p] for k, p in self.terms.items()})

    def __sub__(self, other):
        return self + (-self._coerce(other))

    def __rsub__(self, other):
        return self._coerce(other) - self

    def scale(self, c):
        """c f for a scalar c."""
        if self.basis.is_zero(c):
            return ExpPoly(self.basis)
        return ExpPoly(self.basis, {k: [c * a for a in p] for k, p in self.terms.items()})

    def __mul__(self, other):
        if not isinstance(other, ExpPoly):
            return self.scale(other)
        terms = {}
        for k1, p1 in self.terms.items():
            for k2, p2 in other.terms.items():
                key = tuple(a + b for a, b in zip(k1, k2))
                prod = _pmul(p1, p2)
                terms[key] = _padd(terms[key], prod) if key in terms else prod
        return ExpPoly(self.basis, terms)

    __rmul__ = __mul__

    def __pow__(self, n):
        if not isinstance(n, int) or n < 0:
            raise ValueError("ExpPoly ** n needs an integer n >= 0, got %r" % (n,))
        out = ExpPoly.constant(self.basis, 1)
        base = self
        while n:
            if n & 1:
                out = out * base
            n >>= 1
            if n:
                base = base * base
        return out

    def conj(self):
        """conj(f(s)) for real s: conj(c s^k e^(m s)) = conj(c) s^k e^(conj(m) s)."""
        ck, conj = self.basis.conj_key, self.basis.conj
        return ExpPoly(self.basis, {ck(k): [conj(c) for c in p] for k, p in self.terms.items()})

    def diff(self, order=1):
        """d^order f / ds^order: (P e^(m s))' = (P' + m P) e^(m s)."""
        f = self
        for _ in range(order):
            terms = {}
            for key, p in f.terms.items():
                dp = [(i + 1) * p[i + 1] for i in range(len(p) - 1)] or [0]
                if key != f.basis.zero:
                    m = f.basis.value(key)
                    dp = _padd(dp, [m * c for c in p])
                terms[key] = dp
            f = ExpPoly(f.basis, terms)
        return f

    # -- integration --------------------------------------------------------------------------
    def antiderivative(self):
        """F(s) = int_0^s f(p) dp, exactly.

        For m != 0, int P e^(m p) dp = Q e^(m p) with Q' + m Q = P (solved from the top degree
        down), so int_0^s = Q(s) e^(m s) - Q(0).  For m = 0 the polynomial is integrated termwise.
        """
        terms = {}
        const = None
        basis = self.basis
        zero, scalar = basis.zero, basis.scalar
        for key, p in self.terms.items():
            if key == zero:
                terms[zero] = _padd(terms.get(zero, [0]), [0] + [c / scalar(i + 1) for i, c in enumerate(p)])
                continue
            m = self.basis.value(key)
            q = [0] * len(p)
            nxt = 0
            for j in range(len(p) - 1, -1, -1):
                nxt = (p[j] - (j + 1) * nxt) / m if j + 1 < len(p) else p[j] / m
                q[j] = nxt
            terms[key] = q
            const = -q[0] if const is None else const - q[0]
        if const is not None and not basis.is_zero(const):
            terms[zero] = _padd(terms.get(zero, [0]), [const])
        return ExpPoly(self.basis, terms)

    def integral01(self):
        """int_0^1 f(s) ds, summing s^k e^(m s) moments (power series when |m| is small)."""
        basis = self.basis
        is_zero, mom = basis.is_zero, basis.moment
        total = []
        for key, p in self.terms.items():
            for k, c in enumerate(p):
                if not is_zero(c):
                    total.append(c * mom(key, k))
        return basis.fsum(total) if total else basis.scalar(0)

    # -- evaluation ---------------------------------------------------------------------------
    def __call__(self, s):
        """f(s) at a point.  s = 1 and s = 0 use cached exponentials / no exponentials."""
        basis = self.basis
        s = basis.point(s)
        out = []
        for key, p in self.terms.items():
            ps = p[-1]
            for c in reversed(p[:-1]):
                ps = ps * s + c
            if key == basis.zero or s == 0:
                out.append(ps)
            elif s == 1:
                out.append(ps * basis.exp1(key))
            else:
                out.append(ps * basis.exp(basis.value(key) * s))
        return basis.fsum(out) if out else basis.scalar(0)

    def at(self, x):
        """f(x) at an exact rational x (int, Fraction or 'p/q')."""
        return self(self.basis.rational(Fraction(x)))

    def is_constant(self):
        return all(k == self.basis.zero and len(p) == 1 for k, p in self.terms.items())

    def constant_value(self):
        """The value of a constant ExpPoly (ValueError if it depends on s)."""
        if not self.is_constant():
            raise ValueError("ExpPoly depends on s")
        p = self.terms.get(self.basis.zero)
        return p[0] if p else self.basis.scalar(0)

    def __len__(self):
        return sum(len(p) for p in self.terms.values())

    def __repr__(self):
        return "ExpPoly(%d exponents, %d coefficients)" % (len(self.terms), len(self))


def moment(basis, key, k):
    """J_k(m) = int_0^1 s^k e^(m s) ds for the exponent key m.

    m = 0: 1/(k+1).  |m| < 1: sum_n m^n / (n! (n+k+1)) (no cancellation).  Otherwise the
    closed form e^m Q(1) - Q(0), Q' + m Q = s^k, computed with extra bits to cover the
    cancellation of its 1/m^(j+1) terms.

    >>> with mp.workdps(30):
    ...     B = Basis([mp.mpf('1e-3')], [(0, 1)])
    ...     mp.nstr(moment(B, (1,), 2).real, 15)
    '0.333583433361117'
    """
    if key == basis.zero:
        return mp.mpf(1) / (k + 1)
    m = basis.value(key)
    cache = basis._moments
    hit = cache.get((key, k))
    if hit is not None:
        return hit
    if abs(m) < _SERIES_RADIUS:
        eps = mp.eps
        term = mp.mpf(1)
        total = term / (k + 1)
        n = 0
        while True:
            n += 1
            term = term * m / n
            add = term / (n + k + 1)
            total += add
            if abs(add) < eps * abs(total) and n > 2:
                break
        val = total
    else:
        # The closed form's terms k!/m^(j+1) cancel to ~1/(k+1): log2(k!) bits are lost
        # (|m| >= 1 here), covered by 64 extra bits up to k = 20.
        extra = 64 if k <= 20 else 10 + int(k * math.log2(k))
        with mp.extraprec(extra):
            em = basis.exp_extra(key)
            mm = mp.mpc(m)
            q = [0] * (k + 1)
            nxt = 1 / mm
            q[k] = nxt
            for j in range(k - 1, -1, -1):
                nxt = -(j + 1) * nxt / mm
                q[j] = nxt
            val = em * mp.fsum(q) - q[0]
        val = +val
    cache[(key, k)] = val
    return val
