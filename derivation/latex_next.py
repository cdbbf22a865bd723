"""generated/derivation_order2.tex: the next order's derivation as LaTeX (fields, condition, equation).

Printed from the SymPy objects of :mod:`derivation.next_order` with the notation of
:mod:`derivation.latex_display`: the normalisation, every boundary-value problem of the
O(eps^3/2) solution (its harmonic, source and conditions), the corrected amplitude equation and
each new coefficient as Lambda times it = int_0^1 integrand ds + boundary terms, and the
relations among the quadratures that the numbers check.
"""
from __future__ import annotations

import sympy as sp

from .latex_display import tex

_PREAMBLE = r"""\documentclass[10pt]{article}
\usepackage{amsmath,amssymb}
\usepackage[margin=2cm]{geometry}
\allowdisplaybreaks
\setlength{\parindent}{0pt}\setlength{\parskip}{4pt}
\begin{document}
\title{Derivation of the amplitude equation to $O(\epsilon^{5/2})$}\date{}\maketitle
"""

_TEXT = r"""\section{The next order}
The expansion of \texttt{derivation.expansion} is collected to $\delta^5=\epsilon^{5/2}$; the
slow flow is $dW/dT=\Phi_1(W)+\epsilon\,\Phi_2(W)$ with $\Phi_1$ the order-1 equation
(eq.~amplitude W). The $O(\epsilon^{3/2})$ problem is solved at every fast harmonic
$e^{in\omega\tau}$, $n=0,1,2,3$ (and conjugates): per monomial of $(\mathbf{W},\mathbf{W}^*,\chi,g)$
and horizontal component, one boundary-value problem $L_n r=\rho$, $L_n=\partial_s^4+\mathcal{F}_c
\partial_s^2+in\omega$, below. \textbf{Normalisation}: at $n=1$ the problem is singular ($\varphi$
solves its homogeneous part) and solvable because of $\Phi_1$; its freedom $W_3\varphi$ is fixed by
$r_3(1)=0$ in the fundamental harmonic, so the fundamental harmonic of the tip displacement is
exactly $\epsilon^{1/2}\mathbf{W}e^{i\omega\tau}+\text{c.c.}$ at every order and $\mathbf{W}$ keeps its
meaning. The $O(\epsilon^2)$ problem is vertical and solved by quadrature; both solutions are
checked by substitution. The fundamental harmonic of the $O(\epsilon^{5/2})$ forcing, projected by
the secularity condition of the order-1 derivation, gives $\Lambda\Phi_2$.

\textbf{Symmetries.} Invariance under $\mathbf{W}\to e^{i\theta}\mathbf{W}$ (time translation),
under the reflection $y\to-y$, and under the rotation by $\pi$ about $\mathbf{e}_z$ with $g\to-g$
allows in each component exactly the monomials of odd degree in $\mathbf{W}$ with one more
$\mathbf{W}$ than $\mathbf{W}^*$, even in $g$ and in the other component; at $g=0$ the rotation
about $\mathbf{e}_z$ makes them isotropic. The condition has these %(count)s monomials per
component and no other; the relations isotropy requires among them are listed at the end.
"""


def _field_rows(fields):
    out = ["\\section{The boundary-value problems of the $O(\\epsilon^{3/2})$ solution}\n"]
    for f in fields:
        conds = ",\\quad ".join(f"{f.name}^{{({k})}}({pt}) = {tex(v)}" for (k, pt), v in f.bcs)
        out.append("\\paragraph{$%s$ (harmonic %d)}\n" % (f.name.replace("_", "\\_"), f.harmonic))
        out.append("\\begin{gather*}\nL_{%d}\\,%s = %s,\\\\\n%s.\n\\end{gather*}\n"
                   % (f.harmonic, f.name.replace("_", "\\_"), _breakable(tex(f.source)), conds))
    return "".join(out)


def _breakable(s, width=110):
    """Long sums broken into lines at top-level + and - signs (for the page)."""
    out, line, depth = [], "", 0
    for ch in s:
        depth += ch in "({["
        depth -= ch in ")}]"
        if ch in "+-" and depth == 0 and len(line) > width:
            out.append(line)
            line = ""
        line += ch
    out.append(line)
    return " \\\\\n&\\quad ".join(out) if len(out) > 1 else s


def _label(label):
    """A relation's label as LaTeX: "x: <monomial>" is the coefficient of that monomial."""
    comp, sep, mono = label.partition(": ")
    if not sep:
        return label
    from .symbols import W_x, W_y, Wc_x, Wc_y, chi, g
    m = sp.sympify(mono, locals={n: v for n, v in (("W_x", W_x), ("W_y", W_y), ("Wc_x", Wc_x),
                                                   ("Wc_y", Wc_y), ("chi", chi), ("g", g))})
    return f"coefficient of ${tex(m)}$ in the {comp} component"


def document(record) -> str:
    """The LaTeX source of the next order (``record`` of ``derivation.derive``)."""
    nxt = record["next"]
    parts = [_PREAMBLE, _TEXT % {"count": len(sp.Add.make_args(sp.expand(nxt.equation_W[0])))}]
    parts.append(_field_rows(nxt.fields))
    parts.append("\\section{The corrected amplitude equation}\n"
                 "$d\\mathbf{A}/dt$ to $O(\\epsilon^{5/2})$ (eq.~amplitude shear and the next "
                 "order; $\\mathbf{A}=\\epsilon^{1/2}\\mathbf{W}$, $t=T/\\epsilon$, $\\Delta\\mathcal{F}"
                 "=\\epsilon\\chi$, $\\mathcal{G}=\\epsilon^{1/2}g$):\n")
    for j, comp in enumerate(("x", "y")):
        parts.append("\\begin{align*}\n\\frac{dA_%s}{dt} &= %s\n\\end{align*}\n"
                     % (comp, _breakable(tex(nxt.equation_A[j]))))
    parts.append("\\section{The new coefficients}\nEach as $\\Lambda$ times it "
                 "$=\\int_0^1(\\ldots)\\,ds+(\\ldots)$, $\\Lambda$ the order-1 one:\n")
    for name, q in nxt.quadratures.items():
        parts.append("\\paragraph{%s}\n\\begin{align*}\n\\Lambda\\,%s &= \\int_0^1 \\Bigl[%s\\Bigr]ds"
                     " + %s\n\\end{align*}\n" % (name.replace("_", "\\_"), tex(sp.Symbol(name)),
                                                 _breakable(tex(q.integrand)), tex(q.boundary)))
    parts.append("\\section{Relations the numbers check}\n")
    rows = [f"\\item {_label(label)}: "
            + ("shown symbolically" if nxt.shown[label] else "evaluated by the numerics")
            for label in nxt.relations]
    parts.append("\\begin{itemize}\n" + "\n".join(rows) + "\n\\end{itemize}\n")
    parts.append("\\end{document}\n")
    return "".join(parts)
