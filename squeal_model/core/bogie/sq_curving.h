/* CurvingBogie: the co-simulation model of the vehicle side (the quasi-static curving of
 * sq_bogie.h along a route, driven by time): at every communication point t,
 *     x = x0 + V (t - t_start),   (alpha, V_x, N_inner, N_outer, ...) = sq_bogie_eval(x, V).
 * t is the master's time rounded to whole nanoseconds, so masters that keep time differently
 * (libcosim in integer nanoseconds, ecos as an accumulated double) give the same outputs.
 * No state but time. Outputs are also available in initialization mode (evaluated at x0), so
 * a master can pass them to the wheels before they initialize.
 */
#ifndef SQ_CURVING_H
#define SQ_CURVING_H
#include <stddef.h>

#include "sq_model.h"
#include "sq_curving_vars.h"

typedef struct sq_curving sq_curving;

sq_curving *sq_curving_new(sq_log_fn log, void *env);
void sq_curving_free(sq_curving *m);
sq_curving_vars *sq_curving_vars_of(sq_curving *m);
void sq_curving_reset(sq_curving *m);
int sq_curving_init(sq_curving *m, double start_time);
void sq_curving_init_outputs(sq_curving *m);
int sq_curving_step(sq_curving *m, double t, double h);
size_t sq_curving_state_size(sq_curving *m);
int sq_curving_serialize(sq_curving *m, unsigned char *buf, size_t size);
int sq_curving_deserialize(sq_curving *m, const unsigned char *buf, size_t size);
double sq_curving_time(sq_curving *m);

#endif
