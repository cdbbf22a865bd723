"""Run the benchmark modules, each in its own process, and print every result table once.

    python -m bench                    # every module of MODULES, tables into build/bench/
                                       # (the command `run` is implied: python -m bench run ...)
    python -m bench kernel dynamics    # only these
    python -m bench --record ...       # into the tracked bench/results/ (the only writer)
    python -m bench --results DIR ...  # into DIR
    python -m bench --smoke [--results DIR]
                                       # every module quick (seconds), into DIR or a
                                       # temporary folder: does every benchmark still run?
    python -m bench --verbose ...      # also pass each module's own stdout through
    python -m bench readme-table [--results DIR] [--check | --write]
                                       # docs/RESULTS.md's performance table (bench/results/)
    python -m bench summary [--results DIR] [names]
                                       # the target verdicts (from bench/results/), nothing run

The command line is a :class:`clikit.App`: bad input is one line ``bench: error: ...``, exit
status 2, nothing run; Ctrl-C one line, exit 130 (the tables of the modules finished before it
are whole: each is written atomically); ``--results DIR`` is checked as the kit checks an
``--out-dir`` (a folder, or a new one in an existing writable folder, outside generated/).

Where a run writes and whether it is the smoke run is fixed in :mod:`bench.config`; the runner
passes its choice to each module's process through the environment (``$SF_BENCH_RESULTS``,
``$SF_BENCH_SMOKE``).

A benchmark module ``bench/<name>.py``, registered by adding its name to MODULES below:

* has a ``main()`` and runs as ``python -m bench.<name>`` from the project root (a fresh process
  per module keeps one stage's imports and caches from flattering another's timings);
* writes ``<name>.md`` into ``config.results_dir()`` (through ``config.write``): its tables, for
  people; the runner prints this file, so the module's own stdout is not shown (progress may go
  to stderr, which is passed through);
* writes ``<name>.json`` beside it: its summary, for docs/RESULTS.md and the verdicts, as in
  :mod:`bench.report`: ``{"name": ..., "source": "bench/<name>.py", "rows": [{"quantity": ...,
  "value": ..., "target": ... or null, "met": true/false or null}]}`` with display strings
  (units included) for value and target. The modules that predate this convention do not write
  it; bench/report.py derives theirs from their .md;
* when ``config.smoke()`` is true, runs the same code on its smallest sizes, in seconds.

A missed target does not fail the run (the numbers are still worth having) but is marked MISSED
in the module's verdict table and listed again at the end; a module that fails, writes no .md, or
leaves no summary makes the exit status 1.
"""
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import clikit
from bench import config

HERE = Path(__file__).resolve().parent

#: the benchmark modules, in the order `make bench` runs them: one line per module
MODULES = [
    "deflection",
    "coefficients",
    "derivation",
    "kernel",
    "dynamics",
    "stress",
    "fullmodel",
    "fullmodel_time",
    "fullmodel_orbits",
    "oscillatory",
    "distributed",
]


#: the commands; a command line that starts with none of them runs modules (``run``)
COMMANDS = ("run", "summary", "readme-table")


def _run(name, results, smoke, verbose):
    """Run ``bench.<name>`` writing into ``results``; returns (exit status, its stdout, seconds)."""
    env = dict(os.environ)
    env[config.RESULTS_ENV] = str(results)
    env[config.SMOKE_ENV] = "1" if smoke else "0"   # also over a value left in the shell
    t0 = time.perf_counter()
    # as a module from the project root: a script's own folder on sys.path would let
    # bench/derivation.py shadow the derivation package
    p = subprocess.run([sys.executable, "-m", f"bench.{name}"], cwd=HERE.parent, env=env,
                       stdout=None if verbose else subprocess.PIPE, text=True)
    return p.returncode, p.stdout or "", time.perf_counter() - t0


def _shown(results):
    """``results`` as printed: relative to the project when inside it."""
    try:
        return str(Path(results).resolve().relative_to(config.ROOT))
    except ValueError:
        return str(results)


def _verdicts(name, doc, results):
    from bench import report
    rows = doc["rows"]
    if not rows:
        return f"bench/{name}: no targets (see {_shown(results)}/{name}.md)"
    return f"Summary of bench/{name} (met / MISSED: against its target):\n\n" \
        + report.targets_table(rows)


def _stamp(path):
    """What tells a rewritten file from the one before the run (None: absent)."""
    if not path.exists():
        return None
    st = path.stat()
    return st.st_mtime_ns, st.st_ino, st.st_size


def _summary_only(names, results):
    from bench import report
    missed = []
    for name in names:
        doc = report.summary(name, results)
        if doc is None:
            print(f"bench/{name}: no summary in {_shown(results)}/")
            continue
        print(_verdicts(name, doc, results) + "\n")
        missed += [(name, r) for r in doc["rows"] if r["met"] is False]
    _final([], missed)
    return 0


def _final(problems, missed):
    print("== bench summary")
    if missed:
        print("MISSED targets:")
        for name, r in missed:
            print(f"  - {name}: {r['quantity']}: {r['value']} (target {r['target']})")
    else:
        print("every target met")
    for p in problems:
        print(f"  - problem: {p}")


def _check_names(names):
    unknown = [n for n in names if n not in MODULES]
    if unknown:
        raise clikit.UsageError(f"no benchmark named {', '.join(map(repr, unknown))}; modules: "
                         + ", ".join(MODULES))


