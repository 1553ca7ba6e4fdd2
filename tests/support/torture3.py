"""The C-API torture machinery for FMI 3.0: :class:`Fmi3Api` (the standard's state machines
of :mod:`fmi3_standard`, instantiation, the state probe) for :class:`torture.Torturer`, and
:class:`Calls3`, the argument builders by function and kind.

:class:`Calls3` extends FMI 2.0's :class:`torture.Calls` where the two standards take the
same arguments (debug logging, the experiment of ``fmi3EnterInitializationMode``, FMU states,
the Model Exchange functions, ``fmi3SetTime``) and adds what FMI 3.0 changed: getters and
setters with ``nValues`` for every type of the standard (the models have Float64 variables
and one Enumeration, read as Int64), directional and adjoint derivatives with their seed and
sensitivity lengths, ``fmi3DoStep``'s out-arguments, ``fmi3UpdateDiscreteStates``'s flags,
clock functions (there are no clocks), and FMU-state bytes of FMI 2.0 and of another model.
"""

from __future__ import annotations

import ctypes
import math
import random

import fmi3_standard as std3
from fmi2_ctypes import ModelInfo, Status, c_array, real_array, vr_array
from fmi3_ctypes import ACCESS, CO_SIMULATION, MODEL_EXCHANGE, PROTOTYPES, instantiate
from torture import HUGE_COUNT, HUGE_INPUT, UNKNOWN_VR, Call, Calls, Mismatch, Reference, real_array_of

C_TYPES = {
    "Float32": ctypes.c_float, "Float64": ctypes.c_double, "Int8": ctypes.c_int8, "UInt8": ctypes.c_uint8,
    "Int16": ctypes.c_int16, "UInt16": ctypes.c_uint16, "Int32": ctypes.c_int32, "UInt32": ctypes.c_uint32,
    "Int64": ctypes.c_int64, "UInt64": ctypes.c_uint64, "Boolean": ctypes.c_bool, "String": ctypes.c_char_p,
    "Binary": ctypes.c_void_p,
}


class Reference3(Reference):
    """The reference model of an FMI 3.0 instance: its state is named as FMI 3.0 names it.
    A step that returns fmi3Discard (inputs of 1e308) leaves it as it was (§2.2.3): in Step
    Mode, at the same time, with the same values."""

    INITIAL_STATE = std3.INSTANTIATED
    VALUE_TYPE = "Float64"

    @staticmethod
    def start_value(v):
        """A scalar's start, or an array's elements as a list (row by row)."""
        elements = [float(x) for x in v.start.split()]
        return elements if getattr(v, "size", 1) > 1 else elements[0]


class Fmi3Api:
    """What :class:`torture.Torturer` needs to know of FMI 3.0."""

    prefix = "fmi3"
    fatal = std3.FATAL
    after_error = std3.TERMINATED
    default_kind = CO_SIMULATION
    instance_functions = std3.INSTANCE_FUNCTIONS

    @staticmethod
    def part_of(kind: str, function: str) -> bool:
        return std3.part_of(kind, function)

    @staticmethod
    def open_cell(kind: str, function: str, state: str) -> bool:
        return std3.open_cell(function, state)

    @staticmethod
    def allowed(kind: str, function: str, state: str) -> bool:
        return std3.allowed(kind, function, state)

    @staticmethod
    def next_state(kind: str, function: str, status: int, state: str) -> str:
        return std3.next_state(kind, function, status, state)

    @staticmethod
    def calls(info: ModelInfo, rng: random.Random) -> "Calls3":
        return Calls3(info, rng)

    @staticmethod
    def instantiate(library, host, info, kind, **kwargs):
        return instantiate(library, host, info, kind=kind, **kwargs)

    @staticmethod
    def ready(kind: str) -> tuple[str, str]:
        if kind == CO_SIMULATION:
            return std3.STEP_MODE, "fmi3DoStep"
        return std3.CONTINUOUS_TIME_MODE, "fmi3GetContinuousStateDerivatives"

    @staticmethod
    def probe_call(reference) -> tuple[str, tuple]:
        """A call the reference's state does not allow, whose refusal names the state the FMU
        is in; its arguments are bad too, so that it changes nothing where it is allowed."""
        if reference.kind == MODEL_EXCHANGE:
            if reference.state == std3.CONTINUOUS_TIME_MODE:
                return "fmi3UpdateDiscreteStates", (None,) * 6
            return "fmi3CompletedIntegratorStep", (True, None, None)
        if reference.state == std3.STEP_MODE:
            return "fmi3EnterInitializationMode", (False, 0.0, math.nan, False, 0.0)
        return "fmi3DoStep", (0.0, -1.0, False, None, None, None, None)


