"""The full filament problem (paper Section 2; eqs. pdes transformed ... bcs tip transformed).

Residual form: every function returns an expression (or vector) that vanishes on a solution.
Fields are 3-vectors of SymPy expressions in ``s`` (and whatever else: unknown functions of
(s, tau, T), or E-form expressions); the time derivative of r is supplied by the caller, so the
same residuals serve the two-time expansion (d/dt -> d/dtau + delta^2 d/dT, eq. time transform).

Drag: resistive-force theory (I - c t t).(G z e_x - r_t) (eq. force and moment balances with the
paper's 1/2 replaced by the symbol c).  With G = delta g (eq. g def) and F = Fc + delta^2 chi
(eq. chi def).  The actuation is a follower force at the tip (eq. bcs tip) or a follower load
of density ``load`` along the tangent, -load t per unit length in the force balance.

>>> prob = problem(base_state(), d_t=lambda v: zero, shear_rate=0, tip_force=Fc)
>>> all(x == 0 for eq in prob.equations.values() for x in eq)
True
"""
from __future__ import annotations

from dataclasses import dataclass, field

import sympy as sp

from .symbols import Fc, c, cross, d_s, dot, ex, ez, s, vadd, vscale, vsub, zero

__all__ = ["Fields", "Problem", "geometric", "force_balance", "moment_balance", "constitutive",
           "inextensibility", "wall_bcs", "tip_bcs", "problem", "base_state", "drag"]


@dataclass(frozen=True)
class Fields:
    """Centreline r, tangent t, internal force F, moment M (3-vectors)."""
    r: tuple
    t: tuple
    F: tuple
    M: tuple


@dataclass
class Problem:
    """Residuals of the full problem.

    equations: {"a": r_s - t, "b": force balance, "c": moment balance, "d": M - t x t_s};
    constraint: (t.t - 1)/2; bcs: {"r0", "t0" (at s = 0), "F1", "M1" (at s = 1)}.
    """
    equations: dict
    constraint: sp.Expr
    bcs: dict = field(default_factory=dict)


def at(v, point):
    """Vector ``v`` evaluated at s = point."""
    return tuple(sp.sympify(x).subs(s, point) for x in v)


def geometric(r, t):
    """r_s - t (eq. geometric relations a / pdes transformed a)."""
    return vsub(d_s(r), t)


def drag(t, u, anisotropy=c):
    """(I - c t t).u: resistive-force drag of the relative velocity u (eq. sbt dim)."""
    return vsub(u, vscale(anisotropy * dot(t, u), t))


def force_balance(F, t, r, r_t, shear_rate, anisotropy=c, flow=None, load=0):
    """F_s + (I - c t t).(G z e_x - r_t) - load t (eq. force and moment balances a).

    ``shear_rate`` = 0 builds no shear term at all (the shear-free problem).  ``flow``, if given,
    is the imposed velocity u at r (a 3-vector, e.g. from ``derivation.scenarios``) and replaces
    G z e_x: F_s + (I - c t t).(u - r_t).  ``load``: the density of a compressive follower load
    along the tangent (0: none, the paper's problem builds no such term).
    """
    if flow is not None:
        rel = vsub(flow, r_t)
    elif shear_rate == 0:
        rel = vscale(-1, r_t)
    else:
        rel = vsub(vscale(shear_rate * r[2], ex), r_t)
    out = vadd(d_s(F), drag(t, rel, anisotropy))
    return out if load == 0 else vsub(out, vscale(load, t))


def moment_balance(M, t, F):
    """M_s + t x F (eq. force and moment balances b)."""
    return vadd(d_s(M), cross(t, F))


def constitutive(M, t):
    """M - t x t_s (eq. constitutive)."""
    return vsub(M, cross(t, d_s(t)))


def inextensibility(t):
    """(t.t - 1)/2 (eq. geometric relations b; halved so its linearisation is e_z.t)."""
    return (dot(t, t) - 1) / 2


def wall_bcs(r, t):
    """r = 0, t = e_z at s = 0 (eq. bcs wall)."""
    return {"r0": at(r, 0), "t0": vsub(at(t, 0), ez)}


def tip_bcs(F, t, M, tip_force):
    """F + F_tip t = 0, M = 0 at s = 1 (eq. bcs tip; follower force of magnitude tip_force)."""
    return {"F1": vadd(at(F, 1), vscale(tip_force, at(t, 1))), "M1": at(M, 1)}


def problem(fields, d_t, shear_rate, tip_force, anisotropy=c, flow=None, load=0):
    """All residuals for ``fields`` (a ``Fields``); ``d_t`` maps a vector to its time derivative.

    ``flow``: optional callable r -> imposed velocity u(r) (see :func:`force_balance`);
    ``load``: the density of a distributed follower load (see :func:`force_balance`)."""
    r, t, F, M = fields.r, fields.t, fields.F, fields.M
    u = flow(r) if flow is not None else None
    eqs = {"a": geometric(r, t),
           "b": force_balance(F, t, r, d_t(r), shear_rate, anisotropy, flow=u, load=load),
           "c": moment_balance(M, t, F),
           "d": constitutive(M, t)}
    bcs = wall_bcs(r, t)
    bcs.update(tip_bcs(F, t, M, tip_force))
    return Problem(eqs, inextensibility(t), bcs)


def base_state(force=Fc, load=0):
    """Vertical steady state r = s e_z, t = e_z, F = -(force + load (1 - s)) e_z, M = 0
    (eq. base state; a tip force, a distributed load of density ``load``, or both).

    >>> base_state(force=0, load=Fc).F
    (0, 0, -Fc*(1 - s))
    """
    return Fields(r=vscale(s, ez), t=ez, F=vscale(-(force + load * (1 - s)), ez), M=zero)
