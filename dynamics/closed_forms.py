"""Closed-form results of Sections 4.4 and 5.1-5.3, evaluated from the computed coefficients.

Every function takes a coefficient set ``c``: any object with attributes alpha, beta, gamma,
xi_par, xi_perp whose values have ``.real``/``.imag``.  That is a :class:`dynamics.coefficients.
Coefficients` (complex doubles; dF may then be a numpy array), :func:`mp_set` (mpmath numbers at
the verified digits) or :func:`interval_set` (mpmath intervals that carry the coefficients'
verification error, from which :func:`verified_thresholds` counts the digits of each threshold).

Formulas are written with real and imaginary parts spelled out, as the paper prints them, so the
same code runs on all three number types.

The doctests use a toy coefficient set with round numbers (``_TOY``, not the filament's).
"""
from __future__ import annotations

from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np
from mpmath import mp
from mpmath.ctx_iv import MPIntervalContext

from .coefficients import COMPLEX_NAMES, Coefficients


#: round-number coefficients for the doctests only (the filament's come from coefficients.json)
_TOY = SimpleNamespace(alpha=-4 - 3j, beta=-5 + 3j, gamma=1 + 0.5j, xi_par=0.3 + 0.1j,
                       xi_perp=0.1 - 0.05j)


def _sqrt(x):
    """Square root for float/ndarray, mpmath mpf, or mpmath interval."""
    if isinstance(x, mp.mpf):
        return mp.sqrt(x)
    if type(x).__name__ == "ivmpf":
        return x.ctx.sqrt(x)          # the interval's own context (see interval_context)
    with np.errstate(invalid="ignore"):   # NaN below a threshold: the state does not exist
        return np.sqrt(x)


# ---------------------------------------------------------------------------------------------
# coefficient sets in other number types
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class _Z:
    """A complex number as a (real, imag) pair of any real type (here: mpmath intervals)."""
    real: object
    imag: object


def mp_set(coeffs: Coefficients):
    """The coefficients as mpmath complex numbers (at the current mpmath precision)."""
    coeffs.require_shear()
    return SimpleNamespace(**{n: coeffs.values[n].mpc() for n in COMPLEX_NAMES})


def interval_context(dps):
    """A private mpmath interval context at ``dps`` digits.

    mpmath's shared ``iv`` context has no ``workdps()``; setting its precision would change it
    for every other user, so interval work here runs in a context of its own.
    """
    ctx = MPIntervalContext()
    ctx.dps = dps
    return ctx


def interval_set(coeffs: Coefficients, ctx=None):
    """The coefficients as pairs of intervals (of context ``ctx``, default a private context 20
    digits beyond the coefficients') covering their verification error."""
    coeffs.require_shear()
    if ctx is None:
        ctx = interval_context(max(coeffs.values[n].digits for n in COMPLEX_NAMES) + 20)
    return SimpleNamespace(**{n: _Z(*coeffs.values[n].interval(ctx)) for n in COMPLEX_NAMES})


# ---------------------------------------------------------------------------------------------
# Section 5.1: Hopf thresholds of steady deflection, eq. (thresholds)
# ---------------------------------------------------------------------------------------------
def dF_par(c, G2=1):
    """Longitudinal Hopf threshold, eq. (thresholds a): dF_par = xi_par_r / gamma_r * G^2.

    >>> round(dF_par(_TOY, G2=4), 12)
    1.2
    """
    return c.xi_par.real / c.gamma.real * G2


def dF_perp(c, G2=1):
    """Transverse Hopf threshold, eq. (thresholds b): dF_perp = xi_perp_r / gamma_r * G^2.

    >>> round(dF_perp(_TOY), 12)
    0.1
    """
    return c.xi_perp.real / c.gamma.real * G2


def dF_W(c, G2=1):
    """Secondary threshold of transverse beating, eq. (threshold W):

        dF_W = dF_perp + G^2 (alpha_r + beta_r) / (2 gamma_r) |xi_par - xi_perp|^2 / Re[conj(alpha)(xi_par - xi_perp)].

    >>> round(dF_W(_TOY), 12)     # 0.1 + (-9/2) (0.0625 / -1.25)
    0.325
    """
    dr = c.xi_par.real - c.xi_perp.real
    di = c.xi_par.imag - c.xi_perp.imag
    ar, ai, br, gr = c.alpha.real, c.alpha.imag, c.beta.real, c.gamma.real
    return dF_perp(c, G2) + G2 * (ar + br) / (2 * gr) * (dr * dr + di * di) / (ar * dr + ai * di)


# ---------------------------------------------------------------------------------------------
# Section 5.2: longitudinal and transverse beating, eqs. (mag nu long), (mag nu trans)
# ---------------------------------------------------------------------------------------------
def beating(c, dF, G2=1, direction="x"):
    """(B, nu) of longitudinal (direction 'x', eq. mag nu long) or transverse ('y', eq. mag nu
    trans) beating, A = B e^(i nu t) e_direction:

        B^2 = gamma_r (dF - dF_thr) / (-(alpha_r + beta_r)),
        nu  = (gamma_i - k gamma_r) dF + k gamma_r dF_thr - xi_i G^2,   k = (alpha_i + beta_i)/(alpha_r + beta_r),

    with (xi, dF_thr) = (xi_par, dF_par) or (xi_perp, dF_perp).  Exists for dF > dF_thr.

    >>> B, nu = beating(_TOY, 1.2, direction="y")       # B^2 = (1.2 - 0.1)/9
    >>> print(round(float(B ** 2), 12), round(float(nu), 12))
    0.122222222222 0.65
    """
    xi, thr = {"x": (c.xi_par, dF_par(c, G2)), "y": (c.xi_perp, dF_perp(c, G2))}[direction]
    sr = c.alpha.real + c.beta.real
    k = (c.alpha.imag + c.beta.imag) / sr
    B = _sqrt(c.gamma.real * (dF - thr) / (-sr))
    nu = (c.gamma.imag - k * c.gamma.real) * dF + k * c.gamma.real * thr - xi.imag * G2
    return B, nu


