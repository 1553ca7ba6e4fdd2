//! The declaration of a model: its variables, their units and value references, and what the
//! runtime and the modelDescription.xml writer both read. A model writes one
//! [`ModelDeclaration`] as a `const`; nothing else describes its interface. The runtime
//! declares its own parameters with the same types ([`crate::solver::settings`]); what FMI
//! makes of each variable is [`crate::variables`].

/// A unit in SI base units, as FMI's `<BaseUnit>` has it: the exponents of kg, m, s, A, K,
/// mol, cd and rad, and `value_in_base_units = factor * value + offset` (FMI 2.0 §2.2.2; a
/// factor other than 1 makes `km` or `bar`, an offset `degC`). Build one with [`Unit::new`]
/// and its exponent methods; [`crate::units`] has the common ones.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BaseUnit {
    pub kg: i8,
    pub m: i8,
    pub s: i8,
    pub a: i8,
    pub k: i8,
    pub mol: i8,
    pub cd: i8,
    pub rad: i8,
    pub factor: f64,
    pub offset: f64,
}

impl BaseUnit {
    /// Dimensionless, factor 1, offset 0: where every unit starts.
    pub const ONE: BaseUnit = BaseUnit {
        kg: 0,
        m: 0,
        s: 0,
        a: 0,
        k: 0,
        mol: 0,
        cd: 0,
        rad: 0,
        factor: 1.0,
        offset: 0.0,
    };

    /// The exponents in FMI's attribute order, with their attribute names.
    pub const fn exponents(&self) -> [(&'static str, i8); 8] {
        [
            ("kg", self.kg),
            ("m", self.m),
            ("s", self.s),
            ("A", self.a),
            ("K", self.k),
            ("mol", self.mol),
            ("cd", self.cd),
            ("rad", self.rad),
        ]
    }

    /// Whether two units measure the same quantity (equal exponents), whatever their factor
    /// and offset.
    pub const fn same_dimension(&self, other: &BaseUnit) -> bool {
        self.kg == other.kg
            && self.m == other.m
            && self.s == other.s
            && self.a == other.a
            && self.k == other.k
            && self.mol == other.mol
            && self.cd == other.cd
            && self.rad == other.rad
    }
}

/// A display unit: `value_in_display_unit = factor * value + offset` (FMI 2.0 §2.2.2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DisplayUnit {
    pub name: &'static str,
    pub factor: f64,
    pub offset: f64,
}

impl DisplayUnit {
    /// A display unit that scales: `deg` for `rad` is `DisplayUnit::new("deg", 180 / pi)`.
    pub const fn new(name: &'static str, factor: f64) -> DisplayUnit {
        DisplayUnit {
            name,
            factor,
            offset: 0.0,
        }
    }

    /// A display unit with an offset: `degC` for `K` is `DisplayUnit::with_offset("degC",
    /// 1.0, -273.15)`.
    pub const fn with_offset(name: &'static str, factor: f64, offset: f64) -> DisplayUnit {
        DisplayUnit {
            name,
            factor,
            offset,
        }
    }
}

/// A unit as declared in `<UnitDefinitions>`. Every part has a `const` builder, so a model
/// declares a unit of its own in one line:
///
/// ```
/// use fmu_core::declaration::{DisplayUnit, Unit};
/// use fmu_core::units::{KELVIN, SECOND, WATT};
///
/// // Thermal conductance, W/K, from the units it is made of.
/// const WATT_PER_KELVIN: Unit = WATT.per(KELVIN, "W/K");
/// // Or exponent by exponent: kg.m2/(s3.K).
/// assert_eq!(WATT_PER_KELVIN, Unit::new("W/K").kg(1).m(2).s(-3).kelvin(-1));
/// // A unit with a factor, and one with a display unit.
/// const MINUTE: Unit = Unit::new("min").s(1).factor(60.0);
/// const HERTZ: Unit = Unit::new("Hz").s(-1).display_units(&[DisplayUnit::new("rpm", 60.0)]);
/// assert_eq!(SECOND.per(MINUTE, "s/min").base.factor, 1.0 / 60.0);
/// # let _ = HERTZ;
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Unit {
    pub name: &'static str,
    pub base: BaseUnit,
    pub display_units: &'static [DisplayUnit],
}

impl Unit {
    /// A dimensionless unit named `name`; the methods below add exponents, a factor, an
    /// offset and display units.
    pub const fn new(name: &'static str) -> Unit {
        Unit {
            name,
            base: BaseUnit::ONE,
            display_units: &[],
        }
    }

