"""The curve negotiation as an SSP 1.0 archive (issue 18 items 3 and 6, issue 20 item 1): the
.ssd validates against the SSP 1.0 schemas fmpy ships, the archive holds nothing but the .ssd and
its FMUs, libcosim, ecos and fmpy (its SSP reader) run the archive itself with every parameter
applied and give the same numbers on the R = 150 m curve, fmpy's own SSP runner cannot (and the
test shows why), the parameter-set naming is what lets ecos apply the values, and ``curve``
defaults to the exponential scheme at 1e-5 s with ``--time-step`` checked."""
import json
import os
import subprocess
import sys
import zipfile

import numpy as np
import pytest
from lxml import etree

from squeal_model import read_ssp, run_curve, run_ssp
from squeal_model.studies.curve import WHEELS, write_curve_ssp
from squeal_model.physics.curving import BogieParameters, Route

from naive_curving import naive_curving_outputs  # the slow, independent formulas of the bogie

NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
      "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
      "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
      "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations"}
R150 = Route(tangent_length=20.0, transition_length=10.0, curve_length=60.0, radius=150.0)  # curve's default route
SHORT = Route(tangent_length=2.0, transition_length=2.0, curve_length=2.0, radius=150.0)
SPEED = 30.0 / 3.6


def _fmpy_schema():
    import fmpy.ssp
    return etree.XMLSchema(etree.parse(os.path.join(os.path.dirname(fmpy.ssp.__file__), "schema",
                                                    "SystemStructureDescription.xsd")))


def _ssd(archive):
    with zipfile.ZipFile(archive) as zf:
        return etree.fromstring(zf.read("SystemStructure.ssd"))


def _wheel_values(root):
    """{component: {parameter: value text}} of the .ssd."""
    out = {}
    for c in root.iterfind("ssd:System/ssd:Elements/ssd:Component", NS):
        out[c.get("name")] = {p.get("name"): p[0].get("value") for p in c.iterfind(".//ssv:Parameter", NS)}
    return out


@pytest.fixture(scope="module")
def curve_fmus(fmus):
    return fmus["fmi2"], fmus["bogie"]


@pytest.fixture(scope="module")
def short_archive(curve_fmus, tmp_path_factory):
    stop = 0.5
    return write_curve_ssp(tmp_path_factory.mktemp("short") / "short.ssp", SHORT, BogieParameters(), SPEED,
                           *curve_fmus, step=1e-3, stop=stop)


def test_the_ssd_validates_against_fmpys_ssp_schema_and_the_archive_has_no_side_files(short_archive):
    with zipfile.ZipFile(short_archive) as zf:
        assert sorted(zf.namelist()) == ["SystemStructure.ssd", "resources/CurveSquealWheel.fmu",
                                         "resources/CurvingBogie.fmu"]
    root = _ssd(short_archive)
    schema = _fmpy_schema()
    assert schema.validate(root), schema.error_log
    broken = etree.fromstring(etree.tostring(root))  # the check can fail: a component without its source
    del broken.find("ssd:System/ssd:Elements/ssd:Component", NS).attrib["source"]
    assert not schema.validate(broken)
    de = root.find("ssd:DefaultExperiment", NS)
    assert float(de.get("startTime")) == 0.0 and float(de.get("stopTime")) == 0.5
    alg = de.find("ssd:Annotations/ssc:Annotation[@type='com.opensimulationplatform']/osp:Algorithm/"
                  "osp:FixedStepAlgorithm", NS)
    assert float(alg.get("baseStepSize")) == 1e-3
    sets = root.findall(".//ssv:ParameterSet", NS)
    assert len(sets) == 3 and {s.get("name") for s in sets} == {"initialValues"}  # one name: ecos applies all
    comps = {c.get("name"): c.get("source") for c in root.iterfind(".//ssd:Component", NS)}
    assert comps == {"bogie": "resources/CurvingBogie.fmu", "inner_wheel": "resources/CurveSquealWheel.fmu",
                     "outer_wheel": "resources/CurveSquealWheel.fmu"}
    back = read_ssp(short_archive)
    assert back.experiment.step == 1e-3 and back.experiment.stop == 0.5 and back.experiment.steps == 500


