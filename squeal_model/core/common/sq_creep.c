/* The combined creep law with falling friction (equations in sq_creep.h). */
#include "sq_creep.h"

#include <math.h>

#include "sq_detmath.h"
#include "sq_law.h"

int sq_creep_forces(double f11, double f22, double f23, double xi, double eta, double phi, double normal_load,
                    double mu0, double kappa, double lam, double *fx, double *fy)
{
    if (!isfinite(xi) || !isfinite(eta) || !isfinite(phi) || !isfinite(normal_load) || normal_load < 0.0
        || !isfinite(f11) || !isfinite(f22) || !isfinite(f23) || f11 < 0.0 || f22 < 0.0 || f23 < 0.0
        || !(mu0 > 0.0) || !isfinite(mu0) || !isfinite(kappa) || !isfinite(lam))
        return -1;
    *fx = 0.0;
    *fy = 0.0;
    if (normal_load == 0.0) return 0;
    if (xi == 0.0 && phi == 0.0) {   /* pure lateral creepage: the lateral law itself */
        double dmu;
        *fy = -normal_load * sq_friction(eta, f22 / normal_load, mu0, kappa, lam, &dmu);
        return 0;
    }
    const double px = -f11 * xi, py = -f22 * eta - f23 * phi;
    const double fp = sqrt(px * px + py * py);
    if (fp == 0.0) return 0;
    const double r = sqrt(xi * xi + eta * eta);
    const double musat = r > 0.0 ? mu0 - (mu0 * lam) * sq_exp(-kappa / r) : mu0;
    const double cap = musat * normal_load;
    const double u = fp / cap;
    const double f = u < 3.0 ? cap * (u - u * u / 3.0 + u * u * u / 27.0) : cap;
    *fx = f / fp * px;
    *fy = f / fp * py;
    return 0;
}
