/* Private to the coupled contact's step loops (sq_normal.c: the set-up, newmark and exponential;
 * sq_normal_hermite.c: the Hermite hold): Hertz's force, the law at the varying load and the mode loops in
 * the core's four lanes. The equations are in sq_normal.h. Not part of the core's interface. */
#ifndef SQ_NORMAL_IMPL_H
#define SQ_NORMAL_IMPL_H
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "sq_detmath.h"
#include "sq_law.h"
#include "sq_normal.h"
#include "sq_step_impl.h"

/* N(e) and dN/de */
static inline double hertz(const sq_normal_loop *N, double e, double *dn)
{
    const double d = N->delta0 + e;
    if (!(d > 0.0)) { *dn = 0.0; return 0.0; }
    const double sd = sqrt(d);
    *dn = 1.5 * N->c_h * sd;
    return N->c_h * d * sd;
}

/* The law at the load nl: f22 and f11 follow N^(2/3), so kf = f22/N and ax = (f11/N) xi scale by
 * (N/N0)^(-1/3); f23 follows N, so by does not change (sq_contact.h, sq_creep.h). */
typedef struct { double s0, inv_v, kf0, load, mu0, kappa, lam; const sq_creep_in *ci; } law_t;

/* the law at the load nl whose (nl / N0)^(-1/3) is r */
static inline double force_r(const law_t *a, double w, double nl, double r, double *dfdw)
{
    sq_creep_in c = *a->ci;
    c.ax *= r;
    double dmu, d2mu;
    int sat;
    const double mu = sq_law_d(a->s0 + w * a->inv_v, a->kf0 * r, a->mu0, a->kappa, a->lam, &c, &dmu, &d2mu, &sat, 0);
    *dfdw = -nl * dmu * a->inv_v;
    return -nl * mu;
}

/* x^(-1/3) for x > 0 finite, by Newton's iteration y <- y (4 - x y^3) / 3 (additions and products only: the same
 * bits on every platform). Near 1, x in [0.75, 1.33] (a load ratio: the common case), from the cubic Taylor seed
 * 1 - d/3 + 2 d^2/9 - 14 d^3/81 (d = x - 1, within 1.7e-3) in three iterations (1.7e-3 -> 6e-6 -> 7e-11 ->
 * round-off: within 4.5e-16 of the exact value over that range, half the latency of the general path). Else
 * x = m 2^(3q) with m in [1, 8) (from the bits, exact as frexp's; a subnormal x by frexp), the seed
 * 1 - (m - 1) / 14 for m^(-1/3) in (1/2, 1] (within 25 %), seven iterations (0.25 -> 1e-21 in six). The coupled
 * step takes one per law evaluation. */
static inline double inv_cbrt(double x)
{
    if (x >= 0.75 && x <= 1.33) {
        const double d = x - 1.0;
        double y = 1.0 + d * (-1.0 / 3.0 + d * (2.0 / 9.0 + d * (-14.0 / 81.0)));
        for (int i = 0; i < 3; ++i) y = y * (4.0 - x * y * y * y) * (1.0 / 3.0);
        return y;
    }
    uint64_t b;
    memcpy(&b, &x, sizeof b);
    const int E = (int)((b >> 52) & 0x7ff);
    int k;
    double m;
    if (E == 0 || E == 0x7ff) { m = frexp(x, &k) * 2.0; k -= 1; }
    else {
        const uint64_t mb = (b & 0x000fffffffffffffull) | ((uint64_t)1023 << 52);   /* x = m 2^k, m in [1, 2) */
        memcpy(&m, &mb, sizeof m);
        k = E - 1023;
    }
    int q = k >= 0 ? k / 3 : -((-k + 2) / 3), rem = k - 3 * q;   /* k = 3 q + rem, rem in {0, 1, 2} */
    m *= rem == 0 ? 1.0 : rem == 1 ? 2.0 : 4.0;
    double y = 1.0 - (m - 1.0) * (1.0 / 14.0);
    for (int i = 0; i < 7; ++i) y = y * (4.0 - m * y * y * y) * (1.0 / 3.0);
    if (q < -1000 || q > 1000) return ldexp(y, -q);
    const uint64_t sb = (uint64_t)(1023 - q) << 52;   /* 2^-q, a normal double: y 2^-q exact */
    double s;
    memcpy(&s, &sb, sizeof s);
    return y * s;
}

