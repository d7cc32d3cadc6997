# The core's C declarations the kernel uses (the headers of core/common, core/wheel, core/bogie).
# Included by squeal_model/_kernel.pyx (one extension module; the files only divide the text).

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
    ctypedef struct sq_creep_in:
        double xi, ax, by
        int on
    double sq_law_d(double s, double kf, double mu0, double kappa, double lam, const sq_creep_in *ci, double *dmu,
                    double *d2mu, int *saturated, int creep_d2) nogil

cdef extern from "sq_normal.h":
    int sq_normal_setup(sq_normal_loop *N, int n, int scheme, const double *unit, const double *m, const double *c,
                        const double *k, const double *phi_t, const double *phi_n, double n0, double delta0,
                        double u_st)
    double sq_normal_load(const sq_normal_loop *N, const double *Q)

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
        double alpha, v_x, n_inner, n_outer, curvature, cant, lateral_acceleration, alpha_trailing, xi_inner, xi_outer
    int sq_bogie_eval(const sq_bogie_params *p, double x, double speed, sq_bogie_outputs *out) nogil
    double SQ_BOGIE_GRAVITY

cdef extern from "sq_loop.h":
    ctypedef struct sq_normal_loop:
        int n
        const double *unit
        double *pt
        double *pn
        double n0, delta0, c_h, u_st
        double Att, Atn, Bnt, Bnn
        int hermite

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
        const sq_normal_loop *normal
        double *recn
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
        double c11[2][32][3]
        double c23[2][32][3]
    int sq_hertz_normal(double wheel_radius, double rail_radius, double youngs_modulus, double poisson_ratio,
                        double normal_load, double *delta, double *k_n)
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
        double *phi_normal
        double *normal_table
        double *radiation_area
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
    double sq_log2(double x)
    double sq_log10(double x)
    double sq_exp(double x)
    double sq_pow(double x, double y)
    double sq_powi(double x, int n)
    double sq_cbrt(double x)
    double sq_sinh(double x)
    double sq_sinpi(double x)

cdef extern from "sq_monitor.h":
    ctypedef struct sq_radiation_params:
        double rho0, c0, wheel_mass, radius, area
        int band_x_lo, band_x_hi
    int SQ_RADIATION_BAND_X_LO, SQ_RADIATION_BAND_X_HI
    int sq_radiation_weights(int nm, const char *const *names, const double *freq_hz, const double *zeta,
                             const double *mass, const double *phi, const double *area,
                             const sq_radiation_params *rp, int n, double fs, double *wz, double *wa)
    double sq_peak_frequency(const double *power, int nl, double df, double f_min)
    double sq_a_weighting_db(double f) nogil
    double sq_radiation_efficiency(int kind, int nd, double f, double c0, double radius) nogil
    double sq_radiation_surface_share(int kind, double mass, double phi, double wheel_mass)
    double sq_radiation_mode_share(int kind, int nd, double freq_hz, double mass, double phi, double area,
                                   const sq_radiation_params *rp)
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
    ctypedef struct sq_rail_data:
        const char *name
        int nr
        const double *desc
        double d
        int nrv
        const double *descv
        double dv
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
        int n_rails
        const sq_rail_data *rails
        const double *phi_normal
        const double *normal_table
        double contact_angle
    ctypedef struct sq_wheel:
        pass
    sq_wheel *sq_wheel_new(const sq_wheel_data *data, sq_log_fn log, void *env)
    void sq_wheel_free(sq_wheel *w)
    void *sq_wheel_vars_of(sq_wheel *w)
    void sq_wheel_prepare_get(sq_wheel *w, int vr)
    void sq_wheel_note_set(sq_wheel *w, int vr)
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
    int sq_wheel_set_normal_recording(sq_wheel *w, double *recn)
    int sq_wheel_set_modal_state(sq_wheel *w, const double *Q, const double *V)
    int sq_wheel_set_loop_state(sq_wheel *w, const double *Q, const double *V, const double *sc)
    int sq_wheel_move_contact(sq_wheel *w, double y)
    int sq_wheel_set_rail(sq_wheel *w, int nr, const double *c, const double *k, const double *a, const double *b,
                          double d)
    int sq_wheel_set_rail_vertical(sq_wheel *w, int nr, const double *c, const double *k, const double *a, const double *b,
                          double d)
    int sq_wheel_rail_state(const sq_wheel *w, double *q, double *v)
    int sq_wheel_set_rail_state(sq_wheel *w, const double *q, const double *v)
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
           "F_dot", "hist", "P_normal", "lost_steps", "P_dot", "J0", "J1", "J2", "J3", "have_J")
N_SCALARS = SC_LEN
assert len(SCALARS) == SC_LEN, "SCALARS must name every slot of sq_step.h"
COEF_ROWS = SQ_COEF_ROWS
SCHEMES = {"newmark": 0, "exponential": 1, "hermite": 2}
IC_KINDS = {"quasi_static": 0, "velocity": 1, "displacement": 2, "modal": 3}
