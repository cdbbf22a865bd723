"""The registered problems: what varies from one filament problem to the next, as one object.

A :class:`Problem` says everything a stage needs to know about *which* problem it solves, and
nothing about how to solve it (Dedalus's idea: a problem is data that the solvers take):

* the **imposed flows** u = sum of amplitude(t) * z e_x (:class:`Flow`): their amplitude's name in
  the amplitude equation, how it scales with eps, and its time dependence (steady, or harmonic
  near resonance with the linear frequency omega, with a detuning);
* the **actuation** (:class:`Actuation`): the tip follower force of the paper, F = Fc + eps chi
  (``dF`` = eps chi is what the amplitude equation sees);
* the **drag law** (:class:`DragLaw`): resistive-force theory (I - c t t).(u - r_t), c = 1/2 by
  default (eq. sbt dim);
* the **order** of the expansion (1: the paper's O(eps^3/2) secularity condition);
* the **amplitude equation's layout**: its complex coefficients and real parameters, in the order
  the compiled kernels take them, and the **frame** in which it is integrated ("lab", or "forcing"
  for A = e^(i (Omega - omega) t) B when a flow is harmonic);
* the **kernels** emitted for it (name -> restriction) and its **file slug**.

Nothing here imports SymPy, mpmath or numpy: every stage, the full model included, can read it.
Each stage turns the data into its own arithmetic (the derivation builds the flow as a SymPy
expression from :attr:`Flow.eps_power` and :attr:`Flow.time`, the full model evaluates it in
double precision), so each fact is typed once, here.

>>> p = get("oscillatory-shear")
>>> p.slug, p.frame, p.real_parameters
('_oscillatory_shear', 'forcing', ('dF', 'Go', 'detuning'))
>>> get("steady-shear").slug, [f.parameter for f in get("steady+oscillatory").flows]
('', ['G', 'Go'])
>>> names()
('steady-shear', 'shear-free', 'oscillatory-shear', 'steady+oscillatory', 'distributed-load')
>>> {get("shear-free"): 1}[get("shear-free")]       # hashable: a cache key for every stage
1
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from fractions import Fraction

__all__ = ["Flow", "Actuation", "DragLaw", "Problem", "STEADY_SHEAR", "OSCILLATORY_SHEAR",
           "TIP_FORCE", "DISTRIBUTED_LOAD", "ACTUATION_KINDS", "RESISTIVE_FORCE", "PROBLEMS", "DEFAULT", "get", "names", "register",
           "UnknownProblem"]


@dataclass(frozen=True)
class Flow:
    """An imposed shear flow u = a(t) z e_x, parallel to the wall (eq. force and moment balances).

    ``parameter``: the amplitude's name in the amplitude equation (``G``, ``Go``);
    ``reduced``: its name in the expansion, parameter = eps^eps_power * reduced (eq. g def:
    G = eps^(1/2) g); ``time``: "steady" (a = G) or "harmonic" (a = G_o cos(Omega t) with
    Omega = omega + eps Delta near the linear frequency, ``detuning`` = Omega - omega = eps Delta,
    ``reduced_detuning`` = Delta).
    """
    name: str
    parameter: str
    reduced: str
    eps_power: Fraction
    time: str = "steady"
    detuning: str | None = None
    reduced_detuning: str | None = None

    def __post_init__(self):
        if self.time not in ("steady", "harmonic"):
            raise ValueError(f"flow {self.name!r}: time must be 'steady' or 'harmonic'")
        if (self.time == "harmonic") != (self.detuning is not None):
            raise ValueError(f"flow {self.name!r}: a harmonic flow (and only one) has a detuning")


@dataclass(frozen=True)
class Actuation:
    """How the filament is driven: its load parameter and its threshold.

    ``kind`` "tip-follower-force": F t at s = 1 (eq. bcs tip), F = Fc + eps chi (eq. chi def).
    ``kind`` "distributed-follower-load": a compressive load of density F per unit length along
    the local tangent, -F t in the force balance and no tip load, so the straight filament carries
    the tension -F (1 - s) (its units are B/L^3: the total load is F B/L^2).
    ``parameter`` is the load's name (F), ``threshold`` its critical value's name (Fc),
    ``offset`` the distance from onset the amplitude equation sees (dF = eps chi).
    ``meaning`` says in words what the parameter is (printed beside every value of it)."""
    kind: str = "tip-follower-force"
    parameter: str = "F"
    threshold: str = "Fc"
    offset: str = "dF"
    reduced: str = "chi"
    eps_power: Fraction = Fraction(1)
    units: str = "B/L^2"
    meaning: str = "follower force at the tip"


#: the actuations the project knows (each stage says which of them it has code for, and refuses
#: any other kind in one line)
ACTUATION_KINDS = ("tip-follower-force", "distributed-follower-load")


@dataclass(frozen=True)
class DragLaw:
    """Resistive-force theory f = (I - c t t).(u - r_t) (eq. sbt dim: c = 1/2 for a slender
    filament). ``anisotropy`` is the default c; a stage may take another c as an input."""
    kind: str = "resistive-force"
    anisotropy: Fraction = Fraction(1, 2)


TIP_FORCE = Actuation()
#: a follower load of density F along the whole filament (units B/L^3), F = Fc + eps chi
DISTRIBUTED_LOAD = Actuation(kind="distributed-follower-load", units="B/L^3",
                             meaning="follower load per unit length along the tangent")
RESISTIVE_FORCE = DragLaw()
#: the paper's steady shear G z e_x, G = eps^(1/2) g (eq. g def)
STEADY_SHEAR = Flow("steady-shear", "G", "g", Fraction(1, 2))
#: G_o cos(Omega t) z e_x near resonance, G_o = eps^(3/2) h, Omega = omega + eps Delta
OSCILLATORY_SHEAR = Flow("oscillatory-shear", "Go", "h", Fraction(3, 2), time="harmonic",
                         detuning="detuning", reduced_detuning="Delta")


@dataclass(frozen=True)
class Problem:
    """One filament problem (see the module docstring). Build it with :func:`register`.

    ``complex_parameters`` / ``real_parameters``: the amplitude equation's coefficients and its
    physical parameters, in the order of the compiled kernels' parameter vector (complex ones as
    (re, im) pairs). ``kernels``: kernel name -> restriction ("" for the whole system, "A_y = 0"
    for the invariant plane of section 4.2). ``slug``: the suffix of the problem's file names
    ("" for the paper's problem, whose files keep their names)."""
    name: str
    flows: tuple = ()
    actuation: Actuation = TIP_FORCE
    drag: DragLaw = RESISTIVE_FORCE
    order: int = 1
    complex_parameters: tuple = ("alpha", "beta", "gamma")
    real_parameters: tuple = ("dF",)
    # not hashed (a dict): a Problem is hashable, so stages can cache on it
    kernels: dict = field(default_factory=dict, hash=False)
    slug: str = ""
    description: str = ""

    @property
    def frame(self) -> str:
        """"forcing" when a flow is harmonic (the equation is autonomous in the frame of the
        drive, A = e^(i (Omega - omega) t) B), else "lab"."""
        return "forcing" if any(f.time == "harmonic" for f in self.flows) else "lab"

    @property
    def steady_shear(self) -> bool:
        """The paper's steady shear acts (the O(eps^1/2) deflection, the xi terms)."""
        return STEADY_SHEAR in self.flows

    def flow(self, name: str) -> Flow | None:
        """The flow called ``name``, or None."""
        return next((f for f in self.flows if f.name == name), None)

    def file_name(self, stem: str, ext: str) -> str:
        """``stem`` + slug + ``.ext``, e.g. integrands_oscillatory_shear.json.

        >>> get("shear-free").file_name("integrands", "json")
        'integrands_shear_free.json'
        >>> get("steady-shear").with_order(2).file_name("integrands", "json")
        'integrands_order2.json'
        """
        order = "" if self.order == 1 else f"_order{self.order}"
        return f"{stem}{self.slug}{order}.{ext}"

    def with_order(self, order: int) -> "Problem":
        """The same problem expanded to another order (``order`` >= 1): at order 2 its amplitude
        equation gains the coefficients :data:`ORDER2_COEFFICIENTS` (after its own), and its
        kernels and files carry the order (``full_order2``, ``integrands_order2.json``).

        >>> p = get("steady-shear").with_order(2)
        >>> p.complex_parameters[5:8], sorted(p.kernels)
        (('gamma2', 'eta_par', 'eta_perp'), ['full_order2', 'planar_order2'])
        """
        if int(order) != order or order < 1:
            raise ValueError(f"order must be a whole number >= 1, not {order!r}")
        order = int(order)
        if order == self.order:
            return self
        base = replace(self, order=1) if self.order != 1 else self
        params = tuple(p for p in base.complex_parameters if p not in ORDER2_COEFFICIENTS)
        base = replace(base, complex_parameters=params,
                       kernels={k.rsplit("_order", 1)[0]: v for k, v in base.kernels.items()})
        if order == 1:
            return base
        return replace(base, order=order,
                       complex_parameters=params + (ORDER2_COEFFICIENTS if order >= 2 else ()),
                       kernels={f"{k}_order{order}": v for k, v in base.kernels.items()})


#: the coefficients the amplitude equation gains at order 2 (the O(eps^5/2) condition), in the
#: kernels' order: gamma2 dF^2, eta dF G^2 and zeta G^4 along e_x e_x (par) and e_y e_y (perp);
#: dF (alpha2 A*(A.A) + beta2 A |A|^2); G^2 times the three cubic monomials of each component
#: (mu_par_1 A_x|A_x|^2 + mu_par_2 A_x|A_y|^2 + mu_par_3 A_x* A_y^2 along e_x, mu_perp_k the
#: same with x <-> y along e_y); rho1 A|A|^4 + rho2 A*(A.A)|A|^2 + rho3 A (A.A)(A*.A*)
ORDER2_COEFFICIENTS = ("gamma2", "eta_par", "eta_perp", "zeta_par", "zeta_perp", "alpha2",
                       "beta2", "mu_par_1", "mu_par_2", "mu_par_3", "mu_perp_1", "mu_perp_2",
                       "mu_perp_3", "rho1", "rho2", "rho3")


class UnknownProblem(ValueError):
    """No registered problem has that name (the message lists the known ones)."""


PROBLEMS: dict = {}


def register(problem: Problem) -> Problem:
    """Add ``problem`` to the registry (its name and slug must be new) and return it."""
    if problem.name in PROBLEMS:
        raise ValueError(f"a problem named {problem.name!r} is registered already")
    if any(p.slug == problem.slug for p in PROBLEMS.values()):
        raise ValueError(f"the file slug {problem.slug!r} is taken")
    PROBLEMS[problem.name] = problem
    return problem


def get(name) -> Problem:
    """The registered problem called ``name`` (a Problem passes through).

    >>> get("nonsense")
    Traceback (most recent call last):
    ...
    problem.problems.UnknownProblem: unknown problem 'nonsense' (known: steady-shear, shear-free, oscillatory-shear, steady+oscillatory, distributed-load)
    """
    if isinstance(name, Problem):
        return name
    try:
        return PROBLEMS[name]
    except KeyError:
        raise UnknownProblem(f"unknown problem {name!r} (known: {', '.join(PROBLEMS)})") from None


def names() -> tuple:
    """The registered problems' names, in registration order (``--scenario`` choices)."""
    return tuple(PROBLEMS)


_SHEAR_LAYOUT = ("alpha", "beta", "gamma", "xi_par", "xi_perp")

DEFAULT = register(Problem(
    "steady-shear", flows=(STEADY_SHEAR,), complex_parameters=_SHEAR_LAYOUT,
    real_parameters=("dF", "G"), kernels={"full": "", "planar": "A_y = 0"}, slug="",
    description="the paper's problem: tip follower force F = Fc + dF, steady shear G z e_x"))
register(Problem(
    "shear-free", kernels={"shear_free": ""}, complex_parameters=_SHEAR_LAYOUT,
    real_parameters=("dF", "G"), slug="_shear_free",
    description="tip follower force without imposed flow (G = 0: no shear term anywhere)"))
register(Problem(
    "oscillatory-shear", flows=(OSCILLATORY_SHEAR,),
    complex_parameters=("alpha", "beta", "gamma", "kappa"),
    real_parameters=("dF", "Go", "detuning"), kernels={"forced": ""}, slug="_oscillatory_shear",
    description="tip follower force and an oscillatory shear G_o cos(Omega t) z e_x near "
                "resonance, integrated in the frame of the drive"))
register(Problem(
    "steady+oscillatory", flows=(STEADY_SHEAR, OSCILLATORY_SHEAR),
    complex_parameters=_SHEAR_LAYOUT + ("kappa",), real_parameters=("dF", "G", "Go", "detuning"),
    slug="_steady_oscillatory",
    description="both flows: the paper's steady shear plus the oscillatory one (no kernel yet)"))
register(Problem(
    "distributed-load", flows=(STEADY_SHEAR,), actuation=DISTRIBUTED_LOAD,
    complex_parameters=_SHEAR_LAYOUT, real_parameters=("dF", "G"),
    kernels={"distributed_load": "", "distributed_load_planar": "A_y = 0"}, slug="_distributed_load",
    description="follower load F per unit length along the tangent (no tip force; units B/L^3), "
                "F = Fc + dF, steady shear G z e_x"))
