"""The track's data, SI units, one frozen dataclass per component; the JSON track file.

    {"rail": {"youngs_modulus", "shear_modulus", "density", "area", "second_moment_vertical",
              "second_moment_lateral", "shear_coefficient", "loss_factor"},
     "pad": {"stiffness", "loss_factor"[, "lateral_stiffness"]},
     "sleeper": {"mass", "spacing"},
     "ballast": {"stiffness", "loss_factor"[, "lateral_stiffness"]}}

Pad and ballast stiffness are per rail seat [N/m], the sleeper's mass is per rail [kg] (half a
monobloc sleeper), the spacing the distance between rail seats [m]. A support is the pad, the
sleeper's mass and the ballast in series, with complex stiffness k (1 + i eta). ``ballast`` may be
``null``: the pad sits on a rigid foundation (a slab or embedded track; the sleeper's mass, if any,
is then the rail seat's mass on the slab and does nothing). The lateral stiffnesses default to the
vertical ones (the receptance's lateral model is the rail bending about its vertical axis on the
same supports: torsion and the contact's lateral offset are not modelled).
"""
from __future__ import annotations

import json
from dataclasses import asdict, dataclass, fields

from ..parameters import ValidationError, check_range

__all__ = ["Rail", "Pad", "Sleeper", "Ballast", "Track", "load_track", "track_from_dict"]

# (field, unit, lo, hi, lo_open): the physical ranges every value is checked against
_RANGES = {
    "youngs_modulus": ("Pa", 1e9, 1e12, True), "shear_modulus": ("Pa", 1e8, 1e12, True),
    "density": ("kg/m^3", 100.0, 3e4, True), "area": ("m^2", 1e-4, 0.1, True),
    "second_moment_vertical": ("m^4", 1e-8, 1e-3, True), "second_moment_lateral": ("m^4", 1e-8, 1e-3, True),
    "shear_coefficient": ("-", 0.0, 1.0, True), "loss_factor": ("-", 0.0, 10.0, False),
    "stiffness": ("N/m", 1e5, 1e12, True), "lateral_stiffness": ("N/m", 1e5, 1e12, True),
    "mass": ("kg", 0.0, 1e4, False), "spacing": ("m", 0.1, 5.0, True),
}


def _problems(obj, prefix):
    p = []
    for f in fields(obj):
        v = getattr(obj, f.name)
        if v is None and f.name == "lateral_stiffness":
            continue
        unit, lo, hi, lo_open = _RANGES[f.name]
        # a JSON true / false is not a number (float() would take it)
        check_range(p, prefix + f.name, repr(v) if isinstance(v, bool) else v, lo, hi, lo_open=lo_open, unit=unit)
    return p


@dataclass(frozen=True)
class Rail:
    """The rail: E [Pa], G [Pa], rho [kg/m^3], A [m^2], I about the horizontal axis (vertical
    bending) and about the vertical axis (lateral bending) [m^4], Timoshenko's shear coefficient
    kappa [-], loss factor eta [-]."""
    youngs_modulus: float
    shear_modulus: float
    density: float
    area: float
    second_moment_vertical: float
    second_moment_lateral: float
    shear_coefficient: float
    loss_factor: float

    @property
    def mass_per_length(self) -> float:
        """rho A [kg/m]."""
        return self.density * self.area


@dataclass(frozen=True)
class Pad:
    """The rail pad (fastening) per rail seat: stiffness [N/m], loss factor [-], lateral
    stiffness [N/m] (None: the vertical one)."""
    stiffness: float
    loss_factor: float
    lateral_stiffness: float | None = None


@dataclass(frozen=True)
class Sleeper:
    """The sleeper per rail: mass [kg] (half a monobloc sleeper), rail-seat spacing [m]."""
    mass: float
    spacing: float


@dataclass(frozen=True)
class Ballast:
    """The ballast (or the sleeper's support) per rail seat: stiffness [N/m], loss factor [-],
    lateral stiffness [N/m] (None: the vertical one)."""
    stiffness: float
    loss_factor: float
    lateral_stiffness: float | None = None


