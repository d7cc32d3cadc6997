/* The data of the step loop, shared by the schemes' files (sq_step.c: newmark and exponential;
 * sq_hermite.c: the Hermite hold) and their callers: the coefficient block's size, the loop
 * scalars, the status and scheme codes, and the loop record. Types only: no function, no .c of
 * its own, so that both loop files include it without depending on each other (the equations
 * are in sq_step.h). */
#ifndef SQ_LOOP_H
#define SQ_LOOP_H

#define SQ_COEF_ROWS 21

/* The longitudinal creepage and spin a step holds (the wheel's inputs longitudinal_creepage [-] and
 * spin_creepage [1/m]), normalized by the load: xi, ax = (f11 / N) xi, by = (f23 / N) phi; on = 0 when
 * both are 0 (the lateral law, bit for bit; sq_law.h). */
typedef struct { double xi, ax, by; int on; } sq_creep_in;

/* The rail's states a step carries beside the wheel's modes (sq_rail.h: the equations, the rows of
 * coef, the scalars s); NULL in sq_loop.rail: a rigid rail, the loops' arithmetic unchanged. */
#define SQ_RAIL_ROWS 20
enum { SQR_GA, SQR_GB, SQR_GDA, SQR_GDB, SQR_S, SQR_LA, SQR_LDA, SQR_LB, SQR_LDB, SQR_LEN };
typedef struct {
    int nr;              /* blocks */
    double d;            /* the mobility's feedthrough [m/(N s)] */
    const double *coef;  /* sq_rail_len(nr): groups of four blocks (sq_rail_loop.h) */
    double *q, *v;       /* the blocks' states (sq_rail_state_len(nr) each, the pad lanes 0), the caller's */
    double s[SQR_LEN];   /* the step's sums of the rows (sq_rail_coefficients) */
} sq_rail_loop;

enum { SC_W, SC_F, SC_WPREV, SC_CV2, SC_WT, SC_DT, SC_WC, SC_DC, SC_STEP, SC_RECIDX,
       SC_BCOUNT, SC_BSUM, SC_BSQ, SC_RPOS, SC_RFILLED, SC_STATUS, SC_NEWTON, SC_MAXIT,
       SC_FAILSTEP, SC_U, SC_RSUM, SC_FPREV, SC_FPREV2, SC_FD, SC_HIST, SC_PN, SC_LOST, SC_PD, SC_J0, SC_J1, SC_J2, SC_J3, SC_HAVEJ, SC_LEN };
/* SC_PN, SC_LOST, SC_PD, SC_J0-3, SC_HAVEJ: the coupled contact's (sq_normal.h) modal normal force
 * P = -(N - N0) [N] held at the step, the steps taken out of contact (N = 0), the Hermite scheme's rate dP/dt
 * [N/s], and its solve's inverse Jacobian (kept in the state, so that a run does not depend on how it is cut
 * into communication steps) with its flag; 0 and unused without it. */

enum { SQ_OK = 0, SQ_NONFINITE = 1, SQ_NOCONVERGE = 2, SQ_NOPACK = 3, SQ_NOSCHEME = 4 };

/* The rail under the coupled contact (sq_normal.h, "On a rail"): nr unit-mass blocks of the rail's lateral and
 * vertical mobilities, each driven by its direction's share of the force on the rail (sq_normal_rail_rows fills
 * coef); NULL in sq_normal_loop.rail: the rigid rail, the loops unchanged. */
#define SQ_NRAIL_ROWS 20
typedef struct {
    int nr;               /* blocks, both directions */
    const double *coef;   /* SQ_NRAIL_ROWS x nr, row r of block j at coef[r nr + j] (sq_normal.h) */
    double *q, *v;        /* the blocks' states (nr each), the caller's */
    double ftt, ftn;      /* the feedthroughs' sums [m/(N s)]: the relative w gains ftt F + ftn P */
} sq_nrail_loop;

