"""The rail's fitted states as the time step takes them: second-order blocks of unit mass.

The fitted mobility (fit.py, ``RailStates.dc_free``) in pole-residue form,

    Y(s) = d + c (sI - A)^-1 b = d + sum_k r_k / (s - p_k),   r_k = (c v_k)(u_k^T b)

(v_k, u_k^T the right and left eigenvectors of A, numpy's eig), is a sum of blocks of unit mass
driven by the force on the rail P, with the output a q + b q':

    q'' + c q' + k q = P,   v_r = d P + sum_j (a_j q_j + b_j q_j'),
    pole pair p, conj p (residue r):  k = |p|^2, c = -2 Re p, a = -2 Re(r conj p), b = 2 Re r
        (r / (s - p) + conj r / (s - conj p) = (2 Re r s - 2 Re(r conj p)) / (s^2 - 2 Re p s + |p|^2));
    real pole p (residue r):          k = 0, c = -p, a = 0, b = r   (q' = P / (s - p)).

The core steps each block by the wheel's own scheme (core/common/sq_rail.h): the same exact
step map for every mode and block, no general matrix exponential in C. ``RailBlocks.mobility``
evaluates the blocks, so a test checks them against the states they came from. Written here (a
few lines of numpy) because the form is the core's own; the eigenvalues are numpy's.
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..parameters import ValidationError

__all__ = ["RailBlocks", "BlockStates", "rail_blocks", "track_blocks", "preset_blocks", "write_preset_blocks", "POSITIONS"]


@dataclass(frozen=True, eq=False)
class RailBlocks:
    """The rail's mobility as unit-mass blocks (module docstring), SI units.

    c [1/s], k [1/s^2], a [m/(N s^2)], b [m/(N s)]: per block; d: the feedthrough [m/(N s)];
    label: what they are of (a preset's name and the receptance fitted)
    """
    c: np.ndarray
    k: np.ndarray
    a: np.ndarray
    b: np.ndarray
    d: float
    label: str = ""

    @property
    def n_blocks(self) -> int:
        return int(len(self.c))

    def mobility(self, frequency_hz) -> np.ndarray:
        """Y(i omega) = d + sum (a + b s) / (s^2 + c s + k) [m/(N s)]."""
        return self.laplace(2j * np.pi * np.atleast_1d(np.asarray(frequency_hz, float)))

    def laplace(self, s) -> np.ndarray:
        """Y(s) [m/(N s)] at complex s [1/s] (any shape)."""
        s = np.asarray(s, complex)[..., None]
        return self.d + np.sum((self.a + self.b * s) / (s * s + self.c * s + self.k), axis=-1)

    def laplace_derivative(self, s) -> np.ndarray:
        """dY/ds [m/N] at complex s: sum (b (s^2 + c s + k) - (a + b s)(2 s + c)) / (s^2 + c s + k)^2."""
        s = np.asarray(s, complex)[..., None]
        den = s * s + self.c * s + self.k
        return np.sum((self.b * den - (self.a + self.b * s) * (2 * s + self.c)) / den ** 2, axis=-1)

    def state_space(self) -> "BlockStates":
        """The blocks as one state-space model x' = A x + b P, v_r = c x + d P (physics/track_coupling.py's
        form): a pole-pair block's states (q, q'), a real-pole block's q' alone (its q is read by nothing).
        The same mobility, so that the stability analysis sees the rail the time step and the harmonic
        balance see. ``cu``: the rail's displacement u_r = cu x, the receptance Y(s) / s of the states, each
        block's 1/s part left out: they add to Y(0) = d + sum a / k + sum b / c, 0 for the dc-free fit
        (RailStates.dc_free), so u_r' = v_r there."""
        pair = np.asarray(self.k) > 0
        n = int(2 * pair.sum() + (~pair).sum())
        A, bv, cv, cu = np.zeros((n, n)), np.zeros(n), np.zeros(n), np.zeros(n)
        i = 0
        for j in range(self.n_blocks):
            a, b, c, k = self.a[j], self.b[j], self.c[j], self.k[j]
            if pair[j]:
                A[i, i + 1] = 1.0
                A[i + 1, i], A[i + 1, i + 1] = -k, -c
                bv[i + 1], cv[i], cv[i + 1] = 1.0, a, b
                cu[i], cu[i + 1] = b - a * c / k, -a / k   # (a + b s) / (s (s^2 + c s + k)) less its a / (k s)
                i += 2
            else:
                A[i, i], bv[i], cv[i] = -c, 1.0, b
                cu[i] = -b / c                             # b / (s (s + c)) less its b / (c s)
                i += 1
        return BlockStates(A, bv, cv, float(self.d), self.label, cu)

    def to_dict(self) -> dict:
        return {"label": self.label, "c": self.c.tolist(), "k": self.k.tolist(), "a": self.a.tolist(),
                "b": self.b.tolist(), "d": self.d}


