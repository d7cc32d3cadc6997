"""A wheel is one file (issue 27 item 1): the base written by ``wheel`` carries the wheel's geometry,
and the library, the commands and the FMUs built with it take it.

Independent numbers: the mass against a scanline integral of the section (V = int 2 pi r w(r) dr,
w the axial width of material at radius r: not Pappus's centroid formula the code uses) and against
the closed form of an annulus; the rolling radius against the polygon's own tread vertex; the FMU's
start values against the base file's lines, read from the binary after instantiation.
"""
import argparse
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import wheel920
from squeal_model.parameters import ModelParameters, ValidationError
from squeal_model.physics.geometry import WheelGeometry
from squeal_model.physics.modal import ModalBase, default_base
from squeal_model.physics.radiation import RadiationParameters
from squeal_model.wheel.profile import Profile

ROOT = Path(__file__).resolve().parents[1]
RHO = 7800.0


def width(r, z, rm):
    """w(r): the axial width of material at radii rm, from the crossings of the edges with r = const."""
    w = np.zeros_like(rm)
    for a, b, za, zb in zip(r, np.roll(r, -1), z, np.roll(z, -1)):
        if a == b:
            continue
        sel = (rm > min(a, b)) & (rm < max(a, b))
        zc = za + (rm[sel] - a) / (b - a) * (zb - za)
        w[sel] += np.where(b > a, -zc, zc)   # a ccw polygon: edges going up in r bound one side, down the other
    return np.abs(w)


def scanline_volume(r, z):
    """V = int 2 pi r w(r) dr: w is linear between the vertices' radii, so two Gauss points per
    interval integrate r w(r) exactly."""
    ks = np.unique(r)
    a, b = ks[:-1], ks[1:]
    g = 0.5 / math.sqrt(3.0)
    total = 0.0
    for x in ((a + b) / 2 - g * (b - a), (a + b) / 2 + g * (b - a)):
        total += np.sum(0.5 * (b - a) * 2 * math.pi * x * width(r, z, x))
    return float(total)


@pytest.fixture(scope="module")
def base920(tmp_path_factory):
    d = tmp_path_factory.mktemp("w920")
    wheel920.write_profile_csv(d / "w920.csv")
    out = d / "b920.csv"
    proc = subprocess.run([sys.executable, "-m", "squeal_model", "wheel", "--profile", str(d / "w920.csv"),
                           "--units", "mm", "--fmax", "3000", "--harmonics", "0:4", "--out", str(out)],
                          capture_output=True, text=True, timeout=600, cwd=d)
    assert proc.returncode == 0, proc.stderr
    return out


def test_mass_is_the_sections_own_by_an_independent_integral():
    p = wheel920.profile()
    g = WheelGeometry.of_profile(p, RHO)
    assert g.wheel_mass == pytest.approx(RHO * scanline_volume(p.r, p.z), rel=1e-12)
    # an annulus of rectangular section: rho pi (R^2 - r^2) w
    ring = Profile(np.array([0.1, 0.5, 0.5, 0.1]), np.array([-0.05, -0.05, 0.05, 0.05]), name="ring")
    assert WheelGeometry.of_profile(ring, RHO).wheel_mass == pytest.approx(RHO * math.pi * (0.25 - 0.01) * 0.1,
                                                                           rel=1e-12)


def test_the_base_file_carries_the_wheel(base920):
    b = ModalBase.from_csv(base920)
    g = b.geometry
    p = wheel920.profile()
    assert g.wheel_radius == pytest.approx(0.46, abs=1e-12)   # the tread vertex at z = 0 is at R
    assert g.bore_radius == g.hub_radius == pytest.approx(0.1, abs=1e-9)
    assert g.wheel_mass == pytest.approx(RHO * scanline_volume(p.r, p.z), rel=1e-6)
    assert g.tread == pytest.approx(b.contact_position_range, abs=1e-12)   # the table spans the tread wheel accepted
    assert g.tread_slope == pytest.approx(math.atan(1 / 40), rel=1e-6)   # the 1:40 cone
    assert len(g.profile_rz) == len(p.r) and "sha256" in g.profile
    # the vertices written are the profile read (mm -> m)
    assert np.allclose(np.array(g.profile_rz), np.column_stack([p.r, p.z]), atol=1e-7)
    # a round trip through the library's writer keeps every line
    again = ModalBase.from_csv_text(b.to_csv_text())
    assert again.geometry == g


