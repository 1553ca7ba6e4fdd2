//! What FMI 2.0 makes of each variable, in one place: for every variable of an FMU, the model's
//! own (from its [`ModelDeclaration`]) and the runtime's (`solver`, `fixed_step`, declared in
//! [`crate::solver::settings`] with the same types), [`Variable`] answers its XML attributes
//! (causality, variability, initial, start, type), whether a setter may write it in a
//! call-sequence state, whether it is a known or an unknown in each [`Phase`] (directional
//! derivatives, ModelStructure), and how the documentation names its role. The instance, the
//! XML writer and the documentation ask it; none of them has a case of its own for a kind of
//! variable.
//!
//! ModelVariables order: parameters, inputs, states, state derivatives, outputs, then the
//! runtime's enumerations and reals.

use std::fmt;

use crate::call_sequence::{InstanceState, Interface};
use crate::declaration::{
    Enumeration, EnumerationType, Initial, ModelDeclaration, Real, Rule, Slot, Unit,
};
use crate::solver::settings::{
    RuntimeEnumeration, RuntimeReal, FIRST_RESERVED_VALUE_REFERENCE, RUNTIME_ENUMERATIONS,
    RUNTIME_REALS,
};
use crate::units::same_name;

/// Where a variable's value lives: in the model's values, or among the runtime's parameters
/// (an index into [`RUNTIME_ENUMERATIONS`] or [`RUNTIME_REALS`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Place {
    Model(Slot),
    RuntimeEnumeration(usize),
    RuntimeReal(usize),
}

/// FMI's `causality`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    Input,
    Output,
    Local,
}

impl Causality {
    pub fn name(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
        }
    }
}

/// FMI's `variability` (the two this runtime has).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Fixed,
    Continuous,
}

impl Variability {
    pub fn name(self) -> &'static str {
        match self {
            Variability::Fixed => "fixed",
            Variability::Continuous => "continuous",
        }
    }
}

/// FMI's `initial` attribute (inputs have none).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InitialKind {
    Exact,
    Calculated,
}

impl InitialKind {
    pub fn name(self) -> &'static str {
        match self {
            InitialKind::Exact => "exact",
            InitialKind::Calculated => "calculated",
        }
    }
}

/// A start value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Start {
    Real(f64),
    Enumeration(i32),
}

/// The type element of a `<ScalarVariable>`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Type {
    Real {
        unit: Unit,
        /// A state's typical magnitude.
        nominal: Option<f64>,
        /// A state derivative: the ModelVariables index (1-based) of its state.
        derivative_of: Option<usize>,
    },
    Enumeration(&'static EnumerationType),
}

/// When a variable is read or differentiated: before initialization ends (the exact states
/// and outputs are knowns the host sets) or after.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    Initialization,
    Running,
}

impl Phase {
    pub fn of(state: InstanceState) -> Phase {
        match state {
            InstanceState::Instantiated | InstanceState::InitializationMode => {
                Phase::Initialization
            }
            _ => Phase::Running,
        }
    }
}

/// A variable's name: its own, or `der(state)`; written without allocating.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Name<'a> {
    Plain(&'a str),
    Derivative(&'a str),
}

impl fmt::Display for Name<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Name::Plain(name) => f.write_str(name),
            Name::Derivative(state) => write!(f, "der({state})"),
        }
    }
}

/// A variable's description: its own, or that of a state derivative.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Description<'a> {
    Plain(&'a str),
    DerivativeOf(&'a str),
}

impl Description<'_> {
    pub fn is_empty(&self) -> bool {
        matches!(self, Description::Plain(""))
    }
}

impl fmt::Display for Description<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Description::Plain(text) => f.write_str(text),
            Description::DerivativeOf(state) => write!(f, "Time derivative of {state}"),
        }
    }
}

/// Whether a model variable is a known of directional derivatives and of the ModelStructure:
/// while the FMU runs parameters, inputs and states; before initialization ends parameters,
/// inputs and the states and outputs whose values the host sets (`exact`).
pub fn is_known(slot: Slot, exact: bool, phase: Phase) -> bool {
    let initializing = phase == Phase::Initialization;
    match slot {
        Slot::Parameter(_) | Slot::Input(_) => true,
        Slot::State(_) => exact || !initializing,
        Slot::Output(_) => exact && initializing,
        Slot::Derivative(_) => false,
    }
}

