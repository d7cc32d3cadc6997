/* The data compiled into a wheel FMU: the built-in modal base, Kalker's table and the Table 3
 * cases, as one sq_wheel_data (squeal_model/core/sq_wheel.h). Its definition, sq_fmu_data.c, is
 * the one C file the FMU build generates besides the variable header and sq_fmu_glue.h (the
 * token): arrays of numbers written from squeal_model.cosim.wheel_data(), nothing else.
 */
#ifndef SQ_FMU_DATA_H
#define SQ_FMU_DATA_H
#include "sq_wheel.h"

extern const sq_wheel_data sq_fmu_wheel_data;

#endif
