"""The contact position live: phi(y) from a base's phi@Y table in the step loop of the library
and of every FMU. A ramp of the contact_position input across the tread gives, through the
native FMI 2.0 and 3.0 FMUs, the pythonfmu slave and the in-process core, the library's run of
the same ramp bit for bit; the power balance holds across the moves; out-of-range positions
are an error naming the table's range."""
import math

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.fmi1 import FMICallException

from fmu_helpers import initialized_slave, make_slave, unpack
from test_phi_table import POSITIONS, table_base
from squeal_model import (IntegrationSettings, ModalBase, ModelParameters, ValidationError, default_base, simulate,
                          stability)
from squeal_model import _kernel
from squeal_model.fmu.cosim import CoSimError, CoSimModel
from squeal_model.physics.integrate import step_coefficients

H = 1e-4          # communication step [s]
N_COMM = 400      # 0.04 s
INPUTS = (0.011, 30 / 3.6, 51e3)


def ramp(k: int) -> float:
    """Contact position [m] held over communication step k: -0.025 -> 0.03 m over 0.03 s, then held."""
    return float(min(-0.025 + 0.055 * (k * H) / 0.03, 0.03))


def library_ramp(scheme=None, dt=None, case="V_0.1"):
    """The library's run of the ramp; default: the wheel FMU's scheme and step (what an FMU or the
    core's model runs at its defaults, bit for bit)."""
    from squeal_model.variables import WHEEL
    scheme = WHEEL.var("scheme").start if scheme is None else scheme
    dt = WHEEL.var("time_step").start if dt is None else dt
    times = np.arange(N_COMM) * H
    res = simulate(case, table_base(), settings=IntegrationSettings(duration=N_COMM * H, dt=dt, output_interval=H,
                                                                    scheme=scheme),
                   params=ModelParameters().replace(contact_position=ramp(0)),
                   contact_position=(times, [ramp(k) for k in range(N_COMM)]))
    return res


@pytest.fixture(scope="module")
def table_csv(tmp_path_factory):
    path = tmp_path_factory.mktemp("tab") / "table_base.csv"
    table_base().to_csv(path)
    return str(path)


@pytest.mark.parametrize("scheme", ["newmark", "exponential"])
def test_coefficients_at_another_phi_equal_the_full_computation_bit_for_bit(scheme):
    b = default_base()
    rng = np.random.default_rng(7)
    ones = ModalBase(numbers=b.numbers, names=b.names, frequency_hz=b.frequency_hz, damping_ratio=b.damping_ratio,
                     modal_mass=b.modal_mass, phi=np.ones(b.n_modes))
    unit = step_coefficients(ones, 1e-5, scheme)[0]
    for _ in range(3):
        phi = b.phi * rng.uniform(-2, 2, b.n_modes)
        full = _kernel.coefficients(scheme, np.ascontiguousarray(b.modal_mass), np.ascontiguousarray(b.damping),
                                    np.ascontiguousarray(b.stiffness), phi, 1e-5)
        fast = _kernel.coefficients_at_phi(scheme, unit, phi)
        assert np.array_equal(full[0], fast[0]) and full[1] == fast[1] and full[2] == fast[2]


def test_a_fixed_position_is_the_base_taken_there_and_0_is_todays_base():
    b = table_base()
    s = IntegrationSettings(duration=0.02, output_interval=1e-5)
    at = simulate("0L2", b, settings=s, contact_position=0.013)
    there = simulate("0L2", b.at_contact_position(0.013), settings=s, contact_position=0.013)
    assert np.array_equal(at.ud, there.ud) and np.array_equal(at.F, there.F)
    assert not np.array_equal(at.ud, simulate("0L2", b, settings=s).ud)
    # phi@0 = phi: the table base at 0 is today's default base, bit for bit
    assert np.array_equal(simulate("0L2", b, settings=s).ud, simulate("0L2", settings=s).ud)
    st = stability(b, contact_position=0.02)
    assert np.array_equal(st.damping_ratio, stability(b.at_contact_position(0.02), contact_position=0.02).damping_ratio)
    assert not np.array_equal(st.damping_ratio, stability(b).damping_ratio)


def test_a_run_whose_schedule_starts_away_from_the_parameters_can_be_analysed():
    """analyse() takes the run's base where the run took it (the schedule's start), not again
    at the parameters' position; its unstable frequencies are the stability analysis's there."""
    res = simulate("0L2", table_base(), settings=IntegrationSettings(duration=0.05, output_interval=1e-5),
                   contact_position=([0.0, 0.02], [-0.02, 0.02]))
    assert res.base.contact_position == -0.02
    lc = res.analyse()
    st = stability(table_base(), contact_position=-0.02)
    assert lc.peak_to_peak_velocity > 0 and "0L2" in st.unstable_modes


def test_the_power_balance_holds_across_the_moves():
    res = library_ramp("newmark", 1e-6)   # the scheme-consistent balance is Newmark's
    assert res.energy["residual_consistent"] < 1e-8, res.energy
    assert res.energy["residual"] < 1e-4, res.energy


