"""Physical nonsense from a host is refused, naming the parameter and the rule.

Written from the physics, not from the crates: masses, lengths and principal moments of
inertia are positive; an inertia matrix is symmetric positive definite and its principal
moments obey the triangle inequality (J1 + J2 >= J3 and permutations, equivalently
tr(J)/2 - J is positive semi-definite: it is the second-moment matrix of the mass
distribution); nothing may be NaN or infinite. A value-by-value rule is checked by
fmi2SetReal, a rule across parameters by fmi2ExitInitializationMode; either way the
call returns fmi2Error with one line naming the parameter and the rule, and nothing of
a refused call is applied.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from conftest import packaged_models
from fmi2_ctypes import Host, Status, get_reals, instantiate, set_reals
from packaged import load
from robustness_figures import FIGURES

MODELS = packaged_models()

# The parameters of each model that physics (or the actuator) requires to be > 0: masses,
# lengths, principal moments of inertia, gravity, a saturation limit, rotor constants, and the
# gains of a PD law (a negative or zero gain destabilises the joint it acts on).
POSITIVE = {
    "DoubleInvertedPendulum": ["m1", "m2", "m3", "l2", "l3", "g"],
    "Quadrotor": ["m", "L", "g", "Ixx", "Iyy", "Izz"],
    "Manipulator": ["m1", "m2", "l1", "Izz1", "Izz2", "g"],
    "PendulumLqr": ["tau_max"],
    "QuadrotorController": ["m", "g", "L", "rotor_torque_coefficient", "max_rotor_thrust"],
    "ManipulatorPd": ["m1", "m2", "l1", "g", "kp_q1", "kd_q1", "kp_q2", "kd_q2"],
}
# Parameters that may be 0 but never negative: the Mellinger-Kumar gains (0 switches a term
# off; a negative gain pushes away from the setpoint).
NON_NEGATIVE = {
    "QuadrotorController": ["kp_xy", "kd_xy", "kp_z", "kd_z", "kR_xy", "kw_xy", "kR_z", "kw_z"],
}
# Inertia matrices as (Jxx, Jyy, Jzz, Jxy, Jxz, Jyz) parameter names.
INERTIA_MATRICES = {"Quadrotor": ("Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz")}

NOT_POSITIVE = {"zero": 0.0, "negative": -1.0, "smallest negative": -5e-324}
NOT_FINITE = {"NaN": math.nan, "+Inf": math.inf, "-Inf": -math.inf}


def fresh(model: str):
    info, library = load(model)
    instance = instantiate(library, Host(), info, name=b"physics")
    assert instance.component
    return info, instance


def refused_once(instance, name: str, rule_words: tuple[str, ...]) -> str:
    errors = [line.message for line in instance.take_lines() if line.status >= Status.ERROR]
    assert len(errors) == 1, errors
    assert name in errors[0] and any(w in errors[0] for w in rule_words), errors[0]
    return errors[0]


def starts(info, names) -> dict[int, float]:
    return {info.by_name(n).value_reference: float(info.by_name(n).start) for n in names}


def test_every_packaged_model_has_its_physical_rules_listed_here():
    missing = [m for m in MODELS if m not in POSITIVE]
    assert not missing, f"list the masses, lengths and inertias of {missing} in POSITIVE"
    empty = [m for m in MODELS if not POSITIVE[m] + NON_NEGATIVE.get(m, [])]
    assert not empty, f"{empty}: a model without a single sign rule tests nothing here"


@pytest.mark.parametrize("model", [m for m in MODELS if m in NON_NEGATIVE])
def test_negative_gains_are_refused_at_set_time_and_zero_is_accepted(model):
    info = load(model)[0]
    for name in NON_NEGATIVE[model]:
        vr = info.by_name(name).value_reference
        for label, bad in {"negative": -1.0, "smallest negative": -5e-324, **NOT_FINITE}.items():
            _, instance = fresh(model)
            assert set_reals(instance, {vr: bad}) == Status.ERROR, f"{name} = {bad}"
            FIGURES.bad_kinds[f"physical nonsense: {label} gain"] += 1
            refused_once(instance, name, (">= 0", "non-negative") if label not in NOT_FINITE else ("finite",))
            assert get_reals(instance, [vr]) == (Status.OK, [float(info.by_name(name).start)])
            instance.free()
        _, instance = fresh(model)
        assert set_reals(instance, {vr: 0.0}) == Status.OK, f"{name} = 0 switches the term off"
        assert instance.call("fmi2EnterInitializationMode") == Status.OK
        assert get_reals(instance, [vr]) == (Status.OK, [0.0])
        assert instance.call("fmi2ExitInitializationMode") == Status.OK, [l.message for l in instance.take_lines()]
        instance.free()


@pytest.mark.parametrize("model", MODELS)
def test_zero_negative_and_non_finite_masses_lengths_and_inertias_are_refused_at_set_time(model):
    info = load(model)[0]
    for name in POSITIVE[model]:
        for label, bad in {**NOT_POSITIVE, **NOT_FINITE}.items():
            _, instance = fresh(model)
            vr = info.by_name(name).value_reference
            assert set_reals(instance, {vr: bad}) == Status.ERROR, f"{name} = {bad}"
            FIGURES.bad_kinds[f"physical nonsense: {label} mass, length or inertia"] += 1
            refused_once(instance, name, ("> 0", "positive") if label in NOT_POSITIVE else ("finite",))
            # Reading is allowed in the error state: the start value is still there.
            assert get_reals(instance, [vr]) == (Status.OK, [float(info.by_name(name).start)])
            instance.free()


@pytest.mark.parametrize("model", MODELS)
def test_nan_in_any_parameter_input_or_initial_state_is_refused_and_nothing_is_half_applied(model):
    info = load(model)[0]
    settable = [v for v in info.settable("instantiated") if v.type == "Real"]
    for victim in settable:
        other = next(v for v in settable if v is not victim)
        _, instance = fresh(model)
        # One call: a valid new value for another variable, then NaN.
        changed = float(other.start) * 1.5 + 1.0
        status = set_reals(instance, {other.value_reference: changed, victim.value_reference: math.nan})
        assert status == Status.ERROR, victim.name
        FIGURES.bad_kinds["physical nonsense: NaN in a parameter, input or initial state"] += 1
        refused_once(instance, victim.name, ("finite",))
        assert get_reals(instance, [other.value_reference]) == (Status.OK, [float(other.start)]), (
            f"{other.name} was set by a refused call"
        )
        instance.free()


def rotation(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


def entries(j: np.ndarray) -> tuple[float, ...]:
    return (j[0, 0], j[1, 1], j[2, 2], j[0, 1], j[0, 2], j[1, 2])


def admissible(j: np.ndarray) -> bool:
    """Positive definite, and tr(J)/2 - J positive semi-definite (the triangle inequality)."""
    return bool(np.all(np.linalg.eigvalsh(j) > 0) and np.all(np.linalg.eigvalsh(np.trace(j) / 2 * np.eye(3) - j) >= -1e-15))


BODY = np.diag([3.0e-3, 4.0e-3, 6.0e-3])  # a box: 3 + 4 >= 6
TILT = rotation([1.0, 2.0, 0.5], 0.7)
INERTIA_CASES = {
    "principal axes (valid)": BODY,
    "rotated body axes, products of inertia (valid)": TILT @ BODY @ TILT.T,
    "thin rod along z, J = diag(1, 1, 0) limit (valid up to the triangle equality)": np.diag([1e-3, 1e-3, 1e-9]),
    "not positive definite: Jxy > sqrt(Jxx Jyy)": np.array(
        [[3e-3, 5e-3, 0.0], [5e-3, 4e-3, 0.0], [0.0, 0.0, 6e-3]]
    ),
    "indefinite through products of inertia": np.array(
        [[3e-3, 0.0, 4e-3], [0.0, 4e-3, 0.0], [4e-3, 0.0, 6e-3]]
    ),
    "triangle inequality violated: Jzz > Jxx + Jyy": np.diag([1e-3, 2e-3, 4e-3]),
    "triangle inequality violated in rotated axes": TILT @ np.diag([1e-3, 2e-3, 4e-3]) @ TILT.T,
}


@pytest.mark.parametrize("model", [m for m in MODELS if m in INERTIA_MATRICES])
@pytest.mark.parametrize("case", list(INERTIA_CASES))
def test_an_inertia_matrix_that_is_not_physical_is_refused_when_initialization_ends(model, case):
    info = load(model)[0]
    j = INERTIA_CASES[case]
    names = INERTIA_MATRICES[model]
    _, instance = fresh(model)
    values = dict(zip((info.by_name(n).value_reference for n in names), entries(j)))
    # Each entry on its own is acceptable (positive diagonal, finite products).
    assert set_reals(instance, values) == Status.OK
    assert instance.call("fmi2EnterInitializationMode") == Status.OK
    status = instance.call("fmi2ExitInitializationMode")
    if admissible(j):
        assert status == Status.OK, [line.message for line in instance.take_lines()]
    else:
        FIGURES.bad_kinds["physical nonsense: inertia matrix not positive definite or violating the triangle inequality"] += 1
        assert status == Status.ERROR
        message = refused_once(instance, "inertia", ("positive definite", "triangle"))
        assert "fmi2ExitInitializationMode" in message
        # Not initialized: no step is possible, and a reset makes the instance usable again.
        assert instance.call("fmi2DoStep", 0.0, 0.01, 1) == Status.ERROR
        assert instance.call("fmi2Reset") == Status.OK
        instance.take_lines()
    instance.free()
