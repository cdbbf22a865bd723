"""Runs of the full model in time: from a perturbed steady state to a verdict, on its own numbers.

A run at (dF, G) integrates the collocated DAE of ``model`` (follower force F = Fc + dF, shear
G, drag anisotropy c = 1/2) with Radau IIA (``timestep``), records the horizontal tip
displacement (and the drift of |t| from 1), and reads the state off the tip orbit
(``readout``).  Everything it computes with is the full model's own, at the run's N
(:func:`own_scales`): Fc, omega (its Hopf point, ``stability.threshold_G0``), gamma, beta,
xi_par, xi_perp (``coefficients``, ``normalform``), its neutral modes, its time step
(2 pi/omega)/steps_per_period and demodulation frequency omega, its classification scales, and
the linear growth rate of its steady state at (F, G) (:func:`linear_rate`).  Nothing of the
pipeline is read: the comparison with the amplitude equation is the validation stage's
(``python -m validation run``, ``validation.compare``), which also supplies the start
``prediction`` (:func:`run`'s ``start_amplitude``).

Start.  The amplitude equation's state is the tip amplitude A of the linear mode, eq. (near onset
with shear): r - s e_z = G l_c e_x + A e^{i omega t} varphi + c.c.  A run starts from the full
model's own steady state at (F, G) plus 2 Re(A_x v_x + A_y v_y), v_x the full model's neutral
eigenvector at (Fc, G = 0) in the xz plane normalised to r_x(1) = 1 (its r part is varphi e_x),
v_y the same rotated by 90 degrees about e_z, projected onto the algebraic constraints.  A is
(:func:`starting_amplitude`): "generic" (default) a perturbation of size a_start = |A| / 10 with
both components, complex (an ellipse travelled clockwise, ``sense`` -1 its mirror image);
"in-plane" (A_y = 0) or "out-of-plane" (A_x = 0); "prediction" a tip amplitude given by the
caller (the validation stage: the amplitude equation's state plus a kick).

Quick answers.  Where the steady state is linearly stable (rightmost eigenvalue of the pencil
Re lambda < 0 beyond its discretisation error) a small perturbation decays: the answer is steady
deflection from the eigenvalues, without integrating.  Where Re lambda is zero within its error
(e.g. dF = G = 0, the Hopf point itself) no state settles in finite time, and where its growth
alone needs longer than t_end the run cannot settle: both are refused at once
(:class:`Unanswerable`).
"""
from __future__ import annotations

import functools
import math
import time
from dataclasses import dataclass, asdict

import numpy as np
import scipy.linalg as sla

from . import model
from . import readout
from .timestep import integrate
from .setup import DRAG_C  # noqa: F401  (the drag default, read from the problem)

#: where the comparison with the amplitude equation is made (a run of this package has none)
COMPARISON_NOTE = "no comparison here: python -m validation run prints the amplitude equation's side"


class Unanswerable(ValueError):
    """A request the full model cannot answer by a run (neutral steady state, too short t_end)."""


class ComparisonUnavailable(ValueError):
    """The start "prediction" without its amplitude: the amplitude equation's state is the
    validation stage's to supply (``python -m validation run --starts prediction``)."""


# ----------------------------------------------------------------------- the model's own numbers

@dataclass(frozen=True)
class OwnScales:
    """The full model's own threshold and amplitude-equation coefficients at resolution N.

    Fc, omega: Hopf point of the straight state (``stability.threshold_G0``); gamma = d lambda/dF
    there; xi_par, xi_perp: lambda = i omega - xi G^2 + ... (``stability.shear_rate2``); beta:
    the cubic coefficient from the numerical normal form (``normalform.alpha_beta``).
    ``Fc_error``, ``omega_error``: their difference from resolution
    :func:`companion_resolution` (N - 4, or N + 4 below 16).
    """
    N: int
    c: float
    Fc: float
    omega: float
    gamma: complex
    beta: complex
    xi_par: complex
    xi_perp: complex
    Fc_error: float
    omega_error: float


def companion_resolution(N: int) -> int:
    """The resolution an error estimate compares with: N - 4, or N + 4 below N = 16 (N - 4 < 12
    leaves the leading modes unresolved)."""
    return N - 4 if N >= 16 else N + 4


