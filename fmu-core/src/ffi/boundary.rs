//! What every entry point does around its body: find the instance behind the host's pointer
//! (refusing anything else, [`crate::marking`]), check the call sequence, catch panics, and
//! turn a typed error into an `fmi2Status` plus one log line; and the host's arrays, values
//! and strings as Rust references, refusing NULL and absurd counts.

use std::ffi::{CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::fenv::FmuEnvironment;

use crate::c_types::*;
use crate::call_sequence::{ApiFunction, InstanceState, Standard};
use crate::instance::{FastPath, FmiError, FmiResult, Instance};
use crate::logging::Category;
use crate::marking::{Marked, Owners, Refusal};
use crate::model::Model;

/// No host needs more value references in one call than this; a larger count is taken for a
/// corrupted argument rather than read past the end of the host's array.
pub const MAX_VALUE_REFERENCES: usize = 1 << 20;

/// What an `fmi2Component` points to.
pub type Component<M> = Marked<Instance<M>>;

pub(crate) fn status(s: Status) -> fmi2Status {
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

/// The component of model `M` behind `c`, or `None`. An instance of another model of this
/// runtime is refused with a log line through that instance's own logger (the host's
/// callback for it); other pointers cannot be logged about, having no logger.
///
/// # Safety
/// `c` is NULL or a pointer the host got from an `fmi2Instantiate`.
#[inline(always)]
pub(crate) unsafe fn component<'a, M: Model>(
    c: fmi2Component,
    function: &str,
) -> Option<&'a mut Component<M>> {
    if !c.is_null() {
        if let Some(component) = Marked::of_owner(c, Owners::<M>::COMPONENT) {
            return Some(component);
        }
    }
    other_component::<M>(c, function)
}

/// [`component`] for anything but the common case (out of line).
///
/// # Safety
/// As [`component`].
#[cold]
#[inline(never)]
unsafe fn other_component<'a, M: Model>(
    c: fmi2Component,
    function: &str,
) -> Option<&'a mut Component<M>> {
    let owner = Owners::<M>::COMPONENT;
    match Marked::from_raw(c, owner) {
        Ok(component) => Some(component),
        Err(refusal) => {
            if let Refusal::OtherModel(foreign) = &refusal {
                foreign.log_error(&format!(
                    "{function}: the component is {}",
                    refusal.describe(c, owner)
                ));
            }
            None
        }
    }
}

/// Whether a call on `c` runs its body at once: `c` is an instance of `M` with the
/// `logFmiCall` category off. Anything else (that category on, NULL, any other pointer)
/// takes the export macros' out-of-line path, [`log_call`] then the body, which refuses what
/// is no instance of `M`. The body, inlined after this test, finds its own test of the
/// pointer's mark already made.
///
/// # Safety
/// `c` is NULL or a pointer the host got from an `fmi2Instantiate`.
#[inline(always)]
pub unsafe fn unlogged<M: Model>(c: fmi2Component) -> bool {
    if c.is_null() {
        return false;
    }
    match Marked::<Instance<M>>::of_owner(c, Owners::<M>::COMPONENT) {
        Some(component) => !component.value.logger.is_enabled(Category::FmiCall),
        None => false,
    }
}

/// Writes `line()`, the `logFmiCall` line of a call on `c` with its arguments, when `c` is
/// an instance of `M` with that category on (the export macros call it out of line, when
/// [`unlogged`] is false).
///
/// # Safety
/// `c` is NULL or a pointer the host got from an `fmi2Instantiate`.
pub unsafe fn log_call<M: Model>(c: fmi2Component, line: impl FnOnce() -> String) {
    if c.is_null() {
        return;
    }
    if let Some(component) = Marked::<Instance<M>>::of_owner(c, Owners::<M>::COMPONENT) {
        let logger = &component.value.logger;
        if logger.is_enabled(Category::FmiCall) {
            logger.log(Status::Ok, Category::FmiCall, &line());
        }
    }
}

