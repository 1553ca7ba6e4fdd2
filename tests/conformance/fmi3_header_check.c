/* The FMI 3.0 header-compatibility check of `cargo xtask test` (build-fmu/src/header_check.rs),
 * as fmi2_header_check.c for FMI 2.0.
 *
 * fmu_rs_fmi3_prototypes.h is generated from fmu-core's table of the FMI 3.0 functions (the
 * same table export_fmi3! writes the extern "C" functions from) and includes the official
 * fmi3Functions.h of the pinned fmpy package: a prototype that differs from the standard's
 * is a "conflicting types" error, a type of another size fails a _Static_assert. Then every
 * function is assigned to its fmi3XXXTYPE pointer type, as a host that loads the FMU does.
 */
#include "fmu_rs_fmi3_prototypes.h"

#define FMU_RS_ASSIGN(name) name##TYPE *name##_as_host_sees_it = name;
FMU_RS_FMI3_FUNCTIONS(FMU_RS_ASSIGN)
