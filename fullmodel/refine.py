"""The end of a run handed to Newton's method: the periodic orbit (or steady state) it is near, named, with its stability.

A run near a switch between states settles slowly and ends "undetermined".  Its end is then
continued by one more period T = 2 pi / Omega_0 (Omega_0 = omega + nu, the run's measured
frequency) with the run's own stepper (``runs.sample_states``), sampled at n_t equispaced
times, U_j = u(t_end + j T / n_t), which is the sampling of ``orbits``' orbit equations at
tau_j = 2 pi j / n_t.  Then:

* steady: if the oscillation amplitude (the first harmonic |A| of the sampled tip orbit) is below
  the run's amplitude floor, the steady state R(u, 0) = 0 by Newton (``steady.steady_state``)
  and its rightmost eigenvalue with its discretisation error (``runs.linear_rate``,
  ``stability``): stable when Re lambda < -error, unstable when Re lambda > error;
* otherwise the samples and Omega_0 start ``orbits.solve_orbit`` (block "all", the xz block "in"
  for a planar run), the Floquet exponents come from ``orbits.floquet``, and the state is named
  from the converged orbit's first-harmonic tip ellipse X = X0 + A e^(i tau) + c.c. + ...
  (semi-axes a >= b, axis angle phi from e_x, ``orbits.tip_observables``) in the vocabulary of
  ``problem.states``:

      b / a < PLANAR_RATIO              beating: longitudinal if |phi| <= AXIS_DEG,
                                        transverse if ||phi| - 90| <= AXIS_DEG, else beating
      b / a > 1 - CIRCLE_GAP            circular whirling
      otherwise                         elliptical whirling (sense from Im(A x A*), Sec. 3.3)

  The thresholds are far from both sides of what Newton returns: a beating or circular orbit
  has its symmetry to Newton's tolerance (b / a ~ 1e-10 or 1 - b / a ~ 1e-10), while every
  whirling state of the map has b / a between 1e-3 and 1 - 1e-3.

Error estimate: the converged orbit re-interpolated to N + 4 (Chebyshev) and n_t + 8 (Fourier)
and solved again there, at that resolution's own Fc (force Fc(N + 4) + dF); every observable's
and Floquet exponent's error is the difference.  Because the check starts from the converged
orbit, it does not see Newton's rounding floor on the weakly fixed amplitude (about 1e-9
relative, ``periodic``'s error estimate measures it from an independent seed), so each error is
at least ROUNDING_FLOOR relative.  The name is a claim and is checked: it must be the same at
both resolutions, and the stability verdict is made against the exponents' error
(``periodic.verdict`` with VERDICT_FACTOR times the error).  When Newton fails, the refined
state is "undetermined" with that reason: nothing is guessed.
"""
from __future__ import annotations

import math
import time

import numpy as np

from problem import states as vocab

from . import model, orbits
from .steady import ConvergenceError

__all__ = ["N_T", "PLANAR_RATIO", "CIRCLE_GAP", "AXIS_DEG", "VERDICT_FACTOR", "judge",
           "name_orbit", "sample_period",
           "refine", "refine_run"]

#: time samples per period of the refined orbit
N_T = 16
#: b / a below this: a beating orbit (a line)
PLANAR_RATIO = 1e-6
#: 1 - b / a below this: circular whirling
CIRCLE_GAP = 1e-6
#: axis within this many degrees of e_x (e_y): longitudinal (transverse) beating (as ``readout``)
AXIS_DEG = 10.0
#: relative floor of every error estimate (Newton's rounding floor on the amplitude, see above)
ROUNDING_FLOOR = 1e-8
#: a verdict (stable, unstable) needs the leading real part beyond this many times its error:
#: the difference of two resolutions estimates the error, it does not bound it
VERDICT_FACTOR = 2.0
#: Floquet exponents computed (those nearest 0: every one that can be unstable)
FLOQUET_K = 10

OBSERVABLES = ("radius_mean", "radius_min", "radius_max", "max_abs_x", "max_abs_y", "semi_major",
               "semi_minor", "eccentricity", "angle_deg", "frequency")


