"""Linear stability of steady states of the full model: the pencil, its eigenvalues and their derivatives.

Perturbing a steady state u_s as u_s + e^(lambda t) x gives the generalised eigenproblem

    P(lambda) x = (J + lambda B) x = 0,    J = dR/du (u_s, 0),  B = dR/du_t (u_s),

B singular (only the drag rows carry r_t), so the pencil has infinitely many infinite eigenvalues;
they are discarded from scipy's homogeneous pairs (a, b), lambda = a / b, when |b| <= tol |a|.
The drag (I - c t t) depends on the tangent, so J includes the perturbed drag (DESIGN.md).  A
state in the xz plane is symmetric under y -> -y; the pencil then splits exactly into the 'in'
block (in-plane components, xz) and the 'out' block (out-of-plane, y) of ``model.block_indices``.

Eigenvalue derivatives come from the discretised pencil (DESIGN.md, "Small parameters"):
d lambda/dp = -y^H (dP/dp) x / (y^H B x) with left / right eigenvectors y, x, and higher orders
from bordered solves with the same matrix [[P, B x], [x^H, 0]].

Every function takes the ``actuation`` of :mod:`fullmodel.model` (default the tip follower force;
:data:`fullmodel.model.DISTRIBUTED`: ``force`` is the density of a follower load along the tangent).
"""
from __future__ import annotations

import functools

import numpy as np
import scipy.linalg as sla

from . import model
from .series import taylor_coefficients
from .setup import DRAG_C
from .steady import force_derivative, shear_series

__all__ = [
    "pencil", "eigenvalues", "eigenpair", "left_eigenvector", "force_rate", "shear_rate2",
    "leading", "threshold_G0", "critical_eigenpairs", "resample", "block_components", "chebyshev_tail",
]


def pencil(u, force, G, c, block=None, actuation=model.TIP):
    """(J, B) of P(lambda) = J + lambda B at the steady state u, optionally restricted to a block."""
    J, B = model.jacobians(u, np.zeros_like(u), force, G, c, actuation)
    if block is None:
        return J, B
    ix = model.block_indices(model.unpack(u).shape[1] - 1, block)
    return J[np.ix_(ix, ix)], B[np.ix_(ix, ix)]


def _finite(a, b, tol=1e-10):
    keep = np.abs(b) > tol * np.abs(a)
    return a[keep] / b[keep], keep


def chebyshev_tail(x, ncomp):
    """Resolution measure of a block vector: its largest Chebyshev coefficient among the last
    four of each component, relative to its largest coefficient overall.

    Collocated fields on s_j = (1 - cos(pi j/N))/2 have Chebyshev coefficients given by a DCT-I
    (x = 1 - 2 s = cos(pi j / N)); a resolved mode's coefficients decay spectrally, while the
    spurious finite eigenvalues left by rounding of the infinite ones (the DAE has index > 1:
    inextensibility constrains r alone) are not smooth and keep a larger tail.
    """
    f = np.asarray(x).reshape(ncomp, -1)
    N = f.shape[1] - 1
    ext = np.concatenate([f, f[:, N - 1:0:-1]], axis=1)      # even extension, length 2N
    coef = np.abs(np.fft.fft(ext, axis=1)[:, : N + 1])
    top = coef.max()
    if top == 0:
        return 0.0
    return float(coef[:, N - 3:].max() / top)


# Eigenvectors with a larger Chebyshev tail are discarded as unresolved.  Measured: leading modes
# have tails ~1e-5 at N = 12 and < 1e-8 at N >= 24; the spurious eigenvalues (~1e8-1e9, found at
# G >= 300 in the in-plane block) have tails ~1e-3.
RESOLVED_TAIL = 1e-4


def block_components(block):
    """Number of field components in a block: 12 (None, the full state), 7 ('in') or 5 ('out')."""
    return {None: model.N_FIELDS, "in": len(model.IN_PLANE), "out": len(model.OUT_OF_PLANE)}[block]


