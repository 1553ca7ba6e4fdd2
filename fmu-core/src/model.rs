//! What a model author writes: one declaration ([`crate::declare_model!`]) and the equations
//! of a [`Model`] on the typed views it generates, generic over the scalar type so that the
//! same code runs in `f64` inside the integrator and in dual numbers for Jacobians.
//!
//! # A model
//!
//! ```
//! use fmu_core::units::{KILOGRAM, METRE, METRE_PER_SECOND, NEWTON, NEWTON_PER_METRE, JOULE};
//! use fmu_core::{Documentation, Experiment, Model, Output, Real, Rule, Scalar, State};
//!
//! /// x'' = (force - k x) / m.
//! pub struct Oscillator;
//!
//! fmu_core::declare_model! {
//!     Oscillator {
//!         description: "A mass on a spring",
//!         parameters: {
//!             m: Real::new(KILOGRAM, 1.0, Rule::Positive, "Mass"),
//!             k: Real::new(NEWTON_PER_METRE, 4.0, Rule::Positive, "Stiffness"),
//!         },
//!         inputs @ 10: {
//!             force: Real::finite(NEWTON, 0.0, "Force on the mass"),
//!         },
//!         states @ 20, derivatives @ +10: {
//!             x: State::exact(METRE, 0.1, "Position"),
//!             v: State::exact(METRE_PER_SECOND, 0.0, "Velocity"),
//!         },
//!         outputs @ 40: {
//!             energy: Output::calculated(JOULE, "1/2 m v^2 + 1/2 k x^2"),
//!         },
//!         default_experiment: Experiment { start_time: 0.0, stop_time: 10.0, step_size: 0.01, tolerance: 1e-8 },
//!         documentation: Documentation { summary: "", equations: "", parameter_source: "" },
//!     }
//! }
//!
//! impl Model for Oscillator {
//!     fn derivatives<T: Scalar>(p: &Parameters<T>, u: &Inputs<T>, x: &States<T>, dx: &mut States<T>) {
//!         dx.x = x.v;
//!         dx.v = (u.force - p.k * x.x) / p.m;
//!     }
//!
//!     fn outputs<T: Scalar>(p: &Parameters<T>, _u: &Inputs<T>, x: &States<T>, y: &mut Outputs<T>) {
//!         let half = T::constant(0.5);
//!         y.energy = half * p.m * x.v * x.v + half * p.k * x.x * x.x;
//!     }
//! }
//!
//! // Value references in declaration order unless given: m = 0, k = 1, force = 10, x = 20,
//! // v = 21, der(x) = 30, der(v) = 31, energy = 40; der(v) is in m/s2, derived from v's m/s.
//! assert_eq!(DECLARATION.states[1].derivative_value_reference, 31);
//! assert_eq!(DECLARATION.states[1].derivative_unit().name, "m/s2");
//! let mut dx = States::default();
//! Oscillator::derivatives(&Parameters::START, &Inputs { force: 1.0 }, &States::START, &mut dx);
//! assert_eq!(dx, States { x: 0.0, v: 1.0 - 4.0 * 0.1 });
//! ```
//!
//! The grammar: `Model { description: EXPR, parameters [@ N]: { VARIABLES }, inputs [@ N]:
//! { VARIABLES }, states [@ N] [, derivatives @ +K]: { VARIABLES }, outputs [@ N]:
//! { VARIABLES }, default_experiment: EXPR, documentation: EXPR }`, each group optional (a
//! controller has no `states`), with `VARIABLES` a list of `name [@ N]: EXPR`. `name` is the
//! variable's name in the modelDescription.xml and the field of its view; `EXPR` is a
//! constant [`crate::Real`], [`crate::State`] or [`crate::Output`] whose name and value
//! references the macro writes. A variable's value reference is the previous one's plus 1
//! (in ModelVariables order: parameters, inputs, states, derivatives, outputs; the first is
//! 0), unless `@ N` gives it (for a group: its first variable), and the count goes on from
//! there; `derivatives @ +K` gives der(x) the value reference of x plus K. An optional
//! `arrays: EXPR` (a `&[`[`crate::Array`]`]`) makes consecutive scalars of one group an FMI 3.0
//! array variable (the quadrotor's rotation matrix `R` over `R11..R33`); FMI 2.0 keeps the
//! scalars ([`crate::arrays`]).
//!
//! # What does not compile
//!
//! Equations that name a variable the declaration does not have (here `p.c`, a damping the
//! declaration above lacks):
//!
//! ```compile_fail,E0609
//! # use fmu_core::units::{KILOGRAM, METRE, METRE_PER_SECOND, NEWTON_PER_METRE};
//! # use fmu_core::{Documentation, Experiment, Model, Real, Rule, Scalar, State};
//! # pub struct Oscillator;
//! # fmu_core::declare_model! {
//! #     Oscillator {
//! #         description: "",
//! #         parameters: {
//! #             m: Real::new(KILOGRAM, 1.0, Rule::Positive, "Mass"),
//! #             k: Real::new(NEWTON_PER_METRE, 4.0, Rule::Positive, "Stiffness"),
//! #         },
//! #         states: {
//! #             x: State::exact(METRE, 0.1, "Position"),
//! #             v: State::exact(METRE_PER_SECOND, 0.0, "Velocity"),
//! #         },
//! #         default_experiment: Experiment { start_time: 0.0, stop_time: 1.0, step_size: 0.1, tolerance: 1e-8 },
//! #         documentation: Documentation { summary: "", equations: "", parameter_source: "" },
//! #     }
//! # }
//! impl Model for Oscillator {
//!     fn derivatives<T: Scalar>(p: &Parameters<T>, _u: &Inputs<T>, x: &States<T>, dx: &mut States<T>) {
//!         dx.x = x.v;
//!         dx.v = -(p.k * x.x + p.c * x.v) / p.m;
//!     }
//!     fn outputs<T: Scalar>(_p: &Parameters<T>, _u: &Inputs<T>, _x: &States<T>, _y: &mut Outputs<T>) {}
//! }
//! ```
//!
//! nor unpacking them under names the declaration does not give (`let Parameters { m, c, .. }`):
//!
//! ```compile_fail,E0026
//! # use fmu_core::units::{KILOGRAM, NEWTON_PER_METRE};
//! # use fmu_core::{Documentation, Experiment, Real, Rule, Scalar};
//! # pub struct Oscillator;
//! # fmu_core::declare_model! {
//! #     Oscillator {
//! #         description: "",
//! #         parameters: {
//! #             m: Real::new(KILOGRAM, 1.0, Rule::Positive, "Mass"),
//! #             k: Real::new(NEWTON_PER_METRE, 4.0, Rule::Positive, "Stiffness"),
//! #         },
//! #         default_experiment: Experiment { start_time: 0.0, stop_time: 1.0, step_size: 0.1, tolerance: 1e-8 },
//! #         documentation: Documentation { summary: "", equations: "", parameter_source: "" },
//! #     }
//! # }
//! fn stiffness_per_mass<T: Scalar>(p: &Parameters<T>) -> T {
//!     let Parameters { m, c, .. } = *p;
//!     c / m
//! }
//! ```
//!
//! Two variables with one value reference (here `force @ 1` and `k`, which counts on from
//! `m = 0`): the message names the model and both variables, "model Oscillator: value
//! reference 1 is used by both k and force" (`fmu-macros`' tests check the wording).
//!
//! ```compile_fail
//! # use fmu_core::units::{KILOGRAM, NEWTON, NEWTON_PER_METRE};
//! # use fmu_core::{Documentation, Experiment, Real, Rule};
//! # pub struct Oscillator;
//! fmu_core::declare_model! {
//!     Oscillator {
//!         description: "",
//!         parameters: {
//!             m: Real::new(KILOGRAM, 1.0, Rule::Positive, "Mass"),
//!             k: Real::new(NEWTON_PER_METRE, 4.0, Rule::Positive, "Stiffness"),
//!         },
//!         inputs: {
//!             force @ 1: Real::finite(NEWTON, 0.0, "Force on the mass"),
//!         },
//!         default_experiment: Experiment { start_time: 0.0, stop_time: 1.0, step_size: 0.1, tolerance: 1e-8 },
//!         documentation: Documentation { summary: "", equations: "", parameter_source: "" },
//!     }
//! }
//! ```
//!
//! The same declaration with `force @ 2` compiles:
//!
//! ```
//! # use fmu_core::units::{KILOGRAM, NEWTON, NEWTON_PER_METRE};
//! # use fmu_core::{Documentation, Experiment, Real, Rule};
//! # pub struct Oscillator;
//! fmu_core::declare_model! {
//!     Oscillator {
//!         description: "",
//!         parameters: {
//!             m: Real::new(KILOGRAM, 1.0, Rule::Positive, "Mass"),
//!             k: Real::new(NEWTON_PER_METRE, 4.0, Rule::Positive, "Stiffness"),
//!         },
//!         inputs: {
//!             force @ 2: Real::finite(NEWTON, 0.0, "Force on the mass"),
//!         },
//!         default_experiment: Experiment { start_time: 0.0, stop_time: 1.0, step_size: 0.1, tolerance: 1e-8 },
//!         documentation: Documentation { summary: "", equations: "", parameter_source: "" },
//!     }
//! }
//! assert_eq!(DECLARATION.inputs[0].value_reference, 2);
//! ```
//!
//! A model with states that does not write [`Model::derivatives`] (only a controller may
//! leave it out):
//!
//! ```compile_fail,E0080
//! # use fmu_core::units::METRE;
//! # use fmu_core::{Documentation, Experiment, Model, Scalar, Slices, State};
//! # pub struct Drift;
//! # fmu_core::declare_model! {
//! #     Drift {
//! #         description: "",
//! #         states: { x: State::exact(METRE, 0.0, "Position") },
//! #         default_experiment: Experiment { start_time: 0.0, stop_time: 1.0, step_size: 0.1, tolerance: 1e-8 },
//! #         documentation: Documentation { summary: "", equations: "", parameter_source: "" },
//! #     }
//! # }
//! impl Model for Drift {
//!     fn outputs<T: Scalar>(_p: &Parameters<T>, _u: &Inputs<T>, _x: &States<T>, _y: &mut Outputs<T>) {}
//! }
//! // What the runtime calls in every step.
//! Drift::slice_derivatives::<f64>(&[], &[], &[0.0], &mut [0.0]);
//! ```

