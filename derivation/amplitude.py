"""The amplitude equation from the secularity condition (eqs. amplitude W, amplitude shear).

The fundamental harmonic f2, f3, f4, h of the O(eps^3/2) forcing (eqs. fk def, h forcing) is
projected on the adjoint by the derived secularity condition (:mod:`derivation.secularity`,
eq. solvability). Each component of the condition is a polynomial in the amplitude symbols
W, W*, dW/dT and the parameters chi, g whose coefficients are quadratures. Collecting them:

* dW_j/dT enters as -Lambda dW_j/dT, Lambda = -int_0^1 phi*' varphi ds;
* the cubic terms must have the structure alpha W* (W.W) + beta W (W*.W) (times Lambda); this
  is checked, not assumed: the coefficient of Wc_x W_x^2 must be that of Wc_x W_y^2 plus that of
  W_x W_y Wc_y, and the three other cubic monomials of the same harmonic must vanish;
* chi W_j gives Lambda gamma (the same for j = x, y, no chi cross-terms);
* g^2 W_x in the x component gives -Lambda xi_par, g^2 W_y in the y component -Lambda xi_perp;
  off-diagonal g^2 terms must vanish (they do by the symmetry about the xz plane);
* an amplitude-free monomial (the imposed flow forcing the mode directly: h P for the
  oscillatory shear of ``derivation.scenarios``) gives Lambda kappa in the x component and must
  be absent from the y component (the flow is along e_x): dW/dT = ... + kappa h P e_x.

Then A = eps^(1/2) W, t = T/eps and the problem's own scalings (:mod:`problem.problems`: dF =
eps chi, G = eps^(1/2) g, G_o = eps^(3/2) h, P = Ef = e^(i (Omega - omega) t)) turn eq.
(amplitude W) into eq. (amplitude shear), written in A_x, A_y, Ac_x, Ac_y; its parameters are
checked to be among the problem's amplitude-equation layout.
"""
from __future__ import annotations

import hashlib
from dataclasses import dataclass, field

import sympy as sp

from problem import problems

from . import scenarios, secularity
from .scenarios import Ef, Go, P, detuning, h
from .rewrite import for_problem
from .symbols import W_x, W_y, Wc_x, Wc_y, chi, dW_x, dW_y, dWc_x, dWc_y, g, reduce, s

#: Amplitude-equation symbols of ARCHITECTURE.md (plain names: codegen looks them up by name).
A_x, A_y, Ac_x, Ac_y = sp.symbols("A_x A_y Ac_x Ac_y")
alpha, beta, gamma, xi_par, xi_perp, dF, G = sp.symbols("alpha beta gamma xi_par xi_perp dF G")
#: coefficient of the direct forcing by an imposed oscillatory flow (dA/dt = ... + kappa G_o Ef e_x)
kappa = sp.Symbol("kappa")
eps = sp.Symbol("epsilon", positive=True)
#: the physical parameters' symbols by name (plain dF, G as codegen reads them; a new one is real)
_PARAMETERS = {str(x): x for x in (dF, G, Go, detuning)}

GENERATORS = (W_x, W_y, Wc_x, Wc_y, dW_x, dW_y, dWc_x, dWc_y, chi, g, h, P)
_AMPLITUDES = (W_x, W_y, Wc_x, Wc_y, dW_x, dW_y, dWc_x, dWc_y)
_W = (W_x, W_y)
_Wc = (Wc_x, Wc_y)
_dW = (dW_x, dW_y)


class StructureError(AssertionError):
    """The projected forcing does not have the structure of eq. (amplitude W)."""


