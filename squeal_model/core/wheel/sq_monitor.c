/* Monitor outputs: peak frequency and sound power weights (equations in sq_monitor.h). */
#include "sq_monitor.h"
#include "sq_detmath.h"

#include <ctype.h>
#include <math.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define P_REF 1e-12

/* w_j = 0.5 - 0.5 cos(2 pi j / (n - 1)) of the Hann window of n samples (1 for n = 1), with the
 * FFT's platform-independent cosine: the window and the sum of its squares alike. */
static double hann_at(int j, int n)
{
    if (n == 1) return 1.0;
    double c, s;
    sq_cos_sin_2pi(j, n - 1, &c, &s);
    return 0.5 - 0.5 * c;
}

void sq_hann(int n, double *w)
{
    for (int j = 0; j < n; ++j) w[j] = hann_at(j, n);
}

double sq_peak_frequency(const double *power, int nl, double df, double f_min)
{
    int k0 = (int)ceil(f_min / df);
    if (k0 >= nl - 1) return 0.0;
    int k = k0;
    for (int j = k0 + 1; j < nl; ++j) if (power[j] > power[k]) k = j;
    if (!(power[k] > 0.0)) return 0.0;
    double d = 0.0;
    /* the Gaussian interpolation through the line and its neighbours, only where the line is a local
     * maximum of them (then |d| <= 1/2): the largest line at or above f_min can be the lowest one,
     * k0, with a larger neighbour below f_min, where the parabola's vertex lies anywhere (a negative
     * frequency, or far below f_min); that line is then reported at its own frequency */
    if (k > 0 && k < nl - 1 && power[k] >= power[k - 1] && power[k] >= power[k + 1]) {
        double a = sq_log(power[k - 1] > 1e-300 ? power[k - 1] : 1e-300);   /* the core's log: the same bits everywhere */
        double b = sq_log(power[k] > 1e-300 ? power[k] : 1e-300);
        double c = sq_log(power[k + 1] > 1e-300 ? power[k + 1] : 1e-300);
        double den = a - 2 * b + c;
        d = den != 0.0 ? 0.5 * (a - c) / den : 0.0;
    }
    return (k + d) * df;
}

void sq_mode_family(const char *name, int *kind, int *nd)
{
    *kind = 0; *nd = 0;
    if (!name) return;
    const char *p = name;
    if (isdigit((unsigned char)*p)) {
        while (isdigit((unsigned char)*p)) ++p;
        char letter = *p;
        if ((letter == 'L' || letter == 'R' || letter == 'C') && isdigit((unsigned char)p[1])) {
            const char *q = p + 1;
            int n = 0;
            while (isdigit((unsigned char)*q)) { n = n * 10 + (*q - '0'); ++q; }
            if (*q == 0) {
                *kind = letter == 'L' ? 0 : letter == 'R' ? 1 : 2;
                *nd = n;
                return;
            }
        }
    }
    if (toupper((unsigned char)name[0]) == 'W' && toupper((unsigned char)name[1]) == 'S') *kind = 3;
}

double sq_a_weighting_db(double f)
{
    double f2 = f * f;
    double ra = (12194.0 * 12194.0 * f2 * f2)
                / ((f2 + 20.6 * 20.6) * sqrt((f2 + 107.7 * 107.7) * (f2 + 737.9 * 737.9)) * (f2 + 12194.0 * 12194.0));
    return 20.0 * sq_log10(ra) + 2.0;
}

static double a_weight_power(double f) { return sq_pow(10.0, sq_a_weighting_db(f) / 10.0); }

double sq_radiation_efficiency(int kind, int nd, double f, double c0, double radius)
{
    if (!(f > 0.0)) return 0.0;
    double fc = (nd + 1) * c0 / (2.0 * M_PI * radius);
    int p = (kind == 0 || kind == 3) ? 2 * nd + 4 : 2 * nd + 2;
    return 1.0 / (1.0 + sq_powi(fc / f, p));
}

double sq_radiation_surface_share(int kind, double mass, double phi, double wheel_mass)
{
    return kind == 3 ? phi * phi : mass / wheel_mass;
}

double sq_radiation_mode_share(int kind, int nd, double freq_hz, double mass, double phi, double area,
                               const sq_radiation_params *rp)
{
    if (!(area >= 0.0)) return sq_radiation_surface_share(kind, mass, phi, rp->wheel_mass);
    const double s = sq_radiation_efficiency(kind, nd, freq_hz, rp->c0, rp->radius);
    return s > 0.0 && rp->area > 0.0 ? area / (rp->area * s) : 0.0;
}

/* The modes' terms at f that do not depend on phi: with w = 2 pi f, dr = m_i (w_i^2 - w^2),
 * di = 2 zeta_i m_i w_i w, den = dr^2 + di^2, the receptance H_i = i w phi_i / (dr + i di) is
 * phi_i (a_i + i b_i), a_i = w di / den, b_i = w dr / den, and sigma_i |H_i|^2 = phi_i^2 c_i,
 * c_i = sigma_i (a_i^2 + b_i^2). */
