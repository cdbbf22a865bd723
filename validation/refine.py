"""Resolving the validity map's undetermined and failed points by Newton's method: a run's end refined, or continuation from a neighbour.

A point of the map data (``validation.validity.map_data``) whose run did not settle by t_end, or
failed, is resolved at the run's own resolution N and drag c (the full model's own Fc(N)):

1. from its run's final state, where the map entry or a sweep record of the same point and
   configuration (``--records DIR``, ``fullmodel.sweep.load_records``) has one: the run's end
   refined (``fullmodel.refine.refine``: one more period, orbit Newton or the steady state,
   Floquet stability, error estimate at N + 4, n_t + 8);
2. by continuation from a neighbour: for every state its settled (or already resolved) grid
   neighbours ended in (same dF with the nearest G on either side, same G with the nearest dF on
   either side), that state at this point: a periodic state of the neighbour's kind continued in
   G from its G = 0 seed (``fullmodel.periodic.orbit_report``, through the neighbour's G; its
   error estimate from an independent second resolution), or the steady state with its
   eigenvalues (``fullmodel.runs.linear_rate``).

Every candidate is named from its own converged orbit (``fullmodel.refine.name_orbit``: an
elliptical branch continued past its end can arrive on transverse beating) and judged stable
against its error (``fullmodel.refine.judge``: beyond twice it).  The point is resolved to the
state of the stable candidates when they agree on one state; with none stable, or stable
candidates of different states (more than one attractor), it stays undetermined and the entry
says why.  The result is the entry's
``refined`` field (:data:`MEANING`); the rest of the entry (the run's own verdict) is kept.
"""
from __future__ import annotations

import math
import time

import numpy as np

from problem import states as vocab

from . import validity as _validity
from .validity import _round, _round_to

__all__ = ["MEANING", "open_points", "neighbours", "candidate_states", "resolve", "refine_map"]

#: the ``refined`` field's meaning in the map data
MEANING = _validity.MEANING["refined"]

#: the periodic kind (``fullmodel.periodic.KINDS``) that continues a state to G > 0
KIND_OF = {vocab.ELLIPTICAL: "elliptical", vocab.CIRCULAR: "elliptical",
           vocab.TRANSVERSE: "transverse", vocab.LONGITUDINAL: "longitudinal",
           vocab.BEATING: "longitudinal"}
STEADY = "steady"
N_T = 16
#: what a candidate's computation may fail with (Newton's ConvergenceError is a RuntimeError;
#: a kind that does not exist at this G a ValueError); recorded in the candidate
FAILURES = (RuntimeError, ValueError, ArithmeticError, np.linalg.LinAlgError)


def open_points(runs) -> list:
    """The entries to resolve: failed, or not settled (undetermined)."""
    return [e for e in runs if e.get("failed") or not e.get("settled")]


def _state_of(e):
    """The state a map entry stands for: its settled verdict, else a resolved refined state."""
    if (not e.get("failed") and e.get("settled")
            and e.get("state") not in (None, vocab.UNDETERMINED)):
        return e["state"]
    ref = e.get("refined") or {}
    if ref.get("state") not in (None, vocab.UNDETERMINED):
        return ref["state"]
    return None


def neighbours(entry, runs) -> list:
    """The grid neighbours with a state: same dF, nearest G below and above; same G, nearest dF
    below and above (nearest first)."""
    out = []
    for along, fixed in (("G", "dF"), ("dF", "G")):
        line = [e for e in runs if e[fixed] == entry[fixed] and e[along] != entry[along]
                and _state_of(e) is not None]
        below = [e for e in line if e[along] < entry[along]]
        above = [e for e in line if e[along] > entry[along]]
        if below:
            out.append(max(below, key=lambda e: e[along]))
        if above:
            out.append(min(above, key=lambda e: e[along]))
    scale = {"dF": lambda e: abs(math.log(e["dF"] / entry["dF"])) if e["dF"] > 0 < entry["dF"]
             else abs(e["dF"] - entry["dF"]), "G": lambda e: abs(e["G"] - entry["G"])}
    return sorted(out, key=lambda e: scale["dF"](e) + scale["G"](e) / max(entry["G"], 1.0))


