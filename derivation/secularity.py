"""Secularity (solvability) condition of the O(eps^1/2) operator, derived by integration by parts.

Nothing here is typed in from the paper. The horizontal first-order system of the
O(eps^1/2) problem (eqs. eqs 1/2, bcs 1/2), with general forcing f1..f4 in the field equations
and h in the tip force condition, is

    r' - t = f1,   F' - i omega r = f2,   M' + Fc e_z x t + e_z x F = f3,   M - e_z x t' = f4,
    r(0) = t(0) = 0,   F(1) + Fc t(1) = h,   M(1) = 0,

for the fundamental harmonic e^{i omega tau} (under a distributed follower load the straight
filament's compression Fc becomes a(s) = Fc (1 - s) and the tip force 0; the system is read from
the expansion, not typed). :func:`horizontal_operator` eliminates t, F, M
symbolically, leaving a scalar fourth-order operator L acting on each horizontal component of r
(coefficients that may depend on s) with boundary conditions for r. :func:`lagrange_identity` integrates ``psi L[r]`` by parts
(:func:`integrate_by_parts`), giving the formal adjoint L* and the boundary concomitant.
:func:`adjoint_problem` requires the coefficients of the boundary values of r that the problem
leaves free to vanish and solves the resulting linear equations for the adjoint boundary
conditions. :func:`solvability` is what remains: for the forced problem to have a solution,
int psi L[r] = int psi (forcing) must equal the known boundary terms. Finally
:func:`phi_correspondence` shows that psi = conj(phi)', with phi the paper's adjoint
(eq. adjoint def), and :func:`secularity_condition` writes the condition in the form of
eq. (solvability).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import sympy as sp

from problem import problems

from . import symbols as _symbols
from .rewrite import using
from .symbols import Fc, fd, omega, reduce, s

#: The paper's adjoint eigenfunction phi(s) (eq. adjoint def, normalised by phi(0) = 1) and its
#: conjugate; tree fields "adjoint" and "adjoint_conj".  Its statement (ODE, boundary values) is
#: read by the shared reduction from :mod:`problem`; this module derives the adjoint problem by
#: integration by parts and :func:`phi_correspondence` checks that statement against it.
adjoint = _symbols.adjoint
adjointc = _symbols.adjointc

I = sp.I
POINTS = (sp.Integer(0), sp.Integer(1))
COMPONENTS = ("x", "y")


# ---------------------------------------------------------------------------------------------
# Small vector algebra on 3-tuples (horizontal fields have a zero z component).
def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


_EZ = (sp.Integer(0), sp.Integer(0), sp.Integer(1))


def _vec(name):
    """Horizontal vector of undefined functions name_x(s), name_y(s)."""
    return (sp.Function(f"{name}_x")(s), sp.Function(f"{name}_y")(s), sp.Integer(0))


def at(expr, point, var=None):
    """Value of ``expr`` at ``var = point`` (a derivative at a point stays a ``Subs``).

    >>> f = sp.Function("f")
    >>> at(f(s).diff(s, 2), 1)
    Subs(Derivative(f(s), (s, 2)), s, 1)
    """
    var = s if var is None else var
    return sp.sympify(expr).subs(var, point)


# ---------------------------------------------------------------------------------------------
def integrate_by_parts(u, v, n, var=None, a=0, b=1):
    """Move n derivatives from v onto u:

        int_a^b u v^(n) dvar = sum_{k=0}^{n-1} (-1)^k [u^(k) v^(n-1-k)]_a^b + (-1)^n int_a^b u^(n) v dvar.

    Returns ``(boundary, integrand)`` with ``integrand = (-1)^n u^(n) v``.

    >>> u, v = sp.Function("u")(s), sp.Function("v")(s)
    >>> bt, integrand = integrate_by_parts(u, v, 1)
    >>> integrand
    -v(s)*Derivative(u(s), s)
    >>> bt
    -u(0)*v(0) + u(1)*v(1)
    """
    var = s if var is None else var
    boundary = sp.Integer(0)
    for k in range(n):
        term = u.diff(var, k) * v.diff(var, n - 1 - k)
        boundary += (-1) ** k * (at(term, b, var) - at(term, a, var))
    return boundary, (-1) ** n * u.diff(var, n) * v


def derivative_coefficients(expr, f, var=None):
    """{k: coefficient of f^(k)} of an expression linear in the derivatives of f.

    >>> f = sp.Function("f")(s)
    >>> derivative_coefficients(f.diff(s, 4) + Fc * f.diff(s, 2) + 3 * f, f)
    {0: 3, 2: Fc, 4: 1}
    """
    var = s if var is None else var
    expr = sp.expand(expr)
    derivs = {}
    for d in expr.atoms(sp.Derivative):
        if d.expr == f:
            derivs[d] = sum(int(c) for v, c in d.variable_count if v == var)
    out = {}
    rest = expr
    for d, k in sorted(derivs.items(), key=lambda kv: -kv[1]):
        c = rest.coeff(d)
        if c != 0:
            out[k] = c
        rest = sp.expand(rest - c * d)
    c0 = rest.coeff(f)
    if c0 != 0:
        out[0] = c0
    return dict(sorted(out.items()))


# ---------------------------------------------------------------------------------------------
@dataclass
class OperatorProblem:
    """L[r_j] = rhs_j (j = x, y) with L = sum_k coeffs[k](s) d^k/ds^k, and BCs."""

    r: tuple                      # (r_x(s), r_y(s))
    coeffs: dict                  # {k: a_k} (constants, or polynomials in s)
    rhs: tuple                    # forcing of each component, in f1..f4 (no h)
    bcs: dict                     # {boundary value of r_j^(k) at 0 or 1: value in f's and h}
    forcing: dict = field(default_factory=dict)   # name -> generic vector / h symbols
    problem: object = problems.DEFAULT            # the problem whose expansion it comes from

    def apply(self, u):
        """L[u]."""
        return sum(a * u.diff(s, k) for k, a in self.coeffs.items())


def typed_horizontal_system():
    """Operator parts of the horizontal O(eps^1/2) system as typed in the module docstring
    (the fallback and cross-check of :func:`expansion_horizontal_system`)."""
    r, t, F, M = _vec("r"), _vec("t"), _vec("F"), _vec("M")
    d = lambda v: tuple(x.diff(s) for x in v)  # noqa: E731
    eqs = {"a": [r[j].diff(s) - t[j] for j in range(2)],
           "b": [F[j].diff(s) - I * omega * r[j] for j in range(2)],
           "c": [M[j].diff(s) + Fc * _cross(_EZ, t)[j] + _cross(_EZ, F)[j] for j in range(2)],
           "d": [M[j] - _cross(_EZ, d(t))[j] for j in range(2)]}
    bcs = {"r0": [at(r[j], 0) for j in range(2)], "t0": [at(t[j], 0) for j in range(2)],
           "F1": [at(F[j] + Fc * t[j], 1) for j in range(2)], "M1": [at(M[j], 1) for j in range(2)]}
    return (r, t, F, M), eqs, bcs


def expansion_horizontal_system(k=3, problem=problems.DEFAULT, harmonic=1):
    """Operator parts of the order-k problem of :mod:`derivation.expansion` for horizontal fields
    in the fundamental harmonic: u_k(s, tau, T) -> u(s) e^{i omega tau}, z components 0
    (``harmonic`` n: u(s) e^{i n omega tau}, the operator the O(eps^3/2) solution needs at each
    of its harmonics).

    This is the operator the secularity condition acts on (O(eps^3/2) by default; the expansion
    checks it is the same at every order) of ``problem`` (default: the paper's).
    """
    from . import expansion
    from .symbols import tau

    o = expansion.order(k, problem)
    mine = dict(zip(("r", "t", "F", "M"), (_vec(n) for n in ("r", "t", "F", "M"))))
    rep = {}
    for name in ("r", "t", "F", "M"):
        for i, u in enumerate(getattr(o.unknowns, name)):
            rep[u.func] = mine[name][i].func if i < 2 else None
    phase = sp.exp(I * harmonic * omega * tau)

    def harmonic_part(e):
        e = sp.sympify(e).replace(
            lambda x: isinstance(x, sp.core.function.AppliedUndef) and x.func in rep,
            lambda x: (rep[x.func](x.args[0]) * phase) if rep[x.func] is not None else sp.Integer(0))
        return sp.expand(sp.simplify(e.doit() / phase))

    eqs = {n: [harmonic_part(x) for x in o.equations[n].operator[:2]] for n in ("a", "b", "c", "d")}
    bcs = {n: [harmonic_part(x) for x in o.bcs[n].operator[:2]] for n in ("r0", "t0", "F1", "M1")}
    return (mine["r"], mine["t"], mine["F"], mine["M"]), eqs, bcs


@lru_cache(maxsize=None)
def horizontal_operator(source: str = "expansion", problem=problems.DEFAULT,
                        harmonic: int = 1) -> OperatorProblem:
    """Eliminate t, F, M from the horizontal O(eps^1/2) system (module docstring).

    ``source="expansion"`` takes the operator from :mod:`derivation.expansion` (derived from the
    model; ``problem`` selects the expansion, by default the paper's: the flows change the
    forcing, not the operator); ``"typed"`` from the system written in this module's docstring.
    ``harmonic`` n: the operator on u(s) e^{i n omega tau} (expansion only; the secularity
    condition is that of n = 1).

    >>> op = horizontal_operator("typed")
    >>> op.coeffs
    {0: I*omega, 2: Fc, 4: 1}
    """
    if source == "expansion":
        (r, t, F, M), ops, bc_ops = expansion_horizontal_system(problem=problem, harmonic=harmonic)
    elif source == "typed":
        (r, t, F, M), ops, bc_ops = typed_horizontal_system()
    else:
        raise ValueError(f"source must be 'expansion' or 'typed', got {source!r}")
    f1, f2, f3, f4 = (_vec(n) for n in ("f1", "f2", "f3", "f4"))
    h = (sp.Symbol("h_x"), sp.Symbol("h_y"), sp.Integer(0))

    geometric = [ops["a"][j] - f1[j] for j in range(2)]
    force = [ops["b"][j] - f2[j] for j in range(2)]
    moment = [ops["c"][j] - f3[j] for j in range(2)]
    constitutive = [ops["d"][j] - f4[j] for j in range(2)]

    t_sol = sp.solve(geometric, t[:2], dict=True)[0]
    sub = lambda e, sol: e.subs(sol).doit()  # noqa: E731
    M_sol = sp.solve([sub(e, t_sol) for e in constitutive], M[:2], dict=True)[0]
    F_sol = sp.solve([sub(sub(e, M_sol), t_sol) for e in moment], F[:2], dict=True)[0]
    full = {**t_sol, **M_sol, **F_sol}

    odes = [sp.expand(sub(sub(e, F_sol), t_sol)) for e in force]
    coeffs = derivative_coefficients(odes[0], r[0])
    lead = coeffs[max(coeffs)]
    coeffs = {k: sp.simplify(a / lead) for k, a in coeffs.items()}
    rhs = []
    for j in range(2):
        ode = sp.expand(odes[j] / lead)
        own = derivative_coefficients(ode, r[j])
        other = derivative_coefficients(ode, r[1 - j])
        if set(own) != set(coeffs) or other \
                or any(sp.expand(own[k] - coeffs[k]) != 0 for k in coeffs):
            raise AssertionError("horizontal operator is not the same diagonal operator on x and y")
        rhs.append(sp.expand(-(ode - sum(a * r[j].diff(s, k) for k, a in coeffs.items()))))

    # Boundary conditions, written through r only, solved for the boundary values they fix.
    def through_r(e):
        return sp.expand(sub(sub(sub(e, F_sol), M_sol), t_sol))

    ends = {u.func(a): at(through_r(u), a) for vec in (t, F, M) for u in vec[:2] for a in POINTS}

    def bc_through_r(e):
        return sp.expand(sp.sympify(e).xreplace(ends))

    conditions = []
    for j in range(2):
        conditions.append(bc_through_r(bc_ops["r0"][j]))
        conditions.append(bc_through_r(bc_ops["t0"][j]))
        conditions.append(bc_through_r(bc_ops["F1"][j]) - h[j])
        conditions.append(bc_through_r(bc_ops["M1"][j]))
    values = [at(r[j].diff(s, k), a) for j in range(2) for k in range(4) for a in POINTS]
    names = {v: sp.Dummy() for v in values}
    lin = [c.xreplace(names) for c in conditions]
    fixed = [names[at(r[j].diff(s, k), a)] for j in range(2) for a in POINTS for k in (3, 2, 1, 0)]
    back = {v: k for k, v in names.items()}
    (solution,) = sp.linsolve(lin, fixed)
    bcs = {}
    for var, val in zip(fixed, solution):
        if val != var:  # linsolve leaves unfixed values as themselves
            bcs[back[var]] = sp.expand(val.xreplace(back))
    forcing = {"f1": f1, "f2": f2, "f3": f3, "f4": f4, "h": h, "t": full}
    return OperatorProblem(r=(r[0], r[1]), coeffs=coeffs, rhs=tuple(rhs), bcs=bcs, forcing=forcing,
                           problem=problem if source == "expansion" else problems.DEFAULT)


# ---------------------------------------------------------------------------------------------
@dataclass
class LagrangeIdentity:
    """int_0^1 psi L[r] ds - int_0^1 r L*[psi] ds = boundary (concomitant evaluated at 0 and 1)."""

    psi: sp.Expr
    r: sp.Expr
    adjoint_coeffs: dict          # {k: b_k}, L* = sum b_k d^k
    boundary: sp.Expr             # [P(psi, r)]_0^1
    concomitant: sp.Expr          # P(psi, r)(s) with dP/ds = psi L[r] - r L*[psi]

    def adjoint_operator(self, u):
        return sum(b * u.diff(s, k) for k, b in self.adjoint_coeffs.items())


def lagrange_identity(coeffs: dict, psi=None, r=None) -> LagrangeIdentity:
    """Integrate psi L[r] by parts term by term (:func:`integrate_by_parts`): each a_k psi r^(k)
    as (a_k psi) r^(k), so L* = sum_k (-1)^k d^k/ds^k (a_k .) also for coefficients a_k(s).

    >>> li = lagrange_identity({0: I * omega, 2: Fc, 4: 1})
    >>> li.adjoint_coeffs
    {0: I*omega, 2: Fc, 4: 1}
    """
    psi = sp.Function("psi")(s) if psi is None else psi
    r = sp.Function("r")(s) if r is None else r
    boundary = sp.Integer(0)
    adj = {}
    concomitant = sp.Integer(0)
    for k, a in coeffs.items():
        if not sp.sympify(a).has(s):
            bt, integrand = integrate_by_parts(psi, r, k)
            boundary += a * bt
            adj[k] = adj.get(k, 0) + a * (-1) ** k
            concomitant += a * sum((-1) ** j * psi.diff(s, j) * r.diff(s, k - 1 - j)
                                   for j in range(k))
            continue
        # (a psi)^(k) = sum_j C(k, j) a^(k-j) psi^(j): the adjoint gains lower derivatives
        bt, integrand = integrate_by_parts(a * psi, r, k)
        boundary += bt
        for j in range(k + 1):
            adj[j] = adj.get(j, 0) + (-1) ** k * sp.binomial(k, j) * sp.diff(a, s, k - j)
        concomitant += sum((-1) ** j * (a * psi).diff(s, j) * r.diff(s, k - 1 - j) for j in range(k))
    adj = {k: sp.simplify(b) for k, b in sorted(adj.items())}
    return LagrangeIdentity(psi=psi, r=r, adjoint_coeffs={k: b for k, b in adj.items() if b != 0},
                            boundary=sp.expand(boundary), concomitant=sp.expand(concomitant))


@dataclass
class AdjointProblem:
    """L*[psi] = 0 with boundary conditions psi-value -> value (from the killed unknowns)."""

    psi: sp.Expr
    ode: sp.Expr                  # L*[psi]
    bcs: dict                     # {psi^(k)(a): value}
    conditions: list              # the equations (coefficient of each free r value) = 0
    free_values: list             # boundary values of r the problem leaves unknown
    identity: LagrangeIdentity
    operator: OperatorProblem


def adjoint_problem(operator: OperatorProblem | None = None) -> AdjointProblem:
    """Adjoint equation and boundary conditions of the horizontal operator.

    The boundary values of r that its boundary conditions do not fix are unknown, so their
    coefficients in the concomitant must vanish; this linear system is solved for psi's
    boundary values (highest derivatives first at each end).

    >>> ap = adjoint_problem()
    >>> for k, v in sorted(ap.bcs.items(), key=str): print(k, "=", v)
    Subs(Derivative(psi(s), (s, 2)), s, 1) = -Fc*psi(1)
    Subs(Derivative(psi(s), (s, 3)), s, 1) = -Fc*Subs(Derivative(psi(s), s), s, 1)
    Subs(Derivative(psi(s), s), s, 0) = 0
    psi(0) = 0
    """
    op = horizontal_operator() if operator is None else operator
    with using(op.problem):
        return _adjoint_problem(op)


def _adjoint_problem(op):
    psi = sp.Function("psi")(s)
    rx = op.r[0]
    li = lagrange_identity(op.coeffs, psi, rx)
    order = max(op.coeffs)
    all_values = [at(rx.diff(s, k), a) for a in POINTS for k in range(order)]
    fixed = {v for v in op.bcs if v.has(rx.func)}
    free = [v for v in all_values if v not in fixed]
    psi_values = [at(psi.diff(s, k), a) for a in POINTS for k in reversed(range(order))]
    names = {v: sp.Dummy() for v in free + psi_values}
    concomitant = sp.expand(li.boundary.xreplace(names))
    conditions = [concomitant.coeff(names[v]) for v in free]
    unknowns = [names[v] for v in psi_values]
    (solution,) = sp.linsolve(conditions, unknowns)
    back = {d: v for v, d in names.items()}
    bcs = {}
    for var, val in zip(unknowns, solution):
        if val != var:
            bcs[back[var]] = sp.expand(val.xreplace(back))
    return AdjointProblem(psi=psi, ode=li.adjoint_operator(psi), bcs=bcs,
                          conditions=[c.xreplace(back) for c in conditions], free_values=free,
                          identity=li, operator=op)


# ---------------------------------------------------------------------------------------------
@dataclass
class Solvability:
    """Solvability of L[r] = rhs, r's BCs, for psi solving the adjoint problem.

    For each component j: ``integrand[j]`` (linear in the forcing functions, no derivatives of
    them) integrated over [0, 1], plus ``boundary[j]`` (forcing values at the ends and h),
    vanishes. Normalised so that the f2_j term of the integrand is ``psi f2_j``.
    """

    psi: sp.Expr
    integrand: tuple
    boundary: tuple
    adjoint: AdjointProblem

    def condition(self, j):
        return sp.Integral(self.integrand[j], (s, 0, 1)) + self.boundary[j]


def solvability(ap: AdjointProblem | None = None) -> Solvability:
    """int_0^1 psi (L[r] - rhs) ds = 0 with int psi L[r] = concomitant (adjoint psi), derivatives
    moved off the forcing by :func:`integrate_by_parts`, and the adjoint BCs used.

    >>> sv = solvability()
    >>> op = sv.adjoint.operator; psi = sv.psi
    >>> f1, f2, f3, f4 = (op.forcing[n][0] for n in ("f1", "f2", "f3", "f4"))
    >>> g3, g4 = op.forcing["f3"][1], op.forcing["f4"][1]
    >>> sp.expand(sv.integrand[0] - (psi*f2 + psi.diff(s)*g3 + psi.diff(s, 2)*g4
    ...                               + (psi.diff(s, 3) + Fc*psi.diff(s))*f1))
    0
    >>> sv.boundary[0]
    -h_x*psi(1)
    """
    ap = adjoint_problem() if ap is None else ap
    with using(ap.operator.problem):
        return _solvability(ap)


def _solvability(ap):
    op, psi = ap.operator, ap.psi
    forcing_funcs = [c for name in ("f1", "f2", "f3", "f4") for c in op.forcing[name][:2]]
    integrands, boundaries = [], []
    for j in range(2):
        rj = op.r[j]
        li = lagrange_identity(op.coeffs, psi, rj)
        # int psi L[r] ds = boundary (psi adjoint); insert r's BCs, then the adjoint BCs.
        known = sp.expand(li.boundary.xreplace({k: v for k, v in op.bcs.items() if k.has(rj.func)}))
        integrand = sp.Integer(0)
        boundary = -known
        rhs = sp.expand(op.rhs[j])
        for fcomp in forcing_funcs:
            for k, c in derivative_coefficients(rhs, fcomp).items():
                if c.has(s):     # a variable coefficient moves with psi
                    bt, moved = integrate_by_parts(c * psi, fcomp, k)
                    integrand += moved
                    boundary += bt
                    continue
                bt, moved = integrate_by_parts(psi, fcomp, k)
                integrand += c * moved
                boundary += c * bt
        boundary = sp.expand(boundary.xreplace(ap.bcs))
        # Remaining free r values must have dropped out (that is what the adjoint BCs are for).
        if any(v in boundary.atoms(sp.Subs) | boundary.atoms(sp.core.function.AppliedUndef)
               for v in ap.free_values):
            raise AssertionError("unknown boundary values of r survive in the solvability condition")
        norm = sp.simplify(sp.expand(integrand).coeff(op.forcing["f2"][j]) / psi)
        if norm.has(s) or norm == 0:
            raise AssertionError("f2 does not enter the condition as psi f2")
        integrands.append(sp.expand(integrand / norm))
        boundaries.append(sp.expand(boundary / norm))
    return Solvability(psi=psi, integrand=tuple(integrands), boundary=tuple(boundaries), adjoint=ap)


# ---------------------------------------------------------------------------------------------
def reduce_adjoint(expr):
    """Lower derivatives of phi* of order >= 4 with its ODE (eq. adjoint def) and use its boundary
    values (the rules registered above with the shared ``symbols.reduce``).

    >>> reduce_adjoint(adjointc(s).diff(s, 5) + Fc * adjointc(s).diff(s, 3) + I * omega * adjointc(s).diff(s))
    0
    >>> reduce_adjoint(fd(adjointc, 4, 1))
    -Fc*Subs(Derivative(adjointc(s), (s, 2)), s, 1)
    """
    return sp.expand(reduce(sp.expand(expr)))


def psi_to_phi(expr, psi):
    """Substitute psi = conj(phi)' (``adjointc(s)'``), including psi's values at the ends.

    >>> psi = sp.Function("psi")(s)
    >>> psi_to_phi(psi.subs(s, 1) + psi.diff(s), psi) == fd(adjointc, 1, 1) + fd(adjointc, 2, s)
    True
    """
    expr = sp.sympify(expr)
    ends = {psi.func(a): fd(adjointc, 1, a) for a in POINTS}
    return expr.xreplace(ends).subs(psi, adjointc(s).diff(s)).doit()


def _order(d):
    return sum(int(c) for _, c in d.variable_count)


@dataclass
class Correspondence:
    """psi = conj(phi)' solves the derived adjoint problem; residuals must all be 0."""

    ode_residual: sp.Expr
    bc_residuals: dict
    converse_constant: sp.Expr    # K(1) for K = (phi*)'''' + Fc (phi*)'' + i omega phi*, given psi's BCs


