"""The O(eps^3/2) fields of the next order as exact exponential polynomials (their boundary-value problems solved in closed form).

Each field u3_k of an order-2 integrands document (``derivation.next_order.field_definitions``)
solves L_n f = rho(s) on [0, 1], L_n = d^4 + Fc d^2 + i n omega (harmonic n = 0..3), with
boundary values f^(k)(point) = v.  The source rho is a tree in the order-1 fields (varphi, phi,
ell_c) and the order-1 coefficients, so it is an :class:`~numerics.expoly.ExpPoly`
sum P_m(s) e^(m s), and so is the solution:

* a particular solution by undetermined coefficients: with p(x) = sum_k a_k x^k the ODE's
  characteristic polynomial, L (Q e^(m s)) = e^(m s) sum_j p^(j)(m)/j! Q^(j)(s); when m is a
  root of multiplicity r (the mode's own exponents at n = 1, the double root 0 and +-i kappa at
  n = 0) Q = s^r R, deg R = deg P, solved from the top degree down;
* plus sum_j c_j e^(r_j s) (1 and s for the double root 0) over the four roots of p, fitted to
  the boundary values.  At n = 1 the problem is singular (varphi solves its homogeneous part):
  the five conditions have rank four, four of them are solved and the fifth is the check of
  the derivation's solvability (its residual is reported).

The exponent basis extends the order-1 one (k1, k2, conj k1, conj k2, i kappa) by the roots of
p at n = 2 and 3 and their conjugates, so every key stays exact.
"""
from __future__ import annotations

from dataclasses import dataclass

from mpmath import mp

from .expoly import Basis, ExpPoly

__all__ = ["FieldSolution", "extended_basis", "solve_field", "char_roots"]


def char_roots(a0, a2, a4):
    """The roots (q1, -q1, q2, -q2) of a4 x^4 + a2 x^2 + a0 (x^2 from the quadratic formula).

    >>> with mp.workdps(20):
    ...     [mp.nstr(r, 6) for r in char_roots(mp.mpf(4), mp.mpf(5), mp.mpf(1))]
    ['(0.0 + 1.0j)', '(0.0 - 1.0j)', '(0.0 + 2.0j)', '(0.0 - 2.0j)']
    """
    d = mp.sqrt(mp.mpc(a2) ** 2 - 4 * a4 * a0)
    z1, z2 = (-a2 + d) / (2 * a4), (-a2 - d) / (2 * a4)
    q1, q2 = mp.sqrt(z1), mp.sqrt(z2)
    return q1, -q1, q2, -q2


def extended_basis(base, Fc, omega, harmonics=(2, 3)):
    """(basis, {n: [keys of the roots of p_n]}) : ``base`` (k1, k2, ck1, ck2, ikappa) plus,
    per harmonic n in ``harmonics``, q1, q2 of x^4 + Fc x^2 + i n omega = 0 and their conjugates.

    The order-1 keys keep their meaning (the new entries are appended), so fields built on
    ``base`` are re-keyed by zero-padding (:func:`rekey`)."""
    values, cmap, names = list(base.values), list(base.conj_map), list(base.names)
    roots = {}
    for n in harmonics:
        q1, _, q2, _ = char_roots(mp.mpc(0, n * omega), Fc, 1)
        i = len(values)
        values += [q1, q2, mp.conj(q1), mp.conj(q2)]
        cmap += [(i + 2, 1), (i + 3, 1), (i, 1), (i + 1, 1)]
        names += [f"q{n}1", f"q{n}2", f"cq{n}1", f"cq{n}2"]
        roots[n] = (i, i + 1)
    basis = Basis(values, cmap, names)
    keys = {}
    for n, (i, j) in roots.items():
        keys[n] = [basis.unit(i), basis.unit(i, -1), basis.unit(j), basis.unit(j, -1)]
    return basis, keys


def rekey(f, basis):
    """An ExpPoly of a smaller basis on ``basis`` (keys padded with zeros)."""
    pad = (0,) * (basis.n - f.basis.n)
    return ExpPoly(basis, {k + pad: list(p) for k, p in f.terms.items()})


@dataclass
class FieldSolution:
    """A solved field: ``f`` the ExpPoly; ``residual`` |dropped condition's mismatch| (n = 1;
    None else) and ``scale`` the largest term of any condition's balance, its yardstick."""
    f: object
    harmonic: int
    residual: object = None
    scale: object = None
    dropped: object = None


