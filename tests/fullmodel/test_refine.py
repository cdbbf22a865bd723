"""``fullmodel.refine`` and ``run --refine``: the end of a run handed to Newton's method.

* a short run started near circular whirling refines to the rotating wave: its radius equals the
  rotating-frame orbit's (``periodic.orbit_report``) within the two error estimates;
* a run near a stable steady state refines to the steady state, stable;
* the naming thresholds of the module docstring; ``run --refine`` on a run that ends
  undetermined reports the refined state; bad input is refused in one line.
"""
from __future__ import annotations

import json

import numpy as np
import pytest

from fullmodel import cli, model, periodic, refine, runs
from fullmodel.whirling import rotation_matrix
from fixtures.cheap_runs import TINY, strict_json

N, C, DF = 12, 0.5, 0.2


def _cheap(**kw):
    return runs.RunConfig(**dict(dict(N=N, steps_per_period=8, window_periods=2,
                                      settle_tol=1e-4, t_end=0.5, c=C), **kw))


@pytest.fixture(scope="module")
def near_whirling():
    """A 0.3-time-unit run (about 9 periods) from the rotating wave with its radius 2% off."""
    own = runs.own_scales(N, C)
    u, Om, _ = periodic.rotating_seed(DF, N, C, (own.Fc, own.omega))
    base = model.straight_state(N, own.Fc + DF)
    u0 = runs.project_consistent(base + 1.02 * (u - base), own.Fc + DF, 0.0, C)
    ut0 = Om * (rotation_matrix(N) @ u0)
    cfg = _cheap(t_end=0.3)
    r = runs.run(DF, 0.0, cfg, keep_orbit=True, start_state=(u0, ut0))
    return r, cfg


def test_short_run_near_whirling_refines_to_the_rotating_wave(near_whirling):
    r, cfg = near_whirling
    assert not r["verdict"]["settled"]          # too short to settle: the refine has to decide
    d = refine.refine_run(r, cfg)
    assert d["state"] == "circular whirling" and d["converged"]
    assert d["stability"] == "stable"
    rep = periodic.orbit_report("whirling", DF, 0.0, N=N, c=C)
    got, ref = d["observables"]["radius_mean"], rep["observables"]["radius_mean"]
    # each error estimate is the difference from a finer resolution, which has its own (smaller,
    # spectrally) error: an estimate of the error, bounded by twice it
    tol = 2 * (d["errors"]["radius_mean"] + rep["errors"]["radius_mean"])
    assert abs(got - ref) <= tol
    assert abs(d["nu"] - rep["nu"]) <= 2 * (d["nu_error"] + rep["nu_error"])
    assert d["floquet"]["trivial"].count("") == len(d["floquet"]["trivial"]) - 1


def test_run_near_the_steady_state_refines_to_it():
    G = 7.5
    own = runs.own_scales(N, C)
    force = own.Fc + 0.05
    us = runs.steady_state(N, force, G, C)
    lam, vx, vy = runs.linear_modes(N, own.Fc, own.omega, C)
    u0 = runs.project_consistent(us + runs.perturbation(np.array([1e-9, 1e-9j]), (vx, vy)),
                                 force, G, C)
    cfg = _cheap(t_end=0.2)
    r = runs.run(0.05, G, cfg, keep_orbit=True, start_state=(u0, np.zeros_like(u0)))
    d = refine.refine_run(r, cfg)
    assert d["state"] == "steady deflection" and d["stability"] == "stable"
    assert complex(d["lambda"]).real < -d["lambda_error"]
    assert abs(d["tip_x"] - model.tip_position(us)[0]) <= d["tip_x_error"] + 1e-12


@pytest.mark.parametrize("obs, name", [
    ({"semi_major": 1.0, "semi_minor": 1 - 1e-9, "angle_deg": 0.0, "sense": 1},
     ("circular whirling", 1)),
    ({"semi_major": 1.0, "semi_minor": 0.5, "angle_deg": 30.0, "sense": -1},
     ("elliptical whirling", -1)),
    ({"semi_major": 1.0, "semi_minor": 1e-9, "angle_deg": 3.0, "sense": 0},
     ("longitudinal beating", 0)),
    ({"semi_major": 1.0, "semi_minor": 1e-9, "angle_deg": -88.0, "sense": 0},
     ("transverse beating", 0)),
    ({"semi_major": 1.0, "semi_minor": 1e-9, "angle_deg": 45.0, "sense": 0}, ("beating", 0)),
])
def test_naming_thresholds(obs, name):
    assert refine.name_orbit(obs) == name


def test_run_refine_json_on_an_undetermined_run(capsys):
    rc = cli.main(["run", "--dF", "0.2", "--G", "0", *TINY, "--t-end", "3", "--refine",
                   "--json"])
    assert rc == 0
    d = strict_json(capsys.readouterr().out)
    assert d["state"] == "undetermined"         # 3 time units are too short for this start
    ref = d["refined"]
    assert (ref["state"], ref["name"]) == ("circular whirling", "clockwise circular whirling")
    assert ref["stability"] == "stable" and ref["stable"] is True
    assert ref["cost_cpu_s"]["total"] > 0
    obs = ref["observables"]
    assert set(obs) >= {"radius_mean", "semi_major", "frequency"}
    for e in obs.values():
        assert float(e["error"]) > 0
    # the text says it too
    assert cli.main(["run", "--dF", "0.2", "--G", "0", *TINY, "--t-end", "3", "--refine"]) == 0
    assert "refined: clockwise circular whirling, stable" in capsys.readouterr().out


@pytest.mark.parametrize("argv", [
    ["run", "--dF", "nan", "--G", "0", "--refine"],
    ["run", "--dF", "0.1", "--G", "-1", "--refine"],
    ["run", "--dF", "0.1", "--G", "0", "--refine=yes"],
])
def test_run_refine_bad_input_one_line_exit_2(capsys, argv):
    assert cli.main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("fullmodel: error:")


def test_planar_run_refines_in_the_xz_block():
    cfg = _cheap(t_end=3.0, planar=True)
    r = runs.run(DF, 1.0, cfg, keep_orbit=True)
    assert not r["verdict"]["settled"]
    d = refine.refine_run(r, cfg)
    assert d["state"] == "longitudinal beating" and d["orbit"].block == "in"
    assert "stability within the plane" in d["method"]
    assert d["observables"]["max_abs_y"] == 0.0
