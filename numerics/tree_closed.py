"""Closed-form evaluation of integrand trees: every node exactly to an ExpPoly in one variable or a number.

Every field is an :class:`~numerics.expoly.ExpPoly`, so each node of a tree
(:mod:`numerics.trees`) evaluates exactly to an ExpPoly in one variable (or a number); ``int``
nodes become antiderivatives / definite integrals with no quadrature error.  Scope: an ``int``
body may depend only on its own variable (the shape of every nested integral in the appendix);
limits are constants or a bare ``["var", name]``.
"""
from __future__ import annotations

from mpmath import mp  # noqa: F401 (doctests)

from .expoly import ExpPoly
from .trees import Node, TreeError, intern


# ----------------------------------------------------------------------------------------------
# closed-form evaluation
# ----------------------------------------------------------------------------------------------
class Evaluator:
    """Closed-form evaluation of trees with ExpPoly fields, in the scalar type of their basis.

    With a :class:`~numerics.expoly.Basis` this runs at the caller's mpmath precision; with a
    :class:`numerics.balls.BallBasis` every number is an acb ball (:class:`numerics.balls.BallEvaluator`).

    ``symbols``: {"Fc", "omega", "c"} -> numbers; ``fields``: field name -> ExpPoly (built on one
    :class:`~numerics.expoly.Basis`).  :meth:`value` returns a number for a number-valued tree
    and an ExpPoly for a tree in one variable.  Results of shared subtrees are memoised, and
    ``work`` counts node evaluations per op (the work log the tests inspect).

    >>> from numerics.expoly import Basis
    >>> from numerics.tree_build import V, Vc, integral, var
    >>> with mp.workdps(20):
    ...     B = Basis([mp.mpc(0, 1)], [(0, -1)])
    ...     e = ExpPoly.from_modes(B, [(1,)], [1])            # e^(i s)
    ...     ev = Evaluator({"Fc": 1, "omega": 1, "c": 0.5}, {"varphi": e})
    ...     s = var("s")
    ...     mp.nstr(ev.value(integral(V(0, s) * Vc(0, s) * s, s, 0, 1).tree), 10)
    '0.5'
    """

    def __init__(self, symbols, fields, basis=None):
        self.symbols = symbols
        self.fields = dict(fields)
        self.table = {}
        self.memo = {}
        self.work = {}
        self._derivs = {}
        self._partial = {}
        if basis is None:
            if not self.fields:
                raise TreeError("Evaluator needs fields or a basis")
            basis = next(iter(self.fields.values())).basis
        self.basis = basis
        # the function type of the fields: ExpPoly, or another with the same operations whose
        # basis names it (numerics.taylor for entire fields)
        self.functions = getattr(basis, "functions", ExpPoly)

    def field(self, name, k):
        f = self._derivs.get((name, k))
        if f is None:
            if name.endswith("_conj") and name not in self.fields and name[:-5] in self.fields:
                f = self.field(name[:-5], k).conj()
            elif name not in self.fields:
                raise TreeError(f"field {name!r} is needed but was not provided")
            else:
                f = self.fields[name] if k == 0 else self.field(name, k - 1).diff()
            self._derivs[(name, k)] = f
        return f

    def value(self, tree):
        node = tree if isinstance(tree, Node) else intern(tree, self.table)
        var_, v = self._eval(node)
        return v

    # a value is (variable name or None, ExpPoly or number)
    def _eval(self, n):
        hit = self.memo.get(n.uid)
        if hit is not None:
            return hit
        self.work[n.op] = self.work.get(n.op, 0) + 1
        out = getattr(self, "_" + n.op)(n, *n.args)
        self.memo[n.uid] = out
        return out

    def _num(self, n, fr):
        return (None, self.basis.rational(fr))

    def _I(self, n):
        return (None, self.basis.imag_unit())

    def _sym(self, n, name):
        if name not in self.symbols:
            raise TreeError(f"symbol {name!r} has no value")
        return (None, self.symbols[name])

    def _var(self, n, name):
        return (name, self.functions.monomial(self.basis, 1, 1))

    def _f(self, n, name, k, arg):
        f = self.field(name, k)
        if arg.op == "var":
            return (arg.args[0], f)
        return (None, f(self._eval(arg)[1]))

    @staticmethod
    def _same_var(a, b):
        if a and b and a != b:
            raise TreeError(f"an expression mixes the variables {a!r} and {b!r} outside an integral")
        return a or b

    def _add(self, n, *args):
        v, consts, polys = None, [], []
        for a in args:
            av, x = self._eval(a)
            v = self._same_var(v, av)
            (polys if av else consts).append(x)
        c = self.basis.fsum(consts) if consts else None
        if not polys:
            return (None, c)
        out = polys[0]
        for p in polys[1:]:
            out = out + p
        return (v, out + c if c is not None and not self.basis.is_zero(c) else out)

    def _mul(self, n, *args):
        v, c, polys = None, self.basis.scalar(1), []
        for a in args:
            av, x = self._eval(a)
            v = self._same_var(v, av)
            if av:
                polys.append((a.uid, x))
            else:
                c = c * x
        if not polys:
            return (None, c)
        # Derived integrands are long sums of products sharing factors (conj(phi)'' varphi' ...):
        # multiply in a canonical factor order and memoise every partial product, so a shared
        # leading group is multiplied once for all terms.
        polys.sort(key=lambda t: t[0])
        key = (v, polys[0][0])
        out = polys[0][1]
        for uid, p in polys[1:]:
            key = key + (uid,)
            hit = self._partial.get(key)
            if hit is None:
                hit = self._partial[key] = out * p
            out = hit
        return (v, out if c == 1 else out.scale(c))

    def _pow(self, n, base, k):
        v, x = self._eval(base)
        return (v, x ** k)

    def _conj(self, n, a):
        v, x = self._eval(a)
        return (v, x.conj() if v else self.basis.conj(x))

    def _int(self, n, body, name, lo, hi):
        bv, f = self._eval(body)
        if bv is None:
            f = self.functions.constant(self.basis, f)
        (lv, lx), (hv, hx) = self._eval(lo), self._eval(hi)
        if lv is None and hv is None and lx == 0 and hx == 1:
            return (None, f.integral01())
        F = f.antiderivative()
        parts = []
        for sign, lim_var, x in ((1, hv, hx), (-1, lv, lx)):
            if lim_var is not None:
                parts.append((lim_var, F if sign > 0 else -F))
            elif x == 1:   # int_0^1 is the accurate definite form (series for small exponents)
                parts.append((None, sign * f.integral01()))
            elif x != 0:   # F(0) = 0 exactly
                parts.append((None, sign * F(x)))
        v, total_c, total_p = None, None, None
        for pv, x in parts:
            v = self._same_var(v, pv)
            if pv:
                total_p = x if total_p is None else total_p + x
            else:
                total_c = x if total_c is None else total_c + x
        if total_p is None:
            return (None, total_c if total_c is not None else self.basis.scalar(0))
        if total_c is None or self.basis.is_zero(total_c):
            return (v, total_p)
        return (v, total_p + total_c)
