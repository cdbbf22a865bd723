"""The proof for power-series fields: validated Taylor enclosures, a Krawczyk threshold box, ball coefficients.

For a problem whose linear problems have a coefficient in s (the distributed follower load), the
chain of :mod:`numerics.proof` with the exponential forms replaced by validated series:

1. Series in balls.  The recurrence of :mod:`numerics.series` run in acb arithmetic (the ODE and
   every row read from :mod:`problem`), with F and lambda as balls, encloses the Taylor
   coefficients c_0..c_N for every parameter point of the balls; the remainder of the j-th
   derivative on [0, 1] is bounded by the majorant of :mod:`numerics.series` evaluated with arb
   upper bounds: kappa > 0 any (the float Cauchy bound, exactly), alpha_j the row norms of the
   scaled system as upper bounds over the balls, rho checked in arb to satisfy
   sum_j alpha_j rho^(-j) <= rho (M + 1), C = max b_(M-j) / rho^(M-j), then
   T_j = C (N+1)^j rho^(N+1) / (1 - rho (1 + 1/(N+1))^j).  Every boundary value f^(k)(1) is the
   truncated sum widened by T_k.
2. Threshold.  f(F, omega) = (Re D, Im D)(F, i omega), D the determinant of the non-clamp rows
   over the free basis solutions; the Jacobian over a box comes from jets (d/dF, d/domega)
   through the same recurrence, and their remainders from the majorant of the augmented system
   (f, df/dF, df/dlambda) (row norms alpha_j + max_i ||d alpha_j / d p_i||).  The Krawczyk test
   K(X) in int X proves one zero in X, and K(X) encloses it.
3. Fields.  At the ball threshold, the 2x2 ball solve of [the kept rows; normalisation] (for
   ell: the tip rows against the particular series) gives the combination; the field is a
   Taylor model (acb polynomial, remainder bounds of its derivatives = the combination of the
   basis solutions' T_j).  Every condition of the problem, the dropped one included, is then
   checked to contain 0.
4. Quadrature.  The integrand trees on Taylor models (:mod:`numerics.proof.taylor_models`):
   the evaluator of the closed route itself on a rigorous basis.

Not proven here: that (Fc, omega) is the *first* crossing (no eigenvalue with Re lambda >= 0 for
0 <= F < Fc): the tip-force proof's energy bounds use constant coefficients; for the
distributed load it rests on the double-precision collocation scan
(:func:`numerics.series.threshold_scan`) and is listed among the assumptions.
"""
from __future__ import annotations

import math
import time
from fractions import Fraction

from mpmath import mp

import problem as P

from .. import series as S
from .. import trees as T
from ..taylor import Taylor
from .digits import _matches, _normwise_digits
from .exact import BallError, _acb_exact, _arb_exact, _bits, _need_flint, acb, acb_mat, arb, flint, fmpq
from .taylor_models import BallTaylorBasis, upper

__all__ = ["ball_series", "ball_tails", "threshold_box", "ball_solutions", "enclose_series",
           "proof_record"]


def _q(fr):
    return acb(fmpq(fr.numerator, fr.denominator))


def _abs_up(x):
    """An upper bound of |x| for an acb/arb ball (0 for an exact 0 int)."""
    if isinstance(x, int):
        return arb(abs(x))
    return abs(acb(x)).upper()


def _leaves(x):
    """Every component of a coefficient: a ball, or a jet's value and derivatives (jets of jets
    for second derivatives), flattened."""
    if isinstance(x, S.Jet):
        return _leaves(x.v) + _leaves(x.d[0]) + _leaves(x.d[1])
    return [x]


def ball_series(problem, env, initial, N, source=()):
    """c_0..c_N in balls (or Jets of balls): :func:`numerics.series.series_coefficients` with
    exact rational data, the polynomials of :func:`numerics.series.ode_polynomials`."""
    polys = S.ode_polynomials(problem, env, _q)
    return polys, S.series_coefficients(polys, initial, N, source, _q)


