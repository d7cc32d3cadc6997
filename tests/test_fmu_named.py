"""A wheel FMU of its own (issue 27, in part): `build-fmu --base CSV --name NAME` bakes a base in under
its own model identifier and GUID, so that two different wheels load in one host process and each
runs its own base; its contact_position declares the baked base's phi table range."""
import subprocess
import sys

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

from fmu_helpers import initialized_slave, unpack
from squeal_model.bases import load_base
from squeal_model.fmu.build import build_all, name_problems
from squeal_model.fmu.cosim import CoSimModel



@pytest.fixture(scope="module")
def named(tmp_path_factory):
    from pathlib import Path
    import squeal_model
    csv = Path(squeal_model.__file__).parent / "data" / "fe_generic_base.csv"
    out = build_all(tmp_path_factory.mktemp("named"), base=str(csv), quiet=True, kinds=("fmi2", "fmi3"),
                    platforms=["linux64"], name="MyWheel")
    return out, csv


def test_a_named_wheel_fmu_has_its_own_identifier_guid_and_declared_range(named, fmus):
    out, csv = named
    assert out["fmi2"].name == "MyWheel.fmu" and out["fmi3"].name == "MyWheel_fmi3.fmu"
    base = load_base(str(csv))
    for kind in ("fmi2", "fmi3"):
        assert validate_fmu(str(out[kind])) == []
        md = read_model_description(str(out[kind]))
        assert md.coSimulation.modelIdentifier == "MyWheel"
        default = read_model_description(str(fmus[kind]))
        assert (md.guid or md.instantiationToken) != (default.guid or default.instantiationToken)
        y = next(v for v in md.modelVariables if v.name == "contact_position")
        assert (float(y.min), float(y.max)) == (base.phi_table_positions[0], base.phi_table_positions[-1])


def _slave(fmu, name, **start):
    return initialized_slave(unpack(fmu), read_model_description(str(fmu)), start, name)


def test_two_different_wheels_in_one_process_each_run_their_own_base(named, fmus):
    """The shipped wheel and the named FE wheel instantiated side by side in one fmpy process and stepped
    alternately, the named one along a contact_position ramp across its declared range: each equals the
    library's holder of the same core with its own base, bit for bit."""
    out, csv = named
    a, va = _slave(fmus["fmi2"], "shipped", initial_condition="V_0.1")
    b, vb = _slave(out["fmi2"], "mine", initial_condition="V_0.1")
    ma, mb = CoSimModel(), CoSimModel(load_base(str(csv)))
    ma.initialize({"initial_condition": "V_0.1"}, (0.011, 30 / 3.6, 51e3))
    mb.initialize({"initial_condition": "V_0.1"}, (0.011, 30 / 3.6, 51e3))
    ramp = np.linspace(-0.05, 0.03, 200)
    got, want = [], []
    for k, y in enumerate(ramp):
        b.setReal([vb["contact_position"]], [float(y)])
        a.doStep(k * 1e-4, 1e-4)
        b.doStep(k * 1e-4, 1e-4)
        ma.do_step(k * 1e-4, 1e-4, 0.011, 30 / 3.6, 51e3)
        mb.do_step(k * 1e-4, 1e-4, 0.011, 30 / 3.6, 51e3, contact_position=float(y))
        got.append((a.getReal([va["contact_velocity"]])[0], b.getReal([vb["contact_velocity"]])[0]))
        want.append((ma.contact_velocity, mb.contact_velocity))
    assert np.array_equal(np.array(got), np.array(want))
    assert not np.array_equal(np.array(got)[:, 0], np.array(got)[:, 1])   # two different wheels
    for s in (a, b):
        s.terminate()
        s.freeInstance()


@pytest.mark.parametrize("name, kinds, needle", [
    ("1wheel", ("fmi2",), "is not a model identifier"),
    ("my-wheel", ("fmi2",), "is not a model identifier"),
    ("CurvingBogie", ("fmi2",), "the bogie FMU's identifier"),
    ("MyWheel", ("fmi2", "python"), "the pythonfmu FMU keeps its identifier"),
])
def test_a_bad_name_is_refused_naming_it(name, kinds, needle):
    assert any(needle in p for p in name_problems(name, kinds))


