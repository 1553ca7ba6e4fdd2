"""The machinery of the C-API torture tests: argument builders and a checked call.

For every function of the FMI 2.0 API that takes an instance, :class:`Calls` knows how
to build its arguments by *kind*: ``valid`` (what a careful host passes in the current
state), and the bad kinds a careless or hostile host passes (NULL arrays with a count,
a count of 2^31, unknown value references, NaN, a step size of 0, ...). Each kind says
what the standard wants back when the state allows the call.

:class:`Reference` is the reference model of one instance: its state in the standard's
table (:mod:`fmi2_standard`), its time, and the parameter and input values a host set.
:meth:`Torturer.perform` runs one call on the real library and checks it against the
reference: the status, the log (one line naming the function, and for a call outside
its states exactly ``"<function> is not allowed in state <state>"``), the values read
back, then moves the reference on. Nothing here knows a model; it reads the FMU's
``modelDescription.xml``.
"""

from __future__ import annotations

import collections
import ctypes
import math
import random
from dataclasses import dataclass, field
from typing import Callable

import fmi2_standard as std
from robustness_figures import Figures
from fmi2_ctypes import (
    DO_STEP_STATUS,
    FMI2_CO_SIMULATION,
    FMI2_MODEL_EXCHANGE,
    LAST_SUCCESSFUL_TIME,
    PENDING_STATUS,
    TERMINATED,
    Host,
    Instance,
    Library,
    ModelInfo,
    Status,
    instantiate,
    int_array,
    real_array,
    string_array,
    vr_array,
)

class EventInfo(ctypes.Structure):
    """fmi2EventInfo."""

    _fields_ = [
        ("newDiscreteStatesNeeded", ctypes.c_int),
        ("terminateSimulation", ctypes.c_int),
        ("nominalsOfContinuousStatesChanged", ctypes.c_int),
        ("valuesOfContinuousStatesChanged", ctypes.c_int),
        ("nextEventTimeDefined", ctypes.c_int),
        ("nextEventTime", ctypes.c_double),
    ]


HUGE_COUNT = 2**31
ONE_MIB = 1 << 20
UNKNOWN_VR = 987_654_321
EPSILON = 2.0**-52
HUGE_INPUT = 1e308  # finite, so accepted; it overflows the first stage of any integrator


@dataclass
class Call:
    """Arguments of one call and what the standard wants when the state allows it."""

    args: tuple
    expect: int = Status.OK
    # What the log must hold afterwards: "none" (no error line), "named" (one error line
    # that names the function) or "unsupported" (one error line: "<function> is not
    # supported ...").
    lines: str = "none"
    # Runs after a call that returned the expected status in an allowed state.
    after: Callable[[int], None] | None = None
    keep: tuple = ()
    # Runs just before the call when the state allows it, on the instance (to read values
    # the arguments are made of); its log is not the call's.
    prepare: Callable[[Instance], object] | None = None


@dataclass
class Reference:
    """The reference model of one instance."""

    info: ModelInfo
    state: str = std.INSTANTIATED
    time: float = 0.0
    start_time: float = 0.0
    stop_time: float | None = None
    values: dict[int, float] = field(default_factory=dict)
    kind: int = FMI2_CO_SIMULATION
    # (communication point, end) of the step that returned fmi2Discard.
    failed_step: tuple[float, float] | None = None
    # The FMU states a host holds: address -> the reference as it was saved.
    fmu_states: dict[int, dict] = field(default_factory=dict)
    # Serialized FMU states: bytes -> the reference as it was saved.
    serialized: dict[bytes, dict] = field(default_factory=dict)

    SAVED = ("state", "time", "start_time", "stop_time", "failed_step")

    def snapshot(self) -> dict:
        saved = {name: getattr(self, name) for name in self.SAVED}
        saved["values"] = dict(self.values)
        return saved

    def restore(self, saved: dict):
        for name in self.SAVED:
            setattr(self, name, saved[name])
        self.values = dict(saved["values"])

    def __post_init__(self):
        self.reset()

    @property
    def huge_inputs(self) -> bool:
        """Whether an input holds 1e308, which makes the next step fail (fmi2Discard)."""
        return any(
            self.values[v.value_reference] == HUGE_INPUT
            for v in self.info.of_type(self.VALUE_TYPE)
            if v.causality == "input"
        )

    # The state of a new instance, and the type of the variables whose values are tracked.
    INITIAL_STATE = std.INSTANTIATED
    VALUE_TYPE = "Real"

    def reset(self):
        self.state = self.INITIAL_STATE
        self.time = 0.0
        self.start_time = 0.0
        self.stop_time = None
        self.failed_step = None
        self.values = {
            v.value_reference: self.start_value(v)
            for v in self.info.of_type(self.VALUE_TYPE)
            if v.causality in ("parameter", "input")
        }

    @staticmethod
    def start_value(v):
        return float(v.start)


@dataclass
class Slot:
    """An instance of the random test: the real one and its reference model."""

    instance: Instance | None = None
    reference: Reference | None = None


class Mismatch(AssertionError):
    pass


# The standard's table and transitions for each kind of instance (fmuType).
TABLES = {FMI2_CO_SIMULATION: std.CO_SIMULATION_TABLE, FMI2_MODEL_EXCHANGE: std.MODEL_EXCHANGE_TABLE}
NEXT_STATE = {
    FMI2_CO_SIMULATION: std.next_co_simulation_state,
    FMI2_MODEL_EXCHANGE: std.next_model_exchange_state,
}
INTERFACE_NAMES = {FMI2_CO_SIMULATION: "Co-Simulation", FMI2_MODEL_EXCHANGE: "Model Exchange"}


