"""Integrand trees (docs/ARCHITECTURE.md): the format: validate, load/save, and the interned DAG.

A tree is plain JSON: ``["num","p/q"]``, ``["I"]``, ``["sym",name]``, ``["var",name]``,
``["f",field,k,arg]``, ``["add",...]``, ``["mul",...]``, ``["pow",a,n]``, ``["conj",a]``,
``["int",body,var,lo,hi]`` (``var`` either ``"p"`` or ``["var","p"]``).  It is how the symbolic
derivation hands the quadratures of eqs. (alpha beta gamma quad) and (xi quad) to the numerics,
so the numerics evaluate *data*, never code written for particular formulas.

Two evaluations, deliberately independent of each other (each in its own module, both names
importable from here):

* :class:`Evaluator` (closed form, :mod:`numerics.tree_closed`): every field is an
  :class:`~numerics.expoly.ExpPoly`, so each node evaluates exactly to an ExpPoly in one
  variable (or a number); ``int`` nodes become antiderivatives / definite integrals with no
  quadrature error.
* :class:`PointwiseEvaluator` (mpmath.quad, :mod:`numerics.tree_quad`): fields are numbers at
  points, integrals are ``mpmath.quad``; nested integrals with a variable limit are cumulative
  integrals, chained from the nearest point already known so nested quadrature costs one short
  quad per outer node.

Scope of the closed form: an ``int`` body may depend only on its own variable (the shape of every
nested integral in the appendix); limits are constants or a bare ``["var", name]``.  Anything else
is rejected by :func:`validate` with the path of the offending node.

Building trees readably (:mod:`numerics.tree_build`, used by :mod:`crosscheck.appendix_integrands`):

>>> s, p = var("s"), var("p")
>>> t = integral(V(1, p) ** 2, p, 0, s)
>>> t.tree
['int', ['pow', ['f', 'varphi', 1, ['var', 'p']], 2], ['var', 'p'], ['num', '0'], ['var', 's']]
"""
from __future__ import annotations

import json
from fractions import Fraction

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


def validate(tree, path="tree", fields=FIELDS, symbols=SYMBOLS):
    """Check ``tree`` against the format; return its set of free variables.

    Raises :class:`TreeError` naming the path of the first bad node.  ``fields``/``symbols``:
    the names allowed (a next-order document adds its u3 fields and order-1 coefficients).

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
        if args[0] not in symbols:
            raise TreeError(f"{path}: unknown symbol {args[0]!r} (known: {', '.join(symbols)})")
        return frozenset()
    if op == "var":
        need(1)
        if not isinstance(args[0], str) or not args[0]:
            raise TreeError(f"{path}: var takes a name, got {args[0]!r}")
        return frozenset([args[0]])
    if op == "f":
        need(3)
        field, k, arg = args
        if field not in fields:
            raise TreeError(f"{path}: unknown field {field!r} (known: {', '.join(fields)})")
        if not _is_int(k) or k < 0:
            raise TreeError(f"{path}: derivative order must be an integer >= 0, got {k!r}")
        if not (isinstance(arg, list) and arg and arg[0] in ("var", "num")):
            raise TreeError(f"{path}: a field is evaluated at a var or a num node, got {arg!r}")
        return validate(arg, path + "[3]", fields, symbols)
    if op in ("add", "mul"):
        if not args:
            raise TreeError(f"{path}: {op} needs at least one argument")
        free = frozenset()
        for i, a in enumerate(args):
            free |= validate(a, f"{path}[{i + 1}]", fields, symbols)
        return free
    if op == "pow":
        need(2)
        free = validate(args[0], path + "[1]", fields, symbols)
        if not _is_int(args[1]):
            raise TreeError(f"{path}: pow takes an integer exponent, got {args[1]!r}")
        if args[1] < 0 and free:
            raise TreeError(f"{path}: negative power of an expression that depends on {sorted(free)}")
        return free
    if op == "conj":
        need(1)
        return validate(args[0], path + "[1]", fields, symbols)
    # int
    need(4)
    body, v, lo, hi = args
    name = _int_var(v, path + "[2]")
    bfree = validate(body, path + "[1]", fields, symbols)
    if bfree - {name}:
        raise TreeError(f"{path}: the integrand of d{name} may depend only on {name}, "
                        f"but depends on {sorted(bfree - {name})}")
    free = frozenset()
    for i, lim in ((3, lo), (4, hi)):
        lfree = validate(lim, f"{path}[{i}]", fields, symbols)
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
    # a next-order document declares its own fields (u3_k, and their conjugates) and the
    # order-1 coefficients it uses as symbols, and gains the new coefficients
    known_fields, known_symbols, known_coefs = FIELDS, SYMBOLS, COEFFICIENTS
    if "fields" in doc or "symbols" in doc:
        extra_f, extra_s = doc.get("fields", {}), doc.get("symbols", {})
        if not isinstance(extra_f, dict) or not isinstance(extra_s, dict):
            raise TreeError(f"{where}: 'fields' and 'symbols' must be objects")
        known_fields = FIELDS + tuple(n for f in extra_f for n in (f, f + "_conj"))
        known_symbols = SYMBOLS + tuple(extra_s)
        from problem.problems import ORDER2_COEFFICIENTS
        known_coefs = COEFFICIENTS + ORDER2_COEFFICIENTS
        for fname, fd in extra_f.items():
            at = f"{where}.fields.{fname}"
            if not isinstance(fd, dict) or not {"harmonic", "ode", "source", "conditions"} <= set(fd):
                raise TreeError(f"{at}: a field needs harmonic, ode, source and conditions")
            for k, t in fd["ode"]:
                if validate(t, f"{at}.ode", FIELDS, known_symbols):
                    raise TreeError(f"{at}.ode: coefficients must be numbers")
            if validate(fd["source"], f"{at}.source", FIELDS, known_symbols) - {"s"}:
                raise TreeError(f"{at}.source: may depend on s only")
            for k, pt, t in fd["conditions"]:
                if validate(t, f"{at}.conditions", FIELDS, known_symbols):
                    raise TreeError(f"{at}.conditions: values must be numbers")
        for label, t in doc.get("checks", {}).items():
            if validate(t, f"{where}.checks.{label}", known_fields, known_symbols):
                raise TreeError(f"{where}.checks.{label}: must be a number")
    for name, tree in coefs.items():
        if name not in known_coefs:
            raise TreeError(f"{where}: unknown coefficient {name!r} (known: {', '.join(known_coefs)})")
        free = validate(tree, f"{where}.coefficients.{name}", known_fields, known_symbols)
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


# the evaluators and the builder live in their own modules; their names stay importable here
from .tree_build import I, L, P, Pc, T, V, Vc, at, conj, integral, num, sym, tree_from_python, var  # noqa: E402,F401
from .tree_closed import Evaluator  # noqa: E402,F401
from .tree_quad import PointwiseEvaluator  # noqa: E402,F401
