"""The oscillatory-shear scenario: derivation, kappa, numerics, the forced kernel.

Hand-typed references here (never library code): the expected structure of the forced amplitude
equation, the expected quadrature Lambda kappa = -(1/2) int_0^1 s phi*' ds, and a numpy
transcription of the rotating-frame equation.
"""
import json
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

ROOT = Path(__file__).resolve().parent.parent
GEN = ROOT / "generated"


def _run(*args, timeout=300):
    return subprocess.run([sys.executable, "-m", *args], cwd=ROOT, capture_output=True, text=True,
                          timeout=timeout)


# --- derivation (in process; the expansion is cached per scenario) ----------------------------
@pytest.fixture(scope="module")
def forced_result():
    from derivation import amplitude, scenarios, secularity, solutions
    sc = secularity.secularity_condition(secularity.solvability(
        secularity.adjoint_problem(secularity.horizontal_operator("expansion", False))))
    fund = solutions.fundamental_forcing(scenarios.OSCILLATORY)
    return amplitude.amplitude_equation(fund, shear=False, sc=sc), fund


def test_flow_forcing_is_the_only_new_term(forced_result):
    """The O(eps^3/2) fundamental forcing is the shear-free one plus -(h P / 2) s e_x in the force
    balance (eq. kappa), nothing in the moment, constitutive or tip conditions."""
    from derivation import solutions
    from derivation.scenarios import OSCILLATORY, P, h
    from derivation.symbols import s
    res, fund = forced_result
    free = solutions.fundamental_forcing(False)
    diff = {k: tuple(sp.expand(a - b) for a, b in zip(fund[k], free[k])) for k in ("f2", "f3", "f4", "h")}
    assert diff["f2"] == (sp.expand(-h * P * s / 2), 0, 0)
    assert all(x == 0 for k in ("f3", "f4", "h") for x in diff[k])
    parts = solutions.fundamental_parts(OSCILLATORY)
    assert parts["f2"]["flow"][0] == sp.expand(-h * P * s / 2)


def test_forced_amplitude_equation_structure(forced_result):
    """dW/dT = alpha W*(W.W) + beta W (W*.W) + gamma chi W + kappa h P e_x, checked against the
    projection, and rescaled to dA/dt = ... + kappa G_o e^(i(Omega - omega)t) e_x."""
    from derivation.amplitude import A_x, A_y, Ac_x, Ac_y, alpha, beta, dF, gamma, kappa
    from derivation.scenarios import Ef, Go
    res, _ = forced_result
    AA = A_x**2 + A_y**2
    nA = A_x * Ac_x + A_y * Ac_y
    want = (alpha * Ac_x * AA + beta * A_x * nA + gamma * dF * A_x + kappa * Go * Ef,
            alpha * Ac_y * AA + beta * A_y * nA + gamma * dF * A_y)
    assert all(sp.expand(a - b) == 0 for a, b in zip(res.equation_A, want))
    assert all(v is True for v in res.checks.values())
    assert "no P*h in y component (the flow is along e_x)" in res.checks


def test_kappa_quadrature_is_the_expected_projection(forced_result):
    """Lambda kappa = int_0^1 (-s/2) phi*'(s) ds: the horizontal forcing -s/2 e_x projected on the
    adjoint kernel phi*' of the force balance (no boundary term)."""
    from derivation.secularity import adjointc
    from derivation.symbols import s
    res, _ = forced_result
    q = res.coefficients["Lambda_kappa"]
    assert sp.expand(q.integrand - (-s / 2) * sp.Derivative(adjointc(s), s)) == 0
    assert q.boundary == 0


def test_rotating_frame_is_autonomous(forced_result):
    from derivation.amplitude import A_x, Ac_x, alpha, beta, gamma, dF, kappa
    from derivation.scenario_documents import rotating_frame
    from derivation.scenarios import Go, detuning
    res, _ = forced_result
    bx, _ = rotating_frame(res.equation_A)
    assert sp.expand(bx.subs({sp.Symbol("A_y"): 0, sp.Symbol("Ac_y"): 0})
                     - ((alpha + beta) * A_x**2 * Ac_x + (gamma * dF - sp.I * detuning) * A_x + kappa * Go)) == 0


def test_no_steady_oscillatory_cross_terms():
    """steady+oscillatory: the fundamental forcing is the steady-shear one plus the flow term; no
    g h monomials at O(eps^3/2) (g enters at eps^1/2, h at eps^3/2)."""
    from derivation import scenario_documents, scenarios, solutions
    from derivation.scenarios import P, h
    from derivation.symbols import s
    comb = solutions.fundamental_forcing(scenarios.COMBINED)
    steady = solutions.fundamental_forcing(True)
    assert scenario_documents.cross_terms(comb) == []
    d = sp.expand(comb["f2"][0] - steady["f2"][0])
    assert d == sp.expand(-h * P * s / 2)
    assert all(sp.expand(a - b) == 0 for k in ("f3", "f4", "h") for a, b in zip(comb[k], steady[k]))
    # and the amplitude equation is the paper's plus kappa G_o Ef e_x, nothing else
    from derivation import amplitude, secularity
    from derivation.scenarios import Ef, Go
    sc = secularity.secularity_condition()
    both = amplitude.amplitude_equation(comb, shear=True, sc=sc)
    paper = amplitude.amplitude_equation(steady, shear=True, sc=sc)
    extra = [sp.expand(a - b) for a, b in zip(both.equation_A, paper.equation_A)]
    assert extra == [amplitude.kappa * Go * Ef, 0]


