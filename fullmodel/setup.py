"""Which problem the full model solves: a registered Problem turned into its solvers' inputs.

A :class:`problem.problems.Problem` becomes what the solvers take (the imposed flow's amplitude,
the drag default, which subcommand answers it), typed once here.

The full model knows two actuations (``fullmodel.model.ACTUATIONS``: the tip follower force
F t(1), eq. bcs tip, and the distributed follower load of density F along the tangent) and one
drag law (resistive-force theory (I - c t t).(r_t - u), eq. sbt dim); a problem with another is
refused by :func:`setup` in one line naming what is supported.  ``Setup.actuation`` is the kind
the solvers take as their ``actuation`` argument.  The flows are u = a(t) z e_x with

    a(t) = sum over the problem's flows of  G               (a steady flow, eq. force and moment
                                                              balances a)
                                            G_o cos(Omega t) (a harmonic one, Omega = omega +
                                                              detuning, omega the full model's
                                                              own linear frequency),

so :func:`shear_amplitude` gives the scalar ``G`` that :func:`fullmodel.model.residual` takes at
time t (its u = G z e_x at that instant).  Reading only :mod:`problem.problems` (plain data,
no pipeline code) keeps the full model independent of the pipeline.

>>> s = setup("steady-shear")
>>> s.c, s.steady, s.harmonic
(0.5, True, False)
>>> shear_amplitude(s, 0.0, G=2.0)
2.0
>>> shear_amplitude(setup("shear-free"), 3.0, G=0.0)
0.0
>>> o = setup("oscillatory-shear")
>>> round(shear_amplitude(o, 1.0, Go=2.0, Omega=3.141592653589793), 12)
-2.0
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from problem.problems import DEFAULT, Problem, get

from .model import ACTUATIONS, TIP

__all__ = ["ACTUATION", "ACTUATIONS", "DRAG", "DRAG_C", "Setup", "Unsupported", "setup", "default_drag",
           "shear_amplitude", "COMMANDS", "refusal"]

#: the paper's actuation, and the drag law the full model discretises (fullmodel/model.py)
ACTUATION = TIP
DRAG = "resistive-force"
#: the subcommands whose code takes the distributed follower load (the others refuse it)
DISTRIBUTED_COMMANDS = ("coefficients", "eigenvalues", "thresholds", "run")


class Unsupported(ValueError):
    """The problem asks for physics the full model does not have (one-line message)."""


@dataclass(frozen=True)
class Setup:
    """A problem as the full model's solvers see it.

    ``c``: the drag anisotropy default (``problem.drag.anisotropy``); ``steady``: a steady flow
    G z e_x acts; ``harmonic``: a harmonic flow G_o cos(Omega t) z e_x acts; ``actuation``: the
    kind of its follower load (``fullmodel.model.TIP`` or ``DISTRIBUTED``)."""
    problem: Problem
    c: float
    steady: bool
    harmonic: bool
    actuation: str = TIP

    @property
    def load(self) -> str:
        """The load parameter F in words, with its units (printed beside every value of F)."""
        a = self.problem.actuation
        return f"F: {a.meaning} (units {a.units})"

    @property
    def name(self) -> str:
        return self.problem.name

    @property
    def time_dependent(self) -> bool:
        """The imposed flow depends on time (the residual's G is then a(t))."""
        return self.harmonic


def setup(problem=DEFAULT) -> Setup:
    """The full model's reading of ``problem`` (a Problem or a registered name).

    >>> setup("distributed-load").actuation
    'distributed-follower-load'
    >>> setup("distributed-load").load
    'F: follower load per unit length along the tangent (units B/L^3)'
    """
    p = get(problem)
    if p.actuation.kind not in ACTUATIONS:
        raise Unsupported(f"problem {p.name!r}: the full model has no actuation "
                          f"{p.actuation.kind!r} (supported: {', '.join(ACTUATIONS)})")
    if p.drag.kind != DRAG:
        raise Unsupported(f"problem {p.name!r}: the full model has no drag law "
                          f"{p.drag.kind!r} (supported: {DRAG})")
    return Setup(p, float(p.drag.anisotropy), any(f.time == "steady" for f in p.flows),
                 any(f.time == "harmonic" for f in p.flows), p.actuation.kind)


def default_drag(problem=DEFAULT) -> float:
    """The drag anisotropy c of ``problem``'s resistive-force law (1/2 for the paper's)."""
    return setup(problem).c


#: the drag default of the paper's problem (c = 1/2, eq. sbt dim): the solvers' keyword default
DRAG_C = default_drag()


#: the subcommands of ``python -m fullmodel`` and what each needs of a problem (:func:`refusal`)
COMMANDS = ("coefficients", "eigenvalues", "thresholds", "figures", "run", "sweep", "orbit",
            "continue")


def refusal(s: Setup, command: str, G=()) -> str | None:
    """None if subcommand ``command`` answers problem ``s`` at the steady shear rates ``G``;
    else the one-line reason.  coefficients answers every problem (kappa, the harmonic flow's
    coefficient, from the forced linear response: :mod:`fullmodel.response`); eigenvalues and
    thresholds linearise about a steady state, which a time-periodic flow does not have; run and
    sweep step an autonomous system (the residual's G is constant in time); the figures are the
    steady shear's (thresholds over G, the validity map).  The distributed follower load is
    answered by :data:`DISTRIBUTED_COMMANDS` only (sweep, orbit, continue and the figures are
    written for the tip follower force).

    >>> refusal(setup("shear-free"), "eigenvalues", [0.0]) is None
    True
    >>> refusal(setup("shear-free"), "run", [1.0])
    '--scenario shear-free has no steady shear: --G must be 0 (got 1)'
    >>> refusal(setup("distributed-load"), "orbit")
    'orbit --scenario distributed-load: written for the tip follower force only; the distributed follower load is answered by coefficients, eigenvalues, thresholds, run'
    """
    if command not in COMMANDS:
        raise ValueError(f"unknown subcommand {command!r}")
    if s.actuation != TIP and (command not in DISTRIBUTED_COMMANDS or s.harmonic):
        return (f"{command} --scenario {s.name}: written for the tip follower force only; the "
                f"distributed follower load is answered by {', '.join(DISTRIBUTED_COMMANDS)}"
                + (" (steady flows only)" if s.harmonic else ""))
    if s.harmonic and command in ("eigenvalues", "thresholds"):
        return (f"{command} --scenario {s.name}: its flow is time-periodic, so there is no steady "
                f"state to linearise about (its kappa: coefficients --scenario {s.name})")
    if s.harmonic and command in ("run", "sweep"):
        return (f"{command} --scenario {s.name}: the full model's stepper integrates steady flows "
                "only (time-dependent flows are not supported)")
    if s.harmonic and command in ("orbit", "continue"):
        return (f"{command} --scenario {s.name}: the orbit solver takes an autonomous problem "
                "(a steady flow); a time-periodic flow is not supported")
    if command == "figures" and (s.harmonic or not s.steady):
        return (f"figures --scenario {s.name}: the figures are of the steady shear (thresholds "
                "over G, the validity map); use --scenario steady-shear")
    bad = [g for g in G if g != 0]
    if bad and not s.steady:
        return f"--scenario {s.name} has no steady shear: --G must be 0 (got {bad[0]:g})"
    return None


def shear_amplitude(s: Setup, t: float, G: float = 0.0, Go: float = 0.0,
                    Omega: float | None = None) -> float:
    """a(t) of the imposed flow u = a(t) z e_x (module docstring): G from a steady flow plus
    G_o cos(Omega t) from a harmonic one (``Omega`` = the full model's omega + detuning)."""
    if G != 0 and not s.steady:
        raise Unsupported(f"--scenario {s.name} has no steady shear: G must be 0 (got {G:g})")
    a = float(G) if s.steady else 0.0
    if s.harmonic and Go:
        if Omega is None:
            raise ValueError("a harmonic flow needs its angular frequency Omega")
        a += float(Go) * math.cos(Omega * t)
    return a