/// The value reference and place of every variable of the FMU of `decl`, in ModelVariables
/// order (what an instance looks value references up in, without building each [`Variable`]).
pub fn places(decl: &ModelDeclaration) -> impl Iterator<Item = (u32, Place)> + '_ {
    let enumerations = RUNTIME_ENUMERATIONS.iter().enumerate();
    let reals = RUNTIME_REALS.iter().enumerate();
    decl.slots()
        .map(|(vr, slot)| (vr, Place::Model(slot)))
        .chain(
            enumerations.map(|(i, e)| (e.declared.value_reference, Place::RuntimeEnumeration(i))),
        )
        .chain(reals.map(|(i, r)| (r.declared.value_reference, Place::RuntimeReal(i))))
}

/// One variable of an FMU and everything FMI says about it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Variable<'a> {
    pub place: Place,
    pub name: Name<'a>,
    pub value_reference: u32,
    pub description: Description<'a>,
    /// The 1-based ModelVariables index.
    pub index: usize,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<InitialKind>,
    pub start: Option<Start>,
    pub kind: Type,
    /// What a host may set (Real variables; an Enumeration's rule is its items).
    pub rule: Rule,
}

fn real_parameter(place: Place, index: usize, p: &Real) -> Variable<'_> {
    Variable {
        place,
        name: Name::Plain(p.name),
        value_reference: p.value_reference,
        description: Description::Plain(p.description),
        index,
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        initial: Some(InitialKind::Exact),
        start: Some(Start::Real(p.start)),
        kind: Type::Real {
            unit: p.unit,
            nominal: None,
            derivative_of: None,
        },
        rule: p.rule,
    }
}

fn enumeration_parameter(place: Place, index: usize, e: &Enumeration) -> Variable<'_> {
    Variable {
        place,
        name: Name::Plain(e.name),
        value_reference: e.value_reference,
        description: Description::Plain(e.description),
        index,
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        initial: Some(InitialKind::Exact),
        start: Some(Start::Enumeration(e.start)),
        kind: Type::Enumeration(e.declared_type),
        rule: Rule::Finite,
    }
}

fn initial_of(initial: Initial) -> (InitialKind, Option<Start>) {
    match initial {
        Initial::Exact(start) => (InitialKind::Exact, Some(Start::Real(start))),
        Initial::Calculated => (InitialKind::Calculated, None),
    }
}

