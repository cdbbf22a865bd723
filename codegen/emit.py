"""Emit C for the amplitude equation (eq. amplitude shear) from its derived SymPy form.

Input: ``generated/amplitude_equation.json`` (format in docs/ARCHITECTURE.md), the right-hand side
of eq. (amplitude shear) as the derivation produced it, with the conjugates ``Ac_x``, ``Ac_y`` as
independent symbols. Output: one C translation-unit fragment per *scene*

* ``full``       -- the real 4-dimensional system y = (Re A_x, Im A_x, Re A_y, Im A_y);
* ``shear_free`` -- the same with G = 0 (no xi terms; the equation of the shear-free problem);
* ``planar``     -- the invariant subspace A_y = 0 (section 4.2, "Invariance"), y = (Re A_x, Im A_x).

Each fragment defines ``sf_rhs`` (the right-hand side), ``sf_jacobian`` (its exact Jacobian, by
symbolic differentiation), ``sf_linearisation`` (eq. linearised about quasisteady, *derived* by
substituting A = e^(i nu t)(Abar + a) and keeping the part linear in a) and ``sf_steady_residual``
(eq. amplitude steady, the a-independent part of the same substitution). The coefficients are
runtime parameters p = (alpha_r, alpha_i, beta_r, beta_i, gamma_r, gamma_i, xi_par_r, xi_par_i,
xi_perp_r, xi_perp_i, dF, G), so one compiled kernel serves every precision's values, drag law and
(dF, G). Every function is ``static inline`` and the fragment includes nothing, inside an include
guard: besides being spliced into codegen/dop853.c, it can be #included by a C program that calls
any subset of the functions, warning-free under -Wall -Wextra -Werror
(tests/test_codegen_c_only.py).

The srepr strings are parsed by a small whitelist evaluator (no ``eval``): only SymPy number,
symbol and arithmetic constructors are accepted.
"""
from __future__ import annotations

import ast
import hashlib
from dataclasses import dataclass
from pathlib import Path

import sympy as sp
from sympy.printing.c import C99CodePrinter

import artifacts

from .sources import (SCENES, EquationFormatError, emitter_sha256,  # noqa: F401
                      expression_sha256, header_hashes, kernel_path, default_equation,
                      read_equation_document)


#: Parameter vector layout (docs/ARCHITECTURE.md, Kernel API): complex ones as (re, im) pairs.
PARAMETER_LAYOUT = (("alpha", True), ("beta", True), ("gamma", True), ("xi_par", True),
                    ("xi_perp", True), ("dF", False), ("G", False))
NPAR = sum(2 if c else 1 for _, c in PARAMETER_LAYOUT)

#: Names of the real state components in the generated C (Re/Im of A_x, A_y).
STATE_NAMES = ("Ax_r", "Ax_i", "Ay_r", "Ay_i")



# ----------------------------------------------------------------------------------------------
# Restricted srepr parser

_CONSTRUCTORS = {
    "Symbol": sp.Symbol, "Integer": sp.Integer, "Rational": sp.Rational, "Float": sp.Float,
    "Add": sp.Add, "Mul": sp.Mul, "Pow": sp.Pow, "conjugate": sp.conjugate,
}
_CONSTANTS = {"I": sp.I, "ImaginaryUnit": sp.I, "Half": sp.S.Half, "One": sp.S.One,
              "Zero": sp.S.Zero, "NegativeOne": sp.S.NegativeOne}


