"""The full filament problem of Section 2, discretised once: residual R(u, u_t) = 0 and its Jacobians.

Continuous problem (nondimensional, paper Section 2).  Twelve fields of (s, t): centreline r,
tangent t, internal force ("Fint" here: the paper writes F for both this field and the follower
force), moment M.  The paper's F_s + f = 0, f = (I - t t/2).(G z e_x - r_t) and M_s + t x F = 0
are the Fint and M equations below.
Eliminating t.t_s = 0 and M = t x t_s (eq. (constitutive)) gives t_s = M x t, so the problem is the
first-order system

    r_s = t                                          eq. (geometric relations a)
    t_s = M x t                                      eq. (constitutive), with |t| = 1 built in
    Fint_s = (I - c t t).(r_t - u),  u = G z e_x     eq. (force and moment balances a), c = 1/2 there
    M_s = Fint x t                                   eq. (force and moment balances b)
    r(0) = 0, t(0) = e_z                             eq. (bcs wall)
    Fint(1) = -force t(1),  M(1) = 0                 eq. (bcs tip)

``force`` is the follower-force magnitude (the paper's F), or, with ``actuation`` =
:data:`DISTRIBUTED`, the density F of a compressive follower load along the tangent (units B/L^3,
no tip force): the external load -F t per unit length enters the force balance and the tip is free,

    Fint_s = (I - c t t).(r_t - u) + F t,     Fint(1) = 0,  M(1) = 0,

so the straight state carries Fint = -F (1 - s) e_z (tension -F (1 - s)).  ``G`` the amplitude of the imposed flow
u = G z e_x at the instant of the call (the paper's shear rate G for its steady shear; a(t) of a
problem's flows, :func:`fullmodel.setup.shear_amplitude`), ``c`` the drag anisotropy of the
resistive-force law (I - c t t), c in [0, 1) (a problem's default: ``fullmodel.setup``).  Which
problem is solved (its flows, actuation, drag law) the full model reads from a registered
``problem.problems.Problem`` through :mod:`fullmodel.setup`; this module is its discretisation.  Since
d(M.t)/ds = 0 and M(1) = 0, M.t = 0 and then d|t|^2/ds = 0: inextensibility holds wherever the
ODEs do.

Discretisation.  Chebyshev collocation at N + 1 nodes s_j (``collocation.nodes``; s_0 = 0 wall,
s_N = 1 tip).  Every field component is collocated at every node; for the r and t equations the
row at s_0 is replaced by the wall condition, for the Fint and M equations the row at s_N by the
tip condition.  The result is a square, quasi-linear DAE for the state vector u (length 12(N+1)):

    R(u, u_t; force, G, c) = 0,      R linear in u_t (only the Fint rows carry r_t),

and R is a polynomial of degree 3 in (u, u_t) jointly, so every function below also accepts
complex arrays (its holomorphic extension: no conjugation is used anywhere).

State layout (public, fixed).  ``u.reshape(12, N + 1)[k, j]`` is component k at node s_j with
k = 0, 1, 2: r_x, r_y, r_z;  3, 4, 5: t_x, t_y, t_z;  6, 7, 8: Fint_x, Fint_y, Fint_z;
9, 10, 11: M_x, M_y, M_z (``FIELDS`` lists the names).  The residual uses the same layout, row
block k being the equation whose derivative term is d(component k)/ds.

Public API
----------
``state_size(N)``                       -> 12 (N + 1)
``unpack(u)`` / ``pack(fields)``        (12, N+1) view of a state and back
``straight_state(N, force)``            the exact G = 0 steady state, eq. (base state)
``residual(u, ut, force, G, c)``        R, shape (12(N+1),)
``jacobian_u(u, ut, force, G, c)``      dR/du, dense (12(N+1), 12(N+1))
``jacobian_ut(u, c)``                   dR/du_t (the singular "mass" matrix; only Fint rows x r columns)
``jacobians(u, ut, force, G, c)``       (dR/du, dR/du_t)
``residual_dforce(u)``                  dR/dforce
``residual_dG(u, c)``                   dR/dG
``tip_position(u)``                     r(1), shape (3,)
``nodes(N)``                            the collocation nodes (re-exported)
``IN_PLANE``, ``OUT_OF_PLANE``          component indices even / odd under y -> -y
``block_indices(N, block)``             state indices of one symmetry block

Use at resolution N: a state is a flat float (or complex) array of length ``state_size(N)``; a
steady sheared state is ``fullmodel.steady.steady_state(N, force, G, c)``; an implicit Euler step
of length dt solves R(u1, (u1 - u0)/dt) = 0 by Newton with matrix ``J + B / dt`` where
``J, B = jacobians(u1, (u1 - u0) / dt, force, G, c)``.  The planar (xz) problem is the in-plane
block: keep the ``OUT_OF_PLANE`` components at zero and use the rows and columns
``block_indices(N, "in")``.  The tip position is ``tip_position(u)``.

Example (the straight state solves the problem at G = 0, up to the rounding of D s = 1):

>>> import numpy as np
>>> u = straight_state(16, force=30.0)
>>> bool(np.abs(residual(u, np.zeros_like(u), 30.0, 0.0, 0.5)).max() < 1e-12)
True
>>> tip_position(u).tolist()
[0.0, 0.0, 1.0]
"""
from __future__ import annotations

