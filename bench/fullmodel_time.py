"""Benchmark of the full model in time: accuracy against cost, and the sweep's throughput.

Writes fullmodel_time.md (bench/config.py) with
  1. convergence in space: the exact rotating whirl (no time error) at dF = 0.1 against N;
  2. convergence in time and work-precision: Radau IIA runs started on the exact whirl of the same
     N, error of the radius and of nu against the rotating-frame value, CPU time per unit time;
  2b. the time-stepper alone, compiled (timestep.CompiledRadau5) against today's solver
     (timestep.Radau5 on the numpy model) in the same run: CPU per unit time, speed-up (target
     >= 10x) and the errors against the exact whirl (equal accuracy);
  3. the resolution and step needed for 4 digits of the whirling radius at dF = 0.1;
  4. the sweep's throughput (runs/s) on a LocalCluster of 1 and of 2 workers (tiny runs);
and the summary fullmodel_time.json (sections 2b, 3 and 4; see bench/report.py).
Run: ``python -m bench.fullmodel_time`` from the project root (or via ``python -m bench``).
The smoke run: two resolutions, one short run, one stepper comparison at N = 12, one sweep of
two runs on one worker.
"""
from __future__ import annotations

import math
import os
import shutil
import tempfile
import time
from pathlib import Path

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")


from bench import config  # noqa: E402
import numpy as np  # noqa: E402

from fullmodel import readout, runs, sweep, whirling  # noqa: E402

DF = 0.1
N_REF = 24
#: "four digits of the whirling radius": total relative error (time + space) below this
TOL_4_DIGITS = 5e-5


def _row(quantity, value, target=None, met=None):
    """A row of the summary (bench/report.py): display strings, met is None without a target."""
    return {"quantity": quantity, "value": value, "target": target,
            "met": None if target is None else bool(met)}


def space_table(Ns=(12, 14, 16, 20, 24, 28)):
    """(N, rho, nu, relative errors against the finest N) of the exact rotating whirl, each at
    the model's own threshold at its N (``runs.own_scales``)."""
    vals = [(N,) + runs.exact_whirling(N, DF, runs.own_scales(N)) for N in Ns]
    rho_ref, nu_ref = vals[-1][1], vals[-1][2]
    return [(N, rho, nu, abs(rho / rho_ref - 1), abs(nu / nu_ref - 1)) for N, rho, nu in vals]


def timed_run(N, spp, t_end=2.0):
    """Run from the exact whirl at resolution N for t_end; errors against that whirl (both on
    the model's own Fc and omega at N, as ``runs.run`` is)."""
    own = runs.own_scales(N)
    rho_ex, nu_ex = runs.exact_whirling(N, DF, own)
    lam, vx, vy = runs.linear_modes(N, own.Fc, own.omega)
    modes = (runs.model.straight_state(N, own.Fc), None, None, lam, vx, vy, None)
    u, Om, F = whirling.whirling_state(N, rho_ex, runs.DRAG_C, own.Fc, own.omega, modes)
    E = whirling.rotation_matrix(N)
    cfg = runs.RunConfig(N=N, steps_per_period=spp, t_end=t_end, settle_tol=1e-14,
                         window_periods=8)
    t0 = time.process_time()
    r = runs.run(F - own.Fc, 0.0, cfg, keep_orbit=True, start_state=(u, Om * (E @ u)))
    cpu = time.process_time() - t0
    hist = readout.amplitude_history(r["orbit"]["t"], r["orbit"]["X"], own.omega, periods=8)
    sv = readout.settled_values(hist)
    return {"N": N, "spp": spp, "rho": sv["semi_major"], "nu": sv["nu"],
            "err_time_rho": abs(sv["semi_major"] / rho_ex - 1),
            "err_time_nu": abs(sv["nu"] / nu_ex - 1),
            "cpu_per_time": cpu / r["t_final"], "ms_per_step": 1e3 * cpu / r["stats"]["steps"],
            "newton_per_step": r["stats"]["newton_iterations"] / r["stats"]["steps"],
            "t_drift": r["t_unit_drift_max"]}


