"""Floquet multipliers of a harmonic-balance cycle by its monodromy matrix (the cycles on a rail).

Perturb the cycle in the full state x = (q_i, q_dot_i of the wheel's modes; q_j, q_dot_j of the
rail's blocks, track/blocks.py). The friction force varies with the relative contact velocity only,
dF = g(t) dw with g = F'(w(t)) = -(N / V_x) dmu/ds on the cycle, and the rail's feedthrough closes
the loop, dw = Phi^T dq_dot + d dF - sum_j (a_j dq_j + b_j dq_dot_j), so

    x_dot = (A0 + gamma(t) e c^T) x,   gamma = g / (1 - g d),
    A0 = blockdiag([[0, 1], [-k_i/m_i, -c_i/m_i]], [[0, 1], [-k_j, -c_j]]),
    e = (0, Phi_i / m_i; 0, -1),   c = (0, Phi_i; -a_j, -b_j),

and the monodromy matrix M = X(T), X_dot = A(t) X, X(0) = I, gives the multipliers mu = eig(M).
The trivial one (the phase of the autonomous cycle) is the one nearest 1. A block with k_j = 0 has
a q_j that nothing reads (an integrator of q_dot_j): its multiplier is exactly 1, and it is dropped
from M before the eigenvalues. X is integrated by scipy's DOP853 (rtol 1e-10, at most T/1000 per
step, to follow the creep-zone spikes of g).

Why here and not Hill's method (hill.py): Hill's condensation has the wheel's free modes as the
poles of its determinant, and the rail's blocks would add poles near the modes and real roots
beside the carrier's amplitude exponent. The monodromy matrix is the slow but obvious reference:
on the rigid rail it gives Hill's multipliers to 1e-8 (tests/test_track_dynamics.py).
"""
from __future__ import annotations

import numpy as np

from .aft import ContactForce

__all__ = ["MonodromyResult", "monodromy_multipliers", "modal_block", "integrate_monodromy"]


class MonodromyResult:
    """multipliers [-] (largest modulus first), trivial (index), max_nontrivial [-], n_states."""

    def __init__(self, multipliers, trivial, n_states):
        self.multipliers, self.trivial, self.n_states = multipliers, trivial, n_states
        others = np.delete(np.abs(multipliers), trivial)
        self.max_nontrivial = float(others.max()) if len(others) else 0.0
        self.trivial_error = float(abs(multipliers[trivial] - 1.0))


def modal_block(m, c, k, N: int) -> np.ndarray:
    """The N x N state matrix with the n modes' (q, q') block, [[0, I], [-k/m, -c/m]], in its first 2n
    rows and columns (the rest 0, for the caller's states)."""
    n = len(m)
    A0 = np.zeros((N, N))
    A0[:n, n:2 * n] = np.eye(n)
    A0[n:2 * n, :n] = -np.diag(k / m)
    A0[n:2 * n, n:2 * n] = -np.diag(c / m)
    return A0


def integrate_monodromy(rhs, N: int, T: float, max_step: float, keep=None) -> MonodromyResult:
    """X(T) of X' = rhs(t, X) (flattened), X(0) = I, by scipy's DOP853 (rtol 1e-10, at most T max_step a
    step), and its eigenvalues (of the states ``keep``, a mask; default all): the multipliers."""
    from scipy.integrate import solve_ivp
    sol = solve_ivp(rhs, (0.0, T), np.eye(N).ravel(), method="DOP853", rtol=1e-10, atol=1e-13, max_step=T * max_step)
    M = sol.y[:, -1].reshape(N, N)
    if keep is not None:
        M = M[np.ix_(keep, keep)]
    mu = np.linalg.eigvals(M)
    mu = mu[np.argsort(-np.abs(mu), kind="stable")]
    return MonodromyResult(mu, int(np.argmin(np.abs(mu - 1.0))), len(M))


def monodromy_multipliers(cycle, rail=None, max_step: float = 1 / 1000) -> MonodromyResult:
    """The Floquet multipliers of ``cycle`` (an HBCycle) on ``rail`` (default: the cycle's own rail;
    None: the rigid rail), by the monodromy matrix (module docstring); ``max_step`` [periods]."""
    rail = getattr(cycle, "rail", None) if rail is None else rail
    b = cycle.base
    n = b.n_modes
    m, c, k, phi = (np.asarray(x, float) for x in (b.modal_mass, b.damping, b.stiffness, b.phi))
    nr = 0 if rail is None else rail.n_blocks
    N = 2 * n + 2 * nr
    A0 = modal_block(m, c, k, N)
    e, crow = np.zeros(N), np.zeros(N)
    e[n:2 * n], crow[n:2 * n] = phi / m, phi
    d = 0.0
    if rail is not None:
        o = 2 * n
        A0[o:o + nr, o + nr:] = np.eye(nr)
        A0[o + nr:, o:o + nr] = -np.diag(rail.k)
        A0[o + nr:, o + nr:] = -np.diag(rail.c)
        e[o + nr:] = -1.0   # the force on the rail is -F
        crow[o:o + nr], crow[o + nr:] = -rail.a, -rail.b
        d = float(rail.d)
    law = ContactForce(cycle.params)
    om = cycle.omega
    T = 2 * np.pi / om

    def rhs(t, y):
        X = y.reshape(N, N)
        g = float(law(cycle.velocity(np.array([om * t])))[1][0])
        return (A0 @ X + (g / (1.0 - g * d)) * np.outer(e, crow @ X)).ravel()

    keep = np.ones(N, bool)
    if rail is not None:
        keep[2 * n + np.flatnonzero(np.asarray(rail.k) == 0)] = False
    return integrate_monodromy(rhs, N, T, max_step, keep)
