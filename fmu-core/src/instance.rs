//! One instance of a model: its values, its place in the call sequence and its integrator.
//! Everything here is safe Rust with typed errors; `ffi` turns them into an `fmi2Status` and
//! one log line.
//!
//! The functions of one interface or capability live in submodules: `model_exchange` (the
//! Model Exchange functions), `partials` (directional derivatives, input and output
//! derivatives), `snapshot` (FMU states) and `time` (the rules of communication points).

mod model_exchange;
mod partials;
mod snapshot;
pub mod time;

use std::marker::PhantomData;
use std::path::PathBuf;

use crate::c_types::Status;
use crate::call_sequence::{ApiFunction, InstanceState, Interface, Standard};
use crate::declaration::{ModelDeclaration, Slot};
use crate::derivatives::{Duals, InputPolynomials};
use crate::logging::{Category, Logger};
use crate::marking::HandedOut;
use crate::model::{Model, Slices};
use crate::solver::settings::RUNTIME_REALS;
use crate::solver::{
    all_finite, BeforeStep, Integrator, SolverSettings, StateCount, MIN_RELATIVE_TOLERANCE,
};
use crate::variables::{
    may_set, places, runtime_enumeration, runtime_real, setter_rule, Causality, Column, Lookup,
    Phase, Place, Variable,
};

/// What a fast path may do in each state, by state: bit `standard` (0 for FMI 2.0, 1 for
/// FMI 3.0) where that standard's Real getter (fmi2GetReal, fmi3GetFloat64) may be called on
/// an instance of `standard` and `interface`, bit `2 + standard` where its Real setter may be
/// called and every input may be set; a standard's bits are never set on an instance of the
/// other (its calls are refused). What the fast paths test, fixed when the instance is made
/// (`ffi::boundary::fast_path`).
fn fast_states(standard: Standard, interface: Interface) -> [u8; InstanceState::ALL.len()] {
    let (get, set) = match standard {
        Standard::Fmi2 => {
            use crate::call_sequence::Function;
            (Function::GetReal, Function::SetReal).map_masks(interface)
        }
        Standard::Fmi3 => {
            use crate::call_sequence_fmi3::Function;
            (Function::GetFloat64, Function::SetFloat64).map_masks(interface)
        }
    };
    InstanceState::ALL.map(|state| {
        let reads = get & state.bit() != 0;
        let writes = set & state.bit() != 0 && may_set(Causality::Input, state);
        ((reads as u8) | (writes as u8) << 2) << standard as u8
    })
}

/// The masks of a getter and a setter for one interface.
trait MapMasks {
    fn map_masks(self, interface: Interface) -> (u16, u16);
}

impl<F: ApiFunction> MapMasks for (F, F) {
    fn map_masks(self, interface: Interface) -> (u16, u16) {
        (
            self.0.allowed_mask(interface),
            self.1.allowed_mask(interface),
        )
    }
}

/// What a fast path does ([`fast_states`]).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) enum FastPath {
    /// Read Real values.
    Read = 0,
    /// Write inputs.
    WriteInputs = 2,
}

/// Holds a model's [`Lookup`] as a constant, evaluated when the library is compiled.
struct Compiled<M>(PhantomData<M>);

impl<M: Model> Compiled<M> {
    const LOOKUP: &'static Lookup = &Lookup::of(&M::DECLARATION);
}

/// The state count of model `M`, a constant of its declaration (the integrator's kernels
/// are loops of that length).
struct StatesOf<M>(PhantomData<M>);

impl<M: Model> StateCount for StatesOf<M> {
    const FIXED: Option<usize> = Some(M::DECLARATION.states.len());
}

/// Where the variable `vr` of model `M` lives (a constant table: [`Lookup`]).
#[inline]
pub(crate) fn place_of<M: Model>(vr: u32) -> Option<Place> {
    Compiled::<M>::LOOKUP.place(&M::DECLARATION, vr)
}

/// A failed call: the status to return and the one line that says why.
#[derive(Debug, Clone, PartialEq)]
pub struct FmiError {
    pub status: Status,
    pub message: String,
}

impl FmiError {
    pub fn error(message: impl Into<String>) -> FmiError {
        FmiError {
            status: Status::Error,
            message: message.into(),
        }
    }
    pub fn discard(message: impl Into<String>) -> FmiError {
        FmiError {
            status: Status::Discard,
            message: message.into(),
        }
    }
}

pub type FmiResult<T = Status> = Result<T, FmiError>;

/// The Real values of an instance, by role, in declaration order. `repr(C)`: five arrays of
/// one type, laid out as an array of five ([`Values::column_values`]).
#[derive(Clone, Debug, PartialEq)]
#[repr(C)]
pub struct Values {
    pub parameters: Vec<f64>,
    pub inputs: Vec<f64>,
    pub states: Vec<f64>,
    pub derivatives: Vec<f64>,
    pub outputs: Vec<f64>,
}

impl Values {
    /// The start values of a declaration; derivatives, calculated states and calculated
    /// outputs are computed.
    pub fn start(decl: &ModelDeclaration) -> Values {
        Values {
            parameters: decl.parameters.iter().map(|v| v.start).collect(),
            inputs: decl.inputs.iter().map(|v| v.start).collect(),
            states: decl.states.iter().map(|s| s.start_value()).collect(),
            derivatives: vec![0.0; decl.states.len()],
            outputs: decl
                .outputs
                .iter()
                .map(|o| o.initial.start().unwrap_or(0.0))
                .collect(),
        }
    }

