"""Benchmark of the distributed follower load: its derivation against the tip force's, its coefficients at 30 to 1000 digits.

Each measurement is a fresh Python process running the project's own command line, timed by
its CPU time (user + system of the child; the wall time is shown too, but on a shared machine it
measures the neighbours):

* the derivation from scratch (``python -m derivation derive --force`` into a temporary folder),
  distributed load against the tip force (target: under 2x: the variable coefficient costs the
  symbolic stage little);
* the coefficients of the load (``python -m numerics coefficients --scenario distributed-load``)
  at 30 and 100 digits with ``--prove`` (target: 100 proven digits in under 10 s) and at 1000
  digits (two precisions; timed, no target), and the same at 100 digits for the tip force;
* the full model's coefficients of the load (N = 40 and the check at N = 30), with the largest
  relative difference from the pipeline's.

Writes distributed.md and its summary distributed.json (bench/config.py, bench/report.py).

    .venv/bin/python -m bench.distributed [--repeat N]

The smoke run: one derivation of each, 30 digits only, and the full model at N = 24 / 20.
"""
from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse
import json
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench import config

ROOT = Path(__file__).resolve().parents[1]
TARGET_RATIO = 2.0
TARGET_100 = 10.0


def _child(args):
    """(CPU seconds, wall seconds, stdout) of one command-line run in a fresh process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "-m", *args], cwd=ROOT, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if out.returncode != 0:
        raise RuntimeError(f"{' '.join(args)}: {out.stderr.strip()}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return cpu, wall, out.stdout


def _median(runs):
    return statistics.median(r[0] for r in runs), statistics.median(r[1] for r in runs)


def _row(quantity, value, target=None, met=None):
    return {"quantity": quantity, "value": value, "target": target,
            "met": None if target is None else bool(met)}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=config.sizes(3, 1))
    args = ap.parse_args(argv)
    sys.path.insert(0, str(ROOT))
    derive = {}
    for label, extra in (("tip follower force", []), ("distributed load", ["--scenario", "distributed-load"])):
        runs = []
        for _ in range(args.repeat):
            with tempfile.TemporaryDirectory() as d:
                runs.append(_child(["derivation", "derive", *extra, "--out-dir", d, "--force"]))
        derive[label] = _median(runs)
    ratio = derive["distributed load"][0] / derive["tip follower force"][0]

    numerics = []
    for label, extra in config.sizes(
            [("distributed load, 30 digits, proven", ["--digits", "30", "--prove"]),
             ("distributed load, 100 digits, proven", ["--digits", "100", "--prove"]),
             ("distributed load, 1000 digits (two precisions)", ["--digits", "1000"]),
             ("tip follower force, 100 digits, proven", ["--digits", "100", "--prove", "--tip"])],
            [("distributed load, 30 digits, proven", ["--digits", "30", "--prove"])]):
        cmd = ["numerics", "coefficients", "--json"]
        if "--tip" not in extra:
            cmd += ["--scenario", "distributed-load"]
        cmd += [x for x in extra if x != "--tip"]
        cpu, wall, out = _child(cmd)
        doc = json.loads(out)
        least = min(v["digits"] for v in doc["values"].values())
        proven = [v["evidence"].get("proven") for v in doc["values"].values()]
        numerics.append((label, cpu, wall, least, min(proven) if all(proven) else None))

    from fullmodel.coefficients import coefficients
    from fullmodel.model import DISTRIBUTED
    N, N_check = config.sizes((40, 30), (24, 20))
    t0 = time.process_time()
    fm = coefficients(0.5, N=N, N_check=N_check, actuation=DISTRIBUTED)
    t_fm = time.process_time() - t0
    ref = json.loads((ROOT / "generated" / "coefficients_distributed_load.json").read_text())["values"]
    rel = {}
    for k in ("gamma", "xi_par", "xi_perp", "alpha", "beta"):
        z = complex(float(ref[k]["re"]), float(ref[k].get("im") or 0))
        rel[k] = abs(complex(fm[k].value) - z) / abs(z)

    lines = ["# Distributed follower load", "",
             f"Machine: {platform.machine()}, Python {platform.python_version()}; every row a fresh "
             f"process of the command line (derivations: median of {args.repeat}).", "",
             "| derivation from scratch | CPU s | wall s | CPU vs tip force |", "|---|---|---|---|"]
    for label, (cpu, wall) in derive.items():
        lines.append(f"| {label} | {cpu:.2f} | {wall:.2f} | {cpu / derive['tip follower force'][0]:.2f}x |")
    lines += ["", f"Distributed-load derivation / tip-force derivation (CPU): **{ratio:.2f}x** "
                  f"(target under {TARGET_RATIO:g}x: {'met' if ratio < TARGET_RATIO else 'MISSED'}).", "",
              "| coefficients (`python -m numerics coefficients`) | CPU s | wall s | least verified digits | least proven |",
              "|---|---|---|---|---|"]
    for label, cpu, wall, least, proven in numerics:
        lines.append(f"| {label} | {cpu:.2f} | {wall:.2f} | {least} | {proven if proven else '-'} |")
    lines += ["", f"Full model, the load's coefficients at N = {N} with the check at N = {N_check}: "
                  f"{t_fm:.2f} CPU s; largest relative difference from the pipeline "
                  f"{max(rel.values()):.1e} (" + ", ".join(f"{k} {v:.1e}" for k, v in rel.items())
              + ").", ""]
    by = {label: (cpu, least, proven) for label, cpu, _, least, proven in numerics}
    summary = [_row(f"distributed-load derivation from scratch, CPU time against the tip force's "
                    f"(median of {args.repeat} fresh processes)",
                    f"{derive['distributed load'][0]:.2f} s vs {derive['tip follower force'][0]:.2f} s "
                    f"({ratio:.2f}x)", f"< {TARGET_RATIO:g}x", ratio < TARGET_RATIO)]
    key = "distributed load, 100 digits, proven"
    if key in by:
        cpu, least, proven = by[key]
        summary.append(_row("distributed-load coefficients, 100 digits proven by balls (fresh process)",
                            f"{cpu:.2f} s", f"< {TARGET_100:g} s",
                            cpu < TARGET_100 and least >= 100 and (proven or 0) >= 100))
    key = "distributed load, 1000 digits (two precisions)"
    if key in by:
        summary.append(_row("distributed-load coefficients, 1000 verified digits (fresh process)",
                            f"{by[key][0]:.1f} s ({by[key][1]} digits)"))
    summary.append(_row(f"full model against the pipeline, the load's coefficients (N = {N})",
                        f"{max(rel.values()):.1e} relative"))
    config.write("distributed", "\n".join(lines), summary)
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
