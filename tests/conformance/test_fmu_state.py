"""FMU states through fmpy's FMU2Slave / FMU2Model: save, restore, serialize, deserialize.

- Restoring a state and stepping again continues bitwise identically: in the same instance,
  in another instance of the FMU, and after a serialize/deserialize round trip.
- A state holds the mode and the values set by the host (parameters, input, its derivatives).
- The serialized bytes carry magic, format version, GUID and length; every malformed buffer
  (another model's, truncated, oversized, garbage, another version, corrupted) is refused with
  fmi2Error and one log line, and changes nothing in the instance. NULL and foreign FMU-state
  pointers are refused.
"""

from __future__ import annotations

import ctypes
import struct
from ctypes import c_double

import numpy as np
import pytest

import model_cases
import reference as ref
from fmi_low_level import open_instance, refused, value_references
from model_cases import CASES, MODELS

MODEL = "DoubleInvertedPendulum"
STATES = list(ref.STATE_NAMES)
OUTPUTS = STATES + ["kinetic_energy", "potential_energy", "energy", "tau"]
X0 = [0.05, 0.2, -0.15, 0.1, -0.3, 0.25]
PARAMETERS = {"m1": 1.2, "m2": 0.25, "m3": 0.15, "l2": 0.7, "l3": 0.45}
STEP = 0.01
# The payload layout of fmu_state.rs (`FORMAT_VERSION`): bumped with every change of its fields.
FORMAT_VERSION = 3
FMI2_ERROR = 3


@pytest.fixture(scope="module")
def fmu(fmu_path):
    return fmu_path(MODEL)


def _initialize(slave):
    vr = value_references(slave.description)
    slave.setupExperiment(startTime=0.0)
    slave.setReal([vr[n] for n in PARAMETERS], list(PARAMETERS.values()))
    slave.enterInitializationMode()
    slave.setReal([vr[s] for s in STATES], X0)
    slave.setReal([vr["tau"]], [-0.2])
    slave.exitInitializationMode()
    return vr


def _steps(slave, start_step, count, vr) -> np.ndarray:
    """`count` steps from step number `start_step`; every output after each, as raw bits."""
    samples = []
    for k in range(start_step, start_step + count):
        slave.doStep(k * STEP, STEP)
        samples.append(slave.getReal([vr[n] for n in OUTPUTS]))
    return np.array(samples, dtype=np.float64).view(np.uint64)


def _assert_bitwise_equal(a, b, what):
    differing = np.argwhere(a != b)
    assert differing.size == 0, f"{what}: {len(differing)} of {a.size} values differ, first at {differing[0]}"


def _midway(slave):
    """Initialized, 50 steps on, with an input slope set: the state to save."""
    vr = _initialize(slave)
    slave.setRealInputDerivatives([vr["tau"]], [1], [0.4])
    _steps(slave, 0, 50, vr)
    return vr


def test_restoring_a_state_continues_bitwise_identically_in_this_and_another_instance(fmu, tmp_path):
    with open_instance(fmu, tmp_path, "CS", name="first") as first:
        vr = _midway(first)
        state = first.getFMUstate()
        continuation = _steps(first, 50, 100, vr)

        # Same instance, after it has moved on (and after the input was changed).
        first.setReal([vr["tau"]], [3.0])
        first.setFMUstate(state)
        _assert_bitwise_equal(_steps(first, 50, 100, vr), continuation, "restored in the same instance")

        serialized = first.serializeFMUstate(state)
        first.freeFMUstate(state)
        assert first.log.errors() == []

    with open_instance(fmu, tmp_path, "CS", name="second") as second:
        # A fresh instance, never initialized: the state brings mode, parameters and all.
        restored = second.deSerializeFMUstate(serialized)
        second.setFMUstate(restored)
        _assert_bitwise_equal(_steps(second, 50, 100, vr), continuation, "restored in another instance")
        # Serialize again: the same bytes.
        assert second.serializeFMUstate(restored) == serialized
        second.freeFMUstate(restored)
        assert second.log.errors() == []