use num_dual::{Dual64, HyperDual64};

use crate::declaration::ModelDeclaration;

/// The scalar a model's equations are written in: `f64`, or a dual number for derivatives.
pub trait Scalar: nalgebra::RealField + Copy {
    /// A constant of the equations (1/2, a literal coefficient) in this scalar type.
    fn constant(value: f64) -> Self {
        nalgebra::convert(value)
    }
}

impl<T: nalgebra::RealField + Copy> Scalar for T {}

/// A scalar the runtime evaluates a model in (`f64` for values, [`Dual64`] for the dependency
/// structure) that can carry one more, independent derivative direction: its [`Tangent`].
/// Equations that differentiate a function of their own arguments (the Christoffel symbols of
/// a mass matrix, the gradient of a potential, see [`crate::lagrangian`]) evaluate that
/// function in the tangent type, so they stay exact when they are themselves differentiated.
///
/// [`Tangent`]: Differentiable::Tangent
pub trait Differentiable: Scalar {
    /// `Self` plus an infinitesimal `ε` of its own, with `ε² = 0`.
    type Tangent: Scalar;
    /// `self + 0 ε`: a quantity that does not vary in the new direction.
    fn constant_in_tangent(self) -> Self::Tangent;
    /// `self + 1 ε`: the variable the new direction differentiates by.
    fn tangent_variable(self) -> Self::Tangent;
    /// The value `a` of `a + b ε`.
    fn value_part(tangent: Self::Tangent) -> Self;
    /// The derivative `b` of `a + b ε`.
    fn tangent_part(tangent: Self::Tangent) -> Self;
}