import numpy as np

from .collocation import diff_matrix, nodes

__all__ = [
    "FIELDS", "N_FIELDS", "IN_PLANE", "OUT_OF_PLANE", "state_size", "unpack", "pack",
    "straight_state", "residual", "jacobian_u", "jacobian_ut", "jacobians", "residual_dforce",
    "residual_dG", "tip_position", "nodes", "block_indices", "check_parameters",
    "range_error", "FORCE_MAX", "G_MAX_STEADY", "G_MAX_CONTINUATION", "TIP", "DISTRIBUTED",
    "ACTUATIONS", "check_actuation",
]

FIELDS = ("r_x", "r_y", "r_z", "t_x", "t_y", "t_z",
          "Fint_x", "Fint_y", "Fint_z", "M_x", "M_y", "M_z")
N_FIELDS = 12
_R, _T, _F, _M = slice(0, 3), slice(3, 6), slice(6, 9), slice(9, 12)
_X, _Z = 0, 2

#: the actuations the residual discretises (the kinds of ``problem.problems.Actuation``)
TIP = "tip-follower-force"
DISTRIBUTED = "distributed-follower-load"
ACTUATIONS = (TIP, DISTRIBUTED)


def check_actuation(actuation):
    """The actuation itself if it is one of :data:`ACTUATIONS`; else ValueError."""
    if actuation not in ACTUATIONS:
        raise ValueError(f"unknown actuation {actuation!r} (known: {', '.join(ACTUATIONS)})")
    return actuation

# y -> -y maps r, t, Fint (vectors) to (x, -y, z) and M (a pseudovector, M = t x t_s) to
# (-x, y, -z): a state in the xz plane has only the even components, and the linearisation about
# it does not couple even and odd perturbations.
IN_PLANE = (0, 2, 3, 5, 6, 8, 10)
OUT_OF_PLANE = (1, 4, 7, 9, 11)

# Levi-Civita symbol for the cross products (a x b)_i = eps_ijk a_j b_k
_EPS = np.zeros((3, 3, 3))
for _i, _j, _k in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
    _EPS[_i, _j, _k], _EPS[_i, _k, _j] = 1.0, -1.0


def check_parameters(force, G, c):
    """Validate (force, G, c): finite reals, c in [0, 1) (the drag I - c t t must stay positive)."""
    for name, v in (("force", force), ("G", G), ("c", c)):
        if not np.isfinite(v):
            raise ValueError(f"{name} must be finite (got {v})")
    if not 0.0 <= float(np.real(c)) < 1.0:
        raise ValueError(f"drag anisotropy c must lie in [0, 1) (got {c})")


# Inputs the discretised model resolves (measured with ``python -m fullmodel eigenvalues`` and
# ``thresholds``; the command line refuses anything outside, before computing):
#   force  |F| <= 1e4: at F = 1e4 (N = 160) and F = -1e4 the leading eigenvalues still agree
#          between N and 3N/4; at default N = 32 they do only up to |F| ~ 300 (the command then
#          says so and exits 1).  F = 1e300 leaves no finite, resolved eigenvalue at any N.
#   G      0 <= G <= 1e4 for one steady state (eigenvalues): resolved at N = 32 to 1e-4
#          relative at G = 1e4, unresolved at G = 1e5; 0 <= G <= 1e3 for the Hopf continuation
#          (thresholds, figures), which steps G by <= 0.5 from 0 (cost linear in G).
#   c      0 <= c < 1: the drag I - c t t must stay positive definite.
FORCE_MAX = 1e4
G_MAX_STEADY = 1e4
G_MAX_CONTINUATION = 1e3


def range_error(name, value, lo, hi, hi_open=False):
    """None if lo <= value <= hi (value < hi if ``hi_open``) and finite; else a one-line reason.

    >>> range_error("G", 2.0, 0, 1000) is None
    True
    >>> range_error("G", 1e300, 0, 1000)
    'G = 1e+300 is out of range (must be between 0 and 1000)'
    """
    v = float(value)
    inside = np.isfinite(v) and lo <= v and (v < hi if hi_open else v <= hi)
    if inside:
        return None
    bounds = f"between {lo:g} and {hi:g}" + (f", {hi:g} excluded" if hi_open else "")
    return f"{name} = {v:g} is out of range (must be {bounds})"


