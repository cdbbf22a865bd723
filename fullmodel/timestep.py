"""Radau IIA (3 stages, order 5, stiffly accurate, L-stable) for an implicit DAE R(u, u_t) = 0.

The collocated full model is a quasi-linear DAE with a singular mass matrix: only the force rows
of eq. (force and moment balances a) carry r_t; the geometric, constitutive and boundary rows are
algebraic.  Explicit schemes fail on the fourth-order bending (eigenvalues ~ N^8), so the scheme
must be stiffly stable; Radau IIA is L-stable and stiffly accurate (u_{n+1} is the last stage, so
every step ends on the algebraic constraints), which is what makes it suited to index-1/2 DAEs.
Its classical order is 5 (stage order 3); on the algebraic components of a higher-index DAE the
order can be lower, which is why the convergence in dt is measured, not assumed.

One step of size h from u_n: stage increments Z_i = U_i - u_n and stage slopes
K = (A^{-1} (x) I) Z / h, solve

    R(u_n + Z_i, K_i) = 0,    i = 1, 2, 3,      u_{n+1} = u_n + Z_3.

Simplified Newton with the Jacobians J = dR/du, E = dR/du_t frozen: the iteration matrix
I (x) J + (1/h) A^{-1} (x) E decouples, through the eigenvectors T of A^{-1} (one real eigenvalue
g, one complex pair a +- ib), into one real system (J + g/h E) and one complex system
(J + (a + ib)/h E) of the size of u.  Both are LU-factorised and reused over steps;
they are taken at the predicted mid-step state every ``refresh_every`` steps (policy
"midpoint"), or kept until Newton converges slowly (policy "lazy"); a failed step is retried
with fresh Jacobians, then in halves.

Two implementations of the same scheme and policies: :class:`Radau5` on any residual and dense
Jacobians (numpy, dense LU: the reference), and :class:`CompiledRadau5` on the collocated full
model compiled to C (``fullmodel.compiled``), whose Newton iteration is one C call and whose
two systems are solved through their Schur complement on the tangent t (an LU of a quarter of
the state's size), the runs' default.  They agree to the Newton tolerance (tests).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
import scipy.linalg as sla

S6 = math.sqrt(6.0)
C = np.array([(4 - S6) / 10, (4 + S6) / 10, 1.0])
A = np.array([
    [(88 - 7 * S6) / 360, (296 - 169 * S6) / 1800, (-2 + 3 * S6) / 225],
    [(296 + 169 * S6) / 1800, (88 + 7 * S6) / 360, (-2 - 3 * S6) / 225],
    [(16 - S6) / 36, (16 + S6) / 36, 1 / 9]])
AINV = np.linalg.inv(A)


def _eigen_split():
    """T, T^{-1} and eigenvalues of A^{-1} ordered (real, complex, conj(complex))."""
    lam, T = np.linalg.eig(AINV)
    k = int(np.argmin(abs(lam.imag)))
    j = [i for i in range(3) if i != k]
    j = j if lam[j[0]].imag > 0 else j[::-1]
    order = [k] + j
    lam, T = lam[order], T[:, order]
    T[:, 0] = T[:, 0].real / np.linalg.norm(T[:, 0].real) * np.sign(T[0, 0].real or 1)
    T[:, 2] = T[:, 1].conj()
    return lam, T, np.linalg.inv(T)


LAM, T_EIG, TI_EIG = _eigen_split()
# Lagrange basis on the nodes (0, c1, c2, 1) of the collocation polynomial: predicts the next
# step's stage values from the last step's (Hairer & Wanner's starting values)
_NODES = np.concatenate([[0.0], C])


def _lagrange_rows(nodes, points):
    """Matrix L with (L v)_i = p(points_i), p the interpolant of values v at ``nodes``."""
    L = np.ones((len(points), len(nodes)))
    for i, x in enumerate(points):
        for m in range(len(nodes)):
            for k in range(len(nodes)):
                if k != m:
                    L[i, m] *= (x - nodes[k]) / (nodes[m] - nodes[k])
    return L


# p(1 + c_i) - p(1) for the polynomial p through (0, 0), (c_j, Z_j): rows act on (0, Z_1..Z_3)
_EXTRAP = (_lagrange_rows(_NODES, 1 + C) - _lagrange_rows(_NODES, [1.0]))[:, 1:]


def _extrapolate(Z: np.ndarray) -> np.ndarray:
    """Stage increments of the next step from the collocation polynomial of this one.

    p(theta) interpolates (0, 0), (c_i, Z_i); the new increments are p(1 + c_i) - p(1).
    """
    return _EXTRAP @ Z


@dataclass
class Stats:
    """Work done by an integration (for benchmarks and for the run's record)."""
    steps: int = 0
    newton_iterations: int = 0
    residual_evaluations: int = 0
    jacobian_evaluations: int = 0
    factorisations: int = 0
    rejected: int = 0
    max_rate: float = 0.0

    def as_dict(self):
        return dict(self.__dict__)


class NewtonFailure(RuntimeError):
    """Newton did not converge even with fresh Jacobians and the smallest allowed substep."""


@dataclass
class Radau5:
    """Fixed-step Radau IIA integrator for R(u, u_t) = 0 with dense Jacobians.

    residual(u, ut) -> R;  jacobians(u, ut) -> (dR/du, dR/du_t) as dense arrays.
    weights(u) -> positive vector: the Newton increments are measured in max-norm of dZ / weights
    (default atol + rtol |u|); ``newton_tol`` is the bound on that scaled increment.
    """
    residual: Callable
    jacobians: Callable
    h: float
    newton_tol: float = 1e-9
    atol: float = 1e-8
    rtol: float = 1e-8
    weights: Callable | None = None
    max_iter: int = 12
    refresh_rate: float = 0.3      # refresh J, E when the Newton contraction exceeds this
    max_halvings: int = 6
    jacobian: str = "midpoint"     # "midpoint": fresh J, E at the predicted mid-step state
                                   # every refresh_every steps; "lazy": reuse until Newton slows
    refresh_every: int = 1
    stats: Stats = field(default_factory=Stats)

    def __post_init__(self):
        self._lu = None
        self._lu_h = None
        self._Z = None

    # ------------------------------------------------------------------ linear algebra
    def _factor(self, u, ut, h):
        J, E = self.jacobians(u, ut)
        self.stats.jacobian_evaluations += 1
        self._J, self._E = J, E
        self._refactor(h)

    def _refactor(self, h):
        J, E = self._J, self._E
        self._lu = (sla.lu_factor(J + (LAM[0].real / h) * E, check_finite=False),
                    sla.lu_factor(J + (LAM[1] / h) * E, check_finite=False))
        self._lu_h = h
        self.stats.factorisations += 1

    def _solve(self, R):
        """Solve (I (x) J + A^{-1}/h (x) E) dZ = -R through the eigen-decoupled systems."""
        Rt = TI_EIG @ R                                  # (3, n) complex
        w0 = sla.lu_solve(self._lu[0], -Rt[0].real, check_finite=False)
        w1 = sla.lu_solve(self._lu[1], -Rt[1], check_finite=False)
        dZ = np.outer(T_EIG[:, 0].real, w0) + 2 * (np.outer(T_EIG[:, 1], w1)).real
        return dZ

    def _wt(self, u):
        if self.weights is not None:
            return self.weights(u)
        return self.atol + self.rtol * np.abs(u)

    # ------------------------------------------------------------------ one step
    def _newton(self, u, h, Z):
        """Simplified Newton on the stage equations; returns (Z, K, converged, rate).

        Contraction rate theta_k = |dZ_k| / |dZ_{k-1}| (smoothed as sqrt(theta_k theta_{k-1}), as
        in Hairer & Wanner's RADAU5, since single ratios jump); the iteration stops when the
        estimated remaining error theta/(1 - theta) |dZ_k| is below newton_tol, and fails when
        the smoothed rate reaches 1 or max_iter is used up.
        """
        w = self._wt(u)
        prev = None
        theta_prev = None
        rate = 0.0
        for it in range(self.max_iter):
            K = (AINV @ Z) / h
            R = np.stack([self.residual(u + Z[i], K[i]) for i in range(3)])
            self.stats.residual_evaluations += 3
            if not np.all(np.isfinite(R)):
                return Z, K, False, float("inf")
            dZ = self._solve(R)
            Z = Z + dZ
            self.stats.newton_iterations += 1
            nrm = float(np.max(np.abs(dZ) / w))
            if nrm <= 1e-3 * self.newton_tol:
                return Z, (AINV @ Z) / h, True, rate
            if prev is not None:
                theta = nrm / prev if prev > 0 else 0.0
                rate = math.sqrt(theta * theta_prev) if theta_prev is not None else theta
                theta_prev = theta
                if rate >= 1.0:
                    # stalled at round-off (a tolerance below what doubles can resolve): done
                    floor = 1e3 * np.finfo(float).eps * max(1.0, float(np.max(np.abs(u))))
                    if np.max(np.abs(dZ)) <= floor:
                        return Z, (AINV @ Z) / h, True, rate
                    return Z, K, False, rate
                if rate / (1 - rate) * nrm <= self.newton_tol:
                    return Z, (AINV @ Z) / h, True, rate
            prev = nrm
        return Z, (AINV @ Z) / h, False, rate

    def step(self, u, ut, h=None, depth=0):
        """Advance u by one step h (default self.h); returns (u_new, ut_new).

        ut is the slope at u (used only for the Jacobian's evaluation point).
        """
        h = self.h if h is None else h
        if self._lu is None:
            self._factor(u, ut, h)
        elif self._lu_h != h:
            self._refactor(h)
        Z0 = self._Z if (self._Z is not None and depth == 0) else np.outer(C * h, ut)
        if (self.jacobian == "midpoint" and self._Z is not None and depth == 0
                and self.stats.steps % self.refresh_every == 0):
            # J, E at the predicted state half-way through the step: the stages lie on both
            # sides of it, which halves the mismatch that limits the simplified Newton's rate
            Km = (AINV @ Z0) / h
            self._factor(u + 0.5 * (Z0[0] + Z0[1]), 0.5 * (Km[0] + Km[1]), h)
        Z, K, ok, rate = self._newton(u, h, Z0)
        if not ok:
            # fresh Jacobian at this point, same step
            self.stats.rejected += 1
            self._factor(u, ut, h)
            Z, K, ok, rate = self._newton(u, h, np.outer(C * h, ut))
        if not ok:
            if depth >= self.max_halvings:
                raise NewtonFailure(f"Newton failed at step h = {h:.3g} (rate {rate:.3g})")
            u1, ut1 = self.step(u, ut, h / 2, depth + 1)
            u2, ut2 = self.step(u1, ut1, h / 2, depth + 1)
            self._Z = None
            if depth == 0:
                self._refactor(self.h)
            return u2, ut2
        self.stats.max_rate = max(self.stats.max_rate, rate)
        if self.jacobian == "lazy" and rate > self.refresh_rate:
            # converged, but slowly: the Jacobian is stale; refresh it at the new point
            self._factor(u + Z[2], K[2], h)
        self.stats.steps += 1
        self._Z = _extrapolate(Z) if depth == 0 else None
        return u + Z[2], K[2]


# the coefficient arrays the compiled stage loops read (fullmodel/residual.c)
_C_AINV = np.ascontiguousarray(AINV)
_C_TI_RE = np.ascontiguousarray(TI_EIG[:2].real)
_C_TI_IM = np.ascontiguousarray(TI_EIG[:2].imag)
_C_T0 = np.ascontiguousarray(T_EIG[:, 0].real)
_C_T1_RE = np.ascontiguousarray(T_EIG[:, 1].real)
_C_T1_IM = np.ascontiguousarray(T_EIG[:, 1].imag)
_C_COEFFICIENTS = (_C_AINV, _C_TI_RE, _C_TI_IM, _C_T0, _C_T1_RE, _C_T1_IM)


@dataclass
class CompiledRadau5(Radau5):
    """:class:`Radau5` with its inner loop compiled: the same scheme, step logic and policies.

    ``problem`` is a ``fullmodel.compiled.Problem``; ``residual``/``jacobians`` are its methods.
    A Newton iteration forms the three stage residuals and their eigenbasis transform (the
    right-hand sides of the real and the complex system), solves (J + g/h E) and
    (J + (a + ib)/h E) through their Schur complements on t (``compiled.Problem.factor_pair``),
    back-transforms and updates Z: the arithmetic of :meth:`Radau5._newton` up to the order of
    rounding, and the whole iteration with its stopping rules is one C call.  The policies are
    Radau5's ("midpoint", the runs' default: at N = 16 and
    24 steps per period "lazy" took 8.2 Newton iterations per step and restarted one step in
    five, as the drag's Jacobian turns with the velocity).
    """
    problem: object = None

    def __post_init__(self):
        super().__post_init__()
        self._J = self._E = self._pair = None
        m = self.problem.m
        self._buffers = (np.empty(m), np.empty((3, m)), np.empty(m))
        self._call_key = self._call = None
        self._coef = tuple(a.ctypes.data for a in _C_COEFFICIENTS)

    def _factor(self, u, ut, h):
        n = self.problem.n
        if self._J is None:
            self._J, self._E = np.empty((12, 12, n)), np.empty((3, 3, n))
        # the pointwise parts of J and E, in place: the factors point into them
        self.problem.pointwise(u, ut, out=(self._J, self._E))
        self.stats.jacobian_evaluations += 1
        self._refactor(h)

    def _refactor(self, h):
        # a singular Newton matrix fails the step (as a zero pivot of Radau5's LU does, through
        # non-finite increments): the step is then retried as there
        from .compiled import SingularFactor
        try:
            self._pair = self.problem.factor_pair(self._J, self._E, LAM[0].real / h, LAM[1] / h,
                                                  reuse=self._pair)
            self._lu = self._pair
        except SingularFactor:
            self._lu = (None, None)
        self._lu_h = h
        self.stats.factorisations += 1

    def _newton(self, u, h, Z):
        """:meth:`Radau5._newton`: the same iteration and stopping rules, in one C call
        (``compiled.NewtonCall``)."""
        F0, F1 = self._lu
        if F0 is None:
            return Z, (AINV @ Z) / h, False, float("inf")
        # the iteration's arrays are the stepper's own buffers, so the C call's arguments are
        # converted once per (h, factors), not per step
        ub, Zb, wb = self._buffers
        ub[:] = u
        Zb[:] = Z
        wb[:] = self._wt(u)
        key = (h, F0, F1)
        if self._call_key != key:
            self._call = self.problem.newton_call(ub, Zb, h, F0, F1, wb, self._coef,
                                                  self.newton_tol, self.max_iter)
            self._call_key = key
        # stalled at round-off (a tolerance below what doubles can resolve) counts as converged
        floor = 1e3 * np.finfo(float).eps * max(1.0, float(np.max(np.abs(ub))))
        ok, sweeps, iterations, rate = self._call(floor)
        self.stats.residual_evaluations += 3 * sweeps
        self.stats.newton_iterations += iterations
        return Zb.copy(), (AINV @ Zb) / h, ok, rate


def compiled_stepper(problem, h: float, **options) -> CompiledRadau5:
    """A :class:`CompiledRadau5` for a ``fullmodel.compiled.Problem`` (options as Radau5's)."""
    return CompiledRadau5(problem.residual, problem.jacobians, h, problem=problem, **options)


def integrate(stepper: Radau5, u0, ut0, t0: float, n_steps: int,
              observe: Callable | None = None, every: int = 1):
    """Take n_steps fixed steps from (t0, u0); call observe(t, u, ut) every ``every`` steps.

    observe may return True to stop early (e.g. when a run has settled).  Returns (t, u, ut).
    """
    u, ut, t = np.array(u0, float), np.array(ut0, float), float(t0)
    if observe is not None:
        observe(t, u, ut)
    for n in range(1, n_steps + 1):
        u, ut = stepper.step(u, ut)
        t = t0 + n * stepper.h
        if observe is not None and n % every == 0:
            if observe(t, u, ut):
                break
    return t, u, ut
