"""Command line of the numerics stage: ``python -m numerics {coefficients,drag-table}``.

``coefficients`` prints Fc, omega and the coefficients of eq. (amplitude shear), each with only
its verified digits.  It writes ``<out>/coefficients.json`` (docs/ARCHITECTURE.md) atomically
only when asked: ``--out DIR`` for a side request, ``--main-job`` for the tracked
``generated/coefficients.json`` (what ``make derive`` runs); a side request never writes the
tracked folder.  A rerun with equal inputs (integrands sha256, digits, drag, subset, route, code
hash) is served from the cache (``<out>/cache/``, default ``generated/cache/``) and recomputes
nothing.  Bad input: one line on stderr, exit status 2, nothing written.  Imports stay light (no
SymPy) on this path.  (``python -m derivation coefficients ...`` is the old spelling.)
"""
from __future__ import annotations

import argparse
import json
import platform
import sys
import time
from fractions import Fraction
from pathlib import Path

import artifacts
from .coefficients import MAX_DIGITS

KNOWN = ("Fc", "omega", "Lambda", "alpha", "beta", "gamma", "xi_par", "xi_perp")
INTEGRANDS = artifacts.GENERATED / "integrands.json"


class UsageError(Exception):
    """Bad command-line input (reported in one line, exit status 2)."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise UsageError(message)


def _digits(text):
    try:
        n = int(text)
    except ValueError:
        raise UsageError(f"--digits must be an integer, got {text!r}") from None
    if not 1 <= n <= MAX_DIGITS:
        raise UsageError(f"--digits must be between 1 and {MAX_DIGITS}, got {n}")
    return n


def _parser():
    p = _Parser(prog="python -m numerics", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command")
    for name, help_ in (("coefficients", "compute the coefficients with verified digits"),):
        c = sub.add_parser(name, help=help_)
        c.add_argument("--digits", default="15", help="verified significant digits (default 15)")
        c.add_argument("--only", default=None,
                       help="comma-separated subset of " + ", ".join(KNOWN[2:]))
        c.add_argument("--drag", default="1/2", help="drag anisotropy c in (I - c t t), default 1/2")
        c.add_argument("--shear-free", action="store_true", help="alpha, beta, gamma only (no ell, no xi)")
        c.add_argument("--integrands", default=None,
                       help="integrands JSON (default generated/integrands.json) or 'reference'")
        c.add_argument("--route", choices=("closed", "quad"), default="closed",
                       help="closed-form exponential quadrature (default) or mpmath.quad")
        c.add_argument("--out", default=None,
                       help="folder to write coefficients.json into (default: none; the result "
                            "is printed and cached)")
        c.add_argument("--main-job", action="store_true",
                       help="write the tracked generated/coefficients.json (what make derive runs)")
        c.add_argument("--json", action="store_true", help="print the JSON document instead of a table")
        c.add_argument("--prove", action="store_true",
                       help="prove the verified digits with ball arithmetic (python-flint)")
    d = sub.add_parser("drag-table", help="markdown table of the coefficients against the drag c")
    d.add_argument("--drags", default="0,0.3,0.5", help="comma-separated drag values c")
    d.add_argument("--digits", default="12", help="verified digits per value (default 12)")
    d.add_argument("--show", default="6", help="significant digits shown (<= verified)")
    d.add_argument("--integrands", default=None, help="integrands JSON (default generated/integrands.json)")
    return p


def _load_integrands(spec):
    from . import trees
    if spec == "reference":
        from crosscheck.appendix_integrands import DOCUMENT
        return DOCUMENT, "reference", artifacts.sha256_bytes(trees.dumps(DOCUMENT).encode())
    path = Path(spec) if spec else INTEGRANDS
    if not path.exists():
        if spec:
            raise UsageError(f"integrands file not found: {path}")
        raise UsageError(f"{path} does not exist: run `make derive` first "
                         "(or pass --integrands reference for the hand-typed appendix forms)")
    try:
        doc = trees.load(path)
    except trees.TreeError as exc:
        raise UsageError(str(exc)) from None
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
    doc, source, sha = _load_integrands(args.integrands)
    try:
        names = resolve_request(doc, wanted, drag, args.shear_free)
    except ValueError as exc:
        raise UsageError(f"{source}: {exc}") from None
    if args.main_job and args.out:
        raise UsageError("--main-job writes generated/; it takes no --out")
    if args.main_job and (wanted is not None or args.shear_free or args.route != "closed"
                          or args.integrands is not None or drag != Fraction(1, 2)):
        raise UsageError("--main-job is the full set from the derived integrands at drag 1/2 "
                         "(closed route); a variant is a side request: use --out DIR or --json")
    if args.main_job:
        out = artifacts.GENERATED
    elif args.out:
        try:
            out = artifacts.check_side_output(args.out)
        except ValueError as exc:
            raise UsageError(str(exc)) from None
        if out.exists() and not out.is_dir():
            raise UsageError(f"--out {out} exists and is not a folder")
    else:
        out = None
    return {"digits": digits, "drag": drag, "doc": doc, "source": source, "sha": sha,
            "names": names, "only": sorted(set(names)) if wanted is not None else None,
            "shear_free": bool(args.shear_free), "route": args.route, "out": out}


def _code_hash():
    from crosscheck import appendix_integrands as reference

    from . import coefficients, deflection, expoly, linear, trees
    # balls.py by path: the proof code is part of what a --prove result depends on, and
    # importing it needs python-flint, which a plain run does not
    return artifacts.source_hash(expoly, trees, coefficients, linear, deflection, reference,
                                 Path(__file__).with_name("balls.py"), Path(__file__))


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
    method = ("closed form: exact exponential-polynomial quadrature (numerics/expoly.py)"
              if req["route"] == "closed" else "mpmath.quad (Gauss-Legendre, chained cumulative "
              "integrals for variable limits)")
    return {
        "schema": 1,
        "inputs": inputs,
        "values": result.values,
        "modes": result.modes,
        "provenance": {
            "working_precisions": result.working_precisions,
            "attempts": result.attempts,
            "verification": "each value computed at both working precisions; only the "
                            "significant digits on which both agree are written",
            "fields_built": result.fields,
            "method": method,
            "versions": _versions(),
            "code_sha256": code,
        },
    }


def _print_table(doc, cached_path=None, stream=None, seconds=None):
    stream = stream or sys.stdout
    wp = doc["provenance"]["working_precisions"]
    order = [k for k in KNOWN if k in doc["values"]]
    width = max(len(k) for k in order)
    for k in order:
        v = doc["values"][k]
        n = v["digits"]
        if n == 0:
            line = f"{k:<{width}} = (no digit verified)"
        else:
            line = f"{k:<{width}} = {v['re']}"
            if "im" in v:
                im = v["im"]
                line += f"  {'-' if im.startswith('-') else '+'}{im.lstrip('-')}i"
        stream.write(f"{line}   [{n} digits verified: dps {wp[0]} vs {wp[1]}]\n")
    if cached_path:
        stream.write(f"(cached: {cached_path}; nothing recomputed)\n")
    elif seconds is not None:
        stream.write(f"({seconds:.3f} s)\n")


def coefficients_main(args):
    req = _request(args)
    from .coefficients import compute
    code = _code_hash()
    key_inputs = {"digits": req["digits"], "drag": str(req["drag"]), "names": req["names"],
                  "only": req["only"], "shear_free": req["shear_free"], "route": req["route"],
                  "integrands_sha256": req["sha"], "code": code, "prove": bool(args.prove)}
    key = artifacts.sha256_json(key_inputs)
    cache_root = (req["out"] / "cache") if req["out"] is not None else artifacts.CACHE
    cache_path = cache_root / f"coefficients-{key[:24]}.json"
    doc = artifacts.read_json(cache_path)
    cached = doc is not None
    seconds = None
    if not cached:
        t0 = time.perf_counter()
        result = compute(req["names"], req["digits"], req["drag"], req["doc"],
                         shear_free=req["shear_free"], route=req["route"])
        doc = _document(req, result, code)
        if args.prove:
            doc["provenance"]["proof"] = _proof(result, req)
            if not doc["provenance"]["proof"]["ok"]:
                # digits that ball arithmetic does not prove are not written anywhere
                sys.stderr.write("numerics: error: ball arithmetic does not prove the reported "
                                 "digits; nothing written\n")
                return 1
        seconds = time.perf_counter() - t0
        artifacts.atomic_write_json(cache_path, doc)
    written = None
    if req["out"] is not None:
        written = req["out"] / "coefficients.json"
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


def _proof(result, req):
    """The third rung of the verification ladder: rigorous enclosures of every reported value."""
    try:
        from . import balls
    except ImportError as exc:
        raise UsageError(f"--prove needs python-flint (pip install -e '.[balls]'): {exc}") from None
    return balls.proof_record(result, req["doc"], req["drag"])


def _short(text, n):
    """A verified decimal string shown to n significant digits (never more than it carries)."""
    from mpmath import mp
    with mp.workdps(len(text) + 5):
        return mp.nstr(mp.mpf(text), n, strip_zeros=False, min_fixed=-6, max_fixed=6)


def drag_table_main(args):
    """Print the README's drag-law table: every entry computed here, with its verified digits."""
    from .coefficients import compute, parse_drag
    digits = _digits(args.digits)
    show = min(_digits(args.show), digits)
    try:
        drags = [parse_drag(c.strip()) for c in args.drags.split(",") if c.strip()]
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    if not drags:
        raise UsageError("--drags needs at least one value")
    doc, _, _ = _load_integrands(args.integrands)
    names = ["alpha", "beta", "gamma", "xi_par", "xi_perp"]
    rows, least = [], digits
    for c in drags:
        r = compute(names, digits, c, doc)
        cells = []
        for k in names:
            v = r.values[k]
            least = min(least, v["digits"])
            n = min(show, v["digits"])
            if n == 0:          # e.g. a part that vanishes at this c: nothing verified to show
                cells.append("(no digit verified)")
                continue
            im = _short(v["im"], n)
            sign = "-" if im.startswith("-") else "+"
            cells.append(f"{_short(v['re'], n)} {sign} {im.lstrip('-')}i")
        rows.append(f"| {c} | " + " | ".join(cells) + " |")
    sys.stdout.write(f"| c | {' | '.join(names)} |\n|" + "---|" * (len(names) + 1) + "\n")
    sys.stdout.write("\n".join(rows) + "\n")
    sys.stdout.write(f"({show} significant digits shown; at least {least} verified for every entry)\n")
    return 0


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        args = _parser().parse_args(argv)
        if args.command is None:
            raise UsageError("a command is required: coefficients or drag-table")
        if args.command == "drag-table":
            return drag_table_main(args)
        return coefficients_main(args)
    except UsageError as exc:
        sys.stderr.write(f"numerics: error: {exc}\n")
        return 2
    except OSError as exc:          # e.g. an --out folder that cannot be created
        sys.stderr.write(f"numerics: error: {exc.strerror or exc}: {exc.filename or ''}\n")
        return 2
