"""Limit-cycle analysis of a run's final state.

Spectrum of the final window T_w (default 1.25 s, 0.8 Hz resolution) of x = u_dot - mean:

    X(f_k) = 2 |sum_n w_n x_n exp(-2 pi i k n / N)| / sum_n w_n     (Hann window w, amplitude [m/s])

Peaks: local maxima above ``rel_threshold`` times the largest one (default 1e-2, -40 dB)
and above ``f_min`` (default 50 Hz, which leaves out the slow drift of the 10 Hz wheelset
modes), their frequencies refined by a parabola through the log amplitudes of three bins.

Classification (documented criterion):
  * periodic: some f0 = f_p / k (f_p a peak, k = 1..4, f0 >= f_min) places every peak
    within ``tol_hz`` (default 2 bins) of an integer multiple of f0; the largest such f0
    is the fundamental.
  * quasi-periodic otherwise: fundamentals are picked greedily, peaks within 2 % of a
    linearly unstable mode first (highest frequency first: a difference tone f2 - f1 of
    two self-excited modes counts as a combination, the paper's convention), then the
    others by amplitude; a peak is skipped when it lies within tol_hz
    of an integer combination sum k_j f_j (|k_j| <= 3, sum |k_j| <= 6) of those already
    picked. The rest are reported as combination peaks with their integer coefficients.

Peak-to-peak amplitude: max(u_dot) - min(u_dot) over the final ``ptp_window`` (default
0.05 s: about 19 periods of the 385 Hz cycle, and several beats of the quasi-periodic one).

Settled: the run counts as settled on its final cycle when the peak-to-peak amplitudes of
the two halves of the spectral window differ by less than 2 %; otherwise the final window
still holds a transient and the classification describes a transition.
"""
from __future__ import annotations

import functools
import itertools
from dataclasses import dataclass, field

import numpy as np

__all__ = ["LimitCycle", "analyse", "spectrum", "find_peaks", "classify"]


def hann_transform(x: np.ndarray):
    """(X, w): the real FFT of (x - mean) times the Hann window w, along the first axis (the one
    windowed transform of the amplitude spectra here and the power spectra of radiation.py)."""
    x = np.asarray(x, dtype=float)
    n = x.shape[0]
    w = np.hanning(n) if n > 2 else np.ones(n)
    w = w.reshape((-1,) + (1,) * (x.ndim - 1))
    return np.fft.rfft((x - x.mean(axis=0)) * w, axis=0), w


def spectrum(x: np.ndarray, dt: float):
    """Hann-windowed amplitude spectrum of x - mean: (frequencies [Hz], amplitude [x units])."""
    X, w = hann_transform(x)
    return np.fft.rfftfreq(len(x), dt), 2.0 * np.abs(X) / w.sum()


def parabolic_vertex(a, b, c):
    """Offset [bins] of the vertex of the parabola through (-1, a), (0, b), (1, c); 0 where flat.
    Applied to log amplitudes this is the Gaussian interpolation of a spectral peak."""
    a, b, c = np.asarray(a, float), np.asarray(b, float), np.asarray(c, float)
    den = a - 2 * b + c
    return np.where(den != 0, 0.5 * (a - c) / np.where(den != 0, den, 1.0), 0.0)


def find_peaks(freq, amp, rel_threshold=1e-2, f_min=50.0):
    """Refined (frequency [Hz], amplitude) of the significant local maxima, strongest first."""
    if len(amp) < 3 or amp.max() <= 0:
        return np.zeros(0), np.zeros(0)
    df = freq[1] - freq[0]
    thr = rel_threshold * amp[freq >= f_min].max() if np.any(freq >= f_min) else np.inf
    i = np.flatnonzero((amp[1:-1] > amp[:-2]) & (amp[1:-1] >= amp[2:]) & (amp[1:-1] >= thr)) + 1
    i = i[freq[i] >= f_min]
    la = np.log(np.maximum(amp, 1e-300))
    a, b, c = la[i - 1], la[i], la[i + 1]
    delta = parabolic_vertex(a, b, c)
    f = freq[i] + delta * df
    A = np.exp(b - 0.25 * (a - c) * delta)
    order = np.argsort(-A)
    return f[order], A[order]


def _combinations(funds, kmax=3, order_max=6):
    out = []
    for ks in itertools.product(range(-kmax, kmax + 1), repeat=len(funds)):
        if 0 < sum(map(abs, ks)) <= order_max:
            out.append((float(np.dot(ks, funds)), ks))
    return out


