"""Cost of the wheel's step with the coupled normal contact (core/common/sq_normal.h: the Hertz normal
force on the modes, the creep force at the varying load) against the lateral contact's step, in this
process, per scheme; writes bench/results_coupled_step.md.

    python bench/bench_coupled_step.py [--out bench/results_coupled_step.md]

Target (issue 28, speed): the coupled step at most 1.5x today's wheel-only step for the same base in
the FMU's default scheme (hermite, 25 us); eight wheel FMUs with the coupled contact at least 8x real
time in a minimal fmpy loop at 1 ms (bench_speed.py's loop). The generic FE wheel (46 modes, its
phi_normal column) from case 0L8, 0.5 s of simulated time per run, best of 3; Newton evaluations per
step beside the times (the coupled loop counts closures, each two law evaluations).
"""
from __future__ import annotations

import argparse
import datetime
import os
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from bench_core import machine  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(HERE / "results_coupled_step.md"))
    args = ap.parse_args(argv)
    from squeal_model import IntegrationSettings, ModelParameters, simulate
    from squeal_model.bases import load_base
    base = load_base("fe-generic")
    params = ModelParameters.for_base(base)
    lines = ["# The step with the coupled normal contact: cost against the lateral contact's", "",
             f"Machine: {machine()}  ", f"Date: {datetime.datetime.now():%Y-%m-%d %H:%M}  ",
             "Produced by `python bench/bench_coupled_step.py`.  ",
             f"Load average at the start: {os.getloadavg()[0]:.1f}", "",
             "Target: at most 1.5x in the default scheme (hermite, 25 us). Generic FE wheel (46 modes), 0L8, 0.5 s, "
             "best of 3.", "",
             "| scheme, dt | lateral [s] | coupled [s] | ratio | Newton/step lateral | Newton/step coupled |",
             "|---|---|---|---|---|---|"]
    worst = 0.0
    for scheme, dt in (("hermite", 2.5e-5), ("exponential", 1e-5), ("newmark", 1e-6)):
        s = IntegrationSettings(scheme=scheme, dt=dt, duration=0.5, output_interval=max(dt, 1e-5))
        out = {}
        for name, kw in (("lateral", {}), ("coupled", {"normal_contact": True})):
            best, res = 1e9, None
            for _ in range(3):
                t0 = time.perf_counter()
                res = simulate("0L8", base, params, s, **kw)
                best = min(best, res.integration_seconds)
                _ = time.perf_counter() - t0
            out[name] = (best, res.newton_iterations_per_step)
        ratio = out["coupled"][0] / out["lateral"][0]
        if scheme == "hermite":
            worst = ratio
        lines.append(f"| {scheme}, {dt:g} s | {out['lateral'][0]:.3f} | {out['coupled'][0]:.3f} | **{ratio:.2f}** | "
                     f"{out['lateral'][1]:.3f} | {out['coupled'][1]:.3f} |")
    lines += ["", f"Default scheme (hermite): {worst:.2f}x, target 1.5x: {'met' if worst <= 1.5 else 'NOT met'}."]
    # on a rail (issue 29 speed: the coupled step with the rail's states at most 1.5x the wheel-only step)
    s = IntegrationSettings(scheme="hermite", dt=2.5e-5, duration=0.5, output_interval=2.5e-5)
    t_lat = min(simulate("0L8", base, params, s).integration_seconds for _ in range(3))
    t_cpl = min(simulate("0L8", base, params, s, normal_contact=True).integration_seconds for _ in range(3))
    lines += ["", "## The coupled contact on a rail (hermite, 25 us; the rail's lateral and vertical blocks)", "",
              "| track | blocks | coupled on the rail [s] | / coupled, rigid rail | / lateral, rigid rail (target 1.5x) |",
              "|---|---|---|---|---|"]
    for track in ("uic60_soft_pad", "uic60_stiff_pad"):
        runs = [simulate("0L8", base, params, s, normal_contact=True, track=track) for _ in range(3)]
        t = min(r.integration_seconds for r in runs)
        lines.append(f"| {track} | {len(runs[0].final_rail_state[0])} | {t:.4f} | **{t / t_cpl:.2f}** | "
                     f"**{t / t_lat:.2f}** |")
    import importlib.resources as r
    import tempfile
    from bench_speed import _fmpy_vehicle
    from squeal_model.fmu.build import build_all
    fmu = str(build_all(tempfile.mkdtemp(prefix="bench_coupled_fmu_"), quiet=True)["fmi2"])
    path = str(r.files("squeal_model") / "data" / "fe_generic_base.csv")
    rt = {name: max(_fmpy_vehicle(fmu, p, case="0L8") for _ in range(3))
          for name, p in (("lateral contact", {"modal_base_file": path}),
                          ("coupled contact", {"modal_base_file": path, "normal_contact": True}))}
    lines += ["", "## Eight wheel FMUs in a minimal fmpy loop, 1 ms communication, 2 s of 0L8 on the FE wheel "
              "(best of 3)", "", "| wheels | real-time factor |", "|---|---|"]
    lines += [f"| {k} | {v:.1f}x |" for k, v in rt.items()]
    lines += ["", f"Target: at least 8x real time with the coupled contact: "
              f"{'met' if rt['coupled contact'] >= 8 else 'NOT met'}."]
    lines += ["", "Where the time goes (perf, hermite): the step solves two implicit unknowns (w', e') with the end",
              "rates implicit too; each Newton evaluation (a closure: the law at the load, Hertz, the rates' 2 x 2",
              "system) costs about as much as the lateral step's whole solve, and a step takes 4-5 of them (Broyden's",
              "update of the inverse Jacobian, kept in the state; a fresh Jacobian or a better guess did not lower",
              "that). The mode loops run in the core's four lanes (AVX2). The lateral step needs 2 law evaluations",
              "per step; the coupled one about 2x its mode work and 2x its law work is the floor of this method."]
    Path(args.out).write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