def candidate_states(entry, runs) -> list:
    """[(kind, [neighbour (dF, G), ...])]: the states to continue to this point (``STEADY`` or a
    ``fullmodel.periodic`` kind), in the order of the nearest neighbour that has them."""
    kinds = {}
    for e in neighbours(entry, runs):
        s = _state_of(e)
        kind = STEADY if s == vocab.STEADY else KIND_OF.get(s)
        if kind is None:
            continue
        if kind == "transverse" and entry["G"] == 0:
            kind = None
        if entry["G"] == 0 and kind == "elliptical":
            kind = "whirling"
        if kind == "longitudinal" and entry["G"] == 0:
            kind = "beating"
        if kind is not None:
            kinds.setdefault(kind, []).append({"dF": e["dF"], "G": e["G"], "state": s})
    return list(kinds.items())


def _steady_candidate(dF, G, N, c):
    from fullmodel.refine import judge
    from fullmodel.runs import linear_rate, own_scales
    lin = linear_rate(N, own_scales(N, c).Fc + dF, G, c)
    lam, err = lin["lambda"], lin["error"]
    stab = judge(lam.real, err)
    return {"state": vocab.STEADY, "stability": stab,
            "leading": _round_to(lam.real, err), "leading_error": _round(err, 1),
            "method": "steady state by Newton, rightmost eigenvalue of its pencil (error: the "
                      "companion resolution's)"}


def _orbit_candidate(kind, dF, G, N, n_t, c):
    from fullmodel import orbits, periodic
    from fullmodel.refine import judge, name_orbit
    # at the point's own N (its run's, and the steady candidate's): the resolution ladder of
    # orbit_report is not climbed (tol = inf), the check at N + 4, n_t + 8 is the error estimate
    r = periodic.orbit_report(kind, dF, G, N=N, n_t=n_t, c=c, tol=math.inf)
    obs = orbits.tip_observables(r["orbit"])
    state, sense = name_orbit(obs)
    fl = r["floquet"]
    lead = complex(fl["leading"]).real
    return {"state": state, "sense": sense, "stability": judge(lead, fl["margin"]),
            "leading": _round_to(lead, fl["margin"]), "leading_error": _round(fl["margin"], 1),
            "semi_major": _round_to(r["observables"]["semi_major"], r["errors"]["semi_major"]),
            "N": r["resolution"]["N"], "n_t": r["resolution"]["n_t"],
            "method": f"periodic orbit '{kind}' by Newton, continued in G from its G = 0 seed "
                      f"(error estimate: N + 4, n_t + 8 from its own seed)"}


def _from_final_state(entry, u, ut, c, n_t, record):
    """fullmodel.refine.refine of a run's final state (u, ut or None) with the record's scales."""
    from fullmodel import refine as fr
    from fullmodel import runs as fm
    from fullmodel.sweep import restart_state
    res = record["result"]
    cfg = fm.RunConfig(**res["config"])
    N = cfg.N
    force = res["force"]
    if ut is None:
        u, ut = restart_state(np.asarray(u, float), N, force, entry["G"], cfg.c)
    nu = res["verdict"].get("nu")
    omega = fm.own_scales(N, cfg.c).omega
    Omega = omega + (nu if nu is not None and math.isfinite(nu) else 0.0)
    d = fr.refine(np.asarray(u, float), np.asarray(ut, float), entry["dF"], entry["G"], N,
                  cfg.c, force, Omega, res["scales"]["amp_floor"], cfg, n_t=n_t)
    out = {"state": d["state"], "sense": d.get("sense", 0), "stability": d["stability"],
           "method": "the run's final state refined: " + d["method"], "reason": d["reason"]}
    if "lambda" in d:
        out.update(leading=_round_to(complex(d["lambda"]).real, d["lambda_error"]),
                   leading_error=_round(d["lambda_error"], 1))
    elif d.get("floquet"):
        m = d["floquet"]["margin"]
        out.update(leading=_round_to(complex(d["floquet"]["leading"]).real, m),
                   leading_error=_round(m, 1))
    return out


