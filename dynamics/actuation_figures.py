"""Tip force against distributed load: thresholds, shear shifts, onset selection, sequences in G.

Both problems reduce to eq. (amplitude shear) with their own coefficients (the derivation shows
it for each), so everything here is the closed forms and the states catalogue of that one
equation, fed with two coefficient files: ``generated/coefficients.json`` (tip follower force
F, units B/L^2) and ``generated/coefficients_distributed_load.json`` (follower load density F
along the tangent, units B/L^3).

* :func:`comparison` computes, for each actuation, the threshold Fc and frequency omega (as
  verified in its file), the Hopf and whirling thresholds' shear coefficients dF/G^2 with their
  verified digits (:func:`dynamics.closed_forms.verified_thresholds`), the same relative to Fc,
  the stable states just above onset at G = 0 (which of whirling and beating is selected), and
  the sequence of stable states in G at the same relative distance from onset dF/Fc, with the
  switch values of G where a threshold curve is crossed (dF = (dF_x/G^2) G^2).
* :func:`make_all` draws ``fig_actuation_comparison.png/.pdf``: (a) the threshold curves
  (F_x - Fc)/Fc = (dF_x/G^2) G^2/Fc against G for both actuations; (b) the stable states along G
  at dF/Fc = :data:`DF_OVER_FC`, a band per actuation; and writes the numbers to
  ``actuation_comparison.json`` beside it (the figure's data, each number with its meaning).
"""
from __future__ import annotations

import json
import math

import numpy as np
from mpmath import mp

from . import catalogue, closed_forms, model
from . import coefficients as coef_mod

#: the two problems compared (the tip force is the paper's)
PROBLEMS = ("steady-shear", "distributed-load")
LABELS = {"steady-shear": "tip follower force", "distributed-load": "distributed follower load"}
#: the common relative distance from onset of panel (b) and of the sequences
DF_OVER_FC = 0.005
#: the G range drawn, and the grid on which each interval's stable states are checked
G_MAX = 12.0
N_SCAN = 25
#: digits of the comparison table (the coefficients hold 50 verified ones)
SHOWN = 8

_THRESHOLDS = ("dF_par", "dF_perp", "dF_W")
_STATE_COLOURS = {"steady deflection": "0.85", "longitudinal beating": "#f28e2b",
                  "transverse beating": "#59a14f", "circular whirling": "#4e79a7",
                  "elliptical whirling": "#4e79a7", "none": "white"}


def _coefficients(name):
    return coef_mod.load(model.coefficients_path(name) if name != "steady-shear" else None)


def _stable(name, c, dF, G):
    """Names of the stable states at (dF, G) (the catalogue's verdicts; mirror pairs merged)."""
    doc = catalogue.states_at(name, c, dF=dF, G=G)
    out = []
    for st in doc["states"]:
        if st["stable"]:
            label = st["name"].replace("clockwise ", "").replace("counter-", "")
            if label not in out:
                out.append(label)
    return out


def _nstr(x, digits):
    with mp.workdps(max(digits, 1) + 10):
        return mp.nstr(mp.mpf(x), min(digits, SHOWN), strip_zeros=False)


def actuation_record(name, c=None) -> dict:
    """One actuation's entry of :func:`comparison` (see the module docstring)."""
    c = _coefficients(name) if c is None else c
    pb = model._problem.get(name)
    Fc, omega = c.values["Fc"], c.values["omega"]
    v = closed_forms.verified_thresholds(c)
    fc = float(Fc.re)
    rec = {"problem": name, "actuation": catalogue.actuation_info(pb),
           "Fc": {"value": _nstr(Fc.re, Fc.digits), "digits": min(Fc.digits, SHOWN)},
           "omega": {"value": _nstr(omega.re, omega.digits), "digits": min(omega.digits, SHOWN)},
           "thresholds_over_G2": {}, "relative_over_G2": {}}
    for k in _THRESHOLDS:
        x = v[k]
        rec["thresholds_over_G2"][k] = {"value": _nstr(x.value, x.digits), "digits": min(x.digits, SHOWN)}
        with mp.workdps(x.digits + 10):
            rel = x.value / mp.mpf(Fc.re)
        d = min(x.digits, Fc.digits, SHOWN)
        rec["relative_over_G2"][k] = {"value": _nstr(rel, d), "digits": d}
    dF = DF_OVER_FC * fc
    rec["onset"] = {"dF": dF, "G": 0.0, "stable": _stable(name, c, dF, 0.0)}
    switches = {}
    for k, key in (("dF_par", "G_par"), ("dF_perp", "G_perp"), ("dF_W", "G_W")):
        per = float(v[k].value)
        switches[key] = math.sqrt(dF / per) if per > 0 else None
    rec["switches"] = switches
    rec["sequence"] = _sequence(name, c, dF, switches)
    return rec


def _sequence(name, c, dF, switches):
    """Stable states on each interval of G between consecutive switch values: the catalogue at
    the interval's midpoint, checked at every point of an N_SCAN grid inside it (a point that
    disagrees is listed: a change the switch values do not explain)."""
    cuts = sorted(g for g in switches.values() if g is not None and 0 < g < G_MAX)
    edges = [0.0] + cuts + [G_MAX]
    grid = np.linspace(0.0, G_MAX, N_SCAN)
    runs = [{"G_from": 0.0, "G_to": 0.0, "stable": _stable(name, c, dF, 0.0), "checked_at": [0.0],
             "disagree": []}]
    for lo, hi in zip(edges[:-1], edges[1:]):
        mid = 0.5 * (lo + hi)
        ref = _stable(name, c, dF, mid)
        pts = [float(g) for g in grid if lo + 1e-3 < g < hi - 1e-3]
        bad = [g for g in pts if _stable(name, c, dF, g) != ref]
        runs.append({"G_from": lo, "G_to": hi, "stable": ref, "checked_at": [mid] + pts,
                     "disagree": bad})
    return runs


