"""Subcommands ``orbit`` and ``continue`` of ``python -m fullmodel`` (the full model as a dynamical system).

    python -m fullmodel orbit --dF 0.2 --G 0 --kind whirling --json
    python -m fullmodel continue --dF 0.1 --G 0:8 [--scheduler ADDRESS] [--out-dir DIR] --json

``orbit``: one periodic state by Newton's method (``periodic.orbit_report``: Fourier collocation in
time, or the rotating frame for circular whirling), its tip orbit, frequency and Floquet
multipliers, every number rounded to its error estimate (a second resolution).  ``continue``:
the branches of steady deflection, elliptical whirling, longitudinal and transverse beating in G
at fixed dF (``branches``), one dask task each (a LocalCluster in this process, or the scheduler
at --scheduler), each branch's record written as it finishes and reused by a rerun (the sweep's
keys: parameters and the code hash), and the full model's switch values G_W, G_par, G_perp.
The amplitude equation beside them is the validation stage's (``python -m validation orbit``,
``python -m validation diagram``).
"""
from __future__ import annotations

import argparse
import json
import math

from .cli import UsageError, bounded_float, subcommand
from .coefficients import significant

ORBIT_OBSERVABLES = {
    "radius_mean": "mean horizontal distance of the tip from its mean position (circular "
                   "whirling: the tip circle's radius)",
    "max_abs_x": "max over the period of |x_tip| (x along the flow; includes the steady deflection)",
    "max_abs_y": "max over the period of |y_tip|",
    "semi_major": "semi-major axis of the first harmonic's tip ellipse (X = X0 + A e^(i Omega t) + "
                  "c.c. + ...: the amplitude equation's A, Sec. 3.3)",
    "semi_minor": "semi-minor axis of that ellipse",
    "frequency": "angular frequency Omega of the orbit",
}


def _entry(value, err, meaning=None):
    err = max(float(err), 1e-15 * abs(float(value)))
    out = {"value": significant(value, err), "error": float(f"{err:.1g}")}
    if meaning:
        out["meaning"] = meaning
    return out


def _cplx(z, err):
    z = complex(z)
    return {"re": significant(z.real, err), "im": significant(z.imag, err),
            "error": float(f"{max(err, 1e-15):.1g}")}


def _kind(text):
    from .periodic import KINDS
    if text not in KINDS:
        raise argparse.ArgumentTypeError(f"kind must be one of {', '.join(KINDS)}, got {text!r}")
    return text


def _positive(name, hi):
    check = bounded_float(name, 0.0, hi)

    def parse(text):
        v = check(text)
        if v == 0:
            raise argparse.ArgumentTypeError(f"{name} must be > 0 (got 0)")
        return v
    return parse


def _nt(text):
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"nt must be an even integer, got {text!r}") from None
    if v < 8 or v > 128 or v % 2:
        raise argparse.ArgumentTypeError(f"nt must be an even integer in [8, 128], got {v}")
    return v


def _resolution_options(parser, N=24, n_t=16):
    from .cli import drag, resolution
    parser.add_argument("--N", type=resolution, default=N,
                        help=f"Chebyshev resolution in s (default {N}); the error estimate "
                             "compares with N + 4")
    parser.add_argument("--nt", type=_nt, default=n_t, dest="n_t",
                        help=f"time samples per period, even (default {n_t}); the error estimate "
                             "compares with nt + 8")
    parser.add_argument("--drag", type=drag, default=None, metavar="C",
                        help="drag anisotropy c of (I - c t t), in [0, 1) (default the problem's, 1/2)")


