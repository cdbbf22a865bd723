"""The rewriting engine of the derivation: ``reduce`` to the normal form, ``integrate``, ``vanishes``.

An expression in the fields (:mod:`derivation.symbols`) is put in a normal form: derivatives of
order >= 4 eliminated with the ODEs, known boundary values applied, integrals split, integrated
where exact and their variables renamed canonically, so equal expressions compare equal.  The
ODEs and boundary values are read from :mod:`problem`, for the actuation of the problem being
derived: ``with using(problem):`` (or a function decorated with :func:`for_problem`) makes
varphi, ell_c and the adjoint those of its actuation (a distributed load gives them the
variable coefficient F (1 - s)); the paper's tip force is the default.

>>> reduce(fd(varphi, 4, s))
-Fc*Derivative(varphi(s), (s, 2)) - I*omega*varphi(s)
"""
from __future__ import annotations

import functools
import inspect
from contextlib import contextmanager
from functools import lru_cache

import sympy as sp
from sympy import Add, Derivative, I, Integral, Mul, S, Subs, Symbol, expand
from sympy.core.function import AppliedUndef

import problem as _problem

from .symbols import FIELDS, _FUNC_CONJ, Fc, adjoint, conj, ell, fd, omega, p, q, s, varphi

__all__ = ["reduce", "integrate", "vanishes", "is_zero_vector", "register_conjugate_pair",
           "using", "for_problem", "active_kind"]

# integration variables: depth 1 is p, depth 2 is q, deeper ones get fresh real names
_BOUND_NAMES = [p, q] + [Symbol(f"p{k}", real=True) for k in range(3, 8)]


def register_conjugate_pair(f, fc, bcs=None, ode=None):
    """Make ``conj`` swap the undefined functions ``f`` and ``fc``; optionally teach ``reduce``
    boundary values ``bcs = {(k, point): value}`` of ``f`` (the conjugate's are conj(value)) and
    ``ode = (rule_f, rule_fc)``, where ``rule(k, x)`` (k >= 4) returns the k-th derivative at x
    in terms of lower ones (e.g. built from ``fd``).

    Idempotent.  The fields of the theory (varphi, ell_c, the adjoint) are registered when this
    module is built, from :mod:`problem`; this is for further fields a caller introduces.
    """
    FIELDS.add(f)
    FIELDS.add(fc)
    _FUNC_CONJ[f] = fc
    _FUNC_CONJ[fc] = f
    if bcs:
        _BCS[f] = dict(bcs)
        _BCS[fc] = {key: conj(val) for key, val in bcs.items()}
    if ode:
        _ODES[f] = ode[0]
        _ODES[fc] = ode[1]
    _fd_reduced_in.cache_clear()



# The linear problems (ODE and boundary values) are read from :mod:`problem`, the one place
# that states them: varphi (eq. phi def text), ell_c (eq. lc problem) and the adjoint phi
# (eq. adjoint def, the statement the secularity stage checks against what it derives).
_PARAMETERS = {"F": Fc, "lambda": I * omega, "lambda*": -I * omega, "s": s}


def _coef(c):
    return _problem.value(c, _PARAMETERS, number=lambda fr: sp.Rational(fr.numerator, fr.denominator))


def _source_derivative(source, m, x):
    """m-th s-derivative at x of the polynomial right-hand side (ascending coefficients)."""
    out = S.Zero
    for i, c in enumerate(source):
        if i >= m and c:
            out += sp.Rational(c.numerator, c.denominator) * sp.ff(i, m) * x ** (i - m)
    return out


def _ode_rule(f, problem):
    """rule(k, x): f^(k)(x), k >= order, lowered with the problem's ODE differentiated m = k - order
    times by Leibniz' rule, f^(n+m) = source^(m) - sum_(j<n) sum_i C(m, i) a_j^(i) f^(j+m-i)
    (a_j may depend on s; every lower value reduced in turn)."""
    n = problem.order
    coefs = [(j, _coef(a)) for j, a in enumerate(problem.ode[:-1]) if a]

    def rule(k, x):
        m = k - n
        x = sp.sympify(x)
        src = _source_derivative(problem.source, m, x)
        terms = []
        for j, a in coefs:
            for i in range(m + 1):
                ai = sp.diff(a, s, i)
                if ai == 0:
                    break
                terms.append(sp.binomial(m, i) * ai.subs(s, x) * _fd_reduced(f, j + m - i, x))
        return src - Add(*terms)
    return rule


