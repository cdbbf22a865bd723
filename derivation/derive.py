"""``python -m derivation derive [--shear-free] [--out DIR]``: the symbolic derivation end to end.

model -> expansion -> solutions -> secularity -> amplitude, then writes (atomically)

* ``integrands.json``          coefficient trees (docs/ARCHITECTURE.md), c kept symbolic;
* ``amplitude_equation.json``  eq. (amplitude shear) as srepr strings;
* ``derivation.tex``           readable account of every derived object;

or, with ``--shear-free`` (g = 0: the expansion is built without any shear term, so no GW/GG
work is done), ``integrands_shear_free.json``, ``amplitude_equation_shear_free.json``,
``derivation_shear_free.tex``, so the full outputs are not overwritten.

Caching: the key is the sha256 of the derivation's source files and the options; it is stored
in each JSON output as ``inputs_sha256`` (and in the first line of the .tex), and the outputs
are kept in the local cache ``<out>/cache/derivation/<key>/``.  If that cache holds them,
nothing is recomputed (this path imports no SymPy) and outputs are rewritten only if their bytes
differ.  Progress lines with timings go to stderr; the outputs carry no run times or dates, so a
rerun reproduces them byte for byte.
"""
from __future__ import annotations

import argparse
import platform
import sys
import time
from pathlib import Path

import artifacts

HERE = Path(__file__).resolve().parent
#: sources whose text determines the derivation's outputs (the code part of the cache key)
SOURCES = ("symbols.py", "model.py", "expansion.py", "solutions.py", "secularity.py",
           "amplitude.py", "integrands.py", "latex.py", "derive.py")
SCHEMA = 1


