"""Published track parameter sets, each with its source.

Rail sections of EN 13674-1 (60E1 = UIC60, 54E1 = UIC54: area and second moments); the support
values are the typical ones of track-dynamics studies for concrete monobloc sleepers at 0.6 m
(half-sleeper mass 150 kg, ballast 100 MN/m with loss factor 1) with soft, medium and stiff pads
(120, 350 and 1000 MN/m, loss factor 0.25), as D.J. Thompson, Railway Noise and Vibration
(Elsevier 2009), ch. 3 and the TWINS model's track sets quote them; the slab track is a rail on
soft baseplates (25 MN/m, loss factor 0.15) at 0.65 m on a rigid slab. The values are quoted from
those works as commonly cited; this offline build could not compare them with the original tables.
"""
from __future__ import annotations

from .parameters import Ballast, Pad, Rail, Sleeper, Track

__all__ = ["PRESETS", "preset"]

_STEEL = dict(youngs_modulus=2.1e11, shear_modulus=8.1e10, density=7850.0, shear_coefficient=0.4, loss_factor=0.02)
UIC60 = Rail(area=7.69e-3, second_moment_vertical=3.055e-5, second_moment_lateral=5.13e-6, **_STEEL)
UIC54 = Rail(area=6.93e-3, second_moment_vertical=2.346e-5, second_moment_lateral=4.19e-6, **_STEEL)
_MONOBLOC = Sleeper(mass=150.0, spacing=0.6)
_BALLAST = Ballast(stiffness=1e8, loss_factor=1.0)
_SOURCE = ("rail: EN 13674-1 {rail}; supports: typical monobloc-sleeper track values (Thompson, Railway Noise "
           "and Vibration, 2009, ch. 3; TWINS track sets), {pad} pad")


def _ballasted(rail, rail_name, pad_k, pad_name):
    return Track(rail=rail, pad=Pad(stiffness=pad_k, loss_factor=0.25), sleeper=_MONOBLOC, ballast=_BALLAST,
                 name=f"{rail_name.lower()}_{pad_name}_pad",
                 source=_SOURCE.format(rail=rail_name, pad=f"{pad_name} ({pad_k / 1e6:g} MN/m)"))


PRESETS = {t.name: t for t in (
    _ballasted(UIC60, "UIC60", 1.2e8, "soft"), _ballasted(UIC60, "UIC60", 3.5e8, "medium"),
    _ballasted(UIC60, "UIC60", 1.0e9, "stiff"), _ballasted(UIC54, "UIC54", 1.2e8, "soft"),
    _ballasted(UIC54, "UIC54", 3.5e8, "medium"), _ballasted(UIC54, "UIC54", 1.0e9, "stiff"),
    Track(rail=UIC60, pad=Pad(stiffness=2.5e7, loss_factor=0.15), sleeper=Sleeper(mass=0.0, spacing=0.65),
          ballast=None, name="uic60_slab",
          source="rail: EN 13674-1 UIC60; a slab track: soft baseplates (25 MN/m) at 0.65 m on a rigid slab, "
                 "typical values (Thompson, Railway Noise and Vibration, 2009, ch. 3)"))}


def preset(name: str) -> Track:
    """The preset ``name`` (a ValidationError listing the presets for an unknown one)."""
    from ..parameters import ValidationError
    try:
        return PRESETS[name]
    except KeyError:
        raise ValidationError([f"track = {name!r} is not a preset; allowed: {', '.join(PRESETS)}"],
                              "track") from None