impl<'a> Variable<'a> {
    /// The variable at `place` of the FMU of `decl`.
    pub fn of(decl: &'a ModelDeclaration, place: Place) -> Variable<'a> {
        let (np, nu, nx, ny) = (
            decl.parameters.len(),
            decl.inputs.len(),
            decl.states.len(),
            decl.outputs.len(),
        );
        let model_variables = np + nu + 2 * nx + ny;
        let slot = match place {
            Place::Model(slot) => slot,
            Place::RuntimeEnumeration(i) => {
                return enumeration_parameter(
                    place,
                    model_variables + 1 + i,
                    RUNTIME_ENUMERATIONS[i].declared,
                )
            }
            Place::RuntimeReal(i) => {
                return real_parameter(
                    place,
                    model_variables + RUNTIME_ENUMERATIONS.len() + 1 + i,
                    RUNTIME_REALS[i].declared,
                )
            }
        };
        let index = decl.index_of(slot);
        let real = |unit: Unit| Type::Real {
            unit,
            nominal: None,
            derivative_of: None,
        };
        match slot {
            Slot::Parameter(i) => real_parameter(place, index, &decl.parameters[i]),
            Slot::Input(i) => {
                let u = &decl.inputs[i];
                Variable {
                    place,
                    name: Name::Plain(u.name),
                    value_reference: u.value_reference,
                    description: Description::Plain(u.description),
                    index,
                    causality: Causality::Input,
                    variability: Variability::Continuous,
                    initial: None,
                    start: Some(Start::Real(u.start)),
                    kind: real(u.unit),
                    rule: u.rule,
                }
            }
            Slot::State(i) => {
                let s = &decl.states[i];
                let (initial, start) = initial_of(s.initial);
                // An exact state is the output a host sets the initial condition through; a
                // calculated one is internal.
                let causality = match initial {
                    InitialKind::Exact => Causality::Output,
                    InitialKind::Calculated => Causality::Local,
                };
                Variable {
                    place,
                    name: Name::Plain(s.name),
                    value_reference: s.value_reference,
                    description: Description::Plain(s.description),
                    index,
                    causality,
                    variability: Variability::Continuous,
                    initial: Some(initial),
                    start,
                    kind: Type::Real {
                        unit: s.unit,
                        nominal: Some(s.nominal),
                        derivative_of: None,
                    },
                    rule: Rule::Finite,
                }
            }
            Slot::Derivative(i) => {
                let s = &decl.states[i];
                Variable {
                    place,
                    name: Name::Derivative(s.name),
                    value_reference: s.derivative_value_reference,
                    description: Description::DerivativeOf(s.name),
                    index,
                    causality: Causality::Local,
                    variability: Variability::Continuous,
                    initial: Some(InitialKind::Calculated),
                    start: None,
                    kind: Type::Real {
                        unit: s.derivative_unit(),
                        nominal: None,
                        derivative_of: Some(decl.index_of(Slot::State(i))),
                    },
                    rule: Rule::Finite,
                }
            }
            Slot::Output(i) => {
                let o = &decl.outputs[i];
                let (initial, start) = initial_of(o.initial);
                Variable {
                    place,
                    name: Name::Plain(o.name),
                    value_reference: o.value_reference,
                    description: Description::Plain(o.description),
                    index,
                    causality: Causality::Output,
                    variability: Variability::Continuous,
                    initial: Some(initial),
                    start,
                    kind: real(o.unit),
                    rule: Rule::Finite,
                }
            }
        }
    }

    /// Every variable of the FMU of `decl`, in ModelVariables order.
    pub fn all(decl: &'a ModelDeclaration) -> impl Iterator<Item = Variable<'a>> + 'a {
        places(decl).map(move |(_, place)| Variable::of(decl, place))
    }

    /// The model's slot, for a variable of the equations.
    pub fn slot(&self) -> Option<Slot> {
        match self.place {
            Place::Model(slot) => Some(slot),
            _ => None,
        }
    }

    /// A parameter of the runtime rather than of the model's equations.
    pub fn is_runtime(&self) -> bool {
        self.slot().is_none()
    }

    pub fn is_real(&self) -> bool {
        matches!(self.kind, Type::Real { .. })
    }

    pub fn unit(&self) -> Option<Unit> {
        match self.kind {
            Type::Real { unit, .. } => Some(unit),
            Type::Enumeration(_) => None,
        }
    }

    /// Whether the host sets the value (until initialization ends, for states and outputs):
    /// parameters, inputs, and states and outputs with `initial="exact"`.
    pub fn is_exact(&self) -> bool {
        self.causality == Causality::Input || self.initial == Some(InitialKind::Exact)
    }

    /// `Ok` when fmi2SetReal or fmi2SetInteger may write the variable in `state`, else why
    /// not (to follow the variable's name in a log line). FMI 2.0.4 §3.2.3 and §4.2.4: inputs
    /// in every state but the terminal ones, fixed parameters and exact states and outputs
    /// until initialization ends, calculated variables never.
    pub fn settable(&self, state: InstanceState, interface: Interface) -> Result<(), String> {
        if !self.is_exact() {
            return Err("is calculated by the FMU and cannot be set".to_string());
        }
        if may_set(self.causality, state) {
            return Ok(());
        }
        let what = match (self.causality, self.slot()) {
            (Causality::Parameter, _) => "a fixed parameter",
            (_, Some(Slot::State(_))) if interface == Interface::ModelExchange => {
                "a state with initial=\"exact\" (in continuous-time mode, fmi2SetContinuousStates sets it)"
            }
            (_, Some(Slot::State(_))) => "a state with initial=\"exact\"",
            _ => "an output with initial=\"exact\"",
        };
        Err(format!(
            "is {what}; it can be set before initialization ends, not in state {}",
            state.name()
        ))
    }

    /// `Ok` when `value` obeys the variable's rule, else why not.
    pub fn check_real(&self, value: f64) -> Result<(), String> {
        self.rule.check_value(value)
    }

    /// `Ok` when `value` is an item of the variable's Enumeration type, else why not.
    pub fn check_enumeration(&self, value: i32) -> Result<(), String> {
        match self.kind {
            Type::Enumeration(declared) => declared.check_value(value),
            Type::Real { .. } => Err("is not an Enumeration".to_string()),
        }
    }

    /// A known of directional derivatives and of the ModelStructure in `phase`
    /// ([`is_known`]); the runtime's parameters are no variables of the equations.
    pub fn is_known(&self, phase: Phase) -> bool {
        self.slot()
            .is_some_and(|slot| is_known(slot, self.is_exact(), phase))
    }

    /// A known the ModelStructure lists dependencies on: while the FMU runs (`Outputs`,
    /// `Derivatives`) the inputs and states, the variables that change in time; at
    /// initialization (`InitialUnknowns`) every known of [`Variable::is_known`].
    pub fn is_structure_known(&self, phase: Phase) -> bool {
        match phase {
            Phase::Running => matches!(self.slot(), Some(Slot::Input(_) | Slot::State(_))),
            Phase::Initialization => self.is_known(phase),
        }
    }

    /// An unknown of directional derivatives: a state derivative, an output or a state.
    pub fn is_unknown(&self) -> bool {
        matches!(
            self.slot(),
            Some(Slot::Derivative(_) | Slot::Output(_) | Slot::State(_))
        )
    }

    /// An output: a calculated output or a state exposed as one (`initial="exact"`).
    pub fn is_output(&self) -> bool {
        self.causality == Causality::Output
    }

    /// The variable's role as the documentation's variable table names it.
    pub fn documented_role(&self) -> String {
        let runtime = if self.is_runtime() { ", runtime" } else { "" };
        match (self.slot(), self.kind) {
            (None, Type::Enumeration(_)) => format!("parameter (Enumeration{runtime})"),
            (None, _) => "parameter (runtime)".to_string(),
            (Some(Slot::State(_)), _) => match self.initial {
                Some(InitialKind::Exact) => "output (state, initial exact)".to_string(),
                _ => "local (state, calculated at initialization)".to_string(),
            },
            (Some(Slot::Output(_)), _) => match self.initial {
                Some(InitialKind::Exact) => "output (initial exact)".to_string(),
                _ => "output (calculated)".to_string(),
            },
            _ => self.causality.name().to_string(),
        }
    }
}

/// Whether a setter may write a variable the host sets (`exact`) of `causality` in `state`:
/// inputs in every state but the terminal ones, everything else until initialization ends.
pub(crate) fn may_set(causality: Causality, state: InstanceState) -> bool {
    use InstanceState::*;
    match causality {
        Causality::Input => matches!(
            state,
            Instantiated | InitializationMode | StepComplete | EventMode | ContinuousTimeMode
        ),
        _ => Phase::of(state) == Phase::Initialization,
    }
}

/// What fmi2SetReal checks a value for the Real variable at `place` against: its rule, or
/// `None` when no setter may write it in `state` ([`Variable::settable`] then says why). The
/// same answer as [`Variable::settable`] and [`Variable::check_real`], without building the
/// [`Variable`]: this is the setter's fast path.
pub fn setter_rule(decl: &ModelDeclaration, place: Place, state: InstanceState) -> Option<Rule> {
    let (causality, exact, rule) = match place {
        Place::Model(Slot::Parameter(i)) => (Causality::Parameter, true, decl.parameters[i].rule),
        Place::Model(Slot::Input(i)) => (Causality::Input, true, decl.inputs[i].rule),
        Place::Model(Slot::State(i)) => (
            Causality::Output,
            decl.states[i].initial.is_exact(),
            Rule::Finite,
        ),
        Place::Model(Slot::Output(i)) => (
            Causality::Output,
            decl.outputs[i].initial.is_exact(),
            Rule::Finite,
        ),
        Place::RuntimeReal(i) => (Causality::Parameter, true, RUNTIME_REALS[i].declared.rule),
        Place::Model(Slot::Derivative(_)) | Place::RuntimeEnumeration(_) => return None,
    };
    (exact && may_set(causality, state)).then_some(rule)
}

/// The model value references a [`Lookup`] finds by indexing; a model's value references at
/// or above this are found by a search of its declaration.
const DIRECT: usize = 256;

/// Where each value reference of a model lives, computed when the library is compiled
/// (`const fn`): no table is built or sorted when an instance is created, and a value
/// reference below [`DIRECT`] is found by one index. 1 KiB per model.
pub struct Lookup {
    /// By value reference: the column and index of its slot, or [`NONE`].
    direct: [Entry; DIRECT],
}

/// The five kinds of [`Slot`], numbered as an instance's value arrays are.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Column {
    Parameter,
    Input,
    State,
    Derivative,
    Output,
}

