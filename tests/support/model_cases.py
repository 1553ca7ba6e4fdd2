"""One non-trivial situation per packaged model, for the tests that treat every model the
same way (Model Exchange against Co-Simulation, directional and output derivatives, FMU
states): parameters set while instantiated, exact start values and inputs set in
initialization mode, and how long a run lasts. Chosen to move every state: tilted and
spinning, with inputs away from their defaults.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

MODELS = ["DoubleInvertedPendulum", "Quadrotor", "Manipulator"]


@dataclass(frozen=True)
class Case:
    start: dict[str, float]
    parameters: dict[str, float] = field(default_factory=dict)
    stop: float = 2.0


CASES = {
    # Both rods hanging down and swinging, a constant push on the cart.
    "DoubleInvertedPendulum": Case(
        start={"q1": 0.1, "q2": np.pi - 0.4, "q3": np.pi + 0.3, "dq1": 0.2, "dq2": 0.5, "dq3": -0.3, "tau": 0.3},
    ),
    # Tilted through the Euler angles, spinning and drifting, one rotor stronger, a yaw torque;
    # products of inertia so that every coupling of Euler's equations is present.
    "Quadrotor": Case(
        start={"alpha": 0.1, "beta": 0.3, "gamma": -0.2, "omega_x": 0.5, "omega_z": 1.0, "vx": 1.0,
               "F1": 1.4, "T1": 0.002},
        parameters={"Ixy": 1e-4, "Ixz": -2e-4, "Iyz": 1.5e-4},
    ),
    # Arm 1 turning up under a torque, arm 2 pushed outwards.
    "Manipulator": Case(start={"q1": 0.2, "dq1": 0.5, "tau1": 4.0, "tau2": 1.5}),
}


def initialize(instance, case: Case, tolerance: float | None = None) -> dict[str, int]:
    """setupExperiment (with `tolerance`, when given), parameters while instantiated, start
    values in initialization mode, exitInitializationMode; returns the value references by
    name."""
    vr = {v.name: v.valueReference for v in instance.description.modelVariables}
    instance.setupExperiment(tolerance=tolerance, startTime=0.0)
    if case.parameters:
        instance.setReal([vr[n] for n in case.parameters], list(case.parameters.values()))
    instance.enterInitializationMode()
    instance.setReal([vr[n] for n in case.start], list(case.start.values()))
    instance.exitInitializationMode()
    return vr


def outputs(description) -> list[str]:
    """Every variable with causality output (the exposed states and the calculated outputs)."""
    return [v.name for v in description.modelVariables if v.causality == "output"]


def states(description) -> list[str]:
    """The continuous states in the order of fmi2GetContinuousStates (that of <Derivatives>)."""
    return [u.variable.derivative.name for u in description.derivatives]


def inputs(description) -> list[str]:
    return [v.name for v in description.modelVariables if v.causality == "input"]
