"""Subcommand ``orders`` of ``python -m validation``: the full model's ladder of observables against the amplitude equation, order by order.

    python -m validation orders --json [--out-dir DIR]

Computes (a few minutes, progress on stderr) the full model's observables on a ladder of dF and
its Hopf curves on a ladder of G, each with its error estimate, beside the amplitude equation's
predictions at every order that predicts (``validation.orders``), and writes order_errors.json
and fig_order_errors.png / .pdf into DIR (default figures/; the figure is rewritten only when
what it shows changes).
"""
from __future__ import annotations

import json
from pathlib import Path

import clikit
from clikit import Report, UsageError
from clikit.types import floats, integer, positive_float

from .cli import APP


def _ladder(text):
    """A comma-separated list of positive reals, sorted."""
    return sorted(floats(positive_float, max_count=40)(text))


@APP.subcommand("orders", "the full model's observables (dF ladders at G = 0, at one G > 0 "
                "and at one dF / G^2) "
                "and Hopf curves (G ladder) against the amplitude equation at each order, the "
                "slopes of the errors; order_errors.json and fig_order_errors into --out-dir DIR "
                "(default figures/)", out_dir=True)
def _orders(parser):
    from . import orders
    parser.add_argument("--dF", type=_ladder, default=list(orders.DF_LADDER),
                        help="the dF ladder (default %(default)s)")
    parser.add_argument("--G-elliptical", type=positive_float, default=orders.G_ELLIPTICAL,
                        dest="G_elliptical",
                        help="G of the elliptical-whirling ladder (default %(default)s)")
    parser.add_argument("--lambda-elliptical", type=positive_float, default=orders.LAMBDA,
                        dest="lambda_elliptical",
                        help="dF / G^2 of the second elliptical-whirling ladder (default "
                             "%(default)s)")
    parser.add_argument("--G", type=_ladder, default=list(orders.G_LADDER),
                        help="the G ladder of the Hopf curves (default %(default)s)")
    parser.add_argument("--N", type=integer("N", 8, 64), default=24,
                        help="first resolution of the orbits")
    parser.add_argument("--n-t", type=integer("n_t", 8, 128), default=16, dest="n_t",
                        help="first number of time samples of the orbits")
    parser.add_argument("--reuse", default=None, metavar="FILE",
                        help="take the full model's ladders from a recorded order_errors.json "
                             "(the full model is not rerun; every order's predictions are)")

    def handler(args):
        from .cli import _progress
        if args.n_t % 2:
            raise UsageError(f"--n-t must be even, got {args.n_t}")
        out_dir = (Path(args.out_dir) if args.out_dir is not None else
                   clikit.check_out_dir(str(orders.ROOT / "figures")))
        if args.reuse is not None:
            try:
                recorded = json.loads(Path(args.reuse).read_text())
                recorded["full_model"], recorded["settings"]
            except (OSError, ValueError, KeyError, TypeError) as exc:
                raise UsageError(f"--reuse {args.reuse}: not a recorded order_errors.json "
                                 f"({exc})") from None
            doc = orders.remeasure(recorded)
        else:
            doc = orders.measure(args.dF, args.G_elliptical, args.G, args.lambda_elliptical,
                                 N=args.N, n_t=args.n_t,
                                 progress=_progress)
        blob = (json.dumps(doc, indent=1, sort_keys=True) + "\n").encode()
        out_dir.mkdir(exist_ok=True)
        saved = [(clikit.write_atomic(out_dir / "order_errors.json", blob), "wrote")]
        saved += orders.order_errors_figure(doc, out_dir)
        return Report(data=doc, text=orders.summary_text(doc), saved=saved)
    return handler


__all__ = []