def name_orbit(obs: dict) -> tuple[str, int]:
    """(state, sense) of an orbit from its tip observables (``orbits.tip_observables``).

    >>> name_orbit({"semi_major": 0.1, "semi_minor": 0.03, "angle_deg": 5.0, "sense": -1})
    ('elliptical whirling', -1)
    >>> name_orbit({"semi_major": 0.1, "semi_minor": 1e-12, "angle_deg": 89.0, "sense": 0})
    ('transverse beating', 0)
    """
    a, b, phi = obs["semi_major"], obs["semi_minor"], obs["angle_deg"]
    ratio = b / a
    if ratio < PLANAR_RATIO:
        if abs(phi) <= AXIS_DEG:
            return vocab.LONGITUDINAL, 0
        if abs(abs(phi) - 90.0) <= AXIS_DEG:
            return vocab.TRANSVERSE, 0
        return vocab.BEATING, 0
    if ratio > 1 - CIRCLE_GAP:
        return vocab.CIRCULAR, int(obs["sense"])
    return vocab.ELLIPTICAL, int(obs["sense"])


def sample_period(u, ut, N, force, G, cfg, Omega, n_t=N_T):
    """(U, steps): n_t states of one more period 2 pi / Omega from (u, ut), the run's stepper.

    The step is the period over n_t m, m = ceil(steps_per_period / n_t) steps per sample: at
    least the run's own resolution in time (its step is (2 pi / omega) / steps_per_period).
    """
    from .runs import sample_states
    m = max(1, math.ceil(cfg.steps_per_period / n_t))
    h = 2 * math.pi / Omega / (n_t * m)
    states, _ = sample_states(u, ut, N, force, G, cfg, h, n_t * m, every=m)
    return states[:n_t], n_t * m


def _first_harmonic(U, N):
    n = N + 1
    X = np.stack([U[:, N], U[:, n + N]], axis=1)
    return np.fft.fft(X, axis=0)[1] / U.shape[0]


def _difference(key, x, y):
    # an axis angle is defined modulo 180 degrees (a line's two directions)
    return (x - y + 90.0) % 180.0 - 90.0 if key == "angle_deg" else x - y


def _err(x, dx):
    return max(abs(dx), ROUNDING_FLOOR * abs(x))


def _steady(N, force, G, c, planar, why):
    """The steady state and its stability (rightmost eigenvalue against its error)."""
    from .runs import linear_rate
    lin = linear_rate(N, force, G, c, planar=planar)
    lam, err = lin["lambda"], lin["error"]
    stab = judge(lam.real, err)
    tip = model.tip_position(lin["u"])
    return {"state": vocab.STEADY, "sense": 0, "converged": True, "stable": stab == "stable",
            "stability": stab, "method": "steady state by Newton, eigenvalues of its pencil",
            "reason": why, "lambda": lam, "lambda_error": err, "block": lin["block"],
            "tip_x": float(tip[0]), "tip_x_error": lin["tip_x_error"]}


def judge(rate: float, err: float) -> str:
    """'stable' / 'unstable' / 'neutral within error' of a leading real part and its error
    (beyond VERDICT_FACTOR times the error).

    >>> judge(-0.01, 0.001), judge(-0.00028, 0.00028), judge(0.03, 0.0006)
    ('stable', 'neutral within error', 'unstable')
    """
    if not math.isfinite(rate) or not math.isfinite(err):
        return "undetermined"
    if rate < -VERDICT_FACTOR * err:
        return "stable"
    if rate > VERDICT_FACTOR * err:
        return "unstable"
    return "neutral within error"


def _floquet(o, oc):
    fl, flc = orbits.floquet(o, k=FLOQUET_K), orbits.floquet(oc, k=FLOQUET_K)
    err = np.array([max(float(np.min(np.abs(flc.exponents - mu))) if flc.exponents.size
                        else float("inf"), ROUNDING_FLOOR * abs(mu)) for mu in fl.exponents])
    free = ~fl.trivial
    margin = float(err[free].max()) if free.any() else 0.0
    return fl, err, margin


