"""A panic in model code, through the packaged test-only FMU PanicProbe (tests/models/).

A panic in the derivatives (during fmi2DoStep), in the outputs (fmi2GetReal) or in the
parameter check (fmi2ExitInitializationMode), with a string or another payload, must
come back as fmi2Fatal with one log line naming the function, leave that instance in
"fatal" where every call but freeing is refused, and leave the host process and the
other instances of the FMU untouched.
"""

from __future__ import annotations

import random

import pytest

import fmi2_standard as std
from fmi2_ctypes import Host, Status, get_reals, set_reals
from packaged import load_test_model
from robustness_figures import FIGURES
from test_torture_states import check_cell
from torture import Slot, Torturer, drive

MODEL = "PanicProbe"
STEP = 0.01


def torturer() -> Torturer:
    info, library = load_test_model(MODEL)
    return Torturer(library, Host(), info, random.Random(3), FIGURES)


def vr(name: str) -> int:
    return load_test_model(MODEL)[0].by_name(name).value_reference


def panic_in_a_step(torturer: Torturer, slot: Slot) -> None:
    """From stepComplete to fatal: the derivatives panic inside fmi2DoStep."""
    assert set_reals(slot.instance, {vr("panic_in"): 13.0}) == Status.OK
    assert slot.instance.call("fmi2DoStep", slot.reference.time, STEP, 1) == Status.FATAL
    slot.instance.take_lines()
    slot.reference.values[vr("panic_in")] = 13.0
    slot.reference.state = std.FATAL


# How each panic is provoked: the values set in stepComplete (or, for the parameter
# check, before initialization), the function that runs the panicking code and the
# text its log line must carry.
PANICS = {
    "derivatives, during fmi2DoStep": ({"panic_in": 13.0}, "fmi2DoStep", "derivatives panicked on request"),
    "derivatives with a non-string payload": ({"panic_in": 42.0}, "fmi2DoStep", "unknown panic"),
    "outputs, during fmi2GetReal": ({"panic_in": 7.0}, "fmi2GetReal", "outputs panicked on request"),
    "parameter check, during fmi2ExitInitializationMode": (
        {"panic_in_check": 1.0},
        "fmi2ExitInitializationMode",
        "parameter check panicked on request",
    ),
}


def trajectory(t: Torturer, slot: Slot, steps: int) -> list[float]:
    out = []
    for _ in range(steps):
        assert slot.instance.call("fmi2DoStep", slot.reference.time, STEP, 1) == Status.OK
        slot.reference.time += STEP
        out.append(get_reals(slot.instance, [vr("x")])[1][0])
    return out


def stepping_instance(t: Torturer) -> Slot:
    """Initialized at t = 0 with u = 1 (the same start time for all: an adaptive solver's
    rounding depends on it)."""
    slot = t.new_instance()
    instance = slot.instance
    assert instance.call("fmi2SetupExperiment", 0, 0.0, 0.0, 0, 0.0) == Status.OK
    assert instance.call("fmi2EnterInitializationMode") == Status.OK
    assert set_reals(instance, {vr("u"): 1.0}) == Status.OK
    assert instance.call("fmi2ExitInitializationMode") == Status.OK
    slot.reference.values[vr("u")] = 1.0
    slot.reference.state, slot.reference.time = std.STEP_COMPLETE, 0.0
    return slot


@pytest.mark.parametrize("where", list(PANICS))
def test_a_panic_becomes_fatal_with_one_line_and_the_host_and_other_instances_live_on(where):
    values, function, text = PANICS[where]
    t = torturer()
    bystander = stepping_instance(t)
    before = trajectory(t, bystander, 5)

    victim = t.new_instance()
    if function == "fmi2ExitInitializationMode":
        assert set_reals(victim.instance, {vr(n): v for n, v in values.items()}) == Status.OK
        assert victim.instance.call("fmi2EnterInitializationMode") == Status.OK
        status = victim.instance.call(function)
    else:
        drive(t, victim, std.STEP_COMPLETE)
        assert set_reals(victim.instance, {vr(n): v for n, v in values.items()}) == Status.OK
        if function == "fmi2DoStep":
            status = victim.instance.call(function, victim.reference.time, STEP, 1)
        else:
            status = get_reals(victim.instance, [vr("y")])[0]
    FIGURES.add("model panics caught")
    assert status == Status.FATAL
    lines = [line for line in victim.instance.take_lines() if line.status >= Status.ERROR]
    assert len(lines) == 1 and lines[0].status == Status.FATAL, [line.message for line in lines]
    assert lines[0].category == "logStatusFatal"
    assert lines[0].message.startswith(function) and text in lines[0].message, lines[0].message

    # Only freeing is left: every other function is refused for the state.
    victim.reference.state = std.FATAL
    for other in std.INSTANCE_FUNCTIONS:
        if other != "fmi2FreeInstance":
            t.perform(victim, other)
    t.perform(victim, "fmi2FreeInstance")

    # The other instance steps on as if nothing happened: its next steps equal those of
    # an instance that never shared the process with a panic.
    after = trajectory(t, bystander, 5)
    fresh = stepping_instance(t)
    assert before + after == trajectory(t, fresh, 10)
    t.perform(bystander, "fmi2FreeInstance")
    t.perform(fresh, "fmi2FreeInstance")


def test_every_function_in_every_state_including_fatal_returns_what_the_cs_table_says():
    t = torturer()
    states = [s for s in std.CO_SIMULATION_STATES if s not in (std.STEP_IN_PROGRESS, std.STEP_CANCELED)]
    for state in states:
        for function in std.INSTANCE_FUNCTIONS:
            check_cell(t, state, function, fatal_drive=panic_in_a_step)
