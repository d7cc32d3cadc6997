"""The native FMUs (FMI 2.0 and FMI 3.0, no Python at run time) against the library and the
pythonfmu FMU: the same C core, so the same numbers; bad input, bad states and bad files give
an error status and a message, never a crash."""
import math
import re
import struct
import subprocess
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

from tools import require
from fmu_helpers import fmu_settings, initialized_slave, unpack
from squeal_model import _kernel, simulate
from squeal_model.physics.initial_conditions import case_names
from squeal_model.variables import WHEEL


@pytest.mark.parametrize("kind", ["fmi2", "fmi3", "python"])
def test_every_fmu_validates_and_describes_the_table(fmus, kind):
    fmu = str(fmus[kind])
    assert not validate_fmu(fmu)
    md = read_model_description(fmu)
    by_name = {v.name: v for v in md.modelVariables}
    assert float(md.defaultExperiment.stopTime) == 2.0 and float(md.defaultExperiment.stepSize) == 5e-5
    from squeal_model.fmu.sources import declared
    assert declared(WHEEL).var("contact_position").max == 0.03   # the built-in base's phi table: [-0.05, 0.03] m
    for vr, v in enumerate(declared(WHEEL).variables):
        got = by_name[v.name]
        assert got.causality == v.causality and (got.description or "") == v.description, v.name
        if kind != "python":
            assert got.valueReference == vr
        if v.type == "Real":
            assert (got.unit or "") == v.unit, v.name
            assert (v.min is None) == (got.min is None) and (v.min is None or float(got.min) == v.min), v.name
            assert (v.max is None) == (got.max is None) and (v.max is None or float(got.max) == v.max), v.name
        if v.causality != "output":
            start = got.start
            if v.type == "Real":
                assert float(start) == v.start, v.name
            elif v.type == "String":
                assert (start or "") == v.start, v.name


def test_native_binaries_need_only_the_c_runtime(fmus):
    with zipfile.ZipFile(fmus["fmi2"]) as z:
        names = z.namelist()
    assert "binaries/linux64/CurveSquealWheel.so" in names
    assert not any(n.startswith("resources/") for n in names)  # nothing but the binaries and the description
    d = unpack(fmus["fmi2"])
    ldd = subprocess.run(["ldd", str(d / "binaries/linux64/CurveSquealWheel.so")], capture_output=True, text=True)
    libs = {line.split()[0] for line in ldd.stdout.splitlines() if "=>" in line}
    assert libs <= {"libc.so.6", "libm.so.6"}, libs


def test_the_win64_binary_needs_only_the_c_runtime(fmus):
    require("x86_64-w64-mingw32-gcc")  # the FMUs carry win64 binaries where the cross compiler is installed
    objdump = require("x86_64-w64-mingw32-objdump")
    dll = unpack(fmus["fmi2"]) / "binaries/win64/CurveSquealWheel.dll"
    assert dll.exists()
    out = subprocess.run([objdump, "-p", str(dll)], capture_output=True, text=True).stdout
    dlls = {line.split(":")[1].strip() for line in out.splitlines() if "DLL Name" in line}
    assert dlls <= {"KERNEL32.dll", "msvcrt.dll"}, dlls


@pytest.mark.parametrize("kind", ["fmi2", "fmi3"])
def test_native_run_of_0L2_equals_the_library_bit_for_bit(fmus, kind):
    r = simulate_fmu(str(fmus[kind]), start_values={"initial_condition": "0L2"}, stop_time=2.0, output_interval=5e-5,
                     output=["contact_velocity", "contact_force"])
    lib = simulate("0L2", settings=fmu_settings(duration=2.0, output_interval=5e-5))
    assert np.array_equal(r["contact_velocity"], lib.ud) and np.array_equal(r["contact_force"], lib.F)


def _run(fmu, start=None, inputs=None, stop=0.3, h=1e-4, outputs=("contact_velocity", "contact_force",
                                                                     "contact_velocity_rms", "squeal_frequency",
                                                                     "sound_power_level_a")):
    return simulate_fmu(str(fmu), start_values=start or {}, input=inputs, stop_time=stop, output_interval=h,
                        output=list(outputs))


def _same(a, b):
    return all(np.array_equal(a[n], b[n]) for n in a.dtype.names)


