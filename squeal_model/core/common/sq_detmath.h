/* The elementary functions of the core, written with IEEE additions, multiplications and divisions
 * only (and frexp, ldexp and bit operations, which are exact), so that they give the same bits with
 * every C runtime. The core calls no exp, log, pow, sin, cos or sinh of the C library: glibc's,
 * mingw-w64's, Microsoft's and musl's differ in the last bits for some arguments, which made a
 * win64 build's monitor differ from linux64 for some windows, and would let the same FMU step
 * differently on another host's libm (a 1-ulp difference in the friction law grows into a different
 * phase of a quasi-periodic orbit within a second). Accurate to a few units of the last place
 * (bounds at each function); tests/test_detmath.py checks them against mpmath and that the built
 * binaries import none of the C library's.
 *
 *     sq_exp      e^x, table-driven: x = k ln2/128 + r, e^x = 2^(k/128) e^r     (sq_law.h: the friction law)
 *     sq_log      ln x = e ln 2 + 2 atanh((m - 1)/(m + 1))                        (peak interpolation)
 *     sq_log2, sq_log10, sq_pow = e^(y ln x), sq_cbrt (one Newton step on sq_pow), sq_sinh, sq_sinpi,
 *     sq_cos_sin_2pi (the FFT's twiddles and the Hann window) */
#ifndef SQ_DETMATH_H
#define SQ_DETMATH_H

#include <math.h>
#include <stdint.h>
#include <string.h>

/* cos(2 pi k / n) and sin(2 pi k / n), n >= 1: the FFT's twiddles and the Hann window. */
void sq_cos_sin_2pi(long long k, long long n, double *c, double *s);

/* ln x, log2 x (exact at powers of two) and log10 x, x > 0. */
double sq_log(double x);
double sq_log2(double x);
double sq_log10(double x);

/* x^y for x > 0 (e^(y ln x)); x = 0 gives 0 for y > 0, 1 for y = 0, +inf for y < 0; x < 0 NaN. */
double sq_pow(double x, double y);
/* x^n, n an integer, by binary powering: within about (|n| + 2 log2 |n| + 1) u */
double sq_powi(double x, int n);
/* the real cube root of x */
double sq_cbrt(double x);
double sq_sinh(double x);
/* sin(pi x) */
double sq_sinpi(double x);

/* e^x: x = k ln2 / 128 + r with k = round(128 x / ln 2) (the 1.5 2^52 shift, in the default
 * rounding mode), |r| <= ln2 / 256 (ln2/128 in two parts, the high part's product with k exact for
 * |k| < 2^17), and
 *     e^x = 2^(k/128) e^r = s (1 + tail + r + r^2/2 + r^3/6 + r^4/24 + r^5/120),
 * s = 2^(k/128) rounded, with the exponent's bits added to those of the table's 2^(j/128),
 * j = k mod 128, and tail = 2^(j/128)/s - 1 (the table: sq_exp_tab, pairs (tail, bits of
 * 2^(j/128) less j 2^45)); the series' truncation, r^6/720 < 6e-19, is far below the rounding.
 * The scheme of ARM's optimized-routines exp (as glibc's and musl's) with Taylor's coefficients:
 * within 0.51 ulp of the exact for x in [-708, 708], and within one spacing of the subnormal results
 * below (tested against mpmath). NaN gives NaN, x > 709.78 +inf,
 * x < -745.2 +0. Inline: the friction law calls it in every Newton evaluation. */
extern const uint64_t sq_exp_tab[256];

static inline double sq_exp_asdouble(uint64_t u) { double d; memcpy(&d, &u, sizeof d); return d; }
static inline uint64_t sq_exp_asuint64(double d) { uint64_t u; memcpy(&u, &d, sizeof u); return u; }

double sq_exp_outside(double tmp, uint64_t sbits, uint64_t ki);   /* |x| > 708 (sq_detmath.c) */

static inline __attribute__((always_inline)) double sq_exp(double x)
{
    if (!(x > -745.2 && x < 709.79)) return x != x ? x : (x > 0.0 ? INFINITY : 0.0);
    double kd = 0x1.71547652b82fep+7 * x + 0x1.8p52;   /* 128 / ln 2; the shift rounds to an integer */
    const uint64_t ki = sq_exp_asuint64(kd);
    kd -= 0x1.8p52;
    const double r = x + kd * -0x1.62e42fefa0000p-8 + kd * -0x1.cf79abc9e3b3ap-47;   /* x - k ln2/128 */
    const uint64_t idx = 2 * (ki % 128);
    const double tail = sq_exp_asdouble(sq_exp_tab[idx]);
    const uint64_t sbits = sq_exp_tab[idx + 1] + (ki << 45);
    const double r2 = r * r;
    const double tmp = tail + r + r2 * (0.5 + r * (1.0 / 6.0)) + r2 * r2 * ((1.0 / 24.0) + r * (1.0 / 120.0));
    if (__builtin_expect(x < -708.0 || x > 708.0, 0)) return sq_exp_outside(tmp, sbits, ki);
    const double scale = sq_exp_asdouble(sbits);
    return scale + scale * tmp;
}

#endif
