"""A curve negotiation as a co-simulation of connected FMUs, exchanged as an SSP 1.0 archive.

    CurvingBogie (curving.py, core/sq_curving.h)          x(t) = x0 + V t   (t to 1 ns)
        angle_of_attack, rolling_speed  ──►  inner_wheel, outer_wheel (CurveSquealWheel)
        normal_load_inner               ──►  inner_wheel.normal_load
        normal_load_outer               ──►  outer_wheel.normal_load

With ``creepages`` (``curve --creepages``) the bogie's longitudinal creepages go to the wheels too:

        longitudinal_creepage_inner     ──►  inner_wheel.longitudinal_creepage
        longitudinal_creepage_outer     ──►  outer_wheel.longitudinal_creepage

(the combined creep law; curving.py eq. (6)). Off by default: the bogie's creepage is the linear
tread-contact estimate lambda y1 / r0 - b0 k, and in flange contact (R below ~500 m for the default
bogie) the outer wheel's rolling radius is its profile's at the flange root, not r0 + lambda y0, so
the estimate is the weakest where it matters most; and a held xi of ~0.003 makes the 11 mrad point
stable (docs/mode_coupling.md). With it on, the curve says what the combined law makes of that
estimate.

Both wheels are the squeal model (the same FMU, two instances) at their own normal load; the
outer wheel's flange contact is not modelled (the model's contact is the tread's lateral creep).
The system is written as one ``.ssp`` archive (ssp.py: SystemStructure.ssd with the FMUs under
``resources/``, the stop time in the DefaultExperiment, the communication step in the OSP
annotation, every component's values in a parameter set named ``initialValues``). The wheels'
parameter set names the scheme and the internal step explicitly (``scheme``, ``time_step``: by
default the FMUs' co-simulation scheme of the variable table at its step, ``DEFAULT_DT``), so an
archive does not depend on the defaults of the FMU that runs it. The archive runs in libcosim, ecos or fmpy, each reading it itself
(ssp_run.py), with equal results. ``python -m squeal_model curve`` runs it for one or several radii
and writes the archive, a plot over track position and a summary.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..physics.curving import BogieParameters, Route, bogie_route_parameters
from ..parameters import ValidationError, check_range
from ..variables import WHEEL
from .ssp import PARAMETER_SET, Component, Connector, Experiment, SystemStructure, write_ssp

__all__ = ["CurveRun", "curve_system", "write_curve_ssp", "run_curve", "WHEELS", "FLATNESS_MRAD", "CURVE_SCHEME",
           "default_time_step", "step_problems", "PARAMETER_SET"]

WHEELS = ("inner_wheel", "outer_wheel")
LOADS = {"inner_wheel": "normal_load_inner", "outer_wheel": "normal_load_outer"}
RECORD_BOGIE = ("position", "angle_of_attack", "rolling_speed", "normal_load_inner", "normal_load_outer", "curvature")
RECORD_WHEEL = ("contact_velocity_rms", "squeal_frequency", "sound_power_level_a", "contact_velocity")
RECORD_BOOL = ("squeal_active",)
FLATNESS_MRAD = 5.70  # friction peak of the default law: no mode is unstable below it
# the curve's default: the wheel FMUs' co-simulation default (the variable table's scheme, at its
# own default step, DEFAULT_DT): docs/exponential.md, more accurate than Newmark at 1e-6 s
CURVE_SCHEME = WHEEL.var("scheme").start
BOGIE_OUTPUTS = ("angle_of_attack", "rolling_speed", "normal_load_inner", "normal_load_outer")
WHEEL_INPUTS = ("angle_of_attack", "rolling_speed", "normal_load")
CREEPAGES = {"inner_wheel": "longitudinal_creepage_inner", "outer_wheel": "longitudinal_creepage_outer"}


def default_time_step(scheme: str) -> float:
    """The wheels' internal step [s] when none is given: the scheme's own default (``DEFAULT_DT``
    of sweep.py, what ``run`` uses: 1e-6 s with newmark, 1e-5 s with exponential, 2.5e-5 s with hermite)."""
    from .sweep import DEFAULT_DT
    if scheme not in DEFAULT_DT:
        raise ValidationError([f"scheme = {scheme!r} is not one of {', '.join(DEFAULT_DT)}"], "curve negotiation")
    return DEFAULT_DT[scheme]


def _bogie_parameters(route: Route, bogie: BogieParameters, speed: float) -> dict:
    return {**bogie_route_parameters(route, bogie), "speed": speed}


def _wheel_parameters(scheme: str, time_step: float, wheel: dict | None = None) -> dict:
    p = {"initial_condition": "quasi_static", "scheme": scheme, "time_step": time_step}   # inputs: connected
    p.update(wheel or {})
    return p


def preflight(wheel_fmu, scheme: str, time_step: float, wheel: dict | None = None, step: float = 1e-3) -> None:
    """Set the wheel FMU up once, by itself in fmpy (one communication step), with the curve's wheel
    parameters: a ValidationError with the FMU's own messages when it refuses them (a base without normal
    shapes for normal_contact, a track it does not carry), before any master runs the archive. libcosim
    ends the whole process when an FMU fails its initialization (a C++ exception it does not catch).
    The messages are fmpy's default logger's lines, captured from stdout: a custom logger would stay
    behind in fmpy's logger proxy for the process's later FMUs."""
    import contextlib
    import io

    from fmpy import simulate_fmu
    out = io.StringIO()
    try:
        with contextlib.redirect_stdout(out):
            simulate_fmu(str(wheel_fmu), start_values=_wheel_parameters(scheme, time_step, wheel), stop_time=step,
                         output_interval=step)
    except Exception as exc:  # noqa: BLE001 - any failure of the set-up: the FMU's messages
        said, keep = [], False   # each "[ERROR] ..." message with its continuation lines
        for ln in out.getvalue().splitlines():
            if ln.startswith("["):
                keep = ln.startswith(("[ERROR]", "[FATAL]"))
                if keep:
                    said.append(ln.split("] ", 1)[-1])
            elif keep:
                said[-1] += "\n" + ln
        text = "; ".join(dict.fromkeys(said)) or f"{type(exc).__name__}: {exc}"
        raise ValidationError([f"the wheel FMU {Path(wheel_fmu).name} refuses the curve's wheel parameters: {text}"],
                              "curve negotiation") from None


def curve_system(route: Route, bogie: BogieParameters, speed: float, wheel_fmu, bogie_fmu, step: float, stop: float,
                 scheme: str = CURVE_SCHEME, time_step: float | None = None, wheel: dict | None = None,
                 name: str = "CurveNegotiation", creepages: bool = False) -> SystemStructure:
    """The curve negotiation as an SSP system: the bogie's outputs connected to both wheels' inputs,
    the bogie's route and speed and the wheels' ``scheme``, ``time_step`` [s] (default: the
    scheme's), quasi-static start and ``wheel`` (further wheel parameters, FMU variable names) as
    parameter values, the experiment from 0 to ``stop`` [s] at the communication ``step`` [s]."""
    time_step = default_time_step(scheme) if time_step is None else time_step
    outs = BOGIE_OUTPUTS + (tuple(CREEPAGES.values()) if creepages else ())
    ins = WHEEL_INPUTS + (("longitudinal_creepage",) if creepages else ())
    comps = [Component("bogie", bogie_fmu, tuple(Connector(n, "output") for n in outs),
                       _bogie_parameters(route, bogie, speed))]
    comps += [Component(w, wheel_fmu, tuple(Connector(n, "input") for n in ins),
                        _wheel_parameters(scheme, time_step, wheel)) for w in WHEELS]
    conns = tuple(("bogie", a, w, b) for w in WHEELS
                  for a, b in (("angle_of_attack", "angle_of_attack"), ("rolling_speed", "rolling_speed"),
                               (LOADS[w], "normal_load"))
                  + (((CREEPAGES[w], "longitudinal_creepage"),) if creepages else ()))
    return SystemStructure(name, tuple(comps), conns, Experiment(0.0, stop, step))


def write_curve_ssp(path, route: Route, bogie: BogieParameters, speed: float, wheel_fmu, bogie_fmu, step: float,
                    stop: float, scheme: str = CURVE_SCHEME, time_step: float | None = None,
                    wheel: dict | None = None, creepages: bool = False) -> Path:
    """Write the curve negotiation as the SSP archive ``path`` (``<name>.ssp``, see curve_system)."""
    return write_ssp(path, curve_system(route, bogie, speed, wheel_fmu, bogie_fmu, step, stop, scheme, time_step,
                                        wheel, creepages=creepages))


@dataclass(eq=False)
class CurveRun:
    """A curve negotiation: records at every communication point (time [s], as the master counts
    it; bogie outputs; per wheel contact_velocity_rms [m/s], squeal_frequency [Hz],
    sound_power_level_a [dB(A) re 1 pW], contact_velocity [m/s], squeal_active); ``master``,
    ``archive`` (the .ssp it ran), the wheels' ``scheme`` and ``time_step`` [s], the
    communication ``step`` [s]."""
    route: Route
    speed: float
    time: np.ndarray
    bogie: dict
    wheels: dict
    master: str
    folder: Path | None = None
    archive: Path | None = None
    scheme: str = CURVE_SCHEME
    time_step: float | None = None
    step: float | None = None
    extra: dict = field(default_factory=dict)

    @property
    def curve_start(self) -> float:
        """Where the track starts to curve (start of the entry transition) [m]."""
        return float(self.route.tangent_length)

    def squealing(self, wheel: str, level_dba: float = 90.0) -> np.ndarray:
        """Where ``wheel`` squeals: squeal_active and a radiated L_WA of at least ``level_dba``
        [dB(A) re 1 pW]. (squeal_active alone also fires on the slow quasi-static drift of the
        wheelset modes in a transition, which radiates little: a few tens of dB(A).)"""
        d = self.wheels[wheel]
        return d["squeal_active"].astype(bool) & (d["sound_power_level_a"] >= level_dba)

    def summary(self, level_dba: float = 90.0) -> dict:
        """radius_m, speed_kmh, squeal, onset_position_m (first position where a wheel squeals,
        see :meth:`squealing`), curve_start_m, squeal_frequency_hz (median over the second half of
        the squealing stretch), max_sound_power_level_dba, max_angle_of_attack_rad; and how it ran:
        squealing_wheel, master, scheme, time_step_s (the wheels' internal step [s]),
        communication_step_s [s], ssp (the archive); with the coupled normal contact (the wheels'
        normal_force recorded) normal_force_range_n: per wheel [min, max] [N]."""
        x = self.bogie["position"]
        onset, frequency, who = None, None, None
        for w in WHEELS:
            act = self.squealing(w, level_dba)
            if act.any():
                k = int(np.argmax(act))
                if onset is None or x[k] < onset:
                    onset, who = float(x[k]), w
        if who is not None:
            act = self.squealing(who, level_dba)
            f = self.wheels[who]["squeal_frequency"][act]
            frequency = float(np.median(f[len(f) // 2:])) if len(f) else None
        lwa = max(float(np.max(self.wheels[w]["sound_power_level_a"])) for w in WHEELS)
        return {"radius_m": float(self.route.radius), "speed_kmh": round(self.speed * 3.6, 6),
                "squeal": onset is not None, "onset_position_m": onset, "curve_start_m": self.curve_start,
                "squeal_frequency_hz": frequency,
                "max_sound_power_level_dba": lwa if onset is not None else max(lwa, 0.0),
                "max_angle_of_attack_rad": float(np.max(self.bogie["angle_of_attack"])),
                "squealing_wheel": who, "master": self.master, "scheme": self.scheme,
                "time_step_s": self.time_step, "communication_step_s": self.step,
                "ssp": None if self.archive is None else str(self.archive),
                **({"normal_force_range_n": {w: [float(np.min(self.wheels[w]["normal_force"])),
                                                 float(np.max(self.wheels[w]["normal_force"]))] for w in WHEELS}}
                   if "normal_force" in self.wheels[WHEELS[0]] else {})}

    def plot(self, path=None):
        """alpha, contact_velocity_rms, squeal_frequency and L_WA over track position."""
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        x = self.bogie["position"]
        fig, ax = plt.subplots(4, 1, figsize=(9, 9), sharex=True)
        ax[0].plot(x, 1e3 * self.bogie["angle_of_attack"], color="k")
        ax[0].axhline(FLATNESS_MRAD, ls=":", color="grey", label="friction peak 5.70 mrad")
        ax[0].set_ylabel("alpha [mrad]")
        ax[0].legend(loc="lower right")
        for w in WHEELS:
            d = self.wheels[w]
            ax[1].semilogy(x, np.maximum(d["contact_velocity_rms"], 1e-9), label=w.replace("_", " "))
            ax[2].plot(x, np.where(d["squeal_active"], d["squeal_frequency"], np.nan), ".", ms=2)
            ax[3].plot(x, d["sound_power_level_a"])
        ax[1].set_ylabel("u_dot rms [m/s]")
        ax[1].legend(loc="lower right")
        ax[2].set_ylabel("squeal f [Hz]")
        ax[3].set_ylabel("L_WA [dB(A)]")
        ax[3].set_xlabel("track position of the leading axle [m]")
        for a in ax:
            a.axvline(self.curve_start, color="tab:red", lw=0.8)
            a.axvline(self.route.tangent_length + self.route.transition_length, color="tab:red", lw=0.8, ls="--")
            a.grid(alpha=0.3)
        ax[0].set_title(f"R = {self.route.radius:g} m, V = {self.speed * 3.6:.4g} km/h, cant = "
                        f"{1e3 * self.route.cant:g} mm ({self.master}; {self.scheme}, dt = {self.time_step:g} s)")
        fig.tight_layout()
        if path:
            fig.savefig(path, dpi=110)
            plt.close(fig)
        return fig


def _time_step_range():
    from ..variables import WHEEL
    v = WHEEL.var("time_step")  # the FMU's range: the one the wheel checks
    return v.min, v.max, v.lo_open, v.hi_open


def step_problems(step: float, time_step: float | None, scheme: str, names: dict | None = None) -> list[str]:
    """The problems of a communication ``step`` [s], the wheels' internal ``time_step`` [s] (the
    FMU's range; the wheel FMU takes any ``step``: floor(step / time_step) internal steps and one of
    the rest) and ``scheme``, one message each; ``names`` maps step, time_step, scheme to the names
    the caller knows them by."""
    from .sweep import DEFAULT_DT
    n = {"step": "step", "time_step": "time_step", "scheme": "scheme", **(names or {})}
    p: list[str] = []
    check_range(p, n["step"], step, 0.0, 0.1, lo_open=True, unit="s")
    if scheme not in DEFAULT_DT:
        p.append(f"{n['scheme']} = {scheme!r} is not one of {', '.join(DEFAULT_DT)}")
    if time_step is not None:
        lo, hi, lo_open, hi_open = _time_step_range()
        check_range(p, n["time_step"], time_step, lo, hi, lo_open=lo_open, hi_open=hi_open, unit="s")
    return p


def _check(route: Route, bogie: BogieParameters, speed: float, step: float, time_step: float | None, scheme: str):
    p = route.problems("") + bogie.problems("")
    check_range(p, "speed", speed, 0.0, 100.0, lo_open=True, unit="m/s")
    p += step_problems(step, time_step, scheme)
    if p:
        raise ValidationError(p, "curve negotiation")


def _fmus(folder=None):
    from ..fmu.build import build_all, default_fmu_path, is_stale
    paths = {k: default_fmu_path(k) for k in ("fmi2", "bogie")}
    if any(is_stale(paths[k], k) for k in paths):
        built = build_all(paths["fmi2"].parent, quiet=True, kinds=("fmi2", "bogie"))
        paths = {k: built[k] for k in paths}
    return paths["fmi2"], paths["bogie"]


def _check_wheel_inputs(res, master: str, creepages: bool = False) -> None:
    """The inputs the bogie gave the wheels stayed in the wheel FMU's ranges. libcosim and the fmpy
    master stop with an error when a wheel refuses one; ecos steps on with that wheel's outputs
    frozen, so a run would otherwise read as a valid result: an error naming the input and where."""
    p = []
    for src, var in [("angle_of_attack", "angle_of_attack"), ("rolling_speed", "rolling_speed")] + \
            [(LOADS[w], "normal_load") for w in WHEELS] + \
            ([(CREEPAGES[w], "longitudinal_creepage") for w in WHEELS] if creepages else []):   # write_curve_ssp's
        v, x = WHEEL.var(var), np.asarray(res[("bogie", src)], float)
        bad = np.flatnonzero(~((x >= v.min) & (x <= v.max)))
        if len(bad):
            k = int(bad[0])
            p.append(f"the bogie's {src} = {x[k]:.6g} {v.unit} at t = {float(res.time[k]):.6g} s is outside the wheel "
                     f"FMU's {var} range [{v.min:g}, {v.max:g}] {v.unit}: the wheels stopped there ({master}); a "
                     "smaller speed or a larger radius keeps them running")
    if p:
        raise ValidationError(p, "curve negotiation")


def run_curve(route: Route = Route(tangent_length=20.0, transition_length=10.0, curve_length=60.0),
              bogie: BogieParameters = BogieParameters(), speed: float = 30.0 / 3.6, folder=None,
              master: str = "libcosim", step: float = 1e-3, scheme: str = CURVE_SCHEME, time_step: float | None = None,
              fmus=None, wheel: dict | None = None, name: str | None = None, creepages: bool = False) -> CurveRun:
    """Write the curve negotiation as ``folder/<name>.ssp`` (default name ``curve_R<radius>``) and
    run that archive in ``master`` (one of ssp_run.MASTERS: libcosim, ecos, fmpy). ``time_step``
    [s]: the wheels' internal step, default the scheme's (:func:`default_time_step`); ``wheel``:
    further wheel parameters (FMU variable names) for both wheels; ``creepages``: the bogie's
    longitudinal creepages connected to the wheels (module docstring)."""
    from .ssp_run import MASTERS, run_ssp
    from .sweep import DEFAULT_DT
    time_step = DEFAULT_DT.get(scheme) if time_step is None else time_step  # None: a bad scheme, reported below
    _check(route, bogie, speed, step, time_step, scheme)
    if master not in MASTERS:
        raise ValidationError([f"master = {master!r} is not one of {', '.join(MASTERS)}"], "curve negotiation")
    from ..scratch import scratch_dir
    folder = Path(folder) if folder else Path(scratch_dir("squeal_curve_"))   # removed when the process ends
    wheel_fmu, bogie_fmu = fmus or _fmus(folder)
    preflight(wheel_fmu, scheme, time_step, wheel, step)
    stop = route.length / speed
    n = int(math.floor(stop / step + 1e-9))
    archive = write_curve_ssp(folder / f"{name or f'curve_R{route.radius:g}'}.ssp", route, bogie, speed, wheel_fmu,
                              bogie_fmu, step, n * step, scheme, time_step, wheel, creepages=creepages)
    record = RECORD_BOGIE + (tuple(CREEPAGES.values()) if creepages else ())
    # with the coupled normal contact the wheels' normal force too (the Hertz force of their motion)
    rw = RECORD_WHEEL + RECORD_BOOL + (("normal_force",) if (wheel or {}).get("normal_contact") else ())
    res = run_ssp(archive, master, {"bogie": record, **{w: rw for w in WHEELS}})
    _check_wheel_inputs(res, master, creepages)
    return CurveRun(route=route, speed=speed, time=res.time, bogie={k: res[("bogie", k)] for k in record},
                    wheels={w: {k: res[(w, k)] for k in rw} for w in WHEELS},
                    master=master, folder=folder, archive=archive, scheme=scheme, time_step=time_step, step=step)
