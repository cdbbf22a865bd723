"""Compile a kernel with the integrator template, and the single-call extension, cached by hash.

The translation unit is codegen/dop853.c with the generated kernel spliced in at its KERNEL
marker. The library lives at generated/lib/<sha256>.so, the hash taken over the full C text, the
exact compiler command line used (compiler path and every flag), the compiler's identity (its
resolved path and the first line of ``--version``) and the CPU model (the flags include
-march=native), so a library is rebuilt exactly when any of these changes and never otherwise.

The single-call extension (codegen/single_call.c, :func:`build_extension`) is a thin CPython
wrapper that calls a kernel library's sf_integrate directly; it lives beside the libraries at
generated/lib/<sha256>-single_call.so, keyed the same way plus the Python and numpy it is
built for. It does no arithmetic of its own, so the contract below is the library's alone.

The arithmetic contract (docs/ARCHITECTURE.md, "Kernel API"): both flag sets below, CFLAGS (the
default) and PORTABLE_CFLAGS, compile every floating-point operation as the C source writes it,
rounded once in IEEE binary64: no fused multiply-add contraction (-ffp-contract=off), no
reassociation or other value-changing optimisation (no -ffast-math), no vectorisation
(-fno-tree-vectorize; see CFLAGS for why). What a kernel function returns is then a function of
its C text and its inputs alone. Consequences, each checked by the tests:

* within one library the single-trajectory path (``Kernel.integrate``) and the batch path
  (``Kernel.integrate_batch``), two inlined copies of the same C function, give bit-identical
  results, on any IEEE machine (x86-64 with or without FMA, aarch64) and with gcc or clang;
* ``sf_rhs``, ``sf_jacobian``, ... equal, bit for bit, their C expressions evaluated one rounded
  operation at a time (tests/codegen/test_kernel_arithmetic.py);
* two libraries built with different flags (CFLAGS and PORTABLE_CFLAGS) or by different
  compilers are not promised to agree bitwise (libm's pow, a compiler's evaluation of the
  source's constants): they agree to the integrator's error control, and that is what the
  tests compare across builds.
"""
from __future__ import annotations

import os
import platform
import re
import shlex
import shutil
import signal
import subprocess
import tempfile
from pathlib import Path

import artifacts

TEMPLATE = Path(__file__).resolve().parent / "dop853.c"
MARKER = "/* @@KERNEL@@ -- the generated kernel is inserted here by codegen/build.py */"
LIB_DIR = artifacts.GENERATED / "lib"

#: -O3 with the host's instruction set, and the arithmetic contract of the module docstring:
#: IEEE semantics (no -ffast-math: the step-size control and the exact invariances A_y = 0 and
#: A_y -> -A_y rely on it) and every operation rounded as written. Fused multiply-add
#: contraction is off, said explicitly (GCC's GNU C default contracts, and so does clang's
#: "on"): where a contraction is placed depends on the CPU (FMA or not) and on how the compiler
#: inlines and schedules each copy of the integrator, and with it the single and batch paths
#: differed in the last bits on an FMA machine (GCC 12, x86-64). Vectorisation is off
#: (-fno-tree-vectorize: loop and SLP): GCC 12's SLP pattern for lanes that alternate add and
#: subtract (complex arithmetic, as in sf_rhs) forms vfmaddsub, a fused multiply-add, even under
#: -ffp-contract=off (later GCC releases test the contraction mode there). bench/kernel.py
#: measures what the contract costs against the earlier contracting flags. The instruction set is
#: the host's but the scheduling GCC's generic one (-mtune=generic, which only orders and picks
#: instructions, never changes a result): on an AMD EPYC (Zen 2) the host tuning that
#: -march=native implies made the right-hand side 1.5x slower without contraction (22 against
#: 14 ns per dependent call) and the integrator 7% slower; bench/kernel.py times both.
#: A call of an undeclared function is an error: a shared library may be linked with undefined
#: symbols, so a misnamed kernel function would otherwise surface only when it is loaded.
CFLAGS = ("-O3", "-march=native", "-mtune=generic", "-std=c11", "-fPIC", "-shared", "-pthread",
          "-fno-fast-math", "-ffp-contract=off", "-fno-tree-vectorize", "-Wall",
          "-Wno-unused-function", "-Wno-unused-variable", "-Wno-unused-const-variable",
          "-Werror=implicit-function-declaration")