def _row_sums(polys, kap):
    """[alpha_j]: upper bounds of the row norms of the scaled system's A_j; with jet
    coefficients, of the augmented system of the derivatives (a block row of Y_p is A Y_p + A_p Y,
    of Y_pq also A_p Y_q + A_q Y_p + A_pq Y: every block row's norm is at most the sum over all
    components)."""
    m = len(polys) - 1
    deg = max(len(p) for p in polys[:-1])
    K = arb(kap)
    out = []
    for j in range(deg):
        row = arb(0)
        for k, p in enumerate(polys[:-1]):
            if j < len(p):
                row += sum((_abs_up(x) for x in _leaves(p[j])), arb(0)) * K ** (k - m + 1)
        out.append(upper(row) if j else upper(max(row, K, key=lambda x: float(x.upper()))))
    return out


def _b(c, n, m, kap):
    """An upper bound of ||Y_n|| = max_i |c_(n+i)| ff(n+i, i) / kappa^i over all components."""
    K = arb(kap)
    best = arb(0)
    for i in range(m):
        for x in _leaves(c[n + i]):
            t = _abs_up(x) * S._ff(n + i, i) / K ** i
            if t > best:
                best = upper(t)
    return best


def ball_tails(c, polys):
    """j -> an arb upper bound of the j-th derivative's remainder on [0, 1] (every component of
    a jet series), from the majorant in balls (module docstring); BallError if it does not
    apply at this degree."""
    m = len(polys) - 1
    N = len(c) - 1
    fl = [[_leaves(x)[0] for x in p] for p in polys]
    kap_f, _ = S.majorant_rates([[complex(acb(x).mid()) if not isinstance(x, int) else x
                                  for x in p] for p in fl])
    kap = arb(_arb_exact(mp.mpf(kap_f)))
    alphas = _row_sums(polys, kap)
    d = len(alphas) - 1
    M = N - m + 1
    if M - d < 1:
        raise BallError("series too short for the majorant")
    rho = arb(_arb_exact(mp.mpf(S._rho([float(a) for a in alphas], M) * (1 + 1e-9))))
    lhs = sum((a * rho ** (-j) for j, a in enumerate(alphas)), arb(0))
    if not lhs <= rho * (M + 1):
        raise BallError("majorant ratio not verified")
    C = arb(0)
    for n in range(M - d, M + 1):
        t = _b(c, n, m, kap) / rho ** n
        if t > C:
            C = upper(t)

    def tail(j):
        q = rho * (1 + arb(1) / (N + 1)) ** j
        if not q < 1:
            raise BallError(f"majorant too weak for derivative order {j} at degree {N}")
        return upper(C * arb(N + 1) ** j * rho ** (N + 1) / (1 - q))
    return tail


def _widen(x, t):
    """Every component of x (a ball or a jet of any depth) widened by the square of half-side t."""
    if isinstance(x, S.Jet):
        return S.Jet(_widen(x.v, t), (_widen(x.d[0], t), _widen(x.d[1], t)))
    return acb(x) + acb(arb(0, t), arb(0, t))


def _boundary_values(c, tail):
    """derivative(k, x) of a ball series at x = 0 (exact) or 1 (sum widened by T_k)."""
    def d(k, x):
        if x == 0:
            return c[k] * math.factorial(k) if k < len(c) else 0
        total = 0
        for n in range(k, len(c)):
            total = total + c[n] * S._ff(n, k)
        return _widen(total, tail(k))
    return d


def _free_rows(problem, env, N, extra=()):
    """(free orders, rows, [(coefs, tail)]) of the free basis solutions (and ``extra`` initial
    data/source pairs first) in balls."""
    free, rows = S.free_basis(problem)
    m = problem.order
    sols = []
    for ini, src in list(extra) + [(S._unit(k, m), ()) for k in free]:
        if N - m + 1 <= len(src):      # the majorant's recurrence holds beyond the source
            raise BallError("series degree too low for the source")
        polys, c = ball_series(problem, env, ini, N, src)
        sols.append((c, ball_tails(c, polys)))
    return free, rows, sols


