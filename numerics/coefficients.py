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

import math
import time
from dataclasses import dataclass, field
from fractions import Fraction

from mpmath import mp

from problem import problems

from . import trees as T
from .expoly import Basis, ExpPoly

__all__ = ["NAMES", "SHEAR_FREE", "Result", "compute", "resolve_request", "problem_of",
           "closed_form_values", "quad_values", "agreeing_digits", "format_real", "parse_drag",
           "needed_fields", "DIGITS_MEANING",
           "decimal_exponent", "round_normwise", "format_normwise", "printed_quantum",
           "enclosure_digits", "box_within_quantum", "parse_decimal", "to_fraction",
           "value_entry", "short_of", "route_digits"]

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


def problem_of(doc):
    """The registered problem an integrands document was derived for: the one its ``"scenario"``
    key names, else the paper's (whose documents, and the g = 0 run's, carry no such key).

    >>> problem_of({"scenario": "oscillatory-shear"}).complex_parameters
    ('alpha', 'beta', 'gamma', 'kappa')
    """
    return problems.get(doc.get("scenario", problems.DEFAULT.name))


def resolve_request(doc, names, drag, shear_free=False, problem=None):
    """The coefficient names a request computes, or ValueError saying why it cannot be served.

    names None: Lambda and every complex coefficient of ``problem``'s amplitude equation
    (``Problem.complex_parameters``; default: :func:`problem_of` the document) that the document
    has a tree for (shear_free: Lambda, alpha, beta, gamma); Fc and omega are always computed
    and need no tree, so they are dropped from ``names``.
    """
    available = list(doc["coefficients"])
    if doc.get("drag", "1/2") != "c" and parse_drag(doc.get("drag", "1/2")) != drag:
        raise ValueError(f"the integrands were derived for drag c = {doc['drag']}, not c = {drag}")
    if names is None:
        problem = problem_of(doc) if problem is None else problem
        wanted = SHEAR_FREE if shear_free else problem.complex_parameters
        names = [n for n in ("Lambda",) + tuple(wanted) if n in available]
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


def closed_form_values(doc, names, dps, drag=Fraction(1, 2), work=None, progress=None,
                       problem=None):
    """{Fc, omega, *names}: values at ``dps`` working digits by exact exponential quadrature.

    ``work`` (a dict, optional) receives what was built: fields, node counts, modes;
    ``progress`` (optional callable) is told each step before it starts.  A problem whose
    linear problems have a coefficient in s (the distributed load) has no exponential forms:
    its fields are power series (:mod:`numerics.series_values`).  ``problem`` (default: the
    document's, :func:`problem_of`) says whose linear problems the fields solve.
    """
    from . import series_values
    if series_values.is_series_problem(doc if problem is None else problem):
        return series_values.values(doc, names, dps, drag, "closed", work, progress,
                                    linear=series_values.linear_set(problem or doc))
    tell = progress or (lambda text: None)
    with mp.workdps(dps):
        need = _base(needed_fields(doc, names))
        tell(f"dps {dps}: threshold and modes")
        Fc, omega, vp, ad, el = _threshold_and_modes(need)
        out = {"Fc": Fc, "omega": omega}
        if names:
            basis, fields = _exp_fields(vp, ad, el)
            ev = T.Evaluator(_symbols(Fc, omega, drag), fields, basis)
            for i, n in enumerate(names, 1):
                tell(f"dps {dps}: {n} ({i}/{len(names)})")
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


def quad_values(doc, names, dps, drag=Fraction(1, 2), method="gauss-legendre", work=None,
                progress=None, problem=None):
    """Same as :func:`closed_form_values` by mpmath.quad (the independent cross-check route).

    ell_c is taken from the printed trigonometric form (crosscheck.appendix_integrands.ell_closed_form);
    a problem with power-series fields has them as point functions.
    """
    from . import series_values
    if series_values.is_series_problem(doc if problem is None else problem):
        return series_values.values(doc, names, dps, drag, "quad", work, progress,
                                    linear=series_values.linear_set(problem or doc), method=method)
    from crosscheck.appendix_integrands import ell_closed_form
    tell = progress or (lambda text: None)
    with mp.workdps(dps):
        need = _base(needed_fields(doc, names))
        tell(f"dps {dps}: threshold and modes")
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
        for i, n in enumerate(names, 1):
            tell(f"dps {dps}: {n} ({i}/{len(names)}, mpmath.quad)")
            out[n] = pe.value(doc["coefficients"][n])
        if work is not None:
            work["calls"] = pe.calls
        return out


