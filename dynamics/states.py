"""Quasi-steady states A = e^(i nu t) Abar of eq. (amplitude shear) at given (dF, G), with stability.

The equations, the Newton solve and the stability analysis live in :mod:`dynamics.equations`
(re-exported here); this module names the states present at (dF, G) (:func:`states_at`) and
counts the digits each one supports (:func:`state_digits`).  Elliptical whirling comes from the
continuation of :mod:`dynamics.continuation`, which depends on equations only (no import cycle).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import closed_forms as cf
from .continuation import elliptical_whirling_at
from .equations import (  # noqa: F401  (re-exported: the public names of this module)
    to_real, to_complex, steady_residual, rhs, linearisation, goldstone_vector,
    NoConvergence, phase_fix, newton_system, pack, unpack, solve,
    Stability, stability, circular_guess, _kernel, _params, _unknowns,
    _sorted)


# ---------------------------------------------------------------------------------------------
# the states at given (dF, G)
# ---------------------------------------------------------------------------------------------
@dataclass
class State:
    """A quasi-steady state e^(i nu t) A of eq. (amplitude shear) at (dF, G), with stability."""
    name: str
    A: np.ndarray
    nu: float
    dF: float
    G: float
    stability: Stability

    def as_dict(self):
        st = self.stability
        return {"name": self.name, "A": [[z.real, z.imag] for z in self.A], "nu": self.nu,
                "growth_rates": [[z.real, z.imag] for z in st.eigenvalues],
                "goldstone": None if st.goldstone is None else [st.goldstone.real, st.goldstone.imag],
                "stable": st.stable, "kind": st.kind}


def make_state(name, A, nu, dF, G, c):
    """A named quasi-steady state with its stability (4x4 linearisation eigenvalues)."""
    return State(name, np.asarray(A, dtype=complex), float(nu), float(dF), float(G),
                 stability(A, nu, dF, G, c))


def beating_state(c, dF, G, direction):
    """Longitudinal ('x') or transverse ('y') beating at (dF, G) by Newton's method started from
    the closed form (eqs. mag nu long / trans); None below its threshold."""
    B, nu = cf.beating(c, dF, G * G, direction)
    if not np.isfinite(B) or B <= 0:
        return None
    e = np.array([1, 0] if direction == "x" else [0, 1], dtype=complex)
    A, nu = solve(B * e, nu, dF, G, c, fix=0 if direction == "x" else 1)
    name = "longitudinal beating" if direction == "x" else "transverse beating"
    return make_state(name, A, nu, dF, G, c)


class StateList(list):
    """The states found, plus ``unresolved``: names of states that exist at (dF, G) but that
    Newton's method cannot resolve in double precision (within ~1e-14 relative of their birth,
    where the amplitude is ~1e-10 and the Jacobian's condition ~1e15)."""

    def __init__(self, *args):
        super().__init__(*args)
        self.unresolved = []


