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

#include "sq_detmath.h"
#include "sq_loop.h"   /* sq_creep_in */

/* Shen-Hedrick-Elkins law with falling friction: returns mu, writes dmu/ds and d2mu/ds2.
 * creep_d2 = 0 (sq_friction2): d2mu is written only in the saturated zone (x >= 3, where
 * mu = mu_sat), as the derivative in r = |s| (0 in the creep zone, where those callers do not
 * use it); creep_d2 = 1 (sq_friction3): d2mu = d2mu/ds2 in both zones, with its sign (mu is
 * odd in s, so d2mu/ds2 is too). In r, with mu_sat' and mu_sat'' = mu_sat' (kappa / r - 2) / r,
 *     x' = (kf / mu_sat) (1 - r mu_sat' / mu_sat),
 *     x'' = (kf / mu_sat^2) (-2 mu_sat' - r mu_sat'' + 2 r mu_sat'^2 / mu_sat),
 *     mu'' = mu_sat'' f + 2 mu_sat' f' x' + mu_sat (f'' x'^2 + f' x''),  f' = (1 - x/3)^2,
 *     f'' = -(2/3)(1 - x/3).  kf = f22 / N. */
static inline __attribute__((always_inline)) double
sq_friction_dk(double s, double kf, double mu0, double kappa, double lam, double *dmu, double *d2mu, int *saturated,
               const int creep_d2, double *dkf)
{
    double r = fabs(s);
    if (dkf) *dkf = 0.0;   /* kf dmu/dkf (sq_friction_kf): 0 at s = 0 and where saturated */
    if (r == 0.0) { *dmu = kf; *d2mu = 0.0; *saturated = 0; return 0.0; }
    double inv_r = 1.0 / r;
    const double kr = kappa * inv_r;
    double ex = sq_exp(-kr);   /* the core's exp: the same bits everywhere */
    /* beside the exponential: mu_sat' = cd e^(-kappa/r), mu_sat''/mu_sat' = c2 */
    const double cd = (-mu0 * lam) * (kr * inv_r), c2 = (kr - 2.0) * inv_r;
    double musat = mu0 - (mu0 * lam) * ex;
    double dmusat = (ex > 0.0) ? cd * ex : 0.0;
    double mu;
    if (kf * r >= 3.0 * musat) {            /* x = kf r / mu_sat >= 3: f = 1, f' = 0 */
        *dmu = dmusat;
        *d2mu = dmusat * c2;
        if (creep_d2 && s < 0.0) *d2mu = -*d2mu;
        *saturated = 1;
        mu = musat;
    } else {
        double inv_musat = 1.0 / musat;
        double x = kf * r * inv_musat;
        double t = 1.0 - x * (1.0 / 3.0);
        double fx = x * (t + (x * x) * (1.0 / 27.0));
        double dxdr = kf * inv_musat * (1.0 - r * dmusat * inv_musat);
        *dmu = dmusat * fx + musat * t * t * dxdr;
        if (creep_d2) {
            double d2musat = dmusat * c2;
            double d2xdr = kf * inv_musat * inv_musat * (-2.0 * dmusat - r * d2musat + 2.0 * r * dmusat * dmusat * inv_musat);
            double d2 = d2musat * fx + 2.0 * dmusat * t * t * dxdr
                        + musat * (-(2.0 / 3.0) * t * dxdr * dxdr + t * t * d2xdr);
            *d2mu = s > 0.0 ? d2 : -d2;
        } else *d2mu = 0.0;
        *saturated = 0;
        mu = musat * fx;
        if (dkf) *dkf = s > 0.0 ? musat * t * t * x : -(musat * t * t * x);   /* mu_sat f'(x) x, the sign of s */
    }
    return s > 0.0 ? mu : -mu;
}

static inline __attribute__((always_inline)) double
sq_friction_d(double s, double kf, double mu0, double kappa, double lam, double *dmu, double *d2mu, int *saturated,
              const int creep_d2)
{
    return sq_friction_dk(s, kf, mu0, kappa, lam, dmu, d2mu, saturated, creep_d2, (double *)0);
}

