"""The full model under the distributed follower load (problem ``distributed-load``): its residual
and exact Jacobians, its straight and sheared steady states against the linear problems stated in
``problem`` (read here only, as the independent reference), its threshold, coefficients and Hopf
curves by convergence in N, and its command line."""
import json

import mpmath as mp
import numpy as np
import pytest

import problem
from fullmodel import cli, collocation, model, stability, steady, thresholds
from fullmodel.coefficients import raw_coefficients

D = model.DISTRIBUTED
RNG = np.random.default_rng(7)


def _random_point(N, F):
    u = model.straight_state(N, F, D) + 0.3 * RNG.standard_normal(model.state_size(N))
    ut = RNG.standard_normal(model.state_size(N))
    return u, ut


@pytest.mark.parametrize("actuation", model.ACTUATIONS)
@pytest.mark.parametrize("c", [0.0, 0.5])
def test_jacobians_exact_by_complex_step(actuation, c):
    """R is a polynomial, so its holomorphic extension gives every derivative by a complex step
    Im R(u + i h v) / h exactly up to O(h^2) = 1e-40 and rounding: J v, B v, dR/dF, dR/dG."""
    N, F, G, h = 10, 30.0, 1.7, 1e-20
    u, ut = _random_point(N, F)
    v = RNG.standard_normal(u.size)
    J, B = model.jacobians(u, ut, F, G, c, actuation)
    scale = 1e-13 * (np.abs(J).max() + 1) * np.abs(v).max()

    def cs(**kw):
        a = dict(u=u, ut=ut, force=F, G=G)
        a.update(kw)
        return model.residual(a["u"], a["ut"], a["force"], a["G"], c, actuation).imag / h
    assert np.abs(cs(u=u + 1j * h * v) - J @ v).max() < scale
    assert np.abs(cs(ut=ut + 1j * h * v) - B @ v).max() < scale
    assert np.abs(cs(force=F + 1j * h) - model.residual_dforce(u, actuation)).max() < 1e-13
    assert np.abs(cs(G=G + 1j * h) - model.residual_dG(u, c)).max() < 1e-13
    # the load does enter: the two actuations differ in the Fint rows only
    other = [a for a in model.ACTUATIONS if a != actuation][0]
    diff = model.residual(u, ut, F, G, c, actuation) - model.residual(u, ut, F, G, c, other)
    rows = np.flatnonzero(np.abs(diff) > 0)
    assert rows.size and np.all((rows >= 6 * (N + 1)) & (rows < 9 * (N + 1)))


def test_straight_state_carries_the_tension_of_the_load():
    N, F = 12, 50.0
    u = model.straight_state(N, F, D)
    assert np.abs(model.residual(u, 0 * u, F, 0.0, 0.5, D)).max() < 1e-11
    f = model.unpack(u)
    assert np.allclose(f[8], -F * (1 - model.nodes(N)), rtol=0, atol=1e-14)
    assert f[8, -1] == 0                        # no tip force
    with pytest.raises(ValueError, match="unknown actuation"):
        model.residual(u, 0 * u, F, 0.0, 0.5, "tip")


def _ell_tip(F, N=40):
    """ell(1) of problem.DISTRIBUTED_DEFLECTION (ell'''' + F (1 - s) ell'' = s, clamp, free end),
    by a collocation of its rows of its own: the reference for the sheared state's tip."""
    lp = problem.DISTRIBUTED_DEFLECTION
    Dm = collocation.diff_matrix(N)
    s = collocation.nodes(N)
    A = sum(np.diag([problem.value(cf, {"F": F, "s": x}) for x in s]) @ np.linalg.matrix_power(Dm, k)
            for k, cf in enumerate(lp.ode) if cf)
    rhs = np.polynomial.polynomial.polyval(s, [float(q) for q in lp.source])
    rows = [0, 1, N - 1, N]
    for i, bc in zip(rows, lp.bcs):
        (cf, k), = bc.terms
        A[i] = np.linalg.matrix_power(Dm, k)[0 if bc.point == 0 else N]
        rhs[i] = 0.0
    return np.linalg.solve(A, rhs)[-1]


def test_sheared_steady_state_tip_is_the_linear_deflection_to_O_G3():
    """x(1) = G ell(1) + O(G^3) (the problem is odd in G): the error falls like G^3."""
    F, N = 40.0, 24
    ell1 = _ell_tip(F)
    errs = [abs(steady.tip_deflection(steady.steady_state(N, F, G, 0.5, actuation=D)) - G * ell1)
            for G in (0.4, 0.2)]
    assert 7.5 < errs[0] / errs[1] < 8.5, errs


