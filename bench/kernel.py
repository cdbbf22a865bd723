"""Work-precision benchmark of the compiled amplitude-equation kernel (issue 4).

One problem, eq. (amplitude shear) with dF = 0.1, G = 1 from A(0) = (0.01, 0.003 + 0.002i) to
t = 30 (past the approach to the limit cycle, a whirling state), at tolerances 1e-6, 1e-9, 1e-12
(rtol = tol, atol = tol / 100 since |A| ~ 0.03), integrated by

* this kernel (C DOP853, one Python call per trajectory, and per trajectory inside a batch call),
* scipy.integrate.solve_ivp(method="DOP853") with a numpy right-hand side,
* JiTCODE (compiled right-hand side, scipy's Fortran dop853 via scipy.integrate.ode),

all measured in this one run. The error is the max-norm difference at t = 30 from a 30-digit
Taylor-series reference (codegen.reference), divided by max |y|. Writes bench/results/kernel.md.
"""
from __future__ import annotations

import importlib.util
import math
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

import mpmath as mp
import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from crosscheck import amplitude_equation as reference  # noqa: E402
from codegen.kernel import Kernel  # noqa: E402
from derivation import artifacts  # noqa: E402

_spec = importlib.util.spec_from_file_location(
    "amplitude_fixture", ROOT / "tests" / "fixtures" / "amplitude_fixture.py")
af = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(af)

DF, G, T_END = 0.1, 1.0, 30.0
Y0 = np.array([0.01, 0.0, 0.003, 0.002])
TOLS = (1e-6, 1e-9, 1e-12)
OUT = ROOT / "bench" / "results" / "kernel.md"


