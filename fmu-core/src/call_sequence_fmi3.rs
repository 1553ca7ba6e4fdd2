//! The call sequences of FMI 3.0 as tables, beside FMI 2.0's ([`crate::call_sequence`]) and
//! by the same mechanism: the functions come from the table of [`crate::fmi3_api`], and a mask
//! of states per function and interface says where it may be called (FMI 3.0 §3.2 for Model
//! Exchange, §4.2 for Co-Simulation). The states are the instance's own
//! ([`InstanceState`]), named as FMI 3.0 names them where the standards differ: Co-Simulation's
//! Step Mode is `StepComplete` (a step never runs asynchronously). FMI 3.0 has no state of a
//! failed step: an `fmi3DoStep` that returns `fmi3Discard` leaves the FMU "in the same state as
//! before the call" (§2.2.3), in Step Mode at the step's start, where everything Step Mode
//! allows may follow, another `fmi3DoStep` too
//! ([`crate::call_sequence::Standard::after_discarded_step`]); FMI 2.0's `stepFailed` is
//! allowed nothing here. FMI 3.0 has no error state: a function that returns `fmi3Error` leaves the instance in
//! Terminated (§2.3.1, super state FMU State Setable), where values may be read for
//! diagnosis and the instance reset or freed; [`crate::ffi`]'s boundary moves it there, so
//! the `error` bit the masks share with FMI 2.0 is never met.
//!
//! This FMU has no clocks, no structural parameters, no event mode in Co-Simulation
//! (`hasEventMode="false"`) and no Scheduled Execution: Configuration Mode, Clock Activation
//! Mode, Intermediate Update Mode and Reconfiguration Mode are never entered, so the
//! functions that only exist there are allowed in no state; the clock getters and setters are
//! allowed where values are, and refuse every value reference (there are no clocks).

use crate::call_sequence::{
    mask, ApiFunction, InstanceState, Interface, Standard, CS_WRITABLE, ME_READABLE, ME_RESETTABLE,
};

crate::fmi3_api!(crate::call_sequence::functions, ["FMI 3.0"]);

use InstanceState::*;

/// Super state FMU State Setable (FMI 3.0 §2.3.1), everything but `fatal`: Model Exchange
/// has no busy state, Co-Simulation's step is synchronous. Model Exchange's states are FMI
/// 2.0's; the rows where FMI 3.0's lists differ are in [`model_exchange_mask`].
const ME_ALIVE: u16 = ME_RESETTABLE;
const CS_ALIVE: u16 = mask(&[
    Instantiated,
    InitializationMode,
    StepComplete,
    Terminated,
    Error,
]);
const CS_READABLE: u16 = mask(&[InitializationMode, StepComplete, Terminated, Error]);

/// Where each kind of row of both tables is allowed, per interface: the two tables share
/// these rows and differ in the states.
struct Rows {
    /// FMU states, logging, reset, the dependency table.
    alive: u16,
    /// Getters and partial derivatives.
    readable: u16,
    /// `fmi3SetFloat32`, `fmi3SetFloat64` (Model Exchange: continuous inputs in
    /// Continuous-Time Mode too).
    float64_writable: u16,
    /// The other setters.
    writable: u16,
    terminate: u16,
}

const MODEL_EXCHANGE: Rows = Rows {
    alive: ME_ALIVE,
    readable: ME_READABLE,
    // In continuous-time mode only continuous inputs; Instance::set_real checks which
    // (Float32 has no variables here: every value reference is refused).
    float64_writable: mask(&[
        Instantiated,
        InitializationMode,
        EventMode,
        ContinuousTimeMode,
    ]),
    writable: mask(&[Instantiated, InitializationMode, EventMode]),
    terminate: mask(&[EventMode, ContinuousTimeMode]),
};

const CO_SIMULATION: Rows = Rows {
    alive: CS_ALIVE,
    readable: CS_READABLE,
    float64_writable: CS_WRITABLE,
    writable: CS_WRITABLE,
    terminate: StepComplete.bit(),
};

