"""The validity map by order: each recorded full-model point beside the order-1 and order-2 predictions, and where each order stays within 1% and 10%.

The full model's side is the map data (``figures/fullmodel_validity.json``,
:func:`validation.validity.map_data`): per point the finest resolution level's semi-major axis
a of the first harmonic's tip ellipse and nu = Omega - omega, each rounded to the decade of
its ``change`` (the difference from the previous level).  Nothing is rerun.

* Order 1: the map's own errors (eq. (amplitude shear)), copied.
* Order 2 (``dynamics.order2``, the corrected equation to O(eps^5/2)): the predicted state at
  the point is the one stable relative equilibrium of ``dynamics.order2.states_at`` whose sense
  is the generic start's (+1, clockwise), in three dimensions (as :func:`validation.validity.
  convert`); its amplitude is the semi-major axis of A e^(i phi) + c.c. (by the order-2
  normalisation exactly the tip's fundamental harmonic, the map's observable), its frequency nu.
  The relative error e = |x_AE - x| / |x| carries the full model's uncertainty
  u = (change + half the rounding quantum) / |x|.  As in the map's resolution check
  (``fullmodel.sweep.resolution_check``, tol = 10%), e is *resolved* when u <= tol e; otherwise
  only the bound e < e + u is known.

A point is within a level L (1%, 10%) when its error's upper end is below L, outside when its
lower end is above L, undecided otherwise (:func:`band`).  :func:`regions` gives, per G of the
grid, the largest dF up to which every point is within L, and the dF where the error crosses L
(log-log interpolation between the grid's neighbours).
"""
from __future__ import annotations

import math

from problem import states as vocabulary

#: the levels the map is drawn at (relative error)
LEVELS = (0.01, 0.1)
#: the data file's schema (its own; the order-1 map file keeps schema 3)
SCHEMA = 1
FILE_NAME = "fullmodel_validity_order2.json"
KEYS = {"amplitude": "semi_major", "frequency": "nu"}
#: significant digits of the predicted values written (Newton on the order-2 kernel's steady
#: residual in double precision; ``python -m dynamics states --order 2`` counts its digits)
AE_DIGITS = 8

MEANING = {
    "points": "the recorded full-model points of the validity map (figures/"
              "fullmodel_validity.json) that settled into an oscillation and carry a resolution "
              "check; the full model is not rerun",
    "full_model": "semi_major (first harmonic's tip ellipse) and nu of the finest level, with "
                  "change: their difference from the previous level",
    "order1": "the map's own errors of eq. (amplitude shear) (2 digits; null where not stable "
              "to the resolution check's tol)",
    "order2": "the corrected equation (dynamics.order2): predicted state (the stable relative "
              "equilibrium of the generic start's sense +1, 3D), its semi_major and nu (8 "
              "digits), and per error: value (2 digits) when resolved (u <= tol value, u the "
              "full model's change plus half its rounding quantum, relative), else below: an "
              "upper bound (value + u, rounded up to 1 digit)",
    "band": "per level L: within (error's upper end < L), outside (lower end > L), undecided",
    "regions": "per order, error, level and G: within_to (largest grid dF up to which every "
               "point is within L; null if the smallest is not), crossing (the dF where the "
               "error crosses L, log-log interpolation between grid neighbours; null where it "
               "does not cross on the grid), grid_max (the largest dF recorded)",
}


def _sig(x, digits):
    if x is None or not math.isfinite(x):
        return None
    return 0.0 if x == 0 else float(f"{x:.{digits - 1}e}")


def _up(x):
    """x rounded up to one significant digit."""
    if x <= 0:
        return 0.0
    q = 10.0 ** math.floor(math.log10(x))
    return float(f"{math.ceil(x / q * (1 - 1e-12)) * q:.1e}")


def uncertainty(recorded: dict) -> float | None:
    """Absolute uncertainty of a recorded full-model value {"value", "change"}: the change from
    the previous level plus half the quantum the value is rounded to (the decade of the change:
    :func:`validation.validity._round_to`)."""
    ch = recorded.get("change")
    if ch is None or not math.isfinite(ch) or recorded.get("value") is None:
        return None
    quantum = 10.0 ** math.floor(math.log10(ch)) if ch > 0 else 0.0
    return ch + quantum / 2