def _read_back(master, archive, names):
    """The values of ``names`` ({component: [parameter]}) as the master holds them after one step."""
    out = {}
    if master == "libcosim":
        from libcosimpy.CosimExecution import CosimExecution
        from libcosimpy.CosimObserver import CosimObserver
        ex = CosimExecution.from_ssp_file(str(archive))
        obs = CosimObserver.create_last_value()
        ex.add_observer(observer=obs)
        assert ex.step(step_count=1)
        idx = {s.name.decode(): s.index for s in ex.slave_infos()}
        for comp, params in names.items():
            ref = {v.name.decode(): (v.reference, v.type)
                   for v in ex.slave_variables(idx[comp])}
            for p in params:
                vr, t = ref[p]
                if t == 2:  # String
                    out[comp, p] = obs.last_string_values(idx[comp], [vr])[0].decode()
                else:
                    out[comp, p] = obs.last_real_values(idx[comp], [vr])[0]
    elif master == "ecos":
        from ecospy import EcosSimulation
        sim = EcosSimulation(step_size=1e-3, ssp_path=str(archive))
        assert sim.init(0.0, parameter_set="initialValues")
        sim.step(1)
        for comp, params in names.items():
            for p in params:
                try:
                    out[comp, p] = sim.get_real(f"{comp}::{p}")
                except Exception:  # noqa: BLE001 - not a Real: a String
                    out[comp, p] = sim.get_string(f"{comp}::{p}")
        sim.terminate()
        sim.free()
    return out


@pytest.fixture(scope="module")
def r150(curve_fmus, tmp_path_factory):
    """The R = 150 m curve (the command's default route, 10.8 s), one archive, three masters."""
    from tools import require_library
    require_library("libtbb.so.12")
    d = tmp_path_factory.mktemp("r150")
    return {m: run_curve(R150, folder=d / m, fmus=curve_fmus, master=m) for m in ("libcosim", "ecos", "fmpy")}


def test_the_r150_archive_gives_the_same_numbers_in_libcosim_ecos_and_fmpy(r150):
    a = r150["libcosim"]
    assert a.summary()["squeal"] and a.summary()["squeal_frequency_hz"] > 300.0
    for m in ("ecos", "fmpy"):
        b = r150[m]
        assert b.master == m
        for k in a.bogie:
            assert np.array_equal(a.bogie[k], b.bogie[k]), (m, k)
        for w in WHEELS:
            for k in a.wheels[w]:
                assert np.array_equal(a.wheels[w][k], b.wheels[w][k]), (m, w, k)  # bit for bit: 0 <= 1e-9
        assert {k: v for k, v in b.summary().items() if k not in ("master", "ssp")} == \
               {k: v for k, v in a.summary().items() if k not in ("master", "ssp")}
    # time bookkeeping: libcosim counts integer nanoseconds (the fmpy master copies it), ecos adds
    # the step to a double; the bogie rounds the master's time to 1 ns, so both feed it the same x
    n = len(a.time)
    assert n == 10800 and np.array_equal(a.time, r150["fmpy"].time) and np.array_equal(a.time, np.arange(1, n + 1) / 1e3)
    drift = np.abs(r150["ecos"].time - a.time)
    assert 0.0 < drift.max() < 1e-10


def test_every_parameter_of_the_archive_is_applied_in_each_master(r150, curve_fmus):
    from squeal_model.variables import CURVING, WHEEL
    defaults = {v.name: v.start for v in WHEEL.variables}
    archive = r150["libcosim"].archive
    values = _wheel_values(_ssd(archive))
    # values the FMUs' defaults do not have, so the outputs show them (the wheel's default scheme and
    # step may change: the archive states them, and the masters' read-back below shows them applied)
    assert values["inner_wheel"]["initial_condition"] == "quasi_static" != defaults["initial_condition"]
    # a connected input has no start value: the .ssd sets start values only for what is not connected (the
    # masters pass the bogie's initial outputs along the connections in initialization mode)
    assert not set(values["inner_wheel"]) & {"angle_of_attack", "rolling_speed", "normal_load"}
    from squeal_model.studies.curve import CURVE_SCHEME
    from squeal_model.studies.sweep import DEFAULT_DT
    assert values["inner_wheel"]["scheme"] == CURVE_SCHEME and float(values["inner_wheel"]["time_step"]) == \
        DEFAULT_DT[CURVE_SCHEME]
    bogie_defaults = {v.name: v.start for v in CURVING.variables}
    assert float(values["bogie"]["tangent_length"]) == 20.0 != bogie_defaults["tangent_length"]
    # the trajectories: the bogie's outputs are the curving model of the archive's route (its own
    # defaults, a 50 m tangent, would keep alpha at 0 up to 50 m), and the wheels start at rest
    # (quasi_static; the FMU's default V_0.01 kicks them)
    ref = naive_curving_outputs(r150["libcosim"].bogie["position"], SPEED, R150, BogieParameters())
    for m, run in r150.items():
        assert np.allclose(run.bogie["angle_of_attack"], ref["alpha"], rtol=1e-12, atol=1e-15), m
        assert np.allclose(run.bogie["normal_load_outer"], ref["N_outer"], rtol=1e-12), m
        on_tangent = run.bogie["position"] < R150.tangent_length
        for w in WHEELS:
            assert np.all(run.wheels[w]["contact_velocity"][on_tangent] == 0.0), (m, w)
    # the values each master holds, read back from the master itself
    names = {c: list(v) for c, v in values.items()}
    for m in ("libcosim", "ecos"):
        got = _read_back(m, archive, names)
        for (c, p), v in got.items():
            want = values[c][p]
            assert (v == want) if isinstance(v, str) else (v == float(want)), (m, c, p, v, want)


