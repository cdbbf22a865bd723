"""generated/derivation.tex: a readable LaTeX account of the derivation as computed.

Every displayed formula from the O(eps^1/2) solution on is printed from the SymPy objects the
derivation produced (nothing is typed in); only the model statement of section 1 is the input as
coded in :mod:`derivation.model`. Sections follow the paper's Appendix A: model; O(eps^1/2)
solution (eqs. sol 1/2, sol 1/2 G); O(eps) forcing R(2..5) by origin WW, GW, GG and the
particular solution (eqs. sol1 WW ... F1 GW GG); O(eps^3/2) fundamental harmonics fbar, Delta f,
h (eqs. f W, f new, h forcing); adjoint problem and secularity condition (eqs. adjoint def,
solvability) as derived by integration by parts; the amplitude equation (eqs. amplitude W,
amplitude shear); the coefficient quadratures (eqs. alpha beta gamma quad, xi quad).

Printed form, and why it is provably the derived expression:

* **harmonics + c.c.** A real field u = sum_n E^n u_n (E = e^{i omega tau}, u_{-n} = conj(u_n)) is
  printed as sum_{n>0} E^n u_n + u_0/2 + c.c.: the E^0 part is printed *halved* (the paper's
  convention for real steady terms, e.g. R(2,GG) = g^2/4 s ell_c' e_z + c.c.). :func:`cc_parts`
  checks u_{-n} = conj(u_n) and conj(u_0) = u_0 and raises otherwise.
* **W-monomial groups.** Each harmonic of a vector (or scalar) is decomposed exactly as
  sum_k S_k(W) a_k(s) over a catalogue of structures S_k (W.W, |W|^2, W x W*, e_z x W,
  e_x (e_x.W), ...): a linear system with rational matrix solved exactly; a decomposition is
  accepted only if it reproduces every component, otherwise the components are listed.
* Every printed object is a :class:`Display` whose :meth:`Display.expr` rebuilds the SymPy
  expression from exactly the pieces printed; :func:`document` compares it with the derived
  expression (``expand(printed - derived) == 0``) and raises if they differ, and the tests check
  the same (tests/derivation/test_latex.py).

The displays themselves are built in :mod:`derivation.latex_display`; this module is the
document: preamble, sections and the check of every display.

Notation: fields at s are printed without the argument (varphi' = varphi'(s)), integration
variables are the paper's p (outer) and q (inner), products f f* of a field derivative with its
conjugate at the same point print as |f|^2. Output is deterministic (no dict or hash order).
"""
from __future__ import annotations

import re

import sympy as sp

from .latex_display import (DerivationPrinter, Display, Piece, Structure,  # noqa: F401
                             _align, _catalogue, _common_factor, _rows, _signed, _sum_rows,
                             cc_parts, display, display_rows, tex)


# --- the document -----------------------------------------------------------------------------
class _Doc:
    def __init__(self):
        self.parts = []
        self.checked = 0

    def add(self, s):
        self.parts.append(s)

    def field(self, rows, lhs, value, cc=True, kind=None):
        d = display(value, cc=cc, kind=kind)
        self.checked += 1
        if not d.pieces and rows and rows[-1].endswith(("&= 0", r"&= \mathbf{0}")):
            # several zero fields in a row: one line "A = B = 0"
            prev = rows.pop()
            head, zero = prev.rsplit(" &= ", 1)
            rows.append("%s = %s &= %s" % (head, lhs, r"\mathbf{0}" if d.dim == 3 else zero))
        else:
            rows.append(display_rows(lhs, d))
        return d


_PREAMBLE = r"""\documentclass[10pt]{article}
\usepackage{amsmath,amssymb}
\usepackage[margin=2cm]{geometry}
\allowdisplaybreaks
\setlength{\parindent}{0pt}\setlength{\parskip}{4pt}
\begin{document}
"""

def _kind(record):
    """The actuation kind of the derived problem (the paper's when the record names none)."""
    p = record.get("problem")
    return p.actuation.kind if p is not None else "tip-follower-force"


