"""SymPy expressions <-> integrand trees (the derivation -> numerics interface).

The coefficients of the amplitude equation (eq. amplitude W) are quadratures of products of
the eigenfunction varphi, the adjoint phi, their conjugates and the steady deflection ell_c,
with nested integrals (eqs. alpha beta gamma quad, xi quad). Numerics must not need SymPy, so
each coefficient leaves the derivation as a JSON tree in the format of docs/ARCHITECTURE.md:
``["num","p/q"]``, ``["I"]``, ``["sym",name]``, ``["var",name]``, ``["f",field,k,arg]``,
``["add",...]``, ``["mul",...]``, ``["pow",a,n]``, ``["conj",a]``, ``["int",body,var,lo,hi]``.

The conversion is by function *name* (``varphi``, ``varphic``, ``ell``, ``adjoint``,
``adjointc``), so it does not depend on how the symbol module builds its function classes.
Output is deterministic: the arguments of sums and products are sorted by their JSON text.
"""
from __future__ import annotations

import json

import sympy as sp

#: SymPy function name -> tree field name (docs/ARCHITECTURE.md, "Fields").
FIELDS = {
    "varphi": "varphi",
    "varphic": "varphi_conj",
    "adjoint": "adjoint",
    "adjointc": "adjoint_conj",
    "ell": "ell",
}
FIELD_TO_FUNCTION = {v: k for k, v in FIELDS.items()}

#: Scalar parameters allowed as ``sym`` nodes.
PARAMETERS = ("Fc", "omega", "c")

#: Real integration variables allowed as ``var`` nodes.
VARIABLES = ("s", "p", "q", "r", "u", "v")


class TreeConversionError(ValueError):
    """An expression has a part with no integrand-tree counterpart."""


def _key(node) -> str:
    return json.dumps(node, separators=(",", ":"))


def _num(r: sp.Rational) -> list:
    r = sp.Rational(r)
    return ["num", str(r.p) if r.q == 1 else f"{r.p}/{r.q}"]


def _point(arg) -> list:
    """Tree node of the point a field is evaluated at: a variable or a rational number."""
    if isinstance(arg, sp.Symbol):
        if arg.name not in VARIABLES:
            raise TreeConversionError(f"field evaluated at non-variable symbol {arg}")
        return ["var", arg.name]
    if arg.is_Rational:
        return _num(arg)
    raise TreeConversionError(f"field evaluated at unsupported point {arg!r}")


def _field_node(func_app, k: int, point, extra=None) -> list:
    name = func_app.func.__name__
    table = dict(FIELDS, **(extra or {}).get("fields", {}))
    if name not in table:
        raise TreeConversionError(f"unknown field function {name}")
    if len(func_app.args) != 1:
        raise TreeConversionError(f"field {name} must have one argument")
    return ["f", table[name], int(k), _point(point)]


def _derivative_order(d: sp.Derivative):
    """(function application, order) of a derivative of a field in its own argument."""
    f = d.expr
    if not isinstance(f, sp.core.function.AppliedUndef) or len(f.args) != 1:
        raise TreeConversionError(f"derivative of a non-field {d}")
    (var,) = f.args
    order = 0
    for v, n in d.variable_count:
        if v != var:
            raise TreeConversionError(f"derivative in a variable other than the argument: {d}")
        order += int(n)
    return f, order


