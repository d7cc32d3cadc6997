/* Modal base, its phi table and the initial conditions (equations in sq_base.h; the CSV reader is
 * sq_base_csv.c). */
#include "sq_base.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sq_law.h"
#include "sq_step.h"
#include "sq_var.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* Append one problem line to err. */
void sq_base_problem_(char *err, size_t errlen, int *count, const char *fmt, ...)
{
    if (!err || !errlen) { ++*count; return; }
    size_t used = strlen(err);
    if (*count >= 50) {
        if (*count == 50 && used + 32 < errlen) strcat(err, used ? "\n... and more" : "... and more");
        ++*count;
        return;
    }
    if (used && used + 1 < errlen) { err[used++] = '\n'; err[used] = 0; }
    va_list ap;
    va_start(ap, fmt);
    if (used < errlen) vsnprintf(err + used, errlen - used, fmt, ap);
    va_end(ap);
    ++*count;
}

int sq_base_alloc(sq_base *b, int n)
{
    memset(b, 0, sizeof *b);
    for (int g = 0; g < SQ_BASE_N_GEO; ++g) b->geo[g] = NAN;   /* no geometry (the CSV reader sets the file's) */
    b->contact_angle = 0.0;
    if (n < 1 || n > SQ_MAX_MODES) return -1;
    b->n = n;
    b->number = calloc((size_t)n, sizeof(int));
    b->name = calloc((size_t)n, SQ_NAME_LEN);
    b->f = calloc((size_t)n * 6, sizeof(double));
    if (!b->number || !b->name || !b->f) { sq_base_free(b); return -1; }
    b->zeta = b->f + n; b->m = b->f + 2 * n; b->phi = b->f + 3 * n; b->k = b->f + 4 * n; b->c = b->f + 5 * n;
    return 0;
}

void sq_base_free(sq_base *b)
{
    free(b->number);
    free(b->name);
    free(b->f);
    free(b->pos);
    free(b->table);
    free(b->unstable);
    free(b->phi_normal);
    free(b->normal_table);
    free(b->radiation_area);
    memset(b, 0, sizeof *b);
}

#define add sq_base_problem_

static void derive(sq_base *b)
{
    for (int i = 0; i < b->n; ++i) {
        double omega = 2.0 * M_PI * b->f[i];
        b->k[i] = omega * omega * b->m[i];
        b->c[i] = 2.0 * b->zeta[i] * omega * b->m[i];
    }
}

static int validate(const sq_base *b, char *err, size_t errlen)
{
    int count = 0;
    char v[40];
    for (int i = 0; i < b->n; ++i) {
        double f = b->f[i], z = b->zeta[i], m = b->m[i], ph = b->phi[i];
        const char *nm = b->name[i];
        if (!(isfinite(f) && f > 0 && f <= 1e6)) {
            sq_format_double(f, v, sizeof v);
            add(err, errlen, &count, "mode %d (%s): frequency_hz = %s Hz is outside the allowed range (0, 1e6] Hz",
                b->number[i], nm, v);
        }
        if (!(isfinite(z) && z >= 0 && z < 10)) {
            sq_format_double(z, v, sizeof v);
            add(err, errlen, &count, "mode %d (%s): damping_ratio = %s is outside the allowed range [0, 10)",
                b->number[i], nm, v);
        }
        if (!(isfinite(m) && m > 0 && m <= 1e9)) {
            sq_format_double(m, v, sizeof v);
            add(err, errlen, &count, "mode %d (%s): modal_mass_kg = %s kg is outside the allowed range (0, 1e9] kg",
                b->number[i], nm, v);
        }
        if (!(isfinite(ph) && fabs(ph) <= 1e3)) {
            sq_format_double(ph, v, sizeof v);
            add(err, errlen, &count, "mode %d (%s): phi = %s is outside the allowed range [-1e3, 1e3]",
                b->number[i], nm, v);
        }
        if (b->number[i] < 1)
            add(err, errlen, &count, "mode = %d is outside the allowed range [1, inf)", b->number[i]);
    }
    /* duplicates (O(n^2) with n <= 2000, once per set-up): each reported at its second occurrence */
    char dup[512] = "";
    for (int i = 0; i < b->n; ++i) {
        int earlier = 0;
        for (int j = 0; j < i; ++j) earlier += b->number[j] == b->number[i];
        if (earlier == 1 && strlen(dup) + 16 < sizeof dup)
            snprintf(dup + strlen(dup), sizeof dup - strlen(dup), "%s%d", dup[0] ? ", " : "", b->number[i]);
    }
    if (dup[0]) add(err, errlen, &count, "duplicate mode numbers: %s; each must be unique", dup);
    dup[0] = 0;
    for (int i = 0; i < b->n; ++i) {
        int earlier = 0;
        for (int j = 0; j < i; ++j) earlier += strcmp(b->name[j], b->name[i]) == 0;
        if (earlier == 1 && strlen(dup) + strlen(b->name[i]) + 3 < sizeof dup)
            snprintf(dup + strlen(dup), sizeof dup - strlen(dup), "%s%s", dup[0] ? ", " : "", b->name[i]);
    }
    if (dup[0]) add(err, errlen, &count, "duplicate mode names: %s; each must be unique", dup);
    int any = 0;
    for (int i = 0; i < b->n; ++i) any |= b->phi[i] != 0.0;
    if (b->n && !any) add(err, errlen, &count, "phi is zero for every mode: the contact does not move the wheel");
    return count ? -1 : 0;
}