def _determinant(problem, F, w, N):
    """D(F, i w) as a Jet (d/dF, d/domega) over the balls F, w."""
    Fj = S.Jet(acb(F), (acb(1), acb(0)))
    lj = S.Jet(acb(0, w), (acb(0), acb(0, 1)))
    env = {"F": Fj, "lambda": lj}
    _, rows, sols = _free_rows(problem, env, N)
    M = [[P.bc_value(bc, _boundary_values(c, t), env, _q) for c, t in sols] for bc in rows]
    return S._det(M)


def _krawczyk(problem, x, r, N):
    X = [arb(xi, ri) for xi, ri in zip(x, r)]
    dx = [Xi - xi for Xi, xi in zip(X, x)]
    D0 = _determinant(problem, x[0], x[1], N)
    DX = _determinant(problem, X[0], X[1], N)
    fx = (D0.v.real, D0.v.imag)
    J = [[DX.d[0].real, DX.d[1].real], [DX.d[0].imag, DX.d[1].imag]]
    Jm = [[D0.d[0].real.mid(), D0.d[1].real.mid()], [D0.d[0].imag.mid(), D0.d[1].imag.mid()]]
    det = Jm[0][0] * Jm[1][1] - Jm[0][1] * Jm[1][0]
    if det.contains(0):
        raise BallError("the Jacobian of the boundary determinant is singular at the start")
    Y = [[(Jm[1][1] / det).mid(), (-Jm[0][1] / det).mid()],
         [(-Jm[1][0] / det).mid(), (Jm[0][0] / det).mid()]]
    K, norm, step = [], arb(0), []
    for i in range(2):
        st = Y[i][0] * fx[0] + Y[i][1] * fx[1]
        row = [(1 if i == j else 0) - (Y[i][0] * J[0][j] + Y[i][1] * J[1][j]) for j in range(2)]
        rs = upper(sum((abs(cij).upper() for cij in row), arb(0)))
        norm = rs if rs > norm else norm
        K.append(x[i] - st + row[0] * dx[0] + row[1] * dx[1])
        step.append(st)
    return X, K, norm, step


def threshold_box(problem, dps):
    """(Fc ball, omega ball, box, contraction, degree): the Krawczyk proof of the zero of
    (Re D, Im D)(F, i omega) near the mpmath threshold of :func:`numerics.series.threshold`."""
    _need_flint()
    with mp.workdps(dps):
        t = S.threshold(problem)
    N = t.degree + 10
    x = [_arb_exact(t.Fc), _arb_exact(t.omega)]
    _, _, _, step = _krawczyk(problem, x, [arb(0), arb(0)], N)
    tiny = [abs(xi).upper() * arb(2) ** (-flint.ctx.prec + 8) for xi in x]
    r = [upper(abs(si).upper() * 64 + ti) for si, ti in zip(step, tiny)]
    for _ in range(8):
        X, K, norm, _ = _krawczyk(problem, x, r, N)
        if norm < 1 and all(Xi.contains_interior(Ki) for Xi, Ki in zip(X, K)):
            break
        r = [ri * 4 for ri in r]
    else:
        raise BallError("Krawczyk test failed: no proven zero of the boundary determinant")
    box = tuple(X)
    for _ in range(2):
        x2 = [Ki.mid() for Ki in K]
        _, K2, _, _ = _krawczyk(problem, x2, [Ki.rad() for Ki in K], N)
        K = [Ki.intersection(K2i) for Ki, K2i in zip(K, K2)]
    return K[0], K[1], box, norm, N


def _solve(M, rhs):
    try:
        sol = acb_mat(M).solve(acb_mat([[v] for v in rhs]), algorithm="precond")
    except ZeroDivisionError:
        raise BallError("boundary system not proven regular") from None
    return [sol[i, 0] for i in range(len(rhs))]


