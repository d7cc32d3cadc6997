/* What the FMI 2.0 and FMI 3.0 wrappers (fmi2.c, fmi3.c) and the slave's C API (sq_capi.c)
 * share: the instance record, its state machine, checked variable access through the model's
 * table, the log categories, messages and the FMU state blob. No physics here: every call maps
 * onto the model's operations (squeal_model/core/sq_model.h). The model is chosen at build
 * time by the glue (sq_glue_wheel.c or sq_glue_bogie.c: sq_fmu_ops()) and the generated
 * sq_fmu_glue.h (SQ_FMU_TOKEN, SQ_FMU_IDENTIFIER).
 *
 * THE STATE MACHINE (FMI 2.0 section 4.2.4, "State Machine of Calling Sequence from Master to
 * Slave", and its table of the functions allowed per state; FMI 3.0 chapter 4, the
 * Co-Simulation state machine, with the per-state lists of allowed functions; the masks of the
 * Modelica Reference-FMUs follow the same tables). One bit per state; every exported function
 * checks the instance's state against its mask before anything else:
 *
 *   state          FMI 2.0 name         FMI 3.0 name          entered by
 *   SQ_INSTANTIATED instantiated        Instantiated          Instantiate, Reset
 *   SQ_INIT        initializationMode   InitializationMode    EnterInitializationMode
 *   SQ_STEP        stepComplete         StepMode              ExitInitializationMode (OK), DoStep
 *                                                             (OK), SetFMUstate from STEP_FAILED/ERROR
 *   SQ_STEP_FAILED stepFailed           (FMI 3.0: StepMode,   DoStep returned Discard (a bad input
 *                                        terminateSimulation)  mid-run: the model stays stopped)
 *   SQ_TERMINATED  terminated           Terminated            Terminate
 *   SQ_ERROR       error                (the error state of   the model failed: ExitInitializationMode
 *                                        section 2.2.3)        (a bad parameter), DoStep (Error)
 *   never entered: stepInProgress, stepCanceled (steps are synchronous: canRunAsynchronuously =
 *   false), fatal (no function returns Fatal), and in FMI 3.0 Event Mode (hasEventMode = false),
 *   Configuration / Reconfiguration Mode (no structural parameters), Intermediate Update Mode
 *   (providesIntermediateUpdate = false), Clock Activation Mode (co-simulation only).
 *
 * A call in a state its mask does not hold, with a null instance, a null array with a non-zero
 * count, or a null output pointer is refused: fmi2Error / fmi3Error, a message naming the
 * function and the state (or the argument), and nothing changes (no pointer is dereferenced, the
 * instance keeps its state: the standard leaves what a master may do after such an error to the
 * error state's short list; this FMU is stricter about what it accepts than what it needs).
 * A null instance has nobody to log to: only the status says it.
 *
 * Steps: fmi2DoStep / fmi3DoStep refuse (Error, with a message) a step that ends after the stop
 * time set by fmi2SetupExperiment(stopTimeDefined) / fmi3EnterInitializationMode(stopTimeDefined)
 * (beyond a rounding tolerance of 1e-9 max(1 s, |stop time|)), as FMI 2.0 section 2.1.6 and
 * FMI 3.0 prescribe; a step that would need more than SQ_MAX_INTERNAL_STEPS (sq_model.h, 1e9)
 * internal steps is refused by the model (Discard, with a message) instead of running for ever.
 *
 * Log categories (declared in the modelDescription, <LogCategories>): logStatusError (errors:
 * refused calls, bad parameters or inputs), logStatusWarning (the model's warnings: wheel lift,
 * creepage regularized), logEvents (state transitions of the instance, and the model's
 * information messages). At instantiation the first two are on and logEvents follows loggingOn;
 * fmi2SetDebugLogging / fmi3SetDebugLogging switch the named categories (none named: all) on or
 * off; an unknown category name is an error naming it and the known ones.
 */
