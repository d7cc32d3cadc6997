# cython: language_level=3
"""Private compiled kernel: the thin Cython holder of the C co-simulation core (``core/``).

It passes arrays and floats to the core and keeps references to the caller's float64
buffers; the validation happens in the library (``physics/``, ``fmu/cosim.py``), a run's set-up
in the core's wheel model. ``Wheel`` holds one instance of the co-simulation model
(``sq_wheel.h``), the same code every FMU runs, which ``simulate``, ``Stepper`` and ``cosim.py``
run on (with its library hooks: recording, balance, state setters, the loop as arrays);
``Kernel`` is the bare step loop (``sq_step.h``) on the caller's arrays, for the tests' reference.
"""
from libc.stdlib cimport malloc, free, calloc
from libc.string cimport memcpy, strncpy, strlen
from cpython.bytes cimport PyBytes_FromStringAndSize

cdef extern from "sq_var.h":
    ctypedef struct sq_var_info:
        const char *name
        int type
        int causality
        size_t offset
        double start
        const char *start_string
    ctypedef void (*sq_log_fn)(void *env, int level, const char *message)
    int SQ_STRING_CAPACITY

cdef extern from "sq_law.h":
    double sq_friction(double s, double kf, double mu0, double kappa, double lam, double *dmu) nogil
    double sq_friction3(double s, double kf, double mu0, double kappa, double lam, double *dmu, double *d2mu) nogil

cdef extern from "sq_energy.h":
    double sq_energy(int n, const double *m, const double *k, const double *Q, const double *V, const double *q_ref)
    double sq_energy_floor(int n, const double *k, const double *q_ref)
    double sq_energy_residual(double dE, double W, double D, double floor)
    const char *sq_status_text(int status)

cdef extern from "sq_bogie.h":
    ctypedef struct sq_bogie_params:
        double semi_wheelbase, contact_distance, wheel_radius, conicity, flangeway_clearance, creep_ratio
        double static_wheel_load, cg_height, tangent_length, transition_length, curve_length, radius, cant
        double exit_transition_length, exit_tangent_length
    ctypedef struct sq_bogie_outputs:
        double alpha, v_x, n_inner, n_outer, curvature, cant, lateral_acceleration, alpha_trailing
    int sq_bogie_eval(const sq_bogie_params *p, double x, double speed, sq_bogie_outputs *out) nogil
    double SQ_BOGIE_GRAVITY

cdef extern from "sq_step.h":
    int SC_LEN
    enum: SC_W, SC_F, SC_WPREV, SC_CV2, SC_U, SC_STEP, SC_STATUS, SC_RFILLED, SC_RSUM, SC_HIST
    int SQ_COEF_ROWS
    ctypedef struct sq_loop:
        int n
        const double *coef
        double Ga, Gb, h
        int scheme
        double mu0, kappa, lam
        double *Q
        double *V
        double *sc
        long long rec_every, rec_cap
        double *rec
        double *recm
        long long blk_len, ring_len
        double *ring
        int simd
        double *pk
    long long sq_pack_len(int n)
    void sq_loop_pack(sq_loop *L)
    int sq_simd_choice()
    const char *sq_simd_name(int simd)
    int sq_phi_functions(double m, double c, double k, double h, double E[4], double out[4][2])
    int sq_coefficients(int scheme, int n, const double *m, const double *c, const double *k,
                        const double *phi, double h, double *coef, double *Ga, double *Gb)
    void sq_coefficients_at_phi(int scheme, int n, const double *unit, const double *phi, double *coef,
                                double *Ga, double *Gb)
    void sq_loop_move_contact(sq_loop *L, double *coef, const double *unit, const double *phi, double s0,
                              double inv_v, double load, double f22)
    long long sq_advance(const sq_loop *L, long long nsteps, double s0, double inv_v, double load,
                         double f22, double fref) nogil
    double sq_force(double w, double s0, double inv_v, double load, double f22, double mu0,
                    double kappa, double lam, double *mu)
    double sq_dot(int n, const double *a, const double *b)

cdef extern from "sq_contact.h":
    int SQ_KALKER_MAX_G
    ctypedef struct sq_kalker:
        int ng[2]
        double g[2][32]
        double nu[3]
        double c22[2][32][3]
    int sq_creep_stiffness(const sq_kalker *t, double wheel_radius, double rail_radius,
                           double youngs_modulus, double poisson_ratio, double normal_load,
                           double *f22, double *a, double *b, double *c22)
    void sq_contact_inputs(double alpha, double speed, double load, double v_min, double f22_ref,
                           double n_ref, double *s0, double *inv_v, double *n_eff, double *f22)