#: The same contract at -O2 for the compiler's default instruction set (no -march: for a stock
#: x86-64 compiler SSE2, without FMA instructions; for aarch64 armv8-a): a second build with
#: another instruction selection than the host's, which the tests run on every run and the
#: benchmark times (``Kernel(..., cflags=PORTABLE_CFLAGS)``, cached apart: the key covers the
#: flags).
PORTABLE_CFLAGS = ("-O2", "-std=c11", "-fPIC", "-shared", "-pthread",
                   "-fno-fast-math", "-ffp-contract=off", "-fno-tree-vectorize", "-Wall",
                   "-Wno-unused-function", "-Wno-unused-variable", "-Wno-unused-const-variable",
                   "-Werror=implicit-function-declaration")
LDLIBS = ("-lm",)

#: Seconds a compilation may take (it takes about a second; a hung compiler or a full disk should
#: not hang the caller) and seconds ``--version`` may take.
COMPILE_TIMEOUT = 120.0
VERSION_TIMEOUT = 10.0

# where the source and the library go in the command line; the key is taken over the command line
# with these placeholders, since the real paths are temporary
_SRC, _OUT = "<source>", "<library>"


class CompilerNotFoundError(RuntimeError):
    """No C compiler on PATH (the kernel needs one: install gcc or clang, or set $CC)."""


class BuildError(RuntimeError):
    """The C compiler failed, timed out or could not be run. The message is one line (with the
    compiler's first error line); ``.stderr`` holds the compiler's whole diagnostic output."""

    def __init__(self, message, stderr=""):
        super().__init__(message)
        self.stderr = stderr


def compiler() -> list:
    """The compiler command: $CC if set, else ``cc``, its program resolved to the path that runs
    (so the command hashed is the command executed); raises CompilerNotFoundError if absent."""
    return _resolved(shlex.split(os.environ.get("CC", "cc")) or ["cc"])


def _resolved(cmd) -> list:
    path = shutil.which(cmd[0])
    if path is None:
        raise CompilerNotFoundError(
            f"no C compiler found (looked for {cmd[0]!r} on PATH): the amplitude-equation kernel "
            "is compiled C. Install gcc or clang, or point $CC at a compiler.")
    return [os.path.abspath(path)] + list(cmd[1:])


def translation_unit(kernel_c: str) -> str:
    """The full C source: the template with the generated kernel at its marker."""
    template = TEMPLATE.read_text()
    if MARKER not in template:
        raise BuildError(f"{TEMPLATE}: kernel marker missing")
    return template.replace(MARKER, "/* ---- generated kernel begins ---- */\n" + kernel_c
                            + "\n/* ---- generated kernel ends ---- */")


_CPU = []


def cpu_model() -> str:
    """The CPU model (/proc/cpuinfo's "model name", else the platform's name): part of the build
    key, since CFLAGS select the host's instruction set."""
    if not _CPU:
        model = platform.processor() or platform.machine()
        try:
            for line in Path("/proc/cpuinfo").read_text().splitlines():
                if line.startswith(("model name", "Hardware", "cpu model")):
                    model = line.split(":", 1)[1].strip()
                    break
        except OSError:
            pass
        _CPU.append(model)
    return _CPU[0]


_IDENTITY: dict = {}


def compiler_identity(cmd) -> tuple:
    """(path, resolved path, first line of ``--version``) of the compiler ``cmd``.

    Asked once per process and compiler binary (keyed by the binary's mtime and size, so an
    upgraded compiler is asked again). Raises BuildError if ``--version`` hangs."""
    real = os.path.realpath(cmd[0])
    try:
        st = os.stat(real)
        stamp = (st.st_mtime_ns, st.st_size)
    except OSError:
        stamp = None
    memo = (tuple(cmd), real, stamp)
    if memo not in _IDENTITY:
        try:
            proc = subprocess.run(list(cmd) + ["--version"], capture_output=True, text=True,
                                  timeout=VERSION_TIMEOUT, stdin=subprocess.DEVNULL)
            lines = (proc.stdout or proc.stderr).strip().splitlines()
            banner = lines[0].strip() if lines else f"(no --version output, exit {proc.returncode})"
        except subprocess.TimeoutExpired:
            raise BuildError(f"the C compiler {cmd[0]} did not answer `--version` within "
                             f"{VERSION_TIMEOUT:g} s") from None
        except OSError as exc:
            raise BuildError(f"cannot run the C compiler {cmd[0]}: {exc.strerror or exc}") from None
        _IDENTITY[memo] = (cmd[0], real, banner)
    return _IDENTITY[memo]


