/* Monitor outputs: peak frequency and sound power weights (equations in sq_monitor.h). */
#include "sq_monitor.h"

#include <ctype.h>
#include <math.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define P_REF 1e-12

void sq_hann(int n, double *w)
{
    if (n == 1) { w[0] = 1.0; return; }
    for (int j = 0; j < n; ++j) w[j] = 0.5 - 0.5 * cos(2.0 * M_PI * j / (n - 1));
}

double sq_peak_frequency(const double *power, int nl, double df, double f_min)
{
    int k0 = (int)ceil(f_min / df);
    if (k0 >= nl - 1) return 0.0;
    int k = k0;
    for (int j = k0 + 1; j < nl; ++j) if (power[j] > power[k]) k = j;
    if (!(power[k] > 0.0)) return 0.0;
    double d = 0.0;
    if (k > 0 && k < nl - 1) {
        double a = log(power[k - 1] > 1e-300 ? power[k - 1] : 1e-300);
        double b = log(power[k] > 1e-300 ? power[k] : 1e-300);
        double c = log(power[k + 1] > 1e-300 ? power[k + 1] : 1e-300);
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
    return 20.0 * log10(ra) + 2.0;
}

static double a_weight_power(double f) { return pow(10.0, sq_a_weighting_db(f) / 10.0); }

double sq_radiation_efficiency(int kind, int nd, double f, double c0, double radius)
{
    if (!(f > 0.0)) return 0.0;
    double fc = (nd + 1) * c0 / (2.0 * M_PI * radius);
    int p = (kind == 0 || kind == 3) ? 2 * nd + 4 : 2 * nd + 2;
    return 1.0 / (1.0 + pow(fc / f, p));
}

double sq_radiation_surface_share(int kind, double mass, double phi, double wheel_mass)
{
    return kind == 3 ? phi * phi : mass / wheel_mass;
}

double sq_radiation_share(int nm, const int *kind, const int *nd, const double *g, const double *freq_hz,
                          const double *zeta, const double *mass, const double *phi, const sq_radiation_params *rp,
                          double f, double *num)
{
    double w = 2.0 * M_PI * f, yr = 0.0, yi = 0.0;
    for (int i = 0; i < nm; ++i) {          /* Y = sum Phi_i H_i */
        double wi = 2.0 * M_PI * freq_hz[i];
        double dr = mass[i] * (wi * wi - w * w), di = mass[i] * 2.0 * zeta[i] * wi * w;
        double den = dr * dr + di * di;     /* H = i w phi / (dr + i di) */
        double hr = w * phi[i] * di / den, hi = w * phi[i] * dr / den;
        yr += phi[i] * hr;
        yi += phi[i] * hi;
        double sigma = sq_radiation_efficiency(kind[i], nd[i], f, rp->c0, rp->radius);
        num[i] = sigma * g[i] * (hr * hr + hi * hi);
    }
    return yr * yr + yi * yi;
}

int sq_radiation_weights(int nm, const char *const *names, const double *freq_hz, const double *zeta,
                         const double *mass, const double *phi, const sq_radiation_params *rp, int n, double fs,
                         double *wz, double *wa)
{
    if (nm < 1 || nm > SQ_RADIATION_MAX_MODES || n < 2 || !(fs > 0.0)) return -1;
    int kind[SQ_RADIATION_MAX_MODES], nd[SQ_RADIATION_MAX_MODES];
    double g[SQ_RADIATION_MAX_MODES], num[SQ_RADIATION_MAX_MODES];
    for (int i = 0; i < nm; ++i) {
        sq_mode_family(names ? names[i] : NULL, &kind[i], &nd[i]);
        g[i] = sq_radiation_surface_share(kind[i], mass[i], phi[i], rp->wheel_mass);
    }
    /* third-octave bands x = band_x_lo .. band_x_hi (nominal 1000 * 10^(x/10) Hz) */
    double band_lo = 1000.0 * pow(10.0, rp->band_x_lo / 10.0) * pow(10.0, -1.0 / 20.0);
    double band_hi = 1000.0 * pow(10.0, rp->band_x_hi / 10.0) * pow(10.0, 1.0 / 20.0);
    double rho_c_s = rp->rho0 * rp->c0 * rp->area;
    double sum_w2 = 0.0;
    for (int j = 0; j < n; ++j) {
        double w = 0.5 - 0.5 * cos(2.0 * M_PI * j / (n - 1));
        sum_w2 += w * w;
    }
    int nl = n / 2 + 1;
    for (int k = 0; k < nl; ++k) {
        double f = k * fs / n;
        double scale = 2.0 / (n * sum_w2);
        if (k == 0) scale /= 2.0;
        if (n % 2 == 0 && k == n / 2) scale /= 2.0;
        double total = 0.0;
        if (f >= band_lo && f < band_hi && f > 0.0) {
            double y2 = sq_radiation_share(nm, kind, nd, g, freq_hz, zeta, mass, phi, rp, f, num);
            double share_num = 0.0;
            for (int i = 0; i < nm; ++i) share_num += num[i];
            total = y2 > 0.0 ? rho_c_s * share_num / y2 : 0.0;
            if (!isfinite(total)) total = 0.0;
        }
        double x = f / fs, box = x == 0.0 ? 1.0 : sin(M_PI * x) / (M_PI * x);
        double base = total * scale / P_REF / (box * box);
        wz[k] = base;
        wa[k] = f > 0.0 ? base * a_weight_power(f) : 0.0;
    }
    return 0;
}
