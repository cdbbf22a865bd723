"""The full model's periodic states and branches beside the amplitude equation's (one orbit; the diagram in G).

The full model's side is ``fullmodel.periodic.orbit_report`` (one orbit) and
``fullmodel.cli_orbit.continue_request`` (branches in G at fixed dF, ``fullmodel.branches``),
computed on its own numbers.  The amplitude equation's side is the pipeline's:
``dynamics.states.states_at`` (quasi-steady states of eq. (amplitude shear) with their 4x4
linearisation) and ``validation.predict.thresholds`` (the switch values as dF / G^2, so
G_X = sqrt(dF / t_X) at fixed dF).  Both A's are the complex tip amplitude of the e^(i omega t)
harmonic, so the first-harmonic ellipse of the full model's tip orbit is compared with the
ellipse of A (Sec. 3.3), Omega - omega with nu, and the Floquet exponents with the growth rates.
"""
from __future__ import annotations

import math

import numpy as np

from . import predict

#: which of the amplitude equation's states a full-model orbit kind is
AE_STATE = {"whirling": "circular whirling", "beating": "beating",
            "elliptical": "elliptical whirling", "longitudinal": "longitudinal beating",
            "transverse": "transverse beating"}
COLOURS = {"steady": "black", "longitudinal": "tab:orange", "transverse": "tab:green",
           "elliptical": "tab:blue"}
AE_BRANCH = {"steady deflection": "steady", "longitudinal beating": "longitudinal",
             "transverse beating": "transverse", "clockwise elliptical whirling": "elliptical"}
FIGURE = "fig_fullmodel_diagram"


def ae_state(c, kind, dF, G, sense=1):
    """The amplitude equation's state of ``kind`` at (dF, G) (None if it does not exist there)."""
    from dynamics.states import states_at
    want = AE_STATE[kind]
    for s in states_at(c, dF, G):
        name = s.name
        if want in ("circular whirling", "elliptical whirling"):
            if want in name and name.startswith("clockwise" if sense >= 0 else "counter"):
                return s
        elif name == want or (want == "beating" and name.endswith("beating")):
            return s
    return None


def orbit_comparison(report: dict, c) -> dict:
    """``fullmodel.periodic.orbit_report``'s result beside the amplitude equation's state: for the
    ellipse semi-axes, nu and the leading non-trivial exponent, both values and the relative
    difference (2 digits)."""
    obs = report["observables"]
    s = ae_state(c, report["kind"], report["dF"], report["G"])
    if s is None:
        return {"available": False, "note": f"the amplitude equation has no {AE_STATE[report['kind']]} "
                                            f"at dF = {report['dF']:g}, G = {report['G']:g}"}
    e = predict.ellipse(s.A)
    rates = s.stability.rates
    lead_ae = complex(rates[np.argmax(rates.real)]) if len(rates) else complex("nan")
    lead_fm = complex(report["floquet"]["leading"])
    rows = {}
    for key, fm, ae in (("semi_major", obs["semi_major"], e["semi_major"]),
                        ("semi_minor", obs["semi_minor"], e["semi_minor"]),
                        ("nu", report["nu"], s.nu),
                        ("leading_exponent_real", lead_fm.real, lead_ae.real)):
        rel = abs(fm - ae) / abs(fm) if fm else (0.0 if ae == 0 else math.inf)
        rows[key] = {"full_model": float(fm), "amplitude_equation": float(f"{ae:.8g}"),
                     "relative_difference": float(f"{rel:.2g}")}
    return {"available": True, "state": s.name, "stability": s.stability.kind,
            "full_model_stability": report["stability"], "quantities": rows,
            "source": "dynamics.states.states_at (generated/coefficients.json) at the pipeline's Fc"}


