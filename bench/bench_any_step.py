"""The cost of a communication step off the time_step grid (issue 30), as ratios in one process.

    python bench/bench_any_step.py [--duration S] [--repeat N] [--out bench/results_any_step.md]

The wheel model through the library's holder of the C core (squeal_model.fmu.cosim.CoSimModel, the
model every FMU runs), case 0L2 with the Hermite hold at time_step 2.5e-5 s, for ``--duration``
simulated seconds, three masters:

- regular: 1 ms steps (40 internal steps each, no rest step: the grid);
- fixed off the grid: 1.01 ms steps (40 steps and a rest of 1e-5 s whose coefficients are
  computed once and kept);
- irregular: random steps uniform in [0.1, 2] ms (a rest of another size every step: its
  coefficients computed every step).

Best of ``--repeat`` runs each; reported as the time per simulated second, the ratios to the
regular master and the extra cost of one irregular step. Target: fixed off the grid within 1.10 of
the grid (one extra internal step in 40). The irregular master pays one computation of the rest's
coefficients per step (the scheme's exact per-mode matrix functions, sq_hermite.c: about 1 us per
mode), reported, with no target: it is the price of a step taken exactly at any size.
"""
from __future__ import annotations

import argparse
import datetime
import platform
import time

import numpy as np

from squeal_model.fmu.cosim import CoSimModel

INPUTS = (0.011, 30 / 3.6, 51e3)


def _steps(kind: str, duration: float) -> np.ndarray:
    if kind == "regular":
        return np.full(int(round(duration / 1e-3)), 1e-3)
    if kind == "off the grid":
        return np.full(int(duration / 1.01e-3), 1.01e-3)
    h = np.random.default_rng(0).uniform(1e-4, 2e-3, int(2 * duration / 1e-4))
    return h[np.cumsum(h) <= duration]


def _run(steps: np.ndarray) -> float:
    m = CoSimModel()
    m.initialize({"initial_condition": "0L2", "scheme": "hermite", "time_step": 2.5e-5}, INPUTS)
    t, t0 = 0.0, time.perf_counter()
    for h in steps:
        m.do_step(t, float(h), *INPUTS)
        t += h
    return (time.perf_counter() - t0) / t


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=2.0)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--out", default=None)
    a = ap.parse_args(argv)
    kinds = ("regular", "off the grid", "irregular")
    steps = {k: _steps(k, a.duration) for k in kinds}
    best = {k: min(_run(steps[k]) for _ in range(a.repeat)) for k in kinds}
    lines = [f"# A communication step off the grid: cost ({datetime.date.today()}, {platform.machine()}, "
             f"best of {a.repeat}, {a.duration:g} s of case 0L2, hermite at 2.5e-5 s)", "",
             "| master | steps | s per simulated s | ratio to the grid | target |", "|---|---|---|---|---|"]
    target = {"regular": "", "off the grid": "<= 1.10", "irregular": "(reported)"}
    for k in kinds:
        lines.append(f"| {k} | {len(steps[k])} | {best[k]:.4f} | {best[k] / best['regular']:.3f} | {target[k]} |")
    per_step = (best["irregular"] - best["regular"] * len(steps["irregular"]) / len(steps["regular"])) \
        * a.duration / len(steps["irregular"])
    lines += ["", f"Extra cost of an irregular step (its rest's coefficients): {1e6 * per_step:.1f} us "
              f"({per_step / (best['regular'] * 2.5e-5):.0f} internal steps of 2.5e-5 s)."]
    text = "\n".join(lines) + "\n"
    print(text)
    if a.out:
        with open(a.out, "w") as fh:
            fh.write(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
