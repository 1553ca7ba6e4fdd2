//! Unit tests of the runtime through a small test model, and of the C boundary through the
//! generic entry points (the same functions `export_fmi2!` forwards to).

use std::ffi::{c_char, c_int, c_void, CStr};
use std::sync::Mutex;

use crate::c_types::*;
use crate::declaration::*;
use crate::ffi;
use crate::model::{Differentiable, Model, Scalar, Variables};
use crate::units::*;

/// x'' = (force - k x) / mass: a spring-mass oscillator.
struct Oscillator;

crate::declare_model! {
    Oscillator {
        description: "Spring and mass",
        parameters: {
            k: Real::positive(NEWTON, 4.0, "Stiffness"),
            mass: Real::positive(KILOGRAM, 1.0, "Mass"),
        },
        inputs @ 5: {
            force: Real::finite(NEWTON, 0.0, ""),
        },
        states @ 10, derivatives @ +10: {
            x: State::exact(METRE, 1.0, ""),
            v: State::exact(METRE_PER_SECOND, 0.0, ""),
        },
        outputs @ 30: {
            energy: Output::calculated(JOULE, ""),
        },
        default_experiment: Experiment {
            start_time: 0.0,
            stop_time: 1.0,
            step_size: 0.01,
            tolerance: 1e-6,
        },
        documentation: Documentation {
            summary: "",
            equations: "",
            parameter_source: "",
        },
    }
}

impl Model for Oscillator {
    fn derivatives<T: Scalar>(p: &Parameters<T>, u: &Inputs<T>, x: &States<T>, dx: &mut States<T>) {
        dx.x = x.v;
        dx.v = (u.force - p.k * x.x) / p.mass;
    }

    fn outputs<T: Scalar>(p: &Parameters<T>, _u: &Inputs<T>, x: &States<T>, y: &mut Outputs<T>) {
        let half = T::constant(0.5);
        y.energy = half * p.mass * x.v * x.v + half * p.k * x.x * x.x;
    }

    fn check_parameters(p: &Parameters<f64>) -> Result<(), String> {
        if p.k > 1e6 * p.mass {
            return Err(format!("k = {} must be at most 1e6 * mass", p.k));
        }
        Ok(())
    }
}

/// A model whose equations panic for force = 13, to prove a panic never unwinds into the host.
struct Panicking;

impl Variables for Panicking {
    const DECLARATION: ModelDeclaration = DECLARATION;
    const NOMINALS: &'static [f64] = <Oscillator as Variables>::NOMINALS;
    type Parameters<T: Copy> = Parameters<T>;
    type Inputs<T: Copy> = Inputs<T>;
    type States<T: Copy> = States<T>;
    type Outputs<T: Copy> = Outputs<T>;
}

impl Model for Panicking {
    fn derivatives<T: Differentiable>(
        p: &Parameters<T>,
        u: &Inputs<T>,
        x: &States<T>,
        dx: &mut States<T>,
    ) {
        if u.force == T::constant(13.0) {
            panic!("model bug");
        }
        Oscillator::derivatives(p, u, x, dx)
    }
    fn outputs<T: Scalar>(_p: &Parameters<T>, _u: &Inputs<T>, _x: &States<T>, _y: &mut Outputs<T>) {
    }
}

/// Messages the logger received, per test (the environment pointer says which list).
type Log = Mutex<Vec<(c_int, String, String, String)>>;

unsafe extern "C" fn record(
    env: fmi2ComponentEnvironment,
    name: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    message: fmi2String,
) {
    let log = &*(env as *const Log);
    let text = |p: *const c_char| CStr::from_ptr(p).to_string_lossy().into_owned();
    log.lock()
        .unwrap()
        .push((status, text(name), text(category), text(message)));
}

struct Host {
    log: Box<Log>,
    callbacks: Box<fmi2CallbackFunctions>,
}

impl Host {
    fn new() -> Host {
        let log: Box<Log> = Box::new(Mutex::new(Vec::new()));
        let callbacks = Box::new(fmi2CallbackFunctions {
            logger: logger_without_arguments(record),
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: &*log as *const Log as *mut c_void,
        });
        Host { log, callbacks }
    }

