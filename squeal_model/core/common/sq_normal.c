/* The coupled contact's step loop: the equations are in sq_normal.h. */
#include "sq_normal.h"

#include <math.h>

#include "sq_detmath.h"
#include "sq_law.h"
#include "sq_step_impl.h"

int sq_normal_setup(sq_normal_loop *N, int n, int scheme, const double *unit, const double *m, const double *c,
                    const double *k, const double *phi_t, const double *phi_n, double n0, double delta0, double u_st)
{
    if (n <= 0 || !(n0 > 0.0) || !(delta0 > 0.0) || !isfinite(n0) || !isfinite(delta0) || !isfinite(u_st)) return -1;
    const int hermite = scheme == SQ_SCHEME_HERMITE;
    if (hermite && (!m || !c || !k)) return -1;
    const double *g1q = unit + 5 * n, *g1v = unit + 7 * n, *d1q = unit + 13 * n, *d1v = unit + 15 * n;
    double att = 0.0, atn = 0.0, bnt = 0.0, bnn = 0.0;
    double A[4] = {0, 0, 0, 0}, B[4] = {0, 0, 0, 0}, C[4] = {0, 0, 0, 0}, D[4] = {0, 0, 0, 0};
    for (int i = 0; i < n; ++i) {
        if (!isfinite(phi_t[i]) || !isfinite(phi_n[i])) return -1;
        const double t = phi_t[i], nn = phi_n[i];
        N->pt[i] = t;
        N->pn[i] = nn;
        att += t * t * g1v[i];
        atn += t * nn * g1v[i];
        bnt += nn * t * g1q[i];
        bnn += nn * nn * g1q[i];
        if (hermite) {   /* per end unknown j = F', P', Fd', Pd': its direction and its weights */
            for (int j = 0; j < 4; ++j) {
                const double dir = (j & 1) ? nn : t;
                const double wq = j < 2 ? g1q[i] : d1q[i], wv = j < 2 ? g1v[i] : d1v[i];
                A[j] += t * dir * wv;
                B[j] += nn * dir * wq;
                C[j] += nn * dir * wv;
                D[j] += t / m[i] * ((j < 2 ? dir : 0.0) - c[i] * dir * wv - k[i] * dir * wq);
            }
        }
    }
    N->n = n;
    N->unit = unit;
    N->n0 = n0;
    N->delta0 = delta0;
    N->c_h = n0 / (delta0 * sqrt(delta0));
    N->u_st = u_st;
    N->Att = att; N->Atn = atn; N->Bnt = bnt; N->Bnn = bnn;
    N->hermite = hermite;
    N->m = m; N->c = c; N->k = k;
    double sum = att + atn + bnt + bnn;
    for (int j = 0; j < 4; ++j) { N->A[j] = A[j]; N->B[j] = B[j]; N->C[j] = C[j]; N->D[j] = D[j]; sum += A[j] + B[j] + C[j] + D[j]; }
    return isfinite(sum) ? 0 : -1;
}

/* N(e) and dN/de */
static inline double hertz(const sq_normal_loop *N, double e, double *dn)
{
    const double d = N->delta0 + e;
    if (!(d > 0.0)) { *dn = 0.0; return 0.0; }
    const double sd = sqrt(d);
    *dn = 1.5 * N->c_h * sd;
    return N->c_h * d * sd;
}

