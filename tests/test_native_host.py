"""The native FMU in C hosts with no Python at all (tests/c_host/native_host.c): 100 runs with
clean exits, the numbers of fmpy; the same under valgrind and with AddressSanitizer and
UndefinedBehaviorSanitizer; and the win64 binary in a mingw-built host under wine."""
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

from fmu_helpers import unpack
from tools import require

HOST_C = Path(__file__).parent / "c_host" / "native_host.c"
STEP, STOP = 1e-4, 0.1



def _include():
    import fmpy
    return str(Path(fmpy.__file__).parent / "c-code")


def _win_host(tmp_path):
    """(native_host.exe built by mingw-w64, the wine command); skips (fails under CI=true) without them."""
    mingw = require("x86_64-w64-mingw32-gcc")
    wine = require("wine", "wine64")
    exe = tmp_path / "native_host.exe"
    subprocess.run([mingw, "-O2", "-Wall", "-o", str(exe), str(HOST_C), f"-I{_include()}"], check=True,
                   capture_output=True, text=True)
    return exe, wine


@pytest.fixture(scope="module")
def native(fmus, tmp_path_factory):
    """(host exe, unpacked FMU, guid, value references)."""
    tmp = tmp_path_factory.mktemp("native_host")
    exe = tmp / "native_host"
    subprocess.run(["gcc", "-O2", "-Wall", "-Wextra", "-Werror", "-o", str(exe), str(HOST_C), f"-I{_include()}",
                    "-ldl", "-lm"], check=True, capture_output=True, text=True)
    md = read_model_description(str(fmus["fmi2"]))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    return exe, unpack(fmus["fmi2"], tmp / "fmu"), md.guid, vr


def _args(native, out, repeat, case="0L2", extra=()):
    exe, d, guid, vr = native
    outs = ",".join(str(vr[n]) for n in ("contact_velocity", "contact_force", "squeal_frequency"))
    return [str(d / "binaries/linux64/CurveSquealWheel.so"), guid, repr(STEP), repr(STOP), str(out), str(repeat),
            outs, f"s{vr['initial_condition']}={case}", *extra]


@pytest.fixture(scope="module")
def reference(fmus):
    r = simulate_fmu(str(fmus["fmi2"]), start_values={"initial_condition": "0L2"}, stop_time=STOP,
                     output_interval=STEP, output=["contact_velocity", "contact_force", "squeal_frequency"])
    return np.column_stack([r["time"], r["contact_velocity"], r["contact_force"], r["squeal_frequency"]])


