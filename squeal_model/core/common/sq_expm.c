/* Exponential (first-order-hold) step coefficients of a modal base; 4x4 matrix exponential.
 *
 * 1. The scheme.  Mode i: m q'' + c q' + k q = f(t), f = Phi_i F.  With x = (q, v),
 *        x' = A x + b f,   A = [[0, 1], [-k/m, -c/m]],   b = [0, 1/m].
 *    Over one step [t_n, t_n + h] the force is taken linear between its end values
 *    (first-order hold), f(t_n + tau) = Phi (F_n + (F_{n+1} - F_n) tau / h).  Variation of
 *    constants is then exact:
 *        x_{n+1} = E x_n + int_0^h e^{A (h - tau)} b f(t_n + tau) dtau
 *                = E x_n + Gamma_a Phi F_n + Gamma_b Phi (F_{n+1} - F_n)
 *                = E x_n + Gamma0 Phi F_n + Gamma1 Phi F_{n+1},
 *        E = e^{A h},  Gamma_a = int_0^h e^{A s} ds b,  Gamma_b = (1/h) int_0^h e^{A (h - tau)} tau dtau b,
 *        Gamma0 = Gamma_a - Gamma_b = (1/h) int_0^h e^{A s} s ds b,
 *        Gamma1 = Gamma_b           = (1/h) int_0^h e^{A s} (h - s) ds b.
 *
 * 2. One exponential gives E, Gamma_a and Gamma_b (Van Loan's block trick).  Let
 *        M = [[A h, b h, 0], [0, 0, 1], [0, 0, 0]]   (block sizes 2, 1, 1)  = h N,
 *        N = [[A, b, 0], [0, 0, 1/h], [0, 0, 0]].
 *    exp(M) = Z(h) with Z' = N Z, Z(0) = I; its column for a start z(0) = (x0, u0, w0) is the
 *    solution of  w' = 0,  u' = w / h,  x' = A x + b u,  i.e.  w = w0,  u(t) = u0 + w0 t / h,
 *        x(h) = e^{A h} x0 + int_0^h e^{A (h - tau)} b (u0 + w0 tau / h) dtau
 *             = E x0 + Gamma_a u0 + Gamma_b w0,        u(h) = u0 + w0,        w(h) = w0,
 *    so   exp(M) = [[E, Gamma_a, Gamma_b], [0, 1, 1], [0, 0, 1]].
 *    (Checked against the series of both sides: the (x, u) and (x, w) blocks of M^j / j!
 *    are A^{j-1} h^j b / j! and A^{j-2} h^{j-1} b / j!, which sum to Gamma_a and to
 *    (1/h) sum_k A^k h^{k+2} / (k+2)! b = Gamma_b.)
 *    No closed-form oscillator formulas are used: those lose accuracy near critical
 *    damping (xi = 1), where the two real roots merge and the formulas divide by their
 *    difference; the Pade route has no such point.
 *
 * 3. Relation to Newmark (average acceleration, gamma = 1/2, beta = 1/4 = trapezoidal rule,
 *    see _kernel_core.h): x' = P x + B Phi (F_n + F_{n+1}), P = (I - hA/2)^{-1} (I + hA/2),
 *    B = (h/2) (I - hA/2)^{-1} b.  Series in h:
 *        E      = I + hA + h^2 A^2/2 + h^3 A^3/6 + ...     P = ... + h^3 A^3/4 + ...
 *        Gamma0 = h/2 b + h^2/3 A b + h^3/8  A^2 b + ...   (sum_k A^k h^{k+1} / (k! (k+2)))
 *        Gamma1 = h/2 b + h^2/6 A b + h^3/24 A^2 b + ...   (sum_k A^k h^{k+1} / (k+2)!)
 *        B      = h/2 b + h^2/4 A b + h^3/8  A^2 b + ...
 *    so E - P = -h^3 A^3 / 12 + O(h^4), Gamma0 - B = +h^2 A b / 12 + O(h^4),
 *    Gamma1 - B = -h^2 A b / 12 + O(h^3): the force weights differ by O(h^2) with opposite
 *    signs, i.e. by O(h^3) per step on a smooth force (F_{n+1} - F_n = O(h)) -- both
 *    schemes are second order and agree to O(h^2) as omega h -> 0.  For an undamped mode
 *    E is exact (eigenvalues e^{+-i omega h}), while P has the eigenphase 2 atan(omega h / 2):
 *    Newmark's relative frequency error is -(omega h)^2 / 12 + O((omega h)^4).
 *    Gamma1_v >= 0 for every mode (it is (1/h) int_0^h g(t) dt with g the displacement
 *    impulse response, a damped sine or a positive overdamped response), so Gb >= 0.
 *
 * 4. The exponential: scaling and squaring with Pade approximants r_m = (V - U)^{-1} (V + U)
 *    = I + 2 (V - U)^{-1} U of degree m in {3, 5, 7, 9, 13} (Higham 2005), with the degree
 *    and the scaling s chosen as scipy.linalg.expm does (Al-Mohy & Higham 2009: the
 *    quantities d_k = ||A^k||_1^{1/k} instead of ||A||_1, and the backward-error
 *    correction ell(A, m) from ||  |A|^{2m+1} ||_1), then r_m(2^{-s} A)^{2^s}.  For
 *    triangular input the diagonal and the first off-diagonal are recomputed exactly at
 *    every squaring (Al-Mohy & Higham 2009, code fragment 2.1), with a cancellation-free
 *    divided difference of exp.  Our augmented matrices have d_k ~ spectral radius
 *    (~ omega h), not the norm (~ omega^2 h), so s stays small: over 10 Hz .. 6.3 kHz,
 *    xi 0 .. 10, h 1e-7 .. 1e-4 s the choice is m = 3 .. 9 with s = 0 for ~90 % of the
 *    cases and m = 13 with s <= 6 for the rest.
 *    Note: scipy 1.17's float64 kernel (pade_UV_calc_d, m = 13) accumulates the last
 *    product into a buffer that still holds 2^{-6s} A^6 (beta = 1 in its final dgemm), so
 *    its U carries an extra 2^{-6s} A^6; this code uses the published U, and therefore
 *    differs from scipy by scipy's resulting error (seen up to ~4e-14 relative here).
 */