@dataclass
class Quadrature:
    """A number-valued coefficient: int_0^1 integrand ds + boundary (SymPy)."""

    integrand: sp.Expr
    boundary: sp.Expr = sp.Integer(0)

    def expr(self):
        return sp.Integral(self.integrand, (s, 0, 1)) + self.boundary

    def __add__(self, other):
        return Quadrature(self.integrand + other.integrand, self.boundary + other.boundary)

    def __neg__(self):
        return Quadrature(-self.integrand, -self.boundary)

    def __sub__(self, other):
        return self + (-other)

    def is_zero(self):
        """Shown to vanish: integrand and boundary reduce to 0 separately, or their sum does.

        False means "not shown symbolically" (numbers decide then: tests use trees.evaluate).
        """
        i = sp.expand(reduce(sp.expand(self.integrand)))
        b = sp.expand(reduce(sp.expand(self.boundary)))
        if i == 0 and b == 0:
            return True
        return sp.expand(reduce(sp.Integral(i, (s, 0, 1))) + b) == 0


def monomials(expr, gens=GENERATORS) -> dict:
    """{monomial in gens: coefficient} of an expression polynomial in ``gens``.

    >>> monomials(3*W_x**2*Wc_y + chi*W_x*s - W_x*chi)
    {W_x*chi: s - 1, W_x**2*Wc_y: 3}
    """
    out = {}
    gens = set(gens)
    for term in sp.Add.make_args(sp.expand(expr)):
        coeff, mono = sp.Integer(1), sp.Integer(1)
        for f in sp.Mul.make_args(term):
            base, _ = f.as_base_exp()
            if base in gens:
                mono *= f
            else:
                if f.has(*gens):
                    raise StructureError(f"factor {f} is not polynomial in the amplitude symbols")
                coeff *= f
        out[mono] = out.get(mono, 0) + coeff
    return {m: c for m, c in sorted(out.items(), key=lambda kv: sp.default_sort_key(kv[0])) if c != 0}


@dataclass
class AmplitudeResult:
    """What the secularity condition gives.

    ``coefficients``: Lambda and Lambda*alpha, ... as :class:`Quadrature` (keys "Lambda",
    "Lambda_alpha", "Lambda_beta", "Lambda_gamma", "mLambda_xi_par" = -Lambda xi_par,
    "mLambda_xi_perp"). ``numbers``: number-valued SymPy expressions of Lambda, alpha, beta,
    gamma, xi_par, xi_perp. ``equation_W``: (dW_x/dT, dW_y/dT) in the coefficient symbols;
    ``equation_A``: eq. (amplitude shear) (dA_x/dt, dA_y/dt).
    """

    coefficients: dict
    numbers: dict
    equation_W: tuple
    equation_A: tuple
    conditions: tuple                     # per component: {monomial: Quadrature}
    checks: dict = field(default_factory=dict)
    shear: bool = True                    # the problem's steady shear acts (xi terms)
    forcing: object = None                # the amplitude-free monomial (h P) kappa multiplies, or None
    problem: object = problems.DEFAULT    # the problem.problems.Problem solved


def project(forcing: dict, sc=None):
    """Secularity condition applied to the forcing, collected by monomial: per component
    {monomial: Quadrature}."""
    sc = secularity.secularity_condition() if sc is None else sc
    out = []
    for integrand, boundary in sc.apply(forcing):
        mi = monomials(integrand)
        mb = monomials(boundary)
        comp = {}
        for m in sorted(set(mi) | set(mb), key=sp.default_sort_key):
            comp[m] = Quadrature(sp.expand(mi.get(m, 0)), sp.expand(mb.get(m, 0)))
        out.append(comp)
    return tuple(out)


def _get(comp, mono):
    return comp.get(mono, Quadrature(sp.Integer(0)))


