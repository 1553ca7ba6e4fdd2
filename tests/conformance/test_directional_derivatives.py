"""fmi2GetDirectionalDerivative and the ModelStructure dependencies, through fmpy.

- Every directional derivative (state derivatives and outputs with respect to states and
  inputs) agrees with central finite differences of the FMU's own values: for every model in
  Model Exchange, and for the pendulum in Co-Simulation too.
- At the upright equilibrium, A and B assembled from directional derivatives equal the
  linearisation derived by hand from the exercise's equations (below).
- The `dependencies` of <Outputs> and <Derivatives> are the sparsity of a Jacobian found by
  finite differences, and each `constant` entry is the same number everywhere.
"""

from __future__ import annotations

from ctypes import c_double

import numpy as np
import pytest
from fmpy import read_model_description

import model_cases
import reference as ref
from fmi_low_level import open_instance, value_references
from model_cases import CASES, MODELS

MODEL = "DoubleInvertedPendulum"
STATES = list(ref.STATE_NAMES)
DERIVATIVES = [f"der({s})" for s in STATES]
KNOWNS = STATES + ["tau"]

POINT = [0.1, 0.3, -0.2, 0.5, -0.4, 0.3]
POINT_TAU = 0.7
PARAMETERS = {"m1": 1.3, "m2": 0.25, "m3": 0.15, "l2": 0.7, "l3": 0.45, "g": 9.7}


@pytest.fixture(scope="module")
def fmu(fmu_path):
    return fmu_path(MODEL)


class Evaluator:
    """The unknowns (state derivatives and outputs) at a point of the knowns (the continuous
    states, then the inputs), and directional derivatives there, through one instance: Model
    Exchange sets the states directly, Co-Simulation starts again from initialization (for a
    model whose states are all exact)."""

    def __init__(self, instance, interface, start: dict[str, float], parameters: dict[str, float]):
        self.instance, self.interface, self.parameters = instance, interface, parameters
        description = instance.description
        self.vr = value_references(description)
        self.states = model_cases.states(description)
        self.inputs = model_cases.inputs(description)
        self.knowns = self.states + self.inputs
        self.unknowns = [u.variable.name for u in description.derivatives] + model_cases.outputs(description)
        self._initialize(start)
        self.point = np.array(instance.getReal([self.vr[k] for k in self.knowns]))

    def _initialize(self, start):
        model_cases.initialize(self.instance, model_cases.Case(start=start, parameters=self.parameters))
        if self.interface == "ME":
            self.instance.enterContinuousTimeMode()

    def at(self, point):
        """Moves the knowns to `point`."""
        nx = len(self.states)
        if self.interface == "ME":
            self.instance.setContinuousStates((c_double * nx)(*point[:nx]), nx)
            self.instance.setReal([self.vr[u] for u in self.inputs], list(point[nx:]))
        else:
            self.instance.reset()
            self._initialize(dict(zip(self.knowns, point)))

    def values(self, point) -> np.ndarray:
        self.at(point)
        return np.array(self.instance.getReal([self.vr[n] for n in self.unknowns]))

    def directional(self, point, direction) -> np.ndarray:
        self.at(point)
        return np.array(
            self.instance.getDirectionalDerivative(
                [self.vr[n] for n in self.unknowns], [self.vr[k] for k in self.knowns], list(direction)
            )
        )

    def central_difference(self, point, direction) -> np.ndarray:
        """d/ds of the unknowns at point + s * direction, Richardson-extrapolated central
        differences (error O(h^4))."""
        h = 1e-4 * max(1.0, float(np.max(np.abs(point))))

        def difference(step):
            return (self.values(point + step * direction) - self.values(point - step * direction)) / (2 * step)

        return (4 * difference(h) - difference(2 * h)) / 3


