"""Your wheel, end to end (issue 27): README's four commands, as written there, on a wheel unlike
the generic one (920 mm, curved web, a 46-vertex profile in mm: tests/wheel920.py).

Independent numbers: the FMU's geometry parameters against the base file's lines; the curve's
bogie radius against the base; the report's stability against the library's stability of the
base at its own radius; one case of the report through its FMU against the library's run of
the same initial condition on the same base, bit for bit.
"""
import json
import re
import shlex
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

import wheel920

README = Path(__file__).resolve().parent.parent / "README.md"


def readme_commands() -> list:
    text = README.read_text(encoding="utf-8")
    section = text[text.index("## Your wheel, end to end"):]
    block = re.search(r"```bash\n(.*?)```", section, re.S).group(1)
    return [shlex.split(ln) for ln in block.splitlines() if ln.strip()]


@pytest.fixture(scope="module")
def flow(tmp_path_factory):
    d = tmp_path_factory.mktemp("my_wheel")
    wheel920.write_profile_csv(d / "my_wheel.csv")
    cmds = readme_commands()
    assert [c[:3] for c in cmds] == [["python", "-m", "squeal_model"]] * 4
    assert [c[3] for c in cmds] == ["wheel", "build-fmu", "curve", "reproduce"]
    for c in cmds:
        proc = subprocess.run([sys.executable] + c[1:], cwd=d, capture_output=True, text=True, timeout=900)
        assert proc.returncode == 0, f"{' '.join(c)}:\n{proc.stderr[-3000:]}"
    return d


def test_the_fmu_starts_at_the_wheels_geometry(flow):
    from fmpy import read_model_description
    from squeal_model import ModalBase
    g = ModalBase.from_csv(flow / "my_base.csv").geometry
    assert g.wheel_radius == pytest.approx(0.46, abs=1e-12) and 300 < g.wheel_mass < 400
    for f in ("MyWheel.fmu", "MyWheel_fmi3.fmu"):
        md = read_model_description(str(flow / "my_fmus" / f))
        start = {v.name: float(v.start) for v in md.modelVariables if v.name in ("wheel_radius", "wheel_mass",
                                                                                  "hub_radius")}
        assert start == {"wheel_radius": g.wheel_radius, "wheel_mass": g.wheel_mass, "hub_radius": g.hub_radius}, f
        with zipfile.ZipFile(flow / "my_fmus" / f) as z:   # the wheel travels with its FMU
            assert ModalBase.from_csv_text(z.read("documentation/modal_base.csv").decode()).geometry == g


def test_the_curve_ran_that_wheel_on_a_bogie_of_its_radius(flow):
    s = json.loads((flow / "my_curve" / "summary.json").read_text())[0]
    assert s["radius_m"] == 150.0 and (flow / "my_curve" / "curve_R150.png").exists()
    assert s["bogie"]["wheel_radius"] == 0.46 and s["wheel_fmu"].endswith("MyWheel.fmu")
    with zipfile.ZipFile(flow / "my_curve" / "curve_R150.ssp") as z:
        assert "resources/MyWheel.fmu" in z.namelist()
        ssd = z.read("SystemStructure.ssd").decode()
        beside = z.read("resources/MyWheel_modal_base.csv")   # the wheel's base travels in the .ssp too
    from squeal_model import ModalBase
    mine = ModalBase.from_csv(flow / "my_base.csv")
    carried = ModalBase.from_csv_text(beside.decode())
    assert carried.geometry == mine.geometry and np.array_equal(carried.frequency_hz, mine.frequency_hz)
    assert np.array_equal(carried.phi, mine.phi) and np.array_equal(carried.phi_normal, mine.phi_normal)
    bogie = ssd[ssd.index('name="bogie"'):]
    assert re.search(r'name="wheel_radius">\s*<ssv:Real value="0.46"', bogie)


def test_the_report_is_that_wheels(flow):
    from squeal_model import ModalBase, ModelParameters
    from squeal_model.physics.stability import stability
    base = ModalBase.from_csv(flow / "my_base.csv")
    s = json.loads((flow / "my_report" / "summary.json").read_text())
    st = stability(base, ModelParameters.for_base(base))
    own = [base.names[i] for i in np.flatnonzero(st.unstable)]
    assert s["base"]["unstable_modes"] == own and s["base"]["wheel_radius"] == 0.46
    assert [m["damping_ratio"] for m in s["stability"]["modes"]] == [float(x) for x in st.damping_ratio]
    names = [c["case"] for c in s["cases"]]
    assert names[:3] == ["All_unstable_V0.1", "All_unstable_V1.0", "All_unstable_V2.0"]
    assert names[3:3 + len(own)] == own and "V_0.1" in names and "U_0.5" in names
    assert s["cases"][0]["modes"] == own   # All_unstable_* is this wheel's own unstable modes
    md = (flow / "my_report" / "report.md").read_text()
    assert "Curve squeal of the wheel my_base" in md and "Comparison with the paper's findings" not in md
    assert ", ".join(own) in md
    # the README's wheel command wrote each mode's own radiation, and the report says it used it
    assert base.radiation_area is not None and "each mode's own radiation" in md


def test_a_report_case_through_the_wheels_fmu_is_the_librarys_run(flow):
    from squeal_model import IntegrationSettings, simulate
    from squeal_model.report.reproduce import COMM_STEP, run_case_fmu
    from squeal_model.report.wheel_cases import wheel_report
    wheel = wheel_report(str(flow / "my_base.csv"))
    fmu = next((flow / "my_report" / "fmu").glob("*.fmu"))
    own = wheel.unstable[-1]   # a mode Table 3 does not name: the FMU runs it as a custom case
    for case in (own, "All_unstable_V0.1"):
        run = run_case_fmu(str(fmu), case, duration=0.05, wheel=wheel)
        lib = simulate(wheel.cases[case], wheel.base, wheel.params,
                       IntegrationSettings(duration=0.05, output_interval=COMM_STEP))
        assert np.array_equal(run.ud, lib.ud), case
