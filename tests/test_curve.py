"""A curve negotiation with two connected FMUs (CurvingBogie -> two CurveSquealWheel), as an SSP
archive: it loads in libcosimpy with every connection resolved, libcosimpy and the fmpy master
give the same numbers, a tight curve squeals only after it begins, a wide one does not, and the
command's options are checked (issue 13; the archive and its three masters: test_curve_ssp.py)."""
import json
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest

from squeal_model.parameters import ValidationError
from squeal_model.studies.curve import FLATNESS_MRAD, WHEELS, run_curve
from squeal_model.studies.ssp import SSD_NS
from squeal_model.physics.curving import BogieParameters, Route, curving_outputs

SHORT = Route(tangent_length=5.0, transition_length=5.0, curve_length=30.0)


@pytest.fixture(scope="module")
def pair(fmus):
    return str(fmus["fmi2"]), None


@pytest.fixture(scope="module")
def curve_fmus(fmus):
    return fmus["fmi2"], fmus["bogie"]  # the session's build (conftest.py)


@pytest.fixture(scope="module")
def tight(curve_fmus, tmp_path_factory):
    return run_curve(SHORT, folder=tmp_path_factory.mktemp("tight"), fmus=curve_fmus)


def test_the_ssd_describes_the_coupled_system_and_libcosim_resolves_every_connection(tight):
    ssd = tight.archive
    with zipfile.ZipFile(ssd) as zf:
        root = ET.fromstring(zf.read("SystemStructure.ssd"))
    assert root.tag == f"{{{SSD_NS}}}SystemStructureDescription" and root.get("version") == "1.0"
    comps = {c.get("name"): c.get("source") for c in root.iter(f"{{{SSD_NS}}}Component")}
    assert comps == {"bogie": "resources/CurvingBogie.fmu", "inner_wheel": "resources/CurveSquealWheel.fmu",
                     "outer_wheel": "resources/CurveSquealWheel.fmu"}
    conns = {(c.get("startElement"), c.get("startConnector"), c.get("endElement"), c.get("endConnector"))
             for c in root.iter(f"{{{SSD_NS}}}Connection")}
    assert ("bogie", "normal_load_inner", "inner_wheel", "normal_load") in conns and len(conns) == 6
    with zipfile.ZipFile(ssd) as zf:
        assert set(comps.values()) <= set(zf.namelist())
    # libcosim loaded it: the wheels' inputs are the bogie's outputs (the last exchange)
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver
    ex = CosimExecution.from_ssp_file(str(ssd))  # the archive itself; the step from its annotation
    idx = {s.name.decode(): s.index for s in ex.slave_infos()}
    assert set(idx) == set(comps)
    obs = CosimObserver.create_last_value()
    ex.add_observer(observer=obs)
    assert ex.step(step_count=2000)  # 2 s: inside the transition
    ref = {n: {v.name.decode(): v.reference for v in ex.slave_variables(i)} for n, i in idx.items()}
    bogie = dict(zip(("a", "v", "ni", "no"), obs.last_real_values(
        idx["bogie"], [ref["bogie"][k] for k in ("angle_of_attack", "rolling_speed", "normal_load_inner",
                                                  "normal_load_outer")])))
    assert ex.step(step_count=1)  # the inputs of the next step carry these outputs
    for w, load in (("inner_wheel", "ni"), ("outer_wheel", "no")):
        got = obs.last_real_values(idx[w], [ref[w][k] for k in ("angle_of_attack", "rolling_speed", "normal_load")])
        assert got == [bogie["a"], bogie["v"], bogie[load]], w
    assert 0.0 < bogie["a"] < 0.011 and bogie["ni"] < bogie["no"]


def test_libcosimpy_and_a_plain_fmpy_master_give_the_same_numbers(curve_fmus, tmp_path):
    route = Route(tangent_length=3.0, transition_length=5.0, curve_length=8.0)
    a = run_curve(route, folder=tmp_path / "cosim", fmus=curve_fmus, master="libcosim")
    b = run_curve(route, folder=tmp_path / "fmpy", fmus=curve_fmus, master="fmpy")
    assert np.array_equal(a.time, b.time)
    for k in a.bogie:
        assert np.array_equal(a.bogie[k], b.bogie[k]), k
    for w in WHEELS:
        for k in a.wheels[w]:
            assert np.array_equal(a.wheels[w][k], b.wheels[w][k]), (w, k)


