"""The wheel's geometry as its modal-base file carries it: one file is one wheel.

``wheel`` (from a cross-section) and ``import-modes`` (from an FE model) write, as ``# key: value``
comment lines of the base CSV (physics/modal.py), what the rest of the model needs of the wheel
besides its modes:

    wheel_radius_m:   R_w = r_s(0), the rolling radius at the nominal contact point [m]
                      (the Hertz contact's and the radiation's radius)
    wheel_mass_kg:    M_w = rho V,  V = 2 pi r_c A  (Pappus: A the section's area, r_c the
                      r of its centroid) [kg] (the radiation's vibrating mass)
    hub_radius_m:     inner radius of the radiating faces [m]: the bore r_min, so that the
                      radiating area is both faces of the disc, S = 2 pi (R_w^2 - r_min^2), as the
                      variable table's 0.1 m is the paper's wheel's bore
    bore_radius_m:    r_min, the smallest r of the section [m]
    tread_m:          Y_min, Y_max, the lateral range of contact positions [m]
    tread_slope_rad:  atan(d r_s / d Y) at Y = 0, the tread's inclination [rad]
    density_kg_m3:    rho [kg/m^3]
    profile:          the cross-section's name, vertex count and SHA-256 of its vertices
    profile_rz_m:     the vertices themselves, "r z; r z; ..." [m] (the section the modes came from)

A base without these lines (the shipped reconstruction, a hand-written file) has no geometry:
every consumer then keeps the variable table's values (the paper's wheel), so the paper's numbers
are unchanged. Where a base has them, ``ModelParameters.for_base`` / ``RadiationParameters.for_base``
and every command with ``--base`` take them, and ``build-fmu --base`` makes them the FMU's start
values of ``wheel_radius``, ``wheel_mass`` and ``hub_radius`` (fmu/sources.started).
"""
from __future__ import annotations

import hashlib
import math
import re
from dataclasses import dataclass, fields

from ..parameters import ValidationError, check_range
from ..variables import WHEEL

__all__ = ["WheelGeometry", "GEOMETRY_KEYS", "PARAMETER_OF"]

#: comment key -> WheelGeometry field
GEOMETRY_KEYS = {"wheel_radius_m": "wheel_radius", "wheel_mass_kg": "wheel_mass", "hub_radius_m": "hub_radius",
                 "bore_radius_m": "bore_radius", "tread_m": "tread", "tread_slope_rad": "tread_slope",
                 "density_kg_m3": "density", "profile": "profile", "profile_rz_m": "profile_rz"}
#: WheelGeometry field -> the wheel FMU's parameter it sets
PARAMETER_OF = {"wheel_radius": "wheel_radius", "wheel_mass": "wheel_mass", "hub_radius": "hub_radius"}