impl Differentiable for f64 {
    type Tangent = Dual64;
    fn constant_in_tangent(self) -> Dual64 {
        Dual64::new(self, 0.0)
    }
    fn tangent_variable(self) -> Dual64 {
        Dual64::new(self, 1.0)
    }
    fn value_part(tangent: Dual64) -> f64 {
        tangent.re
    }
    fn tangent_part(tangent: Dual64) -> f64 {
        tangent.eps
    }
}

/// A dual number `a + a' δ` (δ the direction the runtime differentiates in) gains the
/// tangent's ε as the hyper-dual `a + a' δ + b ε + b' δε`: `eps1` is δ, `eps2` is ε.
impl Differentiable for Dual64 {
    type Tangent = HyperDual64;
    fn constant_in_tangent(self) -> HyperDual64 {
        HyperDual64::new(self.re, self.eps, 0.0, 0.0)
    }
    fn tangent_variable(self) -> HyperDual64 {
        HyperDual64::new(self.re, self.eps, 1.0, 0.0)
    }
    fn value_part(tangent: HyperDual64) -> Dual64 {
        Dual64::new(tangent.re, tangent.eps1)
    }
    fn tangent_part(tangent: HyperDual64) -> Dual64 {
        Dual64::new(tangent.eps2, tangent.eps1eps2)
    }
}

