"""Harmonic balance of the coupled contact's limit cycles: the lateral and the normal direction
(docs/mode_coupling.md, "In the time step"; issue 28: a mode-coupling cycle by hb against the time
integration).

The lateral creep force and the normal force act on the modes through two contact unknowns, the
lateral contact velocity w = phi_t q' and the normal approach e = phi_n (q - q_st), so each mode's
response is solved harmonic by harmonic with the modal dynamic stiffness D_i(W) = k_i - W^2 m_i + i W c_i:

    w(th) = sum_(k=1..H) Re(W_k e^(i k th)),   e(th) = E_0 + sum_(k=1..H) Re(E_k e^(i k th)),   th = omega t,
    N = c_H max(delta0 + e, 0)^(3/2),   F = -N mu(alpha + w / V_x)  at the load N,   P = -(N - N0),
    W_k = i k omega sum_i phi_t,i (phi_t,i F_k + phi_n,i P_k) / D_i(k omega),
    E_k = sum_i phi_n,i (phi_t,i F_k + phi_n,i P_k) / D_i(k omega),
    E_0 = sum_i phi_n,i (phi_t,i (F_0 - F_st) + phi_n,i P_0) / k_i,     w(0) = sum_k Re W_k = 0 (phase),

4H + 2 real equations in (W_k, E_k, E_0, omega), the force harmonics F_k, P_k by alternating
frequency-time (AFT) on 8H samples, the law evaluated by the core (`_kernel.force`, the same function
as the time step's, with f22 ~ N^(2/3)), solved by MINPACK's hybrid method (scipy.optimize.root,
a finite-difference Jacobian). The mean lateral displacement is not an unknown: the forces do not depend
on it. The start is the Fourier series of the last periods of a time integration (``guess_from_run``).

Floquet multipliers (``coupled_multipliers``): the monodromy matrix of the variational system along the
cycle, the state x = (q, q'), with dF = F_w dw + F_N dN, dN = N_e de, dP = -dN:

    x' = A(t) x,   A = [[0, I], [-M^-1 K + M^-1 (phi_t F_N - phi_n) N_e phi_n^T,  -M^-1 C + M^-1 phi_t F_w phi_t^T]],

F_w = -N (dmu/ds) / V_x from the core's law (the lateral law's slope: held creepages are not in the coupled
balance), F_N by a central difference in N; integrated by scipy's
DOP853 over one period (as hb/monodromy.py does for the lateral contact on a rail). The continuation of a
coupled cycle in a parameter is hb/coupled_continuation.py.

On a rail (``rail``: a CoupledRail, ``coupled_rail(track)``: the rail's lateral and vertical fitted blocks,
track/blocks.py) the contact sees the rail's motion u_R = (u_y, u_z) in the frame of
physics/track_coupling.py, t = (cos b, -sin b), n = (-sin b, -cos b), and the rail takes p = -(F t + P n),
each direction through its receptance R_d = Y_d(s) / s of the fitted mobility at the harmonics and through
the track's own static receptance R_d(0) at the mean (the fitted states are dc-free, so their static
compliance is not the track's; track/receptance.py at 0.2 Hz is):

    W_k += i k omega sum_d t_d R_d(i k omega) (t_d F_k + n_d P_k),   E_k += sum_d n_d R_d(i k omega) (t_d F_k + n_d P_k),
    E_0 += sum_d n_d R_d(0) (t_d (F_0 - F_st) + n_d P_0),

W and E the relative motion's (the law and Hertz see it); the wheel's lateral velocity is W_k - i k omega
sum_d t_d R_d (t_d F_k + n_d P_k) (``wheel_W``). The multipliers on a rail: the same monodromy matrix with the
blocks' states (x_d' = A_d x_d + b_d p_d, v_d = c_d x_d + d_d p_d, u_d = cu_d x_d, the displacement output of
the dc-free blocks: RailBlocks.displacement_space) and the feedthroughs' loop closed in dF.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import _kernel
from ..parameters import ModelParameters, ValidationError
from ..physics.contact import creep_stiffness, normal_contact
from ..physics.modal import ModalBase
from ..physics.mode_coupling import at_position, contact_directions
from .coupled_rail import CoupledRail, coupled_rail

__all__ = ["CoupledHBCycle", "CoupledRail", "coupled_rail", "solve_coupled_cycle", "guess_from_run",
           "coupled_multipliers"]


@dataclass(eq=False)
class CoupledHBCycle:
    """A periodic cycle of the coupled contact by harmonic balance. omega [rad/s], frequency_hz [Hz];
    W, E: the harmonics k = 1..H of the lateral contact velocity [m/s] and of the normal approach [m];
    E0 [m] its mean; residual: the largest equation's [-]; the samples of one period: theta [rad],
    w [m/s], e [m], normal_load [N], F [N]."""
    omega: float
    W: np.ndarray
    E: np.ndarray
    E0: float
    residual: float
    theta: np.ndarray
    w: np.ndarray
    e: np.ndarray
    normal_load: np.ndarray
    F: np.ndarray
    rail: object = None        # the CoupledRail (module doc); None: rigid. On a rail W, E are the relative motion's
    wheel_W: np.ndarray | None = None   # the wheel's lateral velocity harmonics [m/s] (W on the rigid rail)

    @property
    def frequency_hz(self) -> float:
        return self.omega / (2 * math.pi)

    def state_at(self, t: float):
        """(w [m/s], e [m]) of the cycle at time t [s] from its harmonics."""
        ex = np.exp(1j * np.arange(1, len(self.W) + 1) * self.omega * t)
        return float((self.W * ex).real.sum()), self.E0 + float((self.E * ex).real.sum())

    @property
    def peak_to_peak_velocity(self) -> float:
        """Peak-to-peak lateral contact velocity [m/s] of the wheel, on a fine reconstruction of the cycle."""
        Ww = self.W if self.wheel_W is None else self.wheel_W
        th = np.linspace(0.0, 2 * math.pi, 4096, endpoint=False)
        k = np.arange(1, len(Ww) + 1)
        w = (Ww[None, :] * np.exp(1j * np.outer(th, k))).real.sum(axis=1)
        return float(np.ptp(w))

    def to_dict(self) -> dict:
        return {"frequency_hz": self.frequency_hz, "peak_to_peak_velocity": self.peak_to_peak_velocity,
                "normal_load_min_n": float(self.normal_load.min()), "normal_load_max_n": float(self.normal_load.max()),
                "harmonics": len(self.W), "residual": self.residual,
                "track": None if self.rail is None else self.rail.label}

    def plot(self, axes=None):
        """The cycle's lateral velocity and normal load over one period (matplotlib imported here)."""
        import matplotlib.pyplot as plt
        if axes is None:
            _, axes = plt.subplots(2, 1, sharex=True, figsize=(7, 4.5))
        axes[0].plot(self.theta, self.w)
        axes[0].set_ylabel("lateral contact velocity [m/s]")
        axes[1].plot(self.theta, self.normal_load / 1e3)
        axes[1].set_ylabel("normal load [kN]")
        axes[1].set_xlabel("phase omega t [rad]")
        return axes