def eigenvalues(J, B, k=None, vectors=False, ncomp=None):
    """Finite, resolved eigenvalues of J x = -lambda B x, largest real part first (ties: +Im first).

    Infinite eigenvalues (|b| <= 1e-10 |a| in scipy's homogeneous form) are discarded.  If the
    number of field components ``ncomp`` of the pencil is given (:func:`block_components`), so
    are eigenvalues whose eigenvector's Chebyshev tail exceeds :data:`RESOLVED_TAIL`
    (:func:`chebyshev_tail`): that removes the spurious large eigenvalues, of either sign, which
    rounding of the infinite ones can leave, and any mode the resolution does not represent.
    """
    (a, b), vr = sla.eig(J, -B, homogeneous_eigvals=True, right=True)
    lam, keep = _finite(a, b)
    vr = vr[:, keep]
    if ncomp is not None:
        tails = [chebyshev_tail(vr[:, i], ncomp) for i in range(len(lam))]
        ok = np.array([t <= RESOLVED_TAIL for t in tails], dtype=bool)
        lam, vr = lam[ok], vr[:, ok]
    order = np.lexsort((-lam.imag, -np.round(lam.real, 9)))
    lam, vr = lam[order], vr[:, order]
    if k is not None:
        lam, vr = lam[:k], vr[:, :k]
    return (lam, vr) if vectors else lam


def eigenpair(J, B, lam0, x0, tol=1e-14, maxiter=30):
    """Polish a simple eigenpair by Newton on [P(lambda) x = 0, x0^H x = 1] (bordered system).

    Returns (lambda, x) with x normalised by x0^H x = 1.
    """
    x0 = np.asarray(x0, dtype=complex)
    b = x0 / np.vdot(x0, x0)
    x, lam = x0.copy(), complex(lam0)
    n = len(x)
    for _ in range(maxiter):
        P = J + lam * B
        Kmat = np.zeros((n + 1, n + 1), dtype=complex)
        Kmat[:n, :n] = P
        Kmat[:n, n] = B @ x
        Kmat[n, :n] = b.conj()
        rhs = -np.concatenate([P @ x, [np.vdot(b, x) - 1]])
        d = np.linalg.solve(Kmat, rhs)
        x = x + d[:n]
        lam = lam + d[n]
        if abs(d[n]) <= tol * max(abs(lam), 1.0) and np.abs(d[:n]).max() <= 1e-10:
            return lam, x
    raise RuntimeError("eigenpair Newton did not converge")


def left_eigenvector(J, B, lam, x):
    """y with y^H P(lambda) = 0, normalised by y^H B x = 1 (bordered solve)."""
    n = len(x)
    P = J + lam * B
    Kmat = np.zeros((n + 1, n + 1), dtype=complex)
    Kmat[:n, :n] = P.conj().T
    Kmat[:n, n] = (B @ x).conj()
    Kmat[n, :n] = (B @ x).conj()
    rhs = np.zeros(n + 1, dtype=complex)
    rhs[n] = 1.0
    y = np.linalg.solve(Kmat, rhs)[:n]
    return y / np.vdot(y, B @ x).conj()


def leading(u, force, G, c, block, N=None, actuation=model.TIP):
    """The leading eigenvalue (largest Re, Im >= 0) of a block and its polished eigenvector."""
    J, B = pencil(u, force, G, c, block, actuation)
    lam, vr = eigenvalues(J, B, vectors=True, ncomp=block_components(block))
    i = next(i for i, z in enumerate(lam) if z.imag >= 0)
    return eigenpair(J, B, lam[i], vr[:, i])


def _block_matrices_along(u, du, force, dforce, G, dG, c, block, degree, actuation=model.TIP):
    """Taylor coefficients in h of J and B along (u + h du, force + h dforce, G + h dG)."""
    N = model.unpack(u).shape[1] - 1
    ix = model.block_indices(N, block)
    zero = np.zeros(len(u))
    du = list(du)

    def JB(h):
        uh = u + sum(h ** (k + 1) * d for k, d in enumerate(du))
        J, B = model.jacobians(uh, zero, force + h * dforce, G + h * dG, c, actuation)
        return np.stack([J[np.ix_(ix, ix)], B[np.ix_(ix, ix)]])

    return taylor_coefficients(JB, degree, points=degree + 2)


