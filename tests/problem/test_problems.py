"""Every registered problem (problem/problems.py) through the derivation's and the numerics' cheap
entry points: its files are named by ``Problem.file_name``, its cache key holds what changes the
derivation (flows, actuation, drag law, order) and nothing else, its flows enter the expansion at
the order their eps scaling says, and the command lines offer it by name."""
import dataclasses
import io
import json
from fractions import Fraction

import pytest
import sympy as sp

from derivation import derive, expansion, scenarios
from derivation.symbols import E, delta, g, s
from numerics import cli
from numerics import coefficients as C
from problem import problems

NAMES = problems.names()
STEMS = {"integrands": ("integrands", "json"), "amplitude": ("amplitude_equation", "json"),
         "tex": ("derivation", "tex")}


def test_the_registry_has_the_papers_problem_first_and_the_scenarios_of_the_pipeline():
    assert NAMES[0] == problems.DEFAULT.name == "steady-shear"
    assert {"shear-free", "oscillatory-shear", "steady+oscillatory"} <= set(NAMES)


@pytest.mark.parametrize("name", NAMES)
def test_output_files_are_named_by_the_problem(name, tmp_path):
    p = problems.get(name)
    paths = derive.output_paths(tmp_path, p)
    assert {k: v.name for k, v in paths.items()} == {k: p.file_name(*st) for k, st in STEMS.items()}
    assert all(v.parent == tmp_path for v in paths.values())
    if p is problems.DEFAULT:       # the paper's files keep their names
        assert [v.name for v in paths.values()] == ["integrands.json", "amplitude_equation.json",
                                                     "derivation.tex"]


def test_no_two_problems_share_a_file():
    names = [v.name for n in NAMES for v in derive.output_paths(".", problems.get(n)).values()]
    assert len(set(names)) == len(names) == 3 * len(NAMES)


@pytest.mark.parametrize("name", NAMES)
def test_a_cached_derivation_restores_the_problems_files(name, tmp_path):
    """run() served from the local cache: the files it restores carry the problem's slug, and
    the command line (--scenario NAME) finds the same cache."""
    p = problems.get(name)
    out = tmp_path / "out"
    store = derive.cache_folder(out, derive.inputs_key(p))
    store.mkdir(parents=True)
    blobs = {k: f"{name} {k}\n".encode() for k in STEMS}
    for k, path in derive.output_paths(out, p).items():
        (store / path.name).write_bytes(blobs[k])
    res = derive.run(name, out_dir=out, stream=io.StringIO())
    assert res["cached"] and res["key"] == derive.inputs_key(p)
    assert sorted(f.name for f in out.iterdir() if f.is_file()) == \
        sorted(p.file_name(*st) for st in STEMS.values())
    for k, path in res["paths"].items():
        assert path.read_bytes() == blobs[k]
    for path in res["paths"].values():
        path.unlink()
    assert derive.main(["--scenario", name, "--out-dir", str(out)]) == 0
    assert all(path.read_bytes() == blobs[k] for k, path in res["paths"].items())


