/* Every FMI 3.0 function of a native co-simulation FMU called in every state the FMU can be
 * brought to, with valid arguments, with null pointers and with a null instance: one line per
 * call, "function<TAB>state<TAB>variant<TAB>status<TAB>message" (the last message the FMU
 * logged during the call, "-" when none), flushed at once, so a crash names its call.
 * tests/test_fmi_calls.py compares the lines with the FMI 3.0 state machine.
 *
 * Build: gcc -O1 -Wall -o fmi3_calls fmi3_calls.c -I<fmpy>/c-code -ldl
 * Usage: fmi3_calls --list | BINARY TOKEN BAD_VR BAD_VALUE REAL_VR BOOL_VR STRING_VR [STATES]
 *   BAD_VR = BAD_VALUE: a Float64 parameter and a value its set-up refuses (the error state);
 *   REAL_VR, BOOL_VR, STRING_VR: a variable of each type to read (-1: the FMU has none);
 *   STATES: the states to call in, as indices 0.. ("25": the third and sixth), default all.
 * Exit codes: 0 done, 1 usage, 2 load error, 3 a state could not be reached.
 */
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"

static const char *FUNCTIONS[] = {
    "fmi3GetVersion", "fmi3SetDebugLogging", "fmi3InstantiateModelExchange", "fmi3InstantiateCoSimulation",
    "fmi3InstantiateScheduledExecution", "fmi3FreeInstance", "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode", "fmi3EnterEventMode", "fmi3Terminate", "fmi3Reset",
    "fmi3GetFloat32", "fmi3GetFloat64", "fmi3GetInt8", "fmi3GetUInt8", "fmi3GetInt16", "fmi3GetUInt16",
    "fmi3GetInt32", "fmi3GetUInt32", "fmi3GetInt64", "fmi3GetUInt64", "fmi3GetBoolean", "fmi3GetString",
    "fmi3GetBinary", "fmi3GetClock", "fmi3SetFloat32", "fmi3SetFloat64", "fmi3SetInt8", "fmi3SetUInt8",
    "fmi3SetInt16", "fmi3SetUInt16", "fmi3SetInt32", "fmi3SetUInt32", "fmi3SetInt64", "fmi3SetUInt64",
    "fmi3SetBoolean", "fmi3SetString", "fmi3SetBinary", "fmi3SetClock", "fmi3GetNumberOfVariableDependencies",
    "fmi3GetVariableDependencies", "fmi3GetFMUState", "fmi3SetFMUState", "fmi3FreeFMUState",
    "fmi3SerializedFMUStateSize", "fmi3SerializeFMUState", "fmi3DeserializeFMUState",
    "fmi3GetDirectionalDerivative", "fmi3GetAdjointDerivative", "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode", "fmi3GetIntervalDecimal", "fmi3GetIntervalFraction", "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction", "fmi3SetIntervalDecimal", "fmi3SetIntervalFraction", "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction", "fmi3EvaluateDiscreteStates", "fmi3UpdateDiscreteStates",
    "fmi3EnterContinuousTimeMode", "fmi3CompletedIntegratorStep", "fmi3SetTime", "fmi3SetContinuousStates",
    "fmi3GetContinuousStateDerivatives", "fmi3GetEventIndicators", "fmi3GetContinuousStates",
    "fmi3GetNominalsOfContinuousStates", "fmi3GetNumberOfEventIndicators", "fmi3GetNumberOfContinuousStates",
    "fmi3EnterStepMode", "fmi3GetOutputDerivatives", "fmi3DoStep", "fmi3ActivateModelPartition"};
#define NF ((int)(sizeof FUNCTIONS / sizeof FUNCTIONS[0]))
static const char *STATES[] = {"Instantiated", "InitializationMode", "StepMode", "StepModeDiscarded", "Terminated",
                               "error"};
#define NS 6

static char last[2048];
static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message)
{
    (void)env; (void)status; (void)category;
    snprintf(last, sizeof last, "%s", message ? message : "(null)");
    for (char *p = last; *p; ++p)
        if (*p == '\t' || *p == '\n') *p = ' ';
}

static void *lib;
static const char *token;
static fmi3ValueReference bad_vr;
static double bad_value;
static long real_vr, bool_vr, string_vr;
static fmi3FMUState donor_state;
static fmi3Byte donor_bytes[1 << 16];
static size_t donor_size;

#define F(name) ((name##TYPE *)dlsym(lib, #name))