def _poly_derivs(a, m):
    """[p^(j)(m)/j! for j = 0..4] of p(x) = sum_k a[k] x^k."""
    out = []
    for j in range(5):
        tot = 0
        for k, ak in a.items():
            if k >= j and ak != 0:
                tot += ak * mp.binomial(k, j) * m ** (k - j)
        out.append(tot)
    return out


def _particular(source, a, resonant):
    """Q e^(m s) term by term with L(sum Q_m e^(m s)) = source; ``resonant`` {key: r}."""
    basis = source.basis
    terms = {}
    for key, P in source.terms.items():
        m = basis.value(key) if key != basis.zero else mp.mpf(0)
        c = _poly_derivs(a, m)
        r = resonant.get(key, 0)
        scale = sum(abs(ak) * max(1, abs(m)) ** k for k, ak in a.items())
        if r == 0 and abs(c[0]) < mp.mpf(10) ** (-mp.dps // 3) * scale:
            raise ArithmeticError(f"exponent {key} is nearly a root of the characteristic "
                                  f"polynomial but no exact key of one")
        d = len(P) - 1
        q = [0] * (d + r + 1)
        # coefficient of s^i of sum_j c_j Q^(j): sum_j c_j q_{i+j} (i+j)!/i!
        for i in range(d, -1, -1):
            acc = P[i]
            for j in range(r + 1, 5):
                if i + j <= d + r:
                    acc -= c[j] * q[i + j] * mp.ff(i + j, j)
            q[i + r] = acc / (c[r] * mp.ff(i + r, r))
        terms[key] = q
    return ExpPoly(basis, terms)


def _homogeneous(basis, n, root_keys):
    """The four homogeneous solutions at harmonic n as ExpPolys."""
    if n == 0:
        k0 = root_keys[0]
        return [ExpPoly.monomial(basis, 1), ExpPoly.monomial(basis, 1, 1),
                ExpPoly.monomial(basis, 1, 0, k0), ExpPoly.monomial(basis, 1, 0, root_keys[1])]
    return [ExpPoly.monomial(basis, 1, 0, k) for k in root_keys]


def solve_field(source, ode, conditions, n, root_keys, resonant):
    """The solution of sum_k ode[k] f^(k) = source with f^(k)(pt) = v for (k, pt, v) in
    ``conditions``: particular + homogeneous (four roots ``root_keys``; at n = 0 the keys of
    +-i kappa, 1 and s added).  Five conditions: the four best-conditioned ones are solved, the
    other's residual returned."""
    basis = source.basis
    fp = _particular(source, ode, resonant)
    hom = _homogeneous(basis, n, root_keys)
    dh = [[h] for h in hom]
    kmax = max(k for k, _, _ in conditions)
    for row in dh:
        for _ in range(kmax):
            row.append(row[-1].diff())
    dp = [fp]
    for _ in range(kmax):
        dp.append(dp[-1].diff())
    rows, rhs = [], []
    for k, pt, v in conditions:
        rows.append([dh[j][k](pt) for j in range(4)])
        rhs.append(v - dp[k](pt))
    if len(rows) == 4:
        sol = mp.lu_solve(mp.matrix(rows), mp.matrix(rhs))
        residual, dropped = None, None
    else:
        best = None
        for drop in range(len(rows) - 1):   # the last row (the normalisation) is always kept
            idx = [i for i in range(len(rows)) if i != drop]
            M = mp.matrix([rows[i] for i in idx])
            try:
                cond = mp.mnorm(M, 1) * mp.mnorm(mp.inverse(M), 1)
            except ZeroDivisionError:
                continue
            if best is None or cond < best[0]:
                best = (cond, drop, idx)
        _, drop, idx = best
        sol = mp.lu_solve(mp.matrix([rows[i] for i in idx]), mp.matrix([rhs[i] for i in idx]))
        residual = abs(mp.fsum(rows[drop][j] * sol[j] for j in range(4)) - rhs[drop])
        dropped = conditions[drop][:2]
    # the residual's yardstick: the largest term of any condition's balance
    scale = max(max([abs(r) for r in rhs]),
                max(abs(rows[i][j] * sol[j]) for i in range(len(rows)) for j in range(4)))
    f = fp
    for j in range(4):
        f = f + hom[j].scale(sol[j])
    return FieldSolution(f, n, residual, scale, dropped)
