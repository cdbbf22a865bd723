"""Integrand trees (docs/ARCHITECTURE.md): validate, load/save, build, and evaluate.

A tree is plain JSON: ``["num","p/q"]``, ``["I"]``, ``["sym",name]``, ``["var",name]``,
``["f",field,k,arg]``, ``["add",...]``, ``["mul",...]``, ``["pow",a,n]``, ``["conj",a]``,
``["int",body,var,lo,hi]`` (``var`` either ``"p"`` or ``["var","p"]``).  It is how the symbolic
derivation hands the quadratures of eqs. (alpha beta gamma quad) and (xi quad) to the numerics,
so the numerics evaluate *data*, never code written for particular formulas.

Two evaluations, deliberately independent of each other:

* :class:`Evaluator` (closed form): every field is an :class:`~numerics.expoly.ExpPoly`, so
  each node evaluates exactly to an ExpPoly in one variable (or a number); ``int`` nodes become
  antiderivatives / definite integrals with no quadrature error.
* :class:`PointwiseEvaluator` (mpmath.quad): fields are numbers at points, integrals are
  ``mpmath.quad``; nested integrals with a variable limit are cumulative integrals, chained from
  the nearest point already known so nested quadrature costs one short quad per outer node.

Scope of the closed form: an ``int`` body may depend only on its own variable (the shape of every
nested integral in the appendix); limits are constants or a bare ``["var", name]``.  Anything else
is rejected by :func:`validate` with the path of the offending node.

Building trees readably (used by :mod:`crosscheck.appendix_integrands`):

>>> s, p = var("s"), var("p")
>>> t = integral(V(1, p) ** 2, p, 0, s)
>>> t.tree
['int', ['pow', ['f', 'varphi', 1, ['var', 'p']], 2], ['var', 'p'], ['num', '0'], ['var', 's']]
"""
from __future__ import annotations

import bisect
import json
from fractions import Fraction

from mpmath import mp

from .expoly import Basis, ExpPoly

__all__ = [
    "TreeError", "FIELDS", "SYMBOLS", "COEFFICIENTS", "validate", "validate_document", "load",
    "save", "dumps", "Node", "intern", "Evaluator", "PointwiseEvaluator", "T", "var", "num",
    "sym", "I", "V", "Vc", "P", "Pc", "L", "at", "integral", "conj", "tree_from_python",
]

FIELDS = ("varphi", "varphi_conj", "adjoint", "adjoint_conj", "ell")
SYMBOLS = ("Fc", "omega", "c")
COEFFICIENTS = ("Lambda", "alpha", "beta", "gamma", "xi_par", "xi_perp", "kappa")
_OPS = ("num", "I", "sym", "var", "f", "add", "mul", "pow", "conj", "int")


class TreeError(ValueError):
    """A tree or integrands document that is not in the documented format."""


# ----------------------------------------------------------------------------------------------
# validation
# ----------------------------------------------------------------------------------------------
def _int_var(x, path):
    if isinstance(x, str) and x:
        return x
    if isinstance(x, list) and len(x) == 2 and x[0] == "var" and isinstance(x[1], str) and x[1]:
        return x[1]
    raise TreeError(f"{path}: integration variable must be a name or ['var', name], got {x!r}")


def _is_int(n):
    return isinstance(n, int) and not isinstance(n, bool)


