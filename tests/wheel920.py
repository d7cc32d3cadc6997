"""A user's wheel unlike the generic one: 920 mm, curved web (an S-shaped mid-line), written as a
profile CSV with 48 vertices, the way a rolling-stock engineer would give it."""
import math

import numpy as np

from squeal_model.wheel.generic import WheelDimensions
from squeal_model.wheel.profile import Profile

DIMENSIONS = WheelDimensions(rolling_radius=0.46, bore_radius=0.1, hub_radius=0.16, hub_z=(-0.065, 0.11),
                             web_thickness_hub=0.034, web_thickness_rim=0.024, web_z_hub=0.03, web_z_rim=0.0,
                             rim_depth=0.055)
N_WEB = 12   # vertices along each face of the web


def profile() -> Profile:
    d = DIMENSIONS
    R = d.rolling_radius
    r_ri = R - d.rim_depth
    tread = lambda z: R + z / 40.0  # noqa: E731 - the 1:40 cone

    def web(side):   # one face of the curved web, from the hub to the rim
        pts = []
        for t in np.linspace(0.0, 1.0, N_WEB):
            r = d.hub_radius + t * (r_ri - d.hub_radius)
            zm = d.web_z_hub + t * (d.web_z_rim - d.web_z_hub) + 0.015 * math.sin(2 * math.pi * t)
            h = 0.5 * (d.web_thickness_hub + t * (d.web_thickness_rim - d.web_thickness_hub))
            pts.append((r, zm + side * h))
        return pts

    pts = [(d.bore_radius, d.hub_z[0]), (d.bore_radius, d.hub_z[1]), (d.hub_radius, d.hub_z[1])]
    pts += web(+1)
    pts += [(r_ri, 0.070), (R + 0.018, 0.070), (R + 0.025, 0.066), (R + 0.028, 0.060), (R + 0.026, 0.053),
            (R + 0.017, 0.045), (R + 0.006, 0.040), (tread(0.033), 0.033)]
    pts += [(tread(z), z) for z in (0.02, 0.01, 0.0, -0.01, -0.02, -0.03, -0.04, -0.05, -0.065)]
    pts += [(r_ri, -0.065)]
    pts += web(-1)[::-1]
    pts += [(d.hub_radius, d.hub_z[0])]
    r, z = np.array(pts).T
    return Profile(r, z, nominal_contact_z=0.0, tread=(-0.05, 0.03), name="920 mm curved web")


def write_profile_csv(path) -> None:
    """The profile as a user's CSV: a header, r and z in mm, no tread comment (the command finds it)."""
    p = profile()
    with open(path, "w") as fh:
        fh.write("# 920 mm wheel, curved web; r, z in mm, z = 0 at the nominal rolling circle\nr,z\n")
        for a, b in zip(p.r, p.z):
            fh.write(f"{1e3 * a:.4f},{1e3 * b:.4f}\n")
