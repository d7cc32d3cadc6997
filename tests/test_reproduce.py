"""The main job: cases through the FMU, summary and report."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from squeal_model import IntegrationSettings, analyse, simulate
from squeal_model.report.reproduce import reproduce, run_case_fmu


@pytest.fixture(scope="module")
def fmu(fmus):
    return str(fmus["fmi2"])


def test_fmu_run_is_the_library_run(fmu):
    run = run_case_fmu(fmu, "V_0.1", duration=0.2)
    lib = simulate("V_0.1", settings=IntegrationSettings(duration=0.2, output_interval=5e-5))
    assert np.array_equal(run.ud, lib.ud) and np.array_equal(run.F, lib.F)
    assert np.allclose(run.u, lib.u, rtol=0, atol=1e-12)
    assert run.energy_balance_residual == pytest.approx(lib.energy_balance_residual, rel=1e-6)


def test_reproduce_writes_summary_and_report(fmu, tmp_path):
    out = tmp_path / "rep"
    s = reproduce(str(out), jobs=2, duration=0.6, cases=["0L2", "V_1.0"], fmu=fmu, progress=False, orbits=False)
    with open(out / "summary.json") as fh:
        saved = json.load(fh)
    assert [c["case"] for c in saved["cases"]] == ["0L2", "V_1.0"]
    for c in saved["cases"]:
        for key in ("peak_to_peak_velocity", "regime", "fundamentals_hz", "energy_balance_residual",
                    "sound_power_level_dba", "third_octave_dba"):
            assert key in c
    assert len(saved["stability"]["modes"]) == 37
    lib = analyse(simulate("0L2", settings=IntegrationSettings(duration=0.6, output_interval=5e-5)))
    c = s["cases"][0]
    assert c["peak_to_peak_velocity"] == pytest.approx(lib.peak_to_peak_velocity, rel=1e-12)
    assert c["regime"] == lib.regime
    html = (out / "report.html").read_text()
    md = (out / "report.md").read_text()
    for fig in ("fig_stability.png", "fig_friction.png", "fig_time_histories.png", "fig_phase.png",
                "fig_spectra.png", "fig_modal_projections.png", "fig_sound_power.png"):
        assert (out / fig).exists() and f"({fig})" in md
    assert html.count("data:image/png;base64,") == 7 and "<img src=\"fig_" not in html
    assert "Comparison with the paper" in md


def test_reproduce_at_its_shortest_duration_writes_the_report_without_sound_power(fmu, tmp_path):
    """0.05 s, the smallest duration reproduce accepts, is the monitor's window: no full window, no
    sound power; the report leaves that figure out (a TypeError in the figure before)."""
    out = tmp_path / "short"
    s = reproduce(str(out), jobs=1, duration=0.05, cases=["0L2"], fmu=fmu, progress=False, orbits=False,
                  direct=False)
    md = (out / "report.md").read_text()
    assert s["cases"][0]["regime"] in ("periodic", "quasi-periodic", "quiet")
    assert "fig_spectra.png" in md and "fig_sound_power.png" not in md and not (out / "fig_sound_power.png").exists()


def test_reproduce_rejects_unknown_cases():
    r = subprocess.run([sys.executable, "-m", "squeal_model", "reproduce", "--cases", "0L2", "nope", "--out",
                        os.devnull], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "case = 'nope'" in r.stderr and "Traceback" not in r.stderr


def test_reproduce_leaves_nothing_in_the_temporary_folder(fmu, tmp_path):
    """Each worker unpacks the FMU once into a scratch folder (squeal_model/scratch.py), removed when the
    worker ends: a reproduce on two workers leaves no squeal_* entry in the temporary folder (it left one
    unpacked FMU of about 0.7 MB per worker for good)."""
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    code = (f"from squeal_model.report.reproduce import reproduce\n"
            f"reproduce({str(tmp_path / 'rep')!r}, jobs=2, duration=0.05, cases=['0L2', 'V_0.1'], fmu={fmu!r}, "
            f"progress=False, orbits=False, direct=False, report=False)\n"
            f"import os, tempfile\nprint('DURING', sorted(os.listdir(tempfile.gettempdir())))\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600,
                       env={**os.environ, "TMPDIR": str(tmp)})
    assert r.returncode == 0, r.stderr[-2000:]
    assert (tmp_path / "rep" / "summary.json").exists()
    assert [p.name for p in tmp.iterdir() if p.name.startswith("squeal_")] == []
