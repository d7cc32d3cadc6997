/* The step loop of both schemes (equations in sq_step.h). */
#include "sq_normal.h"
#include "sq_step.h"

#include <math.h>

#include "sq_expm.h"
#include "sq_law.h"
#include "sq_rail_loop.h"
#include "sq_step_impl.h"

#include <stdlib.h>
#include <string.h>

double sq_dot(int n, const double *a, const double *b) { return sq_dot4(n, a, b); }

static int newmark_coefficients(int n, const double *m, const double *c, const double *k,
                                const double *phi, double h, double *coef, double *Ga, double *Gb)
{
    for (int i = 0; i < n; ++i) {
        if (!(m[i] > 0.0) || !(c[i] >= 0.0) || !(k[i] >= 0.0) || !isfinite(phi[i]) || !isfinite(m[i])
            || !isfinite(c[i]) || !isfinite(k[i]))
            return -1;
        double det = 1.0 + h * c[i] / (2 * m[i]) + h * h * k[i] / (4 * m[i]);
        double p11 = (1.0 + h * c[i] / (2 * m[i]) - h * h * k[i] / (4 * m[i])) / det;
        double p12 = h / det;
        double p21 = -(h * k[i] / m[i]) / det;
        double p22 = (1.0 - h * c[i] / (2 * m[i]) - h * h * k[i] / (4 * m[i])) / det;
        double b1 = h * h / (4 * m[i] * det);
        double b2 = h / (2 * m[i] * det);
        coef[0 * n + i] = p11;
        coef[1 * n + i] = p12;
        coef[2 * n + i] = p21;
        coef[3 * n + i] = p22;
        coef[4 * n + i] = b1 * phi[i];
        coef[5 * n + i] = b1 * phi[i];
        coef[6 * n + i] = b2 * phi[i];
        coef[7 * n + i] = b2 * phi[i];
        coef[8 * n + i] = phi[i] * p21;
        coef[9 * n + i] = phi[i] * p22;
        coef[10 * n + i] = c[i];
        coef[11 * n + i] = phi[i];
    }
    *Ga = sq_dot(n, coef + 6 * n, phi);
    *Gb = *Ga;
    return 0;
}

int sq_coefficients(int scheme, int n, const double *m, const double *c, const double *k,
                    const double *phi, double h, double *coef, double *Ga, double *Gb)
{
    if (n < 1 || !(h > 0.0) || !isfinite(h)) return -1;
    if (scheme == SQ_SCHEME_HERMITE) return sq_hermite_coefficients(n, m, c, k, phi, h, coef, Ga, Gb);
    for (size_t j = 12 * (size_t)n; j < SQ_COEF_ROWS * (size_t)n; ++j) coef[j] = 0.0;   /* the Hermite rows */
    if (scheme == SQ_SCHEME_NEWMARK) return newmark_coefficients(n, m, c, k, phi, h, coef, Ga, Gb);
    if (scheme == SQ_SCHEME_EXPONENTIAL) return sq_exponential_coefficients(n, m, c, k, phi, h, coef, Ga, Gb);
    return -1;
}

void sq_coefficients_at_phi(int scheme, int n, const double *unit, const double *phi, double *coef, double *Ga,
                            double *Gb)
{
    for (int r = 0; r < 4; ++r) memcpy(coef + r * n, unit + r * n, sizeof(double) * (size_t)n);
    for (int r = 4; r < 10; ++r)
        for (int i = 0; i < n; ++i) coef[r * n + i] = unit[r * n + i] * phi[i];
    memcpy(coef + 10 * n, unit + 10 * n, sizeof(double) * (size_t)n);
    memcpy(coef + 11 * n, phi, sizeof(double) * (size_t)n);
    for (int r = 12; r < SQ_COEF_ROWS; ++r)   /* the Hermite rows (0 for the other schemes) */
        for (int i = 0; i < n; ++i) coef[r * n + i] = unit[r * n + i] * phi[i];
    if (scheme == SQ_SCHEME_NEWMARK) {
        *Ga = sq_dot(n, coef + 6 * n, phi);
        *Gb = *Ga;
    } else {
        double ga = 0.0, gb = 0.0;
        for (int i = 0; i < n; ++i) {
            ga += coef[6 * n + i] * phi[i];
            gb += coef[7 * n + i] * phi[i];
        }
        *Ga = ga;
        *Gb = gb;
    }
}

