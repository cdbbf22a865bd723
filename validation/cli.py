"""Command line of the validation stage: ``python -m validation <subcommand> [options]``.

    python -m validation run --dF 0.2 --G 0 --json        # the full model's run beside the
                                                          # pipeline's prediction
    python -m validation sweep --dF 0.05,0.1 --G 0,3 --check-resolution --map-data FILE
    python -m validation convert-map FILE                 # map data of schema 2 -> current
    python -m validation refine-map [--map-data FILE]     # open points resolved by Newton

Built on the project's command-line kit (:mod:`clikit`): bad input one line
``validation: error: ...``, exit 2, nothing written; a computation that fails one line, exit 1;
Ctrl-C one line, exit 130.  ``run`` and ``sweep`` take the options of ``python -m fullmodel run``
and ``sweep`` (``fullmodel.cli_time.run_options``, ``sweep_options``).
"""
from __future__ import annotations

import json

import clikit
from clikit import Report, UsageError

APP = clikit.App("validation", "The full filament model beside the pipeline's own products "
                 "(states, closed forms, ellipse geometry, coefficients, kernel).",
                 list_problems=False)


@APP.subcommand("run", "integrate the full model at (dF, G) and put the pipeline's predicted "
                "state beside its result")
def _run(parser):
    from fullmodel import cli_time
    cli_time.run_options(parser)

    def handler(args):
        from fullmodel import runs as fm

        from . import compare, runs
        base, starts = cli_time.run_request(args)
        try:
            data = runs.run(args.dF, args.G, base, starts, check=not args.no_check,
                            verify=args.verify)
        except fm.Unanswerable as exc:
            raise UsageError(str(exc)) from None
        return Report(data=data, text=compare.side_by_side_text(data))
    return handler


@APP.subcommand("sweep", "full-model runs over a grid in (dF, G) (python -m fullmodel sweep) "
                "with the comparison's resolution check and the validity map data",
                out_dir=True, interrupted="finished runs are kept; rerun to complete")
def _sweep(parser):
    from fullmodel import cli_time
    cli_time.sweep_options(parser)
    parser.add_argument("--check-resolution", action="store_true",
                        help="for every settled oscillation raise N by 4 and the steps per period "
                             "by 1.5 (up to 3 times, each from the previous final state) until "
                             "the relative errors of the amplitude equation agree to 10%%")
    parser.add_argument("--map-data", default=None, metavar="FILE",
                        help="write the validity map data of this sweep's runs to FILE (what "
                             "`python -m fullmodel figures --map-data` draws)")

    def handler(args):
        from fullmodel import sweep as fs

        from . import sweep
        map_file = clikit.check_out_file(args.map_data, "--map-data")
        try:
            summary, doc = sweep.sweep(args.dF, args.G, cli_time.sweep_config(args),
                                       args.out_dir, check_resolution=args.check_resolution,
                                       continue_failed=args.continue_failed,
                                       scheduler=args.scheduler, workers=args.workers)
        except fs.SweepError as exc:
            raise UsageError(str(exc)) from None
        if summary["present"] == 0:
            raise RuntimeError(f"none of the {summary['total']} runs has a result (causes "
                               "above)")
        table = [{"dF": e["dF"], "G": e["G"], "state": e["state"], "predicted": e["predicted"],
                  "start": e["start"], "failed": e["failed"]} for e in doc["runs"]]
        text = "\n".join([_line(e) for e in table] + [f"records in {summary['out_dir']}"])
        if map_file is not None:
            clikit.write_atomic(map_file, (json.dumps(doc, indent=1, sort_keys=True)
                                           + "\n").encode())
            text += f"\nmap data in {map_file}"
        return Report(data=dict(summary, runs=table), text=text)
    return handler


def _line(e) -> str:
    if e["failed"]:
        return f"{e['dF']:8.4g} {e['G']:8.4g}  failed: {e['failed']}"
    how = ("" if e["start"].get("kind") != "continuation" else
           f"  [from dF = {e['start']['from']['dF']:g}, G = {e['start']['from']['G']:g}]")
    return (f"{e['dF']:8.4g} {e['G']:8.4g}  {e['state']:22s} "
            f"(amplitude equation: {e['predicted']}){how}")


