"""Bad arguments from a careless or hostile host, through the packaged library.

Every bad kind of every function (NULL arrays with nvr > 0, nvr = 2^31, unknown and
wrong-type value references, NaN and ±Inf values, strings that are NULL, not UTF-8 or
1 MiB long, h = 0, negative, NaN or Inf, a communication point off by rounding or by a
real gap, ...) in every state where the standard allows the function: the status the
standard wants, one log line naming the function, nothing of a refused call applied
(values are read back), and the instance usable after fmi2Reset. Then fmi2Instantiate
with wrong GUIDs, types, names, loggers and every form of fmuResourceLocation.
"""

from __future__ import annotations

import ctypes
import random

import pytest

import fmi2_standard as std
from conftest import packaged_models
from fmi2_ctypes import FMI2_CO_SIMULATION, FMI2_MODEL_EXCHANGE, CallbackFunctions, Host, Status, get_reals
from packaged import load
from robustness_figures import FIGURES
from test_torture_states import hold_an_fmu_state, run_after_reset
from torture import ONE_MIB, TABLES, Torturer, drive

MODELS = packaged_models()
REACHABLE = (
    std.INSTANTIATED,
    std.INITIALIZATION_MODE,
    std.STEP_COMPLETE,
    std.STEP_FAILED,
    std.TERMINATED,
    std.ERROR,
)


def torturer_for(model: str, seed: int = 2) -> Torturer:
    info, library = load(model)
    return Torturer(library, Host(), info, random.Random(seed), FIGURES)


ME_REACHABLE = tuple(s for s in std.MODEL_EXCHANGE_STATES if s != std.FATAL)


def reachable(torturer: Torturer, fmu_type: int):
    if fmu_type == FMI2_MODEL_EXCHANGE:
        return ME_REACHABLE
    return [s for s in REACHABLE if s != std.STEP_FAILED or (torturer.calls.inputs and torturer.calls.states)]


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("fmu_type", [FMI2_CO_SIMULATION, FMI2_MODEL_EXCHANGE], ids=["CS", "ME"])
def test_every_bad_argument_in_every_allowed_state_is_refused_and_nothing_is_applied(model, fmu_type):
    torturer = torturer_for(model)
    if fmu_type == FMI2_MODEL_EXCHANGE and torturer.info.model_exchange is None:
        pytest.skip(f"{model} has no Model Exchange interface")
    table = TABLES[fmu_type]
    tried = 0
    for state in reachable(torturer, fmu_type):
        for function in std.INSTANCE_FUNCTIONS:
            if not std.allowed(table, function, state):
                continue
            probe = torturer.new_instance(fmu_type=fmu_type)
            hold_an_fmu_state(torturer, probe)
            drive(torturer, probe, state)
            kinds = [k for k in torturer.calls.kinds(function, probe.reference) if k != "valid"]
            torturer.perform(probe, "fmi2FreeInstance")
            for kind in kinds:
                slot = torturer.new_instance(fmu_type=fmu_type)
                hold_an_fmu_state(torturer, slot)
                drive(torturer, slot, state)
                before = dict(slot.reference.values)
                status = torturer.perform(slot, function, kind)
                expected_state = slot.reference.state
                tried += 1
                if slot.instance is None:
                    continue
                if status == Status.ERROR and slot.reference.state == std.ERROR:
                    # Reading is allowed in the error state: nothing of the refused call was applied.
                    vrs = list(before)
                    read, values = get_reals(slot.instance, vrs)
                    assert read == Status.OK
                    assert dict(zip(vrs, values)) == before, f"{function} ({kind}) was half-applied"
                    slot.instance.take_lines()
                assert torturer.probe_state(slot) == expected_state
                run_after_reset(torturer, slot)
                torturer.perform(slot, "fmi2FreeInstance")
    assert tried > 100


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("component", ["NULL", "foreign"])
def test_a_null_or_foreign_component_is_refused_by_every_function_without_harm(model, component):
    torturer = torturer_for(model)
    slot = torturer.new_instance()
    drive(torturer, slot, std.STEP_COMPLETE)
    for function in std.INSTANCE_FUNCTIONS:
        torturer.perform(slot, function, "valid", component=component)
    # The real instance never saw those calls.
    assert torturer.probe_state(slot) == std.STEP_COMPLETE
    torturer.perform(slot, "fmi2FreeInstance")