def phi_correspondence(ap: AdjointProblem | None = None) -> Correspondence:
    """Show symbolically that psi = conj(phi)' with phi the paper's adjoint (eq. adjoint def).

    Forward: substitute psi = (phi*)' into L*[psi] and psi's boundary conditions, reduce with
    phi's equation and boundary values; all residuals vanish. Converse: if psi solves the
    derived adjoint problem and phi* = -int_s^1 psi (so phi(1) = 0), then
    K = (phi*)'''' + Fc (phi*)'' + i omega phi* has K' = L*[psi] = 0 and K(1) = psi'''(1) +
    Fc psi'(1) = 0 by psi's BCs, so phi solves eq. (adjoint def); ``converse_constant`` is K(1)
    after the BCs.

    >>> c = phi_correspondence()
    >>> c.ode_residual, set(c.bc_residuals.values()), c.converse_constant
    (0, {0}, 0)
    """
    ap = adjoint_problem() if ap is None else ap
    with using(ap.operator.problem):
        return _phi_correspondence(ap)


def _phi_correspondence(ap):
    to_phi = lambda e: psi_to_phi(e, ap.psi)  # noqa: E731
    ode = reduce_adjoint(to_phi(ap.ode))
    bcs = {}
    for k, v in ap.bcs.items():
        bcs[k] = reduce_adjoint(to_phi(sp.expand(k - v)))
    # Converse, for L = d^4 + a(s) d^2 + i omega (a = Fc for the tip force): with chi = phi*,
    # K = chi'''' + a chi'' + a' chi' + i omega chi has K' = L*[chi'] (a'' = 0), so
    # K(1) = psi'''(1) + a(1) psi'(1) + a'(1) psi(1) + i omega chi(1), and chi(1) = 0 by
    # construction.
    coeffs = ap.operator.coeffs
    if set(coeffs) != {0, 2, 4} or sp.diff(coeffs[2], s, 2) != 0:
        raise AssertionError(f"no first integral K for the operator {coeffs}")
    a = coeffs[2]
    psi = ap.psi
    K1 = at(psi.diff(s, 3), 1) + a.subs(s, 1) * at(psi.diff(s, 1), 1) \
        + sp.diff(a, s).subs(s, 1) * at(psi, 1)
    K1 = sp.expand(K1.xreplace(ap.bcs))
    return Correspondence(ode_residual=ode, bc_residuals=bcs, converse_constant=K1)


