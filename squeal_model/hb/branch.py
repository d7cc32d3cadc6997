"""The result of a continuation (continuation.py): a branch of periodic cycles with each point's
parameter value, peak-to-peak contact velocity, frequency and Floquet stability, the bifurcations found
on it, ``to_dict`` and ``.plot()`` (the bifurcation diagram; matplotlib imported inside). No numerics.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .bifurcations import PARAMETERS

__all__ = ["Branch"]


@dataclass(eq=False)
class Branch:
    """A branch of periodic cycles: parameter [its unit], values, peak_to_peak [m/s],
    frequency_hz [Hz], stable, floquet_max [-] per point (nan: Hill's method failed there,
    stability unknown); bifurcations (dicts with kind,
    value, between); end (why the branch stopped); cycles (the HBCycle of every point)."""
    parameter: str
    values: np.ndarray
    peak_to_peak: np.ndarray
    frequency_hz: np.ndarray
    stable: np.ndarray
    floquet_max: np.ndarray
    bifurcations: list
    end: str
    seconds: float
    cycles: list = field(repr=False, default_factory=list)

    @property
    def track(self):
        """The rail's label the branch is on (its blocks', track/blocks.py), None on the rigid rail."""
        rail = getattr(self.cycles[0], "rail", None) if self.cycles else None
        return None if rail is None else rail.label

    def to_dict(self) -> dict:
        return {"parameter": self.parameter, "unit": PARAMETERS[self.parameter][1], "track": self.track,
                "points": [{"value": float(v), "peak_to_peak_velocity": float(a), "frequency_hz": float(f),
                            "stable": bool(s) if np.isfinite(m) else None,
                            "floquet_max": float(m) if np.isfinite(m) else None}
                           for v, a, f, s, m in zip(self.values, self.peak_to_peak, self.frequency_hz, self.stable,
                                                    self.floquet_max)],
                "bifurcations": self.bifurcations, "end": self.end, "seconds": self.seconds}

    def plot(self, ax=None, runs=None, torus=None):
        """Bifurcation diagram: p-p contact velocity against the parameter, stable solid,
        unstable dashed, bifurcations marked; ``runs``: (value, p-p) of time integrations;
        ``torus``: (value, p-p) of a quasi-periodic torus branch (stability not computed)."""
        import matplotlib.pyplot as plt
        if ax is None:
            _, ax = plt.subplots(figsize=(8, 4.8), constrained_layout=True)
        v, a, s = self.values, self.peak_to_peak, self.stable
        known = np.isfinite(self.floquet_max)
        for j in range(len(v) - 1):
            if not (known[j] and known[j + 1]):   # a point's multipliers not computed (or Hill failed there)
                ax.plot(v[j:j + 2], a[j:j + 2], ":", color="0.4", lw=1.5)
                continue
            st = s[j] and s[j + 1]
            ax.plot(v[j:j + 2], a[j:j + 2], "-" if st else "--", color="C0" if st else "C3", lw=1.5)
        if known.any():
            ax.plot([], [], "-", color="C0", label="HB, stable")
            ax.plot([], [], "--", color="C3", label="HB, unstable")
        if not known.all():
            ax.plot([], [], ":", color="0.4", label="HB, stability not computed")
        marks = {"fold": "s", "period_doubling": "D", "neimark_sacker": "^", "hopf": "o"}
        for b in self.bifurcations:
            ax.plot(b["value"], b.get("peak_to_peak_velocity", 0.0), marks[b["kind"]], color="k", mfc="none", ms=9,
                    label=b["kind"])
        if torus:
            tv, ta = zip(*sorted(torus))
            ax.plot(tv, ta, ":", color="C1", lw=2, label="torus HB (quasi-periodic), stability not computed")
        if runs:
            rv, ra = zip(*runs)
            ax.plot(rv, ra, "x", color="C2", ms=7, label="time integration end states")
        ax.set(xlabel=f"{self.parameter} [{PARAMETERS[self.parameter][1]}]", ylabel="p-p contact velocity [m/s]",
               title="branch of periodic cycles (harmonic balance)" + ("" if self.track is None
                                                                       else f"\non the rail {self.track}"))
        ax.grid(alpha=0.3)
        h, l = ax.get_legend_handles_labels()
        keep = dict(zip(l, h))
        ax.legend(keep.values(), keep.keys(), fontsize=8)
        return ax
