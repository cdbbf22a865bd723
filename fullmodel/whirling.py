"""Exact circular whirling of the full model at G = 0: a steady state in a rotating frame.

A shape rotating rigidly about e_z at angular velocity Omega has u_t = Omega e_z x u for every
vector field (r, t, Fint, M), so R(u, Omega E u; force, 0, c) = 0 with E = (e_z x) is a steady
problem.  Its rotational gauge is fixed by tip_y = 0 and its amplitude by tip_x = rho (the tip
circle's radius); the unknowns are (u, Omega, force): a square system solved by Newton from the
linear mode.  As rho -> 0 the amplitude equation (eq. (whirling free)) with A = a (e_x + i e_y),
rho = 2 a, predicts

    force - Fc = d1 a^2 + O(a^4),   -Omega - omega = nu = n1 a^2 + O(a^4),   2 beta = i n1 - gamma d1,

(the rotation is clockwise seen from above, Omega < 0, for this A).  :func:`beta_from_whirling`
extrapolates d1, n1 in a^2 (Richardson) and so checks beta independently of ``normalform``.
"""
from __future__ import annotations

import numpy as np

from . import model
from .normalform import critical_modes
from .steady import newton

__all__ = ["rotation_matrix", "whirling_state", "beta_from_whirling", "richardson"]


def rotation_matrix(N):
    """E with (E u) = e_z x (each vector field of u): (x, y, z) -> (-y, x, 0)."""
    n = N + 1
    E = np.zeros((model.N_FIELDS, n, model.N_FIELDS, n))
    I = np.eye(n)
    for k in (0, 3, 6, 9):
        E[k, :, k + 1, :] = -I
        E[k + 1, :, k, :] = I
    return E.reshape(model.state_size(N), model.state_size(N))


def whirling_state(N, rho, c, Fc, omega, modes=None, guess=None, actuation=model.TIP):
    """(u, Omega, force) of the circular whirling with tip radius rho (module docstring);
    ``actuation`` as ``model``'s (force the distributed load's density under it)."""
    u0, J0, B0, lam, qx, qy, px = modes or critical_modes(N, Fc, c, actuation)
    E = rotation_matrix(N)
    n = N + 1
    itx, ity = 0 * n + N, 1 * n + N     # tip x and y in the state vector
    size = model.state_size(N)
    if guess is None:
        a = rho / 2
        guess = np.concatenate([u0 + 2 * a * (qx.real - qy.imag), [-omega, Fc]])

    def fun(X):
        u, Om, F = X[:size], X[size], X[size + 1]
        R = model.residual(u, Om * (E @ u), F, 0.0, c, actuation)
        return np.concatenate([R, [u[ity], u[itx] - rho]])

    def jac(X):
        u, Om, F = X[:size], X[size], X[size + 1]
        Ju, Jt = model.jacobians(u, Om * (E @ u), F, 0.0, c, actuation)
        K = np.zeros((size + 2, size + 2))
        K[:size, :size] = Ju + Om * (Jt @ E)
        K[:size, size] = Jt @ (E @ u)
        K[:size, size + 1] = model.residual_dforce(u, actuation)
        K[size, ity] = 1.0
        K[size + 1, itx] = 1.0
        return K

    X = newton(fun, jac, guess, tol=1e-14)
    return X[:size], X[size], X[size + 1]


def richardson(h, values, ratio=2.0):
    """Richardson table in h (values = f(h_k) with h_k = h_0 / ratio^k, f = f0 + f1 h + ...).

    Returns the list of columns; column j removes the h^1..h^j terms.
    """
    cols = [np.asarray(values, dtype=complex)]
    for j in range(1, len(values)):
        prev = cols[-1]
        fac = ratio**j
        cols.append((fac * prev[1:] - prev[:-1]) / (fac - 1))
    return cols


def beta_from_whirling(N, c, Fc, omega, gamma, a0=0.04, levels=5, actuation=model.TIP):
    """beta from exact whirling at a^2 = a0^2 / 2^k, k < levels, Richardson in a^2.

    Returns (beta, table) with table rows (a, force - Fc, nu, beta estimate at that a).
    """
    modes = critical_modes(N, Fc, c, actuation)
    a2 = a0**2 / 2.0 ** np.arange(levels)
    rows = []
    ests = []
    for h in a2:
        a = np.sqrt(h)
        u, Om, F = whirling_state(N, 2 * a, c, Fc, omega, modes, actuation=actuation)
        d1, n1 = (F - Fc) / h, (-Om - omega) / h
        b = (1j * n1 - gamma * d1) / 2
        rows.append((a, F - Fc, -Om - omega, b))
        ests.append(b)
    cols = richardson(a2, ests)
    return cols[-1][0], rows, cols
