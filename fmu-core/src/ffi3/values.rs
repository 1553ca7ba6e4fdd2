//! `fmi3Get*` and `fmi3Set*` for every type of FMI 3.0. The models' variables are Float64;
//! the independent variable `time` is read as Float64 (and set by `fmi3SetTime` only); the
//! runtime's Enumeration `solver` is accessed as Int64, as FMI 3.0 accesses Enumerations.
//! Every other type has no variables here: each call refuses its first value reference with
//! a log line naming it.

use super::{call, elements};
use crate::c_types::*;
use crate::call_sequence::Standard;
use crate::call_sequence_fmi3::Function;
use crate::description::TIME_VALUE_REFERENCE;
use crate::ffi::boundary::{
    fast_or_full, host_arrays, host_slice, host_slice_mut, MAX_VALUE_REFERENCES,
};
use crate::ffi::values::no_variables_of_type;
use crate::instance::{FastPath, FmiError};
use crate::model::Model;

/// # Safety
/// FMI 3.0 pointer rules.
#[inline(always)]
pub unsafe fn get_float64<M: Model>(
    instance: fmi3Instance,
    vr: *const fmi3ValueReference,
    n: size_t,
    values: *mut fmi3Float64,
    n_values: size_t,
) -> fmi3Status {
    // fmi2GetReal's fast path (`crate::ffi::values::get_real`), an array's value reference
    // standing for its elements: a copy when everything is as usual, else the full call.
    let arrays = host_arrays(n, vr, values) && n_values <= MAX_VALUE_REFERENCES;
    fast_or_full::<M>(
        instance,
        (FastPath::Read, Standard::Fmi3),
        arrays,
        |inst| {
            let vrs = std::slice::from_raw_parts(vr, n);
            inst.read_elements(vrs, std::slice::from_raw_parts_mut(values, n_values))
        },
        || get_float64_checked::<M>(instance, vr, n, values, n_values),
    )
}

/// [`get_float64`] with every check (out of line; `extern "C"`, so that it cannot unwind
/// and the fast path jumps to it).
///
/// # Safety
/// FMI 3.0 pointer rules.
#[inline(never)]
unsafe extern "C" fn get_float64_checked<M: Model>(
    instance: fmi3Instance,
    vr: *const fmi3ValueReference,
    n: size_t,
    values: *mut fmi3Float64,
    n_values: size_t,
) -> fmi3Status {
    const F: Function = Function::GetFloat64;
    call::<M>(instance, F, |inst| {
        let vrs = host_slice(vr, n, F, "valueReferences")?;
        let vrs = &*elements::<M>(F, vrs, ("nValues", n_values))?;
        let out = host_slice_mut(values, n_values, F, "values")?;
        if !vrs.contains(&TIME_VALUE_REFERENCE) {
            return inst.get_real(vrs, out);
        }
        for (i, &r) in vrs.iter().enumerate() {
            if r == TIME_VALUE_REFERENCE {
                out[i] = inst.time;
            } else {
                inst.get_real(&vrs[i..=i], &mut out[i..=i])?;
            }
        }
        Ok(Status::Ok)
    })
}

/// # Safety
/// FMI 3.0 pointer rules.
#[inline(always)]
pub unsafe fn set_float64<M: Model>(
    instance: fmi3Instance,
    vr: *const fmi3ValueReference,
    n: size_t,
    values: *const fmi3Float64,
    n_values: size_t,
) -> fmi3Status {
    // fmi2SetReal's fast path (`crate::ffi::values::set_real`), an array's value reference
    // standing for its elements: inputs within their rules written, else the full call.
    let arrays = host_arrays(n, vr, values) && n_values <= MAX_VALUE_REFERENCES;
    fast_or_full::<M>(
        instance,
        (FastPath::WriteInputs, Standard::Fmi3),
        arrays,
        |inst| {
            let vrs = std::slice::from_raw_parts(vr, n);
            inst.write_elements(vrs, std::slice::from_raw_parts(values, n_values))
        },
        || set_float64_checked::<M>(instance, vr, n, values, n_values),
    )
}

/// [`set_float64`] with every check (out of line; `extern "C"`, so that the fast path jumps
/// to it).
///
/// # Safety
/// FMI 3.0 pointer rules.
#[inline(never)]
unsafe extern "C" fn set_float64_checked<M: Model>(
    instance: fmi3Instance,
    vr: *const fmi3ValueReference,
    n: size_t,
    values: *const fmi3Float64,
    n_values: size_t,
) -> fmi3Status {
    const F: Function = Function::SetFloat64;
    call::<M>(instance, F, |inst| {
        let vrs = host_slice(vr, n, F, "valueReferences")?;
        let vrs = &*elements::<M>(F, vrs, ("nValues", n_values))?;
        let values = host_slice(values, n_values, F, "values")?;
        if vrs.contains(&TIME_VALUE_REFERENCE) {
            return Err(FmiError::error(format!(
                "fmi3SetFloat64: value reference {TIME_VALUE_REFERENCE} is time, the independent \
                 variable; a host sets it with fmi3SetTime (Model Exchange) or fmi3DoStep; nothing \
                 was set"
            )));
        }
        inst.set_real(vrs, values)
    })
}

/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn get_int64<M: Model>(
    instance: fmi3Instance,
    vr: *const fmi3ValueReference,
    n: size_t,
    values: *mut fmi3Int64,
    n_values: size_t,
) -> fmi3Status {
    const F: Function = Function::GetInt64;
    call::<M>(instance, F, |inst| {
        let vrs = host_slice(vr, n, F, "valueReferences")?;
        let vrs = &*elements::<M>(F, vrs, ("nValues", n_values))?;
        let out = host_slice_mut(values, n_values, F, "values")?;
        let mut value = [0i32];
        for (&r, o) in vrs.iter().zip(out.iter_mut()) {
            inst.get_integer(&[r], &mut value)?;
            *o = i64::from(value[0]);
        }
        Ok(Status::Ok)
    })
}