static void mode_terms(int nm, const int *kind, const int *nd, const double *freq_hz, const double *zeta,
                       const double *mass, const sq_radiation_params *rp, double f, double *a, double *b, double *c)
{
    const double w = 2.0 * M_PI * f;
    for (int i = 0; i < nm; ++i) {
        const double wi = 2.0 * M_PI * freq_hz[i];
        const double dr = mass[i] * (wi * wi - w * w), di = mass[i] * 2.0 * zeta[i] * wi * w;
        const double den = dr * dr + di * di;
        a[i] = w * di / den;
        b[i] = w * dr / den;
        c[i] = sq_radiation_efficiency(kind[i], nd[i], f, rp->c0, rp->radius) * (a[i] * a[i] + b[i] * b[i]);
    }
}

/* |Y|^2, Y = sum_i Phi_i H_i = sum_i p_i (a_i + i b_i) with p_i = Phi_i^2, and num_i = sigma_i g_i |H_i|^2
 * = gp_i c_i with gp_i = g_i Phi_i^2 (written to num unless NULL), their sum in *num_sum: three sums
 * over the modes in four lanes (mode i in lane i mod 4, reduced (l0 + l1) + (l2 + l3)), no division (a
 * contact point that moves recomputes only these, from the terms of a line table). */
static double share_terms(int nm, const double *a, const double *b, const double *c, const double *p,
                          const double *gp, double *num, double *num_sum)
{
    double r0 = 0.0, r1 = 0.0, r2 = 0.0, r3 = 0.0, q0 = 0.0, q1 = 0.0, q2 = 0.0, q3 = 0.0;
    double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
    int i = 0;
    for (; i + 4 <= nm; i += 4) {
        const double n0 = gp[i] * c[i], n1 = gp[i + 1] * c[i + 1], n2 = gp[i + 2] * c[i + 2], n3 = gp[i + 3] * c[i + 3];
        r0 += p[i] * a[i]; r1 += p[i + 1] * a[i + 1]; r2 += p[i + 2] * a[i + 2]; r3 += p[i + 3] * a[i + 3];
        q0 += p[i] * b[i]; q1 += p[i + 1] * b[i + 1]; q2 += p[i + 2] * b[i + 2]; q3 += p[i + 3] * b[i + 3];
        s0 += n0; s1 += n1; s2 += n2; s3 += n3;
        if (num) { num[i] = n0; num[i + 1] = n1; num[i + 2] = n2; num[i + 3] = n3; }
    }
    for (; i < nm; ++i) {   /* the last modes, in their lanes i mod 4 */
        const double ni = gp[i] * c[i], ra = p[i] * a[i], qb = p[i] * b[i];
        if ((i & 3) == 0) { r0 += ra; q0 += qb; s0 += ni; }
        else if ((i & 3) == 1) { r1 += ra; q1 += qb; s1 += ni; }
        else { r2 += ra; q2 += qb; s2 += ni; }
        if (num) num[i] = ni;
    }
    *num_sum = (s0 + s1) + (s2 + s3);
    const double r = (r0 + r1) + (r2 + r3), q = (q0 + q1) + (q2 + q3);
    return r * r + q * q;
}

static double share(int nm, const int *kind, const int *nd, const double *g, const double *freq_hz, const double *zeta,
                    const double *mass, const double *phi, const sq_radiation_params *rp, double f, double *num)
{
    double a[SQ_RADIATION_MAX_MODES], b[SQ_RADIATION_MAX_MODES], c[SQ_RADIATION_MAX_MODES];
    double p[SQ_RADIATION_MAX_MODES], gp[SQ_RADIATION_MAX_MODES];
    mode_terms(nm, kind, nd, freq_hz, zeta, mass, rp, f, a, b, c);
    for (int i = 0; i < nm; ++i) { p[i] = phi[i] * phi[i]; gp[i] = g[i] * p[i]; }
    double sum;
    return share_terms(nm, a, b, c, p, gp, num, &sum);
}

double sq_radiation_share(int nm, const int *kind, const int *nd, const double *g, const double *freq_hz,
                          const double *zeta, const double *mass, const double *phi, const sq_radiation_params *rp,
                          double f, double *num)
{
    return share(nm, kind, nd, g, freq_hz, zeta, mass, phi, rp, f, num);
}

/* The lines' frequencies f_k = k fs / n, k < n/2 + 1, and whether the sound power counts them. */
static double line_frequency(int k, int n, double fs) { return k * fs / n; }

/* sum_j w_j^2 of the Hann window of n samples. */
static double hann_sum_squares(int n)
{
    double sum_w2 = 0.0;
    for (int j = 0; j < n; ++j) {   /* the window of sq_hann */
        const double w = hann_at(j, n);
        sum_w2 += w * w;
    }
    return sum_w2;
}

/* sin(pi x) / (pi x) of the 50 us block mean's response at x = f / fs. */
static double block_response(double f, double fs)
{
    double x = f / fs;
    return x == 0.0 ? 1.0 : sq_sinpi(x) / (M_PI * x);
}

