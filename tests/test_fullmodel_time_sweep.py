"""The sweep on a real LocalCluster of 2 worker processes: a worker killed mid-sweep loses no run,
no run is computed twice (counted from the journal every computation appends to), and a second
call computes nothing."""
import json
import os
import signal

import pytest

import distributed  # noqa: F401  (a declared dependency: the sweep test is never skipped)

from fullmodel import sweep  # noqa: E402

TINY = dict(N=12, steps_per_period=8, t_end=0.3, window_periods=2)


def test_sweep_survives_a_killed_worker_and_reruns_nothing(tmp_path):
    # closed-form predictions (beating, steady, circular whirling): cheap starts
    params = sweep.grid([0.1, 0.2], [0.0, 5.0, 7.0], TINY)
    cluster = sweep.local_cluster(2)
    client = distributed.Client(cluster)
    killed = []

    def kill_a_busy_worker(result, client):
        if killed:
            return
        busy = [w for w, tasks in client.processing().items() if tasks]
        if not busy:
            return
        pids = client.run(os.getpid, workers=[busy[0]])
        pid = pids[busy[0]]
        os.kill(pid, signal.SIGKILL)
        killed.append(pid)

    try:
        summary = sweep.sweep(params, tmp_path, client=client, on_result=kill_a_busy_worker)
        assert killed, "no worker was busy when the first result came back"
        assert summary["present"] == summary["total"] == len(params)
        records = sweep.load_records(tmp_path, summary["code_hash"])
        assert len(records) == len(params)
        assert {(r["params"]["dF"], r["params"]["G"]) for r in records} == \
            {(p["dF"], p["G"]) for p in params}
        for r in records:
            assert r["result"]["verdict"]["state"]         # a verdict, possibly "undetermined"
        # every computation appended one journal line: each run exactly once
        names = [ln.split()[0] for ln in (tmp_path / "journal.log").read_text().splitlines()]
        assert sorted(names) == sorted({sweep.record_name(p, summary["code_hash"]) for p in params})
        # no temporary files left behind
        assert not list(tmp_path.glob(".*.tmp"))

        again = sweep.sweep(params, tmp_path, client=client)
        assert again["computed"] == 0 and again["skipped"] == len(params)
        assert len((tmp_path / "journal.log").read_text().splitlines()) == len(params)
    finally:
        client.close()
        cluster.close()


def test_record_keys_depend_on_parameters_and_code():
    p = sweep.grid([0.1], [1.0], TINY)[0]
    q = dict(p, G=2.0)
    assert sweep.run_key(p, "a") != sweep.run_key(q, "a")
    assert sweep.run_key(p, "a") != sweep.run_key(p, "b")
    assert sweep.run_key(p, "a") == sweep.run_key(json.loads(json.dumps(p)), "a")
    assert sweep.parse_range("0:1:3") == [0.0, 0.5, 1.0]
    with pytest.raises(ValueError):
        sweep.parse_range("0:1")


def test_progress_line_on_a_terminal_and_summary_always():
    import io

    class Tty(io.StringIO):
        def isatty(self):
            return True
    for stream, tty in ((Tty(), True), (io.StringIO(), False)):
        p = sweep.Progress(3, stream)
        p.update(True)
        p.update(False)
        p.update(True)
        p.finish()
        text = stream.getvalue()
        assert ("done, 0 left" in text) == tty
        assert text.rstrip().splitlines()[-1].startswith("fullmodel sweep: 3/3 runs present")