def error(predicted: float, recorded: dict, tol: float = 0.1) -> dict | None:
    """The relative error of ``predicted`` against a recorded full-model value (module
    docstring): {"value"} when resolved, else {"below"}; with "u" (the relative uncertainty,
    1 digit).  None without a value or uncertainty.

    >>> error(1.01, {"value": 1.0, "change": 1e-5})
    {'value': 0.01, 'u': 2e-05}
    >>> error(1.00001, {"value": 1.0, "change": 1e-5})
    {'below': 3e-05, 'u': 2e-05}
    """
    u = uncertainty(recorded)
    x = recorded.get("value")
    if u is None or not x or predicted is None or not math.isfinite(predicted):
        return None
    e, ur = abs(predicted - x) / abs(x), u / abs(x)
    if ur <= tol * e:
        return {"value": _sig(e, 2), "u": _up(ur)}
    return {"below": _up(e + ur), "u": _up(ur)}


def band(err: dict | None, level: float) -> str | None:
    """'within', 'outside' or 'undecided' of an error record against ``level`` (None: no error).
    An order-1 record is {"value"} (2 digits, checked to tol by the map's resolution check)."""
    if err is None:
        return None
    if "below" in err:
        return "within" if err["below"] < level else "undecided"
    e, u = err["value"], err.get("u", 0.0)
    return "within" if e + u < level else "outside" if e - u > level else "undecided"


def predicted_state(o, dF: float, G: float, sense: int = 1) -> dict:
    """The corrected equation's predicted state at (dF, G) (module docstring): {"state" (a
    problem.states name; "undetermined" unless exactly one stable state qualifies), "A", "nu",
    "margin", "why"}.  ``o``: a ``dynamics.order2.Order2``."""
    import numpy as np

    from dynamics import order2
    from dynamics.runs import symmetry_vectors
    found = []
    for s in order2.states_at(o, float(dF), float(G)):
        state, s_sense = vocabulary.parse(s.name)
        if state in vocabulary.WHIRLING and s_sense != sense:
            continue
        margin = _margin(o, s, symmetry_vectors)
        if margin < -s.stability.tol:
            found.append((state, s, margin))
    if len(found) != 1:
        names = ", ".join(f[0] for f in found) or "none"
        return {"state": vocabulary.UNDETERMINED, "A": None, "nu": math.nan,
                "margin": math.nan, "why": f"stable states: {names} (need exactly one)"}
    state, s, margin = found[0]
    if state == vocabulary.BEATING:
        state = (vocabulary.LONGITUDINAL if s.A[1] == 0 else
                 vocabulary.TRANSVERSE if s.A[0] == 0 else state)
    return {"state": state, "A": np.asarray(s.A, complex), "nu": float(s.nu), "margin": margin,
            "why": "the one stable state of dynamics.order2.states_at"}


def _margin(o, s, symmetry_vectors):
    """Largest growth rate of a state of the corrected equation besides its symmetry modes
    (the phase shift; at G = 0 also the rotation about e_z), removed by eigenvector overlap as
    ``dynamics.runs.growth_rates`` does for order 1."""
    import numpy as np

    from dynamics import order2
    from dynamics.model import kernel
    L = np.asarray(kernel(order2.PROBLEM).linearisation(np.asarray(s.A, complex), float(s.nu),
                                                        order2.params(o, s.dF, s.G)), float)
    ev, V = np.linalg.eig(L)
    basis, drop = [], []
    for g in symmetry_vectors(s.A, s.G):
        for b in basis:
            g = g - (b @ g) * b
        if np.linalg.norm(g) <= 1e-8 * max(np.linalg.norm(s.A), 1e-300):
            continue
        basis.append(g / np.linalg.norm(g))
    for b in basis:
        overlap = np.abs(V.conj().T @ b) / np.linalg.norm(V, axis=0)
        overlap[drop] = -1
        drop.append(int(np.argmax(overlap)))
    rest = np.delete(ev, drop)
    return float(np.max(rest.real)) if rest.size else -math.inf


