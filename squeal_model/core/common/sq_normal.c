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
    N->rail = NULL;
    double sum = att + atn + bnt + bnn;
    for (int j = 0; j < 4; ++j) { N->A[j] = A[j]; N->B[j] = B[j]; N->C[j] = C[j]; N->D[j] = D[j]; sum += A[j] + B[j] + C[j] + D[j]; }
    return isfinite(sum) ? 0 : -1;
}

double sq_normal_load(const sq_normal_loop *N, const double *Q)
{
    double dn, e = sq_dot4(N->n, N->pn, Q);   /* phi_n Q in the loops' four lanes: the bits of the step's record */
    if (N->rail) {   /* and the rail's part of the approach */
        double rw, re;
        rail_out(N->rail, &rw, &re);
        e += re;
    }
    return hertz(N, e - N->u_st, &dn);
}

/* -- the rail under the contact (sq_normal.h, "On a rail") -- */

int sq_normal_rail_rows(sq_nrail_loop *R, int nr, int ny, const double *unit, const double *c, const double *k,
                        const double *a, const double *b, double d_y, double d_z, double cb, double sb, double *coef)
{
    if (nr < 1 || ny < 0 || ny > nr || !isfinite(d_y) || !isfinite(d_z) || d_y < 0.0 || d_z < 0.0) return -1;
    const double ty = cb, ny_ = -sb, tz = -sb, nz = -cb;   /* t = (cos b, -sin b), n = (-sin b, -cos b) */
    int rc = 0;
    for (int j = 0; j < nr; ++j) {
        const int lat = j < ny;
        const double td = lat ? ty : tz, nd = lat ? ny_ : nz;
        const double au = k[j] > 0.0 ? b[j] - a[j] * c[j] / k[j] : 0.0, bu = k[j] > 0.0 ? -a[j] / k[j] : -b[j] / c[j];
        double r[SQ_NRAIL_ROWS];
        for (int q = 0; q < 8; ++q) r[q] = unit[(size_t)q * nr + j];
        for (int q = 0; q < 4; ++q) r[8 + q] = unit[(size_t)(12 + q) * nr + j];   /* 0 but in the Hermite scheme */
        r[12] = c[j]; r[13] = k[j]; r[14] = -td; r[15] = -nd;
        r[16] = -td * a[j]; r[17] = -td * b[j]; r[18] = -nd * au; r[19] = -nd * bu;
        for (int q = 0; q < SQ_NRAIL_ROWS; ++q) {
            coef[(size_t)q * nr + j] = r[q];
            if (!isfinite(r[q])) rc = -1;
        }
    }
    R->nr = nr;
    R->coef = coef;
    R->ftt = ty * ty * (ny > 0 ? d_y : 0.0) + tz * tz * (nr > ny ? d_z : 0.0);
    R->ftn = ty * ny_ * (ny > 0 ? d_y : 0.0) + tz * nz * (nr > ny ? d_z : 0.0);
    return rc;
}

int sq_normal_add_rail(sq_normal_loop *N, const sq_nrail_loop *R)
{
    const int nr = R->nr;
    const double *cf = R->coef;
#define RR(row) cf[(size_t)(row) * nr + j]
    double sum = 0.0;
    for (int j = 0; j < nr; ++j) {
        const double gt = RR(14), gn = RR(15), wq1 = RR(16) * RR(5) + RR(17) * RR(7), eq1 = RR(18) * RR(5) + RR(19) * RR(7);
        N->Att += wq1 * gt; N->Atn += wq1 * gn; N->Bnt += eq1 * gt; N->Bnn += eq1 * gn;
        if (N->hermite)
            for (int u = 0; u < 4; ++u) {   /* per end unknown F', P', Fd', Pd': its direction and weights */
                const double dir = (u & 1) ? gn : gt;
                const double wq = u < 2 ? RR(5) : RR(9), wv = u < 2 ? RR(7) : RR(11);
                const double acc = (u < 2 ? dir : 0.0) - RR(12) * dir * wv - RR(13) * dir * wq;
                N->A[u] += (RR(16) * wq + RR(17) * wv) * dir;
                N->B[u] += (RR(18) * wq + RR(19) * wv) * dir;
                N->C[u] += RR(18) * wv * dir + RR(19) * acc;
                N->D[u] += RR(16) * wv * dir + RR(17) * acc;
            }
    }
#undef RR
    N->Att += R->ftt; N->Atn += R->ftn;   /* the feedthroughs: w' gains ftt F' + ftn P', dw'/dt ftt Fd' + ftn Pd' */
    if (N->hermite) { N->A[0] += R->ftt; N->A[1] += R->ftn; N->D[2] += R->ftt; N->D[3] += R->ftn; }
    sum = N->Att + N->Atn + N->Bnt + N->Bnn;
    for (int u = 0; u < 4; ++u) sum += N->A[u] + N->B[u] + N->C[u] + N->D[u];
    N->rail = R;
    return isfinite(sum) ? 0 : -1;
}

