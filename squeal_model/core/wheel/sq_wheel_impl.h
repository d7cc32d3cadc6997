/* Private to the wheel model's sources (sq_wheel.c: life cycle and set-up; sq_wheel_setup.c:
 * messages, problem lists, the initial condition, a modal_base_file's geometry; sq_wheel_monitor.c:
 * the outputs and the monitor; sq_wheel_run.c: steps and state; sq_wheel_lib.c: the library's hooks;
 * calls lib -> run -> set-up -> monitor -> setup's pieces, no circle): the instance record and the helpers they
 * share. Not part of the core's interface. */
#ifndef SQ_WHEEL_IMPL_H
#define SQ_WHEEL_IMPL_H
#include "sq_base.h"
#include "sq_fft.h"
#include "sq_normal.h"
#include "sq_rail.h"
#include "sq_step.h"
#include "sq_wheel.h"

#define ERR_LEN 8192
#define BLOCK_SECONDS 50e-6
#define MODEL_ID 0x53515731u  /* "SQW1" */

struct sq_wheel {
    const sq_wheel_data *data;
    sq_log_fn log;
    void *env;
    sq_wheel_vars v;
    char err[ERR_LEN];
    int ready, failed;
    /* run */
    sq_base base;
    int own_base;
    unsigned char set_by_master[SQ_WHEEL_N_VARS];   /* sq_wheel_note_set since instantiation or reset */
    double *coef, *Q, *V, *q_ref, *unit, *mon_phi, *ring, *wz, *wa, *hann, *scratch, *power;
    double position;        /* contact position phi is at [m] */
    long long phi_moves;    /* moves of the contact point since set-up: phi's version */
    long long weights_at;   /* the version of phi the sound-power line weights wz, wa are of (-1: none yet) */
    double *rad_table;      /* their phi-independent part (sq_radiation_line_table), a base with a phi table */
    int mon_pending;        /* a refresh whose spectrum is not taken yet: its window in scratch[0, mon_len) */
    int mon_len, mon_active;   /* that window's length, squeal_active at that refresh */
    long long mon_phi_at;   /* phi's version at that refresh; mon_phi_saved: phi moved since, mon_phi holds it */
    int mon_phi_saved;
    double sc[SC_LEN];
    sq_loop L;
    sq_fft fft;
    long long block_len, ring_len;
    double dt, v_min, f22_ref, n_ref, f_ref, u_ref, energy0, round_off, start_time;
    double threshold, update_interval, next_update;
    double mu0, kappa, lam;
    int lifted, slow;
    double last_in[3];      /* inputs the force was last evaluated at (sample and hold) */
    double checked_in[3];   /* inputs last validated (NaN at the start: the first step checks) */
    double creep_in[2];     /* longitudinal_creepage, spin_creepage held (sample and hold; L.ci of them) */
    double checked_creep[2];/* the same last validated */
    double k11_ratio, k23_ref;   /* C11 / C22 and sqrt(a b) C23 / C22 [m] at n_ref: f11 = kf N C11/C22, f23 =
                                    kf N sqrt(a b) C23 / C22 with sqrt(a b) ~ N^(1/3) (sq_wheel_hold_creep_) */
    int have_last;
    /* The plan of the last communication step size (a cache, not state: a function of h_comm, dt
     * and phi): n_comm steps of dt, then one of h_rem (0: none) with the loop Lrem, whose
     * coefficients (rem_coef: the block and its Hermite pack) are of rem_h at phi's version
     * rem_at (-1: none yet). */
    double h_comm, h_rem, rem_h;
    long long n_comm, rem_at;
    double *rem_coef;
    sq_loop Lrem;
    /* The rail (sq_rail.h): its blocks as given (sq_wheel_set_rail: rail_n blocks, rail_desc = c, k, a, b of
     * rail_n each, feedthrough rail_d; rail_n = 0: rigid), kept across set-ups and resets; at set-up the
     * step's rows (rail_coef; rail_rem_coef those of the remainder step) and the states (rail_x: q, v). */
    int rail_n;
    double *rail_desc, rail_d;
    /* the rail of the last set-up: the data's track the parameter names, else the one above (nr 0: rigid) */
    int rail_on;
    const double *rail_use;
    double rail_use_d;
    double *rail_coef, *rail_rem_coef, *rail_x;
    sq_rail_loop rail, rail_rem;
    /* The rail's vertical blocks under the coupled contact (sq_wheel_set_rail_vertical: vrail_n blocks, vrail_desc
     * = c, k, a, b, feedthrough vrail_d; 0: vertically rigid), kept as rail_desc is. At a coupled set-up on a rail
     * (sq_normal.h, "On a rail") the blocks of both directions, the lateral ones first (rail_ny of them), in
     * crail_desc (rail_on and rail_use are then of it: the states rail_x, the state block, the layout); nrail_buf
     * holds the blocks' unit rows at time_step and at the remainder step and the loops' rows; NR, NRrem the rails
     * of NL, NLrem (their states rail.q, rail.v). The lateral loop's rail (L.rail) is then NULL. */
    int vrail_n, rail_ny;
    double *vrail_desc, vrail_d, *crail_desc, *nrail_buf;
    double rail_use_dv;   /* the vertical feedthrough in use (the library's vrail_d, or a data track's) */
    sq_nrail_loop NR, NRrem;
    /* The coupled normal contact (parameter normal_contact; sq_normal.h, sq_wheel_normal.c): on at the last
     * set-up; nbuf holds pt0, pn0 (the base's unrotated shapes at the contact position), pn (the normal shape at
     * the held contact angle; the lateral one is base.phi), phi0 (the file's phi column: a base without a table)
     * and the remainder step's unit block; NL, NLrem the loops' (time_step, remainder step); angle the contact
     * angle the shapes are at; lost_said the steps out of contact already reported. */
    int coupled;
    double *nbuf, *pt0, *pn0, *pn, *phi0, *rem_unit;
    sq_normal_loop NL, NLrem;
    double angle;
    double lost_said;
    /* Time: t = start_time + (sc[SC_STEP] - n_rem) dt + t_extra, n_rem the remainder steps taken
     * and t_extra their total length (both 0 for a master whose steps are multiples of dt). */
    long long n_rem;
    double t_extra;
    double mon_phase;   /* remainder time not yet given a monitor sample, in [0, dt) */
    double s0, inv_v, n_eff, f22;   /* contact inputs of the last inputs */
    unsigned long long layout;
    /* sq_wheel_init_outputs: the key of the values its last set-up ran at, and that set-up's status */
    unsigned long long init_key;
    int init_key_valid, init_status;
};