def best_time(fn, repeats, inner=1):
    """Per call of fn, over ``repeats`` repetitions of ``inner`` calls: (best CPU time of the
    process, best wall time, median wall time, last result). CPU time is the primary measure: the
    machine is shared, and wall time then counts other jobs' work."""
    cpu, wall = [], []
    for _ in range(repeats):
        c0, t0 = time.process_time(), time.perf_counter()
        for _ in range(inner):
            r = fn()
        wall.append((time.perf_counter() - t0) / inner)
        cpu.append((time.process_time() - c0) / inner)
    wall.sort()
    return min(cpu), wall[0], wall[len(wall) // 2], r


def numpy_rhs(p):
    al, be = complex(p[0], p[1]), complex(p[2], p[3])
    ga, xp, xq = complex(p[4], p[5]), complex(p[6], p[7]), complex(p[8], p[9])
    cx, cy = ga * p[10] - xp * p[11] ** 2, ga * p[10] - xq * p[11] ** 2

    def f(t, y):
        Ax, Ay = complex(y[0], y[1]), complex(y[2], y[3])
        AA = Ax * Ax + Ay * Ay
        n2 = y[0] * y[0] + y[1] * y[1] + y[2] * y[2] + y[3] * y[3]
        dx = al * Ax.conjugate() * AA + (be * n2 + cx) * Ax
        dy = al * Ay.conjugate() * AA + (be * n2 + cy) * Ay
        return np.array([dx.real, dx.imag, dy.real, dy.imag])

    return f


def jitcode_problem(p):
    import sympy as sp
    import symengine as se
    from jitcode import jitcode, y

    x = sp.symbols("x0:4", real=True)
    al, be = complex(p[0], p[1]), complex(p[2], p[3])
    ga, xp, xq = complex(p[4], p[5]), complex(p[6], p[7]), complex(p[8], p[9])
    Ax, Ay = x[0] + sp.I * x[1], x[2] + sp.I * x[3]
    Acx, Acy = x[0] - sp.I * x[1], x[2] - sp.I * x[3]
    AA, n2 = Ax * Ax + Ay * Ay, Acx * Ax + Acy * Ay
    fx = sp.expand(al * Acx * AA + be * Ax * n2 + (ga * p[10] - xp * p[11] ** 2) * Ax)
    fy = sp.expand(al * Acy * AA + be * Ay * n2 + (ga * p[10] - xq * p[11] ** 2) * Ay)
    sub = {se.Symbol(f"x{i}"): y(i) for i in range(4)}
    f = [se.sympify(e).subs(sub) for e in (sp.re(fx), sp.im(fx), sp.re(fy), sp.im(fy))]
    ode = jitcode(f, n=4, verbose=False)
    # JiTCODE builds its module with setuptools in the working directory, where it would read
    # this project's pyproject.toml: compile from an empty folder instead
    here = os.getcwd()
    with tempfile.TemporaryDirectory() as build:
        os.chdir(build)
        try:
            ode.compile_C()
        finally:
            os.chdir(here)
    return ode


def interp_time(points, err):
    """log-log interpolation of time at error ``err`` along (error, time) points; None outside."""
    pts = sorted(points)
    for (e0, t0), (e1, t1) in zip(pts, pts[1:]):
        if e0 <= err <= e1:
            if e1 == e0:
                return t0
            w = (math.log(err) - math.log(e0)) / (math.log(e1) - math.log(e0))
            return math.exp(math.log(t0) + w * (math.log(t1) - math.log(t0)))
    return None


def g2(x):
    return f"{x:.2g}"


def main():
    eq = af.DERIVED
    tmp = tempfile.TemporaryDirectory()
    source = "generated/amplitude_equation.json (the derivation)"
    if not eq.exists():
        eq = af.write_fixture(Path(tmp.name) / "amplitude_equation.json")
        source = "tests/fixtures/amplitude_fixture.py (hand transcription; derivation JSON absent)"
    coef_src = ("generated/coefficients.json" if (ROOT / "generated" / "coefficients.json").exists()
                else "the paper's printed values (test fixture)")
    p = af.params(DF, G)
    kern = Kernel("full", equation=eq)

    # reference: 30 digits, checked against a second Taylor order (other steps)
    A0 = (complex(Y0[0], Y0[1]), complex(Y0[2], Y0[3]))
    t0 = time.perf_counter()
    ra = reference.trajectory(A0, af.coefficients(), DF, G, [T_END], dps=30, order=40)[0]
    t_ref = time.perf_counter() - t0
    rb = reference.trajectory(A0, af.coefficients(), DF, G, [T_END], dps=30, order=30)[0]
    with mp.workdps(40):
        ref_agree = max(abs(ra[k] - rb[k]) for k in range(2)) / max(abs(ra[k]) for k in range(2))
    ref_digits = int(-mp.log10(ref_agree)) if ref_agree > 0 else 40
    R = np.array([float(ra[0].real), float(ra[0].imag), float(ra[1].real), float(ra[1].imag)])
    scale = np.max(np.abs(R))

    def err_of(y):
        return float(np.max(np.abs(np.asarray(y) - R)) / scale)

    from scipy.integrate import solve_ivp
    f_np = numpy_rhs(p)
    t0 = time.perf_counter()
    ode = jitcode_problem(p)
    t_jit_compile = time.perf_counter() - t0

    rows = {}
    nbatch = 2000
    Yrep = np.tile(Y0, (nbatch, 1))
    for tol in TOLS:
        rtol, atol = tol, 1e-2 * tol
        # kernel: one Python call per trajectory
        c, b, m, tr = best_time(lambda: kern.integrate(Y0, T_END, p, rtol, atol), 7, inner=50)
        rows[("kernel", tol)] = (err_of(tr.y_final), c, b, m, tr.nfev)
        # kernel: per trajectory inside one single-thread batch call
        c, b, m, bt = best_time(lambda: kern.integrate_batch(Yrep, p, T_END, rtol, atol,
                                                             threads=1), 5)
        rows[("kernel batch", tol)] = (err_of(bt.y[0]), c / nbatch, b / nbatch, m / nbatch,
                                       int(bt.nfev[0]))
        # scipy
        c, b, m, sol = best_time(lambda: solve_ivp(f_np, (0.0, T_END), Y0, method="DOP853",
                                                   rtol=rtol, atol=atol), 5)
        rows[("solve_ivp", tol)] = (err_of(sol.y[:, -1]), c, b, m, int(sol.nfev))
        # jitcode

        def run_jit():
            ode.set_integrator("dop853", rtol=rtol, atol=atol)
            ode.set_initial_value(Y0, 0.0)
            return ode.integrate(T_END)

        c, b, m, yj = best_time(run_jit, 7, inner=5)
        rows[("jitcode", tol)] = (err_of(yj), c, b, m, None)

    methods = ["kernel", "kernel batch", "solve_ivp", "jitcode"]
    ns_rhs = [kern.ns_per_rhs(Y0, p, n=10_000_000) for _ in range(5)]
    ns_rhs_cpu = [kern.ns_per_rhs(Y0, p, n=10_000_000, cpu=True) for _ in range(5)]
    ns_feval = [rows[("kernel batch", t)][1] / rows[("kernel batch", t)][4] * 1e9 for t in TOLS]

    # batch throughput: random initial amplitudes, both cores vs one
    rng = np.random.default_rng(0)
    ntr = 50_000
    Yr = rng.normal(size=(ntr, 4)) * 0.01
    thr = {}
    for threads in (0, 1):
        c, b, m, bb = best_time(lambda: kern.integrate_batch(Yr, p, T_END, 1e-9, 1e-11,
                                                             threads=threads), 3)
        # CPU-time capacity: what the threads would deliver with their cores to themselves
        thr[threads] = (ntr / b, ntr / m, bb.threads, int(np.sum(bb.status == 0)),
                        float(np.mean(bb.nfev)), ntr * bb.threads / c)
    c, b, m, bl = best_time(lambda: kern.integrate_batch(Yr, p, 200.0, 1e-9, 1e-11, threads=0,
                                                         limit_cycle_tol=1e-6), 3)
    thr_lc = (ntr / b, ntr / m, bl.threads, int(np.sum(bl.status == 1)), float(np.mean(bl.t)),
              ntr * bl.threads / c)
    load = os.getloadavg()

    # ratios
    def ratio_equal_tol(other, tol, mine="kernel", k=1):
        return rows[(other, tol)][k] / rows[(mine, tol)][k]

    def ratio_equal_err(other, tol, mine="kernel", k=1):
        e, t = rows[(mine, tol)][0], rows[(mine, tol)][k]
        pts = [(rows[(other, s)][0], rows[(other, s)][k]) for s in TOLS]
        to = interp_time(pts, e)
        return None if to is None else to / t

    lines = []
    w = lines.append
    w("# Kernel benchmark: work-precision (issue 4)")
    w("")
    w(f"Machine: {platform.machine()}, {os.cpu_count()} cores (shared VM: other jobs may run; "
      "times are the best of several repetitions, the median is shown alongside). "
      f"Python {platform.python_version()}, numpy {np.__version__}.")
    w(f"Equation: {source}. Coefficients: {coef_src}.")
    w(f"Problem: eq. (amplitude shear), dF = {DF}, G = {G}, y0 = {Y0.tolist()}, t in [0, {T_END:g}] "
      "(reaches the limit cycle, a whirling state, by t ~ 20). rtol = tol, atol = tol/100.")
    w(f"Reference: 30-digit Taylor series (codegen.reference, order 40; {t_ref:.1f} s); "
      f"agrees with an order-30 run to {ref_digits} digits.")
    w("Error: max |y(30) - y_ref(30)| / max |y_ref|, 2 significant digits. Times: 2 significant "
      "digits; CPU time of the process (primary: the machine is shared with other jobs, whose "
      "work wall time would count) and wall time. Run-to-run spread of wall time here is tens of "
      "per cent, of CPU time a few per cent.")
    w("")
    w("| method | tol | error | CPU time per trajectory (best) | wall (best) | wall (median) "
      "| RHS evaluations |")
    w("|---|---|---|---|---|---|---|")
    for mname in methods:
        for tol in TOLS:
            e, c, b, m, nf = rows[(mname, tol)]
            w(f"| {mname} | {tol:.0e} | {g2(e)} | {g2(c * 1e6)} us | {g2(b * 1e6)} us | "
              f"{g2(m * 1e6)} us | {nf if nf is not None else 'n/a'} |")
    w("")
    w("`kernel`: `Kernel.integrate` (one Python call per trajectory, step record returned); "
      "`kernel batch`: per trajectory within one `integrate_batch` call of "
      f"{nbatch} rows on one thread. JiTCODE compile time (excluded): {t_jit_compile:.1f} s.")
    w("")
    w("## Speed-up of the kernel per trajectory (CPU time; wall time in brackets)")
    w("")
    w("| kernel entry | against | tol | at equal tolerance | at equal error "
      "(log-log interpolation) |")
    w("|---|---|---|---|---|")

    def fmt(a, b):
        if a is None or b is None:
            return "n/a (error outside the other method's measured range)"
        return f"{a:.0f}x ({b:.0f}x)"

    for mine in ("kernel", "kernel batch"):
        for other in ("solve_ivp", "jitcode"):
            for tol in TOLS:
                w(f"| {mine} | {other} | {tol:.0e} | "
                  f"{fmt(ratio_equal_tol(other, tol, mine), ratio_equal_tol(other, tol, mine, 2))}"
                  f" | {fmt(ratio_equal_err(other, tol, mine), ratio_equal_err(other, tol, mine, 2))}"
                  " |")
    w("")
    w("## Right-hand side and batch throughput")
    w("")
    w(f"- ns per right-hand-side call (C loop of 10^7 dependent calls, best / worst of 5): "
      f"CPU time {min(ns_rhs_cpu):.1f} / {max(ns_rhs_cpu):.1f} ns; wall {min(ns_rhs):.1f} / "
      f"{max(ns_rhs):.1f} ns")
    w("- integrator CPU time per RHS evaluation, stages and control included (batch, one thread; "
      "tol 1e-6, 1e-9, 1e-12): " + ", ".join(f"{v:.1f} ns" for v in ns_feval))
    w(f"- load average during the run (1, 5, 15 min): {load[0]:.1f}, {load[1]:.1f}, {load[2]:.1f}"
      " on 2 cores")
    for threads, label in ((0, "all cores"), (1, "one thread")):
        best, med, used, ok, nf, cap = thr[threads]
        w(f"- batch, {label} ({used} threads), {ntr} random initial conditions |A0| ~ 0.01, "
          f"t_end = {T_END:g}, tol 1e-9: wall {best:,.0f} trajectories/s (median {med:,.0f}); "
          f"CPU-time capacity {cap:,.0f} trajectories/s; {ok}/{ntr} reached t_end; "
          f"mean {nf:.0f} RHS evaluations")
    best, med, used, ok, tmean, cap = thr_lc
    w(f"- batch with the limit-cycle event (lc_tol = 1e-6, one phase period), t_end = 200, "
      f"{used} threads: wall {best:,.0f} trajectories/s (median {med:,.0f}); CPU-time capacity "
      f"{cap:,.0f}/s; {ok}/{ntr} stopped on the limit cycle, mean stopping time {tmean:.1f}")
    w("")
    w("Targets (issue 4): >= 200x solve_ivp and >= 10x JiTCODE per trajectory at equal error; "
      "< 20 ns per RHS call; >= 50,000 trajectories/s at tol 1e-9 (dF = 0.1, G = 1) on both cores.")
    text = "\n".join(lines) + "\n"
    artifacts.atomic_write_text(OUT, text)
    print(text)
    tmp.cleanup()
    return 0


if __name__ == "__main__":
    sys.exit(main())
