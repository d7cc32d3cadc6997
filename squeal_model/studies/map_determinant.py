"""The Jacobian determinant of the time integration's discrete map along an orbit (discrete
Liouville), the shooting's independent check of its Floquet multipliers: on a periodic orbit
of n steps, sum log|mu| = log|det| of the period map = the sum of the steps' log|det|.

Newmark and the exponential scheme (first-order hold) step each mode as
x' = P_i x + g0_i Phi_i F_k + g1_i Phi_i F_(k+1), F_k = F(u_dot_k), u_dot = sum Phi_i v_i, so
one step has the determinant

    prod_i det P_i (1 + G_- F'_k) / (1 - G_+ F'_(k+1)),   F' = dF/du_dot = -(N/V_x) dmu/ds,
    G_+ = sum_i Phi_i^2 g1_i,v = Gb,   G_- = sum_i Phi_i^2 (P_i^-1 g0_i)_v,

and over the orbit  n sum_i log|det P_i| + sum_k [log|1 + G_- F'_k| - log|1 - G_+ F'_k|],  the
discrete form of prod mu = exp(int tr A dt), tr A = -sum c_i/m_i + F' sum Phi_i^2/m_i.
Newmark: det P_i = (1 - a_i + b_i) / (1 + a_i + b_i), a_i = h c_i / (2 m_i), b_i = h^2 k_i / (4 m_i),
G_(+-) = sum_i h Phi_i^2 / (2 m_i (1 +- a_i + b_i)). Exponential: det P_i = exp(-c_i h / m_i)
exactly (det e^(A h) = e^(tr A h)); G_- from the step coefficients.

The Hermite hold (core/sq_hermite.c) steps x' = E x + a0 F_k + b0 Fd_k + a1 F_(k+1) + b1 Fd_(k+1)
(a0, a1, b0, b1 the force weights times Phi, per mode), with the force rate a function of the
state too, Fd = D(w) (S F - L(x)), D = F', S = sum Phi_i^2 / m_i, L(x) = sum Phi_i (c_i v_i +
k_i q_i) / m_i. Its gradients are rank one in e = (0, Phi) and l = (Phi k / m, Phi c / m):

    dF = D e,   dFd = alpha e - D l,   alpha = D' (S F - L) + D^2 S,   D' = dD/du_dot = (N/V_x^2) (-mu''),

so (I - a1 dF' - b1 dFd') dx' = (E + a0 dF + b0 dFd) dx has, by the matrix determinant lemma,

    det = prod_i det E_i  det(I_2 + [dF dFd]^T E^-1 [a0 b0]) / det(I_2 - [dF' dFd']^T [a1 b1]),

2 x 2 determinants of the scalars p_j = e.E^-1 c_j, r_j = l.E^-1 c_j (c_1 = a0, c_2 = b0) and
s_j = e.c_j, t_j = l.c_j (c_1 = a1, c_2 = b1): with the first-order hold's terms once b = 0.
"""
from __future__ import annotations

import numpy as np

from ..physics.creep import law_at
from ..physics.integrate import step_coefficients
from ..physics.modal import ModalBase
from ..parameters import ModelParameters

__all__ = ["map_determinant_terms", "discrete_liouville", "hermite_weights"]


def map_determinant_terms(base: ModalBase, h: float, scheme: str = "newmark"):
    """(sum_i log|det P_i|, G_+, G_-) of one step of Newmark or the first-order hold (module
    doc), from the step coefficients of the kernel (core/sq_step.h)."""
    if scheme == "hermite":
        raise ValueError("the Hermite hold's determinant has rate terms: use hermite_weights")
    coef, _, gb = step_coefficients(base, h, scheme)
    p11, p12, p21, p22, g0q_phi, _, g0v_phi = coef[:7]
    det = p11 * p22 - p12 * p21
    g_minus = float(np.sum(base.phi * (p11 * g0v_phi - p21 * g0q_phi) / det))  # Phi_i (P_i^-1 g0_i Phi_i)_v
    return float(np.sum(np.log(np.abs(det)))), float(gb), g_minus


