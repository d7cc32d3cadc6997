"""A vehicle's wheels in one C host over several threads (tests/c_host/vehicle_host.c): the
instances share nothing mutable, so each wheel gives, on one thread or two, exactly the numbers
of the same wheel alone in native_host.c; ThreadSanitizer, with the FMU and the host built
for it, finds no data race; bad arguments are refused."""
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description

from fmu_helpers import unpack
from tools import skip_or_fail

HOSTS = Path(__file__).parent / "c_host"
STEP, STOP = 1e-3, 0.05
CASES = ("0L2", "0L3", "V_1.0", "0L5")   # one initial condition per wheel: different trajectories
OUTPUTS = ("contact_velocity", "contact_force", "contact_velocity_rms", "squeal_frequency")


def _include():
    import fmpy
    return str(Path(fmpy.__file__).parent / "c-code")


def _build(src, exe, *flags):
    subprocess.run(["gcc", "-O2", "-Wall", "-Wextra", "-Werror", *flags, "-o", str(exe), str(src), f"-I{_include()}",
                    "-ldl", "-lm"], check=True, capture_output=True, text=True)
    return exe


@pytest.fixture(scope="module")
def vehicle(fmus, tmp_path_factory):
    tmp = tmp_path_factory.mktemp("vehicle_host")
    exe = _build(HOSTS / "vehicle_host.c", tmp / "vehicle_host", "-pthread")
    md = read_model_description(str(fmus["fmi2"]))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    return exe, unpack(fmus["fmi2"], tmp / "fmu"), md.guid, vr, tmp


def _per_wheel(vr):
    return [f"{k}:s{vr['initial_condition']}={c}" for k, c in enumerate(CASES)]


def _run(exe, so, guid, vr, out, threads, wheels=len(CASES), extra=(), env=None):
    outs = ",".join(str(vr[n]) for n in OUTPUTS)
    return subprocess.run([str(exe), str(so), guid, repr(STEP), repr(STOP), str(wheels), str(threads), str(out), outs,
                           *extra], capture_output=True, text=True, timeout=600, env=env)


def test_each_wheel_gives_on_one_or_two_threads_the_numbers_of_the_wheel_alone(vehicle):
    exe, d, guid, vr, tmp = vehicle
    so = d / "binaries/linux64/CurveSquealWheel.so"
    runs = {}
    for threads in (1, 2):
        proc = _run(exe, so, guid, vr, tmp / f"v{threads}.txt", threads, extra=_per_wheel(vr))
        assert proc.returncode == 0, proc.stderr[-2000:]
        assert f"{len(CASES)} wheels on {threads} thread(s)" in proc.stdout
        runs[threads] = np.loadtxt(tmp / f"v{threads}.txt")
    assert np.array_equal(runs[1], runs[2])
    alone = _build(HOSTS / "native_host.c", tmp / "native_host")
    outs = ",".join(str(vr[n]) for n in OUTPUTS)
    for k, c in enumerate(CASES):
        p = subprocess.run([str(alone), str(so), guid, repr(STEP), repr(STOP), str(tmp / "a.txt"), "1", outs,
                            f"s{vr['initial_condition']}={c}"], capture_output=True, text=True, timeout=120)
        assert p.returncode == 0, p.stderr[-2000:]
        mine = runs[2][runs[2][:, 0] == k][:, 1:]
        assert np.array_equal(mine, np.loadtxt(tmp / "a.txt")), c
    # and the wheels differ from each other (the test above would not see a mix-up otherwise)
    v = [runs[2][runs[2][:, 0] == k][:, 2] for k in range(len(CASES))]
    assert all(not np.array_equal(v[0], v[k]) for k in range(1, len(CASES)))


def test_thread_sanitizer_finds_no_race_between_wheels(vehicle, tmp_path):
    from squeal_model.fmu.build import build_all
    exe0, _, _, _, _ = vehicle
    flags = ["-fsanitize=thread", "-fno-omit-frame-pointer", "-O1", "-g"]
    try:
        tsan = build_all(tmp_path / "tsan", quiet=True, kinds=("fmi2",), platforms=["linux64"], cflags=flags)["fmi2"]
        exe = tmp_path / "vehicle_tsan"
        subprocess.run(["gcc", *flags, "-pthread", "-o", str(exe), str(HOSTS / "vehicle_host.c"), f"-I{_include()}",
                        "-ldl", "-lm"], check=True, capture_output=True, text=True)
    except subprocess.CalledProcessError as exc:   # gcc without libtsan: a gap of the toolchain, not of the FMU
        skip_or_fail("gcc cannot build with -fsanitize=thread here (its runtime: Debian package libtsan2, "
                     f"with gcc): {exc.stderr[-300:]}")
    md = read_model_description(str(tsan))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    d = unpack(tsan, tmp_path / "u")
    so = d / "binaries/linux64/CurveSquealWheel.so"
    assert b"__tsan_" in so.read_bytes()   # the FMU's own code is instrumented, not only the host
    env = dict(os.environ, TSAN_OPTIONS="halt_on_error=1:exitcode=66")
    proc = _run(exe, so, md.guid, vr, "none", 2, extra=_per_wheel(vr),
                env=env)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "ThreadSanitizer" not in proc.stderr


@pytest.mark.parametrize("wheels,threads", [("0", "1"), ("65", "1"), ("2", "0"), ("x", "1")])
def test_the_vehicle_host_refuses_bad_arguments(vehicle, wheels, threads):
    exe, d, guid, vr, _ = vehicle
    proc = subprocess.run([str(exe), str(d / "binaries/linux64/CurveSquealWheel.so"), guid, "1e-3", "0.01", wheels,
                           threads, "none", str(vr["contact_velocity"])], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 1 and f"WHEELS = {wheels} and THREADS = {threads}: whole numbers in [1, 64]" in proc.stderr


@pytest.mark.parametrize("wheels, threads, extra, needle", [
    ("2x", "2", (), "WHEELS = 2x and THREADS = 2: whole numbers"),
    ("2", "2", ("x:s33=0L2",), "the prefix before ':' is not a wheel 0..1"),
    ("2", "2", ("5:s33=0L2",), "the prefix before ':' is not a wheel 0..1"),
])
def test_bad_vehicle_host_arguments_are_exit_1_with_a_message(vehicle, wheels, threads, extra, needle):
    exe, d, guid, vr, tmp = vehicle
    outs = ",".join(str(vr[n]) for n in OUTPUTS)
    proc = subprocess.run([str(exe), str(d / "binaries/linux64/CurveSquealWheel.so"), guid, repr(STEP), repr(STOP),
                           wheels, threads, "none", outs, *extra], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 1 and needle in proc.stderr, (proc.returncode, proc.stderr)
