//! The call sequences of FMI 2.0 as tables: which function may be called in which state, one
//! table for Co-Simulation (standard §4.2.4) and one for Model Exchange (§3.2.3). An instance
//! knows which interface it was instantiated as; every entry point asks [`allowed`] before it
//! does anything.

use std::ffi::c_int;

use crate::c_types::{FMI2_CO_SIMULATION, FMI2_MODEL_EXCHANGE};

/// The interface an instance was created for (`fmuType` of `fmi2Instantiate`): the same
/// binary and model serve both.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interface {
    ModelExchange,
    CoSimulation,
}

impl Interface {
    pub const ALL: [Interface; 2] = [Interface::ModelExchange, Interface::CoSimulation];

    /// The interface of an `fmi2Type` value, `None` for any other number.
    pub fn from_fmu_type(fmu_type: c_int) -> Option<Interface> {
        match fmu_type {
            FMI2_MODEL_EXCHANGE => Some(Interface::ModelExchange),
            FMI2_CO_SIMULATION => Some(Interface::CoSimulation),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Interface::ModelExchange => "Model Exchange",
            Interface::CoSimulation => "Co-Simulation",
        }
    }
}

/// The states of an instance: those of a Co-Simulation slave and those of a Model Exchange
/// model (the first two and the last three are common to both).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InstanceState {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepInProgress,
    StepFailed,
    StepCanceled,
    EventMode,
    ContinuousTimeMode,
    Terminated,
    Error,
    Fatal,
}

impl InstanceState {
    /// Every state, in declaration order: `ALL[s as usize] == s`.
    pub const ALL: [InstanceState; 11] = [
        InstanceState::Instantiated,
        InstanceState::InitializationMode,
        InstanceState::StepComplete,
        InstanceState::StepInProgress,
        InstanceState::StepFailed,
        InstanceState::StepCanceled,
        InstanceState::EventMode,
        InstanceState::ContinuousTimeMode,
        InstanceState::Terminated,
        InstanceState::Error,
        InstanceState::Fatal,
    ];

    pub(crate) const fn bit(self) -> u16 {
        1 << self as u16
    }

    pub fn name(self) -> &'static str {
        match self {
            InstanceState::Instantiated => "instantiated",
            InstanceState::InitializationMode => "initializationMode",
            InstanceState::StepComplete => "stepComplete",
            InstanceState::StepInProgress => "stepInProgress",
            InstanceState::StepFailed => "stepFailed",
            InstanceState::StepCanceled => "stepCanceled",
            InstanceState::EventMode => "eventMode",
            InstanceState::ContinuousTimeMode => "continuousTimeMode",
            InstanceState::Terminated => "terminated",
            InstanceState::Error => "error",
            InstanceState::Fatal => "fatal",
        }
    }
}

/// Which standard's C API an instance was created through: its functions are the only ones
/// it answers (an FMI 2.0 instance given to an `fmi3` function is refused, and the reverse).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Standard {
    Fmi2,
    Fmi3,
}

impl Standard {
    pub fn name(self) -> &'static str {
        match self {
            Standard::Fmi2 => "FMI 2.0",
            Standard::Fmi3 => "FMI 3.0",
        }
    }

    /// `state` as this standard names it in log lines ("Step Mode" in FMI 3.0, "stepComplete"
    /// in FMI 2.0).
    pub fn state_name(self, state: InstanceState) -> &'static str {
        match self {
            Standard::Fmi2 => state.name(),
            Standard::Fmi3 => crate::call_sequence_fmi3::state_name(state),
        }
    }

    /// The state a call that returned `fmi2Error`/`fmi3Error` leaves an instance in: FMI 2.0's
    /// `error` (§2.1.3); FMI 3.0 has no error state, the instance is Terminated (§2.3.1).
    pub fn state_after_error(self) -> InstanceState {
        match self {
            Standard::Fmi2 => InstanceState::Error,
            Standard::Fmi3 => InstanceState::Terminated,
        }
    }

    /// What a Co-Simulation step that returned `fmi2Discard`/`fmi3Discard` leaves behind. FMI
    /// 2.0: `stepFailed` (§4.2.4), at the last accepted point (`fmi2LastSuccessfulTime`), where
    /// the master may read values and status and terminate, but not step. FMI 3.0 has no such
    /// state: `fmi3Discard` leaves the FMU "in the same state as before the call" (§2.2.3), and
    /// a transition is taken only on `fmi3OK` or `fmi3Warning` (§2.3), so the instance is back
    /// in Step Mode at the step's start, where it may step again.
    pub fn after_discarded_step(self) -> DiscardedStep {
        match self {
            Standard::Fmi2 => DiscardedStep {
                state: InstanceState::StepFailed,
                back_to_start: false,
            },
            Standard::Fmi3 => DiscardedStep {
                state: InstanceState::StepComplete,
                back_to_start: true,
            },
        }
    }
}

