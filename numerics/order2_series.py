"""The next order's second route: every field a truncated power series, the u3 boundary-value problems solved by their Taylor recurrence.

Independent of the exponential-polynomial route (:mod:`numerics.bvp_fields`) in everything but
the trees and the order-1 modes: varphi, phi and ell_c are expanded in powers of s from their
modes (sum_j c_j r_j^n / n!), each source rho of a u3 field is its tree over these
polynomials (:class:`numerics.taylor.Taylor`, exact products and integrals), and the field is
f = f_p + sum_j a_j h_j with the recurrence of L_n = d^4 + Fc d^2 + i n omega,

    (k+1)(k+2)(k+3)(k+4) c_(k+4) = rho_k - Fc (k+1)(k+2) c_(k+2) - i n omega c_k,

f_p from c_0..c_3 = 0, h_j from c_i = delta_ij, the a_j fitted to the boundary values (four of
five at n = 1, the fifth's residual kept).  The coefficient trees are then evaluated over these
polynomials by :class:`numerics.tree_closed.Evaluator` (exact polynomial quadrature).
"""
from __future__ import annotations

from fractions import Fraction

from mpmath import mp

from . import coefficients as C
from . import trees as T
from .bvp_fields import char_roots
from .taylor import Taylor, TaylorBasis

__all__ = ["series_values", "exp_series"]


def _degree(R):
    """A degree N past which R^n / n! (n >= N) is below 2^-prec of e^R."""
    n, term = 0, mp.mpf(1)
    tiny = mp.eps * mp.mpf(2) ** -20
    while n < 2 * R + 10 or term > tiny:
        n += 1
        term = term * R / n
    return n


def exp_series(basis, roots, coefs, poly=()):
    """Taylor coefficients of sum_k poly[k] s^k + sum_j coefs[j] e^(roots[j] s).

    >>> with mp.workdps(20):
    ...     f = exp_series(TaylorBasis(), [mp.mpf(1)], [mp.mpf(1)])
    ...     mp.nstr(f(1).real, 15)
    '2.71828182845905'
    """
    R = max([abs(r) for r in roots] + [1])
    N = max(_degree(R), len(poly))
    out = []
    pw = [mp.mpf(1) * c for c in coefs]
    for n in range(N + 1):
        a = mp.fsum(pw) if pw else mp.mpf(0)
        if n < len(poly):
            a += poly[n]
        out.append(mp.mpc(a))
        pw = [p * r / (n + 1) for p, r in zip(pw, roots)]
    return Taylor.from_function(basis, out)


def _recurrence(rho, Fc, a0, N, init):
    """c_0..c_N of the series solution with c_0..c_3 = init."""
    c = list(init) + [mp.mpc(0)] * (N - 3)
    for k in range(N - 3):
        r = rho[k] if k < len(rho) else 0
        c[k + 4] = (r - Fc * (k + 1) * (k + 2) * c[k + 2] - a0 * c[k]) / ((k + 1) * (k + 2) * (k + 3) * (k + 4))
    return c


def _solve(basis, rho, Fc, omega, n, conditions):
    a0 = mp.mpc(0, n * omega)
    R = max(abs(r) for r in char_roots(a0, Fc, 1))
    N = max(_degree(R), len(rho.c) + 4 if hasattr(rho, "c") else 0)
    rc = rho.c if hasattr(rho, "c") else [rho]
    fp = Taylor.from_function(basis, _recurrence(rc, Fc, a0, N, [0, 0, 0, 0]))
    hom = [Taylor.from_function(basis, _recurrence([], Fc, a0, N, [int(i == j) for i in range(4)]))
           for j in range(4)]
    rows, rhs = [], []
    for k, pt, v in conditions:
        rows.append([h.diff(k)(pt) for h in hom])
        rhs.append(v - fp.diff(k)(pt))
    idx, residual = list(range(4)), None
    if len(rows) == 5:
        best = None
        for drop in range(4):
            ii = [i for i in range(5) if i != drop]
            M = mp.matrix([rows[i] for i in ii])
            try:
                cond = mp.mnorm(M, 1) * mp.mnorm(mp.inverse(M), 1)
            except ZeroDivisionError:
                continue
            if best is None or cond < best[0]:
                best = (cond, drop, ii)
        _, drop, idx = best
    sol = mp.lu_solve(mp.matrix([rows[i] for i in idx]), mp.matrix([rhs[i] for i in idx]))
    if len(rows) == 5:
        residual = abs(mp.fsum(rows[drop][j] * sol[j] for j in range(4)) - rhs[drop])
    coefs = list(fp.c)
    for j in range(4):
        for i, x in enumerate(hom[j].c):
            coefs[i] += sol[j] * x
    return Taylor.from_function(basis, coefs), residual


def series_values(doc, dps, names=None, drag=Fraction(1, 2)):
    """({name: value}, {u3 field: n = 1 residual}) at ``dps`` digits by the power-series route."""
    from . import deflection, linear as lin
    names = list(doc["coefficients"]) if names is None else names
    with mp.workdps(dps):
        th = lin.threshold()
        vp = lin.eigenfunction(th.Fc, th.omega)
        ad = lin.adjoint(th.Fc, th.omega)
        el = deflection.ell_modes(th.Fc)
        basis = TaylorBasis()
        fields = {"varphi": exp_series(basis, vp.roots, vp.coefs),
                  "adjoint": exp_series(basis, ad.roots, ad.coefs),
                  "ell": exp_series(basis, el.roots, el.coefs, el.poly)}
        syms = C._symbols(th.Fc, th.omega, drag)
        ev = T.Evaluator(syms, fields, basis)
        order1 = {}
        for n in ("Lambda", "alpha", "beta", "gamma", "xi_par", "xi_perp"):
            if n in doc["coefficients"]:
                v = ev.value(doc["coefficients"][n])
                order1[n] = v.constant_value() if hasattr(v, "constant_value") else v
        syms = dict(syms, **{k: v for k, v in order1.items() if k != "Lambda"})
        evs = T.Evaluator(syms, fields, basis)
        residuals = {}
        for name, fd in doc["fields"].items():
            rho = evs.value(fd["source"])
            conds = []
            for k, pt, v in fd["conditions"]:
                x = evs.value(v)
                conds.append((int(k), int(pt), x.constant_value() if hasattr(x, "constant_value") else x))
            fields[name], res = _solve(basis, rho, th.Fc, th.omega, int(fd["harmonic"]), conds)
            if res is not None:
                residuals[name] = res
        ev = T.Evaluator(syms, fields, basis)
        out = {"Fc": th.Fc, "omega": th.omega}
        for n in names:
            v = order1[n] if n in order1 else ev.value(doc["coefficients"][n])
            out[n] = v.constant_value() if hasattr(v, "constant_value") else v
    return out, residuals
