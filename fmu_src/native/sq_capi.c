/* Plain C API of a C-core model for the pythonfmu slave (ctypes): the same operations the FMI
 * wrappers map, addressed by value reference, through the same checked variable access
 * (sq_fmi_common.h: value reference in range, type, settable now, string length), each refusal
 * logged through the slave's callback with the variable named. The slave holds no physics
 * either; it keeps the FMI call sequence itself (pythonfmu 0.7 runs none), this API only tracks
 * whether the model is set up (parameters are fixed after sq_capi_init) and the stop time.
 */
#include <stdlib.h>
#include <string.h>

#include "sq_fmi_common.h"

#if defined(_WIN32)
#define SQ_API __declspec(dllexport)
#else
#define SQ_API __attribute__((visibility("default")))
#endif

static const char *const STATE_NAMES[SQ_N_STATES] = {
    "instantiated", "initializationMode", "stepComplete", "stepFailed", "terminated", "error",
    "stepInProgress", "stepCanceled", "fatal"};

static void emit_capi(sq_instance *c, int level, const char *category, const char *msg)
{
    (void)category;
    sq_log_fn log = (sq_log_fn)c->fmi_logger;
    if (log) log(c->fmi_env, level, msg);
}

SQ_API const char *sq_capi_token(void) { return SQ_FMU_TOKEN; }
SQ_API int sq_capi_n_vars(void) { return sq_fmu_ops()->n_vars; }
SQ_API const char *sq_capi_var_name(int vr)
{
    const sq_model_ops *o = sq_fmu_ops();
    return vr >= 0 && vr < o->n_vars ? o->vars[vr].name : NULL;
}

SQ_API void *sq_capi_new(sq_log_fn log, void *env)
{
    return sq_instance_new("slave", 0, STATE_NAMES, emit_capi, env, (void *)log);
}

SQ_API void sq_capi_free(void *p) { sq_instance_free(p); }

/* The variable's address after the checks, or NULL (a message logged). */
static void *checked(sq_instance *c, int vr, int type, int set, const char *fn)
{
    if (!c) return NULL;
    const sq_var_info *v = sq_lookup(c, vr < 0 ? (unsigned)c->ops->n_vars : (unsigned)vr, type, fn);
    if (!v || (set && sq_settable(c, v, fn))) return NULL;
    return set ? sq_addr(c, v) : sq_read_addr(c, v);
}

SQ_API int sq_capi_set_real(void *p, int vr, double x)
{
    double *a = checked(p, vr, SQ_REAL, 1, "sq_capi_set_real");
    if (!a) return -1;
    *a = x;
    return 0;
}

SQ_API double sq_capi_get_real(void *p, int vr)
{
    double *a = checked(p, vr, SQ_REAL, 0, "sq_capi_get_real");
    return a ? *a : 0.0;
}

SQ_API int sq_capi_get_boolean(void *p, int vr)
{
    int *a = checked(p, vr, SQ_BOOLEAN, 0, "sq_capi_get_boolean");
    return a ? *a : 0;
}

SQ_API int sq_capi_set_boolean(void *p, int vr, int x)
{
    int *a = checked(p, vr, SQ_BOOLEAN, 1, "sq_capi_set_boolean");
    if (!a) return -1;
    *a = x != 0;
    return 0;
}

SQ_API int sq_capi_set_string(void *p, int vr, const char *s)
{
    sq_instance *c = p;
    if (!checked(c, vr, SQ_STRING, 1, "sq_capi_set_string")) return -1;
    return sq_set_string(c, &c->ops->vars[vr], s, "sq_capi_set_string") ? -2 : 0;
}

SQ_API const char *sq_capi_get_string(void *p, int vr)
{
    const char *a = checked(p, vr, SQ_STRING, 0, "sq_capi_get_string");
    return a ? a : "";
}

SQ_API void sq_capi_reset(void *p) { if (p) sq_instance_reset(p, "sq_capi_reset"); }
SQ_API int sq_capi_init(void *p, double t0)
{
    sq_instance *c = p;
    if (!c) return SQ_STATUS_ERROR;
    c->start_time = t0;
    return sq_instance_init(c, "sq_capi_init");
}
/* The outputs in initialization mode at the values set so far (the model's init_outputs, as the
 * native wrappers' gets there): the status of that set-up, t0 the start time. */
SQ_API int sq_capi_init_outputs(void *p, double t0)
{
    sq_instance *c = p;
    if (!c) return SQ_STATUS_ERROR;
    return c->ops->init_outputs ? c->ops->init_outputs(c->model, t0) : SQ_STATUS_OK;
}
/* The stop time of fmi2SetupExperiment (stopTimeDefined): a step ending after it is refused, as
 * the FMI 2.0 wrapper refuses it (sq_check_stop_time). */
SQ_API void sq_capi_set_stop_time(void *p, double stop)
{
    sq_instance *c = p;
    if (!c) return;
    c->stop_time_defined = 1;
    c->stop_time = stop;
}
SQ_API int sq_capi_step(void *p, double t, double h)
{
    sq_instance *c = p;
    if (!c) return SQ_STATUS_ERROR;
    if (sq_check_stop_time(c, t, h, "fmi2DoStep", "fmi2SetupExperiment")) return SQ_STATUS_ERROR;
    return c->ops->step(c->model, t, h);
}
SQ_API size_t sq_capi_state_size(void *p) { sq_instance *c = p; return c ? c->ops->state_size(c->model) : 0; }
SQ_API int sq_capi_serialize(void *p, unsigned char *buf, size_t n)
{
    sq_instance *c = p;
    return c && buf ? c->ops->serialize(c->model, buf, n) : SQ_STATUS_ERROR;
}
SQ_API int sq_capi_deserialize(void *p, const unsigned char *buf, size_t n)
{
    sq_instance *c = p;
    return c && buf ? c->ops->deserialize(c->model, buf, n) : SQ_STATUS_ERROR;
}
