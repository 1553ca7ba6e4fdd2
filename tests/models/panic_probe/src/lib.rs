//! A test-only model whose equations panic on request, so that the robustness suite can
//! prove through a real host that a panic in model code becomes `fmi2Fatal` with a log line,
//! that only freeing is left for that instance, and that the host process and its other
//! instances live on. `cargo xtask test` packages it into `target/fmu-test/`; it is never
//! among the shipped FMUs.
//!
//! The physics is a first-order lag, x' = (u - x) / 1 s, so that every state of the
//! Co-Simulation table a host can reach is reachable here too (a step with u = 1e308 fails).

use fmu_core::units::{DIMENSIONLESS, PER_SECOND};
use fmu_core::{
    Differentiable, Documentation, Experiment, Initial, Model, ModelDeclaration, Output, Real,
    Rule, Scalar, State,
};

pub struct PanicProbe;

/// `panic_in` values that make the equations panic; exact values that the dependency
/// sampling (points near the start values) never hits.
pub const PANIC_IN_DERIVATIVES: f64 = 13.0;
pub const PANIC_WITH_A_NON_STRING_PAYLOAD: f64 = 42.0;
pub const PANIC_IN_OUTPUTS: f64 = 7.0;

pub const DECLARATION: ModelDeclaration = ModelDeclaration {
    name: "PanicProbe",
    description: "Test-only: a first-order lag whose equations panic on request",
    parameters: &[Real::new(
        "panic_in_check",
        0,
        DIMENSIONLESS,
        0.0,
        Rule::NonNegative,
        "1 makes the parameter check at fmi2ExitInitializationMode panic",
    )],
    inputs: &[
        Real::new("u", 10, DIMENSIONLESS, 0.0, Rule::Finite, "Input the state follows"),
        Real::new(
            "panic_in",
            11,
            DIMENSIONLESS,
            0.0,
            Rule::Finite,
            "13: the derivatives panic; 42: they panic with a non-string payload; 7: the outputs panic",
        ),
    ],
    states: &[State::new("x", 20, 30, DIMENSIONLESS, PER_SECOND, Initial::Exact(0.0), "Lagging state")],
    outputs: &[Output::calculated("y", 40, DIMENSIONLESS, "y = x")],
    default_experiment: Experiment { start_time: 0.0, stop_time: 1.0, step_size: 0.01, tolerance: 1e-6 },
    documentation: Documentation {
        summary: "Test-only model: x' = u - x; panics on request.",
        equations: "x' = u - x, y = x",
        parameter_source: "none: a test fixture",
    },
};

impl Model for PanicProbe {
    const DECLARATION: ModelDeclaration = DECLARATION;

    fn derivatives<T: Differentiable>(_p: &[T], u: &[T], x: &[T], dx: &mut [T]) {
        if u[1] == T::constant(PANIC_IN_DERIVATIVES) {
            panic!("PanicProbe: derivatives panicked on request");
        }
        if u[1] == T::constant(PANIC_WITH_A_NON_STRING_PAYLOAD) {
            std::panic::panic_any(42_u32);
        }
        dx[0] = u[0] - x[0];
    }

    fn outputs<T: Scalar>(_p: &[T], u: &[T], x: &[T], y: &mut [T]) {
        if u[1] == T::constant(PANIC_IN_OUTPUTS) {
            panic!("PanicProbe: outputs panicked on request");
        }
        y[0] = x[0];
    }

    fn check_parameters(p: &[f64]) -> Result<(), String> {
        if p[0] == 1.0 {
            panic!("PanicProbe: parameter check panicked on request");
        }
        Ok(())
    }
}

fmu_core::export_fmi2!(PanicProbe);
fmu_core::export_fmi3!(PanicProbe);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn declaration_is_consistent() {
        DECLARATION.check().unwrap();
    }

    #[test]
    fn the_equations_panic_only_on_request() {
        let mut dx = [0.0];
        PanicProbe::derivatives(&[0.0], &[2.0, 0.0], &[1.0], &mut dx);
        assert_eq!(dx, [1.0]);
        let panicked = std::panic::catch_unwind(|| {
            PanicProbe::derivatives(&[0.0], &[2.0, PANIC_IN_DERIVATIVES], &[1.0], &mut [0.0])
        });
        assert!(panicked.is_err());
    }
}
