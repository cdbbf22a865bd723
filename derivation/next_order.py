"""The expansion past O(eps^3/2): the O(eps^3/2) solution, the O(eps^2) one, the O(eps^5/2) condition.

Order 2 of a problem (``Problem.with_order(2)``) continues the order-1 derivation with the same
machine (:mod:`derivation.expansion` collects the residuals to delta^5, ``expansion.forcing``
builds each order's forcing from the lower solutions, ``derivation.secularity`` gives the
condition):

* **The slow flow.**  dW/dT = Phi_1(W) + eps Phi_2(W) + ..., Phi_1 the order-1 equation (eq.
  amplitude W, its coefficients as symbols alpha ... xi_perp and their conjugates).  Every
  d/dT of a lower solution is replaced by it; the Phi_2 part of d/dT acting on the O(eps^1/2)
  whirling enters at O(eps^5/2) exactly as dW/dT entered at O(eps^3/2) (symbols dW2).
* **O(eps^3/2), every harmonic** (:func:`third_order`).  With dW/dT = Phi_1 the forcing of each
  fast harmonic n = 0, 1, 2, 3 is split by monomial of (W, W*, chi, g); for each monomial and
  horizontal component the horizontal system reduces (``secularity.horizontal_operator`` at
  harmonic n) to L_n r = rho(s), L_n = d^4 + Fc d^2 + i n omega, with four boundary values.  Its
  solution is a new field (:class:`Field`: the source rho, the boundary values, the harmonic)
  that the rewriting engine reduces with its ODE; the numerics solve it.  At n = 1 the problem
  is singular (varphi solves its homogeneous part) and solvable because Phi_1 is what it is; the
  freedom W_3 varphi is fixed by the **normalisation** r_3(1) = 0 in the fundamental harmonic:
  the fundamental harmonic of the tip displacement is exactly eps^(1/2) W e^(i omega tau) + c.c.
  (varphi(1) = 1) to every order, so W keeps its meaning.  t, M, F follow from the elimination
  formulas of the horizontal operator.  The solution is checked against the O(eps^3/2) problem.
* **O(eps^2)** (:func:`fourth_order`): vertical, solved by quadrature as the O(eps) problem
  (``solutions.vertical_solution``), checked.
* **O(eps^5/2)** (:func:`fifth_order_condition`): the fundamental harmonic of the forcing,
  projected by the secularity condition, gives Lambda Phi_2.

Every result is cached per problem; a failed check raises ``solutions.DerivationError``.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import sympy as sp
from sympy import Add, S, expand

from . import amplitude, expansion, secularity, solutions
from .model import Fields
from .rewrite import for_problem, register_conjugate_pair, using
from .symbols import (E, W_x, W_y, Wc_x, Wc_y, chi, conj, dW_x, dW_y, dWc_x, dWc_y, g,
                      reduce, register_conjugate_symbols, s, vadd, vanishes, zero)

__all__ = ["COEFFICIENT_SYMBOLS", "CONJUGATE_SYMBOLS", "Field", "slow_flow", "third_order",
           "GENERATORS", "dW2"]

#: the order-1 coefficients as symbols, and their conjugates (conj swaps them)
COEFFICIENT_SYMBOLS = (amplitude.alpha, amplitude.beta, amplitude.gamma, amplitude.xi_par,
                       amplitude.xi_perp)
CONJUGATE_SYMBOLS = tuple(sp.Symbol(f"{a.name}c") for a in COEFFICIENT_SYMBOLS)
for _a, _ac in zip(COEFFICIENT_SYMBOLS, CONJUGATE_SYMBOLS):
    register_conjugate_symbols(_a, _ac)

#: the names of the order-2 coefficients (problem/problems.py)
ORDER2_NAMES = ("gamma2", "eta_par", "eta_perp", "zeta_par", "zeta_perp", "alpha2", "beta2",
                "mu_par_1", "mu_par_2", "mu_par_3", "mu_perp_1", "mu_perp_2", "mu_perp_3",
                "rho1", "rho2", "rho3")
#: dW/dT at O(eps): the Phi_2 of dW/dT = Phi_1 + eps Phi_2 (its conjugates dW2c)
dW2 = (sp.Symbol("dW2_x"), sp.Symbol("dW2_y"))
dW2c = (sp.Symbol("dW2c_x"), sp.Symbol("dW2c_y"))
for _a, _ac in zip(dW2, dW2c):
    register_conjugate_symbols(_a, _ac)

#: the amplitude-equation generators a monomial is read in
GENERATORS = (W_x, W_y, Wc_x, Wc_y, chi, g)


def slow_flow(problem) -> dict:
    """{dW_x, dW_y, dWc_x, dWc_y: Phi_1 and its conjugate} (eq. amplitude W, coefficients as
    symbols).

    >>> from problem.problems import get
    >>> flow = slow_flow(get("shear-free"))
    >>> flow[dW_x]
    W_x**2*Wc_x*alpha + W_x**2*Wc_x*beta + W_x*W_y*Wc_y*beta + W_x*chi*gamma + W_y**2*Wc_x*alpha
    """
    phi = amplitude._model_equation((W_x, W_y), (Wc_x, Wc_y), chi, g, problem.steady_shear)
    phi = tuple(sp.expand(x) for x in phi)
    return {dW_x: phi[0], dW_y: phi[1], dWc_x: conj(phi[0]), dWc_y: conj(phi[1])}


# ---------------------------------------------------------------------------------------------
# fields defined by boundary-value problems
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Field:
    """A horizontal component of the O(eps^3/2) solution at one harmonic and one monomial:
    sum_k coeffs[k] f^(k) = source(s) on [0, 1] with ``bcs`` {(k, point): value} (four of them,
    plus the normalisation f(1) = 0 at the fundamental harmonic).  ``func``/``conj_func`` are the
    SymPy functions the derivation writes it with."""
    name: str
    harmonic: int
    coeffs: tuple            # ((k, a_k), ...)
    source: object
    bcs: tuple               # (((k, point), value), ...)
    func: object = field(compare=False)
    conj_func: object = field(compare=False)


def _rule(f, coeffs, source):
    """f^(k)(x), k >= 4: the ODE differentiated k - 4 times (constant coefficients)."""
    lower = [(k, a) for k, a in coeffs if k < 4]

    def rule(k, x):
        from .rewrite import _fd_reduced
        m = k - 4
        src = reduce(sp.diff(source, s, m)) if m else source
        x = sp.sympify(x)
        out = src.subs(s, x) if x != s else src
        return out - Add(*[a * _fd_reduced(f, j + m, x) for j, a in lower])
    return rule


class _Registry:
    """The fields of one problem's O(eps^3/2) solution, shared across harmonics and monomials."""

    def __init__(self, problem, prefix="u3"):
        self.problem = problem
        self.prefix = prefix
        self.fields = []
        self.by_key = {}

    def field(self, n, coeffs, source, bcs):
        source = sp.expand(source)
        bcs = tuple(sorted(((k, pt), sp.expand(v)) for (k, pt), v in bcs.items()))
        key = (n, source, bcs)
        hit = self.by_key.get(key)
        if hit is not None:
            return hit
        i = len(self.fields)
        name = f"{self.prefix}_{i}"
        f, fc = sp.Function(name), sp.Function(f"{name}c")
        coeffs_t = tuple(sorted(coeffs.items()))
        ccoeffs = tuple((k, conj(a)) for k, a in coeffs_t)
        csource = conj(source)
        cbcs = tuple(((k, pt), conj(v)) for (k, pt), v in bcs)
        register_conjugate_pair(f, fc, bcs=dict(bcs),
                                ode=(_rule(f, coeffs_t, source), _rule(fc, ccoeffs, csource)))
        fld = Field(name, n, coeffs_t, source, bcs, f, fc)
        self.fields.append(fld)
        self.by_key[key] = (fld, f)
        # the conjugate problem (harmonic -n) is solved by the conjugate field (a real problem,
        # n = 0 with a real source, by the field itself)
        self.by_key.setdefault((-n, sp.expand(csource), tuple(sorted(cbcs))), (fld, fc))
        return self.by_key[key]