class Fmi2Api:
    """What :class:`Torturer` needs to know of a standard, for FMI 2.0 (FMI 3.0's is
    :class:`torture3.Fmi3Api`): its state machines, how to instantiate, free and probe."""

    prefix = "fmi2"
    fatal = std.FATAL
    after_error = std.ERROR
    default_kind = FMI2_CO_SIMULATION
    instance_functions = std.INSTANCE_FUNCTIONS

    @staticmethod
    def part_of(kind, function: str) -> bool:
        return function in TABLES[kind]

    @staticmethod
    def open_cell(kind, function: str, state: str) -> bool:
        """Whether the standard leaves open if `function` may be called in `state` (FMI 2.0's
        tables leave no cell open)."""
        return False

    @staticmethod
    def allowed(kind, function: str, state: str) -> bool:
        return std.allowed(TABLES[kind], function, state)

    @staticmethod
    def next_state(kind, function: str, status: int, state: str) -> str:
        return NEXT_STATE[kind](function, status, state)

    @staticmethod
    def calls(info: ModelInfo, rng: random.Random) -> "Calls":
        return Calls(info, rng)

    @staticmethod
    def instantiate(library, host, info, kind, **kwargs) -> Instance:
        return instantiate(library, host, info, fmu_type=kind, **kwargs)

    @staticmethod
    def ready(kind) -> tuple[str, str]:
        """A state where the instance runs, and a call that shows it does."""
        if kind == FMI2_CO_SIMULATION:
            return std.STEP_COMPLETE, "fmi2DoStep"
        return std.CONTINUOUS_TIME_MODE, "fmi2GetDerivatives"

    @staticmethod
    def probe_call(reference) -> tuple[str, tuple]:
        """A call that the state of `reference` does not allow (its line names the state):
        fmi2CancelStep, allowed only in stepInProgress (never reached: fmi2DoStep is
        synchronous); on a Model Exchange instance fmi2NewDiscreteStates (allowed only in
        eventMode) or, in eventMode, fmi2CompletedIntegratorStep."""
        if reference.kind == FMI2_CO_SIMULATION:
            return "fmi2CancelStep", ()
        if reference.state == std.EVENT_MODE:
            return "fmi2CompletedIntegratorStep", (1, None, None)
        return "fmi2NewDiscreteStates", (None,)


# The capability flag (FMI 2.0.4 §4.3.1) that says whether an optional function works.
CAPABILITIES = {
    "fmi2GetFMUstate": "canGetAndSetFMUstate",
    "fmi2SetFMUstate": "canGetAndSetFMUstate",
    "fmi2FreeFMUstate": "canGetAndSetFMUstate",
    "fmi2SerializedFMUstateSize": "canSerializeFMUstate",
    "fmi2SerializeFMUstate": "canSerializeFMUstate",
    "fmi2DeSerializeFMUstate": "canSerializeFMUstate",
    "fmi2GetDirectionalDerivative": "providesDirectionalDerivative",
    "fmi2SetRealInputDerivatives": "canInterpolateInputs",
    "fmi2GetRealOutputDerivatives": "maxOutputDerivativeOrder",
}


def unsupported_functions(info: ModelInfo) -> frozenset[str]:
    """The optional functions whose capability flag is false: they answer fmi2Error."""

    def capable(flag: str) -> bool:
        if flag == "maxOutputDerivativeOrder":
            return int((info.co_simulation or {}).get(flag, "0")) > 0
        return info.flag("cs", flag)

    return frozenset(f for f, flag in CAPABILITIES.items() if not capable(flag))