/* The lateral law with kf dmu/dkf [-] in *dkf (the creep zone: mu_sat f'(x) x with the sign of s; 0 where
 * saturated): the coupled contact's dF/dN at fixed creepage, kf ~ N^(-1/3) (sq_normal.c). */
static inline double sq_friction_kf(double s, double kf, double mu0, double kappa, double lam, double *dmu,
                                    double *dkf)
{
    double d2; int sat;
    return sq_friction_dk(s, kf, mu0, kappa, lam, dmu, &d2, &sat, 0, dkf);
}

static inline double sq_friction2(double s, double kf, double mu0, double kappa, double lam,
                                  double *dmu, double *d2mu, int *saturated)
{
    return sq_friction_d(s, kf, mu0, kappa, lam, dmu, d2mu, saturated, 0);
}

/* The combined law (sq_creep.h) as a function of the lateral creepage s at the held xi and spin,
 * F_y = -N mu_y(s), with its first two derivatives in s (the step's Newton needs them):
 *     p = kf s + by,  q = sqrt(ax^2 + p^2),  r = sqrt(xi^2 + s^2),  m = mu_sat(r),  u = q / m,
 *     G = m g(u),  g(u) = u - u^2/3 + u^3/27 (u < 3), 1 (u >= 3),  mu_y = G p / q,
 *     m' = mu_sat'(r) s / r,  m'' = mu_sat''(r) (s/r)^2 + mu_sat'(r) xi^2 / r^3,
 *     q' = kf p / q,  q'' = kf^2 ax^2 / q^3,  u' = (q' - u m') / m,
 *     u'' = (q'' - 2 u' m' - u m'') / m,  G' = m' g + m g' u',  G'' = m'' g + 2 m' g' u' + m (g'' u'^2 + g' u''),
 *     c = p / q,  c' = kf ax^2 / q^3,  c'' = -3 kf^2 ax^2 p / q^5,
 *     mu_y' = G' c + G c',  mu_y'' = G'' c + 2 G' c' + G c''.
 * With ax = by = 0 and xi = 0 it is sq_friction_d's function (which that case calls). *saturated:
 * u >= 3. mu_x (NULL: not wanted) gets the longitudinal one, F_x = -N mu_x, mu_x = G ax / q (sq_creep.c's
 * F_x: the same law, one implementation). */
static inline double sq_friction_combined_x(double s, double kf, double mu0, double kappa, double lam,
                                            const sq_creep_in *ci, double *dmu, double *d2mu, int *saturated,
                                            double *mu_x)
{
    const double xi = ci->xi, ax = ci->ax;
    const double p = kf * s + ci->by;
    const double q = sqrt(ax * ax + p * p);
    const double r = sqrt(xi * xi + s * s);
    double m = mu0, m1 = 0.0, m2 = 0.0;
    if (r > 0.0) {
        const double inv_r = 1.0 / r, kr = kappa * inv_r;
        const double ex = sq_exp(-kr);
        m = mu0 - (mu0 * lam) * ex;
        const double ms1 = (ex > 0.0) ? (-mu0 * lam) * (kr * inv_r) * ex : 0.0;   /* mu_sat'(r) */
        const double ms2 = ms1 * (kr - 2.0) * inv_r;                               /* mu_sat''(r) */
        const double sr = s * inv_r;
        m1 = ms1 * sr;
        m2 = ms2 * sr * sr + ms1 * xi * xi * inv_r * inv_r * inv_r;
    }
    if (q == 0.0) {   /* ax = 0 and p = 0: the kink of the lateral law at its zero */
        *dmu = kf; *d2mu = 0.0; *saturated = 0;
        if (mu_x) *mu_x = 0.0;
        return 0.0;
    }
    const double inv_q = 1.0 / q, inv_m = 1.0 / m;
    const double u = q * inv_m;
    const double q1 = kf * p * inv_q, q2 = kf * kf * ax * ax * inv_q * inv_q * inv_q;
    const double u1 = (q1 - u * m1) * inv_m;
    const double u2 = (q2 - 2.0 * u1 * m1 - u * m2) * inv_m;
    double g, g1, g2;
    if (u >= 3.0) { g = 1.0; g1 = 0.0; g2 = 0.0; *saturated = 1; }
    else {
        const double t = 1.0 - u * (1.0 / 3.0);
        g = u * (t + (u * u) * (1.0 / 27.0));
        g1 = t * t;
        g2 = -(2.0 / 3.0) * t;
        *saturated = 0;
    }
    const double G = m * g, G1 = m1 * g + m * g1 * u1, G2 = m2 * g + 2.0 * m1 * g1 * u1 + m * (g2 * u1 * u1 + g1 * u2);
    const double c = p * inv_q, c1 = kf * ax * ax * inv_q * inv_q * inv_q, c2 = -3.0 * kf * c1 * p * inv_q * inv_q;
    *dmu = G1 * c + G * c1;
    *d2mu = G2 * c + 2.0 * G1 * c1 + G * c2;
    if (mu_x) *mu_x = G * ax * inv_q;
    return G * c;
}