def force_rate(u, force, G, c, block, lam, x, actuation=model.TIP):
    """d lambda/dforce along the steady branch: -y^H (dJ + lambda dB) x / (y^H B x).

    dJ, dB are the exact first Taylor coefficients of J, B along (u + h du/dforce, force + h).
    """
    du = force_derivative(u, force, G, c, actuation)
    coef = _block_matrices_along(u, [du], force, 1.0, G, 0.0, c, block, 2, actuation)
    J0, B0 = coef[0]
    dJ, dB = coef[1]
    y = left_eigenvector(np.real_if_close(J0), np.real_if_close(B0), lam, x)
    return -np.vdot(y, (dJ + lam * dB) @ x) / np.vdot(y, B0 @ x)


def shear_rate2(N, force, c, block, lam0=None, x0=None, actuation=model.TIP):
    """(lambda_0, lambda_1, lambda_2) of lambda(G) = lambda_0 + lambda_1 G + lambda_2 G^2 + ... at fixed force.

    Regular perturbation of the pencil P(lambda, G) = sum_k G^k (J_k + lambda B_k) along the exact
    steady series u(G) = u_0 + G u_1 + G^2 u_2 + ... (:func:`steady.shear_series`):

        P_0 x_1 + lambda_1 B_0 x_0 = -(J_1 + lambda_0 B_1) x_0
        P_0 x_2 + lambda_2 B_0 x_0 = -(J_2 + lambda_0 B_2 + lambda_1 B_1) x_0
                                     - (J_1 + lambda_0 B_1 + lambda_1 B_0) x_1

    with x_0^H x_k = 0 (the bordered matrix [[P_0, B_0 x_0], [x_0^H, 0]] solves both).  lambda_1 = 0
    by the x -> -x, G -> -G symmetry (returned as a check).  xi = -lambda_2 at force = Fc.
    """
    us = shear_series(N, force, c, order=2, actuation=actuation)
    coef = _block_matrices_along(us[0], us[1:], force, 0.0, 0.0, 1.0, c, block, 5, actuation)
    J = [np.real_if_close(coef[k][0]) for k in range(3)]
    B = [np.real_if_close(coef[k][1]) for k in range(3)]
    if lam0 is None:
        lam0, x0 = critical_eigenpairs(N, force, c, actuation)[block]
    lam0, x0 = eigenpair(J[0], B[0], lam0, x0)
    n = len(x0)
    b = x0 / np.vdot(x0, x0)
    Kmat = np.zeros((n + 1, n + 1), dtype=complex)
    Kmat[:n, :n] = J[0] + lam0 * B[0]
    Kmat[:n, n] = B[0] @ x0
    Kmat[n, :n] = b.conj()
    lu = sla.lu_factor(Kmat)
    rhs1 = -(J[1] + lam0 * B[1]) @ x0
    s1 = sla.lu_solve(lu, np.concatenate([rhs1, [0]]))
    x1, lam1 = s1[:n], s1[n]
    rhs2 = -(J[2] + lam0 * B[2] + lam1 * B[1]) @ x0 - (J[1] + lam0 * B[1] + lam1 * B[0]) @ x1
    s2 = sla.lu_solve(lu, np.concatenate([rhs2, [0]]))
    return lam0, lam1, s2[n]


def resample(x, N_from, N_to, block):
    """Interpolate a block vector (components of ``block`` at N_from + 1 nodes) to N_to + 1 nodes."""
    from .collocation import interpolate, nodes
    ncomp = len(model.IN_PLANE if block == "in" else model.OUT_OF_PLANE)
    f = np.asarray(x).reshape(ncomp, N_from + 1)
    return interpolate(f, nodes(N_to)).reshape(-1)


def _leading_rate_G0(N, force, c, block="out", actuation=model.TIP):
    u = model.straight_state(N, force, actuation)
    J, B = pencil(u, force, 0.0, c, block, actuation)
    return eigenvalues(J, B, k=1, ncomp=block_components(block))[0]


# The scan only brackets the crossing; the Newton stage runs at the requested N.  The distributed
# load's modes (entire functions, more oscillatory at its larger F) first pass the resolution
# test of :func:`eigenvalues` at N = 16 over the whole scan (measured: at N = 12 none above F = 60).
_SCAN_N = {model.TIP: 12, model.DISTRIBUTED: 16}
_SCAN = (1.0, 200.0, 4.0)


