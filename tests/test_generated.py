"""``generated/`` holds only what the pipeline writes, and regenerating it reproduces it.

The whole pipeline (derivation with and without shear, coefficients at the committed precision,
C emission) is rerun from scratch into a temporary folder; every committed artefact must come out
identical, apart from the ``provenance`` block (run times, dates, versions) that records how it
was made rather than what it is.
"""
import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
GENERATED = ROOT / "generated"
NOT_ARTEFACTS = {"cache", "lib"}          # content-hash caches, never committed


def _run(*args):
    proc = subprocess.run([sys.executable, "-m", *args], cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 0, f"{' '.join(args)} failed:\n{proc.stderr}"
    return proc


def _committed():
    return sorted(p.name for p in GENERATED.iterdir() if p.name not in NOT_ARTEFACTS)


def _essential(path):
    """The part of an artefact that states a result (JSON without its provenance block)."""
    if path.suffix == ".json":
        doc = json.loads(path.read_text())
        doc.pop("provenance", None)
        # where the integrands were read from is bookkeeping; which integrands (sha256) is not
        doc.get("inputs", {}).pop("integrands", None)
        return doc
    return path.read_text()


@pytest.fixture(scope="module")
def regenerated(tmp_path_factory):
    out = tmp_path_factory.mktemp("generated")
    _run("derivation", "derive", "--out", str(out), "--force")
    _run("derivation", "derive", "--shear-free", "--out", str(out), "--force")
    # regenerate exactly the request recorded in the file (digits, drag, subset, shear-free)
    committed = json.loads((GENERATED / "coefficients.json").read_text())["inputs"]
    extra = (["--only", ",".join(committed["only"])] if committed.get("only") else []) + \
        (["--shear-free"] if committed.get("shear_free") else [])
    _run("derivation", "coefficients", "--digits", str(committed["digits"]),
         "--drag", committed["drag"], "--integrands", str(out / "integrands.json"), "--out", str(out),
         *extra)
    _run("codegen", "emit", "--equation", str(out / "amplitude_equation.json"), "--out", str(out))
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