#: today's solver: Radau5 on the numpy model, Jacobian at the predicted mid-step state every
#: second step (the RunConfig defaults before the compiled stepper)
REFERENCE = dict(stepper="reference", jacobian="midpoint", refresh_every=2)
#: the compiled stepper as runs use it (RunConfig's defaults)
COMPILED = dict(stepper="compiled")
#: the speed-up the compiled stepper must reach at equal accuracy (issue 19, item 4)
SPEEDUP_TARGET = 10.0
#: "equal accuracy": the compiled stepper's time error within this factor of the reference's
#: (they differ by the Newton tolerance's share, far below the discretisation error)
EQUAL_ACCURACY = 1.05


def _g2(x):
    """x to two significant digits, without exponent for the sizes printed here."""
    return f"{float(f'{x:.2g}'):g}"


def stepper_run(N, spp, t_end, options):
    """The time-stepper alone (no run around it) from the exact whirl at resolution N for t_end:
    CPU s of the integration per unit time, and the time errors of the radius and of nu against
    that whirl.  The stepper is the one ``runs.run`` builds (``runs.run_stepper``), ``options``
    the RunConfig fields that choose it."""
    from fullmodel import timestep
    own = runs.own_scales(N)
    rho_ex, nu_ex = runs.exact_whirling(N, DF, own)
    lam, vx, vy = runs.linear_modes(N, own.Fc, own.omega)
    modes = (runs.model.straight_state(N, own.Fc), None, None, lam, vx, vy, None)
    u, Om, F = whirling.whirling_state(N, rho_ex, runs.DRAG_C, own.Fc, own.omega, modes)
    ut = Om * (whirling.rotation_matrix(N) @ u)
    cfg = runs.RunConfig(N=N, steps_per_period=spp, **options)
    h = 2 * math.pi / own.omega / spp
    st, _ = runs.run_stepper(N, F, 0.0, cfg, h)
    tip = np.array([N, 2 * N + 1])           # r_x(1), r_y(1) in the state layout
    ts, X = [], []

    def observe(t, uu, _ut):
        ts.append(t)
        X.append(uu[tip])

    n_steps = int(math.ceil(t_end / h))
    t0 = time.process_time()
    timestep.integrate(st, u, ut, 0.0, n_steps, observe=observe)
    cpu = time.process_time() - t0
    hist = readout.amplitude_history(np.array(ts), np.array(X), own.omega, periods=8)
    sv = readout.settled_values(hist)
    return {"N": N, "spp": spp, "kind": type(st).__name__,
            "err_rho": abs(sv["semi_major"] / rho_ex - 1), "err_nu": abs(sv["nu"] / nu_ex - 1),
            "cpu_per_time": cpu / (n_steps * h), "us_per_step": 1e6 * cpu / n_steps,
            "newton_per_step": st.stats.newton_iterations / st.stats.steps,
            "factorisations_per_step": st.stats.factorisations / st.stats.steps}


def stepper_comparison(Ns, spp, t_end):
    """(table lines, summary rows, pairs): today's solver against the compiled one, same run."""
    pairs = [(stepper_run(N, spp, t_end, REFERENCE), stepper_run(N, spp, t_end, COMPILED))
             for N in Ns]
    lines = ["## 2b. The time-stepper against today's solver (same run, same start)", "",
             f"Each stepper alone (no run around it) from the exact whirl, {t_end:g} time units "
             f"at {spp} steps per period.  Reference: timestep.Radau5 on the numpy model, "
             "Jacobian at the predicted mid-step state every second step, dense LU (today's "
             "solver).  Compiled: timestep.CompiledRadau5 (C residual, Jacobian and Newton "
             "iteration, Schur complement on t, the runs' default policy).  Equal accuracy: "
             f"compiled time error within {EQUAL_ACCURACY:g}x the reference's.", "",
             "| N | stepper | time err radius | time err nu | CPU s per unit time | us/step | "
             "Newton it./step | factorisations/step | speed-up |",
             "|---|---|---|---|---|---|---|---|---|"]
    summary = []
    for ref, new in pairs:
        speedup = ref["cpu_per_time"] / new["cpu_per_time"]
        ratio = (new["err_rho"] / ref["err_rho"], new["err_nu"] / ref["err_nu"])
        for r, sp, q in ((ref, "", ("", "")), (new, f"{_g2(speedup)}x",
                                                tuple(f" (x{x:.2f})" for x in ratio))):
            lines.append(f"| {r['N']} | {r['kind']} | {r['err_rho']:.1e}{q[0]} | "
                         f"{r['err_nu']:.1e}{q[1]} | "
                         f"{_g2(r['cpu_per_time'])} | {_g2(r['us_per_step'])} | "
                         f"{r['newton_per_step']:.2f} | {r['factorisations_per_step']:.2f} | "
                         f"{sp} |")
        equal = max(ratio) <= EQUAL_ACCURACY
        summary.append(_row(
            f"full model's time-stepper at N = {ref['N']}, {spp} steps/period: CPU per unit "
            "time, compiled against today's solver (same run; errors against the exact whirl)",
            f"{_g2(speedup)}x ({_g2(ref['cpu_per_time'])} -> {_g2(new['cpu_per_time'])} CPU s; "
            f"time errors of radius and nu x{ratio[0]:.2f}, x{ratio[1]:.2f})",
            f">= {SPEEDUP_TARGET:g}x at equal accuracy", speedup >= SPEEDUP_TARGET and equal))
    lines += ["", "(CPU times are process times on a shared machine, good to about 20% (repeated "
              "runs): two significant digits.  The errors are the time errors of the settled "
              "radius and nu (Aitken), two digits; (x r): the compiled stepper's error over the "
              "reference's, the same readout of two trajectories that differ by the Newton "
              "tolerance only, so the ratio's digits are right to its last place.  Newton "
              "iterations and factorisations per step are counts.)", ""]
    return lines, summary, pairs


