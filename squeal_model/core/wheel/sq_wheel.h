/* CurveSquealWheel: the co-simulation model of one wheel (what every FMU and cosim.py run).
 *
 * Inputs alpha(t) [rad], V_x(t) [m/s], N(t) [N] and the contact position y(t) [m] are held over each communication step
 * [t_k, t_k + H] (sample and hold; the force at t_k follows the new inputs). A step of any H > 0
 * runs n = floor(H / dt) steps of the chosen scheme (sq_step.h) at the internal step dt and, when H
 * is not within SQ_STEP_TOLERANCE dt of n dt (sq_model.h), one step of the rest r = H - n dt at
 * that rest's coefficients (kept for the next step of the same size), on the absolute equations
 *     M Q_dd + C Q_d + K Q = Phi F(s, N),  F = -N mu(s),  s = s0 + u_dot inv_v  (sq_contact.h)
 * and time is t = t_start + (steps of dt) dt + (sum of the rests), so it never drifts (on the dt
 * grid no rest step is taken: t = t_start + (steps done) dt, as before). The monitor takes one
 * sample per dt of time: a rest step gives one when the rests since the last add up to dt. The library's simulate() and
 * Stepper run on this model too (the hooks at the end, sq_wheel_lib.c): one set-up for all.
 *
 * Set-up: every parameter and start input is checked against the variable table, then the
 * base (built in, or modal_base_file read by sq_base.h's CSV reader), the creep stiffness
 * f22(N_ref) (Hertz + Kalker), the quasi-static point Q_st = Phi F_st / K, F_st = -N mu(alpha),
 * and the initial state Q = Q_st + q0, Q_d = q_dot0 of the initial condition (sq_base.h).
 *
 * Monitor outputs, from every internal step (meaningful at any H; sq_monitor.h): block means
 * of u_dot over b = round(50 us / dt) steps in a ring of W = monitor_window seconds;
 * contact_velocity_rms = sqrt(mean of the block mean squares over W) at every communication
 * point; squeal_frequency (0 when quiet), sound power L_W and L_WA (0 until the window is
 * full) and the energy-balance residual |dE - (W - D)| / max(|W|, |D|, |dE|, 1e-10 E_st)
 * refreshed at the first communication point at or after each monitor_update_interval (the
 * window's spectrum, hence squeal_frequency and the sound power, is taken the first time one of
 * those is read after the refresh: sq_wheel_prepare_get before every read of a variable; the same
 * numbers at every communication point whenever and in whichever order they are read).
 *
 * Contact position (sq_base.h): Phi = Phi(y) of the base's phi@Y table (a base without one:
 * y = 0 only). At set-up the base is taken at the start y; when y changes at a communication
 * point the step's coefficients, w = Phi V, u = Phi Q and the force follow (sq_loop_move_contact;
 * Q, V unchanged), the energy reference Q_ref = Phi F_ref / K follows with E0 shifted by the
 * jump of E, so the power balance holds across the move; the sound-power line weights follow
 * at the next monitor update. A y outside the table is fmi2Discard naming the range.
 *
 * Edge cases (a warning when entered, never NaN): |V_x| < min_speed regularizes the creepage,
 * V_x < 0 reverses the slip, N <= 0 is wheel lift (F = 0).
 */
#ifndef SQ_WHEEL_H
#define SQ_WHEEL_H
#include <stddef.h>

#include "sq_contact.h"
#include "sq_model.h"
#include "sq_wheel_vars.h"

/* A Table 3 case: kind (SQ_IC_*), epsilon, modes (comma-separated names; modal kind). */
typedef struct {
    const char *name;
    int kind;
    double epsilon;
    const char *modes;
} sq_case;

/* A track an FMU carries (the parameter track names it): the rail's lateral mobility at the contact as nr
 * unit-mass blocks (sq_rail.h; desc = c [1/s], k [1/s^2], a [m/(N s^2)], b [m/(N s)], nr each) and its
 * feedthrough d [m/(N s)]; its vertical mobility the same way (nrv, descv, dv; the coupled normal contact's,
 * sq_normal.h "On a rail"; nrv = 0: none). */
typedef struct {
    const char *name;
    int nr;
    const double *desc;
    double d;
    int nrv;
    const double *descv;
    double dv;
} sq_rail_data;

