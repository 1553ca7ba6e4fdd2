"""The call sequences of FMI 2.0, written from the standard (not from the crate).

FMI 2.0.4 §4.2.4 tabulates, for Co-Simulation, in which state of the slave each
function may be called; §2.1.3 says what a returned status does to the state
(fmi2Error: the instance is in state *error*, fmi2Fatal: *fatal*); the state
diagram of §4.2.4 gives the transitions of successful calls. This module is that
table and those transitions, as data, for the reference model of the robustness tests.

The Model Exchange table of §3.2.3 and its transitions follow in the same form. A
function that is not in an interface's table at all (fmi2DoStep for Model Exchange,
fmi2SetTime for Co-Simulation) is not part of that interface: a call returns fmi2Error.
"""

from __future__ import annotations

INSTANTIATED = "instantiated"
INITIALIZATION_MODE = "initializationMode"
STEP_COMPLETE = "stepComplete"
STEP_IN_PROGRESS = "stepInProgress"
STEP_FAILED = "stepFailed"
STEP_CANCELED = "stepCanceled"
TERMINATED = "terminated"
ERROR = "error"
FATAL = "fatal"

CO_SIMULATION_STATES = (
    INSTANTIATED,
    INITIALIZATION_MODE,
    STEP_COMPLETE,
    STEP_IN_PROGRESS,
    STEP_FAILED,
    STEP_CANCELED,
    TERMINATED,
    ERROR,
    FATAL,
)


def _states(*names: str) -> frozenset[str]:
    return frozenset(names)


_ALL_BUT_FATAL = frozenset(CO_SIMULATION_STATES) - {FATAL}
_FREE_OR_RESET = _ALL_BUT_FATAL - {STEP_IN_PROGRESS}
_GET = _states(INITIALIZATION_MODE, STEP_COMPLETE, STEP_FAILED, STEP_CANCELED, TERMINATED, ERROR)
_SET = _states(INSTANTIATED, INITIALIZATION_MODE, STEP_COMPLETE)
_STATUS = _states(STEP_COMPLETE, STEP_IN_PROGRESS, STEP_FAILED, TERMINATED)

# FMI 2.0.4 §4.2.4, the table "calling sequence of Co-Simulation C functions": the states
# in which each function that takes an instance may be called. fmi2GetTypesPlatform and
# fmi2GetVersion take none and are allowed everywhere; fmi2Instantiate only in "start".
# The Model Exchange functions are not part of a Co-Simulation slave's table at all.
CO_SIMULATION_TABLE: dict[str, frozenset[str]] = {
    "fmi2SetDebugLogging": _ALL_BUT_FATAL,
    "fmi2FreeInstance": _FREE_OR_RESET,
    "fmi2SetupExperiment": _states(INSTANTIATED),
    "fmi2EnterInitializationMode": _states(INSTANTIATED),
    "fmi2ExitInitializationMode": _states(INITIALIZATION_MODE),
    "fmi2Terminate": _states(STEP_COMPLETE, STEP_FAILED),
    "fmi2Reset": _FREE_OR_RESET,
    "fmi2GetReal": _GET,
    "fmi2GetInteger": _GET,
    "fmi2GetBoolean": _GET,
    "fmi2GetString": _GET,
    "fmi2SetReal": _SET,
    "fmi2SetInteger": _SET,
    "fmi2SetBoolean": _SET,
    "fmi2SetString": _SET,
    "fmi2GetFMUstate": _FREE_OR_RESET,
    "fmi2SetFMUstate": _FREE_OR_RESET,
    "fmi2FreeFMUstate": _FREE_OR_RESET,
    "fmi2SerializedFMUstateSize": _FREE_OR_RESET,
    "fmi2SerializeFMUstate": _FREE_OR_RESET,
    "fmi2DeSerializeFMUstate": _FREE_OR_RESET,
    "fmi2GetDirectionalDerivative": _GET,
    "fmi2SetRealInputDerivatives": _SET,
    "fmi2GetRealOutputDerivatives": _states(STEP_COMPLETE, STEP_FAILED, STEP_CANCELED, TERMINATED, ERROR),
    "fmi2DoStep": _states(STEP_COMPLETE),
    "fmi2CancelStep": _states(STEP_IN_PROGRESS),
    "fmi2GetStatus": _STATUS,
    "fmi2GetRealStatus": _STATUS,
    "fmi2GetIntegerStatus": _STATUS,
    "fmi2GetBooleanStatus": _STATUS,
    "fmi2GetStringStatus": _STATUS,
}

MODEL_EXCHANGE_FUNCTIONS = (
    "fmi2EnterEventMode",
    "fmi2NewDiscreteStates",
    "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep",
    "fmi2SetTime",
    "fmi2SetContinuousStates",
    "fmi2GetDerivatives",
    "fmi2GetEventIndicators",
    "fmi2GetContinuousStates",
    "fmi2GetNominalsOfContinuousStates",
)

# Every function that takes an instance, in the order of fmi2FunctionTypes.h.
INSTANCE_FUNCTIONS = tuple(CO_SIMULATION_TABLE) + MODEL_EXCHANGE_FUNCTIONS


def allowed(table: dict[str, frozenset[str]], function: str, state: str) -> bool:
    return state in table.get(function, frozenset())


# Status codes (fmi2Status).
OK, WARNING, DISCARD, ERROR_STATUS, FATAL_STATUS, PENDING = range(6)