cdef extern from "sq_base.h":
    int SQ_NAME_LEN
    ctypedef struct sq_base:
        int n
        int *number
        char (*name)[64]
        double *f
        double *zeta
        double *phi
        double *m
        int n_pos
        double *pos
        double *table
    int sq_base_from_csv_file(sq_base *b, const char *path, char *err, size_t errlen)
    int sq_base_from_csv_text(sq_base *b, const char *text, size_t len, const char *source, char *err, size_t errlen)
    int sq_base_set_table(sq_base *b, int n_pos, const double *pos, const double *table, char *err, size_t errlen)
    int sq_base_phi_at(const sq_base *b, double y, double *phi)
    int sq_base_check_position(const sq_base *b, double y, const char *name, char *msg, size_t len)
    int sq_base_from_arrays(sq_base *b, int n, const int *number, const char *const *names, const double *f,
                            const double *zeta, const double *m, const double *phi, char *err, size_t errlen)
    void sq_base_free(sq_base *b)
    double sq_static_point(int n, const double *phi, const double *k, double f_st, double *q_st)
    double sq_static_equilibrium(int n, const double *phi, const double *k, double alpha, double f22, double load,
                                 double mu0, double kappa, double lam, double *q_st, double *f_st, double *mu_st)
    int sq_initial_state(const sq_base *b, int kind, double epsilon, double ud0, const double *q_st,
                         const int *sel, int nsel, double *q0, double *v0, char *err, size_t errlen)

cdef extern from "sq_fft.h":
    ctypedef struct sq_fft:
        int n
    int sq_fft_init(sq_fft *p, int n)
    void sq_fft_free(sq_fft *p)
    void sq_fft_power(const sq_fft *p, const double *x, double *out)
    void sq_fft_power_windowed(const sq_fft *p, const double *x, double mean, const double *w, double *out)

cdef extern from "sq_detmath.h":
    void sq_cos_sin_2pi(long long k, long long n, double *c, double *s)
    double sq_log(double x)
    double sq_log10(double x)

cdef extern from "sq_monitor.h":
    ctypedef struct sq_radiation_params:
        double rho0, c0, wheel_mass, radius, area
        int band_x_lo, band_x_hi
    int SQ_RADIATION_BAND_X_LO, SQ_RADIATION_BAND_X_HI
    int sq_radiation_weights(int nm, const char *const *names, const double *freq_hz, const double *zeta,
                             const double *mass, const double *phi, const sq_radiation_params *rp, int n, double fs,
                             double *wz, double *wa)
    double sq_peak_frequency(const double *power, int nl, double df, double f_min)
    double sq_a_weighting_db(double f) nogil
    double sq_radiation_efficiency(int kind, int nd, double f, double c0, double radius) nogil
    double sq_radiation_surface_share(int kind, double mass, double phi, double wheel_mass)
    double sq_radiation_share(int nm, const int *kind, const int *nd, const double *g, const double *freq_hz,
                              const double *zeta, const double *mass, const double *phi,
                              const sq_radiation_params *rp, double f, double *num) nogil
    void sq_mode_family(const char *name, int *kind, int *nd)

cdef extern from "sq_wheel.h":
    ctypedef struct sq_case:
        const char *name
        int kind
        double epsilon
        const char *modes
    ctypedef struct sq_wheel_data:
        int n_modes
        const int *number
        const char *const *names
        const double *f
        const double *zeta
        const double *m
        const double *phi
        const sq_kalker *kalker
        int n_cases
        const sq_case *cases
        const char *base_label
        int n_pos
        const double *pos
        const double *table
    ctypedef struct sq_wheel:
        pass
    sq_wheel *sq_wheel_new(const sq_wheel_data *data, sq_log_fn log, void *env)
    void sq_wheel_free(sq_wheel *w)
    void *sq_wheel_vars_of(sq_wheel *w)
    void sq_wheel_prepare_get(sq_wheel *w, int vr)
    void sq_wheel_reset(sq_wheel *w)
    int sq_wheel_init(sq_wheel *w, double start_time)
    int sq_wheel_step(sq_wheel *w, double t, double h) nogil
    size_t sq_wheel_state_size(sq_wheel *w)
    int sq_wheel_serialize(sq_wheel *w, unsigned char *buf, size_t size)
    int sq_wheel_deserialize(sq_wheel *w, const unsigned char *buf, size_t size)
    const char *sq_wheel_last_error(const sq_wheel *w)
    double sq_wheel_time(const sq_wheel *w)
    int sq_wheel_n_modes(const sq_wheel *w)
    int sq_wheel_window(const sq_wheel *w, double *out, int cap)
    const double *sq_wheel_scalars(const sq_wheel *w)
    const double *sq_wheel_modal_state(const sq_wheel *w, int which)
    double sq_wheel_static_displacement(const sq_wheel *w)
    int sq_wheel_set_recording(sq_wheel *w, long long every, long long cap, double *rec, double *recm)
    void sq_wheel_balance(const sq_wheel *w, double *energy, double *energy0, double *round_off, double *f_ref)
    int sq_wheel_set_modal_state(sq_wheel *w, const double *Q, const double *V)
    int sq_wheel_set_loop_state(sq_wheel *w, const double *Q, const double *V, const double *sc)
    int sq_wheel_move_contact(sq_wheel *w, double y)
    ctypedef struct sq_wheel_loop_view:
        int n
        double *Q
        double *V
        double *q_ref
        double *sc
        double *coef
        double Ga, Gb, f22_ref, n_ref, v_min
        int simd
    int sq_wheel_loop(sq_wheel *w, sq_wheel_loop_view *out)

cdef extern from "sq_model.h":
    long long SQ_MAX_INTERNAL_STEPS

cdef extern from "sq_wheel_vars.h":
    int SQ_WHEEL_N_VARS
    const sq_var_info SQ_WHEEL_VARS[]

