/* The coupled contact's step loop: the equations are in sq_normal.h. */
#include "sq_normal.h"

#include <math.h>

#include "sq_detmath.h"
#include "sq_law.h"
#include "sq_step_impl.h"

int sq_normal_setup(sq_normal_loop *N, int n, const double *unit, const double *phi_t, const double *phi_n,
                    double n0, double delta0, double u_st)
{
    if (n <= 0 || !(n0 > 0.0) || !(delta0 > 0.0) || !isfinite(n0) || !isfinite(delta0) || !isfinite(u_st)) return -1;
    const double *g1q = unit + 5 * n, *g1v = unit + 7 * n;
    double att = 0.0, atn = 0.0, bnt = 0.0, bnn = 0.0;
    for (int i = 0; i < n; ++i) {
        if (!isfinite(phi_t[i]) || !isfinite(phi_n[i])) return -1;
        N->pt[i] = phi_t[i];
        N->pn[i] = phi_n[i];
        att += phi_t[i] * phi_t[i] * g1v[i];
        atn += phi_t[i] * phi_n[i] * g1v[i];
        bnt += phi_n[i] * phi_t[i] * g1q[i];
        bnn += phi_n[i] * phi_n[i] * g1q[i];
    }
    N->n = n;
    N->unit = unit;
    N->n0 = n0;
    N->delta0 = delta0;
    N->c_h = n0 / (delta0 * sqrt(delta0));
    N->u_st = u_st;
    N->Att = att; N->Atn = atn; N->Bnt = bnt; N->Bnn = bnn;
    return isfinite(att + atn + bnt + bnn) ? 0 : -1;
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
    double u = 0.0, dn;
    for (int i = 0; i < N->n; ++i) u += N->pn[i] * Q[i];
    return hertz(N, u - N->u_st, &dn);
}

/* The law at the load nl: f22 and f11 follow N^(2/3), so kf = f22/N and ax = (f11/N) xi scale by
 * (N/N0)^(-1/3); f23 follows N, so by does not change (sq_contact.h, sq_creep.h). */
typedef struct { double s0, inv_v, kf0, load, mu0, kappa, lam; const sq_creep_in *ci; } law_t;

static inline double force_at(const law_t *a, double w, double nl, double *dfdw)
{
    if (!(nl > 0.0)) { *dfdw = 0.0; return 0.0; }
    const double r = nl == a->load ? 1.0 : 1.0 / sq_cbrt(nl / a->load);
    sq_creep_in c = *a->ci;
    c.ax *= r;
    double dmu, d2mu;
    int sat;
    const double mu = sq_law_d(a->s0 + w * a->inv_v, a->kf0 * r, a->mu0, a->kappa, a->lam, &c, &dmu, &d2mu, &sat, 0);
    *dfdw = -nl * dmu * a->inv_v;
    return -nl * mu;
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
    o->F = force_at(a, w, o->nl, &o->dFdw);
    o->dFde = 0.0;
    if (o->nl > 0.0 && dn > 0.0) {
        const double n2 = o->nl * (1.0 + 1e-7), d2 = n2 - o->nl;
        double dummy;
        o->dFde = (force_at(a, w, n2, &dummy) - o->F) / d2 * dn;
    }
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

long long sq_advance_normal(const sq_loop *L, long long nsteps, double s0, double inv_v, double load, double f22,
                            double fref)
{
    const sq_normal_loop *N = L->normal;
    double *sc = L->sc;
    if (L->scheme == SQ_SCHEME_HERMITE) {
        sc[SC_STATUS] = (double)SQ_NOSCHEME;
        sc[SC_FAILSTEP] = sc[SC_STEP];
        return 0;
    }
    const int n = L->n;
    const double *u = N->unit;
    const double *p11 = u, *p12 = u + n, *p21 = u + 2 * n, *p22 = u + 3 * n;
    const double *g0q = u + 4 * n, *g1q = u + 5 * n, *g0v = u + 6 * n, *g1v = u + 7 * n;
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
    double vn = 0.0;   /* phi_n V, the normal velocity (the normal force's power) */
    for (int i = 0; i < n; ++i) vn += pn[i] * V[i];
    long long k;
    for (k = 0; k < nsteps; ++k) {
        double wf = 0.0, ef = 0.0;
        for (int i = 0; i < n; ++i) {   /* the free part: the start state and the start forces */
            const double f0 = pt[i] * F + pn[i] * P, q = Q[i], v = V[i];
            const double qf = p11[i] * q + p12[i] * v + g0q[i] * f0;
            const double vf = p21[i] * q + p22[i] * v + g0v[i] * f0;
            Q[i] = qf; V[i] = vf;
            wf += pt[i] * vf; ef += pn[i] * qf;
        }
        ef -= N->u_st;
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
        double cv2n = 0.0, vnn = 0.0, un = 0.0;
        for (int i = 0; i < n; ++i) {   /* the end forces' part */
            const double f1 = pt[i] * Fn + pn[i] * Pn;
            Q[i] += g1q[i] * f1;
            V[i] += g1v[i] * f1;
            cv2n += cc[i] * V[i] * V[i];
            vnn += pn[i] * V[i];
            un += pt[i] * Q[i];
        }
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
            if (recn) { recn[recidx] = nl; recn[rec_cap + recidx] = en; }
            if (recm) for (int j = 0; j < n; ++j) recm[recidx * n + j] = V[j];
            ++recidx;
        }
    }
    double uu = 0.0;
    for (int i = 0; i < n; ++i) uu += pt[i] * Q[i];
    sc[SC_U] = uu;
    sc[SC_W] = w; sc[SC_F] = F; sc[SC_PN] = P; sc[SC_WPREV] = wprev; sc[SC_CV2] = cv2;
    sc[SC_WT] = Wt; sc[SC_DT] = Dt;
    sc[SC_STEP] = (double)step; sc[SC_RECIDX] = (double)recidx; sc[SC_LOST] = (double)lost;
    sq_ring_store(&ra, sc);
    sc[SC_STATUS] = (double)status; sc[SC_NEWTON] = newton; sc[SC_MAXIT] = maxit;
    if (status != SQ_OK) sc[SC_FAILSTEP] = (double)step;
    return k;
}
