"""Work-precision benchmark of the compiled amplitude-equation kernel (issue 4), and the cost of
the kernel's arithmetic contract (issue 15).

One problem, eq. (amplitude shear) with dF = 0.1, G = 1 from A(0) = (0.01, 0.003 + 0.002i) to
t = 30 (past the approach to the limit cycle, a whirling state), at tolerances 1e-6, 1e-9, 1e-12
(rtol = tol, atol = tol / 100 since |A| ~ 0.03), integrated by

* this kernel (C DOP853, one Python call per trajectory through the single-call extension and
  through ctypes, and per trajectory inside a batch call),
* scipy.integrate.solve_ivp(method="DOP853") with a numpy right-hand side,
* JiTCODE (compiled right-hand side, scipy's Fortran dop853 via scipy.integrate.ode),

all measured in this one run. The single call's overhead (issue 19) is its CPU time per
trajectory minus that within a one-thread batch, split into the library's single-run code (timed
in a C loop, codegen/single_call.c ``repeat``) and the Python call. The error is the max-norm
difference at t = 30 from a 30-digit Taylor-series reference (crosscheck.amplitude_equation),
divided by max |y|.

Builds: the same kernel compiled with the earlier contracting flags (-ffp-contract=fast), with
the default codegen.build.CFLAGS (contraction and vectorisation off: every operation rounded as
written; generic tuning), with CFLAGS but the host's tuning, and with
codegen.build.PORTABLE_CFLAGS, timed in one run with their repetitions interleaved, so that all
share the machine's conditions.

Writes kernel.md and kernel.json into bench.config.results_dir(). The smoke run
(bench.config.smoke()) takes every code path on the smallest sizes: a 20-digit reference to
t = 3, two tolerances, one repetition.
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

from bench import config  # noqa: E402
from bench import report  # noqa: E402
from codegen import build  # noqa: E402
from codegen.kernel import Kernel  # noqa: E402
from crosscheck import amplitude_equation as reference  # noqa: E402

_spec = importlib.util.spec_from_file_location(
    "amplitude_fixture", ROOT / "tests" / "fixtures" / "amplitude_fixture.py")
af = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(af)

SMOKE = config.smoke()
DF, G = 0.1, 1.0
Y0 = np.array([0.01, 0.0, 0.003, 0.002])
T_END = 3.0 if SMOKE else 30.0
TOLS = (1e-6, 1e-9) if SMOKE else (1e-6, 1e-9, 1e-12)
#: reference digits and Taylor order: 30 digits (checked against a second order) in the full run
REF_DPS, REF_ORDERS = (20, (20, 16)) if SMOKE else (30, (40, 30))
#: repetitions: (kernel calls, kernel batch, solve_ivp, JiTCODE, throughput, builds)
REPEATS = (1, 1, 1, 1, 1, 1) if SMOKE else (7, 5, 5, 7, 3, 5)
INNER = (1, 1) if SMOKE else (50, 5)            # calls per repetition: kernel, JiTCODE
NBATCH, NTR = (16, 64) if SMOKE else (2000, 50_000)
N_RHS = 100_000 if SMOKE else 10_000_000
BUILD_TOL = 1e-9
#: targets (issue 4)
TARGET_IVP, TARGET_JIT, TARGET_NS, TARGET_THROUGHPUT = 200, 10, 20.0, 50_000
#: targets of the single call (issue 19): its overhead (CPU time per trajectory, single call
#: minus within a one-thread batch) and its speed-up over solve_ivp at equal error, both at
#: these tolerances
TARGET_OVERHEAD_US, TARGET_IVP_SINGLE, SINGLE_TOLS = 1.0, 300, (1e-6, 1e-9)
#: the overhead's timing: repetitions, single calls (and C-loop runs) per repetition, batch rows
OVERHEAD_REPS, OVERHEAD_CALLS, OVERHEAD_BATCH = (1, 2, 4) if SMOKE else (16, 200, 1000)

#: the flags of the kernel before issue 15 (FMA contraction on, SLP vectorisation off, the host's
#: tuning), kept here to measure what the arithmetic contract costs
CONTRACTING_CFLAGS = tuple("-ffp-contract=fast" if f == "-ffp-contract=off"
                           else "-fno-tree-slp-vectorize" if f == "-fno-tree-vectorize" else f
                           for f in build.CFLAGS if f != "-mtune=generic")
#: the default without its generic tuning: the host's tuning that -march=native implies
HOST_TUNED_CFLAGS = tuple(f for f in build.CFLAGS if f != "-mtune=generic")
BUILDS = (("contracting (earlier default)", CONTRACTING_CFLAGS),
          ("default, CFLAGS", build.CFLAGS),
          ("default with the host's tuning", HOST_TUNED_CFLAGS),
          ("portable, PORTABLE_CFLAGS", build.PORTABLE_CFLAGS))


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


def best_time_calls(fn, args, repeats, inner):
    """As :func:`best_time` for ``fn(*args)``, called in a plain loop (five positional
    arguments: the loop makes the call as a caller's code makes it, with no wrapper between)."""
    a0, a1, a2, a3, a4 = args
    cpu, wall = [], []
    for _ in range(repeats):
        c0, t0 = time.process_time(), time.perf_counter()
        for _ in range(inner):
            r = fn(a0, a1, a2, a3, a4)
        wall.append((time.perf_counter() - t0) / inner)
        cpu.append((time.process_time() - c0) / inner)
    wall.sort()
    return min(cpu), wall[0], wall[len(wall) // 2], r


def overhead_times(kern, p):
    """Per tolerance, CPU times per trajectory (one per repetition) of the single call
    ``kern.integrate``, of the same runs in the extension's C loop (``repeat``; empty on the
    ctypes path) and within a one-thread batch: each repetition times the three in turn, so that
    they share the machine's conditions."""
    f = kern.integrate
    loop = f.__self__.repeat if kern.single_call_path == "extension" else None
    Yb = np.tile(Y0, (OVERHEAD_BATCH, 1))
    out = {}
    for tol in TOLS:
        rtol, atol = tol, 1e-2 * tol
        t = {"single": [], "c_loop": [], "batch": []}
        for _ in range(OVERHEAD_REPS):
            c0 = time.process_time()
            for _ in range(OVERHEAD_CALLS):
                f(Y0, T_END, p, rtol, atol)
            t["single"].append((time.process_time() - c0) / OVERHEAD_CALLS)
            if loop is not None:
                c0 = time.process_time()
                loop(OVERHEAD_CALLS, Y0, T_END, p, rtol, atol)
                t["c_loop"].append((time.process_time() - c0) / OVERHEAD_CALLS)
            c0 = time.process_time()
            kern.integrate_batch(Yb, p, T_END, rtol, atol, threads=1)
            t["batch"].append((time.process_time() - c0) / OVERHEAD_BATCH)
        out[tol] = t
    return out


def us(seconds):
    """Seconds in microseconds to 0.1 us (a rounded zero printed without its sign)."""
    return f"{round(seconds * 1e6, 1) + 0.0:.1f}"


def halves(o):
    """How much the overhead (best single minus best batch) from the first half of the
    repetitions differs from that of the second half (0 with one repetition)."""
    h = len(o["single"]) // 2
    if h == 0:
        return 0.0
    first = min(o["single"][:h]) - min(o["batch"][:h])
    return abs(first - (min(o["single"][h:]) - min(o["batch"][h:])))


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


def build_rows(eq, p, err_of):
    """Per build of BUILDS: (ns per RHS call, CPU time per trajectory (single call, batch), RHS
    evaluations per trajectory, error) at tol BUILD_TOL, the repetitions interleaved over the
    builds so that all share the machine's conditions; best CPU time of each."""
    kerns = [Kernel("full", equation=eq, cflags=flags) for _, flags in BUILDS]
    rtol, atol = BUILD_TOL, 1e-2 * BUILD_TOL
    Yrep = np.tile(Y0, (NBATCH, 1))
    best = [[np.inf, np.inf, np.inf] for _ in kerns]
    last = [None] * len(kerns)
    for _ in range(REPEATS[5]):
        for i, k in enumerate(kerns):
            best[i][0] = min(best[i][0], k.ns_per_rhs(Y0, p, n=N_RHS, cpu=True))
            c, _, _, tr = best_time(lambda: k.integrate(Y0, T_END, p, rtol, atol), 1, INNER[0])
            best[i][1] = min(best[i][1], c)
            c, _, _, bt = best_time(lambda: k.integrate_batch(Yrep, p, T_END, rtol, atol,
                                                              threads=1), 1)
            best[i][2] = min(best[i][2], c / NBATCH)
            last[i] = (tr, bt)
    out = []
    for (label, flags), k, (ns, single, batch), (tr, bt) in zip(BUILDS, kerns, best, last):
        # a build must integrate, not only run: the batch row is the single run, bit for bit
        same = bool(np.array_equal(bt.y[0], tr.y_final))
        out.append(dict(label=label, flags=" ".join(flags), library=k.library.name[:12], ns=ns,
                        single=single, batch=batch, nfev=int(tr.nfev), err=err_of(tr.y_final),
                        same=same))
    return out


def main():
    eq = af.equation_path()
    source = "generated/amplitude_equation.json (the derivation)"
    coef_src = "generated/coefficients.json"
    p = af.params(DF, G)
    kern = Kernel("full", equation=eq)

    # reference: checked against a second Taylor order (other steps)
    A0 = (complex(Y0[0], Y0[1]), complex(Y0[2], Y0[3]))
    t0 = time.perf_counter()
    ra = reference.trajectory(A0, af.coefficients(), DF, G, [T_END], dps=REF_DPS,
                              order=REF_ORDERS[0])[0]
    t_ref = time.perf_counter() - t0
    rb = reference.trajectory(A0, af.coefficients(), DF, G, [T_END], dps=REF_DPS,
                              order=REF_ORDERS[1])[0]
    with mp.workdps(REF_DPS + 10):
        ref_agree = max(abs(ra[k] - rb[k]) for k in range(2)) / max(abs(ra[k]) for k in range(2))
    ref_digits = int(-mp.log10(ref_agree)) if ref_agree > 0 else REF_DPS + 10
    R = np.array([float(ra[0].real), float(ra[0].imag), float(ra[1].real), float(ra[1].imag)])
    scale = np.max(np.abs(R))

    def err_of(y):
        return float(np.max(np.abs(np.asarray(y) - R)) / scale)

    from scipy.integrate import solve_ivp
    same_paths = {}
    f_np = numpy_rhs(p)
    t0 = time.perf_counter()
    ode = jitcode_problem(p)
    t_jit_compile = time.perf_counter() - t0

    rows = {}
    Yrep = np.tile(Y0, (NBATCH, 1))
    kern_ctypes = Kernel("full", equation=eq, single_call="ctypes")
    for tol in TOLS:
        rtol, atol = tol, 1e-2 * tol
        # kernel: one Python call per trajectory, called as a caller's loop calls it (no lambda
        # between: its cost is the benchmark's, not the call's)
        c, b, m, tr = best_time_calls(kern.integrate, (Y0, T_END, p, rtol, atol), REPEATS[0],
                                      INNER[0])
        rows[("kernel", tol)] = (err_of(tr.y_final), c, b, m, tr.nfev)
        c, b, m, tc = best_time_calls(kern_ctypes.integrate, (Y0, T_END, p, rtol, atol),
                                      REPEATS[0], INNER[0])
        rows[("kernel, ctypes path", tol)] = (err_of(tc.y_final), c, b, m, tc.nfev)
        same_paths[tol] = all(np.array_equal(getattr(tr, f), getattr(tc, f))
                              for f in ("t", "y", "y_final")) and tr.nfev == tc.nfev
        # kernel: per trajectory inside one single-thread batch call
        c, b, m, bt = best_time(lambda: kern.integrate_batch(Yrep, p, T_END, rtol, atol,
                                                             threads=1), REPEATS[1])
        rows[("kernel batch", tol)] = (err_of(bt.y[0]), c / NBATCH, b / NBATCH, m / NBATCH,
                                       int(bt.nfev[0]))
        # scipy
        c, b, m, sol = best_time(lambda: solve_ivp(f_np, (0.0, T_END), Y0, method="DOP853",
                                                   rtol=rtol, atol=atol), REPEATS[2])
        rows[("solve_ivp", tol)] = (err_of(sol.y[:, -1]), c, b, m, int(sol.nfev))
        # jitcode

        def run_jit():
            ode.set_integrator("dop853", rtol=rtol, atol=atol)
            ode.set_initial_value(Y0, 0.0)
            return ode.integrate(T_END)

        c, b, m, yj = best_time(run_jit, REPEATS[3], inner=INNER[1])
        rows[("jitcode", tol)] = (err_of(yj), c, b, m, None)

    methods = ["kernel", "kernel, ctypes path", "kernel batch", "solve_ivp", "jitcode"]
    n_ns = 1 if SMOKE else 5
    ns_rhs = [kern.ns_per_rhs(Y0, p, n=N_RHS) for _ in range(n_ns)]
    ns_rhs_cpu = [kern.ns_per_rhs(Y0, p, n=N_RHS, cpu=True) for _ in range(n_ns)]
    ns_feval = [rows[("kernel batch", t)][1] / rows[("kernel batch", t)][4] * 1e9 for t in TOLS]

    # batch throughput: random initial amplitudes, both cores vs one
    rng = np.random.default_rng(0)
    Yr = rng.normal(size=(NTR, 4)) * 0.01
    thr = {}
    for threads in (0, 1):
        c, b, m, bb = best_time(lambda: kern.integrate_batch(Yr, p, T_END, 1e-9, 1e-11,
                                                             threads=threads), REPEATS[4])
        # CPU-time capacity: what the threads would deliver with their cores to themselves
        thr[threads] = (NTR / b, NTR / m, bb.threads, int(np.sum(bb.status == 0)),
                        float(np.mean(bb.nfev)), NTR * bb.threads / c)
    c, b, m, bl = best_time(lambda: kern.integrate_batch(Yr, p, 200.0, 1e-9, 1e-11, threads=0,
                                                         limit_cycle_tol=1e-6), REPEATS[4])
    thr_lc = (NTR / b, NTR / m, bl.threads, int(np.sum(bl.status == 1)), float(np.mean(bl.t)),
              NTR * bl.threads / c)

    builds = build_rows(eq, p, err_of)
    over = overhead_times(kern, p)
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
    w("# Kernel benchmark: work-precision (issue 4) and the cost of the arithmetic contract "
      "(issue 15)")
    w("")
    w(f"Machine: {platform.machine()}, {build.cpu_model()}, {os.cpu_count()} cores "
      "(shared VM: other jobs may run; times are the best of several repetitions, the median is "
      f"shown alongside). Python {platform.python_version()}, numpy {np.__version__}; compiler "
      f"{build.compiler_identity(build.compiler())[2]}.")
    w(f"Equation: {source}. Coefficients: {coef_src}.")
    w(f"Problem: eq. (amplitude shear), dF = {DF}, G = {G}, y0 = {Y0.tolist()}, t in [0, {T_END:g}] "
      "(reaches the limit cycle, a whirling state, by t ~ 20). rtol = tol, atol = tol/100.")
    w(f"Reference: {REF_DPS}-digit Taylor series (crosscheck.amplitude_equation, order "
      f"{REF_ORDERS[0]}; {t_ref:.1f} s); agrees with an order-{REF_ORDERS[1]} run to "
      f"{ref_digits} digits.")
    w(f"Error: max |y({T_END:g}) - y_ref({T_END:g})| / max |y_ref|, 2 significant digits. Times: 2 "
      "significant digits; CPU time of the process (primary: the machine is shared with other "
      "jobs, whose work wall time would count) and wall time. Run-to-run spread of wall time here "
      "is tens of per cent, of CPU time a few per cent.")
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
    w(f"`kernel`: `Kernel.integrate` (one Python call per trajectory, step record returned), "
      f"through the path `{kern.single_call_path}`; `kernel, ctypes path`: the same call "
      "through ctypes (`single_call=\"ctypes\"`, same library); `kernel batch`: per trajectory "
      f"within one `integrate_batch` call of {NBATCH} rows on one thread. JiTCODE compile time "
      f"(excluded): {t_jit_compile:.1f} s.")
    w("")
    w("## Single-call overhead (issue 19)")
    w("")
    w(f"Single-call path: **{kern.single_call_path}**"
      + ("" if kern.single_call_path == "extension" else
         " (the extension could not be built here: see the note on stderr)")
      + ". Overhead = CPU time per trajectory of the single call minus that within a "
      "one-thread batch (same build). Timed apart from the table above: each of "
      f"{OVERHEAD_REPS} repetitions times {OVERHEAD_CALLS} single calls, the same runs in a C "
      f"loop and a batch of {OVERHEAD_BATCH} rows in turn, so that all share the machine's "
      "conditions; best CPU time of each. The overhead splits into the library's single-run "
      "code (its `sf_integrate`, which also keeps the step record, called in a C loop with no "
      "Python between: `C loop - batch`) and the Python call itself (`single - C loop`). "
      "\"halves differ by\": the overhead from the first half of the repetitions against the "
      "second, the evidence for its digits. \"same bits\": the single call and the ctypes path "
      "give the same t, y, y_final and evaluation count. The ctypes path's time is the table's "
      "above.")
    w("")
    w("| tol | single call | ctypes path | batch | overhead | halves differ by "
      "| of which library code | of which the call | same bits |")
    w("|---|---|---|---|---|---|---|---|---|")
    for tol in TOLS:
        o = over[tol]
        s1, bt, cl = min(o["single"]), min(o["batch"]), o["c_loop"] and min(o["c_loop"])
        lib = "n/a" if not cl else f"{us(cl - bt)} us"
        call = "n/a" if not cl else f"{us(s1 - cl)} us"
        w(f"| {tol:.0e} | {us(s1)} us | {us(rows[('kernel, ctypes path', tol)][1])} us | "
          f"{us(bt)} us | {us(s1 - bt)} us | {us(halves(o))} us | {lib} | {call} | "
          f"{'yes' if same_paths[tol] else 'NO'} |")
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
    w(f"- ns per right-hand-side call (C loop of {N_RHS:.0e} dependent calls, best / worst of "
      f"{n_ns}): CPU time {min(ns_rhs_cpu):.1f} / {max(ns_rhs_cpu):.1f} ns; wall "
      f"{min(ns_rhs):.1f} / {max(ns_rhs):.1f} ns")
    w("- integrator CPU time per RHS evaluation, stages and control included (batch, one thread; "
      "tol " + ", ".join(f"{t:.0e}" for t in TOLS) + "): "
      + ", ".join(f"{v:.1f} ns" for v in ns_feval))
    w(f"- load average during the run (1, 5, 15 min): {load[0]:.1f}, {load[1]:.1f}, {load[2]:.1f}"
      f" on {os.cpu_count()} cores")
    for threads, label in ((0, "all cores"), (1, "one thread")):
        best, med, used, ok, nf, cap = thr[threads]
        w(f"- batch, {label} ({used} threads), {NTR} random initial conditions |A0| ~ 0.01, "
          f"t_end = {T_END:g}, tol 1e-9: wall {best:,.0f} trajectories/s (median {med:,.0f}); "
          f"CPU-time capacity {cap:,.0f} trajectories/s; {ok}/{NTR} reached t_end; "
          f"mean {nf:.0f} RHS evaluations")
    best, med, used, ok, tmean, cap = thr_lc
    w(f"- batch with the limit-cycle event (lc_tol = 1e-6, one phase period), t_end = 200, "
      f"{used} threads: wall {best:,.0f} trajectories/s (median {med:,.0f}); CPU-time capacity "
      f"{cap:,.0f}/s; {ok}/{NTR} stopped on the limit cycle, mean stopping time {tmean:.1f}")
    w("")
    w(f"Targets (issue 4): >= {TARGET_IVP}x solve_ivp and >= {TARGET_JIT}x JiTCODE per "
      f"trajectory at equal error; < {TARGET_NS:g} ns per RHS call; >= {TARGET_THROUGHPUT:,} "
      "trajectories/s at tol 1e-9 (dF = 0.1, G = 1) on both cores. Issue 19, for the single "
      f"call at tol {' and '.join(f'{t:.0e}' for t in SINGLE_TOLS)}: overhead < "
      f"{TARGET_OVERHEAD_US:g} us and >= {TARGET_IVP_SINGLE}x solve_ivp at equal error.")
    w("")
    w("## Builds: what the arithmetic contract costs (issue 15)")
    w("")
    w(f"The same kernel under {len(BUILDS)} flag sets, measured in this run with the repetitions "
      f"interleaved (best CPU time of {REPEATS[5]}): RHS ns per call as above ({N_RHS:.0e} "
      f"dependent calls), and the integrator at tol {BUILD_TOL:.0e} to t = {T_END:g}, per "
      f"trajectory, as a single call and within a one-thread batch of {NBATCH}. \"batch = "
      "single\": the batch row equals the single run bit for bit.")
    w("")
    w("| build | RHS ns per call (CPU) | single call per trajectory | batch per trajectory "
      "| RHS evaluations | error | batch = single | flags |")
    w("|---|---|---|---|---|---|---|---|")
    for r in builds:
        w(f"| {r['label']} | {r['ns']:.1f} ns | {g2(r['single'] * 1e6)} us | "
          f"{g2(r['batch'] * 1e6)} us | {r['nfev']} | {g2(r['err'])} | "
          f"{'yes' if r['same'] else 'no'} | `{r['flags']}` |")
    base = builds[0]
    w("")
    w("Relative to the contracting build: " + "; ".join(
        f"{r['label']}: RHS x{r['ns'] / base['ns']:.2f}, batch trajectory "
        f"x{r['batch'] / base['batch']:.2f}" for r in builds[1:]) + ".")
    text = "\n".join(lines) + "\n"

    config.write("kernel", text, summary_rows(rows, ns_rhs_cpu, thr, builds, ratio_equal_err,
                                              kern.single_call_path, over))
    print(text)
    return 0


def summary_rows(rows, ns_rhs_cpu, thr, builds, ratio_equal_err, path, overhead):
    """The kernel's summary (bench/report.py format): the issue-4 and issue-19 targets, and the
    builds."""
    row = report.row
    ns = min(ns_rhs_cpu)
    out = [row("kernel right-hand side (CPU time per call)", f"{ns:.1f} ns", f"< {TARGET_NS:g} ns",
               ns < TARGET_NS)]

    def short(t):
        return f"{t:.0e}".replace("e-0", "e-")

    tols = " / ".join(short(t) for t in TOLS)
    stols = [t for t in SINGLE_TOLS if t in TOLS]
    over = [min(overhead[t]["single"]) - min(overhead[t]["batch"]) for t in stols]
    out.append(row(f"kernel single call ({path}): overhead over the batch per trajectory, CPU "
                   f"time, tol {' / '.join(short(t) for t in stols)}",
                   " / ".join(f"{us(o)} us" for o in over), f"< {TARGET_OVERHEAD_US:g} us",
                   max(over) < TARGET_OVERHEAD_US * 1e-6))
    vals = [ratio_equal_err("solve_ivp", t, "kernel") for t in stols]
    out.append(row(f"kernel vs solve_ivp (DOP853) at equal error, single call ({path}), tol "
                   f"{' / '.join(short(t) for t in stols)}",
                   " / ".join("n/a" if v is None else f"{v:.0f}x" for v in vals),
                   f">= {TARGET_IVP_SINGLE}x",
                   all(v is not None and v >= TARGET_IVP_SINGLE for v in vals)))
    for mine, label in (("kernel", "single call"), ("kernel batch", "batch")):
        for other, tgt in (("solve_ivp", TARGET_IVP), ("jitcode", TARGET_JIT)):
            vals = [ratio_equal_err(other, t, mine) for t in TOLS]
            shown = " / ".join("n/a" if v is None else f"{v:.0f}x" for v in vals)
            measured = [v for v in vals if v is not None]
            them = "solve_ivp (DOP853)" if other == "solve_ivp" else "JiTCODE"
            out.append(row(f"kernel vs {them} at equal error, {label}, tol {tols}", shown,
                           f">= {tgt}x", bool(measured) and min(measured) >= tgt))
    best, _, used, _, _, _ = thr[0]
    out.append(row("batch, all cores, tol 1e-9, dF = 0.1, G = 1", f"{best:,.0f} trajectories/s",
                   f">= {TARGET_THROUGHPUT:,}/s", best >= TARGET_THROUGHPUT))
    base = builds[0]
    for r in builds[1:]:
        out.append(row(f"kernel build {r['label']} against contracting flags: RHS call, batch "
                       f"trajectory (tol {BUILD_TOL:.0e}, CPU time)",
                       f"x{r['ns'] / base['ns']:.2f}, x{r['batch'] / base['batch']:.2f}"))
    return out


if __name__ == "__main__":
    sys.exit(main())
