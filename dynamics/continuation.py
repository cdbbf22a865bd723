"""Pseudo-arclength continuation of quasi-steady states in the control parameter lambda = dF/G^2.

By the factorisation of Section 4.2 (A/G, nu/G^2 and sigma/G^2 depend on dF/G^2 only) every
branch is computed at G = 1 with dF = lambda.  The unknowns are z = (x, lambda), x the three free
real components of Abar (one imaginary part pinned, see :func:`dynamics.states.newton_system`) and
nu; a step is an Euler predictor along the unit tangent t followed by Newton's method on
(F(z) = 0, t . (z - z_pred) = 0).

Special points, located by a secant (regula falsi) search on the arclength of the step where
their test function changes sign:
  * fold: t_lambda = d lambda/ds changes sign (lambda extremal along the branch);
  * branch point: det [[F_x, F_lambda], [t^T]] changes sign (a simple fold does not change it);
  * Hopf point of steady deflection: a real part of an eigenvalue of the trivial state crosses 0.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import closed_forms as cf
from . import ellipse
from . import equations as st


@dataclass
class SpecialPoint:
    kind: str            # 'fold', 'branch point', 'hopf'
    lam: float
    A: np.ndarray
    nu: float


@dataclass
class Branch:
    """Points of a branch at G = 1: lambda, Abar (N, 2), nu, eigenvalues (N, 4), stability kind."""
    name: str
    lam: np.ndarray
    A: np.ndarray
    nu: np.ndarray
    eigenvalues: np.ndarray
    goldstone: np.ndarray
    kind: list
    special: list = field(default_factory=list)

    def mirrored(self, name):
        """The branch reflected about the xz plane (A_y -> -A_y; same nu and eigenvalues)."""
        A = self.A.copy()
        A[:, 1] *= -1
        sp = [SpecialPoint(p.kind, p.lam, p.A * np.array([1, -1]), p.nu) for p in self.special]
        return Branch(name, self.lam, A, self.nu, self.eigenvalues, self.goldstone, self.kind, sp)

    @property
    def amplitude(self):
        return np.sqrt(ellipse.norm2(self.A))

    @property
    def eccentricity(self):
        return ellipse.eccentricity(self.A)

    @property
    def angle(self):
        return ellipse.major_axis_angle(self.A)


# ---------------------------------------------------------------------------------------------
# the predictor-corrector
# ---------------------------------------------------------------------------------------------
_COS_MAX_TURN = np.cos(0.15)   # largest accepted turn of the tangent per step (radians)
_COS_GROW = np.cos(0.05)       # below this turn the step may grow


class _System:
    def __init__(self, c, fix, G):
        self.c, self.fix, self.G = c, fix, G

    def F(self, z):
        R, J, FdF = st.newton_system(z[:4], z[4], self.G, self.c, self.fix)
        return R, np.column_stack([J, FdF])

    def tangent(self, DF, t_ref):
        try:
            t = np.linalg.solve(np.vstack([DF, t_ref]), np.array([0, 0, 0, 0, 1.0]))
            t /= np.linalg.norm(t)
        except np.linalg.LinAlgError:   # exactly at a branch point: any null vector will do
            t = np.linalg.svd(DF)[2][-1]
        return t if t @ t_ref > 0 else -t

    def correct(self, zp, t, tol=1e-14, maxit=12):
        """Newton on (F(z), t . (z - zp)) = 0 from zp; returns z or None."""
        z = zp.copy()
        last = np.inf
        for _ in range(maxit):
            R, DF = self.F(z)
            M = np.vstack([DF, t])
            rhs = -np.concatenate([R, [t @ (z - zp)]])
            try:
                dz = np.linalg.solve(M, rhs)
            except np.linalg.LinAlgError:
                return None
            z = z + dz
            step, size = np.linalg.norm(dz), max(np.linalg.norm(z), 1e-300)
            # converged, or stalled at rounding level (near a branch point M is ill-conditioned)
            if step <= tol * size or (step <= 1e-10 * size and step > last / 4):
                return z
            last = step
        return None

    def point(self, z_prev, t_prev, h):
        """Corrected point at arclength step h from (z_prev, t_prev), with its tangent and tests."""
        z = self.correct(z_prev + h * t_prev, t_prev)
        if z is None:
            return None
        _, DF = self.F(z)
        t = self.tangent(DF, t_prev)
        bp = np.linalg.det(np.vstack([DF, t]))
        return z, t, t[4], bp



def bracketed_root(f, a, b, rtol=4e-16, maxiter=200):
    """A root of f in [a, b], where f(a) and f(b) differ in sign (Illinois false position).

    Quadratic-like convergence where f is smooth, never leaves the bracket; a few lines here
    keep SciPy out of the runtime dependencies.

    >>> round(bracketed_root(lambda x: x * x - 2.0, 0.0, 2.0), 15)
    1.414213562373095
    """
    fa, fb = f(a), f(b)
    if fa == 0:
        return a
    if fb == 0:
        return b
    if (fa > 0) == (fb > 0):
        raise ValueError("bracketed_root: f(a) and f(b) must differ in sign")
    side = 0
    for _ in range(maxiter):
        x = b - fb * (b - a) / (fb - fa)
        fx = f(x)
        if fx == 0 or abs(b - a) <= rtol * max(abs(a), abs(b)):
            return x
        if (fx > 0) == (fb > 0):
            b, fb = x, fx
            if side == 1:
                fa /= 2      # Illinois: halve the stale end so both ends of the bracket move
            side = 1
        else:
            a, fa = x, fx
            if side == -1:
                fb /= 2
            side = -1
    return x

def _locate(sys, z0, t0, h_hi, test_index, f_lo, f_hi, tol=1e-13):
    """Regula falsi (Illinois) in h in (0, h_hi) for a sign change of test ``test_index``."""
    a, b, fa, fb = 0.0, h_hi, f_lo, f_hi
    side = 0
    best = None
    for _ in range(100):
        h = b - fb * (b - a) / (fb - fa)
        if not (min(a, b) < h < max(a, b)):
            h = 0.5 * (a + b)
        p = sys.point(z0, t0, h)
        if p is None:
            return best
        f = p[2 + test_index]
        best = p
        if f * fb > 0:
            b, fb = h, f
            if side == -1:
                fa /= 2
            side = -1
        else:
            a, fa = h, f
            if side == +1:
                fb /= 2
            side = +1
        if abs(b - a) <= tol * abs(h_hi) or f == 0:
            break
    return best


def _amp(z, fix):
    return float(np.sqrt(ellipse.norm2(st.unpack(z[:4], fix)[0])))


def continue_branch(c, A0, nu0, lam0, *, fix, G=1.0, direction=-1, lam_min=-np.inf,
                    lam_max=np.inf, ds=1e-3, ds_max=None, ds_min=1e-10, n_max=1000,
                    amp_min=0.0, ratio_min=0.0, stop_at_fold=False, name="branch",
                    with_stability=True):
    """Continue the quasi-steady state (A0, nu0) at lambda0 (Newton-polished first).

    ``direction``: initial sign of d lambda/ds.  Stops when lambda leaves [lam_min, lam_max],
    |Abar| falls below ``amp_min`` (approach to a Hopf point, where the phase-fixed system is
    singular), the smaller component falls below ``ratio_min`` |Abar| (approach to a planar
    state), after ``n_max`` points, or at the first fold if ``stop_at_fold``.
    """
    ds_max = ds if ds_max is None else ds_max
    A, nu = st.solve(A0, nu0, lam0, G, c, fix=fix)
    sys = _System(c, fix, G)
    z = np.concatenate([st.pack(A, nu, fix), [lam0]])
    _, DF = sys.F(z)
    t = sys.tangent(DF, np.array([0, 0, 0, 0, float(direction)]))
    bp = np.linalg.det(np.vstack([DF, t]))
    zs, special = [z], []
    h = ds
    while len(zs) < n_max:
        p = sys.point(z, t, h)
        # reject a step whose tangent turns too far or whose corrector moved far from the
        # predictor (both measure curvature on the scale of the step): it may have jumped to
        # another branch
        if (p is None or p[1] @ t < _COS_MAX_TURN or np.linalg.norm(p[0] - z - h * t) > 0.1 * h
                or abs(_amp(p[0], fix) - _amp(z, fix)) > 0.2 * _amp(z, fix)):
            h /= 2
            if h < ds_min:
                break
            continue
        z1, t1, fold1, bp1 = p
        Az, _ = st.unpack(z1[:4], fix)
        nA = np.sqrt(ellipse.norm2(Az))
        if not (lam_min <= z1[4] <= lam_max) or nA < amp_min or np.min(np.abs(Az)) < ratio_min * nA:
            break
        events = []
        if np.sign(fold1) != np.sign(t[4]):
            events.append(("fold", 0, t[4], fold1))
        if np.sign(bp1) != np.sign(bp):
            events.append(("branch point", 1, bp, bp1))
        stop = False
        for kind, k, f0, f1 in events:
            q = _locate(sys, z, t, h, k, f0, f1)
            if q is not None:
                Aq, nuq = st.unpack(q[0][:4], fix)
                special.append(SpecialPoint(kind, float(q[0][4]), Aq, float(nuq)))
                if kind == "fold" and stop_at_fold:
                    zs.append(q[0])
                    stop = True
        if stop:
            break
        if t1 @ t > _COS_GROW:
            h = min(h * 1.5, ds_max)
        z, t, bp = z1, t1, bp1
        zs.append(z)
    return _branch_from(c, np.array(zs), fix, G, name, special, with_stability)


def _branch_from(c, Z, fix, G, name, special, with_stability=True):
    A = np.array([st.unpack(z[:4], fix)[0] for z in Z])
    nu, lam = Z[:, 3], Z[:, 4]
    ev = np.zeros((len(Z), 4), complex)
    gold = np.zeros(len(Z), complex)
    kinds = []
    if with_stability:
        for i in range(len(Z)):
            s = st.stability(A[i], nu[i], lam[i], G, c)
            ev[i], gold[i] = s.eigenvalues, s.goldstone if s.goldstone is not None else np.nan
            kinds.append(s.kind)
    return Branch(name, lam, A, nu, ev, gold, kinds, special)


# ---------------------------------------------------------------------------------------------
# the branches of Section 5
# ---------------------------------------------------------------------------------------------
def trivial_branch(c, lam, G=1.0):
    """Steady deflection A = 0 at the given lambdas, with its eigenvalues (eq. linear about
    steady deflection) and Hopf points located where a real part crosses zero."""
    lam = np.asarray(lam, dtype=float)
    Z = np.zeros((len(lam), 5))
    Z[:, 4] = lam
    br = _branch_from(c, Z, 0, G, "steady deflection", [])
    for block, name in ((slice(0, 2), "longitudinal"), (slice(2, 4), "transverse")):
        def re_max(x, block=block):
            L = st.linearisation(np.zeros(2), 0.0, x, G, c)[block, block]
            return float(np.max(np.linalg.eigvals(L).real))
        r = np.array([re_max(x) for x in lam])
        for i in np.nonzero(np.sign(r[1:]) != np.sign(r[:-1]))[0]:
            x = bracketed_root(re_max, lam[i], lam[i + 1])
            br.special.append(SpecialPoint(f"hopf ({name})", x, np.zeros(2, complex), 0.0))
    if br.special:
        # the Hopf points join the samples, so that stability changes exactly there
        grid = np.unique(np.concatenate([lam, [p.lam for p in br.special]]))
        Z = np.zeros((len(grid), 5))
        Z[:, 4] = grid
        br = _branch_from(c, Z, 0, G, br.name, br.special)
    return br


def _with_special_points(c, br, fix, G, kinds=("branch point",)):
    """The branch with its special points of the given kinds inserted among the samples (in
    arclength order, by nearest sample), so that stability changes exactly there."""
    pts = [p for p in br.special if p.kind in kinds]
    if not pts:
        return br
    Z = [np.concatenate([st.pack(a, n, fix), [l]]) for a, n, l in zip(br.A, br.nu, br.lam)]
    for p in pts:
        i = int(np.argmin(np.abs(br.lam - p.lam)))
        # insert on the side of sample i where the special point lies along the branch
        j = i + 1 if (i + 1 < len(br.lam) and (br.lam[i] - p.lam) * (br.lam[i] - br.lam[i + 1]) > 0) else i
        Z.insert(j, np.concatenate([st.pack(p.A, p.nu, fix), [p.lam]]))
    return _branch_from(c, np.array(Z), fix, G, br.name, br.special)


def beating_branch(c, direction, lam_hi, *, ds=None, n_max=200, G=1.0):
    """Longitudinal ('x') or transverse ('y') beating from lambda_hi down towards its Hopf point,
    started from the closed form (eqs. mag nu long / trans); branch points are located (for
    transverse beating: the birth of elliptical whirling at dF_W)."""
    B, nu = cf.beating(c, lam_hi, G * G, direction)
    e = np.array([1, 0] if direction == "x" else [0, 1], complex)
    fix = 0 if direction == "x" else 1
    thr = cf.dF_par(c) if direction == "x" else cf.dF_perp(c)
    _, nu_thr = cf.beating(c, thr, G * G, direction)
    ds = _chord(lam_hi - thr, B, nu - nu_thr) / n_max if ds is None else ds
    name = "longitudinal beating" if direction == "x" else "transverse beating"
    br = continue_branch(c, B * e, nu, lam_hi, fix=fix, G=G, direction=-1, ds=ds,
                         n_max=n_max, amp_min=2e-2 * B, name=name)
    return _with_special_points(c, br, fix, G)


def _chord(*d):
    """Step that spreads about n points over a branch of these coordinate extents."""
    return 1.05 * float(np.sqrt(np.sum(np.square(d))))


def _solve_fixed_w(c, w, theta, Ay, nu, lam, G, tol=1e-15, maxit=30):
    """Elliptical whirling with |A_x| = w prescribed (A_x = w e^(i theta), A_y real), lambda free:
    Newton in (theta, A_y, nu, lambda).  Regular down to w -> 0, unlike continuation in lambda
    (the branch ends in a pitchfork on transverse beating, where the lambda-system is singular)."""
    u = np.array([theta, Ay, nu, lam], dtype=float)
    for _ in range(maxit):
        A = np.array([w * np.exp(1j * u[0]), u[1]])
        R = st.to_real(st.steady_residual(A, u[2], u[3], G, c))
        L = st.linearisation(A, u[2], u[3], G, c)
        J = np.empty((4, 4))
        J[:, 0] = L @ st.to_real(np.array([1j * A[0], 0]))
        J[:, 1] = L[:, 2]
        J[:, 2] = st.to_real(-1j * A)
        J[:, 3] = st.to_real(complex(c.gamma) * A)
        du = np.linalg.solve(J, -R)
        u += du
        if np.linalg.norm(du[1:]) <= tol * np.linalg.norm(u[1:]) and abs(du[0]) <= 1e-13:
            return u
    raise st.NoConvergence(f"elliptical whirling with |A_x| = {w:.3g} did not converge")


def _birth(c, A, nu, lam, G, n=24):
    """Follow elliptical whirling from (A, nu, lam) to its birth: |A_x| = w decreasing
    geometrically to 1e-6 of its start, lambda free; the end point (w -> 0, lambda -> dF_W) by
    Richardson extrapolation of lambda(w) = lambda_W + c2 w^2 + c4 w^4 + ... from the last points."""
    A = st.phase_fix(A, 1)
    w0 = abs(A[0])
    u = np.array([np.angle(A[0]), A[1].real, nu, lam])
    pts = []
    for w in w0 * np.logspace(0, -6, n)[1:]:
        u = _solve_fixed_w(c, w, *u, G)
        pts.append((w, u.copy()))
    (w1, u1), (w2, u2) = pts[-2], pts[-1]
    r = (w2 / w1) ** 2
    end = (u2 - r * u1) / (1 - r)            # eliminates the w^2 term (w^4 ~ 1e-24 relative)
    Z = [np.array([w * np.cos(v[0]), w * np.sin(v[0]), v[1], v[2], v[3]]) for w, v in pts]
    Z.append(np.array([0.0, 0.0, end[1], end[2], end[3]]))
    return Z


def elliptical_whirling_branch(c, lam_hi, *, ds=None, n_max=200, G=1.0, ratio_stop=2e-2):
    """Clockwise elliptical whirling continued from circular whirling (eq. whirling free, the
    guess) at lambda_hi down to its birth from transverse beating at dF_W.

    Pseudo-arclength continuation in lambda runs until |A_x|/|A| < ``ratio_stop``; the rest of
    the way the longitudinal amplitude |A_x| is the parameter (:func:`_birth`), and the birth
    point is recorded as the branch's fold (lambda is smallest there)."""
    A0, nu0 = st.circular_guess(c, lam_hi, +1)
    A0 = np.array([A0[0] * G, A0[1] * G])
    lw = cf.dF_W(c)
    Bw, nuw = cf.beating(c, lw, G * G, "y")
    ds = _chord(lam_hi - lw, abs(A0[0]), abs(A0[1]) - Bw, nu0 - nuw) / n_max if ds is None else ds
    parts, special, nu_start = [], [], nu0 * G * G
    for _ in range(50):          # more legs only if n_max points did not reach the ratio stop
        br = continue_branch(c, A0, nu_start, lam_hi, fix=1, G=G, direction=-1, ds=ds,
                             n_max=2 * n_max, ratio_min=ratio_stop, stop_at_fold=True,
                             name="clockwise elliptical whirling", with_stability=False)
        parts.append(np.array([np.concatenate([st.pack(a, n, 1), [l]])
                               for a, n, l in zip(br.A, br.nu, br.lam)]))
        special += br.special
        if any(p.kind == "fold" for p in br.special):  # pragma: no cover - ratio stop comes first
            raise RuntimeError("elliptical whirling folded before approaching transverse beating")
        A0, nu_start, lam_hi = br.A[-1], br.nu[-1], br.lam[-1]
        if abs(A0[0]) < 1.5 * ratio_stop * np.sqrt(ellipse.norm2(A0)) or len(br.lam) < 2 * n_max:
            break
    Z = np.vstack([parts[0]] + [p[1:] for p in parts[1:]])
    Z = np.vstack([Z, _birth(c, br.A[-1], br.nu[-1], br.lam[-1], G)])
    zb = Z[-1]
    Ab, nub = st.unpack(zb[:4], 1)
    special = special + [SpecialPoint("fold", float(zb[4]), Ab, float(nub))]
    return _branch_from(c, Z, 1, G, br.name, special)


