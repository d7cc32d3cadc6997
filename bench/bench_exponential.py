"""Accuracy and speed of the exponential (first-order-hold) scheme against Newmark; writes
bench/results_exponential.md.

    python bench/bench_exponential.py [--quick] [--jobs 2] [--out bench/results_exponential.md]

1. Accuracy: all 22 Table 3 cases, 2 s each, with the exponential scheme at dt = 2e-6, 5e-6,
   1e-5, 2e-5 s and Newmark at the same steps (for contrast), against Newmark at 1e-6 s (the
   reference, the paper's scheme and step). Each run is classified by
   ``squeal_model.physics.analysis.analyse`` on its samples every 1e-5 s (every 2e-5 s for the
   2e-5 s runs; the reference is then analysed on every second of its samples, the same
   grid): regime, family (``squeal_model.studies.sweep.family_label``: "P-0L2" for the 385 Hz cycle,
   "QP-0L2+0L7+0L8" for the quasi-periodic one, ...), the final state (same regime, same
   family over the linearly unstable modes and p-p within 5 %: the label alone can name a
   quasi-periodic state and a periodic one still ringing alike, or differ by a line at a
   stable mode), peak-to-peak contact velocity over the final 0.05 s (relative error),
   fundamentals (largest absolute error in Hz, per unstable mode). A second p-p comes from
   every step of the following 0.05 s, extrema refined by parabolas
   (``shooting.peak_to_peak``): free of the sampling of the 1e-5 s grid, which alone moves
   the sampled p-p of a 5.8 kHz line by up to ~0.4 %. The same comparison is repeated
   against a converged solution, Newmark at 2.5e-7 s (its period error at 5.8 kHz is
   0.04 Hz), which shows how much of the error against the reference is the reference's.
   Runs over a process pool.
1b. Basin scan: case V_1.0 is a velocity disturbance eps = 1.0; its neighbours eps = 0.9 ..
   1.01 run with the reference, the converged solution and the exponential scheme show how
   close V_1.0 lies to the boundary between the quasi-periodic and the periodic basins.
2. Speed, in this process (ratios between figures measured here, best of ``--repeats``):
   integration time of case 0L2 over 2 s (``SimulationResult.integration_seconds``, 1e-5 s
   samples) with the exponential scheme at 1e-5 s against Newmark at 1e-6 s; and the FMU's
   real-time factor (simulated over wall time) at 1 ms communication steps, case 0L2, 2 s,
   with each scheme: the C model through ``squeal_model.fmu.cosim.CoSimModel`` and the native
   FMI 2.0 FMU through fmpy's ``FMU2Slave`` (one doStep and one getReal of four outputs per
   communication step).
"""
from __future__ import annotations

import argparse
import math
import os
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_core import machine  # noqa: E402 - one description of the machine for every bench

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
DTS = (2e-6, 5e-6, 1e-5, 2e-5)
REF = ("newmark", 1e-6)
CONVERGED = ("newmark", 2.5e-7)
BASIN_EPS = (0.9, 0.95, 0.99, 0.995, 0.999, 1.0, 1.001, 1.005, 1.01)
BASIN_CONFIGS = (REF, CONVERGED, ("exponential", 2e-6), ("exponential", 1e-5))
GOAL_DT = 1e-5
GOAL_PP, GOAL_HZ = 0.005, 1.0          # the goal at 1e-5 s: p-p within 0.5 %, fundamentals within 1 Hz
PP_WINDOW = 0.05


@dataclass
class _Samples:
    """What analyse() reads of a result, on a decimated grid."""
    name: str
    t: np.ndarray
    u: np.ndarray
    ud: np.ndarray
    F: np.ndarray
    base: object
    params: object


_ST = {}


