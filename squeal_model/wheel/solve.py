"""The generalized eigenproblem of one harmonic: K(n) x = omega^2 M(n) x, x^T M x = 1.

Free DOFs only (the clamped bore's DOFs removed). Shift-invert Lanczos (ARPACK through
scipy.sparse.linalg.eigsh) about sigma < 0: the operator (K - sigma M)^-1 M is then
positive definite even with the rigid-body modes of a free bore, and its largest
eigenvalues 1 / (omega^2 - sigma) are the lowest modes. K - sigma M is factorized once per
harmonic (SuperLU, COLAMD ordering) and the factorization is reused while the number of
requested modes grows until the highest one found passes fmax. sigma = -(2 pi f_s)^2 with
f_s = fmax / 20 keeps the factor well conditioned for a free bore (a 0 Hz mode is at
distance |sigma|) without spreading the wanted eigenvalues much.
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["solve_harmonic"]


def solve_harmonic(K, M, free: np.ndarray, fmax: float, k0: int = 12, max_modes: int = 400):
    """Modes of (K, M) restricted to ``free`` DOFs with f <= fmax [Hz].

    Returns (frequency_hz (m,), vectors (ndof, m) with zeros on the fixed DOFs, each x^T M x = 1,
    signed so that its largest entry is positive).
    Eigenvalues that round-off leaves slightly negative (rigid modes) give f = 0.
    """
    import scipy.sparse.linalg as sla

    Kf = K[free][:, free].tocsc()
    Mf = M[free][:, free].tocsc()
    nf = Kf.shape[0]
    sigma = -(2 * math.pi * fmax / 20.0) ** 2
    lu = sla.splu((Kf - sigma * Mf).tocsc(), permc_spec="COLAMD")
    op = sla.LinearOperator((nf, nf), matvec=lu.solve, dtype=float)
    k = min(k0, nf - 2)
    lam_max = (2 * math.pi * fmax) ** 2
    while True:
        vals, vecs = sla.eigsh(Kf, k=k, M=Mf, sigma=sigma, which="LM", OPinv=op, tol=1e-12)
        if vals.max() > lam_max or k >= min(max_modes, nf - 2):
            break
        k = min(2 * k, max_modes, nf - 2)
    order = np.argsort(vals)
    vals, vecs = vals[order], vecs[:, order]
    keep = vals <= lam_max
    vals, vecs = vals[keep], vecs[:, keep]
    norms = np.sqrt(np.einsum("ij,ij->j", vecs, Mf @ vecs))
    vecs = vecs / norms
    # a deterministic sign (ARPACK's is arbitrary): the largest entry of each mode positive
    big = np.argmax(np.abs(vecs), axis=0)
    vecs = vecs * np.sign(vecs[big, np.arange(vecs.shape[1])])
    full = np.zeros((K.shape[0], vecs.shape[1]))
    full[free] = vecs
    freq = np.sqrt(np.clip(vals, 0.0, None)) / (2 * math.pi)
    return freq, full
