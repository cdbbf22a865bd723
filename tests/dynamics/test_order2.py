"""The corrected amplitude equation's dynamics (dynamics.order2): order 1 back when the new coefficients vanish, the G^4 terms of the thresholds against the corrected equation itself, the closed forms at G = 0 against Newton on the order-2 kernel, the command line's --order 2."""
import json
from dataclasses import replace

import numpy as np
import pytest

from dynamics import cli
from dynamics import closed_forms as cf
from dynamics import coefficients as cm
from dynamics import order2 as o2
from dynamics.coefficients import Value
from dynamics.states import states_at as states1


@pytest.fixture(scope="module")
def c1():
    return cm.load()


def _synthetic(c1, seed=3, size=0.3):
    """Order-1 coefficients plus random new ones of modest size (a corrected equation whose
    every new term is exercised), and one tip entry per harmonic."""
    rng = np.random.default_rng(seed)
    vals = dict(c1.values)
    scale = {"rho1": 300, "rho2": 300, "rho3": 300, "alpha2": 30, "beta2": 30}
    for n in o2.NEW:
        z = complex(*rng.uniform(-1, 1, 2)) * size * scale.get(n, 1)
        vals[n] = Value(repr(z.real), repr(z.imag), 15, {"two_precisions": 15})
    tip = ((0, 0, (1, 0, 1, 0, 0, 1), 0.07 + 0j), (2, 0, (2, 0, 0, 0, 0, 1), 0.03 - 0.01j),
           (3, 0, (3, 0, 0, 0, 0, 0), 0.5 + 0.2j), (3, 0, (1, 2, 0, 0, 0, 0), 0.5 + 0.2j),
           (3, 1, (2, 1, 0, 0, 0, 0), -0.1j), (3, 1, (0, 3, 0, 0, 0, 0), -0.1j))
    return o2.Order2(replace(c1, values=vals), tip)


def test_zero_corrections_reproduce_order_1(c1):
    o = o2.with_zero_corrections(c1)
    v, v1 = o2.verified_thresholds(o), cf.verified_thresholds(c1)
    for name in ("dF_par", "dF_perp", "dF_W"):
        a, b = v[name]
        assert abs(float(a.value) - float(v1[name].value)) <= 1e-14 * float(v1[name].value)
        assert float(b.value) == 0 and a.digits >= v1[name].digits - 1
    for G in (0.0, 1.5):
        found, ref = o2.states_at(o, 0.2, G), states1(c1, 0.2, G)
        assert [s.name for s in found] == [s.name for s in ref] and not found.unresolved
        for s, r in zip(found, ref):
            assert abs(s.nu - r.nu) <= 1e-12 * max(abs(r.nu), 1)
            assert np.max(np.abs(np.abs(s.A) - np.abs(r.A))) <= 1e-12 * max(np.max(np.abs(r.A)), 1e-300)
            assert s.stability.kind == r.stability.kind
    sw = o2.switches(o, 0.2)
    for name, f in (("G_par", cf.dF_par), ("G_perp", cf.dF_perp), ("G_W", cf.dF_W)):
        assert float(sw[name]["value"]) == pytest.approx((0.2 / f(c1)) ** 0.5, rel=1e-11)
        assert sw[name]["digits"] >= 12
    free = o2.free_states(o, 0.2)
    assert np.allclose(free["circular whirling"], cf.free_whirling(c1, 0.2), rtol=1e-13)
    assert np.allclose(free["beating"], cf.free_beating(c1, 0.2), rtol=1e-13)


def test_hopf_G4_term_is_the_corrected_equations_threshold(c1):
    o = _synthetic(c1)
    for side in ("par", "perp"):
        a, b = o2.hopf_series(o, side)
        errs = []
        for G in (0.4, 0.2, 0.1):
            G2 = G * G
            # Re L(dF, G) = 0 exactly: a quadratic in dF, the root near a G^2
            lin = lambda x: o2.linear(o, x, G2, side).re  # noqa: E731
            c0, c1_, c2 = lin(0.0), (lin(1.0) - lin(-1.0)) / 2, (lin(1.0) + lin(-1.0)) / 2 - lin(0.0)
            dF = o2._root(c0, c1_, c2)
            errs.append(abs((dF - a * G2) / G2 ** 2 - b))
        # the series' remainder is O(G^6): its G^4 coefficient's error falls as G^2
        assert errs[1] < errs[0] / 3 and errs[2] < errs[1] / 3 and errs[2] < 1e-2 * abs(b)