def switch_values_ae(c, dF) -> dict:
    """G_W, G_par, G_perp of the amplitude equation at dF: sqrt(dF / t) with t = dF_X / G^2."""
    t = predict.thresholds(c)
    return {"G_W": math.sqrt(dF / t["W"]), "G_par": math.sqrt(dF / t["par"]),
            "G_perp": math.sqrt(dF / t["perp"])}


def ae_diagram(c, dF, G_max, n=161, G_min_fraction=0.02) -> dict:
    """The amplitude equation's branches at fixed dF over G in (0, G_max]: per branch the points
    (G, semi_major, semi_minor, eccentricity, angle_deg, nu, stability kind).

    Steady deflection and the two beating states at n values of G (``dynamics.states``: closed
    forms polished by Newton, 4x4 stability); elliptical whirling from one pseudo-arclength branch
    in lambda = dF / G^2 at G = 1 (``dynamics.continuation``), mapped by the factorisation of
    Sec. 4.2: A = G Ahat(lambda), nu = G^2 nuhat(lambda), G = sqrt(dF / lambda)."""
    from dynamics.continuation import elliptical_whirling_branch
    from dynamics.states import beating_state, make_state

    def point(G, A, nu, kind):
        e = predict.ellipse(A) if np.any(np.asarray(A) != 0) else None
        return {"G": float(G), "semi_major": e["semi_major"] if e else 0.0,
                "semi_minor": e["semi_minor"] if e else 0.0,
                "eccentricity": e["eccentricity"] if e else math.nan,
                "angle_deg": e["angle_deg"] if e else math.nan, "nu": float(nu),
                "stability": kind}
    out = {"steady": [], "longitudinal": [], "transverse": [], "elliptical": []}
    for G in np.linspace(0.0, G_max, n)[1:]:
        s = make_state("steady deflection", np.zeros(2, complex), 0.0, dF, G, c)
        out["steady"].append(point(G, s.A, s.nu, s.stability.kind))
        for key, d in (("longitudinal", "x"), ("transverse", "y")):
            s = beating_state(c, dF, G, d)
            if s is not None:
                out[key].append(point(G, s.A, s.nu, s.stability.kind))
    br = elliptical_whirling_branch(c, dF / (G_min_fraction * G_max) ** 2, n_max=400)
    for lam, A, nu, kind in zip(br.lam, br.A, br.nu, br.kind):
        if lam > 0 and math.sqrt(dF / lam) <= G_max:
            G = math.sqrt(dF / lam)
            out["elliptical"].append(point(G, G * A, G * G * nu, kind))
    out["elliptical"].sort(key=lambda q: q["G"])
    return out


def _kind_of(p):
    """The amplitude equation's stability kinds for a full-model point: 'planar' is unstable in
    space but stable within its plane (the paper's dash-dotted lines)."""
    if p["stability"] == "unstable" and p.get("stability_in_plane") == "stable":
        return "planar"
    return p["stability"]


def diagram_data(full: dict, c, dF, G_max) -> dict:
    """Both diagrams and both sets of switch values (JSON-ready)."""
    from fullmodel.branches import switch_values
    fm_sv = switch_values(full)
    pts = {}
    for name, br in full.items():
        if name == "steady":
            pts[name] = [{"G": p["G"], "semi_major": 0.0, "semi_minor": 0.0,
                          "stability": p["stability"]} for p in br["points"]]
        else:
            pts[name] = [{k: p[k] for k in ("G", "semi_major", "semi_minor", "eccentricity",
                                            "angle_deg", "stability") if k in p}
                         | {"nu": p["Omega"] - br["omega"],
                            "stability": _kind_of(p),
                            # a circle has no major axis (its computed angle is rounding's)
                            "angle_deg": p["angle_deg"] if p["eccentricity"] > 1e-4 else None}
                         for p in br["points"]]
    return {"dF": dF, "G_max": G_max,
            "meaning": "semi-axes of the first-harmonic tip ellipse (the amplitude equation's A); "
                       "nu = Omega - omega; stability from Floquet multipliers (full model) and "
                       "the 4x4 linearisation (amplitude equation)",
            "full_model": {"branches": pts,
                           "switch_values": {k: (None if v is None else
                                                 {"G": v["G"], "error": v.get("error")})
                                             for k, v in fm_sv.items()}},
            "amplitude_equation": {"branches": ae_diagram(c, dF, G_max),
                                   "switch_values": switch_values_ae(c, dF)}}


