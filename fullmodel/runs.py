"""Runs of the full model in time: from a state near the predicted one to a verdict.

A run at (dF, G) integrates the collocated DAE of ``model`` (follower force Fc + dF, shear G,
drag anisotropy c = 1/2) with Radau IIA (``timestep``), records the horizontal tip displacement
(and the drift of |t| from 1), and reads the state off the tip orbit (``readout``).

Start.  The amplitude equation's state is the tip amplitude A of the linear mode, eq. (near onset
with shear): r - s e_z = G l_c e_x + A e^{i omega t} varphi + c.c.  The run starts from the full
model's own steady state at (Fc + dF, G) plus 2 Re(A_x v_x + A_y v_y), where v_x is the full
model's neutral eigenvector at (Fc, G = 0) in the xz plane normalised to r_x(1) = 1 (its r part is
varphi e_x) and v_y the same rotated by 90 degrees about e_z; A is the amplitude equation's
predicted state plus a small generic perturbation (so that an unstable predicted state is not
kept by symmetry), and the start is projected onto the algebraic constraints.  This makes a run
settle on the slow time 1/dF instead of first growing from noise.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, asdict

import numpy as np
import scipy.linalg as sla

from . import model
from . import prediction as pred
from . import readout
from .timestep import Radau5, integrate

DRAG_C = 0.5     # resistive-force anisotropy of eq. (sbt dim): I - (1/2) t t


# --------------------------------------------------------------------------- building blocks

def steady_state(N: int, force: float, G: float, c: float = DRAG_C, tol: float = 1e-13,
                 max_iter: int = 30) -> np.ndarray:
    """The full model's steady sheared state R(u, 0) = 0: Newton from the straight state.

    eq. (base state) is exact at G = 0; the shear is switched on in steps of at most 2 (each a
    Newton solve from the previous state), which keeps Newton in its basin.
    """
    u = model.straight_state(N, force)
    if G == 0:
        return u
    zero = np.zeros_like(u)
    for g in np.linspace(0.0, G, 1 + max(1, int(math.ceil(abs(G) / 2.0))))[1:]:
        for _ in range(max_iter):
            du = np.linalg.solve(model.jacobian_u(u, zero, force, g, c),
                                 -model.residual(u, zero, force, g, c))
            u = u + du
            if np.max(np.abs(du)) < tol * max(1.0, np.max(np.abs(u))):
                break
        else:
            raise RuntimeError(f"steady state: Newton did not converge at G = {g}")
    return u


def quarter_turn(v: np.ndarray) -> np.ndarray:
    """Rotate every vector field of a state by +90 degrees about e_z: (x, y, z) -> (-y, x, z).

    The straight state is invariant under it (O(2) symmetry), so it maps the x-mode to the
    y-mode; M is a pseudovector, but a proper rotation acts on it as on a vector.
    """
    f = model.unpack(v).copy()
    out = f.copy()
    for k in (0, 3, 6, 9):
        out[k], out[k + 1] = -f[k + 1], f[k]
    return out.reshape(-1)


def linear_modes(N: int, Fc: float, omega: float, c: float = DRAG_C):
    """(lambda, v_x, v_y): the neutral modes of the straight state at Fc, tip displacement e_x, e_y.

    Perturbations e^{lambda t} v of R(u, u_t) = 0 solve (dR/du) v + lambda (dR/du_t) v = 0 with
    model's exact Jacobians: a generalised eigenproblem with a singular mass matrix (infinite
    eigenvalues discarded), solved in the in-plane block (the y -> -y symmetry splits it off);
    the eigenvalue nearest i omega is taken, v_x scaled to r(1) = e_x (its r part is varphi(s) e_x
    of eq. (phi def text), varphi(1) = 1) and v_y = its quarter turn.
    """
    u0 = model.straight_state(N, Fc)
    J, E = model.jacobians(u0, np.zeros_like(u0), Fc, 0.0, c)
    idx = model.block_indices(N, "in")
    lam, V = sla.eig(J[np.ix_(idx, idx)], -E[np.ix_(idx, idx)])
    ok = np.isfinite(lam)
    lam, V = lam[ok], V[:, ok]
    k = int(np.argmin(abs(lam - 1j * omega)))
    v = np.zeros(model.state_size(N), complex)
    v[idx] = V[:, k]
    v = v / model.tip_position(v)[0]
    return complex(lam[k]), v, quarter_turn(v)


def exact_whirling(N: int, dF: float, co: pred.Coefficients, c: float = DRAG_C,
                   tol: float = 1e-13, max_iter: int = 30):
    """Circular whirling of the discretised full model at force Fc + dF, G = 0, without time.

    A rigidly rotating shape is a steady state in the rotating frame (``whirling.whirling_state``
    solves it for a given tip radius rho and returns the force); the radius at the requested
    force is found by the secant method in rho^2 (force - Fc is nearly linear in rho^2, eq.
    (whirling free)).  Returns (rho, nu) with nu = |Omega| - omega: the reference against which
    the time-stepping error is measured (it has no time-discretisation error).
    """
    from . import whirling          # the rotating-frame solver (only this reference needs it)
    lam, vx, vy = linear_modes(N, co.Fc, co.omega, c)
    modes = (model.straight_state(N, co.Fc), None, None, lam, vx, vy, None)
    target = co.Fc + dF

    def force_at(rho2):
        _, Om, F = whirling.whirling_state(N, math.sqrt(rho2), c, co.Fc, co.omega, modes)
        return F - target, Om
    x0 = 2.0 * pred.circular_whirling(co, dF)[0] ** 2     # rho^2 = 2 |A|^2
    x1 = 1.02 * x0
    f0, _ = force_at(x0)
    f1, Om = force_at(x1)
    for _ in range(max_iter):
        if f1 == f0:
            break
        x2 = x1 - f1 * (x1 - x0) / (f1 - f0)
        x0, f0 = x1, f1
        x1 = x2
        f1, Om = force_at(x1)
        if abs(x1 - x0) < tol * abs(x1):
            break
    return math.sqrt(x1), abs(Om) - co.omega


def project_consistent(u: np.ndarray, force: float, G: float, c: float = DRAG_C,
                       tol: float = 1e-13, max_iter: int = 20) -> np.ndarray:
    """Put a state on the algebraic part of the DAE: every row without u_t holds.

    The rows without u_t are the r, t, M equations, their wall/tip conditions and the tip
    condition on Fint; the interior Fint values parametrise the constraint set (given Fint,
    M_s = Fint x t, t_s = M x t, r_s = t with their boundary conditions fix M, t, r), so they are
    held at their given values while Newton solves the rest.
    """
    n = model.unpack(u).shape[1]
    free_F = np.concatenate([np.arange(k * n, k * n + n - 1) for k in (6, 7, 8)])
    zero = np.zeros_like(u)
    target = u[free_F].copy()
    for _ in range(max_iter):
        R = model.residual(u, zero, force, G, c)
        J = model.jacobian_u(u, zero, force, G, c)
        R[free_F] = u[free_F] - target
        J[free_F] = 0
        J[free_F, free_F] = 1
        du = np.linalg.solve(J, -R)
        u = u + du
        if np.max(np.abs(du)) < tol * max(1.0, np.max(np.abs(u))):
            return u
    raise RuntimeError("start: projection on the algebraic constraints did not converge "
                       "(starting amplitude too large for the linear mode?)")


def planar_restriction(N: int):
    """State indices of the xz plane (the planar problem: the full one, y parts frozen at 0)."""
    return model.block_indices(N, "in")


def perturbation(A: np.ndarray, modes) -> np.ndarray:
    """2 Re(A_x v_x + A_y v_y): the linear mode with complex tip amplitude A (eq. (linear
    homogeneous threshold) at t = 0)."""
    return 2 * (A[0] * modes[0] + A[1] * modes[1]).real


def t_unit_drift(u: np.ndarray) -> float:
    """max_s | |t| - 1 |: inextensibility error (exact for the continuous ODEs)."""
    t = model.unpack(u)[3:6]
    return float(np.max(np.abs(np.sqrt((t * t).sum(0)) - 1)))


# -------------------------------------------------------------------------------- a run

@dataclass
class RunConfig:
    """Numerical parameters of a run (all part of a result's key)."""
    N: int = 16                      # Chebyshev degree in s (N + 1 nodes)
    steps_per_period: int = 24       # fixed step h = (2 pi / omega) / steps_per_period
    t_end: float = 60.0              # cap on the integrated time
    t_min: float = 0.0               # never stop before this time
    window_periods: int = 8          # demodulation window (periods)
    settle_tol: float = 1e-4         # settling tolerance (relative drift per window, see readout)
    newton_tol: float = 1e-8
    jacobian: str = "midpoint"       # Jacobian policy of the Radau stepper (see timestep)
    refresh_every: int = 2           # midpoint policy: fresh Jacobian every this many steps
    planar: bool = False             # xz problem only (y components frozen at zero)
    planar_start: bool = False       # 3D problem from a start in the xz plane (A_y = 0)
    start: str = "prediction"        # "prediction" (amplitude equation's state) or "generic"
    start_scale: float = 1.0         # multiplies the starting amplitude
    sense: int = 1                   # +1 clockwise, -1 counter-clockwise starting whirl
    kick: float = 0.005              # relative size of the symmetry-breaking part of the start
    c: float = DRAG_C

    def as_dict(self):
        return asdict(self)


def starting_amplitude(co: pred.Coefficients, dF: float, G: float, cfg: RunConfig) -> np.ndarray:
    """Tip amplitude A of the start: the predicted state plus a symmetry-breaking kick.

    "prediction": the amplitude equation's state; where that is steady deflection (A = 0), a
    perturbation of 1/10 of the shear-free whirling |A| instead, so that a growing mode shows.
    "generic": that 1/10 perturbation alone.  The kick (relative size ``kick``) has parts along
    both axes, so that neither the xz plane nor a beating direction is kept by symmetry in a 3D
    run (an unstable predicted state must be seen to leave).
    """
    ref = pred.circular_whirling(co, abs(dF))[0] if dF != 0 else 1e-3
    generic = 0.1 * ref * np.array([0.8, 0.6j * cfg.sense]) * cfg.start_scale
    if cfg.start == "prediction":
        p = pred.predicted_state(co, dF, G, sense=cfg.sense, planar=cfg.planar or cfg.planar_start)
        A = np.asarray(p["A"], complex) * cfg.start_scale
        if not np.any(A != 0):
            A = generic
    elif cfg.start == "generic":
        A = generic
    else:
        raise ValueError(f"unknown start {cfg.start!r}")
    scale = float(np.linalg.norm(A))
    A = A + cfg.kick * scale * np.array([0.6 + 0.3j, (0.2 + 0.7j) * cfg.sense])
    if cfg.planar or cfg.planar_start:
        A[1] = 0
    return A


def run(dF: float, G: float, cfg: RunConfig | None = None, co: pred.Coefficients | None = None,
        keep_orbit: bool = False, start_state=None) -> dict:
    """Integrate the full model at follower force Fc + dF and shear G and read off its state.

    ``start_state`` = (u0, ut0) (full-size states) replaces the start built from the prediction
    (the benchmarks start from the exact rotating whirl to measure the time-stepping error alone).

    Returns a JSON-ready dict: parameters, verdict (readout.Verdict fields), the measured tip
    quantities, |t| drift, work statistics and timing; with keep_orbit also t and tip (x, y).
    """
    cfg = cfg or RunConfig()
    co = co or pred.load_coefficients()
    c = cfg.c
    t_start = time.perf_counter()
    cpu_start = time.process_time()
    N = cfg.N
    force = co.Fc + dF
    u_s = steady_state(N, force, G, c)
    _, vx, vy = linear_modes(N, co.Fc, co.omega, c)
    modes = (vx, vy)
    if start_state is None:
        A0 = starting_amplitude(co, dF, G, cfg)
        u0 = project_consistent(u_s + perturbation(A0, modes), force, G, c)
        ut0 = perturbation(1j * co.omega * A0, modes)
    else:
        u0, ut0 = (np.asarray(x, float) for x in start_state)
    idx = planar_restriction(N) if cfg.planar else None
    res, jac = _problem(force, G, c, N, idx)
    if idx is not None:
        u0, ut0 = u0[idx], ut0[idx]
    period = 2 * math.pi / co.omega
    h = period / cfg.steps_per_period
    n_steps = int(math.ceil(cfg.t_end / h))
    stepper = Radau5(res, jac, h, newton_tol=cfg.newton_tol, weights=_weights(N, idx),
                     jacobian=cfg.jacobian, refresh_every=cfg.refresh_every)

    n_f = model.state_size(N)
    tip_ix = _tip_indices(N, idx)
    ts, tips = [], []
    drift = [0.0]
    check_every = cfg.steps_per_period * cfg.window_periods
    hist_windows = 4
    state = {"verdict": None}

    def observe(t, u, ut):
        tip = u[tip_ix]
        if idx is not None:
            tip[1] = 0.0
        tips.append(tip)
        ts.append(t)
        k = len(ts) - 1
        if k % cfg.steps_per_period == 0:
            drift.append(t_unit_drift(_full(u, idx, n_f)))
        if k > 0 and k % check_every == 0 and t >= cfg.t_min:
            need = check_every * (hist_windows + 1) + 1
            if len(ts) >= need:
                tt = np.array(ts[-need:])
                XX = np.array(tips[-need:])
                hist = readout.amplitude_history(tt, XX[:, :2], co.omega,
                                                 periods=cfg.window_periods)
                verdict = readout.classify(hist[-(hist_windows + 1):], amp_floor=_amp_floor(co, dF),
                                           tol=cfg.settle_tol, nu_scale=_nu_scale(co, dF, G),
                                           windows=hist_windows)
                state["verdict"] = verdict
                if verdict.settled:
                    return True
        return False

    t_final, u_final, _ = integrate(stepper, u0, ut0, 0.0, n_steps, observe=observe)
    t_arr = np.array(ts)
    X = np.array(tips)[:, :2]
    verdict = state["verdict"]
    if verdict is None or not verdict.settled:
        # classify whatever the run has (it ended at t_end): the verdict says if it settled
        need = check_every * (hist_windows + 1) + 1
        hist = readout.amplitude_history(t_arr[-need:], X[-need:], co.omega,
                                         periods=cfg.window_periods)
        verdict = readout.classify(hist[-(hist_windows + 1):], amp_floor=_amp_floor(co, dF),
                                   tol=cfg.settle_tol, nu_scale=_nu_scale(co, dF, G),
                                   windows=hist_windows)
    m = t_arr >= t_arr[-1] - cfg.window_periods * period - 1e-12
    _, _, X_steady, rms = readout.demodulate(t_arr[m], X[m], co.omega, periods=cfg.window_periods)
    radius = np.sqrt(((X[m] - X_steady) ** 2).sum(1))
    hist = readout.amplitude_history(t_arr, X, co.omega, periods=cfg.window_periods)
    # the whole amplitude history (small: one row per window) lets a record be re-read later
    history = [[float(e), float(A[0].real), float(A[0].imag), float(A[1].real), float(A[1].imag),
                float(nu)] for e, A, nu in hist]
    p = pred.predicted_state(co, dF, G, sense=cfg.sense, planar=cfg.planar or cfg.planar_start)
    pe = readout.ellipse(p["A"]) if np.any(p["A"] != 0) else None
    out = {
        "dF": dF, "G": G, "force": force, "config": cfg.as_dict(),
        "verdict": verdict.as_dict(),
        "extrapolated": readout.settled_values(hist[-4:]) if len(hist) >= 3 else None,
        "history": history,
        "prediction": {"state": p["state"], "A": [[a.real, a.imag] for a in p["A"]],
                       "nu": p["nu"], "ellipse": pe,
                       "steady_tip_x": pred.steady_tip_deflection(co.Fc, G)},
        "tip": {"steady_x": float(X_steady[0]), "steady_y": float(X_steady[1]),
                "radius_mean": float(radius.mean()), "radius_min": float(radius.min()),
                "radius_max": float(radius.max()), "fit_rms": rms},
        "t_final": float(t_final),
        "t_unit_drift_max": float(max(drift)),
        "y_max": float(np.max(np.abs(X[:, 1]))),
        "stats": stepper.stats.as_dict(),
        "wall_s": time.perf_counter() - t_start,
        "cpu_s": time.process_time() - cpu_start,
    }
    if keep_orbit:
        out["orbit"] = {"t": t_arr, "X": X, "u_final": _full(u_final, idx, n_f)}
    return out


def _problem(force, G, c, N, idx):
    """(residual, jacobians) callables of the DAE, restricted to the xz plane when idx is given."""
    if idx is None:
        return (lambda u, ut: model.residual(u, ut, force, G, c),
                lambda u, ut: model.jacobians(u, ut, force, G, c))
    n_f = model.state_size(N)
    sub = np.ix_(idx, idx)

    def res(u, ut):
        return model.residual(_full(u, idx, n_f), _full(ut, idx, n_f), force, G, c)[idx]

    def jac(u, ut):
        J, E = model.jacobians(_full(u, idx, n_f), _full(ut, idx, n_f), force, G, c)
        return J[sub], E[sub]
    return res, jac


def _full(u, idx, n_f):
    if idx is None:
        return u
    out = np.zeros(n_f, dtype=u.dtype)
    out[idx] = u
    return out


def _tip_indices(N, idx):
    """Positions of r_x(1), r_y(1), r_z(1) in the (possibly restricted) state."""
    n = N + 1
    full = np.array([n - 1, 2 * n - 1, 3 * n - 1])
    if idx is None:
        return full
    pos = {int(k): i for i, k in enumerate(idx)}
    # r_y is frozen at zero in the planar problem: its slot is absent (-1, read as 0)
    return np.array([pos[full[0]], -1, pos[full[2]]])


def _weights(N, idx):
    """Newton weights: |u| with a floor per field of its natural size near onset.

    Floors: r, t 1e-2; Fint 1; M 0.1 (the horizontal parts are |A| times varphi, varphi''' + Fc
    varphi' and varphi''), so that newton_tol is a relative accuracy of every field's horizontal
    part rather than an absolute one that over-solves the large force rows.
    """
    floor = np.repeat(np.array([1e-2] * 6 + [1.0] * 3 + [1e-1] * 3), N + 1)
    if idx is not None:
        floor = floor[idx]

    def w(u):
        return np.maximum(np.abs(u), floor)
    return w


def _amp_floor(co, dF):
    """|A| below which a run counts as steady deflection: 1e-3 of the shear-free whirling |A|."""
    return 1e-3 * pred.circular_whirling(co, max(abs(dF), 1e-6))[0]


def _nu_scale(co, dF, G):
    """Scale against which changes of nu are measured: the slow rates gamma dF and xi G^2."""
    return max(abs(co.gamma) * abs(dF), abs(co.xi_par) * G * G, 1e-6)


# ------------------------------------------------------------------------- reporting a run

def jsonable(x):
    """x with numpy scalars/arrays as Python numbers/lists and non-finite floats as None, so that
    the JSON written is strict JSON (no NaN / Infinity tokens)."""
    if isinstance(x, dict):
        return {k: jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return jsonable(x.tolist())
    if isinstance(x, (np.floating, np.integer, np.bool_)):
        x = x.item()
    if isinstance(x, complex):
        return [jsonable(x.real), jsonable(x.imag)]
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


MEANINGS = {
    "modA": "|A|: length of the complex tip amplitude of the e^{i omega t} harmonic "
            "(tip displacement minus steady part = A e^{i(omega+nu)t} + c.c.)",
    "semi_major": "semi-major axis of the tip ellipse, sqrt(|A|^2+|AxA*|)+sqrt(|A|^2-|AxA*|) "
                  "(the radius for circular whirling; half the stroke for beating)",
    "semi_minor": "semi-minor axis of the tip ellipse (0 for beating)",
    "eccentricity": "eccentricity sqrt(1 - (b/a)^2) of the tip ellipse (0 circle, 1 line)",
    "angle_deg": "angle from e_x (the flow) to the major axis, degrees in (-90, 90]",
    "nu": "frequency shift: the tip oscillates at omega + nu",
    "steady_tip_x": "steady part of the tip's x displacement (the mean over a period); the "
                    "amplitude equation's is the linear deflection G l_c(1)",
}


def _quantities(result) -> dict:
    v = result["verdict"]
    q = {k: v[k] for k in ("modA", "semi_major", "semi_minor", "eccentricity", "angle_deg", "nu")}
    q["steady_tip_x"] = result["tip"]["steady_x"]
    return q


def _predicted_quantities(result) -> dict:
    p = result["prediction"]
    e = p["ellipse"] or {"modA": 0.0, "semi_major": 0.0, "semi_minor": 0.0,
                         "eccentricity": float("nan"), "angle_deg": float("nan")}
    q = {k: e[k] for k in ("modA", "semi_major", "semi_minor", "eccentricity", "angle_deg")}
    q["nu"] = p["nu"]
    q["steady_tip_x"] = p["steady_tip_x"]
    return q


def describe(result: dict, check: dict | None = None) -> dict:
    """JSON report of a run: state, each number beside the amplitude equation's, its meaning and
    how many digits are trustworthy.

    Uncertainty of a number: with ``check`` (the same run at a finer N and step) the difference
    of the two runs plus the settling drift; without it, tolerance-based: the settling drift
    (extrapolated remaining change of |A| over the last windows, or settle_tol if larger) times
    the number's size -- discretisation error NOT included (see the README's convergence
    tables: N = 16, 24 steps per period give ~5 digits of the radius at dF = 0.1).
    """
    v = result["verdict"]
    meas, predicted = _quantities(result), _predicted_quantities(result)
    fine = _quantities(check) if check is not None else None
    drift = max([result["config"]["settle_tol"]] + [d for d in v["drift"].values()
                                                     if math.isfinite(d)]) if v["drift"] else 1.0
    out = {}
    scale = {"angle_deg": 90.0, "eccentricity": 1.0}
    for k, x in meas.items():
        size = scale.get(k, abs(x))
        unc = drift * size
        if k == "eccentricity" and math.isfinite(x):
            # e = sqrt(1 - (b/a)^2) amplifies an error of b/a (~2 drift) by (b/a)/e
            ba = v["semi_minor"] / v["semi_major"] if v["semi_major"] > 0 else 0.0
            unc = 2 * drift * ba * ba / max(x, math.sqrt(2 * drift))
        if fine is not None and math.isfinite(fine[k]) and math.isfinite(x):
            unc += abs(fine[k] - x)
        digits = (int(max(0, math.floor(math.log10(abs(x) / unc)))) if unc > 0 and
                  math.isfinite(x) and x != 0 else None)
        y = predicted[k]
        finite = math.isfinite(x) and math.isfinite(y)
        rel = (abs(y - x) / abs(x)) if (finite and x != 0) else None
        out[k] = {"value": x, "uncertainty": unc, "digits": digits, "amplitude_equation": y,
                  "relative_difference": rel, "meaning": MEANINGS[k]}
        if k == "angle_deg":
            # an axis is defined mod 180 degrees: compare the angles as such, in degrees
            out[k]["relative_difference"] = None
            out[k]["difference_deg"] = ((y - x + 90.0) % 180.0 - 90.0) if finite else None
    return jsonable({
        "parameters": {"dF": result["dF"], "G": result["G"], "force": result["force"],
                       **{k: result["config"][k] for k in ("N", "steps_per_period", "t_end",
                                                           "settle_tol", "planar", "c")}},
        "state": v["state"], "settled": v["settled"], "reason": v["reason"],
        "sense": {"value": v["sense"], "meaning": "+1 clockwise seen from above the wall (+z), "
                  "-1 counter-clockwise, 0 planar"},
        "amplitude_equation_state": result["prediction"]["state"],
        "quantities": out,
        "digits_from": ("difference from a run at N + 4 and 1.5x the steps per period, plus "
                        "the settling drift" if check is not None else
                        "tolerance-based: settling drift only (no discretisation error; use "
                        "--verify for a finer-run estimate)"),
        "numerics": {"t_final": result["t_final"], "steps": result["stats"]["steps"],
                     "cpu_s": result["cpu_s"], "t_unit_drift_max": result["t_unit_drift_max"],
                     "scheme": "Radau IIA, 3 stages, order 5 (stiffly accurate), fixed step"},
    })


def describe_text(data: dict) -> str:
    """Terminal rendering of :func:`describe`."""
    p = data["parameters"]
    lines = [f"full model at F = Fc + {p['dF']:g}, G = {p['G']:g} (N = {p['N']}, "
             f"{p['steps_per_period']} steps/period): {data['state']}"
             f"{'' if data['settled'] else ' (' + data['reason'] + ')'}",
             f"amplitude equation: {data['amplitude_equation_state']}",
             f"{'quantity':14s} {'full model':>14s} {'digits':>6s} {'amplitude eq.':>14s} "
             f"{'rel. diff':>10s}"]
    def num(x):
        return f"{'-':>14s}" if x is None else f"{x:14.7g}"
    for k, q in data["quantities"].items():
        rd = "" if q["relative_difference"] is None else f"{q['relative_difference']:.2e}"
        dg = "" if q["digits"] is None else str(q["digits"])
        lines.append(f"{k:14s} {num(q['value'])} {dg:>6s} {num(q['amplitude_equation'])} "
                     f"{rd:>10s}")
    lines.append(f"digits: {data['digits_from']}")
    return "\n".join(lines)
