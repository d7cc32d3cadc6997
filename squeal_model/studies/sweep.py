"""Initial-condition and operating-point studies at scale (local process pool or Dask).

Each run j integrates the model (docs/model.md §4 and §8) from the quasi-static point plus
the disturbance of docs/model.md §7, with u_dot0 = eps_j alpha_j V_x,j:

    velocity:      q0 = 0,        q_dot0 = u_dot0 M^-1 Phi^T / (Phi M^-1 Phi^T)
    displacement:  q0 = eps Q_st, q_dot0 = 0
    modal (n):     q0 = 0,        q_dot0,i = u_dot0 / (Phi_i n) for the selected modes

at the operating point (V_x,j, alpha_j, N_j), then classifies the final cycle with
:func:`squeal_model.physics.analysis.analyse` and estimates its radiated sound power with
:mod:`squeal_model.physics.radiation` (L_W, L_WA and one-third-octave L_WA over the analysis window).

Family label: "P-<mode>" for a periodic cycle whose fundamental lies within 2 % of a
mode (linearly unstable modes first), "QP-<m1>+<m2>+..." for a quasi-periodic one (modes of
its fundamentals in increasing frequency), "quiet", or "failed". Random studies draw
numeric coordinates uniformly (epsilon log-uniformly when asked) between the given
bounds and categorical ones (kind, mode set) uniformly from the given lists.

Time integration: ``IntegrationSettings(scheme=..., dt=...)`` of the study; the ``sweep``
command's default is :data:`SWEEP_SCHEME` at :data:`DEFAULT_DT` of that scheme (the
exponential scheme at 1e-5 s: against Newmark at 1e-6 s the same regime on the 22 Table 3
cases and the same family on 21, the 22nd, V_1.0, lying on a basin boundary; closer to the
converged solution than Newmark at 1e-6 s; about 10 times faster; see docs/exponential.md).

Each run has an id: the first 16 hex digits of SHA-1 over its coordinates, the
integration settings (the scheme only when it is not newmark, so the ids of Newmark studies
are those of earlier versions), friction parameters and the modal base. Rows are appended to the
output as runs finish; a rerun of the same study skips the ids already in the file.
"""
from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
import math
import os
import sys
import time
from dataclasses import dataclass

import numpy as np

from ..physics.initial_conditions import UNSTABLE_MODES, InitialCondition
from ..parameters import IntegrationSettings, ModelParameters, ValidationError, check_range
from ..optional import require_module
from ..physics.radiation import RadiationParameters
from .sweep_table import (BANDS, COLUMN_TYPES, COLUMNS, COORDS, SweepTable, TableFile,  # noqa: F401 - re-exported
                          empty_row, read_table)

__all__ = ["RunSpec", "Study", "SweepTable", "grid_study", "random_study", "run_study", "execute_run",
           "execute_run_cycle", "execute", "study_of",
           "read_table", "COLUMNS", "family_label", "DEFAULT_DT", "SWEEP_SCHEME"]

KINDS = ("velocity", "displacement", "modal")
MAX_RUNS = 1_000_000
# The time step of each scheme when none is given (sweep, run and reproduce commands): newmark
# at the paper's 1e-6 s; exponential at 1e-5 s, the largest step its accuracy table supports
# (docs/exponential.md, bench/results_exponential.md).
DEFAULT_DT = {"newmark": 1e-6, "exponential": 1e-5, "hermite": 2.5e-5}
SWEEP_SCHEME = "exponential"  # the sweep command's default scheme


@dataclass(frozen=True)
class RunSpec:
    """One run: kind, epsilon [-], modes ("+"-joined names, "" unless modal), speed V_x
    [m/s], angle_of_attack alpha [rad], normal_load N [N], contact_position y [m] (in the base's
    phi table; 0 without one); index: position in the study."""
    index: int
    kind: str
    epsilon: float
    modes: str
    speed: float
    angle_of_attack: float
    normal_load: float
    contact_position: float = 0.0


