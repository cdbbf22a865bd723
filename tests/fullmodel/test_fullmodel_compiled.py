"""The compiled full model (fullmodel/compiled.py, residual.c) against the numpy model, and the
compiled Radau IIA stepper against the reference one."""
import math

import numpy as np
import pytest

from fullmodel import compiled, model, runs, timestep
from fullmodel.collocation import diff_matrix

EPS = np.finfo(float).eps


def _state(N, rng, amp):
    """A random state near the straight one (all twelve fields perturbed) and a random slope."""
    u = model.straight_state(N, 30.0) + amp * rng.standard_normal(model.state_size(N))
    return u, amp * rng.standard_normal(u.size)


def _residual_scale(N, u, ut, force, G):
    """Size of the largest term a residual entry sums (n + 4 of them, each rounded): the scale
    of its rounding error."""
    a, at = np.abs(u).max(), np.abs(ut).max()
    return (np.abs(diff_matrix(N)).sum(1).max() * a + 3 * a * a + (at + abs(G) * a) * (1 + a * a)
            + abs(force) * a + 1.0)


CASES = [(8, 0.0, 0.5, 0.3), (12, 2.3, 0.3, 1.0), (16, 7.0, 0.9, 0.05), (16, 0.5, 0.0, 0.2)]


@pytest.mark.parametrize("N, G, c, amp", CASES)
def test_residual_and_jacobians_match_model(N, G, c, amp):
    rng = np.random.default_rng(N + int(10 * G))
    p = compiled.Problem(N, 30.0, G, c)
    for _ in range(3):
        u, ut = _state(N, rng, amp)
        R0 = model.residual(u, ut, 30.0, G, c)
        R1 = p.residual(u, ut)
        bound = 4 * (N + 5) * EPS * _residual_scale(N, u, ut, 30.0, G)
        assert np.abs(R1 - R0).max() <= bound
        J0, E0 = model.jacobians(u, ut, 30.0, G, c)
        J1, E1 = p.jacobians(u, ut)
        # every entry is a product or sum of at most four rounded terms
        assert np.abs(J1 - J0).max() <= 8 * EPS * np.abs(J0).max()
        assert np.abs(E1 - E0).max() <= 8 * EPS * np.abs(E0).max()
        # a batch is the rows one by one
        U, Ut = np.stack([u, 2 * u]), np.stack([ut, -ut])
        assert np.array_equal(p.residuals(U, Ut)[1], p.residual(2 * u, -ut))


def test_planar_restriction_matches_model():
    N, G, c = 12, 1.5, 0.5
    idx = runs.planar_restriction(N)
    rng = np.random.default_rng(3)
    p = compiled.Problem(N, 30.0, G, c, idx)
    u, ut = _state(N, rng, 0.1)
    f, ft = np.zeros_like(u), np.zeros_like(ut)
    f[idx], ft[idx] = u[idx], ut[idx]
    R0 = model.residual(f, ft, 30.0, G, c)[idx]
    assert np.abs(p.residual(u[idx], ut[idx]) - R0).max() <= (
        4 * (N + 5) * EPS * _residual_scale(N, f, ft, 30.0, G))
    J0, E0 = model.jacobians(f, ft, 30.0, G, c)
    J1, E1 = p.jacobians(u[idx], ut[idx])
    assert np.abs(J1 - J0[np.ix_(idx, idx)]).max() <= 8 * EPS * np.abs(J0).max()
    assert np.abs(E1 - E0[np.ix_(idx, idx)]).max() <= 4 * EPS


def test_complex_states_are_refused():
    p = compiled.Problem(8, 30.0, 0.0, 0.5)
    u = model.straight_state(8, 30.0).astype(complex)
    with pytest.raises(TypeError, match="complex"):
        p.residual(u, np.zeros_like(u))