@for_problem
def amplitude_equation(forcing: dict, problem=problems.DEFAULT, sc=None,
                       verify: bool = True) -> AmplitudeResult:
    """Identify Lambda, alpha, beta, gamma (and xi_par, xi_perp) and build eq. (amplitude shear).

    ``forcing``: {"f2","f3","f4": horizontal 3-vectors, "h": vector} (coefficients of
    e^{i omega tau}) of ``problem`` (a :class:`problem.problems.Problem`); a problem without the
    steady shear expects (and checks) no g.
    """
    shear = problem.steady_shear
    conds = project(forcing, sc)
    cx, cy = conds
    checks = {}

    def require(name, q: Quadrature):
        ok = q.is_zero() if verify else None
        checks[name] = ok
        if verify and not ok:
            raise StructureError(f"structure check failed: {name}")

    lam = -_get(cx, dW_x)
    if verify:
        require("dW_y/dT coefficient equals dW_x/dT coefficient", _get(cy, dW_y) + lam)
        require("no dW_y in x component", _get(cx, dW_y))
        require("no dW_x in y component", _get(cy, dW_x))
    la_alpha = _get(cx, Wc_x * W_y**2)
    la_beta = _get(cx, W_x * W_y * Wc_y)
    la_gamma = _get(cx, chi * W_x)
    if verify:
        require("Wc_x W_x^2 = alpha + beta (x)", _get(cx, Wc_x * W_x**2) - la_alpha - la_beta)
        require("Wc_y W_y^2 = alpha + beta (y)", _get(cy, Wc_y * W_y**2) - la_alpha - la_beta)
        require("Wc_y W_x^2 = alpha (y)", _get(cy, Wc_y * W_x**2) - la_alpha)
        require("W_x W_y Wc_x = beta (y)", _get(cy, W_x * W_y * Wc_x) - la_beta)
        require("chi W_y = gamma (y)", _get(cy, chi * W_y) - la_gamma)
        require("no chi W_y in x component", _get(cx, chi * W_y))
        require("no chi W_x in y component", _get(cy, chi * W_x))
    expected_x = {dW_x, Wc_x * W_y**2, W_x * W_y * Wc_y, Wc_x * W_x**2, chi * W_x}
    expected_y = {dW_y, Wc_y * W_x**2, W_x * W_y * Wc_x, Wc_y * W_y**2, chi * W_y}
    coeffs = {"Lambda": lam, "Lambda_alpha": la_alpha, "Lambda_beta": la_beta, "Lambda_gamma": la_gamma}
    if shear:
        m_xi_par = _get(cx, g**2 * W_x)
        m_xi_perp = _get(cy, g**2 * W_y)
        coeffs["mLambda_xi_par"] = m_xi_par
        coeffs["mLambda_xi_perp"] = m_xi_perp
        if verify:
            require("no g^2 W_y in x component", _get(cx, g**2 * W_y))
            require("no g^2 W_x in y component", _get(cy, g**2 * W_x))
        expected_x |= {g**2 * W_x}
        expected_y |= {g**2 * W_y}
    free = sorted({m for comp in conds for m in comp if not m.has(*_AMPLITUDES)}, key=sp.default_sort_key)
    if len(free) > 1:
        raise StructureError(f"more than one amplitude-free forcing monomial: {free}")
    forcing_mono = free[0] if free else None
    if forcing_mono is not None:
        coeffs["Lambda_kappa"] = _get(cx, forcing_mono)
        if verify:
            require(f"no {forcing_mono} in y component (the flow is along e_x)", _get(cy, forcing_mono))
        expected_x |= {forcing_mono}
        expected_y |= {forcing_mono}
    # Every other monomial must vanish: no other cubic structure, no odd powers of g, ...
    for name, comp, expected in (("x", cx, expected_x), ("y", cy, expected_y)):
        for mono, qd in comp.items():
            if mono not in expected and f"no {mono} in {name} component" not in checks:
                if verify:
                    require(f"no {mono} in {name} component", qd)

    numbers = {"Lambda": lam.expr(),
               "alpha": la_alpha.expr() / lam.expr(),
               "beta": la_beta.expr() / lam.expr(),
               "gamma": la_gamma.expr() / lam.expr()}
    if shear:
        numbers["xi_par"] = -coeffs["mLambda_xi_par"].expr() / lam.expr()
        numbers["xi_perp"] = -coeffs["mLambda_xi_perp"].expr() / lam.expr()
    if forcing_mono is not None:
        numbers["kappa"] = coeffs["Lambda_kappa"].expr() / lam.expr()

    eq_W = _model_equation(_W, _Wc, chi, g, shear, forcing_mono)
    if verify:
        _check_against_projection(conds, coeffs, eq_W, shear)
    eq_A = rescale(eq_W, problem)
    return AmplitudeResult(coefficients=coeffs, numbers=numbers, equation_W=eq_W, equation_A=eq_A,
                           conditions=conds, checks=checks, shear=shear, forcing=forcing_mono,
                           problem=problem)