/* The coupled contact a step carries (sq_normal.h: the equations; sq_normal_setup fills it); NULL in
 * sq_loop.normal: the lateral contact alone, the loops unchanged. */
typedef struct {
    int n;
    const double *unit;      /* the scheme's block at phi = 1 (rows 0-7 used), the caller's */
    double *pt, *pn;         /* the lateral and normal shapes at the contact (n each), the caller's */
    double n0, delta0, c_h, u_st;   /* the held load [N], its Hertz approach [m], N = c_h delta^1.5, u_st [m] */
    double Att, Atn, Bnt, Bnn;      /* the step's sums (sq_normal.h) */
    int hermite;                    /* the Hermite hold's step (its sums below; m, c, k the base's) */
    const double *m, *c, *k;
    double A[4], B[4], C[4], D[4];  /* w', e', de'/dt, dw'/dt per end force and rate (F', P', Fd', Pd') */
    const sq_nrail_loop *rail;      /* the rail under the contact (sq_normal_add_rail); NULL: rigid */
} sq_normal_loop;
enum { SQ_SCHEME_NEWMARK = 0, SQ_SCHEME_EXPONENTIAL = 1, SQ_SCHEME_HERMITE = 2 };
enum { SQ_SIMD_PORTABLE = 0, SQ_SIMD_AVX2 = 1 };

/* sc[SC_FPREV], sc[SC_FPREV2] (the two previous contact forces) are kept by the exponential
 * branch only (0 for newmark). With the exponential scheme the recorded u = Phi Q is summed
 * inside the mode loop in the same four lanes as sq_dot (bit-identical to it).
 *
 * Everything the loop needs, arrays and floats only. rec (3 x rec_cap: u, w, F), recm
 * (rec_cap x n modal velocities) and ring (2 x ring_len block means of w and w^2) are optional
 * (NULL / 0). */
typedef struct {
    int n;
    const double *coef;
    double Ga, Gb, h;
    int scheme;
    double mu0, kappa, lam;
    const sq_rail_loop *rail;   /* the rail's states (sq_rail.h); NULL: rigid rail */
    const sq_normal_loop *normal;   /* the coupled contact (sq_normal.h); NULL: lateral only */
    double *recn;   /* with normal and rec: 2 x rec_cap, the normal load N [N] and e [m] of each recorded step */
    sq_creep_in ci; /* the longitudinal creepage and spin the steps hold (sq_law.h; on = 0: the lateral law) */
    double *Q, *V, *sc;
    long long rec_every, rec_cap;
    double *rec, *recm;
    long long blk_len, ring_len;
    double *ring;
    int simd;   /* SQ_SIMD_*: the code path of the mode loop (sq_simd_choice() at set-up; 0 portable) */
    double *pk; /* the Hermite loop's coefficients in blocks of four modes (sq_loop_pack; sq_pack_len(n)
                 * doubles owned by the caller); required by the hermite scheme, unused by the others */
    double hs[7];   /* the Hermite step's scalars of the coefficients, S, Gda, Gdb, La, Lda, Lb, Ldb
                     * (sq_hermite.c), summed by sq_loop_pack rather than at every sq_advance */
} sq_loop;

/* The Hermite loop reads coefficient rows 0-17 of four modes at a time from one block: pk holds,
 * for modes 4b..4b+3, rows 0..17 as 18 x 4 doubles (block b at pk + 72 b; the modes past n of the
 * last block are 0). One pointer with constant offsets instead of eighteen row pointers: the
 * loop's addresses fit the registers (7 % faster on 0L2) and the arithmetic is the same, lane for
 * lane (bit-identical to the row-major loop it replaced). Pack again whenever coef changes:
 * sq_loop_move_contact does. sq_loop_pack also sums the step's constant scalars into L->hs. */
#define SQ_PACK_ROWS 18
static inline long long sq_pack_len(int n) { return (long long)SQ_PACK_ROWS * 4 * ((n + 3) / 4); }

#endif
