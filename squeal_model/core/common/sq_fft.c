/* Mixed-radix FFT (see sq_fft.h). */
#include "sq_fft.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static int plan(sq_fft *p, int n);
static void build_perm(const sq_fft *p, int *perm, int *pos, int offset, int stride, int len, int fi);

int sq_fft_init(sq_fft *p, int n)
{
    if (plan(p, n)) return -1;
    if (n >= 4 && n % 2 == 0) {
        p->half = malloc(sizeof *p->half);
        if (!p->half || plan(p->half, n / 2)) { sq_fft_free(p); return -1; }
    }
    return 0;
}

static int plan(sq_fft *p, int n)
{
    memset(p, 0, sizeof *p);
    if (n < 1) return -1;
    p->n = n;
    int m = n;
    while (m % 4 == 0 && p->nfactors < 64) { p->factors[p->nfactors++] = 4; m /= 4; }
    for (int f = 2; m > 1 && p->nfactors < 64; ) {
        if (m % f == 0) { p->factors[p->nfactors++] = f; m /= f; }
        else { f = (f == 2) ? 3 : f + 2; if ((long long)f * f > m) f = m; }
    }
    size_t nidx = 0;   /* the DFT index tables of the radices above 4, after the twiddles */
    for (int i = 0; i < p->nfactors; ++i)
        if (p->factors[i] != 2 && p->factors[i] != 4 && p->factors[i] != 5) nidx += (size_t)p->factors[i] * (size_t)p->factors[i];
    p->tw_re = malloc(sizeof(double) * (size_t)n * 4 + sizeof(int) * (nidx + (size_t)n));
    if (!p->tw_re) return -1;
    int *idx = (int *)(p->tw_re + (size_t)n * 4);
    p->perm = idx + nidx;
    for (int i = 0; i < p->nfactors; ++i) {
        const int r = p->factors[i];
        if (r == 2 || r == 4 || r == 5) continue;
        const long rstep = n / r;
        p->widx[i] = idx;
        for (int q = 0; q < r; ++q)
            for (int s = 0; s < r; ++s) idx[q * r + s] = (int)(((long)q * s % r) * rstep);
        idx += r * r;
    }
    p->tw_im = p->tw_re + n;
    p->work_re = p->tw_re + 2 * n;
    p->work_im = p->tw_re + 3 * n;
    for (int k = 0; k < n; ++k) {
        double a = -2.0 * M_PI * (double)k / (double)n;
        p->tw_re[k] = cos(a);
        p->tw_im[k] = sin(a);
    }
    int pos = 0;
    build_perm(p, p->perm, &pos, 0, 1, n, 0);
    return 0;
}

void sq_fft_free(sq_fft *p)
{
    if (p->half) { free(p->half->tw_re); free(p->half); }
    free(p->tw_re);
    memset(p, 0, sizeof *p);
}

/* One combination step of the decimation in time: y[q m + k] (q < r = factors[fi], k < m) hold
 * the r sub-transforms of length m = len / r; on return y[0..len) is their transform of length len,
 *     X[k + s m] = sum_q W_len^(q k) Y_q[k] W_r^(q s). */