/// One value reference of a [`Lookup`].
#[derive(Clone, Copy)]
struct Entry {
    index: u16,
    column: Column,
    /// How many scalars the value reference stands for in FMI 3.0 ([`crate::arrays`]): 1,
    /// the length of the array it is the first element of, or 0 for another element of an
    /// array (and an array of more than 255 elements), which FMI 3.0's fast path leaves to
    /// the full call.
    fmi3_elements: u8,
}

/// The index of a value reference that is no model variable: past the end of every column
/// (a read of it fails the bounds check every read makes anyway).
pub const NO_INDEX: usize = u16::MAX as usize;

/// The entry of a value reference that is no model variable.
const NONE: Entry = Entry {
    index: NO_INDEX as u16,
    column: Column::Parameter,
    fmi3_elements: 1,
};

const fn put(direct: &mut [Entry; DIRECT], vr: u32, column: Column, index: usize) {
    assert!(
        index < 4096,
        "a model with 4096 or more variables of one kind"
    );
    if (vr as usize) < DIRECT {
        direct[vr as usize].index = index as u16;
        direct[vr as usize].column = column;
    }
}

/// The value reference of the scalar `name` of `decl` (an array's first element), if any.
const fn value_reference_of(decl: &ModelDeclaration, name: &str) -> Option<u32> {
    // A const fn has no iterators: one loop per list, each list's variables a `name` and a
    // `value_reference`.
    macro_rules! find_in {
        ($list:expr) => {
            let mut i = 0;
            while i < $list.len() {
                if same_name($list[i].name, name) {
                    return Some($list[i].value_reference);
                }
                i += 1;
            }
        };
    }
    find_in!(decl.parameters);
    find_in!(decl.inputs);
    find_in!(decl.states);
    find_in!(decl.outputs);
    None
}