def test_a_start_value_for_a_connected_input_is_refused_naming_it(curve_fmus):
    from squeal_model.physics.curving import BogieParameters, Route
    from squeal_model.studies.curve import curve_system
    system = curve_system(Route(), BogieParameters(), 10.0, curve_fmus[0], curve_fmus[1], 1e-3, 0.01,
                          wheel={"normal_load": 40e3, "mu0": 0.35})
    p = system.problems()
    assert len(p) == 2 and all("normal_load = 40000.0: a start value of a connected input" in x for x in p), p
    assert not any("mu0" in x for x in p)


def test_ecos_applies_one_named_set_per_initialization_so_per_component_names_lose_values(short_archive, tmp_path):
    """Why the sets share one name: with the old per-component names, ecos applies one of them."""
    from tools import require_library
    require_library("libtbb.so.12")
    from ecospy import EcosSimulation
    old = tmp_path / "per_component_names.ssp"
    with zipfile.ZipFile(short_archive) as src, zipfile.ZipFile(old, "w") as dst:
        for item in src.namelist():
            data = src.read(item)
            if item == "SystemStructure.ssd":
                root = etree.fromstring(data)
                for c in root.iterfind(".//ssd:Component", NS):
                    c.find(".//ssv:ParameterSet", NS).set("name", f"{c.get('name')}_parameters")
                data = etree.tostring(root, xml_declaration=True, encoding="UTF-8")
            dst.writestr(item, data)
    for archive, set_name, applied in ((short_archive, "initialValues", True), (old, "bogie_parameters", False)):
        sim = EcosSimulation(step_size=1e-3, ssp_path=str(archive))
        assert sim.init(0.0, parameter_set=set_name)
        sim.step(1)
        ic = sim.get_string("inner_wheel::initial_condition")
        assert (ic == "quasi_static") is applied, (set_name, ic)
        assert sim.get_real("bogie::tangent_length") == 2.0  # the bogie's own set is applied in both
        sim.terminate()
        sim.free()


def test_fmpys_own_ssp_runner_cannot_run_the_curve(short_archive):
    """fmpy 0.3's simulate_ssp applies only a parameter set passed by the caller (not the archive's
    bindings), and its set_value has no String: the wheels' scheme and initial condition cannot be set."""
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import ParameterSet, read_ssd
    ssd = read_ssd(str(short_archive))
    prefixed = ParameterSet(name="initialValues")
    for c in ssd.system.elements:
        for b in c.parameterBindings:
            for ps in b.parameterValues:
                for p in ps.parameters:
                    p.name = f"{c.name}.{p.name}"
                    prefixed.parameters.append(p)
    with pytest.raises(Exception, match="Unsupported type: String"):
        simulate_ssp(str(short_archive), stop_time=0.002, step_size=1e-3, parameter_set=prefixed)
    # without a set it runs, but with the FMUs' defaults: the bogie on its own 50 m tangent, not the 2 m one
    res = simulate_ssp(str(short_archive), stop_time=0.5, step_size=1e-3)
    x = 0.5 * SPEED
    assert res["bogie.angle_of_attack"][-1] == 0.0
    ref = naive_curving_outputs(np.array([x]), SPEED, SHORT, BogieParameters())["alpha"][0]
    assert ref > 1e-3  # what the archive's route gives there
    ours = run_ssp(short_archive, "fmpy", {"bogie": ["angle_of_attack"]})
    assert ours["bogie", "angle_of_attack"][-1] == pytest.approx(ref, rel=1e-12)
    assert len(ours.plot().axes) == 1