def states_at(c, dF, G):
    """All quasi-steady states at (dF, G): steady deflection; for G > 0 longitudinal and
    transverse beating above their thresholds and clockwise/counter-clockwise elliptical whirling
    above dF_W (continued from circular whirling, see :mod:`dynamics.continuation`); for G = 0 the
    shear-free beating and circular whirling.  Returns a :class:`StateList`."""
    dF, G = float(dF), float(G)
    if not (np.isfinite(dF) and np.isfinite(G)) or G < 0:
        raise ValueError(f"need finite dF and G >= 0, got dF={dF}, G={G}")
    out = StateList([make_state("steady deflection", np.zeros(2, complex), 0.0, dF, G, c)])
    if G == 0:
        if dF > 0:
            B, nu = cf.free_beating(c, dF)
            A, nu = solve(np.array([B, 0j]), nu, dF, 0.0, c, fix=0)
            out.append(make_state("beating", A, nu, dF, G, c))
            for sign, name in ((+1, "clockwise circular whirling"),
                               (-1, "counter-clockwise circular whirling")):
                A0, nu0 = circular_guess(c, dF, sign)
                A, nu = solve(A0, nu0, dF, 0.0, c, fix=1)
                out.append(make_state(name, A, nu, dF, G, c))
        return out
    for d in ("x", "y"):
        try:
            s = beating_state(c, dF, G, d)
        except NoConvergence:
            out.unresolved.append("longitudinal beating" if d == "x" else "transverse beating")
            continue
        if s is not None:
            out.append(s)
    lam = dF / G ** 2
    if lam > cf.dF_W(c):
        A1, nu1 = elliptical_whirling_at(c, lam)
        for sign, name in ((+1, "clockwise elliptical whirling"),
                           (-1, "counter-clockwise elliptical whirling")):
            A = G * np.array([A1[0], sign * A1[1]])
            try:
                A, nu = solve(A, G * G * nu1, dF, G, c, fix=1)
            except NoConvergence:
                out.unresolved.append(name)
                continue
            out.append(make_state(name, A, nu, dF, G, c))
    return out


#: parts of A below this fraction of max |part| are rounding-level (e.g. a pinned phase) and print as 0
ZERO_PART = 1e-12


def perturbed(c, rel, rng):
    """The coefficients multiplied by independent factors (1 + rel z), |z| <= 1 (complex)."""
    from types import SimpleNamespace
    names = ("alpha", "beta", "gamma", "xi_par", "xi_perp")
    z = rng.uniform(-1, 1, size=(5, 2)) / np.sqrt(2)
    return SimpleNamespace(**{n: complex(getattr(c, n)) * (1 + rel * complex(*z[k]))
                              for k, n in enumerate(names)})


def _componentwise(A, B):
    """Largest relative difference of the printed real parts of B against those of A."""
    y, yo = to_real(A), to_real(B)
    big = np.abs(y) > ZERO_PART * np.max(np.abs(y))
    return float(np.max(np.abs(yo - y)[big] / np.abs(y)[big])) if np.any(big) else 0.0


def _newton_floor(s, dF, G, c, rel=1e-7, seed=1):
    """Relative scatter of the state when Newton's method is restarted from a perturbed guess:
    the rounding floor of the solve itself (it grows where |A| is tiny against the rates)."""
    if not np.any(s.A):
        return 0.0
    rng = np.random.default_rng(seed)
    A0 = s.A * (1 + rel * (rng.uniform(-1, 1, 2) + 1j * rng.uniform(-1, 1, 2)))
    try:
        A, nu = solve(A0, s.nu * (1 + rel), dF, G, c)
    except NoConvergence:
        return np.inf
    A = A * np.exp(1j * np.angle(np.vdot(A, s.A)))      # the phase is arbitrary: align it
    scale = max(abs(s.nu), np.max(np.abs(s.stability.eigenvalues)), 1e-300)
    return max(_componentwise(s.A, A), abs(nu - s.nu) / scale)


#: what limits a state's digit count (the JSON's "digits_limited_by")
LIMITS = {
    "double precision": "the double-precision cap of the Newton solve",
    "coefficients": "the coefficients' error (their verified digits, or double rounding), "
                    "through the state's measured sensitivity to the coefficients",
    "Newton floor": "the rounding floor of Newton's method (scatter of restarts from a "
                    "perturbed guess)",
    "unresolved": "the state could not be re-solved with perturbed coefficients",
}


def _coefficient_eps(c):
    """Relative error of the coefficients: max(double eps, 10^-d), d their least verified digits."""
    eps = np.finfo(float).eps
    digits_of = getattr(c, "digits", None)
    if digits_of is not None:
        least = min(digits_of(n) for n in ("alpha", "beta", "gamma", "xi_par", "xi_perp"))
        eps = max(eps, 10.0 ** -least)
    return eps


