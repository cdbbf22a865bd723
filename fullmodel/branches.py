"""Branches of the full model's states in G at fixed dF: pseudo-arclength continuation, stability, special points.

Periodic branches (``orbits``; kinds elliptical, longitudinal, transverse of ``periodic``) are
followed in (U, Omega, G) by Keller's pseudo-arclength method: a predictor along the unit tangent
t (the null vector of the orbit equations' Jacobian [K, dR/dOmega, dR/dG] bordered by the phase
row), a Newton corrector on the orbit equations, the phase condition and t . W (Y - Y_pred) = 0,
W weighting the U part by 1 / n_t (a state, not n_t copies of it, against G).  Both linear solves
use the structured factorisation ``orbits.OrbitLU`` with two border columns and rows.  Step
length: grown after fast corrections, halved after failures.

At every point the Floquet exponents (``orbits.floquet``, in the whole space) give stability.
Special points, each located on the step where its test function changes sign:

* fold: t_G (the tangent's G component) changes sign; G_fold by quadratic interpolation;
* stability change: the leading non-trivial exponent's real part changes sign; located by the
  secant method on G with orbits solved at fixed G, and named by its exponent: real (multiplier
  +1) a branch point of cycles (here the symmetric pitchfork where elliptical whirling meets
  transverse beating, the paper's Delta F^W), Im = Omega/2 a period doubling, else a torus
  (Neimark-Sacker) bifurcation;
* end: a beating branch shrinks onto the steady state (amplitude below END_FRACTION of its
  largest: the Hopf point of the steady branch), elliptical whirling flattens onto transverse
  beating (semi-minor / semi-major below FLAT).

The steady-deflection branch (``steady``) carries the eigenvalues of both symmetry blocks; its Hopf
points G_par (in-plane block) and G_perp (out-of-plane) are located by the secant method on
Re lambda_block(G) = 0 at the fixed force.  The switch values of the full model at dF are G_W
(the transverse branch's branch point), G_par and G_perp.
"""
from __future__ import annotations

import math

import numpy as np

from . import model, orbits, periodic
from .stability import block_components, eigenvalues, pencil, threshold_G0
from .steady import ConvergenceError, steady_state

__all__ = ["orbit_branch", "steady_branch", "hopf_G", "crossing_G", "compute_branch", "BRANCHES",
           "switch_values"]

BRANCHES = ("steady", "elliptical", "longitudinal", "transverse")
#: the modules a branch's computation runs (its records are keyed on their sources only, so that
#: work elsewhere in the package, e.g. on the time stepper, leaves computed branches valid)
MODULES = ("beating", "branches", "collocation", "model", "normalform", "orbits", "periodic",
           "readout", "series", "setup", "stability", "steady", "whirling")
END_FRACTION = 0.03
FLAT = 0.03


# ------------------------------------------------------------------------------ steady branch

def _rate(N, force, G, c, block):
    u = steady_state(N, force, G, c)
    J, B = pencil(u, force, G, c, block)
    lam = eigenvalues(J, B, k=4, ncomp=block_components(block))
    return complex(lam[0]), u


def hopf_G(N, force, c, block, G_lo, G_hi, tol=1e-12, maxiter=60):
    """G in (G_lo, G_hi) where the block's leading eigenvalue crosses Re lambda = 0 (regula falsi,
    Illinois variant, on a bracket where the real part changes sign)."""
    f_lo, f_hi = _rate(N, force, G_lo, c, block)[0].real, _rate(N, force, G_hi, c, block)[0].real
    if f_lo * f_hi > 0:
        raise ValueError(f"no sign change of Re lambda ({block}) between G = {G_lo:g} and {G_hi:g}")
    return _regula_falsi(lambda g: _rate(N, force, g, c, block)[0].real, G_lo, G_hi, f_lo, f_hi,
                         tol, maxiter)


def _regula_falsi(f, a, b, fa, fb, tol, maxiter):
    side = 0
    for _ in range(maxiter):
        x = (a * fb - b * fa) / (fb - fa)
        fx = f(x)
        if fx == 0 or abs(b - a) <= tol * max(1.0, abs(x)):
            return x
        if fx * fb < 0:
            a, fa = b, fb
            b, fb = x, fx
            if side == -1:
                fa /= 2
            side = -1
        else:
            b, fb = x, fx
            if side == 1:
                fa /= 2
            side = 1
        if abs(b - a) <= tol * max(1.0, abs(x)):
            return x
    return x


