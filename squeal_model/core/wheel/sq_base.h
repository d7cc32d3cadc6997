/* Modal base of the wheel at the contact point, its phi table over the tread, and the initial
 * conditions (the CSV reader is sq_base_csv.c).
 *
 *     M = diag(m_i), C = diag(2 xi_i omega_i m_i), K = diag(omega_i^2 m_i), omega_i = 2 pi f_i,
 *     u = Phi(y) Q.
 * Phi(y), y the lateral contact position [m] on the tread from the nominal rolling circle
 * (positive towards the flange): with a table of n_pos >= 2 strictly increasing positions
 * y_0 < ... < y_{n_pos-1}, linear between the nodes,
 *     Phi_i(y) = Phi_i(y_j) + t (Phi_i(y_{j+1}) - Phi_i(y_j)),  t = (y - y_j) / (y_{j+1} - y_j),
 * j the last node with y_j <= y (at a node: the node's value exactly); outside [y_0, y_last]
 * an error. Without a table the base has one phi, valid at y = 0 only.
 * CSV (modal.py's format; sq_base_csv.c): UTF-8, '#' comment lines, one header row with the
 * columns mode,name,frequency_hz,damping_ratio,modal_mass_kg,phi (any order) and optional
 * phi@Y columns (Y in m, strictly increasing, at least two) and an optional phi_normal column (the
 * normal component at y = 0, kept in phi_normal; the time step does not use it) and an optional
 * radiation_area_m2 column (each mode's radiation from its own shape, kept in radiation_area; the
 * monitor's); the checks: missing or unknown
 * columns, bad phi@Y headers, field counts, numbers, NaN and ranges, missing table values,
 * duplicate numbers and names, at most SQ_MAX_MODES modes, SQ_MAX_POSITIONS positions and
 * SQ_MAX_FILE_BYTES bytes, no NUL bytes; modes are sorted by frequency (stable). Comment lines
 * '# wheel_radius_m: R', '# wheel_mass_kg: M', '# hub_radius_m: H' give the wheel's geometry
 * (squeal_model/physics/geometry.py writes them; the first of each counts): geo[] below, NaN where
 * absent; '# contact_angle_rad: B' the angle phi and phi_normal are at (contact_angle, 0 where absent); a value that is not a number is a problem naming the line. A line '# unstable_modes: a,b,...'
 * (the base's own unstable modes, names or numbers) is kept as text: set-up takes it for the
 * All_unstable_* cases of the built-in table when the base lacks their modes (sq_wheel.c).
 *
 * Initial conditions (docs/model.md §7), relative to the quasi-static point Q_st, with
 * u_dot0 = eps alpha V_x:
 *     velocity:     q0 = 0, q_dot0 = u_dot0 M^-1 Phi / (Phi M^-1 Phi)
 *     displacement: q0 = eps Q_st, q_dot0 = 0
 *     modal (n selected modes): q0 = 0, q_dot0,i = u_dot0 / (Phi_i n)
 *     quasi_static: no disturbance.
 */
#ifndef SQ_BASE_H
#define SQ_BASE_H
#include <stddef.h>

#include "sq_loop.h"   /* sq_creep_in */

#define SQ_MAX_MODES 2000
#define SQ_MAX_FILE_BYTES (4 * 1024 * 1024)
#define SQ_NAME_LEN 64
#define SQ_MAX_POSITIONS 256
#define SQ_BASE_N_GEO 3

typedef struct {
    int n;
    int *number;
    char (*name)[SQ_NAME_LEN];
    double *f, *zeta, *m, *phi;     /* [Hz], [-], [kg], [m per unit modal coordinate] */
    double *k, *c;                  /* derived: omega^2 m, 2 xi omega m */
    int n_pos;                      /* phi table: number of positions, 0 for none */
    double *pos;                    /* [m], strictly increasing */
    double *table;                  /* n x n_pos: table[i * n_pos + j] = Phi_i(pos[j]) [m per unit modal coordinate] */
    double *phi_normal;             /* the optional 'phi_normal' column: the mode shapes at the nominal contact point
                                       along the contact normal [m per unit modal coordinate] (physics/mode_coupling.py);
                                       NULL: none. The wheel's time step uses the tangential phi only. */
    double *normal_table;           /* the optional phi_normal@Y columns at the phi table's positions: n x n_pos,
                                       as table; NULL: none */
    double *radiation_area;         /* the optional 'radiation_area_m2' column: A_i = W_i / (rho0 c0 <q_dot_i^2>) at the
                                       mode's frequency [m^2 per unit modal coordinate^2], from the wheel's own shape
                                       (wheel/radiation.py); the monitor's share of mode i (sq_monitor.h); NULL: none */
    double geo[SQ_BASE_N_GEO];      /* the file's wheel_radius [m], wheel_mass [kg], hub_radius [m]; NaN: not given */
    double contact_angle;           /* the contact angle beta0 [rad] phi and phi_normal are written at: the file's
                                       '# contact_angle_rad:' line (physics/mode_coupling.py), 0 without one */
    char *unstable;                 /* the file's '# unstable_modes: a,b,...' (its own unstable modes at Table 1's
                                       operating point, written by wheel and import-modes); NULL: none */
} sq_base;

