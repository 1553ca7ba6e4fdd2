"""The FMI 3.0 FMUs (`target/fmu/fmi3/<Model>.fmu`) through fmpy 0.3.32, against the FMI 2.0
FMUs of the same build and against finite differences:

- fmpy's `validate` finds 0 problems; the packaged modelDescription.xml is the checked-in
  `modelDescription/fmi3/<Model>.xml` byte for byte, its instantiationToken the FMI 2.0 GUID.
- `simulate_fmu` as Co-Simulation gives bitwise the FMI 2.0 trajectories (same solver inside
  the FMU); as Model Exchange through fmpy's CVode, the same trajectories as the FMI 2.0 FMU
  through the same integrator.
- Directional derivatives (`FMU3Model`) agree with central differences of the FMU's own
  values (1e-6), and the adjoint derivative is the transposed product `J^T w`.
- An FMU state round trip (get, serialize, deserialize, set) continues bitwise; FMI 2.0 state
  bytes of the same model are refused.
- Types the models have no variables of, Scheduled Execution and Co-Simulation event mode are
  refused, each with a log line that names what was refused.
- `fmi3GetNumberOfVariableDependencies` / `fmi3GetVariableDependencies` give, element by
  element, the ModelStructure of the description: the `<InitialUnknown>`s before
  initialization ends, the `<Output>`s and `<ContinuousStateDerivative>`s after; bad
  arguments are refused with a log line. (fmpy 0.3.32's `getNumberOfVariableDependencies`
  passes `byref` a ctypes type instead of an instance and raises, so the tests call the
  low-level functions.)
- No FMI 3.0 log line or description names an FMI 2.0 function: warnings and errors of the
  shared instance code name the FMI 3.0 function that was called.
"""

from __future__ import annotations

import math
import os
import re
from ctypes import byref, c_bool, c_double, c_int, c_size_t, c_uint32
from pathlib import Path

import fmpy
import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Model, FMU3Slave, fmi3LogMessageCallback
from fmpy.validation import validate_fmu

from conftest import packaged_models
import fmi3_arrays
from model_cases import CASES

ALL_MODELS = [
    "DoubleInvertedPendulum",
    "Quadrotor",
    "Manipulator",
    "PendulumLqr",
    "QuadrotorController",
    "ManipulatorPd",
]
REPO_ROOT = Path(__file__).resolve().parents[2]
TIME_VALUE_REFERENCE = 1000000002


def fmi3_fmu(model: str) -> Path:
    """The FMI 3.0 FMU of `model` beside the FMI 2.0 one (`$FMU_DIR/fmi3/`)."""
    base = Path(os.environ.get("FMU_DIR", REPO_ROOT / "target" / "fmu"))
    path = base / "fmi3" / f"{model}.fmu"
    if not path.is_file():
        pytest.fail(f"{path} not found: `cargo xtask package-fmus` writes it", pytrace=False)
    return path


def descriptions(model: str):
    """The FMI 3.0 and the FMI 2.0 description of `model`."""
    fmi2 = Path(os.environ.get("FMU_DIR", REPO_ROOT / "target" / "fmu")) / f"{model}.fmu"
    return read_model_description(str(fmi3_fmu(model))), read_model_description(str(fmi2))


class Log:
    """fmi3LogMessageCallback that keeps every message."""

    def __init__(self):
        self.lines: list[tuple[int, str, str]] = []

        def record(_env, status, category, message):
            self.lines.append((status, category.decode(), message.decode()))

        self.callback = fmi3LogMessageCallback(record)

    def text(self) -> str:
        return "\n".join(m for _, _, m in self.lines)


def open3(model: str, tmp_path: Path, kind, **instantiate):
    fmu = fmi3_fmu(model)
    description = read_model_description(str(fmu))
    unzipdir = tmp_path / f"{model}_{kind.__name__}"
    if not unzipdir.exists():
        extract(str(fmu), unzipdir=str(unzipdir))
    interface = description.modelExchange if kind is FMU3Model else description.coSimulation
    instance = kind(
        guid=description.guid,
        unzipDirectory=str(unzipdir),
        modelIdentifier=interface.modelIdentifier,
        instanceName="fmi3",
    )
    instance.log = Log()
    instance.description = description
    instance.fmi2 = descriptions(model)[1]
    instance.vr = {v.name: v.valueReference for v in description.modelVariables}
    instance.instantiate(logMessage=instance.log.callback, **instantiate)
    return instance


def start_values(model: str) -> dict[str, float]:
    """The case's start values, by FMI 2.0's names."""
    case = CASES.get(model)
    if case is None:
        return {}
    return {**case.parameters, **case.start}


