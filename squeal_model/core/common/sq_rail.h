/* The rail under the contact in the time step (issue 29): its fitted mobility as states beside the
 * wheel's modes, in every scheme (sq_step.h, sq_hermite.c).
 *
 * The rail's velocity at the contact under the force on it, P = -F (F the lateral force on the
 * wheel), is the fitted mobility (squeal_model/track/fit.py, RailStates.dc_free)
 *     v_r = Y(s) P,   Y(s) = d + sum_k r_k / (s - p_k),
 * written as second-order blocks of unit mass, each driven by P (squeal_model/track/blocks.py):
 *     q_j'' + c_j q_j' + k_j q_j = P,     v_r = d P + sum_j (a_j q_j + b_j q_j'),
 *   a complex pole pair p, conj p with residue r: k = |p|^2, c = -2 Re p, a = -2 Re(r conj p), b = 2 Re r;
 *   a real pole p with residue r: k = 0, c = -p, a = 0, b = r (q_j' then obeys q_j'' = -c q_j' + P).
 * The creepage takes the relative velocity w = Phi V - v_r. Each block is stepped by the wheel's
 * own scheme (the coefficients of sq_coefficients at m = 1, phi = 1), so with the force held as the
 * scheme holds it the rail's part of the new w is linear in the end forces (and, in the Hermite
 * scheme, the end force rates) like the wheel's:
 *     w' = [H + Hr] + [Ga + Ga_r] F_n + [Gb + Gb_r] F_{n+1} (+ the rate terms),
 *     Hr = sum_j (alpha_q (E x_j)_q + alpha_v (E x_j)_v),   alpha = -(a_j, b_j),
 *     Ga_r = -sum_j (alpha_q g0_q + alpha_v g0_v),   Gb_r = -sum_j (alpha_q g1_q + alpha_v g1_v) + d,
 * still one scalar equation per step (sq_law.h). In the Hermite scheme the contact acceleration
 * gains wd_r = S_r F - L_r(x) + d Fd with S_r = sum_j b_j, L_r = sum_j (lk q + lc v), lk = alpha_v k,
 * lc = alpha_v c - alpha_q: the sums S, La, Lda, Lb, Ldb gain the rail's, Ldb less d.
 * The power balance stays the wheel's: its power is F Phi V = F (w - d F - sum alpha x).
 *
 * Rows of one block (in lane j & 3 of group j / 4, sq_rail_loop.h): 0-3 E (the block's step map), 4 g0_q, 5 g1_q, 6 g0_v,
 * 7 g1_v (times -1: the force on the rail is -F), 8-11 the Hermite rate weights d0_q, d1_q, d0_v,
 * d1_v (times -1; 0 in the other schemes), 12-13 the free response (alpha_q E11 + alpha_v E21,
 * alpha_q E12 + alpha_v E22), 14-15 L's (lk E11 + lc E21, lk E12 + lc E22), 16-17 alpha_q, alpha_v,
 * 18-19 lk, lc. The step's own functions are inline in sq_rail_loop.h (the loops include that alone;
 * sq_rail.c, which builds the coefficients with sq_step.c's, is not theirs to call).
 */
#ifndef SQ_RAIL_H
#define SQ_RAIL_H
#include <stddef.h>

#include "sq_loop.h"

/* The block rows and sums of L (sq_loop.h's sq_rail_loop) for scheme at step h from the blocks
 * (nr of c [1/s], k [1/s^2], a [m/(N s^2)], b [m/(N s)]) and the feedthrough d [m/(N s)]; coef holds
 * sq_rail_len(nr) doubles, in groups of four blocks (sq_rail_loop.h). Returns 0, or -1 for bad input (c < 0, k < 0, a non-finite value). */
int sq_rail_coefficients(int scheme, int nr, const double *c, const double *k, const double *a, const double *b,
                         double d, double h, double *coef, double s[SQR_LEN]);

/* The blocks' unit rows at step h (sq_coefficients at m = 1, phi = 1: SQ_COEF_ROWS x nr doubles into unit) of the
 * nr blocks (c [1/s], k [1/s^2]): the coupled contact's rail (sq_normal.h, "On a rail"); 0, or -1 for bad input
 * or no memory. */
int sq_rail_unit(int scheme, int nr, const double *c, const double *k, double h, double *unit);

/* The blocks at rest under the constant force F on the wheel (P = -F): k > 0, q = -F / k, q' = 0;
 * k = 0, q = 0, q' = -F / c (q, v: nr each; the pad lanes are the caller's, 0). */
void sq_rail_rest(int nr, const double *c, const double *k, double F, double *q, double *v);

#include "sq_rail_loop.h"

#endif
