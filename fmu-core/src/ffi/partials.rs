//! Partial derivatives through the C API: directional derivatives (both interfaces), and the
//! input and output derivatives of Co-Simulation.

use super::boundary::{call, host_slice, host_slice_mut};
use crate::c_types::*;
use crate::call_sequence::Function;
use crate::model::Model;

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn get_directional_derivative<M: Model>(
    c: fmi2Component,
    unknown_refs: *const fmi2ValueReference,
    n_unknown: usize,
    known_refs: *const fmi2ValueReference,
    n_known: usize,
    dv_known: *const f64,
    dv_unknown: *mut f64,
) -> fmi2Status {
    const F: Function = Function::GetDirectionalDerivative;
    call::<M, _>(c, F, |inst| {
        let unknowns = host_slice(unknown_refs, n_unknown, F, "vUnknown_ref")?;
        let knowns = host_slice(known_refs, n_known, F, "vKnown_ref")?;
        let seeds = host_slice(dv_known, n_known, F, "dvKnown")?;
        let out = host_slice_mut(dv_unknown, n_unknown, F, "dvUnknown")?;
        inst.get_directional_derivative(unknowns, knowns, seeds, out)
    })
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn set_real_input_derivatives<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    order: *const fmi2Integer,
    value: *const f64,
) -> fmi2Status {
    const F: Function = Function::SetRealInputDerivatives;
    call::<M, _>(c, F, |inst| {
        let vrs = host_slice(vr, n, F, "vr")?;
        let orders = host_slice(order, n, F, "order")?;
        let values = host_slice(value, n, F, "value")?;
        inst.set_real_input_derivatives(vrs, orders, values)
    })
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn get_real_output_derivatives<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    order: *const fmi2Integer,
    value: *mut f64,
) -> fmi2Status {
    const F: Function = Function::GetRealOutputDerivatives;
    call::<M, _>(c, F, |inst| {
        let vrs = host_slice(vr, n, F, "vr")?;
        let orders = host_slice(order, n, F, "order")?;
        let out = host_slice_mut(value, n, F, "value")?;
        inst.get_real_output_derivatives(vrs, orders, out)
    })
}
