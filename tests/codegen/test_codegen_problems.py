"""One emitter for every kernel of every registered problem (problem/problems.py).

Every kernel (``Problem.kernels``: name -> restriction) is checked against its problem's own
derived amplitude equation, read here with SymPy's own srepr evaluation (not the emitter's
parser) and evaluated in complex numpy: the right-hand side, the exact Jacobian (from SymPy's
derivatives of the source expression), and the linearisation and steady residual about
e^(i nu t) Abar, in the problem's frame ("lab", or "forcing": A = e^(i D t) B, eq. forced frame)
and under the kernel's restriction. The parameter layout is the problem's. Also: the
oscillatory-shear kernel against a numpy transcription of eq. (forced frame), the command line
(``--scenario``, ``--kernel``, the default over every problem whose equation exists) and the
refusals (a non-autonomous forced equation, an undeclared phase factor, another problem's file).
"""
import json
import re
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

import artifacts
from codegen import emit, sources
from codegen.__main__ import main
from codegen.kernel import Kernel
from problem import problems

GENERATED = Path(__file__).resolve().parents[2] / "generated"
EPS = np.finfo(float).eps
#: rounding allowance per unit of the sum of |terms|: the C evaluates the same polynomial as
#: the reference in another order, each of its few dozen operations rounding once
ROUNDING = 64 * EPS
_SYMPY = {n: getattr(sp, n) for n in dir(sp) if not n.startswith("_")}


def _source(problem):
    """(complex rhs as SymPy, symbols by name) of ``problem``'s committed equation, parsed by
    SymPy itself (eval of srepr over the sympy namespace: a test-side, independent reader)."""
    path = sources.default_equation(problem)
    assert path.is_file(), f"{path.name} is missing: the main job (make derive) writes it"
    doc = json.loads(path.read_text())
    rhs = [sp.sympify(eval(r, dict(_SYMPY))) for r in doc["rhs"]]   # noqa: S307 (tracked file)
    names = {s.name: s for e in rhs for s in e.free_symbols}
    return rhs, names


class Reference:
    """The source expression of one kernel, in complex numpy, in its problem's frame."""

    def __init__(self, kernel):
        self.problem, self.restriction = sources.owner(kernel)
        self.rhs, found = _source(self.problem)
        self.amps = sp.symbols("A_x A_y Ac_x Ac_y")
        self.pars = [sp.Symbol(n) for n in
                     self.problem.complex_parameters + self.problem.real_parameters]
        self.extra = [sp.Symbol("Ef"), sp.Symbol("t")]
        assert set(found) <= {s.name for s in [*self.amps, *self.pars, *self.extra]}
        args = [*self.amps, *self.pars, *self.extra]
        mk = lambda e: sp.lambdify(args, e, "numpy")  # noqa: E731
        self.f = [mk(e) for e in self.rhs]
        self.terms = [mk(sp.Add(*[sp.Abs(t) for t in sp.Add.make_args(sp.expand(e))]))
                      for e in self.rhs]
        # d f_i / d (A_x, A_y, Ac_x, Ac_y): for the exact Jacobian
        self.df = [[mk(sp.diff(e, a)) for a in self.amps] for e in self.rhs]
        self.dterms = [[mk(sp.Add(*[sp.Abs(t) for t in sp.Add.make_args(sp.expand(sp.diff(e, a)))]))
                        for a in self.amps] for e in self.rhs]
        self.dim = 2 if self.restriction == "A_y = 0" else 4

    def sample(self, rng):
        """(B complex (2,), complex/real parameter values by name, t) at one random point."""
        B = (rng.normal(size=2) + 1j * rng.normal(size=2)) * 10.0 ** rng.uniform(-2, 0)
        if self.dim == 2:
            B[1] = 0
        vals = {n: complex(*rng.uniform(-1, 1, 2)) * 10.0 ** rng.uniform(0, 2.5)
                for n in self.problem.complex_parameters}
        vals.update({n: rng.uniform(-1, 1) for n in self.problem.real_parameters})
        return B, vals, rng.uniform(0, 10)

    def p(self, vals):
        out = []
        for n in self.problem.complex_parameters:
            out += [vals[n].real, vals[n].imag]
        return np.array(out + [vals[n] for n in self.problem.real_parameters])

    def _args(self, B, vals, t):
        D = vals.get(self._detuning(), 0.0)
        Ef = np.exp(1j * D * t) if self.problem.frame == "forcing" else 1.0
        A = Ef * B
        return [A[0], A[1], np.conj(A[0]), np.conj(A[1])] + \
            [vals[p.name] for p in self.pars] + [Ef, t], Ef, D

    def _detuning(self):
        flows = [f for f in self.problem.flows if f.time == "harmonic"]
        return flows[0].detuning if flows else None

    def rhs_and_scale(self, B, vals, t):
        """dB/dt (complex (2,)) and the sum of |terms| it is made of (lab frame: B = A)."""
        args, Ef, D = self._args(B, vals, t)
        f = np.array([complex(g(*args)) for g in self.f])
        scale = np.array([float(np.real(g(*args))) for g in self.terms])
        if self.problem.frame == "forcing":      # dB/dt = f(Ef B)/Ef - i D B
            f = f / Ef - 1j * D * B
            scale = scale + abs(D * B)
        return f, scale

    def jacobian_and_scale(self, B, vals, t):
        """Real Jacobian of dB/dt in y = (Re B_x, Im B_x, Re B_y, Im B_y) from SymPy's complex
        derivatives: d/dRe B_k = dg/dB_k + dg/dBc_k, d/dIm B_k = i (dg/dB_k - dg/dBc_k), with
        dg/dB_k = df/dA_k - i D [k == i], dg/dBc_k = df/dAc_k / Ef^2 in the frame of the forcing."""
        args, Ef, D = self._args(B, vals, t)
        J = np.zeros((4, 4))
        S = np.zeros((4, 4))
        for i in range(2):
            for k in range(2):
                dA = complex(self.df[i][k](*args))
                dAc = complex(self.df[i][k + 2](*args)) / Ef**2
                s = float(np.real(self.dterms[i][k](*args))) + \
                    float(np.real(self.dterms[i][k + 2](*args)))
                if self.problem.frame == "forcing" and i == k:
                    dA -= 1j * D
                    s += abs(D)
                for col, d in ((2 * k, dA + dAc), (2 * k + 1, 1j * (dA - dAc))):
                    J[2 * i, col], J[2 * i + 1, col] = d.real, d.imag
                    S[2 * i, col] = S[2 * i + 1, col] = s
        return J[:self.dim, :self.dim], S[:self.dim, :self.dim]