def test_a_bad_system_or_archive_is_one_error_listing_every_problem(tmp_path):
    from squeal_model import SystemStructure, ValidationError, write_ssp
    from squeal_model.studies.ssp import Component, Connector, Experiment
    bad = SystemStructure("bad", (Component("a", tmp_path / "missing.fmu", (Connector("y", "output"),)),
                                  Component("a", tmp_path / "missing.fmu", (Connector("u", "sideways", "Float"),))),
                          (("a", "y", "b", "u"), ("a", "nope", "a", "u")), Experiment(0.0, -1.0, 0.0))
    with pytest.raises(ValidationError) as e:
        write_ssp(tmp_path / "bad.ssp", bad)
    text = str(e.value)
    for needle in ("experiment.step = 0.0 s is outside the allowed range (0, inf) s", "experiment.stop = -1.0 s",
                   "component names ['a', 'a'] are not unique", "a.u: kind = 'sideways' is not one of input, output",
                   "a.u: type = 'Float' is not one of Real, Integer, Boolean, String",
                   "connection a.y -> b.u: no component 'b'", "connection a.nope -> a.u: a has no output connector 'nope'"):
        assert needle in text, (needle, text)
    good = SystemStructure("good", (Component("a", tmp_path / "missing.fmu"),), ())
    with pytest.raises(ValidationError, match="missing.fmu: FMU not found"):
        write_ssp(tmp_path / "good.ssp", good)
    with pytest.raises(ValidationError, match="does not end in .ssp"):
        write_ssp(tmp_path / "good.zip", good)
    with pytest.raises(ValidationError, match="is not an SSP archive"):
        run_ssp(tmp_path / "nothing.ssp", "fmpy", {})
    assert not list(tmp_path.iterdir())  # nothing written


def _cli(*args, cwd):
    return subprocess.run([sys.executable, "-m", "squeal_model", "curve", *args], capture_output=True, text=True,
                          cwd=cwd, timeout=600)


@pytest.mark.parametrize("scheme, dt", [(None, None), ("exponential", 1e-5), ("newmark", 1e-6), ("hermite", 2.5e-5)])
def test_curve_defaults_to_the_schemes_own_step(scheme, dt, tmp_path):
    out = tmp_path / "out"
    args = ["--tangent", "1", "--transition", "1", "--length", "3", "--out", str(out), "--json"]
    proc = _cli(*args, *(["--scheme", scheme] if scheme else []), cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-2000:]
    s = json.loads(proc.stdout)
    if scheme is None:  # the curve's default is the wheel FMUs' own (the variable table's start values)
        from squeal_model.variables import WHEEL
        scheme, dt = WHEEL.var("scheme").start, WHEEL.var("time_step").start
    assert s["scheme"] == scheme and s["time_step_s"] == dt and s["communication_step_s"] == 1e-3
    archive = out / "curve_R150.ssp"
    assert s["ssp"] == str(archive) and sorted(os.listdir(out)) == ["curve_R150.png", "curve_R150.ssp", "summary.json"]
    values = _wheel_values(_ssd(archive))
    for w in WHEELS:
        assert values[w]["scheme"] == s["scheme"] and float(values[w]["time_step"]) == dt


def test_curve_time_step_option_is_applied(tmp_path):
    out = tmp_path / "out"
    proc = _cli("--tangent", "1", "--transition", "1", "--length", "3", "--out", str(out), "--json",
                "--time-step", "2e-5", "--master", "fmpy", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert json.loads(proc.stdout)["time_step_s"] == 2e-5
    assert float(_wheel_values(_ssd(out / "curve_R150.ssp"))["inner_wheel"]["time_step"]) == 2e-5


@pytest.mark.parametrize("value, needle", [
    ("0", "--time-step = 0.0 s is outside the allowed range [1e-07, 0.0001] s"),
    ("-1e-6", "--time-step = -1e-06 s is outside the allowed range [1e-07, 0.0001] s"),
    ("2e-4", "--time-step = 0.0002 s is outside the allowed range [1e-07, 0.0001] s"),
    ("nan", "--time-step = nan s is outside the allowed range [1e-07, 0.0001] s"),
    ("abc", "argument --time-step: invalid float value: 'abc'"),
])
def test_bad_time_step_is_an_error_naming_the_option_value_and_range(value, needle, tmp_path):
    proc = _cli(f"--time-step={value}", cwd=tmp_path)
    assert proc.returncode == 2 and needle in proc.stderr and "Traceback" not in proc.stderr, proc.stderr


def test_a_missing_ecospy_is_named_before_the_work(tmp_path):
    code = ("import sys; sys.modules['ecospy'] = None; sys.argv = ['squeal_model', 'curve', '--master', 'ecos']; "
            "from squeal_model.cli import main; sys.exit(main())")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, timeout=120)
    assert proc.returncode == 2 and "--master ecos needs the Python package ecospy" in proc.stderr, proc.stderr
    assert "pip install 'ecospy'" in proc.stderr and "Traceback" not in proc.stderr
    assert not any(tmp_path.iterdir())


