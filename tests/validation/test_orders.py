"""The ladder of observables against the amplitude equation, order by order (validation.orders).

The slope fit on data of a known power; the refusal of an order that cannot predict; the data
file's structure and its slopes recomputed from its own rows (a synthetic full model whose
errors are k dF and q G^2 exactly, and the file the command wrote); the figure with two orders
side by side; the Hopf curves' order-1 error falling like G^2 on the real full model.
"""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from validation import orders

ROOT = Path(__file__).resolve().parents[2]


def test_slope_of_a_power_law_and_the_rows_left_out():
    x = np.array([0.025, 0.05, 0.1, 0.2, 0.4])
    s = orders.slope(x, 0.3 * x**1.5)
    assert s["p"] == pytest.approx(1.5, abs=1e-12) and s["C"] == pytest.approx(0.3, rel=1e-12)
    assert s["p_stderr"] < 1e-10 and s["range"] == [0.025, 0.4] and s["points"] == 5
    assert np.allclose(s["local"], 1.5)
    # a floor (the full model's own error) at the smallest x, left out by the mask
    err = 0.3 * x**1.5
    err[0] = err[1]
    left = orders.slope(x, err, [False, True, True, True, True])
    assert left["p"] == pytest.approx(1.5, abs=1e-12) and left["range"][0] == 0.05
    assert orders.slope(x, err)["p"] < 1.45 and orders.slope(x, err)["p_stderr"] > 0
    assert orders.slope(x[:1], err[:1])["p"] is None


def test_order_2_is_refused_in_one_line_naming_what_is_missing(tmp_path, monkeypatch):
    monkeypatch.setattr(orders, "ROOT", tmp_path)
    with pytest.raises(orders.OrderUnavailable) as exc:
        orders.prediction(2, "whirling_radius", 0.1, 0.0)
    msg = str(exc.value)
    assert "\n" not in msg and msg.startswith("order 2:")
    assert "generated/coefficients_order2.json is missing" in msg
    # a file that is not a coefficients file is refused, not read as zeros
    (tmp_path / "generated").mkdir()
    (tmp_path / "generated" / "coefficients_order2.json").write_text("{}")
    orders._coefficients.cache_clear()
    try:
        with pytest.raises(ValueError, match="not a coefficients file"):
            orders.prediction(2, "hopf_par", 0.0, 1.0)
    finally:
        orders._coefficients.cache_clear()
    with pytest.raises(orders.OrderUnavailable, match="only orders 1, 2"):
        orders.prediction(3, "hopf_par", 0.0, 1.0)


K, Q = 0.05, 4e-4       # the synthetic full model's relative errors: K dF and Q G^2


def _synthetic(dFs, G, Gs, lam=orders.LAMBDA):
    """A full model whose values are the order-1 prediction / (1 - K dF) (Hopf: / (1 - Q G^2)),
    in the layout of full_model_orbits / full_model_hopf."""
    out = []
    for ladder, kind in orders.LADDERS.items():
        for dF in dFs:
            g = (0.0 if kind != "elliptical" else G if ladder == "elliptical" else
                 (dF / lam) ** 0.5)
            obs = {n: {"value": orders.prediction(1, n, dF, g) / (1 - K * dF), "error": 1e-13}
                   for n, spec in orders.OBSERVABLES.items() if spec[0] == ladder}
            out.append({"ladder": ladder, "kind": kind, "dF": dF, "G": g, "observables": obs,
                        "Omega": 2.0,
                        "omega": 2.0, "resolution": {"converged": True},
                        "stability": "unstable" if kind == "beating" else "stable",
                        "stability_in_plane": "stable" if kind == "beating" else None})
    hopf = {n: {"rows": [{"G": g, "value": orders.prediction(1, n, 0.0, g) / (1 - Q * g * g),
                          "error": 1e-14, "leading": True} for g in Gs]} for n in orders.HOPF}
    return out, hopf


def test_order_2_with_zero_corrections_predicts_order_1():
    from dynamics import order2
    o = order2.with_zero_corrections(orders._coefficients(1))
    for name, (ladder, _, _, _) in orders.OBSERVABLES.items():
        dF = 0.1
        G = {"whirling": 0.0, "beating": 0.0, "elliptical": 1.5,
             "elliptical_lambda": (dF / orders.LAMBDA) ** 0.5}[ladder]
        assert orders.prediction(2, name, dF, G, o) == pytest.approx(
            orders.prediction(1, name, dF, G), rel=1e-11), name
    for name in orders.HOPF:
        assert orders.prediction(2, name, 0.0, 3.0, o) == pytest.approx(
            orders.prediction(1, name, 0.0, 3.0), rel=1e-14)


