//! What every fuzz target of `tests/fuzz/` shares: the entry points of the model linked into
//! the binary, a host's callbacks and the model's GUID.

use std::ffi::CString;
use std::sync::OnceLock;

use fmu_core::c_types::*;
use fmu_core::fmi2_api::Functions;
use fmu_core::Model;

/// The fuzzed model: its rlib defines the `fmi2*` symbols the targets call.
pub use double_inverted_pendulum::DoubleInvertedPendulum as Fuzzed;

/// The exported C functions of [`Fuzzed`], as a host calls them.
pub fn fmi2() -> Functions {
    fmu_core::linked_fmi2!()
}

unsafe extern "C" fn quiet(
    _: fmi2ComponentEnvironment,
    _: fmi2String,
    _: fmi2Status,
    _: fmi2String,
    _: fmi2String,
) {
}

/// Callbacks of a host that ignores what it is told.
pub fn quiet_callbacks() -> fmi2CallbackFunctions {
    fmi2CallbackFunctions {
        logger: logger_without_arguments(quiet),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    }
}

/// The GUID of model `M` (a constant of the library) as a C string, made once.
pub fn guid<M: Model>() -> &'static CString {
    static GUID: OnceLock<CString> = OnceLock::new();
    GUID.get_or_init(|| CString::new(fmu_core::guid::<M>()).unwrap_or_default())
}
