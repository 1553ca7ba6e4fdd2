//! PD control with gravity compensation for the rotational–prismatic manipulator (NTNU
//! TTK4130 exercise 10, Problem 4).
//!
//! A controller FMU without states: `tau1` and `tau2` follow its inputs (the plant's joint
//! positions and velocities, read by name, and the joint setpoints) at once, so it has direct
//! feedthrough, which its ModelStructure declares. With the plant's own gravity term
//! cancelled, the PD law makes the setpoint globally asymptotically stable (Takegaki and
//! Arimoto, 1981): V = T + 1/2 e^T Kp e has V' = -q'^T Kd q' <= 0.

use fmu_core::units::*;
use fmu_core::{
    unpack, Differentiable, Documentation, Experiment, Model, ModelDeclaration, Output, Real, Rule,
    Scalar,
};

pub struct ManipulatorPd;

pub const DECLARATION: ModelDeclaration = ModelDeclaration {
    name: "ManipulatorPd",
    description: "PD control with gravity compensation for the rotational-prismatic manipulator",
    parameters: &[
        // The plant's parameters that its gravity term needs, with the plant's defaults.
        Real::new("m1", 0, KILOGRAM, 1.0, Rule::Positive, "Mass of arm 1 (as in the plant)"),
        Real::new("m2", 1, KILOGRAM, 0.5, Rule::Positive, "Mass of arm 2 (as in the plant)"),
        Real::new("l1", 2, METRE, 0.5, Rule::Positive, "Distance from the joint to the centre of mass of arm 1 (as in the plant)"),
        Real::new("g", 3, METRE_PER_SECOND2, 9.81, Rule::Positive, "Gravitational acceleration (as in the plant)"),
        Real::new("kp_q1", 4, NEWTON_METRE_PER_RADIAN, 10.0, Rule::Positive, "Proportional gain of the joint"),
        Real::new("kd_q1", 5, NEWTON_METRE_SECOND_PER_RADIAN, 5.0, Rule::Positive, "Derivative gain of the joint"),
        Real::new("kp_q2", 6, NEWTON_PER_METRE, 10.0, Rule::Positive, "Proportional gain of the slide"),
        Real::new("kd_q2", 7, NEWTON_SECOND_PER_METRE, 5.0, Rule::Positive, "Derivative gain of the slide"),
    ],
    inputs: &[
        Real::finite("q1", 10, RADIAN, 0.0, "Angle of arm 1 from the base x axis (from the plant)"),
        Real::finite("q2", 11, METRE, 0.6, "Distance from the joint to the centre of mass of arm 2 (from the plant)"),
        Real::finite("dq1", 12, RADIAN_PER_SECOND, 0.0, "Angular velocity of arm 1 (from the plant)"),
        Real::finite("dq2", 13, METRE_PER_SECOND, 0.0, "Sliding velocity of arm 2 (from the plant)"),
        Real::finite("q1_ref", 14, RADIAN, 0.0, "Setpoint of the joint angle"),
        Real::finite("q2_ref", 15, METRE, 0.6, "Setpoint of the slide position"),
    ],
    states: &[],
    outputs: &[
        Output::calculated("tau1", 20, NEWTON_METRE, "Joint torque: kp_q1 (q1_ref - q1) - kd_q1 dq1 + (m1 l1 + m2 q2) g cos q1"),
        Output::calculated("tau2", 21, NEWTON, "Slide force: kp_q2 (q2_ref - q2) - kd_q2 dq2 + m2 g sin q1"),
    ],
    default_experiment: Experiment { start_time: 0.0, stop_time: 5.0, step_size: 0.005, tolerance: 1e-8 },
    documentation: Documentation {
        summary: "PD control with gravity compensation for the manipulator of NTNU TTK4130 exercise 10, Problem 4: arm 1 rotates about a \
                  fixed joint (q1), arm 2 slides along it (q2). No states: the outputs follow the inputs at once (direct \
                  feedthrough); a co-simulation master samples them at the communication step. Connect q1, q2, dq1, \
                  dq2 to the Manipulator outputs of the same names and tau1, tau2 to its inputs.",
        equations: "Problem 4, the gravity term of the plant: g(q) = dU/dq, U = (m1 l1 + m2 q2) g sin q1:\n\
                    \x20 g1 = (m1 l1 + m2 q2) g cos q1,  g2 = m2 g sin q1\n\
                    PD with gravity compensation:\n\
                    \x20 tau1 = kp_q1 (q1_ref - q1) - kd_q1 dq1 + g1\n\
                    \x20 tau2 = kp_q2 (q2_ref - q2) - kd_q2 dq2 + g2",
        parameter_source: "m1, m2, l1, g: the Manipulator's defaults (change both FMUs together). Gains: each joint as a \
                           mass-spring-damper about the setpoint, I(q2) e'' + kd e' + kp e = 0, with the inertias at the \
                           start (I = m1 l1^2 + Izz1 + Izz2 + m2 q2^2 = 0.52 kg.m2 at q2 = 0.6 m, m2 = 0.5 kg): \
                           kp_q1 = 10 N.m/rad, kd_q1 = 5 N.m.s/rad give 4.4 rad/s at damping 1.1; kp_q2 = 10 N/m, \
                           kd_q2 = 5 N.s/m give 4.5 rad/s at damping 1.1. Over-damped, so a setpoint step is reached \
                           without overshoot in about 2 s.",
    },
};

