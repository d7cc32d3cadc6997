/* Every FMI 2.0 co-simulation function of a native FMU called in every state the FMU can be
 * brought to, with valid arguments, with null pointers and with a null instance: one line per
 * call, "function<TAB>state<TAB>variant<TAB>status<TAB>message" (the last message the FMU
 * logged during the call, "-" when none), flushed at once, so a crash names its call.
 * tests/test_fmi_calls.py compares the lines with the FMI 2.0 state table.
 *
 * Build: gcc -O1 -Wall -o fmi2_calls fmi2_calls.c -I<fmpy>/c-code -ldl
 * Usage: fmi2_calls --list | BINARY GUID BAD_VR BAD_VALUE REAL_VR BOOL_VR STRING_VR [STATES]
 *   BAD_VR = BAD_VALUE: a Real parameter and a value its set-up refuses (the error state);
 *   REAL_VR, BOOL_VR, STRING_VR: a variable of each type to read (-1: the FMU has none);
 *   STATES: the states to call in, as indices 0.. ("25": the third and sixth), default all.
 * Exit codes: 0 done, 1 usage, 2 load error, 3 a state could not be reached.
 */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

static const char *FUNCTIONS[] = {
    "fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2SetDebugLogging", "fmi2Instantiate", "fmi2FreeInstance",
    "fmi2SetupExperiment", "fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Terminate",
    "fmi2Reset", "fmi2GetReal", "fmi2GetInteger", "fmi2GetBoolean", "fmi2GetString", "fmi2SetReal",
    "fmi2SetInteger", "fmi2SetBoolean", "fmi2SetString", "fmi2GetFMUstate", "fmi2SetFMUstate",
    "fmi2FreeFMUstate", "fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate", "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative", "fmi2SetRealInputDerivatives", "fmi2GetRealOutputDerivatives",
    "fmi2DoStep", "fmi2CancelStep", "fmi2GetStatus", "fmi2GetRealStatus", "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus", "fmi2GetStringStatus"};
#define NF ((int)(sizeof FUNCTIONS / sizeof FUNCTIONS[0]))
static const char *STATES[] = {"instantiated", "initializationMode", "stepComplete", "stepFailed", "terminated",
                               "error"};
#define NS 6

static char last[2048];
static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...)
{
    (void)env; (void)name; (void)status; (void)category;
    va_list ap;
    va_start(ap, message);
    vsnprintf(last, sizeof last, message, ap);
    va_end(ap);
    for (char *p = last; *p; ++p)
        if (*p == '\t' || *p == '\n') *p = ' ';
}

static void *lib;
static const char *guid;
static fmi2ValueReference bad_vr;
static double bad_value;
static long real_vr, bool_vr, string_vr;
static fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
static fmi2FMUstate donor_state;      /* a state of an instance in stepComplete */
static fmi2Byte donor_bytes[1 << 16];
static size_t donor_size;

#define F(name) ((name##TYPE *)dlsym(lib, #name))

/* A new instance in state s (index into STATES), or NULL. */
static fmi2Component reach(int s)
{
    fmi2Component c = F(fmi2Instantiate)("calls", fmi2CoSimulation, guid, "", &cb, fmi2False, fmi2False);
    if (!c || s == 0) return c;
    int ok = 1;
    if (s == 5) ok = F(fmi2SetReal)(c, &bad_vr, 1, &bad_value) == fmi2OK;
    ok = ok && F(fmi2SetupExperiment)(c, fmi2False, 0.0, 0.0, fmi2True, 1.0) == fmi2OK;
    ok = ok && F(fmi2EnterInitializationMode)(c) == fmi2OK;
    if (ok && s == 1) return c;
    fmi2Status st = F(fmi2ExitInitializationMode)(c);
    if (s == 5) ok = ok && st == fmi2Error;
    else ok = ok && st == fmi2OK;
    if (ok && s == 3) ok = F(fmi2DoStep)(c, 0.0, -1.0, fmi2True) == fmi2Discard;   /* a refused step */
    if (ok && s == 4) ok = F(fmi2Terminate)(c) == fmi2OK;
    if (!ok) { F(fmi2FreeInstance)(c); return NULL; }
    return c;
}