void sq_loop_move_contact(sq_loop *L, double *coef, const double *unit, const double *phi, double s0, double inv_v,
                          double load, double f22)
{
    const int n = L->n;
    double mu;
    sq_coefficients_at_phi(L->scheme, n, unit, phi, coef, &L->Ga, &L->Gb);
    sq_loop_pack(L);
    const double w = sq_loop_contact_velocity(L, sq_dot(n, phi, L->V), s0, inv_v, load, f22);
    L->sc[SC_W] = w;
    L->sc[SC_WPREV] = w;
    L->sc[SC_U] = sq_dot(n, phi, L->Q);
    L->sc[SC_F] = sq_force_ci(w, s0, inv_v, load, f22, L->mu0, L->kappa, L->lam, &L->ci, &mu);
    L->sc[SC_HIST] = 0.0;   /* the force moved: the Hermite scheme recomputes its rate (sq_hermite.c) */
}

double sq_loop_contact_velocity(const sq_loop *L, double wheel_w, double s0, double inv_v, double load, double f22)
{
    const sq_rail_loop *r = L->rail;
    if (!r) return wheel_w;
    const double c0 = wheel_w + sq_rail_out(r);
    if (!(load > 0.0) || r->d == 0.0) return c0;
    double F;
    int it;
    return sq_solve(c0, r->d, c0, s0, inv_v, load, f22 / load, L->mu0, L->kappa, L->lam, &L->ci, &F, &it);
}

double sq_force(double w, double s0, double inv_v, double load, double f22, double mu0,
                double kappa, double lam, double *mu)
{
    return sq_force_ci(w, s0, inv_v, load, f22, mu0, kappa, lam, NULL, mu);
}

double sq_force_ci(double w, double s0, double inv_v, double load, double f22, double mu0,
                   double kappa, double lam, const sq_creep_in *ci, double *mu)
{
    if (!(load > 0.0)) { *mu = 0.0; return 0.0; }
    double dmu, d2mu;
    int sat;
    *mu = sq_law_d(s0 + w * inv_v, f22 / load, mu0, kappa, lam, ci, &dmu, &d2mu, &sat, 0);
    return -load * *mu;
}

/* The loop body, specialized at compile time for the two schemes (same_b: g0 = g1, newmark).
 * Exponential only (!same_b): Newton starts from the force extrapolation of sq_step.h (the
 * force history in Fp, Fpp), u = Phi Q is accumulated in the mode loop (lane order of sq_dot)
 * instead of a separate sq_dot per recorded step, and only when steps are recorded; the
 * scheme-consistent sums Wc, Dc (Newmark's exact balance, not the exponential map's) are not
 * accumulated (they stay 0). */
