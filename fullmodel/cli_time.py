"""Subcommands ``run`` and ``sweep`` of ``python -m fullmodel`` (the full model in time).

    python -m fullmodel run --dF 0.1 --G 1 --json
    python -m fullmodel run --dF 0.1 --G 6 --t-end 30 --refine     # the end handed to Newton
    python -m fullmodel sweep --dF 0.05:1:10 --G 0:3:13 [--scheduler ADDRESS] [--out-dir DIR]

Registered through ``fullmodel.cli.subcommand`` when this module is imported (``cli.build_parser``
imports it).  Bad input: one line ``fullmodel: error: ...``, exit 2, nothing computed or written
(argparse types validate before any handler runs).  Ctrl-C: one line, exit 130 (a sweep keeps
its finished runs).  The sweep's results folder is ``--out-dir DIR`` (``--out DIR`` is gone).

The full model's result alone: the amplitude equation beside it, the start "prediction", the
resolution check against the amplitude equation and the validity map data are the validation
stage's (``python -m validation run``, ``sweep``), which takes these commands' options through
:func:`run_options`, :func:`run_request`, :func:`sweep_options` and :func:`sweep_config`.
"""
from __future__ import annotations

import argparse
import json

import clikit
from .cli import Report, UsageError, subcommand, finite_float, nonnegative_float, resolution

_positive_float = clikit.positive_float
#: Radau IIA steps per period
_steps = clikit.integer("steps per period", 8, 400)
#: START:STOP:COUNT or a,b,c
_range = clikit.values
_nonnegative_range = clikit.nonnegative_values


def _numerics_options(parser, t_end_default, start_option=True, N_default=16):
    parser.add_argument("--N", type=resolution, default=N_default,
                        help=f"Chebyshev degree in s (N + 1 nodes; default {N_default}; the space "
                        "error of the whirling radius at dF = 0.1 is 6e-6 at N = 16, 3e-8 at 20)")
    parser.add_argument("--steps-per-period", type=_steps, default=24,
                        help="Radau IIA steps per period 2 pi/omega (default 24)")
    parser.add_argument("--t-end", type=_positive_float, default=t_end_default,
                        help=f"longest integration time (default {t_end_default}); a run stops "
                        "earlier once it has settled")
    parser.add_argument("--settle-tol", type=_positive_float, default=1e-4,
                        help="settling tolerance: relative drift per window of the amplitude and "
                        "shape invariants (default 1e-4)")
    parser.add_argument("--window", type=int, default=8, choices=range(2, 65), metavar="PERIODS",
                        help="demodulation window in periods (2..64, default 8)")
    parser.add_argument("--planar", action="store_true",
                        help="the xz problem only (y components frozen at zero)")
    if start_option:
        parser.add_argument("--start", choices=("prediction", "generic"), default="generic",
                            help="start from a small generic perturbation of the full model's "
                            "steady state (default) or from the amplitude equation's state "
                            "(python -m validation only)")
        parser.add_argument("--sense", type=int, choices=(1, -1), default=1,
                            help="1: the start as given; -1: its mirror image (y -> -y)")


def _config(args) -> dict:
    cfg = dict(N=args.N, steps_per_period=args.steps_per_period, t_end=args.t_end,
               settle_tol=args.settle_tol, window_periods=args.window, planar=args.planar)
    if hasattr(args, "start"):
        cfg.update(start=args.start, sense=args.sense)
    return cfg


#: the starts of ``run --starts``: (RunConfig.start, RunConfig.sense)
STARTS = {"generic": ("generic", 1), "mirror": ("generic", -1), "in-plane": ("in-plane", 1),
          "out-of-plane": ("out-of-plane", 1), "prediction": ("prediction", 1)}


def _starts(text):
    names = [p.strip() for p in str(text).split(",")]
    if names == ["all"]:
        names = ["generic", "mirror", "in-plane", "out-of-plane"]
    bad = [n for n in names if n not in STARTS]
    if bad or not names:
        raise argparse.ArgumentTypeError(f"unknown start {', '.join(bad) or repr(text)} (choose "
                                         f"from {', '.join(STARTS)}, or all)")
    if len(set(names)) != len(names):
        raise argparse.ArgumentTypeError(f"a start is repeated: {text!r}")
    return names


def run_options(parser):
    """The options of ``run`` (also ``python -m validation run``'s)."""
    parser.add_argument("--dF", type=finite_float, required=True,
                        help="follower force above the full model's own shear-free threshold: "
                        "F = Fc + dF")
    parser.add_argument("--G", type=nonnegative_float, required=True, help="shear rate G >= 0")
    _numerics_options(parser, t_end_default=60.0, start_option=False, N_default=20)
    parser.add_argument("--starts", type=_starts, default=["generic"], metavar="LIST",
                        help="comma-separated starts, each a small perturbation of the steady "
                        "state: generic (default: both axes, clockwise-leaning), mirror (its "
                        "mirror image), in-plane (xz), out-of-plane (y), or all four; "
                        "prediction = the amplitude equation's state (python -m validation "
                        "run only).  Each is run and reported; the verdict over them is "
                        "'agreed' or the disagreement is shown; the discretisation check is "
                        "made on the first")
    parser.add_argument("--no-check", action="store_true",
                        help="skip the discretisation check (the settled run continued at N - 2 "
                        "and at 2/3 of the steps per period); the digits then count the "
                        "settling only and say so")
    parser.add_argument("--verify", action="store_true",
                        help="also repeat the run at N + 4 and 1.5x the steps per period and add "
                        "the difference to the uncertainty (twice the cost)")
    parser.add_argument("--refine", action="store_true",
                        help="hand the end of the (first start's) run to Newton's method: one "
                        "more period sampled, the periodic orbit (or steady state) it converges "
                        "to, named, with its Floquet multipliers and stability and an error "
                        "estimate at N + 4, nt + 8 (fullmodel.refine); also for a run that ends "
                        "undetermined")


