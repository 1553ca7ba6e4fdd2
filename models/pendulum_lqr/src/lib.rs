//! LQR state feedback for the double inverted pendulum on a cart (NTNU TTK4130 exercise 10, Problem 1).
//!
//! A controller FMU without states: its output `tau` is computed from its inputs (the plant's
//! states, read by name: `q1` .. `dq3`, and the reference cart position `q1_ref`) and its
//! parameters (the gains and the force limit) at the instant they are read, so it has direct
//! feedthrough, which its ModelStructure declares. A co-simulation master samples it at the
//! communication step and holds `tau` over the step.
//!
//! The default gains are an LQR design on the exercise's linearisation at the upright
//! equilibrium, computed by `tests/support/pendulum_lqr_design.py` (weights and method documented
//! there and in the FMU's documentation); a test keeps these defaults equal to what the
//! script computes.

use fmu_core::units::*;
use fmu_core::{
    unpack, Differentiable, Documentation, Experiment, Model, ModelDeclaration, Output, Real, Rule,
    Scalar,
};

pub struct PendulumLqr;

pub const DECLARATION: ModelDeclaration = ModelDeclaration {
    name: "PendulumLqr",
    description: "LQR state feedback tau = -K (x - x_ref) with saturation for the double inverted pendulum on a cart",
    parameters: &[
        // tests/support/pendulum_lqr_design.py: Q = diag(1000, 100, 100, 10, 0, 0), R = 0.1.
        Real::finite("k_q1", 0, NEWTON_PER_METRE, 100.00000000011596, "Gain on the cart position error"),
        Real::finite("k_q2", 1, NEWTON_PER_RADIAN, 2316.8727235721963, "Gain on the angle of the first rod"),
        Real::finite("k_q3", 2, NEWTON_PER_RADIAN, -1751.660686600385, "Gain on the angle of the second rod"),
        Real::finite("k_dq1", 3, NEWTON_SECOND_PER_METRE, 109.10170109538228, "Gain on the cart velocity"),
        Real::finite("k_dq2", 4, NEWTON_SECOND_PER_RADIAN, 573.4167473173397, "Gain on the angular velocity of the first rod"),
        Real::finite("k_dq3", 5, NEWTON_SECOND_PER_RADIAN, -353.2543702919452, "Gain on the angular velocity of the second rod"),
        Real::new("tau_max", 6, NEWTON, 100.0, Rule::Positive, "Saturation: the largest force magnitude the actuator delivers"),
    ],
    inputs: &[
        Real::finite("q1", 10, METRE, 0.0, "Cart position (from the plant)"),
        Real::finite("q2", 11, RADIAN, 0.0, "Angle of the first rod from the upward vertical (from the plant)"),
        Real::finite("q3", 12, RADIAN, 0.0, "Angle of the second rod from the upward vertical (from the plant)"),
        Real::finite("dq1", 13, METRE_PER_SECOND, 0.0, "Cart velocity (from the plant)"),
        Real::finite("dq2", 14, RADIAN_PER_SECOND, 0.0, "Angular velocity of the first rod (from the plant)"),
        Real::finite("dq3", 15, RADIAN_PER_SECOND, 0.0, "Angular velocity of the second rod (from the plant)"),
        Real::finite("q1_ref", 16, METRE, 0.0, "Reference cart position"),
    ],
    states: &[],
    outputs: &[Output::calculated("tau", 20, NEWTON, "Horizontal force on the cart, -K (x - x_ref) limited to [-tau_max, tau_max]")],
    default_experiment: Experiment { start_time: 0.0, stop_time: 10.0, step_size: 0.005, tolerance: 1e-8 },
    documentation: Documentation {
        summary: "State feedback for the cart with two inverted pendulums (NTNU TTK4130 exercise 10, Problem 1): tau = -K (x - x_ref), \
                  x = (q1, q2, q3, dq1, dq2, dq3), x_ref = (q1_ref, 0, 0, 0, 0, 0), limited to +-tau_max. No states: \
                  the output follows the inputs at once (direct feedthrough); a co-simulation master samples it at \
                  the communication step. Connect q1..dq3 to the DoubleInvertedPendulum outputs of the same names and \
                  tau to its input tau.",
        equations: "e   = (q1 - q1_ref, q2, q3, dq1, dq2, dq3)\n\
                    tau = clamp(-(k_q1 e1 + k_q2 e2 + k_q3 e3 + k_dq1 e4 + k_dq2 e5 + k_dq3 e6), -tau_max, tau_max)",
        parameter_source: "Continuous-time LQR on the linearisation at the upright equilibrium (q2 = q3 = 0, q' = 0) of \
                           M(q) q'' = f with the plant's default parameters (m1 = 1 kg, m2 = m3 = 0.2 kg, l2 = 0.6 m, \
                           l3 = 0.4 m, g = 9.81 m/s2): M0 q'' = diag(0, m2 g l2, m3 g l3) q + (1, 0, 0) tau, \
                           weights Q = diag(1000, 100, 100, 10, 0, 0) (SI units of x squared) and R = 0.1 N^-2, \
                           K = R^-1 B^T P with P from scipy.linalg.solve_continuous_are (tests/support/pendulum_lqr_design.py). \
                           Closed-loop poles -10.36 +- 6.16i, -4.35 +- 0.47i, -3.56 +- 1.32i 1/s. From q2 = q3 = 0.1 rad at q1_ref = 0 \
                           the peak force is about 57 N, inside tau_max = 100 N. The rods must differ in length: with \
                           equal lengths the linearisation is not controllable.",
    },
};

