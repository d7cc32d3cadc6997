/* Private to the step loops (sq_step.c: newmark and exponential; sq_hermite.c: the Hermite hold):
 * the four-lane vector type and the monitor ring of block means they share. Not part of the
 * core's interface. */
#ifndef SQ_STEP_IMPL_H
#define SQ_STEP_IMPL_H
#include <string.h>

#include "sq_loop.h"

/* Four lanes of doubles (GCC/clang vector extension): on AVX2 one register, on SSE2 or NEON two;
 * the arithmetic per lane is the same, so are the results. */
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wpsabi"   /* static inline helpers only: no ABI crosses */
#endif
typedef double v4d __attribute__((vector_size(32)));
static inline v4d load4(const double *p) { v4d v; memcpy(&v, p, sizeof v); return v; }
static inline void store4(double *p, v4d v) { memcpy(p, &v, sizeof v); }

/* Sum over the modes of a[i] * b[i] in the loops' four lanes, (l0 + l1) + (l2 + l3) (sq_dot). */
static inline double sq_dot4(int n, const double *a, const double *b)
{
    double l[4] = {0.0, 0.0, 0.0, 0.0};
    int i = 0;
    for (; i + 4 <= n; i += 4)
        for (int j = 0; j < 4; ++j) l[j] += a[i + j] * b[i + j];
    for (; i < n; ++i) l[i & 3] += a[i] * b[i];
    return (l[0] + l[1]) + (l[2] + l[3]);
}

/* The SIMD code paths (sq_step.c): an AVX2 clone on x86-64 with GCC, else the portable one only. */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define SQ_HAVE_AVX2_PATH 1
#define SQ_AVX2 __attribute__((target("avx2")))
#else
#define SQ_HAVE_AVX2_PATH 0
#endif

/* The monitor's ring of 50 us block means of w and w^2 (sq_wheel.h), with the running sum of
 * the block mean squares, re-summed exactly once per wrap so that it does not drift. */
typedef struct {
    long long blk_len, ring_len, bcount, rpos, rfilled;
    double bsum, bsq, rsum;
    double *ring;
} sq_ring_acc;

static inline __attribute__((always_inline)) void sq_ring_push(sq_ring_acc *a, double w)
{
    a->bsum += w; a->bsq += w * w;
    if (++a->bcount == a->blk_len) {
        double ms = a->bsq / (double)a->blk_len;
        a->rsum += ms - (a->rfilled >= a->ring_len ? a->ring[a->ring_len + a->rpos] : 0.0);
        a->ring[a->rpos] = a->bsum / (double)a->blk_len;
        a->ring[a->ring_len + a->rpos] = ms;
        ++a->rfilled;
        if (++a->rpos >= a->ring_len) {   /* wrapped: re-sum exactly once per wrap, no drift of the running sum */
            a->rpos = 0;
            a->rsum = 0.0;
            for (long long j = 0; j < a->ring_len; ++j) a->rsum += a->ring[a->ring_len + j];
        }
        a->bcount = 0; a->bsum = 0.0; a->bsq = 0.0;
    }
}

static inline void sq_ring_load(sq_ring_acc *a, const sq_loop *L)
{
    const double *sc = L->sc;
    a->blk_len = L->blk_len; a->ring_len = L->ring_len; a->ring = L->ring;
    a->bcount = (long long)sc[SC_BCOUNT]; a->rpos = (long long)sc[SC_RPOS]; a->rfilled = (long long)sc[SC_RFILLED];
    a->bsum = sc[SC_BSUM]; a->bsq = sc[SC_BSQ]; a->rsum = sc[SC_RSUM];
}

static inline void sq_ring_store(const sq_ring_acc *a, double *sc)
{
    sc[SC_BCOUNT] = (double)a->bcount; sc[SC_BSUM] = a->bsum; sc[SC_BSQ] = a->bsq;
    sc[SC_RPOS] = (double)a->rpos; sc[SC_RFILLED] = (double)a->rfilled; sc[SC_RSUM] = a->rsum;
}

#endif
