/* A vehicle's wheels in one plain FMI 2.0 host: W instances of the native wheel FMU stepped in
 * lock step over T threads (POSIX threads), no Python anywhere.
 *
 * Build (Linux): gcc -O2 -Wall -pthread -o vehicle_host vehicle_host.c -I<fmpy>/c-code -ldl -lm
 *
 * Usage: vehicle_host BINARY GUID STEP STOP WHEELS THREADS OUTFILE VR_OUT[,VR_OUT...] [START ...]
 *   BINARY, GUID, STEP, STOP, VR_OUT as native_host.c; the library is loaded once and every
 *            wheel is its own instance ("wheel0", "wheel1", ...)
 *   WHEELS   number of instances; THREADS: worker threads, wheel w on thread w mod THREADS
 *   OUTFILE  "w t y1 y2 ..." lines (%.17g) of every wheel and communication point ("-": stdout,
 *            "none": not written)
 *   START    start values before initialization, for every wheel: rVR=real or sVR=string; for
 *            wheel k only: k:rVR=real or k:sVR=string
 *
 * A communication step is a master's: every thread steps its wheels from t to t + STEP and reads
 * their outputs, then all threads meet at a barrier before the next step (where a vehicle
 * model would exchange inputs; the barrier spins, so THREADS should not exceed the free cores). Prints the wall-clock time of the stepping (set-up excluded) and
 * the real-time factor of the vehicle, STOP / wall.
 *
 * Exit codes: 0 ok, 1 usage, 2 load error, 3 an FMI call failed, 4 output file error.
 */
#include <dlfcn.h>
#include <limits.h>
#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fmi2Functions.h"
#include "host_args.h"

#define MAX_OUT 16
#define MAX_WHEELS 64

static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status, fmi2String category,
                   fmi2String message, ...)
{
    (void)env;
    va_list ap;
    va_start(ap, message);
    fprintf(stderr, "[%s][%d][%s] ", instance ? instance : "", (int)status, category ? category : "");
    vfprintf(stderr, message, ap);
    fputc('\n', stderr);
    va_end(ap);
}

typedef struct {
    fmi2DoStepTYPE *doStep;
    fmi2GetRealTYPE *getReal;
    fmi2Component c[MAX_WHEELS];
    int wheels, threads, nout;
    long nsteps;
    double step;
    fmi2ValueReference vro[MAX_OUT];
    double *rows;                 /* wheels x (nsteps + 1) x nout */
    int arrived, sense;           /* the spinning barrier (below) */
    long failed_at;               /* the first step of a failed call (LONG_MAX: none); all stop at its barrier */
} vehicle;

typedef struct { vehicle *v; int id; } worker_arg;

/* A sense-reversing barrier that spins: a communication step of a few tens of microseconds
 * is too short for a sleeping barrier (pthread_barrier_wait), whose wake-up costs about as much. */
static void barrier_wait(vehicle *v, int *local_sense)
{
    *local_sense = !*local_sense;
    if (__atomic_add_fetch(&v->arrived, 1, __ATOMIC_ACQ_REL) == v->threads) {
        __atomic_store_n(&v->arrived, 0, __ATOMIC_RELAXED);
        __atomic_store_n(&v->sense, *local_sense, __ATOMIC_RELEASE);
    } else
        while (__atomic_load_n(&v->sense, __ATOMIC_ACQUIRE) != *local_sense) {
#if defined(__x86_64__) || defined(__i386__)
            __builtin_ia32_pause();
#endif
        }
}

static double *row(vehicle *v, int w, long k) { return v->rows + ((size_t)w * (size_t)(v->nsteps + 1) + (size_t)k) * (size_t)v->nout; }

