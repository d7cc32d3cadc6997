"""The curve negotiation's SSP archive in three masters: wall time and agreement; writes
bench/results_curve_ssp.md.

    python bench/bench_curve_ssp.py [--repeats 2] [--out bench/results_curve_ssp.md]

The R = 150 m curve of the ``curve`` command (30 km/h, 20 m tangent, 10 m transition, 60 m of
curve: 10.8 s simulated at 1 ms communication steps), one archive per setting, run by
libcosim, ecos and fmpy (squeal_model.studies.ssp_run), all in this process, best of ``--repeats``:

1. the command's default (the Hermite hold at 2.5e-5 s, the wheel FMU's) in each master, and
   the first-order hold (exponential, 1e-5 s) in libcosim, against the same archive in libcosim
   with the paper's Newmark at 1e-6 s as the baseline: ratios of wall times measured here,
   real-time factors (simulated over wall time);
2. agreement: the largest relative difference of every recorded output between the masters
   (0 = bit for bit), and the summary (onset, frequency, L_WA) of each scheme.
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_core import machine  # noqa: E402 - one description of the machine for every bench

import numpy as np  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))



DEFAULT = "hermite"   # the curve command's and the wheel FMU's scheme (2.5e-5 s)

def _worst(a, b) -> float:
    from squeal_model.studies.curve import WHEELS
    worst = 0.0
    pairs = [(a.bogie[k], b.bogie[k]) for k in a.bogie]
    pairs += [(a.wheels[w][k], b.wheels[w][k]) for w in WHEELS for k in a.wheels[w]]
    for x, y in pairs:
        x, y = np.asarray(x, float), np.asarray(y, float)
        worst = max(worst, float(np.max(np.abs(x - y)) / max(float(np.max(np.abs(x))), 1e-300)))
    return worst


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--out", default=os.path.join(HERE, "results_curve_ssp.md"))
    args = ap.parse_args(argv)
    from squeal_model.studies.curve import _fmus, run_curve
    from squeal_model.physics.curving import Route
    route = Route(tangent_length=20.0, transition_length=10.0, curve_length=60.0, radius=150.0)
    fmus = _fmus()
    d = tempfile.mkdtemp(prefix="bench_curve_ssp_")
    runs, walls = {}, {}
    settings = ([("libcosim", "newmark", 1e-6), ("libcosim", "exponential", 1e-5)]
                + [(m, DEFAULT, 2.5e-5) for m in ("libcosim", "ecos", "fmpy")])
    for master, scheme, dt in settings:
        best = None
        for r in range(args.repeats if scheme != "newmark" else 1):
            t = time.perf_counter()
            run = run_curve(route, folder=os.path.join(d, f"{master}_{scheme}_{r}"), master=master, scheme=scheme,
                            time_step=dt, fmus=fmus)
            w = time.perf_counter() - t
            best = w if best is None else min(best, w)
        runs[master, scheme], walls[master, scheme] = run, best
    sim = float(runs["libcosim", DEFAULT].time[-1])
    base = walls["libcosim", "newmark"]
    lines = ["# The curve negotiation's SSP archive in three masters", "",
             f"Machine: {machine()}  ", f"Date: {time.strftime('%Y-%m-%d %H:%M')}  ",
             "Produced by `python bench/bench_curve_ssp.py` (shared machine: other jobs ran at the same time; the "
             "ratios are between runs of this process).", "",
             f"The R = 150 m curve of `curve` (30 km/h, 90 m of route: {sim:g} s simulated, 1 ms communication "
             f"steps), the archive written and run by each master; wall time includes writing the archive and "
             f"loading the FMUs; best of {args.repeats} (Newmark: one run).", "",
             "| master | wheels | wall time [s] | real-time factor | speed-up over libcosim + Newmark 1e-6 s |",
             "|---|---|---|---|---|"]
    for (master, scheme), w in walls.items():
        dt = runs[master, scheme].time_step
        lines.append(f"| {master} | {scheme}, {dt:g} s | {w:.2f} | {sim / w:.1f}x | {base / w:.1f}x |")
    ref = runs["libcosim", DEFAULT]
    lines += ["", "Agreement of the masters (the default, hermite 2.5e-5 s): largest difference of any recorded output "
              "(bogie: position, alpha, loads, curvature; each wheel: u_dot, its RMS, squeal frequency, L_WA, "
              "squeal_active) relative to its largest magnitude, and of the clocks:", "",
              "| master | against libcosim | time stamps (max abs. difference) [s] |", "|---|---|---|"]
    for m in ("ecos", "fmpy"):
        b = runs[m, DEFAULT]
        lines.append(f"| {m} | {_worst(ref, b):.3g} | {float(np.max(np.abs(b.time - ref.time))):.3g} |")
    keys = ("onset_position_m", "squeal_frequency_hz", "max_sound_power_level_dba", "squealing_wheel")
    a, n, e = ref.summary(), runs["libcosim", "newmark"].summary(), runs["libcosim", "exponential"].summary()
    lines += ["", "The summary with each scheme (libcosim):", "",
              "| | " + " | ".join(keys) + " |", "|---" * (len(keys) + 1) + "|"]
    for name, s in (("newmark 1e-6 s", n), ("exponential 1e-5 s", e), ("hermite 2.5e-5 s (default)", a)):
        lines.append(f"| {name} | " + " | ".join(f"{s[k]:.6g}" if isinstance(s[k], float) else str(s[k])
                                                 for k in keys) + " |")
    text = "\n".join(lines) + "\n"
    with open(args.out, "w") as fh:
        fh.write(text)
    print(text)


if __name__ == "__main__":
    main()
