"""Rigorous enclosures of Fc, omega and the coefficients (verification ladder, step 3: balls).

Every number is a ball (midpoint, radius) of python-flint's arb/acb arithmetic, whose operations
round outward, so the true value lies in the ball.  The chain, with no unproven step in between:

1. Threshold (eq. linear homogeneous threshold).  The two real equations
   f(F, omega) = (Re D(i omega; F), Im D(i omega; F)) = 0, with D the dispersion determinant of
   :func:`numerics.linear.dispersion` (same formula: D = g'''(1)^2 + F g''(1)^2 + lambda g(1) g''(1),
   divided differences of the even entire functions sinh(k)/k, cosh(k) of z = k^2), are checked by
   a Krawczyk test around the mpmath value x~:

       K(X) = x~ - Y f(x~) + (I - Y J(X)) (X - x~),   Y ~ J(x~)^(-1),

   with the Jacobian J enclosed over the whole box X by forward-mode derivatives (jets) in ball
   arithmetic.  K(X) inside the interior of X proves that f has exactly one zero in X, and that it
   lies in K(X); iterating X <- K(X) intersect X shrinks the box to the rounding level.  (Which zero it is
   -- the first crossing of the leading pair -- rests on the collocation scan of
   :mod:`numerics.linear`, not on this proof.)

2. Modes.  With (Fc, omega) as balls, the roots k1, k2 of k^4 + Fc k^2 + i omega = 0, the
   eigenfunction varphi (eq. phi def text, varphi(1) = 1) and the adjoint phi (eq. adjoint def,
   phi(0) = 1) come from acb_mat solves of the 4x4 boundary systems (one homogeneous condition
   replaced by the normalisation).  A successful ball solve proves every matrix in the ball
   regular, so its enclosure holds for the true (Fc, omega), where the dropped condition holds
   too; each of the four choices of dropped condition is solved and the enclosures intersected.
   ell_c is eq. (ell solution app) in balls (:func:`numerics.deflection.ell_modes`).

3. Quadrature.  The integrand trees (``generated/integrands.json``) are evaluated by exact
   exponential-polynomial algebra: :mod:`numerics.expoly` and :class:`numerics.trees.Evaluator`
   themselves, on a :class:`BallBasis` whose scalar operations are acb ones (the same exact integer
   exponent keys, so m = 0 is decided exactly; only exactly-zero balls are dropped).  The moments J_k(m) = int_0^1 s^k e^(m s) ds are evaluated at the exact
   midpoint of m (power series with a rigorous tail bound for |m| < 1, the closed form with extra
   bits otherwise) and widened by |m - mid m| sup |J_k'| with J_k' = J_(k+1),
   |J_(k+1)| <= max(1, e^(sup Re m)) / (k + 2).  The drag c is the exact rational.

Proven digits: a real ball proves n significant digits when its two endpoints round (to nearest,
n significant digits, exact rational arithmetic) to the same decimal, so every point of the ball,
the true value included, has that n-digit rounding; a complex ball takes the fewer of its parts.

Public API: :func:`threshold_ball`, :func:`modes_ball`, :func:`enclose` (-> :class:`Enclosure`),
:func:`proven_digits`, :func:`prove`, :func:`certify` (check a
:class:`numerics.coefficients.Result` digit by digit), :func:`moment_ball`, :func:`dispersion_ball`.
Needs python-flint (optional extra ``balls``).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from fractions import Fraction

from mpmath import mp

from . import trees as T
from .expoly import Basis, ExpPoly

try:  # optional dependency (pyproject extra "balls")
    import flint
    from flint import acb, acb_mat, arb, fmpq
except ImportError:  # pragma: no cover - exercised only without python-flint
    flint = None

__all__ = [
    "BallError", "Enclosure", "BallThreshold", "BallModes", "dispersion_ball", "threshold_ball",
    "modes_ball", "moment_ball", "BallBasis", "BallExpPoly", "BallEvaluator", "enclose",
    "proven_digits", "prove", "certify", "default_guard", "proof_record", "round_significant", "VALUES",
]

#: the values the ladder proves, in print order
VALUES = ("Fc", "omega", "alpha", "beta", "gamma", "xi_par", "xi_perp")
MIN_DIGITS = 10
MAX_DIGITS = 5000
_LOG2_10 = math.log2(10)


class BallError(RuntimeError):
    """A rigorous step failed (Krawczyk test not contracting, singular ball system, ...)."""


def _need_flint():
    if flint is None:
        raise ImportError("numerics.balls needs python-flint: pip install python-flint "
                          "(or the package extra 'balls')")


def _bits(dps):
    return int(math.ceil(dps * _LOG2_10))


def _check_dps(dps):
    try:
        d = int(dps)
    except (TypeError, ValueError):
        raise ValueError(f"digits must be an integer, got {dps!r}") from None
    if d != dps or not MIN_DIGITS <= d <= MAX_DIGITS:
        raise ValueError(f"digits must be an integer between {MIN_DIGITS} and {MAX_DIGITS}, got {dps!r}")
    return d


# ----------------------------------------------------------------------------------------------
# exact conversions mpmath <-> arb and exact decimal rounding
# ----------------------------------------------------------------------------------------------
def _arb_exact(x):
    """x as an exact arb: an mpf (binary) or an int converts without rounding; anything else
    (a float, a decimal string) is first read by mpmath at flint's precision + 64 bits."""
    if isinstance(x, int) and not isinstance(x, bool):
        return arb(x)
    if not isinstance(x, mp.mpf):
        with mp.workprec(flint.ctx.prec + 64):
            x = mp.mpf(x)
    sign, man, exp, _bc = x._mpf_
    if not man:
        if exp:  # inf / nan
            raise ValueError(f"cannot enclose a non-finite number {x!r}")
        return arb(0)
    return arb((-int(man) if sign else int(man), int(exp)))