def _free_end_determinant(F, lam, K=300):
    """det of (f''(1), f'''(1)) over the clamped solutions (f''(0), f'''(0)) = (1, 0), (0, 1) of
    problem.DISTRIBUTED_MODE's ODE, by its Taylor series (an entire function) in mpmath."""
    ode = problem.DISTRIBUTED_MODE.ode
    assert str(ode[2]) == "F - F*s" and str(ode[0]) == "lambda" and not ode[1] and not ode[3]
    cols = []
    for a2, a3 in ((1, 0), (0, 1)):
        a = [mp.mpc(0)] * (K + 5)
        a[2], a[3] = a2, a3
        for k in range(K):      # f'''' = -lambda f - F (1 - s) f''
            a[k + 4] = (-lam * a[k] - F * ((k + 2) * (k + 1) * a[k + 2] - (k + 1) * k * a[k + 1])) \
                / ((k + 4) * (k + 3) * (k + 2) * (k + 1))
        cols.append((sum(k * (k - 1) * a[k] for k in range(2, K + 4)),
                     sum(k * (k - 1) * (k - 2) * a[k] for k in range(3, K + 4))))
    return cols[0][0] * cols[1][1] - cols[0][1] * cols[1][0]


@pytest.fixture(scope="module")
def coefs():
    return {N: raw_coefficients(0.5, N, D) for N in (32, 40)}


def test_threshold_is_the_root_of_the_linear_problem(coefs):
    """Fc, omega of the full model agree with the Hopf point of problem.DISTRIBUTED_MODE (a root
    of its free-end determinant, found by mpmath at 30 digits) to 1e-11 relative."""
    Fc, om = coefs[40]["Fc"], coefs[40]["omega"]
    with mp.workdps(30):
        root = mp.findroot(lambda F, w: [mp.re(_free_end_determinant(F, 1j * w)),
                                         mp.im(_free_end_determinant(F, 1j * w))],
                           (mp.mpf(Fc) * (1 + 1e-6), mp.mpf(om) * (1 - 1e-6)))
        F_ref, om_ref = float(root[0]), float(root[1])
    assert abs(Fc - F_ref) < 1e-11 * F_ref and abs(om - om_ref) < 1e-11 * om_ref
    # and it is a threshold the tip force's differs from (the load acts along the filament)
    assert abs(Fc - stability.threshold_G0(24)[0]) > 10


def test_coefficients_converge_in_N(coefs):
    """Every coefficient at N = 32 and 40 agrees to better than the accuracy the comparison with
    the pipeline needs (gamma, xi 1e-8, alpha, beta 1e-6 relative), with a margin of 100."""
    lo, hi = coefs[32], coefs[40]
    for k, tol in (("Fc", 1e-12), ("omega", 1e-12), ("gamma", 1e-10), ("xi_par", 1e-10),
                   ("xi_perp", 1e-10), ("alpha", 1e-8), ("beta", 1e-8)):
        assert abs(hi[k] - lo[k]) < tol * abs(hi[k]), (k, hi[k], lo[k])
    assert hi["gamma"].real > 0 and hi["beta"].real < 0        # supercritical Hopf


def test_hopf_curves_approach_parabolas_like_G_squared(coefs):
    N = 32
    c = coefs[N]
    for block in ("in", "out"):
        xi = c["xi_par" if block == "in" else "xi_perp"]
        curve = thresholds.hopf_curve(block, [0.5, 1.0, 2.0], N=N, actuation=D)
        assert curve["leading"] == [True] * 3 and curve["stopped"] is None
        err = thresholds.parabola_error(curve["G"], curve["F"], c["Fc"], xi.real, c["gamma"].real)
        r = err[1:] / err[:-1]
        assert np.all(np.abs(r - 4) < 0.2), r


def _run(capsys, *argv):
    rc = cli.main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def test_eigenvalues_command_names_the_load(capsys):
    rc, out, err = _run(capsys, "eigenvalues", "--scenario", "distributed-load", "--F", "80",
                        "--N", "32", "--k", "2", "--json")
    assert rc == 0 and err == ""
    d = json.loads(out)
    assert d["scenario"] == "distributed-load" and "B/L^3" in d["load"]
    assert "per unit length" in d["load"]
    lam = d["eigenvalues"]["out"][0]
    assert float(lam["re"]) > 0 and lam["error"] < 1e-9      # F = 80 > Fc of the load


def test_coefficients_command(capsys):
    rc, out, err = _run(capsys, "coefficients", "--scenario", "distributed-load", "--json")
    assert rc == 0
    d = json.loads(out)
    assert d["resolution"] == {"N": 40, "N_check": 30}      # the distributed load's default
    v = d["values"]
    assert set(v) == {"Fc", "omega", "gamma", "xi_par", "xi_perp", "alpha", "beta"}
    assert "B/L^3" in v["Fc"]["meaning"] and "B/L^3" in d["load"]
    assert all(e["error"] < 1e-6 * max(abs(float(e["re"])), abs(float(e.get("im", 0))))
               for e in v.values())



def test_alpha_beta_without_the_normal_form(capsys):
    """Exact circular whirling (beta) and planar beating (alpha + beta), extrapolated to zero
    amplitude, agree with the normal form's alpha, beta far below the pipeline comparison's 1e-6."""
    rc, out, err = _run(capsys, "coefficients", "--scenario", "distributed-load", "--N", "24",
                        "--checks", "--json")
    assert rc == 0, err
    rel = json.loads(out)["independent_checks"]["relative_difference_from_normal_form"]
    assert rel["beta"] < 1e-9 and rel["alpha"] < 1e-7, rel