# ----------------------------------------------------------------------------------------------
# digits: one meaning for every value (normwise), exact decimal rounding
# ----------------------------------------------------------------------------------------------
#: what each kind of digit count in coefficients.json means (written there as "digits_meaning")
DIGITS_MEANING = {
    "digits": "significant digits written, counted normwise: a value z written to n digits has "
              "both parts (re, im) printed in fixed notation to the same quantum 10^(e-n), e the "
              "decimal exponent of the written |z| (10^(e-1) <= |z| < 10^e), so a part much "
              "smaller than |z| (or vanishing) shows fewer significant digits (or 0.000...0); "
              "every written digit is verified by two working precisions (evidence.two_precisions)",
    "two_precisions": "n such that the value computed at the lower working precision rounds to "
                      "the n-digit parts of the value at the higher one "
                      "(provenance.working_precisions), at most the digits requested",
    "two_routes": "n such that the other route (mpmath.quad against the closed-form quadrature) "
                  "at the lower working precision rounds to the same n-digit parts, at most the "
                  "digits requested (only with --cross-route)",
    "proven": "n such that the ball enclosure of z (python-flint arb/acb, --prove) lies within "
              "half a quantum 10^(e-n) of the n-digit rounding in each part: every digit up to "
              "n is proven correct (only with --prove)",
}


def to_fraction(x):
    """The exact rational value of a finite number (mpf, int, Fraction or decimal string).

    >>> to_fraction(mp.mpf(0.375)), to_fraction("-1.25e-2")
    (Fraction(3, 8), Fraction(-1, 80))
    """
    if isinstance(x, Fraction):
        return x
    if isinstance(x, int):
        return Fraction(x)
    if isinstance(x, str):
        return parse_decimal(x)
    x = mp.mpf(x)
    if not mp.isfinite(x):
        raise ValueError(f"not a finite number: {x}")
    sign, man, exp, _ = x._mpf_
    man = -int(man) if sign else int(man)
    return Fraction(man * 2 ** exp) if exp >= 0 else Fraction(man, 2 ** -exp)


def _int_of(digits):
    # int(str) refuses more than ~4300 digits (CVE-2020-10735 limit); read in chunks instead
    value = 0
    for i in range(0, len(digits), 1000):
        chunk = digits[i:i + 1000]
        value = value * 10 ** len(chunk) + int(chunk)
    return value


def parse_decimal(text):
    """A decimal string ('-0.00125', '1.5e3', '42') as an exact Fraction, at any length.

    >>> parse_decimal("-0.00125"), parse_decimal("1.5e3")
    (Fraction(-1, 800), Fraction(1500, 1))
    """
    s = str(text).strip().lower()
    sign = -1 if s.startswith("-") else 1
    s = s[1:] if s[:1] in ("+", "-") else s
    mant, _, exp = s.partition("e")
    whole, _, frac = mant.partition(".")
    if not (whole + frac).isdigit() or not (whole + frac).isascii() \
            or (exp and not exp.lstrip("+-").isdigit()):
        raise ValueError(f"not a decimal number: {text!r}")
    power = (int(exp) if exp else 0) - len(frac)
    n = sign * _int_of(whole + frac)
    return Fraction(n * 10 ** power) if power >= 0 else Fraction(n, 10 ** -power)


def decimal_exponent(re, im=0):
    """The decimal exponent e of |z|, z = re + i im (exact rationals, z != 0):
    the integer with 10^(e-1) <= |z| < 10^e, so |z| = 0.d1 d2 ... x 10^e with d1 != 0.

    Decided exactly by comparing |z|^2 with powers of 100 (no square root, no rounding).

    >>> decimal_exponent(Fraction(-451), Fraction(-327)), decimal_exponent(Fraction(1, 100))
    (3, -1)
    """
    m2 = Fraction(re) ** 2 + Fraction(im) ** 2
    if m2 == 0:
        raise ValueError("the decimal exponent of 0 is undefined")
    # a first guess from the bit lengths (off by at most 1 or 2), then exact corrections
    bits = m2.numerator.bit_length() - m2.denominator.bit_length()
    e = int(math.floor(bits * math.log10(2) / 2)) + 1
    while Fraction(100) ** (e - 1) > m2:
        e -= 1
    while Fraction(100) ** e <= m2:
        e += 1
    return e


def round_to_quantum(x, j):
    """The integer k with k 10^j nearest to the rational x (ties to even), exactly.

    >>> round_to_quantum(Fraction(-4510376, 10000), -2), round_to_quantum(Fraction(25), 1)
    (-45104, 2)
    """
    q = Fraction(10) ** j
    return round(Fraction(x) / q)