@dataclass(frozen=True)
class Study:
    """Runs plus what is common to them: integration settings, friction parameters (mu0, kappa,
    lam and, where held, longitudinal_creepage [-] and spin_creepage [1/m]: the combined law),
    modal base CSV text (None: the shipped default base), radiation parameters, and the rail under
    the contact of every run (track: (a preset or a track file, 'mid_span' or 'above_sleeper');
    None: the rigid rail)."""
    runs: tuple
    settings: IntegrationSettings = IntegrationSettings()
    friction: tuple = (("mu0", 0.3), ("kappa", 0.05), ("lam", 0.2))
    base_csv: str | None = None
    radiation: RadiationParameters = RadiationParameters()
    track: tuple | None = None   # (track, position) of every run (track/blocks.py's track_blocks); None: rigid
    normal: float | None = None  # the coupled normal contact's contact angle [rad] of every run (with_normal_contact)

    def config(self) -> dict:
        s = self.settings
        cfg = {"settings": [s.dt, s.duration, s.output_interval], "friction": dict(self.friction),
               "base_csv": self.base_csv, "radiation": dataclasses.asdict(self.radiation)}
        if s.scheme != "newmark":  # absent for newmark: the run ids of earlier Newmark studies hold
            cfg["scheme"] = s.scheme
        if self.track is not None:   # absent on the rigid rail: the run ids of earlier studies hold
            cfg["track"] = list(self.track)
        if self.normal is not None:  # absent for the lateral contact: the run ids of earlier studies hold
            cfg["normal_contact"] = {"contact_angle": float(self.normal)}
        return cfg

    def run_id(self, spec: RunSpec) -> str:
        cfg = self.config()
        cfg["base_csv"] = hashlib.sha1((self.base_csv or "default").encode()).hexdigest()
        key = [spec.kind, repr(float(spec.epsilon)), spec.modes, repr(float(spec.speed)),
               repr(float(spec.angle_of_attack)), repr(float(spec.normal_load)), cfg]
        if spec.contact_position != 0.0:   # absent at 0: the run ids of earlier studies hold
            key.append(repr(float(spec.contact_position)))
        return hashlib.sha1(json.dumps(key, sort_keys=True).encode()).hexdigest()[:16]


def _base(base_csv):
    from ..physics.modal import ModalBase, default_base
    return default_base() if base_csv is None else ModalBase.from_csv_text(base_csv, source="study base")


def _unstable_names(base) -> tuple:
    """The paper's ten unstable modes where the base names them all (the built-in base), else the
    base's own linearly unstable modes at the default operating point."""
    if all(n in base.names for n in UNSTABLE_MODES):
        return UNSTABLE_MODES
    from ..physics.stability import stability
    st = stability(base, ModelParameters.for_base(base))
    names = tuple(base.names[i] for i in np.flatnonzero(st.unstable))
    if not names:
        raise ValidationError(["modes = 'all_unstable': the modal base has no linearly unstable mode at the default "
                               "operating point; name the modes (e.g. --modes 3+5)"], "study")
    return names


def _mode_set(token: str, base) -> str:
    names = _unstable_names(base) if token in ("all_unstable", "all") else tuple(t for t in token.split("+") if t)
    if not names:
        raise ValidationError([f"modes = {token!r} names no mode; use e.g. 0L2, 0L2+0L7 or all_unstable"], "study")
    return "+".join(base.names[base.index(m)] for m in names)


def _common(settings, friction, base_csv, radiation):
    settings.validate()
    base = _base(base_csv)
    if radiation is None:   # the base's own wheel (its file's geometry), else the table's
        radiation = RadiationParameters.for_base(base)
    radiation.validate()
    allowed = ("mu0", "kappa", "lam", "longitudinal_creepage", "spin_creepage")
    bad = [k for k in (friction or {}) if k not in allowed]
    if bad:
        raise ValidationError([f"friction parameter {k!r} is unknown; allowed: {', '.join(allowed)}" for k in bad],
                              "study")
    # the held creepages (the combined law) are the law's parameters of every run; at 0 they are left
    # out, so the run ids (and resumed tables) of studies without them hold
    given = {k: v for k, v in (friction or {}).items()
             if not (k in ("longitudinal_creepage", "spin_creepage") and v == 0.0)}
    return settings, {"mu0": 0.3, "kappa": 0.05, "lam": 0.2, **given}, base, radiation


