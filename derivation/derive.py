"""``python -m derivation derive [--scenario NAME] [--out-dir DIR]``: the symbolic derivation end to end.

model -> expansion -> solutions -> secularity -> amplitude, then writes (atomically)

* ``integrands.json``          coefficient trees (docs/ARCHITECTURE.md), c kept symbolic;
* ``amplitude_equation.json``  eq. (amplitude shear) as srepr strings;
* ``derivation.tex``           readable account of every derived object;

for the paper's problem.  ``--scenario NAME`` chooses another registered problem
(:mod:`problem.problems`: its flows, actuation, drag law and order); the same stages run for every
problem, and its files carry its slug (``Problem.file_name``), e.g.
``integrands_oscillatory_shear.json``, ``amplitude_equation_oscillatory_shear.json``,
``derivation_oscillatory_shear.tex``.  ``--shear-free`` is ``--scenario shear-free`` (g = 0: the
expansion is built without any shear term, so no GW/GG work is done).

Caching: the key is the sha256 of the derivation's source files and of what the problem brings
to the derivation (:func:`derivation_inputs`); it is stored
in each JSON output as ``inputs_sha256`` (and in the first line of the .tex), and the outputs
are kept in the local cache ``<out>/cache/derivation/<key>/``.  If that cache holds them,
nothing is recomputed (this path imports no SymPy) and outputs are rewritten only if their bytes
differ.  One line per stage with its timing goes to stderr (on a terminal, the stage being worked
on is shown first and overwritten when it is done); the outputs carry no run times or dates, so a
rerun reproduces them byte for byte.  The command line is the project's kit (:mod:`clikit`).
Bad input (``--out-dir generated`` included: the default is the main job's folder, ``--out-dir``
a side folder, made if its parent exists): one line ``derivation: error: ...``, exit status 2,
nothing written; a failed write (a full disk) is one line too, exit status 1, no file
half-written; Ctrl-C one line, exit status 130.  (``--out DIR`` is now ``--out-dir DIR``; the old
spellings ``python -m derivation coefficients|all|drag-table``, which re-executed the numerics
stage, are gone: ``python -m numerics coefficients|drag-table``.)
"""
from __future__ import annotations

import argparse
import dataclasses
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

HERE = Path(__file__).resolve().parent
#: sources whose text determines the derivation's outputs (the code part of the cache key)
SOURCES = ("symbols.py", "rewrite.py", "model.py", "expansion.py", "solutions.py", "secularity.py",
           "amplitude.py", "integrands.py", "latex.py", "latex_display.py", "derive.py", "scenarios.py",
           "scenario_documents.py", "next_order.py", "latex_next.py")
SCHEMA = 1
#: the problem's data (problem/: the linear problems, read by derivation/rewrite.py, and the
#: registry of problems)
PROBLEM_DATA = tuple(sorted((HERE.parent / "problem").glob("*.py")))


DESCRIPTION = ("symbolic derivation: writes integrands.json, amplitude_equation.json, "
               "derivation.tex")


def _options(p):
    p.add_argument("--shear-free", action="store_true",
                   help="the same as --scenario shear-free (g = 0: no shear terms anywhere)")
    clikit.add_scenario(p, problems.DEFAULT.name)
    p.add_argument("--order", type=_order, default=1, metavar="N",
                   help="the order of the expansion: 1 (the paper's O(eps^3/2) condition, the "
                        "default) or 2 (the O(eps^5/2) condition: the corrected amplitude "
                        "equation, files *_order2.*)")
    clikit.add_out_dir(p, default_text="generated/, the main job's")
    p.add_argument("--force", action="store_true", help="recompute even if cached outputs are current")
    return p


def _order(text):
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--order takes a whole number, not {text!r}") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"--order takes a whole number >= 1, not {n}")
    return n


def _parser():
    """The options of ``derive`` alone (``python -m derivation derive``)."""
    return _options(_Parser(prog="python -m derivation derive", description=DESCRIPTION,
                            epilog=clikit.problems_epilog()))


