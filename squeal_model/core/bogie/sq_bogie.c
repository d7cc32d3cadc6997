/* Quasi-static curving of a two-axle rigid bogie (equations in sq_bogie.h): the one
 * implementation, which squeal_model.curving calls through the kernel and the CurvingBogie FMU
 * runs. Its slow reference is tests/naive_curving.py. */
#include "sq_bogie.h"

#include <math.h>

#include "sq_curving_vars.h"

/* The defaults are the start values of the variable table (squeal_model/variables.py). */
void sq_bogie_defaults(sq_bogie_params *p)
{
    p->semi_wheelbase = SQ_CURVING_VARS[SQ_CURVING_VR_SEMI_WHEELBASE].start;
    p->contact_distance = SQ_CURVING_VARS[SQ_CURVING_VR_CONTACT_DISTANCE].start;
    p->wheel_radius = SQ_CURVING_VARS[SQ_CURVING_VR_WHEEL_RADIUS].start;
    p->conicity = SQ_CURVING_VARS[SQ_CURVING_VR_CONICITY].start;
    p->flangeway_clearance = SQ_CURVING_VARS[SQ_CURVING_VR_FLANGEWAY_CLEARANCE].start;
    p->creep_ratio = SQ_CURVING_VARS[SQ_CURVING_VR_CREEP_RATIO].start;
    p->static_wheel_load = SQ_CURVING_VARS[SQ_CURVING_VR_STATIC_WHEEL_LOAD].start;
    p->cg_height = SQ_CURVING_VARS[SQ_CURVING_VR_CG_HEIGHT].start;
    p->tangent_length = SQ_CURVING_VARS[SQ_CURVING_VR_TANGENT_LENGTH].start;
    p->transition_length = SQ_CURVING_VARS[SQ_CURVING_VR_TRANSITION_LENGTH].start;
    p->curve_length = SQ_CURVING_VARS[SQ_CURVING_VR_CURVE_LENGTH].start;
    p->radius = SQ_CURVING_VARS[SQ_CURVING_VR_RADIUS].start;
    p->cant = SQ_CURVING_VARS[SQ_CURVING_VR_CANT].start;
    p->exit_transition_length = SQ_CURVING_VARS[SQ_CURVING_VR_EXIT_TRANSITION_LENGTH].start;
    p->exit_tangent_length = SQ_CURVING_VARS[SQ_CURVING_VR_EXIT_TANGENT_LENGTH].start;
}

static int is_finite_(double v) { return isfinite(v) ? 1 : 0; }

int sq_bogie_check(const sq_bogie_params *p)
{
    const double v[15] = {p->semi_wheelbase, p->contact_distance, p->wheel_radius, p->conicity,
                          p->flangeway_clearance, p->creep_ratio, p->static_wheel_load,
                          p->cg_height, p->tangent_length, p->transition_length,
                          p->curve_length, p->radius, p->cant, p->exit_transition_length,
                          p->exit_tangent_length};
    for (int i = 0; i < 15; ++i)
        if (!is_finite_(v[i])) return SQ_BOGIE_BAD_PARAMS;
    if (!(p->semi_wheelbase > 0.0) || !(p->contact_distance > 0.0) || !(p->wheel_radius > 0.0)
        || !(p->radius > 0.0) || p->conicity < 0.0 || p->flangeway_clearance < 0.0
        || p->static_wheel_load <= 0.0 || p->cg_height < 0.0 || p->tangent_length < 0.0
        || p->transition_length < 0.0 || p->curve_length < 0.0 || p->cant < 0.0
        || p->exit_tangent_length < 0.0)
        return SQ_BOGIE_BAD_PARAMS;
    if (!(p->creep_ratio > 0.5 * p->contact_distance * p->conicity / p->wheel_radius))
        return SQ_BOGIE_BAD_PARAMS;
    return SQ_BOGIE_OK;
}

/* 0 before x0, linear to 1 over length (a step when length = 0), 1 after. */
static double ramp(double x, double x0, double length)
{
    if (length > 0.0) return fmin(fmax((x - x0) / length, 0.0), 1.0);
    return (x >= x0) ? 1.0 : 0.0;
}

int sq_bogie_eval(const sq_bogie_params *p, double x, double speed, sq_bogie_outputs *out)
{
    int status = sq_bogie_check(p);
    if (status == SQ_BOGIE_OK && (!is_finite_(x) || !is_finite_(speed) || !(speed > 0.0)))
        status = SQ_BOGIE_BAD_INPUT;
    if (status != SQ_BOGIE_OK) {
        out->alpha = out->v_x = out->n_inner = out->n_outer = NAN;
        out->curvature = out->cant = out->lateral_acceleration = out->alpha_trailing = NAN;
        out->xi_inner = out->xi_outer = NAN;
        return status;
    }
    /* route shape u(x) in [0, 1] */
    double u = ramp(x, p->tangent_length, p->transition_length);
    if (p->exit_transition_length >= 0.0)
        u = u - ramp(x, p->tangent_length + p->transition_length + p->curve_length,
                     p->exit_transition_length);
    double k = u / p->radius;
    double h = u * p->cant;

    /* angle of attack */
    double a = p->semi_wheelbase, b0 = 0.5 * p->contact_distance, lam = p->conicity;
    double y0 = p->flangeway_clearance, r0 = p->wheel_radius, kap = p->creep_ratio;
    double num = (kap * a * a + b0 * b0) * k - b0 * lam * y0 / r0;
    double den = a * (kap - b0 * lam / r0);
    double s = fmin(fmax(num / den, 0.0), y0 / a);

    /* load transfer */
    double cd = p->contact_distance;
    double a_nc = speed * speed * k - SQ_BOGIE_GRAVITY * h / cd;
    double m_share = 2.0 * p->static_wheel_load / SQ_BOGIE_GRAVITY;
    double dn = m_share * a_nc * p->cg_height / cd;

    /* the leading axle's lateral shift and its wheels' longitudinal creepage */
    double y1 = (s > 0.0 || !(lam > 0.0)) ? (k > 0.0 ? y0 : 0.0) : r0 * (b0 * b0 + kap * a * a) * k / (lam * b0);
    out->xi_outer = lam * y1 / r0 - b0 * k;
    out->xi_inner = -out->xi_outer;
    out->alpha = a * k + s;
    out->alpha_trailing = s - a * k;
    out->v_x = speed;
    out->n_inner = p->static_wheel_load - dn;
    out->n_outer = p->static_wheel_load + dn;
    out->curvature = k;
    out->cant = h;
    out->lateral_acceleration = a_nc;
    return SQ_BOGIE_OK;
}