def _acb_exact(z):
    if isinstance(z, mp.mpc):
        return acb(_arb_exact(z.real), _arb_exact(z.imag))
    if isinstance(z, complex):
        return acb(_arb_exact(z.real), _arb_exact(z.imag))
    return acb(_arb_exact(z))


def _to_fraction(a):
    """An exact arb (radius 0, e.g. an endpoint) as a Fraction."""
    man, exp = a.mid().man_exp()
    man, exp = int(man), int(exp)
    return Fraction(man * 2 ** exp) if exp >= 0 else Fraction(man, 2 ** -exp)


def _endpoints(a):
    """[mid - rad, mid + rad] of a real ball as exact Fractions (no rounding at any precision)."""
    m, r = _to_fraction(a.mid()), _to_fraction(a.rad())
    return m - r, m + r


def _ilog10(x):
    """floor(log10 x) for a Fraction x > 0, exactly."""
    e = len(str(x.numerator)) - len(str(x.denominator))
    while Fraction(10) ** e > x:
        e -= 1
    while Fraction(10) ** (e + 1) <= x:
        e += 1
    return e


def round_significant(x, n):
    """x (a Fraction) rounded to n significant digits, to nearest (ties to even): (q, e) with
    value q 10^e and 10^(n-1) <= |q| < 10^n ((0, 0) for x = 0).  Exact and monotone in x.

    >>> round_significant(Fraction(314159, 100000), 3), round_significant(Fraction(-9996, 1000), 3)
    ((314, -2), (-100, -1))
    """
    x = Fraction(x)
    if n < 1:
        raise ValueError("n must be >= 1")
    if x == 0:
        return (0, 0)
    a = abs(x)
    scale = _ilog10(a) - n + 1
    q = round(a / Fraction(10) ** scale)
    if q == 10 ** n:
        q, scale = q // 10, scale + 1
    return (q if x > 0 else -q, scale)


def _log10(x):
    """log10 of a Fraction > 0 in floating point, with no underflow for tiny x."""
    return math.log10(x.numerator) - math.log10(x.denominator)


def _real_digits(a, cap):
    """Largest n <= cap such that every point of the real ball a has the same n-digit rounding."""
    if a.is_exact():
        return cap
    lo, hi = _endpoints(a)
    if lo <= 0 <= hi:
        return 0
    mid_abs = (abs(lo) + abs(hi)) / 2
    width = hi - lo
    n = min(cap, max(0, int(math.floor(_log10(mid_abs) - _log10(width))) + 2))
    while n > 0 and round_significant(lo, n) != round_significant(hi, n):
        n -= 1
    return n


def proven_digits(ball, cap=None):
    """Proven correct significant digits of a ball: the largest n such that both endpoints of
    the real part (and of the imaginary part, unless it is exactly 0) round to the same n-digit
    decimal.  cap defaults to the ball's working precision in decimal digits.

    >>> _need_flint()
    >>> with flint.ctx.workdps(30):
    ...     proven_digits(arb(2).sqrt()), proven_digits(arb("1.23441 +/- 0.00001"))
    (30, 5)
    """
    _need_flint()
    if cap is None:
        cap = int(flint.ctx.prec / _LOG2_10)
    if isinstance(ball, arb):
        return _real_digits(ball, cap)
    parts = [ball.real]
    if not (ball.imag.is_exact() and ball.imag.is_zero()):
        parts.append(ball.imag)
    return min(_real_digits(p, cap) for p in parts)


