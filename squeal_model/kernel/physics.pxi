# The law, the contact, the power balance, the bogie and the step coefficients: thin faces of the core.
# Included by squeal_model/_kernel.pyx (one extension module; the files only divide the text).

MAX_INTERNAL_STEPS = SQ_MAX_INTERNAL_STEPS   # internal steps one sq_wheel_step may take (sq_model.h)


def simd_path():
    """The mode loop's code path a set-up now picks: "avx2" or "portable" (sq_step.h)."""
    return sq_simd_name(sq_simd_choice()).decode()


def phi_functions(double m, double c, double k, double h):
    """(E (2, 2), h phi_j(A h) b for j = 1..4 (4, 2)) of one mode (sq_hermite.c); None for bad input."""
    import numpy as np
    cdef double E[4]
    cdef double out[4][2]
    if sq_phi_functions(m, c, k, h, E, out) != 0:
        return None
    return np.array([[E[0], E[1]], [E[2], E[3]]]), np.array([[out[j][0], out[j][1]] for j in range(4)])


def friction(double s, double kf, double mu0, double kappa, double lam):
    """(mu, dmu/ds) of the C implementation; kf = f22 / N [-]."""
    cdef double dmu = 0.0
    cdef double mu = sq_friction(s, kf, mu0, kappa, lam, &dmu)
    return mu, dmu


def friction_many(const double[::1] s, double kf, double mu0, double kappa, double lam, double[::1] mu,
                  double[::1] dmu):
    """mu[i], dmu[i] = the law at s[i] (the arrays of friction.friction_law); kf = f22 / N [-]."""
    cdef Py_ssize_t i, n = s.shape[0]
    if mu.shape[0] != n or dmu.shape[0] != n:
        raise ValueError("friction_many: arrays of different lengths")
    with nogil:
        for i in range(n):
            mu[i] = sq_friction(s[i], kf, mu0, kappa, lam, &dmu[i])


def friction_many2(const double[::1] s, double kf, double mu0, double kappa, double lam, double[::1] mu,
                   double[::1] dmu, double[::1] d2mu):
    """mu[i], dmu[i], d2mu[i] = the law and its first two derivatives in s at s[i] (sq_friction3,
    what the Hermite step's Newton solve evaluates); kf = f22 / N [-]."""
    cdef Py_ssize_t i, n = s.shape[0]
    if mu.shape[0] != n or dmu.shape[0] != n or d2mu.shape[0] != n:
        raise ValueError("friction_many2: arrays of different lengths")
    with nogil:
        for i in range(n):
            mu[i] = sq_friction3(s[i], kf, mu0, kappa, lam, &dmu[i], &d2mu[i])


def law_many(const double[::1] s, double kf, double mu0, double kappa, double lam, double xi, double ax, double by,
             double[::1] mu, double[::1] dmu, double[::1] d2mu):
    """mu[i], dmu[i], d2mu[i] of the step's law at s[i] (sq_law_d): the lateral law for xi = ax = by = 0,
    else the combined law at the held longitudinal creepage xi and ax = (f11 / N) xi, by = (f23 / N) phi."""
    cdef Py_ssize_t i, n = s.shape[0]
    cdef sq_creep_in ci
    cdef int sat
    ci.xi, ci.ax, ci.by = xi, ax, by
    ci.on = 1 if (xi != 0.0 or by != 0.0 or ax != 0.0) else 0
    if mu.shape[0] != n or dmu.shape[0] != n or d2mu.shape[0] != n:
        raise ValueError("law_many: arrays of different lengths")
    with nogil:
        for i in range(n):
            mu[i] = sq_law_d(s[i], kf, mu0, kappa, lam, &ci, &dmu[i], &d2mu[i], &sat, 1)


def static_point(const double[::1] phi, const double[::1] k, double f_st):
    """(Q_st, U_st) of the friction force f_st [N] (sq_static_point, the wheel model's)."""
    import numpy as np
    q = np.empty(phi.shape[0])
    cdef double[::1] qv = q
    cdef double u = sq_static_point(phi.shape[0], &phi[0], &k[0], f_st, &qv[0])
    return q, u


def static_equilibrium(const double[::1] phi, const double[::1] k, double alpha, double f22, double load, double mu0,
                       double kappa, double lam):
    """(Q_st, U_st [m], F_st [N], mu_st [-]) at angle of attack alpha [rad], creep stiffness f22 [N] and normal
    load [N] (sq_static_equilibrium, the wheel model's set-up)."""
    import numpy as np
    if phi.shape[0] != k.shape[0]:
        raise ValueError("phi and k must have the same length")
    q = np.empty(phi.shape[0])
    cdef double[::1] qv = q
    cdef double f_st = 0.0, mu_st = 0.0
    cdef double u = sq_static_equilibrium(phi.shape[0], &phi[0], &k[0], alpha, f22, load, mu0, kappa, lam, &qv[0],
                                          &f_st, &mu_st)
    return q, u, f_st, mu_st


def energy(const double[::1] m, const double[::1] k, const double[::1] Q, const double[::1] V,
           const double[::1] q_ref):
    """Mechanical energy relative to the quasi-static state [J] (sq_energy.h)."""
    return sq_energy(m.shape[0], &m[0], &k[0], &Q[0], &V[0], &q_ref[0])


