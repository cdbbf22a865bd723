"""Steady sheared states of the full model: R(u, 0; force, G, c) = 0 by Newton, and their G-series.

With r_t = 0 the system of ``model`` is the exact nonlinear steady deflection in the xz plane
(paper Section 3.2 linearises it: r ~ s e_z + G ell(s) e_x, eqs. (steady deflection), (steady bvp)).
Newton starts from the straight state (eq. (base state)), exact at G = 0, and continues in G.
Every function takes the ``actuation`` of :mod:`fullmodel.model` (the tip follower force by
default, or the distributed follower load of density ``force``).

>>> import numpy as np
>>> u = steady_state(24, force=10.0, G=1.0, c=0.5)
>>> round(float(tip_deflection(u)), 10)   # tip x; G ell(1; 10) = 0.0472510518 (linear theory)
0.0471053758
"""
from __future__ import annotations

import numpy as np
import scipy.linalg as sla

from . import model
from .series import taylor_coefficients

__all__ = ["newton", "steady_state", "tip_deflection", "force_derivative", "shear_series"]


class ConvergenceError(RuntimeError):
    """Newton's method did not converge."""


def newton(fun, jac, x0, tol=1e-13, maxiter=30):
    """Newton's method for fun(x) = 0; stops when the step is below tol (1 + |x|), max norm.

    Quadratic convergence is checked implicitly: failure to reach tol within maxiter raises.
    """
    x = np.array(x0, dtype=np.result_type(x0, float))
    for _ in range(maxiter):
        dx = np.linalg.solve(jac(x), -fun(x))
        x = x + dx
        if not np.all(np.isfinite(x)):
            break
        if np.abs(dx).max() <= tol * (1 + np.abs(x).max()):
            return x
    raise ConvergenceError("Newton did not converge")


def _steady_newton(u0, force, G, c, actuation=model.TIP):
    zero = np.zeros_like(u0)
    return newton(lambda u: model.residual(u, zero, force, G, c, actuation),
                  lambda u: model.jacobian_u(u, zero, force, G, c, actuation), u0)


def steady_state(N, force, G, c, guess=None, G_guess=0.0, actuation=model.TIP):
    """The steady state at (force, G, c), resolution N: R(u, 0) = 0 (Newton, continuation in G).

    ``guess`` is a steady state at shear ``G_guess`` (default: the straight state at G = 0).
    The continuation step in G halves when Newton fails and grows after each success.
    """
    model.check_parameters(force, G, c)
    u = model.straight_state(N, force, actuation) if guess is None else np.asarray(guess, dtype=float)
    g0 = 0.0 if guess is None else float(G_guess)
    if G == g0:
        return _steady_newton(u, force, G, c, actuation)
    step = min(abs(G - g0), 2.0)
    g = g0
    while g != G:
        g_new = g + np.sign(G - g) * min(step, abs(G - g))
        try:
            u = _steady_newton(u, force, g_new, c, actuation)
            g = g_new
            step *= 1.5
        except ConvergenceError:
            step /= 2
            if step < 1e-6:
                raise
    return u


def tip_deflection(u):
    """x-coordinate of the tip, r(1).e_x."""
    return model.tip_position(u)[0]


def force_derivative(u, force, G, c, actuation=model.TIP):
    """du/dforce along the steady branch: J du/dforce = -dR/dforce (implicit function theorem)."""
    J = model.jacobian_u(u, np.zeros_like(u), force, G, c, actuation)
    return np.linalg.solve(J, -model.residual_dforce(u, actuation))


def shear_series(N, force, c, order=2, actuation=model.TIP):
    """Taylor coefficients [u_0, u_1, ..., u_order] of the steady branch u(G) about G = 0.

    u_0 is the straight state; each u_k solves J_0 u_k = -[G^k coefficient of R(sum_{j<k} G^j u_j; G)],
    the bracket taken exactly by :func:`series.taylor_coefficients` (R is a polynomial of degree
    <= 3 in u and 1 in G, so of degree <= 3(k - 1) + 1 in G along the truncated path).
    """
    u0 = model.straight_state(N, force, actuation)
    zero = np.zeros_like(u0)
    lu = sla.lu_factor(model.jacobian_u(u0, zero, force, 0.0, c, actuation))
    terms = [u0]
    for k in range(1, order + 1):
        def R_path(g, terms=tuple(terms)):
            u = sum(g**j * uj for j, uj in enumerate(terms))
            return model.residual(u, zero, force, g, c, actuation)
        deg = 3 * (k - 1) + 1
        rhs = taylor_coefficients(R_path, deg, points=deg + 2)[k]
        terms.append(np.real(sla.lu_solve(lu, -rhs)))
    return terms