    /// The five arrays, in the order of [`Values::column`].
    #[inline]
    fn columns(&self) -> [&[f64]; 5] {
        [
            &self.parameters,
            &self.inputs,
            &self.states,
            &self.derivatives,
            &self.outputs,
        ]
    }

    /// [`Values::columns`], to write.
    #[inline]
    fn columns_mut(&mut self) -> [&mut [f64]; 5] {
        [
            &mut self.parameters,
            &mut self.inputs,
            &mut self.states,
            &mut self.derivatives,
            &mut self.outputs,
        ]
    }

    /// Column `column` of [`Values::columns`], found by an address computation rather than
    /// a branch per column.
    #[inline(always)]
    fn column_values(&self, column: Column) -> &[f64] {
        const _: () = assert!(size_of::<Values>() == size_of::<[Vec<f64>; 5]>());
        // SAFETY: `repr(C)` with five fields of type `Vec<f64>` and nothing else: the fields
        // follow each other without padding, which is the layout of `[Vec<f64>; 5]`.
        let all = unsafe { &*(self as *const Values).cast::<[Vec<f64>; 5]>() };
        &all[column as usize]
    }

    /// Which of [`Values::columns`] holds `slot`, and where.
    #[inline]
    fn column(slot: Slot) -> (usize, usize) {
        match slot {
            Slot::Parameter(i) => (0, i),
            Slot::Input(i) => (1, i),
            Slot::State(i) => (2, i),
            Slot::Derivative(i) => (3, i),
            Slot::Output(i) => (4, i),
        }
    }

    /// Whether every value is finite.
    fn all_finite(&self) -> bool {
        self.columns().into_iter().all(all_finite)
    }

    #[inline]
    fn get(&self, slot: Slot) -> f64 {
        match slot {
            Slot::Parameter(i) => self.parameters[i],
            Slot::Input(i) => self.inputs[i],
            Slot::State(i) => self.states[i],
            Slot::Derivative(i) => self.derivatives[i],
            Slot::Output(i) => self.outputs[i],
        }
    }

    #[inline]
    fn set(&mut self, slot: Slot, value: f64) {
        match slot {
            Slot::Parameter(i) => self.parameters[i] = value,
            Slot::Input(i) => self.inputs[i] = value,
            Slot::State(i) => self.states[i] = value,
            Slot::Derivative(i) => self.derivatives[i] = value,
            Slot::Output(i) => self.outputs[i] = value,
        }
    }
}

/// How far an instance's derivatives and outputs agree with its parameters, inputs and
/// states. The low five bits of each are the columns of [`Values`] the getters' fast paths
/// may read, bit `Column as u8` for each ([`Instance::readable_columns`]); the other kinds
/// have none and differ above them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
enum Computed {
    /// Not since one of those changed.
    Stale = 0,
    /// The outputs do; the derivatives not (a step answered from the held step's polynomial
    /// computes them only when they are read).
    Outputs = 1 << 5,
    /// Both do.
    All = 2 << 5,
    /// As `Outputs`, and every value of [`Values`] but the derivatives is finite.
    OutputsFinite = ALL_COLUMNS & !(1 << Column::Derivative as u8),
    /// As `All`, and every value of [`Values`] is finite.
    ///
    /// `OutputsFinite` and `Finite` are what the getters' fast paths read in, without testing
    /// each value (the derivatives in `Finite` only). Set where the values are computed: by
    /// [`Instance::compute`], which tests them all, and by `fmi2DoStep`, which keeps no point
    /// with a state or output that is not finite and tests the derivatives (and the inputs
    /// that follow polynomials); the parameters and the other inputs are finite whenever a
    /// step runs (a setter takes only finite values, every start value is one, and
    /// fmi2ExitInitializationMode refuses a value that is not).
    Finite = ALL_COLUMNS,
}

/// Every column of [`Values`], one bit each.
const ALL_COLUMNS: u8 = (1 << 5) - 1;

/// The experiment set by `fmi2SetupExperiment`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ExperimentSetup {
    pub tolerance: Option<f64>,
    pub start_time: f64,
    pub stop_time: Option<f64>,
}

pub struct Instance<M: Model> {
    pub logger: Logger,
    /// Model Exchange or Co-Simulation, fixed at instantiation.
    pub interface: Interface,
    /// The C API it was created through (FMI 2.0 or 3.0), fixed at instantiation.
    pub standard: Standard,
    /// The model's GUID, which its serialized FMU states carry.
    guid: &'static str,
    pub state: InstanceState,
    /// [`fast_states`] of `standard` and `interface`.
    fast_states: [u8; InstanceState::ALL.len()],
    pub resource_location: Option<PathBuf>,
    pub values: Values,
    /// How far derivatives and outputs agree with the current parameters, inputs and states.
    computed: Computed,
    pub time: f64,
    pub experiment: ExperimentSetup,
    /// The runtime's parameters `solver` and `fixed_step`.
    pub solver: SolverSettings,
    integrator: Integrator,
    /// The states at the start of the current `fmi2DoStep`, to return to.
    step_start: Vec<f64>,
    /// Co-Simulation: the input derivatives of `fmi2SetRealInputDerivatives`.
    input_polynomials: InputPolynomials,
    /// Work arrays of the dual-number evaluations, allocated by the first call that needs
    /// them (most Co-Simulation hosts never do).
    duals: Option<Box<Duals>>,
    /// The FMU states handed to the host and not freed yet, freed with the instance.
    pub fmu_states: HandedOut<crate::fmu_state::InMemory>,
    /// The length of this model's FMU state payload (measured once: it depends only on
    /// the model).
    fmu_state_length: usize,
    _model: PhantomData<M>,
}

