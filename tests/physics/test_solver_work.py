"""The work inside fmi2DoStep, counted in right-hand-side evaluations (deterministic; each
FMU logs its count in fmi2Terminate under logEvents), through fmpy's ``FMU2Slave`` on the
packaged FMUs with the default solver (``auto``) at tolerance 1e-8, communication steps of
1 ms for 10 s:

- A closed loop that sets new inputs at every step (each plant under its controller's law,
  written independently in ``closed_loop_reference.py``): every step restarts where the
  host is, and the cheapest embedded pair that meets the tolerance takes it, Ralston 3(2) at 3
  evaluations (a little more where it cannot take 1 ms). The issue's goal is at most 4; the
  counts are pinned: a change of the step-size control, of the pair choice or of what is
  counted shows here.
- Unchanged inputs: the error-controlled steps end past the communication points, which
  are answered from their polynomials: a small fraction of an evaluation per step.
- Setting the inputs to the values they already have restarts nothing: bitwise the same
  trajectory and the same count as not setting them.
- A controller (no states) integrates nothing: 0 evaluations.
"""

from __future__ import annotations

import numpy as np
import pytest

import closed_loop_reference as loops
from solver_cases import CASES, Instance

H = 1e-3
STEPS = 10_000
TOLERANCE = 1e-8

# Plant, controller law on the plant's state vector (its reference order), initial state.
LOOPS = {
    "DoubleInvertedPendulum": (lambda x: loops.pendulum_lqr(x, 0.5), [0.0, 0.1, 0.1, 0.0, 0.0, 0.0]),
    "Manipulator": (lambda x: loops.manipulator_pd(x, 0.8, 0.8), [0.0, 0.6, 0.0, 0.0]),
    "Quadrotor": (
        lambda x: loops.quadrotor_controller(x, np.array([1.0, 0.0, 1.0]), 0.5),
        [0.0] * 6 + [0.5] + [0.0] * 5,
    ),
}

# Evaluations of the closed loops over 10 s (10 000 steps), as measured with this runtime:
# 3 per step (the derivative where the new inputs start, then Ralston's two stages; its error
# estimate needs no derivative at the end, which the new inputs would make useless); the
# first step (no inputs set before it) is one DOP853 step past it with its polynomial, and
# the first step sizes take an evaluation each; the manipulator's first 100 ms or so (the
# PD's first response to its set point) and a few of the quadrotor's steps take a pair of
# more stages or two steps.
CLOSED_LOOP_EVALUATIONS = {
    "DoubleInvertedPendulum": 30_011,
    "Manipulator": 30_411,
    "Quadrotor": 30_089,
}


@pytest.fixture
def plant(fmu_path, unpacked_fmu, request):
    made = []

    def make(model: str) -> Instance:
        instance = Instance(fmu_path(model), unpacked_fmu(model), f"{request.node.name}-{len(made)}")
        made.append(instance)
        return instance

    yield make
    for instance in made:
        instance.close()


def start(instance: Instance, model: str, x0) -> tuple[list[int], list[int]]:
    case = CASES[model]
    s = instance.slave
    s.setupExperiment(tolerance=TOLERANCE, startTime=0.0)
    s.enterInitializationMode()
    s.setReal([instance.vr[n] for n in case.states], [float(v) for v in x0])
    s.exitInitializationMode()
    return [instance.vr[n] for n in case.states], [instance.vr[n] for n in case.inputs]


def closed_loop(instance: Instance, model: str) -> tuple[np.ndarray, int]:
    control, x0 = LOOPS[model]
    states, inputs = start(instance, model, x0)
    names = CASES[model].inputs
    s = instance.slave
    rows = []
    for k in range(STEPS):
        x = np.array(s.getReal(states))
        rows.append(x)
        u = control(x)
        s.setReal(inputs, [float(u[n]) for n in names])
        s.doStep(currentCommunicationPoint=k * H, communicationStepSize=H)
    evaluations = instance.terminate()
    print(next(m for _, _, m in instance.log if "right-hand-side evaluations" in m))
    return np.array(rows), evaluations


@pytest.mark.parametrize("model", list(LOOPS))
def test_a_closed_loop_setting_inputs_every_1_ms_step_costs_3_evaluations_per_step(plant, model):
    trajectory, evaluations = closed_loop(plant(model), model)
    per_step = evaluations / STEPS
    print(f"{model}: closed loop at 1 ms, tolerance 1e-8: {evaluations} evaluations, {per_step:.4f} per fmi2DoStep")
    assert np.all(np.isfinite(trajectory))
    assert per_step <= 4.0, f"{model}: {per_step} evaluations per step"
    assert evaluations == CLOSED_LOOP_EVALUATIONS[model], f"{model}: {evaluations}"


@pytest.mark.parametrize("model", list(LOOPS))
def test_unchanged_inputs_cost_a_fraction_of_an_evaluation_per_1_ms_step(plant, model):
    case = CASES[model]
    instance = plant(model)
    states, inputs = start(instance, model, case.x0)
    instance.slave.setReal(inputs, list(case.schedule[0]))
    for k in range(STEPS):
        instance.slave.doStep(currentCommunicationPoint=k * H, communicationStepSize=H)
    evaluations = instance.terminate()
    print(f"{model}: unchanged inputs at 1 ms, tolerance 1e-8: {evaluations / STEPS:.4f} evaluations per fmi2DoStep")
    assert evaluations / STEPS < 0.5, f"{model}: {evaluations}"


@pytest.mark.parametrize("model", list(LOOPS))
def test_setting_inputs_to_their_values_every_step_restarts_nothing(plant, model):
    case = CASES[model]
    runs = []
    for again in (False, True):
        instance = plant(model)
        states, inputs = start(instance, model, case.x0)
        s = instance.slave
        s.setReal(inputs, list(case.schedule[0]))
        rows = []
        for k in range(1000):
            if again:
                s.setReal(inputs, list(case.schedule[0]))
            s.doStep(currentCommunicationPoint=k * H, communicationStepSize=H)
            rows.append(s.getReal(states))
        runs.append((np.array(rows), instance.terminate()))
    (plain, plain_work), (set_again, set_work) = runs
    assert set_work == plain_work, f"{model}: {set_work} evaluations against {plain_work}"
    np.testing.assert_array_equal(set_again, plain)


@pytest.mark.parametrize("model", ["PendulumLqr", "ManipulatorPd", "QuadrotorController"])
def test_a_controller_without_states_evaluates_nothing_in_do_step(fmu_path, unpacked_fmu, model):
    instance = Instance(fmu_path(model), unpacked_fmu(model), "controller")
    try:
        s = instance.slave
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.exitInitializationMode()
        for k in range(2000):
            s.doStep(currentCommunicationPoint=k * H, communicationStepSize=H)
        assert instance.terminate() == 0
    finally:
        instance.close()
