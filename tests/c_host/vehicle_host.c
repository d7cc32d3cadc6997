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
#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fmi2Functions.h"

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
    int failed;                   /* set by any thread on a failed call; all stop at the next barrier */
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
        for (int w = a->id; w < v->wheels && !v->failed; w += v->threads) {
            fmi2Status s = v->doStep(v->c[w], t, v->step, fmi2True);
            if (s == fmi2OK || s == fmi2Warning) s = v->getReal(v->c[w], v->vro, (size_t)v->nout, row(v, w, k));
            if (s != fmi2OK && s != fmi2Warning) {
                fprintf(stderr, "host: wheel%d at t = %g s: status %d\n", w, t, (int)s);
                __atomic_store_n(&v->failed, 1, __ATOMIC_SEQ_CST);
            }
        }
        barrier_wait(v, &sense);
        if (__atomic_load_n(&v->failed, __ATOMIC_SEQ_CST)) break;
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
    double stop = strtod(argv[4], NULL);
    v.step = strtod(argv[3], NULL);
    v.wheels = atoi(argv[5]);
    v.threads = atoi(argv[6]);
    for (char *p = argv[8]; *p && v.nout < MAX_OUT; ) {
        v.vro[v.nout++] = (fmi2ValueReference)strtoul(p, &p, 10);
        if (*p == ',') ++p;
    }
    if (!(v.step > 0) || !(stop > 0) || v.wheels < 1 || v.wheels > MAX_WHEELS || v.threads < 1 || v.nout < 1) {
        fprintf(stderr, "host: bad arguments (WHEELS 1..%d, THREADS >= 1)\n", MAX_WHEELS);
        return 1;
    }
    if (v.threads > v.wheels) v.threads = v.wheels;
    v.nsteps = (long)floor(stop / v.step + 0.5);
    v.rows = calloc((size_t)v.wheels * (size_t)(v.nsteps + 1) * (size_t)v.nout, sizeof(double));
    if (!v.rows) return 3;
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
        if (v.failed) rc = 3;
    }
    for (int w = 0; w < made; ++w) {
        if (!rc) fmi2Terminate(v.c[w]);
        fmi2FreeInstance(v.c[w]);
    }
    dlclose(lib);
    if (!rc && strcmp(outfile, "none") != 0) {
        FILE *out = strcmp(outfile, "-") == 0 ? stdout : fopen(outfile, "w");
        if (!out) { free(v.rows); return 4; }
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