@dataclass(frozen=True, eq=False)
class BlockStates:
    """RailBlocks.state_space: a [1/s], b [-], c [m/(N s)] per state, d [m/(N s)] (x' = a x + b P,
    v_r = c x + d P), label, cu [m/N] (u_r = cu x)."""
    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: float
    label: str = ""
    cu: np.ndarray | None = None   # [m/N] the displacement output (RailBlocks.state_space)

    @property
    def n_states(self) -> int:
        return int(len(self.b))

    def receptance(self, s) -> np.ndarray:
        """cu (sI - a)^-1 b [m/N] at complex s [1/s] (1-D): the displacement output's."""
        s = np.atleast_1d(np.asarray(s, complex))
        eye = np.eye(self.n_states)
        return np.array([self.cu @ np.linalg.solve(z * eye - self.a, self.b) for z in s])

    def laplace(self, s) -> np.ndarray:
        """Y(s) = d + c (sI - a)^-1 b [m/(N s)] at complex s [1/s] (1-D)."""
        s = np.atleast_1d(np.asarray(s, complex))
        eye = np.eye(self.n_states)
        return np.array([self.d + self.c @ np.linalg.solve(z * eye - self.a, self.b) for z in s])


def rail_blocks(states, label: str = "") -> RailBlocks:
    """The blocks of a RailStates (its A, b, c, d). A pole on or right of the imaginary axis, or a
    negative feedthrough, is a ValidationError naming it."""
    lam, vec = np.linalg.eig(np.asarray(states.a, float))
    left = np.linalg.solve(vec, np.asarray(states.b, float))      # u_k^T b
    res = (np.asarray(states.c, float) @ vec) * left
    p = []
    if np.any(lam.real >= 0):
        p.append(f"the rail's states have poles with Re >= 0: {lam[lam.real >= 0]}")
    if not states.d >= 0:
        p.append(f"the rail's feedthrough d = {states.d!r} m/(N s) must be >= 0 (a passive mobility)")
    if p:
        raise ValidationError(p, "rail blocks")
    c, k, a, b = [], [], [], []
    tol = 1e-9 * np.abs(lam).max()
    for lk, rk in zip(lam, res):
        if abs(lk.imag) <= tol:                  # a real pole
            c.append(-lk.real), k.append(0.0), a.append(0.0), b.append(rk.real)
        elif lk.imag > 0:                        # one of each conjugate pair
            c.append(-2 * lk.real), k.append(abs(lk) ** 2)
            a.append(-2 * (rk * np.conj(lk)).real), b.append(2 * rk.real)
    return RailBlocks(np.array(c), np.array(k), np.array(a), np.array(b), float(states.d), label)


POSITIONS = ("mid_span", "above_sleeper")


DIRECTIONS = ("lateral", "vertical")
_FILES = {"lateral": "rail_blocks.json", "vertical": "rail_blocks_vertical.json"}


def _shipped_path(direction: str = "lateral"):
    from importlib import resources
    return resources.files("squeal_model") / "data" / _FILES[direction]


@lru_cache(maxsize=2)
def _shipped(direction: str = "lateral") -> dict:
    return json.loads(_shipped_path(direction).read_text())


def preset_blocks(name: str, position: str = "mid_span", direction: str = "lateral") -> RailBlocks:
    """A preset's blocks in ``direction`` ('lateral', or 'vertical': the coupled normal contact's) as shipped
    (squeal_model/data/rail_blocks.json and rail_blocks_vertical.json, written by ``python -m
    squeal_model.track.blocks``: the fit of fit.py, ``dc_free``, these blocks): the same numbers in the
    library and in every FMU, no fit at run time."""
    from .presets import preset
    preset(name)   # a ValidationError listing the presets
    if position not in POSITIONS:
        raise ValidationError([f"track_position = {position!r} is not one of {', '.join(POSITIONS)}"], "track")
    if direction not in DIRECTIONS:
        raise ValidationError([f"direction = {direction!r} is not one of {', '.join(DIRECTIONS)}"], "track")
    d = _shipped(direction)[name][position]
    return RailBlocks(*(np.array(d[k], float) for k in "ckab"), float(d["d"]), f"{name} {direction} {position}")


def write_preset_blocks(path=None, direction: str = "lateral") -> dict:
    """Fit every preset in ``direction`` at both positions and write the blocks (repr floats: exact)."""
    from .fit import rail_states
    from .presets import PRESETS
    out = {name: {pos: rail_blocks(rail_states(name, direction, pos).dc_free()).to_dict() for pos in POSITIONS}
           for name in PRESETS}
    with open(path or _shipped_path(direction), "w") as fh:
        json.dump(out, fh, indent=1)
        fh.write("\n")
    return out


def track_blocks(track, position: str = "mid_span", direction: str = "lateral") -> RailBlocks | None:
    """The rail under the contact in ``direction`` ('lateral'; 'vertical' for the coupled normal contact) for
    the time step: ``track`` a preset's name (its shipped blocks, ``preset_blocks``), a track file, a Track,
    a RailStates, a RailBlocks, or ``"rigid"``/None (None: the rigid rail). A track (file) is fitted at
    ``position`` (fit.py) and taken without its DC mobility (``dc_free``); RailStates and RailBlocks are taken
    as they are."""
    from .fit import RailStates, rail_states
    from .presets import PRESETS
    if track is None or isinstance(track, RailBlocks):
        return track
    if isinstance(track, RailStates):
        return rail_blocks(track, f"{track.direction} {track.position}")
    if isinstance(track, str) and track in PRESETS:
        return preset_blocks(track, position, direction)
    states = rail_states(track, direction, position)
    if states is None:
        return None
    import os
    name = os.path.splitext(os.path.basename(track))[0] if isinstance(track, str) else "track"   # a file: its stem
    return rail_blocks(states.dc_free(), f"{name} {direction} {position}")


if __name__ == "__main__":   # regenerate the shipped blocks of the presets
    for direction in DIRECTIONS:
        write_preset_blocks(direction=direction)
        print(f"wrote {_shipped_path(direction)}")
