"""Each mode's radiation from its own shape (wheel/radiation.py, the axisymmetric BEM): cost against
the FE solve in this process, convergence with the panel size, and the efficiencies of the generic
and the 920 mm wheels against the family formula; writes bench/results_radiation_bem.md and
docs/img/fig_wheel_radiation.png.

    python bench/bench_radiation_bem.py [--out bench/results_radiation_bem.md]

Target: the BEM of every mode of a wheel (43 modes to 7 kHz) at most three times its FE solve (the
wait that ``wheel`` adds, against the one it has).
"""
from __future__ import annotations

import argparse
import datetime
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "tests"))

from bench_core import machine  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(HERE / "results_radiation_bem.md"))
    args = ap.parse_args(argv)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    import wheel920
    from squeal_model.physics.radiation import ModalRadiation, RadiationParameters
    from squeal_model.wheel.contact_point import wheel_base
    from squeal_model.wheel.generic import generic_profile
    from squeal_model.wheel.modes import wheel_modes
    from squeal_model.wheel.radiation import mode_radiation

    lines = ["# Each mode's radiation from its own shape (axisymmetric BEM)", "", machine(),
             f"Date: {datetime.datetime.now():%Y-%m-%d %H:%M}  ", "Produced by `python bench/bench_radiation_bem.py`.", ""]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    for ax, (label, prof) in zip(axes, (("generic wheel (0.86 m)", generic_profile()),
                                         ("920 mm curved web (tests/wheel920.py)", wheel920.profile()))):
        t0 = time.perf_counter()
        modes = wheel_modes(prof)
        t_fe = time.perf_counter() - t0
        t0 = time.perf_counter()
        rad = mode_radiation(modes)
        t_bem = time.perf_counter() - t0
        base = wheel_base(modes).base
        params = RadiationParameters.for_base(base)
        model = ModalRadiation(base, params)
        sig_f = np.array([model.sigma([f])[0, base.names.index(nm)] for nm, f in zip(rad.names, rad.frequency_hz)])
        lines += [f"## {label}", "",
                  f"FE solve {t_fe:.2f} s; BEM of {len(rad.names)} modes {t_bem:.2f} s: **{t_bem / t_fe:.2f}x** the FE "
                  f"solve ({int(rad.panels.min())}-{int(rad.panels.max())} panels per mode, surface S = {rad.area:.3f} m^2).",
                  ""]
        if label.startswith("generic"):
            pick = ["0L1", "0L2", "0L3", "0L4", "1L2", "0R3", "0L6", "0L8"]
            fine = mode_radiation(modes, which=pick, max_panel=0.01)
            fine2 = mode_radiation(modes, which=pick, max_panel=0.005)
            lines += ["Convergence (panels at most 20, 10 and 5 mm and a sixth of the wavelength):", "",
                      "| mode | f [Hz] | sigma (20 mm) | sigma (10 mm) | sigma (5 mm) |", "|---|---|---|---|---|"]
            for k, nm in enumerate(pick):
                i = rad.names.index(nm)
                lines.append(f"| {nm} | {rad.frequency_hz[i]:.0f} | {rad.efficiency[i]:.4f} | {fine.efficiency[k]:.4f} "
                             f"| {fine2.efficiency[k]:.4f} |")
            lines.append("")
        lines += ["| mode | f [Hz] | sigma, BEM | sigma, family formula | BEM / formula [dB] |", "|---|---|---|---|---|"]
        for i, nm in enumerate(rad.names):
            if rad.radiation_area[i] <= 1e-12 * rad.radiation_area.max():
                lines.append(f"| {nm} | {rad.frequency_hz[i]:.0f} | 0 (no normal motion) | {sig_f[i]:.3f} | - |")
                continue
            lines.append(f"| {nm} | {rad.frequency_hz[i]:.0f} | {rad.efficiency[i]:.3f} | {sig_f[i]:.3f} | "
                         f"{10 * np.log10(rad.efficiency[i] / sig_f[i]):+.1f} |")
        lines.append("")
        ok = rad.radiation_area > 1e-12 * rad.radiation_area.max()
        for fam, mk in (("L", "o"), ("R", "s"), ("C", "^")):
            k = ok & np.array([nm[1:2] == fam or (nm[:1].isdigit() and nm[1] == fam) for nm in rad.names])
            ax.loglog(rad.frequency_hz[k], rad.efficiency[k], mk, ms=4, label=f"BEM, family {fam}")
        ax.loglog(rad.frequency_hz[ok], sig_f[ok], "k+", ms=5, label="family formula at f_i")
        ax.set_title(label, fontsize=9)
        ax.set_xlabel("mode frequency [Hz]")
        ax.grid(True, which="both", lw=0.3)
    axes[0].set_ylabel("radiation efficiency [-]")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    img = HERE.parent / "docs" / "img" / "fig_wheel_radiation.png"
    fig.savefig(img, dpi=110)
    Path(args.out).write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    print(f"wrote {args.out} and {img}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
