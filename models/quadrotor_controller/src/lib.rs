//! Position and attitude controller for the quadrotor (NTNU TTK4130 exercise 10, Problems 2 and 3), in the structure
//! of Mellinger and Kumar, "Minimum snap trajectory generation and control for quadrotors",
//! ICRA 2011, the controller of the paper the exercise cites (Mellinger, Michael and Kumar, IJRR
//! 31(5), 2012):
//!
//! 1. the desired force from the position error, PD plus gravity feed-forward;
//! 2. the desired attitude from the direction of that force and the yaw setpoint;
//! 3. the moments from the attitude error on SO(3), e_R = 1/2 (R_des^T R - R^T R_des)^vee,
//!    and the angular-velocity error;
//! 4. rotor thrusts F1..F4 through the inverse of the quadrotor's force/torque map, and rotor
//!    torques T_i = k_M / k_F F_i.
//!
//! A controller FMU without states: the outputs follow the inputs (the plant's position,
//! velocity, R11..R33 and omega, read by name, and the setpoints) at once, so it has direct
//! feedthrough, which its ModelStructure declares.

use fmu_core::units::*;
use fmu_core::{
    unpack, Differentiable, Documentation, Experiment, Model, ModelDeclaration, Output, Real, Rule,
    Scalar,
};
use nalgebra::{Matrix3, Vector3};

pub struct QuadrotorController;

/// AscTec Hummingbird, as the Quadrotor's defaults (see the parameter source).
const MASS: f64 = 0.5;
const GRAVITY: f64 = 9.81;

const fn rotation_entry(name: &'static str, value_reference: u32, start: f64) -> Real {
    Real::finite(
        name,
        value_reference,
        DIMENSIONLESS,
        start,
        "Entry of R_b^i, body to inertial axes (from the plant)",
    )
}