/// See [`Standard::after_discarded_step`].
pub struct DiscardedStep {
    /// The state the instance is in afterwards.
    pub state: InstanceState,
    /// Whether the instance goes back to the step's start even when the integrator got part
    /// of the way (a step that reached a non-finite value always does, in both standards).
    pub back_to_start: bool,
}

/// A function of a C API with a call-sequence table: FMI 2.0's [`Function`] or FMI 3.0's
/// [`crate::call_sequence_fmi3::Function`]. The boundary ([`crate::ffi`]) checks every call
/// through this trait, so both standards share one mechanism.
pub trait ApiFunction: Copy {
    const STANDARD: Standard;
    fn c_name(self) -> &'static str;
    /// The states in which the function may be called on an instance of `interface`.
    fn allowed_mask(self, interface: Interface) -> u16;
}

impl ApiFunction for Function {
    const STANDARD: Standard = Standard::Fmi2;
    #[inline]
    fn c_name(self) -> &'static str {
        Function::c_name(self)
    }
    #[inline]
    fn allowed_mask(self, interface: Interface) -> u16 {
        allowed_mask(interface, self)
    }
}

/// Writes `Function`, its list of all members and their C names from the table of either
/// standard ([`crate::fmi2_api`], [`crate::fmi3_api`]: `["FMI 2.0"]` or `["FMI 3.0"]` first),
/// leaving out the functions that take no instance.
macro_rules! functions {
    (
        [$standard:literal]
        without_instance { $($no_instance:tt)* }
        $( $group:ident { $( $function:ident $c_name:ident $body:ident ( $($arguments:tt)* )
            -> $returns:ty ; )* } )*
    ) => {
        #[doc = concat!("Every function of the ", $standard, " API that takes an instance.")]
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub enum Function {
            $($($function,)*)*
        }

        impl Function {
            /// Every function, in declaration order.
            pub const ALL: &'static [Function] = &[$($(Function::$function,)*)*];

            #[inline]
            pub fn c_name(self) -> &'static str {
                match self {
                    $($(Function::$function => stringify!($c_name),)*)*
                }
            }
        }
    };
}
pub(crate) use functions;

crate::fmi2_api!(functions, ["FMI 2.0"]);

/// The mask of a set of states (either standard's tables).
pub(crate) const fn mask(states: &[InstanceState]) -> u16 {
    let mut m = 0;
    let mut i = 0;
    while i < states.len() {
        m |= states[i].bit();
        i += 1;
    }
    m
}

use InstanceState::*;

/// The rows both interfaces have, and in which states each allows them: the two tables of
/// the standard agree on the rows and differ in the states.
struct CommonRows {
    set_debug_logging: u16,
    reset: u16,
    terminate: u16,
    get: u16,
    set_real: u16,
    set_other_types: u16,
    fmu_state: u16,
    directional_derivative: u16,
}

const CS_READABLE: u16 = mask(&[
    InitializationMode,
    StepComplete,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
]);
pub(crate) const CS_WRITABLE: u16 = mask(&[Instantiated, InitializationMode, StepComplete]);
/// Everything but a running step and `fatal`.
const CS_RESETTABLE: u16 = mask(&[
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
]);

