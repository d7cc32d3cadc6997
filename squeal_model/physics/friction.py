"""Shen-Hedrick-Elkins creep law with falling friction; value and slope together
(docs/model.md §3).

    mu_sat(s) = mu0 (1 - lambda exp(-kappa / |s|))
    x         = f22 |s| / (mu_sat(s) N)
    f(x)      = x - x^2/3 + x^3/27  (x < 3),   1  (x >= 3)
    mu(s)     = sign(s) mu_sat(s) f(x),        F = -N mu(s)   [N]

Slope (mu is odd, so dmu/ds is even in s), with r = |s|:

    dmu_sat/dr = -mu0 lambda exp(-kappa/r) kappa / r^2
    dx/dr      = f22 / N (1/mu_sat - r dmu_sat/dr / mu_sat^2),   f'(x) = (1 - x/3)^2
    dmu/ds     = dmu_sat/dr f(x) + mu_sat f'(x) dx/dr

At s = 0 the limits are mu = 0 and dmu/ds = f22 / N. The one implementation is the C core's
(``core/sq_law.h``, what every step and every FMU evaluates); this module is its vectorized
face. A slow numpy transcription is the tests' reference (``tests/naive_friction.py``).
"""
from __future__ import annotations

import numpy as np

from .. import _kernel
from ..parameters import FrictionParameters

__all__ = ["friction_law", "saturation_creepage"]


def friction_law(s, f22: float, normal_load: float, friction: FrictionParameters = FrictionParameters(),
                 second: bool = False):
    """Friction coefficient mu [-] and its slope dmu/ds [-] at creepage s [-].

    ``f22`` is the lateral creep stiffness [N] and ``normal_load`` N [N] (> 0).
    Accepts scalars or arrays; returns ``(mu, dmu_ds)`` of the same shape (floats for a scalar),
    or with ``second`` ``(mu, dmu_ds, d2mu_ds2)`` (the curvature the Hermite step's Newton solve
    uses; mu is C2 but at s = 0, where d2mu/ds2 changes sign).
    """
    arr = np.asarray(s, dtype=float)
    flat = np.ascontiguousarray(arr.reshape(-1))
    out = [np.empty_like(flat) for _ in range(3 if second else 2)]
    args = (flat, float(f22) / float(normal_load), float(friction.mu0), float(friction.kappa), float(friction.lam))
    (_kernel.friction_many2 if second else _kernel.friction_many)(*args, *out)
    if arr.ndim == 0:
        return tuple(float(o[0]) for o in out)
    return tuple(o.reshape(arr.shape) for o in out)


def saturation_creepage(f22: float, normal_load: float, friction: FrictionParameters = FrictionParameters()) -> float:
    """Creepage |s| [-] at which x = 3 (end of the creep zone), solved by fixed point."""
    r = 3.0 * friction.mu0 * normal_load / f22
    for _ in range(100):
        r_new = 3.0 * friction.mu0 * (1.0 - friction.lam * np.exp(-friction.kappa / r)) * normal_load / f22
        if abs(r_new - r) <= 1e-15 * r:
            break
        r = r_new
    return float(r_new)
