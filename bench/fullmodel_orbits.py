"""Benchmark of the full model's periodic orbits (fullmodel.orbits, periodic, branches): cost against digits.

    python -m bench.fullmodel_orbits          # (python -m bench fullmodel_orbits)

1. circular whirling by Newton in the rotating frame against a time-stepped run to its settled
   state at the same (dF, G) and N, both from scratch (fresh caches): CPU time and the radius's
   digits (target: the orbit at most a fifth of the run, 8 digits in a few seconds);
2. work-precision of the Fourier collocation in time: planar beating at dF = 0.2 and 1 for
   n_t = 8..24 at N = 24, error of max |x_tip| and of Omega against n_t = 32, N = 28, CPU per orbit;
3. the orbit reports of every kind (orbit + Floquet + the independent check at N + 4, n_t + 8):
   CPU time and the estimated digits;
4. Floquet exponents: Hill's method (sparse shift-invert) against the rotating frame's dense
   eigenvalues for the same whirling orbit;
5. one branch (longitudinal beating at dF = 0.1, pseudo-arclength to its end): points and CPU.
"""
from __future__ import annotations

import math
import os
import sys
import time

# one BLAS thread, set before numpy is first imported (the matrices are a few hundred rows)
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402

from bench import config  # noqa: E402

TARGET_RATIO = 0.2          # whirling orbit / settled time-stepped run (issue: at most a fifth)
TARGET_WHIRL_S = 5.0        # "a whirling orbit to 8 digits in a few seconds"
TARGET_DIGITS = 8.0


def _row(quantity, value, target=None, met=None):
    return {"quantity": quantity, "value": value, "target": target,
            "met": None if target is None else bool(met)}


def _table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(x) for x in r) + " |" for r in rows]
    return "\n".join(lines)


def _fresh():
    from fullmodel import runs, stability
    stability._threshold_G0.cache_clear()
    runs.own_scales.cache_clear()


def _cpu(fn):
    t = time.process_time()
    out = fn()
    return out, time.process_time() - t


def whirling_against_run(dF=0.2, N=16, t_end=60.0, eight=True):
    """CPU of circular whirling by Newton (rotating frame, with its check at N + 4) against a run
    from the generic start to its settled state, both at N from scratch and to the run's
    accuracy: the run settles to 1e-4 relative (RunConfig.settle_tol), so the orbit's ladder
    stops at 1e-4 too (its error estimate, reported, is smaller)."""
    from fullmodel import periodic, runs
    _fresh()
    cfg = runs.RunConfig(N=N, linear_answer=False, t_end=t_end)
    rep, t_orbit = _cpu(lambda: periodic.orbit_report("whirling", dF, 0.0, N=N,
                                                      tol=cfg.settle_tol))
    _fresh()
    res, t_run = _cpu(lambda: runs.run(dF, 0.0, cfg))
    rho = rep["observables"]["radius_mean"]
    digits = -math.log10(max(rep["errors"]["radius_mean"], 1e-16) / rho)
    v = res["verdict"]
    ratio = t_orbit / t_run
    text = (f"Circular whirling at dF = {dF:g}, G = 0, N = {N}: Newton in the rotating frame with "
            f"its check at N = {N + 4} (ladder to {cfg.settle_tol:g}, the run's settling "
            f"tolerance): {t_orbit:.2f} CPU s, radius {rho:.10g} (error estimate "
            f"{rep['errors']['radius_mean']:.1e}: {digits:.1f} digits).  Time-stepped run from the "
            f"generic start (Radau IIA, {cfg.steps_per_period} steps per period) to its verdict "
            f"'{v['state']}' (settled: {v['settled']}) at t = {res['t_final']:.3g}: {t_run:.2f} CPU s.  "
            f"Ratio orbit / run: **{ratio:.3f}** (target <= {TARGET_RATIO:g}).")
    if not eight:                   # the smoke run: the path above is what it checks
        return [_row("whirling orbit / settled run (smoke)", f"{ratio:.3f}")], text
    _fresh()
    rep8, t8 = _cpu(lambda: periodic.orbit_report("whirling", dF, 0.0, N=N + 8))
    digits8 = -math.log10(max(rep8["errors"]["radius_mean"], 1e-16) / rho)
    ratio8 = t8 / t_run
    text += (f"  The orbit to 8 digits instead (N = {rep8['resolution']['N']} against "
             f"{rep8['resolution']['N_check']}, {digits8:.1f} digits): {t8:.2f} CPU s, "
             f"**{ratio8:.3f}** of the run.")
    rows = [_row(f"whirling orbit / settled time-stepped run, CPU, dF = {dF:g}, both N = {N} "
                 "(the orbit to the run's settling tolerance)", f"{ratio:.3f}",
                 f"<= {TARGET_RATIO:g}", ratio <= TARGET_RATIO),
            _row(f"whirling orbit to 8 digits (N = {N + 8}) / the run at N = {N}, CPU",
                 f"{ratio8:.3f}", f"<= {TARGET_RATIO:g}", ratio8 <= TARGET_RATIO and digits8 >= 8)]
    return rows, text


