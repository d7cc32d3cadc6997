/* CurveSquealWheel co-simulation model: the communication step and the state block (equations
 * and behaviour in sq_wheel.h; set-up in sq_wheel.c, the monitor outputs in sq_wheel_monitor.c).
 * Calls: sq_wheel_run -> sq_wheel (messages, input checks) -> sq_wheel_monitor; no circle. */
#include "sq_wheel_impl.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sq_energy.h"
#include "sq_law.h"
#include "sq_monitor.h"

/* Move the contact point to y (checked by the caller): phi, the step (sq_loop_move_contact), the
 * energy reference with E0 shifted by the jump of E; phi's version moves on (the sound-power
 * weights follow at the next spectrum of a full window; a refresh pending keeps its phi). */
int sq_wheel_move_contact_(sq_wheel *w, double y)
{
    int n = w->base.n;
    if (w->mon_pending && !w->mon_phi_saved) {   /* the phi of the refresh pending, for its sound power */
        memcpy(w->mon_phi, w->base.phi, sizeof(double) * (size_t)n);
        w->mon_phi_saved = 1;
    }
    if (w->coupled ? sq_wheel_normal_shapes_(w, y, w->v.contact_angle) : sq_base_phi_at(&w->base, y, w->base.phi))
        return -1;
    double e_old = sq_wheel_energy_(w);
    w->u_ref = sq_static_point(n, w->base.phi, w->base.k, w->f_ref, w->q_ref);
    w->energy0 += sq_wheel_energy_(w) - e_old;
    sq_loop_move_contact(&w->L, w->coef, w->unit, w->base.phi, w->s0, w->inv_v, w->n_eff, w->f22);
    w->position = y;
    ++w->phi_moves;
    if (w->coupled) {   /* the normal loop at the new shapes (u_st of the new quasi-static point), its scalars */
        if (sq_wheel_normal_setup_(w)) return -1;
        sq_wheel_normal_scalars_(w);
    }
    return 0;
}

/* The held inputs changed (the load, the creepages): the coupled contact's loop at the new load and the loop
 * scalars of the state (P and F at N(state)); nothing without it. */
static void normal_hold(sq_wheel *w)
{
    if (!w->coupled) return;
    if (w->n_eff > 0.0) sq_wheel_normal_setup_(w);   /* wheel lift: the loop keeps the last load's approach */
    sq_wheel_normal_scalars_(w);
}

/* 1 when y is an allowed contact position (the variable's range and the base's table), else 0
 * with the message naming y and the range in msg. */
int sq_wheel_check_position_(const sq_wheel *w, double y, char *msg, size_t len)
{
    return sq_var_check(&SQ_WHEEL_VARS[SQ_WHEEL_VR_CONTACT_POSITION], y, "input ", msg, len)
        && sq_base_check_position(&w->base, y, "input contact_position", msg, len);
}

/* The loop of the remainder step h_rem (sq_wheel.h: a communication step off the time_step grid):
 * w->L with the coefficients at h_rem and the current phi, computed when h_rem or phi changed and
 * kept for the next step of the same size. 0, or -1 (coefficients not finite, out of memory). */
static int remainder_loop(sq_wheel *w)
{
    if (w->rem_h == w->h_rem && w->rem_at == w->phi_moves) return 0;
    int n = w->base.n;
    if (!w->rem_coef) {
        w->rem_coef = malloc(sizeof(double) * ((size_t)n * SQ_COEF_ROWS + (size_t)sq_pack_len(n)));
        if (!w->rem_coef) return -1;
    }
    w->rem_h = NAN;
    w->Lrem = w->L;
    w->Lrem.coef = w->rem_coef;
    w->Lrem.pk = w->rem_coef + (size_t)n * SQ_COEF_ROWS;
    w->Lrem.h = w->h_rem;
    if (sq_coefficients(w->L.scheme, n, w->base.m, w->base.c, w->base.k, w->base.phi, w->h_rem, w->rem_coef,
                        &w->Lrem.Ga, &w->Lrem.Gb))
        return -1;
    sq_loop_pack(&w->Lrem);
    if (w->coupled && sq_wheel_normal_rem_(w, w->L.scheme, w->h_rem)) return -1;
    w->Lrem.normal = w->coupled ? &w->NLrem : NULL;
    if (w->L.rail && sq_wheel_rail_rows_(w, w->L.scheme, w->h_rem, w->rail_rem_coef, w->rail_rem.s)) return -1;
    w->Lrem.rail = w->L.rail ? &w->rail_rem : NULL;
    w->rem_h = w->h_rem;
    w->rem_at = w->phi_moves;
    return 0;
}

