"""Power-series solutions of the linear problems with polynomial coefficients in s: threshold, modes, ell.

A :class:`problem.LinearProblem` whose ODE coefficients are polynomials in s (the distributed
follower load: varphi'''' + F (1 - s) varphi'' + lambda varphi = 0, :data:`problem.DISTRIBUTED_MODE`)
has entire solutions.  Everything here is read from the problem's data (ODE coefficient list,
boundary rows, normalisation, source), never retyped, so the tip-force problems (constant
coefficients) go through the same code and reproduce the exponential forms of
:mod:`numerics.linear`: the second method's test.

Taylor coefficients at s = 0.  Writing the ODE as sum_k sum_j a_kj s^j f^(k) = q(s) with
a_m0 = 1 (m the order), the coefficient of s^n gives the recurrence

    c_(n+m) ff(n+m, m) = q_n - sum_((k, j) != (m, 0)) a_kj ff(n - j + k, k) c_(n-j+k),

ff(x, k) = x!/(x - k)!, from the m initial values c_k = f^(k)(0)/k!.  The clamp rows
f^(k)(0) = 0 (:func:`problem.clamp_orders`) fix some initial values; a unit initial value at
each free order gives the free basis, and the other rows (the tip conditions) make the
boundary matrix, whose determinant D(F, lambda) vanishes exactly at an eigenvalue.

Truncation bound (the majorant, :func:`tail_bounds`).  With Y_i = f^(i) / kappa^i (i < m) the
ODE is Y' = (sum_j A_j s^j) Y + (source), and kappa the Cauchy bound of the roots of
kappa^m = sum_k |a_k0| kappa^k makes the row norm of A_0 equal to kappa; alpha_j = ||A_j||.
The Taylor coefficients obey (n + 1) Y_(n+1) = sum_j A_j Y_(n-j), so b_n = ||Y_n|| satisfies
b_(n+1) <= sum_j alpha_j b_(n-j) / (n + 1).  With rho the root of
sum_j alpha_j rho^(-j) = rho (M + 1) and C = max_(j <= d) b_(M-j) / rho^(M-j), induction gives
b_n <= C rho^n for every n >= M - d (d the degree in s), so |c_n| <= C rho^n and the remainder
of the j-th derivative of the degree-N truncation is at most

    T_j = sum_(n > N) n^j C rho^n <= C (N + 1)^j rho^(N+1) / (1 - rho (1 + 1/(N+1))^j).

The degree is raised until T_j (j up to the highest derivative a tree uses, default 4) is below
10^-dps times the solution's size: the degree follows from the requested precision through
this bound, which :mod:`numerics.proof.series` evaluates again in balls.

Threshold (Fc, omega): a double-precision Chebyshev collocation of the problem's own operator
(every coefficient evaluated at the nodes) scans F for the first sign change of the leading
Re lambda, then Newton on (Re D, Im D)(F, i omega) = 0, with derivatives by forward-mode jets
through the recurrence, at doubling precision.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
from mpmath import mp

import problem as P

__all__ = ["Jet", "ode_polynomials", "series_coefficients", "tail_bounds", "choose_degree",
           "Solution", "free_basis", "boundary_determinant", "collocation_eigenvalues",
           "threshold_scan", "threshold", "SeriesThreshold", "mode", "adjoint", "deflection",
           "GUARD"]

#: decimal guard digits carried inside (cancellation in sums of large Taylor terms)
GUARD = 15
#: highest derivative order whose truncation remainder the degree choice bounds
DERIVATIVES = 4


class Jet:
    """A value and its derivatives (d/dF, d/dlambda): forward mode through the recurrence."""
    __slots__ = ("v", "d")

    def __init__(self, v, d=(0, 0)):
        self.v, self.d = v, d

    @staticmethod
    def _lift(x):
        return x if isinstance(x, Jet) else Jet(x)

    def __add__(self, o):
        o = self._lift(o)
        return Jet(self.v + o.v, (self.d[0] + o.d[0], self.d[1] + o.d[1]))

    __radd__ = __add__

    def __neg__(self):
        return Jet(-self.v, (-self.d[0], -self.d[1]))

    def __sub__(self, o):
        return self + (-self._lift(o))

    def __rsub__(self, o):
        return self._lift(o) - self

    def __mul__(self, o):
        if not isinstance(o, Jet):
            return Jet(self.v * o, (self.d[0] * o, self.d[1] * o))
        return Jet(self.v * o.v, (self.d[0] * o.v + self.v * o.d[0], self.d[1] * o.v + self.v * o.d[1]))

    __rmul__ = __mul__

    def __truediv__(self, o):
        if isinstance(o, Jet):
            raise TypeError("Jet / Jet is not needed here")
        return Jet(self.v / o, (self.d[0] / o, self.d[1] / o))


def _number(q):
    return mp.mpf(q.numerator) / q.denominator if q.denominator != 1 else mp.mpf(q.numerator)


def ode_polynomials(problem, env, number=_number):
    """[[a_k0, a_k1, ...] for k = 0..m]: each ODE coefficient as a polynomial in s, its other
    parameters taken from env (numbers, jets or balls: only + and * are used).

    >>> [[str(x) for x in p] for p in ode_polynomials(P.DISTRIBUTED_MODE, {"F": 2, "lambda": 3},
    ...                                             lambda q: q)]
    [['3'], [], ['2', '-2'], [], ['1']]
    """
    out = []
    for c in problem.ode:
        poly = []
        for fac, names in c.terms:
            j = names.count("s")
            term = number(fac)
            for n in names:
                if n != "s":
                    term = term * env[n]
            while len(poly) <= j:
                poly.append(0)
            poly[j] = poly[j] + term
        out.append(poly)
    if len(out[-1]) != 1 or out[-1][0] != 1:
        raise ValueError("the leading ODE coefficient must be 1")
    return out


def _ff(x, k):
    out = 1
    for i in range(k):
        out *= x - i
    return out


def series_coefficients(polys, initial, N, source=(), number=_number):
    """Taylor coefficients c_0..c_N of the solution with f^(k)(0) = initial[k] (k < m), by the
    recurrence of the module docstring; ``source`` the ascending rational coefficients of q(s).

    >>> with mp.workdps(20):     # f'''' = f: cosh s + ... ; f = e^s from f^(k)(0) = 1
    ...     c = series_coefficients([[-1], [], [], [], [1]], [1, 1, 1, 1], 30)
    ...     mp.nstr(mp.fsum(c), 15)
    '2.71828182845905'
    """
    m = len(polys) - 1
    c = [number(Fraction(initial[k], math.factorial(k))) if isinstance(initial[k], int)
         else initial[k] / math.factorial(k) for k in range(m)]
    terms = [(k, j, a) for k, p in enumerate(polys[:-1]) for j, a in enumerate(p)
             if not (isinstance(a, int) and a == 0)]
    for n in range(0, N - m + 1):
        acc = number(source[n]) if n < len(source) and source[n] else 0
        for k, j, a in terms:
            i = n - j + k
            if n - j >= 0:
                acc = acc - a * (c[i] * _ff(i, k))
        c.append(acc / _ff(n + m, m))
    return c[:N + 1]


def _magnitude(x):
    if isinstance(x, Jet):
        return max(_magnitude(x.v), _magnitude(x.d[0]), _magnitude(x.d[1]))
    return abs(x)


def _cauchy_kappa(a0):
    """The positive root of kappa^m = sum_(k<m) |a_k0| kappa^k (unique: one sign change), at
    least 1, by bisection."""
    m = len(a0)
    g = lambda x: x ** m - sum(a * x ** k for k, a in enumerate(a0))  # noqa: E731
    lo, hi = 1.0, 2.0
    if g(lo) >= 0:
        return lo
    while g(hi) < 0:
        lo, hi = hi, 2 * hi
    for _ in range(100):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if g(mid) < 0 else (lo, mid)
    return hi


def majorant_rates(polys):
    """(kappa, [alpha_0, alpha_1, ...]) of the scaled first-order system (module docstring),
    in floating point (upper bounds up to rounding; :mod:`numerics.proof.series` redoes them in
    balls)."""
    m = len(polys) - 1
    deg = max(len(p) for p in polys[:-1]) if m else 1
    a = [[float(_magnitude(p[j])) if j < len(p) else 0.0 for p in polys[:-1]] for j in range(deg)]
    kap = _cauchy_kappa(a[0])
    alphas = [max(kap, sum(x * kap ** (k - m + 1) for k, x in enumerate(a[0])))]
    for j in range(1, deg):
        alphas.append(sum(x * kap ** (k - m + 1) for k, x in enumerate(a[j])))
    return kap, alphas


def _rho(alphas, M):
    """The root rho of sum_j alpha_j rho^(-j) = rho (M + 1) (bisection, floats)."""
    lo, hi = 0.0, max(1.0, sum(alphas))
    g = lambda r: sum(a * r ** (-j) for j, a in enumerate(alphas)) - r * (M + 1)  # noqa: E731
    for _ in range(200):
        mid = (lo + hi) / 2
        if mid == 0 or g(mid) > 0:
            lo = mid
        else:
            hi = mid
    return hi


def tail_bounds(c, polys, orders=DERIVATIVES):
    """[T_0, ..., T_orders]: bounds of the remainders of f^(j) - (sum_(n<=N) c_n s^n)^(j) on
    [0, 1] from the majorant (module docstring), as 53-bit mpf (no underflow at any precision;
    inf if the bound does not apply yet: rho (1 + 1/(N+1))^j >= 1).  ``c`` must reach
    N >= m - 1 + d."""
    m = len(polys) - 1
    N = len(c) - 1
    kap, alphas = majorant_rates(polys)
    d = len(alphas) - 1
    M = N - m + 1
    if M - d < 1:
        return [mp.inf] * (orders + 1)
    rho = _rho(alphas, M)
    with mp.workprec(53):
        K, r = mp.mpf(kap), mp.mpf(rho)
        C = max(max(abs(_magnitude(c[n + i])) * _ff(n + i, i) / K ** i for i in range(m)) / r ** n
                for n in range(M - d, M + 1))
        out = []
        for j in range(orders + 1):
            q = r * (1 + mp.mpf(1) / (N + 1)) ** j
            out.append(mp.inf if q >= 1 else C * mp.mpf(N + 1) ** j * r ** (N + 1) / (1 - q))
    return out


def _degree_guess(polys, dps):
    """A first degree: n with (e K / n)^n < 10^-dps, K the majorant's growth rate."""
    kap, alphas = majorant_rates(polys)
    K = kap + 2 * sum(alphas[1:]) ** 0.5 + 1
    target = dps * math.log(10) + 10
    n = max(10, int(3 * K))
    while n * math.log(n / (math.e * K)) < target:
        n += 5
    return n


