"""generated/derivation.tex: a readable LaTeX account of the derivation as computed.

Every displayed formula is printed from the SymPy objects the derivation produced (nothing is
typed in): the O(eps) forcing R(2)..R(5) and tip forcing by origin (WW, GW, GG, chi), the O(eps)
particular solution, the O(eps^3/2) fundamental harmonics f(2..4), h, the adjoint problem and
the secularity condition derived from the Lagrange identity, the amplitude equation before and
after rescaling (eqs. amplitude W, amplitude shear), and the coefficient quadratures.

Printing: varphi -> \\varphi, varphic -> \\varphi^*, adjoint -> \\phi, adjointc -> \\phi^*,
ell -> \\ell_c, derivatives as primes (up to three) or ^{(k)}, values at the ends as f'(1);
W_x, Wc_x -> W_x, W_x^*, dW_x -> dW_x/dT. Output is deterministic (terms in SymPy's order).
"""
from __future__ import annotations

import sympy as sp
from sympy.printing.latex import LatexPrinter

_FIELD_TEX = {"varphi": r"\varphi", "varphic": r"\varphi^{*}", "adjoint": r"\phi",
              "adjointc": r"\phi^{*}", "ell": r"\ell_c", "psi": r"\psi",
              "r": "r", "r_x": "r_x", "r_y": "r_y"}
_SYMBOL_TEX = {"W_x": "W_x", "W_y": "W_y", "Wc_x": "W_x^{*}", "Wc_y": "W_y^{*}",
               "dW_x": r"\frac{dW_x}{dT}", "dW_y": r"\frac{dW_y}{dT}",
               "dWc_x": r"\frac{dW_x^{*}}{dT}", "dWc_y": r"\frac{dW_y^{*}}{dT}",
               "Fc": r"\mathcal{F}_c", "omega": r"\omega", "chi": r"\chi", "E": r"e^{i\omega\tau}",
               "A_x": "A_x", "A_y": "A_y", "Ac_x": "A_x^{*}", "Ac_y": "A_y^{*}",
               "dF": r"\Delta\mathcal{F}", "G": r"\mathcal{G}", "xi_par": r"\xi^{\parallel}",
               "xi_perp": r"\xi^{\perp}", "epsilon": r"\epsilon"}


def _primes(k):
    return "'" * k if k <= 3 else "^{(%d)}" % k


class DerivationPrinter(LatexPrinter):
    """sympy.latex with the paper's notation for the fields and amplitude symbols."""

    def _field(self, name, k, arg):
        base = _FIELD_TEX.get(name, name)
        if k and base.endswith("^{*}"):
            base = "{%s}" % base
        return "%s%s(%s)" % (base, _primes(k), self._print(arg))

    def _print_Function(self, expr, exp=None):
        name = expr.func.__name__
        if name in _FIELD_TEX and len(expr.args) == 1:
            out = self._field(name, 0, expr.args[0])
            return out if exp is None else r"\left[%s\right]^{%s}" % (out, exp)
        return super()._print_Function(expr, exp)

    def _print_Derivative(self, expr):
        f = expr.expr
        if (isinstance(f, sp.core.function.AppliedUndef) and f.func.__name__ in _FIELD_TEX
                and len(f.args) == 1 and all(v == f.args[0] for v in expr.variables)):
            return self._field(f.func.__name__, expr.derivative_count, f.args[0])
        return super()._print_Derivative(expr)

    def _print_Subs(self, expr):
        inner, (var,), (pt,) = expr.args
        if isinstance(inner, sp.Derivative):
            f = inner.expr
            if (isinstance(f, sp.core.function.AppliedUndef) and f.func.__name__ in _FIELD_TEX
                    and f.args == (var,)):
                return self._field(f.func.__name__, inner.derivative_count, pt)
        return super()._print_Subs(expr)

    def _print_Pow(self, expr):
        b, e = expr.args
        if e.is_Integer and e > 0 and (isinstance(b, (sp.Derivative, sp.Subs))
                                       or isinstance(b, sp.core.function.AppliedUndef)):
            return r"\left[%s\right]^{%s}" % (self._print(b), self._print(e))
        return super()._print_Pow(expr)

    def _print_Symbol(self, expr, style="plain"):
        if expr.name in _SYMBOL_TEX:
            return _SYMBOL_TEX[expr.name]
        return super()._print_Symbol(expr, style=style)


def tex(expr) -> str:
    """LaTeX of an expression in the paper's notation.

    >>> from derivation.symbols import varphi, varphic, s, fd
    >>> tex(fd(varphi, 2, s) * fd(varphic, 1, 1))
    "\\\\varphi''(s) {\\\\varphi^{*}}'(1)"
    """
    return DerivationPrinter({"order": "lex"}).doprint(sp.sympify(expr))