#ifndef SQ_FMI_COMMON_H
#define SQ_FMI_COMMON_H
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sq_model.h"
#include "sq_fmu_glue.h"

enum {
    SQ_INSTANTIATED = 1 << 0,
    SQ_INIT = 1 << 1,
    SQ_STEP = 1 << 2,
    SQ_STEP_FAILED = 1 << 3,
    SQ_TERMINATED = 1 << 4,
    SQ_ERROR = 1 << 5,
    SQ_IN_PROGRESS = 1 << 6,   /* never entered */
    SQ_CANCELED = 1 << 7,      /* never entered */
    SQ_FATAL = 1 << 8,         /* never entered */
    SQ_N_STATES = 9
};
#define SQ_ANY_STATE ((1 << SQ_N_STATES) - 1)

/* Log categories: the names declared in the modelDescription (squeal_model/fmu/description.py writes
 * the same list; tests/test_fmu_sources.py checks both agree). */
enum { SQ_CAT_ERROR = 1 << 0, SQ_CAT_WARNING = 1 << 1, SQ_CAT_EVENTS = 1 << 2, SQ_N_CATS = 3 };
static const char *const SQ_CATEGORY_NAMES[SQ_N_CATS] = {"logStatusError", "logStatusWarning", "logEvents"};

/* Refuse a step needing more communication time than this after the stop time [s, relative]. */
#define SQ_STOP_TIME_TOLERANCE 1e-9

typedef struct sq_instance sq_instance;
typedef void (*sq_emit_fn)(sq_instance *c, int level, const char *category, const char *msg);

struct sq_instance {
    const sq_model_ops *ops;
    void *model;
    char *name;
    unsigned log_mask;     /* SQ_CAT_* switched on */
    int state;             /* one SQ_* state bit */
    double start_time;
    int stop_time_defined;
    double stop_time;
    const char *const *state_names;   /* the FMI version's names, by bit position */
    sq_emit_fn emit;       /* the FMI version's logger call */
    void *fmi_env;         /* componentEnvironment / instanceEnvironment */
    void *fmi_logger;      /* the master's callback */
};

/* A saved FMU state: the model's serialized byte block, tagged so that a state object of
 * another FMU (or one already freed) is refused instead of misread. */
#define SQ_BLOB_MAGIC 0x53514253u   /* "SQBS" */
typedef struct { unsigned magic; size_t size; unsigned char data[]; } sq_blob;

static inline const char *sq_state_name(const sq_instance *c, int state)
{
    for (int i = 0; i < SQ_N_STATES; ++i)
        if (state == (1 << i)) return c->state_names ? c->state_names[i] : "?";
    return "?";
}

static inline unsigned sq_category_of(int level)
{
    return level == SQ_LOG_ERROR ? SQ_CAT_ERROR : level == SQ_LOG_WARNING ? SQ_CAT_WARNING : SQ_CAT_EVENTS;
}

static inline void sq_say(sq_instance *c, int level, const char *msg)
{
    unsigned cat = sq_category_of(level);
    if (!(c->log_mask & cat) || !c->emit) return;
    int i = cat == SQ_CAT_ERROR ? 0 : cat == SQ_CAT_WARNING ? 1 : 2;
    c->emit(c, level, SQ_CATEGORY_NAMES[i], msg);
}

static inline void sq_model_log(void *env, int level, const char *msg) { sq_say(env, level, msg); }

static inline void sq_vsay(sq_instance *c, int level, const char *fmt, va_list ap)
{
    char buf[1024];
    vsnprintf(buf, sizeof buf, fmt, ap);
    sq_say(c, level, buf);
}

static inline void sq_error(sq_instance *c, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    sq_vsay(c, SQ_LOG_ERROR, fmt, ap);
    va_end(ap);
}

