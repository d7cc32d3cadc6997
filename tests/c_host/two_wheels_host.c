/* Two different wheel FMUs (FMI 2.0, each with its own model identifier: build-fmu --name) loaded
 * side by side in one C process and stepped in lock step, as a vehicle host with two wheel types.
 *
 * Build (Linux): gcc -O2 -Wall -o two_wheels_host two_wheels_host.c -I<fmpy>/c-code -ldl -lm
 *
 * Usage: two_wheels_host BINARY_A GUID_A BINARY_B GUID_B STEP STOP OUTFILE VR_OUT[,VR_OUT...] [START ...]
 *   BINARY_*, GUID_*  the two FMUs' binaries/linux64/<identifier>.so and modelDescription guids
 *   STEP, STOP        communication step and stop time [s] (start time 0)
 *   OUTFILE           "t a_1 .. a_n b_1 .. b_n" lines (%.17g): A's outputs, then B's
 *   VR_OUT            value references of the Real outputs to write (the same in both: one table)
 *   START             start values for both before initialization: rVR=real or sVR=string
 *
 * Both libraries stay loaded for the whole run (RTLD_LOCAL: each instance calls its own FMU's
 * functions, whatever the other defines). Exit codes: 0 ok, 1 usage, 2 load error, 3 an FMI call
 * failed, 4 output file error.
 */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "host_args.h"

#define MAX_OUT 16

typedef struct {
    void *lib;
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2SetupExperimentTYPE *setup;
    fmi2EnterInitializationModeTYPE *enter;
    fmi2ExitInitializationModeTYPE *exit_init;
    fmi2SetRealTYPE *set_real;
    fmi2SetStringTYPE *set_string;
    fmi2GetRealTYPE *get_real;
    fmi2DoStepTYPE *do_step;
    fmi2TerminateTYPE *terminate;
    fmi2Component c;
} wheel_fmu;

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

static fmi2CallbackFunctions CB = {logger, calloc, free, NULL, NULL};

static int load(wheel_fmu *w, const char *binary, const char *guid, const char *name)
{
    memset(w, 0, sizeof *w);
    w->lib = dlopen(binary, RTLD_NOW | RTLD_LOCAL);
    if (!w->lib) { fprintf(stderr, "host: cannot load %s: %s\n", binary, dlerror()); return 2; }
#define S(field, sym) if (!(*(void **)&w->field = dlsym(w->lib, #sym))) { \
        fprintf(stderr, "host: %s lacks %s\n", binary, #sym); return 2; }
    S(instantiate, fmi2Instantiate) S(free_instance, fmi2FreeInstance) S(setup, fmi2SetupExperiment)
    S(enter, fmi2EnterInitializationMode) S(exit_init, fmi2ExitInitializationMode) S(set_real, fmi2SetReal)
    S(set_string, fmi2SetString) S(get_real, fmi2GetReal) S(do_step, fmi2DoStep) S(terminate, fmi2Terminate)
#undef S
    w->c = w->instantiate(name, fmi2CoSimulation, guid, "", &CB, fmi2False, fmi2True);
    if (!w->c) { fprintf(stderr, "host: fmi2Instantiate of %s failed\n", binary); return 3; }
    return 0;
}

static int ok(fmi2Status s, const char *what)
{
    if (s == fmi2OK || s == fmi2Warning) return 0;
    fprintf(stderr, "host: %s returned %d\n", what, (int)s);
    return 3;
}

static int start(wheel_fmu *w, int nstart, char **values, double stop)
{
    for (int i = 0; i < nstart; ++i) {
        char kind = values[i][0];
        char *eq = strchr(values[i], '=');
        if (!eq || (kind != 'r' && kind != 's')) { fprintf(stderr, "host: bad start value %s\n", values[i]); return 1; }
        fmi2ValueReference vr = (fmi2ValueReference)strtoul(values[i] + 1, NULL, 10);
        int rc;
        if (kind == 'r') { fmi2Real x = strtod(eq + 1, NULL); rc = ok(w->set_real(w->c, &vr, 1, &x), "fmi2SetReal"); }
        else { fmi2String s = eq + 1; rc = ok(w->set_string(w->c, &vr, 1, &s), "fmi2SetString"); }
        if (rc) return rc;
    }
    int rc = ok(w->setup(w->c, fmi2False, 0.0, 0.0, fmi2True, stop), "fmi2SetupExperiment");
    if (!rc) rc = ok(w->enter(w->c), "fmi2EnterInitializationMode");
    if (!rc) rc = ok(w->exit_init(w->c), "fmi2ExitInitializationMode");
    return rc;
}

static void unload(wheel_fmu *w)
{
    if (w->c) { w->terminate(w->c); w->free_instance(w->c); }
    if (w->lib) dlclose(w->lib);
}

int main(int argc, char **argv)
{
    if (argc < 9) {
        fprintf(stderr, "usage: %s BINARY_A GUID_A BINARY_B GUID_B STEP STOP OUTFILE VR_OUT[,VR_OUT...] "
                "[rVR=x|sVR=s ...]\n", argv[0]);
        return 1;
    }
    double step, stop;
    long nsteps;
    fmi2ValueReference vro[MAX_OUT];
    int nout = 0;
    if (host_steps(argv[5], argv[6], 1, &step, &stop, &nsteps) || host_vrs(argv[8], vro, MAX_OUT, &nout)) return 1;
    FILE *out = fopen(argv[7], "w");
    if (!out) { fprintf(stderr, "host: cannot write OUTFILE %s\n", argv[7]); return 4; }
    wheel_fmu w[2];
    memset(w, 0, sizeof w);
    int rc = load(&w[0], argv[1], argv[2], "wheel_a");
    if (!rc) rc = load(&w[1], argv[3], argv[4], "wheel_b");
    for (int k = 0; k < 2 && !rc; ++k) rc = start(&w[k], argc - 9, argv + 9, stop);
    double y[2 * MAX_OUT];
    for (long i = 0; i <= nsteps && !rc; ++i) {
        double t = i * step;
        for (int k = 0; k < 2 && !rc; ++k) {   /* the two wheels in lock step, one call of each in turn */
            if (i > 0) rc = ok(w[k].do_step(w[k].c, t - step, step, fmi2True), "fmi2DoStep");
            if (!rc) rc = ok(w[k].get_real(w[k].c, vro, (size_t)nout, y + k * nout), "fmi2GetReal");
        }
        if (rc) break;
        fprintf(out, "%.17g", t);
        for (int j = 0; j < 2 * nout; ++j) fprintf(out, " %.17g", y[j]);
        fputc('\n', out);
    }
    fclose(out);
    unload(&w[1]);
    unload(&w[0]);
    if (!rc) printf("host: two wheels, %ld steps, clean\n", nsteps);
    return rc;
}
