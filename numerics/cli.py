"""Command line of the numerics stage: ``python -m numerics {coefficients,drag-table}``.

``coefficients`` prints Fc, omega and the coefficients of eq. (amplitude shear), each with only
its verified digits.  It writes ``<out>/coefficients.json`` (docs/ARCHITECTURE.md) atomically
only when asked: ``--out-dir DIR`` for a side request, ``--main-job`` for the tracked
``generated/coefficients.json`` (what ``make derive`` runs); a side request never writes the
tracked folder.  A rerun with equal inputs (integrands sha256, digits, drag, subset, route, code
hash) is served from the cache (``<out>/cache/``, default ``generated/cache/``) and recomputes
nothing.  Bad input: one line on stderr, exit status 2, nothing written; a request whose digits
cannot be delivered (or, with ``--prove``, proven): one line naming the values that fell short,
exit status 1, nothing written.  On a terminal, a long run shows one overwritten progress line
per step on stderr.  Imports stay light (no SymPy) on this path.  ``drag-table --drag LIST``
takes a list like ``--G`` (``a,b,c``).

The command line is the project's kit (:mod:`clikit`): Ctrl-C one line, exit status 130; a
failed write (a full disk) one line, exit status 1, no file half-written.  Gone: the spellings
``python -m derivation coefficients|all|drag-table`` (which re-executed this stage),
``--out DIR`` (now ``--out-dir DIR``) and ``drag-table --drags`` (now ``--drag``).
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from fractions import Fraction
from pathlib import Path

import artifacts
import clikit
from clikit import Parser as _Parser, UsageError
from problem import problems

from .coefficients import DIGITS_MEANING, MAX_DIGITS

#: every value a request may name, in print order: Fc, omega, Lambda and the amplitude
#: equations' complex coefficients of the registered problems (problem/problems.py)
KNOWN = ("Fc", "omega", "Lambda") + tuple(dict.fromkeys(
    c for p in problems.PROBLEMS.values() for c in p.complex_parameters))
#: the paper's derived integrands; another problem's file is its Problem.file_name beside it
INTEGRANDS = artifacts.GENERATED / problems.DEFAULT.file_name("integrands", "json")




def _digits(text):
    try:
        n = int(text)
    except ValueError:
        raise UsageError(f"--digits must be an integer, got {text!r}") from None
    if not 1 <= n <= MAX_DIGITS:
        raise UsageError(f"--digits must be between 1 and {MAX_DIGITS}, got {n}")
    return n


def _drag_value(text):
    """One drag c of a --drag list (numerics.coefficients.parse_drag: exact, in [0, 1))."""
    from .coefficients import parse_drag
    try:
        return parse_drag(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _parser():
    epilog = clikit.problems_epilog()
    p = _Parser(prog="python -m numerics", description=__doc__.splitlines()[0], epilog=epilog)
    sub = p.add_subparsers(dest="command", metavar="{coefficients,drag-table}",
                           parser_class=_Parser,
                           help="coefficients: Fc, omega and the coefficients; drag-table: the "
                                "coefficients against the drag c")
    for name, help_ in (("coefficients", "compute the coefficients with verified digits"),):
        c = sub.add_parser(name, help=help_, description=help_, epilog=epilog)
        c.add_argument("--digits", default="15",
                       help="significant digits to write, counted normwise for complex values "
                            f"(1..{MAX_DIGITS}, default 15); fewer verified is an error (exit 1)")
        c.add_argument("--only", default=None,
                       help="comma-separated subset of " + ", ".join(KNOWN[2:]))
        c.add_argument("--drag", default="1/2", help="drag anisotropy c in (I - c t t), default 1/2")
        c.add_argument("--shear-free", action="store_true", help="alpha, beta, gamma only (no ell, no xi)")
        c.add_argument("--integrands", default=None,
                       help="integrands JSON (default generated/integrands.json) or 'reference'")
        # the problem reads its integrands (generated/integrands_<slug>.json) and writes
        # coefficients_<slug>.json, every coefficient it has (kappa too)
        clikit.add_scenario(c, problems.DEFAULT.name)
        c.add_argument("--route", choices=("closed", "quad"), default="closed",
                       help="closed-form exponential quadrature (default) or mpmath.quad")
        clikit.add_out_dir(c, default_text="none: the result is printed and cached; the "
                                            "folder gets coefficients.json and its cache/")
        c.add_argument("--main-job", action="store_true",
                       help="write the tracked generated/coefficients.json (what make derive runs)")
        c.add_argument("--order", type=int, choices=(1, 2), default=1,
                       help="1 (default): the paper's coefficients; 2: the next order's, from "
                            "generated/integrands_order2.json into coefficients_order2.json")
        c.add_argument("--json", action="store_true", help="print the JSON document instead of a table")
        c.add_argument("--prove", action="store_true",
                       help="prove the written digits with ball arithmetic (python-flint); "
                            "exit 1, nothing written, if a digit is not proven")
        c.add_argument("--check-only", action="store_true",
                       help="check the options (digits, drag, subset, --out-dir) and exit: 0 "
                            "if valid, 2 with the one-line error if not; nothing is read, "
                            "computed or written")
        c.add_argument("--cross-route", action="store_true",
                       help="also evaluate the other route (mpmath.quad for the closed form, and "
                            "back) at the lower working precision and record the digits on which "
                            "the two routes agree (slow)")
    help_ = "markdown table of the coefficients against the drag c"
    d = sub.add_parser("drag-table", help=help_, description=help_, epilog=epilog)
    d.add_argument("--drag", default="0,0.3,0.5", type=clikit.floats(_drag_value, name="drag values"),
                   metavar="LIST", help="comma-separated drag values c, each in [0, 1) "
                                        "(default 0,0.3,0.5)")
    d.add_argument("--digits", default="12",
                   help=f"verified digits per value (1..{MAX_DIGITS}, default 12)")
    d.add_argument("--show", default="6", help="significant digits shown (<= verified, default 6)")
    d.add_argument("--integrands", default=None, help="integrands JSON (default generated/integrands.json)")
    return p


def _load_integrands(spec, default=None):
    from . import trees
    if spec is not None and not spec.strip():
        raise UsageError("--integrands needs a file name (or 'reference')")
    if spec == "reference":
        from crosscheck.appendix_integrands import DOCUMENT
        return DOCUMENT, "reference", artifacts.sha256_bytes(trees.dumps(DOCUMENT).encode())
    path = Path(spec) if spec else (default or INTEGRANDS)
    if not path.exists():
        if spec:
            raise UsageError(f"integrands file not found: {path}")
        raise UsageError(f"{path} does not exist: run `make derive` first "
                         "(or pass --integrands reference for the hand-typed appendix forms)")
    try:
        doc = trees.load(path)
    except trees.TreeError as exc:
        raise UsageError(str(exc)) from None
    except UnicodeDecodeError as exc:        # binary or another encoding: not a JSON document
        raise UsageError(f"{path}: not a UTF-8 JSON document ({exc.reason} at byte "
                         f"{exc.start})") from None
    except (OSError, ValueError, RecursionError) as exc:     # a folder, unreadable, too deep
        what = artifacts.os_error_text(exc) if isinstance(exc, OSError) else f"{path}: {exc}"
        raise UsageError(f"cannot read the integrands: {what}") from None
    try:   # recorded relative to the project, so the JSON does not depend on where it lives
        source = str(path.resolve().relative_to(artifacts.ROOT))
    except ValueError:
        source = str(path)
    # hash what the integrands say, not the file's bytes: its provenance block (run times)
    # changes on every derivation run, and must not invalidate the coefficient cache
    content = {k: v for k, v in doc.items() if k != "provenance"}
    return doc, source, artifacts.sha256_json(content)


def _options(args):
    """digits, drag and the --only list, checked (before any integrands are read)."""
    from .coefficients import parse_drag
    digits = _digits(args.digits)
    try:
        drag = parse_drag(args.drag)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    wanted = None
    if args.only is not None:
        wanted = [w.strip() for w in args.only.split(",") if w.strip()]
        if not wanted:
            raise UsageError("--only needs at least one name")
        bad = [w for w in wanted if w not in KNOWN]
        if bad:
            raise UsageError(f"unknown coefficient(s) {', '.join(bad)} (known: {', '.join(KNOWN)})")
    return digits, drag, wanted


def _request(args):
    """Validated request (everything checked before anything is computed or written)."""
    from .coefficients import resolve_request
    digits, drag, wanted = _options(args)
    problem = problems.get(getattr(args, "scenario", problems.DEFAULT.name))
    # every problem's integrands lie beside INTEGRANDS (one name for the derived ones, patchable)
    default = INTEGRANDS.with_name(problem.file_name("integrands", "json"))
    doc, source, sha = _load_integrands(args.integrands, default)
    asked = wanted
    try:
        names = resolve_request(doc, wanted, drag, args.shear_free, problem)
    except ValueError as exc:
        raise UsageError(f"{source}: {exc}") from None
    if args.main_job and args.out_dir:
        raise UsageError("--main-job writes generated/; it takes no --out-dir")
    if args.prove:
        _prove_bounds(digits)
    if args.main_job and (asked is not None or args.shear_free or args.route != "closed"
                          or args.integrands is not None or drag != Fraction(1, 2)
                          or args.cross_route):
        raise UsageError("--main-job is the full set from the derived integrands at drag 1/2 "
                         "(closed route); a variant is a side request: use --out-dir DIR or "
                         "--json")
    if args.main_job:
        out = artifacts.GENERATED
    elif args.out_dir:
        out = _side_out(args.out_dir)
    else:
        out = None
    return {"digits": digits, "drag": drag, "doc": doc, "source": source, "sha": sha,
            "names": names, "only": sorted(set(names)) if asked is not None else None,
            "shear_free": bool(args.shear_free), "route": args.route, "out": out,
            "problem": problem, "filename": problem.file_name("coefficients", "json")}


def _prove_bounds(digits):
    """--prove needs python-flint, and the ball chain runs at most balls.MAX_DIGITS digits."""
    try:
        from . import balls
    except ImportError as exc:
        raise UsageError(f"--prove needs python-flint (pip install -e '.[balls]'): {exc}") from None
    if digits > balls.MAX_DIGITS:
        raise UsageError(f"--prove works up to --digits {balls.MAX_DIGITS}, got {digits}")


def _code_hash():
    from crosscheck import appendix_integrands as reference

    from . import (coefficients, deflection, expoly, linear, series, series_values, taylor,
                   tree_build, tree_closed, tree_quad, trees)
    # the proof (balls.py and every module of proof/) by path: its code is part of what a
    # --prove result depends on, and importing it needs python-flint, which a plain run does not;
    # the problem's data is every module of problem/ (the linear problems and the registry)
    here = Path(__file__).parent
    proof = [here / "balls.py"] + sorted((here / "proof").glob("*.py"))
    problem = sorted((here.parent / "problem").glob("*.py"))
    return artifacts.source_hash(expoly, trees, tree_closed, tree_quad, tree_build, coefficients,
                                 linear, deflection, reference, series, series_values, taylor,
                                 *problem, *proof, Path(__file__))


def _versions():
    import mpmath
    v = {"python": platform.python_version(), "mpmath": mpmath.__version__,
         "mpmath_backend": mpmath.libmp.BACKEND}
    try:
        import gmpy2
        v["gmpy2"] = gmpy2.version()
    except ImportError:  # pragma: no cover
        pass
    return v


def _document(req, result, code):
    inputs = {"digits": req["digits"], "drag": str(req["drag"]), "only": req["only"],
              "shear_free": req["shear_free"], "route": req["route"],
              "integrands": req["source"], "integrands_sha256": req["sha"]}
    problem = req.get("problem", problems.DEFAULT)
    if problem.name != problems.DEFAULT.name:
        inputs["scenario"] = problem.name
    method = ("closed form: exact exponential-polynomial quadrature (numerics/expoly.py)"
              if req["route"] == "closed" else "mpmath.quad (Gauss-Legendre, chained cumulative "
              "integrals for variable limits)")
    from .series_values import is_series_problem
    if is_series_problem(problem):
        method = ("power series at s = 0 of the variable-coefficient linear problems, degree from "
                  "a majorant tail bound (numerics/series.py); threshold by Newton on the boundary "
                  "determinant; " + ("the trees over truncated Taylor polynomials, exact products "
                                     "and integrals (numerics/taylor.py)" if req["route"] == "closed"
                                     else "the trees by " + method))
    values = result.values
    if problem.actuation != problems.TIP_FORCE:
        # the load parameter is not the paper's tip force: say what its threshold is, in which units
        act = problem.actuation
        values = dict(values)
        values[act.threshold] = dict(values[act.threshold], meaning=f"critical {act.meaning}",
                                     units=act.units)
    return {
        "schema": 1,
        "inputs": inputs,
        "digits_meaning": dict(DIGITS_MEANING),
        "values": values,
        "modes": result.modes,
        "provenance": {
            "working_precisions": result.working_precisions,
            "attempts": result.attempts,
            "verification": "each value computed at both working precisions; only the digits "
                            "(normwise, see digits_meaning) on which both agree are written",
            "fields_built": result.fields,
            "method": method,
            "versions": _versions(),
            "code_sha256": code,
        },
    }


def evidence_text(entry, working_precisions):
    """The bracket after a printed value: its digits and what each kind of evidence says.

    >>> evidence_text({"digits": 50, "evidence": {"two_precisions": 50, "proven": 53}}, [60, 70])
    '[50 digits: two precisions agree (dps 60 vs 70); 53 proven (balls)]'
    """
    ev = entry.get("evidence", {})
    text = f"[{entry['digits']} digits: two precisions agree (dps {working_precisions[0]} vs " \
           f"{working_precisions[1]})"
    if "two_routes" in ev:
        text += f"; {ev['two_routes']} two routes agree"
    if "proven" in ev:
        text += f"; {ev['proven']} proven (balls)"
    return text + "]"


def _print_table(doc, cached_path=None, stream=None, seconds=None):
    stream = stream or sys.stdout
    wp = doc["provenance"]["working_precisions"]
    order = [k for k in KNOWN if k in doc["values"]]
    width = max(len(k) for k in order)
    for k in order:
        v = doc["values"][k]
        if v["digits"] == 0:
            line = f"{k:<{width}} = (no digit verified)"
        else:
            line = f"{k:<{width}} = {v['re']}"
            if "im" in v:
                im = v["im"]
                line += f"  {'-' if im.startswith('-') else '+'}{im.lstrip('-')}i"
        meaning = f"  ({v['meaning']}, units {v['units']})" if "meaning" in v else ""
        stream.write(f"{line}   {evidence_text(v, wp)}{meaning}\n")
    if cached_path:
        stream.write(f"(cached: {cached_path}; nothing recomputed)\n")
    elif seconds is not None:
        stream.write(f"({seconds:.3f} s)\n")


class Progress:
    """A long run's progress on stderr: one line per step with the elapsed time, overwritten
    with a carriage return; shown only when stderr is a terminal (never into a file or pipe,
    so captured output stays clean)."""

    def __init__(self, stream=None, enabled=None):
        self.stream = sys.stderr if stream is None else stream
        if enabled is None:
            enabled = os.isatty(2) and getattr(self.stream, "isatty", lambda: False)()
        self.enabled = enabled
        self.t0 = time.perf_counter()
        self.shown = False

    def __call__(self, text):
        if self.enabled:
            self.stream.write(f"\r\033[Knumerics: {text}  [{time.perf_counter() - self.t0:.1f} s]")
            self.stream.flush()
            self.shown = True

    def clear(self):
        """Erase the progress line (before a result, an error or an interruption)."""
        if self.shown:
            self.stream.write("\r\033[K")
            self.stream.flush()
            self.shown = False


def _shortfall(short, digits, what):
    """The one-line complaint about values verified to fewer digits than asked for."""
    listed = ", ".join(f"{k} {n}" for k, n in short.items())
    return (f"{what} fewer than the {digits} digits asked for ({listed}); nothing written")


def _side_out(text):
    """The folder of a side request's --out-dir: not the tracked generated/, not a file (the kit
    has checked a given one already; this also covers callers of ``coefficients_main``)."""
    try:
        out = artifacts.check_side_output(text)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out-dir {out} exists and is not a folder")
    return out


def _check_only(args):
    """The checks of a request that need no integrands (they may not be derived yet)."""
    digits, _, _ = _options(args)
    if args.out_dir:
        _side_out(args.out_dir)
    if args.prove:
        _prove_bounds(digits)
    return 0


def coefficients_main(args):
    if args.check_only:
        return _check_only(args)
    if getattr(args, "order", 1) == 2:
        from . import order2_cli
        return order2_cli.run(args)
    req = _request(args)
    progress = Progress()
    try:
        return _coefficients(args, req, progress)
    finally:
        progress.clear()


def _coefficients(args, req, progress):
    from .coefficients import compute, route_digits, short_of
    code = _code_hash()
    key_inputs = {"digits": req["digits"], "drag": str(req["drag"]), "names": req["names"],
                  "only": req["only"], "shear_free": req["shear_free"], "route": req["route"],
                  "integrands_sha256": req["sha"], "code": code, "prove": bool(args.prove)}
    if args.cross_route:     # only then, so the keys of earlier runs stay valid
        key_inputs["cross_route"] = True
    if req["problem"] != problems.DEFAULT:   # the same trees over another problem's fields
        key_inputs["scenario"] = req["problem"].name
    key = artifacts.sha256_json(key_inputs)
    cache_root = (req["out"] / "cache") if req["out"] is not None else artifacts.CACHE
    cache_path = cache_root / f"coefficients-{key[:24]}.json"
    doc = artifacts.read_json(cache_path)
    cached = doc is not None
    seconds = None
    if not cached:
        t0 = time.perf_counter()
        result = compute(req["names"], req["digits"], req["drag"], req["doc"],
                         shear_free=req["shear_free"], route=req["route"], progress=progress,
                         problem=req.get("problem"))
        short = short_of(result)
        if short:
            # fewer digits than asked for are not a result: nothing is written or cached
            progress.clear()
            wp = result.working_precisions
            sys.stderr.write("numerics: error: " + _shortfall(
                short, req["digits"], f"two working precisions (up to dps {wp[0]} vs {wp[1]}) "
                "agree on") + "\n")
            return 1
        if args.cross_route:
            progress("the other route")
            agree = route_digits(result, req["doc"], req["drag"], req["route"], progress=progress,
                                 problem=req.get("problem"))
            for k, n in agree.items():
                result.values[k]["evidence"]["two_routes"] = n
        doc = _document(req, result, code)
        if args.prove:
            progress("ball arithmetic proof")
            doc["provenance"]["proof"] = _proof(result, req)
            progress.clear()
            for k, rec in doc["provenance"]["proof"]["values"].items():
                doc["values"][k]["evidence"]["proven"] = rec["proven"]
            if not doc["provenance"]["proof"]["ok"]:
                # digits that ball arithmetic does not prove are not written anywhere
                sys.stderr.write(f"numerics: error: {_unproven(doc['provenance']['proof'])}; "
                                 "nothing written\n")
                return 1
        seconds = time.perf_counter() - t0
        progress.clear()
        artifacts.atomic_write_json(cache_path, doc)
    written = None
    if req["out"] is not None:
        written = req["out"] / req.get("filename", "coefficients.json")
        if not artifacts.write_if_changed(written, artifacts.json_bytes(doc)):
            written = f"{written} (unchanged)"
    if args.json:
        sys.stdout.write(json.dumps(doc, indent=1, sort_keys=True) + "\n")
    else:
        _print_table(doc, cache_path if cached else None, seconds=seconds)
        proof = doc["provenance"].get("proof")
        if proof:
            least = min(v["proven"] for v in proof["values"].values())
            verdict = "every printed digit proven" if proof["ok"] else "PROOF FAILED"
            sys.stdout.write(f"(ball arithmetic, python-flint: {verdict}; at least {least} "
                             f"digits proven for every value)\n")
    if written is not None:
        sys.stderr.write(f"numerics: wrote {written}\n")
    return 0


def _unproven(proof):
    """What a failed proof record leaves unproven, in one line.

    >>> _unproven({"values": {"beta": {"claimed": 50, "proven": 31, "ok": False}},
    ...            "claims": [{"claim": "first crossing", "proven": False}]})
    'ball arithmetic does not prove beta (31 of 50 digits proven); not proven: first crossing'
    """
    values = [f"{k} ({rec['proven']} of {rec['claimed']} digits proven)"
              for k, rec in proof["values"].items() if not rec["ok"]]
    claims = [c["claim"] for c in proof.get("claims", []) if not c["proven"]]
    parts = (["ball arithmetic does not prove " + ", ".join(values)] if values else []) + \
            (["not proven: " + "; ".join(claims)] if claims else [])
    return "; ".join(parts) or "the proof failed"


def _proof(result, req):
    """The third rung of the verification ladder: rigorous enclosures of every reported value."""
    try:
        from . import balls
    except ImportError as exc:
        raise UsageError(f"--prove needs python-flint (pip install -e '.[balls]'): {exc}") from None
    from .series_values import is_series_problem, linear_set
    problem = req.get("problem", problems.DEFAULT)
    if is_series_problem(problem):
        from .proof import series as ball_series
        return ball_series.proof_record(result, req["doc"], req["drag"], linear_set(problem))
    return balls.proof_record(result, req["doc"], req["drag"])


def drag_table_main(args):
    """Print the README's drag-law table: every entry computed here, with its verified digits."""
    digits = _digits(args.digits)
    show = min(_digits(args.show), digits)
    drags = args.drag           # a list, each checked by _drag_value
    doc, source, _ = _load_integrands(args.integrands)
    from .coefficients import resolve_request
    for c in drags:     # every drag checked before the first is computed
        try:
            resolve_request(doc, ["alpha", "beta", "gamma", "xi_par", "xi_perp"], c)
        except ValueError as exc:
            raise UsageError(f"{source}: {exc}") from None
    progress = Progress()
    try:
        return _drag_table(doc, drags, digits, show, progress)
    finally:
        progress.clear()


