"""The ``wheel`` command: JSON keys, the base it writes, bad options exit 2 naming the option."""
import json
import subprocess
import sys

import pytest


def _run(*args):
    return subprocess.run([sys.executable, "-m", "squeal_model", "wheel", *args], capture_output=True, text=True,
                          timeout=300)


def test_generic_json(tmp_path):
    out = tmp_path / "b.csv"
    r = _run("--generic", "--json", "--harmonics", "0:3", "--fmax", "2500", "--out", str(out))
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["modes"]
    for m in d["modes"]:
        assert set(m) >= {"name", "n", "circles", "family", "frequency_hz", "modal_mass_kg", "phi"}
        assert m["modal_mass_kg"] == pytest.approx(1.0)
    names = [m["name"] for m in d["modes"]]
    assert {"0L2", "0L3"} <= set(names)
    assert "phi@-0.05" in out.read_text()


@pytest.mark.parametrize("args, option", [
    (["--generic", "--poisson-ratio", "0.7"], "--poisson-ratio"),
    (["--generic", "--harmonics", "2:x"], "--harmonics"),
    (["--generic", "--contact-position", "0.2"], "--contact-position"),
    (["--generic", "--fmax", "nan"], "--fmax"),
    (["--profile", "/nonexistent/profile.csv"], "profile"),
])
def test_bad_option_exits_2(args, option):
    r = _run(*args)
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert option in r.stderr and "Traceback" not in r.stderr