/// A typed view of one kind of a model's variables (parameters, inputs, states and their
/// derivatives, outputs): a struct with one field of type `T` per variable, in declaration
/// order. [`crate::declare_model!`] writes these structs; the runtime keeps its values in
/// slices and views them as the struct in place ([`View::view`]), so no value is copied and
/// nothing is allocated.
///
/// # Safety
///
/// An implementor is `#[repr(C)]` and has exactly [`View::LEN`] fields, all of type `T` (or
/// none and size 0), so that it has the layout of `[T; LEN]`.
pub unsafe trait View<T: Copy>: Copy + Sized {
    /// The number of variables.
    const LEN: usize;

    /// The view whose `i`-th variable (declaration order) is `value(i)`.
    fn from_fn(value: impl FnMut(usize) -> T) -> Self;

    /// The view with every variable `value` (`View::splat(Dual64::from(0.0))`).
    fn splat(value: T) -> Self {
        Self::from_fn(|_| value)
    }

    /// `values` (of length [`View::LEN`]) as the view, without a copy.
    fn view(values: &[T]) -> &Self {
        const { assert!(std::mem::size_of::<Self>() == Self::LEN * std::mem::size_of::<T>()) };
        assert_eq!(values.len(), Self::LEN, "a view of {} variables", Self::LEN);
        // SAFETY: the layout of `Self` is that of `[T; LEN]` (the trait's contract), and
        // `values` holds `LEN` initialised values of `T`, aligned for `T`.
        unsafe { &*values.as_ptr().cast::<Self>() }
    }

    /// `values` (of length [`View::LEN`]) as the view, without a copy.
    fn view_mut(values: &mut [T]) -> &mut Self {
        const { assert!(std::mem::size_of::<Self>() == Self::LEN * std::mem::size_of::<T>()) };
        assert_eq!(values.len(), Self::LEN, "a view of {} variables", Self::LEN);
        // SAFETY: as in `view`, and the borrow of `values` is exclusive.
        unsafe { &mut *values.as_mut_ptr().cast::<Self>() }
    }

    /// The variables as a slice, in declaration order.
    fn as_slice(&self) -> &[T] {
        if Self::LEN == 0 {
            return &[];
        }
        // SAFETY: `Self` has the layout of `[T; LEN]`.
        unsafe { std::slice::from_raw_parts((self as *const Self).cast::<T>(), Self::LEN) }
    }

