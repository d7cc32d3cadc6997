"""Radiated sound power of the wheel from its modal response (Thompson's modal approach).

Sound power of the wheel, mode by mode (cross-modal terms vanish in the surface average
because the modes are mass-orthogonal and the mass is taken uniform over the surface):

    W = sum_i W_i,   W_i(f) = rho0 c0 S sigma_i(f) <v^2>_i(f)                      [W]

Mean-square normal surface velocity of mode i (mass-normalized or not, modal mass m_i):

    <v^2>_i = g_i q_dot_i^2,   g_i = <psi_i^2>_S = m_i / M_w                      [m^2/s^2]

(from  int rho h psi_i^2 dS = m_i  with a uniform mass per unit area M_w / S), so that
per unit contact velocity of that mode, u_dot_i = Phi_i q_dot_i,

    <v^2>_i / u_dot_i^2 = m_i / (M_w Phi_i^2) = m_c,i / M_w,   m_c,i = m_i / Phi_i^2,

the classical ratio of the modal mass seen at the contact point to the wheel mass. For a
rigid-body (wheelset) mode every point moves with the contact point: g_i = Phi_i^2.

Radiation efficiency (simplified form after Thompson, *Railway Noise and Vibration*,
ch. 5; Thompson & Jones 2002), for a mode with n nodal diameters:

    sigma_i(f) = 1 / (1 + (f_c,n / f)^p),   f_c,n = (n + 1) c0 / (2 pi a)
    p = 2n + 4 for axial (L) and rigid modes (dipole, quadrupole, ... at low frequency),
    p = 2n + 2 for radial (R) and circumferential (C) modes.

A base with its own radiation (the ``radiation_area_m2`` column that ``wheel`` writes: each mode's
power at its own frequency from its FE shape by the axisymmetric BEM, wheel/radiation.py) sets

    g_i = A_i / (S sigma_i(f_i)),   so that  rho0 c0 S sigma_i(f) g_i = rho0 c0 A_i sigma_i(f) / sigma_i(f_i):

the mode's own level at f_i, the formula's shape around it (the core's sq_radiation_mode_share).

From the contact velocity alone: the wheel is driven by the contact force only, so in
steady state each line of the contact velocity spectrum V(f) splits exactly into modes,

    H_i(w) = i w Phi_i / (m_i (w_i^2 - w^2 + 2 i xi_i w_i w)),   Y = sum_i Phi_i H_i,
    W(f_k) = rho0 c0 S R(f_k) P_k,   R(f) = sum_i sigma_i(f) g_i |H_i|^2 / |Y|^2,

with P_k the mean-square contact velocity in line k (Hann window, power scaling:
sum_k P_k = mean square). Lines are summed into IEC 61260 one-third-octave bands (base-10,
exact mid-band 1000 * 10^(x/10) Hz, edges at 10^(+-1/20)); A-weighting per IEC 61672-1,

    R_A(f) = 12194^2 f^4 / ((f^2 + 20.6^2) sqrt((f^2 + 107.7^2)(f^2 + 737.9^2)) (f^2 + 12194^2)),
    A(f) = 20 log10 R_A(f) + 2.00 dB,  applied line by line.

Levels: L_W = 10 log10(W / 1e-12 W) dB re 1 pW; L_WA the same with the A-weighted power.

One implementation: the per-mode shares, efficiencies, families, A-weighting and the FMU
monitor's line weights are the C core's (core/sq_monitor.h), called through the kernel; the
constants come from the variable table (the FMU's air_density, sound_speed, wheel_mass,
wheel_radius, hub_radius). This module adds the bands, the spectra of a run and the result
objects. The tests' slow numpy reference is tests/naive_radiation.py.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import _kernel
from ..parameters import ValidationError, _Validated, check_range, from_table, table_problems
from ..variables import WHEEL
from .sound_power import P_REF, SoundPower   # the result class (split off: sound_power.py)

__all__ = ["RadiationParameters", "SoundPower", "SignalLevelEstimator", "a_weighting_db", "third_octave_bands",
           "mode_family", "radiation_efficiency", "ModalRadiation", "sound_power", "sound_power_level_from_signal",
           "P_REF", "NOMINAL_CENTRES_HZ"]

NOMINAL_CENTRES_HZ = (25, 31.5, 40, 50, 63, 80, 100, 125, 160, 200, 250, 315, 400, 500, 630, 800, 1000, 1250, 1600,
                      2000, 2500, 3150, 4000, 5000, 6300, 8000, 10000, 12500, 16000, 20000)


@dataclass(frozen=True)
class RadiationParameters(_Validated):
    """Acoustic and wheel data of the radiation model (SI units).

    air_density:    rho0 [kg/m^3] [0, 10] (0: nothing radiates)
    sound_speed:    c0 [m/s] (100, 2000]
    wheel_mass:     M_w, mass of the vibrating wheel [kg] (1, 1e4]
    wheel_radius:   a [m] (0.05, 5]
    hub_radius:     inner radius of the web [m] [0, wheel_radius] (equal: no web, nothing radiates)
    radiating_area: S [m^2]; None gives both faces of the annulus 2 pi (a^2 - a_hub^2)
    band_min_hz, band_max_hz: nominal centres of the lowest and highest bands [Hz]
    """
    air_density: float = from_table(WHEEL, "air_density")
    sound_speed: float = from_table(WHEEL, "sound_speed")
    wheel_mass: float = from_table(WHEEL, "wheel_mass")
    wheel_radius: float = from_table(WHEEL, "wheel_radius")
    hub_radius: float = from_table(WHEEL, "hub_radius")
    radiating_area: float | None = None
    band_min_hz: float = NOMINAL_CENTRES_HZ[_kernel.RADIATION_BANDS_X[0] + 16]  # the core's monitor bands
    band_max_hz: float = NOMINAL_CENTRES_HZ[_kernel.RADIATION_BANDS_X[1] + 16]

    @classmethod
    def for_base(cls, base, **changes) -> "RadiationParameters":
        """The radiation data of the wheel ``base`` (a ModalBase) describes: its file's
        ``wheel_radius``, ``wheel_mass`` and ``hub_radius`` (physics/geometry.py; the table's for a
        base without geometry, as the shipped one), then ``changes``."""
        return cls(**{**base.geometry.parameters(), **changes})

    @property
    def area(self) -> float:
        """Radiating area S [m^2]."""
        if self.radiating_area is not None:
            return float(self.radiating_area)
        return 2.0 * math.pi * (self.wheel_radius * self.wheel_radius - self.hub_radius * self.hub_radius)

    @property
    def constants(self) -> tuple:
        """(rho0, c0, M_w, a, S, band x_lo, band x_hi) for the core's sq_radiation_params."""
        x = [NOMINAL_CENTRES_HZ.index(v) - 16 for v in (self.band_min_hz, self.band_max_hz)]
        return (float(self.air_density), float(self.sound_speed), float(self.wheel_mass), float(self.wheel_radius),
                self.area, x[0], x[1])

    def problems(self, prefix=""):
        p = table_problems(self, prefix)
        if not p and self.hub_radius > self.wheel_radius:
            p.append(f"{prefix}hub_radius = {self.hub_radius!r} m is outside the allowed range "
                     f"[0, wheel_radius = {self.wheel_radius!r} m]")
        if self.radiating_area is not None:
            check_range(p, prefix + "radiating_area", self.radiating_area, 0.0, 100.0, lo_open=True, unit="m^2")
        for name in ("band_min_hz", "band_max_hz"):
            v = getattr(self, name)
            if v not in NOMINAL_CENTRES_HZ:
                p.append(f"{prefix}{name} = {v!r} Hz is not a nominal one-third-octave centre; allowed: "
                         + ", ".join(f"{c:g}" for c in NOMINAL_CENTRES_HZ))
        if not p and self.band_min_hz > self.band_max_hz:
            p.append(f"{prefix}band_min_hz = {self.band_min_hz!r} Hz is above band_max_hz = {self.band_max_hz!r} Hz")
        return p