def _field(basis, sols, x):
    """The Taylor model sum_i x_i f_i: coefficients and remainder bounds combined."""
    N = max(len(c) for c, _ in sols)
    coefs = []
    for n in range(N):
        total = acb(0)
        for xi, (c, _) in zip(x, sols):
            if n < len(c):
                total += xi * c[n]
        coefs.append(total)
    mags = [_abs_up(xi) for xi in x]
    tails = [t for _, t in sols]
    cache = {}

    def tail(j):
        if j not in cache:
            cache[j] = upper(sum((mi * t(j) for mi, t in zip(mags, tails)), arb(0)))
        return cache[j]
    return Taylor.from_function(basis, coefs, tails=tail)


def _eigen_field(basis, problem, env, N):
    free, rows, sols = _free_rows(problem, env, N)
    B = [[P.bc_value(bc, _boundary_values(c, t), env, _q) for c, t in sols] for bc in rows]
    nrow = [P.bc_value(problem.normalisation, _boundary_values(c, t), env, _q) for c, t in sols]
    best = None
    for drop in range(len(rows)):
        M = [r for i, r in enumerate(B) if i != drop] + [nrow]
        d = float(abs(acb(S._det(M)).mid()).mid())
        if best is None or d > best[0]:
            best = (d, M)
    x = _solve(best[1], [acb(0)] * (len(rows) - 1) + [acb(problem.normalisation.value)])
    return _field(basis, sols, x)


def ball_solutions(linear, need, Fc, omega, N):
    """(basis, {field: Taylor model}) at the ball threshold (current flint precision)."""
    basis = BallTaylorBasis()
    env = {"F": acb(Fc), "lambda": acb(0, omega), "lambda*": acb(0, -omega)}
    out = {}
    if need & {"varphi", "adjoint"}:
        out["varphi"] = _eigen_field(basis, linear["varphi"], env, N)
    if "adjoint" in need:
        out["adjoint"] = _eigen_field(basis, linear["adjoint"], env, N)
    if "ell" in need:
        lp = linear["ell"]
        m = lp.order
        _, rows, sols = _free_rows(lp, {"F": acb(Fc)}, N, [([0] * m, lp.source)])
        part, free = sols[0], sols[1:]
        envF = {"F": acb(Fc)}
        B = [[P.bc_value(bc, _boundary_values(c, t), envF, _q) for c, t in free] for bc in rows]
        rhs = [acb(bc.value) - P.bc_value(bc, _boundary_values(*part), envF, _q) for bc in rows]
        x = _solve(B, rhs)
        out["ell"] = _field(basis, [part] + free, [acb(1)] + x)
    return basis, out


def _bvp_claims(linear, fields, Fc, omega):
    """Every condition of each problem (the dropped one and the normalisation too) on the
    enclosed field: the ball must contain the condition's value."""
    env = {"F": acb(Fc), "lambda": acb(0, omega), "lambda*": acb(0, -omega)}
    claims = []
    for name, f in fields.items():
        lp = linear[name]
        d = {k: f.diff(k) if k else f for k in range(lp.order)}
        bad = []
        for bc in lp.conditions:
            v = P.bc_value(bc, lambda k, x: d[k](acb(x)), env, _q) - bc.value
            if not (v.is_finite() and v.contains(0)):
                bad.append(str(bc))
        claims.append({"claim": f"{name} satisfies every condition of eq. ({lp.label}) in problem/",
                       "proven": not bad,
                       "how": "ball values of the Taylor model (remainders from the majorant) at "
                              "the ends contain each condition's value" if not bad
                              else "FAILED: " + "; ".join(bad)})
    return claims