def test_a_discarded_step_stops_libcosim_and_fmpy_while_ecos_steps_on(curve_fmus, tmp_path):
    """A bogie of 990 kN static wheel load loads the outer wheel beyond its input range (1e6 N)
    in the transition: the wheel discards that step. libcosim and the fmpy master stop with an
    error; ecos ignores fmi2DoStep's status (docs/ssp.md), so its run goes on with the wheel's
    outputs frozen at their last good values."""
    from tools import require_library
    require_library("libtbb.so.12")
    from squeal_model import ValidationError
    route = Route(tangent_length=1.0, transition_length=1.0, curve_length=2.0)
    archive = write_curve_ssp(tmp_path / "overload.ssp", route, BogieParameters(static_wheel_load=9.9e5), SPEED,
                              *curve_fmus, step=1e-3, stop=0.4)
    record = {"bogie": ["normal_load_outer"], "outer_wheel": ["contact_velocity"]}
    for master in ("libcosim", "fmpy"):
        with pytest.raises(ValidationError, match="communication step 134"):
            run_ssp(archive, master, record)
    res = run_ssp(archive, "ecos", record)
    over = np.flatnonzero(res["bogie", "normal_load_outer"] > 1e6)
    assert over[0] == 133  # the bogie at t = 0.134 s: the input of the wheel's step 134, which it discards
    u = res["outer_wheel", "contact_velocity"]
    assert np.all(u[134:] == u[133]) and np.all(np.diff(u[124:134]) != 0)  # moving until 0.134 s, then frozen


def test_libcosim_reads_the_archive_its_folder_or_its_ssd(short_archive, tmp_path):
    from libcosimpy.CosimExecution import CosimExecution
    folder = tmp_path / "unzipped"
    with zipfile.ZipFile(short_archive) as zf:
        zf.extractall(folder)
    for source in (short_archive, folder, folder / "SystemStructure.ssd"):
        ex = CosimExecution.from_ssp_file(str(source))
        assert sorted(s.name.decode() for s in ex.slave_infos()) == ["bogie", "inner_wheel", "outer_wheel"]
        assert ex.step(step_count=3) and ex.status().current_time == 3_000_000  # the annotation's 1 ms


def test_the_bogie_clock_is_the_masters_time_to_the_nanosecond(curve_fmus, tmp_path):
    """Two clocks for the same 10 800 steps of 1 ms: libcosim's (t_k = k 1e6 ns / 1e9, h =
    t_k+1 - t_k) and ecos's (t_k+1 = t_k + h, accumulated): the bogie gives the same position
    bit for bit, x = x0 + V t_k+1 with t rounded to 1 ns."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    fmu = str(curve_fmus[1])
    md = read_model_description(fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    d = extract(fmu, str(tmp_path / "bogie"))
    xs = []
    for clock in ("libcosim", "ecos"):
        s = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier,
                      instanceName=clock)
        s.instantiate()
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.exitInitializationMode()
        t, x = 0.0, []
        for k in range(10800):
            if clock == "libcosim":
                t0, t1 = k * 1_000_000 / 1e9, (k + 1) * 1_000_000 / 1e9
                s.doStep(t0, t1 - t0)
            else:
                s.doStep(t, 1e-3)
                t += 1e-3
            x.append(s.getReal([vr["position"]])[0])
        s.terminate()
        s.freeInstance()
        xs.append(np.array(x))
    assert abs(t - 10.8) > 1e-13  # the accumulated clock has drifted ...
    assert np.array_equal(xs[0], xs[1])  # ... and the positions are the same
    speed = float(next(v.start for v in md.modelVariables if v.name == "speed"))  # its default, 30 km/h
    exact = speed * np.arange(1, 10801) / 1e3
    assert np.max(np.abs(xs[0] - exact)) < 1e-12