def _build():
    epilog = clikit.problems_epilog()
    p = _Parser(prog="python -m derivation", description=DESCRIPTION, epilog=epilog)
    sub = p.add_subparsers(dest="command", parser_class=_Parser, metavar="COMMAND")
    _options(sub.add_parser("derive", help=DESCRIPTION, description=DESCRIPTION, epilog=epilog))
    return p, {"derive": _derive_command}


def output_paths(out_dir, problem) -> dict:
    """{"integrands", "amplitude", "tex"}: the files a run of ``problem`` writes.

    >>> output_paths("out", problems.get("shear-free"))["amplitude"].name
    'amplitude_equation_shear_free.json'
    """
    out_dir = Path(out_dir)
    return {"integrands": out_dir / problem.file_name("integrands", "json"),
            "amplitude": out_dir / problem.file_name("amplitude_equation", "json"),
            "tex": out_dir / problem.file_name("derivation", "tex")}


def _plain(ingredient) -> dict:
    return {k: str(v) if isinstance(v, Fraction) else v
            for k, v in dataclasses.asdict(ingredient).items()}


def derivation_inputs(problem) -> dict:
    """What the derivation's outputs depend on of ``problem``: its flows, actuation, drag law and
    order (not its name, slug, kernels or description), as JSON.

    >>> derivation_inputs(problems.get("shear-free"))["flows"], derivation_inputs(problems.DEFAULT)["order"]
    ([], 1)
    """
    return {"flows": [_plain(f) for f in problem.flows], "actuation": _plain(problem.actuation),
            "drag": _plain(problem.drag), "order": problem.order}


def inputs_key(problem) -> str:
    """sha256 of the derivation sources and of :func:`derivation_inputs` (the cache key).

    >>> key = inputs_key(problems.DEFAULT)
    >>> len(key), key != inputs_key(problems.get("shear-free"))
    (64, True)
    """
    # the problem's data (boundary conditions) is read by rewrite.py: part of the key
    src = artifacts.source_hash(*[HERE / name for name in SOURCES], *PROBLEM_DATA)
    options = {"problem": derivation_inputs(problem)}
    return artifacts.sha256_json({"schema": SCHEMA, "sources": src, "options": options})


def _tex_header(key):
    return f"% inputs_sha256: {key}\n"


def cached(out_dir, key: str, problem) -> bool:
    """True if the local cache of ``out_dir`` holds every output of the derivation ``key``."""
    store = cache_folder(out_dir, key)
    return all((store / p.name).exists() for p in output_paths(out_dir, problem).values())


def _is_terminal(stream):
    """Whether progress may be drawn on ``stream``: it is the terminal on file descriptor 2."""
    return os.isatty(2) and getattr(stream, "isatty", lambda: False)()


class _Progress:
    """Per-stage timing lines on ``stream``; on a terminal the stage under way is shown first
    (overwritten with a carriage return when it ends), never in a captured stream."""

    def __init__(self, stream):
        self.stream = stream
        self.live = _is_terminal(stream)
        self.t0 = time.perf_counter()
        self.times = {}

    def stage(self, name):
        prog = self

        class _Stage:
            def __enter__(self):
                self.t = time.perf_counter()
                if prog.live:
                    elapsed = self.t - prog.t0
                    prog.stream.write(f"\r\033[Kderivation: {name} ... [{elapsed:.1f} s]")
                    prog.stream.flush()
                return self

            def __exit__(self, *exc):
                dt = time.perf_counter() - self.t
                if prog.live:       # erase the live line (also when interrupted)
                    prog.stream.write("\r\033[K")
                    prog.stream.flush()
                if exc[0] is None:
                    prog.times[name] = round(dt, 3)
                    print(f"derivation: {name} done in {dt:.2f} s", file=prog.stream, flush=True)
                return False

        return _Stage()