def refine(u, ut, dF, G, N, c, force, Omega, amp_floor, cfg, n_t=N_T, check=True) -> dict:
    """The state the end (u, ut) of a run at (dF, G) is near (module docstring).

    force = Fc(N) + dF; Omega the run's measured angular frequency omega + nu; amp_floor the
    run's amplitude floor; cfg its ``runs.RunConfig`` (stepper, step policy, planar).  Returns a
    JSON-ready dict (complex numbers as complex): state, sense, name, converged, stable,
    stability, method, reason, cost (CPU s of each part), and for an orbit the observables at
    (N, n_t), their errors against (N + 4, n_t + 8), nu = Omega - omega, the Floquet exponents
    and multipliers with errors and trivial names; for the steady state its eigenvalue.
    """
    from .stability import threshold_G0
    planar = bool(cfg.planar)
    block = "in" if planar else "all"
    cost = {}
    t0 = time.process_time()
    U0, steps = sample_period(u, ut, N, force, G, cfg, Omega, n_t)
    cost["sample_period"] = time.process_time() - t0
    A = _first_harmonic(U0, N)
    modA = float(np.linalg.norm(A))
    base = {"dF": dF, "G": G, "c": c, "force": force, "start_amplitude": modA,
            "amp_floor": amp_floor, "start_Omega": Omega,
            "resolution": {"N": N, "n_t": n_t, "N_check": N + 4 if check else None,
                           "n_t_check": n_t + 8 if check else None, "sample_steps": steps}}

    def done(d):
        d = dict(base, **d)
        d["name"] = vocab.named(d["state"], d.get("sense", 0))
        d["cost"] = dict(cost, total=sum(cost.values()))
        return d
    if modA < amp_floor:
        t0 = time.process_time()
        d = _steady(N, force, G, c, planar, f"the last period's |A| = {modA:.2g} is below the "
                    f"amplitude floor {amp_floor:.2g}")
        cost["steady"] = time.process_time() - t0
        return done(d)
    t0 = time.process_time()
    try:
        o = orbits.solve_orbit(N, n_t, force, G, c, U0, Omega, block=block)
    except ConvergenceError as exc:
        cost["newton"] = time.process_time() - t0
        return done({"state": vocab.UNDETERMINED, "sense": 0, "converged": False, "stable": None,
                     "stability": "undetermined", "method": "orbit Newton from the run's last "
                     "period", "reason": f"no orbit: {exc} from the run's last period"})
    cost["newton"] = time.process_time() - t0
    obs = orbits.tip_observables(o)
    if obs["semi_major"] < amp_floor:
        t0 = time.process_time()
        d = _steady(N, force, G, c, planar, "Newton's orbit collapsed onto the steady state "
                    f"(semi-major axis {obs['semi_major']:.2g} below the amplitude floor)")
        cost["steady"] = time.process_time() - t0
        return done(d)
    state, sense = name_orbit(obs)
    omega = threshold_G0(N, c)[1]
    d = {"state": state, "sense": sense, "converged": True,
         "method": "orbit Newton (Fourier collocation in time, period unknown) from the run's "
                   "last period" + ("; the xz problem (a planar run): stability within the "
                                    "plane" if planar else ""),
         "newton_iterations": o.iterations,
         "observables": {k: obs[k] for k in OBSERVABLES}, "A": obs["A"], "X0": obs["X0"],
         "nu": o.Omega - omega, "full_model": {"Fc": force - dF, "omega": omega}}
    from .periodic import verdict
    t0 = time.process_time()
    if not check:
        fl = orbits.floquet(o, k=FLOQUET_K)
        err, margin = np.zeros(len(fl.exponents)), 0.0
        d.update(errors=None, nu_error=None, check=None)
        cost["floquet"] = time.process_time() - t0
        # without the check the exponents have no error estimate: the verdict's margin is 0
        stab = verdict(fl, 1e-9)
    else:
        Nc, ntc = N + 4, n_t + 8
        Fc_c, omega_c = threshold_G0(Nc, c)[:2]
        d["full_model"].update(Fc_check=Fc_c, omega_check=omega_c)
        Uc = orbits.resample_orbit(orbits.resample_space(o.U, N, Nc), ntc)
        try:
            oc = orbits.solve_orbit(Nc, ntc, Fc_c + dF, G, c, Uc, o.Omega, block=block)
        except ConvergenceError as exc:
            oc = None
            why = str(exc)
        cost["check"] = time.process_time() - t0
        t0 = time.process_time()
        if oc is None:
            fl = orbits.floquet(o, k=FLOQUET_K)
            err, margin = np.full(len(fl.exponents), np.inf), float("inf")
            d.update(errors=None, nu_error=None,
                     check={"converged": False, "reason": f"the check at N = {Nc}, n_t = "
                            f"{ntc} failed: {why}"})
        else:
            obs_c = orbits.tip_observables(oc)
            d["errors"] = {k: _err(obs[k], _difference(k, obs[k], obs_c[k]))
                           for k in OBSERVABLES}
            d["nu_error"] = _err(d["nu"], d["nu"] - (oc.Omega - omega_c))
            name_c = name_orbit(obs_c)
            d["check"] = {"converged": True, "state": vocab.named(*name_c),
                          "newton_iterations": oc.iterations}
            fl, err, margin = _floquet(o, oc)
            if name_c != (state, sense):
                d["reason_undetermined"] = (f"named {vocab.named(state, sense)} at N = {N} but "
                                            f"{vocab.named(*name_c)} at N = {Nc}")
        cost["floquet"] = time.process_time() - t0
        stab = verdict(fl, VERDICT_FACTOR * max(margin, 1e-9)) if math.isfinite(margin) \
            else "undetermined"
    d["floquet"] = {"exponents": [complex(m) for m in fl.exponents],
                    "exponent_errors": err.tolist(),
                    "multipliers": [complex(m) for m in fl.multipliers], "trivial": fl.names,
                    "leading": complex(fl.leading), "margin": margin, "stability": stab}
    d["stability"] = stab
    d["stable"] = stab == "stable"
    if "reason_undetermined" in d:
        d["state"], d["sense"] = vocab.UNDETERMINED, 0
        d["reason"] = d.pop("reason_undetermined")
    else:
        d["reason"] = (f"converged in {o.iterations} Newton iterations; named from the tip "
                       f"ellipse b/a = {obs['semi_minor'] / obs['semi_major']:.3g}, axis "
                       f"{obs['angle_deg']:.3g} deg")
    d["orbit"] = o
    return done(d)


