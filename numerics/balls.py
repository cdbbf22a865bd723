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
   lies in K(X); iterating X <- K(X) intersect X shrinks the box to the rounding level.  That it
   is the *first* crossing is step 5.

2. Modes.  With (Fc, omega) as balls, the roots k1, k2 of k^4 + Fc k^2 + i omega = 0, the
   eigenfunction varphi (eq. phi def text, varphi(1) = 1) and the adjoint phi (eq. adjoint def,
   phi(0) = 1) come from acb_mat solves of the 4x4 boundary systems (one homogeneous condition
   replaced by the normalisation).  A successful ball solve proves every matrix in the ball
   regular, so its enclosure holds for the true (Fc, omega), where the dropped condition holds
   too; each of the four choices of dropped condition is solved and the enclosures intersected.
   ell_c is solved from its boundary-value problem (eq. steady bvp) by a real arb_mat solve for
   the homogeneous part (1, s, cos, sin of kappa s) of the exponential form.  Every boundary row
   comes from :mod:`problem`.

3. Quadrature.  The integrand trees (``generated/integrands.json``) are evaluated by exact
   exponential-polynomial algebra: :mod:`numerics.expoly` and :class:`numerics.trees.Evaluator`
   themselves, on a :class:`BallBasis` whose scalar operations are acb ones (the same exact integer
   exponent keys, so m = 0 is decided exactly; only exactly-zero balls are dropped).  The moments J_k(m) = int_0^1 s^k e^(m s) ds are evaluated at the exact
   midpoint of m (power series with a rigorous tail bound for |m| < 1, the closed form with extra
   bits otherwise) and widened by |m - mid m| sup |J_k'| with J_k' = J_(k+1),
   |J_(k+1)| <= max(1, e^(sup Re m)) / (k + 2).  The drag c is the exact rational.

4. The boundary-value problems themselves (:func:`check_bvps`).  The enclosed varphi, adjoint
   and ell_c are put through the ODE and every condition of :mod:`problem` (read when the check
   runs, not typed again here): each residual ball must contain 0 and be small.  A wrong
   statement of a condition, or a solution that is not one, fails.

5. First crossing (:func:`first_crossing`): no eigenvalue with Re lambda >= 0 for 0 <= F < Fc,
   from an energy bound (no such eigenvalue for F < pi^2/(4 + 2 pi), none on the imaginary axis
   beyond |omega| = 2(1 + sqrt 2)(5 + 4 sqrt 2) F^2), a ball exclusion of imaginary-axis zeros
   of D over boxes in (F, omega) outside a Krawczyk box of the threshold, and continuity of the
   zeros in F.  What is proven and what is assumed is listed by :func:`proof_record`.

Proven digits: a real ball proves n significant digits when its two endpoints round (to nearest,
n significant digits, exact rational arithmetic) to the same decimal, so every point of the ball,
the true value included, has that n-digit rounding; a complex ball takes the fewer of its parts.

Public API: :func:`threshold_ball`, :func:`modes_ball`, :func:`enclose` (-> :class:`Enclosure`),
:func:`proven_digits`, :func:`prove`, :func:`certify` (check a
:class:`numerics.coefficients.Result` digit by digit), :func:`moment_ball`, :func:`dispersion_ball`,
:func:`check_bvps`, :func:`first_crossing`, :func:`energy_bounds`, :func:`proof_claims`,
:func:`proof_record`.
Needs python-flint (optional extra ``balls``).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from fractions import Fraction

from mpmath import mp

import problem as P

from . import trees as T
from .expoly import Basis, ExpPoly
from .linear import tip_determinant

try:  # optional dependency (pyproject extra "balls")
    import flint
    from flint import acb, acb_mat, arb, arb_mat, fmpq
except ImportError:  # pragma: no cover - exercised only without python-flint
    flint = None

