"""CurveSquealWheel: the pythonfmu (FMI 2.0 co-simulation) slave of the curve squeal model.

Thin by design: it registers the variables of the table the build wrote into the FMU's
resources (variables.json: names, units, min/max, starts, descriptions) and maps every call
onto the C core compiled into the FMU's resources (sqcore_linux64.so, loaded with ctypes from
this instance's own resources folder): the same model, data and numbers as the native FMUs.
It imports nothing from the host's ``squeal_model`` and needs no numpy. The build names this
module after its token, so two FMU builds in one process never share a slave module.
Errors are logged (Fmi2Status.error) and do_step returns False: the master sees fmi2Discard;
no exception escapes to become fmi2Fatal.
"""
import ctypes
import json
import os
from xml.etree.ElementTree import Element, SubElement

from pythonfmu import Boolean, Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Real, String
from pythonfmu.default_experiment import DefaultExperiment
from pythonfmu.enums import Fmi2Status

LOG_FN = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_int, ctypes.c_char_p)
_LIBS = {}  # build token -> loaded core library: once per build, however many unzip folders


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
                                ("sq_capi_get_boolean", i, [vp, i]), ("sq_capi_set_string", i, [vp, i, s]),
                                ("sq_capi_get_string", s, [vp, i]), ("sq_capi_reset", None, [vp]),
                                ("sq_capi_init", i, [vp, d]), ("sq_capi_step", i, [vp, d, d]),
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
        self._failed = None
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
            extra = {"initial": I.exact} if caus == "output" else {}
            if kind == "Real":
                getter = (lambda vr=vr: lib.sq_capi_get_real(m, vr))
                setter = None if caus == "output" else (lambda x, vr=vr: lib.sq_capi_set_real(m, vr, float(x)))
                self.register_variable(UnitReal(name, v["unit"], v["min"], v["max"], causality=causality,
                                                variability=variability, description=v["description"],
                                                getter=getter, setter=setter, **extra))
            elif kind == "Boolean":
                self.register_variable(Boolean(name, causality=causality, variability=variability,
                                               description=v["description"], **extra,
                                               getter=lambda vr=vr: bool(lib.sq_capi_get_boolean(m, vr))))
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
        return root

    # -- calls ---------------------------------------------------------------------------
    def _on_log(self, env, level, message):
        try:
            text = message.decode("utf-8", "replace")
            if level == 2:
                self._failed = text
            self.log(text, Fmi2Status.error if level == 2 else Fmi2Status.warning if level == 1 else Fmi2Status.ok)
        except Exception:  # noqa: BLE001 - a callback from C must not raise
            pass

    def _set_string(self, vr, name, s):
        rc = self._lib.sq_capi_set_string(self._m, vr, str(s).encode("utf-8"))
        if rc != 0:
            self.log(f"{name} is too long ({len(str(s).encode())} bytes; at most 4095)", Fmi2Status.error)

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self._start_time = float(start_time or 0.0)

    def exit_initialization_mode(self):
        self._failed = None
        try:
            if self._lib.sq_capi_init(self._m, self._start_time) != 0:
                self._failed = self._failed or "set-up failed"
        except Exception as exc:  # noqa: BLE001 - never let an exception become fmi2Fatal
            self._failed = str(exc)
            self.log(self._failed, Fmi2Status.error)

    def do_step(self, current_time, step_size):
        try:
            return self._lib.sq_capi_step(self._m, float(current_time), float(step_size)) == 0
        except Exception as exc:  # noqa: BLE001
            self.log(str(exc), Fmi2Status.error)
            return False

    def reset(self):
        self._lib.sq_capi_reset(self._m)
        self._failed = None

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
        core = state.get("core") if isinstance(state, dict) else None
        if core is None:
            self.log("the saved state holds no model state (saved before initialization?)", Fmi2Status.error)
            return
        data = bytes.fromhex(core)
        self._lib.sq_capi_deserialize(self._m, data, len(data))

    @staticmethod
    def _fmu_state_to_bytes(state):
        return json.dumps(state).encode("utf-8")

    @staticmethod
    def _fmu_state_from_bytes(data):
        return json.loads(bytes(data).decode("utf-8"))
