"""Taylor coefficients of polynomial maps by a discrete Cauchy integral (exact up to rounding).

The discretised residual R(u, u_t) is a polynomial of degree 3 in the state and its Jacobians of
degree 2, so along a polynomial path u(h) = sum_k h^k u_k any of them is a polynomial p(h) of known
degree d.  Sampling p on M > d points of a circle, h_m = rho e^(2 pi i m / M),

    p_k = (1 / M) sum_m p(h_m) h_m^(-k),          k = 0..d,

is then exact (the discrete Fourier transform aliases p_k only with p_(k + M), which vanish):
derivatives of any order without a step-size error.  ``rho`` only balances rounding.

>>> import numpy as np
>>> c = taylor_coefficients(lambda h: (1 + 2 * h) ** 3, degree=3)
>>> np.round(np.real(c), 12).tolist()
[1.0, 6.0, 12.0, 8.0]
"""
from __future__ import annotations

import numpy as np

__all__ = ["taylor_coefficients"]


def taylor_coefficients(fun, degree, radius=1.0, points=None):
    """Coefficients p_0..p_degree of a polynomial map h -> fun(h) of degree <= ``degree``.

    ``fun`` must accept a complex scalar h and return an array (or scalar); ``points`` (default
    degree + 1) samples on the circle |h| = radius.  Returns an array of shape (degree + 1, ...).
    """
    M = int(points or degree + 1)
    if M <= degree:
        raise ValueError("need more sample points than the polynomial degree")
    h = radius * np.exp(2j * np.pi * np.arange(M) / M)
    vals = np.array([np.asarray(fun(hm)) for hm in h])
    k = np.arange(degree + 1)
    # p_k = mean_m vals_m h_m^-k
    weights = h[None, :] ** (-k[:, None]) / M
    return np.tensordot(weights, vals, axes=(1, 0))
