"""The ladder of observables: the full model's against the amplitude equation's, order by order, and the slopes of the errors.

The amplitude equation of order n (order 1: eq. (amplitude shear), the paper's O(eps^3/2)
secularity condition) leaves a relative error O(dF^n) in an observable of a periodic state and
O(G^(2n)) in a Hopf curve measured against F - Fc (dF ~ eps^2, G ~ eps).  This module measures it:

* the full model's observables, each with its own error estimate (``fullmodel.periodic.
  orbit_report``: the orbit at (N, n_t) against (N + 4, n_t + 8), raised until they agree), on a
  ladder of dF: at G = 0 circular whirling's tip-orbit radius and nu, planar beating's max |x_tip|
  and nu; at one G > 0 elliptical whirling's first-harmonic tip-ellipse semi-axes and nu; and the
  exact Hopf curves F_par(G), F_perp(G) (``fullmodel.thresholds.hopf_curve``) on a ladder of G, at
  N and N_check (the error estimate is the difference of F - Fc between them, Fc each one's own);
* the amplitude equation's predictions of the same numbers (:func:`prediction`, keyed by order);
* relative errors |pred - full| / |full| (Hopf curves: |dF_pred - (F - Fc)| / (F - Fc)) and the
  least-squares slope of log error against log dF (log G for the Hopf curves) over the rows whose
  full-model error estimate is below :data:`RESOLVED` of the error measured (:func:`slope`).

The frequency is compared through its shift nu = Omega - omega (Omega the angular frequency of
the tip orbit, omega the Hopf frequency, each side its own): Omega's relative error is nu's
times nu / omega, and nu is what the amplitude equation predicts.
"""
from __future__ import annotations

import math
import time
from functools import lru_cache
from pathlib import Path

import numpy as np

from . import predict

ROOT = Path(__file__).resolve().parent.parent
#: the coefficients each order of the amplitude equation is evaluated with (order 2: written by
#: the order-2 derivation, the layout of generated/coefficients.json plus its new coefficients)
COEFFICIENTS = {1: Path("generated") / "coefficients.json",
                2: Path("generated") / "coefficients_order2.json"}
ORDERS = (1, 2)

#: ladder -> the full model's orbit kind on it (``fullmodel.periodic.KINDS``); the elliptical
#: ladders: at fixed G (:data:`G_ELLIPTICAL`), and at fixed lambda = dF / G^2 (:data:`LAMBDA`),
#: where dF and G^2 shrink together as the expansion's eps^2 does (Sec. 4.2's factorisation)
LADDERS = {"whirling": "whirling", "beating": "beating", "elliptical": "elliptical",
           "elliptical_lambda": "elliptical"}
#: observable -> (its ladder, its key in orbit_report's observables or "nu", the key of the
#: predicted tip ellipse (validation.predict.ellipse) or "nu", what it is)
OBSERVABLES = {
    "whirling_radius": ("whirling", "radius_mean", "semi_major",
                        "circular whirling (G = 0): radius of the tip orbit"),
    "whirling_nu": ("whirling", "nu", "nu",
                    "circular whirling (G = 0): nu = Omega - omega"),
    "beating_max_abs_x": ("beating", "max_abs_x", "semi_major",
                          "planar beating (G = 0, xz plane): max |x_tip| over the period"),
    "beating_nu": ("beating", "nu", "nu", "planar beating (G = 0): nu = Omega - omega"),
    "elliptical_semi_major": ("elliptical", "semi_major", "semi_major",
                              "elliptical whirling (G > 0): semi-major axis of the tip ellipse "
                              "(first harmonic)"),
    "elliptical_semi_minor": ("elliptical", "semi_minor", "semi_minor",
                              "elliptical whirling (G > 0): semi-minor axis of the tip ellipse "
                              "(first harmonic)"),
    "elliptical_nu": ("elliptical", "nu", "nu", "elliptical whirling (G > 0): nu = Omega - omega"),
    "elliptical_lambda_semi_major": ("elliptical_lambda", "semi_major", "semi_major",
                                     "elliptical whirling at fixed dF / G^2: semi-major axis"),
    "elliptical_lambda_semi_minor": ("elliptical_lambda", "semi_minor", "semi_minor",
                                     "elliptical whirling at fixed dF / G^2: semi-minor axis"),
    "elliptical_lambda_nu": ("elliptical_lambda", "nu", "nu",
                             "elliptical whirling at fixed dF / G^2: nu = Omega - omega"),
}
#: Hopf curve -> (block of the pencil, what it is)
HOPF = {"hopf_par": ("in", "in-plane Hopf curve: F_par(G) - Fc"),
        "hopf_perp": ("out", "out-of-plane Hopf curve: F_perp(G) - Fc")}
