/* CurveSquealWheel co-simulation model: messages, life cycle and set-up (equations and behaviour
 * in sq_wheel.h; the monitor, the steps and the state are in sq_wheel_run.c). */
#include "sq_wheel_impl.h"

#include <ctype.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sq_base.h"
#include "sq_energy.h"
#include "sq_fft.h"
#include "sq_law.h"
#include "sq_monitor.h"
#include "sq_step.h"

#define problem sq_wheel_problem_                 /* sq_wheel_setup.c */
#define problems_from_lines sq_wheel_problems_from_lines_
#define trim_copy sq_wheel_trim_copy_

/* -- messages ------------------------------------------------------------------------------ */


/* -- life cycle ---------------------------------------------------------------------------- */

static void drop_run(sq_wheel *w)
{
    if (w->own_base) sq_base_free(&w->base);
    memset(&w->base, 0, sizeof w->base);
    w->own_base = 0;
    free(w->coef);
    free(w->ring);
    free(w->rad_table);
    w->rad_table = NULL;
    free(w->rem_coef);
    w->rem_coef = NULL;
    free(w->rail_coef);
    w->rail_coef = w->rail_rem_coef = w->rail_x = NULL;
    w->L.rail = NULL;
    free(w->nrail_buf);
    w->nrail_buf = NULL;
    memset(&w->NR, 0, sizeof w->NR);
    memset(&w->NRrem, 0, sizeof w->NRrem);
    free(w->nbuf);
    w->nbuf = w->pt0 = w->pn0 = w->pn = w->phi0 = w->rem_unit = NULL;
    memset(&w->NL, 0, sizeof w->NL);
    memset(&w->NLrem, 0, sizeof w->NLrem);
    w->L.normal = NULL;
    w->coupled = 0;
    w->rem_at = -1;
    w->rem_h = NAN;
    sq_fft_free(&w->fft);
    w->coef = w->Q = w->V = w->q_ref = w->unit = w->mon_phi = w->ring = w->wz = w->wa = w->hann = w->scratch = w->power = NULL;
    w->ready = 0;
    w->mon_pending = 0;
}

sq_wheel *sq_wheel_new(const sq_wheel_data *data, sq_log_fn log, void *env)
{
    sq_wheel *w = calloc(1, sizeof *w);
    if (!w) return NULL;
    w->data = data;
    w->log = log;
    w->env = env;
    sq_vars_set_defaults(SQ_WHEEL_VARS, SQ_WHEEL_N_VARS, &w->v);
    return w;
}

void sq_wheel_free(sq_wheel *w)
{
    if (!w) return;
    drop_run(w);
    free(w->rail_desc);
    free(w->vrail_desc);
    free(w->crail_desc);
    free(w);
}

sq_wheel_vars *sq_wheel_vars_of(sq_wheel *w) { return &w->v; }

void sq_wheel_reset(sq_wheel *w)
{
    drop_run(w);
    w->init_key_valid = 0;
    sq_vars_set_defaults(SQ_WHEEL_VARS, SQ_WHEEL_N_VARS, &w->v);
    memset(w->set_by_master, 0, sizeof w->set_by_master);
    w->failed = 0;
    w->err[0] = 0;
}

void sq_wheel_note_set(sq_wheel *w, int vr)
{
    if (vr >= 0 && vr < SQ_WHEEL_N_VARS) w->set_by_master[vr] = 1;
}

const char *sq_wheel_last_error(const sq_wheel *w) { return w->err; }
double sq_wheel_time(const sq_wheel *w) { return sq_wheel_time_(w); }
int sq_wheel_n_modes(const sq_wheel *w) { return w->ready ? w->base.n : 0; }
const double *sq_wheel_scalars(const sq_wheel *w) { return w->sc; }
const double *sq_wheel_modal_state(const sq_wheel *w, int which) { return which ? w->V : w->Q; }
double sq_wheel_static_displacement(const sq_wheel *w) { return w->u_ref; }

/* -- set-up -------------------------------------------------------------------------------- */

static const sq_var_info *info(int vr) { return &SQ_WHEEL_VARS[vr]; }

/* The range checks of n inputs (variable references vrs, values vals): each problem into problems
 * (when not NULL) and joined by "; " into joined (when not NULL; empty: none). */
