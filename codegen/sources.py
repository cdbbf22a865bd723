"""What the C emitter's outputs depend on, readable without SymPy.

Every kernel belongs to a registered problem (:mod:`problem.problems`: ``Problem.kernels``, name
-> restriction) and is emitted from that problem's amplitude equation,
``generated/`` + ``problem.file_name("amplitude_equation", "json")``. ``python -m codegen emit``
asks these questions first, so a rerun whose equations and emitter are unchanged recomputes
nothing and does not even import SymPy; and a malformed equation file is rejected before anything
is imported or written.
"""
from __future__ import annotations

import hashlib
import json
from pathlib import Path

import artifacts
from problem import problems as _problems

#: The documented layout of generated/amplitude_equation*.json (docs/ARCHITECTURE.md).
SCHEMA = 1
VARIABLES = ["A_x", "A_y"]
CONJUGATES = ["Ac_x", "Ac_y"]
#: the restrictions a kernel may carry (``Problem.kernels`` values): the whole system, or the
#: invariant plane A_y = 0 of section 4.2 ("Invariance")
RESTRICTIONS = ("", "A_y = 0")


class UnknownKernel(ValueError):
    """No registered problem has a kernel of that name (the message lists the known ones)."""


#: the registered problems expanded past the paper's order, and to which orders: each such
#: order's problem (``Problem.with_order``) owns kernels of its own (``full_order2``, ...),
#: emitted from its own equation file (generated/amplitude_equation_order2.json)
HIGHER_ORDERS = {"steady-shear": (2,)}


def problems() -> tuple:
    """Every problem that owns kernels: each registered problem, then its higher orders
    (:data:`HIGHER_ORDERS`), in registration order.

    >>> [(p.name, p.order) for p in problems()][:2]
    [('steady-shear', 1), ('steady-shear', 2)]
    """
    out = []
    for name in _problems.names():
        problem = _problems.get(name)
        out.append(problem)
        out += [problem.with_order(n) for n in HIGHER_ORDERS.get(name, ())]
    return tuple(out)


def kernels() -> dict:
    """{kernel name: (problem, restriction)} over every problem of :func:`problems`, in
    registration order.

    >>> {k: (p.name, r) for k, (p, r) in kernels().items()}["planar"]
    ('steady-shear', 'A_y = 0')
    >>> kernels()["planar_order2"][0].order
    2
    """
    out = {}
    for problem in problems():
        for kernel, restriction in problem.kernels.items():
            if kernel in out:
                raise ValueError(f"kernel {kernel!r} is declared by {out[kernel][0].name!r} "
                                 f"and {problem.name!r}")
            if restriction not in RESTRICTIONS:
                raise ValueError(f"problem {problem.name!r}, kernel {kernel!r}: unknown "
                                 f"restriction {restriction!r} (known: {RESTRICTIONS})")
            out[kernel] = (problem, restriction)
    return out


def kernel_names() -> tuple:
    """Every registered kernel's name (``--kernel`` choices).

    >>> kernel_names()
    ('full', 'planar', 'full_order2', 'planar_order2', 'shear_free', 'forced', 'distributed_load', 'distributed_load_planar')
    """
    return tuple(kernels())


def owner(kernel: str):
    """(problem, restriction) of the kernel called ``kernel``."""
    try:
        return kernels()[kernel]
    except KeyError:
        raise UnknownKernel(f"unknown kernel {kernel!r} (known: {', '.join(kernels())})") from None


def kernel_of(problem, restriction: str = "") -> str:
    """The name of ``problem``'s kernel with that restriction.

    >>> kernel_of("steady-shear", "A_y = 0"), kernel_of("oscillatory-shear")
    ('planar', 'forced')
    """
    problem = _problems.get(problem)
    found = [k for k, r in problem.kernels.items() if r == restriction]
    if not found:
        have = ", ".join(f"{k} ({r or 'whole system'})" for k, r in problem.kernels.items())
        raise UnknownKernel(f"problem {problem.name!r} has no kernel with restriction "
                            f"{restriction!r} (it has: {have or 'none'})")
    return found[0]


def parameter_names(problem) -> tuple:
    """The kernels' real parameter vector p of ``problem``: complex parameters as (re, im) pairs,
    then the real ones (the layout of ``Problem.complex_parameters``/``real_parameters``).

    >>> parameter_names("oscillatory-shear")
    ('alpha_r', 'alpha_i', 'beta_r', 'beta_i', 'gamma_r', 'gamma_i', 'kappa_r', 'kappa_i', 'dF', 'Go', 'detuning')
    """
    problem = _problems.get(problem)
    return tuple(n + sfx for n in problem.complex_parameters for sfx in ("_r", "_i")) \
        + tuple(problem.real_parameters)


