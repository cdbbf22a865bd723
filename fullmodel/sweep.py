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
connects to an existing one instead.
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

def code_hash() -> str:
    """sha256 of the fullmodel package's source files (names and contents, sorted by name)."""
    h = hashlib.sha256()
    for p in sorted(PACKAGE_DIR.glob("*.py")):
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


def compute_run(params: dict) -> dict:
    """The computation of one run: runs.run with the parameters' RunConfig (JSON-ready)."""
    from . import runs
    cfg = runs.RunConfig(**params.get("config", {}))
    return runs.run(float(params["dF"]), float(params["G"]), cfg)


def task(params: dict, out_dir: str, code: str, compute=None) -> dict:
    """Run one point unless its record exists; write the record atomically; return a summary.

    Executed on a worker.  ``compute`` (default :func:`compute_run`) maps params -> result dict.
    Returns {"name", "computed": bool, "seconds", "failed": bool}; a run whose computation
    raises is written as ``failed_<name>`` with the error (and is not retried by a rerun).
    """
    out = Path(out_dir)
    name = record_name(params, code)
    path = out / name
    failed = out / failed_name(params, code)
    if path.exists() or failed.exists():
        return {"name": name, "computed": False, "seconds": 0.0, "failed": failed.exists()}
    compute = compute or compute_run
    token = uuid.uuid4().hex
    t0 = time.perf_counter()
    record = {"params": params, "key": run_key(params, code), "code_hash": code,
              "computation": token, "host": socket.gethostname(), "pid": os.getpid()}
    try:
        result = compute(params)
    except (ArithmeticError, RuntimeError, ValueError, np.linalg.LinAlgError) as exc:
        # a run that fails (e.g. Newton far outside the weakly nonlinear range) is recorded as
        # such, apart from the results, and not retried by a rerun: it is deterministic
        record.update(seconds=time.perf_counter() - t0, error=f"{type(exc).__name__}: {exc}")
        write_atomic(failed, json.dumps(record) + "\n")
        journal(out, f"{name} {token} {os.getpid()} failed")
        return {"name": name, "computed": True, "seconds": record["seconds"], "failed": True}
    seconds = time.perf_counter() - t0
    from .runs import jsonable
    record.update(seconds=seconds, result=result)
    write_atomic(path, json.dumps(jsonable(record)) + "\n")
    journal(out, f"{name} {token} {os.getpid()} {seconds:.3f}")
    return {"name": name, "computed": True, "seconds": seconds, "failed": False}


def load_records(out_dir, code: str | None = None, unique: bool = True) -> list:
    """Run records in out_dir: of the given code hash, or (code None) of any, and then with
    ``unique`` only the newest record (by modification time) of each parameter point."""
    found = {}
    for p in sorted(Path(out_dir).glob("run_*.json")):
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

def parse_range(text: str) -> list:
    """'a:b:n' -> n equally spaced values from a to b (inclusive); 'a,b,c' -> that list."""
    text = text.strip()
    if ":" in text:
        parts = text.split(":")
        if len(parts) != 3:
            raise ValueError(f"range must be START:STOP:COUNT, got {text!r}")
        a, b, n = float(parts[0]), float(parts[1]), parts[2]
        try:
            n = int(n)
        except ValueError:
            raise ValueError(f"COUNT must be an integer, got {parts[2]!r}") from None
        if n < 1:
            raise ValueError(f"COUNT must be >= 1, got {n}")
        if not (math.isfinite(a) and math.isfinite(b)):
            raise ValueError(f"range ends must be finite, got {text!r}")
        return [a] if n == 1 else [a + (b - a) * k / (n - 1) for k in range(n)]
    vals = [float(p) for p in text.split(",") if p.strip()]
    if not vals or not all(math.isfinite(v) for v in vals):
        raise ValueError(f"not a list of finite numbers: {text!r}")
    return vals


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
        self.computed = 0
        self.t0 = time.perf_counter()

    def update(self, computed: bool):
        self.done += 1
        self.computed += bool(computed)
        if self.tty:
            el = time.perf_counter() - self.t0
            left = self.total - self.done
            eta = el / self.done * left if self.done else float("nan")
            self.stream.write(f"\rfullmodel sweep: {self.done}/{self.total} done, {left} left, "
                              f"~{eta:.0f} s to go   ")
            self.stream.flush()

    def finish(self, failed: int = 0):
        el = time.perf_counter() - self.t0
        if self.tty:
            self.stream.write("\n")
        extra = f", {failed} failed (see failed_*.json)" if failed else ""
        self.stream.write(f"fullmodel sweep: {self.done - failed}/{self.total} runs present "
                          f"({self.computed} computed, {self.done - self.computed} already done"
                          f"{extra}) in {el:.1f} s\n")
        self.stream.flush()


