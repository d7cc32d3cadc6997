"""Cost of the wheel's step with the combined creep law (held longitudinal creepage and spin)
against the lateral law's, in this process, per scheme; writes bench/results_creep_step.md.

    python bench/bench_creep_step.py [--out bench/results_creep_step.md]

Target (issue 28, speed): the step with the combined law at most 1.5x the lateral law's step for
the same base in the FMU's default scheme (hermite); eight wheel FMUs with it at least 8x real time
in a minimal fmpy loop at 1 ms (the loop of bench_speed.py). The shipped base (37 modes) from the 0L2
case, 0.5 s of simulated time per run, best of 3; the cases hold xi = 1e-4 and phi = 0.3 1/m
(small enough that the 0L2 cycle still squeals, so both runs cross the same creep and saturated
zones); Newton iterations per step beside the times.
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
    ap.add_argument("--out", default=str(HERE / "results_creep_step.md"))
    args = ap.parse_args(argv)
    import numpy as np

    from squeal_model import IntegrationSettings, ModelParameters, default_base, simulate
    base = default_base()
    plain = ModelParameters()
    held = plain.replace(longitudinal_creepage=1e-4, spin_creepage=0.3)
    lines = ["# The step with the combined creep law: cost against the lateral law's", "",
             f"Machine: {machine()}  ", f"Date: {datetime.datetime.now():%Y-%m-%d %H:%M}  ",
             "Produced by `python bench/bench_creep_step.py`.  ", f"Load average at the start: {os.getloadavg()[0]:.1f}",
             "", "Target: at most 1.5x in the default scheme (hermite). Shipped base, 0L2, 0.5 s, best of 3; "
             "xi = 1e-4, phi = 0.3 1/m.", "",
             "| scheme | lateral law [s] | combined law [s] | ratio | Newton/step lateral | Newton/step combined | "
             "RMS u_dot lateral / combined [m/s] |", "|---|---|---|---|---|---|---|"]
    worst = 0.0
    for scheme in ("hermite", "exponential", "newmark"):
        s = IntegrationSettings(scheme=scheme, duration=0.5)
        out = {}
        for name, p in (("lateral", plain), ("combined", held)):
            best, res = 1e9, None
            for _ in range(3):
                t0 = time.perf_counter()
                res = simulate("0L2", base, p, s)
                best = min(best, time.perf_counter() - t0)
            out[name] = (best, res.newton_iterations_per_step, float(np.sqrt(np.mean(res.ud[-len(res.ud) // 5:] ** 2))))
        ratio = out["combined"][0] / out["lateral"][0]
        if scheme == "hermite":
            worst = ratio
        lines.append(f"| {scheme} | {out['lateral'][0]:.3f} | {out['combined'][0]:.3f} | **{ratio:.2f}** | "
                     f"{out['lateral'][1]:.3f} | {out['combined'][1]:.3f} | {out['lateral'][2]:.4f} / "
                     f"{out['combined'][2]:.4f} |")
    lines += ["", f"Default scheme (hermite): {worst:.2f}x, target 1.5x: {'met' if worst <= 1.5 else 'NOT met'}."]
    # eight wheel FMUs with the held creepages in a minimal fmpy loop at 1 ms (bench_speed.py's loop)
    import tempfile
    from bench_speed import _fmpy_vehicle
    from squeal_model.fmu.build import build_all
    fmu = str(build_all(tempfile.mkdtemp(prefix="bench_creep_fmu_"), quiet=True)["fmi2"])
    rt = {name: max(_fmpy_vehicle(fmu, p) for _ in range(3))
          for name, p in (("lateral law", {}), ("held creepages", {"longitudinal_creepage": 1e-4,
                                                                   "spin_creepage": 0.3}))}
    lines += ["", "## Eight wheel FMUs in a minimal fmpy loop, 1 ms communication, 2 s of 0L2 (best of 3)", "",
              "| wheels | real-time factor |", "|---|---|"]
    lines += [f"| {k} | {v:.1f}x |" for k, v in rt.items()]
    lines += ["", f"Target: at least 8x real time with the held creepages: "
              f"{'met' if rt['held creepages'] >= 8 else 'NOT met'}."]
    Path(args.out).write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
