//! Models for the runtime's own tests (fmu-core knows no real model), and a counting
//! allocator for tests that pin down that a call allocates nothing.
//!
//! - [`Toy`]: each kind of variable the declaration knows: a parameter whose default is 0, an
//!   exact and a calculated state, an exact and a calculated output.
//!   x0' = b x0 + u, x1' = a x1; y0 = 2 x1 (exact: the host sets it, and x1 = y0 / 2
//!   follows), y1 = x0 + x1.
//! - [`DrivenPendulum`]: nonlinear equations with every kind of dependency, for exact
//!   derivatives: x1' = x2, x2' = -k sin(x1) - c x2 + u; y1 = x1^2 x2 + u^3, y2 = k x2.

use crate::declaration::{Initial, ModelDeclaration, Output, Real, Rule, State, Unit};
use crate::model::{Differentiable, Model, Scalar};
use crate::units::{DIMENSIONLESS, PER_SECOND, RADIAN, RADIAN_PER_SECOND, RADIAN_PER_SECOND2};
use crate::{Documentation, Experiment};

const TEST_EXPERIMENT: Experiment = Experiment {
    start_time: 0.0,
    stop_time: 1.0,
    step_size: 0.1,
    tolerance: 1e-8,
};

const NO_DOCUMENTATION: Documentation = Documentation {
    summary: "",
    equations: "",
    parameter_source: "",
};

/// See the module documentation.
pub struct Toy;

impl Model for Toy {
    const DECLARATION: ModelDeclaration = ModelDeclaration {
        name: "Toy",
        description: "",
        parameters: &[
            Real::new("a", 0, PER_SECOND, 2.0, Rule::Finite, ""),
            Real::new("b", 1, PER_SECOND, 0.0, Rule::Finite, ""),
        ],
        inputs: &[Real::new("u", 2, PER_SECOND, 0.0, Rule::Finite, "")],
        states: &[
            State::new(
                "x0",
                3,
                4,
                DIMENSIONLESS,
                PER_SECOND,
                Initial::Exact(1.0),
                "",
            ),
            State::new(
                "x1",
                5,
                6,
                DIMENSIONLESS,
                PER_SECOND,
                Initial::Calculated,
                "",
            ),
        ],
        outputs: &[
            Output::new("y0", 7, DIMENSIONLESS, Initial::Exact(0.5), ""),
            Output::calculated("y1", 8, DIMENSIONLESS, ""),
        ],
        default_experiment: TEST_EXPERIMENT,
        documentation: NO_DOCUMENTATION,
    };

    fn derivatives<T: Differentiable>(p: &[T], u: &[T], x: &[T], dx: &mut [T]) {
        dx[0] = p[1] * x[0] + u[0];
        dx[1] = p[0] * x[1];
    }

    fn outputs<T: Scalar>(_p: &[T], _u: &[T], x: &[T], y: &mut [T]) {
        y[0] = T::constant(2.0) * x[1];
        y[1] = x[0] + x[1];
    }

    fn initial_states<T: Scalar>(_p: &[T], _u: &[T], y: &[T], x: &mut [T]) {
        x[1] = y[0] * T::constant(0.5);
    }
}

/// See the module documentation.
pub struct DrivenPendulum;

const PER_SECOND2: Unit = Unit::new("1/s2").s(-2);

impl Model for DrivenPendulum {
    const DECLARATION: ModelDeclaration = ModelDeclaration {
        name: "DrivenPendulum",
        description: "",
        parameters: &[
            Real::new("k", 0, PER_SECOND2, 2.0, Rule::Positive, ""),
            Real::new("c", 1, PER_SECOND, 0.3, Rule::NonNegative, ""),
        ],
        inputs: &[Real::new("u", 2, RADIAN_PER_SECOND2, 0.0, Rule::Finite, "")],
        states: &[
            State::new(
                "x1",
                3,
                5,
                RADIAN,
                RADIAN_PER_SECOND,
                Initial::Exact(0.5),
                "",
            ),
            State {
                nominal: 2.0,
                ..State::new(
                    "x2",
                    4,
                    6,
                    RADIAN_PER_SECOND,
                    RADIAN_PER_SECOND2,
                    Initial::Exact(-0.2),
                    "",
                )
            },
        ],
        outputs: &[
            Output::calculated("y1", 7, DIMENSIONLESS, ""),
            Output::calculated("y2", 8, DIMENSIONLESS, ""),
        ],
        default_experiment: TEST_EXPERIMENT,
        documentation: NO_DOCUMENTATION,
    };

    fn derivatives<T: Differentiable>(p: &[T], u: &[T], x: &[T], dx: &mut [T]) {
        dx[0] = x[1];
        dx[1] = -p[0] * x[0].sin() - p[1] * x[1] + u[0];
    }

    fn outputs<T: Scalar>(p: &[T], u: &[T], x: &[T], y: &mut [T]) {
        y[0] = x[0] * x[0] * x[1] + u[0] * u[0] * u[0];
        y[1] = p[0] * x[1];
    }
}

/// Counts the heap allocations of the current thread, so that a test can pin down that a
/// call allocates nothing (tests run in parallel threads; each counts its own). Only in this
/// crate's own tests: another crate's test binary may have a global allocator of its own.
#[cfg(test)]
mod counting_allocator {
    use std::alloc::{GlobalAlloc, Layout, System};
    use std::cell::Cell;

    struct Counting;

    thread_local! {
        static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
    }

    // SAFETY: every call is forwarded to the system allocator unchanged.
    unsafe impl GlobalAlloc for Counting {
        unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
            let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
            System.alloc(layout)
        }
        unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
            System.dealloc(ptr, layout)
        }
        unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
            let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
            System.realloc(ptr, layout, new_size)
        }
    }

    #[global_allocator]
    static GLOBAL: Counting = Counting;

    /// How many allocations `f` made on this thread.
    pub fn allocations_during(f: impl FnOnce()) -> usize {
        let before = ALLOCATIONS.with(Cell::get);
        f();
        ALLOCATIONS.with(Cell::get) - before
    }
}

#[cfg(test)]
pub use counting_allocator::allocations_during;
