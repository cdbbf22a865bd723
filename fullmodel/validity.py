"""Map of validity of the amplitude equation over (dF, G), from the records of a sweep.

For each run: the relative error of the amplitude equation's prediction of
  - the amplitude: semi-major axis of the tip ellipse (the radius for circular whirling, half the
    stroke for beating), |a_AE - a| / a;
  - the frequency: |nu_AE - nu| / |nu| (nu the shift from omega; the relative error of the full
    frequency omega + nu is smaller by |nu| / omega ~ 1e-2);
  - the state: whether the full model's verdict is the predicted state.
Runs whose verdict is "undetermined" are shown as such and left out of the contours.

``validity_figure(records, out_dir)`` writes fig_fullmodel_validity.png/.pdf (matplotlib Agg;
the PDF carries no creation date, so the same data give the same bytes).

A map is hundreds of runs (minutes on a cluster); what a figure needs of each run is kept in a
small *map data* file (:func:`map_data`: per run the full model's verdict and the amplitude
equation's prediction, with the resolution and the code hash that produced it), written by
``python -m fullmodel sweep ... --map-data FILE`` and committed as ``figures/fullmodel_validity.json``,
so that ``make figures`` redraws the map from computed data without running the sweep again.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np


def errors(record_or_result: dict) -> dict:
    """Relative errors of the prediction for one run (a sweep record or a runs.run result)."""
    r = record_or_result.get("result", record_or_result)
    v = r["verdict"]
    p = r["prediction"]
    pe = p["ellipse"] or {"semi_major": 0.0}
    a, a_ae = v["semi_major"], pe["semi_major"]
    nu, nu_ae = v["nu"], p["nu"]
    rel_a = abs(a_ae - a) / a if a > 0 else (0.0 if a_ae == 0 else float("inf"))
    rel_nu = abs(nu_ae - nu) / abs(nu) if (a > 0 and nu != 0) else float("nan")
    return {"dF": r["dF"], "G": r["G"], "state": v["state"], "predicted": p["state"],
            "settled": bool(v["settled"]), "same_state": v["state"] == p["state"],
            "amplitude": rel_a, "frequency": rel_nu}


MAP_SCHEMA = 1


def map_data(records) -> dict:
    """The map data of sweep records: {"schema", "meaning", "runs": [...]} (JSON-able), one entry
    per run with what :func:`errors` reads, sorted by (dF, G)."""
    runs = []
    for rec in records:
        r = rec.get("result", rec)
        v, p = r["verdict"], r["prediction"]
        runs.append({"dF": r["dF"], "G": r["G"],
                     "params": rec.get("params"), "code_hash": rec.get("code_hash"),
                     "verdict": {k: v[k] for k in ("state", "settled", "semi_major", "nu")},
                     "prediction": {"state": p["state"], "nu": p["nu"],
                                    "ellipse": ({"semi_major": p["ellipse"]["semi_major"]}
                                                if p.get("ellipse") else None)}})
    runs.sort(key=lambda e: (e["dF"], e["G"]))
    return {"schema": MAP_SCHEMA,
            "meaning": "full-model runs over (dF, G): verdict = state read off the run (semi_major "
                       "of the tip ellipse, nu = frequency shift from omega); prediction = the "
                       "amplitude equation's state at the same (dF, G), from "
                       "generated/coefficients.json; params = the run's resolution and settings",
            "runs": runs}


def load_map_data(path) -> list:
    """The runs of a map data file (:func:`map_data`), usable wherever records are."""
    import json
    doc = json.loads(Path(path).read_text())
    if doc.get("schema") != MAP_SCHEMA or not isinstance(doc.get("runs"), list):
        raise ValueError(f"{path}: not a validity map data file (schema {MAP_SCHEMA})")
    return doc["runs"]


def table(records) -> list:
    """errors() of every record, sorted by (dF, G)."""
    return sorted((errors(r) for r in records), key=lambda e: (e["dF"], e["G"]))


def power_law(dFs, errs) -> tuple:
    """Least-squares fit err = C dF^p in log-log; returns (p, C)."""
    x, y = np.log(np.asarray(dFs, float)), np.log(np.asarray(errs, float))
    p, logC = np.polyfit(x, y, 1)
    return float(p), float(math.exp(logC))


def _triangulation(x, y, max_edge: float = 0.35):
    """Delaunay triangulation in (log10 dF, G / max G), triangles with an edge longer than
    max_edge masked: the contour is drawn only where runs are close, not across empty parts of
    an irregular set of points."""
    import matplotlib.tri as mtri
    u = np.log10(x)
    v = y / max(float(np.max(y)), 1e-300)
    t = mtri.Triangulation(u, v).triangles
    edges = np.stack([np.hypot(u[t[:, i]] - u[t[:, (i + 1) % 3]],
                               v[t[:, i]] - v[t[:, (i + 1) % 3]]) for i in range(3)], axis=1)
    return mtri.Triangulation(x, y, triangles=t, mask=edges.max(axis=1) > max_edge)


MARKERS = {"circular whirling": "o", "elliptical whirling": "s", "transverse beating": "|",
           "longitudinal beating": "_", "beating": "x", "steady deflection": ".",
           "undetermined": "?"}


def validity_figure(records, out_dir, name: str = "fig_fullmodel_validity", co=None) -> list:
    """Write <name>.png and <name>.pdf into out_dir; returns the paths (see
    :func:`validity_figure_files`)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    for fname, data in validity_figure_files(records, name, co).items():
        (out_dir / fname).write_bytes(data)
        paths.append(out_dir / fname)
    return paths