/* Call function f on c with the arguments of variant v (0 valid, 1 null pointers). -1: no such variant. */
static int call(int f, int v, fmi2Component c, int *freed)
{
    const char *name = FUNCTIONS[f];
    fmi2ValueReference vr1[1];
    fmi2Real r[1] = {0.0};
    fmi2Integer i[1] = {0};
    fmi2Boolean b[1] = {0};
    fmi2String s[1] = {NULL};
    fmi2Status st;
    int n1 = 1;
    if (!strcmp(name, "fmi2SetDebugLogging"))
        return v ? F(fmi2SetDebugLogging)(c, fmi2True, 1, NULL) : F(fmi2SetDebugLogging)(c, fmi2True, 0, NULL);
    if (!strcmp(name, "fmi2FreeInstance")) {
        if (v) return -1;
        F(fmi2FreeInstance)(c);
        *freed = 1;
        return fmi2OK;
    }
    if (!strcmp(name, "fmi2SetupExperiment")) return v ? -1 : (int)F(fmi2SetupExperiment)(c, fmi2False, 0.0, 0.0, fmi2True, 1.0);
    if (!strcmp(name, "fmi2EnterInitializationMode")) return v ? -1 : (int)F(fmi2EnterInitializationMode)(c);
    if (!strcmp(name, "fmi2ExitInitializationMode")) return v ? -1 : (int)F(fmi2ExitInitializationMode)(c);
    if (!strcmp(name, "fmi2Terminate")) return v ? -1 : (int)F(fmi2Terminate)(c);
    if (!strcmp(name, "fmi2Reset")) return v ? -1 : (int)F(fmi2Reset)(c);
#define GET(T, ARR, VR)                                                                                   \
    if (!strcmp(name, #T)) {                                                                              \
        size_t n = (VR) >= 0 ? 1 : 0;                                                                     \
        vr1[0] = (fmi2ValueReference)((VR) >= 0 ? (VR) : 0);                                              \
        return v ? F(T)(c, NULL, 1, NULL) : F(T)(c, vr1, n, ARR);                                         \
    }
    GET(fmi2GetReal, r, real_vr)
    GET(fmi2GetInteger, i, -1)
    GET(fmi2GetBoolean, b, bool_vr)
    GET(fmi2GetString, s, string_vr)
#define SET(T, ARR)                                                                                       \
    if (!strcmp(name, #T)) return v ? F(T)(c, NULL, 1, NULL) : F(T)(c, vr1, 0, ARR);
    SET(fmi2SetReal, r)
    SET(fmi2SetInteger, i)
    SET(fmi2SetBoolean, b)
    SET(fmi2SetString, s)
    if (!strcmp(name, "fmi2GetFMUstate")) {
        if (v) return F(fmi2GetFMUstate)(c, NULL);
        fmi2FMUstate mine = NULL;
        st = F(fmi2GetFMUstate)(c, &mine);
        if (mine) F(fmi2FreeFMUstate)(c, &mine);
        return st;
    }
    if (!strcmp(name, "fmi2SetFMUstate")) return F(fmi2SetFMUstate)(c, v ? NULL : donor_state);
    if (!strcmp(name, "fmi2FreeFMUstate")) {
        fmi2FMUstate none = NULL;
        return F(fmi2FreeFMUstate)(c, v ? NULL : &none);
    }
    if (!strcmp(name, "fmi2SerializedFMUstateSize")) {
        size_t n = 0;
        return v ? F(fmi2SerializedFMUstateSize)(c, NULL, NULL) : F(fmi2SerializedFMUstateSize)(c, donor_state, &n);
    }
    if (!strcmp(name, "fmi2SerializeFMUstate")) {
        static fmi2Byte out[1 << 16];
        return v ? F(fmi2SerializeFMUstate)(c, NULL, NULL, 8) : F(fmi2SerializeFMUstate)(c, donor_state, out, sizeof out);
    }
    if (!strcmp(name, "fmi2DeSerializeFMUstate")) {
        if (v) return F(fmi2DeSerializeFMUstate)(c, NULL, 8, NULL);
        fmi2FMUstate mine = NULL;
        st = F(fmi2DeSerializeFMUstate)(c, donor_bytes, donor_size, &mine);
        if (mine) F(fmi2FreeFMUstate)(c, &mine);
        return st;
    }
    if (!strcmp(name, "fmi2GetDirectionalDerivative"))
        return v ? F(fmi2GetDirectionalDerivative)(c, NULL, 1, NULL, 1, NULL, NULL)
                 : F(fmi2GetDirectionalDerivative)(c, vr1, 0, vr1, 0, r, r);
    if (!strcmp(name, "fmi2SetRealInputDerivatives"))
        return v ? F(fmi2SetRealInputDerivatives)(c, NULL, 1, NULL, NULL) : F(fmi2SetRealInputDerivatives)(c, vr1, 0, i, r);
    if (!strcmp(name, "fmi2GetRealOutputDerivatives"))
        return v ? F(fmi2GetRealOutputDerivatives)(c, NULL, 1, NULL, NULL) : F(fmi2GetRealOutputDerivatives)(c, vr1, 0, i, r);
    if (!strcmp(name, "fmi2DoStep")) return v ? -1 : (int)F(fmi2DoStep)(c, 0.0, 1e-4, fmi2True);
    if (!strcmp(name, "fmi2CancelStep")) return v ? -1 : (int)F(fmi2CancelStep)(c);
    if (!strcmp(name, "fmi2GetStatus")) { fmi2Status x; return F(fmi2GetStatus)(c, fmi2DoStepStatus, v ? NULL : &x); }
    if (!strcmp(name, "fmi2GetRealStatus")) return F(fmi2GetRealStatus)(c, fmi2LastSuccessfulTime, v ? NULL : r);
    if (!strcmp(name, "fmi2GetIntegerStatus")) return F(fmi2GetIntegerStatus)(c, fmi2DoStepStatus, v ? NULL : i);
    if (!strcmp(name, "fmi2GetBooleanStatus")) return F(fmi2GetBooleanStatus)(c, fmi2Terminated, v ? NULL : b);
    if (!strcmp(name, "fmi2GetStringStatus")) return F(fmi2GetStringStatus)(c, fmi2PendingStatus, v ? NULL : s);
    (void)n1;
    return -2;   /* a function without a call here: the test fails on it */
}

static void line(const char *fn, const char *state, const char *variant, int status)
{
    printf("%s\t%s\t%s\t%d\t%s\n", fn, state, variant, status, last[0] ? last : "-");
    fflush(stdout);
}

int main(int argc, char **argv)
{
    if (argc == 2 && !strcmp(argv[1], "--list")) {
        for (int f = 0; f < NF; ++f) printf("%s\n", FUNCTIONS[f]);
        return 0;
    }
    if (argc != 8 && argc != 9) { fprintf(stderr, "usage: %s BINARY GUID BAD_VR BAD_VALUE REAL_VR BOOL_VR STRING_VR [STATES]\n", argv[0]); return 1; }
    lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "cannot load %s: %s\n", argv[1], dlerror()); return 2; }
    for (int f = 0; f < NF; ++f)
        if (!dlsym(lib, FUNCTIONS[f])) { fprintf(stderr, "symbol %s missing\n", FUNCTIONS[f]); return 2; }
    guid = argv[2];
    bad_vr = (fmi2ValueReference)strtoul(argv[3], NULL, 10);
    bad_value = strtod(argv[4], NULL);
    real_vr = strtol(argv[5], NULL, 10); bool_vr = strtol(argv[6], NULL, 10); string_vr = strtol(argv[7], NULL, 10);

    /* functions without an instance */
    last[0] = 0; line("fmi2GetTypesPlatform", "-", "valid", strcmp(F(fmi2GetTypesPlatform)(), fmi2TypesPlatform) ? 3 : 0);
    last[0] = 0; line("fmi2GetVersion", "-", "valid", strcmp(F(fmi2GetVersion)(), fmi2Version) ? 3 : 0);
    fmi2Component c;
    last[0] = 0; c = F(fmi2Instantiate)("calls", fmi2CoSimulation, NULL, "", &cb, fmi2False, fmi2False);
    line("fmi2Instantiate", "-", "null-guid", c ? 0 : 3);
    last[0] = 0; c = F(fmi2Instantiate)("calls", fmi2ModelExchange, guid, "", &cb, fmi2False, fmi2False);
    line("fmi2Instantiate", "-", "model-exchange", c ? 0 : 3);
    last[0] = 0; c = F(fmi2Instantiate)(NULL, fmi2CoSimulation, guid, NULL, NULL, fmi2False, fmi2False);
    line("fmi2Instantiate", "-", "null-name-and-callbacks", c ? 0 : 3);
    if (c) F(fmi2FreeInstance)(c);
    last[0] = 0; F(fmi2FreeInstance)(NULL); line("fmi2FreeInstance", "-", "null-instance", 0);

    fmi2Component donor = reach(2);
    if (!donor) { fprintf(stderr, "cannot reach stepComplete\n"); return 3; }
    if (F(fmi2DoStep)(donor, 0.0, 1e-4, fmi2True) != fmi2OK || F(fmi2GetFMUstate)(donor, &donor_state) != fmi2OK
        || F(fmi2SerializedFMUstateSize)(donor, donor_state, &donor_size) != fmi2OK || donor_size > sizeof donor_bytes
        || F(fmi2SerializeFMUstate)(donor, donor_state, donor_bytes, donor_size) != fmi2OK) {
        fprintf(stderr, "cannot save the donor's state\n");
        return 3;
    }
    for (int f = 2; f < NF; ++f) {
        if (!strcmp(FUNCTIONS[f], "fmi2Instantiate")) continue;
        /* a null instance */
        last[0] = 0;
        int st = call(f, 0, NULL, &(int){0});
        if (strcmp(FUNCTIONS[f], "fmi2FreeInstance")) line(FUNCTIONS[f], "-", "null-instance", st);
        for (int s = 0; s < NS; ++s)
            for (int v = 0; v < 2 && (argc < 9 || strchr(argv[8], '0' + s)); ++v) {
                c = reach(s);
                if (!c) { fprintf(stderr, "cannot reach state %s\n", STATES[s]); return 3; }
                int freed = 0;
                last[0] = 0;
                st = call(f, v, c, &freed);
                if (st != -1) line(FUNCTIONS[f], STATES[s], v ? "null" : "valid", st);
                if (!freed) F(fmi2FreeInstance)(c);
            }
    }
    {   /* a state object this FMU did not make (another FMU's, or memory of the master's) */
        static double foreign[64];
        fmi2FMUstate fs = foreign;
        fmi2Component c2 = reach(2);
        last[0] = 0; line("fmi2SetFMUstate", "stepComplete", "foreign", F(fmi2SetFMUstate)(c2, fs));
        last[0] = 0; line("fmi2FreeFMUstate", "stepComplete", "foreign", F(fmi2FreeFMUstate)(c2, &fs));
        F(fmi2FreeInstance)(c2);
    }
    F(fmi2FreeFMUstate)(donor, &donor_state);
    F(fmi2FreeInstance)(donor);
    dlclose(lib);
    return 0;
}
