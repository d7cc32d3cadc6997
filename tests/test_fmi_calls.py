"""The FMI call sequence of the native FMUs against the standards' state machines.

A C host compiled here (tests/c_host/fmi2_calls.c, fmi3_calls.c) calls every exported FMI 2.0
and FMI 3.0 function in every state the FMU can be brought to, with valid arguments, with
null pointers and with a null instance, and prints one line per call. The expected statuses
come from the standards' tables, transcribed below independently of the wrappers' masks:
FMI 2.0 section 4.2.4 (the table of functions allowed per co-simulation state), FMI 3.0
chapter 4 (the co-simulation states and their allowed functions, as the Modelica
Reference-FMUs' masks have them) and, for the error state, FMI 2.0 section 2.1.3 / FMI 3.0
section 2.2.3 (after Error: Reset, FreeInstance, the FMU state functions; Get for debugging).
A call outside its states is Error with a message naming the function and the state; a null
pointer with a count is Error naming the argument; nothing crashes (the host runs in a
subprocess; it also runs under valgrind)."""
import subprocess
from pathlib import Path

import pytest
from fmpy import read_model_description

from fmu_helpers import unpack
from tools import require

from squeal_model.variables import WHEEL

HERE = Path(__file__).parent / "c_host"

# -- FMI 2.0 -------------------------------------------------------------------------------
S2 = ("instantiated", "initializationMode", "stepComplete", "stepFailed", "terminated", "error")
ALL2 = set(S2)
GET2 = {"initializationMode", "stepComplete", "stepFailed", "terminated", "error"}
SET2 = {"instantiated", "initializationMode", "stepComplete"}
STATUS2 = {"stepComplete", "stepFailed", "terminated"}
ALLOWED2 = {
    "fmi2SetDebugLogging": ALL2, "fmi2FreeInstance": ALL2, "fmi2SetupExperiment": {"instantiated"},
    "fmi2EnterInitializationMode": {"instantiated"}, "fmi2ExitInitializationMode": {"initializationMode"},
    "fmi2Terminate": {"stepComplete", "stepFailed"}, "fmi2Reset": ALL2,
    **{f"fmi2Get{t}": GET2 for t in ("Real", "Integer", "Boolean", "String")},
    **{f"fmi2Set{t}": SET2 for t in ("Real", "Integer", "Boolean", "String")},
    **{f: ALL2 for f in ("fmi2GetFMUstate", "fmi2SetFMUstate", "fmi2FreeFMUstate", "fmi2SerializedFMUstateSize",
                         "fmi2SerializeFMUstate", "fmi2DeSerializeFMUstate")},
    "fmi2GetDirectionalDerivative": GET2, "fmi2SetRealInputDerivatives": SET2,
    "fmi2GetRealOutputDerivatives": {"stepComplete", "stepFailed", "terminated", "error"},
    "fmi2DoStep": {"stepComplete"}, "fmi2CancelStep": set(),   # stepInProgress only: never reached
    **{f"fmi2Get{t}Status": STATUS2 for t in ("", "Real", "Integer", "Boolean", "String")},
}
NOT_PROVIDED2 = {"fmi2GetDirectionalDerivative", "fmi2SetRealInputDerivatives", "fmi2GetRealOutputDerivatives"}
# statuses of allowed calls with valid arguments that are not fmi2OK
VALID2 = {("fmi2GetStatus", s): 2 for s in STATUS2} | {("fmi2GetIntegerStatus", s): 2 for s in STATUS2} \
    | {("fmi2GetStringStatus", s): 2 for s in STATUS2} | {(f, s): 3 for f in NOT_PROVIDED2 for s in ALL2}
NEEDS_SET_UP = {"instantiated", "initializationMode", "error"}   # no model state to save or restore yet
VALID2 |= {(f, s): 3 for f in ("fmi2GetFMUstate", "fmi2SetFMUstate", "fmi2DeSerializeFMUstate")
           for s in NEEDS_SET_UP}

