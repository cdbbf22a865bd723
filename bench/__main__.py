"""Run the benchmark modules, each in its own process, and print every result table once.

    python -m bench                    # every module of MODULES, in order
    python -m bench kernel dynamics    # only these
    python -m bench --verbose ...      # also pass each module's own stdout through
    python -m bench readme-table       # the README's performance table from bench/results/
    python -m bench readme-table --check | --write
    python -m bench summary [names]    # the target verdicts from bench/results/, nothing run

A benchmark module ``bench/<name>.py``, registered by adding its name to MODULES below:

* has a ``main()`` and runs as ``python -m bench.<name>`` from the project root (a fresh process
  per module keeps one stage's imports and caches from flattering another's timings);
* writes ``bench/results/<name>.md``: its tables, for people; the runner prints this file, so
  the module's own stdout is not shown (progress may go to stderr, which is passed through);
* writes ``bench/results/<name>.json``: its summary, for the README and the verdicts, as
  described in :mod:`bench.report`:
  ``{"name": ..., "source": "bench/<name>.py", "rows": [{"quantity": ..., "value": ..., "target":
  ... or null, "met": true/false or null}]}`` with display strings (units included) for value and
  target. The modules that predate this convention do not write it; bench/report.py derives
  theirs from their .md.

A missed target does not fail the run (the numbers are still worth having) but is marked MISSED
in the module's verdict table and listed again at the end; a module that fails, writes no .md, or
leaves no summary makes the exit status 1.
"""
import subprocess
import sys
import time
from pathlib import Path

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
    "oscillatory",
]


def _run(name, verbose):
    """Run ``bench.<name>``; returns (exit status, its stdout, seconds)."""
    t0 = time.perf_counter()
    # as a module from the project root: a script's own folder on sys.path would let
    # bench/derivation.py shadow the derivation package
    p = subprocess.run([sys.executable, "-m", f"bench.{name}"], cwd=HERE.parent,
                       stdout=None if verbose else subprocess.PIPE, text=True)
    return p.returncode, p.stdout or "", time.perf_counter() - t0


def _verdicts(name, doc):
    from bench import report
    rows = doc["rows"]
    if not rows:
        return f"bench/{name}: no targets (see bench/results/{name}.md)"
    return f"Summary of bench/{name} (met / MISSED: against its target):\n\n" \
        + report.targets_table(rows)


def _summary_only(names):
    from bench import report
    missed = []
    for name in names:
        doc = report.summary(name)
        if doc is None:
            print(f"bench/{name}: no summary in bench/results/")
            continue
        print(_verdicts(name, doc) + "\n")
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


def main(argv=None):
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ["readme-table"]:
        from bench import report
        return report.main(argv[1:])
    if argv[:1] == ["summary"]:
        return _summary_only(argv[1:] or MODULES)
    verbose = "--verbose" in argv
    names = [a for a in argv if a != "--verbose"] or MODULES
    unknown = [n for n in names if not (HERE / f"{n}.py").exists()]
    if unknown:
        print(f"bench: no benchmark named {', '.join(map(repr, unknown))}; modules: "
              + ", ".join(MODULES), file=sys.stderr)
        return 2
    from bench import report
    problems, missed = [], []
    for name in names:
        print(f"== bench/{name}.py", flush=True)
        md, js = (HERE / "results" / f"{name}{ext}" for ext in (".md", ".json"))
        before = {p: p.stat().st_mtime if p.exists() else None for p in (md, js)}
        rc, out, dt = _run(name, verbose)
        print(f"   ({dt:.1f} s, exit {rc})", flush=True)
        if rc:
            tail = "\n".join(out.splitlines()[-30:])
            print(f"bench/{name} failed (exit {rc}); last lines of its output:\n{tail}",
                  file=sys.stderr)
            problems.append(f"{name}: exit status {rc}")
            continue
        if not md.exists() or md.stat().st_mtime == before[md]:
            problems.append(f"{name}: wrote no bench/results/{name}.md")
            continue
        print(md.read_text(), flush=True)
        if name not in report.PARSERS and (not js.exists() or js.stat().st_mtime == before[js]):
            # a summary left from an earlier run would put old numbers into the README
            problems.append(f"{name}: wrote no bench/results/{name}.json")
            continue
        try:
            doc = report.write_summary(name)
        except report.FormatChanged as exc:
            problems.append(f"{name}: {exc}")
            continue
        if doc is None:
            problems.append(f"{name}: no summary (bench/results/{name}.json) and no parser")
            continue
        print(_verdicts(name, doc) + "\n", flush=True)
        missed += [(name, r) for r in doc["rows"] if r["met"] is False]
    _final(problems, missed)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
