/* An FMI 2.0 or FMI 3.0 co-simulation host that steps a native FMU by the communication steps a
 * file lists, as a variable-step master (a vehicle-dynamics solver's own steps) does, and reads
 * the outputs in initialization mode as well as after it: no Python anywhere.
 * tests/test_fmi_conformance.py runs it (the FMU's outputs in initialization mode, steps of any size).
 *
 * Build (Linux): gcc -O2 -Wall -o step_host step_host.c -I<fmpy>/c-code -ldl -lm
 *
 * Usage: step_host 2|3 BINARY GUID_OR_TOKEN STEPS OUTFILE VR_OUT[,VR_OUT...] [START ...]
 *   2|3      the FMI version of BINARY
 *   STEPS    a text file of communication step sizes [s], one a line (finite and > 0), from t = 0
 *   OUTFILE  "t y1 y2 ..." lines (%.17g): first the outputs read in initialization mode (t = 0,
 *            after the start values), then at t = 0 after leaving it, then after every step
 *   VR_OUT   value references of the Real (Float64) outputs to write
 *   START    start values before initialization: rVR=real or sVR=string
 *
 * Exit codes: 0 ok, 1 usage, 2 load error, 3 an FMI call failed, 4 output file error.
 */
#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "fmi3Functions.h"
#include "host_args.h"

#define MAX_OUT 16
#define MAX_STEPS 10000000L

static void logger2(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status, fmi2String category,
                    fmi2String message, ...)
{
    (void)env; (void)instance; (void)status;
    fprintf(stderr, "[%s] %s\n", category ? category : "", message ? message : "");   /* no '%' in these FMUs' */
}

static void logger3(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message)
{
    (void)env; (void)status;
    fprintf(stderr, "[%s] %s\n", category ? category : "", message ? message : "");
}