SCALARS = ("w", "F", "w_prev", "cv2", "work_trap", "diss_trap", "work_cons", "diss_cons",
           "step", "rec_idx", "blk_count", "blk_sum", "blk_sumsq", "ring_pos", "ring_filled",
           "status", "newton_iterations", "max_iterations", "fail_step", "u", "ring_ms_sum", "F_prev", "F_prev2",
           "F_dot", "hist")
N_SCALARS = SC_LEN
assert len(SCALARS) == SC_LEN, "SCALARS must name every slot of sq_step.h"
COEF_ROWS = SQ_COEF_ROWS
SCHEMES = {"newmark": 0, "exponential": 1, "hermite": 2}
IC_KINDS = {"quasi_static": 0, "velocity": 1, "displacement": 2, "modal": 3}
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
                 "alpha_trailing")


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
    if out.shape[0] != 8 or out.shape[1] != n:
        raise ValueError("bogie_eval: out must be (8, len(x))")
    with nogil:
        for i in range(n):
            st = sq_bogie_eval(&p, x[i], speed, &o)
            if st and not first:
                first = st
            out[0, i] = o.alpha; out[1, i] = o.v_x; out[2, i] = o.n_inner; out[3, i] = o.n_outer
            out[4, i] = o.curvature; out[5, i] = o.cant; out[6, i] = o.lateral_acceleration
            out[7, i] = o.alpha_trailing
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


# -- the modal base: the CSV reader, the checks, the phi table (sq_base.h) ---------------------

cdef object _copy(const double *p, size_t n):
    import numpy as np
    out = np.empty(n)
    cdef double[::1] o = out
    if n:
        memcpy(&o[0], p, n * sizeof(double))
    return out


cdef dict _base_dict(sq_base *b):
    import numpy as np
    cdef int n = b.n, i, npos = b.n_pos
    d = {"numbers": np.array([b.number[i] for i in range(n)], dtype=int),
         "names": [(<bytes>b.name[i]).decode("utf-8", "replace") for i in range(n)],
         "frequency_hz": _copy(b.f, n), "damping_ratio": _copy(b.zeta, n), "modal_mass": _copy(b.m, n),
         "phi": _copy(b.phi, n), "phi_table_positions": None, "phi_table": None}
    if npos >= 2:
        d["phi_table_positions"] = _copy(b.pos, npos)
        d["phi_table"] = _copy(b.table, <size_t>n * npos).reshape(n, npos)
    return d


def _problems(char *err):
    return [ln for ln in err.decode("utf-8", "replace").split("\n") if ln]


def base_from_csv_file(str path):
    """The base of a CSV file as a dict of arrays (sq_base_csv.c); raises ValueError(problems)."""
    cdef sq_base b
    cdef char *err = <char *>calloc(16384, 1)
    enc = path.encode("utf-8", "surrogateescape")
    try:
        if sq_base_from_csv_file(&b, enc, err, 16384) != 0:
            raise ValueError(_problems(err))
        d = _base_dict(&b)
        sq_base_free(&b)
        return d
    finally:
        free(err)


def base_from_csv_text(str text, str source):
    """The base of CSV text (sq_base_csv.c); raises ValueError(problems)."""
    cdef sq_base b
    cdef char *err = <char *>calloc(16384, 1)
    data = text.encode("utf-8", "surrogateescape")
    src = source.encode("utf-8", "surrogateescape")
    try:
        if sq_base_from_csv_text(&b, data, len(data), src, err, 16384) != 0:
            raise ValueError(_problems(err))
        d = _base_dict(&b)
        sq_base_free(&b)
        return d
    finally:
        free(err)


cdef int _base_from(sq_base *b, numbers, names, f, zeta, m, phi, pos, table, char *err, size_t errlen) except -2:
    """sq_base_from_arrays (+ sq_base_set_table); 0 or -1 with the problems in err."""
    import numpy as np
    cdef int n = len(numbers), i
    nums = np.array(numbers, dtype=np.intc)
    arrs = [np.array(a, dtype=float) for a in (f, zeta, m, phi)]
    enc = [str(s).encode("utf-8", "replace")[:63] for s in names]
    cdef const char **cn = <const char **>malloc(sizeof(char *) * max(n, 1))
    cdef int[::1] nv
    cdef double[::1] fv, zv, mv, pv, posv, tabv
    cdef int rc
    try:
        for i in range(n):
            cn[i] = enc[i]
        if n == 0:
            return sq_base_from_arrays(b, 0, NULL, NULL, NULL, NULL, NULL, NULL, err, errlen)
        nv, fv, zv, mv, pv = nums, arrs[0], arrs[1], arrs[2], arrs[3]
        rc = sq_base_from_arrays(b, n, &nv[0], cn, &fv[0], &zv[0], &mv[0], &pv[0], err, errlen)
        if rc == 0 and pos is not None:
            posv = np.array(pos, dtype=float)
            tabv = np.array(table, dtype=float).ravel()
            rc = sq_base_set_table(b, posv.shape[0], &posv[0], &tabv[0], err, errlen)
            if rc != 0:
                sq_base_free(b)
        return rc
    finally:
        free(cn)