class EquationFormatError(ValueError):
    """The amplitude-equation JSON does not follow the documented format."""


def default_equation(problem=_problems.DEFAULT) -> Path:
    """generated/ + the problem's amplitude-equation file (generated/amplitude_equation.json for
    the paper's problem), resolved when asked (so a relocated generated/ counts)."""
    return artifacts.GENERATED / _problems.get(problem).file_name("amplitude_equation", "json")

EMITTER = Path(__file__).with_name("emit.py")


def emitter_sha256() -> str:
    """sha256 of this module's source: a C file from a different emitter is stale."""
    return artifacts.source_hash(EMITTER)


def kernel_path(kernel: str, out_dir=None) -> Path:
    """Where the C of ``kernel`` lives: <out_dir or generated/>/kernel_<kernel>.c."""
    return Path(out_dir or artifacts.GENERATED) / f"kernel_{kernel}.c"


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


def phase_factor(problem) -> str:
    """How the amplitude equation of a problem integrated in the frame of the forcing writes the
    drive's phase: ``Ef`` = e^(i D t), D the harmonic flow's detuning Omega - omega (its
    equation file declares it under ``phase_factors``)."""
    flow = next(f for f in _problems.get(problem).flows if f.time == "harmonic")
    return f"exp(I*{flow.detuning}*t)"


def read_equation_document(path, problem=_problems.DEFAULT) -> dict:
    """The JSON document of ``problem``'s amplitude equation, its layout checked (no SymPy needed).

    The parameters must be the problem's layout (``complex_parameters`` + ``real_parameters``);
    in the frame of the forcing the phase factor Ef must be declared (:func:`phase_factor`).
    Raises FileNotFoundError if there is no such file and EquationFormatError (one-line message
    naming the file) if it is not a regular file, not JSON or not in the documented layout. The
    srepr strings themselves are parsed, and their symbols checked, by :mod:`codegen.emit`.
    """
    path = Path(path)
    problem = _problems.get(problem)
    if not path.exists():
        raise FileNotFoundError(
            f"{path}: no amplitude equation of problem {problem.name!r}; run `make derive` "
            f"(python -m derivation derive --scenario {problem.name}) first")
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
    complex_parameters = list(problem.complex_parameters)
    parameters = complex_parameters + list(problem.real_parameters)
    if sorted(doc["parameters"]) != sorted(parameters):
        raise EquationFormatError(f"{path}: parameters {doc['parameters']} != {parameters} "
                                  f"(the layout of problem {problem.name!r})")
    if sorted(doc.get("complex_parameters", complex_parameters)) != sorted(complex_parameters):
        raise EquationFormatError(
            f"{path}: complex_parameters {doc['complex_parameters']} do not match the layout")
    if len(doc["rhs"]) != 2:
        raise EquationFormatError(f"{path}: rhs must hold two srepr strings (dA_x/dt, dA_y/dt)")
    # the derivation records whose equation it is: another problem's file of the same layout
    # (the shear-free and the paper's problem share theirs) is refused, not emitted
    if doc.get("scenario", problem.name) != problem.name or \
            doc.get("shear", problem.steady_shear) != problem.steady_shear:
        whose = doc.get("scenario") or ("steady-shear" if doc.get("shear") else "shear-free")
        raise EquationFormatError(f"{path}: the amplitude equation of problem {whose!r}, not of "
                                  f"{problem.name!r}")
    if problem.frame == "forcing":
        factors = doc.get("phase_factors")
        ef = factors.get("Ef") if isinstance(factors, dict) else None
        if not (isinstance(ef, dict) and ef.get("is") == phase_factor(problem)):
            raise EquationFormatError(
                f"{path}: phase factor Ef must be declared as {phase_factor(problem)}")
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


def is_current(kernel: str, equation=None, out_dir=None) -> bool:
    """True if kernel_<kernel>.c exists and was emitted from this equation (default: its
    problem's) by this emitter."""
    path = kernel_path(kernel, out_dir)
    eq = Path(equation) if equation is not None else default_equation(owner(kernel)[0])
    if not path.is_file() or not eq.is_file():
        return False
    try:
        return c_is_from(path.read_text(), expression_sha256(eq))
    except (OSError, UnicodeDecodeError, ValueError):
        return False        # unreadable or not ours: to be emitted again
