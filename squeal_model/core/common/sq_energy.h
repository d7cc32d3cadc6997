/* The power balance of a run, the diagnostic of every run of the library and every FMU
 * (docs/model.md §8), relative to the quasi-static state Q_st:
 *
 *     E = 1/2 sum_i (m_i V_i^2 + k_i (Q_i - Q_st,i)^2)                      [J]
 *     E(T) - E(0) = W - D,   W = int (F - F_st) u_dot dt,   D = int Q_d^T C Q_d dt
 *     residual = |dE - (W - D)| / max(|W|, |D|, |dE|, E_floor)              [-]
 *     E_floor = max(1e-10 E_st, 1e-300),  E_st = 1/2 sum_i k_i Q_st,i^2
 *
 * (flows below E_floor are round-off of the absolute-form integration). Sums over the modes
 * run in 4 fixed lanes, as everywhere in the core, so every build rounds alike. And the text
 * of the step loop's failure statuses (sq_step.h: 1 non-finite state, 2 no convergence).
 */
#ifndef SQ_ENERGY_H
#define SQ_ENERGY_H

double sq_energy(int n, const double *m, const double *k, const double *Q, const double *V, const double *q_ref);
double sq_energy_floor(int n, const double *k, const double *q_ref);
double sq_energy_residual(double dE, double W, double D, double floor);
const char *sq_status_text(int status);

#endif
