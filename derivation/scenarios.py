"""Scenarios: which imposed flow acts on the filament and how its parameters scale with eps.

A scenario is data: the x-velocity u_x(z, t) of the imposed flow u = u_x e_x as an expression in
the height ``z``, the expansion parameter ``delta`` = eps^(1/2) and the fast-time harmonic E,
plus the names of the parameters it brings.  The expansion (``derivation.expansion``) puts that
flow into the drag law (I - c t t).(u - r_t) of the model and everything downstream (orders,
forcing, solutions, secularity condition, amplitude equation) is the same code for every scenario.

* ``steady-shear`` (the paper): G = eps^(1/2) g (eq. g def), u_x = delta g z.
* ``oscillatory-shear``: G_o cos(Omega t) z with G_o = eps^(3/2) h and Omega = omega + eps Delta,
  so on the two time scales cos(Omega t) = (E P + 1/(E P))/2 with E = e^(i omega tau) and
  P = e^(i Delta T) (the slow phase of the forcing; it reads e^(i (Omega - omega) t) on the
  physical diagonal tau = t, T = eps t):  u_x = delta^3 h z (E P + 1/(E P))/2.
* ``steady+oscillatory``: the sum of the two.

A scenario is truthy iff the steady shear is present: that is the meaning the ``shear`` flag has
everywhere in the derivation (the O(eps^1/2) deflection, the GW and GG parts, the xi terms), so a
scenario can be passed wherever ``shear`` is expected and ``True`` / ``False`` keep meaning
``steady-shear`` / no imposed flow.

>>> SCENARIOS["oscillatory-shear"].flow((0, 0, s))[0]
delta**3*h*s*(E*P + 1/(E*P))/2
>>> bool(STEADY), bool(OSCILLATORY), of(True) is STEADY
(True, False, True)
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from .symbols import E, delta, g, s

__all__ = ["Scenario", "SCENARIOS", "STEADY", "OSCILLATORY", "COMBINED", "NONE", "of", "key", "by_name",
           "h", "Delta", "P", "Go", "detuning", "Ef", "z"]

#: reduced oscillatory-shear amplitude (G_o = eps^(3/2) h) and reduced detuning (Omega = omega + eps Delta)
h = sp.Symbol("h", positive=True)
Delta = sp.Symbol("Delta", real=True)
#: P = e^(i Delta T): the slow phase of the oscillatory forcing (conj(P) = 1/P, dP/dT = i Delta P)
P = sp.Symbol("P")
#: physical parameters of the amplitude equation: G_o, Omega - omega, and Ef = e^(i (Omega - omega) t)
Go = sp.Symbol("Go", real=True)
detuning = sp.Symbol("detuning", real=True)
Ef = sp.Symbol("Ef")
#: height above the wall, the argument of the flow profile
z = sp.Symbol("z", real=True)


@dataclass(frozen=True)
class Scenario:
    """An imposed flow u = ux(z) e_x (``ux`` in z, delta, E, P and the reduced parameters)."""

    name: str
    ux: sp.Expr
    steady: bool          # the steady shear G = delta g is part of the flow (the ``shear`` flag)

    def __bool__(self):
        return self.steady

    @property
    def slug(self) -> str:
        """File-name suffix: "" for steady shear, e.g. "_oscillatory_shear"."""
        return "" if self.name == "steady-shear" else "_" + self.name.replace("+", "_").replace("-", "_")

    @property
    def oscillatory(self) -> bool:
        return self.ux.has(h)

    def flow(self, r):
        """The imposed velocity at the point r (a 3-vector), u = ux(r_z) e_x, or None if none."""
        if self.ux == 0:
            return None
        return (self.ux.subs(z, r[2]), sp.S.Zero, sp.S.Zero)


_STEADY_UX = delta * g * z
_OSC_UX = delta**3 * h * z * (E * P + 1 / (E * P)) / 2

STEADY = Scenario("steady-shear", _STEADY_UX, True)
OSCILLATORY = Scenario("oscillatory-shear", _OSC_UX, False)
COMBINED = Scenario("steady+oscillatory", _STEADY_UX + _OSC_UX, True)
NONE = Scenario("shear-free", sp.S.Zero, False)
SCENARIOS = {x.name: x for x in (STEADY, OSCILLATORY, COMBINED)}


def of(shear):
    """The scenario meant by a ``shear`` argument: a Scenario itself, True -> steady shear,
    False -> no imposed flow."""
    if isinstance(shear, Scenario):
        return shear
    return STEADY if shear else NONE


def key(shear):
    """Cache key of a ``shear`` argument: a Scenario itself, a bool as a bool (so the default runs
    keep their keys: True is the steady shear, False no imposed flow)."""
    return shear if isinstance(shear, Scenario) else bool(shear)


def by_name(name: str) -> Scenario:
    """The scenario called ``name`` (ValueError listing the known ones otherwise)."""
    try:
        return SCENARIOS[name]
    except KeyError:
        raise ValueError(f"unknown scenario {name!r} (known: {', '.join(SCENARIOS)})") from None


# ``s`` is imported for the doctest only (the flow at the straight state, z = s)
_ = s