@functools.lru_cache(maxsize=16)
def own_scales(N: int, c: float = DRAG_C, actuation: str = model.TIP) -> OwnScales:
    """:class:`OwnScales` of the full model at resolution N, drag c (cached); ``actuation`` the
    follower load's kind (``model.ACTUATIONS``)."""
    from .normalform import alpha_beta
    from .stability import shear_rate2, threshold_G0
    Fc, omega, gamma = threshold_G0(N, c, actuation=actuation)
    Fc_lo, omega_lo, _ = threshold_G0(companion_resolution(N), c, actuation=actuation)
    _, beta = alpha_beta(N, Fc, c, actuation)
    xi_par = -shear_rate2(N, Fc, c, "in", actuation=actuation)[2]
    xi_perp = -shear_rate2(N, Fc, c, "out", actuation=actuation)[2]
    return OwnScales(N=int(N), c=float(c), Fc=float(Fc), omega=float(omega), gamma=complex(gamma),
                     beta=complex(beta), xi_par=complex(xi_par), xi_perp=complex(xi_perp),
                     Fc_error=max(abs(Fc - Fc_lo), 1e-14 * Fc),
                     omega_error=max(abs(omega - omega_lo), 1e-14 * omega))


def linear_rate(N: int, force: float, G: float, c: float = DRAG_C, planar: bool = False,
                u=None, actuation: str = model.TIP) -> dict:
    """Rightmost eigenvalue lambda of the steady state at (force, G) and its discretisation error.

    Perturbations e^{lambda t} x of the steady state solve (J + lambda B) x = 0 (``stability``);
    the rightmost finite, resolved eigenvalue of the in-plane block (and of the out-of-plane
    block unless ``planar``) at N, its error the distance to the nearest eigenvalue at
    :func:`companion_resolution` (same force).  Returns {"lambda", "error", "block", "blocks" ({block: (lambda, error)}),
    "u" (the steady state at N), "tip_x_error" (tip x at N against the companion)}.
    """
    from .stability import block_components, eigenvalues, pencil
    from .steady import steady_state as newton_steady
    out = {}
    Nc = companion_resolution(N)
    for n in (N, Nc):
        un = u if (n == N and u is not None) else newton_steady(n, force, G, c, actuation=actuation)
        lams = {}
        for b in (("in",) if planar else ("in", "out")):
            J, B = pencil(un, force, G, c, b, actuation)
            lams[b] = eigenvalues(J, B, k=6, ncomp=block_components(b))
        out[n] = (un, lams)
    u_hi, hi = out[N]
    lo = out[Nc][1]
    blocks = {}
    for b in hi:
        lam_b = complex(hi[b][0])
        err_b = float(np.min(np.abs(lo[b] - lam_b))) if len(lo[b]) else float("inf")
        blocks[b] = (lam_b, max(err_b, 1e-14 * abs(lam_b)))
    block = max(blocks, key=lambda b: blocks[b][0].real)
    lam, err = blocks[block]
    return {"lambda": lam, "error": err, "block": block, "blocks": blocks, "u": u_hi,
            "tip_x_error": float(abs(model.tip_position(u_hi)[0]
                                     - model.tip_position(out[Nc][0])[0]))}


# --------------------------------------------------------------------------- building blocks

def steady_state(N: int, force: float, G: float, c: float = DRAG_C) -> np.ndarray:
    """The full model's steady sheared state R(u, 0) = 0 (``steady.steady_state``: Newton from
    the straight state, continuation in G; raises ``steady.ConvergenceError`` if Newton fails)."""
    from .steady import steady_state as newton_steady
    return newton_steady(N, force, G, c)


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


def linear_modes(N: int, Fc: float, omega: float, c: float = DRAG_C, actuation: str = model.TIP):
    """(lambda, v_x, v_y): the neutral modes of the straight state at Fc, tip displacement e_x, e_y.

    Perturbations e^{lambda t} v of R(u, u_t) = 0 solve (dR/du) v + lambda (dR/du_t) v = 0 with
    model's exact Jacobians: a generalised eigenproblem with a singular mass matrix (infinite
    eigenvalues discarded), solved in the in-plane block (the y -> -y symmetry splits it off);
    the eigenvalue nearest i omega is taken, v_x scaled to r(1) = e_x (its r part is varphi(s) e_x
    of eq. (phi def text), varphi(1) = 1) and v_y = its quarter turn.
    """
    u0 = model.straight_state(N, Fc, actuation)
    J, E = model.jacobians(u0, np.zeros_like(u0), Fc, 0.0, c, actuation)
    idx = model.block_indices(N, "in")
    lam, V = sla.eig(J[np.ix_(idx, idx)], -E[np.ix_(idx, idx)])
    ok = np.isfinite(lam)
    lam, V = lam[ok], V[:, ok]
    k = int(np.argmin(abs(lam - 1j * omega)))
    v = np.zeros(model.state_size(N), complex)
    v[idx] = V[:, k]
    v = v / model.tip_position(v)[0]
    return complex(lam[k]), v, quarter_turn(v)


