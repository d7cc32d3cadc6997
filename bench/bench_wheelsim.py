"""simulate on the wheel model (issue 19): the speed of simulate("0L2") at the default settings
(Newmark, dt = 1e-6 s, 2 s) before and after, in one run of this script.

    python bench/bench_wheelsim.py [--before REV] [--rounds 7] [--out bench/results_wheelsim.md]

The revision before (default: the merge base of HEAD and main, the library without this change)
is checked out into a temporary git worktree and installed (pip, no dependencies) into a
temporary folder of its own; then one
child process per revision runs simulate("0L2") alternately, round after round (A B A B ...), so
both see the same machine load. Reported: the medians of integration_seconds (the steps alone)
and of the whole call (set-up, steps and packing), and their ratios after / before; a Stepper's
set-up and its advance(1) per call; the results are compared bit for bit (contact velocity and
force; the Stepper's contact velocity after 20 000 single steps).
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

CHILD = r"""
import hashlib, json, sys, time
import numpy as np
import squeal_model
from squeal_model import simulate
assert squeal_model.__file__.startswith(sys.argv[1]), squeal_model.__file__
simulate("0L2", settings=squeal_model.IntegrationSettings(duration=0.01))   # warm-up
for line in sys.stdin:
    t0 = time.perf_counter()
    r = simulate("0L2")
    wall = time.perf_counter() - t0
    h = hashlib.sha256(np.ascontiguousarray(r.ud).tobytes() + np.ascontiguousarray(r.F).tobytes()).hexdigest()
    # Stepper: per-call cost of advance(1) (the shooting's zero-crossing search) and of a set-up
    from squeal_model import Stepper, default_base, ModelParameters, initial_state
    b, p = default_base(), ModelParameters()
    op = p.operating
    inp = (op.angle_of_attack, op.speed, op.normal_load)
    t0 = time.perf_counter()
    for _ in range(20):
        st = Stepper(b, p, 1e-6)
    setup = (time.perf_counter() - t0) / 20
    q0, v0 = initial_state("0L2", b, p)
    st.reset(st.q_ref + q0, v0, *inp)
    t0 = time.perf_counter()
    for _ in range(20000):
        st.advance(1, *inp)
    call = (time.perf_counter() - t0) / 20000
    print(json.dumps({"integration": r.integration_seconds, "wall": wall, "hash": h, "stepper_setup": setup,
                      "stepper_call": call, "stepper_w": st.contact_velocity}), flush=True)
"""


def _git(*args, cwd=ROOT) -> str:
    return subprocess.run(["git", *args], cwd=cwd, check=True, capture_output=True, text=True).stdout.strip()


def _child(tree: str):
    env = dict(os.environ, PYTHONPATH=tree)
    return subprocess.Popen([sys.executable, "-c", CHILD, os.path.join(tree, "squeal_model")],
                            cwd=tempfile.gettempdir(), env=env, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)


def _run(p) -> dict:
    p.stdin.write("go\n")
    p.stdin.flush()
    return json.loads(p.stdout.readline())


def _cpu() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", default=None, help="revision before (default: merge base of HEAD and main)")
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--out", default=os.path.join(HERE, "results_wheelsim.md"))
    args = ap.parse_args(argv)
    before = args.before or _git("merge-base", "HEAD", "main")
    after_rev = _git("rev-parse", "--short", "HEAD")
    before_short = _git("rev-parse", "--short", before)
    with tempfile.TemporaryDirectory() as tmp:
        src, tree = os.path.join(tmp, "src"), os.path.join(tmp, "before")
        _git("worktree", "add", "--detach", src, before)
        try:   # an ordinary (non-editable) install of the revision before into its own folder
            subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target", tree, src],
                           check=True, capture_output=True)
            kids = {"before": _child(tree), "after": _child(ROOT)}
            out = {"before": [], "after": []}
            for _ in range(args.rounds):
                for k in ("before", "after"):
                    out[k].append(_run(kids[k]))
            for p in kids.values():
                p.stdin.close()
                p.wait()
        finally:
            _git("worktree", "remove", "--force", src)
    med = {k: {m: statistics.median(r[m] for r in v) for m in ("integration", "wall", "stepper_setup", "stepper_call")}
           for k, v in out.items()}
    same = {(r["hash"], r["stepper_w"]) for v in out.values() for r in v}
    lines = [
        "# simulate on the wheel model: speed before and after (issue 19)", "",
        f"Machine: {_cpu()}, {os.cpu_count()} cores, {platform.system()} {platform.release()}, "
        f"Python {platform.python_version()}  ",
        f"Date: {time.strftime('%Y-%m-%d %H:%M', time.gmtime())} UTC  ",
        f"Produced by `python bench/bench_wheelsim.py` ({args.rounds} rounds, before = {before_short} "
        f"(simulate on the Python set-up and the bare kernel loop), after = {after_rev} (simulate on the core's "
        "wheel model)), alternating child processes.", "",
        'simulate("0L2") at the defaults (Newmark, dt = 1e-6 s, 2 s, 200 001 samples); medians:', "",
        "| | integration_seconds [s] | whole call [s] |", "|---|---|---|",
        f"| before | {med['before']['integration']:.4f} | {med['before']['wall']:.4f} |",
        f"| after | {med['after']['integration']:.4f} | {med['after']['wall']:.4f} |",
        f"| ratio after / before | {med['after']['integration'] / med['before']['integration']:.3f} | "
        f"{med['after']['wall'] / med['before']['wall']:.3f} |", "",
        "Stepper (the shooting's and the orbit study's stepper; after: on the wheel model), medians:", "",
        "| | set-up [ms] | advance(1) [us per call] |", "|---|---|---|",
        f"| before | {med['before']['stepper_setup'] * 1e3:.3f} | {med['before']['stepper_call'] * 1e6:.2f} |",
        f"| after | {med['after']['stepper_setup'] * 1e3:.3f} | {med['after']['stepper_call'] * 1e6:.2f} |", "",
        "Every round, per revision (integration_seconds, whole call) [s]:", "",
        "| round | before | after |", "|---|---|---|"]
    for i, (a, b) in enumerate(zip(out["before"], out["after"])):
        lines.append(f"| {i + 1} | {a['integration']:.4f}, {a['wall']:.4f} | {b['integration']:.4f}, {b['wall']:.4f} |")
    lines += ["", "Results bit-identical before and after (SHA-256 of the contact velocity and force of simulate, the "
              "contact velocity after the Stepper's 20 000 steps): "
              + ("yes" if len(same) == 1 else f"NO ({len(same)} different hashes)"), ""]
    with open(args.out, "w") as f:
        f.write("\n".join(lines))
    print("\n".join(lines))
    return 0 if len(same) == 1 else 1


if __name__ == "__main__":
    sys.exit(main())