/// Marks the arrays of `decl` in `direct`: the first element's entry counts the array's
/// elements, the others' 0 (as [`crate::arrays::element_of`] places them).
const fn put_arrays(direct: &mut [Entry; DIRECT], decl: &ModelDeclaration) {
    let mut a = 0;
    while a < decl.arrays.len() {
        let len = decl.arrays[a].len();
        if let Some(first) = value_reference_of(decl, decl.arrays[a].first) {
            let mut k = 0;
            while k < len {
                let vr = first as usize + k;
                if vr < DIRECT {
                    direct[vr].fmi3_elements = match k {
                        0 if len <= u8::MAX as usize => len as u8,
                        _ => 0,
                    };
                }
                k += 1;
            }
        }
        a += 1;
    }
}

impl Lookup {
    /// The lookup of the model `decl` declares (its value references are unique:
    /// [`ModelDeclaration::check`]).
    pub const fn of(decl: &ModelDeclaration) -> Lookup {
        let mut direct = [NONE; DIRECT];
        let mut i = 0;
        while i < decl.parameters.len() {
            let vr = decl.parameters[i].value_reference;
            put(&mut direct, vr, Column::Parameter, i);
            i += 1;
        }
        i = 0;
        while i < decl.inputs.len() {
            put(
                &mut direct,
                decl.inputs[i].value_reference,
                Column::Input,
                i,
            );
            i += 1;
        }
        i = 0;
        while i < decl.states.len() {
            put(
                &mut direct,
                decl.states[i].value_reference,
                Column::State,
                i,
            );
            let derivative = decl.states[i].derivative_value_reference;
            put(&mut direct, derivative, Column::Derivative, i);
            i += 1;
        }
        i = 0;
        while i < decl.outputs.len() {
            put(
                &mut direct,
                decl.outputs[i].value_reference,
                Column::Output,
                i,
            );
            i += 1;
        }
        put_arrays(&mut direct, decl);
        Lookup { direct }
    }

    /// The column and index of the model variable `vr`, for a value reference below
    /// [`DIRECT`]; for any other value reference below it, [`NO_INDEX`] (which no column
    /// reaches: a read that checks its bounds needs no second check); `None` at or above it
    /// (then ask [`Lookup::place`]).
    #[inline(always)]
    pub fn entry(&self, vr: u32) -> Option<(Column, usize)> {
        let entry = self.direct.get(vr as usize)?;
        Some((entry.column, entry.index as usize))
    }

