"""Run an SSP archive (``.ssp``, see ssp.py) in a co-simulation master; every master reads the
archive itself.

Masters (``MASTERS``):

  * ``libcosim``: libcosimpy's ``CosimExecution.from_ssp_file(<archive>.ssp)`` (it accepts the
    archive, a folder or the .ssd) without a step argument: libcosim takes the step from the OSP
    annotation and applies each component's first parameter set;
  * ``ecos``: ecospy's ``EcosSimulation(ssp_path=<archive>.ssp, step_size=...)`` with
    ``init(start, parameter_set=<the archive's set name>)``: ecos takes the step from its caller
    (read here from the archive's annotation) and applies the named set to every component;
  * ``fmpy``: fmpy's own SSP reader (``fmpy.ssp.ssd.read_ssd``, which also validates the .ssd) and
    ``FMU2Slave`` instances stepped here in lockstep. fmpy's runner ``simulate_ssp`` itself cannot
    run a system whose parameters include Strings (docs/ssp.md says why), so only its reader is used.

All three exchange alike (a fixed-step Jacobi scheme): initial values pass along the connections
in initialization mode; then at every communication point t_k every component steps from t_k to
t_{k+1} with the inputs set from the outputs at t_k.

Time bookkeeping, where the masters differ:

  * libcosim keeps time in integer nanoseconds, t_k = k Δ [ns]; each step passes the FMU
    t_k = k Δ / 1e9 s and h = t_{k+1} − t_k computed in double from the two ends (so h varies in
    its last bits from step to step);
  * ecos keeps a double and adds the step, t_{k+1} = t_k + h (the rounding accumulates); h is the
    same double every step;
  * the fmpy master here follows libcosim's bookkeeping exactly, so the two agree bit for bit.

An FMU whose output depends on the master's time (the bogie's position x = x0 + V t) therefore
sees t differ between libcosim and ecos in the last bits; the results agree to rounding.
ecos also ignores the status of ``fmi2DoStep`` (a discarded step goes unnoticed); libcosim and
the fmpy master stop with an error.
"""
from __future__ import annotations

import io
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..parameters import ValidationError
from ..scratch import remove, scratch_dir
from .ssp import SSD_NAME, read_ssp

__all__ = ["SspRun", "run_ssp", "require_master", "MASTERS"]

MASTERS = ("libcosim", "ecos", "fmpy")


@dataclass(eq=False)
class SspRun:
    """The recorded outputs of an SSP run: ``time`` [s] at the end of every communication step
    (as the master counts it), ``values[(component, variable)]`` (in the variable's unit),
    ``master``, ``archive``."""
    time: np.ndarray
    values: dict
    master: str
    archive: Path
    extra: dict = field(default_factory=dict)

    def __getitem__(self, key):
        return self.values[key]

    def plot(self, keys=None):
        """The recorded variables (or ``keys``) over time, one panel each."""
        import matplotlib.pyplot as plt
        keys = list(keys or self.values)
        fig, ax = plt.subplots(len(keys), 1, figsize=(8, 1.8 * len(keys)), sharex=True, squeeze=False)
        for a, k in zip(ax[:, 0], keys):
            a.plot(self.time, self.values[k])
            a.set_ylabel(".".join(k), fontsize=8)
        ax[-1, 0].set_xlabel("time [s]")
        ax[0, 0].set_title(f"{self.archive.name} ({self.master})")
        fig.tight_layout()
        return fig


def require_master(master: str, option: str = "master", context: str = "SSP run") -> None:
    """Raise ValidationError, naming ``option`` and the install line, when ``master`` cannot run
    here: libcosimpy or ecospy not installed, or ecos's engine not loadable (it needs Debian's
    libtbb12). fmpy is a dependency of the package."""
    from ..optional import require_module
    if master not in MASTERS:
        raise ValidationError([f"{option} = {master!r} is not one of {', '.join(MASTERS)}"], context)
    module = {"libcosim": "libcosimpy", "ecos": "ecospy"}.get(master)
    if module:
        require_module(module, f"{option} {master}", context)
    if master == "ecos":
        try:
            import ecospy  # noqa: F401 - loads libecosc.so
        except OSError as exc:
            raise ValidationError([f"{option} ecos: ecospy's engine does not load ({exc}); on Debian: "
                                   "sudo apt-get install libtbb12"], context) from None


