"""The slave class called in-process (no FMU binary): behaviour of do_step and errors."""
import math

import numpy as np
import pytest
from pythonfmu.enums import Fmi2Status

from fmu_helpers import make_slave, set_value, step_slave, value, fmu_settings
from squeal_model import ModalBase, simulate


def test_slave_reproduces_the_library_run():
    s = make_slave(initial_condition="0L2")
    ud = step_slave(s, 2000, 5e-5)
    lib = simulate("0L2", settings=fmu_settings(duration=0.1, output_interval=5e-5))
    assert np.array_equal(ud, lib.ud[1:])  # the same C core: bit for bit


def test_outputs_are_consistent():
    s = make_slave(initial_condition="V_0.1")
    step_slave(s, 10, 1e-4)
    alpha, speed, load = (value(s, n) for n in ("angle_of_attack", "rolling_speed", "normal_load"))
    assert value(s, "creepage") == pytest.approx(alpha + value(s, "contact_velocity") / speed, rel=1e-14)
    assert value(s, "contact_force") == pytest.approx(-load * value(s, "friction_coefficient"), rel=1e-14)


@pytest.mark.parametrize("h", [0.0, -1e-3, 1e300, float("nan")])
def test_bad_communication_step_is_a_clean_stop(h):
    s = make_slave()
    assert s.do_step(0.0, h) is False
    assert any(st == Fmi2Status.error and "communication step size" in m for st, m in s.logs)
    assert s.do_step(0.0, 5e-5) is False  # stays stopped


@pytest.mark.parametrize("name, value", [("angle_of_attack", math.nan), ("rolling_speed", math.inf),
                                         ("normal_load", -math.inf), ("angle_of_attack", 0.5)])
def test_bad_input_mid_run_is_named(name, value):
    s = make_slave()
    assert len(step_slave(s, 5, 5e-5)) == 5
    set_value(s, name, value)
    assert s.do_step(2.5e-4, 5e-5) is False
    msg = [m for st, m in s.logs if st == Fmi2Status.error][0]
    assert name in msg and repr(value) in msg and "allowed range" in msg


def test_bad_parameters_are_all_reported_at_initialization(tmp_path):
    s = make_slave(mu0=-1.0, time_step=0.0, initial_condition="nope")
    errors = [m for st, m in s.logs if st == Fmi2Status.error]
    assert len(errors) == 1 and "mu0 = -1.0" in errors[0] and "time_step = 0.0" in errors[0]
    assert s.do_step(0.0, 5e-5) is False
    s = make_slave(modal_base_file=str(tmp_path / "missing.csv"))
    assert any("does not exist" in m for _, m in s.logs)
    s = make_slave(initial_condition="nope")
    assert any("initial_condition = 'nope'" in m for _, m in s.logs)


def test_custom_modal_base_and_custom_initial_condition(tmp_path, base):
    path = tmp_path / "b.csv"
    base.select(["WS1", "0L2", "0L3"]).to_csv(path)
    s = make_slave(modal_base_file=str(path), initial_condition="custom", initial_kind="modal",
                   initial_modes="0L3", initial_epsilon=0.5)
    assert not [m for st, m in s.logs if st == Fmi2Status.error]
    assert value(s, "contact_velocity") == pytest.approx(0.5 * 0.011 * 30 / 3.6, rel=1e-12)
    assert len(step_slave(s, 100, 1e-4)) == 100


def test_wheel_lift_and_standstill_are_physical_with_a_warning():
    s = make_slave(initial_condition="V_0.1")
    step_slave(s, 10, 1e-4)
    set_value(s, "normal_load", 0.0)
    ud = step_slave(s, 20, 1e-4, t0=1e-3)
    assert len(ud) == 20 and np.all(np.isfinite(ud))
    assert value(s, "contact_force") == 0.0 and value(s, "friction_coefficient") == 0.0
    assert any(st == Fmi2Status.warning and "wheel lift" in m for st, m in s.logs)
    set_value(s, "normal_load", 51e3)
    set_value(s, "rolling_speed", 0.0)
    ud = step_slave(s, 20, 1e-4, t0=3e-3)
    assert len(ud) == 20 and np.all(np.isfinite(ud)) and math.isfinite(value(s, "creepage"))
    assert any(st == Fmi2Status.warning and "min_speed" in m for st, m in s.logs)
    set_value(s, "rolling_speed", -8.0)  # rolling backwards: the slip alpha V_x reverses, and so does the force
    step_slave(s, 4000, 1e-4, t0=5e-3)  # the 10 Hz wheelset modes settle on the new side
    force = step_slave(s, 1000, 1e-4, t0=0.405, record="contact_force")
    creep = step_slave(s, 1000, 1e-4, t0=0.505, record="creepage")
    assert np.mean(creep) == pytest.approx(-0.011, rel=0.05)
    assert np.mean(force) == pytest.approx(51e3 * 0.2994, rel=0.05)


def test_state_save_restore_is_exact():
    s = make_slave(initial_condition="V_0.1")
    step_slave(s, 50, 1e-4)
    state = s._get_fmu_state()
    a = step_slave(s, 50, 1e-4, t0=5e-3)
    s._set_fmu_state(state)
    b = step_slave(s, 50, 1e-4, t0=5e-3)
    assert np.array_equal(a, b)
    blob = type(s)._fmu_state_to_bytes(state)
    s._set_fmu_state(type(s)._fmu_state_from_bytes(blob))
    c = step_slave(s, 50, 1e-4, t0=5e-3)
    assert np.array_equal(a, c)