def orbit_data(r: dict) -> dict:
    """The JSON of ``orbit``: ``periodic.orbit_report``'s numbers rounded to their errors."""
    obs = {k: _entry(r["observables"][k], r["errors"][k], ORBIT_OBSERVABLES[k])
           for k in ORBIT_OBSERVABLES}
    fl = r["floquet"]

    def floq(f):
        if f is None:
            return None
        return {"exponents": [dict(_cplx(m, max(e, 1e-12)), trivial=t or None)
                              for m, e, t in zip(f["exponents"], f["exponent_errors"],
                                                 f["trivial"])],
                "multipliers": [_cplx(m, 2 * math.pi / r["observables"]["frequency"]
                                      * max(e, 1e-12) * abs(m))
                                for m, e in zip(f["multipliers"], f["exponent_errors"])],
                "leading_nontrivial_real_part": _entry(complex(f["leading"]).real,
                                                       max(f["margin"], 1e-12)),
                "unresolved": [{"re": f"{complex(m).real:.3g}", "im": f"{complex(m).imag:.3g}"}
                               for m in f.get("unresolved", [])] or None,
                "searched": [{"shift": f"{complex(x['shift']).real:.3g}{complex(x['shift']).imag:+.4g}i",
                              "radius": float(f"{x['radius']:.3g}")} for x in f.get("searched", [])]
                or None,
                "stability": f["stability"]}
    res = r["resolution"]
    return {
        "what": f"periodic state '{r['kind']}' of the full model at F = Fc + dF, shear G, found by "
                "Newton's method (no time stepping, no expansion)",
        "kind": r["kind"], "dF": r["dF"], "G": r["G"], "drag_c": r["c"],
        "Fc": _entry(r["full_model"]["Fc"], abs(r["full_model"]["Fc"] - r["full_model"]["Fc_check"]),
                     "the full model's own Hopf point at G = 0 (F = Fc + dF)"),
        "method": ("rotating frame: R(u, Omega e_z x u) = 0, exact in time" if r["kind"] == "whirling"
                   else "Fourier collocation in time with a phase condition, period unknown"),
        "resolution": res,
        "error_estimate": ("|value(N, nt) - value(N_check, nt_check)|, each at its own Fc; (N, nt) "
                           "raised by (4, 8) until the main observables agree to 1e-8 (the "
                           "ladder in resolution)"
                           if res["n_t"] else "|value(N) - value(N_check)|, each at its own Fc"),
        "observables": obs,
        "nu": _entry(r["nu"], r["nu_error"], "Omega - omega (frequency shift from the own Hopf "
                                             "frequency omega)"),
        "floquet": floq(fl),
        "floquet_in_plane": floq(r["floquet_in_plane"]),
        "floquet_meaning": "exponents mu of perturbations e^(mu t) p(t), p periodic (folded into "
                           "|Im mu| <= Omega/2), multipliers exp(2 pi mu / Omega); 'trivial' names "
                           "the symmetry an exponent 0 belongs to; stability from the non-trivial "
                           "ones against their error; 'searched': every exponent within that radius "
                           "of that shift was computed (shift-invert Arnoldi); 'unresolved': found at "
                           "one resolution only (a truncation artefact), not judged on",
        "stability": r["stability"], "stability_in_plane": r["stability_in_plane"],
        "comparison": {"available": False,
                       "note": "the amplitude equation's state beside it: python -m validation "
                               "orbit (same options)"},
    }


def orbit_text(d: dict) -> str:
    lines = [f"full model, {d['kind']} at dF = {d['dF']:g}, G = {d['G']:g} (Fc = "
             f"{d['Fc']['value']}; {d['method']})"]
    for k, e in d["observables"].items():
        lines.append(f"  {k:12s} {e['value']:>20s}  [error {e['error']:.1g}]")
    lines.append(f"  {'nu':12s} {d['nu']['value']:>20s}  [error {d['nu']['error']:.1g}]")
    for label, f in (("Floquet", d["floquet"]), ("Floquet (in the xz plane)", d["floquet_in_plane"])):
        if f is None:
            continue
        exps = ", ".join(f"{e['re']}{'+' if not e['im'].startswith('-') else ''}{e['im']}i"
                         + (f" ({e['trivial']})" if e["trivial"] else "") for e in f["exponents"])
        lines.append(f"  {label} exponents: {exps}")
        lines.append(f"  {label}: {f['stability']}")
    return "\n".join(lines)


def orbit_options(parser):
    """Options of ``orbit`` (also ``python -m validation orbit``'s)."""
    from .periodic import KINDS
    parser.add_argument("--dF", type=_positive("dF", 1e3), required=True,
                        help="distance from the full model's own threshold, F = Fc + dF, > 0")
    parser.add_argument("--G", type=bounded_float("G", 0.0, 1e3), default=0.0,
                        help="shear rate G >= 0 (default 0)")
    parser.add_argument("--kind", type=_kind, required=True,
                        help=f"one of {', '.join(KINDS)} (whirling and beating at G = 0; "
                             "transverse at G > 0)")
    _resolution_options(parser)


