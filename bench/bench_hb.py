"""Speed of the harmonic balance (squeal_model.hb): a periodic solve of the full model, its
Hill stability, a 100-point branch; ratios against a baseline measured in the same process
(one 2 s Newmark time integration of case 0L2, and the shooting orbit of 0L2).

    python bench/bench_hb.py    # writes bench/results_hb.md
"""
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

import numpy as np  # noqa: E402

from squeal_model import ModelParameters, default_base, simulate  # noqa: E402
from squeal_model.hb.continuation import continue_cycle  # noqa: E402
from squeal_model.hb.hill import hill_multipliers  # noqa: E402
from squeal_model.hb.periodic import guess_from_mode, solve_cycle  # noqa: E402
from squeal_model.hb.study import hb_cycle  # noqa: E402
from squeal_model.studies.shooting import orbit  # noqa: E402


def best(f, n=3):
    ts = []
    for _ in range(n):
        t = time.perf_counter()
        out = f()
        ts.append(time.perf_counter() - t)
    return min(ts), out


def main():
    from bench_core import machine
    b, p = default_base(), ModelParameters()
    hb_cycle("0L2")  # warm-up (imports)
    t_sim, _ = best(lambda: simulate("0L2", b, p), 2)
    t_shoot, _ = best(lambda: orbit("0L2", b, p, guess="mode"), 2)
    W, om = guess_from_mode(b, p, "0L2")
    c8 = solve_cycle(b, p, W, om, harmonics=8)
    t_solve, c = best(lambda: solve_cycle(b, p, c8.W, c8.omega, harmonics=32))
    t_full, _ = best(lambda: hb_cycle("0L2", b, p, stability=False))
    t_hill, _ = best(lambda: hill_multipliers(c))
    t_hbst, _ = best(lambda: hb_cycle("0L2", b, p))
    start = hb_cycle("0L2", b, p)
    t = time.perf_counter()
    br = continue_cycle(start, "angle_of_attack", 0.0055, 0.03, direction=+1, max_points=100, ds_max=0.03)
    t_branch = time.perf_counter() - t
    from squeal_model.hb.study import torus_from_case
    t = time.perf_counter()
    ts, _ = torus_from_case("All_unstable_V2.0", b, p, K=12)
    t_torus_all = time.perf_counter() - t
    t_torus = ts.seconds
    rows = [("time integration, case 0L2, 2 s Newmark at 1e-6 s (baseline)", t_sim, 1.0),
            ("shooting orbit 0L2 (Newmark, from the mode)", t_shoot, t_shoot / t_sim),
            ("HB solve, H = 32, from the H = 8 cycle (Newton only)", t_solve, t_solve / t_sim),
            ("HB cycle from the mode: guess + H ladder 1, 8, 32 (no stability)", t_full, t_full / t_sim),
            ("Hill multipliers (K = 16, 37 modes)", t_hill, t_hill / t_sim),
            ("hb_cycle('0L2') with Hill stability", t_hbst, t_hbst / t_sim),
            (f"branch in alpha, {len(br.values)} points with Hill stability", t_branch, t_branch / t_sim),
            (f"torus HB, K = 12 ({len(ts.indices)} combinations, N = 64^2), Newton from the fit", t_torus,
             t_torus / t_sim),
            ("torus from the case: 2 s run + 0.02 s record + fit + Newton", t_torus_all, t_torus_all / t_sim)]
    load = os.getloadavg()
    lines = ["# Harmonic balance speed (bench/bench_hb.py)", "", machine(),
             f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}; load average {load[0]:.1f} / {load[1]:.1f} "
             "(1 / 5 min) on the shared machine: read the ratios", "",
             "| what | seconds | ratio to the time integration |", "|---|---|---|"]
    lines += [f"| {w} | {s:.3f} | {r:.2f} |" for w, s, r in rows]
    lines += ["", "Targets: a periodic HB solve of the full model <= 0.5 s; a 100-point branch <= 60 s. "
              "The quasi-periodic (torus) solve's time is the last two lines. "
              "The HB solves use real FFTs only (no complex BLAS products: on this shared machine multithreaded "
              "BLAS products ran 40 times slower under load)."]
    out = os.path.join(os.path.dirname(__file__), "results_hb.md")
    with open(out, "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
