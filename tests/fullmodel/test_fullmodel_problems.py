"""The full model takes the registered Problem: every problem is handled or refused in one line by
every subcommand of ``python -m fullmodel`` (cheap cases only: refusals and G = 0 eigenvalues)."""
from dataclasses import replace

import pytest

from fullmodel import cli, setup
from problem import problems

#: the cheapest valid request of each subcommand (the run is never reached when refused)
REQUESTS = {
    "coefficients": ["coefficients"],
    "eigenvalues": ["eigenvalues", "--F", "10", "--N", "16", "--k", "1"],
    "thresholds": ["thresholds", "--G", "0"],
    "figures": ["figures", "--out-dir", "{tmp}/figs"],
    "run": ["run", "--dF", "0.1", "--G", "0"],
    "sweep": ["sweep", "--dF", "0.1", "--G", "0", "--out-dir", "{tmp}/sweep"],
    "orbit": ["orbit", "--dF", "0.1", "--G", "0", "--kind", "whirling"],
    "continue": ["continue", "--dF", "0.1", "--G", "0:1", "--out-dir", "{tmp}/branches"],
}


def _main(capsys, tmp_path, argv):
    rc = cli.main([a.format(tmp=tmp_path) for a in argv])
    out, err = capsys.readouterr()
    return rc, out, err


def test_every_subcommand_takes_a_scenario_and_states_its_needs():
    parser, _ = cli.build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    names = {n for n in sub.choices if not n.startswith("_")}   # tests may register probes
    assert names == set(setup.COMMANDS) == set(REQUESTS)
    for name in names:
        opt = next(a for a in sub.choices[name]._actions if a.dest == "scenario")
        assert opt.default == "steady-shear"


@pytest.mark.parametrize("command", setup.COMMANDS)
@pytest.mark.parametrize("name", problems.names())
def test_each_problem_handled_or_refused_in_one_line(capsys, tmp_path, command, name):
    why = setup.refusal(setup.setup(name), command, [0.0])
    argv = REQUESTS[command] + ["--scenario", name]
    if why is None and command != "eigenvalues":
        # handled: answering costs seconds to minutes (the subcommand's own tests run it); here
        # the handler's first step, which refuses or passes the problem on with its drag default
        from argparse import Namespace
        from fullmodel.commands import problem_setup
        args = Namespace(scenario=name, drag=None)
        assert problem_setup(args, command, [0.0]).problem is problems.get(name)
        assert args.drag == float(problems.get(name).drag.anisotropy)
        return
    rc, out, err = _main(capsys, tmp_path, argv)
    if why is None:                       # eigenvalues at G = 0: computed
        assert rc == 0, err
        assert "in-plane block" in out
    else:
        assert rc == 2 and out == ""
        assert err == f"fullmodel: error: {why}\n"
        assert list(tmp_path.iterdir()) == []


def _with_G(command):
    """The cheapest request of ``command`` with a nonzero steady shear rate."""
    argv = list(REQUESTS[command][1:])
    if "--G" in argv:
        argv[argv.index("--G") + 1] = "1"
    else:
        argv += ["--G", "1"]
    return argv


def test_nonzero_shear_refused_without_a_steady_flow(capsys, tmp_path):
    for command in ("eigenvalues", "thresholds", "run", "sweep"):
        rc, out, err = _main(capsys, tmp_path, [command] + _with_G(command)
                             + ["--scenario", "shear-free"])
        assert rc == 2 and out == "", command
        assert err == "fullmodel: error: --scenario shear-free has no steady shear: --G must be 0 " \
                      "(got 1)\n"
    assert list(tmp_path.iterdir()) == []


def test_every_actuation_of_the_problems_is_discretised():
    from fullmodel import model
    assert set(model.ACTUATIONS) == set(problems.ACTUATION_KINDS)
    assert setup.setup("distributed-load").actuation == model.DISTRIBUTED
    assert setup.setup("steady-shear").actuation == model.TIP


def test_other_physics_refused_naming_what_is_supported():
    with pytest.raises(setup.Unsupported, match=r"supported: resistive-force\)$"):
        setup.setup(replace(problems.DEFAULT, drag=problems.DragLaw(kind="slender-body")))


def test_the_problem_gives_the_drag_default():
    from fractions import Fraction

    from fullmodel import runs
    assert runs.DRAG_C == setup.DRAG_C == float(problems.DEFAULT.drag.anisotropy) == 0.5
    third = replace(problems.DEFAULT, drag=problems.DragLaw(anisotropy=Fraction(1, 3)))
    assert setup.default_drag(third) == 1 / 3


def test_the_imposed_flow_is_built_from_the_problem_s_flows():
    """a(t) = G + G_o cos(Omega t) for both flows; a steady flow alone gives G at every t."""
    import math
    both = setup.setup("steady+oscillatory")
    assert setup.shear_amplitude(both, 0.7, G=2.0, Go=0.5, Omega=3.0) == 2.0 + 0.5 * math.cos(2.1)
    assert setup.shear_amplitude(setup.setup("steady-shear"), 5.0, G=2.0, Go=0.5, Omega=3.0) == 2.0
    with pytest.raises(setup.Unsupported, match="no steady shear"):
        setup.shear_amplitude(setup.setup("oscillatory-shear"), 0.0, G=1.0)