def cache_folder(out_dir, key) -> Path:
    """Where a derivation with inputs ``key`` keeps its outputs (the local, git-ignored cache)."""
    return Path(out_dir) / "cache" / "derivation" / key[:24]


def run(problem=problems.DEFAULT, out_dir=None, force: bool = False, stream=None) -> dict:
    """Run (or restore from the local cache) the derivation of ``problem`` (a
    :class:`problem.problems.Problem` or its registered name); {"cached", "paths", "key", "times"}.

    The cache is the local ``<out>/cache/derivation/<key>/`` folder, not the outputs themselves:
    a fresh clone (committed outputs, no cache) really derives, and then finds that it
    reproduced the committed files.  Outputs are rewritten only where their bytes change.
    """
    stream = sys.stderr if stream is None else stream
    problem = problems.get(problem)
    out_dir = Path(out_dir) if out_dir is not None else artifacts.GENERATED
    paths = output_paths(out_dir, problem)
    key = inputs_key(problem)
    store = cache_folder(out_dir, key)
    stored = {name: store / p.name for name, p in paths.items()}
    if not force and cached(out_dir, key, problem):
        changed = [str(paths[n]) for n in paths
                   if artifacts.write_if_changed(paths[n], stored[n].read_bytes())]
        note = f"restored {', '.join(changed)}" if changed else "outputs unchanged"
        print(f"derivation: cached (inputs sha256 {key[:12]}); nothing recomputed; {note}",
              file=stream, flush=True)
        return {"cached": True, "paths": paths, "key": key, "times": {}}
    prog = _Progress(stream)
    record = _derive(problem, prog)
    with prog.stage("write outputs"):
        docs = _documents(record, problem, key)
        data = {"integrands": artifacts.json_bytes(docs["integrands"]),
                "amplitude": artifacts.json_bytes(docs["amplitude"]),
                "tex": (_tex_header(key) + docs["tex"]).encode("utf-8")}
        for name, blob in data.items():
            artifacts.write_if_changed(stored[name], blob)
        changed = [str(paths[n]) for n, blob in data.items() if artifacts.write_if_changed(paths[n], blob)]
    total = time.perf_counter() - prog.t0
    what = f"wrote {', '.join(changed)}" if changed else f"reproduced {', '.join(str(p) for p in paths.values())} byte for byte"
    print(f"derivation: {what} ({total:.2f} s total)", file=stream, flush=True)
    return {"cached": False, "paths": paths, "key": key, "times": prog.times}


def _derive(problem, prog) -> dict:
    with prog.stage("model and expansion (orders eps^1/2, eps, eps^3/2)"):
        from . import expansion
        expansion.orders(problem)
    with prog.stage("O(eps^1/2) and O(eps) solutions"):
        from . import solutions
        leading = solutions.leading(problem)
        first_forcing = solutions.first_order_forcing(problem)
        first = solutions.first_order(problem)
    with prog.stage("O(eps^3/2) fundamental forcing"):
        fundamental = solutions.fundamental_forcing(problem)
    with prog.stage("secularity condition (adjoint by integration by parts)"):
        from . import secularity
        op = secularity.horizontal_operator("expansion", problem)
        ap = secularity.adjoint_problem(op)
        corr = secularity.phi_correspondence(ap)
        if corr.ode_residual != 0 or any(v != 0 for v in corr.bc_residuals.values()) \
                or corr.converse_constant != 0:
            raise AssertionError("psi = conj(phi)' does not solve the derived adjoint problem")
        sc = secularity.secularity_condition(secularity.solvability(ap))
    with prog.stage("amplitude equation (coefficients identified, structure checked)"):
        from . import amplitude
        res = amplitude.amplitude_equation(fundamental, problem, sc=sc)
    if problem.order >= 2:
        from . import next_order
        with prog.stage("O(eps^3/2) solution, every harmonic (one boundary-value problem per "
                        "component and monomial), checked"):
            next_order.third_order(problem)
        with prog.stage("O(eps^2) solution (vertical, by quadrature), checked"):
            next_order.fourth_order(problem)
        with prog.stage("O(eps^5/2) fundamental forcing and its secularity condition"):
            next_order.fifth_order_condition(problem)
        with prog.stage("the corrected amplitude equation (its form, the relations it needs)"):
            nxt = next_order.next_order(problem)
    else:
        nxt = None
    # "shear" (the steady shear acts) is what the LaTeX document asks of the problem
    return {"problem": problem, "next": nxt, "shear": problem.steady_shear, "leading": leading,
            "first_order_forcing": first_forcing, "first_order": first, "fundamental": fundamental, "operator": op, "adjoint": ap, "correspondence": corr,
            "secularity": sc, "amplitude": res}