/* -- stepping ------------------------------------------------------------------------------ */

/* On a rail the relative contact velocity of the state depends on the force through the rail's
 * feedthrough (w = Phi V + sum alpha x + d F(w), sq_rail.h): solved again when the held inputs change
 * (the rigid rail's w = Phi V does not move). */
static void rail_velocity(sq_wheel *w)
{
    if (!w->L.rail) return;
    w->sc[SC_W] = sq_loop_contact_velocity(&w->L, sq_dot(w->base.n, w->base.phi, w->V), w->s0, w->inv_v, w->n_eff,
                                           w->f22);
    w->sc[SC_WPREV] = w->sc[SC_W];
}

int sq_wheel_step(sq_wheel *w, double t, double h)
{
    if (w->failed) {   /* logged, but the first error stays the one kept (a message that does not nest) */
        char buf[4200];
        snprintf(buf, sizeof buf, "stopped after an earlier error: %.4000s", w->err);
        if (w->log) w->log(w->env, SQ_LOG_ERROR, buf);
        return SQ_STATUS_DISCARD;
    }
    if (!w->ready) return sq_wheel_fail_(w, SQ_STATUS_ERROR, "the model is not initialized (exit_initialization_mode failed)");
    if (!(h == w->h_comm)) {   /* planned once per distinct step size (NaN: never equal) */
        w->h_comm = NAN; w->n_comm = 0; w->h_rem = 0.0;
        char hs[40], ds[40];
        sq_format_double(h, hs, sizeof hs);
        sq_format_double(w->dt, ds, sizeof ds);
        if (!(isfinite(h) && h > 0)) return sq_wheel_fail_(w, SQ_STATUS_DISCARD, "communication step size = %s s must be > 0", hs);
        double r = nearbyint(h / w->dt);
        if (r > (double)SQ_MAX_INTERNAL_STEPS)
            return sq_wheel_fail_(w, SQ_STATUS_DISCARD, "communication step size = %s s would take %.4g internal steps of "
                        "time_step = %s s; at most %lld are allowed in one step", hs, r, ds, SQ_MAX_INTERNAL_STEPS);
        if (fabs(r * w->dt - h) <= SQ_STEP_TOLERANCE * w->dt) {
            w->n_comm = (long long)r;   /* a whole number of time_step (0: a step too short to advance) */
        } else {
            double m = floor(h / w->dt);
            if (m * w->dt > h) m -= 1.0;   /* floor of the rounded quotient */
            w->n_comm = (long long)m;
            w->h_rem = h - m * w->dt;      /* in (tolerance, time_step): one shorter step after the n_comm */
        }
        w->h_comm = h;
    }
    sq_wheel_vars *v = &w->v;
    double alpha = v->angle_of_attack, speed = v->rolling_speed, load = v->normal_load;
    if (!(alpha == w->checked_in[0] && speed == w->checked_in[1] && load == w->checked_in[2])) {
        char joined[2048];
        sq_wheel_check_inputs_(w, alpha, speed, load, NULL, joined, sizeof joined);
        if (joined[0]) return sq_wheel_fail_(w, SQ_STATUS_DISCARD, "at t = %.9g s: %s", t, joined);
        int lifted = load <= 0.0, slow = fabs(speed) < w->v_min;
        double now = sq_wheel_time(w);
        char ls[40], ss[40], ms[40];
        sq_format_double(load, ls, sizeof ls);
        sq_format_double(fabs(speed), ss, sizeof ss);
        sq_format_double(w->v_min, ms, sizeof ms);
        if (lifted && !w->lifted)
            sq_wheel_say_(w, SQ_LOG_WARNING, "normal_load = %s N <= 0 at t = %.9g s: wheel lift, no contact force until the "
                "load returns", ls, now);
        if (slow && !w->slow)
            sq_wheel_say_(w, SQ_LOG_WARNING, "|rolling_speed| = %s m/s < min_speed = %s m/s at t = %.9g s: creepage "
                "regularized with min_speed", ss, ms, now);
        w->lifted = lifted; w->slow = slow;
        w->checked_in[0] = alpha; w->checked_in[1] = speed; w->checked_in[2] = load;
    }
    /* the creepage inputs checked before anything is held: a discard leaves the state as it was */
    const double xi = v->longitudinal_creepage, sp = v->spin_creepage;
    if (!(xi == w->checked_creep[0] && sp == w->checked_creep[1])) {
        char joined[1024];
        sq_wheel_check_creep_(w, xi, sp, NULL, joined, sizeof joined);
        if (joined[0]) return sq_wheel_fail_(w, SQ_STATUS_DISCARD, "at t = %.9g s: %s", t, joined);
        w->checked_creep[0] = xi; w->checked_creep[1] = sp;
    }
    if (!(alpha == w->last_in[0] && speed == w->last_in[1] && load == w->last_in[2])) {
        sq_wheel_hold_inputs_(w, alpha, speed, load);
        double mu;   /* sample and hold: the force at t_n follows the new inputs */
        rail_velocity(w);
        w->sc[SC_F] = sq_force_ci(w->sc[SC_W], w->s0, w->inv_v, w->n_eff, w->f22, w->mu0, w->kappa, w->lam, &w->L.ci,
                                  &mu);
        normal_hold(w);
        w->sc[SC_HIST] = 0.0;   /* the force jumped: the Hermite scheme recomputes its rate (sq_hermite.c) */
    }
    if (!(xi == w->creep_in[0] && sp == w->creep_in[1])) {   /* held like the other inputs: the force follows */
        double mu;
        sq_wheel_hold_creep_(w, xi, sp);
        rail_velocity(w);
        w->sc[SC_F] = sq_force_ci(w->sc[SC_W], w->s0, w->inv_v, w->n_eff, w->f22, w->mu0, w->kappa, w->lam, &w->L.ci,
                                  &mu);
        normal_hold(w);
        w->sc[SC_HIST] = 0.0;
    }
    double y = v->contact_position;
    int turned = w->coupled && !(v->contact_angle == w->angle);   /* the contact angle changed (coupled contact) */
    if (turned) {
        char msg[1024];
        if (!sq_var_check(&SQ_WHEEL_VARS[SQ_WHEEL_VR_CONTACT_ANGLE], v->contact_angle, "input ", msg, sizeof msg))
            return sq_wheel_fail_(w, SQ_STATUS_DISCARD, "at t = %.9g s: %s", t, msg);
    }
    if (!(y == w->position) || turned) {   /* the contact point moved or turned (held over the step like the other inputs) */
        char msg[1024];
        if (!sq_wheel_check_position_(w, y, msg, sizeof msg))
            return sq_wheel_fail_(w, SQ_STATUS_DISCARD, "at t = %.9g s: %s", t, msg);
        if (sq_wheel_move_contact_(w, y))
            return sq_wheel_fail_(w, SQ_STATUS_DISCARD, "at t = %.9g s: normal_contact: no phi_normal at contact_position "
                                  "= %g m, or the coupled step's sums are not finite", t, y);
    }
    double t_model = sq_wheel_time(w);
    if (fabs(t - t_model) > 0.5 * w->dt) {
        char a[40], b[40];
        sq_format_double(t, a, sizeof a);
        sq_format_double(t_model, b, sizeof b);
        sq_wheel_say_(w, SQ_LOG_WARNING, "master time %s s differs from the FMU time %s s; the FMU keeps its own time", a, b);
    }
    long long done = sq_advance(&w->L, w->n_comm, w->s0, w->inv_v, w->n_eff, w->f22, w->f_ref);
    int status = (int)w->sc[SC_STATUS];
    if (done == w->n_comm && status == SQ_OK && w->h_rem > 0.0) {   /* the remainder of a step off the dt grid */
        if (remainder_loop(w))
            return sq_wheel_fail_(w, SQ_STATUS_DISCARD, "at t = %.9g s: the %s coefficients of the remainder step of "
                        "%.17g s are not finite (or out of memory)", t, v->scheme, w->h_rem);
        sq_loop Lr = w->L;   /* the loop as it is now (recording, ring, SIMD path), at the remainder's coefficients */
        Lr.coef = w->Lrem.coef; Lr.pk = w->Lrem.pk; Lr.h = w->Lrem.h; Lr.Ga = w->Lrem.Ga; Lr.Gb = w->Lrem.Gb;
        Lr.rail = w->Lrem.rail;
        memcpy(Lr.hs, w->Lrem.hs, sizeof Lr.hs);
        /* the monitor samples one value per time_step of time: the remainder step gives one only when the
         * remainders since the last it gave add up to a whole time_step (the ring stays on time, its samples
         * off the grid by less than time_step) */
        int sample = w->mon_phase + w->h_rem >= w->dt;
        if (!sample) Lr.blk_len = 0;
        long long one = sq_advance(&Lr, 1, w->s0, w->inv_v, w->n_eff, w->f22, w->f_ref);
        status = (int)w->sc[SC_STATUS];
        if (one == 1 && status == SQ_OK) {
            ++w->n_rem;
            w->t_extra += w->h_rem;
            w->mon_phase += sample ? w->h_rem - w->dt : w->h_rem;
        }
        else done = -1;
    }
    if (w->coupled && w->sc[SC_LOST] > w->lost_said) {   /* the wheel left the rail: said once per run */
        if (w->lost_said == 0.0)
            sq_wheel_say_(w, SQ_LOG_WARNING, "the wheel lost contact with the rail (normal_force 0) in the step from t = "
                          "%.9g s: no normal and no creep force while out of contact", t);
        w->lost_said = w->sc[SC_LOST];
    }
    if (done != w->n_comm || status != SQ_OK) {
        double t_fail = w->start_time + (w->sc[SC_FAILSTEP] - (double)w->n_rem) * w->dt + w->t_extra;   /* within the step */
        return sq_wheel_fail_(w, SQ_STATUS_DISCARD, "run stopped at t = %.9g s: %s", t_fail,
                    sq_status_text(status));
    }
    sq_wheel_set_outputs_(w);
    return SQ_STATUS_OK;
}