def throughput(n_workers, n_runs, repeats):
    """Runs per second of a sweep of small runs on a fresh LocalCluster (startup excluded); the
    best of ``repeats`` sweeps, since other processes share the machine."""
    return max((_throughput_once(n_workers, n_runs) for _ in range(repeats)),
               key=lambda rd: rd[0])


def _throughput_once(n_workers, n_runs):
    import distributed
    tiny = dict(N=12, steps_per_period=8, t_end=1.0, window_periods=2)
    # dF ~ 1: the full model's growth rate there lets a run of t = 1 be integrated (at dF ~ 0.1
    # such a short run is refused at once as unable to settle, which would time refusals)
    params = sweep.grid([1.0 + 0.01 * k for k in range(n_runs)], [0.0], tiny)
    out = Path(tempfile.mkdtemp(prefix="fullmodel_bench_"))
    try:
        with sweep.local_cluster(n_workers) as cluster, distributed.Client(cluster) as client:
            client.run(lambda: __import__("fullmodel.runs"))      # warm imports
            t0 = time.perf_counter()
            s = sweep.sweep(params, out, client=client, stream=open(os.devnull, "w"))
            dt = time.perf_counter() - t0
        assert s["computed"] == n_runs
        return n_runs / dt, dt
    finally:
        shutil.rmtree(out, ignore_errors=True)


