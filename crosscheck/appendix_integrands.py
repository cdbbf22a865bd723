"""CROSS-CHECK REFERENCE: the appendix quadratures typed by hand from the paper, as integrand trees.

Transcribed from the paper (Schnitzer, shear filament), Appendix, for the paper's drag
law (I - tt/2), i.e. c = 1/2:

* Lambda = -int_0^1 conj(phi)' varphi ds                              (the Lambda definition)
* Lambda alpha, Lambda beta, Lambda gamma                              eq. (alpha beta gamma quad)
* -Lambda xi_par, -Lambda xi_perp                                      eq. (xi quad)

and the deflection ell_c in its printed trigonometric form, eq. (ell solution app).  The appendix
gives Lambda*alpha etc. and -Lambda*xi, so the trees below divide by Lambda (and negate for xi).

This module is *not* the source of the coefficients: the derivation (``python -m derivation
derive``) writes ``generated/integrands.json`` and the evaluator uses that.  These hand-typed
forms exist to cross-check the derived integrands and to run the numerics before the derivation
exists (``--integrands reference``).  Notation: V = varphi, Vc = conj(varphi), Pc = conj(phi)
(phi the adjoint), L = ell_c; ``V(k, x)`` is the k-th derivative at x.
"""
from __future__ import annotations

from mpmath import mp

from numerics.trees import I, L, Pc, V, Vc, integral, sym, var

__all__ = ["DOCUMENT", "coefficient_trees", "ell_closed_form"]

s, p, q = var("s"), var("p"), var("q")
Fc, omega = sym("Fc"), sym("omega")
iw2 = I * omega / 2                      # i omega / 2


def _int01(body):
    return integral(body, s, 0, 1)


LAMBDA = -_int01(Pc(1, s) * V(0, s))

# eq. (alpha beta gamma quad a)
_V1sq_0s = integral(V(1, p) ** 2, p, 0, s)                              # int_0^s varphi'(p)^2 dp
_V1sq_s1_0p = integral(integral(V(1, q) ** 2, q, 0, p), p, s, 1)       # int_s^1 int_0^p varphi'(q)^2 dq dp
LAMBDA_ALPHA = (
    iw2 * (_int01(Pc(1, s) * Vc(1, s) * _V1sq_0s)
           - _int01(Pc(1, s) * V(0, s) * V(1, s) * Vc(1, s)))
    + _int01(Pc(2, s) * (
        -(V(1, s) ** 2) * (Vc(3, s) + Fc * Vc(1, s))
        + V(1, 1) ** 2 * Fc * Vc(1, s)
        + iw2 * V(0, 1) ** 2 * Vc(1, s)
        - iw2 * Vc(1, s) * V(0, s) ** 2
        + I * omega * Vc(1, s) * _V1sq_s1_0p)) / 2
    + _int01(Pc(3, s) * (V(2, s) * V(1, s) * Vc(1, s) - V(1, s) ** 2 * Vc(2, s) / 2))
)

# eq. (alpha beta gamma quad b)
LAMBDA_BETA = (
    _int01(Pc(3, s) * V(1, s) ** 2 * Vc(2, s))
    - iw2 * _int01(Pc(1, s) * V(1, s) * (Vc(1, s) * V(0, s) - V(1, s) * Vc(0, s)))
    + _int01(Pc(2, s) * (
        -V(1, s) * Vc(1, s) * (V(3, s) + Fc * V(1, s))
        + Fc * V(1, 1) * Vc(1, 1) * V(1, s)
        + iw2 * V(1, s) * (V(0, 1) * Vc(0, 1) - V(0, s) * Vc(0, s)
                           - 2 * integral(V(1, p) * Vc(0, p), p, s, 1))))
)

# eq. (alpha beta gamma quad c)
LAMBDA_GAMMA = _int01(Pc(1, s) * V(2, s))

# eq. (xi quad): pieces shared by xi_par and xi_perp
_tip_L1sq = Fc * L(1, 1) ** 2                                            # Fc ell_c'(1)^2
_pL1_s1 = integral(p * L(1, p), p, s, 1)                                 # int_s^1 p ell_c'(p) dp
_common_Pc2 = _int01(Pc(2, s) * (V(1, s) * (_tip_L1sq - _pL1_s1)
                                 - L(1, s) ** 2 * (V(3, s) + Fc * V(1, s)))) / 2

