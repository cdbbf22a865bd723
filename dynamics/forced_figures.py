"""Figures of the forced filament (oscillatory shear near resonance; ``dynamics.forced``).

``write_all(out_dir)`` writes

* ``fig_forced_response.png/.pdf``: resonance response |B| (complex tip amplitude of the
  e^(i Omega t) harmonic) against the detuning Omega - omega, (a) above the threshold (dF > 0,
  the unforced filament whirls) for several forcing amplitudes G_o: the planar branch of
  eq. (response cubic) (large dots where stable, small where not) and the non-planar locked branch
  continued from the whirling detuning (solid where stable, dotted where not); (b) below the threshold (dF < 0), where the planar response is the only one;
* ``fig_forced_locking.png/.pdf``: the locking region in the (detuning, G_o) plane at dF > 0:
  shaded where a stable planar (orange) or only a stable non-planar (blue) locked state exists,
  white where none does (the motion drifts relative to the forcing), with the boundaries of the
  planar branch: folds (eq. fold), in-plane Hopf (eq. hopf), transverse pitchfork and Hopf; and
  those of the non-planar branch found by continuation (fold: open squares, Hopf: triangles).

matplotlib with the Agg backend; PDFs without a creation date (reproducible bytes).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from . import forced

DF_ABOVE = 0.1
DF_BELOW = -0.1
GOS = (0.01, 0.03, 0.1, 0.3)


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _save(fig, out_dir, name):
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    for ext in ("png", "pdf"):
        p = out_dir / f"{name}.{ext}"
        tmp = p.with_name(p.name + ".tmp")
        kw = {"metadata": {"CreationDate": None}} if ext == "pdf" else {"metadata": {"Software": None}}
        fig.savefig(tmp, format=ext, dpi=150, bbox_inches="tight", **kw)
        tmp.replace(p)
        paths.append(p)
    return paths


def _plot_planar(ax, rows, color, label):
    """Planar response rows as dots (several roots per detuning between folds): large where stable
    in and out of plane, small where not."""
    st = (rows[:, 2] == 1) & (rows[:, 3] == 1)
    ax.plot(rows[st, 0], rows[st, 1], ".", ms=2.5, color=color, label=label)
    ax.plot(rows[~st, 0], rows[~st, 1], ".", ms=0.8, color=color, alpha=0.45)


def _plot_nonplanar(ax, c, Go, color, step):
    """The non-planar locked branch continued both ways from the whirling detuning: solid where
    stable, dotted where not (dynamics.forced.nonplanar_branch)."""
    D0 = forced.whirling_detuning(c, DF_ABOVE)
    seeds = [B for B in forced.steady_states(c, DF_ABOVE, Go, D0) if abs(B[1]) > 0 and B[1].imag >= 0]
    if not seeds:
        return
    for direction in (1, -1):
        rows, _ = forced.nonplanar_branch(c, DF_ABOVE, Go, D0 + direction * np.arange(0, 5.0, step / 2),
                                          seeds[0])
        if not len(rows):
            continue
        st = rows[:, 3] < 0
        ax.plot(rows[:, 0], np.where(st, rows[:, 1], np.nan), "-", lw=1.6, color=color)
        ax.plot(rows[:, 0], np.where(~st, rows[:, 1], np.nan), ":", lw=1.0, color=color)


def response_figure(c, out_dir, n=241):
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    colors = plt.cm.viridis(np.linspace(0, 0.85, len(GOS)))
    D = np.linspace(-2.0, 3.0, n)
    with np.errstate(all="ignore"):
        for Go, col in zip(GOS, colors):
            rows = forced.response_curve(c, DF_ABOVE, Go, D)
            _plot_planar(axes[0], rows, col, f"$G_o$ = {Go:g}")
            _plot_nonplanar(axes[0], c, Go, col, D[1] - D[0])
            rows = forced.response_curve(c, DF_BELOW, Go, D)
            _plot_planar(axes[1], rows, col, f"$G_o$ = {Go:g}")
    axes[0].set_title(f"(a) $\\Delta F$ = {DF_ABOVE:g} (self-oscillating)")
    axes[1].set_title(f"(b) $\\Delta F$ = {DF_BELOW:g} (damped)")
    for ax in axes:
        ax.set_xlabel(r"detuning $\Omega-\omega$")
        ax.set_ylabel(r"$|\mathbf{B}|$ (tip amplitude)")
        ax.legend(fontsize=7, loc="lower right", markerscale=3)
    axes[0].set_ylim(0, None)       # linear: the locked branches near the top are what matters
    axes[1].set_yscale("log")
    axes[0].text(0.02, 0.97, "dots: planar locked states (large: stable, small: unstable)\n"
                 "lines: non-planar locked branch (solid: stable, dotted: unstable)",
                 transform=axes[0].transAxes, va="top", fontsize=7)
    fig.tight_layout()
    paths = _save(fig, out_dir, "fig_forced_response")
    plt.close(fig)
    return paths


def _locking_panel(ax, c, D, G, legend):
    """One (detuning, G_o) panel: the locking map and the planar and non-planar boundaries."""
    from matplotlib.colors import ListedColormap
    with np.errstate(all="ignore"):
        cat = forced.locking_map(c, DF_ABOVE, D, G)
        Ns = np.geomspace(1e-8, 1e-1, 4000)
        fold = forced.fold_curve(c, DF_ABOVE, Ns)
        fine = np.linspace(D[0], D[-1], 400)
        hopf = forced.hopf_curve(c, DF_ABOVE, fine)
        pf, th = forced.transverse_curves(c, DF_ABOVE, Ns, fine)
        nb = forced.nonplanar_boundaries(c, DF_ABOVE, np.linspace(G[0], G[-1], max(8, len(G) // 2)),
                                         step=(D[1] - D[0]) / 10)
    ax.pcolormesh(D, G, cat, cmap=ListedColormap(["white", "#cfe3f5", "#f9d9b5"]), vmin=0, vmax=2,
                  shading="nearest")

    def curve(pts, style, label):
        if len(pts):
            pts = pts[np.argsort(pts[:, 0])]
            keep = (pts[:, 1] <= G[-1]) & (pts[:, 0] >= D[0]) & (pts[:, 0] <= D[-1])
            ax.plot(pts[keep, 0], pts[keep, 1], style, ms=1.2, label=label)
    curve(fold[:, :2], "k.", "fold (planar)")
    curve(hopf, "r--", "Hopf (planar, in plane)")
    curve(pf, "b.", "transverse pitchfork (planar)")
    curve(th, "g:", "transverse Hopf (planar)")
    for kind, style, label in (("fold", "ks", "fold (non-planar)"), ("hopf", "r^", "Hopf (non-planar)"),
                               ("real", "kd", "real crossing (non-planar)")):
        pts = np.array([(d, g) for d, g, k in nb if k == kind]).reshape(-1, 2)
        if len(pts):
            ax.plot(pts[:, 0], pts[:, 1], style, ms=3.5, mfc="none", label=label)
    ax.set_xlim(D[0], D[-1])
    ax.set_ylim(0, G[-1])
    ax.set_xlabel(r"detuning $\Omega-\omega$")
    ax.set_ylabel(r"oscillatory shear amplitude $G_o$")
    if legend:
        ax.legend(fontsize=6, loc="upper left", markerscale=2)


def locking_figure(c, out_dir, nD=61, nG=41, Go_max=0.4):
    """(a) the locking region over (detuning, G_o) in [-2, 3] x [0, Go_max]; (b) a zoom on the
    tip of the tongue at the whirling detuning (an Adler tongue: it reaches G_o = 0 there)."""
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    _locking_panel(axes[0], c, np.linspace(-2.0, 3.0, nD), np.linspace(Go_max / nG, Go_max, nG), True)
    D0 = forced.whirling_detuning(c, DF_ABOVE)
    zD = np.linspace(D0 - 0.4, D0 + 0.4, max(nD // 2, 11))
    zG = np.linspace(0.03 / nG, 0.03, max(nG // 2, 8))
    _locking_panel(axes[1], c, zD, zG, False)
    axes[0].set_title(f"(a) locking region, $\\Delta F$ = {DF_ABOVE:g} (orange: planar locked, blue: "
                      "non-planar locked, white: drifting)", fontsize=8)
    axes[1].set_title("(b) tip of the tongue at the free whirling frequency", fontsize=8)
    fig.tight_layout()
    paths = _save(fig, out_dir, "fig_forced_locking")
    plt.close(fig)
    return paths


def write_all(out_dir, coefficients=None, quick=False):
    """Write fig_forced_response and fig_forced_locking (PNG, PDF) into ``out_dir``; returns the
    paths.  ``quick`` uses coarse grids (for tests)."""
    c = forced.load_coefficients(coefficients)
    if quick:
        return response_figure(c, out_dir, n=41) + locking_figure(c, out_dir, nD=15, nG=10)
    return response_figure(c, out_dir) + locking_figure(c, out_dir)
