"""Seeded random sequences of legal and illegal calls on several instances at once.

A seeded generator drives at least 100 000 calls, spread over every packaged FMU with
four live instances each, interleaved, one of them a Model Exchange instance. Each instance lifetime gets a host of its own
temper: careful (almost every call allowed and valid, so sequences get deep: hundreds of
steps, terminations, resets), careless, or hostile (a third of the calls outside their
states, four in ten with bad arguments). Every status is
compared with the reference model (the standard's Co-Simulation table in
:mod:`fmi2_standard`), every log with the one line the call must give, and values read
back with what the host set. A failure prints the seed and the last calls.
"""

from __future__ import annotations

import random

import fmi2_standard as std
from conftest import packaged_models
from fmi2_ctypes import Host
from packaged import load
from robustness_figures import FIGURES
from fmi2_ctypes import FMI2_CO_SIMULATION, FMI2_MODEL_EXCHANGE
from torture import TABLES, Slot, Torturer

SEED = 20_261_213
CALLS = 120_000
INSTANCES_PER_MODEL = 4
# Host tempers: (weight, share of calls the state allows, share of valid arguments).
TEMPERS = {"careful": (0.45, 0.995, 0.99), "careless": (0.35, 0.95, 0.9), "hostile": (0.2, 0.7, 0.6)}
BAD_COMPONENT_SHARE = 0.005
# In the error state a host that wants to go on resets.
RESET_AFTER_ERROR = 0.3
# How often a function is picked among those the state allows, as a host runs a
# simulation: set up, initialize, then mostly steps with values set and read between
# them; ending (terminate, reset, free) is rare, so lifetimes are long. Functions the FMU
# does not support (their capability flag is false) are picked rarely.
WEIGHTS = {
    "fmi2SetupExperiment": 2.0,
    "fmi2EnterInitializationMode": 4.0,
    "fmi2ExitInitializationMode": 4.0,
    "fmi2DoStep": 30.0,
    "fmi2SetTime": 10.0,
    "fmi2SetContinuousStates": 5.0,
    "fmi2GetDerivatives": 10.0,
    "fmi2EnterContinuousTimeMode": 4.0,
    "fmi2GetReal": 4.0,
    "fmi2SetReal": 4.0,
    "fmi2Terminate": 0.2,
    "fmi2Reset": 0.2,
    "fmi2FreeInstance": 0.1,
}
OTHER_WEIGHT = 0.5
UNSUPPORTED_WEIGHT = 0.02


def pick_function(rng: random.Random, torturer: Torturer, slot: Slot, legal_share: float) -> str:
    state = slot.reference.state
    if state == std.ERROR and rng.random() < RESET_AFTER_ERROR:
        return "fmi2Reset"
    if rng.random() < legal_share:
        table = TABLES[slot.reference.kind]
        legal = [f for f in std.INSTANCE_FUNCTIONS if std.allowed(table, f, state)]
        if legal:
            unsupported = torturer.calls.unsupported
            weights = [UNSUPPORTED_WEIGHT if f in unsupported else WEIGHTS.get(f, OTHER_WEIGHT) for f in legal]
            return rng.choices(legal, weights)[0]
    return rng.choice(std.INSTANCE_FUNCTIONS)


def pick_kind(rng: random.Random, kinds, valid_share: float) -> str:
    valid = [k for k in kinds if k.startswith("valid")]
    bad = [k for k in kinds if not k.startswith("valid")]
    if bad and rng.random() >= valid_share:
        return rng.choice(bad)
    if not valid:
        return rng.choice(bad)
    return "valid" if "valid" in valid and rng.random() < 0.7 else rng.choice(valid)


def test_random_sequences_on_several_instances_match_the_reference_model_of_the_state_table():
    rng = random.Random(SEED)
    slots = []
    tempers = {}
    for model in packaged_models():
        info, library = load(model)
        torturer = Torturer(library, Host(), info, random.Random(rng.random()), FIGURES)
        # One instance of each model is a Model Exchange one where the FMU has that interface.
        kinds = [FMI2_CO_SIMULATION] * INSTANCES_PER_MODEL
        if info.model_exchange is not None:
            kinds[-1] = FMI2_MODEL_EXCHANGE
        slots += [(torturer, Slot(), kind) for kind in kinds]
    for _ in range(CALLS):
        torturer, slot, kind = rng.choice(slots)
        if slot.instance is None:
            new = torturer.new_instance(fmu_type=kind, logging_on=rng.random() < 0.05)
            slot.instance, slot.reference = new.instance, new.reference
            name = rng.choices(list(TEMPERS), [w for w, _, _ in TEMPERS.values()])[0]
            tempers[id(slot)] = TEMPERS[name][1:]
            FIGURES.add(f"{name} host lifetimes")
            continue
        legal_share, valid_share = tempers[id(slot)]
        function = pick_function(rng, torturer, slot, legal_share)
        kind = pick_kind(rng, torturer.calls.kinds(function, slot.reference), valid_share)
        component = "instance"
        if rng.random() < BAD_COMPONENT_SHARE:
            component = rng.choice(["NULL", "foreign"])
        torturer.perform(slot, function, kind, component)
        FIGURES.add("random calls")
    for torturer, slot, _ in slots:
        if slot.instance is not None:
            torturer.perform(slot, "fmi2FreeInstance")
    assert FIGURES.counts["random calls"] >= 100_000