/// Problem 4: the plant's gravity term g(q) = dU/dq with U = (m1 l1 + m2 q2) g sin q1.
pub fn gravity_term<T: Scalar>(p: &[T], q1: T, q2: T) -> [T; 2] {
    let [m1, m2, l1, g] = unpack(p);
    [(m1 * l1 + m2 * q2) * g * q1.cos(), m2 * g * q1.sin()]
}

impl Model for ManipulatorPd {
    const DECLARATION: ModelDeclaration = DECLARATION;

    fn derivatives<T: Differentiable>(_p: &[T], _u: &[T], _x: &[T], _dx: &mut [T]) {}

    fn outputs<T: Scalar>(p: &[T], u: &[T], _x: &[T], y: &mut [T]) {
        let [_m1, _m2, _l1, _g, kp_q1, kd_q1, kp_q2, kd_q2] = unpack(p);
        let [q1, q2, dq1, dq2, q1_ref, q2_ref] = unpack(u);
        let [gravity_q1, gravity_q2] = gravity_term(p, q1, q2);
        y[0] = kp_q1 * (q1_ref - q1) - kd_q1 * dq1 + gravity_q1;
        y[1] = kp_q2 * (q2_ref - q2) - kd_q2 * dq2 + gravity_q2;
    }
}

fmu_core::export_fmi2!(ManipulatorPd);
fmu_core::export_fmi3!(ManipulatorPd);

#[cfg(test)]
mod tests {
    use super::*;

    fn outputs(u: &[f64]) -> [f64; 2] {
        let p: Vec<f64> = DECLARATION.parameters.iter().map(|v| v.start).collect();
        let mut y = [0.0; 2];
        ManipulatorPd::outputs(&p, u, &[], &mut y);
        y
    }

    #[test]
    fn declaration_is_consistent() {
        DECLARATION.check().unwrap();
    }

    #[test]
    fn at_the_setpoint_and_at_rest_the_outputs_hold_the_arms_against_gravity() {
        let (q1, q2) = (0.7, 0.45);
        let [tau1, tau2] = outputs(&[q1, q2, 0.0, 0.0, q1, q2]);
        // (m1 l1 + m2 q2) g cos q1 and m2 g sin q1 with the defaults.
        assert!((tau1 - (1.0 * 0.5 + 0.5 * q2) * 9.81 * q1.cos()).abs() < 1e-12);
        assert!((tau2 - 0.5 * 9.81 * q1.sin()).abs() < 1e-12);
    }

    #[test]
    fn errors_and_velocities_act_through_the_pd_gains() {
        let at_rest = outputs(&[0.2, 0.5, 0.0, 0.0, 0.2, 0.5]);
        let moved = outputs(&[0.2, 0.5, 0.3, -0.1, 0.25, 0.7]);
        assert!((moved[0] - at_rest[0] - (10.0 * 0.05 - 5.0 * 0.3)).abs() < 1e-12);
        assert!((moved[1] - at_rest[1] - (10.0 * 0.2 + 5.0 * 0.1)).abs() < 1e-12);
    }
}