#: the slopes each order should show: against dF for the observables, against G for the curves
EXPECTED = {1: {"dF": 1, "G": 2}, 2: {"dF": 2, "G": 4}}

DF_LADDER = (0.025, 0.05, 0.1, 0.2, 0.4, 0.8)
#: G of the elliptical-whirling ladder: the pipeline's dF_W = 0.0069 G^2 lies below the smallest dF
G_ELLIPTICAL = 1.5
#: dF / G^2 of the second elliptical ladder: 7 times the pipeline's dF_W / G^2 (G from 0.7 to 4)
LAMBDA = 0.05
G_LADDER = (0.5, 0.707, 1.0, 1.414, 2.0, 2.828, 4.0, 5.657, 8.0, 11.31, 16.0)
#: a row enters a slope fit only if the full model's error estimate is below this fraction of
#: the error measured (otherwise the error of the full model, not of the prediction, is fitted)
RESOLVED = 0.01


class OrderUnavailable(LookupError):
    """The amplitude equation of that order cannot predict yet (the message says what is
    missing)."""


# ------------------------------------------------------------------------------ predictions

@lru_cache(maxsize=None)
def _coefficients(order):
    if order == 1:
        return predict.load(ROOT / COEFFICIENTS[order])
    from dynamics import order2
    return order2.load(ROOT / COEFFICIENTS[order])


def order_available(order) -> str | None:
    """None if the amplitude equation of ``order`` predicts here, else why not (one line)."""
    if order == 1:
        return None
    if order not in ORDERS:
        return f"order {order}: only orders {', '.join(map(str, ORDERS))} are known"
    path = COEFFICIENTS[order]
    if not (ROOT / path).exists():
        return (f"order {order}: {path.as_posix()} is missing (the order-{order} coefficients "
                f"the derivation writes: python -m derivation derive --order {order}, python -m "
                f"numerics coefficients --order {order})")
    return None


_STATES: dict = {}


def _ae_state(c, kind, dF, G):
    # one solve per (coefficients, kind, dF, G): an orbit's radius and nu are read from it (the
    # coefficients are kept beside the state, so the id in the key cannot be reused)
    from .orbits import ae_state
    key = (id(c), kind, dF, G)
    if key not in _STATES or _STATES[key][0] is not c:
        _STATES[key] = (c, ae_state(c, kind, dF, G))
    return _STATES[key][1]