def sympy_to_tree(expr, extra=None) -> list:
    """Convert a SymPy expression to an integrand tree.

    >>> s, p = sp.symbols("s p", real=True)
    >>> vp = sp.Function("varphi")
    >>> sympy_to_tree(sp.Integral(vp(p).diff(p)**2, (p, 0, s)))
    ['int', ['pow', ['f', 'varphi', 1, ['var', 'p']], 2], ['var', 'p'], ['num', '0'], ['var', 's']]
    >>> sympy_to_tree(sp.I * sp.Symbol("omega") / 2)
    ['mul', ['I'], ['num', '1/2'], ['sym', 'omega']]

    ``extra``: {"fields": {function name: tree field name}, "symbols": {symbol name: tree}} for
    the fields and symbols a document defines beyond the standard ones (the next order's).
    """
    e = sp.sympify(expr)
    if e.is_Rational:
        return _num(e)
    if e is sp.I:
        return ["I"]
    if isinstance(e, sp.Symbol):
        if extra and e.name in extra.get("symbols", {}):
            return extra["symbols"][e.name]
        if e.name in PARAMETERS:
            return ["sym", e.name]
        if e.name in VARIABLES:
            return ["var", e.name]
        raise TreeConversionError(f"unknown symbol {e.name}")
    if isinstance(e, sp.Number):
        raise TreeConversionError(f"inexact number {e}: the derivation must stay exact")
    if isinstance(e, sp.Add):
        return ["add"] + sorted((sympy_to_tree(a, extra) for a in e.args), key=_key)
    if isinstance(e, sp.Mul):
        args = []
        for a in e.args:
            if a.is_Rational and a.q == 1 and a.p == 1:
                continue
            if a is sp.I or (a.is_Rational):
                args.append(sympy_to_tree(a, extra))
            elif isinstance(a, sp.Mul):
                args.extend(sympy_to_tree(a, extra)[1:])
            else:
                args.append(sympy_to_tree(a, extra))
        # Leading number and I first for readability, the rest sorted.
        consts = sorted((a for a in args if a[0] in ("num", "I")), key=_key)
        rest = sorted((a for a in args if a[0] not in ("num", "I")), key=_key)
        return ["mul"] + consts + rest
    if isinstance(e, sp.Pow):
        base, ex = e.args
        if not (ex.is_Integer):
            raise TreeConversionError(f"non-integer power {e}")
        n = int(ex)
        if n < 0 and any(v.name in VARIABLES for v in base.free_symbols):
            raise TreeConversionError(f"negative power of a non-constant {base}")
        return ["pow", sympy_to_tree(base, extra), n]
    if isinstance(e, sp.core.function.AppliedUndef):
        (arg,) = e.args
        return _field_node(e, 0, arg, extra)
    if isinstance(e, sp.Derivative):
        f, k = _derivative_order(e)
        return _field_node(f, k, f.args[0], extra)
    if isinstance(e, sp.Subs):
        inner, (var,), (pt,) = e.args
        if isinstance(inner, sp.Derivative):
            f, k = _derivative_order(inner)
            if f.args[0] != var:
                raise TreeConversionError(f"Subs of an unsupported form {e}")
            return _field_node(f, k, pt, extra)
        return sympy_to_tree(inner.subs(var, pt), extra)
    if isinstance(e, sp.Integral):
        body = e.function
        limits = list(e.limits)
        # Innermost limit first in SymPy; build from the inside out.
        node = sympy_to_tree(body, extra)
        for lim in limits:
            if len(lim) != 3:
                raise TreeConversionError(f"indefinite integral {e}")
            var, lo, hi = lim
            node = ["int", node, ["var", var.name], sympy_to_tree(lo, extra),
                    sympy_to_tree(hi, extra)]
        return node
    if isinstance(e, sp.conjugate):
        return ["conj", sympy_to_tree(e.args[0], extra)]
    if isinstance(e, sp.im):
        z = e.args[0]
        return sympy_to_tree((z - sp.conjugate(z)) / (2 * sp.I), extra)
    if isinstance(e, sp.re):
        z = e.args[0]
        return sympy_to_tree((z + sp.conjugate(z)) / 2, extra)
    raise TreeConversionError(f"no tree node for {type(e).__name__}: {e}")


