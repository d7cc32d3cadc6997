"""CurveSquealWheel: the pythonfmu (FMI 2.0 co-simulation) slave of the curve squeal model.

Thin by design: it registers the variables of the table the build wrote into the FMU's
resources (variables.json: names, units, min/max, starts, descriptions) and maps every call
onto the C core compiled into the FMU's resources (sqcore_linux64.so, loaded with ctypes from
this instance's own resources folder): the same model, data and numbers as the native FMUs.
It imports nothing from the host's ``squeal_model`` and needs no numpy. The build names this
module after its token, so two FMU builds in one process never share a slave module.
Errors are logged (Fmi2Status.error) and do_step returns False: the master sees fmi2Discard;
no exception escapes to become fmi2Fatal.

What pythonfmu 0.7's C++ wrapper allows, and how this slave stays strict within it:
- a Python call returns no status: a setter, setFMUstate or a call out of sequence cannot answer
  fmi2Error, and an exception becomes fmi2Fatal after the wrapper has released the slave (the next
  call then crashes the host). So nothing raises here. A refused value or state, or a failed
  set-up, is logged as an error and stops the instance: every later doStep is fmi2Discard naming
  it, until a setFMUstate that succeeds (the native FMUs answer fmi2Error at once and a master
  stops there); a call out of the call sequence is logged and does nothing (doStep: fmi2Discard);
- the wrapper passes each message to the master's logger as a printf format, so every '%' is
  doubled here; it forwards messages only when logging is on (fmi2Instantiate's loggingOn);
- it runs no FMI state machine, so this slave keeps the phase (instantiated, initialization
  mode, stepping, terminated) and refuses a call out of it; fmi2Reset makes a new slave object;
- setup_experiment receives the stop time (None when not defined): the core refuses a step that
  ends after it, as in the native FMI 2.0 FMU, but as fmi2Discard.
"""
import ctypes
import json
import os
from xml.etree.ElementTree import Element, SubElement

from pythonfmu import Boolean, Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Integer, Real, String
from pythonfmu.default_experiment import DefaultExperiment
from pythonfmu.enums import Fmi2Status

LOG_FN = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_int, ctypes.c_char_p)
_LIBS = {}  # build token -> loaded core library: once per build, however many unzip folders
_PHASES = ("instantiated", "initialization mode", "stepping", "terminated")


def _fmt_safe(text):
    """The message as a printf format that prints it (pythonfmu hands it to the logger as one)."""
    return str(text).replace("%", "%%")


def _resources_dir(kwargs):
    res = kwargs.get("resources")
    return res if res else os.path.dirname(os.path.abspath(__file__))


def _table(resources):
    with open(os.path.join(resources, "variables.json"), encoding="utf-8") as fh:
        return json.load(fh)


def _library(resources):
    path = os.path.join(resources, "sqcore_linux64.so")
    with open(os.path.join(resources, "token.txt"), encoding="utf-8") as fh:
        token = fh.read().strip()
    lib = _LIBS.get(token)
    if lib is None:
        lib = ctypes.CDLL(path)  # stays mapped after fmpy deletes the folder it came from
        vp, d, i, s = ctypes.c_void_p, ctypes.c_double, ctypes.c_int, ctypes.c_char_p
        for name, res, args in (("sq_capi_new", vp, [LOG_FN, vp]), ("sq_capi_free", None, [vp]),
                                ("sq_capi_set_real", i, [vp, i, d]), ("sq_capi_get_real", d, [vp, i]),
                                ("sq_capi_get_boolean", i, [vp, i]), ("sq_capi_set_boolean", i, [vp, i, i]), ("sq_capi_set_string", i, [vp, i, s]),
                                ("sq_capi_get_string", s, [vp, i]), ("sq_capi_reset", None, [vp]),
                                ("sq_capi_init", i, [vp, d]), ("sq_capi_step", i, [vp, d, d]),
                                ("sq_capi_set_stop_time", None, [vp, d]), ("sq_capi_init_outputs", i, [vp, d]),
                                ("sq_capi_state_size", ctypes.c_size_t, [vp]),
                                ("sq_capi_serialize", i, [vp, ctypes.c_char_p, ctypes.c_size_t]),
                                ("sq_capi_deserialize", i, [vp, ctypes.c_char_p, ctypes.c_size_t]),
                                ("sq_capi_token", s, []), ("sq_capi_n_vars", i, []), ("sq_capi_var_name", s, [i])):
            f = getattr(lib, name)
            f.restype, f.argtypes = res, args
        if lib.sq_capi_token().decode() != token:
            raise RuntimeError(f"{path} is not the core library of this FMU build")
        _LIBS[token] = lib
    return lib