def _drag_table(doc, drags, digits, show, progress):
    from mpmath import mp

    from .coefficients import compute, format_normwise, short_of
    names = ["alpha", "beta", "gamma", "xi_par", "xi_perp"]
    rows, least = [], digits
    for c in drags:
        progress(f"drag c = {c}")
        r = compute(names, digits, c, doc)
        short = short_of(r)
        if short:
            progress.clear()
            sys.stderr.write(f"numerics: error: at drag c = {c}: " + _shortfall(
                short, digits, "two working precisions agree on") + "\n")
            return 1
        cells = []
        for k in names:
            least = min(least, r.values[k]["digits"])
            # shown from the computed value itself: rounding the written digits again could
            # move a last digit (double rounding)
            with mp.workdps(r.working_precisions[1]):
                re, im = format_normwise(r.raw[k], show)
            sign = "-" if im.startswith("-") else "+"
            cells.append(f"{re} {sign} {im.lstrip('-')}i")
        rows.append(f"| {c} | " + " | ".join(cells) + " |")
    progress.clear()
    sys.stdout.write(f"| c | {' | '.join(names)} |\n|" + "---|" * (len(names) + 1) + "\n")
    sys.stdout.write("\n".join(rows) + "\n")
    sys.stdout.write(f"({show} digits shown, normwise; at least {least} verified for every entry "
                     "by two working precisions)\n")
    return 0


def _build():
    return _parser(), {"coefficients": coefficients_main, "drag-table": drag_table_main}


#: the command line (clikit): one line per error, exit 2 bad input, 1 digits not delivered (or
#: not proven) or a failed write (an --out-dir folder that cannot be made, a full disk: every
#: write is atomic, so the file named keeps its old content or stays absent), 130 Ctrl-C
APP = clikit.App("numerics", __doc__.splitlines()[0], build=_build)


def main(argv=None):
    """Entry point of ``python -m numerics``; returns the exit status."""
    return APP.main(argv)