#: what the document says of each actuation (its force balance, tip condition, base state, adjoint)
_ACTUATION_TEXT = {
    "tip-follower-force": {
        "load": "", "load_text": "",
        "tip": r"\mathbf{F}=-(\mathcal{F}_c+\epsilon\chi)\mathbf{t}",
        "base": r"-\mathcal{F}_c\mathbf{e}_z", "adjoint_label": "eq.~adjoint def",
        "adjoint": r"the paper's adjoint (eq.~adjoint def: $\phi''''+\mathcal{F}_c\phi''-i\omega"
                   r"\phi=0$, $\phi'(0)=\phi''(0)=\phi(1)=\phi'''(1)+\mathcal{F}_c\phi'(1)=0$, "
                   r"$\phi(0)=1$)"},
    "distributed-follower-load": {
        "load": r"-(\mathcal{F}_c+\epsilon\chi)\mathbf{t}",
        "load_text": r"with a follower load of density $\mathcal{F}=\mathcal{F}_c+\epsilon\chi$ "
                     r"per unit length along the tangent (units $B/L^3$) and no tip force, "
                     "\n",
        "tip": r"\mathbf{F}=\mathbf{0}",
        "base": r"-\mathcal{F}_c(1-s)\mathbf{e}_z",
        "adjoint_label": r"$\phi''''+\mathcal{F}_c(1-s)\phi''-\mathcal{F}_c\phi'-i\omega\phi=0$",
        "adjoint": r"the adjoint of the distributed load ($\phi''''+\mathcal{F}_c(1-s)\phi''-"
                   r"\mathcal{F}_c\phi'-i\omega\phi=0$, $\phi'(0)=\phi''(0)=\phi(1)=\phi'''(1)=0$, "
                   r"$\phi(0)=1$, as stated in \texttt{problem/})"},
}

_MODEL = r"""\section{Model and expansion}
Input of the derivation (as coded in \texttt{derivation/model.py}, \texttt{expansion.py}): the
problem of the paper's eqs.~(pdes transformed)--(bcs tip transformed) with the drag law $(\mathsf{I}-c\,\mathbf{t}\mathbf{t})$
($c$ kept symbolic; the paper has $c=\tfrac12$),
\begin{gather*}
\mathbf{r}_s=\mathbf{t},\quad
\mathbf{F}_s-(\mathsf{I}-c\,\mathbf{t}\mathbf{t})\cdot(\mathbf{r}_\tau+\epsilon\mathbf{r}_T)%(load)s
=-\epsilon^{1/2}(\mathsf{I}-c\,\mathbf{t}\mathbf{t})\cdot g z\,\mathbf{e}_x,\quad
\mathbf{M}_s+\mathbf{t}\times\mathbf{F}=\mathbf{0},\quad \mathbf{M}=\mathbf{t}\times\mathbf{t}_s,
\quad \mathbf{t}\cdot\mathbf{t}=1,\\
\mathbf{r}=\mathbf{0},\ \mathbf{t}=\mathbf{e}_z \ (s=0);\qquad
%(tip)s,\ \mathbf{M}=\mathbf{0}\ (s=1),
\end{gather*}
%(load_text)sexpanded about $\mathbf{r}=s\mathbf{e}_z$, $\mathbf{F}=%(base)s$ in powers of
$\epsilon^{1/2}$ (eq.~wna expansions), with $\mathcal{G}=\epsilon^{1/2}g$, $\mathcal{F}=\mathcal{F}_c
+\epsilon\chi$ and $\partial_t\to\partial_\tau+\epsilon\,\partial_T$. Fields:
$\varphi$ (eq.~phi def text, $\varphi(1)=1$), its conjugate $\varphi^*$, $\ell_c$ (eq.~lc
problem), the adjoint $\phi$ (%(adjoint_label)s, $\phi(0)=1$).

\textbf{How to read the formulas.} Everything below is printed from the SymPy objects of the
derivation, and each printed form was checked to expand to exactly the derived expression
(%(checked)s displays checked when this file was written). A real quantity $u=\sum_n
u_n e^{in\omega\tau}$ is printed as $\sum_{n>0}u_n e^{in\omega\tau}+\tfrac12 u_0+\text{c.c.}$:
the steady ($n=0$) part is printed \emph{halved}, so that adding its conjugate restores it (the
paper's convention for real steady terms; where the paper writes one member of a conjugate pair
of steady terms instead, our $\tfrac12u_0$ differs from its printed term but is equal after
adding c.c.). Fields at $s$ omit the argument ($\varphi'=\varphi'(s)$); $p$, $q$ are integration
variables; $|f|^2=f f^*$. Terms are grouped by the amplitude structure
($\mathbf{W}\cdot\mathbf{W}$, $|\mathbf{W}|^2$, $\mathbf{W}\times\mathbf{W}^*$,
$\mathbf{e}_x\cdot\mathbf{W}$, \dots), found by exact linear algebra; where no structure fits,
components are listed along $\mathbf{e}_x,\mathbf{e}_y,\mathbf{e}_z$.
"""