static void *worker(void *p)
{
    worker_arg *a = p;
    vehicle *v = a->v;
    int sense = 0;
    for (long k = 1; k <= v->nsteps; ++k) {
        double t = (double)(k - 1) * v->step;
        for (int w = a->id; w < v->wheels && __atomic_load_n(&v->failed_at, __ATOMIC_SEQ_CST) > k; w += v->threads) {
            fmi2Status s = v->doStep(v->c[w], t, v->step, fmi2True);
            if (s == fmi2OK || s == fmi2Warning) s = v->getReal(v->c[w], v->vro, (size_t)v->nout, row(v, w, k));
            if (s != fmi2OK && s != fmi2Warning) {
                fprintf(stderr, "host: wheel%d at t = %g s: status %d\n", w, t, (int)s);
                long cur = __atomic_load_n(&v->failed_at, __ATOMIC_SEQ_CST);   /* keep the first step that failed */
                while (k < cur && !__atomic_compare_exchange_n(&v->failed_at, &cur, k, 0, __ATOMIC_SEQ_CST,
                                                               __ATOMIC_SEQ_CST)) {}
            }
        }
        barrier_wait(v, &sense);
        /* stop after the barrier of the step that failed: a failure in the next step (another thread may
         * already be in it) must not stop this thread one barrier early, which left the other waiting */
        if (__atomic_load_n(&v->failed_at, __ATOMIC_SEQ_CST) <= k) break;
    }
    return NULL;
}