def _monomials(expr):
    """{monomial in GENERATORS: coefficient} of a polynomial expression."""
    expr = sp.expand(expr)
    if expr == 0:
        return {}
    p = sp.Poly(expr, *GENERATORS)
    return {sp.Mul(*[x**e for x, e in zip(GENERATORS, mono)]): c for mono, c in p.terms()}


def _point_of(key):
    """(k, point) of a boundary value Subs(Derivative(r(s), (s, k)), s, point) or r(point)."""
    if isinstance(key, sp.Subs):
        d = key.expr
        k = sum(int(c) for _, c in d.variable_count)
        return k, int(key.point[0])
    return 0, int(key.args[0])


def _put(e, fn, value):
    """``e`` with the function ``fn`` of s replaced by the expression ``value`` (in s): f(x),
    its s-derivatives and their values at points (Subs) alike."""
    def go(x):
        if x.is_Atom:
            return x
        if isinstance(x, sp.Subs) and isinstance(x.expr, sp.Derivative) and x.expr.expr.func is fn:
            k = sum(int(c) for _, c in x.expr.variable_count)
            return sp.diff(value, s, k).subs(s, x.point[0])
        if isinstance(x, sp.Derivative) and x.expr.func is fn:
            k = sum(int(c) for _, c in x.variable_count)
            return sp.diff(value, s, k)
        if isinstance(x, sp.core.function.AppliedUndef) and x.func is fn:
            return value.subs(s, x.args[0]) if x.args[0] != s else value
        return x.func(*[go(a) for a in x.args])
    return go(sp.sympify(e))


