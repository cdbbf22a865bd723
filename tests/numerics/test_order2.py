"""The next order's numerics: the u3 fields solve their boundary-value problems, the n = 1
problems are consistent, the checks vanish, every new coefficient by a second route."""
from __future__ import annotations

import json

import pytest
from mpmath import mp

from artifacts import GENERATED
from numerics import bvp_fields, coefficients as C, order2, trees as T
from problem.problems import ORDER2_COEFFICIENTS

DOC_PATH = GENERATED / "integrands_order2.json"


@pytest.fixture(scope="module")
def doc():
    return json.loads(DOC_PATH.read_text())


@pytest.fixture(scope="module")
def builds(doc):
    return {dps: order2.Build(doc, dps) for dps in (20, 30)}


def _pointwise(b, dps):
    """The order-1 fields as point functions from their modes (ell_c from its trigonometric
    form): the source trees evaluated independently of the ExpPoly algebra."""
    from crosscheck.appendix_integrands import ell_closed_form
    from numerics import linear as lin
    th = lin.threshold()
    fields = {"varphi": C._PointFields(lin.eigenfunction(th.Fc, th.omega)),
              "adjoint": C._PointFields(lin.adjoint(th.Fc, th.omega)),
              "ell": ell_closed_form(th.Fc)}
    return T.PointwiseEvaluator(b.symbols, fields)


def test_document_declares_every_field_it_uses(doc):
    assert T.validate_document(doc) is doc
    bad = dict(doc, coefficients={"gamma2": ["f", "u3_99", 0, ["num", "1"]]})
    with pytest.raises(T.TreeError, match="unknown field 'u3_99'"):
        T.validate_document(bad)


def test_fields_solve_their_problems(doc, builds):
    """L_n f = rho at interior points (rho from its tree, pointwise) and every condition,
    the fifth of n = 1 included, to the working precision."""
    b = builds[30]
    with mp.workdps(30):
        pe = _pointwise(b, 30)
        tol = mp.mpf(10) ** -24
        for name, fd in doc["fields"].items():
            f = b.fields[name]
            n = fd["harmonic"]
            d = [f]
            for _ in range(4):
                d.append(d[-1].diff())
            for s in (mp.mpf(1) / 3, mp.mpf(7) / 10):
                rho = _source_at(pe, fd["source"], s)
                lhs = d[4](s) + b.order1["Fc"] * d[2](s) + mp.mpc(0, n * b.order1["omega"]) * d[0](s)
                assert abs(lhs - rho) <= tol * (1 + abs(rho)), (name, s)
            for k, pt, v in fd["conditions"]:
                val = b.value(v)
                assert abs(d[k](pt) - val) <= tol * b.solutions[name].scale, (name, k, pt)


def _source_at(pe, tree, s):
    """rho(s) of a source tree in s, pointwise (the variable bound to the point)."""
    def subst(node):
        if isinstance(node, list):
            if node == ["var", "s"]:
                return ["var", "__point"]
            return [subst(x) for x in node]
        return node
    node = T.intern(subst(tree), pe.table)
    return pe._at(node, {"__point": s})


def test_harmonic_one_problems_are_consistent(builds):
    """The dropped condition of each n = 1 field holds to the working precision at both
    precisions (the derivation's solvability, checked by numbers)."""
    res = {dps: b.solutions for dps, b in builds.items()}
    ones = [k for k, s in res[30].items() if s.harmonic == 1]
    assert len(ones) == 6
    for k in ones:
        for dps in (20, 30):
            s = res[dps][k]
            assert s.residual <= mp.mpf(10) ** (-dps + 6) * s.scale, (k, dps, s.residual)


def test_checks_vanish(doc, builds):
    """Every check tree falls with the working precision: below 10^(6-dps) of the largest
    coefficient (order 1e3) at both precisions."""
    for dps, b in builds.items():
        for label, tree in doc["checks"].items():
            assert abs(b.value(tree)) < mp.mpf(10) ** (9 - dps), (label, dps)


def test_order1_symbols_are_the_papers_coefficients(builds):
    """The symbols the u3 sources read are the order-1 coefficients: the paper's printed ones."""
    from tests.fixtures.paper_values import PRINTED
    for name in ("alpha", "beta", "gamma", "xi_par", "xi_perp"):
        re_, im_ = PRINTED[name]
        z = builds[20].order1[name]
        assert abs(z.real - mp.mpf(re_)) <= 10 ** -(len(re_.split(".")[1])), name
        assert abs(z.imag - mp.mpf(im_)) <= 10 ** -(len(im_.split(".")[1])), name


def test_particular_solution_resonant():
    """f'''' + f'' = 1 (double root 0): the particular part is s^2 / 2, a resonant case."""
    with mp.workdps(20):
        B = bvp_fields.Basis([mp.mpc(0, 1)], [(0, -1)])
        src = bvp_fields.ExpPoly.constant(B, mp.mpf(1))
        fp = bvp_fields._particular(src, {4: 1, 2: 1}, {B.zero: 2})
        assert fp.terms[B.zero] == [0, 0, mp.mpf(1) / 2]


def test_every_new_coefficient_by_the_power_series_route(doc, builds):
    """The second route (every field a power series, the u3 problems by their Taylor
    recurrence, exact polynomial quadrature) at 30 digits against the closed form at 20: each
    of the sixteen new coefficients to 1e-15 relative (the series route loses about 10 digits
    to cancellation in its alternating expansions, so it runs 10 digits higher)."""
    from numerics import order2_series
    vals, residuals = order2_series.series_values(doc, 30, list(ORDER2_COEFFICIENTS))
    b = builds[20]
    assert set(ORDER2_COEFFICIENTS) <= set(doc["coefficients"])
    with mp.workdps(30):
        for n in ORDER2_COEFFICIENTS:
            w = b.value(doc["coefficients"][n])
            assert abs(vals[n] - w) <= mp.mpf("1e-15") * abs(w), n
    assert sorted(residuals) == sorted(k for k, f in doc["fields"].items() if f["harmonic"] == 1)


@pytest.mark.parametrize("argv,message", [
    (["--only", "gamma2"], "computes the full set"),
    (["--integrands", str(GENERATED / "integrands.json")], "not an order-2 document"),
    (["--prove"], "ball proof of the next order"),
])
def test_cli_refuses_what_order_2_does_not_serve(capsys, argv, message):
    from numerics.cli import main
    assert main(["coefficients", "--order", "2", *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("numerics: error:") and message in err[0]