static void check_inputs(const int *vrs, const double *vals, int n, void *problems, char *joined, size_t jlen)
{
    problems_t *p = problems;
    if (joined) joined[0] = 0;
    for (int i = 0; i < n; ++i) {
        char msg[512];
        if (!sq_var_check(info(vrs[i]), vals[i], "input ", msg, sizeof msg)) {
            if (p) problem(p, "%s", msg);
            if (joined) snprintf(joined + strlen(joined), jlen - strlen(joined), "%s%s", joined[0] ? "; " : "", msg);
        }
    }
}

void sq_wheel_check_inputs_(const sq_wheel *w, double alpha, double speed, double load, void *problems,
                  char *joined, size_t jlen)
{
    const double vals[3] = {alpha, speed, load};
    const int vrs[3] = {SQ_WHEEL_VR_ANGLE_OF_ATTACK, SQ_WHEEL_VR_ROLLING_SPEED, SQ_WHEEL_VR_NORMAL_LOAD};
    (void)w;
    check_inputs(vrs, vals, 3, problems, joined, jlen);
}

void sq_wheel_check_creep_(const sq_wheel *w, double xi, double spin, void *problems, char *joined, size_t jlen)
{
    const double vals[2] = {xi, spin};
    const int vrs[2] = {SQ_WHEEL_VR_LONGITUDINAL_CREEPAGE, SQ_WHEEL_VR_SPIN_CREEPAGE};
    (void)w;
    check_inputs(vrs, vals, 2, problems, joined, jlen);
}

/* L.ci of the held creepages at the held contact inputs (n_eff, f22): ax = kf (C11/C22) xi,
 * by = kf sqrt(a b) (C23/C22) phi, sqrt(a b) = sqrt(a b)_ref (N / N_ref)^(1/3) (the Hertz semi-axes
 * go as N^(1/3)); off for xi = phi = 0, a non-finite pair (not yet held) or no load. */
static void creep_of(sq_wheel *w)
{
    const double xi = w->creep_in[0], sp = w->creep_in[1];
    sq_creep_in *ci = &w->L.ci;
    ci->on = isfinite(xi) && isfinite(sp) && (xi != 0.0 || sp != 0.0) && w->n_eff > 0.0;
    if (!ci->on) { ci->xi = ci->ax = ci->by = 0.0; return; }
    const double kf = w->f22 / w->n_eff;
    ci->xi = xi;
    ci->ax = kf * w->k11_ratio * xi;
    ci->by = kf * w->k23_ref * sq_cbrt(w->n_eff / w->n_ref) * sp;
}

void sq_wheel_hold_creep_(sq_wheel *w, double xi, double spin)
{
    w->creep_in[0] = xi; w->creep_in[1] = spin;
    creep_of(w);
}

static unsigned long long layout_hash(const sq_wheel *w)
{
    unsigned long long h = SQ_FNV_OFFSET;
    int n = w->base.n;
    h = sq_fnv1a(&n, sizeof n, h);
    h = sq_fnv1a(w->base.f, sizeof(double) * (size_t)n, h);
    h = sq_fnv1a(w->base.phi, sizeof(double) * (size_t)n, h);
    h = sq_fnv1a(&w->dt, sizeof w->dt, h);
    h = sq_fnv1a(&w->L.scheme, sizeof w->L.scheme, h);
    h = sq_fnv1a(&w->ring_len, sizeof w->ring_len, h);
    h = sq_fnv1a(&w->block_len, sizeof w->block_len, h);
    if (w->rail_on > 0) {   /* the rail's blocks (a rigid rail leaves the hash as it was) */
        h = sq_fnv1a(&w->rail_on, sizeof w->rail_on, h);
        h = sq_fnv1a(w->rail_use, sizeof(double) * 4 * (size_t)w->rail_on, h);
        h = sq_fnv1a(&w->rail_use_d, sizeof w->rail_use_d, h);
        if (sq_wheel_coupled_rail_(w)) {   /* the coupled contact's: the split and the vertical feedthrough */
            h = sq_fnv1a(&w->rail_ny, sizeof w->rail_ny, h);
            h = sq_fnv1a(&w->rail_use_dv, sizeof w->rail_use_dv, h);
        }
    }
    return h;
}