@dataclass(frozen=True)
class Track:
    """A track: rail, pad, sleeper, ballast (None: a rigid foundation under the pad), a name and
    where its values come from."""
    rail: Rail
    pad: Pad
    sleeper: Sleeper
    ballast: Ballast | None = None
    name: str = "track"
    source: str = ""

    def problems(self) -> list[str]:
        p = _problems(self.rail, "rail.") + _problems(self.pad, "pad.") + _problems(self.sleeper, "sleeper.")
        if self.ballast is not None:
            p += _problems(self.ballast, "ballast.")
        return p

    def validate(self) -> "Track":
        p = self.problems()
        if p:
            raise ValidationError(p, f"track {self.name!r}")
        return self

    def support_stiffness(self, omega: float, direction: str = "vertical") -> complex:
        """The dynamic stiffness [N/m] of one support seen by the rail at circular frequency omega
        [rad/s]: the pad k_p (1 + i eta_p) in series with the sleeper's mass on the ballast,
        k_p (k_b - m omega^2) / (k_p + k_b - m omega^2) (the pad alone on a rigid foundation)."""
        lat = direction == "lateral"
        kp = (self.pad.lateral_stiffness if lat and self.pad.lateral_stiffness else self.pad.stiffness) \
            * (1 + 1j * self.pad.loss_factor)
        if self.ballast is None:
            return kp
        kb = (self.ballast.lateral_stiffness if lat and self.ballast.lateral_stiffness else self.ballast.stiffness) \
            * (1 + 1j * self.ballast.loss_factor)
        ks = kb - self.sleeper.mass * omega * omega
        return kp * ks / (kp + ks)

    def to_dict(self) -> dict:
        return {"rail": asdict(self.rail), "pad": asdict(self.pad), "sleeper": asdict(self.sleeper),
                "ballast": None if self.ballast is None else asdict(self.ballast)}


def track_from_dict(d, name: str = "track", source: str = "") -> Track:
    """The Track of a track file's dict (the module's JSON form); one ValidationError listing every
    missing, unknown or out-of-range value."""
    p = []
    if not isinstance(d, dict):
        raise ValidationError([f"{name}: the track file holds {type(d).__name__}, not an object with rail, pad, "
                               "sleeper and ballast"], "track file")
    parts = {"rail": Rail, "pad": Pad, "sleeper": Sleeper, "ballast": Ballast}
    for k in d:
        if k not in parts:
            p.append(f"{k!r} is not a part of the track; allowed: {', '.join(parts)}")
    made = {}
    for k, cls in parts.items():
        v = d.get(k, "missing" if k != "ballast" else None)
        if k == "ballast" and v is None:
            made[k] = None
            continue
        if not isinstance(v, dict):
            p.append(f"{k}: {'missing' if v == 'missing' else repr(v)}; expected an object with "
                     + ", ".join(f.name for f in fields(cls)))
            continue
        names = {f.name for f in fields(cls)}
        need = {f.name for f in fields(cls) if f.name != "lateral_stiffness"}
        for key in v:
            if key not in names:
                p.append(f"{k}.{key} is not a field of {k}; allowed: {', '.join(sorted(names))}")
        missing = sorted(need - set(v))
        p += [f"{k}.{key} is missing ({_RANGES[key][0]})" for key in missing]
        if not missing and set(v) <= names:
            made[k] = cls(**v)
            p += _problems(made[k], f"{k}.")
    if p:
        raise ValidationError(p, "track file")
    return Track(**made, name=name, source=source).validate()


def load_track(path) -> Track:
    """The Track of a JSON track file (module docstring)."""
    import os
    where = os.fspath(path)
    try:
        with open(where, encoding="utf-8") as fh:
            d = json.load(fh)
    except OSError as exc:
        raise ValidationError([f"track file {where!r} cannot be read: {exc.strerror or exc}"], "track file") from None
    except json.JSONDecodeError as exc:
        raise ValidationError([f"track file {where!r} is not JSON: {exc.msg} (line {exc.lineno})"],
                              "track file") from None
    return track_from_dict(d, name=os.path.basename(where), source=where)