def parse_srepr(text: str) -> sp.Expr:
    """Rebuild a SymPy expression from its ``srepr`` string, accepting only arithmetic nodes.

    >>> a, x = sp.symbols("alpha A_x")
    >>> parse_srepr(sp.srepr(a * x**2 + sp.Rational(1, 2) * sp.I * x))
    A_x**2*alpha + I*A_x/2
    >>> parse_srepr("__import__('os')")
    Traceback (most recent call last):
    ...
    codegen.sources.EquationFormatError: srepr: call of '__import__' is not allowed
    """
    try:
        tree = ast.parse(text, mode="eval")
    except SyntaxError as exc:
        raise EquationFormatError(f"srepr: not an expression: {exc}") from None

    def ev(node):
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, str, bool, float)):
            return node.value
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
            return -ev(node.operand)
        if isinstance(node, ast.Name):
            if node.id in _CONSTANTS:
                return _CONSTANTS[node.id]
            raise EquationFormatError(f"srepr: name {node.id!r} is not allowed")
        if isinstance(node, ast.Call):
            if not isinstance(node.func, ast.Name) or node.func.id not in _CONSTRUCTORS:
                name = getattr(node.func, "id", ast.dump(node.func))
                raise EquationFormatError(f"srepr: call of {name!r} is not allowed")
            args = [ev(a) for a in node.args]
            kwargs = {k.arg: ev(k.value) for k in node.keywords}
            if node.func.id == "Symbol":
                # assumptions are dropped: symbols are identified by name only
                return sp.Symbol(args[0])
            if node.func.id == "Float":
                return sp.Float(args[0], precision=int(kwargs.get("precision", 53)))
            return _CONSTRUCTORS[node.func.id](*args)
        raise EquationFormatError(f"srepr: unsupported syntax {type(node).__name__}")

    return sp.sympify(ev(tree.body))


# ----------------------------------------------------------------------------------------------
# Loading the equation

@dataclass(frozen=True)
class AmplitudeEquation:
    """The complex right-hand sides (dA_x/dt, dA_y/dt) and the provenance of the file."""
    rhs: tuple            # two SymPy expressions in A_x, A_y, Ac_x, Ac_y and the parameters
    names: dict           # role -> SymPy symbol ("A_x", "Ac_x", ..., "alpha", ..., "G")
    file_sha256: str      # sha256 of the JSON file's bytes
    expression_sha256: str  # sha256 of the two srepr strings (what the C is generated from)
    declared_sha256: str  # the file's own "sha256" field (may be empty)
    path: str


def load_equation(path=None) -> AmplitudeEquation:
    """Read and validate the amplitude-equation JSON (docs/ARCHITECTURE.md)."""
    path = Path(path) if path is not None else default_equation()
    doc = read_equation_document(path)     # layout: keys, types, names, schema
    raw = path.read_bytes()
    expected = [n for n, _ in PARAMETER_LAYOUT]
    rhs = []
    for k, text in enumerate(doc["rhs"]):
        try:
            rhs.append(parse_srepr(text))
        except EquationFormatError as exc:
            raise EquationFormatError(f"{path}: rhs[{k}]: {exc}") from None
        except (TypeError, ValueError, AttributeError, RecursionError, sp.SympifyError) as exc:
            # a whitelisted constructor called with the wrong arguments
            raise EquationFormatError(f"{path}: rhs[{k}]: srepr: {type(exc).__name__}: "
                                      f"{str(exc).splitlines()[0] if str(exc) else ''}") from None
    rhs = tuple(rhs)
    names = {n: sp.Symbol(n) for n in ["A_x", "A_y", "Ac_x", "Ac_y"] + expected}
    allowed = set(names.values())
    for k, e in enumerate(rhs):
        extra = e.free_symbols - allowed
        if extra:
            raise EquationFormatError(
                f"{path}: rhs[{k}] has unknown symbols {sorted(map(str, extra))}")
    expr_sha = hashlib.sha256("\n".join(doc["rhs"]).encode()).hexdigest()
    return AmplitudeEquation(rhs=rhs, names=names, file_sha256=artifacts.sha256_bytes(raw),
                             expression_sha256=expr_sha, declared_sha256=str(doc.get("sha256", "")),
                             path=str(path))


# ----------------------------------------------------------------------------------------------
# Complex -> real lowering (structure-preserving: no expansion of the derivation's form)