# -- FMI 3.0 -------------------------------------------------------------------------------
S3 = ("Instantiated", "InitializationMode", "StepMode", "StepModeDiscarded", "Terminated", "error")
STEP3 = {"StepMode", "StepModeDiscarded"}   # a discarded step leaves the FMU in Step Mode
ALL3 = set(S3)
GET3 = {"Instantiated", "InitializationMode", "Terminated", "error"} | STEP3
SET3 = {"Instantiated", "InitializationMode", "Terminated"} | STEP3
TYPES3 = ("Float32", "Float64", "Int8", "UInt8", "Int16", "UInt16", "Int32", "UInt32", "Int64", "UInt64", "Boolean",
          "String", "Binary")
NOT_PROVIDED3 = {"fmi3EnterEventMode", "fmi3EnterStepMode", "fmi3GetNumberOfVariableDependencies",
                 "fmi3GetVariableDependencies", "fmi3GetDirectionalDerivative", "fmi3GetAdjointDerivative",
                 "fmi3EnterConfigurationMode", "fmi3ExitConfigurationMode", "fmi3GetIntervalDecimal",
                 "fmi3GetIntervalFraction", "fmi3GetShiftDecimal", "fmi3GetShiftFraction", "fmi3SetIntervalDecimal",
                 "fmi3SetIntervalFraction", "fmi3SetShiftDecimal", "fmi3SetShiftFraction",
                 "fmi3EvaluateDiscreteStates", "fmi3UpdateDiscreteStates", "fmi3EnterContinuousTimeMode",
                 "fmi3CompletedIntegratorStep", "fmi3SetTime", "fmi3SetContinuousStates",
                 "fmi3GetContinuousStateDerivatives", "fmi3GetEventIndicators", "fmi3GetContinuousStates",
                 "fmi3GetNominalsOfContinuousStates", "fmi3GetOutputDerivatives", "fmi3ActivateModelPartition"}
ME_EVAL3 = {"InitializationMode", "Terminated"}   # and Event / Continuous-Time Mode, never entered here
ALLOWED3 = {
    "fmi3SetDebugLogging": ALL3, "fmi3FreeInstance": ALL3, "fmi3Reset": ALL3,
    "fmi3EnterInitializationMode": {"Instantiated"}, "fmi3ExitInitializationMode": {"InitializationMode"},
    "fmi3EnterEventMode": STEP3, "fmi3Terminate": STEP3,
    **{f"fmi3Get{t}": GET3 for t in TYPES3}, **{f"fmi3Set{t}": SET3 for t in TYPES3},
    "fmi3GetClock": ALL3, "fmi3SetClock": ALL3,
    "fmi3GetNumberOfVariableDependencies": ALL3, "fmi3GetVariableDependencies": ALL3,
    **{f: ALL3 for f in ("fmi3GetFMUState", "fmi3SetFMUState", "fmi3FreeFMUState", "fmi3SerializedFMUStateSize",
                         "fmi3SerializeFMUState", "fmi3DeserializeFMUState")},
    "fmi3GetDirectionalDerivative": {"InitializationMode", "Terminated"} | STEP3,
    "fmi3GetAdjointDerivative": {"InitializationMode", "Terminated"} | STEP3,
    "fmi3EnterConfigurationMode": {"Instantiated"} | STEP3, "fmi3ExitConfigurationMode": set(),
    **{f"fmi3{g}{k}{t}": ALL3 for g in ("Get", "Set") for k in ("Interval", "Shift") for t in ("Decimal", "Fraction")},
    **{f: set() for f in ("fmi3EvaluateDiscreteStates", "fmi3UpdateDiscreteStates", "fmi3EnterContinuousTimeMode",
                          "fmi3CompletedIntegratorStep", "fmi3SetTime", "fmi3SetContinuousStates",
                          "fmi3ActivateModelPartition")},
    **{f: ME_EVAL3 for f in ("fmi3GetContinuousStateDerivatives", "fmi3GetEventIndicators",
                             "fmi3GetContinuousStates", "fmi3GetNominalsOfContinuousStates")},
    "fmi3GetNumberOfEventIndicators": ALL3, "fmi3GetNumberOfContinuousStates": ALL3,
    "fmi3EnterStepMode": {"InitializationMode"}, "fmi3GetOutputDerivatives": {"Terminated"} | STEP3,
    "fmi3DoStep": STEP3,
}
VALID3 = {(f, s): 3 for f in NOT_PROVIDED3 for s in ALL3} | {("fmi3DoStep", "StepModeDiscarded"): 2}
VALID3 |= {(f, s): 3 for f in ("fmi3GetFMUState", "fmi3SetFMUState", "fmi3DeserializeFMUState")
           for s in ("Instantiated", "InitializationMode", "error")}