    /// How many scalars (from `vr` on) the FMI 3.0 value reference `vr` stands for, for a
    /// value reference below [`DIRECT`] that FMI 3.0's fast path may read: 1 for a scalar
    /// (or no variable: its read fails), an array's length for its first element; `None`
    /// for another element of an array and at or above [`DIRECT`].
    #[inline(always)]
    pub fn fmi3_elements(&self, vr: u32) -> Option<usize> {
        let entry = self.direct.get(vr as usize)?;
        (entry.fmi3_elements != 0).then_some(entry.fmi3_elements as usize)
    }

    /// The fast path of [`Lookup::place`] for a model variable with a value reference below
    /// [`DIRECT`]: its slot's kind, numbered as the kinds of `Slot` (parameter 0 to output 4),
    /// and its index; `None` for anything else (then ask [`Lookup::place`]).
    #[inline(always)]
    pub fn column(&self, vr: u32) -> Option<(usize, usize)> {
        let (column, index) = self.entry(vr)?;
        (index != NO_INDEX).then_some((column as usize, index))
    }

    /// Where the variable `vr` of the FMU of `decl` (the declaration this lookup was made
    /// of) lives, `None` when it has none.
    #[inline(always)]
    pub fn place(&self, decl: &ModelDeclaration, vr: u32) -> Option<Place> {
        if let Some((column, i)) = self.entry(vr) {
            if i == NO_INDEX {
                return None;
            }
            return Some(Place::Model(match column {
                Column::Parameter => Slot::Parameter(i),
                Column::Input => Slot::Input(i),
                Column::State => Slot::State(i),
                Column::Derivative => Slot::Derivative(i),
                Column::Output => Slot::Output(i),
            }));
        }
        if vr >= FIRST_RESERVED_VALUE_REFERENCE {
            if let Some(i) = RUNTIME_REALS
                .iter()
                .position(|r| r.declared.value_reference == vr)
            {
                return Some(Place::RuntimeReal(i));
            }
            if let Some(i) = RUNTIME_ENUMERATIONS
                .iter()
                .position(|e| e.declared.value_reference == vr)
            {
                return Some(Place::RuntimeEnumeration(i));
            }
            return None;
        }
        decl.slots()
            .find(|&(r, _)| r == vr)
            .map(|(_, slot)| Place::Model(slot))
    }
}

/// Which variables may stand where in a call, and what to call them when one may not.
pub struct Role {
    pub accepts: fn(&Variable, Phase) -> bool,
    pub name: &'static str,
}

/// The knowns of fmi2GetDirectionalDerivative.
pub const KNOWN: Role = Role {
    accepts: |v, phase| v.is_known(phase),
    name: "a known (a state, input or parameter; before initialization ends, a parameter, an \
           input, or a state or output with initial=\"exact\")",
};
/// The unknowns of fmi2GetDirectionalDerivative.
pub const UNKNOWN: Role = Role {
    accepts: |v, _| v.is_unknown(),
    name: "an unknown (a state derivative, an output or a state)",
};
/// What fmi2SetRealInputDerivatives sets.
pub const INPUT: Role = Role {
    accepts: |v, _| v.causality == Causality::Input,
    name: "an input",
};
/// What fmi2GetRealOutputDerivatives gets: the calculated outputs and the states exposed as
/// outputs (calculated states are local).
pub const OUTPUT: Role = Role {
    accepts: |v, _| v.is_output() && !v.is_runtime(),
    name: "an output",
};

/// The runtime's parameter at `place`, when it is one.
pub fn runtime_real(place: Place) -> Option<&'static RuntimeReal> {
    match place {
        Place::RuntimeReal(i) => RUNTIME_REALS.get(i),
        _ => None,
    }
}

/// The runtime's Enumeration parameter at `place`, when it is one.
pub fn runtime_enumeration(place: Place) -> Option<&'static RuntimeEnumeration> {
    match place {
        Place::RuntimeEnumeration(i) => RUNTIME_ENUMERATIONS.get(i),
        _ => None,
    }
}

