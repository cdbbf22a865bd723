"""The full model's periodic states by kind, from its own modes: seeds at G = 0, continuation to G, error estimate.

Kinds (the paper's states, Secs. 4-5), each an orbit of ``orbits`` at force Fc + dF (Fc the full
model's own Hopf point at the orbit's N, ``stability.threshold_G0``):

* ``whirling``      circular whirling at G = 0: a rotating wave (``whirling.whirling_state``), its
                    radius fitted to the force by the secant method in rho^2, then sampled in time;
* ``beating``       planar beating at G = 0 in the xz plane (``beating.beating_orbit``, amplitude
                    fitted to the force the same way), solved in the in-plane block;
* ``longitudinal``  beating in the shear plane at G >= 0: the ``beating`` seed continued in G,
                    in-plane block (the xz plane is invariant, eq. (amplitude shear) with A_y = 0);
* ``transverse``    beating normal to the shear plane, G > 0: the beating seed turned by a quarter
                    turn plus the steady deflection, continued in G in the whole space;
* ``elliptical``    elliptical whirling, G >= 0: the ``whirling`` seed continued in G.

Nothing of the pipeline is used: the seeds come from the discretised model's own neutral modes and
small-amplitude orbits (the force's dependence on the squared amplitude is fitted, not predicted).
Continuation in G is natural (secant predictor, step halved on failure); pseudo-arclength
continuation of whole branches with their special points is ``branches``.

Error estimate (:func:`orbit_report`): the orbit is recomputed at a second resolution (N + 4
and n_t + 8, from its own seed and continuation: the rounding floor of the amplitude is part of
what it measures), and every observable's error is the difference; the Floquet exponents the
same way.
"""
from __future__ import annotations

import math

import numpy as np

from . import model, orbits
from .normalform import critical_modes, rotate_quarter
from .stability import threshold_G0
from .steady import ConvergenceError, steady_state
from .whirling import whirling_state

__all__ = ["KINDS", "seed", "rotating_seed", "in_space", "orbit_at", "orbit_report", "verdict"]

KINDS = ("whirling", "beating", "elliptical", "transverse", "longitudinal")
BLOCK = {"whirling": "all", "beating": "in", "elliptical": "all", "transverse": "all",
         "longitudinal": "in"}
#: small amplitude at which the force's curvature d(force)/d(amplitude^2) is first measured
PROBE = 0.02


def _probe_then_target(solve_at, dF, probe=PROBE):
    """Amplitude a with force(a) = Fc + dF: one orbit at the probe amplitude gives the curvature
    d1 = (force - Fc) / a^2, the orbit at a = sqrt(dF / d1) is the guess for the fixed-force
    solve.  solve_at(a, guess) -> (force - Fc, orbit-like)."""
    f_probe, sol = solve_at(probe, None)
    d1 = f_probe / probe**2
    if not d1 > 0:
        raise ConvergenceError(f"no orbit at dF = {dF:g} > 0: the force falls with the amplitude "
                               f"(subcritical, d force / d a^2 = {d1:.3g})")
    return solve_at(math.sqrt(dF / d1), sol)[1]


def rotating_seed(dF, N, c, own=None):
    """Circular whirling (u, Omega signed, force) at force Fc + dF, G = 0, from the own modes."""
    Fc, omega = own if own is not None else threshold_G0(N, c)[:2]
    modes = critical_modes(N, Fc, c)

    def solve_at(rho, _guess):
        u, Om, F = whirling_state(N, rho, c, Fc, omega, modes)
        return F - Fc, (u, Om)
    u, Om = _probe_then_target(solve_at, dF)
    u, Om = orbits.rotating_wave(N, Fc + dF, c, u, Om)
    return u, Om, Fc + dF