def test_a_base_without_geometry_keeps_the_tables_wheel():
    base = default_base()
    assert not base.geometry.given
    assert ModelParameters.for_base(base) == ModelParameters()
    assert RadiationParameters.for_base(base) == RadiationParameters()


def test_the_library_takes_the_bases_wheel(base920):
    b = ModalBase.from_csv(base920)
    p = ModelParameters.for_base(b, speed=5.0)
    assert p.contact.wheel_radius == 0.46 and p.operating.speed == 5.0
    r = RadiationParameters.for_base(b)
    assert (r.wheel_radius, r.wheel_mass, r.hub_radius) == (0.46, b.geometry.wheel_mass, b.geometry.hub_radius)
    from squeal_model.fmu.cosim import CoSimModel
    m = CoSimModel(b)   # the in-process wheel starts where the FMU built with it does
    assert (m.get("wheel_radius"), m.get("wheel_mass"), m.get("hub_radius")) == (0.46, b.geometry.wheel_mass, 0.1)


def test_stability_command_uses_the_bases_rolling_radius(base920):
    import json
    from squeal_model.physics.stability import stability
    b = ModalBase.from_csv(base920)
    # alpha = 2 mrad: the creep force is not saturated there, so f22 (the Hertz patch of the radius) matters
    proc = subprocess.run([sys.executable, "-m", "squeal_model", "stability", "--base", str(base920), "--json",
                           "--angle-of-attack", "0.002"], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    got = json.loads(proc.stdout)
    own = stability(b, ModelParameters().replace(wheel_radius=0.46, angle_of_attack=0.002))
    paper = stability(b, ModelParameters().replace(angle_of_attack=0.002))
    xi = [m["damping_ratio"] for m in got["modes"]]
    assert xi == [float(x) for x in own.damping_ratio]
    assert xi != [float(x) for x in paper.damping_ratio]   # the radius matters


@pytest.mark.parametrize("line, what", [("wheel_radius_m: big", "wheel_radius_m"),
                                        ("wheel_mass_kg: 0.5", "wheel_mass = 0.5 kg is outside"),
                                        ("tread_m: 0.03", "tread_m"),
                                        ("hub_radius_m: 0.6", "above wheel_radius")])
def test_a_bad_geometry_line_is_named(base920, line, what, tmp_path):
    text = base920.read_text()
    bad = tmp_path / "bad.csv"
    key = line.split(":")[0]
    lines = [ln for ln in text.splitlines() if not ln.startswith(f"# {key}:")]
    bad.write_text("# " + line + "\n" + "\n".join(lines) + "\n")
    with pytest.raises(ValidationError, match=what):
        ModalBase.from_csv(bad)
    proc = subprocess.run([sys.executable, "-m", "squeal_model", "stability", "--base", str(bad)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 2 and key in proc.stderr and "Traceback" not in proc.stderr


def test_the_built_fmus_start_at_the_bases_geometry(base920, tmp_path):
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    from squeal_model.fmu.build import build_all
    b = ModalBase.from_csv(base920)
    out = build_all(tmp_path, base=base920, quiet=True, kinds=("fmi2", "fmi3"), platforms=["linux64"],
                    name="Wheel920")
    want = {"wheel_radius": 0.46, "wheel_mass": b.geometry.wheel_mass, "hub_radius": b.geometry.hub_radius}
    for kind in ("fmi2", "fmi3"):
        md = read_model_description(str(out[kind]))
        start = {v.name: float(v.start) for v in md.modelVariables if v.name in want}
        assert start == want, kind
    md = read_model_description(str(out["fmi2"]))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    s = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(out["fmi2"]), str(tmp_path / "x")),
                  modelIdentifier="Wheel920", instanceName="w")
    s.instantiate()
    try:   # the binary's own values, nothing set: the modelDescription's start values
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        assert s.getReal([vr[k] for k in want]) == list(want.values())
    finally:
        s.freeInstance()
    # the baked base's normal shapes (phi_normal and its table, written by wheel): the coupled contact in the
    # FMU equals the library's run of the same base bit for bit
    from fmpy import simulate_fmu
    from squeal_model import IntegrationSettings, ModelParameters, simulate
    assert b.phi_normal is not None and b.phi_normal_table is not None
    r = simulate_fmu(str(out["fmi2"]), start_values={"normal_contact": True, "contact_angle": 0.05,
                                                     "initial_condition": "V_0.1"},
                     stop_time=0.01, output_interval=1e-4, output=["contact_velocity", "normal_force"])
    lib = simulate("V_0.1", b, ModelParameters.for_base(b), IntegrationSettings(scheme="hermite", dt=2.5e-5,
                   duration=0.01, output_interval=1e-4), normal_contact=True, contact_angle=0.05)
    assert len(r) == len(lib.t) == 101
    assert np.array_equal(r["contact_velocity"], lib.ud) and np.array_equal(r["normal_force"], lib.normal_load)
    assert np.ptp(lib.normal_load) > 0


def test_curve_bogie_takes_the_wheels_radius(base920):
    from squeal_model.studies.curve_cli import bogie_of
    args = argparse.Namespace(base=str(base920), wheel_fmu=None, wheel_radius=None, wheelbase=2.0,
                              static_wheel_load=40000.0, contact_distance=None, conicity=None,
                              flangeway_clearance=None, creep_ratio=None, cg_height=None)
    bogie = bogie_of(args)
    assert (bogie.wheel_radius, bogie.semi_wheelbase, bogie.static_wheel_load) == (0.46, 1.0, 40000.0)
    args.wheel_radius = 0.45   # an explicit option wins
    assert bogie_of(args).wheel_radius == 0.45
    args.wheelbase = 100.0
    with pytest.raises(ValidationError, match="--wheelbase = 100.0 m"):
        bogie_of(args)


def _run(fmu, start, stop=0.02):
    from fmpy import simulate_fmu
    r = simulate_fmu(str(fmu), stop_time=stop, output_interval=1e-3, start_values=start,
                     output=["contact_velocity", "wheel_radius", "wheel_mass", "hub_radius"])
    return r


@pytest.mark.parametrize("kind", ["fmi2", "fmi3", "python"])
def test_a_modal_base_file_at_run_time_starts_the_geometry(fmus, base920, kind):
    """The shipped FMUs given the base file at run time: the parameters the master left alone take
    the file's values (read back after set-up), and the run equals the library's wheel carrying
    that base, which sets them itself."""
    from squeal_model.fmu.cosim import CoSimModel
    b = ModalBase.from_csv(base920)
    g = b.geometry
    r = _run(fmus[kind], {"modal_base_file": str(base920), "initial_condition": "V_0.1"})
    assert len(r) == 21
    assert (r["wheel_radius"][-1], r["wheel_mass"][-1], r["hub_radius"][-1]) == (0.46, g.wheel_mass, g.hub_radius)
    m = CoSimModel(b)
    m.initialize({"initial_condition": "V_0.1"}, (0.011, 8.333333333333334, 51000.0))
    want = [m.contact_velocity]
    for k in range(20):
        m.do_step(k * 1e-3, 1e-3, 0.011, 8.333333333333334, 51000.0)
        want.append(m.contact_velocity)
    assert np.array_equal(r["contact_velocity"], np.array(want))


def test_what_the_master_sets_wins_over_the_file(fmus, base920, capfd):
    r = _run(fmus["fmi2"], {"modal_base_file": str(base920), "wheel_radius": 0.43, "wheel_mass": 250.0})
    assert len(r) == 21
    assert (r["wheel_radius"][-1], r["wheel_mass"][-1]) == (0.43, 250.0)
    assert r["hub_radius"][-1] == ModalBase.from_csv(base920).geometry.hub_radius   # not set: the file's
    from squeal_model.fmu.cosim import CoSimModel
    m = CoSimModel()
    m.initialize({"modal_base_file": str(base920), "wheel_radius": 0.43}, (0.011, 8.333333333333334, 51000.0))
    assert any("wheel_radius = 0.43 m as the master set it, not the '# wheel_radius_m: 0.46'" in t
               for t in m.warnings), m.warnings


def test_a_file_whose_geometry_is_out_of_range_is_refused_at_set_up(fmus, base920, tmp_path):
    from fmpy import simulate_fmu
    bad = tmp_path / "bad.csv"
    bad.write_text("# wheel_mass_kg: 0.5\n" + "\n".join(ln for ln in base920.read_text().splitlines()
                                                       if not ln.startswith("# wheel_mass_kg:")) + "\n")
    with pytest.raises(Exception, match="initialize|Initialization|status"):
        simulate_fmu(str(fmus["fmi2"]), stop_time=0.01, start_values={"modal_base_file": str(bad)})
    from squeal_model.fmu.cosim import CoSimError, CoSimModel
    with pytest.raises(CoSimError, match=r"wheel_mass_kg: wheel_mass = 0.5 kg is outside the allowed range"):
        CoSimModel().initialize({"modal_base_file": str(bad)}, (0.011, 8.333333333333334, 51000.0))


def test_a_table3_case_the_runtime_base_lacks_takes_the_files_own_unstable_modes(base920, tmp_path):
    """All_unstable_* of the built-in table names the paper's ten. A modal_base_file without them: the
    FMU's set-up takes the file's '# unstable_modes:' line (wheel writes it: the base's own unstable
    modes at Table 1's point), so the run equals the library's wheel with that base built in (whose
    table has that base's own unstable modes); without the line, one message naming the ways out."""
    from squeal_model.fmu.cosim import CoSimError, CoSimModel
    from squeal_model.physics.initial_conditions import resolve
    b = ModalBase.from_csv(base920)
    line = [ln for ln in base920.read_text().splitlines() if ln.startswith("# unstable_modes:")]
    assert line == ["# unstable_modes: " + ",".join(resolve("All_unstable_V0.1", b).modes)]
    inputs = (0.011, 8.333333333333334, 51000.0)
    runtime, built_in = CoSimModel(), CoSimModel(b)
    runtime.initialize({"modal_base_file": str(base920), "initial_condition": "All_unstable_V1.0"}, inputs)
    built_in.initialize({"initial_condition": "All_unstable_V1.0"}, inputs)
    a, c = [], []
    for k in range(100):
        runtime.do_step(k * 5e-5, 5e-5, *inputs)
        built_in.do_step(k * 5e-5, 5e-5, *inputs)
        a.append(runtime.contact_velocity)
        c.append(built_in.contact_velocity)
    assert np.array_equal(a, c) and np.ptp(a) > 0
    bare = tmp_path / "bare.csv"
    bare.write_text("\n".join(ln for ln in base920.read_text().splitlines() if not ln.startswith("# unstable_modes:")))
    with pytest.raises(CoSimError) as e:
        CoSimModel().initialize({"modal_base_file": str(bare), "initial_condition": "All_unstable_V0.1"}, inputs)
    text = str(e.value)
    assert "initial_condition = 'All_unstable_V0.1' disturbs modes of the built-in base that this modal base lacks"\
        in text and "# unstable_modes:" in text and "build-fmu --base" in text and text.count("\n  - ") == 1


def test_a_subset_of_the_base_drops_its_unstable_line(base920):
    """The line is the whole base's unstable modes; a subset (ModalBase.select) has other ones, and an
    FMU reading the subset's file must not disturb modes it lacks: the subset carries no line."""
    b = ModalBase.from_csv(base920)
    assert "unstable_modes:" in b.description
    sub = b.select(["0L2", "0L3"])
    assert "unstable_modes" not in sub.description and "wheel_radius_m" in sub.description
