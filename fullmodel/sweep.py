"""Sweeps of full-model runs over (dF, G) on dask.distributed, resumable and loss-free.

Each run is an independent task.  The worker that finishes a run writes its record at once,
atomically (temporary file in the same directory, then os.replace), under a file name made of
the run's parameters and a key = sha256(parameters, code hash); the code hash is the sha256 of
the fullmodel source files.  Hence:
  - an interrupted sweep, or a lost worker, loses no finished run (it is already on disk);
  - a rerun computes only what is missing (a task whose record exists returns at once);
  - a change of the code changes every key, so stale results are never reused;
  - a task that the scheduler re-runs (its worker died after finishing but before the client
    collected the result) finds the record and does not compute again.
Every computation also appends one line to ``journal.log`` in the results folder (O_APPEND of a
short line is atomic), which is how a test counts that no run was computed twice.

A LocalCluster in this process (2 worker processes, 1 thread each) is the default; ``scheduler``
connects to an existing one instead.  Every worker, also one started apart (``dask worker``),
gets one BLAS thread (:class:`SingleThreadBLAS`, registered by the client); the sweep's own
workers ignore SIGINT, so a Ctrl-C is the client's one line (:func:`local_cluster`).  A task
never raises: a failed run comes back with its error, and the client prints one line per cause
(:func:`cause_lines`).

For the validity map a point may carry ``check`` (:func:`resolution_check`: N and the steps per
period raised until the plotted errors are stable to 10%) and, when its own start failed,
``continue_from`` (a start from the final state of a settled neighbour, :func:`restart_state`).
"""
from __future__ import annotations

import hashlib
import json
import math
import os
import socket
import sys
import time
import uuid
from pathlib import Path

import numpy as np

PACKAGE_DIR = Path(__file__).resolve().parent
DEFAULT_OUT = PACKAGE_DIR.parent / "generated" / "cache" / "fullmodel"


# ------------------------------------------------------------------------------ keys and records

def code_hash(modules=None) -> str:
    """sha256 of the fullmodel package's source files (names and contents, sorted by name);
    ``modules``: only these (names without .py)."""
    h = hashlib.sha256()
    files = sorted(PACKAGE_DIR.glob("*.py")) if modules is None else \
        sorted(PACKAGE_DIR / f"{m}.py" for m in modules)
    for p in files:
        h.update(p.name.encode())
        h.update(b"\0")
        h.update(p.read_bytes())
        h.update(b"\0")
    return h.hexdigest()


def canonical(params: dict) -> str:
    """Canonical JSON of a run's parameters (sorted keys, repr-exact floats)."""
    return json.dumps(params, sort_keys=True, separators=(",", ":"))


def run_key(params: dict, code: str) -> str:
    """Key of a run: sha256 of its canonical parameters and the code hash (first 20 hex digits)."""
    return hashlib.sha256((canonical(params) + "\0" + code).encode()).hexdigest()[:20]


def record_name(params: dict, code: str) -> str:
    """File name of a run's record: readable parameters plus the key."""
    return f"run_dF{params['dF']:.6g}_G{params['G']:.6g}_{run_key(params, code)}.json"


def failed_name(params: dict, code: str) -> str:
    """File name of the record of a run that failed (kept apart from the results)."""
    return "failed_" + record_name(params, code)


def origin(params: dict) -> dict:
    """The grid point a run stands for: without ``continue_from``, and a finer retry
    (``retry_of``) at its original steps per period."""
    p = {k: v for k, v in params.items() if k not in ("continue_from", "retry_of")}
    if "retry_of" in params:
        p["config"] = dict(p["config"], steps_per_period=params["retry_of"]["steps_per_period"])
    return p


def write_atomic(path: Path, text: str) -> None:
    """Write text to path atomically (temporary file in the same folder, then os.replace)."""
    import artifacts
    artifacts.atomic_write_text(path, text)