def _track(track, track_position):
    """(track, position) of a study, checked now (the blocks: track/blocks.py), or None for rigid."""
    if track is None or track == "rigid":
        return None
    from ..track.blocks import track_blocks
    track_blocks(track, track_position)   # a ValidationError naming a bad track or position, before any run
    return (str(track), str(track_position))


def _make(specs, settings, friction, base_csv, radiation, track=None) -> Study:
    p, ops = [], set()
    for s in specs:
        if s.kind not in KINDS:
            p.append(f"kind = {s.kind!r} is not one of {', '.join(KINDS)}")
        check_range(p, "epsilon", s.epsilon, -100.0, 100.0)
        ops.add((s.speed, s.angle_of_attack, s.normal_load))
    positions = sorted({s.contact_position for s in specs})
    if positions != [0.0]:
        base = _base(base_csv)
        for y in positions:
            try:
                base.phi_at(y)
            except ValidationError as exc:
                p += exc.problems
    for v, a, n in ops:
        p += ModelParameters().replace(speed=v, angle_of_attack=a, normal_load=n, **friction).problems()
    if not specs or len(specs) > MAX_RUNS:
        p.append(f"the study has {len(specs)} runs; allowed 1 to {MAX_RUNS}")
    if p:
        raise ValidationError(sorted(set(p)), "study")
    return Study(tuple(specs), settings, tuple(sorted(friction.items())), base_csv, radiation, track)


def with_normal_contact(study: Study, contact_angle: float | None = None) -> Study:
    """``study`` with the coupled normal contact in every run (simulate(normal_contact=True);
    docs/mode_coupling.md) at ``contact_angle`` [rad] (None: the base's own), checked now: a base with
    phi_normal, a track in both directions (or the rigid rail), an angle in [-1.5, 1.5]."""
    base = _base(study.base_csv)
    beta = float(base.contact_angle or 0.0) if contact_angle is None else float(contact_angle)
    from ..physics.coupled_run import coupled_problems
    p = coupled_problems(base, None if study.track is None else study.track[0], beta)
    if p:
        raise ValidationError(p, "study")
    return dataclasses.replace(study, normal=beta)


def study_of(runs, settings=IntegrationSettings(), friction=None, base_csv=None,
             radiation=None, track=None, track_position="mid_span") -> Study:
    """A study of the given runs, each (kind, epsilon, modes, speed, angle_of_attack,
    normal_load[, contact_position]) with modes a "+"-joined set ("" unless modal), validated like
    the others."""
    settings, fr, base, radiation = _common(settings, friction, base_csv, radiation)
    specs = [RunSpec(j, kind, float(eps), _mode_set(m, base) if kind == "modal" else "", float(v), float(a), float(n),
                     float(r[0]) if r else 0.0)
             for j, (kind, eps, m, v, a, n, *r) in enumerate(runs)]
    return _make(specs, settings, fr, base_csv, radiation, _track(track, track_position))


def grid_study(kinds=("velocity",), epsilons=(0.1,), modes=("all_unstable",), speeds=(30 / 3.6,),
               angles_of_attack=(0.011,), normal_loads=(51e3,), settings=IntegrationSettings(), friction=None,
               base_csv=None, radiation=None, contact_positions=(0.0,), track=None,
               track_position="mid_span") -> Study:
    """Cartesian product of the coordinates; the mode sets ("0L2", "0L4+0L7", "all_unstable")
    only multiply modal runs; ``contact_positions`` [m] need a base with a phi table (other than 0)."""
    settings, fr, base, radiation = _common(settings, friction, base_csv, radiation)
    sets = [_mode_set(m, base) for m in modes] if "modal" in kinds else [""]   # only modal runs use them
    specs = []
    for kind, eps, v, a, n, y in itertools.product(kinds, epsilons, speeds, angles_of_attack, normal_loads,
                                                   contact_positions):
        for m in (sets if kind == "modal" else [""]):
            specs.append(RunSpec(len(specs), kind, float(eps), m, float(v), float(a), float(n), float(y)))
    return _make(specs, settings, fr, base_csv, radiation, _track(track, track_position))