def _real(z, dim):
    return np.array([z[0].real, z[0].imag, z[1].real, z[1].imag])[:dim]


@pytest.mark.parametrize("name", sources.kernel_names())
def test_every_kernel_is_its_problems_source_expression(name):
    ref = Reference(name)
    kern = Kernel(name)
    assert (kern.dim, kern.npar, kern.problem, kern.restriction) == (
        ref.dim, len(ref.p(ref.sample(np.random.default_rng(0))[1])), ref.problem, ref.restriction)
    rng = np.random.default_rng(sum(map(ord, name)))
    R = np.kron(np.eye(ref.dim // 2), [[0.0, -1.0], [1.0, 0.0]])     # multiplication by i
    for _ in range(40):
        B, vals, t = ref.sample(rng)
        p, y = ref.p(vals), _real(B, ref.dim)
        want, scale = ref.rhs_and_scale(B, vals, t)
        got = kern.rhs(y, p)
        tol = ROUNDING * np.repeat(scale, 2)[:ref.dim]
        assert np.all(np.abs(got - _real(want, ref.dim)) <= tol), (name, got, want)
        Jw, Js = ref.jacobian_and_scale(B, vals, t)
        J = kern.jacobian(y, p)
        assert np.all(np.abs(J - Jw) <= ROUNDING * Js + 1e-300), (name, J - Jw)
        # about e^(i nu t) Abar: the steady residual is dB/dt - i nu B and the linearisation its
        # Jacobian (lab frame: by the phase equivariance the emitter checks; forcing frame: by
        # the definition of the further rotating frame)
        nu = rng.normal()
        res = kern.steady_residual(y, nu, p)
        tol_nu = tol + ROUNDING * abs(nu) * np.abs(y)
        assert np.all(np.abs(res - (got - nu * (R @ y))) <= 2 * tol_nu), name
        L = kern.linearisation(y, nu, p)
        assert np.all(np.abs(L - (J - nu * R)) <= 2 * ROUNDING * (Js + abs(nu))), name


@pytest.mark.parametrize("name", sources.kernel_names())
def test_parameter_layout_comes_from_the_problem(name):
    """Kernel.parameter_names, SF_NPAR and the header's p = (...) are the problem's layout."""
    problem, _ = sources.owner(name)
    names = sources.parameter_names(problem)
    assert names == tuple(n + s for n in problem.complex_parameters for s in ("_r", "_i")) \
        + tuple(problem.real_parameters)
    text = (GENERATED / f"kernel_{name}.c").read_text()
    assert f"#define SF_NPAR {len(names)}\n" in text
    assert re.search(r"p = \(([^)]*)\)\.", text).group(1).split(", ") == list(names)
    assert emit.npar(problem) == len(names)


def test_for_problem_finds_every_problems_kernels():
    for pname in problems.names():
        problem = problems.get(pname)
        for kname, restriction in problem.kernels.items():
            assert sources.kernel_of(problem, restriction) == kname
            assert sources.owner(kname) == (problem, restriction)
    k = Kernel.for_problem("oscillatory-shear")
    assert (k.name, k.problem.name, k.restriction, k.npar) == ("forced", "oscillatory-shear", "", 11)
    assert k.parameter_names[-3:] == ("dF", "Go", "detuning")
    assert Kernel.for_problem(problems.DEFAULT, "A_y = 0").name == "planar"
    assert Kernel.for_problem("steady-shear", "planar").restriction == "A_y = 0"   # by its name
    with pytest.raises(sources.UnknownKernel, match="no kernel with restriction 'A_y = 0'"):
        Kernel.for_problem("shear-free", "A_y = 0")
    with pytest.raises(sources.UnknownKernel, match="no kernel"):
        Kernel.for_problem("steady+oscillatory")
    with pytest.raises(ValueError, match="belongs to problem 'steady-shear'"):
        Kernel("full", problem="shear-free")
    with pytest.raises(sources.UnknownKernel, match="unknown kernel 'nope'"):
        Kernel("nope")


def _numpy_forced(B, c, dF, Go, D):
    """eq. (forced frame), transcribed by hand: dB/dt = alpha B*(B.B) + beta B (B*.B)
    + (gamma dF - i D) B + kappa Go e_x."""
    a, b, g, k = c
    BB = B[0] ** 2 + B[1] ** 2
    nB = abs(B[0]) ** 2 + abs(B[1]) ** 2
    out = a * np.conj(B) * BB + b * B * nB + (g * dF - 1j * D) * B
    out[0] += k * Go
    return out


def test_forced_kernel_matches_a_numpy_transcription():
    k = Kernel.for_problem("oscillatory-shear")
    rng = np.random.default_rng(3)
    c = tuple(complex(*rng.normal(size=2)) * 100 for _ in range(3)) + (complex(*rng.normal(size=2)),)
    for _ in range(5):
        B = rng.normal(size=2) + 1j * rng.normal(size=2)
        dF, Go, D = rng.normal(size=3)
        p = np.array([x for w in c for x in (w.real, w.imag)] + [dF, Go, D])
        want = _numpy_forced(B, c, dF, Go, D)
        got = k.rhs(_real(B, 4), p)
        # the terms are of size |c| |B|^3 ~ 1e3: a few dozen roundings of that
        assert np.allclose(got, _real(want, 4), rtol=0, atol=ROUNDING * 1e4)
        # nu = 0: linearisation = Jacobian, steady residual = rhs (the phase-locked states)
        assert np.allclose(k.steady_residual(_real(B, 4), 0.0, p), got, rtol=0,
                           atol=ROUNDING * 1e4)
        assert np.allclose(k.linearisation(_real(B, 4), 0.0, p), k.jacobian(_real(B, 4), p),
                           rtol=0, atol=ROUNDING * 1e4)


def test_a_restriction_applies_in_the_frame_of_the_forcing():
    """The emitter is generic: a (not registered) planar kernel of the oscillatory-shear problem
    is the forced kernel on B_y = 0 (the forcing acts along e_x, so the plane is invariant)."""
    osc = problems.get("oscillatory-shear")
    planar = replace(osc, kernels={"forced_planar": "A_y = 0"})
    eq = emit.load_equation(sources.default_equation(osc), planar)
    sysp = emit.build_kernel(eq, "forced_planar")
    sysf = emit.build_kernel(emit.load_equation(problem=osc), "forced")
    assert sysp.dim == 2 and sysp.params == sysf.params
    on_plane = {sysf.state[2]: 0, sysf.state[3]: 0}
    for a, b in zip(sysp.rhs, sysf.rhs[:2]):
        assert sp.expand(a - b.xreplace(on_plane)) == 0
    assert sp.expand(sysf.rhs[2].xreplace(on_plane)) == 0 == sp.expand(
        sysf.rhs[3].xreplace(on_plane))


def test_forcing_frame_refusals(tmp_path):
    osc = problems.get("oscillatory-shear")
    doc = json.loads(sources.default_equation(osc).read_text())
    # Ef twice: not autonomous in the frame of the forcing
    twice = dict(doc, rhs=["Mul(Symbol('Go'), Symbol('kappa'), Pow(Symbol('Ef'), Integer(2)))",
                           doc["rhs"][1]])
    (tmp_path / "twice.json").write_text(json.dumps(twice))
    with pytest.raises(emit.EquationFormatError, match="not autonomous"):
        emit.build_kernel(emit.load_equation(tmp_path / "twice.json", osc), "forced")
    # the phase factor must be declared as the drive's phase
    undeclared = {k: v for k, v in doc.items() if k != "phase_factors"}
    (tmp_path / "undeclared.json").write_text(json.dumps(undeclared))
    with pytest.raises(emit.EquationFormatError, match=r"Ef must be declared as exp\(I\*detuning"):
        emit.load_equation(tmp_path / "undeclared.json", osc)
    # another problem's file of the same layout is refused, not emitted
    with pytest.raises(emit.EquationFormatError, match="of problem 'steady-shear', not of "
                                                        "'shear-free'"):
        Kernel("shear_free", equation=GENERATED / "amplitude_equation.json")


def _one_error_line(capsys):
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith("codegen: error: "), err
    return err[0]


def test_emit_scenario_writes_that_problems_kernels(tmp_path, capsys):
    out = tmp_path / "side"
    assert main(["emit", "--scenario", "oscillatory-shear", "--out-dir", str(out)]) == 0
    assert capsys.readouterr().out.splitlines() == [f"wrote {out / 'kernel_forced.c'}"]
    text = (out / "kernel_forced.c").read_text()
    assert '#define SF_SCENE "forced"' in text and "#define SF_NPAR 11" in text
    assert "Regenerate with: python -m codegen emit" in text
    assert main(["emit", "--scenario", "oscillatory-shear", "--out-dir", str(out)]) == 0
    assert capsys.readouterr().out.startswith(f"current {out / 'kernel_forced.c'}")
    assert main(["emit", "--scenario", "oscillatory-shear", "--equation",
                 str(tmp_path / "nope.json"), "--out-dir", str(tmp_path / "o")]) == 2
    assert "nope.json" in _one_error_line(capsys)
    assert not (tmp_path / "o").exists()


def test_default_emit_covers_every_problem_whose_equation_exists(tmp_path, monkeypatch, capsys):
    gen = tmp_path / "generated"
    gen.mkdir()
    monkeypatch.setattr(artifacts, "GENERATED", gen)
    assert main(["emit"]) == 2                  # no equation at all: the derivation has not run
    line = _one_error_line(capsys)
    assert "make derive" in line and "amplitude_equation.json" in line
    assert not list(gen.iterdir())
    src = GENERATED / "amplitude_equation_shear_free.json"
    (gen / src.name).write_bytes(src.read_bytes())
    assert main(["emit"]) == 0
    captured = capsys.readouterr()
    assert captured.out.splitlines() == [f"wrote {gen / 'kernel_shear_free.c'}"]
    # every other problem with kernels is named as not emitted (none silently left out)
    notes = captured.err.splitlines()
    with_kernels = [p for p in sources.problems() if p.kernels]
    assert len(notes) == len(with_kernels) - 1 and all(n.startswith("codegen: note: ")
                                                       for n in notes)
    for p in with_kernels:
        assert (p.name == "shear-free") != any(
            f"no {sources.default_equation(p).name} in" in n and f"problem {p.name!r}" in n
            for n in notes)
    assert sorted(q.name for q in gen.iterdir()) == [src.name, "kernel_shear_free.c"]
    # the missing problem's own file, asked for: its derivation is named
    assert main(["emit", "--scenario", "oscillatory-shear"]) == 2
    assert "derive --scenario oscillatory-shear" in _one_error_line(capsys)