def base_problems(numbers, names, f, zeta, m, phi, pos=None, table=None):
    """Every problem of a base given as arrays (the core's checks, sq_base.h); [] when valid."""
    cdef sq_base b
    cdef char *err = <char *>calloc(16384, 1)
    try:
        if _base_from(&b, numbers, names, f, zeta, m, phi, pos, table, err, 16384) != 0:
            return _problems(err)
        sq_base_free(&b)
        return []
    finally:
        free(err)


def phi_at(const double[::1] pos, const double[:, ::1] table, double y, str name="contact_position"):
    """phi (n,) at contact position y [m] of the table (sq_base_phi_at); raises ValueError naming
    ``name``, y and the range when y is outside."""
    import numpy as np
    cdef sq_base b
    cdef int n = table.shape[0]
    cdef char msg[1024]
    out = np.zeros(n)
    cdef double[::1] o = out
    b.n = n
    b.n_pos = pos.shape[0]
    b.pos = <double *>&pos[0]
    b.table = <double *>&table[0, 0]
    b.phi = NULL
    if pos.shape[0] < 2 or table.shape[1] != pos.shape[0]:
        raise ValueError("the phi table needs at least two positions and one column per position")
    enc = name.encode()
    if not sq_base_check_position(&b, y, enc, msg, 1024):
        raise ValueError(msg.decode("utf-8", "replace"))
    sq_base_phi_at(&b, y, &o[0])
    return out


cdef sq_kalker _kalker_struct(table):
    """table: {case index: (g array, nus (3,), c22 (ng, 3))}."""
    cdef sq_kalker t
    cdef int cs, i, j
    for cs in range(2):
        gs, nus, c22 = table[cs]
        t.ng[cs] = len(gs)
        for i in range(len(gs)):
            t.g[cs][i] = gs[i]
            for j in range(3):
                t.c22[cs][i][j] = c22[i][j]
        for j in range(3):
            t.nu[j] = nus[j]
    return t


def creep_stiffness(table, double wheel_radius, double rail_radius, double youngs_modulus,
                    double poisson_ratio, double normal_load):
    """(f22 [N], a [m], b [m], C22 [-]) of the C core; None for bad input."""
    cdef sq_kalker t = _kalker_struct(table)
    cdef double f22, a, b, c22
    if sq_creep_stiffness(&t, wheel_radius, rail_radius, youngs_modulus, poisson_ratio, normal_load,
                          &f22, &a, &b, &c22) != 0:
        return None
    return f22, a, b, c22


def initial_state(str kind, double epsilon, double ud0, const double[::1] phi, const double[::1] m, const double[::1] q_st,
                  sel):
    """(q0, v0) of sq_initial_state; raises ValueError with the core's message."""
    import numpy as np
    cdef int n = phi.shape[0]
    cdef sq_base b
    cdef char err[1024]
    err[0] = 0
    cdef int *numbers = <int *>malloc(sizeof(int) * n)
    cdef int *isel = <int *>malloc(sizeof(int) * (len(sel) + 1))
    ones = np.ones(n)
    cdef double[::1] f = ones
    cdef double[::1] z = np.zeros(n)
    q0, v0 = np.zeros(n), np.zeros(n)
    cdef double[::1] qv = q0, vv = v0
    cdef int rc, i
    try:
        for i in range(n):
            numbers[i] = i + 1
        for i in range(len(sel)):
            isel[i] = sel[i]
        if sq_base_from_arrays(&b, n, numbers, NULL, &f[0], &z[0], &m[0], &phi[0], err, 1024) != 0:
            raise ValueError(err.decode("utf-8", "replace"))
        rc = sq_initial_state(&b, IC_KINDS[kind], epsilon, ud0, &q_st[0], isel, len(sel), &qv[0], &vv[0],
                              err, 1024)
        sq_base_free(&b)
        if rc != 0:
            raise ValueError(err.decode("utf-8", "replace"))
    finally:
        free(numbers)
        free(isel)
    return q0, v0


def cos_sin_2pi(long long k, long long n):
    """(cos, sin) of 2 pi k / n [-] as the core's FFT and Hann window take them (sq_cos_sin_2pi)."""
    if n < 1:
        raise ValueError(f"n = {n}; allowed: n >= 1")
    cdef double c = 0.0, s = 0.0
    sq_cos_sin_2pi(k, n, &c, &s)
    return c, s


def log(double x):
    """ln x [-] as the core's monitor takes it (sq_log: the same bits on every platform)."""
    return sq_log(x)


def log10(double x):
    """log10 x [-] as the core's monitor takes it (sq_log10)."""
    return sq_log10(x)