    fn instantiate<M: Model>(&self, guid: &str) -> fmi2Component {
        let guid = std::ffi::CString::new(guid).unwrap();
        unsafe {
            ffi::instantiate::<M>(
                c"osc1".as_ptr(),
                FMI2_CO_SIMULATION,
                guid.as_ptr(),
                c"file:///tmp/osc/resources".as_ptr(),
                &*self.callbacks,
                FMI2_FALSE,
                FMI2_FALSE,
            )
        }
    }

    fn messages(&self) -> Vec<String> {
        self.log
            .lock()
            .unwrap()
            .iter()
            .map(|m| m.3.clone())
            .collect()
    }
}

fn initialized(host: &Host) -> fmi2Component {
    let c = host.instantiate::<Oscillator>(&crate::guid::<Oscillator>());
    assert!(!c.is_null());
    unsafe {
        assert_eq!(
            ffi::setup_experiment::<Oscillator>(c, FMI2_FALSE, 0.0, 0.0, FMI2_TRUE, 10.0),
            0
        );
        assert_eq!(ffi::enter_initialization_mode::<Oscillator>(c), 0);
        assert_eq!(ffi::exit_initialization_mode::<Oscillator>(c), 0);
    }
    c
}

fn get(c: fmi2Component, vrs: &[u32]) -> Vec<f64> {
    let mut out = vec![0.0; vrs.len()];
    assert_eq!(
        unsafe { ffi::get_real::<Oscillator>(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) },
        0
    );
    out
}

#[test]
fn instantiate_refuses_a_foreign_guid_and_logs_both_guids() {
    let host = Host::new();
    let c = host.instantiate::<Oscillator>("{not-this-one}");
    assert!(c.is_null());
    let messages = host.messages();
    assert_eq!(messages.len(), 1);
    assert!(
        messages[0].contains("{not-this-one}")
            && messages[0].contains(&crate::guid::<Oscillator>())
    );
}

#[test]
fn instantiate_refuses_null_callbacks_and_empty_names() {
    let guid = std::ffi::CString::new(crate::guid::<Oscillator>()).unwrap();
    let c = unsafe {
        ffi::instantiate::<Oscillator>(
            c"x".as_ptr(),
            1,
            guid.as_ptr(),
            std::ptr::null(),
            std::ptr::null(),
            0,
            0,
        )
    };
    assert!(c.is_null());
    let host = Host::new();
    let c = unsafe {
        ffi::instantiate::<Oscillator>(
            c"".as_ptr(),
            1,
            guid.as_ptr(),
            std::ptr::null(),
            &*host.callbacks,
            0,
            0,
        )
    };
    assert!(c.is_null());
    assert!(host.messages()[0].contains("instanceName"));
    let instantiate_as = |fmu_type: c_int| unsafe {
        ffi::instantiate::<Oscillator>(
            c"typed".as_ptr(),
            fmu_type,
            guid.as_ptr(),
            std::ptr::null(),
            &*host.callbacks,
            0,
            0,
        )
    };
    let c = instantiate_as(2);
    assert!(
        c.is_null(),
        "fmuType 2 is neither Model Exchange nor Co-Simulation"
    );
    assert!(host
        .messages()
        .last()
        .unwrap()
        .contains("fmuType = 2 is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)"));
    // The same binary is a Model Exchange FMU too.
    let c = instantiate_as(FMI2_MODEL_EXCHANGE);
    assert!(!c.is_null(), "Model Exchange is instantiated");
    unsafe { ffi::free_instance::<Oscillator>(c) };
}

#[test]
fn an_illegal_call_is_refused_logged_with_function_and_state_and_moves_to_error() {
    let host = Host::new();
    let c = host.instantiate::<Oscillator>(&crate::guid::<Oscillator>());
    let status = unsafe { ffi::do_step::<Oscillator>(c, 0.0, 0.1, FMI2_TRUE) };
    assert_eq!(status, Status::Error as i32);
    assert!(host
        .messages()
        .iter()
        .any(|m| m == "fmi2DoStep is not allowed in state instantiated"));
    let record = host.log.lock().unwrap()[0].clone();
    assert_eq!(
        (record.1.as_str(), record.2.as_str()),
        ("osc1", "logStatusError")
    );
    // In the error state only reading, resetting and freeing remain.
    assert_eq!(
        unsafe { ffi::enter_initialization_mode::<Oscillator>(c) },
        Status::Error as i32
    );
    assert_eq!(unsafe { ffi::reset::<Oscillator>(c) }, 0);
    assert_eq!(
        unsafe { ffi::enter_initialization_mode::<Oscillator>(c) },
        0
    );
    unsafe { ffi::free_instance::<Oscillator>(c) };
}