#include "sq_expm.h"

#include "sq_detmath.h"

#include <math.h>

/* c = a b (4x4 row-major); c must not alias a or b. */
static void mm4(const double *a, const double *b, double *c)
{
    int i, j, l;
    for (i = 0; i < 4; i++) {
        for (j = 0; j < 4; j++) {
            double s = 0.0;
            for (l = 0; l < 4; l++) s += a[4 * i + l] * b[4 * l + j];
            c[4 * i + j] = s;
        }
    }
}

/* ||a||_1: largest absolute column sum. */
static double norm1_4(const double *a)
{
    double best = 0.0;
    int i, j;
    for (j = 0; j < 4; j++) {
        double s = 0.0;
        for (i = 0; i < 4; i++) s += fabs(a[4 * i + j]);
        if (s > best) best = s;
    }
    return best;
}

/* out = |A|^T in (out_j = sum_i |a_ij| in_i); from in = ones, k spins give
 * max(out) = || |A|^k ||_1 exactly (nonnegative matrix). */
static void spin(const double *absa, const double *in, double *out)
{
    int i, j;
    for (j = 0; j < 4; j++) {
        double s = 0.0;
        for (i = 0; i < 4; i++) s += absa[4 * i + j] * in[i];
        out[j] = s;
    }
}

static double vmax4(const double *v)
{
    double best = 0.0;
    int i;
    for (i = 0; i < 4; i++) if (v[i] > best) best = v[i];
    return best;
}

/* max(0, ceil(sq_log2(ratio) / p)), safe for ratio = 0 (-> 0) and ratio = inf (-> 1000). */
static int ell_excess(double ratio, double p)
{
    double e;
    if (!(ratio > 0.0)) return 0;
    if (ratio >= HUGE_VAL) return 1000;
    e = ceil(sq_log2(ratio) / p);
    if (e <= 0.0) return 0;
    if (e > 1000.0) return 1000;
    return (int)e;
}

