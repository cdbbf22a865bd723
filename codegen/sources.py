"""What the C emitter's outputs depend on, readable without SymPy.

``python -m codegen emit`` asks these questions first, so a rerun whose equation and emitter are
unchanged recomputes nothing and does not even import SymPy.
"""
from __future__ import annotations

import hashlib
import json
from pathlib import Path

from derivation import artifacts

SCENES = ("full", "shear_free", "planar")


def default_equation() -> Path:
    """generated/amplitude_equation.json, resolved when asked (so a relocated generated/ counts)."""
    return artifacts.GENERATED / "amplitude_equation.json"

EMITTER = Path(__file__).with_name("emit.py")


def emitter_sha256() -> str:
    """sha256 of this module's source: a C file from a different emitter is stale."""
    return artifacts.source_hash(EMITTER)


def kernel_path(scene: str, out_dir=None) -> Path:
    """Where the C of ``scene`` lives: <out_dir or generated/>/kernel_<scene>.c."""
    return Path(out_dir or artifacts.GENERATED) / f"kernel_{scene}.c"


def header_hashes(c_text: str) -> dict:
    """The provenance hashes recorded in a generated file's header (empty if absent).

    Only content hashes are recorded (of the expression and of the emitter): the JSON file's own
    bytes change with its provenance block on every derivation run, the equation does not.

    >>> header_hashes(' *   expression sha256: ab12  (of)\\n * Emitter sha256:      cd34\\n')
    {'expression': 'ab12', 'emitter': 'cd34'}
    """
    out = {}
    for line in c_text.splitlines()[:20]:
        s = line.strip(" *")
        if s.startswith("expression sha256:"):
            out["expression"] = s.split(":", 1)[1].split()[0]
        elif s.startswith("Emitter sha256:"):
            out["emitter"] = s.split(":", 1)[1].strip()
    return out


def expression_sha256(path) -> str:
    """sha256 of the two srepr strings of an amplitude-equation JSON (what the C depends on; the
    file's provenance fields may change on every derivation run without changing the equation)."""
    doc = json.loads(Path(path).read_bytes())
    return hashlib.sha256("\n".join(doc.get("rhs", [])).encode()).hexdigest()



def is_current(scene: str, equation=None, out_dir=None) -> bool:
    """True if kernel_<scene>.c exists and was emitted from this equation by this emitter."""
    path = kernel_path(scene, out_dir)
    eq = Path(equation) if equation is not None else default_equation()
    if not path.exists() or not eq.exists():
        return False
    h = header_hashes(path.read_text())
    return h.get("expression") == expression_sha256(eq) and h.get("emitter") == emitter_sha256()