def test_the_bogie_fmu_is_the_curving_model(tight):
    ref = curving_outputs(tight.bogie["position"], tight.speed, SHORT, BogieParameters())
    assert np.allclose(tight.bogie["angle_of_attack"], ref.alpha, rtol=1e-12, atol=1e-15)
    assert np.allclose(tight.bogie["normal_load_inner"], ref.N_inner, rtol=1e-12)
    assert np.allclose(tight.bogie["normal_load_outer"], ref.N_outer, rtol=1e-12)


def test_a_tight_curve_squeals_only_after_the_curve_begins(tight):
    s = tight.summary()
    assert s["squeal"] and s["max_angle_of_attack_rad"] > FLATNESS_MRAD / 1e3
    assert s["onset_position_m"] > s["curve_start_m"]
    x = tight.bogie["position"]
    for w in WHEELS:
        quiet = x < s["curve_start_m"]
        assert not tight.squealing(w)[quiet].any()
        assert np.all(tight.wheels[w]["contact_velocity_rms"][quiet] < 1e-6)  # on tangent: at rest
    assert s["squeal_frequency_hz"] > 300.0 and s["max_sound_power_level_dba"] > 100.0


def test_a_wide_curve_does_not_squeal(curve_fmus, tmp_path):
    run = run_curve(Route(tangent_length=5.0, transition_length=5.0, curve_length=30.0, radius=1000.0),
                    folder=tmp_path / "wide", fmus=curve_fmus)
    s = run.summary()
    assert s["max_angle_of_attack_rad"] < FLATNESS_MRAD / 1e3
    assert not s["squeal"] and s["onset_position_m"] is None and s["squeal_frequency_hz"] is None
    for w in WHEELS:  # and its contact velocity decays in the curve: no unstable mode
        rms = run.wheels[w]["contact_velocity_rms"]
        assert rms[-1] < 1e-3 * max(rms.max(), 1e-12) + 1e-6


def _cli(*args, cwd):
    return subprocess.run([sys.executable, "-m", "squeal_model", "curve", *args], capture_output=True, text=True,
                          cwd=cwd, timeout=900)


@pytest.mark.parametrize("args, needle", [
    (["--radius", "-5"], "--radius = -5.0 m is outside the allowed range"),
    (["--speed", "0"], "--speed = 0.0 km/h is outside the allowed range"),
    (["--transition", "100", "--length", "50"], "--transition = 100.0 m is longer than the route"),
    (["--radius", "1000.121", "1000.124"], "--radius: curve_R1000.12 would be written by more than one radius"),
    (["--radius", "150", "150"], "--radius: curve_R150 would be written by more than one radius"),
    (["--tangent", "0", "--transition", "0", "--length", "0.5", "--step", "0.1"], "less than one --step = 0.1 s"),
    (["--length", "5"], "--tangent = 20.0 m is not shorter than the route, --length = 5.0 m"),
])
def test_bad_options_give_one_clear_error_and_exit_status_2(args, needle, tmp_path):
    proc = _cli(*args, cwd=tmp_path)
    assert proc.returncode == 2 and needle in proc.stderr and "Traceback" not in proc.stderr, proc.stderr


def test_the_curve_command_writes_the_ssd_plot_and_summary(tmp_path):
    out = tmp_path / "out"
    proc = _cli("--radius", "150", "--tangent", "5", "--transition", "5", "--length", "35", "--out", str(out),
                "--json", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-2000:]
    s = json.loads(proc.stdout)
    assert set(s) == {"radius_m", "speed_kmh", "squeal", "onset_position_m", "curve_start_m", "squeal_frequency_hz",
                      "max_sound_power_level_dba", "max_angle_of_attack_rad", "master", "scheme", "time_step_s",
                      "communication_step_s", "ssp"}
    assert s["radius_m"] == 150.0 and s["speed_kmh"] == 30.0 and s["squeal"] is True
    assert (out / "curve_R150.ssp").exists() and (out / "curve_R150.png").exists()
    proc = _cli("--radius", "150", "1000", "--tangent", "5", "--transition", "5", "--length", "35", "--out",
                str(out), cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-2000:]
    lines = [ln.split() for ln in proc.stdout.splitlines() if ln.strip()[:1].isdigit()]
    assert [(ln[0], ln[2]) for ln in lines] == [("150", "yes"), ("1000", "no")]


