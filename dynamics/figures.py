"""The paper's Figs. 2-7, drawn from computed data (matplotlib, Agg; PNG and PDF).

Line styles follow the captions: solid = stable (or neutrally stable), dash-dotted = unstable but
(neutrally) stable under perturbations parallel to the state's plane, dashed = unstable; the
stability of every plotted point comes from the 4x4 linearisation (:mod:`dynamics.states`).
With shear, amplitudes are scaled by G and rates/frequencies by G^2 (computed at G = 1).
"""
from __future__ import annotations

import io
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402
import numpy as np  # noqa: E402

from derivation.artifacts import atomic_write_bytes  # noqa: E402

from . import closed_forms as cf  # noqa: E402
from . import continuation as co  # noqa: E402
from . import ellipse as el  # noqa: E402
from . import shapes  # noqa: E402
from . import states as st  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_OUT = ROOT / "figures"
STYLE = {"stable": "-", "planar": "-.", "unstable": "--"}
LAM_RANGE = (-0.004, 0.05)          # dF/G^2 window of Fig. 6
plt.rcParams.update({"font.size": 9, "axes.titlesize": 9, "mathtext.fontset": "cm"})


def _save(fig, out, name):
    """Write ``fig`` as PNG and PDF (atomically) into ``out``; returns the paths."""
    paths = []
    for ext in ("png", "pdf"):
        buf = io.BytesIO()
        # no creation date in the PDF: the same data give the same bytes
        meta = {"CreationDate": None} if ext == "pdf" else {}
        fig.savefig(buf, format=ext, dpi=200 if ext == "png" else None, bbox_inches="tight",
                    metadata=meta)
        path = Path(out) / f"{name}.{ext}"
        atomic_write_bytes(path, buf.getvalue())
        paths.append(path)
    plt.close(fig)
    return paths


def _styled(ax, x, y, kinds, color, label=None, **kw):
    """Plot y(x) in segments of equal stability kind, each in its caption line style."""
    kinds = list(kinds)
    start = 0
    first = True
    for i in range(1, len(kinds) + 1):
        if i == len(kinds) or kinds[i] != kinds[start]:
            j = min(i + 1, len(kinds))       # overlap one point so segments join
            ax.plot(x[start:j], y[start:j], STYLE[kinds[start]], color=color,
                    label=label if first else None, **kw)
            first = False
            start = i


def _projection(ax, m, A, G, n=16, tip_color="tab:blue"):
    """Horizontal projections of the centreline at n equally spaced times (greyscale) and the
    tip orbit (dotted)."""
    ph = np.linspace(0, 2 * np.pi, n, endpoint=False)
    r = shapes.centreline(m, A, G, ph)
    greys = plt.cm.Greys(np.linspace(0.35, 0.95, n))
    for k in range(n):
        ax.plot(r[k, :, 0], r[k, :, 1], "-", color=greys[k], lw=0.8)
    tip = shapes.tip_orbit(m, A, G)
    ax.plot(tip[:, 0], tip[:, 1], ":", color=tip_color, lw=1.4)
    ax.plot([G * m.ell(1.0)], [0], "+", color="k", ms=4)
    ax.set_aspect("equal")


# ---------------------------------------------------------------------------------------------
# Fig. 2: steady deflection
# ---------------------------------------------------------------------------------------------
def fig2(c, out):
    """Fig. 2: steady deflection ell(s; F) for several F (a) and the tip deflection ell(1; F) (b),
    eqs. (steady bvp, ell solution); the region F > Fc shaded."""
    from derivation.deflection import ell, ell_tip
    Fc = c.real("Fc")
    s = np.linspace(0, 1, 201)
    Fs = [0, 10, 20, 30, 40]
    fig, ax = plt.subplots(figsize=(3.4, 2.8))
    ins = ax.inset_axes([0.1, 0.45, 0.4, 0.45])
    colors = plt.cm.viridis(np.linspace(0, 0.9, len(Fs)))
    for F, col in zip(Fs, colors):
        y = ell(s, F)
        ax.plot(s, y, color=col, label=fr"$\mathcal{{F}}={F}$")
        if F:
            ins.plot(s, y, color=col)
    lo = min(ell(s, F).min() for F in Fs[2:])
    hi = max(ell(s, F).max() for F in Fs[2:])
    ins.set_ylim(lo - 0.1 * (hi - lo), hi + 0.1 * (hi - lo))     # stretched: F = 10 leaves it
    ins.set_title("$\\mathcal{F}\\neq0$ (stretched)", fontsize=7)
    ins.tick_params(labelsize=6)
    ax.set_xlabel("$s$")
    ax.set_ylabel(r"$\ell(s)$")
    ax.legend(fontsize=7, loc="lower right")
    paths = _save(fig, out, "fig2a")

    F = np.linspace(0, 60, 601)
    fig, ax = plt.subplots(figsize=(3.4, 2.8))
    ax.plot(F, [ell_tip(x) for x in F], "k-")
    ax.axvspan(Fc, F[-1], color="0.85")
    ax.axvline(Fc, color="0.5", lw=0.6)
    ax.text(Fc + 1, ax.get_ylim()[1] * 0.9, r"$\mathcal{F}>\mathcal{F}_c$", fontsize=8)
    ax.set_xlim(F[0], F[-1])
    ax.set_xlabel(r"$\mathcal{F}$")
    ax.set_ylabel(r"$\ell(1)$")
    return paths + _save(fig, out, "fig2b")