def test_the_native_fmu_runs_100_times_in_a_c_host_with_clean_exits(native, reference, tmp_path):
    out = tmp_path / "out.txt"
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTHON")}
    proc = subprocess.run([str(native[0]), *_args(native, out, 100)], capture_output=True, text=True, env=env,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "100 run(s)" in proc.stdout  # every repetition gave the first one's numbers (else rc 5)
    assert np.array_equal(np.loadtxt(out), reference)  # and fmpy's, bit for bit
    libs = subprocess.run(["ldd", str(native[0])], capture_output=True, text=True).stdout
    assert "python" not in libs.lower()
    for _ in range(3):  # whole processes, too
        assert subprocess.run([str(native[0]), *_args(native, tmp_path / "o.txt", 1)], capture_output=True,
                              env=env, timeout=60).returncode == 0


def test_the_c_host_reports_set_up_errors_with_a_message(native, tmp_path):
    exe, _, _, vr = native
    bad = tmp_path / "bad.csv"
    bad.write_text("mode,name\n1,a\n")
    proc = subprocess.run([str(exe), *_args(native, tmp_path / "o.txt", 1, extra=(f"s{vr['modal_base_file']}={bad}",))],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 3 and "missing column(s)" in proc.stderr


def test_valgrind_finds_nothing_in_the_native_fmu(native, tmp_path):
    valgrind = require("valgrind")
    proc = subprocess.run([valgrind, "--error-exitcode=99", "--leak-check=full", "--errors-for-leak-kinds=definite",
                           "--quiet", str(native[0]), *_args(native, tmp_path / "o.txt", 2)],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "ERROR SUMMARY" not in proc.stderr or "ERROR SUMMARY: 0 errors" in proc.stderr


def test_sanitized_core_and_host_report_nothing(fmus, tmp_path):
    from squeal_model.fmu.build import build_all
    flags = ["-fsanitize=address,undefined", "-fno-omit-frame-pointer", "-fno-sanitize-recover=all", "-O1", "-g"]
    san = build_all(tmp_path / "san", quiet=True, kinds=("fmi2",), platforms=["linux64"], cflags=flags)["fmi2"]
    exe = tmp_path / "host_san"
    subprocess.run(["gcc", *flags, "-Wall", "-o", str(exe), str(HOST_C), f"-I{_include()}", "-ldl", "-lm"],
                   check=True, capture_output=True, text=True)
    md = read_model_description(str(san))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    d = unpack(san, tmp_path / "u")
    env = dict(os.environ, ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:exitcode=98",
               UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:exitcode=97")
    base = [str(exe), str(d / "binaries/linux64/CurveSquealWheel.so"), md.guid, "1e-4", "0.05",
            str(tmp_path / "o.txt"), "2", f"{vr['contact_velocity']},{vr['sound_power_level_a']}"]
    for extra in ([f"s{vr['initial_condition']}=V_1.0"],
                  [f"s{vr['initial_condition']}=custom", f"s{vr['initial_kind']}=modal", f"s{vr['initial_modes']}=0L2,9"],
                  [f"s{vr['scheme']}=exponential", f"r{vr['time_step']}=1e-5"],
                  [f"s{vr['initial_condition']}=0L8", *_coupled_rail((None, None, None, vr))],   # the coupled rail
                  [f"s{vr['initial_condition']}=0L8", *_coupled_rail((None, None, None, vr)),
                   f"s{vr['scheme']}=exponential", f"r{vr['time_step']}=1e-5"]):
        proc = subprocess.run(base + extra, capture_output=True, text=True, env=env, timeout=600)
        assert proc.returncode == 0, proc.stderr[-3000:]
        assert "runtime error" not in proc.stderr and "AddressSanitizer" not in proc.stderr
    off_grid = base[:3] + ["1.1e-5", "0.011"] + base[5:]   # steps off the time_step grid: the remainder step's loops
    proc = subprocess.run(off_grid + [f"s{vr['initial_condition']}=0L8", *_coupled_rail((None, None, None, vr))],
                          capture_output=True, text=True, env=env, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "runtime error" not in proc.stderr and "AddressSanitizer" not in proc.stderr
    bad = tmp_path / "bad.csv"
    bad.write_bytes(b"mode,name,frequency_hz,damping_ratio,modal_mass_kg,phi\n1,\"a,2,3\n" + b"9" * 5000 + b"\n")
    proc = subprocess.run(base + [f"s{vr['modal_base_file']}={bad}"], capture_output=True, text=True, env=env,
                          timeout=120)
    assert proc.returncode == 3 and "AddressSanitizer" not in proc.stderr and "runtime error" not in proc.stderr


def test_the_win64_binary_under_wine_gives_the_linux64_numbers(native, reference, tmp_path):
    exe, WINE = _win_host(tmp_path)
    _, d, guid, vr = native
    dll = d / "binaries/win64/CurveSquealWheel.dll"
    assert dll.exists()
    out = tmp_path / "win.txt"
    outs = ",".join(str(vr[n]) for n in ("contact_velocity", "contact_force", "squeal_frequency"))
    env = dict(os.environ, WINEDEBUG="-all", WINEPREFIX=str(Path.home() / ".wine"))
    proc = subprocess.run([WINE, str(exe), f"Z:{dll}", guid, repr(STEP), repr(STOP), f"Z:{out}", "2", outs,
                           f"s{vr['initial_condition']}=0L2"], capture_output=True, text=True, env=env, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    win = np.loadtxt(out)
    assert win.shape == reference.shape
    scale = np.max(np.abs(reference), axis=0)
    assert np.all(np.abs(win - reference) <= 1e-12 * scale)
    print(f"\nwin64 under wine vs linux64: bit-identical = {np.array_equal(win, reference)}")


@pytest.mark.parametrize("window", [0.0499, 0.0512])
def test_the_win64_monitor_equals_the_linux64_one_bit_for_bit_at_other_windows(native, tmp_path, window):
    """monitor_window 0.0499 s (998 block means: 2 x 499, the direct DFT of a large prime factor) and 0.0512 s
    (1024): the squeal frequency and the sound power levels of the win64 DLL under wine are those of linux64 bit for
    bit (the FFT's twiddles and the Hann window from the core's own cosine, sq_cos_sin_2pi, not the C runtime's)."""
    win_exe, WINE = _win_host(tmp_path)
    exe, d, guid, vr = native
    names = ("contact_velocity", "squeal_frequency", "sound_power_level", "sound_power_level_a")
    outs = ",".join(str(vr[n]) for n in names)
    start = [f"s{vr['initial_condition']}=0L2", f"r{vr['monitor_window']}={window!r}", f"r{vr['time_step']}=2.5e-5"]
    lin = tmp_path / "lin.txt"
    proc = subprocess.run([str(exe), str(d / "binaries/linux64/CurveSquealWheel.so"), guid, repr(STEP), "0.12",
                           str(lin), "1", outs, *start], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    win = tmp_path / "win.txt"
    env = dict(os.environ, WINEDEBUG="-all", WINEPREFIX=str(Path.home() / ".wine"))
    proc = subprocess.run([WINE, str(win_exe), f"Z:{d / 'binaries/win64/CurveSquealWheel.dll'}", guid, repr(STEP),
                           "0.12", f"Z:{win}", "1", outs, *start], capture_output=True, text=True, env=env, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    a, b = np.loadtxt(lin), np.loadtxt(win)
    assert a.shape == b.shape and np.all(a[-1, 3:] > 0.0)   # the window filled: sound power levels at the end
    assert np.array_equal(a, b)


@pytest.mark.parametrize("step, stop, outs, needle", [
    ("1e-4", "inf", None, "STOP = inf is not a finite number"),
    ("1e-4", "1e30", None, "recorded rows in all"),
    ("nan", "0.1", None, "STEP = nan is not a finite number"),
    ("0.3", "0.5", None, "STOP = 0.5 s is not a whole number of STEP = 0.3 s"),
    ("1e-4", "0.001", "abc", "VR_OUT = abc is not a comma-separated list"),
    ("1e-4", "0.001", "4,", "VR_OUT = 4, is not a comma-separated list"),
    ("1e-4", "0.001", ",".join(["4"] * 17), "at most 16 value references"),
])
def test_bad_host_arguments_are_exit_1_with_a_message(native, tmp_path, step, stop, outs, needle):
    """A review found an infinite STOP run as '-9223372036854775808 steps' with exit 0, VR_OUT 'abc'
    read as value reference 0, and a STOP off the STEP grid stepped past the stop time."""
    exe = native[0]
    args = _args(native, tmp_path / "o.txt", 1)
    args[2], args[3] = step, stop
    if outs is not None:
        args[6] = outs
    proc = subprocess.run([str(exe), *args], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 1 and needle in proc.stderr, (proc.returncode, proc.stderr)
    assert "fmi2Instantiate" not in proc.stderr   # refused before anything is loaded


def test_the_c_host_readme_example_runs_as_written(fmus, tmp_path):
    """tests/c_host/README.md's shell example, in a folder with dist/CurveSquealWheel.fmu (its value
    references had gone stale: 3 and 30 named other variables after the table grew)."""
    import re
    import shutil
    text = (HOST_C.parent / "README.md").read_text(encoding="utf-8")
    block = re.search(r"```sh\n(.*?)```", text, re.S).group(1)
    (tmp_path / "dist").mkdir()
    shutil.copy(fmus["fmi2"], tmp_path / "dist" / "CurveSquealWheel.fmu")
    (tmp_path / "tests").symlink_to(HOST_C.parent.parent)
    proc = subprocess.run(["bash", "-e", "-c", block.replace("/tmp/fmu", str(tmp_path / "fmu"))], cwd=tmp_path,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    rows = np.loadtxt(tmp_path / "u_dot.txt")
    assert rows.shape == (5001, 2) and np.all(np.isfinite(rows))


def _coupled_rail(native):
    import importlib.resources as r
    vr = native[3]
    path = str(r.files("squeal_model") / "data" / "fe_generic_base.csv")
    return [f"s{vr['modal_base_file']}={path}", f"b{vr['normal_contact']}=1", f"s{vr['track']}=uic60_soft_pad"]


def test_the_c_host_runs_the_coupled_contact_on_a_rail(native, fmus, tmp_path):
    """The coupled normal contact on a rail (the FE base, normal_contact, track) in the plain C host: three
    load/unload repetitions give the same numbers, and they are fmpy's bit for bit."""
    import importlib.resources as r
    out = tmp_path / "out.txt"
    proc = subprocess.run([str(native[0]), *_args(native, out, 3, case="0L8", extra=_coupled_rail(native))],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    path = str(r.files("squeal_model") / "data" / "fe_generic_base.csv")
    ref = simulate_fmu(str(fmus["fmi2"]), start_values={"initial_condition": "0L8", "modal_base_file": path,
                                                       "normal_contact": True, "track": "uic60_soft_pad"},
                       stop_time=STOP, output_interval=STEP, output=["contact_velocity", "contact_force",
                                                                     "squeal_frequency"])
    got = np.loadtxt(out)
    assert np.array_equal(got, np.column_stack([ref["time"], ref["contact_velocity"], ref["contact_force"],
                                                ref["squeal_frequency"]]))


def test_valgrind_finds_nothing_in_the_coupled_contact_on_a_rail(native, tmp_path):
    valgrind = require("valgrind")
    proc = subprocess.run([valgrind, "--error-exitcode=99", "--leak-check=full", "--errors-for-leak-kinds=definite",
                           "--quiet", str(native[0]), *_args(native, tmp_path / "o.txt", 2, case="0L8",
                                                             extra=_coupled_rail(native))],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "ERROR SUMMARY" not in proc.stderr or "ERROR SUMMARY: 0 errors" in proc.stderr
