"""A curve negotiation as a co-simulation of connected FMUs, exchanged as SSP 1.0.

    CurvingBogie (curving.py, core/sq_curving.h)          x(t) = x0 + V t
        angle_of_attack, rolling_speed  ──►  inner_wheel, outer_wheel (CurveSquealWheel)
        normal_load_inner               ──►  inner_wheel.normal_load
        normal_load_outer               ──►  outer_wheel.normal_load

Both wheels are the squeal model (the same FMU, two instances) at their own normal load; the
outer wheel's flange contact is not modelled (the model's contact is the tread's lateral creep).
The system is written as ``SystemStructure.ssd`` (SSP 1.0: components, their parameters and the
connections) beside the FMUs, and runs

  * in libcosimpy (``CosimExecution.from_ssp_file``, fixed step), or
  * in a plain fmpy master: FMU2Slave instances stepped in lockstep with the same exchange as
    libcosim's fixed-step algorithm (outputs at t_k become the inputs of the step from t_k;
    initial values are exchanged in initialization mode),

with equal results. ``python -m squeal_model curve`` runs it for one or several radii and
writes the .ssd with its FMUs, a plot over track position and a summary.
"""
from __future__ import annotations

import math
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from xml.etree.ElementTree import Element, SubElement, indent, tostring

import numpy as np

from .curving import BogieParameters, Route, bogie_route_parameters
from .parameters import ValidationError, check_range

__all__ = ["CurveRun", "write_ssd", "run_curve", "WHEELS", "FLATNESS_MRAD"]

WHEELS = ("inner_wheel", "outer_wheel")
LOADS = {"inner_wheel": "normal_load_inner", "outer_wheel": "normal_load_outer"}
RECORD_BOGIE = ("position", "angle_of_attack", "rolling_speed", "normal_load_inner", "normal_load_outer", "curvature")
RECORD_WHEEL = ("contact_velocity_rms", "squeal_frequency", "sound_power_level_a", "contact_velocity")
RECORD_BOOL = ("squeal_active",)
FLATNESS_MRAD = 5.70  # friction peak of the default law: no mode is unstable below it
SSD_NS = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC_NS = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV_NS = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"


def _bogie_parameters(route: Route, bogie: BogieParameters, speed: float) -> dict:
    return {**bogie_route_parameters(route, bogie), "speed": speed}


def _wheel_parameters(scheme: str, time_step: float) -> dict:
    return {"initial_condition": "quasi_static", "scheme": scheme, "time_step": time_step,
            "angle_of_attack": 0.0}


def write_ssd(folder, route: Route, bogie: BogieParameters, speed: float, wheel_fmu, bogie_fmu, step: float,
              stop: float, scheme: str = "newmark", time_step: float = 1e-6) -> Path:
    """Copy the two FMUs into ``folder`` and write ``SystemStructure.ssd`` (SSP 1.0) next to them."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    for src in (wheel_fmu, bogie_fmu):
        if Path(src).resolve() != (folder / Path(src).name).resolve():
            shutil.copy2(src, folder / Path(src).name)
    q = lambda ns, tag: f"{{{ns}}}{tag}"  # noqa: E731
    from xml.etree.ElementTree import register_namespace
    for prefix, ns in (("ssd", SSD_NS), ("ssc", SSC_NS), ("ssv", SSV_NS)):
        register_namespace(prefix, ns)
    root = Element(q(SSD_NS, "SystemStructureDescription"), {"version": "1.0", "name": "CurveNegotiation"})
    system = SubElement(root, q(SSD_NS, "System"), {"name": "curve_negotiation"})
    elements = SubElement(system, q(SSD_NS, "Elements"))

    def component(name, fmu, outputs, inputs, params):
        c = SubElement(elements, q(SSD_NS, "Component"), {"name": name, "source": Path(fmu).name,
                                                          "type": "application/x-fmu-sharedlibrary"})
        conns = SubElement(c, q(SSD_NS, "Connectors"))
        for kind, names in (("output", outputs), ("input", inputs)):
            for n in names:
                SubElement(SubElement(conns, q(SSD_NS, "Connector"), {"name": n, "kind": kind}), q(SSC_NS, "Real"))
        values = SubElement(SubElement(SubElement(c, q(SSD_NS, "ParameterBindings")), q(SSD_NS, "ParameterBinding")),
                            q(SSD_NS, "ParameterValues"))
        pset = SubElement(SubElement(values, q(SSV_NS, "ParameterSet"), {"version": "1.0", "name": f"{name}_parameters"}),
                          q(SSV_NS, "Parameters"))
        for k, v in params.items():
            par = SubElement(pset, q(SSV_NS, "Parameter"), {"name": k})
            if isinstance(v, str):
                SubElement(par, q(SSV_NS, "String"), {"value": v})
            else:
                SubElement(par, q(SSV_NS, "Real"), {"value": repr(float(v))})

    component("bogie", bogie_fmu, ["angle_of_attack", "rolling_speed", "normal_load_inner", "normal_load_outer"], [],
              _bogie_parameters(route, bogie, speed))
    for w in WHEELS:
        component(w, wheel_fmu, [], ["angle_of_attack", "rolling_speed", "normal_load"],
                  _wheel_parameters(scheme, time_step))
    connections = SubElement(system, q(SSD_NS, "Connections"))
    for w in WHEELS:
        for start, end in (("angle_of_attack", "angle_of_attack"), ("rolling_speed", "rolling_speed"),
                           (LOADS[w], "normal_load")):
            SubElement(connections, q(SSD_NS, "Connection"), {"startElement": "bogie", "startConnector": start,
                                                              "endElement": w, "endConnector": end})
    SubElement(root, q(SSD_NS, "DefaultExperiment"), {"startTime": "0.0", "stopTime": repr(float(stop))})
    indent(root, "  ")
    path = folder / "SystemStructure.ssd"
    path.write_bytes(b'<?xml version="1.0" encoding="UTF-8"?>\n' + tostring(root, encoding="utf-8") + b"\n")
    (folder / "communication_step.txt").write_text(f"{step!r}\n")
    return path


@dataclass(eq=False)
class CurveRun:
    """A curve negotiation: records at every communication point (time [s]; bogie outputs;
    per wheel contact_velocity_rms [m/s], squeal_frequency [Hz], sound_power_level_a
    [dB(A) re 1 pW], contact_velocity [m/s], squeal_active)."""
    route: Route
    speed: float
    time: np.ndarray
    bogie: dict
    wheels: dict
    master: str
    folder: Path | None = None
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
        the squealing stretch), max_sound_power_level_dba, max_angle_of_attack_rad."""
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
                "squealing_wheel": who, "master": self.master}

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
                        f"{1e3 * self.route.cant:g} mm ({self.master})")
        fig.tight_layout()
        if path:
            fig.savefig(path, dpi=110)
            plt.close(fig)
        return fig