def energy_floor(const double[::1] k, const double[::1] q_ref):
    return sq_energy_floor(k.shape[0], &k[0], &q_ref[0])


def energy_residual(double dE, double W, double D, double floor):
    return sq_energy_residual(dE, W, D, floor)


def status_text(int status):
    return sq_status_text(status).decode()


BOGIE_GRAVITY = SQ_BOGIE_GRAVITY
BOGIE_PARAMS = ("semi_wheelbase", "contact_distance", "wheel_radius", "conicity", "flangeway_clearance",
                "creep_ratio", "static_wheel_load", "cg_height", "tangent_length", "transition_length",
                "curve_length", "radius", "cant", "exit_transition_length", "exit_tangent_length")
BOGIE_OUTPUTS = ("alpha", "V_x", "N_inner", "N_outer", "curvature", "cant", "lateral_acceleration",
                 "alpha_trailing", "xi_inner", "xi_outer")


def bogie_eval(dict params, const double[::1] x, double speed, double[:, ::1] out):
    """sq_bogie_eval at every x: out[j, i] is output BOGIE_OUTPUTS[j] at x[i]. Returns the first
    non-zero status (1 bad parameters, 2 bad input), else 0."""
    cdef sq_bogie_params p
    p.semi_wheelbase = params["semi_wheelbase"]; p.contact_distance = params["contact_distance"]
    p.wheel_radius = params["wheel_radius"]; p.conicity = params["conicity"]
    p.flangeway_clearance = params["flangeway_clearance"]; p.creep_ratio = params["creep_ratio"]
    p.static_wheel_load = params["static_wheel_load"]; p.cg_height = params["cg_height"]
    p.tangent_length = params["tangent_length"]; p.transition_length = params["transition_length"]
    p.curve_length = params["curve_length"]; p.radius = params["radius"]; p.cant = params["cant"]
    p.exit_transition_length = params["exit_transition_length"]
    p.exit_tangent_length = params["exit_tangent_length"]
    cdef sq_bogie_outputs o
    cdef Py_ssize_t i, n = x.shape[0]
    cdef int st, first = 0
    if out.shape[0] != 10 or out.shape[1] != n:
        raise ValueError("bogie_eval: out must be (10, len(x))")
    with nogil:
        for i in range(n):
            st = sq_bogie_eval(&p, x[i], speed, &o)
            if st and not first:
                first = st
            out[0, i] = o.alpha; out[1, i] = o.v_x; out[2, i] = o.n_inner; out[3, i] = o.n_outer
            out[4, i] = o.curvature; out[5, i] = o.cant; out[6, i] = o.lateral_acceleration
            out[7, i] = o.alpha_trailing; out[8, i] = o.xi_inner; out[9, i] = o.xi_outer
    return first


def force(double w, double s0, double inv_v, double load, double f22, double mu0, double kappa, double lam):
    """(F [N], mu [-]) at contact velocity w [m/s] and the contact inputs."""
    cdef double mu = 0.0
    cdef double F = sq_force(w, s0, inv_v, load, f22, mu0, kappa, lam, &mu)
    return F, mu


def contact_inputs(double alpha, double speed, double load, double v_min, double f22_ref, double n_ref):
    """(s0, inv_v, N_eff, f22) of sq_contact_inputs."""
    cdef double s0, inv_v, n_eff, f22
    sq_contact_inputs(alpha, speed, load, v_min, f22_ref, n_ref, &s0, &inv_v, &n_eff, &f22)
    return s0, inv_v, n_eff, f22


def dot(const double[::1] a, const double[::1] b):
    """sum a_i b_i in the core's four fixed lanes."""
    return sq_dot(a.shape[0], &a[0], &b[0])


def coefficients(str scheme, const double[::1] m, const double[::1] c, const double[::1] k, const double[::1] phi, double h):
    """(coef (SQ_COEF_ROWS, n), Ga, Gb) of the scheme (sq_step.h); None when the inputs are bad."""
    import numpy as np
    n = m.shape[0]
    coef = np.zeros((SQ_COEF_ROWS, n))
    cdef double[:, ::1] cv = coef
    cdef double Ga = 0.0, Gb = 0.0
    if sq_coefficients(SCHEMES[scheme], n, &m[0], &c[0], &k[0], &phi[0], h, &cv[0, 0], &Ga, &Gb) != 0:
        return None
    return coef, Ga, Gb


def coefficients_at_phi(str scheme, const double[:, ::1] unit, const double[::1] phi):
    """(coef (12, n), Ga, Gb) at phi from the block ``unit`` of the scheme at phi = 1 (sq_step.h)."""
    import numpy as np
    n = phi.shape[0]
    if unit.shape[0] != SQ_COEF_ROWS or unit.shape[1] != n:
        raise ValueError(f"unit must be ({SQ_COEF_ROWS}, {n})")
    coef = np.zeros((SQ_COEF_ROWS, n))
    cdef double[:, ::1] cv = coef
    cdef double Ga = 0.0, Gb = 0.0
    sq_coefficients_at_phi(SCHEMES[scheme], n, &unit[0, 0], &phi[0], &cv[0, 0], &Ga, &Gb)
    return coef, Ga, Gb
