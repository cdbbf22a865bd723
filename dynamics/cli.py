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

#: most significant digits printed for double-precision states: Newton converges to rounding
#: level and the closed forms agree with it to 1e-12 (tests/test_dynamics.py); fewer are printed
#: where the state is ill-conditioned (dynamics.states.state_digits)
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
            if x.digits == 0:
                shown = "(no digit verified)"
            else:
                shown = mp.nstr(val, x.digits, strip_zeros=False) if val else "0"
            out[k] = {"value": shown, "over_G2": str(x) if x.digits else shown, "digits": x.digits}
    labels = {"dF_par": "dF_par", "dF_perp": "dF_perp", "dF_W": "dF_W",
              "dF_W_minus_dF_par": "dF_W - dF_par"}
    if args.json:
        print(json.dumps({"G": args.G, "coefficients": c.source, "thresholds": out}, indent=1))
    else:
        print(f"G = {args.G}   (coefficients: {c.source})")
        for k, o in out.items():
            print(f"{labels[k]:<14} = {o['value']}   [{o['digits']} digits verified]")
    return 0


def _abs_fmt(x, quantum):
    """x to the absolute precision ``quantum`` (its significant digits follow from that)."""
    if abs(x) < quantum:
        return "0"
    d = int(np.floor(np.log10(abs(x)))) - int(np.floor(np.log10(quantum))) + 1
    return _fmt(x, max(d, 1))


def _cfmt(z, quantum=None, d=DOUBLE_DIGITS, zero=0.0):
    """A complex number: with absolute precision ``quantum`` (growth rates: a fixed fraction of
    the largest), or else with d significant digits per part and parts below ``zero`` as 0."""
    if quantum is not None:
        re, im = _abs_fmt(z.real, quantum), _abs_fmt(abs(z.imag), quantum)
    else:
        re = "0" if abs(z.real) <= zero else _fmt(z.real, d)
        im = "0" if abs(z.imag) <= zero else _fmt(abs(z.imag), d)
    if im == "0":
        return re
    return ("" if re == "0" else re) + f"{'+' if z.imag > 0 else '-'}{im}i"


def _run_digits(att, dF, G, c):
    """Digits of a run's end state confirmed by a second method: Newton's method on eq.
    (amplitude steady) started from it must land on the same state (phase aligned)."""
    from . import states as st
    if not att.converged:
        return 0
    if att.name == "steady deflection":
        return DOUBLE_DIGITS             # A = 0 exactly
    try:
        A, nu = st.solve(att.A, att.nu, dF, G, c)
    except st.NoConvergence:
        return 0
    A = A * np.exp(1j * np.angle(np.vdot(A, att.A)))      # the phase is arbitrary: align it
    scale = float(np.linalg.norm(att.A))
    err = max(float(np.linalg.norm(A - att.A)) / scale, abs(nu - att.nu) / max(abs(nu), 1e-300))
    # and never more digits than the coefficients have
    least = min(c.digits(n) for n in ("alpha", "beta", "gamma", "xi_par", "xi_perp"))
    err = max(err, 10.0 ** -least)
    return int(min(DOUBLE_DIGITS, max(0, math.floor(-math.log10(max(err, 1e-300))))))


def _rounded(obj, d=DOUBLE_DIGITS):
    """Floats in a JSON-able tree rounded to d significant digits."""
    if isinstance(obj, float):
        return float(f"{obj:.{d}g}")
    if isinstance(obj, list):
        return [_rounded(x, d) for x in obj]
    if isinstance(obj, dict):
        return {k: _rounded(v, d) for k, v in obj.items()}
    return obj


KIND_TEXT = {"stable": "stable", "unstable": "unstable",
             "planar": "unstable; stable under perturbations parallel to its plane"}


def _quanta(s, d):
    """Rounding levels of a state: parts of A below ZERO_PART max|A| are 0; nu and growth rates
    are known to 10^-d of the rate scale max(|sigma|, |nu|) (absolute, not relative: a rate
    near zero, e.g. at a Hopf point or the Goldstone mode, has fewer significant digits)."""
    from . import states as st
    za = st.ZERO_PART * float(np.max(np.abs(st.to_real(s.A))))
    rs = max(float(np.max(np.abs(s.stability.eigenvalues))), abs(s.nu), 1e-300)
    q = 10.0 ** (int(np.floor(np.log10(rs))) - d + 1)
    return za, q