#define SYM(T, name)                                                  \
    T *name = (T *)dlsym(lib, #name);                                 \
    if (!name) { fprintf(stderr, "host: symbol %s missing\n", #name); return 2; }

#define CHECK(call)                                                   \
    do {                                                              \
        int s_ = (int)(call);                                         \
        if (s_ != 0 && s_ != 1) {                                     \
            fprintf(stderr, "host: %s returned %d\n", #call, s_);     \
            rc = 3;                                                   \
            goto done;                                                \
        }                                                             \
    } while (0)

static void put_row(FILE *out, double t, const double *y, int n)
{
    fprintf(out, "%.17g", t);
    for (int j = 0; j < n; ++j) fprintf(out, " %.17g", y[j]);
    fputc('\n', out);
}

static int parse_start(const char *arg, char *kind, unsigned int *vr, const char **value)
{
    const char *eq = strchr(arg, '=');
    *kind = arg[0];
    if (!eq || (*kind != 'r' && *kind != 's')) { fprintf(stderr, "host: bad start value %s\n", arg); return 1; }
    *vr = (unsigned int)strtoul(arg + 1, NULL, 10);
    *value = eq + 1;
    return 0;
}

static int run2(void *lib, const char *guid, const double *steps, long n, FILE *out, const unsigned int *vro, int nout,
                int nstart, char **start)
{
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
    fmi2CallbackFunctions cb = {logger2, calloc, free, NULL, NULL};
    int rc = 0;
    double y[MAX_OUT], t = 0.0;
    fmi2Component c = fmi2Instantiate("step_host", fmi2CoSimulation, guid, "", &cb, fmi2False, fmi2False);
    if (!c) { fprintf(stderr, "host: fmi2Instantiate failed\n"); return 3; }
    CHECK(fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0));
    CHECK(fmi2EnterInitializationMode(c));
    for (int i = 0; i < nstart; ++i) {   /* start values in initialization mode, as a master that connects them */
        char kind;
        unsigned int vr;
        const char *value;
        if (parse_start(start[i], &kind, &vr, &value)) { rc = 1; goto done; }
        if (kind == 'r') { fmi2Real x = strtod(value, NULL); CHECK(fmi2SetReal(c, &vr, 1, &x)); }
        else CHECK(fmi2SetString(c, &vr, 1, &value));
    }
    CHECK(fmi2GetReal(c, vro, (size_t)nout, y));
    put_row(out, t, y, nout);
    CHECK(fmi2ExitInitializationMode(c));
    CHECK(fmi2GetReal(c, vro, (size_t)nout, y));
    put_row(out, t, y, nout);
    for (long k = 0; k < n; ++k) {
        CHECK(fmi2DoStep(c, t, steps[k], fmi2True));
        t += steps[k];
        CHECK(fmi2GetReal(c, vro, (size_t)nout, y));
        put_row(out, t, y, nout);
    }
    CHECK(fmi2Terminate(c));
done:
    fmi2FreeInstance(c);
    return rc;
}

static int run3(void *lib, const char *token, const double *steps, long n, FILE *out, const unsigned int *vro,
                int nout, int nstart, char **start)
{
    SYM(fmi3InstantiateCoSimulationTYPE, fmi3InstantiateCoSimulation)
    SYM(fmi3FreeInstanceTYPE, fmi3FreeInstance)
    SYM(fmi3EnterInitializationModeTYPE, fmi3EnterInitializationMode)
    SYM(fmi3ExitInitializationModeTYPE, fmi3ExitInitializationMode)
    SYM(fmi3SetFloat64TYPE, fmi3SetFloat64)
    SYM(fmi3SetStringTYPE, fmi3SetString)
    SYM(fmi3GetFloat64TYPE, fmi3GetFloat64)
    SYM(fmi3DoStepTYPE, fmi3DoStep)
    SYM(fmi3TerminateTYPE, fmi3Terminate)
    int rc = 0;
    double y[MAX_OUT], t = 0.0;
    fmi3Instance c = fmi3InstantiateCoSimulation("step_host", token, "", fmi3False, fmi3False, fmi3False, fmi3False,
                                                 NULL, 0, NULL, logger3, NULL);
    if (!c) { fprintf(stderr, "host: fmi3InstantiateCoSimulation failed\n"); return 3; }
    CHECK(fmi3EnterInitializationMode(c, fmi3False, 0.0, 0.0, fmi3False, 0.0));
    for (int i = 0; i < nstart; ++i) {
        char kind;
        unsigned int vr;
        const char *value;
        if (parse_start(start[i], &kind, &vr, &value)) { rc = 1; goto done; }
        if (kind == 'r') { fmi3Float64 x = strtod(value, NULL); CHECK(fmi3SetFloat64(c, &vr, 1, &x, 1)); }
        else CHECK(fmi3SetString(c, &vr, 1, &value, 1));
    }
    CHECK(fmi3GetFloat64(c, vro, (size_t)nout, y, (size_t)nout));
    put_row(out, t, y, nout);
    CHECK(fmi3ExitInitializationMode(c));
    CHECK(fmi3GetFloat64(c, vro, (size_t)nout, y, (size_t)nout));
    put_row(out, t, y, nout);
    for (long k = 0; k < n; ++k) {
        fmi3Boolean event, terminate, early;
        fmi3Float64 last;
        CHECK(fmi3DoStep(c, t, steps[k], fmi3True, &event, &terminate, &early, &last));
        t += steps[k];
        CHECK(fmi3GetFloat64(c, vro, (size_t)nout, y, (size_t)nout));
        put_row(out, t, y, nout);
    }
    CHECK(fmi3Terminate(c));
done:
    fmi3FreeInstance(c);
    return rc;
}

int main(int argc, char **argv)
{
    if (argc < 7 || (strcmp(argv[1], "2") != 0 && strcmp(argv[1], "3") != 0)) {
        fprintf(stderr, "usage: %s 2|3 BINARY GUID_OR_TOKEN STEPS OUTFILE VR_OUT[,VR_OUT...] [rVR=x|sVR=s ...]\n",
                argv[0]);
        return 1;
    }
    (void)host_steps;   /* host_args.h: this host reads its steps from a file */
    unsigned int vro[MAX_OUT];
    int nout = 0;
    if (host_vrs(argv[6], vro, MAX_OUT, &nout)) return 1;
    FILE *in = fopen(argv[4], "r");
    if (!in) { fprintf(stderr, "host: cannot read STEPS %s\n", argv[4]); return 1; }
    long n = 0, cap = 1024;
    double *steps = malloc(sizeof(double) * (size_t)cap), h;
    while (steps && fscanf(in, "%lf", &h) == 1) {
        if (!isfinite(h) || !(h > 0.0) || n >= MAX_STEPS) {
            fprintf(stderr, "host: STEPS line %ld: %.17g is not a finite step > 0 (or more than %ld steps)\n", n + 1, h,
                    MAX_STEPS);
            fclose(in); free(steps);
            return 1;
        }
        if (n == cap) {
            double *more = realloc(steps, sizeof(double) * (size_t)(cap *= 2));
            if (!more) { free(steps); steps = NULL; break; }
            steps = more;
        }
        steps[n++] = h;
    }
    int bad = !feof(in);
    fclose(in);
    if (!steps || bad) { fprintf(stderr, "host: STEPS %s: not a list of numbers (or out of memory)\n", argv[4]); free(steps); return 1; }
    FILE *out = fopen(argv[5], "w");
    if (!out) { fprintf(stderr, "host: cannot write OUTFILE %s\n", argv[5]); free(steps); return 4; }
    void *lib = dlopen(argv[2], RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "host: cannot load %s: %s\n", argv[2], dlerror()); fclose(out); free(steps); return 2; }
    int rc = argv[1][0] == '2' ? run2(lib, argv[3], steps, n, out, vro, nout, argc - 7, argv + 7)
                               : run3(lib, argv[3], steps, n, out, vro, nout, argc - 7, argv + 7);
    dlclose(lib);
    fclose(out);
    double end = 0.0;
    for (long k = 0; k < n; ++k) end += steps[k];
    free(steps);
    if (!rc) printf("host: %ld steps to t = %.17g s, clean\n", n, end);
    return rc;
}
