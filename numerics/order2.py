"""The next order's coefficients (the O(eps^5/2) condition) at a working precision: fields, order-1 symbols, the sixteen new coefficients, checks and tip.

An order-2 integrands document (``derivation.next_order.integrands_document``) names, beside
the order-1 fields, the O(eps^3/2) fields u3_k (boundary-value problems,
:mod:`numerics.bvp_fields`) and the order-1 coefficients as symbols ("alpha" ... "xi_perp", the
value of that coefficient's tree in the same document).  The evaluation is staged: the order-1
coefficients on the order-1 fields, then every u3 field solved exactly (its source evaluated
with those symbols), then every coefficient, check and tip value, all by exact exponential
quadrature (:class:`numerics.trees.Evaluator`).
"""
from __future__ import annotations

from fractions import Fraction

from mpmath import mp

from . import bvp_fields as B
from . import coefficients as C
from . import trees as T

__all__ = ["ORDER1", "is_order2", "values", "compute", "quad_values"]

#: the order-1 coefficients a document's symbols may name
ORDER1 = ("alpha", "beta", "gamma", "xi_par", "xi_perp")


def is_order2(doc):
    return int(doc.get("order", 1)) >= 2


def _number(ev, tree):
    v = ev.value(tree)
    return v.constant_value() if hasattr(v, "constant_value") else v