/* Hold alpha [rad], V_x [m/s], N [N] over the steps to come: last_in and their contact inputs
 * s0, inv_v, N_eff, f22 (sq_contact.h); set-up, the step on new inputs, restore, the library's
 * modal-state setter. */
void sq_wheel_hold_inputs_(sq_wheel *w, double alpha, double speed, double load)
{
    w->last_in[0] = alpha; w->last_in[1] = speed; w->last_in[2] = load;
    sq_contact_inputs(alpha, speed, load, w->v_min, w->f22_ref, w->n_ref, &w->s0, &w->inv_v, &w->n_eff, &w->f22);
    creep_of(w);   /* the creepages' normalization follows the load */
}

/* The loop scalars of the modal state now in Q, V: w = Phi V (= w_prev), F(w) at the held
 * contact inputs, sum c V^2 in the loop's four lanes (set-up, and sq_wheel_lib.c's setters). */
void sq_wheel_state_scalars_(sq_wheel *w)
{
    int n = w->base.n;
    double mu, wv = sq_loop_contact_velocity(&w->L, sq_dot(n, w->base.phi, w->V), w->s0, w->inv_v, w->n_eff, w->f22);
    w->sc[SC_W] = wv;
    w->sc[SC_WPREV] = wv;
    w->sc[SC_F] = sq_force_ci(wv, w->s0, w->inv_v, w->n_eff, w->f22, w->mu0, w->kappa, w->lam, &w->L.ci, &mu);
    double lc[4] = {0, 0, 0, 0};
    for (int i = 0; i < n; ++i) lc[i & 3] += w->base.c[i] * (w->V[i] * w->V[i]);
    w->sc[SC_CV2] = (lc[0] + lc[1]) + (lc[2] + lc[3]);
}