def validate(tree, path="tree"):
    """Check ``tree`` against the format; return its set of free variables.

    Raises :class:`TreeError` naming the path of the first bad node.

    >>> sorted(validate(["mul", ["f", "varphi", 2, ["var", "s"]], ["sym", "Fc"]]))
    ['s']
    >>> validate(["pow", ["var", "s"], -1])
    Traceback (most recent call last):
    ...
    numerics.trees.TreeError: tree: negative power of an expression that depends on ['s']
    """
    if not isinstance(tree, list) or not tree or not isinstance(tree[0], str):
        raise TreeError(f"{path}: a node must be a non-empty list starting with an op name, got {tree!r}")
    op, args = tree[0], tree[1:]
    if op not in _OPS:
        raise TreeError(f"{path}: unknown op {op!r} (known: {', '.join(_OPS)})")

    def need(n):
        if len(args) != n:
            raise TreeError(f"{path}: {op!r} takes {n} argument(s), got {len(args)}")

    if op == "num":
        need(1)
        if not isinstance(args[0], str):
            raise TreeError(f"{path}: num takes an exact rational string like '-3/2', got {args[0]!r}")
        try:
            Fraction(args[0])
        except (ValueError, ZeroDivisionError):
            raise TreeError(f"{path}: not a rational number: {args[0]!r}") from None
        return frozenset()
    if op == "I":
        need(0)
        return frozenset()
    if op == "sym":
        need(1)
        if args[0] not in SYMBOLS:
            raise TreeError(f"{path}: unknown symbol {args[0]!r} (known: {', '.join(SYMBOLS)})")
        return frozenset()
    if op == "var":
        need(1)
        if not isinstance(args[0], str) or not args[0]:
            raise TreeError(f"{path}: var takes a name, got {args[0]!r}")
        return frozenset([args[0]])
    if op == "f":
        need(3)
        field, k, arg = args
        if field not in FIELDS:
            raise TreeError(f"{path}: unknown field {field!r} (known: {', '.join(FIELDS)})")
        if not _is_int(k) or k < 0:
            raise TreeError(f"{path}: derivative order must be an integer >= 0, got {k!r}")
        if not (isinstance(arg, list) and arg and arg[0] in ("var", "num")):
            raise TreeError(f"{path}: a field is evaluated at a var or a num node, got {arg!r}")
        return validate(arg, path + "[3]")
    if op in ("add", "mul"):
        if not args:
            raise TreeError(f"{path}: {op} needs at least one argument")
        free = frozenset()
        for i, a in enumerate(args):
            free |= validate(a, f"{path}[{i + 1}]")
        return free
    if op == "pow":
        need(2)
        free = validate(args[0], path + "[1]")
        if not _is_int(args[1]):
            raise TreeError(f"{path}: pow takes an integer exponent, got {args[1]!r}")
        if args[1] < 0 and free:
            raise TreeError(f"{path}: negative power of an expression that depends on {sorted(free)}")
        return free
    if op == "conj":
        need(1)
        return validate(args[0], path + "[1]")
    # int
    need(4)
    body, v, lo, hi = args
    name = _int_var(v, path + "[2]")
    bfree = validate(body, path + "[1]")
    if bfree - {name}:
        raise TreeError(f"{path}: the integrand of d{name} may depend only on {name}, "
                        f"but depends on {sorted(bfree - {name})}")
    free = frozenset()
    for i, lim in ((3, lo), (4, hi)):
        lfree = validate(lim, f"{path}[{i}]")
        if name in lfree:
            raise TreeError(f"{path}: limit of d{name} depends on {name}")
        if lfree and lim[0] != "var":
            raise TreeError(f"{path}[{i}]: a variable limit must be a bare ['var', name]")
        free |= lfree
    return free


def validate_document(doc, where="integrands"):
    """Check an integrands document (``generated/integrands.json`` layout); return it."""
    if not isinstance(doc, dict):
        raise TreeError(f"{where}: expected a JSON object")
    if doc.get("schema") != 1:
        raise TreeError(f"{where}: schema must be 1, got {doc.get('schema')!r}")
    coefs = doc.get("coefficients")
    if not isinstance(coefs, dict) or not coefs:
        raise TreeError(f"{where}: 'coefficients' must be a non-empty object")
    for name, tree in coefs.items():
        if name not in COEFFICIENTS:
            raise TreeError(f"{where}: unknown coefficient {name!r} (known: {', '.join(COEFFICIENTS)})")
        free = validate(tree, f"{where}.coefficients.{name}")
        if free:
            raise TreeError(f"{where}.coefficients.{name}: must be a number, but depends on {sorted(free)}")
    drag = doc.get("drag", "1/2")
    if drag != "c":
        try:
            Fraction(str(drag))
        except (ValueError, ZeroDivisionError):
            raise TreeError(f"{where}: drag must be 'c' or a rational string, got {drag!r}") from None
    if not isinstance(doc.get("shear", True), bool):
        raise TreeError(f"{where}: shear must be true or false")
    return doc


def dumps(doc) -> str:
    """Deterministic JSON text of a document (what is hashed and written)."""
    return json.dumps(doc, indent=1, sort_keys=True) + "\n"


def load(path):
    """Read and validate an integrands document; TreeError with the file name if it is bad."""
    try:
        with open(path, encoding="utf-8") as f:
            doc = json.load(f)
    except json.JSONDecodeError as exc:
        raise TreeError(f"{path}: not valid JSON ({exc})") from None
    return validate_document(doc, str(path))


def save(path, doc):
    """Validate and write a document atomically."""
    from artifacts import atomic_write_text
    validate_document(doc)
    atomic_write_text(path, dumps(doc))


# ----------------------------------------------------------------------------------------------
# hash-consed DAG: equal subtrees (Lambda inside every coefficient, repeated field factors) are
# one node, so each is evaluated once per precision
# ----------------------------------------------------------------------------------------------
class Node:
    """An interned tree node: ``op``, ``args`` (Nodes or atoms), ``free`` variables, ``uid``."""
    __slots__ = ("op", "args", "free", "uid", "key")

    def __repr__(self):
        return "Node(%s #%d)" % (self.op, self.uid)


