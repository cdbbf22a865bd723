"""The full model's periodic states beside the amplitude equation's (validation.orbits, cli_orbit).

The amplitude equation is the leading order of the expansion, so its error against the exact
orbit must fall like dF: measured on circular whirling at two distances from onset.  The diagram
command runs the full model's branches through ``fullmodel continue``'s dask tasks and draws them
over the amplitude equation's, and its switch values agree to O(dF).
"""
from __future__ import annotations

import json
import subprocess
import sys

import pytest

from dynamics.coefficients import load
from fullmodel import periodic
from validation import orbits as vo


@pytest.fixture(scope="module")
def coefficients():
    return load()


def test_whirling_error_of_the_amplitude_equation_falls_like_dF(coefficients):
    err = {}
    for dF in (0.1, 0.05):
        r = periodic.orbit_report("whirling", dF, 0.0, N=16)
        cmp_ = vo.orbit_comparison(r, coefficients)
        assert cmp_["available"] and cmp_["state"].endswith("circular whirling")
        assert cmp_["stability"] == "stable" and r["stability"] == "stable"
        err[dF] = cmp_["quantities"]["semi_major"]["relative_difference"]
    assert 0 < err[0.05] < err[0.1] < 0.02
    assert 1.6 < err[0.1] / err[0.05] < 2.4          # O(dF): the next order of the expansion


def test_orbit_without_a_counterpart_says_so(coefficients):
    r = {"kind": "transverse", "dF": 0.1, "G": 20.0, "observables": {}, "floquet": {}}
    cmp_ = vo.orbit_comparison(r, coefficients)
    assert cmp_ == {"available": False, "note": "the amplitude equation has no transverse beating "
                                                "at dF = 0.1, G = 20"}


def test_diagram_command_writes_figure_and_data(tmp_path):
    out, rec = tmp_path / "fig", tmp_path / "records"
    p = subprocess.run([sys.executable, "-m", "validation", "diagram", "--dF", "0.1", "--G",
                        "0:7", "--branches", "steady", "--N", "16", "--out-dir", str(out),
                        "--records", str(rec), "--json"], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    data = json.loads((out / "diagram_dF0.1.json").read_text())
    fm = data["full_model"]["switch_values"]
    ae = data["amplitude_equation"]["switch_values"]
    for k in ("G_par", "G_perp"):
        assert abs(fm[k]["G"] - ae[k]) / ae[k] < 0.01           # O(dF) apart at dF = 0.1
    assert fm["G_W"] is None                                     # no transverse branch asked for
    assert (out / "fig_fullmodel_diagram_dF0.1.png").exists()
    assert (out / "fig_fullmodel_diagram_dF0.1.pdf").exists()
    manifest = json.loads((out / "figures.json").read_text())
    assert "fig_fullmodel_diagram_dF0.1" in manifest
