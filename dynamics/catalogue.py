"""The states catalogue of any problem: ``states_at(problem, coefficients, **parameters)`` as one JSON layout.

Every problem's amplitude equation is autonomous in its frame (:attr:`problem.Problem.frame`), and
its states of interest are its relative equilibria A = e^(i nu t) Abar:

* lab frame (no harmonic flow; ``steady-shear``): the equation is equivariant under
  A -> e^(i theta) A, nu is an unknown, one phase is pinned and the Goldstone mode sigma = 0 is
  identified by its eigenvector i Abar (:mod:`dynamics.states`, :mod:`dynamics.equations`);
* forcing frame (a harmonic flow; ``oscillatory-shear``): the drive breaks that symmetry, the
  states are plain equilibria (nu = 0: locked to the forcing), no pin, no Goldstone mode
  (:mod:`dynamics.equilibria`).

Both give the same document: ``command`` ("states"), ``scenario`` (the problem's name),
``inputs`` (every parameter echoed), ``coefficients`` (file, least digits and the digits by kind
of evidence), the conventions of the problem's numbers, ``digits_basis`` and ``states``, each
state with its ``digits`` and what limited them (``digits_limited_by``), its growth rates to
``rate_precision`` and its stability; the lab frame adds ``unresolved``, the forcing frame the
overall ``verdict``.  ``python -m dynamics states --scenario NAME ... --json`` prints it.
"""
from __future__ import annotations

import math

import numpy as np

from problem import problems as _problem

from . import model

__all__ = ["states_at", "catalogue", "run_record", "coefficient_info", "TEXTS"]

#: what the numbers of a forcing-frame problem's document mean, by problem
TEXTS = {"oscillatory-shear": {
    "equation": "dB/dt = alpha B*(B.B) + beta B (B*.B) + (gamma dF - i detuning) B + kappa Go e_x",
    "frame": "rotating with the forcing: A = e^(i detuning t) B with detuning = Omega - omega, where A "
             "is the amplitude of the derived equation dA/dt = ... + kappa Go e^(i (Omega - omega) t) "
             "e_x; a steady B is a state locked to the forcing frequency Omega",
    "normalisation": "A and B are complex tip amplitudes (varphi(1) = 1): the tip moves as "
                     "r(1, t) - e_z = B e^(i Omega t) + c.c., so a component B_j gives a tip "
                     "oscillation of amplitude 2|B_j| along e_j (x: the flow direction, y: transverse)",
    "growth_rates": "growth_rates: sigma for perturbations ~ e^(sigma t), the eigenvalues [re, im] of "
                    "the 4x4 Jacobian of the rotating-frame equation in (Re B_x, Im B_x, Re B_y, Im "
                    "B_y); no Goldstone mode (the forcing breaks the phase symmetry); stable: every "
                    "Re sigma < 0",
    "digits_basis": "double-precision Newton solution of the rotating-frame equation; each state's "
                    "'digits' (significant, normwise in B) are those left by 10 x (e_coef + "
                    "e_newton): e_coef = ||J^-1|| eps_c T / |B| with eps_c = max(double eps, "
                    "10^-d), d the coefficients' verified digits, T the size of the terms they "
                    "multiply; e_newton = ||J^-1|| max(|f(B)|, eps T) / |B| (residual or "
                    "rounding); at most 12; 'digits_limited_by' says which decided.  Growth rates "
                    "to 'rate_precision' (absolute): eigenvalue condition times the Jacobian's "
                    "error; 'verdict' stable or unstable only when the leading real part exceeds "
                    "its error, else marginal",
    "run": "relative equilibrium: B steady in the frame of the forcing (nu = 0: the filament moves "
           "at the forcing frequency, locked); drifting: B keeps moving, bounded (quasi-periodic "
           "motion, phase slips); other: blow-up or failure"}}


def _echo(x):
    """An input as {"given": text, "value": number} (a command-line number keeps its text)."""
    return x.echo() if hasattr(x, "echo") else {"given": repr(float(x)), "value": float(x)}