/* -- state --------------------------------------------------------------------------------- */

typedef struct {
    double sc[SC_LEN];
    double outputs[11];
    double last_in[3], checked_in[3];
    double next_update, energy0, t_extra, position;
    long long n_rem;
    int lifted, slow, squeal_active, failed;
    double mon_phase;
    double creep_in[2], checked_creep[2];   /* the held creepage inputs (last: the earlier fields keep their offsets) */
    double angle, lost_said;                 /* the coupled contact's held contact angle, the loss of contact said */
} scalars_t;

static size_t payload_size(const sq_wheel *w)
{
    return sizeof(scalars_t) + sizeof(double) * (2 * (size_t)w->base.n + 2 * (size_t)w->ring_len
                                                 + (w->rail_x ? 2 * sq_rail_state_len(w->rail_on) : 0));
}

size_t sq_wheel_state_size(sq_wheel *w)
{
    return w->ready ? sizeof(sq_state_header) + payload_size(w) : 0;
}

static double *outputs_of(sq_wheel_vars *v, int k)
{
    double *o[10] = {&v->contact_velocity, &v->contact_force, &v->contact_displacement, &v->creepage,
                     &v->friction_coefficient, &v->contact_velocity_rms, &v->squeal_frequency, &v->sound_power_level,
                     &v->sound_power_level_a, &v->energy_balance_residual};
    return o[k];
}