def journal(out_dir: Path, line: str) -> None:
    """Append one line to out_dir/journal.log (a single O_APPEND write)."""
    fd = os.open(out_dir / "journal.log", os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    try:
        os.write(fd, (line.rstrip("\n") + "\n").encode())
    finally:
        os.close(fd)


def compute_run(params: dict, out_dir=None) -> dict:
    """The computation of one point: runs.run with the parameters' RunConfig (JSON-ready).

    Two optional parts of ``params`` (both part of its key):
      - ``continue_from`` = {"dF", "G", "name"}: start from the final state of that run (its
        record file ``name`` in ``out_dir``), carried to this point's force and shear by
        :func:`restart_state`: continuation in (dF, G) for a point whose own start failed;
      - ``check`` = {"tol", "levels", "reference"}: the resolution check of
        :func:`resolution_check` (``reference``: the values the errors are measured against,
        the amplitude equation's, put there by the validation stage).
    The result gains ``start`` (how the run began), ``final_state`` (u at the end, the start of
    a continuation) and, with ``check``, ``resolution_check``.
    """
    from . import runs
    cfg = runs.RunConfig(**params.get("config", {}))
    dF, G = float(params["dF"]), float(params["G"])
    start_state, start = None, {"kind": cfg.start}
    src = params.get("continue_from")
    if src is not None:
        rec = json.loads((Path(out_dir) / src["name"]).read_text())
        u_prev = np.asarray(rec["result"]["final_state"], float)
        # the same threshold force as the source run: force - dF of its record
        force = rec["result"]["force"] - rec["result"]["dF"] + dF
        start_state = restart_state(u_prev, cfg.N, force, G, cfg.c)
        start = {"kind": "continuation", "from": {"dF": src["dF"], "G": src["G"]},
                 "from_start": rec["result"].get("start", {}).get("kind")}
    if "retry_of" in params:
        start["retry_of"] = params["retry_of"]
    result = runs.run(dF, G, cfg, keep_orbit=True, start_state=start_state)
    # a steady deflection answered from the eigenvalues has no orbit (and starts no continuation)
    orbit = result.pop("orbit", None)
    result["final_state"] = None if orbit is None else orbit["u_final"]
    result["start"] = start
    check = params.get("check")
    if check is not None:
        result["resolution_check"] = resolution_check(result, cfg, check)
    return result


def restart_state(u: np.ndarray, N: int, force: float, G: float, c: float):
    """(u0, ut0) at resolution N, force and shear G from a final state u of another run.

    The fields are carried to the new nodes by their Chebyshev interpolant (nothing changes when
    the resolution is the same), put on the algebraic constraints of the new (force, G)
    (``runs.project_consistent``), and ut0 solves the differential rows dR/du_t ut0 = -R(u0, 0)
    in least squares (R is linear in u_t; ut0 only seeds the first step's Jacobian and predictor).
    """
    from . import collocation, model, runs
    f = model.unpack(np.asarray(u, float))
    if f.shape[1] != N + 1:
        f = collocation.interpolate(f, collocation.nodes(N))
    u0 = runs.project_consistent(np.ascontiguousarray(f).reshape(-1), force, G, c)
    zero = np.zeros_like(u0)
    ut0 = np.linalg.lstsq(model.jacobian_ut(u0, c), -model.residual(u0, zero, force, G, c),
                          rcond=None)[0]
    return u0, ut0


#: resolution check of the map's runs: the plotted errors must agree to this fraction between
#: two successive levels, each raising N by 4 and the steps per period by 1.5 (the reference
#: they are errors against is the validation stage's: ``validation.sweep``)
CHECK = {"tol": 0.1, "levels": 3}


def _levels(N: int, steps: int, count: int):
    """The finer levels after (N, steps): N + 4k, steps 1.5^k (rounded up, at most 400)."""
    return [(N + 4 * k, min(400, int(math.ceil(steps * 1.5 ** k)))) for k in range(1, count + 1)]


def relative_errors(verdict: dict, reference: dict) -> dict:
    """Relative errors of the reference values against a run's: amplitude |a_ref - a| / a (a the
    semi-major axis of the tip ellipse), frequency |nu_ref - nu| / |nu|."""
    nan = float("nan")
    a, a_ref = verdict["semi_major"], reference.get("semi_major")
    nu, nu_ref = verdict["nu"], reference.get("nu")
    if a_ref is None or nu_ref is None:     # no reference state (its prediction undetermined)
        return {"amplitude": nan, "frequency": nan}
    rel_a = abs(a_ref - a) / a if a > 0 else (0.0 if a_ref == 0 else float("inf"))
    rel_nu = abs(nu_ref - nu) / abs(nu) if (a > 0 and nu != 0) else float("nan")
    return {"amplitude": rel_a, "frequency": rel_nu}


def _level_entry(result: dict, reference: dict) -> dict:
    v = result["verdict"]
    e = relative_errors(v, reference)
    cfg = result["config"]
    return {"N": cfg["N"], "steps_per_period": cfg["steps_per_period"], "state": v["state"],
            "settled": bool(v["settled"]), "semi_major": v["semi_major"], "nu": v["nu"],
            "amplitude": e["amplitude"], "frequency": e["frequency"],
            "t_final": result["t_final"], "cpu_s": result["cpu_s"]}


def resolution_check(result: dict, cfg, check: dict) -> dict:
    """Raise N and the steps per period until the plotted errors are stable to check["tol"].

    The errors are :func:`relative_errors` against ``check["reference"]`` ({"semi_major",
    "nu"}: the amplitude equation's values, which the validation stage computes and puts in the
    point's parameters; a check without one is refused).

    Only a settled, oscillating run has an error to plot; its finer levels start from the
    previous level's final state (:func:`restart_state`), since the verdict is the base run's
    and only the discretisation of the settled state is in question.  An error counts as stable
    when two successive levels, both settled in the base run's state, give relative errors e, e'
    with |e' - e| <= tol |e'|; the map plots the last level's errors.
    Returns {"tol", "levels": [base, finer...], "stable": {"amplitude": bool, "frequency": bool},
    "reason"}.
    """
    from dataclasses import replace

    from . import runs
    tol = float(check["tol"])
    reference = check.get("reference")
    if reference is None:
        raise ValueError("the resolution check measures errors against a reference (the "
                         "amplitude equation's semi-major axis and nu): python -m validation "
                         "sweep puts it in the parameters")
    levels = [_level_entry(result, reference)]
    out = {"tol": tol, "levels": levels, "stable": {"amplitude": False, "frequency": False}}
    v = result["verdict"]
    if not v["settled"] or v["state"] in ("steady deflection", "undetermined"):
        out["reason"] = "no error to check (not a settled oscillation)"
        return out
    u, dF, G = result["final_state"], result["dF"], result["G"]
    for N, steps in _levels(cfg.N, cfg.steps_per_period, int(check["levels"])):
        fine_cfg = replace(cfg, N=N, steps_per_period=steps)
        fine = runs.run(dF, G, fine_cfg, keep_orbit=True,
                        start_state=restart_state(u, N, result["force"], G, cfg.c))
        u = fine.pop("orbit")["u_final"]
        prev, cur = levels[-1], _level_entry(fine, reference)
        levels.append(cur)
        if not cur["settled"] or cur["state"] != v["state"]:
            out["reason"] = (f"level N = {N}, {steps} steps/period: {cur['state']}"
                             f"{'' if cur['settled'] else ' (not settled)'}, "
                             f"base run: {v['state']}")
            out["stable"] = {"amplitude": False, "frequency": False}
            return out
        for key in ("amplitude", "frequency"):
            e0, e1 = prev[key], cur[key]
            out["stable"][key] = bool(math.isfinite(e0) and math.isfinite(e1)
                                      and abs(e1 - e0) <= tol * abs(e1))
        if all(out["stable"].values()):
            out["reason"] = f"stable to {tol:g} between the last two levels"
            return out
    out["reason"] = (f"not stable to {tol:g} after {len(levels) - 1} finer levels: "
                     + ", ".join(k for k, ok in out["stable"].items() if not ok))
    return out


#: errors of a run's own computation: deterministic, so recorded as failed and not retried
NUMERICAL_ERRORS = (ArithmeticError, RuntimeError, ValueError, np.linalg.LinAlgError)


def blas_threads() -> int:
    """The largest thread count of the BLAS libraries loaded in this process (threadpoolctl)."""
    from threadpoolctl import threadpool_info
    return max([d["num_threads"] for d in threadpool_info() if d["user_api"] == "blas"],
               default=1)


def limit_blas(n: int = 1) -> int:
    """Set every loaded BLAS library (numpy's and scipy's, which the runs use) to n threads;
    returns :func:`blas_threads` after.

    An environment variable reaches a BLAS library only before the library is loaded, and a
    worker has loaded numpy (through distributed) before any plugin runs; so the limit is set in
    the loaded libraries themselves (threadpoolctl), after loading scipy.linalg.
    """
    import scipy.linalg  # noqa: F401  (load scipy's BLAS, so that the limit reaches it)
    from threadpoolctl import threadpool_limits
    threadpool_limits(limits=int(n), user_api="blas")
    return blas_threads()


def task(params: dict, out_dir: str, code: str, compute=None) -> dict:
    """Run one point unless its record exists; write the record atomically; return a summary.

    Executed on a worker.  ``compute`` (default :func:`compute_run`) maps (params, out_dir) ->
    result dict.  Returns {"name", "computed", "seconds", "failed", "error"}.  The task never
    raises (so a worker logs no traceback): a run whose computation raises one of
    :data:`NUMERICAL_ERRORS` is written as ``failed_<name>`` with the error and not retried by a
    rerun (it is deterministic); any other exception (a missing file, an import error) is only
    reported, so a rerun tries again once the cause is fixed.
    """
    out = Path(out_dir)
    name = record_name(params, code)
    path = out / name
    failed = out / failed_name(params, code)
    base = {"name": name, "dF": params["dF"], "G": params["G"], "computed": False,
            "seconds": 0.0, "failed": False, "error": None}
    if path.exists() or failed.exists():
        return dict(base, failed=failed.exists(), error=_failed_error(failed))
    compute = compute or compute_run
    token = uuid.uuid4().hex
    t0 = time.perf_counter()
    try:
        record = {"params": params, "key": run_key(params, code), "code_hash": code,
                  "computation": token, "host": socket.gethostname(), "pid": os.getpid(),
                  "blas_threads": blas_threads()}
        try:
            result = compute(params, out_dir)
        except NUMERICAL_ERRORS as exc:
            # a run that fails (e.g. Newton far outside the weakly nonlinear range) is recorded
            # as such, apart from the results, and not retried by a rerun: it is deterministic
            error = _one_line(exc)
            record.update(seconds=time.perf_counter() - t0, error=error)
            write_atomic(failed, json.dumps(record) + "\n")
            journal(out, f"{name} {token} {os.getpid()} failed")
            return dict(base, computed=True, seconds=record["seconds"], failed=True, error=error)
        seconds = time.perf_counter() - t0
        from .runs import jsonable
        record.update(seconds=seconds, result=result)
        write_atomic(path, json.dumps(jsonable(record)) + "\n")
        journal(out, f"{name} {token} {os.getpid()} {seconds:.3f}")
    except Exception as exc:     # noqa: BLE001  (reported to the client as the run's cause)
        return dict(base, seconds=time.perf_counter() - t0, failed=True, error=_one_line(exc),
                    recorded=False)
    return dict(base, computed=True, seconds=seconds)


def _one_line(exc: BaseException) -> str:
    return " ".join(f"{type(exc).__name__}: {exc}".split())


def _failed_error(path: Path):
    try:
        return json.loads(path.read_text()).get("error")
    except (OSError, ValueError):
        return None


def load_records(out_dir, code: str | None = None, unique: bool = True,
                 failed: bool = False) -> list:
    """Run records in out_dir: of the given code hash, or (code None) of any, and then with
    ``unique`` only the newest record (by modification time) of each parameter point; with
    ``failed`` the records of the failed runs (``failed_*.json``: params and error) instead."""
    found = {}
    for p in sorted(Path(out_dir).glob("failed_run_*.json" if failed else "run_*.json")):
        try:
            rec = json.loads(p.read_text())
        except (OSError, json.JSONDecodeError):
            continue
        if code is not None and rec.get("code_hash") != code:
            continue
        key = canonical(rec["params"]) if unique else str(p)
        mtime = p.stat().st_mtime
        if key not in found or mtime > found[key][0]:
            found[key] = (mtime, rec)
    return [rec for _, rec in found.values()]


# ------------------------------------------------------------------------------------ the grid

#: 'a:b:n' -> n equally spaced values from a to b (inclusive); 'a,b,c' -> that list (the
#: command-line kit's parser, so the sweep reads a range exactly as the options do)
from clikit.types import parse_range  # noqa: E402


def grid(dFs, Gs, config: dict | None = None) -> list:
    """Parameter dicts of the runs of a sweep (dF outer, G inner), rounded to 12 digits so that
    the same point typed two ways has one key."""
    config = dict(config or {})
    return [{"dF": round(float(d), 12), "G": round(float(g), 12), "config": config}
            for d in dFs for g in Gs]


# ------------------------------------------------------------------------------------ running

class Progress:
    """Progress on stderr: a rewritten line when stderr is a terminal, and a final summary."""

    def __init__(self, total: int, stream=None):
        self.total = total
        self.stream = stream or sys.stderr
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.done = 0
        self.t0 = time.perf_counter()

    def update(self):
        self.done += 1
        if self.tty:
            el = time.perf_counter() - self.t0
            left = self.total - self.done
            eta = el / self.done * left if self.done else float("nan")
            self.stream.write(f"\rfullmodel sweep: {self.done}/{self.total} done, {left} left, "
                              f"~{eta:.0f} s to go   ")
            self.stream.flush()

    def finish(self, present: int, computed: int, skipped: int, failed: int = 0,
               causes: dict | None = None):
        """The summary line, then one line per cause of failure (:func:`failure_causes`)."""
        el = time.perf_counter() - self.t0
        if self.tty:
            self.stream.write("\n")
        extra = f", {failed} without a result" if failed else ""
        self.stream.write(f"fullmodel sweep: {present}/{self.total} runs present "
                          f"({computed} computed now, {skipped} recorded before{extra}) "
                          f"in {el:.1f} s\n")
        for line in cause_lines(causes or {}):
            self.stream.write(line + "\n")
        self.stream.flush()


def _cause_key(error: str) -> str:
    """An error message with its numbers blanked: runs failing for one reason share a key."""
    import re
    return re.sub(r"[-+]?\d+(\.\d*)?([eE][-+]?\d+)?", "#", error or "unknown error")


def failure_causes(failures) -> dict:
    """{cause key: {"error": first message, "points": [(dF, G), ...], "recorded": bool}}."""
    causes = {}
    for f in failures:
        c = causes.setdefault(_cause_key(f["error"]), {"error": f["error"] or "unknown error",
                                                        "points": [],
                                                        "recorded": f.get("recorded", True)})
        c["points"].append((f["dF"], f["G"]))
    return causes


def cause_lines(causes: dict) -> list:
    """One line per cause: how many runs, where, the error, and whether a rerun retries."""
    lines = []
    for c in causes.values():
        pts = sorted(c["points"])
        where = "; ".join(f"dF = {d:g}, G = {g:g}" for d, g in pts[:4])
        if len(pts) > 4:
            where += f"; ... ({len(pts) - 4} more)"
        what = ("recorded as failed_*.json, not retried" if c["recorded"]
                else "not recorded, a rerun retries")
        lines.append(f"fullmodel sweep: {len(pts)} run{'s' * (len(pts) != 1)} failed "
                     f"({where}): {c['error']} [{what}]")
    return lines


BLAS_ENV = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def worker_env() -> dict:
    """Environment for worker processes: one BLAS thread (the matrices are small)."""
    return {v: "1" for v in BLAS_ENV}


try:
    from distributed.diagnostics.plugin import WorkerPlugin as _WorkerPlugin
except ImportError:       # pragma: no cover  (distributed is a dependency; keeps import light)
    _WorkerPlugin = object


class SingleThreadBLAS(_WorkerPlugin):
    """Worker plugin: one BLAS thread in every worker, also in one started apart (``dask worker``,
    which the built-in cluster's environment never reaches): :func:`limit_blas` (1), and the
    environment variables for what the worker loads or starts later.  One run per core with
    1-thread LU on 150-250 unknowns beats threads sharing a run: the matrices are too small.
    """
    name = "fullmodel-single-thread-blas"

    def setup(self, worker=None):
        os.environ.update(worker_env())
        limit_blas(1)


def _quiet_logs(level=None):
    import logging
    for name in ("distributed", "tornado", "asyncio"):
        logging.getLogger(name).setLevel(level or logging.CRITICAL)


class IgnoreInterrupt(_WorkerPlugin):
    """Worker plugin for the sweep's own LocalCluster: SIGINT ignored in the worker process.

    A Ctrl-C at the terminal reaches every process of the foreground group; the sweep (the
    client) closes the cluster itself, so a worker that also took it would only print its
    KeyboardInterrupt traceback.  Not registered on a scheduler given by address: those workers
    are the user's, and a Ctrl-C in their own terminal must stop them.
    """
    name = "fullmodel-ignore-interrupt"

    def setup(self, worker=None):
        import signal
        import threading
        if threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGINT, signal.SIG_IGN)


