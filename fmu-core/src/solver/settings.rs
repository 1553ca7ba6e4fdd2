//! The solver choice as two parameters that the runtime adds to every model, declared with the
//! same types as a model's own variables: the Enumeration [`SOLVER`] (fmi2Get/SetInteger) and
//! the Real [`FIXED_STEP`] [s] (fmi2Get/SetReal), both parameters, so `causality="parameter"
//! variability="fixed" initial="exact"`: they can be set while the instance is instantiated or
//! in initialization mode. [`RUNTIME_REALS`] and [`RUNTIME_ENUMERATIONS`] list them with where
//! an instance keeps their values; [`crate::variables`] gives them their FMI semantics like
//! every other variable.
//!
//! Their value references are reserved: a model's own value references stay below
//! [`FIRST_RESERVED_VALUE_REFERENCE`], and its variable names differ from these two
//! ([`ModelDeclaration::check`](crate::ModelDeclaration::check) enforces both).

use crate::declaration::{Enumeration, EnumerationType, Item, Real, Rule};
use crate::units::SECOND;

/// Value references from here up belong to the runtime, never to a model.
pub const FIRST_RESERVED_VALUE_REFERENCE: u32 = 1_000_000_000;
/// The Enumeration `solver` (an Integer value reference).
pub const SOLVER_VALUE_REFERENCE: u32 = FIRST_RESERVED_VALUE_REFERENCE;
/// The Real `fixed_step`.
pub const FIXED_STEP_VALUE_REFERENCE: u32 = FIRST_RESERVED_VALUE_REFERENCE + 1;

const fn item(method: Method) -> Item {
    Item {
        name: method.name(),
        value: method as i32,
        description: method.description(),
    }
}

/// The `<SimpleType>` of `solver` in `<TypeDefinitions>`: the items of [`Method::ALL`].
pub const SOLVER_TYPE: EnumerationType = EnumerationType {
    name: "Solver",
    description: "Integration method used inside fmi2DoStep",
    items: &[
        item(Method::Dopri5),
        item(Method::Dop853),
        item(Method::Rk4),
        item(Method::Auto),
    ],
};

/// The runtime parameter `solver`.
pub const SOLVER: Enumeration = Enumeration {
    name: "solver",
    value_reference: SOLVER_VALUE_REFERENCE,
    description: "Integrator inside fmi2DoStep; the adaptive ones keep the local error below the experiment's relative \
     tolerance (fmi2SetupExperiment, else the DefaultExperiment tolerance) times (nominal + |x|) of each state",
    declared_type: &SOLVER_TYPE,
    start: Method::DEFAULT as i32,
};

/// The runtime parameter `fixed_step` [s].
pub const FIXED_STEP: Real = Real {
    name: "fixed_step",
    value_reference: FIXED_STEP_VALUE_REFERENCE,
    ..Real::new(
        SECOND,
        DEFAULT_FIXED_STEP,
        Rule::Positive,
        "Largest internal step of the fixed-step method (rk4), shortened to land exactly on each communication point; \
         must be finite and > 0",
    )
};

/// A Real parameter of the runtime and where an instance keeps its value.
pub struct RuntimeReal {
    pub declared: &'static Real,
    pub get: fn(&SolverSettings) -> f64,
    /// Writes a value that obeys the declared rule.
    pub set: fn(&mut SolverSettings, f64),
}

/// An Enumeration parameter of the runtime and where an instance keeps its value.
pub struct RuntimeEnumeration {
    pub declared: &'static Enumeration,
    pub get: fn(&SolverSettings) -> i32,
    /// Writes a value that is an item of the declared type.
    pub set: fn(&mut SolverSettings, i32),
}

/// The runtime's Real parameters, in ModelVariables order (after the enumerations).
pub const RUNTIME_REALS: &[RuntimeReal] = &[RuntimeReal {
    declared: &FIXED_STEP,
    get: |s| s.fixed_step,
    set: |s, value| s.fixed_step = value,
}];