def prediction(order: int, observable: str, dF: float, G: float, c=None) -> float:
    """The amplitude equation's value of ``observable`` (:data:`OBSERVABLES`, :data:`HOPF`) at
    (dF, G), at the given order of the expansion.

    Order 1: the state of eq. (amplitude shear) (``validation.orbits.ae_state``: the states of
    ``dynamics.states.states_at``) and its tip reconstruction X_tip = A e^(i omega t) + c.c.
    (``validation.predict.ellipse``: radius sqrt(2)|A| of a circle, 2|A_x| for beating); nu of
    the state; the Hopf curves dF = (Re xi / Re gamma) G^2 (eq. (thresholds),
    ``dynamics.closed_forms``; dF is not used).  ``c``: order-1 coefficients (default
    generated/coefficients.json).  Order 2 (:func:`_prediction2`, ``dynamics.order2``): the
    corrected equation's states and tip orbit, the Hopf curves to O(G^4); ``c`` then an
    ``dynamics.order2.Order2`` (default generated/coefficients_order2.json).  An order whose
    coefficients are missing: :class:`OrderUnavailable` naming what is missing.

    >>> round(prediction(1, "hopf_par", 0.0, 2.0) / prediction(1, "hopf_par", 0.0, 1.0), 12)
    4.0
    """
    why = order_available(order)
    if why is not None:
        raise OrderUnavailable(why)
    if order == 2:
        return _prediction2(observable, dF, G, _coefficients(2) if c is None else c)
    c = _coefficients(1) if c is None else c
    if observable in HOPF:
        from dynamics import closed_forms as cf
        k = cf.dF_par(c) if HOPF[observable][0] == "in" else cf.dF_perp(c)
        return float(k) * float(G) ** 2
    if observable not in OBSERVABLES:
        raise KeyError(f"unknown observable {observable!r} (one of "
                       f"{', '.join(list(OBSERVABLES) + list(HOPF))})")
    from .orbits import AE_STATE
    ladder, _, key, _ = OBSERVABLES[observable]
    kind = LADDERS[ladder]
    s = _ae_state(c, kind, float(dF), float(G))
    if s is None:
        raise ValueError(f"the amplitude equation has no {AE_STATE[kind]} at dF = {dF:g}, "
                         f"G = {G:g}")
    return float(s.nu) if key == "nu" else float(predict.ellipse(s.A)[key])


def _ae_state2(o, kind, dF, G, sense=1):
    from dynamics import order2
    from .orbits import AE_STATE
    key = ("order2", id(o), kind, dF, G)
    if key not in _STATES or _STATES[key][0] is not o:
        want, found = AE_STATE[kind], None
        for s in order2.states_at(o, dF, G):
            if want in ("circular whirling", "elliptical whirling"):
                if want in s.name and s.name.startswith("clockwise" if sense >= 0 else "counter"):
                    found = s
                    break
            elif s.name == want or (want == "beating" and s.name.endswith("beating")):
                found = s
                break
        _STATES[key] = (o, found)
    return _STATES[key][1]


def _prediction2(observable, dF, G, o):
    """Order 2 (``dynamics.order2``): the Hopf curves dF = a G^2 + b G^4; the states of the
    corrected equation, their tip orbit to O(eps^3/2) (radius_mean of circular whirling, max
    |x_tip| of beating: fundamental plus harmonics 0, 2, 3) or their first-harmonic ellipse
    (the elliptical semi-axes, exactly those of A by the order-2 normalisation); nu."""
    from dynamics import order2
    if observable in HOPF:
        a, b = order2.hopf_series(o, "par" if HOPF[observable][0] == "in" else "perp")
        g2 = float(G) ** 2
        return float(a * g2 + b * g2 * g2)
    if observable not in OBSERVABLES:
        raise KeyError(f"unknown observable {observable!r}")
    from .orbits import AE_STATE
    ladder, fm_key, key, _ = OBSERVABLES[observable]
    kind = LADDERS[ladder]
    s = _ae_state2(o, kind, float(dF), float(G))
    if s is None:
        raise ValueError(f"the corrected equation has no {AE_STATE[kind]} at dF = {dF:g}, "
                         f"G = {G:g}")
    if key == "nu":
        return float(s.nu)
    if fm_key == "radius_mean":
        return order2.tip_orbit(o, s.A, float(dF), float(G))["radius_mean"]
    if fm_key == "max_abs_x":
        return float(order2._max_abs_x(o, s.A, float(dF), float(G)))
    return float(predict.ellipse(s.A)[key])


# ------------------------------------------------------------------------------ numbers

def _sig(x, digits):
    if x is None or not math.isfinite(x):
        return None
    return 0.0 if x == 0 else float(f"{x:.{digits - 1}e}")


def rounded(value, error):
    """(value rounded to the decade of its error estimate plus one guard digit, the number of
    significant digits that error leaves right)."""
    if error is None or not math.isfinite(error) or value == 0:
        return _sig(value, 3), None
    if error <= 0:
        error = abs(value) * 2.0 ** -52
    right = max(0, int(math.floor(math.log10(abs(value)))) - int(math.floor(math.log10(error))))
    return _sig(value, max(1, right + 1)), right


