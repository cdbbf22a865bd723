"""``python -m numerics coefficients --order 2``: the next order's coefficients document (generated/coefficients_order2.json).

Same layout as ``coefficients.json`` ("values" with digits and evidence) plus "checks" (the
relations the derivation left to the numbers: |value| at both working precisions), "tip" (the
O(eps^3/2) tip displacement per harmonic, component and monomial, verified digits) and
"consistency" (the n = 1 fields' fifth boundary condition, solved with four: its residual).
"""
from __future__ import annotations

import sys
import time

import artifacts
from clikit import UsageError
from problem import problems

from .coefficients import DIGITS_MEANING

__all__ = ["run", "document"]


def _request(args):
    from . import cli, trees
    if args.only is not None or args.shear_free or args.route != "closed" or args.cross_route:
        raise UsageError("--order 2 computes the full set by the closed form (no --only, "
                         "--shear-free, --route quad, --cross-route)")
    digits, drag, _ = cli._options(args)
    problem = problems.get(args.scenario).with_order(2)
    default = cli.INTEGRANDS.with_name(problem.file_name("integrands", "json"))
    doc, source, sha = cli._load_integrands(args.integrands, default)
    if int(doc.get("order", 1)) != 2:
        raise UsageError(f"{source}: not an order-2 document (its order is {doc.get('order', 1)})")
    try:
        trees.validate_document(doc)
    except trees.TreeError as exc:
        raise UsageError(str(exc)) from None
    if args.main_job and (args.out_dir or args.integrands is not None or str(drag) != "1/2"):
        raise UsageError("--main-job is the full set from the derived integrands at drag 1/2")
    if args.prove:
        # the ball construction of the u3 fields (roots of p_2, p_3, the particular solutions,
        # the boundary fit in acb) is not built: refuse rather than claim a proof
        raise UsageError("--order 2 --prove: the ball proof of the next order's coefficients "
                         "is not available yet (their digits are verified by two working "
                         "precisions and the power-series route)")
    out = artifacts.GENERATED if args.main_job else (cli._side_out(args.out_dir) if args.out_dir else None)
    return {"digits": digits, "drag": drag, "doc": doc, "source": source, "sha": sha,
            "out": out, "problem": problem, "filename": problem.file_name("coefficients", "json")}


def document(req, result, code):
    from .cli import _versions
    return {
        "schema": 1, "order": 2,
        "inputs": {"digits": req["digits"], "drag": str(req["drag"]), "order": 2,
                   "integrands": req["source"], "integrands_sha256": req["sha"]},
        "digits_meaning": dict(DIGITS_MEANING, two_routes=(
            "n such that the power-series route (numerics/order2_series.py: every field a "
            "truncated Taylor series, the u3 problems by their recurrence) rounds to the same "
            "n-digit parts, at most the digits requested")),
        "values": result["values"],
        "checks": result["checks"],
        "tip": result["tip"],
        "consistency": result["residuals"],
        "meaning": {
            "checks": "trees of the integrands document that must vanish: |value| at the higher "
                      "and the lower working precision (a value that falls with the precision "
                      "is zero to it)",
            "tip": "r_3(1) per harmonic n, component and monomial of (W, W*, chi, g), digits by "
                   "two working precisions",
            "consistency": "the harmonic-1 fields: four of the five boundary conditions solved, "
                           "the residual of the dropped one (absolute, and the largest term of "
                           "the conditions' balances as its scale)"},
        "provenance": {
            "working_precisions": result["working_precisions"],
            "attempts": result["attempts"],
            "verification": "each value computed at both working precisions; only the digits "
                            "(normwise) on which both agree are written",
            "method": "closed form: the u3 fields solved exactly as exponential polynomials "
                      "(numerics/bvp_fields.py), every tree by exact exponential-polynomial "
                      "quadrature (numerics/order2.py); two_routes: every field a power series, "
                      "the u3 problems by their Taylor recurrence (numerics/order2_series.py), "
                      "at the higher working precision + 10",
            "versions": _versions(),
            "code_sha256": code,
        },
    }


