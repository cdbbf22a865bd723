"""``python -m fullmodel run`` and ``sweep``: JSON report, bad input, Ctrl-C."""
import json

import pytest

from fullmodel import cli, runs

TINY = ["--N", "12", "--steps-per-period", "8", "--t-end", "0.3", "--window", "2"]


def test_run_json_reports_each_number_beside_the_prediction(capsys):
    assert cli.main(["run", "--dF", "0.1", "--G", "0", "--json"] + TINY) == 0
    def no_nan(token):
        raise AssertionError(f"non-standard JSON token {token}")
    data = json.loads(capsys.readouterr().out, parse_constant=no_nan)
    assert data["amplitude_equation_state"] == "circular whirling"
    assert data["state"] in ("circular whirling", "undetermined")
    q = data["quantities"]
    for k in ("semi_major", "semi_minor", "eccentricity", "angle_deg", "nu", "modA"):
        assert {"value", "amplitude_equation", "meaning", "digits", "uncertainty"} <= set(q[k])
    assert q["semi_major"]["relative_difference"] < 0.05
    assert "tolerance-based" in data["digits_from"]


@pytest.mark.parametrize("argv", [
    ["run", "--dF", "nan", "--G", "0"],
    ["run", "--dF", "0.1", "--G", "-1"],
    ["run", "--dF", "0.1", "--G", "1", "--N", "5"],
    ["run", "--dF", "0.1", "--G", "1", "--steps-per-period", "3"],
    ["sweep", "--dF", "0.1:1", "--G", "0:1:2"],
    ["sweep", "--dF", "0.1:1:x", "--G", "0:1:2"],
    ["sweep", "--dF", "0.1:1:3", "--G", "-1:1:2"],
])
def test_bad_input_is_one_line_exit_2_nothing_written(argv, tmp_path, capsys):
    out = tmp_path / "o"
    assert cli.main(argv + ["--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("fullmodel: error: ")
    assert not out.exists()


def test_ctrl_c_is_one_line_exit_130(monkeypatch, capsys):
    def interrupted(*a, **k):
        raise KeyboardInterrupt
    monkeypatch.setattr(runs, "run", interrupted)
    assert cli.main(["run", "--dF", "0.1", "--G", "0"] + TINY) == 130
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "interrupted" in err[0]