# ----------------------------------------------------------------------------------
# fmi2Instantiate
# ----------------------------------------------------------------------------------


def instantiate_raw(model, name=b"raw", fmu_type=FMI2_CO_SIMULATION, guid=None, resources=None, logger=True,
                    functions="host", logging_on=True):
    info, library = load(model)
    host = Host()
    callbacks, environment = host.callbacks(logger=logger)
    pointer = None if functions is None else ctypes.byref(callbacks)
    guid = info.guid.encode() if guid is None else guid
    component = library.fmi2Instantiate(name, fmu_type, guid, resources, pointer, 0, int(logging_on))
    FIGURES.add("calls")
    # The FMU may call the logger until fmi2FreeInstance returns (it logs that call under
    # logFmiCall): the host's callbacks must outlive the instance, which the caller frees.
    _HOSTS.append(host)
    return library, component, host.lines[environment]


_HOSTS: list[Host] = []


def other_guid(model: str) -> bytes:
    info, _ = load(model)
    digits = info.guid.strip("{}")
    flipped = ("0" if digits[0] != "0" else "1") + digits[1:]
    return ("{" + flipped + "}").encode()


def bad_instantiations(model: str):
    info, _ = load(model)
    guid = info.guid.encode()
    cases = {
        "wrong GUID": dict(guid=other_guid(model)),
        "GUID without braces": dict(guid=guid.strip(b"{}")),
        "GUID in upper case": dict(guid=guid.upper()) if guid.upper() != guid else None,
        "empty GUID": dict(guid=b""),
        "NULL GUID": dict(guid=ctypes.c_char_p(None)),
        "GUID not UTF-8": dict(guid=b"{\xff\xfe}"),
        "GUID of 1 MiB": dict(guid=b"{" + b"0" * ONE_MIB + b"}"),
        "fmuType 2": dict(fmu_type=2),
        "fmuType -1": dict(fmu_type=-1),
        "NULL instanceName": dict(name=None),
        "empty instanceName": dict(name=b""),
    }
    if info.model_exchange is None:
        cases["fmuType ModelExchange on a Co-Simulation-only FMU"] = dict(fmu_type=FMI2_MODEL_EXCHANGE)
    if info.co_simulation is None:
        cases["fmuType CoSimulation on a Model-Exchange-only FMU"] = dict(fmu_type=FMI2_CO_SIMULATION)
    return {k: v for k, v in cases.items() if v is not None}


@pytest.mark.parametrize("model", MODELS)
def test_instantiate_refuses_wrong_guids_types_and_names_with_one_line_naming_both(model):
    for kind, arguments in bad_instantiations(model).items():
        library, component, lines = instantiate_raw(model, **arguments)
        FIGURES.bad_kinds[f"fmi2Instantiate: {kind}"] += 1
        assert not component, f"{kind}: instantiated anyway"
        errors = [line for line in lines if line.status >= Status.ERROR]
        assert len(errors) == 1, f"{kind}: {[line.message[:200] for line in errors]}"
        assert errors[0].message.startswith("fmi2Instantiate"), errors[0].message[:200]
        if kind == "wrong GUID":
            assert load(model)[0].guid in errors[0].message and other_guid(model).decode() in errors[0].message


