/* The exponential scheme with a cubic Hermite hold of the contact force (sq_hermite.c; the
 * equations at its top): its coefficients, the phi functions they are made of, the packing of the
 * coefficients the loop reads, and the loop itself in both SIMD code paths. sq_step.c dispatches
 * to it; it depends on nothing of sq_step.c (the loop's data: sq_loop.h). */
#ifndef SQ_HERMITE_H
#define SQ_HERMITE_H
#include "sq_loop.h"

/* Pack L's coefficient block for the Hermite loop (sq_loop.h, SQ_PACK_ROWS) and sum the step's
 * constant scalars into L->hs: again whenever L->coef changes (sq_loop_move_contact does). */
void sq_loop_pack(sq_loop *L);

/* Coefficients of the Hermite-hold scheme (sq_hermite.c; called by sq_coefficients). */
int sq_hermite_coefficients(int n, const double *m, const double *c, const double *k, const double *phi, double h,
                            double *coef, double *Ga, double *Gb);

/* h phi_j(A h) b, j = 1..4 (out[j-1][0..1]: q and v components) and E = exp(A h) (row-major) of one
 * mode (m, c, k) at step h, by Taylor series of the balanced, scaled matrix and doubling
 * (sq_hermite.c). Returns 0, or -1 for bad input. */
int sq_phi_functions(double m, double c, double k, double h, double E[4], double out[4][2]);

/* The Hermite-hold loop, in both code paths (the AVX2 one where sq_step_impl.h has it). */
long long sq_advance_hermite(const sq_loop *L, long long nsteps, double s0, double inv_v, double load, double f22,
                             double fref);
long long sq_advance_hermite_avx2(const sq_loop *L, long long nsteps, double s0, double inv_v, double load,
                                  double f22, double fref);

#endif