class Calls:
    """Argument builders by function and kind for one model."""

    prefix = "fmi2"

    def __init__(self, info: ModelInfo, rng: random.Random):
        self.info = info
        self.rng = rng
        self.reals = [v.value_reference for v in info.of_type("Real")]
        self.integers = [v.value_reference for v in info.of_type("Integer", "Enumeration")]
        self.booleans = [v.value_reference for v in info.of_type("Boolean")]
        self.strings = [v.value_reference for v in info.of_type("String")]
        self.inputs = [v for v in info.of_type("Real") if v.causality == "input"]
        self.states = [v.value_reference for v in info.states]
        self.derivatives = [v.value_reference for v in info.derivatives]
        self.settable_cache = {
            state: info.settable(state, types=("Real", "Integer", "Enumeration", "Boolean", "String"))
            for state in (std.INSTANTIATED, std.INITIALIZATION_MODE, std.STEP_COMPLETE, std.EVENT_MODE,
                          std.CONTINUOUS_TIME_MODE)
        }
        self.unsupported = unsupported_functions(info)
        self.foreign = ctypes.create_string_buffer(bytes(rng.randrange(256) for _ in range(256)))
        self.builders: dict[str, Callable[[Reference], dict[str, Callable[[], Call]]]] = {
            name: getattr(self, "_" + name[4:]) for name in std.INSTANCE_FUNCTIONS
        }

    # ----- shared pieces ------------------------------------------------------------

    def kinds(self, function: str, reference: Reference) -> dict[str, Callable[[], Call]]:
        return self.builders[function](reference)

    def reference(self, kind) -> Reference:
        """The reference model of a new instance of interface `kind`."""
        return Reference(self.info, kind=kind)

    def never_valid(self, kind) -> frozenset[str]:
        """Functions no call of which is valid on this FMU (FMI 2.0: none)."""
        return frozenset()

    def _array_kinds(self, vrs: list[int], make_out, named_type: str, wrong_type: list[int]):
        """Bad arrays of a get or set: NULL with a count, 2^31, unknown and wrong-type vrs."""
        some = vrs[:1] or [UNKNOWN_VR]
        kinds = {
            "NULL vr array with nvr > 0": lambda: Call((None, 1, make_out(1)), Status.ERROR, "named"),
            "NULL value array with nvr > 0": lambda: Call((vr_array(some), 1, None), Status.ERROR, "named"),
            "nvr = 2^31": lambda: Call((vr_array(some), HUGE_COUNT, make_out(1)), Status.ERROR, "named"),
            "unknown value reference": lambda: Call(
                (vr_array([UNKNOWN_VR]), 1, make_out(1)), Status.ERROR, "named"
            ),
            "value reference 2^32-1": lambda: Call((vr_array([2**32 - 1]), 1, make_out(1)), Status.ERROR, "named"),
        }
        if wrong_type:
            kinds[f"value reference of another type than {named_type}"] = lambda: Call(
                (vr_array(wrong_type[:1]), 1, make_out(1)), Status.ERROR, "named"
            )
        return kinds

    # ----- common functions ---------------------------------------------------------

    def _SetDebugLogging(self, ref):
        declared = [c.encode() for c in self.info.log_categories]

        def categories(names):
            array = string_array(names)
            return Call((1, len(names), array), Status.OK, keep=(array,))

        def unknown(name):
            call = categories([name])
            call.expect = Status.WARNING
            return call

        return {
            "valid": lambda: Call((0, 0, None)),
            "valid categories": lambda: categories(self.rng.sample(declared, min(2, len(declared)))),
            "NULL categories with nCategories > 0": lambda: Call((1, 2, None), Status.ERROR, "named"),
            "NULL category string": lambda: Call((1, 1, string_array([None])), Status.ERROR, "named"),
            "nCategories = 2^31": lambda: Call((1, HUGE_COUNT, string_array([b"logAll"])), Status.ERROR, "named"),
            "unknown category": lambda: unknown(b"logNoSuchCategory"),
            "category not UTF-8": lambda: unknown(b"log\xff\xfe\x80"),
            "category of 1 MiB": lambda: unknown(b"c" * ONE_MIB),
        }

    def _SetupExperiment(self, ref):
        def setup(tolerance_defined, tolerance, start, stop_defined, stop):
            def after(_status):
                ref.start_time = start
                ref.time = start
                ref.stop_time = stop if stop_defined else None

            return Call((tolerance_defined, tolerance, start, stop_defined, stop), after=after)

        def bad(*args):
            return Call(args, Status.ERROR, "named")

        start = self.rng.choice([0.0, 0.0, 1.5, -2.0, 1e3])
        nan, inf = math.nan, math.inf
        return {
            "valid": lambda: setup(1, 1e-6, start, 1, start + 50.0),
            "valid without stop time": lambda: setup(0, 0.0, start, 0, 0.0),
            "valid: undefined tolerance and stop time are NaN": lambda: setup(0, nan, start, 0, nan),
            "startTime NaN": lambda: bad(0, 0.0, nan, 0, 0.0),
            "startTime Inf": lambda: bad(0, 0.0, inf, 0, 0.0),
            "tolerance 0": lambda: bad(1, 0.0, 0.0, 0, 0.0),
            "tolerance negative": lambda: bad(1, -1e-6, 0.0, 0, 0.0),
            "tolerance NaN": lambda: bad(1, nan, 0.0, 0, 0.0),
            "stopTime before startTime": lambda: bad(0, 0.0, 1.0, 1, 0.5),
            "stopTime NaN": lambda: bad(0, 0.0, 0.0, 1, nan),
        }

    def _EnterInitializationMode(self, ref):
        def after(_status):
            ref.time = ref.start_time

        return {"valid": lambda: Call((), after=after)}

    def _ExitInitializationMode(self, ref):
        return {"valid": lambda: Call(())}

    def _Terminate(self, ref):
        return {"valid": lambda: Call(())}

    def _Reset(self, ref):
        return {"valid": lambda: Call((), after=lambda _s: ref.reset())}

    def _FreeInstance(self, ref):
        return {"valid": lambda: Call(())}

    def _GetReal(self, ref):
        def get():
            vrs = [self.rng.choice(self.reals) for _ in range(self.rng.randint(1, 2 * len(self.reals)))]
            out = real_array([math.nan] * len(vrs))

            def after(status):
                if status != Status.OK:
                    return
                if not all(math.isfinite(v) for v in out):
                    raise Mismatch(f"fmi2GetReal returned fmi2OK with non-finite values {list(out)}")
                for vr, value in zip(vrs, out):
                    expected = ref.values.get(vr)
                    if expected is not None and value != expected:
                        raise Mismatch(f"fmi2GetReal(vr {vr}) = {value}, but the host set {expected}")
                if ref.state == std.STEP_FAILED:
                    for vr, value in zip(vrs, out):
                        if vr in self.states and not math.isfinite(value):
                            raise Mismatch(f"state vr {vr} = {value} after fmi2Discard: the last good state is lost")

            expect = frozenset({Status.OK, Status.DISCARD}) if self._may_discard_reads(ref) else Status.OK
            return Call((vr_array(vrs), len(vrs), out), expect, after=after, keep=(out,))

        kinds = {
            "valid": get,
            "valid: nvr = 0 with NULL arrays": lambda: Call((None, 0, None)),
        }
        kinds.update(self._array_kinds(self.reals, real_array_of, "Real", self.integers + self.booleans))
        return kinds

    def _typed_get(self, vrs, make_out, type_name):
        def get():
            return Call((vr_array(vrs), len(vrs), make_out(len(vrs))))

        kinds = {"valid": get}
        kinds.update(self._array_kinds(vrs, make_out, type_name, self.reals))
        return kinds

    def _GetInteger(self, ref):
        return self._typed_get(self.integers, int_array_of, "Integer")

    def _GetBoolean(self, ref):
        return self._typed_get(self.booleans, int_array_of, "Boolean")

    def _GetString(self, ref):
        return self._typed_get(self.strings, string_array_of, "String")

    def _SetReal(self, ref):
        settable = [v for v in self.settable_cache.get(ref.state, []) if v.type == "Real"]
        values = ref.values

        def new_value(v):
            if v.causality == "input":
                start = float(v.start)
                return start + self.rng.uniform(-0.1, 0.1) * (abs(start) + 1.0)
            # Parameters keep their values: a random one could break a rule across parameters.
            return values.get(v.value_reference, float(v.start))

        def set_values(assignments: dict[int, float], expect=Status.OK, lines="none"):
            vrs = list(assignments)
            array = real_array(assignments.values())

            def after(_status):
                for vr, value in assignments.items():
                    if vr in values:
                        values[vr] = value

            return Call((vr_array(vrs), len(vrs), array), expect, lines, after if expect == Status.OK else None)

        def valid():
            chosen = self.rng.sample(settable, self.rng.randint(0, len(settable))) if settable else []
            return set_values({v.value_reference: new_value(v) for v in chosen})

        kinds = {"valid": valid}
        checked = [v for v in settable if v.causality in ("parameter", "input")]
        if checked:
            for label, bad in (("NaN", math.nan), ("+Inf", math.inf), ("-Inf", -math.inf)):
                kinds[f"{label} for a parameter or input"] = lambda bad=bad: set_values(
                    {self.rng.choice(checked).value_reference: bad}, Status.ERROR, "named"
                )
        if len(settable) >= 2:

            def half_valid():
                good, bad = self.rng.sample(settable, 2)
                current = values.get(good.value_reference, float(good.start))
                return set_values(
                    {good.value_reference: current * 1.5 + 1.0, bad.value_reference: math.nan},
                    Status.ERROR,
                    "named",
                )

            kinds["one valid and one NaN value in one call"] = half_valid
        not_settable = [v for v in self.info.of_type("Real") if v not in settable]
        if not_settable:
            kinds["variable not settable in this state"] = lambda: set_values(
                {self.rng.choice(not_settable).value_reference: 1.0}, Status.ERROR, "named"
            )
        if ref.state == std.STEP_COMPLETE and self.inputs:
            kinds["valid: inputs of 1e308"] = lambda: set_values(
                {v.value_reference: HUGE_INPUT for v in self.inputs}
            )
        kinds.update(self._array_kinds(self.reals, real_array_of, "Real", self.integers + self.booleans))
        return kinds

    def _typed_set(self, ref, starts: dict[int, object], make_array, type_name):
        settable = [
            v.value_reference for v in self.settable_cache.get(ref.state, []) if v.value_reference in starts
        ]
        values = [starts[vr] for vr in settable]
        kinds = {"valid": lambda: Call((vr_array(settable), len(settable), make_array(values)))}
        kinds.update(self._array_kinds(list(starts), lambda n: make_array([None] * n), type_name, self.reals))
        return kinds

    def _SetInteger(self, ref):
        starts = {v.value_reference: int(v.start) for v in self.info.of_type("Integer", "Enumeration")}
        return self._typed_set(ref, starts, lambda vs: int_array([v or 0 for v in vs]), "Integer")

    def _SetBoolean(self, ref):
        starts = {v.value_reference: int(v.start in ("true", "1")) for v in self.info.of_type("Boolean")}
        return self._typed_set(ref, starts, lambda vs: int_array([v or 0 for v in vs]), "Boolean")

    def _SetString(self, ref):
        starts = {v.value_reference: (v.start or "").encode() for v in self.info.of_type("String")}
        kinds = self._typed_set(ref, starts, string_array, "String")
        # A String variable if there is one, else an unknown value reference: either way
        # the FMU must not read more than nvr strings, nor trust one of them.
        vr = vr_array((self.strings or [UNKNOWN_VR])[:1])
        expect = Status.ERROR
        for label, text in (
            ("NULL string", None),
            ("string not UTF-8", b"\xff\xfe\xc3\x28"),
            ("string of 1 MiB", b"s" * ONE_MIB),
        ):
            kinds[label] = lambda text=text: Call((vr, 1, string_array([text])), expect, "named")
        return kinds

    # ----- FMU state ----------------------------------------------------------------

    def optional(self, function: str, args, **kwargs) -> Call:
        """A call of an optional function: fmi2Error with "not supported" without its capability."""
        if function in self.unsupported:
            return Call(args, Status.ERROR, "unsupported", **kwargs)
        return Call(args, **kwargs)

    def _fmu_state_kinds(self, function: str, make_args, handle_kinds: bool = True):
        """Bad FMU-state pointers for a function whose arguments `make_args(state)` builds."""
        kinds = {}
        if handle_kinds:
            kinds["NULL FMUstate"] = lambda: Call(make_args(None), Status.ERROR, "named")
            kinds["foreign FMUstate (not from this FMU)"] = lambda: Call(
                make_args(ctypes.addressof(self.foreign)), Status.ERROR, "named"
            )
        return kinds

    def _some_state(self, ref):
        return self.rng.choice(list(ref.fmu_states)) if ref.fmu_states else None

    def _GetFMUstate(self, ref):
        def get(existing=None):
            holder = ctypes.c_void_p(existing)

            def after(_status):
                if not holder.value or (existing and holder.value != existing):
                    raise Mismatch(f"fmi2GetFMUstate gave {holder.value}, asked to fill {existing}")
                ref.fmu_states[holder.value] = ref.snapshot()

            return self.optional("fmi2GetFMUstate", (ctypes.byref(holder),), after=after, keep=(holder,))

        kinds = {"valid": get, "NULL pointer to the FMUstate": lambda: Call((None,), Status.ERROR, "named")}
        if ref.fmu_states:
            kinds["valid: overwrite a state held"] = lambda: get(self._some_state(ref))
        foreign = ctypes.c_void_p(ctypes.addressof(self.foreign))
        kinds["foreign FMUstate to overwrite"] = lambda: Call((ctypes.byref(foreign),), Status.ERROR, "named")
        return kinds

    def _SetFMUstate(self, ref):
        def restore():
            state = self._some_state(ref)
            return self.optional("fmi2SetFMUstate", (state,), after=lambda _s: ref.restore(ref.fmu_states[state]))

        kinds = self._fmu_state_kinds("fmi2SetFMUstate", lambda state: (state,))
        if ref.fmu_states:
            kinds["valid"] = restore
        return kinds

    def _FreeFMUstate(self, ref):
        def free(state):
            holder = ctypes.c_void_p(state)

            def after(_status):
                if holder.value:
                    raise Mismatch("fmi2FreeFMUstate left the host's pointer set")
                ref.fmu_states.pop(state, None)

            return self.optional("fmi2FreeFMUstate", (ctypes.byref(holder),), after=after, keep=(holder,))

        kinds = {
            "valid: a NULL FMUstate is ignored": lambda: free(None),
            "NULL pointer to the FMUstate": lambda: Call((None,), Status.ERROR, "named"),
        }
        foreign = ctypes.c_void_p(ctypes.addressof(self.foreign))
        kinds["foreign FMUstate (not from this FMU)"] = lambda: Call((ctypes.byref(foreign),), Status.ERROR, "named")
        if ref.fmu_states:
            kinds["valid"] = lambda: free(self._some_state(ref))
        return kinds

    def _SerializedFMUstateSize(self, ref):
        def size_of(state):
            size = ctypes.c_size_t(0)

            def after(_status):
                if size.value < 16:
                    raise Mismatch(f"fmi2SerializedFMUstateSize = {size.value}")
                ref.fmu_states[state]["size"] = size.value

            return self.optional("fmi2SerializedFMUstateSize", (state, ctypes.byref(size)), after=after, keep=(size,))

        size = ctypes.c_size_t()
        kinds = self._fmu_state_kinds("fmi2SerializedFMUstateSize", lambda state: (state, ctypes.byref(size)))
        if ref.fmu_states:
            state = self._some_state(ref)
            kinds["valid"] = lambda: size_of(state)
            kinds["NULL size pointer"] = lambda: Call((state, None), Status.ERROR, "named")
        return kinds

    def _SerializeFMUstate(self, ref):
        buffer = ctypes.create_string_buffer(64)
        kinds = self._fmu_state_kinds("fmi2SerializeFMUstate", lambda state: (state, buffer, 64))
        sized = [s for s, saved in ref.fmu_states.items() if "size" in saved]
        if sized:
            state = self.rng.choice(sized)
            n = ref.fmu_states[state]["size"]
            out = ctypes.create_string_buffer(n)

            def after(_status):
                ref.serialized[out.raw] = ref.fmu_states[state]

            kinds["valid"] = lambda: self.optional("fmi2SerializeFMUstate", (state, out, n), after=after, keep=(out,))
            kinds["size smaller than the state"] = lambda: Call((state, out, n - 1), Status.ERROR, "named")
            kinds["NULL buffer with size > 0"] = lambda: Call((state, None, n), Status.ERROR, "named")
        return kinds

    def _DeSerializeFMUstate(self, ref):
        def deserialize(data: bytes, expect=Status.OK, lines="none", saved=None):
            holder = ctypes.c_void_p()
            array = ctypes.create_string_buffer(data, max(len(data), 1))

            def after(_status):
                if not holder.value:
                    raise Mismatch("fmi2DeSerializeFMUstate gave no FMU state")
                ref.fmu_states[holder.value] = dict(saved)

            call = self.optional(
                "fmi2DeSerializeFMUstate", (array, len(data), ctypes.byref(holder)), keep=(array, holder)
            )
            if expect != Status.OK:
                return Call(call.args, expect, lines, keep=call.keep)
            call.after = after
            return call

        rng = self.rng
        kinds = {
            "serialized state of random bytes": lambda: deserialize(
                bytes(rng.randrange(256) for _ in range(rng.randint(1, 400))), Status.ERROR, "named"
            ),
            "serialized state of 0 bytes": lambda: deserialize(b"", Status.ERROR, "named"),
            "NULL serialized state with size > 0": lambda: Call((None, 16, ctypes.byref(ctypes.c_void_p())),
                                                               Status.ERROR, "named"),
            "NULL pointer to the new FMUstate": lambda: Call((ctypes.create_string_buffer(8), 8, None),
                                                            Status.ERROR, "named"),
        }
        if ref.serialized:
            data, saved = rng.choice(list(ref.serialized.items()))
            flip = rng.randrange(len(data))
            corrupted = data[:flip] + bytes([data[flip] ^ (1 << rng.randrange(8))]) + data[flip + 1 :]
            kinds["valid"] = lambda: deserialize(data, saved=saved)
            kinds["serialized state truncated"] = lambda: deserialize(
                data[: rng.randrange(len(data))], Status.ERROR, "named"
            )
            kinds["serialized state with bytes appended"] = lambda: deserialize(
                data + bytes(rng.randint(1, 64)), Status.ERROR, "named"
            )
            kinds["serialized state with one bit flipped"] = lambda: deserialize(corrupted, Status.ERROR, "named")
        return kinds

    def _GetDirectionalDerivative(self, ref):
        # Knowns in every state: inputs and the states a host sets (initial="exact").
        unknowns = self.derivatives
        knowns = [v.value_reference for v in self.inputs] + [
            v.value_reference for v in self.info.states if v.initial == "exact"
        ]
        seed = real_array([1.0] * len(knowns))
        out = real_array([0.0] * len(unknowns))
        args = (vr_array(unknowns), len(unknowns), vr_array(knowns), len(knowns), seed, out)
        return {"valid": lambda: self._finite_read("fmi2GetDirectionalDerivative", args, out, ref, keep=(seed, out))}

    # ----- Model Exchange functions (on a Co-Simulation instance: not part of it) -------

    def _EnterEventMode(self, ref):
        return {"valid": lambda: Call(())}

    def _NewDiscreteStates(self, ref):
        def new_discrete_states():
            info = EventInfo()

            def after(_status):
                # No model here has events: nothing to iterate, nothing to end.
                if info.newDiscreteStatesNeeded or info.terminateSimulation or info.nextEventTimeDefined:
                    raise Mismatch(f"fmi2NewDiscreteStates reports events of a model without events: {info}")

            return Call((ctypes.byref(info),), after=after, keep=(info,))

        return {"valid": new_discrete_states, "NULL fmi2EventInfo": lambda: Call((None,), Status.ERROR, "named")}

    def _EnterContinuousTimeMode(self, ref):
        return {"valid": lambda: Call(())}

    def _CompletedIntegratorStep(self, ref):
        def completed():
            enter, terminate = ctypes.c_int(7), ctypes.c_int(7)

            def after(_status):
                if (enter.value, terminate.value) != (0, 0):
                    raise Mismatch(f"enterEventMode = {enter.value}, terminateSimulation = {terminate.value}")

            return Call((1, ctypes.byref(enter), ctypes.byref(terminate)), after=after, keep=(enter, terminate))

        out = ctypes.c_int()
        return {
            "valid": completed,
            "NULL enterEventMode pointer": lambda: Call((1, None, ctypes.byref(out)), Status.ERROR, "named"),
            "NULL terminateSimulation pointer": lambda: Call((1, ctypes.byref(out), None), Status.ERROR, "named"),
        }

    def _SetTime(self, ref):
        def set_time(t):
            def after(_status):
                ref.time = t

            return Call((t,), after=after)

        return {
            "valid": lambda: set_time(ref.time + self.info.step_size * self.rng.choice([0.1, 1.0])),
            "time NaN": lambda: Call((math.nan,), Status.ERROR, "named"),
            "time +Inf": lambda: Call((math.inf,), Status.ERROR, "named"),
        }

    def _state_array_kinds(self, fill_values=None):
        """Arrays of the continuous states: nx wrong, NULL with nx > 0."""
        n = len(self.states)
        return {
            "NULL array with nx > 0": lambda: Call((None, max(n, 1)), Status.ERROR, "named"),
            "nx one more than the states": lambda: Call((real_array([0.5] * (n + 1)), n + 1), Status.ERROR, "named"),
            "nx = 2^31": lambda: Call((real_array([0.5] * n), HUGE_COUNT), Status.ERROR, "named"),
        }

    def _SetContinuousStates(self, ref):
        n = len(self.states)

        def set_states():
            # The values the FMU holds, read just before (a valid point of every model).
            x = real_array([0.0] * n)
            return Call((x, n), prepare=lambda instance: instance.call(f"{self.prefix}GetContinuousStates", x, n), keep=(x,))

        kinds = {"valid": set_states}
        if n:
            kinds["NaN state"] = lambda: Call((real_array([math.nan] * n), n), Status.ERROR, "named")
        kinds.update(self._state_array_kinds())
        return kinds

    def _filled_states(self, function):
        n = len(self.states)

        def fill():
            out = real_array([math.nan] * n)

            def after(status):
                if status == Status.OK and not all(math.isfinite(v) for v in list(out)[:n]):
                    raise Mismatch(f"{function} returned fmi2OK with non-finite values {list(out)[:n]}")

            return Call((out, n), after=after, keep=(out,))

        kinds = {"valid": fill}
        kinds.update(self._state_array_kinds())
        return kinds

    def _GetDerivatives(self, ref):
        kinds = self._filled_states("fmi2GetDerivatives")
        if ref.state == std.ERROR:
            # The error state may come before initialization ever computed the calculated
            # states (a quaternion of zeros): derivatives there may be no number, fmi2Discard.
            valid = kinds["valid"]

            def either():
                call = valid()
                call.expect = frozenset({Status.OK, Status.DISCARD})
                return call

            kinds["valid"] = either
        return kinds

    def _GetEventIndicators(self, ref):
        n = self.info.number_of_event_indicators
        return {
            "valid": lambda: Call((real_array([0.0] * n), n)),
            "nz one more than the event indicators": lambda: Call((real_array([0.0] * (n + 1)), n + 1),
                                                                   Status.ERROR, "named"),
        }

    def _GetContinuousStates(self, ref):
        return self._filled_states("fmi2GetContinuousStates")

    def _GetNominalsOfContinuousStates(self, ref):
        return self._filled_states("fmi2GetNominalsOfContinuousStates")

    # ----- Co-Simulation functions --------------------------------------------------

    def _SetRealInputDerivatives(self, ref):
        vrs = [v.value_reference for v in self.inputs]
        orders = int_array([1] * len(vrs))
        values = real_array([0.0] * len(vrs))
        args = (vr_array(vrs), len(vrs), orders, values)
        return {"valid": lambda: self.optional("fmi2SetRealInputDerivatives", args)}

    def _GetRealOutputDerivatives(self, ref):
        vrs = [v.value_reference for v in self.info.of_type("Real") if v.causality == "output"]
        orders = int_array([1] * len(vrs))
        values = real_array([0.0] * len(vrs))
        args = (vr_array(vrs), len(vrs), orders, values)

        return {"valid": lambda: self._finite_read("fmi2GetRealOutputDerivatives", args, values, ref, keep=(values,))}

    def _finite_read(self, function: str, args, out, ref, keep) -> Call:
        """A valid call of an optional function that reads Reals into `out`: fmi2OK with finite
        values, or fmi2Discard where values may not be finite."""
        call = self.optional(function, args, keep=keep)
        if call.expect == Status.OK and self._may_discard_reads(ref):
            call.expect = frozenset({Status.OK, Status.DISCARD})

        def after(status):
            if status == Status.OK and not all(math.isfinite(v) for v in out):
                raise Mismatch(f"{function} returned fmi2OK with non-finite values {list(out)}")

        call.after = after
        return call

    @staticmethod
    def _may_discard_reads(ref) -> bool:
        """A read whose value would not be finite is fmi2Discard: inputs of 1e308 overflow
        derivatives and outputs, and in the error state before initialization the calculated
        states may be no number yet (a quaternion of zeros)."""
        return ref.huge_inputs or ref.state == std.ERROR

    def _DoStep(self, ref):
        step = self.info.step_size

        def step_from(point, h):
            end = point + h
            if ref.huge_inputs:
                # Inputs of 1e308 overflow the first stage of the integrator. A model without
                # states has nothing to integrate: its outputs may saturate (fmi2OK) or
                # overflow (fmi2Discard: a kept point has finite outputs).
                expect = Status.DISCARD if self.states else frozenset({Status.OK, Status.DISCARD})
                lines = "none"
            elif ref.stop_time is not None and end > ref.stop_time + 1e-6 * max(1.0, abs(ref.stop_time)):
                expect, lines = Status.ERROR, "named"
            elif ref.stop_time is not None and end > ref.stop_time:
                return None  # within rounding of the stop time: either answer is right
            else:
                expect, lines = Status.OK, "none"

            def after(status):
                if status == Status.OK:
                    ref.time = end
                else:
                    ref.failed_step = (point, end)

            return Call((point, h, self.rng.randint(0, 1)), expect, lines, after)

        def valid():
            return step_from(ref.time, step * self.rng.choice([1.0, 0.5, 0.1, 2.0]))

        def bad(point, h):
            return Call((point, h, 1), Status.ERROR, "named")

        t = ref.time
        return {
            "valid": valid,
            "valid: communication point off by one ulp": lambda: step_from(math.nextafter(t, math.inf), step),
            # A host computing t0 + n h differs from the FMU's t + h by up to 3.5 roundings.
            "valid: communication point off by rounding (4 roundings of t)": lambda: step_from(
                t + 4 * EPSILON * max(abs(t), step), step
            ),
            "h = 0": lambda: bad(t, 0.0),
            "h negative": lambda: bad(t, -step),
            "h NaN": lambda: bad(t, math.nan),
            "h +Inf": lambda: bad(t, math.inf),
            "h -Inf": lambda: bad(t, -math.inf),
            "communication point ahead by a real gap": lambda: bad(t + max(10 * step, 1e-3), step),
            "communication point behind by a step": lambda: bad(t - step, step),
            "communication point NaN": lambda: bad(math.nan, step),
        }

    def _CancelStep(self, ref):
        return {"valid": lambda: Call(())}

    def _status_kinds(self, value_type, answers: dict[int, int], check=None):
        """fmi2Get*Status: each status kind with the answer the slave can give, a NULL value
        pointer, and a kind that does not exist (no status information: fmi2Discard)."""
        kinds = {}
        for kind, expect in answers.items():

            def call(kind=kind, expect=expect):
                value = value_type()
                after = (lambda _s: check(value.value)) if check and expect == Status.OK else None
                return Call((kind, ctypes.byref(value)), expect, after=after, keep=(value,))

            kinds["valid" if not kinds else f"valid: status kind {kind}"] = call
        kinds["NULL value pointer"] = lambda: Call((DO_STEP_STATUS, None), Status.ERROR, "named")
        kinds["status kind that does not exist"] = lambda: Call(
            (12345, ctypes.byref(value_type())), Status.DISCARD
        )
        return kinds

    def _GetStatus(self, ref):
        # fmi2DoStep never returns fmi2Pending, so there is no status to report: fmi2Discard.
        return self._status_kinds(ctypes.c_int, {DO_STEP_STATUS: Status.DISCARD})

    def _GetRealStatus(self, ref):
        def check(value):
            if ref.failed_step is not None:
                # Discarded: the last good time lies within the failed step; from then on
                # the FMU must keep saying the same.
                point, end = ref.failed_step
                if not point <= value < end:
                    raise Mismatch(f"fmi2LastSuccessfulTime = {value} outside the failed step [{point}, {end})")
                ref.failed_step, ref.time = (value, math.nextafter(value, math.inf)), value
            elif value != ref.time:
                raise Mismatch(f"fmi2LastSuccessfulTime = {value}, but the steps reached {ref.time}")

        return self._status_kinds(
            ctypes.c_double, {LAST_SUCCESSFUL_TIME: Status.OK, DO_STEP_STATUS: Status.DISCARD}, check
        )

    def _GetIntegerStatus(self, ref):
        return self._status_kinds(ctypes.c_int, {DO_STEP_STATUS: Status.DISCARD})

    def _GetBooleanStatus(self, ref):
        def check(value):
            if value != 0:
                raise Mismatch(f"fmi2Terminated = {value}, but no model asks to end the simulation")

        return self._status_kinds(ctypes.c_int, {TERMINATED: Status.OK, PENDING_STATUS: Status.DISCARD}, check)

    def _GetStringStatus(self, ref):
        return self._status_kinds(ctypes.c_char_p, {PENDING_STATUS: Status.DISCARD})


