/* CurvingBogie co-simulation model (see sq_curving.h; equations in sq_bogie.h). */
#include "sq_curving.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sq_bogie.h"

#define MODEL_ID 0x53514231u  /* "SQB1" */
#define N_OUT 9

struct sq_curving {
    sq_curving_vars v;
    sq_log_fn log;
    void *env;
    int ready, failed;
    double t0, t;
    sq_bogie_params p;
    char err[4096];
};

static void fail(sq_curving *m, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(m->err, sizeof m->err, fmt, ap);
    va_end(ap);
    m->failed = 1;
    if (m->log) m->log(m->env, SQ_LOG_ERROR, m->err);
}

sq_curving *sq_curving_new(sq_log_fn log, void *env)
{
    sq_curving *m = calloc(1, sizeof *m);
    if (!m) return NULL;
    m->log = log;
    m->env = env;
    sq_vars_set_defaults(SQ_CURVING_VARS, SQ_CURVING_N_VARS, &m->v);
    return m;
}

void sq_curving_free(sq_curving *m) { free(m); }
sq_curving_vars *sq_curving_vars_of(sq_curving *m) { return &m->v; }
double sq_curving_time(sq_curving *m) { return m->t; }

void sq_curving_reset(sq_curving *m)
{
    sq_vars_set_defaults(SQ_CURVING_VARS, SQ_CURVING_N_VARS, &m->v);
    m->ready = m->failed = 0;
    m->t0 = m->t = 0.0;
    m->err[0] = 0;
}

static void params(sq_curving *m)
{
    const sq_curving_vars *v = &m->v;
    m->p.semi_wheelbase = v->semi_wheelbase;
    m->p.contact_distance = v->contact_distance;
    m->p.wheel_radius = v->wheel_radius;
    m->p.conicity = v->conicity;
    m->p.flangeway_clearance = v->flangeway_clearance;
    m->p.creep_ratio = v->creep_ratio;
    m->p.static_wheel_load = v->static_wheel_load;
    m->p.cg_height = v->cg_height;
    m->p.tangent_length = v->tangent_length;
    m->p.transition_length = v->transition_length;
    m->p.curve_length = v->curve_length;
    m->p.radius = v->radius;
    m->p.cant = v->cant;
    m->p.exit_transition_length = v->exit_transition_length;
    m->p.exit_tangent_length = v->exit_tangent_length;
}

/* The bogie's clock: the master's time rounded to whole nanoseconds (libcosim's own resolution).
 * Masters keep time differently (libcosim in integer nanoseconds, passing t_k = k dt / 1e9 and
 * h = t_{k+1} - t_k; ecos as a double that accumulates t_{k+1} = t_k + h): rounded, both give the
 * same t, so the same position and the same outputs bit for bit. The position error is at most
 * V * 0.5 ns (4 nm at 8 m/s). */
static double clock_ns(double t)
{
    return fabs(t) < 9e6 ? floor(t * 1e9 + 0.5) / 1e9 : t;   /* beyond 9e6 s (~104 days): kept as given */
}

static int evaluate(sq_curving *m, double t)
{
    sq_curving_vars *v = &m->v;
    sq_bogie_outputs o;
    double x = v->start_position + v->speed * (t - m->t0);
    int rc = sq_bogie_eval(&m->p, x, v->speed, &o);
    v->position = x;
    v->angle_of_attack = o.alpha;
    v->rolling_speed = o.v_x;
    v->normal_load_inner = o.n_inner;
    v->normal_load_outer = o.n_outer;
    v->curvature = o.curvature;
    v->track_cant = o.cant;
    v->lateral_acceleration = o.lateral_acceleration;
    v->angle_of_attack_trailing = o.alpha_trailing;
    v->longitudinal_creepage_inner = o.xi_inner;
    v->longitudinal_creepage_outer = o.xi_outer;
    return rc;
}

void sq_curving_init_outputs(sq_curving *m)
{
    params(m);
    m->t0 = m->t;
    if (sq_bogie_check(&m->p) == SQ_BOGIE_OK) evaluate(m, m->t);
}