/* 1 when state is one of this FMU's state objects, else 0 with a message. */
static inline int sq_blob_ok(sq_instance *c, const void *state, const char *fn)
{
    if (state && ((const sq_blob *)state)->magic == SQ_BLOB_MAGIC) return 1;
    sq_error(c, "%s: the FMU state is not one this FMU made (or it was freed)", fn);
    return 0;
}

static inline void sq_blob_free(sq_blob *b)
{
    if (b) b->magic = 0;
    free(b);
}

/* Move to a new state (logged under logEvents). */
static inline void sq_enter(sq_instance *c, int state, const char *fn)
{
    if (c->state != state && (c->log_mask & SQ_CAT_EVENTS)) {
        char buf[200];
        snprintf(buf, sizeof buf, "%s: %s -> %s", fn, sq_state_name(c, c->state), sq_state_name(c, state));
        sq_say(c, SQ_LOG_INFO, buf);
    }
    c->state = state;
}

/* 1 when the instance is in one of the states of mask, else 0 with a message. */
static inline int sq_allowed(sq_instance *c, int mask, const char *fn)
{
    if (c->state & mask) return 1;
    char allowed[400] = "";
    size_t k = 0;
    for (int i = 0; i < SQ_N_STATES && k < sizeof allowed - 40; ++i)
        if (mask & (1 << i))
            k += (size_t)snprintf(allowed + k, sizeof allowed - k, "%s%s", k ? ", " : "", c->state_names[i]);
    sq_error(c, "%s is not allowed in state %s (allowed in: %s)", fn, sq_state_name(c, c->state),
             k ? allowed : "no state of this FMU");
    return 0;
}

/* 1 when p is non-null or count is 0, else 0 with a message naming the argument. */
static inline int sq_nonnull(sq_instance *c, const void *p, size_t count, const char *fn, const char *arg)
{
    if (p || count == 0) return 1;
    if (count == (size_t)-1) sq_error(c, "%s: %s is a null pointer", fn, arg);
    else sq_error(c, "%s: %s is a null pointer with a count of %lu", fn, arg, (unsigned long)count);
    return 0;
}
#define SQ_PTR ((size_t)-1)   /* sq_nonnull's count of a single output pointer */

/* The category mask of names[0..n-1] (n = 0: all), or -1 with a message naming the unknown one. */
static inline long sq_categories(sq_instance *c, size_t n, const char *const names[], const char *fn)
{
    if (n == 0) return (1 << SQ_N_CATS) - 1;
    if (!sq_nonnull(c, names, n, fn, "categories")) return -1;
    long mask = 0;
    for (size_t i = 0; i < n; ++i) {
        int found = -1;
        for (int j = 0; j < SQ_N_CATS && names[i]; ++j)
            if (strcmp(names[i], SQ_CATEGORY_NAMES[j]) == 0) found = j;
        if (found < 0) {
            sq_error(c, "%s: category '%s' is not a log category of this FMU (%s, %s, %s)", fn,
                     names[i] ? names[i] : "(null)", SQ_CATEGORY_NAMES[0], SQ_CATEGORY_NAMES[1], SQ_CATEGORY_NAMES[2]);
            return -1;
        }
        mask |= 1L << found;
    }
    return mask;
}

static inline sq_instance *sq_instance_new(const char *name, int logging_on, const char *const *state_names,
                                           sq_emit_fn emit, void *env, void *logger)
{
    sq_instance *c = calloc(1, sizeof *c);
    if (!c) return NULL;
    c->ops = sq_fmu_ops();
    c->name = malloc(strlen(name ? name : "") + 1);
    if (!c->name) { free(c); return NULL; }
    strcpy(c->name, name ? name : "");
    c->log_mask = SQ_CAT_ERROR | SQ_CAT_WARNING | (logging_on ? SQ_CAT_EVENTS : 0u);
    c->state_names = state_names;
    c->emit = emit;
    c->fmi_env = env;
    c->fmi_logger = logger;
    c->model = c->ops->create(sq_model_log, c);
    if (!c->model) { free(c->name); free(c); return NULL; }
    c->state = SQ_INSTANTIATED;
    return c;
}