static void combine(const sq_fft *p, double *yr, double *yi, int len, int fi)
{
    const int r = p->factors[fi], m = len / r, N = p->n;
    const long tstep = N / len;     /* W_len^j = W_N^(j * tstep); q k < len: no reduction needed */
    double tr[64], ti[64];
    double *br = tr, *bi = ti;
    double *heap = NULL;
    const int *widx = p->widx[fi];   /* W_r^(q s) as an index into the table, q, s < r (r not 2, 4) */
    if (r > 64) {
        heap = malloc(sizeof(double) * 2 * (size_t)r);
        if (!heap) return;
        br = heap; bi = heap + r;
    }
    for (int k = 0; k < m; ++k) {
        for (int q = 0; q < r; ++q) {      /* twiddled inputs t_q = W_len^(q k) Y_q[k] */
            double a = yr[q * m + k], b = yi[q * m + k];
            long idx = (long)q * k * tstep;
            double c = p->tw_re[idx], s = p->tw_im[idx];
            br[q] = a * c - b * s;
            bi[q] = a * s + b * c;
        }
        if (r == 2) {
            yr[k] = br[0] + br[1]; yi[k] = bi[0] + bi[1];
            yr[k + m] = br[0] - br[1]; yi[k + m] = bi[0] - bi[1];
        } else if (r == 4) {
            double s0r = br[0] + br[2], s0i = bi[0] + bi[2], d0r = br[0] - br[2], d0i = bi[0] - bi[2];
            double s1r = br[1] + br[3], s1i = bi[1] + bi[3], d1r = br[1] - br[3], d1i = bi[1] - bi[3];
            yr[k] = s0r + s1r;          yi[k] = s0i + s1i;
            yr[k + 2 * m] = s0r - s1r;  yi[k + 2 * m] = s0i - s1i;
            yr[k + m] = d0r + d1i;      yi[k + m] = d0i - d1r;       /* d0 - i d1 */
            yr[k + 3 * m] = d0r - d1i;  yi[k + 3 * m] = d0i + d1r;   /* d0 + i d1 */
        } else if (r == 5) {   /* W = e^(-2 pi i / 5): y_s = sum_q t_q W^(q s), by the symmetric pairs */
            const double c1 = 0.30901699437494745, c2 = -0.80901699437494734;   /* cos(2 pi/5), cos(4 pi/5) */
            const double s1 = 0.95105651629515353, s2 = 0.58778525229247325;   /* sin(2 pi/5), sin(4 pi/5) */
            double a1r = br[1] + br[4], a1i = bi[1] + bi[4], b1r = br[1] - br[4], b1i = bi[1] - bi[4];
            double a2r = br[2] + br[3], a2i = bi[2] + bi[3], b2r = br[2] - br[3], b2i = bi[2] - bi[3];
            double m1r = br[0] + c1 * a1r + c2 * a2r, m1i = bi[0] + c1 * a1i + c2 * a2i;
            double m2r = br[0] + c2 * a1r + c1 * a2r, m2i = bi[0] + c2 * a1i + c1 * a2i;
            double n1r = s1 * b1r + s2 * b2r, n1i = s1 * b1i + s2 * b2i;
            double n2r = s2 * b1r - s1 * b2r, n2i = s2 * b1i - s1 * b2i;
            yr[k] = br[0] + a1r + a2r;     yi[k] = bi[0] + a1i + a2i;
            yr[k + m] = m1r + n1i;         yi[k + m] = m1i - n1r;           /* m1 - i n1 */
            yr[k + 4 * m] = m1r - n1i;     yi[k + 4 * m] = m1i + n1r;       /* m1 + i n1 */
            yr[k + 2 * m] = m2r + n2i;     yi[k + 2 * m] = m2i - n2r;       /* m2 - i n2 */
            yr[k + 3 * m] = m2r - n2i;     yi[k + 3 * m] = m2i + n2r;       /* m2 + i n2 */
        } else {
            for (int s = 0; s < r; ++s) {
                double accr = br[0], acci = bi[0];
                for (int q = 1; q < r; ++q) {
                    int idx = widx[q * r + s];
                    double c = p->tw_re[idx], sn = p->tw_im[idx];
                    accr += br[q] * c - bi[q] * sn;
                    acci += br[q] * sn + bi[q] * c;
                }
                yr[k + s * m] = accr;
                yi[k + s * m] = acci;
            }
        }
    }
    free(heap);
}

/* y = DFT of x: the inputs gathered in the order of the recursion's leaves (perm), then the
 * combination steps from the innermost factor out (the arithmetic of the recursive form, without
 * its calls). */
static void fft_iter(const sq_fft *p, const double *xr, const double *xi, double *yr, double *yi)
{
    const int n = p->n;
    for (int j = 0; j < n; ++j) { yr[j] = xr[p->perm[j]]; yi[j] = xi[p->perm[j]]; }
    int len = 1;
    for (int fi = p->nfactors - 1; fi >= 0; --fi) {
        len *= p->factors[fi];
        for (int b = 0; b < n; b += len) combine(p, yr + b, yi + b, len, fi);
    }
}

static void build_perm(const sq_fft *p, int *perm, int *pos, int offset, int stride, int len, int fi)
{
    if (len == 1) { perm[(*pos)++] = offset; return; }
    const int r = p->factors[fi];
    for (int q = 0; q < r; ++q) build_perm(p, perm, pos, offset + q * stride, stride * r, len / r, fi + 1);
}

void sq_fft_complex(const sq_fft *p, const double *xr, const double *xi, double *yr, double *yi)
{
    fft_iter(p, xr, xi, yr, yi);
}

void sq_fft_power(const sq_fft *p, const double *x, double *out)
{
    const int n = p->n;
    if (p->half) {   /* real input through the half-length complex transform */
        const sq_fft *h = p->half;
        const int M = n / 2;
        double *zr = p->work_re, *zi = p->work_im, *Zr = p->work_re + M, *Zi = p->work_im + M;
        for (int j = 0; j < M; ++j) { zr[j] = x[2 * j]; zi[j] = x[2 * j + 1]; }
        fft_iter(h, zr, zi, Zr, Zi);
        for (int k = 0; k <= M; ++k) {
            const int a = k == M ? 0 : k, b = k == 0 ? 0 : M - k;   /* k mod M, (M - k) mod M */
            double er = 0.5 * (Zr[a] + Zr[b]), ei = 0.5 * (Zi[a] - Zi[b]);
            double or_ = 0.5 * (Zi[a] + Zi[b]), oi = -0.5 * (Zr[a] - Zr[b]);
            double c = p->tw_re[k], s = p->tw_im[k];   /* k <= M < n */
            double xr = er + c * or_ - s * oi, xi = ei + c * oi + s * or_;
            out[k] = xr * xr + xi * xi;
        }
        return;
    }
    double *zi = p->work_im;         /* zero imaginary part */
    for (int j = 0; j < n; ++j) zi[j] = 0.0;
    double *yr = malloc(sizeof(double) * 2 * (size_t)n);
    if (!yr) { for (int k = 0; k <= n / 2; ++k) out[k] = 0.0; return; }
    double *yi = yr + n;
    fft_iter(p, x, zi, yr, yi);
    for (int k = 0; k <= n / 2; ++k) out[k] = yr[k] * yr[k] + yi[k] * yi[k];
    free(yr);
}
