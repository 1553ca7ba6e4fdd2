//! Rotational–prismatic manipulator in a vertical plane (NTNU TTK4130 exercise 10, Problem 4).
//!
//! Arm 1 rotates about a fixed joint, angle `q1` from the base x axis, its centre of mass at
//! distance `l1` from the joint; arm 2 slides along arm 1, its centre of mass at distance `q2`
//! from the joint. Gravity acts along -y of the base frame. `tau1` is the joint torque and
//! `tau2` the force along arm 2. The model is written once as M(q), U(q) and the input map;
//! [`fmu_core::lagrangian`] derives C(q, q') from the Christoffel symbols of M, g(q), the
//! accelerations, the energy and the power.

use fmu_core::units::*;
use fmu_core::{
    lagrangian, Differentiable, Documentation, Experiment, Initial, Lagrangian, Model,
    ModelDeclaration, Output, Real, Rule, Scalar, State,
};
use nalgebra::{Matrix2, Vector2};

pub struct Manipulator;

/// The generalized coordinates q = (q1, q2) and the parameters.
pub const COORDINATES: usize = 2;
pub const PARAMETERS: usize = 6;

pub const DECLARATION: ModelDeclaration = ModelDeclaration {
    name: "Manipulator",
    description: "Rotational-prismatic manipulator in a vertical plane: a rotating arm and an arm sliding along it",
    parameters: &[
        Real::new("m1", 0, KILOGRAM, 1.0, Rule::Positive, "Mass of arm 1"),
        Real::new("m2", 1, KILOGRAM, 0.5, Rule::Positive, "Mass of arm 2"),
        Real::new("l1", 2, METRE, 0.5, Rule::Positive, "Distance from the joint to the centre of mass of arm 1"),
        Real::new("Izz1", 3, KILOGRAM_METRE2, 1.0 / 12.0, Rule::Positive, "Moment of inertia of arm 1 about its centre of mass"),
        Real::new("Izz2", 4, KILOGRAM_METRE2, 0.5 * 0.4 * 0.4 / 12.0, Rule::Positive, "Moment of inertia of arm 2 about its centre of mass"),
        Real::new("g", 5, METRE_PER_SECOND2, 9.81, Rule::Positive, "Gravitational acceleration (along -y of the base frame)"),
    ],
    inputs: &[
        Real::new("tau1", 10, NEWTON_METRE, 0.0, Rule::Finite, "Torque at the joint of arm 1"),
        Real::new("tau2", 11, NEWTON, 0.0, Rule::Finite, "Force on arm 2 along arm 1"),
    ],
    states: &[
        State::new("q1", 20, 30, RADIAN, RADIAN_PER_SECOND, Initial::Exact(0.0), "Angle of arm 1 from the base x axis"),
        State::new("q2", 21, 31, METRE, METRE_PER_SECOND, Initial::Exact(0.6), "Distance from the joint to the centre of mass of arm 2"),
        State::new("dq1", 22, 32, RADIAN_PER_SECOND, RADIAN_PER_SECOND2, Initial::Exact(0.0), "Angular velocity of arm 1"),
        State::new("dq2", 23, 33, METRE_PER_SECOND, METRE_PER_SECOND2, Initial::Exact(0.0), "Sliding velocity of arm 2"),
    ],
    outputs: &[
        Output::calculated("kinetic_energy", 40, JOULE, "Kinetic energy T = 1/2 q'^T M(q) q'"),
        Output::calculated("potential_energy", 41, JOULE, "Potential energy U = (m1 l1 + m2 q2) g sin q1"),
        Output::calculated("energy", 42, JOULE, "Total energy T + U"),
        Output::calculated("power", 43, WATT, "Power of the inputs dq1 tau1 + dq2 tau2 (= dE/dt)"),
    ],
    default_experiment: Experiment { start_time: 0.0, stop_time: 5.0, step_size: 0.01, tolerance: 1e-8 },
    documentation: Documentation {
        summary: "Arm 1 rotates in a vertical plane about a fixed joint, angle q1 from the base x axis, its centre of \
                  mass at distance l1 from the joint. Arm 2 slides along arm 1, its centre of mass at distance q2 from \
                  the joint. Gravity acts along -y of the base frame. tau1 is the joint torque, tau2 the force along \
                  arm 2 (NTNU TTK4130 exercise 10, Problem 4). Arm 2 has no end stop: without a force tau2 that holds it, it slides off \
                  along arm 1 as gravity and the centrifugal force pull it.",
        equations: "Lagrangian form M(q) q'' + C(q, q') q' + g(q) = tau, q = (q1, q2), tau = (tau1, tau2):\n\
                    \n\
                    M(q)    = [[m1 l1^2 + Izz1 + Izz2 + m2 q2^2, 0 ],\n\
                    \x20          [0,                              m2]]\n\
                    C(q,q') = [[m2 q2 q2',  m2 q2 q1'],   from the Christoffel symbols of M:\n\
                    \x20          [-m2 q2 q1', 0        ]]   C_ij = sum_k 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i) q'_k\n\
                    U(q)    = (m1 l1 + m2 q2) g sin q1,   g(q) = dU/dq = [(m1 l1 + m2 q2) g cos q1, m2 g sin q1]\n\
                    \n\
                    that is\n\
                    (m1 l1^2 + Izz1 + Izz2 + m2 q2^2) q1'' + 2 m2 q2 q2' q1' + (m1 l1 + m2 q2) g cos q1 = tau1\n\
                    m2 q2'' - m2 q2 q1'^2 + m2 g sin q1 = tau2\n\
                    \n\
                    solved for the accelerations by Cholesky factorisation of M.\n\
                    \n\
                    kinetic_energy   T = 1/2 q'^T M(q) q'\n\
                    potential_energy U = (m1 l1 + m2 q2) g sin q1\n\
                    energy           E = T + U\n\
                    power            P = q1' tau1 + q2' tau2 = dE/dt (M' - 2C is skew-symmetric: passivity)",
        parameter_source: "Laboratory-scale values chosen for this project: arm 1 a uniform rod of 1 kg and 1 m \
                           (centre of mass at l1 = 0.5 m, Izz1 = m1 (1 m)^2 / 12), arm 2 a uniform rod of 0.5 kg and \
                           0.4 m (Izz2 = m2 (0.4 m)^2 / 12), standard gravity 9.81 m/s2.",
    },
};