def exact_whirling(N: int, dF: float, scales: OwnScales | None = None, c: float = DRAG_C,
                   tol: float = 1e-13, max_iter: int = 30):
    """Circular whirling of the discretised full model at force Fc + dF, G = 0, without time.

    Fc is the model's own at N (:func:`own_scales`).  A rigidly rotating shape is a steady state
    in the rotating frame (``whirling.whirling_state`` solves it for a given tip radius rho and
    returns the force); the radius at the requested force is found by the secant method in
    rho^2 (force - Fc is nearly linear in rho^2, eq. (whirling free)), started from the model's
    own rho^2 = 2 gamma_r dF / (-beta_r).  Returns (rho, nu) with nu = |Omega| - omega: the
    reference against which the time-stepping error is measured (it has no time-discretisation
    error).  Raises RuntimeError if the secant iteration does not converge.
    """
    from . import whirling          # the rotating-frame solver (only this reference needs it)
    own = scales if scales is not None else own_scales(N, c)
    if not isinstance(own, OwnScales):
        raise TypeError("exact_whirling takes the full model's own scales (runs.own_scales), "
                        "not the pipeline's coefficients")
    if dF <= 0:
        raise ValueError(f"no circular whirling at dF = {dF:g} <= 0")
    lam, vx, vy = linear_modes(N, own.Fc, own.omega, c)
    modes = (model.straight_state(N, own.Fc), None, None, lam, vx, vy, None)
    target = own.Fc + dF

    def force_at(rho2):
        _, Om, F = whirling.whirling_state(N, math.sqrt(rho2), c, own.Fc, own.omega, modes)
        return F - target, Om
    x0 = 2.0 * own.gamma.real * dF / -own.beta.real
    x1 = 1.02 * x0
    f0, _ = force_at(x0)
    f1, Om = force_at(x1)
    for _ in range(max_iter):
        if f1 == 0:
            return math.sqrt(x1), abs(Om) - own.omega
        if f1 == f0:
            break
        x2 = x1 - f1 * (x1 - x0) / (f1 - f0)
        x0, f0 = x1, f1
        x1 = x2
        if not x1 > 0:
            break
        f1, Om = force_at(x1)
        if abs(x1 - x0) < tol * abs(x1):
            return math.sqrt(x1), abs(Om) - own.omega
    raise RuntimeError(f"exact whirling at dF = {dF:g}, N = {N}: the secant iteration for the "
                       f"radius did not converge (last force residual {f1:.3g})")


def project_consistent(u: np.ndarray, force: float, G: float, c: float = DRAG_C,
                       tol: float = 1e-13, max_iter: int = 20,
                       actuation: str = model.TIP) -> np.ndarray:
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
        R = model.residual(u, zero, force, G, c, actuation)
        J = model.jacobian_u(u, zero, force, G, c, actuation)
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
    stepper: str = "compiled"        # "compiled" (C residual, timestep.CompiledRadau5) or
                                     # "reference" (numpy model, timestep.Radau5): compiled.STEPPERS
    jacobian: str = "midpoint"       # Jacobian policy of the Radau stepper (see timestep)
    refresh_every: int = 2           # midpoint policy: fresh Jacobian every this many steps
    planar: bool = False             # xz problem only (y components frozen at zero)
    planar_start: bool = False       # 3D problem from a start in the xz plane (A_y = 0)
    start: str = "generic"           # one of STARTS
    start_scale: float = 1.0         # multiplies the starting amplitude
    sense: int = 1                   # +1 the start as given, -1 its mirror image (y -> -y)
    kick: float = 0.005              # relative size of the symmetry-breaking kick ("prediction")
    c: float = DRAG_C
    actuation: str = model.TIP       # the follower load's kind (model.ACTUATIONS)
    check: bool = False              # discretisation check: continue the settled run at N - 2
                                     # and at 2/3 of the steps per period (see run)
    linear_answer: bool = True       # a linearly stable steady state is answered from its
                                     # eigenvalues, without integrating

    def as_dict(self):
        return asdict(self)


