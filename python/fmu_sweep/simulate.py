"""One sample, run where it is sent (a dask worker, or the calling process when serial).

A ``Runner`` extracts the FMUs of a target once, instantiates each component once through
fmpy's ``FMU2Slave`` and reuses the instances from sample to sample through ``fmi2Reset``;
only after ``fmi2Fatal`` (when the standard allows nothing but ``fmi2FreeInstance``) is an
instance freed and made anew.

A closed loop runs under a Jacobi master, the scheme of libcosim and Ecos: every component
steps from the same values, then every output is read and fed to the input of the same
connection. Before initialization ends the connections are exchanged as many times as there
are components, so that values through a chain of direct feedthroughs settle. This is the
``jacobi`` master of ``tests/support/system_hosts.py``, which the system tests compare with
libcosim and Ecos; here it is written over preallocated ctypes arrays and reused instances.

Status of a run: ``ok``; ``discard``, ``error`` or ``fatal`` (the FMI status of the call that
failed, with the FMU's log lines); ``exception`` (the host side raised). A worker process
that dies is recorded by the sweep as ``crashed``.
"""

from __future__ import annotations

import ctypes
import math
import os
import shutil
import socket
import tempfile
import time
import zipfile
import io
from dataclasses import dataclass, field

import numpy as np

from .description import Target, Variable
from .metrics import Metric

STATUS_NAMES = ["ok", "warning", "discard", "error", "fatal", "pending"]


class StepFailed(Exception):
    def __init__(self, function: str, status: int, at: float | None = None):
        super().__init__(f"{function} returned fmi2{STATUS_NAMES[status].capitalize()}")
        self.function, self.status, self.at = function, status, at


def raw(slave, function: str):
    """The library's own function, without fmpy's per-call wrapper (which raises on a status
    above fmi2Warning): the inner loop reads the status itself."""
    return slave._functions[function]


def _reals(n: int):
    return (ctypes.c_double * n)()


def _vrs(values):
    return (ctypes.c_uint * len(values))(*values)


class Instance:
    """One component's FMU2Slave with a logger that keeps the lines of the current run."""

    def __init__(self, component, directory: str):
        from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE

        self.component = component
        self.model = component.model
        self.directory = directory
        self.lines: list[tuple[int, str]] = []

        def logger(_environment, _instance, status, _category, message):
            # The runtime sends printf-safe text without arguments: "%%" is "%".
            self.lines.append((status, message.decode(errors="replace").replace("%%", "%")))

        self._logger = fmi2CallbackLoggerTYPE(logger)
        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.logger = self._logger
        self._slave_type = FMU2Slave
        self._make()

    def _make(self):
        self.slave = self._slave_type(
            guid=self.model.guid,
            unzipDirectory=self.directory,
            modelIdentifier=self.model.identifier,
            instanceName=self.component.name or self.model.name,
        )
        self.slave.instantiate(callbacks=self._callbacks, loggingOn=False)
        self.used = False

    def begin(self):
        """Back to the instantiated state, for the next sample."""
        from fmpy.fmi1 import FMICallException

        self.lines.clear()
        if self.used:
            try:
                self.slave.reset()
            except FMICallException:
                self.slave.freeInstance()
                self._make()
        self.used = True

    def discard_after_fatal(self):
        self.slave.freeInstance()
        self._make()

    def call(self, function: str, *args):
        """An fmpy call; a status above fmi2Warning raises StepFailed."""
        from fmpy.fmi1 import FMICallException

        try:
            return getattr(self.slave, function)(*args)
        except FMICallException as e:
            raise StepFailed(e.function, e.status) from None

    def set(self, variables: list[Variable], values: list[float]):
        for kind in ("Real", "Integer", "Enumeration", "Boolean"):
            chosen = [(v, x) for v, x in zip(variables, values) if v.type == kind]
            if not chosen:
                continue
            vrs = [v.value_reference for v, _ in chosen]
            if kind == "Real":
                self.call("setReal", vrs, [float(x) for _, x in chosen])
            elif kind == "Boolean":
                self.call("setBoolean", vrs, [bool(x) for _, x in chosen])
            else:
                self.call("setInteger", vrs, [int(x) for _, x in chosen])

    def log_text(self, at_least: int = 1) -> str:
        return "\n".join(f"[{STATUS_NAMES[s]}] {m}" for s, m in self.lines if s >= at_least)


