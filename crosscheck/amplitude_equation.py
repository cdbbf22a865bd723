"""High-precision reference solutions of eq. (amplitude shear) by Taylor series (mpmath).

An independent route to trajectories for checking the compiled kernel: the complex equation is
transcribed here by hand (not read from the derivation's JSON),

    dA/dt = alpha A* (A.A) + beta A (A*.A) + (gamma dF - xi_par G^2) e_x e_x.A
            + (gamma dF - xi_perp G^2) e_y e_y.A,                       eq. (amplitude shear)

and integrated by its Taylor series, whose coefficients follow from Cauchy products because the
right-hand side is a cubic polynomial in A and A*. For real t the series of A* has the conjugate
coefficients. The step is chosen from the estimated radius of convergence so that the truncated
tail is below 10^-(dps + 5); coefficient recursions are exact, so the only errors are that tail
and rounding at the working precision.
"""
from __future__ import annotations

import mpmath as mp


def _taylor_coefficients(X0, Y0, c, order):
    """Taylor coefficients (X_k, Y_k), k = 0..order, of the solution through (X0, Y0) at t0.

    ``c`` = (alpha, beta, cx, cy) with cx = gamma dF - xi_par G^2, cy = gamma dF - xi_perp G^2.
    """
    alpha, beta, cx, cy = c
    X, Y, Xc, Yc = [X0], [Y0], [mp.conj(X0)], [mp.conj(Y0)]
    S, Nn = [], []
    for k in range(order):
        S.append(mp.fsum(X[j] * X[k - j] + Y[j] * Y[k - j] for j in range(k + 1)))
        Nn.append(mp.fsum(Xc[j] * X[k - j] + Yc[j] * Y[k - j] for j in range(k + 1)))
        P = mp.fsum(Xc[j] * S[k - j] for j in range(k + 1))
        Q = mp.fsum(X[j] * Nn[k - j] for j in range(k + 1))
        Pv = mp.fsum(Yc[j] * S[k - j] for j in range(k + 1))
        Qv = mp.fsum(Y[j] * Nn[k - j] for j in range(k + 1))
        X.append((alpha * P + beta * Q + cx * X[k]) / (k + 1))
        Y.append((alpha * Pv + beta * Qv + cy * Y[k]) / (k + 1))
        Xc.append(mp.conj(X[-1]))
        Yc.append(mp.conj(Y[-1]))
    return X, Y


def _horner(coef, s):
    acc = mp.mpc(0)
    for a in reversed(coef):
        acc = acc * s + a
    return acc


def trajectory(A0, coefficients, dF, G, t_eval, dps=30, order=40):
    """A(t) = (A_x, A_y) at the sorted times ``t_eval`` (from t = 0) as mpmath complex numbers.

    ``coefficients``: mapping with complex alpha, beta, gamma, xi_par, xi_perp (strings or numbers,
    converted at the working precision). Working precision dps + 10 digits.

    >>> c = dict(alpha=-1, beta=0, gamma=1, xi_par=0, xi_perp=0)
    >>> # planar logistic case: dA/dt = A - |A|^2 A has |A|^2 = 1 / (1 + 3 e^(-2t)) from |A(0)| = 1/2
    >>> (ax, ay), = trajectory((0.5, 0), c, dF=1, G=0, t_eval=[1])
    >>> mp.nstr(abs(ax)**2 - 1 / (1 + 3 * mp.exp(-2)), 5)
    '0.0'
    """
    with mp.workdps(dps + 10):
        tol = mp.mpf(10) ** (-(dps + 5))
        cf = {k: mp.mpc(v) if not isinstance(v, str) else mp.mpc(mp.mpmathify(v))
              for k, v in coefficients.items()}
        dF, G = mp.mpf(dF), mp.mpf(G)
        c = (cf["alpha"], cf["beta"], cf["gamma"] * dF - cf["xi_par"] * G**2,
             cf["gamma"] * dF - cf["xi_perp"] * G**2)
        X, Y = mp.mpc(A0[0]), mp.mpc(A0[1])
        t = mp.mpf(0)
        out = []
        te = [mp.mpf(v) for v in t_eval]
        i = 0
        while i < len(te) and te[i] <= t:
            out.append((X, Y))
            i += 1
        while i < len(te):
            cX, cY = _taylor_coefficients(X, Y, c, order)
            scale = mp.sqrt(abs(X) ** 2 + abs(Y) ** 2) or mp.mpf(1)
            # radius of convergence from the last two coefficients (Jorba & Zou's rule)
            rho = min((scale / mp.sqrt(abs(cX[k]) ** 2 + abs(cY[k]) ** 2)) ** (mp.mpf(1) / k)
                      if (cX[k] != 0 or cY[k] != 0) else mp.inf for k in (order - 1, order))
            h = rho * tol ** (mp.mpf(1) / order) / 2
            t_next = t + h
            while i < len(te) and te[i] <= t_next:
                s = te[i] - t
                out.append((_horner(cX, s), _horner(cY, s)))
                i += 1
            X, Y, t = _horner(cX, h), _horner(cY, h), t_next
        return out
