"""Benchmarks of the library, the FMU and the reproduction; writes bench/results.md.

    python bench/bench_core.py [--quick]

Every figure is a ratio against a baseline measured in the same process (the library's
integration of case 0L2 over 2 s), plus the absolute times for the record:

1. library: integration time of one 2 s case (2,000,000 steps, 37 modes), steps per second;
2. scipy.integrate.solve_ivp (LSODA, rtol 1e-8, atol 1e-12) on the same equations over a
   window after saturation, scaled to 2 s, as a ratio to ours over the same window;
3. the native and the pythonfmu FMU through fmpy at communication steps 1e-3, 1e-4, 5e-5 s,
   as ratios to the library: a minimal master loop on fmpy's FMU2Slave, and fmpy.simulate_fmu
   (warm: the process has instantiated the FMU once before);
4. the native FMU in the Python-free C host (tests/c_host/native_host.c) at 1e-3 s: its best
   run against the library's integration (the host is its own process: runs interleaved);
5. the whole ``reproduce`` of the 22 cases through the native FMU on all cores (runs only,
   and with the report).
"""
from __future__ import annotations

import argparse
import os
import platform
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))


def machine() -> str:
    cpu = "unknown CPU"
    try:
        with open("/proc/cpuinfo") as fh:
            cpu = next(line.split(":", 1)[1].strip() for line in fh if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    return f"{cpu}, {os.cpu_count()} cores, {platform.system()} {platform.release()}, Python {platform.python_version()}"


def bench_library(repeats=5):
    from squeal_model import simulate
    times = [simulate("0L2").integration_seconds for _ in range(repeats)]
    return min(times)


def bench_solve_ivp(window=0.01):
    """LSODA over ``window`` seconds from the saturated 0L2 cycle, vs our kernel on the same window."""
    from scipy.integrate import solve_ivp

    from squeal_model import (IntegrationSettings, ModelParameters, Stepper, creep_stiffness, default_base,
                              friction_law, simulate)
    base, p = default_base(), ModelParameters()
    op = p.operating
    res = simulate("0L2", settings=IntegrationSettings(duration=1.5))
    n = base.n_modes
    Q0, V0 = res.final_state[:n].copy(), res.final_state[n:2 * n].copy()
    f22 = creep_stiffness(p.contact, op.normal_load)
    m, c, k, phi = base.modal_mass, base.damping, base.stiffness, base.phi

    def rhs(_t, y):
        Q, V = y[:n], y[n:]
        s = op.angle_of_attack + float(phi @ V) / op.speed
        F = -op.normal_load * friction_law(s, f22, op.normal_load, p.friction)[0]
        return np.concatenate([V, (phi * F - c * V - k * Q) / m])

    t0 = time.perf_counter()
    sol = solve_ivp(rhs, (0.0, window), np.concatenate([Q0, V0]), method="LSODA", rtol=1e-8, atol=1e-12)
    t_ivp = time.perf_counter() - t0
    st = Stepper(base, p, 1e-6)
    st.reset(Q0, V0, op.angle_of_attack, op.speed, op.normal_load)
    t0 = time.perf_counter()
    st.advance(int(round(window / 1e-6)), op.angle_of_attack, op.speed, op.normal_load)
    t_ours = time.perf_counter() - t0
    ud_ivp = float(phi @ sol.y[n:, -1])
    return t_ivp, t_ours, sol.nfev, abs(ud_ivp - st.contact_velocity) / 0.06


def _lean_run(fmu, unpacked, md, vr, h, stop=2.0):
    """fmpy's FMU2Slave driven by a minimal master loop: doStep and one getReal per step."""
    from fmpy.fmi2 import FMU2Slave
    s = FMU2Slave(guid=md.guid, unzipDirectory=unpacked, modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName="bench")
    t0 = time.perf_counter()
    s.instantiate()
    s.setString([vr["initial_condition"]], ["0L2"])
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    ref = [vr["contact_velocity"]]
    for k in range(int(round(stop / h))):
        s.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
        s.getReal(ref)
    s.terminate()
    s.freeInstance()
    return time.perf_counter() - t0


def bench_fmu(fmu, repeats=5):
    from fmpy import extract, read_model_description, simulate_fmu
    fmu = str(fmu)
    md = read_model_description(fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    simulate_fmu(fmu, start_values={"initial_condition": "0L2"}, stop_time=1e-3, output_interval=1e-3)
    rows = []
    with tempfile.TemporaryDirectory() as d:
        unpacked = extract(fmu, d)
        for h in (1e-3, 1e-4, 5e-5):
            lean = min(_lean_run(fmu, unpacked, md, vr, h) for _ in range(repeats))
            full = []
            for _ in range(repeats):
                t0 = time.perf_counter()
                simulate_fmu(fmu, start_values={"initial_condition": "0L2"}, stop_time=2.0, output_interval=h,
                             output=["contact_velocity", "contact_force", "contact_velocity_rms",
                                     "squeal_frequency"])
                full.append(time.perf_counter() - t0)
            rows.append((h, lean, min(full)))
    return rows


def bench_c_host(fmu, h=1e-3, repeats=5):
    """(best C-host run, best library integration) at communication step h, interleaved."""
    import subprocess
    import zipfile

    import fmpy
    from fmpy import read_model_description

    from squeal_model import simulate
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    with tempfile.TemporaryDirectory() as d:
        with zipfile.ZipFile(fmu) as z:
            z.extractall(d)
        exe = os.path.join(d, "native_host")
        subprocess.run(["gcc", "-O2", "-o", exe, os.path.join(HERE, "..", "tests", "c_host", "native_host.c"),
                        "-I" + os.path.join(os.path.dirname(fmpy.__file__), "c-code"), "-ldl", "-lm"], check=True)
        host, lib = [], []
        for _ in range(repeats):
            out = subprocess.run([exe, os.path.join(d, "binaries/linux64/CurveSquealWheel.so"), md.guid, repr(h), "2.0",
                                  os.devnull, "1", str(vr["contact_velocity"]), f"s{vr['initial_condition']}=0L2"],
                                 capture_output=True, text=True, check=True).stdout
            host.append(float(out.split("best run")[1].split()[0]))
            lib.append(simulate("0L2").integration_seconds)
    return min(host), min(lib)


def bench_reproduce(fmu):
    from squeal_model.report.reproduce import reproduce
    with tempfile.TemporaryDirectory() as d:
        s1 = reproduce(d, report=False, progress=False, fmu=fmu)
        s2 = reproduce(d, report=True, progress=False, fmu=fmu)
    return s1["total_wall_seconds"], s2["total_wall_seconds"], s1["jobs"]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="skip the reproduce benchmark")
    args = ap.parse_args(argv)
    lines = [f"# Benchmark results\n", f"Machine: {machine()}  ", f"Date: {time.strftime('%Y-%m-%d %H:%M')}\n"]
    lib = bench_library()
    lines += ["## Library (case 0L2, 2 s, 2,000,000 steps, 37 modes)\n",
              f"- integration time: **{lib:.3f} s** (target <= 0.25 s); {2e6 / lib / 1e6:.2f} M steps/s\n"]
    print(lines[-1], file=sys.stderr)
    t_ivp, t_ours, nfev, diff = bench_solve_ivp()
    lines += ["## solve_ivp (LSODA, rtol 1e-8) on the saturated 0L2 cycle, 10 ms window\n",
              f"- LSODA: {t_ivp:.3f} s ({nfev} RHS evaluations), scaled to 2 s: {t_ivp * 200:.1f} s",
              f"- ours on the same window: {t_ours * 1e3:.2f} ms; **ratio {t_ivp / t_ours:.0f}x** (target >= 50x)",
              f"- end-of-window contact velocity difference: {diff:.1e} of the amplitude\n"]
    print("\n".join(lines[-4:]), file=sys.stderr)
    from squeal_model.fmu.build import build_all
    fmu_dir = tempfile.mkdtemp(prefix="squeal_bench_fmus_")
    fmus = build_all(fmu_dir, quiet=True, kinds=("fmi2", "python"))
    lines += ["## FMUs through fmpy, case 0L2, 2 s (ratio to the library's integration in this process)\n",
              "Warm runs, best of 5. *Master loop*: fmpy's `FMU2Slave` with one `doStep` and one `getReal` per step "
              "(what a co-simulation master pays). *simulate_fmu*: fmpy's convenience driver, which also records "
              "four outputs per step in Python.\n",
              "| FMU | communication step [s] | master loop [s] | ratio | simulate_fmu [s] | ratio | target |",
              "|---|---|---|---|---|---|---|"]
    for kind, label in (("fmi2", "native"), ("python", "pythonfmu")):
        lib = bench_library()
        for h, lean, full in bench_fmu(fmus[kind]):
            target = {1e-3: "<= 1.05", 5e-5: "<= 1.3"}.get(h, "") if kind == "fmi2" else ""
            lines.append(f"| {label} | {h:g} | {lean:.3f} | **{lean / lib:.2f}** | {full:.3f} | {full / lib:.2f} | "
                         f"{target} |")
    lines.append("")
    print("\n".join(lines[-8:]), file=sys.stderr)
    lines += ["## The native FMU in the C host (tests/c_host/native_host.c), 0L2, 2 s\n",
              "The host's processor time for a whole run (load, set-up, steps, one getReal per step, free) "
              "against the library's integration, interleaved, best of 5: what the FMU itself costs, without "
              "a Python master.\n"]
    for h in (1e-3, 5e-5):
        host, lib = bench_c_host(fmus["fmi2"], h)
        target = " (target <= 1.02)" if h == 1e-3 else ""
        lines.append(f"- at {h:g} s: best host run {host:.3f} s, library integration {lib:.3f} s: "
                     f"**ratio {host / lib:.3f}**{target}")
    lines.append("")
    print("\n".join(lines[-3:]), file=sys.stderr)
    if not args.quick:
        runs, total, jobs = bench_reproduce(fmus["fmi2"])
        lines += ["## reproduce (22 cases through the native FMU, 2 s each, communication step 5e-5 s)\n",
                  f"- {jobs} processes: runs and summary **{runs:.1f} s** (target <= 8 s); with the full report "
                  f"(figures, extra library runs for the modal projections and spectra, the orbit study): "
                  f"{total:.1f} s\n"]
        print(lines[-1], file=sys.stderr)
    with open(os.path.join(HERE, "results.md"), "w") as fh:
        fh.write("\n".join(lines) + "\n")
    print(f"wrote {os.path.join(HERE, 'results.md')}", file=sys.stderr)


if __name__ == "__main__":
    main()