def steady_branch(dF, G_max, N=24, c=0.5, n=33, N_check=None):
    """The steady deflection at force Fc + dF over G in [0, G_max]: tip x, both blocks' leading
    eigenvalue, stability, and its Hopf points (each located at N and N_check, their difference
    the error)."""
    N_check = N + 4 if N_check is None else N_check
    Fc = threshold_G0(N, c)[0]
    force = Fc + dF
    Gs = np.linspace(0.0, G_max, n)
    points = []
    for g in Gs:
        row = {"G": float(g)}
        for b in ("in", "out"):
            lam, u = _rate(N, force, g, c, b)
            row[f"lambda_{b}"] = lam
        row["tip_x"] = float(model.tip_position(u)[0])
        row["stability"] = ("stable" if max(row["lambda_in"].real, row["lambda_out"].real) < 0
                            else "unstable")
        row["stability_in_plane"] = "stable" if row["lambda_in"].real < 0 else "unstable"
        points.append(row)
    hopf = {}
    Fc_c = threshold_G0(N_check, c)[0]
    for b, name in (("in", "G_par"), ("out", "G_perp")):
        re = [p[f"lambda_{b}"].real for p in points]
        i = next((k for k in range(1, len(re)) if re[k - 1] > 0 >= re[k]), None)
        if i is None:
            hopf[name] = None
            continue
        g = hopf_G(N, force, c, b, Gs[i - 1], Gs[i])
        gc = hopf_G(N_check, Fc_c + dF, c, b, Gs[i - 1], Gs[i])
        lam, _ = _rate(N, force, g, c, b)
        hopf[name] = {"G": g, "error": max(abs(g - gc), 1e-14 * g), "omega": lam.imag,
                      "block": b}
    return {"branch": "steady", "dF": dF, "force": force, "Fc": Fc, "N": N, "N_check": N_check,
            "points": points, "hopf": hopf}


# ------------------------------------------------------------------------------ orbit branches

def _unknowns(o, ix):
    return np.concatenate([o.U[:, ix].reshape(-1), [o.Omega, o.G]])


def _orbit_from(Y, template, ix):
    n_t, m = template.n_t, len(ix)
    U = template.U.copy()
    U[:, ix] = Y[:n_t * m].reshape(n_t, m)
    return U, float(Y[n_t * m]), float(Y[n_t * m + 1])


def _weights(n_t, m):
    w = np.full(n_t * m + 2, 1.0 / n_t)
    w[-2] = 0.0          # Omega follows from U: not a direction of its own
    w[-1] = 1.0
    return w


def _linear_parts(U, Om, force, G, c, ix, U_ref=None):
    """R, OrbitLU, border columns (dR/dOmega, dR/dG) and the phase row at (U, Omega, G).

    The phase row is D U_ref (default U itself): with U_ref the previous point of the branch,
    consecutive points keep one phase, so that orbits between them may be interpolated."""
    R, _, col, _, (Jus, Jts) = orbits.orbit_matrices(U, Om, force, G, c, ix, dense=True)
    gcol = np.concatenate([model.residual_dG(u, c)[ix] for u in U])
    n_t = U.shape[0]
    ref = (orbits.fourier_diff_matrix(n_t) @ (U if U_ref is None else U_ref))[:, ix].reshape(-1)
    ref = ref / max(np.linalg.norm(ref), 1e-300)
    return R, orbits.OrbitLU(Jus, Jts, Om), np.stack([col, gcol], axis=1), ref


def _tangent(o, ix, t_prev, w):
    """Unit tangent (W-norm) of the branch at orbit o, oriented along t_prev."""
    R, lu, Bc, ref = _linear_parts(o.U, o.Omega, o.force, o.G, o.c, ix)
    n = len(R)
    C = np.zeros((2, n + 2))
    C[0, :n] = ref
    C[1] = w * t_prev
    rhs_top = np.zeros(n)
    x, y = orbits.bordered_solve(lu, Bc, C[:, :n], C[:, n:], rhs_top, np.array([0.0, 1.0]))
    t = np.concatenate([x, y])
    t /= math.sqrt(float(t @ (w * t)))
    return t if t @ (w * t_prev) >= 0 else -t


