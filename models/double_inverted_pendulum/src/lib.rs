//! Double inverted pendulum on a cart (NTNU TTK4130 exercise 10, Problem 1, Kane's method).
//!
//! A cart of mass `m1` moves on a horizontal line (position `q1`), driven by a horizontal
//! force `tau`. Two massless rods of lengths `l2` and `l3` are hinged independently on the
//! cart and carry tip masses `m2` and `m3`; `q2` and `q3` are their angles from the upward
//! vertical. The equations of motion are M(q) q'' = f(q, q', tau).

use fmu_core::units::*;
use fmu_core::{
    lagrangian, Differentiable, Documentation, Experiment, Initial, Lagrangian, Model,
    ModelDeclaration, Output, Real, Rule, Scalar, State,
};
use nalgebra::{Matrix3, Vector3};

pub struct DoubleInvertedPendulum;

/// The typical angular velocity of a falling rod, its nominal value (hosts' integrators scale
/// their absolute tolerances by it under Model Exchange): the natural angular frequency
/// sqrt(g / l) is 4.0 rad/s for l2 = 0.6 m and 5.0 rad/s for l3 = 0.4 m.
const ROD_ANGULAR_VELOCITY: f64 = 5.0;

pub const DECLARATION: ModelDeclaration = ModelDeclaration {
    name: "DoubleInvertedPendulum",
    description: "Double inverted pendulum on a cart: two rods hinged independently on a cart driven by a horizontal force",
    parameters: &[
        Real::new("m1", 0, KILOGRAM, 1.0, Rule::Positive, "Mass of the cart"),
        Real::new("m2", 1, KILOGRAM, 0.2, Rule::Positive, "Tip mass of the first rod"),
        Real::new("m3", 2, KILOGRAM, 0.2, Rule::Positive, "Tip mass of the second rod"),
        Real::new("l2", 3, METRE, 0.6, Rule::Positive, "Length of the first rod"),
        Real::new("l3", 4, METRE, 0.4, Rule::Positive, "Length of the second rod"),
        Real::new("g", 5, METRE_PER_SECOND2, 9.81, Rule::Positive, "Gravitational acceleration"),
    ],
    inputs: &[Real::new("tau", 10, NEWTON, 0.0, Rule::Finite, "Horizontal force on the cart")],
    states: &[
        State::new("q1", 20, 30, METRE, METRE_PER_SECOND, Initial::Exact(0.0), "Cart position"),
        State::new("q2", 21, 31, RADIAN, RADIAN_PER_SECOND, Initial::Exact(0.1), "Angle of the first rod from the upward vertical"),
        State::new("q3", 22, 32, RADIAN, RADIAN_PER_SECOND, Initial::Exact(0.1), "Angle of the second rod from the upward vertical"),
        State::new("dq1", 23, 33, METRE_PER_SECOND, METRE_PER_SECOND2, Initial::Exact(0.0), "Cart velocity"),
        State {
            nominal: ROD_ANGULAR_VELOCITY,
            ..State::new("dq2", 24, 34, RADIAN_PER_SECOND, RADIAN_PER_SECOND2, Initial::Exact(0.0), "Angular velocity of the first rod")
        },
        State {
            nominal: ROD_ANGULAR_VELOCITY,
            ..State::new("dq3", 25, 35, RADIAN_PER_SECOND, RADIAN_PER_SECOND2, Initial::Exact(0.0), "Angular velocity of the second rod")
        },
    ],
    outputs: &[
        Output::calculated("kinetic_energy", 40, JOULE, "Kinetic energy T = 1/2 q'^T M(q) q'"),
        Output::calculated("potential_energy", 41, JOULE, "Potential energy U = g (m2 l2 cos q2 + m3 l3 cos q3)"),
        Output::calculated("energy", 42, JOULE, "Total energy T + U"),
    ],
    default_experiment: Experiment { start_time: 0.0, stop_time: 10.0, step_size: 0.01, tolerance: 1e-8 },
    documentation: Documentation {
        summary: "A cart of mass m1 on a horizontal line, position q1, driven by a horizontal force tau. Two massless \
                  rods of lengths l2 and l3 are hinged independently on the cart and carry tip masses m2 and m3; q2 and \
                  q3 are their angles from the upward vertical. Derived with Kane's method (NTNU TTK4130 exercise 10, \
                  Problem 1).",
        equations: "M(q) [q1'' q2'' q3'']^T = f(q, q', tau), solved for the accelerations by Cholesky factorisation:\n\
                    \n\
                    M = [[m1+m2+m3,      m2 l2 cos q2, m3 l3 cos q3],\n\
                    \x20    [m2 l2 cos q2,  m2 l2^2,      0          ],\n\
                    \x20    [m3 l3 cos q3,  0,            m3 l3^2    ]]\n\
                    f = [tau + m2 l2 q2'^2 sin q2 + m3 l3 q3'^2 sin q3,\n\
                    \x20    m2 g l2 sin q2,\n\
                    \x20    m3 g l3 sin q3]\n\
                    \n\
                    kinetic_energy   T = 1/2 q'^T M(q) q'\n\
                    potential_energy U = g (m2 l2 cos q2 + m3 l3 cos q3)\n\
                    energy           E = T + U   (constant when tau = 0; dE/dt = q1' tau)\n\
                    \n\
                    The same equations in the Lagrangian form shared with the manipulator, from which the FMU\n\
                    computes them: M(q) q'' + C(q, q') q' + g(q) = (tau, 0, 0), with C from the Christoffel symbols of M,\n\
                    C_ij = sum_k 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i) q'_k, and g = dU/dq.",
        parameter_source: "Laboratory-scale values chosen for this project (a 1 kg cart, 0.2 kg tip masses). The rods \
                           have different lengths (0.6 m and 0.4 m): two pendulums on one cart are controllable \
                           only when their natural frequencies differ. Both rods start at 0.1 rad from upright: \
                           the pendulum falls in a plain run, and the default PendulumLqr rights it from there, \
                           so plant and controller work together from their \
                           defaults in any host.",
    },
};