impl ModelDeclaration {
    /// Declaration mistakes that would give hosts a broken interface: duplicate value
    /// references or names, start values that break their own rule, value references or
    /// names the runtime's parameters take. Checked by every model's unit tests and by the
    /// packager.
    pub fn check(&self) -> Result<(), String> {
        if let Some((_, slot)) = self.slots().find(|&(_, s)| self.name_of(s).is_empty()) {
            return Err(format!(
                "model {}: the variable at ModelVariables index {} has no name (declare it with \
                 fmu_core::declare_model!)",
                self.name,
                self.index_of(slot)
            ));
        }
        for v in Variable::all(self).filter(|v| !v.is_runtime()) {
            if v.value_reference >= FIRST_RESERVED_VALUE_REFERENCE {
                return Err(format!(
                    "value reference {} of {} is reserved for the runtime's solver parameters \
                     (a model's value references must be below {FIRST_RESERVED_VALUE_REFERENCE})",
                    v.value_reference, v.name
                ));
            }
            if Variable::all(self).any(|r| r.is_runtime() && r.name == v.name) {
                return Err(format!(
                    "variable name {} is reserved for the runtime's solver parameters",
                    v.name
                ));
            }
        }
        let mut refs: Vec<(u32, Slot)> = self.slots().collect();
        refs.sort_by_key(|(vr, _)| *vr);
        for pair in refs.windows(2) {
            if pair[0].0 == pair[1].0 {
                return Err(format!(
                    "model {}: value reference {} is used by both {} and {}",
                    self.name,
                    pair[0].0,
                    self.name_of(pair[0].1),
                    self.name_of(pair[1].1)
                ));
            }
        }
        let mut names: Vec<String> = self.slots().map(|(_, s)| self.name_of(s)).collect();
        names.sort();
        for pair in names.windows(2) {
            if pair[0] == pair[1] {
                return Err(format!("variable name {} is declared twice", pair[0]));
            }
        }
        for v in self.parameters.iter().chain(self.inputs) {
            v.rule
                .check(v.start)
                .map_err(|rule| format!("start value {} of {} {}", v.start, v.name, rule))?;
        }
        let tolerance = self.default_experiment.tolerance;
        if !(tolerance.is_finite() && tolerance > 0.0 && tolerance < 1.0) {
            return Err(format!(
                "DefaultExperiment tolerance {tolerance} must be in (0, 1): it is the integrator's \
                 relative tolerance when the host defines none"
            ));
        }
        for s in self.states {
            if !(s.start_value().is_finite() && s.nominal.is_finite() && s.nominal > 0.0) {
                return Err(format!(
                    "state {} needs a finite start and a finite, positive nominal",
                    s.name
                ));
            }
        }
        for o in self.outputs {
            if o.initial.start().is_some_and(|start| !start.is_finite()) {
                return Err(format!("output {} needs a finite start", o.name));
            }
        }
        crate::arrays::check(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Variables;
    use crate::solver::settings::{FIXED_STEP_VALUE_REFERENCE, SOLVER_VALUE_REFERENCE};
    use crate::test_model::Toy;
    use InstanceState::*;

    fn variables() -> Vec<Variable<'static>> {
        Variable::all(&Toy::DECLARATION).collect()
    }

    fn named(name: &str) -> Variable<'static> {
        variables()
            .into_iter()
            .find(|v| v.name.to_string() == name)
            .unwrap()
    }

    #[test]
    fn every_variable_has_its_index_and_the_runtime_parameters_come_last() {
        let all = variables();
        for (i, (v, (vr, place))) in all.iter().zip(places(&Toy::DECLARATION)).enumerate() {
            assert_eq!(v.index, i + 1, "{}", v.name);
            assert_eq!((v.value_reference, v.place), (vr, place));
        }
        let last: Vec<(String, u32)> = all[all.len() - 2..]
            .iter()
            .map(|v| (v.name.to_string(), v.value_reference))
            .collect();
        assert_eq!(
            last,
            [
                ("solver".to_string(), SOLVER_VALUE_REFERENCE),
                ("fixed_step".to_string(), FIXED_STEP_VALUE_REFERENCE)
            ]
        );
    }

    #[test]
    fn runtime_parameters_are_parameters_like_the_models_own() {
        let (a, fixed_step, solver) = (named("a"), named("fixed_step"), named("solver"));
        for v in [a, fixed_step, solver] {
            assert_eq!(v.causality, Causality::Parameter);
            assert_eq!(v.variability, Variability::Fixed);
            assert_eq!(v.initial, Some(InitialKind::Exact));
            assert!(v
                .settable(InitializationMode, Interface::CoSimulation)
                .is_ok());
            let why = v
                .settable(StepComplete, Interface::CoSimulation)
                .unwrap_err();
            assert!(why.contains("fixed parameter"), "{why}");
            assert!(why.contains("stepComplete"), "{why}");
        }
        assert!(a.is_known(Phase::Running));
        assert!(!fixed_step.is_known(Phase::Running) && !fixed_step.is_unknown());
        assert!(fixed_step.check_real(0.0).is_err());
        assert!(solver.check_enumeration(4).is_ok() && solver.check_enumeration(5).is_err());
    }

