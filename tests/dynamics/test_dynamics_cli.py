"""``python -m dynamics``: thresholds, states, run, figures; bad input -> one line, exit 2."""
from __future__ import annotations

import json
import subprocess
import sys

import pytest

from dynamics import cli
from dynamics.coefficients import DEFAULT_PATH

from fixtures.paper_values import coefficients_document  # noqa: E402

PAPER = coefficients_document()


def test_thresholds_json(coef_file, capsys):
    assert cli.main(["--coefficients", coef_file, "thresholds", "--G", "1", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    th = doc["thresholds"]
    assert set(th) == {"dF_par", "dF_perp", "dF_W", "dF_W_minus_dF_par"}
    # digits limited by the coefficients' (5-6 verified digits), and no more digits printed
    for v in th.values():
        assert 1 <= v["digits"] <= 6
        assert len(v["value"].replace("0.", "", 1).lstrip("0").replace(".", "")) <= v["digits"]
    assert 0 < float(th["dF_perp"]["value"]) < float(th["dF_par"]["value"])


def test_thresholds_scale_with_G2(coef_file, capsys):
    cli.main(["--coefficients", coef_file, "thresholds", "--G", "1", "--json"])
    one = json.loads(capsys.readouterr().out)["thresholds"]
    cli.main(["--coefficients", coef_file, "thresholds", "--G", "3", "--json"])
    three = json.loads(capsys.readouterr().out)["thresholds"]
    for k in one:
        assert abs(float(three[k]["value"]) / float(one[k]["value"]) - 9) < 9 * 10.0 ** (1 - one[k]["digits"])


def test_states_json(coef_file, capsys):
    assert cli.main(["--coefficients", coef_file, "states", "--dF", "0.02", "--G", "1", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    names = [s["name"] for s in doc["states"]]
    assert names[0] == "steady deflection" and len(names) == 5
    ew = doc["states"][3]
    assert ew["stable"] and ew["goldstone"] is not None and len(ew["growth_rates"]) == 4
    assert abs(complex(*ew["goldstone"])) < 1e-15
    # printed numbers carry no more than the stated digits
    for st in doc["states"]:
        assert 1 <= st["digits"] <= cli.DOUBLE_DIGITS
        for part in sum(st["A"], []):
            assert len(repr(part).split("e")[0].replace("-", "").replace(".", "").strip("0")) <= st["digits"]
        q = st["rate_precision"]
        for part in sum(st["growth_rates"], []) + [st["nu"]]:
            assert abs(round(part / q) - part / q) < 1e-3


def test_states_claim_no_more_digits_than_the_coefficients_have(coef_file, capsys):
    """With the paper's printed coefficients (5-6 digits) no state can be known to more digits."""
    cli.main(["--coefficients", coef_file, "states", "--dF", "0.02", "--G", "1", "--json"])
    doc = json.loads(capsys.readouterr().out)
    assert all(s["digits"] <= 5 for s in doc["states"])


def test_states_digits_drop_near_a_hopf_point(capsys):
    """Longitudinal beating just above dF_par is ill-conditioned (B ~ (dF - dF_par)^(1/2)):
    fewer digits are claimed there than far from it (50-digit coefficients: double precision is
    the limit far from it)."""
    from dynamics import closed_forms as cf
    from dynamics.coefficients import load
    coef_file = str(DEFAULT_PATH)
    lp = cf.dF_par(load(coef_file))
    digits = {}
    for dF in (lp * (1 + 1e-8), 0.02):
        cli.main(["--coefficients", coef_file, "states", "--dF", repr(dF), "--G", "1", "--json"])
        doc = json.loads(capsys.readouterr().out)
        digits[dF] = next(s["digits"] for s in doc["states"] if s["name"] == "longitudinal beating")
    assert digits[0.02] == cli.DOUBLE_DIGITS and digits[lp * (1 + 1e-8)] <= 9


@pytest.mark.parametrize("argv", [
    ["states", "--dF", "abc", "--G", "1"],
    ["states", "--dF", "nan", "--G", "1"],
    ["states", "--dF", "0.01", "--G", "-1"],
    ["thresholds", "--G", "x"],
    ["run", "--dF", "1", "--G", "1", "--A0", "1,2"],
    ["frobnicate"],
    [],
])
def test_bad_input_one_line_exit_2(coef_file, argv, capsys):
    assert cli.main(["--coefficients", coef_file] + argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("dynamics: error:")


def test_missing_coefficients_exit_2(tmp_path, capsys):
    assert cli.main(["--coefficients", str(tmp_path / "none.json"), "thresholds"]) == 2
    assert "make derive" in capsys.readouterr().err


def test_module_entry_point(coef_file):
    p = subprocess.run([sys.executable, "-m", "dynamics", "--coefficients", coef_file,
                        "thresholds", "--G", "1"], capture_output=True, text=True, timeout=60)
    assert p.returncode == 0 and "dF_W" in p.stdout and "digits verified" in p.stdout


def test_run_command(coef_file, capsys):
    assert cli.main(["--coefficients", coef_file, "run", "--dF", "1", "--G", "0", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["converged"] and doc["attractor"].endswith("circular whirling")


def test_figure5_written(tmp_path):
    from dynamics import figures
    from dynamics.coefficients import load
    saved = figures.fig5(load(), tmp_path)
    assert [s for _, s in saved] == ["wrote", "wrote"]
    paths = [p for p, _ in saved]
    assert {p.suffix for p in paths} == {".png", ".pdf"} and all(p.stat().st_size > 1000 for p in paths)
    # the same data again: nothing rewritten
    assert [s for _, s in figures.fig5(load(), tmp_path)] == ["unchanged", "unchanged"]


def test_figures_command_says_wrote_then_unchanged(tmp_path, monkeypatch, capsys):
    """What ``figures`` prints per file is what happened to it, also for a writer that returns
    bare paths (the oscillatory shear's): one cheap figure of each kind."""
    import matplotlib.pyplot as plt

    from artifacts.figures import save
    from dynamics import actuation_figures, figures, response_figures

    def forced_stub(c, out, *a, **k):
        fig, ax = plt.subplots()
        ax.plot([0, 1], [0, 1])
        try:
            return [p for p, _ in save(fig, out, "stub")]
        finally:
            plt.close(fig)
    def actuation_stub(c, out, *a, **k):
        fig, ax = plt.subplots()
        ax.plot([0, 1], [1, 0])
        try:
            return save(fig, out, "stub_actuation")
        finally:
            plt.close(fig)
    monkeypatch.setattr(figures, "BUILDERS", {"fig6b": figures.BUILDERS["fig6b"]})
    monkeypatch.setattr(response_figures, "make_all", forced_stub)
    monkeypatch.setattr(actuation_figures, "make_all", actuation_stub)
    out = tmp_path / "figs"
    for status in ("wrote", "unchanged"):
        assert cli.main(["figures", "--out-dir", str(out)]) == 0
        lines = [ln for ln in capsys.readouterr().out.splitlines() if ln.endswith((".png", ".pdf"))]
        assert len(lines) == 6 and all(ln.startswith(f"dynamics: {status} ") for ln in lines), lines