@dataclass(frozen=True)
class WheelGeometry:
    """What a modal-base file says of its wheel (None: not given). SI units.

    wheel_radius: rolling radius R_w [m];  wheel_mass: M_w [kg];  hub_radius: radiating faces'
    inner radius [m];  bore_radius: r_min [m];  tread: (Y_min, Y_max) [m];  tread_slope: [rad];
    density: [kg/m^3];  profile: name, vertices and SHA-256 (text);  profile_rz: ((r, z), ...) [m]."""
    wheel_radius: float | None = None
    wheel_mass: float | None = None
    hub_radius: float | None = None
    bore_radius: float | None = None
    tread: tuple | None = None
    tread_slope: float | None = None
    density: float | None = None
    profile: str | None = None
    profile_rz: tuple | None = None

    @classmethod
    def of_profile(cls, profile, density: float) -> "WheelGeometry":
        """The geometry of a cross-section (wheel/profile.py) of material density rho [kg/m^3]."""
        rz = tuple((float(a), float(b)) for a, b in zip(profile.r, profile.z))
        digest = hashlib.sha256(";".join(f"{a!r} {b!r}" for a, b in rz).encode()).hexdigest()
        return cls(wheel_radius=float(profile.rolling_radius), wheel_mass=float(density) * profile.volume(),
                   hub_radius=profile.r_min, bore_radius=profile.r_min,
                   tread=(float(profile.tread[0]), float(profile.tread[1])),
                   tread_slope=float(profile.surface_slope(0.0)), density=float(density),
                   profile=f"{profile.name}, {len(rz)} vertices, sha256 {digest}", profile_rz=rz)

    @classmethod
    def from_description(cls, text: str) -> "WheelGeometry":
        """The geometry of a base's description (its ``#`` comment lines without the ``#``); a
        value that does not parse is a ValidationError naming its line."""
        got, bad = {}, []
        for line in text.splitlines():
            m = re.match(r"^\s*([A-Za-z_0-9]+)\s*:\s*(.*?)\s*$", line)
            if not m or m.group(1) not in GEOMETRY_KEYS or GEOMETRY_KEYS[m.group(1)] in got:
                continue
            key, value = m.group(1), m.group(2)
            name = GEOMETRY_KEYS[key]
            try:
                if name == "profile":
                    got[name] = value
                elif name == "tread":
                    lo, hi = (float(x) for x in value.split(","))
                    got[name] = (lo, hi)
                elif name == "profile_rz":
                    got[name] = tuple((float(a), float(b)) for a, b in
                                      (pair.split() for pair in value.split(";") if pair.strip()))
                else:
                    got[name] = float(value)
            except ValueError:
                bad.append(f"# {key}: {value[:60]!r} is not what {key} holds "
                           + ("(two numbers 'Y_MIN, Y_MAX' in m)" if name == "tread" else
                              "('r z; r z; ...' in m)" if name == "profile_rz" else "(a number)"))
        if bad:
            raise ValidationError(bad, "modal base geometry")
        g = cls(**got)
        g.validate()
        return g

    @property
    def given(self) -> bool:
        return any(getattr(self, f.name) is not None for f in fields(self))

    def problems(self) -> list[str]:
        p = []
        key = {name: k for k, name in GEOMETRY_KEYS.items()}
        for name in PARAMETER_OF:
            v = getattr(self, name)
            var = WHEEL.var(name)
            if v is not None:
                check_range(p, f"# {key[name]}: {name}", v, var.min, var.max, unit=var.unit)
        if not p and None not in (self.wheel_radius, self.hub_radius) and self.hub_radius > self.wheel_radius:
            p.append(f"# hub_radius_m: hub_radius = {self.hub_radius!r} m is above wheel_radius = "
                     f"{self.wheel_radius!r} m")
        if self.tread is not None and not (math.isfinite(self.tread[0]) and math.isfinite(self.tread[1])
                                           and self.tread[0] < self.tread[1]):
            p.append(f"# tread_m: {self.tread!r} is not an interval Y_MIN < Y_MAX [m]")
        return p

    def validate(self) -> "WheelGeometry":
        p = self.problems()
        if p:
            raise ValidationError(p, "modal base geometry")
        return self

    def parameters(self) -> dict:
        """{wheel FMU parameter: value} of what this geometry gives (wheel_radius, wheel_mass, hub_radius)."""
        return {PARAMETER_OF[k]: float(getattr(self, k)) for k in PARAMETER_OF if getattr(self, k) is not None}

    def to_lines(self) -> list[str]:
        """The ``key: value`` comment lines (without ``#``) of what is given, floats exact."""
        out = []
        for key, name in GEOMETRY_KEYS.items():
            v = getattr(self, name)
            if v is None:
                continue
            if name == "tread":
                out.append(f"{key}: {float(v[0])!r}, {float(v[1])!r}")
            elif name == "profile_rz":
                out.append(f"{key}: " + "; ".join(f"{float(a)!r} {float(b)!r}" for a, b in v))
            elif name == "profile":
                out.append(f"{key}: {v}")
            else:
                out.append(f"{key}: {float(v)!r}")
        return out

    def with_description(self, text: str) -> str:
        """``text`` (a base's description) with its geometry lines replaced by this geometry's."""
        def key(ln):
            m = re.match(r"^\s*([A-Za-z_0-9]+)\s*:", ln)
            return m.group(1) if m else None
        keep = [ln for ln in text.splitlines() if key(ln) not in GEOMETRY_KEYS]
        return "\n".join(keep + self.to_lines())

    def to_dict(self) -> dict:
        d = {f.name: getattr(self, f.name) for f in fields(self) if getattr(self, f.name) is not None}
        if "profile_rz" in d:
            d["profile_vertices"] = len(d.pop("profile_rz"))
        if "tread" in d:
            d["tread"] = list(d["tread"])
        return d