pub const DECLARATION: ModelDeclaration = ModelDeclaration {
    name: "QuadrotorController",
    description: "Position and attitude controller for the quadrotor after Mellinger and Kumar: rotor thrusts and torques from position, attitude and yaw errors",
    parameters: &[
        Real::new("m", 0, KILOGRAM, MASS, Rule::Positive, "Mass of the vehicle (as in the plant)"),
        Real::new("g", 1, METRE_PER_SECOND2, GRAVITY, Rule::Positive, "Gravitational acceleration, along -z (as in the plant)"),
        Real::new("L", 2, METRE, 0.17, Rule::Positive, "Arm length (as in the plant)"),
        Real::new("rotor_torque_coefficient", 3, METRE, 1.36e-7 / 5.57e-6, Rule::Positive, "k_M / k_F: rotor reaction torque per unit thrust, T_i = k_M / k_F F_i"),
        Real::new("max_rotor_thrust", 4, NEWTON, 5.57e-6 * 1500.0 * 1500.0, Rule::Positive, "Largest thrust of one rotor; each F_i is limited to [0, max_rotor_thrust]"),
        Real::non_negative("kp_xy", 5, NEWTON_PER_METRE, 2.0, "Position gain, horizontal"),
        Real::non_negative("kd_xy", 6, NEWTON_SECOND_PER_METRE, 1.8, "Velocity gain, horizontal"),
        Real::non_negative("kp_z", 7, NEWTON_PER_METRE, 2.0, "Position gain, vertical"),
        Real::non_negative("kd_z", 8, NEWTON_SECOND_PER_METRE, 1.8, "Velocity gain, vertical"),
        Real::non_negative("kR_xy", 9, NEWTON_METRE_PER_RADIAN, 1.46, "Attitude gain, roll and pitch"),
        Real::non_negative("kw_xy", 10, NEWTON_METRE_SECOND_PER_RADIAN, 0.117, "Angular-velocity gain, roll and pitch"),
        Real::non_negative("kR_z", 11, NEWTON_METRE_PER_RADIAN, 0.7, "Attitude gain, yaw"),
        Real::non_negative("kw_z", 12, NEWTON_METRE_SECOND_PER_RADIAN, 0.11, "Angular-velocity gain, yaw"),
    ],
    inputs: &[
        Real::finite("x", 20, METRE, 0.0, "Position, inertial x (from the plant)"),
        Real::finite("y", 21, METRE, 0.0, "Position, inertial y (from the plant)"),
        Real::finite("z", 22, METRE, 0.0, "Position, inertial z, up (from the plant)"),
        Real::finite("vx", 23, METRE_PER_SECOND, 0.0, "Velocity, inertial x (from the plant)"),
        Real::finite("vy", 24, METRE_PER_SECOND, 0.0, "Velocity, inertial y (from the plant)"),
        Real::finite("vz", 25, METRE_PER_SECOND, 0.0, "Velocity, inertial z (from the plant)"),
        rotation_entry("R11", 26, 1.0),
        rotation_entry("R12", 27, 0.0),
        rotation_entry("R13", 28, 0.0),
        rotation_entry("R21", 29, 0.0),
        rotation_entry("R22", 30, 1.0),
        rotation_entry("R23", 31, 0.0),
        rotation_entry("R31", 32, 0.0),
        rotation_entry("R32", 33, 0.0),
        rotation_entry("R33", 34, 1.0),
        Real::finite("omega_x", 35, RADIAN_PER_SECOND, 0.0, "Angular velocity, body x (from the plant)"),
        Real::finite("omega_y", 36, RADIAN_PER_SECOND, 0.0, "Angular velocity, body y (from the plant)"),
        Real::finite("omega_z", 37, RADIAN_PER_SECOND, 0.0, "Angular velocity, body z (from the plant)"),
        Real::finite("x_ref", 38, METRE, 0.0, "Position setpoint, inertial x"),
        Real::finite("y_ref", 39, METRE, 0.0, "Position setpoint, inertial y"),
        Real::finite("z_ref", 40, METRE, 0.0, "Position setpoint, inertial z"),
        Real::finite("yaw_ref", 41, RADIAN, 0.0, "Yaw setpoint: the Z-X-Y Euler angle alpha of the plant"),
    ],
    states: &[],
    outputs: &[
        Output::calculated("F1", 50, NEWTON, "Thrust of rotor 1"),
        Output::calculated("F2", 51, NEWTON, "Thrust of rotor 2"),
        Output::calculated("F3", 52, NEWTON, "Thrust of rotor 3"),
        Output::calculated("F4", 53, NEWTON, "Thrust of rotor 4"),
        Output::calculated("T1", 54, NEWTON_METRE, "Reaction torque of rotor 1, k_M / k_F F1"),
        Output::calculated("T2", 55, NEWTON_METRE, "Reaction torque of rotor 2, k_M / k_F F2"),
        Output::calculated("T3", 56, NEWTON_METRE, "Reaction torque of rotor 3, k_M / k_F F3"),
        Output::calculated("T4", 57, NEWTON_METRE, "Reaction torque of rotor 4, k_M / k_F F4"),
    ],
    default_experiment: Experiment { start_time: 0.0, stop_time: 10.0, step_size: 0.005, tolerance: 1e-8 },
    documentation: Documentation {
        summary: "Position and attitude controller for the Quadrotor FMU (NTNU TTK4130 exercise 10, Problems 2 and 3) in the structure of \
                  Mellinger and Kumar (ICRA 2011; the controller of Mellinger, Michael and Kumar, IJRR 31(5), 2012): \
                  desired force from the position error, desired attitude from that force and the yaw setpoint, \
                  moments from the attitude error on SO(3), then rotor thrusts and torques through the quadrotor's \
                  force/torque map. No states: the outputs follow the inputs at once (direct feedthrough); a \
                  co-simulation master samples them at the communication step. Connect x..vz, R11..R33 and \
                  omega_x..omega_z to the Quadrotor outputs of the same names and F1..F4, T1..T4 to its inputs.",
        equations: "e_p = r - r_ref,  e_v = v   (setpoints held: r_ref' = 0)\n\
                    1. F_des = -Kp e_p - Kd e_v + m g e3,   Kp = diag(kp_xy, kp_xy, kp_z), Kd = diag(kd_xy, kd_xy, kd_z)\n\
                    \x20  u1 = F_des . (R e3)   (thrust along the body z axis it has now)\n\
                    2. z_des = F_des / |F_des|,  x_c = (cos yaw_ref, sin yaw_ref, 0)\n\
                    \x20  y_des = z_des x x_c / |z_des x x_c|,  x_des = y_des x z_des,  R_des = [x_des y_des z_des]\n\
                    3. e_R = 1/2 (R_des^T R - R^T R_des)^vee,  e_w = omega\n\
                    \x20  M = -K_R e_R - K_w e_w,   K_R = diag(kR_xy, kR_xy, kR_z), K_w = diag(kw_xy, kw_xy, kw_z)\n\
                    4. Problem 3, the map inverted, with k = k_M / k_F and T_i = k F_i:\n\
                    \x20  u1 = F1 + F2 + F3 + F4,  M1 = L (F2 - F4),  M2 = L (F3 - F1),  M3 = k (F1 - F2 + F3 - F4)\n\
                    \x20  F1 = (u1 + M3/k)/4 - M2/(2L),  F3 = (u1 + M3/k)/4 + M2/(2L)\n\
                    \x20  F2 = (u1 - M3/k)/4 + M1/(2L),  F4 = (u1 - M3/k)/4 - M1/(2L)\n\
                    \x20  each F_i limited to [0, max_rotor_thrust], then T_i = k F_i",
        parameter_source: "m, g, L: the Quadrotor's defaults, the AscTec Hummingbird (change both FMUs together). \
                           Rotor coefficients from RotorPy's Hummingbird parameters (rotorpy/vehicles/hummingbird_params.py): \
                           k_F = 5.57e-6 N/(rad/s)^2, k_M = 1.36e-7 N.m/(rad/s)^2, so k_M / k_F = 0.0244 m, and at \
                           the largest rotor speed 1500 rad/s one rotor gives k_F 1500^2 = 12.5 N. Gains: the position \
                           loop as m e'' + kd e' + kp e = 0 with natural frequency 2 rad/s and damping 0.9 (kp = m 2^2, \
                           kd = 2 0.9 2 m), which overshoots a step by 0.15 %; roll and pitch at 20 rad/s with damping \
                           0.8 (kR = Ixx 20^2, kw = 2 0.8 20 Ixx), yaw at 10 rad/s (kR = Izz 10^2, kw = 2 0.8 10 Izz), \
                           an order of magnitude faster than the position loop they serve.",
    },
};

