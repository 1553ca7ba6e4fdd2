//! Strings from a hostile host through the exported C functions: `fmi2SetDebugLogging`
//! categories and `fmi2SetString` values, any bytes (not UTF-8, empty, NULL entries), any
//! value references, in any state a host reaches. No input may panic, crash or read past
//! the `n` strings the host passed; a refused call leaves the instance resettable.
#![no_main]

use std::ffi::{c_char, CString};

use fmu_core::c_types::*;
use fmu_fuzz::Fuzzed as Model;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&control, rest)) = data.split_first() else {
        return;
    };
    // Pieces between NULs; an empty piece stands for a NULL pointer.
    let pieces: Vec<Option<CString>> = rest
        .split(|&b| b == 0)
        .take(32)
        .map(|p| (!p.is_empty()).then(|| CString::new(p).unwrap_or_default()))
        .collect();
    let pointers: Vec<*const c_char> = pieces
        .iter()
        .map(|p| p.as_ref().map_or(std::ptr::null(), |s| s.as_ptr()))
        .collect();
    let vrs: Vec<u32> = rest
        .chunks(4)
        .map(|c| c.iter().fold(0u32, |v, &b| v << 8 | b as u32))
        .collect();
    let n = pointers.len().min(vrs.len().max(1));
    let guid = fmu_fuzz::guid::<Model>();
    let callbacks = fmu_fuzz::quiet_callbacks();
    let f = fmu_fuzz::fmi2();
    unsafe {
        let c = (f.instantiate)(
            c"fuzz".as_ptr(),
            FMI2_CO_SIMULATION,
            guid.as_ptr(),
            std::ptr::null(),
            &callbacks,
            0,
            0,
        );
        assert!(!c.is_null());
        if control & 1 != 0 {
            (f.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0);
            (f.enter_initialization_mode)(c);
            if control & 2 != 0 {
                (f.exit_initialization_mode)(c);
            }
        }
        (f.set_debug_logging)(
            c,
            (control >> 2 & 1) as i32,
            pointers.len(),
            pointers.as_ptr(),
        );
        (f.set_string)(c, vrs.as_ptr(), n.min(vrs.len()), pointers.as_ptr());
        assert_eq!(
            (f.reset)(c),
            0,
            "an instance must be resettable after any refused call"
        );
        (f.free_instance)(c);
    }
});