/* Degree m and scaling s (scipy's pick_pade_structure, double precision).  Fills
 * A2 = A^2, A4 = A^4, A6 = A^6 and, when m = 9, A8 = A^8 (unscaled). */
static void pick_pade(const double *A, double *A2, double *A4, double *A6, double *A8,
                      int *m, int *s)
{
    const double theta[5] = {1.495585217958292e-002, 2.539398330063230e-001,
                             9.504178996162932e-001, 2.097847961257068e+000,
                             4.250000000000000e+000};
    /* u |c_{2m+1}|^{-1}: u = 2^-53 times (2m)! (2m+1)! / (m!)^2 */
    const double u = 1.1102230246251565e-16;
    const double coeff[5] = {u * 100800.0, u * 10059033600.0, u * 4487938430976000.0,
                             u * 5914384781877411840000.0,
                             u * 113250775606021113483283660800000000.0};
    double absa[16], v[4], w[4], A10[16];
    double normA, d4, d6, d8, d10, eta0, eta2, eta3, eta4, e;
    int i, lm;

    for (i = 0; i < 16; i++) absa[i] = fabs(A[i]);
    for (i = 0; i < 4; i++) w[i] = 1.0;
    spin(absa, w, v);                       /* 1 spin */
    normA = vmax4(v);

    mm4(A, A, A2);
    mm4(A2, A2, A4);
    mm4(A2, A4, A6);
    d4 = sq_pow(norm1_4(A4), 0.25);
    d6 = sq_pow(norm1_4(A6), 1.0 / 6.0);
    eta0 = fmax(d4, d6);

    /* m = 3: || |A|^7 || */
    for (i = 0; i < 3; i++) { spin(absa, v, w); spin(absa, w, v); }
    lm = ell_excess(vmax4(v) / normA / coeff[0], 6.0);
    if (eta0 < theta[0] && lm == 0) { *m = 3; *s = 0; return; }

    /* m = 5: || |A|^11 || */
    for (i = 0; i < 2; i++) { spin(absa, v, w); spin(absa, w, v); }
    lm = ell_excess(vmax4(v) / normA / coeff[1], 10.0);
    if (eta0 < theta[1] && lm == 0) { *m = 5; *s = 0; return; }

    /* m = 7: || |A|^15 || */
    mm4(A4, A4, A8);
    d8 = sq_pow(norm1_4(A8), 0.125);
    eta2 = fmax(d6, d8);
    for (i = 0; i < 2; i++) { spin(absa, v, w); spin(absa, w, v); }
    lm = ell_excess(vmax4(v) / normA / coeff[2], 14.0);
    if (eta2 < theta[2] && lm == 0) { *m = 7; *s = 0; return; }

    /* m = 9: || |A|^19 || */
    for (i = 0; i < 2; i++) { spin(absa, v, w); spin(absa, w, v); }
    lm = ell_excess(vmax4(v) / normA / coeff[3], 18.0);
    if (eta2 < theta[3] && lm == 0) { *m = 9; *s = 0; return; }

    /* m = 13 with scaling */
    mm4(A4, A6, A10);
    d10 = sq_pow(norm1_4(A10), 0.1);
    eta3 = fmax(d8, d10);
    eta4 = fmin(eta2, eta3);
    *s = 0;
    if (eta4 > 0.0) {
        e = ceil(sq_log2(eta4 / theta[4]));
        if (e > 0.0) *s = (e > 2000.0) ? 2000 : (int)e;
    }
    if (*s != 0) {
        for (i = 0; i < 16; i++) absa[i] = ldexp(absa[i], -*s);
        for (i = 0; i < 4; i++) v[i] = ldexp(v[i], -19 * *s);   /* v has spun 19 times */
        normA = ldexp(normA, -*s);
    }
    /* || |2^-s A|^27 || */
    for (i = 0; i < 4; i++) { spin(absa, v, w); spin(absa, w, v); }
    *s += ell_excess(vmax4(v) / normA / coeff[4], 26.0);
    *m = 13;
}