class Build:
    """Everything evaluated at one working precision: ``basis``, ``fields`` (order 1 and u3),
    ``symbols``, ``solutions`` {u3 name: FieldSolution}, and an Evaluator ``ev`` on all of them."""

    def __init__(self, doc, dps, drag=Fraction(1, 2)):
        self.dps = dps
        with mp.workdps(dps):
            Fc, omega, vp, ad, el = C._threshold_and_modes({"varphi", "adjoint", "ell"})
            base, fields1 = C._exp_fields(vp, ad, el)
            basis, qkeys = B.extended_basis(base, Fc, omega)
            fields = {k: B.rekey(f, basis) for k, f in fields1.items()}
            kap = basis.values[4]
            if abs(kap ** 2 + Fc) > mp.mpf(10) ** (-dps // 2) * Fc:
                raise ArithmeticError("i kappa of ell_c is not i sqrt(Fc)")
            u = basis.unit
            root_keys = {0: [u(4), u(4, -1)], 1: [u(0), u(0, -1), u(1), u(1, -1)], **qkeys}
            resonant = {0: {basis.zero: 2, u(4): 1, u(4, -1): 1},
                        1: {k: 1 for k in root_keys[1]}, 2: {}, 3: {}}
            syms = C._symbols(Fc, omega, drag)
            ev1 = T.Evaluator(syms, fields, basis)
            self.order1 = {"Fc": Fc, "omega": omega}
            for n in ("Lambda",) + ORDER1:
                if n in doc["coefficients"]:
                    self.order1[n] = _number(ev1, doc["coefficients"][n])
            syms = dict(syms)
            for n in ORDER1:
                if n in self.order1:
                    syms[n] = self.order1[n]
            self.symbols = syms
            evs = T.Evaluator(syms, fields, basis)
            self.solutions = {}
            for name, fd in doc["fields"].items():
                n = int(fd["harmonic"])
                ode = {int(k): _number(evs, t) for k, t in fd["ode"]}
                if set(ode) - {0, 2, 4} or abs(ode.get(0, 0) - mp.mpc(0, n * omega)) > mp.eps * 100 * omega * (n + 1) \
                        or ode[2] != Fc or ode[4] != 1:
                    raise T.TreeError(f"{name}: the ODE is not d^4 + Fc d^2 + i n omega (n = {n})")
                src = evs.value(fd["source"])
                if not isinstance(src, B.ExpPoly):
                    src = B.ExpPoly.constant(basis, src)
                conds = [(int(k), int(pt), _number(evs, v)) for k, pt, v in fd["conditions"]]
                sol = B.solve_field(src, ode, conds, n, root_keys[n], resonant[n])
                self.solutions[name] = sol
                fields[name] = sol.f
            self.fields = fields
            self.basis = basis
            self.ev = T.Evaluator(syms, fields, basis)

    def value(self, tree):
        with mp.workdps(self.dps):
            return _number(self.ev, tree)


def values(doc, dps, names=None, drag=Fraction(1, 2)):
    """{"values": {Fc, omega, Lambda, order-1 and new coefficients}, "checks": {label: value},
    "tip": [value per entry], "residuals": {field: (residual, scale, dropped condition)}} at
    ``dps`` working digits."""
    b = Build(doc, dps, drag)
    names = list(doc["coefficients"]) if names is None else names
    out = {"Fc": b.order1["Fc"], "omega": b.order1["omega"]}
    for n in names:
        out[n] = b.order1[n] if n in b.order1 else b.value(doc["coefficients"][n])
    checks = {k: b.value(t) for k, t in doc.get("checks", {}).items()}
    tip = [b.value(e["value"]) for e in doc.get("tip", [])]
    res = {k: (s.residual, s.scale, s.dropped) for k, s in b.solutions.items()
           if s.residual is not None}
    return {"values": out, "checks": checks, "tip": tip, "residuals": res}


def compute(doc, digits=15, drag=Fraction(1, 2), guard=None, max_attempts=3, progress=None):
    """Every value of an order-2 document with ``digits`` digits verified by two working
    precisions (digits + g, digits + 2 g; g doubled while short): {"values": {name: entry},
    "checks": {label: {"value", "bound"}}, "tip": [...], "residuals": {...},
    "working_precisions", "attempts", "raw"}.  A check's "bound" is what its two precisions
    allow: |value| at the higher one must stay below the lower one's disagreement scale."""
    tell = progress or (lambda text: None)
    g = guard or max(10, digits // 50)
    attempts = []
    for _ in range(max_attempts):
        pair = (digits + g, digits + 2 * g)
        tell(f"dps {pair[0]}")
        lo = values(doc, pair[0], drag=drag)
        tell(f"dps {pair[1]}")
        hi = values(doc, pair[1], drag=drag)
        with mp.workdps(pair[1]):
            got = {k: C.agreeing_digits(lo["values"][k], hi["values"][k], digits)
                   for k in hi["values"]}
            tip = [C.agreeing_digits(a, b, digits) for a, b in zip(lo["tip"], hi["tip"])]
        attempts.append({"working_precisions": list(pair), "digits": got})
        if min(got.values()) >= digits:
            break
        g *= 2
    with mp.workdps(pair[1]):
        vals = {k: C.value_entry(v, got[k], real=k in ("Fc", "omega"))
                for k, v in hi["values"].items()}
        scale = max(abs(v) for k, v in hi["values"].items() if k not in ("Fc", "omega"))
        checks = {k: {"abs": mp.nstr(abs(v), 3), "abs_relative_to_largest_coefficient":
                      mp.nstr(abs(v) / scale, 3), "lower_precision_abs": mp.nstr(abs(lo["checks"][k]), 3)}
                  for k, v in hi["checks"].items()}
        tips = []
        for e, v, n in zip(doc.get("tip", []), hi["tip"], tip):
            ent = C.value_entry(v, n)
            tips.append({"harmonic": e["harmonic"], "component": e["component"],
                         "monomial": e["monomial"], **ent})
        res = {k: {"dropped_condition": list(d), "residual": mp.nstr(r, 3),
                   "lower_precision_residual": mp.nstr(lo["residuals"][k][0], 3),
                   "scale": mp.nstr(s, 3)}
               for k, (r, s, d) in hi["residuals"].items()}
    return {"values": vals, "checks": checks, "tip": tips, "residuals": res,
            "working_precisions": list(pair), "attempts": attempts, "raw": hi, "raw_lo": lo}


class _PointExp:
    """ExpPoly fields as point functions (s, k) -> f^(k)(s) for mpmath.quad: the derivatives
    built once, e^(m s) per exponent key and point shared by every field of the basis."""

    def __init__(self, basis, fields):
        self.basis = basis
        self.fields = fields
        self.derivs = {}
        self.exps = {}

    def exp(self, key, s):
        hit = self.exps.get((key, s))
        if hit is None:
            if len(self.exps) > 200000:
                self.exps.clear()
            hit = self.exps[(key, s)] = mp.exp(self.basis.value(key) * s)
        return hit

    def function(self, name):
        def f(s, k):
            d = self.derivs.get((name, k))
            if d is None:
                d = self.fields[name] if k == 0 else function_deriv(name, k)
                self.derivs[(name, k)] = d
            out = []
            for key, p in d.terms.items():
                ps = p[-1]
                for c in reversed(p[:-1]):
                    ps = ps * s + c
                out.append(ps if key == self.basis.zero else ps * self.exp(key, s))
            return mp.fsum(out)

        def function_deriv(name, k):
            prev = self.derivs.get((name, k - 1))
            if prev is None:
                prev = self.fields[name] if k == 1 else function_deriv(name, k - 1)
                self.derivs[(name, k - 1)] = prev
            return prev.diff()
        return f


def quad_values(doc, dps, names=None, drag=Fraction(1, 2), progress=None):
    """{name: value} of the coefficient trees by mpmath.quad (Gauss-Legendre, cumulative
    integrals for variable limits: :class:`numerics.trees.PointwiseEvaluator`), the order-1
    fields pointwise from their modes (ell_c from the printed trigonometric form) and the u3
    fields pointwise from their exact solution: the quadrature route of the same trees."""
    from crosscheck.appendix_integrands import ell_closed_form

    from . import linear as lin
    tell = progress or (lambda text: None)
    b = Build(doc, dps + 5, drag)     # the fields, a few digits beyond the quadrature's
    names = list(doc["coefficients"]) if names is None else names
    with mp.workdps(dps):
        th = lin.threshold()
        fields = {"varphi": C._PointFields(lin.eigenfunction(th.Fc, th.omega)),
                  "adjoint": C._PointFields(lin.adjoint(th.Fc, th.omega)),
                  "ell": ell_closed_form(th.Fc)}
        u3 = _PointExp(b.basis, {k: s.f for k, s in b.solutions.items()})
        for k in b.solutions:
            fields[k] = u3.function(k)
        syms = {k: +v for k, v in b.symbols.items()}
        pe = T.PointwiseEvaluator(syms, fields)
        out = {}
        for i, n in enumerate(names, 1):
            tell(f"dps {dps}: {n} ({i}/{len(names)}, mpmath.quad)")
            out[n] = pe.value(doc["coefficients"][n])
    return out
