"""The cost of the FMI wrapper's checks (state masks, null pointers, stop time), as ratios.

    python bench/bench_fmi_calls.py [--baseline OLD/CurveSquealWheel.fmu] [--out bench/results_fmi.md]

Runs the native FMI 2.0 FMU in the C host (tests/c_host/native_host.c, no Python in the loop):
case 0L2 for 0.2 s at time_step 1e-6 s, with communication steps of 1e-6 s (one internal step
per fmi2DoStep + fmi2GetReal: the wrapper's per-call cost is largest), 1e-5 s and 1e-4 s; best
of 3 runs each. Reports ns per internal step, the ratio of the 1e-6 s run to the 1e-4 s run of
the same binary (what the per-call work costs, measured in one process), and, with
``--baseline`` (an FMU built before the change, e.g. main's dist/), the ratio of this build to
it per step size and whether the numbers are bit-identical.
"""
from __future__ import annotations

import argparse
import datetime
import os
import platform
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
STOP, STEPS = 0.2, (1e-6, 1e-5, 1e-4)


def _host(tmp: Path) -> Path:
    import fmpy
    exe = tmp / "native_host"
    subprocess.run(["gcc", "-O2", "-o", str(exe), str(ROOT / "tests/c_host/native_host.c"),
                    f"-I{Path(fmpy.__file__).parent / 'c-code'}", "-ldl", "-lm"], check=True)
    return exe


def _run(exe: Path, fmu: Path, tmp: Path, h: float):
    from fmpy import read_model_description
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    d = tmp / f"u_{fmu.stat().st_ino}"
    if not d.exists():
        with zipfile.ZipFile(fmu) as z:
            z.extractall(d)
    out = tmp / "out.txt"
    p = subprocess.run([str(exe), str(d / "binaries/linux64/CurveSquealWheel.so"), md.guid, repr(h), repr(STOP), str(out),
                        "5", f"{vr['contact_velocity']},{vr['contact_force']}", f"s{vr['initial_condition']}=0L2"],
                       capture_output=True, text=True, check=True)
    best = float(p.stdout.split("best run")[1].split()[0])
    return best, np.loadtxt(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", type=Path, help="an FMU built before the change (FMI 2.0, linux64)")
    ap.add_argument("--out", type=Path, default=ROOT / "bench" / "results_fmi.md")
    args = ap.parse_args(argv)
    sys.path.insert(0, str(ROOT))
    from squeal_model.fmu.build import build_all
    with tempfile.TemporaryDirectory() as t:
        tmp = Path(t)
        fmu = build_all(tmp / "new", quiet=True, kinds=("fmi2",), platforms=["linux64"])["fmi2"]
        exe = _host(tmp)
        rows, same = [], {}
        for h in STEPS:
            new = old = float("inf")
            for _ in range(3):   # interleaved, so a drift of the machine's load hits both alike
                t, a = _run(exe, fmu, tmp, h)
                new = min(new, t)
                if args.baseline:
                    t, b = _run(exe, args.baseline, tmp, h)
                    old = min(old, t)
                    same[h] = bool(np.array_equal(a, b))
            rows.append([h, new] + ([old] if args.baseline else []))
    n = STOP / 1e-6
    lines = ["# The FMI wrapper's checks: cost per call", "",
             f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, {platform.platform()}, "
             f"Python {platform.python_version()}  ",
             f"Date: {datetime.datetime.now():%Y-%m-%d %H:%M}", "",
             "`bench/bench_fmi_calls.py`: the native FMI 2.0 FMU in the C host (`tests/c_host/native_host.c`), case "
             f"0L2, {STOP} s at time_step 1e-6 s ({n:.0f} internal steps), one fmi2DoStep and one fmi2GetReal (two "
             "outputs) per communication step, best of 3 x 5 runs, interleaved with the baseline's.", ""]
    head = "| communication step [s] | this build [ns/step] | ratio to its 1e-4 s run |"
    sep = "|---|---|---|"
    if args.baseline:
        head += " baseline [ns/step] | this / baseline | bit-identical |"
        sep += "---|---|---|"
    lines += [head, sep]
    ref = rows[-1][1]
    for row in rows:
        cells = [f"{row[0]:g}", f"{row[1] / n * 1e9:.1f}", f"{row[1] / ref:.3f}"]
        if args.baseline:
            cells += [f"{row[2] / n * 1e9:.1f}", f"**{row[1] / row[2]:.3f}**", str(same[row[0]])]
        lines.append("| " + " | ".join(cells) + " |")
    if args.baseline:
        lines += ["", f"Baseline: `{args.baseline}` (built before the state machine and the plain-C glue)."]
    text = "\n".join(lines) + "\n"
    args.out.write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
