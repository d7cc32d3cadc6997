/* Variable descriptors shared by every model of the C core and its FMI wrappers.
 *
 * A model's variables live in one plain struct (generated from squeal_model/variables.py as
 * sq_<model>_vars.h); each has a descriptor: name, type, causality, byte offset in the
 * struct, start value, range [min, max] (open ends flagged) and, for Strings, the allowed
 * values ("a|b|c", empty = free text). Value references are positions in the table.
 * sq_var_check() writes the one-line message "name = value unit is outside the allowed
 * range [lo, hi] unit" that every layer reports.
 */
#ifndef SQ_VAR_H
#define SQ_VAR_H
#include <stddef.h>

#define SQ_STRING_CAPACITY 4096

enum { SQ_REAL = 0, SQ_BOOLEAN = 1, SQ_STRING = 2 };
enum { SQ_INPUT = 0, SQ_OUTPUT = 1, SQ_PARAMETER = 2 };
enum { SQ_LOG_INFO = 0, SQ_LOG_WARNING = 1, SQ_LOG_ERROR = 2 };

typedef struct {
    const char *name;
    int type;
    int causality;
    size_t offset;
    double start;
    const char *start_string;
    int has_min;
    double min;
    int has_max;
    double max;
    int lo_open;
    int hi_open;
    const char *unit;
    const char *choices;
} sq_var_info;

/* Message sink: level is SQ_LOG_*; env is the caller's pointer. */
typedef void (*sq_log_fn)(void *env, int level, const char *message);

/* Set every variable of the struct at vars to its start value. */
void sq_vars_set_defaults(const sq_var_info *info, int n, void *vars);

/* 1 when value is finite and inside the range of info; else 0 and, if msg, the message. */
int sq_var_check(const sq_var_info *info, double value, const char *prefix, char *msg, size_t msglen);

/* 1 when the String s is one of info->choices (or choices is empty); else 0 and a message. */
int sq_var_check_choice(const sq_var_info *info, const char *s, char *msg, size_t msglen);

/* Python-repr-like shortest round-trip formatting of a double ("0.3", "1e-06", "nan", "inf"). */
void sq_format_double(double x, char *buf, size_t len);

#endif
