/* The rail's block coefficients of the step (equations and rows in sq_rail.h): each block stepped by
 * the wheel's scheme, from sq_coefficients at unit mass and phi = 1. */
#include "sq_rail.h"

#include <math.h>
#include <stdlib.h>

#include "sq_step.h"

int sq_rail_coefficients(int scheme, int nr, const double *c, const double *k, const double *a, const double *b,
                         double d, double h, double *coef, double s[SQR_LEN])
{
    if (nr < 1 || !isfinite(d) || d < 0.0) return -1;
    for (int j = 0; j < nr; ++j)
        if (!(c[j] >= 0.0) || !(k[j] >= 0.0) || !isfinite(c[j]) || !isfinite(k[j]) || !isfinite(a[j])
            || !isfinite(b[j]) || (k[j] == 0.0 && !(c[j] > 0.0)))
            return -1;
    double *u = malloc(sizeof(double) * (size_t)nr * (SQ_COEF_ROWS + 1));
    if (!u) return -1;
    double *one = u + (size_t)nr * SQ_COEF_ROWS;
    for (int j = 0; j < nr; ++j) one[j] = 1.0;
    double ga, gb;
    int rc = sq_coefficients(scheme, nr, one, c, k, one, h, u, &ga, &gb);
    for (int q = 0; q < SQR_LEN; ++q) s[q] = 0.0;
    for (size_t q = 0; q < sq_rail_len(nr); ++q) coef[q] = 0.0;   /* the pad lanes of the last group: 0 */
    for (int j = 0; rc == 0 && j < nr; ++j) {
        double r[SQ_RAIL_ROWS];
#define U(row) u[(size_t)(row) * nr + j]
        const double aq = -a[j], av = -b[j], lk = av * k[j], lc = av * c[j] - aq;
        r[0] = U(0); r[1] = U(1); r[2] = U(2); r[3] = U(3);
        r[4] = -U(4); r[5] = -U(5); r[6] = -U(6); r[7] = -U(7);   /* the force on the rail is -F */
        r[8] = -U(12); r[9] = -U(13); r[10] = -U(14); r[11] = -U(15);
#undef U
        r[12] = aq * r[0] + av * r[2]; r[13] = aq * r[1] + av * r[3];
        r[14] = lk * r[0] + lc * r[2]; r[15] = lk * r[1] + lc * r[3];
        r[16] = aq; r[17] = av; r[18] = lk; r[19] = lc;
        double *grp = coef + (size_t)(j / 4) * 4 * SQ_RAIL_ROWS;   /* lane j & 3 of group j / 4 (sq_rail_loop.h) */
        for (int q = 0; q < SQ_RAIL_ROWS; ++q) SQ_RAIL_ROW(grp, q, j & 3) = r[q];
        s[SQR_GA] += aq * r[4] + av * r[6];
        s[SQR_GB] += aq * r[5] + av * r[7];
        s[SQR_GDA] += aq * r[8] + av * r[10];
        s[SQR_GDB] += aq * r[9] + av * r[11];
        s[SQR_S] -= av;   /* wd_r's force term: alpha_v times the block's input -F (unit mass) */
        s[SQR_LA] += lk * r[4] + lc * r[6];
        s[SQR_LDA] += lk * r[8] + lc * r[10];
        s[SQR_LB] += lk * r[5] + lc * r[7];
        s[SQR_LDB] += lk * r[9] + lc * r[11];
        for (int q = 0; q < SQ_RAIL_ROWS; ++q) if (!isfinite(r[q])) rc = -1;
    }
    free(u);
    s[SQR_GB] += d;    /* the feedthrough: d F_{n+1} in w' */
    s[SQR_LDB] -= d;   /* and d Fd_{n+1} in the contact acceleration */
    return rc;
}

int sq_rail_unit(int scheme, int nr, const double *c, const double *k, double h, double *unit)
{
    if (nr < 1) return -1;
    for (int j = 0; j < nr; ++j)
        if (!(c[j] >= 0.0) || !(k[j] >= 0.0) || !isfinite(c[j]) || !isfinite(k[j]) || (k[j] == 0.0 && !(c[j] > 0.0)))
            return -1;
    double *one = malloc(sizeof(double) * (size_t)nr);
    if (!one) return -1;
    for (int j = 0; j < nr; ++j) one[j] = 1.0;
    double ga, gb;
    const int rc = sq_coefficients(scheme, nr, one, c, k, one, h, unit, &ga, &gb);
    free(one);
    return rc;
}

void sq_rail_rest(int nr, const double *c, const double *k, double F, double *q, double *v)
{
    for (int j = 0; j < nr; ++j) {
        if (k[j] > 0.0) { q[j] = -F / k[j]; v[j] = 0.0; }
        else { q[j] = 0.0; v[j] = -F / c[j]; }
    }
}