@pytest.mark.parametrize("model", MODELS)
def test_every_model_continues_bitwise_after_restoring_and_after_a_serialized_round_trip(
    fmu_path, tmp_path, model
):
    fmu, case = fmu_path(model), CASES[model]

    def run(slave, vr, first_step, count):
        names = model_cases.outputs(slave.description)
        samples = []
        for k in range(first_step, first_step + count):
            slave.doStep(k * STEP, STEP)
            samples.append(slave.getReal([vr[n] for n in names]))
        return np.array(samples, dtype=np.float64).view(np.uint64)

    with open_instance(fmu, tmp_path, "CS", name="saving") as slave:
        vr = model_cases.initialize(slave, case)
        inputs = model_cases.inputs(slave.description)
        slave.setRealInputDerivatives([vr[u] for u in inputs], [1] * len(inputs), [0.1] * len(inputs))
        run(slave, vr, 0, 20)
        state = slave.getFMUstate()
        continuation = run(slave, vr, 20, 30)
        slave.setFMUstate(state)
        _assert_bitwise_equal(run(slave, vr, 20, 30), continuation, f"{model} restored")
        serialized = slave.serializeFMUstate(state)
        slave.freeFMUstate(state)
    with open_instance(fmu, tmp_path, "CS", name="restoring") as other:
        restored = other.deSerializeFMUstate(serialized)
        other.setFMUstate(restored)
        _assert_bitwise_equal(run(other, vr, 20, 30), continuation, f"{model} in another instance")
        other.freeFMUstate(restored)
        assert other.log.errors() == []


@pytest.mark.parametrize("solver, fixed_step", [(1, 1e-3), (3, 2.5e-3)])  # dopri5, rk4
def test_a_state_carries_the_solver_parameters_into_a_fresh_instance(fmu, tmp_path, solver, fixed_step):
    with open_instance(fmu, tmp_path, "CS", name="solver_saved") as slave:
        vr = value_references(slave.description)
        slave.setupExperiment(startTime=0.0)
        slave.setInteger([vr["solver"]], [solver])
        slave.setReal([vr["fixed_step"]], [fixed_step])
        slave.enterInitializationMode()
        slave.setReal([vr[s] for s in STATES], X0)
        slave.exitInitializationMode()
        _steps(slave, 0, 10, vr)
        serialized = slave.serializeFMUstate(state := slave.getFMUstate())
        slave.freeFMUstate(state)
        continuation = _steps(slave, 10, 40, vr)
    with open_instance(fmu, tmp_path, "CS", name="solver_restored") as other:
        # A fresh instance has the default solver (dop853) until the state says otherwise.
        restored = other.deSerializeFMUstate(serialized)
        other.setFMUstate(restored)
        assert other.getInteger([vr["solver"]]) == [solver]
        assert other.getReal([vr["fixed_step"]]) == [fixed_step]
        _assert_bitwise_equal(_steps(other, 10, 40, vr), continuation, f"solver {solver} restored")
        other.freeFMUstate(restored)


@pytest.mark.parametrize("model", MODELS)
def test_every_model_exchange_instance_restores_its_states_bitwise(fmu_path, tmp_path, model):
    with open_instance(fmu_path(model), tmp_path, "ME", name="me_state") as instance:
        model_cases.initialize(instance, CASES[model])
        instance.enterContinuousTimeMode()
        nx = instance.description.numberOfContinuousStates

        def evaluation():
            x, dx = (c_double * nx)(), (c_double * nx)()
            instance.getContinuousStates(x, nx)
            instance.getDerivatives(dx, nx)
            return bytes(x) + bytes(dx)

        state = instance.getFMUstate()
        before = evaluation()
        instance.setTime(1.0)
        instance.setContinuousStates((c_double * nx)(*[0.3] * nx), nx)
        assert evaluation() != before
        instance.setFMUstate(state)
        assert evaluation() == before
        instance.freeFMUstate(state)
        assert instance.log.errors() == []


