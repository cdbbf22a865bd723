"""Coefficients of the amplitude equation (eq. amplitude shear) with verified digits.

Fc and omega (eq. linear homogeneous threshold), Lambda = -int_0^1 conj(phi)' varphi ds, and
alpha, beta, gamma (eq. alpha beta gamma quad), xi_par, xi_perp (eq. xi quad), from integrand
trees (``generated/integrands.json`` written by the derivation, or the hand-typed cross-check
:mod:`crosscheck.appendix_integrands`).

Closed form (the default route): varphi, phi and ell_c are exponential polynomials over the
exponent basis (k1, k2, conj k1, conj k2, i kappa), so every tree evaluates exactly
(:class:`numerics.trees.Evaluator`).  Independent route: the same trees evaluated pointwise with
``mpmath.quad`` (:class:`numerics.trees.PointwiseEvaluator`) and ell_c from the printed
trigonometric form, eq. (ell solution app).

Verified digits: everything is computed at two working precisions (digits + g, digits + 2g) and
only the significant digits on which both agree are reported (never more than requested); if
fewer than requested agree, g is doubled and the pair recomputed.

Only what a request needs is computed: the trees of the requested coefficients are walked for the
fields they use, so e.g. gamma alone never builds ell_c, and a shear-free request has no xi.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from fractions import Fraction

from mpmath import mp

from . import trees as T
from .expoly import Basis, ExpPoly

__all__ = ["NAMES", "SHEAR_FREE", "Result", "compute", "resolve_request", "closed_form_values", "quad_values",
           "agreeing_digits", "format_real", "parse_drag", "needed_fields"]

#: coefficients of eq. (amplitude shear), in print order
NAMES = ("alpha", "beta", "gamma", "xi_par", "xi_perp")
SHEAR_FREE = ("alpha", "beta", "gamma")
MAX_DIGITS = 10000


def parse_drag(text):
    """The drag anisotropy c of (I - c t t) as an exact Fraction from '1/2', '0.3', ...

    >>> parse_drag("0.3"), parse_drag("1/2")
    (Fraction(3, 10), Fraction(1, 2))
    """
    try:
        c = Fraction(str(text).strip())
    except (ValueError, ZeroDivisionError):
        raise ValueError(f"drag c must be a number like 0.3 or 1/2, got {text!r}") from None
    if not 0 <= c < 1:
        raise ValueError(f"drag c must satisfy 0 <= c < 1 (drag tensor I - c t t), got {text!r}")
    return c


def resolve_request(doc, names, drag, shear_free=False):
    """The coefficient names a request computes, or ValueError saying why it cannot be served.

    names None: everything the document has (shear_free: Lambda, alpha, beta, gamma); Fc and
    omega are always computed and need no tree, so they are dropped from ``names``.
    """
    available = list(doc["coefficients"])
    if doc.get("drag", "1/2") != "c" and parse_drag(doc.get("drag", "1/2")) != drag:
        raise ValueError(f"the integrands were derived for drag c = {doc['drag']}, not c = {drag}")
    if names is None:
        names = [n for n in ("Lambda",) + (SHEAR_FREE if shear_free else NAMES) if n in available]
    names = [n for n in dict.fromkeys(names) if n not in ("Fc", "omega")]
    for n in names:
        if shear_free and n in ("xi_par", "xi_perp"):
            raise ValueError(f"{n} is a shear coefficient, excluded by a shear-free request")
        if n not in available:
            raise ValueError(f"no integrand for {n!r} (available: {', '.join(available)})")
    return names


def needed_fields(doc, names):
    """{field: max derivative order} the trees of ``names`` use (the work a request implies)."""
    table = {}
    nodes = [T.intern(doc["coefficients"][n], table) for n in names]
    return T.fields_used(nodes)


# ----------------------------------------------------------------------------------------------
# fields at one working precision
# ----------------------------------------------------------------------------------------------
def _linear():
    from . import linear
    return linear


def _threshold_and_modes(base_fields):
    """(Fc, omega, varphi Modes or None, adjoint Modes or None, ell EllModes or None)."""
    lin = _linear()
    th = lin.threshold()
    vp = lin.eigenfunction(th.Fc, th.omega) if {"varphi", "adjoint"} & base_fields else None
    ad = lin.adjoint(th.Fc, th.omega) if "adjoint" in base_fields else None
    el = None
    if "ell" in base_fields:
        from . import deflection
        el = deflection.ell_modes(th.Fc)
    return th.Fc, th.omega, vp, ad, el


def _base(fields_needed):
    return {f[:-5] if f.endswith("_conj") else f for f in fields_needed}


def _exp_fields(vp, ad, el):
    """ExpPoly fields on the basis (k1, k2, conj k1, conj k2, i kappa) with exact keys.

    Without varphi/adjoint (a tree using only ell_c, or no field at all) the basis is just
    (i kappa) (or empty-valued (1) when nothing is needed), so constants still evaluate.
    """
    out = {}
    kap = mp.im(el.roots[0]) if el is not None else mp.mpf(1)
    tol = mp.mpf(10) ** (-mp.dps // 2) * (1 + kap)
    if vp is None:
        basis = Basis([mp.mpc(0, kap)], [(0, -1)], ["ikappa"])
        ik = 0
    else:
        k1, k2 = vp.roots[0], vp.roots[2]
        tol = tol * (abs(k1) + abs(k2))
        if abs(vp.roots[1] + k1) > tol or abs(vp.roots[3] + k2) > tol:
            raise RuntimeError("varphi roots are not ordered [k1, -k1, k2, -k2]")
        basis = Basis([k1, k2, mp.conj(k1), mp.conj(k2), mp.mpc(0, kap)],
                      [(2, 1), (3, 1), (0, 1), (1, 1), (4, -1)],
                      ["k1", "k2", "ck1", "ck2", "ikappa"])
        ik = 4
        u = basis.unit
        out["varphi"] = ExpPoly.from_modes(basis, [u(0), u(0, -1), u(1), u(1, -1)], vp.coefs)
        out["varphi_conj"] = out["varphi"].conj()
        if ad is not None:
            for r, kr in zip(ad.roots, (mp.conj(k1), -mp.conj(k1), mp.conj(k2), -mp.conj(k2))):
                if abs(r - kr) > tol:
                    raise RuntimeError("adjoint roots are not [conj k1, -conj k1, conj k2, -conj k2]")
            out["adjoint"] = ExpPoly.from_modes(basis, [u(2), u(2, -1), u(3), u(3, -1)], ad.coefs)
            out["adjoint_conj"] = out["adjoint"].conj()
    if el is not None:
        if abs(el.roots[0] - mp.mpc(0, kap)) > tol or abs(el.roots[1] + mp.mpc(0, kap)) > tol:
            raise RuntimeError("ell roots are not (i kappa, -i kappa)")
        out["ell"] = (ExpPoly(basis, {basis.zero: list(el.poly)})
                      + ExpPoly.from_modes(basis, [basis.unit(ik), basis.unit(ik, -1)], el.coefs))
    return basis, out


def _symbols(Fc, omega, drag):
    return {"Fc": Fc, "omega": omega, "c": mp.mpf(drag.numerator) / drag.denominator}


def closed_form_values(doc, names, dps, drag=Fraction(1, 2), work=None):
    """{Fc, omega, *names}: values at ``dps`` working digits by exact exponential quadrature.

    ``work`` (a dict, optional) receives what was built: fields, node counts, modes.
    """
    with mp.workdps(dps):
        need = _base(needed_fields(doc, names))
        Fc, omega, vp, ad, el = _threshold_and_modes(need)
        out = {"Fc": Fc, "omega": omega}
        if names:
            basis, fields = _exp_fields(vp, ad, el)
            ev = T.Evaluator(_symbols(Fc, omega, drag), fields, basis)
            for n in names:
                out[n] = ev.value(doc["coefficients"][n])
            if work is not None:
                work["nodes"] = dict(ev.work)
        if work is not None:
            work["fields"] = sorted(need)
            work["modes"] = {"varphi": vp, "adjoint": ad, "ell": el}
        return out


class _PointFields:
    """Pointwise fields for the quad route: exponential sums with e^(r s) cached per point."""

    def __init__(self, modes):
        self.roots, self.coefs = list(modes.roots), list(modes.coefs)
        self.cache = {}
        self.pows = {}

    def __call__(self, s, k):
        e = self.cache.get(s)
        if e is None:
            if len(self.cache) > 4096:
                self.cache.clear()
            e = [mp.exp(r * s) for r in self.roots]
            self.cache[s] = e
        w = self.pows.get(k)
        if w is None:
            w = [c * r ** k for r, c in zip(self.roots, self.coefs)]
            self.pows[k] = w
        return mp.fsum(a * b for a, b in zip(w, e))


def quad_values(doc, names, dps, drag=Fraction(1, 2), method="gauss-legendre", work=None):
    """Same as :func:`closed_form_values` by mpmath.quad (the independent cross-check route).

    ell_c is taken from the printed trigonometric form (crosscheck.appendix_integrands.ell_closed_form).
    """
    from crosscheck.appendix_integrands import ell_closed_form
    with mp.workdps(dps):
        need = _base(needed_fields(doc, names))
        lin = _linear()
        th = lin.threshold()
        fields = {}
        if need & {"varphi", "adjoint"}:
            fields["varphi"] = _PointFields(lin.eigenfunction(th.Fc, th.omega))
        if "adjoint" in need:
            fields["adjoint"] = _PointFields(lin.adjoint(th.Fc, th.omega))
        if "ell" in need:
            fields["ell"] = ell_closed_form(th.Fc)
        pe = T.PointwiseEvaluator(_symbols(th.Fc, th.omega, drag), fields, method)
        out = {"Fc": th.Fc, "omega": th.omega}
        for n in names:
            out[n] = pe.value(doc["coefficients"][n])
        if work is not None:
            work["calls"] = pe.calls
        return out


# ----------------------------------------------------------------------------------------------
# verified digits
# ----------------------------------------------------------------------------------------------
def format_real(x, n):
    """x to n significant digits, fixed notation, trailing zeros kept (they are verified)."""
    return mp.nstr(mp.mpf(x), n, strip_zeros=False, min_fixed=-mp.inf, max_fixed=mp.inf)


def _agree_real(a, b, cap):
    a, b = mp.mpf(a), mp.mpf(b)
    if a == b:
        return cap
    if b == 0:
        return 0
    err = abs(a - b)
    n = min(cap, int(mp.floor(mp.log10(abs(b) / err))))
    with mp.workdps(cap + 20):
        while n > 0 and format_real(a, n) != format_real(b, n):
            n -= 1
    return max(n, 0)


def agreeing_digits(a, b, cap):
    """Significant digits on which a and b agree (real and imaginary parts each), <= cap.

    Both parts are rounded to n significant digits and compared as strings; n is the largest
    such that the roundings coincide (so only digits both computations support are printed).

    >>> with mp.workdps(30):
    ...     agreeing_digits(mp.mpc('1.2345678', '-2.5'), mp.mpc('1.2345679', '-2.5'), 20)
    7
    """
    parts = [(mp.re(a), mp.re(b))]
    if mp.im(a) != 0 or mp.im(b) != 0:
        parts.append((mp.im(a), mp.im(b)))
    return min(_agree_real(x, y, cap) for x, y in parts)


@dataclass
class Result:
    """Values with verified digits plus what the computation did (for JSON and the tests)."""
    values: dict                     # name -> {"re": str, "im": str?, "digits": int}
    raw: dict                        # name -> mpc/mpf at the higher working precision
    working_precisions: list
    digits_requested: int
    names: list
    fields: list                     # base fields built (varphi, adjoint, ell)
    modes: dict                      # double-precision modes for downstream stages
    seconds: float
    attempts: list = field(default_factory=list)
    work: dict = field(default_factory=dict)


def _modes_json(modes):
    def c2(z):
        return [float(mp.re(z)), float(mp.im(z))]
    out = {}
    vp = modes.get("varphi")
    if vp is not None:
        out["varphi"] = {"form": "sum_j coefs[j] exp(roots[j] s)",
                         "roots": [c2(r) for r in vp.roots], "coefs": [c2(c) for c in vp.coefs]}
    el = modes.get("ell")
    if el is not None:
        out["ell"] = {"form": "sum_k poly[k] s^k + sum_j coefs[j] exp(roots[j] s)",
                      "poly": [float(p) for p in el.poly],
                      "roots": [c2(r) for r in el.roots], "coefs": [c2(c) for c in el.coefs]}
    return out


def compute(names=None, digits=15, drag="1/2", doc=None, shear_free=False, route="closed",
            guard=None, max_attempts=4):
    """Fc, omega and the requested coefficients with ``digits`` verified significant digits.

    names: subset of the document's coefficient names (default: all; shear_free: alpha, beta,
    gamma).  doc: an integrands document (default: generated/integrands.json, the derivation's
    output; crosscheck.appendix_integrands.DOCUMENT holds the hand-typed cross-check).  route:
    "closed" (exact exponential quadrature) or "quad" (mpmath.quad).  Returns a :class:`Result`.

    >>> r = compute(["gamma"], digits=12)
    >>> r.fields, r.values["gamma"]["digits"]
    (['adjoint', 'varphi'], 12)
    """
    t0 = time.perf_counter()
    digits = int(digits)
    if not 1 <= digits <= MAX_DIGITS:
        raise ValueError(f"digits must be between 1 and {MAX_DIGITS}, got {digits}")
    c = parse_drag(drag) if not isinstance(drag, Fraction) else drag
    if doc is None:     # the pipeline's own derived integrands (reference.py is the cross-check)
        from artifacts import GENERATED
        doc = T.load(GENERATED / "integrands.json")
    T.validate_document(doc)
    names = resolve_request(doc, names, c, shear_free)
    evaluate = {"closed": closed_form_values, "quad": quad_values}[route]
    g = guard or max(10, digits // 50)
    attempts = []
    for _ in range(max_attempts):
        pair = (digits + g, digits + 2 * g)
        work_lo, work_hi = {}, {}
        lo = evaluate(doc, names, pair[0], c, work=work_lo)
        hi = evaluate(doc, names, pair[1], c, work=work_hi)
        with mp.workdps(pair[1]):
            got = {k: agreeing_digits(lo[k], hi[k], digits) for k in hi}
        attempts.append({"working_precisions": list(pair), "digits": got})
        if min(got.values()) >= digits:
            break
        g *= 2
    values = {}
    with mp.workdps(pair[1]):
        for k, v in hi.items():
            n = got[k]
            entry = {"re": format_real(mp.re(v), n) if n else None, "digits": n}
            if k not in ("Fc", "omega"):
                entry["im"] = format_real(mp.im(v), n) if n else None
            values[k] = entry
    modes = work_hi.get("modes", {})
    return Result(values=values, raw=hi, working_precisions=list(pair), digits_requested=digits,
                  names=names, fields=work_hi.get("fields", []), modes=_modes_json(modes),
                  seconds=time.perf_counter() - t0, attempts=attempts,
                  work={k: v for k, v in work_hi.items() if k != "modes"})