static inline double force_at(const law_t *a, double w, double nl, double *dfdw)
{
    if (!(nl > 0.0)) { *dfdw = 0.0; return 0.0; }
    return force_r(a, w, nl, nl == a->load ? 1.0 : inv_cbrt(nl / a->load), dfdw);
}

/* F and dF/dN at nl: for the lateral law in closed form; for the combined law a forward difference of
 * relative step 1e-5, (1 + 1e-5)^(-1/3) a constant (one cube root).
 * Its truncation (~1e-5 of dF/dN) is smooth in (w, e); its round-off (~1e-11) is below what the Hermite
 * solve resolves (a step of 1e-7 left a round-off floor of 1e-9 in dF/dN, and the solve cycled on it). */
static inline double force_dn(const law_t *a, double w, double nl, double *dfdw, double *dfdn)
{
    if (!(nl > 0.0)) { *dfdw = 0.0; *dfdn = 0.0; return 0.0; }
    if (!a->ci->on) {   /* the lateral law: dF/dN = -mu + (kf dmu/dkf) / 3 in closed form (kf ~ N^(-1/3)) */
        const double r = nl == a->load ? 1.0 : inv_cbrt(nl / a->load);
        double dmu, dk;
        const double mu = sq_friction_kf(a->s0 + w * a->inv_v, a->kf0 * r, a->mu0, a->kappa, a->lam, &dmu, &dk);
        *dfdw = -nl * dmu * a->inv_v;
        *dfdn = -mu + dk * (1.0 / 3.0);
        return -nl * mu;
    }
    static const double R5 = 0.9999966666777777;   /* (1 + 1e-5)^(-1/3) */
    const double r = nl == a->load ? 1.0 : inv_cbrt(nl / a->load), n2 = nl * (1.0 + 1e-5);
    double d;
    const double F = force_r(a, w, nl, r, dfdw);
    *dfdn = (force_r(a, w, n2, r * R5, &d) - F) / (n2 - nl);
    return F;
}

/* -- the mode loops, in the loops' four lanes (sq_step_impl.h: the same bits in the portable and AVX2 paths) -- */

static inline double red4(v4d l) { return (l[0] + l[1]) + (l[2] + l[3]); }

/* The free part of a step: Q, V <- E x + g0 f0 (+ d0 fd0, the Hermite hold), f0 = phi_t F + phi_n P; out: w_f,
 * phi_n Q_f, and with the Hermite hold de_f/dt and dw_f/dt (sq_normal.h). */
static inline __attribute__((always_inline)) void
free_lanes(int n, const double *u, const double *pt, const double *pn, double F, double P, double Fd, double Pd,
           double *Q, double *V, double out[4], const int herm)
{
    const double *p11 = u, *p12 = u + n, *p21 = u + 2 * n, *p22 = u + 3 * n, *g0q = u + 4 * n, *g0v = u + 6 * n;
    const double *d0q = u + 12 * n, *d0v = u + 14 * n, *km = u + 18 * n, *cm = u + 19 * n;
    const v4d Fv = {F, F, F, F}, Pv = {P, P, P, P}, Fdv = {Fd, Fd, Fd, Fd}, Pdv = {Pd, Pd, Pd, Pd};
    v4d lw = {0.0, 0.0, 0.0, 0.0}, le = lw, led = lw, lwd = lw;
    int i = 0;
    for (; i + 4 <= n; i += 4) {
        const v4d t = load4(pt + i), nn = load4(pn + i), q = load4(Q + i), v = load4(V + i);
        const v4d f0 = t * Fv + nn * Pv;
        v4d qf = load4(p11 + i) * q + load4(p12 + i) * v + load4(g0q + i) * f0;
        v4d vf = load4(p21 + i) * q + load4(p22 + i) * v + load4(g0v + i) * f0;
        if (herm) {
            const v4d fd0 = t * Fdv + nn * Pdv;
            qf += load4(d0q + i) * fd0;
            vf += load4(d0v + i) * fd0;
        }
        store4(Q + i, qf);
        store4(V + i, vf);
        lw += t * vf;
        le += nn * qf;
        if (herm) {
            led += nn * vf;
            lwd += t * (load4(cm + i) * vf + load4(km + i) * qf);
        }
    }
    for (; i < n; ++i) {   /* the same arithmetic in lane i & 3 */
        const double t = pt[i], nn = pn[i], q = Q[i], v = V[i];
        const double f0 = t * F + nn * P;
        double qf = p11[i] * q + p12[i] * v + g0q[i] * f0;
        double vf = p21[i] * q + p22[i] * v + g0v[i] * f0;
        if (herm) {
            const double fd0 = t * Fd + nn * Pd;
            qf += d0q[i] * fd0;
            vf += d0v[i] * fd0;
        }
        Q[i] = qf;
        V[i] = vf;
        lw[i & 3] += t * vf;
        le[i & 3] += nn * qf;
        if (herm) {
            led[i & 3] += nn * vf;
            lwd[i & 3] += t * (cm[i] * vf + km[i] * qf);
        }
    }
    out[0] = red4(lw); out[1] = red4(le);
    out[2] = herm ? red4(led) : 0.0; out[3] = herm ? -red4(lwd) : 0.0;
}

