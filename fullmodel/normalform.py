"""Cubic coefficients alpha, beta of the amplitude equation from the discretised full model at G = 0.

Not the multiple-scales derivation of the paper's appendix: a Poincare-Lindstedt expansion of a
periodic orbit of the discretised DAE R(u, u_t) = 0 itself (a numerical normal form at the double
Hopf pair +- i omega of the straight state).  With fast phase tau = Omega t,

    u = u_0 + eps u_1 + eps^2 u_2 + eps^3 u_3 + ...,
    force = Fc + eps^2 F_2,   Omega = omega + eps^2 Omega_2,
    u_1 = Q e^(i tau) + c.c.,   Q = a_x q_x + a_y q_y,

where q_x, q_y are the right eigenvectors of P(i omega) = J + i omega B in the x and y directions,
scaled so that their tip displacement is e_x, e_y (varphi(1) = 1): A = eps (a_x e_x + a_y e_y).
Order eps^2: (J + i k omega B) u_2k = -N_2k for the harmonics k = 0, +-2 of the quadratic terms
(the first harmonic of N_2 vanishes).  Order eps^3, first harmonic, projected on the left
eigenvector p_x (p_x^H P(i omega) = 0):

    p_x^H N_31 + (i Omega_2 - gamma F_2) p_x^H B q_x = 0,

using p_x^H (dP/dforce) q_x = -gamma p_x^H B q_x.  Comparing with the x component of the
amplitude equation (eq. (amplitude steady)) at G = 0,

    i nu = gamma dF + alpha (A.A) A_x^* / A_x + beta (A^*.A),

beating (a_x = 1, a_y = 0) gives kappa = i Omega_2 - gamma F_2 = alpha + beta, circular whirling
(a_x = 1, a_y = i, A.A = 0) gives kappa = 2 beta.  N_2k, N_31 are Taylor coefficients in eps of R
along the truncated series, taken exactly by a discrete Cauchy integral (R is polynomial), and
harmonics in tau by an exact discrete Fourier transform (R along the series is a trigonometric
polynomial of degree <= 6 in tau).

Nothing above depends on where the follower load acts: under the distributed load
(``actuation`` = :data:`fullmodel.model.DISTRIBUTED`, force = its density, Fc its critical value)
the same expansion of the same residual gives that problem's alpha, beta.
"""
from __future__ import annotations

import numpy as np

from . import model
from .series import taylor_coefficients
from .stability import critical_eigenpairs, left_eigenvector, pencil

__all__ = ["critical_modes", "cubic_rate", "alpha_beta", "rotate_quarter"]

_NTAU = 16  # > 2 * 6 + 1: the first harmonic of a degree-6 trigonometric polynomial is exact


def rotate_quarter(v):
    """Rotate every vector field of a state by +pi/2 about e_z: (x, y, z) -> (-y, x, z).

    The straight state is invariant, so this maps an x-mode to a y-mode (the O(2) symmetry).
    """
    f = model.unpack(v).copy()
    for k in (0, 3, 6, 9):
        fx, fy = f[k].copy(), f[k + 1].copy()
        f[k], f[k + 1] = -fy, fx
    return f.reshape(-1)


def _embed(vec, N, block):
    out = np.zeros(model.state_size(N), dtype=complex)
    out[model.block_indices(N, block)] = vec
    return out


def critical_modes(N, Fc, c, actuation=model.TIP):
    """(u0, J, B, omega, q_x, q_y, p_x): straight state, full pencil and critical eigenvectors.

    q_x from the in-plane block, scaled to tip displacement e_x; q_y its quarter rotation; p_x the
    in-plane left eigenvector, y^H B q_x = 1.  All in the full 12 (N + 1) space.
    """
    u0 = model.straight_state(N, Fc, actuation)
    lam, xb = critical_eigenpairs(N, Fc, c, actuation)["in"]
    Jb, Bb = pencil(u0, Fc, 0.0, c, "in", actuation)
    yb = left_eigenvector(Jb, Bb, lam, xb)
    qx = _embed(xb, N, "in")
    qx /= model.tip_position(qx)[0]
    px = _embed(yb, N, "in")
    qy = rotate_quarter(qx)
    J, B = pencil(u0, Fc, 0.0, c, actuation=actuation)
    return u0, J, B, lam, qx, qy, px


def _harmonics(samples):
    """Fourier coefficients c_k (k = 0..n-1, negative k wrapped) of samples on tau_j = 2 pi j / n."""
    return np.fft.fft(samples, axis=0) / samples.shape[0]


def _eps_coefficient(series, omega, Fc, c, order, actuation=model.TIP):
    """eps^order coefficient of R(sum eps^k u_k(tau), omega sum eps^k d_tau u_k(tau)), sampled in tau.

    ``series`` is a list of harmonic dicts {k: vector} for u_1, u_2, ...; returns (n_tau, size).
    """
    tau = 2 * np.pi * np.arange(_NTAU) / _NTAU
    degree = 3 * len(series)
    u0 = model.straight_state(model.unpack(series[0][1]).shape[1] - 1, Fc, actuation)
    out = []
    for tj in tau:
        terms = [sum(v * np.exp(1j * k * tj) for k, v in h.items()) for h in series]
        dterms = [sum(1j * k * omega * v * np.exp(1j * k * tj) for k, v in h.items()) for h in series]

        def R_eps(e):
            u = u0 + sum(e ** (m + 1) * x for m, x in enumerate(terms))
            ut = sum(e ** (m + 1) * x for m, x in enumerate(dterms))
            return model.residual(u, ut, Fc, 0.0, c, actuation)

        out.append(taylor_coefficients(R_eps, degree, points=degree + 2)[order])
    return np.array(out)


def cubic_rate(N, Fc, c, ax, ay, modes=None, actuation=model.TIP):
    """kappa = i Omega_2 - gamma F_2 for the periodic orbit with A = eps (ax e_x + ay e_y) (module docstring).

    Returns (kappa, check) where check is the size of the spurious first harmonic at eps^2
    (zero in exact arithmetic: quadratic terms only make harmonics 0 and 2).
    """
    u0, J, B, omega, qx, qy, px = modes or critical_modes(N, Fc, c, actuation)
    omega = omega.imag
    Q = ax * qx + ay * qy
    u1 = {1: Q, -1: Q.conj()}
    N2 = _harmonics(_eps_coefficient([u1], omega, Fc, c, 2, actuation))
    nt = _NTAU
    u2 = {}
    for k in (0, 2, -2):
        u2[k] = np.linalg.solve(J + 1j * k * omega * B, -N2[k % nt])
    check = np.abs(N2[1]).max() / np.abs(N2).max()
    N3 = _harmonics(_eps_coefficient([u1, u2], omega, Fc, c, 3, actuation))
    kappa = -np.vdot(px, N3[1]) / np.vdot(px, B @ qx)
    return kappa, check


def alpha_beta(N, Fc, c, actuation=model.TIP):
    """(alpha, beta): beating gives alpha + beta, circular whirling 2 beta (module docstring)."""
    modes = critical_modes(N, Fc, c, actuation)
    k_beat, _ = cubic_rate(N, Fc, c, 1.0, 0.0, modes, actuation)
    k_whirl, _ = cubic_rate(N, Fc, c, 1.0, 1j, modes, actuation)
    beta = k_whirl / 2
    return k_beat - beta, beta