    /// Exponent of kilogram.
    pub const fn kg(mut self, exponent: i8) -> Unit {
        self.base.kg = exponent;
        self
    }

    /// Exponent of metre.
    pub const fn m(mut self, exponent: i8) -> Unit {
        self.base.m = exponent;
        self
    }

    /// Exponent of second.
    pub const fn s(mut self, exponent: i8) -> Unit {
        self.base.s = exponent;
        self
    }

    /// Exponent of ampere.
    pub const fn ampere(mut self, exponent: i8) -> Unit {
        self.base.a = exponent;
        self
    }

    /// Exponent of kelvin.
    pub const fn kelvin(mut self, exponent: i8) -> Unit {
        self.base.k = exponent;
        self
    }

    /// Exponent of mole.
    pub const fn mol(mut self, exponent: i8) -> Unit {
        self.base.mol = exponent;
        self
    }

    /// Exponent of candela.
    pub const fn cd(mut self, exponent: i8) -> Unit {
        self.base.cd = exponent;
        self
    }

    /// Exponent of radian.
    pub const fn rad(mut self, exponent: i8) -> Unit {
        self.base.rad = exponent;
        self
    }

    /// `value_in_base_units = factor * value (+ offset)`: 1000 for `km`, 1e5 for `bar`.
    pub const fn factor(mut self, factor: f64) -> Unit {
        self.base.factor = factor;
        self
    }

    /// `value_in_base_units = factor * value + offset`: 273.15 for `degC`.
    pub const fn offset(mut self, offset: f64) -> Unit {
        self.base.offset = offset;
        self
    }

    /// The display units a host may offer; the first is each variable's `displayUnit`.
    pub const fn display_units(mut self, display_units: &'static [DisplayUnit]) -> Unit {
        self.display_units = display_units;
        self
    }

    /// The product of two units, named `name` (exponents add, factors multiply). A unit
    /// with an offset is refused at compile time: `degC.m` means nothing.
    pub const fn times(self, other: Unit, name: &'static str) -> Unit {
        self.combine(other, 1, name)
    }

    /// The quotient of two units, named `name` (`NEWTON.per(METRE, "N/m")`).
    pub const fn per(self, other: Unit, name: &'static str) -> Unit {
        self.combine(other, -1, name)
    }

    const fn combine(self, other: Unit, sign: i8, name: &'static str) -> Unit {
        assert!(
            self.base.offset == 0.0 && other.base.offset == 0.0,
            "a unit with an offset cannot be multiplied or divided"
        );
        let (a, b) = (self.base, other.base);
        let factor = if sign > 0 {
            a.factor * b.factor
        } else {
            a.factor / b.factor
        };
        Unit::new(name)
            .kg(a.kg + sign * b.kg)
            .m(a.m + sign * b.m)
            .s(a.s + sign * b.s)
            .ampere(a.a + sign * b.a)
            .kelvin(a.k + sign * b.k)
            .mol(a.mol + sign * b.mol)
            .cd(a.cd + sign * b.cd)
            .rad(a.rad + sign * b.rad)
            .factor(factor)
    }
}

/// What a host may change in a parameter or input, checked value by value when it is set.
/// Rules that tie several parameters together belong in [`crate::Model::check_parameters`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Rule {
    /// Any finite value.
    Finite,
    /// A finite value > 0 (masses, lengths, principal inertias).
    Positive,
    /// A finite value >= 0.
    NonNegative,
}

impl Rule {
    /// `Ok` when `value` obeys the rule, else why it is refused, as `= value is refused: it
    /// must ...` to follow the variable's name in a log line.
    pub fn check_value(self, value: f64) -> Result<(), String> {
        self.check(value)
            .map_err(|rule| format!("= {value} is refused: it {rule}"))
    }

    /// Whether the value of these bits obeys the rule: [`Rule::check`]'s answer from the
    /// bits alone, with no floating-point compare (a setter's fast path runs in the host's
    /// floating-point environment).
    #[inline(always)]
    pub const fn accepts_bits(self, bits: u64) -> bool {
        const EXPONENT: u64 = 0x7ff0_0000_0000_0000;
        const SIGN: u64 = 1 << 63;
        if bits & EXPONENT == EXPONENT {
            return false;
        }
        match self {
            Rule::Finite => true,
            // > 0: no sign, not zero.
            Rule::Positive => bits & SIGN == 0 && bits != 0,
            // >= 0: no sign, or -0.
            Rule::NonNegative => bits & SIGN == 0 || bits == SIGN,
        }
    }

