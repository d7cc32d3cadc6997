"""The rail's point receptance as states: a stable, passive rational fit (vector fitting).

The receptance R(omega) = u / F [m/N] of a track (receptance.py) is fitted through its
mobility Y = i omega R [m/(N s)], which a passive support makes positive real (Re Y >= 0 at
every omega). The fit works on the scattering form of the mobility with a real reference
z0 (the band's median |Y|):

    S = (Y - z0) / (Y + z0),   |S| <= 1  <=>  Re Y >= 0,

by scikit-rf's vector fitting (Gustavsen and Semlyen 1999, relaxed; ``skrf.vectorFitting``):
S(s) = d + sum_k r_k / (s - p_k), poles in the left half-plane, with scikit-rf's passivity test
(the half-size singularity test of the state-space model) and, where it fails, its passivity
enforcement. The number of complex pole pairs rises from ``pairs_min`` until the fit is within
the targets over the band (1 dB in magnitude, 10 degrees in phase of Y, 0.2 - 8 kHz by default)
and passive. The S model in real state-space form (a complex pair p = a + ib, r = c + id: the
block [[a, b], [-b, a]], B = (2, 0), C = (c, d)), S = D + C (sI - A)^-1 B, gives the mobility's
states by the linear fractional map Y = z0 (1 + S) / (1 - S):

    A_y = A + B C / (1 - D),   B_y = B / (1 - D),   C_y = 2 z0 C / (1 - D),   D_y = z0 (1 + D) / (1 - D),
    x' = A_y x + B_y F,   v = C_y x + D_y F          (v the rail's velocity at the contact [m/s]).

The fit is the rail's over the frequencies given (FIT_FREQUENCIES_HZ: 150 Hz - 10 kHz) only:
below them the states are too compliant (+24 to +42 dB at 10 Hz for the UIC60 presets) and their
mobility at DC is not 0 (docs/track.md, "The fit's band"). ``RailStates.dc_free`` removes that DC
mobility with one real state (Y - Y(0) w_c / (s + w_c), w_c = 2 pi 2 Hz): 0 at DC, passive,
within 0.21 dB and 2.2 degrees of the fit in the band for every preset: the states a time-domain
coupling needs.

Why a library: vector fitting with passivity enforcement is scikit-rf's, maintained and used
across the field of rational macromodels; a hand-written one (tried before) does not enforce
passivity.
"""
from __future__ import annotations

import dataclasses
import time
import warnings
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..parameters import ValidationError

__all__ = ["RailStates", "fit_receptance", "rail_states", "FIT_FREQUENCIES_HZ", "DC_CORNER_HZ"]

FIT_FREQUENCIES_HZ = tuple(np.geomspace(150.0, 10000.0, 600))   # where a track's receptance is computed to fit
DC_CORNER_HZ = 2.0   # RailStates.dc_free's corner [Hz]: <= 0.21 dB and 2.2 degrees in the band for every preset