def compile_command(cmd, cflags=CFLAGS, src=_SRC, out=_OUT) -> list:
    """The compiler's argument vector (with placeholders for the paths unless given)."""
    return list(cmd) + list(cflags) + [str(src), "-o", str(out)] + list(LDLIBS)


def build_key(source: str, cmd=None, cflags=None) -> str:
    """Cache key of a library: sha256 over the source, the compiler command line actually used
    (compiler path and every flag, paths as placeholders), the compiler's identity (resolved path,
    ``--version`` banner) and the CPU model."""
    cmd = _resolved(cmd) if cmd else compiler()
    cflags = CFLAGS if cflags is None else tuple(cflags)
    _, real, banner = compiler_identity(cmd)
    parts = [source, "\x1f".join(compile_command(cmd, cflags)), real, banner, cpu_model(),
             platform.machine()]
    return artifacts.sha256_bytes("\0".join(parts).encode())


def _first_error_line(stderr: str, tmp: str) -> str:
    """The compiler's first error line (else its first line), without the temporary folder."""
    lines = [ln.replace(tmp + os.sep, "").strip() for ln in stderr.splitlines() if ln.strip()]
    for ln in lines:
        if re.search(r"\b(error|fatal)\b", ln, re.IGNORECASE):
            return ln
    return lines[0] if lines else "(no message)"


def _kill_group(proc):
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass
    proc.communicate()


def _run_compiler(argv, timeout, tmp):
    """Run the compiler in its own process group, so that a timeout or Ctrl-C stops the driver's
    children (cc1, as, ld) as well, not only the driver."""
    try:
        proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                stdin=subprocess.DEVNULL, start_new_session=True)
    except OSError as exc:
        raise BuildError(f"cannot run the C compiler {argv[0]}: {exc.strerror or exc}") from None
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        _kill_group(proc)
        raise BuildError(f"compiling the kernel timed out after {timeout:g} s ({argv[0]}); "
                         "nothing was cached") from None
    except BaseException:
        _kill_group(proc)
        raise
    if proc.returncode != 0:
        raise BuildError(f"compiling the kernel failed ({argv[0]} exit {proc.returncode}): "
                         f"{_first_error_line(err, tmp)}", stderr=err)
    return out, err


def build(kernel_c: str, lib_dir=None, cflags=None, timeout=None) -> Path:
    """Path of the compiled library for ``kernel_c``; compiles only if it is not cached yet.

    ``cflags``: the compiler flags (default CFLAGS); ``timeout``: seconds the compiler may take
    (default COMPILE_TIMEOUT). Raises CompilerNotFoundError or BuildError (one-line message)."""
    cmd = compiler()
    cflags = CFLAGS if cflags is None else tuple(cflags)
    timeout = COMPILE_TIMEOUT if timeout is None else float(timeout)
    source = translation_unit(kernel_c)
    key = build_key(source, cmd, cflags)
    lib_dir = Path(lib_dir) if lib_dir is not None else LIB_DIR
    target = lib_dir / f"{key}.so"
    if target.exists():
        return target
    lib_dir.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=lib_dir, prefix=".build-") as tmp:
        # plain names inside the private folder: a compiler message then reads
        # "translation_unit.c:LINE: error: ...", not a temporary path
        src = Path(tmp) / "translation_unit.c"
        src.write_text(source)
        out = Path(tmp) / "kernel.so"
        _run_compiler(compile_command(cmd, cflags, src, out), timeout, tmp)
        if not out.exists():
            raise BuildError(f"compiling the kernel failed: {cmd[0]} exited 0 but wrote no library")
        # keep the exact source next to the library: what was compiled is inspectable
        os.replace(src, target.with_suffix(".c"))
        os.replace(out, target)  # atomic: concurrent builders race harmlessly
    return target


