"""Built-in subcommands of ``python -m fullmodel`` (registered with :func:`cli.subcommand`).

Every printed number is rounded to the decade of its estimated error (``coefficients.significant``);
the error estimate is the difference between two resolutions N and N_check unless said otherwise.
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from .cli import (MAX_N, MIN_N, Report, UsageError, bounded_float, bounded_floats, drag, resolution,
                  subcommand)
from .coefficients import MEANING, NAMES, coefficients, significant
from .model import DISTRIBUTED, FORCE_MAX, G_MAX_CONTINUATION, G_MAX_STEADY, TIP
from .setup import Unsupported, refusal, setup

#: the problem every subcommand answers by default (``--scenario NAME``)
SCENARIO = "steady-shear"

#: the committed validity map (computed by `python -m validation sweep ... --map-data FILE`)
MAP_DATA = Path(__file__).resolve().parent.parent / "figures" / "fullmodel_validity.json"

GROWTH = "growth rate lambda of perturbations e^(lambda t) (time unit: the paper's viscous bending time)"


def _check_resolution(N):
    """The comparison resolution: 3N/4 (>= 12, and < N)."""
    Nc = max(12, (3 * N) // 4)
    if Nc >= N:
        raise UsageError(f"N = {N} is too small for an error estimate (need N >= {MIN_N + 1})")
    return Nc


def _complex_entry(z, err):
    if isinstance(z, (float, np.floating)):
        return {"re": significant(z, err), "error": float(f"{err:.1g}")}
    z = complex(z)
    return {"re": significant(z.real, err), "im": significant(z.imag, err), "error": float(f"{err:.1g}")}


def _typed(name, value):
    """Fc and omega are real; the other coefficients complex."""
    return float(np.real(value)) if name in ("Fc", "omega") else complex(value)


def _fmt_complex(z, err):
    z = complex(z)
    if abs(z.imag) <= err:          # real within its error: print it as real
        return significant(z.real, err)
    im = significant(z.imag, err)
    sign = "" if im.startswith("-") else "+"
    return f"{significant(z.real, err)} {sign}{im}i"


def _meanings(s):
    """:data:`coefficients.MEANING` for problem ``s``: Fc named as its load (meaning, units)."""
    out = dict(MEANING)
    a = s.problem.actuation
    out["Fc"] = (f"shear-free critical value of F, the {a.meaning} (units {a.units}); "
                 "lambda = +- i omega there")
    return out


def problem_setup(args, command, G=()):
    """The :class:`fullmodel.setup.Setup` of ``--scenario``, or one line (UsageError, exit 2)
    when ``command`` cannot answer it; a missing ``--drag`` becomes the problem's own c."""
    try:
        s = setup(args.scenario)
    except Unsupported as exc:
        raise UsageError(str(exc)) from None
    why = refusal(s, command, G)
    if why:
        raise UsageError(why)
    if getattr(args, "drag", "absent") is None:
        args.drag = s.c
    if getattr(args, "N", "absent") is None:
        args.N = N_DEFAULT[s.actuation]
    return s


#: the default resolution of each actuation: the distributed load's modes (entire functions, not
#: exponential polynomials) need more nodes for the same digits (measured: xi to 3e-13 at N = 40
#: against N_check = 30, 3e-10 at N = 32 against 24)
N_DEFAULT = {TIP: 32, DISTRIBUTED: 40}


def _common(parser, N_default=None):
    parser.add_argument("--drag", type=drag, default=None, metavar="C",
                        help="drag anisotropy c of the resistive-force law (I - c t t), in [0, 1); "
                             "default the problem's (1/2, the paper's, for every registered one)")
    parser.add_argument("--N", type=resolution, default=N_default,
                        help=f"Chebyshev resolution in s (default {N_DEFAULT[TIP]}; "
                             f"{N_DEFAULT[DISTRIBUTED]} for the distributed load); the error "
                             "estimate compares with N_check = 3N/4")


