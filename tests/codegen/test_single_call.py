"""The single-call extension (codegen/single_call.c) behind ``Kernel.integrate``: used by default,
the ctypes path's results bit for bit (the same library function does the arithmetic), its
errors for bad input, a clear fallback to ctypes where it cannot be built, and thread safety.

Every comparison is between two Kernel objects of one build (the same library file), one with
the extension and one with ``single_call="ctypes"``, on the host's and the portable flags.
"""
import gc
import importlib.util
import inspect
import threading
import weakref
from pathlib import Path

import numpy as np
import pytest

from codegen import build
from codegen import kernel as kmod
from codegen.kernel import IntegrationError, Kernel

_spec = importlib.util.spec_from_file_location(
    "amplitude_fixture", Path(__file__).resolve().parents[1] / "fixtures" / "amplitude_fixture.py")
af = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(af)

Y0 = np.array([0.01, 0.0, 0.003, 0.002])
BUILDS = {"native": build.CFLAGS, "portable": build.PORTABLE_CFLAGS}
FIELDS = ("t", "y", "status", "t_final", "y_final", "nfev", "nstep", "naccept", "nreject")


@pytest.fixture(scope="module", params=list(BUILDS))
def pair(request):
    """(extension kernel, ctypes kernel) of one build, and the parameters at dF = 0.1, G = 1."""
    eq = af.equation_path()
    flags = BUILDS[request.param]
    ext = Kernel("full", equation=eq, cflags=flags)
    ref = Kernel("full", equation=eq, cflags=flags, single_call="ctypes")
    assert ext.library == ref.library
    return ext, ref, af.params(0.1, 1.0)


def same(a, b):
    """Every field of two Trajectories equal bit for bit (arrays: values, dtype and shape)."""
    assert type(a) is type(b) is kmod.Trajectory
    for f in FIELDS:
        x, y = getattr(a, f), getattr(b, f)
        if isinstance(y, np.ndarray):
            assert isinstance(x, np.ndarray) and x.dtype == y.dtype and x.shape == y.shape, f
            assert np.array_equal(x, y, equal_nan=True), f
            assert x.tobytes() == np.ascontiguousarray(y).tobytes(), f   # -0.0 and NaN bits too
        else:
            assert type(x) is type(y) and x == y, f


def test_extension_is_the_default(pair):
    ext, ref, _ = pair
    assert ext.single_call_path == "extension" and ref.single_call_path == "ctypes"
    assert not inspect.ismethod(ext.integrate)          # the extension's, not the Python method
    assert inspect.ismethod(ref.integrate)


def test_signature_is_the_python_methods():
    ext = Kernel("full", equation=af.equation_path())
    mine = inspect.signature(ext.integrate).parameters
    theirs = list(inspect.signature(Kernel.integrate).parameters.values())[1:]
    assert [(p.name, p.kind, p.default) for p in mine.values()] == \
        [(p.name, p.kind, p.default) for p in theirs]


CASES = {
    "tol 1e-6": (dict(), (Y0, 30.0, None, 1e-6, 1e-8)),
    "tol 1e-9": (dict(), (Y0, 30.0, None, 1e-9, 1e-11)),
    "defaults": (dict(), (Y0, 5.0, None)),
    # > 512 accepted steps: the record moves from the lent buffers to the library's memory
    "long record": (dict(), (Y0, 300.0, None, 1e-13, 1e-15)),
    "limit cycle": (dict(limit_cycle_tol=1e-6), (Y0, 200.0, None, 1e-9, 1e-11)),
    "blow-up": (dict(blowup=0.02), (Y0 * 3, 200.0, "blowup", 1e-9, 1e-11)),
    "decay": (dict(decay=1e-3), (Y0, 50.0, "decay", 1e-9, 1e-11)),
    "options": (dict(t0=1.5, first_step=1e-3, max_step=0.25, max_steps=10_000,
                     limit_cycle_periods=2.0), (Y0, 20.0, None, 1e-8, 1e-10)),
    "lists and ints": (dict(t0=0), ([0.01, 0, 0.003, 0.002], 7, "list", 1e-9, 0)),
    "strided y0": (dict(), (np.repeat(Y0, 2)[::2], 10.0, None, 1e-9, 1e-11)),
    "float32 y0 (declined)": (dict(), (Y0.astype(np.float32), 10.0, None, 1e-9, 1e-11)),
    "numpy scalars": (dict(), (Y0, np.float64(10.0), None, np.float32(1e-7), np.int64(0))),
    "-0.0 first step": (dict(first_step=-0.0), (Y0, 10.0, None, 1e-9, 1e-11)),
    "zero length": (dict(), (Y0, 0.0, None, 1e-9, 1e-11)),
}


