"""Coefficient values from power-series fields: the integrand trees over Taylor polynomials or by mpmath.quad.

For an actuation whose linear problems have variable coefficients (the distributed follower
load, ``problem.linear_problems("distributed-follower-load")``) the fields varphi, adjoint and
ell are the series solutions of :mod:`numerics.series` at the threshold it finds.  Two routes:

* "closed": the fields as :class:`numerics.taylor.Taylor` polynomials, so the tree evaluator
  (:class:`numerics.tree_closed.Evaluator`, unchanged: the basis names the function type)
  multiplies and integrates them exactly; the only error is each product's truncation, below
  the working precision;
* "quad": the same fields as point functions (Horner's rule on each derivative's polynomial)
  and every integral by ``mpmath.quad`` (:class:`numerics.tree_quad.PointwiseEvaluator`).

Both run at the caller's precision plus :data:`numerics.series.GUARD` digits (sums of large
Taylor terms cancel: a product of fields growing like e^(kappa s) has coefficients up to
e^(n kappa) times its size) and return values rounded to the caller's precision.
"""
from __future__ import annotations

from fractions import Fraction

from mpmath import mp

import problem as P
from problem import problems

from . import series as S
from . import trees as T
from .taylor import Taylor, TaylorBasis

__all__ = ["is_series_problem", "linear_set", "solutions", "taylor_fields", "point_fields",
           "values"]


def linear_set(doc_or_problem):
    """The {"varphi", "adjoint", "ell"} LinearProblems of an integrands document's problem (its
    "scenario" key) or of a registered Problem."""
    if isinstance(doc_or_problem, dict):
        from .coefficients import problem_of
        doc_or_problem = problem_of(doc_or_problem)
    elif isinstance(doc_or_problem, str):
        doc_or_problem = problems.get(doc_or_problem)
    return P.linear_problems(doc_or_problem)


def is_series_problem(doc_or_problem):
    """Whether the problem's linear problems have a coefficient depending on s (so its solutions
    are not exponential polynomials and need this module).

    >>> is_series_problem({"scenario": "distributed-load"}), is_series_problem({})
    (True, False)
    """
    return any(not P.is_constant(c) for lp in linear_set(doc_or_problem).values() for c in lp.ode)


def solutions(linear, need, dps):
    """(Fc, omega, {field: numerics.series.Solution}) at ``dps`` digits (plus guard inside):
    the threshold of linear["varphi"], and each base field in ``need`` there."""
    with mp.workdps(dps):
        th = S.threshold(linear["varphi"])
        Fc, omega = th.Fc, th.omega
        sols = {}
        if need & {"varphi", "adjoint"}:
            sols["varphi"] = S.mode(linear["varphi"], Fc, omega)
        if "adjoint" in need:
            sols["adjoint"] = S.adjoint(linear["adjoint"], Fc, omega)
        if "ell" in need:
            sols["ell"] = S.deflection(linear["ell"], Fc)
        return Fc, omega, sols


def taylor_fields(sols):
    """(basis, {field: Taylor}) at the current precision."""
    basis = TaylorBasis()
    return basis, {name: Taylor.from_function(basis, [+c for c in sol.coefs])
                   for name, sol in sols.items()}


class _PointField:
    """(s, k) -> f^(k)(s) of a truncated series (each derivative's coefficients cached)."""

    def __init__(self, coefs):
        self.coefs = list(coefs)
        self.derivs = {0: self.coefs}
        self.cache = {}      # the quadrature nodes recur in every integral over [0, 1]

    def __call__(self, s, k=0):
        hit = self.cache.get((s, k))
        if hit is not None:
            return hit
        for j in range(len(self.derivs), k + 1):
            self.derivs[j] = [n * a for n, a in enumerate(self.derivs[j - 1])][1:]
        out = mp.mpf(0)
        for a in reversed(self.derivs[k]):
            out = out * s + a
        if len(self.cache) > 50000:
            self.cache.clear()
        self.cache[(s, k)] = out
        return out