def _json_file(name, option):
    """(path, document) of a JSON file that a subcommand rewrites in place (checked as an output
    file; not JSON: one line, exit 2)."""
    from pathlib import Path
    path = Path(clikit.check_out_file(str(name), option))
    try:
        return path, json.loads(path.read_text())
    except ValueError as exc:
        raise UsageError(f"{path}: not JSON ({exc})") from None


@APP.subcommand("convert-map", "convert a validity map data file to the current schema "
                "(predicted states from the pipeline, thresholds added), in place")
def _convert(parser):
    parser.add_argument("file", type=clikit.readable_file, metavar="FILE",
                        help="map data file (e.g. figures/fullmodel_validity.json)")

    def handler(args):
        from . import validity
        path, doc = _json_file(args.file, "FILE")
        try:
            new, changes = validity.convert(doc)
        except ValueError as exc:
            raise UsageError(f"{path}: {exc}") from None
        clikit.write_atomic(path, (json.dumps(new, indent=1, sort_keys=True) + "\n").encode())
        text = (f"{path}: schema {doc.get('schema')} -> {new['schema']}; predicted state changed "
                f"at {len(changes)} of {len(new['runs'])} points"
                + "".join(f"\n  dF = {x['dF']:g}, G = {x['G']:g}: {x['was']} -> {x['now']}"
                          for x in changes))
        return Report(data={"file": str(path), "schema": new["schema"], "changes": changes},
                      text=text)
    return handler


from . import cli_orbit  # noqa: E402,F401  (registers orbit and diagram)
from . import cli_orders  # noqa: E402,F401  (registers orders)
from . import cli_validity  # noqa: E402,F401  (registers validity-map)


def _progress(text):
    import sys
    print(f"validation: {text}", file=sys.stderr, flush=True)


def _existing_dir(text):
    import argparse
    from pathlib import Path
    if not str(text).strip() or not Path(text).is_dir():
        raise argparse.ArgumentTypeError(f"not a folder: {text!r}")
    return Path(text)


@APP.subcommand("refine-map", "resolve the validity map's undetermined and failed points by "
                "Newton's method (a run's final state refined, or continuation of a neighbour's "
                "state), in place")
def _refine_map(parser):
    from fullmodel.commands import MAP_DATA
    parser.add_argument("--map-data", type=clikit.readable_file, default=str(MAP_DATA),
                        metavar="FILE", help="map data file to resolve, rewritten in place "
                        "(default figures/fullmodel_validity.json, the committed map)")
    parser.add_argument("--records", type=_existing_dir, default=None, metavar="DIR",
                        help="sweep records folder (python -m validation sweep --out-dir): a "
                             "point whose record has its run's final state is refined from it")
    parser.add_argument("--redo", action="store_true",
                        help="resolve again the points that already have a refined state")

    def handler(args):
        from fullmodel import sweep as fs
        from fullmodel import validity as fv

        from . import refine
        path, doc = _json_file(args.map_data, "--map-data")
        if doc.get("schema") != fv.MAP_SCHEMA or not isinstance(doc.get("runs"), list):
            raise UsageError(f"{path}: not validity map data of schema {fv.MAP_SCHEMA} (an older "
                             "schema: python -m validation convert-map FILE)")
        records = fs.load_records(args.records) if args.records is not None else ()
        new, done = refine.refine_map(doc, records, redo=args.redo,
                                      progress=_progress)
        lines = [f"{path}: {len(done)} open point(s) resolved"]
        lines += [f"  dF = {dF:g}, G = {G:g}: {state}" for dF, G, state in done]
        if done:
            clikit.write_atomic(path, (json.dumps(new, indent=1, sort_keys=True)
                                       + "\n").encode())
        else:
            lines.append("  nothing to resolve: file unchanged")
        return Report(data={"file": str(path), "resolved": [
            {"dF": dF, "G": G, "state": state} for dF, G, state in done]},
            text="\n".join(lines))
    return handler


def main(argv=None) -> int:
    """Entry point; returns the exit status (0, 1 computation failed, 2 bad input, 130 Ctrl-C)."""
    return APP.main(argv)