/// The hat map's inverse: the vector of a skew-symmetric matrix.
fn vee<T: Scalar>(skew: &Matrix3<T>) -> Vector3<T> {
    Vector3::new(skew[(2, 1)], skew[(0, 2)], skew[(1, 0)])
}

/// Step 2: R_des from the direction of the desired force and the yaw setpoint. Where the
/// force points along x_c (a 90° tilt towards the yaw direction) the cross product vanishes,
/// and the desired body x axis is taken from y_c instead.
fn desired_attitude<T: Scalar>(desired_force: &Vector3<T>, yaw: T) -> Matrix3<T> {
    let force_norm = desired_force.norm();
    let z_des = if force_norm > T::constant(1e-9) {
        desired_force / force_norm
    } else {
        // No force asked for: keep the body upright rather than divide by zero.
        Vector3::z()
    };
    let x_c = Vector3::new(yaw.cos(), yaw.sin(), T::zero());
    let y_from_x_c = z_des.cross(&x_c);
    let (x_des, y_des) = if y_from_x_c.norm() > T::constant(1e-6) {
        let y_des = y_from_x_c.normalize();
        (y_des.cross(&z_des), y_des)
    } else {
        let y_c = Vector3::new(-yaw.sin(), yaw.cos(), T::zero());
        let x_des = y_c.cross(&z_des).normalize();
        (x_des, z_des.cross(&x_des))
    };
    Matrix3::from_columns(&[x_des, y_des, z_des])
}

/// Step 4: rotor thrusts from the collective thrust u1 and the body moments (Problem 3's map
/// inverted), each limited to what a rotor can give.
fn rotor_thrusts<T: Scalar>(p: &[T], collective_thrust: T, moments: &Vector3<T>) -> [T; 4] {
    let [_m, _g, arm_length, torque_coefficient, max_thrust] = unpack(p);
    let quarter = T::constant(0.25);
    let half = T::constant(0.5);
    let yaw_part = moments.z / torque_coefficient;
    let roll_part = moments.x / arm_length;
    let pitch_part = moments.y / arm_length;
    let unlimited = [
        quarter * (collective_thrust + yaw_part) - half * pitch_part,
        quarter * (collective_thrust - yaw_part) + half * roll_part,
        quarter * (collective_thrust + yaw_part) + half * pitch_part,
        quarter * (collective_thrust - yaw_part) - half * roll_part,
    ];
    // A rotor pushes, never pulls, and has a top speed.
    unlimited.map(|thrust| {
        if thrust < T::zero() {
            T::zero()
        } else if thrust > max_thrust {
            max_thrust
        } else {
            thrust
        }
    })
}

impl Model for QuadrotorController {
    const DECLARATION: ModelDeclaration = DECLARATION;

    fn derivatives<T: Differentiable>(_p: &[T], _u: &[T], _x: &[T], _dx: &mut [T]) {}