class _Problem:
    """The balance of one cycle: the modes' shapes, the contact's constants and the law at the load."""

    def __init__(self, base: ModalBase, params: ModelParameters, contact_angle, harmonics: int, rail=None):
        op = params.operating
        if op.longitudinal_creepage or op.spin_creepage:
            raise ValidationError([f"longitudinal_creepage = {op.longitudinal_creepage!r}, spin_creepage = "
                                   f"{op.spin_creepage!r} 1/m: the coupled harmonic balance has the lateral law only; "
                                   "give 0 (the time integration takes them)"], "coupled harmonic balance")
        b = at_position(base, params.contact.contact_position)
        self.pt, self.pn = contact_directions(b, contact_angle)
        self.m, self.c, self.k = (np.asarray(a, float) for a in (b.modal_mass, b.damping, b.stiffness))
        fr = params.friction
        self.n0 = op.normal_load
        self.delta0 = normal_contact(params.contact, self.n0)[0]
        self.c_h = self.n0 / self.delta0 ** 1.5
        from ..variables import WHEEL
        # the contact inputs at a load N by the core's own function (f22(N) = f22(N0) (N / N0)^(2/3))
        self._inputs = (op.angle_of_attack, op.speed, WHEEL.var("min_speed").start,
                        creep_stiffness(params.contact, self.n0), self.n0)
        self.s0, self.inv_v, _, self.f22 = self.inputs(self.n0)
        self.law = (fr.mu0, fr.kappa, fr.lam)
        self.f_st = self.force(0.0, self.n0)
        self.H = harmonics
        self.ns = 8 * harmonics
        self.rail = rail
        if rail is not None:   # the contact frame of physics/track_coupling.py (lateral y, vertical z up)
            beta = float(contact_angle if contact_angle is not None else (b.contact_angle or 0.0))
            self.t_r = np.array([math.cos(beta), -math.sin(beta)])
            self.n_r = np.array([-math.sin(beta), -math.cos(beta)])

    def rail_receptance(self, omega):
        """(2, H) R_d(i k omega) [m/N] of the rail's directions (0: rigid in that direction)."""
        s = 1j * np.arange(1, self.H + 1) * omega
        return np.array([np.zeros(self.H, complex) if r is None else r.laplace(s) / s
                         for r in (self.rail.lateral, self.rail.vertical)])

    def inputs(self, nl):
        """(s0, inv_v, N, f22 [N]) of the contact at the load nl (sq_contact_inputs)."""
        a, v, v_min, f22_ref, n_ref = self._inputs
        return _kernel.contact_inputs(a, v, nl, v_min, f22_ref, n_ref)

    def force(self, w, nl):
        if not nl > 0:
            return 0.0
        s0, inv_v, n, f22 = self.inputs(nl)
        return _kernel.force(w, s0, inv_v, n, f22, *self.law)[0]

    def slope(self, w, nl):
        """dF/dw [N s/m] at the load nl: -N mu'(s) / V_x of the core's law."""
        s0, inv_v, n, f22 = self.inputs(nl)
        return -n * _kernel.friction(s0 + w * inv_v, f22 / n, *self.law)[1] * inv_v

    def tangents(self, w, e):
        """(N_e [N/m], F_w [N s/m], F_N [-]) of the contact at the relative motion (w, e), or None out of
        contact: dN/de of Hertz, the law's slope and dF/dN by a central difference (step 1e-4 N:
        truncation ~1e-8, round-off ~1e-12, smooth for DOP853)."""
        d = self.delta0 + e
        if not d > 0:
            return None
        nl, ne = self.c_h * d ** 1.5, 1.5 * self.c_h * math.sqrt(d)
        hn = 1e-4 * nl
        return ne, self.slope(w, nl), (self.force(w, nl + hn) - self.force(w, nl - hn)) / (2 * hn)

    def samples(self, W, E, E0):
        th = 2 * math.pi * np.arange(self.ns) / self.ns
        k = np.arange(1, self.H + 1)
        ex = np.exp(1j * np.outer(th, k))
        return th, (ex * W).real.sum(axis=1), E0 + (ex * E).real.sum(axis=1)

    def forces(self, w, e):
        d = self.delta0 + e
        nl = np.where(d > 0, self.c_h * np.maximum(d, 0.0) ** 1.5, 0.0)
        F = np.array([self.force(wi, ni) for wi, ni in zip(w, nl)])
        return nl, F, -(nl - self.n0)

    def residual(self, x):
        H = self.H
        W = x[0:H] + 1j * x[H:2 * H]
        E = x[2 * H:3 * H] + 1j * x[3 * H:4 * H]
        E0, omega = x[4 * H], x[4 * H + 1]
        _, w, e = self.samples(W, E, E0)
        _, F, P = self.forces(w, e)
        Fk = np.fft.rfft(F) / self.ns * 2
        Pk = np.fft.rfft(P) / self.ns * 2
        F0, P0 = Fk[0].real / 2, Pk[0].real / 2
        k = np.arange(1, H + 1)
        Om = k * omega
        D = self.k[None, :] - (Om[:, None] ** 2) * self.m[None, :] + 1j * Om[:, None] * self.c[None, :]
        Qk = (self.pt[None, :] * Fk[1:H + 1, None] + self.pn[None, :] * Pk[1:H + 1, None]) / D
        rW = W - 1j * Om * (Qk @ self.pt)
        rE = E - Qk @ self.pn
        rE0 = E0 - float(np.sum(self.pn * (self.pt * (F0 - self.f_st) + self.pn * P0) / self.k))
        if self.rail is not None:   # the rail's motion under p = -(F t + P n) (module doc)
            R = self.rail_receptance(omega)
            load = self.t_r[:, None] * Fk[None, 1:H + 1] + self.n_r[:, None] * Pk[None, 1:H + 1]
            rW = rW - 1j * Om * np.sum(self.t_r[:, None] * R * load, axis=0)
            rE = rE - np.sum(self.n_r[:, None] * R * load, axis=0)
            rE0 -= float(np.sum(self.n_r * np.asarray(self.rail.static) * (self.t_r * (F0 - self.f_st) + self.n_r * P0)))
        phase = float(np.sum(W.real))
        sw = max(np.abs(W).max(), 1e-12)
        se = max(np.abs(E).max(), self.delta0 * 1e-6)
        return np.concatenate([rW.real / sw, rW.imag / sw, rE.real / se, rE.imag / se, [rE0 / se, phase / sw]])


    def cycle(self, x, residual=None) -> "CoupledHBCycle":
        """The CoupledHBCycle of the unknowns x (its samples, forces and, on a rail, the wheel's harmonics)."""
        H = self.H
        W = x[0:H] + 1j * x[H:2 * H]
        E = x[2 * H:3 * H] + 1j * x[3 * H:4 * H]
        th, w, e = self.samples(W, E, x[4 * H])
        nl, F, P = self.forces(w, e)
        wheel = None
        if self.rail is not None:
            Fk, Pk = np.fft.rfft(F)[1:H + 1] / self.ns * 2, np.fft.rfft(P)[1:H + 1] / self.ns * 2
            load = self.t_r[:, None] * Fk[None, :] + self.n_r[:, None] * Pk[None, :]
            Om = np.arange(1, H + 1) * x[4 * H + 1]
            wheel = W - 1j * Om * np.sum(self.t_r[:, None] * self.rail_receptance(x[4 * H + 1]) * load, axis=0)
        res = float(np.abs(self.residual(x)).max()) if residual is None else residual
        return CoupledHBCycle(omega=float(x[4 * H + 1]), W=W, E=E, E0=float(x[4 * H]), residual=res, theta=th, w=w,
                              e=e, normal_load=nl, F=F, rail=self.rail, wheel_W=wheel)


