"""The linearized contact and the pairing of eigenvalues with modes (docs/model.md §5): one
implementation for the stability analysis (stability.py) and the squeal maps (squeal_map.py).

Linearizing mu about s = alpha, mu ~ mu_st + (dmu/ds)|_alpha u_dot / V_x, adds a rank-one
damping term:

    C_lin = C + g Phi^T Phi,    g = (N / V_x) (dmu/ds)|_(s = alpha)   [N s/m].

In mass-normalized coordinates (q~ = sqrt(m) q, Phi~ = Phi / sqrt(m), Omega = diag(omega),
C~ = diag(c_i / m_i)) the state x = (Omega q~, q~_dot) obeys x_dot = A(g) x with

    A(g) = A0 - g b b^T,    A0 = [[0, Omega], [-Omega, -C~]],    b = (0, Phi~),

whose 2n eigenvalues are those of (lambda^2 M + lambda C_lin + K) q = 0. Each mode takes the
two eigenvalues whose eigenvectors it dominates (energy share per mode, an assignment
problem solved by scipy's linear_sum_assignment), and then

    omega = sqrt(lambda_1 lambda_2),  xi_eq = -(lambda_1 + lambda_2) / (2 omega),  f = omega / 2 pi,

which is lambda = -xi omega +- i omega sqrt(1 - xi^2) for a complex pair and covers the
over-damped case (two real eigenvalues) too; the growth rate is sigma = max Re(lambda) [1/s]
of the pair. The energy share comes from the eigenvectors (:func:`energy_from_vectors`) or,
without computing them, from the exact eigenvector of a rank-one update,
v(lambda) = (lambda I - A0)^-1 b, per mode Phi~_i (omega_i, lambda) / (lambda^2 + c~_i lambda +
omega_i^2) (:func:`energy_rank_one`).
"""
from __future__ import annotations

import numpy as np

from .creep import law_at

__all__ = ["coupling", "linearized_damping", "state_matrix", "energy_from_vectors", "energy_rank_one",
           "pair_modes"]


def coupling(params) -> tuple[float, float, float]:
    """(g = (N / V_x) dmu/ds at s = alpha [N s/m], mu_st [-], dmu/ds [-]) of one operating point."""
    op = params.operating
    mu_st, dmu = law_at(op.angle_of_attack, params)   # the held creepages' combined law, or the lateral law
    return op.normal_load / op.speed * dmu, mu_st, dmu


def linearized_damping(base, params):
    """(C_lin [N s/m], mu_st [-], dmu/ds [-]) in the base's own modal coordinates."""
    g, mu_st, dmu = coupling(params)
    return np.diag(base.damping) + g * np.outer(base.phi, base.phi), mu_st, dmu


def _free_parts(base):
    sq = np.sqrt(base.modal_mass)
    return base.omega, base.damping / base.modal_mass, base.phi / sq


def state_matrix(base, g) -> np.ndarray:
    """A(g) [1/s] for a scalar coupling g, or a stack (k, 2n, 2n) for an array of k couplings."""
    n = base.n_modes
    om, ct, ph = _free_parts(base)
    A0 = np.zeros((2 * n, 2 * n))
    A0[:n, n:] = np.diag(om)
    A0[n:, :n] = -np.diag(om)
    A0[n:, n:] = -np.diag(ct)
    gs = np.asarray(g, dtype=float)
    A = np.repeat(A0[None], gs.size, axis=0)
    A[:, n:, n:] -= gs.reshape(-1)[:, None, None] * np.outer(ph, ph)
    return A[0] if gs.ndim == 0 else A


def energy_from_vectors(vec: np.ndarray) -> np.ndarray:
    """Energy share (n, 2n) of each mode in each eigenvector (columns of ``vec``, 2n x 2n)."""
    n = vec.shape[0] // 2
    energy = np.abs(vec[:n, :]) ** 2 + np.abs(vec[n:, :]) ** 2
    return energy / energy.sum(axis=0, keepdims=True)


def energy_rank_one(base, lam: np.ndarray) -> np.ndarray:
    """Energy share (k, n, 2n) of each mode for the eigenvalues ``lam`` (k, 2n) of A(g), from the
    rank-one eigenvector formula. A mode the contact does not see (Phi_i = 0) keeps its own
    free eigenvalues, where the formula is 0/0: there the share is that mode's alone."""
    om, ct, ph = _free_parts(base)
    den = np.abs(lam[:, None, :] ** 2 + ct[None, :, None] * lam[:, None, :] + (om ** 2)[None, :, None])
    low = den.min(axis=1, keepdims=True)                         # scale-free: ratio <= 1
    ratio = np.where(den == 0, 1.0, low / np.where(den == 0, 1.0, den))
    energy = (ph ** 2)[None, :, None] * ((om ** 2)[None, :, None] + np.abs(lam[:, None, :]) ** 2) * ratio ** 2
    total = energy.sum(axis=1, keepdims=True)
    own = (den == 0).astype(float)
    return np.where(total > 0, energy / np.where(total > 0, total, 1.0), own / np.maximum(own.sum(axis=1, keepdims=True), 1))


def pair_modes(lam: np.ndarray, energy: np.ndarray):
    """(omega [rad/s], xi_eq [-], growth [1/s], pair (n, 2) eigenvalues) of each mode, from the
    2n eigenvalues ``lam`` and the energy shares ``energy`` (n, 2n)."""
    from scipy.optimize import linear_sum_assignment
    n = energy.shape[0]
    # Each mode takes two eigenvalues: duplicate the mode rows and solve the assignment.
    rows, cols = linear_sum_assignment(-np.vstack([energy, energy]))
    pair = np.empty((n, 2), dtype=complex)
    pair[rows % n, rows // n] = lam[cols]
    omega = np.sqrt(np.abs((pair[:, 0] * pair[:, 1]).real))
    xi = -(pair[:, 0] + pair[:, 1]).real / (2.0 * omega)
    return omega, xi, pair.real.max(axis=1), pair