static int set_start(fmi2SetRealTYPE *setReal, fmi2SetStringTYPE *setString, fmi2Component c, const char *spec)
{
    char kind = spec[0];
    const char *eq = strchr(spec, '=');
    if (!eq || (kind != 'r' && kind != 's')) { fprintf(stderr, "host: bad start value %s\n", spec); return 1; }
    fmi2ValueReference vr = (fmi2ValueReference)strtoul(spec + 1, NULL, 10);
    fmi2Status s;
    if (kind == 'r') { fmi2Real x = strtod(eq + 1, NULL); s = setReal(c, &vr, 1, &x); }
    else { fmi2String str = eq + 1; s = setString(c, &vr, 1, &str); }
    return s == fmi2OK || s == fmi2Warning ? 0 : 3;
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

#define SYM(T, name)                                                              \
    T *name = (T *)dlsym(lib, #name);                                             \
    if (!name) { fprintf(stderr, "host: symbol %s missing\n", #name); return 2; }

int main(int argc, char **argv)
{
    if (argc < 9) {
        fprintf(stderr, "usage: %s BINARY GUID STEP STOP WHEELS THREADS OUTFILE VR_OUT[,...] [[k:]rVR=x|[k:]sVR=s ...]\n",
                argv[0]);
        return 1;
    }
    static vehicle v;
    const char *binary = argv[1], *guid = argv[2], *outfile = argv[7];
    double stop;
    char *e1, *e2;
    v.wheels = (int)strtol(argv[5], &e1, 10);
    v.threads = (int)strtol(argv[6], &e2, 10);
    v.failed_at = LONG_MAX;
    if (*e1 || *e2 || v.wheels < 1 || v.wheels > MAX_WHEELS || v.threads < 1 || v.threads > MAX_WHEELS) {
        fprintf(stderr, "host: WHEELS = %s and THREADS = %s: whole numbers in [1, %d]\n", argv[5], argv[6], MAX_WHEELS);
        return 1;
    }
    if (host_steps(argv[3], argv[4], v.wheels, &v.step, &stop, &v.nsteps) || host_vrs(argv[8], v.vro, MAX_OUT, &v.nout))
        return 1;
    for (int i = 9; i < argc; ++i) {   /* a k: prefix names a wheel: digits, then ':' */
        const char *spec = argv[i], *colon = strchr(spec, ':'), *eq = strchr(spec, '=');
        if (colon && eq && colon < eq) {
            char *e;
            long k = strtol(spec, &e, 10);
            if (e != colon || e == spec || k < 0 || k >= v.wheels) {
                fprintf(stderr, "host: start value %s: the prefix before ':' is not a wheel 0..%d\n", spec, v.wheels - 1);
                return 1;
            }
        }
    }
    if (v.threads > v.wheels) v.threads = v.wheels;
    FILE *out = NULL;   /* opened before the run: fail early */
    if (strcmp(outfile, "none") != 0) {
        out = strcmp(outfile, "-") == 0 ? stdout : fopen(outfile, "w");
        if (!out) { fprintf(stderr, "host: cannot write OUTFILE %s\n", outfile); return 4; }
    }
    v.rows = calloc((size_t)v.wheels * (size_t)(v.nsteps + 1) * (size_t)v.nout, sizeof(double));
    if (!v.rows) { fprintf(stderr, "host: out of memory for %ld rows\n", v.nsteps + 1); return 3; }
    void *lib = dlopen(binary, RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "host: cannot load %s\n", binary); return 2; }
    SYM(fmi2InstantiateTYPE, fmi2Instantiate)
    SYM(fmi2FreeInstanceTYPE, fmi2FreeInstance)
    SYM(fmi2SetupExperimentTYPE, fmi2SetupExperiment)
    SYM(fmi2EnterInitializationModeTYPE, fmi2EnterInitializationMode)
    SYM(fmi2ExitInitializationModeTYPE, fmi2ExitInitializationMode)
    SYM(fmi2SetRealTYPE, fmi2SetReal)
    SYM(fmi2SetStringTYPE, fmi2SetString)
    SYM(fmi2GetRealTYPE, fmi2GetReal)
    SYM(fmi2DoStepTYPE, fmi2DoStep)
    SYM(fmi2TerminateTYPE, fmi2Terminate)
    v.doStep = fmi2DoStep;
    v.getReal = fmi2GetReal;
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    int rc = 0, made = 0;
    for (int w = 0; w < v.wheels && !rc; ++w) {
        char name[32];
        snprintf(name, sizeof name, "wheel%d", w);
        v.c[w] = fmi2Instantiate(name, fmi2CoSimulation, guid, "", &cb, fmi2False, fmi2False);
        if (!v.c[w]) { fprintf(stderr, "host: fmi2Instantiate failed\n"); rc = 3; break; }
        ++made;
        for (int i = 9; i < argc && !rc; ++i) {
            const char *spec = argv[i], *colon = strchr(spec, ':');
            if (colon && colon < strchr(spec, '=')) {   /* k:rVR=x, for wheel k only */
                if (atoi(spec) != w) continue;
                spec = colon + 1;
            }
            rc = set_start(fmi2SetReal, fmi2SetString, v.c[w], spec);
        }
        if (!rc && (fmi2SetupExperiment(v.c[w], fmi2False, 0.0, 0.0, fmi2True, stop) > fmi2Warning
                    || fmi2EnterInitializationMode(v.c[w]) > fmi2Warning
                    || fmi2ExitInitializationMode(v.c[w]) > fmi2Warning
                    || fmi2GetReal(v.c[w], v.vro, (size_t)v.nout, row(&v, w, 0)) > fmi2Warning))
            rc = 3;
    }
    double wall = 0.0;
    if (!rc) {
        pthread_t tid[MAX_WHEELS];
        worker_arg args[MAX_WHEELS];
        double t0 = now();
        for (int j = 1; j < v.threads; ++j) {
            args[j] = (worker_arg){&v, j};
            pthread_create(&tid[j], NULL, worker, &args[j]);
        }
        args[0] = (worker_arg){&v, 0};
        worker(&args[0]);   /* the main thread is worker 0 */
        for (int j = 1; j < v.threads; ++j) pthread_join(tid[j], NULL);
        wall = now() - t0;
        if (v.failed_at != LONG_MAX) rc = 3;
    }
    for (int w = 0; w < made; ++w) {
        if (!rc) fmi2Terminate(v.c[w]);
        fmi2FreeInstance(v.c[w]);
    }
    dlclose(lib);
    if (!rc && out) {
        for (int w = 0; w < v.wheels; ++w)
            for (long k = 0; k <= v.nsteps; ++k) {
                fprintf(out, "%d %.17g", w, (double)k * v.step);
                for (int j = 0; j < v.nout; ++j) fprintf(out, " %.17g", row(&v, w, k)[j]);
                fputc('\n', out);
            }
        if (out != stdout) fclose(out);
    }
    free(v.rows);
    if (!rc) printf("host: %d wheels on %d thread(s), %ld steps, wall %.6f s, real-time factor %.2f\n", v.wheels,
                    v.threads, v.nsteps, wall, stop / wall);
    return rc;
}
