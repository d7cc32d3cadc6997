/* Monitor outputs of the co-simulation from the 20 kHz record of block means of u_dot.
 *
 * Squeal frequency: the largest line above f_min of the Hann-windowed power spectrum
 *     P_k = |sum_j (x_j - mean x) w_j e^(-2 pi i j k / n)|^2,  w_j = 1/2 - 1/2 cos(2 pi j / (n - 1)),
 * refined by the vertex of the parabola through the log powers of three lines (Gaussian
 * interpolation): f = (k + d) fs / n,  d = (a - c) / (2 (a - 2b + c)).
 *
 * Sound power (radiation.py, Thompson's modal approach): per line k at f_k = k fs / n,
 *     W = sum_k w_k P_k,  w_k = rho0 c0 S R(f_k) W_A(f_k) s_k / (sinc^2(f_k / fs) P_ref),
 *     R(f) = sum_i sigma_i(f) g_i |H_i|^2 / |Y|^2,  H_i = i w Phi_i / (m_i (w_i^2 - w^2 + 2 i xi_i w_i w)),
 *     Y = sum_i Phi_i H_i,  sigma_i = 1 / (1 + (f_c,n / f)^p),  f_c,n = (n + 1) c0 / (2 pi a),
 *     g_i = m_i / M_w (Phi_i^2 for a rigid wheelset mode), W_A the A-weighting (IEC 61672-1,
 *     1 for L_W), lines outside the 50 Hz - 10 kHz third-octave bands (IEC 61260) weigh 0,
 *     s_k = 2 / (n sum w_j^2) (halved at k = 0 and, n even, at k = n/2) the power scaling of
 *     the Hann window, and 1/sinc^2 undoes the 50 us block mean.
 *     L = 10 log10(W) dB re 1 pW, floored at 0.
 * Mode families from the names: "mLn" axial (p = 2n + 4), "mRn" radial and "mCn"
 * circumferential (p = 2n + 2), "WS*" rigid (n = 0, p = 4), anything else axial with n = 0.
 * The radiation constants (rho0, c0, M_w, a, S) come with sq_radiation_params: in the FMU the
 * parameters air_density, sound_speed, wheel_mass, wheel_radius and hub_radius (S = 2 pi
 * (a^2 - a_hub^2), the variable table's defaults); in the library radiation.RadiationParameters,
 * whose per-mode shares, efficiencies, families and A-weighting are these functions.
 */
#ifndef SQ_MONITOR_H
#define SQ_MONITOR_H

/* The bands of the monitor: 50 Hz (x = -13) to 10 kHz (x = 10). */
#define SQ_RADIATION_BAND_X_LO (-13)
#define SQ_RADIATION_BAND_X_HI 10
#define SQ_RADIATION_MAX_MODES 2000

typedef struct {
    double rho0;        /* air density [kg/m^3] */
    double c0;          /* speed of sound [m/s] */
    double wheel_mass;  /* M_w [kg] */
    double radius;      /* a, the wheel's radius [m] */
    double area;        /* S, the radiating area [m^2] */
    int band_x_lo, band_x_hi;   /* third-octave bands x: nominal 1000 * 10^(x/10) Hz */
} sq_radiation_params;

/* 1/2 - 1/2 cos(2 pi j / (n - 1)), numpy.hanning. */
void sq_hann(int n, double *w);

/* Frequency [Hz] of the largest line at or above f_min of power[0..nl) (line spacing df): its
 * Gaussian interpolation with its two neighbours where it is a local maximum of them (within half a
 * line of it), else the line's own frequency; 0 when no line there has power. */
double sq_peak_frequency(const double *power, int nl, double df, double f_min);

/* Weights wz (L_W) and wa (L_WA) of the n/2 + 1 lines of an n-sample window at fs [Hz], for a
 * base of nm modes (names may be NULL: all axial, n = 0). Returns 0, or -1 for bad input. */
int sq_radiation_weights(int nm, const char *const *names, const double *freq_hz, const double *zeta,
                         const double *mass, const double *phi, const double *area, const sq_radiation_params *rp,
                         int n, double fs, double *wz, double *wa);

/* The part of those weights that does not depend on phi, for a base whose contact point moves
 * (1 + (n/2 + 1)(3 nm + 2) doubles): sum_j w_j^2, then per line k 10^(A(f_k)/10), the block mean's
 * sinc(f_k / fs) and the modes' a_i, b_i and c_i (H_i = phi_i (a_i + i b_i), sigma_i |H_i|^2 = phi_i^2
 * c_i; 0 outside the bands), so that the weights at a new phi take three sums per line and no
 * division. Returns 0, or -1 for bad input. */
int sq_radiation_line_table(int nm, const char *const *names, const double *freq_hz, const double *zeta,
                            const double *mass, const sq_radiation_params *rp, int n, double fs, double *table);

/* sq_radiation_weights with such a table (NULL: computed on the way), the same numbers. */
int sq_radiation_weights_table(int nm, const char *const *names, const double *freq_hz, const double *zeta,
                               const double *mass, const double *phi, const double *area,
                               const sq_radiation_params *rp, int n, double fs, const double *table, double *wz,
                               double *wa);

/* A-weighting A(f) of IEC 61672-1 [dB] (-inf at 0 Hz). */
double sq_a_weighting_db(double f);

/* sigma(f) = 1 / (1 + (f_c,n / f)^p) of a mode of family kind with nd nodal diameters; 0 at f <= 0. */
double sq_radiation_efficiency(int kind, int nd, double f, double c0, double radius);

/* g_i = <psi_i^2>: m_i / M_w, Phi_i^2 for a rigid wheelset mode. */
double sq_radiation_surface_share(int kind, double mass, double phi, double wheel_mass);

/* The g_i the monitor uses: with the base's radiation_area A_i >= 0 [m^2 per unit modal coordinate^2]
 * (the mode's own radiation at its frequency f_i, wheel/radiation.py), g_i = A_i / (S sigma_i(f_i)), so
 * that rho0 c0 S sigma_i(f) g_i is rho0 c0 A_i at f_i and keeps the formula's shape sigma_i(f) / sigma_i(f_i)
 * around it (0 where sigma_i(f_i) = 0); without one (area < 0 or NaN), sq_radiation_surface_share. The
 * area arrays of the functions above are such A_i per mode (NULL: none). */
double sq_radiation_mode_share(int kind, int nd, double freq_hz, double mass, double phi, double area,
                               const sq_radiation_params *rp);

/* At f [Hz]: num[i] = sigma_i g_i |H_i|^2 per mode; returns |Y|^2 (so the share of mode i per
 * unit mean-square contact velocity is rho0 c0 S num[i] / |Y|^2). */
double sq_radiation_share(int nm, const int *kind, const int *nd, const double *g, const double *freq_hz,
                          const double *zeta, const double *mass, const double *phi, const sq_radiation_params *rp,
                          double f, double *num);

/* Mode family of a name: *kind 0 axial, 1 radial, 2 circumferential, 3 rigid; *nd nodal diameters. */
void sq_mode_family(const char *name, int *kind, int *nd);

#endif
