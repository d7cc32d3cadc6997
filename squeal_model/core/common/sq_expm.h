/* Matrix exponential (4x4) and the exponential first-order-hold step coefficients of a
 * modal base.  C99, no globals, no allocation, no dependency but <math.h>.
 * The derivation and the algorithm are described at the top of sq_expm.c. */
#ifndef SQ_EXPM_H
#define SQ_EXPM_H

#ifdef __cplusplus
extern "C" {
#endif

/* Dense 4x4 matrix exponential (row-major), scaling and squaring with a [13/13] Pade
 * approximant (Higham 2005, with the degree/scaling choice of Al-Mohy & Higham 2009 that
 * scipy.linalg.expm uses; lower degrees 3, 5, 7, 9 when they suffice).  Returns 0, or -1
 * for a non-finite input (out is then filled with NaN) or a result that overflows.
 * a and out may be the same array. */
int sq_expm4(const double a[16], double out[16]);

/* Coefficient block of the exponential (first-order-hold) scheme for n modes, layout
 * (12, n) row-major, coef[r * n + i] for mode i:
 *   row 0 E11, 1 E12, 2 E21, 3 E22,
 *   row 4 Gamma0_q*Phi, 5 Gamma1_q*Phi, 6 Gamma0_v*Phi, 7 Gamma1_v*Phi,
 *   row 8 Phi*E21, 9 Phi*E22, 10 c, 11 Phi,
 * so that, with the modal force Phi_i F varying linearly over the step,
 *   q'_i = E11 q_i + E12 v_i + row4_i F_n + row5_i F_{n+1}
 *   v'_i = E21 q_i + E22 v_i + row6_i F_n + row7_i F_{n+1}
 * and the contact velocity w' = sum Phi_i v'_i = H + (*Ga) F_n + (*Gb) F_{n+1},
 *   H = sum_i (row8_i q_i + row9_i v_i),
 *   *Ga = sum_i row6_i Phi_i  (weight of the known force F_n: Gamma0 = Gamma_a - Gamma_b),
 *   *Gb = sum_i row7_i Phi_i  (weight of the unknown force F_{n+1}: Gamma1 = Gamma_b; >= 0).
 * Returns 0, or -1 when n < 0, a pointer is NULL (coef, m, c, k, phi may be NULL for
 * n = 0), an input is not finite, h <= 0, some m <= 0, k < 0 or c < 0 (all checked before
 * anything is written), or -1 when a coefficient overflows (coef may then be partly
 * written; *Ga, *Gb are not). */
int sq_exponential_coefficients(int n, const double *m, const double *c, const double *k,
                                const double *phi, double h, double *coef, double *Ga,
                                double *Gb);

#ifdef __cplusplus
}
#endif

#endif /* SQ_EXPM_H */
