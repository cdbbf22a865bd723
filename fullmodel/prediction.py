"""The amplitude equation's predictions, for comparison with runs of the full model.

The full model shares no code with the pipeline; what it takes from the pipeline is only its
output file ``generated/coefficients.json`` (Fc, omega, alpha, beta, gamma, xi_par, xi_perp at
drag 1/2).  From those numbers this module evaluates the closed forms of the paper's Section 4
and solves eq. (amplitude steady) for the elliptical-whirling states.

The amplitude equation, eq. (amplitude shear), for the complex tip amplitude A (horizontal):

    dA/dt = alpha A* (A.A) + beta A (A*.A)
            + (gamma dF - xi_par G^2) e_x e_x.A + (gamma dF - xi_perp G^2) e_y e_y.A,

and the tip displacement minus its steady part is A e^{i omega t} + c.c. (varphi(1) = 1).
"""
from __future__ import annotations

import functools
import json
import math
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

COEFFICIENT_NAMES = ("Fc", "omega", "alpha", "beta", "gamma", "xi_par", "xi_perp")


def default_coefficients_path() -> Path:
    """The pipeline's coefficient file, located relative to this package (no machine path)."""
    return Path(__file__).resolve().parent.parent / "generated" / "coefficients.json"


@dataclass(frozen=True)
class Coefficients:
    """Numbers of eq. (coefficients) and the linear threshold (Fc, omega), as Python complex."""
    Fc: float
    omega: float
    alpha: complex
    beta: complex
    gamma: complex
    xi_par: complex
    xi_perp: complex


def coefficients_from_values(values: dict) -> Coefficients:
    """Build Coefficients from the ``values`` mapping {name: {"re": str, "im": str}}."""
    def num(name):
        v = values[name]
        return complex(float(v.get("re", "0")), float(v.get("im", "0")))
    got = {n: num(n) for n in COEFFICIENT_NAMES}
    return Coefficients(Fc=got["Fc"].real, omega=got["omega"].real, alpha=got["alpha"],
                        beta=got["beta"], gamma=got["gamma"], xi_par=got["xi_par"],
                        xi_perp=got["xi_perp"])


def load_coefficients(path: str | Path | None = None) -> Coefficients:
    """Read the pipeline's coefficients.json; raise FileNotFoundError/KeyError if unusable."""
    p = Path(path) if path is not None else default_coefficients_path()
    data = json.loads(p.read_text())
    return coefficients_from_values(data["values"])


# ---------------------------------------------------------------- thresholds, eq. (thresholds)

def threshold_par(c: Coefficients, G: float) -> float:
    """dF^par = xi_par_r G^2 / gamma_r: longitudinal linear beating sets in, eq. (thresholds a)."""
    return c.xi_par.real / c.gamma.real * G * G


def threshold_perp(c: Coefficients, G: float) -> float:
    """dF^perp = xi_perp_r G^2 / gamma_r: transverse beating sets in, eq. (thresholds b)."""
    return c.xi_perp.real / c.gamma.real * G * G


def threshold_W(c: Coefficients, G: float) -> float:
    """dF^W of eq. (threshold W): transverse beating gives way to elliptical whirling."""
    a, b, g = c.alpha, c.beta, c.gamma
    d = c.xi_par - c.xi_perp
    return threshold_perp(c, G) + G * G * (a.real + b.real) / (2 * g.real) * abs(d) ** 2 / (
        (a.conjugate() * d).real)


# ------------------------------------------------------------------ closed-form periodic states

def circular_whirling(c: Coefficients, dF: float):
    """Shear-free circular whirling, eq. (whirling free): |A| and nu.

    Abar = e^{i theta} (e_x +- i e_y) sqrt(gamma_r dF / (-2 beta_r)), so |A|^2 = gamma_r dF /
    (-beta_r) (the vector e_x +- i e_y has length sqrt(2)), nu = dF (gamma_i - gamma_r beta_i /
    beta_r); the tip circle has radius sqrt(2) |A|.  Returns (|A|, nu) or None when dF <= 0.
    """
    if dF <= 0:
        return None
    g, b = c.gamma, c.beta
    mod = math.sqrt(g.real * dF / (-b.real))
    nu = dF * (g.imag - g.real * b.imag / b.real)
    return mod, nu