def intern(tree, table):
    """The unique :class:`Node` for ``tree`` in ``table`` (a dict; share it across trees)."""
    op = tree[0]
    if op == "int":
        body, v, lo, hi = tree[1:]
        args = (intern(body, table), _int_var(v, "int"), intern(lo, table), intern(hi, table))
    elif op in ("add", "mul", "conj"):
        args = tuple(intern(a, table) for a in tree[1:])
    elif op == "pow":
        args = (intern(tree[1], table), tree[2])
    elif op == "f":
        args = (tree[1], tree[2], intern(tree[3], table))
    elif op == "num":
        args = (Fraction(tree[1]),)
    else:
        args = tuple(tree[1:])
    key = (op,) + tuple(a.uid if isinstance(a, Node) else a for a in args)
    node = table.get(key)
    if node is None:
        node = Node()
        node.op, node.args, node.key, node.uid = op, args, key, len(table)
        if op == "var":
            node.free = frozenset(args)
        elif op == "int":
            node.free = args[2].free | args[3].free
        else:
            node.free = frozenset().union(*(a.free for a in args if isinstance(a, Node)))
        table[key] = node
    return node


def fields_used(nodes):
    """{field name: highest derivative order} over the DAGs rooted at ``nodes``."""
    out, seen, stack = {}, set(), list(nodes)
    while stack:
        n = stack.pop()
        if n.uid in seen:
            continue
        seen.add(n.uid)
        if n.op == "f":
            out[n.args[0]] = max(out.get(n.args[0], 0), n.args[1])
        stack.extend(a for a in n.args if isinstance(a, Node))
    return out


_rational = Basis.rational   # an exact Fraction at the mpmath precision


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
        return (name, ExpPoly.monomial(self.basis, 1, 1))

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
            f = ExpPoly.constant(self.basis, f)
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


# ----------------------------------------------------------------------------------------------
# pointwise evaluation with mpmath.quad (the independent route)
# ----------------------------------------------------------------------------------------------
class PointwiseEvaluator:
    """Evaluate trees with fields as point functions and integrals by ``mpmath.quad``.

    ``fields``: name -> function (s, k) -> k-th derivative at s.  A ``*_conj`` field missing from
    ``fields`` is the conjugate of its partner (s is real).  Integrals with constant limits use
    ``method`` (default Gauss-Legendre) on the whole interval; an integral with a variable limit,
    F(u) = int_a^u g, is evaluated as F(x) + quad(g, [x, u]) from the nearest point x at which F
    is already known, so each outer quadrature node costs one short inner quadrature.
    ``calls`` counts integrand evaluations.

    >>> with mp.workdps(20):
    ...     pe = PointwiseEvaluator({"Fc": 1, "omega": 1, "c": 0.5},
    ...                             {"varphi": lambda s, k: mp.exp(s)})
    ...     s, p = var("s"), var("p")
    ...     mp.nstr(pe.value(integral(integral(V(0, p), p, 0, s), s, 0, 1).tree), 15)  # e - 2
    '0.718281828459045'
    """

    def __init__(self, symbols, fields, method="gauss-legendre"):
        self.symbols = symbols
        self.fields = dict(fields)
        self.method = method
        self.table = {}
        self.memo = {}
        self.chains = {}
        self.calls = 0

    def field(self, name, k, x):
        f = self.fields.get(name)
        if f is None:
            if name.endswith("_conj") and name[:-5] in self.fields:
                return mp.conj(self.fields[name[:-5]](x, k))
            raise TreeError(f"field {name!r} is needed but was not provided")
        return f(x, k)

    def value(self, tree):
        node = tree if isinstance(tree, Node) else intern(tree, self.table)
        return self._at(node, {})

    def _at(self, n, env):
        if not n.free:
            hit = self.memo.get(n.uid)
            if hit is not None:
                return hit
        op, a = n.op, n.args
        if op == "num":
            out = _rational(a[0])
        elif op == "I":
            out = mp.mpc(0, 1)
        elif op == "sym":
            out = self.symbols[a[0]]
        elif op == "var":
            out = env[a[0]]
        elif op == "f":
            out = self.field(a[0], a[1], self._at(a[2], env))
        elif op == "add":
            out = mp.fsum(self._at(x, env) for x in a)
        elif op == "mul":
            out = mp.fprod(self._at(x, env) for x in a)
        elif op == "pow":
            out = self._at(a[0], env) ** a[1]
        elif op == "conj":
            out = mp.conj(self._at(a[0], env))
        else:
            out = self._integral(n, env)
        if not n.free:
            self.memo[n.uid] = out
        return out

    def _integrand(self, body, name):
        def g(x):
            self.calls += 1
            return self._at(body, {name: x})
        return g

    def _integral(self, n, env):
        body, name, lo, hi = n.args
        g = self._integrand(body, name)
        a, b = self._at(lo, env), self._at(hi, env)
        if not n.free:
            return mp.quad(g, [a, b], method=self.method)
        # variable limit(s): cumulative integral C(u) = int_0^u g, chained between known points
        return self._cumulative(n.uid, g, b) - self._cumulative(n.uid, g, a)

    def _cumulative(self, uid, g, u):
        xs, cs = self.chains.setdefault(uid, ([mp.mpf(0)], [mp.mpf(0)]))
        i = bisect.bisect_left(xs, u)
        if i < len(xs) and xs[i] == u:
            return cs[i]
        j = min((j for j in (i - 1, i) if 0 <= j < len(xs)), key=lambda j: abs(xs[j] - u))
        val = cs[j] + mp.quad(g, [xs[j], u], method=self.method)
        xs.insert(i, u)
        cs.insert(i, val)
        return val


