"""Mode coupling: the contact in its normal and lateral directions, linearized (docs/mode_coupling.md).

The contact frame at contact angle beta [rad] (tread rising towards the flange: beta > 0) has
the lateral tangent t = cos(beta) e_z + sin(beta) e_r and the normal n = cos(beta) e_r -
sin(beta) e_z (out of the wheel, into the rail). A base carries phi_t0 (``phi``) and phi_n0
(``phi_normal``) at the contact angle beta0 it was written at (``# contact_angle_rad:``); at
beta, with d = beta - beta0,

    phi_t = cos(d) phi_t0 + sin(d) phi_n0,    phi_n = cos(d) phi_n0 - sin(d) phi_t0.

Forces on the wheel, the rail rigid: the lateral creep force F_t = -F(s, N) of the model's
law (docs/model.md §3; F = N mu(s) with f22 ~ N^(2/3)), s = alpha + u_t_dot / V_x, and the normal
force -N with N = N0 + k_n u_n (Hertz, u_n = phi_n q the wheel's motion into the rail). About
the quasi-static point,

    M q'' + (C + g phi_t phi_t^T) q' + (K + k_n phi_n phi_n^T + h k_n phi_t phi_n^T) q = 0,
    g = (N0 / V_x) dmu/ds   [N s/m]   (the paper's falling-friction term, linearization.py)
    h = dF/dN at fixed s    [-]       (mu_st where the law is saturated)
    k_n = 3 N0 / (2 delta0) [N/m]     (the Hertz spring, contact.normal_contact)

The last term is not symmetric: friction that follows the normal load couples the modes'
normal and lateral motion (the mechanism of flange squeal; Hoffmann et al. 2002, Ding,
Squicciarini and Thompson 2018). With h = 0 the system is symmetric in stiffness and only
negative damping (g < 0) destabilizes: "falling friction". With g = 0 and h != 0 two modes
can merge into a flutter pair: "mode coupling". Each unstable mode is named by which of the
two reduced problems is unstable too, with the mode sharing its eigenvector most.

At a contact position y other than 0, phi and phi_normal are interpolated in the base's phi@Y
and phi_normal@Y tables (``at_position``). The eigenvalues are numpy/scipy's (the FMU never runs this analysis; the nonlinear normal
contact in the time step is issue 28's next part). h comes from the C core's law by a central
difference in N (step 1e-4 N0, truncation ~1e-8 relative): no second copy of the law.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..parameters import ModelParameters, ValidationError, type_problems
from .contact import normal_contact
from .creep import law_at
from .modal import ModalBase

__all__ = ["CoupledStabilityResult", "at_position", "contact_directions", "coupled_matrices", "coupled_stability",
           "MECHANISMS"]

MECHANISMS = ("falling friction", "mode coupling", "both", "combined")
_TOL = 1e-9   # unstable: Re(lambda) > 1e-9 |lambda| (an undamped pair's round-off is ~1e-13 |lambda|)


def at_position(base: ModalBase, y: float) -> ModalBase:
    """The base at lateral contact position y [m] with its normal component: interpolated in the
    phi_normal@Y table; a ValidationError where the base has phi_normal at y = 0 only."""
    moved = base.at_contact_position(y)
    if base.phi_normal is not None and moved.phi_normal is None:
        raise ValidationError([f"contact_position = {float(y)!r} m: the base has phi_normal at the nominal contact "
                               "point only (no phi_normal@Y table over the tread); give 0, or write the base with "
                               "`wheel`, which tabulates it"], "coupled contact")
    return moved


def contact_directions(base: ModalBase, contact_angle: float | None = None):
    """(phi_t, phi_n) [m per unit modal coordinate] at ``contact_angle`` [rad] (default: the base's
    own). A base without ``phi_normal`` has phi_n = 0 and cannot be rotated."""
    beta0 = base.contact_angle or 0.0
    beta = beta0 if contact_angle is None else float(contact_angle)
    p: list[str] = []
    if not (math.isfinite(beta) and abs(beta) < math.pi / 2):
        p.append(f"contact_angle = {contact_angle!r} rad is outside the allowed range (-pi/2, pi/2)")
    if base.phi_normal is None and beta != beta0:
        p.append(f"contact_angle = {beta!r} rad differs from the base's {beta0!r} rad, and the base has no "
                 "phi_normal column to rotate with; write the base with `wheel` (or import-modes) to get it")
    if p:
        raise ValidationError(p, "coupled contact")
    pn0 = np.zeros(base.n_modes) if base.phi_normal is None else base.phi_normal
    d = beta - beta0
    if d == 0.0:
        return base.phi.copy(), pn0.copy()
    c, s = math.cos(d), math.sin(d)
    return c * base.phi + s * pn0, c * pn0 - s * base.phi


def _operating(params: ModelParameters):
    op = params.operating
    n0 = op.normal_load
    mu_st, dmu = law_at(op.angle_of_attack, params)
    step = 1e-4 * n0
    force = [nn * law_at(op.angle_of_attack, params, normal_load=nn)[0] for nn in (n0 - step, n0 + step)]
    h = (force[1] - force[0]) / (2 * step)
    return n0 / op.speed * dmu, h, float(mu_st), float(dmu)


def coupled_matrices(base: ModalBase, params: ModelParameters, contact_angle=None, normal_stiffness=None,
                     g=None, h=None):
    """(M, C_lin, K_lin) [kg, N s/m, N/m] of the linearized coupled contact in the base's modal
    coordinates; g, h default to the operating point's, normal_stiffness [N/m] to Hertz's."""
    pt, pn = contact_directions(base, contact_angle)
    if g is None or h is None:
        g0, h0, _, _ = _operating(params)
        g = g0 if g is None else float(g)
        h = h0 if h is None else float(h)
    kn = normal_contact(params.contact, params.operating.normal_load)[1] if normal_stiffness is None \
        else float(normal_stiffness)
    mass = np.diag(base.modal_mass)
    damping = np.diag(base.damping) + g * np.outer(pt, pt)
    stiffness = np.diag(base.stiffness) + kn * np.outer(pn, pn) + h * kn * np.outer(pt, pn)
    return mass, damping, stiffness


def _eigen(base, mass, damping, stiffness):
    """Eigenvalues and each mode's eigenvalue (Im >= 0 member), paired by energy share."""
    from scipy.linalg import eig
    from scipy.optimize import linear_sum_assignment
    n = base.n_modes
    isq = 1.0 / np.sqrt(np.diag(mass))
    kt = stiffness * isq[:, None] * isq[None, :]
    ct = damping * isq[:, None] * isq[None, :]
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -kt
    a[n:, n:] = -ct
    lam, vec = eig(a)
    om = base.omega
    energy = (om[:, None] ** 2) * np.abs(vec[:n]) ** 2 + np.abs(vec[n:]) ** 2
    energy /= energy.sum(axis=0, keepdims=True)
    upper = np.flatnonzero(lam.imag > 0)
    if upper.size == n:                                   # all modes oscillate: one eigenvalue each
        rows, cols = linear_sum_assignment(-energy[:, upper])
        pick = np.empty(n, dtype=int)
        pick[rows] = upper[cols]
        own = lam[pick]
        share = energy[:, pick]
    else:                                                 # over-damped members: two eigenvalues per mode
        rows, cols = linear_sum_assignment(-np.vstack([energy, energy]))
        pair = np.empty((n, 2), dtype=int)
        pair[rows % n, rows // n] = cols
        best = np.where(lam[pair[:, 0]].real >= lam[pair[:, 1]].real, pair[:, 0], pair[:, 1])
        own, share = lam[best], energy[:, best]
    return lam, own, share


@dataclass(frozen=True, eq=False)
class CoupledStabilityResult:
    """Per-mode result of the coupled complex-eigenvalue analysis (SI units).

    name:            mode names of the base
    frequency_free:  free-mode frequency [Hz]
    frequency_hz:    |Im lambda| / 2 pi of the mode's eigenvalue [Hz]
    growth_rate:     Re lambda [1/s] (> 0 grows)
    damping_ratio:   -Re lambda / |lambda| [-]
    unstable:        growth_rate > 1e-9 |lambda| (above the eigen-solver's round-off)
    mechanism:       per mode, '' (stable) or one of MECHANISMS
    partner:         per mode, the other mode with the largest share of its eigenvector ('' for none)
    eigenvalues:     all 2n eigenvalues [1/s]
    contact_angle:   beta [rad]; normal_stiffness k_n [N/m]; g [N s/m]; h [-]
    """
    name: tuple
    frequency_free: np.ndarray
    frequency_hz: np.ndarray
    growth_rate: np.ndarray
    damping_ratio: np.ndarray
    unstable: np.ndarray
    mechanism: tuple
    partner: tuple
    eigenvalues: np.ndarray
    contact_angle: float
    normal_stiffness: float
    g: float
    h: float

    @property
    def unstable_modes(self) -> list[str]:
        return [self.name[i] for i in np.flatnonzero(self.unstable)]

    def to_dict(self) -> dict:
        return {"contact_angle_rad": self.contact_angle, "normal_stiffness_n_per_m": self.normal_stiffness,
                "g_n_s_per_m": self.g, "h": self.h, "modes": [
                    {"name": self.name[i], "frequency_free_hz": float(self.frequency_free[i]),
                     "frequency_hz": float(self.frequency_hz[i]), "growth_rate": float(self.growth_rate[i]),
                     "damping_ratio": float(self.damping_ratio[i]), "unstable": bool(self.unstable[i]),
                     "mechanism": self.mechanism[i], "partner": self.partner[i]} for i in range(len(self.name))]}

    def table(self, only_unstable: bool = False) -> str:
        rows = [f"{'name':>8} {'f free [Hz]':>12} {'f [Hz]':>11} {'sigma [1/s]':>12}  mechanism (with)"]
        for i in range(len(self.name)):
            if only_unstable and not self.unstable[i]:
                continue
            mech = f"{self.mechanism[i]} ({self.partner[i]})" if self.mechanism[i] == "mode coupling" \
                else self.mechanism[i]
            rows.append(f"{self.name[i]:>8} {self.frequency_free[i]:>12.2f} {self.frequency_hz[i]:>11.3f} "
                        f"{self.growth_rate[i]:>12.4f}  {mech}")
        return "\n".join(rows)

    def plot(self, ax=None):
        """Growth rate against frequency; unstable modes marked by mechanism."""
        import matplotlib.pyplot as plt
        if ax is None:
            _, ax = plt.subplots(figsize=(8, 4.5))
        ax.plot(self.frequency_hz, self.growth_rate, "o", color="0.6", label="modes")
        for mech, colour in zip(MECHANISMS, ("C3", "C0", "C4", "C1")):
            sel = [i for i in range(len(self.name)) if self.mechanism[i] == mech]
            if sel:
                ax.plot(self.frequency_hz[sel], self.growth_rate[sel], "s", color=colour, label=mech)
                for i in sel:
                    ax.annotate(self.name[i], (self.frequency_hz[i], self.growth_rate[i]), fontsize=8,
                                textcoords="offset points", xytext=(4, 4), color=colour)
        ax.axhline(0.0, color="k", lw=0.8)
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel(r"growth rate Re$\lambda$ [1/s]")
        ax.set_title(f"Coupled contact, beta = {self.contact_angle:.3f} rad")
        ax.grid(True, alpha=0.3)
        ax.legend()
        return ax


def coupled_stability(base: ModalBase, params: ModelParameters | None = None, contact_angle: float | None = None,
                      normal_stiffness: float | None = None) -> CoupledStabilityResult:
    """Complex-eigenvalue analysis with the normal and lateral contact (module docstring), at the
    contact position ``params.contact.contact_position`` [m] (phi and phi_normal interpolated in
    the base's tables; a base with phi_normal at y = 0 only takes 0). ``contact_angle`` [rad] default the base's;
    ``normal_stiffness`` [N/m] default Hertz's at the normal load; ``params`` default
    ``ModelParameters.for_base(base)``."""
    if params is None and isinstance(base, ModalBase):
        params = ModelParameters.for_base(base)
    wrong = type_problems(base=(base, ModalBase), params=(params, ModelParameters))
    if wrong:
        raise ValidationError(wrong, "coupled_stability arguments")
    params.validate()
    base = at_position(base, params.contact.contact_position)
    if normal_stiffness is not None and not (math.isfinite(normal_stiffness) and 0 <= normal_stiffness <= 1e12):
        raise ValidationError([f"normal_stiffness = {normal_stiffness!r} N/m is outside the allowed range [0, 1e12]"],
                              "coupled contact")
    beta = (base.contact_angle or 0.0) if contact_angle is None else float(contact_angle)
    g, h, _, _ = _operating(params)
    kn = normal_contact(params.contact, params.operating.normal_load)[1] if normal_stiffness is None \
        else float(normal_stiffness)
    m, c, k = coupled_matrices(base, params, beta, kn, g, h)
    lam, own, share = _eigen(base, m, c, k)
    unstable = own.real > _TOL * np.abs(own)
    # the two reduced problems: no circulatory term (h = 0), no falling-friction damping (g = 0);
    # only where something is unstable
    reduced = {"ff": np.zeros(base.n_modes, bool), "mc": np.zeros(base.n_modes, bool)}
    if unstable.any():
        for key, (gg, hh) in {"ff": (g, 0.0), "mc": (0.0, h)}.items():
            red = _eigen(base, *coupled_matrices(base, params, beta, kn, gg, hh))[1]
            reduced[key] = red.real > _TOL * np.abs(red)
    mech, partner = [], []
    for i in range(base.n_modes):
        if not unstable[i]:
            mech.append(""), partner.append("")
            continue
        ff, mc = bool(reduced["ff"][i]), bool(reduced["mc"][i])
        mech.append("both" if ff and mc else "falling friction" if ff else "mode coupling" if mc else "combined")
        other = np.argsort(share[:, i])[::-1]
        j = next((int(o) for o in other if o != i), None)
        partner.append(base.names[j] if j is not None and share[j, i] > 0.05 else "")
    return CoupledStabilityResult(
        name=tuple(base.names), frequency_free=base.frequency_hz.copy(), frequency_hz=np.abs(own.imag) / (2 * np.pi),
        growth_rate=own.real, damping_ratio=-own.real / np.abs(own), unstable=unstable, mechanism=tuple(mech),
        partner=tuple(partner), eigenvalues=lam, contact_angle=beta, normal_stiffness=kn, g=g, h=h)