def test_a_wheel_input_out_of_range_is_an_error_whatever_the_master(curve_fmus, tmp_path):
    """ecos steps on past a wheel's discarded step with its outputs frozen, and the summary read as a
    valid run; the bogie's recorded outputs are checked against the wheel FMU's input ranges."""
    from squeal_model import ValidationError
    from squeal_model.physics.curving import Route
    from squeal_model.studies.curve import run_curve
    from tools import require_library
    tight = Route(tangent_length=1.0, transition_length=1.0, curve_length=1.0, radius=5.0)
    masters = ["fmpy"]
    try:
        require_library("libtbb.so.12")
        masters.append("ecos")
    except pytest.skip.Exception:
        pass
    expect = {"fmpy": r"inner_wheel stopped at communication step 238, t = 0\.238 s",   # the master's own stop
              "ecos": r"the bogie's angle_of_attack = 0\.20\d* rad at t = 0\.238 s is outside the wheel FMU's "
                      r"angle_of_attack range \[-0\.2, 0\.2\] rad"}                     # the check after the run
    for m in masters:
        with pytest.raises(ValidationError, match=expect[m]):
            run_curve(tight, folder=tmp_path / m, fmus=curve_fmus, master=m)


def test_the_bogie_hands_its_longitudinal_creepages_to_the_wheels(curve_fmus, tmp_path):
    """With creepages the archive connects the bogie's longitudinal_creepage_inner/outer to the
    wheels' longitudinal_creepage: at every communication point of the last second each wheel's force
    is the combined law's at its lateral creepage s, the bogie's xi and its load, F = -N mu_y(s; xi)
    (without the connection the lateral law's, xi = 0), and the two differ."""
    from squeal_model import ModelParameters
    from squeal_model.physics.creep import lateral_law
    from squeal_model.studies.curve import CREEPAGES, write_curve_ssp
    from squeal_model.studies.ssp_run import run_ssp
    route = Route(tangent_length=5.0, transition_length=5.0, curve_length=30.0, radius=1100.0)
    p = ModelParameters()
    forces = {}
    for on in (False, True):
        arch = write_curve_ssp(tmp_path / f"c{int(on)}.ssp", route, BogieParameters(), 30 / 3.6, *curve_fmus,
                               step=1e-3, stop=4.0, creepages=on)
        with zipfile.ZipFile(arch) as z:
            ssd = z.read("SystemStructure.ssd").decode()
        assert ("longitudinal_creepage_inner" in ssd) == on
        res = run_ssp(arch, "fmpy", {"bogie": ("normal_load_inner", "normal_load_outer") + tuple(CREEPAGES.values()),
                                     **{w: ("contact_force", "creepage") for w in WHEELS}})
        for w, load in (("inner_wheel", "normal_load_inner"), ("outer_wheel", "normal_load_outer")):
            for k in range(-1000, 0, 97):
                n, s = float(res[("bogie", load)][k]), float(res[(w, "creepage")][k])
                xi = float(res[("bogie", CREEPAGES[w])][k]) if on else 0.0
                assert abs(xi) > 1e-4 or not on
                mu = lateral_law(s, xi, 0.0, p.contact, n, p.friction)[0]
                assert float(res[(w, "contact_force")][k]) == pytest.approx(-n * mu, rel=1e-9)
        forces[on] = float(res[("inner_wheel", "contact_force")][-1])
    assert abs(forces[True] / forces[False] - 1) > 1e-3