# ---------------------------------------------------------------------------------------------
# Fig. 3: linear elliptical whirling cones
# ---------------------------------------------------------------------------------------------
def fig3(c, out):
    """Fig. 3: linear elliptical whirling e^(i omega t) varphi(s) A + c.c. (eq. linear homogeneous
    threshold) for three A: planar beating, circular whirling, a non-circular ellipse."""
    m = shapes.modes(c)
    amp = 0.12
    cases = [("(a) beating", amp * np.array([1, 0])),
             ("(b) circular whirling", amp / np.sqrt(2) * np.array([1, 1j])),
             ("(c) elliptical whirling", amp / np.sqrt(1.25) * np.array([1, 0.5j]))]
    fig = plt.figure(figsize=(7.0, 3.0))
    s = np.linspace(0, 1, 81)
    ph = np.linspace(0, 2 * np.pi, 12, endpoint=False)
    for k, (title, A) in enumerate(cases):
        ax = fig.add_subplot(1, 3, k + 1, projection="3d")
        r = shapes.centreline(m, A, 0.0, ph, s)
        greys = plt.cm.Greys(np.linspace(0.3, 0.9, len(ph)))
        for j in range(len(ph)):
            ax.plot(r[j, :, 0], r[j, :, 1], r[j, :, 2], color=greys[j], lw=0.7)
        for sk in (0.25, 0.5, 0.75, 1.0):
            orb = shapes.centreline(m, A, 0.0, np.linspace(0, 2 * np.pi, 100), [sk])[:, 0]
            ax.plot(orb[:, 0], orb[:, 1], orb[:, 2], ":", color="tab:blue", lw=0.8)
            # circles: where each point is at the same instant (phase lag along the filament)
            p0 = shapes.centreline(m, A, 0.0, [0.0], [sk])[0, 0]
            ax.scatter([p0[0]], [p0[1]], [p0[2]], s=10, facecolors="none", edgecolors="tab:red")
        lim = 2.2 * amp
        ax.set_xlim(-lim, lim)
        ax.set_ylim(-lim, lim)
        ax.set_zlim(0, 1)
        ax.set_xlabel("$x$", labelpad=-8)
        ax.set_ylabel("$y$", labelpad=-8)
        ax.set_zlabel("$z$", labelpad=-8)
        ax.tick_params(labelsize=5, pad=-3)
        ax.set_title(title)
    return _save(fig, out, "fig3")


# ---------------------------------------------------------------------------------------------
# Fig. 4: shear-free bifurcation diagram
# ---------------------------------------------------------------------------------------------
def _shear_free_data(c, dFs):
    beat, whirl = [(0.0, 0.0, "planar")], [(0.0, 0.0, "stable", np.zeros(2))]   # born at dF = 0
    for dF in dFs[dFs > 0]:
        B, nu = cf.free_beating(c, dF)
        A, nu = st.solve(np.array([B, 0j]), nu, dF, 0.0, c, fix=0)
        beat.append((dF, np.sqrt(el.norm2(A)), st.stability(A, nu, dF, 0.0, c).kind))
        A0, nu0 = st.circular_guess(c, dF, +1)
        A, nu = st.solve(A0, nu0, dF, 0.0, c, fix=1)
        whirl.append((dF, np.sqrt(el.norm2(A)), st.stability(A, nu, dF, 0.0, c).kind, A))
    return beat, whirl


