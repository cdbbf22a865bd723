"""The layout is the pipeline: each stage imports nothing of a later stage (data flows one way).

derivation (SymPy) -> numerics (mpmath, balls) -> codegen (C) -> dynamics, with fullmodel an
independent check that imports none of them.  Shared rooms every stage may use: artifacts
(files and hashes) and problem (the problem's data).  crosscheck (hand-typed appendix forms) is
read by tests and by the numerics' explicit ``--integrands reference`` route only.
"""
import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

#: stage -> the packages it must never import (in library code)
FORBIDDEN = {
    "derivation": ["numerics", "codegen", "dynamics", "fullmodel", "crosscheck"],
    "numerics": ["derivation", "codegen", "dynamics", "fullmodel"],
    "codegen": ["derivation", "numerics", "dynamics", "fullmodel", "crosscheck"],
    "dynamics": ["derivation", "fullmodel", "crosscheck"],
    "fullmodel": ["derivation", "numerics", "codegen", "dynamics", "crosscheck", "problem"],
}

_PROBE = """
import importlib, json, pkgutil, sys
pkg = importlib.import_module(sys.argv[1])
mods = [m.name for m in pkgutil.iter_modules(pkg.__path__, pkg.__name__ + ".")
        if not m.name.endswith("__main__")]
for m in mods:
    importlib.import_module(m)
print(json.dumps({"modules": mods, "loaded": sorted({k.split(".")[0] for k in sys.modules})}))
"""


@pytest.mark.parametrize("stage", sorted(FORBIDDEN))
def test_a_stage_imports_no_later_stage(stage):
    r = subprocess.run([sys.executable, "-c", _PROBE, stage], cwd=ROOT, capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    got = json.loads(r.stdout.strip().splitlines()[-1])
    assert got["modules"], f"{stage} has no modules"
    bad = sorted(set(FORBIDDEN[stage]) & set(got["loaded"]))
    assert not bad, f"importing every module of {stage} loads {bad}"


def test_the_derivation_command_imports_no_later_stage(derived):
    """`python -m derivation derive` (served from the session's cache here) loads no later stage."""
    tmp_path = derived[0]
    code = ("import runpy, sys; sys.argv = ['derivation', 'derive', '--out', %r]\n"
            "try:\n    runpy.run_module('derivation', run_name='__main__')\n"
            "except SystemExit:\n    pass\n"
            "print(sorted({k.split('.')[0] for k in sys.modules}))" % str(tmp_path))
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, r.stderr
    loaded = r.stdout.strip().splitlines()[-1]
    for later in FORBIDDEN["derivation"]:
        assert f"'{later}'" not in loaded, later