@functools.lru_cache(maxsize=16)
def _threshold_G0(N, scan, tol, actuation=model.TIP):
    F_lo, F_hi, dF = scan
    Fs = np.arange(F_lo, F_hi + dF / 2, dF)
    n_scan = _SCAN_N[model.check_actuation(actuation)]
    prev = None
    for F in Fs:
        rate = _leading_rate_G0(n_scan, F, 0.0, actuation=actuation).real
        if prev is not None and prev[1] < 0 <= rate:
            break
        prev = (F, rate)
    else:
        raise RuntimeError("no Hopf crossing found in the scan")
    F = prev[0] + (F - prev[0]) * (-prev[1]) / (rate - prev[1])   # secant inside the bracket
    u = model.straight_state(n_scan, F, actuation)
    lam, x = leading(u, F, 0.0, 0.0, "out", actuation=actuation)
    x = resample(x, n_scan, N, "out")
    for _ in range(40):
        u = model.straight_state(N, F, actuation)
        J, B = pencil(u, F, 0.0, 0.0, "out", actuation)
        lam, x = eigenpair(J, B, lam, x)
        g = force_rate(u, F, 0.0, 0.0, "out", lam, x, actuation)
        step = -lam.real / g.real
        F += step
        if abs(step) <= tol * F:
            break
    else:
        raise RuntimeError("threshold Newton did not converge")
    u = model.straight_state(N, F, actuation)
    J, B = pencil(u, F, 0.0, 0.0, "out", actuation)
    lam, x = eigenpair(J, B, lam, x)
    g = force_rate(u, F, 0.0, 0.0, "out", lam, x, actuation)
    return F, lam.imag, g, lam, x


def threshold_G0(N, c=DRAG_C, scan=_SCAN, tol=1e-14, actuation=model.TIP):
    """(Fc, omega, gamma) of the shear-free Hopf point: first F where Re lambda_1 changes sign.

    A scan of the leading eigenvalue of the straight state over F (at a coarse resolution)
    brackets the crossing; Newton F <- F - Re lambda / Re(d lambda/dF) at resolution N, with
    d lambda/dF = gamma from :func:`force_rate`, polishes it.  The straight-state linearisation
    of horizontal perturbations does not involve c (they see the drag I), so neither do Fc, omega,
    gamma; ``c`` is accepted for a uniform signature.  Under the distributed load (``actuation``)
    ``force`` is the load density and Fc its critical value.

    >>> Fc, omega, gamma = threshold_G0(16)
    >>> round(Fc, 6), round(omega, 4)
    (37.695431, 191.2586)
    """
    F, om, g, _, _ = _threshold_G0(int(N), tuple(scan), tol, model.check_actuation(actuation))
    return float(F), float(om), complex(g)


def critical_eigenpairs(N, Fc, c, actuation=model.TIP):
    """{'in': (lambda, x), 'out': (lambda, x)}: the +i omega eigenpairs of both blocks of the straight state.

    The out-of-plane vector comes from :func:`threshold_G0`'s Newton; the in-plane one from its
    quarter rotation (y -> x, the O(2) symmetry of the straight state), polished in its block.
    """
    F, om, g, lam, x_out = _threshold_G0(int(N), _SCAN, 1e-14, model.check_actuation(actuation))
    u = model.straight_state(N, Fc, actuation)
    out = {}
    for block in ("out", "in"):
        J, B = pencil(u, Fc, 0.0, c, block, actuation)
        if block == "out":
            guess = x_out
        else:
            full = np.zeros(model.state_size(N), dtype=complex)
            full[model.block_indices(N, "out")] = x_out
            f = model.unpack(full).copy()
            rot = np.zeros_like(f)
            for k in (0, 3, 6, 9):        # (x, y) -> (y, -x): a y-mode becomes an x-mode
                rot[k], rot[k + 1] = f[k + 1], -f[k]
            rot[2::3] = f[2::3]
            guess = rot.reshape(-1)[model.block_indices(N, "in")]
        out[block] = eigenpair(J, B, lam, guess)
    return out