def fig4(c, out):
    """Fig. 4: shear-free bifurcation diagram |A| against dF (eqs. beating free, whirling free),
    line styles from the computed stability; insets: clockwise and counter-clockwise whirling."""
    m = shapes.modes(c)
    dFs = np.linspace(-1, 1, 201)
    triv = [st.stability(np.zeros(2), 0.0, dF, 0.0, c).kind for dF in dFs]
    beat, whirl = _shear_free_data(c, dFs)
    fig, ax = plt.subplots(figsize=(4.6, 3.4))
    _styled(ax, dFs, np.zeros_like(dFs), triv, "k", label="vertical state")
    _styled(ax, np.array([b[0] for b in beat]), np.array([b[1] for b in beat]),
            [b[2] for b in beat], "tab:orange", label="beating")
    _styled(ax, np.array([w[0] for w in whirl]), np.array([w[1] for w in whirl]),
            [w[2] for w in whirl], "tab:blue", label="circular whirling")
    ax.set_xlabel(r"$\Delta\mathcal{F}$")
    ax.set_ylabel(r"$|\bar{\mathbf{A}}|$")
    ax.set_xlim(-1, 1)
    ax.legend(fontsize=7, loc="lower right", bbox_to_anchor=(1.0, 0.06))
    A = whirl[-1][3]
    for k, (pos, sign, title) in enumerate((([0.06, 0.62, 0.3, 0.33], +1, "clockwise"),
                                            ([0.06, 0.22, 0.3, 0.33], -1, "counter-clockwise"))):
        ins = ax.inset_axes(pos)
        _projection(ins, m, A * np.array([1, sign]), 0.0)
        ins.set_xticks([])
        ins.set_yticks([])
        ins.set_title(title, fontsize=6, pad=1)
    return _save(fig, out, "fig4")


# ---------------------------------------------------------------------------------------------
# Fig. 5: transverse beating under longitudinal perturbations
# ---------------------------------------------------------------------------------------------
def fig5(c, out):
    """Fig. 5: growth rates of transverse beating under longitudinal perturbations, the roots of
    eq. (quadratic ax trans) against the 4x4 eigenvalues; dF_W marked."""
    lp, lw = cf.dF_perp(c), cf.dF_W(c)
    lams = np.linspace(lp, 2.2 * lw, 600)[1:]
    roots = []
    for lam in lams:
        s = st.beating_state(c, lam, 1.0, "y")
        L = st.linearisation(s.A, s.nu, lam, 1.0, c)[:2, :2]   # longitudinal (out-of-plane) block
        ev = np.linalg.eigvals(L)
        roots.append(ev[np.lexsort((-ev.imag, -ev.real))])
    roots = np.array(roots)
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(3.6, 4.0), sharex=True)
    for k, col in enumerate(("tab:blue", "tab:red")):
        a1.plot(lams, roots[:, k].real, color=col, label=fr"$\sigma^{{({k + 1})}}$")
        a2.plot(lams, roots[:, k].imag, color=col)
    cfr = cf.out_of_plane_rates(c, lams[::40], 1.0, "y")
    a1.plot(lams[::40], cfr[:, 0].real, "k.", ms=3, label="eq. (quadratic ax trans)")
    a1.plot(lams[::40], cfr[:, 1].real, "k.", ms=3)
    a2.plot(lams[::40], cfr[:, 0].imag, "k.", ms=3)
    a2.plot(lams[::40], cfr[:, 1].imag, "k.", ms=3)
    for a in (a1, a2):
        a.axhline(0, color="0.6", lw=0.5)
        a.axvline(lw, color="0.6", lw=0.5, ls=":")
    a1.text(lw, a1.get_ylim()[0] * 0.9, r" $\Delta\mathcal{F}^W$", fontsize=7)
    a1.set_ylabel(r"$\mathrm{Re}\,\sigma/\mathcal{G}^2$")
    a2.set_ylabel(r"$\mathrm{Im}\,\sigma/\mathcal{G}^2$")
    a2.set_xlabel(r"$\Delta\mathcal{F}/\mathcal{G}^2$")
    a1.legend(fontsize=7)
    return _save(fig, out, "fig5")