def main():
    Ns_space, settings, t_end, (workers, n_runs, repeats), Ns_stepper = config.sizes(
        ((12, 14, 16, 20, 24, 28),
         ((12, 12), (12, 16), (12, 24), (16, 12), (16, 16), (16, 24), (16, 32), (20, 24), (20, 32)),
         2.0, ((1, 2), 12, 2), (16, 24)),
        ((12, 14), ((12, 24),), 0.5, ((1,), 2, 1), (12,)))
    lines = ["# Full model in time (fullmodel.timestep / runs / sweep)", "",
             f"Circular whirling at dF = {DF} above the model's own threshold at each N, G = 0, "
             "drag c = 1/2.  Scheme: Radau IIA, 3 stages, "
             "order 5, fixed step, simplified Newton with the Jacobian taken at the predicted "
             "mid-step state every second step; the runs' stepper (compiled, section 2b).  CPU "
             "times are process times on this (shared) machine.",
             ""]
    t0 = time.perf_counter()
    sp = space_table(Ns_space)
    lines += ["## 1. Convergence in space (exact rotating whirl, no time error)", "",
              "| N | tip radius | nu | rel. err radius | rel. err nu |", "|---|---|---|---|---|"]
    lines += [f"| {N} | {rho:.10f} | {nu:.8f} | {er:.1e} | {en:.1e} |" for N, rho, nu, er, en in sp]
    lines += ["", f"(errors against N = {sp[-1][0]})", ""]
    rows = [timed_run(N, spp, t_end) for N, spp in settings]
    omega = runs.own_scales(settings[0][0]).omega
    lines += ["## 2. Convergence in time and work-precision", "",
              f"Runs of {t_end:g} time units (~{t_end * omega / (2 * math.pi):.0f} periods) started "
              "on the exact whirl of the same N; "
              "time error = settled (Aitken) value against that whirl; total error adds the "
              "space error of N (table 1).", "",
              "| N | steps/period | time err radius | time err nu | total err radius | "
              "CPU s per unit time | ms/step | Newton it./step |",
              "|---|---|---|---|---|---|---|---|"]
    space_err = {N: er for N, _, _, er, _ in sp}
    for r in rows:
        tot = r["err_time_rho"] + space_err.get(r["N"], float("nan"))
        lines.append(f"| {r['N']} | {r['spp']} | {r['err_time_rho']:.1e} | {r['err_time_nu']:.1e} "
                     f"| {tot:.1e} | {r['cpu_per_time']:.2f} | {r['ms_per_step']:.2f} | "
                     f"{r['newton_per_step']:.2f} |")
    n16 = [r for r in rows if r["N"] == 16]
    orders = [math.log(a["err_time_rho"] / b["err_time_rho"]) / math.log(b["spp"] / a["spp"])
              for a, b in zip(n16, n16[1:])]
    lines += ["", "Observed order in time (N = 16, radius): " +
              ", ".join(f"{o:.2f}" for o in orders), ""]
    st_lines, st_summary, _ = stepper_comparison(Ns_stepper, 24, t_end)
    lines += st_lines
    ok = [r for r in rows if r["err_time_rho"] + space_err.get(r["N"], 1) < TOL_4_DIGITS]
    best = min(ok, key=lambda r: r["cpu_per_time"]) if ok else None
    lines += ["## 3. Four digits of the whirling radius at dF = 0.1", ""]
    if best:
        lines += [f"Cheapest tested setting with total relative error < 5e-5: N = {best['N']}, "
                  f"{best['spp']} steps per period ({best['cpu_per_time']:.2f} CPU s per unit "
                  "time; a run to settle from the amplitude equation's state needs t ~ 4-10 at "
                  "dF = 0.1).", ""]
    else:
        lines += ["No tested setting reached 5e-5.", ""]
    q4 = (f"full model in time: cheapest tested setting with 4 digits of the whirling radius at "
          f"dF = {DF} (Radau IIA, fixed step; CPU per unit time)")
    t4 = f"total relative error < {TOL_4_DIGITS:g}"
    if best:
        tot = best["err_time_rho"] + space_err[best["N"]]
        summary = [_row(q4, f"N = {best['N']}, {best['spp']} steps/period: "
                            f"{best['cpu_per_time']:.2f} CPU s per unit time (error {tot:.1e})",
                        t4, True)]
    else:
        summary = [_row(q4, "no tested setting", t4, False)]
    lines += ["Inextensibility, max over s and over the run of abs(norm(t) - 1), "
              "24 steps/period:", "",
              "| N | " + " | ".join(str(r["N"]) for r in rows if r["spp"] == 24) + " |",
              "|---|" + "---|" * sum(r["spp"] == 24 for r in rows),
              "| drift | " + " | ".join(f"{r['t_drift']:.1e}" for r in rows if r["spp"] == 24)
              + " |", ""]
    summary += st_summary
    tp = [(k,) + throughput(k, n_runs, repeats) for k in workers]
    lines += ["## 4. Sweep throughput (LocalCluster, small runs: dF ~ 1, N = 12, 8 steps/period, t = 1)",
              "", f"| workers | runs/s | wall s for {n_runs} runs (best of {repeats}) |", "|---|---|---|"]
    lines += [f"| {k} | {rate:.2f} | {dt:.1f} |" for k, rate, dt in tp]
    rates = " / ".join(f"{rate:.2f}" for _, rate, _ in tp) + " runs/s"
    if len(tp) > 1:
        speedup = tp[-1][1] / tp[0][1]
        lines += ["", f"speed-up {tp[-1][0]} vs {tp[0][0]} workers: {speedup:.2f} (other processes "
                  "share the 2 cores, so this is a lower bound)"]
        rates += f" ({speedup:.2f}x)"
    lines += ["", f"(benchmark wall time {time.perf_counter() - t0:.0f} s)", ""]
    summary.append(_row(f"full-model sweep throughput, LocalCluster of "
                        f"{' / '.join(str(k) for k in workers)} workers ({n_runs} small "
                        f"runs: dF ~ 1, N = 12, 8 steps/period, t = 1; best of {repeats})", rates))
    config.write("fullmodel_time", "\n".join(lines), summary)
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