def elliptical_whirling_at(c, lam, lam_start=None, ratio_stop=2e-2):
    """Clockwise elliptical whirling (A, nu) at G = 1, dF = lambda > dF_W: continued from the
    circular-whirling guess at ``lam_start`` (default max(2 lambda, 4 dF_W)) down to lambda.

    Close to the birth (|A_x| < ``ratio_stop`` |A| before lambda is reached) the branch is
    followed with |A_x| = w as the parameter, and w is found by the secant method on
    lambda(w^2), which is nearly linear there (lambda - dF_W ~ w^2)."""
    lw = cf.dF_W(c)
    if not lam > lw:
        raise ValueError(f"elliptical whirling exists for dF/G^2 > dF_W/G^2 = {lw:.6g}, got {lam}")
    lam_start = max(2 * lam, 4 * lw) if lam_start is None else lam_start
    A0, nu0 = st.circular_guess(c, lam_start, +1)
    br = continue_branch(c, A0, nu0, lam_start, fix=1, direction=-1, lam_min=lam,
                         ds=(lam_start - lam) / 20, n_max=400, ratio_min=ratio_stop,
                         with_stability=False)
    A, nu, l0 = br.A[-1], br.nu[-1], br.lam[-1]
    if abs(A[0]) >= 1.5 * ratio_stop * np.sqrt(ellipse.norm2(A)):
        # stopped by the lambda window: the last point is the guess for the solve at lambda
        return st.solve(A, nu, lam, 1.0, c, fix=1)
    A = st.phase_fix(A, 1)
    q0, u0 = abs(A[0]) ** 2, np.array([np.angle(A[0]), A[1].real, nu, l0])
    q1 = q0 / 2
    u1 = _solve_fixed_w(c, np.sqrt(q1), *u0, 1.0)
    for _ in range(60):
        if u1[3] == u0[3]:
            break
        q2 = q1 + (lam - u1[3]) * (q1 - q0) / (u1[3] - u0[3])
        q2 = min(max(q2, q1 / 10), 10 * q1)        # keep the secant step tame
        q0, u0 = q1, u1
        q1, u1 = q2, _solve_fixed_w(c, np.sqrt(q2), *u1, 1.0)
        if abs(u1[3] - lam) <= 4e-16 * abs(lam):
            break
    return np.array([np.sqrt(q1) * np.exp(1j * u1[0]), u1[1]]), u1[2]


@dataclass
class Diagram:
    """The bifurcation diagram of Fig. 6a at G = 1: branches and their special points."""
    steady: Branch
    longitudinal: Branch
    transverse: Branch
    whirling_cw: Branch
    whirling_ccw: Branch

    @property
    def branches(self):
        return [self.steady, self.longitudinal, self.transverse, self.whirling_cw,
                self.whirling_ccw]

    def n_points(self):
        return sum(len(b.lam) for b in self.branches[:4])


def bifurcation_diagram(c, lam_lo, lam_hi, n_points=400):
    """Steady deflection, longitudinal and transverse beating and elliptical whirling on
    [lam_lo, lam_hi] with stability, about ``n_points`` points in all (a quarter each)."""
    n = max(n_points // 4, 8)
    steady = trivial_branch(c, np.linspace(lam_lo, lam_hi, n))
    lon = beating_branch(c, "x", lam_hi, n_max=n)
    tra = beating_branch(c, "y", lam_hi, n_max=n)
    ew = elliptical_whirling_branch(c, lam_hi, n_max=n)
    return Diagram(steady, lon, tra, ew, ew.mirrored("counter-clockwise elliptical whirling"))