def _shown(path):
    """A path relative to the project when it lies inside it (no machine paths in output)."""
    from pathlib import Path

    import artifacts
    try:
        return str(Path(path).resolve().relative_to(artifacts.ROOT))
    except ValueError:
        return str(path)


def coefficient_info(problem, c) -> dict:
    """The coefficient set as the documents describe it: file, (drag,) least digits and the
    digits by kind of evidence (:func:`dynamics.coefficients.evidence`)."""
    from . import coefficients as coef_mod
    pb = _problem.get(problem)
    if model.equivariant(pb):
        ev = coef_mod.evidence(c, [n for n in coef_mod.COMPLEX_NAMES if n in c.values])
        return {"file": _shown(c.source), "drag": c.drag, "digits": ev["digits"],
                "digits_evidence": {k: ev[k] for k in ("two_precisions", "proven",
                                                       "working_precisions")}}
    full = coef_mod.load(c.path)
    ev = coef_mod.evidence(full, list(pb.complex_parameters))
    return {"file": _shown(c.path), "digits": ev["digits"],
            "digits_evidence": {k: ev[k] for k in ("two_precisions", "proven", "working_precisions")},
            "evidence": ev["text"]}


def actuation_info(pb) -> dict:
    """What dF means for ``pb``: its actuation, the load's meaning and units."""
    a = pb.actuation
    return {"kind": a.kind, "parameter": a.parameter, "meaning": a.meaning, "units": a.units,
            "dF": f"{a.parameter} - {a.threshold}: the distance of the {a.meaning} from its "
                  f"threshold (units {a.units})"}


def _lab(pb, c, parameters, info):
    """The lab frame's document and its states [(State, digits, limit)]."""
    from . import records
    from . import states as st
    if set(parameters) != {"dF", "G"}:
        raise ValueError(f"{pb.name}: states_at takes dF and G")
    dF, G = float(parameters["dF"]), float(parameters["G"])
    res = st.states_at(c, dF, G)
    report = st.state_digit_report(c, dF, G, res, max_digits=records.DOUBLE_DIGITS)
    doc = {"command": "states", "scenario": pb.name,
           "inputs": {"dF": _echo(parameters["dF"]), "G": _echo(parameters["G"])},
           "actuation": actuation_info(pb),
           "coefficients": coefficient_info(pb, c) if info is None else info,
           "conventions": records.CONVENTIONS, "digits_basis": records.STATES_BASIS,
           "states": [records._state_doc(s, c, *report[s.name]) for s in res],
           "unresolved": list(res.unresolved)}
    return doc, [(s, *report[s.name]) for s in res], res.unresolved


def _forcing(pb, c, parameters, info):
    """The forcing frame's document and its states [(B, record)]."""
    from . import equilibria as eq
    names = pb.real_parameters
    if set(parameters) != set(names):
        raise ValueError(f"{pb.name}: states_at takes {', '.join(names)}")
    values = [float(parameters[n]) for n in names]
    if not all(math.isfinite(x) for x in values):
        raise ValueError(f"{', '.join(names)} must be finite")
    with np.errstate(all="ignore"):       # Newton from random starts may wander before converging
        states = eq.steady_states(c, *values)
        recs = [eq.state_record(c, B, *values) for B in states]
    stable = [r for r in recs if r["stable"]]
    marginal = [r for r in recs if r["verdict"] == "marginal"]
    verdict = ("locked: a stable planar state" if any(r["kind"] == "planar" for r in stable) else
               "locked: a stable non-planar state" if stable else
               "undetermined: a locked state is marginal to the digits available" if marginal else
               "no stable locked state: the motion drifts relative to the forcing (quasi-periodic)")
    text = TEXTS[pb.name]
    doc = {"command": "states", "scenario": pb.name, "equation": text["equation"],
           "frame": text["frame"], "normalisation": text["normalisation"],
           "growth_rates": text["growth_rates"],
           "inputs": {n: _echo(parameters[n]) for n in names},
           "coefficients": coefficient_info(pb, c) if info is None else info,
           "digits_basis": text["digits_basis"], "states": recs, "verdict": verdict}
    return doc, list(zip(states, recs)), []