# ----------------------------------------------------------------------------------------------
# forward-mode derivatives (jets) in ball arithmetic, for the Krawczyk Jacobian
# ----------------------------------------------------------------------------------------------
class _Jet:
    """A value and its partial derivatives (d/dF, d/domega), all acb balls."""
    __slots__ = ("v", "d")

    def __init__(self, v, d):
        self.v, self.d = v, d

    @staticmethod
    def _lift(x):
        return x if isinstance(x, _Jet) else _Jet(acb(x), (acb(0), acb(0)))

    def __add__(self, o):
        o = self._lift(o)
        return _Jet(self.v + o.v, tuple(a + b for a, b in zip(self.d, o.d)))

    __radd__ = __add__

    def __neg__(self):
        return _Jet(-self.v, tuple(-a for a in self.d))

    def __sub__(self, o):
        return self + (-self._lift(o))

    def __rsub__(self, o):
        return self._lift(o) - self

    def __mul__(self, o):
        o = self._lift(o)
        return _Jet(self.v * o.v, tuple(a * o.v + self.v * b for a, b in zip(self.d, o.d)))

    __rmul__ = __mul__

    def __truediv__(self, o):
        o = self._lift(o)
        q = self.v / o.v
        return _Jet(q, tuple((a - q * b) / o.v for a, b in zip(self.d, o.d)))

    def __rtruediv__(self, o):
        return self._lift(o) / self

    def sqrt(self):
        r = self.v.sqrt()
        return _Jet(r, tuple(a / (2 * r) for a in self.d))

    def sinh(self):
        s, c = self.v.sinh(), self.v.cosh()
        return _Jet(s, tuple(a * c for a in self.d))

    def cosh(self):
        s, c = self.v.sinh(), self.v.cosh()
        return _Jet(c, tuple(a * s for a in self.d))


def _value(x):
    return x.v if isinstance(x, _Jet) else x


def _z_roots_ball(lam, F):
    """(z_small, z_large) of z^2 + F z + lam = 0 (labels as in numerics.linear: the root of
    larger midpoint modulus is computed without cancellation, the other from z1 z2 = lam)."""
    disc = (F * F - 4 * lam).sqrt()
    zp, zm = -(F + disc) / 2, -(F - disc) / 2
    big = zp if abs(complex(_value(zp).mid())) >= abs(complex(_value(zm).mid())) else zm
    return lam / big, big


def _dispersion_any(lam, F):
    """D(lam; F) = g3^2 + F g2^2 + lam g0 g2 (linear.dispersion), for acb balls or jets."""
    a, b = _z_roots_ball(lam, F)
    ka, kb = a.sqrt(), b.sqrt()
    sa, sb = ka.sinh() / ka, kb.sinh() / kb
    ca, cb = ka.cosh(), kb.cosh()
    d = a - b
    g0, g2, g3 = (sa - sb) / d, (a * sa - b * sb) / d, (a * ca - b * cb) / d
    return g3 * g3 + F * g2 * g2 + lam * g0 * g2


def dispersion_ball(lam, F):
    """Ball enclosure of the dispersion determinant D(lam; F) of :func:`numerics.linear.dispersion`
    for acb/arb (or mpmath/exact) inputs at flint's current precision.

    Valid for every point of the input balls as long as k1 != k2 and k != 0 are separated by the
    balls (otherwise the ball is infinite, never wrong).

    >>> from derivation import linear
    >>> with mp.workdps(50):
    ...     ref = linear.dispersion(mp.mpc(0, 100), 20)
    >>> with flint.ctx.workdps(30):
    ...     D = dispersion_ball(acb(0, 100), arb(20))
    ...     print(D.contains(_acb_exact(ref)), D.rad() < 1e-25 * abs(D).mid())
    True True
    """
    _need_flint()
    lam = lam if isinstance(lam, acb) else (acb(lam) if isinstance(lam, arb) else _acb_exact(lam))
    F = F if isinstance(F, arb) else _arb_exact(F)
    return _dispersion_any(lam, acb(F))


def _residual_and_jacobian(F, w):
    """f = (Re D, Im D)(i w; F) and its real 2x2 Jacobian over the balls F, w."""
    Fj = _Jet(acb(F), (acb(1), acb(0)))
    lj = _Jet(acb(0, w), (acb(0), acb(0, 1)))
    D = _dispersion_any(lj, Fj)
    DF, Dw = D.d
    return (D.v.real, D.v.imag), [[DF.real, Dw.real], [DF.imag, Dw.imag]]


