/* The wheel on a rail (sq_wheel.h: sq_wheel_set_rail; the step's equations in core/common/sq_rail.h): the
 * blocks the library gives, the track the parameter track names among the data's, and the set-up of the
 * step's rows for the rail of a run. Called by the set-up (sq_wheel.c) and the library; calls the
 * set-up's messages (sq_wheel_setup.c). */
#include "sq_wheel_impl.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The coupled contact's blocks of both directions in crail_desc, the lateral ones (rail_on of lat) first, then the
 * nz vertical ones of vert: rail_on, rail_use are then of it (rail_ny the lateral count). */
static void combine(sq_wheel *w, const double *lat, const double *vert, int nz, problems_t *P)
{
    const int ny = w->rail_on, nr = ny + nz;
    free(w->crail_desc);
    w->crail_desc = malloc(sizeof(double) * 4 * (size_t)nr);
    if (!w->crail_desc) { sq_wheel_problem_(P, "out of memory"); return; }
    for (int r = 0; r < 4; ++r) {
        if (ny) memcpy(w->crail_desc + (size_t)r * nr, lat + (size_t)r * ny, sizeof(double) * (size_t)ny);
        memcpy(w->crail_desc + (size_t)r * nr + ny, vert + (size_t)r * nz, sizeof(double) * (size_t)nz);
    }
    w->rail_ny = ny;
    w->rail_on = nr;
    w->rail_use = w->crail_desc;
}

void sq_wheel_resolve_track_(sq_wheel *w, problems_t *P)
{
    char t[256];
    sq_wheel_trim_copy_(w->v.track, t, sizeof t);
    w->rail_on = w->rail_n; w->rail_use = w->rail_desc; w->rail_use_d = w->rail_d;   /* rigid: the library's */
    w->rail_ny = w->rail_n;
    w->rail_use_dv = w->vrail_d;
    if (strcmp(t, "rigid") == 0) {
        if (w->v.normal_contact && w->vrail_n > 0) combine(w, w->rail_desc, w->vrail_desc, w->vrail_n, P);
        return;
    }
    for (int j = 0; j < w->data->n_rails; ++j)
        if (strcmp(w->data->rails[j].name, t) == 0) {
            const sq_rail_data *r = &w->data->rails[j];
            w->rail_on = r->nr; w->rail_use = r->desc; w->rail_use_d = r->d;
            w->rail_ny = r->nr;
            if (w->v.normal_contact && r->nrv > 0) {   /* the coupled contact: the track's vertical blocks too */
                w->rail_use_dv = r->dv;
                combine(w, r->desc, r->descv, r->nrv, P);
            }
            return;
        }
    char names[2048] = "rigid";
    for (int j = 0; j < w->data->n_rails; ++j)
        snprintf(names + strlen(names), sizeof names - strlen(names), ", %s", w->data->rails[j].name);
    sq_wheel_problem_(P, "track = '%s' is not a track this FMU carries; allowed: %s", t, names);
}

int sq_wheel_rail_rows_(const sq_wheel *w, int scheme, double h, double *coef, double s[SQR_LEN])
{
    const int nr = w->rail_on;
    const double *rd = w->rail_use;
    return sq_rail_coefficients(scheme, nr, rd, rd + nr, rd + 2 * nr, rd + 3 * nr, w->rail_use_d, h, coef, s);
}

int sq_wheel_rail_setup_(sq_wheel *w, int scheme)
{
    const int nr = w->rail_on;
    const size_t lc = sq_rail_len(nr), ls = sq_rail_state_len(nr);
    w->rail_coef = calloc(2 * lc + 2 * ls + 4 * (size_t)nr, sizeof(double));   /* the states' pad lanes: 0 */
    if (!w->rail_coef) return -1;
    double *own = w->rail_coef + 2 * lc + 2 * ls;   /* the run's own copy of the blocks (a later sq_wheel_set_rail
                                                      * does not touch it) */
    memcpy(own, w->rail_use, sizeof(double) * 4 * (size_t)nr);
    w->rail_use = own;
    /* the lateral contact's rows; the coupled contact has its own (sq_wheel_normal.c) and takes the states alone */
    if (!w->coupled && sq_wheel_rail_rows_(w, scheme, w->dt, w->rail_coef, w->rail.s)) return -1;
    w->rail_rem_coef = w->rail_coef + lc;
    w->rail_x = w->rail_rem_coef + lc;
    w->rail.nr = nr; w->rail.d = w->rail_use_d; w->rail.coef = w->rail_coef;
    w->rail.q = w->rail_x; w->rail.v = w->rail_x + ls;
    w->rail_rem = w->rail;
    w->rail_rem.coef = w->rail_rem_coef;
    return 0;
}

/* The blocks checked and copied into *desc (4 nr: c, k, a, b), *n, *dd; sq_wheel_set_rail's and the vertical's. */
static int set_blocks(sq_wheel *w, const char *what, int nr, const double *c, const double *k, const double *a,
                      const double *b, double d, double **desc_io, int *n_out, double *d_out)
{
    if (nr < 0 || (nr > 0 && (!c || !k || !a || !b)) || !isfinite(d) || d < 0.0)
        return sq_wheel_fail_(w, SQ_STATUS_ERROR, "the rail's %sfeedthrough d = %g m/(N s) must be finite and >= 0 "
                              "(and %d blocks given)", what, d, nr);
    for (int j = 0; j < nr; ++j)
        if (!(c[j] >= 0.0 && isfinite(c[j]) && k[j] >= 0.0 && isfinite(k[j]) && isfinite(a[j]) && isfinite(b[j]))
            || (k[j] == 0.0 && !(c[j] > 0.0)))
            return sq_wheel_fail_(w, SQ_STATUS_ERROR, "the rail's %sblock %d: c = %g 1/s, k = %g 1/s^2 must be finite and "
                                  ">= 0 (c > 0 where k = 0), a = %g, b = %g finite", what, j, c[j], k[j], a[j], b[j]);
    double *desc = nr > 0 ? malloc(sizeof(double) * 4 * (size_t)nr) : NULL;
    if (nr > 0 && !desc) return sq_wheel_fail_(w, SQ_STATUS_ERROR, "out of memory");
    for (int j = 0; j < nr; ++j) {
        desc[j] = c[j]; desc[nr + j] = k[j]; desc[2 * nr + j] = a[j]; desc[3 * nr + j] = b[j];
    }
    free(*desc_io);
    *desc_io = desc;
    *n_out = nr;
    *d_out = nr > 0 ? d : 0.0;
    return SQ_STATUS_OK;
}

int sq_wheel_set_rail_vertical(sq_wheel *w, int nr, const double *c, const double *k, const double *a,
                               const double *b, double d)
{
    return set_blocks(w, "vertical ", nr, c, k, a, b, d, &w->vrail_desc, &w->vrail_n, &w->vrail_d);
}

int sq_wheel_set_rail(sq_wheel *w, int nr, const double *c, const double *k, const double *a, const double *b,
                      double d)
{
    return set_blocks(w, "", nr, c, k, a, b, d, &w->rail_desc, &w->rail_n, &w->rail_d);
}

int sq_wheel_rail_state(const sq_wheel *w, double *q, double *v)
{
    if (!w->ready || !w->rail_x) return 0;
    if (q) memcpy(q, w->rail.q, sizeof(double) * (size_t)w->rail.nr);
    if (v) memcpy(v, w->rail.v, sizeof(double) * (size_t)w->rail.nr);
    return w->rail.nr;
}