def local_cluster(n_workers: int = 2):
    """LocalCluster of n_workers processes with one thread each (dashboard on a free port).

    The workers ignore SIGINT from birth: it is ignored in this process while the cluster starts
    them, and an ignored signal stays ignored in a spawned Python process (which installs its
    KeyboardInterrupt handler, and asyncio its own, only over the default disposition).  A worker
    the nanny restarts later gets the :class:`IgnoreInterrupt` plugin from the sweep.  (A Ctrl-C
    during the second or two of the start is therefore lost.)  Logs are kept to errors: warnings
    about cancelled tasks and killed workers at a lost worker are expected here and would bury
    the sweep's one-line messages.
    """
    import logging
    import signal
    import threading

    from distributed import LocalCluster
    main = threading.current_thread() is threading.main_thread()
    old = signal.signal(signal.SIGINT, signal.SIG_IGN) if main else None
    try:
        return LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                            dashboard_address=":0", env=worker_env(),
                            silence_logs=logging.ERROR)
    finally:
        if main:
            signal.signal(signal.SIGINT, old)


class SweepError(Exception):
    """The sweep could not run at all (results folder or scheduler unusable): one line."""


def _same_setup(p: dict, q: dict) -> bool:
    """Two points computed alike but for their start (config without "start", same check)."""
    def strip(c):
        return {k: v for k, v in c.items() if k != "start"}
    return (strip(p.get("config", {})) == strip(q.get("config", {}))
            and p.get("check") == q.get("check"))


