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
    lagrangian, Differentiable, Documentation, Experiment, Lagrangian, Model, Output, Real, Rule,
    Scalar, State,
};
use nalgebra::{Matrix2, Vector2};

pub struct Manipulator;

/// The generalized coordinates q = (q1, q2).
pub const COORDINATES: usize = 2;

fmu_core::declare_model! {
    Manipulator {
        description: "Rotational-prismatic manipulator in a vertical plane: a rotating arm and an arm sliding along it",
        parameters: {
            m1: Real::new(KILOGRAM, 1.0, Rule::Positive, "Mass of arm 1"),
            m2: Real::new(KILOGRAM, 0.5, Rule::Positive, "Mass of arm 2"),
            l1: Real::new(METRE, 0.5, Rule::Positive, "Distance from the joint to the centre of mass of arm 1"),
            Izz1: Real::new(KILOGRAM_METRE2, 1.0 / 12.0, Rule::Positive, "Moment of inertia of arm 1 about its centre of mass"),
            Izz2: Real::new(KILOGRAM_METRE2, 0.5 * 0.4 * 0.4 / 12.0, Rule::Positive, "Moment of inertia of arm 2 about its centre of mass"),
            g: Real::new(METRE_PER_SECOND2, 9.81, Rule::Positive, "Gravitational acceleration (along -y of the base frame)"),
        },
        inputs @ 10: {
            tau1: Real::new(NEWTON_METRE, 0.0, Rule::Finite, "Torque at the joint of arm 1"),
            tau2: Real::new(NEWTON, 0.0, Rule::Finite, "Force on arm 2 along arm 1"),
        },
        states @ 20, derivatives @ +10: {
            q1: State::exact(RADIAN, 0.0, "Angle of arm 1 from the base x axis"),
            q2: State::exact(METRE, 0.6, "Distance from the joint to the centre of mass of arm 2"),
            dq1: State::exact(RADIAN_PER_SECOND, 0.0, "Angular velocity of arm 1"),
            dq2: State::exact(METRE_PER_SECOND, 0.0, "Sliding velocity of arm 2"),
        },
        outputs @ 40: {
            kinetic_energy: Output::calculated(JOULE, "Kinetic energy T = 1/2 q'^T M(q) q'"),
            potential_energy: Output::calculated(JOULE, "Potential energy U = (m1 l1 + m2 q2) g sin q1"),
            energy: Output::calculated(JOULE, "Total energy T + U"),
            power: Output::calculated(WATT, "Power of the inputs dq1 tau1 + dq2 tau2 (= dE/dt)"),
        },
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
    }
}

impl Lagrangian<COORDINATES> for Manipulator {
    /// Problem 4: T = 1/2 (m1 l1^2 + Izz1 + Izz2 + m2 q2^2) q1'^2 + 1/2 m2 q2'^2. Arm 2 turns
    /// with arm 1, so its inertia about its own centre adds to the rotation.
    fn mass_matrix<T: Scalar>(p: &Parameters<T>, q: &States<T>) -> Matrix2<T> {
        let Parameters { m1, m2, l1, Izz1: izz1, Izz2: izz2, .. } = *p;
        let States { q2, .. } = *q;
        let rotation_inertia = m1 * l1 * l1 + izz1 + izz2 + m2 * q2 * q2;
        Matrix2::new(rotation_inertia, T::zero(), T::zero(), m2)
    }

    /// Problem 4: the centres of mass at heights l1 sin q1 and q2 sin q1.
    fn potential_energy<T: Scalar>(p: &Parameters<T>, q: &States<T>) -> T {
        let Parameters { m1, m2, l1, g, .. } = *p;
        let States { q1, q2, .. } = *q;
        (m1 * l1 + m2 * q2) * g * q1.sin()
    }

    /// Problem 4: tau1 acts on q1, tau2 on q2.
    fn generalized_forces<T: Scalar>(
        _p: &Parameters<T>,
        _q: &States<T>,
        u: &Inputs<T>,
    ) -> Vector2<T> {
        Vector2::new(u.tau1, u.tau2)
    }
}

impl Model for Manipulator {
    fn derivatives<T: Differentiable>(
        p: &Parameters<T>,
        u: &Inputs<T>,
        x: &States<T>,
        dx: &mut States<T>,
    ) {
        lagrangian::state_derivatives::<Self, T, COORDINATES>(p, u, x, dx);
    }