def _out(ctype, n: int):
    return c_array(ctype, [ctype().value if ctype is not ctypes.c_char_p else None] * n)


class Calls3(Calls):
    """Argument builders by function and kind for one FMI 3.0 model."""

    prefix = "fmi3"

    # Same arguments as FMI 2.0 (the builders' messages name the FMI 2.0 functions).
    _GetFMUState = Calls._GetFMUstate
    _SetFMUState = Calls._SetFMUstate
    _FreeFMUState = Calls._FreeFMUstate
    _SerializedFMUStateSize = Calls._SerializedFMUstateSize
    _SerializeFMUState = Calls._SerializeFMUstate

    def __init__(self, info: ModelInfo, rng: random.Random):
        self.info = info
        self.rng = rng
        self.floats = [v for v in info.of_type("Float64")]
        self.reals = [v.value_reference for v in self.floats]
        self.integers = [v.value_reference for v in info.of_type("Int64", "Enumeration")]
        self.booleans, self.strings = [], []
        self.inputs = [v for v in self.floats if v.causality == "input"]
        self.states = [v.value_reference for v in info.states]
        self.derivatives = [v.value_reference for v in info.derivatives]
        self.outputs = [v.value_reference for v in self.floats if v.causality == "output"]
        self.unsupported = frozenset()
        self.foreign = ctypes.create_string_buffer(bytes(rng.randrange(256) for _ in range(256)))
        # Serialized FMU states a test hands in: label -> bytes this FMU must refuse.
        self.foreign_states: dict[str, bytes] = {}
        self.builders = {name: self._builder(name) for name in std3.INSTANCE_FUNCTIONS}

    def reference(self, kind) -> Reference3:
        return Reference3(self.info, kind=kind)

    @property
    def dependencies_provided(self) -> bool:
        flags = self.info.model_exchange or self.info.co_simulation or {}
        return flags.get("providesPerElementDependencies", "false") == "true"

    def never_valid(self, kind) -> frozenset[str]:
        return std3.never_valid(kind, self.dependencies_provided)

    def _builder(self, name: str):
        kind, type_name = name[4:7], name[7:]
        if kind in ("Get", "Set") and type_name in C_TYPES:  # not FMI 2.0's fmi2GetBoolean & co.
            return lambda ref: self._typed(kind, type_name, ref)
        own = getattr(self, "_" + name[4:], None)
        if own is not None:
            return own
        return lambda ref: self._never_valid(name)

    @staticmethod
    def _may_discard_reads(ref) -> bool:
        """In Terminated after an fmi3Error before initialization, a calculated value may be
        no number yet (a quaternion of zeros), and inputs of 1e308 overflow derivatives and
        outputs: such a read is fmi3Discard."""
        return ref.huge_inputs or ref.state == std3.TERMINATED

    # ----- values -----------------------------------------------------------------------

    def _variables_of(self, type_name: str):
        return [v for v in self.info.variables if ACCESS.get(v.type) == type_name]

    def settable(self, state: str, type_name: str):
        """What fmi3Set<type> may write in `state` (§2.3.2, §2.3.3, §2.3.5, §3.2.1, §4.2.1)."""
        out = []
        for v in self._variables_of(type_name):
            if v.variability == "constant" or v.causality == "independent":
                continue
            if v.causality == "input":
                if state != std3.CONTINUOUS_TIME_MODE or v.variability == "continuous":
                    out.append(v)
            elif state == std3.INSTANTIATED and v.initial in ("exact", "approx"):
                out.append(v)
            elif state == std3.INITIALIZATION_MODE and v.initial == "exact":
                out.append(v)
            elif state in (std3.EVENT_MODE, std3.STEP_MODE) and v.causality == "parameter" and (
                v.variability == "tunable"
            ):
                out.append(v)
        return out

    def _typed(self, kind: str, type_name: str, ref):
        """fmi3Get<type> / fmi3Set<type> (binary: with valueSizes)."""
        ctype = C_TYPES[type_name]
        binary = type_name == "Binary"
        function = f"fmi3{kind}{type_name}"
        variables = self._variables_of(type_name)
        other = [v.value_reference for v in self.info.variables if v.causality != "independent"
                 and ACCESS.get(v.type) != type_name][:1]

        def args(vrs, n_vrs, values, n_values, sizes=None):
            sizes = sizes if sizes is not None else c_array(ctypes.c_size_t, [0] * max(n_values, 1))
            head = (vr_array(vrs) if vrs is not None else None, n_vrs)
            return head + ((sizes,) if binary else ()) + (values, n_values)

        def call(vrs, values_list=None, expect=Status.OK, lines="none", n_values=None, after=None):
            n = sum(self._size(vr) for vr in vrs)
            values = c_array(ctype, values_list if values_list is not None else _defaults(ctype, n))
            return Call(args(vrs, len(vrs), values, n if n_values is None else n_values), expect, lines,
                        after=after, keep=(values,))

        def bad(label_args):
            return lambda: Call(label_args(), Status.ERROR, "named")

        some = [v.value_reference for v in variables[:1]] or [UNKNOWN_VR]
        kinds = {"valid: nValueReferences = 0 with NULL arrays": lambda: Call(args(None, 0, None, 0))}
        if variables:
            kinds["valid"] = (lambda: self._get(type_name, ref, call)) if kind == "Get" else (
                lambda: self._set(type_name, ref, call))
        n_some = sum(self._size(vr) for vr in some)
        kinds.update({
            "NULL valueReferences with nValueReferences > 0": bad(lambda: args(None, 1, _out(ctype, n_some), n_some)),
            "NULL values with nValueReferences > 0": bad(lambda: args(some, 1, None, n_some)),
            "nValueReferences = 2^31": bad(lambda: args(some, HUGE_COUNT, _out(ctype, n_some), n_some)),
            "nValues one more than the elements": bad(lambda: args(some, 1, _out(ctype, n_some + 1), n_some + 1)),
            "unknown value reference": bad(lambda: args([UNKNOWN_VR], 1, _out(ctype, 1), 1)),
            "value reference 2^32-1": bad(lambda: args([2**32 - 1], 1, _out(ctype, 1), 1)),
        })
        if n_some > 0 and variables:
            kinds["nValues one less than the elements"] = bad(lambda: args(some, 1, _out(ctype, n_some), n_some - 1))
        if other:
            kinds[f"value reference of another type than {type_name}"] = bad(
                lambda: args(other, 1, _out(ctype, self._size(other[0])), self._size(other[0])))
        if kind == "Set" and type_name == "Float64":
            kinds.update(self._float_set_kinds(ref, call))
        if kind == "Set" and type_name == "Int64" and variables:
            vr = variables[0].value_reference
            kinds["Int64 value that is no item of the Enumeration"] = lambda: call([vr], [2**40], Status.ERROR, "named")
        return kinds

    def _size(self, vr: int) -> int:
        return next((getattr(v, "size", 1) for v in self.info.variables if v.value_reference == vr), 1)

    def _split(self, vrs, values) -> list[list]:
        """`values` of the elements of `vrs`, one list per value reference."""
        out, offset = [], 0
        for vr in vrs:
            n = self._size(vr)
            out.append(list(values[offset:offset + n]))
            offset += n
        return out

    def _fill(self, vrs, value) -> list:
        """`value` for every element of `vrs`."""
        return [value] * sum(self._size(vr) for vr in vrs)

    def _get(self, type_name: str, ref, call):
        variables = [v for v in self._variables_of(type_name) if v.causality != "independent"]
        chosen = [self.rng.choice(variables) for _ in range(self.rng.randint(1, 2 * len(variables)))]
        vrs = [v.value_reference for v in chosen]
        built = call(vrs)
        out = built.keep[0]
        expect = frozenset({Status.OK, Status.DISCARD}) if self._may_discard_reads(ref) else Status.OK

        def after(status):
            if status != Status.OK:
                return
            values = list(out)[: sum(self._size(vr) for vr in vrs)]
            if type_name == "Float64" and not all(math.isfinite(v) for v in values):
                raise Mismatch(f"fmi3GetFloat64 returned fmi3OK with non-finite values {values}")
            for vr, got in zip(vrs, self._split(vrs, values)):
                expected = ref.values.get(vr)
                if type_name == "Float64" and expected is not None and got != _elements(expected):
                    raise Mismatch(f"fmi3GetFloat64(vr {vr}) = {got}, but the host set {expected}")

        built.expect, built.after = expect, after
        return built

    def _set(self, type_name: str, ref, call):
        settable = self.settable(ref.state, type_name)
        chosen = self.rng.sample(settable, self.rng.randint(0, len(settable))) if settable else []
        if type_name != "Float64":
            return call([v.value_reference for v in chosen], [_start(v) for v in chosen])
        assignments = {v.value_reference: self._new_value(v, ref) for v in chosen}

        def after(_status):
            for vr, value in assignments.items():
                if vr in ref.values:
                    ref.values[vr] = value

        flat = [x for value in assignments.values() for x in _elements(value)]
        return call(list(assignments), flat, after=after)

    def _new_value(self, v, ref):
        """A value an input may take (near its start), or a parameter's value kept: a random
        one could break a rule across parameters. A list for an array."""
        if v.causality == "input":
            starts = _elements(Reference3.start_value(v))
            new = [x + self.rng.uniform(-0.1, 0.1) * (abs(x) + 1.0) for x in starts]
            return new if len(new) > 1 else new[0]
        return ref.values.get(v.value_reference, Reference3.start_value(v))

    def _float_set_kinds(self, ref, call):
        settable = self.settable(ref.state, "Float64")
        checked = [v for v in settable if v.causality in ("parameter", "input")]
        kinds = {}
        def one(vrs, value):
            return call(vrs, self._fill(vrs, value), Status.ERROR, "named")

        for label, value in (("NaN", math.nan), ("+Inf", math.inf), ("-Inf", -math.inf)):
            if checked:
                kinds[f"{label} for a parameter or input"] = lambda value=value: one(
                    [self.rng.choice(checked).value_reference], value)
        if len(settable) >= 2:
            def half_valid():
                good, worse = self.rng.sample(settable, 2)
                values = [x * 1.5 + 1.0 for x in _elements(self._new_value(good, ref))] + self._fill(
                    [worse.value_reference], math.nan)
                return call([good.value_reference, worse.value_reference], values, Status.ERROR, "named")

            kinds["one valid and one NaN value in one call"] = half_valid
        not_settable = [v for v in self.floats if v not in settable and v.causality != "independent"]
        if not_settable:
            kinds["variable not settable in this state"] = lambda: one(
                [self.rng.choice(not_settable).value_reference], 1.0)
        if ref.state == std3.STEP_MODE and self.inputs:
            # Steps from here on return fmi3Discard, and the instance stays as it was.
            def huge():
                assignments = {v.value_reference: HUGE_INPUT for v in self.inputs}

                def after(_status):
                    ref.values.update(assignments)

                return call(list(assignments), self._fill(list(assignments), HUGE_INPUT), after=after)

            kinds["valid: inputs of 1e308"] = huge
        time = [v.value_reference for v in self.floats if v.causality == "independent"]
        if time:
            kinds["the independent variable (time)"] = lambda: call(time, [1.0], Status.ERROR, "named")
        return kinds

    def _never_valid(self, function: str):
        """A function with no valid call on this FMU: one value reference (or none) and
        buffers for every further pointer."""
        _restype, argtypes = PROTOTYPES[function]

        def make():
            buffers = [ctypes.create_string_buffer(64) for _ in argtypes[1:]]
            args = []
            for argtype, buffer in zip(argtypes[1:], buffers):
                if argtype is ctypes.c_size_t:
                    args.append(1)
                elif argtype is ctypes.c_uint:
                    args.append(self.reals[0] if self.reals else 0)
                elif argtype is ctypes.c_double:
                    args.append(0.0)
                else:
                    args.append(buffer)
            return Call(tuple(args), Status.ERROR, "named", keep=tuple(buffers))

        return {"valid": make}

    # ----- life cycle -------------------------------------------------------------------

    def _EnterInitializationMode(self, ref):
        # fmi2SetupExperiment's arguments, then fmi2EnterInitializationMode's transition.
        return self._SetupExperiment(ref)

    def _Reset(self, ref):
        return {"valid": lambda: Call((), after=lambda _s: ref.reset())}

    def _GetNumberOfContinuousStates(self, ref):
        return self._count(len(self.states), "nContinuousStates")

    def _GetNumberOfEventIndicators(self, ref):
        return self._count(self.info.number_of_event_indicators, "nEventIndicators")

    def _count(self, expected: int, name: str):
        def get():
            n = ctypes.c_size_t(12345)

            def after(_status):
                if n.value != expected:
                    raise Mismatch(f"{name} = {n.value}, the modelDescription.xml says {expected}")

            return Call((ctypes.byref(n),), after=after, keep=(n,))

        return {"valid": get, f"NULL {name} pointer": lambda: Call((None,), Status.ERROR, "named")}

    def _UpdateDiscreteStates(self, ref):
        names = ("discreteStatesNeedUpdate", "terminateSimulation", "nominalsOfContinuousStatesChanged",
                 "valuesOfContinuousStatesChanged", "nextEventTimeDefined", "nextEventTime")

        def update(null=None):
            flags = [ctypes.c_bool(True) for _ in names[:5]] + [ctypes.c_double(math.nan)]
            pointers = [None if name == null else ctypes.byref(f) for name, f in zip(names, flags)]

            def after(_status):
                if any(f.value for f in flags[:5]):
                    raise Mismatch(f"fmi3UpdateDiscreteStates reports events of a model without events: "
                                   f"{[f.value for f in flags[:5]]}")

            if null:
                return Call(tuple(pointers), Status.ERROR, "named", keep=tuple(flags))
            return Call(tuple(pointers), after=after, keep=tuple(flags))

        kinds = {"valid": update}
        kinds.update({f"NULL {name}": (lambda name=name: update(name)) for name in names})
        return kinds

    def _GetContinuousStateDerivatives(self, ref):
        kinds = self._filled_states("fmi3GetContinuousStateDerivatives")
        valid = kinds["valid"]

        def either():
            call = valid()
            if self._may_discard_reads(ref):
                call.expect = frozenset({Status.OK, Status.DISCARD})
            return call

        kinds["valid"] = either
        return kinds

    # ----- variable dependencies (§2.2.10) ---------------------------------------------

    def _dependency_rows(self, ref) -> dict[int, list[int] | None]:
        """The unknowns whose dependencies a host may ask for in the reference's state: the
        <InitialUnknown>s before initialization ends, the <Output>s and
        <ContinuousStateDerivative>s afterwards."""
        structure = self.info.structure
        if ref.state in (std3.INSTANTIATED, std3.INITIALIZATION_MODE):
            return dict(structure.get("InitialUnknown", {}))
        return {**structure.get("Output", {}), **structure.get("ContinuousStateDerivative", {})}

    def _dependent(self, ref) -> tuple[int, list[int]] | None:
        """A scalar unknown with a non-empty list of dependencies, chosen at random, and its
        independents element by element (an array independent once per element)."""
        rows = [(vr, [known for known in deps for _ in range(self._size(known))])
                for vr, deps in self._dependency_rows(ref).items() if deps and self._size(vr) == 1]
        return self.rng.choice(rows) if rows else None

    def _no_dependent(self, ref) -> int:
        """A value reference that is no unknown in this state (time, the independent)."""
        rows = self._dependency_rows(ref)
        return next(v.value_reference for v in self.info.variables if v.value_reference not in rows)

    def _GetNumberOfVariableDependencies(self, ref):
        if not self.dependencies_provided:
            return self._never_valid("fmi3GetNumberOfVariableDependencies")
        chosen = self._dependent(ref)

        def count():
            vr, deps = chosen
            n = ctypes.c_size_t(12345)

            def after(_status):
                if n.value != len(deps):
                    raise Mismatch(f"fmi3GetNumberOfVariableDependencies({vr}) = {n.value}, the description "
                                   f"lists {len(deps)}")

            return Call((vr, ctypes.byref(n)), after=after, keep=(n,))

        n = ctypes.c_size_t()
        kinds = {
            "NULL nDependencies": lambda: Call(((chosen or (0,))[0], None), Status.ERROR, "named"),
            "value reference that is no unknown in this state": lambda: Call(
                (self._no_dependent(ref), ctypes.byref(n)), Status.ERROR, "named", keep=(n,)),
        }
        if chosen:
            kinds["valid"] = count
        return kinds

    def _GetVariableDependencies(self, ref):
        if not self.dependencies_provided:
            return self._never_valid("fmi3GetVariableDependencies")
        chosen = self._dependent(ref)

        def dependencies(n_given=None, null=None, expect=Status.OK):
            vr, deps = chosen
            n = len(deps) if n_given is None else n_given
            arrays = [c_array(ctypes.c_size_t, [7] * n), c_array(ctypes.c_uint32, [7] * n),
                      c_array(ctypes.c_size_t, [7] * n), c_array(ctypes.c_int, [7] * n)]
            names = ("elementIndicesOfDependent", "independents", "elementIndicesOfIndependents", "dependencyKinds")
            pointers = [None if name == null else array for name, array in zip(names, arrays)]
            if expect != Status.OK:
                return Call((vr, *pointers, n), expect, "named", keep=tuple(arrays))
            independents = arrays[1]

            def after(_status):
                got = list(independents)[: len(deps)]
                if got != deps:
                    raise Mismatch(f"fmi3GetVariableDependencies({vr}) gave {got}, the description lists {deps}")

            return Call((vr, *pointers, n), after=after, keep=tuple(arrays))

        kinds = {"value reference that is no unknown in this state": lambda: Call(
            (self._no_dependent(ref), None, None, None, None, 0), Status.ERROR, "named")}
        if chosen:
            kinds.update({
                "valid": dependencies,
                "nDependencies one less than the count": lambda: dependencies(len(chosen[1]) - 1, None, Status.ERROR),
                "nDependencies one more than the count": lambda: dependencies(len(chosen[1]) + 1, None, Status.ERROR),
                "NULL independents with nDependencies > 0": lambda: dependencies(None, "independents", Status.ERROR),
            })
        return kinds

    # ----- partial derivatives ----------------------------------------------------------

    def _knowns_and_unknowns(self):
        unknowns = self.derivatives or self.outputs
        knowns = [v.value_reference for v in self.inputs] + [
            v.value_reference for v in self.info.states if v.initial == "exact"
        ]
        return unknowns, knowns

    def _partials(self, function: str, adjoint: bool, ref):
        unknowns, knowns = self._knowns_and_unknowns()
        n_seed, n_out = (len(unknowns), len(knowns)) if adjoint else (len(knowns), len(unknowns))
        seed_name = "nUnknowns" if adjoint else "nKnowns"

        def partial(seed=None, n_seed_given=None, n_out_given=None, expect=Status.OK, lines="none"):
            seed_array = real_array(seed if seed is not None else [1.0] * n_seed)
            out = real_array([math.nan] * (n_out + 1))
            args = (vr_array(unknowns), len(unknowns), vr_array(knowns), len(knowns), seed_array,
                    n_seed if n_seed_given is None else n_seed_given, out, n_out if n_out_given is None else n_out_given)
            if expect != Status.OK:
                return Call(args, expect, lines, keep=(seed_array, out))
            call = self._finite_read(function, args, out, ref, keep=(seed_array, out))

            def after(status):
                if status != Status.OK:
                    return
                if not math.isnan(out[n_out]):
                    raise Mismatch(f"{function} wrote past the end of sensitivity")
                values = list(out)[:n_out]
                if not all(math.isfinite(v) for v in values):
                    raise Mismatch(f"{function} returned fmi3OK with non-finite values {values}")

            call.after = after
            return call

        kinds = {"valid": partial}
        if not (unknowns and knowns):
            return kinds
        kinds.update({
            f"nSeed one more than {seed_name}": lambda: partial([1.0] * (n_seed + 1), n_seed + 1, None,
                                                                Status.ERROR, "named"),
            "nSensitivity one less than it must be": lambda: partial(None, None, n_out - 1, Status.ERROR, "named"),
            f"NULL seed with {seed_name} > 0": lambda: Call(
                (vr_array(unknowns), len(unknowns), vr_array(knowns), len(knowns), None, n_seed,
                 real_array_of(n_out), n_out), Status.ERROR, "named"),
            "unknown value reference among the knowns": lambda: Call(
                (vr_array(unknowns), len(unknowns), vr_array([UNKNOWN_VR] * len(knowns)), len(knowns),
                 real_array([1.0] * n_seed), n_seed, real_array_of(n_out), n_out), Status.ERROR, "named"),
        })
        if adjoint:
            kinds["NaN in the argument `seed`"] = lambda: partial([math.nan] * n_seed, None, None, Status.ERROR, "named")
        return kinds

    def _GetDirectionalDerivative(self, ref):
        return self._partials("fmi3GetDirectionalDerivative", False, ref)

    def _GetAdjointDerivative(self, ref):
        return self._partials("fmi3GetAdjointDerivative", True, ref)

    def _GetOutputDerivatives(self, ref):
        vrs = self.outputs
        order = int(self.info.co_simulation.get("maxOutputDerivativeOrder", "0")) if self.info.co_simulation else 0

        elements = sum(self._size(vr) for vr in vrs)

        def derivatives(orders, expect=Status.OK, lines="none", n_values=None):
            order_array = c_array(ctypes.c_int32, orders)
            values = real_array([0.0] * (elements + 1))
            args = (vr_array(vrs), len(vrs), order_array, values, elements if n_values is None else n_values)
            if expect != Status.OK:
                return Call(args, expect, lines, keep=(order_array, values))
            return self._finite_read("fmi3GetOutputDerivatives", args, values, ref, keep=(order_array, values))

        kinds = {"valid": lambda: derivatives([1] * len(vrs))}
        if vrs:
            kinds.update({
                "order 0": lambda: derivatives([0] * len(vrs), Status.ERROR, "named"),
                "order above maxOutputDerivativeOrder": lambda: derivatives([order + 1] * len(vrs), Status.ERROR,
                                                                            "named"),
                "nValues not the elements": lambda: derivatives([1] * len(vrs), Status.ERROR, "named", elements + 1),
            })
        return kinds

    # ----- FMU states: the bytes of another standard or model ---------------------------

    def _DeserializeFMUState(self, ref):
        kinds = self._DeSerializeFMUstate(ref)
        for label, data in self.foreign_states.items():
            def refuse(data=data):
                array = ctypes.create_string_buffer(data, len(data))
                holder = ctypes.c_void_p()
                return Call((array, len(data), ctypes.byref(holder)), Status.ERROR, "named", keep=(array, holder))

            kinds[label] = refuse
        return kinds

    # ----- Co-Simulation ----------------------------------------------------------------

    def _DoStep(self, ref):
        """FMI 2.0's step kinds, with FMI 3.0's out-arguments, checked after a step."""
        kinds = {}
        for label, make in super()._DoStep(ref).items():
            kinds[label] = (lambda make=make: self._with_out_arguments(make(), ref))
        point = ref.time
        for name in ("eventHandlingNeeded", "terminateSimulation", "earlyReturn", "lastSuccessfulTime"):
            kinds[f"NULL {name}"] = lambda name=name: self._null_out_argument(point, name)
        return kinds

    OUT_NAMES = ("eventHandlingNeeded", "terminateSimulation", "earlyReturn", "lastSuccessfulTime")

    def _with_out_arguments(self, call: Call | None, ref) -> Call | None:
        if call is None:
            return None
        flags = [ctypes.c_bool(True), ctypes.c_bool(True), ctypes.c_bool(True), ctypes.c_double(math.nan)]
        point, h, no_set = call.args
        end = point + h
        step_after = call.after

        def after(status):
            event, terminate, early, last = (f.value for f in flags)
            if status == Status.OK:
                if event or terminate or early:
                    raise Mismatch(f"fmi3DoStep: eventHandlingNeeded = {event}, terminateSimulation = {terminate}, "
                                   f"earlyReturn = {early} for a model without events")
                if last != end:
                    raise Mismatch(f"fmi3DoStep: lastSuccessfulTime = {last} after a whole step to {end}")
            elif status == Status.DISCARD and last != ref.time:
                # Back where the step started (the reference's time: the step's point may be
                # off it by rounding).
                raise Mismatch(f"fmi3DoStep: lastSuccessfulTime = {last} after fmi3Discard, but the "
                               f"instance is back at t = {ref.time}")
            if step_after is not None:
                step_after(status)

        return Call((point, h, bool(no_set), *(ctypes.byref(f) for f in flags)), call.expect, call.lines,
                    after=after, keep=tuple(flags))

    def _null_out_argument(self, point: float, null: str) -> Call:
        flags = [ctypes.c_bool(), ctypes.c_bool(), ctypes.c_bool(), ctypes.c_double()]
        pointers = [None if name == null else ctypes.byref(f) for name, f in zip(self.OUT_NAMES, flags)]
        return Call((point, self.info.step_size, False, *pointers), Status.ERROR, "named", keep=tuple(flags))


