/* The coupled contact's step loop: the set-up, the newmark and exponential schemes (the Hermite hold:
 * sq_normal_hermite.c); the equations are in sq_normal.h. */
#include "sq_normal_impl.h"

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

double sq_normal_load(const sq_normal_loop *N, const double *Q)
{
    double dn;   /* phi_n Q in the loops' four lanes: the bits of the step's record */
    return hertz(N, sq_dot4(N->n, N->pn, Q) - N->u_st, &dn);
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
    double *Q = L->Q, *V = L->V;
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
        normal_record(L, N, step, &recidx, un, w, F, eq, contact);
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

/* The body compiled twice, as sq_step.c's loops: a portable clone and, on x86-64 with GCC, an AVX2 one (the
 * same arithmetic per lane: the same bits), chosen by L->simd. */
static long long advance_held(const sq_loop *L, long long nsteps, double s0, double inv_v, double load, double f22,
                              double fref)
{
    return held_body(L, nsteps, s0, inv_v, load, f22, fref);
}

#if SQ_HAVE_AVX2_PATH
SQ_AVX2 static long long advance_held_avx2(const sq_loop *L, long long nsteps, double s0, double inv_v, double load,
                                           double f22, double fref)
{
    return held_body(L, nsteps, s0, inv_v, load, f22, fref);
}
#endif

long long sq_advance_normal(const sq_loop *L, long long nsteps, double s0, double inv_v, double load, double f22,
                            double fref)
{
    if (L->scheme == SQ_SCHEME_HERMITE) {
        if (L->normal->hermite) return sq_normal_advance_hermite_(L, nsteps, s0, inv_v, load, f22, fref);
        L->sc[SC_STATUS] = (double)SQ_NOSCHEME;
        L->sc[SC_FAILSTEP] = L->sc[SC_STEP];
        return 0;
    }
#if SQ_HAVE_AVX2_PATH
    if (L->simd == SQ_SIMD_AVX2) return advance_held_avx2(L, nsteps, s0, inv_v, load, f22, fref);
#endif
    return advance_held(L, nsteps, s0, inv_v, load, f22, fref);
}