def _lower(expr, env):
    """(re, im) of ``expr`` as real SymPy expressions; ``env`` maps each symbol to its (re, im)."""
    if expr.is_Symbol:
        return env[expr]
    if expr is sp.I:
        return sp.S.Zero, sp.S.One
    if expr.is_Number:
        if not expr.is_real:
            raise EquationFormatError(f"unsupported number {expr}")
        return expr, sp.S.Zero
    if isinstance(expr, sp.conjugate):
        r, i = _lower(expr.args[0], env)
        return r, -i
    if expr.is_Add:
        parts = [_lower(a, env) for a in expr.args]
        return sp.Add(*[r for r, _ in parts]), sp.Add(*[i for _, i in parts])
    if expr.is_Mul:
        r, i = sp.S.One, sp.S.Zero
        for a in expr.args:
            ar, ai = _lower(a, env)
            r, i = r * ar - i * ai, r * ai + i * ar
        return r, i
    if expr.is_Pow:
        n = expr.exp
        if not (n.is_Integer):
            raise EquationFormatError(f"non-integer power {expr}")
        br, bi = _lower(expr.base, env)
        if n < 0:
            den = br * br + bi * bi
            br, bi, n = br / den, -bi / den, -n
        r, i = sp.S.One, sp.S.Zero
        for _ in range(int(n)):
            r, i = r * br - i * bi, r * bi + i * br
        return r, i
    raise EquationFormatError(f"unsupported node {expr.func.__name__} in {expr}")


def _real_symbols():
    ys = sp.symbols(" ".join(STATE_NAMES), real=True)
    pars = {}
    for name, cplx in PARAMETER_LAYOUT:
        if cplx:
            pars[name] = (sp.Symbol(name + "_r", real=True), sp.Symbol(name + "_i", real=True))
        else:
            pars[name] = (sp.Symbol(name, real=True), sp.S.Zero)
    return ys, pars


def _param_list(pars):
    out = []
    for name, cplx in PARAMETER_LAYOUT:
        out.append(pars[name][0])
        if cplx:
            out.append(pars[name][1])
    return out


# ----------------------------------------------------------------------------------------------
# Scenes

@dataclass
class SceneSystem:
    """The real system of one scene, ready for printing."""
    scene: str
    dim: int
    state: list           # real state symbols (length dim)
    params: list          # real parameter symbols in the layout order (length NPAR)
    rhs: list             # dim real expressions
    jacobian: sp.Matrix   # dim x dim, d rhs_i / d y_j
    abar: list            # real symbols of Abar (length dim)
    nu: sp.Symbol
    linearisation: sp.Matrix  # dim x dim, eq. linearised about quasisteady
    steady: list          # dim real expressions, eq. amplitude steady (residual)


def canonical_form(expr, eq: AmplitudeEquation):
    """The right-hand side regrouped for cheap evaluation, independent of how it was written:
    expanded; the terms linear in the amplitude collected by amplitude component (so their
    coefficients, e.g. gamma dF - xi_par G^2, depend on the parameters only and are hoisted out of
    the integrator's loop by the compiler); the other terms collected by the complex coefficients
    with each coefficient's polynomial factored (alpha Ac_x (A_x^2 + A_y^2) + ...). Equality with
    the input is checked, not assumed.
    """
    n = eq.names
    amps = [n["A_x"], n["A_y"], n["Ac_x"], n["Ac_y"]]
    cplx = [n[k] for k, c in PARAMETER_LAYOUT if c]
    e = sp.expand(expr)
    by_degree = {}
    for term in sp.Add.make_args(e):
        d = sp.Poly(term, *amps).total_degree() if term != 0 else 0
        by_degree.setdefault(d, []).append(term)
    parts = []
    for d in sorted(by_degree):
        group = sp.Add(*by_degree[d])
        if d == 1:
            lin = sp.collect(group, amps, evaluate=False)
            parts += [a * sp.factor(lin[a]) for a in amps if a in lin]
            if set(lin) - set(amps):
                raise AssertionError("unexpected linear term")
        else:
            groups = sp.collect(group, cplx, evaluate=False)
            parts += [key * sp.factor(groups[key])
                      for key in sorted(groups, key=sp.default_sort_key)]
    out = sp.Add(*parts)
    if sp.expand(out - e) != 0:
        raise AssertionError("regrouping changed the right-hand side")
    return out


