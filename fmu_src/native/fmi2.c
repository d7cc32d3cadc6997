/* FMI 2.0 co-simulation wrapper of a C-core model: maps fmi2 calls and value references onto
 * the model's operations (sq_model.h) and variable table. No physics, no global state: every
 * instance owns its model. Every function first checks the instance's state against its mask
 * (the FMI 2.0 state machine, section 4.2.4; the states and rules are in sq_fmi_common.h),
 * then its pointers; a refused call is fmi2Error with a message and changes nothing.
 */
#include "fmi2Functions.h"
#include "sq_fmi_common.h"

#define C ((sq_instance *)c)

/* The masks: FMI 2.0 section 4.2.4, the table of allowed calls per state (co-simulation). */
#define M_SetDebugLogging (SQ_INSTANTIATED | SQ_INIT | SQ_STEP | SQ_IN_PROGRESS | SQ_STEP_FAILED | SQ_CANCELED \
                           | SQ_TERMINATED | SQ_ERROR)
#define M_FreeInstance (SQ_INSTANTIATED | SQ_INIT | SQ_STEP | SQ_STEP_FAILED | SQ_CANCELED | SQ_TERMINATED | SQ_ERROR)
#define M_SetupExperiment SQ_INSTANTIATED
#define M_EnterInitializationMode SQ_INSTANTIATED
#define M_ExitInitializationMode SQ_INIT
#define M_Terminate (SQ_STEP | SQ_STEP_FAILED)
#define M_Reset M_FreeInstance
#define M_Get (SQ_INIT | SQ_STEP | SQ_STEP_FAILED | SQ_CANCELED | SQ_TERMINATED | SQ_ERROR)  /* failed, canceled,
                                                                     error: the values are for debugging only */
#define M_Set (SQ_INSTANTIATED | SQ_INIT | SQ_STEP)   /* which variables when: sq_settable */
#define M_FMUstate M_FreeInstance
#define M_GetDirectionalDerivative M_Get
#define M_SetRealInputDerivatives M_Set
#define M_GetRealOutputDerivatives (SQ_STEP | SQ_STEP_FAILED | SQ_CANCELED | SQ_TERMINATED | SQ_ERROR)
#define M_DoStep SQ_STEP
#define M_CancelStep SQ_IN_PROGRESS
#define M_Status (SQ_STEP | SQ_IN_PROGRESS | SQ_STEP_FAILED | SQ_TERMINATED)

static const char *const STATE_NAMES[SQ_N_STATES] = {
    "instantiated", "initializationMode", "stepComplete", "stepFailed", "terminated", "error",
    "stepInProgress", "stepCanceled", "fatal"};

/* Start of every function with an instance: null instance or a state outside the mask: Error. */
#define BEGIN(MASK, NAME)                                                  \
    if (!c) return fmi2Error;                                              \
    if (!sq_allowed(C, (MASK), NAME)) return fmi2Error;
#define NONNULL(P_, COUNT, NAME, ARG) \
    if (!sq_nonnull(C, (P_), (COUNT), NAME, ARG)) return fmi2Error;

static void emit2(sq_instance *c, int level, const char *category, const char *msg)
{
    fmi2CallbackLogger logger = (fmi2CallbackLogger)c->fmi_logger;
    if (!logger) return;
    fmi2Status st = level == SQ_LOG_ERROR ? fmi2Error : level == SQ_LOG_WARNING ? fmi2Warning : fmi2OK;
    /* The message is the format (masters print it with or without formatting): '%' doubled. */
    char buf[4096];
    size_t k = 0;
    for (const char *p = msg; *p && k + 2 < sizeof buf; ++p) {
        if (*p == '%') buf[k++] = '%';
        buf[k++] = *p;
    }
    buf[k] = 0;
    logger(c->fmi_env, c->name, st, category, buf);
}