/* X = (V - U)^{-1} U for 4x4 V, U (row-major); X may alias U.  Gaussian elimination on
 * (V - U)^T with partial pivoting followed by the transposed solve, i.e. LAPACK's
 * getrf + getrs('T') on the row-major buffer read column-major, as scipy does.  This is
 * column pivoting of V - U, and it matters here: for the augmented matrices the (1, 0)
 * entry -k h / m can exceed the diagonal while row 0 is O(h); row pivoting then mixes the
 * small row into the large one and costs ~1e-13 block-relative (2e-9 on the smallest
 * entries) where column pivoting stays at ~5e-15 (measured against 60-digit arithmetic). */
static void pade_solve(const double *V, const double *U, double *X)
{
    double b[16], y[16];
    int piv[4];
    int i, j, l, col;

    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++) b[4 * i + j] = V[4 * j + i] - U[4 * j + i];  /* (V-U)^T */

    /* LU with partial pivoting of b: P b = L R, L unit lower, R upper (stored in b). */
    for (l = 0; l < 4; l++) {
        int p = l;
        double big = fabs(b[4 * l + l]);
        for (i = l + 1; i < 4; i++)
            if (fabs(b[4 * i + l]) > big) { big = fabs(b[4 * i + l]); p = i; }
        piv[l] = p;
        if (p != l)
            for (j = 0; j < 4; j++) { double t = b[4 * l + j]; b[4 * l + j] = b[4 * p + j]; b[4 * p + j] = t; }
        if (b[4 * l + l] != 0.0) {
            double inv = 1.0 / b[4 * l + l];
            for (i = l + 1; i < 4; i++) b[4 * i + l] *= inv;
        }
        for (i = l + 1; i < 4; i++)
            for (j = l + 1; j < 4; j++) b[4 * i + j] -= b[4 * i + l] * b[4 * l + j];
    }

    /* Solve b^T X = U, b^T = R^T L^T P:  R^T y = U (forward), L^T z = y (backward),
     * X = P^T z (interchanges undone in reverse order).  Column by column. */
    for (i = 0; i < 16; i++) y[i] = U[i];
    for (col = 0; col < 4; col++) {
        for (i = 0; i < 4; i++) {                 /* R^T lower triangular */
            double s = y[4 * i + col];
            for (l = 0; l < i; l++) s -= b[4 * l + i] * y[4 * l + col];
            y[4 * i + col] = s / b[4 * i + i];
        }
        for (i = 3; i >= 0; i--) {                /* L^T unit upper triangular */
            double s = y[4 * i + col];
            for (l = i + 1; l < 4; l++) s -= b[4 * l + i] * y[4 * l + col];
            y[4 * i + col] = s;
        }
    }
    for (l = 3; l >= 0; l--)
        if (piv[l] != l)
            for (j = 0; j < 4; j++) { double t = y[4 * l + j]; y[4 * l + j] = y[4 * piv[l] + j]; y[4 * piv[l] + j] = t; }
    for (i = 0; i < 16; i++) X[i] = y[i];
}

