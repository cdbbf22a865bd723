"""The ball proof for power-series fields (numerics/proof/series.py, taylor_models.py): the tip
problems' enclosures contain the exponential-polynomial values, the distributed load's contain
the mpmath values, a wrong boundary row is caught, the remainder bounds bound."""
import json
import subprocess
import sys
from pathlib import Path

from mpmath import mp

import problem as P
from numerics import linear
from numerics import series as S
from numerics import series_values as SV
from numerics import trees as T
from numerics.proof import series as PS
from numerics.proof.digits import proven_digits
from numerics.proof.exact import _acb_exact, _arb_exact, acb, arb, flint

ROOT = Path(__file__).resolve().parents[2]
TIP = P.linear_problems("tip-follower-force")
DIST = P.linear_problems("distributed-follower-load")


def _json_ball(entry, n):
    """The set a value written to n digits stands for (half a unit of its last place, widened)."""
    with mp.workdps(n + 20):
        q = mp.mpf(10) ** (-n + 1) * (abs(mp.mpf(entry["re"])) + abs(mp.mpf(entry.get("im", 0))))
        z = mp.mpc(entry["re"], entry.get("im", 0))
        r = _arb_exact(q)
        return _acb_exact(z) + acb(arb(0, r), arb(0, r))


def test_tip_enclosures_by_series_contain_the_exponential_values():
    doc = T.load(ROOT / "generated" / "integrands.json")
    ref = json.loads((ROOT / "generated" / "coefficients.json").read_text())["values"]
    names = ["gamma", "xi_perp"]
    balls, claims, info = PS.enclose_series(doc, names, 30, linear=TIP)
    assert all(c["proven"] for c in claims), claims
    for k in ["Fc", "omega"] + names:
        assert acb(balls[k]).overlaps(_json_ball(ref[k], ref[k]["digits"])), k
        assert proven_digits(balls[k], 100) >= 30, k


def test_distributed_enclosures_contain_the_mpmath_values():
    doc = {"scenario": "distributed-load",
           "coefficients": T.load(ROOT / "generated" / "integrands.json")["coefficients"]}
    balls, claims, info = PS.enclose_series(doc, ["gamma"], 20)
    assert all(c["proven"] for c in claims)
    v = SV.values(doc, ["gamma"], 40)
    with flint.ctx.workdps(60):
        for k in ("Fc", "omega", "gamma"):
            assert acb(balls[k]).contains(_acb_exact(v[k])) or \
                acb(balls[k]).overlaps(_acb_exact(v[k]) + acb(arb(0, 1e-38), arb(0, 1e-38))), k
            assert proven_digits(balls[k], 100) >= 20, k


def test_a_wrong_boundary_row_is_not_proven():
    with mp.workdps(30), flint.ctx.workdps(30):
        Fc, w, _, _, N = PS.threshold_box(DIST["varphi"], 30)
        _, fields = PS.ball_solutions(DIST, {"varphi", "adjoint"}, Fc, w, N)
        good = PS._bvp_claims(DIST, fields, Fc, w)
        wrong = dict(DIST, adjoint=P.with_bc(DIST["adjoint"], 3, P.BC(1, ((P.ONE, 2),))))
        bad = PS._bvp_claims(wrong, fields, Fc, w)
    assert [c["proven"] for c in good] == [True, True]
    assert [c["proven"] for c in bad] == [True, False]


def test_ball_remainder_bounds_bound_the_longer_series():
    with flint.ctx.workdps(40):
        env = {"F": acb(76), "lambda": acb(0, 197)}
        polys, long = PS.ball_series(DIST["varphi"], env, [0, 0, 1, 0], 200)
        for N in (50, 90):
            tail = PS.ball_tails(long[:N + 1], polys)
            for j in range(4):
                dropped = sum((long[n] * S._ff(n, j) for n in range(N + 1, 201)), acb(0))
                assert abs(dropped).upper() <= tail(j)


def test_threshold_box_contains_the_dispersion_relations_threshold():
    with mp.workdps(40):
        ref = linear.threshold()
    with flint.ctx.workdps(40):
        Fc, w, box, contraction, _ = PS.threshold_box(P.MODE, 40)
    assert Fc.contains(_arb_exact(ref.Fc)) or Fc.overlaps(_arb_exact(ref.Fc) + arb(0, 1e-38))
    assert contraction < 1e-10 and proven_digits(Fc, 100) >= 33 and proven_digits(w, 100) >= 33


def test_cli_prove_for_the_distributed_load_lists_what_is_not_proven(tmp_path):
    doc = dict(json.loads((ROOT / "generated" / "integrands.json").read_text()),
               scenario="distributed-load")
    path = tmp_path / "integrands_distributed_load.json"
    path.write_text(json.dumps(doc))
    r = subprocess.run([sys.executable, "-m", "numerics", "coefficients", "--scenario",
                        "distributed-load", "--integrands", str(path), "--digits", "12",
                        "--only", "gamma", "--prove", "--json"],
                       capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert r.returncode == 0, r.stderr
    proof = json.loads(r.stdout)["provenance"]["proof"]
    assert proof["ok"] and all(v["ok"] for v in proof["values"].values())
    assert any("first crossing" in a["claim"] and not a["proven"] for a in proof["assumptions"])