/// The mask of a row both tables have; 0 for every other function (the other interface's,
/// and those of modes this FMU never enters: no structural parameters, no
/// evaluateDiscreteStates, no clocks to activate).
const fn shared_row(function: Function, rows: &Rows) -> u16 {
    use Function::*;
    match function {
        SetDebugLogging
        | Reset
        | GetFMUState
        | SetFMUState
        | FreeFMUState
        | SerializedFMUStateSize
        | SerializeFMUState
        | DeserializeFMUState
        | GetNumberOfVariableDependencies
        | GetVariableDependencies => rows.alive,
        FreeInstance => rows.alive | Fatal.bit(),
        EnterInitializationMode => Instantiated.bit(),
        ExitInitializationMode => InitializationMode.bit(),
        Terminate => rows.terminate,
        GetFloat32
        | GetFloat64
        | GetInt8
        | GetUInt8
        | GetInt16
        | GetUInt16
        | GetInt32
        | GetUInt32
        | GetInt64
        | GetUInt64
        | GetBoolean
        | GetString
        | GetBinary
        | GetClock
        | GetIntervalDecimal
        | GetIntervalFraction
        | GetShiftDecimal
        | GetShiftFraction
        | GetDirectionalDerivative
        | GetAdjointDerivative => rows.readable,
        SetFloat32 | SetFloat64 => rows.float64_writable,
        SetInt8 | SetUInt8 | SetInt16 | SetUInt16 | SetInt32 | SetUInt32 | SetInt64 | SetUInt64
        | SetBoolean | SetString | SetBinary | SetClock | SetIntervalDecimal
        | SetIntervalFraction | SetShiftDecimal | SetShiftFraction => rows.writable,
        _ => 0,
    }
}

/// The states in which `function` may be called on a Model Exchange instance (FMI 3.0 §3.2).
pub const fn model_exchange_mask(function: Function) -> u16 {
    use Function::*;
    match function {
        // Instantiated and Event Mode list them (§2.3.2, §2.3.5); Continuous-Time Mode too.
        GetNumberOfContinuousStates | GetNumberOfEventIndicators => {
            mask(&[Instantiated, EventMode, ContinuousTimeMode])
        }
        // Event Mode is entered from Continuous-Time Mode (§3.2.1); Event Mode's list has no
        // fmi3EnterEventMode, fmi3SetTime nor fmi3SetContinuousStates (§2.3.5).
        EnterEventMode => ContinuousTimeMode.bit(),
        UpdateDiscreteStates | EnterContinuousTimeMode => EventMode.bit(),
        CompletedIntegratorStep | SetContinuousStates | SetTime => ContinuousTimeMode.bit(),
        // Initialization Mode, the Initialized super state and Terminated list all four
        // (§2.3.3, §2.3.4, §2.3.8); Instantiated lists none of them.
        GetEventIndicators
        | GetContinuousStates
        | GetContinuousStateDerivatives
        | GetNominalsOfContinuousStates => ME_READABLE,
        _ => shared_row(function, &MODEL_EXCHANGE),
    }
}

/// The states in which `function` may be called on a Co-Simulation instance (FMI 3.0 §4.2).
/// Event mode is not used in Co-Simulation (`hasEventMode="false"`, `eventModeUsed` is
/// refused), so the functions of event mode and of leaving it are never allowed.
pub const fn co_simulation_mask(function: Function) -> u16 {
    use Function::*;
    match function {
        GetOutputDerivatives => mask(&[StepComplete, Terminated, Error]),
        DoStep => StepComplete.bit(),
        _ => shared_row(function, &CO_SIMULATION),
    }
}

impl ApiFunction for Function {
    const STANDARD: Standard = Standard::Fmi3;
    fn c_name(self) -> &'static str {
        Function::c_name(self)
    }
    fn allowed_mask(self, interface: Interface) -> u16 {
        match interface {
            Interface::ModelExchange => model_exchange_mask(self),
            Interface::CoSimulation => co_simulation_mask(self),
        }
    }
}

