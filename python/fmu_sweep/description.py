"""What a sweep runs, read from the files themselves: the variables of an FMU
(``modelDescription.xml``) or the components, start values and connections of a closed loop
(an SSP 1.0 archive's ``SystemStructure.ssd``), and which variables a sample may set.

A sample column names a variable: ``m`` for an FMU, ``component.variable`` for a system
(``quadrotor.m``). A host may give a value before initialization only to a parameter, an
input, or a variable with ``initial="exact"`` or ``"approx"`` (FMI 2.0.4, section 2.2.7, the
table of which variables ``fmi2SetXXX`` may be called on); every other name is refused.
"""

from __future__ import annotations

import hashlib
import io
import math
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

SSP_NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
}
TYPES = ("Real", "Integer", "Boolean", "Enumeration", "String")


@dataclass(frozen=True)
class Variable:
    name: str
    value_reference: int
    type: str
    causality: str
    variability: str
    initial: str | None
    start: float | None
    minimum: float | None = None
    maximum: float | None = None
    items: tuple[int, ...] = ()

    def settable_rule(self) -> str | None:
        """Why a host may not give this variable a value before initialization, or None."""
        if self.type == "String":
            return "a String variable cannot be swept (numbers only)"
        if self.causality in ("parameter", "input"):
            return None
        if self.initial in ("exact", "approx"):
            return None
        return (
            f"causality={self.causality} initial={self.initial or 'calculated'}: only parameters, "
            'inputs and variables with initial="exact" or "approx" take a value from the host '
            "before initialization (FMI 2.0.4, section 2.2.7)"
        )

    def value_rule(self, value: float) -> str | None:
        """The modelDescription's own rule that ``value`` breaks, or None."""
        if self.type in ("Integer", "Enumeration") and value != math.floor(value):
            return f"{self.type} takes whole numbers"
        if self.type == "Boolean" and value not in (0.0, 1.0):
            return "Boolean takes 0 or 1"
        if self.type == "Enumeration" and self.items and int(value) not in self.items:
            return f"not an item of the enumeration (items {', '.join(map(str, self.items))})"
        if self.minimum is not None and value < self.minimum:
            return f"below min={self.minimum!r} in modelDescription.xml"
        if self.maximum is not None and value > self.maximum:
            return f"above max={self.maximum!r} in modelDescription.xml"
        return None


@dataclass
class Model:
    """One FMU: its bytes (sent to the workers as they are) and its variables."""

    name: str
    fmu: bytes
    guid: str
    identifier: str
    variables: dict[str, Variable]
    default_step: float | None = None
    default_stop: float | None = None

    @property
    def digest(self) -> str:
        return hashlib.sha256(self.fmu).hexdigest()[:16]


def _float(text: str | None) -> float | None:
    return None if text is None else float(text)


def read_model(fmu: bytes, name: str = "") -> Model:
    with zipfile.ZipFile(io.BytesIO(fmu)) as archive:
        root = ET.fromstring(archive.read("modelDescription.xml"))
    enumerations = {}
    for simple in root.findall("TypeDefinitions/SimpleType"):
        enumeration = simple.find("Enumeration")
        if enumeration is not None:
            enumerations[simple.get("name")] = tuple(int(i.get("value")) for i in enumeration.findall("Item"))
    variables = {}
    for element in root.find("ModelVariables"):
        typed = next(child for child in element if child.tag in TYPES)
        start = typed.get("start")
        if typed.tag == "Boolean" and start is not None:
            start = 1.0 if start in ("true", "1") else 0.0
        elif typed.tag == "String":
            start = None
        variables[element.get("name")] = Variable(
            name=element.get("name"),
            value_reference=int(element.get("valueReference")),
            type=typed.tag,
            causality=element.get("causality", "local"),
            variability=element.get("variability", "continuous"),
            initial=element.get("initial"),
            start=_float(start) if not isinstance(start, float) else start,
            minimum=_float(typed.get("min")),
            maximum=_float(typed.get("max")),
            items=enumerations.get(typed.get("declaredType"), ()) if typed.tag == "Enumeration" else (),
        )
    cosimulation = root.find("CoSimulation")
    if cosimulation is None:
        raise ValueError(f"{name or root.get('modelName')}: the FMU has no Co-Simulation interface")
    experiment = root.find("DefaultExperiment")
    return Model(
        name=name or root.get("modelName"),
        fmu=fmu,
        guid=root.get("guid"),
        identifier=cosimulation.get("modelIdentifier"),
        variables=variables,
        default_step=_float(experiment.get("stepSize")) if experiment is not None else None,
        default_stop=_float(experiment.get("stopTime")) if experiment is not None else None,
    )