@pytest.mark.parametrize("case", list(CASES))
def test_same_bits_as_ctypes(pair, case):
    ext, ref, p = pair
    kw, (y0, t_end, what, *tol) = CASES[case]
    pp = list(p) if what == "list" else p
    if what == "blowup":
        pp = af.params(0.3, 0.0)
    if what == "decay":
        pp = af.params(-0.5, 0.0)
    a = ext.integrate(y0, t_end, pp, *tol, **kw)
    b = ref.integrate(y0, t_end, pp, *tol, **kw)
    same(a, b)
    expected = {"limit cycle": 1, "blow-up": 2, "decay": 3}.get(case, 0)
    assert a.status == expected
    if case == "long record":
        assert a.naccept > 512


T_EVALS = {
    "array": np.linspace(0.0, 30.0, 7),
    "list": [0.0, 1.5, 1.5, 29.0],
    "one point": [30.0],
    "empty": [],
    "strided (copied)": np.linspace(0.0, 30.0, 14)[::2],
    "float32 (converted)": np.linspace(0.0, 30.0, 7, dtype=np.float32),
    "scalar": 3.0,
    "after an event": np.linspace(0.0, 200.0, 5),
}


@pytest.mark.parametrize("case", list(T_EVALS))
def test_t_eval_same_bits(pair, case):
    ext, ref, p = pair
    te = T_EVALS[case]
    kw = dict(blowup=0.02) if case == "after an event" else {}
    pp = af.params(0.3, 0.0) if kw else p
    a = ext.integrate(Y0 * 3 if kw else Y0, 200.0, pp, 1e-9, 1e-11, te, **kw)
    b = ref.integrate(Y0 * 3 if kw else Y0, 200.0, pp, 1e-9, 1e-11, te, **kw)
    same(a, b)
    if case == "array":
        assert a.t is te                # as np.ascontiguousarray returns it
    if kw:
        assert a.status == 2 and np.isnan(a.y[-1]).all()


def test_keywords_same_bits(pair):
    ext, ref, p = pair
    kw = dict(y0=Y0, p=p, t_end=12.0, atol=1e-12, rtol=1e-10, limit_cycle_tol=None)
    same(ext.integrate(**kw), ref.integrate(**kw))


def _outcome(fn):
    try:
        res = fn()
    except Exception as exc:        # noqa: BLE001 -- the exception is what is compared
        return type(exc), str(exc)
    return "returned", res