def _scene_complex_rhs(eq: AmplitudeEquation, scene: str):
    """The complex equations a scene keeps, with the scene's substitutions made."""
    n = eq.names
    fx, fy = eq.rhs
    if scene == "full":
        return [fx, fy], ["x", "y"]
    if scene == "shear_free":
        return [fx.subs(n["G"], 0), fy.subs(n["G"], 0)], ["x", "y"]
    if scene == "planar":
        sub = {n["A_y"]: 0, n["Ac_y"]: 0}
        if sp.expand(fy.subs(sub)) != 0:
            raise EquationFormatError(
                "dA_y/dt does not vanish on A_y = 0: the planar subspace is not invariant")
        return [fx.subs(sub)], ["x"]
    raise ValueError(f"unknown scene {scene!r}; expected one of {SCENES}")


def build_scene(eq: AmplitudeEquation, scene: str) -> SceneSystem:
    """Lower the complex equation of ``scene`` to real form and derive Jacobian and linearisation."""
    comps, axes = _scene_complex_rhs(eq, scene)
    comps = [canonical_form(c, eq) for c in comps]
    n = eq.names
    ys, pars = _real_symbols()
    dim = 2 * len(axes)
    state = list(ys[:dim])
    env = {n[name]: pars[name] for name, _ in PARAMETER_LAYOUT}
    for k, ax in enumerate(["x", "y"]):
        if ax in axes:
            env[n["A_" + ax]] = (ys[2 * k], ys[2 * k + 1])
            env[n["Ac_" + ax]] = (ys[2 * k], -ys[2 * k + 1])
        else:
            env[n["A_" + ax]] = env[n["Ac_" + ax]] = (sp.S.Zero, sp.S.Zero)
    rhs = []
    for c in comps:
        r, i = _lower(c, env)
        rhs += [r, i]
    jac = sp.Matrix(dim, dim, lambda i, j: sp.diff(rhs[i], state[j]))

    # eq. linearised about quasisteady, derived: A = E (Abar + eps a), conj(A) = (Abar* + eps a*)/E
    # with E = e^(i nu t) (|E| = 1); then da/dt = E^(-1) f(A) - i nu (Abar + eps a).
    E, eps, nu = sp.Symbol("E"), sp.Symbol("eps"), sp.Symbol("nu", real=True)
    Bs = {ax: sp.Symbol("Abar_" + ax) for ax in axes}
    Bcs = {ax: sp.Symbol("Abarc_" + ax) for ax in axes}
    a_s = {ax: sp.Symbol("a_" + ax) for ax in axes}
    acs = {ax: sp.Symbol("ac_" + ax) for ax in axes}
    sub = {}
    for ax in axes:
        sub[n["A_" + ax]] = E * (Bs[ax] + eps * a_s[ax])
        sub[n["Ac_" + ax]] = (Bcs[ax] + eps * acs[ax]) / E
    lin_c, steady_c = [], []
    for ax, c in zip(axes, comps):
        g = sp.expand(c.xreplace(sub) / E)
        if E in g.free_symbols:
            raise EquationFormatError(
                "the equation is not phase equivariant (A -> e^(i phi) A): e^(i nu t) does not "
                "factor out of the substituted right-hand side")
        g = g - sp.I * nu * (Bs[ax] + eps * a_s[ax])
        steady_c.append(g.subs(eps, 0))
        lin_c.append(sp.diff(g, eps).subs(eps, 0))
    abar = list(sp.symbols(" ".join("abar%d" % k for k in range(dim)), real=True))
    avec = list(sp.symbols(" ".join("a%d" % k for k in range(dim)), real=True))
    env2 = {n[name]: pars[name] for name, _ in PARAMETER_LAYOUT}
    env2[nu] = (nu, sp.S.Zero)
    for k, ax in enumerate(axes):
        env2[Bs[ax]] = (abar[2 * k], abar[2 * k + 1])
        env2[Bcs[ax]] = (abar[2 * k], -abar[2 * k + 1])
        env2[a_s[ax]] = (avec[2 * k], avec[2 * k + 1])
        env2[acs[ax]] = (avec[2 * k], -avec[2 * k + 1])
    lin_r, steady_r = [], []
    for c in lin_c:
        r, i = _lower(c, env2)
        lin_r += [sp.expand(r), sp.expand(i)]
    for c in steady_c:
        r, i = _lower(c, env2)
        steady_r += [r, i]
    L = sp.Matrix(dim, dim, lambda i, j: sp.diff(lin_r[i], avec[j]))
    # linear in a: nothing may be left once the a-dependence is taken out
    for i in range(dim):
        rest = sp.expand(lin_r[i] - sum(L[i, j] * avec[j] for j in range(dim)))
        if rest != 0:
            raise EquationFormatError("linearisation is not linear in the perturbation")
    return SceneSystem(scene=scene, dim=dim, state=state, params=_param_list(pars), rhs=rhs,
                       jacobian=jac, abar=abar, nu=nu, linearisation=L, steady=steady_r)


