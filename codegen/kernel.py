"""Python API of the compiled amplitude-equation kernel (docs/ARCHITECTURE.md, "Kernel API").

``Kernel(name)`` loads (building on first use) the C library made of the generated kernel ``name``
and the DOP853 template; ``Kernel.for_problem(problem, restriction)`` asks a registered problem
(:mod:`problem.problems`) for its kernel. Every kernel has:

* ``rhs(y, p)``, ``jacobian(y, p)``: eq. (amplitude shear) in real form and its exact Jacobian,
  for one state or a stack of states (rows);
* ``linearisation(Abar, nu, p)``: eq. (linearised about quasisteady) as a real matrix,
  ``steady_residual(Abar, nu, p)``: eq. (amplitude steady);
* ``integrate(y0, t_end, p, rtol, atol, t_eval=None)``: one trajectory (adaptive DOP853, dense
  output at ``t_eval``, events: limit cycle, blow-up, decay), called through the single-call
  extension (codegen/single_call.c, about 1 us a call; bench/kernel.py) where it can be built, else
  through ctypes: the same library function either way, the same bits;
* ``integrate_batch(Y0, P, t_end, rtol, atol, threads=0)``: many trajectories in one call, on
  POSIX threads.

State y = (Re A_x, Im A_x, Re A_y, Im A_y) (restriction A_y = 0: (Re A_x, Im A_x); in the frame
of the forcing the components of B, A = e^(i D t) B); p: the problem's parameter layout
(``Kernel.parameter_names``), e.g. (alpha_r, alpha_i, beta_r, beta_i, gamma_r, gamma_i, xi_par_r,
xi_par_i, xi_perp_r, xi_perp_i, dF, G) for the paper's problem.
"""
from __future__ import annotations

import ctypes
import hashlib
import importlib.machinery
import importlib.util
import inspect
import sys
import threading
import types
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

import artifacts
from problem import problems as _problems

from . import build as _build
from . import sources as _src

STATUS = {0: "done", 1: "limit_cycle", 2: "blowup", 3: "decay", -1: "nonfinite",
          -2: "max_steps", -3: "step_too_small", -4: "bad_input", -5: "no_memory"}
MESSAGES = {
    0: "reached t_end",
    1: "limit cycle reached: the phase invariants are stationary (a quasi-steady state)",
    2: "blow-up: |A| exceeded the threshold",
    3: "decay: |A| fell below the threshold (steady deflection)",
    -1: "non-finite state or right-hand side",
    -2: "maximum number of steps reached",
    -3: "step size underflow",
    -4: "bad input (rtol <= 0, atol < 0, t_end < t0 or non-finite parameters)",
    -5: "out of memory for the step record",
}
_NOPT = 8


_RECORD_ROWS = 512    # accepted steps that fit the lent buffers (a limit-cycle run takes ~100)


class _Record(ctypes.Structure):
    """sf_record of dop853.c: the accepted steps, malloc'd by the integrator."""
    # addresses as void pointers: a record is built around caller buffers on every call, and
    # POINTER(c_double) fields would cost a conversion each
    _fields_ = [("t", ctypes.c_void_p), ("y", ctypes.c_void_p),
                ("n", ctypes.c_long), ("cap", ctypes.c_long), ("external", ctypes.c_int)]


class IntegrationError(RuntimeError):
    """An integration ended in an error status; ``.result`` holds what was computed."""

    def __init__(self, message, result):
        super().__init__(message)
        self.result = result


# slots: the single-call extension (codegen/single_call.c) fills the fields in place, as
# __init__ would, at a fraction of the cost of running it
@dataclass(slots=True)
class Trajectory:
    """One integrated trajectory. ``t``, ``y``: the t_eval points (or every accepted step)."""
    t: np.ndarray
    y: np.ndarray
    status: int
    t_final: float
    y_final: np.ndarray
    nfev: int
    nstep: int
    naccept: int
    nreject: int

    @property
    def event(self) -> str:
        return STATUS[self.status]

    @property
    def message(self) -> str:
        return MESSAGES[self.status] + f" (t = {self.t_final:.6g})"

    @property
    def success(self) -> bool:
        return self.status >= 0