def run_request(args):
    """(base RunConfig fields, [(start, sense), ...]) of parsed :func:`run_options`."""
    return _config(args), [STARTS[name] for name in args.starts]


@subcommand("run", "integrate the full model in time at (dF, G) and read off its state (the "
            "full model alone: python -m validation run puts the amplitude equation beside it)",
            scenario="steady-shear")
def _run(parser):
    run_options(parser)

    def handler(args):
        from . import runs
        from .commands import problem_setup
        problem = problem_setup(args, "run", [args.G])
        base, starts = run_request(args)
        base["c"] = problem.c
        base["actuation"] = problem.actuation
        if any(start == "prediction" for start, _ in starts):
            raise UsageError("the start 'prediction' is the amplitude equation's state, which "
                             "the validation stage supplies: python -m validation run --starts "
                             "prediction")
        results = []
        refine = getattr(args, "refine", False)
        try:
            for i, (start, sense) in enumerate(starts):
                cfg = runs.RunConfig(**dict(base, start=start, sense=sense,
                                            check=(i == 0 and not args.no_check)))
                results.append(runs.run(args.dF, args.G, cfg, keep_orbit=refine and i == 0))
                if i == 0:
                    cfg0 = cfg
            check = None
            if args.verify:
                start, sense = starts[0]
                fine = runs.RunConfig(**dict(base, start=start, sense=sense, N=args.N + 4,
                                             steps_per_period=int(args.steps_per_period * 1.5)))
                check = runs.run(args.dF, args.G, fine)
        except runs.Unanswerable as exc:
            raise UsageError(str(exc)) from None
        refined = None
        if refine:
            from .refine import refine_run
            refined = refined_data(refine_run(results[0], cfg0))
            results[0].pop("orbit", None)
        from . import report
        data = report.describe(results[0], check, others=results[1:])
        text = report.describe_text(data)
        data["scenario"] = problem.name
        data["load"] = problem.load
        if problem.actuation != runs.model.TIP:
            text = f"{problem.name}: {problem.load}\n" + text
        if refined is not None:
            data["refined"] = refined
            text += "\n" + refined_text(refined)
        return Report(data=data, text=text)
    return handler


def refined_data(d: dict) -> dict:
    """The JSON of ``run --refine``: ``refine.refine``'s result, every number rounded to its
    error (the orbit's as ``orbit``'s JSON, ``cli_orbit.orbit_data``)."""
    from .coefficients import significant
    from .runs import jsonable
    out = {"state": d["state"], "name": d["name"], "stability": d["stability"],
           "stable": d["stable"], "method": d["method"], "reason": d["reason"],
           "cost_cpu_s": {k: float(f"{v:.2g}") for k, v in d["cost"].items()}}
    if "lambda" in d:
        lam, err = complex(d["lambda"]), d["lambda_error"]
        out["growth_rate"] = {"value": significant(lam.real, err),
                              "error": float(f"{err:.1g}"),
                              "meaning": "Re lambda of the steady state's rightmost eigenvalue "
                                         "(error: distance to the companion resolution's)"}
        out["steady_tip_x"] = {"value": significant(d["tip_x"], max(d["tip_x_error"], 1e-13)),
                               "error": float(f"{max(d['tip_x_error'], 1e-13):.1g}")}
    elif d.get("errors"):
        from .cli_orbit import orbit_data
        from .refine import ROUNDING_FLOOR
        r = {"kind": d["name"], "dF": d["dF"], "G": d["G"], "c": d["c"],
             "full_model": d["full_model"], "resolution": dict(d["resolution"]),
             "observables": d["observables"], "errors": d["errors"], "nu": d["nu"],
             "nu_error": d["nu_error"], "floquet": d["floquet"], "floquet_in_plane": None,
             "stability": d["stability"], "stability_in_plane": None}
        orb = orbit_data(r)
        for k in ("Fc", "resolution", "observables", "nu", "floquet", "floquet_meaning"):
            out[k] = orb[k]
        out["error_estimate"] = ("|value(N, nt) - value(N + 4, nt + 8)|, the check solved from "
                                 "the converged orbit re-interpolated, each at its own Fc; at "
                                 f"least {ROUNDING_FLOOR:g} relative (Newton's rounding floor)")
        out["check"] = d["check"]
    elif d.get("converged"):
        out["check"] = d.get("check")
        out["note"] = "no error estimate (the check failed): no digits printed"
    return jsonable(out)


