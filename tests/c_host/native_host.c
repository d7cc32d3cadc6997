/* A plain FMI 2.0 co-simulation host for the native squeal_model FMU: no Python anywhere.
 *
 * Build (Linux):   gcc -O2 -Wall -o native_host native_host.c -I<fmpy>/c-code -ldl -lm
 * Build (Windows): x86_64-w64-mingw32-gcc -O2 -Wall -o native_host.exe native_host.c -I<fmpy>/c-code
 *
 * Usage: native_host BINARY GUID STEP STOP OUTFILE REPEAT VR_OUT[,VR_OUT...] [START ...]
 *   BINARY   the FMU's binaries/linux64/CurveSquealWheel.so (or win64/...dll)
 *   GUID     the guid of its modelDescription.xml
 *   STEP     communication step [s]; STOP: stop time [s] (start time 0)
 *   OUTFILE  "t y1 y2 ..." lines (%.17g) of the last repetition ("-": stdout)
 *   REPEAT   load, instantiate, run, free and unload the FMU this many times
 *   VR_OUT   value references of the Real outputs to write
 *   START    start values before initialization: rVR=real, sVR=string or bVR=0|1 (a Boolean)
 *
 * Exit codes: 0 ok, 1 usage, 2 load error, 3 an FMI call failed, 4 output file error,
 * 5 repetitions disagree (the FMU must give the same numbers every time).
 */
#include <math.h>
#include <stdarg.h>
#include <time.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef _WIN32
#include <windows.h>
typedef HMODULE lib_t;
static lib_t lib_open(const char *p) { return LoadLibraryA(p); }
static void *lib_sym(lib_t l, const char *n) { return (void *)GetProcAddress(l, n); }
static void lib_close(lib_t l) { FreeLibrary(l); }
#else
#include <dlfcn.h>
typedef void *lib_t;
static lib_t lib_open(const char *p) { return dlopen(p, RTLD_NOW | RTLD_LOCAL); }
static void *lib_sym(lib_t l, const char *n) { return dlsym(l, n); }
static void lib_close(lib_t l) { dlclose(l); }
#endif

#include "fmi2Functions.h"
#include "host_args.h"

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