static fmi2Status status2(int s)
{
    return s == SQ_STATUS_OK ? fmi2OK : s == SQ_STATUS_WARNING ? fmi2Warning
         : s == SQ_STATUS_DISCARD ? fmi2Discard : fmi2Error;
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t n, const fmi2String cats[])
{
    BEGIN(M_SetDebugLogging, "fmi2SetDebugLogging")
    long mask = sq_categories(C, n, cats, "fmi2SetDebugLogging");
    if (mask < 0) return fmi2Error;
    if (loggingOn) C->log_mask |= (unsigned)mask;
    else C->log_mask &= ~(unsigned)mask;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn)
{
    (void)fmuResourceLocation; (void)visible;
    void *logger = functions ? (void *)functions->logger : NULL;
    void *env = functions ? functions->componentEnvironment : NULL;
    sq_instance probe = {0};
    probe.name = (char *)(instanceName ? instanceName : "");
    probe.emit = emit2; probe.fmi_env = env; probe.fmi_logger = logger; probe.log_mask = SQ_CAT_ERROR;
    if (fmuType != fmi2CoSimulation) {
        sq_error(&probe, "fmi2Instantiate: this FMU supports co-simulation only");
        return NULL;
    }
    if (!fmuGUID || strcmp(fmuGUID, SQ_FMU_TOKEN) != 0) {
        sq_error(&probe, "fmi2Instantiate: GUID '%s' does not match this FMU's %s", fmuGUID ? fmuGUID : "(null)",
                 SQ_FMU_TOKEN);
        return NULL;
    }
    sq_instance *inst = sq_instance_new(instanceName, loggingOn != 0, STATE_NAMES, emit2, env, logger);
    if (!inst) sq_error(&probe, "fmi2Instantiate: out of memory");
    return inst;
}

void fmi2FreeInstance(fmi2Component c) { sq_instance_free(C); }   /* every state this FMU enters */

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    (void)toleranceDefined; (void)tolerance;
    BEGIN(M_SetupExperiment, "fmi2SetupExperiment")
    if (stopTimeDefined && !(stopTime >= startTime)) {
        sq_error(C, "fmi2SetupExperiment: stopTime = %.17g s is before startTime = %.17g s", stopTime, startTime);
        return fmi2Error;
    }
    C->start_time = startTime;
    C->stop_time_defined = stopTimeDefined != fmi2False;
    C->stop_time = stopTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    BEGIN(M_EnterInitializationMode, "fmi2EnterInitializationMode")
    sq_enter(C, SQ_INIT, "fmi2EnterInitializationMode");
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    BEGIN(M_ExitInitializationMode, "fmi2ExitInitializationMode")
    return status2(sq_instance_init(C, "fmi2ExitInitializationMode"));
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    BEGIN(M_Terminate, "fmi2Terminate")
    sq_enter(C, SQ_TERMINATED, "fmi2Terminate");
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c)
{
    BEGIN(M_Reset, "fmi2Reset")
    sq_instance_reset(C, "fmi2Reset");
    return fmi2OK;
}