def test_pointwise_coefficients_rebuild_the_jacobians():
    """J = (Da or Db on each component) + P pointwise, E = Ep pointwise: the structure the
    Schur factorisation relies on, checked entry by entry against model.jacobians."""
    N, G, c, force = 10, 1.2, 0.5, 25.0
    n = N + 1
    rng = np.random.default_rng(5)
    u, ut = _state(N, rng, 0.2)
    p = compiled.Problem(N, force, G, c)
    P, Ep = p.pointwise(u, ut)
    Db = diff_matrix(N).copy()
    Db[-1] = np.eye(n)[-1]
    J = np.zeros((12, n, 12, n))
    E = np.zeros((12, n, 12, n))
    i = np.arange(n)
    for k in range(12):
        J[k, :, k, :] = p.Da if k < 6 else Db
        for l in range(12):
            J[k, i, l, i] += P[k, l]
    for a in range(3):
        for b in range(3):
            E[6 + a, i, b, i] = Ep[a, b]
    J0, E0 = model.jacobians(u, ut, force, G, c)
    assert np.abs(J.reshape(J0.shape) - J0).max() <= 8 * EPS * np.abs(J0).max()
    assert np.abs(E.reshape(E0.shape) - E0).max() <= 4 * EPS      # |E| <= 1


@pytest.mark.parametrize("planar", [False, True])
@pytest.mark.parametrize("sigma", [2600.0, 1900.0 + 1500.0j, -3.0 + 0.5j])
def test_structured_solve_is_backward_stable(planar, sigma):
    """x = (J + sigma E)^{-1} b through the Schur complement: residual of the dense system at
    the level of rounding (normwise backward error below 1e3 eps), and x equal to the dense
    LU's solution within the condition number's amplification of that."""
    N = 12
    idx = runs.planar_restriction(N) if planar else None
    rng = np.random.default_rng(7)
    p = compiled.Problem(N, 30.0, 0.8, 0.5, idx)
    u, ut = _state(N, rng, 0.05)
    if idx is not None:
        u, ut = u[idx], ut[idx]
    J, E = p.jacobians(u, ut)
    A = J + sigma * E
    F = p.factor(*p.pointwise(u, ut), sigma)
    b = rng.standard_normal(p.m) * (1 if isinstance(sigma, float) else 1 - 0.7j)
    x = p.solve(F, b)
    nA = np.abs(A).sum(1).max()
    backward = np.abs(A @ x - b).max() / (nA * np.abs(x).max() + np.abs(b).max())
    assert backward < 1e3 * EPS
    x0 = np.linalg.solve(A, b)
    assert np.abs(x - x0).max() <= 1e3 * EPS * np.linalg.cond(A, np.inf) * np.abs(x0).max()


def test_singular_newton_matrix_is_reported():
    """A matrix with an exactly zero row (the t_x wall row: e_0 of Da cancelled by a pointwise
    -1) has an exactly singular Schur complement: refused, not solved."""
    p = compiled.Problem(8, 30.0, 0.0, 0.5)
    P, Ep = p.pointwise(model.straight_state(8, 30.0), np.zeros(p.m))
    P = np.zeros_like(P)
    P[3, 3, 0] = -1.0
    for sigma in (0.0, 1.0 + 1.0j):
        with pytest.raises(compiled.SingularFactor):
            p.factor(P, Ep, sigma)


def _whirl_start(N):
    """A state on the way to the whirl: the straight state plus the neutral mode (dF = 0.1)."""
    own = runs.own_scales(N)
    lam, vx, vy = runs.linear_modes(N, own.Fc, own.omega)
    u0 = model.straight_state(N, own.Fc)
    A = np.array([0.01, 0.01j])
    u = u0 + runs.perturbation(A, (vx, vy))
    ut = 2 * (A[0] * lam * vx + A[1] * lam * vy).real
    return own, u, ut


@pytest.mark.parametrize("policy", [dict(jacobian="midpoint", refresh_every=2),
                                    dict(jacobian="lazy")])