def _classify(res, step, base, params):
    """analyse() of ``res`` on every ``step``-th sample: a dict of the table's quantities."""
    from squeal_model.physics.analysis import analyse
    from squeal_model.physics.stability import stability
    from squeal_model.studies.sweep import _label, family_label
    if "st" not in _ST:
        _ST["st"] = stability(base, params)
    st = _ST["st"]
    s = _Samples(res.name, res.t[::step], res.u[::step], res.ud[::step], res.F[::step], base, params)
    lc = analyse(s, unstable_hz=st.frequency_hz[st.unstable])
    funds = sorted(float(f) for f in lc.fundamentals_hz)
    return {"regime": lc.regime, "family": family_label(lc, base, st), "pp": lc.peak_to_peak_velocity,
            "funds": funds, "labels": [_label(f, base.names, st.frequency_hz, st.unstable) for f in funds],
            "settled": lc.settled}


def run_one(case, scheme: str, dt: float, duration: float) -> dict:
    """One run of ``case`` (a Table 3 name, or a velocity disturbance eps as a float): its
    classification on the 1e-5 s and 2e-5 s grids (where they exist), the every-step p-p of
    the next 0.05 s, integration time and energy residual."""
    from squeal_model import IntegrationSettings, InitialCondition, ModelParameters, Stepper, default_base, simulate
    from squeal_model.physics.integrate import SC, SimulationError
    from squeal_model.studies.shooting import peak_to_peak
    base, params = default_base(), ModelParameters()
    oi = 1e-5 if dt <= 1e-5 else 2e-5
    out = {"case": case, "scheme": scheme, "dt": dt}
    ic = case if isinstance(case, str) else InitialCondition("velocity", float(case), (), f"eps={case:g}")
    try:
        res = simulate(ic, base, params, IntegrationSettings(dt=dt, duration=duration, output_interval=oi,
                                                             scheme=scheme))
    except SimulationError as exc:
        out["error"] = str(exc)
        return out
    grids = {}
    for g in (1e-5, 2e-5):
        step = int(round(g / oi))
        if abs(step * oi - g) < 1e-12:
            grids[g] = _classify(res, step, base, params)
    op = params.operating
    inp = (op.angle_of_attack, op.speed, op.normal_load)
    st = Stepper(base, params, dt, scheme=scheme)
    st.set_state(res.final_state)
    n = int(round(PP_WINDOW / dt))
    rec = np.zeros((3, n))
    st.sc[SC["rec_idx"]] = 0.0  # record from the start of rec
    st.set_recording(1, rec)
    st.advance(n, *inp)
    out.update(grids=grids, pp_step=peak_to_peak(rec[1]), seconds=res.integration_seconds,
               residual=res.energy_balance_residual, newton=res.newton_iterations_per_step)
    return out


def _job(args):
    return run_one(*args)


def accuracy(cases, duration, jobs, basin=True):
    todo = [(c, *REF, duration) for c in cases] + [(c, *CONVERGED, duration) for c in cases]
    todo += [(c, s, dt, duration) for dt in DTS for s in ("exponential", "newmark") for c in cases]
    if basin:
        todo += [(e, *cfg, duration) for e in BASIN_EPS for cfg in BASIN_CONFIGS]
    todo.sort(key=lambda a: a[2])  # the longest (smallest dt) first: better packing over the pool
    t0 = time.perf_counter()
    if jobs > 1:
        with ProcessPoolExecutor(max_workers=jobs) as ex:
            rows = list(ex.map(_job, todo, chunksize=1))
    else:
        rows = [_job(a) for a in todo]
    return {(r["case"], r["scheme"], r["dt"]): r for r in rows}, time.perf_counter() - t0


STATE_PP = 0.05  # same final state: p-p within 5 % (see compare)
_UNSTABLE: set = set()


def _core(family: str) -> str:
    """The family restricted to linearly unstable modes: "QP-0L2+0R3+0L7+0L8" -> "QP-0L2+0L7+0L8"
    (a line at a stable mode, such as 0R3 at 1285 Hz, crosses the analysis threshold or not
    from one run of the same state to the next)."""
    if not _UNSTABLE:
        from squeal_model import default_base, stability
        st = stability(default_base())
        _UNSTABLE.update(np.asarray(st.name)[st.unstable].tolist())
    kind, _, labels = family.partition("-")
    return kind + "-" + "+".join(x for x in labels.split("+") if x in _UNSTABLE) if labels else family