#: starts of a run; "prediction" needs the amplitude given by the caller (start_amplitude)
STARTS = ("generic", "in-plane", "out-of-plane", "prediction")
#: direction of the generic start: both components, complex, not a symmetric state (clockwise)
_GENERIC = np.array([0.8 + 0.1j, 0.3 + 0.55j]) / np.linalg.norm([0.8 + 0.1j, 0.3 + 0.55j])
#: the generic start's size relative to the amplitude scale (small: it must grow into the state)
START_FRACTION = 0.1


def amplitude_scale(own: OwnScales, rate: float) -> float:
    """|A| scale of the states near (F, G): sqrt(|Re lambda| / -beta_r), own numbers.

    With the linear rate Re lambda = gamma_r dF + O(dF^2) at G = 0 this is the full model's
    circular-whirling |A| to leading order (eq. (whirling free) with its own gamma, beta).
    """
    if not own.beta.real < 0:
        raise Unanswerable(f"the full model's beta_r = {own.beta.real:.3g} is not negative: "
                           "the bifurcation is not supercritical; no amplitude scale")
    return math.sqrt(abs(rate) / -own.beta.real)


def nu_scale(own: OwnScales, dF: float, G: float, rate: float) -> float:
    """Scale of frequency changes: the slow rates |gamma| |dF|, |xi| G^2, |Re lambda| (own)."""
    return max(abs(own.gamma) * abs(dF), abs(own.xi_par) * G * G, abs(own.xi_perp) * G * G,
               abs(rate), 1e-12)


def starting_amplitude(cfg: RunConfig, a_scale: float, given=None) -> np.ndarray:
    """Tip amplitude A of the start (module docstring): size START_FRACTION a_scale.

    "generic": along _GENERIC (sense -1: its mirror image, A_y -> -A_y); "in-plane": A_y = 0;
    "out-of-plane": A_x = 0; "prediction": ``given`` (the caller's amplitude, e.g. the
    amplitude equation's state plus a kick, ``validation.compare.start_amplitude``), times
    start_scale; where it is None (a predicted A = 0), the generic start.
    """
    a0 = START_FRACTION * a_scale * cfg.start_scale
    generic = a0 * _GENERIC * np.array([1, cfg.sense])
    if cfg.start == "generic":
        A = generic
    elif cfg.start == "in-plane":
        A = a0 * np.array([1 + 0.2j, 0]) / abs(1 + 0.2j)
    elif cfg.start == "out-of-plane":
        A = a0 * np.array([0, 1 + 0.2j]) / abs(1 + 0.2j)
    elif cfg.start == "prediction":
        A = generic if given is None else np.asarray(given, complex) * cfg.start_scale
    else:
        raise ValueError(f"unknown start {cfg.start!r} (one of {', '.join(STARTS)})")
    A = np.array(A, complex)
    if cfg.planar or cfg.planar_start:
        A[1] = 0
    return A


HIST_WINDOWS = 4      # windows of the settling test (5 demodulated windows)


def run_stepper(N: int, force: float, G: float, cfg: RunConfig, h: float):
    """(stepper, idx): the run's Radau IIA stepper of step h (cfg's stepper, Newton tolerance and
    Jacobian policy) for the problem at (force, G), and the xz block's indices when cfg.planar
    (None: the whole space), typed once for :func:`_settle` and :func:`sample_states`."""
    from .compiled import make_stepper
    idx = planar_restriction(N) if cfg.planar else None
    res, jac = _problem(force, G, cfg.c, N, idx, cfg.actuation)
    stepper = make_stepper(cfg.stepper, N, force, G, cfg.c, idx, res, jac, h,
                           actuation=cfg.actuation, newton_tol=cfg.newton_tol, weights=_weights(N, idx),
                           jacobian=cfg.jacobian, refresh_every=cfg.refresh_every)
    return stepper, idx