def set_by_fmi2_names(instance, values: dict[str, float]) -> None:
    """Sets FMI 2.0 scalars in an FMI 3.0 instance: an array whole, the elements not given at
    their start values."""
    for name, value in fmi3_arrays.start_values(values, instance.description, instance.fmi2).items():
        instance.setFloat64([instance.vr[name]], value if isinstance(value, list) else [value])


def n_values(instance, vrs: list[int]) -> int:
    return fmi3_arrays.value_count(instance.description, vrs)


@pytest.mark.parametrize("model", packaged_models())
def test_fmpy_validates_the_fmi3_fmu_without_problems(model):
    assert validate_fmu(str(fmi3_fmu(model))) == []


@pytest.mark.parametrize("model", packaged_models())
def test_fmi3_description_is_the_checked_in_copy_and_carries_the_fmi2_guid(model, fmu_path):
    import zipfile

    with zipfile.ZipFile(fmi3_fmu(model)) as archive:
        packaged = archive.read("modelDescription.xml")
        names = archive.namelist()
    assert f"binaries/x86_64-linux/{model}.so" in names
    checked_in = (REPO_ROOT / "modelDescription" / "fmi3" / f"{model}.xml").read_bytes()
    assert packaged == checked_in, f"modelDescription/fmi3/{model}.xml differs from the packaged one"
    assert b"fmi2" not in packaged, "an FMI 3.0 description names an FMI 2.0 function"
    fmi3 = read_model_description(str(fmi3_fmu(model)))
    fmi2 = read_model_description(str(fmu_path(model)))
    assert fmi3.fmiVersion == "3.0" and fmi3.guid == fmi2.guid
    independent = [v for v in fmi3.modelVariables if v.causality == "independent"]
    assert [v.name for v in independent] == ["time"]
    # The same variables, value references and start values as the FMI 2.0 description, an
    # array's elements in its place (the quadrotor's R, J_diagonal, J_off_diagonal).
    flat = []
    by_array = {}
    for name, e in fmi3_arrays.elements(fmi3, fmi2).items():
        by_array.setdefault(e.variable, []).append((e.index, name))
    for v in fmi3.modelVariables:
        if v.causality == "independent":
            continue
        if not v.shape:
            flat.append((v.name, v.valueReference, v.start))
            continue
        starts = v.start.split() if isinstance(v.start, str) else [None] * fmi3_arrays.count(v)
        for (index, name), start in zip(sorted(by_array[v.name]), starts):
            flat.append((name, v.valueReference + index, start))
    assert flat == [(v.name, v.valueReference, v.start) for v in fmi2.modelVariables]
    assert (model == "Quadrotor") == any(v.shape for v in fmi3.modelVariables)


def controller_inputs(path: Path):
    """Slow sines on every input of a model without states (a controller), so that its
    outputs move; small, so that no saturation holds them constant."""
    description = read_model_description(str(path))
    names = [v.name for v in description.modelVariables if v.causality == "input"]
    t = np.linspace(0.0, 1.0, 101)
    signal = np.zeros(len(t), dtype=[("time", np.float64)] + [(n, np.float64) for n in names])
    signal["time"] = t
    for k, name in enumerate(names):
        signal[name] = 1e-3 * np.sin(2.0 * t + k)
    return signal


def simulate(path: Path, model: str, fmi_type: str):
    """fmpy's run of either FMU, as FMI 2.0's columns (an FMI 3.0 array's elements by the
    names of the FMI 2.0 scalars)."""
    stop = CASES[model].stop if model in CASES else 1.0
    fmi3, fmi2 = descriptions(model)
    values = start_values(model)
    is_fmi3 = path == fmi3_fmu(model)
    result = fmpy.simulate_fmu(
        str(path),
        fmi_type=fmi_type,
        stop_time=stop,
        output_interval=0.01,
        start_values=fmi3_arrays.start_values(values, fmi3, fmi2) if is_fmi3 else values,
        input=None if model in CASES else controller_inputs(path),
        relative_tolerance=1e-8 if fmi_type == "ModelExchange" else None,
    )
    return fmi3_arrays.columns(result, fmi3, fmi2) if is_fmi3 else {n: result[n] for n in result.dtype.names}


@pytest.mark.parametrize("model", ALL_MODELS)
def test_co_simulation_is_bitwise_the_fmi2_trajectory(model, fmu_path):
    fmi3 = simulate(fmi3_fmu(model), model, "CoSimulation")
    fmi2 = simulate(fmu_path(model), model, "CoSimulation")
    assert sorted(fmi3) == sorted(fmi2) and len(fmi3["time"]) == len(fmi2["time"]) > 10
    for name in fmi2:
        np.testing.assert_array_equal(fmi3[name], fmi2[name], err_msg=name)
    # The run moved: at least one output changed (a constant trajectory would compare equal too).
    assert any(np.ptp(fmi2[n]) > 0 for n in fmi2 if n != "time")


