/* FMI 3.0 co-simulation wrapper of a C-core model: maps fmi3 calls and value references onto
 * the model's operations (sq_model.h) and variable table, as fmi2.c does for FMI 2.0. Only
 * Float64, Boolean and String variables exist; every other accessor and the Model Exchange and
 * Scheduled Execution interfaces answer fmi3Error with a message. Every function first checks
 * the instance's state against its mask (the FMI 3.0 co-simulation state machine without
 * event mode; states and rules in sq_fmi_common.h), then its pointers; a refused call is
 * fmi3Error with a message and changes nothing.
 */
#include "sq_fmi3.h"

static const char *const STATE_NAMES[SQ_N_STATES] = {
    "Instantiated", "InitializationMode", "StepMode", "StepMode (step discarded)", "Terminated", "error",
    "IntermediateUpdateMode", "(canceled)", "fatal"};

static void emit3(sq_instance *c, int level, const char *category, const char *msg)
{
    fmi3LogMessageCallback logger = (fmi3LogMessageCallback)c->fmi_logger;
    if (!logger) return;
    fmi3Status st = level == SQ_LOG_ERROR ? fmi3Error : level == SQ_LOG_WARNING ? fmi3Warning : fmi3OK;
    logger(c->fmi_env, st, category, msg);
}

static fmi3Status status3(int s)
{
    return s == SQ_STATUS_OK ? fmi3OK : s == SQ_STATUS_WARNING ? fmi3Warning
         : s == SQ_STATUS_DISCARD ? fmi3Discard : fmi3Error;
}


const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t n, const fmi3String cats[])
{
    BEGIN(M3_ANY, "fmi3SetDebugLogging")
    long mask = sq_categories(C, n, cats, "fmi3SetDebugLogging");
    if (mask < 0) return fmi3Error;
    if (loggingOn) C->log_mask |= (unsigned)mask;
    else C->log_mask &= ~(unsigned)mask;
    return fmi3OK;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String token, fmi3String resourcePath,
                                          fmi3Boolean visible, fmi3Boolean loggingOn, fmi3InstanceEnvironment env,
                                          fmi3LogMessageCallback logMessage)
{
    (void)instanceName; (void)token; (void)resourcePath; (void)visible; (void)loggingOn;
    if (logMessage) logMessage(env, fmi3Error, "logStatusError", "fmi3InstantiateModelExchange: this FMU supports "
                               "co-simulation only");
    return NULL;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String token, fmi3String resourcePath,
                                               fmi3Boolean visible, fmi3Boolean loggingOn,
                                               fmi3InstanceEnvironment env, fmi3LogMessageCallback logMessage,
                                               fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption)
{
    (void)instanceName; (void)token; (void)resourcePath; (void)visible; (void)loggingOn; (void)clockUpdate;
    (void)lockPreemption; (void)unlockPreemption;
    if (logMessage) logMessage(env, fmi3Error, "logStatusError", "fmi3InstantiateScheduledExecution: this FMU "
                               "supports co-simulation only");
    return NULL;
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String token, fmi3String resourcePath,
                                         fmi3Boolean visible, fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
                                         fmi3Boolean earlyReturnAllowed, const fmi3ValueReference required[],
                                         size_t nRequired, fmi3InstanceEnvironment env,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate)
{
    (void)resourcePath; (void)visible; (void)earlyReturnAllowed; (void)required; (void)nRequired;
    (void)intermediateUpdate;
    sq_instance probe = {0};
    probe.name = (char *)(instanceName ? instanceName : "");
    probe.emit = emit3; probe.fmi_env = env; probe.fmi_logger = (void *)logMessage; probe.log_mask = SQ_CAT_ERROR;
    if (eventModeUsed) {
        sq_error(&probe, "fmi3InstantiateCoSimulation: this FMU has no event mode (eventModeUsed must be false)");
        return NULL;
    }
    if (!token || strcmp(token, SQ_FMU_TOKEN) != 0) {
        sq_error(&probe, "fmi3InstantiateCoSimulation: instantiation token '%s' does not match this FMU's %s",
                 token ? token : "(null)", SQ_FMU_TOKEN);
        return NULL;
    }
    sq_instance *c = sq_instance_new(instanceName, loggingOn, STATE_NAMES, emit3, env, (void *)logMessage);
    if (!c) sq_error(&probe, "fmi3InstantiateCoSimulation: out of memory");
    return c;
}

