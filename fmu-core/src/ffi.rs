//! The C boundary. [`export_fmi2!`](crate::export_fmi2) writes the 44 `extern "C"` functions
//! of FMI 2.0 (Model Exchange and Co-Simulation) for one model; each forwards to a generic
//! function here, which checks the pointer and the call sequence of the instance's interface,
//! catches panics, and turns a typed error into an `fmi2Status` plus one log line. Nothing
//! unwinds into the host.
//!
//! Safety: every `unsafe fn` here has the same contract, FMI 2.0's pointer rules: a component
//! is NULL or what `fmi2Instantiate` returned, and a non-NULL array holds as many elements as
//! its count says.
#![allow(clippy::missing_safety_doc)]

use std::ffi::{c_char, c_int, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::c_types::*;
use crate::fmu_state::FmuState;
use crate::instance::{FmiError, FmiResult, Instance};
use crate::logging::{Category, Logger};
use crate::model::Model;
use crate::states::{allowed, allowed_mask, Function, InstanceState, Interface};

/// Marks a live component, so that a freed or foreign pointer is refused instead of used
/// (as far as reading its first word is possible).
const MAGIC: u64 = 0x464d_4932_5255_5354;
const FREED: u64 = 0xdead_dead_dead_dead;

/// No host needs more value references in one call than this; a larger count is taken for a
/// corrupted argument rather than read past the end of the host's array.
pub const MAX_VALUE_REFERENCES: usize = 1 << 20;

#[repr(C)]
pub struct Component<M: Model> {
    magic: u64,
    instance: Instance<M>,
}

fn status(s: Status) -> fmi2Status {
    s as fmi2Status
}

fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".to_string()
    }
}

/// # Safety
/// `c` is NULL or a pointer the host got from `fmi2Instantiate` of this model.
unsafe fn component<'a, M: Model>(c: fmi2Component) -> Option<&'a mut Component<M>> {
    if c.is_null() {
        return None;
    }
    let component = &mut *(c as *mut Component<M>);
    (component.magic == MAGIC).then_some(component)
}

/// Runs one FMI call on an instance: pointer and call-sequence checks, panic catching, the
/// log line of an error, and the state an error moves the instance to.
/// # Safety
/// `c` is NULL or a pointer from `fmi2Instantiate` of this model.
unsafe fn call<M: Model>(
    c: fmi2Component,
    function: Function,
    body: impl FnOnce(&mut Instance<M>) -> FmiResult,
) -> fmi2Status {
    let Some(component) = component::<M>(c) else {
        return status(Status::Error);
    };
    let instance = &mut component.instance;
    if instance.logger.is_enabled(Category::FmiCall) {
        instance
            .logger
            .log(Status::Ok, Category::FmiCall, function.c_name());
    }
    if !allowed(instance.interface, function, instance.state) {
        let message = if allowed_mask(instance.interface, function) == 0 {
            format!(
                "{} is not part of {}, which this instance was instantiated for",
                function.c_name(),
                instance.interface.name()
            )
        } else {
            format!(
                "{} is not allowed in state {}",
                function.c_name(),
                instance.state.name()
            )
        };
        return fail(instance, FmiError::error(message));
    }
    match catch_unwind(AssertUnwindSafe(|| body(instance))) {
        Ok(Ok(s)) => status(s),
        Ok(Err(error)) => fail(instance, error),
        Err(payload) => {
            let message = format!(
                "{}: internal error ({}); the instance cannot continue, free it",
                function.c_name(),
                panic_text(payload.as_ref())
            );
            fail(
                instance,
                FmiError {
                    status: Status::Fatal,
                    message,
                },
            )
        }
    }
}

fn fail<M: Model>(instance: &mut Instance<M>, error: FmiError) -> fmi2Status {
    instance.logger.log(
        error.status,
        Category::for_status(error.status),
        &error.message,
    );
    match error.status {
        Status::Fatal => instance.state = InstanceState::Fatal,
        Status::Error if instance.state != InstanceState::Fatal => {
            instance.state = InstanceState::Error
        }
        _ => {}
    }
    status(error.status)
}

