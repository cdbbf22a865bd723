"""The validity map's data: full-model sweep records beside the pipeline's predictions.

For each point of a sweep (``fullmodel.sweep``: run records, computed on the full model's own
numbers) the pipeline predicts the state (:mod:`validation.predict`), and the map records
  - the amplitude error: |a_AE - a| / a, a the semi-major axis of the tip ellipse (the radius
    for circular whirling, half the stroke for beating);
  - the frequency error: |nu_AE - nu| / |nu| (nu the shift from omega);
  - the state: whether the full model's verdict is the predicted state.
A point enters an error panel only if it settled into an oscillation and its error passed the
resolution check (``fullmodel.sweep.resolution_check``, with the reference values this stage
puts into the point's parameters: :func:`validation.sweep.with_reference`).  The map data
(:func:`map_data`, schema :data:`fullmodel.validity.MAP_SCHEMA`) also carries the amplitude
equation's thresholds, so that ``fullmodel figures`` draws the map from the file alone.
"""
from __future__ import annotations

import math

from fullmodel import validity as fv

from . import compare, predict


def _round(x, digits):
    """x to ``digits`` significant digits (None for None or a non-finite value)."""
    if x is None or not math.isfinite(x):
        return None
    if x == 0:
        return 0.0
    return float(f"{x:.{digits - 1}e}")


def _round_to(x, err):
    """x rounded to the decade of its error estimate err (two digits if err is 0 or unknown)."""
    if x is None or not math.isfinite(x):
        return None
    if err is None or not math.isfinite(err) or err <= 0 or x == 0:
        return _round(x, 2)
    keep = max(1, int(math.floor(math.log10(abs(x)))) - int(math.floor(math.log10(err))) + 1)
    return _round(x, keep)


def map_entry(rec: dict, c) -> dict:
    """One run of the map data from a sweep record and the pipeline's coefficients ``c``."""
    r = compare.attach(rec["result"], c)
    v, p = r["verdict"], r["prediction"]
    cfg = r["config"]
    chk = r.get("resolution_check")
    e = compare.errors(r)
    entry = {"dF": r["dF"], "G": r["G"], "code_hash": rec.get("code_hash"),
             "start": r.get("start", {"kind": cfg.get("start")}),
             "N": cfg["N"], "steps_per_period": cfg["steps_per_period"], "t_end": cfg["t_end"],
             "settle_tol": cfg["settle_tol"], "t_final": _round(r["t_final"], 3),
             "method": r.get("method"),
             "state": v["state"], "settled": bool(v["settled"]), "predicted": p["state"],
             "failed": None}
    plotted = {"amplitude": None, "frequency": None}
    if chk is not None:
        levels = chk["levels"]
        last = levels[-1]
        for key in plotted:
            if chk["stable"].get(key):
                plotted[key] = _round(last[key], 2)
        da = abs(levels[-1]["semi_major"] - levels[-2]["semi_major"]) if len(levels) > 1 else None
        dn = abs(levels[-1]["nu"] - levels[-2]["nu"]) if len(levels) > 1 else None
        entry["semi_major"] = {"value": _round_to(last["semi_major"], da), "change": _round(da, 1)}
        entry["nu"] = {"value": _round_to(last["nu"], dn), "change": _round(dn, 1)}
        entry["resolution_check"] = {
            "tol": chk["tol"], "stable": chk["stable"], "reason": chk.get("reason"),
            "levels": [{"N": lv["N"], "steps_per_period": lv["steps_per_period"],
                        "state": lv["state"], "settled": lv["settled"],
                        "amplitude": _round(lv["amplitude"], 3),
                        "frequency": _round(lv["frequency"], 3)} for lv in levels]}
    else:
        entry["resolution_check"] = None
        entry["unchecked_errors"] = {k: _round(e[k], 2) for k in ("amplitude", "frequency")}
    entry["errors"] = plotted
    return entry


def failed_entry(rec: dict) -> dict:
    """One failed run of the map data from a ``failed_*`` record (params and error)."""
    p = rec["params"]
    cfg = p.get("config", {})
    start = ({"kind": "continuation", "from": {k: p["continue_from"][k] for k in ("dF", "G")}}
             if "continue_from" in p
             else {"kind": cfg.get("start")})
    if "retry_of" in p:
        start["retry_of"] = p["retry_of"]
    return {"dF": p["dF"], "G": p["G"], "code_hash": rec.get("code_hash"), "start": start,
            "N": cfg.get("N"), "steps_per_period": cfg.get("steps_per_period"),
            "t_end": cfg.get("t_end"), "settle_tol": cfg.get("settle_tol"),
            "state": None, "settled": False, "predicted": None, "failed": rec.get("error"),
            "errors": {"amplitude": None, "frequency": None}, "resolution_check": None}