@dataclass
class Plan:
    """What to do with every sample: stop time, step, what to measure and keep."""

    stop_time: float
    step: float
    metrics: list[Metric]
    trajectories: list[str] = field(default_factory=list)
    tolerance: float | None = None

    @property
    def steps(self) -> int:
        return int(round(self.stop_time / self.step))

    def recorded(self) -> list[str]:
        names = []
        for name in [m.variable for m in self.metrics] + self.trajectories:
            if name not in names:
                names.append(name)
        return names


class Runner:
    """The instances of one target in one process, reused from sample to sample."""

    def __init__(self, target: Target, columns: list[str]):
        self.target = target
        self.columns = columns
        self.directory = tempfile.mkdtemp(prefix=f"fmu_sweep_{target.digest}_")
        self.instances: dict[str, Instance] = {}
        for component in target.components:
            unzip = os.path.join(self.directory, component.name or component.model.name)
            with zipfile.ZipFile(io.BytesIO(component.model.fmu)) as archive:
                archive.extractall(unzip)
            self.instances[component.name] = Instance(component, unzip)
        self.by_column = []
        for column in columns:
            resolved = target.resolve(column)
            if resolved is None:
                raise KeyError(column)
            self.by_column.append((resolved[0].name, resolved[1]))
        self.worker = socket.gethostname() + ":" + str(os.getpid())

    def close(self):
        for instance in self.instances.values():
            try:
                instance.slave.freeInstance()
            except Exception:
                pass
        shutil.rmtree(self.directory, ignore_errors=True)

    def _start(self, values, plan_stop: float | None, tolerance: float | None):
        """Reset, set up, enter initialization, apply the system's start values and the
        sample's values (column by column, so a refusal names its column)."""
        for instance in self.instances.values():
            instance.begin()
            instance.call("setupExperiment", tolerance, 0.0, plan_stop)
            instance.call("enterInitializationMode")
            starts = instance.component.start_values
            if starts:
                names = list(starts)
                instance.set([instance.model.variables[n] for n in names], [starts[n] for n in names])
        for index, ((component, variable), value) in enumerate(zip(self.by_column, values)):
            try:
                self.instances[component].set([variable], [value])
            except StepFailed as failure:
                failure.column = self.columns[index]
                raise

    def check(self, values) -> tuple[str | None, str] | None:
        """The FMUs' own refusal of a sample, at set time or when initialization ends:
        (column or None for a rule across columns, the FMU's log line); None if accepted."""
        try:
            self._start(values, None, None)
            self._exchange_settled()
            for instance in self.instances.values():
                instance.call("exitInitializationMode")
            for instance in self.instances.values():
                instance.call("terminate")
            return None
        except StepFailed as failure:
            text = "; ".join(i.log_text(2) for i in self.instances.values() if i.log_text(2)) or str(failure)
            if failure.status >= 4:
                for instance in self.instances.values():
                    instance.discard_after_fatal()
            return getattr(failure, "column", None), text

    # The closed loop's exchange, over preallocated arrays.
    def _wire(self, recorded: list[str]):
        self._outputs = {}
        for name, instance in self.instances.items():
            wanted = list(dict.fromkeys(out for start, out, _, _ in self.target.connections if start == name))
            vrs = [instance.model.variables[n].value_reference for n in wanted]
            self._outputs[name] = (wanted, _vrs(vrs), _reals(len(vrs)))
        self._inputs = {}
        for name, instance in self.instances.items():
            feeds = [(start, out, inp) for start, out, end, inp in self.target.connections if end == name]
            if not feeds:
                continue
            vrs = [instance.model.variables[inp].value_reference for _, _, inp in feeds]
            sources = [(start, self._outputs[start][0].index(out)) for start, out, _ in feeds]
            self._inputs[name] = (sources, _vrs(vrs), _reals(len(vrs)))
        # What is recorded is read after the exchange, so that an output with direct
        # feedthrough (a controller's) belongs to the inputs of the same time.
        self._recorded = []
        per_component: dict[str, list[str]] = {}
        for r in recorded:
            component, variable = self.target.resolve(r)
            per_component.setdefault(component.name, []).append(variable.name)
        for name, names in per_component.items():
            instance = self.instances[name]
            vrs = [instance.model.variables[n].value_reference for n in names]
            self._recorded.append((instance, _vrs(vrs), _reals(len(vrs))))
        self._record_index = []
        for r in recorded:
            component, variable = self.target.resolve(r)
            block = list(per_component).index(component.name)
            self._record_index.append((block, per_component[component.name].index(variable.name)))

    def _read_outputs(self):
        for name, (names, vrs, values) in self._outputs.items():
            if vrs:
                instance = self.instances[name]
                status = raw(instance.slave, "fmi2GetReal")(instance.slave.component, vrs, len(names), values)
                if status > 1:
                    raise StepFailed("fmi2GetReal", status)

    def _write_inputs(self):
        for name, (sources, vrs, values) in self._inputs.items():
            for k, (start, index) in enumerate(sources):
                values[k] = self._outputs[start][2][index]
            instance = self.instances[name]
            status = raw(instance.slave, "fmi2SetReal")(instance.slave.component, vrs, len(sources), values)
            if status > 1:
                raise StepFailed("fmi2SetReal", status)

    def _exchange_settled(self):
        if not self.target.connections:
            return
        if not hasattr(self, "_outputs"):
            self._wire([])
        for _ in self.instances:
            self._read_outputs()
            self._write_inputs()

    def run(self, sample: int, values, plan: Plan) -> dict:
        """One sample from reset to stop time; never raises for a failing run."""
        started = time.perf_counter()
        recorded = plan.recorded()
        self._wire(recorded)
        steps = plan.steps
        series = np.full((len(recorded), steps + 1), math.nan)
        times = np.arange(steps + 1) * plan.step
        status, failure, reached, do_step = "ok", None, 0.0, 0.0
        try:
            self._start(values, plan.stop_time, plan.tolerance)
            self._exchange_settled()
            for instance in self.instances.values():
                instance.call("exitInitializationMode")
            self._take(series, 0)
            slaves = [(i, raw(i.slave, "fmi2DoStep"), i.slave.component) for i in self.instances.values()]
            h = plan.step
            for k in range(steps):
                t = k * h
                begin = time.perf_counter()
                for instance, do_step_function, component in slaves:
                    code = do_step_function(component, t, h, 1)
                    if code > 1:
                        do_step += time.perf_counter() - begin
                        raise StepFailed("fmi2DoStep", code, self._last_successful(instance, t))
                do_step += time.perf_counter() - begin
                self._read_outputs()
                if self.target.connections:
                    self._write_inputs()
                self._take(series, k + 1)
                reached = (k + 1) * h
            for instance in self.instances.values():
                instance.call("terminate")
        except StepFailed as e:
            failure = e
            status = STATUS_NAMES[e.status] if e.status < len(STATUS_NAMES) else "error"
            if e.at is not None:
                reached = e.at
            if e.status >= 4:
                for instance in self.instances.values():
                    instance.discard_after_fatal()
        except Exception as e:  # the host side: recorded, the sweep goes on
            status, failure = "exception", e
        log = "\n".join(
            (f"{name}: " if name else "") + line
            for name, instance in self.instances.items()
            for line in instance.log_text(1).splitlines()
        )
        if failure is not None and not log:
            log = str(failure)
        elif failure is not None:
            log = f"{failure}\n{log}"
        row = {
            "sample": sample,
            "status": status,
            "message": log,
            "t_end": float(reached),
        }
        for metric in plan.metrics:
            index = recorded.index(metric.variable)
            row[metric.text] = metric.evaluate(times, series[index]) if status == "ok" else math.nan
        for name in plan.trajectories:
            row[f"trajectory:{name}"] = series[recorded.index(name)].tolist()
        if plan.trajectories:
            row["trajectory:time"] = times.tolist()
        row["do_step_s"] = do_step
        row["wall_time_s"] = time.perf_counter() - started
        row["worker"] = self.worker
        return row

    def _take(self, series, k):
        for instance, vrs, values in self._recorded:
            status = raw(instance.slave, "fmi2GetReal")(instance.slave.component, vrs, len(vrs), values)
            if status > 1:
                raise StepFailed("fmi2GetReal", status)
        for r, (block, index) in enumerate(self._record_index):
            series[r, k] = self._recorded[block][2][index]

    @staticmethod
    def _last_successful(instance: Instance, t: float) -> float:
        from fmpy.fmi2 import fmi2LastSuccessfulTime

        value = ctypes.c_double(t)
        raw(instance.slave, "fmi2GetRealStatus")(instance.slave.component, fmi2LastSuccessfulTime, ctypes.byref(value))
        return value.value