int sq_base_from_arrays(sq_base *b, int n, const int *number, const char *const *names, const double *f,
                        const double *zeta, const double *m, const double *phi, char *err, size_t errlen)
{
    int count = 0;
    if (n < 1) { add(err, errlen, &count, "the modal base has no modes; at least 1 is needed"); return -1; }
    if (n > SQ_MAX_MODES) {
        add(err, errlen, &count, "the modal base has %d modes; at most %d are allowed", n, SQ_MAX_MODES);
        return -1;
    }
    if (sq_base_alloc(b, n)) { add(err, errlen, &count, "out of memory for %d modes", n); return -1; }
    for (int i = 0; i < n; ++i) {
        b->number[i] = number[i];
        if (names && names[i] && names[i][0]) snprintf(b->name[i], SQ_NAME_LEN, "%s", names[i]);
        else snprintf(b->name[i], SQ_NAME_LEN, "mode%d", number[i]);
        b->f[i] = f[i]; b->zeta[i] = zeta[i]; b->m[i] = m[i]; b->phi[i] = phi[i];
    }
    return sq_base_finish_(b, err, errlen);
}

int sq_base_finish_(sq_base *b, char *err, size_t errlen)
{
    if (validate(b, err, errlen)) { sq_base_free(b); return -1; }
    derive(b);
    return 0;
}

/* -- the phi table over the tread ------------------------------------------------------------ */

int sq_base_set_table(sq_base *b, int n_pos, const double *pos, const double *table, char *err, size_t errlen)
{
    int count = 0;
    char v[40], u[40];
    if (n_pos < 2 || n_pos > SQ_MAX_POSITIONS) {
        add(err, errlen, &count, "the phi table has %d contact positions; allowed 2..%d", n_pos, SQ_MAX_POSITIONS);
        return -1;
    }
    for (int j = 0; j < n_pos; ++j) {
        if (!isfinite(pos[j]) || fabs(pos[j]) > 1.0) {
            sq_format_double(pos[j], v, sizeof v);
            add(err, errlen, &count, "phi table position %d = %s m is outside the allowed range [-1, 1] m", j + 1, v);
        } else if (j && !(pos[j] > pos[j - 1])) {
            sq_format_double(pos[j], v, sizeof v);
            sq_format_double(pos[j - 1], u, sizeof u);
            add(err, errlen, &count, "phi table position %d = %s m is not greater than the previous %s m; positions "
                "must be strictly increasing", j + 1, v, u);
        }
    }
    for (int i = 0; i < b->n; ++i)
        for (int j = 0; j < n_pos; ++j) {
            double x = table[(size_t)i * n_pos + j];
            if (!(isfinite(x) && fabs(x) <= 1e3)) {
                sq_format_double(x, v, sizeof v);
                sq_format_double(pos[j], u, sizeof u);
                add(err, errlen, &count, "mode %d (%s): phi@%s = %s is outside the allowed range [-1e3, 1e3]",
                    b->number[i], b->name[i], u, v);
            }
        }
    if (count) return -1;
    free(b->pos);
    free(b->table);
    b->pos = malloc(sizeof(double) * (size_t)n_pos);
    b->table = malloc(sizeof(double) * (size_t)n_pos * (size_t)b->n);
    if (!b->pos || !b->table) {
        free(b->pos); free(b->table); b->pos = b->table = NULL; b->n_pos = 0;
        add(err, errlen, &count, "out of memory for the phi table");
        return -1;
    }
    memcpy(b->pos, pos, sizeof(double) * (size_t)n_pos);
    memcpy(b->table, table, sizeof(double) * (size_t)n_pos * (size_t)b->n);
    b->n_pos = n_pos;
    return 0;
}

static int table_at(const sq_base *b, const double *one, const double *table, double y, double *phi)
{
    int np = b->n_pos;
    if (np < 2 || !table) {
        if (y != 0.0) return -1;
        memcpy(phi, one, sizeof(double) * (size_t)b->n);
        return 0;
    }
    const double *pos = b->pos;
    if (!(y >= pos[0] && y <= pos[np - 1])) return -1;
    int j = 0;
    while (j + 2 < np && pos[j + 1] <= y) ++j;    /* the last node <= y, at most np - 2 */
    if (y == pos[j + 1]) {                         /* the last node itself */
        for (int i = 0; i < b->n; ++i) phi[i] = table[(size_t)i * np + j + 1];
        return 0;
    }
    const double t = (y - pos[j]) / (pos[j + 1] - pos[j]);
    for (int i = 0; i < b->n; ++i) {
        const double a = table[(size_t)i * np + j], c = table[(size_t)i * np + j + 1];
        phi[i] = a + t * (c - a);
    }
    return 0;
}