    fn outputs<T: Scalar>(p: &[T], u: &[T], _x: &[T], y: &mut [T]) {
        let [m, g, _l, torque_coefficient, _max, kp_xy, kd_xy, kp_z, kd_z, kr_xy, kw_xy, kr_z, kw_z] =
            unpack(p);
        let position = Vector3::from_column_slice(&u[0..3]);
        let velocity = Vector3::from_column_slice(&u[3..6]);
        // R11..R33 are row-major.
        let rotation = Matrix3::from_row_slice(&u[6..15]);
        let omega = Vector3::from_column_slice(&u[15..18]);
        let [x_ref, y_ref, z_ref, yaw_ref] = unpack(&u[18..]);

        // Step 1: desired force, PD on the position error plus gravity feed-forward.
        let position_error = position - Vector3::new(x_ref, y_ref, z_ref);
        let position_gain = Vector3::new(kp_xy, kp_xy, kp_z);
        let velocity_gain = Vector3::new(kd_xy, kd_xy, kd_z);
        let desired_force = -position_gain.component_mul(&position_error)
            - velocity_gain.component_mul(&velocity)
            + Vector3::z() * (m * g);
        let collective_thrust = desired_force.dot(&rotation.column(2));

        // Step 2: desired attitude; step 3: moments from the attitude error on SO(3).
        let desired = desired_attitude(&desired_force, yaw_ref);
        let attitude_error = vee(&(desired.transpose() * rotation - rotation.transpose() * desired))
            * T::constant(0.5);
        let attitude_gain = Vector3::new(kr_xy, kr_xy, kr_z);
        let rate_gain = Vector3::new(kw_xy, kw_xy, kw_z);
        let moments =
            -attitude_gain.component_mul(&attitude_error) - rate_gain.component_mul(&omega);

        // Step 4: rotor thrusts and their reaction torques.
        let thrusts = rotor_thrusts(p, collective_thrust, &moments);
        for i in 0..4 {
            y[i] = thrusts[i];
            y[4 + i] = torque_coefficient * thrusts[i];
        }
    }
}

fmu_core::export_fmi2!(QuadrotorController);
fmu_core::export_fmi3!(QuadrotorController);

#[cfg(test)]
mod tests {
    use super::*;

    fn parameters() -> Vec<f64> {
        DECLARATION.parameters.iter().map(|v| v.start).collect()
    }

    fn inputs() -> Vec<f64> {
        DECLARATION.inputs.iter().map(|v| v.start).collect()
    }

    fn outputs(u: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; 8];
        QuadrotorController::outputs(&parameters(), u, &[], &mut y);
        y
    }

    /// Problem 3: thrust, body moments from F1..F4 and T1..T4.
    fn force_and_torque(y: &[f64]) -> (f64, Vector3<f64>) {
        let (l, f, t) = (0.17, &y[..4], &y[4..]);
        let torque = Vector3::new(
            l * (f[1] - f[3]),
            l * (f[2] - f[0]),
            t[0] - t[1] + t[2] - t[3],
        );
        (f.iter().sum(), torque)
    }

    #[test]
    fn declaration_is_consistent() {
        DECLARATION.check().unwrap();
    }

    #[test]
    fn at_the_setpoint_each_rotor_carries_a_quarter_of_the_weight() {
        let y = outputs(&inputs());
        for thrust in &y[..4] {
            assert!((thrust - MASS * GRAVITY / 4.0).abs() < 1e-12, "{y:?}");
        }
        let (_, torque) = force_and_torque(&y);
        assert!(torque.norm() < 1e-15);
    }

    #[test]
    fn below_the_setpoint_it_climbs_without_tilting() {
        let mut u = inputs();
        u[20] = 1.0; // z_ref 1 m above
        let (thrust, torque) = force_and_torque(&outputs(&u));
        assert!((thrust - (MASS * GRAVITY + 2.0 * 1.0)).abs() < 1e-12);
        assert!(torque.norm() < 1e-12);
    }

    #[test]
    fn a_setpoint_ahead_in_x_pitches_the_nose_down_about_body_y() {
        // To accelerate along +x the thrust tilts towards +x: a positive rotation about y.
        // (A small step: a large one saturates rotor 1 at zero thrust.)
        let mut u = inputs();
        u[18] = 0.1;
        let (_, torque) = force_and_torque(&outputs(&u));
        assert!(
            torque.y > 0.0 && torque.x.abs() < 1e-12 && torque.z.abs() < 1e-12,
            "{torque}"
        );
    }

    #[test]
    fn moments_equal_minus_gains_times_errors_through_the_rotor_map() {
        // A yaw error only: R = R_z(0.1), yaw_ref 0; the yaw moment is -kR_z e_R,z, e_R,z = sin 0.1.
        let (s, c) = (0.1f64.sin(), 0.1f64.cos());
        let mut u = inputs();
        u[6..15].copy_from_slice(&[c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0]);
        u[17] = 0.2; // omega_z
        let (thrust, torque) = force_and_torque(&outputs(&u));
        assert!((thrust - MASS * GRAVITY).abs() < 1e-12);
        assert!(
            (torque.z - (-0.7 * s - 0.11 * 0.2)).abs() < 1e-12,
            "{torque}"
        );
    }

    #[test]
    fn rotor_thrusts_stay_within_zero_and_the_rotor_limit() {
        let mut u = inputs();
        u[17] = 1e3; // a wild yaw rate asks for negative thrusts on two rotors
        u[20] = 1e3; // and a far setpoint for more than a rotor gives
        let y = outputs(&u);
        for thrust in &y[..4] {
            assert!((0.0..=12.5325).contains(thrust), "{y:?}");
        }
    }
}
