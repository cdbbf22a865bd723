"""``python -m codegen emit``: write generated/kernel_<kernel>.c for every kernel of every problem.

Each registered problem (:mod:`problem.problems`) names its kernels; each kernel is emitted from
its problem's amplitude equation, generated/amplitude_equation<slug>.json. Options:
``--scenario NAME`` (repeatable; default every problem whose equation file exists),
``--kernel NAME`` (repeatable; default every kernel of the problems chosen), ``--equation PATH``
(one problem's equation file instead of generated/'s: the problem is the one named by
``--scenario`` or ``--kernel``, else the paper's), ``--out-dir DIR`` (a side folder; default
generated/, the main job's), ``--force`` (emit even if current), ``--build`` (also compile each
kernel into the generated/lib cache). ``--scene`` is the former spelling of ``--kernel``;
``--out DIR`` is now ``--out-dir DIR`` (``--out`` names a file in every command).

The command line is the project's kit (:mod:`clikit`).  Bad input (a missing or malformed
equation, an ``--out-dir`` that is a file, not writable or in the tracked generated/, which only
the default of the main job writes) gets one line ``codegen: error: ...`` on stderr and exit
status 2, with nothing written; a failed write (a full disk) one line and exit status 1, leaving
every file whole; Ctrl-C one line and exit status 130. Every kernel is emitted in memory before the first file is written, and
each file is replaced atomically, so concurrent runs never leave a half-written kernel.
"""
import argparse
import os
import signal
import sys
import threading
from contextlib import contextmanager
from pathlib import Path

import artifacts
import clikit
from clikit import Parser as _Parser, UsageError as _UsageError
from problem import problems as _problems

from . import sources as _sources


def _parser():
    epilog = clikit.problems_epilog()
    ap = _Parser(prog="python -m codegen", description="amplitude equation -> C kernels",
                 epilog=epilog)
    sub = ap.add_subparsers(dest="command", required=True, parser_class=_Parser, metavar="COMMAND",
                            help="emit: write the C kernels")
    e = sub.add_parser(
        "emit", help="write kernel_<kernel>.c from each problem's amplitude equation",
        description="Emit the C kernels (right-hand side, Jacobian, linearisation, steady "
                    "residual) of each problem's amplitude equation; a kernel whose recorded "
                    "hashes match the equation and the emitter is left alone.", epilog=epilog)
    e.add_argument("--scenario", action="append", choices=_problems.names(), metavar="NAME",
                   help="problem whose kernels to emit; repeat for several (one of: "
                        + ", ".join(_problems.names()) + "; default: every problem whose "
                        "amplitude equation is in generated/)")
    e.add_argument("--kernel", "--scene", dest="kernel", action="append",
                   choices=_sources.kernel_names(), metavar="NAME",
                   help="kernel to emit; repeat for several (one of: "
                        + ", ".join(_sources.kernel_names()) + "; default: every kernel of the "
                        "problems chosen)")
    e.add_argument("--equation", default=None, metavar="PATH",
                   help="amplitude-equation JSON of one problem to read (default: the "
                        "problem's generated/amplitude_equation<slug>.json)")
    clikit.add_out_dir(e, default_text="generated/, the main job's; every file written is "
                                       "named on stdout")
    e.add_argument("--build", action="store_true",
                   help="also compile each kernel into the generated/lib cache")
    e.add_argument("--force", action="store_true", help="emit even if the C files are current")
    return ap


def _check_out(out: Path, kernels):
    """Refuse an --out that cannot take the files, before anything is computed or written."""
    probe = out
    while not probe.exists():
        if probe.parent == probe:
            break
        probe = probe.parent
    if not probe.is_dir():
        where = "is a file" if probe == out else f"lies under {probe}, which is a file"
        raise _UsageError(f"--out {out}: {where}, not a folder")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise _UsageError(f"--out {out}: {probe} is not writable")
    for kernel in kernels:
        target = _sources.kernel_path(kernel, out)
        if target.exists() and not target.is_file():
            raise _UsageError(f"--out {out}: {target.name} exists and is not a file")


@contextmanager
def _sigint_deferred():
    """Hold Ctrl-C while the files are written (milliseconds), so that an interrupt leaves either
    all of them or none replaced; it is raised once they are."""
    if (threading.current_thread() is not threading.main_thread()
            or signal.getsignal(signal.SIGINT) is signal.SIG_IGN):
        yield
        return
    caught = []
    old = signal.signal(signal.SIGINT, lambda *_: caught.append(True))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)
    if caught:
        raise KeyboardInterrupt