def _sensitivity(s, o, rel):
    """kappa: relative change of (A, nu, sigma) of state s against its re-solve o, per ``rel``."""
    dA = _componentwise(s.A, o.A)
    rs = max(np.max(np.abs(s.stability.eigenvalues)), abs(s.nu), 1e-300)
    dnu = abs(o.nu - s.nu) / rs
    dev = np.max(np.abs(np.sort_complex(o.stability.eigenvalues)
                        - np.sort_complex(s.stability.eigenvalues))) / rs
    return max(dA, dnu, dev) / rel


def _digits_and_limit(kappa, eps, floor, max_digits):
    """Digits left by the error max(100 kappa eps, 10 floor), capped at max_digits, and which
    of the three limits (:data:`LIMITS`) decided it."""
    if not np.isfinite(kappa):
        return 0, "unresolved"
    e_coef, e_newton = 100 * kappa * eps, 10 * floor
    err = max(e_coef, e_newton)
    if not np.isfinite(err):
        return 0, "Newton floor"
    d = max_digits if err == 0 else int(min(max_digits, max(0, np.floor(-np.log10(err)))))
    if d >= max_digits:
        return max_digits, "double precision"
    return d, ("coefficients" if e_coef >= e_newton else "Newton floor")


def state_digit_report(c, dF, G, found, max_digits=12, rel=1e-9, trials=2, seed=0):
    """:func:`state_digits` with the reason: {name: (digits, limit)}, limit a key of :data:`LIMITS`."""
    rng = np.random.default_rng(seed)
    kappa = {s.name: 1.0 for s in found}
    for _ in range(trials):
        other = {s.name: s for s in states_at(perturbed(c, rel, rng), dF, G)}
        for s in found:
            o = other.get(s.name)
            kappa[s.name] = np.inf if o is None else max(kappa[s.name], _sensitivity(s, o, rel))
    eps = _coefficient_eps(c)
    return {s.name: _digits_and_limit(kappa[s.name], eps, _newton_floor(s, dF, G, c), max_digits)
            for s in found}


def refined_digit_report(c, s, max_digits=12, rel=1e-9, trials=2, seed=0):
    """(digits, limit) of one state s (e.g. a run's Newton-refined end state) by the rule of
    :func:`state_digits`, re-solving by Newton from s itself with perturbed coefficients (the
    same state, whatever its name)."""
    if not np.any(s.A):
        return max_digits, "double precision"        # A = 0 exactly
    rng = np.random.default_rng(seed)
    kappa = 1.0
    for _ in range(trials):
        pc = perturbed(c, rel, rng)
        try:
            A, nu = solve(s.A, s.nu, s.dF, s.G, pc)
        except NoConvergence:
            kappa = np.inf
            break
        A = A * np.exp(1j * np.angle(np.vdot(A, s.A)))      # the phase is arbitrary: align it
        o = make_state(s.name, A, nu, s.dF, s.G, pc)
        kappa = max(kappa, _sensitivity(s, o, rel))
    return _digits_and_limit(kappa, _coefficient_eps(c), _newton_floor(s, s.dF, s.G, c), max_digits)


def state_digits(c, dF, G, found, max_digits=12, rel=1e-9, trials=2, seed=0):
    """Significant digits of each state in ``found`` (from :func:`states_at`) that survive both
    the error of the coefficients and the rounding floor of the solve.

    The sensitivity kappa = (relative change of (A, nu, sigma)) / rel is measured by re-solving
    with the coefficients perturbed by ``rel``; their error is max(double eps, 10^-d) for
    coefficients verified to d digits, so the state's error is about kappa times that.  Newton's
    own floor is measured by restarting it from a perturbed guess.  The digits claimed are those
    left by 100 kappa eps_c (a factor 10 was one digit optimistic next to dF_W) and by 10 x the
    restart scatter, capped at ``max_digits``.  Returns {name: digits}.
    """
    return {k: d for k, (d, _) in state_digit_report(c, dF, G, found, max_digits, rel, trials,
                                                     seed).items()}