def test_compiled_stepper_follows_the_reference(policy):
    """Same scheme, same policy: the trajectories differ by Newton's stopping error only.

    Each step solves its stage equations to newton_tol in the weighted norm; near the Hopf point
    the step map neither grows nor damps the difference much over 60 steps, so the two
    trajectories stay within (steps) x 2 newton_tol in that norm.
    """
    N, n_steps, tol = 12, 60, 1e-10
    own, u, ut = _whirl_start(N)
    force = own.Fc + 0.1
    h = 2 * math.pi / own.omega / 24
    res, jac = runs._problem(force, 0.0, 0.5, N, None)
    w = runs._weights(N, None)
    opts = dict(newton_tol=tol, weights=w, **policy)
    ref = compiled.make_stepper("reference", N, force, 0.0, 0.5, None, res, jac, h, **opts)
    new = compiled.make_stepper("compiled", N, force, 0.0, 0.5, None, res, jac, h, **opts)
    assert type(ref) is timestep.Radau5 and type(new) is timestep.CompiledRadau5
    ur, utr, uc, utc = u, ut, u, ut
    worst = 0.0
    for _ in range(n_steps):
        ur, utr = ref.step(ur, utr)
        uc, utc = new.step(uc, utc)
        worst = max(worst, float(np.max(np.abs(uc - ur) / w(ur))))
    assert worst <= 2 * n_steps * tol
    # the motion is real (the tip moved by many tolerances), so the agreement is not trivial
    assert np.abs(model.tip_position(ur)[:2] - model.tip_position(u)[:2]).max() > 1e-3
    assert new.stats.steps == ref.stats.steps == n_steps
    assert new.stats.rejected == ref.stats.rejected


def test_compiled_stepper_planar_in_shear():
    """The planar (xz) restriction in shear (G = 2: the start is no steady state, so the flow
    bends the filament): the compiled stepper on idx follows the reference on it."""
    N, n_steps, tol, G = 12, 30, 1e-10, 2.0
    own, u, ut = _whirl_start(N)
    idx = runs.planar_restriction(N)
    u, ut = u[idx], ut[idx]
    force = own.Fc + 0.1
    h = 2 * math.pi / own.omega / 24
    res, jac = runs._problem(force, G, 0.5, N, idx)
    w = runs._weights(N, idx)
    opts = dict(newton_tol=tol, weights=w, jacobian="midpoint", refresh_every=2)
    ref = compiled.make_stepper("reference", N, force, G, 0.5, idx, res, jac, h, **opts)
    new = compiled.make_stepper("compiled", N, force, G, 0.5, idx, res, jac, h, **opts)
    _, ur, _ = timestep.integrate(ref, u, ut, 0.0, n_steps)
    _, uc, _ = timestep.integrate(new, u, ut, 0.0, n_steps)
    assert np.max(np.abs(uc - ur) / w(ur)) <= 2 * n_steps * tol
    assert np.abs(uc - u).max() > 1e-4


def test_fallback_without_compiler_says_so(monkeypatch, capsys):
    monkeypatch.setattr(compiled, "_NOTICE", [])
    monkeypatch.setattr(compiled, "available", lambda: (False, "no C compiler found"))
    N = 8
    res, jac = runs._problem(30.0, 0.0, 0.5, N, None)
    st = compiled.make_stepper("compiled", N, 30.0, 0.0, 0.5, None, res, jac, 0.01)
    assert type(st) is timestep.Radau5
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith("fullmodel: notice: compiled residual unavailable")
    with pytest.raises(ValueError, match="unknown stepper"):
        compiled.make_stepper("fast", N, 30.0, 0.0, 0.5, None, res, jac, 0.01)


def test_missing_compiler_is_unavailable(monkeypatch):
    monkeypatch.setattr(compiled, "_LIB", {})
    monkeypatch.setenv("CC", "no-such-compiler-anywhere")
    ok, why = compiled.available()
    assert not ok and "no C compiler" in why


def test_library_is_cached_by_content_hash():
    lib = compiled.library()
    assert compiled.library() is lib
    name = lib._name.rsplit("/", 1)[-1]
    assert name.startswith("fullmodel_residual_") and name.endswith(".so")