@functools.lru_cache(maxsize=256)
def _combination_table(funds: tuple):
    """(frequencies, coefficients) of :func:`_combinations` of ``funds``, the frequencies as an
    array (the same floats, in the same order: the first match below is the loop's)."""
    combos = _combinations(list(funds))
    return np.array([fc for fc, _ in combos]), [ks for _, ks in combos]


def classify(peak_f, peak_a, tol_hz, f_min=50.0, unstable_hz=()):
    """(regime, fundamentals [Hz], combination peaks) from the peak list; see module doc."""
    if len(peak_f) == 0:
        return "quiet", [], []
    best = None
    for fp in peak_f:
        for k in range(1, 5):
            f0 = fp / k
            if f0 < f_min:
                continue
            n = np.round(peak_f / f0)
            if np.all((n >= 1) & (np.abs(peak_f - n * f0) <= tol_hz)):
                if best is None or f0 > best:
                    best = f0
    if best is not None:
        # Refine f0 by least squares over the harmonics found.
        n = np.round(peak_f / best)
        f0 = float(np.sum(n * peak_f * peak_a) / np.sum(n * n * peak_a))
        return "periodic", [f0], [(float(f), (int(k),)) for f, k in zip(peak_f, n) if k > 1]
    unstable_hz = np.asarray(unstable_hz, dtype=float)
    near = [bool(len(unstable_hz) and np.min(np.abs(unstable_hz - f) / f) < 0.02) for f in peak_f]
    # Peaks near unstable modes first, highest frequency first (so that a difference tone
    # f2 - f1 of two high-frequency self-excited modes is a combination, as in the paper),
    # then the others by amplitude.
    order = sorted(range(len(peak_f)), key=lambda j: (not near[j], -peak_f[j] if near[j] else -peak_a[j]))
    funds, combos = [], []
    for j in order:
        f = peak_f[j]
        hit = None
        if funds:
            fcs, kss = _combination_table(tuple(funds))
            first = np.flatnonzero(np.abs(fcs - f) <= tol_hz)
            if len(first):
                hit = kss[first[0]]
        if hit is None and len(funds) < 4:
            funds.append(float(f))
        elif hit is not None:
            combos.append((float(f), hit))
    regime = "periodic" if len(funds) == 1 else "quasi-periodic"
    return regime, funds, combos


@dataclass(eq=False)
class LimitCycle:
    """Final state of a run.

    peak_to_peak_velocity [m/s]; regime: "periodic", "quasi-periodic" or "quiet";
    fundamentals_hz [Hz]; combinations: (frequency [Hz], integer coefficients) of the
    other peaks; freq [Hz], velocity_spectrum [m/s], force_spectrum [N]; peaks: (f [Hz],
    amplitude [m/s]); phase_u [m], phase_ud [m/s]: the final window for the phase plot.
    """
    name: str
    peak_to_peak_velocity: float
    regime: str
    fundamentals_hz: list
    combinations: list
    freq: np.ndarray
    velocity_spectrum: np.ndarray
    force_spectrum: np.ndarray
    peak_freq: np.ndarray
    peak_amp: np.ndarray
    phase_u: np.ndarray
    phase_ud: np.ndarray
    mean_displacement: float
    settled: bool
    result: object = field(repr=False, default=None)

    def to_dict(self) -> dict:
        return {"case": self.name, "peak_to_peak_velocity": self.peak_to_peak_velocity, "regime": self.regime,
                "fundamentals_hz": [round(f, 3) for f in self.fundamentals_hz],
                "combination_peaks": [{"frequency_hz": round(f, 3), "coefficients": list(k)}
                                      for f, k in self.combinations],
                "mean_displacement": self.mean_displacement, "settled": self.settled}

    def plot(self, axes=None):
        """Phase plot with the final cycle over the history, and the velocity spectrum."""
        import matplotlib.pyplot as plt
        if axes is None:
            _, axes = plt.subplots(1, 2, figsize=(11, 4))
        r = self.result
        if r is not None:
            axes[0].plot(r.u * 1e6, r.ud, lw=0.3, color="0.7", label="history")
        axes[0].plot(self.phase_u * 1e6, self.phase_ud, lw=0.8, color="C3", label="final cycle")
        axes[0].set_xlabel(r"$u - U_{st}$ [$\mu$m]")
        axes[0].set_ylabel(r"$\dot u$ [m/s]")
        axes[0].legend(loc="upper right")
        axes[1].semilogy(self.freq, np.maximum(self.velocity_spectrum, 1e-12), lw=0.6)
        for f in self.fundamentals_hz:
            axes[1].axvline(f, color="C3", lw=0.6, ls="--")
        axes[1].set_xlim(0, 6500)
        axes[1].set_xlabel("frequency [Hz]")
        axes[1].set_ylabel(r"$|\dot U|$ [m/s]")
        axes[1].set_title(f"{self.name}: {self.regime}, " + ", ".join(f"{f:.1f}" for f in self.fundamentals_hz) + " Hz")
        for ax in axes:
            ax.grid(alpha=0.3)
        return axes


