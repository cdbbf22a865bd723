"""The SymPy translation of a problem's imposed flows (the problems themselves: problem/problems.py).

A :class:`problem.problems.Flow` states how its amplitude scales with eps (``eps_power``) and how
it depends on time (``time``); this module turns the flows of a :class:`problem.problems.Problem`
into the x-velocity u_x(z) of the imposed flow u = u_x e_x, an expression in the height ``z``,
the expansion parameter ``delta`` = eps^(1/2), the fast-time harmonic E = e^(i omega tau) and the
reduced amplitudes.  The expansion (``derivation.expansion``) puts that flow into the drag law
(I - c t t).(u - r_t) of the model, and everything downstream (orders, forcing, solutions,
secularity condition, amplitude equation) is the same code for every problem.

* steady, a = eps^p r (r = ``Flow.reduced``): u_x = delta^(2p) r z.  The paper's steady shear,
  G = eps^(1/2) g (eq. g def), gives u_x = delta g z.
* harmonic, a = eps^p h cos(Omega t) with Omega = omega + eps Delta near the linear frequency: on
  the two time scales cos(Omega t) = (E P + 1/(E P))/2 with P = e^(i Delta T), the slow phase of
  the forcing (it reads e^(i (Omega - omega) t) on the physical diagonal tau = t, T = eps t), so
  u_x = delta^(2p) h z (E P + 1/(E P))/2.  The oscillatory shear has p = 3/2.

The actuation is translated the same way from :class:`problem.problems.Actuation`:
F = Fc + eps^p chi = Fc + delta^(2p) chi (eq. chi def, p = 1), a force at the tip
(:func:`tip_force`) or a load density along the tangent (:func:`load_density`); the other is 0.

>>> from problem.problems import get
>>> ux(get("oscillatory-shear"))
delta**3*h*z*(E*P + 1/(E*P))/2
>>> ux(get("steady+oscillatory")), ux(get("shear-free")), tip_force(get("steady-shear"))
(delta**3*h*z*(E*P + 1/(E*P))/2 + delta*g*z, 0, Fc + chi*delta**2)
>>> tip_force(get("distributed-load")), load_density(get("distributed-load"))
(0, Fc + chi*delta**2)
"""
from __future__ import annotations

from fractions import Fraction

import sympy as sp

from problem import problems

from .symbols import E, delta

__all__ = ["NotDerivable", "check", "reduced", "profile", "ux", "flow", "tip_force", "load_density",
           "base_state", "harmonic_flow",
           "h", "P", "Go", "detuning", "Ef", "z"]

#: reduced oscillatory-shear amplitude (G_o = eps^(3/2) h)
h = sp.Symbol("h", positive=True)
#: P = e^(i Delta T): the slow phase of a harmonic flow (conj(P) = 1/P, dP/dT = i Delta P)
P = sp.Symbol("P")
#: physical parameters of the amplitude equation: G_o, Omega - omega, and Ef = e^(i (Omega - omega) t)
Go = sp.Symbol("Go", real=True)
detuning = sp.Symbol("detuning", real=True)
Ef = sp.Symbol("Ef")
#: height above the wall, the argument of the flow profile
z = sp.Symbol("z", real=True)

#: what the derivation's code handles (solutions.py builds the O(eps^1/2) deflection of a steady
#: flow g at eps^(1/2); a harmonic flow must first force the O(eps^3/2) problem)
_ACTUATIONS = ("tip-follower-force", "distributed-follower-load")
_DRAGS = ("resistive-force",)
_ORDERS = (1, 2)


class NotDerivable(ValueError):
    """The derivation has no code for this kind of problem (a new actuation, drag law, order or
    flow scaling): the message names what is missing."""


