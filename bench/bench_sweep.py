"""Benchmark: sweep throughput (runs per second) on this machine's cores.

    python bench/bench_sweep.py [--runs 16] [--duration 2.0] [--workers N] [--scheduler tcp://...]

Each run is the paper's full 2 s case (dt = 1e-6 s, 2e6 Newmark steps), analysed and with
its sound power; the study is a velocity-disturbance grid over epsilon. Prints one JSON line
and writes bench/results_sweep.md.
"""
from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np

from squeal_model import IntegrationSettings
from squeal_model.studies.sweep import grid_study, run_study


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=16, help="number of runs (default 16)")
    ap.add_argument("--duration", type=float, default=2.0, help="simulated time per run [s] (default 2)")
    ap.add_argument("--workers", type=int, default=os.cpu_count(), help="local processes (default: all cores)")
    ap.add_argument("--scheduler", help="Dask scheduler address instead of the local pool")
    a = ap.parse_args(argv)
    eps = np.round(np.linspace(0.05, 1.0, a.runs), 6)
    study = grid_study(kinds=("velocity",), epsilons=tuple(eps), settings=IntegrationSettings(duration=a.duration))
    t0 = time.perf_counter()
    table = run_study(study, workers=a.workers, scheduler=a.scheduler)
    wall = time.perf_counter() - t0
    per_run = float(np.mean(table["wall_seconds"]))
    out = {"runs": len(table), "duration_s": a.duration, "workers": a.workers,
           "backend": "dask" if a.scheduler else "process pool", "cores": os.cpu_count(),
           "wall_s": round(wall, 3), "runs_per_s": round(len(table) / wall, 3),
           "mean_run_s": round(per_run, 3), "families": table.family_counts()}
    print(json.dumps(out))
    here = os.path.dirname(os.path.abspath(__file__))
    with open(os.path.join(here, "results_sweep.md"), "w") as fh:
        fh.write(f"# Sweep throughput\n\n{time.strftime('%Y-%m-%d %H:%M')}, {os.cpu_count()} cores: "
                 f"{out['runs']} runs of {a.duration:g} s on {out['workers']} workers ({out['backend']}): "
                 f"**{out['runs_per_s']} runs/s** (wall {out['wall_s']} s, {out['mean_run_s']} s per run "
                 f"in its worker). Families: {out['families']}\n")


if __name__ == "__main__":
    main()
