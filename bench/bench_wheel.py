"""Speed and mesh convergence of the axisymmetric FE wheel; writes bench/results_wheel.md.

    python bench/bench_wheel.py [--out bench/results_wheel.md] [--no-ccx]

1. The target: the generic wheel's modes, harmonics 0 ... 10 up to 7 kHz, with the default
   mesh (element size 1/60 of the section), wall time of ``wheel_modes`` (mesh, assembly,
   11 factorizations and eigen-solutions, classification), best of 3; the number of elements.
2. Convergence: the first 30 modes (cos members, in frequency) of the default mesh against
   meshes with 1/2 and 1/3 of the element size (about 4x and 9x the elements), matched by
   harmonic and rank within the harmonic: the largest relative difference (target: 0.5 %),
   the observed order from the three, and the default mesh's error estimated by Richardson
   extrapolation with that order.
3. Ratio, in this process: the same solve with BLAS free to use its threads (numpy's default)
   against the single-threaded BLAS ``wheel_modes`` uses: why it limits them.
4. The larger CalculiX comparison (a free ring as in tests/test_wheel_ccx.py, 4 x 4 x 48 and
   8 x 4 x 64 C3D20 hexahedra): first 20 elastic modes, largest relative difference.
"""
from __future__ import annotations

import argparse
import datetime
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "tests"))

from bench_core import machine  # noqa: E402


def _key(m):
    """(harmonic, rank within the harmonic) of each mode."""
    keys, seen = [], {}
    for n in m.harmonic:
        seen[int(n)] = seen.get(int(n), -1) + 1
        keys.append((int(n), seen[int(n)]))
    return keys