MEANING = {
    "Fc": "threshold of the actuation (critical tip force, units B/L^2; critical load density, "
          "units B/L^3), its digits as verified in the coefficients file",
    "omega": "frequency of the critical mode at the threshold",
    "thresholds_over_G2": "dF/G^2 of the in-plane Hopf (dF_par, eq. thresholds a), the "
                          "out-of-plane Hopf (dF_perp, eq. thresholds b) and the whirling "
                          "threshold (dF_W, eq. threshold W): how shear moves each threshold "
                          "(Re xi/Re gamma and its kin); digits by interval arithmetic",
    "relative_over_G2": "the same divided by Fc (the shift relative to the threshold)",
    "onset": "stable states just above onset without shear (dF = DF_OVER_FC Fc, G = 0): which "
             "of whirling and beating the actuation selects",
    "switches": "G at which the line dF = DF_OVER_FC Fc crosses each threshold curve",
    "sequence": "the stable states along G at dF = DF_OVER_FC Fc: at G = 0, then on each interval "
                "between consecutive switch values (the catalogue's verdicts at the midpoint, "
                "checked at the points of an N_SCAN grid on [0, G_MAX] inside it: 'disagree' "
                "lists the points whose stable states differ, none when the switches explain "
                "the sequence)",
}


def comparison(coefficients=None) -> dict:
    """Both actuations' records ({problem name: coefficients} may replace the files)."""
    coefficients = coefficients or {}
    return {"command": "python -m dynamics figures --scenario distributed-load",
            "DF_OVER_FC": DF_OVER_FC, "G_MAX": G_MAX, "N_SCAN": N_SCAN, "meaning": MEANING,
            "actuations": {n: actuation_record(n, coefficients.get(n)) for n in PROBLEMS}}


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def figure(doc, out_dir):
    """Draw fig_actuation_comparison from :func:`comparison`'s document; returns the saves."""
    from artifacts import figures
    plt = _plt()
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10.5, 4.0), gridspec_kw={"width_ratios": [1.1, 1]})
    G = np.linspace(0.0, doc["G_MAX"], 200)
    styles = {"dF_par": ("in-plane Hopf", "#e15759"), "dF_perp": ("out-of-plane Hopf", "#59a14f"),
              "dF_W": ("whirling", "#4e79a7")}
    for name, ls in zip(PROBLEMS, ("-", "--")):
        rec = doc["actuations"][name]
        for k, (label, colour) in styles.items():
            per = float(rec["relative_over_G2"][k]["value"])
            ax.plot(G, per * G**2, ls=ls, color=colour, lw=1.4,
                    label=f"{label}, {LABELS[name]}")
    ax.axhline(doc["DF_OVER_FC"], color="0.4", lw=0.8, ls=":")
    ax.set_xlabel("shear rate G")
    ax.set_ylabel("(F - Fc)/Fc at the threshold")
    ax.set_ylim(0, 4 * doc["DF_OVER_FC"])
    ax.set_title("(a) thresholds moved by shear", fontsize=10)
    ax.legend(fontsize=7, loc="upper left")
    for row, name in enumerate(PROBLEMS):
        rec = doc["actuations"][name]
        for run in rec["sequence"][1:]:        # the G = 0 state is named in the caption text
            label = " + ".join(run["stable"]) or "none"
            colour = _STATE_COLOURS.get(run["stable"][0] if len(run["stable"]) == 1 else "", "#b07aa1")
            bx.barh(row, run["G_to"] - run["G_from"], left=run["G_from"], color=colour,
                    edgecolor="k", lw=0.3, height=0.6)
            mid = (run["G_from"] + run["G_to"]) / 2
            if run["G_to"] - run["G_from"] > 0.08 * doc["G_MAX"]:
                bx.text(mid, row, label.replace(" ", "\n", 1), ha="center", va="center", fontsize=6.5)
        bx.text(0.05, row + 0.36, f"G = 0: {', '.join(rec['sequence'][0]['stable'])}",
                fontsize=6.5, va="bottom")
    bx.set_yticks(range(len(PROBLEMS)), [LABELS[n] for n in PROBLEMS], fontsize=8)
    bx.set_xlim(0, doc["G_MAX"])
    bx.set_xlabel("shear rate G")
    bx.set_title(f"(b) stable states at (F - Fc)/Fc = {doc['DF_OVER_FC']:g}", fontsize=10)
    fig.tight_layout()
    out = figures.save(fig, out_dir, "fig_actuation_comparison")
    plt.close(fig)
    return out


def make_all(c, out_dir):
    """The registered figures of the distributed load (:data:`dynamics.model.FIGURES`): the
    comparison with the tip force, its data beside it.  ``c``: the load's coefficients
    (:func:`dynamics.model.load`); the verified values are read from both files."""
    from pathlib import Path

    from artifacts import write_if_changed
    doc = comparison()
    data = Path(out_dir) / "actuation_comparison.json"
    state = "wrote" if write_if_changed(data, (json.dumps(doc, indent=1) + "\n").encode()) else "unchanged"
    return list(figure(doc, out_dir)) + [(str(data), state)]