def slope(x, err, used=None) -> dict:
    """Least-squares fit log err = p log x + log C over the rows ``used`` (default all).

    Returns {"p", "p_stderr" (the fit's standard error, 0 for two points), "C", "range" [min x,
    max x] of the fitted rows, "points", "local" (slopes between consecutive fitted rows)}.

    >>> s = slope([0.1, 0.2, 0.4], [3e-3, 1.2e-2, 4.8e-2])
    >>> round(s["p"], 12), round(s["C"], 12), s["range"]
    (2.0, 0.3, [0.1, 0.4])
    """
    x, err = np.asarray(x, float), np.asarray(err, float)
    use = np.ones(len(x), bool) if used is None else np.asarray(used, bool)
    use &= np.isfinite(err) & (err > 0) & (x > 0)
    xs, es = x[use], err[use]
    if len(xs) < 2:
        return {"p": None, "p_stderr": None, "C": None, "range": None, "points": int(len(xs)),
                "local": []}
    lx, le = np.log(xs), np.log(es)
    A = np.stack([lx, np.ones_like(lx)], axis=1)
    (p, logC), *_ = np.linalg.lstsq(A, le, rcond=None)
    stderr = 0.0
    if len(xs) > 2:
        res = le - A @ np.array([p, logC])
        cov = np.linalg.inv(A.T @ A) * float(res @ res) / (len(xs) - 2)
        stderr = float(math.sqrt(max(cov[0, 0], 0.0)))
    local = [float((le[i + 1] - le[i]) / (lx[i + 1] - lx[i])) for i in range(len(xs) - 1)]
    return {"p": float(p), "p_stderr": stderr, "C": float(math.exp(logC)),
            "range": [float(xs.min()), float(xs.max())], "points": int(len(xs)), "local": local}


# ------------------------------------------------------------------------------ full model

def _progress(progress, text):
    if progress is not None:
        progress(text)


def full_model_orbits(dFs=DF_LADDER, G=G_ELLIPTICAL, lam=LAMBDA, N=24, n_t=16, c=0.5,
                      progress=None):
    """The full model's observables on the dF ladder (module docstring), each
    {"value", "error", "digits", ...} from ``fullmodel.periodic.orbit_report``; per orbit its
    resolution (the ladder of N, n_t), stability verdicts and CPU time."""
    from fullmodel.periodic import orbit_report
    out = []
    G_of = {"whirling": lambda dF: 0.0, "beating": lambda dF: 0.0,
            "elliptical": lambda dF: float(G),
            "elliptical_lambda": lambda dF: math.sqrt(dF / lam)}
    for ladder, kind in LADDERS.items():
        for dF in dFs:
            g = G_of[ladder](dF)
            t0 = time.process_time()
            r = orbit_report(kind, float(dF), g, N=N, n_t=n_t, c=c)
            cpu = time.process_time() - t0
            obs = {}
            for name, (k, key, _, _) in OBSERVABLES.items():
                if k != ladder:
                    continue
                v, e = ((r["nu"], r["nu_error"]) if key == "nu" else
                        (r["observables"][key], r["errors"][key]))
                obs[name] = {"value": float(v), "error": float(e)}
            res = r["resolution"]
            out.append({"ladder": ladder, "kind": kind, "dF": float(dF), "G": g,
                        "observables": obs,
                        "Omega": float(r["observables"]["frequency"]),
                        "omega": float(r["full_model"]["omega"]),
                        "resolution": {"N": res["N"], "n_t": res["n_t"], "N_check": res["N_check"],
                                       "n_t_check": res["n_t_check"],
                                       "converged": bool(res["converged"]),
                                       "relative_difference": _sig(
                                           res["ladder"][-1]["relative_difference"], 2)},
                        "stability": r["stability"], "stability_in_plane": r["stability_in_plane"],
                        "cpu_s": round(cpu, 2)})
            _progress(progress, f"{kind} at dF = {dF:g}, G = {g:g}: {r['stability']}, "
                      f"N = {res['N']} / {res['N_check']}, {cpu:.1f} s CPU")
    return out