def _check(route: Route, bogie: BogieParameters, speed: float, step: float, time_step: float, scheme: str):
    p = route.problems("") + bogie.problems("")
    check_range(p, "speed", speed, 0.0, 100.0, lo_open=True, unit="m/s")
    check_range(p, "step", step, 0.0, 0.1, lo_open=True, unit="s")
    if scheme not in ("newmark", "exponential"):
        p.append(f"scheme = {scheme!r} is not one of newmark, exponential")
    if not p:
        r = step / time_step
        if abs(r - round(r)) > 1e-6 * r or round(r) < 1:
            p.append(f"step = {step!r} s is not a positive integer multiple of the wheel's time_step = {time_step!r} s")
    if p:
        raise ValidationError(p, "curve negotiation")


def _fmus(folder):
    from .fmu_build import build_all, default_fmu_path, is_stale
    paths = {k: default_fmu_path(k) for k in ("fmi2", "bogie")}
    if any(is_stale(paths[k], k) for k in paths):
        built = build_all(paths["fmi2"].parent, quiet=True, kinds=("fmi2", "bogie"))
        paths = {k: built[k] for k in paths}
    return paths["fmi2"], paths["bogie"]


def run_curve(route: Route = Route(tangent_length=20.0, transition_length=10.0, curve_length=60.0),
              bogie: BogieParameters = BogieParameters(), speed: float = 30.0 / 3.6, folder=None,
              master: str = "libcosim", step: float = 1e-3, scheme: str = "newmark", time_step: float = 1e-6,
              fmus=None) -> CurveRun:
    """Run the coupled co-simulation over the route (``master``: "libcosim" or "fmpy")."""
    _check(route, bogie, speed, step, time_step, scheme)
    if master not in ("libcosim", "fmpy"):
        raise ValidationError([f"master = {master!r} is not one of libcosim, fmpy"], "curve negotiation")
    import tempfile
    folder = Path(folder) if folder else Path(tempfile.mkdtemp(prefix="squeal_curve_"))
    wheel_fmu, bogie_fmu = fmus or _fmus(folder)
    stop = route.length / speed
    n = int(math.floor(stop / step + 1e-9))
    ssd = write_ssd(folder, route, bogie, speed, wheel_fmu, bogie_fmu, step, n * step, scheme, time_step)
    runner = _run_libcosim if master == "libcosim" else _run_fmpy
    time, rec = runner(ssd.parent, route, bogie, speed, step, n, scheme, time_step)
    return CurveRun(route=route, speed=speed, time=time, bogie={k: rec[("bogie", k)] for k in RECORD_BOGIE},
                    wheels={w: {k: rec[(w, k)] for k in RECORD_WHEEL + RECORD_BOOL} for w in WHEELS},
                    master=master, folder=ssd.parent)