int sq_wheel_serialize(sq_wheel *w, unsigned char *buf, size_t size)
{
    if (!w->ready) { sq_wheel_say_(w, SQ_LOG_ERROR, "no state to save: the model is not initialized"); return SQ_STATUS_ERROR; }
    size_t need = sq_wheel_state_size(w);
    if (!buf || size < need) {
        sq_wheel_say_(w, SQ_LOG_ERROR, "state buffer of %lu bytes is too small; %lu are needed", (unsigned long)size,
            (unsigned long)need);
        return SQ_STATUS_ERROR;
    }
    sq_wheel_monitor_resolve_(w);   /* the state holds the outputs' values, not a pending refresh */
    unsigned char *p = buf + sizeof(sq_state_header);
    scalars_t s;
    memset(&s, 0, sizeof s);
    memcpy(s.sc, w->sc, sizeof s.sc);
    for (int k = 0; k < 10; ++k) s.outputs[k] = *outputs_of(&w->v, k);
    memcpy(s.last_in, w->last_in, sizeof s.last_in);
    memcpy(s.checked_in, w->checked_in, sizeof s.checked_in);
    memcpy(s.creep_in, w->creep_in, sizeof s.creep_in);
    memcpy(s.checked_creep, w->checked_creep, sizeof s.checked_creep);
    s.next_update = w->next_update; s.energy0 = w->energy0; s.t_extra = w->t_extra; s.n_rem = w->n_rem; s.mon_phase = w->mon_phase;
    s.position = w->position;
    s.angle = w->angle; s.lost_said = w->lost_said;
    s.lifted = w->lifted; s.slow = w->slow; s.squeal_active = w->v.squeal_active; s.failed = w->failed;
    memcpy(p, &s, sizeof s); p += sizeof s;
    size_t n = (size_t)w->base.n, r = (size_t)w->ring_len;
    memcpy(p, w->Q, sizeof(double) * n); p += sizeof(double) * n;
    memcpy(p, w->V, sizeof(double) * n); p += sizeof(double) * n;
    memcpy(p, w->ring, sizeof(double) * 2 * r); p += sizeof(double) * 2 * r;
    if (w->rail_x) memcpy(p, w->rail_x, sizeof(double) * 2 * sq_rail_state_len(w->rail_on));   /* the rail's q, v */
    sq_state_header h;
    sq_state_header_fill(&h, MODEL_ID, w->layout, buf + sizeof h, payload_size(w));
    memcpy(buf, &h, sizeof h);
    return SQ_STATUS_OK;
}