static inline void sq_instance_free(sq_instance *c)
{
    if (!c) return;
    c->ops->destroy(c->model);
    free(c->name);
    free(c);
}

/* Back to the instantiated state with the start values (fmi2Reset / fmi3Reset). */
static inline void sq_instance_reset(sq_instance *c, const char *fn)
{
    c->ops->reset(c->model);
    c->start_time = 0.0;
    c->stop_time_defined = 0;
    c->stop_time = 0.0;
    sq_enter(c, SQ_INSTANTIATED, fn);
}

/* Set-up of the model (ExitInitializationMode): SQ_STEP, or SQ_ERROR when the model refuses. */
static inline int sq_instance_init(sq_instance *c, const char *fn)
{
    int s = c->ops->init(c->model, c->start_time);
    sq_enter(c, s == SQ_STATUS_OK || s == SQ_STATUS_WARNING ? SQ_STEP : SQ_ERROR, fn);
    return s;
}

/* 0 when the step [t, t + h] ends by the stop time (or none is defined), else -1 (a message). */
static inline int sq_check_stop_time(sq_instance *c, double t, double h, const char *fn, const char *where)
{
    if (!c->stop_time_defined) return 0;
    double end = t + h, tol = SQ_STOP_TIME_TOLERANCE * fmax(1.0, fabs(c->stop_time));
    if (end <= c->stop_time + tol) return 0;
    sq_error(c, "%s: the step from t = %.17g s by %.17g s ends at %.17g s, after the stop time %.17g s set in %s",
             fn, t, h, end, c->stop_time, where);
    return -1;
}

static inline const sq_var_info *sq_lookup(sq_instance *c, unsigned int vr, int type, const char *fn)
{
    if (vr >= (unsigned int)c->ops->n_vars) {
        sq_error(c, "%s: value reference %u is not a variable of this FMU (0..%d)", fn, vr, c->ops->n_vars - 1);
        return NULL;
    }
    const sq_var_info *v = &c->ops->vars[vr];
    if (v->type != type) {
        static const char *names[3] = {"Real/Float64", "Boolean", "String"};
        sq_error(c, "%s: variable %s (value reference %u) is a %s, not a %s", fn, v->name, vr, names[v->type],
                 names[type]);
        return NULL;
    }
    return v;
}

static inline void *sq_addr(sq_instance *c, const sq_var_info *v)
{
    return (char *)c->ops->vars_ptr(c->model) + v->offset;
}

/* The address of a variable about to be read: the model brings an output it evaluates on demand
 * up to date first (the wheel's spectrum of the monitor window). */
static inline void *sq_read_addr(sq_instance *c, const sq_var_info *v)
{
    if (c->ops->prepare_get) c->ops->prepare_get(c->model, (int)(v - c->ops->vars));
    return sq_addr(c, v);
}

/* Before a get in initialization mode that reads an output: the model computes its outputs at the
 * values set so far (ops->init_outputs; once per distinct set of values), so that they read what
 * they read right after ExitInitializationMode. 0, or -1 (the model's set-up refused them: its
 * message, and one naming the call). */
static inline int sq_init_outputs(sq_instance *c, const unsigned int vr[], size_t nvr, const char *fn)
{
    if (c->state != SQ_INIT || !c->ops->init_outputs) return 0;
    int any = 0;
    for (size_t i = 0; i < nvr && !any; ++i)
        any = vr[i] < (unsigned int)c->ops->n_vars && c->ops->vars[vr[i]].causality == SQ_OUTPUT;
    if (!any || c->ops->init_outputs(c->model, c->start_time) < SQ_STATUS_DISCARD) return 0;
    sq_error(c, "%s in initialization mode: the outputs cannot be computed at the values set (the set-up's "
             "message above)", fn);
    return -1;
}

