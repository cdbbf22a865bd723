"""Geometry of the tip ellipse traced by e^(i omega t) A + c.c. (Section 3.3, after Lindell).

For a horizontal complex vector A = (A_x, A_y): |A|^2 = A^* . A, A x A^* = -2 i (A_r x A_i) is
vertical, and the tip x(t) = 2 Re(A e^(i omega t)) traces an ellipse with

    semi-axes  sqrt(|A|^2 + |A x A^*|) +- sqrt(|A|^2 - |A x A^*|),   area 2 pi |A x A^*|,

major/minor axes along Re/Im of A / (A . A)^(1/2), and direction of travel given by
Im(A x A^*) by the right-hand rule (negative z component: clockwise seen from above the wall).
All functions accept arrays of shape (..., 2) (complex) and work elementwise.
"""
from __future__ import annotations

import numpy as np


def _A(A):
    A = np.asarray(A, dtype=complex)
    if A.shape[-1] != 2:
        raise ValueError(f"A must have last dimension 2 (A_x, A_y), got shape {A.shape}")
    return A


def norm2(A):
    """|A|^2 = |A_x|^2 + |A_y|^2."""
    A = _A(A)
    return np.sum(np.abs(A) ** 2, axis=-1)


def cross_z(A):
    """z component of A x A^* (purely imaginary: -2 i (A_r x A_i)_z).

    >>> complex(cross_z([1, 1j])).imag
    -2.0
    """
    A = _A(A)
    return A[..., 0] * np.conj(A[..., 1]) - A[..., 1] * np.conj(A[..., 0])


def dot(A):
    """A . A = A_x^2 + A_y^2 (no conjugation); zero for circular whirling."""
    A = _A(A)
    return A[..., 0] ** 2 + A[..., 1] ** 2


def semi_axes(A):
    """(a, b): semi-major and semi-minor axes of the tip ellipse, eq. of Section 3.3.

    >>> a, b = semi_axes([1, 1j])       # circular whirling: radius sqrt(2)|A| = 2
    >>> print(round(float(a), 12), round(float(b), 12))
    2.0 2.0
    >>> a, b = semi_axes([1, 0])        # beating: a line of length 4|A|
    >>> print(round(float(a), 12), round(float(b), 12))
    2.0 0.0
    """
    n2, c = norm2(A), np.abs(cross_z(A))
    p = np.sqrt(n2 + c)
    m = np.sqrt(np.maximum(n2 - c, 0.0))
    return p + m, p - m


def area(A):
    """Area of the tip ellipse, 2 pi |A x A^*|."""
    return 2 * np.pi * np.abs(cross_z(A))


def eccentricity(A):
    """sqrt(1 - (b/a)^2): 1 for beating, 0 for circular whirling.

    Evaluated as e^2 = (a^2 - b^2)/a^2 = 4 |A . A| / a^2, using |A . A|^2 = |A|^4 - |A x A^*|^2,
    which has no cancellation near e = 0.

    >>> print(round(float(eccentricity([1, 0.5j])), 12))
    0.866025403784
    """
    a, _ = semi_axes(A)
    with np.errstate(invalid="ignore", divide="ignore"):
        e2 = 4 * np.abs(dot(A)) / a ** 2
    return np.sqrt(np.clip(e2, 0.0, 1.0))


def major_axis(A):
    """Unit vector (real, shape (..., 2)) along the major axis: Re of A / (A . A)^(1/2).

    Undefined for circular whirling (A . A = 0); returned as NaN there.
    """
    A = _A(A)
    d = dot(A)
    with np.errstate(invalid="ignore", divide="ignore"):
        u = np.real(A / np.sqrt(d)[..., None])
        u = u / np.linalg.norm(u, axis=-1)[..., None]
    return u


def major_axis_angle(A):
    """Angle (radians, in [0, pi)) from the longitudinal direction e_x to the major axis.

    >>> print(round(float(np.degrees(major_axis_angle([0, 1]))), 9))   # transverse beating
    90.0
    """
    u = major_axis(A)
    return np.mod(np.arctan2(u[..., 1], u[..., 0]), np.pi)


def direction(A):
    """+1 counter-clockwise, -1 clockwise (seen from above the wall), 0 beating: sign Im(A x A^*)_z.

    >>> int(direction([1, 1j])), int(direction([1, -1j]))     # plus sign in eq. (whirling free): clockwise
    (-1, 1)
    """
    return np.sign(np.imag(cross_z(A)))
