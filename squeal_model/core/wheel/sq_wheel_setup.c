/* CurveSquealWheel co-simulation model: the set-up's pieces below set-up itself (sq_wheel.c) -- the
 * messages (say, fail), the problem lists, the initial condition the variables name (a Table 3 case
 * of the built-in table, quasi_static or custom; a modal_base_file's '# unstable_modes:' line for
 * the All_unstable_* cases when the file lacks their modes) and a modal_base_file's geometry (the
 * parameters the master has not set take the file's values, sq_base.h). Calls: sq_wheel,
 * sq_wheel_run, sq_wheel_lib -> sq_wheel_setup -> sq_base, sq_var; nothing above. */
#include "sq_wheel_impl.h"

#include <ctype.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define problem sq_wheel_problem_
#define trim_copy sq_wheel_trim_copy_

static const sq_var_info *info(int vr) { return &SQ_WHEEL_VARS[vr]; }

void sq_wheel_say_(sq_wheel *w, int level, const char *fmt, ...)
{
    char buf[ERR_LEN];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    if (level == SQ_LOG_ERROR) snprintf(w->err, sizeof w->err, "%s", buf);
    if (w->log) w->log(w->env, level, buf);
}

/* fail: keep the message, log it, stop the instance. */
int sq_wheel_fail_(sq_wheel *w, int status, const char *fmt, ...)
{
    char buf[ERR_LEN];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    w->failed = 1;
    sq_wheel_say_(w, SQ_LOG_ERROR, "%s", buf);
    return status;
}

void sq_wheel_problem_(problems_t *p, const char *fmt, ...)
{
    size_t used = strlen(p->text);
    if (used + 8 >= sizeof p->text) return;
    snprintf(p->text + used, sizeof p->text - used, "\n  - ");
    used = strlen(p->text);
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(p->text + used, sizeof p->text - used, fmt, ap);
    va_end(ap);
    ++p->count;
}

void sq_wheel_problems_from_lines_(problems_t *p, const char *prefix, const char *lines)
{
    const char *s = lines;
    while (*s) {
        const char *e = strchr(s, '\n');
        size_t n = e ? (size_t)(e - s) : strlen(s);
        sq_wheel_problem_(p, "%s%.*s", prefix, (int)n, s);
        s += n + (e ? 1 : 0);
    }
}

char *sq_wheel_trim_copy_(const char *s, char *out, size_t n)
{
    while (*s && isspace((unsigned char)*s)) ++s;
    snprintf(out, n, "%s", s);
    size_t len = strlen(out);
    while (len && isspace((unsigned char)out[len - 1])) out[--len] = 0;
    return out;
}

/* The modes of the comma-separated list (names or numbers) into sel (NULL: count only); each name the
 * base lacks appended to missing (NULL: not kept) and, with p, one problem naming it. Returns how many
 * it lacks. */
static int select_modes(const sq_wheel *w, const char *list, int *sel, int *nsel, problems_t *p, char *missing,
                        size_t mlen)
{
    char modes[SQ_STRING_CAPACITY];
    snprintf(modes, sizeof modes, "%s", list ? list : "");
    int lacking = 0;
    for (char *tok = modes; tok; ) {
        char *comma = strchr(tok, ',');
        if (comma) *comma = 0;
        char t[SQ_NAME_LEN + 64];
        trim_copy(tok, t, sizeof t);
        if (t[0]) {
            int idx = sq_base_index(&w->base, t);
            if (idx >= 0) {
                if (sel) sel[(*nsel)++] = idx;
            } else {
                ++lacking;
                if (p)
                    problem(p, "mode = '%.64s' is not in the modal base; allowed: mode numbers %d..%d or their names",
                            t, w->base.number[0], w->base.number[w->base.n - 1]);
                if (missing)
                    snprintf(missing + strlen(missing), mlen - strlen(missing), "%s%.64s", missing[0] ? ", " : "", t);
            }
        }
        tok = comma ? comma + 1 : NULL;
    }
    return lacking;
}

