/* Elementary functions of the core with the same bits on every platform (sq_detmath.h). */
#include "sq_detmath.h"

#include <math.h>

/* sin x and cos x for |x| <= pi/4: the Taylor polynomials of sin x (to x^17) and cos x (to x^18) by
 * Horner's rule, whose truncation is below 1e-17 there; within 1.5 u of the exact for an exact x. */
static void sincos_poly(double x, double *s, double *c)
{
    const double x2 = x * x;
    /* (-1)^i / (2i+1)!, i = 8..0, and (-1)^i / (2i)!, i = 9..0 */
    static const double is[9] = {1.0 / 355687428096000.0, -1.0 / 1307674368000.0, 1.0 / 6227020800.0,
                                 -1.0 / 39916800.0, 1.0 / 362880.0, -1.0 / 5040.0, 1.0 / 120.0, -1.0 / 6.0, 1.0};
    static const double ic[10] = {-1.0 / 6402373705728000.0, 1.0 / 20922789888000.0, -1.0 / 87178291200.0,
                                  1.0 / 479001600.0, -1.0 / 3628800.0, 1.0 / 40320.0, -1.0 / 720.0, 1.0 / 24.0,
                                  -0.5, 1.0};
    double sn = is[0], cs = ic[0];
    for (int q = 1; q < 9; ++q) sn = sn * x2 + is[q];
    for (int q = 1; q < 10; ++q) cs = cs * x2 + ic[q];
    *s = sn * x;
    *c = cs;
}

/* cos and sin of 2 pi k / n: the angle reduced exactly, in integers, to an octant,
 *     2 pi k / n = (pi/4) (o + j/n),  o = floor(8k / n),  j = 8k - o n,
 * then x = (pi/4) m / n with m = j (even octants) or n - j (odd ones, the complement to pi/4),
 * |x| <= pi/4, and sincos_poly; the octant's symmetry gives the signs and the swap. Only IEEE
 * additions, multiplications and one division: the same bits with every C runtime (glibc's and
 * mingw-w64's cos and sin differ in the last bits for some arguments), within 3 u = 3 2^-53 relative of
 * the exact (the argument's three roundings, 1.5 u, and the polynomial's, 1.5 u). */
