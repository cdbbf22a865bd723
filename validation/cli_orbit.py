"""Subcommands ``orbit`` and ``diagram`` of ``python -m validation``: the full model's periodic states beside the amplitude equation's.

    python -m validation orbit --dF 0.2 --G 0 --kind whirling --json
    python -m validation diagram --dF 0.1 --G 0:8 [--out-dir figures] --json

``orbit`` takes the options of ``python -m fullmodel orbit``, ``diagram`` those of ``python -m
fullmodel continue`` (the branches are that command's dask tasks and records, reused by a rerun)
plus ``--out-dir DIR`` for the figure (fig_fullmodel_diagram_dF<dF>.png/.pdf, rewritten only when
what it shows changes) and its data (diagram_dF<dF>.json).
"""
from __future__ import annotations

import json

from clikit import Report

from .cli import APP


@APP.subcommand("orbit", "a full-model periodic state by Newton's method (python -m fullmodel "
                "orbit) beside the amplitude equation's state of the same kind")
def _orbit(parser):
    from fullmodel import cli_orbit
    cli_orbit.orbit_options(parser)

    def handler(args):
        from dynamics.coefficients import load
        from fullmodel import cli_orbit as fo
        from fullmodel.setup import default_drag

        from .orbits import orbit_comparison
        if args.drag is None:
            args.drag = default_drag()
        report = fo.orbit_request(args)
        data = fo.orbit_data(report)
        data["comparison"] = orbit_comparison(report, load())
        text = fo.orbit_text(data)
        cmp_ = data["comparison"]
        if cmp_["available"]:
            text += f"\namplitude equation ({cmp_['state']}, {cmp_['stability']}):"
            for k, row in cmp_["quantities"].items():
                text += (f"\n  {k:22s} {row['amplitude_equation']:.8g}  (relative difference "
                         f"{row['relative_difference']:.2g})")
        else:
            text += "\n" + cmp_["note"]
        return Report(data=data, text=text)
    return handler


@APP.subcommand("diagram", "the full model's branches in G at fixed dF (python -m fullmodel "
                "continue) over the amplitude equation's, with both switch values; figure and data "
                "into --out-dir DIR", out_dir=True,
                interrupted="finished branches are kept; rerun to complete")
def _diagram(parser):
    from fullmodel import cli_orbit
    cli_orbit.continue_options(parser)
    parser.add_argument("--records", metavar="DIR", default=None,
                        help="folder of the branch records (default the full model's cache)")

    def handler(args):
        from dynamics.coefficients import load
        from fullmodel import cli_orbit as fo
        from fullmodel import sweep as fs
        from fullmodel.runs import jsonable
        from fullmodel.setup import default_drag

        from .orbits import diagram_data, diagram_figure
        if args.drag is None:
            args.drag = default_drag()
        got, failed, _ = fo.continue_request(args, args.records or fs.DEFAULT_OUT)
        if not got:
            raise RuntimeError("no branch computed: " + "; ".join(f"{k}: {v}"
                                                                  for k, v in failed.items()))
        data = jsonable(diagram_data(got, load(), args.dF, args.G_max))
        data["failed"] = failed
        lines = [f"switch values at dF = {args.dF:g} (full model | amplitude equation):"]
        fm, ae = data["full_model"]["switch_values"], data["amplitude_equation"]["switch_values"]
        for k in ("G_W", "G_par", "G_perp"):
            v = fm.get(k)
            fm_txt = "not found" if v is None else (
                f"{v['G']:.10g} [error {v['error']:.1g}]" if v.get("error") else f"{v['G']:.4g}")
            lines.append(f"  {k:7s} {fm_txt:>28s} | {ae[k]:.8g}")
        files, saved = {}, []
        if args.out_dir is not None:
            saved = diagram_figure(data, args.out_dir)
            files = {f"diagram_dF{args.dF:g}.json": (json.dumps(data, indent=1) + "\n").encode()}
        if failed:
            lines += [f"  {k}: failed: {e}" for k, e in failed.items()]
        return Report(data=data, text="\n".join(lines), files=files, saved=saved)
    return handler


__all__ = []