def a_weighting_db(f) -> np.ndarray:
    """A-weighting A(f) of IEC 61672-1 [dB] at frequencies f [Hz] (-inf at 0 Hz; the core's)."""
    fa = np.asarray(f, dtype=float)
    flat = np.ascontiguousarray(fa.reshape(-1))
    out = np.empty_like(flat)
    with np.errstate(divide="ignore"):
        _kernel.a_weighting_db(flat, out)
    return out.reshape(fa.shape)


def third_octave_bands(f_min: float = 50.0, f_max: float = 10000.0):
    """(nominal centres, exact mid-band, lower edge, upper edge) [Hz] of IEC 61260 base-10 bands."""
    x = np.arange(-16, 14)  # 25 Hz ... 20 kHz
    nominal = np.array(NOMINAL_CENTRES_HZ, dtype=float)
    keep = (nominal >= f_min) & (nominal <= f_max)
    mid = 1000.0 * 10.0 ** (x[keep] / 10.0)
    return nominal[keep], mid, mid * 10.0 ** (-1.0 / 20.0), mid * 10.0 ** (1.0 / 20.0)


FAMILIES = ("axial", "radial", "circumferential", "rigid")  # the core's kinds 0 .. 3


def mode_family(name: str):
    """(kind, n nodal diameters) from a mode name: ``mLn`` axial, ``mRn`` radial,
    ``mCn`` circumferential, ``WS*`` rigid wheelset; anything else: axial with n = 0."""
    kind, n = _kernel.mode_family(str(name))
    return FAMILIES[kind], n


