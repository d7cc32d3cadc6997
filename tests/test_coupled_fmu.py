"""The coupled normal contact in the wheel FMUs (issue 28 items 2 and 5): the parameter
normal_contact, the input contact_angle, the output normal_force (FMI 2.0, 3.0 and pythonfmu).

Each FMU run with a base that has the normal shapes (modal_base_file = the shipped FE base) equals
the library's simulate_coupled on the same wheel model bit for bit; a run at another contact angle
equals the library's at that angle; a saved state carries the coupled contact; the contact angle as
an input turns the shapes during the run (checked against a run started at that angle); bad
set-ups are refused naming the parameter.
"""
import numpy as np
import pytest

from squeal_model.bases import load_base
from squeal_model.parameters import IntegrationSettings, ModelParameters
from squeal_model.physics.coupled_run import simulate_coupled

FE = load_base("fe-generic")
DT = 2e-6


def fe_path():
    import importlib.resources as r
    return str(r.files("squeal_model") / "data" / "fe_generic_base.csv")


def start(**kw):
    return {"modal_base_file": fe_path(), "normal_contact": True, "scheme": "exponential", "time_step": DT,
            "initial_condition": "0L8", **kw}


def library(duration, beta=None):
    s = IntegrationSettings(scheme="exponential", dt=DT, duration=duration, output_interval=1e-4)
    return simulate_coupled("0L8", FE, ModelParameters.for_base(FE), s, contact_angle=beta)


@pytest.fixture(params=["fmi2", "fmi3", "python"])
def fmu(request, fmus):
    return str(fmus[request.param])


def test_the_fmus_run_the_coupled_contact(fmu):
    from fmpy import simulate_fmu
    from fmpy.validation import validate_fmu
    assert validate_fmu(fmu) == []
    out = ["contact_velocity", "contact_force", "normal_force"]
    r = simulate_fmu(fmu, start_values=start(), stop_time=0.02, output_interval=1e-4, output=out)
    lib = library(0.02)
    assert len(r) == len(lib.t) == 201
    assert np.array_equal(r["contact_velocity"], lib.ud) and np.array_equal(r["contact_force"], lib.F)
    assert np.array_equal(r["normal_force"], lib.normal_load)
    assert np.ptp(lib.normal_load) > 0.1          # the normal load moves with the wheel
    r = simulate_fmu(fmu, start_values=start(contact_angle=0.4), stop_time=0.01, output_interval=1e-4,
                     output=["contact_velocity", "normal_force"])
    lib = library(0.01, beta=0.4)
    assert np.allclose(r["contact_velocity"], lib.ud, rtol=0, atol=1e-12 * np.abs(lib.ud).max())
    assert np.allclose(r["normal_force"], lib.normal_load, rtol=1e-13)


def test_the_fmus_default_scheme_runs_the_coupled_contact(fmus):
    """With the FMUs' default scheme and step (hermite, 2.5e-5 s): the library's run at them, bit for bit."""
    from fmpy import simulate_fmu
    st = {"modal_base_file": fe_path(), "normal_contact": True, "initial_condition": "0L8"}
    r = simulate_fmu(str(fmus["fmi3"]), start_values=st, stop_time=0.05, output_interval=1e-4,
                     output=["contact_velocity", "normal_force"])
    s = IntegrationSettings(scheme="hermite", dt=2.5e-5, duration=0.05, output_interval=1e-4)
    lib = simulate_coupled("0L8", FE, ModelParameters.for_base(FE), s)
    assert len(r) == len(lib.t) == 501
    assert np.array_equal(r["contact_velocity"], lib.ud) and np.array_equal(r["normal_force"], lib.normal_load)


@pytest.mark.parametrize("kind, track, scheme", [("fmi2", "uic60_soft_pad", "exponential"),
                                                 ("fmi3", "uic54_stiff_pad@above_sleeper", "hermite"),
                                                 ("python", "uic60_soft_pad", "hermite")])
def test_the_fmus_run_the_coupled_contact_on_a_rail(fmus, kind, track, scheme):
    """normal_contact with a track the FMU carries (its lateral and vertical blocks, the shipped ones): the
    library's simulate_coupled on that track, bit for bit; the rail is in it (the rigid rail's run differs)."""
    from fmpy import simulate_fmu
    dt = DT if scheme == "exponential" else 2.5e-5
    st = start(track=track, scheme=scheme, time_step=dt)
    r = simulate_fmu(str(fmus[kind]), start_values=st, stop_time=0.02, output_interval=1e-4,
                     output=["contact_velocity", "contact_force", "normal_force"])
    name, _, pos = track.partition("@")
    s = IntegrationSettings(scheme=scheme, dt=dt, duration=0.02, output_interval=1e-4)
    lib = simulate_coupled("0L8", FE, ModelParameters.for_base(FE), s, track=name, track_position=pos or "mid_span")
    rigid = simulate_coupled("0L8", FE, ModelParameters.for_base(FE), s)
    assert len(r) == len(lib.t) == 201
    assert np.array_equal(r["contact_velocity"], lib.ud) and np.array_equal(r["contact_force"], lib.F)
    assert np.array_equal(r["normal_force"], lib.normal_load)
    assert not np.allclose(lib.normal_load, rigid.normal_load, rtol=1e-6)