def random_study(n_runs: int, seed: int = 0, kinds=("velocity",), epsilon_range=(0.01, 2.0), log_epsilon=False,
                 modes=("all_unstable",), speed_range=(30 / 3.6,), angle_of_attack_range=(0.011,),
                 normal_load_range=(51e3,), settings=IntegrationSettings(), friction=None, base_csv=None,
                 radiation=None, contact_position_range=(0.0,), track=None, track_position="mid_span") -> Study:
    """``n_runs`` random runs (numpy default_rng(seed)); a range is (lo, hi) or (value,)."""
    p = []
    if not isinstance(n_runs, (int, np.integer)) or not 1 <= n_runs <= MAX_RUNS:
        p.append(f"n_runs = {n_runs!r} is outside the allowed range [1, {MAX_RUNS}]")
    lo_e, hi_e = min(epsilon_range), max(epsilon_range)
    if log_epsilon and lo_e * hi_e <= 0:
        p.append(f"epsilon range [{lo_e:g}, {hi_e:g}] contains 0; a log-uniform draw needs bounds of one sign")
    if p:
        raise ValidationError(p, "study")
    settings, fr, base, radiation = _common(settings, friction, base_csv, radiation)
    sets = [_mode_set(m, base) for m in modes] if "modal" in kinds else [""]   # only modal runs use them
    rng = np.random.default_rng(seed)
    uni = lambda r: float(rng.uniform(min(r), max(r))) if min(r) != max(r) else float(r[0])  # noqa: E731
    specs = []
    for j in range(int(n_runs)):
        kind = str(kinds[rng.integers(len(kinds))])
        if log_epsilon:
            sign = 1.0 if lo_e > 0 else -1.0
            eps = sign * math.exp(rng.uniform(math.log(abs(lo_e)), math.log(abs(hi_e))))
        else:
            eps = uni(epsilon_range)
        m = sets[rng.integers(len(sets))] if kind == "modal" else ""
        specs.append(RunSpec(j, kind, eps, m, uni(speed_range), uni(angle_of_attack_range), uni(normal_load_range),
                             uni(contact_position_range)))
    return _make(specs, settings, fr, base_csv, radiation, _track(track, track_position))


# -- one run (executed in a worker process) -----------------------------------------------
_CACHE: dict = {}


def _label(f, names, freqs, unstable):
    for pool in (np.flatnonzero(unstable), np.arange(len(freqs))):
        if len(pool):
            j = pool[np.argmin(np.abs(freqs[pool] - f))]
            if abs(freqs[j] - f) <= 0.02 * f:
                return names[j]
    return f"{f:.0f}Hz"


def family_label(lc, base, st) -> str:
    """Family of a classified final cycle (module doc): "P-<mode>", "QP-<m1>+<m2>+...", or the
    regime ("quiet"). ``lc``: :class:`~squeal_model.physics.analysis.LimitCycle`; ``st``: the
    :class:`~squeal_model.physics.stability.StabilityResult` of the run's operating point."""
    labels = list(dict.fromkeys(_label(f, base.names, st.frequency_hz, st.unstable)
                                for f in sorted(lc.fundamentals_hz)))
    return {"periodic": "P-", "quasi-periodic": "QP-"}.get(lc.regime, lc.regime) + "+".join(labels)


def execute_run(spec: RunSpec, config: dict) -> dict:
    """Run one spec and return its table row (never raises for a failed run)."""
    return execute_run_cycle(spec, config)[0]


