"""Model parameters (the paper's Table 1, docs/model.md §2) as frozen dataclasses with SI units.

    V_x = 8.3333 m/s, alpha = 0.011 rad, N = 51 kN               (operating point)
    R_w = 0.43 m, R_r = 0.3 m, E = 210 GPa, nu = 0.3              (Hertz / Kalker contact)
    mu0 = 0.3, kappa = 0.05, lambda = 0.2                          (Shen-Hedrick-Elkins law)
    dt = 1e-6 s, T = 2 s                                           (Newmark integration)

The defaults, ranges and units come from the one variable table (``variables.py``, which
also makes the FMUs' modelDescription and the C core's header): a field declared with
:func:`from_table` takes the start value and the range of its FMU variable. Where the
library's form of the model allows less than the FMU (the relative equations need V_x > 0
and N > 0; the FMU handles rolling backwards and wheel lift), the field says so with a
narrower bound. Change a value with ``dataclasses.replace``; ``validate()`` collects every
problem and raises one :class:`ValidationError` that lists them all (name, value, allowed
range).
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

from .variables import WHEEL

__all__ = [
    "ValidationError", "FrictionParameters", "ContactParameters", "OperatingPoint",
    "IntegrationSettings", "ModelParameters", "check_range", "SCHEMES", "from_table", "table_problems", "type_problems",
]


class ValidationError(ValueError):
    """Bad input. ``problems`` lists one message per offending parameter."""

    def __init__(self, problems, context: str = "parameters"):
        self.problems = list(problems)
        self.context = context
        msg = f"invalid {context}:\n" + "\n".join(f"  - {p}" for p in self.problems)
        super().__init__(msg)

    def __reduce__(self):  # survives a process pool: rebuilt from its problems, not its message
        return (type(self), (self.problems, self.context))


def type_problems(**args) -> list[str]:
    """One message per argument ``name=(value, type or tuple of types)`` of another type (a
    ModelParameters passed where the modal base goes, say)."""
    out = []
    for name, (value, types) in args.items():
        types = types if isinstance(types, tuple) else (types,)
        if not isinstance(value, types):
            text = repr(value)
            out.append(f"{name} = {text[:60] + ('...' if len(text) > 60 else '')} is a {type(value).__name__}; "
                       f"expected {' or '.join(t.__name__ for t in types)}")
    return out


def check_range(problems: list, name: str, value, lo=None, hi=None, *, lo_open=False,
                hi_open=False, unit: str = "") -> None:
    """Append a message to ``problems`` unless ``lo (<|<=) value (<|<=) hi`` and finite."""
    u = f" {unit}" if unit else ""
    lo_s = "-inf" if lo is None else f"{lo:g}"
    hi_s = "inf" if hi is None else f"{hi:g}"
    rng = f"{'(' if lo_open or lo is None else '['}{lo_s}, {hi_s}{')' if hi_open or hi is None else ']'}"
    try:
        v = float(value)
    except (TypeError, ValueError):
        problems.append(f"{name} = {value!r} is not a number; allowed range {rng}{u}")
        return
    bad = not math.isfinite(v)
    if not bad and lo is not None:
        bad = v <= lo if lo_open else v < lo
    if not bad and hi is not None:
        bad = v >= hi if hi_open else v > hi
    if bad:
        if not isinstance(value, (str, bytes, int)) or isinstance(value, bool):   # an int stays as given: "points = 0"
            value = v
        problems.append(f"{name} = {value!r}{u} is outside the allowed range {rng}{u}")


def from_table(model, name: str, default=None, **narrower):
    """A dataclass field with the start value (or ``default``), range and unit of the table's
    variable ``name`` of ``model``; ``narrower``: lo/hi/lo_open/hi_open where the library
    allows less than the FMU (say why at the field)."""
    v = model.var(name)
    rng = dict(lo=v.min, hi=v.max, lo_open=v.lo_open, hi_open=v.hi_open, unit="" if v.unit == "1" else v.unit)
    rng.update(narrower)
    return field(default=v.start if default is None else default, metadata={"variable": name, "range": rng})


def table_problems(obj, prefix: str = "") -> list[str]:
    """Range problems of every field of ``obj`` declared with :func:`from_table`, in field order."""
    p: list[str] = []
    for f in dataclasses.fields(obj):
        rng = f.metadata.get("range")
        if rng is not None:
            check_range(p, prefix + f.name, getattr(obj, f.name), rng["lo"], rng["hi"], lo_open=rng["lo_open"],
                        hi_open=rng["hi_open"], unit=rng["unit"])
    return p


class _Validated:
    def problems(self, prefix: str = "") -> list[str]:  # pragma: no cover - overridden
        return []

    def validate(self):
        """Raise :class:`ValidationError` listing every bad field; return self if fine."""
        p = self.problems()
        if p:
            raise ValidationError(p, type(self).__name__)
        return self


@dataclass(frozen=True)
class FrictionParameters(_Validated):
    """Shen-Hedrick-Elkins creep law with falling friction.

    mu0:   static friction coefficient [-] [0, 2] (0: no friction)
    kappa: falling-friction creepage scale kappa [-] [0, 10]
    lam:   falling ratio lambda in the saturated regime [-] [0, 1]
    """
    mu0: float = from_table(WHEEL, "mu0")
    kappa: float = from_table(WHEEL, "kappa")
    lam: float = from_table(WHEEL, "falling_ratio")

    def problems(self, prefix=""):
        return table_problems(self, prefix)


@dataclass(frozen=True)
class ContactParameters(_Validated):
    """Wheel-rail contact geometry and material (Hertz + Kalker).

    wheel_radius:          rolling radius R_w [m] [0.05, 5]
    rail_radius:           rail transverse (head) radius R_r [m] [0.01, 10]
    youngs_modulus:        Young's modulus E of wheel and rail [Pa] [1e9, 1e12]
    poisson_ratio:         Poisson's ratio nu [-] [0, 0.5]
    contact_position:      lateral contact position y on the tread [m] from the nominal
                           rolling circle, positive towards the flange [-1, 1]; phi is the modal
                           base's phi@Y table interpolated at y (a base without a table: y = 0
                           only). The contact angle is a property of the base (the direction its
                           phi was taken in; ``# contact_angle_rad:`` in the CSV).
    """
    wheel_radius: float = from_table(WHEEL, "wheel_radius")
    rail_radius: float = from_table(WHEEL, "rail_radius")
    youngs_modulus: float = from_table(WHEEL, "youngs_modulus")
    poisson_ratio: float = from_table(WHEEL, "poisson_ratio")
    contact_position: float = from_table(WHEEL, "contact_position")

    @property
    def shear_modulus(self) -> float:
        """G = E / (2 (1 + nu)) [Pa]."""
        return self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))

    def problems(self, prefix=""):
        return table_problems(self, prefix)


@dataclass(frozen=True)
class OperatingPoint(_Validated):
    """Operating conditions of the inner leading wheel in a right curve.

    speed:           rolling speed V_x [m/s] (0, 100]
    angle_of_attack: angle of attack alpha [rad] [-0.1, 0.1]
    normal_load:     normal load N per wheel [N] (0, 1e6]
    longitudinal_creepage: xi [-] [-0.1, 0.1], held (the combined law, physics/creep.py; 0: the lateral law)
    spin_creepage:   phi [1/m] [-5, 5], held (the same)

    (The FMU's inputs also take V_x <= 0, N <= 0 and |alpha| up to 0.2 rad, rolling backwards,
    wheel lift and large transients; the library's runs start from the quasi-static point plus
    a Table 3 disturbance, which the core defines for V_x >= min_speed, N > 0 and
    |alpha| <= 0.1 rad.)
    """
    speed: float = from_table(WHEEL, "rolling_speed", lo=0.0, lo_open=True)
    angle_of_attack: float = from_table(WHEEL, "angle_of_attack", lo=-0.1, hi=0.1)
    normal_load: float = from_table(WHEEL, "normal_load", lo=0.0, lo_open=True)
    longitudinal_creepage: float = from_table(WHEEL, "longitudinal_creepage")
    spin_creepage: float = from_table(WHEEL, "spin_creepage")

    @property
    def has_creepages(self) -> bool:
        """True when a longitudinal creepage or a spin is held (the combined law)."""
        return self.longitudinal_creepage != 0.0 or self.spin_creepage != 0.0

    def problems(self, prefix=""):
        return table_problems(self, prefix)


SCHEMES = WHEEL.var("scheme").choices
DEFAULT_OUTPUT_INTERVAL = 1e-5   # [s]: 100 kHz, the paper's recording


class AutoInterval(float):
    """The default recording interval [s], which follows the step: DEFAULT_OUTPUT_INTERVAL where
    dt divides it, else the smallest multiple of dt above it (2.5e-5 s for hermite's 2.5e-5 s
    step). A float; its type marks it as the default, so that a settings object replaced with
    another dt (``dataclasses.replace``) follows that dt too."""

    @classmethod
    def for_step(cls, dt) -> "AutoInterval":
        try:
            r = DEFAULT_OUTPUT_INTERVAL / float(dt)
        except (TypeError, ValueError, ZeroDivisionError):
            return cls(DEFAULT_OUTPUT_INTERVAL)
        if not (math.isfinite(r) and r > 0):
            return cls(DEFAULT_OUTPUT_INTERVAL)
        k = round(r)
        if k >= 1 and abs(r - k) <= 1e-6 * max(1.0, r):
            return cls(DEFAULT_OUTPUT_INTERVAL)
        return cls(max(1, math.ceil(r - 1e-9)) * float(dt))


@dataclass(frozen=True)
class IntegrationSettings(_Validated):
    """Time integration.

    dt:              internal time step [s] [1e-7, 1e-4]
    duration:        simulated time [s] (0, 1e4]
    output_interval: recording interval [s]; a positive integer multiple of dt (default: 1e-5 s
                     where dt divides it, else the smallest multiple of dt above it)
    record_modes:    also record the modal velocities q_dot_i [m/s per unit modal coordinate]
    scheme:          "newmark" (average acceleration, the paper's), "exponential" (each mode
                     advanced exactly with the contact force held first-order over the step) or
                     "hermite" (each mode exact, the force held as the cubic through its end
                     values and rates; core/sq_hermite.c)
    """
    dt: float = from_table(WHEEL, "time_step", default=1e-6)  # the paper's Newmark step
    duration: float = 2.0
    output_interval: float = AutoInterval(DEFAULT_OUTPUT_INTERVAL)
    record_modes: bool = False
    scheme: str = "newmark"

    def __post_init__(self):
        if isinstance(self.output_interval, AutoInterval) or self.output_interval is None:   # the default follows dt
            object.__setattr__(self, "output_interval", AutoInterval.for_step(self.dt))

    @property
    def n_steps(self) -> int:
        """Number of internal steps, round(duration / dt) [-]."""
        return int(round(self.duration / self.dt))

    @property
    def record_every(self) -> int:
        """Internal steps per recorded sample [-]."""
        return int(round(self.output_interval / self.dt))

    def problems(self, prefix=""):
        p = table_problems(self, prefix)
        check_range(p, prefix + "duration", self.duration, 0.0, 1e4, lo_open=True, unit="s")
        check_range(p, prefix + "output_interval", self.output_interval, 0.0, 1.0, lo_open=True, unit="s")
        if self.scheme not in SCHEMES:
            p.append(f"{prefix}scheme = {self.scheme!r} is not one of {', '.join(SCHEMES)}")
        if not p:
            r = self.output_interval / self.dt
            if abs(r - round(r)) > 1e-6 * max(1.0, r) or round(r) < 1:
                p.append(f"{prefix}output_interval = {self.output_interval!r} s is not a positive "
                         f"integer multiple of dt = {self.dt!r} s")
            n = self.duration / self.dt
            if n > 2e10:
                p.append(f"{prefix}duration = {self.duration!r} s needs {n:.3g} steps of dt; "
                         "allowed at most 2e10")
        return p


@dataclass(frozen=True)
class ModelParameters(_Validated):
    """Everything of the model but the modal base and the initial condition."""
    friction: FrictionParameters = field(default_factory=FrictionParameters)
    contact: ContactParameters = field(default_factory=ContactParameters)
    operating: OperatingPoint = field(default_factory=OperatingPoint)

    def problems(self, prefix=""):
        return (self.friction.problems(prefix + "friction.")
                + self.contact.problems(prefix + "contact.")
                + self.operating.problems(prefix + "operating."))

    @classmethod
    def for_base(cls, base, **changes) -> "ModelParameters":
        """The default parameters of the wheel that ``base`` (a ModalBase) describes: its file's
        rolling radius as ``wheel_radius`` [m] (physics/geometry.py; a base without geometry, as the
        shipped one, keeps the table's 0.43 m), then ``changes`` as in :meth:`replace`."""
        geo = base.geometry.parameters()
        p = cls()
        if "wheel_radius" in geo:
            p = p.replace(wheel_radius=geo["wheel_radius"])
        return p.replace(**changes) if changes else p

    def replace(self, **changes) -> "ModelParameters":
        """Replace leaf fields by name, e.g. ``p.replace(speed=10.0, mu0=0.4)``."""
        groups = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        for key, value in changes.items():
            for gname, g in groups.items():
                if key in {f.name for f in dataclasses.fields(g)}:
                    groups[gname] = dataclasses.replace(g, **{key: value})
                    break
            else:
                raise ValidationError([f"unknown parameter {key!r}"])
        return ModelParameters(**groups)
