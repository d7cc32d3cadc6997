"""Accuracy of the higher-order holds of the contact force against the converged solution;
writes bench/results_hermite.md.

    python bench/bench_hermite.py [--quick] [--jobs 2]

All 22 Table 3 cases, 2 s each, against the converged solution (Newmark at 2.5e-7 s), as in
bench/bench_exponential.py: the first-order hold ("exponential", today's co-simulation scheme) at
1e-5 s, and the cubic Hermite hold ("hermite", core/sq_hermite.c) at 1e-5, 2.5e-5 and 5e-5 s.
Each run is classified by ``analysis.analyse`` on its samples every 5e-5 s (the grid every step
size here divides; the reference decimated alike): regime, family, final state (same regime and
family over the unstable modes, p-p within 5 %), fundamentals (largest error per unstable mode
[Hz]); and p-p of u_dot from every step of the 0.05 s after the run, extrema refined
(``shooting.peak_to_peak``: free of the sampling, which at 5e-5 s alone moves the p-p of a
5.8 kHz line by several %). Part 2, in the process: integration time of 0L2 over 2 s.

The quadratic hold through F_{n-1}, F_n, F_{n+1} (an exponential two-step form) was tried as a
prototype first and is not in the core: on 0L7, 0L8, V_1.0, V_-1.0 and 0L3 it was at 2e-5 s
about as accurate as the first-order hold at 1e-5 s in p-p (0.13-0.26 % against 0.06-0.09 %)
and lost V_-1.0's family at 2.5e-5 s; see docs/exponential.md.
"""
from __future__ import annotations

import argparse
import math
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from bench_core import machine  # noqa: E402
from bench_exponential import _UNSTABLE, PP_WINDOW, STATE_PP, _classify, _core  # noqa: E402

GRID = 5e-5
CONVERGED = ("newmark", 2.5e-7)
CONFIGS = (("exponential", 1e-5), ("hermite", 1e-5), ("hermite", 2.5e-5), ("hermite", 5e-5))


def run_one(case, scheme, dt, duration=2.0):
    from squeal_model import IntegrationSettings, ModelParameters, Stepper, default_base, simulate
    from squeal_model.physics.integrate import SC, SimulationError
    from squeal_model.studies.shooting import peak_to_peak
    base, params = default_base(), ModelParameters()
    oi = 1e-5 if dt <= 1e-5 else dt
    out = {"case": case, "scheme": scheme, "dt": dt}
    try:
        res = simulate(case, base, params, IntegrationSettings(dt=dt, duration=duration, output_interval=oi,
                                                               scheme=scheme))
    except SimulationError as exc:
        out["error"] = str(exc)
        return out
    g = _classify(res, int(round(GRID / oi)), base, params)
    op = params.operating
    st = Stepper(base, params, dt, scheme=scheme)
    st.set_state(res.final_state)
    n = int(round(PP_WINDOW / dt))
    rec = np.zeros((3, n))
    st.sc[SC["rec_idx"]] = 0.0
    st.set_recording(1, rec)
    st.advance(n, op.angle_of_attack, op.speed, op.normal_load)
    out.update(grid=g, pp_step=peak_to_peak(rec[1]), seconds=res.integration_seconds,
               residual=res.energy_balance_residual, newton=res.newton_iterations_per_step)
    return out


def _job(a):
    return run_one(*a)


