"""The pythonfmu FMU under misuse (an integrator's review found each of these): nothing a master
does crashes its process, a refused value or state stops the instance (every later fmi2DoStep
is fmi2Discard naming the refusal) until a good fmi2SetFMUstate, a '%' in a message is printed as
such, a call out of the call sequence does nothing, and the stop time is kept. Each case runs in
its own Python process, so that a crash shows as its exit status instead of ending the session.
fmu_src/CurveSquealWheel.py says what pythonfmu 0.7 allows and why these answers."""
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from fmpy import read_model_description

HEADER = textwrap.dedent("""
    import sys
    sys.path.insert(0, {tests!r})
    import os
    import tempfile
    from fmpy import extract, read_model_description, simulate_fmu
    from fmpy.fmi2 import FMU2Slave
    from fmu_helpers import finalize_loaded_pythonfmu
    PY = {fmu!r}
    md = read_model_description(PY)
    vr = {{v.name: v.valueReference for v in md.modelVariables}}
    def slave(stop=None):
        f = FMU2Slave(guid=md.guid, unzipDirectory=extract(PY, tempfile.mkdtemp(dir=os.getcwd())), modelIdentifier=md.coSimulation.modelIdentifier,
                      instanceName="w")
        f.instantiate(loggingOn=True)
        f.setupExperiment(startTime=0.0, stopTime=stop)
        f.enterInitializationMode()
        f.exitInitializationMode()
        return f
    def call(fn, *a):
        try:
            r = fn(*a)
            print("STATUS 0", r if isinstance(r, list) else "")
            return r
        except Exception as e:
            print("STATUS", getattr(e, "status", "exception"), type(e).__name__)
""")


def _run(fmus, tmp_path, body):
    script = tmp_path / "case.py"
    script.write_text(HEADER.format(tests=str(Path(__file__).parent), fmu=str(fmus["python"]))
                      + textwrap.dedent(body) + "\nfinalize_loaded_pythonfmu()\nprint('END')\n")
    proc = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=300, cwd=tmp_path)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0 and "END" in proc.stdout, out[-3000:]   # no crash, no abort
    return out


def _statuses(out):
    return [s for s in re.findall(r"^STATUS (\S+)", out, re.M)]


@pytest.mark.parametrize("field, value", [("modal_base_file", "/tmp/no_such_wheel_%s.csv"),
                                          ("initial_condition", "%s%s%n%n%s"), ("scheme", "100%")])
def test_a_percent_sign_in_a_string_is_printed_not_interpreted(fmus, tmp_path, field, value):
    out = _run(fmus, tmp_path, f"""
        r = simulate_fmu(PY, stop_time=0.01, output_interval=1e-3, debug_logging=True, start_values={{{field!r}: {value!r}}})
        print("ROWS", len(r))
    """)
    assert f"{field} = '{value}'" in out   # the message names the value as given
    assert "ROWS 2" in out                 # the set-up failed: fmpy ends at the first fmi2DoStep (Discard)


def test_garbage_serialized_states_are_refused_and_a_good_one_restores(fmus, tmp_path):
    out = _run(fmus, tmp_path, """
        f = slave()
        call(f.doStep, 0.0, 1e-3)
        good = f.getFMUstate()
        for junk in (b"x" * 50, b"", b'{"core": "zz"}', b'[1, 2]'):
            s = call(f.deSerializeFMUstate, junk)
            call(f.setFMUstate, s)
        call(f.doStep, 1e-3, 1e-3)               # stopped: Discard
        call(f.setFMUstate, good)
        call(f.doStep, 1e-3, 1e-3)               # restored: continues
        a = f.getReal([vr["contact_velocity"]])[0]
        g = slave()
        g.doStep(0.0, 1e-3); g.doStep(1e-3, 1e-3)
        print("SAME", a == g.getReal([vr["contact_velocity"]])[0])
        f.terminate(); f.freeInstance(); g.terminate(); g.freeInstance()
    """)
    assert _statuses(out) == ["0"] + ["0"] * 8 + ["2", "0", "0"]
    assert out.count("fmi2SetFMUstate refused: ") >= 4 and "not a serialized state of this FMU" in out
    assert "fmi2DoStep refused: the instance stopped at an earlier refused call (fmi2SetFMUstate refused" in out
    assert "SAME True" in out