/* The saved counters the step loop indexes with (the ring of block means, the step count, the
 * Hermite rate's history) and the flags, checked before anything is restored: a state edited
 * by hand and given a new checksum must not index outside the ring. Returns 0, or -1 with the
 * field, its value and the allowed values in msg. */
static int integral_in(double x, double lo, double hi) { return isfinite(x) && x == floor(x) && x >= lo && x <= hi; }

static int state_problem(const sq_wheel *w, const scalars_t *s, char *msg, size_t len)
{
    const double blk = (double)w->block_len, ring = (double)w->ring_len, big = 9007199254740992.0;   /* 2^53 */
    const struct { const char *name; double x, lo, hi; } f[] = {
        {"step count", s->sc[SC_STEP], 0.0, big},
        {"recorded samples", s->sc[SC_RECIDX], 0.0, big},
        {"samples in the monitor's current block", s->sc[SC_BCOUNT], 0.0, blk - 1.0},
        {"monitor ring position", s->sc[SC_RPOS], 0.0, ring - 1.0},
        {"monitor blocks filled", s->sc[SC_RFILLED], 0.0, big},
        {"force-rate history", s->sc[SC_HIST], 0.0, 2.0},
        {"lifted flag", (double)s->lifted, 0.0, 1.0},
        {"slow flag", (double)s->slow, 0.0, 1.0},
        {"squeal_active", (double)s->squeal_active, 0.0, 1.0},
        {"failed flag", (double)s->failed, 0.0, 1.0},
    };
    for (size_t k = 0; k < sizeof f / sizeof f[0]; ++k)
        if (!integral_in(f[k].x, f[k].lo, f[k].hi)) {
            char a[40];
            sq_format_double(f[k].x, a, sizeof a);
            snprintf(msg, len, "serialized state: %s = %s; allowed: an integer in [%.17g, %.17g]", f[k].name, a, f[k].lo,
                     f[k].hi);
            return -1;
        }
    /* the remainder steps (of communication steps off the time_step grid): at most the steps taken, each shorter
     * than time_step */
    if (!(s->n_rem >= 0 && (double)s->n_rem <= s->sc[SC_STEP] && isfinite(s->t_extra) && s->t_extra >= 0.0
          && s->t_extra <= (double)s->n_rem * w->dt && (s->n_rem > 0 || s->t_extra == 0.0)
          && isfinite(s->mon_phase) && s->mon_phase >= 0.0 && s->mon_phase < w->dt)) {
        snprintf(msg, len, "serialized state: %lld remainder steps of %.17g s in all after %.17g steps, monitor phase "
                 "%.17g s; allowed: at most the steps taken, together shorter than that many time_step = %.17g s, "
                 "and a phase in [0, time_step)", s->n_rem, s->t_extra, s->sc[SC_STEP], s->mon_phase, w->dt);
        return -1;
    }
    if (fmod(s->sc[SC_RFILLED], ring) != s->sc[SC_RPOS]) {
        snprintf(msg, len, "serialized state: monitor ring position = %.17g does not follow from the blocks filled = %.17g "
                 "(it is their count modulo the ring length %.17g)", s->sc[SC_RPOS], s->sc[SC_RFILLED], ring);
        return -1;
    }
    return 0;
}