static inline __attribute__((always_inline)) long long
advance_body(const sq_loop *L, long long nsteps, double s0, double inv_v, double load, double f22,
             double fref, const int same_b)
{
    const int n = L->n;
    const double *coef = L->coef;
    const double *p11 = coef, *p12 = coef + n, *p21 = coef + 2 * n, *p22 = coef + 3 * n;
    const double *g0q = coef + 4 * n, *g1q = coef + 5 * n, *g0v = coef + 6 * n, *g1v = coef + 7 * n;
    const double *a21 = coef + 8 * n, *a22 = coef + 9 * n, *cc = coef + 10 * n, *phi = coef + 11 * n;
    double *Q = L->Q, *V = L->V, *sc = L->sc, *rec = L->rec, *recm = L->recm;
    const long long blk_len = L->blk_len;
    const long long rec_every = L->rec_every, rec_cap = L->rec_cap;
    const double Ga = L->Ga, Gb = L->Gb, h = L->h, mu0 = L->mu0, kappa = L->kappa, lam = L->lam;
    const sq_creep_in *ci = &L->ci;
    double w = sc[SC_W], F = sc[SC_F], wprev = sc[SC_WPREV], cv2 = sc[SC_CV2];
    double Wt = sc[SC_WT], Dt = sc[SC_DT], Wc = sc[SC_WC], Dc = sc[SC_DC];
    long long step = (long long)sc[SC_STEP], recidx = (long long)sc[SC_RECIDX];
    sq_ring_acc ra;
    sq_ring_load(&ra, L);
    double newton = sc[SC_NEWTON], maxit = sc[SC_MAXIT];
    double Fp = sc[SC_FPREV], Fpp = sc[SC_FPREV2];
    const int contact = load > 0.0;
    const double kf = contact ? f22 / load : 0.0;
    const double half_h = 0.5 * h;
    const int rec_u = !same_b && rec_every > 0 && rec != NULL;   /* u = Phi Q only when recorded */
    int status = SQ_OK;
    long long k;

    const sq_rail_loop *rail = L->rail;   /* the rail's states (sq_rail.h); NULL: rigid, this arithmetic alone */
    const double G = rail ? Gb + rail->s[SQR_GB] : Gb, Gar = rail ? rail->s[SQR_GA] : 0.0;
    double Hr = 0.0, Hlr, rout = 0.0;
    if (rail) { sq_rail_free(rail, &Hr, &Hlr); rout = sq_rail_out(rail); }
    /* the wheel's contact velocity Phi V (the power balance, the monitor and the record take it) */
    double ww = rail ? w - rail->d * F - rout : w;
    double H;
    {
        double l[4] = {0.0, 0.0, 0.0, 0.0};
        int i = 0;
        for (; i + 4 <= n; i += 4)
            for (int j = 0; j < 4; ++j) l[j] += a21[i + j] * Q[i + j] + a22[i + j] * V[i + j];
        for (; i < n; ++i) l[i & 3] += a21[i] * Q[i] + a22[i] * V[i];
        H = (l[0] + l[1]) + (l[2] + l[3]);
    }

    for (k = 0; k < nsteps; ++k) {
        double Fn, wn;
        double c0 = same_b ? H + Gb * F : H + Ga * F;
        if (rail) c0 += Hr + Gar * F;
        if (contact) {
            int it;
            const double guess = same_b ? 2.0 * w - wprev
                : c0 + G * (step >= 2 ? 3.0 * (F - Fp) + Fpp : step == 1 ? 2.0 * F - Fp : F);
            wn = sq_solve(c0, G, guess, s0, inv_v, load, kf, mu0, kappa, lam, ci, &Fn, &it);
            if (it < 0) { status = SQ_NOCONVERGE; break; }
            newton += it;
            if (it > maxit) maxit = it;
        } else {
            Fn = 0.0;
            wn = c0;
        }
        const double S = F + Fn;
        v4d lh = {0.0, 0.0, 0.0, 0.0}, lc = lh, ld = lh, lu = lh;
        const v4d Fv = {F, F, F, F}, Fnv = {Fn, Fn, Fn, Fn}, Sv = {S, S, S, S};
        int i = 0;
        for (; i + 4 <= n; i += 4) {
            const v4d q = load4(Q + i), v = load4(V + i);
            const v4d qn = same_b ? load4(p11 + i) * q + load4(p12 + i) * v + load4(g0q + i) * Sv
                                  : load4(p11 + i) * q + load4(p12 + i) * v + load4(g0q + i) * Fv + load4(g1q + i) * Fnv;
            const v4d vn = same_b ? load4(p21 + i) * q + load4(p22 + i) * v + load4(g0v + i) * Sv
                                  : load4(p21 + i) * q + load4(p22 + i) * v + load4(g0v + i) * Fv + load4(g1v + i) * Fnv;
            store4(Q + i, qn);
            store4(V + i, vn);
            if (rec_u) lu += load4(phi + i) * qn;
            lh += load4(a21 + i) * qn + load4(a22 + i) * vn;
            const v4d c4 = load4(cc + i);
            lc += c4 * vn * vn;
            if (same_b) {
                const v4d vs = v + vn;
                ld += c4 * vs * vs;
            }
        }
        for (; i < n; ++i) {   /* the same arithmetic in lane i & 3 */
            const double q = Q[i], v = V[i];
            const double qn = same_b ? p11[i] * q + p12[i] * v + g0q[i] * S
                                     : p11[i] * q + p12[i] * v + g0q[i] * F + g1q[i] * Fn;
            const double vn = same_b ? p21[i] * q + p22[i] * v + g0v[i] * S
                                     : p21[i] * q + p22[i] * v + g0v[i] * F + g1v[i] * Fn;
            Q[i] = qn;
            V[i] = vn;
            if (rec_u) lu[i & 3] += phi[i] * qn;
            lh[i & 3] += a21[i] * qn + a22[i] * vn;
            lc[i & 3] += cc[i] * vn * vn;
            if (same_b) {
                const double vs = v + vn;
                ld[i & 3] += cc[i] * vs * vs;
            }
        }
        const double Hn = (lh[0] + lh[1]) + (lh[2] + lh[3]);
        const double cv2n = (lc[0] + lc[1]) + (lc[2] + lc[3]);
        const double dsum = (ld[0] + ld[1]) + (ld[2] + ld[3]);
        double wwn = wn;
        if (rail) {
            sq_rail_step(rail, F, Fn, 0.0, 0.0, &Hr, &Hlr, &rout, 0);
            wwn = wn - rail->d * Fn - rout;
        }
        if (!isfinite(wn) || !isfinite(Hn) || !isfinite(cv2n) || !isfinite(wwn)) {
            status = SQ_NONFINITE;
            ++step;
            ++k;
            w = wn; F = Fn;
            break;
        }
        Wt += half_h * ((F - fref) * ww + (Fn - fref) * wwn);
        Dt += half_h * (cv2 + cv2n);
        if (same_b) {   /* newmark's consistent sums (not a balance of the exponential map) */
            Wc += h * 0.25 * (F + Fn - 2.0 * fref) * (ww + wwn);
            Dc += h * 0.25 * dsum;
        }
        if (!same_b) { Fpp = Fp; Fp = F; }
        wprev = w; w = wn; ww = wwn; F = Fn; cv2 = cv2n; H = Hn;
        ++step;
        if (blk_len > 0) sq_ring_push(&ra, ww);
        if (rec_every > 0 && step % rec_every == 0 && recidx < rec_cap) {
            rec[recidx] = same_b ? sq_dot(n, phi, Q) : (lu[0] + lu[1]) + (lu[2] + lu[3]);
            rec[rec_cap + recidx] = ww;
            rec[2 * rec_cap + recidx] = F;
            if (recm) for (int j = 0; j < n; ++j) recm[recidx * n + j] = V[j];
            ++recidx;
        }
    }
    sc[SC_U] = sq_dot(n, phi, Q);
    sc[SC_W] = w; sc[SC_F] = F; sc[SC_WPREV] = wprev; sc[SC_CV2] = cv2;
    sc[SC_WT] = Wt; sc[SC_DT] = Dt; sc[SC_WC] = Wc; sc[SC_DC] = Dc;
    sc[SC_STEP] = (double)step; sc[SC_RECIDX] = (double)recidx;
    sq_ring_store(&ra, sc);
    if (!same_b) { sc[SC_FPREV] = Fp; sc[SC_FPREV2] = Fpp; }
    sc[SC_STATUS] = (double)status; sc[SC_NEWTON] = newton; sc[SC_MAXIT] = maxit;
    if (status != SQ_OK) sc[SC_FAILSTEP] = (double)step;
    return k;
}