/* r_m(As) = I + 2 (V - U)^{-1} U from As, As^2, As^4, As^6, As^8 (scaled powers). */
static void pade_eval(int m, const double *A1, const double *A2, const double *A4,
                      const double *A6, const double *A8, double *R)
{
    double U[16], V[16], T[16], W[16], Q[16];
    int i;

    if (m == 3) {
        mm4(A1, A2, U);
        for (i = 0; i < 16; i++) { U[i] += 60.0 * A1[i]; V[i] = 12.0 * A2[i]; }
        for (i = 0; i < 4; i++) V[5 * i] += 120.0;
    } else if (m == 5) {
        for (i = 0; i < 16; i++) {
            T[i] = A4[i] + 420.0 * A2[i];
            V[i] = 30.0 * A4[i] + 3360.0 * A2[i];
        }
        for (i = 0; i < 4; i++) { T[5 * i] += 15120.0; V[5 * i] += 30240.0; }
        mm4(A1, T, U);
    } else if (m == 7) {
        for (i = 0; i < 16; i++) {
            T[i] = A6[i] + 1512.0 * A4[i] + 277200.0 * A2[i];
            V[i] = 56.0 * A6[i] + 25200.0 * A4[i] + 1995840.0 * A2[i];
        }
        for (i = 0; i < 4; i++) { T[5 * i] += 8648640.0; V[5 * i] += 17297280.0; }
        mm4(A1, T, U);
    } else if (m == 9) {
        for (i = 0; i < 16; i++) {
            T[i] = A8[i] + 3960.0 * A6[i] + 2162160.0 * A4[i] + 302702400.0 * A2[i];
            V[i] = 90.0 * A8[i] + 110880.0 * A6[i] + 30270240.0 * A4[i] + 2075673600.0 * A2[i];
        }
        for (i = 0; i < 4; i++) { T[5 * i] += 8821612800.0; V[5 * i] += 17643225600.0; }
        mm4(A1, T, U);
    } else {
        const double b[14] = {64764752532480000.0, 32382376266240000.0, 7771770303897600.0,
                              1187353796428800.0, 129060195264000.0, 10559470521600.0,
                              670442572800.0, 33522128640.0, 1323241920.0, 40840800.0,
                              960960.0, 16380.0, 182.0, 1.0};
        /* U = A [A6 (b13 A6 + b11 A4 + b9 A2) + b7 A6 + b5 A4 + b3 A2 + b1 I]
         * V =    A6 (b12 A6 + b10 A4 + b8 A2) + b6 A6 + b4 A4 + b2 A2 + b0 I */
        for (i = 0; i < 16; i++) {
            W[i] = b[13] * A6[i] + b[11] * A4[i] + b[9] * A2[i];
            T[i] = b[7] * A6[i] + b[5] * A4[i] + b[3] * A2[i];
            Q[i] = b[12] * A6[i] + b[10] * A4[i] + b[8] * A2[i];
            R[i] = b[6] * A6[i] + b[4] * A4[i] + b[2] * A2[i];
        }
        for (i = 0; i < 4; i++) { T[5 * i] += b[1]; R[5 * i] += b[0]; }
        mm4(A6, Q, V);
        for (i = 0; i < 16; i++) V[i] += R[i];
        mm4(A6, W, Q);
        for (i = 0; i < 16; i++) T[i] += Q[i];
        mm4(A1, T, U);
    }
    pade_solve(V, U, R);
    for (i = 0; i < 16; i++) R[i] *= 2.0;
    for (i = 0; i < 4; i++) R[5 * i] += 1.0;
}

/* (e^y - e^x) / (y - x), e^x when x == y, without cancellation for y ~ x. */
static double exp_divdiff(double x, double y)
{
    double d = y - x;
    if (d == 0.0) return sq_exp(x);
    if (fabs(d) < 1.0) {
        double hd = 0.5 * d;
        return sq_exp(x + hd) * (sq_sinh(hd) / hd);
    }
    return (sq_exp(y) - sq_exp(x)) / d;
}

