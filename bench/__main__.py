"""Run every benchmark script ``bench/<area>.py`` in its own process and print the tables.

Each script writes ``bench/results/<area>.md``; a fresh process per script keeps one stage's
imports and caches from flattering another's timings.
"""
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ORDER = ["deflection", "coefficients", "derivation", "kernel", "dynamics", "stress"]


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    areas = argv or [a for a in ORDER if (HERE / f"{a}.py").exists()]
    failed = []
    for area in areas:
        script = HERE / f"{area}.py"
        if not script.exists():
            print(f"bench: no benchmark named {area!r}", file=sys.stderr)
            return 2
        print(f"== bench/{area}.py", flush=True)
        t0 = time.perf_counter()
        # run as a module from the project root: a script's own folder on sys.path would let
        # bench/derivation.py shadow the derivation package
        rc = subprocess.call([sys.executable, "-m", f"bench.{area}"], cwd=HERE.parent)
        print(f"   ({time.perf_counter() - t0:.1f} s, exit {rc})", flush=True)
        if rc:
            failed.append(area)
            continue
        result = HERE / "results" / f"{area}.md"
        if result.exists():
            print(result.read_text())
    if failed:
        print("bench: failed: " + ", ".join(failed), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
