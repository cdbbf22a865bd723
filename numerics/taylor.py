"""Truncated power series in s on [0, 1]: the function type of the tree evaluator for entire fields.

Solutions of a linear ODE with polynomial coefficients (the distributed follower load's
varphi'''' + F (1 - s) varphi'' + lambda varphi = 0) are entire functions, not exponential
polynomials, so :mod:`numerics.expoly` does not hold them.  A :class:`Taylor` is
f(s) = sum_(n <= N) c_n s^n + r(s) with |r(s)| <= rad on [0, 1]:

* sums, products (exact polynomial products), scalar multiples, integer powers, conjugation
  (s real), d/ds, F(s) = int_0^s f (F(0) = 0 exactly), int_0^1 f (exact: sum c_n / (n + 1)) and
  evaluation at a point are the operations :class:`numerics.tree_closed.Evaluator` needs;
* every result is truncated at the degree where the dropped tail, sum |c_n| over the dropped
  n (a bound of its sup norm on [0, 1]), is below the working precision's unit 2^-p times
  sum |c_n| of the whole polynomial: products of entire functions are entire, their Taylor
  coefficients fall off factorially, and the dropped part is what a rounding of every
  coefficient costs anyway.

The scalar type is the basis's (:class:`TaylorBasis`: mpmath; :class:`numerics.proof.series`
gives acb balls): with a rigorous basis the remainder bound ``rad`` is carried through every
operation (|f g - p q| <= |p| rad_g + |q| rad_f + rad_f rad_g with |p| <= sum |c_n| on [0, 1]),
so a tree evaluates to a ball that contains the exact value.  d/ds is exact for a polynomial;
a field's remainder has no derivative bound of its own, so a field carries ``tails``, the
remainder bounds of its derivatives, from the solver's majorant (:mod:`numerics.series`).

>>> with mp.workdps(20):
...     B = TaylorBasis()
...     e = Taylor.from_function(B, [1 / mp.factorial(n) for n in range(40)])   # e^s
...     mp.nstr((e * e).integral01().real, 15), mp.nstr(e.antiderivative()(1), 15)   # (e^2 - 1)/2, e - 1
('3.19452804946533', '1.71828182845905')
"""
from __future__ import annotations

import functools
import operator
from fractions import Fraction

from mpmath import libmp, mp

try:        # gmpy2's integers multiply large operands far faster than Python's
    from gmpy2 import mpz as _BIG
except ImportError:  # pragma: no cover
    _BIG = int

__all__ = ["TaylorBasis", "Taylor"]


class TaylorBasis:
    """The scalar hooks of :class:`Taylor` (the tree evaluator's Basis interface) in mpmath.

    ``functions`` names the function type, so :class:`numerics.tree_closed.Evaluator` builds
    ``["var", name]`` and constants as Taylor polynomials; ``rigorous`` False: no remainder is
    tracked (the truncation is below the working precision, like any rounding).
    """

    rigorous = False
    number = staticmethod(mp.mpc)
    scalar = staticmethod(mp.mpf)
    is_zero = staticmethod(operator.not_)
    conj = staticmethod(mp.conj)
    fsum = staticmethod(mp.fsum)

    @property
    def functions(self):
        return Taylor

    @staticmethod
    def rational(fr):
        """The exact rational fr (a Fraction) as a scalar."""
        return mp.mpf(fr.numerator) / fr.denominator if fr.denominator != 1 else mp.mpf(fr.numerator)

    @staticmethod
    def imag_unit():
        return mp.mpc(0, 1)

    @staticmethod
    def point(s):
        return s if isinstance(s, (mp.mpf, mp.mpc)) else mp.mpf(s)

    def unit(self):
        """The relative size of the truncation: 2^-p at the working precision."""
        return mp.eps

    # -- the polynomial kernel (the ball basis replaces it with flint's acb_poly) --------------
    @staticmethod
    def mul(p, q):
        """Coefficients of the product of two polynomials (ascending lists of mpmath numbers),
        each coefficient with an absolute error below 2^-(prec + 8) max |p| max |q| times the
        length (:func:`_fixed_mul`)."""
        return _fixed_mul(p, q)

    def trim(self, coefs):
        """(coefs, dropped): the list cut where the dropped tail's sum |c_n| is at most the
        unit times the whole sum (a non-rigorous basis reports dropped = 0).  Decided on binary
        exponents: |c| < 2^e(c), max |c| >= 2^(E-1), so dropping every c_n of a tail with
        e(c_n) + bits(len) <= E - 1 - prec drops at most 2^-prec max |c|."""
        ex = [_exponent(c) for c in coefs]
        top = max(ex, default=None)
        if top is None:
            return [], 0
        limit = top - 1 - mp.prec - len(coefs).bit_length()
        n = len(coefs)
        while n > 1 and ex[n - 1] <= limit:
            n -= 1
        return coefs[:n], 0

    def abs_sum(self, coefs):
        """An upper bound of sup |p| on [0, 1]: sum |c_n| (only for a rigorous basis)."""
        return 0

    def zero_rad(self):
        return 0


