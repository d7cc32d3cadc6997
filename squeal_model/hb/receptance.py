"""Condensation of the linear modal base onto the contact coordinate.

The base M q_dd + C q_d + K q = Phi^T F, with diagonal m_i, c_i, k_i = m_i omega_i^2, has,
for a force F(t) = Re(F_k e^(i k omega t)), the steady response of mode i

    q_i,k = Phi_i F_k / (k_i - (k omega)^2 m_i + i k omega c_i),

so the contact displacement u = Phi q and velocity u_dot answer harmonic by harmonic through
the contact receptance [m/N]

    R(Omega) = sum_i Phi_i^2 / (m_i (omega_i^2 - Omega^2) + i Omega c_i),
    U_k = R(k omega) F_k,        W_k = i k omega R(k omega) F_k     (W: velocity),

and, for the Floquet analysis (Hill), through its Laplace form

    R(s) = sum_i Phi_i^2 / (m_i s^2 + c_i s + k_i),    W(s) = s R(s) F(s).

dR/dOmega = sum_i Phi_i^2 (2 m_i Omega - i c_i) / (m_i (omega_i^2 - Omega^2) + i Omega c_i)^2.
The mean (k = 0): U_0 = R(0) F_0 = sum_i Phi_i^2 / k_i F_0, the shift of the static
equilibrium by the mean friction force (mostly the soft 10 Hz wheelset modes).
"""
from __future__ import annotations

import numpy as np

from .. import ModalBase

__all__ = ["Receptance"]


class Receptance:
    """Contact receptance of a :class:`ModalBase` (all its modes) [m/N]."""

    def __init__(self, base: ModalBase):
        self.base = base
        self.m = np.asarray(base.modal_mass, float)
        self.c = np.asarray(base.damping, float)
        self.k = np.asarray(base.stiffness, float)
        self.phi2 = np.asarray(base.phi, float) ** 2

    def _den(self, Omega):
        Om = np.asarray(Omega, float)[..., None]
        return self.m * (self.k / self.m - Om * Om) + 1j * Om * self.c

    def __call__(self, Omega):
        """R(Omega) [m/N] at circular frequencies Omega [rad/s] (any shape)."""
        return np.sum(self.phi2 / self._den(Omega), axis=-1)

    def derivative(self, Omega):
        """dR/dOmega [m s/N]."""
        Om = np.asarray(Omega, float)[..., None]
        den = self._den(Omega)
        return np.sum(self.phi2 * (2.0 * self.m * Om - 1j * self.c) / den ** 2, axis=-1)

    @property
    def static(self) -> float:
        """R(0) = sum Phi_i^2 / k_i [m/N]."""
        return float(np.sum(self.phi2 / self.k))

    def laplace(self, s):
        """R(s) = sum Phi_i^2 / (m_i s^2 + c_i s + k_i) [m/N] at complex s [1/s]."""
        s = np.asarray(s, complex)[..., None]
        return np.sum(self.phi2 / (self.m * s * s + self.c * s + self.k), axis=-1)

    def modal_amplitudes(self, Omega, F):
        """q_i,k [modal] of each mode (last axis) for force harmonics F [N] at Omega [rad/s]."""
        return np.asarray(self.base.phi, float) * np.asarray(F, complex)[..., None] / self._den(Omega)
