"""The collocated full model compiled to C (fullmodel/residual.c): residual, Jacobians, Radau stages.

The C file translates :func:`fullmodel.model.residual`, ``jacobian_u`` and ``jacobian_ut`` (the
discretisation stated in ``model``'s docstring) for real arrays, and adds what the Radau IIA
stepper (``timestep.CompiledRadau5``) needs: the pointwise coefficients of J and E, the
factorisation of a Newton matrix J + sigma E through its Schur complement on t (the (r, Fint, M)
block is block triangular with constant diagonal blocks, so only a matrix of size 3(N+1) is
LU-factorised; LAPACK's getrf and BLAS's dgemm are scipy's, handed over as function pointers),
its solves, and the whole simplified Newton iteration of a step.  ``model`` stays the reference:
the tests compare this module with it to rounding at random states, G and c.  Complex states are
not supported here (``model``'s functions take them).

The library is built by :func:`library` with the system's C compiler ($CC, else ``cc``) at -O3
without fused multiply-add contraction, and cached under ``artifacts.LIB`` by the sha256 of the C
text, the command line and the compiler's identity, so it is rebuilt exactly when one of them
changes.  It shares nothing with ``codegen`` (the full model is the independent validation).

Public API (the fast batched residual for other full-model solvers)
-------------------------------------------------------------------
``available()``                        -> (True, "") or (False, one-line reason)
``Problem(N, force, G, c, idx=None, actuation=model.TIP)``
                                       the DAE at one (force, G, c), optionally restricted to the
                                       state indices ``idx`` (the planar problem: the others 0);
                                       ``actuation`` as ``model``'s (force the tip force or the
                                       distributed load's density)
``Problem.residual(u, ut)``            R(u, u_t), as ``model.residual`` (restricted to idx)
``Problem.residuals(U, Ut)``           R at each row of U, Ut (shape (k, m)): a batch, one C call
``Problem.jacobians(u, ut)``           (dR/du, dR/du_t) dense, as ``model.jacobians``
``Problem.pointwise(u, ut)``           (P, Ep): the pointwise parts of dR/du and dR/du_t
``Problem.factor(P, Ep, sigma)``       J + sigma E factorised (real or complex sigma), and
``Problem.solve(F, b)``                (J + sigma E)^{-1} b through it: e.g. the shifted solves
                                       of an eigenvalue or Floquet computation
``Problem.factor_pair(P, Ep, s0, s1)`` the real and the complex factor of a Radau step at once
``make_stepper(kind, ...)``            the time-stepper of a run: "compiled" (default of
                                       ``runs.RunConfig``) or "reference" (``timestep.Radau5``
                                       on ``model``'s numpy functions)

>>> import numpy as np
>>> from fullmodel import model
>>> p = Problem(8, 30.0, 1.5, 0.5)
>>> u = model.straight_state(8, 30.0) + 1e-3 * np.arange(108) / 108
>>> ut = np.full(108, 0.01)
>>> bool(np.allclose(p.residual(u, ut), model.residual(u, ut, 30.0, 1.5, 0.5), rtol=0, atol=1e-12))
True
"""
from __future__ import annotations

import ctypes
import os
import shlex
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

import artifacts

from . import model
from .collocation import diff_matrix

SOURCE = Path(__file__).resolve().parent / "residual.c"
#: every operation rounded as written (no contraction, no value-changing optimisation), so the
#: library's results depend on the C text and the inputs, not on the CPU's FMA
CFLAGS = ("-O3", "-std=c11", "-fPIC", "-shared", "-fno-fast-math", "-ffp-contract=off",
          "-fcx-limited-range", "-Wall", "-Werror=implicit-function-declaration")
COMPILE_TIMEOUT = 120.0


class Unavailable(RuntimeError):
    """No C compiler, or the compilation failed: the compiled path cannot be used."""


def _compiler():
    cmd = shlex.split(os.environ.get("CC", "cc")) or ["cc"]
    path = shutil.which(cmd[0])
    if path is None:
        raise Unavailable(f"no C compiler found (looked for {cmd[0]!r} on PATH)")
    return [os.path.abspath(path)] + cmd[1:]


def _identity(cc):
    try:
        out = subprocess.run(cc + ["--version"], capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError) as exc:
        raise Unavailable(f"the C compiler {cc[0]} cannot be run ({exc})") from None
    return (out.stdout.splitlines() or [""])[0]


