"""The validity map from run records: error table, power law, figure files (same PDF bytes)."""

import pytest

from fullmodel import validity


def _record(dF, G, a, a_ae, nu, nu_ae, state="elliptical whirling", predicted=None):
    return {"result": {
        "dF": dF, "G": G,
        "verdict": {"state": state, "settled": state != "undetermined", "semi_major": a, "nu": nu},
        "prediction": {"state": predicted or state, "nu": nu_ae,
                       "ellipse": {"semi_major": a_ae}}}}


def _records():
    recs = []
    for dF in (0.1, 0.3, 1.0, 3.0):
        for G in (0.0, 1.0, 2.0):
            err = 0.046 * dF                                 # O(dF), crosses 10% near dF = 2
            recs.append(_record(dF, G, 0.05, 0.05 * (1 + err), 1.0, 1.0 + 0.01 * dF))
    recs.append(_record(0.1, 6.6, 1e-4, 0.0, 0.7, 0.0, state="undetermined",
                        predicted="steady deflection"))
    return recs


def test_errors_and_power_law():
    rows = validity.table(_records())
    r = [x for x in rows if x["dF"] == 1.0 and x["G"] == 0.0][0]
    assert r["amplitude"] == pytest.approx(0.046, rel=1e-12)
    assert r["frequency"] == pytest.approx(0.01, rel=1e-12)
    p, C = validity.power_law([x["dF"] for x in rows if x["settled"]],
                              [x["amplitude"] for x in rows if x["settled"]])
    assert p == pytest.approx(1.0, abs=1e-9) and C == pytest.approx(0.046, rel=1e-9)
    assert not [x for x in rows if x["G"] == 6.6][0]["same_state"]


def test_figure_files_and_deterministic_pdf(tmp_path):
    a = validity.validity_figure(_records(), tmp_path / "a")
    b = validity.validity_figure(_records(), tmp_path / "b")
    assert [p.name for p in a] == ["fig_fullmodel_validity.png", "fig_fullmodel_validity.pdf"]
    assert all(p.stat().st_size > 1000 for p in a)
    assert a[1].read_bytes() == b[1].read_bytes()
