"""``python -m validation refine-map``: the validity map's open points resolved by Newton's method.

On a small synthetic map (an undetermined point between steady neighbours, in the linearly
stable region) the point is resolved to the steady deflection by continuation of the
neighbours' state, written atomically into its ``refined`` field with the rest of the file
kept; the figure draws it as resolved; the neighbour and candidate rules; bad input refused in
one line with nothing written.
"""
from __future__ import annotations

import json

import pytest

from fullmodel import validity as fv
from validation import cli, refine


def _entry(dF, G, state, settled=True, predicted="steady deflection"):
    return {"dF": dF, "G": G, "N": 12, "steps_per_period": 16, "t_end": 30.0, "settle_tol": 1e-4,
            "state": state, "settled": settled, "predicted": predicted, "failed": None,
            "start": {"kind": "generic"}, "errors": {"amplitude": None, "frequency": None},
            "resolution_check": None, "method": "time integration"}


def _map():
    return {"schema": fv.MAP_SCHEMA, "meaning": {"runs": "synthetic"},
            "thresholds": {"W": 0.0069, "par": 0.0067, "perp": 0.0025},
            "runs": [_entry(0.05, 6.0, "steady deflection"),
                     _entry(0.05, 7.5, "undetermined", settled=False),
                     _entry(0.05, 9.0, "steady deflection")]}


def test_neighbours_and_candidates_follow_the_grid():
    runs = [_entry(0.05, 1.5, "elliptical whirling"), _entry(0.05, 3.0, "undetermined", False),
            _entry(0.05, 4.5, "undetermined", False), _entry(0.05, 6.0, "steady deflection"),
            _entry(0.1, 3.0, "elliptical whirling"), _entry(0.1, 4.5, "transverse beating")]
    open_ = refine.open_points(runs)
    assert [(e["dF"], e["G"]) for e in open_] == [(0.05, 3.0), (0.05, 4.5)]
    # an undetermined neighbour is skipped: the nearest with a state on each side
    near = refine.neighbours(open_[0], runs)
    assert {(e["dF"], e["G"]) for e in near} == {(0.05, 1.5), (0.05, 6.0), (0.1, 3.0)}
    kinds = dict(refine.candidate_states(open_[1], runs))
    assert set(kinds) == {"elliptical", "steady", "transverse"}
    assert kinds["transverse"] == [{"dF": 0.1, "G": 4.5, "state": "transverse beating"}]


def test_refine_map_resolves_a_point_between_steady_neighbours(tmp_path, capsys):
    f = tmp_path / "map.json"
    doc = _map()
    f.write_text(json.dumps(doc))
    assert cli.main(["refine-map", "--map-data", str(f)]) == 0
    assert "dF = 0.05, G = 7.5: steady deflection" in capsys.readouterr().out
    new = json.loads(f.read_text())
    assert new["schema"] == fv.MAP_SCHEMA and "refined" in new["meaning"]
    ref = new["runs"][1]["refined"]
    assert ref["state"] == "steady deflection" and ref["stable"] is True
    assert ref["method"].startswith("steady state by Newton")
    (cand,) = ref["candidates"]
    assert cand["kind"] == "steady" and cand["stability"] == "stable"
    assert cand["leading"] < -2 * cand["leading_error"]
    assert {(n["dF"], n["G"]) for n in cand["neighbours"]} == {(0.05, 6.0), (0.05, 9.0)}
    # the run's own verdict is kept; the settled points are untouched
    assert new["runs"][1]["state"] == "undetermined" and not new["runs"][1]["settled"]
    assert new["runs"][0] == doc["runs"][0] and new["runs"][2] == doc["runs"][2]
    # the figure draws it as resolved, with the resolved state
    rows = fv.table(fv.load_map_data(f))
    row = [r for r in rows if r["G"] == 7.5][0]
    assert row["resolved"] and row["cls"] == "predicted state"
    assert row["state"] == "steady deflection"
    import matplotlib.pyplot as plt
    fig = fv.validity_fig(fv.load_map_data(f))
    try:
        assert "1 resolved by Newton's method" in fig.axes[2].get_title()
    finally:
        plt.close(fig)
    # a second call has nothing to resolve and leaves the file as it is
    before = f.read_bytes()
    assert cli.main(["refine-map", "--map-data", str(f)]) == 0
    assert "nothing to resolve" in capsys.readouterr().out
    assert f.read_bytes() == before


def test_an_open_point_without_neighbours_stays_undetermined():
    runs = [_entry(0.05, 7.5, "undetermined", settled=False)]
    ref = refine.resolve(runs[0], runs)
    assert ref["state"] == "undetermined" and ref["stable"] is None
    assert ref["candidates"] == [] and "no neighbour" in ref["reason"]


@pytest.mark.parametrize("make, argv, contains", [
    (None, ["--map-data", "{d}/missing.json"], "no such file"),
    ("schema2", ["--map-data", "{f}"], "schema"),
    ("notjson", ["--map-data", "{f}"], "not JSON"),
    ("good", ["--map-data", "{f}", "--records", "{d}/nowhere"], "not a folder"),
])
def test_bad_input_one_line_exit_2_nothing_written(tmp_path, capsys, make, argv, contains):
    f = tmp_path / "map.json"
    text = {"schema2": json.dumps(dict(_map(), schema=2)), "notjson": "{",
            "good": json.dumps(_map())}.get(make)
    if text is not None:
        f.write_text(text)
    argv = [a.format(d=tmp_path, f=f) for a in argv]
    assert cli.main(["refine-map", *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("validation: error:") and contains in err[0]
    assert (f.read_text() if f.exists() else None) == text


def test_a_point_with_its_runs_final_state_is_refined_from_it():
    """A sweep record of the point (same configuration) with its final state: refined from it."""
    from fullmodel import sweep as fs
    config = {"N": 12, "steps_per_period": 8, "window_periods": 2, "settle_tol": 1e-4,
              "t_end": 3.0}
    result = fs.compute_run({"dF": 0.2, "G": 0.0, "config": config})
    assert not result["verdict"]["settled"] and result["final_state"] is not None
    rec = {"params": {"dF": 0.2, "G": 0.0, "config": config}, "result": result}
    entry = dict(_entry(0.2, 0.0, "undetermined", settled=False, predicted="circular whirling"),
                 steps_per_period=8, t_end=3.0)
    ref = refine.resolve(entry, [entry], records=[rec])
    (cand,) = ref["candidates"]
    assert cand["kind"] == "run end" and cand["method"].startswith("the run's final state")
    assert ref["state"] == "circular whirling" and ref["stable"] is True
    assert cand["leading"] < -2 * cand["leading_error"]
    # a record of another configuration is not this point's run
    other = dict(rec, result=dict(result, config=dict(result["config"], t_end=60.0)))
    assert refine.resolve(entry, [entry], records=[other])["candidates"] == []