# ----------------------------------------------------------------------------------------------
# C printing

class _Printer(C99CodePrinter):
    """C99 printer that writes small integer powers as products (pow() is not inlined without
    -ffast-math, which is not allowed here)."""

    def _print_Pow(self, expr):
        if expr.exp.is_Integer and 2 <= expr.exp <= 8:
            b = self.parenthesize(expr.base, 100)
            return "(" + "*".join([b] * int(expr.exp)) + ")"
        if expr.exp == -1:
            return "(1.0/%s)" % self.parenthesize(expr.base, 100)
        return super()._print_Pow(expr)

    def _print_Rational(self, expr):
        return "(%d.0/%d.0)" % (expr.p, expr.q)

    def _print_Integer(self, expr):
        return "%d.0" % int(expr) if abs(int(expr)) < 2**53 else super()._print_Integer(expr)


_PRINTER = _Printer()


def _c(expr) -> str:
    return _PRINTER.doprint(expr)


def _function(name, signature, comment, inputs, outputs, dim):
    """C body: named inputs as local constants, CSE temporaries, then the outputs.

    ``inputs``: list of (symbol, C-expression); ``outputs``: list of (C-lvalue, SymPy expression).
    """
    exprs = [e for _, e in outputs]
    repl, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("t"), optimizations="basic")
    used = set().union(*[e.free_symbols for e in reduced], *[e.free_symbols for _, e in repl]) \
        if (reduced or repl) else set()
    lines = [f"/* {comment} */", f"static inline {signature}", "{"]
    for sym, src in inputs:
        if sym in used:
            lines.append(f"    const double {sym} = {src};")
    for sym, e in repl:
        lines.append(f"    const double {sym} = {_c(e)};")
    for (lhs, _), e in zip(outputs, reduced):
        lines.append(f"    {lhs} = {_c(e)};")
    lines.append("}")
    return "\n".join(lines)


def _inputs(system, state_src):
    syms = system.state if state_src == "y" else system.abar
    ins = [(s, f"{state_src}[{k}]") for k, s in enumerate(syms)]
    return ins + [(s, f"p[{k}]") for k, s in enumerate(system.params)]


