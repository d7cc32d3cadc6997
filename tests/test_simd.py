"""The mode loop's two code paths (core/sq_step.c): the AVX2 clone, picked at set-up where the
CPU has AVX2, and the portable one (SQUEAL_SIMD=portable) give bit-identical runs, in the
library, in the co-simulation model, in the native FMU in a C host, and in the win64 binary
under wine; the core compiles for aarch64 (portable path only) and runs there under qemu."""
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

from squeal_model import IntegrationSettings, _kernel, simulate
from squeal_model.fmu.cosim import CoSimModel
from test_native_host import native  # noqa: F401 - the fixture (the C host and the built FMU)
from tools import require, skip_or_fail

CORE = Path(__file__).resolve().parent.parent / "squeal_model" / "core"


def _needs_avx2():
    if _kernel.simd_path() != "avx2":
        skip_or_fail("this CPU has no AVX2 (or the core was not built by GCC for x86-64): one code path only")


def test_portable_is_forced_by_the_environment_and_read_at_set_up(monkeypatch):
    from squeal_model.physics.integrate import Stepper
    from squeal_model import ModelParameters, default_base
    monkeypatch.setenv("SQUEAL_SIMD", "portable")
    st = Stepper(default_base(), ModelParameters(), 1e-5, scheme="exponential")
    assert _kernel.simd_path() == "portable" and st.simd == "portable"
    monkeypatch.delenv("SQUEAL_SIMD")
    assert st.simd == "portable"  # chosen at set-up: a later change of the environment does not move it
    assert Stepper(default_base(), ModelParameters(), 1e-5).simd == _kernel.simd_path()