__all__ = [
    "BallError", "Enclosure", "BallThreshold", "BallModes", "dispersion_ball", "threshold_ball",
    "modes_ball", "moment_ball", "BallBasis", "BallExpPoly", "BallEvaluator", "enclose",
    "proven_digits", "prove", "certify", "default_guard", "proof_record", "round_significant", "VALUES",
    "ball_fields", "bvp_residuals", "check_bvps", "energy_bounds", "product_form_identity",
    "first_crossing", "proof_claims",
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
    """D(lam; F) of linear.dispersion, for acb balls or jets: the tip determinant built from
    :data:`problem.MODE` (:func:`numerics.linear.tip_determinant`) of the divided differences
    values at s = 1 of the fundamental solution g and its first three derivatives."""
    a, b = _z_roots_ball(lam, F)
    ka, kb = a.sqrt(), b.sqrt()
    sa, sb = ka.sinh() / ka, kb.sinh() / kb
    ca, cb = ka.cosh(), kb.cosh()
    d = a - b
    g = ((sa - sb) / d, (ca - cb) / d, (a * sa - b * sb) / d, (a * ca - b * cb) / d)
    return tip_determinant(g, lam, F)


def dispersion_ball(lam, F):
    """Ball enclosure of the dispersion determinant D(lam; F) of :func:`numerics.linear.dispersion`
    for acb/arb (or mpmath/exact) inputs at flint's current precision.

    Valid for every point of the input balls as long as k1 != k2 and k != 0 are separated by the
    balls (otherwise the ball is infinite, never wrong).

    >>> from numerics import linear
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


def _q(fr):
    """A Fraction of the problem data as an exact arb."""
    return arb(fmpq(fr.numerator, fr.denominator))


def _ball_terms(bc, env):
    """A :class:`problem.BC` as the (coefficient, order, point) terms of :func:`_solve_boundary`."""
    return [(P.value(c, env, _q), k, bc.point) for c, k in bc.terms]


def _trig_derivative(fn, kap):
    """d(k, x) of cos(kappa s) (fn = 0) or sin(kappa s) (fn = 1) in arb."""
    def d(k, x):
        y = kap * x
        c, s = y.cos(), y.sin()
        cyc = (c, -s, -c, s) if fn == 0 else (s, c, -s, -c)
        return kap ** k * cyc[k % 4]
    return d


def _poly_derivative(poly):
    """d(k, x) of sum poly[j] s^j in arb (exact rational x)."""
    def d(k, x):
        total = arb(0)
        for j, c in enumerate(poly):
            if j >= k:
                total += c * math.perm(j, k) * arb(x) ** (j - k)
        return total
    return d


def _ell_ball(Fc):
    """ell_c solved in balls from its boundary-value problem (:data:`problem.DEFLECTION`,
    eq. steady bvp): ell = p(s) + c_0 + c_1 s + A cos(kappa s) + B sin(kappa s), p the polynomial
    particular solution, (c_0, c_1, A, B) from a real arb_mat solve of the boundary rows (a
    successful solve proves the matrix regular for every point of the Fc ball).
    Returns (kappa, ascending polynomial coefficients, (c_plus, c_minus))."""
    prob = P.DEFLECTION
    if not (prob.order == 4 and P.is_even(prob) and not prob.ode[0] and prob.ode[2] == P.F):
        raise BallError("ell_c: only ell'''' + F ell'' = source(s) is implemented")
    Fr = arb(Fc)
    kap = Fr.sqrt()
    env = {"F": Fr}
    poly = [arb(c) for c in P.particular_polynomial(prob, env, _q)]
    basis = [_poly_derivative([arb(1)]), _poly_derivative([arb(0), arb(1)]),
             _trig_derivative(0, kap), _trig_derivative(1, kap)]
    rows, rhs = P.boundary_system(prob, basis, _poly_derivative(poly), env, _q)
    try:
        sol = arb_mat(rows).solve(arb_mat([[v] for v in rhs]))
    except ZeroDivisionError:
        raise BallError("ell_c: boundary system not proven regular") from None
    c0, c1, A, B = (sol[i, 0] for i in range(4))
    poly = poly + [arb(0)] * max(0, 2 - len(poly))
    poly[0] += c0
    poly[1] += c1
    cp = acb(A, -B) / 2
    return kap, tuple(acb(c) for c in poly), (cp, cp.conjugate())


def modes_ball(Fc, omega):
    """varphi (eq. phi def text), adjoint phi (eq. adjoint def) and ell_c (eq. steady bvp) as
    ball exponential forms at the ball threshold (Fc, omega) (arb), current flint precision; every
    boundary row comes from :mod:`problem`.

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
    env = {"F": F, "lambda": w, "lambda*": w.conjugate()}
    vp = _solve_boundary(roots, [_ball_terms(bc, env) for bc in P.MODE.bcs],
                         _ball_terms(P.MODE.normalisation, env))
    croots = [r.conjugate() for r in roots]
    ad = _solve_boundary(croots, [_ball_terms(bc, env) for bc in P.ADJOINT.bcs],
                         _ball_terms(P.ADJOINT.normalisation, env))
    kap, poly, coefs = _ell_ball(Fc)
    return BallModes(k1, k2, vp, ad, kap, poly, coefs)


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
# the boundary-value problems themselves, checked in balls against problem/'s statement
# ----------------------------------------------------------------------------------------------
#: the tree field each problem of :mod:`problem` describes, and the module attribute holding it
#: (read at call time, so the check is always against the current statement)
_FIELD_PROBLEMS = (("varphi", "MODE"), ("adjoint", "ADJOINT"), ("ell", "DEFLECTION"))


def bvp_residuals(fields, Fc, omega):
    """Ball residuals of the enclosed solutions in the problems of :mod:`problem`.

    For each field f (``fields``: name -> ball ExpPoly, e.g. :attr:`Enclosure.fields`) and its
    problem sum_k a_k f^(k) = source(s), conditions B_i f = v_i: the ODE residual
    sum_k a_k f^(k) - source, exactly an exponential polynomial, whose every coefficient must be
    a ball containing 0, and each B_i f - v_i (normalisation included) at its end point.
    Returns {name: {"ode": [balls], "bcs": [balls], "labels": [str]}}.
    """
    F, w = acb(Fc), acb(0, omega)
    env = {"F": F, "lambda": w, "lambda*": w.conjugate()}
    out = {}
    for name, attr in _FIELD_PROBLEMS:
        prob = getattr(P, attr)
        f = fields[name]
        d = [f]
        for _ in range(prob.order):
            d.append(d[-1].diff())
        res = ExpPoly(f.basis)
        for k, c in enumerate(prob.ode):
            if c:
                res = res + d[k].scale(P.value(c, env, _q))
        if prob.source:
            res = res - ExpPoly(f.basis, {f.basis.zero: [acb(_q(c)) for c in prob.source]})
        ode = [c for poly in res.terms.values() for c in poly]
        bcs = [P.bc_value(bc, lambda k, x: d[k].at(x), env, _q) - bc.value for bc in prob.conditions]
        out[name] = {"ode": ode, "bcs": bcs, "labels": [str(bc) for bc in prob.conditions],
                     "label": prob.label}
    return out


def _small_zero(ball, tol):
    return ball.is_finite() and ball.contains(0) and abs(ball).upper() < tol


def check_bvps(fields, Fc, omega, tol=None):
    """Claims (:func:`proof_record` entries) that the enclosed varphi, adjoint and ell_c solve
    their boundary-value problems as :mod:`problem` states them: every residual ball of
    :func:`bvp_residuals` contains 0 and has modulus below ``tol`` (default 2^(-prec/2)).

    >>> e = enclose(30, ["Lambda"])
    >>> [c["proven"] for c in check_bvps(e.fields, e.balls["Fc"], e.balls["omega"])]
    [True, True, True]
    """
    tol = arb(2) ** (-(flint.ctx.prec // 2)) if tol is None else arb(tol)
    claims = []
    for name, r in bvp_residuals(fields, Fc, omega).items():
        bad = [lab for lab, b in zip(r["labels"], r["bcs"]) if not _small_zero(b, tol)]
        ode_ok = all(_small_zero(b, tol) for b in r["ode"])
        worst = max(float(abs(b).upper()) for b in r["ode"] + r["bcs"])
        how = (f"ball evaluation of the enclosed exponential polynomial: ODE residual "
               f"({len(r['ode'])} coefficient balls) and {len(r['bcs'])} conditions "
               f"[{'; '.join(r['labels'])}] all contain 0, max |residual| <= {worst:.1e}")
        if bad or not ode_ok:
            how = ("FAILED: " + ("ODE residual does not contain 0; " if not ode_ok else "")
                   + (f"conditions not satisfied: {'; '.join(bad)}" if bad else ""))
        claims.append({"claim": f"{name} solves eq. ({r['label']}) with the conditions of problem/",
                       "proven": not bad and ode_ok, "how": how})
    return claims


# ----------------------------------------------------------------------------------------------
# the first crossing: no eigenvalue in Re lambda >= 0 for 0 <= F < Fc
# ----------------------------------------------------------------------------------------------
def energy_bounds(F):
    """Analytic bounds (balls) from the energy identity of the mode problem (eq. phi def text).

    For an eigenpair, multiplying varphi'''' + F varphi'' + lambda varphi = 0 by conj(varphi)
    and integrating by parts with the clamp and free-tip conditions gives, with a = ||varphi||,
    b = ||varphi'||, c = ||varphi''|| (L^2 norms on [0, 1]) and P = |varphi'(1) varphi(1)|,

        lambda a^2 = -c^2 + F b^2 - F varphi'(1) conj(varphi(1)).

    (i)  Re lambda >= 0 needs c^2 <= F (b^2 + P); with b <= (2/pi) c (varphi'(0) = 0),
         |varphi'(1)| <= c and |varphi(1)| <= b this gives F >= F_e = pi^2/(4 + 2 pi): below F_e
         no eigenvalue has Re lambda >= 0 (at F = 0 the operator is self-adjoint and positive).
    (ii) With a = 1: b^2 <= c + P (parts once more), |varphi(1)|^2 <= 2b, |varphi'(1)|^2 <= 2bc, so
         P <= 2b sqrt(c), b <= (1 + sqrt 2) sqrt(c), b^2 + P <= (5 + 4 sqrt 2) c; Re lambda >= 0
         then gives c <= (5 + 4 sqrt 2) F and |lambda| <= 2F(b^2 + P) <= R(F) = 2 (5 + 4 sqrt 2)^2 F^2,
         and on the imaginary axis |omega| = F |Im varphi'(1) conj(varphi(1))| <= W(F) =
         2 (1 + sqrt 2)(5 + 4 sqrt 2) F^2.

    Returns (F_e, R(F), W(F)) as arb balls.

    >>> _need_flint()
    >>> Fe, R, W = energy_bounds(arb(1))
    >>> print(Fe.lower() > 0.95, R.upper() < 228, W.upper() < 52)
    True True True
    """
    F = arb(F)
    pi, r2 = arb.pi(), arb(2).sqrt()
    q = 5 + 4 * r2
    return pi * pi / (4 + 2 * pi), 2 * q * q * F * F, 2 * (1 + r2) * q * F * F


def _box_bound(t):
    return acb(arb(0, t), arb(0, t))


def _sinhc_cosh(z):
    """(sinh(k)/k, cosh(k)) at k^2 = z: entire functions of z, for an acb ball or a jet.

    Near 0 (|z| <= 4, or a ball around 0) the Taylor series sum z^n/(2n+1)!, sum z^n/(2n)! to
    degree N with the tail bound sum_(n>N) |z|^n/(2n)! <= 2 |z|^(N+1)/(2N+2)! (consecutive ratio
    <= 1/4), its z-derivative bound (N+1)-fold; elsewhere through a square root whose branch cut
    (the negative real axis of its argument) the ball does not meet: k = sqrt(z), or
    k = i sqrt(-z) when the ball straddles the negative real axis (both functions are even in k).
    """
    zv = z.v if isinstance(z, _Jet) else z
    M = zv.abs_upper()
    if M <= 4 or (zv.real.contains(0) and zv.imag.contains(0)):
        prec = flint.ctx.prec
        N = 8
        # ratio of consecutive tail terms <= 1/4 (<= 1/2 also for the z-derivative, whose
        # ratio carries an extra (n+1)/n <= 10/9): both tails are at most twice their first term
        while not (M / ((2 * N + 3) * (2 * N + 4)) < 0.25
                   and 2 * M ** (N + 1) / arb(2 * N + 2).fac() < arb(2) ** (-prec - 4)):
            N += 4
        t0 = (2 * M ** (N + 1) / arb(2 * N + 2).fac()).upper()
        t1 = (2 * (N + 1) * M ** N / arb(2 * N + 2).fac()).upper()
        C = acb(1) / arb(2 * N).fac()
        S = acb(1) / arb(2 * N + 1).fac()
        for n in range(N - 1, -1, -1):
            C = C * z + acb(1) / arb(2 * n).fac()
            S = S * z + acb(1) / arb(2 * n + 1).fac()
        if isinstance(z, _Jet):
            e1 = [_box_bound((t1 * abs(dz)).upper()) for dz in z.d]
            return (_Jet(S.v + _box_bound(t0), tuple(a + e for a, e in zip(S.d, e1))),
                    _Jet(C.v + _box_bound(t0), tuple(a + e for a, e in zip(C.d, e1))))
        return S + _box_bound(t0), C + _box_bound(t0)
    if not zv.imag.contains(0) or zv.real.lower() > 0:
        k = z.sqrt()
    else:
        k = (-z).sqrt() * acb(0, 1)
    return k.sinh() / k, k.cosh()


def _dispersion_product(lam, F):
    """D(lambda; F) in product form, for balls or jets over wide boxes:

        D = [a^2 + b^2 - 2 lambda C_a C_b - lambda F S_a S_b] / (a - b)^2,
        S = sinh(k)/k, C = cosh(k) at k^2 = a, b, the roots of z^2 + F z + lambda = 0.

    It follows from the tip determinant g'''^2 - g'' g'''' of the divided differences with
    F = -(a + b), lambda = a b and C^2 = 1 + z S^2 (the squares of size e^(2 |Re k|) cancel
    exactly); :func:`product_form_identity` proves it for the current :data:`problem.MODE`.
    (a - b)^2 = F^2 - 4 lambda needs no square root; b = -(F + sqrt(F^2 - 4 lambda))/2 and
    a = lambda/b (on the imaginary axis Re(F^2 - 4 lambda) = F^2 > 0 and |b| >= F/2).
    """
    d2 = F * F - 4 * lam
    b = -(F + d2.sqrt()) / 2
    a = lam / b
    sa, ca = _sinhc_cosh(a)
    sb, cb = _sinhc_cosh(b)
    return (a * a + b * b - 2 * lam * ca * cb - lam * F * sa * sb) / d2


def product_form_identity():
    """True when the product form of :func:`_dispersion_product` equals the tip determinant
    built from :data:`problem.MODE` (:func:`numerics.linear.tip_determinant`) identically.

    Symbolic (SymPy): with the divided differences g^(j)(1) in a, b, S_a, S_b, C_a, C_b and
    F = -(a + b), lambda = a b, the numerator of the difference reduces to 0 modulo
    C_a^2 - 1 - a S_a^2 and C_b^2 - 1 - b S_b^2 (a Groebner basis: coprime leading terms).

    >>> product_form_identity()
    True
    """
    return _product_form_identity(P.MODE)


_IDENTITY_CACHE = {}


def _product_form_identity(prob):
    if prob in _IDENTITY_CACHE:
        return _IDENTITY_CACHE[prob]
    import sympy as sp
    a, b, Sa, Sb, Ca, Cb = sp.symbols("a b S_a S_b C_a C_b")
    d = a - b
    g = ((Sa - Sb) / d, (Ca - Cb) / d, (a * Sa - b * Sb) / d, (a * Ca - b * Cb) / d)
    try:
        gen = tip_determinant(g, a * b, -(a + b), prob)
    except (ValueError, KeyError, IndexError):
        _IDENTITY_CACHE[prob] = False
        return False
    prod = (a ** 2 + b ** 2 - 2 * a * b * Ca * Cb + a * b * (a + b) * Sa * Sb) / d ** 2
    num = sp.numer(sp.together(sp.expand((gen - prod) * d ** 2)))
    rels = [Ca ** 2 - 1 - a * Sa ** 2, Cb ** 2 - 1 - b * Sb ** 2]
    _, rem = sp.reduced(sp.expand(num), rels, Ca, Cb, Sa, Sb, a, b, order="lex")
    ok = sp.expand(rem) == 0
    _IDENTITY_CACHE[prob] = ok
    return ok


def _hull(lo, hi):
    """(exact midpoint m, exact radius r) with [lo, hi] inside m +- r (lo, hi exact)."""
    m = ((lo + hi) / 2).mid()
    r1, r2 = (hi - m).upper(), (m - lo).upper()
    return m, (r1 if r1 > r2 else r2)


def _excluded(fl, fh, wl, wh):
    """(True, None) if D(i omega; F) != 0 is proven on [fl, fh] x [wl, wh] (exact endpoints),
    else (False, split F?).  Plain ball evaluation of D over the box, then the mean-value form
    D(mid) + J(box) (box - mid) with the jet Jacobian over the box."""
    (cF, rF), (cw, rw) = _hull(fl, fh), _hull(wl, wh)
    Fb, wb = arb(cF, rF), arb(cw, rw)
    J = _dispersion_product(_Jet(acb(0, wb), (acb(0), acb(0, 1))), _Jet(acb(Fb), (acb(1), acb(0))))
    if J.v.is_finite() and not J.v.contains(0):
        return True, None
    D0 = _dispersion_product(acb(0, cw), acb(cF))
    mv = D0 + J.d[0] * arb(0, rF) + J.d[1] * arb(0, rw)
    if mv.is_finite() and not mv.contains(0):
        return True, None
    eF, ew = (abs(J.d[0]) * rF).upper(), (abs(J.d[1]) * rw).upper()
    if eF.is_finite() and ew.is_finite():
        return False, bool(eF > ew)
    return False, None


def _inside(fl, fh, wl, wh, box):
    return (box[0].lower() <= fl and fh <= box[0].upper()
            and box[1].lower() <= wl and wh <= box[1].upper())


def _cover(F0, F1, strips, box, max_boxes):
    """Prove D(i omega; F) != 0 on {F0 <= F <= F1, 0 <= omega <= W(F)} minus ``box`` by
    adaptive bisection; returns the number of boxes examined."""
    edges = [F0] + [(F0 + (F1 - F0) * j / strips).mid() for j in range(1, strips)] + [F1]
    stack = []
    for lo, hi in zip(edges, edges[1:]):
        W = energy_bounds(hi)[2].upper()
        W = arb(int(W.floor().unique_fmpz()) + 1)      # an exact integer above the bound
        stack.append((lo, hi, arb(0), W, 0))
    n = 0
    while stack:
        fl, fh, wl, wh, depth = stack.pop()
        n += 1
        if n > max_boxes:
            raise BallError(f"first crossing: more than {max_boxes} boxes needed")
        if _inside(fl, fh, wl, wh, box):
            continue
        ok, split_F = _excluded(fl, fh, wl, wh)
        if ok:
            continue
        if depth > 90:
            raise BallError(f"first crossing: D(i omega; F) = 0 not excluded near F in "
                            f"[{fl}, {fh}], omega in [{wl}, {wh}]")
        if split_F is None:
            split_F = (fh - fl) * 64 > (wh - wl)
        if split_F:
            m = _hull(fl, fh)[0]          # exact, shared by both halves: no gap
            stack += [(fl, m, wl, wh, depth + 1), (m, fh, wl, wh, depth + 1)]
        else:
            m = _hull(wl, wh)[0]
            stack += [(fl, fh, wl, m, depth + 1), (fl, fh, m, wh, depth + 1)]
    return n


def _product_krawczyk(x, rel):
    """Krawczyk test for (Re D, Im D)(i omega; F) = 0 (product form) on the box x (1 +- rel);
    returns the box (F ball, omega ball) if it contracts, else None."""
    r = [abs(xi) * rel for xi in x]
    X = [arb(xi, ri.upper()) for xi, ri in zip(x, r)]
    fx = _dispersion_product(acb(0, x[1]), acb(x[0]))
    J = _dispersion_product(_Jet(acb(0, X[1]), (acb(0), acb(0, 1))), _Jet(acb(X[0]), (acb(1), acb(0))))
    Jm = [[J.d[0].real, J.d[1].real], [J.d[0].imag, J.d[1].imag]]
    a, b, c, d = (Jm[0][0].mid(), Jm[0][1].mid(), Jm[1][0].mid(), Jm[1][1].mid())
    det = a * d - b * c
    if det.contains(0):
        return None
    Y = [[(d / det).mid(), (-b / det).mid()], [(-c / det).mid(), (a / det).mid()]]
    f = (fx.real, fx.imag)
    for i in range(2):
        Ki = x[i] - (Y[i][0] * f[0] + Y[i][1] * f[1])
        for j in range(2):
            cij = (1 if i == j else 0) - (Y[i][0] * Jm[0][j] + Y[i][1] * Jm[1][j])
            Ki += cij * (X[j] - x[j])
        if not X[i].contains_interior(Ki):
            return None
    return tuple(X)


#: working precision (bits) of the first-crossing cover: it proves D != 0, not digits
_COVER_BITS = 64


def first_crossing(th, strips=10, max_boxes=200000):
    """Prove that no eigenvalue has Re lambda >= 0 for 0 <= F < Fc (th: a :class:`BallThreshold`).

    1. F < F_e = pi^2/(4 + 2 pi): none, by the energy bound (i) of :func:`energy_bounds`.
    2. A Krawczyk box X around (Fc, omega) (product form, relative half-width 1e-3 .. 1e-6) holds
       exactly one zero of (Re D, Im D)(i omega; F); it contains the proven threshold ball, so
       that zero is (Fc, omega): in X, D(i omega; F) = 0 only at F = Fc.
    3. D(i omega; F) != 0 on [F0, F1] x [0, W(F)] minus X (F0 = 15/16 < F_e, F1 the top of X's F
       range), by ball evaluation over boxes (:func:`_excluded`); beyond W(F) by bound (ii), and
       for omega < 0 by D(conj lambda) = conj D(lambda) (real coefficients).
    4. So for F in [F0, Fc) no eigenvalue lies on the imaginary axis, and all eigenvalues with
       Re lambda >= 0 lie in |lambda| <= R(F) (bound (ii)); zeros of D(lambda; F), entire in
       (lambda, F), move continuously with F, so the number in the closed right half plane can
       change only by a zero crossing the imaginary axis; it is 0 at F0 (step 1), hence 0 on
       [0, Fc).  The product form equals the data-built determinant (:func:`product_form_identity`).

    Returns a dict {"claims": [...], "assumptions": [...], "boxes": n, "seconds": t, "box": X};
    the result is cached per process for equal threshold balls, problem statement and settings
    (the cover is a deterministic function of them).
    """
    _need_flint()
    key = (th.Fc.mid().man_exp(), th.Fc.rad().man_exp(), th.omega.mid().man_exp(),
           th.omega.rad().man_exp(), P.MODE, strips, max_boxes)
    hit = _CROSSING_CACHE.get(key)
    if hit is None:
        hit = _CROSSING_CACHE[key] = _first_crossing(th, strips, max_boxes)
    return dict(hit, claims=[dict(c) for c in hit["claims"]],
                assumptions=[dict(a) for a in hit["assumptions"]])


_CROSSING_CACHE = {}


def _first_crossing(th, strips, max_boxes):
    t0 = time.perf_counter()
    claims = []
    ident = product_form_identity()
    claims.append({"claim": "the exclusion form of D (product form) equals the boundary determinant "
                            "built from problem/'s mode problem",
                   "proven": bool(ident),
                   "how": "SymPy: the numerator of the difference reduces to 0 modulo C^2 - 1 - z S^2"})
    with flint.ctx.workprec(_COVER_BITS):
        Fe, _, _ = energy_bounds(arb(0))
        F0 = arb(15) / 16
        low_ok = bool(F0 < Fe)
        x = [arb(th.Fc.mid()), arb(th.omega.mid())]
        x = [xi.mid() for xi in x]
        box = None
        for rel in (arb(2) ** -10, arb(2) ** -14, arb(2) ** -17, arb(2) ** -20):
            box = _product_krawczyk(x, rel)
            if box is not None:
                break
        contains = box is not None and box[0].contains(th.Fc) and box[1].contains(th.omega)
        n, err = 0, None
        if box is not None and ident and low_ok:
            try:
                n = _cover(F0, box[0].upper(), strips, box, max_boxes)
            except BallError as exc:
                err = str(exc)
        F1 = box[0].upper() if box is not None else None
    ok = bool(ident and low_ok and contains and err is None and n > 0)
    how = (f"energy bound for F < {float(Fe.lower()):.4f}; Krawczyk box around (Fc, omega) of "
           f"relative half-width {float(rel):.1e} containing the threshold ball; D(i omega; F) != 0 "
           f"by ball evaluation on {n} boxes covering F in [15/16, {float(F1) if F1 else 0:.6f}], "
           f"0 <= omega <= 2(1+sqrt2)(5+4sqrt2) F^2 outside that box; continuity of the zeros of the "
           f"entire function D in F (they enter Re lambda >= 0 only across the imaginary axis)")
    if not ok:
        why = [err] if err else []
        why += [] if ident else ["product form not proven equal to the data-built determinant"]
        why += [] if low_ok else ["start of the cover not below the energy bound"]
        why += (["no contracting Krawczyk box"] if box is None else
                [] if contains else ["Krawczyk box does not contain the threshold"])
        how = "FAILED: " + "; ".join(why)
    claims.append({"claim": "first crossing: no eigenvalue of eq. (phi def text) with Re lambda >= 0 "
                            "for 0 <= F < Fc", "proven": ok, "how": how})
    assumptions = [
        {"claim": "the energy bounds (F_e = pi^2/(4+2pi); |omega| <= 2(1+sqrt2)(5+4sqrt2)F^2 on the axis; "
                  "|lambda| <= 2(5+4sqrt2)^2 F^2 in Re lambda >= 0) hold",
         "proven": False,
         "how": "analytic inequalities for the clamp/free-tip problem (integration by parts, "
                "Cauchy-Schwarz, Wirtinger), derived in numerics.balls.energy_bounds; not machine-checked"},
        {"claim": "zeros of D(lambda; F) are exactly the eigenvalues, D(conj lambda; F) = conj D(lambda; F), "
                  "and the zeros move continuously with F",
         "proven": False,
         "how": "D is the determinant of the tip conditions on the clamped solutions g', g of a real ODE "
                "(entire in lambda and F, real on the real axis); Hurwitz's theorem; standard, not "
                "machine-checked"},
    ]
    return {"claims": claims, "assumptions": assumptions, "boxes": n,
            "seconds": time.perf_counter() - t0, "box": box}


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
    fields: dict = field(default_factory=dict)   # name -> ball ExpPoly (varphi, adjoint, ell)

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
        from .coefficients import fixed_string, round_normwise
        out = {}
        for k, b in self.balls.items():
            # normwise, as every digit count of the project (a vanishing part costs no digit)
            n = _normwise_digits(b, self.dps)
            if digits is not None:
                n = min(n, int(digits))
            if n == 0:
                out[k] = (None, None, 0)
                continue
            boxes = _boxes(b)
            mids = [(lo + hi) / 2 for lo, hi in boxes]
            kr, ki, j = round_normwise(mids[0], mids[1] if len(mids) > 1 else None, n)
            out[k] = (fixed_string(kr, j), None if ki is None else fixed_string(ki, j), n)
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


def ball_fields(th):
    """(basis, {"varphi", "adjoint", "ell": ball ExpPoly}) at the threshold ``th`` (current
    flint precision): :func:`modes_ball` on the basis (k1, k2, conj k1, conj k2, i kappa)."""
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
    return basis, fields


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
            basis, fields = ball_fields(th)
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
    return Enclosure(balls, work, th, time.perf_counter() - t0, timings, fields if names else {})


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
            p = _normwise_digits(b, enc.dps)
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


def proof_claims(enc):
    """The claims beyond the printed digits, for an :class:`Enclosure` ``enc``: the root
    enclosure, the boundary-value problems of varphi, the adjoint and ell_c
    (:func:`check_bvps`, against :mod:`problem` as it stands when called), the first crossing
    (:func:`first_crossing`) and the quadratures.  Returns (claims, assumptions, info)."""
    th = enc.threshold
    claims = [{"claim": "(Fc, omega) is the unique zero of (Re D, Im D)(i omega; F) in the Krawczyk box",
               "proven": True,
               "how": f"Krawczyk test K(X) in int X, contraction {th.contraction:.1e}, {th.bits} bits"}]
    with flint.ctx.workprec(th.bits):
        fields = enc.fields or ball_fields(th)[1]
        claims += check_bvps(fields, th.Fc, th.omega)
    fc = first_crossing(th)
    claims += fc["claims"]
    claims.append({"claim": "every reported coefficient is the exact quadrature of its integrand tree "
                            "over the enclosed fields",
                   "proven": all(b.is_finite() for b in enc.balls.values()),
                   "how": "exact exponential-polynomial algebra in acb balls, moments "
                          "int_0^1 s^k e^(m s) ds with rigorous tail and mean-value bounds"})
    assumptions = fc["assumptions"] + [
        {"claim": "the integrand trees (generated/integrands.json) are the coefficients of the amplitude "
                  "equation", "proven": False,
         "how": "produced by the SymPy derivation and cross-checked against the hand-typed appendix; "
                "outside this proof"}]
    info = {"first_crossing_boxes": fc["boxes"]}
    return claims, assumptions, info


def proof_record(result, doc=None, drag="1/2"):
    """JSON-ready record of :func:`certify` for ``coefficients.json`` provenance (the CLI's
    ``--prove``): {"ok", "values": {name: {"claimed", "proven", "ok"}}, "claims": [{"claim",
    "proven", "how"}], "assumptions": [same shape, proven false], "working_digits", "method",
    "python_flint", "first_crossing_boxes"}.  ok means every reported digit and every claim is
    proven; the assumptions are what the proof rests on without proving.  A rigorous step that
    fails (:class:`BallError`, e.g. no zero of the dispersion relation where the result puts it)
    gives {"ok": False, "error": message, ...} rather than an exception.  No run time, so a
    rerun reproduces it."""
    _need_flint()
    try:
        out, enc = _certify(result, doc, drag, None, 3)
        claims, assumptions, info = proof_claims(enc)
    except BallError as exc:
        return {"ok": False, "error": str(exc), "values": {}, "claims": [], "assumptions": [],
                "python_flint": getattr(flint, "__version__", "?")}
    return {"ok": all(o["ok"] for o in out.values()) and all(c["proven"] for c in claims),
            "values": out, "claims": claims, "assumptions": assumptions,
            "working_digits": enc.dps,
            "method": "arb/acb balls: Krawczyk test on (Re D, Im D) = 0, acb_mat boundary solves from "
                      "problem/, ball residuals of every boundary-value problem, exclusion of "
                      "imaginary-axis eigenvalues for F < Fc by ball evaluation over boxes, exact "
                      "exponential-polynomial quadrature with bounded moments",
            "python_flint": getattr(flint, "__version__", "?"), **info}


def _boxes(ball):
    """[(lo, hi)] of the real ball, or of the real and imaginary parts of a complex one (exact)."""
    return [_endpoints(ball)] if isinstance(ball, arb) else [_endpoints(ball.real),
                                                             _endpoints(ball.imag)]


def _normwise_digits(ball, cap):
    """Proven digits of a ball, normwise as every digit count of the project
    (numerics.coefficients.enclosure_digits): the largest n <= cap such that the whole ball lies
    within half a quantum 10^(e-n) (e the decimal exponent of |z|) of one n-digit rounding of
    each part, so a vanishing imaginary part costs no digits."""
    from .coefficients import enclosure_digits
    boxes = _boxes(ball)
    return enclosure_digits(boxes[0], boxes[1] if len(boxes) > 1 else None, cap)


def _matches(ball, entry, n):
    """Whether the ball proves the printed entry to n digits: both parts lie within half the
    printed quantum (numerics.coefficients.printed_quantum) of the printed parts, so every
    point of the ball, the true value included, rounds to what is written."""
    from .coefficients import box_within_quantum, parse_decimal, printed_quantum
    texts = [entry.get("re")] + ([] if isinstance(ball, arb) else [entry.get("im")])
    if any(t is None for t in texts):
        return False
    try:
        j = printed_quantum(*(texts + [None])[:2], n)
        q = Fraction(10) ** j
        ks = [parse_decimal(t) / q for t in texts]
    except ValueError:          # e.g. an exact "0", which has no quantum
        return False
    if any(k.denominator != 1 for k in ks):
        return False
    rounded = (int(ks[0]), int(ks[1]) if len(ks) > 1 else None, j)
    return box_within_quantum(_boxes(ball), rounded)