def refine_run(result: dict, cfg, n_t=N_T, check=True) -> dict:
    """:func:`refine` of a ``runs.run(..., keep_orbit=True)`` result (any verdict, also
    "undetermined"); a run answered from the eigenvalues is refined to its steady state."""
    from .runs import own_scales
    dF, G, N, c = result["dF"], result["G"], cfg.N, cfg.c
    force = result["force"]
    if result.get("method") == "linear stability" or "orbit" not in result:
        t0 = time.process_time()
        d = _steady(N, force, G, c, bool(cfg.planar), "the run was answered from the "
                    "eigenvalues (no orbit to refine)")
        d.update(dF=dF, G=G, c=c, force=force, name=vocab.STEADY,
                 cost={"steady": time.process_time() - t0})
        d["cost"]["total"] = d["cost"]["steady"]
        return d
    orb = result["orbit"]
    u = np.asarray(orb["u_final"], float)
    ut = orb.get("ut_final")
    if ut is None:
        from .sweep import restart_state
        u, ut = restart_state(u, N, force, G, c)
    nu = result["verdict"]["nu"]
    omega = own_scales(N, c).omega
    Omega = omega + (nu if nu is not None and math.isfinite(nu) else 0.0)
    return refine(u, ut, dF, G, N, c, force, Omega, result["scales"]["amp_floor"], cfg,
                  n_t=n_t, check=check)