def _substitute_forcing(expr, op, forcing, j=None):
    """``expr`` (in the generic f1..f4, h of ``op``) with the order's forcing vectors put in."""
    e = sp.sympify(expr)
    for name in ("f1", "f2", "f3", "f4"):
        for i in range(2):
            e = _put(e, op.forcing[name][i].func, sp.sympify(forcing[name][i]))
    return e.subs({op.forcing["h"][i]: forcing["h"][i] for i in range(2)})


# ---------------------------------------------------------------------------------------------
# O(eps^3/2): every harmonic
# ---------------------------------------------------------------------------------------------
def _substituted(frc, rep):
    out = {}
    for k, v in frc.items():
        if isinstance(v, tuple):
            out[k] = tuple(sp.expand(sp.sympify(x).xreplace(rep)) for x in v)
        else:
            out[k] = sp.expand(sp.sympify(v).xreplace(rep))
    return out


def _top_symbols(m):
    """dW_m/dT's symbols at the top order m: (x, y) and their conjugates (dW2 at m = 2)."""
    if m == 2:
        return dW2, dW2c
    a = (sp.Symbol(f"dW{m}_x"), sp.Symbol(f"dW{m}_y"))
    ac = (sp.Symbol(f"dW{m}c_x"), sp.Symbol(f"dW{m}c_y"))
    for x, xc in zip(a, ac):
        register_conjugate_symbols(x, xc)
    return a, ac


def flows(problem) -> dict:
    """{i: {dW_x, dW_y, dWc_x, dWc_y: Phi_i}} for i = 1 .. order: Phi_1 the order-1 equation,
    Phi_2 .. Phi_(m-1) the corrected equations found below (their coefficients as symbols),
    Phi_m (m = problem.order) the unknown of the top condition (symbols dW_m)."""
    m = problem.order
    out = {1: slow_flow(problem)}
    for i in range(2, m):
        if i != 2:
            raise NotImplementedError(f"the slow flow Phi_{i} has no model equation yet")
        phi = model_equation(problem.steady_shear)
        for name in ORDER2_NAMES:
            register_conjugate_symbols(sp.Symbol(name), sp.Symbol(name + "c"))
        out[i] = {dW_x: phi[0], dW_y: phi[1], dWc_x: conj(phi[0]), dWc_y: conj(phi[1])}
    (ax, ay), (acx, acy) = _top_symbols(m)
    out[m] = {dW_x: ax, dW_y: ay, dWc_x: acx, dWc_y: acy}
    return out


_NO_DW = {dW_x: S.Zero, dW_y: S.Zero, dWc_x: S.Zero, dWc_y: S.Zero}