/// A host array as a slice, refusing NULL with a positive count and absurd counts.
///
/// # Safety
/// When non-NULL, `ptr` points to `n` valid elements, as FMI requires of the host.
unsafe fn host_slice<'a, T>(
    ptr: *const T,
    n: usize,
    function: Function,
    what: &str,
) -> FmiResult<&'a [T]> {
    if n == 0 {
        return Ok(&[]);
    }
    if ptr.is_null() {
        return Err(FmiError::error(format!(
            "{}: {what} is NULL but its length is {n}",
            function.c_name()
        )));
    }
    if n > MAX_VALUE_REFERENCES {
        return Err(FmiError::error(format!(
            "{}: length {n} of {what} is more than {MAX_VALUE_REFERENCES}; refusing to read that far",
            function.c_name()
        )));
    }
    Ok(std::slice::from_raw_parts(ptr, n))
}

/// # Safety
/// As [`host_slice`], for writing.
unsafe fn host_slice_mut<'a, T>(
    ptr: *mut T,
    n: usize,
    function: Function,
    what: &str,
) -> FmiResult<&'a mut [T]> {
    host_slice(ptr as *const T, n, function, what)?;
    if n == 0 {
        return Ok(&mut []);
    }
    Ok(std::slice::from_raw_parts_mut(ptr, n))
}

pub fn types_platform() -> *const c_char {
    c"default".as_ptr()
}

pub fn version() -> *const c_char {
    c"2.0".as_ptr()
}

fn c_string(ptr: fmi2String) -> Option<CString> {
    if ptr.is_null() {
        return None;
    }
    // SAFETY: a non-NULL fmi2String is a NUL-terminated string.
    Some(unsafe { CStr::from_ptr(ptr) }.to_owned())
}