# ----------------------------------------------------------------------------------------------
# builder DSL
# ----------------------------------------------------------------------------------------------
def _node(x):
    if isinstance(x, T):
        return x.tree
    if isinstance(x, bool):
        raise TypeError("a boolean is not a tree")
    if isinstance(x, (int, Fraction)):
        return ["num", str(Fraction(x))]
    raise TypeError(f"cannot make a tree from {x!r} (use num('p/q'), I, sym(...))")


class T:
    """A tree with Python operators: ``+ - * / **`` build add/mul/pow nodes (flattened)."""
    __slots__ = ("tree",)

    def __init__(self, tree):
        self.tree = tree

    def _nary(self, op, other, swap=False):
        a, b = (_node(other), self.tree) if swap else (self.tree, _node(other))
        args = []
        for x in (a, b):
            args.extend(x[1:] if x[0] == op else [x])
        return T([op] + args)

    def __add__(self, o):
        return self._nary("add", o)

    def __radd__(self, o):
        return self._nary("add", o, swap=True)

    def __neg__(self):
        return T(["mul", ["num", "-1"]] + (self.tree[1:] if self.tree[0] == "mul" else [self.tree]))

    def __sub__(self, o):
        return self + (-_wrap(o))

    def __rsub__(self, o):
        return _wrap(o) + (-self)

    def __mul__(self, o):
        return self._nary("mul", o)

    def __rmul__(self, o):
        return self._nary("mul", o, swap=True)

    def __truediv__(self, o):
        if isinstance(o, (int, Fraction)) and not isinstance(o, bool):
            return self * T(["num", str(1 / Fraction(o))])
        return self * T(["pow", _node(o), -1])

    def __pow__(self, n):
        return T(["pow", self.tree, int(n)])

    def __repr__(self):
        return "T(%s)" % json.dumps(self.tree)


def _wrap(x):
    return x if isinstance(x, T) else T(_node(x))


def var(name):
    """A real variable node."""
    return T(["var", name])


def num(x):
    """An exact rational: num(3), num('-3/2'), num(Fraction(1, 2))."""
    return T(["num", str(Fraction(x))])


def sym(name):
    """A scalar parameter: 'Fc', 'omega' or 'c'."""
    return T(["sym", name])


I = T(["I"])


def _point(x):
    if isinstance(x, T):
        return x.tree
    return ["num", str(Fraction(x))]


def at(field, k, x):
    """k-th derivative of ``field`` at x (a var T or a number, e.g. 1 for a tip value)."""
    return T(["f", field, int(k), _point(x)])


def V(k, x):
    """varphi^(k)(x)."""
    return at("varphi", k, x)


def Vc(k, x):
    """conj(varphi)^(k)(x)."""
    return at("varphi_conj", k, x)


def P(k, x):
    """phi^(k)(x), the adjoint."""
    return at("adjoint", k, x)


def Pc(k, x):
    """conj(phi)^(k)(x)."""
    return at("adjoint_conj", k, x)


def L(k, x):
    """ell_c^(k)(x)."""
    return at("ell", k, x)


def conj(x):
    """Complex conjugate node."""
    return T(["conj", _node(x)])


def integral(body, v, lo, hi):
    """int_lo^hi body d(v); v a var T, lo/hi numbers or var Ts."""
    return T(["int", _node(body), v.tree, _point(lo), _point(hi)])


def tree_from_python(x):
    """Plain JSON tree of a builder expression (or a number)."""
    return _node(x)