double sq_normal_rail_rest(const sq_nrail_loop *R, double F, double *q, double *v)
{
    const int nr = R->nr;
    double e = 0.0;
    for (int j = 0; j < nr; ++j) {
        const double *cf = R->coef, f = cf[(size_t)14 * nr + j] * F, c = cf[(size_t)12 * nr + j], k = cf[(size_t)13 * nr + j];
        const double qj = k > 0.0 ? f / k : 0.0, vj = k > 0.0 ? 0.0 : f / c;
        if (q) q[j] = qj;
        if (v) v[j] = vj;
        e += cf[(size_t)18 * nr + j] * qj + cf[(size_t)19 * nr + j] * vj;
    }
    return e;
}

double sq_normal_wheel_velocity(const sq_normal_loop *N, double w, double F, double P)
{
    return wheel_velocity(N, w, F, P);
}

double sq_normal_velocity(const sq_loop *L, const double *V, double nl, double P, double s0, double inv_v,
                          double load, double f22)
{
    const sq_normal_loop *N = L->normal;
    const double wheel = sq_dot4(N->n, N->pt, V);
    if (!N->rail) return wheel;
    double rw, re;
    rail_out(N->rail, &rw, &re);
    const double c0 = wheel + rw + N->rail->ftn * P;
    if (!(nl > 0.0) || !(load > 0.0) || N->rail->ftt == 0.0) return c0;
    const double r = nl == load ? 1.0 : inv_cbrt(nl / load);   /* the law at nl (force_r) */
    sq_creep_in ci = L->ci;
    ci.ax *= r;
    double F;
    int it;
    return sq_solve(c0, N->rail->ftt, c0, s0, inv_v, nl, f22 / load * r, L->mu0, L->kappa, L->lam, &ci, &F, &it);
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
    const sq_nrail_loop *R = N->rail;
    double ww = wheel_velocity(N, w, F, P);   /* the wheel's phi_t V (the creep force's power) */
    long long k;
    for (k = 0; k < nsteps; ++k) {
        double fs[4];
        free_lanes(n, u, pt, pn, F, P, 0.0, 0.0, Q, V, fs, 0);   /* the free part: the start state and forces */
        if (R) rail_free(R, F, P, 0.0, 0.0, fs, 0);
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
        const double cv2n = es[0], vnn = es[1], un = es[2];
        double eq = es[3], wwn = wn;
        if (R) {   /* the blocks' end state: e's rail part, and the wheel's phi_t V */
            double rw, re;
            rail_end(R, Fn, Pn, 0.0, 0.0, &rw, &re, 0);
            eq += re;
            wwn = wheel_of(R, wn, rw, Fn, Pn);
        }
        if (!isfinite(wn) || !isfinite(en) || !isfinite(cv2n) || !isfinite(vnn)) {
            status = SQ_NONFINITE; ++step; ++k;
            w = wn; F = Fn; P = Pn;
            break;
        }
        Wt += half_h * ((F - fref) * ww + P * vn + (Fn - fref) * wwn + Pn * vnn);
        Dt += half_h * (cv2 + cv2n);
        wprev = w; w = wn; ww = wwn; F = Fn; P = Pn; cv2 = cv2n; vn = vnn;
        ++step;
        if (L->blk_len > 0) sq_ring_push(&ra, ww);   /* the monitor and the record take the wheel's phi_t V */
        normal_record(L, N, step, &recidx, un, ww, F, eq, contact);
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
