"""The derivation's symbols: scalars, fields, vectors, conjugation, harmonics and field values.

Shared by every step of the symbolic derivation (model -> expansion -> solutions); the rewriting
engine on them (``reduce``, ``integrate``, ``vanishes``) is :mod:`derivation.rewrite`, whose
names are importable from here too.

Conventions:

* ``delta`` = eps^(1/2) orders the expansion; ``c`` is the drag anisotropy of the resistive-force
  law (I - c t t) (the paper has c = 1/2) and stays symbolic.
* ``E`` stands for e^{i omega tau}: a fast-time harmonic n is the coefficient of E^n, conj(E) = 1/E,
  and d/dtau E^n = i n omega E^n.
* Vectors are 3-tuples (x, y, z) of expressions.  The complex amplitude W(T) and its conjugate are
  independent symbols ``W_x, W_y`` / ``Wc_x, Wc_y``; ``dW_x`` ... stand for dW/dT.
* ``varphi`` (eq. phi def text, varphi(1) = 1), its conjugate ``varphic`` and ``ell`` (ell_c,
  eq. lc problem, real) are undefined functions; their derivatives are ordinary ``Derivative``
  nodes, values at points are ``Subs`` nodes (or ``varphi(1)``), nested integrals are explicit
  ``Integral(body, (p, lo, hi))`` nodes.

>>> reduce(fd(varphi, 4, s))
-Fc*Derivative(varphi(s), (s, 2)) - I*omega*varphi(s)
>>> conj(I*W_x*E*varphi(s))
-I*Wc_x*varphic(s)/E
>>> harmonic(d_tau(W_x*E + Wc_x/E), 1)
I*W_x*omega
"""
from __future__ import annotations

import sympy as sp
from sympy import Add, Derivative, Function, I, Integral, Mul, S, Subs, Symbol, expand  # noqa: F401
from sympy.core.function import AppliedUndef

__all__ = [
    "s", "p", "q", "tau", "T", "Fc", "omega", "g", "chi", "c", "delta", "E",
    "W_x", "W_y", "Wc_x", "Wc_y", "dW_x", "dW_y", "dWc_x", "dWc_y",
    "W", "Wc", "dW", "dWc",
    "varphi", "varphic", "ell", "adjoint", "adjointc", "FIELDS", "register_conjugate_pair",
    "register_conjugate_symbols",
    "ex", "ey", "ez", "zero", "dot", "cross", "vadd", "vsub", "vscale", "vexpand", "vmap",
    "is_zero_vector", "conj", "harmonic", "harmonics", "d_tau", "d_T", "d_s", "fd", "reduce",
    "integrate", "vanishes", "w_degree",
]

# --- scalars ---------------------------------------------------------------------------------
s, p, q = sp.symbols("s p q", real=True)
tau, T = sp.symbols("tau T", real=True)
Fc, omega, g, chi = sp.symbols("Fc omega g chi", positive=True)
c = Symbol("c", nonnegative=True)
delta = Symbol("delta", positive=True)
E = Symbol("E")

W_x, W_y, Wc_x, Wc_y = sp.symbols("W_x W_y Wc_x Wc_y")
dW_x, dW_y, dWc_x, dWc_y = sp.symbols("dW_x dW_y dWc_x dWc_y")
W = (W_x, W_y, S.Zero)
Wc = (Wc_x, Wc_y, S.Zero)
dW = (dW_x, dW_y, S.Zero)
dWc = (dWc_x, dWc_y, S.Zero)

# --- fields ----------------------------------------------------------------------------------
varphi = Function("varphi")
varphic = Function("varphic")
ell = Function("ell", real=True)
#: the paper's adjoint eigenfunction phi (eq. adjoint def) and its conjugate (tree fields
#: "adjoint", "adjoint_conj"); the secularity stage derives the problem it must solve
adjoint = Function("adjoint")
adjointc = Function("adjointc")

#: every undefined function the derivation knows about
FIELDS = {varphi, varphic, ell, adjoint, adjointc}

_SYMBOL_CONJ = {I: -I, E: 1 / E, W_x: Wc_x, W_y: Wc_y, Wc_x: W_x, Wc_y: W_y,
                dW_x: dWc_x, dW_y: dWc_y, dWc_x: dW_x, dWc_y: dW_y}
_FUNC_CONJ = {varphi: varphic, varphic: varphi, ell: ell, adjoint: adjointc, adjointc: adjoint}




def register_conjugate_symbols(a, ac):
    """Make ``conj`` swap the scalar symbols ``a`` and ``ac`` (a complex coefficient and its
    conjugate, e.g. the order-1 coefficients inside the next order's forcing).  Idempotent."""
    _SYMBOL_CONJ[a] = ac
    _SYMBOL_CONJ[ac] = a


# --- vectors ---------------------------------------------------------------------------------
ex = (S.One, S.Zero, S.Zero)
ey = (S.Zero, S.One, S.Zero)
ez = (S.Zero, S.Zero, S.One)
zero = (S.Zero, S.Zero, S.Zero)


