"""The amplitude-equation coefficients, read from ``generated/coefficients.json``.

This is how dynamics sees the numerics stage's results: the coefficients of eq. (amplitude shear)
(alpha, beta, gamma, xi_par, xi_perp), the threshold (Fc, omega), and, when present, the
double-precision mode data ("modes") used to draw filament shapes.  (Besides this file, only the
documented public function numerics.deflection.ell is used, for Fig. 2's profiles at F != Fc.)  Values are kept
both as complex doubles (for the dynamics) and as the verified decimal strings (for closed forms
evaluated in mpmath with the digits actually verified).

A missing file is an error telling the user how to make it; there is no built-in fallback.
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from mpmath import iv, mp

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_PATH = ROOT / "generated" / "coefficients.json"

#: complex coefficients of eq. (amplitude shear), in the kernel's parameter order
COMPLEX_NAMES = ("alpha", "beta", "gamma", "xi_par", "xi_perp")


class CoefficientsMissing(FileNotFoundError):
    """generated/coefficients.json does not exist (or lacks a needed entry)."""


@dataclass(frozen=True)
class Value:
    """One coefficient: decimal strings of its real and imaginary parts and its verified digits."""
    re: str
    im: str
    digits: int

    def mpc(self):
        """The value as an mpmath number at the current precision (real if im is zero)."""
        return mp.mpc(mp.mpf(self.re), mp.mpf(self.im))

    def complex(self) -> complex:
        return complex(float(self.re), float(self.im))

    def radius(self):
        """Error bound on each part: one unit in the last verified significant digit of |value|.

        A value verified to d significant digits is known to within 10^(e - d + 1), e the decimal
        exponent of its magnitude; the bound is applied to the real and imaginary parts alike.
        """
        with mp.workdps(self.digits + 20):
            z = self.mpc()
            if z == 0:
                return mp.mpf(10) ** (-self.digits)
            e = int(mp.floor(mp.log10(abs(z))))
            return mp.mpf(10) ** (e - self.digits + 1)

    def interval(self, ctx=iv):
        """(re, im) as interval numbers of the mpmath interval context ``ctx`` (at its precision)."""
        r = self.radius()
        with mp.workdps(self.digits + 20):
            re, im = mp.mpf(self.re), mp.mpf(self.im)
            return (ctx.mpf([re - r, re + r]), ctx.mpf([im - r, im + r]))


@dataclass(frozen=True)
class Coefficients:
    """Coefficients of eq. (amplitude shear) plus threshold and mode data.

    ``values`` maps names ("alpha", ..., "Fc", "omega") to :class:`Value`; the complex-double
    attributes are conveniences derived from them.  ``xi_par``/``xi_perp`` are None for a
    shear-free derivation.
    """
    values: dict
    modes: dict | None = None
    source: str = ""
    alpha: complex = field(init=False)
    beta: complex = field(init=False)
    gamma: complex = field(init=False)
    xi_par: complex | None = field(init=False)
    xi_perp: complex | None = field(init=False)

    def __post_init__(self):
        for name in ("alpha", "beta", "gamma"):
            if name not in self.values:
                raise CoefficientsMissing(f"{self.source or 'coefficients'}: no entry {name!r}; "
                                          "run `make derive`")
        for name in COMPLEX_NAMES:
            v = self.values.get(name)
            object.__setattr__(self, name, v.complex() if v is not None else None)

    @property
    def has_shear(self) -> bool:
        return self.xi_par is not None and self.xi_perp is not None

    def require_shear(self):
        if not self.has_shear:
            raise CoefficientsMissing(f"{self.source}: no xi_par/xi_perp (a shear-free "
                                      "derivation); run `make derive` with shear")

    def digits(self, name: str) -> int:
        return self.values[name].digits

    def real(self, name: str) -> float:
        """A real-valued entry (Fc, omega) as a double."""
        if name not in self.values:
            raise CoefficientsMissing(f"{self.source}: no entry {name!r}; run `make derive`")
        return float(self.values[name].re)

    def params(self, dF: float, G: float) -> np.ndarray:
        """Kernel parameter vector p = (alpha_r, alpha_i, ..., xi_perp_i, dF, G) (float64)."""
        self.require_shear()
        out = []
        for name in COMPLEX_NAMES:
            z = getattr(self, name)
            out += [z.real, z.imag]
        return np.array(out + [float(dF), float(G)], dtype=np.float64)


def _parse_value(name, entry, source):
    try:
        re = str(entry["re"])
        im = str(entry.get("im", "0"))
        digits = int(entry["digits"])
    except (KeyError, TypeError, ValueError) as exc:
        raise ValueError(f"{source}: malformed entry {name!r}: {entry!r}") from exc
    if digits < 1:
        raise ValueError(f"{source}: entry {name!r} has no verified digits")
    # the strings must parse as numbers
    mp.mpf(re), mp.mpf(im)
    return Value(re, im, digits)


def from_dict(data: dict, source: str = "<dict>") -> Coefficients:
    """Build :class:`Coefficients` from the parsed JSON of ARCHITECTURE.md's coefficients format."""
    if not isinstance(data, dict) or "values" not in data:
        raise ValueError(f"{source}: not a coefficients file (no 'values')")
    values = {k: _parse_value(k, v, source) for k, v in data["values"].items()}
    return Coefficients(values=values, modes=data.get("modes"), source=str(source))


def load(path: str | Path | None = None) -> Coefficients:
    """Read ``generated/coefficients.json`` (or ``path``).

    Raises :class:`CoefficientsMissing` telling the user to run ``make derive`` if it is absent.

    >>> try:
    ...     load("/nonexistent/coefficients.json")
    ... except CoefficientsMissing as e:
    ...     print(str(e).split(":")[-1].strip())
    run `make derive` to compute the coefficients
    """
    path = Path(path) if path is not None else DEFAULT_PATH
    if not path.exists():
        raise CoefficientsMissing(f"{path} not found: run `make derive` to compute the coefficients")
    try:
        with open(path) as f:
            data = json.load(f)
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path} is not a coefficients JSON file ({exc})") from None
    return from_dict(data, source=str(path))