# --- generated files: the scenario's main-job outputs -------------------------------------------
def _doc(name):
    p = GEN / name
    assert p.is_file(), f"generated/{name} is missing: the main job (make derive) writes it"
    return json.loads(p.read_text())


def test_generated_integrands_have_kappa():
    doc = _doc("integrands_oscillatory_shear.json")
    assert doc["scenario"] == "oscillatory-shear" and doc["drag"] == "c"
    assert set(doc["coefficients"]) == {"Lambda", "alpha", "beta", "gamma", "kappa"}
    assert "['sym', 'c']" not in str(doc["coefficients"]["kappa"])      # no drag in kappa's tree


def test_kappa_value_against_hand_typed_tree():
    """kappa from the derived tree equals the hand-typed -(1/2) int s phi*' / Lambda (30 digits)."""
    from numerics import coefficients as C
    doc = _doc("integrands_oscillatory_shear.json")
    s1 = ["f", "adjoint_conj", 1, ["var", "s"]]
    lam = ["mul", ["num", "-1"], ["int", ["mul", s1, ["f", "varphi", 0, ["var", "s"]]], ["var", "s"],
                                  ["num", "0"], ["num", "1"]]]
    hand = {"schema": 1, "drag": "c", "coefficients": {
        "kappa": ["mul", ["num", "-1/2"], ["int", ["mul", ["var", "s"], s1], ["var", "s"], ["num", "0"],
                                            ["num", "1"]], ["pow", lam, -1]]}}
    a = C.compute(["kappa"], 30, doc=doc).values["kappa"]
    b = C.compute(["kappa"], 30, doc=hand).values["kappa"]
    assert a == b and a["digits"] == 30


def test_generated_coefficients_proven():
    doc = _doc("coefficients_oscillatory_shear.json")
    assert doc["inputs"]["scenario"] == "oscillatory-shear" and doc["inputs"]["only"] is None
    assert doc["values"]["kappa"]["digits"] >= 30
    assert doc["provenance"]["proof"]["ok"]


def test_numerics_cli_scenario_side_request(tmp_path):
    """--scenario reads the scenario's integrands, computes kappa too, proves it, writes only
    into --out; the old spelling (python -m derivation coefficients) is the same command."""
    _doc("integrands_oscillatory_shear.json")
    r = _run("numerics", "coefficients", "--scenario", "oscillatory-shear", "--digits", "30",
             "--prove", "--out", str(tmp_path))
    assert r.returncode == 0, r.stderr
    assert "kappa" in r.stdout and "every printed digit proven" in r.stdout
    doc = json.loads((tmp_path / "coefficients_oscillatory_shear.json").read_text())
    assert doc["values"]["kappa"]["digits"] == 30
    r2 = _run("derivation", "coefficients", "--scenario", "oscillatory-shear", "--digits", "30",
              "--only", "kappa", "--drag", "0")
    assert r2.returncode == 0, r2.stderr
    line = [ln for ln in r2.stdout.splitlines() if ln.startswith("kappa")][0]
    assert doc["values"]["kappa"]["re"] in line and doc["values"]["kappa"]["im"].lstrip("-") in line


def test_derive_bad_scenario_writes_nothing(tmp_path):
    out = tmp_path / "x"
    r = _run("derivation", "derive", "--scenario", "wobbly", "--out", str(out))
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "wobbly" in r.stderr
    r = _run("derivation", "derive", "--scenario", "oscillatory-shear", "--shear-free", "--out", str(out))
    assert r.returncode == 2 and r.stderr.count("\n") == 1
    assert not out.exists()


# --- the forced kernel against a numpy transcription ------------------------------------------
def _numpy_rhs(B, c, dF, Go, D):
    """dB/dt = alpha B*(B.B) + beta B (B*.B) + (gamma dF - i D) B + kappa Go e_x (hand-typed)."""
    a, b, g, k = c
    BB = B[0] ** 2 + B[1] ** 2
    nB = (abs(B[0]) ** 2 + abs(B[1]) ** 2)
    out = a * np.conj(B) * BB + b * B * nB + (g * dF - 1j * D) * B
    out[0] += k * Go
    return out