def total_forcing(k, lower, problem, harmonic=None):
    """The O(delta^k) forcing with dW/dT = Phi_1 + eps Phi_2 + ... put in: d/dT of u_j with Phi_i
    lands at delta^(j + 2i), so the forcing is that of the expansion at k with Phi_1, plus, for
    each i >= 2, the d/dT part of the expansion's forcing at k - 2 (i - 1) with Phi_i (the part
    linear in dW: the forcing less its value at dW = 0)."""
    fl = flows(problem)
    out = _substituted(expansion.forcing(k, lower, problem, harmonic=harmonic), fl[1])
    for i in range(2, problem.order + 1):
        kk = k - 2 * (i - 1)
        if kk < 3:
            continue
        base = expansion.forcing(kk, {j: v for j, v in lower.items() if j < kk}, problem,
                                 harmonic=harmonic)
        with_i, without = _substituted(base, fl[i]), _substituted(base, _NO_DW)
        for key, v in out.items():
            if isinstance(v, tuple):
                out[key] = tuple(sp.expand(a + b - c) for a, b, c in zip(v, with_i[key], without[key]))
            else:
                out[key] = sp.expand(v + with_i[key] - without[key])
    return out


# ---------------------------------------------------------------------------------------------
# the loop over orders: horizontal (odd k) and vertical (even k) solutions
# ---------------------------------------------------------------------------------------------
@for_problem
@lru_cache(maxsize=None)
def solution(k, problem):
    """(fields, u_k): the O(delta^k) solution of ``problem`` at every harmonic, checked against
    its problem, with the boundary-value fields it introduces (none for an even k).  k = 1, 2
    are the order-1 derivation's (``derivation.solutions``)."""
    if k == 1:
        return [], solutions.total(solutions.leading(problem))
    if k == 2:
        return [], solutions.total(solutions.first_order(problem))
    if k >= 2 * problem.order + 1:
        raise ValueError(f"delta^{k} is the top order of problem {problem.name!r}: its condition, "
                         "not a solution")
    lower = {j: solution(j, problem)[1] for j in range(1, k)}
    if k % 2 == 0:
        return [], _vertical(k, lower, problem)
    return _horizontal(k, lower, problem)


def _vertical(k, lower, problem):
    frc = total_forcing(k, lower, problem)
    for key in ("a", "r0", "t0", "M1"):
        if any(not vanishes(x) for x in frc[key]):
            raise solutions.DerivationError(f"O(delta^{k}): forcing in ({key})")
    R = {"R2": frc["b"], "R3": frc["c"], "R4": frc["d"], "R5": frc["constraint"], "tip": frc["F1"]}
    sol = solutions.vertical_solution(expansion.order(k, problem), R, problem, f"O(delta^{k})")
    solutions.check_order(k, sol, None, problem, label=f"(O(delta^{k}))", forcing=frc)
    return sol


def _horizontal(k, lower, problem):
    reg = _Registry(problem, prefix=f"u{k}")
    parts = []
    for n in range(0, k + 1):
        frc = total_forcing(k, lower, problem, harmonic=n)
        for key in ("a", "r0", "t0", "M1"):
            if any(not vanishes(x) for x in frc[key]):
                raise solutions.DerivationError(f"O(delta^{k}) harmonic {n}: forcing in ({key})")
        if not vanishes(frc["constraint"]) or any(not vanishes(frc[q][2])
                                                  for q in ("b", "c", "d", "F1")):
            raise solutions.DerivationError(f"O(delta^{k}) harmonic {n}: vertical forcing")
        op = secularity.horizontal_operator("expansion", problem, n)
        forcing = {"f1": (S.Zero, S.Zero), "f2": frc["b"][:2], "f3": frc["c"][:2],
                   "f4": frc["d"][:2], "h": frc["F1"][:2]}
        monos = {}
        for name, vec in forcing.items():
            for i, x in enumerate(vec):
                for mono, c in _monomials(x).items():
                    monos.setdefault(mono, {nm: [S.Zero, S.Zero] for nm in forcing})[name][i] = c
        if not monos:
            continue
        r = [S.Zero, S.Zero]
        for mono, fm in monos.items():
            fm = {q: tuple(v) for q, v in fm.items()}
            for j in range(2):
                rhs = reduce(_substitute_forcing(op.rhs[j], op, fm, j))
                bcs = {}
                for key, val in op.bcs.items():
                    if key.has(op.r[j].func):
                        bcs[_point_of(key)] = reduce(_substitute_forcing(val, op, fm, j))
                if n == 1:
                    bcs[(0, 1)] = S.Zero      # the normalisation (module docstring)
                if rhs == 0 and all(v == 0 for v in bcs.values()):
                    continue
                _, f = reg.field(n, op.coeffs, rhs, bcs)
                r[j] += mono * f(s)
        fl = _harmonic_fields(r, op, forcing)
        fl = Fields(*[tuple(x * E**n for x in getattr(fl, q)) for q in ("r", "t", "F", "M")])
        parts.append(fl)
        if n > 0:
            parts.append(Fields(*[conj(getattr(fl, q)) for q in ("r", "t", "F", "M")]))
    sol = solutions.total(dict(enumerate(parts)))
    solutions.check_order(k, sol, None, problem, label="(every harmonic)",
                          forcing=total_forcing(k, lower, problem))
    return list(reg.fields), sol