static inline double sq_friction_combined(double s, double kf, double mu0, double kappa, double lam,
                                          const sq_creep_in *ci, double *dmu, double *d2mu, int *saturated)
{
    return sq_friction_combined_x(s, kf, mu0, kappa, lam, ci, dmu, d2mu, saturated, (double *)0);
}

/* The law of a step: the lateral law (ci NULL or off: the same bits as before), else the combined one. */
static inline __attribute__((always_inline)) double
sq_law_d(double s, double kf, double mu0, double kappa, double lam, const sq_creep_in *ci, double *dmu,
         double *d2mu, int *saturated, const int creep_d2)
{
    if (!ci || !ci->on) return sq_friction_d(s, kf, mu0, kappa, lam, dmu, d2mu, saturated, creep_d2);
    return sq_friction_combined(s, kf, mu0, kappa, lam, ci, dmu, d2mu, saturated);
}

static inline double sq_friction3(double s, double kf, double mu0, double kappa, double lam,
                                  double *dmu, double *d2mu)
{
    int sat;
    return sq_friction_d(s, kf, mu0, kappa, lam, dmu, d2mu, &sat, 1);
}

static inline double sq_friction(double s, double kf, double mu0, double kappa, double lam,
                                 double *dmu)
{
    double d2; int sat;
    return sq_friction2(s, kf, mu0, kappa, lam, dmu, &d2, &sat);
}

/* Solve r(w) = w - c0 - G F(w) = 0 with F(w) = -N mu(s0 + w inv_v); returns w, writes F (mu: the
 * law of ci, sq_law_d; |mu| <= mu0 holds for both, so the bracket stands).
 * Converged when the Newton step is below tol, or, in the saturated zone where the second
 * derivative is known, when the quadratic estimate of the error left after the step,
 * |r''| step^2 / (2 r'), is below tol (one friction evaluation then suffices). mu is C2 at
 * the end of the creep zone (f'(3) = f''(3) = 0), so the estimate holds across it. */
static inline double sq_solve(double c0, double G, double guess, double s0, double inv_v,
                              double load, double kf, double mu0, double kappa, double lam,
                              const sq_creep_in *ci, double *F_out, int *iters)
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
        double mu = sq_law_d(s0 + w * inv_v, kf, mu0, kappa, lam, ci, &dmu, &d2mu, &sat, 0);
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

/* The per-step equation of the Hermite-hold scheme (sq_hermite.c), in the new contact velocity w:
 *     r(w) = w - c0 - Gb F(w) - Gdb g(w) = 0,   g(w) = D (P + SL F) / (1 + D Ldb),
 * F(w) = -N mu(s), D = dF/dw = -N mu'(s) inv_v, s = s0 + w inv_v; g is the force rate dF/dt at
 * the step's end (D times the contact acceleration, itself linear in F and dF/dt). Newton's
 * method with r' = 1 - Gb D - Gdb g' (g' from mu''), kept inside the bracket below (bisection
 * when a step leaves it); converged as sq_solve (the step below tol, or the quadratic estimate
 * of the error left after it, with r'' ~ -Gb dD/dw: the Gdb term is O(h^2) smaller; here in
 * the creep zone too, with a margin of 4 and where s keeps its sign), or when the bracket has
 * closed to tol (bisection; r need not be monotonic where dF/dw changes fast, at low speed). Returns w, writes F and g; *iters = -1 when
 * it does not converge in 200 iterations. */
