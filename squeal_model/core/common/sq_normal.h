/* The contact in its normal and lateral directions in the time step (issue 28 item 2): the wheel's
 * modes driven by the lateral creep force and by the nonlinear Hertz normal force, loss of contact
 * allowed (docs/mode_coupling.md, "In the time step").
 *
 * At the contact angle the modes have the lateral shape phi_t and the normal shape phi_n (the
 * direction out of the wheel, into the rail). The wheel's normal motion into the rail is
 * e = phi_n Q - u_st, measured from the quasi-static point (u_st = phi_n Q_st, Q_st = phi_t F_st / K),
 * so that the normal load at that point is the held normal load N0 (the model's input):
 *     N(e) = c_H max(delta0 + e, 0)^(3/2),   c_H = N0 / delta0^(3/2)   (Hertz; delta0 = sq_hertz_normal at N0)
 *     M Q'' + C Q' + K Q = phi_t F + phi_n P,   P = -(N(e) - N0)        (the static load balanced outside),
 *     F = -N mu(s0 + w inv_v),  w = phi_t Q',  with the law at the load N(e): f22 ~ N^(2/3), f11 ~ N^(2/3),
 *     f23 ~ N (sq_contact.h, sq_creep.h), F = 0 out of contact.
 * N = 0 is loss of contact: no normal and no creep force until the wheel comes back (the steps out of
 * contact are counted, SC_LOST).
 *
 * Each step is the scheme's linear map of each mode with the forces held as the scheme holds them
 * (newmark and exponential: x' = P x + g0 f_n + g1 f_{n+1}, sq_step.h), now with the modal force
 * f = phi_t F + phi_n P. The end values of the two contact unknowns are then linear in the end forces,
 *     w' = w_f + A_tt F' + A_tn P',     e' = e_f + B_nt F' + B_nn P',
 *     A_tt = sum phi_t^2 g1_v,  A_tn = sum phi_t phi_n g1_v,  B_nt = sum phi_n phi_t g1_q,  B_nn = sum phi_n^2 g1_q,
 * (w_f, e_f the free parts: the start state and the start forces), two nonlinear equations in (w', e')
 * solved by Newton's method with a backtracking line search on the scaled residual (the law's and
 * Hertz's kinks make the plain step cycle there). The Jacobian is exact but for dF/dN, a forward
 * difference in N (the root is the same; only the convergence rate depends on it). With phi_n = 0 the
 * normal equation is e' = 0 and the step is the lateral model's (to the solve's tolerance).
 *
 * The Hermite hold (sq_hermite.c: both forces cubic over the step through their end values and end rates,
 * x' = E x + cF0 f_n + cD0 fd_n + cF1 f_{n+1} + cD1 fd_{n+1}): the end rates are implicit too,
 *     Fd' = F_w dw'/dt + F_N N_e de'/dt,   Pd' = -N_e de'/dt,
 * with the contact accelerations dw'/dt = sum phi_t (f' - c v' - k q') / m and de'/dt = phi_n V' linear in the
 * four end unknowns z = (F', P', Fd', Pd') (the sums A, B, C, D of sq_normal_loop: w', e', de'/dt, dw'/dt per
 * unknown). At given (w', e') the law gives F', P', F_w, F_N (a forward difference in N) and N_e, and the
 * rates solve a 2 x 2 linear system; the residuals of w' and e' are then solved by Newton's method with a
 * forward-difference Jacobian and the same backtracking. After a reset or an input change (sc[SC_HIST] = 0)
 * the start rates come from the state. Setting up with the Hermite scheme needs the base's m, c, k; a loop
 * set up without them reports SQ_NOSCHEME for it. The loop is plain scalar code (no four-lane SIMD).
 *
 * On a rail (issue 29 item 4; the same equations as hb/coupled_rail.py's): the contact frame is
 * t = (cos beta, -sin beta), n = (-sin beta, -cos beta) in (lateral y, vertical z up), and the rail takes
 * p = -(F t + P n). Each direction d has its fitted, dc-free mobility as unit-mass blocks (sq_rail.h's form,
 * track/blocks.py): q_j'' + c_j q_j' + k_j q_j = p_d, v_d = sum (a_j q_j + b_j q_j') + d_d p_d, and the
 * displacement u_d = sum (au_j q_j + bu_j q_j') (RailBlocks.state_space's cu: a pair au = b - a c / k,
 * bu = -a / k; a real block au = 0, bu = -b / c). The contact's unknowns become relative:
 *     w = phi_t V - sum_d t_d v_d,    e = phi_n Q - sum_d n_d u_d - u_st,
 * so each block j of direction d is driven by f_j = gt F + gn P (gt = -t_d, gn = -n_d) and adds
 * ow . x_j to w (ow = -t_d (a, b)) and oe . x_j to e (oe = -n_d (au, bu)); the feedthroughs add
 * ftt F + ftn P to w (ftt = sum t_d^2 d_d, ftn = sum t_d n_d d_d). Each block is stepped by the wheel's scheme
 * (the unit block of sq_coefficients at m = 1, phi = 1), so w' and e' stay linear in the end unknowns: the
 * sums Att .. Bnn (and A, B, C, D of the Hermite hold, with de/dt and dw/dt of the blocks from their own
 * equations) gain the blocks' (sq_normal_add_rail), and the free parts theirs. u_st gains the blocks' e at
 * rest under the quasi-static force, so that N = N0 there. The power balance stays the wheel's: F phi_t V +
 * P phi_n V, phi_t V = w - ow . x - ftt F - ftn P.
 * Rows of block j (coef[r nr + j]): 0-3 E, 4 g0_q, 5 g1_q, 6 g0_v, 7 g1_v, 8-11 the Hermite weights d0_q,
 * d1_q, d0_v, d1_v (0 in the other schemes), 12 c, 13 k, 14 gt, 15 gn, 16-17 ow, 18-19 oe.
 */
