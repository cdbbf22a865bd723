"""Solutions of the expansion at O(eps^1/2) and O(eps), and the O(eps^3/2) fundamental forcing.

Everything is obtained from ``derivation.expansion`` (no forcing typed in) and checked by
substitution back into the order's equations, constraint and boundary conditions:

* O(eps^1/2) (eqs. sol 1/2, sol 1/2 G): whirling r^W = W varphi E + c.c. with t = r_s, M from the
  constitutive relation and F from the moment balance; deflection r^G = g ell_c e_x with t, M
  likewise and F^G by integrating the force balance from the tip condition.  The straight
  filament's force F_0 (-Fc e_z under the tip force, -Fc (1 - s) e_z under a distributed load)
  and the tip load come from the problem's actuation (``derivation.scenarios``).
* O(eps) (eqs. sol1 WW, t1 GW GG, r1 GW GG, M1 GW GG, F1 GW GG): forcing R(2)..R(5) split by
  origin (WW, GW, GG; "chi" for the tip term -chi e_z); the horizontal parts of the forcing are
  shown to vanish, so the particular solution is vertical: t_z from the constraint, r by
  integrating from s = 0, M from the constitutive relation, F_z by integrating the force balance
  from the tip.  The moment balance and all BCs are then checked.
* O(eps^3/2): forcing S(2), S(3), S(4) and tip forcing; their E^1 coefficients f(k), h
  (eqs. fk def, h forcing), split f = fbar + g^2 Delta f (eqs. f decomp, f W, f new).

Every function takes the :class:`problem.problems.Problem` solved (default: the paper's); its
steady shear (``Problem.steady_shear``) brings the deflection and the GW, GG parts.  Results are
cached in memory per problem.  A failed check raises ``DerivationError``.

>>> from problem.problems import get
>>> fundamental_forcing(get("shear-free"))["h"]
(-W_x*chi*Subs(Derivative(varphi(s), s), s, 1), -W_y*chi*Subs(Derivative(varphi(s), s), s, 1), 0)
"""
from __future__ import annotations

from functools import lru_cache

import sympy as sp
from sympy import Add, Function, S, Symbol, expand

from problem import problems

from . import expansion, scenarios
from .model import Fields
from .rewrite import for_problem
from .symbols import (E, W, Wc, chi, conj, cross, d_s, delta, ell, ex, ez, fd, g, integrate, p,
                      reduce, s, vadd, vanishes, varphi, vscale, w_degree, zero)

__all__ = ["DerivationError", "PARTS", "FUNDAMENTAL_PARTS", "leading", "first_order_forcing",
           "vertical_solution",
           "first_order", "total", "split_parts", "check_order", "fundamental_forcing",
           "fundamental_parts", "third_order_forcing"]

#: origins of O(eps) terms (Appendix A.3): whirling self-interaction, shear-whirling,
#: shear self-interaction, and the tip term from F = Fc + eps chi
PARTS = ("WW", "GW", "GG", "chi")


class DerivationError(RuntimeError):
    """A derived object failed its check against the order's equations."""


def total(parts):
    """Sum of a dict of ``Fields`` parts."""
    ps = list(parts.values())
    return Fields(*[vadd(*[getattr(x, n) for x in ps]) for n in ("r", "t", "F", "M")])


# --- O(eps^1/2) ------------------------------------------------------------------------------
@for_problem
@lru_cache(maxsize=None)
def _leading(problem):
    o = expansion.order(1, problem)
    parts = {}
    # whirling: r = W varphi E + c.c. (eq. phi def text), t from eq. (a), M from eq. (d),
    # F from the moment balance (c): e_z x F = -(M_s + t x F_0) for horizontal F
    mode = fd(varphi, 0, s) * E
    r = vadd(vscale(mode, W), vscale(conj(mode), Wc))
    parts["W"] = _complete_horizontal(o, r, "moment", problem)
    if problem.steady_shear:
        parts["G"] = _complete_horizontal(o, vscale(g * ell(s), ex), "tip", problem)
    return parts


def _tip_load(problem):
    """The tip follower force at the threshold (Fc, or 0 under a distributed load)."""
    return scenarios.tip_force(problem).subs(delta, 0)


def _complete_horizontal(o, r, force_from, problem):
    """t, M, F for a horizontal O(eps^1/2) displacement r (see module docstring)."""
    t = d_s(r)
    M = cross(ez, d_s(t))
    if force_from == "moment":
        lhs = vadd(d_s(M), cross(t, scenarios.base_state(problem).F))
        F = cross(ez, lhs)  # e_z x (e_z x F) = -F for horizontal F
    else:
        # integrate the force balance (b) from the tip condition F + F_tip t = 0 (steady part)
        Fprime = _solve_force_derivative(o, Fields(r, t, zero, M), o.equations["b"].forcing)
        tip = tuple(-_tip_load(problem) * x.subs(s, 1) for x in t)
        F = tuple(tip[i] - _int_from(Fprime[i], s, 1) for i in range(3))
    return Fields(r, t, tuple(expand(reduce(x)) for x in F), M)