def _fields_rows(doc, name, sub, flds, sup):
    rows = []
    for key, lab in (("r", r"\mathbf{r}"), ("t", r"\mathbf{t}"), ("F", r"\mathbf{F}"), ("M", r"\mathbf{M}")):
        doc.field(rows, "%s_{%s}^{%s}" % (lab, sub, sup), getattr(flds, key))
    return rows


def document(record: dict) -> str:
    """The LaTeX document from the derivation record assembled by :mod:`derivation.derive`.

    ``record`` keys: "shear" (bool: the problem's steady shear acts), "problem" (the
    problem.problems.Problem, optional), "leading" (O(eps^1/2) parts, optional),
    "first_order_forcing", "first_order" (by origin), "fundamental" (f2, f3, f4, h, fbar,
    Delta_f), "adjoint" (secularity.AdjointProblem), "correspondence", "secularity"
    (secularity.SecularityCondition), "amplitude" (amplitude.AmplitudeResult).
    Raises AssertionError if a printed form does not rebuild the derived expression.
    """
    shear = record["shear"]
    doc = _Doc()
    add = doc.add
    body = []
    badd = body.append

    # O(eps^1/2)
    lead = record.get("leading")
    if lead is not None:
        badd("\\section{The $O(\\epsilon^{1/2})$ problem: whirling and steady deflection}\n")
        badd("Solution of the $O(\\epsilon^{1/2})$ problem (eqs.~sol 1/2, sol 1/2 G), checked by "
             "substitution.\n")
        rows = _fields_rows(doc, "1/2", "1/2", lead["W"], "W")
        badd(_align(rows))
        if "G" in lead:
            rows = []
            for key, lab in (("r", r"\mathbf{r}"), ("t", r"\mathbf{t}"), ("F", r"\mathbf{F}"), ("M", r"\mathbf{M}")):
                doc.field(rows, "%s_{1/2}^{G}" % lab, getattr(lead["G"], key))
            badd(_align(rows))

    # O(eps)
    badd("\\section{The $O(\\epsilon)$ problem}\n\\subsection{Forcing by origin}\n")
    badd("Forcing of the force balance ($\\boldsymbol{\\mathcal{R}}^{(2)}$), moment balance "
         "($\\boldsymbol{\\mathcal{R}}^{(3)}$), constitutive relation ($\\boldsymbol{\\mathcal{R}}^{(4)}$), "
         "constraint ($\\mathcal{R}^{(5)}$) and tip condition, split by origin (eq.~R2 decompositions).\n")
    for part, frc in record["first_order_forcing"].items():
        rows = []
        for label in ("R2", "R3", "R4"):
            doc.field(rows, "\\boldsymbol{\\mathcal{R}}^{(%s,%s)}" % (label[1], _origin(part)), frc[label])
        doc.field(rows, "\\mathcal{R}^{(5,%s)}" % _origin(part), frc["R5"])
        if any(sp.sympify(x) != 0 for x in frc["tip"]):
            doc.field(rows, "(\\mathbf{F}_1+\\mathcal{F}_c\\mathbf{t}_1)^{(%s)}(1)" % _origin(part), frc["tip"])
        badd("\\paragraph{%s}\n" % _origin_text(part) + _align(rows))
    badd("\\subsection{Particular solution}\nAll parts are vertical (eqs.~sol1 WW, t1 GW GG, r1 GW GG, "
         "M1 GW GG, F1 GW GG).\n")
    for part, sol in record["first_order"].items():
        rows = _fields_rows(doc, "1", "1", sol, _origin(part))
        badd("\\paragraph{%s}\n" % _origin_text(part) + _align(rows))

    # O(eps^3/2)
    fund = record["fundamental"]
    badd("\\section{The $O(\\epsilon^{3/2})$ problem: fundamental harmonics}\n")
    badd("Coefficients of $e^{i\\omega\\tau}$ of the forcing, $\\boldsymbol{\\mathcal{S}}^{(k)}="
         "\\{e^{i\\omega\\tau}\\mathbf{f}^{(k)}+\\text{c.c.}\\}+\\text{n.s.t.}$ (eq.~fk def) and of the "
         "tip condition, $\\mathbf{h}$ (eq.~h forcing); %s These are single harmonics: no c.c.\n"
         % ("split as $\\mathbf{f}^{(k)}=\\bar{\\mathbf{f}}^{(k)}+g^2\\Delta\\mathbf{f}^{(k)}$ (eq.~f decomp)."
            if shear else "with $g=0$, $\\mathbf{f}^{(k)}=\\bar{\\mathbf{f}}^{(k)}$."))
    rows = []
    for k in ("f2", "f3", "f4"):
        doc.field(rows, "\\bar{\\mathbf{f}}^{(%s)}" % k[1], fund["fbar"][k], cc=False)
    doc.field(rows, "\\mathbf{h}", fund["h"], cc=False)
    badd("\\subsection{Shear-free part $\\bar{\\mathbf{f}}^{(k)}$ (eq.~f W) and tip forcing}\n" + _align(rows))
    if fund.get("Delta_f"):
        rows = []
        for k in ("f2", "f3", "f4"):
            doc.field(rows, "\\Delta\\mathbf{f}^{(%s)}" % k[1], fund["Delta_f"][k], cc=False)
        if any(sp.sympify(x) != 0 for x in fund["Delta_f"]["h"]):
            doc.field(rows, "\\Delta\\mathbf{h}", fund["Delta_f"]["h"], cc=False)
        badd("\\subsection{Shear-induced part $\\Delta\\mathbf{f}^{(k)}$ (eq.~f new)}\n" + _align(rows))

    # adjoint and secularity
    badd(_adjoint_section(record))

    # amplitude equation
    badd(_amplitude_section(doc, record))
    badd(_coefficient_section(record))

    add(_PREAMBLE)
    add("\\title{Derivation of the amplitude equation%s}\\date{}\\maketitle\n"
        % ("" if shear else " (shear-free, $g=0$)"))
    add(_MODEL % dict(_ACTUATION_TEXT[_kind(record)], checked=doc.checked))
    add("".join(body))
    add("\\end{document}\n")
    return "".join(doc.parts)