def test_python_and_native_fmus_agree_on_the_22_cases(fmus):
    for name in case_names():
        a = _run(fmus["fmi2"], {"initial_condition": name}, stop=0.1)
        b = _run(fmus["python"], {"initial_condition": name}, stop=0.1)
        assert _same(a, b), name


def test_python_and_native_fmus_agree_on_a_curve_entry_and_a_wheel_lift(fmus):
    v, n = 30 / 3.6, 51e3
    ramp = np.array([(0.0, 0.0, v, n), (0.1, 0.011, v, n), (0.25, 0.011, v, n), (0.2501, 0.011, v, -100.0),
                     (0.3, 0.011, v, -100.0), (0.3001, 0.011, v, n), (1.0, 0.011, v, n)],
                    dtype=[("time", float), ("angle_of_attack", float), ("rolling_speed", float),
                           ("normal_load", float)])
    start = {"initial_condition": "quasi_static", "angle_of_attack": 0.0}
    a = _run(fmus["fmi2"], start, ramp, stop=0.5)
    b = _run(fmus["python"], start, ramp, stop=0.5)
    assert _same(a, b)
    lifted = (a["time"] > 0.2505) & (a["time"] <= 0.3)
    assert np.all(a["contact_force"][lifted] == 0.0) and np.any(a["contact_force"][~lifted] != 0.0)


def test_four_native_instances_in_one_libcosimpy_execution_each_equal_their_own_run(fmus):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave
    fmu = str(fmus["fmi2"])
    setups = [{"initial_condition": "0L2"}, {"initial_condition": "V_0.1", "mu0": 0.35},
              {"initial_condition": "0L5", "angle_of_attack": 0.009}, {"initial_condition": "U_0.5", "normal_load": 45e3}]

    def run(selected):
        ex = CosimExecution.from_step_size(step_size=100_000)  # 1e-4 s
        obs = CosimObserver.create_last_value()
        ex.add_observer(observer=obs)
        idx = []
        for k in selected:
            i = ex.add_local_slave(local_slave=CosimLocalSlave(fmu_path=fmu, instance_name=f"w{k}"))
            vr = {v.name.decode(): v.reference for v in ex.slave_variables(i)}
            for name, value in setups[k].items():
                if isinstance(value, str):
                    assert ex.string_initial_value(i, vr[name], value)
                else:
                    assert ex.real_initial_value(i, vr[name], value)
            idx.append((k, i, vr["contact_velocity"]))
        out = {k: [] for k in selected}
        for _ in range(300):
            assert ex.step(step_count=1)
            for k, i, ref in idx:
                out[k].append(obs.last_real_values(i, [ref])[0])
        return {k: np.array(v) for k, v in out.items()}

    together = run([0, 1, 2, 3])
    for k in range(4):
        alone = run([k])[k]
        assert np.array_equal(together[k], alone), setups[k]
    assert len({together[k].tobytes() for k in range(4)}) == 4


def _slave(fmu, unpacked, log, **start):
    return initialized_slave(unpacked, read_model_description(str(fmu)), start)


def test_truncated_or_garbage_states_are_an_error_never_a_crash(fmus):
    fmu = fmus["fmi2"]
    d = unpack(fmu)
    s, vr = _slave(fmu, d, None, initial_condition="V_0.1")
    for k in range(10):
        s.doStep(currentCommunicationPoint=k * 1e-4, communicationStepSize=1e-4)
    blob = bytes(s.serializeFMUstate(s.getFMUstate()))
    rng = np.random.default_rng(1)
    bad = [blob[:10], blob[:-1], blob + b"x", b"", bytes(len(blob)), rng.bytes(len(blob)),
           blob[:40] + bytes([blob[40] ^ 1]) + blob[41:], blob[:-1] + bytes([blob[-1] ^ 0x10])]
    for b in bad:
        with pytest.raises(FMICallException) as exc:
            s.deSerializeFMUstate(b)
        assert exc.value.status == 3
    good = s.deSerializeFMUstate(blob)  # still works, and the instance is intact
    s.setFMUstate(good)
    s.doStep(currentCommunicationPoint=1e-3, communicationStepSize=1e-4)
    # a state of an instance set up differently (another time step) is refused
    s2, _ = _slave(fmu, d, None, initial_condition="V_0.1", time_step=2e-6)
    with pytest.raises(FMICallException):
        s2.deSerializeFMUstate(blob)
    for x in (s, s2):
        x.terminate()
        x.freeInstance()