def validity_figure_files(records, name: str = "fig_fullmodel_validity", co=None) -> dict:
    """{file name: bytes} of <name>.png and <name>.pdf (nothing written).

    Left / middle: relative error of the predicted amplitude (semi-major axis) / frequency shift
    nu at each settled, oscillating run (colour, log scale), with the 10% contour (triangulated in
    (log dF, G)) when the errors cross 10%; right: the full model's state at each point (marker;
    red where it is not the predicted one).  The amplitude equation's thresholds dF = k G^2 of
    eqs. (thresholds), (threshold W) are drawn on every panel when ``co`` (Coefficients; default:
    read from generated/coefficients.json if present) is available.
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm

    from . import prediction as pred

    if co is None:
        try:
            co = pred.load_coefficients()
        except (OSError, KeyError, ValueError):
            co = None
    rows = table(records)
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.3), constrained_layout=True)
    dF_all = np.array([r["dF"] for r in rows], float)
    G_all = np.array([r["G"] for r in rows], float)
    for ax, key, title in ((axes[0], "amplitude", "error of the amplitude"),
                           (axes[1], "frequency", r"error of $\nu$")):
        use = [r for r in rows if r["settled"] and r["state"] != "steady deflection"
               and math.isfinite(r[key]) and r[key] > 0]
        if use:
            x = np.array([r["dF"] for r in use])
            y = np.array([r["G"] for r in use])
            z = np.array([r[key] for r in use])
            lo = max(z.min(), 1e-6)
            hi = max(z.max(), 2 * lo)
            sc = ax.scatter(x, y, c=z, s=120, marker="s", norm=LogNorm(vmin=lo, vmax=hi),
                            cmap="viridis", edgecolors="k", linewidths=0.3)
            fig.colorbar(sc, ax=ax, label="relative error of the amplitude equation")
            if len(use) >= 4 and z.min() < 0.1 < z.max():
                try:
                    ax.tricontour(_triangulation(x, y), np.log10(z), levels=[-1.0],
                                  colors="tab:red", linestyles="solid", linewidths=1.5)
                    title += " (red line: 10%)"
                except (ValueError, RuntimeError):
                    pass        # degenerate triangulation (collinear points)
            elif z.max() <= 0.1:
                title += f" (below 10% everywhere: at most {z.max():.2g})"
        ax.set_title(title)
    ax = axes[2]
    for r in rows:
        mk = MARKERS.get(r["state"], "?")
        ax.scatter(r["dF"], r["G"], marker=mk if mk != "?" else "$?$", s=50,
                   color="k" if r["same_state"] else "tab:red")
    handles = [plt.Line2D([], [], marker=m if m != "?" else "$?$", ls="", color="k", label=s)
               for s, m in MARKERS.items()]
    ax.set_title("state of the full model (red: not predicted)")
    for ax in axes:
        if len(dF_all) and dF_all.min() > 0:
            ax.set_xscale("log")
        ax.set_xlabel(r"$\Delta\mathcal{F}$")
        ax.set_ylabel(r"$\mathcal{G}$")
        if co is not None and len(dF_all):
            Gs = np.linspace(0, max(G_all.max(), 1e-3) * 1.05, 200)
            for k, ls, lab in ((pred.threshold_W(co, 1.0), "--", "W"),
                               (pred.threshold_perp(co, 1.0), ":", "perp")):
                ax.plot(k * Gs**2, Gs, ls=ls, color="0.4", lw=1, label=f"AE threshold {lab}")
            ax.set_xlim(dF_all.min() / 1.5, dF_all.max() * 1.5)
            ax.set_ylim(-0.3, G_all.max() * 1.1 + 0.3)
    handles += [plt.Line2D([], [], ls="--", color="0.4", label=r"AE: $\Delta F^W$"),
                plt.Line2D([], [], ls=":", color="0.4", label=r"AE: $\Delta F^\perp$")]
    axes[2].legend(handles=handles, fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0))
    import io
    files = {}
    for ext, kw in (("png", {"dpi": 150}), ("pdf", {"metadata": {"CreationDate": None}})):
        buf = io.BytesIO()
        fig.savefig(buf, format=ext, **kw)
        files[f"{name}.{ext}"] = buf.getvalue()
    plt.close(fig)
    return files
