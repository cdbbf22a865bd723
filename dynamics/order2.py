"""The corrected amplitude equation (order 2, dA/dt to O(eps^5/2)): its thresholds, relative equilibria and tip orbits.

The equation (generated/amplitude_equation_order2.json, ``problem.problems.get("steady-shear")
.with_order(2)``) is eq. (amplitude shear) plus the sixteen coefficients of
``problem.problems.ORDER2_COEFFICIENTS`` (their monomials: ``derivation.next_order.
model_equation``).  Along e_x (e_y: par -> perp) its linear part is

    L_par(dF, G) = gamma dF - xi_par G^2 + gamma2 dF^2 + eta_par dF G^2 + zeta_par G^4,

and along a beating direction its cubic and quintic parts are C |A|^2 A, R |A|^4 A with

    C_par = alpha + beta + dF (alpha2 + beta2) + G^2 mu_par_1,   R = rho1 + rho2 + rho3.

* **Hopf curves** (:func:`hopf_series`): Re L = 0 solved as a series dF = a G^2 + b G^4 + O(G^6),
  a = Re xi / Re gamma (eq. thresholds), b = -(Re gamma2 a^2 + Re eta a + Re zeta) / Re gamma.
* **Whirling threshold** dF_W = w1 G^2 + w2 G^4 (:func:`whirling_series`): transverse beating A =
  B e^(i nu t) e_y loses stability to elliptical whirling where the out-of-plane perturbation
  a e^(i nu t) e_x, da/dt = (P - i nu) a + Q a*, has a zero eigenvalue: q = |P - i nu|^2 - |Q|^2
  = 0 with P = L_par + (beta + dF beta2 + G^2 mu_par_2) B^2 + (rho1 + rho3) B^4 and Q = (alpha +
  dF alpha2 + G^2 mu_par_3) B^2 + rho2 B^4.  In the variables of Sec. 4.2 (dF = lambda G^2, A =
  G a, e = G^2) q / G^4 is a function of (lambda, e) whose e = 0 root is the order-1 dF_W / G^2
  (eq. threshold W); w2 = -q_e / q_lambda there, by forward differentiation (:class:`Jet`) in
  the same interval arithmetic as the order-1 thresholds.
* **Relative equilibria** A(t) = e^(i nu t) Abar (:func:`states_at`): each order-1 state of
  ``dynamics.states.states_at`` continued in s from 0 to 1 with the new coefficients scaled by
  s, by Newton's method on the order-2 kernel's steady residual (one phase pinned); at G = 0
  circular whirling and planar beating also in closed form (:func:`free_states`), real
  quadratics in |A|^2.
* **Tip orbit** (:func:`tip_orbit`): with the normalisation of the order-2 derivation the tip's
  fundamental harmonic is exactly A e^(i phi) + c.c.; the O(eps^3/2) harmonics n = 0, 2, 3 of
  the tip displacement ("tip" of the coefficients file, monomials of (W, W*, chi, g) in which
  W, chi, g are replaced by A, dF, G: the eps powers cancel) add T_0 + sum_n (T_n e^(i n phi) +
  c.c.), phi = Omega t the orbit's phase.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path
from types import SimpleNamespace

import numpy as np
from mpmath import mp

from problem import problems as _problems

from . import closed_forms as cf
from .coefficients import COMPLEX_NAMES, Coefficients, Value

__all__ = ["PROBLEM", "NEW", "NAMES", "coefficients_path", "load", "with_zero_corrections",
           "linear", "hopf_series", "whirling_series", "verified_thresholds", "free_states",
           "states_at", "tip_terms", "tip_orbit", "Jet"]

PROBLEM = _problems.get("steady-shear").with_order(2)
#: the coefficients order 2 adds, in the kernel's order
NEW = _problems.ORDER2_COEFFICIENTS
#: every complex coefficient of the corrected equation (the kernel's layout)
NAMES = tuple(PROBLEM.complex_parameters)


def coefficients_path() -> Path:
    """generated/coefficients_order2.json (the numerics stage's order-2 output)."""
    import artifacts
    return artifacts.GENERATED / PROBLEM.file_name("coefficients", "json")


@dataclass(frozen=True)
class Order2:
    """The corrected equation's coefficients: ``c`` a :class:`~dynamics.coefficients.
    Coefficients` holding all of :data:`NAMES` (``c.values[name]``), and ``tip`` the O(eps^3/2)
    tip displacement [(harmonic, component 0/1, exponents of (W_x, W_y, Wc_x, Wc_y, chi, g),
    complex coefficient)]."""
    c: Coefficients
    tip: tuple = ()

    def __getattr__(self, name):
        if name in NAMES:
            return self.c.values[name].complex()
        raise AttributeError(name)


_GENERATORS = ("W_x", "W_y", "Wc_x", "Wc_y", "chi", "g")


def _exponents(monomial: str) -> tuple:
    """Exponents of (W_x, W_y, Wc_x, Wc_y, chi, g) in a monomial written as SymPy prints it.

    >>> _exponents("W_x**2*Wc_y*g")
    (2, 0, 0, 1, 0, 1)
    """
    out = dict.fromkeys(_GENERATORS, 0)
    for factor in monomial.replace("**", "^").split("*"):
        name, _, power = factor.partition("^")
        if name not in out:
            raise ValueError(f"monomial {monomial!r}: unknown factor {name!r}")
        out[name] += int(power or 1)
    return tuple(out[g] for g in _GENERATORS)


def _tip_entries(doc) -> tuple:
    """The "tip" list of a coefficients document as :attr:`Order2.tip` rows."""
    rows = []
    for e in doc.get("tip") or []:
        if "re" not in e:
            raise ValueError(f"tip entry without a value: {e!r}")
        rows.append((int(e["harmonic"]), "xy".index(e["component"]), _exponents(e["monomial"]),
                     complex(float(e["re"]), float(e.get("im") or 0.0))))
    return tuple(rows)


def load(path=None) -> Order2:
    """The order-2 coefficients file (default :func:`coefficients_path`) with every name of
    :data:`NAMES` verified; FileNotFoundError / ValueError say what is missing."""
    import json

    from .coefficients import from_dict
    path = Path(path) if path is not None else coefficients_path()
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no order-2 coefficients; run `python -m numerics "
                                "coefficients --order 2` first")
    doc = json.loads(path.read_text())
    c = from_dict(doc, source=str(path))
    missing = [n for n in NAMES if n not in c.values]
    if missing:
        raise ValueError(f"{path}: no verified value of {', '.join(missing)}")
    return Order2(c, _tip_entries(doc))


def with_zero_corrections(c: Coefficients, digits=None) -> Order2:
    """Order-1 coefficients ``c`` with the sixteen new ones exactly 0 and no tip correction:
    the corrected equation that must reproduce order 1 in every answer."""
    d = digits or min(c.values[n].digits for n in COMPLEX_NAMES)
    values = dict(c.values)
    values.update({n: Value("0", "0", d, {"two_precisions": d}) for n in NEW})
    return Order2(replace(c, values=values), ())


# ---------------------------------------------------------------------------------------------
# arithmetic generic over number types (doubles, mpf, intervals, jets)
# ---------------------------------------------------------------------------------------------
class Cx:
    """A complex number as a (re, im) pair of any real type with +, -, *."""

    def __init__(self, re, im=0):
        self.re, self.im = re, im

    def __add__(self, o):
        o = _cx(o)
        return Cx(_add(self.re, o.re), _add(self.im, o.im))

    __radd__ = __add__

    def __sub__(self, o):
        o = _cx(o)
        return Cx(_add(self.re, -1 * o.re), _add(self.im, -1 * o.im))

    def __mul__(self, o):
        if not isinstance(o, Cx):
            return Cx(_mul(self.re, o), _mul(self.im, o))
        return Cx(_add(_mul(self.re, o.re), -1 * _mul(self.im, o.im)),
                  _add(_mul(self.re, o.im), _mul(self.im, o.re)))

    __rmul__ = __mul__

    def abs2(self):
        return _add(_mul(self.re, self.re), _mul(self.im, self.im))


def _add(a, b):
    # a Jet is kept on the left: other number types (mpmath intervals) do not know it
    return b + a if isinstance(b, Jet) and not isinstance(a, Jet) else a + b


def _mul(a, b):
    return b * a if isinstance(b, Jet) and not isinstance(a, Jet) else a * b


def _cx(x):
    return x if isinstance(x, Cx) else Cx(x, 0 * x if not isinstance(x, (int, float)) else 0)


class Jet:
    """A real number with its first derivatives in two variables (lambda, e): v + dl dlambda +
    de de, exact to first order (forward differentiation); entries of any real type.

    >>> x = Jet(2.0, 1.0, 0.0); y = Jet(3.0, 0.0, 1.0)
    >>> z = x * y / (x + 1)
    >>> z.v, z.dl, z.de
    (2.0, 0.3333333333333333, 0.6666666666666666)
    """

    def __init__(self, v, dl=0, de=0):
        self.v, self.dl, self.de = v, dl, de

    def __add__(self, o):
        if isinstance(o, Jet):
            return Jet(self.v + o.v, self.dl + o.dl, self.de + o.de)
        return Jet(self.v + o, self.dl, self.de)

    __radd__ = __add__

    def __neg__(self):
        return Jet(-1 * self.v, -1 * self.dl, -1 * self.de)

    def __sub__(self, o):
        return self + (-o)

    def __rsub__(self, o):
        return (-self) + o

    def __mul__(self, o):
        if isinstance(o, Jet):
            return Jet(self.v * o.v, self.dl * o.v + self.v * o.dl, self.de * o.v + self.v * o.de)
        return Jet(self.v * o, self.dl * o, self.de * o)

    __rmul__ = __mul__

    def __truediv__(self, o):
        if isinstance(o, Jet):
            inv = 1 / o.v
            return Jet(self.v * inv, (self.dl - self.v * inv * o.dl) * inv,
                       (self.de - self.v * inv * o.de) * inv)
        return Jet(self.v / o, self.dl / o, self.de / o)


def _z(c, name):
    """Coefficient ``name`` of ``c`` as a :class:`Cx` (its .real/.imag of any number type)."""
    z = getattr(c, name)
    return Cx(z.real, z.imag)


# ---------------------------------------------------------------------------------------------
# thresholds
# ---------------------------------------------------------------------------------------------
def linear(c, dF, G2, side="par") -> Cx:
    """L_side(dF, G) = gamma dF - xi G^2 + gamma2 dF^2 + eta dF G^2 + zeta G^4 (module docstring)."""
    return (_z(c, "gamma") * dF - _z(c, f"xi_{side}") * G2 + _z(c, "gamma2") * (dF * dF)
            + _z(c, f"eta_{side}") * (dF * G2) + _z(c, f"zeta_{side}") * (G2 * G2))


def hopf_series(c, side="par"):
    """(a, b) of the Hopf curve dF_side = a G^2 + b G^4 + O(G^6) of the corrected equation:
    a = Re xi / Re gamma, b = -(Re gamma2 a^2 + Re eta a + Re zeta) / Re gamma.

    >>> t = SimpleNamespace(gamma=2 + 1j, xi_par=1 + 0j, gamma2=1 + 0j, eta_par=2 + 0j, zeta_par=-1 + 0j)
    >>> hopf_series(t)          # a = 1/2, b = -(1/4 + 1 - 1)/2
    (0.5, -0.125)
    """
    gr = c.gamma.real
    a = getattr(c, f"xi_{side}").real / gr
    b = -(c.gamma2.real * a * a + getattr(c, f"eta_{side}").real * a
          + getattr(c, f"zeta_{side}").real) / gr
    return a, b


def _q_scaled(c, lam, e):
    """q / G^4 of the module docstring in the variables lambda = dF / G^2, e = G^2 (transverse
    beating's |a|^2 = b0 + e b1 to first order in e, which is all q_e needs at e = 0)."""
    l_perp = _z(c, "gamma") * lam - _z(c, "xi_perp")
    m_perp = _z(c, "gamma2") * (lam * lam) + _z(c, "eta_perp") * lam + _z(c, "zeta_perp")
    c0 = _z(c, "alpha") + _z(c, "beta")
    c1 = (_z(c, "alpha2") + _z(c, "beta2")) * lam + _z(c, "mu_perp_1")
    R = _z(c, "rho1") + _z(c, "rho2") + _z(c, "rho3")
    b0 = -1 * l_perp.re / c0.re
    b1 = -1 * _add(_add(m_perp.re, _mul(c1.re, b0)), _mul(R.re, b0 * b0)) / c0.re
    b = _add(b0, _mul(b1, e))
    nu = _add(_add((l_perp + m_perp * e).im, _mul((c0 + c1 * e).im, b)),
              _mul(_mul(R.im, b * b), e))
    l_par = _z(c, "gamma") * lam - _z(c, "xi_par")
    m_par = _z(c, "gamma2") * (lam * lam) + _z(c, "eta_par") * lam + _z(c, "zeta_par")
    P = (l_par + m_par * e + (_z(c, "beta") + (_z(c, "beta2") * lam + _z(c, "mu_par_2")) * e) * b
         + (_z(c, "rho1") + _z(c, "rho3")) * _mul(b * b, e))
    P = Cx(P.re, _add(P.im, -1 * nu))
    Q = (_z(c, "alpha") + (_z(c, "alpha2") * lam + _z(c, "mu_par_3")) * e) * b \
        + _z(c, "rho2") * _mul(b * b, e)
    return _add(P.abs2(), -1 * Q.abs2())


def whirling_series(c, w1=None):
    """(w1, w2) of dF_W = w1 G^2 + w2 G^4 + O(G^6) (module docstring): w1 the order-1 eq.
    (threshold W), w2 = -q_e / q_lambda at (w1, 0)."""
    w1 = cf.dF_W(c) if w1 is None else w1
    q = _q_scaled(c, Jet(w1, 1, 0 * w1), Jet(0 * w1, 0 * w1, 1))
    return w1, -q.de / q.dl


def verified_thresholds(o: Order2) -> dict:
    """{name: (G^2 coefficient, G^4 coefficient)} of dF_par, dF_perp, dF_W, each a
    :class:`dynamics.closed_forms.Verified` from interval arithmetic on intervals covering every
    coefficient's verification error (as :func:`dynamics.closed_forms.verified_thresholds`), plus
    "q_at_w1": the enclosure of q(w1, 0) (must contain 0: w1 is the root of the same q)."""
    names = NAMES
    dps = max(o.c.values[n].digits for n in names) + 20
    ctx = cf.interval_context(dps)
    ic = SimpleNamespace(**{n: cf._Z(*o.c.values[n].interval(ctx)) for n in names})
    out = {}
    for side in ("par", "perp"):
        a, b = hopf_series(ic, side)
        out[f"dF_{side}"] = (cf._verified(a), cf._verified(b))
    w1, w2 = whirling_series(ic)
    out["dF_W"] = (cf._verified(w1), cf._verified(w2))
    out["q_at_w1"] = _q_scaled(ic, w1, 0 * w1)
    return out


# ---------------------------------------------------------------------------------------------
# relative equilibria
# ---------------------------------------------------------------------------------------------
def _kernel(restriction=""):
    from . import model
    return model.kernel(PROBLEM, next(k for k, r in PROBLEM.kernels.items() if r == restriction))


def params(c, dF, G, s=1.0) -> np.ndarray:
    """The order-2 kernel's parameter vector, the new coefficients scaled by ``s``."""
    p = []
    for n in NAMES:
        z = complex(getattr(c, n)) * (s if n in NEW else 1.0)
        p += [z.real, z.imag]
    return np.array(p + [float(dF), float(G)], dtype=np.float64)


def _to_real(A):
    A = np.asarray(A, complex)
    return np.array([A[0].real, A[0].imag, A[1].real, A[1].imag])


def _to_complex(y):
    return np.array([y[0] + 1j * y[1], y[2] + 1j * y[3]])


class NoConvergence(RuntimeError):
    pass


def solve(A0, nu0, p, fix, G, tol=1e-14, maxit=60):
    """Newton's method for the steady residual of the order-2 kernel about A = e^(i nu t) Abar
    (Im Abar[fix] pinned to 0); returns (Abar, nu).  At G = 0 the least-squares step (the
    rotation about e_z leaves the Jacobian singular)."""
    k = _kernel()
    A0 = np.asarray(A0, complex)
    if A0[fix] != 0:
        A0 = A0 * (abs(A0[fix]) / A0[fix])
    idx = [j for j in range(4) if j != 2 * fix + 1]
    x = np.concatenate([_to_real(A0)[idx], [nu0]])
    for _ in range(maxit):
        y = np.zeros(4)
        y[idx] = x[:3]
        A = _to_complex(y)
        R = np.asarray(k.steady_residual(A, float(x[3]), p), float).ravel()
        L = np.asarray(k.linearisation(A, float(x[3]), p), float)
        J = np.empty((4, 4))
        J[:, :3] = L[:, idx]
        J[:, 3] = _to_real(-1j * A)
        dx = np.linalg.lstsq(J, -R, rcond=None)[0] if G == 0 else np.linalg.solve(J, -R)
        x = x + dx
        if np.linalg.norm(dx) <= tol * max(np.linalg.norm(x), 1e-300):
            break
    else:
        raise NoConvergence(f"Newton did not converge (last step {np.linalg.norm(dx):.1e})")
    y = np.zeros(4)
    y[idx] = x[:3]
    return _to_complex(y), float(x[3])


def stability(A, nu, p):
    """:class:`dynamics.equations.Stability` of (A, nu) from the order-2 kernel's linearisation
    (the Goldstone mode i Abar set apart; a planar state's in-plane rates)."""
    from .equations import Stability, _sorted
    L = np.asarray(_kernel().linearisation(np.asarray(A, complex), float(nu), p), float)
    ev, V = np.linalg.eig(L)
    tol = 1e-9 * max(np.linalg.norm(L, 2), 1e-300)
    scale = float(np.max(np.abs(A)))
    gold, rest = None, ev
    if scale > 0:
        g = _to_real(1j * np.asarray(A, complex))
        overlap = np.abs(V.conj().T @ g) / np.linalg.norm(V, axis=0)
        kk = int(np.argmax(overlap))
        gold, rest = complex(ev[kk]), np.delete(ev, kk)
    in_plane = None
    tiny = 1e-12 * max(scale, 1e-300)
    if scale == 0 or abs(A[1]) <= tiny:
        in_plane = np.linalg.eigvals(L[:2, :2])
    elif abs(A[0]) <= tiny:
        in_plane = np.linalg.eigvals(L[2:, 2:])
    if in_plane is not None and gold is not None:
        in_plane = np.delete(in_plane, int(np.argmin(np.abs(in_plane - gold))))
    return Stability(_sorted(ev), gold, _sorted(rest), in_plane, tol)


@dataclass
class State2:
    """A relative equilibrium e^(i nu t) A of the corrected equation at (dF, G)."""
    name: str
    A: np.ndarray
    nu: float
    dF: float
    G: float
    stability: object


#: continuation steps in s (the new coefficients scaled by s) from the order-1 state
STEPS = 8


def states_at(o: Order2, dF, G, steps=STEPS) -> list:
    """Every relative equilibrium of the corrected equation at (dF, G): each state of
    ``dynamics.states.states_at`` (order 1) continued to s = 1 (module docstring).  A state
    whose continuation fails is left out and named in the list's ``unresolved``."""
    from .states import StateList
    from .states import states_at as states1
    dF, G = float(dF), float(G)
    out = StateList()
    for s1 in states1(o.c, dF, G):
        if not np.any(s1.A):
            p = params(o, dF, G)
            out.append(State2(s1.name, s1.A, 0.0, dF, G, stability(s1.A, 0.0, p)))
            continue
        fix = 0 if abs(s1.A[0]) >= abs(s1.A[1]) else 1
        if "circular" in s1.name or "elliptical" in s1.name:
            fix = 1
        A, nu = s1.A, s1.nu
        try:
            for s in np.linspace(0, 1, steps + 1)[1:]:
                A, nu = solve(A, nu, params(o, dF, G, s), fix, G)
        except (NoConvergence, np.linalg.LinAlgError):
            out.unresolved.append(s1.name)
            continue
        p = params(o, dF, G)
        out.append(State2(s1.name, A, nu, dF, G, stability(A, nu, p)))
    return out


def free_states(o, dF):
    """Closed forms at G = 0: {"circular whirling": (b, nu), "beating": (B, nu)} with A = b (e_x
    +- i e_y) resp. B e_x.  Whirling (A.A = 0): Re(g1) + 2 Re(beta + dF beta2) r + 4 Re(rho1) r^2
    = 0, r = b^2, g1 = gamma dF + gamma2 dF^2; beating: Re(g1) + Re(C) r + Re(R) r^2 = 0, C =
    alpha + beta + dF (alpha2 + beta2), R = rho1 + rho2 + rho3, r = B^2; nu = Im of the same
    left side.  The root taken is the one continuing the order-1 root -Re g1 / Re(linear)."""
    g1 = complex(o.gamma) * dF + complex(o.gamma2) * dF * dF
    out = {}
    for name, c1, c2 in (("circular whirling", 2 * (complex(o.beta) + dF * complex(o.beta2)),
                          4 * complex(o.rho1)),
                         ("beating", complex(o.alpha) + complex(o.beta)
                          + dF * (complex(o.alpha2) + complex(o.beta2)),
                          complex(o.rho1) + complex(o.rho2) + complex(o.rho3))):
        r = _root(g1.real, c1.real, c2.real)
        nu = (g1 + c1 * r + c2 * r * r).imag
        out[name] = (math.sqrt(r) if r >= 0 else float("nan"), nu)
    return out


def beating(o, dF, G, direction="x"):
    """(B, nu) of beating A = B e^(i nu t) e_direction at (dF, G): Re L + Re C r + Re R r^2 = 0,
    r = B^2 (module docstring; C with mu_par_1 or mu_perp_1), the root continuing order 1's
    -Re L / Re C; nu = Im of the same left side.  NaN where it does not exist."""
    side = "par" if direction == "x" else "perp"
    G2 = G * G
    lin = linear(SimpleNamespace(**{n: complex(getattr(o, n)) for n in NAMES}), dF, G2, side)
    L = complex(lin.re, lin.im)
    C = (complex(o.alpha) + complex(o.beta) + dF * (complex(o.alpha2) + complex(o.beta2))
         + G2 * complex(getattr(o, f"mu_{side}_1")))
    R = complex(o.rho1) + complex(o.rho2) + complex(o.rho3)
    r = _root(L.real, C.real, R.real)
    return (math.sqrt(r) if r >= 0 else float("nan")), (L + C * r + R * r * r).imag


def _root(c0, c1, c2):
    """The root of c0 + c1 r + c2 r^2 continuing -c0 / c1 (c2 -> 0); NaN if none is real."""
    r1 = -c0 / c1
    if c2 == 0:
        return r1
    disc = c1 * c1 - 4 * c2 * c0
    if disc < 0:
        return float("nan")
    # the root that tends to -c0/c1 as c2 -> 0, written without cancellation
    return -2 * c0 / (c1 + math.copysign(math.sqrt(disc), c1))


def whirling_threshold_at(o, G, tol=1e-15):
    """dF_W at this G in the corrected equation itself (no series): the dF where the
    out-of-plane block of the order-2 kernel's linearisation about transverse beating (closed
    form :func:`beating`) is singular, by the secant method from the series' value."""
    k = _kernel()

    def det(dF):
        B, nu = beating(o, dF, G, "y")
        L = np.asarray(k.linearisation(np.array([0j, B]), nu, params(o, dF, G)), float)
        return float(np.linalg.det(L[:2, :2])) / (G ** 4 if G else 1.0)
    w1, w2 = whirling_series(o)
    x0, x1 = w1 * G * G, (w1 * G * G + w2 * G ** 4) * (1 + 1e-3)
    f0, f1 = det(x0), det(x1)
    for _ in range(60):
        if f1 == f0:
            break
        x2 = x1 - f1 * (x1 - x0) / (f1 - f0)
        x0, f0, x1 = x1, f1, x2
        f1 = det(x1)
        if abs(x1 - x0) <= tol * abs(x1):
            break
    return x1


# ---------------------------------------------------------------------------------------------
# the tip orbit
# ---------------------------------------------------------------------------------------------
def tip_terms(o: Order2, A, dF, G) -> dict:
    """{n: (T_n,x, T_n,y)} of the O(eps^3/2) tip displacement at harmonics n = 0, 2, 3 for the
    amplitude A (the monomials of the coefficients file with W, W*, chi, g -> A, A*, dF, G)."""
    A = np.asarray(A, complex)
    gen = np.array([A[0], A[1], A[0].conjugate(), A[1].conjugate(), dF, G], complex)
    out = {n: np.zeros(2, complex) for n in (0, 2, 3)}
    for n, j, ex, value in o.tip:
        out.setdefault(n, np.zeros(2, complex))[j] += value * np.prod(gen ** np.array(ex))
    return out


def tip_orbit(o: Order2, A, dF, G, samples=720) -> dict:
    """The horizontal tip orbit X(phi) = (A e^(i phi) + c.c.) + T_0 + sum_{n=2,3} (T_n e^(i n phi)
    + c.c.) over one period (``samples`` phases), without the steady O(eps^1/2) deflection:
    "radius_mean" (mean distance from the mean position), "max_abs_x", "offset" (T_0, real
    parts: the O(eps^3/2) shift of the ellipse's centre), "harmonic_2", "harmonic_3" (max |T_n|
    over the components) and "samples"."""
    A = np.asarray(A, complex)
    T = tip_terms(o, A, dF, G)
    phi = np.linspace(0, 2 * np.pi, samples, endpoint=False)
    E = np.exp(1j * phi)
    X = 2 * np.real(np.outer(E, A)) + np.real(T[0])[None, :]
    for n in (2, 3):
        X = X + 2 * np.real(np.outer(E ** n, T[n]))
    X0 = X.mean(axis=0)
    return {"radius_mean": float(np.mean(np.hypot(*(X - X0).T))),
            "max_abs_x": float(np.max(np.abs(X[:, 0]))),
            "offset": [float(v) for v in np.real(T[0])],
            "harmonic_2": float(np.max(np.abs(T[2]))), "harmonic_3": float(np.max(np.abs(T[3]))),
            "samples": samples}


def _max_abs_x(o, A, dF, G):
    """max over phi of |x_tip| by golden refinement of the sampled maximum (to ~1e-13)."""
    A = np.asarray(A, complex)
    T = tip_terms(o, A, dF, G)

    def x(phi):
        e = np.exp(1j * phi)
        return abs(2 * (A[0] * e).real + T[0][0].real + 2 * (T[2][0] * e * e).real
                   + 2 * (T[3][0] * e ** 3).real)
    phi = np.linspace(0, 2 * np.pi, 721)
    k = int(np.argmax([x(p) for p in phi]))
    lo, hi = phi[max(k - 1, 0)], phi[min(k + 1, 720)]
    g = (math.sqrt(5) - 1) / 2
    for _ in range(80):
        m1, m2 = hi - g * (hi - lo), lo + g * (hi - lo)
        if x(m1) > x(m2):
            hi = m2
        else:
            lo = m1
    return x((lo + hi) / 2)


# ---------------------------------------------------------------------------------------------
# documents (python -m dynamics thresholds / states --order 2)
# ---------------------------------------------------------------------------------------------
MEANING = {
    "order": "2: the corrected amplitude equation, dA/dt to O(eps^5/2) (generated/"
             "amplitude_equation_order2.json; coefficients generated/coefficients_order2.json)",
    "over_G2": "the threshold's G^2 coefficient (order 1's, eqs. thresholds, threshold W)",
    "over_G4": "its G^4 coefficient: dF = over_G2 G^2 + over_G4 G^4 + O(G^6) (Hopf: Re L = 0 as a "
               "series; dF_W: q = 0 for transverse beating's out-of-plane perturbation, "
               "differentiated in (dF/G^2, G^2), dynamics.order2)",
    "value": "over_G2 G^2 + over_G4 G^4 at this G, to the digits both coefficients support",
    "tip": "the tip orbit to O(eps^3/2): fundamental A e^(i phi) + c.c. (exactly, by the "
           "normalisation of the order-2 amplitude) plus the harmonics 0, 2, 3 of the O(eps^3/2) "
           "tip displacement (the steady O(eps^1/2) deflection not included); radius_mean: mean "
           "distance from the mean position, max_abs_x: max |x_tip| over the period, offset: the "
           "O(eps^3/2) shift of the orbit's centre (x, y), harmonic_2/3: the largest |T_n|",
    "ellipse": "the first harmonic's ellipse (semi-axes of A e^(i phi) + c.c.)",
    "switches": "G_par, G_perp, G_W: the shear rate at which this dF is the threshold dF_par, "
                "dF_perp, dF_W (the O(G^4) series inverted; interval arithmetic)",
}


#: what a state's digit count rests on (each state's "digits_limited_by")
DIGITS_BASIS = ("the state's sensitivity to the coefficients (re-solved with every coefficient "
                "perturbed by 1e-9 relative) times their error max(double eps, 10^-d), times "
                "100, at most 12 (double precision)")


def _shown(x, digits):
    return "(no digit verified)" if digits <= 0 else mp.nstr(x, digits, strip_zeros=False)


def thresholds_document(o: Order2, G) -> dict:
    """{"thresholds": {name: {"over_G2", "over_G4", "value", "digits"...}}} of the corrected
    equation at ``G`` (a float), every digit from interval arithmetic (:func:`verified_thresholds`)."""
    v = verified_thresholds(o)
    out = {}
    for name in ("dF_par", "dF_perp", "dF_W"):
        a, b = v[name]
        with mp.workdps(40):
            g2 = mp.mpf(float(G)) ** 2
            val = a.value * g2 + b.value * g2 ** 2
            rad = a.radius * g2 + b.radius * g2 ** 2
            d = 0 if rad == 0 and val == 0 else (
                15 if rad == 0 else max(0, int(mp.floor(mp.log10(abs(val) / rad)))))
            out[name] = {"over_G2": _shown(a.value, a.digits), "over_G2_digits": a.digits,
                         "over_G4": _shown(b.value, b.digits), "over_G4_digits": b.digits,
                         "value": _shown(val, d) if val else "0", "digits": d}
    q = v["q_at_w1"]
    return {"thresholds": out, "checks": {
        "q_at_w1_contains_0": bool(q.a <= 0 <= q.b),
        "meaning": "the order-1 dF_W / G^2 is the root of the q of which over_G4 is the "
                   "derivative ratio: its enclosure of q there contains 0"}}


def switches(o: Order2, dF) -> dict:
    """{"G_par", "G_perp", "G_W"}: the shear rate at which ``dF`` > 0 is the threshold, from
    the O(G^4) series dF = a G^2 + b G^4: G^2 = 2 dF / (a + sqrt(a^2 + 4 b dF)) (the root that
    continues order 1's dF / a), in interval arithmetic from :func:`verified_thresholds`; each
    {"value": decimal string of its verified digits, "digits"} (no value where the series has
    no such root)."""
    v = verified_thresholds(o)
    ctx = cf.interval_context(40)
    out = {}
    for name, key in (("G_par", "dF_par"), ("G_perp", "dF_perp"), ("G_W", "dF_W")):
        a, b = (ctx.mpf([x.value - x.radius, x.value + x.radius]) for x in v[key])
        d = ctx.mpf(repr(float(dF)))
        disc = a * a + 4 * b * d
        if not disc.a > 0 or not a.a > 0:
            out[name] = {"value": None, "digits": 0}
            continue
        g = ctx.sqrt(2 * d / (a + ctx.sqrt(disc)))
        x = cf._verified(g)
        out[name] = {"value": _shown(x.value, min(x.digits, 15)), "digits": min(x.digits, 15)}
    return out


def _digits(o, s, rel=1e-9, seed=0):
    """Significant digits of a state (A, nu): its sensitivity to the coefficients (re-solved
    with every coefficient multiplied by 1 + rel z, |z| <= 1) times their error max(double eps,
    10^-d), times 100, capped at 12 (double precision)."""
    if not np.any(s.A):
        return 12
    rng = np.random.default_rng(seed)
    pert = {n: complex(getattr(o, n)) * (1 + rel * complex(*rng.uniform(-1, 1, 2)))
            for n in NAMES}
    po = SimpleNamespace(**pert)
    fix = 1 if abs(s.A[1]) >= abs(s.A[0]) else 0
    try:
        A, nu = solve(s.A, s.nu, params(po, s.dF, s.G), fix, s.G)
    except (NoConvergence, np.linalg.LinAlgError):
        return 0
    A = A * np.exp(1j * np.angle(np.vdot(A, s.A)))
    kappa = max(np.max(np.abs(A - s.A)) / np.max(np.abs(s.A)), abs(nu - s.nu) / max(abs(s.nu),
                                                                                     1e-300)) / rel
    eps = max(np.finfo(float).eps, 10.0 ** -min(o.c.values[n].digits for n in NAMES))
    err = max(100 * max(kappa, 1.0) * eps, 1e-12)
    return int(min(12, max(0, math.floor(-math.log10(err)))))


def _marginal(s) -> bool:
    """A growth rate other than the symmetry modes (the Goldstone mode; at G = 0 also the
    rotation about e_z of a state that is not a circle) is zero to rounding: the state sits on a
    threshold."""
    st = s.stability
    neutral = int(np.sum(np.abs(st.rates.real) <= st.tol))
    circle = np.any(s.A) and abs(complex(s.A[0] ** 2 + s.A[1] ** 2)) <= 1e-9 * float(
        np.sum(np.abs(s.A) ** 2))
    symmetric = 1 if s.G == 0 and np.any(s.A) and not circle else 0
    return bool(neutral > symmetric)


def state_document(o: Order2, s) -> dict:
    """One state's record: the layout of order 1's (name, A, nu, growth_rates, goldstone,
    stable, kind, digits, ellipse) plus "tip" (:func:`tip_orbit`, to the state's digits)."""
    from .records import _abs_fmt, _ellipse_doc, _fmt, _pinned
    d = _digits(o, s)
    st = s.stability
    scale = max(np.max(np.abs(st.eigenvalues)), abs(s.nu), 1e-300)
    q = 10.0 ** (math.floor(math.log10(scale)) - d + 1)

    def rate(x):
        return float(_abs_fmt(x, q))
    amax = float(np.max(np.abs(s.A)))
    A, pin = _pinned(s.A)

    def amp(x):
        return 0.0 if abs(x) <= 1e-12 * amax else float(_fmt(x, d))
    doc = {"name": s.name, "A": [[amp(z.real), amp(z.imag)] for z in A], "nu": rate(s.nu),
           "growth_rates": [[rate(z.real), rate(z.imag)] for z in st.eigenvalues],
           "goldstone": None if st.goldstone is None else [rate(st.goldstone.real),
                                                           rate(st.goldstone.imag)],
           "stable": st.stable, "kind": st.kind, "digits": d, "rate_precision": q,
           "phase_pin": pin, "ellipse": _ellipse_doc(A, d), "marginal": _marginal(s),
           "digits_limited_by": DIGITS_BASIS}
    if np.any(s.A):
        t = tip_orbit(o, A, s.dF, s.G)
        t["max_abs_x"] = _max_abs_x(o, A, s.dF, s.G)
        doc["tip"] = {k: (float(_fmt(v, d)) if isinstance(v, float) and v else
                          [float(_fmt(x, d)) if x else 0.0 for x in v] if isinstance(v, list)
                          else v) for k, v in t.items()}
    return doc


def states_document(o: Order2, dF, G) -> dict:
    """{"states": [...], "unresolved": [...]} of the corrected equation at (dF, G)."""
    found = states_at(o, dF, G)
    doc = {"states": [state_document(o, s) for s in found], "unresolved": list(found.unresolved)}
    if dF > 0:
        doc["switches"] = switches(o, dF)
    return doc
