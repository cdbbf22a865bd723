"""Exact planar beating of the full model at G = 0: a periodic orbit by Fourier collocation in time.

In the xz plane (the in-plane block of ``model``) a beating state u(s, tau), tau = Omega t, is
2 pi-periodic in tau.  Sampling tau_j = 2 pi j / n_t and differentiating with the Fourier
spectral matrix D_tau, the orbit solves

    R(U_j, Omega (D_tau U)_j; force, 0, c) = 0,   j = 0..n_t - 1,

with the gauge Im X_1 = 0 and the amplitude Re X_1 = a, X_1 the first Fourier coefficient of the
tip's x-coordinate: the unknowns (U, Omega, force) form a square system, solved by Newton from
the linear mode.  The amplitude equation's beating (eq. (beating free)) with A = a e_x predicts

    force - Fc = d1 a^2 + O(a^4),  Omega - omega = nu = n1 a^2 + O(a^4),  alpha + beta = i n1 - gamma d1,

so :func:`alpha_beta_from_beating` checks alpha + beta independently of ``normalform`` (and with
beta from ``whirling``, alpha).
"""
from __future__ import annotations

import numpy as np

from . import model
from .normalform import critical_modes
from .steady import newton
from .whirling import richardson

__all__ = ["fourier_diff_matrix", "beating_orbit", "alpha_beta_from_beating"]


def fourier_diff_matrix(n):
    """Spectral d/dtau on n (even) equispaced points of [0, 2 pi): (D)_jk = (-1)^(j-k) cot((j-k) h/2) / 2."""
    if n % 2:
        raise ValueError("n_t must be even")
    h = 2 * np.pi / n
    j = np.arange(n)
    d = (j[:, None] - j[None, :]) % n
    D = np.zeros((n, n))
    off = d != 0
    D[off] = 0.5 * (-1.0) ** d[off] / np.tan(d[off] * h / 2)
    return D


def beating_orbit(N, n_t, a, c, Fc, omega, modes=None, guess=None, actuation=model.TIP):
    """(U (n_t, 12(N+1)), Omega, force) of planar beating with first tip harmonic a (module
    docstring); ``actuation`` as ``model``'s."""
    u0, J0, B0, lam, qx, qy, px = modes or critical_modes(N, Fc, c, actuation)
    ix = model.block_indices(N, "in")
    m = len(ix)
    tau = 2 * np.pi * np.arange(n_t) / n_t
    Dt = fourier_diff_matrix(n_t)
    itx = N                                       # r_x at the tip: state index N (component 0)
    k_tip = int(np.nonzero(ix == itx)[0][0])      # its index inside the block
    e1 = np.exp(-1j * tau) / n_t                  # X_1 = sum_j e1_j x_tip(tau_j)
    if guess is None:
        U = np.array([u0 + a * 2 * np.real(qx * np.exp(1j * t)) for t in tau])[:, ix]
        guess = np.concatenate([U.reshape(-1), [omega, Fc]])

    def full(Ub):
        Uf = np.tile(u0 * 0, (n_t, 1))
        Uf[:, ix] = Ub
        return Uf

    def fun(X):
        Ub = X[: n_t * m].reshape(n_t, m)
        Om, F = X[-2], X[-1]
        Uf = full(Ub)
        Ut = Om * (Dt @ Uf)
        R = np.array([model.residual(Uf[j], Ut[j], F, 0.0, c, actuation)[ix] for j in range(n_t)])
        X1 = e1 @ Ub[:, k_tip]
        return np.concatenate([R.reshape(-1), [X1.imag, X1.real - a]])

    def jac(X):
        Ub = X[: n_t * m].reshape(n_t, m)
        Om, F = X[-2], X[-1]
        Uf = full(Ub)
        Ut = Om * (Dt @ Uf)
        K = np.zeros((n_t * m + 2, n_t * m + 2))
        for j in range(n_t):
            Ju, Jt = model.jacobians(Uf[j], Ut[j], F, 0.0, c, actuation)
            Ju, Jt = Ju[np.ix_(ix, ix)], Jt[np.ix_(ix, ix)]
            rows = slice(j * m, (j + 1) * m)
            for k in range(n_t):
                blk = Om * Dt[j, k] * Jt
                if j == k:
                    blk = blk + Ju
                K[rows, k * m:(k + 1) * m] = blk
            K[rows, -2] = Jt @ (Dt[j] @ Ub)
            K[rows, -1] = model.residual_dforce(Uf[j], actuation)[ix]
        K[-2, k_tip: n_t * m: m] = e1.imag
        K[-1, k_tip: n_t * m: m] = e1.real
        return K

    X = newton(fun, jac, guess, tol=1e-14)
    return full(X[: n_t * m].reshape(n_t, m)), X[-2], X[-1]


def alpha_beta_from_beating(N, n_t, c, Fc, omega, gamma, a0=0.04, levels=4, actuation=model.TIP):
    """alpha + beta from beating at a^2 = a0^2 / 2^k, k < levels, Richardson in a^2.

    Returns (alpha + beta, rows (a, force - Fc, nu, raw estimate), Richardson columns).
    """
    modes = critical_modes(N, Fc, c, actuation)
    a2 = a0**2 / 2.0 ** np.arange(levels)
    rows, ests = [], []
    for h in a2:
        a = np.sqrt(h)
        U, Om, F = beating_orbit(N, n_t, a, c, Fc, omega, modes, actuation=actuation)
        est = (1j * (Om - omega) - gamma * (F - Fc)) / h
        rows.append((a, F - Fc, Om - omega, est))
        ests.append(est)
    cols = richardson(a2, ests)
    return cols[-1][0], rows, cols