def _origin(part):
    return {"chi": "\\chi"}.get(part, part)


def _origin_text(part):
    return {"WW": "$WW$: whirling self-interaction", "GW": "$GW$: deflection--whirling",
            "GG": "$GG$: deflection self-interaction",
            "chi": "$\\chi$: follower-force increment"}.get(part, part)


def _adjoint_section(record):
    from .symbols import s
    ap = record["adjoint"]
    out = ["\\section{Adjoint problem and secularity condition}\n"]
    out.append("Eliminating $\\mathbf{t}, \\mathbf{F}, \\mathbf{M}$ from the horizontal operator "
               "(the same at every order) gives, per horizontal component,\n")
    op = ap.operator
    out.append(_align([_sum_rows("L[r]", op.apply(sp.Function("r")(s)))]))
    out.append("Integrating $\\int_0^1\\psi\\, L[r]\\,ds$ by parts gives the adjoint operator and the "
               "concomitant (boundary terms):\n")
    out.append(_align([_sum_rows("L^*[\\psi]", ap.ode),
                       _sum_rows("\\int_0^1 (\\psi L[r] - r L^*[\\psi])\\,ds", ap.identity.boundary)]))
    out.append("The boundary values of $r$ left free by its boundary conditions, $%s$, must drop out, "
               "which requires\n" % ", ".join(tex(v) for v in ap.free_values))
    out.append("\\begin{gather*}\n" + ",\\quad ".join(f"{tex(k)} = {tex(v)}" for k, v in
                                                    sorted(ap.bcs.items(), key=lambda kv: str(kv[0])))
               + ".\n\\end{gather*}\n")
    corr = record["correspondence"]
    res = [corr.ode_residual] + [corr.bc_residuals[k] for k in sorted(corr.bc_residuals, key=str)]
    out.append("With $\\psi = {\\phi^*}'$ and $\\phi$ %s the residuals of the adjoint "
               "equation and its boundary conditions reduce to %s.\n\n"
               % (_ACTUATION_TEXT[_kind(record)]["adjoint"],
                  ", ".join("$%s$" % tex(v) for v in res)))
    sc = record["secularity"]
    out.append("\\subsection*{Secularity condition}\nFor forcing $\\mathbf{f}^{(1)},\\dots,"
               "\\mathbf{f}^{(4)}$ (of eqs.~(a)--(d)) and tip forcing $\\mathbf{h}$, component by "
               "component:\n")
    rows = []
    for j, comp in enumerate("xy"):
        integrand = sum((K * sp.Symbol("f%d_%s" % (k, "xy"[i])) for (k, i), K in sc.kernel[j].items()),
                        sp.Integer(0))
        tip = sum((c * sp.Symbol("h_" + "xy"[i]) for i, c in sc.tip[j].items()), sp.Integer(0))
        ends = sum((c * sp.Symbol("f%d_%s" % (k, "xy"[i])) for (k, i, n, a), c in sc.ends[j].items()),
                   sp.Integer(0))
        extra = "" if ends == 0 else " + \\text{(ends: } %s)" % tex(ends)
        t = tex(tip)
        rows.append("0 &= \\int_0^1 \\Bigl(%s\\Bigr)\\,ds %s %s%s"
                    % (_subscripts(tex(integrand)), "" if t.startswith("-") else "+",
                       _subscripts(t), extra))
    out.append(_align(rows))
    vec = _vector_form(sc)
    if vec is not None:
        out.append("In vector form (read off from the two components above; cf.~eq.~solvability):\n"
                   + _align([vec]))
    return "".join(out)