def test_the_curve_on_a_track(tight, curve_fmus, tmp_path):
    """curve --track: both wheel FMUs take the parameter track (in the archive's parameter set); the
    tight curve still squeals after it begins, at the rigid rail's frequency within 1 %, and the rail
    changes the wheels' response (their contact velocity differs from the rigid rail's)."""
    run = run_curve(SHORT, folder=tmp_path / "rail", fmus=curve_fmus, wheel={"track": "uic60_medium_pad"})
    s, r = run.summary(), tight.summary()
    assert s["squeal"] and s["onset_position_m"] > s["curve_start_m"]
    assert s["squeal_frequency_hz"] == pytest.approx(r["squeal_frequency_hz"], rel=0.01)
    assert not np.array_equal(run.wheels["inner_wheel"]["contact_velocity_rms"],
                              tight.wheels["inner_wheel"]["contact_velocity_rms"])
    with zipfile.ZipFile(next((tmp_path / "rail").glob("*.ssp"))) as z:
        assert "uic60_medium_pad" in "".join(z.read(n).decode(errors="ignore") for n in z.namelist()
                                             if n.endswith((".ssd", ".ssv")))
    proc = _cli("--track", "uic99", cwd=tmp_path)
    assert proc.returncode == 2 and "--track = 'uic99' is not a track the wheel FMU carries" in proc.stderr


def test_the_curve_with_the_coupled_normal_contact(curve_fmus, tmp_path):
    """curve --normal-contact on a track (a wheel FMU built with the FE base, its normal shapes): the wheels'
    normal force is the Hertz force of their motion. Before the wheels squeal it follows the bogie's normal
    load of each wheel (the held load at the quasi-static point), the load transfer of the curve included,
    within 1e-4: the rising creep force deflects the wheel along its normal shape a little (1.2 N here);
    once the curve squeals it fluctuates about it by far more. Without normal shapes the option is refused."""
    from squeal_model.fmu.build import build_all
    fe_fmu = build_all(tmp_path / "fe", base="fe-generic", quiet=True, kinds=("fmi2",), name="FeWheel")["fmi2"]
    route = Route(tangent_length=20.0, transition_length=10.0, curve_length=15.0)
    run = run_curve(route, folder=tmp_path / "nc", fmus=(fe_fmu, curve_fmus[1]),
                    wheel={"normal_contact": True, "track": "uic60_soft_pad"})
    s = run.summary()
    assert s["squeal"] and set(s["normal_force_range_n"]) == {"inner_wheel", "outer_wheel"}
    x = run.bogie["position"]
    quiet = x < s["onset_position_m"] - 1.0
    for w, load in (("inner_wheel", "normal_load_inner"), ("outer_wheel", "normal_load_outer")):
        nf, n = np.asarray(run.wheels[w]["normal_force"], float), np.asarray(run.bogie[load], float)
        assert np.allclose(nf[quiet][1:], n[quiet][:-1], rtol=1e-4, atol=0)   # the load held over each step
        assert np.ptp(n[quiet]) > 1e3                                            # the curve's load transfer
        loud = x > s["onset_position_m"] + 5.0
        assert np.abs(nf[loud][1:] - n[loud][:-1]).max() > 10.0                # the squeal moves the normal force
    proc = _cli("--normal-contact", "--length", "30", cwd=tmp_path)
    assert proc.returncode == 2 and "--normal-contact needs the wheels' normal shapes" in proc.stderr


def test_a_wheel_fmu_that_refuses_the_curves_parameters_is_named_before_the_master(curve_fmus, tmp_path):
    """A wheel FMU that refuses the curve's wheel parameters (normal_contact on a base without normal shapes, a
    track it does not carry) is a ValidationError with the FMU's own message, before any master runs (libcosim
    would end the process on the FMU's initialization error); nothing is written."""
    for wheel, said in (({"normal_contact": True}, "phi_normal column"),
                        ({"track": "uic99"}, "track = 'uic99' is not a track this FMU carries")):
        with pytest.raises(ValidationError, match=said):
            run_curve(SHORT, folder=tmp_path / "x", fmus=curve_fmus, wheel=wheel)
    assert not list((tmp_path / "x").glob("*.ssp"))
    proc = _cli("--wheel-fmu", str(curve_fmus[0]), "--normal-contact", "--length", "40", cwd=tmp_path)
    assert proc.returncode == 2 and "refuses the curve's wheel parameters" in proc.stderr