@dataclass(frozen=True)
class BallThreshold:
    """(Fc, omega) as arb balls and the Krawczyk record that proves them."""
    Fc: object
    omega: object
    box: tuple            # (F box, omega box) on which uniqueness was proven
    contraction: float    # max row sum of |I - Y J(box)| (Krawczyk needs < 1)
    bits: int


def _krawczyk(x, r):
    """K(X) for X = x +- r (x exact arbs, r radii) and the contraction norm ||I - Y J(X)||."""
    X = [arb(xi, ri) for xi, ri in zip(x, r)]
    dx = [Xi - xi for Xi, xi in zip(X, x)]   # encloses X - x whatever rounding built X
    fx, _ = _residual_and_jacobian(x[0], x[1])
    _, J = _residual_and_jacobian(X[0], X[1])
    a, b, c, d = (J[0][0].mid(), J[0][1].mid(), J[1][0].mid(), J[1][1].mid())
    det = a * d - b * c
    if det.contains(0):
        raise BallError("Krawczyk test failed: the Jacobian of the dispersion relation is not "
                        "proven regular on the box")
    Y = [[(d / det).mid(), (-b / det).mid()], [(-c / det).mid(), (a / det).mid()]]
    K, norm = [], 0.0
    for i in range(2):
        step = Y[i][0] * fx[0] + Y[i][1] * fx[1]
        row = []
        for j in range(2):
            cij = (1 if i == j else 0) - (Y[i][0] * J[0][j] + Y[i][1] * J[1][j])
            row.append(cij)
        norm = max(norm, float(sum(abs(cij).upper() for cij in row)))
        K.append(x[i] - step + row[0] * dx[0] + row[1] * dx[1])
    return X, K, norm, (Y[0][0] * fx[0] + Y[0][1] * fx[1], Y[1][0] * fx[0] + Y[1][1] * fx[1])


def threshold_ball(dps=None, start=None, refine=3, drift=1e-6):
    """Proven enclosure of the threshold (Fc, omega) at flint working precision ``dps`` digits.

    start: midpoint guess (F, omega) (default: :func:`numerics.linear.threshold` at ``dps``).
    The guess is first polished by (unverified) Newton steps on the ball midpoints, which may
    move it by at most ``drift`` relatively (so the proof is about the zero the guess meant),
    then the Krawczyk test runs on a box 64 Newton steps wide (inflated 4x, up to 6 times).
    Raises :class:`BallError` if no unique zero is proven.

    >>> _need_flint()
    >>> t = threshold_ball(30)
    >>> proven_digits(t.Fc, 30) >= 26, t.contraction < 1e-10
    (True, True)
    """
    _need_flint()
    dps = _check_dps(dps if dps is not None else 30)
    bits = _bits(dps)
    if start is None:
        from . import linear
        with mp.workdps(dps):
            th = linear.threshold()
            start = (th.Fc, th.omega)
    where = f"near F={mp.nstr(mp.mpf(start[0]), 8)}, omega={mp.nstr(mp.mpf(start[1]), 8)}"
    with flint.ctx.workprec(bits):
        x0 = [_arb_exact(start[0]), _arb_exact(start[1])]
        x = list(x0)
        tiny = [abs(xi).upper() * arb(2) ** (-bits + 8) for xi in x]
        for _ in range(12):
            _, _, _, step = _krawczyk(x, [arb(0), arb(0)])
            x = [(xi - si).mid() for xi, si in zip(x, step)]
            if all(abs(si).upper() < ti for si, ti in zip(step, tiny)):
                break
        for xi, x0i in zip(x, x0):
            if not abs(xi - x0i) < drift * abs(x0i):
                raise BallError(f"Newton polishing left the start {where}: no zero there")
        _, _, _, step = _krawczyk(x, [arb(0), arb(0)])
        r = [abs(si).upper() * 64 + ti for si, ti in zip(step, tiny)]
        for _ in range(6):
            X, K, norm, _ = _krawczyk(x, r)
            if norm < 1 and all(Xi.contains_interior(Ki) for Xi, Ki in zip(X, K)):
                break
            r = [ri * 4 for ri in r]
        else:
            raise BallError(f"Krawczyk test failed {where}: no proven zero of the dispersion relation")
        box, contraction = tuple(X), norm
        # the zero is in K(X); K of any box containing it contains it again: shrink
        for _ in range(refine):
            x = [Ki.mid() for Ki in K]
            r = [Ki.rad() for Ki in K]
            _, K2, _, _ = _krawczyk(x, r)
            K = [Ki.intersection(K2i) for Ki, K2i in zip(K, K2)]
        return BallThreshold(K[0], K[1], box, contraction, bits)