@dataclass
class Cmp:
    """A run against a reference: same regime; same family (the sweep's label, the issue's
    criterion); same final state (same regime, same family over the unstable modes, sampled
    p-p within STATE_PP: the family label alone can name a quasi-periodic state and a
    periodic one still ringing alike); relative p-p errors (sampled, every step); the largest
    distance [Hz] between a reference fundamental at an unstable mode and the run's nearest
    fundamental at the same mode (None if none)."""
    regime: bool
    family: bool
    state: bool
    pp: float
    pp_step: float
    df: float | None


def compare(run, ref):
    if "error" in run:
        return None
    g = 1e-5 if run["dt"] <= 1e-5 else 2e-5
    a, b = run["grids"][g], ref["grids"][g]
    pp = abs(a["pp"] / b["pp"] - 1) if b["pp"] > 0 else math.nan
    pp_step = abs(run["pp_step"] / ref["pp_step"] - 1) if ref["pp_step"] > 0 else math.nan
    same_regime = a["regime"] == b["regime"]
    state = same_regime and _core(a["family"]) == _core(b["family"]) and pp <= STATE_PP
    # per unstable mode of the reference's family: its line against the run's nearest line of that mode
    pairs = [(y, [x for x, lx in zip(a["funds"], a["labels"]) if lx == ly])
             for y, ly in zip(b["funds"], b["labels"]) if ly in _UNSTABLE]
    df = max((min(abs(x - y) for x in xs) for y, xs in pairs if xs), default=None)
    return Cmp(same_regime, same_regime and a["family"] == b["family"], state, pp, pp_step, df)


def summary_rows(table, cases, ref=REF, configs=None):
    rows = []
    configs = configs or [(s, dt) for dt in DTS for s in ("exponential", "newmark")]
    for scheme, dt in configs:
        cmp = [compare(table[(c, scheme, dt)], table[(c, *ref)]) for c in cases]
        ok = [x for x in cmp if x is not None]
        same = [x for x in ok if x.state]
        pp = max((x.pp for x in same), default=math.nan)
        pp_step = max((x.pp_step for x in same), default=math.nan)
        df = max((x.df for x in same if x.df is not None), default=math.nan)
        secs = np.median([table[(c, scheme, dt)].get("seconds", math.nan) for c in cases])
        rows.append((dt, scheme, sum(x.regime for x in ok), sum(x.family for x in ok), len(same), len(cases),
                     pp, pp_step, df, len(cmp) - len(ok), secs))
    return rows


def _pct(x):
    return "-" if not math.isfinite(x) else f"{100 * x:.3f} %"


def _hz(x):
    return "-" if not math.isfinite(x) else f"{x:.2f}"


def accuracy_markdown(table, cases, seconds, jobs, ref=REF, configs=None, intro=True) -> str:
    ref_secs = np.median([table[(c, *ref)]["seconds"] for c in cases])
    lines = [f"All {len(cases)} Table 3 cases, 2 s each, against {ref[0].capitalize()} at {ref[1]:g} s (median "
             f"integration {ref_secs:.3f} s per case)."]
    if intro:
        lines[0] += (" Counted over the cases: same regime; same family (the sweep's label, the issue's "
                     "criterion); same final state (same regime, same family over the linearly unstable modes, "
                     f"sampled p-p within {100 * STATE_PP:g} %: a label can name a quasi-periodic state and a "
                     "periodic one still ringing alike, or differ by a line at a stable mode). Worst p-p and "
                     "fundamental errors: over the cases in the same final state; fundamental error: the largest "
                     "distance from a reference fundamental (at an unstable mode) to the run's nearest one at the "
                     "same mode. p-p sampled: `analyse` on "
                     "the 1e-5 s samples (2e-5 s for the 2e-5 s runs, the reference decimated alike); p-p every "
                     "step: the 0.05 s after the run, every step, extrema refined.")
    lines += ["", "| dt [s] | scheme | same regime | same family | same final state | worst p-p error (sampled) | "
              "worst p-p error (every step) | worst fundamental error [Hz] | median integration [s] |",
              "|---|---|---|---|---|---|---|---|---|"]
    for dt, scheme, n_reg, n_fam, n_state, n, pp, pp_step, df, failed, secs in summary_rows(table, cases, ref, configs):
        bold = "**" if scheme == "exponential" else ""
        fail = f" ({failed} failed)" if failed else ""
        lines.append(f"| {dt:g} | {bold}{scheme}{bold} | {n_reg}/{n}{fail} | {bold}{n_fam}/{n}{bold} | {n_state}/{n} | "
                     f"{_pct(pp)} | {_pct(pp_step)} | {_hz(df)} | {secs:.3f} |")
    if seconds is not None:
        lines += ["", f"({len(table)} runs in {seconds:.0f} s over {jobs} processes.)"]
    return "\n".join(lines)


