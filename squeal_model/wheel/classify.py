"""Families, nodal circles and names of the wheel's modes (the paper's naming ``cFn``).

family F, by the kinetic energy of the whole section split by component (``section_energies``):
"L" when the axial motion W carries most of it, "R" the radial U, "C" the circumferential V.
The whole section, not the rim alone: in the one-nodal-circle bending modes of a straight web
(1L0 ... 1L2 of the generic wheel, 1.7-2.1 kHz) the heavy rim rocks and moves radially, and a
rim-only split called them radial (1R0 ... 1R2), which pushed the true 0R2 (2324 Hz) to "1R2"'s
place. Limitation: on a curved web some modes share their energy nearly evenly between radial
and axial motion (measured up to 50/48 % on a 920 mm S-shaped web, tests/wheel920.py); their
family is then the web's, not a robust property of the mode (``energies`` holds the shares).

nodal circles c: the rank of the mode's frequency among those of its family and harmonic
(``ranked_circles``), so that circles rise with frequency within a family, as for a plate, and a
name is never met twice (the sign changes along the mid-line, ``count_sign_changes``, which a
curved web's bend confuses, gave 2R2 / 2R3 for the first radial modes of a curved web, 0R5 below
0R3 and suffixes _2, _3).

name: c, F, n: ``0L2`` = no nodal circle, axial, 2 nodal diameters. Modes whose frequency is
below 1e-3 of the harmonic's highest computed frequency are rigid-body modes, named
``RB<n>`` (free bore only; a name met twice, only theirs, gets a suffix ``_2``, ``_3``).
"""
from __future__ import annotations

import numpy as np

__all__ = ["section_energies", "ranked_circles", "count_sign_changes", "family_of", "unique_names"]

FAMILY_COMPONENT = {"R": 0, "L": 1, "C": 2}
_THRESHOLD = 0.10


def section_energies(mats, X) -> np.ndarray:
    """(3, m) kinetic energies T_U, T_W, T_V of the mode shapes X (ndof, m) over the whole section
    [J per (rad/s)^2 / 2]: T_c = x^T M_c x, M_c the mass matrix of component c (radial U, axial
    W, circumferential V)."""
    from skfem import BilinearForm

    out = np.zeros((3, X.shape[1]))
    for c in range(3):
        @BilinearForm
        def m_c(u, v, w, c=c):
            return mats.density * u[c] * v[c] * w.x[0]
        M = m_c.assemble(mats.basis)
        out[c] = np.einsum("ij,ij->j", X, M @ X)
    return out


def ranked_circles(family, harmonic, frequency) -> np.ndarray:
    """Nodal circles c of each mode: its rank in frequency among the modes of its family and
    harmonic (0 for the lowest), so that within a family circles rise with frequency; rigid
    modes get 0."""
    out = np.zeros(len(family), dtype=int)
    seen: dict = {}
    for k in np.argsort(np.asarray(frequency), kind="stable"):
        if family[k] == "rigid":
            continue
        key = (family[k], int(harmonic[k]))
        out[k] = seen.get(key, 0)
        seen[key] = out[k] + 1
    return out


def count_sign_changes(values: np.ndarray, threshold: float = _THRESHOLD) -> int:
    """Sign changes of a sampled line, ignoring samples below ``threshold`` x max |value|."""
    v = np.asarray(values, float)
    big = np.abs(v) >= threshold * np.abs(v).max() if np.any(v) else np.zeros(len(v), bool)
    s = np.sign(v[big])
    return int(np.count_nonzero(s[1:] != s[:-1]))


def family_of(energies: np.ndarray) -> list[str]:
    """"R", "L" or "C" per column of ``section_energies`` (the largest of T_t, T_n, T_c)."""
    return ["RLC"[int(k)] for k in np.argmax(energies, axis=0)]


def unique_names(names: list[str]) -> list[str]:
    seen: dict[str, int] = {}
    out = []
    for nm in names:
        seen[nm] = seen.get(nm, 0) + 1
        out.append(nm if seen[nm] == 1 else f"{nm}_{seen[nm]}")
    return out