def _state_doc(s, d):
    za, q = _quanta(s, d)

    def amp(x):
        return 0.0 if abs(x) <= za else float(_fmt(x, d))

    def rate(x):
        return float(_abs_fmt(x, q))

    doc = s.as_dict()
    doc.update(A=[[amp(z.real), amp(z.imag)] for z in s.A], nu=rate(s.nu),
               growth_rates=[[rate(z.real), rate(z.imag)] for z in s.stability.eigenvalues],
               digits=d, rate_precision=q)
    if doc["goldstone"] is not None:
        g = s.stability.goldstone
        doc["goldstone"] = [rate(g.real), rate(g.imag)]
    return doc


def cmd_states(args):
    from . import states as st
    c = _load(args)
    res = st.states_at(c, args.dF, args.G)
    digits = st.state_digits(c, args.dF, args.G, res, max_digits=DOUBLE_DIGITS)
    if args.json:
        doc = {"dF": args.dF, "G": args.G, "coefficients": c.source,
               "states": [_state_doc(s, digits[s.name]) for s in res],
               "unresolved": list(res.unresolved)}
        print(json.dumps(doc, indent=1))
        return 0
    print(f"dF = {args.dF:g}, G = {args.G:g}, dF/G^2 = "
          f"{args.dF / args.G ** 2 if args.G else float('inf'):.6g}   (double precision)")
    for s in res:
        d = digits[s.name]
        za, q = _quanta(s, d)
        print(f"\n{s.name}: {KIND_TEXT[s.stability.kind]}")
        print(f"  A     = ({', '.join(_cfmt(z, d=d, zero=za) for z in s.A)})"
              f"   [{d} significant digits]")
        print(f"  nu    = {_abs_fmt(s.nu, q)}   [to +-{q:.0e}]")
        print(f"  sigma = {', '.join(_cfmt(z, q) for z in s.stability.eigenvalues)}"
              f"   [to +-{q:.0e}]")
    for name in res.unresolved:
        print(f"\n{name}: exists here, but too close to its birth to be resolved in double "
              "precision (no digit verified)")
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
    try:
        kernel = runs.default_kernel()
    except FileNotFoundError as exc:        # no generated amplitude equation yet
        raise UsageError(str(exc).replace("\n", " ")) from None
    att, t = runs.run(c, A0, args.dF, args.G, kernel=kernel)
    d = _run_digits(att, args.dF, args.G, c)
    if att.name == "steady deflection" and att.converged:
        # the attractor is A = 0 exactly; the run's end state is only a point of the transient
        att.A, att.nu = np.zeros(2, complex), 0.0
    if args.json:
        print(json.dumps(_rounded({"dF": args.dF, "G": args.G, "t": t, "digits": d,
                                   **att.as_dict()}, max(d, 1)), indent=1))
    else:
        print(f"attractor: {att.name}{'' if att.converged else ' (not converged)'} at t = {t:.4g}")
        if not np.any(att.A):
            print("  A  = 0   nu = 0   (exact: the steady-deflection state)")
            return 0
        # d digits relative to |A|: each part shows the digits it has at that absolute quantum
        scale = float(np.linalg.norm(att.A))

        def part(x):
            n = d + int(np.floor(np.log10(abs(x) / scale))) + 1 if x else 0
            return f"{x:.{n}g}" if n >= 1 else "0"
        A = ", ".join(f"{part(z.real)}{'-' if z.imag < 0 else '+'}{part(abs(z.imag))}i"
                      for z in att.A)
        print(f"  A  = ({A})   nu = {att.nu:.{max(d, 1)}g}   [{d} digits verified relative to |A|: "
              "end state of the run against Newton on eq. (amplitude steady)]")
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
    except (ArithmeticError, ValueError, np.linalg.LinAlgError, RuntimeError, OSError) as exc:
        # NoConvergence, IntegrationError, overflow or a folder that cannot be written: inputs
        # outside what the double-precision machinery can do, reported in one line
        print(f"python -m dynamics: {type(exc).__name__}: {exc}".splitlines()[0], file=sys.stderr)
        return 2