def whirling_to_8_digits(dF=0.2, N=24):
    from fullmodel import periodic
    _fresh()
    rep, t = _cpu(lambda: periodic.orbit_report("whirling", dF, 0.0, N=N))
    rho = rep["observables"]["radius_mean"]
    digits = -math.log10(max(rep["errors"]["radius_mean"], 1e-16) / rho)
    ok = t <= TARGET_WHIRL_S and digits >= TARGET_DIGITS
    return [_row(f"whirling orbit with its error estimate, N = {N} (check {N + 4}), dF = {dF:g}: "
                 f"CPU s / digits of the radius", f"{t:.2f} s / {digits:.1f}",
                 f"<= {TARGET_WHIRL_S:g} s at >= {TARGET_DIGITS:g} digits", ok)]


def work_precision(dFs=(0.2, 1.0), n_ts=(8, 12, 16, 24), N=24, ref=(28, 32)):
    from fullmodel import orbits, periodic
    rows = []
    for dF in dFs:
        o_ref = periodic.seed("beating", dF, ref[0], ref[1], 0.5)
        x_ref = orbits.tip_observables(o_ref)["max_abs_x"]
        for n_t in n_ts:
            o, t = _cpu(lambda: periodic.seed("beating", dF, N, n_t, 0.5))
            x = orbits.tip_observables(o)["max_abs_x"]
            rows.append([f"{dF:g}", n_t, f"{abs(x - x_ref) / x_ref:.1e}",
                         f"{abs(o.Omega - o_ref.Omega) / o_ref.Omega:.1e}", f"{t:.2f}",
                         o.iterations])
    return _table(["dF", "n_t", "rel. error max abs x", "rel. error Omega", "CPU s (seed + solve)",
                   "Newton it."], rows) + (
        f"\n\nReference: N = {ref[0]}, n_t = {ref[1]}; N = {N} throughout, so the error floor is "
        "the spatial one (the orbit's harmonics decay geometrically: spectral in n_t).")


def reports(cases=(("whirling", 0.2, 0.0), ("beating", 0.2, 0.0), ("elliptical", 0.1, 2.0),
                   ("longitudinal", 0.1, 2.0), ("transverse", 0.1, 5.0)), N=24, n_t=16,
            tol=None):
    from fullmodel import periodic
    rows, summary = [], []
    for kind, dF, G in cases:
        _fresh()
        kw = {} if tol is None else {"tol": tol}
        rep, t = _cpu(lambda: periodic.orbit_report(kind, dF, G, N=N, n_t=n_t, **kw))
        key = "max_abs_x" if kind in ("beating", "longitudinal") else "semi_major"
        val, err = rep["observables"][key], rep["errors"][key]
        digits = -math.log10(max(err, 1e-16) / abs(val))
        lead = complex(rep["floquet"]["leading"])
        rows.append([kind, f"{dF:g}", f"{G:g}", key, f"{val:.10g}", f"{err:.1e}", f"{digits:.1f}",
                     f"{lead.real:.6f}", rep["stability"], f"{t:.2f}"])
        summary.append(_row(f"orbit report '{kind}' at dF = {dF:g}, G = {G:g} (orbit, Floquet, "
                            f"check at N + 4, n_t + 8): CPU s / digits of {key}",
                            f"{t:.2f} s / {digits:.1f}"))
    return summary, _table(["kind", "dF", "G", "observable", "value", "error estimate", "digits",
                            "Re leading exponent", "stability", "CPU s"], rows)