/// The number of generalized coordinates q = (q1, q2, q3) and of parameters.
const COORDINATES: usize = 3;
const PARAMETERS: usize = 6;

impl Lagrangian<COORDINATES, PARAMETERS> for DoubleInvertedPendulum {
    /// Problem 1: the mass matrix M(q), symmetric positive definite for positive masses and
    /// lengths.
    fn mass_matrix<T: Scalar>(p: &[T; PARAMETERS], q: &[T; COORDINATES]) -> Matrix3<T> {
        let [m1, m2, m3, l2, l3, _g] = *p;
        let [_q1, q2, q3] = *q;
        let zero = T::zero();
        Matrix3::new(
            m1 + m2 + m3,
            m2 * l2 * q2.cos(),
            m3 * l3 * q3.cos(),
            m2 * l2 * q2.cos(),
            m2 * l2 * l2,
            zero,
            m3 * l3 * q3.cos(),
            zero,
            m3 * l3 * l3,
        )
    }

    /// Problem 1: the tip masses at heights l2 cos q2 and l3 cos q3 above the cart.
    fn potential_energy<T: Scalar>(p: &[T; PARAMETERS], q: &[T; COORDINATES]) -> T {
        let [_m1, m2, m3, l2, l3, g] = *p;
        let [_q1, q2, q3] = *q;
        g * (m2 * l2 * q2.cos() + m3 * l3 * q3.cos())
    }

    /// Problem 1: the force tau pushes the cart only.
    fn generalized_forces<T: Scalar>(
        _p: &[T; PARAMETERS],
        _q: &[T; COORDINATES],
        u: &[T],
    ) -> Vector3<T> {
        let cart_force = u[0];
        Vector3::new(cart_force, T::zero(), T::zero())
    }
}

impl Model for DoubleInvertedPendulum {
    const DECLARATION: ModelDeclaration = DECLARATION;

    fn derivatives<T: Differentiable>(p: &[T], u: &[T], x: &[T], dx: &mut [T]) {
        lagrangian::state_derivatives::<Self, T, COORDINATES, PARAMETERS>(p, u, x, dx);
    }

    fn outputs<T: Scalar>(p: &[T], _u: &[T], x: &[T], y: &mut [T]) {
        let energy = lagrangian::energy::<Self, T, COORDINATES, PARAMETERS>(p, x);
        y[0] = energy.kinetic;
        y[1] = energy.potential;
        y[2] = energy.total;
    }
}

// The Lagrangian form's fixed sizes are the declaration's.
const _: () = assert!(DECLARATION.parameters.len() == PARAMETERS);
const _: () = assert!(DECLARATION.states.len() == 2 * COORDINATES);

fmu_core::export_fmi2!(DoubleInvertedPendulum);
fmu_core::export_fmi3!(DoubleInvertedPendulum);

#[cfg(test)]
mod tests {
    use super::*;
    use fmu_core::unpack;

    fn default_parameters() -> [f64; PARAMETERS] {
        unpack(&DECLARATION.parameter_starts())
    }

    #[test]
    fn declaration_is_consistent() {
        DECLARATION.check().unwrap();
    }

    /// Problem 1's right-hand side f(q, q', tau) of Kane's equations M(q) q'' = f, written out
    /// as the exercise derives it, independently of the Lagrangian form.
    fn kane_forces(p: &[f64; PARAMETERS], x: &[f64; 6], cart_force: f64) -> Vector3<f64> {
        let [_m1, m2, m3, l2, l3, g] = *p;
        let [_q1, q2, q3, _dq1, dq2, dq3] = *x;
        Vector3::new(
            cart_force + m2 * l2 * dq2 * dq2 * q2.sin() + m3 * l3 * dq3 * dq3 * q3.sin(),
            m2 * g * l2 * q2.sin(),
            m3 * g * l3 * q3.sin(),
        )
    }

    #[test]
    fn lagrangian_form_reproduces_kanes_equations_of_problem_1() {
        let p = default_parameters();
        let x = [0.3, 0.4, -0.7, 0.2, 1.1, -0.5];
        let mut dx = [0.0; 6];
        DoubleInvertedPendulum::derivatives(&p, &[2.5], &x, &mut dx);
        let q = [x[0], x[1], x[2]];
        let residual = DoubleInvertedPendulum::mass_matrix(&p, &q)
            * Vector3::from_column_slice(&dx[3..])
            - kane_forces(&p, &x, 2.5);
        assert!(residual.norm() < 1e-12, "{residual}");
        assert_eq!(&dx[..3], &x[3..]);
    }

    #[test]
    fn mass_matrix_is_spd_and_m_dot_minus_2c_is_skew_symmetric_at_random_states() {
        lagrangian::check_identities::<DoubleInvertedPendulum, COORDINATES, PARAMETERS>(
            &default_parameters(),
            [0.0; COORDINATES],
            [2.0, 4.0, 4.0],
            [3.0, 10.0, 10.0],
        )
        .unwrap();
    }
}