    /// `Ok` when `value` obeys the rule, else the rule in words.
    pub fn check(self, value: f64) -> Result<(), &'static str> {
        if !value.is_finite() {
            return Err("must be finite");
        }
        match self {
            Rule::Finite => Ok(()),
            Rule::Positive if value > 0.0 => Ok(()),
            Rule::Positive => Err("must be > 0"),
            Rule::NonNegative if value >= 0.0 => Ok(()),
            Rule::NonNegative => Err("must be >= 0"),
        }
    }
}

/// A parameter (`causality="parameter" variability="fixed" initial="exact"`) or an input
/// (`causality="input" variability="continuous"`), both with a start value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Real {
    pub name: &'static str,
    pub value_reference: u32,
    pub description: &'static str,
    pub unit: Unit,
    pub start: f64,
    pub rule: Rule,
}

/// The constructors leave `name` and `value_reference` to [`crate::declare_model!`], which
/// writes them from the declaration (`m1: Real::new(KILOGRAM, 1.0, Rule::Positive, "Mass")`).
impl Real {
    pub const fn new(unit: Unit, start: f64, rule: Rule, description: &'static str) -> Real {
        Real {
            name: "",
            value_reference: 0,
            description,
            unit,
            start,
            rule,
        }
    }

    /// Any finite value: inputs, signed gains.
    pub const fn finite(unit: Unit, start: f64, description: &'static str) -> Real {
        Real::new(unit, start, Rule::Finite, description)
    }

    /// A finite value >= 0: gains that must not flip sign.
    pub const fn non_negative(unit: Unit, start: f64, description: &'static str) -> Real {
        Real::new(unit, start, Rule::NonNegative, description)
    }

    /// A finite value > 0: masses, lengths, principal inertias.
    pub const fn positive(unit: Unit, start: f64, description: &'static str) -> Real {
        Real::new(unit, start, Rule::Positive, description)
    }
}

/// How a variable gets its value when initialization ends: FMI's `initial` attribute.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Initial {
    /// `initial="exact"` with this start value, which a host may set before initialization
    /// ends.
    Exact(f64),
    /// `initial="calculated"`: computed by the FMU, a state by [`crate::Model::initial_states`]
    /// and an output by [`crate::Model::outputs`]. It has no start value.
    Calculated,
}

impl Initial {
    /// The start value, when there is one.
    pub const fn start(self) -> Option<f64> {
        match self {
            Initial::Exact(start) => Some(start),
            Initial::Calculated => None,
        }
    }

    pub const fn is_exact(self) -> bool {
        matches!(self, Initial::Exact(_))
    }
}

/// A continuous state, plus its derivative `der(name)` as a local variable, whose unit is the
/// state's per second ([`crate::units::per_second`]). With [`Initial::Exact`] it is exposed
/// as an output, so that a user sets the initial condition through its start value; with
/// [`Initial::Calculated`] it is a local variable that [`crate::Model::initial_states`]
/// computes from the exact variables (a quaternion from Euler angles, say).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State {
    pub name: &'static str,
    pub value_reference: u32,
    pub derivative_value_reference: u32,
    pub description: &'static str,
    pub unit: Unit,
    pub initial: Initial,
    /// Typical magnitude: scales the absolute tolerance of the integrator.
    pub nominal: f64,
}

/// The constructors leave `name` and both value references to [`crate::declare_model!`].
impl State {
    /// A state with nominal 1.
    pub const fn new(unit: Unit, initial: Initial, description: &'static str) -> State {
        State {
            name: "",
            value_reference: 0,
            derivative_value_reference: 0,
            description,
            unit,
            initial,
            nominal: 1.0,
        }
    }

    /// A state a host sets through its start value (`initial="exact"`), nominal 1.
    pub const fn exact(unit: Unit, start: f64, description: &'static str) -> State {
        State::new(unit, Initial::Exact(start), description)
    }

    /// A state [`crate::Model::initial_states`] computes (`initial="calculated"`), nominal 1.
    pub const fn calculated(unit: Unit, description: &'static str) -> State {
        State::new(unit, Initial::Calculated, description)
    }

    /// The same state with another nominal value.
    pub const fn with_nominal(self, nominal: f64) -> State {
        State { nominal, ..self }
    }

    /// The unit of `der(name)`: the state's unit per second.
    pub const fn derivative_unit(&self) -> Unit {
        crate::units::per_second(self.unit)
    }

    /// The value the state holds before initialization ends: its start value, or 0 for a
    /// calculated state (which no host can read before it is computed).
    pub const fn start_value(&self) -> f64 {
        match self.initial.start() {
            Some(start) => start,
            None => 0.0,
        }
    }
}