def seed(kind, dF, N, n_t, c, own=None):
    """The G = 0 orbit the branch of ``kind`` starts from (module docstring), at force Fc + dF."""
    if kind not in KINDS:
        raise ValueError(f"unknown kind {kind!r} (one of {', '.join(KINDS)})")
    if not dF > 0:
        raise ValueError(f"periodic states need dF > 0 (the straight state is stable at dF = {dF:g})")
    Fc, omega = own if own is not None else threshold_G0(N, c)[:2]
    if kind in ("whirling", "elliptical"):
        u, Om, F = rotating_seed(dF, N, c, (Fc, omega))
        U, Omega = orbits.sample_rotating(u, Om, n_t)
        return orbits.solve_orbit(N, n_t, F, 0.0, c, U, Omega, block="all")
    # planar beating in the xz plane: the linear x-mode, then orbits of fixed tip amplitude
    u0, _, _, _, qx, _, _ = critical_modes(N, Fc, c)
    tau = 2 * np.pi * np.arange(n_t) / n_t
    w = orbits.tip_functional(N, n_t, "in")

    def solve_at(a, guess):
        if guess is None:
            U = np.array([u0 + a * 2 * np.real(qx * np.exp(1j * t)) for t in tau])
            Om, F = omega, Fc
        else:
            scale = a / (w @ guess.U[:, model.block_indices(N, "in")].reshape(-1))
            U = u0 + scale * (guess.U - u0)
            Om, F = guess.Omega, guess.force
        o = orbits.solve_orbit(N, n_t, F, 0.0, c, U, Om, block="in", amplitude=(w, a))
        return o.force - Fc, o
    o = _probe_then_target(solve_at, dF)
    return orbits.solve_orbit(N, n_t, Fc + dF, 0.0, c, o.U, o.Omega, block="in")


def _transverse_guess(orbit, G):
    """The planar beating turned into the yz plane, plus the steady deflection at G."""
    base = model.straight_state(orbit.N, orbit.force)
    us = steady_state(orbit.N, orbit.force, G, orbit.c)
    U = np.array([base + rotate_quarter(u - base) + (us - base) for u in orbit.U])
    return U


def orbit_at(kind, dF, G, N=24, n_t=16, c=0.5, start=None, h0=None, h_min=1e-4, progress=None):
    """The orbit of ``kind`` at (dF, G): the G = 0 seed continued in G (module docstring).

    ``start``: an orbit at the same kind, N, n_t and force, at some G_0 <= G, to continue from.
    Returns the converged :class:`orbits.Orbit`; raises ConvergenceError when the step falls
    below h_min (the branch ends or turns back before G: ``branches`` follows it through folds).
    """
    if kind in ("whirling", "beating") and G != 0:
        raise ValueError(f"{kind} is a G = 0 state; at G > 0 use "
                         f"{'elliptical' if kind == 'whirling' else 'longitudinal or transverse'}")
    if G < 0:
        raise ValueError(f"need G >= 0, got {G:g}")
    if kind == "transverse" and G == 0:
        raise ValueError("transverse beating is a G > 0 state (at G = 0: kind beating)")
    o = start if start is not None else seed(kind, dF, N, n_t, c)
    block = BLOCK[kind]
    g0, prev = o.G, None
    h = h0 if h0 is not None else max(G / 8, 1e-3)
    first_transverse = kind == "transverse" and o.G == 0
    while g0 < G:
        g1 = min(G, g0 + h)
        if first_transverse:
            U = _transverse_guess(o, g1)
            Om = o.Omega
        elif prev is not None:
            w = (g1 - g0) / (g0 - prev.G)
            U = o.U + w * (o.U - prev.U)
            Om = o.Omega + w * (o.Omega - prev.Omega)
        else:
            U, Om = o.U, o.Omega
        try:
            o1 = orbits.solve_orbit(N, n_t, o.force, g1, c, U, Om, block=block)
        except ConvergenceError:
            h /= 2
            if h < h_min:
                raise ConvergenceError(f"{kind}: continuation in G stalled at G = {g0:.6g} "
                                       f"(step below {h_min:g})")
            continue
        if first_transverse:
            first_transverse = False
            prev = None
        else:
            prev = o
        o, g0 = o1, g1
        if progress is not None:
            progress(g0, G)
        if o1.iterations <= 4:
            h *= 1.5
    return o