def full_model_hopf(Gs=G_LADDER, N=40, N_check=32, c=0.5, progress=None):
    """F_block(G) - Fc on the G ladder at N and N_check (each with its own Fc), the error
    estimate their difference; whether the crossing eigenvalue is the block's leading one."""
    from fullmodel.stability import threshold_G0
    from fullmodel.thresholds import hopf_curve
    out = {}
    for name, (block, _) in HOPF.items():
        t0 = time.process_time()
        curves = {}
        for n in (N, N_check):
            Fc = float(threshold_G0(n, c)[0])
            h = hopf_curve(block, list(Gs), c=c, N=n)
            if h["stopped"] is not None:
                raise RuntimeError(f"{name} at N = {n}: {h['stopped']}")
            curves[n] = (Fc, h)
        (Fc, h), (Fc2, h2) = curves[N], curves[N_check]
        rows = []
        for i, G in enumerate(h["G"]):
            d, d2 = h["F"][i] - Fc, h2["F"][i] - Fc2
            rows.append({"G": float(G), "value": float(d), "error": float(abs(d - d2)),
                         "leading": bool(h["leading"][i] and h2["leading"][i])})
        cpu = time.process_time() - t0
        out[name] = {"N": N, "N_check": N_check, "Fc": Fc, "Fc_check": Fc2, "rows": rows,
                     "cpu_s": round(cpu, 2)}
        _progress(progress, f"{name}: {len(rows)} points, N = {N} / {N_check}, {cpu:.1f} s CPU")
    return out


# ------------------------------------------------------------------------------ comparison

def _row(x_name, x, other, fm, pred, checked):
    value, error = fm["value"], fm["error"]
    signed = (pred - value) / abs(value)
    rel = abs(signed)
    rel_unc = error / abs(value)
    shown, digits = rounded(value, error)
    return {x_name: x, **other, "full_model": shown, "full_model_error": _sig(error, 1),
            "full_model_digits": digits, "prediction": _sig(pred, 10),
            "relative_error": _sig(rel, 3), "signed_relative_error": _sig(signed, 3),
            "relative_error_uncertainty": _sig(rel_unc, 1),
            "used": bool(checked and rel_unc <= RESOLVED * rel)}


def series(order, orbits, hopf, c=None) -> dict:
    """Per observable the rows of the ladder at ``order`` and their fitted slope; raises
    :class:`OrderUnavailable` if the order does not predict.  A row is used in the fit if the
    full model's error estimate is resolved (:data:`RESOLVED`) and the state is checked: the
    full model's orbit is stable (beating: within its plane), its resolution ladder converged,
    or the Hopf crossing is the block's leading eigenvalue."""
    why = order_available(order)
    if why is not None:
        raise OrderUnavailable(why)
    out = {}
    for name, (ladder, _, _, meaning) in OBSERVABLES.items():
        kind = LADDERS[ladder]
        rows = []
        for o in orbits:
            if o["ladder"] != ladder:
                continue
            stable = (o["stability_in_plane"] if kind == "beating" else o["stability"]) == "stable"
            pred = prediction(order, name, o["dF"], o["G"], c)
            rows.append(_row("dF", o["dF"], {"G": o["G"]}, o["observables"][name], pred,
                             stable and o["resolution"]["converged"]))
        out[name] = _fitted(rows, "dF", meaning)
    for name, (_, meaning) in HOPF.items():
        rows = [_row("G", r["G"], {}, r, prediction(order, name, 0.0, r["G"], c), r["leading"])
                for r in hopf[name]["rows"]]
        out[name] = _fitted(rows, "G", meaning)
    return out