def test_a_state_saved_in_initialization_mode_restores_that_mode_and_the_values_set(fmu, tmp_path):
    with open_instance(fmu, tmp_path, "CS", name="init") as slave:
        vr = value_references(slave.description)
        slave.setupExperiment(startTime=0.0)
        slave.setReal([vr["m1"]], [2.5])
        slave.enterInitializationMode()
        slave.setReal([vr["q2"]], [0.4])
        state = slave.getFMUstate()
        slave.exitInitializationMode()
        _steps(slave, 0, 10, vr)
        slave.setFMUstate(state)
        # Back in initialization mode: states may be set again, and exiting works.
        assert slave.getReal([vr["m1"], vr["q2"]]) == [2.5, 0.4]
        slave.setReal([vr["q3"]], [0.1])
        slave.exitInitializationMode()
        slave.doStep(0.0, STEP)
        slave.freeFMUstate(state)
        assert slave.log.errors() == []


def test_model_exchange_states_restore_states_input_and_derivatives(fmu, tmp_path):
    with open_instance(fmu, tmp_path, "ME", name="me") as model:
        vr = _initialize(model)
        model.enterContinuousTimeMode()
        state = model.getFMUstate()
        before_x, before_dx = (c_double * 6)(), (c_double * 6)()
        model.getContinuousStates(before_x, 6)
        model.getDerivatives(before_dx, 6)
        model.setTime(1.0)
        model.setContinuousStates((c_double * 6)(*[0.5] * 6), 6)
        model.setReal([vr["tau"]], [5.0])
        model.setFMUstate(state)
        after_x, after_dx = (c_double * 6)(), (c_double * 6)()
        model.getContinuousStates(after_x, 6)
        model.getDerivatives(after_dx, 6)
        assert bytes(after_x) == bytes(before_x) and bytes(after_dx) == bytes(before_dx)
        assert model.getReal([vr["tau"]]) == [-0.2]
        model.freeFMUstate(state)


def _header(serialized: bytes):
    magic, version, guid_length = struct.unpack_from("<8sII", serialized, 0)
    guid = serialized[16 : 16 + guid_length].decode()
    length, checksum = struct.unpack_from("<QQ", serialized, 16 + guid_length)
    return magic, version, guid, length, 32 + guid_length


def test_serialized_bytes_carry_magic_version_guid_and_payload_length(fmu, tmp_path):
    with open_instance(fmu, tmp_path, "CS") as slave:
        _midway(slave)
        state = slave.getFMUstate()
        serialized = slave.serializeFMUstate(state)
        slave.freeFMUstate(state)
    magic, version, guid, length, payload_at = _header(serialized)
    print(f"serialized FMU state: {len(serialized)} bytes ({payload_at} of header, {length} of payload)")
    assert magic == b"FMURS\0ST"
    assert version == FORMAT_VERSION
    assert guid == slave.description.guid
    assert length == len(serialized) - payload_at


def _malformed(serialized: bytes) -> dict[str, bytes]:
    _, _, guid, _, payload_at = _header(serialized)
    other_guid = bytearray(serialized)
    other_guid[17] = ord("0") if serialized[17] != ord("0") else ord("1")
    version = bytearray(serialized)
    version[8:12] = struct.pack("<I", FORMAT_VERSION + 1)
    corrupted = bytearray(serialized)
    corrupted[payload_at + 20] ^= 0x10
    rng = np.random.default_rng(3)
    return {
        "another_models_guid": bytes(other_guid),
        "truncated": serialized[:-1],
        "header_only": serialized[:payload_at],
        "oversized": serialized + b"\0",
        "garbage": rng.integers(0, 256, len(serialized), dtype=np.uint8).tobytes(),
        "empty_looking": b"\0" * len(serialized),
        "another_format_version": bytes(version),
        "corrupted_payload": bytes(corrupted),
    }


BUFFER_CASES = [
    "another_models_guid",
    "truncated",
    "header_only",
    "oversized",
    "garbage",
    "empty_looking",
    "another_format_version",
    "corrupted_payload",
]