@pytest.mark.parametrize("model", MODELS)
def test_instantiate_without_callbacks_or_logger_returns_null_and_the_process_lives(model):
    for kind, arguments in {"NULL functions": dict(functions=None), "NULL logger": dict(logger=False)}.items():
        library, component, _lines = instantiate_raw(model, **arguments)
        FIGURES.bad_kinds[f"fmi2Instantiate: {kind}"] += 1
        assert not component, kind
        # Without a logger nothing can be said; what can fail is the library afterwards: the
        # next, ordinary instantiation works and logs through its own callbacks.
        library, component, lines = instantiate_raw(model, guid=b"{not the GUID}")
        assert not component and len(lines) == 1 and "fmi2Instantiate" in lines[0].message, (kind, lines)
        library, component, _lines = instantiate_raw(model)
        assert component, f"after {kind}, an ordinary fmi2Instantiate failed"
        library.fmi2FreeInstance(component)


@pytest.mark.parametrize("model", MODELS)
def test_instance_names_are_copied_and_passed_back_byte_for_byte_even_1_mib_or_not_utf8(model):
    for kind, name in {"not UTF-8": b"inst\xff\xfe", "1 MiB": b"n" * ONE_MIB, "plain": b"plain"}.items():
        buffer = ctypes.create_string_buffer(name)
        library, component, lines = instantiate_raw(model, name=buffer)
        FIGURES.bad_kinds[f"fmi2Instantiate: instanceName {kind}"] += 1
        assert component, kind
        # Overwrite the host's buffer: the FMU must log its own copy.
        ctypes.memset(buffer, ord("x"), len(name))
        assert library.fmi2DoStep(component, 0.0, 0.1, 1) == Status.ERROR
        line = [line for line in lines if line.status == Status.ERROR][-1]
        assert line.instance_name == name, kind
        assert line.instance_name_address != ctypes.addressof(buffer)
        library.fmi2FreeInstance(component)


RESOURCE_LOCATIONS = {
    # form: (URI, whether the FMU can use it as a local folder)
    "file:/// (empty authority)": (b"file:///tmp/fmu/resources", True),
    "file:/ (no authority)": (b"file:/tmp/fmu/resources", True),
    "file://localhost/": (b"file://localhost/tmp/fmu/resources", True),
    "upper-case scheme": (b"FILE:///tmp/fmu/resources", True),
    "percent-encoded space": (b"file:///tmp/my%20fmu/resources", True),
    "trailing slash": (b"file:///tmp/fmu/resources/", True),
    "NULL": (None, True),
    "empty string": (b"", False),
    "remote host": (b"file://server/share/resources", False),
    "http scheme": (b"http://example.org/resources", False),
    "relative path": (b"file:resources", False),
    "truncated percent escape": (b"file:///tmp/a%2", False),
    "bad percent escape": (b"file:///tmp/a%zz", False),
    "percent-encoded bytes that are not UTF-8": (b"file:///tmp/%ff%fe", False),
    "raw bytes that are not UTF-8": (b"file:///tmp/\xff\xfe", False),
    "1 MiB long": (b"file:///" + b"r" * ONE_MIB, True),
}


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("form", list(RESOURCE_LOCATIONS))
def test_every_resource_location_form_instantiates_and_unusable_ones_are_warned_about(model, form):
    uri, usable = RESOURCE_LOCATIONS[form]
    library, component, lines = instantiate_raw(model, resources=uri, logging_on=True)
    FIGURES.bad_kinds[f"fmuResourceLocation: {form}"] += 1
    # This FMU reads no resources: any location instantiates, an unusable one with a warning.
    assert component, form
    warnings = [line for line in lines if line.status == Status.WARNING]
    assert [line for line in lines if line.status >= Status.ERROR] == []
    if usable:
        assert warnings == [], [w.message[:200] for w in warnings]
    else:
        assert len(warnings) == 1 and "fmuResourceLocation" in warnings[0].message, [w.message[:200] for w in warnings]
    library.fmi2FreeInstance(component)


def test_types_platform_and_version_are_the_standards_strings():
    for model in MODELS:
        _, library = load(model)
        assert library.fmi2GetTypesPlatform() == b"default"
        assert library.fmi2GetVersion() == b"2.0"
