"""Power-series fields (numerics/series.py, taylor.py, series_values.py): the tip-force problems
reproduce the exponential-polynomial route, the distributed load's threshold is checked by
collocation, the truncation bound bounds, the Taylor algebra is exact."""
import json
import subprocess
import sys
from pathlib import Path

import pytest
from mpmath import mp

import problem as P
from numerics import coefficients as C
from numerics import deflection, linear
from numerics import series as S
from numerics import series_values as SV
from numerics import trees as T
from numerics.taylor import Taylor, TaylorBasis
from numerics.tree_build import V, Vc, integral, var

ROOT = Path(__file__).resolve().parents[2]
TIP = P.linear_problems("tip-follower-force")
DIST = P.linear_problems("distributed-follower-load")


def test_tip_threshold_by_series_is_the_dispersion_relations():
    with mp.workdps(40):
        t, ref = S.threshold(P.MODE), linear.threshold()
        assert C.agreeing_digits(t.Fc, ref.Fc, 40) >= 39
        assert C.agreeing_digits(t.omega, ref.omega, 40) >= 39


def test_tip_fields_by_series_are_the_exponential_forms():
    with mp.workdps(30):
        th = linear.threshold()
        vp = S.mode(P.MODE, th.Fc, th.omega)
        ad = S.adjoint(P.ADJOINT, th.Fc, th.omega)
        el = S.deflection(P.DEFLECTION, th.Fc)
        ref_vp = linear.eigenfunction(th.Fc, th.omega)
        ref_ad = linear.adjoint(th.Fc, th.omega)
        ref_el = deflection.ell_modes(th.Fc)
        for x in (mp.mpf("0.3"), mp.mpf("0.85")):
            for k in range(4):
                for sol, ref in ((vp, ref_vp), (ad, ref_ad), (el, ref_el)):
                    assert abs(sol.derivative(k, x) - ref(x, k)) < mp.mpf(10) ** -25 * (1 + abs(ref(x, k)))


def test_tip_coefficients_by_series_reproduce_generated_coefficients():
    """The second method: series fields over the tip problems, the derived trees, against the
    tracked ExpPoly values (50 digits) at 40 digits."""
    doc = T.load(ROOT / "generated" / "integrands.json")
    ref = json.loads((ROOT / "generated" / "coefficients.json").read_text())["values"]
    names = ["Lambda", "alpha", "beta", "gamma", "xi_par", "xi_perp"]
    got = SV.values(doc, names, 40, linear=TIP)
    with mp.workdps(60):
        for k, v in got.items():
            r = ref[k]
            want = mp.mpf(r["re"]) if "im" not in r else mp.mpc(r["re"], r["im"])
            assert C.agreeing_digits(v, want, 40) >= 38, k


def test_distributed_threshold_is_a_collocation_crossing():
    """Newton on the series determinant lands where the collocation's leading eigenvalue
    changes sign (an independent discretisation of the same operator), with that frequency."""
    with mp.workdps(30):
        t = S.threshold(DIST["varphi"])
        Fc, w = float(t.Fc), float(t.omega)
    below = S._leading(DIST["varphi"], Fc * (1 - 1e-4))
    above = S._leading(DIST["varphi"], Fc * (1 + 1e-4))
    assert below.real < 0 < above.real
    assert abs(abs(above.imag) - w) < 1e-3 * w
    with mp.workdps(60):
        t60 = S.threshold(DIST["varphi"])
        assert C.agreeing_digits(t.Fc, t60.Fc, 30) == 30
        assert C.agreeing_digits(t.omega, t60.omega, 30) == 30


def test_distributed_mode_satisfies_every_row_and_the_ode():
    """Every condition (the dropped one too) and the ODE at interior points, read from problem/."""
    with mp.workdps(30):
        t = S.threshold(DIST["varphi"])
        env = {"F": t.Fc, "lambda": mp.mpc(0, t.omega), "lambda*": mp.mpc(0, -t.omega)}
        for name, sol in (("varphi", S.mode(DIST["varphi"], t.Fc, t.omega)),
                          ("adjoint", S.adjoint(DIST["adjoint"], t.Fc, t.omega)),
                          ("ell", S.deflection(DIST["ell"], t.Fc))):
            lp = DIST[name]
            for bc in lp.conditions:
                assert abs(P.bc_value(bc, sol.derivative, env) - bc.value) < 1e-24, (name, str(bc))
            for x in (mp.mpf("0.2"), mp.mpf("0.7")):
                e = dict(env, s=x)
                res = sum(P.value(c, e) * sol.derivative(k, x) for k, c in enumerate(lp.ode))
                src = sum(mp.mpf(q.numerator) / q.denominator * x ** i for i, q in enumerate(lp.source))
                assert abs(res - src) < 1e-22, name


