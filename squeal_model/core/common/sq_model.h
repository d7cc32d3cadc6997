/* What an FMI wrapper (fmu_src/native/fmi2.c, fmi3.c) or a Python holder needs from a model of
 * the C core: create/destroy, its variable struct and table, reset to the start values, set-up
 * (after the master has set parameters and start inputs), one communication step, the state
 * as a byte block, and a hook before a variable is read (outputs a model computes on demand).
 * No FMI types, no Python: the wrappers map onto these and hold no physics.
 * Every function reports problems through the model's log callback (variable, value, range)
 * and a return code, never by crashing.
 */
#ifndef SQ_MODEL_H
#define SQ_MODEL_H
#include <stddef.h>

#include "sq_var.h"

enum { SQ_STATUS_OK = 0, SQ_STATUS_WARNING = 1, SQ_STATUS_DISCARD = 2, SQ_STATUS_ERROR = 3 };

/* The most internal steps one communication step may take: a longer step is refused with a
 * message (SQ_STATUS_DISCARD) instead of running for hours. */
#define SQ_MAX_INTERNAL_STEPS 1000000000LL

/* A communication step within SQ_STEP_TOLERANCE time_step of a whole number r of internal steps
 * runs r steps (r = 0: it is accepted and the state does not advance); any other step h > 0 runs
 * floor(h / time_step) steps and one remainder step of the rest (sq_wheel.h). */
#define SQ_STEP_TOLERANCE 1e-6

typedef struct {
    const char *identifier;
    const sq_var_info *vars;
    int n_vars;
    void *(*create)(sq_log_fn log, void *env);
    void (*destroy)(void *model);
    void *(*vars_ptr)(void *model);
    void (*reset)(void *model);
    int (*init)(void *model, double start_time);          /* SQ_STATUS_* */
    int (*step)(void *model, double t, double h);         /* SQ_STATUS_* */
    size_t (*state_size)(void *model);
    int (*serialize)(void *model, unsigned char *buf, size_t size);          /* SQ_STATUS_* */
    int (*deserialize)(void *model, const unsigned char *buf, size_t size);  /* SQ_STATUS_* */
    double (*time)(void *model);                          /* model time [s] */
    int (*init_outputs)(void *model, double start_time);   /* outputs in initialization mode, at the values
                                                              set so far (SQ_STATUS_*; NULL: none) */
    void (*prepare_get)(void *model, int vr);   /* before variable vr is read: outputs evaluated on
                                                   demand brought up to date (NULL: none) */
    void (*note_set)(void *model, int vr);      /* variable vr is being set by the master (NULL: not
                                                   needed): the wheel lets a modal_base_file's geometry
                                                   start the parameters the master left alone */
} sq_model_ops;

/* Byte-block header of every serialized state: checked field by field before any use. */
typedef struct {
    char magic[8];            /* "SQSTATE\0" */
    unsigned int version;     /* SQ_STATE_VERSION */
    unsigned int endian;      /* 0x01020304 written natively */
    unsigned int double_size; /* 8 */
    unsigned int model_id;    /* which model (hash of its identifier) */
    unsigned long long layout;   /* hash of the configuration (sizes, base, step): a state only
                                    restores into an instance set up the same way */
    unsigned long long payload;  /* bytes after the header */
    unsigned long long checksum; /* FNV-1a of the payload */
} sq_state_header;

#define SQ_STATE_VERSION 1u

unsigned long long sq_fnv1a(const void *data, size_t n, unsigned long long h);
#define SQ_FNV_OFFSET 1469598103934665603ULL

/* Write the header for a payload; check one (returns 0, or -1 with a message in err). */
void sq_state_header_fill(sq_state_header *h, unsigned int model_id, unsigned long long layout,
                          const unsigned char *payload, size_t payload_size);
int sq_state_header_check(const unsigned char *buf, size_t size, unsigned int model_id,
                          unsigned long long layout, size_t payload_size, char *err, size_t errlen);

#endif