def test_forced_kernel_matches_numpy():
    _doc("amplitude_equation_oscillatory_shear.json")
    from codegen.forced import NPAR, ForcedKernel
    k = ForcedKernel()
    assert k.dim == 4 and k.npar == NPAR == 11
    rng = np.random.default_rng(3)
    c = tuple(complex(*rng.normal(size=2)) * 100 for _ in range(3)) + (complex(*rng.normal(size=2)),)
    for _ in range(5):
        B = rng.normal(size=2) + 1j * rng.normal(size=2)
        dF, Go, D = rng.normal(size=3)
        p = np.array([x for w in c for x in (w.real, w.imag)] + [dF, Go, D])
        y = np.array([B[0].real, B[0].imag, B[1].real, B[1].imag])
        want = _numpy_rhs(B, c, dF, Go, D)
        got = k.rhs(y, p)
        assert np.allclose(got, [want[0].real, want[0].imag, want[1].real, want[1].imag], rtol=1e-13, atol=1e-12)
        # Jacobian against central differences of the numpy transcription
        J = k.jacobian(y, p)
        h = 1e-6
        for j in range(4):
            e = np.zeros(4)
            e[j] = h
            up, dn = y + e, y - e
            fu = _numpy_rhs(up[0::2] + 1j * up[1::2], c, dF, Go, D)
            fd = _numpy_rhs(dn[0::2] + 1j * dn[1::2], c, dF, Go, D)
            col = (np.array([fu[0].real, fu[0].imag, fu[1].real, fu[1].imag])
                   - np.array([fd[0].real, fd[0].imag, fd[1].real, fd[1].imag])) / (2 * h)
            assert np.allclose(J[:, j], col, rtol=1e-6, atol=1e-6 * np.abs(J).max())
        # nu = 0: linearisation = Jacobian, steady residual = rhs
        assert np.allclose(k.linearisation(y, 0.0, p), J)
        assert np.allclose(k.steady_residual(y, 0.0, p), got)


def test_forced_kernel_is_the_derived_equation_in_the_rotating_frame():
    """B' = e^(-i D t) A'(A = e^(i D t) B) - i D B, evaluated from the derived non-autonomous
    srepr (sympy, independently of the emitter) at a time t, equals the kernel."""
    doc = _doc("amplitude_equation_oscillatory_shear.json")
    from codegen.forced import ForcedKernel
    k = ForcedKernel()
    rhs = [sp.sympify(eval(r, {n: getattr(sp, n) for n in ("Add", "Mul", "Pow", "Symbol", "Integer",
                                                            "Rational", "I")})) for r in doc["rhs"]]
    vals = {"alpha": -451 - 327j, "beta": -518 + 354j, "gamma": 7.3 + 5.3j, "kappa": 0.21 - 0.2j,
            "dF": 0.1, "Go": 0.7, "detuning": 0.4}
    t = 1.3
    phase = np.exp(1j * vals["detuning"] * t)
    B = np.array([0.02 - 0.01j, 0.005 + 0.003j])
    A = phase * B
    byname = dict(vals, A_x=A[0], A_y=A[1], Ac_x=np.conj(A[0]), Ac_y=np.conj(A[1]), Ef=phase)
    dA = np.array([complex(e.subs({x: byname[x.name] for x in e.free_symbols})) for e in rhs])
    dB = dA / phase - 1j * vals["detuning"] * B
    p = np.array([vals["alpha"].real, vals["alpha"].imag, vals["beta"].real, vals["beta"].imag,
                  vals["gamma"].real, vals["gamma"].imag, vals["kappa"].real, vals["kappa"].imag,
                  vals["dF"], vals["Go"], vals["detuning"]])
    got = k.rhs(np.array([B[0].real, B[0].imag, B[1].real, B[1].imag]), p)
    assert np.allclose(got, [dB[0].real, dB[0].imag, dB[1].real, dB[1].imag], rtol=1e-12, atol=1e-14)


def test_drag_fraction_parse_unchanged():
    from numerics.coefficients import parse_drag
    assert parse_drag("1/2") == Fraction(1, 2)


def test_codegen_forced_cli(tmp_path):
    """python -m codegen.forced writes kernel_forced.c where asked (current: left alone) and
    answers a missing equation with one line and exit status 2."""
    _doc("amplitude_equation_oscillatory_shear.json")
    r = _run("codegen.forced", "--out", str(tmp_path))
    assert r.returncode == 0, r.stderr
    text = (tmp_path / "kernel_forced.c").read_text()
    assert '#define SF_SCENE "forced"' in text and "#define SF_NPAR 11" in text
    r = _run("codegen.forced", "--out", str(tmp_path))
    assert r.returncode == 0 and "(current)" in r.stdout
    r = _run("codegen.forced", "--equation", str(tmp_path / "nope.json"), "--out", str(tmp_path / "o"))
    assert r.returncode == 2 and r.stderr.startswith("codegen: error:") and r.stderr.count("\n") == 1
    assert not (tmp_path / "o").exists()
