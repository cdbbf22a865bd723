"""Command line of the full-model stage: ``python -m fullmodel <subcommand> [options]``.

Built on the project's command-line kit (:mod:`clikit`): adding a subcommand is one
registration, a function that receives the subcommand's argparse parser, adds its options (each
with ``help=``) and returns the handler::

    from fullmodel.cli import subcommand, Report

    @subcommand("sweep", "validity map of the amplitude equation (one line of help)", out_dir=True)
    def _sweep(parser):
        parser.add_argument("--G", type=nonnegative_floats, required=True, help="...")
        def run(args):
            return Report(data={...}, text="...")    # data: JSON-able dict; text: for the terminal
        return run

Every subcommand gets ``--json`` (print ``data`` as JSON instead of ``text``) and ``--out FILE``
(also write ``data`` there); those registered with ``out_dir=`` (``figures``, and ``sweep``,
whose results folder it is) take ``--out-dir DIR`` for their files.  (``--out DIR`` of
``figures`` and ``sweep`` is gone: it is ``--out-dir DIR`` now.)  Both are checked before the
handler runs and refused in the tracked ``generated/``; every file is written atomically.  Bad
input (an option's type, :class:`UsageError` from a handler) prints one line
``fullmodel: error: ...`` and exits 2, before anything is computed or written; a valid request
whose computation fails (or resolves nothing) exits 1 with one line; Ctrl-C one line, exit 130.
The types below (``drag``, ``finite_float``, ``bounded_float``, ``bounded_floats``,
``resolution``) do the validation; the ranges are the model's.
"""
from __future__ import annotations

import clikit
from clikit import (Failed, Report, UsageError, bounded_float, bounded_floats, drag,  # noqa: F401
                    finite_float, nonnegative_float, nonnegative_floats, write_atomic)

__all__ = [
    "subcommand", "Report", "UsageError", "Failed", "main", "build_parser", "write_atomic",
    "drag", "finite_float", "nonnegative_float", "nonnegative_floats", "bounded_float",
    "bounded_floats", "resolution", "APP", "MIN_N", "MAX_N", "GENERATED",
]

PROG = "fullmodel"
GENERATED = clikit.GENERATED


def _register():
    from . import commands  # noqa: F401  (registers the built-in subcommands)
    from . import cli_time  # noqa: F401  (registers run and sweep: the full model in time)
    from . import cli_orbit  # noqa: F401  (registers orbit and continue: periodic states)


APP = clikit.App(PROG, "Full filament model of Section 2, solved numerically (validation of the "
                 "weakly nonlinear theory).", register=[_register])
#: register a subcommand: ``@subcommand(name, help, out_dir=False, interrupted=...)``
subcommand = APP.subcommand

MIN_N, MAX_N = 12, 160
#: Chebyshev resolution N: an integer in [12, 160]
resolution = clikit.integer("N", MIN_N, MAX_N)


def build_parser():
    """The argparse parser with every registered subcommand, and their handlers."""
    return APP.build_parser()


def main(argv=None):
    """Entry point; returns the exit status (0 success, 1 a valid request whose computation
    failed, 2 bad input, 130 Ctrl-C)."""
    return APP.main(argv)
