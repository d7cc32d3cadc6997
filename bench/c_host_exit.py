"""Exit-time abort of the FMU in a C host: run matrix (results in bench/c_host_exit.md).

    python bench/c_host_exit.py [--runs 20] [--stop 0.5] [--variants stock,...] [--valgrind]

Builds the FMU (squeal_model.fmu.build.build_fmu) into a temporary directory, unpacks it,
compiles tests/c_host/python_host.c, and runs case 0L2 (communication step 1e-4 s) ``--runs``
times for each combination of
  * FMU variant (slave-side measures, applied to copies of the unpacked resources only):
      stock          the FMU as built
      terminate      slave terminate() drops self.model and runs gc.collect()
      lazy_scipy     scipy imported inside the functions of contact.py / stability.py
      no_optimize    lazy_scipy + brentq (bisection) without scipy.optimize: only
                     scipy.special is imported (no scipy._lib._uarray, no HiGHS)
      no_scipy       lazy_scipy + ellipk/ellipe (AGM) and brentq (bisection) without scipy
                     (numerics change in the last bits; exit behaviour only)
  * finalizePythonInterpreter() called by the host after fmi2FreeInstance (1) or not (0)
  * host stdout -> /dev/null or -> a file, with the u_dot lines in a separate file
    ("data=file") or on stdout ("data=stdout").
It counts exit codes (134 / -6 = SIGABRT "free(): corrupted unsorted chunks").
With --valgrind it also counts valgrind's "Invalid read ... finalizePythonInterpreter"
(the actual use-after-free, whether or not it aborts) for each variant, finalize 0/1.
"""
from __future__ import annotations

import argparse
import collections
import os
import re
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import zipfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MODEL = "CurveSquealWheel"

LAZY_CONTACT = [
    (r"^from scipy\.optimize import brentq\n", ""),
    (r"^from scipy\.special import ellipe, ellipk\n", ""),
    (r"(\n    if m < 0\.02:\n        return _series\(m\)\n)", r"\1    from scipy.special import ellipe, ellipk\n"),
    (r"(\n    m = brentq\()", r"\n    from scipy.optimize import brentq\1"),
]
LAZY_STABILITY = [
    (r"^from scipy\.linalg import eig\n", ""),
    (r"^from scipy\.optimize import linear_sum_assignment\n", ""),
    (r"(\n(\s+)lam, vec = eig\(A\))", r"\n\2from scipy.linalg import eig\n\2from scipy.optimize import linear_sum_assignment\1"),
]
NO_SCIPY_CONTACT = '''

def ellipk(m):  # bench variant: AGM, no scipy
    a, b = 1.0, math.sqrt(1.0 - m)
    for _i in range(64):
        a, b = 0.5 * (a + b), math.sqrt(a * b)
        if abs(a - b) <= 4e-16 * a:
            break
    return math.pi / (2.0 * a)


def ellipe(m):  # bench variant: AGM with the c_n sum, no scipy
    a, b, s, p = 1.0, math.sqrt(1.0 - m), 0.5 * m, 0.5
    for _i in range(64):
        c = 0.5 * (a - b)
        a, b = 0.5 * (a + b), math.sqrt(a * b)
        p *= 2.0
        s += p * c * c
        if abs(a - b) <= 4e-16 * a:
            break
    return math.pi / (2.0 * a) * (1.0 - s)


def brentq(f, lo, hi, args=(), **_):  # bench variant: bisection to the last bit, no scipy
    flo = f(lo, *args)
    for _i in range(2000):
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):
            break
        fm = f(mid, *args)
        if (fm < 0) == (flo < 0):
            lo, flo = mid, fm
        else:
            hi = mid
    return 0.5 * (lo + hi)
'''
TERMINATE = '''
    def terminate(self):  # bench variant: release the model and its numpy arrays at fmi2Terminate
        import gc
        self.model = None
        gc.collect()
'''


def patch(path: Path, rules):
    text = path.read_text()
    for pat, rep in rules:
        text, n = re.subn(pat, rep, text, count=1, flags=re.M)
        if n != 1:
            raise SystemExit(f"variant patch failed on {path.name}: {pat!r}")
    path.write_text(text)