BAD = {
    "rtol 0": ((Y0, 1.0, "p", 0.0, 1e-9), {}),
    "rtol nan": ((Y0, 1.0, "p", float("nan"), 1e-9), {}),
    "atol < 0": ((Y0, 1.0, "p", 1e-9, -1.0), {}),
    "t_end < t0": ((Y0, 1.0, "p", 1e-9, 1e-11), {"t0": 2.0}),
    "t_end inf": ((Y0, float("inf"), "p", 1e-9, 1e-11), {}),
    "t_end nan": ((Y0, float("nan"), "p", 1e-9, 1e-11), {}),
    "y0 shape": ((Y0[:3], 1.0, "p", 1e-9, 1e-11), {}),
    "y0 2-D": ((Y0[None, :], 1.0, "p", 1e-9, 1e-11), {}),
    "y0 list short": (([0.1, 0.2], 1.0, "p", 1e-9, 1e-11), {}),
    "y0 text": (("abcd", 1.0, "p", 1e-9, 1e-11), {}),
    "p shape": ((Y0, 1.0, "p[:-1]", 1e-9, 1e-11), {}),
    "p nan": ((Y0, 1.0, "p nan", 1e-9, 1e-11), {}),
    "y0 nan": ((np.array([np.nan, 0, 0, 0]), 1.0, "p", 1e-9, 1e-11), {}),
    "lc_tol 0": ((Y0, 1.0, "p", 1e-9, 1e-11), {"limit_cycle_tol": 0.0}),
    "lc periods None": ((Y0, 1.0, "p", 1e-9, 1e-11), {"limit_cycle_periods": None}),
    "t_eval unsorted": ((Y0, 1.0, "p", 1e-9, 1e-11, [0.5, 0.2]), {}),
    "t_eval before t0": ((Y0, 1.0, "p", 1e-9, 1e-11, np.array([-0.5, 0.2])), {}),
    "t_eval after t_end": ((Y0, 1.0, "p", 1e-9, 1e-11, [0.5, 2.0]), {}),
    "t_eval NaN": ((Y0, 1.0, "p", 1e-9, 1e-11, [0.5, float("nan")]), {}),
    "t_eval 2-D": ((Y0, 1.0, "p", 1e-9, 1e-11, np.zeros((2, 2))), {}),
    "t_eval text": ((Y0, 1.0, "p", 1e-9, 1e-11, ["a"]), {}),
    "unknown keyword": ((Y0, 1.0, "p"), {"rtoll": 1e-9}),
    "keyword twice": ((Y0, 1.0, "p", 1e-9), {"rtol": 1e-9}),
    "too many positional": ((Y0, 1.0, "p", 1e-9, 1e-11, None, 0.0), {}),
    "missing p": ((Y0, 1.0), {}),
    "step budget": ((Y0, 30.0, "p", 1e-9, 1e-11), {"max_steps": 10}),
    "step budget, no raise": ((Y0, 30.0, "p", 1e-9, 1e-11),
                              {"max_steps": 10, "raise_on_error": False}),
}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_input_like_ctypes(pair, case):
    ext, ref, p = pair
    args, kw = BAD[case]
    pn = p.copy()
    pn[0] = np.nan
    subst = {"p": p, "p[:-1]": p[:-1], "p nan": pn}
    args = tuple(subst.get(a, a) if isinstance(a, str) and a.startswith("p") else a
                 for a in args)
    a = _outcome(lambda: ext.integrate(*args, **kw))
    b = _outcome(lambda: ref.integrate(*args, **kw))
    if a[0] == "returned":
        # runs the ctypes path makes (numpy stores None as NaN in its options; its t_eval check
        # lets NaN through), made on both paths alike
        returned = {"step budget, no raise": -2, "lc periods None": 0, "t_eval NaN": 0}
        assert b[0] == "returned" and case in returned
        same(a[1], b[1])
        assert a[1].status == returned[case]
    else:
        assert a == b
        assert a[0] in (ValueError, TypeError, FloatingPointError, IntegrationError)


def test_failed_run_carries_the_same_result(pair):
    ext, ref, p = pair
    with pytest.raises(IntegrationError) as ea:
        ext.integrate(Y0, 30.0, p, 1e-9, 1e-11, max_steps=10)
    with pytest.raises(IntegrationError) as eb:
        ref.integrate(Y0, 30.0, p, 1e-9, 1e-11, max_steps=10)
    same(ea.value.result, eb.value.result)


def test_planar_kernel_same_bits():
    eq = af.equation_path()
    ext = Kernel("planar", equation=eq)
    ref = Kernel("planar", equation=eq, single_call="ctypes")
    assert ext.single_call_path == "extension" and ext.dim == 2
    p = af.params(0.1, 1.0)
    same(ext.integrate(Y0[:2], 60.0, p, 1e-10, 1e-13), ref.integrate(Y0[:2], 60.0, p, 1e-10,
                                                                     1e-13))


