//! FMU states: saving, restoring, freeing and (de)serializing. What an `fmi2FMUstate`
//! points to is a marked ([`crate::marking`]) in-memory state of [`crate::fmu_state`]: the
//! payload, which a reused state overwrites in place; serializing wraps it in the header
//! with its checksum, deserializing checks all of that before it becomes a state.

use super::boundary::{call, host_slice, host_slice_mut, host_value};
use crate::c_types::*;
use crate::call_sequence::{ApiFunction, Function};
use crate::fmu_state::InMemory;
use crate::instance::{FmiError, FmiResult, Instance};
use crate::marking::{Marked, Owners};
use crate::model::Model;

/// What an `fmi2FMUstate` points to.
pub type FmuState = Marked<InMemory>;

/// A new FMU state, which the instance keeps in its list until the host frees it (or
/// fmi2FreeInstance does).
fn new_fmu_state<M: Model>(inst: &mut Instance<M>, state: InMemory) -> fmi2FMUstate {
    inst.fmu_states
        .hand_out(Marked::new(Owners::<M>::FMU_STATE, None, state))
}

/// The FMU state of model `M` behind a host's `fmi2FMUstate`, refusing NULL, freed and
/// foreign pointers, and another model's FMU states.
///
/// # Safety
/// `state` is NULL, from an fmi2GetFMUstate or fmi2DeSerializeFMUstate, or points to at
/// least 8 readable bytes.
#[inline(always)]
unsafe fn fmu_state_of<'a, M: Model>(
    state: fmi2FMUstate,
    function: impl ApiFunction,
) -> FmiResult<&'a mut FmuState> {
    let owner = Owners::<M>::FMU_STATE;
    // The common case inline, the refusal with its reason out of line.
    if !state.is_null() {
        if let Some(state) = Marked::of_owner(state, owner) {
            return Ok(state);
        }
    }
    refused_fmu_state(state, function, owner)
}

/// [`fmu_state_of`] for anything but an FMU state of the model: why not.
///
/// # Safety
/// As [`fmu_state_of`].
#[cold]
#[inline(never)]
unsafe fn refused_fmu_state<'a>(
    state: fmi2FMUstate,
    function: impl ApiFunction,
    owner: crate::marking::Owner,
) -> FmiResult<&'a mut FmuState> {
    Marked::from_raw(state, owner).map_err(|refusal| {
        FmiError::error(format!(
            "{}: FMUstate is {}",
            function.c_name(),
            refusal.describe(state, owner)
        ))
    })
}

/// The host's variable that holds an `fmi2FMUstate` (`fmi2FMUstate*` arguments), refusing
/// NULL and an FMU state given where the address of such a variable belongs.
///
/// # Safety
/// `slot` is NULL or points to a readable and writable `fmi2FMUstate`.
unsafe fn state_slot<'a>(
    slot: *mut fmi2FMUstate,
    function: impl ApiFunction,
) -> FmiResult<&'a mut fmi2FMUstate> {
    let value = host_value(slot, function, "FMUstate")?;
    if Marked::<()>::is_marked(slot.cast()) {
        return Err(FmiError::error(format!(
            "{}: FMUstate = {slot:p} is an object of this FMU itself, not the address of a variable \
             holding an fmi2FMUstate (pass &state)",
            function.c_name()
        )));
    }
    Ok(value)
}

/// `fmi2GetFMUstate`: a new FMU state when `*state` is NULL, else the given one overwritten.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    get_fmu_state_as::<M, _>(Function::GetFMUstate, c, state)
}

/// [`get_fmu_state`] for the function `F` of either standard.
///
/// # Safety
/// FMI 2.0 and 3.0 pointer rules (the same for this function).
#[allow(non_snake_case)]
pub(crate) unsafe fn get_fmu_state_as<M: Model, A: ApiFunction>(
    F: A,
    c: fmi2Component,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    call::<M, _>(c, F, |inst| {
        let slot = state_slot(state, F)?;
        if slot.is_null() {
            let mut state = InMemory::default();
            inst.save_fmu_state(&mut state);
            *slot = new_fmu_state::<M>(inst, state);
        } else {
            inst.save_fmu_state(&mut fmu_state_of::<M>(*slot, F)?.value);
        }
        Ok(Status::Ok)
    })
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn set_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    set_fmu_state_as::<M, _>(Function::SetFMUstate, c, state)
}