def _fnv1a(data: bytes) -> int:
    h = 1469598103934665603
    for b in data:
        h = ((h ^ b) * 1099511628211) & 0xFFFFFFFFFFFFFFFF
    return h


def _edited(blob: bytes, offset: int, fmt: str, value) -> bytes:
    """The state with one field of its payload replaced and the header's checksum recomputed (core/common/sq_model.h:
    a 48-byte header whose last 8 bytes are the FNV-1a of the payload)."""
    b = bytearray(blob)
    struct.pack_into("<" + fmt, b, 48 + offset, value)
    struct.pack_into("<Q", b, 40, _fnv1a(bytes(b[48:])))
    return bytes(b)


def _payload_double(blob: bytes, offset: int) -> float:
    return struct.unpack_from("<d", blob, 48 + offset)[0]


SCI = {name: 8 * i for i, name in enumerate(_kernel.SCALARS)}
N_SC = len(SCI)
EDITS = {   # field edited in a valid state, and the message's words (core/wheel/sq_wheel_run.c, state_problem)
    "ring position past the ring": (SCI["ring_pos"], "d", 1e9, "monitor ring position = 1000000000.0; allowed: an integer in [0, 999]"),
    "negative ring position": (SCI["ring_pos"], "d", -1.0, "monitor ring position = -1.0; allowed"),
    "fractional ring position": (SCI["ring_pos"], "d", 2.5, "monitor ring position = 2.5; allowed"),
    "block count past the block": (SCI["blk_count"], "d", 1e6, "samples in the monitor's current block = 1000000.0; allowed: an integer in [0, 1]"),
    "ring position not the fill count's": (SCI["ring_pos"], "d", 3.0, "does not follow from the blocks filled"),
    "force-rate history 7": (SCI["hist"], "d", 7.0, "force-rate history = 7.0; allowed: an integer in [0, 2]"),
    "step count NaN": (SCI["step"], "d", float("nan"), "step count = nan; allowed"),
    "remainder steps past the step count": (8 * (N_SC + 21), "q", 10 ** 15, "1000000000000000 remainder steps"),
    "remainder time longer than its steps": (8 * (N_SC + 19), "d", 1.0, "remainder steps of 1 s in all"),
    "monitor phase of a whole step": (8 * (N_SC + 22) + 16, "d", 2.5e-5, "monitor phase 2.5000000000000001e-05 s"),
    "failed flag 2": (8 * (N_SC + 22) + 12, "i", 2, "failed flag = 2.0; allowed: an integer in [0, 1]"),
}


@pytest.mark.parametrize("edit", list(EDITS))
def test_an_edited_state_with_a_valid_checksum_is_refused_before_anything_is_restored(fmus, edit, capsys):
    """A state whose counters were edited (and its checksum recomputed) would index outside the monitor's ring
    or run 1e15 internal steps in one doStep: deserializing it is an error naming the field, and the instance goes on
    exactly as if it had not been tried."""
    offset, fmt, value, words = EDITS[edit]
    fmu = fmus["fmi2"]
    d = unpack(fmu)
    runs = []
    for attempt in (False, True):
        s, vr = _slave(fmu, d, None, initial_condition="V_0.1", time_step=2.5e-5)
        for k in range(60):   # 6 ms: the ring of 50 us blocks has 120 filled
            s.doStep(currentCommunicationPoint=k * 1e-4, communicationStepSize=1e-4)
        blob = bytes(s.serializeFMUstate(s.getFMUstate()))
        if attempt:
            assert _edited(blob, 0, "d", _payload_double(blob, SCI["w"])) == blob   # the editor keeps a valid state
            with pytest.raises(FMICallException) as exc:
                s.deSerializeFMUstate(_edited(blob, offset, fmt, value))
            assert exc.value.status == 3
            assert words in capsys.readouterr().out
        out = []
        for k in range(60, 120):
            s.doStep(currentCommunicationPoint=k * 1e-4, communicationStepSize=1e-4)
            out.append(s.getReal([vr["contact_velocity"], vr["contact_velocity_rms"]]))
        runs.append(np.array(out))
        s.terminate()
        s.freeInstance()
    assert np.array_equal(runs[0], runs[1])


