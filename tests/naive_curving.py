"""The slow reference of the bogie's quasi-static curving: eqs. (1)-(5) of
squeal_model/curving.py's description written in numpy, independently of the C core
(core/sq_bogie.c), which squeal_model.physics.curving evaluates."""
import numpy as np

GRAVITY = 9.81  # [m/s^2]


def _shape(x, route):
    """u(x) in [0, 1]: ramps 0 -> 1 over each transition (a step for length 0), k = u/R, h = u h_t."""
    def ramp(start, length):
        return np.clip((x - start) / length, 0.0, 1.0) if length > 0.0 else (x >= start).astype(float)
    u = ramp(route.tangent_length, route.transition_length)
    end = route.tangent_length + route.transition_length + route.curve_length
    return u - ramp(end, route.exit_transition_length) if route.has_exit else u


def angle_of_attack(k, bogie):
    """Leading and trailing angles of attack [rad] at curvature k [1/m], eqs. (1)-(3)."""
    a, b0, lam = bogie.semi_wheelbase, 0.5 * bogie.contact_distance, bogie.conicity
    y0, r0, kap = bogie.flangeway_clearance, bogie.wheel_radius, bogie.creep_ratio
    k = np.asarray(k, dtype=float)
    num = (kap * a * a + b0 * b0) * k - b0 * lam * y0 / r0
    den = a * (kap - b0 * lam / r0)
    s = np.clip(num / den, 0.0, y0 / a)
    return a * k + s, s - a * k


def longitudinal_creepage(k, bogie):
    """xi_outer of the leading axle, eq. (6): the axle's lateral shift y1 from the yaw balance in free
    curving (below the flange-contact curvature k_f), the clearance y0 above it."""
    a, b0, lam = bogie.semi_wheelbase, 0.5 * bogie.contact_distance, bogie.conicity
    y0, r0, kap = bogie.flangeway_clearance, bogie.wheel_radius, bogie.creep_ratio
    k = np.asarray(k, dtype=float)
    k_f = lam * b0 * y0 / (r0 * (b0 * b0 + kap * a * a)) if lam > 0 else 0.0
    y1 = np.where(k > k_f, y0, r0 * (b0 * b0 + kap * a * a) * k / (lam * b0) if lam > 0 else 0.0)
    return lam * y1 / r0 - b0 * k


def load_transfer(k, h, speed, bogie):
    """(Delta_N [N], a_nc [m/s^2]) at curvature k [1/m], cant h [m] and speed [m/s], eq. (4)."""
    cd = bogie.contact_distance
    a_nc = speed * speed * np.asarray(k, dtype=float) - GRAVITY * np.asarray(h, dtype=float) / cd
    m_share = 2.0 * bogie.static_wheel_load / GRAVITY
    return m_share * a_nc * bogie.cg_height / cd, a_nc


def naive_curving_outputs(x, speed, route, bogie) -> dict:
    """alpha, V_x, N_inner, N_outer, curvature, cant, lateral_acceleration, alpha_trailing, xi_inner, xi_outer at x."""
    x = np.asarray(x, dtype=float)
    u = _shape(x, route)
    k, h = u / route.radius, u * route.cant
    alpha, alpha_t = angle_of_attack(k, bogie)
    dn, a_nc = load_transfer(k, h, speed, bogie)
    n0 = bogie.static_wheel_load
    xi_o = longitudinal_creepage(k, bogie)
    return dict(alpha=alpha, V_x=np.full(np.shape(k), speed), N_inner=n0 - dn, N_outer=n0 + dn, curvature=k,
                cant=h, lateral_acceleration=a_nc, alpha_trailing=alpha_t, xi_inner=-xi_o, xi_outer=xi_o)
