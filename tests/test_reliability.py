"""Failure behaviour: partial results, property-based checks, long FMU runs, masters survive."""
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fmu_helpers import fmpy_messages, make_slave, set_value, value
from squeal_model import (IntegrationSettings, ModalBase, ModelParameters, SimulationError,
                          initial_state, simulate)
from squeal_model.fmu.cosim import OUTPUTS
from squeal_model.physics.initial_conditions import InitialCondition


def test_a_failing_run_says_when_and_why_and_keeps_its_results(monkeypatch):
    from squeal_model.physics import integrate
    orig = integrate._advance

    def advance(wheel, start, n, dt):  # half way through, a velocity whose damping power overflows
        rc = orig(wheel, start, n // 2, dt)
        Q, V = wheel.modal_state()
        V[0] = 1e300
        wheel.set_modal_state(Q, V)
        return rc or orig(wheel, start + n // 2, n - n // 2, dt)

    monkeypatch.setattr(integrate, "_advance", advance)
    with pytest.raises(SimulationError, match=r"t = 0\.010001 s: the state became non-finite") as exc:
        simulate("0L2", settings=IntegrationSettings(duration=0.02, output_interval=1e-5))
    res = exc.value.result
    assert len(res.t) == 1001 and res.t[-1] == pytest.approx(0.01)
    assert np.all(np.isfinite(res.ud))
    assert res.message == str(exc.value) and res.newton_iterations_per_step > 0


def test_the_step_solve_is_bracketed_even_for_a_huge_time_step(base):
    # dt = 1e-4 s with the stiff creep zone: the scalar solve stays in its bracket.
    res = simulate("V_-1.0", base, settings=IntegrationSettings(dt=1e-4, duration=0.5, output_interval=1e-4))
    assert np.all(np.isfinite(res.ud)) and res.newton_iterations_per_step < 20


modal_bases = st.integers(1, 6).flatmap(lambda n: st.tuples(
    st.lists(st.floats(20.0, 6000.0), min_size=n, max_size=n, unique=True),
    st.lists(st.floats(1e-4, 0.5), min_size=n, max_size=n),
    st.lists(st.floats(0.2, 50.0), min_size=n, max_size=n),
    st.lists(st.floats(0.005, 0.2) | st.floats(-0.2, -0.005), min_size=n, max_size=n)))


def _base(spec):
    f, z, m, phi = spec
    return ModalBase(list(range(1, len(f) + 1)), [f"m{i}" for i in range(len(f))], f, z, m, phi)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(spec=modal_bases, eps=st.floats(-2.0, 2.0), kind=st.sampled_from(["velocity", "modal"]))
def test_initial_conditions_give_the_contact_velocity_exactly(spec, eps, kind):
    base = _base(spec)
    p = ModelParameters()
    ic = InitialCondition(kind, eps, tuple(base.names) if kind == "modal" else ())
    q0, v0 = initial_state(ic, base, p)
    ud0 = eps * p.operating.angle_of_attack * p.operating.speed
    assert base.phi @ v0 == pytest.approx(ud0, rel=1e-12, abs=1e-15)
    assert np.all(q0 == 0)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(spec=modal_bases, eps=st.floats(-2.0, 2.0), speed=st.floats(2.0, 40.0), alpha=st.floats(0.0, 0.03),
       mu0=st.floats(0.1, 0.6), lam=st.floats(0.0, 0.6))
def test_energy_balance_holds_for_random_bases_and_parameters(spec, eps, speed, alpha, mu0, lam):
    base = _base(spec)
    p = ModelParameters().replace(speed=speed, angle_of_attack=alpha, mu0=mu0, lam=lam)
    res = simulate(InitialCondition("velocity", eps), base, p,
                   IntegrationSettings(duration=0.02, output_interval=1e-4))
    assert np.all(np.isfinite(res.ud))
    e = res.energy
    # the scheme's exact balance, to the round-off of n steps of the absolute form
    n = round(0.02 / 1e-6)
    mismatch = abs(e["delta_energy"] - (e["friction_work_consistent"] - e["damping_dissipation_consistent"]))
    scale = e["static_energy"] + abs(e["friction_work_consistent"]) + abs(e["damping_dissipation_consistent"])
    assert mismatch <= 50 * np.finfo(float).eps * n * scale
    # the trapezoidal check measures the time step: it is O(dt^2), so halving dt divides it
    # by about 4 (a stiff contact, e.g. a light mode in the creep zone, can make it large)
    r1 = res.energy_balance_residual
    if r1 > 1e-6:
        half = simulate(InitialCondition("velocity", eps), base, p,
                        IntegrationSettings(dt=5e-7, duration=0.02, output_interval=1e-4))
        assert half.energy_balance_residual < 0.5 * r1


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(inputs=st.lists(st.tuples(st.floats(-0.2, 0.2), st.floats(-100.0, 100.0), st.floats(-1e6, 1e6)),
                       min_size=1, max_size=8),
       case=st.sampled_from(["quasi_static", "V_0.01", "0L8", "V_-1.0"]))
def test_fmu_outputs_stay_finite_for_finite_inputs_in_range(inputs, case):
    s = make_slave(initial_condition=case)
    t = 0.0
    for alpha, speed, load in inputs:
        for name, x in (("angle_of_attack", alpha), ("rolling_speed", speed), ("normal_load", load)):
            set_value(s, name, x)
        for _ in range(5):
            assert s.do_step(t, 1e-4)
            t += 1e-4
            for v in OUTPUTS:
                assert math.isfinite(float(value(s, v.name))), (v.name, alpha, speed, load)


def _rss_mb(key="VmRSS"):
    with open("/proc/self/status") as fh:
        return next(int(line.split()[1]) for line in fh if line.startswith(key)) / 1024


def test_a_20_s_fmu_run_keeps_its_memory_flat_and_finite(tmp_path, built_fmu):
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    fmu = built_fmu
    md = read_model_description(fmu)
    d = extract(fmu, str(tmp_path / "u"))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    s = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName="long")
    s.instantiate()
    s.setString([vr["initial_condition"]], ["V_1.0"])
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    refs = [vr[v.name] for v in OUTPUTS if v.name != "squeal_active"]
    h, rss, worst = 1e-4, {}, 0.0
    for k in range(200_000):
        s.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
        out = s.getReal(refs)
        if not all(math.isfinite(x) for x in out):
            pytest.fail(f"non-finite output at t = {k * h} s: {out}")
        worst = max(worst, abs(out[0]))
        if k + 1 in (20_000, 200_000):
            rss[k + 1] = _rss_mb()
    s.terminate()
    s.freeInstance()
    peak = _rss_mb("VmHWM")
    print(f"\n20 s FMU run: RSS {rss[20_000]:.1f} MB at 2 s, {rss[200_000]:.1f} MB at 20 s, peak {peak:.1f} MB; "
          f"max |u_dot| {worst:.3f} m/s")
    assert rss[200_000] - rss[20_000] < 5.0


@pytest.mark.parametrize("start, needle", [
    ({"mu0": float("nan")}, "mu0 = nan"),
    ({"time_step": -1e-6}, "time_step = -1e-06"),
    ({"modal_base_file": "/nonexistent/base.csv"}, "does not exist"),
    ({"initial_condition": "0L99"}, "initial_condition = '0L99'"),
    ({"angle_of_attack": float("inf")}, "angle_of_attack = inf"),
])
@pytest.mark.parametrize("kind", ["fmi2", "python"])
def test_fmpy_bad_start_values_stop_cleanly_with_a_logged_error(fmus, kind, start, needle, capsys):
    from fmpy import simulate_fmu
    from fmpy.fmi1 import FMICallException
    fmu = str(fmus[kind])
    if kind == "fmi2":  # the native FMU fails fmi2ExitInitializationMode with fmi2Error
        with pytest.raises(FMICallException) as exc:
            simulate_fmu(fmu, start_values=start, stop_time=0.01, output_interval=1e-3, debug_logging=True)
        assert exc.value.status == 3
    else:  # pythonfmu cannot fail fmi2ExitInitializationMode: the first doStep reports it
        r = simulate_fmu(fmu, start_values=start, stop_time=0.01, output_interval=1e-3, debug_logging=True)
        assert r["time"][-1] < 0.01  # stopped at the first step (fmi2Discard), not crashed
    messages = fmpy_messages(capsys.readouterr().out)
    errors = [m for st, m in messages if st == 3]
    assert any(needle in m for m in errors), messages
    ok = simulate_fmu(fmu, stop_time=0.01, output_interval=1e-3)  # the master goes on
    assert ok["time"][-1] == pytest.approx(0.01)


@pytest.mark.parametrize("kind", ["fmi2", "python"])
def test_fmpy_bad_input_mid_run_stops_cleanly(fmus, kind, capsys):
    from fmpy import simulate_fmu
    built_fmu = str(fmus[kind])
    sig = np.array([(0.0, 0.011), (0.005, 0.011), (0.0051, float("nan")), (1.0, float("nan"))],
                   dtype=[("time", float), ("angle_of_attack", float)])
    r = simulate_fmu(built_fmu, input=sig, stop_time=0.02, output_interval=1e-4, debug_logging=True)
    assert 0.004 < r["time"][-1] < 0.0056
    assert any("angle_of_attack = nan" in m for st, m in fmpy_messages(capsys.readouterr().out) if st == 3)


def test_libcosimpy_bad_input_mid_run_stops_cleanly_and_a_new_execution_works(built_fmu):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimSlave import CosimLocalSlave
    ns = 1_000_000_000
    ex = CosimExecution.from_step_size(step_size=int(1e-4 * ns))
    idx = ex.add_local_slave(local_slave=CosimLocalSlave(fmu_path=built_fmu, instance_name="w"))
    vr = {v.name.decode(): v.reference for v in ex.slave_variables(idx)}
    ovr = CosimManipulator.create_override()
    ex.add_manipulator(manipulator=ovr)
    assert ex.step(step_count=10)
    ovr.slave_real_values(idx, [vr["rolling_speed"]], [float("nan")])
    assert not ex.step(step_count=1)
    ex2 = CosimExecution.from_step_size(step_size=int(1e-4 * ns))
    ex2.add_local_slave(local_slave=CosimLocalSlave(fmu_path=built_fmu, instance_name="w2"))
    assert ex2.step(step_count=10)


def test_fmu_runs_are_bit_identical(built_fmu):
    from fmpy import simulate_fmu
    a = simulate_fmu(built_fmu, start_values={"initial_condition": "V_1.0"}, stop_time=0.05, output_interval=5e-5)
    b = simulate_fmu(built_fmu, start_values={"initial_condition": "V_1.0"}, stop_time=0.05, output_interval=5e-5)
    for name in a.dtype.names:
        assert np.array_equal(a[name], b[name]), name


def test_arguments_of_another_type_are_an_error_naming_them():
    """simulate("0L2", ModelParameters()) (the parameters where the base goes) ended in an
    AttributeError deep inside (a user's review)."""
    from squeal_model import ModelParameters, ValidationError, simulate, stability
    with pytest.raises(ValidationError, match=r"base = ModelParameters\(.* is a ModelParameters; expected ModalBase"):
        simulate("0L2", ModelParameters())
    with pytest.raises(ValidationError, match=r"settings = 0.5 is a float; expected IntegrationSettings"):
        simulate("0L2", None, ModelParameters(), 0.5)
    with pytest.raises(ValidationError, match=r"base = 'notabase' is a str; expected ModalBase"):
        stability("notabase")
