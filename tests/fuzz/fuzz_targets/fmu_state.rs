//! Serialized FMU states from a hostile host: `fmi2DeSerializeFMUstate` on any bytes, and,
//! so that the fuzzer gets past the header's checksum to the fields, on any payload inside a
//! well-formed header; whatever deserializes is restored with `fmi2SetFMUstate` and the
//! instance is then stepped and read. No input may panic or crash.
#![no_main]

use fmu_core::c_types::*;
use fmu_fuzz::Fuzzed as Model;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    let guid = fmu_fuzz::guid::<Model>();
    let bytes = if mode & 1 == 0 {
        rest.to_vec()
    } else {
        let mut out = Vec::new();
        drop(fmu_core::fmu_state::begin(
            &mut out,
            guid.to_str().unwrap_or_default(),
        ));
        out.extend_from_slice(rest);
        fmu_core::fmu_state::finish(&mut out);
        out
    };
    let fmu_type = if mode & 2 == 0 {
        FMI2_CO_SIMULATION
    } else {
        FMI2_MODEL_EXCHANGE
    };
    let callbacks = fmu_fuzz::quiet_callbacks();
    let f = fmu_fuzz::fmi2();
    unsafe {
        let c = (f.instantiate)(
            c"fuzz".as_ptr(),
            fmu_type,
            guid.as_ptr(),
            std::ptr::null(),
            &callbacks,
            0,
            0,
        );
        assert!(!c.is_null());
        if mode & 4 != 0 {
            (f.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0);
            (f.enter_initialization_mode)(c);
            (f.exit_initialization_mode)(c);
        }
        let mut state: fmi2FMUstate = std::ptr::null_mut();
        let status = (f.deserialize_fmu_state)(c, bytes.as_ptr().cast(), bytes.len(), &mut state);
        if status == Status::Ok as i32 {
            (f.set_fmu_state)(c, state);
            let mut values = [0.0; 3];
            (f.get_real)(c, [20u32, 21, 40].as_ptr(), 3, values.as_mut_ptr());
            (f.do_step)(c, 0.0, 0.01, 1);
            (f.free_fmu_state)(c, &mut state);
        }
        (f.free_instance)(c);
    }
});
