"""Speed of the wheel FMU's monitor (issue 20: at most 10 % of a step's time at 1 ms); writes
bench/results_monitor.md.

    python bench/bench_monitor.py [--quick] [--baseline REV]

Measured in one run, as ratios against baselines measured alongside (interleaved repeats, best of
the repeats):

1. the FFT: the power spectrum of the monitor's 1000-sample window (and of other lengths) through
   sq_fft_power of this checkout's core against the one of ``--baseline`` (default c84b0ee, the
   revision before the monitor work, read with ``git show``), both compiled alike
   (bench/fft_driver.c), and whether the two spectra are equal bit for bit;
2. the monitor's share of a wheel's time at 1 ms communication (bench_speed.bench_monitor, the
   figure of bench/results_speed.md section 4): the C host's run with the refresh every 10 ms
   against every 1 s, for a master that reads the monitor outputs after every step and one that
   reads the contact outputs only, and the ring of block means in the step loop.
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

BASELINE = "c84b0ee"
LENGTHS = (1000, 500, 1024, 2000)   # the default window; half of it; a power of 2; a 0.1 s window


def _build(src_dir, exe):
    srcs = [os.path.join(src_dir, f) for f in ("sq_fft.c", "sq_detmath.c") if os.path.exists(os.path.join(src_dir, f))]
    subprocess.run(["gcc", "-std=gnu11", "-O3", "-fno-math-errno", "-ffp-contract=off", f"-I{src_dir}", "-o", exe,
                    os.path.join(HERE, "fft_driver.c"), *srcs, "-lm"],
                   check=True, capture_output=True, text=True)


def bench_fft(repeats, baseline, calls=4000):
    """{n: (baseline us, today us, bit-identical)} of the power spectrum."""
    with tempfile.TemporaryDirectory() as d:
        old_dir = os.path.join(d, "old")
        os.makedirs(old_dir)
        for f in ("sq_fft.c", "sq_fft.h"):
            text = subprocess.run(["git", "-C", ROOT, "show", f"{baseline}:squeal_model/core/common/{f}"], check=True,
                                  capture_output=True, text=True).stdout
            with open(os.path.join(old_dir, f), "w") as fh:
                fh.write(text)
        exes = {"old": os.path.join(d, "fft_old"), "new": os.path.join(d, "fft_new")}
        _build(old_dir, exes["old"])
        _build(os.path.join(ROOT, "squeal_model", "core", "common"), exes["new"])
        res = {}
        for n in LENGTHS:
            best = {"old": [], "new": []}
            for _ in range(repeats):
                for k, exe in exes.items():
                    o = subprocess.run([exe, str(n), str(calls * 1000 // n), "3", os.path.join(d, f"{k}.bin")],
                                       capture_output=True, text=True, check=True).stdout.split()
                    best[k].append(float(o[0]))
            a, b = (np.fromfile(os.path.join(d, f"{k}.bin")) for k in ("old", "new"))
            same = "yes" if a.tobytes() == b.tobytes() else f"{float(np.max(np.abs(a - b)) / np.max(np.abs(a))):.1e}"
            res[n] = (min(best["old"]), min(best["new"]), same)
    return res


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--baseline", default=BASELINE, help="git revision of the earlier FFT (default %(default)s)")
    ap.add_argument("--out", default=os.path.join(HERE, "results_monitor.md"))
    args = ap.parse_args(argv)
    reps = 2 if args.quick else 5
    import bench_speed
    from squeal_model.fmu.build import build_all
    lines = ["# Speed of the wheel FMU's monitor", "", f"Machine: {machine()}  ",
             f"Date: {time.strftime('%Y-%m-%d %H:%M')}  ",
             f"Produced by `python bench/bench_monitor.py{' --quick' if args.quick else ''}`; load average at the "
             f"start: {', '.join(f'{x:.1f}' for x in os.getloadavg())} (2 cores shared with other work: read the "
             f"ratios).", ""]
    fft = bench_fft(reps, args.baseline)
    lines += [f"## 1. The FFT: power spectrum of a real signal (sq_fft_power), best of the repeats", "",
              f"| n | {args.baseline} [us] | today [us] | ratio | spectra bit-identical (else the largest difference, "
              "relative to the largest line) |", "|---|---|---|---|---|"]
    lines += [f"| {n} | {a:.2f} | {b:.2f} | {b / a:.2f} | {same} |" for n, (a, b, same) in fft.items()]
    lines += ["", "(The twiddles come from the core's own cosine since sq_detmath.c, the same bits on every platform: "
              "the spectra moved by about one unit of the last place; docs/monitor.md.)"]
    fmu = str(build_all(tempfile.mkdtemp(prefix="bench_monitor_build_"), quiet=True, kinds=("fmi2",),
                        platforms=["linux64"])["fmi2"])
    mon, share = bench_speed.bench_monitor(fmu, reps)
    refreshes = 2.0 / 0.01
    lines += ["", "## 2. The monitor at 1 ms communication (one wheel, 0L2, 2 s, C host, best of the repeats)", ""]
    lines += bench_speed.monitor_lines(mon, share)
    per = {m: share[m] * (mon[f"C host, master {bench_speed.MASTERS[m][0]}, refresh every 10 ms (default)"]
                          - mon[f"C host, master {bench_speed.MASTERS[m][0]}, load, set-up and one step"])
           / (refreshes - 2) for m in bench_speed.MASTERS}
    lines += ["", f"Per refresh: {1e6 * per['monitor']:.2f} us when the monitor outputs are read, "
              f"{1e6 * per['contact']:.2f} us when they are not (a communication step of 1 ms takes "
              f"{1e6 * (mon['C host, master ' + bench_speed.MASTERS['contact'][0] + ', refresh every 1 s'] - mon['C host, master ' + bench_speed.MASTERS['contact'][0] + ', load, set-up and one step']) / 1999:.2f} us "
              f"without refreshes)."]
    text = "\n".join(lines) + "\n"
    with open(args.out, "w") as fh:
        fh.write(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
