//! What a model author writes: a declaration and its equations, generic over the scalar type so
//! that the same code runs in `f64` inside the integrator and in dual numbers for Jacobians.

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

/// The first `N` elements of a slice as an array, to name the variables of an equation:
/// `let [q1, q2, q3] = unpack(x);`. The runtime always passes slices of the declared lengths.
pub fn unpack<const N: usize, T: Copy>(values: &[T]) -> [T; N] {
    std::array::from_fn(|i| values[i])
}

/// A continuous-time model without events. The slices passed in are in declaration order
/// and of the declared lengths: `p` parameters, `u` inputs, `x` states, `y` outputs.
pub trait Model: 'static {
    const DECLARATION: ModelDeclaration;

    /// The state derivatives dx/dt.
    fn derivatives<T: Differentiable>(p: &[T], u: &[T], x: &[T], dx: &mut [T]);

    /// The outputs, in declaration order. Outputs with `initial="exact"` are computed here
    /// too, once initialization has ended.
    fn outputs<T: Scalar>(p: &[T], u: &[T], x: &[T], y: &mut [T]);

    /// The states declared with `initial="calculated"`, from the values a host can set before
    /// initialization ends: parameters `p`, inputs `u`, the states with `initial="exact"`
    /// (already in `x`) and the outputs with `initial="exact"` (in `y`, which holds nothing
    /// else meaningful). Writes only the calculated states of `x`. Runs whenever a value is
    /// read in initialization mode and when initialization ends. The default has nothing to
    /// do: every state of a model that does not override it is `initial="exact"`.
    fn initial_states<T: Scalar>(_p: &[T], _u: &[T], _y: &[T], _x: &mut [T]) {}

    /// Rules that tie parameters together (checked when initialization ends), as a message
    /// naming the parameter and the rule. Value-by-value rules are in the declaration.
    fn check_parameters(_p: &[f64]) -> Result<(), String> {
        Ok(())
    }

    /// Rules a state vector a host sets as a whole (`fmi2SetContinuousStates`) must meet
    /// beyond being finite, as a message naming the states and the rule; nothing is set when
    /// it fails. (Every value is finite when this is called.)
    fn check_states(_x: &[f64]) -> Result<(), String> {
        Ok(())
    }
}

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