def _provenance():
    # no run times or dates: a rerun must reproduce the committed bytes (timings go to stderr)
    import sympy
    return {"generator": "python -m derivation derive",
            "versions": {"python": platform.python_version(), "sympy": sympy.__version__}}


def _documents(record, problem, key) -> dict:
    from . import amplitude, integrands, latex
    res = record["amplitude"]
    prov = _provenance()
    integ = integrands.integrands_document(res.numbers, problem=problem, drag="c", inputs_sha256=key,
                                           provenance=prov)
    if record.get("next") is not None:
        from . import latex_next, next_order
        nxt = record["next"]
        return {"integrands": next_order.integrands_document(res.numbers, nxt, problem,
                                                             inputs_sha256=key, provenance=prov),
                "amplitude": next_order.amplitude_document(nxt, problem, inputs_sha256=key,
                                                           provenance=prov),
                "tex": latex_next.document(record)}
    amp = amplitude.amplitude_document(res, inputs_sha256=key, provenance=prov)
    if any(f != problems.STEADY_SHEAR for f in problem.flows):
        # a flow other than the paper's: its forcing, kappa and the frame of the drive
        from . import scenario_documents
        return scenario_documents.documents(record, problem, integ, amp)
    return {"integrands": integ, "amplitude": amp, "tex": latex.document(record)}


def _derive_command(args):
    scenario = args.scenario    # checked before --out-dir is made: bad input writes nothing
    if args.shear_free:         # the old spelling of --scenario shear-free
        if scenario not in (problems.DEFAULT.name, "shear-free"):
            raise UsageError("--shear-free is --scenario shear-free; it takes no other --scenario")
        scenario = "shear-free"
    problem = problems.get(scenario).with_order(args.order)
    out = args.out_dir
    target = out if out is not None else artifacts.GENERATED
    if not cached(target, inputs_key(problem), problem):
        from . import scenarios      # SymPy: only when there is something to derive
        try:                         # refused before anything is written
            scenarios.check(problem)
        except scenarios.NotDerivable as exc:
            raise UsageError(str(exc)) from None          # checked by the kit: outside generated/, its parent a folder
    if out is not None:
        try:   # fail before seconds of algebra, not after
            out.mkdir(exist_ok=True)
        except OSError as exc:
            raise UsageError(f"--out-dir {out}: {exc.strerror or exc}") from None
    # an output folder that cannot be written, a full disk: every write is atomic, so each
    # output keeps its old content (or stays absent); the kit says so in one line, exit 1
    run(problem, out_dir=out, force=args.force)
    return 0


#: the command line (clikit): one line per error, exit 2 bad input, 1 a failed write, 130 Ctrl-C
APP = clikit.App("derivation", DESCRIPTION, build=_build)


def main(argv=None) -> int:
    """Entry point of ``python -m derivation derive`` (the word ``derive`` may be left out);
    returns the exit status."""
    argv = sys.argv[1:] if argv is None else list(argv)
    if not argv or argv[0].startswith("-"):
        argv = ["derive", *argv]
    return APP.main(argv)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