@dataclass(frozen=True, eq=False)
class RailStates:
    """The rail's mobility at the contact as a state-space model (module docstring), SI units.

    a, b, c, d:        A_y (n x n) [1/s], B_y (n,) , C_y (n,), D_y [m/(N s)] (x' = A x + b F, v = c x + d F)
    direction, position: the receptance fitted ('lateral'/'vertical', 'mid_span'/'above_sleeper')
    band_hz:           the band of the targets [Hz]
    max_error_db, max_error_deg: the fit's worst magnitude [dB] and phase [deg] error of Y in the band
    passive, stable:   scikit-rf's passivity test passed; every eigenvalue of A_y has Re < 0
    pole_pairs:        complex pole pairs (+ real poles) of the fit; seconds: wall time [s]
    """
    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: float
    direction: str
    position: str
    band_hz: tuple
    max_error_db: float
    max_error_deg: float
    passive: bool
    stable: bool
    pole_pairs: int
    seconds: float

    def __post_init__(self):
        for name in ("a", "b", "c"):
            arr = np.array(getattr(self, name), dtype=float)
            arr.setflags(write=False)          # shared by the per-process cache of the presets' fits
            object.__setattr__(self, name, arr)

    @property
    def n_states(self) -> int:
        return int(self.a.shape[0])

    def mobility(self, frequency_hz) -> np.ndarray:
        """Y(i omega) = c (i omega I - A)^-1 b + d [m/(N s)] of the states."""
        f = np.atleast_1d(np.asarray(frequency_hz, float))
        eye = np.eye(self.n_states)
        return np.array([self.c @ np.linalg.solve(2j * np.pi * x * eye - self.a, self.b) + self.d for x in f])

    def receptance(self, frequency_hz) -> np.ndarray:
        """R = Y / (i omega) [m/N]."""
        f = np.atleast_1d(np.asarray(frequency_hz, float))
        return self.mobility(f) / (2j * np.pi * f)

    @property
    def dc_mobility(self) -> float:
        """Y(0) = d - c A^-1 b [m/(N s)]: 0 for a rail (a finite static receptance), not for the fit."""
        return float(self.d - self.c @ np.linalg.solve(self.a, self.b))

    def dc_free(self, corner_hz: float = DC_CORNER_HZ, reference=None) -> "RailStates":
        """The states with their mobility at DC removed, for a time-domain coupling (a DC mobility would
        be a steady rail velocity under a steady force, shifting the equilibrium creepage):

            Y_0(s) = Y(s) - Y(0) w_c / (s + w_c),   w_c = 2 pi corner_hz,   Y_0(0) = 0,

        one real state more (x' = -w_c x + F, v -= Y(0) w_c x). In the band the factor Y_0 / Y
        differs from 1 by O(Y(0) w_c / (w |Y|)). ``reference``: (frequency_hz, receptance [m/N]) of
        the track, against which the errors in the band are measured; without it they are the fit's
        plus that factor's worst in the band (an upper bound: dB and degrees add). The passivity
        (Re Y_0 >= 0) is checked on a dense grid to 200 kHz (``passive``)."""
        wc = 2.0 * np.pi * float(corner_hz)
        y0 = self.dc_mobility
        n = self.n_states
        a = np.zeros((n + 1, n + 1))
        a[:n, :n] = self.a
        a[n, n] = -wc
        b = np.append(self.b, 1.0)
        c = np.append(self.c, -y0 * wc)
        out = dataclasses.replace(self, a=a, b=b, c=c)
        if reference is None:
            f = np.geomspace(self.band_hz[0], self.band_hz[1], 400)
            ratio = out.mobility(f) / self.mobility(f)
            err_db = self.max_error_db + float(np.max(np.abs(20 * np.log10(np.abs(ratio)))))
            err_deg = self.max_error_deg + float(np.max(np.abs(np.angle(ratio, deg=True))))
        else:
            f, rec = (np.asarray(v) for v in reference)
            band = (f >= self.band_hz[0]) & (f <= self.band_hz[1])
            ratio = out.mobility(f[band]) / (2j * np.pi * f[band] * rec[band])
            err_db = float(np.max(np.abs(20 * np.log10(np.abs(ratio)))))
            err_deg = float(np.max(np.abs(np.angle(ratio, deg=True))))
        grid = np.geomspace(1e-3, 2e5, 4000)
        passive = bool(self.passive and np.all(out.mobility(grid).real >= -1e-12 * np.abs(self.d)))
        return dataclasses.replace(out, max_error_db=err_db, max_error_deg=err_deg, passive=passive,
                                   stable=bool(np.all(np.linalg.eigvals(a).real < 0)))

    def to_dict(self) -> dict:
        return {"direction": self.direction, "position": self.position, "n_states": self.n_states,
                "pole_pairs": self.pole_pairs, "band_hz": list(self.band_hz),
                "max_error_db": self.max_error_db, "max_error_deg": self.max_error_deg,
                "passive": self.passive, "stable": self.stable, "seconds": self.seconds,
                "a": self.a.tolist(), "b": self.b.tolist(), "c": self.c.tolist(), "d": self.d}


def _real_states(vf):
    """(A, B, C, D) real of the fitted 1-port S model (module docstring)."""
    blocks, bs, cs = [], [], []
    for p, r in zip(vf.poles, vf.residues[0]):
        if p.imag == 0.0:
            blocks.append(np.array([[p.real]])), bs.append([1.0]), cs.append([r.real])
        else:
            blocks.append(np.array([[p.real, p.imag], [-p.imag, p.real]]))
            bs.append([2.0, 0.0]), cs.append([r.real, r.imag])
    from scipy.linalg import block_diag
    return block_diag(*blocks), np.concatenate(bs), np.concatenate(cs), float(np.real(vf.constant_coeff[0]))