@pytest.mark.parametrize("model", ALL_MODELS)
def test_model_exchange_through_cvode_agrees_with_the_fmi2_fmu(model, fmu_path):
    fmi3 = simulate(fmi3_fmu(model), model, "ModelExchange")
    fmi2 = simulate(fmu_path(model), model, "ModelExchange")
    assert sorted(fmi3) == sorted(fmi2) and len(fmi3["time"]) == len(fmi2["time"]) > 10
    for name in fmi2:
        # The same integrator on the same right-hand side: the same numbers.
        np.testing.assert_array_equal(fmi3[name], fmi2[name], err_msg=name)


def model_exchange_at_case(model: str, tmp_path: Path):
    m = open3(model, tmp_path, FMU3Model)
    values = start_values(model)
    names = [n for n in values if n in CASES[model].parameters] if model in CASES else []
    set_by_fmi2_names(m, {n: values[n] for n in names})
    m.enterInitializationMode(startTime=0.0)
    set_by_fmi2_names(m, {n: values[n] for n in values if n not in names})
    m.exitInitializationMode()
    m.updateDiscreteStates()
    m.enterContinuousTimeMode()
    return m


def get_states(m, nx: int) -> list[float]:
    x = (c_double * nx)()
    if nx:
        m.getContinuousStates(x, nx)
    return list(x)


def set_states(m, x: list[float]) -> None:
    m.setContinuousStates((c_double * len(x))(*x), len(x))


def jacobian_by_differences(m, nx, states, inputs, unknowns):
    """Central differences of the unknowns (derivatives, outputs) by the knowns (states, inputs)."""
    x0 = get_states(m, nx)
    u0 = m.getFloat64(inputs) if inputs else []
    columns = []
    for j in range(nx + len(inputs)):
        h = 1e-6 * max(1.0, abs((x0 + u0)[j]))
        result = []
        for sign in (1, -1):
            if j < nx:
                x = list(x0)
                x[j] += sign * h
                set_states(m, x)
            else:
                u = list(u0)
                u[j - nx] += sign * h
                m.setFloat64(inputs, u)
            result.append(np.array(m.getFloat64(unknowns, n_values(m, unknowns))))
            if nx:
                set_states(m, x0)
            if inputs:
                m.setFloat64(inputs, u0)
        columns.append((result[0] - result[1]) / (2 * h))
    return np.array(columns).T