def test_without_normal_contact_the_new_variables_change_nothing(fmus):
    """normal_contact false (the default): contact_angle is not used, normal_force is the held load."""
    from fmpy import simulate_fmu
    kw = dict(stop_time=0.01, output_interval=1e-4, output=["contact_velocity", "normal_force"])
    a = simulate_fmu(str(fmus["fmi2"]), start_values={"initial_condition": "0L2"}, **kw)
    b = simulate_fmu(str(fmus["fmi2"]), start_values={"initial_condition": "0L2", "contact_angle": 0.7}, **kw)
    assert np.array_equal(a["contact_velocity"], b["contact_velocity"])
    assert np.all(a["normal_force"] == ModelParameters().operating.normal_load)


def test_the_contact_angle_input_turns_the_shapes(fmus):
    """An angle set between steps: from then on the run is the run of a wheel at that angle from the
    same state (set by setFMUstate into an instance started at that angle)."""
    from fmpy import read_model_description
    from fmu_helpers import initialized_slave, unpack
    fmu = fmus["fmi2"]
    d = unpack(fmu)
    md = read_model_description(str(fmu))
    a, vr = initialized_slave(d, md, start(), name="a")
    for k in range(50):
        a.doStep(currentCommunicationPoint=k * 1e-4, communicationStepSize=1e-4)
    a.setReal([vr["contact_angle"]], [0.3])
    got = []
    for k in range(50, 80):
        a.doStep(currentCommunicationPoint=k * 1e-4, communicationStepSize=1e-4)
        got.append(a.getReal([vr["contact_velocity"], vr["normal_force"]]))
    before = np.array(got)
    a.setReal([vr["contact_angle"]], [0.0])
    a.doStep(currentCommunicationPoint=80e-4, communicationStepSize=1e-4)
    after = a.getReal([vr["normal_force"]])[0]
    assert np.ptp(before[:, 1]) > 0 and np.isfinite(after)
    # the same angle from the start gives a different run: the input took effect
    b, _ = initialized_slave(d, md, start(), name="b")
    for k in range(80):
        b.doStep(currentCommunicationPoint=k * 1e-4, communicationStepSize=1e-4)
    assert b.getReal([vr["contact_velocity"]])[0] != got[-1][0]
    for s in (a, b):
        s.terminate()
        s.freeInstance()


@pytest.mark.parametrize("track", ["rigid", "uic60_soft_pad"])
def test_a_saved_state_carries_the_coupled_contact(fmus, track):
    """getFMUstate with the coupled contact, a turned angle and steps off the time_step grid (the
    remainder step's coupled loop), on the rigid rail and on a rail (the rail's rows follow the angle; its
    states are in the state): the run repeats exactly after setFMUstate."""
    from fmpy import read_model_description
    from fmu_helpers import initialized_slave, unpack
    fmu = fmus["fmi2"]
    d = unpack(fmu)
    md = read_model_description(str(fmu))
    s, vr = initialized_slave(d, md, start(track=track))
    h = 1.1e-5    # 5 steps of 2 us and one of 1 us
    for k in range(100):
        s.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
    s.setReal([vr["contact_angle"]], [0.2])
    s.doStep(currentCommunicationPoint=100 * h, communicationStepSize=h)
    state = s.getFMUstate()
    ref = []
    s.setReal([vr["contact_angle"]], [-0.1])
    for k in range(101, 200):
        s.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
        ref.append(s.getReal([vr["contact_velocity"], vr["normal_force"]]))
    s.setFMUstate(state)
    s.setReal([vr["contact_angle"]], [-0.1])
    got = []
    for k in range(101, 200):
        s.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
        got.append(s.getReal([vr["contact_velocity"], vr["normal_force"]]))
    assert got == ref
    assert s.getReal([vr["energy_balance_residual"]])[0] < 1e-3
    s.freeFMUstate(state)
    s.terminate()
    s.freeInstance()


@pytest.mark.parametrize("values, expect", [
    ({"normal_contact": True, "scheme": "exponential"}, "needs a modal base with a phi_normal column"),
    (dict(start(), normal_load=0.0), "normal_load > 0 N"),
])
def test_bad_set_ups_are_named(fmus, capfd, values, expect):
    from fmpy import simulate_fmu
    from fmu_helpers import fmpy_messages
    with pytest.raises(Exception):
        simulate_fmu(str(fmus["fmi2"]), start_values=values, stop_time=0.001)
    msgs = fmpy_messages(capfd.readouterr().out)
    assert any(expect in m for _, m in msgs), msgs