def guess_from_run(t, ud, e, periods: int = 4, harmonics: int = 16):
    """(W, E, E0, omega) from the last ``periods`` periods of a run (t [s], ud [m/s], e [m]): the period
    from the upward zero crossings of ud, the harmonics by a Fourier integral over those periods, the
    phase set so that w(0) = 0 (the series starts at an upward crossing)."""
    t, ud, e = (np.asarray(a, float) for a in (t, ud, e))
    up = np.flatnonzero((ud[:-1] < 0) & (ud[1:] >= 0))
    if len(up) < periods + 2:
        raise ValidationError([f"the run has {len(up)} upward zero crossings of the contact velocity; a guess needs "
                               f"{periods + 2}: give a longer run that oscillates"], "coupled harmonic balance")
    tz = t[up] - ud[up] * (t[up + 1] - t[up]) / (ud[up + 1] - ud[up])
    t0, t1 = tz[-periods - 1], tz[-1]
    T = (t1 - t0) / periods
    sel = (t >= t0) & (t < t1)
    ts, ws, es = t[sel], ud[sel], e[sel]
    th = 2 * math.pi * (ts - t0) / T
    dth = 2 * math.pi * np.gradient(ts) / T
    k = np.arange(1, harmonics + 1)
    ex = np.exp(-1j * np.outer(th, k))
    W = (ws[:, None] * ex * dth[:, None]).sum(axis=0) / (math.pi * periods)
    E = (es[:, None] * ex * dth[:, None]).sum(axis=0) / (math.pi * periods)
    E0 = float((es * dth).sum() / (2 * math.pi * periods))
    return W, E, E0, 2 * math.pi / T


