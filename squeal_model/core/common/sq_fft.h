/* Discrete Fourier transform of the monitor window, any length n >= 1:
 *     X_k = sum_{j<n} x_j exp(-2 pi i j k / n),
 * by a mixed-radix decimation-in-time Cooley-Tukey FFT over the prime factors of n (radix 4
 * first, then 2, 3, 5, ..., a direct DFT for a large prime factor), run without recursion: the
 * inputs gathered in digit-reversed order, then one pass per factor from the innermost out,
 *     X[k + s m] = sum_{q<r} W_len^(q k) Y_q[k] W_r^(q s),   len = r m, k < m, s < r,
 * the radix-2, 4 and 5 passes as straight butterflies over contiguous per-pass twiddle tables
 * (the innermost pass, whose twiddles are all 1, fused with the gather), other radices by the
 * direct sum with an index table. A real signal of even length n is transformed as the complex
 * signal z_j = x_2j + i x_2j+1 of length M = n/2:  X_k = E_k + W_n^k O_k,
 * E_k = (Z_k + conj Z_(M-k)) / 2,  O_k = (Z_k - conj Z_(M-k)) / 2i  (Z_M = Z_0).
 * Written by hand: the FMU must link it statically for linux64 and win64 from the project's
 * own sources; FFTW (GPL) would impose its licence on the FMU, and the monitor window
 * (1000 samples by default: 500 = 2 x 5^3 complex points, one transform every 10 ms of
 * simulated time) needs nothing beyond a precomputed plan and these butterflies.
 * The tests compare it with numpy.fft.
 */
#ifndef SQ_FFT_H
#define SQ_FFT_H

typedef struct sq_fft {
    int n;
    int nfactors;
    int factors[64];
    double *tw_re, *tw_im;    /* exp(-2 pi i k / n), k < n */
    double *work_re, *work_im;   /* n each */
    int *perm;                /* input index of each leaf of the decimation in time, in order (n) */
    int *widx[64];            /* per factor r other than 2, 4 and 5: W_r^(q s) as indices into the table (r x r) */
    double *ptw[64];          /* per factor r = 2, 4, 5 (not the innermost): the pass's twiddles
                                 W_len^(q k), re at [(q-1) m + k], im (r-1) m further on */
    struct sq_fft *half;      /* plan of n/2 for real input (n even), or NULL */
} sq_fft;

/* Plan for length n; returns 0, or -1 when out of memory. */
int sq_fft_init(sq_fft *p, int n);
void sq_fft_free(sq_fft *p);

/* Complex transform of (xr, xi) into (yr, yi), all of length n, not overlapping. */
void sq_fft_complex(const sq_fft *p, const double *xr, const double *xi, double *yr, double *yi);

/* |X_k|^2, k = 0..n/2, of a real signal x (length n): out has n/2 + 1 entries. */
void sq_fft_power(const sq_fft *p, const double *x, double *out);

/* The same of the Hann-windowed deviation x'_j = (x_j - mean) w_j of x (the monitor's window,
 * without a pass to form x'). */
void sq_fft_power_windowed(const sq_fft *p, const double *x, double mean, const double *w, double *out);

#endif