@pytest.mark.parametrize("scheme, dt, case", [("exponential", 1e-5, "V_1.0"), ("newmark", 1e-6, "0L8")])
def test_library_runs_are_bit_identical_on_both_paths(monkeypatch, scheme, dt, case):
    _needs_avx2()
    s = IntegrationSettings(dt=dt, scheme=scheme, duration=0.2 if scheme == "exponential" else 0.03,
                            output_interval=dt, record_modes=True)
    fast = simulate(case, settings=s)
    monkeypatch.setenv("SQUEAL_SIMD", "portable")
    slow = simulate(case, settings=s)
    for name in ("u", "ud", "F", "modal_velocity", "final_state"):
        assert np.array_equal(getattr(fast, name), getattr(slow, name)), name
    assert fast.energy == slow.energy or all(
        a == b or (np.isnan(a) and np.isnan(b)) for a, b in zip(fast.energy.values(), slow.energy.values()))
    assert np.ptp(fast.ud[len(fast.ud) // 2:]) > 1e-3  # a run that moves (not a trivially equal pair)


def _cosim_run(n=300, h=1e-3):
    m = CoSimModel()
    m.initialize({"initial_condition": "0L8"}, (0.011, 30 / 3.6, 51e3))
    out = []
    for k in range(n):
        alpha = 0.011 if k < n // 2 else 0.009   # an input change half-way
        m.do_step(k * h, h, alpha, 30 / 3.6, 51e3)
        out.append([m.contact_velocity, m.contact_force, m.contact_velocity_rms, m.squeal_frequency,
                    m.sound_power_level_a, m.energy_balance_residual])
    return np.array(out)


def test_the_cosimulation_model_is_bit_identical_on_both_paths(monkeypatch):
    _needs_avx2()
    fast = _cosim_run()
    monkeypatch.setenv("SQUEAL_SIMD", "portable")
    slow = _cosim_run()
    assert np.array_equal(fast, slow)
    assert np.max(fast[:, 3]) > 4000  # squealing at the 0L8 line: the monitor ran too


def _host_run(native, tmp_path, env_extra, name):
    from test_native_host import _args
    out = tmp_path / f"{name}.txt"
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTHON") and k != "SQUEAL_SIMD"}
    env.update(env_extra)
    proc = subprocess.run([str(native[0]), *_args(native, out, 1, case="0L8")], capture_output=True, text=True,
                          env=env, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return np.loadtxt(out)


def test_the_native_fmu_in_a_c_host_is_bit_identical_on_both_paths(native, tmp_path):
    _needs_avx2()
    a = _host_run(native, tmp_path, {}, "auto")
    b = _host_run(native, tmp_path, {"SQUEAL_SIMD": "portable"}, "portable")
    assert np.array_equal(a, b) and np.ptp(a[:, 1]) > 1e-3


def test_the_win64_binary_under_wine_is_bit_identical_on_both_paths_and_to_linux64(native, tmp_path):
    from test_native_host import _include, STEP, STOP
    mingw = require("x86_64-w64-mingw32-gcc")
    wine = require("wine", "wine64")
    exe = tmp_path / "native_host.exe"
    subprocess.run([mingw, "-O2", "-Wall", "-o", str(exe), str(Path(__file__).parent / "c_host" / "native_host.c"),
                    f"-I{_include()}"], check=True, capture_output=True, text=True)
    _, d, guid, vr = native
    dll = d / "binaries/win64/CurveSquealWheel.dll"
    outs = ",".join(str(vr[n]) for n in ("contact_velocity", "contact_force", "squeal_frequency"))
    runs = {}
    for path in ("auto", "portable"):
        out = tmp_path / f"win_{path}.txt"
        env = dict(os.environ, WINEDEBUG="-all", WINEPREFIX=str(Path.home() / ".wine"))
        env.pop("SQUEAL_SIMD", None)
        if path == "portable":
            env["SQUEAL_SIMD"] = "portable"
        proc = subprocess.run([wine, str(exe), f"Z:{dll}", guid, repr(STEP), repr(STOP), f"Z:{out}", "1", outs,
                               f"s{vr['initial_condition']}=0L8"], capture_output=True, text=True, env=env,
                              timeout=600)
        assert proc.returncode == 0, proc.stderr[-2000:]
        runs[path] = np.loadtxt(out)
    linux = _host_run(native, tmp_path, {"SQUEAL_SIMD": "portable"}, "linux")
    assert np.array_equal(runs["auto"], runs["portable"])
    assert np.array_equal(runs["portable"], linux)


DRIVER = r"""
#include <stdio.h>
#include "sq_step.h"
/* 20 modes, 2000 exponential steps from a disturbed state; prints the path and the final w, F, Q[7]. */
int main(void) {
    enum { N = 21 };
    double m[N], c[N], k[N], phi[N], coef[SQ_COEF_ROWS * N], Q[N], V[N], sc[SC_LEN] = {0}, Ga, Gb;
    for (int i = 0; i < N; ++i) {
        double w = 6.283185307179586 * (300.0 + 270.0 * i);
        m[i] = 1.0; k[i] = w * w; c[i] = 2e-4 * w; phi[i] = 0.1 / (1.0 + 0.1 * i);
        Q[i] = -phi[i] * 15000.0 / k[i]; V[i] = (i % 3 == 0) ? 0.01 : 0.0;
    }
    if (sq_coefficients(SQ_SCHEME_EXPONENTIAL, N, m, c, k, phi, 1e-5, coef, &Ga, &Gb)) return 2;
    sq_loop L = {0};
    L.n = N; L.coef = coef; L.Ga = Ga; L.Gb = Gb; L.h = 1e-5; L.scheme = SQ_SCHEME_EXPONENTIAL;
    L.mu0 = 0.3; L.kappa = 0.05; L.lam = 0.2; L.Q = Q; L.V = V; L.sc = sc; L.simd = sq_simd_choice();
    double mu;
    sc[SC_W] = sq_dot(N, phi, V);
    sc[SC_F] = sq_force(sc[SC_W], 0.011, 0.12, 51e3, 7.98e6, 0.3, 0.05, 0.2, &mu);
    if (sq_advance(&L, 2000, 0.011, 0.12, 51e3, 7.98e6, -15000.0) != 2000) return 3;
    printf("%s %a %a %a\n", sq_simd_name(L.simd), sc[SC_W], sc[SC_F], Q[7]);
    return 0;
}
"""


def _driver(tmp_path, cc, name):
    src = tmp_path / "drv.c"
    src.write_text(DRIVER)
    exe = tmp_path / name
    srcs = [str(CORE / "common" / f) for f in ("sq_step.c", "sq_expm.c", "sq_hermite.c", "sq_normal.c",
                                                  "sq_normal_hermite.c", "sq_detmath.c")]
    subprocess.run([cc, "-std=gnu11", "-O3", "-fno-math-errno", "-ffp-contract=off", "-Wall", "-Wno-psabi",
                    f"-I{CORE / 'common'}", "-o", str(exe), str(src), *srcs, "-lm", *(["-static"] if "aarch64" in cc else [])],
                   check=True, capture_output=True, text=True)
    return exe


def test_the_core_builds_for_aarch64_with_the_portable_path_and_runs_under_qemu(tmp_path):
    gcc_a = require("aarch64-linux-gnu-gcc")
    qemu = require("qemu-aarch64")
    host = subprocess.run([str(_driver(tmp_path, "gcc", "drv_x86"))], capture_output=True, text=True,
                          env=dict(os.environ, SQUEAL_SIMD="portable"), check=True).stdout.split()
    arm = subprocess.run([qemu, str(_driver(tmp_path, gcc_a, "drv_arm"))], capture_output=True, text=True,
                         check=True, timeout=300).stdout.split()
    assert arm[0] == "portable" and host[0] == "portable"
    w, F, q = (float.fromhex(x) for x in arm[1:])
    assert np.isfinite([w, F, q]).all() and abs(F) > 1e3
    # the same arithmetic in the same lane order, and the law's exp the core's own (sq_detmath.h), not
    # the C library's (glibc's aarch64 exp takes FMA paths): the architectures agree bit for bit
    assert arm[1:] == host[1:], (arm, host)


def test_the_win64_avx2_clones_make_no_aligned_vector_move(native):
    """GCC cannot realign the stack for 32-byte spills on Win64 (GCC bug 54412): an aligned
    vmovapd/vmovaps/vmovdqa of a ymm register to a stack slot would fault on Windows whenever
    the stack is only 16-byte aligned. The AVX2 clones of the win64 DLL must make none (GCC
    aligns its vector area by hand there; wine may hide the fault, so the code is read)."""
    import re
    objdump = require("x86_64-w64-mingw32-objdump")
    _, d, _, _ = native
    asm = subprocess.run([objdump, "-d", "--no-show-raw-insn", str(d / "binaries/win64/CurveSquealWheel.dll")],
                         capture_output=True, text=True, check=True).stdout
    clones = re.findall(r"<(\w*avx2\w*)>:\n(.*?)(?:\n\n|\Z)", asm, flags=re.S)
    assert {"sq_advance_hermite_avx2"} <= {name for name, _ in clones}
    for name, body in clones:
        bad = [ln for ln in body.splitlines() if re.search(r"vmov(apd|aps|dqa)\s+%ymm\d+,\s*-?(0x)?\w*\(%r[sb]p\)", ln)
               or re.search(r"vmov(apd|aps|dqa)\s+-?(0x)?\w*\(%r[sb]p\),\s*%ymm", ln)]
        assert not bad, f"{name}: {bad[:3]}"


@pytest.mark.parametrize("scheme, dt", [("hermite", 2.5e-5), ("exponential", 2e-6)])
def test_the_coupled_contact_is_bit_identical_on_both_paths(monkeypatch, scheme, dt):
    """The coupled normal contact's lane loops (core/common/sq_normal.c) on both code paths."""
    _needs_avx2()
    from squeal_model.bases import load_base
    base = load_base("fe-generic")
    s = IntegrationSettings(dt=dt, scheme=scheme, duration=0.05, output_interval=dt)
    fast = simulate("0L8", base, settings=s, normal_contact=True, contact_angle=0.1)
    monkeypatch.setenv("SQUEAL_SIMD", "portable")
    slow = simulate("0L8", base, settings=s, normal_contact=True, contact_angle=0.1)
    for name in ("ud", "F", "normal_load", "final_state"):
        assert np.array_equal(getattr(fast, name), getattr(slow, name)), name
    assert np.ptp(fast.normal_load) > 1.0
