"""The next order's linear coefficients against the full model's critical eigenvalue.

The linear part of the corrected equation along e_x is
gamma dF - xi_par G^2 + gamma2 dF^2 + eta_par dF G^2 + zeta_par G^4 (derivation.next_order.
model_equation), so with lambda(F, G) the eigenvalue of the full model's in-plane (par) or
out-of-plane (perp) block near i omega: gamma2 = (1/2) d^2 lambda/dF^2 at G = 0, eta =
d/dF of the G^2 coefficient at Fc, zeta the G^4 coefficient at Fc.  Finite differences of
several steps, Richardson-extrapolated (gamma2, eta), and a least-squares polynomial in G^2
(zeta); the tolerances are what the differences' measured convergence supports at N = 24.
"""
from __future__ import annotations

import numpy as np
import pytest

from fullmodel import model, stability as S, steady
from numerics import order2

N, C = 24, 0.5


@pytest.fixture(scope="module")
def ours():
    import json

    from artifacts import GENERATED
    doc = json.loads((GENERATED / "integrands_order2.json").read_text())
    b = order2.Build(doc, 20)
    return {n: complex(b.value(doc["coefficients"][n]))
            for n in ("gamma2", "eta_par", "eta_perp", "zeta_par", "zeta_perp")}


@pytest.fixture(scope="module")
def critical():
    Fc, om, _ = S.threshold_G0(N)
    return Fc, om, S.critical_eigenpairs(N, Fc, C)


def test_gamma2_is_half_the_second_force_derivative(ours, critical):
    Fc, om, pairs = critical
    lam0, x0 = pairs["out"]

    def lam(F):
        u = model.straight_state(N, F)
        J, B = S.pencil(u, F, 0.0, C, "out")
        return S.eigenpair(J, B, lam0, x0)[0]

    d2 = {h: (lam(Fc + h) - 2 * lam(Fc) + lam(Fc - h)) / (2 * h * h) for h in (0.2, 0.1, 0.05)}
    rich = {h: (4 * d2[h / 2] - d2[h]) / 3 for h in (0.2, 0.1)}    # O(h^2) error removed
    g2 = ours["gamma2"]
    # the raw differences converge like h^2 towards gamma2, the extrapolated ones closer still
    assert abs(d2[0.05] - g2) < abs(d2[0.1] - g2) < abs(d2[0.2] - g2)
    assert abs(rich[0.1] - g2) < 1e-7 * abs(g2)


@pytest.mark.parametrize("block,side", [("in", "par"), ("out", "perp")])
def test_eta_and_zeta_from_the_shear_expansion(ours, critical, block, side):
    Fc, om, pairs = critical
    # eta: d/dF of the G^2 coefficient lambda_2(F) (stability.shear_rate2), central differences
    l2 = {h: [S.shear_rate2(N, Fc + s * h, C, block)[2] for s in (1, -1)] for h in (0.1, 0.05)}
    d = {h: (a - b) / (2 * h) for h, (a, b) in l2.items()}
    eta = (4 * d[0.05] - d[0.1]) / 3
    assert abs(eta - ours[f"eta_{side}"]) < 2e-7 * abs(ours[f"eta_{side}"]), (eta, ours[f"eta_{side}"])
    # zeta: the G^4 coefficient of lambda(G) - i omega at Fc, along the steady branch in G
    lam0, x0 = pairs[block]
    Gs = np.array([2.0, 3.0, 4.0, 5.0, 6.0, 7.0])
    lams, u, gp = [], None, 0.0
    for G in Gs:
        u = steady.steady_state(N, Fc, G, C, guess=u, G_guess=gp)
        gp = G
        J, B = S.pencil(u, Fc, G, C, block)
        lam0, x0 = S.eigenpair(J, B, lam0, x0)
        lams.append(lam0 - 1j * om)
    A = np.vstack([Gs ** 2, Gs ** 4, Gs ** 6, Gs ** 8]).T
    co = np.linalg.lstsq(A, np.array(lams), rcond=None)[0]
    zeta = ours[f"zeta_{side}"]
    assert abs(co[1] - zeta) < 1e-5 * abs(zeta), (co[1], zeta)
