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
use fmu_core::{Documentation, Experiment, Model, Output, Real, Rule, Scalar};
use nalgebra::{Matrix3, Vector3};

pub struct QuadrotorController;

/// AscTec Hummingbird, as the Quadrotor's defaults (see the parameter source).
const MASS: f64 = 0.5;
const GRAVITY: f64 = 9.81;

const fn rotation_entry(start: f64) -> Real {
    Real::finite(DIMENSIONLESS, start, "Entry of R_b^i, body to inertial axes (from the plant)")
}

fmu_core::declare_model! {
    QuadrotorController {
        description: "Position and attitude controller for the quadrotor after Mellinger and Kumar: rotor thrusts and torques from position, attitude and yaw errors",
        parameters: {
            m: Real::new(KILOGRAM, MASS, Rule::Positive, "Mass of the vehicle (as in the plant)"),
            g: Real::new(METRE_PER_SECOND2, GRAVITY, Rule::Positive, "Gravitational acceleration, along -z (as in the plant)"),
            L: Real::new(METRE, 0.17, Rule::Positive, "Arm length (as in the plant)"),
            rotor_torque_coefficient: Real::new(METRE, 1.36e-7 / 5.57e-6, Rule::Positive, "k_M / k_F: rotor reaction torque per unit thrust, T_i = k_M / k_F F_i"),
            max_rotor_thrust: Real::new(NEWTON, 5.57e-6 * 1500.0 * 1500.0, Rule::Positive, "Largest thrust of one rotor; each F_i is limited to [0, max_rotor_thrust]"),
            kp_xy: Real::non_negative(NEWTON_PER_METRE, 2.0, "Position gain, horizontal"),
            kd_xy: Real::non_negative(NEWTON_SECOND_PER_METRE, 1.8, "Velocity gain, horizontal"),
            kp_z: Real::non_negative(NEWTON_PER_METRE, 2.0, "Position gain, vertical"),
            kd_z: Real::non_negative(NEWTON_SECOND_PER_METRE, 1.8, "Velocity gain, vertical"),
            kR_xy: Real::non_negative(NEWTON_METRE_PER_RADIAN, 1.46, "Attitude gain, roll and pitch"),
            kw_xy: Real::non_negative(NEWTON_METRE_SECOND_PER_RADIAN, 0.117, "Angular-velocity gain, roll and pitch"),
            kR_z: Real::non_negative(NEWTON_METRE_PER_RADIAN, 0.7, "Attitude gain, yaw"),
            kw_z: Real::non_negative(NEWTON_METRE_SECOND_PER_RADIAN, 0.11, "Angular-velocity gain, yaw"),
        },
        inputs @ 20: {
            x: Real::finite(METRE, 0.0, "Position, inertial x (from the plant)"),
            y: Real::finite(METRE, 0.0, "Position, inertial y (from the plant)"),
            z: Real::finite(METRE, 0.0, "Position, inertial z, up (from the plant)"),
            vx: Real::finite(METRE_PER_SECOND, 0.0, "Velocity, inertial x (from the plant)"),
            vy: Real::finite(METRE_PER_SECOND, 0.0, "Velocity, inertial y (from the plant)"),
            vz: Real::finite(METRE_PER_SECOND, 0.0, "Velocity, inertial z (from the plant)"),
            R11: rotation_entry(1.0),
            R12: rotation_entry(0.0),
            R13: rotation_entry(0.0),
            R21: rotation_entry(0.0),
            R22: rotation_entry(1.0),
            R23: rotation_entry(0.0),
            R31: rotation_entry(0.0),
            R32: rotation_entry(0.0),
            R33: rotation_entry(1.0),
            omega_x: Real::finite(RADIAN_PER_SECOND, 0.0, "Angular velocity, body x (from the plant)"),
            omega_y: Real::finite(RADIAN_PER_SECOND, 0.0, "Angular velocity, body y (from the plant)"),
            omega_z: Real::finite(RADIAN_PER_SECOND, 0.0, "Angular velocity, body z (from the plant)"),
            x_ref: Real::finite(METRE, 0.0, "Position setpoint, inertial x"),
            y_ref: Real::finite(METRE, 0.0, "Position setpoint, inertial y"),
            z_ref: Real::finite(METRE, 0.0, "Position setpoint, inertial z"),
            yaw_ref: Real::finite(RADIAN, 0.0, "Yaw setpoint: the Z-X-Y Euler angle alpha of the plant"),
        },
        outputs @ 50: {
            F1: Output::calculated(NEWTON, "Thrust of rotor 1"),
            F2: Output::calculated(NEWTON, "Thrust of rotor 2"),
            F3: Output::calculated(NEWTON, "Thrust of rotor 3"),
            F4: Output::calculated(NEWTON, "Thrust of rotor 4"),
            T1: Output::calculated(NEWTON_METRE, "Reaction torque of rotor 1, k_M / k_F F1"),
            T2: Output::calculated(NEWTON_METRE, "Reaction torque of rotor 2, k_M / k_F F2"),
            T3: Output::calculated(NEWTON_METRE, "Reaction torque of rotor 3, k_M / k_F F3"),
            T4: Output::calculated(NEWTON_METRE, "Reaction torque of rotor 4, k_M / k_F F4"),
        },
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
    }
}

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
fn rotor_thrusts<T: Scalar>(
    p: &Parameters<T>,
    collective_thrust: T,
    moments: &Vector3<T>,
) -> [T; 4] {
    let (arm_length, torque_coefficient, max_thrust) =
        (p.L, p.rotor_torque_coefficient, p.max_rotor_thrust);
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
    fn outputs<T: Scalar>(p: &Parameters<T>, u: &Inputs<T>, _x: &States<T>, y: &mut Outputs<T>) {
        let Parameters {
            m,
            g,
            kp_xy,
            kd_xy,
            kp_z,
            kd_z,
            kR_xy: kr_xy,
            kw_xy,
            kR_z: kr_z,
            kw_z,
            ..
        } = *p;
        let position = Vector3::new(u.x, u.y, u.z);
        let velocity = Vector3::new(u.vx, u.vy, u.vz);
        #[rustfmt::skip]
        let rotation = Matrix3::new(
            u.R11, u.R12, u.R13,
            u.R21, u.R22, u.R23,
            u.R31, u.R32, u.R33,
        );
        let omega = Vector3::new(u.omega_x, u.omega_y, u.omega_z);
        let Inputs { x_ref, y_ref, z_ref, yaw_ref, .. } = *u;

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
        let [f1, f2, f3, f4] = rotor_thrusts(p, collective_thrust, &moments);
        let k = p.rotor_torque_coefficient;
        (y.F1, y.F2, y.F3, y.F4) = (f1, f2, f3, f4);
        (y.T1, y.T2, y.T3, y.T4) = (k * f1, k * f2, k * f3, k * f4);
    }
}