def test_linearly_stable_run_answered_from_the_eigenvalues(capsys):
    rc, out, err = _run(capsys, "run", "--scenario", "distributed-load", "--dF", "-2", "--G", "1",
                        "--N", "20", "--json")
    assert rc == 0, err
    d = json.loads(out)
    assert d["method"] == "linear stability" and d["state"] == "steady deflection"
    assert d["scenario"] == "distributed-load" and "B/L^3" in d["load"]
    assert abs(d["full_model"]["Fc"] - raw_coefficients(0.5, 20, D)["Fc"]) < 1e-5


def test_planar_run_settles_to_beating_of_its_own_amplitude():
    """At dF = 1 above the load's own Fc the planar run beats with |A|^2 = gamma_r dF /
    -(alpha_r + beta_r) (the full model's own coefficients, eq. (amplitude steady)) up to the
    O(dF) correction, here ~1 % of |A|."""
    from fullmodel import runs
    cfg = runs.RunConfig(N=14, steps_per_period=12, planar=True, actuation=D)
    r = runs.run(1.0, 0.0, cfg)
    assert r["verdict"]["state"] == "longitudinal beating" and r["verdict"]["settled"]
    own = raw_coefficients(0.5, 24, D)
    A2 = own["gamma"].real / -(own["alpha"] + own["beta"]).real
    assert abs(r["verdict"]["modA"] / np.sqrt(A2) - 1) < 0.03
    # the compiled stepper and the numpy reference take the same steps to the Newton tolerance
    ref = runs.run(1.0, 0.0, runs.RunConfig(N=14, steps_per_period=12, planar=True, actuation=D,
                                            stepper="reference"))
    assert ref["verdict"]["state"] == r["verdict"]["state"]
    assert abs(ref["verdict"]["modA"] - r["verdict"]["modA"]) < 1e-6 * r["verdict"]["modA"]


@pytest.mark.parametrize("planar", [False, True])
def test_compiled_residual_and_jacobians_match_model(planar):
    """residual.c under the load against model's numpy functions, to rounding (as the tip
    force's in test_fullmodel_compiled.py): R, J, E and the pointwise coefficients."""
    from fullmodel import compiled, runs
    N, F, G, c = 12, 70.0, 1.3, 0.5
    idx = runs.planar_restriction(N) if planar else np.arange(model.state_size(N))
    p = compiled.Problem(N, F, G, c, idx if planar else None, actuation=D)
    u, ut = _random_point(N, F)
    u, ut = 0.1 * u + 0.9 * model.straight_state(N, F, D), 0.1 * ut
    f, ft = np.zeros_like(u), np.zeros_like(ut)
    f[idx], ft[idx] = u[idx], ut[idx]
    R0 = model.residual(f, ft, F, G, c, D)[idx]
    J0, E0 = model.jacobians(f, ft, F, G, c, D)
    sub = np.ix_(idx, idx)
    assert np.abs(p.residual(f[idx], ft[idx]) - R0).max() < 1e-10 * (1 + np.abs(R0).max())
    J1, E1 = p.jacobians(f[idx], ft[idx])
    assert np.abs(J1 - J0[sub]).max() <= 8 * np.finfo(float).eps * np.abs(J0).max()
    assert np.abs(E1 - E0[sub]).max() <= 8 * np.finfo(float).eps
    P, Ep = p.pointwise(f[idx], ft[idx])
    n = N + 1
    # the tip rows of Fint: d/dFint(1) only (no tip force)
    assert np.all(P[6:9, :, N] == 0)
    assert np.allclose(P[6:9, 3:6, 0], J0.reshape(12, n, 12, n)[6:9, 0, 3:6, 0], rtol=0,
                       atol=1e-13 * F)


def test_coefficients_agree_with_the_pipeline(coefs):
    """The full model's coefficients of the load (N = 40) against the pipeline's (read from
    generated/coefficients_distributed_load.json only to compare): gamma, xi to 1e-8 and alpha,
    beta to 1e-6 relative, each within ten times the difference between N = 32 and 40."""
    from pathlib import Path
    path = Path(__file__).resolve().parents[2] / "generated" / "coefficients_distributed_load.json"
    ref = json.loads(path.read_text())["values"]
    for k, tol in (("Fc", 1e-12), ("omega", 1e-12), ("gamma", 1e-8), ("xi_par", 1e-8),
                   ("xi_perp", 1e-8), ("alpha", 1e-6), ("beta", 1e-6)):
        z = complex(float(ref[k]["re"]), float(ref[k].get("im") or 0))
        diff = abs(complex(coefs[40][k]) - z)
        assert diff <= tol * abs(z), (k, coefs[40][k], z)
        est = abs(complex(coefs[40][k]) - complex(coefs[32][k]))
        assert diff <= 10 * max(est, 1e-15 * abs(z)), (k, diff, est)