def _independent_checks(c, N, actuation=TIP):
    """alpha, beta without the normal form: exact whirling (beta) and beating (alpha + beta)."""
    from .beating import alpha_beta_from_beating
    from .normalform import alpha_beta
    from .stability import threshold_G0
    from .whirling import beta_from_whirling
    Fc, omega, gamma = threshold_G0(N, c, actuation=actuation)
    alpha, beta = alpha_beta(N, Fc, c, actuation)
    b_w, _, cols_w = beta_from_whirling(N, c, Fc, omega, gamma, actuation=actuation)
    ab, _, cols_b = alpha_beta_from_beating(min(N, 24), 8, c, Fc, omega, gamma,
                                            actuation=actuation)
    a_ind = ab - b_w
    # Richardson uncertainty: last stage minus the best of the previous stage
    err_w = abs(cols_w[-1][0] - cols_w[-2][-1])
    err_b = abs(cols_b[-1][0] - cols_b[-2][-1])
    return {
        "method": "beta from exact circular whirling (rotating-frame steady state), alpha + beta from exact "
                  "planar beating (Fourier collocation in time, 8 points, N <= 24), both extrapolated to zero "
                  "amplitude by Richardson in a^2; error = last Richardson correction",
        "beta_whirling": _complex_entry(b_w, max(err_w, 1e-14 * abs(b_w))),
        "alpha_beating_minus_whirling": _complex_entry(a_ind, max(err_w + err_b, 1e-14 * abs(a_ind))),
        "relative_difference_from_normal_form": {"alpha": float(f"{abs(a_ind - alpha) / abs(alpha):.1e}"),
                                                 "beta": float(f"{abs(b_w - beta) / abs(beta):.1e}")},
    }


@subcommand("coefficients", "gamma, xi_par, xi_perp, alpha, beta (and Fc, omega; kappa for a harmonic "
            "flow) from the full model", scenario=SCENARIO)
def _coefficients(parser):
    _common(parser)
    parser.add_argument("--checks", action="store_true",
                        help="also compute alpha, beta without the normal form (exact whirling and "
                             "beating extrapolated in amplitude; a few seconds more)")

    def run(args):
        s = problem_setup(args, "coefficients")
        N = args.N
        Nc = _check_resolution(N)
        est = coefficients(args.drag, N=N, N_check=Nc, actuation=s.actuation)
        meaning = _meanings(s)
        # the problem's own coefficients (its amplitude equation's layout), Fc and omega first
        names = [k for k in NAMES if k in ("Fc", "omega") or k in s.problem.complex_parameters]
        data = {
            "what": "amplitude-equation coefficients computed from the full model (no multiple scales)",
            "normalisation": "A is the complex tip amplitude: r - s e_z ~ A e^(i omega t) varphi(s) + c.c., "
                             "varphi(1) = 1; " + GROWTH,
            "scenario": s.name, "load": s.load, "drag_c": args.drag, "G": 0.0,
            "resolution": {"N": N, "N_check": Nc},
            "error_estimate": f"|value(N = {N}) - value(N = {Nc})|, floored at 1e-14 |value|; values "
                              "rounded to the decade of that error",
            "values": {k: dict(_complex_entry(_typed(k, est[k].value), est[k].error), meaning=meaning[k])
                       for k in names},
        }
        lines = [f"full model, {s.name}, drag c = {args.drag:g}, N = {N} (error: difference with "
                 f"N = {Nc}); {s.load}"]
        for k in names:
            v = est[k]
            if k in ("Fc", "omega"):
                s_ = significant(complex(v.value).real, v.error)
            else:
                s_ = _fmt_complex(v.value, v.error)
            lines.append(f"{k:8s}= {s_}   [error {v.error:.1g}]")
        if "kappa" in s.problem.complex_parameters:
            from .response import kappa_estimate
            kappa, err = kappa_estimate(N, Nc, args.drag)
            data["values"]["kappa"] = dict(
                _complex_entry(kappa, err), meaning="forcing coefficient of the harmonic flow, from "
                "the forced linear response (error: change with N_check plus change when the "
                "Richardson offsets are halved)")
            lines.append(f"{'kappa':8s}= {_fmt_complex(kappa, err)}   [error {err:.1g}]")
        if args.checks:
            chk = _independent_checks(args.drag, N, s.actuation)
            data["independent_checks"] = chk
            rel = chk["relative_difference_from_normal_form"]
            lines.append(f"checks without the normal form (whirling, beating): alpha differs by "
                         f"{rel['alpha']:.1e}, beta by {rel['beta']:.1e} (relative)")
        return Report(data, "\n".join(lines))
    return run


def _eigen_block(u, F, G, c, block, k, actuation=TIP):
    from .stability import block_components, eigenvalues, pencil
    J, B = pencil(u, F, G, c, block, actuation)
    return eigenvalues(J, B, k=k, ncomp=block_components(block))


@subcommand("eigenvalues", "leading eigenvalues of both symmetry blocks about the exact steady state",
            scenario=SCENARIO)
