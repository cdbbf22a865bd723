"""Amplitude-equation coefficients from the full model, each with an error estimate.

Definitions (paper eq. (amplitude shear), A normalised by varphi(1) = 1, growth e^(lambda t)):

* Fc, omega: the shear-free Hopf point, lambda = +- i omega at F = Fc (``stability.threshold_G0``);
* gamma = d lambda/dF at (Fc, G = 0): left/right eigenvector perturbation (``stability.force_rate``);
* xi_par, xi_perp: lambda = i omega - xi G^2 + O(G^4) at F = Fc in the in-plane / out-of-plane
  block: second-order perturbation along the exact steady series (``stability.shear_rate2``);
* alpha, beta: cubic coefficients from a Poincare-Lindstedt expansion of the discretised DAE
  (``normalform``).

Error estimate: every number is computed at two resolutions N_check < N; the reported value is
the one at N and its error estimate is |v(N) - v(N_check)| (floored at 1e-14 |v|, the
double-precision level of these computations).  With spectral convergence that bounds the error
of the N value generously.

>>> r = coefficients(0.5, N=16, N_check=12)
>>> round(r["gamma"].value.real, 6), r["gamma"].error < 1e-4
(7.344803, True)
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .model import TIP
from .normalform import alpha_beta
from .stability import shear_rate2, threshold_G0

__all__ = ["Estimate", "raw_coefficients", "coefficients", "NAMES", "MEANING", "significant"]

NAMES = ("Fc", "omega", "gamma", "xi_par", "xi_perp", "alpha", "beta")
MEANING = {
    "Fc": "shear-free critical follower force F (lambda = +- i omega there)",
    "omega": "angular frequency of the neutral mode at Fc (Im lambda)",
    "gamma": "d lambda / dF at (Fc, G = 0); lambda the growth rate of e^(lambda t)",
    "xi_par": "lambda = i omega - xi_par G^2 + O(G^4) at F = Fc, in-plane (xz) block",
    "xi_perp": "lambda = i omega - xi_perp G^2 + O(G^4) at F = Fc, out-of-plane (y) block",
    "alpha": "cubic coefficient of A^* (A.A) in dA/dt, A normalised by varphi(1) = 1 (tip amplitude)",
    "beta": "cubic coefficient of A (A^*.A) in dA/dt, A normalised by varphi(1) = 1 (tip amplitude)",
}
_FLOOR = 1e-14


@dataclass(frozen=True)
class Estimate:
    """A computed number, its estimated absolute error and how that was estimated."""
    value: complex
    error: float
    method: str


def raw_coefficients(c, N, actuation=TIP):
    """{name: value} of :data:`NAMES` at drag anisotropy c and resolution N (no error estimate);
    under the distributed load (``actuation``) Fc is the critical load density, gamma = d lambda/dF
    per unit density."""
    Fc, omega, gamma = threshold_G0(N, c, actuation=actuation)
    xi_par = -shear_rate2(N, Fc, c, "in", actuation=actuation)[2]
    xi_perp = -shear_rate2(N, Fc, c, "out", actuation=actuation)[2]
    alpha, beta = alpha_beta(N, Fc, c, actuation)
    return {"Fc": Fc, "omega": omega, "gamma": complex(gamma), "xi_par": complex(xi_par),
            "xi_perp": complex(xi_perp), "alpha": complex(alpha), "beta": complex(beta)}


def coefficients(c, N=32, N_check=24, actuation=TIP):
    """{name: Estimate}: values at N, errors from the difference with N_check (module docstring)."""
    if not 0 <= c < 1:
        raise ValueError("drag anisotropy c must lie in [0, 1)")
    if N_check >= N:
        raise ValueError("N_check must be smaller than N")
    hi = raw_coefficients(c, N, actuation)
    lo = raw_coefficients(c, N_check, actuation)
    out = {}
    for k in NAMES:
        err = max(abs(hi[k] - lo[k]), _FLOOR * abs(hi[k]))
        out[k] = Estimate(hi[k], float(err), f"difference between N = {N} and N = {N_check}")
    return out


def significant(value, error):
    """Round a real number to the last decimal its absolute error supports (one guard digit less).

    >>> significant(7.34480256113741, 3e-9)
    '7.34480256'
    >>> significant(-451.0376539681, 2e-6)
    '-451.03765'
    """
    value = float(value)
    if error <= 0 or not np.isfinite(error):
        return repr(value)
    decimals = int(np.floor(-np.log10(error)))
    # round at the decade of the error: the last printed digit is uncertain by at most a few units
    if decimals <= 0:
        q = 10.0 ** (-decimals)
        return f"{round(value / q) * q:.0f}"
    return f"{value:.{decimals}f}"