MALFORMED = {
    "missing column": ("mode,name,frequency_hz,damping_ratio,phi\n1,a,100,0.01,0.1\n", "missing column(s) modal_mass_kg"),
    "nan": ("mode,name,frequency_hz,damping_ratio,modal_mass_kg,phi\n1,a,nan,0.01,1,0.1\n", "frequency_hz = nan"),
    "duplicate": ("mode,name,frequency_hz,damping_ratio,modal_mass_kg,phi\n1,a,100,0.01,1,0.1\n1,b,200,0.01,1,0.1\n",
                  "duplicate mode numbers: 1"),
    "text": ("mode,name,frequency_hz,damping_ratio,modal_mass_kg,phi\n1,a,abc,0.01,1,0.1\n", "frequency_hz = 'abc' is not a number"),
    "fields": ("mode,name,frequency_hz,damping_ratio,modal_mass_kg,phi\n1,a,100,0.01\n", "2: 4 fields, expected 6"),
    "empty": ("# nothing\n", "no header and no data rows"),
    "binary": ("mode\x00\x01", "is binary"),
    "zero phi": ("mode,name,frequency_hz,damping_ratio,modal_mass_kg,phi\n1,a,100,0.01,1,0\n", "phi is zero for every mode"),
}


@pytest.mark.parametrize("what", sorted(MALFORMED))
def test_a_malformed_modal_base_file_is_an_error_with_a_message(fmus, tmp_path, what, capsys):
    text, needle = MALFORMED[what]
    path = tmp_path / "base.csv"
    path.write_bytes(text.encode("latin-1"))
    with pytest.raises(FMICallException) as exc:
        simulate_fmu(str(fmus["fmi2"]), start_values={"modal_base_file": str(path), "initial_condition": "V_0.1"},
                     stop_time=0.001, output_interval=1e-4, debug_logging=True)
    assert exc.value.status == 3
    out = capsys.readouterr().out
    assert needle in out and "modal_base_file" in out, out
    # the library's reader says the same
    from squeal_model import ModalBase, ValidationError
    with pytest.raises(ValidationError, match=re.escape(needle)):
        ModalBase.from_csv(path)


def test_a_custom_base_file_runs_the_same_as_the_library(fmus, tmp_path, base):
    path = tmp_path / "three.csv"
    small = base.select(["WS1", "0L2", "0L3"])
    small.to_csv(path)
    for case in ("V_0.1", "U_0.5", "0L2"):
        r = _run(fmus["fmi2"], {"modal_base_file": str(path), "initial_condition": case}, stop=0.05, h=5e-5,
                 outputs=("contact_velocity",))
        lib = simulate(case, small, settings=fmu_settings(duration=0.05, output_interval=5e-5))
        assert np.array_equal(r["contact_velocity"], lib.ud), case


@pytest.mark.parametrize("start, needle", [
    ({"mu0": float("nan")}, "mu0 = nan"), ({"scheme": "rk4"}, "scheme = 'rk4' is not one of newmark, exponential"),
    ({"initial_condition": "custom", "initial_kind": "modal", "initial_modes": "0L2,nope"}, "mode = 'nope'"),
])
def test_fmi3_bad_start_values_are_an_error_with_a_message(fmus, start, needle):
    messages = []

    def logger(env, status, category, message):  # fmi3LogMessageCallback; referenced for the whole run
        messages.append((status, message.decode()))

    with pytest.raises(Exception, match="fmi3ExitInitializationMode"):
        simulate_fmu(str(fmus["fmi3"]), start_values=start, stop_time=0.001, output_interval=1e-4,
                     debug_logging=True, logger=logger)
    assert any(st == 3 and needle in m for st, m in messages), messages


def test_fmi3_state_save_restore_and_serialize(fmus):
    from fmpy.fmi3 import FMU3Slave
    fmu = fmus["fmi3"]
    md = read_model_description(str(fmu))
    d = unpack(fmu)
    s = FMU3Slave(guid=md.guid, unzipDirectory=str(d), modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName="s3")
    s.instantiate()
    vr = {v.name: v.valueReference for v in md.modelVariables}
    s.setString([vr["initial_condition"]], ["V_0.1"])
    s.enterInitializationMode(startTime=0.0)
    s.exitInitializationMode()

    def run(t0, n):
        out = []
        for k in range(n):
            s.doStep(currentCommunicationPoint=t0 + k * 1e-4, communicationStepSize=1e-4)
            out.append(s.getFloat64([vr["contact_velocity"]])[0])
        return np.array(out)

    run(0.0, 50)
    state = s.getFMUState()
    blob = s.serializeFMUState(state)
    a = run(5e-3, 50)
    s.setFMUState(state)
    b = run(5e-3, 50)
    s.setFMUState(s.deserializeFMUState(blob))
    c = run(5e-3, 50)
    assert np.array_equal(a, b) and np.array_equal(a, c)
    assert s.getFloat64([vr["time"]])[0] == pytest.approx(0.01)
    s.terminate()
    s.freeInstance()


