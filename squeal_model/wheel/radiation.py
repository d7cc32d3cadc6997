"""Each mode's sound radiation from the wheel's own shape: the FE mode's normal velocity on the
section's boundary, radiated by the axisymmetric boundary-element method (``bem``).

A mode i with n nodal diameters moves the surface with the normal velocity, per unit modal
velocity q_dot_i (amplitude; the cos member, as the base holds it),

    v_n(s, theta) = (U_i(s) n_r(s) + W_i(s) n_z(s)) cos n theta          [m/s per unit q_dot]

(the circumferential V_i is tangential to every surface of revolution), zero on the bore, which
the axle fills. At the mode's own frequency f_i the BEM gives its sound power W_i, from which

    sigma_i = W_i / (rho0 c0 S <v_n^2>_i)                    radiation efficiency [-]
    A_i     = W_i / (rho0 c0 <q_dot_i^2>) = sigma_i S <v_n^2>_i / <q_dot_i^2>     [m^2 per unit q^2]

with S the whole surface of revolution of the section (bore excluded) and <.> the mean square
over the surface and time. A_i is the base's ``radiation_area_m2`` column: the radiation model
(physics/radiation.py, the core's monitor) takes it in place of its default rho0 c0 S sigma(f_i)
g_i, keeping the family formula's shape sigma(f) / sigma(f_i) around f_i (a squeal line sits at
its mode's frequency). A mode whose pair member is the cos one radiates as its twin: both carry
the same A_i, and the base holds one.

Panels: at most a sixth of the wavelength at f_i and ``max_panel`` [m]; CHIEF points: the
centroids of some of the mesh's elements, spread over the section (deterministic).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from .bem import panels_of_polygon, radiation

__all__ = ["ModeRadiation", "mode_radiation"]


@dataclass(frozen=True, eq=False)
class ModeRadiation:
    """The BEM radiation of a wheel's modes at their own frequencies (SI units).

    names, frequency_hz [Hz], harmonic [-]: the modes;  efficiency: sigma_i [-];
    radiation_area: A_i [m^2 per unit modal coordinate^2];  surface_mean_square: <v_n^2>_i per
    <q_dot_i^2> [m^2/s^2 per (unit/s)^2];  area: S [m^2];  panels: panels used per mode [-]."""
    names: tuple
    frequency_hz: np.ndarray
    harmonic: np.ndarray
    efficiency: np.ndarray
    radiation_area: np.ndarray
    surface_mean_square: np.ndarray
    area: float
    panels: np.ndarray
    seconds: float = 0.0

    def table(self) -> str:
        rows = [f"{'name':>8} {'n':>3} {'f [Hz]':>10} {'sigma':>8} {'A [m^2]':>11} {'panels':>6}"]
        for k, nm in enumerate(self.names):
            rows.append(f"{nm:>8} {int(self.harmonic[k]):>3} {self.frequency_hz[k]:>10.1f} "
                        f"{self.efficiency[k]:>8.4f} {self.radiation_area[k]:>11.4g} {int(self.panels[k]):>6}")
        return "\n".join(rows)

    def to_dict(self) -> dict:
        return {"area_m2": self.area, "seconds": self.seconds,
                "modes": [{"name": nm, "n": int(self.harmonic[k]), "frequency_hz": float(self.frequency_hz[k]),
                           "radiation_efficiency": float(self.efficiency[k]),
                           "radiation_area_m2": float(self.radiation_area[k])} for k, nm in enumerate(self.names)]}

    def plot(self, ax=None, formula=None):
        """sigma_i against f_i, by harmonic; ``formula``: optional (f, sigma) curves to draw beside."""
        import matplotlib.pyplot as plt
        if ax is None:
            _, ax = plt.subplots(figsize=(6, 4))
        for n in np.unique(self.harmonic):
            k = self.harmonic == n
            ax.loglog(self.frequency_hz[k], self.efficiency[k], "o", ms=4, label=f"n = {int(n)}")
        for f, s, lbl in formula or ():
            ax.loglog(f, s, "-", lw=0.8, label=lbl)
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel("radiation efficiency [-]")
        ax.grid(True, which="both", lw=0.3)
        ax.legend(fontsize=7, ncol=2)
        return ax


def _chief_points(modes, count: int = 8) -> np.ndarray:
    """Centroids of ``count`` of the mesh's elements, spread over the section by r then z."""
    mesh = modes.matrices.basis.mesh
    c = mesh.p[:, mesh.t[:3]].mean(axis=1)
    order = np.lexsort((c[1], c[0]))
    pick = order[np.linspace(0, len(order) - 1, count + 2).round().astype(int)[1:-1]]
    return c[:, pick]


def _bore(panels, prof) -> np.ndarray:
    """The panels on the bore (normal -e_r at r_min), which the axle fills."""
    return (np.abs(panels.nr + 1.0) < 1e-9) & (panels.r <= prof.r_min * (1 + 1e-9))


def _boundary_velocity(modes, panels, k: int, bore) -> np.ndarray:
    """v_n per panel midpoint for mode k (0 on the bore)."""
    prof = modes.profile
    inward = 1e-7 * max(prof.r_max, 1.0)
    pts = np.vstack([panels.r - inward * panels.nr, panels.z - inward * panels.nz])
    U, W, _ = modes.evaluate(pts, k)[:, :, 0]
    v = U * panels.nr + W * panels.nz
    v[bore] = 0.0
    return v


def mode_radiation(modes, which=None, max_panel: float = 0.02, air_density: float = 1.21,
                   sound_speed: float = 343.0, chief: int = 8) -> ModeRadiation:
    """The radiation of WheelModes ``modes`` (all elastic ones, or the names/positions ``which``)
    at their own frequencies. Panels at most min(max_panel, c0 / (6 f)) [m]; ``chief`` interior
    points (0: none)."""
    t0 = time.perf_counter()
    prof = modes.profile
    idx = [k for k in range(modes.n_modes) if modes.family[k] != "rigid"] if which is None else \
        [modes.index(m) if isinstance(m, str) else int(m) for m in which]
    pts = _chief_points(modes, chief) if chief else None
    sig, area, ms, npan = [], [], [], []
    S = None
    for k in idx:
        f = float(modes.frequency_hz[k])
        size = min(max_panel, sound_speed / (6.0 * f))
        panels = panels_of_polygon(prof.r, prof.z, size)
        bore = _bore(panels, prof)
        v = _boundary_velocity(modes, panels, k, bore)
        res = radiation(panels, f, int(modes.harmonic[k]), v, chief=pts, air_density=air_density,
                        sound_speed=sound_speed)
        S = float(2 * math.pi * np.sum((panels.r * panels.h)[~bore]))
        msq = res.mean_square_velocity * panels.area / S          # over the wetted surface
        sig.append(res.power_w / (air_density * sound_speed * S * msq) if msq > 0 else 0.0)
        # <q_dot^2> = 1/2 for the unit amplitude
        area.append(res.power_w / (air_density * sound_speed * 0.5))
        ms.append(msq / 0.5)
        npan.append(len(panels))
    return ModeRadiation(tuple(modes.names[k] for k in idx), modes.frequency_hz[idx].copy(),
                         modes.harmonic[idx].copy(), np.array(sig), np.array(area), np.array(ms),
                         S if S is not None else 0.0, np.array(npan), time.perf_counter() - t0)