def _harmonic_fields(r, op, forcing):
    """r, t, F, M of one harmonic: the elimination formulas of the horizontal operator with r and
    the harmonic's own forcing put in."""
    rx, ry = op.r
    out = {}
    for key, formula in op.forcing["t"].items():
        e = _put(_put(formula, rx.func, r[0]), ry.func, r[1])
        out[key.func.__name__] = sp.expand(reduce(_substitute_forcing(e, op, forcing, 0)))
    vec = lambda n: (out[f"{n}_x"], out[f"{n}_y"], S.Zero)  # noqa: E731
    return Fields((r[0], r[1], S.Zero), vec("t"), vec("F"), vec("M"))


def third_order(problem):
    """(fields, u_3): the O(eps^3/2) solution at every harmonic and its :class:`Field` list."""
    return solution(3, problem)


def fourth_order(problem):
    """The O(eps^2) solution (vertical, every harmonic; E-form ``Fields``), checked."""
    return solution(4, problem)[1]


# ---------------------------------------------------------------------------------------------
# the top order: the fundamental harmonic and its secularity condition
# ---------------------------------------------------------------------------------------------
def condition_generators(problem):
    """The generators of the top condition: the amplitude, chi, g and Phi_m's symbols."""
    return GENERATORS + _top_symbols(problem.order)[0]


@for_problem
@lru_cache(maxsize=None)
def top_forcing(problem):
    """The E^1 coefficients f2, f3, f4, h of the O(delta^(2m+1)) forcing (m = problem.order),
    with dW/dT = Phi_1 + ... + eps^(m-1) Phi_m (Phi_m as symbols), horizontal (checked)."""
    k = 2 * problem.order + 1
    lower = {j: solution(j, problem)[1] for j in range(1, k)}
    frc = total_forcing(k, lower, problem, harmonic=1)
    for key in ("a", "r0", "t0", "M1"):
        if any(not vanishes(x) for x in frc[key]):
            raise solutions.DerivationError(f"O(delta^{k}) fundamental forcing in ({key})")
    if not vanishes(frc["constraint"]) or any(not vanishes(frc[q][2]) for q in ("b", "c", "d", "F1")):
        raise solutions.DerivationError(f"O(delta^{k}) fundamental forcing is not horizontal")
    return {name: (frc[key][0], frc[key][1], S.Zero)
            for name, key in (("f2", "b"), ("f3", "c"), ("f4", "d"), ("h", "F1"))}


def fifth_order_forcing(problem):
    """:func:`top_forcing` of an order-2 problem: the O(eps^5/2) fundamental forcing."""
    return dict(top_forcing(problem))


@for_problem
@lru_cache(maxsize=None)
def condition(problem):
    """The top secularity condition per component: {monomial: Quadrature} (monomials in W, W*,
    chi, g and Phi_m's symbols, which carry -Lambda)."""
    op = secularity.horizontal_operator("expansion", problem)
    sc = secularity.secularity_condition(secularity.solvability(secularity.adjoint_problem(op)))
    gens = condition_generators(problem)
    out = []
    for integrand, boundary in sc.apply(top_forcing(problem)):
        mi = amplitude.monomials(integrand, gens)
        mb = amplitude.monomials(boundary, gens)
        out.append({m: amplitude.Quadrature(sp.expand(mi.get(m, 0)), sp.expand(mb.get(m, 0)))
                    for m in sorted(set(mi) | set(mb), key=sp.default_sort_key)})
    return tuple(out)