def _corrector(Y0, t, template, ix, w, tol=1e-11, maxiter=8):
    """Newton on (orbit equations, phase, t . W (Y - Y0) = 0) from the prediction Y0."""
    Y = Y0.copy()
    n_t = template.n_t
    for it in range(1, maxiter + 1):
        U, Om, G = _orbit_from(Y, template, ix)
        R, lu, Bc, ref = _linear_parts(U, Om, template.force, G, template.c, ix, template.U)
        n = len(R)
        C = np.zeros((2, n + 2))
        C[0, :n] = ref
        C[1] = w * t
        # phase: sum_j (D U_ref)_j . (U_j - U_ref_j) = 0 (U_ref the previous point)
        phase = -float(ref @ (Y[:n] - _unknowns(template, ix)[:n]))
        x, y = orbits.bordered_solve(lu, Bc, C[:, :n], C[:, n:], -R,
                                      np.array([phase, -float((w * t) @ (Y - Y0))]))
        dY = np.concatenate([x, y])
        if not np.all(np.isfinite(dY)):
            break
        Y = Y + dY
        if np.abs(dY).max() <= tol * (1 + np.abs(Y).max()):
            U, Om, G = _orbit_from(Y, template, ix)
            return orbits.Orbit(template.N, n_t, template.force, G, template.c, template.block,
                                U, Om, iterations=it), it
    raise ConvergenceError("corrector did not converge")


def _point(o, k=10):
    """A branch point's record: observables, Floquet (whole space, and in-plane for planar kinds)."""
    ob = orbits.tip_observables(o)
    fl = orbits.floquet(periodic.in_space(o) if o.block == "in" else o, k=k)
    row = {"G": o.G, "Omega": o.Omega, "semi_major": ob["semi_major"],
           "semi_minor": ob["semi_minor"], "eccentricity": ob["eccentricity"],
           "angle_deg": ob["angle_deg"], "max_abs_x": ob["max_abs_x"],
           "max_abs_y": ob["max_abs_y"], "radius_mean": ob["radius_mean"],
           "leading": complex(fl.leading),
           "exponents": [complex(m) for m in fl.exponents], "trivial": fl.names}
    row["stability"] = "stable" if fl.leading.real < 0 else "unstable"
    if o.block == "in":
        fi = orbits.floquet(o, k=k)
        row["leading_in_plane"] = complex(fi.leading)
        row["stability_in_plane"] = "stable" if fi.leading.real < 0 else "unstable"
    return row


