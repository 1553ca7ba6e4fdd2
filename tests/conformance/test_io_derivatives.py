"""Input derivatives (fmi2SetRealInputDerivatives, canInterpolateInputs) and output
derivatives (fmi2GetRealOutputDerivatives, maxOutputDerivativeOrder) through fmpy.

- A ramp (or parabola) given as value plus derivatives at coarse communication points gives
  the trajectory of the same input sampled in fine steps, and of the scipy reference with the
  exact input; without the derivatives it does not. (Through FMU2Slave: fmpy 0.3.32's own
  ``simulate_fmu(..., set_input_derivatives=True)`` fails inside fmpy, assigning one derivative
  to its fixed array of nine.)
- Output derivatives of orders 1 and 2 equal finite differences in time of the outputs, for
  every model, and obey the pendulum's energy theorem dE/dt = q1' tau.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import model_cases
import reference as ref
from fmi_low_level import open_instance, refused, value_references
from model_cases import CASES, MODELS

MODEL = "DoubleInvertedPendulum"
STATES = list(ref.STATE_NAMES)
OUTPUTS = STATES + ["kinetic_energy", "potential_energy", "energy"]
# Hanging down and swinging: stable, so differences between runs stay what the inputs make them.
X0 = [0.0, np.pi - 0.2, np.pi + 0.1, 0.0, 0.0, 0.0]
FMI2_ERROR = 3


@pytest.fixture(scope="module")
def fmu(fmu_path):
    return fmu_path(MODEL)


def _initialize(slave, x0, tau):
    vr = value_references(slave.description)
    # A tolerance far below the differences the tests look at, so that they see the inputs'
    # extrapolation and not the integrator's error.
    slave.setupExperiment(tolerance=1e-12, startTime=0.0)
    slave.enterInitializationMode()
    slave.setReal([vr[s] for s in STATES], list(x0))
    slave.setReal([vr["tau"]], [tau])
    slave.exitInitializationMode()
    return vr


def _run(fmu, tmp_path, step, steps, tau, derivatives=(), every=1, name="run"):
    """States after each group of `every` steps; before each step the host sets tau(t) (at the
    step's start, or its midpoint when `tau` says so) and the given derivatives of tau."""
    with open_instance(fmu, tmp_path, "CS", name=name) as slave:
        vr = _initialize(slave, X0, tau(0.0, step))
        samples = []
        for k in range(steps):
            t = k * step
            slave.setReal([vr["tau"]], [tau(t, step)])
            if derivatives:
                orders = list(range(1, len(derivatives) + 1))
                slave.setRealInputDerivatives([vr["tau"]] * len(orders), orders, [d(t) for d in derivatives])
            slave.doStep(t, step)
            if (k + 1) % every == 0:
                samples.append(slave.getReal([vr[s] for s in STATES]))
        assert slave.log.errors() == []
    return np.array(samples)


def _reference(tau, times):
    p = ref.Parameters()
    solution = solve_ivp(
        lambda t, x: ref.rhs(p, x, tau(t)), (0.0, times[-1]), X0, method="DOP853",
        t_eval=times, rtol=1e-12, atol=1e-12,
    )
    return solution.y.T


def test_a_ramp_given_as_value_plus_slope_matches_a_fine_stepped_run(fmu, tmp_path):
    slope = 1.0  # N/s, from 0 N to 2 N in 2 s

    def ramp_at_start(t, _h):
        return slope * t

    def ramp_at_midpoint(t, h):
        return slope * (t + h / 2)

    coarse = _run(fmu, tmp_path, 0.1, 20, ramp_at_start, derivatives=[lambda t: slope], name="coarse")
    coarse_without_slope = _run(fmu, tmp_path, 0.1, 20, ramp_at_start, name="constant")
    # 100 times finer, the input held at each fine step's midpoint (second-order accurate).
    fine = _run(fmu, tmp_path, 0.001, 2000, ramp_at_midpoint, every=100, name="fine")

    with_slope = float(np.max(np.abs(coarse - fine)))
    without_slope = float(np.max(np.abs(coarse_without_slope - fine)))
    print(f"|coarse - fine| with the slope {with_slope:.2e} (bound 1e-6), without {without_slope:.2e}")
    assert with_slope <= 1e-6, f"value + slope at 0.1 s steps differs from the fine run by {with_slope:.2e}"
    assert without_slope >= 1e-2, f"without the slope the coarse run should lag the ramp: {without_slope:.2e}"
    # Inside each step the ramp is exact: the coarse run is the reference with tau = slope t.
    exact = _reference(lambda t: slope * t, np.arange(1, 21) * 0.1)
    assert float(np.max(np.abs(coarse - exact))) <= 1e-9


def test_a_parabola_given_with_first_and_second_derivatives_is_followed_exactly(fmu, tmp_path):
    def tau(t, _h=0.0):
        return 0.5 - 0.8 * t + 0.9 * t * t

    coarse = _run(
        fmu, tmp_path, 0.2, 10, tau, derivatives=[lambda t: -0.8 + 1.8 * t, lambda t: 1.8], name="parabola"
    )
    exact = _reference(tau, np.arange(1, 11) * 0.2)
    assert float(np.max(np.abs(coarse - exact))) <= 1e-9


def test_derivatives_set_once_keep_extrapolating_over_later_steps(fmu, tmp_path):
    """The FMU's inputs are polynomials about its current time: a step moves the expansion
    point along, so a host that sets value and slope once gets the whole ramp."""
    with open_instance(fmu, tmp_path, "CS", name="once") as slave:
        vr = _initialize(slave, X0, 0.0)
        slave.setRealInputDerivatives([vr["tau"]], [1], [1.0])
        for k in range(20):
            slave.doStep(k * 0.1, 0.1)
        final = np.array(slave.getReal([vr[s] for s in STATES]))
        assert slave.getReal([vr["tau"]]) == pytest.approx([2.0], abs=1e-12)
    exact = _reference(lambda t: t, np.array([2.0]))[-1]
    assert float(np.max(np.abs(final - exact))) <= 1e-9


def _output_derivatives_and_differences(slave, vr, names, h=1e-3):
    """At t = 2h of a run from the current point: the FMU's first and second time derivatives
    of `names`, Richardson-extrapolated central differences of five samples (error O(h^4)),
    and the values there."""
    outputs = [vr[n] for n in names]
    samples = [np.array(slave.getReal(outputs))]
    for k in range(4):
        slave.doStep(k * h, h)
        samples.append(np.array(slave.getReal(outputs)))
        if k == 1:  # at t = 2h, the middle of the five samples
            first = np.array(slave.getRealOutputDerivatives(outputs, [1] * len(outputs)))
            second = np.array(slave.getRealOutputDerivatives(outputs, [2] * len(outputs)))
    y_2, y_1, y0, y1, y2 = samples
    first_fd = (4 * (y1 - y_1) / (2 * h) - (y2 - y_2) / (4 * h)) / 3
    second_fd = (4 * (y1 - 2 * y0 + y_1) / h**2 - (y2 - 2 * y0 + y_2) / (4 * h**2)) / 3
    return first, second, first_fd, second_fd, dict(zip(names, y0))


def _assert_agree(names, exact, fd, order, rtol):
    scale = np.maximum(np.abs(fd), 1e-3)
    worst = int(np.argmax(np.abs(exact - fd) / scale))
    print(f"order {order}: largest relative |FMU - differences| {np.abs(exact - fd)[worst] / scale[worst]:.2e} "
          f"({names[worst]}; bound {rtol:g})")
    assert np.all(np.abs(exact - fd) <= rtol * scale), (
        f"order {order} of {names[worst]}: {exact[worst]!r} from the FMU, {fd[worst]!r} by differences"
    )


@pytest.mark.parametrize("model", MODELS)
def test_output_derivatives_of_every_model_equal_finite_differences_of_its_outputs(fmu_path, tmp_path, model):
    with open_instance(fmu_path(model), tmp_path, "CS", name="outputs") as slave:
        # Differences over 1 ms steps need the states to far better than that.
        vr = model_cases.initialize(slave, CASES[model], tolerance=1e-12)
        # The inputs move too: their derivatives enter the outputs' (through the states').
        inputs = model_cases.inputs(slave.description)
        n = len(inputs)
        slave.setRealInputDerivatives(
            [vr[u] for u in inputs] * 2, [1] * n + [2] * n, [0.3 * (i + 1) for i in range(n)] + [-0.5] * n
        )
        names = model_cases.outputs(slave.description)
        first, second, first_fd, second_fd, _ = _output_derivatives_and_differences(slave, vr, names)
        assert slave.log.errors() == []
    _assert_agree(names, first, first_fd, 1, 1e-6)
    _assert_agree(names, second, second_fd, 2, 1e-5)


def test_the_pendulums_output_derivatives_follow_its_input_derivatives_and_the_energy_theorem(fmu, tmp_path):
    with open_instance(fmu, tmp_path, "CS", name="energy") as slave:
        vr = _initialize(slave, [0.1, 0.3, -0.2, 0.5, -0.4, 0.3], 0.7)
        # The input moves too: its derivatives enter the outputs' (e.g. the third derivative
        # of q1 through dq1'').
        slave.setRealInputDerivatives([vr["tau"], vr["tau"]], [1, 2], [-1.5, 4.0])
        names = OUTPUTS
        first, second, first_fd, second_fd, middle = _output_derivatives_and_differences(slave, vr, names)
    _assert_agree(names, first, first_fd, 1, 1e-6)
    _assert_agree(names, second, second_fd, 2, 1e-6)
    # Energy theorem: the force on the cart is the only power input; tau(2h) from its polynomial.
    tau = 0.7 - 1.5 * 2e-3 + 0.5 * 4.0 * (2e-3) ** 2
    assert first[names.index("energy")] == pytest.approx(middle["dq1"] * tau, rel=1e-12)


def test_derivative_orders_beyond_two_and_non_outputs_are_refused_with_a_log_line(fmu, tmp_path):
    with open_instance(fmu, tmp_path, "CS", name="orders") as slave:
        vr = _initialize(slave, X0, 0.0)
        assert refused(slave.getRealOutputDerivatives, [vr["energy"]], [3]) == FMI2_ERROR
        assert slave.log.errors() == [
            f"fmi2GetRealOutputDerivatives: order 3 for value reference {vr['energy']} is not supported: "
            'orders 1 to 2 are (maxOutputDerivativeOrder="2")'
        ]
        slave.reset()
        vr = _initialize(slave, X0, 0.0)
        slave.log.clear()
        assert refused(slave.setRealInputDerivatives, [vr["q1"]], [1], [1.0]) == FMI2_ERROR
        assert slave.log.errors() == [
            f"fmi2SetRealInputDerivatives: value reference {vr['q1']} (q1) is not an input"
        ]
