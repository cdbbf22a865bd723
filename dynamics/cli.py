"""Command line: ``python -m dynamics {thresholds,states,run,figures}``.

* ``thresholds --G 1 [--json]``: dF_par, dF_perp, dF_W (eqs. thresholds, threshold W) with the
  digits the coefficients support (interval propagation of their verified digits);
* ``states --dF X --G Y [--json]``: every quasi-steady state there (amplitude vector, nu, growth
  rates, stability);
* ``run --dF X --G Y [--A0 ...] [--json]``: an initial-value run with the compiled kernel and the
  attractor it reaches;
* ``figures [--out figures]``: the paper's Figs. 2-7 from computed data (PNG and PDF).

Bad input: one line on stderr, exit status 2, nothing written.
"""
from __future__ import annotations

import argparse
import json
import math
import sys

import numpy as np
from mpmath import mp

from . import coefficients as coef_mod

#: significant digits printed for double-precision results (states, runs): Newton converges to
#: rounding level and the closed forms agree with it to 1e-12 (tests/test_dynamics.py)
DOUBLE_DIGITS = 12


class UsageError(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise UsageError(message)


def _real(name, lo=None):
    def parse(text):
        try:
            x = float(text)
        except ValueError:
            raise UsageError(f"--{name} must be a number, got {text!r}") from None
        if not math.isfinite(x):
            raise UsageError(f"--{name} must be finite, got {text!r}")
        if lo is not None and x < lo:
            raise UsageError(f"--{name} must be >= {lo}, got {text!r}")
        return x
    return parse


def _parser():
    p = _Parser(prog="python -m dynamics", description=__doc__.splitlines()[0])
    p.add_argument("--coefficients", default=None, help="coefficients JSON (default generated/)")
    sub = p.add_subparsers(dest="command")
    t = sub.add_parser("thresholds", help="Hopf and secondary thresholds with verified digits")
    t.add_argument("--G", default="1", help="shear rate G (default 1)")
    t.add_argument("--json", action="store_true")
    s = sub.add_parser("states", help="quasi-steady states and their stability at (dF, G)")
    s.add_argument("--dF", required=True, type=_real("dF"))
    s.add_argument("--G", required=True, type=_real("G", 0.0))
    s.add_argument("--json", action="store_true")
    r = sub.add_parser("run", help="initial-value run with the compiled kernel, classified")
    r.add_argument("--dF", required=True, type=_real("dF"))
    r.add_argument("--G", required=True, type=_real("G", 0.0))
    r.add_argument("--A0", default=None,
                   help="Re A_x,Im A_x,Re A_y,Im A_y (default: small generic data)")
    r.add_argument("--planar", action="store_true", help="default A0 with A_y = 0")
    r.add_argument("--json", action="store_true")
    f = sub.add_parser("figures", help="write the paper's figures (PNG and PDF)")
    f.add_argument("--out", default=None, help="output folder (default figures/)")
    return p


def _load(args):
    try:
        return coef_mod.load(args.coefficients)
    except (coef_mod.CoefficientsMissing, ValueError) as exc:
        raise UsageError(str(exc)) from None


def _fmt(x, d=DOUBLE_DIGITS):
    return f"{x:.{d}g}"


# ---------------------------------------------------------------------------------------------
def cmd_thresholds(args):
    from . import closed_forms as cf
    c = _load(args)
    try:
        G = mp.mpf(args.G) if args.G.strip() else None
    except (ValueError, TypeError):
        G = None
    if G is None or not mp.isfinite(G) or G < 0:
        raise UsageError(f"--G must be a finite number >= 0, got {args.G!r}")
    v = cf.verified_thresholds(c)
    out = {}
    for k, x in v.items():
        with mp.workdps(x.digits + 20):
            G2 = mp.mpf(args.G) ** 2
            val = x.value * G2
            out[k] = {"value": mp.nstr(val, max(x.digits, 1), strip_zeros=False) if val else "0",
                      "over_G2": str(x), "digits": x.digits}
    labels = {"dF_par": "dF_par", "dF_perp": "dF_perp", "dF_W": "dF_W",
              "dF_W_minus_dF_par": "dF_W - dF_par"}
    if args.json:
        print(json.dumps({"G": args.G, "coefficients": c.source, "thresholds": out}, indent=1))
    else:
        print(f"G = {args.G}   (coefficients: {c.source})")
        for k, o in out.items():
            print(f"{labels[k]:<14} = {o['value']}   [{o['digits']} digits verified]")
    return 0


def _rates_fmt(ev, scale):
    """Growth rates as strings; those within rounding of zero (the Goldstone mode) print as 0."""
    out = []
    for z in ev:
        re = 0.0 if abs(z.real) <= 100 * np.finfo(float).eps * scale else z.real
        im = 0.0 if abs(z.imag) <= 100 * np.finfo(float).eps * scale else z.imag
        out.append(_fmt(re) + ("" if im == 0 else f"{'+' if im > 0 else '-'}{_fmt(abs(im))}i"))
    return out


def cmd_states(args):
    from . import states as st
    c = _load(args)
    res = st.states_at(c, args.dF, args.G)
    if args.json:
        doc = {"dF": args.dF, "G": args.G, "digits": DOUBLE_DIGITS, "coefficients": c.source,
               "states": [s.as_dict() for s in res]}
        print(json.dumps(doc, indent=1))
        return 0
    print(f"dF = {args.dF:g}, G = {args.G:g}, dF/G^2 = "
          f"{args.dF / args.G ** 2 if args.G else float('inf'):.6g}   "
          f"[{DOUBLE_DIGITS} significant digits; double precision]")
    for s in res:
        L = st.linearisation(s.A, s.nu, s.dF, s.G, c)
        scale = np.linalg.norm(L, 2)
        A = ", ".join(f"{_fmt(z.real)}{'+' if z.imag >= 0 else '-'}{_fmt(abs(z.imag))}i" for z in s.A)
        print(f"\n{s.name}: {s.stability.kind}")
        print(f"  A     = ({A})")
        print(f"  nu    = {_fmt(s.nu)}")
        print(f"  sigma = {', '.join(_rates_fmt(s.stability.eigenvalues, scale))}")
    return 0


def cmd_run(args):
    from . import runs
    from . import states as st
    c = _load(args)
    if args.A0 is not None:
        try:
            y = [float(v) for v in args.A0.split(",")]
        except ValueError:
            raise UsageError(f"--A0 must be four comma-separated numbers, got {args.A0!r}") from None
        if len(y) != 4 or not all(math.isfinite(v) for v in y):
            raise UsageError(f"--A0 must be four finite comma-separated numbers, got {args.A0!r}")
        A0 = st.to_complex(np.array(y))
    else:
        _, a0 = runs.scales(c, args.dF, args.G)
        A0 = 0.05 * a0 * np.array([1 + 0.3j, 0 if args.planar else 0.4 - 0.7j])
    att, t = runs.run(c, A0, args.dF, args.G)
    if args.json:
        print(json.dumps({"dF": args.dF, "G": args.G, "t": t, **att.as_dict()}, indent=1))
    else:
        A = ", ".join(f"{z.real:.6g}{'+' if z.imag >= 0 else '-'}{abs(z.imag):.6g}i" for z in att.A)
        print(f"attractor: {att.name}{'' if att.converged else ' (not converged)'} at t = {t:.4g}")
        print(f"  A  = ({A})   nu = {att.nu:.6g}   [6 digits shown]")
    return 0


def cmd_figures(args):
    from . import figures
    c = _load(args)
    for path in figures.make_all(c, args.out):
        print(path)
    return 0


def main(argv=None):
    try:
        args = _parser().parse_args(argv)
        if args.command is None:
            raise UsageError("a command is needed: thresholds, states, run or figures")
        return {"thresholds": cmd_thresholds, "states": cmd_states, "run": cmd_run,
                "figures": cmd_figures}[args.command](args)
    except UsageError as exc:
        print(f"python -m dynamics: {exc}", file=sys.stderr)
        return 2