def crossing_G(kind, o_lo, o_hi, stages=2, n=7, shrink=1e-2):
    """G where the leading non-trivial Floquet exponent's real part crosses 0 between two orbits of
    a branch (no fold between).  Returns (G, orbit nearest it, exponent there).

    At a real crossing (a branch point) the orbit Jacobian is singular: Newton stalls there at
    a rounding level that grows as the exponent vanishes.  So the exponent is never evaluated at
    the crossing: on each stage it is sampled at n Chebyshev points of the bracket (orbits solved
    at fixed G from the phase-aligned neighbours), its polynomial interpolant's root found, and
    the next stage samples n points at +-(0.25..1) shrink * width around that root.  The
    interpolation error then falls like (shrink * width)^n.
    """
    def solve(g):
        s = (g - o_lo.G) / (o_hi.G - o_lo.G)
        U = (1 - s) * o_lo.U + s * o_hi.U
        Om = (1 - s) * o_lo.Omega + s * o_hi.Omega
        o = orbits.solve_orbit(o_lo.N, o_lo.n_t, o_lo.force, g, o_lo.c, U, Om, block=o_lo.block)
        fl = orbits.floquet(periodic.in_space(o) if o.block == "in" else o)
        return o, fl.leading

    a, b = sorted((o_lo.G, o_hi.G))
    xs = 0.5 * (a + b) + 0.5 * (b - a) * np.cos(np.pi * (np.arange(n) + 0.5) / n)
    best = None
    for stage in range(stages):
        G_pts, f_pts = [], []
        for g in np.sort(xs):
            try:
                o, mu = solve(float(g))
            except ConvergenceError:
                continue              # too near the crossing: its point is simply left out
            G_pts.append(float(g))
            f_pts.append(mu.real)
            if best is None or abs(mu.real) < abs(best[2].real):
                best = (float(g), o, mu)
        if len(G_pts) < 3:
            raise ConvergenceError(f"{kind}: too few orbits near the crossing to locate it")
        G_pts, f_pts = np.array(G_pts), np.array(f_pts)
        centre = 0.5 * (G_pts[0] + G_pts[-1])
        width = G_pts[-1] - G_pts[0]
        poly = np.polynomial.Polynomial.fit(G_pts, f_pts, len(G_pts) - 1)
        roots = [r.real for r in poly.roots() if abs(r.imag) < 1e-12 and
                 G_pts[0] - 0.1 * width <= r.real <= G_pts[-1] + 0.1 * width]
        if not roots:
            raise ConvergenceError(f"{kind}: the exponent's interpolant has no root in the bracket")
        root = min(roots, key=lambda r: abs(r - centre))
        d = shrink * (b - a)
        xs = root + d * np.concatenate([-np.linspace(0.25, 1, (n + 1) // 2),
                                        np.linspace(0.25, 1, n // 2)])
        a, b = root - d, root + d
    return float(root), best[1], best[2]


def _name_crossing(mu, Omega):
    if abs(mu.imag) < 1e-6 * Omega:
        return "branch point (real multiplier through +1)"
    if abs(abs(mu.imag) - Omega / 2) < 1e-6 * Omega:
        return "period doubling (multiplier through -1)"
    return "torus (complex multipliers through the unit circle)"


def orbit_branch(kind, dF, G_max, N=24, n_t=16, c=0.5, ds=None, ds_max=None, max_points=120,
                 locate=True, progress=None):
    """The branch of ``kind`` (elliptical, longitudinal, transverse) from G = 0 (transverse: from
    a small G) to G_max or its end (module docstring).  Returns a JSON-ready dict with the points,
    the special points and why it stopped; ``orbits_at`` the orbits of the located points."""
    if kind not in ("elliptical", "longitudinal", "transverse"):
        raise ValueError(f"no branch of kind {kind!r}")
    ds = G_max / 40 if ds is None else ds
    ds_max = G_max / 12 if ds_max is None else ds_max
    if kind == "transverse":
        o = periodic.orbit_at(kind, dF, min(ds, G_max / 40), N, n_t, c)
    else:
        o = periodic.seed(kind, dF, N, n_t, c)
    ix = orbits.unknown_indices(N, o.block)
    w = _weights(n_t, len(ix))
    t = np.zeros(len(w))
    t[-1] = 1.0
    t = _tangent(o, ix, t, w)
    pts, orbs, special = [_point(o)], [o], []
    a_max = pts[0]["semi_major"]
    why = f"reached G_max = {G_max:g}"
    while len(pts) < max_points:
        Y0 = _unknowns(o, ix) + ds * t
        try:
            o1, its = _corrector(Y0, t, o, ix, w)
        except (ConvergenceError, np.linalg.LinAlgError):
            ds /= 2
            if ds < 1e-6 * G_max:
                why = f"corrector failed at G = {o.G:.6g} (step below {1e-6 * G_max:.1g})"
                break
            continue
        t1 = _tangent(o1, ix, t, w)
        row = _point(o1)
        shrinking = row["semi_major"] < 0.1 * a_max
        if t1[-1] * t[-1] < 0 and shrinking:
            # the branch turns where its amplitude vanishes: the Hopf point, not a fold (past it
            # the same orbits return, half a period shifted)
            pts.append(row)
            orbs.append(o1)
            why = ("ends on the steady state: the amplitude vanishes where the branch turns in "
                   f"G (the Hopf point of the steady branch, near G = {o1.G:.6g})")
            break
        if t1[-1] * t[-1] < 0:
            g3 = [orbs[-1].G, o1.G]
            special.append({"kind": "fold", "G": float(max(g3) if t[-1] > 0 else min(g3)),
                            "between": g3})
        prev_row = pts[-1]
        if locate and (prev_row["leading"].real < 0) != (row["leading"].real < 0) and \
                t1[-1] * t[-1] > 0:
            try:
                gx, ox, mux = crossing_G(kind, orbs[-1], o1)
                special.append({"kind": _name_crossing(mux, ox.Omega), "G": gx,
                                "exponent": complex(mux),
                                "stability_below": prev_row["stability"]})
            except ConvergenceError as exc:
                special.append({"kind": "stability change (not located)",
                                "between": [orbs[-1].G, o1.G], "error": str(exc)})
        pts.append(row)
        orbs.append(o1)
        o, t = o1, t1
        a_max = max(a_max, row["semi_major"])
        if progress is not None:
            progress(kind, o.G, G_max)
        if o.G >= G_max:
            break
        if o.G < 0:
            why = "returned to G = 0"
            break
        if kind in ("longitudinal", "transverse") and row["semi_major"] < END_FRACTION * a_max:
            why = ("ends on the steady state (amplitude below "
                   f"{END_FRACTION:g} of its largest): the Hopf point of the steady branch")
            break
        if kind == "elliptical" and row["semi_minor"] < FLAT * row["semi_major"]:
            why = (f"flattens onto transverse beating (semi-minor below {FLAT:g} of the "
                   "semi-major): the branch point G_W")
            break
        if its <= 3:
            ds = min(ds * 1.4, ds_max)
        elif its >= 6:
            ds /= 2
    return {"branch": kind, "dF": dF, "force": o.force, "N": N, "n_t": n_t, "c": c,
            "omega": threshold_G0(N, c)[1], "points": pts, "special": special, "stopped": why}


# ------------------------------------------------------------------------ tasks and switches

def compute_branch(params: dict, out_dir=None) -> dict:
    """One branch as a sweep task (``sweep.sweep(..., compute=compute_branch)``): params
    {"branch", "dF", "G" (= G_max), "N", "n_t", "c"}; the JSON-ready branch dict, with the
    located switch values re-located at the check resolution N + 4 (their error)."""
    kind, dF, G_max = params["branch"], float(params["dF"]), float(params["G"])
    N, n_t, c = int(params["N"]), int(params["n_t"]), float(params["c"])
    if kind == "steady":
        return steady_branch(dF, G_max, N, c)
    br = orbit_branch(kind, dF, G_max, N, n_t, c)
    if kind == "transverse":
        _check_crossings(br, dF, N, n_t, c)
    return br


def _check_crossings(br, dF, N, n_t, c):
    """Each located branch point of ``br`` again at (N + 4, n_t + 8): its error estimate."""
    N2, n_t2 = N + 4, n_t + 8
    for sp in br["special"]:
        if not sp["kind"].startswith("branch point"):
            continue
        g = sp["G"]
        try:
            o_lo = periodic.orbit_at("transverse", dF, g * (1 - 1e-3), N2, n_t2, c)
            o_hi = periodic.orbit_at("transverse", dF, g * (1 + 1e-3), N2, n_t2, c, start=o_lo)
            g2, _, _ = crossing_G("transverse", o_lo, o_hi)
        except (ConvergenceError, ValueError) as exc:
            sp["check_failed"] = str(exc)
            continue
        sp["G_check"] = g2
        sp["error"] = max(abs(g2 - g), 1e-14 * g)


def switch_values(branches: dict) -> dict:
    """G_W, G_par, G_perp with their errors from computed branches {name: branch dict}."""
    out = {"G_W": None, "G_par": None, "G_perp": None}
    st = branches.get("steady")
    if st is not None:
        out["G_par"], out["G_perp"] = st["hopf"].get("G_par"), st["hopf"].get("G_perp")
    tr = branches.get("transverse")
    if tr is not None:
        bp = [s for s in tr["special"] if s["kind"].startswith("branch point")]
        if bp:
            out["G_W"] = {"G": bp[0]["G"], "error": bp[0].get("error"),
                          "on": "transverse beating: the leading real Floquet exponent crosses 0 "
                                "(elliptical whirling branches off)"}
    return out
