/* CurveSquealWheel co-simulation model: the library's hooks (declared in sq_wheel.h): the
 * recording buffers of the step loop, the power balance E - E0 = W - D and its reference, the
 * state setters (modal state, loop state), the move of the contact point now, and the loop as
 * arrays. squeal_model's simulate and Stepper run on the model through these; no FMU calls them.
 * Calls: sq_wheel_lib -> sq_wheel_run (the move) -> sq_wheel (messages, set-up helpers) ->
 * sq_wheel_monitor (energy); no circle. */
#include "sq_wheel_impl.h"

#include <math.h>
#include <string.h>

#include "sq_energy.h"

static int not_ready(sq_wheel *w, const char *what)
{
    sq_wheel_say_(w, SQ_LOG_ERROR, "%s: the model is not initialized", what);
    return -1;
}

int sq_wheel_set_recording(sq_wheel *w, long long every, long long cap, double *rec, double *recm)
{
    if (!w->ready) return not_ready(w, "recording");
    if (every < 0 || cap < 0 || (every > 0 && (cap < 1 || !rec))) {
        sq_wheel_say_(w, SQ_LOG_ERROR, "recording: every = %lld and cap = %lld must be >= 0, with a buffer of cap >= 1 "
                      "samples when every > 0", every, cap);
        return -1;
    }
    w->L.rec_every = every;
    w->L.rec_cap = every > 0 ? cap : 0;
    w->L.rec = every > 0 ? rec : NULL;
    w->L.recm = every > 0 ? recm : NULL;
    return SQ_STATUS_OK;
}

int sq_wheel_set_normal_recording(sq_wheel *w, double *recn)
{
    if (!w->ready) return not_ready(w, "normal recording");
    if (recn && (!w->coupled || w->L.rec_every <= 0)) {
        sq_wheel_say_(w, SQ_LOG_ERROR, "normal recording: needs normal_contact = true and a recording set first");
        return -1;
    }
    w->L.recn = recn;
    return SQ_STATUS_OK;
}

void sq_wheel_balance(const sq_wheel *w, double *energy, double *energy0, double *round_off, double *f_ref)
{
    *energy = w->ready ? sq_wheel_energy_(w) : 0.0;
    *energy0 = w->ready ? w->energy0 : 0.0;
    *round_off = w->ready ? w->round_off : 0.0;
    *f_ref = w->ready ? w->f_ref : 0.0;
}

static int restart_from_state(sq_wheel *w);

int sq_wheel_set_modal_state(sq_wheel *w, const double *Q, const double *V)
{
    if (!w->ready) return not_ready(w, "modal state");
    int n = w->base.n;
    memcpy(w->Q, Q, sizeof(double) * (size_t)n);
    memcpy(w->V, V, sizeof(double) * (size_t)n);
    return restart_from_state(w);
}

int sq_wheel_set_rail_state(sq_wheel *w, const double *q, const double *v)
{
    if (!w->ready) return not_ready(w, "rail state");
    if (!w->rail_x) {
        sq_wheel_say_(w, SQ_LOG_ERROR, "rail state: the run is on the rigid rail (no rail states)");
        return -1;
    }
    const int nr = w->rail.nr;
    for (int j = 0; j < nr; ++j)
        if (!isfinite(q[j]) || !isfinite(v[j])) {   /* refused, the model untouched */
            sq_wheel_say_(w, SQ_LOG_ERROR, "rail state: block %d has q = %g, v = %g (must be finite)", j, q[j], v[j]);
            return -1;
        }
    memcpy(w->rail.q, q, sizeof(double) * (size_t)nr);   /* the pad lanes stay 0 */
    memcpy(w->rail.v, v, sizeof(double) * (size_t)nr);
    return restart_from_state(w);
}

/* The loop scalars of the state now (the relative velocity through the rail's feedthrough, the force), the
 * power balance restarted: after a new modal or rail state. */
static int restart_from_state(sq_wheel *w)
{
    int n = w->base.n;
    sq_wheel_hold_inputs_(w, w->v.angle_of_attack, w->v.rolling_speed, w->v.normal_load);
    sq_wheel_state_scalars_(w);
    if (w->coupled) sq_wheel_normal_scalars_(w);   /* P and F at the state's normal load */
    w->sc[SC_U] = sq_dot(n, w->base.phi, w->Q);
    w->sc[SC_HIST] = 0.0;   /* the force jumped: the Hermite scheme recomputes its rate (sq_hermite.c) */
    w->sc[SC_WT] = w->sc[SC_DT] = w->sc[SC_WC] = w->sc[SC_DC] = 0.0;
    w->energy0 = sq_wheel_energy_(w);
    w->failed = 0;
    w->err[0] = 0;
    return SQ_STATUS_OK;
}

int sq_wheel_set_loop_state(sq_wheel *w, const double *Q, const double *V, const double *sc)
{
    if (!w->ready) return not_ready(w, "loop state");
    int n = w->base.n;
    memmove(w->Q, Q, sizeof(double) * (size_t)n);
    memmove(w->V, V, sizeof(double) * (size_t)n);
    memmove(w->sc, sc, sizeof w->sc);
    w->last_in[0] = w->last_in[1] = w->last_in[2] = NAN;   /* the next step re-evaluates the force */
    w->energy0 = sq_wheel_energy_(w) - (w->sc[SC_WT] - w->sc[SC_DT]);
    w->failed = 0;
    w->err[0] = 0;
    return SQ_STATUS_OK;
}

int sq_wheel_move_contact(sq_wheel *w, double y)
{
    if (!w->ready) return not_ready(w, "move_contact");
    char msg[1024];
    if (!sq_wheel_check_position_(w, y, msg, sizeof msg)) {
        sq_wheel_say_(w, SQ_LOG_ERROR, "%s", msg);
        return -1;
    }
    if (!(y == w->position)) sq_wheel_move_contact_(w, y);
    w->v.contact_position = y;
    return SQ_STATUS_OK;
}

int sq_wheel_loop(sq_wheel *w, sq_wheel_loop_view *out)
{
    memset(out, 0, sizeof *out);
    if (!w->ready) return not_ready(w, "loop");
    out->n = w->base.n;
    out->Q = w->Q; out->V = w->V; out->q_ref = w->q_ref; out->sc = w->sc; out->coef = w->coef;
    out->Ga = w->L.Ga; out->Gb = w->L.Gb;
    out->f22_ref = w->f22_ref; out->n_ref = w->n_ref; out->v_min = w->v_min;
    out->simd = w->L.simd;
    return SQ_STATUS_OK;
}