def _record_for(entry, records):
    """A sweep record of this point and configuration with a final state, or None."""
    keys = ("N", "steps_per_period", "t_end", "settle_tol")
    for rec in records or ():
        res = rec.get("result", {})
        cfg = res.get("config", {})
        if (res.get("dF") == entry["dF"] and res.get("G") == entry["G"]
                and all(cfg.get(k) == entry.get(k) for k in keys)
                and res.get("final_state") is not None):
            return rec
    return None


def resolve(entry, runs, records=(), c=0.5, n_t=N_T, progress=None) -> dict:
    """The ``refined`` field of one open map entry (module docstring)."""
    N = entry.get("N") or 12
    t0 = time.process_time()
    cands = []
    how = []
    rec = _record_for(entry, records)
    if rec is not None:
        u = rec["result"]["final_state"]
        try:
            cands.append(dict(_from_final_state(entry, u, None, c, n_t, rec), kind="run end"))
        except FAILURES as exc:               # recorded, never guessed
            cands.append({"kind": "run end", "state": None, "stability": "failed",
                          "reason": f"{type(exc).__name__}: {exc}"})
        how.append("run's final state")
    for kind, near in candidate_states(entry, runs):
        if progress is not None:
            progress(f"dF = {entry['dF']:g}, G = {entry['G']:g}: {kind}")
        try:
            if kind == STEADY:
                cand = _steady_candidate(entry["dF"], entry["G"], N, c)
            else:
                cand = _orbit_candidate(kind, entry["dF"], entry["G"], N, n_t, c)
        except FAILURES as exc:               # e.g. a branch that does not reach G
            cand = {"state": None, "stability": "failed",
                    "reason": f"{type(exc).__name__}: {exc}".split("\n")[0]}
        cands.append(dict(cand, kind=kind, neighbours=near))
        how.append(f"continuation of {kind}")
    stable = [x for x in cands if x.get("stability") == "stable" and x.get("state")]
    states = sorted({x["state"] for x in stable})
    out = {"N": N, "n_t": n_t, "candidates": cands,
           "from": [x["neighbours"] for x in cands if "neighbours" in x] or None}
    if len(states) == 1:
        first = next(x for x in stable if x["state"] == states[0])
        out.update(state=states[0], stable=True, method=first["method"],
                   reason=f"the one stable state among {len(cands)} candidate(s)")
    elif not states:
        out.update(state=vocab.UNDETERMINED, stable=None,
                   method="; ".join(how) or "no candidate (no neighbour with a state)",
                   reason="no candidate is stable: " + ", ".join(
                       f"{x['kind']} -> {x.get('state')} {x.get('stability')}" for x in cands)
                   if cands else "no neighbour with a state and no final state")
    else:
        out.update(state=vocab.UNDETERMINED, stable=None, multistable=states,
                   method="; ".join(how),
                   reason="several stable states (the run's start decides): "
                          + ", ".join(states))
    out["cost_cpu_s"] = _round(time.process_time() - t0, 2)
    return out


def refine_map(doc: dict, records=(), c=None, n_t=N_T, redo=False, progress=None):
    """The map data with every open point resolved (:func:`resolve`) in its ``refined`` field;
    returns (new document, [(dF, G, state), ...] of the points resolved)."""
    from fullmodel.setup import DRAG_C
    c = DRAG_C if c is None else c
    runs = [dict(e) for e in doc["runs"]]
    done = []
    for e in open_points(runs):
        if e.get("refined") and not redo:
            continue
        e["refined"] = resolve(e, runs, records, c=c, n_t=n_t, progress=progress)
        done.append((e["dF"], e["G"], e["refined"]["state"]))
    meaning = dict(doc.get("meaning", {}), refined=MEANING)
    return dict(doc, runs=runs, meaning=meaning), done
