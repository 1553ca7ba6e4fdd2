//! Models for the runtime's own tests (fmu-core knows no real model), and a counting
//! allocator for tests that pin down that a call allocates nothing.
//!
//! - [`Toy`]: each kind of variable the declaration knows: a parameter whose default is 0, an
//!   exact and a calculated state, an exact and a calculated output.
//!   x0' = b x0 + u, x1' = a x1; y0 = 2 x1 (exact: the host sets it, and x1 = y0 / 2
//!   follows), y1 = x0 + x1.
//! - [`DrivenPendulum`]: nonlinear equations with every kind of dependency, for exact
//!   derivatives: x1' = x2, x2' = -k sin(x1) - c x2 + u; y1 = x1^2 x2 + u^3, y2 = k x2.
//! - [`TwoInputs`]: two inputs as one FMI 3.0 array `u` (`u1`, and `u2` >= 0), for the
//!   setters of arrays: x' = -k x + u1 + u2, y = x.

use crate::declaration::{Rule, State};
use crate::model::{Differentiable, Model, Scalar};
use crate::units::{
    DIMENSIONLESS, PER_SECOND, PER_SECOND2, RADIAN, RADIAN_PER_SECOND, RADIAN_PER_SECOND2,
};
use crate::{Documentation, Experiment, Output, Real};

pub use driven_pendulum::DrivenPendulum;
pub use toy::Toy;
pub use two_inputs::TwoInputs;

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

pub mod toy {
    use super::*;

    /// See the module documentation.
    pub struct Toy;

    crate::declare_model! {
        Toy {
            description: "",
            parameters: {
                a: Real::new(PER_SECOND, 2.0, Rule::Finite, ""),
                b: Real::new(PER_SECOND, 0.0, Rule::Finite, ""),
            },
            inputs: {
                u: Real::new(PER_SECOND, 0.0, Rule::Finite, ""),
            },
            states @ 3, derivatives @ +1: {
                x0: State::exact(DIMENSIONLESS, 1.0, ""),
                x1 @ 5: State::calculated(DIMENSIONLESS, ""),
            },
            outputs @ 7: {
                y0: Output::exact(DIMENSIONLESS, 0.5, ""),
                y1: Output::calculated(DIMENSIONLESS, ""),
            },
            default_experiment: TEST_EXPERIMENT,
            documentation: NO_DOCUMENTATION,
        }
    }

    impl Model for Toy {
        fn derivatives<T: Differentiable>(
            p: &Parameters<T>,
            u: &Inputs<T>,
            x: &States<T>,
            dx: &mut States<T>,
        ) {
            dx.x0 = p.b * x.x0 + u.u;
            dx.x1 = p.a * x.x1;
        }

        fn outputs<T: Scalar>(
            _p: &Parameters<T>,
            _u: &Inputs<T>,
            x: &States<T>,
            y: &mut Outputs<T>,
        ) {
            y.y0 = T::constant(2.0) * x.x1;
            y.y1 = x.x0 + x.x1;
        }

        fn initial_states<T: Scalar>(
            _p: &Parameters<T>,
            _u: &Inputs<T>,
            y: &Outputs<T>,
            x: &mut States<T>,
        ) {
            x.x1 = y.y0 * T::constant(0.5);
        }
    }
}

pub mod driven_pendulum {
    use super::*;

    /// See the module documentation.
    pub struct DrivenPendulum;

    crate::declare_model! {
        DrivenPendulum {
            description: "",
            parameters: {
                k: Real::new(PER_SECOND2, 2.0, Rule::Positive, ""),
                c: Real::new(PER_SECOND, 0.3, Rule::NonNegative, ""),
            },
            inputs: {
                u: Real::new(RADIAN_PER_SECOND2, 0.0, Rule::Finite, ""),
            },
            states: {
                x1: State::exact(RADIAN, 0.5, ""),
                x2: State::exact(RADIAN_PER_SECOND, -0.2, "").with_nominal(2.0),
            },
            outputs: {
                y1: Output::calculated(DIMENSIONLESS, ""),
                y2: Output::calculated(DIMENSIONLESS, ""),
            },
            default_experiment: TEST_EXPERIMENT,
            documentation: NO_DOCUMENTATION,
        }
    }

    impl Model for DrivenPendulum {
        fn derivatives<T: Differentiable>(
            p: &Parameters<T>,
            u: &Inputs<T>,
            x: &States<T>,
            dx: &mut States<T>,
        ) {
            dx.x1 = x.x2;
            dx.x2 = -p.k * x.x1.sin() - p.c * x.x2 + u.u;
        }

        fn outputs<T: Scalar>(p: &Parameters<T>, u: &Inputs<T>, x: &States<T>, y: &mut Outputs<T>) {
            y.y1 = x.x1 * x.x1 * x.x2 + u.u * u.u * u.u;
            y.y2 = p.k * x.x2;
        }
    }
}

pub mod two_inputs {
    use super::*;

    /// See the module documentation.
    pub struct TwoInputs;

    crate::declare_model! {
        TwoInputs {
            description: "",
            parameters: {
                k: Real::new(PER_SECOND, 1.0, Rule::Positive, ""),
            },
            inputs: {
                u1: Real::new(PER_SECOND, 0.0, Rule::Finite, ""),
                u2: Real::new(PER_SECOND, 0.0, Rule::NonNegative, ""),
            },
            states: {
                x: State::exact(DIMENSIONLESS, 1.0, ""),
            },
            outputs: {
                y: Output::calculated(DIMENSIONLESS, ""),
            },
            arrays: &[crate::declaration::Array::new("u", "u1", &[2], "")],
            default_experiment: TEST_EXPERIMENT,
            documentation: NO_DOCUMENTATION,
        }
    }

    impl Model for TwoInputs {
        fn derivatives<T: Differentiable>(
            p: &Parameters<T>,
            u: &Inputs<T>,
            x: &States<T>,
            dx: &mut States<T>,
        ) {
            dx.x = -p.k * x.x + u.u1 + u.u2;
        }

        fn outputs<T: Scalar>(
            _p: &Parameters<T>,
            _u: &Inputs<T>,
            x: &States<T>,
            y: &mut Outputs<T>,
        ) {
            y.y = x.x;
        }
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