def _settle(u0, ut0, N, spp, force, G, cfg, omega, amp_floor, nus, t_end):
    """Integrate from (u0, ut0) (full-size) until the tip orbit has settled or t_end.

    Returns a dict: verdict (readout.Verdict), t, X (tip x, y), history, X_steady of the last
    windows, |t| drift, stepper stats, final full-size (u, u_t).
    """
    period = 2 * math.pi / omega
    h = period / spp
    n_steps = int(math.ceil(t_end / h))
    stepper, idx = run_stepper(N, force, G, cfg, h)
    if idx is not None:
        u0, ut0 = u0[idx], ut0[idx]
    n_f = model.state_size(N)
    tip_ix = _tip_indices(N, idx)
    ts, tips = [], []
    drift = [0.0]
    check_every = spp * cfg.window_periods
    need = check_every * (HIST_WINDOWS + 1) + 1
    state = {"verdict": None}

    def classify(tt, XX):
        hist = readout.amplitude_history(tt, XX, omega, periods=cfg.window_periods)
        return readout.classify(hist[-(HIST_WINDOWS + 1):], amp_floor=amp_floor, omega=omega,
                                tol=cfg.settle_tol, nu_scale=nus, windows=HIST_WINDOWS)

    def observe(t, u, ut):
        tip = u[tip_ix]
        if idx is not None:
            tip[1] = 0.0
        tips.append(tip)
        ts.append(t)
        k = len(ts) - 1
        if k % spp == 0:
            drift.append(t_unit_drift(_full(u, idx, n_f)))
        if k > 0 and k % check_every == 0 and t >= cfg.t_min and len(ts) >= need:
            verdict = classify(np.array(ts[-need:]), np.array(tips[-need:])[:, :2])
            state["verdict"] = verdict
            return verdict.settled
        return False

    t_final, u_final, ut_final = integrate(stepper, u0, ut0, 0.0, n_steps, observe=observe)
    t_arr = np.array(ts)
    X = np.array(tips)[:, :2]
    verdict = state["verdict"]
    if verdict is None or not verdict.settled:
        # classify whatever the run has (it ended at t_end): the verdict says if it settled
        verdict = classify(t_arr[-need:], X[-need:])
    Tw = cfg.window_periods * period
    steady = []
    for j in range(HIST_WINDOWS + 1):       # the steady part of the last windows, newest last
        e = t_arr[-1] - j * Tw
        m = (t_arr >= e - Tw - 1e-12) & (t_arr <= e + 1e-12)
        if e - Tw < t_arr[0] - 1e-12:
            break
        steady.append(readout.demodulate(t_arr[m], X[m], omega, periods=cfg.window_periods)[2])
    return {"verdict": verdict, "t": t_arr, "X": X, "t_final": float(t_final),
            "X_steady": np.array(steady[::-1]), "drift": float(max(drift)),
            "stats": stepper.stats.as_dict(), "u": _full(u_final, idx, n_f),
            "ut": _full(ut_final, idx, n_f), "window": Tw}


def sample_states(u, ut, N: int, force: float, G: float, cfg: RunConfig, h: float,
                  n_steps: int, every: int = 1):
    """Continue a run from its final (u, ut) (full size) by n_steps fixed Radau IIA steps of h,
    with the run's stepper and policy (cfg, as in :func:`_settle`; the xz problem if cfg.planar).

    Returns (states, ut_end): the full-size states every ``every`` steps, the first being u
    (``refine`` samples one more period of a run so).
    """
    stepper, idx = run_stepper(N, force, G, cfg, h)
    u0, ut0 = np.asarray(u, float), np.asarray(ut, float)
    if idx is not None:
        u0, ut0 = u0[idx], ut0[idx]
    n_f = model.state_size(N)
    states = []

    def observe(t, uu, uut):
        states.append(_full(np.array(uu), idx, n_f))
        return False
    _, _, ut_end = integrate(stepper, u0, ut0, 0.0, n_steps, observe=observe, every=every)
    return np.array(states), _full(ut_end, idx, n_f)


def _resample_state(u, N_from, N_to):
    """A full state at N_from + 1 nodes interpolated (Chebyshev) to N_to + 1 nodes."""
    from .collocation import interpolate, nodes
    f = model.unpack(u)
    return interpolate(f, nodes(N_to)).reshape(-1)


def _observables(verdict: dict, X_steady) -> dict:
    """The numbers a run reports, from a verdict (as a dict) and the steady tip x of the last
    windows (newest last)."""
    q = {k: verdict[k] for k in ("modA", "semi_major", "semi_minor", "eccentricity",
                                 "angle_deg", "nu")}
    q["steady_tip_x"] = float(X_steady[-1]) if len(X_steady) else float("nan")
    return q


