/* The C hosts' argument checks (native_host.c, native_host3.c, vehicle_host.c): a bad argument is
 * exit status 1 with a message naming it, before anything is loaded or run. Found by a review: an
 * infinite STOP ran "-9223372036854775808 steps" and exited 0, a VR_OUT "abc" read value
 * reference 0 sixteen times, and a STOP that is not a whole number of STEPs made the host step past
 * its own stop time. */
#ifndef HOST_ARGS_H
#define HOST_ARGS_H
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define HOST_MAX_ROWS 100000000L   /* recorded rows (steps + 1) x instances: every row is kept in memory */

/* STEP and STOP [s]: finite and > 0, STOP a whole number of STEPs (to 1e-9), at most HOST_MAX_ROWS
 * rows for `instances` instances. Writes the number of steps. 0, or 1 with a message. */
static int host_steps(const char *step_s, const char *stop_s, int instances, double *step, double *stop, long *nsteps)
{
    char *e1, *e2;
    *step = strtod(step_s, &e1);
    *stop = strtod(stop_s, &e2);
    if (*e1 || !isfinite(*step) || !(*step > 0)) {
        fprintf(stderr, "host: STEP = %s is not a finite number of seconds > 0\n", step_s);
        return 1;
    }
    if (*e2 || !isfinite(*stop) || !(*stop > 0)) {
        fprintf(stderr, "host: STOP = %s is not a finite number of seconds > 0\n", stop_s);
        return 1;
    }
    double r = *stop / *step, k = floor(r + 0.5);
    if (!((k + 1.0) * (double)(instances > 0 ? instances : 1) <= (double)HOST_MAX_ROWS)) {
        fprintf(stderr, "host: STOP / STEP = %.6g steps: at most %ld recorded rows in all\n", r, HOST_MAX_ROWS);
        return 1;
    }
    if (k < 1.0 || fabs(r - k) > 1e-9 * fmax(1.0, r)) {
        fprintf(stderr, "host: STOP = %s s is not a whole number of STEP = %s s (the last step would end after "
                        "the stop time)\n", stop_s, step_s);
        return 1;
    }
    *nsteps = (long)k;
    return 0;
}

/* VR_OUT: value references as decimal digits separated by commas, 1 to max of them. 0, or 1. */
static int host_vrs(const char *list, unsigned int *vr, int max, int *n)
{
    const char *p = list;
    *n = 0;
    while (*p >= '0' && *p <= '9') {
        char *e;
        unsigned long x = strtoul(p, &e, 10);
        if (*n >= max) {
            fprintf(stderr, "host: VR_OUT = %s: at most %d value references\n", list, max);
            return 1;
        }
        vr[(*n)++] = (unsigned int)x;
        p = e;
        if (*p != ',') break;
        ++p;
    }
    if (*n < 1 || *p != 0 || p[-1] == ',') {
        fprintf(stderr, "host: VR_OUT = %s is not a comma-separated list of value references (digits)\n", list);
        return 1;
    }
    return 0;
}

#endif