def _run_libcosim(folder, route, bogie, speed, step, n, scheme, time_step):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    log_output_level(CosimLogLevel.WARNING)  # libcosim's debug chatter would fill stdout
    ns = int(round(step * 1e9))
    ex = CosimExecution.from_ssp_file(str(folder / "SystemStructure.ssd"), step_size=ns)
    names = {s.name.decode(): s.index for s in ex.slave_infos()}
    obs = CosimObserver.create_last_value()
    ex.add_observer(observer=obs)
    refs = {}
    for comp, idx in names.items():
        refs[comp] = {v.name.decode(): v.reference for v in ex.slave_variables(idx)}
    rec = {}
    keys_b = [refs["bogie"][k] for k in RECORD_BOGIE]
    keys_w = {w: [refs[w][k] for k in RECORD_WHEEL] for w in WHEELS}
    bools = {w: [refs[w][k] for k in RECORD_BOOL] for w in WHEELS}
    out_b = np.empty((n, len(keys_b)))
    out_w = {w: np.empty((n, len(RECORD_WHEEL))) for w in WHEELS}
    out_s = {w: np.empty((n, 1), dtype=bool) for w in WHEELS}
    for k in range(n):
        if not ex.step(step_count=1):
            raise ValidationError([f"libcosim stopped at step {k}: a slave failed"], "curve negotiation")
        out_b[k] = obs.last_real_values(names["bogie"], keys_b)
        for w in WHEELS:
            out_w[w][k] = obs.last_real_values(names[w], keys_w[w])
            out_s[w][k] = obs.last_boolean_values(names[w], bools[w])
    for j, key in enumerate(RECORD_BOGIE):
        rec[("bogie", key)] = out_b[:, j]
    for w in WHEELS:
        for j, key in enumerate(RECORD_WHEEL):
            rec[(w, key)] = out_w[w][:, j]
        rec[(w, "squeal_active")] = out_s[w][:, 0]
    return np.arange(1, n + 1) * step, rec


def _run_fmpy(folder, route, bogie, speed, step, n, scheme, time_step):
    """FMU2Slave instances in lockstep: outputs at t_k set as inputs, then every FMU steps."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    comps = {"bogie": (folder / "CurvingBogie.fmu", _bogie_parameters(route, bogie, speed))}
    for w in WHEELS:
        comps[w] = (folder / "CurveSquealWheel.fmu", _wheel_parameters(scheme, time_step))
    slaves, vrs, dirs = {}, {}, []
    try:
        for name, (fmu, params) in comps.items():
            md = read_model_description(str(fmu))
            d = extract(str(fmu))
            dirs.append(d)
            s = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier,
                          instanceName=name)
            s.instantiate()
            vr = {v.name: v.valueReference for v in md.modelVariables}
            for k, v in params.items():
                (s.setString if isinstance(v, str) else s.setReal)([vr[k]], [v])
            s.setupExperiment(startTime=0.0)
            s.enterInitializationMode()
            slaves[name], vrs[name] = s, vr
        b = slaves["bogie"]
        links = {w: ([vrs["bogie"][k] for k in ("angle_of_attack", "rolling_speed", LOADS[w])],
                     [vrs[w][k] for k in ("angle_of_attack", "rolling_speed", "normal_load")]) for w in WHEELS}

        def exchange():
            for w in WHEELS:
                src, dst = links[w]
                slaves[w].setReal(dst, b.getReal(src))

        exchange()  # initial values, in initialization mode
        for s in slaves.values():
            s.exitInitializationMode()
        keys_b = [vrs["bogie"][k] for k in RECORD_BOGIE]
        keys_w = {w: [vrs[w][k] for k in RECORD_WHEEL] for w in WHEELS}
        out_b = np.empty((n, len(keys_b)))
        out_w = {w: np.empty((n, len(RECORD_WHEEL))) for w in WHEELS}
        out_s = {w: np.empty(n, dtype=bool) for w in WHEELS}
        ns = int(round(step * 1e9))  # libcosim's clock: integer nanoseconds, converted to seconds
        for k in range(n):
            if k:
                exchange()
            t0, t1 = (k * ns) / 1e9, ((k + 1) * ns) / 1e9  # the step is the difference of its ends
            for s in slaves.values():
                s.doStep(currentCommunicationPoint=t0, communicationStepSize=t1 - t0)
            out_b[k] = b.getReal(keys_b)
            for w in WHEELS:
                out_w[w][k] = slaves[w].getReal(keys_w[w])
                out_s[w][k] = slaves[w].getBoolean([vrs[w]["squeal_active"]])[0]
        for s in slaves.values():
            s.terminate()
    finally:
        for s in slaves.values():
            s.freeInstance()
        for d in dirs:
            shutil.rmtree(d, ignore_errors=True)
    rec = {("bogie", key): out_b[:, j] for j, key in enumerate(RECORD_BOGIE)}
    for w in WHEELS:
        for j, key in enumerate(RECORD_WHEEL):
            rec[(w, key)] = out_w[w][:, j]
        rec[(w, "squeal_active")] = out_s[w]
    return np.arange(1, n + 1) * step, rec