def _int_from(f, lo, hi):
    """int_lo^hi f(s -> v) dv with a fresh variable (f may contain integrals bound by p)."""
    v = sp.Dummy("v", real=True)
    return integrate(f.subs(s, v), v, lo, hi)


def leading(problem=problems.DEFAULT):
    """O(eps^1/2) solution parts {"W": whirling, "G": deflection} (eqs. sol 1/2, sol 1/2 G).

    Checked by substitution into the O(eps^1/2) problem.  No "G" part without the steady shear.
    """
    parts = _leading(problem)
    _checked_leading(problem)
    return dict(parts)


@for_problem
@lru_cache(maxsize=None)
def _checked_leading(problem):
    check_order(1, total(_leading(problem)), {}, problem)
    return True


# --- checks ----------------------------------------------------------------------------------
@for_problem
def check_order(k, sol, lower, problem=problems.DEFAULT, label="", forcing=None):
    """Raise ``DerivationError`` unless ``sol`` solves the O(delta^k) problem given ``lower``
    (or, if given, the forcing dict ``forcing`` in the layout of ``expansion.forcing``)."""
    o = expansion.order(k, problem)
    if forcing is not None:
        frc = forcing
    else:
        frc = expansion.forcing(k, lower, problem) if lower else _own_forcing(o)
    here = {k: sol}
    bad = []
    for name, eq in o.equations.items():
        res = expansion.substitute(eq.operator, here)
        for i, (a, b) in enumerate(zip(res, frc[name])):
            if not vanishes(a - b):
                bad.append(f"eq ({name}) component {'xyz'[i]}")
    if not vanishes(expansion.substitute(o.constraint.operator, here) - frc["constraint"]):
        bad.append("constraint")
    for name, bc in o.bcs.items():
        res = expansion.substitute(bc.operator, here)
        for i, (a, b) in enumerate(zip(res, frc[name])):
            if not vanishes(a - b):
                bad.append(f"bc {name} component {'xyz'[i]}")
    if bad:
        raise DerivationError(f"O(delta^{k}) solution {label} fails: {', '.join(bad)}")
    return True


def _own_forcing(o):
    out = {name: o.equations[name].forcing for name in o.equations}
    out["constraint"] = o.constraint.forcing
    out.update({name: bc.forcing for name, bc in o.bcs.items()})
    return out


# --- O(eps) ----------------------------------------------------------------------------------
def _split_by_origin(expr, parts, origin, order):
    """Sum the terms of ``expr`` by origin; ``origin(term, (W degree, g degree))`` names a term's
    part, or None for a term that cannot occur at this order (an error in the derivation)."""
    out = {k: S.Zero for k in parts}
    for term in Add.make_args(expand(expr)):
        if term == 0:
            continue
        key = origin(term, (w_degree(term), sp.degree(term, g) if term.has(g) else 0))
        if key is None:
            raise DerivationError(f"unexpected {order} term {term}")
        out[key] += term
    return out


def _first_order_origin(term, degrees):
    if term.has(chi):
        return "chi" if degrees == (0, 0) else None
    return {(2, 0): "WW", (1, 1): "GW", (0, 2): "GG"}.get(degrees)


def split_parts(expr):
    """Split an O(eps) expression by origin: {"WW", "GW", "GG", "chi"} (degree in W and g)."""
    return _split_by_origin(expr, PARTS, _first_order_origin, "O(eps)")


@for_problem
@lru_cache(maxsize=None)
def _first_order_forcing(problem):
    lower = {1: total(_leading(problem))}
    frc = expansion.forcing(2, lower, problem)
    names = {"R1": "a", "R2": "b", "R3": "c", "R4": "d", "tip": "F1", "M1": "M1",
             "r0": "r0", "t0": "t0"}
    parts = {k: {} for k in _parts(problem)}
    for label, key in names.items():
        comps = [split_parts(reduce(x)) for x in frc[key]]
        for part in parts:
            parts[part][label] = tuple(cp[part] for cp in comps)
    r5 = split_parts(reduce(frc["constraint"]))
    for part in parts:
        parts[part]["R5"] = r5[part]
    for label in ("R1", "M1", "r0", "t0"):
        for part in parts:
            if any(not vanishes(x) for x in parts[part][label]):
                raise DerivationError(f"O(eps) forcing {label} ({part}) is not zero")
    return parts


def _parts(problem):
    return PARTS if problem.steady_shear else ("WW", "chi")