def state_size(N):
    """Length 12 (N + 1) of the discretised state at resolution N."""
    return N_FIELDS * (int(N) + 1)


def _n(u):
    size = np.shape(u)[-1]
    if size % N_FIELDS or size // N_FIELDS < 3:
        raise ValueError(f"state length {size} is not 12 (N + 1) with N >= 2")
    return size // N_FIELDS


def unpack(u):
    """View of the flat state u as an array (12, N + 1): components x nodes (layout above)."""
    return np.asarray(u).reshape(N_FIELDS, _n(u))


def pack(fields):
    """Flatten a (12, N + 1) array of nodal values into a state vector (inverse of :func:`unpack`)."""
    fields = np.asarray(fields)
    if fields.ndim != 2 or fields.shape[0] != N_FIELDS:
        raise ValueError("pack expects an array of shape (12, N + 1)")
    return fields.reshape(-1).copy()


def straight_state(N, force, actuation=TIP):
    """The vertical state r = s e_z, t = e_z, M = 0 and Fint = -force e_z (eq. (base state)), or
    Fint = -F (1 - s) e_z under the distributed load; exact at G = 0."""
    s = nodes(N)
    f = np.zeros((N_FIELDS, len(s)))
    f[2] = s
    f[5] = 1.0
    if check_actuation(actuation) == TIP:
        f[8] = -float(force)
    else:
        f[8] = -float(force) * (1.0 - s)
    return f.reshape(-1)


def tip_position(u):
    """Tip position r(1) (node s_N = 1), shape (3,)."""
    return unpack(u)[_R, -1].copy()


def block_indices(N, block):
    """Indices into the state (and residual) of one symmetry block: 'in' (xz plane) or 'out' (y).

    >>> block_indices(2, 'out')[:4].tolist()
    [3, 4, 5, 12]
    """
    comps = {"in": IN_PLANE, "out": OUT_OF_PLANE}[block]
    n = int(N) + 1
    return np.concatenate([np.arange(k * n, (k + 1) * n) for k in comps])