def test_shear_free_flag_is_the_shear_free_problem(tmp_path, capsys):
    p = problems.get("shear-free")
    out = tmp_path / "out"
    store = derive.cache_folder(out, derive.inputs_key(p))
    store.mkdir(parents=True)
    for path in derive.output_paths(out, p).values():
        (store / path.name).write_text("cached\n")
    assert derive.main(["--shear-free", "--out-dir", str(out)]) == 0
    assert (out / "integrands_shear_free.json").read_text() == "cached\n"
    assert not (out / "integrands.json").exists()
    capsys.readouterr()
    bad = tmp_path / "bad"
    assert derive.main(["--shear-free", "--scenario", "oscillatory-shear", "--out-dir", str(bad)]) == 2
    assert derive.main(["--scenario", "nonsense", "--out-dir", str(bad)]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 2 and all(e.startswith("derivation: error:") for e in err)
    assert "nonsense" in err[1] and "steady-shear" in err[1]
    assert not bad.exists()


def test_the_cache_key_holds_what_changes_the_derivation_and_nothing_else():
    keys = {n: derive.inputs_key(problems.get(n)) for n in NAMES}
    assert len(set(keys.values())) == len(NAMES)
    paper = problems.DEFAULT
    # name, slug, kernels, layout and description do not change what is derived
    renamed = dataclasses.replace(paper, name="renamed", slug="_renamed", kernels={},
                                  description="the same physics")
    assert derive.inputs_key(renamed) == keys[paper.name]
    # flows, actuation, drag law and order do
    changed = [paper.with_order(2),
               dataclasses.replace(paper, drag=problems.DragLaw(anisotropy=Fraction(1, 3))),
               dataclasses.replace(paper, actuation=problems.Actuation(kind="distributed")),
               dataclasses.replace(paper, flows=(dataclasses.replace(problems.STEADY_SHEAR,
                                                                     eps_power=Fraction(3, 2)),))]
    assert len({derive.inputs_key(q) for q in changed} | {keys[paper.name]}) == len(changed) + 1
    # plain JSON: no SymPy, no Fraction objects
    inputs = derive.derivation_inputs(problems.get("oscillatory-shear"))
    assert json.loads(json.dumps(inputs)) == inputs
    assert inputs["flows"][0]["eps_power"] == "3/2" and inputs["flows"][0]["time"] == "harmonic"


@pytest.mark.parametrize("name", NAMES)
def test_the_flow_is_the_sympy_translation_of_the_registry(name):
    """u_x = sum over flows of delta^(2p) r z (steady) or delta^(2p) r z (E P + 1/(E P))/2."""
    p = problems.get(name)
    scenarios.check(p)
    u = sp.expand(scenarios.ux(p))
    for f in p.flows:
        part = u.coeff(scenarios.reduced(f))
        power = 2 * f.eps_power         # delta = eps^(1/2): homogeneous of degree 2p in delta
        assert part != 0 and sp.expand(part.subs(delta, 2 * delta) - 2 ** int(power) * part) == 0
        assert part.has(E) == (f.time == "harmonic")
    assert (scenarios.flow(p) is None) == (not p.flows)


@pytest.mark.parametrize("name", NAMES)
def test_each_flow_forces_the_expansion_at_its_order(name):
    """The steady shear (eps^1/2) forces the O(eps^1/2) force balance with -g s e_x; a harmonic
    flow (eps^3/2) forces nothing before O(eps^3/2), and there its E^1 part -(h P/2) s e_x."""
    p = problems.get(name)
    o1, o2, o3 = expansion.orders(p)
    assert o1.equations["b"].forcing == ((-g * s if p.steady_shear else 0), 0, 0)
    for f in p.flows:
        r = scenarios.reduced(f)
        first = next(o.k for o in (o1, o2, o3)
                     if any(sp.sympify(x).has(r) for x in o.equations["b"].forcing))
        assert sp.Rational(first, 2) == f.eps_power, f.name
    h = [f for f in p.flows if f.time == "harmonic"]
    if h:
        fx = sp.expand(o3.equations["b"].forcing[0]).coeff(scenarios.reduced(h[0]))
        assert sp.expand(fx.coeff(E) + scenarios.P * s / 2) == 0


def test_a_problem_the_derivation_has_no_code_for_is_refused_before_anything_is_written(tmp_path):
    paper = problems.DEFAULT
    osc = problems.OSCILLATORY_SHEAR
    two = dataclasses.replace(osc, name="second", parameter="Go2", reduced="h2", detuning="det2")
    for q in (paper.with_order(3), dataclasses.replace(paper, actuation=problems.Actuation(kind="distributed")),
              problems.get("distributed-load").with_order(2),
              dataclasses.replace(paper, flows=(osc, two)),
              dataclasses.replace(paper, flows=(dataclasses.replace(osc, eps_power=Fraction(1, 2)),))):
        with pytest.raises(scenarios.NotDerivable):
            derive.run(q, out_dir=tmp_path / "out", force=True, stream=io.StringIO())
    assert not (tmp_path / "out").exists()


def _unwrapped(text):
    # argparse wraps help lines at spaces and after hyphens
    return " ".join(text.split()).replace("- ", "-")


def test_help_lists_every_problem():
    text = _unwrapped(derive._parser().format_help())
    assert all(n in text for n in NAMES)
    sub = next(a for a in cli._parser()._actions if a.dest == "command").choices["coefficients"]
    assert all(n in _unwrapped(sub.format_help()) for n in NAMES)


@pytest.mark.parametrize("name", NAMES)
def test_numerics_reads_and_writes_the_problems_files(name, tmp_path, monkeypatch, capsys):
    """--scenario NAME reads integrands<slug>.json beside the derived integrands and writes
    coefficients<slug>.json; by default every complex coefficient of the problem it has a tree for."""
    p = problems.get(name)
    monkeypatch.setattr(cli, "INTEGRANDS", tmp_path / "integrands.json")
    assert cli.main(["coefficients", "--scenario", name, "--digits", "5"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(tmp_path / p.file_name("integrands", "json")) in err
    # a document with a tree for every known coefficient: the problem's own are computed
    tree = ["num", "1"]
    doc = {"schema": 1, "drag": "c", "coefficients": {n: tree for n in cli.KNOWN[2:]}}
    (tmp_path / p.file_name("integrands", "json")).write_text(json.dumps(doc))
    args = cli._parser().parse_args(["coefficients", "--scenario", name, "--out-dir", str(tmp_path / "o")])
    req = cli._request(args)
    assert req["names"] == ["Lambda", *p.complex_parameters]
    assert req["filename"] == p.file_name("coefficients", "json")
    assert C.resolve_request(doc, None, Fraction(1, 2), problem=p) == req["names"]