#[test]
fn a_resource_location_that_is_not_utf8_is_ignored_with_a_warning() {
    let host = Host::new();
    let guid = std::ffi::CString::new(crate::guid::<Oscillator>()).unwrap();
    let c = unsafe {
        ffi::instantiate::<Oscillator>(
            c"osc".as_ptr(),
            FMI2_CO_SIMULATION,
            guid.as_ptr(),
            c"file:///tmp/\xff".as_ptr(),
            &*host.callbacks,
            FMI2_FALSE,
            FMI2_TRUE,
        )
    };
    assert!(!c.is_null(), "this FMU reads no resources");
    let log = host.log.lock().unwrap().clone();
    assert!(log
        .iter()
        .any(|(status, _, _, message)| *status == Status::Warning as i32
            && message.contains("fmuResourceLocation ignored")
            && message.contains("not UTF-8")));
    unsafe { ffi::free_instance::<Oscillator>(c) };
}

#[test]
fn set_real_applies_all_values_or_none() {
    let host = Host::new();
    let c = host.instantiate::<Oscillator>(&crate::guid::<Oscillator>());
    let vrs = [0u32, 1, 99];
    let values = [9.0, 2.0, 1.0];
    let status = unsafe { ffi::set_real::<Oscillator>(c, vrs.as_ptr(), 3, values.as_ptr()) };
    assert_eq!(status, Status::Error as i32);
    assert!(host
        .messages()
        .iter()
        .any(|m| m.contains("value reference 99")));
    unsafe {
        ffi::reset::<Oscillator>(c);
        ffi::enter_initialization_mode::<Oscillator>(c);
    }
    assert_eq!(
        get(c, &[0, 1]),
        vec![4.0, 1.0],
        "nothing of the refused call was applied"
    );
    unsafe { ffi::free_instance::<Oscillator>(c) };
}

#[test]
fn physical_nonsense_is_refused_naming_the_parameter_and_the_rule() {
    let host = Host::new();
    let c = host.instantiate::<Oscillator>(&crate::guid::<Oscillator>());
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let status = unsafe { ffi::set_real::<Oscillator>(c, [1u32].as_ptr(), 1, [bad].as_ptr()) };
        assert_eq!(status, Status::Error as i32, "mass = {bad}");
        unsafe { ffi::reset::<Oscillator>(c) };
    }
    let messages = host.messages();
    assert!(
        messages[0].contains("mass") && messages[0].contains("> 0"),
        "{}",
        messages[0]
    );
    assert!(messages[2].contains("finite"), "{}", messages[2]);
    // A rule across parameters is checked when initialization ends.
    unsafe {
        ffi::set_real::<Oscillator>(c, [0u32].as_ptr(), 1, [1e9].as_ptr());
        ffi::enter_initialization_mode::<Oscillator>(c);
        assert_eq!(
            ffi::exit_initialization_mode::<Oscillator>(c),
            Status::Error as i32
        );
        ffi::free_instance::<Oscillator>(c);
    }
    assert!(host.messages().last().unwrap().contains("k = 1000000000"));
}

#[test]
fn parameters_and_states_are_fixed_after_initialization_but_inputs_are_not() {
    let host = Host::new();
    let c = initialized(&host);
    unsafe {
        assert_eq!(
            ffi::set_real::<Oscillator>(c, [5u32].as_ptr(), 1, [1.0].as_ptr()),
            0
        );
        for vr in [0u32, 10, 20, 30] {
            ffi::reset::<Oscillator>(c);
            ffi::setup_experiment::<Oscillator>(c, 0, 0.0, 0.0, 0, 0.0);
            ffi::enter_initialization_mode::<Oscillator>(c);
            ffi::exit_initialization_mode::<Oscillator>(c);
            assert_eq!(
                ffi::set_real::<Oscillator>(c, [vr].as_ptr(), 1, [1.0].as_ptr()),
                Status::Error as i32,
                "vr {vr}"
            );
        }
        ffi::free_instance::<Oscillator>(c);
    }
}