def _eigenvalues(parser):
    parser.add_argument("--F", type=bounded_float("F", -FORCE_MAX, FORCE_MAX), required=True,
                        help=f"follower-force magnitude F (the scenario's load: the tip force, in "
                             "B/L^2, or the distributed load's density, in B/L^3), between "
                             f"{-FORCE_MAX:g} and {FORCE_MAX:g} (F < 0 pulls; large |F| needs a "
                             "large --N)")
    parser.add_argument("--G", type=bounded_float("G", 0.0, G_MAX_STEADY), default=0.0,
                        help=f"shear rate G, between 0 and {G_MAX_STEADY:g} (default 0)")
    parser.add_argument("--k", type=int, default=4, choices=range(1, 21), metavar="K",
                        help="how many eigenvalues per block, largest real part first (1..20, default 4)")
    _common(parser)

    def run(args):
        from .steady import steady_state
        s = problem_setup(args, "eigenvalues", [args.G])
        N = args.N
        Nc = _check_resolution(N)
        res = {}
        for n in (N, Nc):
            u = steady_state(n, args.F, args.G, args.drag, actuation=s.actuation)
            # a few extra eigenvalues at each resolution, so that the nearest-neighbour match is fair
            res[n] = {b: _eigen_block(u, args.F, args.G, args.drag, b, args.k + 4, s.actuation)
                      for b in ("in", "out")}
        data = {"what": GROWTH, "scenario": s.name, "F": args.F, "load": s.load, "G": args.G,
                "drag_c": args.drag,
                "blocks": {"in": "in-plane perturbations (x, z components; even under y -> -y)",
                           "out": "out-of-plane perturbations (y components; odd under y -> -y)"},
                "resolution": {"N": N, "N_check": Nc},
                "error_estimate": f"distance to the nearest eigenvalue at N = {Nc}",
                "eigenvalues": {}}
        lines = [f"full model, {s.name}, F = {args.F:g} ({s.load}), G = {args.G:g}, drag c = "
                 f"{args.drag:g}, N = {N}; {GROWTH}"]
        for b in ("in", "out"):
            entries = []
            lines.append(f"{b}-plane block:" if b == "in" else "out-of-plane block:")
            for lam in res[N][b][: args.k]:
                err = float(np.min(np.abs(res[Nc][b] - lam))) if len(res[Nc][b]) else np.inf
                if err > 1e-2 * abs(lam):
                    # no counterpart at N_check: the estimate would be meaningless, say so
                    entries.append({"re": None, "im": None, "error": None,
                                    "note": f"not resolved at N_check = {Nc}"})
                    lines.append(f"  (an eigenvalue not resolved at N_check = {Nc}; raise N)")
                    continue
                err = max(err, 1e-14 * abs(lam))
                entries.append(_complex_entry(lam, err))
                lines.append(f"  {_fmt_complex(lam, err)}   [error {err:.1g}]")
            data["eigenvalues"][b] = entries
            if not any(e.get("re") is not None for e in entries):
                # nothing resolved: an empty list is no answer; say so and exit 1
                name = "in-plane" if b == "in" else "out-of-plane"
                hint = f"; raise --N (at most {MAX_N})" if N < MAX_N else f" (N = {MAX_N} is the most)"
                raise RuntimeError(f"no eigenvalue of the {name} block is resolved at F = {args.F:g}, "
                                   f"G = {args.G:g}, N = {N}: none agrees with N_check = {Nc}{hint}")
        return Report(data, "\n".join(lines))
    return run


@subcommand("thresholds", "exact Hopf thresholds F_par(G), F_perp(G) and the weak-shear parabolas",
            scenario=SCENARIO)
