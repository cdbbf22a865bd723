"""A problem's amplitude equation as the dynamics evaluates it: coefficients, parameters, kernel, symmetry.

Every stage after the derivation takes a :class:`problem.Problem`; here that object becomes what
the generic dynamics needs (one path for every problem):

* its **coefficients** (:func:`load`): the complex coefficients its layout names
  (``problem.complex_parameters``), read from the problem's coefficients file
  (``problem.file_name("coefficients", "json")``) with every digit claim by kind of evidence;
* its **parameter vector** (:func:`params`): the complex coefficients as (re, im) pairs, then the
  real parameters (``problem.real_parameters``), in the order the compiled kernel takes them;
* its **kernel** (:func:`kernel`), compiled on first use and shared;
* its **symmetry** (:func:`equivariant`): in the lab frame the equation is equivariant under the
  phase A -> e^(i theta) A, so its states of interest are relative equilibria A = e^(i nu t) Abar
  (nu unknown, one phase pinned, a Goldstone mode sigma = 0); in the forcing frame a harmonic
  flow breaks that symmetry and they are plain equilibria (nu = 0, no pin, no Goldstone mode).

>>> from problem import problems as problem
>>> equivariant(problem.get("steady-shear")), equivariant(problem.get("oscillatory-shear"))
(True, False)
>>> c = LayoutCoefficients({"alpha": -1, "beta": 0, "gamma": 1, "kappa": 1 + 2j})
>>> params(problem.get("oscillatory-shear"), c, dF=0.5, Go=1, detuning=0).tolist()
[-1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 2.0, 0.5, 1.0, 0.0]
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from problem import problems as _problem

__all__ = ["LayoutCoefficients", "load", "params", "kernel", "equivariant", "coefficient_eps",
           "coefficients_path", "PHYSICS", "physics", "FIGURES", "figure_writer"]

#: problem name -> the module of its closed forms (problem-specific physics: the paper's section 4
#: for the lab-frame problems, the response cubic and the tongue width for the oscillatory shear)
PHYSICS = {"steady-shear": "dynamics.closed_forms", "shear-free": "dynamics.closed_forms",
           "oscillatory-shear": "dynamics.resonance", "distributed-load": "dynamics.closed_forms"}
#: problem name -> "module:function" writing its figures, ``function(c, out_dir)`` with ``c`` the
#: problem's coefficients (:func:`load`; dynamics.coefficients.load for steady shear), returning
#: the paths or (path, "wrote" | "unchanged") pairs; ``figures`` draws them in this order
FIGURES = {"steady-shear": "dynamics.figures:make_all",
           "oscillatory-shear": "dynamics.response_figures:make_all",
           "distributed-load": "dynamics.actuation_figures:make_all"}


class LayoutCoefficients:
    """The complex coefficients of a problem's amplitude equation (complex doubles, each an
    attribute: ``c.alpha``, ``c.kappa``), the file they came from (``path``) and every digit claim
    of the file by kind of evidence (``digits``: {name: {"two_precisions": d, "proven": d'}},
    :func:`dynamics.coefficients.digit_claims`)."""

    def __init__(self, values: dict, path: str = "", digits: dict | None = None):
        self._values = {k: complex(v) for k, v in values.items()}
        self.path = str(path)
        self.digits = dict(digits or {})

    def __getattr__(self, name):
        values = self.__dict__.get("_values", {})
        if name in values:
            return values[name]
        raise AttributeError(name)

    @property
    def names(self) -> tuple:
        return tuple(self._values)

    def __repr__(self):
        return f"LayoutCoefficients({self._values!r}, path={self.path!r})"


def coefficients_path(problem) -> Path:
    """generated/coefficients<slug>.json of ``problem``."""
    import artifacts
    return artifacts.GENERATED / _problem.get(problem).file_name("coefficients", "json")


def load(problem, path=None) -> LayoutCoefficients:
    """The coefficients named by ``problem.complex_parameters`` from its coefficients file (or
    ``path``), each with a verified value; FileNotFoundError / ValueError say what is missing."""
    pb = _problem.get(problem)
    path = Path(path) if path is not None else coefficients_path(pb)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no {pb.name} coefficients; run `python -m numerics "
                                f"coefficients --scenario {pb.name} --main-job` first")
    doc = json.loads(path.read_text())
    v = doc["values"]
    names = pb.complex_parameters
    missing = [k for k in names if k not in v or not v[k].get("digits")]
    if missing:
        raise ValueError(f"{path}: no verified value of {', '.join(missing)}")
    from .coefficients import digit_claims
    return LayoutCoefficients({k: complex(float(v[k]["re"]), float(v[k].get("im") or 0.0))
                               for k in names},
                              path=str(path), digits={k: digit_claims(k, v[k], doc) for k in v})


def params(problem, c, **parameters) -> np.ndarray:
    """The kernel's parameter vector: (re, im) of each of ``problem.complex_parameters`` (read off
    ``c`` by name), then ``problem.real_parameters`` from ``parameters`` (all required)."""
    pb = _problem.get(problem)
    missing = [n for n in pb.real_parameters if n not in parameters]
    extra = sorted(set(parameters) - set(pb.real_parameters))
    if missing or extra:
        raise ValueError(f"{pb.name}: parameters are {', '.join(pb.real_parameters)}"
                         + (f"; missing {', '.join(missing)}" if missing else "")
                         + (f"; unknown {', '.join(extra)}" if extra else ""))
    z = [complex(getattr(c, n)) for n in pb.complex_parameters]
    return np.array([x for w in z for x in (w.real, w.imag)]
                    + [float(parameters[n]) for n in pb.real_parameters], dtype=float)


_KERNELS: dict = {}


def kernel(problem, name=None):
    """The compiled kernel ``name`` of ``problem`` (default its first, the whole system), built
    on first use and then shared."""
    pb = _problem.get(problem)
    name = next(iter(pb.kernels)) if name is None else name
    if name not in pb.kernels:
        raise ValueError(f"{pb.name} has no kernel {name!r} (its kernels: "
                         f"{', '.join(pb.kernels) or 'none'})")
    if (pb.name, name) not in _KERNELS:
        from codegen.kernel import Kernel
        _KERNELS[pb.name, name] = Kernel.for_problem(pb, name)
    return _KERNELS[pb.name, name]


def physics(problem):
    """The closed-form module of ``problem`` (:data:`PHYSICS`)."""
    import importlib
    pb = _problem.get(problem)
    if pb.name not in PHYSICS:
        raise ValueError(f"{pb.name}: no closed forms registered in dynamics.model.PHYSICS")
    return importlib.import_module(PHYSICS[pb.name])


def figure_writer(problem):
    """The function writing ``problem``'s figures (:data:`FIGURES`), or None."""
    import importlib
    spec = FIGURES.get(_problem.get(problem).name)
    if spec is None:
        return None
    module, name = spec.split(":")
    return getattr(importlib.import_module(module), name)


def equivariant(problem) -> bool:
    """The amplitude equation is equivariant under A -> e^(i theta) A in its frame (no harmonic
    flow): its states are relative equilibria with a free phase and a Goldstone mode."""
    return _problem.get(problem).frame == "lab"


def coefficient_eps(c, names):
    """Relative error of the coefficients as used: max(double eps, 10^-d), d the least verified
    digits of ``names`` (each entry's two-precision claim, or its proven one)."""
    def used(claims):      # the count error bounds use, as dynamics.coefficients does
        return claims.get("two_precisions", claims.get("proven", 0))
    least = min(used(c.digits[k]) for k in names)
    return max(np.finfo(float).eps, 10.0 ** -least)