def choose_degree(polys, initials, dps, source=None, orders=DERIVATIVES):
    """(N, [coefficient lists]): the smallest degree (from a guess, raised by a quarter) at
    which every solution's tail bounds T_0..T_orders are below 10^-dps times its size
    max(1, sum |c_n|).  ``source``: one source per initial vector (default: homogeneous)."""
    source = [()] * len(initials) if source is None else source
    N = _degree_guess(polys, dps)
    with mp.workprec(53):
        eps = mp.mpf(10) ** (-dps)
    for _ in range(40):
        sols = [series_coefficients(polys, ini, N, src) for ini, src in zip(initials, source)]
        ok = True
        for c in sols:
            with mp.workprec(53):
                size = max(1, mp.fsum(_magnitude(x) for x in c))
                bad = any(t > eps * size for t in tail_bounds(c, polys, orders))
            if bad:
                ok = False
                break
        if ok:
            return N, sols
        N = int(N * 1.25) + 8
    raise RuntimeError(f"no truncation degree up to {N} meets the tail bound at {dps} digits")


# ----------------------------------------------------------------------------------------------
# boundary systems
# ----------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Solution:
    """f = sum_n coefs[n] s^n (degree N) and what it solves (mpc at the working precision)."""
    problem: object
    coefs: tuple
    env: dict
    degree: int

    def derivative(self, k, x):
        """f^(k)(x) of the truncated series (x = 0 or 1 exactly, or any point)."""
        c = self.coefs
        if x == 0:
            return c[k] * math.factorial(k) if k < len(c) else 0
        if x == 1:
            return mp.fsum(c[n] * _ff(n, k) for n in range(k, len(c)))
        out = 0
        for n in range(len(c) - 1, k - 1, -1):
            out = out * x + c[n] * _ff(n, k)
        return out