def _variables(archive: Path, system) -> dict:
    """{component: {variable: (value reference, type)}} from the modelDescription of every FMU
    inside the archive."""
    from fmpy import read_model_description
    out, cache = {}, {}
    with zipfile.ZipFile(archive) as zf:
        for c in system.components:
            if c.source not in cache:
                md = read_model_description(io.BytesIO(zf.read(c.source)), validate=False)
                cache[c.source] = {v.name: (v.valueReference, v.type) for v in md.modelVariables}
            out[c.name] = cache[c.source]
    return out


def run_ssp(archive, master: str, record: dict) -> SspRun:
    """Run the SSP archive ``archive`` from its DefaultExperiment's start to stop at its step in
    ``master`` (one of :data:`MASTERS`), recording ``record`` ({component: [variable, ...]}, Real
    or Boolean variables) after every communication step."""
    archive = Path(archive)
    require_master(master)
    if not zipfile.is_zipfile(archive):
        raise ValidationError([f"archive = {str(archive)!r} is not an SSP archive (a zip file)"], "SSP run")
    system = read_ssp(archive)
    types = _variables(archive, system)
    p = []
    for comp, names in record.items():
        if comp not in types:
            p.append(f"record: no component {comp!r} in {archive.name}")
            continue
        for n in names:
            if n not in types[comp] or types[comp][n][1] not in ("Real", "Boolean"):
                p.append(f"record: {comp} has no Real or Boolean variable {n!r}")
    if p:
        raise ValidationError(p, "SSP run")
    keys = [(c, n, types[c][n][1]) for c, names in record.items() for n in names]
    run = {"libcosim": _libcosim, "ecos": _ecos, "fmpy": _fmpy}[master]
    time, data = run(archive, system, keys)
    values = {(c, n): (data[:, j] != 0 if t == "Boolean" else data[:, j]) for j, (c, n, t) in enumerate(keys)}
    return SspRun(time=time, values=values, master=master, archive=archive)


def _libcosim(archive, system, keys):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    log_output_level(CosimLogLevel.WARNING)  # libcosim's debug chatter would fill stdout
    ex = CosimExecution.from_ssp_file(str(archive))  # the step from the archive's OSP annotation
    idx = {s.name.decode(): s.index for s in ex.slave_infos()}
    refs = {c: {v.name.decode(): v.reference for v in ex.slave_variables(i)} for c, i in idx.items()}
    obs = CosimObserver.create_last_value()
    ex.add_observer(observer=obs)
    groups = {}  # (component, type) -> (columns, references)
    for j, (c, n, t) in enumerate(keys):
        cols, vrs = groups.setdefault((c, t), ([], []))
        cols.append(j)
        vrs.append(refs[c][n])
    n_steps = system.experiment.steps
    data, time = np.empty((n_steps, len(keys))), np.empty(n_steps)
    for k in range(n_steps):
        if not ex.step(step_count=1):
            raise ValidationError([f"libcosim stopped at communication step {k}: a component failed"], "SSP run")
        time[k] = ex.status().current_time / 1e9
        for (c, t), (cols, vrs) in groups.items():
            get = obs.last_boolean_values if t == "Boolean" else obs.last_real_values
            data[k, cols] = get(idx[c], vrs)
    return time, data


