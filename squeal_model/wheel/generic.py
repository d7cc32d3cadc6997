"""The shipped generic wheel: a monobloc wheel section of the paper's size, and its modal base.

The section (``generic_profile``) is a polygon: hub (bore radius 0.095 m, 0.175 m long),
a straight web tapered from the hub to the rim and offset axially between them, a rim with
a 1:40 conical tread (rolling radius 0.43 m at z = 0), and a flange 28 mm high on the
+z side (the back of the flange 70 mm from the rolling circle, as on standard profiles).
Its free dimensions (web thicknesses at hub and rim, rim depth, web offset) were tuned
(``python -m squeal_model.wheel.make_data --tune``, a least-squares fit on log frequencies)
so that with steel (E 210 GPa, nu 0.3, rho 7800 kg/m^3) and a clamped bore its axial
modes 0L2 ... 0L8 fall within 5 % of the paper's Table 2; the tuned values are
``GENERIC_DIMENSIONS`` and the shipped file ``data/generic_wheel_profile.csv``.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from functools import lru_cache
from importlib import resources

import numpy as np

from .profile import Profile, read_profile_text

__all__ = ["WheelDimensions", "GENERIC_DIMENSIONS", "TABLE2_AXIAL_HZ", "make_profile", "generic_profile",
           "GENERIC_PROFILE_FILE"]

GENERIC_PROFILE_FILE = "generic_wheel_profile.csv"

# The paper's Table 2 (free modes): the axial modes 0L2 ... 0L8 [Hz]
TABLE2_AXIAL_HZ = {"0L2": 386.38, "0L3": 1028.8, "0L4": 1853.9, "0L5": 2776.3, "0L6": 3752.6,
                   "0L7": 4762.2, "0L8": 5794.7}


@dataclass(frozen=True)
class WheelDimensions:
    """Free dimensions of the generic section [m] (z = 0 at the rolling circle, +z to the flange)."""
    bore_radius: float = 0.095
    hub_radius: float = 0.15
    hub_z: tuple = (-0.06, 0.115)
    web_thickness_hub: float = 0.035
    web_thickness_rim: float = 0.025
    web_z_hub: float = 0.03
    web_z_rim: float = 0.0
    rim_depth: float = 0.06
    rolling_radius: float = 0.43


def make_profile(d: WheelDimensions = WheelDimensions(), name: str = "generic wheel") -> Profile:
    """The polygon of the section with dimensions ``d``."""
    R = d.rolling_radius
    r_ri = R - d.rim_depth
    tread = lambda z: R + z / 40.0  # noqa: E731 - the 1:40 cone, rising towards the flange
    pts = [(d.bore_radius, d.hub_z[0]), (d.bore_radius, d.hub_z[1]), (d.hub_radius, d.hub_z[1]),
           (d.hub_radius, d.web_z_hub + d.web_thickness_hub / 2), (r_ri, d.web_z_rim + d.web_thickness_rim / 2),
           (r_ri, 0.070),
           # flange: back face, tip, front face, root (its height above the tread 28 mm)
           (R + 0.018, 0.070), (R + 0.025, 0.066), (R + 0.028, 0.060), (R + 0.026, 0.053),
           (R + 0.017, 0.045), (R + 0.006, 0.040), (tread(0.033), 0.033)]
    pts += [(tread(z), z) for z in (0.02, 0.01, 0.0, -0.01, -0.02, -0.03, -0.04, -0.05, -0.065)]
    pts += [(r_ri, -0.065), (r_ri, d.web_z_rim - d.web_thickness_rim / 2),
            (d.hub_radius, d.web_z_hub - d.web_thickness_hub / 2), (d.hub_radius, d.hub_z[0])]
    r, z = np.array(pts).T
    return Profile(r, z, nominal_contact_z=0.0, tread=(-0.05, 0.03), name=name)


def axial_frequencies(d: WheelDimensions, element_size: float | None = None) -> dict:
    """0L2 ... 0L8 [Hz] of the section ``d`` (steel, clamped bore)."""
    from .modes import wheel_modes
    from .settings import FESettings
    m = wheel_modes(make_profile(d), settings=FESettings(max_harmonic=8, fmax=6600.0, element_size=element_size))
    return {k: float(m.frequency_hz[m.index(k)]) if k in m.names else float("nan") for k in TABLE2_AXIAL_HZ}


_TUNED = ("web_thickness_hub", "web_thickness_rim", "rim_depth", "web_z_hub")


def tune(start: WheelDimensions = WheelDimensions(), element_size: float = 0.009, verbose: bool = True):
    """Least-squares fit of ``_TUNED`` dimensions to Table 2's 0L2 ... 0L8 (log frequencies)."""
    from scipy.optimize import least_squares
    target = np.log(np.array(list(TABLE2_AXIAL_HZ.values())))

    def dims(x):
        return replace(start, **dict(zip(_TUNED, x)))

    def resid(x):
        f = np.array(list(axial_frequencies(dims(x), element_size).values()))
        res = np.where(np.isfinite(f), np.log(np.abs(f)) - target, 1.0)
        if verbose:
            print(" ".join(f"{v:.5f}" for v in x), " ".join(f"{r:+.4f}" for r in res), flush=True)
        return res

    x0 = np.array([getattr(start, k) for k in _TUNED])
    lo = np.array([0.015, 0.015, 0.04, 0.0])
    hi = np.array([0.06, 0.05, 0.09, 0.06])
    sol = least_squares(resid, x0, bounds=(lo, hi), diff_step=0.02, xtol=1e-4, ftol=1e-4, max_nfev=40)
    return dims(sol.x)


# tuned by ``tune()`` (least squares on a 9 mm mesh, stopped at max |log error| < 1 %)
GENERIC_DIMENSIONS = WheelDimensions(web_thickness_hub=0.0366, web_thickness_rim=0.0263, rim_depth=0.0538,
                                     web_z_hub=0.0)


@lru_cache(maxsize=1)
def generic_profile() -> Profile:
    """The shipped generic wheel section (``data/generic_wheel_profile.csv``)."""
    text = resources.files("squeal_model").joinpath("data/" + GENERIC_PROFILE_FILE).read_text()
    return read_profile_text(text, source=GENERIC_PROFILE_FILE)


def write_generic_profile(path, d: WheelDimensions = GENERIC_DIMENSIONS) -> None:
    p = make_profile(d, name="generic monobloc wheel")
    with open(path, "w", encoding="utf-8") as fh:
        fh.write("# generic monobloc wheel of squeal_model (rolling radius 0.43 m), generated by "
                 "python -m squeal_model.wheel.generic\n")
        fh.write("# dimensions [m]: " + ", ".join(f"{k} {v}" for k, v in asdict(d).items()) + "\n")
        fh.write(p.to_csv_text())