int sq_wheel_init(sq_wheel *w, double start_time)
{
    problems_t P;
    P.text[0] = 0; P.count = 0;
    drop_run(w);
    w->failed = 0;
    w->err[0] = 0;
    sq_wheel_vars *v = &w->v;
    for (int i = 0; i < SQ_WHEEL_N_VARS; ++i) {
        const sq_var_info *vi = info(i);
        if (vi->causality != SQ_PARAMETER) continue;
        char msg[1024];
        if (vi->type == SQ_REAL) {
            double x = *(const double *)((const char *)v + vi->offset);
            if (!sq_var_check(vi, x, "", msg, sizeof msg)) problem(&P, "%s", msg);
        } else if (vi->type == SQ_STRING) {
            const char *s = (const char *)v + vi->offset;
            char t[256];
            trim_copy(s, t, sizeof t);
            if (strcmp(vi->name, "initial_kind") == 0 && strcmp(v->initial_condition, "custom") != 0) continue;
            if (!sq_var_check_choice(vi, t, msg, sizeof msg)) problem(&P, "%s", msg);
        }
    }
    if (isfinite(v->hub_radius) && isfinite(v->wheel_radius) && v->hub_radius > v->wheel_radius)
        problem(&P, "hub_radius = %g m is outside the allowed range [0, wheel_radius = %g m]", v->hub_radius,
                v->wheel_radius);
    double alpha = v->angle_of_attack, speed = v->rolling_speed, load = v->normal_load;
    sq_wheel_check_inputs_(w, alpha, speed, load, &P, NULL, 0);
    sq_wheel_check_creep_(w, v->longitudinal_creepage, v->spin_creepage, &P, NULL, 0);
    if (!P.count) {   /* the base */
        char berr[ERR_LEN] = "";
        char path[SQ_STRING_CAPACITY];
        trim_copy(v->modal_base_file, path, sizeof path);
        int rc;
        if (path[0]) rc = sq_base_from_csv_file(&w->base, path, berr, sizeof berr);
        else rc = sq_base_from_arrays(&w->base, w->data->n_modes, w->data->number, w->data->names, w->data->f,
                                      w->data->zeta, w->data->m, w->data->phi, berr, sizeof berr);
        if (!rc && !path[0] && w->data->n_pos >= 2) {
            rc = sq_base_set_table(&w->base, w->data->n_pos, w->data->pos, w->data->table, berr, sizeof berr);
            if (rc) sq_base_free(&w->base);
        }
        if (!rc && !path[0] && w->data->phi_normal) {   /* the built-in base's normal shapes (the coupled contact) */
            size_t nb = (size_t)w->base.n, nt = w->data->normal_table && w->data->n_pos >= 2 ? nb * (size_t)w->data->n_pos : 0;
            w->base.phi_normal = malloc(sizeof(double) * nb);
            w->base.normal_table = nt ? malloc(sizeof(double) * nt) : NULL;
            if (!w->base.phi_normal || (nt && !w->base.normal_table)) {
                sq_base_free(&w->base);
                snprintf(berr, sizeof berr, "out of memory");
                rc = -1;
            } else {
                memcpy(w->base.phi_normal, w->data->phi_normal, sizeof(double) * nb);
                if (nt) memcpy(w->base.normal_table, w->data->normal_table, sizeof(double) * nt);
                w->base.contact_angle = w->data->contact_angle;
            }
        }
        if (rc) {
            char prefix[SQ_STRING_CAPACITY + 32];
            snprintf(prefix, sizeof prefix, "modal_base_file = '%s': ", path);
            problems_from_lines(&P, prefix, berr);
        } else {
            w->own_base = 1;
            if (path[0]) sq_wheel_apply_geometry_(w, path, &P);
            char msg[1024];
            const sq_var_info *vi = info(SQ_WHEEL_VR_CONTACT_POSITION);
            double y = v->contact_position;
            if (!sq_var_check(vi, y, "input ", msg, sizeof msg)) problem(&P, "%s", msg);
            else if (!sq_base_check_position(&w->base, y, "input contact_position", msg, sizeof msg))
                problem(&P, "%s", msg);
            else if (w->base.n_pos >= 2) {   /* the base at the start position */
                sq_base_phi_at(&w->base, y, w->base.phi);
                int any = 0;
                for (int i = 0; i < w->base.n; ++i) any |= w->base.phi[i] != 0.0;
                if (!any) problem(&P, "phi is zero for every mode at contact_position = %g m: the contact does not "
                                  "move the wheel", y);
            }
        }
    }
    sq_wheel_resolve_track_(w, &P);   /* the rail the parameter track names (sq_wheel_rail.c) */
    if (w->own_base) sq_wheel_normal_check_(w, &P);   /* the coupled normal contact's (sq_wheel_normal.c) */
    int kind = 0, nsel = 0, *sel = NULL;
    double eps = 0.0;
    if (!P.count) sq_wheel_resolve_ic_(w, &kind, &eps, &sel, &nsel, &P);
    w->dt = v->time_step;
    w->v_min = v->min_speed;
    w->mu0 = v->mu0; w->kappa = v->kappa; w->lam = v->falling_ratio;
    /* The reference operating point (creep stiffness f22(N_ref), quasi-static point, energy reference) is the
     * start inputs' where they give one (a load, a speed of at least min_speed); else the start values'. */
    int valid_op = speed >= w->v_min && load > 0 && fabs(alpha) <= info(SQ_WHEEL_VR_ANGLE_OF_ATTACK)->max;
    double op_alpha = valid_op ? alpha : info(SQ_WHEEL_VR_ANGLE_OF_ATTACK)->start;
    double op_speed = valid_op ? speed : info(SQ_WHEEL_VR_ROLLING_SPEED)->start;
    double op_load = valid_op ? load : info(SQ_WHEEL_VR_NORMAL_LOAD)->start;
    if (!P.count) {
        double a, b, c22;
        if (sq_creep_stiffness(w->data->kalker, v->wheel_radius, v->rail_radius, v->youngs_modulus, v->poisson_ratio,
                               op_load, &w->f22_ref, &a, &b, &c22))
            problem(&P, "the Hertz ellipse of wheel_radius = %g m and rail_radius = %g m has a/b outside Kalker's "
                    "Table E.3 range [0.1, 10]", v->wheel_radius, v->rail_radius);
        else {   /* the combined law's C11 and C23 on the same ellipse (sq_creep.h) */
            double cc[3] = {0.0, c22, 0.0};
            sq_kalker_coefficients(w->data->kalker, a / b, v->poisson_ratio, cc);
            w->k11_ratio = cc[1] > 0.0 ? cc[0] / cc[1] : 0.0;
            w->k23_ref = cc[1] > 0.0 ? sqrt(a * b) * cc[2] / cc[1] : 0.0;
        }
    }
    int n = w->base.n;
    if (!P.count) {
        w->block_len = (long long)nearbyint(BLOCK_SECONDS / w->dt);
        if (w->block_len < 1) w->block_len = 1;
        w->ring_len = (long long)nearbyint(v->monitor_window / ((double)w->block_len * w->dt));
        if (w->ring_len < 8) w->ring_len = 8;
        size_t nl = (size_t)(w->ring_len / 2 + 1);
        w->coef = malloc(sizeof(double) * ((size_t)n * (2 * SQ_COEF_ROWS + 4) + (size_t)sq_pack_len(n)));
        w->ring = malloc(sizeof(double) * (2 * (size_t)w->ring_len * 3 + 3 * nl));
        if (v->normal_contact) w->nbuf = malloc(sizeof(double) * (size_t)n * (8 + SQ_COEF_ROWS));
        if (!w->coef || !w->ring || (v->normal_contact && !w->nbuf) || sq_fft_init(&w->fft, (int)w->ring_len))
            problem(&P, "out of memory");
    }
    if (P.count) {
        free(sel);
        drop_run(w);
        return sq_wheel_fail_(w, SQ_STATUS_ERROR, "invalid FMU set-up:%s", P.text);
    }
    w->Q = w->coef + (size_t)n * SQ_COEF_ROWS;
    w->V = w->Q + n;
    w->q_ref = w->V + n;
    w->unit = w->q_ref + n;
    w->mon_phi = w->unit + (size_t)n * SQ_COEF_ROWS;
    w->hann = w->ring + 2 * w->ring_len;
    w->scratch = w->hann + w->ring_len;
    w->wz = w->scratch + 3 * w->ring_len;
    w->power = w->wz + 2 * (w->ring_len / 2 + 1);
    w->wa = w->wz + (w->ring_len / 2 + 1);
    memset(w->ring, 0, sizeof(double) * 2 * (size_t)w->ring_len);
    w->coupled = v->normal_contact != 0;
    if (w->coupled) {   /* the shapes of the coupled contact at the start position and angle: base.phi the lateral one */
        w->pt0 = w->nbuf; w->pn0 = w->pt0 + n; w->pn = w->pn0 + n; w->phi0 = w->pn + n;
        w->rem_unit = w->nbuf + 8 * (size_t)n;
        memcpy(w->phi0, w->base.phi, sizeof(double) * (size_t)n);   /* a base without a table: its own column */
        if (sq_wheel_normal_shapes_(w, v->contact_position, v->contact_angle)) {
            free(sel);
            drop_run(w);
            return sq_wheel_fail_(w, SQ_STATUS_ERROR, "invalid FMU set-up:\n  - normal_contact = true: no phi_normal at "
                        "contact_position = %g m", v->contact_position);
        }
    }
    int scheme = strcmp(v->scheme, "exponential") == 0 ? SQ_SCHEME_EXPONENTIAL
               : strcmp(v->scheme, "hermite") == 0 ? SQ_SCHEME_HERMITE : SQ_SCHEME_NEWMARK;
    if (sq_coefficients(scheme, n, w->base.m, w->base.c, w->base.k, w->base.phi, w->dt, w->coef, &w->L.Ga, &w->L.Gb)) {
        free(sel);
        drop_run(w);
        return sq_wheel_fail_(w, SQ_STATUS_ERROR, "invalid FMU set-up:\n  - the %s coefficients of the modal base at "
                    "time_step = %g s are not finite", v->scheme, v->time_step);
    }
    if (w->rail_on > 0 && sq_wheel_rail_setup_(w, scheme)) {   /* the rail's rows at time_step (sq_wheel_rail.c) */
        free(sel);
        drop_run(w);
        return sq_wheel_fail_(w, SQ_STATUS_ERROR, "invalid FMU set-up:\n  - the %s coefficients of the rail's %d "
                    "blocks at time_step = %g s are not finite (or out of memory)", v->scheme, w->rail_on, v->time_step);
    }
    if (w->base.n_pos >= 2 || w->coupled) {   /* the phi-independent coefficients: moves of the contact point, the
                                                 coupled contact's step */
        double ga, gb;
        for (int i = 0; i < n; ++i) w->q_ref[i] = 1.0;
        sq_coefficients(scheme, n, w->base.m, w->base.c, w->base.k, w->q_ref, w->dt, w->unit, &ga, &gb);
    }
    w->position = v->contact_position;
    w->phi_moves = 0;
    w->weights_at = -1;   /* the sound power's line weights: at the first full window's spectrum */
    /* quasi-static point and reference of the energy balance */
    w->n_ref = op_load;
    double mu_st, f_st;
    /* the creepage inputs held from the start: their L.ci at the reference load for the quasi-static point */
    w->creep_in[0] = v->longitudinal_creepage; w->creep_in[1] = v->spin_creepage;
    w->n_eff = op_load; w->f22 = w->f22_ref;
    creep_of(w);
    w->u_ref = sq_static_equilibrium_ci(n, w->base.phi, w->base.k, op_alpha, w->f22_ref, op_load, w->mu0, w->kappa,
                                        w->lam, &w->L.ci, w->q_ref, &f_st, &mu_st);
    w->f_ref = f_st;
    w->round_off = sq_energy_floor(n, w->base.k, w->q_ref);
    /* initial state */
    sq_wheel_hold_inputs_(w, alpha, speed, load);
    if (valid_op) {
        char e2[1024] = "";
        double ud0 = eps * op_alpha * op_speed;
        if (sq_initial_state(&w->base, kind, eps, ud0, w->q_ref, sel, nsel, w->Q, w->V, e2, sizeof e2)) {
            free(sel);
            drop_run(w);
            return sq_wheel_fail_(w, SQ_STATUS_ERROR, "invalid FMU set-up:\n  - %s", e2);
        }
        for (int i = 0; i < n; ++i) w->Q[i] += w->q_ref[i];
    } else {   /* quasi-static at the actual inputs (wheel lift, a speed below min_speed or backwards), and the
                  disturbance of the initial condition at those inputs: u_dot0 = eps alpha V_x, eps Q_st */
        double mu, f0 = sq_force_ci(0.0, w->s0, w->inv_v, w->n_eff, w->f22, w->mu0, w->kappa, w->lam, &w->L.ci, &mu);
        for (int i = 0; i < n; ++i) { w->Q[i] = w->base.phi[i] * f0 / w->base.k[i]; w->V[i] = 0.0; }
        if (kind != SQ_IC_QUASI_STATIC) {
            char e2[1024] = "", a[40], s[40], l[40];
            double *dq = malloc(sizeof(double) * 3 * (size_t)n), *dv = dq ? dq + n : NULL, *qs = dq ? dq + 2 * n : NULL;
            if (dq) memcpy(qs, w->Q, sizeof(double) * (size_t)n);
            if (!dq || sq_initial_state(&w->base, kind, eps, eps * alpha * speed, qs, sel, nsel, dq, dv, e2, sizeof e2)) {
                free(dq);
                free(sel);
                drop_run(w);
                return sq_wheel_fail_(w, SQ_STATUS_ERROR, "invalid FMU set-up:\n  - %s", dq ? e2 : "out of memory");
            }
            for (int i = 0; i < n; ++i) { w->Q[i] += dq[i]; w->V[i] += dv[i]; }
            free(dq);
            sq_format_double(alpha, a, sizeof a); sq_format_double(speed, s, sizeof s); sq_format_double(load, l, sizeof l);
            sq_wheel_say_(w, SQ_LOG_WARNING, "initial_condition = '%s' at normal_load = %s N, rolling_speed = %s m/s "
                          "(min_speed = %g m/s), angle_of_attack = %s rad: the disturbance is added to the quasi-static "
                          "state at these inputs (%s)", v->initial_condition, l, s, w->v_min, a,
                          load <= 0 ? "wheel lift: no contact force" : fabs(speed) < w->v_min
                          ? "the creepage regularized with min_speed" : "rolling backwards");
        }
    }
    free(sel);
    memset(w->sc, 0, sizeof w->sc);
    w->L.mu0 = w->mu0; w->L.kappa = w->kappa; w->L.lam = w->lam;
    double mu_r, f_rest = valid_op ? w->f_ref   /* the rail at rest under the quasi-static force (of the start inputs, or
                                                  the actual ones); the coupled contact's once its rows are set below */
        : sq_force_ci(0.0, w->s0, w->inv_v, w->n_eff, w->f22, w->mu0, w->kappa, w->lam, &w->L.ci, &mu_r);
    if (w->rail_on > 0 && !w->coupled) {
        sq_rail_rest(w->rail_on, w->rail_use, w->rail_use + w->rail_on, f_rest, w->rail.q, w->rail.v);
        w->L.rail = &w->rail;
    } else w->L.rail = NULL;
    sq_wheel_state_scalars_(w);
    w->L.n = n; w->L.coef = w->coef; w->L.h = w->dt; w->L.scheme = scheme;
    w->L.Q = w->Q; w->L.V = w->V; w->L.sc = w->sc;
    w->L.rec_every = 0; w->L.rec_cap = 0; w->L.rec = NULL; w->L.recm = NULL;
    w->L.blk_len = w->block_len; w->L.ring_len = w->ring_len; w->L.ring = w->ring;
    w->L.simd = sq_simd_choice();   /* SIMD path, read at set-up (SQUEAL_SIMD=portable: portable) */
    w->L.pk = w->mon_phi + n;       /* the Hermite loop's blocks of coef (sq_step.h) */
    sq_loop_pack(&w->L);
    w->L.normal = NULL;
    w->lost_said = 0.0;
    if (w->coupled) {   /* the coupled contact's loop at the held load, and the loop scalars of the start state */
        if (sq_wheel_coupled_rail_(w) && sq_wheel_normal_rail_setup_(w, scheme)) {
            drop_run(w);
            return sq_wheel_fail_(w, SQ_STATUS_ERROR, "invalid FMU set-up:\n  - normal_contact = true on a rail: the %s "
                        "coefficients of the rail's %d blocks at time_step = %g s are not finite (or out of memory)",
                        v->scheme, w->rail_on, v->time_step);
        }
        if (sq_wheel_normal_setup_(w)) {
            drop_run(w);
            return sq_wheel_fail_(w, SQ_STATUS_ERROR, "invalid FMU set-up:\n  - normal_contact = true: the Hertz "
                        "approach of normal_load = %g N (wheel_radius = %g m, rail_radius = %g m) or the step's sums are "
                        "not finite", w->n_eff, v->wheel_radius, v->rail_radius);
        }
        if (sq_wheel_coupled_rail_(w)) sq_normal_rail_rest(&w->NR, f_rest, w->rail.q, w->rail.v);
        sq_wheel_normal_scalars_(w);
    }
    sq_hann((int)w->ring_len, w->hann);
    w->checked_in[0] = w->checked_in[1] = w->checked_in[2] = NAN;
    w->checked_creep[0] = w->checked_creep[1] = NAN;
    w->have_last = 1;
    w->start_time = start_time;
    w->threshold = v->squeal_threshold;
    w->update_interval = v->monitor_update_interval;
    w->next_update = start_time;
    w->lifted = w->slow = 0;
    w->h_comm = NAN; w->n_comm = 0; w->h_rem = 0.0;
    w->n_rem = 0; w->t_extra = 0.0; w->mon_phase = 0.0;
    w->ready = 1;
    w->energy0 = sq_wheel_energy_(w);
    w->layout = layout_hash(w);
    v->squeal_frequency = v->sound_power_level = v->sound_power_level_a = v->energy_balance_residual = 0.0;
    w->mon_pending = 0;
    sq_wheel_set_outputs_(w);
    return SQ_STATUS_OK;
}

/* The outputs in initialization mode: the set-up run at the values set so far, once per distinct
 * set of parameters, inputs and start time (a key over their bytes), so that a get there reads
 * what it reads right after the set-up that leaves initialization mode. */
int sq_wheel_init_outputs(sq_wheel *w, double start_time)
{
    unsigned long long key = sq_fnv1a(&start_time, sizeof start_time, SQ_FNV_OFFSET);
    for (int i = 0; i < SQ_WHEEL_N_VARS; ++i) {
        const sq_var_info *vi = info(i);
        if (vi->causality == SQ_OUTPUT) continue;
        const char *a = (const char *)&w->v + vi->offset;
        size_t n = vi->type == SQ_REAL ? sizeof(double) : vi->type == SQ_BOOLEAN ? sizeof(int) : strlen(a) + 1;
        key = sq_fnv1a(a, n, key);
    }
    if (w->init_key_valid && key == w->init_key) return w->init_status;
    w->init_status = sq_wheel_init(w, start_time);
    w->init_key = key;
    w->init_key_valid = 1;
    return w->init_status;
}