def enclose_series(doc, names, dps, drag=Fraction(1, 2), linear=None):
    """{name: ball} for Fc, omega and ``names`` at ``dps`` decimal digits (plus the cancellation
    guard of the Taylor route), and the record of how (box, contraction, degree, claims)."""
    from ..coefficients import _base, needed_fields
    from ..series_values import cancellation_digits, linear_set, solutions
    _need_flint()
    linear = linear_set(doc) if linear is None else linear
    need = _base(needed_fields(doc, names))
    with mp.workdps(20):
        _, _, rough = solutions(linear, need | {"varphi"}, 20)
    work = dps + S.GUARD + cancellation_digits(rough, [doc["coefficients"][n] for n in names])
    t0 = time.perf_counter()
    with flint.ctx.workprec(_bits(work)):
        Fc, omega, box, contraction, N = threshold_box(linear["varphi"], work)
        t1 = time.perf_counter()
        balls = {"Fc": Fc, "omega": omega}
        basis, fields = ball_solutions(linear, need, Fc, omega, N)
        claims = [{"claim": "(Fc, omega) is the unique zero of (Re D, Im D)(F, i omega) in the "
                            "Krawczyk box (D the boundary determinant of the series solutions)",
                   "proven": True,
                   "how": f"Krawczyk test K(X) in int X with validated series (degree {N}, "
                          f"majorant remainders), contraction ||I - Y J(X)|| <= "
                          f"{contraction.str(2, radius=False)}"}]
        claims += _bvp_claims(linear, fields, Fc, omega)
        from .enclosure import BallEvaluator
        ev = BallEvaluator({"Fc": Fc, "omega": omega, "c": acb(fmpq(drag.numerator, drag.denominator))},
                           fields, basis) if names else None
        for n in names:
            v = ev.value(doc["coefficients"][n])
            if not v.is_finite():
                raise BallError(f"{n}: the ball enclosure is not finite")
            balls[n] = v
        claims.append({"claim": "every reported coefficient is the exact quadrature of its tree over "
                                "the enclosed fields", "proven": True,
                       "how": "Taylor models in acb balls: exact polynomial products and integrals, "
                              "sup-norm remainders carried through every operation"})
    info = {"degree": N, "working_digits": work, "box": [str(b) for b in box],
            "seconds": {"threshold": t1 - t0, "total": time.perf_counter() - t0}}
    return balls, claims, info


def proof_record(result, doc, drag="1/2", linear=None, max_attempts=3):
    """The ``--prove`` record for a series problem (the layout of
    :func:`numerics.proof.record.proof_record`): every reported digit checked against its ball,
    the claims, and the assumptions (the first crossing rests on the collocation scan)."""
    from ..coefficients import parse_drag
    _need_flint()
    c = drag if isinstance(drag, Fraction) else parse_drag(drag)
    names = [n for n in result.values if n not in ("Fc", "omega")]
    want = max(v["digits"] for v in result.values.values())
    g = max(10, want // 50)
    try:
        for _ in range(max_attempts):
            balls, claims, info = enclose_series(doc, names, want + g, c, linear)
            out = {}
            for name, v in result.values.items():
                n, b = v["digits"], balls[name]
                b = b if name not in ("Fc", "omega") else arb(b)
                p = _normwise_digits(b, info["working_digits"])
                out[name] = {"claimed": n, "proven": p, "ok": n == 0 or (p >= n and _matches(b, v, n))}
            if all(o["ok"] for o in out.values()):
                break
            g *= 2
    except BallError as exc:
        return {"ok": False, "error": str(exc), "values": {}, "claims": [], "assumptions": [],
                "python_flint": getattr(flint, "__version__", "?")}
    assumptions = [
        {"claim": "(Fc, omega) is the first crossing: no eigenvalue with Re lambda >= 0 for "
                  "0 <= F < Fc", "proven": False,
         "how": "double-precision Chebyshev collocation scan of the problem's operator "
                "(numerics.series.threshold_scan); not proven for variable coefficients"},
        {"claim": "the integrand trees are the coefficients of the amplitude equation",
         "proven": False, "how": "produced by the SymPy derivation; outside this proof"}]
    return {"ok": all(o["ok"] for o in out.values()) and all(x["proven"] for x in claims),
            "values": out, "claims": claims, "assumptions": assumptions,
            "working_digits": info["working_digits"], "series_degree": info["degree"],
            "method": "arb/acb balls: validated Taylor series (recurrence in balls, majorant "
                      "remainder bounds), Krawczyk test on the boundary determinant, ball solves "
                      "of the boundary rows from problem/, Taylor-model quadrature of the trees",
            "python_flint": getattr(flint, "__version__", "?")}