def _settling_uncertainty(verdict: dict, X_steady, nus: float, omega: float) -> dict:
    """Uncertainty of each observable from the settling test (readout.classify's ``remaining``).

    |A| relative r_A; the shape numbers absolute r_s (changes of b/a, e and the axis follow
    from them); nu in units of the slow rate ``nus``; the steady tip part from the remaining
    change of its last windows (same bound).  Every remaining change counts: an infinite one
    gives an infinite uncertainty (no digits).
    """
    rem = verdict.get("remaining") or {}
    inf = float("inf")
    r_a = rem.get("amplitude", inf)
    r_s = max(rem.get("roundness", inf), rem.get("shape", inf))
    r_nu = rem.get("nu", inf)
    a, b, e = verdict["semi_major"], verdict["semi_minor"], verdict["eccentricity"]
    A = np.array([complex(*x) for x in verdict["A"]])
    m2 = float((A.conj() @ A).real)
    zabs = abs(A[0] ** 2 + A[1] ** 2) / m2 if m2 > 0 else 0.0
    s = r_a + r_s
    out = {"modA": r_a * verdict["modA"], "semi_major": s * a, "semi_minor": s * a,
           "nu": r_nu * nus + readout.ROUNDING * omega}
    if math.isfinite(e) and a > 0 and math.isfinite(s):
        out["eccentricity"] = 2 * s * (b / a) / max(e, math.sqrt(2 * s))
    else:
        out["eccentricity"] = inf
    # the axis angle phi from z = |z| e^{2 i phi}: d phi = |dz| / (2 |z|); undefined for a circle
    out["angle_deg"] = (math.degrees(r_s / (2 * zabs)) if zabs > r_s and math.isfinite(r_s)
                        else inf)
    xs = np.asarray(X_steady, float)
    if len(xs) >= 4:
        out["steady_tip_x"] = readout._remaining(xs, readout.ROUNDING * max(
            1e-300, float(np.abs(xs).max())))
    else:
        out["steady_tip_x"] = inf
    return out


def _check_run(base: dict, N: int, spp: int, dF: float, G: float, cfg: RunConfig, u, ut,
               amp_floor: float, nus: float) -> dict:
    """The settled run continued at another resolution (N, spp): its observables and settling."""
    own = own_scales(N, cfg.c, cfg.actuation)
    force = own.Fc + dF
    if N != base["N"]:
        u = _resample_state(u, base["N"], N)
        ut = _resample_state(ut, base["N"], N)
        u = project_consistent(u, force, G, cfg.c, actuation=cfg.actuation)
    s = _settle(u, ut, N, spp, force, G, cfg, own.omega, amp_floor, nus, cfg.t_end)
    v = s["verdict"].as_dict()
    return {"N": N, "steps_per_period": spp, "state": v["state"], "settled": v["settled"],
            "t": s["t_final"], "quantities": _observables(v, s["X_steady"][:, 0]),
            "settling": _settling_uncertainty(v, s["X_steady"][:, 0], nus, own.omega),
            "steps": s["stats"]["steps"]}