def _model_equation(Wv, Wcv, chi_, g_, shear, forcing=None):
    """alpha W*(W.W) + beta W (W*.W) + (gamma chi - xi g^2) per component (eq. amplitude W),
    plus kappa * forcing in the x component if an amplitude-free ``forcing`` monomial is given."""
    WW = Wv[0] ** 2 + Wv[1] ** 2
    WcW = Wcv[0] * Wv[0] + Wcv[1] * Wv[1]
    xis = (xi_par, xi_perp)
    out = []
    for j in range(2):
        lin = gamma * chi_ - (xis[j] * g_**2 if shear else 0)
        out.append(alpha * Wcv[j] * WW + beta * Wv[j] * WcW + lin * Wv[j]
                   + (kappa * forcing if forcing is not None and j == 0 else 0))
    return tuple(out)


def _check_against_projection(conds, coeffs, eq_W, shear):
    """The identified equation reproduces every monomial of the projection: Lambda dW/dT =
    Lambda*(model rhs) with Lambda*alpha, ... replaced by their quadratures (symbolic, by key)."""
    rep = {alpha: sp.Symbol("La"), beta: sp.Symbol("Lb"), gamma: sp.Symbol("Lg"),
           xi_par: sp.Symbol("Lxp"), xi_perp: sp.Symbol("Lxq"), kappa: sp.Symbol("Lk")}
    names = {sp.Symbol("La"): "Lambda_alpha", sp.Symbol("Lb"): "Lambda_beta", sp.Symbol("Lg"): "Lambda_gamma",
             sp.Symbol("Lxp"): "mLambda_xi_par", sp.Symbol("Lxq"): "mLambda_xi_perp",
             sp.Symbol("Lk"): "Lambda_kappa"}
    sign = {sp.Symbol("Lxp"): -1, sp.Symbol("Lxq"): -1}
    for j in range(2):
        model = monomials(sp.expand(eq_W[j].xreplace(rep)), GENERATORS + tuple(names))
        rebuilt = {}
        for mono, c in model.items():
            key = [f for f in sp.Mul.make_args(mono) if f in names]
            (sym,) = key
            wmono = mono / sym
            q = coeffs[names[sym]]
            k = c * sign.get(sym, 1)
            rebuilt[wmono] = rebuilt.get(wmono, Quadrature(0)) + Quadrature(k * q.integrand, k * q.boundary)
        got = {m: qd for m, qd in conds[j].items() if m not in _dW}
        for mono in set(got) | set(rebuilt):
            diff = _get(got, mono) - _get(rebuilt, mono)
            if not diff.is_zero():
                raise StructureError(f"monomial {mono} of component {j} not reproduced by eq. (amplitude W)")


def _parameter(name):
    return _PARAMETERS.get(name) or sp.Symbol(name, real=True)


def _power(fraction):
    return sp.Rational(fraction.numerator, fraction.denominator)


def rescaling(problem=problems.DEFAULT) -> dict:
    """{reduced symbol: its physical form}: W = A eps^-1/2 (the amplitude at order 1), the load
    chi = dF eps^-p, each flow's reduced amplitude r = a eps^-p (``eps_power`` p of
    :mod:`problem.problems`) and a harmonic flow's slow phase P = Ef = e^(i (Omega - omega) t).

    >>> rescaling()[g], rescaling()[chi]
    (G/sqrt(epsilon), dF/epsilon)
    """
    a = problem.actuation
    sub = {W_x: A_x / sp.sqrt(eps), W_y: A_y / sp.sqrt(eps), Wc_x: Ac_x / sp.sqrt(eps),
           Wc_y: Ac_y / sp.sqrt(eps),
           sp.Symbol(a.reduced, positive=True): _parameter(a.offset) / eps ** _power(a.eps_power)}
    for f in problem.flows:
        sub[scenarios.reduced(f)] = _parameter(f.parameter) / eps ** _power(f.eps_power)
    if scenarios.harmonic_flow(problem) is not None:
        sub[P] = Ef
    return sub