@dataclass
class Batch:
    """Final states of a batch (row k: trajectory k), with status codes and work counters."""
    y: np.ndarray
    t: np.ndarray
    status: np.ndarray
    nfev: np.ndarray
    nstep: np.ndarray
    naccept: np.ndarray
    nreject: np.ndarray
    threads: int = field(default=1)


_SOURCE_CACHE: dict = {}
_NOTED: set = set()


def kernel_source(kernel: str, equation=None) -> str:
    """C source of the kernel called ``kernel``; never writes a tracked file.

    Default (``equation=None``): generated/kernel_<kernel>.c if it was emitted from its problem's
    amplitude equation (generated/ + ``problem.file_name("amplitude_equation", "json")``) by this
    emitter (the hashes in its header). If it is stale or missing, the C is emitted into the
    git-ignored generated/cache/codegen/ instead (reused by later loads) with a one-line note on
    stderr: only ``python -m codegen emit`` (``make derive``) writes generated/. With an explicit
    ``equation`` path the C is emitted from that file, cached the same way. Without any equation
    file the committed generated/kernel_<kernel>.c is used.
    """
    problem, _ = _src.owner(kernel)
    default = _src.default_equation(problem)
    eq_path = Path(equation) if equation is not None else default
    c_path = _src.kernel_path(kernel)
    if not eq_path.exists():
        if equation is None and c_path.exists():
            return c_path.read_text()
        raise FileNotFoundError(
            f"{eq_path}: no amplitude equation of problem {problem.name!r} to build the kernel "
            f"from; run `make derive` (python -m derivation derive --scenario {problem.name}) "
            "first")
    doc = _src.read_equation_document(eq_path, problem)
    expr_sha = _src.document_expression_sha256(doc)
    key = (expr_sha, kernel, str(eq_path.resolve()))
    if key in _SOURCE_CACHE:
        return _SOURCE_CACHE[key]
    is_default = eq_path.resolve() == default.resolve()
    text = None
    if is_default and c_path.is_file():
        committed = c_path.read_text()
        if _src.c_is_from(committed, expr_sha):
            text = committed
    if text is None:
        text, where = _emit_to_cache(kernel, problem, eq_path, doc, expr_sha)
        if is_default and key not in _NOTED:
            _NOTED.add(key)
            state = (f"is stale (not emitted from {eq_path.name} by this emitter)"
                     if c_path.exists() else "is missing")
            print(f"codegen: note: generated/{c_path.name} {state}; using {where}; run "
                  "`make derive` to update generated/", file=sys.stderr)
    _SOURCE_CACHE[key] = text
    return text


def _emit_to_cache(kernel, problem, eq_path, doc, expr_sha):
    """(C text, where it lives): emitted from ``eq_path`` into generated/cache/codegen/, or read
    from there if an earlier load emitted it. The file name keys every input of the emitted text
    (kernel, expression, emitter, the header's file name and declared hash)."""
    parts = [kernel, expr_sha, _src.emitter_sha256(), eq_path.name, str(doc.get("sha256", ""))]
    h = hashlib.sha256("\0".join(parts).encode()).hexdigest()[:24]
    cached = _src.cache_dir() / f"kernel_{kernel}-{h}.c"
    try:
        text = cached.read_text()
        if _src.c_is_from(text, expr_sha):
            return text, _shown(cached)
    except OSError:
        pass
    from . import emit as _emit     # SymPy is imported only when there is C to write
    text = _emit.emit_kernel(_emit.load_equation(eq_path, problem), kernel)
    try:
        artifacts.atomic_write_text(cached, text)
    except OSError:
        # a read-only checkout still works: the C is used from memory
        return text, "C emitted in memory (cache not writable)"
    return text, _shown(cached)


def _shown(path: Path) -> str:
    """``path`` relative to the project root when it lies inside it (short, machine-independent)."""
    try:
        return str(path.relative_to(artifacts.ROOT))
    except ValueError:
        return str(path)


_EXTENSIONS: dict = {}


