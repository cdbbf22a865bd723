"""Steady deflection ell(s; F) under weak shear (paper eqs. steady bvp, ell solution, ell solution app).

    ell'''' + F ell'' = s,   ell(0) = ell'(0) = ell''(1) = ell'''(1) = 0.          (eq. steady bvp)

The problem is stated once, in :data:`problem.DEFLECTION`; :func:`ell_modes` (the exact form the
quadratures use) solves it from that data.  The printed closed form (eq. ell solution) lives only
in the cross-check (``crosscheck.appendix_integrands.ell_closed_form``); it cancels
catastrophically as F -> 0 (terms ~ F^(-5/2) for a result ~ 1) and near s = 0.  With kappa = sqrt(F) and the entire functions

    E_m(y) = sum_n (-1)^n y^(2n) / (2n + m)!      (E_1 = sinc, E_2 = C = (1 - cos y)/y^2,
                                                   E_3 = S = (y - sin y)/y^3, E_4 = (cos y - 1 + y^2/2)/y^4,
                                                   E_5 = T = (sin y - y + y^3/6)/y^5)

an equivalent cancellation-free form is (ell'' from variation of constants in x = 1 - s, then two
integrations from s = 0):

    ell(s)   = s^5 T(kappa s) + s^2 C(kappa s) [C(kappa) - S(kappa)] + s^3 S(kappa s) [C(kappa) - sinc(kappa)],
    ell'(s)  = s^4 E_4(kappa s) + s sinc(kappa s) [C(kappa) - S(kappa)] + s^2 C(kappa s) [C(kappa) - sinc(kappa)],
    ell''(s) = x^2 C(kappa x) - x^3 S(kappa x),
    ell'''(s) = x^2 C(kappa x) - x sinc(kappa x),      x = 1 - s.

At F = 0 it is s^2 (s^3 - 10 s + 20)/120; for F -> infinity ell ~ s^3/(6F).
Double precision evaluates E_m by Taylor series for small |y| and by E_m = (1/(m-2)! - E_(m-2))/y^2
(C = sinc(y/2)^2/2, no cancellation) otherwise.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from mpmath import mp

import problem as P

__all__ = ["ell", "ell_derivative", "ell_mp", "ell_tip", "ell_closed_form_mp", "ell_modes", "EllModes"]

_NTERMS = 30
# below these |y| the Taylor series is used (its alternating sum is then well conditioned)
_SERIES_BELOW = {3: 2.5, 4: 4.0, 5: 5.0}


def _check_F(F):
    try:
        Ff = float(F)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"follower force F must be a real number, got {F!r}") from exc
    if not math.isfinite(Ff) or Ff < 0:
        raise ValueError(f"follower force F must be finite and >= 0, got {F!r}")
    return Ff


def _series(y, m):
    """E_m(y) by Horner on the Taylor series in y^2 (double)."""
    y2 = y * y
    coefs = [(-1) ** n / math.factorial(2 * n + m) for n in range(_NTERMS)]
    out = np.zeros_like(y2) + coefs[-1]
    for c in reversed(coefs[:-1]):
        out = out * y2 + c
    return out


def _sinc(y):
    y = np.asarray(y, dtype=float)
    safe = np.where(y == 0, 1.0, y)
    return np.where(y == 0, 1.0, np.sin(safe) / safe)


def _E(y, m):
    """E_m(y) for m = 1..5 in double precision (arrays)."""
    y = np.asarray(y, dtype=float)
    if m == 1:
        return _sinc(y)
    if m == 2:
        return 0.5 * _sinc(y / 2) ** 2
    big = np.abs(y) >= _SERIES_BELOW[m]
    ysafe = np.where(big, y, 1.0)
    direct = (1.0 / math.factorial(m - 2) - _E(ysafe, m - 2)) / ysafe ** 2
    return np.where(big, direct, _series(y, m))


def _as_s(s):
    s_arr = np.asarray(s, dtype=float)
    if np.any(s_arr < 0) or np.any(s_arr > 1) or not np.all(np.isfinite(s_arr)):
        raise ValueError("s must lie in [0, 1]")
    return s_arr


def ell(s, F):
    """Steady deflection ell(s; F) (eq. ell solution) in double precision, cancellation-free form.

    Accepts an array of s in [0, 1]; F >= 0 scalar.

    >>> print(f"{float(ell(1.0, 0.0)):.15f}")   # 11/120 at F = 0
    0.091666666666667
    >>> print(f"{float(ell(1.0, 1e-12)):.12f}")
    0.091666666667
    """
    F = _check_F(F)
    s = _as_s(s)
    k = math.sqrt(F)
    a = float(_E(k, 2) - _E(k, 3))
    b = float(_E(k, 2) - _E(k, 1))
    y = k * s
    out = s ** 5 * _E(y, 5) + s ** 2 * _E(y, 2) * a + s ** 3 * _E(y, 3) * b
    return out[()] if out.ndim == 0 else out


def ell_derivative(s, F, k):
    """k-th s-derivative of ell (k = 0..4) in double precision (formulas in the module docstring).

    ell'''' = s - F ell'' from eq. (steady bvp).

    >>> print(f"{float(ell_derivative(0.0, 0.0, 2)):.15f}")   # ell''(0) = 1/3 at F = 0
    0.333333333333333
    """
    F = _check_F(F)
    s = _as_s(s)
    kap = math.sqrt(F)
    if k == 0:
        return ell(s, F)
    if k == 1:
        a = float(_E(kap, 2) - _E(kap, 3))
        b = float(_E(kap, 2) - _E(kap, 1))
        y = kap * s
        out = s ** 4 * _E(y, 4) + s * _E(y, 1) * a + s ** 2 * _E(y, 2) * b
    elif k in (2, 4):
        x = 1.0 - s
        y = kap * x
        out = x ** 2 * _E(y, 2) - x ** 3 * _E(y, 3)
        if k == 4:
            out = s - F * out
    elif k == 3:
        x = 1.0 - s
        y = kap * x
        out = x ** 2 * _E(y, 2) - x * _E(y, 1)
    else:
        raise ValueError("derivative order k must be 0..4")
    return out[()] if np.ndim(out) == 0 else out


def ell_tip(F):
    """Tip deflection ell(1; F) (double).

    >>> print(f"{ell_tip(1e4) * 6e4:.4f}")   # ~ 1/(6F) for large F
    1.0299
    """
    return float(ell(1.0, F))


# ----------------------------------------------------------------------------------------------
# mpmath
# ----------------------------------------------------------------------------------------------
def _E_mp(y, m):
    """E_m(y) at mpmath precision: direct formula with guard digits covering its cancellation
    (about (m - 1) log10(1/|y|) digits for small |y|), the Taylor value 1/m! at y = 0."""
    y = mp.mpf(y)
    if y == 0:
        return mp.mpf(1) / mp.factorial(m)
    lost = max(0, int((m - 1) * -mp.log10(abs(y)))) if abs(y) < 1 else 0
    with mp.workdps(mp.dps + 10 + 2 * m + lost):
        y = mp.mpf(y)
        if m == 1:
            val = mp.sin(y) / y
        elif m == 2:
            val = mp.sinc(y / 2) ** 2 / 2
        else:
            val = (1 / mp.factorial(m - 2) - _E_mp(y, m - 2)) / y ** 2
    return +val


def ell_mp(s, F):
    """ell(s; F) at mpmath precision (same cancellation-free form as :func:`ell`).

    >>> from mpmath import mp
    >>> with mp.workdps(30):
    ...     print(mp.nstr(ell_mp(1, 0), 25))
    0.09166666666666666666666667
    """
    F = mp.mpf(F)
    if not mp.isfinite(F) or F < 0:
        raise ValueError(f"follower force F must be finite and >= 0, got {F!r}")
    s = mp.mpf(s)
    with mp.workdps(mp.dps + 10):
        k = mp.sqrt(F)
        a = _E_mp(k, 2) - _E_mp(k, 3)
        b = _E_mp(k, 2) - _E_mp(k, 1)
        y = k * s
        val = s ** 5 * _E_mp(y, 5) + s ** 2 * _E_mp(y, 2) * a + s ** 3 * _E_mp(y, 3) * b
    return +val


def ell_closed_form_mp(s, F):
    """The paper's printed closed form, eq. (ell solution), evaluated as written (F > 0).

    The formula is stated once, in :func:`crosscheck.appendix_integrands.ell_closed_form` (the
    cross-check); this is that function at derivative order 0, kept for the benchmark and stress
    scripts.  It cancels catastrophically for small F (digits lost ~ log10(F^(-5/2))): only for
    cross-checks at generous precision.
    """
    from crosscheck.appendix_integrands import ell_closed_form
    return ell_closed_form(mp.mpf(F))(mp.mpf(s), 0)


@dataclass(frozen=True)
class EllModes:
    """ell_c(s) = sum_k poly[k] s^k + sum_j coefs[j] exp(roots[j] s) (the form of eq. ell solution app).

    poly: real mpf, ascending powers (degree 3 here: a particular polynomial plus the constant and
    linear homogeneous solutions); roots = (i kappa, -i kappa), kappa = sqrt(Fc);
    coefs = (c_plus, c_minus) with c_minus = conj(c_plus).
    """
    poly: tuple
    roots: tuple
    coefs: tuple

    def __call__(self, s, k=0):
        """k-th derivative at s (mpmath)."""
        s = mp.mpf(s)
        pol = mp.mpf(0)
        for p, c in enumerate(self.poly):
            if p >= k:
                pol += c * mp.ff(p, k) * s ** (p - k)
        return pol + mp.fsum(c * r ** k * mp.exp(r * s) for r, c in zip(self.roots, self.coefs))


def _deflection_problem():
    """:data:`problem.DEFLECTION`, checked to be ell'''' + a2 ell'' = source (the structure
    :func:`ell_modes` uses: characteristic roots 0, 0, +-i sqrt(a2))."""
    prob = P.DEFLECTION
    if not (prob.order == 4 and P.is_even(prob) and not prob.ode[0] and prob.ode[2] == P.F):
        raise NotImplementedError("ell_modes needs ell'''' + F ell'' = source(s)")
    return prob


def _rational(q):
    """A Fraction of the problem data as an mpf."""
    return mp.mpf(q.numerator) / q.denominator


def _monomial(j):
    """d(k, x) of s^j."""
    return lambda k, x: mp.ff(j, k) * x ** (j - k) if k <= j else mp.mpf(0)


def ell_modes(Fc):
    """Exact exponential form of ell_c, solved from its boundary-value problem (eq. steady bvp,
    :data:`problem.DEFLECTION`), for exponential-polynomial quadrature.

    ell'''' + F ell'' = s has characteristic roots 0, 0, +-i kappa (kappa = sqrt(F)), so

        ell_c = p(s) + c_0 + c_1 s + A cos(kappa s) + B sin(kappa s),

    p the polynomial particular solution (:func:`problem.particular_polynomial`: s^3/(6F)); the
    four boundary conditions (:func:`problem.boundary_system`) give a real 4x4 system for
    (c_0, c_1, A, B), solved with 10 guard digits; then c_plus = (A - iB)/2, c_minus = conj(c_plus).
    The data are real, so the solution is real and c_minus = conj(c_plus) holds exactly.
    Requires Fc > 0 (at F = 0 the roots merge); well conditioned at Fc ~ 40.

    >>> from mpmath import mp
    >>> with mp.workdps(30):
    ...     m = ell_modes(20)
    ...     print(mp.nstr(abs(m(mp.mpf('0.3')) - ell_mp(mp.mpf('0.3'), 20)), 3) < '1e-28')
    True
    """
    dps = mp.dps
    F = mp.mpf(Fc)
    if not mp.isfinite(F) or F <= 0:
        raise ValueError(f"ell_modes needs a finite Fc > 0, got {Fc!r}")
    prob = _deflection_problem()
    with mp.workdps(dps + 10):
        F = mp.mpf(F)
        k = mp.sqrt(F)
        env = {"F": F}
        poly = [mp.mpf(c) for c in P.particular_polynomial(prob, env, number=_rational)]
        part = lambda d, x: mp.fsum(_monomial(j)(d, x) * c for j, c in enumerate(poly))  # noqa: E731
        basis = [_monomial(0), _monomial(1),
                 lambda d, x: k ** d * mp.cos(k * x + d * mp.pi / 2),
                 lambda d, x: k ** d * mp.sin(k * x + d * mp.pi / 2)]
        rows, rhs = P.boundary_system(prob, basis, part, env, number=_rational)
        c0, c1, A, B = mp.lu_solve(mp.matrix(rows), mp.matrix(rhs))
        poly = poly + [mp.mpf(0)] * max(0, 2 - len(poly))
        poly[0] += c0
        poly[1] += c1
        cp = mp.mpc(A, -B) / 2
        roots = (mp.mpc(0, k), mp.mpc(0, -k))
        coefs = (cp, mp.conj(cp))
    with mp.workdps(dps):
        return EllModes(tuple(+p for p in poly), tuple(+r for r in roots), tuple(+q for q in coefs))