def solve_coupled_cycle(base: ModalBase, params: ModelParameters, guess, contact_angle=None,
                        harmonics: int | None = None, tol: float = 1e-10, rail=None) -> CoupledHBCycle:
    """The coupled cycle near ``guess`` = (W, E, E0, omega) (``guess_from_run``), with H harmonics (default
    the guess's); ``rail``: on that CoupledRail (``coupled_rail``; module doc). A ValidationError when the
    solve does not converge (MINPACK's message)."""
    from scipy.optimize import root
    W, E, E0, omega = guess
    H = len(W) if harmonics is None else int(harmonics)
    if not 1 <= H <= 64:
        raise ValidationError([f"harmonics = {H!r} is outside the allowed range [1, 64]"], "coupled harmonic balance")
    W = np.resize(np.asarray(W, complex), H) if H > len(W) else np.asarray(W, complex)[:H]
    E = np.resize(np.asarray(E, complex), H) if H > len(E) else np.asarray(E, complex)[:H]
    prob = _Problem(base, params, contact_angle, H, rail)
    x0 = np.concatenate([W.real, W.imag, E.real, E.imag, [E0, omega]])
    sol = root(prob.residual, x0, method="hybr", options={"xtol": tol, "maxfev": 200 * len(x0)})
    res = float(np.abs(prob.residual(sol.x)).max())
    if sol.success and res > 1e-9:   # hybr's step test met on an ill-conditioned root: once more from there
        again = root(prob.residual, sol.x, method="hybr", options={"xtol": tol, "maxfev": 200 * len(x0)})
        r2 = float(np.abs(prob.residual(again.x)).max())
        if r2 < res:
            sol, res = again, r2
    if not sol.success and res > 1e-8:
        raise ValidationError([f"the coupled harmonic balance did not converge: {sol.message} (residual {res:.2e})"],
                              "coupled harmonic balance")
    return prob.cycle(sol.x, res)