def _as_set(expect) -> frozenset:
    return expect if isinstance(expect, frozenset) else frozenset({expect})


def matches(status: int, expect) -> bool:
    """Whether `status` is the one expected, or one of a set of them."""
    return status in expect if isinstance(expect, frozenset) else status == expect


def real_array_of(n: int):
    return real_array([0.0] * n)


def int_array_of(n: int):
    return int_array([0] * n)


def string_array_of(n: int):
    return string_array([None] * n)


# --------------------------------------------------------------------------
# Checked calls
# --------------------------------------------------------------------------


class Torturer:
    """Runs checked calls on instances of one FMU and counts what it tried."""

    def __init__(self, library: Library, host: Host, info: ModelInfo, rng: random.Random, figures: Figures,
                 api=Fmi2Api):
        self.library = library
        self.host = host
        self.info = info
        self.rng = rng
        self.figures = figures
        self.api = api
        self.calls = api.calls(info, rng)
        self.history: collections.deque = collections.deque(maxlen=30)

    def fail(self, message: str):
        trail = "\n".join(f"  {entry}" for entry in self.history)
        raise Mismatch(f"{self.info.model_name}: {message}\nlast calls (instance, function, kind, state, status):\n{trail}")

    def new_instance(self, fmu_type=None, **kwargs) -> Slot:
        kind = self.api.default_kind if fmu_type is None else fmu_type
        instance = self.api.instantiate(self.library, self.host, self.info, kind, **kwargs)
        self.figures.add("calls")
        self.figures.add("sequences")
        self.history.append((instance.environment, f"{self.api.prefix}Instantiate", "valid", "start",
                             instance.component))
        if not instance.component:
            self.fail(f"{self.api.prefix}Instantiate returned NULL: {[l.message for l in instance.take_lines()]}")
        instance.take_lines()
        return Slot(instance, self.calls.reference(kind))

    def perform(self, slot: Slot, function: str, kind: str = "valid", component: str = "instance") -> int | None:
        """One checked call. `component` is "instance", "NULL" or "foreign" (a pointer to
        random bytes that no fmi2Instantiate returned)."""
        instance, reference = slot.instance, slot.reference
        api = self.api
        builders = self.calls.kinds(function, reference)
        if kind not in builders:
            # "valid" needs what the instance may not hold (an FMU state to restore): then
            # another valid kind, or the first bad one.
            kind = next((k for k in builders if k.startswith("valid")), next(iter(builders)))
        call = builders[kind]()
        if call is None:
            return None
        state = reference.state
        if component != "instance":
            pointer = None if component == "NULL" else ctypes.addressof(self.calls.foreign)
            expect, lines = Status.ERROR, "none"
            self.figures.bad_kinds[f"{component} component"] += 1
        else:
            pointer = instance.component
            if function in self.calls.never_valid(reference.kind):
                # No call of it is valid on this FMU: refused wherever it is called.
                expect, lines = Status.ERROR, "named"
                if not api.allowed(reference.kind, function, state):
                    self.figures.add("illegal calls")
            elif not api.part_of(reference.kind, function):
                expect, lines = Status.ERROR, "interface"
                self.figures.add("illegal calls")
            elif api.open_cell(reference.kind, function, state):
                # The standard's text leaves the cell open: the call's answer or a refusal.
                expect, lines = frozenset({Status.ERROR}) | _as_set(call.expect), "open"
            elif not api.allowed(reference.kind, function, state):
                expect, lines = Status.ERROR, "state"
                self.figures.add("illegal calls")
            else:
                expect, lines = call.expect, call.lines
            if not kind.startswith("valid"):
                self.figures.bad_kinds[kind] += 1
        if function == f"{api.prefix}FreeInstance":
            self.free(slot, pointer, component, state)
            return None
        legal = component == "instance" and lines not in ("state", "interface") and (
            function not in self.calls.never_valid(reference.kind)
        )
        if call.prepare and legal:
            call.prepare(instance)
            instance.take_lines()
        status = getattr(self.library, function)(pointer, *call.args)
        self.figures.add("calls")
        self.history.append((instance.environment, function, kind, state, status))
        log = instance.take_lines()
        if not matches(status, expect):
            self.fail(
                f"{function} ({kind}) in state {state} returned {status}, the standard wants {expect}; log: "
                f"{[l.message[:300] for l in log]}"
            )
        if lines == "open":
            lines, legal = ("named", False) if status == Status.ERROR else (call.lines, True)
        self.check_log(function, state, lines, log)
        if component != "instance":
            return status
        if call.after and legal and matches(status, call.expect):
            try:
                call.after(status)
            except Mismatch as mismatch:
                self.fail(str(mismatch))
        # From the reference as the call left it: fmi2SetFMUstate restores a state.
        reference.state = api.next_state(reference.kind, function, status, reference.state)
        return status

    def free(self, slot: Slot, pointer, component: str, state: str):
        """fmi2FreeInstance returns nothing: what can be checked is that it logs no error
        where the standard allows it, and that the process lives on."""
        name = f"{self.api.prefix}FreeInstance"
        getattr(self.library, name)(pointer)
        self.figures.add("calls")
        self.history.append((slot.instance.environment, name, component, state, None))
        if component != "instance":
            return
        allowed = self.api.allowed(slot.reference.kind, name, state)
        # After fmi2Fatal the standard allows no call at all; freeing is still the one way
        # for a host not to leak the instance, and the FMU accepts it.
        freed = allowed or state == self.api.fatal
        self.check_log(name, state, "none" if freed else "state", slot.instance.take_lines())
        if freed:
            slot.instance = None
            slot.reference.fmu_states.clear()

    def check_log(self, function: str, state: str, expected: str, log):
        errors = [line for line in log if line.status >= Status.ERROR]
        if expected == "none":
            if errors:
                self.fail(f"{function} logged error lines on success: {[l.message for l in errors]}")
            return
        if len(errors) != 1:
            self.fail(f"{function} in state {state} logged {len(errors)} error lines, not one: {[l.message[:200] for l in errors]}")
        message = errors[0].message
        if expected == "state":
            wanted = f"{function} is not allowed in state {state}"
            if message != wanted:
                self.fail(f"log line {message!r}, expected {wanted!r}")
        elif expected == "interface":
            if not message.startswith(f"{function} is not part of"):
                self.fail(f"log line {message!r} does not say that {function} is not part of the interface")
        elif expected == "unsupported":
            if not message.startswith(f"{function} is not supported"):
                self.fail(f"log line {message!r} does not say that {function} is not supported")
        elif function not in message:
            self.fail(f"log line {message!r} does not name {function}")
        if errors[0].category not in self.info.log_categories:
            self.fail(f"log category {errors[0].category!r} is not declared in <LogCategories>")

    def probe_state(self, slot: Slot) -> str:
        """The state the FMU is really in, read from the line it logs for a call that the
        state does not allow (:meth:`Fmi2Api.probe_call`). The probe itself moves the
        instance to the state an error leads to (or leaves it fatal)."""
        slot.instance.take_lines()
        function, args = self.api.probe_call(slot.reference)
        status = slot.instance.call(function, *args)
        log = [line.message for line in slot.instance.take_lines() if line.status >= Status.ERROR]
        prefix = f"{function} is not allowed in state "
        if status != Status.ERROR or len(log) != 1 or not log[0].startswith(prefix):
            self.fail(f"state probe: {function} returned {status} and logged {log}")
        state = log[0][len(prefix) :]
        slot.reference.state = self.api.next_state(slot.reference.kind, function, status, state)
        return state