def test_whirling_G4_term_against_the_kernels_linearisation(c1):
    o = _synthetic(c1)
    w1, w2 = o2.whirling_series(o)
    assert w1 == pytest.approx(cf.dF_W(c1), rel=1e-14)
    errs = [abs((o2.whirling_threshold_at(o, G) / G ** 2 - w1) / G ** 2 - w2)
            for G in (0.2, 0.1, 0.05)]
    assert errs[1] < errs[0] / 3 and errs[2] < errs[1] / 3 and errs[2] < 0.05 * abs(w2)


def test_closed_forms_at_G0_against_newton(c1):
    o = _synthetic(c1)
    free = o2.free_states(o, 0.2)
    found = {s.name: s for s in o2.states_at(o, 0.2, 0.0)}
    b, nu = free["circular whirling"]
    s = found["clockwise circular whirling"]
    assert np.abs(s.A) == pytest.approx([b, b], rel=1e-12) and s.nu == pytest.approx(nu, rel=1e-12)
    # the correction is visible: not order 1's radius
    assert abs(b / cf.free_whirling(c1, 0.2)[0] - 1) > 1e-4
    B, nu = free["beating"]
    s = found["beating"]
    assert abs(s.A[0]) == pytest.approx(B, rel=1e-12) and s.nu == pytest.approx(nu, rel=1e-12)


def test_tip_orbit_adds_the_harmonics(c1):
    o = _synthetic(c1)
    A = np.array([0.04 + 0j, 0j])
    t = o2.tip_orbit(o, A, 0.2, 0.0)
    T3 = (0.5 + 0.2j) * 0.04 ** 3
    # x(phi) = 2 B cos phi + 2 Re(T3 e^(3 i phi)): its max lies within 2|T3| of 2 B
    assert abs(o2._max_abs_x(o, A, 0.2, 0.0) - 0.08) <= 2 * abs(T3) + 1e-15
    assert t["harmonic_3"] == pytest.approx(abs(T3), rel=1e-12) and t["offset"] == [0.0, 0.0]
    # circular whirling: A.A = 0 cancels the harmonic-3 terms W_x (W.W), W_y (W.W)
    t = o2.tip_orbit(o, np.array([0.04, 0.04j]), 0.2, 0.0)
    assert t["harmonic_3"] <= 1e-18 and t["radius_mean"] == pytest.approx(0.08, rel=1e-12)


def _file(tmp_path, o):
    doc = json.loads(cm.DEFAULT_PATH.read_text())
    for n in o2.NEW:
        v = o.c.values[n]
        doc["values"][n] = {"re": v.re, "im": v.im, "digits": 15}
    doc["tip"] = [{"harmonic": n, "component": "xy"[j],
                   "monomial": "*".join(f"{g}**{e}" for g, e in zip(o2._GENERATORS, ex) if e),
                   "re": repr(z.real), "im": repr(z.imag), "digits": 15}
                  for n, j, ex, z in o.tip]
    path = tmp_path / "coefficients_order2.json"
    path.write_text(json.dumps(doc))
    return str(path)


def test_cli_order_2_json(c1, tmp_path, capsys):
    o = _synthetic(c1)
    path = _file(tmp_path, o)
    assert o2.load(path).tip == o.tip
    assert cli.main(["--coefficients", path, "thresholds", "--G", "4", "--order", "2",
                     "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["order"] == 2 and doc["checks"]["q_at_w1_contains_0"]
    a, b = o2.hopf_series(o, "par")
    th = doc["thresholds"]["dF_par"]
    assert float(th["over_G4"]) == pytest.approx(b, rel=10.0 ** (1 - th["over_G4_digits"]))
    assert float(th["value"]) == pytest.approx(16 * a + 256 * b, rel=1e-10)
    assert cli.main(["--coefficients", path, "states", "--dF", "0.2", "--G", "0", "--order", "2",
                     "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["order"] == 2 and "tip" in doc["meaning"] and set(doc["switches"]) == {
        "G_par", "G_perp", "G_W"}
    whirl = next(s for s in doc["states"] if s["name"] == "clockwise circular whirling")
    b, nu = o2.free_states(o, 0.2)["circular whirling"]
    assert whirl["nu"] == pytest.approx(nu, rel=1e-9) and whirl["stable"] in (True, False)
    assert whirl["ellipse"]["semi_axes"] == pytest.approx([2 * b, 2 * b], rel=1e-9)
    assert whirl["tip"]["radius_mean"] == pytest.approx(2 * b, rel=1e-9)


def test_cli_order_2_refusals(tmp_path, capsys):
    assert cli.main(["thresholds", "--order", "2", "--scenario", "distributed-load"]) == 2
    assert "steady-shear only" in capsys.readouterr().err
    assert cli.main(["--coefficients", str(tmp_path / "none.json"), "states", "--dF", "0.2",
                     "--order", "2"]) == 2
    assert "no order-2 coefficients" in capsys.readouterr().err