impl Lagrangian<COORDINATES, PARAMETERS> for Manipulator {
    /// Problem 4: T = 1/2 (m1 l1^2 + Izz1 + Izz2 + m2 q2^2) q1'^2 + 1/2 m2 q2'^2. Arm 2 turns
    /// with arm 1, so its inertia about its own centre adds to the rotation.
    fn mass_matrix<T: Scalar>(p: &[T; PARAMETERS], q: &[T; COORDINATES]) -> Matrix2<T> {
        let [m1, m2, l1, izz1, izz2, _g] = *p;
        let [_q1, q2] = *q;
        let rotation_inertia = m1 * l1 * l1 + izz1 + izz2 + m2 * q2 * q2;
        Matrix2::new(rotation_inertia, T::zero(), T::zero(), m2)
    }

    /// Problem 4: the centres of mass at heights l1 sin q1 and q2 sin q1.
    fn potential_energy<T: Scalar>(p: &[T; PARAMETERS], q: &[T; COORDINATES]) -> T {
        let [m1, m2, l1, _izz1, _izz2, g] = *p;
        let [q1, q2] = *q;
        (m1 * l1 + m2 * q2) * g * q1.sin()
    }

    /// Problem 4: tau1 acts on q1, tau2 on q2.
    fn generalized_forces<T: Scalar>(
        _p: &[T; PARAMETERS],
        _q: &[T; COORDINATES],
        u: &[T],
    ) -> Vector2<T> {
        let (joint_torque, slide_force) = (u[0], u[1]);
        Vector2::new(joint_torque, slide_force)
    }
}

impl Model for Manipulator {
    const DECLARATION: ModelDeclaration = DECLARATION;

    fn derivatives<T: Differentiable>(p: &[T], u: &[T], x: &[T], dx: &mut [T]) {
        lagrangian::state_derivatives::<Self, T, COORDINATES, PARAMETERS>(p, u, x, dx);
    }

    fn outputs<T: Scalar>(p: &[T], u: &[T], x: &[T], y: &mut [T]) {
        let energy = lagrangian::energy::<Self, T, COORDINATES, PARAMETERS>(p, x);
        y[0] = energy.kinetic;
        y[1] = energy.potential;
        y[2] = energy.total;
        y[3] = lagrangian::power::<Self, T, COORDINATES, PARAMETERS>(p, u, x);
    }
}

// The Lagrangian form's fixed sizes are the declaration's.
const _: () = assert!(DECLARATION.parameters.len() == PARAMETERS);
const _: () = assert!(DECLARATION.states.len() == 2 * COORDINATES);