def run_after_reset(torturer: Torturer, slot: Slot, drive_to: Callable) -> None:
    """Reset, then a legal run to a running state (`drive_to`, the standard's :func:`drive`):
    the instance works again."""
    torturer.perform(slot, f"{torturer.api.prefix}Reset")
    target, check = torturer.api.ready(slot.reference.kind)
    drive_to(torturer, slot, target)
    assert torturer.perform(slot, check) == Status.OK


def drive(torturer: Torturer, slot: Slot, target: str, fatal_drive: Callable | None = None) -> bool:
    """Brings a new instance to `target` by legal calls (each checked); False when this
    model cannot reach it from a host (stepInProgress and stepCanceled need an
    asynchronous fmi2DoStep; stepFailed needs inputs that can make a step fail; fatal
    needs a model that panics: `fatal_drive(torturer, slot)` takes it there from the
    initialized state)."""
    setup = [("fmi2SetupExperiment", "valid without stop time"), ("fmi2EnterInitializationMode", "valid")]
    initialized = setup + [("fmi2ExitInitializationMode", "valid")]
    # An illegal call in "instantiated", for both interfaces, leads to "error".
    routes = {
        std.INSTANTIATED: [],
        std.INITIALIZATION_MODE: setup,
        std.TERMINATED: initialized + [("fmi2Terminate", "valid")],
        std.ERROR: [("fmi2ExitInitializationMode", "valid")],
    }
    if slot.reference.kind == FMI2_CO_SIMULATION:
        routes[std.STEP_COMPLETE] = initialized
        if torturer.calls.inputs and torturer.calls.states:
            routes[std.STEP_FAILED] = initialized + [
                ("fmi2SetReal", "valid: inputs of 1e308"),
                ("fmi2DoStep", "valid"),
            ]
    else:
        routes[std.EVENT_MODE] = initialized
        routes[std.CONTINUOUS_TIME_MODE] = initialized + [("fmi2EnterContinuousTimeMode", "valid")]
    if fatal_drive is not None:
        routes[std.FATAL] = initialized + [fatal_drive]
    if target not in routes:
        return False
    for step in routes[target]:
        if callable(step):
            step(torturer, slot)
        else:
            torturer.perform(slot, *step)
    if slot.reference.state != target:
        torturer.fail(f"driving to {target} ended in {slot.reference.state}")
    return True