def hermite_weights(base: ModalBase, h: float):
    """(sum_i log|det E_i|, (p1, p2, r1, r2), (s1, s2, t1, t2)) of one Hermite step (module doc)."""
    coef, _, _ = step_coefficients(base, h, "hermite")
    e11, e12, e21, e22 = coef[0:4]
    a0, a1, b0, b1 = (coef[[4, 6]], coef[[5, 7]], coef[[12, 14]], coef[[13, 15]])   # (q, v) rows, times Phi
    lk, lc = coef[18], coef[19]
    phi = base.phi
    det = e11 * e22 - e12 * e21

    def inv(c):   # E_i^-1 c_i per mode
        return np.array([(e22 * c[0] - e12 * c[1]) / det, (e11 * c[1] - e21 * c[0]) / det])

    def e_dot(c):
        return float(np.sum(phi * c[1]))

    def l_dot(c):
        return float(np.sum(lk * c[0] + lc * c[1]))

    ia0, ib0 = inv(a0), inv(b0)
    return (float(np.sum(np.log(np.abs(det)))), (e_dot(ia0), e_dot(ib0), l_dot(ia0), l_dot(ib0)),
            (e_dot(a1), e_dot(b1), l_dot(a1), l_dot(b1)))


def discrete_liouville(base: ModalBase, params: ModelParameters, ud: np.ndarray, h: float, scheme: str = "newmark",
                       F=None, Q=None, V=None) -> float:
    """log |det| of the period map along the n contact velocities ``ud`` [m/s] of an orbit
    (module doc); the Hermite hold needs also the forces ``F`` [N] and the absolute modal
    states ``Q``, ``V`` (n x modes) at those steps."""
    op = params.operating
    m, c, k, phi = base.modal_mass, base.damping, base.stiffness, base.phi
    s = op.angle_of_attack + np.asarray(ud) / op.speed
    if scheme == "hermite":
        if F is None or Q is None or V is None:
            raise ValueError("the Hermite hold's determinant needs F, Q and V along the orbit")
        _, dmu, d2mu = law_at(s, params, second=True)
        D = -op.normal_load / op.speed * dmu
        dD = -op.normal_load / op.speed ** 2 * d2mu
        S = float(np.sum(phi ** 2 / m))
        L = np.asarray(Q) @ (phi * k / m) + np.asarray(V) @ (phi * c / m)
        alpha = dD * (S * np.asarray(F) - L) + D * D * S
        log_det, (p1, p2, r1, r2), (s1, s2, t1, t2) = hermite_weights(base, h)
        num = (1 + D * p1) * (1 + alpha * p2 - D * r2) - D * p2 * (alpha * p1 - D * r1)
        den = (1 - D * s1) * (1 - alpha * s2 + D * t2) - D * s2 * (alpha * s1 - D * t1)
        return float(len(ud) * log_det + np.sum(np.log(np.abs(num)) - np.log(np.abs(den))))
    _, dmu = law_at(s, params)
    dF = -op.normal_load / op.speed * dmu
    if scheme == "newmark":  # closed form
        a, b = h * c / (2 * m), h * h * k / (4 * m)
        g_plus = np.sum(h * phi ** 2 / (2 * m * (1 + a + b)))
        g_minus = np.sum(h * phi ** 2 / (2 * m * (1 - a + b)))
        return float(len(ud) * np.sum(np.log(np.abs((1 - a + b) / (1 + a + b))))
                     + np.sum(np.log(1 + g_minus * dF) - np.log(1 - g_plus * dF)))
    log_det, g_plus, g_minus = map_determinant_terms(base, h, scheme)
    return float(len(ud) * log_det + np.sum(np.log(np.abs(1 + g_minus * dF)) - np.log(np.abs(1 - g_plus * dF))))
