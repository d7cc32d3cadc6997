"""The rail's receptance: a Timoshenko beam on discrete, periodic two-layer supports.

The rail bends (vertically about its horizontal axis, laterally about its vertical one) as a
Timoshenko beam, w(x) and the section's rotation theta(x), with structural damping:

    EI (1 + i eta) theta'' + kappa G A (1 + i eta) (w' - theta) + rho I omega^2 theta = 0
    kappa G A (1 + i eta) (w'' - theta') + rho A omega^2 w = -F delta(x - x_F) + sum_j k_s(omega) w(x_j) delta(x - x_j)

supported at every rail seat x_j = j d by k_s(omega), the pad in series with the sleeper's mass on
the ballast (parameters.Track.support_stiffness). The method: a finite model of a long track
section, many bays (``bays``, default 160: 96 m at 0.6 m) of Timoshenko elements (two nodes, w
and theta, the exact static shape functions of Friedman and Kosmatka 1993: stiffness exact, no
shear locking at any element length; ``elements_per_bay`` 40, 15 mm at 0.6 m: within 0.4 dB of a
60-element bay up to 10 kHz, where the beam's second, shear branch has cut on at
sqrt(kappa G A / rho I) / 2 pi, 5.1 kHz for UIC60, and its short waves need the fine elements),
whose loss factor rises towards both ends (the last
``absorbing`` bays, quadratically to 1) so that the waves leaving the middle are absorbed, not
reflected. Why a finite model and not periodic-structure theory: the same banded solve gives the
point receptance above a sleeper and at mid-span, every transfer receptance along the rail (the
decay rate) and any later coupling to the wheel, with no Floquet bookkeeping; the ends are far
enough that their reflections are below the rail's own damping (tests/test_track.py checks that
doubling the section changes the receptances by less than 0.5 dB over 50 Hz - 10 kHz).

Pinned-pinned frequency: the first bending mode of one span between rigid supports, the
Timoshenko dispersion relation at k = pi / d,

    EI k^4 - omega^2 (rho A + rho I k^2 (1 + E / (kappa G))) + omega^4 rho^2 I / (kappa G) = 0

(lower root), Euler-Bernoulli's omega = k^2 sqrt(EI / rho A) when kappa G -> inf, rho I -> 0.

Decay rate (EN 15461): DR = 4.343 / sum_n (|A(x_n)|^2 / |A(x_0)|^2) dx_n [dB/m] over transfer
receptances A(x_n) from the excitation at mid-span to points every half span along the rail
(out to ``decay_length``), per one-third-octave band (band sums of |A|^2).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..parameters import ValidationError
from .parameters import Track

__all__ = ["TrackReceptance", "receptance", "pinned_pinned_hz", "element_matrices", "DIRECTIONS",
           "THIRD_OCTAVES_HZ"]

DIRECTIONS = ("vertical", "lateral")
THIRD_OCTAVES_HZ = tuple(1000.0 * 10 ** (x / 10) for x in range(-13, 11))   # 50 Hz ... 10 kHz (exact centres)


def _second_moment(track: Track, direction: str) -> float:
    return track.rail.second_moment_vertical if direction == "vertical" else track.rail.second_moment_lateral


def pinned_pinned_hz(track: Track, direction: str = "vertical", euler: bool = False) -> float:
    """The pinned-pinned frequency [Hz] of one span d (module docstring)."""
    r = track.rail
    I = _second_moment(track, direction)
    k = math.pi / track.sleeper.spacing
    E, kG, rho, A = r.youngs_modulus, r.shear_coefficient * r.shear_modulus, r.density, r.area
    if euler:
        return k * k * math.sqrt(E * I / (rho * A)) / (2 * math.pi)
    a = rho * rho * I / kG
    b = rho * A + rho * I * k * k * (1 + E / kG)
    c = E * I * k ** 4
    w2 = (b - math.sqrt(b * b - 4 * a * c)) / (2 * a)
    return math.sqrt(w2) / (2 * math.pi)


def element_matrices(E: float, G: float, kappa: float, rho: float, A: float, I: float, L: float):
    """(K, M) 4x4 of a Timoshenko beam element of length L [m], DOFs (w1, theta1, w2, theta2):
    Friedman and Kosmatka's (1993) stiffness and consistent mass (translation and rotary inertia),
    Phi = 12 EI / (kappa G A L^2)."""
    phi = 12 * E * I / (kappa * G * A * L * L)
    K = E * I / (L ** 3 * (1 + phi)) * np.array([
        [12, 6 * L, -12, 6 * L],
        [6 * L, (4 + phi) * L * L, -6 * L, (2 - phi) * L * L],
        [-12, -6 * L, 12, -6 * L],
        [6 * L, (2 - phi) * L * L, -6 * L, (4 + phi) * L * L]])
    p2 = phi * phi
    ct = rho * A * L / (210 * (1 + phi) ** 2)
    a, b = 70 * p2 + 147 * phi + 78, (35 * p2 + 77 * phi + 44) * L / 4
    c, d = 35 * p2 + 63 * phi + 27, (35 * p2 + 63 * phi + 26) * L / 4
    e, f = (7 * p2 + 14 * phi + 8) * L * L / 4, (7 * p2 + 14 * phi + 6) * L * L / 4
    Mt = ct * np.array([[a, b, c, -d], [b, e, d, -f], [c, d, a, -b], [-d, -f, -b, e]])
    cr = rho * I / (30 * (1 + phi) ** 2 * L)
    g, h = (15 * phi - 3) * L, (10 * p2 + 5 * phi + 4) * L * L
    q = (5 * p2 - 5 * phi - 1) * L * L
    Mr = cr * np.array([[36, -g, -36, -g], [-g, h, g, q], [-36, g, 36, g], [-g, q, g, h]])
    return K, Mt + Mr


@dataclass(eq=False)
class TrackReceptance:
    """Receptances of a track [m/N] at frequencies ``frequency_hz`` [Hz]: ``point[direction]
    [position]`` (position "above_sleeper" or "mid_span"), the transfer receptances from mid-span
    ``transfer[direction]`` (n_freq, n_points) at distances ``distances`` [m], the decay rates
    [dB/m] per one-third-octave band ``decay_rate[direction]`` at ``band_hz`` [Hz], and the
    pinned-pinned frequencies [Hz]."""
    track: Track
    frequency_hz: np.ndarray
    point: dict
    transfer: dict
    distances: np.ndarray
    band_hz: np.ndarray
    decay_rate: dict
    pinned_pinned_hz: dict
    seconds: float = 0.0
    settings: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return {"track": self.track.name, "source": self.track.source, "parameters": self.track.to_dict(),
                "pinned_pinned_hz": self.pinned_pinned_hz, "frequency_hz": self.frequency_hz.tolist(),
                "receptance": {d: {pos: [[float(z.real), float(z.imag)] for z in self.point[d][pos]]
                                   for pos in self.point[d]} for d in self.point},
                "band_hz": self.band_hz.tolist(),
                "decay_rate_db_per_m": {d: [float(x) for x in self.decay_rate[d]] for d in self.decay_rate}}

    def plot(self):
        """Point receptance magnitudes (above a sleeper, mid-span) and the decay rates."""
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(1, 2, figsize=(11, 4))
        for d, ls in zip(self.point, ("-", "--")):
            for pos in self.point[d]:
                ax[0].loglog(self.frequency_hz, np.abs(self.point[d][pos]), ls, label=f"{d}, {pos.replace('_', ' ')}")
            ax[0].axvline(self.pinned_pinned_hz[d], color="0.6", lw=0.8, ls=ls)
            ax[1].semilogx(self.band_hz, self.decay_rate[d], "o" + ls, label=d)
        ax[0].set(xlabel="frequency [Hz]", ylabel="|receptance| [m/N]", title=self.track.name)
        ax[1].set(xlabel="one-third-octave band [Hz]", ylabel="decay rate [dB/m]", yscale="log")
        for a in ax:
            a.grid(alpha=0.3, which="both")
            a.legend(fontsize=7)
        fig.tight_layout()
        return fig


def _banded(n_nodes, ke, me, eta_el):
    """Banded (7, 2 n_nodes) K (complex, with each element's loss factor) and M of the rail."""
    N = 2 * n_nodes
    Kb = np.zeros((7, N), complex)
    Mb = np.zeros((7, N))
    for e in range(n_nodes - 1):
        i0 = 2 * e
        for a in range(4):
            for b in range(4):
                i, j = i0 + a, i0 + b
                Kb[3 + i - j, j] += ke[a, b] * (1 + 1j * eta_el[e])
                Mb[3 + i - j, j] += me[a, b]
    return Kb, Mb


def receptance(track: Track, frequency_hz=None, directions=DIRECTIONS, bays: int = 160, elements_per_bay: int = 40,
               absorbing: int = 30, decay_length: float = 30.0) -> TrackReceptance:
    """The receptances and decay rates of ``track`` (module docstring) at ``frequency_hz`` [Hz]
    (default 300 log-spaced from 50 Hz to 10 kHz), for the ``directions``."""
    from scipy.linalg import solve_banded
    track.validate()
    f = np.geomspace(50.0, 1e4, 300) if frequency_hz is None else np.asarray(frequency_hz, float).reshape(-1)
    p = []
    if not (f.size and np.all(np.isfinite(f)) and np.all(f > 0) and f.max() <= 1e5):
        p.append("frequency_hz: every frequency must be finite, in (0, 1e5] Hz")
    if not (isinstance(bays, int) and 40 <= bays <= 2000 and bays % 2 == 0):
        p.append(f"bays = {bays!r} is outside the allowed range [40, 2000] (even)")
    if not (isinstance(elements_per_bay, int) and 2 <= elements_per_bay <= 100 and elements_per_bay % 2 == 0):
        p.append(f"elements_per_bay = {elements_per_bay!r} is outside the allowed range [2, 100] (even)")
    if isinstance(bays, int) and not (isinstance(absorbing, int) and 0 <= absorbing <= bays // 4):
        p.append(f"absorbing = {absorbing!r} is outside the allowed range [0, bays / 4]")
    bad = [d for d in directions if d not in DIRECTIONS]
    p += [f"direction = {d!r} is not one of {', '.join(DIRECTIONS)}" for d in bad]
    if p:
        raise ValidationError(p, "track receptance")
    t0 = time.perf_counter()
    r, d = track.rail, track.sleeper.spacing
    ne = bays * elements_per_bay
    n_nodes = ne + 1
    L = d / elements_per_bay
    x_el = (np.arange(ne) + 0.5) * L
    span = bays * d
    edge = np.minimum(x_el, span - x_el) / (absorbing * d) if absorbing else np.ones(ne)
    eta = r.loss_factor + (1.0 - r.loss_factor) * np.clip(1.0 - edge, 0.0, 1.0) ** 2   # absorbing ends
    seats = np.arange(0, n_nodes, elements_per_bay)
    mid_seat = seats[len(seats) // 2]
    mid_span = mid_seat + elements_per_bay // 2
    step = elements_per_bay // 2
    far = [mid_span + k * step for k in range(0, int(decay_length / (d / 2)) + 1) if mid_span + k * step < n_nodes]
    distances = (np.array(far) - mid_span) * L
    omega = 2 * np.pi * f
    point, transfer, decay = {}, {}, {}
    band_edges = [(c * 10 ** (-1 / 20), c * 10 ** (1 / 20)) for c in THIRD_OCTAVES_HZ]
    bands = [k for k, (lo, hi) in enumerate(band_edges) if np.any((f >= lo) & (f < hi))]
    for direction in directions:
        ke, me = element_matrices(r.youngs_modulus, r.shear_modulus, r.shear_coefficient, r.density, r.area,
                                  _second_moment(track, direction), L)
        Kb, Mb = _banded(n_nodes, ke, me, eta)
        pts = {"above_sleeper": np.zeros(len(f), complex), "mid_span": np.zeros(len(f), complex)}
        tr = np.zeros((len(f), len(far)), complex)
        rhs = np.zeros((2 * n_nodes, 2), complex)   # unit forces above the middle sleeper and at mid-span
        rhs[2 * mid_seat, 0] = rhs[2 * mid_span, 1] = 1.0
        for k, w in enumerate(omega):
            ab = Kb - w * w * Mb
            ab[3, 2 * seats] += track.support_stiffness(w, direction)
            u = solve_banded((3, 3), ab, rhs, check_finite=False)
            pts["above_sleeper"][k], pts["mid_span"][k] = u[2 * mid_seat, 0], u[2 * mid_span, 1]
            tr[k] = u[2 * np.array(far), 1]
        point[direction], transfer[direction] = pts, tr
        dx = np.gradient(distances) if len(distances) > 1 else np.ones(1)
        dr = []
        for b in bands:
            lo, hi = band_edges[b]
            sel = (f >= lo) & (f < hi)
            e = np.sum(np.abs(tr[sel]) ** 2, axis=0)
            dr.append(4.343 / float(np.sum(e / e[0] * dx)))
        decay[direction] = np.array(dr)
    pp = {dd: pinned_pinned_hz(track, dd) for dd in directions}
    return TrackReceptance(track, f, point, transfer, distances, np.array([THIRD_OCTAVES_HZ[b] for b in bands]),
                           decay, pp, time.perf_counter() - t0,
                           {"bays": bays, "elements_per_bay": elements_per_bay, "absorbing": absorbing,
                            "decay_length": decay_length})