def run(dF: float, G: float, cfg: RunConfig | None = None, start_amplitude=None,
        keep_orbit: bool = False, start_state=None) -> dict:
    """Integrate the full model at follower force Fc + dF and shear G and read off its state.

    Fc, omega, the modes, the step, the demodulation frequency and the classification scales
    are the full model's own at cfg.N (module docstring).  ``start_amplitude`` is the tip
    amplitude of the start "prediction" (given by the validation stage; None there means a
    predicted A = 0, and the generic start).  ``start_state`` = (u0, ut0) (full-size states)
    replaces the start (the benchmarks start from the exact rotating whirl to measure the
    time-stepping error alone).  Raises :class:`Unanswerable` for a neutral steady state or a
    t_end too short for the growth, :class:`ComparisonUnavailable` for the start "prediction"
    without ``start_amplitude``.

    Returns a JSON-ready dict: dF, G, force, config; method ("time integration" or "linear
    stability"); full_model (the own Fc, omega, gamma, beta, xi and errors of Fc, omega);
    linear (rightmost eigenvalue of the steady state, its error and block); scales
    (amplitude, amp_floor, nu_scale, start amplitude); verdict (readout.Verdict fields,
    with ``remaining``); extrapolated; history; comparison ({"available": False, "note"}: the
    validation stage adds the amplitude equation's side); tip (steady part and radii of the last
    window, steady part of the last windows); settling (uncertainty of each observable from the
    settling test); checks (None, or the run continued at N - 2 (N + 2 below 14: "space") and
    at 2/3 of the steps ("time"), with cfg.check); t_final, |t| drift, y_max, stepper stats and timing; with
    keep_orbit also t and tip (x, y).
    """
    cfg = cfg or RunConfig()
    if cfg.start not in STARTS:
        raise ValueError(f"unknown start {cfg.start!r} (one of {', '.join(STARTS)})")
    c, N = cfg.c, cfg.N
    t_start = time.perf_counter()
    cpu_start = time.process_time()
    if cfg.start == "prediction" and start_amplitude is None and start_state is None:
        raise ComparisonUnavailable("the start 'prediction' is the amplitude equation's state, "
                                    "which the validation stage supplies: python -m validation "
                                    "run --starts prediction")
    own = own_scales(N, c, cfg.actuation)
    force = own.Fc + dF
    in_plane_only = cfg.planar or cfg.planar_start or cfg.start == "in-plane"
    lin = linear_rate(N, force, G, c, planar=cfg.planar, actuation=cfg.actuation)
    u_s = lin.pop("u")
    if in_plane_only and not cfg.planar:
        # a start in the xz plane stays there (y -> -y symmetry): the in-plane block decides
        lin["lambda"], lin["error"] = lin["blocks"]["in"]
        lin["block"] = "in"
    lin.pop("blocks")
    rate = lin["lambda"].real
    base = {"dF": dF, "G": G, "force": force, "config": cfg.as_dict(),
            "full_model": {"N": N, "Fc": own.Fc, "Fc_error": own.Fc_error, "omega": own.omega,
                           "omega_error": own.omega_error, "gamma": own.gamma, "beta": own.beta,
                           "xi_par": own.xi_par, "xi_perp": own.xi_perp},
            "linear": {"lambda": lin["lambda"], "error": lin["error"], "block": lin["block"],
                       "meaning": "rightmost eigenvalue of the steady state's pencil (growth "
                                  "rate e^(lambda t)); error: distance to the nearest at "
                                  f"N = {companion_resolution(N)}"}}
    if not math.isfinite(lin["error"]):
        raise Unanswerable(f"at dF = {dF:g}, G = {G:g} the rightmost eigenvalue of the steady state "
                           f"is not resolved at N = {N} (no counterpart at N = "
                           f"{companion_resolution(N)}): raise --N")
    neutral = abs(rate) <= 10 * lin["error"]
    if start_state is None and neutral:
        raise Unanswerable(f"at dF = {dF:g}, G = {G:g} the steady state is neutral: its rightmost "
                           f"eigenvalue has Re lambda = {rate:.2g}, zero within its error "
                           f"{lin['error']:.1g}, so no state settles in finite time (dF = G = 0 is "
                           "the Hopf point itself)")
    if start_state is None and rate < 0 and cfg.linear_answer:
        return _linear_answer(base, dF, G, cfg, u_s, lin, t_start, cpu_start)
    a_scale = amplitude_scale(own, rate) if not neutral else 0.0
    amp_floor = 1e-3 * a_scale
    nus = nu_scale(own, dF, G, rate)
    window = cfg.window_periods * 2 * math.pi / own.omega
    if start_state is None and rate > 0 and cfg.start != "prediction":
        need = math.log(1 / START_FRACTION) / rate + (HIST_WINDOWS + 1) * window
        if need > cfg.t_end:
            raise Unanswerable(f"at dF = {dF:g}, G = {G:g} the growth rate Re lambda = {rate:.3g} "
                               f"needs t_end >= {need:.3g} to reach the state and show it settled "
                               f"(t_end = {cfg.t_end:g}): raise --t-end")
    lam, vx, vy = linear_modes(N, own.Fc, own.omega, c, cfg.actuation)
    modes = (vx, vy)
    if start_state is None:
        A0 = starting_amplitude(cfg, a_scale, start_amplitude)
        u0 = project_consistent(u_s + perturbation(A0, modes), force, G, c,
                                actuation=cfg.actuation)
        ut0 = perturbation(1j * own.omega * A0, modes)
    else:
        A0 = None
        u0, ut0 = (np.asarray(x, float) for x in start_state)
    s = _settle(u0, ut0, N, cfg.steps_per_period, force, G, cfg, own.omega, amp_floor, nus,
                cfg.t_end)
    verdict = s["verdict"]
    if verdict.state == "steady deflection" and rate > 0:
        # the steady state is linearly unstable: a decayed orbit is a transient, not the state
        verdict = readout._verdict("undetermined", np.zeros(2, complex), 0.0, False,
                                   verdict.drift, "the amplitude decayed although the steady "
                                   f"state is linearly unstable (Re lambda = {rate:.3g})")
    t_arr, X = s["t"], s["X"]
    m = t_arr >= t_arr[-1] - s["window"] - 1e-12
    _, _, X_steady, rms = readout.demodulate(t_arr[m], X[m], own.omega, periods=cfg.window_periods)
    radius = np.sqrt(((X[m] - X_steady) ** 2).sum(1))
    hist = readout.amplitude_history(t_arr, X, own.omega, periods=cfg.window_periods)
    # the whole amplitude history (small: one row per window) lets a record be re-read later
    history = [[float(e), float(A[0].real), float(A[0].imag), float(A[1].real), float(A[1].imag),
                float(nu)] for e, A, nu in hist]
    vd = verdict.as_dict()
    checks = None
    if cfg.check and verdict.settled and verdict.state != "steady deflection":
        checks = {
            "space": _check_run({"N": N}, N - 2 if N >= 14 else N + 2, cfg.steps_per_period,
                                dF, G, cfg, s["u"],
                                s["ut"], amp_floor, nus),
            "time": _check_run({"N": N}, N, max(4, round(cfg.steps_per_period * 2 / 3)), dF, G,
                               cfg, s["u"], s["ut"], amp_floor, nus),
        }
    out = dict(base, **{
        "method": "time integration",
        "scales": {"amplitude": a_scale, "amp_floor": amp_floor, "nu_scale": nus,
                   "start_amplitude": None if A0 is None else float(np.linalg.norm(A0)),
                   "meaning": "amplitude = sqrt(|Re lambda| / -beta_r) (own), amp_floor = 1e-3 "
                              "amplitude, nu_scale = max(|gamma dF|, |xi| G^2, |Re lambda|)"},
        "verdict": vd,
        "extrapolated": readout.settled_values(hist[-4:]) if len(hist) >= 3 else None,
        "history": history,
        "tip": {"steady_x": float(X_steady[0]), "steady_y": float(X_steady[1]),
                "steady_x_windows": [float(x[0]) for x in s["X_steady"]],
                "radius_mean": float(radius.mean()), "radius_min": float(radius.min()),
                "radius_max": float(radius.max()), "fit_rms": rms},
        "settling": _settling_uncertainty(vd, s["X_steady"][:, 0], nus, own.omega),
        "checks": checks,
        "t_final": s["t_final"],
        "t_unit_drift_max": s["drift"],
        "y_max": float(np.max(np.abs(X[:, 1]))),
        "stats": s["stats"],
    })
    out["comparison"] = {"available": False, "note": COMPARISON_NOTE}
    out["wall_s"] = time.perf_counter() - t_start
    out["cpu_s"] = time.process_time() - cpu_start
    if keep_orbit:
        out["orbit"] = {"t": t_arr, "X": X, "u_final": s["u"], "ut_final": s["ut"]}
    return out