#[test]
fn null_arrays_with_a_count_and_absurd_counts_are_refused() {
    let host = Host::new();
    let c = initialized(&host);
    let mut out = [0.0];
    unsafe {
        assert_eq!(
            ffi::get_real::<Oscillator>(c, std::ptr::null(), 1, out.as_mut_ptr()),
            Status::Error as i32
        );
        ffi::reset::<Oscillator>(c);
        assert_eq!(
            ffi::set_real::<Oscillator>(c, [0u32].as_ptr(), 1 << 31, [1.0].as_ptr()),
            Status::Error as i32
        );
        assert_eq!(
            ffi::get_real::<Oscillator>(std::ptr::null_mut(), [0u32].as_ptr(), 1, out.as_mut_ptr()),
            3
        );
        ffi::free_instance::<Oscillator>(c);
    }
    assert!(host.messages()[0].contains("vr is NULL but its length is 1"));
}

#[test]
fn do_step_accepts_rounding_in_the_communication_point_and_refuses_real_gaps() {
    let host = Host::new();
    let c = initialized(&host);
    unsafe {
        assert_eq!(ffi::do_step::<Oscillator>(c, 0.0, 0.1, 1), 0);
        assert_eq!(
            ffi::do_step::<Oscillator>(c, 0.1 + 1e-17, 0.1, 1),
            0,
            "rounding is accepted"
        );
        assert_eq!(
            ffi::do_step::<Oscillator>(c, 0.3, 0.1, 1),
            Status::Error as i32,
            "a gap is refused"
        );
        ffi::free_instance::<Oscillator>(c);
    }
    assert!(host
        .messages()
        .iter()
        .any(|m| m.contains("not the FMU's time")));
}

#[test]
fn do_step_refuses_bad_step_sizes_and_steps_past_the_stop_time() {
    for h in [0.0, -0.1, f64::NAN, f64::INFINITY, 10.5] {
        let host = Host::new();
        let c = initialized(&host);
        assert_eq!(
            unsafe { ffi::do_step::<Oscillator>(c, 0.0, h, 1) },
            Status::Error as i32,
            "h = {h}"
        );
        unsafe { ffi::free_instance::<Oscillator>(c) };
    }
}

#[test]
fn stepping_follows_the_equations_and_status_reports_the_time() {
    let host = Host::new();
    // Steps held across communication points are as accurate as the tolerance asks (the
    // default 1e-6 gives 3e-7 here): a tolerance of 1e-11 for the bound of 1e-10.
    let c = host.instantiate::<Oscillator>(&crate::guid::<Oscillator>());
    assert!(!c.is_null());
    unsafe {
        assert_eq!(
            ffi::setup_experiment::<Oscillator>(c, FMI2_TRUE, 1e-11, 0.0, FMI2_TRUE, 10.0),
            0
        );
        assert_eq!(ffi::enter_initialization_mode::<Oscillator>(c), 0);
        assert_eq!(ffi::exit_initialization_mode::<Oscillator>(c), 0);
    }
    for i in 0..100 {
        assert_eq!(
            unsafe { ffi::do_step::<Oscillator>(c, i as f64 * 0.01, 0.01, 1) },
            0
        );
    }
    // x = cos(2 t) for k = 4, mass = 1, x(0) = 1.
    let [x, v, energy] = <[f64; 3]>::try_from(get(c, &[10, 11, 30])).unwrap();
    assert!((x - 2.0f64.cos()).abs() < 1e-10, "{x}");
    assert!((v + 2.0 * 2.0f64.sin()).abs() < 1e-10, "{v}");
    assert!((energy - 2.0).abs() < 1e-10);
    let mut time = 0.0;
    let mut terminated = 7;
    unsafe {
        assert_eq!(
            ffi::get_real_status::<Oscillator>(c, FMI2_LAST_SUCCESSFUL_TIME, &mut time),
            0
        );
        assert_eq!(
            ffi::get_boolean_status::<Oscillator>(c, FMI2_TERMINATED, &mut terminated),
            0
        );
        ffi::free_instance::<Oscillator>(c);
    }
    assert!((time - 1.0).abs() < 1e-12 && terminated == FMI2_FALSE);
}