def _ecos(archive, system, keys):
    from ecospy import EcosLib, EcosSimulation
    EcosLib.set_log_level("warn")
    ex = system.experiment
    sim = EcosSimulation(step_size=ex.step, ssp_path=str(archive))
    try:
        if not sim.init(ex.start, parameter_set=system.parameter_set):
            raise ValidationError([f"ecos could not initialize {archive.name}: {EcosLib.get_last_error()}"],
                                  "SSP run")
        getters = [(sim.get_bool if t == "Boolean" else sim.get_real, f"{c}::{n}") for c, n, t in keys]
        n_steps = ex.steps
        data, time = np.empty((n_steps, len(keys))), np.empty(n_steps)
        for k in range(n_steps):
            time[k] = sim.step(1)
            data[k] = [get(ident) for get, ident in getters]
        sim.terminate()
    finally:
        sim.free()
    return time, data


def _parameter_value(p):
    return {"Real": float, "Integer": int, "Boolean": lambda s: s in ("true", "1"), "String": str}[p.type](p.value)


def _fmpy(archive, system, keys):
    """fmpy's SSP reader, FMU2Slave instances in lockstep with libcosim's exchange and clock."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    from fmpy.fmi1 import FMICallException
    from fmpy.ssp.ssd import read_ssd
    ssd = read_ssd(str(archive))  # fmpy's reader; validates the .ssd against the SSP 1.0 schema
    comps = [e for e in ssd.system.elements if getattr(e, "source", None)]
    root = Path(scratch_dir("squeal_ssp_"))
    slaves, vrs = {}, {}
    try:
        with zipfile.ZipFile(archive) as zf:
            if SSD_NAME not in zf.namelist():
                raise ValidationError([f"{archive.name} has no {SSD_NAME}"], "SSP run")
            zf.extractall(root)
        dirs = {}
        for c in comps:
            if c.source not in dirs:
                dirs[c.source] = extract(str(root / c.source), unzipdir=str(root / (c.source + ".d")))
            md = read_model_description(dirs[c.source], validate=False)
            s = FMU2Slave(guid=md.guid, unzipDirectory=dirs[c.source], modelIdentifier=md.coSimulation.modelIdentifier,
                          instanceName=c.name)
            s.instantiate()
            slaves[c.name] = s
            vrs[c.name] = {v.name: (v.valueReference, v.type) for v in md.modelVariables}
            for b in c.parameterBindings:
                for ps in b.parameterValues:
                    if ps.name != system.parameter_set:
                        continue
                    for p in ps.parameters:
                        vr, t = vrs[c.name][p.name]
                        setter = {"Real": s.setReal, "Integer": s.setInteger, "Boolean": s.setBoolean,
                                  "String": s.setString}[t]
                        setter([vr], [_parameter_value(p)])
            s.setupExperiment(startTime=system.experiment.start)
            s.enterInitializationMode()
        links = [(slaves[a], vrs[a][ka][0], slaves[b], vrs[b][kb][0]) for a, ka, b, kb in system.connections]

        def exchange():
            for src, vs, dst, vd in links:
                dst.setReal([vd], src.getReal([vs]))

        exchange()  # initial values, in initialization mode
        for s in slaves.values():
            s.exitInitializationMode()
        ex = system.experiment
        ns, t0_ns = int(round(ex.step * 1e9)), int(round(ex.start * 1e9))
        n_steps = ex.steps
        data, time = np.empty((n_steps, len(keys))), np.empty(n_steps)
        reads = [(slaves[c], vrs[c][n][0], t) for c, n, t in keys]
        for k in range(n_steps):
            if k:
                exchange()
            t0, t1 = (t0_ns + k * ns) / 1e9, (t0_ns + (k + 1) * ns) / 1e9  # libcosim's clock: ns / 1e9
            for name, s in slaves.items():
                try:
                    s.doStep(currentCommunicationPoint=t0, communicationStepSize=t1 - t0)
                except FMICallException as exc:  # fmpy raises on fmi2Discard and worse
                    raise ValidationError([f"{name} stopped at communication step {k}, t = {t0:g} s: {exc}"],
                                          "SSP run") from None
            time[k] = t1
            data[k] = [(s.getBoolean([vr])[0] if t == "Boolean" else s.getReal([vr])[0]) for s, vr, t in reads]
        for s in slaves.values():
            s.terminate()
    finally:
        for s in slaves.values():
            s.freeInstance()
        remove(root)
    return time, data