/// Runs one FMI call on an instance: pointer and call-sequence checks, panic catching, the
/// log line of an error, and the state an error moves the instance to.
///
/// # Safety
/// `c` is NULL or a pointer from an `fmi2Instantiate`.
pub(crate) unsafe fn call<M: Model, F: ApiFunction>(
    c: fmi2Component,
    function: F,
    body: impl FnOnce(&mut Instance<M>) -> FmiResult,
) -> fmi2Status {
    // The FMU's own floating-point environment until the call returns (crate::fenv).
    let _environment = FmuEnvironment::enter();
    let Some(component) = component::<M>(c, function.c_name()) else {
        return status(Status::Error);
    };
    let instance = &mut component.value;
    if !callable(instance, function) {
        return refuse_call(instance, function);
    }
    match catch_unwind(AssertUnwindSafe(|| body(instance))) {
        Ok(Ok(s)) => status(s),
        Ok(Err(error)) => fail(instance, error),
        Err(payload) => panicked(instance, function, payload),
    }
}

/// Whether `function` may be called on `instance`: the standard it was created through, and
/// its state ([`call`] refuses anything else).
#[inline(always)]
fn callable<M: Model, F: ApiFunction>(instance: &Instance<M>, function: F) -> bool {
    instance.standard == F::STANDARD
        && (function.allowed_mask(instance.interface) as u32 >> instance.state as u32) & 1 != 0
}

/// The instance behind `c` when the fast path `what` of `standard`'s function (fmi2GetReal,
/// fmi2SetReal, fmi3GetFloat64) may run on it: [`call`]'s checks for that function (a live
/// instance of this model, the standard it was created through, a state that allows the
/// call) in a few instructions ([`Instance::fast_path_allowed`]), for a fast path that cannot
/// fail, panic or compute; `None` for anything else, which the full call then refuses with
/// its log line.
///
/// # Safety
/// `c` is NULL or a pointer from an `fmi2Instantiate` / `fmi3Instantiate...`.
#[inline(always)]
pub(crate) unsafe fn fast_path<'a, M: Model>(
    c: fmi2Component,
    what: FastPath,
    standard: Standard,
) -> Option<&'a mut Instance<M>> {
    if c.is_null() {
        return None;
    }
    let instance = &mut Marked::<Instance<M>>::of_owner(c, Owners::<M>::COMPONENT)?.value;
    instance
        .fast_path_allowed(what, standard)
        .then_some(instance)
}

/// A call with a fast path: `fast` on the instance behind `c` when the fast path `what` of
/// `standard`'s function may run on it ([`fast_path`]) and `arrays` (the host's arrays are
/// there, for at least one value: [`host_arrays`]); when it returns `true`, the call's
/// answer is OK. Anything else takes `full`, the call with every check, which refuses it
/// with its log line (an `extern "C"` function, which cannot unwind, so that the fast path
/// jumps to it: no frame of its own). Inside `catch_unwind` as every call (free here: the
/// fast paths cannot panic).
///
/// # Safety
/// `c` is NULL or a pointer from an `fmi2Instantiate` / `fmi3Instantiate...`; `fast` reads
/// the host's arrays only when `arrays` holds.
#[inline(always)]
pub(crate) unsafe fn fast_or_full<M: Model>(
    c: fmi2Component,
    (what, standard): (FastPath, Standard),
    arrays: bool,
    fast: impl FnOnce(&mut Instance<M>) -> bool,
    full: impl FnOnce() -> fmi2Status,
) -> fmi2Status {
    let done = catch_unwind(AssertUnwindSafe(|| {
        match fast_path::<M>(c, what, standard) {
            Some(instance) if arrays => fast(instance),
            _ => false,
        }
    }))
    .unwrap_or(false);
    if done {
        return status(Status::Ok);
    }
    full()
}

/// Whether a fast path may take the host's arrays `a` and `b` of `n` elements: at least
/// one, not absurdly many, neither NULL (the full call refuses or answers anything else).
#[inline(always)]
pub(crate) fn host_arrays<A, B>(n: usize, a: *const A, b: *const B) -> bool {
    n.wrapping_sub(1) < MAX_VALUE_REFERENCES && !a.is_null() && !b.is_null()
}