# ---------------------------------------------------------------------------------------------
# Figs. 6 and 7: with shear
# ---------------------------------------------------------------------------------------------
def diagram(c):
    """The bifurcation diagram with shear (continuation in dF/G^2 with stability), Hopf points added."""
    D = co.bifurcation_diagram(c, *LAM_RANGE, n_points=400)
    hopf = {p.kind: p.lam for p in D.steady.special}
    return D, hopf


def _with_hopf(br, lam_h):
    """Append the Hopf point (A = 0) where a beating branch is born."""
    lam = np.append(br.lam, lam_h)
    amp = np.append(br.amplitude, 0.0)
    return lam, amp, list(br.kind) + [br.kind[-1]]


MARKS = {"e": ("steady deflection", 0.0), "f": ("transverse beating", 0.005),
         "g": ("clockwise elliptical whirling", 0.02),
         "h": ("counter-clockwise elliptical whirling", 0.02)}


def _panel_a(ax, c, D, hopf):
    _styled(ax, D.steady.lam, D.steady.amplitude, D.steady.kind, "k", label="steady deflection")
    lam, amp, k = _with_hopf(D.longitudinal, hopf["hopf (longitudinal)"])
    _styled(ax, lam, amp, k, "tab:orange", label="longitudinal beating")
    lam, amp, k = _with_hopf(D.transverse, hopf["hopf (transverse)"])
    _styled(ax, lam, amp, k, "tab:green", label="transverse beating")
    _styled(ax, D.whirling_cw.lam, D.whirling_cw.amplitude, D.whirling_cw.kind, "tab:blue",
            label="elliptical whirling")
    for key, (name, lam) in MARKS.items():
        if key == "h":
            continue
        s = next(x for x in st.states_at(c, lam, 1.0) if x.name == name)
        y = np.sqrt(el.norm2(s.A))
        ax.plot([lam], [y], "o", mfc="none", mec="k", ms=5)
        ax.annotate(f"({key})" if key != "g" else "(g,h)", (lam, y), textcoords="offset points",
                    xytext=(3, 4), fontsize=7)
    ax.set_xlim(*LAM_RANGE)
    ax.set_xlabel(r"$\Delta\mathcal{F}/\mathcal{G}^2$")
    ax.set_ylabel(r"$|\bar{\mathbf{A}}|/\mathcal{G}$")
    ax.legend(fontsize=6, loc="upper left")


def _tb_curve(D, hopf):
    tb = D.transverse
    return np.append(tb.lam, hopf["hopf (transverse)"]), list(tb.kind) + [tb.kind[-1]]


def _panel_b(ax, D, hopf):
    lam, k = _tb_curve(D, hopf)
    _styled(ax, lam, np.ones_like(lam), k, "tab:green", label="transverse beating")
    ew = D.whirling_cw
    _styled(ax, ew.lam, ew.eccentricity, ew.kind, "tab:blue", label="elliptical whirling")
    ax.set_xlim(*LAM_RANGE)
    ax.set_ylim(0, 1.05)
    ax.set_xlabel(r"$\Delta\mathcal{F}/\mathcal{G}^2$")
    ax.set_ylabel("eccentricity")
    ax.legend(fontsize=6, loc="lower left")


def _panel_c(ax, D, hopf):
    lam, k = _tb_curve(D, hopf)
    _styled(ax, lam, np.full_like(lam, 90.0), k, "tab:green", label="transverse beating")
    for br, col, lab in ((D.whirling_cw, "tab:blue", "clockwise"),
                         (D.whirling_ccw, "tab:purple", "counter-clockwise")):
        _styled(ax, br.lam, np.degrees(br.angle), br.kind, col, label=f"{lab} elliptical whirling")
    ax.set_xlim(*LAM_RANGE)
    ax.set_xlabel(r"$\Delta\mathcal{F}/\mathcal{G}^2$")
    ax.set_ylabel("major-axis angle from $\\mathbf{e}_x$ (deg)")
    ax.legend(fontsize=6)


def _panel_d(ax, D, hopf):
    tb = D.transverse
    _styled(ax, tb.lam, tb.nu, tb.kind, "tab:green", label="transverse beating")
    ew = D.whirling_cw
    _styled(ax, ew.lam, ew.nu, ew.kind, "tab:blue", label="elliptical whirling")
    ax.set_xlim(*LAM_RANGE)
    ax.set_xlabel(r"$\Delta\mathcal{F}/\mathcal{G}^2$")
    ax.set_ylabel(r"$\nu/\mathcal{G}^2$")
    ax.legend(fontsize=6)