def _neighbour(point: dict, settled: list):
    """The settled run (a record) to continue a failed point from: computed alike
    (:func:`_same_setup`), same G and nearest dF (the smaller one first), else same dF and
    nearest G; None if there is none."""
    d, g = point["dF"], point["G"]
    cands = [r for r in settled if _same_setup(r["params"], point)]
    same_G = sorted(((abs(r["params"]["dF"] - d), r["params"]["dF"] > d), i)
                    for i, r in enumerate(cands)
                    if r["params"]["G"] == g and r["params"]["dF"] != d)
    same_dF = sorted(((abs(r["params"]["G"] - g), r["params"]["G"] > g), i)
                     for i, r in enumerate(cands)
                     if r["params"]["dF"] == d and r["params"]["G"] != g)
    for order in (same_G, same_dF):
        if order:
            return cands[order[0][1]]
    return None


def sweep(params_list: list, out_dir=None, *, scheduler: str | None = None, client=None,
          n_workers: int = 2, compute=None, on_result=None, stream=None,
          connect_timeout: float = 10.0, continue_failed: bool = False,
          code: str | None = None) -> dict:
    """Run every parameter point not yet recorded in out_dir; return a summary dict.

    ``code``: the code hash the records are keyed on (default :func:`code_hash`, every source
    file of the package; a computation that depends on fewer modules passes theirs).

    ``client`` (an existing distributed.Client) wins over ``scheduler`` (an address), which wins
    over a new in-process LocalCluster of ``n_workers``.  Every worker gets the
    :class:`SingleThreadBLAS` plugin.  ``on_result(summary, client)`` is called in the client as
    each task finishes (the tests kill a worker from there).  Points whose record exists are
    skipped in the client already, so a complete rerun submits nothing.

    ``continue_failed``: after the first pass, a point whose run failed is run again from the
    final state of its nearest settled neighbour (:func:`_neighbour`; params gain
    ``continue_from``) and, unless the run was refused (``Unanswerable``: a neutral steady state
    or a t_end too short, which no step cures), from its own start at 1.5 times the steps per
    period (params gain ``retry_of``).  Failures are summarised one line per cause
    (:func:`cause_lines`); the summary's ``failures`` lists them.  Raises :class:`SweepError`
    when the folder or the scheduler cannot be used.
    """
    from distributed import Client, as_completed

    out = Path(out_dir) if out_dir is not None else DEFAULT_OUT
    code = code_hash() if code is None else code

    def recorded(p):
        return (out / record_name(p, code)).exists() or (out / failed_name(p, code)).exists()

    todo = [p for p in params_list if not recorded(p)]
    progress = Progress(len(params_list), stream)
    for _ in range(len(params_list) - len(todo)):
        progress.update()
    own_cluster = own_client = None
    t0 = time.perf_counter()
    computed = 0
    transient = {}          # record name -> failure not recorded on disk (a rerun retries it)
    derived = []            # continuations and finer retries of failed points
    continued = finer = 0

    def connect():
        nonlocal client, own_client, own_cluster
        if client is None:
            if scheduler is not None:
                try:
                    own_client = client = Client(scheduler, timeout=connect_timeout)
                except (OSError, TimeoutError, ValueError, TypeError) as exc:
                    raise SweepError(f"cannot reach the scheduler at {scheduler}: "
                                     f"{_one_line(exc)}") from None
            else:
                own_cluster = local_cluster(n_workers)
                own_client = client = Client(own_cluster)
        client.register_plugin(SingleThreadBLAS())
        if own_cluster is not None:
            client.register_plugin(IgnoreInterrupt())

    def run_all(points):
        nonlocal computed
        # pure=False: two identical points must not be merged by dask's key hashing
        # no retries: a task's own failure is recorded by the task; a lost worker's tasks are
        # rescheduled by the scheduler anyway
        futures = {client.submit(task, p, str(out), code, compute, pure=False): p for p in points}
        for fut in as_completed(list(futures)):
            try:
                res = fut.result()
            except Exception as exc:     # noqa: BLE001  (e.g. KilledWorker: the task never ran)
                p = futures[fut]
                res = {"name": record_name(p, code), "dF": p["dF"], "G": p["G"],
                       "computed": False, "failed": True, "error": _one_line(exc),
                       "recorded": False}
            computed += bool(res["computed"])
            if res.get("failed") and res.get("recorded") is False:
                transient[res["name"]] = res
            if on_result is not None:
                on_result(res, client)
            yield res

    try:
        if todo:
            try:
                # the folder is made only once there is something to run
                out.mkdir(parents=True, exist_ok=True)
            except OSError as exc:
                raise SweepError(f"cannot use the results folder {out}: "
                                 f"{exc.strerror or exc}") from None
            connect()
            for res in run_all(todo):
                progress.update()
        if continue_failed and out.is_dir():
            settled = [r for r in load_records(out, code)
                       if r["result"]["verdict"]["settled"] and origin(r["params"]) == r["params"]
                       and r["result"].get("final_state") is not None]
            wanted = {canonical(p) for p in params_list}
            again = []
            for f in load_records(out, code, failed=True):
                p = f["params"]
                if canonical(p) not in wanted:
                    continue
                src = _neighbour(p, settled)
                if src is not None:
                    q = dict(p, continue_from={"dF": src["params"]["dF"], "G": src["params"]["G"],
                                               "name": record_name(src["params"], code)})
                    derived.append(q)
                    continued += 1
                if not str(f.get("error")).startswith("Unanswerable"):
                    # a step that Newton cannot take (the amplitude grows fast far from onset)
                    # is a matter of the step: the same start at 1.5 times the steps per period
                    spp = p["config"]["steps_per_period"]
                    q = dict(p, config=dict(p["config"],
                                            steps_per_period=min(400, math.ceil(1.5 * spp))),
                             retry_of={"steps_per_period": spp})
                    derived.append(q)
                    finer += 1
            again = [q for q in derived if not recorded(q)]
            if again:
                connect()
                for _ in run_all(again):
                    pass
    except KeyboardInterrupt:
        _quiet_logs()        # the cancelled tasks and closing comms would each log a line
        raise
    finally:
        if own_client is not None:
            own_client.close()
        if own_cluster is not None:
            own_cluster.close()
    # a point counts as present when its own run, its finer retry or its continuation has one
    by_origin = {}
    for q in derived:
        by_origin.setdefault(canonical(origin(q)), []).append(q)
    present = failed = 0
    failures = []
    for p in params_list:
        tried = [p] + by_origin.get(canonical(p), [])
        if any((out / record_name(q, code)).exists() for q in tried):
            present += 1
            continue
        failed += 1
        for r in tried:
            path = out / failed_name(r, code)
            if path.exists():
                failures.append({"dF": p["dF"], "G": p["G"], "error": _failed_error(path),
                                 "recorded": True})
                break
            if record_name(r, code) in transient:
                failures.append(dict(transient[record_name(r, code)], recorded=False))
                break
        else:
            failures.append({"dF": p["dF"], "G": p["G"], "error": "no result", "recorded": False})
    causes = failure_causes(failures)
    progress.finish(present, computed, len(params_list) - len(todo), failed, causes)
    return {"out_dir": str(out), "code_hash": code, "total": len(params_list),
            "present": present, "failed": failed, "computed": computed,
            "skipped": len(params_list) - len(todo), "seconds": time.perf_counter() - t0,
            "continued": continued, "retried_finer": finer,
            "failures": [{"dF": d, "G": g, "error": c["error"], "recorded": c["recorded"]}
                         for c in causes.values() for d, g in c["points"]]}
