"""The distributed follower load through the derivation: the same code, a variable coefficient.

The problem differs from the paper's in two facts (problem/: the load -F t in the force balance,
no tip force), so the straight filament carries the compression a(s) = Fc (1 - s) and the linear
operator has a variable coefficient.  These tests check that the expansion, the solutions, the
adjoint by integration by parts and the amplitude equation come out of the generic code, and
that a wrong statement of the adjoint is caught.
"""
from __future__ import annotations

import pytest
import sympy as sp

import problem as P
from derivation import amplitude, expansion, rewrite, secularity, solutions
from derivation.symbols import Fc, chi, ell, fd, omega, s, varphi
from problem.problems import get

DIST = get("distributed-load")


def test_the_straight_filament_solves_the_distributed_problem():
    assert all(sp.simplify(x) == 0 for x in expansion.base_residuals(DIST))
    assert expansion.check_operator_universal(DIST)


def test_the_horizontal_operator_has_the_compression_of_the_load():
    op = secularity.horizontal_operator("expansion", DIST)
    assert set(op.coeffs) == {0, 2, 4}
    assert sp.expand(op.coeffs[2] - Fc * (1 - s)) == 0
    assert op.coeffs[0] == sp.I * omega and op.coeffs[4] == 1
    # the tip force of the paper's problem is a constant: the two operators differ only there
    tip = secularity.horizontal_operator("expansion", get("steady-shear"))
    assert tip.coeffs == {0: sp.I * omega, 2: Fc, 4: 1}


def test_the_odes_are_differentiated_by_leibniz_rule():
    with rewrite.using(DIST):
        fifth = rewrite.reduce(fd(varphi, 5, s))
    # d/ds of varphi'''' = -Fc (1 - s) varphi'' - i omega varphi
    expected = -Fc * (1 - s) * fd(varphi, 3, s) + Fc * fd(varphi, 2, s) - sp.I * omega * fd(varphi, 1, s)
    assert sp.expand(fifth - expected) == 0
    # outside the block the paper's constant-coefficient rule is back
    assert sp.expand(rewrite.reduce(fd(varphi, 5, s)) + Fc * fd(varphi, 3, s)
                     + sp.I * omega * fd(varphi, 1, s)) == 0


def test_the_deflection_first_integral_follows_the_load():
    # (ell''' + a ell' - a' ell)' = ell'''' + a ell'' = s for a = Fc (1 - s), integrated from the tip
    first_integral = (fd(ell, 3, s) + Fc * (1 - s) * fd(ell, 1, s) + Fc * ell(s)
                      - (s**2 - 1) / 2 - Fc * fd(ell, 0, 1))
    with rewrite.using(DIST):
        assert rewrite.vanishes(first_integral)
        assert not rewrite.vanishes(first_integral + s)


def test_the_load_compresses_the_first_order_solution():
    first = solutions.first_order(DIST)
    # the O(eps) load chi along the tangent: F_z = -chi (1 - s), no tip force
    assert sp.expand(first["chi"].F[2] + chi * (1 - s)) == 0
    assert all(x == 0 for x in first["chi"].r)


def test_the_derived_adjoint_is_the_stated_one():
    ap = secularity.adjoint_problem(secularity.horizontal_operator("expansion", DIST))
    corr = secularity.phi_correspondence(ap)
    assert corr.ode_residual == 0 and corr.converse_constant == 0
    assert set(corr.bc_residuals.values()) == {0}
    # psi'''(1) = Fc psi(1): the load's a'(1) = -Fc, where the tip force has psi'''(1) = -Fc psi'(1)
    psi = ap.psi
    assert ap.bcs[secularity.at(psi.diff(s, 3), 1)] == Fc * psi.subs(s, 1)


def test_a_wrong_statement_of_the_adjoint_is_caught(monkeypatch):
    # the tip-force row phi'''(1) + F phi'(1) = 0 in place of phi'''(1) = 0
    wrong = P.with_bc(P.DISTRIBUTED_ADJOINT, 3, P.BC(1, ((P.ONE, 3), (P.F, 1))))
    probs = dict(P.linear_problems("distributed-follower-load"), adjoint=wrong)
    monkeypatch.setattr(P, "linear_problems", lambda kind: probs)
    kind = "distributed-follower-load"
    monkeypatch.delitem(rewrite._TABLES, kind, raising=False)
    rewrite._fd_reduced_in.cache_clear()
    try:
        ap = secularity.adjoint_problem(secularity.horizontal_operator("expansion", DIST))
        corr = secularity.phi_correspondence(ap)
        assert any(v != 0 for v in corr.bc_residuals.values())
    finally:
        rewrite._TABLES.pop(kind, None)
        rewrite._fd_reduced_in.cache_clear()


@pytest.fixture(scope="module")
def result():
    sc = secularity.secularity_condition(secularity.solvability(
        secularity.adjoint_problem(secularity.horizontal_operator("expansion", DIST))))
    return amplitude.amplitude_equation(solutions.fundamental_forcing(DIST), DIST, sc=sc)


def test_the_amplitude_equation_has_the_tip_force_form_and_the_derivation_shows_it(result):
    assert result.checks and all(result.checks.values())
    tip = amplitude.amplitude_equation(solutions.fundamental_forcing(get("steady-shear")),
                                       get("steady-shear"), verify=False)
    assert all(sp.expand(a - b) == 0 for a, b in zip(result.equation_A, tip.equation_A))
    # ... with other quadratures: the load's gamma is not the tip force's
    assert sp.simplify(result.numbers["gamma"] - tip.numbers["gamma"]) != 0
