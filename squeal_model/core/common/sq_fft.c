/* Mixed-radix FFT (see sq_fft.h). */
#include "sq_fft.h"
#include "sq_detmath.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#if defined(__GNUC__)
#define SQ_INLINE static inline __attribute__((always_inline))
#else
#define SQ_INLINE static inline
#endif

static int plan(sq_fft *p, int n);
static void build_perm(const sq_fft *p, int *perm, int *pos, int offset, int stride, int len, int fi);

static int fast_radix(int r) { return r == 2 || r == 4 || r == 5; }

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
    /* after the twiddles and work arrays: the passes' twiddle tables, the DFT index tables of the
     * other radices, the leaf order */
    size_t nidx = 0, nptw = 0;
    for (int i = 0, len = n; i < p->nfactors; len /= p->factors[i], ++i) {
        const int r = p->factors[i];
        if (!fast_radix(r)) nidx += (size_t)r * (size_t)r;
        else if (i < p->nfactors - 1) nptw += 2 * (size_t)(r - 1) * (size_t)(len / r);
    }
    p->tw_re = malloc(sizeof(double) * ((size_t)n * 4 + nptw) + sizeof(int) * (nidx + (size_t)n));
    if (!p->tw_re) return -1;
    p->tw_im = p->tw_re + n;
    p->work_re = p->tw_re + 2 * n;
    p->work_im = p->tw_re + 3 * n;
    for (int k = 0; k < n; ++k) {   /* exp(-2 pi i k / n) */
        double c, s;
        sq_cos_sin_2pi(k, n, &c, &s);
        p->tw_re[k] = c;
        p->tw_im[k] = -s;
    }
    double *ptw = p->tw_re + (size_t)n * 4;
    int *idx = (int *)(ptw + nptw);
    p->perm = idx + nidx;
    for (int i = 0, len = n; i < p->nfactors; len /= p->factors[i], ++i) {
        const int r = p->factors[i], mm = len / r;
        const long tstep = n / len;   /* W_len^j = W_n^(j tstep) */
        if (fast_radix(r)) {
            if (i == p->nfactors - 1) continue;   /* the innermost pass: twiddles 1, fused with the gather */
            p->ptw[i] = ptw;
            for (int q = 1; q < r; ++q)
                for (int k = 0; k < mm; ++k) {
                    long j = (long)q * k * tstep;   /* q k < len: no reduction needed */
                    ptw[(q - 1) * mm + k] = p->tw_re[j];
                    ptw[(r - 1 + q - 1) * mm + k] = p->tw_im[j];
                }
            ptw += 2 * (size_t)(r - 1) * (size_t)mm;
            continue;
        }
        const long rstep = n / r;
        p->widx[i] = idx;
        for (int q = 0; q < r; ++q)
            for (int s = 0; s < r; ++s) idx[q * r + s] = (int)(((long)q * s % r) * rstep);
        idx += r * r;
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

static void build_perm(const sq_fft *p, int *perm, int *pos, int offset, int stride, int len, int fi)
{
    if (len == 1) { perm[(*pos)++] = offset; return; }
    const int r = p->factors[fi];
    for (int q = 0; q < r; ++q) build_perm(p, perm, pos, offset + q * stride, stride * r, len / r, fi + 1);
}

/* -- butterflies: y_s = sum_q t_q W_r^(q s), W_r = e^(-2 pi i / r) ----------------------------
 * Written once for a type T: double, and two lanes of doubles (GCC/clang vector extension: SSE2
 * or NEON), whose arithmetic per lane is the scalar one, so are the results (no FMA contraction). */
typedef double v2d __attribute__((vector_size(16)));
SQ_INLINE v2d ld2(const double *p) { v2d v; memcpy(&v, p, sizeof v); return v; }
SQ_INLINE void st2(double *p, v2d v) { memcpy(p, &v, sizeof v); }
SQ_INLINE double ld1(const double *p) { return *p; }
SQ_INLINE void st1(double *p, double v) { *p = v; }

#define DEF_BF(T, SFX)                                                                             \
    SQ_INLINE void bf2##SFX(const T *br, const T *bi, T *yr, T *yi)                                \
    {                                                                                              \
        yr[0] = br[0] + br[1]; yi[0] = bi[0] + bi[1];                                              \
        yr[1] = br[0] - br[1]; yi[1] = bi[0] - bi[1];                                              \
    }                                                                                              \
    SQ_INLINE void bf4##SFX(const T *br, const T *bi, T *yr, T *yi)                                \
    {                                                                                              \
        T s0r = br[0] + br[2], s0i = bi[0] + bi[2], d0r = br[0] - br[2], d0i = bi[0] - bi[2];      \
        T s1r = br[1] + br[3], s1i = bi[1] + bi[3], d1r = br[1] - br[3], d1i = bi[1] - bi[3];      \
        yr[0] = s0r + s1r; yi[0] = s0i + s1i;                                                      \
        yr[2] = s0r - s1r; yi[2] = s0i - s1i;                                                      \
        yr[1] = d0r + d1i; yi[1] = d0i - d1r;       /* d0 - i d1 */                                \
        yr[3] = d0r - d1i; yi[3] = d0i + d1r;       /* d0 + i d1 */                                \
    }                                                                                              \
    SQ_INLINE void bf5##SFX(const T *br, const T *bi, T *yr, T *yi)                                \
    {   /* by the symmetric pairs; cos(2 pi/5), cos(4 pi/5), sin(2 pi/5), sin(4 pi/5) */            \
        const double c1 = 0.30901699437494745, c2 = -0.80901699437494734;                          \
        const double s1 = 0.95105651629515353, s2 = 0.58778525229247325;                           \
        T a1r = br[1] + br[4], a1i = bi[1] + bi[4], b1r = br[1] - br[4], b1i = bi[1] - bi[4];      \
        T a2r = br[2] + br[3], a2i = bi[2] + bi[3], b2r = br[2] - br[3], b2i = bi[2] - bi[3];      \
        T m1r = br[0] + c1 * a1r + c2 * a2r, m1i = bi[0] + c1 * a1i + c2 * a2i;                    \
        T m2r = br[0] + c2 * a1r + c1 * a2r, m2i = bi[0] + c2 * a1i + c1 * a2i;                    \
        T n1r = s1 * b1r + s2 * b2r, n1i = s1 * b1i + s2 * b2i;                                    \
        T n2r = s2 * b1r - s1 * b2r, n2i = s2 * b1i - s1 * b2i;                                    \
        yr[0] = br[0] + a1r + a2r; yi[0] = bi[0] + a1i + a2i;                                      \
        yr[1] = m1r + n1i;         yi[1] = m1i - n1r;           /* m1 - i n1 */                    \
        yr[4] = m1r - n1i;         yi[4] = m1i + n1r;           /* m1 + i n1 */                    \
        yr[2] = m2r + n2i;         yi[2] = m2i - n2r;           /* m2 - i n2 */                    \
        yr[3] = m2r - n2i;         yi[3] = m2i + n2r;           /* m2 + i n2 */                    \
    }
DEF_BF(double, 1)
DEF_BF(v2d, 2)

/* Lanes [b + k, b + k + L) of one pass of radix R: t_q = W_len^(q k) Y_q[k] from the pass's table
 * (t_0 = Y_0[k]), the butterfly, the outputs m apart. */
#define PASS_AT(R, T, SFX, b, k)                                                                   \
    do {                                                                                           \
        T tr[R], ti[R], orr[R], oi[R];                                                             \
        tr[0] = ld##SFX(yr + b + k); ti[0] = ld##SFX(yi + b + k);                                  \
        for (int q = 1; q < R; ++q) {                                                              \
            T a = ld##SFX(yr + b + q * m + k), c_ = ld##SFX(wr + (q - 1) * m + k);                 \
            T bb = ld##SFX(yi + b + q * m + k), s_ = ld##SFX(wi + (q - 1) * m + k);                \
            tr[q] = a * c_ - bb * s_;                                                              \
            ti[q] = a * s_ + bb * c_;                                                              \
        }                                                                                          \
        bf##R##SFX(tr, ti, orr, oi);                                                               \
        for (int s = 0; s < R; ++s) { st##SFX(yr + b + s * m + k, orr[s]); st##SFX(yi + b + s * m + k, oi[s]); } \
    } while (0)

/* One pass of radix R (2, 4, 5) over the blocks of length R m of y (n in all), two lanes of k at a time. */
#define FAST_PASS(R)                                                                                \
    static void pass##R(double *restrict yr, double *restrict yi, int n, int m, const double *restrict w) \
    {                                                                                                \
        const double *wr = w, *wi = w + (R - 1) * m;                                                 \
        for (int b = 0; b < n; b += R * m) {                                                         \
            int k = 0;                                                                               \
            for (; k + 2 <= m; k += 2) PASS_AT(R, v2d, 2, b, k);                                     \
            for (; k < m; ++k) PASS_AT(R, double, 1, b, k);                                          \
        }                                                                                            \
    }
FAST_PASS(2)
FAST_PASS(4)
FAST_PASS(5)

/* One pass of another radix r (the direct sum over q, W_r^(q s) from the index table), blocks of len. */
static void pass_any(const sq_fft *p, double *yr, double *yi, int len, int fi)
{
    const int r = p->factors[fi], m = len / r, N = p->n;
    const long tstep = N / len;
    double tr[64], ti[64];
    double *br = tr, *bi = ti;
    double *heap = NULL;
    const int *widx = p->widx[fi];
    if (r > 64) {
        heap = malloc(sizeof(double) * 2 * (size_t)r);
        if (!heap) return;
        br = heap; bi = heap + r;
    }
    for (int b = 0; b < N; b += len)
        for (int k = 0; k < m; ++k) {
            for (int q = 0; q < r; ++q) {      /* twiddled inputs t_q = W_len^(q k) Y_q[k] */
                double a = yr[b + q * m + k], bb = yi[b + q * m + k];
                long idx = (long)q * k * tstep;
                double c = p->tw_re[idx], s = p->tw_im[idx];
                br[q] = a * c - bb * s;
                bi[q] = a * s + bb * c;
            }
            for (int s = 0; s < r; ++s) {
                double accr = br[0], acci = bi[0];
                for (int q = 1; q < r; ++q) {
                    int idx = widx[q * r + s];
                    double c = p->tw_re[idx], sn = p->tw_im[idx];
                    accr += br[q] * c - bi[q] * sn;
                    acci += br[q] * sn + bi[q] * c;
                }
                yr[b + k + s * m] = accr;
                yi[b + k + s * m] = acci;
            }
        }
    free(heap);
}

/* -- the transform -------------------------------------------------------------------------- */

/* Where the inputs come from: complex (re[j], im[j]), or a real signal packed as z_j = x_2j + i
 * x_2j+1, optionally windowed: (x_i - mean) w_i. */
typedef struct {
    const double *re, *im, *w;
    int stride;
    double mean;
} source;

SQ_INLINE void load(const source *s, int j, double *a, double *b)
{
    const int i = s->stride * j;
    if (s->w) { *a = (s->re[i] - s->mean) * s->w[i]; *b = (s->im[i] - s->mean) * s->w[i + 1]; }
    else { *a = s->re[i]; *b = s->im[i]; }
}

/* The innermost pass (length r, twiddles 1) straight from the source in leaf order, two blocks in
 * the two lanes at a time. */
#define LEAF_PASS(R)                                                                              \
    static void leaf##R(const int *perm, const source *s, double *yr, double *yi, int n)         \
    {                                                                                              \
        int b = 0;                                                                                 \
        for (; b + 2 * R <= n; b += 2 * R) {                                                       \
            v2d tr[R], ti[R], orr[R], oi[R];                                                       \
            for (int q = 0; q < R; ++q) {                                                          \
                double a0, b0, a1, b1;                                                             \
                load(s, perm[b + q], &a0, &b0);                                                    \
                load(s, perm[b + R + q], &a1, &b1);                                                \
                tr[q] = (v2d){a0, a1}; ti[q] = (v2d){b0, b1};                                      \
            }                                                                                      \
            bf##R##2(tr, ti, orr, oi);                                                             \
            for (int q = 0; q < R; ++q) {                                                          \
                yr[b + q] = orr[q][0]; yr[b + R + q] = orr[q][1];                                  \
                yi[b + q] = oi[q][0]; yi[b + R + q] = oi[q][1];                                    \
            }                                                                                      \
        }                                                                                          \
        for (; b < n; b += R) {                                                                    \
            double tr[R], ti[R];                                                                   \
            for (int q = 0; q < R; ++q) load(s, perm[b + q], &tr[q], &ti[q]);                      \
            bf##R##1(tr, ti, yr + b, yi + b);                                                      \
        }                                                                                          \
    }
LEAF_PASS(2)
LEAF_PASS(4)
LEAF_PASS(5)

/* y = DFT of the source: the innermost pass from the gathered inputs, then the passes out. */
static void transform(const sq_fft *p, const source *s, double *yr, double *yi)
{
    const int n = p->n, nf = p->nfactors;
    int len = 1;
    if (nf == 0) { load(s, 0, &yr[0], &yi[0]); return; }   /* n = 1 */
    const int r0 = p->factors[nf - 1];
    if (r0 == 2) leaf2(p->perm, s, yr, yi, n);
    else if (r0 == 4) leaf4(p->perm, s, yr, yi, n);
    else if (r0 == 5) leaf5(p->perm, s, yr, yi, n);
    else {
        for (int j = 0; j < n; ++j) load(s, p->perm[j], &yr[j], &yi[j]);
        pass_any(p, yr, yi, r0, nf - 1);
    }
    len = r0;
    for (int fi = nf - 2; fi >= 0; --fi) {
        const int r = p->factors[fi];
        const int m = len;
        len *= r;
        if (r == 2) pass2(yr, yi, n, m, p->ptw[fi]);
        else if (r == 4) pass4(yr, yi, n, m, p->ptw[fi]);
        else if (r == 5) pass5(yr, yi, n, m, p->ptw[fi]);
        else pass_any(p, yr, yi, len, fi);
    }
}

void sq_fft_complex(const sq_fft *p, const double *xr, const double *xi, double *yr, double *yi)
{
    source s = {xr, xi, NULL, 1, 0.0};
    transform(p, &s, yr, yi);
}

/* |X_k|^2 = |E_k + W_n^k O_k|^2 from Z_k = (zar, zai), Z_(M-k) = (zbr, zbi), W_n^k = c + i s. */
#define SPLIT(T, zar, zai, zbr, zbi, c, sn, out)                                                   \
    do {                                                                                           \
        T er = 0.5 * (zar + zbr), ei = 0.5 * (zai - zbi);                                          \
        T or_ = 0.5 * (zai + zbi), oi = -0.5 * (zar - zbr);                                        \
        T xr = er + c * or_ - sn * oi, xi = ei + c * oi + sn * or_;                                \
        out = xr * xr + xi * xi;                                                                   \
    } while (0)

SQ_INLINE v2d swap2(v2d v) { return (v2d){v[1], v[0]}; }

/* The real signal's |X_k|^2, k = 0..M, from the half-length transform Z (Z_M = Z_0), two lanes of k
 * at a time (Z_(M-k) read backwards). */
static void split(const double *restrict Zr, const double *restrict Zi, const double *restrict c,
                  const double *restrict sn, int M, double *restrict out)
{
    SPLIT(double, Zr[0], Zi[0], Zr[0], Zi[0], c[0], sn[0], out[0]);   /* k = 0 */
    int k = 1;
    for (; k + 2 <= M; k += 2) {
        v2d ar = ld2(Zr + k), ai = ld2(Zi + k), br = swap2(ld2(Zr + M - k - 1)), bi = swap2(ld2(Zi + M - k - 1));
        v2d cc = ld2(c + k), ss = ld2(sn + k), o;
        SPLIT(v2d, ar, ai, br, bi, cc, ss, o);
        st2(out + k, o);
    }
    for (; k < M; ++k) SPLIT(double, Zr[k], Zi[k], Zr[M - k], Zi[M - k], c[k], sn[k], out[k]);
    SPLIT(double, Zr[0], Zi[0], Zr[0], Zi[0], c[M], sn[M], out[M]);   /* k = M */
}

/* |X_k|^2 of the real signal of the source (n even: through the half-length transform). */
static void power(const sq_fft *p, const double *x, double mean, const double *w, double *out)
{
    const int n = p->n;
    if (p->half) {   /* real input through the half-length complex transform */
        const int M = n / 2;
        double *Zr = p->work_re + M, *Zi = p->work_im + M;
        source s = {x, x + 1, w, 2, mean};
        transform(p->half, &s, Zr, Zi);
        split(Zr, Zi, p->tw_re, p->tw_im, M, out);   /* k <= M < n */
        return;
    }
    double *xw = p->work_re, *zi = p->work_im;   /* the windowed signal, zero imaginary part */
    for (int j = 0; j < n; ++j) { xw[j] = w ? (x[j] - mean) * w[j] : x[j]; zi[j] = 0.0; }
    double *yr = malloc(sizeof(double) * 2 * (size_t)n);
    if (!yr) { for (int k = 0; k <= n / 2; ++k) out[k] = 0.0; return; }
    double *yi = yr + n;
    source s = {xw, zi, NULL, 1, 0.0};
    transform(p, &s, yr, yi);
    for (int k = 0; k <= n / 2; ++k) out[k] = yr[k] * yr[k] + yi[k] * yi[k];
    free(yr);
}

void sq_fft_power(const sq_fft *p, const double *x, double *out) { power(p, x, 0.0, NULL, out); }

void sq_fft_power_windowed(const sq_fft *p, const double *x, double mean, const double *w, double *out)
{
    power(p, x, mean, w, out);
}