    fn outputs<T: Scalar>(p: &Parameters<T>, u: &Inputs<T>, x: &States<T>, y: &mut Outputs<T>) {
        let energy = lagrangian::energy::<Self, T, COORDINATES>(p, x);
        y.kinetic_energy = energy.kinetic;
        y.potential_energy = energy.potential;
        y.energy = energy.total;
        y.power = lagrangian::power::<Self, T, COORDINATES>(p, u, x);
    }
}

fmu_core::export_fmi2!(Manipulator);
fmu_core::export_fmi3!(Manipulator);

#[cfg(test)]
mod tests {
    use super::*;
    use fmu_core::View;

    /// Where the identities are checked: q1 over more than a turn, q2 through the joint.
    const CENTER: [f64; COORDINATES] = [0.0, 0.0];
    const SPREAD: [f64; COORDINATES] = [4.0, 2.0];
    const VELOCITY_SPREAD: [f64; COORDINATES] = [5.0, 3.0];

    fn random_states() -> Vec<States<f64>> {
        lagrangian::sample_configurations(500, CENTER, SPREAD, VELOCITY_SPREAD)
            .iter()
            .map(|(q, dq)| lagrangian::state::<Manipulator, COORDINATES>(q, dq))
            .collect()
    }

    #[test]
    fn declaration_is_consistent() {
        DECLARATION.check().unwrap();
    }

    #[test]
    fn mass_matrix_is_spd_and_m_dot_minus_2c_is_skew_symmetric_at_random_states() {
        lagrangian::check_identities::<Manipulator, COORDINATES>(
            &Parameters::START,
            CENTER,
            SPREAD,
            VELOCITY_SPREAD,
        )
        .unwrap();
    }

    #[test]
    fn christoffel_coriolis_matrix_equals_the_exercises_matrix_of_problem_4d() {
        let p = Parameters::START;
        let m2 = p.m2;
        for x in random_states() {
            let at = lagrangian::configuration::<Manipulator, f64, COORDINATES>(&p, &x);
            let coriolis = at.coriolis_matrix(&Vector2::new(x.dq1, x.dq2));
            let States { q2, dq1, dq2, .. } = x;
            let expected = Matrix2::new(m2 * q2 * dq2, m2 * q2 * dq1, -m2 * q2 * dq1, 0.0);
            assert!(
                (coriolis - expected).norm() <= 1e-13 * (1.0 + expected.norm()),
                "at {x:?}: C = {coriolis}, Problem 4d: {expected}"
            );
        }
    }

    const X: States<f64> = States { q1: 0.4, q2: 0.7, dq1: -1.3, dq2: 0.6 };
    const U: Inputs<f64> = Inputs { tau1: 0.8, tau2: -0.3 };

    #[test]
    fn accelerations_satisfy_the_exercises_equations_of_motion() {
        let p = Parameters::START;
        let Parameters { m1, m2, l1, Izz1: izz1, Izz2: izz2, g } = p;
        let States { q1, q2, dq1, dq2 } = X;
        let mut dx = States::default();
        Manipulator::derivatives(&p, &U, &X, &mut dx);
        let (ddq1, ddq2) = (dx.dq1, dx.dq2);
        let joint = (m1 * l1 * l1 + izz1 + izz2 + m2 * q2 * q2) * ddq1
            + 2.0 * m2 * q2 * dq2 * dq1
            + (m1 * l1 + m2 * q2) * g * q1.cos()
            - U.tau1;
        let slide = m2 * ddq2 - m2 * q2 * dq1 * dq1 + m2 * g * q1.sin() - U.tau2;
        assert!(joint.abs() < 1e-13 && slide.abs() < 1e-13, "residuals {joint:e}, {slide:e}");
        assert_eq!((dx.q1, dx.q2), (X.dq1, X.dq2));
    }

    #[test]
    fn power_output_is_the_rate_of_change_of_energy() {
        // dE/dt = dE/dx . dx/dt, with dE/dx by central differences of the energy output.
        let p = Parameters::START;
        let mut dx = States::default();
        Manipulator::derivatives(&p, &U, &X, &mut dx);
        let outputs = |x: &States<f64>| {
            let mut y = Outputs::default();
            Manipulator::outputs(&p, &U, x, &mut y);
            y
        };
        let h = 1e-6;
        let rate: f64 = (0..4)
            .map(|i| {
                let (mut plus, mut minus) = (X, X);
                plus.as_mut_slice()[i] += h;
                minus.as_mut_slice()[i] -= h;
                (outputs(&plus).energy - outputs(&minus).energy) / (2.0 * h) * dx.as_slice()[i]
            })
            .sum();
        let power = outputs(&X).power;
        assert!((rate - power).abs() < 1e-7, "dE/dt = {rate}, power = {power}");
    }
}