/* Data every instance shares (read only): the built-in base, Kalker's table, the cases, the tracks. */
typedef struct {
    int n_modes;
    const int *number;
    const char *const *names;
    const double *f, *zeta, *m, *phi;
    const sq_kalker *kalker;
    int n_cases;
    const sq_case *cases;
    const char *base_label;
    int n_pos;                     /* phi table of the built-in base: 0 for none */
    const double *pos, *table;     /* [m]; n_modes x n_pos */
    int n_rails;                   /* the tracks the parameter track may name besides rigid (0: none) */
    const sq_rail_data *rails;
    /* the built-in base's normal shapes (the coupled contact, sq_normal.h): phi_normal (n_modes; NULL: none),
     * its table at the phi table's positions (n_modes x n_pos; NULL: none) and the contact angle [rad] both
     * shapes are at */
    const double *phi_normal, *normal_table;
    double contact_angle;
} sq_wheel_data;

typedef struct sq_wheel sq_wheel;

sq_wheel *sq_wheel_new(const sq_wheel_data *data, sq_log_fn log, void *env);
void sq_wheel_free(sq_wheel *w);
sq_wheel_vars *sq_wheel_vars_of(sq_wheel *w);
void sq_wheel_reset(sq_wheel *w);
int sq_wheel_init(sq_wheel *w, double start_time);
int sq_wheel_step(sq_wheel *w, double t, double h);
/* The outputs in initialization mode (FMI's initial unknowns): sq_wheel_init at the parameters and
 * inputs set so far and start_time, run again only when one of them changed since the last call;
 * the outputs are then those right after the set-up. Returns its status (a bad set-up: an error,
 * logged the first time, and the outputs keep their last values). */
int sq_wheel_init_outputs(sq_wheel *w, double start_time);
/* Before reading variable vr from sq_wheel_vars_of: brings a lazily computed output up to date. */
void sq_wheel_prepare_get(sq_wheel *w, int vr);
/* The master sets variable vr (the FMI wrappers, before the write): a modal_base_file's geometry
 * lines (sq_base.h) start wheel_radius, wheel_mass and hub_radius only where the master has not
 * set them since instantiation or reset; where it has and the file says otherwise, a warning. */
void sq_wheel_note_set(sq_wheel *w, int vr);
size_t sq_wheel_state_size(sq_wheel *w);
int sq_wheel_serialize(sq_wheel *w, unsigned char *buf, size_t size);
int sq_wheel_deserialize(sq_wheel *w, const unsigned char *buf, size_t size);

/* For the library's holder and the tests: the last error, model time, base size, the
 * monitor window (block means, oldest first; returns its length), the kernel scalars. */
const char *sq_wheel_last_error(const sq_wheel *w);
double sq_wheel_time(const sq_wheel *w);
int sq_wheel_n_modes(const sq_wheel *w);
int sq_wheel_window(const sq_wheel *w, double *out, int cap);
const double *sq_wheel_scalars(const sq_wheel *w);
const double *sq_wheel_modal_state(const sq_wheel *w, int which);   /* 0: Q, 1: V */
double sq_wheel_static_displacement(const sq_wheel *w);

/* -- the library's hooks (sq_wheel_lib.c): what squeal_model's simulate and Stepper use to run on
 * this model; no FMU calls them. --------------------------------------------------------------- */

/* After sq_wheel_init, the step loop records (u = Phi Q absolute [m], w [m/s], F [N]) every `every`
 * internal steps into rec (3 x cap, row-major) and the modal velocities into recm (cap x n, or
 * NULL), sc[SC_RECIDX] counting the samples across steps, until cap are recorded; every = 0
 * stops. The buffers stay the caller's and must outlive the steps. Returns 0, or -1 (message in
 * sq_wheel_last_error) when the model is not initialized or the arguments are bad. */
int sq_wheel_set_recording(sq_wheel *w, long long every, long long cap, double *rec, double *recm);
/* With normal_contact, after sq_wheel_set_recording: the normal load N [N] and the normal approach's change e [m]
 * of each recorded step into recn (2 x cap, the recording's cap; NULL: not recorded). */
int sq_wheel_set_normal_recording(sq_wheel *w, double *recn);

/* The power balance now (sq_energy.h): E, the mechanical energy [J] relative to the quasi-static
 * state at the current contact position; E0, the start's E shifted by the jump of E at every
 * contact move, so that E - E0 = W - D up to the quadrature (W, D: sc[SC_WT], sc[SC_DT];
 * newmark's consistent sums sc[SC_WC], sc[SC_DC]); the round-off floor 1e-10 E_st of the
 * residual (of the start's Q_st); F_ref = F_st [N], the quasi-static friction force (U_st at the
 * current position: sq_wheel_static_displacement). Zeros when the model is not initialized. */
void sq_wheel_balance(const sq_wheel *w, double *energy, double *energy0, double *round_off, double *f_ref);