def _jobs(args):
    """[(problem, equation path, kernels)]: what this run emits, in registration order."""
    asked = tuple(dict.fromkeys(args.kernel or ()))
    if args.scenario:
        problems = [_problems.get(n) for n in dict.fromkeys(args.scenario)]
        names = {p.name for p in problems}
        for k in asked:
            if _sources.owner(k)[0].name not in names:
                raise _UsageError(f"--kernel {k} belongs to problem "
                                  f"{_sources.owner(k)[0].name!r}, not to --scenario "
                                  + " ".join(sorted(names)))
    elif asked:
        problems = list(dict.fromkeys(_sources.owner(k)[0] for k in asked))
    elif args.equation is not None:
        problems = [_problems.DEFAULT]
    else:
        problems = [p for p in _sources.problems() if p.kernels]
        found = [p for p in problems if _sources.default_equation(p).is_file()]
        if not found:   # not one equation: the derivation has not run
            try:
                _sources.read_equation_document(_sources.default_equation(problems[0]))
            except FileNotFoundError as exc:
                raise _UsageError(str(exc)) from None
        for p in problems:
            if p not in found:
                print(f"codegen: note: no {_sources.default_equation(p).name} in generated/: "
                      f"the kernels of problem {p.name!r} are not emitted", file=sys.stderr)
        problems = found
    if args.equation is not None and len(problems) > 1:
        raise _UsageError("--equation is one problem's file; name that problem with one "
                          "--scenario (asked: " + ", ".join(p.name for p in problems) + ")")
    jobs = []
    for p in problems:
        if not p.kernels:
            raise _UsageError(f"problem {p.name!r} declares no kernel (problem/problems.py)")
        eq = Path(args.equation) if args.equation is not None else _sources.default_equation(p)
        # in the order asked (the order of the lines printed)
        jobs.append((p, eq, tuple(k for k in asked if k in p.kernels) if asked else
                     tuple(p.kernels)))
    return jobs


def _run(args, written):
    if args.equation is not None and not args.equation.strip():
        raise _UsageError("--equation needs a file name (got an empty string)")
    out = Path(args.out_dir) if args.out_dir is not None else None
    if out is not None:
        # generated/ is written by the main job (the default, no --out); --out is a side folder
        try:
            artifacts.check_side_output(out)
        except ValueError as exc:
            raise _UsageError(str(exc)) from None
    jobs = _jobs(args)
    for problem, eq, _ in jobs:
        try:
            _sources.read_equation_document(eq, problem)
        except (FileNotFoundError, _sources.EquationFormatError) as exc:
            raise _UsageError(str(exc)) from None
    current, stale = [], []
    for problem, eq, kernels in jobs:
        now = [k for k in kernels if not args.force and _sources.is_current(k, eq, out)]
        current += now
        stale.append((problem, eq, tuple(k for k in kernels if k not in now)))
    stale = [job for job in stale if job[2]]
    if stale:       # a read-only checkout whose kernels are current is fine
        names = [k for _, _, ks in stale for k in ks]
        _check_out(_sources.kernel_path(names[0], out).parent, names)
    paths = [_sources.kernel_path(k, out) for k in current]
    for p in paths:
        print(f"current {p} (same expression and emitter sha256; nothing recomputed)")
    if stale:
        from . import emit as _emit      # SymPy is imported only when there is C to write
        # the header names the command, not this run's paths: regenerating elsewhere gives the
        # same bytes
        rendered = {}
        try:
            for problem, eq, kernels in stale:
                rendered.update(_emit.render(eq, out, kernels, command="python -m codegen emit",
                                             problem=problem))
        except (FileNotFoundError, _emit.EquationFormatError) as exc:
            raise _UsageError(str(exc)) from None
        with _sigint_deferred():
            for p, text in rendered.items():
                try:
                    _emit.write({p: text})
                except OSError as exc:      # a full disk: the file keeps its old content
                    raise clikit.Failed(f"cannot write {p}: {exc.strerror or exc}; no file "
                                        "half-written") from None
                written.append(p)
        for p in rendered:
            print(f"wrote {p}")
        paths += list(rendered)
    if args.build:
        from . import build as _build
        try:
            for p in paths:
                print(f"built {_build.build(p.read_text())}")
        except (_build.CompilerNotFoundError, _build.BuildError) as exc:
            print(f"codegen: error: {exc}", file=sys.stderr)
            return 1
    return 0


def _emit_command(args):
    written = []
    try:
        return _run(args, written)
    except KeyboardInterrupt:
        if written:     # the writes are all-or-none (_sigint_deferred): say which were made
            raise clikit.Interrupted(f"wrote {', '.join(str(p) for p in written)} before it "
                                     "(each whole)") from None
        raise
    except (_UsageError, clikit.Failed) as exc:
        if written:
            raise type(exc)(f"{exc} ({len(written)} file(s) written before)") from None
        raise


#: the command line (clikit): one line per error, exit 2 bad input, 1 a failed write or build,
#: 130 Ctrl-C
APP = clikit.App("codegen", "amplitude equation -> C kernels",
                 build=lambda: (_parser(), {"emit": _emit_command}))


def main(argv=None):
    """Entry point; returns the exit status."""
    return APP.main(argv)


if __name__ == "__main__":
    clikit.single_threaded_env()
    sys.exit(main())