def worker_env() -> dict:
    """Environment for worker processes: one BLAS thread (the matrices are small)."""
    return {v: "1" for v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")}


def local_cluster(n_workers: int = 2):
    """LocalCluster of n_workers processes with one thread each (dashboard on a free port).

    Its logs are kept to errors: warnings about cancelled tasks and killed workers at Ctrl-C or
    at a lost worker are expected here and would bury the sweep's own one-line messages.
    """
    import logging

    from distributed import LocalCluster
    return LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                        dashboard_address=":0", env=worker_env(), silence_logs=logging.ERROR)


def sweep(params_list: list, out_dir=None, *, scheduler: str | None = None, client=None,
          n_workers: int = 2, compute=None, on_result=None, stream=None,
          connect_timeout: float = 10.0) -> dict:
    """Run every parameter point not yet recorded in out_dir; return a summary dict.

    ``client`` (an existing distributed.Client) wins over ``scheduler`` (an address), which wins
    over a new in-process LocalCluster of ``n_workers``.  ``on_result(summary, client)`` is called
    in the client as each task finishes (the tests kill a worker from there).  Points whose
    record exists are skipped in the client already, so a complete rerun submits nothing.
    """
    from distributed import Client, as_completed

    out = Path(out_dir) if out_dir is not None else DEFAULT_OUT
    code = code_hash()
    todo = [p for p in params_list if not (out / record_name(p, code)).exists()
            and not (out / failed_name(p, code)).exists()]
    progress = Progress(len(params_list), stream)
    for _ in range(len(params_list) - len(todo)):
        progress.update(False)
    own_cluster = None
    own_client = None
    t0 = time.perf_counter()
    computed = 0
    try:
        if todo:
            if client is None:
                if scheduler is not None:
                    own_client = client = Client(scheduler, timeout=connect_timeout)
                else:
                    own_cluster = local_cluster(n_workers)
                    own_client = client = Client(own_cluster)
            # the folder is made only once there is something to run and somewhere to run it
            out.mkdir(parents=True, exist_ok=True)
            # pure=False: two identical points must not be merged by dask's key hashing
            # no retries: a task's own failure is recorded by the task; a lost worker's tasks are
            # rescheduled by the scheduler anyway
            futures = [client.submit(task, p, str(out), code, compute, pure=False)
                       for p in todo]
            for fut in as_completed(futures):
                res = fut.result()
                computed += bool(res["computed"])
                progress.update(res["computed"])
                if on_result is not None:
                    on_result(res, client)
    finally:
        if own_client is not None:
            own_client.close()
        if own_cluster is not None:
            own_cluster.close()
    present = sum((out / record_name(p, code)).exists() for p in params_list)
    failed = sum((out / failed_name(p, code)).exists() for p in params_list)
    progress.finish(failed)
    return {"out_dir": str(out), "code_hash": code, "total": len(params_list),
            "present": present, "failed": failed, "computed": computed,
            "skipped": len(params_list) - len(todo), "seconds": time.perf_counter() - t0}
