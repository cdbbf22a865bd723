"""Periodic orbits of the full model (fullmodel.orbits, periodic): each claim checked by a second method.

* the Fourier-collocation orbit of circular whirling equals the rotating-frame solution (exact in
  time): radius, frequency, and the Floquet exponents of Hill's method equal the rotating frame's
  eigenvalues;
* the structured (Woodbury) factorisation solves what the sparse LU solves;
* fixed-force and fixed-amplitude beating orbits are the same orbits;
* the tip observables' extrema are the interpolant's, not a grid's;
* the error of an orbit falls spectrally with n_t;
* the trivial exponents are named by symmetry, and the stability verdicts are the paper's
  (beating unstable in space, stable in its plane).
"""
from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse.linalg as spla

from fullmodel import beating, model, orbits, periodic
from fullmodel.normalform import critical_modes
from fullmodel.stability import threshold_G0

N, C, DF = 16, 0.5, 0.2


@pytest.fixture(scope="module")
def own():
    return threshold_G0(N, C)[:2]


@pytest.fixture(scope="module")
def rotating(own):
    return periodic.rotating_seed(DF, N, C, own)


def test_whirling_orbit_is_the_rotating_wave(rotating):
    u, Om, F = rotating
    U, Omega = orbits.sample_rotating(u, Om, 8)
    # start the Newton iteration away from the solution: it must come back to it
    o = orbits.solve_orbit(N, 8, F, 0.0, C, U * (1 + 1e-3), Omega * (1 + 1e-4))
    ob = orbits.tip_observables(o)
    rho = float(np.hypot(u[N], u[2 * N + 1]))
    assert abs(ob["radius_mean"] - rho) < 1e-11 * rho
    assert ob["radius_max"] - ob["radius_min"] < 1e-11 * rho
    assert abs(o.Omega - abs(Om)) < 1e-10 * abs(Om)


def test_hill_floquet_equals_rotating_frame(rotating):
    u, Om, F = rotating
    U, Omega = orbits.sample_rotating(u, Om, 12)
    o = orbits.solve_orbit(N, 12, F, 0.0, C, U, Omega)
    hill = orbits.floquet(o)
    frame = orbits.rotating_floquet(N, F, C, u, Om)
    free_h = hill.exponents[~hill.trivial]
    free_f = frame.exponents[~frame.trivial]
    assert len(free_h) == 3
    # each against the nearest (a sort could pair a conjugate pair crosswise)
    assert max(np.abs(free_f - z).min() for z in free_h) < 1e-7
    assert hill.names.count("time shift (= rotation)") == 1
    assert np.all(free_h.real < 0)            # circular whirling is stable (paper Sec. 4)


def test_structured_solve_equals_sparse_lu(rotating):
    u, Om, F = rotating
    U, Omega = orbits.sample_rotating(u, Om, 8)
    ix = np.arange(model.state_size(N))
    _, K, _, M, (Jus, Jts) = orbits.orbit_matrices(U, Omega, F, 0.0, C, ix, dense=True)
    rng = np.random.default_rng(1)
    b = rng.standard_normal(K.shape[0])
    # K itself is singular on an orbit (its time shift): the shifted pencil is what is solved
    for sigma in (0.05, 1.0):
        x = orbits.OrbitLU(Jus, Jts, Omega, sigma).solve(b)
        y = spla.splu((K + sigma * M).tocsc()).solve(b)
        assert np.abs(x - y).max() < 1e-8 * np.abs(y).max()


def test_fixed_force_and_fixed_amplitude_beating_agree(own):
    Fc, omega = own
    modes = critical_modes(N, Fc, C)
    a = 0.05
    U, Om, F = beating.beating_orbit(N, 8, a, C, Fc, omega, modes)
    o = orbits.solve_orbit(N, 8, F, 0.0, C, U * 1.001, Om, block="in")
    X1 = np.fft.fft(o.U[:, N])[1] / 8
    assert abs(abs(X1) - a) < 1e-10
    assert abs(o.Omega - Om) < 1e-9 * Om


def test_extrema_are_the_interpolants():
    n_t = 12
    tau = 2 * np.pi * np.arange(n_t) / n_t
    x = 0.3 * np.cos(tau + 0.37) + 0.05 * np.cos(2 * tau - 1.1)
    U = np.zeros((n_t, model.state_size(N)))
    U[:, N] = x
    o = orbits.Orbit(N, n_t, 0.0, 0.0, C, "all", U, 1.0)
    fine = np.linspace(0, 2 * np.pi, 2_000_001)
    exact = np.abs(0.3 * np.cos(fine + 0.37) + 0.05 * np.cos(2 * fine - 1.1)).max()
    ob = orbits.tip_observables(o, fine=64)
    assert abs(ob["max_abs_x"] - exact) < 1e-12


def test_orbit_error_falls_spectrally_with_n_t(own):
    vals = {}
    for n_t in (8, 12, 16, 24):
        o = periodic.seed("beating", 0.6, N, n_t, C, own)
        vals[n_t] = orbits.tip_observables(o)["max_abs_x"]
    err = [abs(vals[n] - vals[24]) for n in (8, 12, 16)]
    assert err[0] > 10 * err[1] > 0 and err[1] > 10 * err[2]


def test_beating_is_unstable_in_space_and_stable_in_its_plane(own):
    o = periodic.seed("beating", DF, N, 16, C, own)
    in_plane = orbits.floquet(o)
    space = orbits.floquet(periodic.in_space(o))
    assert in_plane.names.count("time shift") == 1 and in_plane.leading.real < 0
    assert sorted(n for n in space.names if n) == ["rotation", "time shift"]
    assert space.leading.real > 0.1           # the out-of-plane instability (paper Sec. 4)


def test_orbit_report_whirling_against_the_secant_reference():
    from fullmodel.runs import exact_whirling, own_scales
    r = periodic.orbit_report("whirling", DF, 0.0, N=N, N_check=N + 4, tol=1.0)   # no ladder
    rho, nu = exact_whirling(N, DF, own_scales(N, C), C)
    assert abs(r["observables"]["radius_mean"] - rho) < 1e-10 * rho
    assert abs(r["nu"] - nu) < 1e-8
    assert r["errors"]["radius_mean"] < 1e-5 * rho      # N = 16 against 20: a few digits less
    assert r["stability"] == "stable"


def test_the_resolution_ladder_climbs_until_the_answer_is_stable():
    r = periodic.orbit_report("whirling", DF, 0.0, N=N)
    ladder = r["resolution"]["ladder"]
    assert ladder[0]["relative_difference"] > 1e-8          # N = 16 against 20: not yet
    assert r["resolution"]["converged"] and ladder[-1]["relative_difference"] <= 1e-8
    assert r["resolution"]["N"] == ladder[-1]["N"] > N
    assert r["errors"]["radius_mean"] <= 1e-8 * r["observables"]["radius_mean"]


def test_kinds_refuse_the_wrong_shear():
    with pytest.raises(ValueError, match="G = 0 state"):
        periodic.orbit_at("whirling", DF, 1.0, N=N)
    with pytest.raises(ValueError, match="G > 0"):
        periodic.orbit_at("transverse", DF, 0.0, N=N)
    with pytest.raises(ValueError, match="dF > 0"):
        periodic.seed("beating", -0.1, N, 8, C)