def first_order_forcing(problem=problems.DEFAULT):
    """O(eps) forcing by origin: {part: {"R2", "R3", "R4": vectors, "R5": scalar, "tip": vector}}.

    R(2)..R(5) are the forcing of eqs. (eqs 1 b-d) and (constraint 1); "tip" is the right-hand
    side of (bcs 1 c).  Parts: "WW", "GW", "GG" (steady shear only) and "chi".
    """
    fr = _first_order_forcing(problem)
    return {part: {k: fr[part][k] for k in ("R2", "R3", "R4", "R5", "tip")} for part in fr}


def _solve_force_derivative(o, fields, forcing_b):
    """dF/ds from the force balance (b) at order ``o`` with r, t known (F enters only via F_s)."""
    Fp = [Function(f"_Fprime_{a}") for a in "xyz"]
    ph = [Symbol(f"_Fp_{a}") for a in "xyz"]
    trial = Fields(fields.r, fields.t, tuple(sp.Integral(f(p), (p, 0, s)) for f in Fp), fields.M)
    res = expansion.substitute(o.equations["b"].operator, {o.k: trial})
    eqs = [sp.expand(a - b).subs({f(s): y for f, y in zip(Fp, ph)}) for a, b in zip(res, forcing_b)]
    if any(e.has(*Fp) for e in eqs):
        raise DerivationError("force balance involves F beyond F_s")
    sol = sp.solve(eqs, ph, dict=True)
    if len(sol) != 1:
        raise DerivationError("force balance does not determine F_s")
    return tuple(sol[0][y] for y in ph)


@for_problem
@lru_cache(maxsize=None)
def _first_order(problem):
    o = expansion.order(2, problem)
    fr = _first_order_forcing(problem)
    return {part: vertical_solution(o, R, problem, f"O(eps) ({part})") for part, R in fr.items()}


@for_problem
def vertical_solution(o, R, problem=problems.DEFAULT, label=""):
    """The vertical solution of an even order ``o`` (an ``expansion.Order``) with forcing ``R``
    {"R2", "R3", "R4": vectors, "R5": scalar, "tip": vector}: t_z from the constraint, r by
    integrating from s = 0, M from the constitutive relation, F_z by integrating the force balance
    from the tip.  The horizontal forcing and force must vanish (a check; the moment balance and
    the boundary conditions are checked by the caller's ``check_order``)."""
    k = o.k
    # verticality is a check: horizontal forcing must vanish
    for key in ("R2", "R3", "R4"):
        if not (vanishes(R[key][0]) and vanishes(R[key][1])):
            raise DerivationError(f"{label} forcing {key} is not vertical")
    # t: the constraint's operator is e_z.t (checked below by substitution)
    X = Symbol("_tz")
    con = expansion.substitute(o.constraint.operator, {k: Fields(zero, (0, 0, X), zero, zero)})
    tz = reduce(sp.solve(con - R["R5"], X)[0])
    t = (S.Zero, S.Zero, tz)
    # r from eq. (a) and r = 0 at s = 0
    r = (S.Zero, S.Zero, _int_from(tz, 0, s))
    # M from eq. (d): operator(M, t) = R4
    Ms = [Symbol(f"_M{a}") for a in "xyz"]
    resd = expansion.substitute(o.equations["d"].operator, {k: Fields(r, t, zero, tuple(Ms))})
    msol = sp.solve([a - b for a, b in zip(resd, R["R4"])], Ms, dict=True)[0]
    M = tuple(reduce(msol[m]) for m in Ms)
    # F: vertical, dF_z/ds from the force balance, integrated from the tip (bcs 1 c)
    Fp = _solve_force_derivative(o, Fields(r, t, zero, M), R["R2"])
    tipF = tuple(R["tip"][i] - _tip_load(problem) * t[i].subs(s, 1) for i in range(3))
    F = tuple(reduce(tipF[i] - _int_from(Fp[i], s, 1)) for i in range(3))
    if not (vanishes(F[0]) and vanishes(F[1])):
        raise DerivationError(f"{label} force is not vertical")
    return Fields(r, t, F, M)


@for_problem
@lru_cache(maxsize=None)
def _checked_first_order(problem):
    sols = _first_order(problem)
    fr = _first_order_forcing(problem)
    # each part solves the problem with its own forcing (moment balance and BCs included) ...
    for part, sol in sols.items():
        R = fr[part]
        frc = {"a": R["R1"], "b": R["R2"], "c": R["R3"], "d": R["R4"], "constraint": R["R5"],
               "F1": R["tip"], "M1": R["M1"], "r0": R["r0"], "t0": R["t0"]}
        check_order(2, sol, None, problem, label=f"({part})", forcing=frc)
    # ... and the sum solves the O(eps) problem as the expansion states it
    check_order(2, total(sols), {1: total(_leading(problem))}, problem, label="(all parts)")
    return True