#[test]
fn reset_restores_every_start_value_and_the_same_trajectory_follows() {
    let host = Host::new();
    let c = initialized(&host);
    let run = |c| {
        for i in 0..10 {
            unsafe { ffi::do_step::<Oscillator>(c, i as f64 * 0.1, 0.1, 1) };
        }
        get(c, &[10, 11, 30])
    };
    let first = run(c);
    unsafe {
        ffi::reset::<Oscillator>(c);
        ffi::setup_experiment::<Oscillator>(c, 0, 0.0, 0.0, 1, 10.0);
        ffi::enter_initialization_mode::<Oscillator>(c);
    }
    assert_eq!(get(c, &[0, 1, 5, 10, 11]), vec![4.0, 1.0, 0.0, 1.0, 0.0]);
    unsafe { ffi::exit_initialization_mode::<Oscillator>(c) };
    assert_eq!(run(c), first);
    unsafe { ffi::free_instance::<Oscillator>(c) };
}

#[test]
fn a_panic_in_the_model_becomes_fatal_and_only_freeing_remains() {
    let host = Host::new();
    let c = host.instantiate::<Panicking>(&crate::guid::<Panicking>());
    unsafe {
        ffi::set_real::<Panicking>(c, [5u32].as_ptr(), 1, [13.0].as_ptr());
        ffi::enter_initialization_mode::<Panicking>(c);
        assert_eq!(
            ffi::exit_initialization_mode::<Panicking>(c),
            Status::Fatal as i32
        );
        assert_eq!(ffi::reset::<Panicking>(c), Status::Error as i32);
        ffi::free_instance::<Panicking>(c);
    }
    assert!(host
        .messages()
        .iter()
        .any(|m| m.contains("model bug") && m.contains("fmi2ExitInitializationMode")));
}

#[test]
fn instances_are_independent() {
    let host = Host::new();
    let a = initialized(&host);
    let b = initialized(&host);
    unsafe {
        ffi::set_real::<Oscillator>(a, [5u32].as_ptr(), 1, [3.0].as_ptr());
        ffi::do_step::<Oscillator>(a, 0.0, 0.5, 1);
        ffi::do_step::<Oscillator>(b, 0.0, 0.5, 1);
    }
    assert_ne!(get(a, &[10]), get(b, &[10]));
    assert_eq!(get(b, &[5]), vec![0.0]);
    unsafe {
        ffi::free_instance::<Oscillator>(a);
        ffi::free_instance::<Oscillator>(b);
    }
}

// The test binary exports the oscillator's entry points, as a model crate does.
crate::export_fmi2!(Oscillator);
crate::export_fmi3!(Oscillator);

#[test]
fn debug_logging_filters_by_declared_category() {
    let host = Host::new();
    let c = initialized(&host);
    let categories = [c"logFmiCall".as_ptr()];
    unsafe {
        assert_eq!(
            ffi::set_debug_logging::<Oscillator>(c, 1, 1, categories.as_ptr()),
            0
        );
        // Through the exported entry point, which logs the call with its arguments.
        fmi2_entry_points::fmi2DoStep(c, 0.0, 0.1, 1);
        let unknown = [c"logNoSuchThing".as_ptr()];
        assert_eq!(
            ffi::set_debug_logging::<Oscillator>(c, 1, 1, unknown.as_ptr()),
            Status::Warning as i32
        );
        ffi::free_instance::<Oscillator>(c);
    }
    let log = host.log.lock().unwrap();
    assert!(log
        .iter()
        .any(|m| m.2 == "logFmiCall"
            && m.3.starts_with("fmi2DoStep(c = 0x")
            && m.3.ends_with(", currentCommunicationPoint = 0.0, communicationStepSize = 0.1, noSetFMUStatePriorToCurrentPoint = 1)")));
    assert!(
        !log.iter().any(|m| m.2 == "logEvents"),
        "logEvents stays off"
    );
    let declared: Vec<&str> = crate::logging::CATEGORIES.iter().map(|c| c.0).collect();
    assert!(log.iter().all(|m| declared.contains(&m.2.as_str())));
}