/* Replace the modal state by Q, V (n each, absolute; a disturbance between steps, a Stepper's
 * reset) at the input variables now, which become the held inputs: w = Phi V (and w_prev),
 * u = Phi Q, F at w and sum c V^2 follow as at set-up, the Hermite force rate is recomputed at the
 * next step; time, the counters and the recording go on; the power balance restarts here
 * (E0 = E, W = D = 0); an earlier failed step is cleared. Returns 0, or -1 when the model is not
 * initialized. */
int sq_wheel_set_modal_state(sq_wheel *w, const double *Q, const double *V);

/* Restore a loop state (Q, V and the SC_LEN loop scalars of sq_step.h, e.g. saved from the arrays
 * of sq_wheel_loop_view): copied as given; the force is re-evaluated at the next step's inputs,
 * as after an input change (sample and hold); E0 = E - (W - D), so the balance goes on from the
 * saved sums; an earlier failed step is cleared. Returns 0, or -1 when not initialized. */
int sq_wheel_set_loop_state(sq_wheel *w, const double *Q, const double *V, const double *sc);

/* Move the contact point to y [m] now (the move of a step whose contact_position input changed:
 * phi, the step coefficients, w, u, F, Q_st and E0 follow; Q, V stay), and set the input to y.
 * Returns 0, or -1 naming y and the allowed range (sq_wheel_last_error). */
int sq_wheel_move_contact(sq_wheel *w, double y);

/* The loop of an initialized model as arrays (views, not copies: they live until the next
 * sq_wheel_init, sq_wheel_reset or sq_wheel_free): Q, V, Q_st (n), the loop scalars (SC_LEN), the
 * coefficient block (SQ_COEF_ROWS x n); the gains Ga, Gb now; the references f22(N_ref) [N],
 * N_ref [N] of the contact inputs (sq_contact.h) and min_speed [m/s]; the SIMD path (sq_step.h).
 * Writes to Q, V and the scalars between steps are the caller's: follow them with
 * sq_wheel_set_loop_state or sq_wheel_set_modal_state. Returns 0, or -1 when not initialized. */
/* The rail under the contact (sq_rail.h) from the next sq_wheel_init on, where the parameter track is
 * rigid (a track named by it is the data's, sq_rail_data): nr second-order blocks of unit
 * mass (c [1/s], k [1/s^2], a [m/(N s^2)], b [m/(N s)], nr each) and the feedthrough d [m/(N s)] of its
 * fitted mobility (squeal_model/track/blocks.py); copied. nr = 0: the rigid rail (today's model, bit for
 * bit). At set-up the blocks start at rest under the quasi-static force. The creepage takes the
 * relative velocity; contact_velocity, the monitor, the power balance and the record stay the
 * wheel's (Phi V). Returns 0, or -1 (a value not finite or negative where it must not be, or out of
 * memory; message in sq_wheel_last_error). */
int sq_wheel_set_rail(sq_wheel *w, int nr, const double *c, const double *k, const double *a, const double *b,
                      double d);
/* The rail's vertical blocks under the coupled contact (normal_contact; core/common/sq_normal.h, "On a rail") from
 * the next sq_wheel_init on, beside the lateral ones of sq_wheel_set_rail, in the same form (the fitted vertical
 * mobility at the contact); copied. nr = 0: vertically rigid. Not used without normal_contact. The run's rail
 * states (sq_wheel_rail_state) are then the lateral blocks' followed by the vertical ones'. Returns 0, or -1 as
 * sq_wheel_set_rail. */
int sq_wheel_set_rail_vertical(sq_wheel *w, int nr, const double *c, const double *k, const double *a,
                               const double *b, double d);
/* The rail's blocks now: their number (0: rigid) and, when q is not NULL, their states q, v (nr each). */
int sq_wheel_rail_state(const sq_wheel *w, double *q, double *v);
/* Replace the rail's block states by q, v (nr each, finite) between steps, as sq_wheel_set_modal_state the
 * modal ones (the loop scalars follow: the relative velocity through the feedthrough; the power balance
 * restarts). 0, or -1: not initialized, on the rigid rail, or a value not finite (the error says which). */
int sq_wheel_set_rail_state(sq_wheel *w, const double *q, const double *v);

typedef struct {
    int n;
    double *Q, *V, *q_ref, *sc, *coef;
    double Ga, Gb, f22_ref, n_ref, v_min;
    int simd;
} sq_wheel_loop_view;
int sq_wheel_loop(sq_wheel *w, sq_wheel_loop_view *out);

#endif
