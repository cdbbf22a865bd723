"""``python -m codegen emit``: write generated/kernel_<scene>.c from generated/amplitude_equation.json.

Options: ``--equation PATH`` (default generated/amplitude_equation.json), ``--out DIR`` (default
generated/), ``--scene NAME`` (repeatable; default all of full, shear_free, planar), ``--build``
(also compile each kernel into the generated/lib cache).
"""
import argparse
import sys

from . import sources as _sources


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line on stderr, exit status 2 (project convention)
        print(f"codegen: {message}", file=sys.stderr)
        raise SystemExit(2)


def main(argv=None):
    ap = _Parser(prog="python -m codegen", description="amplitude equation -> C kernels")
    sub = ap.add_subparsers(dest="cmd", required=True, parser_class=_Parser)
    e = sub.add_parser("emit", help="write generated/kernel_<scene>.c")
    e.add_argument("--equation", default=None)
    e.add_argument("--out", default=None)
    e.add_argument("--scene", action="append", choices=_sources.SCENES)
    e.add_argument("--build", action="store_true", help="also compile the kernels")
    e.add_argument("--force", action="store_true", help="emit even if the C files are current")
    try:
        args = ap.parse_args(argv)
    except SystemExit as exc:
        return int(exc.code or 0)
    scenes = tuple(args.scene or _sources.SCENES)
    current = [s for s in scenes
               if not args.force and _sources.is_current(s, args.equation, args.out)]
    stale = [s for s in scenes if s not in current]
    paths = [_sources.kernel_path(s, args.out) for s in current]
    for p in paths:
        print(f"current {p} (same expression and emitter sha256; nothing recomputed)")
    if stale:
        from . import emit as _emit      # SymPy is imported only when there is C to write
        # the header names the command, not this run's paths: regenerating elsewhere gives the
        # same bytes
        command = "python -m codegen emit"
        try:
            written = _emit.emit(args.equation, args.out, tuple(stale), command=command)
        except (FileNotFoundError, _emit.EquationFormatError) as exc:
            print(f"codegen: {exc}", file=sys.stderr)
            return 2
        for p in written:
            print(f"wrote {p}")
        paths += written
    if args.build:
        from . import build as _build
        try:
            for p in paths:
                print(f"built {_build.build(p.read_text())}")
        except (_build.CompilerNotFoundError, _build.BuildError) as exc:
            print(f"codegen: {exc}", file=sys.stderr)
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