def after_failure(status: int, state: str) -> str:
    """§2.1.3: fmi2Fatal puts an instance in "fatal", fmi2Error in "error"; "fatal" is never left."""
    return FATAL if status == FATAL_STATUS or state == FATAL else ERROR


def next_co_simulation_state(function: str, status: int, state: str) -> str:
    """The state after `function` returned `status` in `state` (§2.1.3 and §4.2.4)."""
    if status in (ERROR_STATUS, FATAL_STATUS):
        return after_failure(status, state)
    if function == "fmi2DoStep":
        return {OK: STEP_COMPLETE, WARNING: STEP_COMPLETE, DISCARD: STEP_FAILED, PENDING: STEP_IN_PROGRESS}[status]
    if status == DISCARD:
        return state
    return {
        "fmi2EnterInitializationMode": INITIALIZATION_MODE,
        "fmi2ExitInitializationMode": STEP_COMPLETE,
        "fmi2Terminate": TERMINATED,
        "fmi2Reset": INSTANTIATED,
        "fmi2CancelStep": STEP_CANCELED,
    }.get(function, state)


# ----------------------------------------------------------------------------------
# Model Exchange (FMI 2.0.4 §3.2.3)
# ----------------------------------------------------------------------------------

EVENT_MODE = "eventMode"
CONTINUOUS_TIME_MODE = "continuousTimeMode"

MODEL_EXCHANGE_STATES = (
    INSTANTIATED,
    INITIALIZATION_MODE,
    EVENT_MODE,
    CONTINUOUS_TIME_MODE,
    TERMINATED,
    ERROR,
    FATAL,
)

_ME_ALL_BUT_FATAL = frozenset(MODEL_EXCHANGE_STATES) - {FATAL}
_ME_GET = _states(INITIALIZATION_MODE, EVENT_MODE, CONTINUOUS_TIME_MODE, TERMINATED, ERROR)
_ME_EVALUATED = _states(EVENT_MODE, CONTINUOUS_TIME_MODE, TERMINATED, ERROR)

# The table "calling sequence of Model Exchange C functions".
MODEL_EXCHANGE_TABLE: dict[str, frozenset[str]] = {
    "fmi2SetDebugLogging": _ME_ALL_BUT_FATAL,
    "fmi2FreeInstance": _ME_ALL_BUT_FATAL,
    "fmi2SetupExperiment": _states(INSTANTIATED),
    "fmi2EnterInitializationMode": _states(INSTANTIATED),
    "fmi2ExitInitializationMode": _states(INITIALIZATION_MODE),
    "fmi2Terminate": _states(EVENT_MODE, CONTINUOUS_TIME_MODE),
    "fmi2Reset": _ME_ALL_BUT_FATAL,
    "fmi2GetReal": _ME_GET,
    "fmi2GetInteger": _ME_GET,
    "fmi2GetBoolean": _ME_GET,
    "fmi2GetString": _ME_GET,
    "fmi2SetReal": _states(INSTANTIATED, INITIALIZATION_MODE, EVENT_MODE, CONTINUOUS_TIME_MODE),
    "fmi2SetInteger": _states(INSTANTIATED, INITIALIZATION_MODE, EVENT_MODE),
    "fmi2SetBoolean": _states(INSTANTIATED, INITIALIZATION_MODE, EVENT_MODE),
    "fmi2SetString": _states(INSTANTIATED, INITIALIZATION_MODE, EVENT_MODE),
    "fmi2GetFMUstate": _ME_ALL_BUT_FATAL,
    "fmi2SetFMUstate": _ME_ALL_BUT_FATAL,
    "fmi2FreeFMUstate": _ME_ALL_BUT_FATAL,
    "fmi2SerializedFMUstateSize": _ME_ALL_BUT_FATAL,
    "fmi2SerializeFMUstate": _ME_ALL_BUT_FATAL,
    "fmi2DeSerializeFMUstate": _ME_ALL_BUT_FATAL,
    "fmi2GetDirectionalDerivative": _ME_GET,
    "fmi2EnterEventMode": _states(EVENT_MODE, CONTINUOUS_TIME_MODE),
    "fmi2NewDiscreteStates": _states(EVENT_MODE),
    "fmi2EnterContinuousTimeMode": _states(EVENT_MODE),
    "fmi2CompletedIntegratorStep": _states(CONTINUOUS_TIME_MODE),
    "fmi2SetTime": _states(EVENT_MODE, CONTINUOUS_TIME_MODE),
    "fmi2SetContinuousStates": _states(CONTINUOUS_TIME_MODE),
    "fmi2GetEventIndicators": _ME_GET,
    "fmi2GetContinuousStates": _ME_GET,
    "fmi2GetDerivatives": _ME_EVALUATED,
    "fmi2GetNominalsOfContinuousStates": _ME_EVALUATED | {INSTANTIATED},
}


def next_model_exchange_state(function: str, status: int, state: str) -> str:
    """The state after `function` returned `status` in `state` (§2.1.3 and §3.2.3)."""
    if status in (ERROR_STATUS, FATAL_STATUS):
        return after_failure(status, state)
    if status == DISCARD:
        return state
    return {
        "fmi2EnterInitializationMode": INITIALIZATION_MODE,
        "fmi2ExitInitializationMode": EVENT_MODE,
        "fmi2EnterEventMode": EVENT_MODE,
        "fmi2EnterContinuousTimeMode": CONTINUOUS_TIME_MODE,
        "fmi2Terminate": TERMINATED,
        "fmi2Reset": INSTANTIATED,
    }.get(function, state)