def free_basis(problem):
    """(free orders, other rows): the initial orders not fixed by a clamp row f^(k)(0) = 0 and
    the remaining homogeneous conditions (as many as free orders)."""
    clamp = P.clamp_orders(problem)
    free = tuple(k for k in range(problem.order) if k not in clamp)
    rows = tuple(bc for bc in problem.bcs if not (bc.point == 0 and bc.orders[0] in clamp
                                                   and len(bc.terms) == 1))
    if len(rows) != len(free):
        raise ValueError(f"{problem.name}: {len(free)} free initial values but {len(rows)} "
                         "other conditions")
    return free, rows


def _unit(k, m):
    return [1 if i == k else 0 for i in range(m)]


def _derivs(c):
    """derivative(k, x) of a coefficient list at x = 0 or 1 (any numeric type, jets included)."""
    def d(k, x):
        if x == 0:
            return c[k] * math.factorial(k) if k < len(c) else 0
        total = 0
        for n in range(k, len(c)):
            total = total + c[n] * _ff(n, k)
        return total
    return d


def _det(rows):
    if len(rows) == 1:
        return rows[0][0]
    if len(rows) == 2:
        return rows[0][0] * rows[1][1] - rows[0][1] * rows[1][0]
    return sum((-1) ** j * rows[0][j] * _det([r[:j] + r[j + 1:] for r in rows[1:]])
               for j in range(len(rows)))