_LIB = {}


def library() -> ctypes.CDLL:
    """The compiled library (built once per content hash, then loaded from the cache)."""
    if "lib" in _LIB:
        return _LIB["lib"]
    cc = _compiler()
    text = SOURCE.read_bytes()
    key = artifacts.sha256_json({"source": artifacts.sha256_bytes(text), "cc": cc,
                                 "version": _identity(cc), "flags": list(CFLAGS)})
    path = artifacts.LIB / f"fullmodel_residual_{key[:24]}.so"
    if not path.exists():
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".fullmodel_", suffix=".so")
        os.close(fd)
        try:
            cmd = cc + list(CFLAGS) + [str(SOURCE), "-o", tmp, "-lm"]
            try:
                out = subprocess.run(cmd, capture_output=True, text=True, timeout=COMPILE_TIMEOUT)
            except (OSError, subprocess.SubprocessError) as exc:
                raise Unavailable(f"compiling {SOURCE.name} failed ({exc})") from None
            if out.returncode != 0:
                first = (out.stderr.strip().splitlines() or ["(no message)"])[0]
                raise Unavailable(f"compiling {SOURCE.name} failed: {first}")
            os.replace(tmp, path)       # atomic: concurrent builders each install a whole file
        finally:
            if os.path.exists(tmp):
                os.unlink(tmp)
    try:
        lib = ctypes.CDLL(str(path))
    except OSError as exc:
        raise Unavailable(f"the compiled library cannot be loaded ({exc})") from None
    vp, I, D = ctypes.c_void_p, ctypes.c_int, ctypes.c_double
    # (force, load, G, c): the tip force and the distributed load's density, one of them 0
    lib.fm_residual.argtypes = [I, I, vp, vp, vp, vp, D, D, D, D, vp, vp]
    lib.fm_residual.restype = None
    lib.fm_residuals.argtypes = [I, I, I, vp, vp, vp, vp, D, D, D, D, vp, vp]
    lib.fm_residuals.restype = None
    lib.fm_jacobians.argtypes = [I, vp, vp, vp, D, D, D, D, vp, vp]
    lib.fm_jacobians.restype = None
    lib.fm_pointwise.argtypes = [I, vp, vp, D, D, D, D, vp, vp]
    lib.fm_pointwise.restype = None
    lib.fm_factors.argtypes = [vp, vp, vp, vp, vp, vp, D, D, D, vp, vp, vp, vp, vp, vp, vp]
    lib.fm_factors.restype = I
    lib.fm_schur_solve.argtypes = [vp, I, vp, vp, vp]
    lib.fm_schur_solve.restype = None
    lib.fm_radau_newton.argtypes = [I, I, vp, vp, vp, vp, D, D, D, D, D, vp, vp, vp, vp, D, I,
                                    D, vp, vp, vp]
    lib.fm_radau_newton.restype = I
    _LIB["lib"] = lib
    return lib


def available():
    """(True, "") if the compiled library can be built and loaded, else (False, reason)."""
    try:
        library()
    except Unavailable as exc:
        return False, str(exc)
    return True, ""


def _real(a, size, name):
    a = np.ascontiguousarray(a)
    if np.iscomplexobj(a):
        raise TypeError(f"the compiled full model takes real arrays ({name} is complex; "
                        "model's functions take complex states)")
    a = np.ascontiguousarray(a, dtype=float)
    if a.shape[-1] != size:
        raise ValueError(f"{name} has length {a.shape[-1]}, expected {size}")
    return a


