"""What the C emitter's outputs depend on, readable without SymPy.

``python -m codegen emit`` asks these questions first, so a rerun whose equation and emitter are
unchanged recomputes nothing and does not even import SymPy; and a malformed equation file is
rejected before anything is imported or written.
"""
from __future__ import annotations

import hashlib
import json
from pathlib import Path

import artifacts

SCENES = ("full", "shear_free", "planar")
#: scenes emitted from another equation file by their own module (name -> kernel_source(equation));
#: ``codegen.forced`` registers "forced" (the oscillatory-shear scenario) when imported
EXTRA_SCENES: dict = {}

#: The documented layout of generated/amplitude_equation.json (docs/ARCHITECTURE.md).
SCHEMA = 1
VARIABLES = ["A_x", "A_y"]
CONJUGATES = ["Ac_x", "Ac_y"]
PARAMETERS = ["alpha", "beta", "gamma", "xi_par", "xi_perp", "dF", "G"]
COMPLEX_PARAMETERS = ["alpha", "beta", "gamma", "xi_par", "xi_perp"]


class EquationFormatError(ValueError):
    """The amplitude-equation JSON does not follow the documented format."""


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


def cache_dir() -> Path:
    """generated/cache/codegen: C emitted for a Kernel when generated/ is stale (git-ignored).

    Resolved when asked, like :func:`default_equation`, so a relocated generated/ counts."""
    return artifacts.GENERATED / "cache" / "codegen"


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


def read_equation_document(path) -> dict:
    """The JSON document of an amplitude equation, its layout checked (no SymPy needed).

    Raises FileNotFoundError if there is no such file and EquationFormatError (one-line message
    naming the file) if it is not a regular file, not JSON or not in the documented layout. The
    srepr strings themselves are parsed, and their symbols checked, by :mod:`codegen.emit`.
    """
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(
            f"{path}: no amplitude equation; run `make derive` (python -m derivation derive) first")
    if not path.is_file():
        raise EquationFormatError(f"{path}: not a file")
    try:
        doc = json.loads(path.read_bytes())
    except (OSError, UnicodeDecodeError) as exc:
        raise EquationFormatError(f"{path}: cannot be read: {exc}") from None
    except json.JSONDecodeError as exc:
        raise EquationFormatError(f"{path}: not JSON: {exc}") from None
    if not isinstance(doc, dict):
        raise EquationFormatError(f"{path}: expected a JSON object, got {type(doc).__name__}")
    if "schema" in doc and doc["schema"] != SCHEMA:
        raise EquationFormatError(f"{path}: schema {doc['schema']!r} (this codegen reads {SCHEMA})")
    for key in ("variables", "conjugates", "parameters", "rhs"):
        if key not in doc:
            raise EquationFormatError(f"{path}: missing key {key!r}")
    for key in ("variables", "conjugates", "parameters", "complex_parameters", "rhs"):
        value = doc.get(key, [])
        if not (isinstance(value, list) and all(isinstance(v, str) for v in value)):
            raise EquationFormatError(f"{path}: {key!r} must be a list of strings")
    if doc["variables"] != VARIABLES or doc["conjugates"] != CONJUGATES:
        raise EquationFormatError(f"{path}: expected variables A_x, A_y and conjugates Ac_x, Ac_y")
    if sorted(doc["parameters"]) != sorted(PARAMETERS):
        raise EquationFormatError(f"{path}: parameters {doc['parameters']} != {PARAMETERS}")
    if sorted(doc.get("complex_parameters", COMPLEX_PARAMETERS)) != sorted(COMPLEX_PARAMETERS):
        raise EquationFormatError(
            f"{path}: complex_parameters {doc['complex_parameters']} do not match the layout")
    if len(doc["rhs"]) != 2:
        raise EquationFormatError(f"{path}: rhs must hold two srepr strings (dA_x/dt, dA_y/dt)")
    return doc


def document_expression_sha256(doc: dict) -> str:
    """sha256 of the two srepr strings of an (already read) amplitude-equation document."""
    return hashlib.sha256("\n".join(doc.get("rhs", [])).encode()).hexdigest()


def expression_sha256(path) -> str:
    """sha256 of the two srepr strings of an amplitude-equation JSON (what the C depends on; the
    file's provenance fields may change on every derivation run without changing the equation)."""
    doc = json.loads(Path(path).read_bytes())
    return document_expression_sha256(doc)


def c_is_from(c_text: str, expression: str) -> bool:
    """True if ``c_text`` was emitted from the expression with this sha256 by this emitter."""
    h = header_hashes(c_text)
    return h.get("expression") == expression and h.get("emitter") == emitter_sha256()


def is_current(scene: str, equation=None, out_dir=None) -> bool:
    """True if kernel_<scene>.c exists and was emitted from this equation by this emitter."""
    path = kernel_path(scene, out_dir)
    eq = Path(equation) if equation is not None else default_equation()
    if not path.is_file() or not eq.is_file():
        return False
    try:
        return c_is_from(path.read_text(), expression_sha256(eq))
    except (OSError, UnicodeDecodeError, ValueError):
        return False        # unreadable or not ours: to be emitted again
