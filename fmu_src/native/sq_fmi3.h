/* What fmi3.c and fmi3_other.c share: the FMI 3.0 headers, the common instance and state
 * machine (sq_fmi_common.h), the masks of allowed states per function, and the argument
 * checks every function starts with.
 */
#ifndef SQ_FMI3_H
#define SQ_FMI3_H
#include "fmi3Functions.h"
#include "sq_fmi_common.h"

#define C ((sq_instance *)instance)

/* The masks: FMI 3.0's per-state lists of allowed functions (as the Reference-FMUs' masks),
 * restricted to the states this FMU enters; the error state as FMI 3.0 section 2.2.3 describes
 * it (Reset, FreeInstance, the FMU state functions, and Get for debugging). */
#define M3_ANY SQ_ANY_STATE
#define M3_EnterInitializationMode SQ_INSTANTIATED
#define M3_ExitInitializationMode SQ_INIT
#define M3_EnterEventMode SQ_STEP
#define M3_Terminate SQ_STEP
#define M3_Get (SQ_INSTANTIATED | SQ_INIT | SQ_STEP | SQ_TERMINATED | SQ_ERROR)
#define M3_Set (SQ_INSTANTIATED | SQ_INIT | SQ_STEP | SQ_TERMINATED)   /* which variables when: sq_settable */
#define M3_Derivatives (SQ_INIT | SQ_STEP | SQ_TERMINATED)
#define M3_EnterConfigurationMode (SQ_INSTANTIATED | SQ_STEP)
#define M3_NONE 0   /* only in states this FMU never enters (event, configuration, continuous-time,
                       clock activation mode) */
#define M3_MEState (SQ_INIT | SQ_TERMINATED)
#define M3_EnterStepMode SQ_INIT
#define M3_GetOutputDerivatives (SQ_STEP | SQ_TERMINATED)
#define M3_DoStep SQ_STEP

#define BEGIN(MASK, NAME)                                                  \
    if (!instance) return fmi3Error;                                       \
    if (!sq_allowed(C, (MASK), NAME)) return fmi3Error;
#define NONNULL(P_, COUNT, NAME, ARG) \
    if (!sq_nonnull(C, (P_), (COUNT), NAME, ARG)) return fmi3Error;
/* Get / set: state, both arrays, and as many values as value references (scalars only). */
#define ACCESS(MASK, NAME)                                                                         \
    BEGIN(MASK, NAME)                                                                              \
    NONNULL(vr, nvr, NAME, "valueReferences")                                                      \
    NONNULL(values, nValues, NAME, "values")                                                       \
    if (nValues < nvr) {                                                                           \
        sq_error(C, "%s: %lu values for %lu value references", NAME, (unsigned long)nValues,       \
                 (unsigned long)nvr);                                                              \
        return fmi3Error;                                                                          \
    }

/* A function this FMU does not provide: the state check, then fmi3Error with a message. */
static inline fmi3Status sq_unsupported3(fmi3Instance instance, int mask, const char *fn)
{
    BEGIN(mask, fn)
    sq_error(C, "%s is not provided by this co-simulation FMU", fn);
    return fmi3Error;
}

#endif