def fixed_string(k, j):
    """k 10^j in fixed notation with max(0, -j) decimals (every one of them written).

    >>> fixed_string(-45104, -2), fixed_string(0, -4), fixed_string(45, 1), fixed_string(7, -3)
    ('-451.04', '0.0000', '450', '0.007')
    """
    from mpmath.libmp import numeral     # int -> decimal at any length (no str() digit limit)
    digits = numeral(abs(k)) if k else "0"
    sign = "-" if k < 0 else ""
    if j >= 0:
        return sign + digits + ("0" * j if k else "")
    digits = digits.rjust(-j + 1, "0")
    return sign + digits[:j] + "." + digits[j:]


def round_normwise(re, im, n):
    """z = re + i im (rationals, im None for a real value) to n digits, normwise:
    (k_re, k_im or None, j) with both parts k 10^j, j = e - n and e the decimal exponent of
    |z| (:func:`decimal_exponent`), taken after rounding (as significant-digit rounding does:
    9.9996 to 4 digits is 10.00, not 10.000).

    >>> round_normwise(Fraction(99996, 10000), None, 4)
    (1000, None, -2)
    >>> round_normwise(Fraction(-5179738831, 10**7), Fraction(1, 10**12), 6)
    (-517974, 0, -3)
    """
    re = Fraction(re)
    imq = Fraction(im) if im is not None else Fraction(0)
    j = decimal_exponent(re, imq) - n
    kr, ki = round_to_quantum(re, j), round_to_quantum(imq, j)
    j_after = decimal_exponent(kr, ki) + j - n      # e of the rounded value, minus n
    if j_after != j:
        # the rounding crossed a power of ten: round again to the quantum of the rounded value
        # (kept only if consistent; an oscillation would need both parts to round across it)
        kr2, ki2 = round_to_quantum(re, j_after), round_to_quantum(imq, j_after)
        if decimal_exponent(kr2, ki2) + j_after - n == j_after:
            kr, ki, j = kr2, ki2, j_after
    return kr, (ki if im is not None else None), j


def _parts(z):
    """(re, im or None) of an mpmath number as exact Fractions (im None for an mpf)."""
    if isinstance(z, mp.mpc):
        return to_fraction(z.real), to_fraction(z.imag)
    return to_fraction(z), None


def format_normwise(z, n, real=False):
    """(re, im or None): the decimal strings of z to n normwise digits (:func:`round_normwise`).

    A part much smaller than |z| is written to the same quantum, so it shows fewer significant
    digits, down to 0.000...0 for a part below half a quantum.  real: write no imaginary part
    (Fc, omega).

    >>> with mp.workdps(30):
    ...     format_normwise(mp.mpc("-517.9738831103793", "4.4e-23"), 12)
    ('-517.973883110', '0.000000000')
    """
    re, im = _parts(z)
    if real:
        im = None
    elif im is None:
        im = Fraction(0)
    if re == 0 and not im:
        return "0", (None if im is None else "0")
    kr, ki, j = round_normwise(re, im, n)
    return fixed_string(kr, j), (None if ki is None else fixed_string(ki, j))


def printed_quantum(re_text, im_text, n):
    """The exponent j of the quantum 10^j to which a value written to n digits was printed:
    minus the number of decimals (both parts carry the same), or for an integer string
    (quantum >= 1) e - n with e the decimal exponent of the printed |z|.

    >>> printed_quantum("-451.04", "-327.60", 5), printed_quantum("450", "-330", 2)
    (-2, 1)
    """
    texts = [t for t in (re_text, im_text) if t is not None]
    if any("." in t for t in texts):
        j = -len(texts[0].partition(".")[2])
        if any(-len(t.partition(".")[2]) != j for t in texts):
            raise ValueError(f"parts printed to different quanta: {texts}")
        return j
    parts = [parse_decimal(t) for t in texts] + [Fraction(0)]
    return decimal_exponent(parts[0], parts[1]) - n


def _log10_abs(re, im):
    m2 = re * re + im * im
    return (math.log10(m2.numerator) - math.log10(m2.denominator)) / 2