def _first30(m):
    return dict(list(zip(_key(m), m.frequency_hz))[:30])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(HERE / "results_wheel.md"))
    ap.add_argument("--no-ccx", action="store_true")
    args = ap.parse_args(argv)
    from squeal_model.wheel import FESettings, generic_profile, wheel_modes
    from squeal_model.wheel.modes import default_element_size

    prof = generic_profile()
    h = default_element_size(prof)
    times, m = [], None
    for _ in range(3):
        t = time.perf_counter()
        m = wheel_modes(prof, settings=FESettings(max_harmonic=10, fmax=7000.0))
        times.append(time.perf_counter() - t)
    t_best = min(times)
    lines = ["# The axisymmetric FE wheel: speed and convergence", "",
             f"Machine: {machine()}  ", f"Date: {datetime.datetime.now():%Y-%m-%d %H:%M}  ",
             "Produced by `python bench/bench_wheel.py`.  ",
             f"Load average at the start (the machine is shared): {os.getloadavg()[0]:.1f}", "",
             "## Speed (target: harmonics 0 ... 10, modes to 7 kHz, at most 10 s)", "",
             f"Generic wheel, default mesh (element size {h * 1e3:.2f} mm): {m.n_elements} quadratic triangles, "
             f"{m.n_dofs} DOFs, {m.n_modes} modes (cos members; {int(m.multiplicity.sum())} counting pairs) up to "
             f"7 kHz in **{t_best:.2f} s** (best of 3: {', '.join(f'{x:.2f}' for x in times)} s).", ""]
    # convergence
    ref = {}
    rows = []
    fine = []
    for k in (2, 3):
        mk = wheel_modes(prof, settings=FESettings(max_harmonic=10, fmax=7500.0, element_size=h / k))
        fine.append((k, mk))
    base30 = _first30(m)
    lines += ["## Mesh convergence of the first 30 modes (target 0.5 %)", "",
              "| mesh | elements | largest relative difference to the h/3 mesh | to the h/2 mesh |", "|---|---|---|---|"]
    f3 = dict(zip(_key(fine[1][1]), fine[1][1].frequency_hz))
    f2 = dict(zip(_key(fine[0][1]), fine[0][1].frequency_hz))
    keys = list(base30)
    fh, fh2, fh3 = (np.array([d[k] for k in keys]) for d in (base30, f2, f3))
    lines.append(f"| default h | {m.n_elements} | {np.abs(fh / fh3 - 1).max() * 100:.3f} % | "
                 f"{np.abs(fh / fh2 - 1).max() * 100:.3f} % |")
    lines.append(f"| h/2 | {fine[0][1].n_elements} | {np.abs(fh2 / fh3 - 1).max() * 100:.3f} % | - |")
    lines.append(f"| h/3 | {fine[1][1].n_elements} | - | - |")
    # observed order p from h, h/2, h/3: (f_h - f_h2) / (f_h2 - f_h3) = (1 - 2^-p) / (2^-p - 3^-p)
    from scipy.optimize import brentq
    ratio = np.median(np.abs(fh - fh2) / np.maximum(np.abs(fh2 - fh3), 1e-300))
    p = brentq(lambda q: (1 - 2 ** -q) / (2 ** -q - 3 ** -q) - ratio, 0.5, 12)
    f_inf = fh3 + (fh3 - fh2) / ((3 / 2) ** p - 1)
    err = np.abs(fh / f_inf - 1)
    lines += ["", f"Observed order (median over the 30 modes): {p:.2f}. Error of the default mesh against the "
              f"Richardson extrapolation: largest {err.max() * 100:.3f} %, median {np.median(err) * 100:.3f} %.", "",
              "The order is about 1, not the quadratic element's 4: the section's re-entrant corners and the clamped bore's ends are stress singularities (rho^-0.46 at a 270 deg corner); the mesh is graded there, which lowers the error (0.6 % without the grading) but not the asymptotic order.", ""]
    # thread ratio
    import threadpoolctl
    from squeal_model.wheel import modes as modes_mod
    real = threadpoolctl.threadpool_limits
    t1 = t_best
    try:
        class _NoLimit:
            def __init__(self, *a, **k):
                pass

            def __enter__(self):
                return self

            def __exit__(self, *a):
                return False
        threadpoolctl.threadpool_limits = _NoLimit
        t = time.perf_counter()
        wheel_modes(prof, settings=FESettings(max_harmonic=10, fmax=7000.0))
        t_threads = time.perf_counter() - t
    finally:
        threadpoolctl.threadpool_limits = real
    lines += ["## BLAS threads", "",
              f"The same computation with BLAS at numpy's default threads: {t_threads:.2f} s, "
              f"{t_threads / t1:.2f}x the single-threaded {t1:.2f} s.", ""]
    # ccx
    if not args.no_ccx:
        import shutil
        from ccx_ring import run_ccx, write_ring_inp
        from squeal_model.wheel import Profile, WheelMaterial
        from squeal_model.wheel.mesh import mesh_rectangle
        ccx = shutil.which("ccx")
        if ccx:
            lines += ["## CalculiX, free ring r 0.1-0.2 m, z +-0.03 m (first 20 elastic modes)", "",
                      "| C3D20 mesh (r x z x theta) | nodes | ccx time [s] | largest relative difference |",
                      "|---|---|---|---|"]
            ax = wheel_modes(Profile([0.1, 0.2, 0.2, 0.1], [-0.03, -0.03, 0.03, 0.03]), WheelMaterial(),
                             FESettings(bore="free", max_harmonic=12, fmax=9000.0),
                             mesh=mesh_rectangle(0.1, 0.2, -0.03, 0.03, 16, 8))
            f2x = np.sort(np.repeat(ax.frequency_hz, ax.multiplicity))
            for nr, nz, nt in ((4, 2, 48), (4, 4, 48), (8, 4, 64)):
                with tempfile.TemporaryDirectory() as d:
                    nn, _ = write_ring_inp(Path(d) / "ring.inp", 0.1, 0.2, -0.03, 0.03, nr, nz, nt, 2.1e11, 0.3,
                                           7800.0, 30, clamped=False)
                    t = time.perf_counter()
                    f3 = run_ccx(ccx, d)
                    tc = time.perf_counter() - t
                e3, e2 = f3[f3 >= 1][:20], f2x[f2x >= 1][:20]
                lines.append(f"| {nr} x {nz} x {nt} | {nn} | {tc:.1f} | {np.abs(e3 / e2 - 1).max() * 100:.3f} % |")
            lines.append("")
    Path(args.out).write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
