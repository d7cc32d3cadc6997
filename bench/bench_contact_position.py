"""Cost of a moving contact point and of the C modal-base reader; writes
bench/results_contact_position.md.

    python bench/bench_contact_position.py [--repeats 3] [--out bench/results_contact_position.md]

1. The core's wheel model (``squeal_model.fmu.cosim.CoSimModel``, what every FMU runs), case
   V_0.1 for 0.2 s on a 37-mode base with a 5-position phi table, communication step 1e-4 s,
   Newmark at 1e-6 s, the exponential scheme at 1e-5 s and the Hermite hold at 2.5e-5 s (the FMUs' default): the contact position held
   constant against a ramp that moves it at every communication step (each move: phi
   interpolated, the phi-dependent coefficients rescaled, w, u and F recomputed,
   ``sq_loop_move_contact``; the sound-power weights at the next monitor update). Ratio ramp /
   constant, best of ``--repeats``, in this process; and the ramp with the monitor updated once
   a second, which leaves the move alone. The master reads the contact outputs only, so the
   sound-power weights are never needed (the monitor's spectrum is taken on demand).
2. The same at 1-ms communication steps over 1 s with the Hermite hold, the master reading the
   A-weighted sound power level after every step: a move makes the next spectrum recompute the
   line weights at the new phi (from the line table of a moving contact point: three sums over
   the modes per line; sq_monitor.c).
3. Reading a 2000-mode base with a 64-position table: the core's reader
   (``ModalBase.from_csv``, C) against the slow Python reference (tests/naive_modal.py).
"""
from __future__ import annotations

import argparse
import datetime
import os
import platform
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tests"))

from naive_modal import read_csv_text  # noqa: E402
from test_phi_table import table_base  # noqa: E402

from squeal_model import ModalBase  # noqa: E402
from squeal_model.fmu.cosim import CoSimModel  # noqa: E402

INPUTS = (0.011, 30 / 3.6, 51e3)


def run(path, scheme, dt, moving, h=1e-4, duration=0.2, update=0.01, read=False):
    m = CoSimModel()
    m.initialize({"initial_condition": "V_0.1", "modal_base_file": path, "scheme": scheme, "time_step": dt,
                  "contact_position": -0.025, "monitor_update_interval": update}, INPUTS)
    n = int(round(duration / h))
    t0 = time.perf_counter()
    for k in range(n):
        y = -0.025 + 0.05 * k / n if moving else None
        m.do_step(k * h, h, *INPUTS, contact_position=y)
        if read:
            m.get("sound_power_level_a")
    return time.perf_counter() - t0


def best(f, repeats):
    return min(f() for _ in range(repeats))


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--out", default=os.path.join(HERE, "results_contact_position.md"))
    a = ap.parse_args(argv)
    tmp = tempfile.mkdtemp()
    path = os.path.join(tmp, "table.csv")
    table_base().to_csv(path)
    rows = []
    for scheme, dt in (("newmark", 1e-6), ("exponential", 1e-5), ("hermite", 2.5e-5)):
        const = best(lambda: run(path, scheme, dt, False), a.repeats)
        ramp = best(lambda: run(path, scheme, dt, True), a.repeats)
        const_rare = best(lambda: run(path, scheme, dt, False, update=1.0), a.repeats)
        rare = best(lambda: run(path, scheme, dt, True, update=1.0), a.repeats)
        rows.append((scheme, dt, const, ramp, const_rare, rare))
    read = {(mv, rd): best(lambda: run(path, "hermite", 2.5e-5, mv, h=1e-3, duration=1.0, read=rd), a.repeats)
            for mv in (False, True) for rd in (False, True)}
    # a big file
    rng = np.random.default_rng(0)
    n, npos = 2000, 64
    pos = np.round(np.linspace(-0.03, 0.03, npos), 6)
    big = ModalBase(numbers=np.arange(1, n + 1), names=[f"m{i}" for i in range(n)],
                    frequency_hz=np.sort(rng.uniform(10, 6000, n)), damping_ratio=np.full(n, 1e-3),
                    modal_mass=np.ones(n), phi=rng.normal(0, 0.05, n), phi_table_positions=pos,
                    phi_table=rng.normal(0, 0.05, (n, npos)))
    bpath = os.path.join(tmp, "big.csv")
    big.to_csv(bpath)
    size = os.path.getsize(bpath)
    c_read = best(lambda: _time(lambda: ModalBase.from_csv(bpath)), a.repeats)
    text = open(bpath).read()
    py_read = best(lambda: _time(lambda: read_csv_text(text)), a.repeats)
    lines = [f"# Moving contact point and the C modal-base reader ({datetime.date.today().isoformat()})", "",
             f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, Python "
             f"{platform.python_version()}; `python bench/bench_contact_position.py` (best of {a.repeats}, "
             "ratios measured in one process).", "",
             "## 1. Contact position moved at every communication step (1e-4 s), case V_0.1, 0.2 s, 37 modes", "",
             "| scheme | dt [s] | monitor update [s] | constant position [s] | moved every step [s] | ratio |",
             "|---|---|---|---|---|---|"]
    for s_, dt, c, r, cq, q in rows:
        lines += [f"| {s_} | {dt:g} | 0.01 | {c:.3f} | {r:.3f} | {r / c:.2f} |",
                  f"| {s_} | {dt:g} | 1 | {cq:.3f} | {q:.3f} | {q / cq:.2f} |"]
    lines += ["", "The master reads the contact outputs only: the sound-power line weights (which depend on phi) are "
              "never recomputed, with either monitor update interval; the ratio is the move itself (phi interpolated, "
              "the coefficients rescaled and packed, w, u and F)."]
    lines += ["", "## 2. The A-weighted sound power level read after every step, 1-ms communication, V_0.1, 1 s, "
              "hermite 2.5e-5 s", "",
              "| master reads | constant position [s] | moved every step [s] | ratio |", "|---|---|---|---|"]
    for rd, label in ((False, "the contact outputs only"), (True, "also `sound_power_level_a`")):
        lines.append(f"| {label} | {read[(False, rd)]:.4f} | {read[(True, rd)]:.4f} | "
                     f"{read[(True, rd)] / read[(False, rd)]:.2f} |")
    lines += ["", "With the sound power read, every monitor update (10 ms) after a move recomputes the 501 lines' "
              "weights at the new phi from the line table (three sums over the 37 modes per line, about 20 us; "
              "before the table held the receptance terms, about 70 us with two divisions per mode and line)."]
    lines += ["", f"## 3. Reading a {n}-mode base with a {npos}-position phi table ({size / 1e6:.1f} MB)", "",
              "| reader | seconds | ratio |", "|---|---|---|",
              f"| core's C reader (`ModalBase.from_csv`, all checks) | {c_read:.3f} | 1 |",
              f"| Python reference (tests/naive_modal.py, parsing only) | {py_read:.3f} | {py_read / c_read:.1f} |",
              ""]
    with open(a.out, "w") as fh:
        fh.write("\n".join(lines))
    print("\n".join(lines))


def _time(f):
    t0 = time.perf_counter()
    f()
    return time.perf_counter() - t0


if __name__ == "__main__":
    main()