MEANING = {
    "runs": "full-model runs over (dF, G), one per point",
    "start": "how the run began: generic (a small perturbation of the steady state), "
             "prediction (the amplitude equation's state), or continuation from the final "
             "state of the neighbouring run 'from'; retry_of: the point's own start retried at "
             "1.5 times the steps per period given there; own_start_failed: why the point's own "
             "start gave no result",
    "state": "the full model's verdict (undetermined: not settled by t_end); predicted: the "
             "amplitude equation's state at the same (dF, G), from " + compare.SOURCE,
    "errors": "relative errors of the amplitude equation's semi-major axis of the tip ellipse "
              "(amplitude) and frequency shift nu (frequency), from the finest level of the "
              "resolution check, 2 significant digits; null where the run has no error to plot "
              "or it is not stable to tol",
    "resolution_check": "levels of N and steps per period, each from the previous one's final "
                        "state, errors to 3 digits; stable: the last two levels agree to tol "
                        "(relative)",
    "semi_major, nu": "full-model values at the finest level, rounded to the decade of "
                      "'change' (difference from the previous level)",
    "unchecked_errors": "errors of a run without a resolution check (not plotted)",
    "failed": "the error of a run that gave no result",
    "thresholds": "the amplitude equation's thresholds as dF / G^2 (dynamics.closed_forms): W "
                  "eq. (threshold W), par and perp eqs. (thresholds); drawn on the map",
    "refined": "for an undetermined or failed point: the state Newton's method resolves it to "
               "(python -m validation refine-map, validation.refine): state (undetermined when "
               "no candidate is stable or several stable states differ), stable, method (the "
               "run's final state refined, or continuation of a neighbour's state), from (the "
               "neighbours), candidates (each with its stability, the leading non-trivial "
               "Floquet exponent or eigenvalue and its error), N and n_t, cost in CPU s"}


def _rank(e):
    """Which run stands for a point: its own start, a finer retry, a continuation."""
    return (2 if e.get("failed") else
            1 if e["start"].get("kind") == "continuation" or "retry_of" in e["start"] else 0)


def map_data(records, failed=(), c=None) -> dict:
    """The map data of sweep records (``fullmodel.sweep.load_records``) and failed records
    (``load_records(..., failed=True)``) beside the pipeline's predictions (``c``: its
    coefficients, default ``dynamics.coefficients.load()``): {"schema", "meaning",
    "thresholds", "runs": [...]} (JSON-able), one entry per (dF, G), sorted by (dF, G).

    A point whose own start failed and that was computed by continuation from a neighbour
    (params ``continue_from``) has the continuation's entry, with ``start.own_start_failed``
    the error of its own start; a point with no result has a failed entry.
    """
    c = predict.load() if c is None else c
    by_point, own_failure = {}, {}
    for f in failed:
        e = failed_entry(f)
        if e["start"]["kind"] != "continuation":
            own_failure[(e["dF"], e["G"])] = e["failed"]
        prev = by_point.get((e["dF"], e["G"]))
        if prev is None or e["start"]["kind"] == "continuation":
            by_point[(e["dF"], e["G"])] = e
    for key, e in by_point.items():
        if e["start"]["kind"] == "continuation" and key in own_failure:
            e["start"] = dict(e["start"], own_start_failed=own_failure[key])
    for rec in records:
        e = map_entry(rec, c)
        key = (e["dF"], e["G"])
        if _rank(e) > 0 and key in own_failure:
            e["start"] = dict(e["start"], own_start_failed=own_failure[key])
        if key not in by_point or _rank(e) < _rank(by_point[key]) or (
                _rank(e) == _rank(by_point[key]) == 1 and "retry_of" in e["start"]):
            by_point[key] = e
    runs = sorted(by_point.values(), key=lambda e: (e["dF"], e["G"]))
    return {"schema": fv.MAP_SCHEMA, "meaning": dict(MEANING),
            "thresholds": predict.thresholds(c), "runs": runs}


def convert(doc: dict, c=None) -> tuple[dict, list]:
    """Map data of schema 2 (predictions by the full model's own transcription of the amplitude
    equation) as schema :data:`fullmodel.validity.MAP_SCHEMA`: each point's predicted state
    from the pipeline (:func:`validation.predict.predicted_state`, at the point's (dF, G), the
    sense +1 of the generic start, 3D), the thresholds added, the meanings updated.

    The recorded errors are kept: they are differences from the transcription's semi-major axis
    and nu, which agree with the pipeline's to ~1e-8 relative, far below their 2-3 printed
    digits; the map data keeps the full model's values only rounded, so they cannot be
    recomputed from the file.  Returns (new document, [changes]): each change a point whose
    predicted state differs, {"dF", "G", "was", "now"}.
    """
    if doc.get("schema") == fv.MAP_SCHEMA:
        return doc, []
    if doc.get("schema") != 2:
        raise ValueError(f"map data of schema {doc.get('schema')!r}: convert knows schema 2")
    c = predict.load() if c is None else c
    changes, runs = [], []
    for e in doc["runs"]:
        e = dict(e)
        if e.get("predicted") is not None:
            now = predict.predicted_state(c, e["dF"], e["G"], sense=1, planar=False)["state"]
            if now != e["predicted"]:
                changes.append({"dF": e["dF"], "G": e["G"], "was": e["predicted"], "now": now})
            e["predicted"] = now
        runs.append(e)
    meaning = dict(doc.get("meaning", {}))
    meaning.update(state=MEANING["state"], thresholds=MEANING["thresholds"])
    return ({"schema": fv.MAP_SCHEMA, "meaning": meaning, "thresholds": predict.thresholds(c),
             "runs": runs}, changes)
