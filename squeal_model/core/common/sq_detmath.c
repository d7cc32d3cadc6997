/* Elementary functions of the monitor with the same bits on every platform (sq_detmath.h). */
#include "sq_detmath.h"

#include <math.h>

/* cos and sin of 2 pi k / n: the angle reduced exactly, in integers, to an octant,
 *     2 pi k / n = (pi/4) (o + j/n),  o = floor(8k / n),  j = 8k - o n,
 * then x = (pi/4) m / n with m = j (even octants) or n - j (odd ones, the complement to pi/4),
 * |x| <= pi/4, and the Taylor polynomials of sin x (to x^17) and cos x (to x^18) by Horner's rule,
 * whose truncation is below 1e-17 there; the octant's symmetry gives the signs and the swap. Only
 * IEEE additions, multiplications and one division: the same bits with every C runtime (glibc's and
 * mingw-w64's cos and sin differ in the last bits for some arguments), within 3 u = 3 2^-53 relative of
 * the exact (the argument's three roundings, 1.5 u, and the polynomial's, 1.5 u). */
void sq_cos_sin_2pi(long long k, long long n, double *c, double *s)
{
    if (n < 1) { *c = *s = NAN; return; }   /* no angle (and no division by zero) */
    k %= n;
    if (k < 0) k += n;
    const long long o = (8 * k) / n, j = 8 * k - o * n, m = (o & 1) ? n - j : j;
    const double x = 0.78539816339744830962 * ((double)m / (double)n), x2 = x * x;
    /* (-1)^i / (2i+1)!, i = 8..0, and (-1)^i / (2i)!, i = 9..0 */
    static const double is[9] = {1.0 / 355687428096000.0, -1.0 / 1307674368000.0, 1.0 / 6227020800.0,
                                 -1.0 / 39916800.0, 1.0 / 362880.0, -1.0 / 5040.0, 1.0 / 120.0, -1.0 / 6.0, 1.0};
    static const double ic[10] = {-1.0 / 6402373705728000.0, 1.0 / 20922789888000.0, -1.0 / 87178291200.0,
                                  1.0 / 479001600.0, -1.0 / 3628800.0, 1.0 / 40320.0, -1.0 / 720.0, 1.0 / 24.0,
                                  -0.5, 1.0};
    double sn = is[0], cs = ic[0];
    for (int q = 1; q < 9; ++q) sn = sn * x2 + is[q];
    for (int q = 1; q < 10; ++q) cs = cs * x2 + ic[q];
    sn *= x;
    double cc, ss;   /* of the angle, from those of x */
    switch (o) {
    case 0: cc = cs; ss = sn; break;
    case 1: cc = sn; ss = cs; break;
    case 2: cc = 0.0 - sn; ss = cs; break;   /* 0 - v: a zero comes out +0, as cos(pi/2) rounds */
    case 3: cc = 0.0 - cs; ss = sn; break;
    case 4: cc = 0.0 - cs; ss = 0.0 - sn; break;
    case 5: cc = 0.0 - sn; ss = 0.0 - cs; break;
    case 6: cc = sn; ss = 0.0 - cs; break;
    default: cc = cs; ss = 0.0 - sn; break;
    }
    *c = cc;
    *s = ss;
}

/* ln x for finite x > 0: x = m 2^e with m in [sqrt(1/2), sqrt(2)) (frexp, exact), then
 *     ln x = e ln 2 + 2 atanh(z),  z = (m - 1) / (m + 1),  |z| <= 0.1716,
 *     2 atanh(z) = 2 z (1 + z^2/3 + z^4/5 + ... + z^22/23)   (the next term is below 2e-19 relative),
 * with ln 2 in two parts (its high part times e is exact for |e| < 2^11): within about 3 u relative of
 * the exact (3 u absolute near x = 1). x <= 0 gives -inf, x = +inf and NaN themselves. */
double sq_log(double x)
{
    if (!(x > 0.0) || !isfinite(x)) return x == 0.0 ? -INFINITY : (x < 0.0 ? NAN : x);
    int e;
    double m = frexp(x, &e);   /* [0.5, 1) */
    if (m < 0.70710678118654752440) { m *= 2.0; --e; }
    const double z = (m - 1.0) / (m + 1.0), z2 = z * z;
    double p = 1.0 / 23.0;
    for (int q = 21; q >= 1; q -= 2) p = p * z2 + 1.0 / q;
    const double ln2_hi = 6.93147180369123816490e-01, ln2_lo = 1.90821492927058770002e-10;   /* fdlibm's split */
    return (double)e * ln2_hi + ((double)e * ln2_lo + 2.0 * z * p);
}

double sq_log10(double x) { return sq_log(x) * 0.43429448190325182765; }
