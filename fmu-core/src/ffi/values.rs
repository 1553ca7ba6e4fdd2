//! `fmi2Get*` and `fmi2Set*`: the host's arrays as slices, then the instance's getter or
//! setter. The models have Real and Integer (the runtime's `solver`) variables only.

use super::boundary::{call, fast_or_full, host_arrays, host_slice, host_slice_mut};
use crate::c_types::*;
use crate::call_sequence::{ApiFunction, Function, Standard};
use crate::instance::{FastPath, FmiError, FmiResult, Instance};
use crate::model::Model;

/// # Safety
/// FMI 2.0 pointer rules.
#[inline(never)]
unsafe fn get_values<M: Model, T>(
    c: fmi2Component,
    function: Function,
    vr: *const fmi2ValueReference,
    n: usize,
    values: *mut T,
    get: fn(&mut Instance<M>, &[u32], &mut [T]) -> FmiResult,
) -> fmi2Status {
    call::<M, _>(c, function, |inst| {
        let vrs = host_slice(vr, n, function, "vr")?;
        let out = host_slice_mut(values, n, function, "value")?;
        get(inst, vrs, out)
    })
}

/// # Safety
/// FMI 2.0 pointer rules.
#[inline(never)]
unsafe fn set_values<M: Model, T>(
    c: fmi2Component,
    function: Function,
    vr: *const fmi2ValueReference,
    n: usize,
    values: *const T,
    set: fn(&mut Instance<M>, &[u32], &[T]) -> FmiResult,
) -> fmi2Status {
    call::<M, _>(c, function, |inst| {
        let vrs = host_slice(vr, n, function, "vr")?;
        let values = host_slice(values, n, function, "value")?;
        set(inst, vrs, values)
    })
}

/// # Safety
/// FMI 2.0 pointer rules.
#[inline(always)]
pub unsafe fn get_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    values: *mut f64,
) -> fmi2Status {
    // The common case in a few compares (a live instance in a state that allows the call,
    // the host's arrays there, values up to date, every value reference in the lookup
    // table, every value finite): a copy, and nothing that can fail or compute. Anything
    // else takes the full call, which refuses it with its log line.
    fast_or_full::<M>(
        c,
        (FastPath::Read, Standard::Fmi2),
        host_arrays(n, vr, values),
        |instance| {
            let vrs = std::slice::from_raw_parts(vr, n);
            instance.read_reals(vrs, std::slice::from_raw_parts_mut(values, n))
        },
        || get_real_checked::<M>(c, vr, n, values),
    )
}

/// [`get_real`] with every check (out of line; `extern "C"`, so that it cannot unwind and
/// the fast path jumps to it: a tail call, no frame of its own).
///
/// # Safety
/// FMI 2.0 pointer rules.
#[inline(never)]
unsafe extern "C" fn get_real_checked<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    values: *mut f64,
) -> fmi2Status {
    get_values(c, Function::GetReal, vr, n, values, Instance::<M>::get_real)
}

/// # Safety
/// FMI 2.0 pointer rules.
#[inline(always)]
pub unsafe fn set_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    values: *const f64,
) -> fmi2Status {
    // As fmi2GetReal's: the common case (inputs within their rules, in a state that allows
    // setting them) in a few compares, anything else through the full call.
    fast_or_full::<M>(
        c,
        (FastPath::WriteInputs, Standard::Fmi2),
        host_arrays(n, vr, values),
        |instance| {
            let vrs = std::slice::from_raw_parts(vr, n);
            instance.write_inputs(vrs, std::slice::from_raw_parts(values, n))
        },
        || set_real_checked::<M>(c, vr, n, values),
    )
}

/// [`set_real`] with every check (out of line; `extern "C"`, so that the fast path jumps to
/// it).
///
/// # Safety
/// FMI 2.0 pointer rules.
#[inline(never)]
unsafe extern "C" fn set_real_checked<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    values: *const f64,
) -> fmi2Status {
    set_values(c, Function::SetReal, vr, n, values, Instance::<M>::set_real)
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn get_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    values: *mut fmi2Integer,
) -> fmi2Status {
    get_values(
        c,
        Function::GetInteger,
        vr,
        n,
        values,
        Instance::<M>::get_integer,
    )
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn set_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    values: *const fmi2Integer,
) -> fmi2Status {
    set_values(
        c,
        Function::SetInteger,
        vr,
        n,
        values,
        Instance::<M>::set_integer,
    )
}

/// Get or set of a type this model has no variables of: every value reference is unknown.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub(crate) unsafe fn no_variables_of_type<M: Model>(
    c: fmi2Component,
    function: impl ApiFunction,
    type_name: &'static str,
    vr: *const fmi2ValueReference,
    n: usize,
) -> fmi2Status {
    call::<M, _>(c, function, |_| {
        let vrs = host_slice(vr, n, function, "vr")?;
        match vrs.first() {
            None => Ok(Status::Ok),
            Some(vr) => Err(FmiError::error(format!(
                "{}: value reference {vr} is not an {type_name} variable of {} (it has none)",
                function.c_name(),
                M::DECLARATION.name
            ))),
        }
    })
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn get_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    _values: *mut fmi2Boolean,
) -> fmi2Status {
    no_variables_of_type::<M>(c, Function::GetBoolean, "Boolean", vr, n)
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn set_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    _values: *const fmi2Boolean,
) -> fmi2Status {
    no_variables_of_type::<M>(c, Function::SetBoolean, "Boolean", vr, n)
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn get_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    _values: *mut fmi2String,
) -> fmi2Status {
    no_variables_of_type::<M>(c, Function::GetString, "String", vr, n)
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn set_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    _values: *const fmi2String,
) -> fmi2Status {
    no_variables_of_type::<M>(c, Function::SetString, "String", vr, n)
}