# ----------------------------------------------------------------------------------------------
# eigenfunction, adjoint and ell_c in balls
# ----------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class BallModes:
    """Exponential forms in balls: varphi, adjoint = sum coefs[j] e^(roots[j] s);
    ell = sum poly[k] s^k + ell_coefs . e^(+- i kappa s)."""
    k1: object
    k2: object
    varphi: tuple           # coefficients for roots (k1, -k1, k2, -k2)
    adjoint: tuple          # coefficients for roots (ck1, -ck1, ck2, -ck2)
    kappa: object
    ell_poly: tuple         # ascending powers of s
    ell_coefs: tuple        # for e^(i kappa s), e^(-i kappa s)


def _intersect_acb(a, b):
    return acb(a.real.intersection(b.real), a.imag.intersection(b.imag))


def _solve_boundary(roots, conditions, normalisation):
    """Enclosure of the coefficients c_j of sum c_j e^(r_j s) satisfying three of the four
    homogeneous conditions and the normalisation; every regular choice is solved and the
    enclosures (all valid at the true threshold, where all four conditions hold) intersected."""
    def row(terms):
        out = [acb(0)] * 4
        for coef, order, point in terms:
            out = [o + coef * r ** order * (r.exp() if point == 1 else 1) for o, r in zip(out, roots)]
        return out

    rows = [row(c) for c in conditions]
    nrow = row(normalisation)
    rhs = acb_mat([[0], [0], [0], [1]])
    best = None
    for drop in range(4):
        M = acb_mat([r for i, r in enumerate(rows) if i != drop] + [nrow])
        try:
            sol = M.solve(rhs, algorithm="precond")
        except ZeroDivisionError:
            continue
        cs = [sol[i, 0] for i in range(4)]
        try:
            best = cs if best is None else [_intersect_acb(a, b) for a, b in zip(best, cs)]
        except ValueError:
            raise BallError("boundary enclosures are disjoint: the (Fc, omega) balls contain "
                            "no eigenvalue") from None
    if best is None:
        raise BallError("boundary system singular for every choice of dropped condition")
    return tuple(best)


def modes_ball(Fc, omega):
    """varphi (eq. phi def text), adjoint phi (eq. adjoint def) and ell_c (eq. ell solution app)
    as ball exponential forms at the ball threshold (Fc, omega) (arb), current flint precision.

    >>> _need_flint()
    >>> t = threshold_ball(30)
    >>> with flint.ctx.workdps(30):
    ...     m = modes_ball(t.Fc, t.omega)
    ...     tip = sum((c * r.exp() for c, r in zip(m.varphi, (m.k1, -m.k1, m.k2, -m.k2))), acb(0))
    ...     print(tip.contains(1), proven_digits(m.k1) >= 25)
    True True
    """
    _need_flint()
    F, w = acb(Fc), acb(0, omega)
    z1, z2 = _z_roots_ball(w, F)
    k1, k2 = z1.sqrt(), z2.sqrt()
    roots = [k1, -k1, k2, -k2]
    vp = _solve_boundary(roots, [[(1, 0, 0)], [(1, 1, 0)], [(1, 2, 1)], [(1, 3, 1)]], [(1, 0, 1)])
    croots = [r.conjugate() for r in roots]
    ad = _solve_boundary(croots, [[(1, 1, 0)], [(1, 2, 0)], [(1, 0, 1)], [(1, 3, 1), (F, 1, 1)]],
                         [(1, 0, 0)])
    Fr = arb(Fc)
    kap = Fr.sqrt()
    c, s = kap.cos(), kap.sin()
    F2 = Fr * Fr
    poly = (acb(s / (F2 * kap) - c / F2), acb(-(c / F2 + s / (Fr * kap))), acb(0), acb(1 / (6 * Fr)))
    cp = acb(0, -kap).exp() * (1 - acb(0, 1) / kap) / (2 * F2)
    return BallModes(k1, k2, vp, ad, kap, poly, (cp, cp.conjugate()))


# ----------------------------------------------------------------------------------------------
# exponential polynomials with acb coefficients: numerics.expoly's algebra on a ball basis
# ----------------------------------------------------------------------------------------------
def _exact_zero(c):
    if not isinstance(c, acb):
        c = acb(c)
    return c.is_exact() and c.is_zero()


def _ball_sum(xs):
    total = acb(0)
    for x in xs:
        total += x
    return total