def test_the_cli_refuses_a_bad_name_before_building(tmp_path):
    r = subprocess.run([sys.executable, "-m", "squeal_model", "build-fmu", "--name", "my wheel", "--out",
                        str(tmp_path)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "name = 'my wheel' is not a model identifier" in r.stderr, r.stderr
    assert list(tmp_path.iterdir()) == []


def test_curve_runs_a_named_wheel_fmu(named, tmp_path):
    """`curve --wheel-fmu MyWheel.fmu`: the SSP archive carries that FMU and the masters run it (fmpy here; its
    wheels are the FE wheel's, so their contact velocity differs from the shipped wheel's run)."""
    import json
    import zipfile
    out, _ = named
    runs = {}
    for label, extra in (("mine", ["--wheel-fmu", str(out["fmi2"])]), ("shipped", [])):
        r = subprocess.run([sys.executable, "-m", "squeal_model", "curve", "--tangent", "1", "--transition", "1",
                            "--length", "3", "--out", str(tmp_path / label), "--json", "--master", "fmpy", *extra],
                           capture_output=True, text=True, timeout=600, cwd=tmp_path)
        assert r.returncode == 0, r.stderr[-2000:]
        runs[label] = json.loads(r.stdout)
    with zipfile.ZipFile(runs["mine"]["ssp"]) as z:
        assert "resources/MyWheel.fmu" in z.namelist()
    assert runs["mine"]["max_sound_power_level_dba"] != runs["shipped"]["max_sound_power_level_dba"]


@pytest.mark.parametrize("which, needle", [("missing", "cannot be read as an FMU"),
                                           ("bogie", "is not a wheel FMU of this model: it lacks"),
                                           ("fmi3", "is FMI 3.0")])
def test_curve_refuses_a_wheel_fmu_that_is_not_one(which, needle, named, fmus, tmp_path):
    path = {"missing": str(tmp_path / "nope.fmu"), "bogie": str(fmus["bogie"]), "fmi3": str(named[0]["fmi3"])}[which]
    r = subprocess.run([sys.executable, "-m", "squeal_model", "curve", "--out", str(tmp_path / "o"),
                        "--wheel-fmu", path], capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert r.returncode == 2 and needle in r.stderr, r.stderr


@pytest.mark.parametrize("kind", ("fmi2", "fmi3"))
def test_the_shipped_fmu_moves_its_contact_across_the_declared_range(kind, fmus):
    """Issue 27 item 2: the shipped base carries a phi table over the tread (physics/calibrate.py), so the
    shipped FMUs take the contact_position they declare: a ramp across [min, max] in fmpy (FMI 2.0 and 3.0),
    equal to the library's holder of the same core with the same moves, bit for bit."""
    from fmpy.fmi3 import FMU3Slave
    md = read_model_description(str(fmus[kind]))
    y = next(v for v in md.modelVariables if v.name == "contact_position")
    lo, hi = float(y.min), float(y.max)
    assert lo < 0 < hi
    cls = FMU3Slave if kind == "fmi3" else FMU2Slave
    s = cls(guid=md.guid, unzipDirectory=str(unpack(fmus[kind])), modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName="ramp")
    s.instantiate()
    vr = {v.name: v.valueReference for v in md.modelVariables}
    s.setString([vr["initial_condition"]], ["0L2"])
    if kind == "fmi3":
        s.enterInitializationMode(startTime=0.0)
    else:
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
    s.exitInitializationMode()
    set_real, get_real = (s.setFloat64, s.getFloat64) if kind == "fmi3" else (s.setReal, s.getReal)
    m = CoSimModel()
    m.initialize({"initial_condition": "0L2"}, (0.011, 30 / 3.6, 51e3))
    ramp = np.concatenate([np.linspace(0.0, hi, 50), np.linspace(hi, lo, 100), np.linspace(lo, 0.0, 50)])
    got, want = [], []
    for k, yk in enumerate(ramp):
        set_real([vr["contact_position"]], [float(yk)])
        s.doStep(k * 1e-4, 1e-4) if kind != "fmi3" else s.doStep(currentCommunicationPoint=k * 1e-4,
                                                                   communicationStepSize=1e-4)
        m.do_step(k * 1e-4, 1e-4, 0.011, 30 / 3.6, 51e3, contact_position=float(yk))
        got.append(get_real([vr["contact_velocity"], vr["contact_displacement"]]))
        want.append((m.contact_velocity, m.contact_displacement))
    assert np.array_equal(np.array(got), np.array(want))
    s.terminate()
    s.freeInstance()


def test_the_shipped_base_table_is_phi_at_zero_and_the_fe_wheels_shape_for_the_lateral_modes():
    from squeal_model import default_base
    from squeal_model.physics.calibrate import build_base, with_tread_table
    from squeal_model.wheel.generic_base import generic_base
    b, fe = default_base(), generic_base()
    j0 = list(b.phi_table_positions).index(0.0)
    assert np.array_equal(b.phi_table[:, j0], b.phi)   # at the nominal position: the calibrated phi, bit for bit
    assert list(b.phi_table_positions) == list(fe.phi_table_positions)
    for i, name in enumerate(b.names):
        row = b.phi_table[i] / b.phi[i]
        if name.startswith("0L"):
            k = fe.names.index(name)
            assert np.allclose(row, fe.phi_table[k] / fe.phi_table[k][j0], rtol=1e-12), name
        else:
            assert np.all(row == 1.0), name
    assert np.array_equal(with_tread_table(b).phi_table, b.phi_table)   # the shipped file is the script's table
    rebuilt = with_tread_table(build_base()[0])
    assert np.allclose(rebuilt.phi_table, b.phi_table, rtol=1e-9, atol=0)


def test_two_different_wheels_in_one_c_host(named, fmus, tmp_path):
    """tests/c_host/two_wheels_host.c: the shipped wheel and the named FE wheel loaded side by side in one
    C process (no Python), stepped in lock step: each gives the numbers of the same wheel alone in
    native_host, bit for bit, and the two differ (each runs its own base)."""
    from pathlib import Path

    import fmpy
    inc = str(Path(fmpy.__file__).parent / "c-code")
    here = Path(__file__).parent / "c_host"
    for exe in ("two_wheels_host", "native_host"):
        subprocess.run(["gcc", "-O2", "-Wall", "-Wextra", "-Werror", "-o", str(tmp_path / exe), str(here / f"{exe}.c"),
                        f"-I{inc}", "-ldl", "-lm"], check=True, capture_output=True, text=True)
    out, _ = named
    wheels = []
    for fmu in (fmus["fmi2"], out["fmi2"]):
        md = read_model_description(str(fmu))
        ident = md.coSimulation.modelIdentifier
        wheels.append((str(unpack(fmu) / "binaries" / "linux64" / f"{ident}.so"), md.guid))
    vr = {v.name: v.valueReference for v in read_model_description(str(fmus["fmi2"])).modelVariables}
    outs = ",".join(str(vr[n]) for n in ("contact_velocity", "contact_force"))
    start = [f"s{vr['initial_condition']}=0L2"]
    both = tmp_path / "both.txt"
    proc = subprocess.run([str(tmp_path / "two_wheels_host"), *wheels[0], *wheels[1], "1e-4", "0.05", str(both),
                           outs, *start], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    got = np.loadtxt(both)
    assert got.shape == (501, 5)
    for k, (binary, guid) in enumerate(wheels):
        alone = tmp_path / f"alone{k}.txt"
        proc = subprocess.run([str(tmp_path / "native_host"), binary, guid, "1e-4", "0.05", str(alone), "1", outs,
                               *start], capture_output=True, text=True, timeout=300)
        assert proc.returncode == 0, proc.stderr
        ref = np.loadtxt(alone)
        assert np.array_equal(got[:, [0, 1 + 2 * k, 2 + 2 * k]], ref), k
    assert not np.array_equal(got[:, 1], got[:, 3])