def _thresholds(parser):
    parser.add_argument("--G", type=bounded_floats("G", 0.0, G_MAX_CONTINUATION), required=True,
                        help=f"comma-separated shear rates G, each between 0 and {G_MAX_CONTINUATION:g}, "
                             "e.g. 0.5,1,2,4 (continuation from G = 0 in steps <= 0.5: the cost "
                             "grows linearly with the largest G)")
    _common(parser)

    def run(args):
        from .stability import shear_rate2, threshold_G0
        from .thresholds import BLOCK_NAMES, hopf_curve
        s = problem_setup(args, "thresholds", args.G)
        act = s.actuation
        N = args.N
        Nc = _check_resolution(N)
        G = sorted(set(args.G))
        curves = {n: {b: hopf_curve(b, G, c=args.drag, N=n, check_leading="all" if n == N else None,
                                    actuation=act)
                      for b in ("in", "out")} for n in (N, Nc)}
        Fc, omega, gamma = threshold_G0(N, args.drag, actuation=act)
        Fc_lo, omega_lo, _ = threshold_G0(Nc, args.drag, actuation=act)
        Fc_err = max(abs(Fc - Fc_lo), 1e-14 * Fc)
        omega_err = max(abs(omega - omega_lo), 1e-14 * omega)
        data = {"what": "follower force F at which the leading eigenvalue of a block crosses Re lambda = 0 "
                        "about the exact steady sheared state", "scenario": s.name, "load": s.load,
                "drag_c": args.drag,
                "Fc": significant(Fc, Fc_err), "Fc_error": float(f"{Fc_err:.1g}"),
                "omega_c": significant(omega, omega_err), "omega_c_error": float(f"{omega_err:.1g}"),
                "resolution": {"N": N, "N_check": Nc},
                "error_estimate": f"|F(N = {N}) - F(N = {Nc})|, floored at 1e-14 F",
                "parabola": "Fc + (Re xi / Re gamma) G^2 with this model's xi, gamma (eq. thresholds)",
                "leading": "whether the crossing eigenvalue is the rightmost of its block there (a true "
                           "stability threshold); checked at every G by a full eigen-decomposition",
                "omega": "Im lambda of the crossing eigenvalue (angular frequency of the emerging beating)",
                "blocks": {}}
        lines = [f"full model Hopf thresholds, {s.name}, drag c = {args.drag:g}, N = {N} (error: "
                 f"difference with N = {Nc}); {s.load}",
                 f"Fc = {significant(Fc, Fc_err)}, omega = {significant(omega, omega_err)} at G = 0 "
                 f"[errors {Fc_err:.1g}, {omega_err:.1g}]"]
        for b in ("in", "out"):
            xi = -shear_rate2(N, Fc, args.drag, b, actuation=act)[2]
            hi, lo = curves[N][b], curves[Nc][b]
            rows = []
            lines.append(BLOCK_NAMES[b] + ":")
            for i, g in enumerate(hi["G"]):
                F = hi["F"][i]
                err = abs(F - lo["F"][i]) if i < len(lo["F"]) else float("nan")
                err = max(err, 1e-14 * abs(F))
                par = Fc + xi.real / gamma.real * g**2
                rel = abs(par - F) / abs(F - Fc) if F != Fc else 0.0
                rows.append({"G": g, "F": significant(F, err), "omega": significant(hi["omega"][i], err),
                             "error": float(f"{err:.1g}"), "parabola_F": significant(par, err),
                             "parabola_relative_error_in_dF": float(f"{rel:.2g}"),
                             "leading": hi["leading"][i]})
                lines.append(f"  G = {g:g}: F = {significant(F, err)}  (parabola {significant(par, err)}, "
                             f"omega = {significant(hi['omega'][i], err)}) [error {err:.1g}]")
            if hi["stopped"]:
                lines.append("  " + hi["stopped"])
            data["blocks"][b] = {"meaning": BLOCK_NAMES[b], "points": rows, "stopped": hi["stopped"]}
        return Report(data, "\n".join(lines))
    return run


def _g_max(text):
    """--G-max: a shear rate in (0, G_MAX_CONTINUATION]."""
    v = bounded_float("G-max", 0.0, G_MAX_CONTINUATION)(text)
    if v == 0:
        raise argparse.ArgumentTypeError(f"G-max = 0 is out of range (must be between 0 and "
                                         f"{G_MAX_CONTINUATION:g}, 0 excluded)")
    return v


@subcommand("figures", "write fig_fullmodel_thresholds and fig_fullmodel_validity (PNG, PDF; "
                       "into --out-dir DIR)", out_dir="required", scenario=SCENARIO,
            interrupted="figures finished before it are complete, none half-written")
def _figures(parser):
    _common(parser)
    parser.add_argument("--G-max", type=_g_max, default=40.0, dest="G_max",
                        help=f"largest shear rate on the thresholds figure, > 0 and at most "
                             f"{G_MAX_CONTINUATION:g} (default 40)")
    parser.add_argument("--map-data", default=str(MAP_DATA), metavar="FILE",
                        help="validity map data written by `python -m validation sweep "
                             "--map-data` (default "
                             "figures/fullmodel_validity.json, the committed map)")

    def run(args):
        from . import validity
        from .figures import thresholds_figure
        problem_setup(args, "figures")
        try:     # read the map before the (seconds of) thresholds work: a bad file fails at once
            runs = validity.load_map_data(args.map_data)
        except (OSError, ValueError) as exc:
            raise UsageError(f"--map-data: {exc}") from None
        Path(args.out_dir).mkdir(exist_ok=True)
        saved = thresholds_figure(args.out_dir, c=args.drag, N=args.N, G_max=args.G_max)
        saved += validity.validity_figure(runs, args.out_dir)
        data = {"files": [{"path": str(p), "status": status} for p, status in saved]}
        return Report(data, "", saved=saved)
    return run