def radiation_efficiency(f, kind: str, n: int, params: RadiationParameters = RadiationParameters()) -> np.ndarray:
    """sigma(f) [-] of a mode of the given kind with n nodal diameters (module docstring; 0 at f <= 0)."""
    fa = np.asarray(f, dtype=float)
    flat = np.ascontiguousarray(fa.reshape(-1))
    out = np.empty_like(flat)
    _kernel.radiation_efficiency(flat, FAMILIES.index(kind), int(n), float(params.sound_speed),
                                 float(params.wheel_radius), out)
    return out.reshape(fa.shape)


def _power_spectrum(x: np.ndarray, dt: float):
    """(freq [Hz], P_k mean square per line [x^2]) of x - mean, Hann window, sum_k P_k = mean square."""
    from .analysis import hann_transform
    X, w = hann_transform(x)
    n = np.asarray(x).shape[0]
    P = np.abs(X) ** 2 / (n * np.sum(w * w))
    P[1:] *= 2.0
    if n % 2 == 0:
        P[-1] /= 2.0
    return np.fft.rfftfreq(n, dt), P


class ModalRadiation:
    """Per-mode radiation data of a modal base: g_i, sigma_i(f) and the contact transfer R(f).

    ``surface_mean_square``: optional g_i = <psi_i^2> per mode [m^2 per unit modal
    coordinate^2]; by default, for a base with a ``radiation_area`` (its own shapes' radiation,
    wheel/radiation.py), g_i = A_i / (S sigma_i(f_i)), else m_i / M_w (Phi_i^2 for rigid modes).
    """

    def __init__(self, base, params: RadiationParameters = RadiationParameters(), surface_mean_square=None):
        params.validate()
        self.base, self.params = base, params
        self.families = [mode_family(nm) for nm in base.names]
        self._kind = np.array([FAMILIES.index(k) for k, _ in self.families], dtype=np.int32)
        self._nd = np.array([n for _, n in self.families], dtype=np.int32)
        if surface_mean_square is None:   # the base's own radiation where it has it (the core's choice)
            area = base.radiation_area if base.radiation_area is not None else np.full(base.n_modes, -1.0)
            g = np.array([_kernel.mode_share(int(k), int(nd), float(f), float(m), float(ph), float(a),
                                             params.constants)
                          for k, nd, f, m, ph, a in zip(self._kind, self._nd, base.frequency_hz, base.modal_mass,
                                                        base.phi, area)])
        else:
            g = np.asarray(surface_mean_square, dtype=float)
            if g.shape != (base.n_modes,) or not np.all(np.isfinite(g) & (g >= 0)):
                raise ValidationError([f"surface_mean_square has shape {g.shape}; expected ({base.n_modes},) "
                                       "finite values >= 0"], "radiation model")
        self.g = g
        self.rho_c_s = params.air_density * params.sound_speed * params.area
        _, self.band_mid, self.band_lo, self.band_hi = third_octave_bands(params.band_min_hz, params.band_max_hz)
        self.band_nominal = third_octave_bands(params.band_min_hz, params.band_max_hz)[0]
        self._share_cache: dict = {}

    def sigma(self, f) -> np.ndarray:
        """sigma_i(f), shape (len(f), n_modes) [-]."""
        f = np.atleast_1d(np.asarray(f, dtype=float))
        return np.stack([radiation_efficiency(f, k, n, self.params) for k, n in self.families], axis=1)

    def modal_share(self, f) -> np.ndarray:
        """rho0 c0 S sigma_i g_i |H_i|^2 / |Y|^2 [W per (m/s)^2 of contact velocity], shape (len(f), n)."""
        f = np.ascontiguousarray(np.atleast_1d(np.asarray(f, dtype=float)))
        b = self.base
        num = np.empty((len(f), b.n_modes))
        y2 = np.empty(len(f))
        _kernel.radiation_share(self._kind, self._nd, np.ascontiguousarray(self.g, dtype=float),
                                np.ascontiguousarray(b.frequency_hz), np.ascontiguousarray(b.damping_ratio),
                                np.ascontiguousarray(b.modal_mass), np.ascontiguousarray(b.phi), self.params.constants,
                                f, num, y2)
        with np.errstate(divide="ignore", invalid="ignore"):
            share = self.rho_c_s * num / y2[:, None]
        share[~np.isfinite(share)] = 0.0
        return share

    def band_index(self, f) -> np.ndarray:
        """Band of each frequency (-1 outside the bands)."""
        f = np.asarray(f, dtype=float)
        idx = np.searchsorted(self.band_lo, f, side="right") - 1
        ok = (idx >= 0) & (f < self.band_hi[np.clip(idx, 0, None)])
        return np.where(ok, idx, -1)

    def _collect(self, freq, line, mode_power, window, method) -> SoundPower:
        """Bands and totals from the power per line [W] (lines outside the bands dropped)."""
        bi = self.band_index(freq)
        inside = bi >= 0
        line = line * inside
        aw = np.where(inside, 10.0 ** (a_weighting_db(np.where(freq > 0, freq, 1.0)) / 10.0), 0.0)
        nb = len(self.band_mid)
        bp = np.bincount(bi[inside], weights=line[inside], minlength=nb)
        bpa = np.bincount(bi[inside], weights=(line * aw)[inside], minlength=nb)
        return SoundPower(band_nominal_hz=self.band_nominal, band_power_w=bp, band_power_a_w=bpa,
                          power_w=float(bp.sum()), power_a_w=float(bpa.sum()), mode_names=self.base.names,
                          mode_power_w=mode_power(inside), freq=freq, line_power_w=line, window=window, method=method)

    def from_contact_velocity(self, ud, dt: float) -> SoundPower:
        """Sound power from the contact velocity u_dot [m/s] sampled every dt [s]."""
        freq, P = _power_spectrum(_check_signal(ud, dt), dt)
        key = (len(freq), float(dt))
        if key not in self._share_cache:
            if len(self._share_cache) > 4:
                self._share_cache.clear()
            share = self.modal_share(freq)
            self._share_cache[key] = (share, share.sum(axis=1))
        share, total = self._share_cache[key]
        return self._collect(freq, total * P, lambda inside: (P * inside) @ share, len(ud) * dt, "transfer")

    def from_modal_velocity(self, qd, dt: float) -> SoundPower:
        """Sound power from modal velocities q_dot_i (samples x modes) sampled every dt [s]."""
        qd = np.asarray(qd, dtype=float)
        if qd.ndim != 2 or qd.shape[1] != self.base.n_modes:
            raise ValidationError([f"modal velocity has shape {qd.shape}; expected (samples, {self.base.n_modes})"],
                                  "radiation input")
        freq, P = _power_spectrum(qd, dt)
        lm = self.rho_c_s * self.sigma(freq) * self.g * P
        return self._collect(freq, lm.sum(axis=1), lambda inside: inside @ lm, qd.shape[0] * dt, "modal")


