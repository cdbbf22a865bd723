"""Map of validity of the amplitude equation over (dF, G): the figure, drawn from the map data.

The map data (``figures/fullmodel_validity.json``) is the validation stage's
(``validation.validity.map_data``: sweep records of this package beside the pipeline's
predictions, with the amplitude equation's thresholds); this module reads it
(:func:`load_map_data`) and draws it, needing nothing of the pipeline.  Per point:
  - the relative error of the predicted amplitude (semi-major axis of the tip ellipse) and of
    nu, where the run settled into an oscillation and the error passed the resolution check
    (``sweep.resolution_check``: N and the steps per period raised until the error is stable to
    10%); the panel shows the finest level's error;
  - the state: whether the full model's verdict is the predicted state.  Undetermined runs (not
    settled by t_end) are shown as such, never as "not predicted"; failed runs are marked,
    their reason kept in the map data.  An undetermined or failed point that
    ``python -m validation refine-map`` resolved by Newton's method (the entry's ``refined``:
    a stable state found from the run's end or by continuation from a neighbour) is drawn with
    that state, ringed: resolved, not settled by its run.
:func:`validity_fig` draws it; :func:`validity_figure` saves it through
``artifacts.figures.save`` (a file is rewritten only when what it shows changes).
:func:`orders_fig` draws the same points order by order (``figures/fullmodel_validity_order2.json``,
``validation.validity_orders``): each order's error against the 1% and 10% levels.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np


#: schema 3: predictions from the pipeline's products, thresholds in the file; an open point may
#: carry ``refined`` (``python -m validation refine-map``), an optional field: no new schema
MAP_SCHEMA = 3

#: the classes of a map point (the state panel's legend)
CLASSES = ("predicted state", "another state", "undetermined", "failed", "no comparison")


class MapRuns(list):
    """The runs of a map data file, with ``thresholds`` ({"W", "par", "perp"}: the amplitude
    equation's thresholds as dF / G^2, or None) for the figure."""

    def __init__(self, runs=(), thresholds=None):
        super().__init__(runs)
        self.thresholds = thresholds


def load_map_data(path) -> MapRuns:
    """The runs of a map data file (``validation.validity.map_data``) with its thresholds."""
    import json
    doc = json.loads(Path(path).read_text())
    if doc.get("schema") != MAP_SCHEMA or not isinstance(doc.get("runs"), list):
        raise ValueError(f"{path}: not a validity map data file (schema {MAP_SCHEMA})")
    return MapRuns(doc["runs"], doc.get("thresholds"))


def table(entries) -> list:
    """The map entries (``validation.validity.map_data``'s runs), sorted by (dF, G), each with its
    class (:data:`CLASSES`)."""
    rows = []
    for e in entries:
        ref = e.get("refined") or {}
        resolved = ((e.get("failed") or not e["settled"])
                    and ref.get("state") not in (None, "undetermined"))
        if resolved:
            # an open point resolved by Newton's method (validation refine-map): classed by the
            # resolved state, and marked as resolved so (its run's verdict stays in the entry)
            e = dict(e, state=ref["state"], resolved=ref.get("method", "Newton"))
            cls = ("no comparison" if e["predicted"] is None else
                   "predicted state" if ref["state"] == e["predicted"] else "another state")
        elif e.get("failed"):
            cls = "failed"
        elif not e["settled"]:
            cls = "undetermined"
        elif e["predicted"] is None:
            cls = "no comparison"
        elif e["state"] == e["predicted"]:
            cls = "predicted state"
        else:
            cls = "another state"
        rows.append(dict(e, cls=cls))
    return sorted(rows, key=lambda e: (e["dF"], e["G"]))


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
           "undetermined": "$?$", "failed": "X"}
#: colour of each class (:data:`CLASSES`) on the state panel
CLASS_COLOURS = {"predicted state": "k", "another state": "tab:red", "undetermined": "0.55",
                 "failed": "tab:purple", "no comparison": "tab:blue"}
#: ring around a point whose unsettled or failed run was resolved by Newton's method
RESOLVED_COLOUR = "tab:green"
FIGURE_NAME = "fig_fullmodel_validity"
#: savefig options (both formats; artifacts.figures adds no creation date to a PDF)
SAVEFIG = {"dpi": 150}