def _lines(lhs, expr, per_line=1):
    """align* rows ``lhs = t1 + t2 ...`` with one top-level term per row."""
    terms = list(sp.Add.make_args(sp.sympify(expr))) if expr != 0 else [sp.Integer(0)]
    terms = sorted(terms, key=sp.default_sort_key)
    rows = []
    for i, term in enumerate(terms):
        body = tex(term)
        if i == 0:
            rows.append(f"{lhs} &= {body}")
        else:
            sign = "" if body.startswith("-") else "+ "
            rows.append(f"&\\quad {sign}{body}")
    return " \\\\\n".join(rows)


def _vector_block(name, vec):
    out = []
    for comp, x in zip("xyz", vec):
        if sp.sympify(x) != 0:
            out.append(_lines(f"{name}_{comp}", x))
    if not out:
        out.append(f"{name} &= 0")
    return "\\begin{align*}\n" + " \\\\\n".join(out) + "\n\\end{align*}\n"


def _scalar_block(name, x):
    return "\\begin{align*}\n" + _lines(name, x) + "\n\\end{align*}\n"


def _origin_part(expr, origin):
    """Terms of a fundamental-harmonic component of the given origin (see :func:`document`)."""
    from .symbols import chi, dW_x, dW_y, g, w_degree
    out = []
    for term in sp.Add.make_args(sp.expand(expr)):
        if term == 0:
            continue
        if term.has(dW_x, dW_y):
            kind = "dT"
        elif term.has(chi):
            kind = "chi"
        elif term.has(g):
            kind = "GGW"
        elif w_degree(term) == 3:
            kind = "WWW"
        else:
            raise ValueError(f"fundamental forcing term of unknown origin: {term}")
        if kind == origin:
            out.append(term)
    return sp.Add(*out)


