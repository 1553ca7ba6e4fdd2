"""Self-checks of the scipy reference model (no FMU needed).

They pin the reference's own accuracy from invariants of the physics, so
that a mismatch in test_pendulum_hosts.py can be blamed on the FMU.
"""

from __future__ import annotations

import numpy as np
import pytest

import reference as ref

X0_CASES = {
    "start_values": [0.0, 0.1, 0.1, 0.0, 0.0, 0.0],
    "nonzero_states": [0.1, 0.3, -0.2, 0.5, -0.4, 0.3],
    "hanging_down": [0.1, np.pi - 0.4, np.pi + 0.3, 0.2, 0.5, -0.3],
}


def _cart_momentum(p: ref.Parameters, x: np.ndarray) -> float:
    """dT/d(dq1): q1 is cyclic, so this is conserved when tau = 0 and grows as tau t otherwise."""
    return float((ref.mass_matrix(p, x[:3]) @ x[3:])[0])


@pytest.mark.parametrize("case", list(X0_CASES))
def test_reference_conserves_energy_to_1e_10_over_10_s(case):
    p = ref.Parameters()
    t = np.linspace(0.0, 10.0, 1001)
    xs = ref.simulate(p, X0_CASES[case], t)
    energy = np.array([ref.energy(p, x) for x in xs])
    kinetic = np.array([ref.kinetic_energy(p, x) for x in xs])
    potential = np.array([ref.potential_energy(p, x) for x in xs])
    scale = max(abs(energy[0]), kinetic.max() + np.abs(potential).max())
    drift = np.max(np.abs(energy - energy[0])) / scale
    assert drift <= 1e-10, f"reference energy drift {drift:.3e}"


@pytest.mark.parametrize("tau", [0.0, 0.7])
def test_reference_cart_momentum_changes_by_tau_times_t(tau):
    p = ref.Parameters(m1=1.3, m2=0.25, m3=0.15, l2=0.7, l3=0.45)
    t = np.linspace(0.0, 5.0, 501)
    xs = ref.simulate(p, X0_CASES["nonzero_states"], t, tau=tau)
    momentum = np.array([_cart_momentum(p, x) for x in xs])
    error = np.max(np.abs(momentum - (momentum[0] + tau * t)))
    assert error <= 1e-9, f"cart momentum off by {error:.3e}"


def test_reference_upright_equilibrium_stays_at_rest():
    x = ref.simulate(ref.Parameters(), [0.3, 0.0, 0.0, 0.0, 0.0, 0.0], np.linspace(0.0, 2.0, 3))
    assert np.all(x == np.array([0.3, 0.0, 0.0, 0.0, 0.0, 0.0]))


def test_reference_small_angle_hanging_rod_swings_with_coupled_frequency():
    # One rod (m3 -> 0 contributes nothing), hanging down: q2 = pi + e. For a
    # pendulum on a free cart the small-oscillation frequency is
    # w^2 = g (m1 + m2) / (m1 l2).
    p = ref.Parameters(m1=1.0, m2=0.2, m3=1e-12, l2=0.6, l3=0.4)
    omega = np.sqrt(p.g * (p.m1 + p.m2) / (p.m1 * p.l2))
    period = 2 * np.pi / omega
    t = np.array([0.0, period])
    x = ref.simulate(p, [0.0, np.pi + 1e-4, np.pi, 0.0, 0.0, 0.0], t)
    assert abs(x[-1, 1] - (np.pi + 1e-4)) <= 1e-10, f"q2 after one period: {x[-1, 1] - np.pi:.3e} rad from pi"
