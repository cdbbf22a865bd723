"""Filament shapes near onset with shear, eq. (near onset with shear):

    r(s, t) = s e_z + G ell_c(s) e_x + (e^(i omega t) varphi(s) A(t) + c.c.),

for any amplitude A = (A_x, A_y) (a quasi-steady state contributes A(t) = e^(i nu t) Abar; over one
fast period the slow phase is a constant and is absorbed in omega t).  varphi (eq. phi def text,
varphi(1) = 1) and ell_c (eq. ell solution at F = Fc) come from the "modes" entry of
coefficients.json (double precision), else from the public functions
numerics.linear.eigenfunction and numerics.deflection.ell_modes.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .coefficients import CoefficientsMissing, Coefficients


@dataclass(frozen=True)
class Modes:
    """varphi(s) = sum coefs e^(roots s); ell_c(s) = sum poly[k] s^k + sum ell_coefs e^(ell_roots s)."""
    omega: float
    Fc: float
    roots: np.ndarray
    coefs: np.ndarray
    poly: np.ndarray
    ell_roots: np.ndarray
    ell_coefs: np.ndarray

    def varphi(self, s):
        s = np.asarray(s, dtype=float)
        return np.exp(np.multiply.outer(s, self.roots)) @ self.coefs

    def ell(self, s):
        s = np.asarray(s, dtype=float)
        pol = np.polynomial.polynomial.polyval(s, self.poly)
        return pol + np.real(np.exp(np.multiply.outer(s, self.ell_roots)) @ self.ell_coefs)


def _c(pairs):
    return np.array([complex(a, b) for a, b in pairs])


def modes(coeffs: Coefficients) -> Modes:
    """:class:`Modes` from coeffs.modes, or computed by derivation's public functions."""
    Fc, omega = coeffs.real("Fc"), coeffs.real("omega")
    m = coeffs.modes or {}
    if "varphi" in m and "ell" in m:
        vp, el = m["varphi"], m["ell"]
        return Modes(omega, Fc, _c(vp["roots"]), _c(vp["coefs"]), np.array(el["poly"], float),
                     _c(el["roots"]), _c(el["coefs"]))
    try:
        from mpmath import mp

        from numerics.deflection import ell_modes
        from numerics.linear import eigenfunction
    except ImportError as exc:  # pragma: no cover - derivation is part of the project
        raise CoefficientsMissing("no mode data in coefficients.json; run `make derive`") from exc
    with mp.workdps(30):
        vp = eigenfunction(coeffs.values["Fc"].mpc().real, coeffs.values["omega"].mpc().real)
        el = ell_modes(coeffs.values["Fc"].mpc().real)
        return Modes(omega, Fc, np.array([complex(z) for z in vp.roots]),
                     np.array([complex(z) for z in vp.coefs]), np.array([float(p) for p in el.poly]),
                     np.array([complex(z) for z in el.roots]), np.array([complex(z) for z in el.coefs]))


def centreline(m: Modes, A, G, phase, s=None):
    """r(s, t) of eq. (near onset with shear), shape (n_phase, n_s, 3), at fast phases omega t.

    ``A`` (complex (2,)) and ``G`` in the same units (e.g. A/G and 1 for the scaled pictures of
    Fig. 6, where horizontal displacements are scaled by G).
    """
    s = np.linspace(0, 1, 101) if s is None else np.asarray(s, dtype=float)
    phase = np.atleast_1d(np.asarray(phase, dtype=float))
    A = np.asarray(A, dtype=complex)
    vp = m.varphi(s)                                       # (n_s,)
    osc = 2 * np.real(np.exp(1j * phase)[:, None, None] * vp[None, :, None] * A[None, None, :])
    r = np.zeros((len(phase), len(s), 3))
    r[..., 0] = G * m.ell(s)[None, :] + osc[..., 0]
    r[..., 1] = osc[..., 1]
    r[..., 2] = s[None, :]
    return r


def tip_orbit(m: Modes, A, G, n=200):
    """Horizontal tip positions over one period (n, 2): G ell_c(1) e_x + 2 Re(e^(i theta) A)."""
    return centreline(m, A, G, np.linspace(0, 2 * np.pi, n), s=[1.0])[:, 0, :2]