def _observables(o):
    ob = orbits.tip_observables(o)
    return {k: ob[k] for k in ("radius_mean", "radius_min", "radius_max", "max_abs_x",
                               "max_abs_y", "semi_major", "semi_minor", "eccentricity",
                               "angle_deg", "frequency")}, ob


def verdict(fl, err):
    """'stable' / 'unstable' / 'neutral within error' from the non-trivial exponents and their error."""
    lead = fl.leading
    if not np.isfinite(lead.real):
        return "undetermined"
    if lead.real < -err:
        return "stable"
    if lead.real > err:
        return "unstable"
    return "neutral within error"


#: an exponent farther than this (relative to 1 + |mu|) from every exponent of the check is the
#: discretisation's, not the orbit's (a Hill truncation artefact): reported apart, not judged on
UNRESOLVED = 1e-3


def _floquet_pair(o, oc, k):
    """Floquet of an orbit and of its check, each exponent's error the distance to the check's;
    exponents without a counterpart at the check (:data:`UNRESOLVED`) are set apart."""
    fl, flc = orbits.floquet(o, k=k), orbits.floquet(oc, k=k)
    err = np.array([float(np.min(np.abs(flc.exponents - mu))) if flc.exponents.size
                    else float("inf") for mu in fl.exponents])
    ok = fl.trivial | (err <= UNRESOLVED * (1 + np.abs(fl.exponents)))
    dropped = [complex(m) for m in fl.exponents[~ok]]
    fl = orbits.Floquet(fl.exponents[ok], fl.multipliers[ok], fl.trivial[ok],
                        [n for n, keep in zip(fl.names, ok) if keep], unresolved=dropped,
                        searched=fl.searched)
    err = err[ok]
    free = ~fl.trivial
    margin = float(err[free].max()) if free.any() else 0.0
    return fl, err, margin


def _floquet_json(fl, err, margin):
    return {"exponents": [complex(m) for m in fl.exponents], "exponent_errors": err.tolist(),
            "multipliers": [complex(m) for m in fl.multipliers], "trivial": fl.names,
            "leading": complex(fl.leading), "margin": margin,
            "unresolved": fl.unresolved,
            "searched": [{"shift": complex(a), "radius": r} for a, r in fl.searched],
            "stability": verdict(fl, max(margin, 1e-9))}


def in_space(o):
    """The same orbit seen in the whole space (its perturbations may leave the xz plane)."""
    return orbits.Orbit(o.N, o.n_t, o.force, o.G, o.c, "all", o.U, o.Omega, o.iterations, o.step)


def _whirling_level(dF, N, c, own):
    """Circular whirling from the rotating-frame problem (exact in time): the orbit sampled at 8
    points and its Floquet exponents from the rotating frame's eigenvalues."""
    u, Om, F = rotating_seed(dF, N, c, own)
    fl = orbits.rotating_floquet(N, F, c, u, Om)
    U, Omega = orbits.sample_rotating(u, Om, 8)
    return orbits.Orbit(N, 8, F, 0.0, c, "all", U, Omega), fl


#: relative agreement of the main observables between two resolutions at which the ladder stops
LADDER_TOL = 1e-8
#: (N, n_t) steps of the ladder and how many rungs it may climb
LADDER_STEP, LADDER_RUNGS = (4, 8), 3


def _worst(obs, obs_c):
    keys = ("semi_major", "max_abs_x", "frequency")
    return max(abs(obs[k] - obs_c[k]) / abs(obs[k]) for k in keys if obs[k])