/* 0 when the variable may be set now, else -1 (and a message). */
static inline int sq_settable(sq_instance *c, const sq_var_info *v, const char *fn)
{
    if (v->causality == SQ_OUTPUT) { sq_error(c, "%s: %s is an output; it cannot be set", fn, v->name); return -1; }
    if (v->causality == SQ_PARAMETER && c->state != SQ_INSTANTIATED && c->state != SQ_INIT) {
        sq_error(c, "%s: %s is a fixed parameter; set it before leaving initialization mode", fn, v->name);
        return -1;
    }
    if (c->ops->note_set) c->ops->note_set(c->model, (int)(v - c->ops->vars));
    return 0;
}

/* The checked set of a String variable (s NULL: refused). 0, or -1 with a message. */
static inline int sq_set_string(sq_instance *c, const sq_var_info *v, const char *s, const char *fn)
{
    if (!s) { sq_error(c, "%s: the value of %s is a null pointer", fn, v->name); return -1; }
    size_t n = strlen(s);
    if (n >= SQ_STRING_CAPACITY) {
        sq_error(c, "%s: %s is %lu bytes long; at most %d are allowed", fn, v->name, (unsigned long)n,
                 SQ_STRING_CAPACITY - 1);
        return -1;
    }
    memcpy(sq_addr(c, v), s, n + 1);
    return 0;
}

/* A new blob with the model's state, or NULL (message logged). */
static inline sq_blob *sq_save(sq_instance *c)
{
    size_t n = c->ops->state_size(c->model);
    if (n == 0) { sq_error(c, "no state to save: the instance is not initialized"); return NULL; }
    sq_blob *b = malloc(sizeof(sq_blob) + n);
    if (!b) { sq_error(c, "out of memory saving the state"); return NULL; }
    b->magic = SQ_BLOB_MAGIC;
    b->size = n;
    if (c->ops->serialize(c->model, b->data, n) != SQ_STATUS_OK) { sq_blob_free(b); return NULL; }
    return b;
}

/* A blob from serialized bytes, checked before it is accepted (header, size, layout,
 * checksum): restored into the model, then the model's current state put back. NULL (and a
 * logged message) for a bad block. */
static inline sq_blob *sq_blob_from_bytes(sq_instance *c, const unsigned char *in, size_t size)
{
    sq_blob *cur = sq_save(c);
    if (!cur) return NULL;
    int s = c->ops->deserialize(c->model, in, size);
    c->ops->deserialize(c->model, cur->data, cur->size);
    sq_blob_free(cur);
    if (s != SQ_STATUS_OK) return NULL;
    sq_blob *b = malloc(sizeof(sq_blob) + size);
    if (!b) { sq_error(c, "out of memory reading a serialized state"); return NULL; }
    b->magic = SQ_BLOB_MAGIC;
    b->size = size;
    memcpy(b->data, in, size);
    return b;
}

/* Restore a saved state (SetFMUstate): from a failed step or the error state the instance is
 * back in step mode. The model's status. */
static inline int sq_restore(sq_instance *c, const sq_blob *b, const char *fn)
{
    int s = c->ops->deserialize(c->model, b->data, b->size);
    if (s == SQ_STATUS_OK && (c->state & (SQ_STEP_FAILED | SQ_ERROR))) sq_enter(c, SQ_STEP, fn);
    return s;
}

/* Serialize a saved state into out (size bytes); 0, or -1 with a message. */
static inline int sq_blob_copy_out(sq_instance *c, const sq_blob *b, unsigned char *out, size_t size)
{
    if (size < b->size) {
        sq_error(c, "serializing the state: buffer of %lu bytes, %lu needed", (unsigned long)size,
                 (unsigned long)b->size);
        return -1;
    }
    memcpy(out, b->data, b->size);
    return 0;
}

#endif