def execute_run_cycle(spec: RunSpec, config: dict):
    """(table row, :class:`~squeal_model.physics.analysis.LimitCycle` or None if the run failed) of one spec."""
    from ..physics.analysis import analyse
    from ..physics.integrate import simulate
    from ..physics.radiation import _model
    from ..physics.stability import stability
    t0 = time.perf_counter()
    key = hashlib.sha1((config["base_csv"] or "default").encode()).hexdigest()
    if key not in _CACHE:
        _CACHE[key] = _base(config["base_csv"])
    base = _CACHE[key]
    dt, duration, oi = config["settings"]
    scheme = config.get("scheme", "newmark")
    row = empty_row()
    row.update(dataclasses.asdict(spec), duration=duration, settled=False)
    lc = None
    try:
        params = ModelParameters.for_base(base).replace(speed=spec.speed, angle_of_attack=spec.angle_of_attack,
                                                        normal_load=spec.normal_load,
                                                        contact_position=spec.contact_position, **config["friction"])
        normal = config.get("normal_contact")   # the coupled contact: its stability names the families
        skey = (key, params, None if normal is None else normal["contact_angle"])
        if skey not in _CACHE:
            if normal is None:
                _CACHE[skey] = stability(base, params)
            else:
                from ..physics.mode_coupling import coupled_stability
                _CACHE[skey] = coupled_stability(base, params, contact_angle=normal["contact_angle"])
        st = _CACHE[skey]
        ic = InitialCondition(spec.kind, spec.epsilon, tuple(spec.modes.split("+")) if spec.modes else (),
                              f"run{spec.index}")
        rail = None
        if config.get("track"):   # the rail's blocks (both directions with the coupled contact), once per process
            tkey = ("track", normal is not None, *config["track"])
            if tkey not in _CACHE:
                if normal is None:
                    from ..track.blocks import track_blocks
                    _CACHE[tkey] = track_blocks(*config["track"])
                else:
                    from ..hb.coupled_rail import coupled_rail
                    _CACHE[tkey] = coupled_rail(*config["track"])
            rail = _CACHE[tkey]
        res = simulate(ic, base, params, IntegrationSettings(dt=dt, duration=duration, output_interval=oi,
                                                             scheme=scheme), track=rail,
                       normal_contact=normal is not None,
                       contact_angle=None if normal is None else normal["contact_angle"])
        lc = analyse(res, unstable_hz=st.frequency_hz[st.unstable])
        funds = sorted(lc.fundamentals_hz)
        family = family_label(lc, base, st)
        window = min(1.25, res.t[-1])
        n = min(len(res.t), max(8, int(round(window / (res.t[1] - res.t[0])))))
        sp = _model(base, RadiationParameters(**config["radiation"])).from_contact_velocity(
            res.ud[-n:], float(res.t[1] - res.t[0]))
        row.update(status="ok", message="", regime=lc.regime, family=family,
                   fundamentals_hz=";".join(f"{f:.2f}" for f in funds),
                   peak_to_peak_velocity=lc.peak_to_peak_velocity, settled=bool(lc.settled),
                   mean_displacement=lc.mean_displacement, energy_residual=res.energy_balance_residual,
                   lw_db=sp.level_db, lwa_dba=sp.level_dba)
        for j, f in enumerate(funds[:3]):
            row[f"f{j}_hz"] = f
        for c, v in zip(sp.band_nominal_hz, sp.band_level_dba):
            row[f"lwa_{c:g}"] = float(v)
    except Exception as exc:  # noqa: BLE001 - a failed run is a row, not the end of the study
        row.update(status="failed", message=f"{type(exc).__name__}: {exc}"[:300], regime="failed", family="failed")
        lc = None
    row["wall_seconds"] = time.perf_counter() - t0
    return row, lc


# -- running a study ------------------------------------------------------------------
def _format_seconds(s):
    s = int(round(s)) if math.isfinite(s) else 0
    return f"{s // 3600}:{s % 3600 // 60:02d}:{s % 60:02d}"


class ProgressPrinter:
    """Progress bar of a study (tqdm: redrawn in place on a terminal, a widget in a notebook,
    a line at most every ``interval`` seconds in a log or a pipe): runs done, rate, time left."""

    def __init__(self, stream=None, interval: float = 5.0):
        self.stream, self.interval, self._bar = stream or sys.stderr, interval, None

    def __call__(self, done, total, elapsed, eta, rate):
        if self._bar is None:
            from tqdm.auto import tqdm
            tty = hasattr(self.stream, "isatty") and self.stream.isatty()
            self._bar = tqdm(total=total, initial=0, desc="sweep", unit="run", file=self.stream,
                             mininterval=0.1 if tty else self.interval, dynamic_ncols=tty)
        self._bar.update(done - self._bar.n)
        if done >= total:
            self._bar.close()