static inline double sq_solve_hermite(double c0, double Gb, double Gdb, double P, double SL, double Ldb, double guess,
                                      double s0, double inv_v, double load, double kf, double mu0, double kappa,
                                      double lam, const sq_creep_in *ci, double *F_out, double *g_out, int *iters)
{
    /* Bracket: |F| <= N mu0 and |D| <= N kf |inv_v| (the creep slope at s = 0 bounds |dmu/ds|),
     * so |g| <= Dmax (|P| + |SL| N mu0) / (1 + D Ldb), and 1 + D Ldb >= 1/2 for the modal bases
     * here (Ldb = O(h^3 omega^2 Phi^2 / m) < 0 where D < 0 is large; D > 0, the falling slope, is
     * small): r(c0 - B) < 0 < r(c0 + B) for B = |Gb| N mu0 + 2 |Gdb| Dmax (|P| + |SL| N mu0). */
    const double Dmax = load * kf * fabs(inv_v);
    const double B = fabs(Gb * load) * mu0 + 2.0 * fabs(Gdb) * Dmax * (fabs(P) + fabs(SL) * load * mu0) + 1e-300;
    double lo = c0 - B, hi = c0 + B;
    double w = guess;
    if (!(w > lo && w < hi)) w = c0;
    double tol = 1e-15 * (fabs(c0) + fabs(Gb * load) * mu0) + 1e-300;
    const double nliv = -load * inv_v, nliv2 = nliv * inv_v;
    for (int it = 1; it <= 200; ++it) {
        double dmu, d2mu;
        int sat;
        double mu = sq_law_d(s0 + w * inv_v, kf, mu0, kappa, lam, ci, &dmu, &d2mu, &sat, 1);
        double F = -load * mu, D = dmu * nliv, dD = d2mu * nliv2;
        /* with den = 1 + D Ldb: rd = r den and drd = r' den^2 are polynomials in the law's values
         * (g = D pf / den, g' = (dD pf + D^2 SL - g dD Ldb) / den, and den - D Ldb = 1), so Newton's
         * step -r / r' = -rd den / drd takes one division; 1 / den, for g and g' only, runs beside it */
        const double pf = P + SL * F, den = 1.0 + D * Ldb;
        const double rd = (w - c0 - Gb * F) * den - Gdb * D * pf;
        const double drd = (1.0 - Gb * D) * den * den - Gdb * (dD * pf + D * D * SL * den);
        const double rs = rd * den;   /* the sign of r */
        const double iden = 1.0 / den;
        const double g = D * pf * iden;
        if (rs > 0.0) hi = w; else if (rs < 0.0) lo = w; else { *F_out = F; *g_out = g; *iters = it; return w; }
        const double step = drd > 0.0 ? -rd * den / drd : 0.0;
        const double dg = (dD * pf + D * SL * D - g * dD * Ldb) * iden;
        /* converged: the step is below tol, or the quadratic estimate of the error left after
         * it, |Gb dD/dw| step^2 / (2 r'), is (times den^2 on both sides): in the saturated zone as
         * in sq_solve; in the creep zone (mu'' known there too) with a margin of 4, and only if s
         * keeps its sign over the step (mu is C1, not C2, at s = 0) */
        const double sw = s0 + w * inv_v, sn = sw + step * inv_v;
        if (drd > 0.0 && (fabs(step) <= tol || ((sat || sw * sn > 0.0)
                                                && fabs(Gb * dD) * step * step * den * den
                                                   <= (sat ? 2.0 : 0.5) * drd * tol))) {
            *F_out = F + D * step;
            *g_out = g + dg * step;
            *iters = it;
            return w + step;
        }
        double wn = w + step;
        if (!(drd > 0.0) || !(wn > lo && wn < hi) || it > 30) wn = 0.5 * (lo + hi);   /* bisection (after 30
                                                         Newton steps: Newton may cycle where r is not monotonic) */
        if (hi - lo <= tol) {   /* the bracket has closed on a root (where r may not be monotonic) */
            *F_out = F + D * (wn - w);
            *g_out = g + dg * (wn - w);
            *iters = it;
            return wn;
        }
        w = wn;
    }
    *iters = -1;
    *F_out = NAN;
    *g_out = NAN;
    return NAN;
}

#endif