int sq_base_phi_at(const sq_base *b, double y, double *phi)
{
    return b->n_pos < 2 ? table_at(b, b->phi, NULL, y, phi) : table_at(b, b->phi, b->table, y, phi);
}

int sq_base_normal_at(const sq_base *b, double y, double *pn)
{
    if (!b->phi_normal) return -1;
    return table_at(b, b->phi_normal, b->normal_table, y, pn);
}

int sq_base_check_position(const sq_base *b, double y, const char *name, char *msg, size_t len)
{
    char v[40], lo[40], hi[40];
    int np = b->n_pos;
    if (isfinite(y) && (np < 2 ? y == 0.0 : (y >= b->pos[0] && y <= b->pos[np - 1]))) return 1;
    sq_format_double(y, v, sizeof v);
    if (np < 2) {
        snprintf(msg, len, "%s = %s m is outside the range [0, 0] m of the modal base: it has one phi (no phi@Y "
                 "table over the tread), valid at the nominal contact position 0 only", name, v);
    } else {
        sq_format_double(b->pos[0], lo, sizeof lo);
        sq_format_double(b->pos[np - 1], hi, sizeof hi);
        snprintf(msg, len, "%s = %s m is outside the range [%s, %s] m of the modal base's phi table", name, v, lo, hi);
    }
    return 0;
}

int sq_base_index(const sq_base *b, const char *token)
{
    for (int i = 0; i < b->n; ++i) if (strcmp(b->name[i], token) == 0) return i;
    if (!*token) return -1;
    for (const char *c = token; *c; ++c) if (!isdigit((unsigned char)*c)) return -1;
    long v = strtol(token, NULL, 10);
    for (int i = 0; i < b->n; ++i) if (b->number[i] == v) return i;
    return -1;
}

double sq_static_point(int n, const double *phi, const double *k, double f_st, double *q_st)
{
    for (int i = 0; i < n; ++i) q_st[i] = phi[i] * f_st / k[i];
    return sq_dot(n, phi, q_st);
}

double sq_static_equilibrium(int n, const double *phi, const double *k, double alpha, double f22, double load,
                             double mu0, double kappa, double lam, double *q_st, double *f_st, double *mu_st)
{
    return sq_static_equilibrium_ci(n, phi, k, alpha, f22, load, mu0, kappa, lam, NULL, q_st, f_st, mu_st);
}

double sq_static_equilibrium_ci(int n, const double *phi, const double *k, double alpha, double f22, double load,
                                double mu0, double kappa, double lam, const sq_creep_in *ci, double *q_st,
                                double *f_st, double *mu_st)
{
    double dmu, d2mu;
    int sat;
    *mu_st = sq_law_d(alpha, f22 / load, mu0, kappa, lam, ci, &dmu, &d2mu, &sat, 0);
    *f_st = -load * *mu_st;
    return sq_static_point(n, phi, k, *f_st, q_st);
}

int sq_initial_state(const sq_base *b, int kind, double epsilon, double ud0, const double *q_st,
                     const int *sel, int nsel, double *q0, double *v0, char *err, size_t errlen)
{
    int n = b->n, count = 0;
    if (n < 1) { add(err, errlen, &count, "the modal base has no modes"); return -1; }
    for (int i = 0; i < n; ++i) { q0[i] = 0.0; v0[i] = 0.0; }
    if (kind == SQ_IC_VELOCITY) {
        double *minv_phi = malloc(sizeof(double) * (size_t)n);
        if (!minv_phi) { add(err, errlen, &count, "out of memory"); return -1; }
        for (int i = 0; i < n; ++i) minv_phi[i] = b->phi[i] / b->m[i];
        double d = sq_dot(n, b->phi, minv_phi);
        for (int i = 0; i < n; ++i) v0[i] = ud0 * minv_phi[i] / d;
        free(minv_phi);
    } else if (kind == SQ_IC_DISPLACEMENT) {
        for (int i = 0; i < n; ++i) q0[i] = epsilon * q_st[i];
    } else if (kind == SQ_IC_MODAL) {
        if (nsel < 1) { add(err, errlen, &count, "modes = () is empty; a modal disturbance needs at least one mode"); return -1; }
        for (int a = 0; a < nsel; ++a)
            for (int c = 0; c < a; ++c)
                if (sel[a] == sel[c]) {
                    add(err, errlen, &count, "mode %s is named twice in the modal disturbance", b->name[sel[a]]);
                    return -1;
                }
        for (int a = 0; a < nsel; ++a)
            if (b->phi[sel[a]] == 0.0) add(err, errlen, &count, "mode %s has phi = 0: it cannot carry a contact velocity",
                                           b->name[sel[a]]);
        if (count) return -1;
        for (int a = 0; a < nsel; ++a) v0[sel[a]] = ud0 / (b->phi[sel[a]] * nsel);
    }
    return 0;
}