def single_call_extension(lib_dir=None):
    """The single-call extension module (codegen/single_call.c), built on first use
    (:func:`codegen.build.build_extension`) and loaded once per process and file; raises
    ``codegen.build.ExtensionUnavailable`` if it cannot be built or loaded."""
    path = _build.build_extension(lib_dir)
    mod = _EXTENSIONS.get(path)
    if mod is None:
        try:
            loader = importlib.machinery.ExtensionFileLoader(_build.EXTENSION_MODULE, str(path))
            spec = importlib.util.spec_from_file_location(_build.EXTENSION_MODULE, path,
                                                          loader=loader)
            mod = importlib.util.module_from_spec(spec)
            loader.exec_module(mod)
        except ImportError as exc:
            raise _build.ExtensionUnavailable(f"{path.name}: cannot be loaded: {exc}") from None
        _EXTENSIONS[path] = mod
    return mod


def _f64(a, name):
    a = np.ascontiguousarray(a, dtype=np.float64)
    return a


def _ptr(a):
    return ctypes.c_void_p(a.ctypes.data)


class Kernel:
    """The compiled kernel ``name`` of a registered problem ("full", "planar", "shear_free",
    "forced", ...: ``codegen.sources.kernel_names()``); ``problem`` (a name or a Problem), if
    given, must own it. ``Kernel.for_problem(problem, restriction)`` finds the name.

    ``problem``, ``restriction`` and ``parameter_names`` (the layout of p) say what it integrates.
    ``cflags``: the compiler flags (default :data:`codegen.build.CFLAGS`; e.g.
    :data:`codegen.build.PORTABLE_CFLAGS`). A library is cached per flag set, so kernels built
    with different flags live side by side. Within one library the single-run and batch paths
    do bit-identical arithmetic for either flag set (contraction off, see codegen/build.py);
    libraries built with different flags agree to the integrator's error control, not bitwise.

    ``single_call``: how ``integrate`` reaches the library. "extension" (a CPython extension,
    codegen/single_call.c, that calls the library's sf_integrate directly: about 1 us of
    overhead a call), "ctypes" (about 16 us; bench/kernel.py measures both), or "auto" (the
    default: the extension, or ctypes with a one-line note on stderr if the extension cannot be
    built, e.g. without Python's headers). Both call the same library function, so their results are
    identical bit for bit; ``single_call_path`` says which one runs.
    """

    def __init__(self, name: str = "full", equation=None, lib_dir=None, *, cflags=None,
                 problem=None, single_call="auto"):
        if single_call not in ("auto", "extension", "ctypes"):
            raise ValueError(f"single_call must be 'auto', 'extension' or 'ctypes', got "
                             f"{single_call!r}")
        owner, restriction = _src.owner(name)
        if problem is not None and _problems.get(problem).name != owner.name:
            raise ValueError(f"kernel {name!r} belongs to problem {owner.name!r}, not "
                             f"{_problems.get(problem).name!r}")
        self.name = name
        self.problem = owner
        self.restriction = restriction
        self.parameter_names = _src.parameter_names(owner)
        self._tls = threading.local()
        self.c_source = kernel_source(name, equation)
        self.cflags = tuple(_build.CFLAGS if cflags is None else cflags)
        self.library = _build.build(self.c_source, lib_dir, cflags=self.cflags)
        lib = ctypes.CDLL(str(self.library))
        self._lib = lib
        lib.sf_scene.restype = ctypes.c_char_p
        lib.sf_source_sha256.restype = ctypes.c_char_p
        self.dim = int(lib.sf_dim())
        self.npar = int(lib.sf_npar())
        if (lib.sf_scene().decode() != name or lib.sf_nopt() != _NOPT
                or self.npar != len(self.parameter_names)):
            raise RuntimeError(f"{self.library}: library does not match kernel {name!r} of "
                               f"problem {owner.name!r}")
        self.source_sha256 = lib.sf_source_sha256().decode()
        vp, L, D, I = ctypes.c_void_p, ctypes.c_long, ctypes.c_double, ctypes.c_int
        for name in ("sf_rhs_many", "sf_jacobian_many"):
            getattr(lib, name).argtypes = [L, vp, vp, L, vp]
            getattr(lib, name).restype = None
        for name in ("sf_linearisation_many", "sf_steady_many"):
            getattr(lib, name).argtypes = [L, vp, vp, vp, L, vp]
            getattr(lib, name).restype = None
        lib.sf_integrate.argtypes = [vp, D, vp, D, D, D, vp, vp, L, vp, vp, vp]
        lib.sf_integrate.restype = I
        lib.sf_free.argtypes = [vp]
        lib.sf_free.restype = None
        lib.sf_record_take.argtypes = [vp, vp]
        lib.sf_record_take.restype = None
        lib.sf_integrate_batch.argtypes = [L, vp, vp, L, D, D, D, D, vp, I, vp, vp, vp, vp]
        lib.sf_integrate_batch.restype = I
        lib.sf_bench_rhs.argtypes = [vp, vp, L, vp]
        lib.sf_bench_rhs.restype = D
        self.single_call_path = "ctypes"
        # a subclass's own integrate is left in place
        if single_call != "ctypes" and type(self).integrate is Kernel.integrate:
            self._bind_extension(lib_dir, required=single_call == "extension")

    def _bind_extension(self, lib_dir, required):
        """Bind the single-call extension to this library (the instance's ``integrate``); without
        it, ctypes."""
        try:
            ext = single_call_extension(lib_dir)
        except _build.ExtensionUnavailable as exc:
            if required:
                raise
            if str(exc) not in _NOTED:
                _NOTED.add(str(exc))
                print(f"codegen: note: single-call extension unavailable ({exc}); "
                      "Kernel.integrate runs through ctypes (same results, ~15 us more a call)",
                      file=sys.stderr)
            return
        if ext.NOPT != _NOPT:
            raise RuntimeError(f"single-call extension has {ext.NOPT} options, kernel {_NOPT}")
        addr = ctypes.cast(self._lib.sf_integrate, ctypes.c_void_p).value
        take = ctypes.cast(self._lib.sf_record_take, ctypes.c_void_p).value
        sig = inspect.signature(Kernel.integrate).parameters
        names = tuple(sig)[1:]
        defaults = tuple(None if sig[n].default is inspect.Parameter.empty else sig[n].default
                         for n in names)
        binding = ext.bind(addr, take, self.dim, self.npar, Trajectory, self._lib,
                           types.MethodType(Kernel.integrate, self), Kernel._failed, names,
                           defaults)
        # the instance's integrate is the extension's: a Python method in front of it would
        # cost a third of the budget; Kernel.integrate stays the ctypes path it falls back to
        self.integrate = binding.integrate
        self.single_call_path = "extension"

    @classmethod
    def for_problem(cls, problem, restriction: str = "", **options) -> "Kernel":
        """The kernel of ``problem`` (a registered name or a Problem) with that restriction (""
        the whole system, "A_y = 0" the invariant plane; one of the problem's kernel names is
        taken as that kernel); ``options`` as for ``Kernel``. Raises
        ``codegen.sources.UnknownKernel`` if the problem declares no such kernel."""
        if restriction in _problems.get(problem).kernels:
            return cls(restriction, problem=problem, **options)
        return cls(_src.kernel_of(problem, restriction), problem=problem, **options)

    def __repr__(self):
        return f"Kernel({self.name!r}, dim={self.dim}, library={self.library.name})"

    def _record_buffers(self):
        rb = getattr(self._tls, "rec", None)
        if rb is None:
            tb, yb = np.empty(_RECORD_ROWS), np.empty((_RECORD_ROWS, self.dim))
            rb = self._tls.rec = (tb, yb, tb.ctypes.data, yb.ctypes.data)
        return rb

    def _workspace(self):
        ws = getattr(self._tls, "ws", None)
        if ws is None:
            arr = np.zeros(self.dim + self.npar + _NOPT + self.dim + 6)
            ws = self._tls.ws = (arr, arr.ctypes.data)
        return ws

    # -- pointwise evaluation ------------------------------------------------------------------
    def _points(self, y, p, ylen):
        y = _f64(y, "y")
        p = _f64(p, "p")
        single = y.ndim == 1
        Y = y.reshape(-1, ylen) if y.size else y.reshape(0, ylen)
        if y.shape[-1] != ylen:
            raise ValueError(f"state must have {ylen} components (kernel {self.name!r}), got "
                             f"shape {y.shape}")
        if p.shape[-1] != self.npar:
            raise ValueError(f"parameters must have {self.npar} entries, got shape {p.shape}")
        if p.ndim == 1:
            P, stride = p, 0
        else:
            P = p.reshape(-1, self.npar)
            if P.shape[0] != Y.shape[0]:
                raise ValueError("y and p must have the same number of rows")
            stride = self.npar
        return single, Y, P, stride

    def rhs(self, y, p):
        """Eq. (amplitude shear) in real form at y (shape (dim,) or (n, dim))."""
        single, Y, P, stride = self._points(y, p, self.dim)
        out = np.empty_like(Y)
        self._lib.sf_rhs_many(Y.shape[0], _ptr(Y), _ptr(P), stride, _ptr(out))
        return out[0] if single else out.reshape(np.shape(y))

    def jacobian(self, y, p):
        """Exact Jacobian d f_i / d y_j (shape (dim, dim) or (n, dim, dim))."""
        single, Y, P, stride = self._points(y, p, self.dim)
        out = np.empty((Y.shape[0], self.dim, self.dim))
        self._lib.sf_jacobian_many(Y.shape[0], _ptr(Y), _ptr(P), stride, _ptr(out))
        return out[0] if single else out

    def _abar(self, Abar):
        a = np.asarray(Abar)
        if np.iscomplexobj(a):
            a = np.atleast_1d(a)
            if a.shape[-1] != self.dim // 2:
                raise ValueError(f"complex Abar must have {self.dim // 2} components")
            r = np.empty(a.shape[:-1] + (self.dim,))
            r[..., 0::2], r[..., 1::2] = a.real, a.imag
            return r
        return np.asarray(a, dtype=float)

    def linearisation(self, Abar, nu, p):
        """Eq. (linearised about quasisteady): the real matrix L with da/dt = L a, for the
        perturbation a of A = e^(i nu t)(Abar + a). ``Abar``: complex components or real state."""
        A = self._abar(Abar)
        single, Y, P, stride = self._points(A, p, self.dim)
        nu = np.ascontiguousarray(np.broadcast_to(np.asarray(nu, float), (Y.shape[0],)))
        out = np.empty((Y.shape[0], self.dim, self.dim))
        self._lib.sf_linearisation_many(Y.shape[0], _ptr(Y), _ptr(nu), _ptr(P), stride, _ptr(out))
        return out[0] if single else out

    def steady_residual(self, Abar, nu, p):
        """Eq. (amplitude steady): residual (real form) of the quasi-steady ansatz e^(i nu t) Abar."""
        A = self._abar(Abar)
        single, Y, P, stride = self._points(A, p, self.dim)
        nu = np.ascontiguousarray(np.broadcast_to(np.asarray(nu, float), (Y.shape[0],)))
        out = np.empty_like(Y)
        self._lib.sf_steady_many(Y.shape[0], _ptr(Y), _ptr(nu), _ptr(P), stride, _ptr(out))
        return out[0] if single else out

    # -- integration ---------------------------------------------------------------------------
    _OPTION_CACHE: dict = {}

    @classmethod
    def _options(cls, *key):
        """The options vector of dop853.c (cached: building it costs more than a short run)."""
        o = cls._OPTION_CACHE.get(key)
        if o is None:
            o = cls._make_options(*key)
            if len(cls._OPTION_CACHE) < 1024:
                cls._OPTION_CACHE[key] = o
        return o

    @staticmethod
    def _make_options(first_step, max_step, max_steps, limit_cycle_tol, limit_cycle_periods,
                      blowup, decay):
        o = np.zeros(_NOPT)
        o[0] = first_step or 0.0
        o[1] = max_step or 0.0
        o[2] = max_steps or 0
        o[3] = limit_cycle_tol or 0.0
        o[4] = limit_cycle_periods
        o[5] = blowup or 0.0
        o[6] = decay or 0.0
        if limit_cycle_tol is not None and not limit_cycle_tol > 0:
            raise ValueError("limit_cycle_tol must be positive (or None to switch the event off)")
        o.setflags(write=False)
        return o

    def _check_tolerances(self, rtol, atol):
        if not (np.isfinite(rtol) and rtol > 0):
            raise ValueError(f"rtol must be positive, got {rtol}")
        if not (np.isfinite(atol) and atol >= 0):
            raise ValueError(f"atol must be non-negative, got {atol}")

    def integrate(self, y0, t_end, p, rtol=1e-9, atol=1e-12, t_eval=None, *, t0=0.0,
                  first_step=None, max_step=None, max_steps=None, limit_cycle_tol=None,
                  limit_cycle_periods=1.0, blowup=1e4, decay=None, raise_on_error=True):
        """Integrate from (t0, y0) to t_end with DOP853 (Hairer's control; rtol, atol scalars).

        ``t_eval``: sorted times in [t0, t_end] at which the order-7 dense output is returned;
        otherwise ``t``, ``y`` hold every accepted step. Events stop the run early: limit cycle
        (``limit_cycle_tol``, see dop853.c lc_eta), blow-up (|A| > ``blowup``; the default 1e4 is
        reachable: a cubic blow-up can be followed in double precision only to |A| ~ 1e5-1e6,
        after which steps underflow), decay
        (|A| < ``decay``); t_eval points after an event are NaN. Error statuses (non-finite state,
        step budget, step underflow) raise IntegrationError unless ``raise_on_error`` is False.
        """
        # This is the ctypes path. With the single-call extension bound (``single_call_path``
        # "extension") the instance's ``integrate`` is the extension's, with this signature and
        # these results; it runs the common case itself and hands every other call (unusual
        # types, bad input) to this method.
        self._check_tolerances(rtol, atol)
        y0 = np.asarray(y0, dtype=np.float64)
        p = np.asarray(p, dtype=np.float64)
        dim = self.dim
        if y0.shape != (dim,):
            raise ValueError(f"y0 must have shape ({dim},), got {y0.shape}")
        if p.shape != (self.npar,):
            raise ValueError(f"p must have shape ({self.npar},), got {p.shape}")
        if not (t_end >= t0 and t_end < np.inf):
            raise ValueError(f"need finite t_end >= t0, got t0 = {t0}, t_end = {t_end}")
        opts = self._options(first_step, max_step, max_steps, limit_cycle_tol,
                             limit_cycle_periods, blowup, decay)
        # one per-thread workspace with a known address: y0 | p | opts | out (y_final, t_final,
        # counters, n_eval) -- taking the address of fresh arrays costs more than a short run
        ws, base = self._workspace()
        o_p, o_opt = dim, dim + self.npar
        o_out = o_opt + _NOPT
        ws[:dim] = y0
        ws[o_p:o_opt] = p
        ws[o_opt:o_out] = opts
        args = (base + 8 * o_p, t0, base, t_end, rtol, atol, base + 8 * o_opt)
        if t_eval is not None:
            te = np.ascontiguousarray(np.atleast_1d(t_eval), dtype=np.float64)
            if te.ndim != 1 or np.any(np.diff(te) < 0) or (te.size and (te[0] < t0
                                                                          or te[-1] > t_end)):
                raise ValueError("t_eval must be sorted and lie in [t0, t_end]")
            ye = np.full((te.size, dim), np.nan)
            st = self._lib.sf_integrate(*args, te.ctypes.data, te.size, ye.ctypes.data, None,
                                        base + 8 * o_out)
            t_out, y_out = te, ye
        else:
            # lend the integrator this thread's record buffers (addresses known: no per-call
            # allocation) for a typical run; a longer run moves to memory of its own
            tb, yb, ta, ya = self._record_buffers()
            rec = _Record(ta, ya, 0, _RECORD_ROWS, 1)
            st = self._lib.sf_integrate(*args, None, 0, None, ctypes.byref(rec), base + 8 * o_out)
            if rec.external:
                t_out, y_out = tb[:rec.n].copy(), yb[:rec.n].copy()
            else:
                buf = np.empty((rec.n, dim + 1))
                self._lib.sf_record_take(ctypes.byref(rec), buf.ctypes.data)
                t_out, y_out = buf[:, 0], buf[:, 1:]
        out = ws[o_out:o_out + dim + 6].copy()
        res = Trajectory(t=t_out, y=y_out, status=int(st), t_final=float(out[dim]),
                         y_final=out[:dim], nfev=int(out[dim + 1]), nstep=int(out[dim + 2]),
                         naccept=int(out[dim + 3]), nreject=int(out[dim + 4]))
        if st < 0:
            self._failed(res, y0, raise_on_error)
        return res

    @staticmethod
    def _failed(res, y0, raise_on_error):
        """Raise for the error status of ``res`` (a bad input always; a failed run unless
        ``raise_on_error`` is False)."""
        if res.status == -4:
            raise ValueError("bad input: parameters must be finite (and rtol > 0, atol >= 0, "
                             "t_end >= t0)")
        if res.status == -1 and res.nfev == 0:
            raise FloatingPointError(f"non-finite initial state y0 = {np.asarray(y0, float)}")
        if raise_on_error:
            raise IntegrationError(f"integration failed: {res.message}; last state "
                                   f"{res.y_final}", res)

    def integrate_batch(self, Y0, P, t_end, rtol=1e-9, atol=1e-12, threads=0, *, t0=0.0,
                        first_step=None, max_step=None, max_steps=None, limit_cycle_tol=None,
                        limit_cycle_periods=1.0, blowup=1e4, decay=None):
        """Integrate every row of Y0 (shape (n, dim)) with parameters P (shape (npar,) shared, or
        (n, npar)) to t_end in one call, on ``threads`` POSIX threads (0: all cores). Returns the
        final states and per-row status codes (no exceptions: check ``status``)."""
        self._check_tolerances(rtol, atol)
        Y0 = _f64(Y0, "Y0")
        if Y0.ndim != 2 or Y0.shape[1] != self.dim:
            raise ValueError(f"Y0 must have shape (n, {self.dim}), got {Y0.shape}")
        n = Y0.shape[0]
        P = _f64(P, "P")
        if P.shape == (self.npar,):
            stride = 0
        elif P.shape == (n, self.npar):
            stride = self.npar
        else:
            raise ValueError(f"P must have shape ({self.npar},) or ({n}, {self.npar})")
        if not (np.isfinite(t_end) and t_end >= t0):
            raise ValueError(f"need finite t_end >= t0, got t0 = {t0}, t_end = {t_end}")
        opts = self._options(first_step, max_step, max_steps, limit_cycle_tol,
                             limit_cycle_periods, blowup, decay)
        Y = np.empty_like(Y0)
        T = np.empty(n)
        status = np.empty(n, dtype=np.intc)
        cnt = np.zeros((n, 4), dtype=np.int64)
        used = self._lib.sf_integrate_batch(n, _ptr(Y0), _ptr(P), stride, float(t0), float(t_end),
                                            float(rtol), float(atol), _ptr(opts), int(threads),
                                            _ptr(Y), _ptr(T), _ptr(status), _ptr(cnt))
        return Batch(y=Y, t=T, status=status.astype(int), nfev=cnt[:, 0], nstep=cnt[:, 1],
                     naccept=cnt[:, 2], nreject=cnt[:, 3], threads=int(used))

    def ns_per_rhs(self, y, p, n=10_000_000, cpu=False):
        """Nanoseconds per right-hand-side call, timed in C over n dependent calls: wall clock,
        or with ``cpu=True`` the calling thread's CPU time (robust on a shared machine)."""
        y = _f64(y, "y")
        p = _f64(p, "p")
        c = np.zeros(1)
        wall = float(self._lib.sf_bench_rhs(_ptr(y), _ptr(p), int(n), _ptr(c)))
        return float(c[0]) if cpu else wall


def to_state(A) -> np.ndarray:
    """Real state (Re A_x, Im A_x, Re A_y, Im A_y) from complex components (A_x, A_y).

    >>> to_state([1 + 2j, 4 - 3j])
    array([ 1.,  2.,  4., -3.])
    """
    A = np.asarray(A, dtype=complex)
    y = np.empty(A.shape[:-1] + (2 * A.shape[-1],))
    y[..., 0::2], y[..., 1::2] = A.real, A.imag
    return y


def to_complex(y) -> np.ndarray:
    """Complex components (A_x, A_y) from the real state.

    >>> to_complex([1.0, 2.0, 0.0, -3.0])
    array([1.+2.j, 0.-3.j])
    """
    y = np.asarray(y, dtype=float)
    return y[..., 0::2] + 1j * y[..., 1::2]