def agreeing_digits(a, b, cap):
    """Digits on which two computations a, b of one value agree, normwise, at most cap.

    The largest n such that a and b round to the same n-digit parts at b's quantum
    (:func:`round_normwise`: both parts to 10^(e-n), e the decimal exponent of |b|), i.e. roughly
    |a - b| <= 0.5 10^(e-n): the relative error of the whole complex value decides, so a part
    that (nearly) vanishes costs no digits.  0 if b is 0 and a is not, or either is not finite.

    >>> with mp.workdps(30):
    ...     agreeing_digits(mp.mpc('1.2345678', '-2.5'), mp.mpc('1.2345679', '-2.5'), 20)
    7
    >>> with mp.workdps(30):
    ...     agreeing_digits(mp.mpc(-517, '4e-23'), mp.mpc(-517, '-3e-23'), 20)
    20
    """
    if not (mp.isfinite(a) and mp.isfinite(b)):
        return 0
    (ar, ai), (br, bi) = _parts(mp.mpc(a)), _parts(mp.mpc(b))
    if (ar, ai) == (br, bi):
        return cap
    if br == 0 and bi == 0:
        return 0
    # an upper bound from the relative error: the n-digit roundings differ once |a - b| > q_n
    n = min(cap, int(math.floor(_log10_abs(br, bi) - _log10_abs(ar - br, ai - bi))) + 1)
    while n > 0 and not _same_rounding(ar, ai, br, bi, n):
        n -= 1
    return max(n, 0)


def _same_rounding(ar, ai, br, bi, n):
    """Whether a rounds to the n-digit parts of b at b's quantum (:func:`round_normwise`)."""
    kr, ki, j = round_normwise(br, bi, n)
    return round_to_quantum(ar, j) == kr and round_to_quantum(ai, j) == ki


def enclosure_digits(re_box, im_box=None, cap=None):
    """Proven digits of a value known to lie in a box: re in [lo, hi], im in [lo, hi]
    (exact Fractions; im_box None for a real value).

    The largest n <= cap such that the box lies within half a quantum of one n-digit rounding
    in each part (:func:`round_normwise` of the box's centre): every point of the box, the true
    value included, is then within 0.5 10^(e-n) of those printed parts.

    >>> enclosure_digits((Fraction(123440, 10**5), Fraction(123442, 10**5)), None, 30)
    5
    >>> enclosure_digits((Fraction(-518), Fraction(-518)), (Fraction(-1, 10**40), Fraction(1, 10**40)), 30)
    30
    """
    boxes = [re_box] + ([im_box] if im_box is not None else [])
    mids = [(lo + hi) / 2 for lo, hi in boxes]
    rad = max(hi - lo for lo, hi in boxes) / 2
    if all(m == 0 for m in mids):
        return cap if rad == 0 else 0
    if rad == 0:
        return cap
    im_mid = mids[1] if im_box is not None else Fraction(0)
    n = min(cap, int(math.floor(_log10_abs(mids[0], im_mid) - _log10_abs(rad, Fraction(0)))) + 1)
    im_arg = im_mid if im_box is not None else None
    while n > 0 and not box_within_quantum(boxes, round_normwise(mids[0], im_arg, n)):
        n -= 1
    return max(n, 0)


def box_within_quantum(boxes, rounded):
    """Whether every [lo, hi] of ``boxes`` lies within half a quantum of the rounded part:
    rounded = (k_re, k_im or None, j) as from :func:`round_normwise`.

    >>> box = [(Fraction(12341, 10**4), Fraction(12349, 10**4))]
    >>> box_within_quantum(box, (123, None, -2)), box_within_quantum(box, (1235, None, -3))
    (True, False)
    """
    kr, ki, j = rounded
    q = Fraction(10) ** j
    for (lo, hi), k in zip(boxes, (kr, ki)):
        if k is None or not (k * q - q / 2 <= lo and hi <= k * q + q / 2):
            return False
    return True