def beating(c: Coefficients, dF: float, G: float, direction: str):
    """Planar beating along e_x ('par') or e_y ('perp'), eqs. (mag nu long), (mag nu trans).

    Returns (B, nu) with B = |A| (the tip beats with amplitude 2B) or None below threshold.
    """
    a, b, g = c.alpha, c.beta, c.gamma
    xi = c.xi_par if direction == "par" else c.xi_perp
    # eq. (beating equation long/trans): (alpha+beta) B^2 + gamma dF - xi G^2 - i nu = 0
    lin = g * dF - xi * G * G
    B2 = lin.real / -(a.real + b.real)
    if B2 <= 0:
        return None
    nu = ((a + b) * B2 + lin).imag
    return math.sqrt(B2), nu


# --------------------------------------------------------------- the equation, real 4-vector form

def rhs(c: Coefficients, dF: float, G: float, A: np.ndarray) -> np.ndarray:
    """Right-hand side of eq. (amplitude shear) for the complex 2-vector A = (A_x, A_y)."""
    AA = A[0] * A[0] + A[1] * A[1]
    AsA = (A.conj() @ A).real
    lin = np.array([c.gamma * dF - c.xi_par * G * G, c.gamma * dF - c.xi_perp * G * G])
    return c.alpha * A.conj() * AA + c.beta * A * AsA + lin * A


def steady_residual(c: Coefficients, dF: float, G: float, A: np.ndarray, nu: float):
    """Residual of eq. (amplitude steady): rhs(Abar) - i nu Abar (zero for a quasi-steady state)."""
    return rhs(c, dF, G, A) - 1j * nu * A


def integrate(c: Coefficients, dF: float, G: float, A0, t_end: float, rtol=1e-10, atol=1e-14):
    """Integrate eq. (amplitude shear) from A0 to t_end; returns A(t_end)."""
    from scipy.integrate import solve_ivp

    def f(_t, y):
        A = y[:2] + 1j * y[2:]
        d = rhs(c, dF, G, A)
        return np.concatenate([d.real, d.imag])
    A0 = np.asarray(A0, complex)
    sol = solve_ivp(f, (0.0, t_end), np.concatenate([A0.real, A0.imag]), method="DOP853",
                    rtol=rtol, atol=atol)
    y = sol.y[:, -1]
    return y[:2] + 1j * y[2:]


def polish_quasi_steady(c: Coefficients, dF: float, G: float, A, nu):
    """Newton on eq. (amplitude steady) with the phase fixed (largest component real).

    Returns (Abar, nu, residual norm).  The phase symmetry A -> e^{i theta} A makes the four real
    equations underdetermined by one; fixing Im of the largest component removes it.
    """
    from scipy.optimize import fsolve
    A = np.asarray(A, complex)
    k = int(np.argmax(abs(A)))
    A = A * np.exp(-1j * np.angle(A[k]))

    def pack(A, nu):
        x = [A[0].real, A[0].imag, A[1].real, A[1].imag, nu]
        return np.array([x[i] for i in range(5) if i != 2 * k + 1])

    def unpack(x):
        full = list(x[:4])
        full.insert(2 * k + 1, 0.0)
        return np.array([full[0] + 1j * full[1], full[2] + 1j * full[3]]), full[4]

    def F(x):
        A, nu = unpack(x)
        r = steady_residual(c, dF, G, A, nu)
        return np.array([r[0].real, r[0].imag, r[1].real, r[1].imag])
    with warnings.catch_warnings():
        # fsolve warns when it cannot improve on a point already converged to round-off; the
        # residual returned below is the real check
        warnings.simplefilter("ignore", RuntimeWarning)
        x = fsolve(F, pack(A, nu), xtol=1e-13)
    A, nu = unpack(x)
    return A, nu, float(np.linalg.norm(F(x)))