def _check_signal(ud, dt):
    ud = np.asarray(ud, dtype=float)
    p = []
    if ud.ndim != 1 or ud.size < 8:
        p.append(f"contact velocity has shape {ud.shape}; expected a 1-D array of at least 8 samples")
    elif not np.all(np.isfinite(ud)):
        p.append("contact velocity has non-finite samples")
    check_range(p, "dt", dt, 0.0, 1.0, lo_open=True, unit="s")
    if p:
        raise ValidationError(p, "radiation input")
    return ud


_MODELS: dict = {}


def _model(base, params: RadiationParameters) -> ModalRadiation:
    if base is None:
        from .modal import default_base
        base = default_base()
    key = (id(base), params)
    m = _MODELS.get(key)
    if m is None or m.base is not base:
        if len(_MODELS) > 16:
            _MODELS.clear()
        m = _MODELS[key] = ModalRadiation(base, params)
    return m


def sound_power(result, window: float = 1.25, params: RadiationParameters | None = None,
                method: str = "auto") -> SoundPower:
    """Sound power of the final ``window`` [s] of a :class:`SimulationResult`; ``params`` default:
    the wheel of the run's base (``RadiationParameters.for_base``: its file's geometry, else the table's).

    method: "modal" (needs ``record_modes=True``), "transfer" (contact velocity only) or
    "auto" (modal when recorded, else transfer).
    """
    if method not in ("auto", "modal", "transfer"):
        raise ValidationError([f"method = {method!r} is not one of auto, modal, transfer"], "radiation")
    check = []
    check_range(check, "window", window, 0.0, None, lo_open=True, unit="s")
    if check:
        raise ValidationError(check, "radiation")
    dt = float(result.t[1] - result.t[0])
    n = min(len(result.t), max(8, int(round(window / dt))))
    if params is None:
        from .modal import default_base
        params = RadiationParameters.for_base(result.base if result.base is not None else default_base())
    model = _model(result.base, params)
    if method == "modal" or (method == "auto" and result.modal_velocity is not None):
        if result.modal_velocity is None:
            raise ValidationError(["method = 'modal' needs a run with IntegrationSettings(record_modes=True)"],
                                  "radiation")
        return model.from_modal_velocity(result.modal_velocity[-n:], dt)
    return model.from_contact_velocity(result.ud[-n:], dt)


