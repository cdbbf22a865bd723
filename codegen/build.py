"""Compile a generated kernel with the integrator template into a shared library, cached by hash.

The translation unit is codegen/dop853.c with the generated kernel spliced in at its KERNEL
marker. The library lives at generated/lib/<sha256>.so, the hash taken over the full C text, the
compiler command and flags, the compiler's version banner and the CPU model (the flags include
-march=native), so a library is rebuilt exactly when any of these changes and never otherwise.
"""
from __future__ import annotations

import os
import platform
import shlex
import shutil
import subprocess
import tempfile
from pathlib import Path

from derivation import artifacts

TEMPLATE = Path(__file__).resolve().parent / "dop853.c"
MARKER = "/* @@KERNEL@@ -- the generated kernel is inserted here by codegen/build.py */"
LIB_DIR = artifacts.GENERATED / "lib"

#: -O3 with the host's instruction set; IEEE semantics kept (no -ffast-math: the step-size control
#: and the exact invariances A_y = 0 and A_y -> -A_y rely on it). Fused multiply-add contraction
#: is allowed (-ffp-contract=fast; -std=c11 alone would switch it off): it only removes roundings,
#: keeps sign symmetry (so the reflection stays exact) and cuts the latency of the stage sums,
#: -15% CPU time per right-hand-side evaluation in the integrator. SLP vectorisation is off because GCC 12 vectorised the integrator differently
#: in its two inlined copies (single trajectory, batch worker), which made them differ in the last
#: bit; without it a batch row equals the single run bitwise, at no measured cost in speed.
CFLAGS = ("-O3", "-march=native", "-std=c11", "-fPIC", "-shared", "-pthread",
          "-fno-fast-math", "-ffp-contract=fast", "-fno-tree-slp-vectorize", "-Wall",
          "-Wno-unused-function", "-Wno-unused-variable", "-Wno-unused-const-variable")


class CompilerNotFoundError(RuntimeError):
    """No C compiler on PATH (the kernel needs one: install gcc or clang, or set $CC)."""


class BuildError(RuntimeError):
    """The C compiler rejected the kernel; the message carries its stderr."""


def compiler() -> list:
    """The compiler command: $CC if set, else ``cc``; raises CompilerNotFoundError if absent."""
    cmd = shlex.split(os.environ.get("CC", "cc")) or ["cc"]
    if shutil.which(cmd[0]) is None:
        raise CompilerNotFoundError(
            f"no C compiler found (looked for {cmd[0]!r} on PATH): the amplitude-equation kernel is "
            "compiled C. Install gcc or clang, or point $CC at a compiler.")
    return cmd


def translation_unit(kernel_c: str) -> str:
    """The full C source: the template with the generated kernel at its marker."""
    template = TEMPLATE.read_text()
    if MARKER not in template:
        raise BuildError(f"{TEMPLATE}: kernel marker missing")
    return template.replace(MARKER, "/* ---- generated kernel begins ---- */\n" + kernel_c
                            + "\n/* ---- generated kernel ends ---- */")


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith(("model name", "Hardware", "cpu model")):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _compiler_banner(cmd) -> str:
    try:
        return subprocess.run(cmd + ["--version"], capture_output=True, text=True,
                              timeout=30).stdout.splitlines()[0]
    except (OSError, subprocess.SubprocessError, IndexError):
        return "?"


def build_key(source: str, cmd=None) -> str:
    """Cache key of a library: sha256 over source, command, flags, compiler banner, CPU model."""
    cmd = cmd or compiler()
    parts = [source, " ".join(cmd), " ".join(CFLAGS), _compiler_banner(cmd), _cpu_model(),
             platform.machine()]
    return artifacts.sha256_bytes("\0".join(parts).encode())


def build(kernel_c: str, lib_dir=None) -> Path:
    """Path of the compiled library for ``kernel_c``; compiles only if it is not cached yet."""
    cmd = compiler()
    source = translation_unit(kernel_c)
    key = build_key(source, cmd)
    lib_dir = Path(lib_dir) if lib_dir is not None else LIB_DIR
    target = lib_dir / f"{key}.so"
    if target.exists():
        return target
    lib_dir.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=lib_dir, prefix=".build-") as tmp:
        src = Path(tmp) / f"{key}.c"
        src.write_text(source)
        out = Path(tmp) / f"{key}.so"
        proc = subprocess.run(cmd + list(CFLAGS) + [str(src), "-o", str(out), "-lm"],
                              capture_output=True, text=True)
        if proc.returncode != 0 or not out.exists():
            raise BuildError(f"compiling the kernel failed ({' '.join(cmd)} exit "
                             f"{proc.returncode}):\n{proc.stderr.strip()}")
        # keep the exact source next to the library: what was compiled is inspectable
        os.replace(src, target.with_suffix(".c"))
        os.replace(out, target)  # atomic: concurrent builders race harmlessly
    return target