static void bands(const sq_radiation_params *rp, double *lo, double *hi)
{   /* third-octave bands x = band_x_lo .. band_x_hi (nominal 1000 * 10^(x/10) Hz) */
    *lo = 1000.0 * sq_pow(10.0, rp->band_x_lo / 10.0) * sq_pow(10.0, -1.0 / 20.0);
    *hi = 1000.0 * sq_pow(10.0, rp->band_x_hi / 10.0) * sq_pow(10.0, 1.0 / 20.0);
}

int sq_radiation_line_table(int nm, const char *const *names, const double *freq_hz, const double *zeta,
                            const double *mass, const sq_radiation_params *rp, int n, double fs, double *table)
{
    if (nm < 1 || nm > SQ_RADIATION_MAX_MODES || n < 2 || !(fs > 0.0)) return -1;
    double band_lo, band_hi;
    bands(rp, &band_lo, &band_hi);
    int nl = n / 2 + 1, kind[SQ_RADIATION_MAX_MODES], nd[SQ_RADIATION_MAX_MODES];
    for (int i = 0; i < nm; ++i) sq_mode_family(names ? names[i] : NULL, &kind[i], &nd[i]);
    table[0] = hann_sum_squares(n);
    for (int k = 0; k < nl; ++k) {
        double f = line_frequency(k, n, fs), *row = table + 1 + (size_t)k * (size_t)(3 * nm + 2);
        row[0] = f > 0.0 ? a_weight_power(f) : 0.0;
        row[1] = block_response(f, fs);
        if (f >= band_lo && f < band_hi && f > 0.0)
            mode_terms(nm, kind, nd, freq_hz, zeta, mass, rp, f, row + 2, row + 2 + nm, row + 2 + 2 * nm);
        else
            for (int i = 0; i < 3 * nm; ++i) row[2 + i] = 0.0;
    }
    return 0;
}

int sq_radiation_weights(int nm, const char *const *names, const double *freq_hz, const double *zeta,
                         const double *mass, const double *phi, const double *area, const sq_radiation_params *rp,
                         int n, double fs, double *wz, double *wa)
{
    return sq_radiation_weights_table(nm, names, freq_hz, zeta, mass, phi, area, rp, n, fs, NULL, wz, wa);
}

int sq_radiation_weights_table(int nm, const char *const *names, const double *freq_hz, const double *zeta,
                               const double *mass, const double *phi, const double *area,
                               const sq_radiation_params *rp, int n, double fs, const double *table, double *wz,
                               double *wa)
{
    if (nm < 1 || nm > SQ_RADIATION_MAX_MODES || n < 2 || !(fs > 0.0)) return -1;
    int kind[SQ_RADIATION_MAX_MODES], nd[SQ_RADIATION_MAX_MODES];
    double p[SQ_RADIATION_MAX_MODES], gp[SQ_RADIATION_MAX_MODES];
    double a[SQ_RADIATION_MAX_MODES], b[SQ_RADIATION_MAX_MODES], c[SQ_RADIATION_MAX_MODES];
    for (int i = 0; i < nm; ++i) {
        sq_mode_family(names ? names[i] : NULL, &kind[i], &nd[i]);
        p[i] = phi[i] * phi[i];
        gp[i] = sq_radiation_mode_share(kind[i], nd[i], freq_hz[i], mass[i], phi[i], area ? area[i] : -1.0, rp) * p[i];
    }
    double band_lo, band_hi;
    bands(rp, &band_lo, &band_hi);
    double rho_c_s = rp->rho0 * rp->c0 * rp->area;
    double sum_w2 = table ? table[0] : hann_sum_squares(n);
    const double scale_all = 2.0 / (n * sum_w2);
    int nl = n / 2 + 1;
    for (int k = 0; k < nl; ++k) {
        double f = line_frequency(k, n, fs);
        const double *row = table ? table + 1 + (size_t)k * (size_t)(3 * nm + 2) : NULL;
        double scale = scale_all;
        if (k == 0) scale /= 2.0;
        if (n % 2 == 0 && k == n / 2) scale /= 2.0;
        double total = 0.0;
        if (f >= band_lo && f < band_hi && f > 0.0) {
            if (!row) mode_terms(nm, kind, nd, freq_hz, zeta, mass, rp, f, a, b, c);
            double share_num;
            double y2 = row ? share_terms(nm, row + 2, row + 2 + nm, row + 2 + 2 * nm, p, gp, NULL, &share_num)
                            : share_terms(nm, a, b, c, p, gp, NULL, &share_num);
            total = y2 > 0.0 ? rho_c_s * share_num / y2 : 0.0;
            if (!isfinite(total)) total = 0.0;
        }
        double box = row ? row[1] : block_response(f, fs);
        double base = total * scale / P_REF / (box * box);
        wz[k] = base;
        wa[k] = f > 0.0 ? base * (row ? row[0] : a_weight_power(f)) : 0.0;
    }
    return 0;
}