    /// The variables as a mutable slice, in declaration order.
    fn as_mut_slice(&mut self) -> &mut [T] {
        if Self::LEN == 0 {
            return &mut [];
        }
        // SAFETY: `Self` has the layout of `[T; LEN]`, and the borrow is exclusive.
        unsafe { std::slice::from_raw_parts_mut((self as *mut Self).cast::<T>(), Self::LEN) }
    }
}

/// The view of a kind of variable a model does not have (the states of a controller).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NoVariables<T>(std::marker::PhantomData<T>);

impl<T> NoVariables<T> {
    pub const NONE: NoVariables<T> = NoVariables(std::marker::PhantomData);
}

impl NoVariables<f64> {
    /// No start values.
    pub const START: NoVariables<f64> = NoVariables::NONE;
}

// SAFETY: no fields, size 0.
unsafe impl<T: Copy> View<T> for NoVariables<T> {
    const LEN: usize = 0;
    fn from_fn(_value: impl FnMut(usize) -> T) -> Self {
        NoVariables::NONE
    }
}

/// A model's variables: its declaration and the typed views of its parameters, inputs,
/// states (also the view of their derivatives) and outputs. [`crate::declare_model!`]
/// implements it from the model's one declaration, so the views and the declaration cannot
/// disagree.
pub trait Variables: 'static {
    const DECLARATION: ModelDeclaration;
    /// The states' nominal values, in declaration order: a table in the library, which
    /// every instance's integrator reads (no copy per instance).
    const NOMINALS: &'static [f64];
    type Parameters<T: Copy>: View<T>;
    type Inputs<T: Copy>: View<T>;
    /// The states, and in the same fields their time derivatives: `dx.q1 = x.dq1`.
    type States<T: Copy>: View<T>;
    type Outputs<T: Copy>: View<T>;
}

/// A continuous-time model without events: its equations, on the typed views of its
/// variables (`p.m2`, `u.tau`, `x.q2`, `dx.dq2`, `y.energy`).
pub trait Model: Variables {
    /// The state derivatives dx/dt, each in the field of its state. A model without states
    /// (a controller) does not write it; one with states must (else it does not compile).
    fn derivatives<T: Differentiable>(
        p: &Self::Parameters<T>,
        u: &Self::Inputs<T>,
        x: &Self::States<T>,
        dx: &mut Self::States<T>,
    ) {
        const {
            assert!(
                Self::DECLARATION.states.is_empty(),
                "a model with states must write Model::derivatives"
            )
        };
        let _ = (p, u, x, dx);
    }

    /// The outputs. Outputs with `initial="exact"` are computed here too, once
    /// initialization has ended.
    fn outputs<T: Scalar>(
        p: &Self::Parameters<T>,
        u: &Self::Inputs<T>,
        x: &Self::States<T>,
        y: &mut Self::Outputs<T>,
    );

    /// The states declared with `initial="calculated"`, from the values a host can set before
    /// initialization ends: parameters `p`, inputs `u`, the states with `initial="exact"`
    /// (already in `x`) and the outputs with `initial="exact"` (in `y`, which holds nothing
    /// else meaningful). Writes only the calculated states of `x`. Runs whenever a value is
    /// read in initialization mode and when initialization ends. The default has nothing to
    /// do: every state of a model that does not override it is `initial="exact"`.
    fn initial_states<T: Scalar>(
        _p: &Self::Parameters<T>,
        _u: &Self::Inputs<T>,
        _y: &Self::Outputs<T>,
        _x: &mut Self::States<T>,
    ) {
    }

    /// Rules that tie parameters together (checked when initialization ends), as a message
    /// naming the parameter and the rule. Value-by-value rules are in the declaration.
    fn check_parameters(_p: &Self::Parameters<f64>) -> Result<(), String> {
        Ok(())
    }

    /// Rules a state vector a host sets as a whole (`fmi2SetContinuousStates`) must meet
    /// beyond being finite, as a message naming the states and the rule; nothing is set when
    /// it fails. (Every value is finite when this is called.)
    fn check_states(_x: &Self::States<f64>) -> Result<(), String> {
        Ok(())
    }
}