@pytest.mark.parametrize("model", ALL_MODELS)
def test_directional_and_adjoint_derivatives_against_central_differences(model, tmp_path):
    m = model_exchange_at_case(model, tmp_path)
    try:
        d = m.description
        states = [v.valueReference for v in d.modelVariables if v.derivative is not None]
        derivatives = [v.valueReference for v in d.modelVariables if v.derivative is not None]
        states = [v.derivative.valueReference for v in d.modelVariables if v.derivative is not None]
        inputs = [v.valueReference for v in d.modelVariables if v.causality == "input"]
        outputs = [v.valueReference for v in d.modelVariables if v.causality == "output"]
        unknowns = derivatives + outputs
        knowns = states + inputs
        nx = len(states)
        # An array among the unknowns (the quadrotor's R) has a row per element.
        n = n_values(m, unknowns)
        exact = np.array(
            [m.getDirectionalDerivative(unknowns, [k], [1.0], nSensitivity=n) for k in knowns]
        ).T
        numeric = jacobian_by_differences(m, nx, states, inputs, unknowns)
        scale = np.maximum(1.0, np.abs(exact))
        assert np.max(np.abs(exact - numeric) / scale) < 1e-6
        assert np.max(np.abs(exact)) > 0
        # The adjoint: J^T w, for a seed w on the unknowns.
        w = np.random.default_rng(7).standard_normal(n)
        adjoint = np.array(m.getAdjointDerivative(unknowns, knowns, list(w), nSensitivity=len(knowns)))
        np.testing.assert_allclose(adjoint, exact.T @ w, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(adjoint, numeric.T @ w, rtol=1e-6, atol=1e-6 * np.max(np.abs(adjoint)))
    finally:
        m.terminate()
        m.freeInstance()


def run_steps(s, outputs, t, n, h=0.01):
    rows = []
    for _ in range(n):
        event, terminate, early, last = s.doStep(t, h)
        assert (event, terminate, early) == (False, False, False)
        t += h
        assert last == t
        rows.append(s.getFloat64(outputs, n_values(s, outputs)))
    return np.array(rows), t


@pytest.mark.parametrize("model", ["DoubleInvertedPendulum", "Quadrotor", "Manipulator"])
def test_fmu_state_round_trip_continues_bitwise_and_fmi2_state_bytes_are_refused(model, tmp_path, fmu_path):
    s = open3(model, tmp_path, FMU3Slave)
    try:
        outputs = [v.valueReference for v in s.description.modelVariables if v.causality == "output"]
        s.enterInitializationMode(startTime=0.0)
        values = CASES[model].start
        s.setFloat64([s.vr[n] for n in values], list(values.values()))
        s.exitInitializationMode()
        _, t = run_steps(s, outputs, 0.0, 20)
        state = s.getFMUState()
        serialized = s.serializeFMUState(state)
        s.freeFMUState(state)
        first, _ = run_steps(s, outputs, t, 30)
        restored = s.deserializeFMUState(serialized)
        s.setFMUState(restored)
        assert s.getFloat64([TIME_VALUE_REFERENCE]) == [t]
        again, _ = run_steps(s, outputs, t, 30)
        np.testing.assert_array_equal(again, first)
        s.freeFMUState(restored)

        # FMI 2.0 state bytes of the same model and interface: refused, with a log line.
        description = read_model_description(str(fmu_path(model)))
        unzipdir = tmp_path / "fmi2"
        extract(str(fmu_path(model)), unzipdir=str(unzipdir))
        fmi2 = FMU2Slave(guid=description.guid, unzipDirectory=str(unzipdir),
                         modelIdentifier=model, instanceName="fmi2")
        fmi2.instantiate()
        fmi2.setupExperiment(startTime=0.0)
        fmi2.enterInitializationMode()
        fmi2.exitInitializationMode()
        fmi2_state = fmi2.getFMUstate()
        fmi2_bytes = fmi2.serializeFMUstate(fmi2_state)
        fmi2.freeFMUstate(fmi2_state)
        fmi2.terminate()
        fmi2.freeInstance()
        with pytest.raises(FMICallException):
            s.deserializeFMUState(fmi2_bytes)
        assert "fmi3DeserializeFMUState" in s.log.text()
    finally:
        s.freeInstance()


FMI3_DISCARD = 2


def discarded_step(s, point: float, h: float) -> float:
    """fmi3DoStep that must return fmi3Discard; its lastSuccessfulTime (fmpy raises before it
    returns the out-arguments, so they are the test's own)."""
    flags = [c_bool(True), c_bool(True), c_bool(True)]
    last = c_double(math.nan)
    with pytest.raises(FMICallException) as refused:
        s.fmi3DoStep(s.component, point, h, False, *(byref(f) for f in flags), byref(last))
    assert refused.value.status == FMI3_DISCARD
    return last.value


def every_value(s) -> list[float]:
    vrs = [v.valueReference for v in s.description.modelVariables if v.type == "Float64"]
    return s.getFloat64(vrs, n_values(s, vrs))


# A step of the plant that takes more internal steps than the integrator does (the swinging
# pendulum, the spinning quadrotor; the manipulator comes to rest, and then its steps grow).
GIVEN_UP_STEP = {"DoubleInvertedPendulum": 1e5, "Quadrotor": 1e5, "Manipulator": None}


@pytest.mark.parametrize("model", list(GIVEN_UP_STEP))
def test_a_discarded_step_leaves_step_mode_as_before_the_call_and_the_run_goes_on(model, tmp_path):
    """FMI 3.0 §2.2.3: fmi3Discard leaves the FMU "in the same state as before the call", and a
    transition is taken only on fmi3OK or fmi3Warning (§2.3): after a discarded fmi3DoStep the
    instance is in Step Mode at the step's start, and the host may read values, step again,
    restore an FMU state or terminate."""
    s = open3(model, tmp_path, FMU3Slave, loggingOn=True)
    ref = open3(model, tmp_path, FMU3Slave)
    try:
        outputs = [v.valueReference for v in s.description.modelVariables if v.causality == "output"]
        states = [v.derivative.valueReference for v in s.description.modelVariables if v.derivative is not None]
        inputs = [v.valueReference for v in s.description.modelVariables if v.causality == "input"]
        for instance in (s, ref):
            instance.enterInitializationMode(startTime=0.0)
            set_by_fmi2_names(instance, CASES[model].start)
            instance.exitInitializationMode()
            _, point = run_steps(instance, outputs, 0.0, 10)
        saved = s.getFMUState()
        before, states_before = every_value(s), s.getFloat64(states)
        held = s.getFloat64(inputs)

        # Inputs that overflow the integrator's first stage.
        s.setFloat64(inputs, [1e308] * len(inputs))
        assert discarded_step(s, point, 0.01) == point
        assert s.getFloat64([TIME_VALUE_REFERENCE]) == [point]
        assert s.getFloat64(states) == states_before
        # A step the integrator gives up on part of the way (more internal steps than it
        # takes): nothing of the part is kept.
        s.setFloat64(inputs, held)
        long = GIVEN_UP_STEP[model]
        if long is not None:
            assert discarded_step(s, point, long) == point
        assert every_value(s) == before
        discards = [m for status, _, m in s.log.lines if status == FMI3_DISCARD]
        assert len(discards) == (1 if long is None else 2), discards
        assert all(m.startswith("fmi3DoStep: ") and f"at t = {point} (lastSuccessfulTime)" in m for m in discards)
        assert not [m for _, _, m in s.log.lines if "fmi2" in m or "stepFailed" in m]

        # Stepping on: as an instance whose inputs changed and changed back at that point.
        ref_saved = ref.getFMUState()
        plain, _ = run_steps(ref, outputs, point, 20)
        ref.setFMUState(ref_saved)
        ref.setFloat64(inputs, [7.0] * len(inputs))
        ref.setFloat64(inputs, held)
        restarted, _ = run_steps(ref, outputs, point, 20)
        again, _ = run_steps(s, outputs, point, 20)
        np.testing.assert_array_equal(again, restarted)
        # An FMU state taken before the discarded steps continues as if they never were.
        s.setFMUState(saved)
        restored, t = run_steps(s, outputs, point, 20)
        np.testing.assert_array_equal(restored, plain)
        # Terminate after a discarded step; the values stay readable, those of t.
        s.setFloat64(inputs, [1e308] * len(inputs))
        assert discarded_step(s, t, 0.01) == t
        s.setFloat64(inputs, held)
        s.terminate()
        assert s.getFloat64(outputs, n_values(s, outputs)) == list(restored[-1])
        s.freeFMUState(saved)
        ref.freeFMUState(ref_saved)
    finally:
        s.freeInstance()
        ref.freeInstance()


def test_fmi3_log_lines_name_array_elements_as_declared(tmp_path):
    s = open3("Quadrotor", tmp_path, FMU3Slave, loggingOn=True)
    try:
        j = s.vr["J_diagonal"]
        with pytest.raises(FMICallException):
            s.setFloat64([j], [4e-3, -1.0, 8e-3])
        assert f"fmi3SetFloat64: J_diagonal[2] (value reference {j}) = -1 is refused: it must be > 0" in s.log.text()
        s.reset()  # an fmi3Error left it Terminated
        s.enterInitializationMode(startTime=0.0)
        s.exitInitializationMode()
        r = s.vr["R"]
        derivatives = [v.valueReference for v in s.description.modelVariables if v.derivative is not None]
        # R is an output, no known: its first element is named.
        seed, sensitivity = (c_double * 9)(*[1.0] * 9), (c_double * len(derivatives))()
        with pytest.raises(FMICallException):
            s.fmi3GetDirectionalDerivative(s.component, (c_uint32 * len(derivatives))(*derivatives), len(derivatives),
                                           (c_uint32 * 1)(r), 1, seed, 9, sensitivity, len(derivatives))
        assert f"fmi3GetDirectionalDerivative: R[1,1] (value reference {r}) is not a known" in s.log.text()
        # The adjoint's seed over R's elements: a NaN at the fifth, R[2,2].
        seed = (c_double * 9)(*([0.0] * 4 + [math.nan] + [0.0] * 4))
        knowns = [s.vr["F1"]]
        s.reset()
        s.enterInitializationMode(startTime=0.0)
        s.exitInitializationMode()
        with pytest.raises(FMICallException):
            s.fmi3GetAdjointDerivative(s.component, (c_uint32 * 1)(r), 1, (c_uint32 * 1)(*knowns), 1, seed, 9,
                                       (c_double * 1)(), 1)
        assert f"fmi3GetAdjointDerivative: seed[4] = NaN for R[2,2] (value reference {r}) must be finite" in s.log.text()
        lines = [m for _, _, m in s.log.lines]
        assert not [m for m in lines if re.search(r"\b(Iyy|R\d\d)\b", m)], lines
    finally:
        s.freeInstance()


def test_types_without_variables_scheduled_execution_and_event_mode_are_refused(tmp_path):
    model = "DoubleInvertedPendulum"
    s = open3(model, tmp_path, FMU3Slave)
    try:
        # Each refusal is an fmi3Error, which leaves the instance in the error state: reset.
        for getter in (s.getInt32, s.getBoolean, s.getUInt64, s.getFloat32):
            s.enterInitializationMode(startTime=0.0)
            with pytest.raises(FMICallException):
                getter([s.vr["q1"]])
            s.reset()
        s.enterInitializationMode(startTime=0.0)
        with pytest.raises(FMICallException):
            s.setFloat64([TIME_VALUE_REFERENCE], [1.0])
        s.reset()
        s.enterInitializationMode(startTime=0.0)
        text = s.log.text()
        assert f"value reference {s.vr['q1']} is not an Int32 variable" in text
        assert f"value reference {s.vr['q1']} is not an Boolean variable" in text
        assert "time, the independent variable" in text
        # The Enumeration solver is an Int64, as FMI 3.0 accesses Enumerations.
        assert s.getInt64([s.vr["solver"]]) == [4]
    finally:
        s.freeInstance()
    log = Log()
    fmu = fmi3_fmu(model)
    description = read_model_description(str(fmu))
    unzipdir = tmp_path / "se"
    extract(str(fmu), unzipdir=str(unzipdir))
    slave = FMU3Slave(guid=description.guid, unzipDirectory=str(unzipdir),
                      modelIdentifier=model, instanceName="se")
    with pytest.raises(Exception, match="Failed to instantiate"):
        slave.instantiate(logMessage=log.callback, eventModeUsed=True)
    assert "eventModeUsed = true" in log.text()
    from fmpy.fmi3 import (fmi3Boolean, fmi3ClockUpdateCallback, fmi3InstanceEnvironment,
                            fmi3LockPreemptionCallback, fmi3UnlockPreemptionCallback)
    se = slave.fmi3InstantiateScheduledExecution
    instance = se(b"se", description.guid.encode(), str(unzipdir).encode(), fmi3Boolean(False), fmi3Boolean(False),
                  fmi3InstanceEnvironment(), log.callback, fmi3ClockUpdateCallback(),
                  fmi3LockPreemptionCallback(), fmi3UnlockPreemptionCallback())
    assert not instance
    assert "not Scheduled Execution" in log.text()
    slave.freeLibrary()


DEPENDENCY_KIND = {"constant": 1, "dependent": 5}  # fmi3DependencyKind


def variable_dependencies(instance, vr: int) -> list[tuple[int, int, int, int]]:
    """(element index of the dependent, independent, its element index, kind) of every
    dependency of `vr`, sorted, through the two low-level functions."""
    n = c_size_t()
    instance.fmi3GetNumberOfVariableDependencies(instance.component, vr, byref(n))
    k = n.value
    dependent, independents = (c_size_t * k)(), (c_uint32 * k)()
    elements, kinds = (c_size_t * k)(), (c_int * k)()
    instance.fmi3GetVariableDependencies(instance.component, vr, dependent, independents, elements, kinds, k)
    return sorted(zip(dependent, independents, elements, kinds))


def declared_dependencies(fmi3, fmi2, unknowns) -> dict[int, list[tuple[int, int, int, int]]]:
    """The same, from the FMI 2.0 description's ModelStructure, scalar by scalar, in FMI 3.0's
    terms: an FMI 2.0 scalar that is an FMI 3.0 array's element is that array's value
    reference and element index (1-based), any other 0 (the whole variable)."""
    places = {v.valueReference: e for v in fmi2.modelVariables
              for name, e in fmi3_arrays.elements(fmi3, fmi2).items() if name == v.name}

    def reference(vr: int) -> tuple[int, int]:
        e = places[vr]
        return e.value_reference, e.index + 1 if e.count > 1 else 0

    rows: dict[int, list[tuple[int, int, int, int]]] = {}
    for u in unknowns:
        dependent, element = reference(u.variable.valueReference)
        entries = rows.setdefault(dependent, [])
        for d, k in zip(u.dependencies or [], u.dependenciesKind or []):
            entries.append((element, *reference(d.valueReference), DEPENDENCY_KIND[k]))
    return {vr: sorted(entries) for vr, entries in rows.items()}


def fmi3_structure(unknowns) -> dict[int, dict[int, str]]:
    """The FMI 3.0 description's ModelStructure: per unknown, its knowns and their kinds."""
    return {
        u.variable.valueReference: {d.valueReference: k for d, k in zip(u.dependencies or [], u.dependenciesKind or [])}
        for u in unknowns
    }


@pytest.mark.parametrize("model", ALL_MODELS)
def test_variable_dependencies_are_the_model_structure_element_by_element(model, tmp_path):
    s = open3(model, tmp_path, FMU3Slave)
    try:
        d, fmi2 = s.description, s.fmi2
        initial = declared_dependencies(d, fmi2, fmi2.initialUnknowns)
        after = declared_dependencies(d, fmi2, fmi2.outputs + fmi2.derivatives)
        assert initial and after and any(after.values())
        # Each FMI 3.0 unknown once, as its description lists it, on the union of its
        # elements' dependencies (dependent where any element's is).
        for table, unknowns in ((initial, d.initialUnknowns), (after, d.outputs + d.derivatives)):
            structure = fmi3_structure(unknowns)
            assert sorted(structure) == sorted(table)
            for vr, rows in table.items():
                kinds = {}
                for _, known, _, kind in rows:
                    kinds[known] = "dependent" if kind == 5 or kinds.get(known) == "dependent" else "constant"
                assert structure[vr] == kinds, f"value reference {vr}"
        for vr, deps in initial.items():
            assert variable_dependencies(s, vr) == deps, f"value reference {vr} when instantiated"
        s.enterInitializationMode(startTime=0.0)
        for vr, deps in initial.items():
            assert variable_dependencies(s, vr) == deps, f"value reference {vr} in initialization"
        s.exitInitializationMode()
        for vr, deps in after.items():
            assert variable_dependencies(s, vr) == deps, f"value reference {vr} in step mode"
        if model == "Quadrotor":
            # R's nine elements, each on the quaternion's four states, element by element.
            assert [row[0] for row in variable_dependencies(s, s.vr["R"])] == sorted(list(range(1, 10)) * 4)
        s.terminate()
    finally:
        s.freeInstance()
    if d.derivatives:
        m = model_exchange_at_case(model, tmp_path)
        try:
            for vr, deps in after.items():
                assert variable_dependencies(m, vr) == deps, f"value reference {vr} in continuous-time mode"
        finally:
            m.terminate()
            m.freeInstance()


def test_quadrotor_arrays_take_their_elements_in_row_major_order_bitwise_as_the_fmi2_scalars(tmp_path, fmu_path):
    s = open3("Quadrotor", tmp_path, FMU3Slave)
    description = read_model_description(str(fmu_path("Quadrotor")))
    unzipdir = tmp_path / "fmi2"
    extract(str(fmu_path("Quadrotor")), unzipdir=str(unzipdir))
    fmi2 = FMU2Slave(guid=description.guid, unzipDirectory=str(unzipdir), modelIdentifier="Quadrotor",
                     instanceName="fmi2")
    fmi2.instantiate()
    fmi2_vr = {v.name: v.valueReference for v in description.modelVariables}
    try:
        attitude = {"alpha": 0.1, "beta": 0.3, "gamma": -0.2, "omega_x": 0.5, "omega_z": 1.0}
        inertia = {"Ixx": 4e-3, "Iyy": 5e-3, "Izz": 8e-3, "Ixy": 3e-4, "Ixz": -2e-4, "Iyz": 1e-4}
        s.setFloat64([s.vr["J_diagonal"], s.vr["J_off_diagonal"]], list(inertia.values()))
        fmi2.setReal([fmi2_vr[n] for n in inertia], list(inertia.values()))
        s.enterInitializationMode(startTime=0.0)
        assert s.getFloat64([s.vr["J_off_diagonal"], s.vr["m"]], 4) == [3e-4, -2e-4, 1e-4, 0.5]
        fmi2.setupExperiment(startTime=0.0)
        fmi2.enterInitializationMode()
        s.setFloat64([s.vr[n] for n in attitude], list(attitude.values()))
        fmi2.setReal([fmi2_vr[n] for n in attitude], list(attitude.values()))
        s.exitInitializationMode()
        fmi2.exitInitializationMode()
        rotation = [f"R{i}{j}" for i in (1, 2, 3) for j in (1, 2, 3)]
        for step in range(20):
            s.doStep(step * 0.01, 0.01)
            fmi2.doStep(currentCommunicationPoint=step * 0.01, communicationStepSize=0.01)
            assert s.getFloat64([s.vr["R"]], 9) == fmi2.getReal([fmi2_vr[n] for n in rotation])
        # Independently: R_b^i = R_z(alpha) R_x(beta) R_y(gamma) of the output Euler angles.
        a, b, g = s.getFloat64([s.vr["alpha"], s.vr["beta"], s.vr["gamma"]])
        rz = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])
        rx = np.array([[1, 0, 0], [0, np.cos(b), -np.sin(b)], [0, np.sin(b), np.cos(b)]])
        ry = np.array([[np.cos(g), 0, np.sin(g)], [0, 1, 0], [-np.sin(g), 0, np.cos(g)]])
        np.testing.assert_allclose(np.array(s.getFloat64([s.vr["R"]], 9)).reshape(3, 3), rz @ rx @ ry, atol=1e-12)
        # The other elements' value references are no FMI 3.0 variables; nValues counts elements.
        with pytest.raises(FMICallException):
            s.getFloat64([s.vr["R"] + 1])
        assert (f"fmi3GetFloat64: value reference {s.vr['R'] + 1} is no variable of the FMI 3.0 description: "
                f"it is element 2 of the array R (value reference {s.vr['R']})") in s.log.text()
        with pytest.raises(FMICallException):
            s.getFloat64([s.vr["R"], s.vr["z"]])
        assert "fmi3GetFloat64: nValues = 2 but the 2 value references have 10 elements" in s.log.text()
    finally:
        s.freeInstance()
        fmi2.terminate()
        fmi2.freeInstance()


