/* Bench driver of the core's step loop (bench/bench_speed.py): reads a state dump, runs
 * sq_advance over NSTEPS steps REPEAT times from the same start and prints the best wall time,
 * the final w and the Newton evaluations per step. MODE: "rec" (default) records (u, w, F) every
 * step as simulate() does at output_interval = dt; "ring" records nothing and keeps the
 * monitor's ring of 50 us block means over 0.05 s, as the FMU does; "none" neither.
 * Compiled against the sources of the core under test (today's, or an earlier revision's). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "sq_step.h"

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

int main(int argc, char **argv)
{
    if (argc < 5) { fprintf(stderr, "usage: %s DUMP SCHEME NSTEPS REPEAT [rec|ring|none]\n", argv[0]); return 1; }
    const char *mode = argc > 5 ? argv[5] : "rec";
    FILE *f = fopen(argv[1], "rb");
    if (!f) return 2;
    static double buf[1 << 16];
    size_t got = fread(buf, sizeof(double), sizeof buf / sizeof buf[0], f);
    fclose(f);
    /* n, rows, nsc, Ga, Gb, h, mu0, kappa, lam, s0, inv_v, load, f22, fref, coef[rows*n], Q[n], V[n], sc[nsc] */
    int n = (int)buf[0], rows = (int)buf[1], nsc = (int)buf[2];
    if (got < 14 || rows > SQ_COEF_ROWS || nsc > SC_LEN) { fprintf(stderr, "bad dump\n"); return 3; }
    const double *hd = buf + 3, *coef_in = buf + 14, *Q0 = coef_in + (size_t)rows * n, *V0 = Q0 + n, *sc0 = V0 + n;
    int scheme = atoi(argv[2]);
    long long nsteps = atoll(argv[3]);
    int repeat = atoi(argv[4]);
    double *coef = calloc((size_t)SQ_COEF_ROWS * n, sizeof(double));
    double *Q = malloc(sizeof(double) * n), *V = malloc(sizeof(double) * n), sc[SC_LEN];
    double *rec = malloc(sizeof(double) * 3 * (size_t)nsteps);
    double *ring = calloc(2 * 1000, sizeof(double));
    memcpy(coef, coef_in, sizeof(double) * (size_t)rows * n);
    double best = 1e300, w = 0.0, newton = 0.0;
    for (int r = 0; r < repeat; ++r) {
        memcpy(Q, Q0, sizeof(double) * n);
        memcpy(V, V0, sizeof(double) * n);
        memset(sc, 0, sizeof sc);
        memcpy(sc, sc0, sizeof(double) * nsc);
        sq_loop L;
        memset(&L, 0, sizeof L);
        L.n = n; L.coef = coef; L.Ga = hd[0]; L.Gb = hd[1]; L.h = hd[2]; L.scheme = scheme;
        L.mu0 = hd[3]; L.kappa = hd[4]; L.lam = hd[5]; L.Q = Q; L.V = V; L.sc = sc;
        if (strcmp(mode, "rec") == 0) { L.rec_every = 1; L.rec_cap = nsteps; L.rec = rec; }
        if (strcmp(mode, "ring") == 0) {
            L.blk_len = (long long)(50e-6 / hd[2] + 0.5); if (L.blk_len < 1) L.blk_len = 1;
            L.ring_len = (long long)(0.05 / (L.blk_len * hd[2]) + 0.5); if (L.ring_len > 1000) L.ring_len = 1000;
            L.ring = ring;
            memset(ring, 0, sizeof(double) * 2000);
        }
#ifdef SQ_HAS_SIMD_CHOICE
        L.simd = sq_simd_choice();
#endif
#ifdef SQ_PACK_ROWS   /* a core whose Hermite loop reads the packed blocks (sq_step.h) */
        static double *pk;
        if (!pk) pk = calloc((size_t)sq_pack_len(n), sizeof(double));
        L.pk = pk;
        sq_loop_pack(&L);
#endif
        double t0 = now();
        long long done = sq_advance(&L, nsteps, hd[6], hd[7], hd[8], hd[9], hd[10]);
        double t = now() - t0;
        if (done != nsteps) { fprintf(stderr, "run stopped at step %lld\n", done); return 4; }
        if (t < best) best = t;
        w = sc[SC_W];
        newton = sc[SC_NEWTON];
    }
    printf("%.9f %.17g %.6f\n", best, w, newton / (double)nsteps);
    return 0;
}