int sq_curving_init(sq_curving *m, double start_time)
{
    char text[4096] = "", msg[512];
    int count = 0;
    for (int i = 0; i < SQ_CURVING_N_VARS; ++i) {
        const sq_var_info *vi = &SQ_CURVING_VARS[i];
        if (vi->causality != SQ_PARAMETER || vi->type != SQ_REAL) continue;
        double x = *(const double *)((const char *)&m->v + vi->offset);
        if (!sq_var_check(vi, x, "", msg, sizeof msg)) {
            snprintf(text + strlen(text), sizeof text - strlen(text), "\n  - %s", msg);
            ++count;
        }
    }
    params(m);
    if (!count && sq_bogie_check(&m->p) != SQ_BOGIE_OK) {
        double lo = 0.5 * m->v.contact_distance * m->v.conicity / m->v.wheel_radius;
        snprintf(text + strlen(text), sizeof text - strlen(text), "\n  - creep_ratio = %g must exceed conicity "
                 "contact_distance / (2 wheel_radius) = %.4g", m->v.creep_ratio, lo);
        ++count;
    }
    if (count) {
        fail(m, "invalid FMU set-up:%s", text);
        return SQ_STATUS_ERROR;
    }
    m->t0 = m->t = clock_ns(start_time);
    m->failed = 0;
    m->ready = 1;
    evaluate(m, m->t);
    return SQ_STATUS_OK;
}

int sq_curving_step(sq_curving *m, double t, double h)
{
    if (m->failed) {   /* logged; the first error stays the one kept (a message that does not nest) */
        char buf[3200];
        snprintf(buf, sizeof buf, "stopped after an earlier error: %.3000s", m->err);
        if (m->log) m->log(m->env, SQ_LOG_ERROR, buf);
        return SQ_STATUS_DISCARD;
    }
    if (!m->ready) { fail(m, "the model is not initialized"); return SQ_STATUS_ERROR; }
    if (!(isfinite(h) && h > 0.0)) {
        char hs[40];
        sq_format_double(h, hs, sizeof hs);
        fail(m, "communication step size = %s s must be > 0", hs);
        return SQ_STATUS_DISCARD;
    }
    m->t = clock_ns(t + h);   /* the master's time: x = x0 + V (t + h - t_start), to 1 ns */
    evaluate(m, m->t);
    return SQ_STATUS_OK;
}

typedef struct { double t0, t; double out[N_OUT]; int failed; } state_t;

size_t sq_curving_state_size(sq_curving *m) { return m->ready ? sizeof(sq_state_header) + sizeof(state_t) : 0; }

static unsigned long long layout(const sq_curving *m)
{
    return sq_fnv1a(&m->p, sizeof m->p, SQ_FNV_OFFSET);
}

int sq_curving_serialize(sq_curving *m, unsigned char *buf, size_t size)
{
    if (!m->ready || size < sq_curving_state_size(m)) {
        if (m->log) m->log(m->env, SQ_LOG_ERROR, "no state to save, or the buffer is too small");
        return SQ_STATUS_ERROR;
    }
    state_t s;
    memset(&s, 0, sizeof s);
    s.t0 = m->t0; s.t = m->t; s.failed = m->failed;
    memcpy(s.out, &m->v.angle_of_attack, sizeof s.out);
    memcpy(buf + sizeof(sq_state_header), &s, sizeof s);
    sq_state_header h;
    sq_state_header_fill(&h, MODEL_ID, layout(m), buf + sizeof h, sizeof s);
    memcpy(buf, &h, sizeof h);
    return SQ_STATUS_OK;
}

int sq_curving_deserialize(sq_curving *m, const unsigned char *buf, size_t size)
{
    char err[512];
    if (!m->ready) {
        if (m->log) m->log(m->env, SQ_LOG_ERROR, "cannot restore a state into an instance that is not initialized");
        return SQ_STATUS_ERROR;
    }
    if (sq_state_header_check(buf, size, MODEL_ID, layout(m), sizeof(state_t), err, sizeof err)) {
        if (m->log) m->log(m->env, SQ_LOG_ERROR, err);
        return SQ_STATUS_ERROR;
    }
    state_t s;
    memcpy(&s, buf + sizeof(sq_state_header), sizeof s);
    m->t0 = s.t0; m->t = s.t; m->failed = s.failed;
    memcpy(&m->v.angle_of_attack, s.out, sizeof s.out);
    return SQ_STATUS_OK;
}
