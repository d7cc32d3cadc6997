/* CurveSquealWheel co-simulation model: the outputs after each step and the monitor (RMS
 * window, squeal frequency, sound power, power-balance residual; equations in sq_wheel.h and
 * sq_monitor.h). A refresh takes the residual and the window; the window's spectrum is taken when
 * squeal_frequency or a sound power level is first read after it (sq_wheel_prepare_get), with the
 * same numbers as at the refresh. Called by the set-up (sq_wheel.c) and the step (sq_wheel_run.c);
 * calls neither. */
#include "sq_wheel_impl.h"

#include <stdlib.h>
#include <string.h>

#include <math.h>

#include "sq_detmath.h"
#include "sq_energy.h"
#include "sq_law.h"
#include "sq_monitor.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

double sq_wheel_energy_(const sq_wheel *w)
{
    return sq_energy(w->base.n, w->base.m, w->base.k, w->Q, w->V, w->q_ref);
}

/* The sound power's line weights of the base at phi (the first spectrum of a full window taken at
 * another phi than the last weights'). A base whose contact point can move (a phi table) keeps the
 * weights' phi-independent line table (the radiation efficiencies and the modes' receptance terms:
 * a new phi then costs three sums over the modes per line) from the first computation on; it is
 * made then, or never when the memory is not there or it would take more than RAD_TABLE_MAX doubles
 * (the default 1000-sample window of a 37-mode base: 57 000; of a 2000-mode base: 24 MB; three
 * times the efficiencies-only table's limit, so that every base that had a table keeps one). */
#define RAD_TABLE_MAX ((size_t)3 << 21)   /* 48 MB */
static void radiation_weights(sq_wheel *w, const double *phi)
{
    const char *names[SQ_MAX_MODES];
    int n = w->base.n;
    for (int i = 0; i < n; ++i) names[i] = w->base.name[i];
    double fs = 1.0 / ((double)w->block_len * w->dt);
    const sq_wheel_vars *v = &w->v;
    sq_radiation_params rp = {v->air_density, v->sound_speed, v->wheel_mass, v->wheel_radius,
                              2.0 * M_PI * (v->wheel_radius * v->wheel_radius - v->hub_radius * v->hub_radius),
                              SQ_RADIATION_BAND_X_LO, SQ_RADIATION_BAND_X_HI};
    size_t table_len = 1 + (size_t)(w->ring_len / 2 + 1) * (size_t)(3 * n + 2);
    if (w->base.n_pos >= 2 && !w->rad_table && table_len <= RAD_TABLE_MAX) {
        w->rad_table = malloc(sizeof(double) * table_len);
        if (w->rad_table && sq_radiation_line_table(n, names, w->base.f, w->base.zeta, w->base.m, &rp, (int)w->ring_len, fs,
                                                    w->rad_table)) {
            free(w->rad_table);
            w->rad_table = NULL;
        }
    }
    sq_radiation_weights_table(n, names, w->base.f, w->base.zeta, w->base.m, phi, w->base.radiation_area, &rp,
                               (int)w->ring_len, fs, w->rad_table, w->wz, w->wa);
}

/* -- monitor ------------------------------------------------------------------------------- */

int sq_wheel_window(const sq_wheel *w, double *out, int cap)
{
    if (!w->ready) return 0;
    long long filled = (long long)w->sc[SC_RFILLED], pos = (long long)w->sc[SC_RPOS];
    long long len = filled < w->ring_len ? filled : w->ring_len;
    if (len > cap) len = cap;
    if (filled >= w->ring_len) {   /* oldest first: the ring from pos to its end, then from 0 */
        long long head = w->ring_len - pos < len ? w->ring_len - pos : len;
        memcpy(out, w->ring + pos, sizeof(double) * (size_t)head);
        memcpy(out + head, w->ring, sizeof(double) * (size_t)(len - head));
    } else memcpy(out, w->ring, sizeof(double) * (size_t)len);
    return (int)len;
}

static double energy_residual(const sq_wheel *w)
{
    return sq_energy_residual(sq_wheel_energy_(w) - w->energy0, w->sc[SC_WT], w->sc[SC_DT], w->round_off);
}

/* A refresh at a communication point: the residual from the state now, and the window of block
 * means copied (its spectrum, peak and sound power follow in sq_wheel_monitor_resolve_, the first
 * time one of those outputs is read: a master that does not read them does not pay for the FFT). */
static void update_monitor(sq_wheel *w)
{
    sq_wheel_vars *v = &w->v;
    v->energy_balance_residual = energy_residual(w);
    w->mon_pending = 0;   /* a newer refresh supersedes one never read (it sets every output the older one would) */
    long long filled = (long long)w->sc[SC_RFILLED];
    if (filled < 16) { v->squeal_frequency = 0.0; return; }
    w->mon_len = sq_wheel_window(w, w->scratch, (int)w->ring_len);
    w->mon_active = v->squeal_active;
    w->mon_phi_at = w->phi_moves;
    w->mon_phi_saved = 0;
    w->mon_pending = 1;
}

