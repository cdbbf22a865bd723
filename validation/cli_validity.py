"""Subcommand ``validity-map`` of ``python -m validation``: the validity map redrawn order by order from the recorded full-model runs.

    python -m validation validity-map --order 2 [--map-data FILE] [--out-dir DIR]

Reads the validity map data (default figures/fullmodel_validity.json; the full model is not
rerun), puts the corrected amplitude equation's prediction beside each recorded point
(``validation.validity_orders``) and writes fullmodel_validity_order2.json and
fig_validity_orders.png / .pdf (drawn from that data alone, ``fullmodel.validity.orders_fig``)
into DIR (default figures/; the figure is rewritten only when what it shows changes).  The
order-1 map file and figure are left untouched.
"""
from __future__ import annotations

import json
from pathlib import Path

import clikit
from clikit import Report, UsageError

from .cli import APP


@APP.subcommand("validity-map", "the validity map order by order: the corrected amplitude "
                "equation (--order 2) beside each recorded full-model point, where each order "
                "stays within 1% and 10%; fullmodel_validity_order2.json and fig_validity_orders "
                "into --out-dir DIR (default figures/)", out_dir=True)
def _validity_map(parser):
    from fullmodel.commands import MAP_DATA
    parser.add_argument("--order", type=int, choices=(2,), required=True,
                        help="the order put beside order 1 (2: dynamics.order2)")
    parser.add_argument("--map-data", type=clikit.readable_file, default=str(MAP_DATA),
                        metavar="FILE", help="validity map data to read (default "
                        "figures/fullmodel_validity.json, the committed map; not modified)")

    def handler(args):
        from fullmodel import validity as fv

        from . import validity_orders as vo
        from .orders import ROOT
        try:
            doc = json.loads(Path(args.map_data).read_text())
        except ValueError as exc:
            raise UsageError(f"{args.map_data}: not JSON ({exc})") from None
        if doc.get("schema") != fv.MAP_SCHEMA or not isinstance(doc.get("runs"), list):
            raise UsageError(f"{args.map_data}: not validity map data of schema {fv.MAP_SCHEMA}")
        out_dir = (Path(args.out_dir) if args.out_dir is not None else
                   clikit.check_out_dir(str(ROOT / "figures")))
        from dynamics import order2
        try:
            o = order2.load()
        except (OSError, ValueError) as exc:
            raise UsageError(str(exc)) from None
        data = vo.orders_data(doc, o)
        blob = (json.dumps(data, indent=1, sort_keys=True) + "\n").encode()
        out_dir.mkdir(exist_ok=True)
        saved = [(clikit.write_atomic(out_dir / vo.FILE_NAME, blob), "wrote")]
        # the figure from the file's bytes alone, as a reader of the data file would draw it
        saved += fv.orders_figure(json.loads(blob), out_dir)
        return Report(data=data, text=vo.summary_text(data), saved=saved)
    return handler


__all__ = []