MINUS_LAMBDA_XI_PAR = (
    _int01(Pc(1, s) * ((1 + iw2 * L(1, s)) * integral(V(1, p) * L(1, p), p, 0, s)
                       + s * V(1, s) * L(1, s)
                       - iw2 * L(1, s) ** 2 * V(0, s)))
    + _common_Pc2
    + _int01(Pc(2, s) * (
        L(1, s) * (Fc * V(1, 1) * L(1, 1)
                   + iw2 * integral(integral(V(1, q) * L(1, q), q, 0, p), p, s, 1)
                   + iw2 * integral(V(0, p) * L(1, p), p, s, 1)
                   - integral(p * V(1, p), p, s, 1) / 2)
        + V(1, s) * L(1, s) * (1 - s ** 2 - 2 * Fc * L(1, 1)) / 2))
    + _int01(Pc(3, s) * (L(1, s) * L(2, s) * V(1, s) + L(1, s) ** 2 * V(2, s) / 2))
)

MINUS_LAMBDA_XI_PERP = (
    _int01(Pc(1, s) * s * L(1, s) * V(1, s)) / 2
    + _common_Pc2
    + _int01(Pc(3, s) * (L(1, s) * L(2, s) * V(1, s) - L(1, s) ** 2 * V(2, s) / 2))
)


def coefficient_trees():
    """{name: number-valued tree}, each coefficient already divided by Lambda."""
    inv = LAMBDA ** -1
    return {
        "Lambda": LAMBDA.tree,
        "alpha": (LAMBDA_ALPHA * inv).tree,
        "beta": (LAMBDA_BETA * inv).tree,
        "gamma": (LAMBDA_GAMMA * inv).tree,
        "xi_par": (-MINUS_LAMBDA_XI_PAR * inv).tree,
        "xi_perp": (-MINUS_LAMBDA_XI_PERP * inv).tree,
    }


DOCUMENT = {
    "schema": 1,
    "drag": "1/2",
    "shear": True,
    "coefficients": coefficient_trees(),
    "provenance": {"source": "crosscheck/appendix_integrands.py: hand-typed from the paper's appendix, "
                             "eqs. (alpha beta gamma quad), (xi quad) and the Lambda definition"},
}


def ell_closed_form(Fc):
    """ell_c and its derivatives from the printed eq. (ell solution app), as f(s, k).

    ell_c = s^3/(6F) - cos(kappa)(1+s)/F^2 + sin(kappa)(1 - F s)/F^(5/2)
            + cos(kappa(1-s))/F^2 - sin(kappa(1-s))/F^(5/2),      kappa = sqrt(F), F = Fc.

    The trigonometric part a cos(kappa(1-s)) + b sin(kappa(1-s)) differentiates to
    (-b kappa) cos(kappa(1-s)) + (a kappa) sin(kappa(1-s)).  Used by the mpmath.quad route as a
    field independent of the exponential form built by numerics/deflection.py.

    >>> with mp.workdps(20):
    ...     ell = ell_closed_form(mp.mpf(40))
    ...     all(abs(ell(x, k)) < 1e-20 for x, k in ((0, 0), (0, 1), (1, 2), (1, 3)))  # eq. (lc problem)
    True
    >>> with mp.workdps(20):
    ...     mp.nstr(ell_closed_form(mp.mpf(40))(1, 0), 10)
    '0.003383340562'
    """
    F = mp.mpf(Fc)
    kap = mp.sqrt(F)
    ck, sk = mp.cos(kap), mp.sin(kap)
    poly = [-ck / F ** 2 + sk / F ** mp.mpf(2.5), -ck / F ** 2 - sk / F ** mp.mpf(1.5), 0, 1 / (6 * F)]
    trig = [(1 / F ** 2, -1 / F ** mp.mpf(2.5))]
    for _ in range(8):
        a, b = trig[-1]
        trig.append((-b * kap, a * kap))

    def ell(x, k=0):
        x = mp.mpf(x)
        pk = list(poly)
        for _ in range(k):
            pk = [(i + 1) * pk[i + 1] for i in range(len(pk) - 1)] or [0]
        val = mp.fsum(c * x ** i for i, c in enumerate(pk))
        while k >= len(trig):
            a, b = trig[-1]
            trig.append((-b * kap, a * kap))
        a, b = trig[k]
        arg = kap * (1 - x)
        return val + a * mp.cos(arg) + b * mp.sin(arg)

    return ell