def coupled_multipliers(cycle: CoupledHBCycle, base: ModalBase, params: ModelParameters, contact_angle=None,
                        max_step: float = 1 / 1000, rail=None):
    """The Floquet multipliers of ``cycle`` by its monodromy matrix (module docstring): a MonodromyResult
    (hb/monodromy.py: multipliers largest first, the trivial one nearest 1, max_nontrivial); on the cycle's
    rail (or ``rail``) with the rail's states."""
    from .monodromy import integrate_monodromy, modal_block
    rail = cycle.rail if rail is None else rail
    if rail is not None:
        from .coupled_rail import multipliers_on_rail
        return multipliers_on_rail(cycle, _Problem(base, params, contact_angle, len(cycle.W), rail), max_step)
    prob = _Problem(base, params, contact_angle, len(cycle.W))
    n = len(prob.m)
    pt, pn, m = prob.pt, prob.pn, prob.m
    A0 = modal_block(m, prob.c, prob.k, 2 * n)

    def rhs(t, y):
        w, e = cycle.state_at(t)
        X = y.reshape(2 * n, 2 * n)
        out = A0 @ X
        tg = prob.tangents(w, e)
        if tg is not None:
            ne, fw, fn = tg
            out[n:] += np.outer((pt * fn - pn) * ne / m, pn @ X[:n]) + np.outer(pt * fw / m, pt @ X[n:])
        return out.ravel()

    return integrate_monodromy(rhs, 2 * n, 2 * math.pi / cycle.omega, max_step)