def floquet_methods(dF=0.2, N=24, n_t=16):
    from fullmodel import orbits, periodic
    u, Om, F = periodic.rotating_seed(dF, N, 0.5)
    U, Omega = orbits.sample_rotating(u, Om, n_t)
    o = orbits.solve_orbit(N, n_t, F, 0.0, 0.5, U, Omega)
    hill, t_h = _cpu(lambda: orbits.floquet(o))
    frame, t_f = _cpu(lambda: orbits.rotating_floquet(N, F, 0.5, u, Om))
    a = hill.exponents[~hill.trivial]
    b = frame.exponents[~frame.trivial]
    # each of Hill's exponents against the nearest of the frame's (sorting would pair a
    # conjugate pair crosswise when their real parts differ in the last digits)
    diff = float(max(np.abs(b - z).min() for z in a)) if len(a) else float("nan")
    return (f"Whirling at dF = {dF:g}, N = {N}: the non-trivial exponents nearest 0 by Hill's method "
            f"(n_t = {n_t}, shift-invert Arnoldi, {t_h:.2f} CPU s) and by the rotating frame's dense "
            f"eigenvalues ({t_f:.2f} CPU s) differ by at most {diff:.1e}; exponents "
            + ", ".join(f"{z.real:.6f}{z.imag:+.6f}i" for z in a) + ".")


def one_branch(dF=0.1, G_max=8.0, N=24, n_t=16, max_points=120):
    from fullmodel import branches
    br, t = _cpu(lambda: branches.orbit_branch("longitudinal", dF, G_max, N, n_t, 0.5,
                                               max_points=max_points))
    return (f"Longitudinal beating at dF = {dF:g} from G = 0 (pseudo-arclength, Floquet at every "
            f"point, N = {N}, n_t = {n_t}): {len(br['points'])} points to G = "
            f"{br['points'][-1]['G']:.6g} in {t:.1f} CPU s ({t / len(br['points']):.2f} s per "
            f"point); stopped: {br['stopped']}.")


SMOKE = {"whirling_against_run": {"dF": 1.0, "N": 12, "t_end": 1.7, "eight": False}, "whirling_to_8_digits": {"N": 12},
         "work_precision": {"dFs": (0.2,), "n_ts": (8,), "N": 12, "ref": (12, 12)},
         "reports": {"cases": (("whirling", 0.2, 0.0), ("beating", 0.2, 0.0)), "N": 12, "n_t": 8,
                     "tol": 1.0},
         "floquet_methods": {"N": 12, "n_t": 8},
         "one_branch": {"G_max": 0.2, "N": 12, "n_t": 8, "max_points": 4}}


def _sized(fn):
    kw = SMOKE[fn.__name__] if config.smoke() else {}
    return lambda: fn(**kw)


def main():
    t0 = time.perf_counter()
    parts = ["# Full model: periodic orbits, Floquet multipliers, branches (bench/fullmodel_orbits.py)",
             "Generated by `python -m bench.fullmodel_orbits`; CPU times of one process (one BLAS "
             "thread), fresh caches where said."]
    rows_r, text_r = _sized(whirling_against_run)()
    rows_8 = _sized(whirling_to_8_digits)()
    parts.append("## Circular whirling: Newton against time stepping\n\n" + text_r)
    parts.append("## Work against error in time (planar beating)\n\n" + _sized(work_precision)())
    rows_k, text_k = _sized(reports)()
    parts.append("## Orbit reports of every kind\n\n" + text_k)
    parts.append("## Floquet exponents by two methods\n\n" + _sized(floquet_methods)())
    parts.append("## One branch\n\n" + _sized(one_branch)())
    parts.append(f"(whole benchmark: {time.perf_counter() - t0:.1f} s)")
    out = config.write("fullmodel_orbits", "\n\n".join(parts), rows_r + rows_8 + rows_k)
    print(f"bench: wrote {out} and its summary {out.with_suffix('.json').name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
