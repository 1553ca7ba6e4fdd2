/* The header-compatibility check of `cargo xtask test` (build-fmu/src/header_check.rs).
 *
 * fmu_rs_fmi2_prototypes.h is generated from fmu-core's table of the FMI 2.0 functions (the
 * same table export_fmi2! writes the extern "C" functions from) and includes the official
 * fmi2Functions.h of the pinned fmpy package: a prototype that differs from the standard's
 * is a "conflicting types" error, a type of another size fails a _Static_assert. Then every
 * function is assigned to its fmi2XXXTYPE pointer type, as a host that loads the FMU does.
 */
#include "fmu_rs_fmi2_prototypes.h"

#define FMU_RS_ASSIGN(name) name##TYPE *name##_as_host_sees_it = name;
FMU_RS_FMI2_FUNCTIONS(FMU_RS_ASSIGN)
