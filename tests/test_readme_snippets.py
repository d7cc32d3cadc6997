"""Every Python snippet of README.md runs as written (a user's review found one that did not: a
name used but not imported), each in its own process, in a folder that holds what the README
assumes: dist/CurveSquealWheel.fmu (this session's build) and my_wheel.csv (the built-in base)."""
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

README = Path(__file__).resolve().parent.parent / "README.md"
BLOCKS = re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), re.S)


def test_the_readme_has_the_snippets_this_test_expects():
    assert len(BLOCKS) >= 5   # library, fmpy, fmpy with inputs, libcosimpy, own modal base


@pytest.mark.parametrize("k", range(len(BLOCKS)))
def test_a_readme_snippet_runs_as_written(fmus, tmp_path, k):
    from squeal_model import default_base
    (tmp_path / "dist").mkdir()
    shutil.copy(fmus["fmi2"], tmp_path / "dist" / "CurveSquealWheel.fmu")
    (tmp_path / "my_wheel.csv").write_text(default_base().to_csv_text())
    (tmp_path / "snippet.py").write_text(BLOCKS[k])
    env = dict(os.environ, MPLBACKEND="Agg")
    proc = subprocess.run([sys.executable, "snippet.py"], cwd=tmp_path, capture_output=True, text=True, timeout=600,
                          env=env)
    assert proc.returncode == 0, f"README snippet {k}:\n{BLOCKS[k]}\n{proc.stderr[-3000:]}"
    assert "Warning" not in proc.stdout + proc.stderr, proc.stdout + proc.stderr   # e.g. fmpy's missing input
