/* CurveSquealWheel co-simulation model: the coupled normal contact (parameter normal_contact; the step's
 * equations in core/common/sq_normal.h). At contact position y and contact angle beta the lateral and normal
 * shapes are the base's, phi_t0 and phi_n0 at y (their tables over the tread), turned by d = beta - beta0 (beta0
 * the base's own angle, '# contact_angle_rad:'; docs/mode_coupling.md):
 *     phi_t = cos d phi_t0 + sin d phi_n0,    phi_n = cos d phi_n0 - sin d phi_t0.
 * base.phi is phi_t, so the lateral machinery (the coefficients, the quasi-static point, the initial condition,
 * the monitor) takes the lateral shape of the coupled contact. The normal loop is at the held load N0: its
 * Hertz approach delta0(N0) (sq_hertz_normal) and u_st = phi_n Q_st, so that N = N0 at the quasi-static point.
 * Calls: sq_wheel, sq_wheel_run -> sq_wheel_normal -> sq_base, sq_contact, sq_normal; nothing above. */
#include "sq_wheel_impl.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sq_contact.h"
#include "sq_detmath.h"

void sq_wheel_normal_check_(sq_wheel *w, problems_t *P)
{
    const sq_wheel_vars *v = &w->v;
    if (!v->normal_contact) return;
    if (!w->base.phi_normal)
        sq_wheel_problem_(P, "normal_contact = true needs a modal base with a phi_normal column (the shapes along the "
                          "contact normal); the %s has none: give modal_base_file a base written by wheel or "
                          "import-modes, or build the FMU with such a base (build-fmu --base fe-generic)",
                          v->modal_base_file[0] ? "modal_base_file" : "built-in base");
    else if (v->contact_position != 0.0 && w->base.n_pos >= 2 && !w->base.normal_table)
        sq_wheel_problem_(P, "normal_contact = true at contact_position = %g m: the base has phi_normal at the nominal "
                          "contact point only (no phi_normal@Y table); give contact_position 0, or a base written by "
                          "wheel, which tabulates it", v->contact_position);
    if (!(v->normal_load > 0.0))
        sq_wheel_problem_(P, "normal_contact = true needs normal_load > 0 N at the start (the Hertz approach of the "
                          "static load); it is %g N", v->normal_load);
    char t[256];
    sq_wheel_trim_copy_(v->track, t, sizeof t);
    if (strcmp(t, "rigid") != 0 && w->rail_on > 0 && w->rail_ny == w->rail_on)   /* a track with no vertical blocks */
        sq_wheel_problem_(P, "normal_contact = true with track = '%s': this model carries the track's lateral blocks only, "
                          "and the coupled contact needs the vertical ones too; give track = 'rigid', or rebuild the "
                          "FMU (its tracks carry both directions)", t);
}

int sq_wheel_normal_shapes_(sq_wheel *w, double y, double beta)
{
    sq_base *b = &w->base;
    const int n = b->n;
    if (b->n_pos >= 2) { if (sq_base_phi_at(b, y, w->pt0)) return -1; }
    else if (y != 0.0) return -1;
    else memcpy(w->pt0, w->phi0, sizeof(double) * (size_t)n);
    if (sq_base_normal_at(b, y, w->pn0)) return -1;
    const double d = beta - b->contact_angle;
    const double x = d / 3.14159265358979323846;   /* the core's sin(pi x): the same bits on every platform */
    const double c = d == 0.0 ? 1.0 : sq_sinpi(0.5 - x), s = d == 0.0 ? 0.0 : sq_sinpi(x);
    for (int i = 0; i < n; ++i) {
        b->phi[i] = d == 0.0 ? w->pt0[i] : c * w->pt0[i] + s * w->pn0[i];
        w->pn[i] = d == 0.0 ? w->pn0[i] : c * w->pn0[i] - s * w->pt0[i];
    }
    w->angle = beta;
    return 0;
}

/* The loop N at step h of the scheme's unit block (time_step: w->unit; the remainder step, rem = 1: rem_unit), on a
 * rail with its blocks' rows at the held contact angle (sq_normal.h, "On a rail"): u_st gains their e at rest under
 * the quasi-static force. */