def rescale(eq_W, problem=problems.DEFAULT):
    """eq. (amplitude W) -> eq. (amplitude shear): W = A eps^-1/2, T = eps t and the problem's
    :func:`rescaling` (chi = dF/eps, g = G eps^-1/2, ...), so dA/dt = eps^(3/2) dW/dT; the result
    must be free of eps, and its parameters among the problem's layout (``complex_parameters``,
    ``real_parameters``).

    >>> rescale((alpha*Wc_x*W_x**2 + gamma*chi*W_x, 0))[0]
    A_x**2*Ac_x*alpha + A_x*dF*gamma
    """
    sub = rescaling(problem)
    allowed = {A_x, A_y, Ac_x, Ac_y} | {sp.Symbol(n) for n in problem.complex_parameters} \
        | {_parameter(n) for n in problem.real_parameters}
    if P in sub:
        allowed.add(Ef)
    out = []
    for e in eq_W:
        r = sp.expand(sp.powsimp(sp.expand(eps ** sp.Rational(3, 2) * sp.sympify(e).xreplace(sub))))
        if r.has(eps):
            raise StructureError(f"rescaled amplitude equation still depends on epsilon: {r}")
        extra = sorted(map(str, r.free_symbols - allowed))
        if extra:
            raise StructureError(f"the amplitude equation of problem {problem.name!r} has "
                                 f"{', '.join(extra)}, not in the problem's layout")
        out.append(r)
    return tuple(out)


def amplitude_document(result: AmplitudeResult, inputs_sha256: str | None = None,
                       provenance: dict | None = None) -> dict:
    """generated/amplitude_equation.json (ARCHITECTURE.md): srepr of dA_x/dt, dA_y/dt.

    sha256 is that of the rhs strings joined by newlines (the canonical content).
    """
    rhs = [sp.srepr(e) for e in result.equation_A]
    params = ["alpha", "beta", "gamma", "xi_par", "xi_perp", "dF", "G"]
    cparams = ["alpha", "beta", "gamma", "xi_par", "xi_perp"]
    doc = {"schema": 1, "variables": ["A_x", "A_y"], "conjugates": ["Ac_x", "Ac_y"],
           "parameters": params, "complex_parameters": cparams, "shear": result.shear,
           "rhs": rhs, "sha256": hashlib.sha256("\n".join(rhs).encode()).hexdigest()}
    if result.forcing is not None:
        # the imposed oscillatory flow: kappa (complex), G_o and the detuning Omega - omega (real);
        # Ef stands for e^(i detuning t), the forcing's phase relative to the mode's e^(i omega t)
        flow = scenarios.harmonic_flow(result.problem)
        params = [p for p in params if result.shear or p not in ("xi_par", "xi_perp", "G")]
        cparams = [p for p in cparams if result.shear or p not in ("xi_par", "xi_perp")]
        doc["parameters"] = params + ["kappa", flow.parameter, flow.detuning]
        doc["complex_parameters"] = cparams + ["kappa"]
        doc["phase_factors"] = {"Ef": {"is": f"exp(I*{flow.detuning}*t)",
                                       flow.detuning: "Omega - omega", "time": "t"}}
    layout = result.problem
    if set(doc["complex_parameters"]) != set(layout.complex_parameters) \
            or set(doc["parameters"]) != set(layout.complex_parameters + layout.real_parameters):
        raise StructureError(f"the derived parameters {doc['parameters']} are not the layout of "
                             f"problem {layout.name!r} (problem/problems.py)")
    if inputs_sha256 is not None:
        doc["inputs_sha256"] = inputs_sha256
    if provenance is not None:
        doc["provenance"] = provenance
    return doc