def _assert_directional_derivatives_agree(evaluator, point, directions):
    largest = 0.0
    for direction in directions:
        fd = evaluator.central_difference(point, direction)
        ad = evaluator.directional(point, direction)
        scale = np.maximum(np.abs(fd), 1e-3)
        worst = int(np.argmax(np.abs(ad - fd) / scale))
        largest = max(largest, float(np.abs(ad - fd)[worst] / scale[worst]))
        assert np.all(np.abs(ad - fd) <= 1e-6 * scale), (
            f"direction {direction}: d {evaluator.unknowns[worst]} = {ad[worst]!r} (directional derivative) "
            f"vs {fd[worst]!r} (central differences)"
        )
    print(f"largest relative |directional - central difference| {largest:.2e} (bound 1e-6)")


@pytest.mark.parametrize("model", MODELS)
def test_every_directional_derivative_of_every_model_agrees_with_central_differences_to_1e_6(
    fmu_path, tmp_path, model
):
    case = CASES[model]
    with open_instance(fmu_path(model), tmp_path, "ME") as instance:
        evaluator = Evaluator(instance, "ME", case.start, case.parameters)
        n = len(evaluator.knowns)
        rng = np.random.default_rng(5)
        _assert_directional_derivatives_agree(
            evaluator, evaluator.point, [np.eye(n)[k] for k in range(n)] + [rng.normal(size=n)]
        )
        assert instance.log.errors() == []


@pytest.mark.parametrize("interface", ["ME", "CS"])
def test_the_pendulums_directional_derivatives_agree_with_central_differences_in_both_interfaces(
    fmu, tmp_path, interface
):
    with open_instance(fmu, tmp_path, interface) as instance:
        start = {**dict(zip(STATES, POINT)), "tau": POINT_TAU}
        evaluator = Evaluator(instance, interface, start, PARAMETERS)
        rng = np.random.default_rng(7)
        _assert_directional_derivatives_agree(
            evaluator, evaluator.point, [np.eye(7)[k] for k in range(7)] + [rng.normal(size=7)]
        )
        assert instance.log.errors() == []


def _hand_linearisation(p: ref.Parameters) -> tuple[np.ndarray, np.ndarray]:
    """A and B of x' = f(x, tau) at q = q' = 0, tau = 0, derived by hand.

    At rest q'' = 0, so the q-dependence of M(q) q'' drops out, and the q'^2 terms of f are of
    second order: M(0) dq'' = [dtau, m2 g l2 dq2, m3 g l3 dq3] with
    M(0) = [[m1+m2+m3, m2 l2, m3 l3], [m2 l2, m2 l2^2, 0], [m3 l3, 0, m3 l3^2]].
    Rows 2 and 3 give dq2'' = (g dq2 - dq1'') / l2 and dq3'' = (g dq3 - dq1'') / l3; put into
    row 1: m1 dq1'' = dtau - m2 g dq2 - m3 g dq3.
    """
    m1, m2, m3, l2, l3, g = p.m1, p.m2, p.m3, p.l2, p.l3, p.g
    a = np.zeros((6, 6))
    a[0:3, 3:6] = np.eye(3)
    # dq1'' = (tau - m2 g q2 - m3 g q3) / m1
    a[3, 1], a[3, 2] = -m2 * g / m1, -m3 * g / m1
    # dq2'' = (g q2 - q1'') / l2
    a[4, 1], a[4, 2] = g * (m1 + m2) / (m1 * l2), m3 * g / (m1 * l2)
    # dq3'' = (g q3 - q1'') / l3
    a[5, 1], a[5, 2] = m2 * g / (m1 * l3), g * (m1 + m3) / (m1 * l3)
    b = np.zeros(6)
    b[3], b[4], b[5] = 1 / m1, -1 / (m1 * l2), -1 / (m1 * l3)
    return a, b


