"""Instances and FMU states cannot be mixed up between FMUs (issue 12, finding 3).

Two FMUs' libraries loaded in one process (dlopen, RTLD_LOCAL), an instance of one
initialized and stepped: every function of the other FMU given that instance, or given an
FMU state of it, returns fmi2Error and changes nothing; the refusal is logged once through
the instance's own logger (its host callback and instance name), naming the function and
both models. Before the mark identified the model, DoubleInvertedPendulum's fmi2DoStep
stepped a Quadrotor instance and returned fmi2OK, and other pairs ended in an index panic
turned into fmi2Fatal.
"""

from __future__ import annotations

import ctypes
import itertools

import pytest

from conftest import packaged_models
from fmi2_ctypes import Host, Instance, Status, get_reals, instantiate, real_array, vr_array
from packaged import load
from robustness_figures import FIGURES

MODELS = packaged_models()
PAIRS = [(owner, other) for owner, other in itertools.permutations(MODELS, 2)]


def stepped(model: str) -> tuple[Instance, list[int]]:
    """An instance of `model`, initialized and stepped once, and its Real value references."""
    info, library = load(model)
    instance = instantiate(library, Host(), info, name=f"{model}-instance".encode())
    assert instance.component
    assert instance.call("fmi2SetupExperiment", 0, 0.0, 0.0, 0, 0.0) == Status.OK
    assert instance.call("fmi2EnterInitializationMode") == Status.OK
    assert instance.call("fmi2ExitInitializationMode") == Status.OK
    assert instance.call("fmi2DoStep", 0.0, 0.01, 1) == Status.OK
    instance.take_lines()
    return instance, [v.value_reference for v in info.of_type("Real")]


def foreign_calls(vrs: list[int], state: ctypes.c_void_p):
    """(function, arguments) of the other FMU, each given the instance (and its FMU state)."""
    n = len(vrs)
    out = real_array([0.0] * n)
    status_out = ctypes.c_double(0.0)
    new_state = ctypes.c_void_p(None)
    size = ctypes.c_size_t(0)
    return [
        ("fmi2DoStep", (0.01, 0.01, 1)),
        ("fmi2GetReal", (vr_array(vrs), n, out)),
        ("fmi2SetReal", (vr_array(vrs[:1]), 1, real_array([1.0]))),
        ("fmi2GetRealStatus", (2, ctypes.byref(status_out))),
        ("fmi2GetFMUstate", (ctypes.byref(new_state),)),
        ("fmi2SetFMUstate", (state,)),
        ("fmi2SerializedFMUstateSize", (state, ctypes.byref(size))),
        ("fmi2FreeFMUstate", (ctypes.byref(state),)),
        ("fmi2Terminate", ()),
        ("fmi2Reset", ()),
    ]


@pytest.mark.parametrize("owner,other", PAIRS, ids=[f"{a}-given-to-{b}" for a, b in PAIRS])
def test_an_instance_of_another_fmu_is_refused_and_left_as_it_was(owner, other):
    instance, vrs = stepped(owner)
    own = instance.library
    foreign = load(other)[1]
    state = ctypes.c_void_p(None)
    assert instance.call("fmi2GetFMUstate", ctypes.byref(state)) == Status.OK
    before = get_reals(instance, vrs)
    assert before[0] == Status.OK
    instance.take_lines()
    for function, arguments in foreign_calls(vrs, state):
        status = getattr(foreign, function)(instance.component, *arguments)
        FIGURES.bad_kinds["another FMU's instance"] += 1
        assert status == Status.ERROR, f"{other}'s {function} on a {owner} instance returned {Status(status).name}"
        lines = instance.take_lines()
        assert [line.status for line in lines] == [Status.ERROR], (function, [line.message for line in lines])
        assert lines[0].message.startswith(f"{function}: the component is 0x"), lines[0].message
        assert f"an instance of the model {owner}, not of {other}" in lines[0].message, lines[0].message
        assert lines[0].instance_name == f"{owner}-instance".encode()
    foreign.fmi2FreeInstance(instance.component)
    assert [line.status for line in instance.take_lines()] == [Status.ERROR]
    assert state.value, f"{other}'s fmi2FreeFMUstate freed a {owner} FMU state"
    # Untouched: the same values, and its own FMU goes on with it (the step from 0.01 on).
    assert get_reals(instance, vrs) == before
    assert instance.call("fmi2DoStep", 0.01, 0.01, 1) == Status.OK
    assert instance.call("fmi2SetFMUstate", state) == Status.OK
    assert get_reals(instance, vrs) == before
    assert instance.call("fmi2FreeFMUstate", ctypes.byref(state)) == Status.OK
    assert [line for line in instance.take_lines() if line.status >= Status.WARNING] == []
    instance.free()


@pytest.mark.parametrize("owner,other", PAIRS, ids=[f"{a}-state-to-{b}" for a, b in PAIRS])
def test_an_fmu_state_of_another_fmu_is_refused_by_set_fmu_state_and_changes_nothing(owner, other):
    theirs, _ = stepped(owner)
    ours, vrs = stepped(other)
    state = ctypes.c_void_p(None)
    assert theirs.call("fmi2GetFMUstate", ctypes.byref(state)) == Status.OK
    before = get_reals(ours, vrs)
    for function, arguments in [
        ("fmi2SetFMUstate", (state,)),
        ("fmi2SerializedFMUstateSize", (state, ctypes.byref(ctypes.c_size_t(0)))),
        ("fmi2FreeFMUstate", (ctypes.byref(state),)),
    ]:
        assert ours.call(function, *arguments) == Status.ERROR, function
        FIGURES.bad_kinds["another FMU's FMU state"] += 1
        errors = [line.message for line in ours.take_lines() if line.status >= Status.ERROR]
        assert len(errors) == 1, errors
        assert errors[0].startswith(f"{function}: FMUstate is 0x"), errors[0]
        assert f"an FMU state of the model {owner}, not of {other}" in errors[0], errors[0]
        assert ours.call("fmi2Reset") == Status.OK
        ours.take_lines()
        assert ours.call("fmi2SetupExperiment", 0, 0.0, 0.0, 0, 0.0) == Status.OK
        assert ours.call("fmi2EnterInitializationMode") == Status.OK
        assert ours.call("fmi2ExitInitializationMode") == Status.OK
        assert ours.call("fmi2DoStep", 0.0, 0.01, 1) == Status.OK
    assert get_reals(ours, vrs) == before
    assert state.value
    assert theirs.call("fmi2FreeFMUstate", ctypes.byref(state)) == Status.OK
    theirs.free()
    ours.free()