/// FMI 2.0.4 §4.2.4.
const CO_SIMULATION: CommonRows = CommonRows {
    set_debug_logging: CS_RESETTABLE | StepInProgress.bit(),
    reset: CS_RESETTABLE,
    terminate: mask(&[StepComplete, StepFailed]),
    get: CS_READABLE,
    set_real: CS_WRITABLE,
    set_other_types: CS_WRITABLE,
    fmu_state: CS_RESETTABLE,
    directional_derivative: CS_READABLE,
};

pub(crate) const ME_READABLE: u16 = mask(&[
    InitializationMode,
    EventMode,
    ContinuousTimeMode,
    Terminated,
    Error,
]);
/// Model Exchange has no state in which an instance is busy: everything but `fatal`.
pub(crate) const ME_RESETTABLE: u16 = Instantiated.bit() | ME_READABLE;

/// FMI 2.0.4 §3.2.3.
const MODEL_EXCHANGE: CommonRows = CommonRows {
    set_debug_logging: ME_RESETTABLE,
    reset: ME_RESETTABLE,
    terminate: mask(&[EventMode, ContinuousTimeMode]),
    get: ME_READABLE,
    // In continuous-time mode only continuous inputs; Instance::set_real checks which.
    set_real: mask(&[
        Instantiated,
        InitializationMode,
        EventMode,
        ContinuousTimeMode,
    ]),
    set_other_types: mask(&[Instantiated, InitializationMode, EventMode]),
    fmu_state: ME_RESETTABLE,
    directional_derivative: ME_READABLE,
};

/// The states of a function both interfaces have, `None` for the others. FreeInstance is
/// also allowed in `fatal`: freeing is the one meaningful call left there.
#[inline]
const fn common_mask(rows: &CommonRows, function: Function) -> Option<u16> {
    use Function::*;
    Some(match function {
        SetDebugLogging => rows.set_debug_logging,
        FreeInstance => rows.reset | Fatal.bit(),
        Reset => rows.reset,
        SetupExperiment | EnterInitializationMode => Instantiated.bit(),
        ExitInitializationMode => InitializationMode.bit(),
        Terminate => rows.terminate,
        GetReal | GetInteger | GetBoolean | GetString => rows.get,
        SetReal => rows.set_real,
        SetInteger | SetBoolean | SetString => rows.set_other_types,
        GetFMUstate
        | SetFMUstate
        | FreeFMUstate
        | SerializedFMUstateSize
        | SerializeFMUstate
        | DeSerializeFMUstate => rows.fmu_state,
        GetDirectionalDerivative => rows.directional_derivative,
        _ => return None,
    })
}

/// The states in which `function` may be called on a Co-Simulation slave (FMI 2.0.4 §4.2.4);
/// the Model Exchange functions never.
#[inline]
pub const fn co_simulation_mask(function: Function) -> u16 {
    use Function::*;
    if let Some(mask) = common_mask(&CO_SIMULATION, function) {
        return mask;
    }
    match function {
        SetRealInputDerivatives => CS_WRITABLE,
        GetRealOutputDerivatives => {
            mask(&[StepComplete, StepFailed, StepCanceled, Terminated, Error])
        }
        DoStep => StepComplete.bit(),
        CancelStep => StepInProgress.bit(),
        GetStatus | GetRealStatus | GetIntegerStatus | GetBooleanStatus | GetStringStatus => {
            mask(&[StepComplete, StepInProgress, StepFailed, Terminated])
        }
        _ => 0,
    }
}

/// The states in which `function` may be called on a Model Exchange instance (FMI 2.0.4
/// §3.2.3); the Co-Simulation functions never.
#[inline]
pub const fn model_exchange_mask(function: Function) -> u16 {
    use Function::*;
    if let Some(mask) = common_mask(&MODEL_EXCHANGE, function) {
        return mask;
    }
    let evaluated = mask(&[EventMode, ContinuousTimeMode, Terminated, Error]);
    match function {
        EnterEventMode | SetTime => mask(&[EventMode, ContinuousTimeMode]),
        NewDiscreteStates | EnterContinuousTimeMode => EventMode.bit(),
        CompletedIntegratorStep | SetContinuousStates => ContinuousTimeMode.bit(),
        GetEventIndicators | GetContinuousStates => ME_READABLE,
        GetDerivatives => evaluated,
        GetNominalsOfContinuousStates => Instantiated.bit() | evaluated,
        _ => 0,
    }
}