def test_native_fmu_bad_input_mid_run_is_a_discard_naming_the_input(fmus):
    fmu = fmus["fmi2"]
    d = unpack(fmu)
    md = read_model_description(str(fmu))
    s = FMU2Slave(guid=md.guid, unzipDirectory=str(d), modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName="s")
    s.instantiate(loggingOn=True)
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    vr = {v.name: v.valueReference for v in md.modelVariables}
    s.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-4)
    s.setReal([vr["rolling_speed"]], [math.inf])
    with pytest.raises(FMICallException) as exc:
        s.doStep(currentCommunicationPoint=1e-4, communicationStepSize=1e-4)
    assert exc.value.status == 2  # fmi2Discard
    with pytest.raises(FMICallException):  # a fixed parameter cannot change after initialization
        s.setReal([vr["mu0"]], [0.4])
    s.terminate()
    s.freeInstance()


def test_a_wrong_guid_is_refused(fmus):
    fmu = fmus["fmi2"]
    d = unpack(fmu)
    md = read_model_description(str(fmu))
    s = FMU2Slave(guid="{00000000-0000-0000-0000-000000000000}", unzipDirectory=str(d),
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName="s")
    with pytest.raises(Exception):
        s.instantiate()


def test_squeal_frequency_is_zero_or_above_50_hz_through_a_falling_speed_transient(fmus):
    # a user's input sequence (speed falling to 0.05 m/s, wheel lift, a reversal, then 10 m/s at 80 kN):
    # the window's largest line at or above 50 Hz is then at times the lowest one with a larger line
    # below it, where the unguarded Gaussian interpolation read -735.5 Hz (and 19-24 Hz) before the fix
    sig = np.array([(0, 0, 8.33, 51e3), (0.05, 0.011, 8.33, 51e3), (0.1, 0.011, 2, 30e3), (0.15, 0.011, 0.05, 0),
                    (0.2, -0.01, -3, -100), (0.25, 0.02, 10, 80e3), (0.3, 0.02, 10, 80e3)],
                   dtype=[("time", float), ("angle_of_attack", float), ("rolling_speed", float),
                          ("normal_load", float)])
    r = simulate_fmu(str(fmus["fmi2"]), input=sig, stop_time=0.3, output_interval=1e-4,
                     start_values={"initial_condition": "quasi_static", "angle_of_attack": 0.0})
    f = r["squeal_frequency"]
    assert np.all(np.isfinite(f))
    assert np.all((f == 0.0) | (f >= 50.0 - 0.5 * 20.0)), f[(f != 0.0) & (f < 40.0)]   # half a 20-Hz line
    assert np.count_nonzero(f) > 100   # it squeals in this run: the check is not empty


def test_repeated_steps_after_a_discard_repeat_the_first_error_without_nesting_it(fmus):
    """FMI 3.0 allows fmi3DoStep after a discarded one; each then says which error stopped the model,
    and the message stays the first error's (it grew by "stopped after an earlier error: " per call)."""
    from fmpy.fmi3 import FMU3Slave
    messages = []

    def logger(env, status, category, message):   # referenced for the whole run
        messages.append(message.decode())

    md = read_model_description(str(fmus["fmi3"]))
    s = FMU3Slave(guid=md.guid, unzipDirectory=str(unpack(fmus["fmi3"])),
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName="s3")
    s.instantiate(loggingOn=True, logMessage=logger)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    s.enterInitializationMode(startTime=0.0)
    s.exitInitializationMode()
    s.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-4)
    s.setFloat64([vr["rolling_speed"]], [math.inf])
    for k in range(1, 5):
        try:
            s.doStep(currentCommunicationPoint=k * 1e-4, communicationStepSize=1e-4)
        except Exception:   # noqa: BLE001 - the discarded steps
            pass
    again = [m for m in messages if "stopped after an earlier error" in m]
    assert len(again) == 3 and len(set(again)) == 1, again
    assert again[0].count("stopped after an earlier error") == 1 and "rolling_speed" in again[0]
    s.terminate()
    s.freeInstance()
