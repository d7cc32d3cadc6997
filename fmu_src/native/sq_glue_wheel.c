/* The wheel FMUs' model: the core's sq_wheel (squeal_model/core/sq_wheel.h) behind the model
 * interface the FMI wrappers and the slave's C API call (sq_model.h), over the data compiled
 * into the FMU (sq_fmu_data.h). No physics and no data here: each operation is one call.
 */
#include "sq_fmu_data.h"
#include "sq_fmu_glue.h"
#include "sq_wheel.h"

static void *op_create(sq_log_fn log, void *env) { return sq_wheel_new(&sq_fmu_wheel_data, log, env); }
static void op_destroy(void *m) { sq_wheel_free(m); }
static void *op_vars(void *m) { return sq_wheel_vars_of(m); }
static void op_reset(void *m) { sq_wheel_reset(m); }
static int op_init(void *m, double t0) { return sq_wheel_init(m, t0); }
static int op_step(void *m, double t, double h) { return sq_wheel_step(m, t, h); }
static size_t op_size(void *m) { return sq_wheel_state_size(m); }
static int op_ser(void *m, unsigned char *b, size_t n) { return sq_wheel_serialize(m, b, n); }
static int op_deser(void *m, const unsigned char *b, size_t n) { return sq_wheel_deserialize(m, b, n); }
static double op_time(void *m) { return sq_wheel_time(m); }
static void op_prepare_get(void *m, int vr) { sq_wheel_prepare_get(m, vr); }
static void op_note_set(void *m, int vr) { sq_wheel_note_set(m, vr); }
static int op_init_outputs(void *m, double t0) { return sq_wheel_init_outputs(m, t0); }

static const sq_model_ops OPS = {SQ_FMU_IDENTIFIER, SQ_WHEEL_VARS, SQ_WHEEL_N_VARS, op_create, op_destroy,
    op_vars, op_reset, op_init, op_step, op_size, op_ser, op_deser, op_time, op_init_outputs, op_prepare_get,
    op_note_set};

const sq_model_ops *sq_fmu_ops(void) { return &OPS; }
