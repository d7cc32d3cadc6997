"""Nonlinear squeal map: the final state of the time integration over operating conditions.

For every operating point (alpha_i [rad], V_j [m/s]) of a grid and every initial condition c_k,
the absolute equations of motion (docs/model.md §4)

    M Q_dd + C Q_d + K Q = Phi^T F(s, N),   F = -N mu(s),   s = alpha + u_dot / V_x,

are integrated from the quasi-static point plus the disturbance of c_k (docs/model.md §7,
u_dot0 = eps alpha V_x) over ``duration`` seconds with the fast scheme (by default the
Hermite hold at 2.5e-5 s, the wheel FMUs' default, recorded every 5e-5 s; docs/exponential.md),
and the final state is classified as a single
``run`` of that case classifies it: :func:`squeal_model.physics.analysis.analyse` (regime,
fundamentals, p-p of u_dot over the final 0.05 s) and the radiated sound power L_WA over the
final window (:mod:`squeal_model.physics.radiation`). Each run is one :func:`squeal_model.studies.sweep.execute_run_cycle`,
dispatched on a local process pool or a Dask cluster by :func:`squeal_model.studies.sweep.execute`
(this module adds no integration or classification of its own).

Per run the map keeps: regime, family (sweep.family_label), p-p [m/s], dominant frequency
[Hz] (the strongest line of the u_dot spectrum of the final window; NaN when quiet), L_WA
[dB(A) re 1 pW]. A run whose final p-p stays below QUIET_PP = 2.83e-3 m/s (a sine at the FMU's
squeal_threshold, RMS 1e-3 m/s) counts as quiet whatever the spectrum of its decaying
transient (``analyse`` calls only p-p < 1e-9 m/s quiet); its p-p is kept. Per operating point: the final states reached, two runs counting as the same
state when their regimes agree and their p-p agree within 5 % (a family label alone can differ
by a line at a stable mode in the same state); ``coexisting`` where there is more than one,
i.e. where the initial condition changes the answer.

Imports: parameters, physics.initial_conditions, physics.modal, studies.sweep (and analysis and
radiation through it); imported by squeal_map's ``map --nonlinear`` command.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..parameters import IntegrationSettings, ModelParameters, ValidationError, check_range
from .output import emit
from ..physics.initial_conditions import case

__all__ = ["NonlinearMap", "nonlinear_map", "DEFAULT_INITIAL_CONDITIONS", "REGIMES", "add_options", "cmd_nonlinear_map"]

DEFAULT_INITIAL_CONDITIONS = ("V_0.1", "V_1.0", "0L4")
REGIMES = ("quiet", "periodic", "quasi-periodic", "failed")
STATE_PP = 0.05  # relative p-p difference below which two final states of one point are the same
QUIET_PP = 2.0 * math.sqrt(2.0) * 1e-3  # [m/s] p-p of a sine at the FMU's squeal_threshold (RMS 1e-3 m/s)


@dataclass(eq=False)
class NonlinearMap:
    """Final states over the grid. Axes: alpha [rad] (n_a), speed [m/s] (n_v), initial
    conditions (n_c names). Per run, shape (n_a, n_v, n_c): regime, family (str),
    peak_to_peak_velocity [m/s], dominant_frequency_hz [Hz], sound_power_level_dba [dB(A)],
    settled (bool). Per point, shape (n_a, n_v): n_states (distinct final states) and
    coexisting (n_states > 1). seconds: wall time [s] of the runs."""
    alpha: np.ndarray
    speed: np.ndarray
    initial_conditions: tuple
    regime: np.ndarray
    family: np.ndarray
    peak_to_peak_velocity: np.ndarray
    dominant_frequency_hz: np.ndarray
    sound_power_level_dba: np.ndarray
    settled: np.ndarray
    n_states: np.ndarray
    settings: IntegrationSettings
    seconds: float
    messages: list = field(default_factory=list)

    @property
    def coexisting(self) -> np.ndarray:
        return self.n_states > 1

    def point_regime(self) -> np.ndarray:
        """(n_a, n_v) regime of each point where every initial condition gives it, else
        "coexisting"."""
        out = np.empty(self.regime.shape[:2], dtype=object)
        for i, j in np.ndindex(out.shape):
            r = set(self.regime[i, j])
            out[i, j] = r.pop() if len(r) == 1 and not self.coexisting[i, j] else "coexisting"
        return out

    def to_dict(self) -> dict:
        def clean(a):
            return [clean(x) for x in a] if isinstance(a, (list, np.ndarray)) else (
                None if isinstance(a, float) and not math.isfinite(a) else a)
        return {"alpha": self.alpha.tolist(), "speed": self.speed.tolist(),
                "initial_conditions": list(self.initial_conditions), "regime": self.regime.tolist(),
                "family": self.family.tolist(),
                "peak_to_peak_velocity": clean(self.peak_to_peak_velocity.tolist()),
                "dominant_frequency_hz": clean(self.dominant_frequency_hz.tolist()),
                "sound_power_level_dba": clean(self.sound_power_level_dba.tolist()),
                "settled": self.settled.tolist(), "n_states": self.n_states.tolist(),
                "coexisting": self.coexisting.tolist(), "scheme": self.settings.scheme, "dt": self.settings.dt,
                "duration": self.settings.duration, "runs": int(self.regime.size),
                "failed": int(np.sum(self.regime == "failed")), "seconds": self.seconds, "messages": self.messages}

    def summary(self) -> str:
        kinds, counts = np.unique(self.point_regime().astype(str), return_counts=True)
        return (f"nonlinear squeal map: {len(self.alpha)} x {len(self.speed)} operating points x "
                f"{len(self.initial_conditions)} initial conditions ({', '.join(self.initial_conditions)}), "
                f"{self.settings.scheme} at {self.settings.dt:g} s over {self.settings.duration:g} s, "
                f"{self.seconds:.1f} s\n  points: " + ", ".join(f"{k} {c}" for k, c in zip(kinds, counts))
                + f"\n  coexisting final states at {int(self.coexisting.sum())} point(s); largest p-p "
                f"{np.nanmax(self.peak_to_peak_velocity):.4f} m/s")

    def plot(self, axes=None):
        """Regime (categorical colours, "coexisting" where the initial condition changes the final
        state), largest p-p, dominant frequency and L_WA of the first initial condition."""
        import matplotlib.pyplot as plt
        from matplotlib.colors import BoundaryNorm, ListedColormap
        from matplotlib.patches import Patch
        if axes is None:
            _, axes = plt.subplots(2, 2, figsize=(12, 9), sharex=True, sharey=True)
        axes = np.asarray(axes).ravel()
        cats = ("quiet", "periodic", "quasi-periodic", "coexisting", "failed")
        colours = ("#d9d9d9", "#4c72b0", "#dd8452", "#8c2d8c", "#000000")
        pr = self.point_regime()
        code = np.vectorize(cats.index)(pr.astype(str)).T
        ext = dict(shading="nearest")
        a_mrad = self.alpha * 1e3
        ax = axes[0]
        ax.pcolormesh(a_mrad, self.speed, code, cmap=ListedColormap(colours),
                      norm=BoundaryNorm(np.arange(len(cats) + 1) - 0.5, len(cats)), **ext)
        ax.legend(handles=[Patch(color=c, label=k) for k, c in zip(cats, colours) if k in set(pr.ravel())],
                  loc="upper left", fontsize=8)
        ax.set_title("regime")
        for ax, data, title, cmap in ((axes[1], np.nanmax(self.peak_to_peak_velocity, axis=2), "largest p-p u_dot [m/s]",
                                       "viridis"),
                                      (axes[2], self.dominant_frequency_hz[:, :, 0],
                                       f"dominant frequency [Hz], {self.initial_conditions[0]}", "plasma"),
                                      (axes[3], self.sound_power_level_dba[:, :, 0],
                                       f"L_WA [dB(A) re 1 pW], {self.initial_conditions[0]}", "magma")):
            m = ax.pcolormesh(a_mrad, self.speed, np.ma.masked_invalid(data.T.astype(float)), cmap=cmap, **ext)
            plt.colorbar(m, ax=ax)
            ax.set_title(title)
        ii, jj = np.nonzero(self.coexisting)
        for ax in axes:
            ax.plot(a_mrad[ii], self.speed[jj], "k.", ms=3)
            ax.set_xlabel(r"angle of attack $\alpha$ [mrad]")
            ax.set_ylabel("rolling speed $V_x$ [m/s]")
        return axes


def _run(spec, cfg):
    """One run of the map (a module-level function: it pickles to the workers)."""
    from .sweep import execute_run_cycle
    row, lc = execute_run_cycle(spec, cfg)
    out = {k: row[k] for k in ("status", "message", "regime", "family", "peak_to_peak_velocity", "lwa_dba", "settled")}
    quiet = row["status"] == "ok" and not row["peak_to_peak_velocity"] >= QUIET_PP
    if quiet:
        out.update(regime="quiet", family="quiet")
    out["dominant_hz"] = float(lc.peak_freq[0]) if lc is not None and len(lc.peak_freq) and not quiet else math.nan
    return out


def _count_states(regimes, pps) -> int:
    """Distinct final states among the runs of one point (module doc); failed runs are left out."""
    states = []
    for r, pp in zip(regimes, pps):
        if r == "failed":
            continue
        same = [s for s in states if s[0] == r and (r == "quiet" or abs(pp - s[1]) <= STATE_PP * max(pp, s[1]))]
        if not same:
            states.append((r, pp))
    return len(states)


def _check_axis(problems, option, values, lo, hi, unit, lo_open=False):
    values = np.atleast_1d(np.asarray(values, dtype=float))
    if values.size == 0 or values.size > 2000:
        problems.append(f"{option} has {values.size} values; allowed 1 to 2000")
    for v in (values.min(initial=math.inf), values.max(initial=-math.inf)):
        check_range(problems, option, v, lo, hi, lo_open=lo_open, unit=unit)
    return values


def nonlinear_map(alpha, speed, initial_conditions=DEFAULT_INITIAL_CONDITIONS, params: ModelParameters = ModelParameters(),
                  settings: IntegrationSettings | None = None, base_csv: str | None = None, *, workers=None,
                  scheduler=None, client=None, progress=None, track=None, track_position: str = "mid_span",
                  normal_contact: bool = False, contact_angle: float | None = None) -> NonlinearMap:
    """Run the grid alpha [rad] x speed [m/s] x initial conditions (Table 3 case names) and
    classify each final state (module doc). ``settings`` default: hermite at 2.5e-5 s, 1 s,
    5e-5 s samples (20 kHz, above twice the base's 6.25 kHz). ``workers`` / ``scheduler`` /
    ``client``: as :func:`squeal_model.studies.sweep.run_study`; ``progress(done, total)``; ``track``,
    ``track_position``: the rail under the contact of every run (a preset or a track file: the time step
    with the rail's states, core/common/sq_rail.h; None: the rigid rail). ``normal_contact``: every run with
    the coupled normal contact at ``contact_angle`` [rad] (None: the base's; docs/mode_coupling.md)."""
    from .sweep import execute, study_of
    p = []
    a = _check_axis(p, "--alpha", alpha, -0.1, 0.1, "rad")
    v = _check_axis(p, "--speed", speed, 0.0, 100.0, "m/s", lo_open=True)
    ics = tuple(initial_conditions)
    if not ics or len(ics) > 50:
        p.append(f"--initial-conditions has {len(ics)} names; allowed 1 to 50")
    cases = []
    for name in ics:
        if name == "quasi_static":   # a case of the FMU, not a run kind of the study (velocity, displacement, modal)
            p.append("--initial-conditions: quasi_static is not an initial condition of the map's runs; give Table 3 "
                     "cases (the cases command lists them)")
            continue
        try:
            cases.append(case(name))
        except ValidationError as exc:
            p += [f"--initial-conditions: {m}" for m in exc.problems]
    if p:
        raise ValidationError(p, "nonlinear map")
    settings = settings or IntegrationSettings(scheme="hermite", dt=2.5e-5, duration=1.0, output_interval=5e-5)
    op, fr = params.operating, params.friction
    runs = [(c.kind, c.epsilon, "+".join(c.modes), vj, ai, op.normal_load) for ai in a for vj in v for c in cases]
    law = dict(mu0=fr.mu0, kappa=fr.kappa, lam=fr.lam, longitudinal_creepage=op.longitudinal_creepage,
               spin_creepage=op.spin_creepage)   # the held creepages of every run (0: none, the ids hold)
    study = study_of(runs, settings, law, base_csv, track=track, track_position=track_position)
    if normal_contact or contact_angle is not None:
        from .sweep import with_normal_contact
        study = with_normal_contact(study, contact_angle)
    shape = (len(a), len(v), len(cases))
    out = {"regime": np.full(shape, "failed", dtype=object), "family": np.full(shape, "failed", dtype=object),
           "pp": np.full(shape, math.nan), "dom": np.full(shape, math.nan), "lwa": np.full(shape, math.nan),
           "settled": np.zeros(shape, dtype=bool)}
    messages, done = [], [0]
    t0 = time.perf_counter()

    def record(index, r):
        k = np.unravel_index(index, shape)
        out["regime"][k], out["family"][k] = r["regime"], r["family"]
        out["pp"][k], out["dom"][k], out["lwa"][k] = r["peak_to_peak_velocity"], r["dominant_hz"], r["lwa_dba"]
        out["settled"][k] = bool(r["settled"])
        if r["status"] != "ok":
            messages.append(f"alpha = {a[k[0]]:g} rad, speed = {v[k[1]]:g} m/s, {ics[k[2]]}: {r['message']}")
        done[0] += 1
        if progress:
            progress(done[0], len(runs))

    execute([(s.index, s) for s in study.runs], study.config(), record, _run, workers=workers, scheduler=scheduler,
            client=client)
    n_states = np.array([[_count_states(out["regime"][i, j], out["pp"][i, j]) for j in range(len(v))]
                         for i in range(len(a))], dtype=int)
    return NonlinearMap(alpha=a, speed=v, initial_conditions=ics, regime=out["regime"], family=out["family"],
                        peak_to_peak_velocity=out["pp"], dominant_frequency_hz=out["dom"],
                        sound_power_level_dba=out["lwa"], settled=out["settled"], n_states=n_states,
                        settings=settings, seconds=time.perf_counter() - t0, messages=messages)


# -- command line (the `map --nonlinear` options; squeal_map.add_cli registers them) --------
def add_options(sp) -> None:
    sp.add_argument("--nonlinear", action="store_true",
                    help="nonlinear map: the time integration at every point from several initial conditions")
    sp.add_argument("--initial-conditions", dest="initial_conditions", nargs="+", metavar="CASE",
                    help=f"with --nonlinear: Table 3 cases (default {' '.join(DEFAULT_INITIAL_CONDITIONS)})")
    sp.add_argument("--duration", metavar="S", help="with --nonlinear: simulated time per run [s] (default 1)")
    sp.add_argument("--scheme", choices=("hermite", "exponential", "newmark"), default=None,
                    help="with --nonlinear: time integration (default hermite at 2.5e-5 s)")
    sp.add_argument("--dt", metavar="S", help="with --nonlinear: time step [s] (default: the scheme's)")
    sp.add_argument("--jobs", metavar="N", help="with --nonlinear: local worker processes (default: all cores)")
    sp.add_argument("--scheduler", metavar="ADDRESS", help="with --nonlinear: Dask scheduler, e.g. tcp://host:8786")


def _number(problems, option, text, lo, hi, integer=False, lo_open=False, unit=""):
    if text is None:
        return None
    try:
        x = int(text) if integer else float(text)
    except ValueError:
        problems.append(f"{option} = {text!r} is not {'an integer' if integer else 'a number'}")
        return None
    if integer:
        if not lo <= x <= hi:
            problems.append(f"{option} = {x} is outside the allowed range [{lo}, {hi}]")
    else:
        check_range(problems, option, x, lo, hi, lo_open=lo_open, unit=unit)
    return x


def cmd_nonlinear_map(args, parse_axis) -> None:
    """``map --nonlinear``: ``parse_axis(option, text)`` is the map command's MIN:MAX:N parser."""
    from .sweep import DEFAULT_DT
    p = []
    held = ("mu0", "lam", "kappa", "normal_load", "longitudinal_creepage", "spin_creepage")
    for nm in held:
        text = getattr(args, nm, None)
        if text is not None and ":" in text:
            p.append(f"--{nm.replace('_', '-')} = {text!r}: with --nonlinear only --alpha and --speed are swept; "
                     "give one value")
    duration = _number(p, "--duration", args.duration, 0.0, 100.0, lo_open=True, unit="s")
    dt = _number(p, "--dt", args.dt, 0.0, 1e-4, lo_open=True, unit="s")
    jobs = _number(p, "--jobs", args.jobs, 1, 1024, integer=True)
    if args.scheduler is not None and "://" not in args.scheduler:
        p.append(f"--scheduler = {args.scheduler!r} is not a Dask address such as tcp://host:8786")
    if p:
        raise ValidationError(p, "map")
    alpha = parse_axis("alpha", args.angle_of_attack or "0.0005:0.03:50")
    speed = parse_axis("speed", args.speed or "1:30:50")
    fixed = {nm: float(getattr(args, nm)) for nm in held if getattr(args, nm, None) is not None}
    scheme = args.scheme or "hermite"
    dt = dt or DEFAULT_DT[scheme]
    ratio = 5e-5 / dt
    if abs(ratio - round(ratio)) > 1e-6 * ratio:   # the runs are analysed on a 5e-5 s grid
        raise ValidationError([f"--dt = {dt!r} s does not divide the map's 5e-5 s sampling interval (e.g. 2.5e-5, 1e-5, "
                               "5e-6 or 1e-6 s)"], "map")
    settings = IntegrationSettings(scheme=scheme, dt=dt, duration=duration or 1.0, output_interval=5e-5).validate()
    from ..physics.analysis import too_short
    short = too_short(settings.duration, settings.output_interval, "--duration", None)
    if short:
        raise ValidationError(short, "map")
    base_csv = None
    from ..bases import load_base
    base = load_base(args.base)
    if args.base:   # a CSV file or fe-generic, as for every command that takes --base
        base_csv = base.to_csv_text()
    params = ModelParameters.for_base(base, **fixed).validate()   # the base's wheel (its file's geometry)
    beta = None
    if getattr(args, "contact_angle", None) is not None:
        values = np.atleast_1d(parse_axis("contact-angle", args.contact_angle))
        if len(values) != 1:
            raise ValidationError([f"--contact-angle = {args.contact_angle!r} with --nonlinear: give one value (the "
                                   "nonlinear map's axes are --alpha and --speed)"], "map")
        beta = float(values[0])
    coupled = bool(getattr(args, "normal_contact", False)) or beta is not None
    if coupled and not args.base:   # the shipped base has no normal shapes: say which base to give
        raise ValidationError(["--nonlinear --normal-contact needs a base with a phi_normal column: give --base "
                               "fe-generic or a base written by `wheel` or `import-modes`"], "map")
    res = nonlinear_map(alpha, speed, args.initial_conditions or DEFAULT_INITIAL_CONDITIONS, params, settings,
                        base_csv, workers=jobs, scheduler=args.scheduler, track=getattr(args, "track", None),
                        track_position=getattr(args, "track_position", None) or "mid_span", normal_contact=coupled,
                        contact_angle=beta)
    emit(res, args.out, args.json, dpi=110, tight=True)
