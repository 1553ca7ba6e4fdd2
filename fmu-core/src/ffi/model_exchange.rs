//! The functions of Model Exchange only (FMI 2.0.4 §3.2).

use super::boundary::{call, host_slice, host_slice_mut, host_value};
use crate::c_types::*;
use crate::call_sequence::Function;
use crate::instance::{FmiResult, Instance};
use crate::model::Model;

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn enter_event_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    call::<M, _>(c, Function::EnterEventMode, |inst| inst.enter_event_mode())
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn new_discrete_states<M: Model>(
    c: fmi2Component,
    info: *mut fmi2EventInfo,
) -> fmi2Status {
    const F: Function = Function::NewDiscreteStates;
    call::<M, _>(c, F, |inst| {
        inst.new_discrete_states(host_value(info, F, "fmi2EventInfo")?)
    })
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn enter_continuous_time_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    call::<M, _>(c, Function::EnterContinuousTimeMode, |inst| {
        inst.enter_continuous_time_mode()
    })
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn completed_integrator_step<M: Model>(
    c: fmi2Component,
    _no_set_fmu_state_prior: fmi2Boolean,
    enter_event_mode: *mut fmi2Boolean,
    terminate_simulation: *mut fmi2Boolean,
) -> fmi2Status {
    const F: Function = Function::CompletedIntegratorStep;
    call::<M, _>(c, F, |inst| {
        let enter = host_value(enter_event_mode, F, "enterEventMode")?;
        let terminate = host_value(terminate_simulation, F, "terminateSimulation")?;
        let (event, end) = inst.completed_integrator_step()?;
        *enter = fmi2Boolean::from(event);
        *terminate = fmi2Boolean::from(end);
        Ok(Status::Ok)
    })
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn set_time<M: Model>(c: fmi2Component, time: f64) -> fmi2Status {
    call::<M, _>(c, Function::SetTime, |inst| inst.set_time(time))
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn set_continuous_states<M: Model>(
    c: fmi2Component,
    x: *const f64,
    n: usize,
) -> fmi2Status {
    const F: Function = Function::SetContinuousStates;
    call::<M, _>(c, F, |inst| {
        inst.set_continuous_states(host_slice(x, n, F, "x")?)
    })
}

/// A call that fills a host array of `n` Reals.
///
/// # Safety
/// FMI 2.0 pointer rules.
unsafe fn fill_reals<M: Model>(
    c: fmi2Component,
    function: Function,
    values: *mut f64,
    n: usize,
    what: &str,
    body: fn(&mut Instance<M>, &mut [f64]) -> FmiResult,
) -> fmi2Status {
    call::<M, _>(c, function, |inst| {
        body(inst, host_slice_mut(values, n, function, what)?)
    })
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn get_derivatives<M: Model>(c: fmi2Component, dx: *mut f64, n: usize) -> fmi2Status {
    fill_reals::<M>(
        c,
        Function::GetDerivatives,
        dx,
        n,
        "derivatives",
        |inst, out| inst.get_derivatives(out),
    )
}

/// The models have no event indicators: only `ni = 0` is accepted (the array is not read).
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn get_event_indicators<M: Model>(
    c: fmi2Component,
    _event_indicators: *mut f64,
    n: usize,
) -> fmi2Status {
    call::<M, _>(c, Function::GetEventIndicators, |inst| {
        inst.get_event_indicators(n)
    })
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn get_continuous_states<M: Model>(
    c: fmi2Component,
    x: *mut f64,
    n: usize,
) -> fmi2Status {
    fill_reals::<M>(c, Function::GetContinuousStates, x, n, "x", |inst, out| {
        inst.get_continuous_states(out)
    })
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn get_nominals_of_continuous_states<M: Model>(
    c: fmi2Component,
    x_nominal: *mut f64,
    n: usize,
) -> fmi2Status {
    fill_reals::<M>(
        c,
        Function::GetNominalsOfContinuousStates,
        x_nominal,
        n,
        "x_nominal",
        |inst, out| inst.get_nominals_of_continuous_states(out),
    )
}