def _fitted(rows, x_name, meaning):
    fit = slope([r[x_name] for r in rows], [r["relative_error"] for r in rows],
                [r["used"] for r in rows])
    shown = {"p": None if fit["p"] is None else round(fit["p"], 3),
             "p_stderr": None if fit["p_stderr"] is None else _sig(fit["p_stderr"], 2),
             "C": _sig(fit["C"], 3), "range": fit["range"], "points": fit["points"],
             "local": [round(p, 3) for p in fit["local"]]}
    return {"meaning": meaning, "against": x_name, "rows": rows, "slope": shown}


MEANING = {
    "full_model.orbits": "fullmodel.periodic.orbit_report per (ladder, dF, G): each observable's "
                         "value and error estimate (its difference between the resolutions (N, "
                         "n_t) and (N_check, n_t_check), raised by (4, 8) until the semi-major "
                         "axis, max |x_tip| and frequency agree to 1e-8 relative); circular "
                         "whirling in the rotating frame (exact in time: no n_t); stability from "
                         "the Floquet exponents (beating: also within the xz plane)",
    "full_model.hopf": "fullmodel.thresholds.hopf_curve at N and N_check, each against its own "
                       "Fc (fullmodel.stability.threshold_G0); value = F(G) - Fc at N, error = "
                       "its difference from N_check's; leading: the crossing eigenvalue is the "
                       "block's rightmost at both N",
    "orders.<n>.<observable>.rows": "full_model (rounded to the decade of its error plus one "
                                    "guard digit; full_model_digits = significant digits that "
                                    "error leaves right), prediction (order n, 10 digits), "
                                    "relative_error = |prediction - full| / |full| (Hopf curves: "
                                    "relative to F - Fc; 3 digits), relative_error_uncertainty "
                                    "= full-model error / |full| (1 digit), "
                                    "signed_relative_error = (prediction - full) / |full|, used: "
                                    "in the slope fit",
    "orders.<n>.<observable>.slope": "least squares of log relative_error against log dF (log G "
                                     "for the Hopf curves) over the used rows: p (3 decimals), "
                                     "p_stderr its standard error, C the prefactor, range [min, "
                                     "max] of the used rows, local: slopes between consecutive "
                                     "used rows (their trend shows whether the fit is asymptotic)",
    "orders.<n>.available": "false with why: what the order lacks (its coefficients file, its "
                            "predictions)",
    "expected": "the slopes order n should show: n against dF, 2n against G; at fixed G > 0 "
                "(ladder elliptical) the order-n error keeps a part in G^2 as dF -> 0 (it may "
                "change sign along the ladder), so its slope is not the order's: the ladder at "
                "fixed lambda = dF / G^2 (elliptical_lambda) shrinks dF and G^2 together",
    "nu": "nu = Omega - omega, Omega the tip orbit's angular frequency and omega the Hopf "
          "frequency, the full model's own (its N) and the pipeline's (generated/coefficients"
          ".json) each; Omega is recorded beside",
}


def measure(dFs=DF_LADDER, G=G_ELLIPTICAL, Gs=G_LADDER, lam=LAMBDA, N=24, n_t=16, N_hopf=40,
            N_hopf_check=32, c=0.5, progress=None) -> dict:
    """The whole measurement (JSON-ready): the full model's ladders and, for every order that
    predicts, its series and slopes (:func:`series`); an order that does not is recorded with
    why."""
    t0 = time.perf_counter()
    orbits = full_model_orbits(dFs, G, lam, N, n_t, c, progress)
    t1 = time.perf_counter()
    hopf = full_model_hopf(Gs, N_hopf, N_hopf_check, c, progress)
    t2 = time.perf_counter()
    doc = {"schema": 1, "meaning": dict(MEANING), "expected": {str(k): v for k, v in
                                                               EXPECTED.items()},
           "settings": {"dF": list(dFs), "G_elliptical": float(G), "lambda_elliptical": lam,
                        "G": list(Gs), "N": N,
                        "n_t": n_t, "N_hopf": N_hopf, "N_hopf_check": N_hopf_check, "c": c,
                        "resolved": RESOLVED},
           "full_model": {"orbits": orbits, "hopf": hopf}, "orders": {}}
    for order in ORDERS:
        why = order_available(order)
        if why is not None:
            doc["orders"][str(order)] = {"available": False, "why": why}
            continue
        doc["orders"][str(order)] = {"available": True,
                                     "coefficients": COEFFICIENTS[order].as_posix(),
                                     "series": series(order, orbits, hopf)}
    t3 = time.perf_counter()
    doc["timings_s"] = {"orbits": round(t1 - t0, 1), "hopf": round(t2 - t1, 1),
                        "predictions": round(t3 - t2, 1)}
    return doc