/* The end forces' part: Q, V += g1 f1 (+ d1 fd1); out: sum c V^2, phi_n V, phi_t Q, phi_n Q. */
static inline __attribute__((always_inline)) void
end_lanes(int n, const double *u, const double *cc, const double *pt, const double *pn, double F, double P, double Fd,
          double Pd, double *Q, double *V, double out[4], const int herm)
{
    const double *g1q = u + 5 * n, *g1v = u + 7 * n, *d1q = u + 13 * n, *d1v = u + 15 * n;
    const v4d Fv = {F, F, F, F}, Pv = {P, P, P, P}, Fdv = {Fd, Fd, Fd, Fd}, Pdv = {Pd, Pd, Pd, Pd};
    v4d lc = {0.0, 0.0, 0.0, 0.0}, lvn = lc, lu = lc, leq = lc;
    int i = 0;
    for (; i + 4 <= n; i += 4) {
        const v4d t = load4(pt + i), nn = load4(pn + i);
        const v4d f1 = t * Fv + nn * Pv;
        v4d q = load4(Q + i) + load4(g1q + i) * f1, v = load4(V + i) + load4(g1v + i) * f1;
        if (herm) {
            const v4d fd1 = t * Fdv + nn * Pdv;
            q += load4(d1q + i) * fd1;
            v += load4(d1v + i) * fd1;
        }
        store4(Q + i, q);
        store4(V + i, v);
        lc += load4(cc + i) * v * v;
        lvn += nn * v;
        lu += t * q;
        leq += nn * q;
    }
    for (; i < n; ++i) {
        const double t = pt[i], nn = pn[i];
        const double f1 = t * F + nn * P;
        double q = Q[i] + g1q[i] * f1, v = V[i] + g1v[i] * f1;
        if (herm) {
            const double fd1 = t * Fd + nn * Pd;
            q += d1q[i] * fd1;
            v += d1v[i] * fd1;
        }
        Q[i] = q;
        V[i] = v;
        lc[i & 3] += cc[i] * v * v;
        lvn[i & 3] += nn * v;
        lu[i & 3] += t * q;
        leq[i & 3] += nn * q;
    }
    out[0] = red4(lc); out[1] = red4(lvn); out[2] = red4(lu); out[3] = red4(leq);
}

/* -- the rail under the contact (sq_normal.h, "On a rail"): plain loops over its blocks -- */

#define NR_(row) (R->coef[(size_t)(row) * (size_t)R->nr + (size_t)j])

/* sum_j ow . x_j and oe . x_j of the blocks' states now */
static inline void rail_out(const sq_nrail_loop *R, double *w, double *e)
{
    double sw = 0.0, se = 0.0;
    for (int j = 0; j < R->nr; ++j) {
        sw += NR_(16) * R->q[j] + NR_(17) * R->v[j];
        se += NR_(18) * R->q[j] + NR_(19) * R->v[j];
    }
    *w = sw; *e = se;
}

/* The free part of the blocks' step: x <- E x + g0 f0 (+ d0 fd0), f0 = gt F + gn P; out += their w, e (and, with
 * the Hermite hold, their free de/dt and dw/dt: the blocks' own equations without the end force). */