/* The SIMD code paths. The loop body is compiled twice: a portable clone (the vector extension
 * lowered to the target's baseline: SSE2 on x86-64, NEON on aarch64, scalar elsewhere) and, on
 * x86-64 with GCC (Linux and mingw-w64), an AVX2 clone (target("avx2") only: no FMA
 * instructions, and -ffp-contract=off keeps the compiler from contracting a*b+c). Each lane does
 * the same operations in the same order in both clones and the sums are reduced in the fixed
 * order (l0 + l1) + (l2 + l3), so the two paths give bit-identical results. The path is chosen
 * at set-up (sq_simd_choice): the AVX2 clone where the CPU has AVX2 (__builtin_cpu_supports),
 * unless the environment variable SQUEAL_SIMD=portable forces the portable one. */

int sq_simd_choice(void)
{
    const char *env = getenv("SQUEAL_SIMD");
    if (env && strcmp(env, "portable") == 0) return SQ_SIMD_PORTABLE;
#if SQ_HAVE_AVX2_PATH
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx2")) return SQ_SIMD_AVX2;
#endif
    return SQ_SIMD_PORTABLE;
}

const char *sq_simd_name(int simd) { return simd == SQ_SIMD_AVX2 ? "avx2" : "portable"; }

static long long advance_newmark(const sq_loop *L, long long nsteps, double s0, double inv_v, double load,
                                 double f22, double fref)
{
    return advance_body(L, nsteps, s0, inv_v, load, f22, fref, 1);
}

