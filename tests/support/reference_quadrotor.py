"""Independent reference model of the quadrotor: the 12 ODEs of NTNU TTK4130 exercise 10 with Z-X-Y Euler angles.

Written from Problems 2 and 3 (after Mellinger, Michael and Kumar, IJRR 2012),
not from the Rust crate, and on purpose in the exercise's own attitude coordinates (the FMU
integrates a quaternion instead):

    R = R_z(alpha) R_x(beta) R_y(gamma)
    thrust F = F1 + F2 + F3 + F4,  torque tau = (L (F2 - F4), L (F3 - F1), T1 - T2 + T3 - T4)
    r' = v,  m v' = (0, 0, -m g) + R (0, 0, F)
    J omega' = tau - omega x (J omega)
    omega = E(beta, gamma) (alpha', beta', gamma'),
        E = [[-cos beta sin gamma, cos gamma, 0],
             [ sin beta,           0,         1],
             [ cos beta cos gamma, sin gamma, 0]]

E is singular at beta = +-pi/2: this reference is only valid away from there.

State x = (x, y, z, vx, vy, vz, alpha, beta, gamma, omega_x, omega_y, omega_z).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

STATE_NAMES = ("x", "y", "z", "vx", "vy", "vz", "alpha", "beta", "gamma", "omega_x", "omega_y", "omega_z")
THRUSTS = ("F1", "F2", "F3", "F4")
TORQUES = ("T1", "T2", "T3", "T4")


@dataclass(frozen=True)
class Parameters:
    """AscTec Hummingbird, the FMU's documented defaults."""

    m: float = 0.5
    L: float = 0.17
    g: float = 9.81
    Ixx: float = 3.65e-3
    Iyy: float = 3.68e-3
    Izz: float = 7.03e-3
    Ixy: float = 0.0
    Ixz: float = 0.0
    Iyz: float = 0.0

    def inertia(self) -> np.ndarray:
        return np.array(
            [[self.Ixx, self.Ixy, self.Ixz], [self.Ixy, self.Iyy, self.Iyz], [self.Ixz, self.Iyz, self.Izz]]
        )

    @property
    def hover_thrust(self) -> float:
        return self.m * self.g / 4


def rotation(alpha: float, beta: float, gamma: float) -> np.ndarray:
    """R_b^i = R_z(alpha) R_x(beta) R_y(gamma)."""
    ca, sa = np.cos(alpha), np.sin(alpha)
    cb, sb = np.cos(beta), np.sin(beta)
    cg, sg = np.cos(gamma), np.sin(gamma)
    rz = np.array([[ca, -sa, 0], [sa, ca, 0], [0, 0, 1]])
    rx = np.array([[1, 0, 0], [0, cb, -sb], [0, sb, cb]])
    ry = np.array([[cg, 0, sg], [0, 1, 0], [-sg, 0, cg]])
    return rz @ rx @ ry


def rhs(p: Parameters, x: np.ndarray, u: dict[str, float]) -> np.ndarray:
    velocity = x[3:6]
    alpha, beta, gamma = x[6:9]
    omega = x[9:12]
    f1, f2, f3, f4 = (u[n] for n in THRUSTS)
    t1, t2, t3, t4 = (u[n] for n in TORQUES)
    thrust = f1 + f2 + f3 + f4
    torque = np.array([p.L * (f2 - f4), p.L * (f3 - f1), t1 - t2 + t3 - t4])
    acceleration = np.array([0.0, 0.0, -p.g]) + rotation(alpha, beta, gamma) @ np.array([0.0, 0.0, thrust]) / p.m
    inertia = p.inertia()
    angular_acceleration = np.linalg.solve(inertia, torque - np.cross(omega, inertia @ omega))
    cb, sb = np.cos(beta), np.sin(beta)
    cg, sg = np.cos(gamma), np.sin(gamma)
    e = np.array([[-cb * sg, cg, 0.0], [sb, 0.0, 1.0], [cb * cg, sg, 0.0]])
    euler_rates = np.linalg.solve(e, omega)
    return np.concatenate([velocity, acceleration, euler_rates, angular_acceleration])