def test_variable_dependencies_refuse_bad_arguments_with_a_log_line(tmp_path):
    model = "DoubleInvertedPendulum"
    s = open3(model, tmp_path, FMU3Slave)
    try:
        d = s.description
        exact_state = s.vr["q1"]  # an <Output> after initialization, no <InitialUnknown>
        with pytest.raises(FMICallException):
            variable_dependencies(s, exact_state)
        assert (f"fmi3GetNumberOfVariableDependencies: value reference {exact_state} (q1) is no unknown "
                "in Instantiated and Initialization Mode") in s.log.text()
        s.reset()
        s.enterInitializationMode(startTime=0.0)
        s.exitInitializationMode()
        output = d.outputs[-1].variable.valueReference
        count = len(variable_dependencies(s, output))
        assert count > 0
        # Each refusal leaves the instance in the error state, where the table still answers.
        parameter = next(v for v in d.modelVariables if v.causality == "parameter")
        for vr in (parameter.valueReference, TIME_VALUE_REFERENCE, 4_000_000_000):
            with pytest.raises(FMICallException):
                variable_dependencies(s, vr)
            assert f"value reference {vr}" in s.log.text() and "is no unknown after initialization" in s.log.text()
        assert f"value reference {parameter.valueReference} ({parameter.name}) is no unknown" in s.log.text()
        with pytest.raises(FMICallException):
            s.fmi3GetNumberOfVariableDependencies(s.component, output, None)
        assert "fmi3GetNumberOfVariableDependencies: nDependencies is NULL" in s.log.text()
        k = count + 1
        buffers = [(c_size_t * k)(), (c_uint32 * k)(), (c_size_t * k)(), (c_int * k)()]
        with pytest.raises(FMICallException):
            s.fmi3GetVariableDependencies(s.component, output, *buffers, k)
        assert (f"fmi3GetVariableDependencies: nDependencies = {k}, but value reference {output} "
                f"has {count}") in s.log.text()
        buffers[1] = None
        with pytest.raises(FMICallException):
            s.fmi3GetVariableDependencies(s.component, output, *buffers, count)
        assert f"fmi3GetVariableDependencies: independents is NULL but its length is {count}" in s.log.text()
    finally:
        s.freeInstance()