def fifth_order_condition(problem):
    """:func:`condition` of an order-2 problem (the O(eps^5/2) one)."""
    return condition(problem)


# ---------------------------------------------------------------------------------------------
# the corrected amplitude equation
# ---------------------------------------------------------------------------------------------
_m = dict(W_x=W_x, W_y=W_y, Wc_x=Wc_x, Wc_y=Wc_y)
#: each new coefficient by the monomial of the O(eps^5/2) condition that defines it
#: (component, monomial; Lambda Phi_2 = its quadrature), rho1 as a difference (see _model)
DEFINING = {
    "gamma2": (0, W_x * chi**2), "eta_par": (0, W_x * chi * g**2),
    "eta_perp": (1, W_y * chi * g**2), "zeta_par": (0, W_x * g**4), "zeta_perp": (1, W_y * g**4),
    "alpha2": (0, W_y**2 * Wc_x * chi), "beta2": (0, W_x * W_y * Wc_y * chi),
    "mu_par_1": (0, W_x**2 * Wc_x * g**2), "mu_par_2": (0, W_x * W_y * Wc_y * g**2),
    "mu_par_3": (0, W_y**2 * Wc_x * g**2), "mu_perp_1": (1, W_y**2 * Wc_y * g**2),
    "mu_perp_2": (1, W_x * W_y * Wc_x * g**2), "mu_perp_3": (1, W_x**2 * Wc_y * g**2),
    "rho2": (0, W_y**3 * Wc_x * Wc_y), "rho3": (0, W_x**3 * Wc_y**2),
}
#: names that need the steady shear
_SHEAR_NAMES = ("eta_par", "eta_perp", "zeta_par", "zeta_perp", "mu_par_1", "mu_par_2",
                "mu_par_3", "mu_perp_1", "mu_perp_2", "mu_perp_3")


def model_equation(shear=True):
    """Phi_2 of eq. (amplitude W) at the next order, in the coefficient symbols of
    ``problem.problems.ORDER2_COEFFICIENTS`` (their meaning: problem/problems.py).

    >>> model_equation(False)[0].coeff(chi**2)
    W_x*gamma2
    """
    c = {n: sp.Symbol(n) for n in ("gamma2", "eta_par", "eta_perp", "zeta_par", "zeta_perp",
                                   "alpha2", "beta2", "mu_par_1", "mu_par_2", "mu_par_3",
                                   "mu_perp_1", "mu_perp_2", "mu_perp_3", "rho1", "rho2", "rho3")}
    W, Wc = (W_x, W_y), (Wc_x, Wc_y)
    WW = W_x**2 + W_y**2
    WcW = Wc_x * W_x + Wc_y * W_y
    WcWc = Wc_x**2 + Wc_y**2
    out = []
    for j, side in ((0, "par"), (1, "perp")):
        i = 1 - j
        e = c["gamma2"] * chi**2 * W[j]
        e += chi * (c["alpha2"] * Wc[j] * WW + c["beta2"] * W[j] * WcW)
        e += c["rho1"] * W[j] * WcW**2 + c["rho2"] * Wc[j] * WW * WcW + c["rho3"] * W[j] * WW * WcWc
        if shear:
            e += c[f"eta_{side}"] * chi * g**2 * W[j] + c[f"zeta_{side}"] * g**4 * W[j]
            e += g**2 * (c[f"mu_{side}_1"] * W[j]**2 * Wc[j] + c[f"mu_{side}_2"] * W[j] * W[i] * Wc[i]
                         + c[f"mu_{side}_3"] * Wc[j] * W[i]**2)
        out.append(sp.expand(e))
    return tuple(out)


@dataclass
class NextOrder:
    """The O(eps^5/2) result: ``quadratures`` {name: Lambda times the coefficient}, ``numbers``
    {name: the coefficient as a number-valued SymPy expression}, ``relations`` {label:
    Quadrature that vanishes when the condition has the form of :func:`model_equation`},
    ``shown`` {label: True if shown symbolically (else the numbers decide: the numerics
    evaluates it)}, the equations in W and in A, the fields and the tip displacement of u_3."""
    quadratures: dict
    numbers: dict
    relations: dict
    shown: dict
    equation_W: tuple
    equation_A: tuple
    fields: list
    tip: dict
    lam: object