class UsageError(Exception):
    """Bad command-line input (one line on stderr, exit status 2)."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise UsageError(message)


def _parser():
    p = _Parser(prog="python -m derivation derive",
                description="symbolic derivation: writes integrands.json, amplitude_equation.json, derivation.tex")
    p.add_argument("--shear-free", action="store_true",
                   help="g = 0: no shear terms anywhere (separate output files)")
    p.add_argument("--out", default=None, help="output folder (default generated/)")
    p.add_argument("--force", action="store_true", help="recompute even if cached outputs are current")
    return p


def output_paths(out_dir, shear: bool) -> dict:
    """{"integrands", "amplitude", "tex"}: the files a run writes."""
    out_dir = Path(out_dir)
    sfx = "" if shear else "_shear_free"
    return {"integrands": out_dir / f"integrands{sfx}.json",
            "amplitude": out_dir / f"amplitude_equation{sfx}.json",
            "tex": out_dir / f"derivation{sfx}.tex"}


def inputs_key(shear: bool) -> str:
    """sha256 of the derivation sources and the options (the cache key).

    >>> len(inputs_key(True)), inputs_key(True) != inputs_key(False)
    (64, True)
    """
    src = artifacts.source_hash(*[HERE / name for name in SOURCES])
    return artifacts.sha256_json({"schema": SCHEMA, "sources": src, "options": {"shear": bool(shear)}})


def _tex_header(key):
    return f"% inputs_sha256: {key}\n"


def cached(out_dir, key: str, shear: bool) -> bool:
    """True if the local cache of ``out_dir`` holds every output of the derivation ``key``."""
    store = cache_folder(out_dir, key)
    return all((store / p.name).exists() for p in output_paths(out_dir, shear).values())


class _Progress:
    def __init__(self, stream):
        self.stream = stream
        self.t0 = time.perf_counter()
        self.times = {}

    def stage(self, name):
        prog = self

        class _Stage:
            def __enter__(self):
                self.t = time.perf_counter()
                print(f"derive: {name} ...", file=prog.stream, flush=True)
                return self

            def __exit__(self, *exc):
                dt = time.perf_counter() - self.t
                if exc[0] is None:
                    prog.times[name] = round(dt, 3)
                    print(f"derive: {name} done in {dt:.2f} s", file=prog.stream, flush=True)
                return False

        return _Stage()


def cache_folder(out_dir, key) -> Path:
    """Where a derivation with inputs ``key`` keeps its outputs (the local, git-ignored cache)."""
    return Path(out_dir) / "cache" / "derivation" / key[:24]


def run(shear: bool = True, out_dir=None, force: bool = False, stream=None) -> dict:
    """Run (or restore from the local cache) the derivation; {"cached", "paths", "key", "times"}.

    The cache is the local ``<out>/cache/derivation/<key>/`` folder, not the outputs themselves:
    a fresh clone (committed outputs, no cache) really derives, and then finds that it
    reproduced the committed files.  Outputs are rewritten only where their bytes change.
    """
    stream = sys.stderr if stream is None else stream
    out_dir = Path(out_dir) if out_dir is not None else artifacts.GENERATED
    paths = output_paths(out_dir, shear)
    key = inputs_key(shear)
    store = cache_folder(out_dir, key)
    stored = {name: store / p.name for name, p in paths.items()}
    if not force and cached(out_dir, key, shear):
        changed = [str(paths[n]) for n in paths
                   if artifacts.write_if_changed(paths[n], stored[n].read_bytes())]
        note = f"restored {', '.join(changed)}" if changed else "outputs unchanged"
        print(f"derive: cached (inputs sha256 {key[:12]}); nothing recomputed; {note}",
              file=stream, flush=True)
        return {"cached": True, "paths": paths, "key": key, "times": {}}
    prog = _Progress(stream)
    record = _derive(shear, prog)
    with prog.stage("write outputs"):
        docs = _documents(record, shear, key)
        data = {"integrands": artifacts.json_bytes(docs["integrands"]),
                "amplitude": artifacts.json_bytes(docs["amplitude"]),
                "tex": (_tex_header(key) + docs["tex"]).encode("utf-8")}
        for name, blob in data.items():
            artifacts.write_if_changed(stored[name], blob)
        changed = [str(paths[n]) for n, blob in data.items() if artifacts.write_if_changed(paths[n], blob)]
    total = time.perf_counter() - prog.t0
    what = f"wrote {', '.join(changed)}" if changed else f"reproduced {', '.join(str(p) for p in paths.values())} byte for byte"
    print(f"derive: {what} ({total:.2f} s total)", file=stream, flush=True)
    return {"cached": False, "paths": paths, "key": key, "times": prog.times}


def _derive(shear, prog) -> dict:
    with prog.stage("model and expansion (orders eps^1/2, eps, eps^3/2)"):
        from . import expansion
        expansion.orders(shear)
    with prog.stage("O(eps^1/2) and O(eps) solutions"):
        from . import solutions
        leading = solutions.leading(shear)
        first_forcing = solutions.first_order_forcing(shear)
        first = solutions.first_order(shear)
    with prog.stage("O(eps^3/2) fundamental forcing"):
        fundamental = solutions.fundamental_forcing(shear)
    with prog.stage("secularity condition (adjoint by integration by parts)"):
        from . import secularity
        op = secularity.horizontal_operator("expansion", shear)
        ap = secularity.adjoint_problem(op)
        corr = secularity.phi_correspondence(ap)
        if corr.ode_residual != 0 or any(v != 0 for v in corr.bc_residuals.values()) \
                or corr.converse_constant != 0:
            raise AssertionError("psi = conj(phi)' does not solve the derived adjoint problem")
        sc = secularity.secularity_condition(secularity.solvability(ap))
    with prog.stage("amplitude equation (coefficients identified, structure checked)"):
        from . import amplitude
        res = amplitude.amplitude_equation(fundamental, shear=shear, sc=sc)
    return {"shear": shear, "leading": leading, "first_order_forcing": first_forcing, "first_order": first,
            "fundamental": fundamental, "operator": op, "adjoint": ap, "correspondence": corr,
            "secularity": sc, "amplitude": res}


def _provenance():
    # no run times or dates: a rerun must reproduce the committed bytes (timings go to stderr)
    import sympy
    return {"generator": "python -m derivation derive",
            "versions": {"python": platform.python_version(), "sympy": sympy.__version__}}


def _documents(record, shear, key) -> dict:
    from . import amplitude, integrands, latex
    res = record["amplitude"]
    prov = _provenance()
    integ = integrands.integrands_document(res.numbers, shear=shear, drag="c", inputs_sha256=key,
                                           provenance=prov)
    amp = amplitude.amplitude_document(res, inputs_sha256=key, provenance=prov)
    return {"integrands": integ, "amplitude": amp, "tex": latex.document(record)}


def main(argv=None) -> int:
    """Entry point of ``python -m derivation derive``; returns the exit status."""
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv and argv[0] == "derive":
        argv = argv[1:]
    try:
        args = _parser().parse_args(argv)
        out = Path(args.out) if args.out is not None else None
        if out is not None and out.exists() and not out.is_dir():
            raise UsageError(f"--out {out} exists and is not a folder")
        if out is not None:
            try:   # fail before seconds of algebra, not after
                out.mkdir(parents=True, exist_ok=True)
            except OSError as exc:
                raise UsageError(f"--out {out}: {exc.strerror or exc}") from None
    except UsageError as exc:
        print(f"derive: error: {exc}", file=sys.stderr)
        return 2
    try:
        run(shear=not args.shear_free, out_dir=out, force=args.force)
    except OSError as exc:          # an output folder that cannot be created or written
        print(f"derive: error: {exc.strerror or exc}: {exc.filename or ''}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
