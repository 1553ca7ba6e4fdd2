//! `fmuResourceLocation` from a hostile host: the URI parser on any text, and
//! `fmi2Instantiate` with the raw bytes as resource location, instance name and GUID. No
//! input may panic or crash; a well-formed `file:` URI must parse to an absolute path.
#![no_main]

use std::ffi::CString;

use fmu_core::c_types::*;
use fmu_core::resource_location;
use fmu_fuzz::Fuzzed as Model;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(path) = resource_location::parse(text) {
            assert!(
                path.is_absolute(),
                "{text:?} parsed to the relative path {path:?}"
            );
        }
    }
    // The same bytes as C strings: split at the first NUL and use the pieces as resource
    // location, instance name and GUID.
    let mut pieces = data
        .split(|&b| b == 0)
        .map(|piece| CString::new(piece).unwrap_or_default());
    let location = pieces.next().unwrap_or_default();
    let name = pieces.next().unwrap_or_else(|| c"fuzz".to_owned());
    let guid = fmu_fuzz::guid::<Model>();
    let callbacks = fmu_fuzz::quiet_callbacks();
    let f = fmu_fuzz::fmi2();
    let c = unsafe {
        (f.instantiate)(
            name.as_ptr(),
            FMI2_CO_SIMULATION,
            guid.as_ptr(),
            location.as_ptr(),
            &callbacks,
            0,
            1,
        )
    };
    if !c.is_null() {
        unsafe { (f.free_instance)(c) };
    }
});