def compare(run, ref):
    if "error" in run:
        return None
    a, b = run["grid"], ref["grid"]
    same_regime = a["regime"] == b["regime"]
    pp = abs(a["pp"] / b["pp"] - 1) if b["pp"] > 0 else math.nan
    pp_step = abs(run["pp_step"] / ref["pp_step"] - 1) if ref["pp_step"] > 0 else math.nan
    state = same_regime and _core(a["family"]) == _core(b["family"]) and pp_step <= STATE_PP
    pairs = [(y, [x for x, lx in zip(a["funds"], a["labels"]) if lx == ly])
             for y, ly in zip(b["funds"], b["labels"]) if ly in _UNSTABLE]
    df = max((min(abs(x - y) for x in xs) for y, xs in pairs if xs), default=None)
    return dict(regime=same_regime, family=same_regime and a["family"] == b["family"], state=state, pp=pp,
                pp_step=pp_step, df=df)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="four cases")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--out", default=os.path.join(HERE, "results_hermite.md"))
    args = ap.parse_args(argv)
    from squeal_model.physics.initial_conditions import case_names
    cases = ["0L2", "0L8", "V_1.0", "U_0.5"] if args.quick else case_names()
    todo = [(c, *CONVERGED) for c in cases] + [(c, *cfg) for cfg in CONFIGS for c in cases]
    t0 = time.perf_counter()
    with ProcessPoolExecutor(max_workers=args.jobs) as ex:
        rows = list(ex.map(_job, todo, chunksize=1))
    acc_s = time.perf_counter() - t0
    table = {(r["case"], r["scheme"], r["dt"]): r for r in rows}
    lines = ["# Higher-order holds of the contact force: accuracy against the converged solution", "",
             f"Machine: {machine()}  ", f"Date: {time.strftime('%Y-%m-%d %H:%M')}  ",
             f"Produced by `python bench/bench_hermite.py{' --quick' if args.quick else ''}` "
             f"({len(rows)} runs in {acc_s:.0f} s over {args.jobs} processes).", "",
             f"{len(cases)} Table 3 cases, 2 s each, against Newmark at 2.5e-7 s; classification on the 5e-5 s "
             "samples; p-p every step: the 0.05 s after the run, every step, extrema refined; same final state: "
             "same regime, same family over the unstable modes, p-p (every step) within 5 %. Worst errors over the "
             "cases in the same final state.", "",
             "| scheme | dt [s] | same regime | same family | same final state | worst p-p error (every step) | "
             "median p-p error (every step) | worst fundamental error [Hz] | median integration [s] | Newton "
             "evaluations / step | median power-balance residual |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for scheme, dt in CONFIGS:
        cmp = [compare(table[(c, scheme, dt)], table[(c, *CONVERGED)]) for c in cases]
        ok = [x for x in cmp if x]
        same = [x for x in ok if x["state"]]
        pps = [x["pp_step"] for x in same]
        dfs = [x["df"] for x in same if x["df"] is not None]
        runs = [table[(c, scheme, dt)] for c in cases if "error" not in table[(c, scheme, dt)]]
        failed = len(cases) - len(runs)
        lines.append(
            f"| {scheme} | {dt:g} | {sum(x['regime'] for x in ok)}/{len(cases)} | {sum(x['family'] for x in ok)}/"
            f"{len(cases)} | {len(same)}/{len(cases)}{f' ({failed} failed)' if failed else ''} | "
            f"{100 * max(pps, default=math.nan):.3f} % | {100 * float(np.median(pps)) if pps else math.nan:.3f} % | "
            f"{max(dfs, default=math.nan):.2f} | {np.median([r['seconds'] for r in runs]):.3f} | "
            f"{np.median([r['newton'] for r in runs]):.2f} | {np.median([r['residual'] for r in runs]):.1e} |")
    lines += ["", "Per case: p-p error (every step) / largest fundamental error [Hz]; a family in bold differs "
              "from the converged run's.", "",
              "| case | converged: family, p-p [m/s] | " + " | ".join(f"{s} {d:g} s" for s, d in CONFIGS) + " |",
              "|---|---|" + "---|" * len(CONFIGS)]
    for c in cases:
        ref = table[(c, *CONVERGED)]
        cells = [f"{ref['grid']['family']}, {ref['pp_step']:.4f}"]
        for cfg in CONFIGS:
            r = table[(c, *cfg)]
            x = compare(r, ref)
            if x is None:
                cells.append("failed")
                continue
            fam = "" if x["family"] else f"**{r['grid']['family']}**, "
            df = "-" if x["df"] is None else f"{x['df']:.2f}"
            cells.append(f"{fam}{100 * x['pp_step']:.2f} % / {df}")
        lines.append(f"| {c} | " + " | ".join(cells) + " |")
    text = "\n".join(lines) + "\n"
    with open(args.out, "w") as fh:
        fh.write(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