def _boundary_values(f, problem):
    """{(k, point): value} of f from the problem's conditions (normalisation included), each
    solved for its highest derivative."""
    out = {}
    for bc in problem.conditions:
        lead = max(bc.terms, key=lambda t: t[1])
        if lead[0] != _problem.ONE:
            raise ValueError(f"{problem.name}: condition {bc} is not monic in its highest derivative")
        rest = [_coef(c) * fd(f, k, bc.point) for c, k in bc.terms if k != lead[1]]
        out[(lead[1], bc.point)] = sp.Integer(bc.value) - Add(*rest)
    return out


_FIELD_NAMES = {varphi: "varphi", ell: "ell", adjoint: "adjoint"}
_DEFAULT_KIND = "tip-follower-force"
#: actuation kind -> ({field: ODE rule}, {field: boundary values}, ell: its problem)
_TABLES = {}
#: the tables in force: the active actuation's theory fields plus fields registered by callers
_ODES, _BCS = {}, {}
_ACTIVE = [_DEFAULT_KIND]


def _tables(kind):
    if kind not in _TABLES:
        probs = _problem.linear_problems(kind)
        odes, bcs = {}, {}
        for f, name in _FIELD_NAMES.items():
            prob = probs[name]
            for g, pr in ((f, prob), (_FUNC_CONJ[f], _problem.conjugate_problem(prob))):
                odes[g] = _ode_rule(g, pr)
                bcs[g] = _boundary_values(g, pr)
        _TABLES[kind] = (odes, bcs, probs["ell"])
    return _TABLES[kind]


def active_kind():
    """The actuation kind whose linear problems ``reduce`` uses now."""
    return _ACTIVE[-1]


def _activate(kind):
    odes, bcs, _ = _tables(kind)
    _ODES.update(odes)
    _BCS.update(bcs)


@contextmanager
def using(problem):
    """Reduce with the linear problems of ``problem``'s actuation inside the block (a
    :class:`problem.problems.Problem`, its ``Actuation`` or an actuation kind)."""
    kind = getattr(getattr(problem, "actuation", problem), "kind", problem)
    prev = _ACTIVE[-1]
    if kind != prev:
        _activate(kind)
    _ACTIVE.append(kind)
    try:
        yield
    finally:
        _ACTIVE.pop()
        if kind != prev:
            _activate(prev)


def for_problem(fn):
    """Run ``fn`` inside :func:`using` its ``problem`` argument (its default if not given)."""
    sig = inspect.signature(fn)
    default = sig.parameters["problem"].default

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        bound = sig.bind_partial(*args, **kwargs).arguments
        with using(bound.get("problem", default)):
            return fn(*args, **kwargs)
    return wrapper


_activate(_DEFAULT_KIND)


def _fd_reduced(f, k, x):
    """k-th derivative of f at x with order >= 4 eliminated and boundary values applied."""
    return _fd_reduced_in(_ACTIVE[-1], f, k, x)


@lru_cache(maxsize=None)
def _fd_reduced_in(kind, f, k, x):
    # the actuation kind is part of the key: the same field has other rules under another load
    if k >= 4 and f in _ODES:
        return expand(_ODES[f](k, x))
    if not isinstance(x, Symbol):
        val = _BCS.get(f, {}).get((k, x))
        if val is not None:
            return val
    return fd(f, k, x)


def _field_derivative(e):
    """(f, k, x) if ``e`` is a field, or a plain derivative of one, at a symbol x; else None."""
    if isinstance(e, AppliedUndef) and e.func in FIELDS and len(e.args) == 1:
        return e.func, 0, e.args[0]
    if isinstance(e, Derivative) and isinstance(e.expr, AppliedUndef) and e.expr.func in FIELDS:
        (x,) = e.expr.args
        if all(v == x for v in e.variables):
            return e.expr.func, e.derivative_count, x
    return None


def reduce(expr, ell_first_integral=False):
    """Normal form of an expression in the fields.

    * derivatives of order >= 4 of varphi, varphic, ell (any argument) are eliminated with their
      ODEs (eqs. phi def text, lc problem);
    * known boundary values are applied: varphi(0) = varphi'(0) = varphi''(1) = varphi'''(1) = 0,
      varphi(1) = 1, ell(0) = ell'(0) = ell''(1) = ell'''(1) = 0, the same for the conjugate;
    * integrals are put in a linear normal form: body expanded, split term by term, factors free
      of the integration variable taken out, polynomial and exact-derivative terms integrated
      (f^(k+1) f^(k)^n -> f^(k)^(n+1)/(n+1)), empty ranges dropped, and integration variables
      renamed by nesting depth (p outermost, then q) so equal integrals compare equal.
    * ``ell_first_integral=True`` also eliminates ell''' by the first integral (eq. ellc relation)
      ell''' = (x^2 - 1)/2 + Fc ell'(1) - Fc ell'.

    Vectors (tuples) are reduced componentwise.

    >>> reduce(Integral(2*varphi(p)*Derivative(varphi(p), p), (p, 0, s)))
    varphi(s)**2
    >>> reduce(fd(ell, 5, 1))
    1
    """
    if isinstance(expr, tuple):
        return tuple(reduce(x, ell_first_integral) for x in expr)
    e = _Reducer(ell_first_integral).run(sp.sympify(expr))
    return _canon_bound(e)