@for_problem
@lru_cache(maxsize=None)
def _next(problem):
    cond = fifth_order_condition(problem)
    shear = problem.steady_shear
    zeroq = amplitude.Quadrature(S.Zero)
    get = lambda j, m: cond[j].get(m, zeroq)  # noqa: E731
    lam = -get(0, dW2[0])
    quad = {}
    for name, (j, m) in DEFINING.items():
        if shear or name not in _SHEAR_NAMES:
            quad[name] = get(j, m)
    quad["rho1"] = get(0, W_x * W_y**2 * Wc_y**2) - quad["rho3"]
    # the model's coefficient of every monomial, from the named quadratures
    model = model_equation(shear)
    syms = {sp.Symbol(n): q for n, q in quad.items()}
    relations, shown = {}, {}
    relations["Lambda (y) = Lambda (x)"] = get(1, dW2[1]) + lam
    for j in range(2):
        mons = amplitude.monomials(model[j], GENERATORS)
        seen = set(m for m in cond[j] if m not in dW2)
        extra = seen - set(mons)
        if extra:
            raise amplitude.StructureError(f"O(eps^5/2) component {'xy'[j]}: monomials outside "
                                           f"the model: {sorted(map(str, extra))}")
        for m, expr_ in mons.items():
            q = zeroq
            for term in sp.Add.make_args(sp.expand(expr_)):
                coeff, sym = term.as_coeff_Mul()
                q = q + amplitude.Quadrature(coeff * syms[sym].integrand, coeff * syms[sym].boundary)
            label = f"{'xy'[j]}: {m}"
            rel = get(j, m) - q
            if rel.integrand == 0 and rel.boundary == 0:
                continue
            relations[label] = rel
    for label, rel in relations.items():
        shown[label] = bool(rel.is_zero())
    numbers = {n: q.expr() / lam.expr() for n, q in quad.items()}
    eq_W = tuple(a + amplitude.eps * b for a, b in zip(
        amplitude._model_equation((W_x, W_y), (Wc_x, Wc_y), chi, g, shear), model))
    eq_A = amplitude.rescale(eq_W, problem)
    fields, u3 = third_order(problem)
    tip = {}
    for n in (0, 2, 3):
        for j in range(2):
            h = sp.expand(u3.r[j]).coeff(E, n) if n else _steady_part(u3.r[j])
            for m, cf in amplitude.monomials(h, GENERATORS).items():
                tip[(n, j, m)] = reduce(cf.subs(s, 1))
    return NextOrder(quad, numbers, relations, shown, eq_W, eq_A, fields, tip, lam)


def _steady_part(x):
    return sum((t for t in sp.Add.make_args(sp.expand(x)) if not t.has(E)), S.Zero)


def next_order(problem):
    """The corrected amplitude equation of ``problem`` at order 2 (:class:`NextOrder`)."""
    return _next(problem)


# ---------------------------------------------------------------------------------------------
# the documents of the next order
# ---------------------------------------------------------------------------------------------
def tree_context(fields):
    """The ``extra`` of :func:`derivation.integrands.sympy_to_tree` for the next order: its
    fields (u3_k, conjugate u3_k_conj) and the order-1 coefficients as symbols."""
    syms = {}
    for a, ac in zip(COEFFICIENT_SYMBOLS, CONJUGATE_SYMBOLS):
        syms[a.name] = ["sym", a.name]
        syms[ac.name] = ["conj", ["sym", a.name]]
    fl = {}
    for f in fields:
        fl[f.func.__name__] = f.name
        fl[f.conj_func.__name__] = f"{f.name}_conj"
    return {"fields": fl, "symbols": syms}