class SignalLevelEstimator:
    """Fast L_WA (or L_W) of fixed-length contact-velocity buffers: the FMU monitor's weights.

    Takes, for ``n_samples`` samples at ``fs`` [Hz], the core's weight of every FFT line
    w_k = rho0 c0 S R(f_k) 10^(A(f_k)/10) s_k / P_ref (0 outside the bands; sq_radiation_weights)
    and the Hann window, so a call is one real FFT and one dot product: L = 10 log10(sum_k w_k |X_k|^2).
    """

    def __init__(self, n_samples: int, fs: float, base=None, params: RadiationParameters = RadiationParameters(),
                 weighting: str = "A"):
        p = []
        if not isinstance(n_samples, (int, np.integer)) or not 8 <= n_samples <= 10_000_000:
            p.append(f"n_samples = {n_samples!r} is outside the allowed range [8, 1e7]")
        check_range(p, "fs", fs, 0.0, 1e8, lo_open=True, unit="Hz")
        if weighting not in ("A", "Z"):
            p.append(f"weighting = {weighting!r} is not one of A, Z")
        if p:
            raise ValidationError(p, "sound power estimator")
        self.model = _model(base, params)
        self.n, self.fs = int(n_samples), float(fs)
        b = self.model.base
        wz, wa = _kernel.radiation_weights(list(b.names), np.ascontiguousarray(b.frequency_hz),
                                           np.ascontiguousarray(b.damping_ratio), np.ascontiguousarray(b.modal_mass),
                                           np.ascontiguousarray(b.phi), self.n, self.fs, params.constants,
                                           b.radiation_area)
        # the core's monitor weights undo its 50 us block mean (1/sinc^2); a buffer of samples has none
        box = np.sinc(np.fft.rfftfreq(self.n, 1.0 / self.fs) / self.fs) ** 2
        self.window = np.hanning(self.n)
        self.weights = (wa if weighting == "A" else wz) * box

    def __call__(self, ud) -> float:
        """Sound power level of the buffer [dB re 1 pW]; -inf for a buffer without vibration."""
        x = np.asarray(ud, dtype=float)
        if x.shape != (self.n,):
            raise ValidationError([f"buffer has shape {x.shape}; expected ({self.n},)"], "sound power estimator")
        X = np.fft.rfft((x - x.mean()) * self.window)
        s = float(np.dot(self.weights, X.real ** 2 + X.imag ** 2))
        return 10.0 * math.log10(s) if s > 0 else -math.inf


_ESTIMATORS: dict = {}


def sound_power_level_from_signal(ud_samples, fs: float, base=None, params: RadiationParameters | None = None,
                                  weighting: str = "A") -> float:
    """L_WA [dB re 1 pW] (``weighting="Z"``: L_W) of a contact-velocity buffer [m/s] at fs [Hz];
    ``params`` default: the wheel of ``base`` (``RadiationParameters.for_base``).

    Estimators are cached by (buffer length, fs, base, params, weighting): repeated calls
    with the same length cost one FFT (about 20 us for 4000 samples).
    """
    if params is None:
        params = RadiationParameters() if base is None else RadiationParameters.for_base(base)
    n = int(np.shape(ud_samples)[0]) if np.ndim(ud_samples) == 1 else -1
    key = (n, float(fs), id(base), params, weighting)
    est = _ESTIMATORS.get(key)
    if est is None or (base is not None and est.model.base is not base):
        if len(_ESTIMATORS) > 16:
            _ESTIMATORS.clear()
        est = _ESTIMATORS[key] = SignalLevelEstimator(n, fs, base, params, weighting)
    return est(ud_samples)
