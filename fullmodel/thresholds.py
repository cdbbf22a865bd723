"""Exact Hopf thresholds of the sheared steady state: F_par(G) (in-plane) and F_perp(G) (out-of-plane).

F_block(G) is where the leading eigenvalue of that block of the pencil about the exact steady
state (``stability``) crosses the imaginary axis, Re lambda(F, G) = 0.  It is followed from the
shear-free Hopf point (Fc, 0) by natural continuation in G: at each G, Newton in F,

    F <- F - Re lambda / Re(d lambda/dF),

with d lambda/dF from eigenvector perturbation theory (``stability.force_rate``), the steady
state and the eigenpair re-converged by Newton from the previous point.  Weak shear predicts the
parabolas dF_par = (Re xi_par / Re gamma) G^2, dF_perp = (Re xi_perp / Re gamma) G^2
(eq. (thresholds)); :func:`parabola_error` measures how far they hold.  Under the distributed
load (``actuation`` = :data:`fullmodel.model.DISTRIBUTED`) F is the load density.
"""
from __future__ import annotations

import numpy as np

from . import model
from .setup import DRAG_C
from .stability import (block_components, critical_eigenpairs, eigenpair, eigenvalues, force_rate,
                        pencil, threshold_G0)
from .steady import ConvergenceError, newton

__all__ = ["hopf_curve", "parabola_error", "BLOCK_NAMES"]

BLOCK_NAMES = {"in": "in-plane (xz, longitudinal beating): F_par",
               "out": "out-of-plane (y, transverse beating): F_perp"}


def _hopf_point(N, G, c, block, F, u, lam, x, tol=1e-12, maxiter=40, actuation=model.TIP):
    """Newton in F for Re lambda_block(F, G) = 0 from (F, steady state u, eigenpair (lam, x)).

    Chord iteration: d lambda/dF is evaluated at the first iterate only; the predictor puts F
    within a small fraction of a step of the root, so the rate |1 - g_0 / g| is tiny.
    """
    zero = np.zeros_like(u)
    g = None
    for _ in range(maxiter):
        u = newton(lambda v: model.residual(v, zero, F, G, c, actuation),
                   lambda v: model.jacobian_u(v, zero, F, G, c, actuation), u)
        J, B = pencil(u, F, G, c, block, actuation)
        lam, x = eigenpair(J, B, lam, x)
        if g is None:
            g = force_rate(u, F, G, c, block, lam, x, actuation)
        step = -lam.real / g.real
        if not np.isfinite(step) or abs(step) > 5.0:
            raise ConvergenceError("threshold Newton step too large")
        if abs(step) <= tol * abs(F):
            return F, u, lam, x
        F += step
    raise ConvergenceError("threshold Newton did not converge")


def hopf_curve(block, G_values, c=DRAG_C, N=32, max_step=0.5, check_leading="all",
               actuation=model.TIP):
    """Hopf threshold F_block(G) at each G of ``G_values`` (increasing, >= 0), by continuation from G = 0.

    Returns a dict with lists ``G``, ``F``, ``omega`` (Im lambda at the crossing), ``leading``
    (whether the crossing eigenvalue is the block's rightmost one there, i.e. a true stability
    threshold; checked by a full eigen-decomposition at every point with ``check_leading`` "all",
    the default and what the command line uses; "last" and None, at the last point or never,
    are for benchmarks that time the continuation alone) and ``stopped`` (None, or why
    continuation stopped before the last G).
    """
    G_values = sorted(float(g) for g in G_values)
    if G_values and G_values[0] < 0:
        raise ValueError("G must be >= 0")
    Fc, _, _ = threshold_G0(N, actuation=actuation)
    lam, x = critical_eigenpairs(N, Fc, c, actuation)[block]
    u = model.straight_state(N, Fc, actuation)
    F, G = Fc, 0.0
    slope = 0.0        # dF/dG, for the predictor
    out = {"G": [], "F": [], "omega": [], "leading": [], "stopped": None}
    for target in G_values:
        while G < target:
            dG = min(max_step, target - G)
            while True:
                try:
                    Fn, un, lamn, xn = _hopf_point(N, G + dG, c, block, F + slope * dG, u, lam, x,
                                                   actuation=actuation)
                    break
                except (ConvergenceError, RuntimeError, np.linalg.LinAlgError):
                    dG /= 2
                    if dG < 1e-3:
                        out["stopped"] = f"continuation failed beyond G = {G:.6g}"
                        return out
            slope = (Fn - F) / dG
            F, G, u, lam, x = Fn, G + dG, un, lamn, xn
        out["G"].append(G)
        out["F"].append(F)
        out["omega"].append(lam.imag)
        if check_leading == "all" or (check_leading == "last" and target == G_values[-1]):
            J, B = pencil(u, F, G, c, block, actuation)
            rates = eigenvalues(J, B, k=4, ncomp=block_components(block)).real
            out["leading"].append(bool(rates[0] <= abs(lam) * 1e-9))
        else:
            out["leading"].append(None)
    return out


def parabola_error(G, F, Fc, xi_r, gamma_r):
    """Relative error of the weak-shear parabola dF = (xi_r / gamma_r) G^2 against the exact dF = F - Fc."""
    G = np.asarray(G, dtype=float)
    dF = np.asarray(F, dtype=float) - Fc
    par = xi_r / gamma_r * G**2
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.abs(par - dF) / np.abs(dF)


def crossing(G, err, level):
    """First G at which err(G) exceeds ``level`` (linear interpolation in log err), or None."""
    G = np.asarray(G, float)
    err = np.asarray(err, float)
    for i in range(1, len(G)):
        if err[i] >= level > err[i - 1]:
            a, b = np.log(err[i - 1]), np.log(err[i])
            return float(G[i - 1] + (G[i] - G[i - 1]) * (np.log(level) - a) / (b - a))
    return None