def _panel_shape(ax, c, m, key):
    name, lam = MARKS[key]
    s = next(x for x in st.states_at(c, lam, 1.0) if x.name == name)
    if key == "e":
        ss = np.linspace(0, 1, 101)
        ax.plot(m.ell(ss), ss, "k-")
        ax.set_xlabel(r"$x/\mathcal{G}$")
        ax.set_ylabel("$z$")
    else:
        _projection(ax, m, s.A, 1.0)
        if key == "f":                         # narrow: the beating is transverse
            ax.xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(2))
        ax.tick_params(labelsize=7)
        ax.set_xlabel(r"$x/\mathcal{G}$")
        ax.set_ylabel(r"$y/\mathcal{G}$")
    ax.set_title(f"({key}) {name}, $\\Delta\\mathcal{{F}}/\\mathcal{{G}}^2={lam:g}$", fontsize=7)


def fig6(c, out, D=None):
    """Fig. 6a-h: bifurcation diagram with shear, eccentricity, major-axis angle and frequency
    correction of transverse beating and elliptical whirling, and four filament motions."""
    D, hopf = diagram(c) if D is None else D
    m = shapes.modes(c)
    panels = {"a": lambda ax: _panel_a(ax, c, D, hopf), "b": lambda ax: _panel_b(ax, D, hopf),
              "c": lambda ax: _panel_c(ax, D, hopf), "d": lambda ax: _panel_d(ax, D, hopf)}
    for key in "efgh":
        panels[key] = (lambda k: lambda ax: _panel_shape(ax, c, m, k))(key)
    paths = []
    fig, axes = plt.subplots(2, 4, figsize=(13, 6.2))
    for ax, key in zip(axes.flat, "abcdefgh"):
        panels[key](ax)
        if key in "abcd":                      # (e-h) carry their label in the title
            ax.text(-0.16, 1.04, f"({key})", transform=ax.transAxes, fontsize=9, weight="bold")
    fig.tight_layout()
    paths += _save(fig, out, "fig6")
    for key in "abcdefgh":
        fig, ax = plt.subplots(figsize=(3.6, 3.0))
        panels[key](ax)
        paths += _save(fig, out, f"fig6{key}")
    return paths


def fig7(c, out, D=None):
    """Fig. 7: growth rates sigma along the elliptical-whirling branch (Goldstone mode at 0)."""
    D, _ = diagram(c) if D is None else D
    ew = D.whirling_cw
    ev = ew.eigenvalues
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(3.6, 4.0), sharex=True)
    rest = np.array([np.delete(e, np.argmin(np.abs(e - g))) for e, g in zip(ev, ew.goldstone)])
    a1.plot(ew.lam, ew.goldstone.real, "-", color="0.4", lw=1, label="Goldstone (phase shift)")
    a2.plot(ew.lam, ew.goldstone.imag, "-", color="0.4", lw=1)
    for k, col in enumerate(("tab:blue", "tab:red", "tab:green")):
        a1.plot(ew.lam, rest[:, k].real, ".", color=col, ms=2, label="other rates" if k == 0 else None)
        a2.plot(ew.lam, rest[:, k].imag, ".", color=col, ms=2)
    a1.legend(fontsize=7)
    for a in (a1, a2):
        a.axhline(0, color="0.6", lw=0.5)
    a1.set_ylabel(r"$\mathrm{Re}\,\sigma/\mathcal{G}^2$")
    a2.set_ylabel(r"$\mathrm{Im}\,\sigma/\mathcal{G}^2$")
    a2.set_xlabel(r"$\Delta\mathcal{F}/\mathcal{G}^2$")
    a1.set_xlim(cf.dF_W(c) * 0.95, LAM_RANGE[1])
    return _save(fig, out, "fig7")


def make_all(c, out=None):
    """Write every figure into ``out`` (default figures/); returns the paths written."""
    out = DEFAULT_OUT if out is None else Path(out)
    D = diagram(c)
    paths = []
    paths += fig2(c, out)
    paths += fig3(c, out)
    paths += fig4(c, out)
    paths += fig5(c, out)
    paths += fig6(c, out, D)
    paths += fig7(c, out, D)
    return paths
