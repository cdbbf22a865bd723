"""Multiple-scales expansion of the full problem, collected order by order (Appendix A.1).

Substitutes F = Fc + delta^2 chi, G = delta g (delta = eps^(1/2), eqs. chi def, g def), the
two-time extension d/dt -> d/dtau + delta^2 d/dT (eq. time transform) and the expansions
(eq. wna expansions) with unknown order-k fields u_k(s, tau, T) into the residuals of
``derivation.model``, expands in delta and splits the coefficient of delta^k into

    operator (the terms linear in the order-k unknowns)  =  forcing (minus everything else),

for the differential equations (a)-(d), the constraint and the boundary conditions.  The
operator is checked to be the same at every order (``check_operator_universal``).  Forcing is in
terms of the lower-order unknown functions; ``forcing`` substitutes lower-order solutions
(E-form expressions, see ``derivation.symbols``), optionally keeping a single fast-time harmonic
without ever building the others.

>>> from problem.problems import get
>>> o = orders(get("shear-free"))
>>> [str(x.eps_power) for x in o]
['1/2', '1', '3/2']
>>> o[0].equations["b"].forcing
(0, 0, 0)
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import sympy as sp
from sympy import Add, Derivative, Function, Mul, Rational, S, expand
from sympy.core.function import AppliedUndef

from problem import problems

from . import model, scenarios
from .symbols import E, T, d_T, d_s, d_tau, delta, harmonics, s, tau, vadd, vscale

__all__ = ["MAX_ORDER", "max_power", "Equation", "Condition", "Order", "unknowns", "orders", "order",
           "forcing", "substitute", "check_operator_universal", "base_residuals"]

#: highest power of delta collected at order 1 (delta^3 = eps^(3/2), where secularity is
#: imposed); a problem of order m is expanded to delta^(2m+1) (:func:`max_power`)
MAX_ORDER = 3
_LABEL = {1: "1/2", 2: "1", 3: "3/2", 4: "2", 5: "5/2", 6: "3", 7: "7/2"}


def max_power(problem) -> int:
    """The highest power of delta the expansion of ``problem`` collects: 2 order + 1 (the
    secularity condition of its order).

    >>> from problem.problems import get
    >>> max_power(get("steady-shear")), max_power(get("steady-shear").with_order(2))
    (3, 5)
    """
    return 2 * problem.order + 1
_EQS = ("a", "b", "c", "d")
_BCS = {"r0": 0, "t0": 0, "F1": 1, "M1": 1}


@dataclass(frozen=True)
class Equation:
    """operator(unknowns) = forcing (vectors, or scalars for the constraint)."""
    operator: object
    forcing: object


@dataclass(frozen=True)
class Condition:
    """operator(unknowns at s = point) = forcing."""
    point: int
    operator: tuple
    forcing: tuple


@dataclass(frozen=True)
class Order:
    """Problem at O(eps^eps_power) = O(delta^k)."""
    k: int
    eps_power: sp.Rational
    unknowns: model.Fields
    equations: dict   # "a".."d" -> Equation
    constraint: Equation
    bcs: dict         # "r0", "t0", "F1", "M1" -> Condition


def unknowns(k):
    """Unknown order-k fields r_k, t_k, F_k, M_k as functions of (s, tau, T)."""
    lab = _LABEL.get(k, str(k))

    def vec(name):
        return tuple(Function(f"{name}[{lab}]_{a}")(s, tau, T) for a in "xyz")

    return model.Fields(vec("r"), vec("t"), vec("F"), vec("M"))


def _unknown_funcs(k):
    u = unknowns(k)
    return {x.func: (name, i) for name in ("r", "t", "F", "M")
            for i, x in enumerate(getattr(u, name))}


def _series(problem):
    """Expanded fields and the residual problem in delta (eq. wna expansions)."""
    scenarios.check(problem)
    base = scenarios.base_state(problem)
    top = max_power(problem)
    us = [unknowns(k) for k in range(1, top + 1)]

    def ser(name, b):
        return vadd(b, *[vscale(delta**k, getattr(u, name)) for k, u in enumerate(us, 1)])

    fields = model.Fields(ser("r", base.r), ser("t", base.t), ser("F", base.F), ser("M", base.M))

    def d_t(v):
        # eq. (time transform): unknown functions carry tau, T explicitly
        return tuple(sp.diff(x, tau) + delta**2 * sp.diff(x, T) for x in v)

    # the imposed flow and the tip load are the problem's (derivation/scenarios.py translates them)
    return model.problem(fields, d_t, shear_rate=0, tip_force=scenarios.tip_force(problem),
                         flow=scenarios.flow(problem), load=scenarios.load_density(problem))


def _coeffs(x, top=MAX_ORDER):
    """{k: coefficient of delta^k} for k <= top."""
    e = expand(x)
    out = {}
    for term in Add.make_args(e):
        cf, n = term.as_coeff_exponent(delta)
        n = int(n)
        if n <= top:
            out[n] = out.get(n, S.Zero) + cf
    return out


def _split(x, k):
    """Coefficient of delta^k of x split into (operator on u_k, forcing)."""
    ck = _coeffs(x, max(k, MAX_ORDER)).get(k, S.Zero)
    funcs = set(_unknown_funcs(k))
    op, rest = [], []
    for term in Add.make_args(ck):
        (op if any(f.func in funcs for f in term.atoms(AppliedUndef)) else rest).append(term)
    return Add(*op), -Add(*rest)


def _split_vec(v, k):
    parts = [_split(x, k) for x in v]
    return tuple(a for a, _ in parts), tuple(b for _, b in parts)


@lru_cache(maxsize=None)
def _orders(problem):
    prob = _series(problem)
    out = []
    for k in range(1, max_power(problem) + 1):
        eqs = {name: Equation(*_split_vec(prob.equations[name], k)) for name in _EQS}
        con = Equation(*_split(prob.constraint, k))
        bcs = {name: Condition(pt, *_split_vec(prob.bcs[name], k)) for name, pt in _BCS.items()}
        out.append(Order(k, Rational(k, 2), unknowns(k), eqs, con, bcs))
    return tuple(out)


def orders(problem=problems.DEFAULT):
    """Problems at O(eps^1/2), O(eps), O(eps^3/2) (list of ``Order``) of ``problem``
    (a :class:`problem.problems.Problem`; the shear-free one is built without any shear term).
    """
    return list(_orders(problem))


def order(k, problem=problems.DEFAULT):
    """The ``Order`` at delta^k (k = 1 .. 2 problem.order + 1)."""
    if k not in range(1, max_power(problem) + 1):
        raise ValueError(f"order k must be 1..{max_power(problem)}, got {k!r}")
    return _orders(problem)[k - 1]


def base_residuals(problem=problems.DEFAULT):
    """The delta^0 residuals (they vanish: the vertical state at F = Fc solves the problem)."""
    prob = _series(problem)
    vals = [x for name in _EQS for x in prob.equations[name]]
    vals += [prob.constraint] + [x for name in _BCS for x in prob.bcs[name]]
    return [_coeffs(x).get(0, S.Zero) for x in vals]


def _generic(expr, k):
    """Rename order-k unknowns to order-independent names (for comparing operators)."""
    rep = {}
    for f, (name, i) in _unknown_funcs(k).items():
        rep[f] = Function(f"{name}_{'xyz'[i]}")
    return expr.replace(lambda e: isinstance(e, AppliedUndef) and e.func in rep,
                        lambda e: rep[e.func](*e.args))


def check_operator_universal(problem=problems.DEFAULT):
    """True if the linear operator (equations, constraint, BCs) is the same at every order."""
    os_ = orders(problem)

    def ops(o):
        items = [x for name in _EQS for x in o.equations[name].operator]
        items += [o.constraint.operator]
        items += [x for name in _BCS for x in o.bcs[name].operator]
        return [_generic(sp.sympify(x), o.k) for x in items]

    ref = ops(os_[0])
    return all(all(sp.expand(a - b) == 0 for a, b in zip(ref, ops(o))) for o in os_[1:])


# --- substitution of lower-order solutions ----------------------------------------------------
_OPS = {s: d_s, tau: d_tau, T: d_T}


def _table(solutions):
    """{unknown function class: E-form expression} for the given lower-order solutions."""
    tab = {}
    for k, sol in solutions.items():
        for f, (name, i) in _unknown_funcs(k).items():
            tab[f] = sp.sympify(getattr(sol, name)[i])
    return tab


def _value(node, tab):
    """E-form value of an unknown-field node (function, derivative, or boundary value)."""
    if isinstance(node, Derivative):
        fn = node.expr
        val = tab[fn.func]
        for v, n in node.variable_count:
            for _ in range(int(n)):
                val = _OPS[v](val)
    else:
        fn = node
        val = tab[fn.func]
    x = fn.args[0]
    return val if x == s else val.subs(s, x)


def _is_node(e, tab):
    if isinstance(e, AppliedUndef):
        return e.func in tab
    return isinstance(e, Derivative) and isinstance(e.expr, AppliedUndef) and e.expr.func in tab


def substitute(expr, solutions):
    """Replace lower-order unknowns (and their s, tau, T derivatives) in ``expr`` by solutions.

    ``solutions``: {k: Fields in E-form}.  d/dtau acts on E, d/dT on W (``derivation.symbols``).
    """
    tab = _table(solutions)
    if isinstance(expr, tuple):
        return tuple(substitute(x, solutions) for x in expr)
    return _subs_top_down(sp.sympify(expr), tab, {})


def _subs_top_down(e, tab, memo):
    # top-down, so a Derivative of an unknown is replaced as a whole (sympy's replace works
    # bottom-up and would leave Derivative(<solution>, s) unevaluated)
    if e.is_Atom:
        return e
    hit = memo.get(e)
    if hit is None:
        if _is_node(e, tab):
            hit = _value(e, tab)
        else:
            hit = e.func(*[_subs_top_down(a, tab, memo) for a in e.args])
        memo[e] = hit
    return hit


def _term_harmonic(term, tab, n, cache):
    """Coefficient of E^n of one monomial of the generic forcing, built factor by factor."""
    acc = {0: S.One}
    for f in Mul.make_args(term):
        b, ex_ = f.as_base_exp()
        if _is_node(b, tab):
            key = b
            if key not in cache:
                cache[key] = harmonics(_value(b, tab))
            hs = cache[key]
            for _ in range(int(ex_)):
                new = {}
                for i, a in acc.items():
                    for j, bj in hs.items():
                        new[i + j] = new.get(i + j, S.Zero) + a * bj
                acc = new
        elif b == E and ex_.is_Integer:
            # an explicit fast-time harmonic of the imposed flow (e.g. cos(Omega t)) shifts n
            acc = {i + int(ex_): a for i, a in acc.items()}
        else:
            if f.has(E):
                raise ValueError("generic forcing must not contain E")
            acc = {i: a * f for i, a in acc.items()}
    return expand(acc.get(n, S.Zero))


def forcing(k, solutions, problem=problems.DEFAULT, harmonic=None):
    """Forcing of the O(delta^k) problem with lower-order ``solutions`` substituted.

    Returns {"a".."d": vector, "constraint": scalar, "r0", "t0", "F1", "M1": vector}.
    ``harmonic=n`` keeps only the coefficient of E^n (E removed), multiplying out only the
    combinations of factor harmonics that reach E^n.
    """
    o = order(k, problem)
    items = {name: o.equations[name].forcing for name in _EQS}
    items["constraint"] = o.constraint.forcing
    items.update({name: o.bcs[name].forcing for name in _BCS})
    tab = _table(solutions)
    cache = {}

    def one(x):
        x = sp.sympify(x)
        if harmonic is None:
            return expand(substitute(x, solutions))
        return Add(*[_term_harmonic(t, tab, harmonic, cache) for t in Add.make_args(expand(x))])

    return {name: (tuple(one(x) for x in v) if isinstance(v, tuple) else one(v))
            for name, v in items.items()}