def validity_fig(entries, thresholds=None):
    """The matplotlib Figure of the map (not saved; the caller closes it).

    Left / middle: relative error of the predicted amplitude (semi-major axis) / frequency shift
    nu at each settled, oscillating run whose error passed the resolution check (colour, log
    scale), with the 10% contour (triangulated in (log dF, G)) when the errors cross 10%; grey
    rings: settled oscillations whose error did not pass the check (not plotted).  Right: the
    full model's state at each point (marker), black where it is the predicted one, red where it
    settled in another, grey "?" where it is undetermined, a purple cross where the run failed.
    The amplitude equation's thresholds dF = k G^2 of eqs. (thresholds), (threshold W) are drawn
    on every panel from ``thresholds`` ({"W", "perp"}: k; default: the map data's, the
    ``thresholds`` of a :class:`MapRuns`), when there are any.
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm

    from .figures import STYLE

    if thresholds is None:
        thresholds = getattr(entries, "thresholds", None)
    rows = table(entries)
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(1, 3, figsize=(14, 4.3), constrained_layout=True)
        dF_all = np.array([r["dF"] for r in rows], float)
        G_all = np.array([r["G"] for r in rows], float)
        for ax, key, title in ((axes[0], "amplitude", "error of the amplitude"),
                               (axes[1], "frequency", r"error of $\nu$")):
            use = [r for r in rows if r["errors"].get(key) is not None and r["errors"][key] > 0]
            unresolved = [r for r in rows if r["cls"] in ("predicted state", "another state")
                          and r["state"] != "steady deflection" and r["errors"].get(key) is None
                          and not r.get("resolved")]
            if unresolved:
                ax.scatter([r["dF"] for r in unresolved], [r["G"] for r in unresolved], s=120,
                           marker="s", facecolors="none", edgecolors="0.55", linewidths=0.8)
                title += f" ({len(unresolved)} open: not resolved to 10%)"
            if use:
                x = np.array([r["dF"] for r in use])
                y = np.array([r["G"] for r in use])
                z = np.array([r["errors"][key] for r in use])
                lo = max(z.min(), 1e-6)
                hi = max(z.max(), 2 * lo)
                sc = ax.scatter(x, y, c=z, s=120, marker="s", norm=LogNorm(vmin=lo, vmax=hi),
                                cmap="viridis", edgecolors="k", linewidths=0.3)
                fig.colorbar(sc, ax=ax, label="relative error of the amplitude equation")
                if len(use) >= 4 and z.min() < 0.1 < z.max():
                    try:
                        ax.tricontour(_triangulation(x, y), np.log10(z), levels=[-1.0],
                                      colors="tab:red", linestyles="solid", linewidths=1.5)
                        title += "\n(red line: 10%)"
                    except (ValueError, RuntimeError):
                        pass        # degenerate triangulation (collinear points)
                elif z.max() <= 0.1:
                    title += f"\n(below 10% everywhere: at most {z.max():.2g})"
            ax.set_title(title)
        ax = axes[2]
        for r in rows:
            mk = MARKERS["failed" if r["cls"] == "failed" else
                         "undetermined" if r["cls"] == "undetermined" else r["state"]]
            ax.scatter(r["dF"], r["G"], marker=mk, s=50, color=CLASS_COLOURS[r["cls"]])
            if r.get("resolved"):
                ax.scatter(r["dF"], r["G"], marker="o", s=190, facecolors="none",
                           edgecolors=RESOLVED_COLOUR, linewidths=1.2)
        handles = [plt.Line2D([], [], marker=m, ls="", color="k", label=s)
                   for s, m in MARKERS.items() if s not in ("undetermined", "failed")]
        handles += [plt.Line2D([], [], marker=MARKERS["undetermined"], ls="",
                               color=CLASS_COLOURS["undetermined"],
                               label="undetermined (not settled by t_end)"),
                    plt.Line2D([], [], marker=MARKERS["failed"], ls="",
                               color=CLASS_COLOURS["failed"],
                               label="failed (reason in the map data)"),
                    plt.Line2D([], [], marker="o", ls="", color=CLASS_COLOURS["another state"],
                               label="settled in another state than predicted")]
        n_resolved = sum(bool(r.get("resolved")) for r in rows)
        if n_resolved:
            handles.append(plt.Line2D([], [], marker="o", ls="", markerfacecolor="none",
                                      markeredgecolor=RESOLVED_COLOUR, markersize=11,
                                      label="run unsettled: state resolved by Newton's method "
                                            "(orbit solver)"))
        counts = {c: sum(r["cls"] == c for r in rows) for c in CLASSES}
        says = {"predicted state": "as predicted", "another state": "in another state"}
        ax.set_title("state of the full model: " + ", ".join(
            f"{n} {says.get(c, c)}" for c, n in counts.items() if n)
            + (f"\n({n_resolved} resolved by Newton's method)" if n_resolved else ""))
        for ax in axes:
            if len(dF_all) and dF_all.min() > 0:
                ax.set_xscale("log")
            ax.set_xlabel(r"$\Delta\mathcal{F}$")
            ax.set_ylabel(r"$\mathcal{G}$")
            if thresholds is not None and len(dF_all):
                Gs = np.linspace(0, max(G_all.max(), 1e-3) * 1.05, 200)
                for k, ls in ((thresholds["W"], "--"), (thresholds["perp"], ":")):
                    ax.plot(k * Gs**2, Gs, ls=ls, color="0.4", lw=1)
                ax.set_xlim(dF_all.min() / 1.5, dF_all.max() * 1.5)
                ax.set_ylim(-0.3, G_all.max() * 1.1 + 0.3)
        if thresholds is not None:
            handles += [plt.Line2D([], [], ls="--", color="0.4", label=r"AE: $\Delta F^W$"),
                        plt.Line2D([], [], ls=":", color="0.4", label=r"AE: $\Delta F^\perp$")]
        axes[2].legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0))
        # tick labels are made at the first draw: draw here, inside the style, so that every
        # text of the figure has the style's fonts whoever saves it later
        fig.canvas.draw()
    return fig


def validity_figure(entries, out_dir, name: str = FIGURE_NAME, thresholds=None) -> list:
    """Save <name>.png and <name>.pdf into out_dir, each only if what it shows changed
    (``artifacts.figures.save``); returns [(path, "wrote" | "unchanged")]."""
    import matplotlib.pyplot as plt

    from artifacts.figures import save

    from .figures import STYLE
    fig = validity_fig(entries, thresholds)
    try:
        with plt.rc_context(STYLE):
            return save(fig, out_dir, name, **SAVEFIG)
    finally:
        plt.close(fig)


def validity_figure_files(entries, name: str = FIGURE_NAME, thresholds=None) -> dict:
    """{file name: bytes} of <name>.png and <name>.pdf (nothing written; see
    :func:`validity_fig`)."""
    import io

    import matplotlib.pyplot as plt

    from .figures import STYLE
    fig = validity_fig(entries, thresholds)
    files = {}
    with plt.rc_context(STYLE):
        for ext, kw in (("png", {}), ("pdf", {"metadata": {"CreationDate": None}})):
            buf = io.BytesIO()
            fig.savefig(buf, format=ext, **SAVEFIG, **kw)
            files[f"{name}.{ext}"] = buf.getvalue()
    plt.close(fig)
    return files


#: the order-by-order map (``python -m validation validity-map --order 2``)
ORDERS_FIGURE_NAME = "fig_validity_orders"
#: colour of an error's band at the map's levels (1%, 10%)
BAND_COLOURS = {"below 1%": "tab:green", "1% to 10%": "tab:orange", "above 10%": "tab:red",
                "undecided": "0.6"}


def orders_table(doc) -> list:
    """Rows (order, error key, dF, G, error or bound, is_bound, band) of an order-by-order map
    data file (``validation.validity_orders.orders_data``): what :func:`orders_fig` draws.  The
    band is "below 1%", "1% to 10%", "above 10%" or "undecided" (the error's range straddles a
    level) from the file's bands at its two levels."""
    lo, hi = (str(x) for x in doc["levels"])
    rows = []
    for p in doc["points"]:
        for order in ("order1", "order2"):
            for key, err in p[order]["errors"].items():
                if err is None:
                    continue
                b = p[order]["band"][key]
                band = ("below 1%" if b[lo] == "within" else
                        "undecided" if "undecided" in (b[lo], b[hi]) else
                        "1% to 10%" if b[hi] == "within" else "above 10%")
                bound = "below" in err
                rows.append((order, key, p["dF"], p["G"], err["below"] if bound else err["value"],
                             bound, band))
    return rows


