"""Branches in G (fullmodel.branches) and the subcommands orbit / continue (fullmodel.cli_orbit).

* the steady branch's Hopf point G_par is where the exact Hopf curve F_par(G) of
  ``thresholds.hopf_curve`` (continuation in F, another method) passes the branch's force;
* pseudo-arclength points are orbits (natural continuation to the same G gives the same orbit);
* the located branch point of the transverse branch is where the exponent vanishes, and it
  moves by less than its error estimate between resolutions;
* ``continue`` runs its branches as dask tasks on a LocalCluster and reuses their records;
  bad input is one line and exit 2.
"""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from fullmodel import branches, orbits, periodic
from fullmodel.stability import threshold_G0
from fullmodel.thresholds import hopf_curve

N, NT, C = 16, 12, 0.5


def test_steady_hopf_points_against_the_hopf_curve():
    dF = 0.1
    st = branches.steady_branch(dF, 8.0, N=N, c=C, n=9, N_check=N + 4)
    g_par = st["hopf"]["G_par"]["G"]
    assert st["hopf"]["G_par"]["error"] < 1e-4          # N = 16 against 20 (N = 24: 1e-10)
    assert 0 < g_par < st["hopf"]["G_perp"]["G"] < 8.0      # xi_perp < xi_par (paper eq. thresholds)
    Fc = threshold_G0(N, C)[0]
    curve = hopf_curve("in", [g_par], c=C, N=N)
    assert abs(curve["F"][-1] - (Fc + dF)) < 1e-8
    stab = [p["stability"] for p in st["points"]]
    assert stab[0] == "unstable" and stab[-1] == "stable"


def test_arclength_points_are_orbits():
    br = branches.orbit_branch("longitudinal", 0.1, 1.0, N=N, n_t=NT, c=C, locate=False)
    Gs = [p["G"] for p in br["points"]]
    assert Gs[-1] >= 1.0 and np.all(np.diff(Gs) > 0)
    last = br["points"][-1]
    o = periodic.orbit_at("longitudinal", 0.1, last["G"], N=N, n_t=NT, c=C)
    assert abs(orbits.tip_observables(o)["semi_major"] - last["semi_major"]) < 1e-9
    # the paper's verdict: unstable in space, stable within the xz plane
    assert all(p["stability"] == "unstable" and p["stability_in_plane"] == "stable"
               for p in br["points"][1:])


@pytest.fixture(scope="module")
def near_G_W():
    """Two transverse orbits bracketing the full model's G_W at dF = 0.1 (N = 16, n_t = 12)."""
    o1 = periodic.orbit_at("transverse", 0.1, 3.7, N=N, n_t=NT, c=C)
    o2 = periodic.orbit_at("transverse", 0.1, 3.9, N=N, n_t=NT, c=C, start=o1)
    return o1, o2


def test_branch_point_is_where_the_exponent_vanishes(near_G_W):
    o1, o2 = near_G_W
    f1 = orbits.floquet(o1).leading
    f2 = orbits.floquet(o2).leading
    assert f1.real > 0 > f2.real and abs(f1.imag) < 1e-8     # a real exponent crosses 0
    g, o, mu = branches.crossing_G("transverse", o1, o2)
    assert 3.7 < g < 3.9
    assert abs(mu.real) < 2e-3          # the sampled orbit nearest the crossing
    # a third stage moves the root by less than the second stage's interpolation error
    g3, _, _ = branches.crossing_G("transverse", o1, o2, stages=3)
    assert abs(g3 - g) < 1e-7


def test_branch_records_are_keyed_on_every_module_they_run():
    """MODULES (the records' code hash) covers every fullmodel module a branch computation
    imports, lazily imported ones included: a change there must invalidate the records."""
    code = ("import sys\n"
            "from fullmodel import branches\n"
            "branches.compute_branch({'branch': 'longitudinal', 'dF': 0.2, 'G': 0.2, 'N': 12, "
            "'n_t': 8, 'c': 0.5})\n"
            "branches.compute_branch({'branch': 'steady', 'dF': 0.2, 'G': 0.2, 'N': 12, "
            "'n_t': 8, 'c': 0.5})\n"
            "print(' '.join(sorted(m.split('.')[1] for m in sys.modules "
            "if m.startswith('fullmodel.'))))\n")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    used = set(p.stdout.split())
    assert "orbits" in used and used <= set(branches.MODULES), used - set(branches.MODULES)


def _cli(*args, **kw):
    return subprocess.run([sys.executable, "-m", "fullmodel", *args], capture_output=True,
                          text=True, **kw)


@pytest.mark.parametrize("args, message", [
    (["orbit", "--dF", "0.1", "--G", "1", "--kind", "whirling"], "G = 0 state"),
    (["orbit", "--dF", "0.1", "--G", "0", "--kind", "transverse"], "needs G > 0"),
    (["orbit", "--dF", "0.1", "--kind", "spiral"], "kind must be one of"),
    (["orbit", "--dF", "0", "--kind", "beating"], "must be > 0"),
    (["orbit", "--dF", "0.1", "--kind", "beating", "--nt", "7"], "even integer"),
    (["continue", "--dF", "0.1", "--G", "1:8"], "start at G = 0"),
    (["continue", "--dF", "0.1", "--G", "0:8", "--branches", "steady,spiral"], "subset of"),
    (["orbit", "--dF", "0.1", "--kind", "beating", "--scenario", "oscillatory-shear"],
     "autonomous"),
])
def test_bad_input_is_one_line_and_exit_2(args, message):
    p = _cli(*args)
    assert p.returncode == 2, p.stderr
    assert message in p.stderr and len(p.stderr.strip().splitlines()) == 1


def _json(text):
    """The JSON document that starts stdout (the kit reports written files after it)."""
    return json.JSONDecoder().raw_decode(text)[0]


def test_continue_runs_on_a_local_cluster_and_reuses_its_records(tmp_path):
    args = ["continue", "--dF", "0.1", "--G", "0:6", "--branches", "steady", "--N", "16",
            "--json", "--out-dir", str(tmp_path)]
    p = _cli(*args)
    assert p.returncode == 0, p.stderr
    d = _json(p.stdout)
    g_par = d["switch_values"]["G_par"]
    assert g_par is not None and float(g_par["value"]) > 0 and g_par["error"] < 1e-4
    assert (tmp_path / "continuation.json").exists()
    records = sorted(tmp_path.glob("run_*.json"))
    assert len(records) == 1
    stamp = records[0].stat().st_mtime_ns
    p2 = _cli(*args)
    assert p2.returncode == 0, p2.stderr
    assert _json(p2.stdout)["switch_values"] == d["switch_values"]
    assert records[0].stat().st_mtime_ns == stamp          # reused, not recomputed