def orbit_request(args):
    """periodic.orbit_report for parsed :func:`orbit_options` (bad combinations: UsageError)."""
    from .periodic import orbit_report
    from .steady import ConvergenceError
    if args.kind in ("whirling", "beating") and args.G != 0:
        raise UsageError(f"--kind {args.kind} is a G = 0 state; at G > 0 use "
                         + ("elliptical" if args.kind == "whirling" else "longitudinal or transverse"))
    if args.kind == "transverse" and args.G == 0:
        raise UsageError("--kind transverse needs G > 0 (at G = 0: --kind beating)")
    try:
        return orbit_report(args.kind, args.dF, args.G, N=args.N, n_t=args.n_t, c=args.drag)
    except ConvergenceError as exc:
        raise RuntimeError(f"no {args.kind} orbit found: {exc}") from None


@subcommand("orbit", "a periodic state by Newton's method: tip orbit, frequency, Floquet "
            "multipliers and stability, each with an error estimate", scenario="steady-shear")
def _orbit(parser):
    orbit_options(parser)

    def run(args):
        from .cli import Report
        from .commands import problem_setup
        problem_setup(args, "orbit", [args.G])
        d = orbit_data(orbit_request(args))
        return Report(data=d, text=orbit_text(d))
    return run


# ------------------------------------------------------------------------------ continue

def _g_span(text):
    """--G: '0:G_MAX' (or G_MAX): the branches start at G = 0."""
    parts = text.split(":")
    try:
        vals = [float(p) for p in parts]
    except ValueError:
        raise argparse.ArgumentTypeError(f"G must be 0:G_MAX, got {text!r}") from None
    if len(vals) == 2 and vals[0] != 0:
        raise argparse.ArgumentTypeError("the branches start at G = 0: give --G 0:G_MAX")
    if len(vals) not in (1, 2) or not (0 < vals[-1] <= 1e3) or not math.isfinite(vals[-1]):
        raise argparse.ArgumentTypeError(f"G must be 0:G_MAX with 0 < G_MAX <= 1000, got {text!r}")
    return vals[-1]


def _branch_list(text):
    from .branches import BRANCHES
    names = [t.strip() for t in text.split(",") if t.strip()]
    bad = [n for n in names if n not in BRANCHES]
    if bad or not names:
        raise argparse.ArgumentTypeError(f"branches are a comma-separated subset of "
                                         f"{','.join(BRANCHES)}, got {text!r}")
    return names


def continue_options(parser):
    """Options of ``continue`` (also ``python -m validation diagram``'s)."""
    from .branches import BRANCHES
    parser.add_argument("--dF", type=_positive("dF", 1e3), required=True,
                        help="distance from the full model's own threshold, F = Fc + dF, > 0")
    parser.add_argument("--G", type=_g_span, required=True, dest="G_max",
                        help="0:G_MAX, the range of shear rates (the branches start at G = 0)")
    parser.add_argument("--branches", type=_branch_list, default=list(BRANCHES),
                        help=f"comma-separated subset of {','.join(BRANCHES)} (default all)")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="address of a running dask scheduler (default: a LocalCluster in "
                             "this process)")
    parser.add_argument("--workers", type=int, default=2, choices=range(1, 65), metavar="K",
                        help="worker processes of the LocalCluster (default 2)")
    _resolution_options(parser)


def continue_request(args, out_dir):
    """Run (or reuse) the branches of parsed :func:`continue_options`; {name: branch dict}."""
    from . import sweep as sw
    from .branches import MODULES, compute_branch
    params = [{"branch": b, "dF": args.dF, "G": args.G_max, "N": args.N, "n_t": args.n_t,
               "c": args.drag} for b in args.branches]
    try:
        summary = sw.sweep(params, out_dir, scheduler=args.scheduler, n_workers=args.workers,
                           compute=compute_branch, code=sw.code_hash(MODULES))
    except sw.SweepError as exc:
        raise UsageError(str(exc)) from None
    recs = sw.load_records(out_dir, summary["code_hash"])
    wanted = {sw.canonical(p): p["branch"] for p in params}
    got = {wanted[sw.canonical(r["params"])]: r["result"] for r in recs
           if sw.canonical(r["params"]) in wanted}
    failed = {wanted[sw.canonical(f["params"])]: f.get("error")
              for f in sw.load_records(out_dir, summary["code_hash"], failed=True)
              if sw.canonical(f["params"]) in wanted}
    return got, failed, summary