def _style(stab):
    return {"stable": "-", "planar": "-.", "unstable": "--"}.get(stab, ":")


def _segments(points, key):
    """Runs of consecutive points of equal stability (joined at their ends)."""
    segs, cur = [], []
    for p in points:
        if cur and p["stability"] != cur[-1]["stability"]:
            segs.append(cur)
            cur = [cur[-1]]
            cur[0] = dict(cur[0], stability=p["stability"])
        cur.append(p)
    if cur:
        segs.append(cur)
    def value(q):
        v = q.get(key, math.nan)
        v = math.nan if v is None else v
        # a line's direction is defined modulo 180 degrees: -90 and 90 are the same (transverse)
        return v + 180.0 if key == "angle_deg" and v is not None and v <= -89.5 else v
    return [(s[-1]["stability"], [q["G"] for q in s], [value(q) for q in s]) for s in segs]


def diagram_fig(data):
    """The paper's Fig. 6 layout at fixed dF: (a) semi-major axis, (b) eccentricity, (c) angle of
    the major axis, (d) nu, against G; full model thick, amplitude equation thin."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
    panels = (("semi_major", "semi-major axis of the tip ellipse"), ("eccentricity", "eccentricity"),
              ("angle_deg", "angle of the major axis from e_x (deg)"), ("nu", "nu = Omega - omega"))
    for ax, (key, label) in zip(axes.flat, panels):
        for side, lw, alpha in (("full_model", 3.2, 0.45), ("amplitude_equation", 1.0, 1.0)):
            for name, pts in data[side]["branches"].items():
                if key != "semi_major" and name == "steady":
                    continue
                for stab, g, v in _segments(pts, key):
                    ax.plot(g, v, _style(stab), color=COLOURS[name], lw=lw, alpha=alpha)
        for side, ls in (("full_model", "-"), ("amplitude_equation", ":")):
            for k, v in data[side]["switch_values"].items():
                G = v["G"] if isinstance(v, dict) else v
                if G is not None and G <= data["G_max"]:
                    ax.axvline(G, color="grey", ls=ls, lw=0.8)
        ax.set_ylabel(label)
    for ax in axes[1]:
        ax.set_xlabel("shear rate G")
    from matplotlib.lines import Line2D
    handles = [Line2D([], [], color=COLOURS[n], lw=2, label=n) for n in COLOURS]
    handles += [Line2D([], [], color="grey", lw=3.2, alpha=0.45, label="full model"),
                Line2D([], [], color="grey", lw=1, label="amplitude equation"),
                Line2D([], [], color="grey", ls="--", label="unstable"),
                Line2D([], [], color="grey", ls="-.", label="unstable, stable in plane")]
    fig.legend(handles=handles, loc="upper center", ncol=4, fontsize=8, frameon=False)
    fig.suptitle(f"states at dF = {data['dF']:g} against G (vertical lines: G_W, G_par, G_perp; "
                 "solid full model, dotted amplitude equation)", y=0.93, fontsize=9)
    fig.tight_layout(rect=(0, 0, 1, 0.9))
    return fig


def diagram_figure(data, out_dir, name=None):
    """Save the diagram (PNG, PDF) into out_dir, each only if what it shows changed."""
    import matplotlib.pyplot as plt

    from artifacts.figures import save
    fig = diagram_fig(data)
    try:
        return save(fig, out_dir, name or f"{FIGURE}_dF{data['dF']:g}", dpi=150)
    finally:
        plt.close(fig)