# --------------------------------------------------------------------------
# Seeded random sequences
# --------------------------------------------------------------------------


@dataclass
class RandomPlan:
    """How the seeded random test calls: how many calls, the host tempers ((weight, share of
    calls the state allows, share of valid arguments) by name), how often each function is
    picked among those the state allows, how often a NULL or foreign instance is passed, and
    how often a host in the state an error leads to resets."""

    calls: int
    tempers: dict[str, tuple[float, float, float]]
    weights: dict[str, float]
    other_weight: float
    unsupported_weight: float
    bad_component_share: float
    reset_after_error: float


def pick_function(rng: random.Random, torturer: Torturer, slot: Slot, legal_share: float, plan: RandomPlan) -> str:
    api, state = torturer.api, slot.reference.state
    if state == api.after_error and rng.random() < plan.reset_after_error:
        return f"{api.prefix}Reset"
    if rng.random() < legal_share:
        kind = slot.reference.kind
        legal = [f for f in api.instance_functions
                 if (api.allowed(kind, f, state) or api.open_cell(kind, f, state))
                 and f not in torturer.calls.never_valid(kind)]
        if legal:
            unsupported = torturer.calls.unsupported
            weights = [plan.unsupported_weight if f in unsupported else plan.weights.get(f, plan.other_weight)
                       for f in legal]
            return rng.choices(legal, weights)[0]
    return rng.choice(api.instance_functions)