void fmi3FreeInstance(fmi3Instance instance) { sq_instance_free(C); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime)
{
    (void)toleranceDefined; (void)tolerance;
    BEGIN(M3_EnterInitializationMode, "fmi3EnterInitializationMode")
    if (stopTimeDefined && !(stopTime >= startTime)) {
        sq_error(C, "fmi3EnterInitializationMode: stopTime = %.17g s is before startTime = %.17g s", stopTime,
                 startTime);
        return fmi3Error;
    }
    C->start_time = startTime;
    C->stop_time_defined = stopTimeDefined != fmi3False;
    C->stop_time = stopTime;
    sq_enter(C, SQ_INIT, "fmi3EnterInitializationMode");
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance)
{
    BEGIN(M3_ExitInitializationMode, "fmi3ExitInitializationMode")
    return status3(sq_instance_init(C, "fmi3ExitInitializationMode"));
}

fmi3Status fmi3EnterEventMode(fmi3Instance instance)
{
    BEGIN(M3_EnterEventMode, "fmi3EnterEventMode")
    sq_error(C, "fmi3EnterEventMode: this FMU has no event mode (hasEventMode = false)");
    return fmi3Error;
}

fmi3Status fmi3Terminate(fmi3Instance instance)
{
    BEGIN(M3_Terminate, "fmi3Terminate")
    sq_enter(C, SQ_TERMINATED, "fmi3Terminate");
    return fmi3OK;
}

fmi3Status fmi3Reset(fmi3Instance instance)
{
    BEGIN(M3_ANY, "fmi3Reset")
    sq_instance_reset(C, "fmi3Reset");
    return fmi3OK;
}

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 values[],
                          size_t nValues)
{
    ACCESS(M3_Get, "fmi3GetFloat64")
    if (sq_init_outputs(C, vr, nvr, "fmi3GetFloat64")) return fmi3Error;
    for (size_t i = 0; i < nvr; ++i) {
        if (vr[i] == (fmi3ValueReference)C->ops->n_vars) {   /* the independent variable: time */
            values[i] = C->state & (SQ_STEP | SQ_TERMINATED | SQ_ERROR) ? C->ops->time(C->model) : C->start_time;
            continue;
        }
        const sq_var_info *v = sq_lookup(C, vr[i], SQ_REAL, "fmi3GetFloat64");
        if (!v) return fmi3Error;
        values[i] = *(double *)sq_read_addr(C, v);
    }
    return fmi3OK;
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          const fmi3Float64 values[], size_t nValues)
{
    ACCESS(M3_Set, "fmi3SetFloat64")
    for (size_t i = 0; i < nvr; ++i) {
        if (vr[i] == (fmi3ValueReference)C->ops->n_vars) {
            sq_error(C, "fmi3SetFloat64: time (value reference %u) is the independent variable; it cannot be set", vr[i]);
            return fmi3Error;
        }
        const sq_var_info *v = sq_lookup(C, vr[i], SQ_REAL, "fmi3SetFloat64");
        if (!v || sq_settable(C, v, "fmi3SetFloat64")) return fmi3Error;
        *(double *)sq_addr(C, v) = values[i];
    }
    return fmi3OK;
}

fmi3Status fmi3GetBoolean(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3Boolean values[],
                          size_t nValues)
{
    ACCESS(M3_Get, "fmi3GetBoolean")
    if (sq_init_outputs(C, vr, nvr, "fmi3GetBoolean")) return fmi3Error;
    for (size_t i = 0; i < nvr; ++i) {
        const sq_var_info *v = sq_lookup(C, vr[i], SQ_BOOLEAN, "fmi3GetBoolean");
        if (!v) return fmi3Error;
        values[i] = *(int *)sq_read_addr(C, v) != 0;
    }
    return fmi3OK;
}

fmi3Status fmi3SetBoolean(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          const fmi3Boolean values[], size_t nValues)
{
    ACCESS(M3_Set, "fmi3SetBoolean")
    for (size_t i = 0; i < nvr; ++i) {
        const sq_var_info *v = sq_lookup(C, vr[i], SQ_BOOLEAN, "fmi3SetBoolean");
        if (!v || sq_settable(C, v, "fmi3SetBoolean")) return fmi3Error;
        *(int *)sq_addr(C, v) = values[i] ? 1 : 0;
    }
    return fmi3OK;
}

fmi3Status fmi3GetString(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3String values[],
                         size_t nValues)
{
    ACCESS(M3_Get, "fmi3GetString")
    for (size_t i = 0; i < nvr; ++i) {
        const sq_var_info *v = sq_lookup(C, vr[i], SQ_STRING, "fmi3GetString");
        if (!v) return fmi3Error;
        values[i] = (const char *)sq_read_addr(C, v);
    }
    return fmi3OK;
}