def test_the_in_process_core_ramp_equals_the_library_bit_for_bit(table_csv):
    lib = library_ramp()
    m = CoSimModel()
    m.initialize({"initial_condition": "V_0.1", "modal_base_file": table_csv, "contact_position": ramp(0)}, INPUTS)
    out = [m.contact_velocity]
    forces = [m.contact_force]
    for k in range(N_COMM):
        m.do_step(k * H, H, *INPUTS, contact_position=ramp(k))
        out.append(m.contact_velocity)
        forces.append(m.contact_force)
    assert np.array_equal(np.array(out), lib.ud) and np.array_equal(np.array(forces), lib.F)
    # the save/restore of a state carries the contact position
    m2 = CoSimModel()
    m2.initialize({"initial_condition": "V_0.1", "modal_base_file": table_csv, "contact_position": 0.03}, INPUTS)
    for k in range(5):
        m2.do_step(k * H, H, *INPUTS)
    blob = m2.get_state()
    m2.do_step(5 * H, H, *INPUTS)
    a = m2.contact_velocity
    m2.do_step(6 * H, H, *INPUTS, contact_position=-0.02)
    m2.set_state(blob)
    assert m2.contact_position == 0.03
    m2.do_step(5 * H, H, *INPUTS)
    assert m2.contact_velocity == a


def test_the_exponential_scheme_ramp_equals_the_library_bit_for_bit(table_csv):
    lib = library_ramp("exponential", 1e-5)
    m = CoSimModel()
    m.initialize({"initial_condition": "V_0.1", "modal_base_file": table_csv, "contact_position": ramp(0),
                  "scheme": "exponential", "time_step": 1e-5}, INPUTS)
    out = [m.contact_velocity]
    for k in range(N_COMM):
        m.do_step(k * H, H, *INPUTS, contact_position=ramp(k))
        out.append(m.contact_velocity)
    assert np.array_equal(np.array(out), lib.ud)


def _fmu2(fmu, start):
    return initialized_slave(unpack(fmu), read_model_description(str(fmu)), start)


def test_native_fmi2_ramp_equals_the_library_bit_for_bit(fmus, table_csv):
    lib = library_ramp()
    s, vr = _fmu2(fmus["fmi2"], {"initial_condition": "V_0.1", "modal_base_file": table_csv,
                                 "contact_position": ramp(0)})
    out = [s.getReal([vr["contact_velocity"]])[0]]
    for k in range(N_COMM):
        s.setReal([vr["contact_position"]], [ramp(k)])
        s.doStep(currentCommunicationPoint=k * H, communicationStepSize=H)
        out.append(s.getReal([vr["contact_velocity"]])[0])
    assert np.array_equal(np.array(out), lib.ud)
    s.terminate()
    s.freeInstance()


def test_native_fmi3_ramp_equals_the_library_bit_for_bit(fmus, table_csv):
    from fmpy.fmi3 import FMU3Slave
    lib = library_ramp()
    fmu = fmus["fmi3"]
    md = read_model_description(str(fmu))
    s = FMU3Slave(guid=md.guid, unzipDirectory=str(unpack(fmu)), modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName="s3")
    s.instantiate()
    vr = {v.name: v.valueReference for v in md.modelVariables}
    s.setString([vr["initial_condition"]], ["V_0.1"])
    s.setString([vr["modal_base_file"]], [table_csv])
    s.setFloat64([vr["contact_position"]], [ramp(0)])
    s.enterInitializationMode(startTime=0.0)
    s.exitInitializationMode()
    out = [s.getFloat64([vr["contact_velocity"]])[0]]
    for k in range(N_COMM):
        s.setFloat64([vr["contact_position"]], [ramp(k)])
        s.doStep(currentCommunicationPoint=k * H, communicationStepSize=H)
        out.append(s.getFloat64([vr["contact_velocity"]])[0])
    assert np.array_equal(np.array(out), lib.ud)
    s.terminate()
    s.freeInstance()


def test_the_pythonfmu_slave_ramp_equals_the_library_bit_for_bit(table_csv):
    lib = library_ramp()
    s = make_slave(initial_condition="V_0.1", modal_base_file=table_csv, contact_position=ramp(0))
    by_name = {v.name: v for v in s.vars.values()}
    out = [by_name["contact_velocity"].getter()]
    for k in range(N_COMM):
        by_name["contact_position"].setter(ramp(k))
        assert s.do_step(k * H, H)
        out.append(by_name["contact_velocity"].getter())
    assert np.array_equal(np.array(out), lib.ud)


def _no_table(base):
    from dataclasses import replace
    return replace(base, phi_table_positions=None, phi_table=None)