# -- the single-call extension ----------------------------------------------------------------

EXTENSION_SOURCE = Path(__file__).resolve().parent / "single_call.c"
#: module name of the extension (its init function is PyInit__sf_single_call)
EXTENSION_MODULE = "_sf_single_call"
#: the extension does no floating-point arithmetic of its own (it converts and copies): plain
#: -O2 with the compiler's default instruction set
EXTENSION_CFLAGS = ("-O2", "-std=c11", "-fPIC", "-shared", "-Wall",
                    "-Werror=implicit-function-declaration")


class ExtensionUnavailable(RuntimeError):
    """The single-call extension cannot be built here (no Python.h or numpy headers, no compiler,
    or the compiler failed); the one-line message says which."""


def extension_includes() -> list:
    """Include folders of the extension: this Python's headers and numpy's (raises
    ExtensionUnavailable if Python.h or numpy/arrayobject.h is missing)."""
    import sysconfig
    import numpy
    dirs = []
    for key in ("include", "platinclude"):
        d = sysconfig.get_paths().get(key)
        if d and d not in dirs:
            dirs.append(d)
    if not any((Path(d) / "Python.h").is_file() for d in dirs):
        raise ExtensionUnavailable(f"no Python.h in {', '.join(dirs) or '(no include folder)'} "
                                   "(install this Python's development headers)")
    npdir = numpy.get_include()
    if not (Path(npdir) / "numpy" / "arrayobject.h").is_file():
        raise ExtensionUnavailable(f"no numpy/arrayobject.h in {npdir}")
    return dirs + [npdir]


def extension_key(source: str, argv) -> str:
    """Cache key of the extension: sha256 over its C text, the compiler command line (include
    folders and flags), the compiler's identity, and the Python and numpy it is built for (their
    headers and ABI)."""
    import sys
    import sysconfig
    import numpy
    _, real, banner = compiler_identity(argv[:1])
    parts = [source, "\x1f".join(argv), real, banner, platform.machine(), sys.version,
             str(sysconfig.get_config_var("SOABI")), numpy.__version__]
    return artifacts.sha256_bytes("\0".join(parts).encode())


def build_extension(lib_dir=None, timeout=None) -> Path:
    """Path of the compiled single-call extension (codegen/single_call.c), cached by
    :func:`extension_key` in ``lib_dir`` (default generated/lib) beside the kernel libraries; one
    extension serves every kernel. Raises ExtensionUnavailable (one-line message) if it cannot be
    built."""
    try:
        cmd = compiler()
        flags = [f"-I{d}" for d in extension_includes()] + list(EXTENSION_CFLAGS)
        source = EXTENSION_SOURCE.read_text()
        key = extension_key(source, compile_command(cmd, flags))
    except (CompilerNotFoundError, BuildError, OSError) as exc:
        raise ExtensionUnavailable(str(exc).splitlines()[0]) from None
    lib_dir = Path(lib_dir) if lib_dir is not None else LIB_DIR
    target = lib_dir / f"{key}-single_call.so"
    if target.exists():
        return target
    try:
        lib_dir.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=lib_dir, prefix=".build-") as tmp:
            src = Path(tmp) / "single_call.c"
            src.write_text(source)
            out = Path(tmp) / "single_call.so"
            _run_compiler(compile_command(cmd, flags, src, out),
                          COMPILE_TIMEOUT if timeout is None else float(timeout), tmp)
            if not out.exists():
                raise ExtensionUnavailable(f"{cmd[0]} exited 0 but wrote no extension")
            os.replace(src, target.with_suffix(".c"))
            os.replace(out, target)
    except BuildError as exc:
        raise ExtensionUnavailable(str(exc)) from None
    except OSError as exc:     # e.g. a read-only cache folder: ctypes still works
        raise ExtensionUnavailable(f"cannot write {lib_dir}: {exc.strerror or exc}") from None
    return target