/* The initial condition: kind, epsilon and selected modes; problems appended. */
int sq_wheel_resolve_ic_(sq_wheel *w, int *kind, double *eps, int **sel, int *nsel, problems_t *p)
{
    char name[256];
    trim_copy(w->v.initial_condition, name, sizeof name);
    *sel = NULL; *nsel = 0;
    const char *mode_list = NULL;
    int from_case = 0;   /* a Table 3 case of the built-in table (not custom) */
    if (strcmp(name, "custom") == 0) {
        const char *k = w->v.initial_kind;
        char kk[64];
        trim_copy(k, kk, sizeof kk);
        *kind = strcmp(kk, "velocity") == 0 ? SQ_IC_VELOCITY : strcmp(kk, "displacement") == 0 ? SQ_IC_DISPLACEMENT
              : strcmp(kk, "modal") == 0 ? SQ_IC_MODAL : -1;
        if (*kind < 0) { problem(p, "initial_kind = '%.100s' is not one of velocity, displacement, modal", kk); return -1; }
        *eps = w->v.initial_epsilon;
        mode_list = w->v.initial_modes;
    } else if (strcmp(name, "quasi_static") == 0) {
        *kind = SQ_IC_QUASI_STATIC; *eps = 0.0;
        return 0;
    } else {
        const sq_case *c = NULL;
        for (int i = 0; i < w->data->n_cases; ++i) if (strcmp(w->data->cases[i].name, name) == 0) c = &w->data->cases[i];
        if (!c) {
            char all[2048] = "";
            for (int i = 0; i < w->data->n_cases; ++i)
                snprintf(all + strlen(all), sizeof all - strlen(all), ", %s", w->data->cases[i].name);
            problem(p, "initial_condition = '%.200s' is not one of quasi_static, custom%s", name, all);
            return -1;
        }
        *kind = c->kind; *eps = c->epsilon;
        mode_list = c->modes;
        from_case = 1;
    }
    if (*kind != SQ_IC_MODAL) return 0;
    if (from_case && w->base.unstable && strncmp(name, "All_unstable", 12) == 0
        && select_modes(w, mode_list, NULL, NULL, NULL, NULL, 0) > 0)
        mode_list = w->base.unstable;   /* the base file's own unstable modes (its '# unstable_modes:' line) */
    int cap = 1;
    for (const char *c = mode_list ? mode_list : ""; *c; ++c) cap += *c == ',';
    *sel = malloc(sizeof(int) * (size_t)cap);
    if (!*sel) { problem(p, "out of memory"); return -1; }
    char missing[1024] = "";
    /* a custom list: one problem per mode it lacks; a case of the built-in table: one naming them all */
    int bad = select_modes(w, mode_list, *sel, nsel, from_case ? NULL : p, missing, sizeof missing) > 0;
    if (from_case && missing[0])   /* a case of the built-in table, on a modal_base_file without its modes */
        problem(p, "initial_condition = '%.100s' disturbs modes of the built-in base that this modal base lacks (%s); "
                "give the base file its own unstable modes (a line '# unstable_modes: a,b,...', as wheel and "
                "import-modes write it), build the FMU with this base (build-fmu --base FILE: its All_unstable_* "
                "cases are that base's own unstable modes), or give initial_condition = custom with initial_kind = "
                "modal and initial_modes", name, missing);
    if (!bad && *nsel == 0) { problem(p, "initial_modes = '' is empty; a modal disturbance needs at least one mode"); bad = 1; }
    return bad ? -1 : 0;
}

/* A modal_base_file's geometry lines (sq_base.h) start the wheel parameters the master has not set
 * (the values it reads back after set-up); one it set keeps its value, with a warning where the file
 * says otherwise. Each value taken is checked as the parameter is. */
void sq_wheel_apply_geometry_(sq_wheel *w, const char *path, problems_t *P)
{
    for (int g = 0; g < SQ_BASE_N_GEO; ++g) {
        double x = w->base.geo[g];
        if (isnan(x)) continue;
        int vr = -1;
        for (int i = 0; i < SQ_WHEEL_N_VARS && vr < 0; ++i)
            if (strcmp(info(i)->name, SQ_BASE_GEO_PARAMS[g]) == 0) vr = i;
        if (vr < 0) continue;
        const sq_var_info *vi = info(vr);
        double *p = (double *)((char *)&w->v + vi->offset);
        if (w->set_by_master[vr]) {
            if (*p != x)
                sq_wheel_say_(w, SQ_LOG_WARNING, "%s = %g %s as the master set it, not the '# %s: %g' of "
                              "modal_base_file = '%s'", vi->name, *p, vi->unit, SQ_BASE_GEO_KEYS[g], x, path);
            continue;
        }
        char msg[1024];
        if (!sq_var_check(vi, x, "", msg, sizeof msg)) {
            problem(P, "modal_base_file = '%s': # %s: %s", path, SQ_BASE_GEO_KEYS[g], msg);
            continue;
        }
        *p = x;
    }
    sq_wheel_vars *v = &w->v;
    if (v->hub_radius > v->wheel_radius)
        problem(P, "modal_base_file = '%s': hub_radius = %g m is outside the allowed range [0, wheel_radius = %g m]",
                path, v->hub_radius, v->wheel_radius);
}
