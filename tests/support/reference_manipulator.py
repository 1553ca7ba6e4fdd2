"""Independent reference model of the rotational-prismatic manipulator (NTNU TTK4130 exercise 10, Problem 4).

Written from the exercise's equations of motion, not from the Rust crate:

    (m1 l1^2 + Izz1 + Izz2 + m2 q2^2) q1'' + 2 m2 q2 q2' q1' + (m1 l1 + m2 q2) g cos q1 = tau1
    m2 q2'' - m2 q2 q1'^2 + m2 g sin q1 = tau2

with kinetic energy T = 1/2 (m1 l1^2 + Izz1 + Izz2 + m2 q2^2) q1'^2 + 1/2 m2 q2'^2 and
potential energy U = (m1 l1 + m2 q2) g sin q1. State x = (q1, q2, dq1, dq2), the order of
the FMU's value references 20..23.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

STATE_NAMES = ("q1", "q2", "dq1", "dq2")


@dataclass(frozen=True)
class Parameters:
    """The FMU's documented defaults."""

    m1: float = 1.0
    m2: float = 0.5
    l1: float = 0.5
    Izz1: float = 1.0 / 12.0
    Izz2: float = 0.5 * 0.4**2 / 12.0
    g: float = 9.81

    def rotation_inertia(self, q2: float) -> float:
        return self.m1 * self.l1**2 + self.Izz1 + self.Izz2 + self.m2 * q2**2


def rhs(p: Parameters, x: np.ndarray, tau1: float, tau2: float) -> np.ndarray:
    q1, q2, dq1, dq2 = x
    ddq1 = (tau1 - 2 * p.m2 * q2 * dq2 * dq1 - (p.m1 * p.l1 + p.m2 * q2) * p.g * np.cos(q1)) / p.rotation_inertia(q2)
    ddq2 = (tau2 + p.m2 * q2 * dq1**2 - p.m2 * p.g * np.sin(q1)) / p.m2
    return np.array([dq1, dq2, ddq1, ddq2])


def kinetic_energy(p: Parameters, x: np.ndarray) -> float:
    _, q2, dq1, dq2 = x
    return 0.5 * p.rotation_inertia(q2) * dq1**2 + 0.5 * p.m2 * dq2**2


def potential_energy(p: Parameters, x: np.ndarray) -> float:
    q1, q2, _, _ = x
    return (p.m1 * p.l1 + p.m2 * q2) * p.g * np.sin(q1)