/// The states in which `function` may be called on an instance of `interface`.
#[inline]
pub const fn allowed_mask(interface: Interface, function: Function) -> u16 {
    match interface {
        Interface::CoSimulation => co_simulation_mask(function),
        Interface::ModelExchange => model_exchange_mask(function),
    }
}

/// Whether `function` may be called in `state` on an instance of `interface`.
pub fn allowed(interface: Interface, function: Function, state: InstanceState) -> bool {
    allowed_mask(interface, function) & state.bit() != 0
}

#[cfg(test)]
mod tests {
    use super::*;
    use Function::*;

    const ME: Interface = Interface::ModelExchange;
    const CS: Interface = Interface::CoSimulation;

    const MODEL_EXCHANGE_ONLY: [Function; 10] = [
        EnterEventMode,
        NewDiscreteStates,
        EnterContinuousTimeMode,
        CompletedIntegratorStep,
        SetTime,
        SetContinuousStates,
        GetDerivatives,
        GetEventIndicators,
        GetContinuousStates,
        GetNominalsOfContinuousStates,
    ];

    const CO_SIMULATION_ONLY: [Function; 9] = [
        SetRealInputDerivatives,
        GetRealOutputDerivatives,
        DoStep,
        CancelStep,
        GetStatus,
        GetRealStatus,
        GetIntegerStatus,
        GetBooleanStatus,
        GetStringStatus,
    ];

    fn states_where(interface: Interface, function: Function) -> Vec<InstanceState> {
        InstanceState::ALL
            .into_iter()
            .filter(|s| allowed(interface, function, *s))
            .collect()
    }

    #[test]
    fn the_list_of_functions_has_the_44_of_the_api_but_the_three_without_an_instance() {
        assert_eq!(Function::ALL.len(), 44 - 3);
        let mut names: Vec<&str> = Function::ALL.iter().map(|f| f.c_name()).collect();
        names.dedup();
        assert_eq!(names.len(), 41);
    }

    #[test]
    fn state_codes_index_the_list_of_all_states() {
        for (i, s) in InstanceState::ALL.iter().enumerate() {
            assert_eq!(*s as usize, i);
        }
    }

    #[test]
    fn do_step_is_allowed_only_after_a_completed_step() {
        assert_eq!(states_where(CS, DoStep), [StepComplete]);
    }

    #[test]
    fn values_are_readable_from_initialization_on_but_not_while_a_step_runs() {
        assert!(!allowed(CS, GetReal, Instantiated));
        assert!(allowed(CS, GetReal, InitializationMode));
        assert!(allowed(CS, GetReal, Error));
        assert!(!allowed(CS, GetReal, StepInProgress));
        assert!(!allowed(CS, GetReal, Fatal));
    }

    #[test]
    fn only_freeing_is_allowed_after_a_fatal_error() {
        for interface in Interface::ALL {
            for &f in Function::ALL {
                assert_eq!(allowed(interface, f, Fatal), f == FreeInstance, "{f:?}");
            }
        }
    }

    #[test]
    fn experiment_setup_and_initialization_happen_once_before_stepping() {
        for interface in Interface::ALL {
            assert_eq!(states_where(interface, SetupExperiment), [Instantiated]);
            assert_eq!(
                states_where(interface, EnterInitializationMode),
                [Instantiated]
            );
            assert_eq!(
                states_where(interface, ExitInitializationMode),
                [InitializationMode]
            );
        }
        assert_eq!(states_where(CS, Terminate), [StepComplete, StepFailed]);
        assert_eq!(states_where(ME, Terminate), [EventMode, ContinuousTimeMode]);
    }