/// The refusal of a call of another standard's function, or in a state that does not allow
/// it (out of line: the calls that pass stay short).
#[cold]
#[inline(never)]
fn refuse_call<M: Model, F: ApiFunction>(instance: &mut Instance<M>, function: F) -> fmi2Status {
    if instance.standard != F::STANDARD {
        let message = format!(
            "{}: this instance was created through the {} functions (fmi{}Instantiate...), not {}'s",
            function.c_name(),
            instance.standard.name(),
            if F::STANDARD == crate::call_sequence::Standard::Fmi2 { 3 } else { 2 },
            F::STANDARD.name()
        );
        instance
            .logger
            .log(Status::Error, Category::StatusError, &message);
        return status(Status::Error);
    }
    let mask = function.allowed_mask(instance.interface);
    let message = if mask == 0 {
        format!(
            "{} is not part of {}, which this instance was instantiated for",
            function.c_name(),
            instance.interface.name()
        )
    } else {
        format!(
            "{} is not allowed in state {}",
            function.c_name(),
            instance.standard.state_name(instance.state)
        )
    };
    fail(instance, FmiError::error(message))
}

/// A panic caught in a call: fmi2Fatal and its log line.
#[cold]
#[inline(never)]
fn panicked<M: Model, F: ApiFunction>(
    instance: &mut Instance<M>,
    function: F,
    payload: Box<dyn std::any::Any + Send>,
) -> fmi2Status {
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

/// The log line of an error, and the state it moves the instance to.
#[cold]
#[inline(never)]
pub(crate) fn fail<M: Model>(instance: &mut Instance<M>, error: FmiError) -> fmi2Status {
    instance.logger.log(
        error.status,
        Category::for_status(error.status),
        &error.message,
    );
    match error.status {
        Status::Fatal => instance.state = InstanceState::Fatal,
        Status::Error if instance.state != InstanceState::Fatal => {
            instance.state = instance.standard.state_after_error()
        }
        _ => {}
    }
    status(error.status)
}

/// Runs `body` with panics caught, in the FMU's floating-point environment: `on_panic` when
/// it panicked.
pub(crate) fn guarded<T>(body: impl FnOnce() -> T, on_panic: T) -> T {
    let _environment = FmuEnvironment::enter();
    catch_unwind(AssertUnwindSafe(body)).unwrap_or(on_panic)
}

/// A host array as a slice, refusing NULL with a positive count and absurd counts.
///
/// # Safety
/// When non-NULL, `ptr` points to `n` valid elements, as FMI requires of the host.
#[inline]
pub(crate) unsafe fn host_slice<'a, T, F: ApiFunction>(
    ptr: *const T,
    n: usize,
    function: F,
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
#[inline]
pub(crate) unsafe fn host_slice_mut<'a, T, F: ApiFunction>(
    ptr: *mut T,
    n: usize,
    function: F,
    what: &str,
) -> FmiResult<&'a mut [T]> {
    host_slice(ptr as *const T, n, function, what)?;
    if n == 0 {
        return Ok(&mut []);
    }
    Ok(std::slice::from_raw_parts_mut(ptr, n))
}

/// A host pointer to one value the FMU writes.
///
/// # Safety
/// When non-NULL, `ptr` points to a valid `T`.
pub(crate) unsafe fn host_value<'a, T, F: ApiFunction>(
    ptr: *mut T,
    function: F,
    what: &str,
) -> FmiResult<&'a mut T> {
    ptr.as_mut().ok_or_else(|| {
        FmiError::error(format!(
            "{}: {what} is NULL; it must point to where the result goes",
            function.c_name()
        ))
    })
}

/// The FMU's own copy of a host string, `None` for NULL.
pub(crate) fn c_string(ptr: fmi2String) -> Option<CString> {
    if ptr.is_null() {
        return None;
    }
    // SAFETY: a non-NULL fmi2String is a NUL-terminated string.
    Some(unsafe { CStr::from_ptr(ptr) }.to_owned())
}
