/* Discrete Fourier transform of the monitor window, any length n >= 1:
 *     X_k = sum_{j<n} x_j exp(-2 pi i j k / n),
 * by a recursive mixed-radix (decimation in time) Cooley-Tukey FFT over the prime factors
 * of n (radix 4 first, then 2, 3, 5, ..., a direct DFT for a large prime factor). A real
 * signal of even length n is transformed as the complex signal z_j = x_2j + i x_2j+1 of
 * length M = n/2:  X_k = E_k + W_n^k O_k,  E_k = (Z_k + conj Z_(M-k)) / 2,
 * O_k = (Z_k - conj Z_(M-k)) / 2i  (Z_M = Z_0).
 * Written by hand: the FMU must link it statically for linux64 and win64 from the project's
 * own sources; FFTW (GPL) would impose its licence on the FMU, and the monitor window
 * (1000 samples by default, one transform every 10 ms of simulated time) needs nothing faster
 * than a plan with its twiddle and DFT index tables, and radix-2, 4 and 5 butterflies.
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
    int *widx[64];            /* per factor r other than 2 and 4: W_r^(q s) as indices into the table (r x r), set in the plan */
    struct sq_fft *half;      /* plan of n/2 for real input (n even), or NULL */
} sq_fft;

/* Plan for length n; returns 0, or -1 when out of memory. */
int sq_fft_init(sq_fft *p, int n);
void sq_fft_free(sq_fft *p);

/* Complex transform of (xr, xi) into (yr, yi), all of length n, not overlapping. */
void sq_fft_complex(const sq_fft *p, const double *xr, const double *xi, double *yr, double *yi);

/* |X_k|^2, k = 0..n/2, of a real signal x (length n): out has n/2 + 1 entries. */
void sq_fft_power(const sq_fft *p, const double *x, double *out);

#endif
