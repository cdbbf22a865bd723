"""Steady deflection ell(s; F) under weak shear (paper eqs. steady bvp, ell solution, ell solution app).

    ell'''' + F ell'' = s,   ell(0) = ell'(0) = ell''(1) = ell'''(1) = 0.          (eq. steady bvp)

The printed closed form (eq. ell solution) cancels catastrophically as F -> 0 (terms ~ F^(-5/2)
for a result ~ 1) and near s = 0.  With kappa = sqrt(F) and the entire functions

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

    Cancels catastrophically for small F (digits lost ~ log10(F^(-5/2))): only for cross-checks
    at generous precision.
    """
    F = mp.mpf(F)
    s = mp.mpf(s)
    k = mp.sqrt(F)
    return (s ** 3 / (6 * F) - mp.cos(k) / F ** 2 * (1 + s) + mp.cos(k * (1 - s)) / F ** 2
            + mp.sin(k) / F ** mp.mpf(2.5) * (1 - F * s) - mp.sin(k * (1 - s)) / F ** mp.mpf(2.5))


@dataclass(frozen=True)
class EllModes:
    """ell_c(s) = sum_k poly[k] s^k + sum_j coefs[j] exp(roots[j] s) (eq. ell solution app).

    poly: real mpf, ascending powers (degree 3, poly[2] = 0); roots = (i kappa, -i kappa),
    kappa = sqrt(Fc); coefs = (c_plus, c_minus) with c_minus = conj(c_plus).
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


def ell_modes(Fc):
    """Exact exponential form of ell_c (eq. ell solution app), for exponential-polynomial quadrature.

    Expanding cos/sin[kappa (1 - s)] in e^(+- i kappa s):

        ell_c = s^3/(6F) + [sin(kappa)/F^(5/2) - cos(kappa)/F^2] - [cos(kappa)/F^2 + sin(kappa)/F^(3/2)] s
                + c_plus e^(i kappa s) + c_minus e^(-i kappa s),
        c_plus = e^(-i kappa) (1 - i/kappa) / (2F^2),   c_minus = conj(c_plus).

    Requires Fc > 0 (the form is singular at F = 0); no cancellation problem at Fc ~ 40.
    Computed with 10 guard digits, returned at the caller's precision.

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
    with mp.workdps(dps + 10):
        F = mp.mpf(F)
        k = mp.sqrt(F)
        c, s_ = mp.cos(k), mp.sin(k)
        poly = (s_ / F ** mp.mpf(2.5) - c / F ** 2, -(c / F ** 2 + s_ / F ** mp.mpf(1.5)), mp.mpf(0), 1 / (6 * F))
        cp = mp.exp(mp.mpc(0, -k)) * (1 - mp.mpc(0, 1) / k) / (2 * F ** 2)
        roots = (mp.mpc(0, k), mp.mpc(0, -k))
        coefs = (cp, mp.conj(cp))
    with mp.workdps(dps):
        return EllModes(tuple(+p for p in poly), tuple(+r for r in roots), tuple(+q for q in coefs))