def test_truncation_bound_bounds_the_dropped_tail():
    """T_j of the majorant at degree N bounds the difference to a much longer series, for the
    value and three derivatives at the tip (and is not loose by more than a few digits)."""
    with mp.workdps(40):
        polys = S.ode_polynomials(DIST["varphi"], {"F": mp.mpf(76), "lambda": mp.mpc(0, 197)})
        long = S.series_coefficients(polys, [0, 0, 1, 0], 200)
        for N in (40, 60, 80):
            c = long[:N + 1]
            tails = S.tail_bounds(c, polys, 3)
            for j in range(4):
                exact = abs(mp.fsum(long[n] * S._ff(n, j) for n in range(N + 1, 201)))
                assert exact <= tails[j] < 1e6 * max(exact, mp.mpf(10) ** -35)


def test_taylor_algebra_is_exact():
    with mp.workdps(30):
        B = TaylorBasis()
        e = Taylor.from_function(B, [1 / mp.factorial(n) for n in range(60)])      # e^s
        em = Taylor.from_function(B, [(-1) ** n / mp.factorial(n) for n in range(60)])
        one = e * em
        assert abs(one(mp.mpf("0.7")) - 1) < 1e-28
        assert abs((e ** 3).integral01() - (mp.e ** 3 - 1) / 3) < 1e-27
        assert abs(e.antiderivative()(mp.mpf("0.5")) - (mp.exp(0.5) - 1)) < 1e-28
        assert abs(e.diff(2)(1) - mp.e) < 1e-27
        assert e.antiderivative().c[0] == 0


def test_taylor_and_pointwise_routes_agree_on_a_nested_tree_with_s_factors():
    s, p = var("s"), var("p")
    tree = integral(Vc(1, s) * V(0, s) * s * integral(V(1, p) ** 2 * p, p, 0, s), s, 0, 1).tree
    doc = {"scenario": "distributed-load", "coefficients": {"gamma": tree}}
    closed = SV.values(doc, ["gamma"], 25)["gamma"]
    quad = SV.values(doc, ["gamma"], 25, route="quad")["gamma"]
    with mp.workdps(25):
        assert C.agreeing_digits(closed, quad, 25) >= 24


def test_distributed_values_agree_at_two_precisions_and_two_routes():
    doc = dict(T.load(ROOT / "generated" / "integrands.json"), scenario="distributed-load")
    assert SV.is_series_problem(doc)
    lo = C.closed_form_values(doc, ["gamma"], 20)
    hi = C.closed_form_values(doc, ["gamma"], 30)
    quad = C.quad_values(doc, ["gamma"], 20)
    with mp.workdps(30):
        assert C.agreeing_digits(lo["gamma"], hi["gamma"], 20) == 20
        assert C.agreeing_digits(quad["gamma"], hi["gamma"], 20) >= 19
        assert C.agreeing_digits(lo["Fc"], hi["Fc"], 20) == 20


def test_cli_prints_the_load_density_threshold_with_its_meaning(tmp_path):
    doc = dict(json.loads((ROOT / "generated" / "integrands.json").read_text()),
               scenario="distributed-load")
    path = tmp_path / "integrands_distributed_load.json"
    path.write_text(json.dumps(doc))
    r = subprocess.run([sys.executable, "-m", "numerics", "coefficients", "--scenario",
                        "distributed-load", "--integrands", str(path), "--digits", "12",
                        "--only", "gamma", "--json", "--out-dir", str(tmp_path / "out")],
                       capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["values"]["Fc"]["units"] == "B/L^3"
    assert "per unit length" in out["values"]["Fc"]["meaning"]
    assert out["values"]["Fc"]["digits"] == 12 and out["values"]["gamma"]["digits"] == 12
    assert "power series" in out["provenance"]["method"]
    assert (tmp_path / "out" / "coefficients_distributed_load.json").exists()


def test_degree_choice_holds_beyond_the_double_exponent_range():
    """At 400 digits the tail bound is below 10^-400 (a float bound would underflow to 0 and
    pass any degree)."""
    with mp.workdps(420):
        polys = S.ode_polynomials(DIST["varphi"], {"F": mp.mpf(76), "lambda": mp.mpc(0, 197)})
        N, (c,) = S.choose_degree(polys, [[0, 0, 1, 0]], 400)
        N300, _ = S.choose_degree(polys, [[0, 0, 1, 0]], 300)
        assert N > N300
        assert all(t < mp.mpf(10) ** -400 * mp.fsum(abs(x) for x in c)
                   for t in S.tail_bounds(c, polys, 3))
        assert S.tail_bounds(c[:N300 + 1], polys, 0)[0] > mp.mpf(10) ** -400