def _code():
    from pathlib import Path

    from . import bvp_fields, cli, order2, order2_series
    return artifacts.sha256_json([cli._code_hash(), artifacts.source_hash(
        bvp_fields, order2, order2_series, Path(__file__))])


def _print_values(doc, seconds):
    from .cli import evidence_text
    wp = doc["provenance"]["working_precisions"]
    from problem.problems import ORDER2_COEFFICIENTS
    order = ["Fc", "omega", "Lambda", "alpha", "beta", "gamma", "xi_par", "xi_perp"]
    order = [k for k in order + list(ORDER2_COEFFICIENTS) if k in doc["values"]]
    width = max(len(k) for k in order)
    for k in order:
        v = doc["values"][k]
        line = f"{k:<{width}} = {v['re']}"
        if "im" in v:
            line += f"  {'-' if v['im'].startswith('-') else '+'}{v['im'].lstrip('-')}i"
        sys.stdout.write(f"{line}   {evidence_text(v, wp)}\n")
    if seconds is not None:
        sys.stdout.write(f"({seconds:.3f} s)\n")


def run(args):
    """The --order 2 request: compute, (prove), write; returns the exit status."""
    from . import cli
    from .order2 import compute
    req = _request(args)
    code = _code()
    key = artifacts.sha256_json({"order": 2, "digits": req["digits"], "drag": str(req["drag"]),
                                 "sha": req["sha"], "code": code, "prove": bool(args.prove)})
    cache_root = (req["out"] / "cache") if req["out"] is not None else artifacts.CACHE
    cache_path = cache_root / f"coefficients-order2-{key[:24]}.json"
    doc = artifacts.read_json(cache_path)
    seconds = None
    if doc is None:
        t0 = time.perf_counter()
        progress = cli.Progress()
        try:
            result = compute(req["doc"], req["digits"], req["drag"], progress=progress)
        finally:
            progress.clear()
        short = {k: v["digits"] for k, v in result["values"].items() if v["digits"] < req["digits"]}
        if short:
            sys.stderr.write("numerics: error: " + cli._shortfall(
                short, req["digits"], "two working precisions agree on") + "\n")
            return 1
        # the second route (power series, numerics/order2_series.py) ten digits higher: it
        # loses about ten to cancellation in its alternating expansions
        from mpmath import mp

        from .coefficients import agreeing_digits
        from .order2_series import series_values
        progress = cli.Progress()
        try:
            progress("the power-series route")
            other, _ = series_values(req["doc"], result["working_precisions"][1] + 10,
                                     drag=req["drag"])
        finally:
            progress.clear()
        with mp.workdps(result["working_precisions"][1]):
            for k, v in result["values"].items():
                v["evidence"]["two_routes"] = agreeing_digits(other[k], result["raw"]["values"][k],
                                                              req["digits"])
        doc = document(req, result, code)
        if args.prove:
            from .proof import order2 as proof2
            rec = proof2.prove(req["doc"], result, req["digits"])
            doc["provenance"]["proof"] = rec
            for k, r in rec["values"].items():
                doc["values"][k]["evidence"]["proven"] = r["proven"]
            if not rec["ok"]:
                sys.stderr.write(f"numerics: error: {cli._unproven(rec)}; nothing written\n")
                return 1
        seconds = time.perf_counter() - t0
        artifacts.atomic_write_json(cache_path, doc)
    written = None
    if req["out"] is not None:
        written = req["out"] / req["filename"]
        if not artifacts.write_if_changed(written, artifacts.json_bytes(doc)):
            written = f"{written} (unchanged)"
    if args.json:
        import json
        sys.stdout.write(json.dumps(doc, indent=1, sort_keys=True) + "\n")
    else:
        _print_values(doc, seconds)
        for k, c in doc["checks"].items():
            sys.stdout.write(f"check {k}: |value| {c['abs']} (lower precision "
                             f"{c['lower_precision_abs']})\n")
        for k, c in doc["consistency"].items():
            sys.stdout.write(f"n = 1 field {k}: condition {c['dropped_condition']} residual "
                             f"{c['residual']} (lower precision {c['lower_precision_residual']}, "
                             f"scale {c['scale']})\n")
    if written is not None:
        sys.stderr.write(f"numerics: wrote {written}\n")
    return 0