fmu_core::export_fmi2!(QuadrotorController);
fmu_core::export_fmi3!(QuadrotorController);

#[cfg(test)]
mod tests {
    use super::*;

    fn outputs(u: &Inputs<f64>) -> Outputs<f64> {
        let mut y = Outputs::default();
        QuadrotorController::outputs(&Parameters::START, u, &States::START, &mut y);
        y
    }

    /// Problem 3: thrust, body moments from F1..F4 and T1..T4.
    fn force_and_torque(y: &Outputs<f64>) -> (f64, Vector3<f64>) {
        let l = 0.17;
        let torque = Vector3::new(l * (y.F2 - y.F4), l * (y.F3 - y.F1), y.T1 - y.T2 + y.T3 - y.T4);
        (y.F1 + y.F2 + y.F3 + y.F4, torque)
    }

    fn thrusts(y: &Outputs<f64>) -> [f64; 4] {
        [y.F1, y.F2, y.F3, y.F4]
    }

    #[test]
    fn declaration_is_consistent() {
        DECLARATION.check().unwrap();
    }

    #[test]
    fn at_the_setpoint_each_rotor_carries_a_quarter_of_the_weight() {
        let y = outputs(&Inputs::START);
        for thrust in thrusts(&y) {
            assert!((thrust - MASS * GRAVITY / 4.0).abs() < 1e-12, "{y:?}");
        }
        let (_, torque) = force_and_torque(&y);
        assert!(torque.norm() < 1e-15);
    }

    #[test]
    fn below_the_setpoint_it_climbs_without_tilting() {
        let u = Inputs { z_ref: 1.0, ..Inputs::START }; // 1 m above
        let (thrust, torque) = force_and_torque(&outputs(&u));
        assert!((thrust - (MASS * GRAVITY + 2.0 * 1.0)).abs() < 1e-12);
        assert!(torque.norm() < 1e-12);
    }

    #[test]
    fn a_setpoint_ahead_in_x_pitches_the_nose_down_about_body_y() {
        // To accelerate along +x the thrust tilts towards +x: a positive rotation about y.
        // (A small step: a large one saturates rotor 1 at zero thrust.)
        let u = Inputs { x_ref: 0.1, ..Inputs::START };
        let (_, torque) = force_and_torque(&outputs(&u));
        assert!(torque.y > 0.0 && torque.x.abs() < 1e-12 && torque.z.abs() < 1e-12, "{torque}");
    }

    #[test]
    fn moments_equal_minus_gains_times_errors_through_the_rotor_map() {
        // A yaw error only: R = R_z(0.1), yaw_ref 0; the yaw moment is -kR_z e_R,z, e_R,z = sin 0.1.
        let (s, c) = (0.1f64.sin(), 0.1f64.cos());
        let u = Inputs { R11: c, R12: -s, R21: s, R22: c, omega_z: 0.2, ..Inputs::START };
        let (thrust, torque) = force_and_torque(&outputs(&u));
        assert!((thrust - MASS * GRAVITY).abs() < 1e-12);
        assert!((torque.z - (-0.7 * s - 0.11 * 0.2)).abs() < 1e-12, "{torque}");
    }

    #[test]
    fn rotor_thrusts_stay_within_zero_and_the_rotor_limit() {
        // A wild yaw rate asks for negative thrusts on two rotors, and a far setpoint for
        // more than a rotor gives.
        let u = Inputs { omega_z: 1e3, z_ref: 1e3, ..Inputs::START };
        let y = outputs(&u);
        for thrust in thrusts(&y) {
            assert!((0.0..=12.5325).contains(&thrust), "{y:?}");
        }
    }
}
