"""``generated/`` holds only what the pipeline writes, and regenerating it reproduces it.

The whole pipeline (derivation with and without shear, coefficients at the committed precision,
C emission) is rerun from scratch into a temporary folder; every committed artefact must come out
byte for byte identical (artefacts carry no run times or dates), apart from where the integrands
were read from, which is bookkeeping of the run (the integrands' sha256 is compared).
"""
import json
import subprocess
import sys
from pathlib import Path

import pytest

from problem import problems

ROOT = Path(__file__).resolve().parents[2]
GENERATED = ROOT / "generated"
NOT_ARTEFACTS = {"cache", "lib"}          # content-hash caches, never committed


def _run(*args):
    proc = subprocess.run([sys.executable, "-m", *args], cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 0, f"{' '.join(args)} failed:\n{proc.stderr}"
    return proc


def _committed():
    return sorted(p.name for p in GENERATED.iterdir() if p.name not in NOT_ARTEFACTS)


def _essential(path):
    """An artefact's bytes, except where a coefficient run read its integrands from."""
    if path.name.startswith("coefficients") and path.suffix == ".json":
        doc = json.loads(path.read_text())
        # where the integrands were read from is bookkeeping; which integrands (sha256) is not
        doc.get("inputs", {}).pop("integrands", None)
        return doc
    return path.read_bytes()


@pytest.fixture(scope="module")
def regenerated(derived):
    out, _ = derived
    # regenerate exactly the main job's request recorded in the file (digits, proof)
    committed = json.loads((GENERATED / "coefficients.json").read_text())
    proved = ["--prove"] if "proof" in committed["provenance"] else []
    _run("numerics", "coefficients", "--digits", str(committed["inputs"]["digits"]), *proved,
         "--integrands", str(out / "integrands.json"), "--out-dir", str(out))
    _run("codegen", "emit", "--equation", str(out / "amplitude_equation.json"), "--out-dir", str(out))
    # the oscillatory-shear scenario's main-job files (derive, coefficients, forced kernel)
    scn = "oscillatory-shear"
    _run("derivation", "derive", "--scenario", scn, "--out-dir", str(out), "--force")
    osc = json.loads((GENERATED / "coefficients_oscillatory_shear.json").read_text())
    _run("numerics", "coefficients", "--scenario", scn, "--digits", str(osc["inputs"]["digits"]),
         *(["--prove"] if "proof" in osc["provenance"] else []),
         "--integrands", str(out / "integrands_oscillatory_shear.json"), "--out-dir", str(out))
    # the distributed load's (derive, coefficients on its series fields, kernels)
    scn = "distributed-load"
    _run("derivation", "derive", "--scenario", scn, "--out-dir", str(out), "--force")
    dist = json.loads((GENERATED / "coefficients_distributed_load.json").read_text())
    _run("numerics", "coefficients", "--scenario", scn, "--digits", str(dist["inputs"]["digits"]),
         *(["--prove"] if "proof" in dist["provenance"] else []),
         "--integrands", str(out / "integrands_distributed_load.json"), "--out-dir", str(out))
    for problem in ("shear-free", "oscillatory-shear", "distributed-load"):
        # each problem's kernels, from its file
        _run("codegen", "emit", "--scenario", problem, "--equation",
             str(out / problems.get(problem).file_name("amplitude_equation", "json")),
             "--out-dir", str(out))
    # the next order of the paper's problem (derivation/next_order.py), its coefficients, kernels
    _run("derivation", "derive", "--order", "2", "--out-dir", str(out), "--force")
    two = json.loads((GENERATED / "coefficients_order2.json").read_text())
    _run("numerics", "coefficients", "--order", "2", "--digits", str(two["inputs"]["digits"]),
         "--integrands", str(out / "integrands_order2.json"), "--out-dir", str(out))
    _run("codegen", "emit", "--equation", str(out / "amplitude_equation_order2.json"),
         "--kernel", "full_order2", "--kernel", "planar_order2", "--out-dir", str(out))
    return out


def test_generated_holds_only_pipeline_outputs(regenerated):
    made = sorted(p.name for p in regenerated.iterdir() if p.name not in NOT_ARTEFACTS)
    assert _committed() == made


@pytest.mark.parametrize("name", _committed())
def test_regenerating_reproduces_artefact(regenerated, name):
    assert _essential(regenerated / name) == _essential(GENERATED / name), (
        f"generated/{name} differs from what the pipeline writes: run `make derive` "
        "(never edit generated/ by hand)")


def test_committed_coefficients_are_the_full_set():
    """The committed coefficients.json is the main job's output (every coefficient, drag 1/2)."""
    doc = json.loads((GENERATED / "coefficients.json").read_text())
    hint = ("generated/coefficients.json holds a subset or variant request "
            f"({doc['inputs']}); `make derive` restores the main job's output (from cache)")
    assert doc["inputs"]["only"] is None and not doc["inputs"]["shear_free"], hint
    assert doc["inputs"]["drag"] == "1/2", hint
    assert set(doc["values"]) >= {"Fc", "omega", "alpha", "beta", "gamma", "xi_par", "xi_perp"}