void sq_cos_sin_2pi(long long k, long long n, double *c, double *s)
{
    if (n < 1) { *c = *s = NAN; return; }   /* no angle (and no division by zero) */
    k %= n;
    if (k < 0) k += n;
    const long long o = (8 * k) / n, j = 8 * k - o * n, m = (o & 1) ? n - j : j;
    double sn, cs;
    sincos_poly(0.78539816339744830962 * ((double)m / (double)n), &sn, &cs);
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

/* sin(pi x): r = x - 2 round(x/2) in [-1, 1] (exact), folded to [0, 1/2] by sin(pi r) = sin(pi (1 - r))
 * (1 - r exact for r >= 1/2), then sin(pi r) for r <= 1/4 or cos(pi (1/2 - r)) above (1/2 - r exact);
 * within 3 u of the exact (pi r: two roundings; the polynomial 1.5 u). Integers give +-0. */
double sq_sinpi(double x)
{
    if (!isfinite(x)) return x - x;   /* NaN */
    if (fabs(x) >= 4503599627370496.0) return 0.0 * x;   /* |x| >= 2^52: an integer */
    double r = x - 2.0 * nearbyint(0.5 * x);
    const double sign = r < 0.0 ? -1.0 : 1.0;
    r = fabs(r);
    if (r > 0.5) r = 1.0 - r;
    double s, c;
    if (r <= 0.25) { sincos_poly(3.14159265358979323846 * r, &s, &c); return sign * s; }
    sincos_poly(3.14159265358979323846 * (0.5 - r), &s, &c);
    return sign * c;
}

/* ln x = e ln 2 + t for finite x > 0: x = m 2^e with m in [sqrt(1/2), sqrt(2)) (frexp, exact), then
 *     t = 2 atanh(z),  z = (m - 1) / (m + 1),  |z| <= 0.1716,
 *     2 atanh(z) = 2 z (1 + z^2/3 + z^4/5 + ... + z^22/23)   (the next term is below 2e-19 relative). */
static double log_reduce(double x, int *e_out)
{
    int e;
    double m = frexp(x, &e);   /* [0.5, 1) */
    if (m < 0.70710678118654752440) { m *= 2.0; --e; }
    const double z = (m - 1.0) / (m + 1.0), z2 = z * z;
    double p = 1.0 / 23.0;
    for (int q = 21; q >= 1; q -= 2) p = p * z2 + 1.0 / q;
    *e_out = e;
    return 2.0 * z * p;
}

/* ln x with ln 2 in two parts (its high part times e is exact for |e| < 2^11): within about 3 u relative
 * of the exact (3 u absolute near x = 1). x <= 0 gives -inf (0) or NaN, x = +inf and NaN themselves. */
double sq_log(double x)
{
    if (!(x > 0.0) || !isfinite(x)) return x == 0.0 ? -INFINITY : (x < 0.0 ? NAN : x);
    int e;
    const double t = log_reduce(x, &e);
    const double ln2_hi = 6.93147180369123816490e-01, ln2_lo = 1.90821492927058770002e-10;   /* fdlibm's split */
    return (double)e * ln2_hi + ((double)e * ln2_lo + t);
}

/* log2 x = e + t / ln 2: exact at powers of two (m = 1, t = 0); within 3 u of the exact elsewhere
 * (3 u absolute near x = 1). */
double sq_log2(double x)
{
    if (!(x > 0.0) || !isfinite(x)) return x == 0.0 ? -INFINITY : (x < 0.0 ? NAN : x);
    int e;
    const double t = log_reduce(x, &e);
    return (double)e + t * 1.44269504088896340736;
}

double sq_log10(double x) { return sq_log(x) * 0.43429448190325182765; }

/* x^y = e^(y ln x): the logarithm's 3 u and the product's rounding reach the result as about
 * (4 |y ln x| + 3 |y|) u relative, the exponential adds 0.51 u. */
double sq_pow(double x, double y)
{
    if (y == 0.0) return 1.0;
    if (!(x >= 0.0) || y != y) return NAN;
    if (x == 0.0) return y > 0.0 ? 0.0 : INFINITY;
    if (isinf(x)) return y > 0.0 ? INFINITY : 0.0;
    return sq_exp(y * sq_log(x));
}

/* x^n by binary powering (repeated squaring), 1 / x^|n| for n < 0: each squaring doubles the relative
 * error before it, so about (|n| + 2 log2 |n| + 1) u (u = 2^-53), as n - 1 multiplications in a row. */
double sq_powi(double x, int n)
{
    unsigned int m = n < 0 ? 0u - (unsigned int)n : (unsigned int)n;
    double r = 1.0, b = x;
    while (m) {
        if (m & 1u) r *= b;
        m >>= 1;
        if (m) b *= b;
    }
    return n < 0 ? 1.0 / r : r;
}

/* the real cube root: c = |x|^(1/3) by sq_pow, then one Newton step c - (c^3 - |x|) / (3 c^2), which
 * squares c's relative error (about 40 u at most) away and leaves the step's roundings: within 1.5 u. */
double sq_cbrt(double x)
{
    if (x == 0.0 || !isfinite(x)) return x;
    double a = fabs(x), scale = 1.0;
    if (a < 0x1p-1000) { a *= 0x1p162; scale = 0x1p-54; }   /* c^3 normal and finite (the scalings exact) */
    else if (a > 0x1p1000) { a *= 0x1p-162; scale = 0x1p54; }
    double c = sq_pow(a, 1.0 / 3.0);
    c = (c - (c * c * c - a) / (3.0 * c * c)) * scale;
    return x < 0.0 ? -c : c;
}

/* sinh x: for |x| < 1 its series x (1 + x^2/3! + ... + x^18/19!) (truncation below 1e-17 relative),
 * else (e^|x| - e^-|x|) / 2 with e^-|x| = 1 / e^|x| (and e^(|x| - ln 2) where e^|x| overflows):
 * within about 2 u of the exact. */
double sq_sinh(double x)
{
    if (x != x) return x;
    const double a = fabs(x);
    double s;
    if (a < 1.0) {
        const double x2 = x * x;
        double p = 1.0 / 121645100408832000.0;   /* 1/19! */
        static const double inv[9] = {1.0 / 355687428096000.0, 1.0 / 1307674368000.0, 1.0 / 6227020800.0,
                                      1.0 / 39916800.0, 1.0 / 362880.0, 1.0 / 5040.0, 1.0 / 120.0, 1.0 / 6.0,
                                      1.0};
        for (int q = 0; q < 9; ++q) p = p * x2 + inv[q];
        return x * p;
    }
    if (a < 709.0) {
        const double e = sq_exp(a);
        s = 0.5 * (e - 1.0 / e);
    } else
        s = sq_exp(a - 0.69314718055994530942);
    return x < 0.0 ? -s : s;
}

/* e^x where |x| > 708 (sq_exp): the scale's exponent would leave the normal range, so the result is
 * formed at a scale 2^-1009 (x > 708: overflow only at the end) or 2^1022 (x < -708: subnormal results,
 * rounded once to their own precision before the scaling, against double rounding), as in ARM's
 * optimized-routines. */
double sq_exp_outside(double tmp, uint64_t sbits, uint64_t ki)
{
    if ((ki & 0x80000000) == 0) {   /* k > 0 */
        sbits -= 1009ull << 52;
        const double scale = sq_exp_asdouble(sbits);
        return 0x1p1009 * (scale + scale * tmp);
    }
    sbits += 1022ull << 52;
    const double scale = sq_exp_asdouble(sbits);
    double y = scale + scale * tmp;
    if (y < 1.0) {
        double lo = scale - y + scale * tmp;
        const double hi = 1.0 + y;
        lo = 1.0 - hi + y + lo;
        y = (hi + lo) - 1.0;
        if (y == 0.0) y = 0.0;   /* +0, not -0 */
    }
    return 0x1p-1022 * y;
}

/* 2^(j/128) = H_j (1 + T_j), j < 128, H_j rounded: entries 2j, 2j + 1 are the bits of T_j and those of
 * H_j less j 2^45 (so that adding k 2^45, k = 128 q + j, multiplies H_j by 2^q); computed with mpmath at
 * 200 bits (tests/test_detmath.py checks sq_exp against mpmath, which checks the table). */
const uint64_t sq_exp_tab[256] = {
    0x0000000000000000ULL, 0x3ff0000000000000ULL, 0x3c9b3b4f1a88bf6eULL, 0x3feff63da9fb3335ULL,
    0xbc7160139cd8dc5dULL, 0x3fefec9a3e778061ULL, 0xbc905e7a108766d1ULL, 0x3fefe315e86e7f85ULL,
    0x3c8cd2523567f613ULL, 0x3fefd9b0d3158574ULL, 0xbc8bce8023f98efaULL, 0x3fefd06b29ddf6deULL,
    0x3c60f74e61e6c861ULL, 0x3fefc74518759bc8ULL, 0x3c90a3e45b33d399ULL, 0x3fefbe3ecac6f383ULL,
    0x3c979aa65d837b6dULL, 0x3fefb5586cf9890fULL, 0x3c8eb51a92fdeffcULL, 0x3fefac922b7247f7ULL,
    0x3c3ebe3d702f9cd1ULL, 0x3fefa3ec32d3d1a2ULL, 0xbc6a033489906e0bULL, 0x3fef9b66affed31bULL,
    0xbc9556522a2fbd0eULL, 0x3fef9301d0125b51ULL, 0xbc5080ef8c4eea55ULL, 0x3fef8abdc06c31ccULL,
    0xbc91c923b9d5f416ULL, 0x3fef829aaea92de0ULL, 0x3c80d3e3e95c55afULL, 0x3fef7a98c8a58e51ULL,
    0xbc801b15eaa59348ULL, 0x3fef72b83c7d517bULL, 0xbc8f1ff055de323dULL, 0x3fef6af9388c8deaULL,
    0x3c8b898c3f1353bfULL, 0x3fef635beb6fcb75ULL, 0xbc96d99c7611eb26ULL, 0x3fef5be084045cd4ULL,
    0x3c9aecf73e3a2f60ULL, 0x3fef54873168b9aaULL, 0xbc8fe782cb86389dULL, 0x3fef4d5022fcd91dULL,
    0x3c8a6f4144a6c38dULL, 0x3fef463b88628cd6ULL, 0x3c807a05b0e4047dULL, 0x3fef3f49917ddc96ULL,
    0x3c968efde3a8a894ULL, 0x3fef387a6e756238ULL, 0x3c875e18f274487dULL, 0x3fef31ce4fb2a63fULL,
    0x3c80472b981fe7f2ULL, 0x3fef2b4565e27cddULL, 0xbc96b87b3f71085eULL, 0x3fef24dfe1f56381ULL,
    0x3c82f7e16d09ab31ULL, 0x3fef1e9df51fdee1ULL, 0xbc3d219b1a6fbffaULL, 0x3fef187fd0dad990ULL,
    0x3c8b3782720c0ab4ULL, 0x3fef1285a6e4030bULL, 0x3c6e149289cecb8fULL, 0x3fef0cafa93e2f56ULL,
    0x3c834d754db0abb6ULL, 0x3fef06fe0a31b715ULL, 0x3c864201e2ac744cULL, 0x3fef0170fc4cd831ULL,
    0x3c8fdd395dd3f84aULL, 0x3feefc08b26416ffULL, 0xbc86a3803b8e5b04ULL, 0x3feef6c55f929ff1ULL,
    0xbc924aedcc4b5068ULL, 0x3feef1a7373aa9cbULL, 0xbc9907f81b512d8eULL, 0x3feeecae6d05d866ULL,
    0xbc71d1e83e9436d2ULL, 0x3feee7db34e59ff7ULL, 0xbc991919b3ce1b15ULL, 0x3feee32dc313a8e5ULL,
    0x3c859f48a72a4c6dULL, 0x3feedea64c123422ULL, 0xbc9312607a28698aULL, 0x3feeda4504ac801cULL,
    0xbc58a78f4817895bULL, 0x3feed60a21f72e2aULL, 0xbc7c2c9b67499a1bULL, 0x3feed1f5d950a897ULL,
    0x3c4363ed60c2ac11ULL, 0x3feece086061892dULL, 0x3c9666093b0664efULL, 0x3feeca41ed1d0057ULL,
    0x3c6ecce1daa10379ULL, 0x3feec6a2b5c13cd0ULL, 0x3c93ff8e3f0f1230ULL, 0x3feec32af0d7d3deULL,
    0x3c7690cebb7aafb0ULL, 0x3feebfdad5362a27ULL, 0x3c931dbdeb54e077ULL, 0x3feebcb299fddd0dULL,
    0xbc8f94340071a38eULL, 0x3feeb9b2769d2ca7ULL, 0xbc87deccdc93a349ULL, 0x3feeb6daa2cf6642ULL,
    0xbc78dec6bd0f385fULL, 0x3feeb42b569d4f82ULL, 0xbc861246ec7b5cf6ULL, 0x3feeb1a4ca5d920fULL,
    0x3c93350518fdd78eULL, 0x3feeaf4736b527daULL, 0x3c7b98b72f8a9b05ULL, 0x3feead12d497c7fdULL,
    0x3c9063e1e21c5409ULL, 0x3feeab07dd485429ULL, 0x3c34c7855019c6eaULL, 0x3feea9268a5946b7ULL,
    0x3c9432e62b64c035ULL, 0x3feea76f15ad2148ULL, 0xbc8ce44a6199769fULL, 0x3feea5e1b976dc09ULL,
    0xbc8c33c53bef4da8ULL, 0x3feea47eb03a5585ULL, 0xbc845378892be9aeULL, 0x3feea34634ccc320ULL,
    0xbc93cedd78565858ULL, 0x3feea23882552225ULL, 0x3c5710aa807e1964ULL, 0x3feea155d44ca973ULL,
    0xbc93b3efbf5e2228ULL, 0x3feea09e667f3bcdULL, 0xbc6a12ad8734b982ULL, 0x3feea012750bdabfULL,
    0xbc6367efb86da9eeULL, 0x3fee9fb23c651a2fULL, 0xbc80dc3d54e08851ULL, 0x3fee9f7df9519484ULL,
    0xbc781f647e5a3ecfULL, 0x3fee9f75e8ec5f74ULL, 0xbc86ee4ac08b7db0ULL, 0x3fee9f9a48a58174ULL,
    0xbc8619321e55e68aULL, 0x3fee9feb564267c9ULL, 0x3c909ccb5e09d4d3ULL, 0x3feea0694fde5d3fULL,
    0xbc7b32dcb94da51dULL, 0x3feea11473eb0187ULL, 0x3c94ecfd5467c06bULL, 0x3feea1ed0130c132ULL,
    0x3c65ebe1abd66c55ULL, 0x3feea2f336cf4e62ULL, 0xbc88a1c52fb3cf42ULL, 0x3feea427543e1a12ULL,
    0xbc9369b6f13b3734ULL, 0x3feea589994cce13ULL, 0xbc805e843a19ff1eULL, 0x3feea71a4623c7adULL,
    0xbc94d450d872576eULL, 0x3feea8d99b4492edULL, 0x3c90ad675b0e8a00ULL, 0x3feeaac7d98a6699ULL,
    0x3c8db72fc1f0eab4ULL, 0x3feeace5422aa0dbULL, 0xbc65b6609cc5e7ffULL, 0x3feeaf3216b5448cULL,
    0x3c7bf68359f35f44ULL, 0x3feeb1ae99157736ULL, 0xbc93091fa71e3d83ULL, 0x3feeb45b0b91ffc6ULL,
    0xbc5da9b88b6c1e29ULL, 0x3feeb737b0cdc5e5ULL, 0xbc6c23f97c90b959ULL, 0x3feeba44cbc8520fULL,
    0xbc92434322f4f9aaULL, 0x3feebd829fde4e50ULL, 0xbc85ca6cd7668e4bULL, 0x3feec0f170ca07baULL,
    0x3c71affc2b91ce27ULL, 0x3feec49182a3f090ULL, 0x3c6dd235e10a73bbULL, 0x3feec86319e32323ULL,
    0xbc87c50422622263ULL, 0x3feecc667b5de565ULL, 0x3c8b1c86e3e231d5ULL, 0x3feed09bec4a2d33ULL,
    0xbc91bbd1d3bcbb15ULL, 0x3feed503b23e255dULL, 0x3c90cc319cee31d2ULL, 0x3feed99e1330b358ULL,
    0x3c8469846e735ab3ULL, 0x3feede6b5579fdbfULL, 0xbc82dfcd978e9db4ULL, 0x3feee36bbfd3f37aULL,
    0x3c8c1a7792cb3387ULL, 0x3feee89f995ad3adULL, 0xbc907b8f4ad1d9faULL, 0x3feeee07298db666ULL,
    0xbc55c3d956dcaebaULL, 0x3feef3a2b84f15fbULL, 0xbc90a40e3da6f640ULL, 0x3feef9728de5593aULL,
    0xbc68d6f438ad9334ULL, 0x3feeff76f2fb5e47ULL, 0xbc91eee26b588a35ULL, 0x3fef05b030a1064aULL,
    0x3c74ffd70a5fddcdULL, 0x3fef0c1e904bc1d2ULL, 0xbc91bdfbfa9298acULL, 0x3fef12c25bd71e09ULL,
    0x3c736eae30af0cb3ULL, 0x3fef199bdd85529cULL, 0x3c8ee3325c9ffd94ULL, 0x3fef20ab5fffd07aULL,
    0x3c84e08fd10959acULL, 0x3fef27f12e57d14bULL, 0x3c63cdaf384e1a67ULL, 0x3fef2f6d9406e7b5ULL,
    0x3c676b2c6c921968ULL, 0x3fef3720dcef9069ULL, 0xbc808a1883ccb5d2ULL, 0x3fef3f0b555dc3faULL,
    0xbc8fad5d3ffffa6fULL, 0x3fef472d4a07897cULL, 0xbc900dae3875a949ULL, 0x3fef4f87080d89f2ULL,
    0x3c74a385a63d07a7ULL, 0x3fef5818dcfba487ULL, 0xbc82919e2040220fULL, 0x3fef60e316c98398ULL,
    0x3c8e5a50d5c192acULL, 0x3fef69e603db3285ULL, 0x3c843a59ac016b4bULL, 0x3fef7321f301b460ULL,
    0xbc82d52107b43e1fULL, 0x3fef7c97337b9b5fULL, 0xbc892ab93b470dc9ULL, 0x3fef864614f5a129ULL,
    0x3c74b604603a88d3ULL, 0x3fef902ee78b3ff6ULL, 0x3c83c5ec519d7271ULL, 0x3fef9a51fbc74c83ULL,
    0xbc8ff7128fd391f0ULL, 0x3fefa4afa2a490daULL, 0xbc8dae98e223747dULL, 0x3fefaf482d8e67f1ULL,
    0x3c8ec3bc41aa2008ULL, 0x3fefba1bee615a27ULL, 0x3c842b94c3a9eb32ULL, 0x3fefc52b376bba97ULL,
    0x3c8a64a931d185eeULL, 0x3fefd0765b6e4540ULL, 0xbc8e37bae43be3edULL, 0x3fefdbfdad9cbe14ULL,
    0x3c77893b4d91cd9dULL, 0x3fefe7c1819e90d8ULL, 0x3c5305c14160cc89ULL, 0x3feff3c22b8f71f1ULL,
};
