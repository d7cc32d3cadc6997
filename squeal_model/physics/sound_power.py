"""The result of a sound-power computation: one-third-octave band powers and levels, the totals,
the per-mode split and the spectral lines (physics/radiation.py computes it; L = 10 log10(W / P_ref),
P_ref = 1 pW). Split from radiation.py, which re-exports it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["SoundPower", "P_REF"]

P_REF = 1e-12  # reference sound power [W]


@dataclass(eq=False)
class SoundPower:
    """Radiated sound power of one run (or one signal window).

    band_nominal_hz [Hz]; band_power_w, band_power_a_w [W] (unweighted, A-weighted);
    band_level_db [dB re 1 pW], band_level_dba [dB(A) re 1 pW]; power_w, power_a_w [W];
    level_db, level_dba [dB re 1 pW]; mode_names and mode_power_w [W] (per-mode split,
    unweighted); freq [Hz] and line_power_w [W] per spectral line; window [s]; method.
    """
    band_nominal_hz: np.ndarray
    band_power_w: np.ndarray
    band_power_a_w: np.ndarray
    power_w: float
    power_a_w: float
    mode_names: tuple
    mode_power_w: np.ndarray
    freq: np.ndarray = field(repr=False)
    line_power_w: np.ndarray = field(repr=False)
    window: float = 0.0
    method: str = "transfer"

    @staticmethod
    def _db(w):
        with np.errstate(divide="ignore"):
            return 10.0 * np.log10(np.asarray(w, dtype=float) / P_REF)

    @property
    def level_db(self) -> float:
        return float(self._db(self.power_w))

    @property
    def level_dba(self) -> float:
        return float(self._db(self.power_a_w))

    @property
    def band_level_db(self) -> np.ndarray:
        return self._db(self.band_power_w)

    @property
    def band_level_dba(self) -> np.ndarray:
        return self._db(self.band_power_a_w)

    def to_dict(self) -> dict:
        clean = lambda v: None if not math.isfinite(v) else round(float(v), 3)  # noqa: E731
        return {"sound_power_level_db": clean(self.level_db), "sound_power_level_dba": clean(self.level_dba),
                "window_s": self.window, "method": self.method,
                "third_octave_dba": {f"{c:g}": clean(v) for c, v in zip(self.band_nominal_hz, self.band_level_dba)}}

    def plot(self, ax=None):
        """One-third-octave sound power levels, unweighted and A-weighted."""
        import matplotlib.pyplot as plt
        if ax is None:
            _, ax = plt.subplots(figsize=(9, 4))
        x = np.arange(len(self.band_nominal_hz))
        floor = np.nanmax(np.r_[self.band_level_db[np.isfinite(self.band_level_db)], 0.0]) - 80.0
        ax.bar(x - 0.2, np.maximum(self.band_level_db, floor) - floor, 0.4, bottom=floor, label="L_W")
        ax.bar(x + 0.2, np.maximum(self.band_level_dba, floor) - floor, 0.4, bottom=floor, label="L_WA")
        ax.set_xticks(x)
        ax.set_xticklabels([f"{c:g}" for c in self.band_nominal_hz], rotation=90)
        ax.set_xlabel("one-third-octave band [Hz]")
        ax.set_ylabel("sound power level [dB re 1 pW]")
        ax.set_title(f"L_W = {self.level_db:.1f} dB, L_WA = {self.level_dba:.1f} dB(A)")
        ax.legend()
        ax.grid(alpha=0.3, axis="y")
        return ax
