"""The built FMUs (native FMI 2.0 and pythonfmu, both on the C core): validated, simulated with
fmpy and libcosimpy, against the library."""

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from squeal_model import simulate, stability
from squeal_model.fmu.cosim import dominant_frequency
from fmu_helpers import fmu_settings, initialized_slave


@pytest.fixture(scope="module", params=["fmi2", "python"])
def fmu(request, fmus):
    return str(fmus[request.param])


@pytest.fixture(scope="module")
def unpacked(fmu, tmp_path_factory):
    d = tmp_path_factory.mktemp("unpacked")
    extract(fmu, str(d))
    return str(d)


def test_fmu_validates_with_units(fmu):
    assert not validate_fmu(fmu)
    md = read_model_description(fmu)
    units = {u.name for u in md.unitDefinitions}
    assert {"m/s", "N", "rad", "Hz", "s", "m"} <= units
    by_name = {v.name: v for v in md.modelVariables}
    assert by_name["contact_velocity"].unit == "m/s" and by_name["contact_force"].unit == "N"
    assert by_name["angle_of_attack"].causality == "input" and by_name["angle_of_attack"].unit == "rad"
    assert all(v.description for v in md.modelVariables)
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate
    assert md.defaultExperiment.stopTime == "2.0" and float(md.defaultExperiment.stepSize) == 5e-5


def test_fmpy_run_of_0L2_matches_the_library(fmu):
    r = simulate_fmu(fmu, start_values={"initial_condition": "0L2"}, stop_time=2.0, output_interval=5e-5,
                     output=["contact_velocity", "contact_force"])
    lib = simulate("0L2", settings=fmu_settings(duration=2.0, output_interval=5e-5))
    assert len(r) == len(lib.t) and r["time"][-1] == pytest.approx(2.0)
    assert np.array_equal(r["contact_velocity"], lib.ud)  # the library's own C core: bit for bit
    assert np.array_equal(r["contact_force"], lib.F)


def _slave(unpacked, md, **start):
    return initialized_slave(unpacked, md, start)


def _run(s, vr, t0, n, h=1e-4):
    out = []
    for k in range(n):
        s.doStep(currentCommunicationPoint=t0 + k * h, communicationStepSize=h)
        out.append(s.getReal([vr["contact_velocity"]])[0])
    return np.array(out)


def test_state_save_restore_and_serialize_reproduce_the_trajectory(fmu, unpacked):
    md = read_model_description(fmu)
    s, vr = _slave(unpacked, md, initial_condition="V_0.1")
    _run(s, vr, 0.0, 100)
    state = s.getFMUstate()
    blob = s.serializeFMUstate(state)
    a = _run(s, vr, 0.01, 100)
    s.setFMUstate(state)
    b = _run(s, vr, 0.01, 100)
    s.setFMUstate(s.deSerializeFMUstate(blob))
    c = _run(s, vr, 0.01, 100)
    assert np.array_equal(a, b) and np.array_equal(a, c)
    s.freeFMUstate(state)
    # reset gives the same trajectory as a fresh instance
    s.reset()
    s.setString([vr["initial_condition"]], ["V_0.1"])
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    d = _run(s, vr, 0.0, 200)
    assert np.array_equal(d[100:], a)
    # ... and save/restore still reproduces the trajectory after the reset
    state = s.getFMUstate()
    e = _run(s, vr, 0.02, 50)
    s.setFMUstate(state)
    assert np.array_equal(_run(s, vr, 0.02, 50), e)
    s.setFMUstate(s.deSerializeFMUstate(s.serializeFMUstate(state)))
    assert np.array_equal(_run(s, vr, 0.02, 50), e)
    s.freeFMUstate(state)
    s.terminate()
    s.freeInstance()


def test_bad_input_is_a_discard_and_the_master_survives(fmu, unpacked):
    from fmpy.fmi1 import FMICallException
    md = read_model_description(fmu)
    s, vr = _slave(unpacked, md)
    _run(s, vr, 0.0, 10)
    s.setReal([vr["normal_load"]], [float("nan")])
    with pytest.raises(FMICallException) as exc:
        s.doStep(currentCommunicationPoint=1e-3, communicationStepSize=1e-4)
    assert exc.value.status == 2  # fmi2Discard, not fmi2Fatal
    s.terminate()
    s.freeInstance()
    s2, vr2 = _slave(unpacked, md)  # the process and the FMU are still usable
    assert len(_run(s2, vr2, 0.0, 10)) == 10
    s2.terminate()
    s2.freeInstance()


def test_two_instances_do_not_interact(fmu, unpacked):
    md = read_model_description(fmu)
    a, vra = _slave(unpacked, md, initial_condition="0L2")
    b, vrb = _slave(unpacked, md, initial_condition="V_0.1", mu0=0.35)
    ua, ub = [], []
    for k in range(300):
        a.doStep(currentCommunicationPoint=k * 1e-4, communicationStepSize=1e-4)
        b.doStep(currentCommunicationPoint=k * 1e-4, communicationStepSize=1e-4)
        ua.append(a.getReal([vra["contact_velocity"]])[0])
        ub.append(b.getReal([vrb["contact_velocity"]])[0])
    lib = simulate("0L2", settings=fmu_settings(duration=0.03, output_interval=1e-4))
    assert np.array_equal(np.array(ua), lib.ud[1:])
    assert not np.array_equal(np.array(ua), np.array(ub))
    for s in (a, b):
        s.terminate()
        s.freeInstance()