def catalogue(problem, coefficients, *, info=None, **parameters):
    """(document, states, unresolved) of :func:`states_at`, with the states themselves (lab
    frame: [(State, digits, limit)]; forcing frame: [(B, record)]) for a caller's own lines."""
    pb = _problem.get(problem)
    if model.equivariant(pb):
        # the lab-frame catalogue is that of eq. (amplitude shear): any problem whose derived
        # equation has its form (the closed forms of section 4 registered as its physics)
        if not pb.steady_shear or model.PHYSICS.get(pb.name) != "dynamics.closed_forms":
            raise ValueError(f"{pb.name}: no states catalogue yet (its states are those of "
                             "steady-shear at G = 0)")
        return _lab(pb, coefficients, parameters, info)
    if pb.name not in TEXTS:
        raise ValueError(f"{pb.name}: no states catalogue yet")
    return _forcing(pb, coefficients, parameters, info)


def states_at(problem, coefficients, **parameters) -> dict:
    """The JSON document of every relative equilibrium of ``problem`` at ``parameters`` (its
    real parameters: steady-shear dF, G; oscillatory-shear dF, Go, detuning), each state with its
    digits, from the ``coefficients`` (:func:`dynamics.coefficients.load` for steady shear,
    :func:`dynamics.model.load` otherwise).  See the module docstring for the layout."""
    return catalogue(problem, coefficients, **parameters)[0]


def run_record(problem, c, t_end, **parameters) -> dict:
    """An initial-value run of a forcing-frame problem from small generic data (B0 = (1 + i/2,
    0.3 - 0.2 i) times 5% of the free whirling amplitude scale sqrt(gamma_r |dF| / (2 |beta_r|))
    or of the closed-form planar response), classified by :func:`dynamics.runs.trajectory`."""
    from . import runs
    pb = _problem.get(problem)
    phys = model.physics(pb)
    values = [float(parameters[n]) for n in pb.real_parameters]
    dF = float(parameters["dF"])
    scale = max([abs(b) for b in phys.planar_states(c, *values)]
                + [np.sqrt(abs(c.gamma.real * dF) / (2 * abs(c.beta.real)))])
    B0 = 0.05 * scale * np.array([1 + 0.5j, 0.3 - 0.2j])
    with np.errstate(all="ignore"):
        t, B, verdict = runs.trajectory(pb, c, B0, t_end, **parameters)
    last = B[-1]
    return {"t_end": t_end, "B0": {"x": [B0[0].real, B0[0].imag], "y": [B0[1].real, B0[1].imag]},
            "verdict": verdict, "locked": verdict == runs.RELATIVE_EQUILIBRIUM,
            "B_final": {"x": [float(last[0].real), float(last[0].imag)],
                        "y": [float(last[1].real), float(last[1].imag)]},
            "meaning": TEXTS[pb.name]["run"]}


def forcing_lines(doc) -> list:
    """The human lines of a forcing-frame document (``states`` without ``--json``)."""
    inputs = ", ".join(f"{k} = {v['value']}" for k, v in doc["inputs"].items())
    lines = [f"states of {doc['scenario']} at {inputs} ({doc['coefficients']['file']})",
             f"  {doc['equation']}  [frame rotating with the forcing; B = complex tip amplitude]"]
    for r in doc["states"]:
        lead = max(g[0] for g in r["growth_rates"])
        lines.append(f"  {r['kind']:<10} |B| = {r['abs_B']!r}  B_x = {r['B']['x'][0]!r} "
                     f"{r['B']['x'][1]:+}i  B_y = {r['B']['y'][0]!r} {r['B']['y'][1]:+}i  "
                     f"[{r['digits']} digits]  max Re sigma = {lead!r} "
                     f"[to +-{r['rate_precision']:.0e}]  {r['verdict']}")
    lines.append(f"  (digits: {doc['digits_basis']})")
    lines.append(f"  verdict: {doc['verdict']}")
    if "run" in doc:
        lines.append(f"  run to t = {doc['run']['t_end']:g}: {doc['run']['verdict']}")
    return lines