def test_data_file_structure_and_its_slopes_from_its_own_rows(monkeypatch):
    dFs, G, Gs = (0.05, 0.1, 0.2), 1.5, (1.0, 2.0, 4.0)
    # order 2 absent here (its file named elsewhere): what the document records for it
    monkeypatch.setattr(orders, "COEFFICIENTS", {**orders.COEFFICIENTS,
                                                 2: Path("generated") / "absent_order2.json"})
    fm, hopf = _synthetic(dFs, G, Gs)
    monkeypatch.setattr(orders, "full_model_orbits", lambda *a, **k: fm)
    monkeypatch.setattr(orders, "full_model_hopf", lambda *a, **k: hopf)
    doc = json.loads(json.dumps(orders.measure(dFs, G, Gs)))
    assert doc["schema"] == 1 and set(doc["orders"]) == {"1", "2"}
    assert doc["orders"]["2"]["available"] is False
    assert doc["orders"]["2"]["why"].startswith("order 2:")
    ser = doc["orders"]["1"]["series"]
    assert set(ser) == set(orders.OBSERVABLES) | set(orders.HOPF)
    for name, s in ser.items():
        x = "G" if name in orders.HOPF else "dF"
        assert s["against"] == x and len(s["rows"]) == 3 and all(r["used"] for r in s["rows"])
        assert s["slope"]["p"] == pytest.approx(1 if x == "dF" else 2, abs=2e-3)
        assert s["slope"]["range"] == ([dFs[0], dFs[-1]] if x == "dF" else [Gs[0], Gs[-1]])
    for _, _, claimed, recomputed in orders.check_slopes(doc):
        assert claimed == pytest.approx(recomputed, abs=5e-4)
    # a row whose full-model error is not resolved leaves the fit
    fm[0]["observables"]["whirling_radius"]["error"] = 1.0
    s = orders.series(1, fm, hopf)["whirling_radius"]
    assert [r["used"] for r in s["rows"]] == [False, True, True] and s["slope"]["points"] == 2


def test_figure_draws_orders_1_and_2_side_by_side(monkeypatch):
    fm, hopf = _synthetic((0.05, 0.1), 1.5, (1.0, 2.0))
    doc = {"settings": {"G_elliptical": 1.5, "lambda_elliptical": orders.LAMBDA},
           "orders": {"1": {"available": True, "series": orders.series(1, fm, hopf)}}}
    two = json.loads(json.dumps(doc["orders"]["1"]))
    for s in two["series"].values():
        s["slope"]["p"] = 2 * s["slope"]["p"]
    doc["orders"]["2"] = two
    fig = orders.order_errors_fig(doc)
    labels = [t.get_text() for ax in fig.axes for t in ax.get_legend().get_texts()]
    assert len(labels) == 2 * (len(orders.OBSERVABLES) + len(orders.HOPF))
    assert "whirling radius, order 1: slope 1.00" in labels
    assert "whirling radius, order 2: slope 2.00" in labels
    assert r"$F_\perp - F_c$, order 2: slope 4.00" in labels


def test_the_written_data_file_is_consistent_with_its_rows():
    doc = json.loads((ROOT / "figures" / "order_errors.json").read_text())
    assert doc["schema"] == 1 and doc["orders"]["1"]["available"]
    checks = orders.check_slopes(doc)
    available = sum(bool(od.get("available")) for od in doc["orders"].values())
    assert len(checks) == available * (len(orders.OBSERVABLES) + len(orders.HOPF))
    for _, name, claimed, recomputed in checks:
        assert claimed == pytest.approx(recomputed, abs=5e-4), name
    assert doc["settings"]["dF"] == sorted(doc["settings"]["dF"])


def test_hopf_curve_error_of_order_1_falls_like_G_squared():
    hopf = orders.full_model_hopf((1.0, 2.0), N=24, N_check=20)
    s = orders.series(1, [], hopf)
    for name in orders.HOPF:
        assert all(r["used"] for r in s[name]["rows"])
        assert s[name]["slope"]["p"] == pytest.approx(2.0, abs=0.05)


def test_bad_ladder_is_refused_in_one_line():
    r = subprocess.run([sys.executable, "-m", "validation", "orders", "--dF", "0.1,-1"],
                       cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and r.stdout == ""
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("validation: error:")


def test_hopf_curve_error_of_order_2_falls_like_G_fourth():
    # the order-2 G^4 term against the full model's eigenvalue continuation: the error left is
    # O(G^4) relative to F - Fc (order 1's O(G^2)); G large enough that the full model at N = 24
    # resolves it (its estimate, 2e-8 relative, stays below 1% of the error measured)
    hopf = orders.full_model_hopf((4.0, 8.0), N=24, N_check=20)
    s1, s2 = orders.series(1, [], hopf), orders.series(2, [], hopf)
    for name in orders.HOPF:
        assert all(r["used"] for r in s2[name]["rows"])
        assert s2[name]["slope"]["p"] == pytest.approx(4.0, abs=0.1)
        assert all(r2["relative_error"] < 0.05 * r1["relative_error"]
                   for r1, r2 in zip(s1[name]["rows"], s2[name]["rows"]))