def test_a_corrupted_state_is_refused_and_the_instance_stops(fmus, tmp_path):
    out = _run(fmus, tmp_path, """
        f = slave()
        f.doStep(0.0, 1e-3)
        s = f.getFMUstate()
        b = bytearray(f.serializeFMUstate(s))
        i = len(b) // 2
        b[i] = ord("0") if b[i] != ord("0") else ord("1")   # a hex digit of the core's block: its checksum fails
        call(f.setFMUstate, f.deSerializeFMUstate(bytes(b)))
        call(f.doStep, 1e-3, 1e-3)
        f.terminate(); f.freeInstance()
    """)
    assert _statuses(out) == ["0", "2"]
    assert "checksum mismatch" in out


@pytest.mark.parametrize("body, needle", [
    ('call(f.setReal, [vr["mu0"]], [0.5])', "mu0 is a fixed parameter"),
    ('call(f.setString, [vr["scheme"]], ["newmark"])', "scheme is a fixed parameter"),
    ('call(f.setReal, [vr["contact_velocity"]], [1.0])', "contact_velocity is an output: it cannot be set"),
    ('call(f.setReal, [999], [1.0])', "value reference 999 is not a variable of this FMU"),
    ('print("GOT", f.getReal([999]))', "value reference 999 is not a variable of this FMU"),
])
def test_a_refused_value_stops_the_instance_with_a_message(fmus, tmp_path, body, needle):
    out = _run(fmus, tmp_path, f"""
        f = slave()
        call(f.doStep, 0.0, 1e-3)
        {body}
        call(f.doStep, 1e-3, 1e-3)
        f.terminate(); f.freeInstance()
    """)
    assert needle in out
    assert _statuses(out)[0] == "0" and _statuses(out)[-1] == "2"   # the step after it: Discard
    assert "fmi2DoStep refused: the instance stopped at an earlier refused call" in out
    if "GOT" in out:
        assert "GOT [0.0]" in out


def test_calls_out_of_sequence_do_nothing_and_the_stop_time_is_kept(fmus, tmp_path):
    out = _run(fmus, tmp_path, """
        f = FMU2Slave(guid=md.guid, unzipDirectory=extract(PY, tempfile.mkdtemp(dir=os.getcwd())), modelIdentifier=md.coSimulation.modelIdentifier,
                      instanceName="w")
        f.instantiate(loggingOn=True)
        call(f.doStep, 0.0, 1e-3)                 # before initialization: Discard, nothing done
        f.setupExperiment(startTime=0.0, stopTime=0.002)
        f.enterInitializationMode()
        call(f.exitInitializationMode)
        call(f.exitInitializationMode)            # twice: logged, nothing done
        call(f.doStep, 0.0, 1e-3)
        call(f.doStep, 1e-3, 5e-3)                # past the stop time: Discard
        call(f.doStep, 1e-3, 1e-3)                # nothing was done: the step to the stop time runs
        f.terminate()
        call(f.doStep, 2e-3, 1e-3)                # after terminate: Discard
        f.freeInstance()
    """)
    assert _statuses(out) == ["2", "0", "0", "0", "2", "0", "2"]
    assert "fmi2DoStep called in the instantiated phase" in out
    assert "fmi2ExitInitializationMode called in the stepping phase" in out
    assert "after the stop time 0.002" in out
    assert "fmi2DoStep called in the terminated phase" in out


def test_the_pythonfmu_fmu_has_a_guid_of_its_own(fmus):
    guids = {k: read_model_description(str(fmus[k])).guid for k in ("fmi2", "python")}
    assert guids["fmi2"] != guids["python"]
    assert all(re.fullmatch(r"\{[0-9a-f]{8}(-[0-9a-f]{4}){3}-[0-9a-f]{12}\}", g) for g in guids.values())