/// The runtime's Enumeration parameters, in ModelVariables order (after the model's own).
pub const RUNTIME_ENUMERATIONS: &[RuntimeEnumeration] = &[RuntimeEnumeration {
    declared: &SOLVER,
    get: |s| s.method.value(),
    set: |s, value| {
        if let Some(method) = Method::from_value(value) {
            s.method = method;
        }
    },
}];

/// The default largest internal step of fixed-step Runge–Kutta 4 [s].
pub const DEFAULT_FIXED_STEP: f64 = 1e-3;

/// An item of the Enumeration `solver`; the discriminant is its value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    Dopri5 = 1,
    Dop853 = 2,
    Rk4 = 3,
    Auto = 4,
}

impl Method {
    /// The items in the order of `<TypeDefinitions>`.
    pub const ALL: [Method; 4] = [Method::Dopri5, Method::Dop853, Method::Rk4, Method::Auto];
    pub const DEFAULT: Method = Method::Auto;

    pub fn value(self) -> i32 {
        self as i32
    }

    pub fn from_value(value: i32) -> Option<Method> {
        Method::ALL.into_iter().find(|m| m.value() == value)
    }

    pub const fn name(self) -> &'static str {
        match self {
            Method::Dopri5 => "dopri5",
            Method::Dop853 => "dop853",
            Method::Rk4 => "rk4",
            Method::Auto => "auto",
        }
    }

    pub const fn description(self) -> &'static str {
        match self {
            Method::Dopri5 => {
                "Dormand-Prince 5(4), adaptive step size with error control (6 evaluations per step)"
            }
            Method::Dop853 => {
                "Dormand-Prince 8(5,3) after Hairer's DOP853, adaptive step size with error control \
                 (12 evaluations per step), cheapest at tight tolerances and long steps"
            }
            Method::Rk4 => {
                "Classical Runge-Kutta 4 at a fixed internal step of at most fixed_step, no error control"
            }
            Method::Auto => {
                "The default: adaptive step size with error control; a step that must land on the next \
                 communication point (inputs were set) takes the embedded pair that needs the fewest \
                 evaluations at the step sizes the error control proposes, Ralston 3(2) (2 per step and \
                 1 where the next step starts: no derivative at the end of the step), Bogacki-Shampine \
                 3(2) (3 per step), dopri5 or dop853, and the others dop853"
            }
        }
    }
}

/// The values of the two runtime parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolverSettings {
    pub method: Method,
    /// Largest internal step of [`Method::Rk4`] [s].
    pub fixed_step: f64,
}

impl Default for SolverSettings {
    fn default() -> SolverSettings {
        SolverSettings {
            method: Method::DEFAULT,
            fixed_step: FIXED_STEP.start,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn enumeration_values_round_trip_and_unknown_values_are_refused_with_the_items() {
        for m in Method::ALL {
            assert_eq!(Method::from_value(m.value()), Some(m));
            assert!(SOLVER_TYPE.check_value(m.value()).is_ok());
        }
        let why = SOLVER_TYPE.check_value(7).unwrap_err();
        assert!(
            why.contains("= 7") && why.contains("1 = dopri5") && why.contains("3 = rk4"),
            "{why}"
        );
        assert!(SOLVER_TYPE.check_value(0).is_err());
    }

    #[test]
    fn the_declared_items_are_the_methods_and_the_declared_starts_the_defaults() {
        let items: Vec<(i32, &str)> = SOLVER_TYPE
            .items
            .iter()
            .map(|i| (i.value, i.name))
            .collect();
        let methods: Vec<(i32, &str)> = Method::ALL.iter().map(|m| (m.value(), m.name())).collect();
        assert_eq!(items, methods);
        let defaults = SolverSettings::default();
        assert_eq!(SOLVER.start, defaults.method.value());
        assert_eq!(FIXED_STEP.start, DEFAULT_FIXED_STEP);
    }

    #[test]
    fn fixed_step_must_be_finite_and_positive() {
        assert!(FIXED_STEP.rule.check_value(1e-4).is_ok());
        for bad in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
            assert!(FIXED_STEP.rule.check_value(bad).is_err(), "{bad}");
        }
    }
}