def _subscripts(t):
    # f2_x -> f^{(2)}_x, h_x -> h_x
    t = re.sub(r"f_\{(\d) ([xy])\}", r"f^{(\1)}_{\2}", t)
    return re.sub(r"h_\{([xy])\}", r"h_{\1}", t)


def _vector_form(sc):
    """The vector form int (K2 f2 - K3 e_z x f3 - K4 e_z x f4) + K1 f1 ... = -tip h, if the kernels
    have that structure (x kernel of f_k,y = -(y kernel of f_k,x) etc.), else None."""
    k0, k1 = sc.kernel
    terms = []
    for k in (1, 2, 3, 4):
        a, b = k0.get((k, 0), 0), k1.get((k, 1), 0)
        cx, cy = k0.get((k, 1), 0), k1.get((k, 0), 0)
        if a != 0 or b != 0:
            if sp.expand(a - b) != 0 or cx != 0 or cy != 0:
                return None
            terms.append("%s\\,\\mathbf{f}^{(%d)}" % (_paren(tex(a)), k))
        elif cx != 0 or cy != 0:
            # x: cx f_y, y: cy f_x; e_z x f = (-f_y, f_x): need cy == -cx, term = cy (e_z x f)
            if sp.expand(cx + cy) != 0:
                return None
            terms.append("%s\\,\\mathbf{e}_z\\times\\mathbf{f}^{(%d)}" % (_paren(tex(cy)), k))
    t0, t1 = sc.tip
    if set(t0) != {0} or set(t1) != {1} or sp.expand(t0[0] - t1[1]) != 0 or any(sc.ends):
        return None
    body = " + ".join(terms).replace("+ -", "- ")
    return "\\int_0^1 \\Bigl(%s\\Bigr)\\,ds &= %s\\,\\mathbf{h}" % (body, _paren(tex(-t0[0])))


def _paren(t):
    t = t.strip()
    if t.startswith("-"):
        return "-" + t[1:].strip()
    return t