/* The spectrum of the window taken at the last refresh: squeal_frequency, and with a full window
 * the sound power levels, with the line weights at the contact point of that refresh (computed
 * when the last ones are of another point; a move after the refresh kept that refresh's phi). */
void sq_wheel_monitor_resolve_(sq_wheel *w)
{
    if (!w->mon_pending) return;
    w->mon_pending = 0;
    sq_wheel_vars *v = &w->v;
    const double *x = w->scratch;
    double *win = w->scratch + w->ring_len;
    const int len = w->mon_len, full = len == w->ring_len;
    double mean = 0.0;
    for (int j = 0; j < len; ++j) mean += x[j];
    mean /= len;
    sq_fft small;
    const sq_fft *plan = &w->fft;
    const double *hann = w->hann;
    if (!full) {   /* the ring still filling: a plan and a Hann window of its length */
        if (sq_fft_init(&small, len)) return;
        sq_hann(len, win);
        hann = win;
        plan = &small;
    }
    sq_fft_power_windowed(plan, x, mean, hann, w->power);
    int nl = len / 2 + 1;
    double fs = 1.0 / ((double)w->block_len * w->dt);
    v->squeal_frequency = w->mon_active ? sq_peak_frequency(w->power, nl, fs / len, 50.0) : 0.0;
    if (full) {
        if (w->weights_at != w->mon_phi_at) {
            radiation_weights(w, w->mon_phi_saved ? w->mon_phi : w->base.phi);
            w->weights_at = w->mon_phi_at;
        }
        double sz = 0.0, sa = 0.0;
        for (int k = 0; k < nl; ++k) { sz += w->wz[k] * w->power[k]; sa += w->wa[k] * w->power[k]; }
        v->sound_power_level = sz > 0.0 ? fmax(10.0 * sq_log10(sz), 0.0) : 0.0;
        v->sound_power_level_a = sa > 0.0 ? fmax(10.0 * sq_log10(sa), 0.0) : 0.0;
    } else sq_fft_free(&small);
}

void sq_wheel_prepare_get(sq_wheel *w, int vr)
{
    if (w->mon_pending && (vr == SQ_WHEEL_VR_SQUEAL_FREQUENCY || vr == SQ_WHEEL_VR_SOUND_POWER_LEVEL
                           || vr == SQ_WHEEL_VR_SOUND_POWER_LEVEL_A))
        sq_wheel_monitor_resolve_(w);
}

/* contact_force_longitudinal: F_x = -N mu_x of the combined law at the held creepages and the
 * creepage of the state (sq_law.h, sq_friction_combined_x); 0 with the lateral law or no load. */
void sq_wheel_longitudinal_force_(sq_wheel *w)
{
    sq_wheel_vars *v = &w->v;
    v->contact_force_longitudinal = 0.0;
    if (!w->L.ci.on || !(w->n_eff > 0.0)) return;
    double dmu, d2mu, mu_x;
    int sat;
    sq_friction_combined_x(w->s0 + w->sc[SC_W] * w->inv_v, w->f22 / w->n_eff, w->mu0, w->kappa, w->lam, &w->L.ci,
                           &dmu, &d2mu, &sat, &mu_x);
    v->contact_force_longitudinal = -w->n_eff * mu_x;
}

void sq_wheel_set_outputs_(sq_wheel *w)
{
    sq_wheel_vars *v = &w->v;
    double wv = w->sc[SC_W], F = w->sc[SC_F];
    /* on a rail (sq_rail.h) w is the relative velocity the creepage takes; the output is the wheel's Phi V, as the
     * loop has it (w - d F - sum alpha x: the record's bits) */
    v->contact_velocity = w->L.rail ? wv - w->L.rail->d * F - sq_rail_out(w->L.rail)
                        : w->NL.rail ? sq_normal_wheel_velocity(&w->NL, wv, F, w->sc[SC_PN]) : wv;   /* the coupled
                                                                                        contact's: phi_t V */
    v->contact_force = F;
    v->contact_displacement = w->sc[SC_STEP] != 0.0 ? w->sc[SC_U] : sq_dot(w->base.n, w->base.phi, w->Q);
    v->creepage = w->s0 + wv * w->inv_v;
    sq_wheel_normal_force_(w);
    v->friction_coefficient = v->normal_force > 0.0 ? -F / v->normal_force : 0.0;
    sq_wheel_longitudinal_force_(w);
    long long filled = (long long)w->sc[SC_RFILLED];
    long long count = filled < w->ring_len ? filled : w->ring_len;
    double rms = count ? sqrt(fmax(w->sc[SC_RSUM], 0.0) / (double)count) : fabs(v->contact_velocity);
    v->contact_velocity_rms = rms;
    v->squeal_active = count > 0 && rms >= w->threshold;
    double t = sq_wheel_time_(w);
    if (t >= w->next_update - 0.5 * w->dt) {
        update_monitor(w);
        w->next_update = t + w->update_interval;
    }
}

/* The output normal_force: the coupled contact's Hertz force of the state, else the held load. */
void sq_wheel_normal_force_(sq_wheel *w)
{
    w->v.normal_force = !w->coupled ? w->n_eff : w->n_eff > 0.0 ? sq_normal_load(&w->NL, w->Q) : 0.0;
}