@pytest.mark.parametrize("case", BUFFER_CASES)
def test_malformed_serialized_states_are_refused_and_change_nothing(fmu, tmp_path, case):
    with open_instance(fmu, tmp_path, "CS", name="malformed") as slave:
        vr = _midway(slave)
        good = slave.getFMUstate()
        serialized = slave.serializeFMUstate(good)
        values_before = slave.getReal([vr[n] for n in OUTPUTS])
        reference_run = _steps(slave, 50, 20, vr)
        slave.setFMUstate(good)

        assert refused(slave.deSerializeFMUstate, _malformed(serialized)[case]) == FMI2_ERROR
        errors = slave.log.errors()
        assert len(errors) == 1 and errors[0].startswith("fmi2DeSerializeFMUstate: "), errors
        assert errors[0].endswith("nothing was changed"), errors
        # The values are untouched, and a good state takes the instance on exactly as before.
        assert slave.getReal([vr[n] for n in OUTPUTS]) == values_before
        slave.setFMUstate(good)
        _assert_bitwise_equal(_steps(slave, 50, 20, vr), reference_run, "after a refused buffer")
        slave.freeFMUstate(good)


def test_the_log_line_of_a_refused_buffer_says_why(fmu, tmp_path):
    with open_instance(fmu, tmp_path, "CS", name="why") as slave:
        _midway(slave)
        state = slave.getFMUstate()
        cases = _malformed(slave.serializeFMUstate(state))
        slave.freeFMUstate(state)
        reasons = {}
        for case in ("another_models_guid", "truncated", "oversized", "garbage", "another_format_version",
                     "corrupted_payload"):
            slave.log.clear()
            refused(slave.deSerializeFMUstate, cases[case])
            reasons[case] = slave.log.errors()[0]
    assert "belongs to the model with GUID" in reasons["another_models_guid"]
    assert "truncated" in reasons["truncated"]
    assert "oversized" in reasons["oversized"]
    assert "magic number" in reasons["garbage"]
    assert (
        f"format version {FORMAT_VERSION + 1}; this binary reads version {FORMAT_VERSION} only"
        in reasons["another_format_version"]
    )
    assert "checksum" in reasons["corrupted_payload"]


def test_the_serialized_state_of_another_packaged_model_is_refused(fmu, tmp_path):
    others = sorted(p for p in fmu.parent.glob("*.fmu") if p != fmu)
    if not others:
        pytest.skip(f"no FMU of another model next to {fmu.name}; the GUID case above covers the header")
    for other in others:
        with open_instance(other, tmp_path, "CS", name=f"other_{other.stem}") as foreign:
            state = foreign.getFMUstate()  # allowed right after instantiation
            serialized = foreign.serializeFMUstate(state)
            foreign.freeFMUstate(state)
        with open_instance(fmu, tmp_path, "CS", name="target") as slave:
            assert refused(slave.deSerializeFMUstate, serialized) == FMI2_ERROR
            assert "belongs to the model with GUID" in slave.log.errors()[0], other.name


def test_a_co_simulation_state_is_refused_by_a_model_exchange_instance(fmu, tmp_path):
    with open_instance(fmu, tmp_path, "CS", name="cs") as slave:
        _midway(slave)
        state = slave.getFMUstate()
        serialized = slave.serializeFMUstate(state)
        slave.freeFMUstate(state)
    with open_instance(fmu, tmp_path, "ME", name="me") as model:
        assert refused(model.deSerializeFMUstate, serialized) == FMI2_ERROR
        assert "saved with fmuType = 1; this instance has fmuType = 0" in model.log.errors()[0]


def test_null_and_foreign_fmu_state_pointers_are_refused_and_freeing_null_is_ignored(fmu, tmp_path):
    with open_instance(fmu, tmp_path, "CS", name="pointers") as slave:
        _initialize(slave)
        assert refused(slave.setFMUstate, None) == FMI2_ERROR
        assert slave.log.errors() == ["fmi2SetFMUstate: FMUstate is NULL"]
        good = slave.getFMUstate()
        slave.setFMUstate(good)  # recovers from the error state
        slave.log.clear()
        foreign = ctypes.create_string_buffer(64)
        assert refused(slave.setFMUstate, ctypes.cast(foreign, ctypes.c_void_p)) == FMI2_ERROR
        assert len(slave.log.errors()) == 1
        assert "which is not an FMU state of this FMU" in slave.log.errors()[0]
        slave.log.clear()
        slave.setFMUstate(good)
        slave.freeFMUstate(good)
        assert good.value is None, "fmi2FreeFMUstate sets the pointer to NULL"
        slave.freeFMUstate(good)  # *FMUstate == NULL: ignored, as the standard says
        assert slave.log.errors() == []