@pytest.mark.parametrize("interface", ["ME", "CS"])
def test_a_and_b_at_the_upright_equilibrium_equal_the_linearisation_by_hand(fmu, tmp_path, interface):
    with open_instance(fmu, tmp_path, interface) as instance:
        evaluator = Evaluator(instance, interface, {**dict(zip(STATES, [0.0] * 6)), "tau": 0.0}, PARAMETERS)
        vr = evaluator.vr
        columns = [
            instance.getDirectionalDerivative([vr[d] for d in DERIVATIVES], [vr[k]], [1.0]) for k in KNOWNS
        ]
    jacobian = np.array(columns).T  # rows: der(x), columns: states then tau
    a, b = jacobian[:, :6], jacobian[:, 6]
    a_hand, b_hand = _hand_linearisation(ref.Parameters(**PARAMETERS))
    np.testing.assert_allclose(a, a_hand, rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(b, b_hand, rtol=1e-14, atol=1e-14)


def _numerical_jacobians(fmu, tmp_path, model):
    """Finite-difference Jacobians (unknown x known) at the case's point and three random
    points around it (a tenth of each known's magnitude), and the evaluator's names."""
    case = CASES[model]
    with open_instance(fmu, tmp_path, "ME") as instance:
        evaluator = Evaluator(instance, "ME", case.start, case.parameters)
        rng = np.random.default_rng(11)
        n = len(evaluator.knowns)
        spread = 0.1 * np.maximum(np.abs(evaluator.point), 1.0)
        points = [evaluator.point] + [evaluator.point + spread * rng.uniform(-1, 1, n) for _ in range(3)]
        jacobians = np.array(
            [np.column_stack([evaluator.central_difference(p, np.eye(n)[k]) for k in range(n)]) for p in points]
        )
    return jacobians, evaluator.unknowns, evaluator.knowns


def _declared_dependencies(fmu) -> dict[str, dict[str, str]]:
    description = read_model_description(str(fmu))
    declared = {}
    for unknown in description.outputs + description.derivatives:
        kinds = unknown.dependenciesKind or ["dependent"] * len(unknown.dependencies)
        declared[unknown.variable.name] = {d.name: k for d, k in zip(unknown.dependencies, kinds)}
    return declared


def _same_everywhere(column) -> bool:
    return bool(np.max(np.abs(column - column[0])) <= 1e-8 * max(1.0, abs(column[0])))


@pytest.mark.parametrize("model", MODELS)
def test_dependencies_are_the_sparsity_of_a_numerical_jacobian_and_constant_entries_never_change(
    fmu_path, tmp_path, model
):
    fmu = fmu_path(model)
    declared = _declared_dependencies(fmu)
    jacobians, unknowns, knowns = _numerical_jacobians(fmu, tmp_path, model)
    assert set(declared) == set(unknowns)
    for i, unknown in enumerate(unknowns):
        entries = jacobians[:, i, :]
        numerical = {knowns[k] for k in range(len(knowns)) if np.max(np.abs(entries[:, k])) > 1e-7}
        assert set(declared[unknown]) == numerical, (
            f"{unknown}: XML dependencies {sorted(declared[unknown])}, numerical {sorted(numerical)}"
        )
        for known, kind in declared[unknown].items():
            column = entries[:, knowns.index(known)]
            if kind == "constant":
                assert _same_everywhere(column), f"d {unknown} / d {known} is {column}, declared constant"


def test_the_pendulums_constant_dependencies_are_exactly_the_entries_that_never_change(fmu, tmp_path):
    """The other direction, where it holds: no entry of the pendulum's Jacobian depends on the
    parameters alone, so every entry that is the same at every point is declared constant."""
    declared = _declared_dependencies(fmu)
    jacobians, unknowns, knowns = _numerical_jacobians(fmu, tmp_path, MODEL)
    for i, unknown in enumerate(unknowns):
        for known, kind in declared[unknown].items():
            column = jacobians[:, i, knowns.index(known)]
            assert _same_everywhere(column) == (kind == "constant"), (
                f"d {unknown} / d {known} is {column} at four points, but dependenciesKind says {kind}"
            )