def boundary_determinant(problem, env, N, number=_number):
    """D = det [B_i(f_j)]: the free basis solutions f_j (degree N) put through the problem's
    non-clamp rows B_i, in env's arithmetic (jets give dD/dF, dD/dlambda)."""
    free, rows = free_basis(problem)
    polys = ode_polynomials(problem, env, number)
    m = problem.order
    sols = [series_coefficients(polys, _unit(k, m), N, (), number) for k in free]
    M = [[P.bc_value(bc, _derivs(c), env, number) for c in sols] for bc in rows]
    return _det(M)


# ----------------------------------------------------------------------------------------------
# threshold
# ----------------------------------------------------------------------------------------------
def _cheb(N):
    x = np.cos(np.pi * np.arange(N + 1) / N)
    c = np.ones(N + 1)
    c[0] = c[-1] = 2.0
    c *= (-1.0) ** np.arange(N + 1)
    X = np.tile(x, (N + 1, 1)).T
    Dm = np.outer(c, 1.0 / c) / (X - X.T + np.eye(N + 1))
    Dm -= np.diag(Dm.sum(axis=1))
    return x, Dm


def collocation_eigenvalues(problem, F, N):
    """Eigenvalues lambda of lambda h = -sum_(k>=1) a_k(s) h^(k) with the problem's two rows at
    each end, by Chebyshev collocation in double precision (starting points only); every
    coefficient a_k(s) is evaluated at the nodes from the problem's data.  Needs
    ode[0] = lambda (the eigenvalue's only term)."""
    if problem.ode[0] != P.LAMBDA:
        raise NotImplementedError("collocation needs ode[0] = lambda")
    x, D1 = _cheb(N)
    s = (x + 1) / 2        # s descends from 1 (node 0) to 0 (node N)
    D1 = 2.0 * D1
    Dk = [np.eye(N + 1)]
    for _ in range(problem.order):
        Dk.append(Dk[-1] @ D1)
    L = np.zeros((N + 1, N + 1))
    for k, c in enumerate(problem.ode):
        if k and c:
            a = np.array([float(P.value(c, {"F": F, "s": si})) for si in s])
            L -= a[:, None] * Dk[k]
    Cm = np.vstack([sum(float(P.value(c, {"F": F, "s": float(bc.point)})) * Dk[k][N if bc.point == 0 else 0]
                        for c, k in bc.terms) for bc in problem.bcs])
    bidx = np.array([0, 1, N - 1, N])
    iidx = np.arange(2, N - 1)
    elim = -np.linalg.solve(Cm[:, bidx], Cm[:, iidx])
    A = L[np.ix_(iidx, iidx)] + L[np.ix_(iidx, bidx)] @ elim
    ev = np.linalg.eigvals(A)
    return ev[np.argsort(-ev.real)]


