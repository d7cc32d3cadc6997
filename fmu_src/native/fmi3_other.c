/* The FMI 3.0 functions of the interfaces and features this co-simulation FMU does not
 * provide (fmi3.c has the ones it does): variable dependencies, directional and adjoint
 * derivatives, configuration mode, clocks' intervals and shifts, discrete-state evaluation,
 * the Model Exchange evaluation functions, output derivatives, Scheduled Execution's model
 * partitions. Each checks the state against its mask like every other function (the masks and
 * the state machine: sq_fmi3.h, sq_fmi_common.h), then answers fmi3Error with a message.
 */
#include "sq_fmi3.h"

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance, fmi3ValueReference vr, size_t *n)
{
    (void)vr; (void)n;
    return sq_unsupported3(instance, M3_ANY, "fmi3GetNumberOfVariableDependencies");
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent, size_t a[],
                                       fmi3ValueReference b[], size_t d[], fmi3DependencyKind k[], size_t n)
{
    (void)dependent; (void)a; (void)b; (void)d; (void)k; (void)n;
    return sq_unsupported3(instance, M3_ANY, "fmi3GetVariableDependencies");
}

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, const fmi3ValueReference u[], size_t nu,
                                        const fmi3ValueReference k[], size_t nk, const fmi3Float64 seed[],
                                        size_t ns, fmi3Float64 sens[], size_t nsens)
{
    (void)u; (void)nu; (void)k; (void)nk; (void)seed; (void)ns; (void)sens; (void)nsens;
    return sq_unsupported3(instance, M3_Derivatives, "fmi3GetDirectionalDerivative");
}

fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference u[], size_t nu,
                                    const fmi3ValueReference k[], size_t nk, const fmi3Float64 seed[], size_t ns,
                                    fmi3Float64 sens[], size_t nsens)
{
    (void)u; (void)nu; (void)k; (void)nk; (void)seed; (void)ns; (void)sens; (void)nsens;
    return sq_unsupported3(instance, M3_Derivatives, "fmi3GetAdjointDerivative");
}

fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance)
{
    return sq_unsupported3(instance, M3_EnterConfigurationMode, "fmi3EnterConfigurationMode");
}
fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance)
{
    return sq_unsupported3(instance, M3_NONE, "fmi3ExitConfigurationMode");
}

fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t n, fmi3Float64 iv[],
                                  fmi3IntervalQualifier q[])
{
    (void)vr; (void)n; (void)iv; (void)q;
    return sq_unsupported3(instance, M3_ANY, "fmi3GetIntervalDecimal");
}

fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t n, fmi3UInt64 c[],
                                   fmi3UInt64 r[], fmi3IntervalQualifier q[])
{
    (void)vr; (void)n; (void)c; (void)r; (void)q;
    return sq_unsupported3(instance, M3_ANY, "fmi3GetIntervalFraction");
}

fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t n, fmi3Float64 s[])
{
    (void)vr; (void)n; (void)s;
    return sq_unsupported3(instance, M3_ANY, "fmi3GetShiftDecimal");
}

fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t n, fmi3UInt64 c[],
                                fmi3UInt64 r[])
{
    (void)vr; (void)n; (void)c; (void)r;
    return sq_unsupported3(instance, M3_ANY, "fmi3GetShiftFraction");
}

fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t n, const fmi3Float64 iv[])
{
    (void)vr; (void)n; (void)iv;
    return sq_unsupported3(instance, M3_ANY, "fmi3SetIntervalDecimal");
}

fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
                                   const fmi3UInt64 c[], const fmi3UInt64 r[])
{
    (void)vr; (void)n; (void)c; (void)r;
    return sq_unsupported3(instance, M3_ANY, "fmi3SetIntervalFraction");
}

fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t n, const fmi3Float64 s[])
{
    (void)vr; (void)n; (void)s;
    return sq_unsupported3(instance, M3_ANY, "fmi3SetShiftDecimal");
}

fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t n, const fmi3UInt64 c[],
                                const fmi3UInt64 r[])
{
    (void)vr; (void)n; (void)c; (void)r;
    return sq_unsupported3(instance, M3_ANY, "fmi3SetShiftFraction");
}

fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance)
{
    return sq_unsupported3(instance, M3_NONE, "fmi3EvaluateDiscreteStates");
}

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *a, fmi3Boolean *b, fmi3Boolean *c,
                                    fmi3Boolean *d, fmi3Boolean *e, fmi3Float64 *f)
{
    (void)a; (void)b; (void)c; (void)d; (void)e; (void)f;
    return sq_unsupported3(instance, M3_NONE, "fmi3UpdateDiscreteStates");
}

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance)
{
    return sq_unsupported3(instance, M3_NONE, "fmi3EnterContinuousTimeMode");
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean no, fmi3Boolean *a, fmi3Boolean *b)
{
    (void)no; (void)a; (void)b;
    return sq_unsupported3(instance, M3_NONE, "fmi3CompletedIntegratorStep");
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 t) { (void)t; return sq_unsupported3(instance, M3_NONE, "fmi3SetTime"); }

fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 x[], size_t n)
{
    (void)x; (void)n;
    return sq_unsupported3(instance, M3_NONE, "fmi3SetContinuousStates");
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 d[], size_t n)
{
    (void)d; (void)n;
    return sq_unsupported3(instance, M3_MEState, "fmi3GetContinuousStateDerivatives");
}

fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 e[], size_t n)
{
    (void)e; (void)n;
    return sq_unsupported3(instance, M3_MEState, "fmi3GetEventIndicators");
}

fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 x[], size_t n)
{
    (void)x; (void)n;
    return sq_unsupported3(instance, M3_MEState, "fmi3GetContinuousStates");
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 x[], size_t n)
{
    (void)x; (void)n;
    return sq_unsupported3(instance, M3_MEState, "fmi3GetNominalsOfContinuousStates");
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
                                    const fmi3Int32 orders[], fmi3Float64 values[], size_t nv)
{
    (void)vr; (void)n; (void)orders; (void)values; (void)nv;
    return sq_unsupported3(instance, M3_GetOutputDerivatives, "fmi3GetOutputDerivatives");
}

fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clock, fmi3Float64 t)
{
    (void)clock; (void)t;
    return sq_unsupported3(instance, M3_NONE, "fmi3ActivateModelPartition");
}