def remeasure(recorded: dict) -> dict:
    """:func:`measure`'s document from a recorded one's full-model ladders (its ``full_model``
    and ``settings`` kept, the full model not rerun), every order's series recomputed from the
    coefficients present now."""
    t0 = time.perf_counter()
    doc = {k: recorded[k] for k in ("schema", "settings", "full_model")}
    doc.update(meaning=dict(MEANING), expected={str(k): v for k, v in EXPECTED.items()},
               orders={})
    orbits, hopf = recorded["full_model"]["orbits"], recorded["full_model"]["hopf"]
    for order in ORDERS:
        why = order_available(order)
        if why is not None:
            doc["orders"][str(order)] = {"available": False, "why": why}
            continue
        doc["orders"][str(order)] = {"available": True,
                                     "coefficients": COEFFICIENTS[order].as_posix(),
                                     "series": series(order, orbits, hopf)}
    doc["timings_s"] = dict(recorded.get("timings_s") or {},
                            predictions=round(time.perf_counter() - t0, 1))
    doc["full_model_reused"] = True
    return doc


def check_slopes(doc) -> list:
    """The slopes a data file claims, recomputed from its own rows: [(order, observable, claimed
    p, recomputed p)] (equal to the printed 3 decimals when the file is consistent)."""
    out = []
    for order, od in doc["orders"].items():
        for name, s in od.get("series", {}).items():
            fit = slope([r[s["against"]] for r in s["rows"]],
                        [r["relative_error"] for r in s["rows"]], [r["used"] for r in s["rows"]])
            out.append((order, name, s["slope"]["p"], fit["p"]))
    return out


# ------------------------------------------------------------------------------ figure

FIGURE = "fig_order_errors"
PANELS = (("G = 0", ("whirling_radius", "whirling_nu", "beating_max_abs_x", "beating_nu")),
          ("fixed G", ("elliptical_semi_major", "elliptical_semi_minor", "elliptical_nu")),
          ("fixed lambda", ("elliptical_lambda_semi_major", "elliptical_lambda_semi_minor",
                            "elliptical_lambda_nu")),
          ("Hopf curves", ("hopf_par", "hopf_perp")))
LABELS = {"whirling_radius": "whirling radius", "whirling_nu": r"whirling $\nu$",
          "beating_max_abs_x": r"beating max $|x_{tip}|$", "beating_nu": r"beating $\nu$",
          "elliptical_semi_major": "ellipse semi-major", "elliptical_semi_minor":
          "ellipse semi-minor", "elliptical_nu": r"elliptical $\nu$",
          "elliptical_lambda_semi_major": "ellipse semi-major",
          "elliptical_lambda_semi_minor": "ellipse semi-minor",
          "elliptical_lambda_nu": r"elliptical $\nu$",
          "hopf_par": r"$F_\parallel - F_c$", "hopf_perp": r"$F_\perp - F_c$"}
MARKERS = ("o", "s", "^", "v")