def power_spectrum(const double[::1] x, mean=None, const double[::1] window=None):
    """|X_k|^2, k = 0..n/2, of the core's FFT (sq_fft.h) of x, or with ``mean`` and ``window`` of
    (x - mean) * window formed inside the transform (sq_fft_power_windowed)."""
    import numpy as np
    cdef int n = x.shape[0]
    if window is not None and window.shape[0] != n:
        raise ValueError(f"window has {window.shape[0]} samples, x {n}")
    out = np.zeros(n // 2 + 1)
    cdef double[::1] o = out
    cdef sq_fft p
    if sq_fft_init(&p, n) != 0:
        raise MemoryError
    if window is None:
        sq_fft_power(&p, &x[0], &o[0])
    else:
        sq_fft_power_windowed(&p, &x[0], float(mean or 0.0), &window[0], &o[0])
    sq_fft_free(&p)
    return out


def peak_frequency(const double[::1] power, double df, double f_min=50.0):
    return sq_peak_frequency(&power[0], power.shape[0], df, f_min)


RADIATION_BANDS_X = (SQ_RADIATION_BAND_X_LO, SQ_RADIATION_BAND_X_HI)


cdef sq_radiation_params _rp(tuple constants):
    """(rho0 [kg/m^3], c0 [m/s], M_w [kg], a [m], S [m^2], band x_lo, band x_hi) -> the C struct."""
    cdef sq_radiation_params rp
    rp.rho0, rp.c0, rp.wheel_mass, rp.radius, rp.area = constants[0], constants[1], constants[2], constants[3], \
        constants[4]
    rp.band_x_lo, rp.band_x_hi = constants[5], constants[6]
    return rp


def radiation_weights(names, const double[::1] f, const double[::1] zeta, const double[::1] m, const double[::1] phi,
                      int n, double fs, tuple constants):
    """(wz, wa) line weights of the monitor's sound power (sq_monitor.h); constants as in _rp."""
    import numpy as np
    cdef int nm = f.shape[0]
    enc = [s.encode() for s in names]
    cdef const char **cn = <const char **>malloc(sizeof(char *) * nm)
    wz, wa = np.zeros(n // 2 + 1), np.zeros(n // 2 + 1)
    cdef double[::1] a = wz, b = wa
    cdef sq_radiation_params rp = _rp(constants)
    for i in range(nm):
        cn[i] = enc[i]
    rc = sq_radiation_weights(nm, cn, &f[0], &zeta[0], &m[0], &phi[0], &rp, n, fs, &a[0], &b[0])
    free(cn)
    if rc != 0:
        raise ValueError("bad radiation weights input")
    return wz, wa


def mode_family(str name):
    """(kind 0 axial, 1 radial, 2 circumferential, 3 rigid; nodal diameters) of a mode name."""
    cdef int kind = 0, nd = 0
    enc = name.encode()
    sq_mode_family(enc, &kind, &nd)
    return kind, nd


def a_weighting_db(const double[::1] f, double[::1] out):
    cdef Py_ssize_t i
    with nogil:
        for i in range(f.shape[0]):
            out[i] = sq_a_weighting_db(f[i])


def radiation_efficiency(const double[::1] f, int kind, int nd, double c0, double radius, double[::1] out):
    cdef Py_ssize_t i
    with nogil:
        for i in range(f.shape[0]):
            out[i] = sq_radiation_efficiency(kind, nd, f[i], c0, radius)


def surface_share(int kind, double mass, double phi, double wheel_mass):
    return sq_radiation_surface_share(kind, mass, phi, wheel_mass)


def radiation_share(const int[::1] kind, const int[::1] nd, const double[::1] g, const double[::1] fr,
                    const double[::1] zeta, const double[::1] m, const double[::1] phi, tuple constants,
                    const double[::1] f, double[:, ::1] num, double[::1] y2):
    """num[k, i] = sigma_i g_i |H_i|^2 and y2[k] = |Y|^2 at the frequencies f[k] (sq_radiation_share)."""
    cdef sq_radiation_params rp = _rp(constants)
    cdef Py_ssize_t k
    cdef int nm = fr.shape[0]
    with nogil:
        for k in range(f.shape[0]):
            y2[k] = sq_radiation_share(nm, &kind[0], &nd[0], &g[0], &fr[0], &zeta[0], &m[0], &phi[0], &rp, f[k],
                                       &num[k, 0])


cdef class Kernel:
    """The bare step loop on the caller's arrays: coef (SQ_COEF_ROWS, n), Q, V (n), sc (SC_LEN);
    the caller sets the loop scalars of its start state (tests/reference_simulate.py, the slow
    reference of a run's set-up; the library runs on ``Wheel``)."""
    cdef sq_loop L
    cdef object _keep

    def __init__(self, double[:, ::1] coef, double[::1] Q, double[::1] V, double[::1] sc,
                 double Ga, double Gb, double h, str scheme, double mu0, double kappa, double lam):
        if coef.shape[0] != SQ_COEF_ROWS or coef.shape[1] != Q.shape[0] or V.shape[0] != Q.shape[0]:
            raise ValueError(f"coef must be ({SQ_COEF_ROWS}, n) and Q, V of length n")
        if sc.shape[0] != SC_LEN:
            raise ValueError(f"sc must have {SC_LEN} entries")
        import numpy as np
        pk = np.zeros(sq_pack_len(Q.shape[0]))   # the Hermite loop's blocks of coef (sq_step.h)
        cdef double[::1] pkv = pk
        self._keep = [coef, Q, V, sc, None, None, None, pk]
        self.L.n = Q.shape[0]
        self.L.coef = &coef[0, 0]
        self.L.Q = &Q[0]
        self.L.V = &V[0]
        self.L.sc = &sc[0]
        self.L.Ga, self.L.Gb, self.L.h = Ga, Gb, h
        self.L.scheme = SCHEMES[scheme]
        self.L.mu0, self.L.kappa, self.L.lam = mu0, kappa, lam
        self.L.rec_every = 0
        self.L.rec_cap = 0
        self.L.rec = NULL
        self.L.recm = NULL
        self.L.blk_len = 0
        self.L.ring_len = 0
        self.L.ring = NULL
        self.L.simd = sq_simd_choice()   # read at set-up (SQUEAL_SIMD=portable forces the portable path)
        self.L.pk = &pkv[0]
        sq_loop_pack(&self.L)

    def set_recording(self, long long rec_every, double[:, ::1] rec, double[:, ::1] recm=None):
        """Record (u, w, F) every ``rec_every`` steps into rec (3, cap); modal velocities into recm."""
        self.L.rec_every = rec_every
        self.L.rec_cap = rec.shape[1]
        self.L.rec = &rec[0, 0]
        self._keep[4] = rec
        if recm is not None:
            if recm.shape[0] != rec.shape[1] or recm.shape[1] != self.L.n:
                raise ValueError("recm must be (cap, n)")
            self.L.recm = &recm[0, 0]
            self._keep[5] = recm
        else:
            self.L.recm = NULL

    @property
    def simd(self):
        """The code path of this kernel's mode loop: "avx2" or "portable"."""
        return sq_simd_name(self.L.simd).decode()

    def move_contact(self, const double[:, ::1] unit, const double[::1] phi, double s0, double inv_v, double load,
                     double f22):
        """The contact point moved to where the mode shapes are phi (sq_loop_move_contact): the
        coefficients (the array given at construction, updated in place), Ga, Gb, w, u and F."""
        cdef double[:, ::1] coef = self._keep[0]
        if unit.shape[0] != SQ_COEF_ROWS or unit.shape[1] != self.L.n or phi.shape[0] != self.L.n:
            raise ValueError("unit must be (12, n) and phi (n,)")
        sq_loop_move_contact(&self.L, &coef[0, 0], &unit[0, 0], &phi[0], s0, inv_v, load, f22)

    @property
    def gains(self):
        """(Ga, Gb) of the loop now."""
        return self.L.Ga, self.L.Gb

    def advance(self, long long nsteps, double s0, double inv_v, double load, double f22, double fref):
        """Advance ``nsteps`` steps at constant inputs; returns the number of steps done."""
        cdef long long done
        with nogil:
            done = sq_advance(&self.L, nsteps, s0, inv_v, load, f22, fref)
        return done


# -- the co-simulation model ----------------------------------------------------------------

cdef void _log_cb(void *env, int level, const char *message) noexcept with gil:
    try:
        (<object>env).append((level, message.decode("utf-8", "replace")))
    except BaseException:
        pass


cdef class _View:
    """A float64 buffer over memory of a Wheel (its loop's arrays), keeping the Wheel alive while
    any array made from it lives (numpy.asarray(view) is writable and shares the memory)."""
    cdef object owner
    cdef double *ptr
    cdef Py_ssize_t shape[2]
    cdef Py_ssize_t strides[2]
    cdef int ndim

    def __getbuffer__(self, Py_buffer *buf, int flags):
        buf.buf = <void *>self.ptr
        buf.obj = self
        buf.len = self.shape[0] * (self.shape[1] if self.ndim == 2 else 1) * sizeof(double)
        buf.readonly = 0
        buf.itemsize = sizeof(double)
        buf.format = "d"
        buf.ndim = self.ndim
        buf.shape = self.shape
        buf.strides = self.strides
        buf.suboffsets = NULL
        buf.internal = NULL

    def __releasebuffer__(self, Py_buffer *buf):
        pass


cdef object _view(object owner, double *ptr, Py_ssize_t rows, Py_ssize_t cols=-1):
    import numpy as np
    cdef _View v = _View.__new__(_View)
    v.owner, v.ptr = owner, ptr
    if cols < 0:
        v.ndim, v.shape[0], v.strides[0] = 1, rows, sizeof(double)
    else:
        v.ndim, v.shape[0], v.shape[1] = 2, rows, cols
        v.strides[0], v.strides[1] = cols * sizeof(double), sizeof(double)
    return np.asarray(v)


cdef struct wheel_owned:
    sq_wheel_data data
    sq_kalker kalker


def variable_table():
    """(name, type, causality) of every variable of the compiled table, in value-reference order."""
    return [(SQ_WHEEL_VARS[i].name.decode(), SQ_WHEEL_VARS[i].type, SQ_WHEEL_VARS[i].causality)
            for i in range(SQ_WHEEL_N_VARS)]


cdef class Wheel:
    """One instance of the C co-simulation model (sq_wheel.h) on data passed from Python:
    the built-in base (numbers, names, f, zeta, m, phi), Kalker's table and the Table 3 cases
    [(name, kind, epsilon, 'mode,mode')]. ``messages``: (level, text) logged by the core."""
    cdef sq_wheel *w
    cdef wheel_owned *own
    cdef object _keep
    cdef object _rec
    cdef bint _pinned
    cdef public list messages
    cdef dict _vr

    def __cinit__(self):
        self.w = NULL
        self.own = NULL

    def __init__(self, numbers, names, f, zeta, m, phi, kalker_table, cases, str label="built-in base",
                 pos=None, table=None):
        import numpy as np
        self.messages = []
        nums = np.array(numbers, dtype=np.intc)
        arrays = [np.array(a, dtype=float) for a in (f, zeta, m, phi)]
        enc_names = [s.encode() for s in names]
        enc_cases = [(c[0].encode(), int(c[1]), float(c[2]), c[3].encode()) for c in cases]
        cdef int n = len(nums), nc = len(enc_cases), i
        self.own = <wheel_owned *>calloc(1, sizeof(wheel_owned))
        cdef const char **cn = <const char **>malloc(sizeof(char *) * n)
        cdef sq_case *cc = <sq_case *>malloc(sizeof(sq_case) * (nc + 1))
        for i in range(n):
            cn[i] = enc_names[i]
        for i in range(nc):
            cc[i].name = enc_cases[i][0]
            cc[i].kind = enc_cases[i][1]
            cc[i].epsilon = enc_cases[i][2]
            cc[i].modes = enc_cases[i][3]
        self.own.kalker = _kalker_struct(kalker_table)
        cdef int[::1] nv = nums
        cdef double[::1] fv = arrays[0], zv = arrays[1], mv = arrays[2], pv = arrays[3]
        self.own.data.n_modes = n
        self.own.data.number = &nv[0]
        self.own.data.names = cn
        self.own.data.f = &fv[0]
        self.own.data.zeta = &zv[0]
        self.own.data.m = &mv[0]
        self.own.data.phi = &pv[0]
        self.own.data.kalker = &self.own.kalker
        self.own.data.n_cases = nc
        self.own.data.cases = cc
        self.own.data.base_label = "built-in base"
        cdef double[::1] posv, tabv
        self.own.data.n_pos = 0
        self.own.data.pos = NULL
        self.own.data.table = NULL
        tab_arrays = None
        if pos is not None:
            tab_arrays = (np.array(pos, dtype=float), np.array(table, dtype=float).ravel())
            posv, tabv = tab_arrays
            self.own.data.n_pos = posv.shape[0]
            self.own.data.pos = &posv[0]
            self.own.data.table = &tabv[0]
        self._keep = (nums, arrays, enc_names, enc_cases, tab_arrays)
        self.w = sq_wheel_new(&self.own.data, _log_cb, <void *>self.messages)
        if self.w == NULL:
            raise MemoryError
        self._vr = {SQ_WHEEL_VARS[i].name.decode(): i for i in range(SQ_WHEEL_N_VARS)}

    def __dealloc__(self):
        if self.w != NULL:
            sq_wheel_free(self.w)
        if self.own != NULL:
            free(<void *>self.own.data.names)
            free(<void *>self.own.data.cases)
            free(self.own)

    cdef char *_addr(self, str name) except NULL:
        i = self._vr[name]
        return <char *>sq_wheel_vars_of(self.w) + SQ_WHEEL_VARS[i].offset

    def get(self, str name):
        i = self._vr[name]
        sq_wheel_prepare_get(self.w, i)   # an output the core evaluates on demand (the monitor's spectrum)
        cdef char *p = self._addr(name)
        t = SQ_WHEEL_VARS[i].type
        if t == 0:
            return (<double *>p)[0]
        if t == 1:
            return bool((<int *>p)[0])
        return p.decode("utf-8", "replace")

    def set(self, str name, value):
        i = self._vr[name]
        cdef char *p = self._addr(name)
        t = SQ_WHEEL_VARS[i].type
        if t == 0:
            (<double *>p)[0] = float(value)
        elif t == 1:
            (<int *>p)[0] = 1 if value else 0
        else:
            b = str(value).encode("utf-8")
            if len(b) >= SQ_STRING_CAPACITY:
                raise ValueError(f"{name} is {len(b)} bytes long; at most {SQ_STRING_CAPACITY - 1} allowed")
            memcpy(p, <char *>b, len(b))
            p[len(b)] = 0

    def set_inputs(self, double alpha, double speed, double load):
        cdef double *p = <double *>sq_wheel_vars_of(self.w)
        p[0] = alpha
        p[1] = speed
        p[2] = load

    def _unpinned(self):
        if self._pinned:   # loop() handed out views of the run's memory, which a new set-up frees
            raise RuntimeError("this model's loop arrays are in use (loop()); set up a new Wheel instead")

    def reset(self):
        self._unpinned()
        sq_wheel_reset(self.w)

    def init(self, double start_time=0.0):
        self._unpinned()
        return sq_wheel_init(self.w, start_time)

    def step(self, double t, double h):
        """One communication step [t, t + h] (sq_wheel_step), without the GIL (messages take it);
        returns the core's status (0 ok)."""
        cdef int rc
        with nogil:
            rc = sq_wheel_step(self.w, t, h)
        return rc

    def state(self):
        cdef size_t n = sq_wheel_state_size(self.w)
        if n == 0:
            return None
        buf = bytearray(n)
        cdef unsigned char[::1] b = buf
        if sq_wheel_serialize(self.w, &b[0], n) != 0:
            return None
        return bytes(buf)

    def restore(self, const unsigned char[::1] data):
        cdef size_t n = data.shape[0]
        return sq_wheel_deserialize(self.w, &data[0] if n else NULL, n)

    @property
    def last_error(self):
        return sq_wheel_last_error(self.w).decode("utf-8", "replace")

    @property
    def time(self):
        return sq_wheel_time(self.w)

    @property
    def n_modes(self):
        return sq_wheel_n_modes(self.w)

    @property
    def static_displacement(self):
        return sq_wheel_static_displacement(self.w)

    def set_recording(self, long long every, double[:, ::1] rec, double[:, ::1] recm=None):
        """Record (u, w, F) every ``every`` internal steps into rec (3, cap) and the modal velocities
        into recm (cap, n) from now on (sq_wheel_set_recording; after init). The arrays are kept
        referenced here while the model records."""
        if rec.shape[0] != 3:
            raise ValueError("rec must be (3, cap)")
        cdef long long cap = rec.shape[1]
        cdef double *pm = NULL
        if recm is not None:
            if recm.shape[0] != cap or recm.shape[1] != sq_wheel_n_modes(self.w):
                raise ValueError("recm must be (cap, n_modes)")
            pm = &recm[0, 0] if cap else NULL
        if sq_wheel_set_recording(self.w, every, cap, &rec[0, 0] if cap else NULL, pm) != 0:
            raise ValueError(self.last_error)
        self._rec = (rec, recm)

    def set_modal_state(self, const double[::1] Q, const double[::1] V):
        """Replace the modal state by Q, V (absolute) between steps (sq_wheel_set_modal_state: the
        loop scalars follow, the power balance restarts)."""
        cdef int n = sq_wheel_n_modes(self.w)
        if Q.shape[0] != n or V.shape[0] != n or n == 0:
            raise ValueError(f"Q and V must have n_modes = {n} entries (after init)")
        if sq_wheel_set_modal_state(self.w, &Q[0], &V[0]) != 0:
            raise ValueError(self.last_error)

    def set_loop_state(self, const double[::1] Q, const double[::1] V, const double[::1] sc):
        """Restore a loop state (Q, V, the SC_LEN loop scalars) between steps
        (sq_wheel_set_loop_state: the force is re-evaluated at the next step's inputs)."""
        cdef int n = sq_wheel_n_modes(self.w)
        if Q.shape[0] != n or V.shape[0] != n or sc.shape[0] != SC_LEN or n == 0:
            raise ValueError(f"Q and V must have n_modes = {n} entries and sc {SC_LEN} (after init)")
        if sq_wheel_set_loop_state(self.w, &Q[0], &V[0], &sc[0]) != 0:
            raise ValueError(self.last_error)

    def move_contact(self, double y):
        """Move the contact point to y [m] now (sq_wheel_move_contact); ValueError naming the range."""
        if sq_wheel_move_contact(self.w, y) != 0:
            raise ValueError(self.last_error)

    def loop(self):
        """The loop as a dict: writable views Q, V, q_ref (n), sc (SC_LEN), coef (SQ_COEF_ROWS, n) of
        the model's memory (they keep it alive; init and reset are refused from now on), and Ga, Gb,
        f22_ref [N], n_ref [N], v_min [m/s], simd ("avx2" or "portable") now (sq_wheel_loop)."""
        cdef sq_wheel_loop_view lv
        if sq_wheel_loop(self.w, &lv) != 0:
            raise ValueError(self.last_error)
        self._pinned = True
        return {"Q": _view(self, lv.Q, lv.n), "V": _view(self, lv.V, lv.n), "q_ref": _view(self, lv.q_ref, lv.n),
                "sc": _view(self, lv.sc, SC_LEN), "coef": _view(self, lv.coef, SQ_COEF_ROWS, lv.n),
                "Ga": lv.Ga, "Gb": lv.Gb, "f22_ref": lv.f22_ref, "n_ref": lv.n_ref, "v_min": lv.v_min,
                "simd": sq_simd_name(lv.simd).decode()}

    def balance(self):
        """(E [J], E0 [J], round-off floor [J], F_ref [N]) of the power balance now (sq_wheel_balance)."""
        cdef double e = 0.0, e0 = 0.0, floor = 0.0, f_ref = 0.0
        sq_wheel_balance(self.w, &e, &e0, &floor, &f_ref)
        return e, e0, floor, f_ref

    def scalars(self):
        import numpy as np
        cdef const double *s = sq_wheel_scalars(self.w)
        return np.array([s[i] for i in range(SC_LEN)])

    def modal_state(self):
        """(Q, V) copies [modal coordinates, modal velocities]."""
        import numpy as np
        cdef int n = sq_wheel_n_modes(self.w), i
        cdef const double *q = sq_wheel_modal_state(self.w, 0)
        cdef const double *v = sq_wheel_modal_state(self.w, 1)
        return np.array([q[i] for i in range(n)]), np.array([v[i] for i in range(n)])

    def window(self):
        """Block means of u_dot over the monitor window, oldest first [m/s]."""
        import numpy as np
        out = np.zeros(200000)
        cdef double[::1] o = out
        cdef int n = sq_wheel_window(self.w, &o[0], o.shape[0])
        return out[:n].copy()


cdef extern from "sq_contact.h":
    int sq_kalker_c22(const sq_kalker *t, double a_over_b, double nu, double *c22)


def kalker_c22(table, double a_over_b, double nu):
    """C22 [-] of the core; None outside the table."""
    cdef sq_kalker t = _kalker_struct(table)
    cdef double c22
    if sq_kalker_c22(&t, a_over_b, nu, &c22) != 0:
        return None
    return c22
