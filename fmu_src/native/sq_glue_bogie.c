/* The CurvingBogie FMU's model: the core's sq_curving (squeal_model/core/sq_curving.h) behind
 * the model interface the FMI wrapper calls (sq_model.h). No physics here: each operation is
 * one call; in initialization mode the outputs are evaluated at the start (op_init_outputs).
 */
#include "sq_curving.h"
#include "sq_fmu_glue.h"

static void *op_create(sq_log_fn log, void *env) { return sq_curving_new(log, env); }
static void op_destroy(void *m) { sq_curving_free(m); }
static void *op_vars(void *m) { return sq_curving_vars_of(m); }
static void op_reset(void *m) { sq_curving_reset(m); }
static int op_init(void *m, double t0) { return sq_curving_init(m, t0); }
static int op_step(void *m, double t, double h) { return sq_curving_step(m, t, h); }
static size_t op_size(void *m) { return sq_curving_state_size(m); }
static int op_ser(void *m, unsigned char *b, size_t n) { return sq_curving_serialize(m, b, n); }
static int op_deser(void *m, const unsigned char *b, size_t n) { return sq_curving_deserialize(m, b, n); }
static double op_time(void *m) { return sq_curving_time(m); }
static int op_init_outputs(void *m, double t0) { (void)t0; sq_curving_init_outputs(m); return 0; }

static const sq_model_ops OPS = {SQ_FMU_IDENTIFIER, SQ_CURVING_VARS, SQ_CURVING_N_VARS, op_create, op_destroy,
    op_vars, op_reset, op_init, op_step, op_size, op_ser, op_deser, op_time, op_init_outputs, NULL};

const sq_model_ops *sq_fmu_ops(void) { return &OPS; }
