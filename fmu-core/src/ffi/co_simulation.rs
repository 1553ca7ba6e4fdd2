//! The functions of Co-Simulation only (FMI 2.0.4 §4.2): the step and the status inquiries.

use super::boundary::{call, host_slice_mut};
use crate::c_types::*;
use crate::call_sequence::Function;
use crate::instance::{FmiError, FmiResult};
use crate::model::Model;

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn do_step<M: Model>(
    c: fmi2Component,
    point: f64,
    h: f64,
    _no_set_fmu_state_prior: fmi2Boolean,
) -> fmi2Status {
    call::<M, _>(c, Function::DoStep, |inst| inst.do_step(point, h))
}

/// `fmi2CancelStep`: only meaningful while an asynchronous step runs, which never happens
/// here, so the call-sequence table refuses it in every state this FMU can be in.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn cancel_step<M: Model>(c: fmi2Component) -> fmi2Status {
    call::<M, _>(c, Function::CancelStep, |_| Ok(Status::Ok))
}

fn status_kind_name(kind: fmi2StatusKind) -> String {
    match kind {
        FMI2_DO_STEP_STATUS => "fmi2DoStepStatus".into(),
        FMI2_PENDING_STATUS => "fmi2PendingStatus".into(),
        FMI2_LAST_SUCCESSFUL_TIME => "fmi2LastSuccessfulTime".into(),
        FMI2_TERMINATED => "fmi2Terminated".into(),
        other => format!("status kind {other}"),
    }
}

/// `fmi2Discard` for status information this FMU cannot give (the standard's answer).
fn no_status<T>(function: Function, kind: fmi2StatusKind, why: &str) -> FmiResult<T> {
    Err(FmiError::discard(format!(
        "{}: no {} here: {why}",
        function.c_name(),
        status_kind_name(kind)
    )))
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn get_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    call::<M, _>(c, Function::GetStatus, |_| {
        let _ = host_slice_mut(value, 1, Function::GetStatus, "value")?;
        no_status(
            Function::GetStatus,
            kind,
            "fmi2DoStep is synchronous and never returns fmi2Pending",
        )
    })
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn get_real_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut f64,
) -> fmi2Status {
    call::<M, _>(c, Function::GetRealStatus, |inst| {
        let out = host_slice_mut(value, 1, Function::GetRealStatus, "value")?;
        if kind != FMI2_LAST_SUCCESSFUL_TIME {
            return no_status(
                Function::GetRealStatus,
                kind,
                "only fmi2LastSuccessfulTime has a Real value",
            );
        }
        out[0] = inst.time;
        Ok(Status::Ok)
    })
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn get_integer_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    call::<M, _>(c, Function::GetIntegerStatus, |_| {
        let _ = host_slice_mut(value, 1, Function::GetIntegerStatus, "value")?;
        no_status(
            Function::GetIntegerStatus,
            kind,
            "no status kind has an Integer value",
        )
    })
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn get_boolean_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    call::<M, _>(c, Function::GetBooleanStatus, |_| {
        let out = host_slice_mut(value, 1, Function::GetBooleanStatus, "value")?;
        if kind != FMI2_TERMINATED {
            return no_status(
                Function::GetBooleanStatus,
                kind,
                "only fmi2Terminated has a Boolean value",
            );
        }
        // The model never asks to end the simulation on its own.
        out[0] = FMI2_FALSE;
        Ok(Status::Ok)
    })
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn get_string_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    call::<M, _>(c, Function::GetStringStatus, |_| {
        let _ = host_slice_mut(value, 1, Function::GetStringStatus, "value")?;
        no_status(
            Function::GetStringStatus,
            kind,
            "fmi2DoStep never returns fmi2Pending",
        )
    })
}
