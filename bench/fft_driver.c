/* Bench driver of the monitor's FFT (bench/bench_monitor.py): the power spectrum of an N-sample
 * signal (a fixed pseudo-random one) through sq_fft_power, CALLS calls timed per batch, best of
 * BATCHES batches; prints the best time per call [us] and writes the spectrum (N/2 + 1 doubles) to
 * OUT, so that two revisions' FFTs can be compared bit for bit. Compiled against the sources of
 * the FFT under test (today's, or an earlier revision's). */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "sq_fft.h"

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

int main(int argc, char **argv)
{
    if (argc < 5) { fprintf(stderr, "usage: %s N CALLS BATCHES OUT\n", argv[0]); return 1; }
    int n = atoi(argv[1]), calls = atoi(argv[2]), batches = atoi(argv[3]);
    if (n < 1 || calls < 1 || batches < 1) { fprintf(stderr, "N, CALLS, BATCHES must be >= 1\n"); return 1; }
    sq_fft p;
    double *x = malloc(sizeof(double) * (size_t)n), *o = malloc(sizeof(double) * (size_t)(n / 2 + 1));
    if (!x || !o || sq_fft_init(&p, n)) { fprintf(stderr, "out of memory\n"); return 2; }
    unsigned long long s = 88172645463325252ULL;   /* xorshift64: the same signal for every build */
    for (int i = 0; i < n; ++i) {
        s ^= s << 13; s ^= s >> 7; s ^= s << 17;
        x[i] = (double)(s >> 11) / 9007199254740992.0 - 0.5;
    }
    double best = 1e30, check = 0.0;
    for (int b = 0; b < batches; ++b) {
        double t0 = now();
        for (int c = 0; c < calls; ++c) { sq_fft_power(&p, x, o); check += o[c % (n / 2 + 1)]; }
        double t = (now() - t0) / calls;
        if (t < best) best = t;
    }
    FILE *f = fopen(argv[4], "wb");
    if (!f || fwrite(o, sizeof(double), (size_t)(n / 2 + 1), f) != (size_t)(n / 2 + 1)) return 3;
    fclose(f);
    printf("%.6f %.17g\n", best * 1e6, check);
    sq_fft_free(&p);
    free(x);
    free(o);
    return 0;
}