def _elements(value) -> list:
    return value if isinstance(value, list) else [value]


def _defaults(ctype, n: int) -> list:
    return [None if ctype in (ctypes.c_char_p, ctypes.c_void_p) else 0] * n


def _start(v):
    return int(v.start) if v.start is not None else 0


def drive(torturer, slot, target: str) -> bool:
    """Brings a new FMI 3.0 instance to `target` by checked calls; "Terminated after fmi3Error"
    is Terminated reached by an illegal call in Instantiated. False for a state no host can
    bring this FMU to."""
    setup = [("fmi3EnterInitializationMode", "valid without stop time")]
    initialized = setup + [("fmi3ExitInitializationMode", "valid")]
    routes = {
        std3.INSTANTIATED: [],
        std3.INITIALIZATION_MODE: setup,
        std3.TERMINATED: initialized + [("fmi3Terminate", "valid")],
        ERROR_ROUTE: [("fmi3ExitInitializationMode", "valid")],
    }
    if slot.reference.kind == CO_SIMULATION:
        routes[std3.STEP_MODE] = initialized
    else:
        routes[std3.EVENT_MODE] = initialized
        routes[std3.CONTINUOUS_TIME_MODE] = initialized + [("fmi3EnterContinuousTimeMode", "valid")]
    if target not in routes:
        return False
    for step in routes[target]:
        torturer.perform(slot, *step)
    expected = std3.TERMINATED if target == ERROR_ROUTE else target
    if slot.reference.state != expected:
        torturer.fail(f"driving to {target} ended in {slot.reference.state}")
    return True


ERROR_ROUTE = "Terminated after fmi3Error"
REACHABLE = {kind: states + (ERROR_ROUTE,) for kind, states in std3.STATES.items()}