#ifndef SQ_NORMAL_H
#define SQ_NORMAL_H

#include "sq_loop.h"

/* The coefficients and sums of sq_normal_loop from unit (the scheme's block at phi = 1, sq_coefficients:
 * rows 0-7 per mode, and 12-15 with the Hermite scheme), the modal m, c, k (the Hermite scheme's; NULL for
 * the others), phi_t, phi_n (n each, copied into pt, pn of N), the Hertz constants at the held load
 * (delta0 [m], n0 [N]) and u_st [m]. Returns 0, or -1 for bad input (n0 <= 0, delta0 <= 0, not finite). */
int sq_normal_setup(sq_normal_loop *N, int n, int scheme, const double *unit, const double *m, const double *c,
                    const double *k, const double *phi_t, const double *phi_n, double n0, double delta0, double u_st);

/* The normal load [N] at the state Q and the rail's (N(e), e = phi_n Q (+ the rail's oe . x) - u_st). */
double sq_normal_load(const sq_normal_loop *N, const double *Q);

/* The lateral creep force F [N] at contact velocity w and normal load nl, the held inputs (s0, inv_v, load,
 * f22: sq_contact_inputs) and L's law (the step's own function); 0 for nl <= 0. */
double sq_normal_force(const sq_loop *L, double w, double nl, double s0, double inv_v, double load, double f22);

/* The rows of R->coef (SQ_NRAIL_ROWS x nr, into coef) and R's feedthrough sums from the unit blocks (sq_rail_unit), the blocks
 * (c, k, a [m/(N s^2)], b [m/(N s)]; the first ny lateral, the rest vertical), the feedthroughs d_y, d_z
 * [m/(N s)] and the contact angle's cos and sin; R->nr, R->coef set (q, v are the caller's). 0, or -1 (not finite). */
int sq_normal_rail_rows(sq_nrail_loop *R, int nr, int ny, const double *unit, const double *c, const double *k,
                        const double *a, const double *b, double d_y, double d_z, double cb, double sb, double *coef);

/* N's sums with the rail R (after sq_normal_setup; N->rail = R); 0, or -1 (not finite). */
int sq_normal_add_rail(sq_normal_loop *N, const sq_nrail_loop *R);

/* The blocks at rest under the constant lateral force F on the wheel (P = 0): f = gt F, q = f / k (k > 0) or
 * v = f / c (k = 0); written into q, v where not NULL. Returns their e (the sum of oe . x). */
double sq_normal_rail_rest(const sq_nrail_loop *R, double F, double *q, double *v);

/* The relative contact velocity w of the state (V, the rail's states) at normal load nl and P = -(nl - N0): on a
 * rail w = phi_t V + ow . x + ftn P + ftt F(w), solved (sq_solve); without one phi_t V. */
double sq_normal_velocity(const sq_loop *L, const double *V, double nl, double P, double s0, double inv_v,
                          double load, double f22);

/* The wheel's lateral velocity phi_t V [m/s] at the relative one w and the forces F, P on a rail: w - ow . x - ftt F
 * - ftn P (the loops' bits: their record, the monitor's and the power balance's); w without one. */
double sq_normal_wheel_velocity(const sq_normal_loop *N, double w, double F, double P);

/* Advance nsteps with the coupled contact (called by sq_advance when L->normal is set). */
long long sq_advance_normal(const sq_loop *L, long long nsteps, double s0, double inv_v, double load, double f22,
                            double fref);

#endif