class Problem:
    """The collocated DAE R(u, u_t; force, G, c) = 0 at resolution N, compiled (module docstring).

    With ``idx`` the problem restricted to those state indices (``runs.planar_restriction``):
    the other components are held at zero and their rows dropped.  A Problem owns scratch
    buffers: use one per thread.
    """

    def __init__(self, N, force, G, c, idx=None, actuation=model.TIP):
        model.check_parameters(force, G, c)
        self.N, self.n = int(N), int(N) + 1
        self.size = model.state_size(N)
        self.force, self.G, self.c = float(force), float(G), float(c)
        self.actuation = model.check_actuation(actuation)
        # the C functions' (force, load): the tip force or the distributed load's density
        self._loads = ((self.force, 0.0) if actuation == model.TIP else (0.0, self.force))
        self.idx = np.ascontiguousarray(np.arange(self.size) if idx is None else idx, np.int64)
        self.m = len(self.idx)
        self._sub = None if idx is None else np.ix_(self.idx, self.idx)
        self.lib = library()
        self.D = np.ascontiguousarray(diff_matrix(self.N), float)
        self._work = np.empty(36 * self.n + 10 * self.m)
        self._rst = np.empty(3 * self.m)
        self._args = (self.idx.ctypes.data, self.D.ctypes.data, self._rst.ctypes.data,
                      self._work.ctypes.data)
        comps = np.unique(self.idx // self.n)
        whole = np.concatenate([np.arange(k * self.n, (k + 1) * self.n) for k in comps])
        if not np.array_equal(self.idx, whole):
            raise ValueError("idx must list whole components (all nodes), in increasing order")
        self._groups = {name: np.ascontiguousarray(comps[(comps >= lo) & (comps < lo + 3)],
                                                   np.int32)
                        for name, lo in (("r", 0), ("t", 3), ("F", 6), ("M", 9))}
        g = self._groups
        self._gstruct = _Groups(self.n, len(g["r"]), len(g["t"]), len(g["F"]), len(g["M"]),
                                *(g[k].ctypes.data for k in "rtFM"))
        # the wall / tip rows of D replaced by the boundary rows: the constant diagonal blocks
        self.Da = self.D.copy()
        self.Da[0] = np.eye(self.n)[0]
        Db = self.D.copy()
        Db[-1] = np.eye(self.n)[-1]
        self.Qa = np.ascontiguousarray(np.linalg.inv(self.Da))
        self.Qb = np.ascontiguousarray(np.linalg.inv(Db))

    def residual(self, u, ut):
        """R(u, u_t) of the (restricted) problem: ``model.residual`` for real arrays."""
        return self.residuals(u[None, :], ut[None, :])[0]

    def residuals(self, U, Ut):
        """R at each row of U, Ut (shape (k, m), or (m,) for one state), in one C call."""
        U, Ut = _real(U, self.m, "u"), _real(Ut, self.m, "ut")
        if U.shape != Ut.shape:
            raise ValueError(f"u and ut differ in shape ({U.shape} and {Ut.shape})")
        U2, Ut2 = U.reshape(-1, self.m), Ut.reshape(-1, self.m)
        out = np.empty_like(U2)
        self.lib.fm_residuals(U2.shape[0], self.n, self.m, self.idx.ctypes.data,
                              self.D.ctypes.data, U2.ctypes.data, Ut2.ctypes.data, *self._loads,
                              self.G, self.c, out.ctypes.data, self._work.ctypes.data)
        return out.reshape(U.shape)

    def jacobians(self, u, ut):
        """(dR/du, dR/du_t), dense, of the (restricted) problem: ``model.jacobians``."""
        u, ut = _real(u, self.m, "u"), _real(ut, self.m, "ut")
        f, ft = np.zeros(self.size), np.zeros(self.size)
        f[self.idx], ft[self.idx] = u, ut
        J = np.empty((self.size, self.size))
        E = np.empty((self.size, self.size))
        self.lib.fm_jacobians(self.n, self.D.ctypes.data, f.ctypes.data, ft.ctypes.data,
                              *self._loads, self.G, self.c, J.ctypes.data, E.ctypes.data)
        if self._sub is not None:
            J, E = J[self._sub], E[self._sub]
        return J, E

    def pointwise(self, u, ut, out=None):
        """(P, Ep): the pointwise coefficients of dR/du (without the D terms; shape (12, 12, n))
        and of dR/du_t (Fint rows x r columns, (3, 3, n)) at (u, u_t) (residual.c, fm_pointwise):
        the data of :meth:`factor`."""
        u, ut = _real(u, self.m, "u"), _real(ut, self.m, "ut")
        f, ft = np.zeros(self.size), np.zeros(self.size)
        f[self.idx], ft[self.idx] = u, ut
        P, Ep = out if out is not None else (np.empty((12, 12, self.n)), np.empty((3, 3, self.n)))
        self.lib.fm_pointwise(self.n, f.ctypes.data, ft.ctypes.data, *self._loads, self.G,
                              self.c, P.ctypes.data, Ep.ctypes.data)
        return P, Ep

    def factor(self, P, Ep, sigma):
        """The structured factorisation of A = J + sigma E for one sigma (:meth:`factor_pair`)."""
        if isinstance(sigma, complex) or np.iscomplexobj(sigma):
            return self.factor_pair(P, Ep, 0.0, sigma)[1]
        return self.factor_pair(P, Ep, sigma, 0j)[0]

    def factor_pair(self, P, Ep, sigma0, sigma1, reuse=None):
        """Structured factorisations of J + sigma0 E (sigma0 real) and J + sigma1 E (complex)
        (residual.c, "structured linear algebra", fm_factors): the (r, Fint, M) block is solved
        by substitution with Qa, Qb and only the Schur complement S on t is LU-factorised with
        partial pivoting.  sigma enters only through A_Fr = P_Fr + sigma E_Fr, so S = S0 +
        sigma S1 with S0, S1 formed once for both.  ``reuse``: a pair returned before, whose
        arrays are overwritten (the stepper's refresh allocates nothing).  P, Ep must stay
        unchanged while the factors are used.  Raises SingularFactor if an S is singular."""
        P = np.ascontiguousarray(P, float)
        Ep = np.ascontiguousarray(Ep, float)
        w = len(self._groups["t"]) * self.n
        if reuse is None:
            reuse = (Factor(_Factor(ctypes.pointer(self._gstruct)), [None, None,
                            np.empty(w * w), np.empty(w, np.int32)], False),
                     Factor(_Factor(ctypes.pointer(self._gstruct)), [None, None,
                            np.empty(w * w, complex), np.empty(w, np.int32)], True))
        F0, F1 = reuse
        if F0.arrays[0] is not P or F0.arrays[1] is not Ep or F0.call is None:
            # addresses converted once per (P, Ep, factor arrays): a refresh of the stepper
            # reuses all of them and pays only the C call
            addr = (P.ctypes.data, Ep.ctypes.data, self.Qa.ctypes.data, self.Qb.ctypes.data)
            for F in (F0, F1):
                F.arrays[0], F.arrays[1] = P, Ep
                st = F.struct
                st.P, st.Ep, st.Qa, st.Qb = addr
                st.LU, st.piv = F.arrays[2].ctypes.data, F.arrays[3].ctypes.data
            F0.call = (ctypes.byref(self._gstruct),) + addr + (self.Da.ctypes.data,)
            F0.call_tail = (F0.struct.LU, F0.struct.piv, F1.struct.LU, F1.struct.piv) + _getrf()
        sigma0, sigma1 = float(sigma0), complex(sigma1)
        info = self.lib.fm_factors(*F0.call, sigma0, sigma1.real, sigma1.imag, *F0.call_tail)
        if info < 0:
            raise MemoryError("fm_factors: out of memory")
        if info > 0:
            raise SingularFactor("the Schur complement of J + sigma E is singular "
                                 f"(sigma = {(sigma0, sigma1)[info - 1]:.6g})")
        F0.struct.sigma_re, F0.struct.sigma_im = sigma0, 0.0
        F1.struct.sigma_re, F1.struct.sigma_im = sigma1.real, sigma1.imag
        return F0, F1

    def solve(self, F, b):
        """x = A^{-1} b for a :meth:`factor` F (b real for a real factor, complex otherwise)."""
        dt = complex if F.complex else float
        b = np.ascontiguousarray(b, dt)
        x = np.empty_like(b)
        work = np.empty(2 * self.m, dt)
        self.lib.fm_schur_solve(ctypes.byref(F.struct), int(F.complex), b.ctypes.data,
                                x.ctypes.data, work.ctypes.data)
        return x

    def newton_call(self, u, Z, h, F0, F1, wt, coefficients, tol, max_iter):
        """A :class:`NewtonCall`: the Newton iteration of one step (the rules of
        ``timestep.Radau5._newton``) on these arrays, in one C call."""
        return NewtonCall(self, u, Z, h, F0, F1, wt, coefficients, tol, max_iter)



def _getrf():
    """Addresses of LAPACK's dgetrf, zgetrf and BLAS's dgemm as scipy exports them
    (scipy.linalg.cython_lapack / cython_blas capsules): the library calls the BLAS scipy ships
    instead of linking one itself."""
    if "getrf" not in _LIB:
        import scipy.linalg.cython_blas as cb
        import scipy.linalg.cython_lapack as cl
        api = ctypes.pythonapi
        api.PyCapsule_GetName.restype = ctypes.c_char_p
        api.PyCapsule_GetName.argtypes = [ctypes.py_object]
        api.PyCapsule_GetPointer.restype = ctypes.c_void_p
        api.PyCapsule_GetPointer.argtypes = [ctypes.py_object, ctypes.c_char_p]
        caps = [cl.__pyx_capi__["dgetrf"], cl.__pyx_capi__["zgetrf"], cb.__pyx_capi__["dgemm"]]
        _LIB["getrf"] = tuple(api.PyCapsule_GetPointer(c, api.PyCapsule_GetName(c)) for c in caps)
    return _LIB["getrf"]


class NewtonCall:
    """The whole simplified Newton iteration of a Radau IIA step in one C call
    (residual.c, fm_radau_newton), bound to the stepper's arrays (:meth:`Problem.newton_call`):
    ``call(floor)`` iterates Z in place and returns (converged, residual sweeps, iterations,
    rate); ``floor`` is the round-off level of the increments at which a stalled rate counts as
    converged."""

    def __init__(self, problem, u, Z, h, F0, F1, wt, coefficients, tol, max_iter):
        a = problem._args
        self._coef = (ctypes.c_void_p * 6)(*coefficients)
        self._out = np.empty(3)
        self._f = problem.lib.fm_radau_newton
        self._head = (problem.n, problem.m, a[0], a[1], u.ctypes.data, Z.ctypes.data, h,
                      *problem._loads, problem.G, problem.c, self._coef, F0.ref, F1.ref,
                      wt.ctypes.data, float(tol), int(max_iter))
        self._tail = (self._out.ctypes.data, a[2], a[3])
        self._keep = (u, Z, wt, F0, F1)

    def __call__(self, floor):
        ok = self._f(*self._head, floor, *self._tail)
        o = self._out
        return bool(ok), int(o[0]), int(o[1]), float(o[2])


class SingularFactor(ArithmeticError):
    """A Newton matrix J + sigma E is singular (its Schur complement on t is)."""


class _Groups(ctypes.Structure):
    """fm_groups of residual.c."""
    _fields_ = [("n", ctypes.c_int), ("kr", ctypes.c_int), ("kt", ctypes.c_int),
                ("kF", ctypes.c_int), ("kM", ctypes.c_int), ("cr", ctypes.c_void_p),
                ("ct", ctypes.c_void_p), ("cF", ctypes.c_void_p), ("cM", ctypes.c_void_p)]


class _Factor(ctypes.Structure):
    """fm_factor of residual.c."""
    _fields_ = [("g", ctypes.POINTER(_Groups)), ("P", ctypes.c_void_p), ("Ep", ctypes.c_void_p),
                ("Qa", ctypes.c_void_p), ("Qb", ctypes.c_void_p), ("sigma_re", ctypes.c_double),
                ("sigma_im", ctypes.c_double), ("LU", ctypes.c_void_p), ("piv", ctypes.c_void_p)]


class Factor:
    """A structured factorisation (:meth:`Problem.factor`): the C struct and the arrays it
    points into (kept alive with it)."""

    def __init__(self, struct, arrays, is_complex):
        self.struct, self.arrays, self.complex = struct, arrays, is_complex
        self.call = self.call_tail = None
        self.ref = ctypes.byref(struct)


#: the time-steppers a run can use (``runs.RunConfig.stepper``)
STEPPERS = ("compiled", "reference")
_NOTICE = []


def make_stepper(kind, N, force, G, c, idx, residual, jacobians, h, actuation=model.TIP,
                 **options):
    """The Radau IIA stepper of a run: "compiled" a ``timestep.CompiledRadau5`` on
    :class:`Problem` (N, force, G, c, idx, actuation); "reference" a ``timestep.Radau5`` on the given numpy
    ``residual``/``jacobians``.  Where the compiled library cannot be built, "compiled" falls back
    to the reference with a one-line notice on stderr (once per process): the same scheme and
    policy, so the same results to the Newton tolerance, only slower."""
    from .timestep import Radau5, compiled_stepper
    if kind not in STEPPERS:
        raise ValueError(f"unknown stepper {kind!r} (one of {', '.join(STEPPERS)})")
    if kind == "compiled":
        ok, why = available()
        if ok:
            return compiled_stepper(Problem(N, force, G, c, idx, actuation), h, **options)
        if not _NOTICE:
            import sys
            print(f"fullmodel: notice: compiled residual unavailable ({why}); "
                  "using the numpy reference stepper", file=sys.stderr)
            _NOTICE.append(why)
    return Radau5(residual, jacobians, h, **options)