def _include():
    import fmpy
    return str(Path(fmpy.__file__).parent / "c-code")


@pytest.fixture(scope="module")
def hosts(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("fmi_calls")
    out = {}
    for v in ("fmi2", "fmi3"):
        exe = tmp / f"{v}_calls"
        subprocess.run(["gcc", "-O1", "-g", "-Wall", "-Wextra", "-Werror", "-o", str(exe), str(HERE / f"{v}_calls.c"),
                        f"-I{_include()}", "-ldl"], check=True, capture_output=True, text=True)
        out[v] = exe
    return out


def _case(kind, fmus):
    """(binary, token, host arguments) of one FMU: a parameter and a value its set-up refuses,
    and one variable of each type to read (-1: none)."""
    fmu = fmus["bogie" if kind == "bogie" else kind]
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    d = unpack(fmu)
    ident = md.coSimulation.modelIdentifier
    binary = d / "binaries" / ("x86_64-linux" if kind == "fmi3" else "linux64") / f"{ident}.so"
    if kind == "bogie":
        args = [vr["speed"], -1.0, vr["angle_of_attack"], -1, -1]
    else:
        args = [vr["mu0"], -1.0, vr["contact_velocity"], vr["squeal_active"], vr["initial_condition"]]
    return binary, md.guid, [str(a) for a in args]


def _lines(stdout):
    rows = [line.split("\t", 4) for line in stdout.splitlines()]
    return [(f, s, v, int(st), msg) for f, s, v, st, msg in rows]


def _check(rows, allowed, valid, states, not_provided):
    seen = set()
    for fn, state, variant, status, msg in rows:
        assert status != -2, f"{fn}: the host has no call for it"
        seen.add((fn, state, variant))
        where = f"{fn} in {state} ({variant}): status {status}, message {msg!r}"
        if variant == "foreign":   # a state object of someone else: refused, not misread or freed
            assert status == 3 and "is not one this FMU made" in msg, where
            continue
        if state == "-":
            if variant == "null-instance" and "FreeInstance" not in fn:   # void: only "no crash"
                assert status == 3 and msg == "-", where   # nobody to log to
            continue
        if state not in allowed[fn]:
            named = "StepMode" if state == "StepModeDiscarded" else state   # the FMU's name of its state
            assert status == 3 and msg.startswith(f"{fn} is not allowed in state {named} "), where
            continue
        assert "is not allowed in state" not in msg, where
        if variant == "null":
            assert status == 3 and fn in msg, where
            assert "null pointer" in msg or fn in not_provided, where
        else:
            assert status == valid.get((fn, state), 0), where
            if status == 3:
                assert msg != "-", where   # an error always says why
    for fn in allowed:   # every function was called in every state
        for state in states:
            assert (fn, state, "valid") in seen, (fn, state)


def _exported(binary, prefix):
    out = subprocess.run(["nm", "-D", "--defined-only", str(binary)], capture_output=True, text=True, check=True).stdout
    return {line.split()[-1] for line in out.splitlines() if line.split()[-1].startswith(prefix)}


@pytest.mark.parametrize("kind", ["fmi2", "bogie", "fmi3"])
def test_every_function_in_every_state_gives_the_status_of_the_standard(hosts, fmus, kind):
    version = "fmi3" if kind == "fmi3" else "fmi2"
    binary, token, args = _case(kind, fmus)
    listed = set(subprocess.run([str(hosts[version]), "--list"], capture_output=True, text=True).stdout.split())
    assert listed == _exported(binary, version), "the host calls exactly the functions the binary exports"
    proc = subprocess.run([str(hosts[version]), str(binary), token, *args], capture_output=True, text=True, timeout=120)
    rows = _lines(proc.stdout)
    assert proc.returncode == 0, f"host exit {proc.returncode} after {rows[-1] if rows else 'no call'}: {proc.stderr}"
    if version == "fmi2":
        _check(rows, ALLOWED2, VALID2, S2, NOT_PROVIDED2)
        assert {r[0] for r in rows} == listed
    else:
        _check(rows, ALLOWED3, VALID3, S3, NOT_PROVIDED3)
        assert {r[0] for r in rows} == listed
    by = {(f, s, v): (st, m) for f, s, v, st, m in rows}
    assert sum(v == "foreign" for _, _, v, _, _ in rows) == 2
    # the instantiation calls that must fail do, with a reason
    if version == "fmi2":
        assert by["fmi2Instantiate", "-", "null-guid"][0] == 3 and "GUID" in by["fmi2Instantiate", "-", "null-guid"][1]
        assert by["fmi2Instantiate", "-", "model-exchange"][0] == 3
        assert by["fmi2Instantiate", "-", "null-name-and-callbacks"][0] == 0
    else:
        for variant in ("null-token", "event-mode-used"):
            assert by["fmi3InstantiateCoSimulation", "-", variant][0] == 3
        for fn in ("fmi3InstantiateModelExchange", "fmi3InstantiateScheduledExecution"):
            assert by[fn, "-", "valid"] == (3, f"{fn}: this FMU supports co-simulation only")


@pytest.mark.parametrize("kind, states", [("bogie", "012345"), ("fmi3", "25")])
def test_the_call_sequence_under_valgrind(hosts, fmus, kind, states):
    """Memcheck over the wrappers' every path: FMI 2.0 (fmi2.c, the same wrapper for both
    models) through the bogie, whose set-up is cheap, in every state; FMI 3.0 through the
    wheel in step mode and the error state, where most calls are allowed (every state would
    take a minute under valgrind)."""
    valgrind = require("valgrind")
    version = "fmi3" if kind == "fmi3" else "fmi2"
    binary, token, args = _case(kind, fmus)
    proc = subprocess.run([valgrind, "--error-exitcode=99", "--leak-check=full", "--errors-for-leak-kinds=definite",
                           "--quiet", str(hosts[version]), str(binary), token, *args, states],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert len(proc.stdout.splitlines()) > 50   # it did call


@pytest.mark.parametrize("kind", ["fmi2", "fmi3"])
def test_the_call_sequence_in_every_state_under_address_and_ub_sanitizers(hosts, tmp_path, kind):
    """What valgrind covers only in part for the wheel (its set-up is slow under memcheck): the
    wheel's FMI 2.0 and 3.0 wrappers built with AddressSanitizer and UndefinedBehaviorSanitizer,
    every function in every state with valid and null arguments, and the statuses of the table."""
    import os
    from squeal_model.fmu.build import build_all
    flags = ["-fsanitize=address,undefined", "-fno-omit-frame-pointer", "-fno-sanitize-recover=all", "-O1", "-g"]
    san = build_all(tmp_path / "san", quiet=True, kinds=(kind,), platforms=["linux64"], cflags=flags)
    binary, token, args = _case(kind, san)
    env = dict(os.environ, ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:exitcode=98",
               UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:exitcode=97")
    lib = subprocess.run(["gcc", "-print-file-name=libasan.so"], capture_output=True, text=True).stdout.strip()
    env["LD_PRELOAD"] = lib   # the host is not instrumented; the FMU's runtime must come first
    proc = subprocess.run([str(hosts[kind]), str(binary), token, *args], capture_output=True, text=True, env=env,
                          timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "AddressSanitizer" not in proc.stderr and "runtime error" not in proc.stderr
    rows = _lines(proc.stdout)
    if kind == "fmi2":
        _check(rows, ALLOWED2, VALID2, S2, NOT_PROVIDED2)
    else:
        _check(rows, ALLOWED3, VALID3, S3, NOT_PROVIDED3)


# -- what the wrappers do beyond the table ---------------------------------------------------

def _fmi2(fmus, kind="fmi2"):
    from fmpy.fmi2 import FMU2Slave
    md = read_model_description(str(fmus[kind]))
    s = FMU2Slave(guid=md.guid, unzipDirectory=str(unpack(fmus[kind])),
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName="s")
    s.instantiate(loggingOn=True)
    return s, {v.name: v.valueReference for v in md.modelVariables}


def _errors(capsys):
    from fmu_helpers import fmpy_messages
    return [m for st, m in fmpy_messages(capsys.readouterr().out) if st == 3]


def test_a_step_past_the_stop_time_is_refused_and_the_instance_goes_on(fmus, capsys):
    from fmpy.fmi1 import FMICallException
    s, vr = _fmi2(fmus)
    s.setupExperiment(startTime=0.0, stopTime=1e-3)
    s.enterInitializationMode()
    s.exitInitializationMode()
    t = 0.0
    for _ in range(10):   # ten steps of 1e-4 s end at 0.0010000000000000002 s: rounding, allowed
        s.doStep(currentCommunicationPoint=t, communicationStepSize=1e-4)
        t += 1e-4
    assert t > 1e-3
    capsys.readouterr()
    with pytest.raises(FMICallException) as exc:
        s.doStep(currentCommunicationPoint=t, communicationStepSize=1e-4)
    assert exc.value.status == 3
    assert any("fmi2DoStep: the step from t = 0.0010000000000000002 s by 0.0001 s ends at" in m
               and "after the stop time 0.001 s set in fmi2SetupExperiment" in m for m in _errors(capsys))
    assert s.getRealStatus(2) == pytest.approx(1e-3)   # fmi2LastSuccessfulTime: the refused step did nothing
    s.getReal([vr["contact_velocity"]])
    s.terminate()
    s.freeInstance()


def test_fmi3_a_step_past_the_stop_time_is_refused(fmus):
    from fmpy.fmi1 import FMICallException
    from fmpy.fmi3 import FMU3Slave
    md = read_model_description(str(fmus["fmi3"]))
    s = FMU3Slave(guid=md.guid, unzipDirectory=str(unpack(fmus["fmi3"])),
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName="s3")
    s.instantiate()
    s.enterInitializationMode(startTime=0.0, stopTime=1e-3)
    s.exitInitializationMode()
    s.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
    with pytest.raises(FMICallException) as exc:
        s.doStep(currentCommunicationPoint=1e-3, communicationStepSize=1e-4)
    assert exc.value.status == 3
    s.terminate()
    s.freeInstance()


@pytest.mark.parametrize("h", [2000.0, 1e9])
def test_a_step_of_more_than_1e9_internal_steps_is_refused_instead_of_running_for_ever(fmus, capsys, h):
    from fmpy.fmi1 import FMICallException
    s, vr = _fmi2(fmus)
    s.setReal([vr["time_step"]], [1e-6])   # set, not the default (another branch may change it)
    s.setupExperiment(startTime=0.0)   # no stop time: only the internal-step limit stands in the way
    s.enterInitializationMode()
    s.exitInitializationMode()
    capsys.readouterr()
    with pytest.raises(FMICallException) as exc:   # 2e9 (1e15) steps of 1e-6 s would run for an hour (years)
        s.doStep(currentCommunicationPoint=0.0, communicationStepSize=h)
    assert exc.value.status == 2   # fmi2Discard: the step is not done; the master may terminate
    assert any("at most 1000000000 are allowed in one step" in m and "time_step = 1e-06 s" in m
               for m in _errors(capsys))
    assert s.getBooleanStatus(3)   # fmi2Terminated: the slave asks to stop
    s.terminate()
    s.freeInstance()


def test_set_debug_logging_switches_the_named_categories(fmus, capsys):
    from fmpy.fmi1 import FMICallException
    s, vr = _fmi2(fmus)
    capsys.readouterr()
    with pytest.raises(FMICallException):
        s.setDebugLogging(True, ["logStatusError", "logNothing"])
    assert _errors(capsys) == ["fmi2SetDebugLogging: category 'logNothing' is not a log category of this FMU "
                               "(logStatusError, logStatusWarning, logEvents)"]
    s.setDebugLogging(False, ["logStatusError"])   # errors silenced: the status still says it
    with pytest.raises(FMICallException):
        s.getReal([vr["contact_velocity"]])   # not allowed before initialization mode
    assert _errors(capsys) == []
    s.setDebugLogging(True, [])   # no category named: all
    with pytest.raises(FMICallException):
        s.getReal([vr["contact_velocity"]])
    assert _errors(capsys) == ["fmi2GetReal is not allowed in state instantiated (allowed in: initializationMode, "
                               "stepComplete, stepFailed, terminated, error, stepCanceled)"]
    s.setDebugLogging(False, ["logEvents"])
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    assert "instantiated -> initializationMode" not in capsys.readouterr().out
    s.setDebugLogging(True, ["logEvents"])
    s.exitInitializationMode()
    assert "fmi2ExitInitializationMode: initializationMode -> stepComplete" in capsys.readouterr().out
    s.terminate()
    s.freeInstance()


def test_the_slave_c_api_uses_the_checked_variable_access(fmus):
    """sq_capi.c (the pythonfmu slave's core library) refuses what the FMI wrappers refuse, with
    the same messages: an unknown value reference, a wrong type, an output, a fixed parameter
    after set-up, an over-long string."""
    import ctypes
    res = unpack(fmus["python"]) / "resources"
    lib = ctypes.CDLL(str(res / "sqcore_linux64.so"))
    log_fn = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_int, ctypes.c_char_p)
    got = []
    cb = log_fn(lambda env, level, msg: got.append((level, msg.decode())))
    vp, i, d = ctypes.c_void_p, ctypes.c_int, ctypes.c_double
    lib.sq_capi_new.restype, lib.sq_capi_new.argtypes = vp, [log_fn, vp]
    lib.sq_capi_set_real.restype, lib.sq_capi_set_real.argtypes = i, [vp, i, d]
    lib.sq_capi_get_real.restype, lib.sq_capi_get_real.argtypes = d, [vp, i]
    lib.sq_capi_set_string.restype, lib.sq_capi_set_string.argtypes = i, [vp, i, ctypes.c_char_p]
    lib.sq_capi_init.restype, lib.sq_capi_init.argtypes = i, [vp, d]
    lib.sq_capi_free.argtypes = [vp]
    m = lib.sq_capi_new(cb, None)
    vr = {v.name: k for k, v in enumerate(WHEEL.variables)}
    assert lib.sq_capi_set_real(m, 999, 1.0) == -1
    assert lib.sq_capi_get_real(m, -3) == 0.0
    assert lib.sq_capi_set_real(m, vr["scheme"], 1.0) == -1
    assert lib.sq_capi_set_real(m, vr["contact_velocity"], 1.0) == -1
    assert lib.sq_capi_set_string(m, vr["initial_condition"], b"x" * 5000) == -2
    assert lib.sq_capi_set_real(m, vr["mu0"], 0.35) == 0
    assert lib.sq_capi_init(m, 0.0) == 0
    assert lib.sq_capi_set_real(m, vr["mu0"], 0.4) == -1 and lib.sq_capi_get_real(m, vr["mu0"]) == 0.35
    assert lib.sq_capi_set_real(m, vr["angle_of_attack"], 0.009) == 0   # inputs stay settable
    lib.sq_capi_free(m)
    n = len(WHEEL.variables)
    assert [msg for _, msg in got] == [
        f"sq_capi_set_real: value reference 999 is not a variable of this FMU (0..{n - 1})",
        f"sq_capi_get_real: value reference {n} is not a variable of this FMU (0..{n - 1})",
        f"sq_capi_set_real: variable scheme (value reference {vr['scheme']}) is a String, not a Real/Float64",
        "sq_capi_set_real: contact_velocity is an output; it cannot be set",
        "sq_capi_set_string: initial_condition is 5000 bytes long; at most 4095 are allowed",
        "sq_capi_set_real: mu0 is a fixed parameter; set it before leaving initialization mode"]
    assert {level for level, _ in got} == {2}
