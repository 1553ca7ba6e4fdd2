"""Low-level access to a packaged FMU through fmpy's FMU2Model / FMU2Slave.

``open_instance(fmu, tmp_path, "ME" | "CS")`` extracts the archive, instantiates it with a
logger that records every message (status, category, text), and frees the instance at the
end of the ``with`` block. Nothing here knows a particular model.
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass, field
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Model,
    FMU2Slave,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)

STATUS_NAMES = ["OK", "Warning", "Discard", "Error", "Fatal", "Pending"]


@dataclass
class LogRecorder:
    """The FMU's log lines as (status name, category, message)."""

    lines: list[tuple[str, str, str]] = field(default_factory=list)

    def __post_init__(self):
        def logger(_environment, _instance, status, category, message):
            # The message is a printf format (the FMU passes no further arguments): "%%" is "%".
            text = message.decode().replace("%%", "%")
            self.lines.append((STATUS_NAMES[status], category.decode(), text))

        # Not through fmpy's addLoggerProxy: it keeps the last logger in one global, which
        # every later instance of any test would call after this recorder is gone.
        self._logger = fmi2CallbackLoggerTYPE(logger)
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = self._logger

    def errors(self) -> list[str]:
        return [message for status, _, message in self.lines if status in ("Error", "Fatal")]

    def clear(self):
        self.lines.clear()


@contextlib.contextmanager
def open_instance(fmu: Path, tmp_path: Path, interface: str, name: str = "instance"):
    """An instantiated FMU2Model ("ME") or FMU2Slave ("CS") with ``.log`` (a LogRecorder) and
    ``.description`` (fmpy's model description)."""
    description = read_model_description(str(fmu))
    unzipdir = tmp_path / f"{name}_{interface}"
    if not unzipdir.exists():
        extract(str(fmu), unzipdir=str(unzipdir))
    kind = {"ME": FMU2Model, "CS": FMU2Slave}[interface]
    identifier = (description.modelExchange if interface == "ME" else description.coSimulation).modelIdentifier
    instance = kind(
        guid=description.guid,
        unzipDirectory=str(unzipdir),
        modelIdentifier=identifier,
        instanceName=name,
    )
    instance.log = LogRecorder()
    instance.description = description
    instance.instantiate(callbacks=instance.log.callbacks)
    try:
        yield instance
    finally:
        instance.freeInstance()


def refused(call, *args) -> int:
    """Runs an fmpy call that must fail; returns the fmi2Status it failed with."""
    try:
        call(*args)
    except FMICallException as failure:
        return failure.status
    raise AssertionError(f"{getattr(call, '__name__', call)}{args} succeeded but must be refused")


def value_references(description) -> dict[str, int]:
    """Value reference of every variable, by name."""
    return {v.name: v.valueReference for v in description.modelVariables}