/// An output computed from parameters, inputs and states. With [`Initial::Calculated`] (the
/// usual case) it has no start value; with [`Initial::Exact`] a host sets it before
/// initialization ends, [`crate::Model::initial_states`] turns it into states, and from then
/// on it is computed like any other output.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Output {
    pub name: &'static str,
    pub value_reference: u32,
    pub description: &'static str,
    pub unit: Unit,
    pub initial: Initial,
}

/// The constructors leave `name` and `value_reference` to [`crate::declare_model!`].
impl Output {
    pub const fn new(unit: Unit, initial: Initial, description: &'static str) -> Output {
        Output {
            name: "",
            value_reference: 0,
            description,
            unit,
            initial,
        }
    }

    /// An output with `initial="calculated"`, the usual kind.
    pub const fn calculated(unit: Unit, description: &'static str) -> Output {
        Output::new(unit, Initial::Calculated, description)
    }

    /// An output a host sets before initialization ends (`initial="exact"`), which
    /// [`crate::Model::initial_states`] turns into states.
    pub const fn exact(unit: Unit, start: f64, description: &'static str) -> Output {
        Output::new(unit, Initial::Exact(start), description)
    }
}

/// The start value of a parameter or an input (for the views' `START`).
pub const fn real_start(v: &Real) -> f64 {
    v.start
}

/// The value of a state before initialization ends (for the views' `START`).
pub const fn state_start(s: &State) -> f64 {
    s.start_value()
}

/// The start value of an output, or 0 for a calculated one (for the views' `START`).
pub const fn output_start(o: &Output) -> f64 {
    match o.initial.start() {
        Some(start) => start,
        None => 0.0,
    }
}

/// An item of an [`EnumerationType`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Item {
    pub name: &'static str,
    pub value: i32,
    pub description: &'static str,
}

/// An Enumeration type, a `<SimpleType>` of `<TypeDefinitions>`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnumerationType {
    pub name: &'static str,
    pub description: &'static str,
    pub items: &'static [Item],
}

impl EnumerationType {
    /// `Ok` when `value` is an item, else why it is refused, as `= value is not an item ...`
    /// to follow the variable's name in a log line.
    pub fn check_value(&self, value: i32) -> Result<(), String> {
        if self.items.iter().any(|item| item.value == value) {
            return Ok(());
        }
        let items: Vec<String> = self
            .items
            .iter()
            .map(|item| format!("{} = {}", item.value, item.name))
            .collect();
        Err(format!(
            "= {value} is not an item of the enumeration {} ({})",
            self.name,
            items.join(", ")
        ))
    }
}

/// An Enumeration parameter (`causality="parameter" variability="fixed" initial="exact"`)
/// with a start value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Enumeration {
    pub name: &'static str,
    pub value_reference: u32,
    pub description: &'static str,
    pub declared_type: &'static EnumerationType,
    pub start: i32,
}

/// `<DefaultExperiment>`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Experiment {
    pub start_time: f64,
    pub stop_time: f64,
    pub step_size: f64,
    pub tolerance: f64,
}

/// Human-readable documentation that goes into the FMU's `documentation/index.html`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Documentation {
    /// One paragraph: what the system is.
    pub summary: &'static str,
    /// The equations, in plain text, in the order of their derivation.
    pub equations: &'static str,
    /// Where the default parameter values come from.
    pub parameter_source: &'static str,
}

/// An FMI 3.0 array variable over consecutive scalars of one section of the declaration:
/// `first` and the variables declared after it, as many as the dimensions' product, in
/// row-major order with consecutive value references. FMI 2.0 keeps the scalars; the FMI 3.0
/// description and C API have the array, under the first scalar's value reference, and no
/// value reference of the other elements ([`crate::arrays`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Array {
    pub name: &'static str,
    /// The name of the first element's scalar.
    pub first: &'static str,
    pub dimensions: &'static [u32],
    pub description: &'static str,
}

impl Array {
    pub const fn new(
        name: &'static str,
        first: &'static str,
        dimensions: &'static [u32],
        description: &'static str,
    ) -> Array {
        Array {
            name,
            first,
            dimensions,
            description,
        }
    }

    /// How many scalars it has.
    pub const fn len(&self) -> usize {
        let mut n = 1;
        let mut i = 0;
        while i < self.dimensions.len() {
            n *= self.dimensions[i] as usize;
            i += 1;
        }
        n
    }