def check(problem) -> None:
    """Raise :class:`NotDerivable` unless the derivation handles every ingredient of ``problem``.

    >>> from problem.problems import get
    >>> check(get("steady+oscillatory")) is None
    True
    >>> check(get("steady-shear").with_order(2)) is None
    True
    >>> check(get("steady-shear").with_order(3))
    Traceback (most recent call last):
    ...
    derivation.scenarios.NotDerivable: problem 'steady-shear': the derivation goes to order 2 (the O(eps^5/2) secularity condition), not 3
    """
    name = f"problem {problem.name!r}"
    if problem.actuation.kind not in _ACTUATIONS:
        raise NotDerivable(f"{name}: no derivation for the actuation {problem.actuation.kind!r}")
    if problem.drag.kind not in _DRAGS:
        raise NotDerivable(f"{name}: no derivation for the drag law {problem.drag.kind!r}")
    if problem.order not in _ORDERS:
        raise NotDerivable(f"{name}: the derivation goes to order {max(_ORDERS)} (the "
                           f"O(eps^{2 * max(_ORDERS) + 1}/2) secularity condition), not "
                           f"{problem.order}")
    if problem.order > 1 and (problem.actuation.kind != "tip-follower-force"
                              or any(f.time != "steady" for f in problem.flows)):
        raise NotDerivable(f"{name}: order {problem.order} is derived for the tip force and "
                           "steady flows (its O(eps^3/2) solution is solved with constant "
                           "coefficients, one fast harmonic at a time)")
    if len({f.reduced for f in problem.flows}) < len(problem.flows):
        raise NotDerivable(f"{name}: two flows share a reduced amplitude")
    harmonic = [f for f in problem.flows if f.time == "harmonic"]
    if len(harmonic) > 1:
        raise NotDerivable(f"{name}: one harmonic flow at most (one slow phase P)")
    for f in problem.flows:
        if f.time == "steady" and f != problems.STEADY_SHEAR:
            raise NotDerivable(f"{name}: flow {f.name!r}: a steady flow is derived as the paper's "
                               "shear G = eps^(1/2) g (its O(eps^1/2) deflection g ell_c)")
        if f.time == "harmonic" and f.eps_power != Fraction(3, 2):
            raise NotDerivable(f"{name}: flow {f.name!r}: a harmonic flow is derived at "
                               "eps^(3/2), where it forces the secularity condition directly")


def reduced(flow) -> sp.Symbol:
    """The reduced amplitude of ``flow`` (g for the steady shear, h for the oscillatory one)."""
    return sp.Symbol(flow.reduced, positive=True)


def profile(flow) -> sp.Expr:
    """u_x of one flow: delta^(2p) r z (steady) or delta^(2p) r z (E P + 1/(E P))/2 (harmonic)."""
    amp = delta ** (2 * sp.Rational(flow.eps_power.numerator, flow.eps_power.denominator)) \
        * reduced(flow) * z
    return amp if flow.time == "steady" else amp * (E * P + 1 / (E * P)) / 2


def ux(problem) -> sp.Expr:
    """u_x(z) of all the flows of ``problem`` (0 without an imposed flow)."""
    return sp.Add(*[profile(f) for f in problem.flows])


def flow(problem):
    """The imposed velocity as a function of the point r (a 3-vector), u = u_x(r_z) e_x, or None
    when ``problem`` has no imposed flow (then the model builds no flow term at all)."""
    u = ux(problem)
    if u == 0:
        return None
    return lambda r: (u.subs(z, r[2]), sp.S.Zero, sp.S.Zero)


def _actuation_parameter(problem) -> sp.Expr:
    a = problem.actuation
    power = 2 * sp.Rational(a.eps_power.numerator, a.eps_power.denominator)
    return sp.Symbol(a.threshold, positive=True) + delta ** power * sp.Symbol(a.reduced, positive=True)


def tip_force(problem) -> sp.Expr:
    """The tip follower force F = Fc + delta^(2p) chi of the actuation (eq. chi def), 0 when the
    filament is loaded along its length instead."""
    if problem.actuation.kind != "tip-follower-force":
        return sp.S.Zero
    return _actuation_parameter(problem)


def load_density(problem) -> sp.Expr:
    """The density F = Fc + delta^(2p) chi of a distributed follower load (force per length
    along the tangent), 0 for the tip force."""
    if problem.actuation.kind != "distributed-follower-load":
        return sp.S.Zero
    return _actuation_parameter(problem)


def base_state(problem):
    """The straight filament at the threshold (delta = 0) under the problem's actuation.

    >>> from problem.problems import get
    >>> base_state(get("distributed-load")).F
    (0, 0, -Fc*(1 - s))
    """
    from . import model
    return model.base_state(force=tip_force(problem).subs(delta, 0),
                            load=load_density(problem).subs(delta, 0))


def harmonic_flow(problem):
    """The harmonic flow of ``problem`` (the one whose slow phase is P), or None."""
    return next((f for f in problem.flows if f.time == "harmonic"), None)
