"""The next order of the expansion (derivation/next_order.py), read from its committed outputs.

The derivation from scratch (about 90 s) runs in tests/project/test_generated.py, which also
shows that it reproduces these files byte for byte; here their content is checked: the
corrected amplitude equation contains the order-1 one, has exactly the monomials the symmetries
allow, is equivariant under them, and its fields are the boundary-value problems stated.
"""
from __future__ import annotations

import cmath
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from problem.problems import ORDER2_COEFFICIENTS, get

ROOT = Path(__file__).resolve().parents[2]
GEN = ROOT / "generated"
A_x, A_y, Ac_x, Ac_y, dF, G = sp.symbols("A_x A_y Ac_x Ac_y dF G")


def _rhs(name):
    doc = json.loads((GEN / name).read_text())
    return doc, [sp.sympify(r) for r in doc["rhs"]]


@pytest.fixture(scope="module")
def order2():
    return _rhs("amplitude_equation_order2.json")


def test_the_corrected_equation_contains_the_order_1_one(order2):
    doc, rhs = order2
    _, rhs1 = _rhs("amplitude_equation.json")
    new = [sp.Symbol(n) for n in ORDER2_COEFFICIENTS]
    for a, b in zip(rhs, rhs1):
        assert sp.expand(a.subs({x: 0 for x in new}) - b) == 0
    assert doc["order"] == 2
    assert doc["complex_parameters"] == list(get("steady-shear").with_order(2).complex_parameters)


def test_every_term_has_a_structure_the_symmetries_allow(order2):
    _, rhs = order2
    seen = set()
    for e in rhs:
        for term in sp.Add.make_args(sp.expand(e)):
            a = sp.Poly(term, A_x, A_y).total_degree()
            ac = sp.Poly(term, Ac_x, Ac_y).total_degree()
            g, d = sp.degree(term, G), sp.degree(term, dF)
            # one more A than A*, even in G, of order eps^(3/2) or eps^(5/2)
            assert a == ac + 1 and g % 2 == 0 and a + ac + g + 2 * d in (3, 5), term
            seen |= {x.name for x in term.free_symbols} & set(ORDER2_COEFFICIENTS)
    assert seen == set(ORDER2_COEFFICIENTS)       # every new coefficient is used


def _field(rhs, vals, shear=True):
    vals = {k: (v if shear or k != G else 0) for k, v in vals.items()}
    fs = [sp.lambdify((A_x, A_y, Ac_x, Ac_y), e.subs(vals), "numpy") for e in rhs]

    def f(v):
        return np.array([fi(v[0], v[1], v[0].conjugate(), v[1].conjugate()) for fi in fs])
    return f


def test_the_corrected_equation_is_equivariant(order2):
    _, rhs = order2
    rng = np.random.default_rng(3)
    vals = {sp.Symbol(n): complex(*rng.normal(size=2)) for n in
            ("alpha", "beta", "gamma", "xi_par", "xi_perp") + ORDER2_COEFFICIENTS}
    vals.update({dF: 0.3, G: 0.7})
    f = _field(rhs, vals)
    a = np.array([0.3 + 0.2j, -0.1 + 0.4j])
    # time translation A -> e^(i theta) A, and the reflection y -> -y
    rot = cmath.exp(0.7j)
    assert np.allclose(f(a * rot), f(a) * rot, rtol=1e-12, atol=1e-14)
    assert np.allclose(f(a * [1, -1]), f(a) * [1, -1], rtol=1e-12, atol=1e-14)
    # without shear, rotation about e_z
    f0 = _field(rhs, vals, shear=False)
    R = np.array([[np.cos(0.4), -np.sin(0.4)], [np.sin(0.4), np.cos(0.4)]])
    assert np.allclose(f0(R @ a), R @ f0(a), rtol=1e-12, atol=1e-14)
    assert not np.allclose(f(R @ a), R @ f(a), rtol=1e-6)        # shear breaks it


def test_the_fields_are_the_stated_boundary_value_problems():
    doc = json.loads((GEN / "integrands_order2.json").read_text())
    assert doc["order"] == 2 and set(doc["coefficients"]) >= set(ORDER2_COEFFICIENTS)
    for name, fld in doc["fields"].items():
        n = fld["harmonic"]
        assert n in (0, 1, 2, 3)
        pts = sorted((k, p) for k, p, _ in fld["conditions"])
        if n == 1:       # four conditions and the normalisation f(1) = 0
            assert pts == [(0, 0), (0, 1), (1, 0), (2, 1), (3, 1)]
            assert [0, 1, ["num", "0"]] in fld["conditions"], name
        else:
            assert pts == [(0, 0), (1, 0), (2, 1), (3, 1)]
        assert [k for k, _ in fld["ode"]] == ([2, 4] if n == 0 else [0, 2, 4])
    # the tip: no fundamental harmonic in r_3(1) (the normalisation), harmonics 0, 2, 3 only
    assert {t["harmonic"] for t in doc["tip"]} <= {0, 2, 3}


def test_order_3_is_refused_before_anything_is_written(tmp_path):
    out = tmp_path / "out"
    r = subprocess.run([sys.executable, "-m", "derivation", "derive", "--order", "3",
                        "--out-dir", str(out)], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 2 and "order 2" in r.stderr and not out.exists()
