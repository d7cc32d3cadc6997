/* The coupled contact's step in the Hermite hold (the equations: sq_normal.h, "The Hermite hold"). */
#include "sq_normal_impl.h"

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
    double *Q = L->Q, *V = L->V;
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
    const sq_nrail_loop *R = N->rail;
    double ww = wheel_velocity(N, w, F, P);   /* the wheel's phi_t V (the creep force's power) */
    if (sc[SC_HIST] == 0.0) {   /* after a reset or a change of the inputs: the rates from the state */
        double wd = 0.0, eq = 0.0, ed = vn;
        for (int i = 0; i < n; ++i) {
            wd += pt[i] * ((pt[i] * F + pn[i] * P) - c[i] * V[i] - kk[i] * Q[i]) / m[i];
            eq += pn[i] * Q[i];
        }
        if (R) {   /* the blocks' parts of de/dt, dw/dt and e; the feedthroughs' rates below */
            double red, rwd, rw, re;
            rail_rates(R, F, P, &red, &rwd);
            rail_out(R, &rw, &re);
            ed += red; wd += rwd; eq += re;
        }
        double ne, Fw = 0.0, FN = 0.0;
        const double nl = contact ? hertz(N, eq - N->u_st, &ne) : (ne = 0.0, 0.0);
        if (nl > 0.0) force_dn(&law, w, nl, &Fw, &FN);
        Pd = -ne * ed;
        /* Fd = Fw (wd + ftt Fd + ftn Pd) + FN ne ed (on the rigid rail ftt = ftn = 0) */
        Fd = R ? (Fw * (wd + R->ftn * Pd) + FN * ne * ed) / (1.0 - Fw * R->ftt) : Fw * wd + FN * ne * vn;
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
        if (R) rail_free(R, F, P, Fd, Pd, fs, 1);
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
        const double cv2n = es[0], vnn = es[1], un = es[2];
        double eq = es[3], wwn = wn;
        if (R) {   /* the blocks' end state: e's rail part, and the wheel's phi_t V */
            double rw, re;
            rail_end(R, o.F, o.P, o.Fd, o.Pd, &rw, &re, 1);
            eq += re;
            wwn = wheel_of(R, wn, rw, o.F, o.P);
        }
        if (!isfinite(wn) || !isfinite(en) || !isfinite(cv2n) || !isfinite(vnn)) {
            status = SQ_NONFINITE; ++step; ++k;
            w = wn; F = o.F; P = o.P;
            break;
        }
        Wt += half_h * ((F - fref) * ww + P * vn + (o.F - fref) * wwn + o.P * vnn);
        Dt += half_h * (cv2 + cv2n);
        Fp = F; Pp = P; hist = 1;
        wprev = w; w = wn; ww = wwn; F = o.F; P = o.P; Fd = o.Fd; Pd = o.Pd; cv2 = cv2n; vn = vnn;
        ++step;
        if (L->blk_len > 0) sq_ring_push(&ra, ww);   /* the monitor and the record take the wheel's phi_t V */
        normal_record(L, N, step, &recidx, un, ww, F, eq, contact);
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

/* The body compiled twice, as sq_step.c's loops: a portable clone and, on x86-64 with GCC, an AVX2 one (the
 * same arithmetic per lane: the same bits), chosen by L->simd. */
static long long advance_hermite(const sq_loop *L, long long nsteps, double s0, double inv_v, double load,
                                 double f22, double fref)
{
    return hermite_body(L, nsteps, s0, inv_v, load, f22, fref);
}

#if SQ_HAVE_AVX2_PATH
SQ_AVX2 static long long advance_hermite_avx2(const sq_loop *L, long long nsteps, double s0, double inv_v,
                                              double load, double f22, double fref)
{
    return hermite_body(L, nsteps, s0, inv_v, load, f22, fref);
}
#endif

long long sq_normal_advance_hermite_(const sq_loop *L, long long nsteps, double s0, double inv_v, double load,
                                     double f22, double fref)
{
#if SQ_HAVE_AVX2_PATH
    if (L->simd == SQ_SIMD_AVX2) return advance_hermite_avx2(L, nsteps, s0, inv_v, load, f22, fref);
#endif
    return advance_hermite(L, nsteps, s0, inv_v, load, f22, fref);
}