def dot(a, b):
    """a . b (bilinear, no conjugation: the paper's complex dot product).

    >>> dot(W, Wc)
    W_x*Wc_x + W_y*Wc_y
    """
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    """a x b.

    >>> cross(ez, ex)
    (0, 1, 0)
    """
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def vadd(*vs):
    """Sum of vectors."""
    return tuple(Add(*comps) for comps in zip(*vs))


def vsub(a, b):
    """a - b."""
    return tuple(x - y for x, y in zip(a, b))


def vscale(k, v):
    """Scalar times vector."""
    return tuple(k * x for x in v)


def vmap(fn, v):
    """Apply ``fn`` to each component."""
    return tuple(fn(x) for x in v)


def vexpand(v):
    """Expand each component."""
    return tuple(expand(x) for x in v)


# --- conjugation -----------------------------------------------------------------------------
def conj(expr):
    """Complex conjugate of ``expr`` (the "c.c." map).

    I -> -I, E -> 1/E, W <-> Wc, dW <-> dWc, varphi <-> varphic (and any registered pair);
    real symbols, ell and integration variables unchanged; recurses into Derivative, Integral and
    Subs nodes (whose variables are real).  Vectors (tuples) are conjugated componentwise.

    >>> conj(Integral(varphi(p) * E, (p, 0, s)) + I)
    Integral(varphic(p)/E, (p, 0, s)) - I
    """
    if isinstance(expr, tuple):
        return tuple(conj(x) for x in expr)
    return _conj(sp.sympify(expr))


def _conj(e):
    if e in _SYMBOL_CONJ:
        return _SYMBOL_CONJ[e]
    if e.is_Atom:
        if e.is_number and not e.is_real:
            return sp.conjugate(e)
        return e
    if isinstance(e, AppliedUndef):
        f = _FUNC_CONJ.get(e.func, e.func)
        return f(*[_conj(a) for a in e.args])
    return e.func(*[_conj(a) for a in e.args])


# --- harmonics and time derivatives ----------------------------------------------------------
def harmonics(expr):
    """Dict n -> coefficient of E^n of ``expr`` (a Laurent polynomial in E).

    >>> harmonics(E**2 + 3 + W_x/E) == {2: 1, 0: 3, -1: W_x}
    True
    """
    out = {}
    for term in Add.make_args(expand(expr)):
        coeff, n = term.as_coeff_exponent(E)
        if coeff.has(E) or not n.is_Integer:
            raise ValueError(f"term {term} is not a monomial in E")
        out[int(n)] = out.get(int(n), S.Zero) + coeff
    return out


def harmonic(expr, n):
    """Coefficient of E^n in ``expr`` (componentwise for vectors).

    >>> harmonic(W_x*E + Wc_x/E + 5, -1)
    Wc_x
    """
    if isinstance(expr, tuple):
        return tuple(harmonic(x, n) for x in expr)
    return harmonics(expr).get(n, S.Zero)


def d_tau(expr):
    """Fast-time derivative of an expression in E-form: E^n -> i n omega E^n."""
    if isinstance(expr, tuple):
        return tuple(d_tau(x) for x in expr)
    return I * omega * E * sp.diff(expr, E)


_DW = ((W_x, dW_x), (W_y, dW_y), (Wc_x, dWc_x), (Wc_y, dWc_y))


def d_T(expr):
    """Slow-time derivative of an expression in E-form: W -> dW/dT (chain rule).

    >>> d_T(W_x**2)
    2*W_x*dW_x
    """
    if isinstance(expr, tuple):
        return tuple(d_T(x) for x in expr)
    return Add(*[dw * sp.diff(expr, w) for w, dw in _DW])


def d_s(expr, k=1):
    """k-th arc-length derivative (componentwise for vectors)."""
    if isinstance(expr, tuple):
        return tuple(d_s(x, k) for x in expr)
    return sp.diff(expr, s, k) if k else expr


def w_degree(term):
    """Total degree of a monomial in the amplitude symbols (W, Wc, dW, dWc).

    >>> w_degree(3*W_x*Wc_y**2*E)
    3
    """
    d = 0
    for f in Mul.make_args(term):
        b, e = f.as_base_exp()
        if b in (W_x, W_y, Wc_x, Wc_y, dW_x, dW_y, dWc_x, dWc_y):
            d += int(e)
    return d


# --- field values, ODE reduction, boundary values --------------------------------------------
def fd(f, k, x):
    """k-th derivative of field ``f`` at ``x`` (a symbol, or a number for a boundary value).

    >>> fd(varphi, 1, 1)
    Subs(Derivative(varphi(s), s), s, 1)
    """
    x = sp.sympify(x)
    if k == 0:
        return f(x)
    if isinstance(x, Symbol):
        return Derivative(f(x), (x, k))
    return Subs(Derivative(f(s), (s, k)), s, x)


# the rewriting engine lives in derivation.rewrite; its names stay importable from here
from .rewrite import (_BCS, _ODES, integrate, is_zero_vector, reduce,  # noqa: E402,F401
                      register_conjugate_pair, vanishes)
