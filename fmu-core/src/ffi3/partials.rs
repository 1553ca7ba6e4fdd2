//! Partial derivatives and FMU states through FMI 3.0: directional derivatives and their
//! transpose, the adjoint, from the same dual-number evaluations as FMI 2.0's; output
//! derivatives of Co-Simulation; FMU states by FMI 2.0's functions under FMI 3.0's names
//! (an FMI 3.0 instance's states carry their own token, so FMI 2.0 state bytes are refused).

use super::{call, elements};
use crate::c_types::*;
use crate::call_sequence_fmi3::Function;
use crate::ffi::boundary::{host_slice, host_slice_mut};
use crate::ffi::fmu_states::*;
use crate::ffi::partials::partial_arguments;
use crate::instance::FmiError;
use crate::model::Model;

/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn get_directional_derivative<M: Model>(
    instance: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    n_unknowns: size_t,
    knowns: *const fmi3ValueReference,
    n_knowns: size_t,
    seed: *const fmi3Float64,
    n_seed: size_t,
    sensitivity: *mut fmi3Float64,
    n_sensitivity: size_t,
) -> fmi3Status {
    const F: Function = Function::GetDirectionalDerivative;
    call::<M>(instance, F, |inst| {
        let (unknowns, knowns, seed, out) = partial_arguments(
            F,
            ("unknowns", unknowns, n_unknowns),
            ("knowns", knowns, n_knowns),
            ("seed", seed, n_seed),
            ("sensitivity", sensitivity, n_sensitivity),
        )?;
        // `seed` has one element per known's scalar, `sensitivity` one per unknown's.
        let unknowns = elements::<M>(F, unknowns, ("nSensitivity", n_sensitivity))?;
        let knowns = elements::<M>(F, knowns, ("nSeed", n_seed))?;
        inst.get_directional_derivative(&unknowns, &knowns, seed, out)
    })
}

/// `fmi3GetAdjointDerivative`: `sensitivity = J^T seed`, with `J` the Jacobian of the unknowns
/// by the knowns: one directional derivative per known (its column of `J`), each dotted with
/// `seed` (FMI 3.0's name for the weights). Every argument is checked (by the first column) before anything is written.
///
/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn get_adjoint_derivative<M: Model>(
    instance: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    n_unknowns: size_t,
    knowns: *const fmi3ValueReference,
    n_knowns: size_t,
    seed: *const fmi3Float64,
    n_seed: size_t,
    sensitivity: *mut fmi3Float64,
    n_sensitivity: size_t,
) -> fmi3Status {
    const F: Function = Function::GetAdjointDerivative;
    call::<M>(instance, F, |inst| {
        let (unknowns, knowns, seed, out) = partial_arguments(
            F,
            ("unknowns", unknowns, n_unknowns),
            ("knowns", knowns, n_knowns),
            ("seed", seed, n_seed),
            ("sensitivity", sensitivity, n_sensitivity),
        )?;
        // The adjoint's seed has one element per unknown's scalar, its sensitivity one per
        // known's.
        let unknowns = &*elements::<M>(F, unknowns, ("nSeed", n_seed))?;
        let knowns = &*elements::<M>(F, knowns, ("nSensitivity", n_sensitivity))?;
        if let Some((i, s)) = seed.iter().enumerate().find(|(_, s)| !s.is_finite()) {
            return Err(FmiError::error(format!(
                "fmi3GetAdjointDerivative: seed[{i}] = {s} for {} must be finite",
                inst.label(unknowns[i])
            )));
        }
        let mut column = vec![0.0; unknowns.len()];
        let mut sums = vec![0.0; knowns.len()];
        for (j, sum) in sums.iter_mut().enumerate() {
            // The columns are directional derivatives; their errors name the function called.
            inst.get_directional_derivative(unknowns, &knowns[j..=j], &[1.0], &mut column)
                .map_err(|mut e| {
                    e.message = e
                        .message
                        .replace("fmi2GetDirectionalDerivative", F.c_name());
                    e
                })?;
            *sum = column.iter().zip(seed).map(|(c, s)| c * s).sum();
        }
        out.copy_from_slice(&sums);
        Ok(Status::Ok)
    })
}

/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn get_output_derivatives<M: Model>(
    instance: fmi3Instance,
    vr: *const fmi3ValueReference,
    n: size_t,
    orders: *const fmi3Int32,
    values: *mut fmi3Float64,
    n_values: size_t,
) -> fmi3Status {
    const F: Function = Function::GetOutputDerivatives;
    call::<M>(instance, F, |inst| {
        let host_vrs = host_slice(vr, n, F, "valueReferences")?;
        let orders = host_slice(orders, n, F, "orders")?;
        let vrs = elements::<M>(F, host_vrs, ("nValues", n_values))?;
        let out = host_slice_mut(values, n_values, F, "values")?;
        if vrs.len() == host_vrs.len() {
            return inst.get_real_output_derivatives(&vrs, orders, out);
        }
        // Each array's order for every one of its elements.
        let decl = &M::DECLARATION;
        let orders: Vec<fmi3Int32> = host_vrs
            .iter()
            .zip(orders)
            .flat_map(|(&vr, &order)| std::iter::repeat_n(order, crate::arrays::len_of(decl, vr)))
            .collect();
        inst.get_real_output_derivatives(&vrs, &orders, out)
    })
}

/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn get_fmu_state<M: Model>(
    instance: fmi3Instance,
    state: *mut fmi3FMUState,
) -> fmi3Status {
    get_fmu_state_as::<M, _>(Function::GetFMUState, instance, state)
}

/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn set_fmu_state<M: Model>(instance: fmi3Instance, state: fmi3FMUState) -> fmi3Status {
    set_fmu_state_as::<M, _>(Function::SetFMUState, instance, state)
}

/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn free_fmu_state<M: Model>(
    instance: fmi3Instance,
    state: *mut fmi3FMUState,
) -> fmi3Status {
    free_fmu_state_as::<M, _>(Function::FreeFMUState, instance, state)
}

/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    instance: fmi3Instance,
    state: fmi3FMUState,
    size: *mut size_t,
) -> fmi3Status {
    serialized_fmu_state_size_as::<M, _>(Function::SerializedFMUStateSize, instance, state, size)
}

/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn serialize_fmu_state<M: Model>(
    instance: fmi3Instance,
    state: fmi3FMUState,
    buffer: *mut fmi3Byte,
    size: size_t,
) -> fmi3Status {
    serialize_fmu_state_as::<M, _>(
        Function::SerializeFMUState,
        instance,
        state,
        buffer.cast(),
        size,
    )
}

/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn deserialize_fmu_state<M: Model>(
    instance: fmi3Instance,
    buffer: *const fmi3Byte,
    size: size_t,
    state: *mut fmi3FMUState,
) -> fmi3Status {
    deserialize_fmu_state_as::<M, _>(
        Function::DeserializeFMUState,
        instance,
        buffer.cast(),
        size,
        state,
    )
}