def _switch_json(sv):
    out = {}
    meaning = {"G_W": "elliptical whirling meets transverse beating (branch point of cycles on the "
                      "transverse branch)",
               "G_par": "Hopf point of the steady deflection, in-plane block: longitudinal beating "
                        "ends",
               "G_perp": "Hopf point of the steady deflection, out-of-plane block: transverse "
                         "beating ends; the steady deflection is stable beyond"}
    for k, v in sv.items():
        if v is None:
            out[k] = None
            continue
        err = v.get("error")
        out[k] = {"value": significant(v["G"], err) if err else f"{v['G']:.4g}",
                  "error": float(f"{err:.1g}") if err else None,
                  "error_estimate": "difference with N + 4 (and nt + 8)" if err else
                  "none (the check at N + 4 failed): 4 digits shown, not verified",
                  "meaning": meaning[k]}
    return out


def branch_summary(br):
    """A branch's record without its per-point exponent lists (what ``continue`` prints)."""
    if br["branch"] == "steady":
        # records hold complex numbers as [re, im] (runs.jsonable)
        pts = [{k: p[k] for k in ("G", "tip_x", "lambda_in", "lambda_out", "stability")}
               for p in br["points"]]
        return {"points": pts, "hopf": br["hopf"]}
    keep = ("G", "Omega", "semi_major", "semi_minor", "eccentricity", "angle_deg", "max_abs_x",
            "max_abs_y", "leading", "stability", "stability_in_plane")
    return {"points": [{k: p[k] for k in keep if k in p} for p in br["points"]],
            "special": br["special"], "stopped": br["stopped"]}


@subcommand("continue", "branches in G at fixed dF (pseudo-arclength, Floquet stability, folds "
            "and branch points) and the switch values G_W, G_par, G_perp", out_dir=True,
            scenario="steady-shear", interrupted="finished branches are kept; rerun to complete")
def _continue(parser):
    continue_options(parser)

    def run(args):
        from . import sweep as sw
        from .branches import switch_values
        from .cli import Report
        from .commands import problem_setup
        from .runs import jsonable
        problem_setup(args, "continue", [args.G_max])
        out = args.out_dir if args.out_dir is not None else sw.DEFAULT_OUT
        got, failed, summary = continue_request(args, out)
        if not got:
            raise RuntimeError("no branch computed: " + "; ".join(f"{k}: {v}" for k, v in
                                                                  failed.items()))
        sv = _switch_json(switch_values(got))
        data = {"what": f"branches of the full model's states in G at F = Fc + {args.dF:g}",
                "dF": args.dF, "G_max": args.G_max, "drag_c": args.drag,
                "resolution": {"N": args.N, "n_t": args.n_t},
                "switch_values": sv,
                "branches": {k: branch_summary(v) for k, v in got.items()},
                "failed": failed, "records": str(summary["out_dir"]),
                "comparison": {"available": False,
                               "note": "the amplitude equation's diagram beside it: python -m "
                                       "validation diagram (same options)"}}
        lines = [f"full model branches at dF = {args.dF:g}, G in [0, {args.G_max:g}] "
                 f"(N = {args.N}, nt = {args.n_t})"]
        for k, v in sv.items():
            lines.append(f"  {k:7s} " + ("not found" if v is None else
                                        f"{v['value']}  [error {v['error']}]  {v['meaning']}"))
        for k, br in got.items():
            lines.append(f"  {k}: {len(br['points'])} points; " +
                         (br.get("stopped") or ""))
        for k, e in failed.items():
            lines.append(f"  {k}: failed: {e}")
        data = jsonable(data)
        return Report(data=data, text="\n".join(lines),
                      files={"continuation.json": (json.dumps(data, indent=1) + "\n").encode()}
                      if args.out_dir is not None else {})
    return run


__all__ = ["orbit_options", "orbit_request", "orbit_data", "orbit_text", "continue_options",
           "continue_request", "branch_summary"]