def attractor(c: Coefficients, dF: float, G: float, A0) -> dict:
    """The state a run of eq. (amplitude shear) from A0 settles into, polished (quasi-steady).

    Integrates for 150 slow times 1/rate (rate = the largest linear or nonlinear rate), then
    solves eq. (amplitude steady) from where it ended.  Returns {"A": Abar, "nu": nu,
    "residual": ..., "decayed": bool}.  This is how the elliptical-whirling states (which have no
    closed form) are obtained.
    """
    A0 = np.asarray(A0, complex)
    rate = max(abs(c.gamma.real * dF), abs(c.xi_par.real) * G * G, 1e-12)
    scale = float(np.linalg.norm(A0))
    A = integrate(c, dF, G, A0, t_end=150.0 / rate, rtol=1e-8, atol=1e-12 * max(scale, 1e-300))
    if np.linalg.norm(A) < 1e-6 * max(scale, 1e-300):
        return {"A": np.zeros(2, complex), "nu": 0.0, "residual": 0.0, "decayed": True}
    nu = float((A.conj() @ rhs(c, dF, G, A)).imag / (A.conj() @ A).real)
    A, nu, res = polish_quasi_steady(c, dF, G, A, nu)
    return {"A": A, "nu": nu, "residual": res, "decayed": False}


def predicted_state(c: Coefficients, dF: float, G: float, sense: int = +1,
                    planar: bool = False) -> dict:
    """The amplitude equation's attracting state (cached; see :func:`_predicted_state`)."""
    got = _predicted_state(c, float(dF), float(G), int(sense), bool(planar))
    return {"state": got["state"], "A": np.array(got["A"]), "nu": got["nu"]}


@functools.lru_cache(maxsize=256)
def _predicted_state(c: Coefficients, dF: float, G: float, sense: int = +1,
                     planar: bool = False) -> dict:
    """The amplitude equation's attracting state at (dF, G) for a generic initial condition.

    Following Section 4: steady deflection below dF^perp, transverse beating between dF^perp and
    dF^W, elliptical (G > 0) or circular (G = 0) whirling above dF^W; for a run confined to the xz
    plane, longitudinal beating above dF^par and steady deflection below.  ``sense`` = +1 picks
    the clockwise whirling (A ~ e_x + i e_y), -1 the counter-clockwise one.
    Returns {"state", "A" (complex 2-vector), "nu"}.
    """
    if planar:
        got = beating(c, dF, G, "par")
        if got is None:
            return {"state": "steady deflection", "A": np.zeros(2, complex), "nu": 0.0}
        return {"state": "longitudinal beating", "A": np.array([got[0], 0], complex),
                "nu": got[1]}
    if G == 0:
        got = circular_whirling(c, dF)
        if got is None:
            return {"state": "steady deflection", "A": np.zeros(2, complex), "nu": 0.0}
        mod, nu = got
        return {"state": "circular whirling",
                "A": mod / math.sqrt(2) * np.array([1, 1j * sense]), "nu": nu}
    if dF <= threshold_perp(c, G):
        return {"state": "steady deflection", "A": np.zeros(2, complex), "nu": 0.0}
    if dF <= threshold_W(c, G):
        B, nu = beating(c, dF, G, "perp")
        return {"state": "transverse beating", "A": np.array([0, B], complex), "nu": nu}
    # elliptical whirling: follow the run of the equation from circular whirling of that sense
    mod = circular_whirling(c, dF)[0]
    A0 = mod / math.sqrt(2) * np.array([1, 1j * sense])
    got = attractor(c, dF, G, A0)
    return {"state": "elliptical whirling", "A": got["A"], "nu": got["nu"]}


def steady_tip_deflection(Fc: float, G: float) -> float:
    """Tip of the steady deflection G l_c(1), eqs. (steady deflection a), (ell solution) at Fc.

    l(1) = 1/(6F) - 2 cos(sqrt F)/F^2 + 1/F^2 + sin(sqrt F)(1 - F)/F^(5/2).
    """
    F = Fc
    q = math.sqrt(F)
    ell1 = 1 / (6 * F) - 2 * math.cos(q) / F**2 + 1 / F**2 + math.sin(q) * (1 - F) / F**2.5
    return G * ell1
