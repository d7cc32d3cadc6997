/* Creep forces from longitudinal and lateral creepage and spin, with falling friction: the combined
 * law of Shen, Hedrick and Elkins (1983), the field's closed form that extends this model's lateral
 * law (sq_law.h) to the three creepages, and reduces to it exactly for pure lateral creepage.
 *
 * Kalker's linear theory (Table E.3 coefficients C11, C22, C23; G the shear modulus, a, b the
 * Hertz semi-axes, rolling and lateral):
 *     f11 = G a b C11,  f22 = G a b C22,  f23 = G (a b)^(3/2) C23,
 *     F'x = -f11 xi,    F'y = -f22 eta - f23 phi,     F' = sqrt(F'x^2 + F'y^2),
 * saturated by the cubic of Shen-Hedrick-Elkins with the falling friction of the model,
 *     mu_sat(r) = mu0 (1 - lambda exp(-kappa / r)),  r = sqrt(xi^2 + eta^2),
 *     u = F' / (mu_sat N),  F = mu_sat N (u - u^2/3 + u^3/27) (u < 3), mu_sat N (u >= 3),
 *     (Fx, Fy) = (F / F') (F'x, F'y).
 * xi [-] longitudinal creepage, eta [-] lateral creepage, phi [1/m] spin creepage, N [N]. For
 * xi = phi = 0 the result is the lateral law's, F_y = -N mu(eta) (sq_friction), to the last bit. Why
 * this law: it is closed-form and cheap (one square root more than the lateral law), it keeps the
 * paper's law and numbers where the new creepages are 0, and its small-creepage limit is Kalker's;
 * Polach's method or FASTSIM with a local falling law are the candidates where spin dominates.
 * In the wheel's dynamics as sq_law.h's sq_law_d: the lateral force at the held xi and phi (the same law,
 * with its derivatives in eta for the step's Newton solve).
 */
#ifndef SQ_CREEP_H
#define SQ_CREEP_H

/* (Fx, Fy) [N] of the combined law above; returns 0, or -1 for bad input (non-finite creepages,
 * N < 0, f11 / f22 / f23 < 0 or non-finite, mu0 <= 0). N = 0 gives no force. */
int sq_creep_forces(double f11, double f22, double f23, double xi, double eta, double phi, double normal_load,
                    double mu0, double kappa, double lam, double *fx, double *fy);

#endif