def point_fields(sols):
    """{field: (s, k) -> k-th derivative at s} of the solutions (the pointwise route)."""
    return {name: _PointField(sol.coefs) for name, sol in sols.items()}


def _loss(sol):
    """log10(sum |c_n| / max |f|): the digits a sum of the power terms of f on [0, 1] cancels
    (max |f| over the ends and the middle)."""
    size = mp.fsum(abs(c) for c in sol.coefs)
    top = max(abs(sol.derivative(0, x)) for x in (0, mp.mpf(0.5), 1))
    return max(0.0, float(mp.log10(size / top))) if top else 0.0


def _factors(node, memo):
    """The largest number of field factors (a power counted by its exponent, an inner integral
    as one) multiplied in one product of the tree."""
    if not isinstance(node, list):
        return 0
    key = id(node)
    if key in memo:
        return memo[key]
    op = node[0]
    if op == "f":
        out = 1
    elif op == "pow":
        out = _factors(node[1], memo) * abs(node[2])
    elif op == "mul":
        out = sum(_factors(a, memo) for a in node[1:])
    elif op == "int":
        out = max(1, _factors(node[1], memo))
    else:
        out = max((_factors(a, memo) for a in node[1:]), default=0)
    memo[key] = out
    return out


def cancellation_digits(sols, trees):
    """Guard digits for the Taylor-polynomial route: the power basis on [0, 1] cancels about
    log10(sum |c_n| / max |f|) digits a factor, so a product of k fields loses about k times the
    worst field's (a bound by the triangle inequality on the product's coefficients)."""
    if not sols:
        return 0
    worst = max(_loss(s) for s in sols.values())
    memo = {}
    k = max((_factors(t, memo) for t in trees), default=0)
    return int(k * worst) + 1


def _symbols(Fc, omega, drag):
    return {"Fc": Fc, "omega": omega, "c": mp.mpf(drag.numerator) / drag.denominator}


def values(doc, names, dps, drag=Fraction(1, 2), route="closed", work=None, progress=None,
           linear=None, method="gauss-legendre"):
    """{Fc, omega, *names} at ``dps`` digits from the series fields (module docstring);
    ``linear`` overrides the document's linear problems (the tip-force ones reproduce the
    exponential-polynomial route: the second method's test).

    >>> from crosscheck.appendix_integrands import DOCUMENT
    >>> v = values(DOCUMENT, ["gamma"], 20, linear=P.linear_problems("tip-follower-force"))
    >>> mp.nstr(v["gamma"], 12)
    '(7.34480256114 + 5.34285028514j)'
    """
    from .coefficients import _base, needed_fields
    tell = progress or (lambda text: None)
    linear = linear_set(doc) if linear is None else linear
    need = _base(needed_fields(doc, names))
    tell(f"dps {dps}: threshold and series solutions")
    guard = S.GUARD
    if names and route == "closed":
        with mp.workdps(20):
            _, _, rough = solutions(linear, need, 20)
        guard += cancellation_digits(rough, [doc["coefficients"][n] for n in names])
    with mp.workdps(dps + guard):
        Fc, omega, sols = solutions(linear, need, dps + guard)
        out = {"Fc": Fc, "omega": omega}
        if names:
            if route == "closed":
                basis, fields = taylor_fields(sols)
                ev = T.Evaluator(_symbols(Fc, omega, drag), fields, basis)
            else:
                ev = T.PointwiseEvaluator(_symbols(Fc, omega, drag), point_fields(sols), method)
            for i, n in enumerate(names, 1):
                tell(f"dps {dps}: {n} ({i}/{len(names)}, series, {route})")
                out[n] = ev.value(doc["coefficients"][n])
            if work is not None and route == "closed":
                work["nodes"] = dict(ev.work)
            if work is not None and route != "closed":
                work["calls"] = ev.calls
        if work is not None:
            work["fields"] = sorted(need)
            work["series_degrees"] = {k: s.degree for k, s in sols.items()}
    with mp.workdps(dps):
        return {k: +v for k, v in out.items()}
