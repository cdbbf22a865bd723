"""Taylor models in balls: numerics.taylor's polynomials with acb coefficients and a sup-norm remainder.

A :class:`numerics.taylor.Taylor` on a :class:`BallTaylorBasis` is f = p + r with p a polynomial
of acb coefficients and |r(s)| <= rad on [0, 1] (an arb upper bound): the basis is
``rigorous``, so every operation of the tree evaluator carries the remainder (sums add it,
products take |p| rad_q + |q| rad_p + rad_p rad_q with |p| <= sum |c_n| on [0, 1], the
truncation of a product moves the dropped coefficients' sum |c_n| into it, an integral over
[0, 1] or [0, s] keeps it, a point value is widened by it).  Products are flint's acb_poly
products (balls, so no coefficient is rounded inward).  A field's derivatives take their
remainder from the field's ``tails`` (the series majorant of :mod:`numerics.proof.series`).
"""
from __future__ import annotations

from ..taylor import Taylor, TaylorBasis
from .exact import _need_flint, acb, arb, flint, fmpq  # noqa: F401 (doctests)

__all__ = ["BallTaylorBasis", "upper"]


def upper(x):
    """An exact nonnegative arb at least x (x an arb or a number)."""
    x = x if isinstance(x, arb) else arb(x)
    u = x.upper()
    return u if u > 0 else arb(0)


def _exact_zero(c):
    if not isinstance(c, acb):
        c = acb(c)
    return c.is_exact() and c.is_zero()


def _ball_sum(xs):
    total = acb(0)
    for x in xs:
        total += x
    return total


class BallTaylorBasis(TaylorBasis):
    """The scalar hooks of :class:`numerics.taylor.Taylor` in acb balls, remainders tracked.

    e^s from 30 terms, |remainder| <= 1/30! e (Lagrange): int_0^1 e^(2s) ds = (e^2 - 1)/2 in a ball.

    >>> _need_flint()
    >>> from mpmath import mp
    >>> with flint.ctx.workdps(30):
    ...     B = BallTaylorBasis()
    ...     e = Taylor.from_function(B, [acb(1) / arb.fac_ui(n) for n in range(31)],
    ...                              tails=lambda j: arb(3) / arb.fac_ui(31 - j))
    ...     J = (e * e).integral01()
    ...     print(J.contains((acb(1).exp() ** 2 - 1) / 2), J.rad() < 1e-27)
    True True
    """

    rigorous = True
    number = scalar = staticmethod(lambda v: acb(v))
    is_zero = staticmethod(_exact_zero)
    conj = staticmethod(lambda c: c.conjugate())
    fsum = staticmethod(_ball_sum)

    @staticmethod
    def rational(fr):
        return acb(fmpq(fr.numerator, fr.denominator))

    @staticmethod
    def imag_unit():
        return acb(0, 1)

    @staticmethod
    def point(s):
        return s if isinstance(s, acb) else acb(s)

    @staticmethod
    def mul(p, q):
        prod = flint.acb_poly([acb(c) for c in p]) * flint.acb_poly([acb(c) for c in q])
        return prod.coeffs() or [acb(0)]

    @staticmethod
    def upper(x):
        return upper(x)

    @staticmethod
    def zero_rad():
        return arb(0)

    @staticmethod
    def is_zero_rad(r):
        return r == 0

    @staticmethod
    def widen(z, rad):
        """z plus the complex square [-rad, rad] + i [-rad, rad] (contains the disc of radius rad)."""
        if rad == 0:
            return z
        return acb(z) + acb(arb(0, rad), arb(0, rad))

    def abs_sum(self, coefs):
        total = arb(0)
        for c in coefs:
            total += abs(acb(c)).upper()
        return upper(total)

    def trim(self, coefs):
        """Cut the top coefficients whose sum |c_n| is at most 2^-prec times the whole sum;
        that sum (an upper bound) is returned, to go into the remainder."""
        mags = [abs(acb(c)).upper() for c in coefs]
        total = arb(0)
        for m in mags:
            total += m
        tol = total * arb(2) ** (-flint.ctx.prec)
        acc, n = arb(0), len(coefs)
        while n > 1 and acc + mags[n - 1] <= tol:
            acc += mags[n - 1]
            n -= 1
        return list(coefs[:n]), upper(acc)