def refined_text(r: dict) -> str:
    lines = [f"refined: {r['name']}, {r['stability']} ({r['method']}; "
             f"{r['cost_cpu_s']['total']:.2g} CPU s)", f"  {r['reason']}"]
    if "growth_rate" in r:
        lines.append(f"  Re lambda {r['growth_rate']['value']}  [error "
                     f"{r['growth_rate']['error']:.1g}]")
    for k, e in r.get("observables", {}).items():
        lines.append(f"  {k:12s} {e['value']:>20s}  [error {e['error']:.1g}]")
    if "nu" in r:
        lines.append(f"  {'nu':12s} {r['nu']['value']:>20s}  [error {r['nu']['error']:.1g}]")
    f = r.get("floquet")
    if f:
        lines.append("  Floquet multipliers: " + ", ".join(
            f"{m['re']}{'+' if not m['im'].startswith('-') else ''}{m['im']}i"
            for m in f["multipliers"]))
    return "\n".join(lines)


@subcommand("sweep", "runs over a grid in (dF, G) on dask.distributed, each written as it "
            "finishes (resumable; --out-dir DIR is the results folder)", out_dir=True,
            scenario="steady-shear",
            interrupted="finished runs are kept; rerun to complete")
def _sweep(parser):
    sweep_options(parser)

    def handler(args):
        from . import sweep as sw
        from .commands import problem_setup
        from .runs import RunConfig
        problem = problem_setup(args, "sweep", args.G)
        out = args.out_dir if args.out_dir is not None else sw.DEFAULT_OUT
        config = sweep_config(args)
        if problem.c != RunConfig.c:
            # a run's record is keyed by its configuration: the default c stays implicit, so the
            # records of earlier sweeps keep their keys
            config["c"] = problem.c
        params = sw.grid(args.dF, args.G, config)
        try:
            summary = sw.sweep(params, out, scheduler=args.scheduler, n_workers=args.workers,
                               continue_failed=args.continue_failed)
        except sw.SweepError as exc:
            raise UsageError(str(exc)) from None
        if summary["present"] == 0:
            # the causes are on stderr already, one line each
            raise RuntimeError(f"none of the {summary['total']} runs has a result (causes "
                               "above)")
        wanted = {sw.canonical(p) for p in params}

        def mine(rec):
            return sw.canonical(sw.origin(rec["params"])) in wanted
        records = [r for r in sw.load_records(out, summary["code_hash"]) if mine(r)]
        failed = [r for r in sw.load_records(out, summary["code_hash"], failed=True) if mine(r)]
        table = sorted([{"dF": r["result"]["dF"], "G": r["result"]["G"],
                         "state": r["result"]["verdict"]["state"],
                         "start": r["result"].get("start", {}), "failed": None} for r in records]
                       + [{"dF": f["params"]["dF"], "G": f["params"]["G"], "state": None,
                           "start": {"kind": ("continuation" if "continue_from" in f["params"]
                                              else f["params"].get("config", {}).get("start"))},
                           "failed": f.get("error")} for f in failed],
                       key=lambda e: (e["dF"], e["G"]))
        data = dict(summary, runs=table)

        def line(e):
            if e["failed"]:
                return f"{e['dF']:8.4g} {e['G']:8.4g}  failed: {e['failed']}"
            how = ("" if e["start"].get("kind") != "continuation" else
                   f"  [from dF = {e['start']['from']['dF']:g}, G = {e['start']['from']['G']:g}]")
            return f"{e['dF']:8.4g} {e['G']:8.4g}  {e['state']}{how}"
        text = "\n".join([line(e) for e in table] + [f"records in {summary['out_dir']}"])
        files = {}
        if args.out_dir is not None:
            files = {"sweep_summary.json": (json.dumps(data, indent=1) + "\n").encode()}
        return Report(data=data, text=text, files=files)
    return handler


def sweep_options(parser):
    """The options of ``sweep`` (also ``python -m validation sweep``'s, which adds the
    resolution check against the amplitude equation and the map data)."""
    parser.add_argument("--dF", type=_range, required=True,
                        help="START:STOP:COUNT (inclusive, equally spaced) or a,b,c")
    parser.add_argument("--G", type=_nonnegative_range, required=True,
                        help="START:STOP:COUNT or a,b,c (values >= 0)")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="address of a running dask scheduler (default: a LocalCluster in "
                             "this process); every worker gets one BLAS thread")
    parser.add_argument("--workers", type=int, default=2, choices=range(1, 65), metavar="K",
                        help="worker processes of the LocalCluster (default 2, one thread each)")
    parser.add_argument("--continue-failed", action="store_true",
                        help="run a point whose run failed again: from the final state of its "
                             "nearest settled neighbour (same G, else same dF) and, unless it was "
                             "refused, from its own start at 1.5x the steps per period")
    _numerics_options(parser, t_end_default=30.0)


def sweep_config(args) -> dict:
    """The RunConfig fields of parsed :func:`sweep_options`."""
    return _config(args)