class _Reducer:
    def __init__(self, ell_first_integral):
        self.ell3 = ell_first_integral
        self.memo = {}

    def field(self, f, k, x):
        out = _fd_reduced(f, k, x)
        if self.ell3:
            out = out.replace(lambda a: _is_ell3(a), lambda a: _ell3_value(a))
        return out

    def run(self, e):
        if e.is_Atom:
            return e
        hit = self.memo.get(e)
        if hit is not None:
            return hit
        out = self._run(e)
        self.memo[e] = out
        return out

    def _run(self, e):
        m = _field_derivative(e)
        if m is not None:
            return self.field(*m)
        if isinstance(e, Subs):
            m = _field_derivative(e.expr)
            if m is not None and len(e.variables) == 1 and m[2] == e.variables[0]:
                return self.field(m[0], m[1], e.point[0])
            return Subs(self.run(e.expr), e.variables, e.point).doit()
        if isinstance(e, AppliedUndef) and e.func in FIELDS and len(e.args) == 1:
            return self.field(e.func, 0, self.run(e.args[0]))
        if isinstance(e, Integral):
            return self.integral(e)
        if isinstance(e, Derivative):
            inner = self.run(e.expr)
            return self.run(sp.diff(inner, *e.variable_count))
        return e.func(*[self.run(a) for a in e.args])

    def integral(self, e):
        body = e.function
        lims = list(e.limits)
        # nested single-limit form: innermost limit first in sympy's list
        for lim in lims[:-1]:
            body = Integral(body, lim)
        v, lo, hi = lims[-1]
        return self.integrate(self.run(body), v, self.run(lo), self.run(hi))

    def integrate(self, body, v, lo, hi):
        if lo == hi:
            return S.Zero
        out = []
        for term in Add.make_args(expand(body)):
            indep, dep = term.as_independent(v, as_Add=False)
            out.append(indep * self._integrate_factor(dep, v, lo, hi))
        return Add(*out)

    def _integrate_factor(self, dep, v, lo, hi):
        if dep == 1:
            return hi - lo
        if dep.is_polynomial(v) and dep.free_symbols <= {v}:
            anti = sp.integrate(dep, v)
            return expand(anti.subs(v, hi) - anti.subs(v, lo))
        anti = _exact_antiderivative(dep, v)
        if anti is not None:
            return self.run(anti.subs(v, hi)) - self.run(anti.subs(v, lo))
        return Integral(dep, (v, lo, hi))


def _exact_antiderivative(dep, v):
    """Antiderivative of u^(k+1) * (u^(k))^n for a field u (n >= 0), else None."""
    factors = {}
    for f in Mul.make_args(dep):
        b, ex_ = f.as_base_exp()
        m = _field_derivative(b)
        if m is None or m[2] != v or not ex_.is_Integer or ex_ < 1:
            return None
        factors[(m[0], m[1])] = int(ex_)
    if len(factors) == 1:
        ((f, k), n), = factors.items()
        if n == 1 and k >= 1:
            return fd(f, k - 1, v)
        return None
    if len(factors) == 2:
        (a, na), (b, nb) = sorted(factors.items(), key=lambda kv: kv[0][1])
        if a[0] == b[0] and b[1] == a[1] + 1 and nb == 1:
            return fd(a[0], a[1], v) ** (na + 1) / (na + 1)
    return None


def _is_ell3(a):
    m = _field_derivative(a)
    if m is not None:
        return m[0] is ell and m[1] == 3
    if isinstance(a, Subs):
        m = _field_derivative(a.expr)
        return m is not None and m[0] is ell and m[1] == 3
    return False