def test_fmi3_warnings_and_errors_name_the_fmi3_function(tmp_path):
    s = open3("DoubleInvertedPendulum", tmp_path, FMU3Slave, loggingOn=True)
    try:
        # A warning of the shared experiment setup, which FMI 2.0 reaches by fmi2SetupExperiment.
        s.enterInitializationMode(tolerance=1e-30, startTime=0.0)
        assert "fmi3EnterInitializationMode: tolerance 1e-30 is below" in s.log.text()
        s.exitInitializationMode()
        # Errors of the shared step and value code.
        with pytest.raises(FMICallException):
            s.doStep(0.0, -1.0)
        assert "fmi3DoStep: communicationStepSize = -1 must be finite and > 0" in s.log.text()
        s.reset()
        s.enterInitializationMode(startTime=0.0)
        s.exitInitializationMode()
        with pytest.raises(FMICallException):
            s.getInt64([s.vr["q1"]])
        assert f"fmi3GetInt64: value reference {s.vr['q1']}" in s.log.text()
        lines = [m for _, _, m in s.log.lines]
        assert len(lines) > 10
        assert not [m for m in lines if "fmi2" in m]
    finally:
        s.freeInstance()


def ecos_run(path: Path, steps: int = 100) -> list[tuple[float, ...]]:
    """Ecos (ecospy 0.7.2) loads the FMU alone and steps it at 10 ms, reading the pendulum's
    states after every step."""
    import system_hosts

    system_hosts.preload_tbb()
    from ecospy import EcosSimulation, EcosSimulationStructure

    structure = EcosSimulationStructure()
    structure.add_model("plant", str(path))
    simulation = EcosSimulation(structure=structure, step_size=0.01)
    simulation.init()
    rows = []
    for _ in range(steps):
        t = simulation.step()
        rows.append((t, *(simulation.get_real(f"plant::{n}") for n in ("q1", "q2", "q3", "dq1", "dq2", "dq3"))))
    simulation.terminate()
    simulation.free()
    return rows


def test_ecos_loads_and_steps_the_fmi3_fmu_bitwise_as_the_fmi2_fmu(fmu_path, capfd):
    model = "DoubleInvertedPendulum"
    fmi3 = ecos_run(fmi3_fmu(model))
    printed = capfd.readouterr()
    fmi2 = ecos_run(fmu_path(model))
    # What Ecos prints for the FMI 3.0 FMU (the note of issue 16 quotes it): fmi4c's
    # "Loading FMI version 3...", a skipped `solver` (Enumeration: "of unsupported type").
    print(printed.out + printed.err)
    assert "Loading FMI version 3" in printed.out + printed.err
    assert fmi3 == fmi2
    assert abs(fmi3[-1][0] - 1.0) < 1e-12
    assert max(abs(row[2] - fmi3[0][2]) for row in fmi3) > 0.01, "q2 moves"
