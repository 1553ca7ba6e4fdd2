"""The packaged Manipulator.fmu against an independent integration of the equations of NTNU TTK4130 exercise 10, Problem 4
(``reference_manipulator.py``, scipy DOP853 at rtol = atol = 1e-12), with non-zero initial
states and time-varying inputs that the host applies step by step.

Its energy and passivity are in ``test_lagrangian_theory.py``; the checks every FMU passes
(fmpy validate, fmutool, libcosim, ...) in ``test_fmu_checks.py``.
"""

from __future__ import annotations

import numpy as np
import pytest

import cosim
import reference_manipulator as ref

MODEL = "Manipulator"
STATES = list(ref.STATE_NAMES)
STEP = 0.01
STEPS = 500  # 5 s
STATE_ATOL = 1e-5


def _tracking_controller(p: ref.Parameters):
    """PD with gravity compensation towards a moving reference: arm 2 stays on arm 1."""

    def law(t: float, q1: float, q2: float, dq1: float, dq2: float) -> dict[str, float]:
        q1_ref = 0.8 + 0.5 * np.sin(1.3 * t)
        q2_ref = 0.5 + 0.2 * np.sin(2.1 * t)
        return {
            "tau1": 20.0 * (q1_ref - q1) - 4.0 * dq1 + (p.m1 * p.l1 + p.m2 * q2) * p.g * np.cos(q1),
            "tau2": 30.0 * (q2_ref - q2) - 5.0 * dq2 + p.m2 * p.g * np.sin(q1),
        }

    return law


def _open_loop(_p: ref.Parameters):
    """Torque and force as functions of time only; arm 2 drifts along arm 1 as it pleases."""

    def law(t: float, *_state: float) -> dict[str, float]:
        return {"tau1": 3.0 * np.sin(2.0 * t) + 1.0, "tau2": 0.8 * np.cos(3.0 * t)}

    return law


CASES = {
    "default_parameters_tracking_controller": ({}, [0.4, 0.6, -0.5, 0.3], _tracking_controller),
    "changed_parameters_open_loop": (
        {"m1": 1.4, "m2": 0.35, "l1": 0.45, "Izz1": 0.1, "Izz2": 0.01, "g": 9.7},
        [1.0, 0.3, 0.8, -0.4],
        _open_loop,
    ),
}


@pytest.mark.parametrize("case", list(CASES))
def test_states_match_the_seeds_equations_to_1e_5_over_5_s_with_host_applied_inputs(fmu_path, tmp_path, case):
    parameters, x0, make_law = CASES[case]
    p = ref.Parameters(**parameters)
    law = make_law(p)
    run = cosim.step_fmu(
        fmu_path(MODEL),
        tmp_path,
        step=STEP,
        steps=STEPS,
        outputs=STATES,
        parameters=parameters,
        start_values=dict(zip(STATES, x0)),
        inputs=lambda t, y: law(t, *(y[n] for n in STATES)),
    )
    fmu_states = run.stack(STATES)
    np.testing.assert_array_equal(fmu_states[0], x0, err_msg="start values were not applied")

    expected = cosim.integrate_reference(
        lambda x, u: ref.rhs(p, x, u["tau1"], u["tau2"]),
        x0,
        step=STEP,
        steps=STEPS,
        inputs=lambda t, x: law(t, *x),
    )
    assert np.ptp(run["tau1"]) > 1.0, "the input did not vary"
    error = np.abs(fmu_states - expected)
    worst = np.unravel_index(np.argmax(error), error.shape)
    print(f"{case}: max |FMU - reference| = {error.max():.2e} (bound {STATE_ATOL:g})")
    assert error.max() <= STATE_ATOL, (
        f"max |FMU - reference| = {error.max():.3e} for {STATES[worst[1]]} at t = {run.time[worst[0]]:.2f} s; "
        + ", ".join(f"{n} {e:.2e}" for n, e in zip(STATES, error.max(axis=0)))
    )