impl<M: Model> Instance<M> {
    pub fn new(logger: Logger, resource_location: Option<PathBuf>) -> Instance<M> {
        let decl = &M::DECLARATION;
        let mut instance = Instance {
            logger,
            interface: Interface::CoSimulation,
            standard: Standard::Fmi2,
            guid: crate::description::guid::<M>(),
            state: InstanceState::Instantiated,
            fast_states: fast_states(Standard::Fmi2, Interface::CoSimulation),
            resource_location,
            values: Values::start(decl),
            computed: Computed::Stale,
            time: 0.0,
            experiment: ExperimentSetup::default(),
            solver: SolverSettings::default(),
            integrator: Integrator::new(M::NOMINALS),
            step_start: vec![0.0; decl.states.len()],
            input_polynomials: InputPolynomials::new(decl.inputs.len()),
            duals: None,
            fmu_states: HandedOut::default(),
            fmu_state_length: 0,
            _model: PhantomData,
        };
        instance.fmu_state_length = instance.measure_fmu_state();
        instance
    }

    /// The same instance for another interface (a new instance is a Co-Simulation slave).
    pub fn for_interface(mut self, interface: Interface) -> Instance<M> {
        self.interface = interface;
        self.fast_states = fast_states(self.standard, interface);
        self
    }

    /// The same instance for the functions of another standard (a new instance is FMI 2.0's).
    pub fn for_standard(mut self, standard: Standard) -> Instance<M> {
        self.standard = standard;
        self.fast_states = fast_states(standard, self.interface);
        self
    }

    /// Whether the fast path `what` of `standard`'s function may run on this instance in its
    /// state (the call-sequence check of its function, [`fast_states`]: a load and a bit
    /// test).
    #[inline(always)]
    pub(crate) fn fast_path_allowed(&self, what: FastPath, standard: Standard) -> bool {
        self.fast_states[self.state as usize] & 1 << (what as u8 + standard as u8) != 0
    }

    /// The same instance, carrying another GUID into its serialized FMU states (tests: a
    /// state of another model).
    pub fn with_guid(mut self, guid: &'static str) -> Instance<M> {
        self.guid = guid;
        self
    }

    pub fn log_event(&self, message: impl FnOnce() -> String) {
        if self.logger.is_enabled(Category::Events) {
            self.logger.log(Status::Ok, Category::Events, &message());
        }
    }

    /// Where the variable `vr` lives, refused unless it is a variable of this FMU.
    fn place(&self, function: &str, vr: u32) -> FmiResult<Place> {
        place_of::<M>(vr).ok_or_else(|| {
            FmiError::error(format!(
                "{function}: value reference {vr} is not a variable of {}",
                M::DECLARATION.name
            ))
        })
    }