def make_variant(stock: Path, name: str, dest: Path) -> Path:
    d = dest / name
    shutil.copytree(stock, d)
    res = d / "resources"
    if name == "terminate":
        slave = res / f"{MODEL}.py"
        text = slave.read_text()
        anchor = "    # -- lifecycle"
        if anchor not in text:
            raise SystemExit("variant patch failed on the slave")
        slave.write_text(text.replace(anchor, TERMINATE.lstrip("\n") + "\n" + anchor, 1))
    if name in ("lazy_scipy", "no_optimize", "no_scipy"):
        patch(res / "squeal_model" / "contact.py", LAZY_CONTACT)
        patch(res / "squeal_model" / "stability.py", LAZY_STABILITY)
    if name == "no_scipy":
        p = res / "squeal_model" / "contact.py"
        text = p.read_text().replace("    from scipy.special import ellipe, ellipk\n", "")
        text = text.replace("    from scipy.optimize import brentq\n", "")
        text = text.replace("\ndef _reduced(", NO_SCIPY_CONTACT + "\n\ndef _reduced(", 1)
        p.write_text(text)
    if name == "no_optimize":
        p = res / "squeal_model" / "contact.py"
        text = p.read_text().replace("    from scipy.optimize import brentq\n", "")
        brent = "\n\ndef brentq(" + NO_SCIPY_CONTACT.split("\ndef brentq(", 1)[1]
        p.write_text(text.replace("\ndef _reduced(", brent + "\n\ndef _reduced(", 1))
    return d