def test_out_of_range_positions_are_an_error_naming_the_range(fmus, table_csv, capsys):
    rng = r"\[-0\.03, 0\.035\] m"
    with pytest.raises(ValidationError, match=r"contact_position = 0\.05 m is outside the range " + rng):
        simulate("V_0.1", table_base(), settings=IntegrationSettings(duration=1e-3),
                 contact_position=([0.0, 5e-4], [0.0, 0.05]))
    with pytest.raises(ValidationError, match=r"contact\.contact_position = 1\.5 m is outside the allowed range"):
        simulate("V_0.1", table_base(), params=ModelParameters().replace(contact_position=1.5))
    with pytest.raises(ValidationError, match=r"outside the range \[0, 0\] m"):   # a base without a table: 0 only
        stability(_no_table(default_base()), contact_position=0.01)
    with pytest.raises(ValidationError, match=r"outside the range \[-0\.05, 0\.03\] m"):   # the shipped base's table
        stability(default_base(), contact_position=0.04)
    # the core: set-up and a step
    m = CoSimModel()
    with pytest.raises(CoSimError, match=r"input contact_position = -0\.04 m is outside the range " + rng):
        m.initialize({"modal_base_file": table_csv, "contact_position": -0.04}, INPUTS)
    with pytest.raises(CoSimError, match=r"input contact_position = 0\.04 m is outside the range \[-0\.05, 0\.03\] m"):
        m.initialize({"contact_position": 0.04}, INPUTS)   # the shipped base's table
    m.initialize({"modal_base_file": table_csv}, INPUTS)
    m.do_step(0.0, H, *INPUTS)
    with pytest.raises(CoSimError, match=r"at t = 0\.0001 s: input contact_position = 0\.04 m is outside the range "
                                         + rng):
        m.do_step(H, H, *INPUTS, contact_position=0.04)
    with pytest.raises(CoSimError, match="input contact_position = nan"):
        m.initialize({"modal_base_file": table_csv}, INPUTS)
        m.do_step(0.0, H, *INPUTS, contact_position=math.nan)
    # the native FMU: fmi2Discard with the message, the instance stays stopped
    s, vr = _fmu2(fmus["fmi2"], {"modal_base_file": table_csv})
    s.doStep(currentCommunicationPoint=0.0, communicationStepSize=H)
    s.setReal([vr["contact_position"]], [0.04])
    with pytest.raises(FMICallException) as exc:
        s.doStep(currentCommunicationPoint=H, communicationStepSize=H)
    assert exc.value.status == 2  # fmi2Discard
    with pytest.raises(FMICallException):  # FMI 2.0 section 4.2.4: no fmi2SetReal in state stepFailed
        s.setReal([vr["contact_position"]], [0.0])
    with pytest.raises(FMICallException):
        s.doStep(currentCommunicationPoint=H, communicationStepSize=H)
    s.terminate()
    s.freeInstance()


def test_a_baked_in_table_base_moves_like_a_file_base(table_csv):
    """build-fmu --base with a table: the built-in data carry the table (cosim.wheel_data, the
    FMU glue's POS and TABLE arrays); a ramp equals the library's."""
    from squeal_model.fmu.sources import DATA_C, sources
    from squeal_model.variables import WHEEL
    glue = sources(WHEEL, table_base())[DATA_C]   # the FMU's generated data (the glue itself is plain C)
    assert "static const double TABLE[]" in glue and f"{len(POSITIONS)}, POS, TABLE" in glue
    assert "17, POS, TABLE" in sources(WHEEL)[DATA_C]   # the shipped base's own table (docs/model.md §6)
    from dataclasses import replace
    assert "0, NULL, NULL" in sources(WHEEL, replace(table_base(), phi_table_positions=None, phi_table=None))[DATA_C]
    lib = library_ramp()
    m = CoSimModel(table_base())
    m.initialize({"initial_condition": "V_0.1", "contact_position": ramp(0)}, INPUTS)
    out = [m.contact_velocity]
    for k in range(N_COMM):
        m.do_step(k * H, H, *INPUTS, contact_position=ramp(k))
        out.append(m.contact_velocity)
    assert np.array_equal(np.array(out), lib.ud)


def test_a_base_taken_at_a_position_is_valid_there_only_and_orbits_take_the_position():
    b = table_base().at_contact_position(0.02)
    assert b.contact_position == 0.02 and b.contact_position_range == (0.02, 0.02)
    assert b.at_contact_position(0.02) is b
    s = IntegrationSettings(duration=0.01, output_interval=1e-5)
    p = ModelParameters().replace(contact_position=0.02)
    assert np.array_equal(simulate("0L2", b, p, s).ud, simulate("0L2", table_base(), p, s).ud)
    with pytest.raises(ValidationError, match=r"outside the range \[0\.02, 0\.02\] m .*its contact position 0\.02 m"):
        simulate("0L2", b, settings=s)
    assert np.array_equal(table_base().at_contact_position(0.02).phi, table_base().phi_at(0.02))


def test_the_cli_takes_the_contact_position(table_csv, capsys):
    from squeal_model.cli import main
    assert main(["stability", "--base", table_csv, "--contact-position", "0.02", "--json"]) == 0
    import json
    got = json.loads(capsys.readouterr().out)
    want = stability(table_base(), contact_position=0.02)
    assert [r["damping_ratio"] for r in got["modes"]] == want.damping_ratio.tolist()
    assert main(["stability", "--base", table_csv, "--contact-position", "0.05"]) == 2
    err = capsys.readouterr().err
    assert "contact_position = 0.05 m is outside the range [-0.03, 0.035] m" in err and "Traceback" not in err