/* Model time [s]: t = start_time + (sc[SC_STEP] - n_rem) dt + t_extra (sq_wheel_time; inline here so
 * that the monitor reads it without calling back into the set-up's file). */
static inline double sq_wheel_time_(const sq_wheel *w)
{
    return w->start_time + (w->sc[SC_STEP] - (double)w->n_rem) * w->dt + w->t_extra;
}

/* sq_wheel_setup.c: messages, problem lists, the initial condition, a modal_base_file's geometry */
typedef struct { char text[ERR_LEN]; int count; } problems_t;
void sq_wheel_problem_(problems_t *p, const char *fmt, ...);
void sq_wheel_problems_from_lines_(problems_t *p, const char *prefix, const char *lines);
char *sq_wheel_trim_copy_(const char *s, char *out, size_t n);
int sq_wheel_resolve_ic_(sq_wheel *w, int *kind, double *eps, int **sel, int *nsel, problems_t *p);
void sq_wheel_apply_geometry_(sq_wheel *w, const char *path, problems_t *P);
void sq_wheel_say_(sq_wheel *w, int level, const char *fmt, ...);
int sq_wheel_fail_(sq_wheel *w, int status, const char *fmt, ...);
void sq_wheel_check_inputs_(const sq_wheel *w, double alpha, double speed, double load, void *problems, char *joined,
                  size_t jlen);
double sq_wheel_energy_(const sq_wheel *w);
int sq_wheel_move_contact_(sq_wheel *w, double y);
int sq_wheel_check_position_(const sq_wheel *w, double y, char *msg, size_t len);
void sq_wheel_set_outputs_(sq_wheel *w);
void sq_wheel_state_scalars_(sq_wheel *w);
void sq_wheel_hold_inputs_(sq_wheel *w, double alpha, double speed, double load);
/* The output normal_force of the state (sq_wheel_monitor.c). */
void sq_wheel_normal_force_(sq_wheel *w);
/* The output contact_force_longitudinal of the state (sq_wheel_monitor.c). */
void sq_wheel_longitudinal_force_(sq_wheel *w);
/* Hold longitudinal creepage xi [-] and spin phi [1/m]: creep_in and the loop's L.ci at the held load. */
void sq_wheel_hold_creep_(sq_wheel *w, double xi, double spin);
/* The range checks of the two creepage inputs, as sq_wheel_check_inputs_. */
void sq_wheel_check_creep_(const sq_wheel *w, double xi, double spin, void *problems, char *joined, size_t jlen);
void sq_wheel_monitor_resolve_(sq_wheel *w);
/* sq_wheel_rail.c: the rail the parameter track names (rail_on, rail_use, rail_use_d; a problem for an unknown
 * name), the rows and states of a run's rail at time_step (0, or -1: not finite, out of memory), and the
 * rows of that rail at another step h (the remainder step's; sq_rail_coefficients' return). */
void sq_wheel_resolve_track_(sq_wheel *w, problems_t *P);
int sq_wheel_rail_setup_(sq_wheel *w, int scheme);
int sq_wheel_rail_rows_(const sq_wheel *w, int scheme, double h, double *coef, double s[SQR_LEN]);
/* 1 when the run's coupled contact is on a rail (crail_desc in use), else 0. */
static inline int sq_wheel_coupled_rail_(const sq_wheel *w) { return w->coupled && w->rail_on > 0; }
/* sq_wheel_normal.c: the coupled normal contact's problems at set-up (P), its shapes at contact position y and
 * contact angle beta (base.phi the lateral one; -1: y outside the tables), its loop at the held load (after
 * unit and q_ref; -1: not finite, no Hertz approach), the loop scalars of the state (P and F at N(state)), and
 * the remainder step's loop at h (-1: not finite). */
void sq_wheel_normal_check_(sq_wheel *w, problems_t *P);
int sq_wheel_normal_shapes_(sq_wheel *w, double y, double beta);
int sq_wheel_normal_setup_(sq_wheel *w);
void sq_wheel_normal_scalars_(sq_wheel *w);
int sq_wheel_normal_rem_(sq_wheel *w, int scheme, double h);
/* The coupled contact on a rail: nrail_buf and the blocks' unit rows at time_step (after sq_wheel_rail_setup_:
 * the states); 0, or -1 (not finite, out of memory). */
int sq_wheel_normal_rail_setup_(sq_wheel *w, int scheme);

#endif
