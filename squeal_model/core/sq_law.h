/* The contact law and the per-step contact solve of the curve squeal model.
 *
 * Shen-Hedrick-Elkins creep law with falling friction (docs/model.md §3), value and slope together:
 *     mu_sat(s) = mu0 (1 - lambda exp(-kappa / |s|)),   x = f22 |s| / (mu_sat N),
 *     f(x) = x - x^2/3 + x^3/27 (x < 3), 1 (x >= 3),    mu(s) = sign(s) mu_sat f(x),  F = -N mu.
 *
 * Each step of either scheme (sq_step.h) leaves one scalar implicit equation for the new
 * contact velocity w, because the force depends on the state only through w:
 *     r(w) = w - c0 - G F(w) = 0,   F(w) = -N mu(s0 + w inv_v),
 * solved by Newton's method safeguarded by bisection inside the bracket
 * [c0 - |G| N mu0, c0 + |G| N mu0] (|mu| <= mu0), so it cannot diverge.
 */
#ifndef SQ_LAW_H
#define SQ_LAW_H
#include <math.h>

/* Shen-Hedrick-Elkins law with falling friction: returns mu, writes dmu/ds and, in the
 * saturated zone (x >= 3, where mu = mu_sat), d2mu/ds2 (0 is written in the creep zone,
 * where the caller does not use it). kf = f22 / N. */
static inline double sq_friction2(double s, double kf, double mu0, double kappa, double lam,
                                  double *dmu, double *d2mu, int *saturated)
{
    double r = fabs(s);
    if (r == 0.0) { *dmu = kf; *d2mu = 0.0; *saturated = 0; return 0.0; }
    double inv_r = 1.0 / r;
    double ex = exp(-kappa * inv_r);
    double musat = mu0 * (1.0 - lam * ex);
    double dmusat = (ex > 0.0) ? -mu0 * lam * ex * kappa * inv_r * inv_r : 0.0;
    double mu;
    if (kf * r >= 3.0 * musat) {            /* x = kf r / mu_sat >= 3: f = 1, f' = 0 */
        *dmu = dmusat;
        *d2mu = dmusat * (kappa * inv_r - 2.0) * inv_r;
        *saturated = 1;
        mu = musat;
    } else {
        double inv_musat = 1.0 / musat;
        double x = kf * r * inv_musat;
        double t = 1.0 - x / 3.0;
        double fx = x * (1.0 - x / 3.0 + x * x / 27.0);
        double dxdr = kf * inv_musat * (1.0 - r * dmusat * inv_musat);
        *dmu = dmusat * fx + musat * t * t * dxdr;
        *d2mu = 0.0;
        *saturated = 0;
        mu = musat * fx;
    }
    return s > 0.0 ? mu : -mu;
}

static inline double sq_friction(double s, double kf, double mu0, double kappa, double lam,
                                 double *dmu)
{
    double d2; int sat;
    return sq_friction2(s, kf, mu0, kappa, lam, dmu, &d2, &sat);
}

/* Solve r(w) = w - c0 - G F(w) = 0 with F(w) = -N mu(s0 + w inv_v); returns w, writes F.
 * Converged when the Newton step is below tol, or, in the saturated zone where the second
 * derivative is known, when the quadratic estimate of the error left after the step,
 * |r''| step^2 / (2 r'), is below tol (one friction evaluation then suffices). mu is C2 at
 * the end of the creep zone (f'(3) = f''(3) = 0), so the estimate holds across it. */
static inline double sq_solve(double c0, double G, double guess, double s0, double inv_v,
                              double load, double kf, double mu0, double kappa, double lam,
                              double *F_out, int *iters)
{
    double gn = G * load;
    double lo = c0 - fabs(gn) * mu0, hi = c0 + fabs(gn) * mu0;
    double w = guess;
    if (!(w > lo && w < hi)) w = 0.5 * (lo + hi);
    double tol = 1e-15 * (fabs(c0) + fabs(gn) * mu0) + 1e-300;
    int it;
    for (it = 1; it <= 200; ++it) {
        double dmu, d2mu;
        int sat;
        double mu = sq_friction2(s0 + w * inv_v, kf, mu0, kappa, lam, &dmu, &d2mu, &sat);
        double r = w - c0 + gn * mu;
        if (r > 0.0) hi = w; else if (r < 0.0) lo = w; else { *F_out = -load * mu; *iters = it; return w; }
        double dr = 1.0 + gn * dmu * inv_v;
        double step = (dr > 0.0) ? -r / dr : 0.0;
        double wn = w + step;
        if (dr > 0.0 && (fabs(step) <= tol ||
                         (sat && fabs(gn * d2mu) * inv_v * inv_v * step * step <= 2.0 * dr * tol))) {
            /* Accept w + step; the force follows the same linearization (exact to O(step^2)). */
            *F_out = -load * (mu + dmu * inv_v * step);
            *iters = it;
            return wn;
        }
        if (!(dr > 0.0) || !(wn > lo && wn < hi)) { wn = 0.5 * (lo + hi); step = wn - w; }
        if (hi - lo <= tol) {
            *F_out = -load * (mu + dmu * inv_v * step);
            *iters = it;
            return wn;
        }
        w = wn;
    }
    *iters = -1;
    *F_out = NAN;
    return NAN;
}

#endif
