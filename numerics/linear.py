"""Linear theory of the clamped follower-force filament (paper Section 3, eqs. phi def text, adjoint def).

Horizontal small deflections obey r'''' + F r'' + r_t = 0 with the clamp r(0) = r'(0) = 0 and the
free follower-force tip r''(1) = r'''(1) = 0.  Modes e^(lambda t) varphi(s) solve

    varphi'''' + F varphi'' + lambda varphi = 0,                         (eq. phi def text, lambda = i omega)

whose characteristic roots are +-k1, +-k2 with k^2 = z, z^2 + F z + lambda = 0.

The ODE, its boundary conditions and normalisation, and those of the adjoint, are read from
:mod:`problem` (the one place that states them): boundary rows, the dispersion determinant and the
collocation matrices are built from that data.

Everything here is mpmath at the caller's precision (``mp.workdps`` contexts; guard digits are
added internally and results are rounded to the caller's precision on return).  A double-precision
Chebyshev collocation of the fourth-order problem only supplies starting points, so no eigenvalue
or threshold needs a user guess.

Public API (see ARCHITECTURE.md): :func:`dispersion`, :func:`eigenvalues`, :func:`threshold`,
:func:`eigenfunction`, :func:`adjoint`, :func:`adjoint_derivative_conj`, :func:`residuals`,
and the dataclasses :class:`Modes`, :class:`Threshold`.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from mpmath import mp

import problem as P

__all__ = [
    "Modes", "Threshold", "dispersion", "eigenvalues", "threshold", "eigenfunction", "adjoint",
    "adjoint_derivative_conj", "characteristic_roots", "residuals", "tip_determinant",
]

_GUARD = 20  # decimal guard digits carried inside every high-precision computation


# ----------------------------------------------------------------------------------------------
# small helpers
# ----------------------------------------------------------------------------------------------
def _check_F(F):
    """Validate a follower force: real, finite, >= 0."""
    try:
        Fm = mp.mpf(F)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"follower force F must be a real number, got {F!r}") from exc
    if not mp.isfinite(Fm) or Fm < 0:
        raise ValueError(f"follower force F must be finite and >= 0, got {F!r}")
    return Fm


def _sinhc(k):
    """sinh(k)/k, an even entire function of k (no cancellation: sinh is accurate relatively)."""
    if k == 0:
        return mp.mpf(1)
    return mp.sinh(k) / k


def _z_roots(lam, F):
    """The two roots z = k^2 of z^2 + F z + lam = 0, larger modulus first computed stably.

    Returns (z_small, z_large) with |z_small| <= |z_large| (a = k1^2, b = k2^2).
    """
    disc = mp.sqrt(F * F - 4 * lam)
    # the root with no cancellation, then the other one from the product z1 z2 = lam
    zp, zm = -(F + disc) / 2, -(F - disc) / 2
    big = zp if abs(zp) >= abs(zm) else zm
    if big == 0:
        return mp.mpc(0), mp.mpc(0)
    small = lam / big
    return small, big


def _divided_differences(a, b):
    """Values at s = 1 of g, g', g'', g''' for the fundamental solution g of the mode ODE.

    g(s) = [sinh(k_a s)/k_a - sinh(k_b s)/k_b] / (a - b) with a = k_a^2, b = k_b^2 is the solution
    of g'''' + F g'' + lam g = 0, g(0) = g'(0) = g''(0) = 0, g'''(0) = 1.  Each quantity is a
    divided difference of an entire function of z = k^2, hence entire in (lam, F).  Cancellation
    when a ~ b costs log10(|a|/|a-b|) digits, which the caller's guard covers; a == b exactly is
    handled by symmetric perturbation (error O(h^2)).
    """
    if a == b:
        h = (abs(a) + 1) * mp.mpf(10) ** (-(mp.dps // 2) - 2)
        a, b = a + h, a - h
    ka, kb = mp.sqrt(a), mp.sqrt(b)
    sa, sb = _sinhc(ka), _sinhc(kb)
    ca, cb = mp.cosh(ka), mp.cosh(kb)
    d = a - b
    return ((sa - sb) / d, (ca - cb) / d, (a * sa - b * sb) / d, (a * ca - b * cb) / d)


def _cancellation_digits(lam, F):
    """Extra digits lost in the divided differences (|a| / |a - b|)."""
    a, b = _z_roots(mp.mpc(lam), mp.mpf(F))
    d = abs(a - b)
    scale = abs(a) + abs(b) + 1
    if d == 0:
        return mp.dps + 5
    return max(0, int(mp.log10(scale / d)) + 1)


# ----------------------------------------------------------------------------------------------
# dispersion relation
# ----------------------------------------------------------------------------------------------
def _check_even_clamped(prob):
    """The divided-difference route needs what it uses: an even fourth-order ODE whose f-term is
    the eigenvalue (characteristic polynomial z^2 + F z + lambda in z = k^2), the clamp
    f(0) = f'(0) = 0 (clamped solutions spanned by g', g) and two conditions at the tip."""
    if not (prob.order == 4 and P.is_even(prob) and prob.ode[0] == P.LAMBDA and prob.ode[2] == P.F
            and sorted(P.clamp_orders(prob)) == [0, 1] and len(P.tip_rows(prob)) == 2):
        raise NotImplementedError(f"{prob.name}: only f'''' + F f'' + lambda f = 0 with the clamp "
                                  "f(0) = f'(0) = 0 and two tip conditions is implemented")


def tip_determinant(g, lam, F, prob=None):
    """det [B_i(h_j)]: the tip conditions B_1, B_2 (at s = 1) of ``prob`` (default
    :data:`problem.MODE`) applied to the clamped solutions h_1 = g', h_2 = g, where
    g = (g(1), g'(1), g''(1), g'''(1)) are values of the fundamental solution (g(0) = g'(0) =
    g''(0) = 0, g'''(0) = 1); higher derivatives come from the ODE.  Plain arithmetic only, so
    mpmath numbers, flint balls and jets all work.

    >>> print(tip_determinant((0, 0, 1, 2), 3, 5))     # g'''^2 - g'' g'''' = 4 - 1 (-5)
    9
    """
    prob = P.MODE if prob is None else prob
    env = {"F": F, "lambda": lam}
    rows = P.tip_rows(prob)
    top = max(k for bc in rows for k in bc.orders) + 2
    vals = list(g)
    while len(vals) < top:      # g^(n) from the ODE differentiated n - 4 times
        vals.append(P.higher_derivative(prob, vals[-4:], env))
    h = (lambda k, x: vals[k + 1], lambda k, x: vals[k])
    (r00, r01), (r10, r11) = [[P.bc_value(bc, hj, env) for hj in h] for bc in rows]
    return r00 * r11 - r01 * r10


def _dispersion_raw(lam, F):
    a, b = _z_roots(lam, F)
    return tip_determinant(_divided_differences(a, b), lam, F)


def dispersion(lam, F):
    """Dispersion relation D(lambda; F), entire in lambda and F; its zeros are the eigenvalues.

    With the fundamental solution g of varphi'''' + F varphi'' + lambda varphi = 0
    (g(0) = g'(0) = g''(0) = 0, g'''(0) = 1), the clamped solutions are c2 g' + c3 g, and the
    free-tip conditions varphi''(1) = varphi'''(1) = 0 (eq. phi def text, read from
    :data:`problem.MODE` by :func:`tip_determinant`) give the 2x2 boundary determinant (the
    reduced form of the 4x4 one)

        D = g'''(1)^2 - g''(1) g''''(1) = g'''(1)^2 + F g''(1)^2 + lambda g(1) g''(1),

    where, with a = k1^2, b = k2^2 the roots of z^2 + F z + lambda = 0,

        g(1)   = [sinh(k1)/k1 - sinh(k2)/k2] / (a - b),
        g''(1) = [a sinh(k1)/k1 - b sinh(k2)/k2] / (a - b),
        g'''(1) = [a cosh(k1) - b cosh(k2)] / (a - b).

    These are divided differences of entire even functions of k, so D has no spurious zeros or
    poles at k1 = k2 or k = 0.  At F = 0 it reduces to (1 + cos(mu) cosh(mu))/2, lambda = -mu^4
    (the clamped-free beam).  Evaluated with guard digits; returned at the caller's precision.

    >>> from mpmath import mp
    >>> with mp.workdps(20):
    ...     mu = mp.mpf('1.8751040687119611664')   # first clamped-free beam root
    ...     abs(dispersion(-mu**4, 0)) < mp.mpf(10)**-17
    True
    >>> with mp.workdps(15):
    ...     print(mp.nstr(dispersion(0, 0), 10))
    (1.0 + 0.0j)
    """
    F = _check_F(F)
    lam = mp.mpc(lam)
    _check_even_clamped(P.MODE)
    extra = _cancellation_digits(lam, F)
    with mp.workdps(mp.dps + _GUARD + extra):
        val = _dispersion_raw(mp.mpc(lam), mp.mpf(F))
    return +val


# ----------------------------------------------------------------------------------------------
# double-precision Chebyshev collocation: starting points only
# ----------------------------------------------------------------------------------------------
def _cheb(N):
    """Chebyshev points on [-1, 1] (descending) and the differentiation matrix (Trefethen)."""
    x = np.cos(np.pi * np.arange(N + 1) / N)
    c = np.ones(N + 1)
    c[0] = c[-1] = 2.0
    c *= (-1.0) ** np.arange(N + 1)
    X = np.tile(x, (N + 1, 1)).T
    dX = X - X.T
    Dm = np.outer(c, 1.0 / c) / (dX + np.eye(N + 1))
    Dm -= np.diag(Dm.sum(axis=1))
    return x, Dm


def _collocation_size(F):
    return int(48 + 4 * math.sqrt(F))


def _collocation_eigenvalues(F, N=None):
    """Eigenvalues lambda of -(D^4 + F D^2) with the clamp/free-tip BCs, double precision.

    The four boundary conditions (:data:`problem.MODE`, two at each end) eliminate the unknowns
    at the two outermost nodes at each end.
    """
    F = float(F)
    if N is None:
        N = _collocation_size(F)
    x, D1 = _cheb(N)      # x = 2 s - 1: s descends from 1 (index 0) to 0 (index N)
    D1 = 2.0 * D1
    D2 = D1 @ D1
    D3 = D2 @ D1
    D4 = D2 @ D2
    prob = P.MODE
    if prob.ode[0] != P.LAMBDA or any(n.startswith("lambda") for c in prob.ode[1:]
                                      for _, names in c.terms for n in names):
        raise NotImplementedError("collocation needs an ODE whose only eigenvalue term is lambda f")
    env = {"F": F}
    Dk = [np.eye(N + 1), D1, D2, D3, D4]
    L = -sum(P.value(c, env) * Dk[k] for k, c in enumerate(prob.ode) if k and c)
    # boundary rows from the problem's conditions: s = 0 is node N, s = 1 is node 0
    Cm = np.vstack([sum(P.value(c, env) * Dk[k][N if bc.point == 0 else 0] for c, k in bc.terms)
                    for bc in prob.bcs])
    bidx = np.array([0, 1, N - 1, N])
    iidx = np.arange(2, N - 1)
    elim = -np.linalg.solve(Cm[:, bidx], Cm[:, iidx])  # u_b = elim @ u_i
    A = L[np.ix_(iidx, iidx)] + L[np.ix_(iidx, bidx)] @ elim
    ev = np.linalg.eigvals(A)
    return ev[np.argsort(-ev.real)]


def _collocation_guesses(F):
    """Collocation eigenvalues that are resolved: present (to 1e-2 relative: near-double roots are
    sensitive) at sizes N and 3N/2.

    The boundary-row elimination produces a spurious conjugate pair of huge modulus whose value
    moves with N; comparing two resolutions removes it and any other unresolved value.
    """
    N = _collocation_size(F)
    a = _collocation_eigenvalues(F, N)
    b = _collocation_eigenvalues(F, (3 * N) // 2)
    keep = [z for z in a if np.min(np.abs(b - z)) <= 1e-2 * (abs(z) + 1)]
    return np.array(keep)


def _order(values):
    """Sort by real part descending, the +Im member of a conjugate pair first."""
    return sorted(values, key=lambda z: (-float(mp.re(z)), -float(mp.im(z))))


# ----------------------------------------------------------------------------------------------
# root polishing with precision doubling
# ----------------------------------------------------------------------------------------------
def _polish_eigenvalue(guess, F, dps, deflate=()):
    """Secant iteration on D(., F) / prod(. - r, r in deflate) from a double-precision guess,
    doubling precision each stage.  Deflating by already-found nearby roots lets the partner of
    a near-double root (two eigenvalues about to merge into a conjugate pair) be found."""
    lam = mp.mpc(guess)
    digits = 4
    scale = abs(lam) + 1

    def f(z):
        val = dispersion(z, F)
        for r in deflate:
            val /= z - r
        return val

    while True:
        work = min(2 * digits + 10, dps + 10)
        with mp.workdps(work):
            lam = mp.mpc(lam)
            x1 = lam * (1 + mp.mpf(10) ** (-digits)) + mp.mpf(10) ** (-digits)
            lam = mp.findroot(f, (lam, x1), solver="secant",
                              tol=(mp.mpf(10) ** (-work + 4) * scale) ** 2, maxsteps=200)
        if work >= dps + 10:
            return lam
        digits = work - 6


def eigenvalues(F, n=4):
    """The n leading eigenvalues lambda_j(F) (largest real part first) at the current precision.

    Zeros of :func:`dispersion`.  Starting points come from a double-precision Chebyshev
    collocation (size 48 + 4 sqrt(F)); each is polished by secant iterations on D with precision
    doubling.  Conjugate pairs are both listed, +Im member first (if n splits a pair, only the
    +Im member is returned).  Cost grows with F through the collocation size (F = 1e4: N = 448).

    >>> from mpmath import mp
    >>> with mp.workdps(20):
    ...     print(mp.nstr(eigenvalues(0, 2)[0].real, 15))   # -mu1^4 of the clamped-free beam
    -12.3623633683262
    """
    F = _check_F(F)
    n = int(n)
    if n < 1:
        raise ValueError("n must be a positive integer")
    dps = mp.dps
    guesses = _collocation_guesses(float(F))
    if len(guesses) < n:
        raise ValueError(f"only {len(guesses)} eigenvalues resolved by collocation at F={F}")
    # keep enough candidates that the leading n survive re-ordering after polishing
    cands = guesses[: n + 4]
    out = []
    for g in cands:
        near = [o for o in out if abs(o - complex(g)) < 1e-2 * (abs(complex(g)) + 1)]
        lam = _polish_eigenvalue(complex(g), F, dps, near)
        if abs(mp.im(lam)) <= mp.mpf(10) ** (-dps) * abs(lam):
            lam = mp.mpc(mp.re(lam), 0)  # a real eigenvalue polished from a complex guess
        if abs(lam - complex(g)) > 1e-2 * (abs(complex(g)) + 1):
            raise RuntimeError(f"eigenvalue polishing left the guess {complex(g)} (got {lam})")
        if all(abs(lam - o) > mp.mpf(10) ** (-dps // 2) * (abs(lam) + 1) for o in out):
            out.append(lam)
    with mp.workdps(dps):
        out = [+z for z in _order(out)]
    return out[:n]


# ----------------------------------------------------------------------------------------------
# threshold
# ----------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Threshold:
    """Neutral-stability point: follower force Fc and frequency omega (lambda = +- i omega)."""
    Fc: object
    omega: object


@functools.lru_cache(maxsize=None)
def _threshold_double():
    """Double-precision (Fc, omega): scan the leading collocation eigenvalue, bracket, then refine.

    Re lambda_1(F) is smooth across the crossing, so false position (Illinois variant) reaches
    the 1e-9 the Newton stage wants in a handful of eigenvalue solves, where bisection needs
    thirty; the cold start of every command pays for this scan.
    """
    def rate(F):
        return float(_collocation_guesses(F)[0].real)

    step = 4.0
    lo, flo = 0.0, rate(0.0)
    for F in np.arange(step, 200.0 + step, step):
        r = rate(F)
        if flo < 0 <= r:
            hi, fhi = float(F), r
            break
        lo, flo = float(F), r
    else:  # pragma: no cover - the scan always brackets the flutter point
        raise RuntimeError("no threshold found for F in [0, 200]")
    side = 0
    for _ in range(60):
        mid = hi - fhi * (hi - lo) / (fhi - flo)
        fm = rate(mid)
        if fm < 0:
            lo, flo = mid, fm
            if side == -1:
                fhi /= 2  # Illinois: halve the stale end so the bracket shrinks from both sides
            side = -1
        else:
            hi, fhi = mid, fm
            if side == 1:
                flo /= 2
            side = 1
        if hi - lo < 1e-9 * hi or abs(fm) < 1e-10:
            break
    F = mid
    return F, abs(_collocation_guesses(F)[0].imag)


def _threshold_newton(F0, w0, dps):
    """Newton on Re D(i omega, F) = Im D(i omega, F) = 0 with precision doubling.

    Partial derivatives by central differences at 1.5x precision (step 10^(-p/2): O(h^2) = 10^-p).
    """
    F, w = mp.mpf(F0), mp.mpf(w0)
    digits = 6
    while True:
        work = min(2 * digits + 10, dps + 10)
        for _ in range(3 if work >= dps + 10 else 1):
            with mp.workdps(work + _GUARD):
                F, w = mp.mpf(F), mp.mpf(w)
                D0 = _dispersion_raw(mp.mpc(0, w), F)
            with mp.workdps(work + work // 2 + _GUARD):
                h = mp.mpf(10) ** (-(work // 2) - 2)
                hF, hw = h * F, h * w
                DF = (_dispersion_raw(mp.mpc(0, w), F + hF)
                      - _dispersion_raw(mp.mpc(0, w), F - hF)) / (2 * hF)
                Dw = (_dispersion_raw(mp.mpc(0, w + hw), F)
                      - _dispersion_raw(mp.mpc(0, w - hw), F)) / (2 * hw)
            with mp.workdps(work + _GUARD):
                J = mp.matrix([[mp.re(DF), mp.re(Dw)], [mp.im(DF), mp.im(Dw)]])
                step = mp.lu_solve(J, mp.matrix([-mp.re(D0), -mp.im(D0)]))
                F, w = F + step[0], w + step[1]
                rel = max(abs(step[0]) / F, abs(step[1]) / w)
        if work >= dps + 10:
            if rel > mp.mpf(10) ** (-dps - 3):
                raise RuntimeError(f"threshold Newton did not converge (last step {rel})")
            return F, w
        digits = work - 6


@functools.lru_cache(maxsize=64)
def _threshold_cached(dps):
    F0, w0 = _threshold_double()
    F, w = _threshold_newton(F0, w0, dps)
    return F, w


def threshold():
    """Threshold (Fc, omega) of eq. (linear homogeneous threshold) at the current precision.

    The leading eigenvalue pair crosses the imaginary axis at lambda = +- i omega when F = Fc.
    A double-precision collocation scan brackets the sign change of Re lambda_1(F) (cached); the
    pair (Fc, omega) is then refined by Newton's method on Re D(i omega, F) = Im D(i omega, F) = 0
    (see :func:`dispersion`) with precision doubling.  Results are cached per precision.

    >>> from mpmath import mp
    >>> with mp.workdps(30):
    ...     t = threshold()
    ...     k1, k2 = characteristic_roots(t.Fc, t.omega)
    ...     print(abs(dispersion(mp.mpc(0, t.omega), t.Fc)) < 1e-25, mp.nstr(k2, 8))
    True (0.39575005 + 6.2033121j)
    """
    dps = mp.dps
    F, w = _threshold_cached(dps)
    with mp.workdps(dps):
        return Threshold(+F, +w)


# ----------------------------------------------------------------------------------------------
# eigenfunction and adjoint as exponential sums
# ----------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Modes:
    """f(s) = sum_j coefs[j] * exp(roots[j] * s) (mpc tuples at the precision of construction)."""
    roots: tuple
    coefs: tuple

    def __call__(self, s, k=0):
        """k-th derivative at s (mpmath)."""
        return mp.fsum(c * r ** k * mp.exp(r * s) for r, c in zip(self.roots, self.coefs))


def characteristic_roots(Fc, omega):
    """(k1, k2): roots of k^4 + Fc k^2 + i omega = 0 (eq. phi def text).

    Convention: z1, z2 are the roots of z^2 + Fc z + i omega = 0 with |z1| <= |z2|, and
    k_j = sqrt(z_j) is the principal square root (Re k_j >= 0; Im k_j > 0 if Re k_j = 0).
    Near the threshold k1 ~ 1.7 - 1.5i and k2 ~ 0.4 + 6.2i.

    >>> from mpmath import mp
    >>> with mp.workdps(20):
    ...     k1, k2 = characteristic_roots(30, 100)
    ...     print(abs(k1**4 + 30*k1**2 + 100j) < 1e-15, mp.re(k1) > 0, mp.re(k2) > 0)
    True True True
    """
    F = _check_F(Fc)
    w = mp.mpf(omega)
    z1, z2 = _z_roots(mp.mpc(0, w), F)
    return mp.sqrt(z1), mp.sqrt(z2)


def _bc_row(roots, order, point):
    return [r ** order * mp.exp(r * point) for r in roots]


def _terms(bc, env):
    """A :class:`problem.BC` as the (coefficient, order, point) terms of :func:`_solve_modes`."""
    return [(P.value(c, env), k, bc.point) for c, k in bc.terms]


def _solve_modes(roots, conditions, normalisation):
    """Coefficients of sum c_j e^(r_j s) from 4 homogeneous BCs (singular at an eigenvalue) and
    one normalisation; the homogeneous BC whose removal leaves the best-conditioned 4x4 system
    (largest |det| relative to row norms) is dropped, and its residual is checked by the caller.

    conditions: list of 4 lists of (coefficient, order, point) terms; normalisation likewise = 1.
    """
    def row(terms):
        out = [mp.mpc(0)] * len(roots)
        for coef, order, point in terms:
            out = [o + coef * v for o, v in zip(out, _bc_row(roots, order, point))]
        return out

    rows = [row(c) for c in conditions]
    nrow = row(normalisation)
    best = None
    for drop in range(4):
        M = mp.matrix([r for i, r in enumerate(rows) if i != drop] + [nrow])
        norms = mp.fprod(mp.norm(mp.matrix(M.tolist()[i])) for i in range(4))
        q = abs(mp.det(M)) / norms
        if best is None or q > best[0]:
            best = (q, M)
    sol = mp.lu_solve(best[1], mp.matrix([0, 0, 0, 1]))
    return [sol[i] for i in range(4)]


def eigenfunction(Fc, omega):
    """Neutral mode varphi of eq. (phi def text), normalised varphi(1) = 1, as a :class:`Modes`.

        varphi'''' + Fc varphi'' + i omega varphi = 0,  varphi(0) = varphi'(0) = varphi''(1) = varphi'''(1) = 0.

    roots = [k1, -k1, k2, -k2] with (k1, k2) from :func:`characteristic_roots`.  (Fc, omega)
    must be the threshold to working precision (use :func:`threshold`), otherwise the dropped
    boundary condition is violated by about |D(i omega, Fc)|.  The 4x4 boundary system (rows
    r^m e^(r s0)) is solved with ``_GUARD`` = 20 extra digits.  Measured at the threshold: its
    2-norm condition number is 80-450 depending on which condition is dropped (the best-
    conditioned choice is used), and the coefficients lose at most ~1 digit against a 200-digit
    reference even with no guard digits (|Re k| <= 1.7 there, so e^|Re k| ~ 5 is mild).

    >>> from mpmath import mp
    >>> with mp.workdps(30):
    ...     t = threshold()
    ...     m = eigenfunction(t.Fc, t.omega)
    ...     print(mp.nstr(m.roots[0], 6), abs(m(0)) < 1e-25, abs(m(1) - 1) < 1e-25)
    (1.67019 - 1.46987j) True True
    """
    F = _check_F(Fc)
    dps = mp.dps
    with mp.workdps(dps + _GUARD):
        k1, k2 = characteristic_roots(F, omega)
        roots = [k1, -k1, k2, -k2]
        env = {"F": mp.mpf(F), "lambda": mp.mpc(0, omega)}
        conds = [_terms(bc, env) for bc in P.MODE.bcs]
        coefs = _solve_modes(roots, conds, _terms(P.MODE.normalisation, env))
    with mp.workdps(dps):
        return Modes(tuple(+r for r in roots), tuple(+c for c in coefs))


def adjoint(Fc, omega):
    """Adjoint eigenfunction phi of eq. (adjoint def), normalised phi(0) = 1, as a :class:`Modes`.

        phi'''' + Fc phi'' - i omega phi = 0,  phi'(0) = phi''(0) = phi(1) = phi'''(1) + Fc phi'(1) = 0.

    roots = [conj k1, -conj k1, conj k2, -conj k2] (conjugates of :func:`eigenfunction`'s roots).
    Same guard digits and conditioning as :func:`eigenfunction`.

    >>> from mpmath import mp
    >>> with mp.workdps(30):
    ...     t = threshold()
    ...     p = adjoint(t.Fc, t.omega)
    ...     print(abs(p(0) - 1) < 1e-25, abs(p(1)) < 1e-25)
    True True
    """
    F = _check_F(Fc)
    dps = mp.dps
    with mp.workdps(dps + _GUARD):
        F = mp.mpf(F)
        k1, k2 = characteristic_roots(F, omega)
        roots = [mp.conj(k1), -mp.conj(k1), mp.conj(k2), -mp.conj(k2)]
        env = {"F": F, "lambda*": mp.mpc(0, -mp.mpf(omega))}
        conds = [_terms(bc, env) for bc in P.ADJOINT.bcs]
        coefs = _solve_modes(roots, conds, _terms(P.ADJOINT.normalisation, env))
    with mp.workdps(dps):
        return Modes(tuple(+r for r in roots), tuple(+c for c in coefs))


def adjoint_derivative_conj(Fc, omega):
    """psi = conj(phi)' as a :class:`Modes` (roots [k1, -k1, k2, -k2], as for varphi).

    psi solves the same ODE as varphi with psi(0) = psi'(0) = 0, psi''(1) + Fc psi(1) = 0,
    psi'''(1) + Fc psi'(1) = 0: the combination entering the solvability condition.
    """
    p = adjoint(Fc, omega)
    return Modes(tuple(mp.conj(r) for r in p.roots),
                 tuple(mp.conj(r) * mp.conj(c) for r, c in zip(p.roots, p.coefs)))


def residuals(modes, Fc, omega, kind):
    """Max ODE residual and the boundary residuals of a :class:`Modes`.

    kind: "varphi" (eq. phi def text, :data:`problem.MODE`), "adjoint" (eq. adjoint def,
    :data:`problem.ADJOINT`) or "psi" (conj(phi)', :func:`problem.derivative_problem` of the
    adjoint).  The ODE residual is max_j |c_j p(r_j)|, p(r) the ODE applied to e^(r s) over
    e^(r s) (exact for exponential sums); the BC residuals are |left-hand side - value| of every
    condition, the normalisation last.  Returns a dict {"ode": mpf, "bc": [mpf, ...]}.
    """
    prob = {"varphi": P.MODE, "adjoint": P.ADJOINT, "psi": None}[kind]
    if prob is None:
        prob = P.derivative_problem(P.ADJOINT)
    F = mp.mpf(Fc)
    w = mp.mpf(omega)
    env = {"F": F, "lambda": mp.mpc(0, w), "lambda*": mp.mpc(0, -w)}
    ode = max(abs(c * P.ode_residual_coefficient(prob, r, env)) for r, c in zip(modes.roots, modes.coefs))
    bc = [P.bc_value(b, lambda k, x: modes(x, k), env) - b.value for b in prob.conditions]
    return {"ode": ode, "bc": [abs(b) for b in bc]}
