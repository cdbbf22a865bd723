"""The validity map by order (validation.validity_orders, fullmodel.validity.orders_fig).

The order-2 entries of a recorded point against the corrected equation's closed form at G = 0
(a second route beside the Newton continuation the data uses); zero order-2 corrections give
back the map's order-1 states and errors, within the recorded values' rounding; the error
records, bands and regions on numbers of known answer; the figure's data and the command's
refusal of a file that is not map data.
"""
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from fullmodel import validity as fv
from validation import validity_orders as vo

ROOT = Path(__file__).resolve().parents[2]
MAP = ROOT / "figures" / "fullmodel_validity.json"


@pytest.fixture(scope="module")
def runs():
    return {(e["dF"], e["G"]): e for e in json.loads(MAP.read_text())["runs"]}


@pytest.fixture(scope="module")
def o2():
    from dynamics import order2
    return order2.load()


def test_order2_entry_is_the_corrected_equations_closed_form_at_G_0(runs, o2):
    from dynamics import order2
    e = runs[(0.2, 0.0)]
    p = vo.point(e, o2)
    b, nu = order2.free_states(o2, 0.2)["circular whirling"]
    # A = b (e_x + i e_y): the first harmonic's tip circle has radius 2 b
    assert p["order2"]["predicted"] == "circular whirling"
    assert p["order2"]["semi_major"] == pytest.approx(2 * b, rel=1e-7)
    assert p["order2"]["nu"] == pytest.approx(nu, rel=1e-7)
    a = e["semi_major"]["value"]
    err = p["order2"]["errors"]["amplitude"]
    e2 = abs(2 * b - a) / a
    u = vo.uncertainty(e["semi_major"]) / a
    assert err["u"] >= u
    if "value" in err:
        assert err["value"] == pytest.approx(e2, rel=0.05)
    else:
        assert e2 + u <= err["below"] < 2 * (e2 + u)
    # the corrected equation is closer to the full model than order 1 here (0.0094)
    assert err.get("value", err.get("below")) < e["errors"]["amplitude"] / 10


@pytest.mark.parametrize("key", [(0.2, 0.0), (0.5, 3.0), (0.1, 4.5), (3.0, 6.0)])
def test_zero_corrections_give_the_order1_entries(runs, key):
    from dynamics import order2
    from validation import predict
    e = runs[key]
    p = vo.point(e, order2.with_zero_corrections(predict.load()))
    assert p["order2"]["predicted"] == e["predicted"]
    for k, f in vo.KEYS.items():
        got, rec = p["order2"]["errors"][k], e["errors"][k]
        assert rec is not None and "value" in got
        x = e[f]["value"]
        recomputed = abs(p["order2"][f] - x) / abs(x)
        # the map's error is from the unrounded finest level, 2 digits; ours from the value
        # rounded to the decade of its change
        half = 0.5 * 10.0 ** (math.floor(math.log10(rec)) - 1)
        assert abs(recomputed - rec) <= vo.uncertainty(e[f]) / abs(x) + half


def test_steady_and_unsettled_points_are_left_out(runs, o2):
    assert vo.point(runs[(0.05, 6.0)], o2) is None        # steady deflection
    assert vo.point(runs[(0.05, 3.0)], o2) is None        # not settled by t_end


def test_error_records_and_bands():
    assert vo.error(1.05, {"value": 1.0, "change": 1e-4}) == {"value": 0.05, "u": 2e-4}
    below = vo.error(1.0001, {"value": 1.0, "change": 1e-4})
    assert below == {"below": 3e-4, "u": 2e-4}
    assert vo.error(1.0, {"value": 1.0, "change": None}) is None
    assert vo.band({"value": 0.05, "u": 2e-4}, 0.01) == "outside"
    assert vo.band({"value": 0.05, "u": 2e-4}, 0.1) == "within"
    assert vo.band({"value": 0.0099, "u": 2e-4}, 0.01) == "undecided"
    assert vo.band(below, 0.01) == "within"
    assert vo.band({"below": 0.02}, 0.01) == "undecided"


def _pt(dF, G, e1, e2):
    def side(e):
        err = {"value": e, "u": 0.0}
        return {"errors": {"amplitude": err, "frequency": None},
                "band": {"amplitude": {str(L): vo.band(err, L) for L in vo.LEVELS},
                         "frequency": {str(L): None for L in vo.LEVELS}}}
    return {"dF": dF, "G": G, "order1": side(e1), "order2": side(e2)}


def test_regions_interpolate_the_crossing_in_log_log():
    # order 1: error 0.05 dF (crosses 1% at dF = 0.2, 10% at 2); order 2: 0.005 dF^2
    dFs = (0.1, 0.4, 1.0, 4.0)
    pts = [_pt(x, 0.0, 0.05 * x, 0.005 * x * x) for x in dFs]
    r = vo.regions(pts)
    one, ten = r["order1"]["amplitude"]["0.01"]["0"], r["order1"]["amplitude"]["0.1"]["0"]
    assert one == {"within_to": 0.1, "crossing": 0.2, "grid_max": 4.0}
    assert ten == {"within_to": 1.0, "crossing": 2.0, "grid_max": 4.0}
    r2 = r["order2"]["amplitude"]["0.01"]["0"]
    assert r2["within_to"] == 1.0 and r2["crossing"] == pytest.approx(math.sqrt(2), rel=0.05)
    assert r["order2"]["amplitude"]["0.1"]["0"] == {"within_to": 4.0, "crossing": None,
                                                    "grid_max": 4.0}


def test_figure_data_and_figure():
    dFs = (0.1, 0.2, 0.4, 1.0, 2.0, 4.0)
    pts = [_pt(x, G, 0.05 * x, 0.005 * x * x) for x in dFs for G in (0.0, 3.0, 6.0)]
    doc = {"levels": list(vo.LEVELS), "points": pts}
    rows = fv.orders_table(doc)
    assert len(rows) == 2 * len(pts)                 # the frequency errors are None
    bands = {(r[0], r[2]): r[6] for r in rows if r[3] == 0.0}
    assert bands[("order1", 0.1)] == "below 1%" and bands[("order1", 1.0)] == "1% to 10%"
    assert bands[("order1", 4.0)] == "above 10%" and bands[("order2", 1.0)] == "below 1%"
    assert bands[("order2", 4.0)] == "1% to 10%"
    fig = fv.orders_fig(doc)
    try:
        titles = [ax.get_title() for ax in fig.axes[:4]]
        # rows amplitude, frequency; columns order 1, order 2 (order 2 reaches 8% at dF = 4)
        assert "contours: 1%, 10%" in titles[0] and "contours: 1%)" in titles[1]
        assert "no crossing" not in titles[0]
    finally:
        import matplotlib.pyplot as plt
        plt.close(fig)


def test_command_refuses_a_file_that_is_not_map_data(tmp_path):
    bad = tmp_path / "x.json"
    bad.write_text(json.dumps({"schema": 1, "points": []}))
    out = tmp_path / "out"
    r = subprocess.run([sys.executable, "-m", "validation", "validity-map", "--order", "2",
                        "--map-data", str(bad), "--out-dir", str(out)], cwd=ROOT,
                       capture_output=True, text=True)
    assert r.returncode == 2 and r.stderr.startswith("validation: error: ")
    assert len(r.stderr.strip().splitlines()) == 1 and not out.exists()