/// How the runtime calls a [`Model`]: on the slices it keeps its values in (declaration
/// order, the declared lengths), each viewed in place as the model's typed view.
pub trait Slices: Model {
    /// The views have the declaration's lengths (a compile error otherwise, for a
    /// [`Variables`] written by hand).
    const VIEWS_MATCH_THE_DECLARATION: () = {
        let d = Self::DECLARATION;
        assert!(
            <Self::Parameters<f64>>::LEN == d.parameters.len(),
            "parameters view"
        );
        assert!(<Self::Inputs<f64>>::LEN == d.inputs.len(), "inputs view");
        assert!(<Self::States<f64>>::LEN == d.states.len(), "states view");
        assert!(<Self::Outputs<f64>>::LEN == d.outputs.len(), "outputs view");
    };

    fn slice_derivatives<T: Differentiable>(p: &[T], u: &[T], x: &[T], dx: &mut [T]) {
        let () = Self::VIEWS_MATCH_THE_DECLARATION;
        Self::derivatives(
            <Self::Parameters<T>>::view(p),
            <Self::Inputs<T>>::view(u),
            <Self::States<T>>::view(x),
            <Self::States<T>>::view_mut(dx),
        )
    }

    fn slice_outputs<T: Scalar>(p: &[T], u: &[T], x: &[T], y: &mut [T]) {
        let () = Self::VIEWS_MATCH_THE_DECLARATION;
        Self::outputs(
            <Self::Parameters<T>>::view(p),
            <Self::Inputs<T>>::view(u),
            <Self::States<T>>::view(x),
            <Self::Outputs<T>>::view_mut(y),
        )
    }

    fn slice_initial_states<T: Scalar>(p: &[T], u: &[T], y: &[T], x: &mut [T]) {
        let () = Self::VIEWS_MATCH_THE_DECLARATION;
        Self::initial_states(
            <Self::Parameters<T>>::view(p),
            <Self::Inputs<T>>::view(u),
            <Self::Outputs<T>>::view(y),
            <Self::States<T>>::view_mut(x),
        )
    }

    fn slice_check_parameters(p: &[f64]) -> Result<(), String> {
        let () = Self::VIEWS_MATCH_THE_DECLARATION;
        Self::check_parameters(<Self::Parameters<f64>>::view(p))
    }

    fn slice_check_states(x: &[f64]) -> Result<(), String> {
        let () = Self::VIEWS_MATCH_THE_DECLARATION;
        Self::check_states(<Self::States<f64>>::view(x))
    }
}

impl<M: Model> Slices for M {}

#[cfg(test)]
mod tests {
    use super::*;

    /// f(a) = a^3 differentiated through the tangent, and that derivative differentiated once
    /// more by the runtime's dual number: both orders come out exact.
    fn cube_derivative<T: Differentiable>(a: T) -> (T, T) {
        let t = a.tangent_variable();
        let cube = t * t * t;
        (T::value_part(cube), T::tangent_part(cube))
    }

    #[test]
    fn tangent_of_f64_is_the_first_derivative() {
        assert_eq!(cube_derivative(2.0), (8.0, 12.0));
        let c = 5.0f64.constant_in_tangent();
        assert_eq!((f64::value_part(c), f64::tangent_part(c)), (5.0, 0.0));
    }

    #[test]
    fn tangent_of_a_dual_number_keeps_the_outer_derivative_of_the_inner_one() {
        // a = 2 + 1 δ: a^3 = 8 + 12 δ, d(a^3)/da = 3 a^2 = 12 + 12 δ.
        let (value, derivative) = cube_derivative(Dual64::new(2.0, 1.0));
        assert_eq!((value.re, value.eps), (8.0, 12.0));
        assert_eq!((derivative.re, derivative.eps), (12.0, 12.0));
        let c = Dual64::new(3.0, 1.0).constant_in_tangent();
        assert_eq!(Dual64::tangent_part(c * c).re, 0.0);
        assert_eq!(Dual64::value_part(c * c).eps, 6.0);
    }
}