/* Get and set: state, then both arrays, then each value reference. */
#define ACCESS(MASK, NAME)                \
    BEGIN(MASK, NAME)                     \
    NONNULL(vr, nvr, NAME, "vr")          \
    NONNULL(value, nvr, NAME, "value")

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[])
{
    ACCESS(M_Get, "fmi2GetReal")
    if (sq_init_outputs(C, vr, nvr, "fmi2GetReal")) return fmi2Error;
    for (size_t i = 0; i < nvr; ++i) {
        const sq_var_info *v = sq_lookup(C, vr[i], SQ_REAL, "fmi2GetReal");
        if (!v) return fmi2Error;
        value[i] = *(double *)sq_read_addr(C, v);
    }
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[])
{
    ACCESS(M_Get, "fmi2GetInteger")
    if (nvr) { sq_error(C, "fmi2GetInteger: this FMU has no Integer variables (value reference %u)", vr[0]); return fmi2Error; }
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[])
{
    ACCESS(M_Get, "fmi2GetBoolean")
    if (sq_init_outputs(C, vr, nvr, "fmi2GetBoolean")) return fmi2Error;
    for (size_t i = 0; i < nvr; ++i) {
        const sq_var_info *v = sq_lookup(C, vr[i], SQ_BOOLEAN, "fmi2GetBoolean");
        if (!v) return fmi2Error;
        value[i] = *(int *)sq_read_addr(C, v) ? fmi2True : fmi2False;
    }
    return fmi2OK;
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[])
{
    ACCESS(M_Get, "fmi2GetString")
    for (size_t i = 0; i < nvr; ++i) {
        const sq_var_info *v = sq_lookup(C, vr[i], SQ_STRING, "fmi2GetString");
        if (!v) return fmi2Error;
        value[i] = (const char *)sq_read_addr(C, v);
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[])
{
    ACCESS(M_Set, "fmi2SetReal")
    for (size_t i = 0; i < nvr; ++i) {
        const sq_var_info *v = sq_lookup(C, vr[i], SQ_REAL, "fmi2SetReal");
        if (!v || sq_settable(C, v, "fmi2SetReal")) return fmi2Error;
        *(double *)sq_addr(C, v) = value[i];
    }
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[])
{
    ACCESS(M_Set, "fmi2SetInteger")
    if (nvr) { sq_error(C, "fmi2SetInteger: this FMU has no Integer variables (value reference %u)", vr[0]); return fmi2Error; }
    return fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[])
{
    ACCESS(M_Set, "fmi2SetBoolean")
    for (size_t i = 0; i < nvr; ++i) {
        const sq_var_info *v = sq_lookup(C, vr[i], SQ_BOOLEAN, "fmi2SetBoolean");
        if (!v || sq_settable(C, v, "fmi2SetBoolean")) return fmi2Error;
        *(int *)sq_addr(C, v) = value[i] != fmi2False;
    }
    return fmi2OK;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[])
{
    ACCESS(M_Set, "fmi2SetString")
    for (size_t i = 0; i < nvr; ++i) {
        const sq_var_info *v = sq_lookup(C, vr[i], SQ_STRING, "fmi2SetString");
        if (!v || sq_settable(C, v, "fmi2SetString") || sq_set_string(C, v, value[i], "fmi2SetString"))
            return fmi2Error;
    }
    return fmi2OK;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    BEGIN(M_FMUstate, "fmi2GetFMUstate")
    NONNULL(state, SQ_PTR, "fmi2GetFMUstate", "FMUstate")
    sq_blob *b = sq_save(C);
    if (!b) return fmi2Error;
    if (*state && ((sq_blob *)*state)->magic == SQ_BLOB_MAGIC) sq_blob_free(*state);   /* an earlier copy: replaced */
    *state = b;
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state)
{
    BEGIN(M_FMUstate, "fmi2SetFMUstate")
    NONNULL(state, SQ_PTR, "fmi2SetFMUstate", "FMUstate")
    if (!sq_blob_ok(C, state, "fmi2SetFMUstate")) return fmi2Error;
    return status2(sq_restore(C, state, "fmi2SetFMUstate"));
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    BEGIN(M_FMUstate, "fmi2FreeFMUstate")
    NONNULL(state, SQ_PTR, "fmi2FreeFMUstate", "FMUstate")
    if (*state && !sq_blob_ok(C, *state, "fmi2FreeFMUstate")) return fmi2Error;
    sq_blob_free(*state);   /* *state NULL: nothing to free */
    *state = NULL;
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size)
{
    BEGIN(M_FMUstate, "fmi2SerializedFMUstateSize")
    NONNULL(state, SQ_PTR, "fmi2SerializedFMUstateSize", "FMUstate")
    NONNULL(size, SQ_PTR, "fmi2SerializedFMUstateSize", "size")
    if (!sq_blob_ok(C, state, "fmi2SerializedFMUstateSize")) return fmi2Error;
    *size = ((sq_blob *)state)->size;
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte out[], size_t size)
{
    BEGIN(M_FMUstate, "fmi2SerializeFMUstate")
    NONNULL(state, SQ_PTR, "fmi2SerializeFMUstate", "FMUstate")
    NONNULL(out, size, "fmi2SerializeFMUstate", "serializedState")
    if (!sq_blob_ok(C, state, "fmi2SerializeFMUstate")) return fmi2Error;
    return sq_blob_copy_out(C, state, (unsigned char *)out, size) ? fmi2Error : fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte in[], size_t size, fmi2FMUstate *state)
{
    BEGIN(M_FMUstate, "fmi2DeSerializeFMUstate")
    NONNULL(in, size, "fmi2DeSerializeFMUstate", "serializedState")
    NONNULL(state, SQ_PTR, "fmi2DeSerializeFMUstate", "FMUstate")
    sq_blob *b = sq_blob_from_bytes(C, (const unsigned char *)in, size);
    if (!b) return fmi2Error;
    if (*state && ((sq_blob *)*state)->magic == SQ_BLOB_MAGIC) sq_blob_free(*state);   /* an earlier copy: replaced */
    *state = b;
    return fmi2OK;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference z[], size_t nz, const fmi2Real dz[], fmi2Real du[])
{
    (void)u; (void)nu; (void)z; (void)nz; (void)dz; (void)du;
    BEGIN(M_GetDirectionalDerivative, "fmi2GetDirectionalDerivative")
    sq_error(C, "fmi2GetDirectionalDerivative is not provided by this FMU (providesDirectionalDerivative = false)");
    return fmi2Error;
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    (void)vr; (void)nvr; (void)order; (void)value;
    BEGIN(M_SetRealInputDerivatives, "fmi2SetRealInputDerivatives")
    sq_error(C, "fmi2SetRealInputDerivatives: inputs are held over each step (canInterpolateInputs = false)");
    return fmi2Error;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    (void)vr; (void)nvr; (void)order; (void)value;
    BEGIN(M_GetRealOutputDerivatives, "fmi2GetRealOutputDerivatives")
    sq_error(C, "fmi2GetRealOutputDerivatives is not provided by this FMU (maxOutputDerivativeOrder = 0)");
    return fmi2Error;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    (void)noSetFMUStatePriorToCurrentPoint;
    BEGIN(M_DoStep, "fmi2DoStep")
    if (sq_check_stop_time(C, t, h, "fmi2DoStep", "fmi2SetupExperiment")) return fmi2Error;
    int s = C->ops->step(C->model, t, h);
    if (s == SQ_STATUS_DISCARD) sq_enter(C, SQ_STEP_FAILED, "fmi2DoStep");
    else if (s == SQ_STATUS_ERROR) sq_enter(C, SQ_ERROR, "fmi2DoStep");
    return status2(s);
}

fmi2Status fmi2CancelStep(fmi2Component c)
{
    BEGIN(M_CancelStep, "fmi2CancelStep")   /* never passes: steps are synchronous */
    return fmi2Error;
}

/* The status functions: the last successful time and whether the slave stopped are known;
 * there is never a pending asynchronous step (fmi2Discard: no such status). */
static fmi2Status no_status(sq_instance *c, const char *fn)
{
    sq_error(c, "%s: steps are synchronous; there is no status of this kind", fn);
    return fmi2Discard;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value)
{
    (void)s;
    BEGIN(M_Status, "fmi2GetStatus")
    NONNULL(value, SQ_PTR, "fmi2GetStatus", "value")
    return no_status(C, "fmi2GetStatus");
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value)
{
    BEGIN(M_Status, "fmi2GetRealStatus")
    NONNULL(value, SQ_PTR, "fmi2GetRealStatus", "value")
    if (s != fmi2LastSuccessfulTime) return no_status(C, "fmi2GetRealStatus");
    *value = C->ops->time(C->model);
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value)
{
    (void)s;
    BEGIN(M_Status, "fmi2GetIntegerStatus")
    NONNULL(value, SQ_PTR, "fmi2GetIntegerStatus", "value")
    return no_status(C, "fmi2GetIntegerStatus");
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value)
{
    BEGIN(M_Status, "fmi2GetBooleanStatus")
    NONNULL(value, SQ_PTR, "fmi2GetBooleanStatus", "value")
    if (s != fmi2Terminated) return no_status(C, "fmi2GetBooleanStatus");
    *value = C->state == SQ_STEP_FAILED ? fmi2True : fmi2False;   /* after a discarded step it stays stopped */
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value)
{
    (void)s;
    BEGIN(M_Status, "fmi2GetStringStatus")
    NONNULL(value, SQ_PTR, "fmi2GetStringStatus", "value")
    return no_status(C, "fmi2GetStringStatus");
}
