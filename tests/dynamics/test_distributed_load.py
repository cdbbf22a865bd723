"""The distributed follower load in dynamics: thresholds, states and the comparison with the tip force.

The load's amplitude equation has the form of eq. (amplitude shear) (the derivation shows it), so
dynamics serves it with the same closed forms and catalogue from its own coefficients file.
"""
from __future__ import annotations

import json
import subprocess
import sys

import pytest

from dynamics import actuation_figures as af
from dynamics import catalogue, closed_forms, model
from dynamics import coefficients as coef_mod

ROOT = model.coefficients_path("steady-shear").parent.parent
DIST_FILE = model.coefficients_path("distributed-load")


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "dynamics", *args], capture_output=True, text=True,
                          cwd=ROOT)


@pytest.fixture(scope="module")
def dist():
    return coef_mod.load(DIST_FILE)


def test_thresholds_are_the_loads_own(dist):
    out = _cli("thresholds", "--scenario", "distributed-load", "--G", "4", "--json")
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    assert doc["scenario"] == "distributed-load" and doc["actuation"]["units"] == "B/L^3"
    assert doc["coefficients"]["file"] == "generated/coefficients_distributed_load.json"
    v = closed_forms.verified_thresholds(dist)
    got = float(doc["thresholds"]["dF_par"]["value"])
    assert got == pytest.approx(16 * float(v["dF_par"].value), rel=1e-14)
    tip = closed_forms.verified_thresholds(coef_mod.load())
    assert abs(float(v["dF_perp"].value) / float(tip["dF_perp"].value) - 1) > 0.01


def test_states_of_the_load_say_what_dF_is():
    out = _cli("states", "--scenario", "distributed-load", "--dF", "0.1", "--G", "1", "--json")
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    assert doc["scenario"] == "distributed-load"
    assert doc["actuation"]["kind"] == "distributed-follower-load"
    assert "B/L^3" in doc["actuation"]["dF"]
    names = {s["name"] for s in doc["states"] if s["stable"]}
    assert names == {"clockwise elliptical whirling", "counter-clockwise elliptical whirling"}
    for s in doc["states"]:
        if "elliptical" in s["name"]:
            assert 0 < s["ellipse"]["eccentricity"] < 1


def test_the_drag_option_belongs_to_the_papers_problem():
    out = _cli("states", "--scenario", "distributed-load", "--dF", "0.1", "--drag", "0.3")
    assert out.returncode == 2
    assert out.stderr.strip().count("\n") == 0 and "--drag" in out.stderr


def test_the_comparison_data_is_what_the_code_computes(dist):
    doc = json.loads((ROOT / "figures" / "actuation_comparison.json").read_text())
    for name in af.PROBLEMS:
        rec = doc["actuations"][name]
        c = dist if name == "distributed-load" else coef_mod.load()
        v = closed_forms.verified_thresholds(c)
        dF = af.DF_OVER_FC * float(c.values["Fc"].re)
        assert rec["onset"]["dF"] == pytest.approx(dF, rel=1e-15)
        for k, key in (("dF_par", "G_par"), ("dF_perp", "G_perp"), ("dF_W", "G_W")):
            assert rec["switches"][key] == pytest.approx((dF / float(v[k].value)) ** 0.5, rel=1e-12)
        # every interval's verdict, re-asked at a point of its own, and no grid point disagreed
        for run in rec["sequence"][1:]:
            assert not run["disagree"]
            G = run["G_from"] + 0.37 * (run["G_to"] - run["G_from"])
            assert af._stable(name, c, dF, G) == run["stable"]


def test_the_catalogue_refuses_a_problem_without_closed_forms():
    with pytest.raises(ValueError, match="no states catalogue"):
        catalogue.states_at("shear-free", coef_mod.load(), dF=0.1, G=0.0)