def pick_kind(rng: random.Random, kinds, valid_share: float) -> str:
    valid = [k for k in kinds if k.startswith("valid")]
    bad = [k for k in kinds if not k.startswith("valid")]
    if bad and rng.random() >= valid_share:
        return rng.choice(bad)
    if not valid:
        return rng.choice(bad)
    return "valid" if "valid" in valid and rng.random() < 0.7 else rng.choice(valid)


def run_random_sequences(rng: random.Random, slots: list[tuple[Torturer, Slot, object]], plan: RandomPlan,
                         figures: Figures) -> None:
    """Calls on randomly chosen instances (a new one, of a new temper, where one was freed),
    each checked against its reference model; frees what is left at the end."""
    tempers = {}
    for _ in range(plan.calls):
        torturer, slot, kind = rng.choice(slots)
        if slot.instance is None:
            new = torturer.new_instance(kind, logging_on=rng.random() < 0.05)
            slot.instance, slot.reference = new.instance, new.reference
            name = rng.choices(list(plan.tempers), [w for w, _, _ in plan.tempers.values()])[0]
            tempers[id(slot)] = plan.tempers[name][1:]
            figures.add(f"{name} host lifetimes")
            continue
        legal_share, valid_share = tempers[id(slot)]
        function = pick_function(rng, torturer, slot, legal_share, plan)
        call_kind = pick_kind(rng, torturer.calls.kinds(function, slot.reference), valid_share)
        component = "instance"
        if rng.random() < plan.bad_component_share:
            component = rng.choice(["NULL", "foreign"])
        torturer.perform(slot, function, call_kind, component)
        figures.add("random calls")
    for torturer, slot, _ in slots:
        if slot.instance is not None:
            torturer.perform(slot, f"{torturer.api.prefix}FreeInstance")