static fmi3Instance instantiate(void)
{
    return F(fmi3InstantiateCoSimulation)("calls", token, "", fmi3False, fmi3False, fmi3False, fmi3False, NULL, 0,
                                          NULL, logger, NULL);
}

static fmi3Status step(fmi3Instance c, double t, double h)
{
    fmi3Boolean a, b, e;
    fmi3Float64 last_t;
    return F(fmi3DoStep)(c, t, h, fmi3True, &a, &b, &e, &last_t);
}

static fmi3Instance reach(int s)
{
    fmi3Instance c = instantiate();
    if (!c || s == 0) return c;
    int ok = 1;
    if (s == 5) ok = F(fmi3SetFloat64)(c, &bad_vr, 1, &bad_value, 1) == fmi3OK;
    ok = ok && F(fmi3EnterInitializationMode)(c, fmi3False, 0.0, 0.0, fmi3True, 1.0) == fmi3OK;
    if (ok && s == 1) return c;
    fmi3Status st = F(fmi3ExitInitializationMode)(c);
    ok = ok && (s == 5 ? st == fmi3Error : st == fmi3OK);
    if (ok && s == 3) ok = step(c, 0.0, -1.0) == fmi3Discard;
    if (ok && s == 4) ok = F(fmi3Terminate)(c) == fmi3OK;
    if (!ok) { F(fmi3FreeInstance)(c); return NULL; }
    return c;
}

#define IS(N) (!strcmp(name, N))
#define VALID_ONLY(EXPR) return v ? -1 : (int)(EXPR)

