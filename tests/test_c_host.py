"""The pythonfmu FMU in a plain C host (tests/c_host/python_host.c): same trajectory as fmpy,
clean exit. (The native FMU's C hosts, with no Python at all: test_native_host.py.)

The host dlopens libpython (RTLD_GLOBAL) and the FMU binary, runs case 0L2 for 0.5 s with a
communication step of 1e-4 s, writes "t u_dot" lines (%.17g) to a file and calls
pythonfmu's finalizePythonInterpreter() before returning (see docs/c_hosts.md).
"""
import os
import subprocess
import sysconfig
import zipfile
from pathlib import Path

import numpy as np
import pytest
from tools import skip_or_fail

HOST_C = Path(__file__).parent / "c_host" / "python_host.c"
MODEL = "CurveSquealWheel"
CASE, STEP, STOP = "0L2", 1e-4, 0.5



def libpython() -> str:
    path = Path(sysconfig.get_config_var("LIBDIR") or "") / (sysconfig.get_config_var("LDLIBRARY") or "")
    if not path.is_file() or path.suffix == ".a":
        skip_or_fail(f"no shared libpython ({path}); a C host needs Python built with --enable-shared "
                     "(Debian's python3: package libpython3-dev)")
    return str(path)


@pytest.fixture(scope="module")
def c_host(tmp_path_factory, fmus):
    """(host command prefix, fmu path): the pythonfmu FMU unpacked, python_host.c compiled."""
    import fmpy

    tmp = tmp_path_factory.mktemp("c_host")
    fmu = fmus["python"]
    unpacked = tmp / "unpacked"
    with zipfile.ZipFile(fmu) as z:
        z.extractall(unpacked)
    exe = tmp / "host"
    include = Path(fmpy.__file__).parent / "c-code"
    subprocess.run(["gcc", "-O2", "-Wall", "-Werror", "-o", str(exe), str(HOST_C), f"-I{include}", "-ldl", "-lm"],
                   check=True, capture_output=True, text=True)
    md = fmpy.read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    cmd = [str(exe), libpython(), str(unpacked), MODEL, str(vr["initial_condition"]), str(vr["contact_velocity"]),
           CASE, repr(STEP), repr(STOP)]
    return cmd, fmu


@pytest.fixture(scope="module")
def reference(c_host):
    from fmpy import simulate_fmu

    res = simulate_fmu(str(c_host[1]), start_values={"initial_condition": CASE}, output_interval=STEP,
                       stop_time=STOP, output=["contact_velocity"])
    return res["time"], res["contact_velocity"]


def run_host(cmd, out_file, stdout, finalize="1"):
    env = dict(os.environ, PYTHONNOUSERSITE="1")
    proc = subprocess.run(cmd + [str(out_file), finalize], stdout=stdout, stderr=subprocess.PIPE, env=env,
                          timeout=120)
    return proc


def test_usage_error(c_host):
    proc = subprocess.run(c_host[0][:3], capture_output=True, text=True)
    assert proc.returncode == 1 and "usage" in proc.stderr


@pytest.mark.parametrize("redirect", ["pipe", "devnull"])
def test_c_host_matches_fmpy_and_exits_cleanly(c_host, reference, tmp_path, redirect):
    cmd, _ = c_host
    t_ref, u_ref = reference
    for i in range(3):
        out = tmp_path / f"u_dot_{i}.txt"
        stdout = subprocess.PIPE if redirect == "pipe" else subprocess.DEVNULL
        proc = run_host(cmd, out, stdout)
        err = proc.stderr.decode(errors="replace")
        assert proc.returncode == 0, f"run {i}: host exited with {proc.returncode}\n{err[-2000:]}"
        if redirect == "pipe":
            assert b"finalizePythonInterpreter() called" in proc.stdout
        data = np.loadtxt(out, ndmin=2)
        assert data.shape == (len(t_ref), 2)
        np.testing.assert_allclose(data[:, 0], t_ref, rtol=1e-12, atol=0)
        np.testing.assert_allclose(data[:, 1], u_ref, rtol=1e-12, atol=0)
        assert np.array_equal(data[:, 1], u_ref), "expected a bit-identical trajectory"