# ---------------------------------------------------------------------------------------------
@dataclass
class SecularityCondition:
    """eq. (solvability) as derived: for j = x, y,

        int_0^1 sum_{k,i} kernel[j][(k, i)](s) f_k,i(s) ds + sum_{(k,i,n,a)} ends[j][...] f_k,i^(n)(a)
            + sum_i tip[j][i] h_i = 0,

    kernels in the paper's adjoint conjugate phi* (``adjointc``)."""

    kernel: tuple
    ends: tuple
    tip: tuple
    generic: Solvability

    def apply(self, forcing: dict):
        """Condition vector (x, y) for forcing {"f1".."f4": 3-vectors (or absent), "h": vector}.

        Each component is ``Integral(integrand, (s, 0, 1)) + boundary``.
        """
        out = []
        for j in range(2):
            integrand = sp.Integer(0)
            for (k, i), K in self.kernel[j].items():
                vec = forcing.get(f"f{k}")
                if vec is not None:
                    integrand += K * vec[i]
            boundary = sp.Integer(0)
            for (k, i, n, a), c in self.ends[j].items():
                vec = forcing.get(f"f{k}")
                if vec is not None:
                    boundary += c * at(sp.sympify(vec[i]).diff(s, n), a)
            for i, c in self.tip[j].items():
                boundary += c * forcing["h"][i]
            out.append((integrand, boundary))
        return out