class BallBasis(Basis):
    """Exponent basis values b_i (acb balls) and conjugation map conj(b_i) = sign b_j.

    The :class:`numerics.expoly.Basis` scalar hooks in ball arithmetic, so
    :class:`numerics.expoly.ExpPoly` (alias :data:`BallExpPoly`) on this basis has acb
    coefficients: only exactly-zero balls are dropped, and the moments are :func:`moment_ball`.

    int_0^1 s e^(-s) e^(2 s) ds = int_0^1 s e^s ds = 1, as a ball:

    >>> _need_flint()
    >>> with flint.ctx.workdps(30):
    ...     B = BallBasis([acb(1)], [(0, 1)])
    ...     J = (BallExpPoly(B, {(-1,): [0, 1]}) * BallExpPoly(B, {(2,): [1]})).integral01()
    ...     print(J.contains(1), J.rad() < 1e-28, type(J).__name__)
    True True acb
    """

    number = coerce = scalar = staticmethod(lambda v: acb(v))
    is_zero = staticmethod(_exact_zero)
    conj = staticmethod(lambda c: c.conjugate())
    exp = staticmethod(lambda z: z.exp())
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

    def moment(self, key, k):
        return moment_ball(self, key, k)


def _series_moment(m, k, bits):
    """J_k(m) = sum_n m^n / (n! (n + k + 1)) for an exact |m| <= M < 1, summed to n = N with
    the tail bound |sum_(n>N)| <= |m^N/N!| (M/(N+1)) / (N + k + 2) / (1 - M/(N + 2))
    (the ratio of consecutive |m^n/n!| beyond N is at most M/(N + 2))."""
    M = m.abs_upper()
    total, term, n = acb(1) / (k + 1), acb(1), 0
    while True:
        n += 1
        term = term * m / n
        total += term / (n + k + 1)
        tail = (abs(term).upper() * M / (n + 1)) / (n + k + 2) / (1 - M / (n + 2))
        if n > 2 and tail.upper() < arb(2) ** (-bits - 10):
            break
    t = tail.upper()
    return total + acb(arb(0, t), arb(0, t))


def _closed_moment(m, k):
    """J_k(m) = e^m Q(1) - Q(0), Q' + m Q = s^k (closed form, exact m != 0)."""
    q, nxt = [None] * (k + 1), 1 / m
    q[k] = nxt
    for j in range(k - 1, -1, -1):
        nxt = -(j + 1) * nxt / m
        q[j] = nxt
    total = acb(0)
    for x in q:
        total += x
    return m.exp() * total - q[0]


def moment_ball(basis, key, k):
    """Enclosure of J_k(m) = int_0^1 s^k e^(m s) ds, m = basis value of ``key``.

    m = 0 (the zero key): 1/(k+1).  Otherwise J_k at the exact midpoint m~ of m (series with tail
    bound if |m~| < 1, closed form with 64 extra bits if not), widened by
    |m - m~| max(1, e^(sup Re m)) / (k + 2) >= |m - m~| sup |J_(k+1)| (mean value bound, J_k' = J_(k+1)).

    >>> _need_flint()
    >>> with flint.ctx.workdps(30):
    ...     B = BallBasis([acb("0.001")], [(0, 1)])
    ...     J = moment_ball(B, (1,), 2)
    ...     print(arb("0.333583433361117 +/- 1e-15").contains(J.real), J.rad() < 1e-29)
    True True
    """
    if key == basis.zero:
        return acb(1) / (k + 1)
    hit = basis._moments.get((key, k))
    if hit is not None:
        return hit
    m = basis.value(key)
    mm = m.mid()
    prec = flint.ctx.prec
    with flint.ctx.workprec(prec + 64):
        if float(mm.abs_upper()) < 1:
            val = _series_moment(mm, k, prec + 64)
        else:
            val = _closed_moment(mm, k)
    rho = m.real.rad() + m.imag.rad()
    if not rho.is_zero():
        ub = m.real.upper()
        growth = ub.exp() if ub > 0 else arb(1)
        err = (rho * growth / (k + 2)).upper()
        val = val + acb(arb(0, err), arb(0, err))
    val = +val  # round to the working precision
    basis._moments[(key, k)] = val
    return val


#: exponential polynomials with acb coefficients are ExpPolys on a :class:`BallBasis`
BallExpPoly = ExpPoly