def basin_markdown(table) -> str:
    head = "| eps | " + " | ".join(f"{s} {dt:g} s" for s, dt in BASIN_CONFIGS) + " |"
    lines = ["Velocity disturbance u_dot0 = eps alpha V_x (V_1.0 is eps = 1.0): family and sampled p-p [m/s] "
             "of the final state.", "", head, "|---|" + "---|" * len(BASIN_CONFIGS)]
    for e in BASIN_EPS:
        cells = []
        for cfg in BASIN_CONFIGS:
            r = table.get((e, *cfg))
            if r is None or "error" in r:
                cells.append("failed")
            else:
                g = r["grids"][1e-5]
                cells.append(f"{g['family']}, {g['pp']:.4f}")
        lines.append(f"| {e:g} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def goal_markdown(table, cases) -> str:
    cmp = {c: compare(table[(c, "exponential", GOAL_DT)], table[(c, *REF)]) for c in cases}
    fam = [c for c, x in cmp.items() if x and x.family]
    state = [c for c, x in cmp.items() if x and x.state]
    pp_bad = [c for c in fam if cmp[c].pp > GOAL_PP]
    hz_bad = [c for c in fam if cmp[c].df is not None and cmp[c].df > GOAL_HZ]
    met = len(fam) == len(cases) and not pp_bad and not hz_bad
    txt = [f"Goal at dt = {GOAL_DT:g} s (exponential): same regime and family on {len(cases)}/{len(cases)}, p-p within "
           f"{100 * GOAL_PP:g} %, fundamentals within {GOAL_HZ:g} Hz: **{'met' if met else 'not met'}**: "
           f"{len(fam)}/{len(cases)} keep regime and family"]
    missing = [c for c in cases if c not in fam]
    if missing:
        txt.append(f" (not: {', '.join(missing)})")
    txt.append(f", {len(state)}/{len(cases)} the final state; over the cases that keep their family, p-p "
               + (f"beyond {100 * GOAL_PP:g} % on {', '.join(pp_bad)}" if pp_bad else f"within {100 * GOAL_PP:g} %")
               + " and fundamentals " + (f"beyond {GOAL_HZ:g} Hz on {', '.join(hz_bad)}" if hz_bad
                                          else f"within {GOAL_HZ:g} Hz"))
    return "".join(txt) + "."


def _cell(x, family) -> str:
    """Per-case cell: the family when it differs (bold), p-p error, fundamental error."""
    other = "" if x.family else f"**{family}**, "
    df = "-" if x.df is None or not x.state else f"{x.df:.2f}"
    return f"{other}{100 * x.pp:.2f} %, {df}"


def case_markdown(table, cases, dts=(1e-5, 2e-5)) -> str:
    head = ("| case | reference (Newmark 1e-6 s): family, p-p [m/s], fundamentals [Hz] | converged (Newmark 2.5e-7 s): "
            "family (if other), p-p error, max df [Hz] |")
    sep = "|---|---|---|"
    for dt in dts:
        head += f" exponential {dt:g} s: family (if other), p-p error, max df [Hz] |"
        sep += "---|"
    for dt in dts:
        head += f" Newmark {dt:g} s |"
        sep += "---|"
    lines = [head, sep]
    for c in cases:
        ref = table[(c, *REF)]["grids"][1e-5]
        cells = [f"{ref['family']}, {ref['pp']:.4f}, " + " / ".join(f"{f:.1f}" for f in ref["funds"])]
        x = compare(table[(c, *CONVERGED)], table[(c, *REF)])
        fam = table[(c, *CONVERGED)]["grids"][1e-5]["family"]
        cells.append(_cell(x, fam))
        for scheme in ("exponential", "newmark"):
            for dt in dts:
                run = table[(c, scheme, dt)]
                x = compare(run, table[(c, *REF)])
                if x is None:
                    cells.append("failed")
                    continue
                g = 1e-5 if dt <= 1e-5 else 2e-5
                cells.append(_cell(x, run["grids"][g]["family"]))
        lines.append(f"| {c} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


# -- speed --------------------------------------------------------------------------------
def bench_library(repeats):
    from squeal_model import IntegrationSettings, simulate
    cfg = {("newmark", 1e-6): [], ("exponential", 1e-5): [], ("exponential", 2e-5): [], ("newmark", 1e-5): []}
    newton = {}
    for _ in range(repeats):  # interleaved: a load change on the machine hits every configuration alike
        for (scheme, dt), times in cfg.items():
            r = simulate("0L2", settings=IntegrationSettings(dt=dt, scheme=scheme,
                                                             output_interval=1e-5 if dt <= 1e-5 else 2e-5))
            times.append(r.integration_seconds)
            newton[(scheme, dt)] = r.newton_iterations_per_step
    return {k: (min(v), float(np.median(v)), newton[k]) for k, v in cfg.items()}


def _rtf_cosim(scheme, dt, duration=2.0, h=1e-3):
    from squeal_model.fmu.cosim import CoSimModel
    inp = (0.011, 30 / 3.6, 51e3)
    m = CoSimModel()
    m.initialize({"initial_condition": "0L2", "scheme": scheme, "time_step": dt}, inp)
    n = int(round(duration / h))
    t0 = time.perf_counter()
    for k in range(n):
        m.do_step(k * h, h, *inp)
        _ = m.contact_velocity
    return duration / (time.perf_counter() - t0)


def _rtf_fmu(fmu, scheme, dt, duration=2.0, h=1e-3):
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    if fmu not in _UNPACKED:
        _UNPACKED[fmu] = (extract(fmu, tempfile.mkdtemp(prefix="bench_exp_fmu_")), read_model_description(fmu))
    unpacked, md = _UNPACKED[fmu]
    vr = {v.name: v.valueReference for v in md.modelVariables}
    s = FMU2Slave(guid=md.guid, unzipDirectory=unpacked, modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName="bench")
    s.instantiate()
    s.setString([vr["initial_condition"], vr["scheme"]], ["0L2", scheme])
    s.setReal([vr["time_step"]], [dt])
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    refs = [vr[o] for o in ("contact_velocity", "contact_displacement", "contact_force", "energy_balance_residual")]
    n = int(round(duration / h))
    t0 = time.perf_counter()
    for k in range(n):
        s.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
        s.getReal(refs)
    wall = time.perf_counter() - t0
    s.terminate()
    s.freeInstance()
    return duration / wall


_UNPACKED: dict = {}
FMU_CONFIGS = (("newmark", 1e-6), ("exponential", 1e-6), ("exponential", 1e-5), ("newmark", 1e-5))


def bench_fmu(repeats):
    out = {"cosim": {}, "native": {}}
    fmu = None
    try:
        from squeal_model.fmu.build import build_all
        fmu = str(build_all(tempfile.mkdtemp(prefix="bench_exp_build_"), quiet=True, kinds=("fmi2",),
                            platforms=["linux64"])["fmi2"])
    except Exception as exc:  # noqa: BLE001 - the native row is then missing, the note says why
        out["native_error"] = f"{type(exc).__name__}: {exc}"
    for cfg in FMU_CONFIGS:
        out["cosim"][cfg] = max(_rtf_cosim(*cfg) for _ in range(repeats))
        if fmu:
            out["native"][cfg] = max(_rtf_fmu(fmu, *cfg) for _ in range(repeats))
    return out


def speed_markdown(lib, fmu) -> str:
    ref, exp = lib[("newmark", 1e-6)], lib[("exponential", 1e-5)]
    lines = ["Case 0L2, 2 s, 1e-5 s samples (2e-5 s for dt = 2e-5 s), best (median) of the repeats, measured "
             "interleaved in one process:", "",
             "| scheme | dt [s] | steps | integration [s] | Newton iterations / step | speed-up over Newmark 1e-6 s |",
             "|---|---|---|---|---|---|"]
    for (scheme, dt), (best, med, newton) in lib.items():
        lines.append(f"| {scheme} | {dt:g} | {int(round(2.0 / dt)):,} | {best:.4f} ({med:.4f}) | {newton:.2f} | "
                     f"{ref[0] / best:.1f}x |")
    ok_abs, ok_ratio = exp[0] <= 0.03, ref[0] / exp[0] >= 7.0
    lines += ["", f"Target (exponential, 1e-5 s): at most 0.03 s and 7x faster than Newmark at 1e-6 s: "
              f"{exp[0]:.4f} s (**{'met' if ok_abs else 'not met'}**), {ref[0] / exp[0]:.1f}x "
              f"(**{'met' if ok_ratio else 'not met'}**).", "",
              "FMU real-time factor (simulated time / wall time), case 0L2, 2 s at 1 ms communication steps, "
              "best of the repeats:", "",
              "| scheme | time_step [s] | CoSimModel (C model from Python) | native FMI 2.0 FMU (fmpy FMU2Slave) |",
              "|---|---|---|---|"]
    for cfg in FMU_CONFIGS:
        nat = fmu["native"].get(cfg)
        lines.append(f"| {cfg[0]} | {cfg[1]:g} | {fmu['cosim'][cfg]:.1f} | "
                     f"{'-' if nat is None else f'{nat:.1f}'} |")
    if "native_error" in fmu:
        lines += ["", f"The native FMU was not built: {fmu['native_error']}"]
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="four cases, short speed runs (a smoke test)")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="processes of the accuracy runs")
    ap.add_argument("--repeats", type=int, default=5, help="repeats of each speed measurement")
    ap.add_argument("--out", default=os.path.join(HERE, "results_exponential.md"))
    ap.add_argument("--no-speed", action="store_true", help="accuracy table only")
    args = ap.parse_args(argv)
    from squeal_model.physics.initial_conditions import case_names
    cases = case_names()
    if args.quick:
        cases = ["0L2", "0L8", "V_1.0", "U_0.5"]
    table, acc_seconds = accuracy(cases, 2.0, args.jobs, basin=not args.quick)
    conv_cfgs = [REF] + [("exponential", dt) for dt in DTS]
    parts = ["# The exponential scheme: accuracy and speed", "",
             f"Machine: {machine()}  ", f"Date: {time.strftime('%Y-%m-%d %H:%M')}  ",
             "Produced by `python bench/bench_exponential.py`" + (" --quick" if args.quick else "") + ".", "",
             "## Accuracy against Newmark at 1e-6 s", "", accuracy_markdown(table, cases, acc_seconds, args.jobs), "",
             goal_markdown(table, cases), "", "## Against the converged solution (Newmark at 2.5e-7 s)", "",
             accuracy_markdown(table, cases, None, args.jobs, CONVERGED, conv_cfgs, intro=False)]
    if not args.quick:
        parts += ["", "## Basin scan around V_1.0", "", basin_markdown(table)]
    parts += ["", "## Per case (1e-5 and 2e-5 s)", "",
              "p-p error: sampled, relative to the reference; max df: largest fundamental error, in the same final "
              "state; a family in bold differs from the reference's.", "", case_markdown(table, cases)]
    if not args.no_speed:
        reps = 2 if args.quick else args.repeats
        lib = bench_library(reps)
        fmu = bench_fmu(2 if args.quick else 3)
        parts += ["", "## Speed", "", speed_markdown(lib, fmu)]
    text = "\n".join(parts) + "\n"
    with open(args.out, "w") as fh:
        fh.write(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