def tree_to_sympy(tree, functions=None, symbols=None):
    """Inverse of :func:`sympy_to_tree` (for round-trip tests).

    ``functions`` maps SymPy function names to function classes and ``symbols`` maps names to
    symbols; by default the project's symbols (derivation.symbols) are used when importable,
    else plain real symbols.

    >>> s = sp.Symbol("s", real=True)
    >>> t = ["mul", ["num", "-3/2"], ["f", "varphi", 2, ["num", "1"]]]
    >>> tree_to_sympy(t, functions={"varphi": sp.Function("varphi")}, symbols={"s": s})
    -3*Subs(Derivative(varphi(s), (s, 2)), s, 1)/2
    """
    functions = dict(functions or {})
    symbols = dict(symbols or {})
    _defaults(functions, symbols)

    def sym(name):
        if name not in symbols:
            symbols[name] = sp.Symbol(name, real=True)
        return symbols[name]

    def go(t):
        op = t[0]
        if op == "num":
            return sp.Rational(t[1])
        if op == "I":
            return sp.I
        if op in ("sym", "var"):
            return sym(t[1])
        if op == "add":
            return sp.Add(*[go(a) for a in t[1:]])
        if op == "mul":
            return sp.Mul(*[go(a) for a in t[1:]])
        if op == "pow":
            return sp.Pow(go(t[1]), int(t[2]))
        if op == "conj":
            return sp.conjugate(go(t[1]))
        if op == "f":
            _, field, k, arg = t
            fname = FIELD_TO_FUNCTION[field]
            f = functions.get(fname) or sp.Function(fname)
            if arg[0] == "var":
                v = sym(arg[1])
                return f(v).diff(v, int(k)) if k else f(v)
            pt = go(arg)
            if k == 0:
                return f(pt)
            v = sym("s")
            return sp.Subs(f(v).diff(v, int(k)), v, pt)
        if op == "int":
            _, body, var, lo, hi = t
            return sp.Integral(go(body), (sym(var[1]), go(lo), go(hi)))
        raise TreeConversionError(f"unknown tree op {op!r}")

    return go(tree)


def _defaults(functions, symbols):
    try:
        from . import symbols as S
    except Exception:  # pragma: no cover - only before the symbol module exists
        return
    for name in FIELDS:
        if name not in functions and hasattr(S, name):
            functions[name] = getattr(S, name)
    for name in PARAMETERS + VARIABLES:
        if name not in symbols and hasattr(S, name) and isinstance(getattr(S, name), sp.Symbol):
            symbols[name] = getattr(S, name)


def integrands_document(coefficients: dict, *, problem, drag: str = "c",
                        inputs_sha256: str | None = None, provenance: dict | None = None) -> dict:
    """The ``generated/integrands.json`` document from number-valued SymPy coefficient expressions.

    ``coefficients`` maps names (Lambda, alpha, beta, gamma, xi_par, xi_perp) to SymPy
    expressions with no free variable; each becomes a tree.  ``problem`` (a
    :class:`problem.problems.Problem`) says whether the steady shear's xi_par, xi_perp belong.
    """
    shear = problem.steady_shear
    names = ["Lambda", "alpha", "beta", "gamma"] + (["xi_par", "xi_perp"] if shear else [])
    missing = [n for n in names if n not in coefficients]
    if missing:
        raise ValueError(f"missing coefficients: {missing}")
    doc = {"schema": 1, "drag": drag, "shear": bool(shear),
           "coefficients": {n: sympy_to_tree(coefficients[n]) for n in names}}
    if inputs_sha256 is not None:
        doc["inputs_sha256"] = inputs_sha256
    if provenance is not None:
        doc["provenance"] = provenance
    return doc


def tree_size(tree) -> int:
    """Number of nodes of a tree.

    >>> tree_size(["add", ["num", "1"], ["mul", ["I"], ["sym", "Fc"]]])
    5
    """
    if not isinstance(tree, list) or not tree:
        return 0
    return 1 + sum(tree_size(a) for a in tree[1:] if isinstance(a, list))