static inline void rail_free(const sq_nrail_loop *R, double F, double P, double Fd, double Pd, double out[4],
                             const int herm)
{
    double sw = 0.0, se = 0.0, sed = 0.0, swd = 0.0;
    for (int j = 0; j < R->nr; ++j) {
        const double f0 = NR_(14) * F + NR_(15) * P, q = R->q[j], v = R->v[j];
        double qf = NR_(0) * q + NR_(1) * v + NR_(4) * f0, vf = NR_(2) * q + NR_(3) * v + NR_(6) * f0;
        if (herm) {
            const double fd0 = NR_(14) * Fd + NR_(15) * Pd;
            qf += NR_(8) * fd0;
            vf += NR_(10) * fd0;
        }
        R->q[j] = qf; R->v[j] = vf;
        sw += NR_(16) * qf + NR_(17) * vf;
        se += NR_(18) * qf + NR_(19) * vf;
        if (herm) {
            const double acc = -NR_(12) * vf - NR_(13) * qf;
            sed += NR_(18) * vf + NR_(19) * acc;
            swd += NR_(16) * vf + NR_(17) * acc;
        }
    }
    out[0] += sw; out[1] += se;
    if (herm) { out[2] += sed; out[3] += swd; }
}

/* The end forces' part: x += g1 f1 (+ d1 fd1); *w, *e the blocks' ow . x, oe . x of the end state. */
static inline void rail_end(const sq_nrail_loop *R, double F, double P, double Fd, double Pd, double *w, double *e,
                            const int herm)
{
    double sw = 0.0, se = 0.0;
    for (int j = 0; j < R->nr; ++j) {
        const double f1 = NR_(14) * F + NR_(15) * P;
        double q = R->q[j] + NR_(5) * f1, v = R->v[j] + NR_(7) * f1;
        if (herm) {
            const double fd1 = NR_(14) * Fd + NR_(15) * Pd;
            q += NR_(9) * fd1;
            v += NR_(11) * fd1;
        }
        R->q[j] = q; R->v[j] = v;
        sw += NR_(16) * q + NR_(17) * v;
        se += NR_(18) * q + NR_(19) * v;
    }
    *w = sw; *e = se;
}

/* The blocks' de/dt and dw/dt at the state now under the forces F, P (f = gt F + gn P): their equations */
static inline void rail_rates(const sq_nrail_loop *R, double F, double P, double *ed, double *wd)
{
    double sed = 0.0, swd = 0.0;
    for (int j = 0; j < R->nr; ++j) {
        const double q = R->q[j], v = R->v[j];
        const double acc = NR_(14) * F + NR_(15) * P - NR_(12) * v - NR_(13) * q;
        sed += NR_(18) * v + NR_(19) * acc;
        swd += NR_(16) * v + NR_(17) * acc;
    }
    *ed = sed; *wd = swd;
}

#undef NR_

/* phi_t V of the relative w, the blocks' ow . x (rw) and the forces: w - rw - ftt F - ftn P (the one formula of the
 * loops' end state and of the state now, so that both give the same bits) */
static inline double wheel_of(const sq_nrail_loop *R, double w, double rw, double F, double P)
{
    return w - rw - R->ftt * F - R->ftn * P;
}

/* phi_t V of the state now (sq_normal_wheel_velocity's, inline for both loop files): w on the rigid rail */
static inline double wheel_velocity(const sq_normal_loop *N, double w, double F, double P)
{
    if (!N->rail) return w;
    double rw, re;
    rail_out(N->rail, &rw, &re);
    return wheel_of(N->rail, w, rw, F, P);
}

/* One recorded step (every rec_every steps while the buffers last): u = phi_t Q, w, F, and with recn the
 * normal load and approach of the state, as sq_normal_load (the FMU's output) has them. */
static inline void normal_record(const sq_loop *L, const sq_normal_loop *N, long long step, long long *recidx,
                                 double un, double w, double F, double eq, int contact)
{
    const long long cap = L->rec_cap, i = *recidx;
    if (!(L->rec_every > 0 && step % L->rec_every == 0 && i < cap && L->rec)) return;
    L->rec[i] = un;
    L->rec[cap + i] = w;
    L->rec[2 * cap + i] = F;
    if (L->recn) {
        double dn;
        L->recn[i] = contact ? hertz(N, eq - N->u_st, &dn) : 0.0;
        L->recn[cap + i] = eq - N->u_st;
    }
    if (L->recm) for (int j = 0; j < L->n; ++j) L->recm[i * L->n + j] = L->V[j];
    *recidx = i + 1;
}

/* The Hermite hold's loop (sq_normal_hermite.c), its code path chosen by L->simd. */
long long sq_normal_advance_hermite_(const sq_loop *L, long long nsteps, double s0, double inv_v, double load,
                                     double f22, double fref);

#endif
