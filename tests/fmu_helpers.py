"""Shared helpers of the FMU tests: the FMUs built once per test process, the pythonfmu slave
class loaded from the built FMU's resources (called in-process), fmpy runs."""
import importlib.util
import os
import sys
import zipfile
from pathlib import Path

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
_BUILT = {}


def fmu_settings(**kw):
    """IntegrationSettings of the wheel FMU's start values (``scheme``, ``time_step``): the library
    run an FMU run at default parameters must equal bit for bit."""
    from squeal_model import IntegrationSettings
    from squeal_model.variables import WHEEL
    return IntegrationSettings(scheme=WHEEL.var("scheme").start, dt=WHEEL.var("time_step").start, **kw)


def built_fmus() -> dict:
    """{kind: path} of the three FMUs (fmi2, fmi3, python), built once per process.
    SQUEAL_TEST_FMU_CFLAGS (e.g. "-fsanitize=address -g") adds compiler flags to their linux64
    binaries, to run the in-process FMU tests under a sanitizer (with its runtime preloaded)."""
    if not _BUILT:
        import os
        from squeal_model.fmu.build import build_all
        from squeal_model.scratch import scratch_dir
        d = scratch_dir("squeal_test_fmus_")   # removed when the session ends (conftest)
        _BUILT.update(build_all(d, quiet=True, cflags=os.environ.get("SQUEAL_TEST_FMU_CFLAGS", "").split()))
    return dict(_BUILT)


def unpack(fmu, dest=None) -> Path:
    from squeal_model.scratch import scratch_dir
    dest = Path(dest or scratch_dir("squeal_unpacked_"))
    with zipfile.ZipFile(fmu) as z:
        z.extractall(dest)
    return dest


_SLAVE = {}


def slave_class():
    """(class, resources folder) of the pythonfmu slave inside the built python FMU."""
    if not _SLAVE:
        res = unpack(built_fmus()["python"]) / "resources"
        module = (res / "slavemodule.txt").read_text().strip()
        sys.path.insert(0, str(res))  # its embedded pythonfmu package
        spec = importlib.util.spec_from_file_location(module, res / f"{module}.py")
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        _SLAVE.update(cls=mod.CurveSquealWheel, resources=str(res))
    return _SLAVE["cls"], _SLAVE["resources"]


def make_slave(**params):
    """An in-process slave, initialized with ``params`` (names of FMU variables)."""
    cls, res = slave_class()
    s = cls(instance_name="test", resources=res)
    s.logs = []
    s.log = lambda msg, status=None, category=None, debug=False: s.logs.append((status, msg))
    for k, v in params.items():
        var = next(x for x in s.vars.values() if x.name == k)
        var.setter(v)
    s.setup_experiment(0.0)
    s.enter_initialization_mode()
    s.exit_initialization_mode()
    return s


def value(s, name):
    """Read a variable the way a master does: through its registered getter."""
    return next(v for v in s.vars.values() if v.name == name).getter()


def set_value(s, name, x):
    next(v for v in s.vars.values() if v.name == name).setter(x)


def step_slave(s, n, h, t0=0.0, record="contact_velocity"):
    out = []
    t = t0
    for _ in range(n):
        ok = s.do_step(t, h)
        if not ok:
            break
        t += h
        out.append(value(s, record))
    return np.array(out)


def fmpy_messages(captured: str) -> list:
    """(status, message) of the lines fmpy's default FMI 2.0 logger printed ("[ERROR] ...").

    The tests read fmpy's own printout instead of passing ``logger=`` to simulate_fmu: fmpy
    keeps the last custom FMI 2.0 logger in a process-wide proxy, and once that run's callback
    object is freed, any later FMU that logs through the proxy calls freed memory (an fmpy
    limitation; see the README)."""
    levels = {"OK": 0, "WARNING": 1, "DISCARD": 2, "ERROR": 3, "FATAL": 4}
    out = []
    for line in captured.splitlines():
        for name, st in levels.items():
            if line.startswith(f"[{name}] "):
                out.append((st, line[len(name) + 3:]))
                break
        else:
            if out:  # a message of several lines
                out[-1] = (out[-1][0], out[-1][1] + "\n" + line)
    return out


def initialized_slave(unpacked, md, start: dict, name: str = "s"):
    """(FMU2Slave, {name: value reference}) of an unpacked FMI 2.0 FMU, its start values set
    (Strings, Booleans and Reals) and initialization done, as a minimal fmpy master does."""
    from fmpy.fmi2 import FMU2Slave
    s = FMU2Slave(guid=md.guid, unzipDirectory=str(unpacked), modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName=name)
    s.instantiate(loggingOn=True)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    for k, v in start.items():
        (s.setString if isinstance(v, str) else s.setBoolean if isinstance(v, bool) else s.setReal)([vr[k]], [v])
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    return s, vr


def finalize_loaded_pythonfmu() -> list:
    """Call pythonfmu's exported finalizePythonInterpreter() once for every pythonfmu FMU
    binary this process has loaded (found in /proc/self/maps, Linux), as docs/c_hosts.md tells
    a master to: without it, pythonfmu 0.7's library destructor writes into memory its own
    static destructor freed at exit (valgrind: an invalid access in finalizePythonInterpreter
    from _dl_fini), which now and then corrupts the heap and aborts the process after its work
    ("corrupted double-linked list", rc 134). Returns the binaries finalized."""
    import ctypes
    done = []
    try:
        with open("/proc/self/maps") as fh:
            paths = {ln.split()[-1] for ln in fh if ln.rstrip().endswith(".so") and "/binaries/" in ln}
    except OSError:
        return done
    for path in sorted(paths):
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        if hasattr(lib, "finalizePythonInterpreter"):
            lib.finalizePythonInterpreter()
            done.append(path)
    return done