def _leading(problem, F):
    """The leading eigenvalue resolved at two collocation sizes (to 1e-2 relative: the
    boundary elimination makes a spurious pair of huge modulus that moves with the size)."""
    N = int(48 + 4 * math.sqrt(F))
    a = collocation_eigenvalues(problem, F, N)
    b = collocation_eigenvalues(problem, F, (3 * N) // 2)
    keep = [z for z in a if np.min(np.abs(b - z)) <= 1e-2 * (abs(z) + 1)]
    if not keep:
        raise RuntimeError(f"no collocation eigenvalue resolved at F = {F}")
    return keep[0]


@functools.lru_cache(maxsize=8)
def threshold_scan(problem, step=4.0, F_max=1000.0):
    """(F, omega) in double precision: the first F on a grid of ``step`` where the leading
    collocation eigenvalue's real part changes sign, refined by false position (Illinois) to
    1e-10; omega = |Im lambda| there (a real crossing is not a Hopf point: RuntimeError)."""
    rate = lambda F: float(_leading(problem, F).real)  # noqa: E731
    lo, flo = 0.0, rate(0.0)
    if flo >= 0:
        raise RuntimeError(f"{problem.name}: already unstable at F = 0")
    F = step
    while True:
        r = rate(F)
        if r >= 0:
            hi, fhi = F, r
            break
        lo, flo = F, r
        F += step
        if F > F_max:
            raise RuntimeError(f"{problem.name}: no sign change of Re lambda for F <= {F_max}")
    side, mid = 0, hi
    for _ in range(100):
        mid = hi - fhi * (hi - lo) / (fhi - flo)
        fm = rate(mid)
        if fm < 0:
            lo, flo = mid, fm
            if side == -1:
                fhi /= 2
            side = -1
        else:
            hi, fhi = mid, fm
            if side == 1:
                flo /= 2
            side = 1
        if hi - lo < 1e-10 * hi or abs(fm) < 1e-11:
            break
    w = abs(float(_leading(problem, mid).imag))
    if w < 1e-6:
        raise RuntimeError(f"{problem.name}: the leading eigenvalue crosses zero as a real one")
    return mid, w


@dataclass(frozen=True)
class SeriesThreshold:
    """(Fc, omega) at the working precision and the degree of the series used at the last step."""
    Fc: object
    omega: object
    degree: int


def _newton_step(problem, F, w, N):
    Fj = Jet(mp.mpf(F), (mp.mpf(1), mp.mpf(0)))
    lj = Jet(mp.mpc(0, w), (mp.mpf(0), mp.mpc(0, 1)))    # d lambda / d omega = i
    D = boundary_determinant(problem, {"F": Fj, "lambda": lj}, N)
    J = mp.matrix([[mp.re(D.d[0]), mp.re(D.d[1])], [mp.im(D.d[0]), mp.im(D.d[1])]])
    step = mp.lu_solve(J, mp.matrix([-mp.re(D.v), -mp.im(D.v)]))
    return step[0], step[1], D.v


def _degree_for(problem, F, w, dps):
    polys = ode_polynomials(problem, {"F": mp.mpf(F), "lambda": mp.mpc(0, w),
                                      "lambda*": mp.mpc(0, -w)})
    free, _ = free_basis(problem)
    N, _ = choose_degree(polys, [_unit(k, problem.order) for k in free], dps,
                         [()] * len(free), orders=problem.order - 1)
    return N


@functools.lru_cache(maxsize=64)
def _threshold_cached(problem, dps):
    F0, w0 = threshold_scan(problem)
    F, w = mp.mpf(F0), mp.mpf(w0)
    digits = 6
    while True:
        work = min(2 * digits + 10, dps + GUARD)
        with mp.workdps(work + GUARD):
            F, w = mp.mpf(F), mp.mpf(w)
            N = _degree_for(problem, F, w, work + 5)
            for _ in range(3 if work >= dps + GUARD else 1):
                dF, dw, _ = _newton_step(problem, F, w, N)
                F, w = F + dF, w + dw
                rel = max(abs(dF) / F, abs(dw) / w)
        if work >= dps + GUARD:
            if rel > mp.mpf(10) ** (-dps - 3):
                raise RuntimeError(f"threshold Newton did not converge (last step {rel})")
            return F, w, N
        digits = work - 6


def threshold(problem=P.DISTRIBUTED_MODE):
    """(Fc, omega) of ``problem`` (the mode problem: lambda = i omega is an eigenvalue at
    F = Fc, the smallest such F) at the current precision, from the series determinant.

    >>> with mp.workdps(20):
    ...     t = threshold(P.MODE)                     # the tip follower force, eq. (phi def text)
    ...     mp.nstr(t.Fc, 12), mp.nstr(t.omega, 12)
    ('37.6954308403', '191.258635765')
    """
    dps = mp.dps
    F, w, N = _threshold_cached(problem, dps)
    with mp.workdps(dps):
        return SeriesThreshold(+F, +w, N)


# ----------------------------------------------------------------------------------------------
# the three solutions at the threshold
# ----------------------------------------------------------------------------------------------
def _solve(M, rhs):
    A = mp.matrix(M)
    return list(mp.lu_solve(A, mp.matrix(rhs)))


def _combine(sols, x):
    N = max(len(c) for c in sols)
    return tuple(mp.fsum(xi * c[n] for xi, c in zip(x, sols) if n < len(c)) for n in range(N))


def _eigenfunction(problem, env, dps):
    """The normalised solution of a homogeneous problem at an eigenvalue: the free basis, one
    non-clamp row dropped (the choice with the largest |det|: at the eigenvalue the dropped row
    holds too) and the normalisation row instead."""
    free, rows = free_basis(problem)
    polys = ode_polynomials(problem, env)
    m = problem.order
    N, sols = choose_degree(polys, [_unit(k, m) for k in free], dps, [()] * len(free))
    B = [[P.bc_value(bc, _derivs(c), env, _number) for c in sols] for bc in rows]
    nrow = [P.bc_value(problem.normalisation, _derivs(c), env, _number) for c in sols]
    best = None
    for drop in range(len(rows)):
        M = [r for i, r in enumerate(B) if i != drop] + [nrow]
        d = abs(_det(M))
        if best is None or d > best[0]:
            best = (d, M)
    x = _solve(best[1], [0] * (len(rows) - 1) + [problem.normalisation.value])
    return Solution(problem, _combine(sols, x), env, N), x, sols


def mode(problem=P.DISTRIBUTED_MODE, Fc=None, omega=None):
    """varphi at the threshold (normalised by the problem's row, varphi(1) = 1), a
    :class:`Solution` at the current precision (plus guard inside)."""
    dps = mp.dps
    with mp.workdps(dps + GUARD):
        if Fc is None:
            t = threshold(problem)
            Fc, omega = t.Fc, t.omega
        env = {"F": mp.mpf(Fc), "lambda": mp.mpc(0, omega), "lambda*": mp.mpc(0, -omega)}
        return _eigenfunction(problem, env, dps + GUARD)[0]


def adjoint(problem, Fc, omega):
    """The adjoint phi (lambda* = -i omega in its ODE), normalised by its row (phi(0) = 1)."""
    dps = mp.dps
    with mp.workdps(dps + GUARD):
        env = {"F": mp.mpf(Fc), "lambda": mp.mpc(0, omega), "lambda*": mp.mpc(0, -omega)}
        return _eigenfunction(problem, env, dps + GUARD)[0]


def deflection(problem, Fc):
    """ell: the particular series (zero initial values, the problem's source) plus the free
    basis combination that satisfies the non-clamp rows."""
    dps = mp.dps
    with mp.workdps(dps + GUARD):
        env = {"F": mp.mpf(Fc)}
        free, rows = free_basis(problem)
        polys = ode_polynomials(problem, env)
        m = problem.order
        inits = [[0] * m] + [_unit(k, m) for k in free]
        srcs = [problem.source] + [()] * len(free)
        N, sols = choose_degree(polys, inits, dps + GUARD, srcs)
        part, basis = sols[0], sols[1:]
        B = [[P.bc_value(bc, _derivs(c), env, _number) for c in basis] for bc in rows]
        rhs = [bc.value - P.bc_value(bc, _derivs(part), env, _number) for bc in rows]
        x = _solve(B, rhs)
        coefs = _combine([part] + basis, [1] + x)
        return Solution(problem, coefs, env, N)
