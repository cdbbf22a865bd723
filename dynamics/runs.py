"""Initial-value runs of eq. (amplitude shear) with the compiled kernel, and attractor classification.

The kernel (``codegen.kernel.Kernel``, docs/ARCHITECTURE.md) integrates y = (Re A_x, Im A_x,
Re A_y, Im A_y) with parameters p = (alpha_r, ..., xi_perp_i, dF, G).  A run is continued in
chunks until the state is quasi-steady (dA/dt = i nu A for some real nu, or A = 0) and is then
classified by phase-independent invariants of the tip ellipse (Section 3.3):

  |A| = 0                          steady deflection
  A x A^* = 0  (a line)            beating: longitudinal (A_y = 0), transverse (A_x = 0), other
  A . A = 0    (a circle)          circular whirling
  otherwise                        elliptical whirling
  sign of Im(A x A^*)_z            clockwise / counter-clockwise (seen from above the wall)
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import ellipse
from . import states as st


def default_kernel(scene="full"):
    """The compiled kernel of codegen (built on first use)."""
    from codegen.kernel import Kernel
    return Kernel(scene)


def _final(result):
    """Last state of a kernel ``integrate`` result (a Trajectory's ``y_final``)."""
    y = getattr(result, "y_final", None)
    if y is None:
        y = np.asarray(result.y)[-1]
    return np.asarray(y, dtype=float)


# ---------------------------------------------------------------------------------------------
# classification
# ---------------------------------------------------------------------------------------------
@dataclass
class Attractor:
    """The state a run settled on: its name, amplitude A, frequency correction nu, and how
    quasi-steady it is (``residual``, ``converged``)."""
    name: str
    A: np.ndarray
    nu: float
    residual: float     # |dA/dt - i nu A| relative to the rate scale times |A|
    converged: bool

    def as_dict(self):
        return {"attractor": self.name, "A": [[z.real, z.imag] for z in self.A], "nu": self.nu,
                "residual": self.residual, "converged": self.converged}


def scales(c, dF, G):
    """(rate, amplitude) scales of the problem: r0 = |gamma dF| + |xi_par| G^2 + |xi_perp| G^2,
    a0 = sqrt(r0 / |alpha + beta|)."""
    r0 = abs(complex(c.gamma) * dF) + (abs(complex(c.xi_par)) + abs(complex(c.xi_perp))) * G * G
    if not r0 > 0:
        # at dF = G = 0 the equation is purely cubic: perturbations decay only algebraically, so
        # there is no time scale on which a run could be judged settled
        raise ValueError("dF = G = 0: no linear rate sets a time scale for a run (pick dF or G != 0)")
    return r0, np.sqrt(r0 / abs(complex(c.alpha) + complex(c.beta)))


def classify(A, dF, G, c, tol=1e-6, shape_tol=1e-4):
    """Name the state A reached by a run at (dF, G); ``converged`` if it is quasi-steady to ``tol``."""
    A = np.asarray(A, dtype=complex)
    r0, a0 = scales(c, dF, G)
    n = float(np.sqrt(ellipse.norm2(A)))
    if n <= tol * a0:
        return Attractor("steady deflection", A, 0.0, n / a0, True)
    r = st.rhs(A, dF, G, c)
    nu = float(np.imag(np.vdot(A, r)) / n ** 2)
    res = float(np.linalg.norm(r - 1j * nu * A) / (r0 * n))
    conv = res <= tol
    cross = abs(ellipse.cross_z(A)) / n ** 2
    if cross <= shape_tol:
        if abs(A[1]) <= shape_tol * n:
            name = "longitudinal beating"
        elif abs(A[0]) <= shape_tol * n:
            name = "transverse beating"
        else:
            name = "beating"
        return Attractor(name, A, nu, res, conv)
    turn = "clockwise" if ellipse.direction(A) < 0 else "counter-clockwise"
    shape = "circular" if abs(ellipse.dot(A)) / n ** 2 <= shape_tol else "elliptical"
    return Attractor(f"{turn} {shape} whirling", A, nu, res, conv)


# ---------------------------------------------------------------------------------------------
# runs
# ---------------------------------------------------------------------------------------------
def run(c, A0, dF, G, *, kernel=None, t_chunk=None, t_max=None, rtol=1e-10, atol=1e-14,
        tol=1e-6):
    """Integrate from A0 at (dF, G) until the state is quasi-steady (or ``t_max``); classify it.

    Time is measured in units of the slow rate scale 1/r0 (:func:`scales`): by default chunks of
    50/r0 up to 5000/r0.  Returns (:class:`Attractor`, elapsed time).
    """
    kernel = default_kernel() if kernel is None else kernel
    r0, a0 = scales(c, dF, G)
    t_chunk = 50.0 / r0 if t_chunk is None else t_chunk
    t_max = 5000.0 / r0 if t_max is None else t_max
    p = c.params(dF, G)
    y = st.to_real(np.asarray(A0, dtype=complex))
    t = 0.0
    while True:
        y = _final(kernel.integrate(y, t_chunk, p, rtol, atol * a0))
        t += t_chunk
        att = classify(st.to_complex(y), dF, G, c, tol=tol)
        if att.converged or t >= t_max:
            return att, t


def sweep(c, A0, dF, G_values, *, kernel=None, t_end=None, rtol=1e-10, atol=1e-14, tol=1e-6):
    """Runs from the same A0 at fixed dF for each G (one ``integrate_batch`` call); a list of
    :class:`Attractor`.  ``t_end`` defaults to 2000 / (smallest rate scale)."""
    kernel = default_kernel() if kernel is None else kernel
    G_values = np.asarray(G_values, dtype=float)
    sc = [scales(c, dF, G) for G in G_values]
    t_end = 2000.0 / min(r for r, _ in sc) if t_end is None else t_end
    P = np.array([c.params(dF, G) for G in G_values])
    Y0 = np.tile(st.to_real(np.asarray(A0, dtype=complex)), (len(G_values), 1))
    res = kernel.integrate_batch(Y0, P, t_end, rtol, atol * min(a for _, a in sc))
    if np.any(res.status < 0):
        raise RuntimeError(f"integration failed for G = {G_values[res.status < 0]}")
    return [classify(st.to_complex(y), dF, G, c, tol=tol) for y, G in zip(res.y, G_values)]