def _exponent(c):
    """e with |c| < 2^e (a very negative e for an exact zero), from the binary representation."""
    if isinstance(c, mp.mpc):
        parts = (c.real._mpf_, c.imag._mpf_)
    elif isinstance(c, mp.mpf):
        parts = (c._mpf_,)
    else:
        parts = (mp.mpf(c)._mpf_,)
    best = -(1 << 62)
    for _sign, man, exp, bc in parts:
        if man:
            best = max(best, exp + bc + 1)
    return best


def _fixed(coefs, prec):
    """(re ints, im ints, e): coefficient x ~ (re + i im) 2^-e, e set so the largest part has
    prec + 8 bits (the smaller ones keep the same absolute quantum)."""
    parts = []
    for x in coefs:
        if isinstance(x, mp.mpc):
            parts.append((x.real._mpf_, x.imag._mpf_))
        else:
            parts.append((mp.mpf(x)._mpf_, libmp.fzero))
    top = max((m[2] + m[3] for pair in parts for m in pair if m[1]), default=None)
    if top is None:
        return None
    e = prec + 8 - top

    def to_int(m):
        sign, man, exp, _ = m
        if not man:
            return 0
        sh = exp + e
        v = man << sh if sh >= 0 else man >> -sh
        return -v if sign else v
    return [to_int(a) for a, _ in parts], [to_int(b) for _, b in parts], e