def first_order(problem=problems.DEFAULT):
    """O(eps) particular solution by origin {"WW", "GW", "GG", "chi": Fields} (all vertical).

    Checked: moment balance (eqs 1 c) identically satisfied, all BCs hold.
    """
    sols = _first_order(problem)
    _checked_first_order(problem)
    return dict(sols)


# --- O(eps^3/2) ------------------------------------------------------------------------------
@for_problem
@lru_cache(maxsize=None)
def _fundamental(problem):
    lower = {1: total(_leading(problem)), 2: total(_first_order(problem))}
    frc = expansion.forcing(3, lower, problem, harmonic=1)
    out = {"f2": frc["b"], "f3": frc["c"], "f4": frc["d"], "h": frc["F1"]}
    out = {k: tuple(reduce(x) for x in v) for k, v in out.items()}
    for k, v in out.items():
        if not vanishes(v[2]):
            raise DerivationError(f"fundamental forcing {k} is not horizontal: {v[2]}")
        out[k] = (v[0], v[1], S.Zero)
    for key in ("a", "M1", "r0", "t0"):
        if any(not vanishes(x) for x in frc[key]):
            raise DerivationError(f"unexpected fundamental forcing in ({key})")
    if not vanishes(frc["constraint"]):
        raise DerivationError("unexpected fundamental forcing in the constraint")
    return out


@for_problem
def fundamental_forcing(problem=problems.DEFAULT):
    """E^1 coefficients of the O(eps^3/2) forcing (eqs. fk def, h forcing, f decomp).

    Returns {"f2", "f3", "f4", "h": horizontal 3-vectors (E removed),
    "fbar": {"f2", "f3", "f4", "h"} (the g = 0 part, eq. f W),
    "Delta_f": {"f2", "f3", "f4", "h"} (coefficient of g^2, eq. f new) or None without the
    steady shear}.  Expressions in W, Wc, dW, chi, g, c, Fc, omega, varphi, varphic, ell and
    nested Integrals (and the reduced amplitude and phase of a harmonic flow).
    """
    f = _fundamental(problem)
    out = dict(f)
    out["fbar"] = {k: tuple(reduce(expand(x).subs(g, 0)) for x in v) for k, v in f.items()}
    if problem.steady_shear:
        dfs = {}
        for k, v in f.items():
            comps = []
            for x in v:
                ex_ = expand(x)
                poly = sp.Poly(ex_, g)
                if poly.degree() > 2 or poly.coeff_monomial(g) != 0:
                    raise DerivationError(f"{k}: fundamental forcing not of the form a + g^2 b")
                comps.append(reduce(poly.coeff_monomial(g**2)))
            dfs[k] = tuple(comps)
        out["Delta_f"] = dfs
    else:
        out["Delta_f"] = None
    return out


#: origins of the E^1 forcing at O(eps^3/2) (eq. S terms): slow modulation dW/dT, the
#: bifurcation parameter chi, cubic whirling WWW, shear-shear-whirling GGW, and "flow": the
#: imposed flow forcing the filament directly (amplitude-free; zero under steady shear)
FUNDAMENTAL_PARTS = ("dW", "chi", "WWW", "GGW", "flow")


def _fundamental_origin(term, degrees):
    from .symbols import dW_x, dW_y
    if term.has(dW_x, dW_y):
        return "dW" if degrees == (1, 0) and not term.has(chi) else None
    if term.has(chi):
        return "chi" if degrees == (1, 0) else None
    return {(3, 0): "WWW", (1, 2): "GGW", (0, 0): "flow"}.get(degrees)


def _split_fundamental(expr):
    return _split_by_origin(expr, FUNDAMENTAL_PARTS, _fundamental_origin,
                            "O(eps^3/2) fundamental")


@for_problem
def fundamental_parts(problem=problems.DEFAULT):
    """``fundamental_forcing`` split by origin: {"f2", "f3", "f4", "h": {part: vector}} with
    parts "dW" (the (I - e_z e_z/2).dr/dT term), "chi", "WWW", "GGW" (eq. S terms)."""
    f = fundamental_forcing(problem)
    out = {}
    for k in ("f2", "f3", "f4", "h"):
        comps = [_split_fundamental(x) for x in f[k]]
        out[k] = {part: tuple(cp[part] for cp in comps) for part in FUNDAMENTAL_PARTS}
    return out


def third_order_forcing(problem=problems.DEFAULT, harmonic=1):
    """O(eps^3/2) forcing S(2), S(3), S(4) and the tip forcing (E^``harmonic`` coefficient)."""
    lower = {1: total(_leading(problem)), 2: total(_first_order(problem))}
    frc = expansion.forcing(3, lower, problem, harmonic=harmonic)
    return {"S2": frc["b"], "S3": frc["c"], "S4": frc["d"], "tip": frc["F1"]}