def orbit_report(kind, dF, G, N=24, n_t=16, c=0.5, N_check=None, n_t_check=None, k=10,
                 progress=None, tol=LADDER_TOL):
    """The orbit of ``kind`` at (dF, G) with Floquet multipliers, each number with an error estimate.

    The resolution is raised until the answer is stable: the orbit at (N, n_t) is compared with
    (N_check, n_t_check) (defaults N + 4, n_t + 8), and while the main observables (semi-major
    axis, max |x_tip|, frequency) differ by more than ``tol`` relative, both are raised by
    (4, 8), at most LADDER_RUNGS times.  Returns a JSON-ready dict: the observables of the last
    pair's first orbit and their differences from its second (the error estimate), the ladder,
    the Floquet exponents and multipliers in the whole space (and, for the planar kinds,
    within the xz plane), which are trivial (symmetry), the stability verdicts with their
    margins, and the own Fc, omega of each resolution.  Circular whirling is solved in the
    rotating frame (exact in time: n_t plays no part).
    """
    N_check = N + LADDER_STEP[0] if N_check is None else N_check
    n_t_check = n_t + LADDER_STEP[1] if n_t_check is None else n_t_check
    if kind == "whirling" and G != 0:
        raise ValueError("whirling is a G = 0 state; at G > 0 use elliptical")
    levels = {}            # (N, n_t) -> (orbit, own Fc and omega, rotating-frame Floquet or None)

    def level(n, m, progress=None):
        # each resolution is solved once: a rung's check is the next rung's orbit.  The check
        # is computed from its own seed, not from the coarser orbit re-interpolated: the
        # amplitude is fixed only weakly (slow saturation against stiff bending), so a check
        # started inside that orbit's rounding valley would understate the error
        key = (n, None if kind == "whirling" else m)
        if key not in levels:
            own_n = threshold_G0(n, c)[:2]
            if kind == "whirling":
                o_n, fl_n = _whirling_level(dF, n, c, own_n)
                levels[key] = (o_n, own_n, fl_n)
            else:
                levels[key] = (orbit_at(kind, dF, G, n, m, c, progress=progress), own_n, None)
        return levels[key]

    ladder = []
    for rung in range(LADDER_RUNGS + 1):
        o, own, fl_o = level(N, n_t, progress)
        oc, own_c, fl_c = level(N_check, n_t_check)
        obs, full = _observables(o)
        obs_c, _ = _observables(oc)
        worst = _worst(obs, obs_c)
        ladder.append({"N": N, "n_t": None if kind == "whirling" else n_t, "N_check": N_check,
                       "n_t_check": None if kind == "whirling" else n_t_check,
                       "relative_difference": worst})
        if worst <= tol or rung == LADDER_RUNGS:
            break
        N, n_t = N_check, n_t_check
        N_check, n_t_check = N + LADDER_STEP[0], n_t + LADDER_STEP[1]
    planar = {}
    if kind == "whirling":
        err_w = np.array([float(np.min(np.abs(fl_c.exponents - mu))) for mu in fl_o.exponents])
        free = ~fl_o.trivial
        fl3 = (fl_o, err_w, float(err_w[free].max()) if free.any() else 0.0)
        n_t = n_t_check = None
    elif o.block == "in":
        planar = _floquet_json(*_floquet_pair(o, oc, k))
        fl3 = _floquet_pair(in_space(o), in_space(oc), k)
    else:
        fl3 = _floquet_pair(o, oc, k)
    err = {key: abs(obs[key] - obs_c[key]) for key in obs}
    floq = _floquet_json(*fl3)
    return {
        "kind": kind, "dF": dF, "G": G, "c": c, "force": o.force,
        "full_model": {"Fc": own[0], "omega": own[1], "Fc_check": own_c[0]},
        "resolution": {"N": N, "n_t": n_t, "N_check": N_check, "n_t_check": n_t_check,
                       "newton_iterations": o.iterations, "ladder": ladder,
                       "converged": ladder[-1]["relative_difference"] <= tol, "tol": tol},
        "observables": obs, "errors": err,
        "nu": o.Omega - own[1], "nu_error": abs((o.Omega - own[1]) - (oc.Omega - own_c[1])),
        "A": full["A"], "X0": full["X0"],
        "floquet": floq, "floquet_in_plane": planar or None,
        "stability": floq["stability"],
        "stability_in_plane": planar.get("stability") if planar else None,
        "orbit": o,
    }