def field_definitions(fields, ctx):
    """{name: {"harmonic", "ode", "source", "conditions", "meaning"}} of the u3 fields as trees."""
    from .integrands import sympy_to_tree
    out = {}
    for f in fields:
        out[f.name] = {
            "harmonic": f.harmonic,
            "ode": [[k, sympy_to_tree(a, ctx)] for k, a in f.coeffs],
            "source": sympy_to_tree(f.source, ctx),
            "conditions": [[k, pt, sympy_to_tree(v, ctx)] for (k, pt), v in f.bcs],
            "meaning": ("sum_k ode[k] f^(k)(s) = source(s) on [0, 1] with f^(k)(point) = value "
                        "for each condition [k, point, value]" + (
                            "; singular (varphi solves the homogeneous problem): the five "
                            "conditions are consistent, the last one is the normalisation f(1) = 0"
                            if f.harmonic == 1 else "")),
        }
    return out


def integrands_document(order1_numbers, result, problem, inputs_sha256=None, provenance=None):
    """generated/integrands_order2.json: the order-1 coefficients, the new ones, the fields they
    are written with, the relations the numbers must show, and u_3's tip displacement."""
    from .integrands import sympy_to_tree
    ctx = tree_context(result.fields)
    doc = {"schema": 1, "drag": "c", "shear": bool(problem.steady_shear), "order": problem.order,
           "coefficients": {}, "fields": field_definitions(result.fields, ctx)}
    names = ["Lambda", "alpha", "beta", "gamma"] + (["xi_par", "xi_perp"] if problem.steady_shear else [])
    for n in names:
        doc["coefficients"][n] = sympy_to_tree(order1_numbers[n], ctx)
    for n in problem.complex_parameters:
        if n in result.numbers:
            doc["coefficients"][n] = sympy_to_tree(result.numbers[n], ctx)
    doc["symbols"] = {a.name: f"the order-1 coefficient {a.name} of this document"
                      for a in COEFFICIENT_SYMBOLS if a.name in names}
    doc["checks"] = {label: sympy_to_tree(rel.expr() / result.lam.expr(), ctx)
                     for label, rel in result.relations.items() if not result.shown[label]}
    doc["tip"] = [{"harmonic": n, "component": "xy"[j], "monomial": str(m),
                   "value": sympy_to_tree(v, ctx)}
                  for (n, j, m), v in sorted(result.tip.items(), key=lambda kv: (kv[0][0], kv[0][1], str(kv[0][2])))]
    doc["meaning"] = {
        "coefficients": "Lambda and the coefficients of eq. (amplitude shear) at order 1 and the "
                        "new ones of order 2 (problem/problems.py ORDER2_COEFFICIENTS)",
        "fields": "the O(eps^3/2) solution's components, one boundary-value problem each "
                  "(derivation/next_order.py); trees name them u3_k and u3_k_conj",
        "symbols": "a [\"sym\", name] node of an order-1 coefficient is its value in this document",
        "checks": "relations among the O(eps^5/2) quadratures that the form of the corrected "
                  "equation requires and the derivation did not show symbolically: each tree "
                  "must vanish",
        "tip": "the O(eps^3/2) tip displacement r_3(1) at fast harmonic n (E^n; its conjugate "
               "at -n) per component and monomial of (W, W*, chi, g); zero at n = 1 by the "
               "normalisation"}
    if inputs_sha256 is not None:
        doc["inputs_sha256"] = inputs_sha256
    if provenance is not None:
        doc["provenance"] = provenance
    return doc


def amplitude_document(result, problem, inputs_sha256=None, provenance=None):
    """generated/amplitude_equation_order2.json: dA/dt to O(eps^5/2) in the problem's layout."""
    import hashlib
    rhs = [sp.srepr(e) for e in result.equation_A]
    used = set().union(*(e.free_symbols for e in result.equation_A))
    cparams = [n for n in problem.complex_parameters if sp.Symbol(n) in used]
    params = cparams + [n for n in problem.real_parameters if sp.Symbol(n) in used]
    doc = {"schema": 1, "order": problem.order, "variables": ["A_x", "A_y"],
           "conjugates": ["Ac_x", "Ac_y"], "parameters": params, "complex_parameters": cparams,
           "shear": bool(problem.steady_shear), "rhs": rhs,
           "sha256": hashlib.sha256("\n".join(rhs).encode()).hexdigest()}
    if inputs_sha256 is not None:
        doc["inputs_sha256"] = inputs_sha256
    if provenance is not None:
        doc["provenance"] = provenance
    return doc