def fit_receptance(frequency_hz, receptance, direction: str = "lateral", position: str = "mid_span",
                   band_hz=(200.0, 8000.0), max_db: float = 1.0, max_deg: float = 10.0, pairs_min: int = 6,
                   pairs_max: int = 40) -> RailStates:
    """Fit the point receptance ``receptance`` [m/N] given at ``frequency_hz`` [Hz] (module
    docstring); a ValidationError naming the targets when no order up to ``pairs_max`` meets them."""
    import skrf
    from skrf.vectorFitting import VectorFitting
    t0 = time.perf_counter()
    f = np.asarray(frequency_hz, float).reshape(-1)
    rec = np.asarray(receptance, complex).reshape(-1)
    p = []
    if f.shape != rec.shape or f.size < 20:
        p.append(f"frequency_hz and receptance: {f.size} and {rec.size} values; at least 20 of each, the same number")
    elif not (np.all(np.isfinite(f)) and np.all(np.diff(f) > 0) and f[0] > 0 and np.all(np.isfinite(rec))):
        p.append("frequency_hz must be finite, positive and increasing, the receptance finite")
    elif not (f[0] <= band_hz[0] < band_hz[1] <= f[-1]):
        p.append(f"band_hz = {tuple(band_hz)!r} Hz must lie inside the frequencies [{f[0]:g}, {f[-1]:g}] Hz")
    if p:
        raise ValidationError(p, "rail fit")
    mob = 2j * np.pi * f * rec
    z0 = float(np.median(np.abs(mob)))
    s11 = (mob - z0) / (mob + z0)
    net = skrf.Network(frequency=skrf.Frequency.from_f(f, unit="hz"), s=s11.reshape(-1, 1, 1), z0=z0)
    band = (f >= band_hz[0]) & (f <= band_hz[1])
    tried = []
    for pairs in range(pairs_min, pairs_max + 1, 2):
        vf = VectorFitting(net)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            vf.vector_fit(n_poles_real=2, n_poles_cmplx=pairs, init_pole_spacing="log", parameter_type="s",
                          fit_constant=True, fit_proportional=False)
            passive = bool(vf.is_passive())
            if not passive:
                vf.passivity_enforce(f_max=float(f[-1]))
                passive = bool(vf.is_passive())
        a, b, c, d = _real_states(vf)
        ay, by, cy, dy = a + np.outer(b, c) / (1 - d), b / (1 - d), 2 * z0 * c / (1 - d), z0 * (1 + d) / (1 - d)
        states = RailStates(ay, by, cy, float(dy), direction, position, tuple(map(float, band_hz)), 0.0, 0.0,
                            passive, bool(np.linalg.eigvals(ay).real.max() < 0), pairs, 0.0)
        y = states.mobility(f[band])
        err_db = float(np.abs(20 * np.log10(np.abs(y) / np.abs(mob[band]))).max())
        err_deg = float(np.abs(np.degrees(np.angle(y / mob[band]))).max())
        tried.append(f"{pairs} pairs: {err_db:.2f} dB, {err_deg:.1f} deg, {'passive' if passive else 'not passive'}")
        if err_db <= max_db and err_deg <= max_deg and passive and states.stable:
            return dataclasses.replace(states, max_error_db=err_db, max_error_deg=err_deg,
                                       seconds=time.perf_counter() - t0)
    raise ValidationError([f"no stable, passive fit within {max_db} dB and {max_deg} deg over {band_hz} Hz up to "
                           f"{pairs_max} pole pairs ({'; '.join(tried[-3:])})"], "rail fit")


def rail_states(track, direction: str = "lateral", position: str = "mid_span") -> RailStates | None:
    """The fitted states of a track: ``track`` a Track, a preset's name, a JSON track file's path,
    or ``"rigid"`` (None: no rail states); the point receptance in ``direction`` at ``position``
    ('mid_span' or 'above_sleeper') computed at FIT_FREQUENCIES_HZ (a few seconds)."""
    import os
    from .parameters import Track, load_track
    from .presets import PRESETS
    if isinstance(track, str):
        if track == "rigid":
            return None
        if track in PRESETS:
            return _preset_states(track, direction, position)
        elif track.endswith(".json") or os.path.exists(track):
            track = load_track(track)
        else:
            raise ValidationError([f"track = {track!r} is not rigid, a preset ({', '.join(PRESETS)}) or a track file "
                                   "(.json)"], "track")
    if not isinstance(track, Track):
        raise ValidationError([f"track = {track!r} is not a Track, a preset name, a track file or 'rigid'"], "track")
    return _states_of(track, direction, position)


@lru_cache(maxsize=64)
def _preset_states(name, direction, position):
    """A preset's fit, once per process (RailStates is immutable)."""
    from .presets import preset
    return _states_of(preset(name), direction, position)


def _states_of(track, direction, position):
    from .receptance import receptance
    if position not in ("mid_span", "above_sleeper"):
        raise ValidationError([f"position = {position!r} is not mid_span or above_sleeper"], "track")
    f = np.array(FIT_FREQUENCIES_HZ)
    r = receptance(track, f, directions=(direction,))
    return fit_receptance(f, r.point[direction][position], direction, position)