int sq_wheel_deserialize(sq_wheel *w, const unsigned char *buf, size_t size)
{
    char err[512];
    if (!w->ready) {
        sq_wheel_say_(w, SQ_LOG_ERROR, "cannot restore a state into an instance that is not initialized; set it up with the "
            "same parameters first");
        return SQ_STATUS_ERROR;
    }
    if (sq_state_header_check(buf, size, MODEL_ID, w->layout, payload_size(w), err, sizeof err)) {
        sq_wheel_say_(w, SQ_LOG_ERROR, "%s", err);
        return SQ_STATUS_ERROR;
    }
    const unsigned char *p = buf + sizeof(sq_state_header);
    scalars_t s;
    memcpy(&s, p, sizeof s); p += sizeof s;
    if (state_problem(w, &s, err, sizeof err)) {
        sq_wheel_say_(w, SQ_LOG_ERROR, "%s", err);
        return SQ_STATUS_ERROR;
    }
    if (w->coupled && !(fabs(s.angle) <= SQ_WHEEL_VARS[SQ_WHEEL_VR_CONTACT_ANGLE].max)) {
        sq_wheel_say_(w, SQ_LOG_ERROR, "serialized state: contact angle = %.17g rad; allowed: [-%.17g, %.17g]", s.angle,
                      SQ_WHEEL_VARS[SQ_WHEEL_VR_CONTACT_ANGLE].max, SQ_WHEEL_VARS[SQ_WHEEL_VR_CONTACT_ANGLE].max);
        return SQ_STATUS_ERROR;
    }
    if (!(s.position == w->position) || (w->coupled && !(s.angle == w->angle))) {   /* the saved contact point: checked
                                                                                       before anything is restored */
        char msg[1024];
        if (!sq_base_check_position(&w->base, s.position, "the saved state's contact_position", msg, sizeof msg)) {
            sq_wheel_say_(w, SQ_LOG_ERROR, "%s", msg);
            return SQ_STATUS_ERROR;
        }
        w->mon_pending = 0;   /* the saved outputs replace a pending refresh: not taken for nothing by the move */
        if (w->coupled) w->v.contact_angle = s.angle;
        sq_wheel_move_contact_(w, s.position);
    }
    if (w->coupled) { w->v.contact_angle = s.angle; w->lost_said = s.lost_said; }
    w->mon_pending = 0;
    w->v.contact_position = s.position;
    memcpy(w->sc, s.sc, sizeof s.sc);
    for (int k = 0; k < 10; ++k) *outputs_of(&w->v, k) = s.outputs[k];
    memcpy(w->checked_in, s.checked_in, sizeof s.checked_in);
    w->v.angle_of_attack = s.last_in[0]; w->v.rolling_speed = s.last_in[1]; w->v.normal_load = s.last_in[2];
    memcpy(w->checked_creep, s.checked_creep, sizeof s.checked_creep);
    memcpy(w->creep_in, s.creep_in, sizeof s.creep_in);
    w->v.longitudinal_creepage = s.creep_in[0]; w->v.spin_creepage = s.creep_in[1];
    w->next_update = s.next_update; w->energy0 = s.energy0; w->t_extra = s.t_extra; w->n_rem = s.n_rem; w->mon_phase = s.mon_phase;
    w->lifted = s.lifted; w->slow = s.slow; w->v.squeal_active = s.squeal_active; w->failed = s.failed;
    size_t n = (size_t)w->base.n, r = (size_t)w->ring_len;
    memcpy(w->Q, p, sizeof(double) * n); p += sizeof(double) * n;
    memcpy(w->V, p, sizeof(double) * n); p += sizeof(double) * n;
    memcpy(w->ring, p, sizeof(double) * 2 * r); p += sizeof(double) * 2 * r;
    if (w->rail_x) memcpy(w->rail_x, p, sizeof(double) * 2 * sq_rail_state_len(w->rail_on));
    sq_wheel_hold_inputs_(w, s.last_in[0], s.last_in[1], s.last_in[2]);
    if (w->coupled && w->n_eff > 0.0) sq_wheel_normal_setup_(w);   /* the loop at the restored load (sc: the saved) */
    sq_wheel_longitudinal_force_(w);   /* not among the saved outputs: of the restored state */
    sq_wheel_normal_force_(w);
    return SQ_STATUS_OK;
}
