/* The power balance of a run and the failure texts (equations in sq_energy.h). */
#include "sq_energy.h"

#include <math.h>

double sq_energy(int n, const double *m, const double *k, const double *Q, const double *V, const double *q_ref)
{
    double lm[4] = {0, 0, 0, 0}, lk[4] = {0, 0, 0, 0};
    for (int i = 0; i < n; ++i) {
        double dq = Q[i] - q_ref[i];
        lm[i & 3] += m[i] * (V[i] * V[i]);
        lk[i & 3] += k[i] * (dq * dq);
    }
    return 0.5 * (((lm[0] + lm[1]) + (lm[2] + lm[3])) + ((lk[0] + lk[1]) + (lk[2] + lk[3])));
}

double sq_energy_floor(int n, const double *k, const double *q_ref)
{
    double lk[4] = {0, 0, 0, 0};
    for (int i = 0; i < n; ++i) lk[i & 3] += k[i] * (q_ref[i] * q_ref[i]);
    double floor = 1e-10 * 0.5 * ((lk[0] + lk[1]) + (lk[2] + lk[3]));
    return floor > 1e-300 ? floor : 1e-300;
}

double sq_energy_residual(double dE, double W, double D, double floor)
{
    double scale = fabs(W);
    if (fabs(D) > scale) scale = fabs(D);
    if (fabs(dE) > scale) scale = fabs(dE);
    if (floor > scale) scale = floor;
    return fabs(dE - (W - D)) / scale;
}

const char *sq_status_text(int status)
{
    switch (status) {
    case 0: return "";
    case 1: return "the state became non-finite (NaN or infinity)";
    case 2: return "the per-step friction solve did not converge";
    case 3: return "the Hermite loop has no packed coefficients (sq_loop_pack)";
    case 4: return "the coupled normal contact has no Hermite scheme; use scheme = newmark or exponential";
    default: return "step failed";
    }
}