double sq_normal_load(const sq_normal_loop *N, const double *Q)
{
    double dn;   /* phi_n Q in the loops' four lanes: the bits of the step's record */
    return hertz(N, sq_dot4(N->n, N->pn, Q) - N->u_st, &dn);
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

/* x^(-1/3) for x > 0 finite, by Newton's iteration y <- y (4 - x y^3) / 3 from a seed within 25 %: x = m 2^(3q)
 * with m in [1, 8) (frexp, ldexp: exact), the seed 1 - (m - 1) / 14 for m^(-1/3) in (1/2, 1]; seven
 * iterations reach round-off (0.25 -> 1e-21 in six). Additions and products only (the same bits on every
 * platform), a fifth of sq_cbrt's cost: the coupled step takes one per law evaluation. */
static inline double inv_cbrt(double x)
{
    int k;
    double m = frexp(x, &k) * 2.0;   /* x = m 2^(k - 1), m in [1, 2) */
    k -= 1;
    int q = k >= 0 ? k / 3 : -((-k + 2) / 3), rem = k - 3 * q;   /* k = 3 q + rem, rem in {0, 1, 2} */
    m = ldexp(m, rem);
    double y = 1.0 - (m - 1.0) * (1.0 / 14.0);
    for (int i = 0; i < 7; ++i) y = y * (4.0 - m * y * y * y) * (1.0 / 3.0);
    return ldexp(y, -q);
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

double sq_normal_force(const sq_loop *L, double w, double nl, double s0, double inv_v, double load, double f22)
{
    if (!(load > 0.0)) return 0.0;
    const law_t law = {s0, inv_v, f22 / load, load, L->mu0, L->kappa, L->lam, &L->ci};
    double d;
    return force_at(&law, w, nl, &d);
}

typedef struct { double F, P, nl, dFdw, dFde, dPde; } eval_t;

static inline void evaluate(const sq_normal_loop *N, const law_t *a, double w, double e, eval_t *o)
{
    double dn;
    o->nl = hertz(N, e, &dn);
    o->P = -(o->nl - N->n0);
    o->dPde = -dn;
    double fn;
    o->F = force_dn(a, w, o->nl, &o->dFdw, &fn);
    o->dFde = o->nl > 0.0 && dn > 0.0 ? fn * dn : 0.0;
}

/* Solve the step's two equations (sq_normal.h) from the guess (w, e); 0, or -1 (no convergence). */
static int solve(const sq_normal_loop *N, const law_t *a, double wf, double ef, double *w_io, double *e_io,
                 eval_t *o, int *iters)
{
    const double sw = fabs(wf) + fabs(N->Att) * N->n0 * a->mu0 + fabs(N->Atn) * N->n0 + 1e-300;
    const double se = fabs(ef) + N->delta0;
    const double tw = 1e-14 * sw, te = 1e-14 * se;
    double w = *w_io, e = *e_io;
    evaluate(N, a, w, e, o);
    double r1 = w - wf - N->Att * o->F - N->Atn * o->P, r2 = e - ef - N->Bnt * o->F - N->Bnn * o->P;
    double rho = (r1 / sw) * (r1 / sw) + (r2 / se) * (r2 / se);
    for (int it = 1; it <= 80; ++it) {
        const double j11 = 1.0 - N->Att * o->dFdw, j12 = -N->Att * o->dFde - N->Atn * o->dPde;
        const double j21 = -N->Bnt * o->dFdw, j22 = 1.0 - N->Bnt * o->dFde - N->Bnn * o->dPde;
        const double det = j11 * j22 - j12 * j21;
        if (!(det != 0.0) || !isfinite(det)) return -1;
        const double dw = (-r1 * j22 + r2 * j12) / det, de = (-r2 * j11 + r1 * j21) / det;
        double t = 1.0, w1, e1, q1, q2, rho1;
        for (;;) {   /* backtracking: the full step unless it raises the scaled residual */
            w1 = w + t * dw; e1 = e + t * de;
            evaluate(N, a, w1, e1, o);
            q1 = w1 - wf - N->Att * o->F - N->Atn * o->P;
            q2 = e1 - ef - N->Bnt * o->F - N->Bnn * o->P;
            rho1 = (q1 / sw) * (q1 / sw) + (q2 / se) * (q2 / se);
            if (rho1 <= (1.0 - 1e-4 * t) * rho || t < 1e-6 || rho1 == 0.0) break;
            t *= 0.5;
        }
        w = w1; e = e1; r1 = q1; r2 = q2; rho = rho1;
        if ((fabs(t * dw) <= tw && fabs(t * de) <= te) || (fabs(r1) <= tw && fabs(r2) <= te)) {
            *w_io = w; *e_io = e; *iters = it;
            return isfinite(w) && isfinite(e) ? 0 : -1;
        }
    }
    return -1;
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

/* -- the Hermite hold (sq_normal.h, "The Hermite hold") ----------------------------------------------- */

/* The free parts of a Hermite step: w_f, e_f, de_f/dt, dw_f/dt of the free state (sq_normal.h) */
typedef struct { double wf, ef, edf, wdf; } hfree_t;
/* The closure at (w', e'): the end forces, their rates and the residual */
typedef struct { double F, P, Fd, Pd, nl, r1, r2; } hclose_t;

/* The end rates at (w', e') with the end forces of the law: the 2 x 2 linear system of the rates
 * (Fd' = F_w dw'/dt + F_N N_e de'/dt, Pd' = -N_e de'/dt, both rates linear in the end unknowns) and the
 * residuals of w' and e'; -1 where the rates' system is singular. */
static int hclose(const sq_normal_loop *N, const law_t *a, const hfree_t *f, double w, double e, hclose_t *o)
{
    double ne;
    const double nl = hertz(N, e, &ne);
    double Fw = 0.0, FN = 0.0;
    const double F = force_dn(a, w, nl, &Fw, &FN);
    const double P = -(nl - N->n0), G = FN * ne;
    const double *A = N->A, *B = N->B, *C = N->C, *D = N->D;
    const double wd0 = f->wdf + D[0] * F + D[1] * P, ed0 = f->edf + C[0] * F + C[1] * P;
    const double a11 = 1.0 - Fw * D[2] - G * C[2], a12 = -Fw * D[3] - G * C[3];
    const double a21 = ne * C[2], a22 = 1.0 + ne * C[3];
    const double b1 = Fw * wd0 + G * ed0, b2 = -ne * ed0;
    const double det = a11 * a22 - a12 * a21;
    if (!(det != 0.0) || !isfinite(det)) return -1;
    o->Fd = (b1 * a22 - a12 * b2) / det;
    o->Pd = (a11 * b2 - a21 * b1) / det;
    o->F = F; o->P = P; o->nl = nl;
    o->r1 = w - f->wf - (A[0] * F + A[1] * P + A[2] * o->Fd + A[3] * o->Pd);
    o->r2 = e - f->ef - (B[0] * F + B[1] * P + B[2] * o->Fd + B[3] * o->Pd);
    return 0;
}

/* The inverse of the forward-difference Jacobian of the residuals at (w, e) (o: the closure there) into Ji;
 * -1 where it is singular. */
static int hjacobian(const sq_normal_loop *N, const law_t *a, const hfree_t *f, double w, double e, double sw,
                     double se, const hclose_t *o, double Ji[4])
{
    hclose_t p, q;
    const double hw = 1e-7 * sw, he = 1e-7 * se;
    if (hclose(N, a, f, w + hw, e, &p) || hclose(N, a, f, w, e + he, &q)) return -1;
    const double j11 = (p.r1 - o->r1) / hw, j21 = (p.r2 - o->r2) / hw;
    const double j12 = (q.r1 - o->r1) / he, j22 = (q.r2 - o->r2) / he;
    const double det = j11 * j22 - j12 * j21;
    if (!(det != 0.0) || !isfinite(det)) return -1;
    Ji[0] = j22 / det; Ji[1] = -j12 / det; Ji[2] = -j21 / det; Ji[3] = j11 / det;
    return 0;
}

/* Newton on (w', e') (the chord method): the inverse Jacobian Ji is a forward difference, kept from step to
 * step while it converges (*have_J: the residual at least quartered per iteration) and taken afresh where it
 * does not; with a fresh one a step that does not lower the residual is cut back (backtracking). Converged
 * when a correction is below the tolerance (1e-13 of the residuals' scales: every term of w' and e'), or,
 * with a fresh Jacobian, when a correction within 1e3 tolerances cannot lower the residual: its round-off
 * floor (the rates hold a difference in N). The root is the same whatever the Jacobian; 0, or -1. */
static int hsolve(const sq_normal_loop *N, const law_t *a, const hfree_t *f, double *w_io, double *e_io,
                  hclose_t *o, int *iters, double Ji[4], int *have_J)
{
    double w = *w_io, e = *e_io;
    if (hclose(N, a, f, w, e, o)) return -1;
    const double sw = fabs(f->wf) + fabs(N->A[0]) * N->n0 * a->mu0 + fabs(N->A[1]) * N->n0 + fabs(N->A[2] * o->Fd)
                      + fabs(N->A[3] * o->Pd) + 1e-300;
    const double se = fabs(f->ef) + N->delta0 + fabs(N->B[2] * o->Fd) + fabs(N->B[3] * o->Pd);
    const double tw = 1e-13 * sw, te = 1e-13 * se;
    double rho = (o->r1 / sw) * (o->r1 / sw) + (o->r2 / se) * (o->r2 / se);
    int evals = 1;
    for (int it = 1; it <= 60; ++it) {
        int fresh = 0;
        if (!*have_J) {
            if (hjacobian(N, a, f, w, e, sw, se, o, Ji)) return -1;
            *have_J = 1; fresh = 1; evals += 2;
        }
        const double dw = -(Ji[0] * o->r1 + Ji[1] * o->r2), de = -(Ji[2] * o->r1 + Ji[3] * o->r2);
        const int small = fabs(dw) <= tw && fabs(de) <= te;
        if (small && it > 1) {   /* the point is within the tolerance of the root: it and its closure are taken */
            *w_io = w; *e_io = e; *iters = evals;
            return isfinite(w) && isfinite(e) ? 0 : -1;
        }
        hclose_t c;
        if (hclose(N, a, f, w + dw, e + de, &c)) return -1;
        ++evals;
        double rho1 = (c.r1 / sw) * (c.r1 / sw) + (c.r2 / se) * (c.r2 / se);
        if (small || rho1 < rho) {   /* a step that lowers the residual: taken, and Broyden's update of Ji */
            const double y1 = c.r1 - o->r1, y2 = c.r2 - o->r2;
            const double jy1 = Ji[0] * y1 + Ji[1] * y2, jy2 = Ji[2] * y1 + Ji[3] * y2;
            const double den = dw * jy1 + de * jy2;
            if (den != 0.0 && isfinite(den)) {   /* Ji += (s - Ji y) s^T Ji / (s^T Ji y), s = (dw, de) */
                const double u1 = (dw - jy1) / den, u2 = (de - jy2) / den;
                const double v1 = dw * Ji[0] + de * Ji[2], v2 = dw * Ji[1] + de * Ji[3];
                Ji[0] += u1 * v1; Ji[1] += u1 * v2; Ji[2] += u2 * v1; Ji[3] += u2 * v2;
            }
            w += dw; e += de; *o = c; rho = rho1;
            if (small) { *w_io = w; *e_io = e; *iters = evals; return isfinite(w) && isfinite(e) ? 0 : -1; }
            continue;
        }
        if (!fresh) {   /* the kept Jacobian does not lower the residual: afresh */
            *have_J = 0;
            continue;
        }
        if (fabs(dw) <= 1e3 * tw && fabs(de) <= 1e3 * te && !(rho1 < rho)) {   /* the round-off floor */
            *w_io = w; *e_io = e; *iters = evals;
            return 0;
        }
        double t = 1.0;   /* a fresh Jacobian's step that does not lower the residual enough: cut back */
        while (!(rho1 <= (1.0 - 1e-4 * t) * rho) && t > 1e-6) {
            t *= 0.5;
            if (hclose(N, a, f, w + t * dw, e + t * de, &c)) return -1;
            ++evals;
            rho1 = (c.r1 / sw) * (c.r1 / sw) + (c.r2 / se) * (c.r2 / se);
        }
        if (!(rho1 <= (1.0 - 1e-4 * t) * rho)) return -1;
        w += t * dw; e += t * de; *o = c; rho = rho1;
    }
    return -1;
}

static inline __attribute__((always_inline)) long long
hermite_body(const sq_loop *L, long long nsteps, double s0, double inv_v, double load, double f22, double fref)
{
    const sq_normal_loop *N = L->normal;
    double *sc = L->sc;
    const int n = L->n;
    const double *u = N->unit;   /* the scheme's rows at phi = 1 (sq_hermite.c), read by the lane loops */
    const double *m = N->m, *c = N->c, *kk = N->k, *cc = L->coef + 10 * n;
    const double *pt = N->pt, *pn = N->pn;
    double *Q = L->Q, *V = L->V, *rec = L->rec, *recm = L->recm, *recn = L->recn;
    const long long rec_every = L->rec_every, rec_cap = L->rec_cap;
    const double h = L->h, half_h = 0.5 * h;
    const int contact = load > 0.0;
    const law_t law = {s0, inv_v, contact ? f22 / load : 0.0, load, L->mu0, L->kappa, L->lam, &L->ci};
    double w = sc[SC_W], F = sc[SC_F], P = sc[SC_PN], Fd = sc[SC_FD], Pd = sc[SC_PD], wprev = sc[SC_WPREV];
    double cv2 = sc[SC_CV2], Wt = sc[SC_WT], Dt = sc[SC_DT];
    long long step = (long long)sc[SC_STEP], recidx = (long long)sc[SC_RECIDX], lost = (long long)sc[SC_LOST];
    double newton = sc[SC_NEWTON], maxit = sc[SC_MAXIT];
    sq_ring_acc ra;
    sq_ring_load(&ra, L);
    int status = SQ_OK;
    double vn = sq_dot4(n, pn, V);
    if (sc[SC_HIST] == 0.0) {   /* after a reset or a change of the inputs: the rates from the state */
        double wd = 0.0, eq = 0.0;
        for (int i = 0; i < n; ++i) {
            wd += pt[i] * ((pt[i] * F + pn[i] * P) - c[i] * V[i] - kk[i] * Q[i]) / m[i];
            eq += pn[i] * Q[i];
        }
        double ne, Fw = 0.0, FN = 0.0;
        const double nl = contact ? hertz(N, eq - N->u_st, &ne) : (ne = 0.0, 0.0);
        if (nl > 0.0) force_dn(&law, w, nl, &Fw, &FN);
        Fd = Fw * wd + FN * ne * vn;
        Pd = -ne * vn;
    }
    /* the previous step's forces (the guess's history: SC_FPREV, SC_FPREV2, valid when SC_HIST is 2) */
    int hist = sc[SC_HIST] == 2.0;
    double Fp = sc[SC_FPREV], Pp = sc[SC_FPREV2];
    double Ji[4] = {sc[SC_J0], sc[SC_J1], sc[SC_J2], sc[SC_J3]};   /* the solve's inverse Jacobian, in the state */
    int have_J = sc[SC_HAVEJ] != 0.0;
    long long k;
    for (k = 0; k < nsteps; ++k) {
        double fs[4];
        free_lanes(n, u, pt, pn, F, P, Fd, Pd, Q, V, fs, 1);
        hfree_t fr = {fs[0], fs[1] - N->u_st, fs[2], fs[3]};
        double wn, en;
        hclose_t o = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
        if (contact) {
            int it = 0;
            /* the guess: the forces extrapolated by the parabola through the last two and the start rate (with
             * one force of history; after a reset or an input change by the start rate alone) */
            double Fe, Pe, Fde = Fd, Pde = Pd;
            if (hist >= 1) {
                Fe = Fp + 2.0 * h * Fd; Pe = Pp + 2.0 * h * Pd;
                Fde = Fd + 2.0 * (Fp - F + h * Fd) / h; Pde = Pd + 2.0 * (Pp - P + h * Pd) / h;
            } else { Fe = F + h * Fd; Pe = P + h * Pd; }
            wn = fr.wf + N->A[0] * Fe + N->A[1] * Pe + N->A[2] * Fde + N->A[3] * Pde;
            en = fr.ef + N->B[0] * Fe + N->B[1] * Pe + N->B[2] * Fde + N->B[3] * Pde;
            if (hsolve(N, &law, &fr, &wn, &en, &o, &it, Ji, &have_J)) { status = SQ_NOCONVERGE; ++step; ++k; break; }
            newton += it;
            if (it > maxit) maxit = it;
            if (!(o.nl > 0.0)) ++lost;
        } else {
            wn = fr.wf; en = fr.ef;
        }
        double es[4];
        end_lanes(n, u, cc, pt, pn, o.F, o.P, o.Fd, o.Pd, Q, V, es, 1);
        const double cv2n = es[0], vnn = es[1], un = es[2], eq = es[3];
        if (!isfinite(wn) || !isfinite(en) || !isfinite(cv2n) || !isfinite(vnn)) {
            status = SQ_NONFINITE; ++step; ++k;
            w = wn; F = o.F; P = o.P;
            break;
        }
        Wt += half_h * ((F - fref) * w + P * vn + (o.F - fref) * wn + o.P * vnn);
        Dt += half_h * (cv2 + cv2n);
        Fp = F; Pp = P; hist = 1;
        wprev = w; w = wn; F = o.F; P = o.P; Fd = o.Fd; Pd = o.Pd; cv2 = cv2n; vn = vnn;
        ++step;
        if (L->blk_len > 0) sq_ring_push(&ra, w);
        if (rec_every > 0 && step % rec_every == 0 && recidx < rec_cap && rec) {
            rec[recidx] = un;
            rec[rec_cap + recidx] = w;
            rec[2 * rec_cap + recidx] = F;
            if (recn) {   /* of the state, as sq_normal_load (the FMU's output) has it */
                double dn;
                recn[recidx] = contact ? hertz(N, eq - N->u_st, &dn) : 0.0;
                recn[rec_cap + recidx] = eq - N->u_st;
            }
            if (recm) for (int j = 0; j < n; ++j) recm[recidx * n + j] = V[j];
            ++recidx;
        }
    }
    sc[SC_U] = sq_dot4(n, pt, Q);
    sc[SC_W] = w; sc[SC_F] = F; sc[SC_PN] = P; sc[SC_FD] = Fd; sc[SC_PD] = Pd; sc[SC_HIST] = hist ? 2.0 : 1.0;
    sc[SC_FPREV] = Fp; sc[SC_FPREV2] = Pp;
    sc[SC_J0] = Ji[0]; sc[SC_J1] = Ji[1]; sc[SC_J2] = Ji[2]; sc[SC_J3] = Ji[3]; sc[SC_HAVEJ] = have_J;
    sc[SC_WPREV] = wprev; sc[SC_CV2] = cv2; sc[SC_WT] = Wt; sc[SC_DT] = Dt;
    sc[SC_STEP] = (double)step; sc[SC_RECIDX] = (double)recidx; sc[SC_LOST] = (double)lost;
    sq_ring_store(&ra, sc);
    sc[SC_STATUS] = (double)status; sc[SC_NEWTON] = newton; sc[SC_MAXIT] = maxit;
    if (status != SQ_OK) sc[SC_FAILSTEP] = (double)step;
    return k;
}

/* newmark and exponential: the scheme's map with the forces held as the scheme holds them */
static inline __attribute__((always_inline)) long long
held_body(const sq_loop *L, long long nsteps, double s0, double inv_v, double load, double f22, double fref)
{
    const sq_normal_loop *N = L->normal;
    double *sc = L->sc;
    const int n = L->n;
    const double *u = N->unit;
        const double *cc = L->coef + 10 * n;
    const double *pt = N->pt, *pn = N->pn;
    double *Q = L->Q, *V = L->V, *rec = L->rec, *recm = L->recm, *recn = L->recn;
    const long long rec_every = L->rec_every, rec_cap = L->rec_cap;
    const double h = L->h, half_h = 0.5 * h;
    const int contact = load > 0.0;
    const law_t law = {s0, inv_v, contact ? f22 / load : 0.0, load, L->mu0, L->kappa, L->lam, &L->ci};
    double w = sc[SC_W], F = sc[SC_F], P = sc[SC_PN], wprev = sc[SC_WPREV], cv2 = sc[SC_CV2];
    double Wt = sc[SC_WT], Dt = sc[SC_DT];
    long long step = (long long)sc[SC_STEP], recidx = (long long)sc[SC_RECIDX], lost = (long long)sc[SC_LOST];
    double newton = sc[SC_NEWTON], maxit = sc[SC_MAXIT];
    sq_ring_acc ra;
    sq_ring_load(&ra, L);
    int status = SQ_OK;
    double vn = sq_dot4(n, pn, V);   /* phi_n V, the normal velocity (the normal force's power) */
    long long k;
    for (k = 0; k < nsteps; ++k) {
        double fs[4];
        free_lanes(n, u, pt, pn, F, P, 0.0, 0.0, Q, V, fs, 0);   /* the free part: the start state and forces */
        const double wf = fs[0], ef = fs[1] - N->u_st;
        double Fn = 0.0, Pn = 0.0, wn, en, nl = 0.0;
        if (contact) {
            eval_t o;
            int it = 0;
            wn = wf + N->Att * F + N->Atn * P;   /* the guess: the start forces held */
            en = ef + N->Bnt * F + N->Bnn * P;
            if (solve(N, &law, wf, ef, &wn, &en, &o, &it)) { status = SQ_NOCONVERGE; ++step; ++k; break; }
            Fn = o.F; Pn = o.P; nl = o.nl;
            newton += it;
            if (it > maxit) maxit = it;
            if (!(nl > 0.0)) ++lost;
        } else {
            wn = wf; en = ef;
        }
        double es[4];
        end_lanes(n, u, cc, pt, pn, Fn, Pn, 0.0, 0.0, Q, V, es, 0);   /* the end forces' part */
        const double cv2n = es[0], vnn = es[1], un = es[2], eq = es[3];
        if (!isfinite(wn) || !isfinite(en) || !isfinite(cv2n) || !isfinite(vnn)) {
            status = SQ_NONFINITE; ++step; ++k;
            w = wn; F = Fn; P = Pn;
            break;
        }
        Wt += half_h * ((F - fref) * w + P * vn + (Fn - fref) * wn + Pn * vnn);
        Dt += half_h * (cv2 + cv2n);
        wprev = w; w = wn; F = Fn; P = Pn; cv2 = cv2n; vn = vnn;
        ++step;
        if (L->blk_len > 0) sq_ring_push(&ra, w);
        if (rec_every > 0 && step % rec_every == 0 && recidx < rec_cap && rec) {
            rec[recidx] = un;
            rec[rec_cap + recidx] = w;
            rec[2 * rec_cap + recidx] = F;
            if (recn) {   /* of the state, as sq_normal_load (the FMU's output) has it */
                double dn;
                recn[recidx] = contact ? hertz(N, eq - N->u_st, &dn) : 0.0;
                recn[rec_cap + recidx] = eq - N->u_st;
            }
            if (recm) for (int j = 0; j < n; ++j) recm[recidx * n + j] = V[j];
            ++recidx;
        }
    }
    sc[SC_U] = sq_dot4(n, pt, Q);
    sc[SC_W] = w; sc[SC_F] = F; sc[SC_PN] = P; sc[SC_WPREV] = wprev; sc[SC_CV2] = cv2;
    sc[SC_WT] = Wt; sc[SC_DT] = Dt;
    sc[SC_STEP] = (double)step; sc[SC_RECIDX] = (double)recidx; sc[SC_LOST] = (double)lost;
    sq_ring_store(&ra, sc);
    sc[SC_STATUS] = (double)status; sc[SC_NEWTON] = newton; sc[SC_MAXIT] = maxit;
    if (status != SQ_OK) sc[SC_FAILSTEP] = (double)step;
    return k;
}

/* The two bodies compiled twice, as sq_step.c's loops: a portable clone and, on x86-64 with GCC, an AVX2 one
 * (the same arithmetic per lane: the same bits), chosen by L->simd. */
static long long advance_hermite(const sq_loop *L, long long nsteps, double s0, double inv_v, double load,
                                 double f22, double fref)
{
    return hermite_body(L, nsteps, s0, inv_v, load, f22, fref);
}

static long long advance_held(const sq_loop *L, long long nsteps, double s0, double inv_v, double load, double f22,
                              double fref)
{
    return held_body(L, nsteps, s0, inv_v, load, f22, fref);
}

#if SQ_HAVE_AVX2_PATH
SQ_AVX2 static long long advance_hermite_avx2(const sq_loop *L, long long nsteps, double s0, double inv_v,
                                              double load, double f22, double fref)
{
    return hermite_body(L, nsteps, s0, inv_v, load, f22, fref);
}

SQ_AVX2 static long long advance_held_avx2(const sq_loop *L, long long nsteps, double s0, double inv_v, double load,
                                           double f22, double fref)
{
    return held_body(L, nsteps, s0, inv_v, load, f22, fref);
}
#endif

long long sq_advance_normal(const sq_loop *L, long long nsteps, double s0, double inv_v, double load, double f22,
                            double fref)
{
    const int herm = L->scheme == SQ_SCHEME_HERMITE;
    if (herm && !L->normal->hermite) {
        L->sc[SC_STATUS] = (double)SQ_NOSCHEME;
        L->sc[SC_FAILSTEP] = L->sc[SC_STEP];
        return 0;
    }
#if SQ_HAVE_AVX2_PATH
    if (L->simd == SQ_SIMD_AVX2)
        return herm ? advance_hermite_avx2(L, nsteps, s0, inv_v, load, f22, fref)
                    : advance_held_avx2(L, nsteps, s0, inv_v, load, f22, fref);
#endif
    return herm ? advance_hermite(L, nsteps, s0, inv_v, load, f22, fref)
                : advance_held(L, nsteps, s0, inv_v, load, f22, fref);
}