int sq_expm4(const double a[16], double out[16])
{
    double A[16], A2[16], A4[16], A6[16], A8[16], R[16], T[16];
    int i, j, m, s, extra = 0, lower = 0, upper = 0;
    double nrm;

    for (i = 0; i < 16; i++) {
        if (!isfinite(a[i])) {
            for (j = 0; j < 16; j++) out[j] = NAN;
            return -1;
        }
        A[i] = a[i];
    }
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++)
            if (A[4 * i + j] != 0.0) { if (i > j) lower = 1; else if (j > i) upper = 1; }

    if (!lower && !upper) {                       /* diagonal (also the zero matrix) */
        for (i = 0; i < 16; i++) out[i] = 0.0;
        for (i = 0; i < 4; i++) out[5 * i] = sq_exp(A[5 * i]);
        for (i = 0; i < 4; i++) if (!isfinite(out[5 * i])) return -1;
        return 0;
    }

    /* Far outside the design range (||A||_1 > 2^50) scale first so that the power-norm
     * estimates cannot overflow; the extra halvings are squared back below.  Never taken
     * for ||A||_1 <= 2^50, where the choice of (m, s) is exactly scipy's. */
    nrm = norm1_4(A);
    if (nrm > 1125899906842624.0) {
        extra = (int)ceil(sq_log2(nrm)) - 50;
        for (i = 0; i < 16; i++) A[i] = ldexp(A[i], -extra);
    }

    pick_pade(A, A2, A4, A6, A8, &m, &s);
    if (s != 0)                                   /* scaling by powers of 2 is exact */
        for (i = 0; i < 16; i++) {
            A[i] = ldexp(A[i], -s);
            A2[i] = ldexp(A2[i], -2 * s);
            A4[i] = ldexp(A4[i], -4 * s);
            A6[i] = ldexp(A6[i], -6 * s);
        }
    pade_eval(m, A, A2, A4, A6, A8, R);
    s += extra;

    if (s != 0) {
        if (lower && upper) {
            for (i = 0; i < s; i++) { mm4(R, R, T); for (j = 0; j < 16; j++) R[j] = T[j]; }
        } else {
            /* triangular: diagonal and first off-diagonal from the original entries */
            int lvl;
            for (i = 0; i < 4; i++) R[5 * i] = sq_exp(ldexp(a[5 * i], -s));
            for (lvl = s - 1; lvl >= 0; lvl--) {
                mm4(R, R, T);
                for (j = 0; j < 16; j++) R[j] = T[j];
                for (i = 0; i < 4; i++) R[5 * i] = sq_exp(ldexp(a[5 * i], -lvl));
                for (i = 0; i < 3; i++) {
                    int p = upper ? 5 * i + 1 : 5 * i + 4;   /* (i, i+1) or (i+1, i) */
                    R[p] = exp_divdiff(ldexp(a[5 * i], -lvl), ldexp(a[5 * i + 5], -lvl)) *
                           ldexp(a[p], -lvl);
                }
            }
        }
    }
    if (lower != upper)                           /* exact zeros off the triangle */
        for (i = 0; i < 4; i++)
            for (j = 0; j < 4; j++)
                if ((upper && i > j) || (lower && j > i)) R[4 * i + j] = 0.0;

    for (i = 0; i < 16; i++) out[i] = R[i];
    for (i = 0; i < 16; i++) if (!isfinite(out[i])) return -1;
    return 0;
}

int sq_exponential_coefficients(int n, const double *m, const double *c, const double *k,
                                const double *phi, double h, double *coef, double *Ga,
                                double *Gb)
{
    double X[16], M[16];
    double ga = 0.0, gb = 0.0;
    int i, r;

    if (n < 0 || !Ga || !Gb) return -1;
    if (!isfinite(h) || !(h > 0.0)) return -1;
    if (n > 0 && (!m || !c || !k || !phi || !coef)) return -1;
    for (i = 0; i < n; i++) {
        if (!isfinite(m[i]) || !isfinite(c[i]) || !isfinite(k[i]) || !isfinite(phi[i]))
            return -1;
        if (!(m[i] > 0.0) || k[i] < 0.0 || c[i] < 0.0) return -1;
    }
    for (i = 0; i < n; i++) {
        for (r = 0; r < 16; r++) M[r] = 0.0;
        M[1] = h;
        M[4] = -(k[i] / m[i]) * h;
        M[5] = -(c[i] / m[i]) * h;
        M[6] = h / m[i];
        M[11] = 1.0;
        if (sq_expm4(M, X) != 0) return -1;
        {
            const double p = phi[i];
            const double e11 = X[0], e12 = X[1], e21 = X[4], e22 = X[5];
            const double gaq = X[2], gav = X[6], gbq = X[3], gbv = X[7];
            const double vals[12] = {e11, e12, e21, e22,
                                     (gaq - gbq) * p, gbq * p, (gav - gbv) * p, gbv * p,
                                     p * e21, p * e22, c[i], p};
            for (r = 0; r < 12; r++) {
                if (!isfinite(vals[r])) return -1;
                coef[r * n + i] = vals[r];
            }
            ga += vals[6] * p;
            gb += vals[7] * p;
        }
    }
    if (!isfinite(ga) || !isfinite(gb)) return -1;
    *Ga = ga;
    *Gb = gb;
    return 0;
}