# ----------------------------------------------------------------------------------------------
# tree evaluation in balls: numerics.trees.Evaluator on a BallBasis
# ----------------------------------------------------------------------------------------------
class BallEvaluator(T.Evaluator):
    """Closed-form evaluation of integrand trees with ball ExpPoly fields.

    symbols: {"Fc", "omega", "c"} -> acb/arb; fields: name -> BallExpPoly on ``basis``
    (``*_conj`` fields are derived by conjugation when absent).  :meth:`value` gives an acb.
    """

    def __init__(self, symbols, fields, basis):
        super().__init__({k: acb(v) for k, v in symbols.items()}, fields, basis)

    def value(self, tree):
        node = tree if isinstance(tree, T.Node) else T.intern(tree, self.table)
        v, x = self._eval(node)
        if v is not None:
            raise T.TreeError(f"tree is not number-valued (depends on {v!r})")
        return x


# ----------------------------------------------------------------------------------------------
# the whole chain
# ----------------------------------------------------------------------------------------------
@dataclass
class Enclosure:
    """Balls for Fc, omega and the coefficients at one working precision, with the proof record."""
    balls: dict            # name -> arb (Fc, omega) or acb
    dps: int               # flint working precision in decimal digits
    threshold: BallThreshold
    seconds: float
    timings: dict = field(default_factory=dict)

    def digits(self):
        """{name: proven correct significant digits}."""
        return {k: proven_digits(v, self.dps) for k, v in self.balls.items()}

    def contains(self, name, value):
        """Whether the ball of ``name`` contains the mpmath number ``value`` (exactly converted)."""
        b = self.balls[name]
        if isinstance(b, arb):
            if isinstance(value, mp.mpc):
                if value.imag != 0:
                    return False
                value = value.real
            return b.contains(_arb_exact(value))
        return b.contains(_acb_exact(value))

    def strings(self, digits=None):
        """{name: (re, im or None, n)}: decimal strings of the n proven digits (or of ``digits``
        if fewer are asked for); a value with no proven digit gives (None, None, 0)."""
        out = {}
        for k, b in self.balls.items():
            n = proven_digits(b, self.dps)
            if digits is not None:
                n = min(n, int(digits))
            if n == 0:
                out[k] = (None, None, 0)
                continue
            parts = [b] if isinstance(b, arb) else [b.real, b.imag]
            txt = [_format(_endpoints(p)[0], n) for p in parts]
            out[k] = (txt[0], txt[1] if len(txt) > 1 else None, n)
        return out


def _format(x, n):
    """The n-significant-digit rounding of the Fraction x as a fixed-point decimal string."""
    q, e = round_significant(x, n)
    if q == 0:
        return "0"
    sign, digits = ("-" if q < 0 else ""), str(abs(q))
    if e >= 0:
        return sign + digits + "0" * e
    point = len(digits) + e
    if point > 0:
        return sign + digits[:point] + "." + digits[point:]
    return sign + "0." + "0" * (-point) + digits


def _default_doc():
    from artifacts import GENERATED
    return T.load(GENERATED / "integrands.json")


def _names(doc, names, drag):
    from .coefficients import parse_drag, resolve_request
    c = drag if isinstance(drag, Fraction) else parse_drag(drag)
    return resolve_request(doc, names, c), c