def run_study(study: Study, out=None, *, workers: int | None = None, scheduler: str | None = None, client=None,
              progress=None, overwrite: bool = False) -> SweepTable:
    """Run the study on a local process pool (``workers``, default: all cores; 1: in this
    process), or on Dask when given a ``scheduler`` address ("tcp://host:8786") or a
    ``distributed.Client``. ``out``: table path (.csv, or .parquet with pyarrow); finished
    runs already there are kept and not recomputed. ``progress(done, total, elapsed_s, eta_s,
    runs_per_s)`` is called after each run (rate and time left count this session's runs)."""
    p = []
    if workers is not None:
        check_range(p, "workers", workers, 1, 1024)
    if scheduler is not None and "://" not in str(scheduler):
        p.append(f"scheduler = {scheduler!r} is not a Dask address such as tcp://host:8786")
    if p:
        raise ValidationError(p, "execution")
    if scheduler is not None:
        require_module("distributed", "scheduler", "execution")
    if out is not None and os.fspath(out).endswith(".parquet"):
        require_module("pyarrow", "out = *.parquet", "output")
    out = None if out is None else os.fspath(out)
    store = TableFile(out, overwrite) if out else None
    ids = [study.run_id(s) for s in study.runs]
    done = {} if store is None else store.resume(ids)
    todo = [(rid, s) for rid, s in zip(ids, study.runs) if rid not in done]
    cfg = study.config()
    t0, n0, total = time.perf_counter(), len(done), len(ids)

    def record(rid, row):
        row["run_id"] = rid
        done[rid] = row
        if store:
            store.append(row)
        if progress:
            el = time.perf_counter() - t0
            n_new = len(done) - n0
            rate = n_new / el if el > 0 else 0.0
            progress(len(done), total, el, (total - len(done)) / rate if rate > 0 else math.inf, rate)

    try:
        execute(todo, cfg, record, workers=workers, scheduler=scheduler, client=client)
    finally:
        if store:
            store.close()
    table = SweepTable.from_rows(list(done.values()))
    if store:
        store.finish(table)
    return table


def execute(todo, cfg, record, fn=None, *, workers=None, scheduler=None, client=None) -> None:
    """Run ``fn(spec, cfg)`` (default :func:`execute_run`, a module-level function so that it
    pickles) for every (key, spec) of ``todo`` on Dask (``scheduler`` or ``client``), a local
    process pool (``workers``, default all cores) or in this process (one worker or one run),
    calling ``record(key, result)`` as results arrive (in completion order)."""
    fn = execute_run if fn is None else fn
    if todo and (scheduler or client):
        _run_dask(todo, cfg, record, scheduler, client, fn)
    elif todo and (workers or os.cpu_count() or 1) > 1 and len(todo) > 1:
        _run_pool(todo, cfg, record, workers or os.cpu_count(), fn)
    else:
        for rid, s in todo:
            record(rid, fn(s, cfg))


def _run_pool(todo, cfg, record, workers, fn):
    from concurrent.futures import ProcessPoolExecutor, as_completed
    ex = ProcessPoolExecutor(max_workers=min(workers, len(todo)))
    try:
        futs = {ex.submit(fn, s, cfg): rid for rid, s in todo}
        for f in as_completed(futs):
            record(futs[f], f.result())
    except BaseException:  # interrupted: stop the workers now, finished rows are already saved
        for proc in list((getattr(ex, "_processes", None) or {}).values()):
            proc.terminate()
        ex.shutdown(wait=False, cancel_futures=True)
        raise
    ex.shutdown(wait=True)


def _run_dask(todo, cfg, record, scheduler, client, fn):
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise ValidationError(["scheduler given but dask.distributed is not installed "
                               "(pip install 'dask[distributed]')"], "execution") from None
    own = client is None
    if own:
        try:
            client = Client(scheduler, timeout=30)
        except (OSError, TimeoutError) as exc:
            raise ValidationError([f"scheduler = {scheduler!r} cannot be reached: {exc}"], "execution") from None
    futs = {}
    try:
        for rid, s in todo:
            futs[client.submit(fn, s, cfg, key=f"squeal-run-{rid}", pure=False)] = rid
        for f in as_completed(list(futs)):
            record(futs[f], f.result())
    finally:
        pending = [f for f in futs if not f.done()]
        if pending:
            client.cancel(pending)
        if own:
            client.close()

