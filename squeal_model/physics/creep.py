"""Creep forces from longitudinal and lateral creepage and spin, with falling friction: the C
core's combined Shen-Hedrick-Elkins law (core/common/sq_creep.h; this module is its face).

    f11 = G a b C11,  f22 = G a b C22,  f23 = G (a b)^(3/2) C23      (Kalker, Table E.3)
    F'x = -f11 xi,    F'y = -f22 eta - f23 phi,     F' = |(F'x, F'y)|
    mu_sat(r) = mu0 (1 - lambda exp(-kappa / r)),   r = sqrt(xi^2 + eta^2)
    u = F' / (mu_sat N),  F = mu_sat N (u - u^2/3 + u^3/27) (u < 3), mu_sat N (u >= 3)
    (Fx, Fy) = (F / F') (F'x, F'y)

xi [-] longitudinal creepage, eta [-] lateral creepage, phi [1/m] spin creepage, N [N]; forces in
N. With xi = phi = 0 it is the model's lateral law, F_y = -N mu(eta), to the last bit.

In the wheel's dynamics (the core's step, every scheme; the library's OperatingPoint and the
wheel FMU's inputs ``longitudinal_creepage`` and ``spin_creepage``) the law enters as the lateral
force F_y = -N mu_y(eta) at the held xi and phi, with mu_y and its derivatives in eta from the
core's sq_law_d (:func:`lateral_law`): the contact's one dynamic direction stays lateral, and the
held creepages change its level and slope (the longitudinal force is not applied: the modal
base has no circumferential shape at the contact).
"""
from __future__ import annotations

import math

from .. import _kernel
from ..parameters import ContactParameters, FrictionParameters, ValidationError
from .contact import contact_patch, kalker_table

__all__ = ["creep_coefficients", "creep_forces", "lateral_law", "law_at"]


def creep_coefficients(contact: ContactParameters = ContactParameters(), normal_load: float = 51e3) -> tuple:
    """(f11 [N], f22 [N], f23 [N m]) of Kalker's linear theory at ``normal_load`` [N]: the Hertz
    ellipse of ``contact`` and C11, C22, C23 of Table E.3 (the C core's interpolation)."""
    patch = contact_patch(contact, normal_load)
    c = _kernel.kalker_coefficients(kalker_table(), patch.a / patch.b, float(contact.poisson_ratio))
    if c is None:
        raise ValidationError([f"a/b = {patch.a / patch.b!r} is outside Kalker's Table E.3 range [0.1, 10]"],
                              "contact")
    G = contact.shear_modulus
    ab = patch.a * patch.b
    return G * ab * c[0], G * ab * c[1], G * ab ** 1.5 * c[2]


def creep_forces(xi: float, eta: float, phi: float = 0.0, contact: ContactParameters = ContactParameters(),
                 normal_load: float = 51e3, friction: FrictionParameters = FrictionParameters()) -> tuple:
    """(Fx, Fy) [N]: the longitudinal and lateral creep forces at longitudinal creepage ``xi``
    [-], lateral creepage ``eta`` [-] and spin ``phi`` [1/m] (module docstring)."""
    p = []
    for name, v in (("xi", xi), ("eta", eta), ("phi", phi)):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            p.append(f"{name} = {v!r} is not a finite number (a creepage{' [1/m]' if name == 'phi' else ' [-]'})")
    if not (isinstance(normal_load, (int, float)) and math.isfinite(normal_load) and normal_load > 0):
        p.append(f"normal_load = {normal_load!r} N is outside the allowed range (0, inf) N")
    p += friction.problems("friction.")
    if p:
        raise ValidationError(p, "creep forces")
    f11, f22, f23 = creep_coefficients(contact, normal_load)
    out = _kernel.creep_forces(f11, f22, f23, float(xi), float(eta), float(phi), float(normal_load),
                               float(friction.mu0), float(friction.kappa), float(friction.lam))
    if out is None:   # mu0 = 0: no friction, no force
        return 0.0, 0.0
    return out


def lateral_law(eta, xi: float = 0.0, phi: float = 0.0, contact: ContactParameters = ContactParameters(),
                normal_load: float = 51e3, friction: FrictionParameters = FrictionParameters()):
    """(mu_y, dmu_y/deta, d2mu_y/deta2) [-] at lateral creepage(s) ``eta`` [-] with the longitudinal
    creepage ``xi`` [-] and spin ``phi`` [1/m] held: F_y = -N mu_y, the core's step law (sq_law_d;
    for xi = phi = 0 the lateral law and its derivatives). Scalars or arrays of eta."""
    import numpy as np
    f11, f22, f23 = creep_coefficients(contact, normal_load)
    n = float(normal_load)
    arr = np.asarray(eta, dtype=float)
    flat = np.ascontiguousarray(arr.reshape(-1))
    out = [np.empty_like(flat) for _ in range(3)]
    _kernel.law_many(flat, f22 / n, float(friction.mu0), float(friction.kappa), float(friction.lam),
                     float(xi), f11 / n * float(xi), f23 / n * float(phi), *out)   # the kernel: the lateral law at 0, 0
    if arr.ndim == 0:
        return tuple(float(o[0]) for o in out)
    return tuple(o.reshape(arr.shape) for o in out)


def law_at(s, params, normal_load: float | None = None, second: bool = False):
    """(mu, dmu/ds[, d2mu/ds2]) of the step's law at lateral creepage(s) ``s`` [-] for ModelParameters
    ``params``: the combined law at the operating point's held longitudinal creepage and spin
    (:func:`lateral_law`), or the lateral law (physics/friction.friction_law, the same bits) when both
    are 0; at ``normal_load`` [N] (default the operating point's). The one place the analyses
    (stability, hb, the maps, shooting, mode coupling) take the law from."""
    op = params.operating
    n = op.normal_load if normal_load is None else float(normal_load)
    if op.has_creepages:
        out = lateral_law(s, op.longitudinal_creepage, op.spin_creepage, params.contact, n, params.friction)
        return out if second else out[:2]
    from .contact import creep_stiffness
    from .friction import friction_law
    return friction_law(s, creep_stiffness(params.contact, n), n, params.friction, second=second)
