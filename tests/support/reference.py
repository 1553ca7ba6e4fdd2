"""Independent reference model of the double inverted pendulum on a cart.

Written from the physics (Lagrange's equations), not from the Rust crate:

* cart of mass ``m1`` on a horizontal line, position ``q1``, pushed by ``tau``;
* two massless rods of lengths ``l2`` and ``l3``, hinged independently on the
  cart, with tip masses ``m2`` and ``m3``; angles ``q2`` and ``q3`` measured
  from the upward vertical (tip ``i`` at ``(q1 + l_i sin q_i, l_i cos q_i)``).

With ``q = (q1, q2, q3)`` the equations of motion are ``M(q) q'' = f(q, q')``::

    M = [[m1+m2+m3,      m2 l2 cos q2, m3 l3 cos q3],
         [m2 l2 cos q2,  m2 l2^2,      0           ],
         [m3 l3 cos q3,  0,            m3 l3^2     ]]
    f = [tau + m2 l2 q2'^2 sin q2 + m3 l3 q3'^2 sin q3,
         m2 g l2 sin q2,
         m3 g l3 sin q3]

and the energy is ``T + U`` with ``T = 1/2 q'^T M q'`` and
``U = g (m2 l2 cos q2 + m3 l3 cos q3)``.

The state vector used here is ``x = (q1, q2, q3, dq1, dq2, dq3)``, the same
order as the FMU's value references 20..25.
"""

from __future__ import annotations

from dataclasses import dataclass, asdict

import numpy as np
from scipy.integrate import solve_ivp

STATE_NAMES = ("q1", "q2", "q3", "dq1", "dq2", "dq3")
PARAMETER_NAMES = ("m1", "m2", "m3", "l2", "l3", "g")


@dataclass(frozen=True)
class Parameters:
    """Model parameters; the defaults are the FMU's documented start values."""

    m1: float = 1.0
    m2: float = 0.2
    m3: float = 0.2
    l2: float = 0.6
    l3: float = 0.4
    g: float = 9.81

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


def mass_matrix(p: Parameters, q: np.ndarray) -> np.ndarray:
    _, q2, q3 = q
    c2, c3 = np.cos(q2), np.cos(q3)
    return np.array(
        [
            [p.m1 + p.m2 + p.m3, p.m2 * p.l2 * c2, p.m3 * p.l3 * c3],
            [p.m2 * p.l2 * c2, p.m2 * p.l2**2, 0.0],
            [p.m3 * p.l3 * c3, 0.0, p.m3 * p.l3**2],
        ]
    )


def generalized_forces(p: Parameters, q: np.ndarray, dq: np.ndarray, tau: float) -> np.ndarray:
    _, q2, q3 = q
    _, dq2, dq3 = dq
    s2, s3 = np.sin(q2), np.sin(q3)
    return np.array(
        [
            tau + p.m2 * p.l2 * dq2**2 * s2 + p.m3 * p.l3 * dq3**2 * s3,
            p.m2 * p.g * p.l2 * s2,
            p.m3 * p.g * p.l3 * s3,
        ]
    )


def rhs(p: Parameters, x: np.ndarray, tau: float = 0.0) -> np.ndarray:
    """Time derivative of ``x = (q, dq)``."""
    q, dq = x[:3], x[3:]
    ddq = np.linalg.solve(mass_matrix(p, q), generalized_forces(p, q, dq, tau))
    return np.concatenate([dq, ddq])


def kinetic_energy(p: Parameters, x: np.ndarray) -> float:
    q, dq = x[:3], x[3:]
    return 0.5 * float(dq @ mass_matrix(p, q) @ dq)


def potential_energy(p: Parameters, x: np.ndarray) -> float:
    return p.g * (p.m2 * p.l2 * np.cos(x[1]) + p.m3 * p.l3 * np.cos(x[2]))


def energy(p: Parameters, x: np.ndarray) -> float:
    return kinetic_energy(p, x) + potential_energy(p, x)


def simulate(
    p: Parameters,
    x0: np.ndarray | list[float],
    t_eval: np.ndarray,
    tau: float = 0.0,
) -> np.ndarray:
    """Integrate from ``t_eval[0]`` to ``t_eval[-1]``, constant ``tau``.

    Returns an array of shape ``(len(t_eval), 6)``, states in ``STATE_NAMES`` order.
    """
    t_eval = np.asarray(t_eval, dtype=float)
    sol = solve_ivp(
        lambda t, x: rhs(p, x, tau),
        (float(t_eval[0]), float(t_eval[-1])),
        np.asarray(x0, dtype=float),
        method="DOP853",
        t_eval=t_eval,
        rtol=1e-12,
        atol=1e-12,
    )
    if not sol.success:
        raise RuntimeError(f"reference integration failed: {sol.message}")
    return sol.y.T
