/* Quasi-static curving of a two-axle rigid bogie: the inputs alpha, V_x, N of the squeal model
 * for the LEADING axle at track position x [m] and speed V [m/s]. The one implementation:
 * squeal_model/curving.py is its Python face (the model's description and references are
 * there), tests/naive_curving.py its slow reference.
 *
 * Route: tangent (L0), clothoid entry transition (Lt: curvature and cant linear in x), circular
 * curve (Lc, radius R, cant h_t), optional exit transition (Le) and tangent. With
 *     ramp(x, x0, L) = clamp((x - x0) / L, 0, 1)   (L > 0),   [x >= x0]   (L = 0),
 *     u(x) = ramp(x, L0, Lt) - ramp(x, L0 + Lt + Lc, Le)   (second term only with an exit),
 *     k(x) = u / R [1/m],   h(x) = u h_t [m].
 * Angle of attack (rigid frame, linear creep, kappa = f22 / f11, b0 = gauge_c / 2):
 *     s_lin = ((kappa a^2 + b0^2) k - b0 lambda y0 / r0) / (a (kappa - b0 lambda / r0))
 *     s     = min(max(s_lin, 0), y0 / a)
 *     alpha = a k + s  (leading),   alpha_trailing = s - a k
 *   free curving (s = 0, alpha = a/R) below flange contact, leading flange contact in between,
 *   diagonal position (both flanges, alpha = a/R + y0/a) in tight curves.
 * Longitudinal creepage of the leading wheels (rolling radius r0 +- lambda y1 against the rails'
 * path lengths 1 +- b0 k, to first order; y1 the leading axle's lateral shift, outwards):
 *     y1 = r0 (b0^2 + kappa a^2) k / (lambda b0)  (s = 0: the yaw balance of the creep couples,
 *          2 f11 xi b0 per axle against the lateral forces' 2 f22 (a k) a),   y1 = y0  (s > 0),
 *     xi_outer = lambda y1 / r0 - b0 k,   xi_inner = -xi_outer
 *   (free curving: xi_outer = kappa a^2 k / b0; continuous at k_f, where y1 = y0).
 * Normal loads per wheel of the axle (mass share m = 2 N0 / g, g = 9.81 m/s^2):
 *     a_nc    = V^2 k - g h / gauge_c
 *     Delta_N = m a_nc h_cg / gauge_c,   N_outer = N0 + Delta_N,   N_inner = N0 - Delta_N.
 * V_x = V. No globals, no allocation; only <math.h>.
 */
#ifndef SQ_BOGIE_H
#define SQ_BOGIE_H

#define SQ_BOGIE_GRAVITY 9.81

enum { SQ_BOGIE_OK = 0, SQ_BOGIE_BAD_PARAMS = 1, SQ_BOGIE_BAD_INPUT = 2 };

/* Bogie and route, SI units. Defaults: sq_bogie_defaults(). */
typedef struct {
    double semi_wheelbase;          /* a, half the wheelbase [m] (1.0) */
    double contact_distance;        /* gauge_c = 2 b0 [m] (1.5) */
    double wheel_radius;            /* r0 [m] (0.43) */
    double conicity;                /* lambda [-] (0.2) */
    double flangeway_clearance;     /* y0 [m] (0.004) */
    double creep_ratio;             /* kappa = f22 / f11 [-] (0.9), > b0 lambda / r0 */
    double static_wheel_load;       /* N0 [N] (51e3) */
    double cg_height;               /* h_cg above the rail plane [m] (1.4) */
    double tangent_length;          /* L0 [m] (50) */
    double transition_length;       /* Lt [m] (20) */
    double curve_length;            /* Lc [m] (100) */
    double radius;                  /* R [m] (150), > 0 */
    double cant;                    /* h_t [m] (0) */
    double exit_transition_length;  /* Le [m]; < 0: no exit, the curve goes on (-1) */
    double exit_tangent_length;     /* [m] (0); only marks the route end */
} sq_bogie_params;

typedef struct {
    double alpha;                   /* angle of attack of the leading axle [rad] */
    double v_x;                     /* rolling speed [m/s] */
    double n_inner;                 /* normal load of the inner leading wheel [N] */
    double n_outer;                 /* normal load of the outer leading wheel [N] */
    double curvature;               /* k [1/m] */
    double cant;                    /* h [m] */
    double lateral_acceleration;    /* a_nc [m/s^2] */
    double alpha_trailing;          /* angle of attack of the trailing axle [rad] */
    double xi_inner;                /* longitudinal creepage of the inner leading wheel [-] */
    double xi_outer;                /* longitudinal creepage of the outer leading wheel [-] */
} sq_bogie_outputs;

/* The defaults: the variable table's start values (BogieParameters() and Route()). */
void sq_bogie_defaults(sq_bogie_params *p);

/* SQ_BOGIE_OK, or SQ_BOGIE_BAD_PARAMS for a non-finite or impossible parameter (radius <= 0,
 * negative lengths, creep_ratio <= b0 lambda / r0, ...). The full range checks with messages
 * are the Python layer's (BogieParameters.problems, Route.problems). */
int sq_bogie_check(const sq_bogie_params *p);

/* Outputs at position x [m] and speed [m/s] (> 0). Returns SQ_BOGIE_OK, SQ_BOGIE_BAD_PARAMS,
 * or SQ_BOGIE_BAD_INPUT (x not finite, speed not > 0 or not finite); on error every output is
 * NaN. */
int sq_bogie_eval(const sq_bogie_params *p, double x, double speed, sq_bogie_outputs *out);

#endif