def point(entry: dict, o) -> dict | None:
    """One point of the data (a map entry with a resolution check that settled into an
    oscillation; else None): the full model's values, order 1's errors, order 2's prediction and
    errors, each error's band at :data:`LEVELS`."""
    if (entry.get("failed") or not entry.get("settled") or entry.get("resolution_check") is None
            or entry.get("state") in (None, vocabulary.STEADY)
            or "semi_major" not in entry):
        return None
    from validation.predict import ellipse
    tol = entry["resolution_check"]["tol"]
    p = predicted_state(o, entry["dF"], entry["G"])
    pred = {"semi_major": None, "nu": None}
    if p["A"] is not None:
        pred = {"semi_major": float(ellipse(p["A"])["semi_major"]), "nu": p["nu"]}
    e1 = {k: (None if entry["errors"].get(k) is None else {"value": entry["errors"][k]})
          for k in KEYS}
    e2 = {k: error(pred[f], entry[f], tol) for k, f in KEYS.items()}
    return {"dF": entry["dF"], "G": entry["G"], "state": entry["state"],
            "full_model": {f: dict(entry[f]) for f in KEYS.values()},
            "order1": {"predicted": entry["predicted"], "errors": e1,
                       "band": {k: {str(L): band(e1[k], L) for L in LEVELS} for k in KEYS}},
            "order2": {"predicted": p["state"], "why": p["why"],
                       **{f: _sig(pred[f], AE_DIGITS) for f in KEYS.values()},
                       "errors": e2,
                       "band": {k: {str(L): band(e2[k], L) for L in LEVELS} for k in KEYS}}}


def _log_cross(x0, e0, x1, e1, level):
    t = (math.log(level) - math.log(e0)) / (math.log(e1) - math.log(e0))
    return math.exp(math.log(x0) + t * (math.log(x1) - math.log(x0)))


def _mid(err):
    return None if err is None else err.get("value", err.get("below"))


def regions(points) -> dict:
    """{order: {error: {level: {G: {"within_to", "crossing", "grid_max"}}}}} (module
    docstring; keys as strings, G written as %g)."""
    out = {}
    for order in ("order1", "order2"):
        out[order] = {}
        for key in KEYS:
            out[order][key] = {}
            for L in LEVELS:
                by_G = {}
                for G in sorted({p["G"] for p in points}):
                    row = sorted((p for p in points if p["G"] == G and p[order]["errors"][key]),
                                 key=lambda p: p["dF"])
                    within_to, crossing = None, None
                    for i, p in enumerate(row):
                        if p[order]["band"][key][str(L)] != "within":
                            if p[order]["band"][key][str(L)] == "outside" and i > 0:
                                q = row[i - 1]
                                crossing = _sig(_log_cross(q["dF"], _mid(q[order]["errors"][key]),
                                                           p["dF"], _mid(p[order]["errors"][key]),
                                                           L), 2)
                            break
                        within_to = p["dF"]
                    by_G[f"{G:g}"] = {"within_to": within_to, "crossing": crossing,
                                      "grid_max": row[-1]["dF"] if row else None}
                out[order][key][str(L)] = by_G
    return out


def orders_data(doc: dict, o=None) -> dict:
    """The data file of the order-by-order map from the validity map data ``doc`` (schema 3)
    and the corrected equation's coefficients ``o`` (default ``dynamics.order2.load()``):
    {"schema", "meaning", "levels", "thresholds" (order 1's, from the map), "points",
    "regions", "orders": [1, 2]}."""
    if o is None:
        from dynamics import order2
        o = order2.load()
    pts = [q for q in (point(e, o) for e in doc["runs"]) if q is not None]
    return {"schema": SCHEMA, "meaning": dict(MEANING), "orders": [1, 2],
            "levels": list(LEVELS), "thresholds": doc.get("thresholds"), "points": pts,
            "regions": regions(pts)}


def summary_text(data: dict) -> str:
    """Terminal lines: per order, error and level, the dF up to which each G's points are
    within it."""
    lines = []
    for order in ("order1", "order2"):
        for key in KEYS:
            for L in LEVELS:
                parts = []
                for G, r in data["regions"][order][key][str(L)].items():
                    if r["within_to"] is None:
                        parts.append(f"G={G}: not at the smallest dF")
                    elif r["crossing"] is not None:
                        parts.append(f"G={G}: to {r['within_to']:g} (crosses at {r['crossing']:g})")
                    else:
                        parts.append(f"G={G}: to {r['within_to']:g}"
                                     + (" (whole grid)" if r["within_to"] == r["grid_max"] else ""))
                lines.append(f"{order} {key} within {L:.0%}: " + "; ".join(parts))
    return "\n".join(lines)
