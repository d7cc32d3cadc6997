"""Slow reference of Hill's method: the full 2n (2K + 1) Hill matrix in modal state space,
dense eigenvalues (numpy), the 2n eigenvalues whose eigenvectors are centred on harmonic 0
(Lazarus and Thomas), multipliers exp(lambda T). Only for small bases (tests)."""
import numpy as np


def dense_hill_multipliers(base, omega, dF_samples, K):
    """Multipliers of x' = A x + b g(t) c^T x, g sampled at N equidistant phases [N s/m]."""
    n = base.n_modes
    m, c, k, phi = base.modal_mass, base.damping, base.stiffness, base.phi
    N = len(dF_samples)
    Gc = np.fft.fft(dF_samples) / N
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -np.diag(k / m)
    A[n:, n:] = -np.diag(c / m)
    bc = np.outer(np.concatenate([np.zeros(n), phi / m]), np.concatenate([np.zeros(n), phi]))
    L = 2 * K + 1
    Hm = np.zeros((2 * n * L, 2 * n * L), complex)
    for a, ka in enumerate(range(-K, K + 1)):
        Hm[a * 2 * n:(a + 1) * 2 * n, a * 2 * n:(a + 1) * 2 * n] += A - 1j * ka * omega * np.eye(2 * n)
        for b_, kb in enumerate(range(-K, K + 1)):
            Hm[a * 2 * n:(a + 1) * 2 * n, b_ * 2 * n:(b_ + 1) * 2 * n] += Gc[(ka - kb) % N] * bc
    lam, vec = np.linalg.eig(Hm)
    w = (np.abs(vec) ** 2).reshape(L, 2 * n, -1).sum(axis=1)
    centroid = np.abs((np.arange(-K, K + 1)[:, None] * w).sum(axis=0) / w.sum(axis=0))
    pick = np.argsort(centroid)[:2 * n]
    return np.exp(lam[pick] * 2 * np.pi / omega)