def loaded_modules(unpacked: Path) -> dict:
    """Modules in a Python process after importing the slave and initializing + 10 steps."""
    code = f"""
import sys; sys.path.insert(0, {str(unpacked / 'resources')!r})
import CurveSquealWheel as S
s = S.CurveSquealWheel(instance_name="x", resources={str(unpacked / 'resources')!r}, visible=False)
s.initial_condition = "0L2"; s.setup_experiment(0.0); s.exit_initialization_mode()
assert s._failed is None, s._failed
for k in range(10): assert s.do_step(k * 1e-4, 1e-4)
m = sorted(sys.modules)
print(len(m), sum(x.split('.')[0] == 'scipy' for x in m), sum(x.split('.')[0] == 'numpy' for x in m))
print(' '.join(sorted(x for x in m if x.split('.')[0] == 'scipy' and x.count('.') <= 1)))
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.splitlines()
    total, n_scipy, n_numpy = map(int, out[0].split())
    return {"modules": total, "scipy": n_scipy, "numpy": n_numpy, "scipy_top": out[1] if len(out) > 1 else ""}


def classify(rc: int) -> str:
    return {0: "ok", 134: "abort", -6: "abort", 139: "segv", -11: "segv"}.get(rc, f"rc{rc}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--stop", type=float, default=0.5)
    ap.add_argument("--variants", default="stock,terminate,lazy_scipy,no_optimize,no_scipy")
    ap.add_argument("--data", default="file,stdout", help="where the u_dot lines go: file, stdout or both")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--valgrind", action="store_true")
    ap.add_argument("--keep", help="work directory to keep (default: a temporary one)")
    ap.add_argument("--env", action="append", default=[], metavar="KEY=VALUE",
                    help="extra environment of the host runs (repeatable), e.g. PYTHONMALLOC=malloc")
    ap.add_argument("--cflags", default="-O2", help="host compiler flags (default -O2)")
    a = ap.parse_args()

    import fmpy

    sys.path.insert(0, str(ROOT))
    from squeal_model.fmu.build import build_fmu

    libpython = Path(sysconfig.get_config_var("LIBDIR")) / sysconfig.get_config_var("LDLIBRARY")
    work = Path(a.keep) if a.keep else Path(tempfile.mkdtemp(prefix="c_host_exit_"))
    work.mkdir(parents=True, exist_ok=True)
    fmu = build_fmu(work / "dist", quiet=True, kind="python")  # the pythonfmu FMU (the native one has no Python)
    md = fmpy.read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    stock = work / "stock_src"
    with zipfile.ZipFile(fmu) as z:
        z.extractall(stock)
    exe = work / "host"
    subprocess.run(["gcc", *a.cflags.split(), "-Wall", "-o", str(exe), str(ROOT / "tests/c_host/python_host.c"),
                    f"-I{Path(fmpy.__file__).parent / 'c-code'}", "-ldl", "-lm"], check=True)
    variants = {n: make_variant(stock, n, work / "variants") for n in a.variants.split(",")}

    def cmd(d, out, stop, fin):
        return [str(exe), str(libpython), str(d), MODEL, str(vr["initial_condition"]), str(vr["contact_velocity"]),
                "0L2", "1e-4", repr(stop), str(out), str(fin)]

    print(f"gcc {subprocess.run(['gcc', '-dumpfullversion'], capture_output=True, text=True).stdout.strip()}, "
          f"glibc {os.confstr('CS_GNU_LIBC_VERSION')}, python {sys.version.split()[0]}, {libpython}")
    ref = None
    for name, d in variants.items():
        out = work / f"check_{name}.txt"
        p = subprocess.run(cmd(d, out, a.stop, 1), capture_output=True, text=True)
        if p.returncode != 0:
            raise SystemExit(f"{name}: host failed ({p.returncode}):\n{p.stderr[-3000:]}")
        u = [float(line.split()[1]) for line in out.read_text().splitlines()]
        ref = ref or u
        diff = max(abs(x - y) / max(abs(y), 1e-300) for x, y in zip(u, ref))
        mods = loaded_modules(d)
        print(f"variant {name:11s}: {len(u)} points, max rel diff to {variants and next(iter(variants))} "
              f"{diff:.1e}; modules loaded {mods['modules']} (scipy {mods['scipy']}, numpy {mods['numpy']}) "
              f"scipy top-level: {mods['scipy_top'] or '-'}", flush=True)

    def one(job):
        name, fin, redirect, data, i = job
        tag = f"{name}_{fin}_{redirect}_{data}_{i}"
        datafile = work / "runs" / f"{tag}.dat"
        stdout_file = work / "runs" / f"{tag}.stdout"
        c = cmd(variants[name], "-" if data == "stdout" else datafile, a.stop, fin)
        with open(os.devnull, "w") if redirect == "devnull" else open(stdout_file, "w") as so:
            p = subprocess.run(c, stdout=so, stderr=subprocess.PIPE, env=run_env)
        msg = ""
        if p.returncode != 0:
            lines = [x for x in p.stderr.decode(errors="replace").splitlines() if x and not x.startswith("[")]
            msg = lines[-1] if lines else ""
        return (name, fin, redirect, data), classify(p.returncode), msg

    run_env = dict(os.environ, **dict(e.split("=", 1) for e in a.env))
    (work / "runs").mkdir(exist_ok=True)
    jobs = [(n, f, r, dt, i) for n in variants for f in (0, 1) for r in ("devnull", "file")
            for dt in a.data.split(",") for i in range(a.runs)]
    counts = collections.defaultdict(collections.Counter)
    msgs = collections.defaultdict(set)
    with ThreadPoolExecutor(a.jobs) as ex:
        for key, cls, msg in ex.map(one, jobs):
            counts[key][cls] += 1
            if msg:
                msgs[key].add(msg)
    print(f"\n{a.runs} runs each, stop time {a.stop} s, host {a.cflags}, extra env: {' '.join(a.env) or '-'}\n")
    print("| FMU variant | finalize | stdout | u_dot lines | rc 0 | aborts | other | messages |")
    print("|---|---|---|---|---|---|---|---|")
    for key in sorted(counts, key=lambda k: (list(variants).index(k[0]), k[1], k[2], k[3])):
        c = counts[key]
        other = sum(v for k, v in c.items() if k not in ("ok", "abort"))
        print(f"| {key[0]} | {'yes' if key[1] else 'no'} | {key[2]} | {key[3]} | {c['ok']} | {c['abort']} | "
              f"{other or ''}{' ' + str(dict((k, v) for k, v in c.items() if k not in ('ok', 'abort'))) if other else ''} | "
              f"{'; '.join(sorted(msgs[key]))} |")

    if a.valgrind and shutil.which("valgrind"):
        print("\nvalgrind (PYTHONMALLOC=malloc, stop 0.002 s): 'Invalid read' in finalizePythonInterpreter\n")
        print("| FMU variant | finalize | invalid reads in finalizePythonInterpreter | host rc |")
        print("|---|---|---|---|")
        for name, d in variants.items():
            for fin in (0, 1):
                log = work / f"valgrind_{name}_{fin}.txt"
                p = subprocess.run(["valgrind", f"--log-file={log}", *cmd(d, work / "vg.dat", 0.002, fin)],
                                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                   env=dict(os.environ, PYTHONMALLOC="malloc"))
                text = log.read_text()
                hits = len(re.findall(r"Invalid (?:read|write)[^\n]*\n==\d+==    at [^\n]*finalizePythonInterpreter",
                                      text))
                print(f"| {name} | {'yes' if fin else 'no'} | {hits} | {p.returncode} |", flush=True)
    print(f"\nwork directory: {work}")
    if not a.keep:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