class UnitReal(Real):
    """Real with unit, min and max attributes (pythonfmu 0.7 has no unit argument)."""

    def __init__(self, name, unit=None, min=None, max=None, **kwargs):
        super().__init__(name, **kwargs)
        self._unit, self._min, self._max = unit, min, max

    def to_xml(self):
        node = super().to_xml()
        real = node.find("Real")
        if self._unit and self._unit != "":
            real.set("unit", self._unit)
        if self._min is not None:
            real.set("min", repr(float(self._min)))
        if self._max is not None:
            real.set("max", repr(float(self._max)))
        return node


class CurveSquealWheel(Fmi2Slave):
    author = "squeal_model developers"
    description = "Railway curve squeal (Arango Montoya et al., Appl. Sci. 2025): the C core through pythonfmu"


    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        resources = _resources_dir(kwargs)
        self._table = _table(resources)
        # the version and the DefaultExperiment of the one variable table (variables.py)
        self.version = self._table["version"]
        self.default_experiment = DefaultExperiment(*self._table["default_experiment"])
        self._lib = _library(resources)
        self._log_cb = LOG_FN(self._on_log)  # kept: the core calls it for as long as the instance lives
        self._m = self._lib.sq_capi_new(self._log_cb, None)
        if not self._m:
            raise MemoryError("the core could not create an instance")
        self._failed = None      # the core's last error message
        self._refused = None     # the first refused call since the last good setFMUstate: stops doStep
        self._phase = _PHASES[0]
        self._start_time = 0.0
        self._vr = {}
        names = [self._lib.sq_capi_var_name(i).decode() for i in range(self._lib.sq_capi_n_vars())]
        table = self._table["variables"]
        if names != [v["name"] for v in table]:
            raise RuntimeError("variables.json does not match the core library of this FMU")
        C, V, I = Fmi2Causality, Fmi2Variability, Fmi2Initial
        lib, m = self._lib, self._m
        for vr, v in enumerate(table):
            name, kind, caus = v["name"], v["type"], v["causality"]
            self._vr[name] = vr
            causality = {"input": C.input, "output": C.output, "parameter": C.parameter}[caus]
            variability = V.fixed if caus == "parameter" else (V.discrete if kind == "Boolean" else V.continuous)
            # outputs are calculated: in initialization mode from the values set so far (_get)
            extra = {"initial": I.calculated} if caus == "output" else {}
            if kind == "Real":
                getter = (lambda vr=vr: lib.sq_capi_get_real(m, vr))
                setter = None if caus == "output" else (lambda x, vr=vr: lib.sq_capi_set_real(m, vr, float(x)) == 0)
                self.register_variable(UnitReal(name, v["unit"], v["min"], v["max"], causality=causality,
                                                variability=variability, description=v["description"],
                                                getter=getter, setter=setter, **extra))
            elif kind == "Boolean":
                setter = None if caus == "output" else (lambda x, vr=vr: lib.sq_capi_set_boolean(m, vr, int(bool(x))) == 0)
                self.register_variable(Boolean(name, causality=causality, variability=variability,
                                               description=v["description"], **extra,
                                               getter=lambda vr=vr: bool(lib.sq_capi_get_boolean(m, vr)),
                                               setter=setter))
            else:
                self.register_variable(String(name, causality=causality, variability=variability,
                                              description=v["description"],
                                              getter=lambda vr=vr: lib.sq_capi_get_string(m, vr).decode(),
                                              setter=lambda s, vr=vr, n=name: self._set_string(vr, n, s)))

    def __del__(self):
        m, self._m = getattr(self, "_m", None), None
        if m:
            self._lib.sq_capi_free(m)

    def to_xml(self, model_options=dict()):
        root = super().to_xml(model_options)
        units = Element("UnitDefinitions")
        for name, exps in self._table["units"].items():
            if name:
                SubElement(SubElement(units, "Unit", {"name": name}), "BaseUnit",
                           {k: str(e) for k, e in exps.items()})
        root.insert(list(root).index(root.find("CoSimulation")) + 1, units)
        # the ModelStructure of the variable table (variables.Model.direct_dependencies and
        # initial_dependencies, as the native FMUs'): no output depends directly on an input; in
        # initialization mode on the inputs and parameters the table names
        structure = root.find("ModelStructure")
        for child in list(structure):
            structure.remove(child)
        table = self._table["variables"]
        outputs = [i for i, v in enumerate(table) if v["causality"] == "output"]
        if outputs:
            node = SubElement(structure, "Outputs")
            for i in outputs:
                SubElement(node, "Unknown", {"index": str(i + 1), "dependencies": ""})
            node = SubElement(structure, "InitialUnknowns")
            for i in outputs:
                deps = " ".join(str(j + 1) for j in table[i]["initial_dependency_indices"])
                SubElement(node, "Unknown", {"index": str(i + 1), "dependencies": deps})
        return root

    # -- calls ---------------------------------------------------------------------------
    def _on_log(self, env, level, message):
        try:
            text = message.decode("utf-8", "replace")
            if level == 2:
                self._failed = text
            self.log(_fmt_safe(text), Fmi2Status.error if level == 2 else Fmi2Status.warning if level == 1
                     else Fmi2Status.ok)
        except Exception:  # noqa: BLE001 - a callback from C must not raise
            pass

    def _set_string(self, vr, name, s):
        return self._lib.sq_capi_set_string(self._m, vr, str(s).encode("utf-8")) == 0  # the core logs a refusal

    def _refuse(self, what):
        """Log a refused call; the first one since the last good setFMUstate stops doStep."""
        self.log(_fmt_safe(what), Fmi2Status.error)
        if self._refused is None:
            self._refused = what

    def _in_phase(self, fn, *phases):
        """A call out of the call sequence is logged and does nothing (the native FMUs' fmi2Error
        that changes nothing); it does not stop the instance."""
        if self._phase in phases:
            return True
        self.log(_fmt_safe(f"{fn} called in the {self._phase} phase (allowed in: {', '.join(phases)}); "
                           "nothing done"), Fmi2Status.error)
        return False

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        if self._in_phase("fmi2SetupExperiment", _PHASES[0]):
            self._start_time = float(start_time or 0.0)
            if stop_time is not None:   # a step ending after it is refused (the core checks, as fmi2.c)
                self._lib.sq_capi_set_stop_time(self._m, float(stop_time))

    def enter_initialization_mode(self):
        if self._in_phase("fmi2EnterInitializationMode", _PHASES[0]):
            self._phase = _PHASES[1]

    def exit_initialization_mode(self):
        if not self._in_phase("fmi2ExitInitializationMode", _PHASES[1]):
            return
        self._phase = _PHASES[2]
        self._failed = None
        try:
            if self._lib.sq_capi_init(self._m, self._start_time) != 0:
                self._refused = self._refused or f"fmi2ExitInitializationMode failed: {self._failed or 'set-up failed'}"
        except Exception as exc:  # noqa: BLE001 - never let an exception become fmi2Fatal
            self._refuse(f"fmi2ExitInitializationMode failed: {exc}")

    def do_step(self, current_time, step_size):
        if not self._in_phase("fmi2DoStep", _PHASES[2]):
            return False
        if self._refused is not None:
            self.log(_fmt_safe(f"fmi2DoStep refused: the instance stopped at an earlier refused call ({self._refused}); "
                               "fmi2SetFMUstate of a good state or fmi2Reset continues"), Fmi2Status.error)
            return False
        try:
            return self._lib.sq_capi_step(self._m, float(current_time), float(step_size)) == 0
        except Exception as exc:  # noqa: BLE001
            self._refuse(f"fmi2DoStep failed: {exc}")
            return False

    def terminate(self):
        if self._in_phase("fmi2Terminate", _PHASES[2]):
            self._phase = _PHASES[3]

    # -- values: pythonfmu's get_*/set_* without their exceptions (an unknown value reference, a
    # wrong type or setting an output raised, i.e. fmi2Fatal and a released slave) ---------------
    def _var(self, fn, vr, cls):
        var = self.vars.get(vr)
        if var is None:
            self._refuse(f"{fn}: value reference {vr} is not a variable of this FMU (0 to {len(self.vars) - 1})")
        elif not isinstance(var, cls):
            self._refuse(f"{fn}: {var.name} (value reference {vr}) is not a {cls.__name__} variable")
        else:
            return var
        return None

    def _get(self, fn, vrs, cls, empty):
        out = []
        if self._phase == _PHASES[1] and any(self._table["variables"][vr]["causality"] == "output"
                                             for vr in vrs if isinstance(vr, int) and 0 <= vr < len(self._table["variables"])):
            # the outputs at the values set so far: what they read right after fmi2ExitInitializationMode (the
            # core runs its set-up again only when a value changed; a set-up it refuses is logged, and the outputs
            # keep their last values until a value is fixed: pythonfmu lets a get return no status)
            self._lib.sq_capi_init_outputs(self._m, self._start_time)
        for vr in vrs:
            var = self._var(fn, vr, cls)
            try:
                out.append(var.getter() if var is not None else empty)
            except Exception as exc:  # noqa: BLE001
                self._refuse(f"{fn}: reading {var.name} failed: {exc}")
                out.append(empty)
        return out

    def _set(self, fn, vrs, values, cls):
        for vr, value in zip(vrs, values):
            var = self._var(fn, vr, cls)
            if var is None:
                continue
            if var.setter is None:
                self._refuse(f"{fn}: {var.name} is an output: it cannot be set")
                continue
            try:
                ok = var.setter(value)
            except Exception as exc:  # noqa: BLE001
                ok, self._failed = False, str(exc)
            if not ok:   # the core has logged why (the variable, its value and range, or the phase)
                self._refused = self._refused or f"{fn}: {var.name} = {value!r} was refused ({self._failed})"

    def get_real(self, vrs):
        return [float(x) for x in self._get("fmi2GetReal", vrs, Real, 0.0)]

    def get_boolean(self, vrs):
        return [bool(x) for x in self._get("fmi2GetBoolean", vrs, Boolean, False)]

    def get_string(self, vrs):
        return [str(x) for x in self._get("fmi2GetString", vrs, String, "")]

    def get_integer(self, vrs):
        return self._get("fmi2GetInteger", vrs, Integer, 0)

    def set_real(self, vrs, values):
        self._set("fmi2SetReal", vrs, values, Real)

    def set_boolean(self, vrs, values):
        self._set("fmi2SetBoolean", vrs, values, Boolean)

    def set_string(self, vrs, values):
        self._set("fmi2SetString", vrs, values, String)

    def set_integer(self, vrs, values):
        self._set("fmi2SetInteger", vrs, values, Integer)

    # -- FMU state: the core's versioned byte block ---------------------------------------
    def _get_fmu_state(self):
        n = self._lib.sq_capi_state_size(self._m)
        if n == 0:
            return {"core": None}
        buf = ctypes.create_string_buffer(n)
        if self._lib.sq_capi_serialize(self._m, buf, n) != 0:
            return {"core": None}
        return {"core": buf.raw.hex()}

    def _set_fmu_state(self, state):
        """Restore a state of _get_fmu_state or _fmu_state_from_bytes; a refusal stops the instance
        (pythonfmu cannot answer fmi2Error here), a restore that succeeds lets it continue."""
        try:
            core = state.get("core") if isinstance(state, dict) else None
            if core is None:
                why = state.get("error") if isinstance(state, dict) else None
                self._refuse(f"fmi2SetFMUstate refused: {why or 'the saved state holds no model state (saved before initialization?)'}")
                return
            data = bytes.fromhex(core)
            self._failed = None
            if self._lib.sq_capi_deserialize(self._m, data, len(data)) != 0:
                self._refuse(f"fmi2SetFMUstate refused: {self._failed or 'the core did not accept the state'}")
                return
        except Exception as exc:  # noqa: BLE001
            self._refuse(f"fmi2SetFMUstate refused: {exc}")
            return
        self._refused = None
        if self._phase == _PHASES[1]:
            self._phase = _PHASES[2]

    @staticmethod
    def _fmu_state_to_bytes(state):
        return json.dumps(state).encode("utf-8")

    @staticmethod
    def _fmu_state_from_bytes(data):
        """Never raises (pythonfmu would answer fmi2Fatal and release the slave): bytes that are not a
        state of this FMU become a state that fmi2SetFMUstate refuses, naming why."""
        try:
            state = json.loads(bytes(data).decode("utf-8"))
            if isinstance(state, dict) and (state.get("core") is None or isinstance(state["core"], str)):
                bytes.fromhex(state["core"] or "")
                return state
            why = "not a state of this FMU"
        except Exception as exc:  # noqa: BLE001
            why = f"not a serialized state of this FMU ({type(exc).__name__}: {exc})"
        return {"core": None, "error": f"{len(data)} bytes given: {why}"}
