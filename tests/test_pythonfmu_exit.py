"""pythonfmu's exit-time use-after-free in a Python master (docs/c_hosts.md) and the recipe the
test session applies (conftest.py, fmu_helpers.finalize_loaded_pythonfmu): a Python process that
ran the pythonfmu FMU through fmpy and calls finalizePythonInterpreter() before it exits shows
no invalid access in pythonfmu's library destructor under valgrind."""
import os
import subprocess
import sys
from pathlib import Path

import pytest

from tools import require

SCRIPT = """
import sys
sys.path.insert(0, {tests!r})
from fmpy import extract, simulate_fmu
from fmu_helpers import finalize_loaded_pythonfmu
d = extract({fmu!r}, {out!r})
r = simulate_fmu(d, stop_time=0.002, output_interval=1e-4, start_values={{"initial_condition": "0L2"}})
print("samples", len(r))
if {finalize}:
    print("finalized", finalize_loaded_pythonfmu())
"""


@pytest.mark.parametrize("finalize", [False, True])
def test_the_recipe_removes_pythonfmus_invalid_access_at_exit(fmus, tmp_path, finalize):
    """Without the call valgrind sees pythonfmu 0.7's invalid access (if a pythonfmu release fixes
    it, this case fails and the recipe can go); with it, none."""
    valgrind = require("valgrind")
    script = tmp_path / "run.py"
    script.write_text(SCRIPT.format(tests=str(Path(__file__).parent), fmu=str(fmus["python"]),
                                    out=str(tmp_path / "x"), finalize=finalize))
    env = dict(os.environ, PYTHONMALLOC="malloc")
    proc = subprocess.run([valgrind, "--quiet", sys.executable, str(script)], capture_output=True, text=True,
                          env=env, timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "samples 21" in proc.stdout and ("finalized ['" in proc.stdout) == finalize
    bad = [b for b in proc.stderr.split("Invalid ")[1:] if "finalizePythonInterpreter" in b.split("Address")[0]]
    if finalize:
        assert not bad, bad[0][:1500]
    else:
        assert bad, proc.stderr[-2000:]