/// The FMI 3.0 name of a state.
pub fn state_name(state: InstanceState) -> &'static str {
    match state {
        StepComplete => "Step Mode",
        InitializationMode => "Initialization Mode",
        EventMode => "Event Mode",
        ContinuousTimeMode => "Continuous-Time Mode",
        Instantiated => "Instantiated",
        Terminated => "Terminated",
        other => other.name(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn allowed(interface: Interface, f: Function, s: InstanceState) -> bool {
        f.allowed_mask(interface) & s.bit() != 0
    }

    #[test]
    fn the_list_has_every_function_but_the_four_without_an_instance() {
        assert_eq!(Function::ALL.len(), 75 - 4);
    }

    #[test]
    fn each_interface_refuses_the_functions_of_the_other() {
        use Function::*;
        for s in InstanceState::ALL {
            assert!(!allowed(Interface::CoSimulation, GetContinuousStates, s));
            assert!(!allowed(Interface::ModelExchange, DoStep, s));
            assert!(!allowed(
                Interface::ModelExchange,
                ActivateModelPartition,
                s
            ));
            assert!(!allowed(Interface::CoSimulation, EnterEventMode, s));
        }
        assert!(allowed(Interface::CoSimulation, DoStep, StepComplete));
        assert!(allowed(
            Interface::ModelExchange,
            UpdateDiscreteStates,
            EventMode
        ));
        assert!(!allowed(
            Interface::ModelExchange,
            UpdateDiscreteStates,
            ContinuousTimeMode
        ));
    }

    #[test]
    fn model_exchange_follows_the_lists_of_fmi3_states() {
        use Function::*;
        let me = Interface::ModelExchange;
        // Event Mode is entered from Continuous-Time Mode only; time and states are set there.
        for f in [EnterEventMode, SetTime, SetContinuousStates] {
            assert!(allowed(me, f, ContinuousTimeMode), "{f:?}");
            assert!(!allowed(me, f, EventMode), "{f:?}");
        }
        // Initialization Mode lists derivatives and nominals; Instantiated does not.
        for f in [GetContinuousStateDerivatives, GetNominalsOfContinuousStates] {
            assert!(allowed(me, f, InitializationMode), "{f:?}");
            assert!(allowed(me, f, Terminated), "{f:?}");
            assert!(!allowed(me, f, Instantiated), "{f:?}");
        }
        assert!(allowed(me, GetNumberOfContinuousStates, Instantiated));
        assert!(!allowed(me, GetNumberOfContinuousStates, Terminated));
        assert!(allowed(me, SetFloat32, ContinuousTimeMode));
    }

    #[test]
    fn an_fmi3_error_leaves_the_instance_terminated_with_fmi3_names() {
        use crate::call_sequence::Standard;
        assert_eq!(Standard::Fmi3.state_after_error(), Terminated);
        assert_eq!(Standard::Fmi2.state_after_error(), Error);
        assert_eq!(Standard::Fmi3.state_name(StepComplete), "Step Mode");
        assert_eq!(Standard::Fmi2.state_name(StepComplete), "stepComplete");
    }

    #[test]
    fn step_mode_allows_what_fmi3_allows_after_a_discarded_step_and_step_failed_nothing() {
        use crate::call_sequence::Standard;
        use Function::*;
        let cs = Interface::CoSimulation;
        let after = Standard::Fmi3.after_discarded_step();
        assert_eq!(after.state, StepComplete);
        assert!(after.back_to_start);
        for f in [
            DoStep,
            GetFloat64,
            SetFloat64,
            GetOutputDerivatives,
            Terminate,
            GetFMUState,
            SetFMUState,
            Reset,
            FreeInstance,
        ] {
            assert!(allowed(cs, f, after.state), "{f:?}");
        }
        for &f in Function::ALL {
            assert!(!allowed(cs, f, StepFailed), "{f:?} in stepFailed");
        }
        assert_eq!(
            Standard::Fmi2.after_discarded_step().state,
            InstanceState::StepFailed
        );
    }

    #[test]
    fn fatal_allows_freeing_only() {
        for &f in Function::ALL {
            for interface in Interface::ALL {
                let ok = allowed(interface, f, Fatal);
                assert_eq!(ok, f == Function::FreeInstance, "{f:?} in fatal");
            }
        }
    }
}