/// [`set_fmu_state`] for the function `F` of either standard.
///
/// # Safety
/// FMI 2.0 and 3.0 pointer rules (the same for this function).
#[allow(non_snake_case)]
pub(crate) unsafe fn set_fmu_state_as<M: Model, A: ApiFunction>(
    F: A,
    c: fmi2Component,
    state: fmi2FMUstate,
) -> fmi2Status {
    call::<M, _>(c, F, |inst| {
        let saved = fmu_state_of::<M>(state, F)?;
        inst.restore_fmu_state(F.c_name(), &saved.value)
    })
}

/// `fmi2FreeFMUstate`: frees `*state` and sets it to NULL; a NULL `*state` is ignored, as
/// the standard says.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    free_fmu_state_as::<M, _>(Function::FreeFMUstate, c, state)
}

/// [`free_fmu_state`] for the function `F` of either standard.
///
/// # Safety
/// FMI 2.0 and 3.0 pointer rules (the same for this function).
#[allow(non_snake_case)]
pub(crate) unsafe fn free_fmu_state_as<M: Model, A: ApiFunction>(
    F: A,
    c: fmi2Component,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    call::<M, _>(c, F, |inst| {
        let slot = state_slot(state, F)?;
        if slot.is_null() {
            return Ok(Status::Ok);
        }
        inst.fmu_states.free(fmu_state_of::<M>(*slot, F)?);
        *slot = std::ptr::null_mut();
        Ok(Status::Ok)
    })
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    serialized_fmu_state_size_as::<M, _>(Function::SerializedFMUstateSize, c, state, size)
}

/// [`serialized_fmu_state_size`] for the function `F` of either standard.
///
/// # Safety
/// FMI 2.0 and 3.0 pointer rules (the same for this function).
#[allow(non_snake_case)]
pub(crate) unsafe fn serialized_fmu_state_size_as<M: Model, A: ApiFunction>(
    F: A,
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    call::<M, _>(c, F, |inst| {
        let saved = fmu_state_of::<M>(state, F)?;
        *host_value(size, F, "size")? = inst.serialized_fmu_state_size(&saved.value.payload);
        Ok(Status::Ok)
    })
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    buffer: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    serialize_fmu_state_as::<M, _>(Function::SerializeFMUstate, c, state, buffer, size)
}

/// [`serialize_fmu_state`] for the function `F` of either standard.
///
/// # Safety
/// FMI 2.0 and 3.0 pointer rules (the same for this function).
#[allow(non_snake_case)]
pub(crate) unsafe fn serialize_fmu_state_as<M: Model, A: ApiFunction>(
    F: A,
    c: fmi2Component,
    state: fmi2FMUstate,
    buffer: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    call::<M, _>(c, F, |inst| {
        let saved = &fmu_state_of::<M>(state, F)?.value;
        // A larger buffer is fine (the size of the state is in its header).
        let length = inst.serialized_fmu_state_size(&saved.payload);
        if size < length {
            return Err(FmiError::error(format!(
                "{}: size = {size} is less than the size of this FMU state, {length} bytes (fmi2SerializedFMUstateSize)",
                F.c_name(),
            )));
        }
        let out = host_slice_mut(buffer.cast::<u8>(), size, F, "serializedState")?;
        inst.serialize_fmu_state(&saved.payload, out);
        Ok(Status::Ok)
    })
}

/// `fmi2DeSerializeFMUstate`: the bytes are checked completely (header, length, checksum,
/// every value) before an FMU state is made from them; the instance itself is not touched.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi2Component,
    buffer: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    deserialize_fmu_state_as::<M, _>(Function::DeSerializeFMUstate, c, buffer, size, state)
}

/// [`deserialize_fmu_state`] for the function `F` of either standard.
///
/// # Safety
/// FMI 2.0 and 3.0 pointer rules (the same for this function).
#[allow(non_snake_case)]
pub(crate) unsafe fn deserialize_fmu_state_as<M: Model, A: ApiFunction>(
    F: A,
    c: fmi2Component,
    buffer: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    call::<M, _>(c, F, |inst| {
        let bytes = host_slice(buffer.cast::<u8>(), size, F, "serializedState")?;
        let slot = state_slot(state, F)?;
        let reused = match slot.is_null() {
            true => None,
            false => Some(fmu_state_of::<M>(*slot, F)?),
        };
        let payload = inst.check_fmu_state(F.c_name(), bytes)?;
        match reused {
            Some(existing) => {
                let mut reused = std::mem::take(&mut existing.value.payload);
                reused.clear();
                reused.extend_from_slice(payload);
                existing.value = inst.fmu_state_of_payload(reused);
            }
            None => {
                let state = inst.fmu_state_of_payload(payload.to_vec());
                *slot = new_fmu_state::<M>(inst, state);
            }
        }
        Ok(Status::Ok)
    })
}