static int call(int f, int v, fmi3Instance c, int *freed)
{
    const char *name = FUNCTIONS[f];
    fmi3ValueReference vr1[1] = {0};
    double r[4] = {0};
    fmi3UInt64 u64[4] = {0};
    fmi3Boolean b[4] = {0};
    fmi3String s[1] = {NULL};
    fmi3Binary bin[1] = {NULL};
    fmi3Int32 i32[1] = {0};
    fmi3IntervalQualifier q[1];
    size_t sizes[1] = {0}, n = 0;
    fmi3Status st;
    if (IS("fmi3SetDebugLogging")) return v ? F(fmi3SetDebugLogging)(c, fmi3True, 1, NULL) : F(fmi3SetDebugLogging)(c, fmi3True, 0, NULL);
    if (IS("fmi3FreeInstance")) {
        if (v) return -1;
        F(fmi3FreeInstance)(c);
        *freed = 1;
        return fmi3OK;
    }
    if (IS("fmi3EnterInitializationMode")) VALID_ONLY(F(fmi3EnterInitializationMode)(c, fmi3False, 0.0, 0.0, fmi3True, 1.0));
    if (IS("fmi3ExitInitializationMode")) VALID_ONLY(F(fmi3ExitInitializationMode)(c));
    if (IS("fmi3EnterEventMode")) VALID_ONLY(F(fmi3EnterEventMode)(c));
    if (IS("fmi3Terminate")) VALID_ONLY(F(fmi3Terminate)(c));
    if (IS("fmi3Reset")) VALID_ONLY(F(fmi3Reset)(c));
    if (IS("fmi3EnterConfigurationMode")) VALID_ONLY(F(fmi3EnterConfigurationMode)(c));
    if (IS("fmi3ExitConfigurationMode")) VALID_ONLY(F(fmi3ExitConfigurationMode)(c));
    if (IS("fmi3EvaluateDiscreteStates")) VALID_ONLY(F(fmi3EvaluateDiscreteStates)(c));
    if (IS("fmi3EnterContinuousTimeMode")) VALID_ONLY(F(fmi3EnterContinuousTimeMode)(c));
    if (IS("fmi3EnterStepMode")) VALID_ONLY(F(fmi3EnterStepMode)(c));
    if (IS("fmi3SetTime")) VALID_ONLY(F(fmi3SetTime)(c, 0.0));
    /* typed get / set: valid = one variable of that type if the FMU has one, else none */
#define GET(T, ARR, VR)                                                                                   \
    if (IS(#T)) {                                                                                         \
        size_t k = (VR) >= 0 ? 1 : 0;                                                                     \
        vr1[0] = (fmi3ValueReference)((VR) >= 0 ? (VR) : 0);                                              \
        return v ? F(T)(c, NULL, 1, NULL, 1) : F(T)(c, vr1, k, (void *)ARR, k);                           \
    }
#define SET(T, ARR) if (IS(#T)) return v ? F(T)(c, NULL, 1, NULL, 1) : F(T)(c, vr1, 0, (void *)ARR, 0);
    GET(fmi3GetFloat32, r, -1) GET(fmi3GetFloat64, r, real_vr) GET(fmi3GetInt8, u64, -1) GET(fmi3GetUInt8, u64, -1)
    GET(fmi3GetInt16, u64, -1) GET(fmi3GetUInt16, u64, -1) GET(fmi3GetInt32, u64, -1) GET(fmi3GetUInt32, u64, -1)
    GET(fmi3GetInt64, u64, -1) GET(fmi3GetUInt64, u64, -1) GET(fmi3GetBoolean, b, bool_vr)
    GET(fmi3GetString, s, string_vr)
    SET(fmi3SetFloat32, r) SET(fmi3SetFloat64, r) SET(fmi3SetInt8, u64) SET(fmi3SetUInt8, u64) SET(fmi3SetInt16, u64)
    SET(fmi3SetUInt16, u64) SET(fmi3SetInt32, u64) SET(fmi3SetUInt32, u64) SET(fmi3SetInt64, u64)
    SET(fmi3SetUInt64, u64) SET(fmi3SetBoolean, b) SET(fmi3SetString, s)
    if (IS("fmi3GetBinary")) return v ? F(fmi3GetBinary)(c, NULL, 1, NULL, NULL, 1) : F(fmi3GetBinary)(c, vr1, 0, sizes, bin, 0);
    if (IS("fmi3SetBinary"))
        return v ? F(fmi3SetBinary)(c, NULL, 1, NULL, NULL, 1) : F(fmi3SetBinary)(c, vr1, 0, sizes, (const fmi3Binary *)bin, 0);
    if (IS("fmi3GetClock")) return v ? F(fmi3GetClock)(c, NULL, 1, NULL) : F(fmi3GetClock)(c, vr1, 0, b);
    if (IS("fmi3SetClock")) return v ? F(fmi3SetClock)(c, NULL, 1, NULL) : F(fmi3SetClock)(c, vr1, 0, b);
    if (IS("fmi3GetNumberOfVariableDependencies")) return F(fmi3GetNumberOfVariableDependencies)(c, 0, v ? NULL : &n);
    if (IS("fmi3GetVariableDependencies"))
        return v ? F(fmi3GetVariableDependencies)(c, 0, NULL, NULL, NULL, NULL, 1)
                 : F(fmi3GetVariableDependencies)(c, 0, sizes, vr1, sizes, (fmi3DependencyKind *)i32, 0);
    if (IS("fmi3GetFMUState")) {
        if (v) return F(fmi3GetFMUState)(c, NULL);
        fmi3FMUState mine = NULL;
        st = F(fmi3GetFMUState)(c, &mine);
        if (mine) F(fmi3FreeFMUState)(c, &mine);
        return st;
    }
    if (IS("fmi3SetFMUState")) return F(fmi3SetFMUState)(c, v ? NULL : donor_state);
    if (IS("fmi3FreeFMUState")) { fmi3FMUState none = NULL; return F(fmi3FreeFMUState)(c, v ? NULL : &none); }
    if (IS("fmi3SerializedFMUStateSize"))
        return v ? F(fmi3SerializedFMUStateSize)(c, NULL, NULL) : F(fmi3SerializedFMUStateSize)(c, donor_state, &n);
    if (IS("fmi3SerializeFMUState")) {
        static fmi3Byte out[1 << 16];
        return v ? F(fmi3SerializeFMUState)(c, NULL, NULL, 8) : F(fmi3SerializeFMUState)(c, donor_state, out, sizeof out);
    }
    if (IS("fmi3DeserializeFMUState")) {
        if (v) return F(fmi3DeserializeFMUState)(c, NULL, 8, NULL);
        fmi3FMUState mine = NULL;
        st = F(fmi3DeserializeFMUState)(c, donor_bytes, donor_size, &mine);
        if (mine) F(fmi3FreeFMUState)(c, &mine);
        return st;
    }
    if (IS("fmi3GetDirectionalDerivative"))
        return v ? F(fmi3GetDirectionalDerivative)(c, NULL, 1, NULL, 1, NULL, 1, NULL, 1)
                 : F(fmi3GetDirectionalDerivative)(c, vr1, 0, vr1, 0, r, 0, r, 0);
    if (IS("fmi3GetAdjointDerivative"))
        return v ? F(fmi3GetAdjointDerivative)(c, NULL, 1, NULL, 1, NULL, 1, NULL, 1)
                 : F(fmi3GetAdjointDerivative)(c, vr1, 0, vr1, 0, r, 0, r, 0);
    if (IS("fmi3GetIntervalDecimal")) return v ? F(fmi3GetIntervalDecimal)(c, NULL, 1, NULL, NULL) : F(fmi3GetIntervalDecimal)(c, vr1, 0, r, q);
    if (IS("fmi3GetIntervalFraction"))
        return v ? F(fmi3GetIntervalFraction)(c, NULL, 1, NULL, NULL, NULL) : F(fmi3GetIntervalFraction)(c, vr1, 0, u64, u64, q);
    if (IS("fmi3GetShiftDecimal")) return v ? F(fmi3GetShiftDecimal)(c, NULL, 1, NULL) : F(fmi3GetShiftDecimal)(c, vr1, 0, r);
    if (IS("fmi3GetShiftFraction")) return v ? F(fmi3GetShiftFraction)(c, NULL, 1, NULL, NULL) : F(fmi3GetShiftFraction)(c, vr1, 0, u64, u64);
    if (IS("fmi3SetIntervalDecimal")) return v ? F(fmi3SetIntervalDecimal)(c, NULL, 1, NULL) : F(fmi3SetIntervalDecimal)(c, vr1, 0, r);
    if (IS("fmi3SetIntervalFraction"))
        return v ? F(fmi3SetIntervalFraction)(c, NULL, 1, NULL, NULL) : F(fmi3SetIntervalFraction)(c, vr1, 0, u64, u64);
    if (IS("fmi3SetShiftDecimal")) return v ? F(fmi3SetShiftDecimal)(c, NULL, 1, NULL) : F(fmi3SetShiftDecimal)(c, vr1, 0, r);
    if (IS("fmi3SetShiftFraction")) return v ? F(fmi3SetShiftFraction)(c, NULL, 1, NULL, NULL) : F(fmi3SetShiftFraction)(c, vr1, 0, u64, u64);
    if (IS("fmi3UpdateDiscreteStates"))
        return v ? F(fmi3UpdateDiscreteStates)(c, NULL, NULL, NULL, NULL, NULL, NULL)
                 : F(fmi3UpdateDiscreteStates)(c, b, b + 1, b + 2, b + 3, b, r);
    if (IS("fmi3CompletedIntegratorStep"))
        return v ? F(fmi3CompletedIntegratorStep)(c, fmi3True, NULL, NULL) : F(fmi3CompletedIntegratorStep)(c, fmi3True, b, b + 1);
#define ARRAY(T) if (IS(#T)) return v ? F(T)(c, NULL, 1) : F(T)(c, r, 0);
    ARRAY(fmi3GetContinuousStateDerivatives) ARRAY(fmi3GetEventIndicators) ARRAY(fmi3GetContinuousStates)
    ARRAY(fmi3GetNominalsOfContinuousStates)
    if (IS("fmi3SetContinuousStates")) return v ? F(fmi3SetContinuousStates)(c, NULL, 1) : F(fmi3SetContinuousStates)(c, r, 0);
    if (IS("fmi3GetNumberOfEventIndicators")) return F(fmi3GetNumberOfEventIndicators)(c, v ? NULL : &n);
    if (IS("fmi3GetNumberOfContinuousStates")) return F(fmi3GetNumberOfContinuousStates)(c, v ? NULL : &n);
    if (IS("fmi3GetOutputDerivatives"))
        return v ? F(fmi3GetOutputDerivatives)(c, NULL, 1, NULL, NULL, 1) : F(fmi3GetOutputDerivatives)(c, vr1, 0, i32, r, 0);
    if (IS("fmi3DoStep")) {
        if (!v) return step(c, 0.0, 1e-4);
        return F(fmi3DoStep)(c, 0.0, 1e-4, fmi3True, NULL, NULL, NULL, NULL);
    }
    if (IS("fmi3ActivateModelPartition")) VALID_ONLY(F(fmi3ActivateModelPartition)(c, 0, 0.0));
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
    if (argc != 8 && argc != 9) { fprintf(stderr, "usage: %s BINARY TOKEN BAD_VR BAD_VALUE REAL_VR BOOL_VR STRING_VR [STATES]\n", argv[0]); return 1; }
    lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "cannot load %s: %s\n", argv[1], dlerror()); return 2; }
    for (int f = 0; f < NF; ++f)
        if (!dlsym(lib, FUNCTIONS[f])) { fprintf(stderr, "symbol %s missing\n", FUNCTIONS[f]); return 2; }
    token = argv[2];
    bad_vr = (fmi3ValueReference)strtoul(argv[3], NULL, 10);
    bad_value = strtod(argv[4], NULL);
    real_vr = strtol(argv[5], NULL, 10); bool_vr = strtol(argv[6], NULL, 10); string_vr = strtol(argv[7], NULL, 10);

    last[0] = 0; line("fmi3GetVersion", "-", "valid", strcmp(F(fmi3GetVersion)(), fmi3Version) ? 3 : 0);
    fmi3Instance c;
    last[0] = 0;
    c = F(fmi3InstantiateModelExchange)("calls", token, "", fmi3False, fmi3False, NULL, logger);
    line("fmi3InstantiateModelExchange", "-", "valid", c ? 0 : 3);
    last[0] = 0;
    c = F(fmi3InstantiateScheduledExecution)("calls", token, "", fmi3False, fmi3False, NULL, logger, NULL, NULL, NULL);
    line("fmi3InstantiateScheduledExecution", "-", "valid", c ? 0 : 3);
    last[0] = 0;
    c = F(fmi3InstantiateCoSimulation)("calls", NULL, "", fmi3False, fmi3False, fmi3False, fmi3False, NULL, 0, NULL,
                                       logger, NULL);
    line("fmi3InstantiateCoSimulation", "-", "null-token", c ? 0 : 3);
    last[0] = 0;
    c = F(fmi3InstantiateCoSimulation)("calls", token, "", fmi3False, fmi3False, fmi3True, fmi3False, NULL, 0, NULL,
                                       logger, NULL);
    line("fmi3InstantiateCoSimulation", "-", "event-mode-used", c ? 0 : 3);
    last[0] = 0;
    c = F(fmi3InstantiateCoSimulation)(NULL, token, NULL, fmi3False, fmi3False, fmi3False, fmi3False, NULL, 0, NULL,
                                       NULL, NULL);
    line("fmi3InstantiateCoSimulation", "-", "null-name-and-logger", c ? 0 : 3);
    if (c) F(fmi3FreeInstance)(c);
    last[0] = 0; F(fmi3FreeInstance)(NULL); line("fmi3FreeInstance", "-", "null-instance", 0);

    fmi3Instance donor = reach(2);
    if (!donor || step(donor, 0.0, 1e-4) != fmi3OK || F(fmi3GetFMUState)(donor, &donor_state) != fmi3OK
        || F(fmi3SerializedFMUStateSize)(donor, donor_state, &donor_size) != fmi3OK || donor_size > sizeof donor_bytes
        || F(fmi3SerializeFMUState)(donor, donor_state, donor_bytes, donor_size) != fmi3OK) {
        fprintf(stderr, "cannot save the donor's state\n");
        return 3;
    }
    for (int f = 1; f < NF; ++f) {
        if (!strncmp(FUNCTIONS[f], "fmi3Instantiate", 15)) continue;
        last[0] = 0;
        int st = call(f, 0, NULL, &(int){0});
        if (strcmp(FUNCTIONS[f], "fmi3FreeInstance")) line(FUNCTIONS[f], "-", "null-instance", st);
        for (int s = 0; s < NS; ++s)
            for (int v = 0; v < 2 && (argc < 9 || strchr(argv[8], '0' + s)); ++v) {
                c = reach(s);
                if (!c) { fprintf(stderr, "cannot reach state %s\n", STATES[s]); return 3; }
                int freed = 0;
                last[0] = 0;
                st = call(f, v, c, &freed);
                if (st != -1) line(FUNCTIONS[f], STATES[s], v ? "null" : "valid", st);
                if (!freed) F(fmi3FreeInstance)(c);
            }
    }
    {   /* a state object this FMU did not make (another FMU's, or memory of the master's) */
        static double foreign[64];
        fmi3FMUState fs = foreign;
        fmi3Instance c2 = reach(2);
        last[0] = 0; line("fmi3SetFMUState", "StepMode", "foreign", F(fmi3SetFMUState)(c2, fs));
        last[0] = 0; line("fmi3FreeFMUState", "StepMode", "foreign", F(fmi3FreeFMUState)(c2, &fs));
        F(fmi3FreeInstance)(c2);
    }
    F(fmi3FreeFMUState)(donor, &donor_state);
    F(fmi3FreeInstance)(donor);
    dlclose(lib);
    return 0;
}
