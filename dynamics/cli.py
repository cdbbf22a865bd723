"""Command line: ``python -m dynamics {thresholds,states,run,figures}``.

* ``thresholds [--G 1] [--json]``: dF_par, dF_perp, dF_W (eqs. thresholds, threshold W) with the
  digits the coefficients support (interval propagation of their verified digits); ``--order 2``
  (thresholds and states): the corrected amplitude equation to O(eps^5/2) (``dynamics.order2``:
  the thresholds' G^4 terms, its relative equilibria and their tip orbits; "order": 2 recorded);
* ``states --dF X [--G 1] [--json]``: every quasi-steady state there (amplitude vector, nu,
  growth rates, stability, tip ellipse); ``states --scenario oscillatory-shear --dF X [--Go 1]
  [--detuning 0] [--run T] [--json]``: the states locked to an oscillatory shear, in the frame of
  the forcing (``dynamics.catalogue.states_at``: one document layout for every problem; this
  replaces the former ``forced-states`` command, which is gone);
* ``run --dF X [--G 1] [--A0 ...] [--planar] [--json]``: an initial-value run with the compiled
  kernel; the verdict is the class of the Newton-refined, stable end state (or "undetermined");
* ``figures [--out-dir figures]``: the paper's Figs. 2-7 and every other problem's figures
  (``dynamics.model.FIGURES``: the oscillatory shear's fig_forced_*) from computed data (PNG and
  PDF), each file rewritten only when what it shows changed (``artifacts.figures``); says
  "wrote" or "unchanged" per file. ``--out-dir`` is a folder outside generated/ (``figures --out DIR`` is
  gone: ``--out`` names a file in every command).

Global options (before or after the command): ``--coefficients FILE`` or ``--drag C``.
``--out FILE`` (thresholds, states, run) also writes the JSON document there.  The command line
is the project's kit (:mod:`clikit`): bad input one line on stderr (``dynamics: error: ...``),
exit status 2, nothing written; a valid request whose computation fails (Newton without
convergence, a failed integration) one line, exit status 1; Ctrl-C one line, exit status 130.
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np
from mpmath import mp

import clikit
from clikit import Parser as _Parser, Report, UsageError

from . import coefficients as coef_mod
from .records import (CONVENTIONS, DOUBLE_DIGITS, KIND_TEXT, MARGINAL_TEXT,  # noqa: F401
                      STATES_BASIS, _abs_fmt, _cfmt, _ellipse_doc, _fmt, _marginal, _pinned,
                      _quanta, _state_doc, _state_lines)

PROG = "dynamics"
#: the problems ``states`` catalogues (dynamics.catalogue)
STATE_SCENARIOS = ("steady-shear", "oscillatory-shear", "distributed-load")
#: the lab-frame problems whose amplitude equation has the paper's form (eq. amplitude shear):
#: thresholds and states by the same closed forms, each from its own coefficients file
LAB_SCENARIOS = ("steady-shear", "distributed-load")
#: double-precision range of the rate scale r0 = |gamma dF| + (|xi_par| + |xi_perp|) G^2: the
#: amplitude is ~ r0^(1/2) and the cubic terms ~ r0^(3/2), which must stay far from over- and
#: underflow (1e+-308) for the states, their growth rates and the runs
R0_RANGE = (1e-100, 1e100)
#: smallest shear splitting G^2 |xi_par - xi_perp| of the growth rates, relative to r0, that
#: double precision resolves (well above the eigenvalues' sign tolerance 1e-9 ||L||, ||L|| a few r0)
SHEAR_FLOOR = 1e-7


# ---------------------------------------------------------------------------------------------
# inputs
# ---------------------------------------------------------------------------------------------
def _real(name, lo=None):
    """Parser of a finite real option; keeps the text typed (echoed in the JSON)."""
    def parse(text):
        try:
            x = float(text)
        except ValueError:
            raise UsageError(f"--{name} must be a number, got {text!r}") from None
        if not math.isfinite(x):
            raise UsageError(f"--{name} must be finite, got {text!r}")
        if lo is not None and x < lo:
            raise UsageError(f"--{name} must be >= {lo:g}, got {text!r}")
        return Given(text, x)
    return parse


class Given(float):
    """A number from the command line that remembers the text it was given as."""

    def __new__(cls, text, value):
        obj = super().__new__(cls, value)
        obj.text = text
        return obj

    def echo(self):
        return {"given": self.text, "value": float(self)}


def _global_options(p, suppress):
    """--coefficients and --drag: on the main parser (real defaults) and on every command
    (default suppressed, so that an option given before the command is not reset after it)."""
    d = argparse.SUPPRESS if suppress else None
    p.add_argument("--coefficients", default=d, metavar="FILE",
                   help="coefficients JSON to use (default generated/coefficients.json)")
    p.add_argument("--drag", default=d, metavar="C",
                   help="drag anisotropy c of (I - c t t): use the coefficient set computed at c "
                        "(computed by the numerics stage and cached when absent; default: the "
                        "main job's, c = 1/2)")


def _parser():
    epilog = clikit.problems_epilog()
    p = _Parser(prog=f"python -m {PROG}",
                description="The dynamics of eq. (amplitude shear) from the computed coefficients: "
                            "thresholds, quasi-steady states, initial-value runs, figures.",
                epilog=epilog)
    _global_options(p, False)
    sub = p.add_subparsers(dest="command", parser_class=_Parser, metavar="COMMAND")

    def command(name, help_):
        s = sub.add_parser(name, help=help_, description=help_, epilog=epilog)
        _global_options(s, True)
        return s

    def common(s, dF=True):
        if dF:
            s.add_argument("--dF", required=True, type=_real("dF"),
                           help="distance of the follower force from its threshold, F - Fc")
        s.add_argument("--G", default="1", type=_real("G", 0.0),
                       help="shear rate G >= 0 (default 1)")
        clikit.add_out_file(s)

    t = command("thresholds", "Hopf and secondary thresholds with verified digits")
    common(t, dF=False)
    clikit.add_scenario(t, "steady-shear", LAB_SCENARIOS)
    _order_option(t)
    s = command("states", "quasi-steady states and their stability at (dF, G), or at (dF, Go, "
                          "detuning) for --scenario oscillatory-shear")
    common(s)
    s.set_defaults(G=None)          # steady shear: 1 when not given; refused for other problems
    clikit.add_scenario(s, "steady-shear", STATE_SCENARIOS)
    _order_option(s)
    s.add_argument("--Go", default=None, type=_real("Go", 0.0),
                   help="oscillatory-shear: amplitude G_o >= 0 of the oscillatory shear (default 1)")
    s.add_argument("--detuning", default=None, type=_real("detuning"),
                   help="oscillatory-shear: Omega - omega, the forcing frequency minus the natural "
                        "one (default 0)")
    s.add_argument("--run", default=None, type=_real("run", 0.0), metavar="T",
                   help="oscillatory-shear: also integrate from small generic data to time T and "
                        "classify the attractor (relative equilibrium / drifting / other)")
    r = command("run", "initial-value run with the compiled kernel, its attractor classified")
    common(r)
    r.add_argument("--A0", default=None, metavar="RE_AX,IM_AX,RE_AY,IM_AY",
                   help="initial amplitude (default: small generic data, 5%% of the amplitude "
                        "scale)")
    r.add_argument("--planar", action="store_true",
                   help="default initial data with A_y = 0 (the run stays in that plane)")
    clikit.add_out_dir(command("figures", "write the paper's figures (PNG and PDF)"),
                       default_text="figures/")
    return p


def _order_option(s):
    s.add_argument("--order", type=int, choices=(1, 2), default=1,
                   help="order of the amplitude equation: 1 the paper's (default), 2 the "
                        "corrected equation to O(eps^5/2) (steady shear only; reads "
                        "generated/coefficients_order2.json or --coefficients FILE)")


def _order2(args):
    """The order-2 coefficients asked for and their description (steady shear only)."""
    from . import order2
    if args.scenario != "steady-shear":
        raise UsageError(f"--order 2 is derived for steady-shear only, not {args.scenario}")
    if args.drag is not None:
        raise UsageError("--order 2 reads its own coefficients file; --drag is order 1's")
    try:
        o = order2.load(args.coefficients)
    except (OSError, ValueError, KeyError) as exc:
        raise UsageError(str(exc).replace("\n", " ")) from None
    ev = coef_mod.evidence(o.c, order2.NAMES)
    info = {"file": _shown_path(o.c.source), "drag": o.c.drag, "digits": ev["digits"],
            "digits_evidence": {k: ev[k] for k in ("two_precisions", "proven",
                                                   "working_precisions")}}
    return o, info, ev


def _thresholds_order2(args):
    from . import order2
    o, info, ev = _order2(args)
    body = order2.thresholds_document(o, float(args.G))
    from problem.problems import get as _get_problem

    from .catalogue import actuation_info
    doc = {"command": "thresholds", "scenario": args.scenario, "order": 2,
           "inputs": {"G": args.G.echo()},
           "actuation": actuation_info(_get_problem(args.scenario)), "coefficients": info,
           "meaning": {k: order2.MEANING[k] for k in ("order", "over_G2", "over_G4", "value")},
           "digits_basis": "interval arithmetic (mpmath iv) from " + ev["text"], **body}
    lines = [f"G = {args.G.text}   (order 2; {_coef_line(info)})"]
    for k, x in body["thresholds"].items():
        lines.append(f"{k:<8} = {x['value']}   [{x['digits']} digits]   = {x['over_G2']} G^2 "
                     f"+ ({x['over_G4']}) G^4")
    return _emit(args, doc, lines)


def _states_order2(args):
    from . import order2
    o, info, _ = _order2(args)
    _check_scale(o.c, args.dF, args.G)
    body = order2.states_document(o, float(args.dF), float(args.G))
    from problem.problems import get as _get_problem

    from .catalogue import actuation_info
    doc = {"command": "states", "scenario": args.scenario, "order": 2,
           "inputs": {"dF": args.dF.echo(), "G": args.G.echo()},
           "actuation": actuation_info(_get_problem(args.scenario)), "coefficients": info,
           "conventions": CONVENTIONS,
           "digits_basis": "double-precision Newton solution of the corrected equation's steady "
                           "residual (the order-2 kernel); digits: " + order2.DIGITS_BASIS,
           "meaning": {k: order2.MEANING[k] for k in ("order", "tip", "ellipse", "switches")},
           **body}
    lines = [f"dF = {args.dF.text}, G = {args.G.text}   (order 2; {_coef_line(info)})"]
    for s in body["states"]:
        lines.append(f"\n{s['name']}: {s['kind']} [{s['digits']} digits]")
        lines.append(f"  A = {s['A']}, nu = {s['nu']}")
        if s.get("ellipse"):
            lines.append(f"  tip ellipse semi-axes {s['ellipse']['semi_axes']}")
        if s.get("tip"):
            lines.append(f"  tip orbit: radius_mean {s['tip']['radius_mean']}, max |x_tip| "
                         f"{s['tip']['max_abs_x']}, offset {s['tip']['offset']}")
    for name in body["unresolved"]:
        lines.append(f"\n{name}: not continued to order 2 (Newton failed)")
    return _emit(args, doc, lines)


def _coefficients(args):
    """The coefficient set asked for and a description of it (file, drag, digits, evidence)."""
    if args.coefficients is not None and args.drag is not None:
        raise UsageError("give --coefficients FILE or --drag C, not both")
    scenario = getattr(args, "scenario", "steady-shear")
    if scenario != "steady-shear" and args.drag is not None:
        raise UsageError(f"--drag computes the paper's problem's coefficients; --scenario {scenario} "
                         "reads its own file (pass --coefficients FILE for another one)")
    try:
        if args.drag is None and args.coefficients is None and scenario != "steady-shear":
            from . import model
            c = coef_mod.load(model.coefficients_path(scenario))
        elif args.drag is not None:
            c = coef_mod.for_drag(args.drag, log=lambda line: print(f"{PROG}: {line}",
                                                                    file=sys.stderr),
                                  shown=_shown_path)
        else:
            c = coef_mod.load(args.coefficients)
    except (coef_mod.CoefficientsMissing, ValueError, OSError) as exc:
        raise UsageError(str(exc).replace("\n", " ")) from None
    ev = coef_mod.evidence(c, [n for n in coef_mod.COMPLEX_NAMES if n in c.values])
    info = {"file": _shown_path(c.source), "drag": c.drag, "digits": ev["digits"],
            "digits_evidence": {k: ev[k] for k in ("two_precisions", "proven",
                                                   "working_precisions")}}
    return c, info, ev


def _shown_path(path):
    """A path relative to the project when it lies inside it (no machine paths in output)."""
    try:
        return str(Path(path).resolve().relative_to(coef_mod.ROOT))
    except ValueError:
        return str(path)


def _coef_line(info):
    return (f"coefficients: {info['file']} (drag {info['drag'] or 'not recorded'}, "
            f"{info['digits']} digits)")


def _check_out(out):
    """--out FILE: outside generated/, in an existing writable folder (clikit; the kit checks it
    before any command runs, this is kept for callers that check a path of their own)."""
    return clikit.check_out_file(out)


def _emit(args, doc, lines):
    """The command's Report: the document (--json, --out FILE: the kit writes it first, so a
    failed write leaves nothing printed, and says where) and the human lines."""
    return Report(doc, "\n".join(lines))


# ---------------------------------------------------------------------------------------------
# thresholds
# ---------------------------------------------------------------------------------------------
def _mp_input(x):
    """The number typed, at the working precision (not its double), if mpmath reads the text."""
    try:
        return mp.mpf(x.text.strip())
    except (ValueError, TypeError):
        return mp.mpf(float(x))


def cmd_thresholds(args):
    from . import closed_forms as cf
    _check_out(args.out)
    if args.order == 2:
        return _thresholds_order2(args)
    c, info, ev = _coefficients(args)
    c.require_shear()
    v = cf.verified_thresholds(c)
    basis = ("digits propagated by interval arithmetic (mpmath iv, outward rounding) from "
             f"{ev['text']}; each coefficient enters as an interval of one unit in its last "
             "such digit")
    out = {}
    for k, x in v.items():
        with mp.workdps(x.digits + 20):
            val = x.value * _mp_input(args.G) ** 2
            if x.digits == 0:
                shown = "(no digit verified)"
            else:
                shown = mp.nstr(val, x.digits, strip_zeros=False) if val else "0"
            out[k] = {"value": shown, "over_G2": str(x) if x.digits else shown, "digits": x.digits}
    labels = {"dF_par": "dF_par", "dF_perp": "dF_perp", "dF_W": "dF_W",
              "dF_W_minus_dF_par": "dF_W - dF_par"}
    from problem.problems import get as _get_problem

    from .catalogue import actuation_info
    act = actuation_info(_get_problem(args.scenario))
    doc = {"command": "thresholds", "scenario": args.scenario, "inputs": {"G": args.G.echo()},
           "actuation": act, "coefficients": info,
           "meaning": {"value": "the threshold dF at this G (decimal string of its verified "
                                "digits)", "over_G2": "the same divided by G^2",
                       "dF_par": "eq. (thresholds a)", "dF_perp": "eq. (thresholds b)",
                       "dF_W": "eq. (threshold W)"},
           "digits_basis": basis, "thresholds": out}
    lines = [f"G = {args.G.text}   ({_coef_line(info)})"]
    if args.scenario != "steady-shear":
        lines.append(f"{args.scenario}: dF = {act['dF']}")
    lines += [f"{labels[k]:<14} = {o['value']}   [{o['digits']} digits verified]"
              for k, o in out.items()]
    lines.append(f"({basis})")
    return _emit(args, doc, lines)


# ---------------------------------------------------------------------------------------------
# states
# ---------------------------------------------------------------------------------------------
def _check_scale(c, dF, G):
    """Refuse (dF, G) outside what double precision can do, and the degenerate dF = G = 0."""
    if dF == 0 and G == 0:
        raise UsageError("at dF = G = 0 the amplitude equation has no linear part: steady "
                         "deflection is degenerate (every growth rate is 0), no other state "
                         "exists and no time scale is set; choose dF or G != 0")
    c.require_shear()
    # in Python floats, which overflow to inf without a warning
    r0 = abs(complex(c.gamma)) * abs(float(dF)) + \
        (abs(complex(c.xi_par)) + abs(complex(c.xi_perp))) * float(G) * float(G)
    lo, hi = R0_RANGE
    if not (lo <= r0 <= hi):
        raise UsageError(f"dF = {dF.text}, G = {G.text} is outside the double-precision range: "
                         f"the rate scale |gamma dF| + (|xi_par| + |xi_perp|) G^2 = {r0:.3g} must "
                         f"lie in [{lo:g}, {hi:g}]")
    # the shear splits the rotation about e_z (neutral without shear) by a rate ~ G^2 |xi_par -
    # xi_perp|; below the rounding of the eigenvalues (~1e-9 |L|) its sign, and so stability, is
    # noise: refuse a shear whose splitting is below SHEAR_FLOOR r0
    split = abs(complex(c.xi_perp) - complex(c.xi_par))
    if G > 0 and G * G * split < SHEAR_FLOOR * r0:
        g_min = math.sqrt(SHEAR_FLOOR * abs(complex(c.gamma)) * abs(float(dF))
                          / (split - SHEAR_FLOOR * (abs(complex(c.xi_par)) + abs(complex(c.xi_perp)))))
        raise UsageError(f"G = {G.text} is too weak against dF = {dF.text} for double precision: "
                         "the shear's effect on the growth rates is below their rounding; use "
                         f"--G 0 (no shear) or G >= {g_min:.2g}")


def _forcing_states(args):
    """``states`` of a forcing-frame problem (the document of dynamics.catalogue.states_at)."""
    from . import catalogue, model
    if getattr(args, "drag", None) is not None:
        raise UsageError(f"--scenario {args.scenario} reads its own coefficients file; pass "
                         "--coefficients FILE for another one, not --drag")
    if args.G is not None:
        raise UsageError(f"--scenario {args.scenario} has no steady shear: give --Go, not --G")
    Go = _real("Go", 0.0)("1") if args.Go is None else args.Go
    det = _real("detuning")("0") if args.detuning is None else args.detuning
    try:
        c = model.load(args.scenario, args.coefficients)
    except (OSError, ValueError, KeyError) as exc:
        raise UsageError(str(exc).replace("\n", " ")) from None
    doc = catalogue.states_at(args.scenario, c, dF=args.dF, Go=Go, detuning=det)
    if args.run is not None:
        doc["run"] = catalogue.run_record(args.scenario, c, float(args.run), dF=float(args.dF),
                                          Go=float(Go), detuning=float(det))
    return _emit(args, doc, catalogue.forcing_lines(doc))


def cmd_states(args):
    from . import catalogue, model
    _check_out(args.out)
    if not model.equivariant(args.scenario):
        if args.order != 1:
            raise UsageError(f"--order {args.order} is derived for steady-shear only")
        return _forcing_states(args)
    for name in ("Go", "detuning", "run"):
        if getattr(args, name) is not None:
            raise UsageError(f"--{name} belongs to --scenario oscillatory-shear, not "
                             f"{args.scenario}")
    if args.G is None:
        args.G = _real("G", 0.0)("1")
    if args.order == 2:
        return _states_order2(args)
    c, info, _ = _coefficients(args)
    _check_scale(c, args.dF, args.G)
    dF, G = float(args.dF), float(args.G)
    doc, found, unresolved = catalogue.catalogue(args.scenario, c, info=info, dF=args.dF, G=args.G)
    lines = [f"dF = {args.dF.text}, G = {args.G.text}, dF/G^2 = "
             f"{dF / (G * G) if G * G > 0 else float('inf'):.6g}   (double precision; "
             f"{_coef_line(info)})"]
    for s, d, limit in found:
        lines += _state_lines(s, c, d, limit)
    for name in unresolved:
        lines.append(f"\n{name}: exists here, but too close to its birth to be resolved in "
                     "double precision (no digit verified)")
    lines.append(f"\n(digits: {STATES_BASIS}; sense seen from above the wall)")
    return _emit(args, doc, lines)


# ---------------------------------------------------------------------------------------------
# run
# ---------------------------------------------------------------------------------------------
def _initial(args, c):
    """A0 from --A0, or the default: 5% of the amplitude scale, generic (or planar) direction."""
    from . import runs
    from . import states as st
    if args.A0 is not None:
        try:
            y = [float(v) for v in args.A0.split(",")]
        except ValueError:
            raise UsageError(f"--A0 must be four comma-separated numbers, got {args.A0!r}") from None
        if len(y) != 4 or not all(math.isfinite(v) for v in y):
            raise UsageError(f"--A0 must be four finite comma-separated numbers, got {args.A0!r}")
        if args.planar:
            raise UsageError("--planar chooses the default initial data; it takes no --A0")
        _, a0 = runs.scales(c, float(args.dF), float(args.G))
        n = math.hypot(*y)
        if n == 0:
            raise UsageError("--A0 0,0,0,0 is the steady-deflection state itself, which a run "
                             "never leaves; give a nonzero A0")
        if not 1e-100 <= n / a0 <= 1e50:
            raise UsageError(f"--A0 has |A0| = {n:.3g}, outside the double-precision range "
                             f"[1e-100, 1e50] times the amplitude scale a0 = {a0:.3g}")
        return st.to_complex(np.array(y)), {"given": args.A0, "value": y}
    A0 = runs.default_initial(c, float(args.dF), float(args.G), args.planar)
    return A0, {"given": None, "value": [float(x) for x in st.to_real(A0)]}


RUN_BASIS = ("the run only picks the state: its end point is refined by Newton's method on eq. "
             "(amplitude steady); the refined state's digits are counted as for 'states' "
             "(sensitivity to the coefficients' error, Newton floor), at most 12")


def verdict(c, dF, G, A0, kernel=None):
    """The run behind ``run``: (Verdict, refined State or None, digits, limit); the acceptance
    tests call it in process."""
    from . import runs
    from . import states as st
    v, _ = runs.run(c, A0, dF, G, kernel=kernel)
    if not v.converged or not np.all(np.isfinite(v.A)):
        return v, None, 0, None
    s = st.make_state(v.name, v.A, v.nu, dF, G, c)
    d, limit = st.refined_digit_report(c, s, max_digits=DOUBLE_DIGITS)
    return v, s, d, limit


def cmd_run(args):
    from . import runs
    _check_out(args.out)
    c, info, _ = _coefficients(args)
    _check_scale(c, args.dF, args.G)
    dF, G = float(args.dF), float(args.G)
    A0, a0_echo = _initial(args, c)
    try:
        kernel = runs.default_kernel()
    except FileNotFoundError as exc:        # no generated amplitude equation yet
        raise UsageError(str(exc).replace("\n", " ")) from None
    v, s, d, limit = verdict(c, dF, G, A0, kernel)
    r0, _ = runs.scales(c, dF, G)
    slow = float(np.max(v.rates.real)) if v.rates.size else None
    if s is not None and slow is not None and math.isfinite(slow):
        slow = float(_abs_fmt(slow, _quanta(s, d)[1]))      # no more digits than the state's
    else:
        slow = None

    def shown(x, n=7):
        # a point of the trajectory or a time: diagnostics, shown to a few digits
        return float(f"{x:.{n}g}")
    doc = {"command": "run",
           "inputs": {"dF": args.dF.echo(), "G": args.G.echo(), "A0": a0_echo,
                      "planar": args.planar},
           "coefficients": info, "conventions": CONVENTIONS,
           "attractor": v.name, "converged": v.converged, "reason": v.reason,
           "stable_within": (f"the invariant plane {v.plane}" if v.plane else
                             "all perturbations") if v.converged else None,
           "state": None if s is None else _state_doc(s, c, d, limit),
           "digits": d, "digits_basis": RUN_BASIS,
           "largest_growth_rate": slow,
           "run": {"t": shown(v.t), "t_budget": shown(v.t_budget), "t_cap": shown(v.t_cap),
                   "rate_scale_r0": shown(r0),
                   "A_end": [[shown(z.real), shown(z.imag)] for z in v.A_end]
                   if np.all(np.isfinite(v.A_end)) else None,
                   "distance_to_state": shown(v.distance, 2) if math.isfinite(v.distance) else None,
                   "meaning": "largest_growth_rate (above): the refined state's largest growth "
                              "rate besides its symmetry (Goldstone) modes, within the invariant "
                              "plane for a planar run; t in the time of eq. (amplitude shear); "
                              "the budget grows like "
                              "1/|slowest growth rate| of the nearby state, up to t_cap; "
                              "A_end: the run's end point (a point of the trajectory, not a "
                              "verified state; 7 digits shown); distance = min over the phase of "
                              "|A_end - A| / |A| (|A_end| / a0 for steady deflection)"}}
    lines = [f"dF = {args.dF.text}, G = {args.G.text}   ({_coef_line(info)})",
             f"attractor: {v.name}, converged: {'true' if v.converged else 'false'}"
             f"   (t = {v.t:.4g}, budget {v.t_budget:.3g}, cap {v.t_cap:.3g})",
             f"  {v.reason}"]
    if s is not None:
        if not np.any(s.A):
            lines.append("  A  = 0   nu = 0   (exact: the steady-deflection state)")
        else:
            lines += _state_lines(s, c, d, limit)[1:]
        lines.append(f"  (digits: {RUN_BASIS})")
    return _emit(args, doc, lines)


def _check_out_folder(out):
    """--out-dir DIR of ``figures``: a folder outside generated/ (the main job's alone) that
    exists or whose parent does, and that can be written (clikit); refused before any figure is
    drawn (the kit checks a given one before the command runs; this checks the default too)."""
    return clikit.check_out_dir(out)


def _stamp(path):
    try:
        st = Path(path).stat()
    except OSError:
        return None
    return st.st_ino, st.st_mtime_ns


def _saved(write, out):
    """(path, status) pairs of a figure writer ``write(out)``; for a writer that returns bare
    paths the status is read off the file itself: an atomic write replaces it (a new inode), so
    a file with the inode and time it had before was left unchanged."""
    before = {p: _stamp(p) for p in Path(out).glob("*")} if Path(out).is_dir() else {}
    for item in write(out):
        if isinstance(item, tuple):
            yield item
        else:
            stamp = before.get(Path(item))
            yield item, "unchanged" if stamp is not None and stamp == _stamp(item) else "wrote"


def cmd_figures(args):
    from . import figures, model
    out = _check_out_folder(figures.DEFAULT_OUT if args.out_dir is None else args.out_dir)
    c, info, _ = _coefficients(args)
    # every problem's coefficients are read before the first figure is drawn: a missing or
    # unreadable file is refused with nothing written (--coefficients/--drag: steady shear's)
    sets = {}
    for name in model.FIGURES:
        if name == "steady-shear":
            sets[name] = c
            continue
        try:
            sets[name] = model.load(name)
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise UsageError(f"{name} coefficients: {exc}".replace("\n", " ")) from None
    print(_coef_line(info))
    counts = {"wrote": 0, "unchanged": 0}
    for name, cs in sets.items():
        write = model.figure_writer(name)
        for path, status in _saved(lambda o, write=write, cs=cs: write(cs, o), out):
            counts[status] += 1
            print(f"{PROG}: {status} {_shown_path(path)}")
    print(f"{PROG}: figures: {counts['wrote']} written, {counts['unchanged']} unchanged "
          "(a figure is rewritten only when what it shows changed)")
    return 0


# ---------------------------------------------------------------------------------------------
def _guarded(name):
    """The handler of command ``name`` (looked up when called, so a test may replace it)."""
    def run(args):
        cmd = globals()[f"cmd_{name}"]
        if name == "figures":          # plotting code of its own, with its own conventions
            return cmd(args)
        # a floating-point exception is an input the double-precision machinery cannot do:
        # raised (and reported in one line by the kit), never a warning on stderr
        with np.errstate(over="raise", divide="raise", invalid="raise", under="ignore"):
            return cmd(args)
    return run


def _build():
    return _parser(), {name: _guarded(name) for name in ("thresholds", "states", "run", "figures")}


#: the command line (clikit): one line per error, exit 2 for bad input (a floating-point
#: exception is an input beyond double precision), 1 for a failed computation, 130 for Ctrl-C
APP = clikit.App(PROG, "dynamics", build=_build,
                 errors=[(FloatingPointError, 2, "these inputs exceed double precision ({exc})")],
                 interrupted={"figures": "figures finished before it are complete, no partial "
                                         "file"})


def main(argv=None):
    """Entry point; returns the exit status (0, 1 a failed computation, 2 bad input, 130 Ctrl-C)."""
    return APP.main(argv)
