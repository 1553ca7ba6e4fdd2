"""LQR design of the PendulumLqr controller: the gains its declaration carries as defaults.

Run ``python tests/support/pendulum_lqr_design.py`` to print them; the test
``test_pendulum_lqr_defaults_equal_the_lqr_design`` in ``test_systems.py``
fails when the controller's declared defaults drift from what this computes.

The plant is NTNU TTK4130 exercise 10, Problem 1, cart with two independently hinged
inverted pendulums, M(q) q'' = f(q, q', tau) with (angles from the upward
vertical)::

    M = [[m1+m2+m3,      m2 l2 cos q2, m3 l3 cos q3],
         [m2 l2 cos q2,  m2 l2^2,      0           ],
         [m3 l3 cos q3,  0,            m3 l3^2     ]]
    f = [tau + m2 l2 q2'^2 sin q2 + m3 l3 q3'^2 sin q3,
         m2 g l2 sin q2,
         m3 g l3 sin q3]

Linearised by hand at the upright equilibrium q2 = q3 = 0, q' = 0 (any q1):
cos -> 1, sin q -> q, the q'^2 terms are of second order and drop, so
``M0 q'' = G q + e1 tau`` with M0 = M(0) and G = diag(0, m2 g l2, m3 g l3).
With x = (q1, q2, q3, q1', q2', q3')::

    x' = A x + B tau,  A = [[0, I], [M0^-1 G, 0]],  B = [0; M0^-1 e1]

The continuous-time LQR minimises the integral of x^T Q x + R tau^2 with

    Q = diag(1000, 100, 100, 10, 0, 0), R = 0.1

Weights: the cart position error costs 1000 per m^2 so that the slow cart
mode (the one that sets the settling time) is pushed to a real part below
-3.5 1/s; the rod angles cost 100 per rad^2, the cart velocity 10, and the
angular velocities are left to the Riccati solution; R = 0.1 N^-2 keeps the
peak force from q2 = q3 = 0.1 rad (at q1_ref = 0) at about 57 N, below the default limit
tau_max = 100 N. K = R^-1 B^T P with P from scipy's solve_continuous_are,
and the controller applies tau = -K (x - x_ref), x_ref = (q1_ref, 0, ..., 0).

The two rods must differ in length: with l2 = l3 (equal natural frequencies)
the pair (A, B) is not controllable and no K exists.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import solve_continuous_are

# Plant defaults (models/double_inverted_pendulum): kg, m, m/s2.
M1, M2, M3, L2, L3, G = 1.0, 0.2, 0.2, 0.6, 0.4, 9.81

Q = np.diag([1000.0, 100.0, 100.0, 10.0, 0.0, 0.0])
R = np.array([[0.1]])

GAIN_NAMES = ("k_q1", "k_q2", "k_q3", "k_dq1", "k_dq2", "k_dq3")


def linearisation(m1=M1, m2=M2, m3=M3, l2=L2, l3=L3, g=G) -> tuple[np.ndarray, np.ndarray]:
    """(A, B) of x' = A x + B tau at the upright equilibrium."""
    mass_matrix = np.array(
        [
            [m1 + m2 + m3, m2 * l2, m3 * l3],
            [m2 * l2, m2 * l2**2, 0.0],
            [m3 * l3, 0.0, m3 * l3**2],
        ]
    )
    gravity_stiffness = np.diag([0.0, m2 * g * l2, m3 * g * l3])
    inverse = np.linalg.inv(mass_matrix)
    a = np.block([[np.zeros((3, 3)), np.eye(3)], [inverse @ gravity_stiffness, np.zeros((3, 3))]])
    b = np.concatenate([np.zeros(3), inverse @ np.array([1.0, 0.0, 0.0])]).reshape(6, 1)
    return a, b


def lqr_gains(q: np.ndarray = Q, r: np.ndarray = R) -> np.ndarray:
    """K (length 6) of tau = -K x."""
    a, b = linearisation()
    p = solve_continuous_are(a, b, q, r)
    return np.linalg.solve(r, b.T @ p).ravel()


def main() -> None:
    gains = lqr_gains()
    a, b = linearisation()
    poles = np.linalg.eigvals(a - b @ gains.reshape(1, 6))
    print("closed-loop poles [1/s]:", np.array2string(np.sort_complex(poles), precision=3))
    for name, value in zip(GAIN_NAMES, gains):
        print(f"{name} = {float(value)!r}")


if __name__ == "__main__":
    main()
