"""Periodic orbits of the full model by Newton's method on a Fourier collocation in time, with Floquet multipliers.

A periodic state u(s, t) = U(s, tau), tau = Omega t, is 2 pi-periodic in tau.  Sampled at
tau_j = 2 pi j / n_t with d/dtau the Fourier spectral matrix D (``beating.fourier_diff_matrix``),
the discretised DAE of ``model`` becomes, at fixed follower force, shear G and drag c,

    R(U_j, Omega (D U)_j; force, G, c) = 0,            j = 0..n_t - 1,          (orbit equations)
    sum_j (D U_ref)_j . (U_j - U_ref_j) = 0                                      (phase condition)

for the unknowns (U, Omega): the integral phase condition of AUTO (U_ref the previous Newton
iterate or continuation point) removes the time-shift freedom, the period is an unknown, and the
amplitude is whatever the force makes it.  The system is regular where the orbit is isolated up to
time shifts: at G > 0, and at G = 0 for a rotating wave (whirling: its rotation *is* a time
shift); planar beating at G = 0 is solved in the in-plane block (``block="in"``), where the
rotation of the beating plane is absent.  Newton's Jacobian is assembled sparse,

    dR_j/dU_k = delta_jk Ju_j + Omega D_jk Jt_j,   dR_j/dOmega = Jt_j (D U)_j,

(Ju, Jt the exact Jacobians of ``model``) and factorised by SuperLU.

Floquet exponents (Hill's method).  A perturbation e^(mu t) V(tau) of the orbit solves

    Ju_j V_j + Jt_j (Omega (D V)_j + mu V_j) = 0,

a generalised eigenproblem K V = -mu M V (K the orbit Jacobian's U block, M = diag(Jt_j)).  An
exponent is defined modulo i Omega; its multiplier is exp(2 pi mu / Omega).  The exponents nearest
zero (the slow ones of the weakly nonlinear regime, and every one that can be unstable: the others
are the strongly damped bending modes) are found by shift-invert Arnoldi, folded into the strip
|Im mu| <= Omega / 2 and deduplicated.  The trivial exponent 0 of the time shift (eigenvector
D U) is identified by its eigenvector, and at G = 0 that of the rotation about e_z (E U).  A
state is stable when every other multiplier lies inside the unit circle (margin: the exponent's
error estimate from a second resolution).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from . import model
from .beating import fourier_diff_matrix
from .steady import ConvergenceError
from .whirling import rotation_matrix

__all__ = ["Orbit", "solve_orbit", "floquet", "Floquet", "tip_observables", "sample_rotating",
           "resample_orbit", "orbit_matrices", "tip_functional", "rotating_wave", "OrbitLU",
           "bordered_solve", "unknown_indices",
           "rotating_floquet"]


@dataclass
class Orbit:
    """A periodic orbit of the discretised full model (module docstring).

    U: (n_t, 12 (N + 1)) samples at tau_j = 2 pi j / n_t (full states; out-of-plane components
    zero when block == "in"); Omega: angular frequency (> 0); iterations, step: Newton's.
    """
    N: int
    n_t: int
    force: float
    G: float
    c: float
    block: str
    U: np.ndarray
    Omega: float
    iterations: int = 0
    step: float = 0.0
    info: dict = field(default_factory=dict)

    @property
    def period(self) -> float:
        return 2 * np.pi / self.Omega


def unknown_indices(N, block):
    """State indices of an orbit's unknowns: all of them, or one symmetry block's."""
    return np.arange(model.state_size(N)) if block == "all" else model.block_indices(N, block)


def orbit_matrices(U, Omega, force, G, c, ix, dense=False):
    """(R, K_UU, K_UOmega, M): residual, sparse Jacobian blocks and mass diag(Jt_j) of the orbit.

    U (n_t, n_full) samples; ix the block's indices.  R is stacked (n_t m,) over j.  With
    ``dense`` also the per-sample blocks (Ju_j, Jt_j) as dense arrays (for :class:`OrbitLU`).
    """
    n_t = U.shape[0]
    D = fourier_diff_matrix(n_t)
    Ut = Omega * (D @ U)
    m = len(ix)
    R = np.empty((n_t, m))
    Jus, Jts, col = [], [], np.empty((n_t, m))
    DU = (D @ U)[:, ix]
    for j in range(n_t):
        R[j] = model.residual(U[j], Ut[j], force, G, c)[ix]
        Ju, Jt = model.jacobians(U[j], Ut[j], force, G, c)
        Jus.append(Ju[np.ix_(ix, ix)])
        Jts.append(Jt[np.ix_(ix, ix)])
        col[j] = Jts[-1] @ DU[j]
    M = sp.block_diag([sp.csr_matrix(J) for J in Jts], format="csr")
    K = sp.block_diag([sp.csr_matrix(J) for J in Jus], format="csr") + Omega * (
        M @ sp.kron(sp.csr_matrix(D), sp.identity(m), format="csr"))
    out = (R.reshape(-1), K.tocsc(), col.reshape(-1), M)
    return out + ((np.array(Jus), np.array(Jts)),) if dense else out


class OrbitLU:
    """Solver for (K + sigma M) x = b using the orbit Jacobian's structure (Woodbury).

    K + sigma M = L + W Z with L = diag(Ju_j + sigma Jt_j) (local in time), W = diag(Jt_j[:, r])
    and Z = Omega (D (x) I) on the columns r that Jt touches (the positions: only the drag rows
    carry r_t).  Then (L + W Z)^(-1) = L^(-1) - L^(-1) W S^(-1) Z L^(-1) with the capacitance
    S = I + Z L^(-1) W of size n_t |r|, a fraction of the n_t m unknowns: n_t small LUs and one
    dense LU instead of a sparse LU whose fill-in couples every time sample.
    """

    def __init__(self, Jus, Jts, Omega, sigma=0.0):
        import scipy.linalg as sla
        self._sla = sla
        n_t, m, _ = Jus.shape
        self.n_t, self.m = n_t, m
        self.r = np.nonzero(np.any(Jts != 0, axis=(0, 1)))[0]
        r = self.r
        D = fourier_diff_matrix(n_t)
        self.lus = [sla.lu_factor(Jus[j] + sigma * Jts[j], check_finite=False)
                    for j in range(n_t)]
        self.W = Jts[:, :, r]                                   # (n_t, m, |r|)
        X = np.stack([sla.lu_solve(self.lus[j], self.W[j], check_finite=False)
                      for j in range(n_t)])                     # L^-1 W, (n_t, m, |r|)
        Xr = X[:, r, :]                                         # (n_t, |r|, |r|)
        q = len(r)
        S = Omega * np.einsum("jk,kab->jakb", D, Xr).reshape(n_t * q, n_t * q)
        S[np.diag_indices_from(S)] += 1.0
        self.X, self.Omega, self.D = X, Omega, D
        self.S = sla.lu_factor(S, check_finite=False)

    def _linv(self, B):
        sla = self._sla
        return np.stack([sla.lu_solve(self.lus[j], B[j], check_finite=False)
                         for j in range(self.n_t)])

    def solve(self, b):
        """x with (K + sigma M) x = b; b stacked (n_t m,) or (n_t m, k)."""
        sla = self._sla
        shape = b.shape
        B = b.reshape(self.n_t, self.m, -1)
        Y = self._linv(B)                                        # L^-1 b
        ZY = self.Omega * np.einsum("jk,kab->jab", self.D, Y[:, self.r, :])
        q = len(self.r)
        T = sla.lu_solve(self.S, ZY.reshape(self.n_t * q, -1), check_finite=False)
        T = T.reshape(self.n_t, q, -1)
        Y -= np.einsum("jmq,jqk->jmk", self.X, T)
        return Y.reshape(shape)


def bordered_solve(lu, B, C, Dm, rhs_top, rhs_bot):
    """Solve [[K, B], [C, Dm]] [x; y] = [rhs_top; rhs_bot] given a solver of K (block elimination)."""
    KB = lu.solve(B)
    Kr = lu.solve(rhs_top)
    Sb = Dm - C @ KB
    y = np.linalg.solve(Sb, rhs_bot - C @ Kr)
    return Kr - KB @ y, y


def solve_orbit(N, n_t, force, G, c, U0, Omega0, block="all", tol=1e-12, maxiter=25,
                amplitude=None):
    """Newton's method for the orbit equations with the phase condition (module docstring).

    U0 (n_t, 12 (N + 1)), Omega0 > 0: the starting orbit.  ``amplitude`` = (w, a): the force
    becomes an unknown and the extra equation w . U = a (w over the stacked block unknowns)
    fixes the amplitude instead (the small-amplitude orbits that seed a branch).  Converged
    when the max-norm Newton step is below tol (1 + max |U|); raises ``steady.ConvergenceError``
    otherwise (or when the residual grows tenfold: Newton has left the orbit's basin).
    """
    ix = unknown_indices(N, block)
    m = len(ix)
    U = np.array(U0, dtype=float)
    if block != "all":
        keep = np.zeros(U.shape[1], bool)
        keep[ix] = True
        U[:, ~keep] = 0.0
    Om, F = float(Omega0), float(force)
    D = fourier_diff_matrix(n_t)
    r0 = prev_step = None
    for it in range(1, maxiter + 1):
        R, _, col, _, (Jus, Jts) = orbit_matrices(U, Om, F, G, c, ix, dense=True)
        nr = float(np.abs(R).max())
        if not np.isfinite(nr) or (r0 is not None and nr > 1e6 * r0 and nr > 1e-8):
            break
        r0 = nr if r0 is None else min(r0, nr)
        ref = (D @ U)[:, ix].reshape(-1)
        ref = ref / max(np.linalg.norm(ref), 1e-300)
        Bcols, Crows, rhs_bot = [col], [ref], [0.0]
        if amplitude is not None:
            w, a = amplitude
            Bcols.append(np.concatenate([model.residual_dforce(u)[ix] for u in U]))
            Crows.append(np.asarray(w, float))
            rhs_bot.append(a - float(np.asarray(w) @ U[:, ix].reshape(-1)))
        Bm, Cm = np.stack(Bcols, axis=1), np.stack(Crows)
        x, y = bordered_solve(OrbitLU(Jus, Jts, Om), Bm, Cm, np.zeros((len(Crows),) * 2), -R,
                               np.array(rhs_bot))
        dX = np.concatenate([x, y])
        if not np.all(np.isfinite(dX)):
            break
        U[:, ix] += dX[:n_t * m].reshape(n_t, m)
        Om += dX[n_t * m]
        if amplitude is not None:
            F += dX[n_t * m + 1]
        step = float(np.abs(dX).max())
        scale = 1 + np.abs(U).max()
        # converged; or stalled at the rounding level, which the Jacobian's near-singularity at
        # a branch point (a second Floquet exponent near 0) lifts above tol: no further progress
        # and the step below 1e3 tol, recorded as the orbit's accuracy
        stalled = (prev_step is not None and step >= 0.5 * prev_step
                   and step <= 1e3 * tol * scale)
        if step <= tol * scale or stalled:
            return Orbit(N, n_t, F, float(G), float(c), block, U, float(Om),
                         iterations=it, step=step,
                         info={"residual": nr, "stalled_step": step if stalled else None})
        prev_step = step
    raise ConvergenceError(f"orbit Newton did not converge (N = {N}, n_t = {n_t}, force = "
                           f"{F:.8g}, G = {G:g})")


def tip_functional(N, n_t, block, component=0, harmonic="cos"):
    """w with w . U = Re X_1 (cos) of the tip's x (component 0) or y (1): X = X_0 + X_1 e^(i tau) + ..."""
    ix = unknown_indices(N, block)
    n = N + 1
    pos = int(np.nonzero(ix == component * n + N)[0][0])
    tau = 2 * np.pi * np.arange(n_t) / n_t
    w = np.zeros((n_t, len(ix)))
    w[:, pos] = (np.cos(tau) if harmonic == "cos" else np.sin(tau)) / n_t
    return w.reshape(-1)


def rotating_wave(N, force, c, u0, Omega0, tol=1e-13, maxiter=30):
    """Circular whirling at G = 0 and fixed force: R(u, Omega E u) = 0 with the gauge y_tip = 0.

    A shape rotating rigidly about e_z at signed rate Omega has u_t = Omega E u (E = e_z x, for
    every vector field; ``whirling.rotation_matrix``), so the orbit is a steady problem in the
    rotating frame, exact in time; unknowns (u, Omega), the tip radius is whatever the force
    makes it (``whirling.whirling_state`` fixes the radius instead).  Returns (u, Omega).
    """
    from .steady import newton
    E = rotation_matrix(N)
    size = model.state_size(N)
    ity = (N + 1) + N

    def fun(X):
        u, Om = X[:size], X[size]
        return np.concatenate([model.residual(u, Om * (E @ u), force, 0.0, c), [u[ity]]])

    def jac(X):
        u, Om = X[:size], X[size]
        Ju, Jt = model.jacobians(u, Om * (E @ u), force, 0.0, c)
        K = np.zeros((size + 1, size + 1))
        K[:size, :size] = Ju + Om * (Jt @ E)
        K[:size, size] = Jt @ (E @ u)
        K[size, ity] = 1.0
        return K

    X = newton(fun, jac, np.concatenate([u0, [Omega0]]), tol=tol, maxiter=maxiter)
    return X[:size], float(X[size])


def rotating_floquet(N, force, c, u, Omega):
    """Floquet exponents of a rotating wave: the rotating frame's eigenvalues (dense, exact in time).

    Perturbing w = u + e^(mu t) v in the rotating frame (u_t = Omega E u + rotated w_t, and R is
    equivariant under rotations about e_z) gives (Ju + Omega Jt E) v = -mu Jt v; its finite
    eigenvalues are the orbit's Floquet exponents modulo i Omega.  The exponent 0 of the rotation
    (= time shift, eigenvector E u) is the one nearest 0.  Returns a :class:`Floquet` of the
    exponents with |mu| < 10 |Omega| (the rest are the far, strongly damped bending modes).
    """
    import scipy.linalg as sla
    E = rotation_matrix(N)
    Ju, Jt = model.jacobians(u, Omega * (E @ u), force, 0.0, c)
    lam = sla.eig(Ju + Omega * (Jt @ E), -Jt, right=False, homogeneous_eigvals=True)
    a, b = lam
    ok = np.abs(b) > 1e-10 * np.abs(a)
    mu = a[ok] / b[ok]
    mu = _fold(mu[np.abs(mu) < 10 * abs(Omega)], abs(Omega))
    mu = mu[np.argsort(-mu.real)]
    names = [""] * len(mu)
    names[int(np.argmin(np.abs(mu)))] = "time shift (= rotation)"
    return Floquet(exponents=mu, multipliers=np.exp(2 * np.pi * mu / abs(Omega)),
                   trivial=np.array([bool(n) for n in names]), names=names)


# ----------------------------------------------------------------------------- Floquet

@dataclass
class Floquet:
    """Floquet exponents of an orbit (folded into |Im mu| <= Omega/2) and their multipliers.

    ``trivial``: flags of the exponents identified as symmetry (time shift; rotation at G = 0).
    ``leading``: the largest real part among the non-trivial ones.
    """
    exponents: np.ndarray
    multipliers: np.ndarray
    trivial: np.ndarray
    names: list
    unresolved: list = field(default_factory=list)
    #: (shift, radius): every exponent within radius of a shift was searched for there
    searched: list = field(default_factory=list)

    @property
    def leading(self) -> complex:
        free = self.exponents[~self.trivial]
        return complex(free[np.argmax(free.real)]) if free.size else complex("nan")


#: a Hill eigenvector with more of its energy than this in the upper half of the resolved
#: harmonics is the truncation's (spectral pollution), not a Floquet mode: those move with n_t
TAIL_MAX = 0.05


def _fourier_tail(v, n_t, shift):
    """Fraction of |v|^2 in harmonics |k| >= n_t / 4 of v(tau) e^(i shift tau) (v stacked over tau)."""
    w = v.reshape(n_t, -1) * np.exp(1j * shift * 2 * np.pi * np.arange(n_t) / n_t)[:, None]
    c = np.fft.fft(w, axis=0)
    k = np.abs(np.fft.fftfreq(n_t, 1.0 / n_t))
    e = (np.abs(c) ** 2).sum(axis=1)
    return float(e[k >= n_t / 4].sum() / max(e.sum(), 1e-300))


def _cos(a, b):
    return abs(np.vdot(a, b)) / (np.linalg.norm(a) * np.linalg.norm(b))


def _fold(mu, Omega):
    k = np.round(mu.imag / Omega)
    return mu - 1j * k * Omega


def floquet(orbit: Orbit, k: int = 10, sigma: float = 0.05) -> Floquet:
    """The Floquet exponents nearest 0 and nearest +-i Omega/2 (shift-invert at sigma and at
    sigma + i Omega/2, k each), folded, deduplicated, classified.

    The trivial exponents: one per symmetry generator (D U; at G = 0 also E U, unless the orbit
    is a rotating wave, where they coincide), each the small exponent whose eigenvector lies
    nearest the generators' span (module docstring).
    """
    ix = unknown_indices(orbit.N, orbit.block)
    U, Om = orbit.U, orbit.Omega
    _, K, _, M, (Jus, Jts) = orbit_matrices(U, Om, orbit.force, orbit.G, orbit.c, ix, dense=True)
    n = K.shape[0]
    found, vecs, searched = [], [], []
    # two shifts: sigma finds the exponents nearest 0 (the slow ones of the weakly nonlinear
    # regime), sigma + i Omega/2 those nearest the strip's edge +-i Omega/2 (a multiplier near -1,
    # period doubling), which the first can miss; each owns its half of the strip
    for shift in (sigma, sigma + 0.5j * Om):
        lu = OrbitLU(Jus, Jts, Om, shift)
        dtype = float if np.isrealobj(shift) else complex
        op = spla.LinearOperator((n, n), matvec=lambda v, lu=lu: lu.solve(M @ v), dtype=dtype)
        nu_, V_ = spla.eigs(op, k=min(k, n - 2), which="LM", tol=1e-13, maxiter=5000)
        mu_ = shift - 1.0 / nu_
        searched.append((complex(shift), float(np.abs(mu_ - shift).max())))
        near_edge = np.abs(_fold(mu_, Om).imag) > Om / 4
        own = ~near_edge if np.isrealobj(shift) else near_edge
        found.append(mu_[own])
        vecs.append(V_[:, own])
    mu = np.concatenate(found)
    V = np.concatenate(vecs, axis=1)
    D = fourier_diff_matrix(orbit.n_t)
    gens = {"time shift": (D @ U)[:, ix].reshape(-1)}
    if orbit.G == 0.0 and orbit.block == "all":
        E = rotation_matrix(orbit.N)
        gens["rotation"] = (U @ E.T)[:, ix].reshape(-1)
    mu_f = _fold(mu, Om)
    tails = np.array([_fourier_tail(V[:, i], orbit.n_t, int(np.round(mu[i].imag / Om)))
                      for i in range(len(mu))])
    band = np.round(mu.imag / Om)
    # the representative of copies mu + i k Omega is the one of the smallest |k| (its eigenvector
    # is the Floquet mode itself, not the mode times e^(-i k tau))
    order = [i for i in np.lexsort((-mu_f.real, np.abs(band))) if tails[i] <= TAIL_MAX]
    keep = []
    for i in order:
        # a copy mu + i k Omega (k != 0) of a kept exponent; an equal exponent of the same band
        # is a double one (the two zeros at G = 0), kept twice
        if any(band[i] != band[j] and abs(mu_f[i] - mu_f[j]) < 1e-7 * max(1.0, abs(Om))
               for j in keep):
            continue
        keep.append(i)
    keep.sort(key=lambda i: -mu_f[i].real)
    exps = mu_f[keep]
    exps = np.asarray(exps)
    V = V[:, keep]
    mu_raw = mu[keep]
    if len(gens) == 2 and _cos(gens["time shift"], gens["rotation"]) > 1 - 1e-8:
        # a rotating wave: its rotation is a time shift, one zero exponent for both
        gens = {"time shift (= rotation)": gens["time shift"]}
    # each generator w solves K w = 0 exactly: its zero is the exponent nearest 0 among those
    # below the tolerance, the eigenvector's alignment with w breaking ties (near a branch point
    # a non-trivial exponent is small too); at G = 0 the double zero's eigenvectors are any basis
    # of span(D U, E U), so there alignment with the span is what is tested
    names = [""] * len(exps)
    small = [i for i in range(len(exps)) if abs(mu_raw[i]) < 1e-6 * abs(Om)]
    basis = np.linalg.qr(np.stack(list(gens.values()), axis=1))[0]
    for g in gens:
        free = [i for i in small if not names[i]]
        if not free:
            break
        best = max(free, key=lambda i: np.linalg.norm(basis.T @ V[:, i]) / np.linalg.norm(V[:, i]))
        names[best] = g
    triv = [bool(nm) for nm in names]
    return Floquet(exponents=exps, multipliers=np.exp(2 * np.pi * exps / Om),
                   trivial=np.asarray(triv, bool), names=names, searched=searched)


# ---------------------------------------------------------------------------- observables

def _tip_samples(orbit):
    n = orbit.N + 1
    return np.stack([orbit.U[:, 0 * n + orbit.N], orbit.U[:, 1 * n + orbit.N]], axis=1)


def _interp(samples, fine):
    """Trigonometric interpolation of periodic samples (n_t, d) onto `fine` equispaced points."""
    n_t = samples.shape[0]
    c = np.fft.fft(samples, axis=0)
    out = np.zeros((fine, samples.shape[1]), complex)
    h = n_t // 2
    out[:h] = c[:h]
    out[-h + 1:] = c[-h + 1:]
    out[h] = c[h] / 2
    out[-h] = c[h] / 2
    return np.fft.ifft(out, axis=0).real * (fine / n_t)


def _trig_extremum(c, tau0, sign=1.0, iters=30):
    """Local maximum of sign * p(tau) near tau0, p(tau) = sum_k c_k e^(i k tau) (c from fft / n),
    by Newton's method on p'(tau) = 0: the exact extremum of the interpolant, not a grid's."""
    n = len(c)
    k = np.fft.fftfreq(n, 1.0 / n)
    if n % 2 == 0:
        k[n // 2] = 0.0                 # the Nyquist term is split evenly: no derivative
    tau = tau0
    for _ in range(iters):
        e = np.exp(1j * k * tau)
        d1 = float(np.real(np.sum(1j * k * c * e)))
        d2 = float(np.real(np.sum(-(k**2) * c * e)))
        if d2 * sign >= 0:
            break
        step = d1 / d2
        tau -= step
        if abs(step) < 1e-15:
            break
    return sign * float(np.real(np.sum(c * np.exp(1j * k * tau)))) * sign


def tip_observables(orbit: Orbit, fine: int = 512) -> dict:
    """The tip orbit: first harmonic A (X = X0 + A e^(i tau) + c.c. + ...), its ellipse, extents.

    ``radius_mean``, ``radius_min``, ``radius_max``: horizontal distance of the tip from its mean
    X0 over the orbit (equal for circular whirling); ``max_abs_x``, ``max_abs_y``: max |x_tip|,
    |y_tip| (the beating observable); ``semi_major``, ``semi_minor``: of the first harmonic's
    ellipse (Sec. 3.3: the amplitude equation's A); ``frequency``: Omega (angular).
    """
    from .readout import ellipse
    X = _tip_samples(orbit)
    C = np.fft.fft(X, axis=0) / orbit.n_t
    X0 = C[0].real
    A = C[1]
    Xf = _interp(X, fine)
    taus = 2 * np.pi * np.arange(fine) / fine
    rad = np.linalg.norm(Xf - X0, axis=1)
    r2 = np.fft.fft(_interp(X, 2 * orbit.n_t) - X0, axis=0)   # |X - X0|^2 is of twice the degree
    R2 = np.fft.fft(np.sum((np.fft.ifft(r2, axis=0).real) ** 2, axis=1)) / (2 * orbit.n_t)

    def extreme(cf, values, sign):
        # the grid's extremum polished to the interpolant's (the grid alone errs by (2 pi/fine)^2)
        i = int(np.argmax(sign * values))
        return _trig_extremum(cf, taus[i], sign)

    def max_abs(col):
        cf = np.fft.fft(X[:, col]) / orbit.n_t
        return max(abs(extreme(cf, Xf[:, col], 1.0)), abs(extreme(cf, Xf[:, col], -1.0)))
    r2f = rad**2
    e = ellipse(A)
    return {"X0": X0.tolist(), "A": [complex(a) for a in A], "radius_mean": float(rad.mean()),
            "radius_min": math.sqrt(max(extreme(R2, r2f, -1.0), 0.0)),
            "radius_max": math.sqrt(max(extreme(R2, r2f, 1.0), 0.0)),
            "max_abs_x": max_abs(0), "max_abs_y": max_abs(1),
            "semi_major": e["semi_major"], "semi_minor": e["semi_minor"],
            "eccentricity": e["eccentricity"], "angle_deg": e["angle_deg"], "sense": e["sense"],
            "frequency": float(orbit.Omega),
            "harmonic_tail": float(np.abs(C[orbit.n_t // 2 - 1]).max() / max(np.abs(A).max(),
                                                                             1e-300))}


# ------------------------------------------------------------------------------ samples

def rotate_fields(u, theta):
    """Every vector field of state u turned by theta about e_z."""
    f = model.unpack(u).copy()
    ct, st = np.cos(theta), np.sin(theta)
    for k in (0, 3, 6, 9):
        x, y = f[k].copy(), f[k + 1].copy()
        f[k], f[k + 1] = ct * x - st * y, st * x + ct * y
    return f.reshape(-1)


def sample_rotating(u, Omega_signed, n_t):
    """(U, Omega) of the rotating wave u(t) = rot(Omega_signed t) u sampled as an orbit."""
    sgn = 1.0 if Omega_signed > 0 else -1.0
    tau = 2 * np.pi * np.arange(n_t) / n_t
    return np.array([rotate_fields(u, sgn * t) for t in tau]), abs(float(Omega_signed))


def resample_orbit(U, n_new):
    """Trigonometric interpolation of orbit samples (n_t, n) to n_new points (both even)."""
    return _interp(U, n_new)


def resample_space(U, N_from, N_to):
    """Orbit samples re-collocated from N_from to N_to nodes (Chebyshev interpolation per field)."""
    from .collocation import interpolate, nodes
    out = []
    s = nodes(N_to)
    for u in U:
        f = model.unpack(u)
        out.append(np.array([interpolate(fk, s) for fk in f]).reshape(-1))
    return np.array(out)