def _amplitude_section(doc, record):
    res = record["amplitude"]
    out = ["\\section{Amplitude equation}\n"]
    out.append("Inserting $\\mathbf{f}^{(k)}$, $\\mathbf{h}$ into the secularity condition and "
               "collecting by amplitude monomial (the cubic terms are checked to have the structure "
               "$\\alpha\\mathbf{W}^*(\\mathbf{W}\\cdot\\mathbf{W})+\\beta\\mathbf{W}|\\mathbf{W}|^2$; "
               "eq.~amplitude W):\n")
    cat = _catalogue("vector")
    order = [r"\mathbf{W}^{*}(\mathbf{W}\cdot\mathbf{W})", r"\mathbf{W}|\mathbf{W}|^{2}",
             r"\mathbf{e}_x(\mathbf{e}_x\cdot\mathbf{W})", r"\mathbf{e}_y(\mathbf{e}_y\cdot\mathbf{W})",
             r"\mathbf{W}"]
    if not record["shear"]:     # isotropic: gamma chi W, not its e_x and e_y parts
        order = order[:2] + order[4:] + order[2:4]
    if getattr(res, "forcing", None) is not None:   # an imposed flow forcing the mode along e_x
        order = order + [r"\mathbf{e}_x"]
    cands = [next(c for c in cat if c.tex == t) for t in order]
    rows = []
    vecW = tuple(res.equation_W) + (sp.Integer(0),)
    d = display(vecW, cc=False, kind=cands)
    doc.checked += 1
    rows.append(display_rows("\\frac{d\\mathbf{W}}{dT}", d))
    out.append(_align(rows))
    out.append("Rescaled with $\\mathbf{A} = \\epsilon^{1/2}\\mathbf{W}$, $t = T/\\epsilon$, "
               "$\\Delta\\mathcal{F} = \\epsilon\\chi$, $\\mathcal{G} = \\epsilon^{1/2} g$ "
               "(eq.~amplitude shear):\n")
    from .amplitude import A_x, A_y, Ac_x, Ac_y
    from .symbols import W_x, W_y, Wc_x, Wc_y
    toW = {A_x: W_x, A_y: W_y, Ac_x: Wc_x, Ac_y: Wc_y}
    vecA = tuple(sp.sympify(x).xreplace(toW) for x in res.equation_A) + (sp.Integer(0),)
    dA = display(vecA, cc=False, kind=cands)
    doc.checked += 1
    rowsA = display_rows("\\frac{d\\mathbf{A}}{dt}", dA)
    rowsA = rowsA.replace(r"\mathbf{W}", r"\mathbf{A}")
    out.append(_align([rowsA]))
    return "".join(out)


def _coefficient_section(record):
    res = record["amplitude"]
    from .secularity import adjointc
    from .symbols import s
    out = ["\\section{Coefficient quadratures}\n"]
    out.append("As derived (eqs.~alpha beta gamma quad, xi quad), grouped by the adjoint factor "
               "${\\phi^*}^{(k)}$; every integral is over $s\\in[0,1]$:\n")
    labels = {"Lambda": "\\Lambda", "Lambda_alpha": "\\Lambda\\alpha", "Lambda_beta": "\\Lambda\\beta",
              "Lambda_gamma": "\\Lambda\\gamma", "mLambda_xi_par": "-\\Lambda\\xi^{\\parallel}",
              "mLambda_xi_perp": "-\\Lambda\\xi^{\\perp}", "Lambda_kappa": "\\Lambda\\kappa"}
    adj = [adjointc(s)] + [sp.Derivative(adjointc(s), (s, k)) for k in (1, 2, 3)]
    for key, q in res.coefficients.items():
        groups = {}
        for term in sp.Add.make_args(sp.expand(q.integrand)):
            if term == 0:
                continue
            hit = [a for a in adj if term.has(a) and _power_in(term, a) == 1]
            a = hit[0] if hit else sp.Integer(1)
            groups.setdefault(a, []).append(sp.expand(term / a))
        chunks = []
        first = True
        for a in adj + [sp.Integer(1)]:
            if a not in groups:
                continue
            terms = groups[a]
            common = _common_factor(terms)
            inner = sorted((sp.expand(t / common) for t in terms), key=sp.default_sort_key)
            pre = "" if common == 1 else ("-" if common == -1 else tex(common))
            head = pre + " \\int_0^1 " + ("" if a == 1 else tex(a))
            if len(inner) == 1:
                chunks.append(_signed(head + " " + tex(inner[0]) + "\\,ds", first))
            else:
                cs = [_signed(tex(t), i == 0) for i, t in enumerate(inner)]
                cs[0] = _signed(head + " \\Bigl[" + cs[0], first)
                cs[-1] += " \\Bigr]\\,ds"
                chunks += cs
            first = False
        if q.boundary != 0:
            chunks.append(_signed(tex(q.boundary), False))
        out.append(_align([_rows(labels[key], chunks)]))
        # the printed grouping is the integrand exactly
        back = sum((a * sp.Add(*ts) for a, ts in groups.items()), sp.Integer(0))
        if sp.expand(back - q.integrand) != 0:
            raise AssertionError(f"printed quadrature {key} differs from the derived one")
    return "".join(out)


def _power_in(term, a):
    for f in sp.Mul.make_args(term):
        b, e = f.as_base_exp()
        if b == a:
            return e
    return 0