MIN_SAMPLES = 16   # the fewest recorded samples a run's analysis takes (a spectrum of 16 points: 8 lines)


def too_short(duration: float, output_interval: float, duration_name: str = "duration",
              interval_name: str | None = "output_interval") -> list:
    """The problem (a list of at most one message) when a run of ``duration`` recorded every
    ``output_interval`` has fewer samples than its analysis needs (MIN_SAMPLES);
    ``interval_name`` None: the interval is not the user's to choose."""
    n = int(round(duration / output_interval)) + 1 if output_interval > 0 else 0
    if n >= MIN_SAMPLES:
        return []
    given = f" at {interval_name} = {output_interval!r} s" if interval_name else f" (one every {output_interval!r} s)"
    return [f"{duration_name} = {duration!r} s gives {n} recorded sample(s){given}; the analysis needs at least "
            f"{MIN_SAMPLES}: {duration_name} >= {(MIN_SAMPLES - 1) * output_interval:.3g} s"
            + (f" or a smaller {interval_name}" if interval_name else "")]


def analyse(result, window: float = 1.25, ptp_window: float = 0.05, rel_threshold: float = 1e-2,
            f_min: float = 50.0, tol_bins: float = 2.0, unstable_hz=None) -> LimitCycle:
    """Analyse the final limit cycle of a :class:`SimulationResult` (at least MIN_SAMPLES
    samples: a ValidationError otherwise)."""
    t, ud = result.t, result.ud
    if len(t) < MIN_SAMPLES:
        from ..parameters import ValidationError
        raise ValidationError([f"the run has {len(t)} recorded sample(s); the analysis needs at least {MIN_SAMPLES} "
                               "(a longer duration or a smaller output_interval)"], "analysis")
    dt = float(t[1] - t[0])
    n_w = min(len(t), int(round(window / dt)))
    n_pp = min(len(t), max(2, int(round(ptp_window / dt))))
    freq, vs = spectrum(ud[-n_w:], dt)
    _, fs = spectrum(result.F[-n_w:], dt)
    pf, pa = find_peaks(freq, vs, rel_threshold, f_min)
    if unstable_hz is None:
        from .stability import stability
        b = result.base   # a run's base is taken at its start position: analyse it there
        st = stability(b, result.params, contact_position=None if b.phi_table is not None else b.contact_position)
        unstable_hz = st.frequency_hz[st.unstable]
    ptp = float(ud[-n_pp:].max() - ud[-n_pp:].min())
    if ptp < 1e-9:
        regime, funds, combos = "quiet", [], []
    else:
        regime, funds, combos = classify(pf, pa, tol_bins * (freq[1] - freq[0]), f_min, unstable_hz)
    half = ud[-n_w:]
    p1, p2 = np.ptp(half[: n_w // 2]), np.ptp(half[n_w // 2:])
    settled = bool(abs(p1 - p2) <= 0.02 * max(p1, p2, 1e-300))
    n_ph = min(len(t), int(round((1.0 / funds[0] if regime == "periodic" else ptp_window) / dt)) + 1)
    return LimitCycle(name=result.name, peak_to_peak_velocity=ptp, regime=regime, fundamentals_hz=funds,
                      combinations=combos, freq=freq, velocity_spectrum=vs, force_spectrum=fs, peak_freq=pf,
                      peak_amp=pa, phase_u=result.u[-n_ph:], phase_ud=ud[-n_ph:],
                      mean_displacement=float(result.u[-n_w:].mean()), settled=settled, result=result)