static int normal_loop(sq_wheel *w, sq_normal_loop *N, const double *unit, int rem)
{
    const sq_wheel_vars *v = &w->v;
    const int n = w->base.n;
    double n0 = w->n_eff > 0.0 ? w->n_eff : (N->n0 > 0.0 ? N->n0 : v->normal_load);   /* lift: the last load's */
    double delta0, kn;
    if (sq_hertz_normal(v->wheel_radius, v->rail_radius, v->youngs_modulus, v->poisson_ratio, n0, &delta0, &kn))
        return -1;
    double u_st = 0.0;
    for (int i = 0; i < n; ++i) u_st += w->pn[i] * w->q_ref[i];
    sq_nrail_loop *R = NULL;
    if (sq_wheel_coupled_rail_(w)) {
        const int nr = w->rail_on;
        const size_t lu = (size_t)SQ_COEF_ROWS * nr, lr = (size_t)SQ_NRAIL_ROWS * nr;
        R = rem ? &w->NRrem : &w->NR;
        const double *d = w->rail_use, x = w->angle / 3.14159265358979323846;   /* the core's sin(pi x) */
        const double cb = w->angle == 0.0 ? 1.0 : sq_sinpi(0.5 - x), sb = w->angle == 0.0 ? 0.0 : sq_sinpi(x);
        if (sq_normal_rail_rows(R, nr, w->rail_ny, w->nrail_buf + (rem ? lu : 0), d, d + nr, d + 2 * nr, d + 3 * nr,
                                w->rail_use_d, w->rail_use_dv, cb, sb, w->nrail_buf + 2 * lu + (rem ? lr : 0)))
            return -1;
        R->q = w->rail.q; R->v = w->rail.v;
        u_st += sq_normal_rail_rest(R, w->f_ref, NULL, NULL);
    }
    if (sq_normal_setup(N, n, w->L.scheme, unit, w->base.m, w->base.c, w->base.k, w->base.phi, w->pn, n0, delta0,
                        u_st))
        return -1;
    return R ? sq_normal_add_rail(N, R) : 0;
}

int sq_wheel_normal_rail_setup_(sq_wheel *w, int scheme)
{
    const int nr = w->rail_on;
    free(w->nrail_buf);
    w->nrail_buf = malloc(sizeof(double) * (size_t)nr * (2 * SQ_COEF_ROWS + 2 * SQ_NRAIL_ROWS));
    if (!w->nrail_buf) return -1;
    return sq_rail_unit(scheme, nr, w->rail_use, w->rail_use + nr, w->dt, w->nrail_buf);
}

int sq_wheel_normal_setup_(sq_wheel *w)
{
    const int n = w->base.n;
    /* the loop's own copies of the shapes: after pt0, pn0, pn, phi0 in nbuf (sq_wheel.c's set-up) */
    w->NL.pt = w->nbuf + 4 * (size_t)n;
    w->NL.pn = w->NL.pt + n;
    if (normal_loop(w, &w->NL, w->unit, 0)) return -1;
    w->L.normal = &w->NL;
    w->rem_h = NAN;   /* the remainder step's loop follows the new one */
    return 0;
}

void sq_wheel_normal_scalars_(sq_wheel *w)
{
    const sq_normal_loop *N = &w->NL;
    double nl = sq_normal_load(N, w->Q);
    w->sc[SC_PN] = w->n_eff > 0.0 ? -(nl - N->n0) : 0.0;
    if (N->rail) {   /* the relative velocity through the rail's feedthroughs (sq_normal_velocity) */
        w->sc[SC_W] = sq_normal_velocity(&w->L, w->V, w->n_eff > 0.0 ? nl : 0.0, w->sc[SC_PN], w->s0, w->inv_v,
                                         w->n_eff, w->f22);
        w->sc[SC_WPREV] = w->sc[SC_W];
    }
    w->sc[SC_F] = w->n_eff > 0.0 ? sq_normal_force(&w->L, w->sc[SC_W], nl, w->s0, w->inv_v, w->n_eff, w->f22) : 0.0;
}

int sq_wheel_normal_rem_(sq_wheel *w, int scheme, double h)
{
    const int n = w->base.n;
    double ga, gb;
    w->NLrem.pt = w->nbuf + 6 * (size_t)n;   /* phi = 1 for the unit block first; sq_normal_setup then fills it */
    w->NLrem.pn = w->NLrem.pt + n;
    double *ones = w->NLrem.pt;
    for (int i = 0; i < n; ++i) ones[i] = 1.0;
    if (sq_coefficients(scheme, n, w->base.m, w->base.c, w->base.k, ones, h, w->rem_unit, &ga, &gb)) return -1;
    if (sq_wheel_coupled_rail_(w)
        && sq_rail_unit(scheme, w->rail_on, w->rail_use, w->rail_use + w->rail_on, h,
                               w->nrail_buf + (size_t)SQ_COEF_ROWS * w->rail_on))
        return -1;
    return normal_loop(w, &w->NLrem, w->rem_unit, 1);
}
