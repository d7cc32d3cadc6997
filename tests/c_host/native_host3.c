/* A plain FMI 3.0 co-simulation host for the native squeal_model FMU: no Python anywhere. The
 * FMI 3.0 twin of native_host.c, for the FMI 3.0 FMU's binaries of every platform (the tests
 * cross-compile it for aarch64 and run it under qemu-user against binaries/aarch64-linux).
 *
 * Build (Linux):   gcc -O2 -Wall -o native_host3 native_host3.c -I<fmpy>/c-code -ldl -lm
 * Build (aarch64): aarch64-linux-gnu-gcc -O2 -Wall -o native_host3 native_host3.c -I<fmpy>/c-code -ldl -lm
 *                  run: qemu-aarch64 -L /usr/aarch64-linux-gnu ./native_host3 ...
 *
 * Usage: native_host3 BINARY TOKEN STEP STOP OUTFILE VR_OUT[,VR_OUT...] [START ...]
 *   BINARY   the FMU's binaries/<platform>/CurveSquealWheel.so
 *   TOKEN    the instantiationToken of its modelDescription.xml
 *   STEP     communication step [s]; STOP: stop time [s] (start time 0)
 *   OUTFILE  "t y1 y2 ..." lines (%.17g) ("-": stdout)
 *   VR_OUT   value references of the Float64 outputs to write
 *   START    start values before initialization: rVR=real or sVR=string
 *
 * Exit codes: 0 ok, 1 usage, 2 load error, 3 an FMI call failed, 4 output file error.
 */
#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "host_args.h"

static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message)
{
    (void)env;
    fprintf(stderr, "[%d][%s] %s\n", (int)status, category ? category : "", message ? message : "");
}

#define SYM(T, name)                                                  \
    T *name = (T *)dlsym(lib, #name);                                 \
    if (!name) { fprintf(stderr, "host: symbol %s missing\n", #name); return 2; }

#define CHECK(call)                                                   \
    do {                                                              \
        fmi3Status s_ = (call);                                       \
        if (s_ != fmi3OK && s_ != fmi3Warning) {                      \
            fprintf(stderr, "host: %s returned %d\n", #call, (int)s_); \
            rc = 3;                                                   \
            goto done;                                                \
        }                                                             \
    } while (0)

#define MAX_OUT 16

int main(int argc, char **argv)
{
    if (argc < 7) {
        fprintf(stderr, "usage: %s BINARY TOKEN STEP STOP OUTFILE VR_OUT[,VR_OUT...] [rVR=x|sVR=s ...]\n", argv[0]);
        return 1;
    }
    const char *binary = argv[1], *token = argv[2], *outfile = argv[5];
    double step, stop;
    long nsteps;
    fmi3ValueReference vro[MAX_OUT];
    int nout = 0;
    if (host_steps(argv[3], argv[4], 1, &step, &stop, &nsteps) || host_vrs(argv[6], vro, MAX_OUT, &nout)) return 1;
    FILE *out = strcmp(outfile, "-") == 0 ? stdout : fopen(outfile, "w");   /* before the run: fail early */
    if (!out) { fprintf(stderr, "host: cannot write OUTFILE %s\n", outfile); return 4; }
    long nrows = nsteps + 1;
    double *rows = malloc(sizeof(double) * (size_t)nrows * (size_t)(nout + 1));
    if (!rows) { fprintf(stderr, "host: out of memory for %ld rows\n", nrows); return 3; }

    void *lib = dlopen(binary, RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "host: cannot load %s: %s\n", binary, dlerror()); free(rows); return 2; }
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
    fmi3Instance c = fmi3InstantiateCoSimulation("native_host3", token, "", fmi3False, fmi3False, fmi3False, fmi3False,
                                                 NULL, 0, NULL, logger, NULL);
    if (!c) { fprintf(stderr, "host: fmi3InstantiateCoSimulation failed\n"); dlclose(lib); free(rows); return 3; }
    for (int i = 7; i < argc; ++i) {
        char kind = argv[i][0];
        char *eq = strchr(argv[i], '=');
        if (!eq || (kind != 'r' && kind != 's')) { fprintf(stderr, "host: bad start value %s\n", argv[i]); rc = 1; goto done; }
        fmi3ValueReference vr = (fmi3ValueReference)strtoul(argv[i] + 1, NULL, 10);
        if (kind == 'r') { fmi3Float64 x = strtod(eq + 1, NULL); CHECK(fmi3SetFloat64(c, &vr, 1, &x, 1)); }
        else { fmi3String s = eq + 1; CHECK(fmi3SetString(c, &vr, 1, &s, 1)); }
    }
    CHECK(fmi3EnterInitializationMode(c, fmi3False, 0.0, 0.0, fmi3True, stop));
    CHECK(fmi3ExitInitializationMode(c));
    for (long k = 0; k < nrows; ++k) {
        double t = k * step;
        if (k > 0) {
            fmi3Boolean event, terminate, early;
            fmi3Float64 last;
            CHECK(fmi3DoStep(c, t - step, step, fmi3True, &event, &terminate, &early, &last));
        }
        rows[k * (nout + 1)] = t;
        CHECK(fmi3GetFloat64(c, vro, (size_t)nout, rows + k * (nout + 1) + 1, (size_t)nout));
    }
    CHECK(fmi3Terminate(c));
done:
    fmi3FreeInstance(c);
    dlclose(lib);
    if (rc) { free(rows); return rc; }
    for (long k = 0; k < nrows; ++k) {
        for (int j = 0; j <= nout; ++j) fprintf(out, j ? " %.17g" : "%.17g", rows[k * (nout + 1) + j]);
        fputc('\n', out);
    }
    if (out != stdout) fclose(out);
    free(rows);
    return 0;
}