def default_guard(digits):
    """Guard digits of :func:`prove` / :func:`certify`: as numerics.coefficients.compute's
    first working precision (max(10, digits // 50))."""
    return max(10, int(digits) // 50)


def enclose(dps=50, names=None, doc=None, drag="1/2", guard=0):
    """Proven balls for Fc, omega and the coefficients ``names`` (default: all in the document).

    All ball arithmetic (and the mpmath midpoint of the threshold) runs at ``dps + guard``
    decimal digits; with the default guard = 0 the proven digit counts show exactly what the
    chain loses against its working precision.  doc: integrands document (default
    generated/integrands.json); drag: the exact rational c.  Returns an :class:`Enclosure`.

    >>> e = enclose(30, ["Lambda"])
    >>> d = e.digits()
    >>> min(d.values()) >= 23, sorted(d)
    (True, ['Fc', 'Lambda', 'omega'])
    """
    _need_flint()
    work = _check_dps(_check_dps(dps) + int(guard))
    doc = _default_doc() if doc is None else T.validate_document(doc)
    names, c = _names(doc, names, drag)
    t0 = time.perf_counter()
    th = threshold_ball(work)
    t1 = time.perf_counter()
    balls = {"Fc": th.Fc, "omega": th.omega}
    with flint.ctx.workprec(th.bits):
        if names:
            m = modes_ball(th.Fc, th.omega)
            k1, k2, kap = m.k1, m.k2, m.kappa
            basis = BallBasis([k1, k2, k1.conjugate(), k2.conjugate(), acb(0, kap)],
                              [(2, 1), (3, 1), (0, 1), (1, 1), (4, -1)])
            u = basis.unit
            fields = {
                "varphi": BallExpPoly.from_modes(basis, [u(0), u(0, -1), u(1), u(1, -1)], m.varphi),
                "adjoint": BallExpPoly.from_modes(basis, [u(2), u(2, -1), u(3), u(3, -1)], m.adjoint),
                "ell": (BallExpPoly(basis, {basis.zero: list(m.ell_poly)})
                        + BallExpPoly.from_modes(basis, [u(4), u(4, -1)], m.ell_coefs)),
            }
            t2 = time.perf_counter()
            ev = BallEvaluator({"Fc": th.Fc, "omega": th.omega, "c": fmpq(c.numerator, c.denominator)},
                               fields, basis)
            for n in names:
                v = ev.value(doc["coefficients"][n])
                if not v.is_finite():
                    raise BallError(f"{n}: the ball enclosure is not finite")
                balls[n] = v
        t3 = time.perf_counter()
    timings = {"threshold": t1 - t0}
    if names:
        timings.update({"modes": t2 - t1, "trees": t3 - t2})
    return Enclosure(balls, work, th, time.perf_counter() - t0, timings)


def prove(digits=50, names=None, doc=None, drag="1/2", guard=None):
    """{name: proven correct significant digits, at most ``digits``} for Fc, omega and the
    coefficients: the ball chain (:func:`enclose`) at digits + guard working digits (guard
    default :func:`default_guard`, the same margin the two-precision check uses).

    >>> p = prove(20, ["gamma"])
    >>> p
    {'Fc': 20, 'omega': 20, 'gamma': 20}
    """
    digits = _check_dps(digits)
    g = default_guard(digits) if guard is None else int(guard)
    got = enclose(digits, names, doc, drag, guard=g).digits()
    return {k: min(v, digits) for k, v in got.items()}


def _certify(result, doc, drag, guard, max_attempts):
    names = [n for n in result.values if n not in ("Fc", "omega")]
    want = max(MIN_DIGITS, max(v["digits"] for v in result.values.values()))
    g = default_guard(want) if guard is None else int(guard)
    for _ in range(max_attempts):
        enc = enclose(want, names, doc, drag, guard=g)
        out = {}
        for name, v in result.values.items():
            n = v["digits"]
            b = enc.balls[name]
            p = proven_digits(b, enc.dps)
            out[name] = {"claimed": n, "proven": p, "ok": n == 0 or (p >= n and _matches(b, v, n))}
        if all(o["proven"] >= o["claimed"] for o in out.values()):
            break
        g *= 2
    return out, enc


def certify(result, doc=None, drag="1/2", guard=None, max_attempts=3):
    """Prove the digits a :class:`numerics.coefficients.Result` reports (verification ladder
    step 3 for a ``coefficients`` run); doc and drag must be the ones the result was computed
    with (doc default: generated/integrands.json).

    Balls at the largest reported digit count + guard (default :func:`default_guard`, doubled
    up to ``max_attempts`` times while some value is proven to fewer digits than reported).
    Returns {name: {"claimed": n, "proven": p, "ok": bool}}: ok means p >= n and the ball's
    n-digit rounding is exactly the reported decimal (real and imaginary parts), i.e. every
    reported digit is proven correct.  A value reported with 0 digits is trivially ok.
    """
    _need_flint()
    return _certify(result, doc, drag, guard, max_attempts)[0]


def proof_record(result, doc=None, drag="1/2"):
    """JSON-ready record of :func:`certify` for ``coefficients.json`` provenance (the CLI's
    ``--prove``): {"ok": all values proven, "values": {name: {"claimed", "proven", "ok"}},
    "working_digits", "method", "python_flint"}; no run time, so a rerun reproduces it."""
    _need_flint()
    out, enc = _certify(result, doc, drag, None, 3)
    return {"ok": all(o["ok"] for o in out.values()), "values": out,
            "working_digits": enc.dps,
            "method": "arb/acb balls: Krawczyk test on (Re D, Im D) = 0, acb_mat boundary solves, "
                      "exact exponential-polynomial quadrature with bounded moments",
            "python_flint": getattr(flint, "__version__", "?")}


def _matches(ball, entry, n):
    parts = [(ball if isinstance(ball, arb) else ball.real, entry["re"])]
    if not isinstance(ball, arb):
        parts.append((ball.imag, entry.get("im")))
    for b, text in parts:
        if text is None:
            return False
        lo, hi = _endpoints(b)
        target = round_significant(Fraction(text), n)
        if not round_significant(lo, n) == round_significant(hi, n) == target:
            return False
    return True