def _linear_answer(base, dF, G, cfg, u_s, lin, t_start, cpu_start) -> dict:
    """Steady deflection from the eigenvalues: every one has Re lambda < 0 beyond its error."""
    rate = lin["lambda"].real
    reason = (f"linearly stable: the rightmost eigenvalue of the steady state has Re lambda = "
              f"{rate:.4g} (error {lin['error']:.1g}) < 0, so a small perturbation decays "
              f"like e^({rate:.3g} t); no integration needed")
    zero = np.zeros(2, complex)
    v = readout._verdict("steady deflection", zero, 0.0, True, {"linear_rate": rate}, reason,
                         remaining={"amplitude": 0.0})
    tip = model.tip_position(u_s)
    out = dict(base, **{
        "method": "linear stability",
        "scales": None, "verdict": v.as_dict(), "extrapolated": None, "history": [],
        "tip": {"steady_x": float(tip[0]), "steady_y": float(tip[1]),
                "steady_x_error": lin["tip_x_error"], "radius_mean": 0.0, "radius_min": 0.0,
                "radius_max": 0.0, "fit_rms": 0.0},
        "settling": None, "checks": None, "t_final": 0.0,
        "t_unit_drift_max": t_unit_drift(u_s), "y_max": float(abs(tip[1])),
        "stats": {"steps": 0},
    })
    out["comparison"] = {"available": False, "note": COMPARISON_NOTE}
    out["wall_s"] = time.perf_counter() - t_start
    out["cpu_s"] = time.process_time() - cpu_start
    return out


def _problem(force, G, c, N, idx, actuation=model.TIP):
    """(residual, jacobians) callables of the DAE, restricted to the xz plane when idx is given."""
    if idx is None:
        return (lambda u, ut: model.residual(u, ut, force, G, c, actuation),
                lambda u, ut: model.jacobians(u, ut, force, G, c, actuation))
    n_f = model.state_size(N)
    sub = np.ix_(idx, idx)

    def res(u, ut):
        return model.residual(_full(u, idx, n_f), _full(ut, idx, n_f), force, G, c, actuation)[idx]

    def jac(u, ut):
        J, E = model.jacobians(_full(u, idx, n_f), _full(ut, idx, n_f), force, G, c, actuation)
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