def _cross(a, b):
    return np.stack([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def _relative_velocity(f, ft, G):
    """w = r_t - u with the imposed flow u = G z e_x at this instant (eq. (force and moment
    balances a); G = a(t) of the problem's flows, fullmodel.setup.shear_amplitude)."""
    w = ft[_R].astype(np.result_type(f, ft, G))
    w[_X] = w[_X] - G * f[_Z]
    return w


def residual(u, ut, force, G, c, actuation=TIP):
    """R(u, u_t; force, G, c): the collocated system (module docstring), shape (12 (N + 1),).

    Interior rows: r_s - t, t_s - M x t, Fint_s - (I - c t t).(r_t - G z e_x), M_s - Fint x t.
    Replaced rows: r(0), t(0) - e_z at s_0;  Fint(1) + force t(1), M(1) at s_N.
    :data:`DISTRIBUTED`: the Fint rows Fint_s - (I - c t t).(r_t - G z e_x) - force t, tip Fint(1).
    """
    distributed = check_actuation(actuation) == DISTRIBUTED
    f = unpack(u)
    ft = unpack(ut)
    n = f.shape[1]
    D = diff_matrix(n - 1)
    r, t, Fi, M = f[_R], f[_T], f[_F], f[_M]
    w = _relative_velocity(f, ft, G)
    drag = w - c * t * (t * w).sum(0)           # (I - c t t).(r_t - u)
    out = np.empty(f.shape, dtype=np.result_type(f, ft, force, G, c))
    out[_R] = r @ D.T - t
    out[_T] = t @ D.T - _cross(M, t)
    out[_F] = Fi @ D.T - drag
    if distributed:
        out[_F] -= force * t
    out[_M] = M @ D.T - _cross(Fi, t)
    # boundary rows: wall at s_0 for r, t; tip at s_N for Fint, M
    out[_R, 0] = r[:, 0]
    out[_T, 0] = t[:, 0] - np.array([0.0, 0.0, 1.0])
    out[_F, -1] = Fi[:, -1] if distributed else Fi[:, -1] + force * t[:, -1]
    out[_M, -1] = M[:, -1]
    return out.reshape(-1)


def _assemble(P, n, with_D):
    """Dense matrix from pointwise coefficients P (12, 12, n) (+ D on every diagonal block)."""
    J = np.zeros((N_FIELDS, n, N_FIELDS, n), dtype=P.dtype)
    idx = np.arange(n)
    J[:, idx, :, idx] = np.moveaxis(P, 2, 0)
    if with_D:
        D = diff_matrix(n - 1)
        for k in range(N_FIELDS):
            J[k, :, k, :] += D
    return J


def jacobian_u(u, ut, force, G, c, actuation=TIP):
    """dR/du (dense, exact): the linearisation of :func:`residual` in the state at fixed u_t.

    Interior rows, pointwise in s (w = r_t - G z e_x, (a x b)_i = eps_ijk a_j b_k):
    r rows  d/dt = -I;  t rows  d/dM_j = -eps_ijk t_k,  d/dt_k = -eps_ijk M_j;
    Fint rows  d/dt_k = c (delta_ik (t.w) + t_i w_k),  d/dz = G (e_x - c t t_x);
    M rows  d/dFint_j = -eps_ijk t_k,  d/dt_k = -eps_ijk Fint_j;  plus D on every diagonal block.
    Boundary rows as in :func:`residual` (the Fint tip rows: d/dFint_i = 1, d/dt_i = force).
    :data:`DISTRIBUTED`: Fint rows d/dt_k gain -force delta_ik; the tip rows only d/dFint_i = 1.
    """
    distributed = check_actuation(actuation) == DISTRIBUTED
    f = unpack(u)
    ft = unpack(ut)
    n = f.shape[1]
    t, Fi, M = f[_T], f[_F], f[_M]
    w = _relative_velocity(f, ft, G)
    dtype = np.result_type(f, ft, force, G, c)
    P = np.zeros((N_FIELDS, N_FIELDS, n), dtype=dtype)
    eye3 = np.eye(3)
    # r rows: r_s - t
    P[_R, _T] = -eye3[:, :, None]
    # t rows: t_s - eps_ijk M_j t_k
    P[_T, _M] = -np.einsum("ijk,kn->ijn", _EPS, t)
    P[_T, _T] = -np.einsum("ijk,jn->ikn", _EPS, M)
    # Fint rows: Fint_s - w + c t (t.w), w = r_t - G z e_x
    tw = (t * w).sum(0)
    P[_F, _T] = c * (eye3[:, :, None] * tw + t[:, None, :] * w[None, :, :])
    P[_F, 2] = G * (eye3[:, _X][:, None] - c * t * t[_X])
    if distributed:
        P[_F, _T] -= force * eye3[:, :, None]
    # M rows: M_s - eps_ijk Fint_j t_k
    P[_M, _F] = -np.einsum("ijk,kn->ijn", _EPS, t)
    P[_M, _T] = -np.einsum("ijk,jn->ikn", _EPS, Fi)
    J = _assemble(P, n, True)
    # boundary rows
    for k in range(6):
        J[k, 0] = 0
        J[k, 0, k, 0] = 1
    for k in range(6, 12):
        J[k, -1] = 0
        J[k, -1, k, -1] = 1
    if not distributed:
        for i in range(3):
            J[6 + i, -1, 3 + i, -1] = force
    return J.reshape(N_FIELDS * n, N_FIELDS * n)


def jacobian_ut(u, c):
    """dR/du_t = -(I - c t t) on (Fint rows, r columns) at the interior nodes, zero elsewhere.

    It is singular (rank 3N at most): the DAE has only the drag as a time derivative.
    """
    f = unpack(u)
    n = f.shape[1]
    t = f[_T]
    P = np.zeros((N_FIELDS, N_FIELDS, n), dtype=np.result_type(f, c))
    P[_F, _R] = -(np.eye(3)[:, :, None] - c * t[:, None, :] * t[None, :, :])
    Mm = _assemble(P, n, False)
    Mm[6:9, -1] = 0  # tip rows of Fint are the boundary condition
    return Mm.reshape(N_FIELDS * n, N_FIELDS * n)


def jacobians(u, ut, force, G, c, actuation=TIP):
    """(dR/du, dR/du_t) at (u, u_t): the pair a Newton or BDF step needs."""
    return jacobian_u(u, ut, force, G, c, actuation), jacobian_ut(u, c)


def residual_dforce(u, actuation=TIP):
    """dR/dforce: t(1) in the Fint tip rows (eq. (bcs tip a)), zero elsewhere; under the
    distributed load -t in the interior Fint rows, zero in the tip rows."""
    f = unpack(u)
    out = np.zeros(f.shape, dtype=f.dtype)
    if check_actuation(actuation) == TIP:
        out[_F, -1] = f[_T, -1]
    else:
        out[_F] = -f[_T]
        out[_F, -1] = 0
    return out.reshape(-1)


def residual_dG(u, c):
    """dR/dG = (I - c t t).(z e_x) in the interior Fint rows (the shear drag per unit G)."""
    f = unpack(u)
    t = f[_T]
    z = f[_Z]
    out = np.zeros(f.shape, dtype=np.result_type(f, c))
    out[_F] = z * (np.eye(3)[:, _X][:, None] - c * t * t[_X])
    out[_F, -1] = 0
    return out.reshape(-1)