def emit_scene(eq: AmplitudeEquation, scene: str, command: str = "python -m codegen emit") -> str:
    """The C source (header comment + four functions) of ``scene``."""
    system = build_scene(eq, scene)
    dim = system.dim
    comp = ["Re dA_x/dt", "Im dA_x/dt", "Re dA_y/dt", "Im dA_y/dt"][:dim]
    header = f"""/*
 * Amplitude equation kernel, scene "{scene}" (state dimension {dim}).
 * GENERATED FILE -- DO NOT EDIT. Regenerate with: {command}
 *
 * Source:  {Path(eq.path).name}
 *   expression sha256: {eq.expression_sha256}  (of the two srepr strings)
 *   declared sha256:   {eq.declared_sha256 or '(none)'}
 * Emitter sha256:      {emitter_sha256()}
 *
 * Paper: Schnitzer, shear filament, section 4.2:
 *   eq. (amplitude shear)                 -> sf_rhs, sf_jacobian
 *   eq. (linearised about quasisteady)    -> sf_linearisation (derived: A = e^(i nu t)(Abar + a))
 *   eq. (amplitude steady)                -> sf_steady_residual
 * Scene: {dict(full='the full 4-dimensional system',
               shear_free='G = 0: the shear-free equation (no xi terms; xi_*, G are ignored)',
               planar='the invariant subspace A_y = 0 (2-dimensional)')[scene]}
 * State y = ({', '.join(STATE_NAMES[:dim])}); p = ({', '.join(map(str, system.params))}).
 *
 * Self-contained C99: every function is static inline and nothing is included, so a C program may
 * #include this file and call any subset of the functions (clean under -Wall -Wextra -Werror).
 */"""
    guard = f"SF_KERNEL_{scene.upper()}_C"
    defs = f"""
#ifndef {guard}
#define {guard}

#define SF_SCENE "{scene}"
#define SF_DIM {dim}
#define SF_NPAR {NPAR}
#define SF_SOURCE_SHA256 "{eq.expression_sha256}"
#define SF_EXPRESSION_SHA256 "{eq.expression_sha256}"
"""
    rhs = _function(
        "sf_rhs", "void sf_rhs(const double *restrict y, const double *restrict p, "
        "double *restrict dy)",
        "eq. (amplitude shear): dy = f(y; p)",
        _inputs(system, "y"), [(f"dy[{k}]", e) for k, e in enumerate(system.rhs)], dim)
    rhs = rhs.replace("/* eq. (amplitude shear): dy = f(y; p) */",
                      "/* eq. (amplitude shear): dy = f(y; p), components "
                      + ", ".join(comp) + " */")
    jac = _function(
        "sf_jacobian", "void sf_jacobian(const double *restrict y, const double *restrict p, "
        "double *restrict J)",
        "exact Jacobian of eq. (amplitude shear): J[i*SF_DIM + j] = d f_i / d y_j",
        _inputs(system, "y"),
        [(f"J[{i * dim + j}]", system.jacobian[i, j]) for i in range(dim) for j in range(dim)],
        dim)
    nu_in = []  # nu is the C argument itself
    lin = _function(
        "sf_linearisation", "void sf_linearisation(const double *restrict abar, double nu, "
        "const double *restrict p, double *restrict L)",
        "eq. (linearised about quasisteady): da/dt = L a about A = e^(i nu t) Abar, "
        "L[i*SF_DIM + j]",
        _inputs(system, "abar") + nu_in,
        [(f"L[{i * dim + j}]", system.linearisation[i, j]) for i in range(dim)
         for j in range(dim)], dim)
    steady = _function(
        "sf_steady_residual", "void sf_steady_residual(const double *restrict abar, double nu, "
        "const double *restrict p, double *restrict r)",
        "eq. (amplitude steady): residual of A = e^(i nu t) Abar (zero on a quasi-steady state)",
        _inputs(system, "abar") + nu_in, [(f"r[{k}]", e) for k, e in enumerate(system.steady)],
        dim)
    return "\n".join([header, defs, rhs, "", jac, "", lin, "", steady, "",
                      f"#endif /* {guard} */", ""])


def render(equation=None, out_dir=None, scenes=SCENES, command="python -m codegen emit") -> dict:
    """{path: C text} of ``kernel_<scene>.c`` for each scene, in memory (nothing written)."""
    eq = load_equation(equation)
    out = {}
    for scene in scenes:
        try:
            out[kernel_path(scene, out_dir)] = emit_scene(eq, scene, command=command)
        except EquationFormatError as exc:
            raise EquationFormatError(f"{eq.path}: scene {scene}: {exc}") from None
    return out


def write(rendered: dict) -> list:
    """Write what :func:`render` made, each file atomically (a concurrent reader or writer sees
    the old or the new file whole, never a mix); files whose bytes are unchanged are left alone."""
    for path, text in rendered.items():
        artifacts.write_if_changed(path, text)
    return list(rendered)


def emit(equation=None, out_dir=None, scenes=SCENES, command="python -m codegen emit") -> list:
    """Write ``kernel_<scene>.c`` for each scene (atomically); return the paths written.

    Every scene is emitted before the first file is written, so an equation that fails for one
    scene (e.g. a planar subspace that is not invariant) writes nothing."""
    return write(render(equation, out_dir, scenes, command))