/* The geometry lines of a base file, in the order of sq_base.geo: their comment keys and the
 * wheel parameters they set (sq_wheel.c: where the master has not set them). */
extern const char *const SQ_BASE_GEO_KEYS[SQ_BASE_N_GEO];
extern const char *const SQ_BASE_GEO_PARAMS[SQ_BASE_N_GEO];

/* Problems are appended to err (one per line, at most errlen bytes); returns 0 or -1. */
int sq_base_alloc(sq_base *b, int n);
void sq_base_free(sq_base *b);
int sq_base_from_arrays(sq_base *b, int n, const int *number, const char *const *names, const double *f,
                        const double *zeta, const double *m, const double *phi, char *err, size_t errlen);
/* Attach a phi table (copied; checked: 2..SQ_MAX_POSITIONS strictly increasing finite
 * positions, finite values |phi| <= 1e3); problems appended to err. */
int sq_base_set_table(sq_base *b, int n_pos, const double *pos, const double *table, char *err, size_t errlen);
/* Phi of every mode at contact position y [m] into phi (n); -1 when y is outside the table
 * (or y != 0 without a table). */
int sq_base_phi_at(const sq_base *b, double y, double *phi);
/* phi_normal of every mode at y [m] into pn (n): interpolated in the phi_normal@Y table as phi in its table
 * (a base with phi_normal but no table: y = 0 only); -1 without phi_normal or outside the range. */
int sq_base_normal_at(const sq_base *b, double y, double *pn);
/* 1 when y is a valid contact position; else 0 and a message naming `name`, y and the range. */
int sq_base_check_position(const sq_base *b, double y, const char *name, char *msg, size_t len);
int sq_base_from_csv_file(sq_base *b, const char *path, char *err, size_t errlen);
int sq_base_from_csv_text(sq_base *b, const char *text, size_t len, const char *source, char *err, size_t errlen);

/* Private to sq_base.c / sq_base_csv.c: append one problem line; validate and derive k, c. */
void sq_base_problem_(char *err, size_t errlen, int *count, const char *fmt, ...);
int sq_base_finish_(sq_base *b, char *err, size_t errlen);

/* Position of a mode given by name or number (text); -1 if absent. */
int sq_base_index(const sq_base *b, const char *token);

/* The quasi-static point of a friction force F_st [N] (docs/model.md §4): Q_st,i = Phi_i F_st / k_i,
 * written into q_st (n); returns U_st = Phi Q_st [m]. */
double sq_static_point(int n, const double *phi, const double *k, double f_st, double *q_st);

/* The quasi-static equilibrium at the operating point (docs/model.md §4): mu_st = mu(alpha) of the
 * creep law (kf = f22 / N), F_st = -N mu_st, and Q_st, U_st of sq_static_point; writes F_st and
 * mu_st, returns U_st [m]. The wheel model's set-up and the library's static_equilibrium. */
double sq_static_equilibrium(int n, const double *phi, const double *k, double alpha, double f22, double load,
                             double mu0, double kappa, double lam, double *q_st, double *f_st, double *mu_st);
/* The same with the held longitudinal creepage and spin ci (sq_law.h; NULL or off: the lateral law's bits). */
double sq_static_equilibrium_ci(int n, const double *phi, const double *k, double alpha, double f22, double load,
                                double mu0, double kappa, double lam, const sq_creep_in *ci, double *q_st,
                                double *f_st, double *mu_st);

enum { SQ_IC_QUASI_STATIC = 0, SQ_IC_VELOCITY = 1, SQ_IC_DISPLACEMENT = 2, SQ_IC_MODAL = 3 };

/* Relative initial state (q0, v0) of a disturbance; sel: indices of the modal kind's modes.
 * Returns 0, or -1 with a message (a mode twice, a mode with Phi = 0). */
int sq_initial_state(const sq_base *b, int kind, double epsilon, double ud0, const double *q_st,
                     const int *sel, int nsel, double *q0, double *v0, char *err, size_t errlen);

#endif