#define SYM(T, name)                                                  \
    T *name = (T *)lib_sym(lib, #name);                               \
    if (!name) { fprintf(stderr, "host: symbol %s missing\n", #name); return 2; }

#define CHECK(call)                                                   \
    do {                                                              \
        fmi2Status s_ = (call);                                       \
        if (s_ != fmi2OK && s_ != fmi2Warning) {                      \
            fprintf(stderr, "host: %s returned %d\n", #call, (int)s_); \
            rc = 3;                                                   \
            goto done;                                                \
        }                                                             \
    } while (0)

#define MAX_OUT 16

static int run_once(const char *binary, const char *guid, double step, double stop, int nout,
                    const fmi2ValueReference *vro, int nstart, char **start, double *rows, long nrows)
{
    lib_t lib = lib_open(binary);
    if (!lib) { fprintf(stderr, "host: cannot load %s\n", binary); return 2; }
    SYM(fmi2InstantiateTYPE, fmi2Instantiate)
    SYM(fmi2FreeInstanceTYPE, fmi2FreeInstance)
    SYM(fmi2SetupExperimentTYPE, fmi2SetupExperiment)
    SYM(fmi2EnterInitializationModeTYPE, fmi2EnterInitializationMode)
    SYM(fmi2ExitInitializationModeTYPE, fmi2ExitInitializationMode)
    SYM(fmi2SetRealTYPE, fmi2SetReal)
    SYM(fmi2SetStringTYPE, fmi2SetString)
    SYM(fmi2SetBooleanTYPE, fmi2SetBoolean)
    SYM(fmi2GetRealTYPE, fmi2GetReal)
    SYM(fmi2DoStepTYPE, fmi2DoStep)
    SYM(fmi2TerminateTYPE, fmi2Terminate)
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    int rc = 0;
    fmi2Component c = fmi2Instantiate("native_host", fmi2CoSimulation, guid, "", &cb, fmi2False, fmi2True);
    if (!c) { fprintf(stderr, "host: fmi2Instantiate failed\n"); lib_close(lib); return 3; }
    for (int i = 0; i < nstart; ++i) {
        char kind = start[i][0];
        char *eq = strchr(start[i], '=');
        if (!eq || (kind != 'r' && kind != 's' && kind != 'b')) {
            fprintf(stderr, "host: bad start value %s\n", start[i]); rc = 1; goto done;
        }
        fmi2ValueReference vr = (fmi2ValueReference)strtoul(start[i] + 1, NULL, 10);
        if (kind == 'r') { fmi2Real x = strtod(eq + 1, NULL); CHECK(fmi2SetReal(c, &vr, 1, &x)); }
        else if (kind == 'b') { fmi2Boolean x = strtol(eq + 1, NULL, 10) != 0; CHECK(fmi2SetBoolean(c, &vr, 1, &x)); }
        else { fmi2String s = eq + 1; CHECK(fmi2SetString(c, &vr, 1, &s)); }
    }
    CHECK(fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2True, stop));
    CHECK(fmi2EnterInitializationMode(c));
    CHECK(fmi2ExitInitializationMode(c));
    for (long k = 0; k < nrows; ++k) {
        double t = k * step;
        if (k > 0) CHECK(fmi2DoStep(c, t - step, step, fmi2True));
        rows[k * (nout + 1)] = t;
        CHECK(fmi2GetReal(c, vro, (size_t)nout, rows + k * (nout + 1) + 1));
    }
    CHECK(fmi2Terminate(c));
done:   /* every path frees the instance and unloads the library */
    fmi2FreeInstance(c);
    lib_close(lib);
    return rc;
}

int main(int argc, char **argv)
{
    if (argc < 8) {
        fprintf(stderr, "usage: %s BINARY GUID STEP STOP OUTFILE REPEAT VR_OUT[,VR_OUT...] [rVR=x|sVR=s|bVR=0|1 ...]\n",
                argv[0]);
        return 1;
    }
    const char *binary = argv[1], *guid = argv[2], *outfile = argv[5];
    double step, stop;
    long nsteps;
    char *end;
    long repeat = strtol(argv[6], &end, 10);
    fmi2ValueReference vro[MAX_OUT];
    int nout = 0;
    if (host_steps(argv[3], argv[4], 1, &step, &stop, &nsteps) || host_vrs(argv[7], vro, MAX_OUT, &nout)) return 1;
    if (*end || repeat < 1 || repeat > 100000) {
        fprintf(stderr, "host: REPEAT = %s is not a whole number in [1, 100000]\n", argv[6]);
        return 1;
    }
    FILE *out = strcmp(outfile, "-") == 0 ? stdout : fopen(outfile, "w");   /* before the runs: fail early */
    if (!out) { fprintf(stderr, "host: cannot write OUTFILE %s\n", outfile); return 4; }
    long nrows = nsteps + 1;
    double *rows = malloc(sizeof(double) * (size_t)nrows * (size_t)(nout + 1));
    double *first = malloc(sizeof(double) * (size_t)nrows * (size_t)(nout + 1));
    if (!rows || !first) { fprintf(stderr, "host: out of memory for %ld rows\n", nrows); return 3; }
    double best = HUGE_VAL;
    for (int r = 0; r < repeat; ++r) {
        clock_t t0 = clock();   /* processor time of this run (load, set up, steps, free) */
        int rc = run_once(binary, guid, step, stop, nout, vro, argc - 8, argv + 8, rows, nrows);
        double sec = (double)(clock() - t0) / CLOCKS_PER_SEC;
        if (sec < best) best = sec;
        if (rc) { free(rows); free(first); return rc; }
        if (r == 0) memcpy(first, rows, sizeof(double) * (size_t)nrows * (size_t)(nout + 1));
        else if (memcmp(first, rows, sizeof(double) * (size_t)nrows * (size_t)(nout + 1)) != 0) {
            fprintf(stderr, "host: repetition %d differs from the first\n", r);
            free(rows); free(first);
            return 5;
        }
    }
    for (long k = 0; k < nrows; ++k) {
        for (int j = 0; j <= nout; ++j) fprintf(out, j ? " %.17g" : "%.17g", rows[k * (nout + 1) + j]);
        fputc('\n', out);
    }
    if (out != stdout) fclose(out);
    free(rows);
    free(first);
    printf("host: %ld run(s) of %ld steps, clean; best run %.6f s\n", repeat, nrows - 1, best);
    return 0;
}