def secularity_condition(sv: Solvability | None = None) -> SecularityCondition:
    """The solvability condition with psi = conj(phi)' (:func:`phi_correspondence`).

    >>> sc = secularity_condition()
    >>> sc.kernel[0][(2, 0)], sc.kernel[0][(3, 1)], sc.tip[0]
    (Derivative(adjointc(s), s), Derivative(adjointc(s), (s, 2)), {0: -Subs(Derivative(adjointc(s), s), s, 1)})
    """
    sv = solvability() if sv is None else sv
    with using(sv.adjoint.operator.problem):
        return _secularity_condition(sv)


def _secularity_condition(sv):
    op = sv.adjoint.operator
    to_phi = lambda e: reduce_adjoint(psi_to_phi(e, sv.psi))  # noqa: E731
    kernels, ends, tips = [], [], []
    h = op.forcing["h"]
    for j in range(2):
        integrand = sp.expand(to_phi(sv.integrand[j]))
        boundary = sp.expand(to_phi(sv.boundary[j]))
        kern = {}
        for k in (1, 2, 3, 4):
            for i in range(2):
                c = integrand.coeff(op.forcing[f"f{k}"][i])
                if c != 0:
                    kern[(k, i)] = c
        rest = sp.expand(integrand - sum(kern[key] * op.forcing[f"f{key[0]}"][key[1]] for key in kern))
        if rest != 0:
            raise AssertionError(f"integrand not linear in the forcing: {rest}")
        tip = {}
        for i in range(2):
            c = boundary.coeff(h[i])
            if c != 0:
                tip[i] = c
        rest = sp.expand(boundary - sum(tip[i] * h[i] for i in tip))
        end = {}
        for k in (1, 2, 3, 4):
            for i in range(2):
                fki = op.forcing[f"f{k}"][i]
                for n in range(4):
                    for a in POINTS:
                        v = at(fki.diff(s, n), a)
                        c = rest.coeff(v)
                        if c != 0:
                            end[(k, i, n, a)] = c
        rest = sp.expand(rest - sum(c * at(op.forcing[f"f{k}"][i].diff(s, n), a)
                                    for (k, i, n, a), c in end.items()))
        if rest != 0:
            raise AssertionError(f"boundary terms not linear in forcing and h: {rest}")
        kernels.append(kern)
        ends.append(end)
        tips.append(tip)
    return SecularityCondition(kernel=tuple(kernels), ends=tuple(ends), tip=tuple(tips), generic=sv)