def test_monitor_at_1ms_agrees_with_the_full_rate_run(fmu):
    r = simulate_fmu(fmu, start_values={"initial_condition": "0L2"}, stop_time=0.6, output_interval=1e-3,
                     output=["contact_velocity_rms", "squeal_frequency", "squeal_active"])
    dt = fmu_settings().dt
    lib = simulate("0L2", settings=fmu_settings(duration=0.6, output_interval=dt))
    blocks = lib.ud[1:].reshape(-1, int(round(50e-6 / dt)))  # 50 us blocks of u_dot at every internal step
    for t_check in (0.1, 0.35, 0.6):
        k = int(round(t_check / 1e-3))
        nb = int(round(t_check / 50e-6))
        win = blocks[max(0, nb - 1000):nb]
        rms = np.sqrt(np.mean(win ** 2))
        assert r["contact_velocity_rms"][k] == pytest.approx(rms, rel=1e-9)
        # squeal_frequency is refreshed every 10 ms: t_check is on that grid
        f_ref = dominant_frequency(win.mean(axis=1), 50e-6) if rms >= 1e-3 else 0.0
        assert r["squeal_frequency"][k] == pytest.approx(f_ref, abs=1e-6)
    assert r["squeal_active"][-1] and abs(r["squeal_frequency"][-1] - 386.3) < 2.0


def test_sound_power_output_agrees_with_the_radiation_model(fmu):
    from squeal_model.physics.radiation import sound_power_level_from_signal
    r = simulate_fmu(fmu, start_values={"initial_condition": "0L2"}, stop_time=1.5, output_interval=1e-3,
                     output=["sound_power_level", "sound_power_level_a"])
    dt = fmu_settings().dt
    lib = simulate("0L2", settings=fmu_settings(duration=1.5, output_interval=dt))
    last = lib.ud[-int(round(0.05 / dt)):]  # the final 50 ms window at every internal step, no block averaging
    for weighting, name in (("Z", "sound_power_level"), ("A", "sound_power_level_a")):
        ref = sound_power_level_from_signal(last, 1.0 / dt, base=lib.base, weighting=weighting)
        assert r[name][-1] == pytest.approx(ref, abs=0.2)
    assert r["sound_power_level"][0] == 0.0 and np.all(np.isfinite(r["sound_power_level"]))


def test_libcosimpy_master_gives_the_same_outputs(fmu):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave
    ns = 1_000_000_000
    ex = CosimExecution.from_step_size(step_size=int(1e-4 * ns))
    idx = ex.add_local_slave(local_slave=CosimLocalSlave(fmu_path=fmu, instance_name="wheel"))
    vr = {v.name.decode(): v.reference for v in ex.slave_variables(idx)}
    assert ex.string_initial_value(idx, vr["initial_condition"], "0L2")
    obs = CosimObserver.create_last_value()
    ex.add_observer(observer=obs)
    got = []
    for _ in range(200):
        assert ex.step(step_count=1)
        got.append(obs.last_real_values(idx, [vr["contact_velocity"]])[0])
    lib = simulate("0L2", settings=fmu_settings(duration=0.02, output_interval=1e-4))
    assert np.array_equal(np.array(got), lib.ud[1:])


def test_curve_entry_grows_at_the_stability_rate_and_ends_on_a_limit_cycle(fmu):
    v, n_load = 30 / 3.6, 51e3
    ramp = np.array([(0.0, 0.0, v, n_load), (0.2, 0.011, v, n_load), (10.0, 0.011, v, n_load)],
                    dtype=[("time", float), ("angle_of_attack", float), ("rolling_speed", float),
                           ("normal_load", float)])
    h = 1e-4
    r = simulate_fmu(fmu, start_values={"initial_condition": "quasi_static", "angle_of_attack": 0.0},
                     input=ramp, stop_time=2.0, output_interval=h, output=["contact_velocity", "contact_velocity_rms"])
    t, ud = r["time"], r["contact_velocity"]
    st = stability(__import__("squeal_model").default_base())
    i = st.most_unstable
    sigma, f_mode = st.growth_rate[i], st.frequency_hz[i]
    # amplitude of the most unstable mode's spectral line over 50 ms windows (this also
    # separates it from the slow 10 Hz drift of the wheelset during the ramp)
    n = int(0.05 / h)
    nw = len(t) // n
    seg = ud[: nw * n].reshape(nw, n)
    freq = np.fft.rfftfreq(n, h)
    k = int(np.argmin(np.abs(freq - f_mode)))
    amp = np.abs(np.fft.rfft(seg * np.hanning(n), axis=1))[:, k - 2:k + 3].max(axis=1)
    tw = t[: nw * n].reshape(nw, n).mean(axis=1)
    final = amp[-10:].mean()
    grow = (tw > 0.25) & (amp > 1e-4 * final) & (amp < 3e-2 * final)
    assert grow.sum() >= 5
    rate = np.polyfit(tw[grow], np.log(amp[grow]), 1)[0]
    print(f"\ncurve entry: mode {st.name[i]} ({f_mode:.1f} Hz) grows at {rate:.3f} 1/s, stability gives "
          f"{sigma:.3f} 1/s; final p-p {np.ptp(ud[-500:]):.4f} m/s")
    assert rate == pytest.approx(sigma, rel=0.10)
    last = ud[-int(0.2 / h):]
    halves = np.ptp(last[: len(last) // 2]), np.ptp(last[len(last) // 2:])
    assert halves[1] == pytest.approx(halves[0], rel=0.02)  # a limit cycle: constant amplitude
    assert halves[1] > 0.05