/// `fmi2Instantiate`: NULL, with a logged reason, for anything but a well-formed request.
///
/// # Safety
/// Pointers are NULL or valid as FMI 2.0 defines them.
pub unsafe fn instantiate<M: Model>(
    instance_name: fmi2String,
    fmu_type: c_int,
    fmu_guid: fmi2String,
    fmu_resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    let result = catch_unwind(AssertUnwindSafe(|| {
        if functions.is_null() {
            return std::ptr::null_mut();
        }
        let functions = &*functions;
        if functions.logger.is_none() {
            return std::ptr::null_mut();
        }
        let name = c_string(instance_name).filter(|n| !n.as_bytes().is_empty());
        let has_name = name.is_some();
        let logger = Logger::new(
            functions.logger,
            functions.component_environment,
            name.unwrap_or_else(|| c"(no instance name)".to_owned()),
            logging_on != FMI2_FALSE,
        );
        let refuse = |message: String| {
            logger.log(
                Status::Error,
                Category::StatusError,
                &format!("fmi2Instantiate: {message}"),
            );
            std::ptr::null_mut()
        };
        if !has_name {
            return refuse(
                "instanceName is NULL or empty; every instance needs a name".to_string(),
            );
        }
        let Some(interface) = Interface::from_fmu_type(fmu_type) else {
            return refuse(format!(
                "fmuType = {fmu_type} is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1); {} implements both",
                M::DECLARATION.name
            ));
        };
        // A constant of this library, computed when it was compiled (crate::description).
        let expected = crate::description::guid::<M>();
        match c_string(fmu_guid) {
            Some(g) if g.as_bytes() == expected.as_bytes() => {}
            Some(g) => {
                return refuse(format!(
                    "fmuGUID = {} does not match this binary's GUID {expected}; the modelDescription.xml and the \
                     binary come from different builds",
                    g.to_string_lossy()
                ))
            }
            None => return refuse(format!("fmuGUID is NULL; expected {expected}")),
        }
        let resource_location = match c_string(fmu_resource_location) {
            None => None,
            // A lossy conversion would name another folder; bytes that are not UTF-8 are refused.
            Some(uri) => match uri
                .to_str()
                .map_err(|_| format!("'{}' is not UTF-8", uri.to_string_lossy()))
                .and_then(crate::resource_location::parse)
            {
                Ok(path) => Some(path),
                Err(why) => {
                    // This FMU reads no resources: a location it cannot use is worth a warning only.
                    logger.log(
                        Status::Warning,
                        Category::StatusWarning,
                        &format!("fmi2Instantiate: fmuResourceLocation ignored: {why}"),
                    );
                    None
                }
            },
        };
        let component = Box::new(Component::<M> {
            magic: MAGIC,
            instance: Instance::new(logger, resource_location)
                .for_interface(interface)
                .with_guid(expected.to_string()),
        });
        component.instance.log_event(|| {
            format!(
                "instantiated {} for {}",
                M::DECLARATION.name,
                interface.name()
            )
        });
        Box::into_raw(component) as fmi2Component
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// # Safety
/// `c` is NULL or from `fmi2Instantiate`; it is not used again.
pub unsafe fn free_instance<M: Model>(c: fmi2Component) {
    let Some(component) = component::<M>(c) else {
        return;
    };
    let instance = &component.instance;
    if !allowed(instance.interface, Function::FreeInstance, instance.state) {
        let message = format!(
            "fmi2FreeInstance is not allowed in state {}",
            component.instance.state.name()
        );
        component
            .instance
            .logger
            .log(Status::Error, Category::StatusError, &message);
        return;
    }
    component.magic = FREED;
    let _ = catch_unwind(AssertUnwindSafe(|| {
        drop(Box::from_raw(c as *mut Component<M>))
    }));
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn set_debug_logging<M: Model>(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    call::<M>(c, Function::SetDebugLogging, |inst| {
        let names = host_slice(categories, n, Function::SetDebugLogging, "categories")?;
        let on = logging_on != FMI2_FALSE;
        let mut parsed = Vec::with_capacity(names.len());
        for (i, &name) in names.iter().enumerate() {
            let name = c_string(name).ok_or_else(|| {
                FmiError::error(format!("fmi2SetDebugLogging: categories[{i}] is NULL"))
            })?;
            parsed.push(name.to_string_lossy().into_owned());
        }
        if parsed.is_empty() {
            inst.logger.set_all(on);
            return Ok(Status::Ok);
        }
        let unknown: Vec<&String> = parsed
            .iter()
            .filter(|name| !inst.logger.set(name, on))
            .collect();
        if unknown.is_empty() {
            return Ok(Status::Ok);
        }
        let message = format!(
            "fmi2SetDebugLogging: unknown log categories {unknown:?} ignored; the declared ones are in <LogCategories>"
        );
        inst.logger
            .log(Status::Warning, Category::StatusWarning, &message);
        Ok(Status::Warning)
    })
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn setup_experiment<M: Model>(
    c: fmi2Component,
    tolerance_defined: fmi2Boolean,
    tolerance: f64,
    start_time: f64,
    stop_time_defined: fmi2Boolean,
    stop_time: f64,
) -> fmi2Status {
    call::<M>(c, Function::SetupExperiment, |inst| {
        let tolerance = (tolerance_defined != FMI2_FALSE).then_some(tolerance);
        let stop = (stop_time_defined != FMI2_FALSE).then_some(stop_time);
        inst.setup_experiment(tolerance, start_time, stop)
    })
}

pub unsafe fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    call::<M>(c, Function::EnterInitializationMode, |inst| {
        inst.enter_initialization_mode()
    })
}

pub unsafe fn exit_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    call::<M>(c, Function::ExitInitializationMode, |inst| {
        inst.exit_initialization_mode()
    })
}

pub unsafe fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    call::<M>(c, Function::Terminate, |inst| inst.terminate())
}

pub unsafe fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
    call::<M>(c, Function::Reset, |inst| inst.reset())
}

/// fmi2Get<Type>: the host's arrays as slices, then the instance's getter.
///
/// # Safety
/// FMI 2.0 pointer rules.
unsafe fn get_values<M: Model, T>(
    c: fmi2Component,
    function: Function,
    vr: *const u32,
    n: usize,
    values: *mut T,
    get: fn(&mut Instance<M>, &[u32], &mut [T]) -> FmiResult,
) -> fmi2Status {
    call::<M>(c, function, |inst| {
        let vrs = host_slice(vr, n, function, "vr")?;
        let out = host_slice_mut(values, n, function, "value")?;
        get(inst, vrs, out)
    })
}

/// fmi2Set<Type>: the host's arrays as slices, then the instance's setter.
///
/// # Safety
/// FMI 2.0 pointer rules.
unsafe fn set_values<M: Model, T>(
    c: fmi2Component,
    function: Function,
    vr: *const u32,
    n: usize,
    values: *const T,
    set: fn(&mut Instance<M>, &[u32], &[T]) -> FmiResult,
) -> fmi2Status {
    call::<M>(c, function, |inst| {
        let vrs = host_slice(vr, n, function, "vr")?;
        let values = host_slice(values, n, function, "value")?;
        set(inst, vrs, values)
    })
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn get_real<M: Model>(
    c: fmi2Component,
    vr: *const u32,
    n: usize,
    values: *mut f64,
) -> fmi2Status {
    get_values(c, Function::GetReal, vr, n, values, Instance::<M>::get_real)
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn set_real<M: Model>(
    c: fmi2Component,
    vr: *const u32,
    n: usize,
    values: *const f64,
) -> fmi2Status {
    set_values(c, Function::SetReal, vr, n, values, Instance::<M>::set_real)
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn get_integer<M: Model>(
    c: fmi2Component,
    vr: *const u32,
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
    vr: *const u32,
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
pub unsafe fn no_variables_of_type<M: Model>(
    c: fmi2Component,
    function: Function,
    type_name: &'static str,
    vr: *const u32,
    n: usize,
) -> fmi2Status {
    call::<M>(c, function, |_| {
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

/// A host pointer to one value the FMU writes.
///
/// # Safety
/// When non-NULL, `ptr` points to a valid `T`.
unsafe fn host_value<'a, T>(ptr: *mut T, function: Function, what: &str) -> FmiResult<&'a mut T> {
    ptr.as_mut().ok_or_else(|| {
        FmiError::error(format!(
            "{}: {what} is NULL; it must point to where the result goes",
            function.c_name()
        ))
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
    call::<M>(c, function, |inst| {
        body(inst, host_slice_mut(values, n, function, what)?)
    })
}

// ---- FMU states -------------------------------------------------------------------------

/// The FMU state behind a host's `fmi2FMUstate`, refusing NULL and pointers without this
/// runtime's mark.
///
/// # Safety
/// `state` is NULL, from this FMU's fmi2GetFMUstate or fmi2DeSerializeFMUstate, or points
/// to at least 8 readable bytes.
unsafe fn fmu_state_of<'a>(state: fmi2FMUstate, function: Function) -> FmiResult<&'a mut FmuState> {
    FmuState::from_raw(state).ok_or_else(|| {
        let what = if state.is_null() {
            "NULL".to_string()
        } else {
            format!("{state:p}, which is not an FMU state of this FMU (freed already, or another FMU's)")
        };
        FmiError::error(format!("{}: FMUstate is {what}", function.c_name()))
    })
}

/// `fmi2GetFMUstate`: a new FMU state when `*state` is NULL, else the given one overwritten.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    const F: Function = Function::GetFMUstate;
    call::<M>(c, F, |inst| {
        let slot = host_value(state, F, "FMUstate")?;
        if slot.is_null() {
            let mut fresh = FmuState::new();
            inst.save_fmu_state(&mut fresh.bytes);
            *slot = FmuState::into_raw(fresh);
        } else {
            inst.save_fmu_state(&mut fmu_state_of(*slot, F)?.bytes);
        }
        Ok(Status::Ok)
    })
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn set_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    const F: Function = Function::SetFMUstate;
    call::<M>(c, F, |inst| {
        let saved = fmu_state_of(state, F)?;
        inst.restore_fmu_state(F.c_name(), &saved.bytes)
    })
}

/// `fmi2FreeFMUstate`: frees `*state` and sets it to NULL; a NULL `*state` is ignored, as
/// the standard says.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    const F: Function = Function::FreeFMUstate;
    call::<M>(c, F, |_| {
        let slot = host_value(state, F, "FMUstate")?;
        if slot.is_null() {
            return Ok(Status::Ok);
        }
        FmuState::free(fmu_state_of(*slot, F)?);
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
    const F: Function = Function::SerializedFMUstateSize;
    call::<M>(c, F, |_| {
        let saved = fmu_state_of(state, F)?;
        *host_value(size, F, "size")? = saved.bytes.len();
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
    const F: Function = Function::SerializeFMUstate;
    call::<M>(c, F, |_| {
        let saved = fmu_state_of(state, F)?;
        if size != saved.bytes.len() {
            return Err(FmiError::error(format!(
                "{}: size = {size} is not the size of this FMU state, {} bytes (fmi2SerializedFMUstateSize)",
                F.c_name(),
                saved.bytes.len()
            )));
        }
        host_slice_mut(buffer.cast::<u8>(), size, F, "serializedState")?
            .copy_from_slice(&saved.bytes);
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
    const F: Function = Function::DeSerializeFMUstate;
    call::<M>(c, F, |inst| {
        let bytes = host_slice(buffer.cast::<u8>(), size, F, "serializedState")?;
        let slot = host_value(state, F, "FMUstate")?;
        let reused = match slot.is_null() {
            true => None,
            false => Some(fmu_state_of(*slot, F)?),
        };
        inst.check_fmu_state(F.c_name(), bytes)?;
        match reused {
            Some(existing) => {
                existing.bytes.clear();
                existing.bytes.extend_from_slice(bytes);
            }
            None => {
                let mut fresh = FmuState::new();
                fresh.bytes.extend_from_slice(bytes);
                *slot = FmuState::into_raw(fresh);
            }
        }
        Ok(Status::Ok)
    })
}

// ---- Directional, input and output derivatives -----------------------------------------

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
    call::<M>(c, F, |inst| {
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
    call::<M>(c, F, |inst| {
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
    call::<M>(c, F, |inst| {
        let vrs = host_slice(vr, n, F, "vr")?;
        let orders = host_slice(order, n, F, "order")?;
        let out = host_slice_mut(value, n, F, "value")?;
        inst.get_real_output_derivatives(vrs, orders, out)
    })
}

// ---- Model Exchange -----------------------------------------------------------------------

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn enter_event_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    call::<M>(c, Function::EnterEventMode, |inst| inst.enter_event_mode())
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn new_discrete_states<M: Model>(
    c: fmi2Component,
    info: *mut fmi2EventInfo,
) -> fmi2Status {
    const F: Function = Function::NewDiscreteStates;
    call::<M>(c, F, |inst| {
        inst.new_discrete_states(host_value(info, F, "fmi2EventInfo")?)
    })
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn enter_continuous_time_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    call::<M>(c, Function::EnterContinuousTimeMode, |inst| {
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
    call::<M>(c, F, |inst| {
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
    call::<M>(c, Function::SetTime, |inst| inst.set_time(time))
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn set_continuous_states<M: Model>(
    c: fmi2Component,
    x: *const f64,
    n: usize,
) -> fmi2Status {
    const F: Function = Function::SetContinuousStates;
    call::<M>(c, F, |inst| {
        inst.set_continuous_states(host_slice(x, n, F, "x")?)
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

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn get_event_indicators<M: Model>(c: fmi2Component, n: usize) -> fmi2Status {
    call::<M>(c, Function::GetEventIndicators, |inst| {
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

// ---- Co-Simulation ------------------------------------------------------------------------

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn do_step<M: Model>(
    c: fmi2Component,
    point: f64,
    h: f64,
    _no_set_fmu_state_prior: fmi2Boolean,
) -> fmi2Status {
    call::<M>(c, Function::DoStep, |inst| inst.do_step(point, h))
}

fn status_kind_name(kind: c_int) -> String {
    match kind {
        FMI2_DO_STEP_STATUS => "fmi2DoStepStatus".into(),
        FMI2_PENDING_STATUS => "fmi2PendingStatus".into(),
        FMI2_LAST_SUCCESSFUL_TIME => "fmi2LastSuccessfulTime".into(),
        FMI2_TERMINATED => "fmi2Terminated".into(),
        other => format!("status kind {other}"),
    }
}

/// `fmi2Discard` for status information this FMU cannot give (the standard's answer).
fn no_status<T>(function: Function, kind: c_int, why: &str) -> FmiResult<T> {
    Err(FmiError::discard(format!(
        "{}: no {} here: {why}",
        function.c_name(),
        status_kind_name(kind)
    )))
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn get_status<M: Model>(c: fmi2Component, kind: c_int, value: *mut c_int) -> fmi2Status {
    call::<M>(c, Function::GetStatus, |_| {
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
    kind: c_int,
    value: *mut f64,
) -> fmi2Status {
    call::<M>(c, Function::GetRealStatus, |inst| {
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
    kind: c_int,
    value: *mut c_int,
) -> fmi2Status {
    call::<M>(c, Function::GetIntegerStatus, |_| {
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
    kind: c_int,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    call::<M>(c, Function::GetBooleanStatus, |_| {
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
    kind: c_int,
    value: *mut fmi2String,
) -> fmi2Status {
    call::<M>(c, Function::GetStringStatus, |_| {
        let _ = host_slice_mut(value, 1, Function::GetStringStatus, "value")?;
        no_status(
            Function::GetStringStatus,
            kind,
            "fmi2DoStep never returns fmi2Pending",
        )
    })
}

/// Writes the 44 C entry points of FMI 2.0 for `$model`, a type implementing [`crate::Model`].
/// Call it once, in the model's crate root.
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        #[allow(non_snake_case, clippy::missing_safety_doc)]
        mod fmi2_entry_points {
            use super::*;
            use std::ffi::{c_char, c_int};
            use $crate::c_types::*;
            use $crate::ffi;
            use $crate::states::Function;
            type M = $model;

            #[no_mangle]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
                ffi::types_platform()
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetVersion() -> *const c_char {
                ffi::version()
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetDebugLogging(
                c: fmi2Component,
                on: fmi2Boolean,
                n: usize,
                cats: *const fmi2String,
            ) -> fmi2Status {
                ffi::set_debug_logging::<M>(c, on, n, cats)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Instantiate(
                name: fmi2String,
                kind: c_int,
                guid: fmi2String,
                resources: fmi2String,
                functions: *const fmi2CallbackFunctions,
                visible: fmi2Boolean,
                logging_on: fmi2Boolean,
            ) -> fmi2Component {
                ffi::instantiate::<M>(name, kind, guid, resources, functions, visible, logging_on)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
                ffi::free_instance::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetupExperiment(
                c: fmi2Component,
                tol_defined: fmi2Boolean,
                tol: f64,
                start: f64,
                stop_defined: fmi2Boolean,
                stop: f64,
            ) -> fmi2Status {
                ffi::setup_experiment::<M>(c, tol_defined, tol, start, stop_defined, stop)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
                ffi::enter_initialization_mode::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
                ffi::exit_initialization_mode::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
                ffi::terminate::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
                ffi::reset::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetReal(
                c: fmi2Component,
                vr: *const u32,
                n: usize,
                v: *mut f64,
            ) -> fmi2Status {
                ffi::get_real::<M>(c, vr, n, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetReal(
                c: fmi2Component,
                vr: *const u32,
                n: usize,
                v: *const f64,
            ) -> fmi2Status {
                ffi::set_real::<M>(c, vr, n, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetInteger(
                c: fmi2Component,
                vr: *const u32,
                n: usize,
                v: *mut fmi2Integer,
            ) -> fmi2Status {
                ffi::get_integer::<M>(c, vr, n, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetInteger(
                c: fmi2Component,
                vr: *const u32,
                n: usize,
                v: *const fmi2Integer,
            ) -> fmi2Status {
                ffi::set_integer::<M>(c, vr, n, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBoolean(
                c: fmi2Component,
                vr: *const u32,
                n: usize,
                _v: *mut fmi2Boolean,
            ) -> fmi2Status {
                ffi::no_variables_of_type::<M>(c, Function::GetBoolean, "Boolean", vr, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetBoolean(
                c: fmi2Component,
                vr: *const u32,
                n: usize,
                _v: *const fmi2Boolean,
            ) -> fmi2Status {
                ffi::no_variables_of_type::<M>(c, Function::SetBoolean, "Boolean", vr, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetString(
                c: fmi2Component,
                vr: *const u32,
                n: usize,
                _v: *mut fmi2String,
            ) -> fmi2Status {
                ffi::no_variables_of_type::<M>(c, Function::GetString, "String", vr, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetString(
                c: fmi2Component,
                vr: *const u32,
                n: usize,
                _v: *const fmi2String,
            ) -> fmi2Status {
                ffi::no_variables_of_type::<M>(c, Function::SetString, "String", vr, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetFMUstate(
                c: fmi2Component,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                ffi::get_fmu_state::<M>(c, s)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetFMUstate(
                c: fmi2Component,
                s: fmi2FMUstate,
            ) -> fmi2Status {
                ffi::set_fmu_state::<M>(c, s)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeFMUstate(
                c: fmi2Component,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                ffi::free_fmu_state::<M>(c, s)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
                c: fmi2Component,
                s: fmi2FMUstate,
                size: *mut usize,
            ) -> fmi2Status {
                ffi::serialized_fmu_state_size::<M>(c, s, size)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(
                c: fmi2Component,
                s: fmi2FMUstate,
                b: *mut fmi2Byte,
                n: usize,
            ) -> fmi2Status {
                ffi::serialize_fmu_state::<M>(c, s, b, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
                c: fmi2Component,
                b: *const fmi2Byte,
                n: usize,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                ffi::deserialize_fmu_state::<M>(c, b, n, s)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
                c: fmi2Component,
                unknown: *const u32,
                n_unknown: usize,
                known: *const u32,
                n_known: usize,
                dv_known: *const f64,
                dv_unknown: *mut f64,
            ) -> fmi2Status {
                ffi::get_directional_derivative::<M>(
                    c, unknown, n_unknown, known, n_known, dv_known, dv_unknown,
                )
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
                ffi::enter_event_mode::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2NewDiscreteStates(
                c: fmi2Component,
                info: *mut fmi2EventInfo,
            ) -> fmi2Status {
                ffi::new_discrete_states::<M>(c, info)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
                ffi::enter_continuous_time_mode::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
                c: fmi2Component,
                no_prior: fmi2Boolean,
                enter: *mut fmi2Boolean,
                terminate: *mut fmi2Boolean,
            ) -> fmi2Status {
                ffi::completed_integrator_step::<M>(c, no_prior, enter, terminate)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, t: f64) -> fmi2Status {
                ffi::set_time::<M>(c, t)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetContinuousStates(
                c: fmi2Component,
                x: *const f64,
                n: usize,
            ) -> fmi2Status {
                ffi::set_continuous_states::<M>(c, x, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetDerivatives(
                c: fmi2Component,
                dx: *mut f64,
                n: usize,
            ) -> fmi2Status {
                ffi::get_derivatives::<M>(c, dx, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetEventIndicators(
                c: fmi2Component,
                _z: *mut f64,
                n: usize,
            ) -> fmi2Status {
                ffi::get_event_indicators::<M>(c, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetContinuousStates(
                c: fmi2Component,
                x: *mut f64,
                n: usize,
            ) -> fmi2Status {
                ffi::get_continuous_states::<M>(c, x, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
                c: fmi2Component,
                x: *mut f64,
                n: usize,
            ) -> fmi2Status {
                ffi::get_nominals_of_continuous_states::<M>(c, x, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
                c: fmi2Component,
                vr: *const u32,
                n: usize,
                order: *const fmi2Integer,
                v: *const f64,
            ) -> fmi2Status {
                ffi::set_real_input_derivatives::<M>(c, vr, n, order, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
                c: fmi2Component,
                vr: *const u32,
                n: usize,
                order: *const fmi2Integer,
                v: *mut f64,
            ) -> fmi2Status {
                ffi::get_real_output_derivatives::<M>(c, vr, n, order, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DoStep(
                c: fmi2Component,
                t: f64,
                h: f64,
                no_prior: fmi2Boolean,
            ) -> fmi2Status {
                ffi::do_step::<M>(c, t, h, no_prior)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
                ffi::cancel_step::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStatus(
                c: fmi2Component,
                kind: c_int,
                v: *mut c_int,
            ) -> fmi2Status {
                ffi::get_status::<M>(c, kind, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealStatus(
                c: fmi2Component,
                kind: c_int,
                v: *mut f64,
            ) -> fmi2Status {
                ffi::get_real_status::<M>(c, kind, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetIntegerStatus(
                c: fmi2Component,
                kind: c_int,
                v: *mut fmi2Integer,
            ) -> fmi2Status {
                ffi::get_integer_status::<M>(c, kind, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBooleanStatus(
                c: fmi2Component,
                kind: c_int,
                v: *mut fmi2Boolean,
            ) -> fmi2Status {
                ffi::get_boolean_status::<M>(c, kind, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStringStatus(
                c: fmi2Component,
                kind: c_int,
                v: *mut fmi2String,
            ) -> fmi2Status {
                ffi::get_string_status::<M>(c, kind, v)
            }
        }
    };
}

/// `fmi2CancelStep`: only meaningful while an asynchronous step runs, which never happens
/// here, so the call-sequence table refuses it in every state this FMU can be in.
pub unsafe fn cancel_step<M: Model>(c: fmi2Component) -> fmi2Status {
    call::<M>(c, Function::CancelStep, |_| Ok(Status::Ok))
}