@dataclass
class Component:
    name: str
    model: Model
    start_values: dict[str, float] = field(default_factory=dict)


@dataclass
class Target:
    """What one sample runs: one FMU (a single component named ``""``) or a closed loop."""

    name: str
    components: list[Component]
    # (from component, output, to component, input), in the SSD's order
    connections: list[tuple[str, str, str, str]] = field(default_factory=list)
    default_step: float | None = None
    default_stop: float | None = None

    @property
    def is_system(self) -> bool:
        return bool(self.components[0].name)

    @property
    def digest(self) -> str:
        h = hashlib.sha256()
        for c in self.components:
            h.update(c.name.encode() + b"\0" + c.model.digest.encode() + repr(sorted(c.start_values.items())).encode())
        h.update(repr(self.connections).encode())
        return h.hexdigest()[:16]

    def resolve(self, column: str) -> tuple[Component, Variable] | None:
        """The component and variable a sample column or metric argument names, or None."""
        if self.is_system:
            component_name, _, variable = column.partition(".")
            for c in self.components:
                if c.name == component_name and variable in c.model.variables:
                    return c, c.model.variables[variable]
            return None
        c = self.components[0]
        return (c, c.model.variables[column]) if column in c.model.variables else None

    def default(self, column: str) -> float | None:
        """The value a run has unless a sample sets it: the system's start value, else the
        modelDescription's start."""
        component, variable = self.resolve(column)
        return component.start_values.get(variable.name, variable.start)

    def settable_columns(self) -> list[str]:
        names = []
        for c in self.components:
            for v in c.model.variables.values():
                if v.settable_rule() is None:
                    names.append(f"{c.name}.{v.name}" if c.name else v.name)
        return names


def load_fmu(path: Path) -> Target:
    model = read_model(Path(path).read_bytes())
    return Target(model.name, [Component("", model)], [], model.default_step, model.default_stop)


def load_ssp(path: Path) -> Target:
    with zipfile.ZipFile(path) as archive:
        root = ET.fromstring(archive.read("SystemStructure.ssd"))
        system = root.find("ssd:System", SSP_NS)
        components = []
        for element in system.findall("ssd:Elements/ssd:Component", SSP_NS):
            model = read_model(archive.read(element.get("source")), element.get("source").rsplit("/", 1)[-1][:-4])
            values = {}
            for p in element.findall(".//ssv:ParameterSet/ssv:Parameters/ssv:Parameter", SSP_NS):
                typed = next(iter(p))
                values[p.get("name")] = float(typed.get("value"))
            components.append(Component(element.get("name"), model, values))
    connections = [
        (c.get("startElement"), c.get("startConnector"), c.get("endElement"), c.get("endConnector"))
        for c in system.findall("ssd:Connections/ssd:Connection", SSP_NS)
    ]
    experiment = root.find("ssd:DefaultExperiment", SSP_NS)
    step = stop = None
    if experiment is not None:
        fixed = experiment.find(".//osp:FixedStepAlgorithm", SSP_NS)
        step = _float(fixed.get("baseStepSize")) if fixed is not None else None
        stop = _float(experiment.get("stopTime"))
    return Target(root.get("name"), components, connections, step, stop)


def load(fmu: Path | None = None, ssp: Path | None = None) -> Target:
    if (fmu is None) == (ssp is None):
        raise ValueError("give either an FMU or an SSP file")
    return load_fmu(fmu) if fmu is not None else load_ssp(ssp)