/// Issue 12, finding 3, within one binary: the functions of one model given an instance or
/// an FMU state of another refuse it with fmi2Error, never use it.
mod another_models_pointers {
    use super::*;
    use crate::test_model::Toy;

    fn toy(host: &Host) -> fmi2Component {
        let c = host.instantiate::<Toy>(crate::description::guid::<Toy>());
        assert!(!c.is_null());
        c
    }

    #[test]
    fn an_instance_of_another_model_is_refused_with_a_line_to_its_own_logger() {
        let host = Host::new();
        let oscillator = initialized(&host);
        let other = Host::new();
        let c = toy(&other);
        let mut out = [0.0];
        unsafe {
            assert_eq!(
                ffi::do_step::<Oscillator>(c, 0.0, 0.1, FMI2_TRUE),
                Status::Error as i32
            );
            assert_eq!(
                ffi::get_real::<Oscillator>(c, [0u32].as_ptr(), 1, out.as_mut_ptr()),
                Status::Error as i32
            );
            // Freeing it with the other model's function does not free it.
            ffi::free_instance::<Oscillator>(c);
        }
        let lines = other.messages();
        assert_eq!(lines.len(), 3, "{lines:?}");
        assert!(
            lines[0].starts_with("fmi2DoStep: the component is 0x")
                && lines[0].contains("which is an instance of the model Toy, not of Oscillator"),
            "{}",
            lines[0]
        );
        assert!(lines[2].starts_with("fmi2FreeInstance: "));
        let instance_names: Vec<String> = other
            .log
            .lock()
            .unwrap()
            .iter()
            .map(|m| m.1.clone())
            .collect();
        assert!(instance_names.iter().all(|n| n == "osc1"));
        // The Toy instance is untouched: still instantiated, and freed by its own model.
        unsafe {
            assert_eq!(ffi::enter_initialization_mode::<Toy>(c), 0);
            ffi::free_instance::<Toy>(c);
            ffi::free_instance::<Oscillator>(oscillator);
        }
        assert!(host.messages().is_empty(), "{:?}", host.messages());
    }

    #[test]
    fn an_fmu_state_of_another_model_is_refused_and_changes_nothing() {
        let host = Host::new();
        let oscillator = initialized(&host);
        let c = toy(&host);
        let mut state: fmi2FMUstate = std::ptr::null_mut();
        unsafe {
            assert_eq!(ffi::get_fmu_state::<Toy>(c, &mut state), 0);
            assert_eq!(
                ffi::set_fmu_state::<Oscillator>(oscillator, state),
                Status::Error as i32
            );
            let message = host.messages().pop().unwrap();
            assert!(
                message.contains("which is an FMU state of the model Toy, not of Oscillator"),
                "{message}"
            );
            // An instance where an FMU state belongs.
            ffi::reset::<Oscillator>(oscillator);
            assert_eq!(
                ffi::set_fmu_state::<Oscillator>(oscillator, oscillator),
                Status::Error as i32
            );
            let message = host.messages().pop().unwrap();
            assert!(
                message.contains("which is an instance of this FMU, not an FMU state"),
                "{message}"
            );
            ffi::reset::<Oscillator>(oscillator);
            assert_eq!(
                ffi::free_fmu_state::<Oscillator>(oscillator, &mut state),
                Status::Error as i32
            );
            assert!(!state.is_null(), "another model's FMU state was freed");
            // The state itself where the address of the variable holding it belongs.
            assert_eq!(
                ffi::free_fmu_state::<Toy>(c, state.cast()),
                Status::Error as i32
            );
            let message = host.messages().pop().unwrap();
            assert!(
                message.contains("not the address of a variable"),
                "{message}"
            );
            ffi::reset::<Toy>(c);
            assert_eq!(ffi::free_fmu_state::<Toy>(c, &mut state), 0);
            assert!(state.is_null());
            ffi::free_instance::<Toy>(c);
            ffi::free_instance::<Oscillator>(oscillator);
        }
    }
}