def _ell3_value(a):
    # eq. (ellc relation), the first integral of ell'''' + a(s) ell'' = source for a'' = 0:
    # (ell''' + a ell' - a' ell)' = ell'''' + a ell'' (tip force: ell_c''' + Fc ell_c' =
    # (x^2 - 1)/2 + Fc ell_c'(1)), integrated from the tip
    if isinstance(a, Subs):
        x = a.point[0]
    else:
        x = _field_derivative(a)[2]
    prob = _tables(_ACTIVE[-1])[2]
    if any(prob.ode[k] for k in (0, 1, 3)) or _problem.degree_in_s(prob.ode[2]) > 1:
        raise ValueError(f"{prob.name}: no first integral of the form ell''' + a ell' - a' ell")
    A = _coef(prob.ode[2])
    Ap = sp.diff(A, s)
    src = Add(*[sp.Rational(c.numerator, c.denominator) * (x ** (i + 1) - 1) / (i + 1)
                for i, c in enumerate(prob.source) if c])
    tip = fd(ell, 3, 1) + A.subs(s, 1) * fd(ell, 1, 1) - Ap.subs(s, 1) * fd(ell, 0, 1)
    tip = tip.xreplace({fd(ell, 3, 1): _fd_reduced(ell, 3, 1), fd(ell, 0, 1): _fd_reduced(ell, 0, 1)})
    return src + tip - A.subs(s, x) * _fd_reduced(ell, 1, x) + Ap.subs(s, x) * _fd_reduced(ell, 0, x)


def _canon_bound(e, depth=0, outer=()):
    """Rename integration variables: each integral variable becomes the first of p, q, p3, ...
    not used by an enclosing integral nor free in the whole expression, so equal integrals
    compare equal.  Multi-limit integrals (sympy merges Integral(Integral(f, l1), l2)) are
    named outermost first."""
    if not e.has(Integral):
        return e
    e = _uniquify(e)
    names = {}
    _assign(e, set(outer) | e.free_symbols, names)
    return e.xreplace(names)


def _uniquify(e):
    # bottom-up: every bound variable becomes a fresh Dummy, so later renaming is a plain xreplace
    if e.is_Atom or not e.has(Integral):
        return e
    args = [_uniquify(a) for a in e.args]
    if not isinstance(e, Integral):
        return e.func(*args)
    body = args[0]
    lims = [list(lim) for lim in args[1:]]
    for j, lim in enumerate(lims):          # innermost first
        v = lim[0]
        d = sp.Dummy(v.name, real=True)
        body = body.xreplace({v: d})
        for i in range(j):
            lims[i][1] = lims[i][1].xreplace({v: d})
            lims[i][2] = lims[i][2].xreplace({v: d})
        lim[0] = d
    return Integral(body, *[tuple(lim) for lim in lims])


def _assign(e, used, names):
    if e.is_Atom or not e.has(Integral):
        return
    if isinstance(e, Integral):
        used = set(used)
        for lim in reversed(e.limits):      # outermost first
            target = next(n for n in _BOUND_NAMES if n not in used)
            used.add(target)
            names[lim[0]] = target
        _assign(e.function, used, names)
        return
    for a in e.args:
        _assign(a, used, names)


def integrate(body, v, lo, hi):
    """int_lo^hi body dv in the normal form of ``reduce`` (see there).

    >>> integrate(Derivative(ell(p), (p, 2)), p, s, 1)
    -Derivative(ell(s), s) + Subs(Derivative(ell(s), s), s, 1)
    """
    r = _Reducer(False)
    out = r.integrate(r.run(sp.sympify(body)), v, r.run(sp.sympify(lo)), r.run(sp.sympify(hi)))
    return _canon_bound(out)


def vanishes(expr, var=s, depth=4, ell_first_integral=True):
    """True if ``expr`` (a function of ``var`` on [0, 1]) is identically zero.

    First ``expand(reduce(expr)) == 0``; failing that, ``expr`` vanishes iff its derivative
    vanishes and its value at one end (s = 1 or s = 0) does (applied recursively, ``depth``
    times).  This proves identities that need the first integrals of the ODEs (eq. ellc
    relation) or rearrangements of nested integrals.  False means "not shown", not "nonzero".

    >>> vanishes(fd(ell, 3, s) + Fc*fd(ell, 1, s) - (s**2 - 1)/2 - Fc*fd(ell, 1, 1))
    True
    """
    e = expand(reduce(expr, ell_first_integral))
    if e == 0:
        return True
    if depth <= 0 or not e.has(var):
        return False
    de = sp.diff(e, var)
    if not vanishes(de, var, depth - 1, ell_first_integral):
        return False
    return any(expand(reduce(e.subs(var, pt), ell_first_integral)) == 0 for pt in (1, 0))


def is_zero_vector(v):
    """True if every component reduces to 0 (``vanishes``)."""
    return all(vanishes(x) for x in v)