def orders_fig(doc):
    """The matplotlib Figure of the order-by-order map (not saved; the caller closes it): rows
    amplitude (semi-major axis) and nu, columns order 1 and order 2; each point of the (dF, G)
    plane coloured by its error's band (below 1%, 1% to 10%, above 10%), its error written
    beside it ("<" an upper bound: the error is below the full model's resolution), and the 1%
    and 10% contours (triangulated in (log dF, G)) where the errors cross them."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .figures import STYLE
    rows = orders_table(doc)
    levels = [float(x) for x in doc["levels"]]
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(2, 2, figsize=(11, 8), constrained_layout=True, sharex=True,
                                 sharey=True)
        for i, (key, what) in enumerate((("amplitude", "semi-major axis"),
                                         ("frequency", r"shift $\nu$"))):
            for j, order in enumerate(("order1", "order2")):
                ax = axes[i, j]
                use = [r for r in rows if r[0] == order and r[1] == key]
                for band, colour in BAND_COLOURS.items():
                    sel = [r for r in use if r[6] == band]
                    if sel:
                        ax.scatter([r[2] for r in sel], [r[3] for r in sel], s=110, marker="s",
                                   color=colour, edgecolors="k", linewidths=0.3, label=band)
                for r in use:
                    ax.annotate(("<" if r[5] else "") + f"{r[4]:.1g}", (r[2], r[3]),
                                textcoords="offset points", xytext=(0, 8), ha="center",
                                fontsize=6)
                drawn = []
                if len(use) >= 4:
                    x = np.array([r[2] for r in use], float)
                    y = np.array([r[3] for r in use], float)
                    z = np.log10(np.array([r[4] for r in use], float))
                    for L, ls in zip(levels, ("--", "-")):
                        if z.min() < math.log10(L) < z.max():
                            try:
                                # the grid is coarse in dF (ratios up to 2.5): a wider edge than the
                                # state map's, so the contour spans neighbouring columns
                                ax.tricontour(_triangulation(x, y, 0.6), z,
                                              levels=[math.log10(L)],
                                              colors="k", linestyles=ls, linewidths=1.2)
                                drawn.append(f"{L:.0%}")
                            except (ValueError, RuntimeError):
                                pass        # degenerate triangulation (collinear points)
                worst = max((r[4] for r in use), default=None)
                title = f"order {order[-1]}: error of the {what}"
                title += (f"\n(contours: {', '.join(drawn)})" if drawn else
                          f"\n(no crossing: at most {worst:.1g})" if worst is not None else "")
                ax.set_title(title)
                ax.set_xscale("log")
                ax.set_xlabel(r"$\Delta\mathcal{F}$")
                ax.set_ylabel(r"$\mathcal{G}$")
                if use:
                    xs, ys = [r[2] for r in use], [r[3] for r in use]
                    ax.set_xlim(min(xs) / 1.5, max(xs) * 1.5)
                    ax.set_ylim(min(ys) - 0.6, max(ys) * 1.1 + 0.8)
        handles = [plt.Line2D([], [], marker="s", ls="", color=c, markeredgecolor="k",
                              label=b) for b, c in BAND_COLOURS.items()]
        handles += [plt.Line2D([], [], ls="--", color="k", label="1%"),
                    plt.Line2D([], [], ls="-", color="k", label="10%")]
        axes[0, 1].legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0))
        fig.canvas.draw()
    return fig


def orders_figure(doc, out_dir, name: str = ORDERS_FIGURE_NAME) -> list:
    """Save <name>.png and <name>.pdf of :func:`orders_fig` into out_dir, each only if what it
    shows changed (``artifacts.figures.save``); returns [(path, "wrote" | "unchanged")]."""
    import matplotlib.pyplot as plt

    from artifacts.figures import save

    from .figures import STYLE
    fig = orders_fig(doc)
    try:
        with plt.rc_context(STYLE):
            return save(fig, out_dir, name, **SAVEFIG)
    finally:
        plt.close(fig)
