"""The shooting's data (studies/shooting.py): its starting point (``OrbitGuess``), its result
(``PeriodicOrbit``: the orbit over one period, its Floquet multipliers, ``to_dict`` and ``.plot()``) and
the peak-to-peak of sampled extrema refined by parabolas through three samples,

    w_ext = w_k - (w_(k-1) - w_(k+1))^2 / (8 (w_(k-1) - 2 w_k + w_(k+1))).

No numerics of the shooting here; numpy only (matplotlib inside ``plot``).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["OrbitGuess", "PeriodicOrbit", "peak_to_peak"]


def peak_to_peak(w: np.ndarray, periodic: bool = False) -> float:
    """max - min of samples w, each extremum refined by a parabola through three samples."""
    w = np.asarray(w, dtype=float)
    out = []
    for sgn in (1.0, -1.0):
        k = int(np.argmax(sgn * w))
        if periodic or 0 < k < len(w) - 1:
            a, b, c = w[k - 1], w[k], w[(k + 1) % len(w)]
            den = a - 2 * b + c
            out.append(b - 0.125 * (a - c) ** 2 / den if den != 0 else b)
        else:
            out.append(w[k])
    return float(out[0] - out[1])


@dataclass(frozen=True)
class OrbitGuess:
    """Starting point of the shooting: relative state q0, q_dot0 [modal], period [s]; on a rail
    ``rail``: its blocks' (q, v) (Stepper.rail_state; None: at rest under the quasi-static force)."""
    q: np.ndarray
    v: np.ndarray
    period: float
    source: str
    rail: tuple | None = None


@dataclass(eq=False)
class PeriodicOrbit:
    """A periodic limit cycle and its Floquet multipliers.

    period [s], frequency_hz [Hz]; q0, v0: relative initial state [modal] (u_dot(0) = 0);
    t [s], u [m] (relative to U_st), ud [m/s], F [N]: one period at every step;
    peak_to_peak_velocity [m/s] (extrema refined by parabolas); multipliers: all 2n Floquet
    multipliers [-], largest modulus first; trivial: index of the trivial one;
    max_multiplier: largest |mu| but the trivial one; mode_of: index of the mode holding most
    of each multiplier's eigenvector (energy norm); unstable_mode: that mode for the largest
    non-trivial multiplier; stable: max_multiplier < 1; liouville_error: |sum log|mu| - the
    discrete Liouville value|; converged, iterations, residual (|P - z0| / |z0|); n_steps, dt [s];
    scheme: the time integration scheme of the period map.
    """
    name: str
    period: float
    q0: np.ndarray
    v0: np.ndarray
    u: np.ndarray
    ud: np.ndarray
    F: np.ndarray
    peak_to_peak_velocity: float
    multipliers: np.ndarray
    trivial: int
    max_multiplier: float
    mode_of: np.ndarray
    liouville_error: float
    converged: bool
    iterations: int
    residual: float
    n_steps: int
    seconds: float
    source: str = ""
    mode_names: tuple = field(repr=False, default=())
    vectors: np.ndarray = field(repr=False, default=None)
    scheme: str = "newmark"
    rail: object = field(repr=False, default=None)   # the rail's blocks the orbit is on (None: rigid)
    rail_state: tuple | None = field(repr=False, default=None)   # on a rail its blocks' (q, v) at the orbit's start

    @property
    def frequency_hz(self) -> float:
        return 1.0 / self.period

    @property
    def dt(self) -> float:
        return self.period / self.n_steps

    @property
    def t(self) -> np.ndarray:
        """Instants of u, ud, F [s]."""
        return np.arange(self.n_steps + 1) * self.dt

    @property
    def stable(self) -> bool:
        return bool(self.max_multiplier < 1.0)

    @property
    def trivial_multiplier(self) -> complex:
        return complex(self.multipliers[self.trivial])

    def _nontrivial(self):
        return [j for j in range(len(self.multipliers)) if j != self.trivial]

    @property
    def unstable_mode(self) -> str:
        return self.mode_names[self.mode_of[self._nontrivial()[0]]]

    @property
    def unstable_modes(self) -> list:
        """Modes dominating the non-trivial multipliers with |mu| > 1, largest first."""
        out = [self.mode_names[self.mode_of[j]] for j in self._nontrivial() if abs(self.multipliers[j]) > 1.0]
        return list(dict.fromkeys(out))

    def to_dict(self) -> dict:
        top = self._nontrivial()[:6]
        return {"name": self.name, "frequency_hz": self.frequency_hz, "period_s": self.period,
                "peak_to_peak_velocity": self.peak_to_peak_velocity, "stable": self.stable,
                "max_multiplier": self.max_multiplier, "unstable_modes": self.unstable_modes,
                "trivial_multiplier": [self.trivial_multiplier.real, self.trivial_multiplier.imag],
                "largest_multipliers": [{"mu": [float(self.multipliers[j].real), float(self.multipliers[j].imag)],
                                         "abs": float(abs(self.multipliers[j])),
                                         "mode": self.mode_names[self.mode_of[j]]} for j in top],
                "liouville_error": self.liouville_error if np.isfinite(self.liouville_error) else None,
                "converged": self.converged,
                "iterations": self.iterations, "residual": self.residual, "n_steps": self.n_steps,
                "dt": self.dt, "scheme": self.scheme, "seconds": self.seconds, "guess": self.source,
                "track": None if self.rail is None else self.rail.label}

    def plot(self, axes=None):
        """Phase plot of the orbit and its Floquet multipliers against the unit circle."""
        import matplotlib.pyplot as plt
        if axes is None:
            _, axes = plt.subplots(1, 2, figsize=(11, 4.5), constrained_layout=True)
        axes[0].plot(self.u * 1e6, self.ud, color="C0" if self.stable else "C3")
        axes[0].set_xlabel(r"$u - U_{st}$ [$\mu$m]")
        axes[0].set_ylabel(r"$\dot u$ [m/s]")
        axes[0].set_title(f"{self.name}: {self.frequency_hz:.2f} Hz, p-p {self.peak_to_peak_velocity:.4f} m/s")
        mu = self.multipliers
        axes[1].plot(np.angle(mu) / np.pi, np.abs(mu), "o", ms=4, mfc="none")
        axes[1].plot(np.angle(mu[self.trivial]) / np.pi, abs(mu[self.trivial]), "k+", ms=10, label="trivial")
        axes[1].axhline(1.0, color="k", lw=0.8)
        axes[1].set(xlabel=r"arg $\mu$ / $\pi$", ylabel=r"$|\mu|$", ylim=(max(0.9, np.abs(mu).min() - 0.01), None),
                    title=f"Floquet multipliers: max |mu| = {self.max_multiplier:.6f} "
                          f"({'stable' if self.stable else 'unstable, ' + self.unstable_mode})")
        axes[1].legend(loc="lower right")
        for ax in axes:
            ax.grid(alpha=0.3)
        return axes