def format_real(x, n):
    """x to n significant digits, fixed notation, trailing zeros kept (they are verified)."""
    return mp.nstr(mp.mpf(x), n, strip_zeros=False, min_fixed=-mp.inf, max_fixed=mp.inf)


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
            guard=None, max_attempts=4, progress=None, problem=None):
    """Fc, omega and the requested coefficients with ``digits`` verified significant digits.

    problem: the :class:`problem.problems.Problem` (or its name) whose coefficients these are
    (default: the one ``doc`` was derived for, :func:`problem_of`; without ``doc``, the paper's).
    names: subset of the document's coefficient names (default: every coefficient of the
    problem; shear_free: alpha, beta, gamma).  doc: an integrands document (default:
    generated/integrands<slug>.json, the derivation's output for the problem, by
    ``Problem.file_name``; crosscheck.appendix_integrands.DOCUMENT holds the hand-typed
    cross-check).  route:
    "closed" (exact exponential quadrature) or "quad" (mpmath.quad).  progress: optional
    callable told (in words) what is being evaluated, for a long run's progress line.
    Returns a :class:`Result`; a value whose two working precisions agree on fewer than
    ``digits`` digits (after ``max_attempts`` guard doublings) is returned with fewer (the
    command line refuses to write such a result).

    Digits are counted normwise (:func:`agreeing_digits`, :func:`format_normwise`): each value
    records {"re", "im", "digits", "evidence": {"two_precisions": n}}.

    >>> r = compute(["gamma"], digits=12)
    >>> r.fields, r.values["gamma"]["digits"], r.values["gamma"]["re"]
    (['adjoint', 'varphi'], 12, '7.34480256114')
    """
    t0 = time.perf_counter()
    digits = int(digits)
    if not 1 <= digits <= MAX_DIGITS:
        raise ValueError(f"digits must be between 1 and {MAX_DIGITS}, got {digits}")
    c = parse_drag(drag) if not isinstance(drag, Fraction) else drag
    problem = problems.get(problem) if problem is not None else None
    if doc is None:     # the pipeline's own derived integrands (reference.py is the cross-check)
        from artifacts import GENERATED
        problem = problems.DEFAULT if problem is None else problem
        doc = T.load(GENERATED / problem.file_name("integrands", "json"))
    T.validate_document(doc)
    names = resolve_request(doc, names, c, shear_free, problem)
    evaluate = {"closed": closed_form_values, "quad": quad_values}[route]
    g = guard or max(10, digits // 50)
    attempts = []
    for _ in range(max_attempts):
        pair = (digits + g, digits + 2 * g)
        work_lo, work_hi = {}, {}
        lo = evaluate(doc, names, pair[0], c, work=work_lo, progress=progress, problem=problem)
        hi = evaluate(doc, names, pair[1], c, work=work_hi, progress=progress, problem=problem)
        with mp.workdps(pair[1]):
            got = {k: agreeing_digits(lo[k], hi[k], digits) for k in hi}
        attempts.append({"working_precisions": list(pair), "digits": got})
        if min(got.values()) >= digits:
            break
        g *= 2
    with mp.workdps(pair[1]):
        values = {k: value_entry(v, got[k], real=k in ("Fc", "omega")) for k, v in hi.items()}
    modes = work_hi.get("modes", {})
    return Result(values=values, raw=hi, working_precisions=list(pair), digits_requested=digits,
                  names=names, fields=work_hi.get("fields", []), modes=_modes_json(modes),
                  seconds=time.perf_counter() - t0, attempts=attempts,
                  work={k: v for k, v in work_hi.items() if k != "modes"})


def value_entry(z, n, real=False):
    """The JSON entry of a value verified to n digits by two working precisions:
    {"re", "im" (unless real), "digits": n, "evidence": {"two_precisions": n}}; the parts are
    None when no digit is verified.

    >>> with mp.workdps(30):
    ...     value_entry(mp.mpc("7.3448025611", "5.3428502851"), 4)
    {'re': '7.345', 'im': '5.343', 'digits': 4, 'evidence': {'two_precisions': 4}}
    """
    re, im = format_normwise(z, n, real=real) if n else (None, None)
    entry = {"re": re, "digits": n}
    if not real:
        entry = {"re": re, "im": im, "digits": n}
    entry["evidence"] = {"two_precisions": n}
    return entry


def short_of(result, digits=None):
    """{name: digits} of the values verified to fewer digits than requested (empty if none).

    >>> short_of(Result({"Fc": {"digits": 9}, "beta": {"digits": 3}}, {}, [], 9, [], [], {}, 0.0))
    {'beta': 3}
    """
    want = result.digits_requested if digits is None else digits
    return {k: v["digits"] for k, v in result.values.items() if v["digits"] < want}


def route_digits(result, doc, drag=Fraction(1, 2), route="closed", progress=None, problem=None):
    """{name: n}: the digits (normwise, at most those requested) on which the other route --
    mpmath.quad for a closed-form result, the closed form for a quad result -- evaluated at the
    result's lower working precision agrees with it (evidence "two_routes")."""
    other = {"closed": quad_values, "quad": closed_form_values}[route]
    c = parse_drag(drag) if not isinstance(drag, Fraction) else drag
    vals = other(doc, result.names, result.working_precisions[0], c, progress=progress,
                 problem=problem)
    with mp.workdps(result.working_precisions[1]):
        return {k: agreeing_digits(vals[k], result.raw[k], result.digits_requested)
                for k in result.raw}
