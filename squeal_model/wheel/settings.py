"""Parameters of a wheel's finite-element modal analysis, as frozen dataclasses (SI units).

    WheelMaterial:  E [Pa], nu [-], rho [kg/m^3] of an isotropic linear-elastic wheel
    FESettings:     the bore condition, the harmonics n = 0..N, the frequency range [Hz], the mesh
    DampingModel:   modal damping ratios xi [-] per family (L axial, R radial, C circumferential)

``validate()`` collects every problem and raises one ValidationError naming each parameter,
its value and the allowed range.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from ..parameters import _Validated, check_range

__all__ = ["WheelMaterial", "FESettings", "DampingModel", "BORE_CONDITIONS", "STEEL"]

BORE_CONDITIONS = ("clamped", "free")


class _Frozen(_Validated):
    def replace(self, **changes):
        return dataclasses.replace(self, **changes)


@dataclass(frozen=True)
class WheelMaterial(_Frozen):
    """youngs_modulus E [Pa], poisson_ratio nu [-], density rho [kg/m^3]."""
    youngs_modulus: float = 2.1e11
    poisson_ratio: float = 0.3
    density: float = 7800.0

    def problems(self) -> list[str]:
        p: list[str] = []
        check_range(p, "youngs_modulus", self.youngs_modulus, 1e6, 1e13, unit="Pa")
        check_range(p, "poisson_ratio", self.poisson_ratio, 0.0, 0.49, unit="")
        check_range(p, "density", self.density, 1.0, 1e5, unit="kg/m^3")
        return p


STEEL = WheelMaterial()


@dataclass(frozen=True)
class FESettings(_Frozen):
    """bore: "clamped" (all displacements zero on the bore) or "free";
    max_harmonic N [-]: harmonics n = 0..N (nodal diameters); fmax [Hz]: modes kept up to it;
    element_size [m]: target mesh size (None: a fifth of the thinnest part, see ``wheel_modes``);
    quads: quadrilateral (Q2, 9-node) instead of triangular (P2, 6-node) elements."""
    bore: str = "clamped"
    max_harmonic: int = 10
    fmax: float = 7000.0
    element_size: float | None = None
    quads: bool = False

    def problems(self) -> list[str]:
        p: list[str] = []
        if self.bore not in BORE_CONDITIONS:
            p.append(f"bore = {self.bore!r} is not one of {', '.join(BORE_CONDITIONS)}")
        if not (isinstance(self.max_harmonic, int) and 0 <= self.max_harmonic <= 60):
            p.append(f"max_harmonic = {self.max_harmonic!r} is outside the allowed range [0, 60] (an integer)")
        check_range(p, "fmax", self.fmax, 0.0, 1e6, lo_open=True, unit="Hz")
        if self.element_size is not None:
            check_range(p, "element_size", self.element_size, 0.0, 10.0, lo_open=True, unit="m")
        return p


@dataclass(frozen=True)
class DampingModel(_Frozen):
    """Modal damping ratios [-] by family, and per mode. Default 1e-4 for every family: the free
    damping of the paper's Table 2 for its elastic modes (0L2 ... 0L8). ``per_mode``: (selector,
    ratio) pairs, a selector a mode name (``0L2``) or a harmonic (``n0``: every mode of nodal diameter
    0, as the axle damps the n = 0 and n = 1 modes); a name wins over a harmonic, both over the family."""
    axial: float = 1e-4
    radial: float = 1e-4
    circumferential: float = 1e-4
    per_mode: tuple = ()

    def ratio(self, family: str, name: str | None = None, harmonic: int | None = None) -> float:
        given = dict(self.per_mode)
        if name is not None and name in given:
            return float(given[name])
        if harmonic is not None and f"n{int(harmonic)}" in given:
            return float(given[f"n{int(harmonic)}"])
        return {"L": self.axial, "R": self.radial, "C": self.circumferential}.get(family, self.axial)

    def problems(self) -> list[str]:
        p: list[str] = []
        for k in ("axial", "radial", "circumferential"):
            check_range(p, f"damping {k}", getattr(self, k), 0.0, 10.0, hi_open=True)
        for sel, xi in self.per_mode:
            check_range(p, f"damping of {sel}", xi, 0.0, 10.0, hi_open=True)
        return p