fmi3Status fmi3SetString(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const fmi3String values[],
                         size_t nValues)
{
    ACCESS(M3_Set, "fmi3SetString")
    for (size_t i = 0; i < nvr; ++i) {
        const sq_var_info *v = sq_lookup(C, vr[i], SQ_STRING, "fmi3SetString");
        if (!v || sq_settable(C, v, "fmi3SetString") || sq_set_string(C, v, values[i], "fmi3SetString"))
            return fmi3Error;
    }
    return fmi3OK;
}

/* Accessors of the types this FMU has no variables of. */
#define SQ_NO_TYPE(NAME, T, CONST, MASK)                                                             \
    fmi3Status NAME(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, CONST T values[], \
                    size_t nValues)                                                                  \
    {                                                                                                \
        ACCESS(MASK, #NAME)                                                                          \
        if (nvr == 0) return fmi3OK;                                                                 \
        sq_error(C, #NAME ": this FMU has no variables of this type (value reference %u)", vr[0]);   \
        return fmi3Error;                                                                            \
    }
SQ_NO_TYPE(fmi3GetFloat32, fmi3Float32, , M3_Get)
SQ_NO_TYPE(fmi3GetInt8, fmi3Int8, , M3_Get)
SQ_NO_TYPE(fmi3GetUInt8, fmi3UInt8, , M3_Get)
SQ_NO_TYPE(fmi3GetInt16, fmi3Int16, , M3_Get)
SQ_NO_TYPE(fmi3GetUInt16, fmi3UInt16, , M3_Get)
SQ_NO_TYPE(fmi3GetInt32, fmi3Int32, , M3_Get)
SQ_NO_TYPE(fmi3GetUInt32, fmi3UInt32, , M3_Get)
SQ_NO_TYPE(fmi3GetInt64, fmi3Int64, , M3_Get)
SQ_NO_TYPE(fmi3GetUInt64, fmi3UInt64, , M3_Get)
SQ_NO_TYPE(fmi3SetFloat32, fmi3Float32, const, M3_Set)
SQ_NO_TYPE(fmi3SetInt8, fmi3Int8, const, M3_Set)
SQ_NO_TYPE(fmi3SetUInt8, fmi3UInt8, const, M3_Set)
SQ_NO_TYPE(fmi3SetInt16, fmi3Int16, const, M3_Set)
SQ_NO_TYPE(fmi3SetUInt16, fmi3UInt16, const, M3_Set)
SQ_NO_TYPE(fmi3SetInt32, fmi3Int32, const, M3_Set)
SQ_NO_TYPE(fmi3SetUInt32, fmi3UInt32, const, M3_Set)
SQ_NO_TYPE(fmi3SetInt64, fmi3Int64, const, M3_Set)
SQ_NO_TYPE(fmi3SetUInt64, fmi3UInt64, const, M3_Set)

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, size_t sizes[],
                         fmi3Binary values[], size_t nValues)
{
    ACCESS(M3_Get, "fmi3GetBinary")
    NONNULL(sizes, nvr, "fmi3GetBinary", "valueSizes")
    if (nvr) { sq_error(C, "fmi3GetBinary: this FMU has no Binary variables (value reference %u)", vr[0]); return fmi3Error; }
    return fmi3OK;
}

fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const size_t sizes[],
                         const fmi3Binary values[], size_t nValues)
{
    ACCESS(M3_Set, "fmi3SetBinary")
    NONNULL(sizes, nvr, "fmi3SetBinary", "valueSizes")
    if (nvr) { sq_error(C, "fmi3SetBinary: this FMU has no Binary variables (value reference %u)", vr[0]); return fmi3Error; }
    return fmi3OK;
}

fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3Clock values[])
{
    BEGIN(M3_ANY, "fmi3GetClock")
    NONNULL(vr, nvr, "fmi3GetClock", "valueReferences")
    NONNULL(values, nvr, "fmi3GetClock", "values")
    if (nvr) { sq_error(C, "fmi3GetClock: this FMU has no clocks (value reference %u)", vr[0]); return fmi3Error; }
    return fmi3OK;
}

fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const fmi3Clock values[])
{
    BEGIN(M3_ANY, "fmi3SetClock")
    NONNULL(vr, nvr, "fmi3SetClock", "valueReferences")
    NONNULL(values, nvr, "fmi3SetClock", "values")
    if (nvr) { sq_error(C, "fmi3SetClock: this FMU has no clocks (value reference %u)", vr[0]); return fmi3Error; }
    return fmi3OK;
}

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *state)
{
    BEGIN(M3_ANY, "fmi3GetFMUState")
    NONNULL(state, SQ_PTR, "fmi3GetFMUState", "FMUState")
    sq_blob *b = sq_save(C);
    if (!b) return fmi3Error;
    if (*state && ((sq_blob *)*state)->magic == SQ_BLOB_MAGIC) sq_blob_free(*state);   /* an earlier copy: replaced */
    *state = b;
    return fmi3OK;
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState state)
{
    BEGIN(M3_ANY, "fmi3SetFMUState")
    NONNULL(state, SQ_PTR, "fmi3SetFMUState", "FMUState")
    if (!sq_blob_ok(C, state, "fmi3SetFMUState")) return fmi3Error;
    return status3(sq_restore(C, state, "fmi3SetFMUState"));
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *state)
{
    BEGIN(M3_ANY, "fmi3FreeFMUState")
    NONNULL(state, SQ_PTR, "fmi3FreeFMUState", "FMUState")
    if (*state && !sq_blob_ok(C, *state, "fmi3FreeFMUState")) return fmi3Error;
    sq_blob_free(*state);   /* *state NULL: nothing to free */
    *state = NULL;
    return fmi3OK;
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState state, size_t *size)
{
    BEGIN(M3_ANY, "fmi3SerializedFMUStateSize")
    NONNULL(state, SQ_PTR, "fmi3SerializedFMUStateSize", "FMUState")
    NONNULL(size, SQ_PTR, "fmi3SerializedFMUStateSize", "size")
    if (!sq_blob_ok(C, state, "fmi3SerializedFMUStateSize")) return fmi3Error;
    *size = ((sq_blob *)state)->size;
    return fmi3OK;
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState state, fmi3Byte out[], size_t size)
{
    BEGIN(M3_ANY, "fmi3SerializeFMUState")
    NONNULL(state, SQ_PTR, "fmi3SerializeFMUState", "FMUState")
    NONNULL(out, size, "fmi3SerializeFMUState", "serializedState")
    if (!sq_blob_ok(C, state, "fmi3SerializeFMUState")) return fmi3Error;
    return sq_blob_copy_out(C, state, out, size) ? fmi3Error : fmi3OK;
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte in[], size_t size, fmi3FMUState *state)
{
    BEGIN(M3_ANY, "fmi3DeserializeFMUState")
    NONNULL(in, size, "fmi3DeserializeFMUState", "serializedState")
    NONNULL(state, SQ_PTR, "fmi3DeserializeFMUState", "FMUState")
    sq_blob *b = sq_blob_from_bytes(C, in, size);
    if (!b) return fmi3Error;
    if (*state && ((sq_blob *)*state)->magic == SQ_BLOB_MAGIC) sq_blob_free(*state);   /* an earlier copy: replaced */
    *state = b;
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *n)
{
    BEGIN(M3_ANY, "fmi3GetNumberOfEventIndicators")
    NONNULL(n, SQ_PTR, "fmi3GetNumberOfEventIndicators", "nEventIndicators")
    *n = 0;
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *n)
{
    BEGIN(M3_ANY, "fmi3GetNumberOfContinuousStates")
    NONNULL(n, SQ_PTR, "fmi3GetNumberOfContinuousStates", "nContinuousStates")
    *n = 0;
    return fmi3OK;
}

fmi3Status fmi3EnterStepMode(fmi3Instance instance)
{
    BEGIN(M3_EnterStepMode, "fmi3EnterStepMode")
    sq_error(C, "fmi3EnterStepMode: this FMU has no event mode; it is in step mode after initialization");
    return fmi3Error;
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 t, fmi3Float64 h, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn,
                      fmi3Float64 *lastSuccessfulTime)
{
    (void)noSetFMUStatePriorToCurrentPoint;
    BEGIN(M3_DoStep, "fmi3DoStep")
    NONNULL(eventHandlingNeeded, SQ_PTR, "fmi3DoStep", "eventHandlingNeeded")
    NONNULL(terminateSimulation, SQ_PTR, "fmi3DoStep", "terminateSimulation")
    NONNULL(earlyReturn, SQ_PTR, "fmi3DoStep", "earlyReturn")
    NONNULL(lastSuccessfulTime, SQ_PTR, "fmi3DoStep", "lastSuccessfulTime")
    *eventHandlingNeeded = fmi3False;
    *terminateSimulation = fmi3False;
    *earlyReturn = fmi3False;
    *lastSuccessfulTime = C->ops->time(C->model);
    if (sq_check_stop_time(C, t, h, "fmi3DoStep", "fmi3EnterInitializationMode")) return fmi3Error;
    int s = C->ops->step(C->model, t, h);
    *lastSuccessfulTime = C->ops->time(C->model);
    if (s == SQ_STATUS_DISCARD) *terminateSimulation = fmi3True;   /* the model stays stopped */
    else if (s == SQ_STATUS_ERROR) sq_enter(C, SQ_ERROR, "fmi3DoStep");
    return status3(s);
}

