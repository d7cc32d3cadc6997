"""Harmonic balance of the periodic limit cycles, condensed onto the contact velocity.

The friction force acts on the modes only through the contact velocity w = u_dot = Phi q_dot,
so every mode's response to it is solved harmonic by harmonic with the contact receptance
R (:mod:`.receptance`). With w(theta) = sum_(k=1..H) Re(W_k e^(i k theta)), theta = omega t,
and the AFT force harmonics F_k(W) (:mod:`.aft`), the balance of harmonic k is

    r_k(W, omega) = W_k - i k omega R(k omega) F_k(W) = 0,     k = 1..H   (2H real equations),
    p(W) = w(0) = sum_k Re W_k = 0                              (phase condition),

2H + 1 real unknowns (Re W_k, Im W_k, omega), solved by Newton (:mod:`.newton`) with the
analytical Jacobian

    dr_k/dW_j = delta_kj - i k omega R(k omega) dF_k/dW_j         (AFT Jacobian),
    dr_k/domega = -i k (R(k omega) + k omega R'(k omega)) F_k.

The mean (k = 0) is not an unknown of the balance: a periodic displacement has no mean
velocity, and F does not depend on the displacement, so the mean force F_0(W) follows from
the velocity and shifts the static equilibrium by U_0 = R(0) F_0, each mode by
q_i,0 = Phi_i F_0 / k_i (the 10 Hz wheelset modes take most of it). The modal coordinates
are then q_i(theta) = q_i,0 + sum_k Re(Phi_i F_k / (k_i - (k omega)^2 m_i + i k omega c_i) e^(i k theta)).

Starting guess from a linear mode (describing function): omega* near omega_i where the
contact impedance Z(omega) = 1 / (i omega R(omega)) is real (Re R = 0, the resonance),
then the amplitude W where the first-harmonic describing function of the friction force,
F_1(W) / W for w = W cos(theta), equals Re Z(omega*) (the largest such W: the branch that
saturates). From a time integration: the Fourier coefficients of its last periods.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from .. import ModalBase, ModelParameters, ValidationError
from ..parameters import check_range
from .aft import AFT, ContactForce
from .newton import HBError, newton
from .receptance import Receptance

__all__ = ["HBCycle", "solve_cycle", "guess_from_mode", "guess_from_samples", "DEFAULT_HARMONICS",
           "refine_harmonics"]

DEFAULT_HARMONICS = 32


@dataclass(eq=False)
class HBCycle:
    """A periodic limit cycle by harmonic balance.

    omega [rad/s], frequency_hz [Hz]; W: contact-velocity harmonics W_k, k = 1..H [m/s];
    F0 [N] and F: mean and harmonics of the contact force relative to the quasi-static
    point [N]; U0: mean contact displacement shift [m]; harmonics H; samples N (AFT);
    residual: |r| / |W| at the solution [-]; iterations; seconds [s];
    floquet: Floquet multipliers by Hill's method [-] (None until computed), floquet_max:
    the largest modulus but the trivial one, stable: floquet_max < 1.
    """
    omega: float
    W: np.ndarray
    F0: float
    F: np.ndarray
    U0: float
    harmonics: int
    samples: int
    residual: float
    iterations: int
    seconds: float
    base: ModalBase = field(repr=False)
    params: ModelParameters = field(repr=False)
    name: str = ""
    floquet: np.ndarray | None = field(repr=False, default=None)
    floquet_max: float = float("nan")
    jacobian: np.ndarray | None = field(repr=False, default=None)
    source_base: ModalBase | None = field(repr=False, default=None)   # the base with its phi table, when
    #                                   ``base`` is it at the cycle's contact position (continuation in it)
    rail: object = field(repr=False, default=None)   # the rail's blocks (track/blocks.py); None: rigid. On a
    #                                   rail W is the relative velocity the law sees, wheel_W the wheel's

    @property
    def frequency_hz(self) -> float:
        return self.omega / (2 * np.pi)

    @property
    def period(self) -> float:
        return 2 * np.pi / self.omega

    @property
    def x(self) -> np.ndarray:
        """Real coefficients (a_1, b_1, ..., a_H, b_H) of w [m/s]."""
        out = np.empty(2 * self.harmonics)
        out[0::2], out[1::2] = self.W.real, self.W.imag
        return out

    def velocity(self, theta) -> np.ndarray:
        """w(theta) [m/s] at phases theta [rad]."""
        k = np.arange(1, self.harmonics + 1)
        return np.real(np.exp(1j * np.outer(np.atleast_1d(theta), k)) @ self.W)

    def velocity_uniform(self, n: int) -> np.ndarray:
        """w at theta = 2 pi j / n, j = 0..n-1 [m/s] (inverse real FFT; n > 2H)."""
        c = np.zeros(n // 2 + 1, complex)
        c[1:self.harmonics + 1] = self.W
        return np.fft.irfft(c, n) * (n / 2.0)

    def displacement(self, theta) -> np.ndarray:
        """u(theta) - U_st [m], the mean shift U0 included."""
        k = np.arange(1, self.harmonics + 1)
        Uk = self.W / (1j * k * self.omega)
        return self.U0 + np.real(np.exp(1j * np.outer(np.atleast_1d(theta), k)) @ Uk)

    def samples_dense(self, n: int = 4096):
        """(t [s], u - U_st [m], w [m/s]) over one period at n points."""
        th = 2 * np.pi * np.arange(n) / n
        return th / self.omega, self.displacement(th), self.velocity(th)

    @property
    def wheel_W(self) -> np.ndarray:
        """The wheel's contact-velocity harmonics [m/s]: W on the rigid rail; on a rail W - Y(i k omega) F_k
        (the rail's velocity under the force on it, -F, taken out)."""
        if self.rail is None:
            return self.W
        k = np.arange(1, self.harmonics + 1)
        return self.W - self.rail.laplace(1j * k * self.omega) * self.F

    @property
    def peak_to_peak_velocity(self) -> float:
        """max - min of the wheel's contact velocity over the period [m/s] (8192 points, extrema refined by
        parabolas; on the rigid rail w itself)."""
        from ..studies.shooting import peak_to_peak
        if self.rail is None:
            return peak_to_peak(self.velocity_uniform(8192), periodic=True)
        c = np.zeros(8192 // 2 + 1, complex)
        c[1:self.harmonics + 1] = self.wheel_W
        return peak_to_peak(np.fft.irfft(c, 8192) * 4096.0, periodic=True)

    @property
    def stable(self) -> bool:
        return bool(self.floquet_max < 1.0)

    def modal_state(self, theta: float = 0.0):
        """(q, q_dot) relative to the quasi-static point [modal] at phase theta [rad]."""
        b = self.base
        rec = Receptance(b)
        k = np.arange(1, self.harmonics + 1)
        qk = rec.modal_amplitudes(k * self.omega, self.F)           # H x n
        e = np.exp(1j * k * theta)
        q = b.phi * self.F0 / b.stiffness + np.real(e @ qk)
        v = np.real((1j * k * self.omega * e) @ qk)
        return q, v

    def amplitude_spectrum(self):
        """(f [Hz], |W_k| [m/s]) of the harmonics."""
        k = np.arange(1, self.harmonics + 1)
        return k * self.frequency_hz, np.abs(self.W)

    def to_dict(self) -> dict:
        return {"name": self.name, "peak_to_peak_velocity": self.peak_to_peak_velocity,
                "frequency_hz": self.frequency_hz, "harmonics": self.harmonics, "samples": self.samples,
                "residual": self.residual, "stable": self.stable if self.floquet is not None else None,
                "floquet_max": self.floquet_max, "mean_displacement_shift": self.U0,
                "mean_force": self.F0, "iterations": self.iterations, "seconds": self.seconds,
                "track": None if self.rail is None else self.rail.label}

    def plot(self, axes=None):
        """Phase plot (u_dot against u) over one period and the harmonic amplitudes."""
        import matplotlib.pyplot as plt
        if axes is None:
            _, axes = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
        _, u, w = self.samples_dense(2048)
        axes[0].plot(u * 1e6, w, color="C0" if (self.floquet is None or self.stable) else "C3")
        axes[0].set(xlabel=r"$u - U_{st}$ [$\mu$m]", ylabel=r"$\dot u$ [m/s]",
                    title=f"HB {self.name}: {self.frequency_hz:.3f} Hz, p-p {self.peak_to_peak_velocity:.5f} m/s")
        f, a = self.amplitude_spectrum()
        axes[1].semilogy(f, np.maximum(a, 1e-16), "o-", ms=3)
        axes[1].set(xlabel="frequency [Hz]", ylabel=r"$|W_k|$ [m/s]", title=f"H = {self.harmonics} harmonics")
        for ax in axes:
            ax.grid(alpha=0.3)
        return axes


class _System:
    """Residual and Jacobian of the condensed balance for H harmonics."""

    def __init__(self, base: ModalBase, params: ModelParameters, H: int, N: int | None = None, aft=None, rec=None,
                 rail=None):
        if rec is None:   # phi at the contact position (a given receptance is of the base already there)
            base = base.at_contact_position(params.contact.contact_position)
        self.base, self.params = base, params
        self.rec = Receptance(base, rail) if rec is None else rec   # rail: its blocks (receptance.py); None: rigid
        self.law = ContactForce(params)
        self.aft = AFT(H, N) if aft is None else aft
        self.H = H
        self.k = np.arange(1, H + 1)

    def balance(self, x, omega):
        """(r (2H real), dr/dx (2H x 2H), dr/domega (2H), F0, F) of the harmonic equations."""
        H, k = self.H, self.k
        F0, Fk, JF, _, _, _, _ = self.aft.force(self.law, x)
        R = self.rec(k * omega)
        D = 1j * k * omega * R
        W = x[0::2] + 1j * x[1::2]
        rc = W - D * Fk
        Jc = -D[:, None] * JF
        Jc[np.arange(H), 2 * np.arange(H)] += 1.0
        Jc[np.arange(H), 2 * np.arange(H) + 1] += 1j
        dD = 1j * k * (R + k * omega * self.rec.derivative(k * omega))
        dw = -dD * Fk
        r = np.empty(2 * H)
        J = np.empty((2 * H, 2 * H))
        r[0::2], r[1::2] = rc.real, rc.imag
        J[0::2], J[1::2] = Jc.real, Jc.imag
        dwr = np.empty(2 * H)
        dwr[0::2], dwr[1::2] = dw.real, dw.imag
        return r, J, dwr, F0, Fk

    def fun(self, y):
        x, om = y[:-1], y[-1]
        r, J, dw, _, _ = self.balance(x, om)
        phase = np.zeros(2 * self.H)
        phase[0::2] = 1.0
        return np.concatenate([r, [phase @ x]]), np.block([[J, dw[:, None]], [phase[None, :], np.zeros((1, 1))]])


def _pad(x, H):
    out = np.zeros(2 * H)
    n = min(len(x), 2 * H)
    out[:n] = x[:n]
    return out


def solve_cycle(base: ModalBase, params: ModelParameters, W0, omega0: float, *, harmonics: int = DEFAULT_HARMONICS,
                samples: int | None = None, tol: float = 1e-10, max_iter: int = 40, name: str = "",
                min_amplitude: float | None = None, rail=None) -> HBCycle:
    """Newton on the condensed balance from velocity harmonics ``W0`` [m/s] (complex, any
    length: padded or cut to ``harmonics``) and ``omega0`` [rad/s]. Raises HBError when Newton
    fails or converges to the trivial solution (amplitude below ``min_amplitude`` [m/s],
    default 1e-6 alpha V_x): no cycle near the guess. ``rail``: the rail's blocks under the contact
    (track/blocks.py; receptance.py: R + Y / s); ``W0`` then the relative velocity's harmonics."""
    t0 = time.perf_counter()
    params.validate()
    source = base
    base = base.at_contact_position(params.contact.contact_position)   # phi at the contact position
    p: list = []
    check_range(p, "harmonics", harmonics, 1, 1024)
    check_range(p, "omega0", omega0, 1.0, 2 * np.pi * 1e5, unit="rad/s")
    if samples is not None:
        check_range(p, "samples", samples, 2 * harmonics + 1, 1 << 16)
    if p:
        raise ValidationError(p, "harmonic balance")
    H = int(harmonics)
    sysm = _System(base, params, H, samples, rec=None if rail is None else Receptance(base, rail))
    W0 = np.asarray(W0, complex)
    x0 = np.empty(2 * len(W0))
    x0[0::2], x0[1::2] = W0.real, W0.imag
    y0 = np.concatenate([_pad(x0, H), [omega0]])
    amp = max(float(np.linalg.norm(W0)), 1e-12)
    yscale = np.concatenate([np.full(2 * H, amp), [omega0]])
    rscale = np.concatenate([np.full(2 * H, amp), [amp]])
    try:
        y, r, J, it, nr = newton(sysm.fun, y0, rscale=rscale, yscale=yscale, rtol=tol, xtol=tol, max_iter=max_iter,
                                 max_step=0.5, what=f"harmonic balance of {name or 'the cycle'} (H = {H})")
    except HBError as exc:
        raise HBError(f"{exc}: no limit cycle found near the guess (f = {omega0 / 2 / np.pi:.6g} Hz, "
                      f"|W| = {amp:.3g} m/s)", **exc.info) from None
    x, om = y[:-1], float(y[-1])
    W = x[0::2] + 1j * x[1::2]
    op = params.operating
    floor = 1e-6 * abs(op.angle_of_attack * op.speed) if min_amplitude is None else min_amplitude
    if np.linalg.norm(W) < floor:
        raise HBError(f"harmonic balance of {name or 'the cycle'}: Newton converged to the quasi-static point "
                      f"(|W| = {np.linalg.norm(W):.2e} m/s): no limit cycle near the guess", residual=nr)
    _, _, _, F0, Fk = sysm.balance(x, om)
    res = float(np.linalg.norm(r[:-1]) / np.linalg.norm(W))
    return HBCycle(omega=om, W=W, F0=F0, F=Fk, U0=sysm.rec.static * F0, harmonics=H, samples=sysm.aft.N,
                   residual=res, iterations=it, seconds=time.perf_counter() - t0, base=base, params=params,
                   name=name, jacobian=J, source_base=source if source is not base else None, rail=rail)


def guess_from_mode(base: ModalBase, params: ModelParameters, mode):
    """(W_1 [m/s] complex, omega [rad/s]) of the describing-function guess near ``mode``
    (module doc); ValidationError when the mode does not self-excite."""
    from scipy.optimize import brentq
    base = base.at_contact_position(params.contact.contact_position)
    i = base.index(mode)
    rec, law = Receptance(base), ContactForce(params)
    wi, xi = float(base.omega[i]), float(base.damping_ratio[i])
    grid = wi * (1 + np.linspace(-0.02, 0.02, 4001))
    re = rec(grid).real
    cross = np.flatnonzero((re[:-1] > 0) & (re[1:] <= 0))
    if not len(cross):
        raise ValidationError([f"mode = {base.names[i]!r}: no resonance of the contact receptance within 2 % of "
                               f"{wi / 2 / np.pi:.2f} Hz"], "harmonic balance")
    j = cross[np.argmin(np.abs(grid[cross] - wi))]
    om = brentq(lambda o: float(rec(o).real), grid[j], grid[j + 1], xtol=1e-12 * wi)
    Z = float((1.0 / (1j * om * rec(om))).real)
    aft = AFT(1, 512)
    op = params.operating

    def df(W):
        return float(aft.analyse(law(W * np.cos(aft.theta))[0])[1][0].real) / W - Z

    Ws = np.geomspace(1e-4, 5.0, 400) * abs(op.angle_of_attack * op.speed)
    vals = np.array([df(W) for W in Ws])
    hits = np.flatnonzero((vals[:-1] > 0) & (vals[1:] <= 0))
    if not len(hits) or vals[0] <= 0:
        raise ValidationError([f"mode = {base.names[i]!r}: the describing function has no limit cycle near "
                               f"{om / 2 / np.pi:.2f} Hz (the mode does not self-excite at this operating point: "
                               f"xi = {xi:g})"], "harmonic balance")
    k = hits[-1]
    W = brentq(df, Ws[k], Ws[k + 1], xtol=1e-14)
    return np.array([1j * W]), om       # w = -W sin(theta): w(0) = 0, the phase condition


def guess_from_samples(t, w, frequency_hz: float, H: int = 8):
    """(W_k [m/s], omega [rad/s]) by least squares of samples w(t) [m/s] on the harmonics of
    ``frequency_hz``, with the time origin moved to an upward zero crossing."""
    t = np.asarray(t, float)
    w = np.asarray(w, float) - np.mean(w)
    om = 2 * np.pi * frequency_hz
    k = np.arange(1, H + 1)
    B = np.hstack([np.cos(np.outer(t, k) * om), -np.sin(np.outer(t, k) * om)])
    c, *_ = np.linalg.lstsq(B, w, rcond=None)
    W = c[:H] + 1j * c[H:]
    # shift the origin to the zero of w nearest an upward crossing of the fundamental
    th = np.linspace(0, 2 * np.pi, 2049)[:-1]
    ws = np.real(np.exp(1j * np.outer(th, k)) @ W)
    up = np.flatnonzero((ws < 0) & (np.roll(ws, -1) >= 0))
    th0 = th[up[0]] if len(up) else 0.0
    return W * np.exp(1j * k * th0), om


def refine_harmonics(cycle: HBCycle, harmonics: int, samples: int | None = None) -> HBCycle:
    """The same cycle re-solved with another number of harmonics (and AFT samples)."""
    return solve_cycle(cycle.base, cycle.params, cycle.W, cycle.omega, harmonics=harmonics, samples=samples,
                       name=cycle.name, rail=cycle.rail)
