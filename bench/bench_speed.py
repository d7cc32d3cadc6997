"""Speed of the co-simulation defaults (issue 20); writes bench/results_speed.md.

    python bench/bench_speed.py [--quick] [--baseline REV] [--no-map]

Every figure is measured in one run of this script, as a ratio against a baseline measured
alongside it (interleaved repeats, best of the repeats):

1. the core: case 0L2 over 2 s with the wheel FMUs' default scheme and step, the step loop
   driven by bench/core_driver.c (recording every step, as simulate() does), compiled against
   this checkout's core (AVX2 and portable paths) and against the core of ``--baseline``
   (default: the revision the speed work started from, d372a06, read with ``git show``), its
   exponential scheme at 1e-5 s being "today's" time;
2. eight native wheel FMUs (FMI 2.0) with their defaults in a minimal fmpy master loop
   (FMU2Slave: per step and wheel one doStep and one getReal of four outputs) at 1 ms
   communication steps over 2 s, and the same with the old defaults (Newmark, 1e-6 s): the
   real-time factor (simulated time / wall time) of the vehicle;
3. the same eight wheels in a C host (tests/c_host/vehicle_host.c) at 1 ms: eight instances of
   one library stepped in lock step, on one thread and on two, real-time factor of the vehicle
   from the wall time of the stepping;
4. the monitor (RMS window, FFT, sound power) at 1 ms communication, in C: the C host's run with
   the monitor refreshed every 10 ms (default) against every 1 s, for a master that reads the
   monitor outputs after every step and for one that reads the contact outputs only (the
   spectrum is taken on demand), and the step loop of core_driver with the ring of block means
   against none;
5. the nonlinear squeal map, 50 x 50 operating points x 3 initial conditions, 1 s each, on all
   cores (``--no-map`` skips it; ``--quick``: 10 x 10).
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
from bench_core import machine  # noqa: E402

BASELINE = "d372a06"
SCHEME_ID = {"newmark": 0, "exponential": 1, "hermite": 2}


# -- 1. the core -------------------------------------------------------------------------
def _dump(path, scheme, dt, case="0L2"):
    from squeal_model import ModelParameters, default_base
    from squeal_model.physics.initial_conditions import case as get_case
    from squeal_model.physics.initial_conditions import initial_state
    from squeal_model.physics.integrate import Stepper
    base, p = default_base(), ModelParameters()
    op = p.operating
    st = Stepper(base, p, dt, scheme=scheme)
    q0, v0 = initial_state(get_case(case), base, p)
    st.reset(st.q_ref + q0, v0, op.angle_of_attack, op.speed, op.normal_load)
    s0, inv_v, n_eff, f22 = st.contact_inputs(op.angle_of_attack, op.speed, op.normal_load)
    fr = p.friction
    # the exponential and newmark schemes use the rows and scalars every version of the core has
    # (sq_step.h), so that one dump drives today's core and this one; hermite needs all of them
    rows, nsc = (st.coef.shape[0], len(st.sc)) if scheme == "hermite" else (12, 23)
    sc = st.sc[:nsc]
    hdr = [st.n, rows, len(sc), st.Ga, st.Gb, dt, fr.mu0, fr.kappa, fr.lam, s0, inv_v, n_eff, f22, st.f_ref]
    np.concatenate([hdr, st.coef[:rows].ravel(), st.Q, st.V, sc]).tofile(path)


def _build_driver(core_dir, exe, new):
    srcs = [os.path.join(core_dir, f) for f in ("sq_step.c", "sq_expm.c", "sq_hermite.c", "sq_normal.c",
                                                "sq_normal_hermite.c", "sq_detmath.c")
            if os.path.exists(os.path.join(core_dir, f))]
    cmd = ["gcc", "-std=gnu11", "-O3", "-fno-math-errno", "-ffp-contract=off", "-Wno-psabi", f"-I{core_dir}",
           *(["-DSQ_HAS_SIMD_CHOICE"] if new else []), "-o", exe, os.path.join(HERE, "core_driver.c"), *srcs, "-lm"]
    subprocess.run(cmd, check=True, capture_output=True, text=True)


def _baseline_core(rev, dest):
    os.makedirs(dest, exist_ok=True)
    for f in ("sq_step.c", "sq_step.h", "sq_expm.c", "sq_expm.h", "sq_law.h"):
        text = subprocess.run(["git", "-C", ROOT, "show", f"{rev}:squeal_model/core/{f}"], check=True,
                              capture_output=True, text=True).stdout
        with open(os.path.join(dest, f), "w") as fh:
            fh.write(text)
    return dest


def _without_contact_solve(core, dest):
    """A copy of the core whose Hermite loop holds the contact force instead of solving for it:
    the cost of the mode loop and the per-step scalars alone (a bench measurement, not a model)."""
    import shutil
    shutil.copytree(core, dest)
    path = os.path.join(dest, "sq_hermite.c")
    with open(path) as fh:
        text = fh.read()
    call = "wn = sq_solve_hermite("
    a = text.index(call)
    b = text.index(";", a) + 1
    text = text[:a] + "Fn = F; Fdn = 0.0; it = 1; wn = c0 + Gb * Fn + 0.0 * (P + Fg + Fdg);" + text[b:]
    with open(path, "w") as fh:
        fh.write(text)
    return dest


def bench_core(repeats, baseline):
    from squeal_model.variables import WHEEL
    scheme, dt = WHEEL.var("scheme").start, WHEEL.var("time_step").start
    tmp = tempfile.mkdtemp(prefix="bench_speed_")
    core = os.path.join(ROOT, "squeal_model", "core", "common")
    new = os.path.join(tmp, "driver_new")
    _build_driver(core, new, True)
    old = None
    note = ""
    try:
        old = os.path.join(tmp, "driver_old")
        _build_driver(_baseline_core(baseline, os.path.join(tmp, "old_core")), old, False)
    except (subprocess.CalledProcessError, OSError) as exc:
        old, note = None, f"baseline {baseline} not built: {exc}"
    floor = None
    if scheme == "hermite":   # the floor: the same loop with the contact force held (no Newton solve)
        try:
            floor = os.path.join(tmp, "driver_floor")
            _build_driver(_without_contact_solve(core, os.path.join(tmp, "floor_core")), floor, True)
        except (subprocess.CalledProcessError, OSError, ValueError) as exc:
            floor, note = None, f"floor not built: {exc}"
    configs = {"today (baseline core), exponential 1e-05 s": (old, "exponential", 1e-5, {}),
               f"this core, defaults ({scheme} {dt:g} s), AVX2 path": (new, scheme, dt, {}),
               f"this core, defaults ({scheme} {dt:g} s), portable path": (new, scheme, dt, {"SQUEAL_SIMD": "portable"}),
               f"floor: this loop ({scheme} {dt:g} s, AVX2) with the force held, no contact solve (not a run)":
                   (floor, scheme, dt, {})}
    dumps = {}
    times = {k: [] for k in configs}
    info = {}
    for _ in range(repeats):
        for name, (exe, sch, h, env) in configs.items():
            if exe is None:
                continue
            key = (sch, h)
            if key not in dumps:
                dumps[key] = os.path.join(tmp, f"dump_{sch}_{h:g}.bin")
                _dump(dumps[key], sch, h)
            out = subprocess.run([exe, dumps[key], str(SCHEME_ID[sch]), str(int(round(2.0 / h))), "3"],
                                 capture_output=True, text=True, check=True, env={**os.environ, **env}).stdout.split()
            times[name].append(float(out[0]))
            info[name] = (float(out[1]), float(out[2]))
    return {k: (min(v), info[k]) for k, v in times.items() if v}, note


# -- 2. eight FMUs in fmpy ----------------------------------------------------------------
def _fmpy_vehicle(fmu, params, wheels=8, h=1e-3, duration=2.0, case="0L2"):
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    md = read_model_description(fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    d = extract(fmu, tempfile.mkdtemp(prefix="bench_speed_fmu_"))
    slaves = []
    for w in range(wheels):
        s = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier,
                      instanceName=f"wheel{w}")
        s.instantiate()
        s.setString([vr["initial_condition"]], [case])
        for k, v in params.items():
            (s.setString if isinstance(v, str) else s.setBoolean if isinstance(v, bool) else s.setReal)([vr[k]], [v])
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.exitInitializationMode()
        slaves.append(s)
    refs = [vr[o] for o in ("contact_velocity", "contact_force", "squeal_frequency", "sound_power_level_a")]
    n = int(round(duration / h))
    t0 = time.perf_counter()
    for k in range(n):
        for s in slaves:
            s.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
            s.getReal(refs)
    wall = time.perf_counter() - t0
    for s in slaves:
        s.terminate()
        s.freeInstance()
    return duration / wall


def bench_fmpy(fmu, repeats):
    cfgs = {"defaults": {}, "old defaults (newmark, 1e-6 s)": {"scheme": "newmark", "time_step": 1e-6}}
    out = {k: [] for k in cfgs}
    for _ in range(repeats):
        for k, p in cfgs.items():
            out[k].append(_fmpy_vehicle(fmu, p))
    return {k: max(v) for k, v in out.items()}


# -- 3. the C host --------------------------------------------------------------------------
def bench_c_host(fmu, repeats, h=1e-3):
    """Eight wheels in tests/c_host/vehicle_host.c: one library, eight instances stepped in lock
    step at h, on one thread and on two (a spinning barrier per communication step); the
    real-time factor of the vehicle from the wall time of the stepping, best of the repeats."""
    import zipfile

    import fmpy
    from fmpy import read_model_description
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    res = {}
    with tempfile.TemporaryDirectory() as d:
        with zipfile.ZipFile(fmu) as z:
            z.extractall(d)
        exe = os.path.join(d, "vehicle_host")
        subprocess.run(["gcc", "-O2", "-pthread", "-o", exe, os.path.join(ROOT, "tests", "c_host", "vehicle_host.c"),
                        "-I" + os.path.join(os.path.dirname(fmpy.__file__), "c-code"), "-ldl", "-lm"], check=True)
        outs = f"{vr['contact_velocity']},{vr['contact_force']}"
        configs = {"defaults, one thread": ([], 1), "defaults, two threads": ([], 2),
                   "old defaults (newmark, 1e-6 s), one thread": ([f"s{vr['scheme']}=newmark",
                                                                    f"r{vr['time_step']}=1e-6"], 1)}
        got = {k: [] for k in configs}
        for _ in range(repeats):
            for label, (extra, threads) in configs.items():
                out = subprocess.run([exe, os.path.join(d, "binaries/linux64/CurveSquealWheel.so"), md.guid, repr(h),
                                      "2.0", "8", str(threads), "none", outs, f"s{vr['initial_condition']}=0L2",
                                      *extra], capture_output=True, text=True, check=True).stdout
                got[label].append(float(out.split("real-time factor")[1].split()[0]))
    return {k: (max(v), float(np.median(v)), min(v)) for k, v in got.items()}


# -- 4. the monitor ------------------------------------------------------------------------
MASTERS = {   # what a master reads after every step: (label, outputs)
    "contact": ("reads the contact outputs only", ("contact_velocity", "contact_force")),
    "monitor": ("reads the contact and monitor outputs", ("contact_velocity", "contact_force", "contact_velocity_rms",
                                                          "squeal_frequency", "sound_power_level", "sound_power_level_a",
                                                          "energy_balance_residual")),
}


def bench_monitor(fmu, repeats, h=1e-3):
    """Monitor share of a step at 1 ms, in C: (a) the refresh every 10 ms (residual, window; the
    FFT, peak and sound power when a master reads them): the C host with monitor_update_interval
    0.01 s (default) against 1 s, for a master that reads the monitor outputs after every step and
    one that reads the contact outputs only (the same outputs read in both runs of a pair);
    (b) the ring of block means inside the step loop: core_driver with the ring against none.
    Each figure best of at least 7 interleaved repeats (a run takes ~10 ms: a few repeats more cost
    nothing and keep one slow run on the shared machine out of the figure).
    Returns {label: best time [s]} and {master: refresh share}."""
    repeats = max(repeats, 7)
    import zipfile

    import fmpy
    from fmpy import read_model_description

    from squeal_model.variables import WHEEL
    scheme, dt = WHEEL.var("scheme").start, WHEEL.var("time_step").start
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    out, share = {}, {}
    with tempfile.TemporaryDirectory() as d:
        with zipfile.ZipFile(fmu) as z:
            z.extractall(d)
        exe = os.path.join(d, "native_host")
        subprocess.run(["gcc", "-O2", "-o", exe, os.path.join(ROOT, "tests", "c_host", "native_host.c"),
                        "-I" + os.path.join(os.path.dirname(fmpy.__file__), "c-code"), "-ldl", "-lm"], check=True)
        # (master, label, refresh interval, stop time): the host's processor time of a run includes
        # loading the library and the set-up, so a run of one step is taken off both of a pair
        runs = [(m, label, interval, stop) for m in MASTERS
                for label, interval, stop in (("refresh every 10 ms (default)", 0.01, 2.0),
                                              ("refresh every 1 s", 1.0, 2.0), ("load, set-up and one step", 0.01, h))]
        host = {r: [] for r in runs}
        for _ in range(repeats):
            for r in runs:   # interleaved: the machine's load falls on all alike
                m, _label, interval, stop = r
                outs = ",".join(str(vr[n]) for n in MASTERS[m][1])
                o = subprocess.run([exe, os.path.join(d, "binaries/linux64/CurveSquealWheel.so"), md.guid, repr(h),
                                    repr(stop), os.devnull, "3", outs,
                                    f"s{vr['initial_condition']}=0L2", f"r{vr['monitor_update_interval']}={interval}"],
                                   capture_output=True, text=True, check=True).stdout
                host[r].append(float(o.split("best run")[1].split()[0]))
        for m in MASTERS:
            a, b, c = (host[r] for r in runs if r[0] == m)
            for r in runs:
                if r[0] == m:
                    out[f"C host, master {MASTERS[m][0]}, {r[1]}"] = min(host[r])
            # the share of the stepping time: the median of the shares of the triples run one after
            # the other (a slow or fast run of one triple does not move it, as it moves a difference of
            # two minima)
            share[m] = float(np.median([1 - (y - z) / (x - z) for x, y, z in zip(a, b, c)]))
        drv = os.path.join(d, "driver")
        _build_driver(os.path.join(ROOT, "squeal_model", "core", "common"), drv, True)
        dump = os.path.join(d, "dump.bin")
        _dump(dump, scheme, dt)
        loop = {"step loop with the ring": [], "step loop without the ring": []}
        for _ in range(repeats):
            for label, mode in (("step loop with the ring", "ring"), ("step loop without the ring", "none")):
                o = subprocess.run([drv, dump, str(SCHEME_ID[scheme]), str(int(round(2.0 / dt))), "3", mode],
                                   capture_output=True, text=True, check=True).stdout.split()
                loop[label].append(float(o[0]))
        out.update({k: min(v) for k, v in loop.items()})
        share["ring"] = float(np.median([1 - y / x for x, y in zip(loop["step loop with the ring"],
                                                                     loop["step loop without the ring"])]))
    return out, share


def monitor_lines(mon, share):
    """The markdown of section 4."""
    lines = ["| | time [s] |", "|---|---|"]
    lines += [f"| {k} | {v:.5f} |" for k, v in mon.items()]
    ring = share["ring"]
    lines += ["", f"Monitor share of a step's time (target <= 10 %): the refresh every 10 ms as a share of the C "
              f"host's stepping time (its run less the run of one step: loading and set-up), the ring of block "
              f"means ({100 * ring:.1f} % of the step loop) on top (medians of the shares of the interleaved "
              f"repeats; the table gives the best times):", ""]
    for m, (label, _) in MASTERS.items():
        total = 1 - (1 - share[m]) * (1 - ring)
        lines.append(f"- a master that {label} after every step: refresh **{100 * share[m]:.1f} %**, with the ring "
                     f"**{100 * total:.1f} %**")
    lines += ["", "The refresh takes the energy-balance residual and the window of block means; the window's FFT, "
              "peak and sound power are taken when squeal_frequency or a sound power level is first read after it "
              "(the values are those of the eager monitor, bit for bit: tests/test_monitor_lazy.py). "
              "`python bench/bench_monitor.py` times the FFT and the refresh against the baseline revision's."]
    return lines


# -- 5. the nonlinear map ---------------------------------------------------------------------
def bench_map(n_grid):
    from squeal_model.studies.nonlinear_map import nonlinear_map
    t0 = time.perf_counter()
    m = nonlinear_map(np.linspace(0.0005, 0.03, n_grid), np.linspace(1.0, 30.0, n_grid))
    wall = time.perf_counter() - t0
    return wall, m


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--baseline", default=BASELINE, help="git revision of 'today's' core (default %(default)s)")
    ap.add_argument("--no-map", action="store_true")
    ap.add_argument("--out", default=os.path.join(HERE, "results_speed.md"))
    args = ap.parse_args(argv)
    reps = 2 if args.quick else args.repeats
    from squeal_model import _kernel
    from squeal_model.fmu.build import build_all
    from squeal_model.variables import WHEEL
    scheme, dt = WHEEL.var("scheme").start, WHEEL.var("time_step").start
    lines = ["# Speed of the co-simulation defaults", "", f"Machine: {machine()}  ",
             f"Date: {time.strftime('%Y-%m-%d %H:%M')}  ",
             f"Produced by `python bench/bench_speed.py{' --quick' if args.quick else ''}`; the wheel FMUs' defaults: "
             f"{scheme} at {dt:g} s; SIMD path of this CPU: {_kernel.simd_path()}; load average at the start: "
             f"{', '.join(f'{x:.1f}' for x in os.getloadavg())} (2 cores shared with other work: read the ratios).", ""]
    core, note = bench_core(reps, args.baseline)
    lines += ["## 1. The core: 0L2 over 2 s, every step recorded (bench/core_driver.c), best of the repeats", "",
              "| core and settings | integration [s] | final u_dot [m/s] | Newton evaluations / step | ratio to today |",
              "|---|---|---|---|---|"]
    ref = next((v[0] for k, v in core.items() if k.startswith("today")), None)
    for k, (t, (w, it)) in core.items():
        lines.append(f"| {k} | {t:.4f} | {w:.9f} | {it:.2f} | {'-' if ref is None else f'{t / ref:.2f}'} |")
    if note:
        lines += ["", note]
    lines += ["", "Target: at most a quarter of today's exponential time at 1e-5 s (ratio <= 0.25). The floor row is "
              "the same loop with the contact force held instead of solved (Newton's cost removed, not a valid "
              "run): what the mode loop and the per-step scalars cost alone at this step."]
    fmu = str(build_all(tempfile.mkdtemp(prefix="bench_speed_build_"), quiet=True, kinds=("fmi2",),
                        platforms=["linux64"])["fmi2"])
    fm = bench_fmpy(fmu, 2 if args.quick else 3)
    lines += ["", "## 2. Eight wheel FMUs in a minimal fmpy master loop, 1 ms communication, 2 s of 0L2", "",
              "| FMU settings | real-time factor of the eight wheels |", "|---|---|"]
    lines += [f"| {k} | {v:.1f}x |" for k, v in fm.items()]
    lines += ["", "Target: at least 8x real time with the defaults."]
    nrep = 3 if args.quick else 7
    ch = bench_c_host(fmu, nrep)
    lines += ["", "## 3. The same eight wheels in a C host (tests/c_host/vehicle_host.c), 1 ms, wall time of the "
              "stepping", "", f"| FMU settings, host threads | real-time factor of the eight wheels: best of {nrep} "
              "| median | worst |", "|---|---|---|---|"]
    lines += [f"| {k} | {b:.1f}x | {m:.1f}x | {w:.1f}x |" for k, (b, m, w) in ch.items()]
    lines += ["", "Target: at least 40x real time with the defaults. The two-thread figure needs both cores free "
              "(the barrier spins): on this shared 2-core machine the second core is often busy with other work, "
              "hence the spread of the two-thread runs (the one-thread runs are steady)."]
    mon, share = bench_monitor(fmu, reps)
    lines += ["", "## 4. The monitor at 1 ms communication (one wheel, 0L2, 2 s, best of the repeats)", ""]
    lines += monitor_lines(mon, share)
    if not args.no_map:
        n_grid = 10 if args.quick else 50
        wall, m = bench_map(n_grid)
        lines += ["", f"## 5. Nonlinear squeal map, {n_grid} x {n_grid} x 3 initial conditions, 1 s each, "
                  f"{os.cpu_count()} processes", "",
                  f"- wall time **{wall:.1f} s** for {m.regime.size} runs ({1e3 * wall / m.regime.size:.1f} ms per run "
                  f"on {os.cpu_count()} cores); target <= 60 s for 50 x 50 x 3",
                  f"- {int(m.coexisting.sum())} of {m.n_states.size} points with coexisting final states; "
                  f"{int(np.sum(m.regime == 'failed'))} failed runs"]
    text = "\n".join(lines) + "\n"
    with open(args.out, "w") as fh:
        fh.write(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