def free_beating(c, dF):
    """Shear-free beating, eq. (beating free): |A| = sqrt(gamma_r dF / (-(alpha_r + beta_r))),
    nu = dF (gamma_i - gamma_r (alpha_i + beta_i)/(alpha_r + beta_r)); any beating plane.

    >>> print([round(float(x), 12) for x in free_beating(_TOY, 0.9)])
    [0.316227766017, 0.45]
    """
    sr = c.alpha.real + c.beta.real
    B = _sqrt(c.gamma.real * dF / (-sr))
    nu = dF * (c.gamma.imag - c.gamma.real * (c.alpha.imag + c.beta.imag) / sr)
    return B, nu


def free_whirling(c, dF):
    """Shear-free circular whirling, eq. (whirling free): A = b e^(i theta)(e_x +- i e_y) with
    b = sqrt(gamma_r dF / (-2 beta_r)), nu = dF (gamma_i - gamma_r beta_i / beta_r).

    >>> print([round(float(x), 12) for x in free_whirling(_TOY, 1.0)])
    [0.316227766017, 1.1]
    """
    b = _sqrt(c.gamma.real * dF / (-2 * c.beta.real))
    nu = dF * (c.gamma.imag - c.gamma.real * c.beta.imag / c.beta.real)
    return b, nu


# ---------------------------------------------------------------------------------------------
# Section 5.3: growth rates of the beating states
# ---------------------------------------------------------------------------------------------
def _kappa(c, G2):
    return (c.xi_par.real - c.xi_perp.real) * G2, (c.xi_par.imag - c.xi_perp.imag) * G2


def out_of_plane_quadratic(c, dF, G2=1, direction="x"):
    """Coefficients (p, q) of sigma^2 + p sigma + q = 0 for out-of-plane perturbations of beating.

    Longitudinal beating (direction 'x'), eq. (quadratic ay long):
        p = 2(alpha_r B^2 - kappa_r),  q = |kappa|^2 - 2 B^2 (alpha_r kappa_r + alpha_i kappa_i);
    transverse beating ('y'), eq. (quadratic ax trans): kappa -> -kappa,
    with kappa = (xi_par - xi_perp) G^2 and B = B_par or B_perp.

    >>> print([round(float(x), 12) for x in out_of_plane_quadratic(_TOY, 1.2, direction="y")])
    [-0.577777777778, -0.243055555556]
    """
    B, _ = beating(c, dF, G2, direction)
    kr, ki = _kappa(c, G2)
    sgn = 1 if direction == "x" else -1
    kr, ki = sgn * kr, sgn * ki
    B2 = B * B
    p = 2 * (c.alpha.real * B2 - kr)
    q = kr * kr + ki * ki - 2 * B2 * (c.alpha.real * kr + c.alpha.imag * ki)
    return p, q


def out_of_plane_rates(c, dF, G2=1, direction="x"):
    """The two roots of :func:`out_of_plane_quadratic` (complex numpy array, larger real part first)."""
    p, q = out_of_plane_quadratic(c, dF, G2, direction)
    p, q = np.asarray(p, dtype=complex), np.asarray(q, dtype=complex)
    disc = np.sqrt(p * p - 4 * q)
    return np.stack([(-p + disc) / 2, (-p - disc) / 2], axis=-1)


def in_plane_rates(c, dF, G2=1, direction="x"):
    """In-plane growth rates of beating, eq. (ax sigma long): sigma = 0 (Goldstone) and
    2 (alpha_r + beta_r) B^2."""
    B, _ = beating(c, dF, G2, direction)
    s2 = 2 * (c.alpha.real + c.beta.real) * B * B
    return np.stack([np.zeros_like(np.asarray(s2, dtype=float)), np.asarray(s2, dtype=float)], axis=-1)


# ---------------------------------------------------------------------------------------------
# thresholds with verified digits
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Verified:
    """A real number known to within ``radius``; ``digits`` significant digits are verified."""
    value: object
    radius: object
    digits: int

    def __str__(self):
        return mp.nstr(self.value, max(self.digits, 1), strip_zeros=False)


def _verified(x) -> Verified:
    """Midpoint, radius and verified significant digits of an mpmath interval."""
    dps = x.ctx.dps
    with mp.workdps(dps):
        lo, hi = mp.mpf(x.a), mp.mpf(x.b)
        mid, rad = (lo + hi) / 2, (hi - lo) / 2
        if rad == 0:
            d = dps
        elif mid == 0:
            d = 0
        else:
            d = int(mp.floor(mp.log10(abs(mid) / rad)))
        return Verified(mid, rad, max(d, 0))


def verified_thresholds(coeffs: Coefficients) -> dict:
    """dF_par/G^2, dF_perp/G^2, dF_W/G^2 and (dF_W - dF_par)/G^2 with their verified digits.

    Evaluated in interval arithmetic on intervals that cover each coefficient's verification
    error (:meth:`~dynamics.coefficients.Value.radius`), so the digits counted are those that the
    coefficients' digits support (about the smallest of the coefficients' digits).
    """
    coeffs.require_shear()
    c = interval_set(coeffs, interval_context(max(coeffs.values[n].digits for n in COMPLEX_NAMES) + 20))
    out = {"dF_par": dF_par(c), "dF_perp": dF_perp(c), "dF_W": dF_W(c)}
    out["dF_W_minus_dF_par"] = out["dF_W"] - out["dF_par"]
    return {k: _verified(v) for k, v in out.items()}