    #[test]
    fn each_interface_refuses_the_functions_of_the_other_in_every_state() {
        for f in MODEL_EXCHANGE_ONLY {
            assert_eq!(states_where(CS, f), [], "{f:?}");
            assert_ne!(states_where(ME, f), [], "{f:?}");
        }
        for f in CO_SIMULATION_ONLY {
            assert_eq!(states_where(ME, f), [], "{f:?}");
            assert_ne!(states_where(CS, f), [], "{f:?}");
        }
    }

    #[test]
    fn a_model_exchange_instance_never_reaches_a_co_simulation_state_and_vice_versa() {
        // No function of one interface is allowed in a state only the other one has, so a
        // mix-up of the tables shows here.
        for &f in Function::ALL {
            for s in [StepComplete, StepInProgress, StepFailed, StepCanceled] {
                assert!(!allowed(ME, f, s), "{f:?} in {s:?}");
            }
            for s in [EventMode, ContinuousTimeMode] {
                assert!(!allowed(CS, f, s), "{f:?} in {s:?}");
            }
        }
    }

    #[test]
    fn model_exchange_integrates_in_continuous_time_mode_and_handles_events_in_event_mode() {
        assert_eq!(states_where(ME, SetContinuousStates), [ContinuousTimeMode]);
        assert_eq!(
            states_where(ME, CompletedIntegratorStep),
            [ContinuousTimeMode]
        );
        assert_eq!(states_where(ME, SetTime), [EventMode, ContinuousTimeMode]);
        assert_eq!(states_where(ME, NewDiscreteStates), [EventMode]);
        assert_eq!(states_where(ME, EnterContinuousTimeMode), [EventMode]);
        assert_eq!(
            states_where(ME, EnterEventMode),
            [EventMode, ContinuousTimeMode]
        );
        assert_eq!(
            states_where(ME, GetDerivatives),
            [EventMode, ContinuousTimeMode, Terminated, Error]
        );
        assert_eq!(
            states_where(ME, GetNominalsOfContinuousStates),
            [
                Instantiated,
                EventMode,
                ContinuousTimeMode,
                Terminated,
                Error
            ]
        );
        assert_eq!(
            states_where(ME, GetContinuousStates),
            [
                InitializationMode,
                EventMode,
                ContinuousTimeMode,
                Terminated,
                Error
            ]
        );
    }

    #[test]
    fn model_exchange_sets_reals_until_continuous_time_mode_and_other_types_until_event_mode() {
        assert_eq!(
            states_where(ME, SetReal),
            [
                Instantiated,
                InitializationMode,
                EventMode,
                ContinuousTimeMode
            ]
        );
        for f in [SetInteger, SetBoolean, SetString] {
            assert_eq!(
                states_where(ME, f),
                [Instantiated, InitializationMode, EventMode]
            );
        }
    }

    #[test]
    fn fmu_states_can_be_saved_and_restored_in_every_state_but_a_running_step_and_fatal() {
        for f in [
            GetFMUstate,
            SetFMUstate,
            FreeFMUstate,
            SerializedFMUstateSize,
            SerializeFMUstate,
            DeSerializeFMUstate,
        ] {
            assert_eq!(
                states_where(CS, f),
                [
                    Instantiated,
                    InitializationMode,
                    StepComplete,
                    StepFailed,
                    StepCanceled,
                    Terminated,
                    Error
                ]
            );
            assert_eq!(
                states_where(ME, f),
                [
                    Instantiated,
                    InitializationMode,
                    EventMode,
                    ContinuousTimeMode,
                    Terminated,
                    Error
                ]
            );
        }
    }

    #[test]
    fn directional_derivatives_are_available_once_initialization_has_begun() {
        for interface in Interface::ALL {
            let states = states_where(interface, GetDirectionalDerivative);
            assert!(!states.contains(&Instantiated));
            assert!(states.contains(&InitializationMode) && states.contains(&Terminated));
        }
        assert_eq!(
            states_where(CS, GetRealOutputDerivatives),
            [StepComplete, StepFailed, StepCanceled, Terminated, Error]
        );
        assert_eq!(
            states_where(CS, SetRealInputDerivatives),
            [Instantiated, InitializationMode, StepComplete]
        );
    }
}