@functools.lru_cache(maxsize=256)
def _bias(k, n):
    """sum_(i<n) 2^(k-1) 2^(k i): added to a packed number, every k-bit digit becomes
    nonnegative (|digit| < 2^(k-1)), so the digits are plain bytes with no carries between them."""
    return (((1 << (k * n)) - 1) // ((1 << k) - 1)) << (k - 1)


def _pack(ints, k):
    """sum_i ints[i] 2^(k i) (k a multiple of 8, |ints[i]| < 2^(k-1)), in linear time."""
    kb, half = k // 8, 1 << (k - 1)
    raw = b"".join((v + half).to_bytes(kb, "little") for v in ints)
    return int.from_bytes(raw, "little") - _bias(k, len(ints))


def _unpack(total, k, n):
    """The n signed k-bit digits of total = sum_i r_i 2^(k i), |r_i| < 2^(k-1)."""
    kb, half = k // 8, 1 << (k - 1)
    raw = (int(total) + _bias(k, n)).to_bytes(kb * n, "little")
    return [int.from_bytes(raw[i * kb:(i + 1) * kb], "little") - half for i in range(n)]


def _fixed_mul(p, q):
    """p q by Kronecker substitution on fixed-point integers: each polynomial scaled to
    integers at its own exponent, packed into one integer per part with k bits a coefficient
    (enough for any coefficient of the product, signed), three big products (Karatsuba on the
    complex parts), unpacked and scaled back."""
    prec = mp.prec
    fp, fq = _fixed(p, prec), _fixed(q, prec)
    n = len(p) + len(q) - 1
    if fp is None or fq is None:
        return [mp.mpf(0)] * n
    (pr, pi, ep), (qr, qi, eq) = fp, fq
    k = 2 * (prec + 8) + max(len(p), len(q)).bit_length() + 4
    k += -k % 8
    A, B, Cc, Dd = (_BIG(_pack(x, k)) for x in (pr, pi, qr, qi))
    rr, ii = A * Cc, B * Dd
    mixed = (A + B) * (Cc + Dd) - rr - ii
    re, im = _unpack(int(rr - ii), k, n), _unpack(int(mixed), k, n)
    e = -(ep + eq)
    make = libmp.from_man_exp
    return [mp.make_mpc((make(a, e, prec, "n"), make(b, e, prec, "n"))) for a, b in zip(re, im)]


class Taylor:
    """f(s) = sum c_n s^n + r(s), |r| <= rad on [0, 1] (rad tracked only on a rigorous basis).

    ``tails`` (optional): j -> a bound of the j-th derivative's remainder on [0, 1]; a field
    from a series solver has it, and only such a function may be differentiated when its
    remainder is not exactly zero.
    """

    __slots__ = ("basis", "c", "rad", "tails", "order")

    def __init__(self, basis, coefs, rad=None, tails=None, order=0, trim=True):
        self.basis = basis
        dropped = 0
        coefs = list(coefs)
        if trim and coefs:
            coefs, dropped = basis.trim(coefs)
        self.c = coefs
        self.rad = (rad if rad is not None else basis.zero_rad()) + dropped if basis.rigorous \
            else 0
        self.tails = tails
        self.order = order       # the derivative order of the field this is (for ``tails``)

    # -- construction -------------------------------------------------------------------------
    @classmethod
    def constant(cls, basis, c):
        return cls(basis, [c])

    @classmethod
    def monomial(cls, basis, c, k=0, key=None):
        """c s^k (``key`` is the exponential polynomials' exponent: always 0 here)."""
        return cls(basis, [0] * k + [c], trim=False)

    @classmethod
    def from_function(cls, basis, coefs, tails=None):
        """A field: Taylor coefficients and the remainder bounds of its derivatives (j -> bound)."""
        rad = tails(0) if tails is not None else None
        return cls(basis, coefs, rad, tails, 0, trim=False)

    # -- algebra ------------------------------------------------------------------------------
    def _coerce(self, other):
        return other if isinstance(other, Taylor) else Taylor(self.basis, [other], trim=False)

    def __add__(self, other):
        other = self._coerce(other)
        p, q = (self.c, other.c) if len(self.c) >= len(other.c) else (other.c, self.c)
        out = list(p)
        for i, b in enumerate(q):
            out[i] += b
        return Taylor(self.basis, out, self._radsum(other))

    __radd__ = __add__

    def _radsum(self, other):
        return self.rad + other.rad if self.basis.rigorous else None

    def __neg__(self):
        return Taylor(self.basis, [-a for a in self.c], self.rad if self.basis.rigorous else None,
                      trim=False)

    def __sub__(self, other):
        return self + (-self._coerce(other))

    def __rsub__(self, other):
        return self._coerce(other) - self

    def scale(self, c):
        B = self.basis
        rad = abs(c) * self.rad if B.rigorous else None
        if B.rigorous:
            rad = B.upper(rad)
        return Taylor(B, [c * a for a in self.c], rad, trim=False)

    def __mul__(self, other):
        if not isinstance(other, Taylor):
            return self.scale(other)
        B = self.basis
        if not self.c or not other.c:
            prod = []
        else:
            prod = B.mul(self.c, other.c)
        rad = None
        if B.rigorous:
            rad = B.upper(B.abs_sum(self.c) * other.rad + B.abs_sum(other.c) * self.rad
                          + self.rad * other.rad)
        return Taylor(B, prod, rad)

    __rmul__ = __mul__

    def __pow__(self, n):
        if not isinstance(n, int) or n < 0:
            raise ValueError("Taylor ** n needs an integer n >= 0, got %r" % (n,))
        out = Taylor(self.basis, [self.basis.scalar(1)], trim=False)
        base = self
        while n:
            if n & 1:
                out = out * base
            n >>= 1
            if n:
                base = base * base
        return out

    def conj(self):
        """conj(f(s)) for real s: conjugate coefficients, the same remainder bounds."""
        cj = self.basis.conj
        return Taylor(self.basis, [cj(a) for a in self.c], self.rad if self.basis.rigorous else None,
                      self.tails, self.order, trim=False)

    def diff(self, order=1):
        """d^order f / ds^order: exact on the polynomial; the remainder's derivative bound comes
        from the field's ``tails`` (ValueError for a rigorous function without them)."""
        f = self
        for _ in range(order):
            B = f.basis
            rad = None
            if B.rigorous:
                if f.tails is None:
                    if not B.is_zero_rad(f.rad):
                        raise ValueError("the derivative of a remainder needs the field's tail bounds")
                    rad = f.rad
                else:
                    rad = f.tails(f.order + 1)
            coefs = [a * n for n, a in enumerate(f.c)][1:]
            f = Taylor(B, coefs, rad, f.tails, f.order + 1, trim=False)
        return f

    def antiderivative(self):
        """F(s) = int_0^s f: c_n s^(n+1) / (n + 1), and |int_0^s r| <= rad on [0, 1]."""
        B = self.basis
        out = [B.scalar(0)] + [a / (n + 1) for n, a in enumerate(self.c)]
        return Taylor(B, out, self.rad if B.rigorous else None, trim=False)

    def integral01(self):
        """int_0^1 f = sum c_n / (n + 1) (a ball widened by rad on a rigorous basis)."""
        B = self.basis
        total = B.fsum(a / (n + 1) for n, a in enumerate(self.c)) if self.c else B.scalar(0)
        return B.widen(total, self.rad) if B.rigorous else total

    # -- evaluation ---------------------------------------------------------------------------
    def __call__(self, s):
        """f(s) by Horner's rule (0 <= s <= 1 for the remainder bound to hold)."""
        B = self.basis
        s = B.point(s)
        if not self.c:
            out = B.scalar(0)
        else:
            out = self.c[-1]
            for a in reversed(self.c[:-1]):
                out = out * s + a
        return B.widen(out, self.rad) if B.rigorous else out

    def at(self, x):
        return self(self.basis.rational(Fraction(x)))

    def is_constant(self):
        return len(self.c) <= 1

    def constant_value(self):
        if not self.is_constant():
            raise ValueError("Taylor polynomial depends on s")
        return self.c[0] if self.c else self.basis.scalar(0)

    def __len__(self):
        return len(self.c)

    def __repr__(self):
        return "Taylor(degree %d)" % (len(self.c) - 1)
