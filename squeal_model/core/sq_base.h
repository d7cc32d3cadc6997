/* Modal base of the wheel at the contact point, its CSV reader, and the initial conditions.
 *
 *     M = diag(m_i), C = diag(2 xi_i omega_i m_i), K = diag(omega_i^2 m_i), omega_i = 2 pi f_i,
 *     u = Phi Q.
 * CSV (modal.py's format): UTF-8, '#' comment lines, one header row with the columns
 * mode,name,frequency_hz,damping_ratio,modal_mass_kg,phi (any order); the same checks as
 * modal.py (missing or unknown columns, field counts, numbers, NaN and ranges, duplicate
 * numbers and names, at most SQ_MAX_MODES modes and SQ_MAX_FILE_BYTES bytes, no NUL bytes);
 * modes are sorted by frequency (stable).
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

#define SQ_MAX_MODES 2000
#define SQ_MAX_FILE_BYTES (4 * 1024 * 1024)
#define SQ_NAME_LEN 64

typedef struct {
    int n;
    int *number;
    char (*name)[SQ_NAME_LEN];
    double *f, *zeta, *m, *phi;     /* [Hz], [-], [kg], [m per unit modal coordinate] */
    double *k, *c;                  /* derived: omega^2 m, 2 xi omega m */
} sq_base;

/* Problems are appended to err (one per line, at most errlen bytes); returns 0 or -1. */
int sq_base_alloc(sq_base *b, int n);
void sq_base_free(sq_base *b);
int sq_base_from_arrays(sq_base *b, int n, const int *number, const char *const *names, const double *f,
                        const double *zeta, const double *m, const double *phi, char *err, size_t errlen);
int sq_base_from_csv_file(sq_base *b, const char *path, char *err, size_t errlen);
int sq_base_from_csv_text(sq_base *b, const char *text, size_t len, const char *source, char *err, size_t errlen);

/* Position of a mode given by name or number (text); -1 if absent. */
int sq_base_index(const sq_base *b, const char *token);

enum { SQ_IC_QUASI_STATIC = 0, SQ_IC_VELOCITY = 1, SQ_IC_DISPLACEMENT = 2, SQ_IC_MODAL = 3 };

/* Relative initial state (q0, v0) of a disturbance; sel: indices of the modal kind's modes.
 * Returns 0, or -1 with a message (a mode twice, a mode with Phi = 0). */
int sq_initial_state(const sq_base *b, int kind, double epsilon, double ud0, const double *q_st,
                     const int *sel, int nsel, double *q0, double *v0, char *err, size_t errlen);

#endif