def document(record: dict) -> str:
    """The LaTeX document from the derivation record assembled by :mod:`derivation.derive`.

    ``record`` keys: "shear" (bool), "first_order_forcing", "first_order" (by origin),
    "fundamental" (f2, f3, f4, h), "adjoint" (secularity.AdjointProblem), "correspondence",
    "secularity" (secularity.SecularityCondition), "amplitude" (amplitude.AmplitudeResult).
    """
    from .symbols import s
    shear = record["shear"]
    parts = []
    add = parts.append
    add("\\documentclass[10pt]{article}\n\\usepackage{amsmath,amssymb}\n"
        "\\usepackage[margin=2cm]{geometry}\n\\allowdisplaybreaks\n\\begin{document}\n")
    add("\\section*{Derivation of the amplitude equation%s}\n" % ("" if shear else " (shear-free, $g=0$)"))
    add("Generated by \\texttt{python -m derivation derive}; every formula below is printed from "
        "the SymPy objects of the derivation. Notation: $E = e^{i\\omega\\tau}$, "
        "$c$ is the drag anisotropy of $(\\mathsf{I} - c\\,\\mathbf{t}\\mathbf{t})$ (the paper's $c=1/2$), "
        "fields are given by components $x, y, z$.\n\n")

    add("\\subsection*{$O(\\epsilon)$ forcing by origin}\n")
    for part, frc in record["first_order_forcing"].items():
        add(f"\\paragraph{{{part}}}\n")
        for label in ("R2", "R3", "R4"):
            add(_vector_block("\\mathcal{R}^{(%s,%s)}" % (label[1], part), frc[label]))
        add(_scalar_block("\\mathcal{R}^{(5,%s)}" % part, frc["R5"]))
        add(_vector_block("\\text{tip}^{(%s)}" % part, frc["tip"]))

    add("\\subsection*{$O(\\epsilon)$ particular solution by origin}\n")
    for part, sol in record["first_order"].items():
        add(f"\\paragraph{{{part}}}\n")
        for name in ("r", "t", "F", "M"):
            add(_vector_block("\\mathbf{%s}_1^{%s}" % (name, part), getattr(sol, name)))

    add("\\subsection*{$O(\\epsilon^{3/2})$ fundamental harmonics by origin}\n")
    add("Coefficients of $e^{i\\omega\\tau}$ of the forcing (eqs. fk def, h forcing), split by origin: "
        "slow-time derivative, $\\chi$ (follower-force increment), $WWW$ (cubic in the whirling), "
        "$GGW$ (quadratic in the shear).\n")
    fund = record["fundamental"]
    for origin in ("dT", "chi", "WWW", "GGW"):
        blocks = []
        for k in ("f2", "f3", "f4", "h"):
            vec = tuple(_origin_part(x, origin) for x in fund[k])
            if any(x != 0 for x in vec):
                lab = {"dT": "T", "chi": "\\chi"}.get(origin, origin)
                blocks.append(_vector_block(("f^{(%s,%s)}" % (k[1], lab)) if k != "h" else "h^{(%s)}" % lab, vec))
        if blocks:
            add("\\paragraph{%s}\n" % {"dT": "$d/dT$", "chi": "$\\chi$"}.get(origin, origin))
            add("".join(blocks))

    ap = record["adjoint"]
    add("\\subsection*{Adjoint problem (Lagrange identity)}\n")
    add("Eliminating $\\mathbf{t}, \\mathbf{F}, \\mathbf{M}$ from the horizontal $O(\\epsilon^{1/2})$ "
        "operator gives, for each horizontal component,\n")
    op = ap.operator
    add("\\begin{align*}\nL[r] &= %s\n\\end{align*}\n" % tex(op.apply(sp.Function("r")(s))))
    add("Integrating $\\int_0^1\\psi L[r]\\,ds$ by parts gives the adjoint operator and the concomitant\n")
    add("\\begin{align*}\nL^*[\\psi] &= %s, \\\\\n" % tex(ap.ode))
    add("\\int_0^1 \\psi L[r]\\,ds - \\int_0^1 r L^*[\\psi]\\,ds &= %s.\n\\end{align*}\n"
        % tex(ap.identity.boundary))
    add("The boundary values of $r$ left free by its boundary conditions, $%s$, must drop out, which "
        "requires\n" % ", ".join(tex(v) for v in ap.free_values))
    add("\\begin{align*}\n" + " \\\\\n".join(f"{tex(k)} &= {tex(v)}" for k, v in
                                           sorted(ap.bcs.items(), key=lambda kv: str(kv[0])))
        + ".\n\\end{align*}\n")
    add("With $\\psi = {\\phi^*}'$ and $\\phi$ the paper's adjoint "
        "($\\phi''''+\\mathcal{F}_c\\phi''-i\\omega\\phi=0$, $\\phi'(0)=\\phi''(0)=\\phi(1)="
        "\\phi'''(1)+\\mathcal{F}_c\\phi'(1)=0$, $\\phi(0)=1$), the residuals of the adjoint equation "
        "and boundary conditions reduce to %s.\n\n" % ", ".join(
            "$%s$" % tex(v) for v in [record["correspondence"].ode_residual]
            + list(record["correspondence"].bc_residuals.values())))

    sc = record["secularity"]
    add("\\subsection*{Secularity condition}\n")
    add("For forcing $f^{(1)}, \\dots, f^{(4)}$ and tip forcing $h$ (component $j = x, y$):\n")
    for j, comp in enumerate("xy"):
        integrand = sum((K * sp.Symbol("f%d_%s" % (k, "xy"[i])) for (k, i), K in sc.kernel[j].items()),
                        sp.Integer(0))
        tip = sum((c * sp.Symbol("h_" + "xy"[i]) for i, c in sc.tip[j].items()), sp.Integer(0))
        add("\\begin{align*}\n0 &= \\int_0^1 \\Big(%s\\Big)\\,ds %s %s\n\\end{align*}\n"
            % (tex(integrand), "" if tex(tip).startswith("-") else "+", tex(tip)))

    res = record["amplitude"]
    from .amplitude import alpha, beta, dF, gamma, xi_par, xi_perp
    from .symbols import chi, g
    group = lambda e: sp.collect(sp.expand(e), [alpha, beta, gamma, xi_par, xi_perp, chi, g, dF])  # noqa: E731
    add("\\subsection*{Amplitude equation}\n")
    for j, comp in enumerate("xy"):
        add(_scalar_block("\\frac{dW_%s}{dT}" % comp, group(res.equation_W[j])))
    add("Rescaled with $\\mathbf{A} = \\epsilon^{1/2}\\mathbf{W}$, $t = T/\\epsilon$, "
        "$\\Delta\\mathcal{F} = \\epsilon\\chi$, $\\mathcal{G} = \\epsilon^{1/2} g$:\n")
    for j, comp in enumerate("xy"):
        add(_scalar_block("\\frac{dA_%s}{dt}" % comp, group(res.equation_A[j])))

    add("\\subsection*{Coefficient quadratures}\n")
    labels = {"Lambda": "\\Lambda", "Lambda_alpha": "\\Lambda\\alpha", "Lambda_beta": "\\Lambda\\beta",
              "Lambda_gamma": "\\Lambda\\gamma", "mLambda_xi_par": "-\\Lambda\\xi^{\\parallel}",
              "mLambda_xi_perp": "-\\Lambda\\xi^{\\perp}"}
    for key, q in res.coefficients.items():
        add("\\begin{align*}\n%s &= \\int_0^1 \\Big(" % labels[key])
        terms = sorted(sp.Add.make_args(sp.expand(q.integrand)), key=sp.default_sort_key)
        add(" \\\\\n&\\qquad ".join(("" if i == 0 or tex(t).startswith("-") else "+ ") + tex(t)
                                     for i, t in enumerate(terms)))
        add("\\Big)\\,ds")
        if q.boundary != 0:
            b = tex(q.boundary)
            add(" %s %s" % ("" if b.startswith("-") else "+", b))
        add("\n\\end{align*}\n")
    add("\\end{document}\n")
    return "".join(parts)
