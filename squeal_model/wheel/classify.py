"""Families, nodal circles and names of the wheel's modes (the paper's naming ``cFn``).

family F, by the rim's dominant motion: the kinetic energy of the rim (the part of the
section with r >= r_min + 0.8 (r_max - r_min)) split by component,

    T_c = x^T M_rim,c x,   c in {U (radial), W (axial), V (circumferential)},

gives "L" (axial, W), "R" (radial, U) or "C" (circumferential, V) for the largest T_c.

nodal circles c: the sign changes, along the section's mid-line from the bore to the rim
(``Profile.midline``), of the displacement component that moves most along that line (W for
the web's bending), ignoring points whose amplitude is below 10 % of the largest on the line
(a small wiggle near a clamped bore is not a nodal circle).

name: c, F, n: ``0L2`` = no nodal circle, axial, 2 nodal diameters. Modes whose frequency is
below 1e-3 of the harmonic's highest computed frequency are rigid-body modes, named
``RB<n>.<k>`` (free bore only). A name met twice gets a suffix ``_2``, ``_3`` in frequency order.
"""
from __future__ import annotations

import numpy as np

__all__ = ["RIM_FRACTION", "rim_energies", "count_sign_changes", "family_of", "unique_names"]

RIM_FRACTION = 0.8
FAMILY_COMPONENT = {"R": 0, "L": 1, "C": 2}
_THRESHOLD = 0.10


def rim_energies(mats, profile, X) -> np.ndarray:
    """(3, m) rim kinetic energies T_U, T_W, T_V of the mode shapes X (ndof, m) [J per (rad/s)^2 / 2]."""
    from skfem import Basis, BilinearForm, ElementVector

    mesh = mats.basis.mesh
    r_rim = profile.r_min + RIM_FRACTION * (profile.r_max - profile.r_min)
    centroids = mesh.p[:, mesh.t].mean(axis=1)
    elems = np.flatnonzero(centroids[0] >= r_rim)
    if len(elems) == 0:
        elems = np.array([int(np.argmax(centroids[0]))])
    basis = Basis(mesh, mats.basis.elem, intorder=4, elements=elems)
    out = np.zeros((3, X.shape[1]))
    for c in range(3):
        @BilinearForm
        def m_c(u, v, w, c=c):
            return mats.density * u[c] * v[c] * w.x[0]
        Mc = m_c.assemble(basis)
        out[c] = np.einsum("ij,ij->j", X, Mc @ X)
    return out


def count_sign_changes(values: np.ndarray, threshold: float = _THRESHOLD) -> int:
    """Sign changes of a sampled line, ignoring samples below ``threshold`` x max |value|."""
    v = np.asarray(values, float)
    big = np.abs(v) >= threshold * np.abs(v).max() if np.any(v) else np.zeros(len(v), bool)
    s = np.sign(v[big])
    return int(np.count_nonzero(s[1:] != s[:-1]))


def family_of(energies: np.ndarray) -> list[str]:
    """"R", "L" or "C" per column of ``rim_energies``."""
    return ["RLC"[int(k)] for k in np.argmax(energies, axis=0)]


def unique_names(names: list[str]) -> list[str]:
    seen: dict[str, int] = {}
    out = []
    for nm in names:
        seen[nm] = seen.get(nm, 0) + 1
        out.append(nm if seen[nm] == 1 else f"{nm}_{seen[nm]}")
    return out