    #[test]
    fn inputs_are_settable_while_running_and_calculated_variables_never() {
        let u = named("u");
        assert_eq!(u.initial, None);
        for state in [StepComplete, EventMode, ContinuousTimeMode] {
            assert!(u.settable(state, Interface::CoSimulation).is_ok());
        }
        assert!(u.settable(Terminated, Interface::CoSimulation).is_err());
        let y1 = named("y1");
        let why = y1
            .settable(InitializationMode, Interface::CoSimulation)
            .unwrap_err();
        assert!(why.contains("calculated by the FMU"), "{why}");
        let der = named("der(x0)");
        assert_eq!(der.description.to_string(), "Time derivative of x0");
        assert!(!der.is_known(Phase::Initialization) && der.is_unknown());
    }

    #[test]
    fn exact_states_are_known_at_initialization_and_exact_outputs_only_then() {
        let x = named("x0");
        assert_eq!(x.causality, Causality::Output);
        assert!(x.is_known(Phase::Initialization) && x.is_known(Phase::Running));
        let why = x
            .settable(ContinuousTimeMode, Interface::ModelExchange)
            .unwrap_err();
        assert!(why.contains("fmi2SetContinuousStates"), "{why}");
        let (x1, y0) = (named("x1"), named("y0"));
        assert_eq!(x1.causality, Causality::Local);
        assert!(!x1.is_known(Phase::Initialization) && x1.is_known(Phase::Running));
        assert!(y0.is_known(Phase::Initialization) && !y0.is_known(Phase::Running));
        assert!(y0
            .settable(InitializationMode, Interface::CoSimulation)
            .is_ok());
        assert!(is_known(Slot::Output(0), true, Phase::Initialization));
        assert!(!is_known(Slot::Output(0), true, Phase::Running));
        assert!(!is_known(Slot::State(0), false, Phase::Initialization));
    }

    /// The compiled lookup finds every variable where `places` says it is, and nothing else.
    #[test]
    fn the_compiled_lookup_agrees_with_the_declaration() {
        for decl in [
            &Toy::DECLARATION,
            &crate::test_model::DrivenPendulum::DECLARATION,
        ] {
            let lookup = Lookup::of(decl);
            let all: Vec<(u32, Place)> = places(decl).collect();
            for &(vr, place) in &all {
                assert_eq!(lookup.place(decl, vr), Some(place), "{} vr {vr}", decl.name);
                let column = match place {
                    Place::Model(Slot::Parameter(i)) => Some((0, i)),
                    Place::Model(Slot::Input(i)) => Some((1, i)),
                    Place::Model(Slot::State(i)) => Some((2, i)),
                    Place::Model(Slot::Derivative(i)) => Some((3, i)),
                    Place::Model(Slot::Output(i)) => Some((4, i)),
                    _ => None,
                };
                assert_eq!(lookup.column(vr), column, "{} vr {vr}", decl.name);
            }
            let absent = (0..300u32)
                .chain([FIRST_RESERVED_VALUE_REFERENCE + 2, u32::MAX])
                .filter(|vr| all.iter().all(|(r, _)| r != vr));
            for vr in absent {
                assert_eq!(lookup.place(decl, vr), None, "{} vr {vr}", decl.name);
                assert_eq!(lookup.column(vr), None, "{} vr {vr}", decl.name);
            }
        }
    }

    /// The setter's fast path accepts exactly what the variable's checks accept, with the
    /// variable's rule, for every Real variable in every state.
    #[test]
    fn the_setter_rule_agrees_with_settable_and_check_real() {
        let decl = &Toy::DECLARATION;
        for v in variables().into_iter().filter(Variable::is_real) {
            for state in InstanceState::ALL {
                for interface in Interface::ALL {
                    let fast = setter_rule(decl, v.place, state);
                    let checked = v.settable(state, interface);
                    assert_eq!(fast.is_some(), checked.is_ok(), "{} in {state:?}", v.name);
                    if let Some(rule) = fast {
                        assert_eq!(rule, v.rule, "{}", v.name);
                    }
                }
            }
        }
        let solver = Variable::all(decl).find(|v| !v.is_real()).unwrap();
        assert_eq!(setter_rule(decl, solver.place, Instantiated), None);
    }
}