fmu_core::export_fmi2!(Manipulator);
fmu_core::export_fmi3!(Manipulator);

#[cfg(test)]
mod tests {
    use super::*;
    use fmu_core::unpack;

    fn default_parameters() -> [f64; PARAMETERS] {
        unpack(&DECLARATION.parameter_starts())
    }

    /// Where the identities are checked: q1 over more than a turn, q2 through the joint.
    const CENTER: [f64; COORDINATES] = [0.0, 0.0];
    const SPREAD: [f64; COORDINATES] = [4.0, 2.0];
    const VELOCITY_SPREAD: [f64; COORDINATES] = [5.0, 3.0];

    fn random_states() -> Vec<([f64; COORDINATES], [f64; COORDINATES])> {
        lagrangian::sample_configurations(500, CENTER, SPREAD, VELOCITY_SPREAD)
    }

    #[test]
    fn declaration_is_consistent() {
        DECLARATION.check().unwrap();
    }

    #[test]
    fn mass_matrix_is_spd_and_m_dot_minus_2c_is_skew_symmetric_at_random_states() {
        lagrangian::check_identities::<Manipulator, COORDINATES, PARAMETERS>(
            &default_parameters(),
            CENTER,
            SPREAD,
            VELOCITY_SPREAD,
        )
        .unwrap();
    }

    #[test]
    fn christoffel_coriolis_matrix_equals_the_exercises_matrix_of_problem_4d() {
        let p = default_parameters();
        let m2 = p[1];
        for (q, dq) in random_states() {
            let at = lagrangian::configuration::<Manipulator, f64, COORDINATES, PARAMETERS>(&p, &q);
            let coriolis = at.coriolis_matrix(&Vector2::from(dq));
            let (q2, dq1, dq2) = (q[1], dq[0], dq[1]);
            let expected = Matrix2::new(m2 * q2 * dq2, m2 * q2 * dq1, -m2 * q2 * dq1, 0.0);
            assert!(
                (coriolis - expected).norm() <= 1e-13 * (1.0 + expected.norm()),
                "at q = {q:?}, q' = {dq:?}: C = {coriolis}, Problem 4d: {expected}"
            );
        }
    }

    #[test]
    fn accelerations_satisfy_the_exercises_equations_of_motion() {
        let p = default_parameters();
        let [m1, m2, l1, izz1, izz2, g] = p;
        let (x, u) = ([0.4, 0.7, -1.3, 0.6], [0.8, -0.3]);
        let [q1, q2, dq1, dq2] = x;
        let mut dx = [0.0; 4];
        Manipulator::derivatives(&p, &u, &x, &mut dx);
        let [_, _, ddq1, ddq2] = dx;
        let joint = (m1 * l1 * l1 + izz1 + izz2 + m2 * q2 * q2) * ddq1
            + 2.0 * m2 * q2 * dq2 * dq1
            + (m1 * l1 + m2 * q2) * g * q1.cos()
            - u[0];
        let slide = m2 * ddq2 - m2 * q2 * dq1 * dq1 + m2 * g * q1.sin() - u[1];
        assert!(
            joint.abs() < 1e-13 && slide.abs() < 1e-13,
            "residuals {joint:e}, {slide:e}"
        );
        assert_eq!(&dx[..2], &x[2..]);
    }

    #[test]
    fn power_output_is_the_rate_of_change_of_energy() {
        // dE/dt = dE/dx . dx/dt, with dE/dx by central differences of the energy output.
        let p = default_parameters();
        let (x, u) = ([0.4, 0.7, -1.3, 0.6], [0.8, -0.3]);
        let mut dx = [0.0; 4];
        Manipulator::derivatives(&p, &u, &x, &mut dx);
        let energy = |x: &[f64; 4]| {
            let mut y = [0.0; 4];
            Manipulator::outputs(&p, &u, x, &mut y);
            y
        };
        let h = 1e-6;
        let rate: f64 = (0..4)
            .map(|i| {
                let (mut plus, mut minus) = (x, x);
                plus[i] += h;
                minus[i] -= h;
                (energy(&plus)[2] - energy(&minus)[2]) / (2.0 * h) * dx[i]
            })
            .sum();
        let power = energy(&x)[3];
        assert!(
            (rate - power).abs() < 1e-7,
            "dE/dt = {rate}, power = {power}"
        );
    }
}