    /// The variable `vr`, refused unless it is a Real variable of this FMU.
    fn real_variable(&self, function: &str, vr: u32) -> FmiResult<Variable<'static>> {
        let variable = Variable::of(&M::DECLARATION, self.place(function, vr)?);
        if variable.is_real() {
            return Ok(variable);
        }
        Err(FmiError::error(format!(
            "{function}: value reference {vr} ({}) is not a Real variable of {}",
            variable.name,
            M::DECLARATION.name
        )))
    }

    /// The model's slot of `vr`, refused unless it is a variable of the equations.
    fn slot(&self, function: &str, vr: u32) -> FmiResult<Slot> {
        let place = self.place(function, vr)?;
        match place {
            Place::Model(slot) => Ok(slot),
            _ => Err(FmiError::error(format!(
                "{function}: value reference {vr} ({}) is a parameter of the runtime, not a variable \
                 of the equations of {}",
                Variable::of(&M::DECLARATION, place).name,
                M::DECLARATION.name
            ))),
        }
    }

    /// The value of a Real variable.
    fn real(&self, place: Place) -> f64 {
        match (place, runtime_real(place)) {
            (Place::Model(slot), _) => self.values.get(slot),
            (_, Some(runtime)) => (runtime.get)(&self.solver),
            _ => f64::NAN,
        }
    }

    /// Writes a Real variable's value, already checked against its rule.
    fn set_real_value(&mut self, place: Place, value: f64) {
        match (place, runtime_real(place)) {
            (Place::Model(slot), _) => self.values.set(slot, value),
            (_, Some(runtime)) => (runtime.set)(&mut self.solver, value),
            _ => {}
        }
    }

    /// Whether the variables with `initial="exact"` are still knowns that the host sets.
    pub(crate) fn before_initialization_ends(&self) -> bool {
        Phase::of(self.state) == Phase::Initialization
    }

    /// Brings derivatives and outputs up to date with parameters, inputs and states; before
    /// initialization ends, first the calculated states from the exact variables.
    #[inline]
    fn compute(&mut self) {
        match self.computed {
            Computed::Stale => self.recompute(),
            Computed::Outputs | Computed::OutputsFinite => {
                let v = &mut self.values;
                M::slice_derivatives(&v.parameters, &v.inputs, &v.states, &mut v.derivatives);
                self.computed = Computed::All;
            }
            Computed::All | Computed::Finite => {}
        }
        if self.computed == Computed::All && self.values.all_finite() {
            self.computed = Computed::Finite;
        }
    }

    #[inline(never)]
    fn recompute(&mut self) {
        let initializing = self.before_initialization_ends();
        let v = &mut self.values;
        if initializing {
            M::slice_initial_states(&v.parameters, &v.inputs, &v.outputs, &mut v.states);
            // The outputs with `initial="exact"` keep what the host set: put aside while the
            // equations give every output (an allocation only for a model with such outputs,
            // and only before initialization ends).
            let outputs = M::DECLARATION.outputs.iter().enumerate();
            let kept: Vec<(usize, f64)> = outputs
                .filter(|(_, o)| o.initial.is_exact())
                .map(|(i, _)| (i, v.outputs[i]))
                .collect();
            M::slice_outputs(&v.parameters, &v.inputs, &v.states, &mut v.outputs);
            for (i, value) in kept {
                v.outputs[i] = value;
            }
        } else {
            M::slice_outputs(&v.parameters, &v.inputs, &v.states, &mut v.outputs);
        }
        M::slice_derivatives(&v.parameters, &v.inputs, &v.states, &mut v.derivatives);
        self.computed = Computed::All;
    }

    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> FmiResult {
        if !start.is_finite() {
            return Err(FmiError::error(format!(
                "fmi2SetupExperiment: startTime {start} must be finite"
            )));
        }
        if let Some(tol) = tolerance {
            if !(tol > 0.0 && tol.is_finite()) {
                return Err(FmiError::error(format!(
                    "fmi2SetupExperiment: tolerance {tol} must be finite and > 0"
                )));
            }
        }
        if let Some(stop) = stop {
            if stop.is_nan() || stop < start {
                return Err(FmiError::error(format!(
                    "fmi2SetupExperiment: stopTime {stop} must not be before startTime {start}"
                )));
            }
        }
        self.experiment = ExperimentSetup {
            tolerance,
            start_time: start,
            stop_time: stop,
        };
        self.time = start;
        // Times of the integrator are offsets from the start.
        self.integrator.restart();
        if let Some(tol) = tolerance.filter(|&tol| tol < MIN_RELATIVE_TOLERANCE) {
            let message = format!(
                "fmi2SetupExperiment: tolerance {tol:e} is below what f64 arithmetic can honour; \
                 the integrator uses {MIN_RELATIVE_TOLERANCE:e}"
            );
            self.logger
                .log(Status::Warning, Category::StatusWarning, &message);
            return Ok(Status::Warning);
        }
        Ok(Status::Ok)
    }

    pub fn enter_initialization_mode(&mut self) -> FmiResult {
        self.time = self.experiment.start_time;
        self.state = InstanceState::InitializationMode;
        self.computed = Computed::Stale;
        self.integrator.restart();
        Ok(Status::Ok)
    }

    pub fn exit_initialization_mode(&mut self) -> FmiResult {
        M::slice_check_parameters(&self.values.parameters)
            .map_err(|rule| FmiError::error(format!("fmi2ExitInitializationMode: {rule}")))?;
        // The calculated states from the exact variables as the host left them, then every
        // output (the exact ones too) from the states.
        self.compute();
        // Model Exchange starts in event mode (no events ever happen, the host leaves it at
        // once); a Co-Simulation slave is ready for its first step.
        self.state = match self.interface {
            Interface::ModelExchange => InstanceState::EventMode,
            Interface::CoSimulation => InstanceState::StepComplete,
        };
        self.computed = Computed::Stale;
        self.integrator.restart();
        self.compute();
        if let Some(bad) = self.first_non_finite() {
            return Err(FmiError::error(format!(
                "fmi2ExitInitializationMode: {bad} is not finite at the initial point"
            )));
        }
        self.log_event(|| format!("initialized at t = {}", self.time));
        Ok(Status::Ok)
    }

    /// The name of the first Real variable (by value reference) that is not finite.
    fn first_non_finite(&self) -> Option<String> {
        let v = &self.values;
        let model = [
            &v.parameters,
            &v.inputs,
            &v.states,
            &v.derivatives,
            &v.outputs,
        ];
        let mut runtime = RUNTIME_REALS.iter().map(|r| (r.get)(&self.solver));
        if model.iter().all(|s| s.iter().all(|x| x.is_finite())) && runtime.all(f64::is_finite) {
            return None;
        }
        // Rare (a step that failed): the name, in value-reference order.
        let decl = &M::DECLARATION;
        let mut places: Vec<(u32, Place)> = places(decl).collect();
        places.sort_unstable_by_key(|(vr, _)| *vr);
        places
            .iter()
            .find(|(_, place)| {
                Variable::of(decl, *place).is_real() && !self.real(*place).is_finite()
            })
            .map(|(_, place)| Variable::of(decl, *place).name.to_string())
    }

    pub fn terminate(&mut self) -> FmiResult {
        self.state = InstanceState::Terminated;
        self.log_event(|| {
            let work = self.integrator.statistics();
            format!(
                "terminated at t = {}; solver {} at relative tolerance {}: {} right-hand-side evaluations, \
                 {} internal steps accepted, {} rejected",
                self.time,
                self.solver.method.name(),
                self.relative_tolerance(),
                work.evaluations,
                work.accepted_steps,
                work.rejected_steps
            )
        });
        Ok(Status::Ok)
    }

    /// The integrator's relative tolerance: the experiment's, else the model's
    /// DefaultExperiment tolerance, and never below what f64 arithmetic can honour.
    pub fn relative_tolerance(&self) -> f64 {
        self.experiment
            .tolerance
            .unwrap_or(M::DECLARATION.default_experiment.tolerance)
            .max(MIN_RELATIVE_TOLERANCE)
    }

    pub fn reset(&mut self) -> FmiResult {
        self.values = Values::start(&M::DECLARATION);
        self.input_polynomials.clear();
        self.computed = Computed::Stale;
        self.experiment = ExperimentSetup::default();
        self.time = 0.0;
        self.solver = SolverSettings::default();
        self.integrator.reset();
        self.state = InstanceState::Instantiated;
        self.log_event(|| "reset to the start values".to_string());
        Ok(Status::Ok)
    }

    /// fmi2GetReal's fast path: the values of `vrs` into `out` when they are up to date, are
    /// in the value arrays, their value references in the lookup table, and all finite, with
    /// no floating-point arithmetic (the host's environment is fine for it); `false`, with
    /// `out` partly written, for anything else: [`Instance::get_real`] then answers.
    #[inline(always)]
    pub fn read_reals(&self, vrs: &[u32], out: &mut [f64]) -> bool {
        let columns = self.readable_columns();
        // One value (a controller's output) without the loop's counter and constants.
        if let ([vr], [value]) = (vrs, &mut *out) {
            return self.read_real(*vr, value, columns);
        }
        columns != 0
            && vrs
                .iter()
                .zip(out.iter_mut())
                .all(|(&vr, value)| self.read_real(vr, value, columns))
    }

    /// fmi3GetFloat64's fast path: [`Instance::read_reals`] for FMI 3.0's value references,
    /// where an array's stands for its elements ([`crate::arrays`]), `out` exactly as many
    /// values as they have; `false` for anything else (then [`Instance::get_real`] through
    /// the full call answers, which also refuses another element of an array and a wrong
    /// count). The independent variable `time` is left to the full call.
    #[inline(always)]
    pub fn read_elements(&self, vrs: &[u32], out: &mut [f64]) -> bool {
        let columns = self.readable_columns();
        if columns == 0 {
            return false;
        }
        let mut at = 0;
        for &vr in vrs {
            let Some(elements) = Compiled::<M>::LOOKUP.fmi3_elements(vr) else {
                return false;
            };
            let Some(values) = out.get_mut(at..at + elements) else {
                return false;
            };
            if !self.read_reals_from(vr, values, columns) {
                return false;
            }
            at += elements;
        }
        at == out.len()
    }

    /// The values of the variables `first`, `first + 1`, ... into `out` ([`Instance::read_real`]
    /// each), the common case of one value apart.
    #[inline(always)]
    fn read_reals_from(&self, first: u32, out: &mut [f64], columns: u8) -> bool {
        if let [value] = out {
            return self.read_real(first, value, columns);
        }
        (first..)
            .zip(out)
            .all(|(vr, value)| self.read_real(vr, value, columns))
    }

    /// The columns of [`Values`] a getter's fast path may read, bit `column` for each (and
    /// tests no value there): those up to date, when all of them are finite; none else.
    #[inline(always)]
    fn readable_columns(&self) -> u8 {
        self.computed as u8 & ALL_COLUMNS
    }

    /// The value of the model variable `vr` into `out` when it is in the lookup table and in
    /// one of `columns` ([`Instance::readable_columns`]: then it is finite), the fast paths'
    /// one read (`false` for anything else), with no floating-point arithmetic.
    #[inline(always)]
    fn read_real(&self, vr: u32, out: &mut f64, columns: u8) -> bool {
        let Some((column, i)) = Compiled::<M>::LOOKUP.entry(vr) else {
            return false;
        };
        if columns >> column as u8 & 1 == 0 {
            return false;
        }
        // No variable there: NO_INDEX, past the end of every column.
        let Some(value) = self.values.column_values(column).get(i) else {
            return false;
        };
        *out = *value;
        true
    }

    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> FmiResult {
        self.compute();
        let columns = self.values.columns();
        for (&vr, value) in vrs.iter().zip(out.iter_mut()) {
            let read = match Compiled::<M>::LOOKUP.column(vr) {
                Some((column, i)) => columns.get(column).and_then(|c| c.get(i)).copied(),
                None => match place_of::<M>(vr) {
                    Some(Place::Model(slot)) => {
                        let (column, i) = Values::column(slot);
                        columns[column].get(i).copied()
                    }
                    Some(place @ Place::RuntimeReal(_)) => Some(self.real(place)),
                    _ => None,
                },
            };
            match read {
                Some(read) => *value = read,
                None => return Err(self.refusal(self.real_variable("fmi2GetReal", vr))),
            }
        }
        if out.iter().all(|v| v.is_finite()) {
            return Ok(Status::Ok);
        }
        self.discard_non_finite("fmi2GetReal", "", vrs, out)
    }

    /// The error of a check that found what a fast path refused (a fast path and its
    /// check agree: `variables::tests`).
    fn refusal<T>(&self, checked: FmiResult<T>) -> FmiError {
        checked.err().unwrap_or_else(|| {
            FmiError::error(format!(
                "internal error: {} refused a call its checks accept",
                M::DECLARATION.name
            ))
        })
    }

    /// `fmi2Discard` naming the first value of `out` (read for `vrs`) that is not finite:
    /// no read returns fmi2OK with one (states a host set in Model Exchange can overflow a
    /// derivative or an output, and values before initialization need not be defined).
    pub(crate) fn discard_non_finite(
        &self,
        function: &str,
        what: &str,
        vrs: &[u32],
        out: &[f64],
    ) -> FmiResult {
        if out.iter().all(|v| v.is_finite()) {
            return Ok(Status::Ok);
        }
        let Some((&vr, &value)) = vrs.iter().zip(out).find(|(_, v)| !v.is_finite()) else {
            return Ok(Status::Ok);
        };
        Err(FmiError::discard(format!(
            "{function}: {what}{} = {value} is not finite at t = {} in state {}; \
             the values read are not usable",
            self.label(vr),
            self.time,
            self.standard.state_name(self.state)
        )))
    }

    /// How a log line names the scalar `vr`: `Ixx (value reference 3)`; on an FMI 3.0
    /// instance an array's element as FMI 3.0 declares it, by the array's name, the element's
    /// indices and the array's value reference: `J_diagonal[1] (value reference 3)`,
    /// `R[2,1] (value reference 70)`.
    pub(crate) fn label(&self, vr: u32) -> String {
        let decl = &M::DECLARATION;
        if self.standard == Standard::Fmi3 {
            if let Some((array, k)) = crate::arrays::element_of(decl, vr) {
                let name = crate::arrays::element_name(&array, k);
                return format!("{name} (value reference {})", array.value_reference);
            }
        }
        match place_of::<M>(vr) {
            Some(place) => format!("{} (value reference {vr})", Variable::of(decl, place).name),
            None => format!("value reference {vr}"),
        }
    }

    /// The variable `vr`, refused unless it is an Enumeration (Integer) variable of this FMU.
    fn enumeration_variable(&self, function: &str, vr: u32) -> FmiResult<Variable<'static>> {
        let decl = &M::DECLARATION;
        if let Ok(place) = self.place(function, vr) {
            if runtime_enumeration(place).is_some() {
                return Ok(Variable::of(decl, place));
            }
        }
        let integers: Vec<String> = Variable::all(decl)
            .filter(|v| !v.is_real())
            .map(|v| {
                format!(
                    "the Enumeration {} (value reference {})",
                    v.name, v.value_reference
                )
            })
            .collect();
        Err(FmiError::error(format!(
            "{function}: value reference {vr} is not an Integer variable of {}; its Integer variables \
             are {}",
            decl.name,
            integers.join(", ")
        )))
    }

    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> FmiResult {
        for &vr in vrs {
            self.enumeration_variable("fmi2GetInteger", vr)?;
        }
        for (&vr, value) in vrs.iter().zip(out.iter_mut()) {
            let place = self.enumeration_variable("fmi2GetInteger", vr)?.place;
            *value = runtime_enumeration(place).map_or(0, |e| (e.get)(&self.solver));
        }
        Ok(Status::Ok)
    }

    /// Sets every value or none, like [`Instance::set_real`].
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> FmiResult {
        for (&vr, &value) in vrs.iter().zip(values) {
            let variable = self.enumeration_variable("fmi2SetInteger", vr)?;
            variable
                .settable(self.state, self.interface)
                .and_then(|()| variable.check_enumeration(value))
                .map_err(|why| {
                    FmiError::error(format!(
                        "fmi2SetInteger: {} (value reference {vr}) {why}",
                        variable.name
                    ))
                })?;
        }
        for (&vr, &value) in vrs.iter().zip(values) {
            let place = self.enumeration_variable("fmi2SetInteger", vr)?.place;
            if let Some(runtime) = runtime_enumeration(place) {
                if (runtime.get)(&self.solver) != value {
                    (runtime.set)(&mut self.solver, value);
                    self.integrator.restart();
                }
            }
        }
        Ok(Status::Ok)
    }

    /// fmi2SetReal's fast path, the common case of a host's loop: inputs (in the lookup
    /// table) whose values obey their rules, in a state in which inputs may be set (the
    /// caller checked: [`FastPath::WriteInputs`]). The same all-or-nothing check and the same
    /// writes as [`Instance::set_real`] (a value set to what it already is changes nothing),
    /// with no floating-point arithmetic; `false`, with nothing written, for anything else:
    /// `set_real` then answers.
    #[inline(always)]
    pub fn write_inputs(&mut self, vrs: &[u32], values: &[f64]) -> bool {
        self.write_input_values(vrs.iter().copied().zip(values.iter().copied()), false)
    }

    /// fmi3SetFloat64's fast path: [`Instance::write_inputs`] for FMI 3.0's value references,
    /// where an array's stands for its elements ([`crate::arrays`]), `values` exactly as many
    /// as they have; `false`, with nothing written, for anything else (then
    /// [`Instance::set_real`] through the full call answers, which also refuses another
    /// element of an array, a wrong count and `time`).
    #[inline(always)]
    pub fn write_elements(&mut self, vrs: &[u32], values: &[f64]) -> bool {
        // Scalars (the models' inputs), one value each, as FMI 2.0's; else an array's elements.
        let scalars = vrs.iter().copied().zip(values.iter().copied());
        (vrs.len() == values.len() && self.write_input_values(scalars, true))
            || self.write_array_elements(vrs, values)
    }

    /// [`Instance::write_elements`] with an array among `vrs` (out of line: the models'
    /// inputs are scalars).
    #[inline(never)]
    fn write_array_elements(&mut self, vrs: &[u32], values: &[f64]) -> bool {
        let lookup = Compiled::<M>::LOOKUP;
        let mut count = 0;
        for &vr in vrs {
            let Some(elements) = lookup.fmi3_elements(vr) else {
                return false;
            };
            count += elements;
        }
        let elements = |vr: u32| vr..vr + lookup.fmi3_elements(vr).unwrap_or(0) as u32;
        let scalars = vrs.iter().flat_map(|&vr| elements(vr));
        count == values.len() && self.write_input_values(scalars.zip(values.iter().copied()), false)
    }

    /// The fast setters' writes: every value reference an input (with `scalars`, an FMI 3.0
    /// variable of one element) and every value within its rule, then all written (a value
    /// set to what it already is changes nothing); else `false` and nothing written.
    #[inline(always)]
    fn write_input_values(
        &mut self,
        pairs: impl Iterator<Item = (u32, f64)> + Clone,
        scalars: bool,
    ) -> bool {
        let lookup = Compiled::<M>::LOOKUP;
        let inputs = M::DECLARATION.inputs;
        let n = self.values.inputs.len();
        for (vr, value) in pairs.clone() {
            let Some((Column::Input, i)) = lookup.entry(vr) else {
                return false;
            };
            let accepted = i < n
                && (!scalars || lookup.fmi3_elements(vr) == Some(1))
                && inputs
                    .get(i)
                    .is_some_and(|u| u.rule.accepts_bits(value.to_bits()));
            if !accepted {
                return false;
            }
        }
        let mut changed = false;
        for (vr, value) in pairs {
            let Some((_, i)) = lookup.entry(vr) else {
                continue;
            };
            if let Some(slot) = self.values.inputs.get_mut(i) {
                changed |= slot.to_bits() != value.to_bits();
                *slot = value;
            }
        }
        if changed {
            self.computed = Computed::Stale;
            self.integrator.restart();
        }
        true
    }

    /// Sets every value or none: all are checked before the first is written.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> FmiResult {
        let decl = &M::DECLARATION;
        for (&vr, &value) in vrs.iter().zip(values) {
            let accepted = place_of::<M>(vr)
                .and_then(|place| setter_rule(decl, place, self.state))
                .is_some_and(|rule| rule.check(value).is_ok());
            if !accepted {
                return Err(self.refusal(self.check_set_real(vr, value)));
            }
        }
        // A value set to what it already is (bitwise) changes nothing: the integration goes on.
        let mut changed = false;
        for (&vr, &value) in vrs.iter().zip(values) {
            let direct = Compiled::<M>::LOOKUP.column(vr).and_then(|(column, i)| {
                self.values
                    .columns_mut()
                    .into_iter()
                    .nth(column)?
                    .get_mut(i)
            });
            match direct {
                Some(slot) => {
                    if slot.to_bits() != value.to_bits() {
                        *slot = value;
                        changed = true;
                    }
                }
                None => {
                    if let Some(place) = place_of::<M>(vr) {
                        if self.real(place).to_bits() != value.to_bits() {
                            self.set_real_value(place, value);
                            changed = true;
                        }
                    }
                }
            }
        }
        if changed {
            self.computed = Computed::Stale;
            self.integrator.restart();
        }
        Ok(Status::Ok)
    }

    /// Why fmi2SetReal refuses `value` for `vr` (`Ok` when it does not): the variable's
    /// checks, for the one log line.
    fn check_set_real(&self, vr: u32, value: f64) -> FmiResult<()> {
        let variable = self.real_variable("fmi2SetReal", vr)?;
        variable
            .settable(self.state, self.interface)
            .and_then(|()| variable.check_real(value))
            .map_err(|why| FmiError::error(format!("fmi2SetReal: {} {why}", self.label(vr))))
    }

    /// Integrates from `point` to `point + h`.
    ///
    /// The integrator's times are offsets from the experiment's start, so that a run from an
    /// epoch-like start time takes the steps of a run from 0. With the inputs constant, its
    /// steps may end past `point + h` (never past a defined stop time) and the point is
    /// answered from the step's polynomial; inputs that follow the polynomials of
    /// fmi2SetRealInputDerivatives, or a second step in a row that starts afresh (values were
    /// set, a closed loop), land on `point + h`.
    pub fn do_step(&mut self, point: f64, h: f64) -> FmiResult {
        let ExperimentSetup {
            start_time,
            stop_time,
            ..
        } = self.experiment;
        let (started, before) = (self.time, self.integrator.before_step());
        let end = time::check_step(started, start_time, stop_time, point, h)?;
        let (settings, rtol) = (self.solver, self.relative_tolerance());
        let (now, target) = (self.time - start_time, end - start_time);
        let constant_inputs = self.input_polynomials.is_constant();
        let lands = self.integrator.lands();
        let limit = if constant_inputs && !lands {
            stop_time.map_or(f64::INFINITY, |stop| (stop - start_time).max(target))
        } else {
            target
        };
        let Values {
            parameters,
            inputs,
            states,
            ..
        } = &mut self.values;
        let n = StatesOf::<M>::of(states.len());
        self.step_start[..n].copy_from_slice(&states[..n]);
        let polynomials = &mut self.input_polynomials;
        polynomials.begin_step(inputs);
        // The inputs follow the polynomials of fmi2SetRealInputDerivatives (constant without).
        let mut rhs = |s: f64, x: &[f64], dx: &mut [f64]| {
            let u = if constant_inputs {
                &inputs[..]
            } else {
                polynomials.evaluate(inputs, s - now)
            };
            M::slice_derivatives(parameters, u, x, dx)
        };
        let result = self.integrator.advance::<StatesOf<M>>(
            settings,
            rtol,
            &mut rhs,
            states,
            now,
            (target, limit),
        );
        // The inputs' polynomials move on to the point reached (the same `s - now` as the
        // right-hand side saw there, so the derivative the integrator holds stays valid).
        let reached = result.map_or_else(|failure| failure.time(), |()| target);
        if !constant_inputs {
            self.input_polynomials
                .advance(&mut self.values.inputs, reached - now);
        }
        // The outputs at the point reached, which hosts read next, and the derivatives when
        // the integrator knows them there (else when they are read): finite states can still
        // overflow an output (the energy of a huge velocity), and a point with a non-finite
        // value is not kept, so that fmi2GetReal never returns one.
        let v = &mut self.values;
        M::slice_outputs(&v.parameters, &v.inputs, &v.states, &mut v.outputs);
        // The states and outputs are finite (the outputs tested below, and the states where a
        // held step's polynomial answered them; at the integrator's point they are finite by
        // its invariant: a point where one is not is not kept) and so are the knowns
        // ([`Computed::Finite`]), but for inputs that follow polynomials.
        let finite = constant_inputs || all_finite(&v.inputs);
        self.computed = match self.integrator.derivative_at(reached) {
            Some(derivative) => {
                v.derivatives.copy_from_slice(derivative);
                match finite && all_finite(&v.derivatives) {
                    true => Computed::Finite,
                    false => Computed::All,
                }
            }
            None if finite => Computed::OutputsFinite,
            None => Computed::Outputs,
        };
        let discarded = self.standard.after_discarded_step();
        // FMI 3.0's instance goes back to its own time, which `point` may be off by rounding.
        let back_to = if discarded.back_to_start {
            started
        } else {
            point
        };
        let outputs = M::DECLARATION.outputs.len();
        // States at the integrator's point are finite; answered from a polynomial, they are
        // checked (a sum of finite coefficients may overflow).
        let states_finite = self.integrator.is_at(reached) || all_finite(&v.states[..n]);
        if !(states_finite && all_finite(&v.outputs[..outputs])) {
            let bad = self.first_non_finite().unwrap_or_default();
            self.back_to_step_start(back_to, before, discarded.state);
            let reached = start_time + reached;
            return Err(FmiError::discard(format!(
                "fmi2DoStep: step from t = {point} by h = {h} with solver {}: {bad} is not finite at t = {reached}; \
                 the instance keeps the state at t = {} (fmi2LastSuccessfulTime)",
                settings.method.name(),
                self.time,
            )));
        }
        match result {
            Ok(()) => {
                self.time = end;
                Ok(Status::Ok)
            }
            Err(failure) => {
                let kept = if discarded.back_to_start {
                    self.back_to_step_start(back_to, before, discarded.state);
                    "is back at its state before the call"
                } else {
                    // Where the last accepted step ended, never before the point the step
                    // started at (offsets rounded back to times).
                    self.time = (start_time + failure.time()).max(point);
                    self.state = discarded.state;
                    self.integrator.restart();
                    "keeps the last accepted state"
                };
                Err(FmiError::discard(format!(
                    "fmi2DoStep: step from t = {point} by h = {h} failed with solver {}: {}; \
                     the instance {kept}, at t = {} (fmi2LastSuccessfulTime)",
                    settings.method.name(),
                    failure.shifted(start_time),
                    self.time
                )))
            }
        }
    }

    /// Undoes a step that failed: states and inputs as where it started, the time `time`
    /// (the step's), the integrator as `before` it (a failed step shrinks its step sizes to
    /// nothing); its next step starts afresh there, as after a changed input.
    fn back_to_step_start(&mut self, time: f64, before: BeforeStep, state: InstanceState) {
        self.values.states.copy_from_slice(&self.step_start);
        self.input_polynomials.undo_step(&mut self.values.inputs);
        self.integrator.undo_step(before);
        self.computed = Computed::Stale;
        self.time = time;
        self.state = state;
    }
}

#[cfg(test)]
mod tests;
