/* The combined creep law with falling friction (equations in sq_creep.h): the forces of sq_law.h's
 * sq_friction_combined_x, the law the wheel's step evaluates (one implementation). */
#include "sq_creep.h"

#include <math.h>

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
    if (f11 * xi == 0.0 && f22 * eta + f23 * phi == 0.0) return 0;   /* no Kalker force: none */
    /* the step's law (sq_law.h, sq_friction_combined_x), normalized by the load: one implementation */
    const double inv_n = 1.0 / normal_load;
    const sq_creep_in ci = {xi, f11 * inv_n * xi, f23 * inv_n * phi, 1};
    double dmu, d2mu, mu_x;
    int sat;
    const double mu_y = sq_friction_combined_x(eta, f22 * inv_n, mu0, kappa, lam, &ci, &dmu, &d2mu, &sat, &mu_x);
    *fx = -normal_load * mu_x;
    *fy = -normal_load * mu_y;
    return 0;
}