def test_threads_give_the_sequential_results(pair):
    ext, _, p = pair
    y0s = [Y0 * (1 + 0.1 * k) for k in range(8)]
    want = [ext.integrate(y, 30.0, p, 1e-9, 1e-11) for y in y0s]
    got = [None] * len(y0s)

    def work(k):
        for _ in range(20):
            got[k] = ext.integrate(y0s[k], 30.0, p, 1e-9, 1e-11)

    threads = [threading.Thread(target=work, args=(k,)) for k in range(len(y0s))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for a, b in zip(got, want):
        same(a, b)


def test_results_own_their_memory(pair):
    """A result is not overwritten by the next call, and y_final does not keep the record."""
    ext, _, p = pair
    a = ext.integrate(Y0, 30.0, p, 1e-9, 1e-11)
    keep = (a.t.copy(), a.y.copy(), a.y_final.copy())
    ext.integrate(Y0 * 2, 30.0, p, 1e-6, 1e-8)
    assert np.array_equal(a.t, keep[0]) and np.array_equal(a.y, keep[1])
    assert np.array_equal(a.y_final, keep[2])
    assert a.y_final.base is not a.t.base
    a.y[0, 0] = 1.0                 # writable, as numpy arrays made by the ctypes path are
    assert a.y[0, 0] == 1.0


def test_kernel_with_extension_is_collected():
    k = Kernel("full", equation=af.equation_path())
    assert k.single_call_path == "extension"
    ref = weakref.ref(k)
    del k
    gc.collect()
    assert ref() is None


def test_fallback_to_ctypes_without_headers(monkeypatch, capsys, tmp_path):
    """No Python.h: the kernel runs through ctypes, says so once on stderr, same results; asked
    for the extension explicitly it raises the one-line reason."""
    reason = f"no Python.h in {tmp_path.name} (simulated)"

    def missing():
        raise build.ExtensionUnavailable(reason)

    monkeypatch.setattr(build, "extension_includes", missing)
    eq = af.equation_path()
    k = Kernel("full", equation=eq)
    err = capsys.readouterr().err
    assert k.single_call_path == "ctypes"
    assert err.count("\n") == 1 and err.startswith("codegen: note: single-call extension "
                                                   "unavailable") and reason in err
    Kernel("full", equation=eq)
    assert capsys.readouterr().err == ""           # once per process
    with pytest.raises(build.ExtensionUnavailable, match="simulated"):
        Kernel("full", equation=eq, single_call="extension")
    monkeypatch.undo()
    ext = Kernel("full", equation=eq)
    p = af.params(0.1, 1.0)
    same(k.integrate(Y0, 30.0, p, 1e-9, 1e-11), ext.integrate(Y0, 30.0, p, 1e-9, 1e-11))


def test_bad_single_call_option():
    with pytest.raises(ValueError, match="single_call"):
        Kernel("full", equation=af.equation_path(), single_call="fast")


def test_extension_cached_by_content(tmp_path):
    """Built once into the given folder (source kept beside it), then reused."""
    a = build.build_extension(tmp_path)
    assert a.parent == tmp_path and a.with_suffix(".c").read_text() == \
        build.EXTENSION_SOURCE.read_text()
    mtime = a.stat().st_mtime_ns
    assert build.build_extension(tmp_path) == a and a.stat().st_mtime_ns == mtime


def test_repeat_runs_the_same_run(pair):
    """The benchmark's C loop (Binding.repeat) runs the single call's run: its final status, and
    it refuses what the fast path declines."""
    ext, _, p = pair
    loop = ext.integrate.__self__.repeat
    assert loop(3, Y0, 200.0, p, 1e-9, 1e-11) == ext.integrate(Y0, 200.0, p, 1e-9, 1e-11).status
    with pytest.raises(ValueError, match="declines"):
        loop(1, Y0, 1.0, p, 0.0, 1e-11)
    with pytest.raises(TypeError):
        loop(-1, Y0, 1.0, p, 1e-9, 1e-11)


def test_compiler_failure_is_unavailable(tmp_path, monkeypatch):
    """A compiler that fails makes the extension unavailable (one line), not the kernel."""
    monkeypatch.setattr(build, "EXTENSION_CFLAGS", build.EXTENSION_CFLAGS + ("-DPy_ssize_t=@",))
    with pytest.raises(build.ExtensionUnavailable, match="failed") as exc:
        build.build_extension(tmp_path)
    assert "\n" not in str(exc.value)
    assert not list(tmp_path.glob("*.so"))