/// The feedback of the controller's declaration: tau = -K (x - x_ref), saturated.
pub fn cart_force<T: Scalar>(p: &[T], u: &[T]) -> T {
    let [k_q1, k_q2, k_q3, k_dq1, k_dq2, k_dq3, tau_max] = unpack(p);
    let [q1, q2, q3, dq1, dq2, dq3, q1_ref] = unpack(u);
    let cart_error = q1 - q1_ref;
    let unlimited =
        -(k_q1 * cart_error + k_q2 * q2 + k_q3 * q3 + k_dq1 * dq1 + k_dq2 * dq2 + k_dq3 * dq3);
    // The actuator limit: a force the cart's drive cannot deliver is clipped, not scaled.
    if unlimited > tau_max {
        tau_max
    } else if unlimited < -tau_max {
        -tau_max
    } else {
        unlimited
    }
}

impl Model for PendulumLqr {
    const DECLARATION: ModelDeclaration = DECLARATION;

    fn derivatives<T: Differentiable>(_p: &[T], _u: &[T], _x: &[T], _dx: &mut [T]) {}

    fn outputs<T: Scalar>(p: &[T], u: &[T], _x: &[T], y: &mut [T]) {
        y[0] = cart_force(p, u);
    }
}

fmu_core::export_fmi2!(PendulumLqr);
fmu_core::export_fmi3!(PendulumLqr);

#[cfg(test)]
mod tests {
    use super::*;

    fn defaults() -> Vec<f64> {
        DECLARATION.parameters.iter().map(|v| v.start).collect()
    }

    #[test]
    fn declaration_is_consistent() {
        DECLARATION.check().unwrap();
    }

    #[test]
    fn force_is_minus_gain_times_error_inside_the_limit() {
        let p = defaults();
        let u = [0.31, 0.002, -0.001, 0.05, -0.01, 0.02, 0.3];
        // e = (0.01, 0.002, -0.001, 0.05, -0.01, 0.02): -K e with the gains of
        // tests/support/pendulum_lqr_design.py, summed outside Rust.
        let expected: f64 = -0.04123630950274926;
        assert!(
            expected.abs() < p[6],
            "the test point must be inside the limit"
        );
        assert!((cart_force(&p, &u) - expected).abs() < 1e-12);
    }

    #[test]
    fn force_saturates_at_plus_and_minus_tau_max() {
        let p = defaults();
        // k_q1 > 0: a cart far right of its reference is pulled left, and the other way round.
        let far_right_of_reference = [10.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let far_left_of_reference = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 10.0];
        assert_eq!(cart_force(&p, &far_right_of_reference), -p[6]);
        assert_eq!(cart_force(&p, &far_left_of_reference), p[6]);
    }
}
