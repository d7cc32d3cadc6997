/* Elementary functions the monitor's outputs depend on, written with IEEE additions, multiplications
 * and divisions only (and frexp, which is exact), so that they give the same bits with every C
 * runtime: glibc's, mingw-w64's and Microsoft's cos, sin, log and log10 differ in the last bits for
 * some arguments, which made the monitor's spectrum and sound power levels of a win64 build differ
 * from linux64 for some monitor windows. Accurate to a few units of the last place (sq_detmath.c);
 * tests/test_core.py checks them against mpmath. */
#ifndef SQ_DETMATH_H
#define SQ_DETMATH_H

/* cos(2 pi k / n) and sin(2 pi k / n), n >= 1: the FFT's twiddles and the Hann window. */
void sq_cos_sin_2pi(long long k, long long n, double *c, double *s);

/* ln x and log10 x: the peak's interpolation and the sound power levels. */
double sq_log(double x);
double sq_log10(double x);

#endif