    pub const fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Everything the runtime and the XML writer know about a model, written by
/// [`crate::declare_model!`] from the model's one declaration.
///
/// ModelVariables are written in this order: parameters, inputs, states, state derivatives,
/// outputs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelDeclaration {
    /// `modelName` and `modelIdentifier` (the binary's file name without extension).
    pub name: &'static str,
    pub description: &'static str,
    pub parameters: &'static [Real],
    pub inputs: &'static [Real],
    pub states: &'static [State],
    pub outputs: &'static [Output],
    /// The FMI 3.0 array variables over its scalars (none unless declared).
    pub arrays: &'static [Array],
    pub default_experiment: Experiment,
    pub documentation: Documentation,
}

/// Where a value reference points in an instance's storage.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Slot {
    Parameter(usize),
    Input(usize),
    State(usize),
    Derivative(usize),
    Output(usize),
}

impl ModelDeclaration {
    /// The start values of the parameters, in declaration order.
    pub fn parameter_starts(&self) -> Vec<f64> {
        self.parameters.iter().map(|v| v.start).collect()
    }

    /// Every Real variable as (value reference, slot), in ModelVariables order.
    pub fn slots(&self) -> impl Iterator<Item = (u32, Slot)> + '_ {
        let p = self
            .parameters
            .iter()
            .enumerate()
            .map(|(i, v)| (v.value_reference, Slot::Parameter(i)));
        let u = self
            .inputs
            .iter()
            .enumerate()
            .map(|(i, v)| (v.value_reference, Slot::Input(i)));
        let x = self
            .states
            .iter()
            .enumerate()
            .map(|(i, v)| (v.value_reference, Slot::State(i)));
        let dx = self
            .states
            .iter()
            .enumerate()
            .map(|(i, v)| (v.derivative_value_reference, Slot::Derivative(i)));
        let y = self
            .outputs
            .iter()
            .enumerate()
            .map(|(i, v)| (v.value_reference, Slot::Output(i)));
        p.chain(u).chain(x).chain(dx).chain(y)
    }

    /// Whether the host sets the variable's value (until initialization ends, for states and
    /// outputs): parameters, inputs, and states and outputs with `initial="exact"`.
    pub fn is_exact(&self, slot: Slot) -> bool {
        match slot {
            Slot::Parameter(_) | Slot::Input(_) => true,
            Slot::State(i) => self.states[i].initial.is_exact(),
            Slot::Output(i) => self.outputs[i].initial.is_exact(),
            Slot::Derivative(_) => false,
        }
    }

    /// The 1-based ModelVariables index of a slot.
    pub fn index_of(&self, slot: Slot) -> usize {
        let (np, nu, nx) = (self.parameters.len(), self.inputs.len(), self.states.len());
        1 + match slot {
            Slot::Parameter(i) => i,
            Slot::Input(i) => np + i,
            Slot::State(i) => np + nu + i,
            Slot::Derivative(i) => np + nu + nx + i,
            Slot::Output(i) => np + nu + 2 * nx + i,
        }
    }

    /// The variable's name, as in ModelVariables.
    pub fn name_of(&self, slot: Slot) -> String {
        match slot {
            Slot::Parameter(i) => self.parameters[i].name.to_string(),
            Slot::Input(i) => self.inputs[i].name.to_string(),
            Slot::State(i) => self.states[i].name.to_string(),
            Slot::Derivative(i) => format!("der({})", self.states[i].name),
            Slot::Output(i) => self.outputs[i].name.to_string(),
        }
    }

    /// Every unit used by a variable, each once, in order of first use.
    pub fn units(&self) -> Vec<Unit> {
        let mut units: Vec<Unit> = Vec::new();
        let used = self
            .parameters
            .iter()
            .chain(self.inputs)
            .map(|v| v.unit)
            .chain(
                self.states
                    .iter()
                    .flat_map(|s| [s.unit, s.derivative_unit()]),
            )
            .chain(self.outputs.iter().map(|o| o.unit));
        for unit in used {
            if !units.iter().any(|u| u.name == unit.name) {
                units.push(unit);
            }
        }
        units
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A rule's test on the bits says what its test on the value says, for the values at the
    /// edges (signed zeros, the smallest and largest, infinities, NaNs).
    #[test]
    fn a_rules_test_of_the_bits_is_its_test_of_the_value() {
        let edges = [
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            5e-324,
            -5e-324,
            1.0,
            -1.0,
            f64::MAX,
            f64::MIN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -f64::NAN,
            f64::from_bits(0x7ff0_0000_0000_0001),
        ];
        for rule in [Rule::Finite, Rule::Positive, Rule::NonNegative] {
            for value in edges {
                assert_eq!(
                    rule.accepts_bits(value.to_bits()),
                    rule.check(value).is_ok(),
                    "{rule:?} {value:e} ({:#x})",
                    value.to_bits()
                );
            }
        }
    }
}
