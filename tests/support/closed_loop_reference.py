"""Independent references of the three closed loops: the plants' scipy references and the
controllers written here from the laws in their documentation (never from the crates),
sampled the way a Jacobi master samples them.

A Jacobi master (libcosim, Ecos) steps plant and controller from the same values, then
exchanges outputs. The controller has direct feedthrough, so the force it outputs after a
step is computed from the plant state it was given before that step: the plant integrates
over [t_k, t_k+1] with u_k = C(x_(k-1)) (and u_0 = C(x_0) after the exchange at t = 0), a
delay of one communication step. ``simulate`` reproduces exactly that schedule.
"""

from __future__ import annotations

import numpy as np

import cosim
import pendulum_lqr_design
import reference as pendulum
import reference_manipulator as manipulator
import reference_quadrotor as quadrotor


# K of the pendulum's LQR, designed once: a Riccati solve per call (~25 ms) was most of the
# time of a 10 000-step reference loop.
PENDULUM_LQR_GAINS = pendulum_lqr_design.lqr_gains()
PENDULUM_LQR_GAINS.setflags(write=False)


def pendulum_lqr(x: np.ndarray, q1_ref: float, tau_max: float = 100.0) -> dict[str, float]:
    """tau = -K (x - x_ref), x_ref = (q1_ref, 0, ...), clipped to +-tau_max."""
    gains = PENDULUM_LQR_GAINS
    error = np.array(x, dtype=float)
    error[0] -= q1_ref
    return {"tau": float(np.clip(-gains @ error, -tau_max, tau_max))}


def manipulator_pd(x: np.ndarray, q1_ref: float, q2_ref: float, p=manipulator.Parameters()) -> dict[str, float]:
    """PD on each joint plus the gravity term dU/dq of U = (m1 l1 + m2 q2) g sin q1."""
    q1, q2, dq1, dq2 = x
    kp1, kd1, kp2, kd2 = 10.0, 5.0, 10.0, 5.0
    return {
        "tau1": kp1 * (q1_ref - q1) - kd1 * dq1 + (p.m1 * p.l1 + p.m2 * q2) * p.g * np.cos(q1),
        "tau2": kp2 * (q2_ref - q2) - kd2 * dq2 + p.m2 * p.g * np.sin(q1),
    }


ROTOR_TORQUE_COEFFICIENT = 1.36e-7 / 5.57e-6
MAX_ROTOR_THRUST = 5.57e-6 * 1500.0**2


def quadrotor_controller(x: np.ndarray, setpoint: np.ndarray, yaw_ref: float, p=quadrotor.Parameters()) -> dict:
    """Mellinger and Kumar (ICRA 2011): force from the position error, attitude from the
    force and the yaw, moments from e_R = 1/2 (R_des^T R - R^T R_des)^vee, then the rotor
    thrusts through the inverse of the plant's force/torque map."""
    kp = np.array([2.0, 2.0, 2.0])
    kd = np.array([1.8, 1.8, 1.8])
    k_attitude = np.array([1.46, 1.46, 0.7])
    k_rate = np.array([0.117, 0.117, 0.11])
    position, velocity, omega = x[0:3], x[3:6], x[9:12]
    rotation = quadrotor.rotation(*x[6:9])
    force = -kp * (position - setpoint) - kd * velocity + np.array([0.0, 0.0, p.m * p.g])
    thrust = force @ rotation[:, 2]
    z_des = force / np.linalg.norm(force)
    x_c = np.array([np.cos(yaw_ref), np.sin(yaw_ref), 0.0])
    y_des = np.cross(z_des, x_c)
    y_des /= np.linalg.norm(y_des)
    x_des = np.cross(y_des, z_des)
    desired = np.column_stack([x_des, y_des, z_des])
    skew = 0.5 * (desired.T @ rotation - rotation.T @ desired)
    attitude_error = np.array([skew[2, 1], skew[0, 2], skew[1, 0]])
    moments = -k_attitude * attitude_error - k_rate * omega
    roll, pitch, yaw = moments[0] / p.L, moments[1] / p.L, moments[2] / ROTOR_TORQUE_COEFFICIENT
    forces = np.array(
        [
            (thrust + yaw) / 4 - pitch / 2,
            (thrust - yaw) / 4 + roll / 2,
            (thrust + yaw) / 4 + pitch / 2,
            (thrust - yaw) / 4 - roll / 2,
        ]
    )
    forces = np.clip(forces, 0.0, MAX_ROTOR_THRUST)
    u = {f"F{i + 1}": forces[i] for i in range(4)}
    u.update({f"T{i + 1}": ROTOR_TORQUE_COEFFICIENT * forces[i] for i in range(4)})
    return u


def simulate(rhs, control, x0, *, step: float, steps: int) -> np.ndarray:
    """The plant ``rhs(x, u)`` under ``control(x)`` on the Jacobi schedule, one step of delay.
    Returns the states at t = 0, h, ..., steps h."""
    previous = {"x": np.asarray(x0, dtype=float)}

    def inputs(_t: float, x: np.ndarray):
        u = control(previous["x"])
        previous["x"] = x
        return u

    return cosim.integrate_reference(rhs, x0, step=step, steps=steps, inputs=inputs)


def pendulum_loop(step: float, steps: int, q1_ref: float = 0.5) -> np.ndarray:
    p = pendulum.Parameters()
    return simulate(
        lambda x, u: pendulum.rhs(p, x, u["tau"]),
        lambda x: pendulum_lqr(x, q1_ref),
        [0.0, 0.1, 0.1, 0.0, 0.0, 0.0],
        step=step,
        steps=steps,
    )


def manipulator_loop(step: float, steps: int, q1_ref: float = 0.8, q2_ref: float = 0.8) -> np.ndarray:
    p = manipulator.Parameters()
    return simulate(
        lambda x, u: manipulator.rhs(p, x, u["tau1"], u["tau2"]),
        lambda x: manipulator_pd(x, q1_ref, q2_ref),
        [0.0, 0.6, 0.0, 0.0],
        step=step,
        steps=steps,
    )


def quadrotor_loop(step: float, steps: int, setpoint=(1.0, 0.0, 1.0), yaw_ref: float = 0.5) -> np.ndarray:
    """States (x, y, z, vx, vy, vz, alpha, beta, gamma, omega_x, omega_y, omega_z)."""
    p = quadrotor.Parameters()
    x0 = np.zeros(12)
    x0[6] = yaw_ref
    return simulate(
        lambda x, u: quadrotor.rhs(p, x, u),
        lambda x: quadrotor_controller(x, np.asarray(setpoint), yaw_ref),
        x0,
        step=step,
        steps=steps,
    )
