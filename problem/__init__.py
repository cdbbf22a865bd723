"""The linear boundary-value problems of the theory, stated once, as plain data.

Every stage that needs a boundary condition or a linear ODE of the theory reads it from here: the
symbolic derivation (``derivation/rewrite.py``, ``derivation/secularity.py``), the mpmath numerics
(``numerics/linear.py``, ``numerics/deflection.py``) and the ball-arithmetic proof
(``numerics/proof/``).  Nothing here imports SymPy, mpmath or flint: a coefficient is a small
polynomial in named parameters, evaluated by :func:`value` in whatever arithmetic the caller's
numbers carry.

Parameters (names used in the data):

* ``"F"``        the follower force (Fc at the threshold),
* ``"lambda"``   the eigenvalue, modes e^(lambda t) (lambda = i omega at the threshold),
* ``"lambda*"``  its complex conjugate,
* ``"s"``        the arclength (a coefficient with s in it is a variable coefficient: the
  distributed follower load's base compression F (1 - s)).

Problems:

* :data:`MODE`  varphi'''' + F varphi'' + lambda varphi = 0 (eq. phi def text), clamp
  varphi(0) = varphi'(0) = 0, free follower-force tip varphi''(1) = varphi'''(1) = 0,
  normalisation varphi(1) = 1.
* :data:`ADJOINT`  the paper's adjoint phi (eq. adjoint def): phi'''' + F phi'' + lambda* phi = 0,
  phi'(0) = phi''(0) = phi(1) = 0, phi'''(1) + F phi'(1) = 0, normalisation phi(0) = 1.  The
  derivation derives the adjoint of the horizontal operator itself, by integration by parts, for
  psi = conj(phi)' (``derivation.secularity.adjoint_problem``); this statement of phi is checked
  against that result (``derivation.secularity.phi_correspondence``, and
  :func:`derivative_problem` of it gives the derived conditions: tests/problem/test_problem.py) and is
  what the derivation then reduces phi with.
* :data:`DEFLECTION`  ell_c: ell'''' + F ell'' = s (eq. steady bvp, eq. lc problem),
  ell(0) = ell'(0) = ell''(1) = ell'''(1) = 0.

The same three problems for a follower load of density F along the tangent and no tip force,
where the straight filament's compression is a(s) = F (1 - s) instead of F
(:data:`DISTRIBUTED_MODE`, :data:`DISTRIBUTED_ADJOINT`, :data:`DISTRIBUTED_DEFLECTION`):

* varphi'''' + F (1 - s) varphi'' + lambda varphi = 0 with the same clamp and free-end conditions
  (the load's -F t in the force balance cancels the a'(s) varphi' term of the shear force);
* phi'''' + F (1 - s) phi'' - F phi' + lambda* phi = 0, phi'(0) = phi''(0) = phi(1) = 0,
  phi'''(1) = 0 (the tip row phi'''(1) + a(1) phi'(1) = 0 with a(1) = 0): psi = conj(phi)'
  solves the adjoint psi'''' + (a psi)'' + lambda* psi = 0 that the derivation derives;
* ell'''' + F (1 - s) ell'' = s with the deflection's four conditions.

:func:`linear_problems` gives the three of an actuation.

>>> [str(bc) for bc in MODE.bcs]
['f(0) = 0', "f'(0) = 0", "f''(1) = 0", "f'''(1) = 0"]
>>> str(ADJOINT.bcs[3]), str(ADJOINT.normalisation)
("f'''(1) + F f'(1) = 0", 'f(0) = 1')
>>> value(MODE.ode[0], {"lambda": 2j}), value(MODE.ode[2], {"F": 3})
(2j, 3)
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from fractions import Fraction

__all__ = [
    "Coefficient", "BC", "LinearProblem", "MODE", "ADJOINT", "DEFLECTION", "PROBLEMS",
    "coefficient", "ONE", "ZERO", "F", "LAMBDA", "LAMBDA_CONJ", "value", "conjugate",
    "multiply", "add", "negate", "bc_value", "ode_residual_coefficient", "higher_derivative",
    "derivative_problem", "conjugate_problem", "with_bc", "particular_polynomial", "boundary_system",
    "is_even", "clamp_orders", "tip_rows", "S", "DISTRIBUTED_MODE", "DISTRIBUTED_ADJOINT",
    "DISTRIBUTED_DEFLECTION", "linear_problems", "is_constant", "degree_in_s",
]

#: the parameters a coefficient may depend on, and what conjugation does to them (F is real)
_CONJ = {"F": "F", "lambda": "lambda*", "lambda*": "lambda", "s": "s"}


@dataclass(frozen=True)
class Coefficient:
    """A polynomial in the parameters: sum of factor * prod(names) over ``terms``.

    terms: tuple of (Fraction factor, tuple of parameter names (sorted)); () is the zero
    coefficient.
    """
    terms: tuple = ()

    def __bool__(self):
        return bool(self.terms)

    def __str__(self):
        if not self.terms:
            return "0"
        out = []
        for fac, names in self.terms:
            mono = "*".join(names)
            if not mono:
                out.append(str(fac))
            elif fac == 1:
                out.append(mono)
            elif fac == -1:
                out.append("-" + mono)
            else:
                out.append(f"{fac}*{mono}")
        return " + ".join(out).replace("+ -", "- ")


def coefficient(*terms):
    """Coefficient from (factor, name, name, ...) tuples, like-terms collected.

    >>> str(coefficient((2, "F"), (1,), (-1, "F")))
    '1 + F'
    """
    acc = {}
    for t in terms:
        fac, names = Fraction(t[0]), tuple(sorted(t[1:]))
        for n in names:
            if n not in _CONJ:
                raise ValueError(f"unknown parameter {n!r}")
        acc[names] = acc.get(names, 0) + fac
    return Coefficient(tuple((f, n) for n, f in sorted(acc.items(), key=lambda kv: (len(kv[0]), kv[0]))
                             if f != 0))


ZERO = Coefficient()
ONE = coefficient((1,))
F = coefficient((1, "F"))
LAMBDA = coefficient((1, "lambda"))
LAMBDA_CONJ = coefficient((1, "lambda*"))
S = coefficient((1, "s"))


def is_constant(coef):
    """True when the coefficient does not depend on the arclength s.

    >>> is_constant(F), is_constant(coefficient((1, "F"), (-1, "F", "s")))
    (True, False)
    """
    return all("s" not in names for _, names in coef.terms)


def degree_in_s(coef):
    """The degree of the coefficient as a polynomial in s (0 for a constant one)."""
    return max((names.count("s") for _, names in coef.terms), default=0)


def value(coef, env, number=None):
    """The coefficient evaluated with env {name: number} (only the names it uses are needed).

    number(Fraction) converts a rational factor into the caller's arithmetic (default: an int
    when integral, else the Fraction), so SymPy, mpmath and flint numbers all work.

    >>> value(coefficient((3, "F", "lambda"), (-1,)), {"F": 2, "lambda": 5})
    29
    """
    if number is None:
        number = lambda q: int(q) if q.denominator == 1 else q  # noqa: E731
    total = 0
    for fac, names in coef.terms:
        term = number(fac)
        for n in names:
            term = term * env[n]
        total = total + term
    return total


def conjugate(coef):
    """The complex-conjugate coefficient (F real, lambda <-> lambda*).

    >>> str(conjugate(coefficient((1, "F"), (2, "lambda"))))
    'F + 2*lambda*'
    """
    return coefficient(*((fac,) + tuple(_CONJ[n] for n in names) for fac, names in coef.terms))


def multiply(a, b):
    """Product of two coefficients."""
    return coefficient(*((fa * fb,) + na + nb for fa, na in a.terms for fb, nb in b.terms))


def add(*cs):
    """Sum of coefficients."""
    return coefficient(*((fac,) + names for c in cs for fac, names in c.terms))


def negate(c):
    return coefficient(*((-fac,) + names for fac, names in c.terms))


@dataclass(frozen=True)
class BC:
    """sum_(coef, k) coef * f^(k)(point) = value, one boundary condition (or normalisation)."""
    point: int
    terms: tuple          # ((Coefficient, derivative order), ...)
    value: int = 0

    def __str__(self):
        parts = []
        for c, k in self.terms:
            f = "f" + "'" * k + f"({self.point})"
            parts.append(f if c == ONE else f"{c} {f}")
        return " + ".join(parts) + f" = {self.value}"

    @property
    def orders(self):
        return tuple(k for _, k in self.terms)


def _bc(point, order, val=0):
    """The plain condition f^(order)(point) = val."""
    return BC(point, ((ONE, order),), val)


@dataclass(frozen=True)
class LinearProblem:
    """sum_k ode[k] f^(k) = source(s) on 0 <= s <= 1, boundary conditions and normalisation.

    ode: Coefficients of d^k/ds^k, k = 0..order (the last one ONE); source: ascending rational
    polynomial coefficients in s (() = homogeneous); bcs: the homogeneous (value 0) conditions;
    normalisation: a BC with value 1 fixing the scale of an eigenfunction (None for a forced
    problem); label: the paper's equation label.
    """
    name: str
    label: str
    ode: tuple
    bcs: tuple
    normalisation: BC | None = None
    source: tuple = ()

    @property
    def order(self):
        return len(self.ode) - 1

    @property
    def conditions(self):
        """All conditions, the normalisation last."""
        return self.bcs + ((self.normalisation,) if self.normalisation is not None else ())


MODE = LinearProblem(
    name="varphi", label="phi def text",
    ode=(LAMBDA, ZERO, F, ZERO, ONE),
    bcs=(_bc(0, 0), _bc(0, 1), _bc(1, 2), _bc(1, 3)),
    normalisation=_bc(1, 0, 1),
)

ADJOINT = LinearProblem(
    name="adjoint", label="adjoint def",
    ode=(LAMBDA_CONJ, ZERO, F, ZERO, ONE),
    bcs=(_bc(0, 1), _bc(0, 2), _bc(1, 0), BC(1, ((ONE, 3), (F, 1)))),
    normalisation=_bc(0, 0, 1),
)

DEFLECTION = LinearProblem(
    name="ell", label="steady bvp",
    ode=(ZERO, ZERO, F, ZERO, ONE),
    bcs=(_bc(0, 0), _bc(0, 1), _bc(1, 2), _bc(1, 3)),
    source=(Fraction(0), Fraction(1)),
)

#: every problem by name (the tree fields "varphi", "adjoint", "ell")
PROBLEMS = {"varphi": MODE, "adjoint": ADJOINT, "ell": DEFLECTION}

#: a(s) = F (1 - s): the compression of the straight filament under a distributed follower load
_A_DISTRIBUTED = coefficient((1, "F"), (-1, "F", "s"))

DISTRIBUTED_MODE = LinearProblem(
    name="varphi", label="distributed mode",
    ode=(LAMBDA, ZERO, _A_DISTRIBUTED, ZERO, ONE),
    bcs=(_bc(0, 0), _bc(0, 1), _bc(1, 2), _bc(1, 3)),
    normalisation=_bc(1, 0, 1),
)

DISTRIBUTED_ADJOINT = LinearProblem(
    name="adjoint", label="distributed adjoint",
    ode=(LAMBDA_CONJ, coefficient((-1, "F")), _A_DISTRIBUTED, ZERO, ONE),
    bcs=(_bc(0, 1), _bc(0, 2), _bc(1, 0), _bc(1, 3)),
    normalisation=_bc(0, 0, 1),
)

DISTRIBUTED_DEFLECTION = LinearProblem(
    name="ell", label="distributed deflection",
    ode=(ZERO, ZERO, _A_DISTRIBUTED, ZERO, ONE),
    bcs=(_bc(0, 0), _bc(0, 1), _bc(1, 2), _bc(1, 3)),
    source=(Fraction(0), Fraction(1)),
)

_BY_ACTUATION = {
    "tip-follower-force": PROBLEMS,
    "distributed-follower-load": {"varphi": DISTRIBUTED_MODE, "adjoint": DISTRIBUTED_ADJOINT,
                                  "ell": DISTRIBUTED_DEFLECTION},
}


def linear_problems(kind="tip-follower-force"):
    """{"varphi", "adjoint", "ell"} -> LinearProblem of an actuation kind (see
    ``problem.problems.ACTUATION_KINDS``; a ``Problem`` or its ``Actuation`` also passes).

    >>> str(linear_problems("distributed-follower-load")["varphi"].ode[2])
    'F - F*s'
    """
    kind = getattr(getattr(kind, "actuation", kind), "kind", kind)
    try:
        return dict(_BY_ACTUATION[kind])
    except KeyError:
        raise ValueError(f"no linear problems for the actuation {kind!r} "
                         f"(known: {', '.join(_BY_ACTUATION)})") from None


def bc_value(bc, derivative, env, number=None):
    """Left-hand side of ``bc`` for a function given by derivative(k, point) (its k-th
    derivative at the point), in the caller's arithmetic; compare with ``bc.value``.

    >>> bc_value(ADJOINT.bcs[3], lambda k, x: [0, 2, 0, 5][k], {"F": 10})
    25
    """
    total = 0
    for c, k in bc.terms:
        total = total + value(c, env, number) * derivative(k, bc.point)
    return total


def ode_residual_coefficient(problem, root, env, number=None):
    """sum_k ode[k] root^k: the ODE applied to e^(root s), divided by e^(root s)."""
    total = 0
    for k, c in enumerate(problem.ode):
        if c:
            total = total + value(c, env, number) * root ** k
    return total


def higher_derivative(problem, low, env, number=None, source=0):
    """f^(n) from f, f', ..., f^(n-1) (``low``, length n = problem.order) through the ODE:
    f^(n) = source - sum_(k<n) ode[k] f^(k) (the leading coefficient is ONE).  ``source`` is the
    right-hand side's value at the point (0 for the homogeneous part).

    >>> higher_derivative(MODE, [1, 0, 2, 0], {"F": 3, "lambda": 5})
    -11
    """
    if problem.ode[-1] != ONE:
        raise ValueError("the leading ODE coefficient must be ONE")
    total = source
    for k, c in enumerate(problem.ode[:-1]):
        if c:
            total = total - value(c, env, number) * low[k]
    return total


def is_even(problem):
    """True when only even derivatives appear (characteristic polynomial in z = k^2)."""
    return all(not c for k, c in enumerate(problem.ode) if k % 2)


def clamp_orders(problem):
    """Derivative orders fixed to 0 at s = 0 by plain conditions f^(k)(0) = 0."""
    return tuple(bc.orders[0] for bc in problem.bcs
                 if bc.point == 0 and len(bc.terms) == 1 and bc.terms[0][0] == ONE and bc.value == 0)


def tip_rows(problem):
    """The homogeneous conditions at s = 1."""
    return tuple(bc for bc in problem.bcs if bc.point == 1)


def derivative_problem(problem, name=None):
    """The problem solved by psi = conj(f)' when f solves the homogeneous ``problem``.

    The ODE has constant coefficients, so psi solves the conjugate ODE.  A condition without an
    f(x) term becomes the conjugate condition on psi with every order lowered by one; one with
    an f(x) term c_0 f(x) + sum_(k>=1) c_k f^(k)(x) = 0 is first combined with the ODE at x,
    c_0 (ODE) - a_0 (row) = sum_(k>=1) (c_0 a_k - a_0 c_k) f^(k)(x) = 0 (a_0 != 0 the
    coefficient of f).  The normalisation is dropped (psi's scale follows from f's).

    For the adjoint this gives the problem the derivation derives by integration by parts
    (psi(0) = psi'(0) = 0, psi''(1) + F psi(1) = 0, psi'''(1) + F psi'(1) = 0):

    >>> [str(bc) for bc in derivative_problem(ADJOINT).bcs]
    ['f(0) = 0', "f'(0) = 0", "F f'(1) + f'''(1) = 0", "F f(1) + f''(1) = 0"]
    """
    a0 = problem.ode[0]
    rows = []
    for bc in problem.bcs:
        if bc.value != 0:
            raise ValueError("derivative_problem needs homogeneous conditions")
        coefs = {}
        for c, k in bc.terms:
            coefs[k] = add(coefs.get(k, ZERO), c)
        if coefs.get(0):
            if not a0:
                raise ValueError("an f(x) condition needs a nonzero coefficient of f in the ODE")
            c0 = coefs.pop(0)
            new = {}
            for k in range(1, problem.order + 1):
                term = add(multiply(c0, problem.ode[k]), negate(multiply(a0, coefs.get(k, ZERO))))
                if term:
                    new[k] = term
            coefs = new
        rows.append(BC(bc.point, tuple((conjugate(c), k - 1) for k, c in sorted(coefs.items()))))
    return LinearProblem(name=name or f"{problem.name}_derivative_conj", label=problem.label,
                         ode=tuple(conjugate(c) for c in problem.ode), bcs=tuple(rows))


def conjugate_problem(problem):
    """The problem solved by conj(f): every coefficient conjugated (values are real).

    >>> str(conjugate_problem(MODE).ode[0])
    'lambda*'
    """
    def cbc(bc):
        return replace(bc, terms=tuple((conjugate(c), k) for c, k in bc.terms))
    return replace(problem, ode=tuple(conjugate(c) for c in problem.ode),
                   bcs=tuple(cbc(bc) for bc in problem.bcs),
                   normalisation=None if problem.normalisation is None else cbc(problem.normalisation))


def with_bc(problem, index, bc):
    """A copy of ``problem`` with its index-th homogeneous condition replaced (for tests that
    check that a wrong boundary condition is detected)."""
    bcs = list(problem.bcs)
    bcs[index] = bc
    return replace(problem, bcs=tuple(bcs))


def particular_polynomial(problem, env, number=None):
    """Ascending coefficients of a polynomial solution p of sum_k ode[k] p^(k) = source(s).

    With m the lowest order whose coefficient is nonzero, p = sum_(j=m)^(d+m) p_j s^j
    (d = degree of the source); matching s^i, i = d, ..., 0, gives the triangular system
    sum_k ode[k] ff(i + k, k) p_(i+k) = source_i with diagonal ode[m] ff(i + m, m) != 0.
    Uses + - * / only (any arithmetic; ``number`` converts the rational data).

    >>> [str(c) for c in particular_polynomial(DEFLECTION, {"F": Fraction(2)})]   # s^3/(6F)
    ['0', '0', '0', '1/12']
    """
    if number is None:
        number = lambda q: int(q) if q.denominator == 1 else q  # noqa: E731
    a = [value(c, env, number) if c else None for c in problem.ode]
    m = next(k for k, c in enumerate(problem.ode) if c)
    d = len(problem.source) - 1
    p = [0] * (d + m + 1 + len(a))
    for i in range(d, -1, -1):
        rhs = number(problem.source[i])
        for k in range(m + 1, len(a)):
            if a[k] is not None:
                rhs = rhs - a[k] * _falling(i + k, k) * p[i + k]
        p[i + m] = rhs / (a[m] * _falling(i + m, m))
    return p[: d + m + 1]


def _falling(n, k):
    out = 1
    for j in range(k):
        out *= n - j
    return out


def boundary_system(problem, basis, particular, env, number=None):
    """Rows and right-hand sides of the conditions (normalisation included) for
    f = particular + sum_j c_j basis_j: rows[i][j] = B_i(basis_j),
    rhs[i] = value_i - B_i(particular).  basis_j and particular are callables d(k, x) giving
    the k-th derivative at x (particular may be None for a homogeneous problem).

    >>> rows, rhs = boundary_system(DEFLECTION, [lambda k, x: [1, 0, 0, 0][k] if k < 4 else 0,
    ...     lambda k, x: [x, 1, 0, 0][k]], lambda k, x: 0, {"F": 1})
    >>> rows[:2], rhs
    ([[1, 0], [0, 1]], [0, 0, 0, 0])
    """
    rows, rhs = [], []
    for bc in problem.conditions:
        rows.append([bc_value(bc, b, env, number) for b in basis])
        rhs.append(bc.value - (bc_value(bc, particular, env, number) if particular else 0))
    return rows, rhs