/// Sets every value or none: all are converted and checked before the first is written.
///
/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn set_int64<M: Model>(
    instance: fmi3Instance,
    vr: *const fmi3ValueReference,
    n: size_t,
    values: *const fmi3Int64,
    n_values: size_t,
) -> fmi3Status {
    const F: Function = Function::SetInt64;
    call::<M>(instance, F, |inst| {
        let vrs = host_slice(vr, n, F, "valueReferences")?;
        let vrs = &*elements::<M>(F, vrs, ("nValues", n_values))?;
        let values = host_slice(values, n_values, F, "values")?;
        let mut narrow = Vec::with_capacity(n_values);
        for (&r, &v) in vrs.iter().zip(values) {
            narrow.push(i32::try_from(v).map_err(|_| {
                FmiError::error(format!(
                    "fmi3SetInt64: {v} for value reference {r} is not an item of its Enumeration; \
                     nothing was set"
                ))
            })?);
        }
        inst.set_integer(vrs, &narrow)
    })
}

/// Getters and setters of the types these models have no variables of.
macro_rules! no_variables {
    ($($function:ident $variant:ident $type_name:literal ($($argument:ident : $ty:ty),*);)*) => {$(
        #[doc = concat!("`fmi3", stringify!($variant), "`: ", $type_name, " variables there are none.")]
        ///
        /// # Safety
        /// FMI 3.0 pointer rules.
        pub unsafe fn $function<M: Model>(
            instance: fmi3Instance,
            vr: *const fmi3ValueReference,
            n: size_t,
            $(_: $ty),*
        ) -> fmi3Status {
            no_variables_of_type::<M>(instance, Function::$variant, $type_name, vr, n)
        }
    )*};
}

no_variables! {
    get_float32 GetFloat32 "Float32" (values: *mut fmi3Float32, n_values: size_t);
    get_int8 GetInt8 "Int8" (values: *mut fmi3Int8, n_values: size_t);
    get_uint8 GetUInt8 "UInt8" (values: *mut fmi3UInt8, n_values: size_t);
    get_int16 GetInt16 "Int16" (values: *mut fmi3Int16, n_values: size_t);
    get_uint16 GetUInt16 "UInt16" (values: *mut fmi3UInt16, n_values: size_t);
    get_int32 GetInt32 "Int32" (values: *mut fmi3Int32, n_values: size_t);
    get_uint32 GetUInt32 "UInt32" (values: *mut fmi3UInt32, n_values: size_t);
    get_uint64 GetUInt64 "UInt64" (values: *mut fmi3UInt64, n_values: size_t);
    get_boolean GetBoolean "Boolean" (values: *mut fmi3Boolean, n_values: size_t);
    get_string GetString "String" (values: *mut fmi3String, n_values: size_t);
    get_binary GetBinary "Binary" (sizes: *mut size_t, values: *mut fmi3Binary, n_values: size_t);
    get_clock GetClock "Clock" (values: *mut fmi3Clock);
    set_float32 SetFloat32 "Float32" (values: *const fmi3Float32, n_values: size_t);
    set_int8 SetInt8 "Int8" (values: *const fmi3Int8, n_values: size_t);
    set_uint8 SetUInt8 "UInt8" (values: *const fmi3UInt8, n_values: size_t);
    set_int16 SetInt16 "Int16" (values: *const fmi3Int16, n_values: size_t);
    set_uint16 SetUInt16 "UInt16" (values: *const fmi3UInt16, n_values: size_t);
    set_int32 SetInt32 "Int32" (values: *const fmi3Int32, n_values: size_t);
    set_uint32 SetUInt32 "UInt32" (values: *const fmi3UInt32, n_values: size_t);
    set_uint64 SetUInt64 "UInt64" (values: *const fmi3UInt64, n_values: size_t);
    set_boolean SetBoolean "Boolean" (values: *const fmi3Boolean, n_values: size_t);
    set_string SetString "String" (values: *const fmi3String, n_values: size_t);
    set_binary SetBinary "Binary" (sizes: *const size_t, values: *const fmi3Binary, n_values: size_t);
    set_clock SetClock "Clock" (values: *const fmi3Clock);
    get_interval_decimal GetIntervalDecimal "Clock" (intervals: *mut fmi3Float64, qualifiers: *mut fmi3IntervalQualifier);
    get_interval_fraction GetIntervalFraction "Clock" (counters: *mut fmi3UInt64, resolutions: *mut fmi3UInt64, qualifiers: *mut fmi3IntervalQualifier);
    get_shift_decimal GetShiftDecimal "Clock" (shifts: *mut fmi3Float64);
    get_shift_fraction GetShiftFraction "Clock" (counters: *mut fmi3UInt64, resolutions: *mut fmi3UInt64);
    set_interval_decimal SetIntervalDecimal "Clock" (intervals: *const fmi3Float64);
    set_interval_fraction SetIntervalFraction "Clock" (counters: *const fmi3UInt64, resolutions: *const fmi3UInt64);
    set_shift_decimal SetShiftDecimal "Clock" (shifts: *const fmi3Float64);
    set_shift_fraction SetShiftFraction "Clock" (counters: *const fmi3UInt64, resolutions: *const fmi3UInt64);
}
