"""Chebyshev collocation on the arclength interval s in [0, 1].

The nodes are the Chebyshev extreme points mapped to [0, 1],

    s_j = (1 - cos(pi j / N)) / 2,   j = 0, ..., N,

so s_0 = 0 is the clamped end (eq. (bcs wall)) and s_N = 1 the tip (eq. (bcs tip)).  A field is
represented by its N + 1 nodal values; d/ds acts as the dense matrix :func:`diff_matrix`, exact for
polynomials of degree <= N, so smooth (here: entire) fields converge spectrally.

>>> import numpy as np
>>> s = nodes(8)
>>> float(s[0]), float(s[-1])
(0.0, 1.0)
>>> bool(np.allclose(diff_matrix(8) @ s**3, 3 * s**2))
True
"""
from __future__ import annotations

import functools

import numpy as np

__all__ = ["nodes", "diff_matrix", "quadrature_weights", "interpolate"]


def _check_N(N):
    N = int(N)
    if N < 2:
        raise ValueError(f"collocation needs N >= 2 (got {N})")
    return N


@functools.lru_cache(maxsize=64)
def _nodes(N):
    j = np.arange(N + 1)
    # sin form of (1 - cos(pi j/N))/2 = sin^2(pi j / 2N): no cancellation near s = 0
    s = np.sin(np.pi * j / (2 * N)) ** 2
    s.setflags(write=False)
    return s


def nodes(N):
    """Chebyshev extreme points s_j = sin^2(pi j / 2N) = (1 - cos(pi j/N))/2 on [0, 1], j = 0..N."""
    return _nodes(_check_N(N))


def _bary_weights(N):
    """Barycentric weights of the Chebyshev extreme points: (-1)^j, halved at both ends."""
    w = (-1.0) ** np.arange(N + 1)
    w[0] *= 0.5
    w[-1] *= 0.5
    return w


@functools.lru_cache(maxsize=64)
def _diff_matrix(N):
    s = _nodes(N)
    w = _bary_weights(N)
    ds = s[:, None] - s[None, :]
    np.fill_diagonal(ds, 1.0)
    D = (w[None, :] / w[:, None]) / ds
    np.fill_diagonal(D, 0.0)
    # negative-sum trick: rows annihilate constants exactly, which keeps rounding at O(N^2 eps)
    np.fill_diagonal(D, -D.sum(axis=1))
    D.setflags(write=False)
    return D


def diff_matrix(N):
    """The (N+1) x (N+1) matrix D with (D f)_i = f'(s_i) for every polynomial f of degree <= N.

    Barycentric form D_ij = (w_j / w_i) / (s_i - s_j) (i != j), diagonal from D 1 = 0.
    """
    return _diff_matrix(_check_N(N))


@functools.lru_cache(maxsize=64)
def _quadrature_weights(N):
    # Clenshaw-Curtis weights on [-1, 1] (Trefethen, Spectral Methods in MATLAB, clencurt), halved
    theta = np.pi * np.arange(N + 1) / N
    w = np.zeros(N + 1)
    v = np.ones(N - 1)
    inner = slice(1, N)
    if N % 2 == 0:
        w[0] = w[N] = 1.0 / (N**2 - 1)
        for k in range(1, N // 2):
            v -= 2 * np.cos(2 * k * theta[inner]) / (4 * k**2 - 1)
        v -= np.cos(N * theta[inner]) / (N**2 - 1)
    else:
        w[0] = w[N] = 1.0 / N**2
        for k in range(1, (N - 1) // 2 + 1):
            v -= 2 * np.cos(2 * k * theta[inner]) / (4 * k**2 - 1)
    w[inner] = 2 * v / N
    w = w / 2  # [-1, 1] -> [0, 1]
    w.setflags(write=False)
    return w


def quadrature_weights(N):
    """Clenshaw-Curtis weights q_j with sum_j q_j f(s_j) = int_0^1 f ds for polynomials of degree <= N.

    >>> round(float(quadrature_weights(6) @ nodes(6)**4), 15)
    0.2
    """
    return _quadrature_weights(_check_N(N))


def interpolate(values, x):
    """Evaluate at points x in [0, 1] the degree-N interpolant of nodal values (barycentric formula).

    ``values`` has the nodes on its last axis.

    >>> import numpy as np
    >>> round(float(interpolate(nodes(5)**2, np.array([0.5]))[0]), 14)
    0.25
    """
    values = np.asarray(values)
    N = values.shape[-1] - 1
    s = nodes(N)
    w = _bary_weights(N)
    x = np.atleast_1d(np.asarray(x, dtype=float))
    diff = x[:, None] - s[None, :]
    exact = diff == 0
    diff[exact] = 1.0
    k = w[None, :] / diff
    out = (values[..., None, :] * k).sum(-1) / k.sum(-1)
    rows, cols = np.nonzero(exact)
    for r_, c_ in zip(rows, cols):
        out[..., r_] = values[..., c_]
    return out