def _run_all(names, results, smoke, verbose):
    from bench import report
    problems, missed = [], []
    t_all = time.perf_counter()
    for name in names:
        print(f"== bench/{name}.py", flush=True)
        md, js = (Path(results) / f"{name}{ext}" for ext in (".md", ".json"))
        before = {p: _stamp(p) for p in (md, js)}
        rc, out, dt = _run(name, results, smoke, verbose)
        print(f"   ({dt:.1f} s, exit {rc})", flush=True)
        if rc:
            tail = "\n".join(out.splitlines()[-30:])
            print(f"bench/{name} failed (exit {rc}); last lines of its output:\n{tail}",
                  file=sys.stderr)
            problems.append(f"{name}: exit status {rc}")
            continue
        if _stamp(md) in (None, before[md]):
            problems.append(f"{name}: wrote no {_shown(results)}/{name}.md")
            continue
        if not smoke or verbose:
            print(md.read_text(), flush=True)
        if name not in report.PARSERS and _stamp(js) in (None, before[js]):
            # a summary left from an earlier run would put old numbers into docs/RESULTS.md
            problems.append(f"{name}: wrote no {_shown(results)}/{name}.json")
            continue
        try:
            doc = report.write_summary(name, results)
        except report.FormatChanged as exc:
            problems.append(f"{name}: {exc}")
            continue
        if doc is None:
            problems.append(f"{name}: no summary ({name}.json) and no parser")
            continue
        if not smoke:
            print(_verdicts(name, doc, results) + "\n", flush=True)
        missed += [(name, r) for r in doc["rows"] if r["met"] is False]
    if smoke:
        # a smoke run's verdicts mean nothing: only whether every module ran
        print(f"== bench smoke run: {len(names)} modules in {time.perf_counter() - t_all:.0f} s, "
              + (f"{len(problems)} failed" if problems else "every one ran and wrote its tables"))
        for p in problems:
            print(f"  - problem: {p}")
    else:
        print(f"tables in {_shown(results)}/")
        _final(problems, missed)
    return 1 if problems else 0


def _names(parser):
    parser.add_argument("names", nargs="*", metavar="NAME",
                        help="benchmark modules (default: all of them, in this order: "
                             + ", ".join(MODULES) + ")")


def _results(text):
    """``--results DIR``: a folder written into, checked as the kit checks ``--out-dir``."""
    return clikit.check_out_dir(text, "--results")


def _build():
    p = clikit.Parser(prog="python -m bench", description=__doc__.splitlines()[0],
                      epilog="Without a command the command line is run's: python -m bench "
                             "[--smoke] [names].")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=clikit.Parser)
    r = sub.add_parser("run", help="run the benchmark modules (the default command)",
                       description="run the benchmark modules, each in its own process")
    r.add_argument("--record", action="store_true",
                   help="write the tracked bench/results/ (docs/RESULTS.md's table comes from it)")
    r.add_argument("--results", metavar="DIR", default=None,
                   help="write into DIR (made if its parent exists; default build/bench/; "
                        "with --smoke a temporary one)")
    r.add_argument("--smoke", action="store_true",
                   help="every module on its smallest sizes, in seconds: does it still run?")
    r.add_argument("--verbose", action="store_true",
                   help="also pass each module's own stdout through")
    _names(r)
    s = sub.add_parser("summary", help="the target verdicts of recorded results, nothing run",
                       description="the target verdicts of recorded results, nothing run")
    s.add_argument("--results", type=Path, default=config.RECORDED, metavar="DIR",
                   help="the results folder read (default bench/results/)")
    _names(s)
    t = sub.add_parser("readme-table", add_help=False,
                       help="docs/RESULTS.md's performance table (python -m bench readme-table "
                            "--help: its options)")
    # its options are bench/report.py's (main() passes them after "--")
    t.add_argument("rest", nargs="*", help="the options of bench/report.py's main")
    return p, {"run": _run_command, "summary": _summary_command, "readme-table": _table_command}


def _table_command(a):
    from bench import report
    return report.main(a.rest)


def _summary_command(a):
    _check_names(a.names)
    return _summary_only(a.names or MODULES, a.results)


def _run_command(a):
    _check_names(a.names)
    if a.record and (a.smoke or a.results is not None):
        raise clikit.UsageError("--record writes the full run into bench/results/; it takes "
                                "neither --smoke nor --results")
    if a.results is not None:
        a.results = _results(a.results).resolve()     # the modules run from the project root
        if a.results == config.RECORDED.resolve():
            raise clikit.UsageError("bench/results/ is written by --record only")
    names = a.names or MODULES
    if a.smoke and a.results is None:
        with tempfile.TemporaryDirectory(prefix="bench-smoke-") as tmp:
            return _run_all(names, Path(tmp), True, a.verbose)
    results = config.RECORDED if a.record else (a.results or config.SCRATCH)
    results.mkdir(parents=True, exist_ok=True)
    return _run_all(names, results, a.smoke, a.verbose)


APP = clikit.App("bench", __doc__.splitlines()[0], build=_build, list_problems=False,
                 interrupted={"run": "the tables of the modules finished before it are whole"})


def main(argv=None):
    """``python -m bench [run] [options] [names]``, ``summary``, ``readme-table``; the exit
    status (0, 1 a module failed, 2 bad input, 130 Ctrl-C)."""
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ["readme-table"]:
        argv = ["readme-table", "--", *argv[1:]]
    elif not argv or (argv[0] not in COMMANDS and argv[0] not in ("-h", "--help")):
        argv = ["run", *argv]
    return APP.main(argv)


if __name__ == "__main__":
    sys.exit(main())