static long long advance_exponential(const sq_loop *L, long long nsteps, double s0, double inv_v, double load,
                                     double f22, double fref)
{
    return advance_body(L, nsteps, s0, inv_v, load, f22, fref, 0);
}

#if SQ_HAVE_AVX2_PATH
SQ_AVX2 static long long advance_newmark_avx2(const sq_loop *L, long long nsteps, double s0, double inv_v,
                                              double load, double f22, double fref)
{
    return advance_body(L, nsteps, s0, inv_v, load, f22, fref, 1);
}

SQ_AVX2 static long long advance_exponential_avx2(const sq_loop *L, long long nsteps, double s0, double inv_v,
                                                  double load, double f22, double fref)
{
    return advance_body(L, nsteps, s0, inv_v, load, f22, fref, 0);
}
#endif

long long sq_advance(const sq_loop *L, long long nsteps, double s0, double inv_v, double load,
                     double f22, double fref)
{
    if (L->normal) return sq_advance_normal(L, nsteps, s0, inv_v, load, f22, fref);   /* the coupled contact */
    if (L->scheme == SQ_SCHEME_HERMITE && !L->pk) {
        L->sc[SC_STATUS] = (double)SQ_NOPACK;
        L->sc[SC_FAILSTEP] = L->sc[SC_STEP];
        return 0;
    }
#if SQ_HAVE_AVX2_PATH
    if (L->simd == SQ_SIMD_AVX2) {
        if (L->scheme == SQ_SCHEME_NEWMARK) return advance_newmark_avx2(L, nsteps, s0, inv_v, load, f22, fref);
        if (L->scheme == SQ_SCHEME_HERMITE) return sq_advance_hermite_avx2(L, nsteps, s0, inv_v, load, f22, fref);
        return advance_exponential_avx2(L, nsteps, s0, inv_v, load, f22, fref);
    }
#endif
    if (L->scheme == SQ_SCHEME_NEWMARK) return advance_newmark(L, nsteps, s0, inv_v, load, f22, fref);
    if (L->scheme == SQ_SCHEME_HERMITE) return sq_advance_hermite(L, nsteps, s0, inv_v, load, f22, fref);
    return advance_exponential(L, nsteps, s0, inv_v, load, f22, fref);
}