def order_errors_fig(doc):
    """Relative errors against dF (G = 0; G = the elliptical ladder's) and against G (Hopf
    curves), log-log; every order present drawn (order 1 solid, order 2 dashed, open markers),
    slopes in the legend; rows not used in a fit drawn faint."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from matplotlib.ticker import NullFormatter

    from fullmodel.figures import STYLE
    G_ell = doc["settings"]["G_elliptical"]
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(2, 2, figsize=(12, 9), constrained_layout=True)
        axes = axes.ravel()
        for ax, (title, names) in zip(axes, PANELS):
            for order, od in sorted(doc["orders"].items()):
                if not od.get("available"):
                    continue
                for i, name in enumerate(names):
                    s = od["series"][name]
                    x = np.array([r[s["against"]] for r in s["rows"]], float)
                    y = np.array([np.nan if r["relative_error"] is None else r["relative_error"]
                                  for r in s["rows"]], float)
                    used = np.array([r["used"] for r in s["rows"]], bool)
                    colour = f"C{i}"
                    p = s["slope"]["p"]
                    label = (f"{LABELS[name]}, order {order}: slope "
                             + ("n/a" if p is None else f"{p:.2f}"))
                    ls, face = ("-", colour) if order == "1" else ("--", "none")
                    ax.plot(x, y, ls=ls, color=colour, lw=1.0, alpha=0.6)
                    ax.plot(x[used], y[used], MARKERS[i], ls="", color=colour,
                            markerfacecolor=face, label=label)
                    if (~used).any():
                        ax.plot(x[~used], y[~used], MARKERS[i], ls="", color=colour,
                                alpha=0.3, markerfacecolor="none")
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.xaxis.set_minor_formatter(NullFormatter())
            ax.set_ylabel("relative error of the amplitude equation")
            ax.legend(loc="best")
            flips = _sign_changes(doc, names)
            if flips:
                ax.text(0.98, 0.02, "signed error changes sign along the ladder: "
                        + ", ".join(LABELS[n] for n in flips), transform=ax.transAxes,
                        ha="right", va="bottom", fontsize=7)
        axes[0].set_title("G = 0: relative error against dF")
        axes[1].set_title(f"elliptical whirling, G = {G_ell:g}: relative error against dF")
        lam = doc["settings"].get("lambda_elliptical")
        axes[2].set_title(f"elliptical whirling, dF / G$^2$ = {lam:g}: relative error against dF")
        axes[3].set_title("Hopf curves: error relative to F - Fc, against G")
        for ax in axes[:3]:
            ax.set_xlabel(r"$\Delta\mathcal{F}$")
        axes[3].set_xlabel(r"$\mathcal{G}$")
        fig.canvas.draw()
    return fig


def _sign_changes(doc, names) -> list:
    """The observables of ``names`` whose signed order-1 error changes sign along its ladder (a
    zero crossing there: the error is not one power of the ladder's variable)."""
    od = doc["orders"].get("1", {})
    out = []
    for name in names:
        rows = od.get("series", {}).get(name, {}).get("rows", [])
        signs = {math.copysign(1, r["signed_relative_error"]) for r in rows
                 if r.get("signed_relative_error")}
        if len(signs) > 1:
            out.append(name)
    return out


def order_errors_figure(doc, out_dir) -> list:
    """Save fig_order_errors.png / .pdf into out_dir, each only if what it shows changed."""
    import matplotlib.pyplot as plt

    from artifacts.figures import save
    from fullmodel.figures import STYLE
    fig = order_errors_fig(doc)
    try:
        with plt.rc_context(STYLE):
            return save(fig, out_dir, FIGURE, dpi=150)
    finally:
        plt.close(fig)


def summary_text(doc) -> str:
    """One line per (order, observable): the slope, its range, the smallest and largest error."""
    lines = []
    for order, od in sorted(doc["orders"].items()):
        if not od.get("available"):
            lines.append(od["why"])
            continue
        exp = doc["expected"][order]
        for name, s in od["series"].items():
            sl = s["slope"]
            errs = [r["relative_error"] for r in s["rows"] if r["relative_error"]]
            p = "n/a" if sl["p"] is None else f"{sl['p']:.2f} +- {sl['p_stderr']:.1g}"
            rng = ("" if sl["range"] is None else
                   f" over {s['against']} in [{sl['range'][0]:g}, {sl['range'][1]:g}]"
                   f" ({sl['points']} points)")
            lines.append(f"order {order} {name:22s} slope {p} (expected {exp[s['against']]})"
                         f"{rng}; errors {min(errs):.2g} .. {max(errs):.2g}")
    return "\n".join(lines)
