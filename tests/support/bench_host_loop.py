"""What a Python host's loop costs per step with each plant, against the C fixture of
``build-fmu/bench/euler_fmu.c`` (one forward-Euler step per fmi2DoStep: the floor of the
host's own overhead). Run by ``cargo xtask bench``; it prints a Markdown table and asserts
nothing.

Each run is fmpy's ``FMU2Slave``: instantiate, initialize, 100 000 x doStep(1 ms), terminate,
free; in three variants: doStep alone, doStep then fmi2GetReal of every output, and fmi2SetReal
of every input (alternating between the start values and 1e-3 more) then doStep. The fixture
gets and sets as many values per call as the plant it is compared with (fmpy's conversion
of the host's lists costs per value: that is the host's part, not the FMU's): its outputs x
and v and then its inputs' values, round again for more; its inputs u1, u2, ... The runs
alternate, the fixture next to each plant in every round, so that the machine's load hits
both; a ratio is the median over the rounds of plant / fixture within a round, a time the
median of the rounds (wall time, ``time.perf_counter``).

    FMU_DIR=target/fmu EULER_DIR=target/bench/euler python tests/support/bench_host_loop.py [--update-readme]
"""

from __future__ import annotations

import copy
import os
import statistics
import sys
import tempfile
import time
import zipfile
from pathlib import Path

import readme_figures

PLANTS = ("DoubleInvertedPendulum", "Quadrotor", "Manipulator")
STEPS = 100_000
H = 1e-3
ROUNDS = 5
VARIANTS = ("doStep", "doStep + getReal(outputs)", "setReal(inputs) + doStep")


class Fmu:
    """An unzipped FMU and what the loops need of its description."""

    def __init__(self, label: str, directory: Path):
        from fmpy import read_model_description

        self.label = label
        self.name = label
        self.directory = directory
        description = read_model_description(str(directory / "modelDescription.xml"))
        self.guid = description.guid
        self.identifier = description.coSimulation.modelIdentifier
        real = [v for v in description.modelVariables if v.type == "Real"]
        self.outputs = [v.valueReference for v in real if v.causality == "output"]
        inputs = [v for v in real if v.causality == "input"]
        self.inputs = [v.valueReference for v in inputs]
        self.input_values = ([float(v.start or 0.0) for v in inputs], [float(v.start or 0.0) + 1e-3 for v in inputs])

    def counts(self) -> str:
        return f"{len(self.outputs)} / {len(self.inputs)}"

    def as_many_as(self, plant: "Fmu") -> "Fmu":
        """The fixture getting and setting as many values per call as `plant`: its outputs
        and then its inputs' values (round again for more), its first inputs."""
        if len(plant.inputs) > len(self.inputs):
            raise ValueError(f"{plant.label} sets {len(plant.inputs)} inputs, the fixture has {len(self.inputs)}")
        view = copy.copy(self)
        view.label = f"{self.label}, {plant.counts()}"  # the key of its figures
        readable = self.outputs + self.inputs
        view.outputs = [readable[k % len(readable)] for k in range(len(plant.outputs))]
        view.inputs = self.inputs[: len(plant.inputs)]
        view.input_values = tuple(values[: len(plant.inputs)] for values in self.input_values)
        return view


def run(fmu: Fmu, variant: str) -> float:
    """Wall time of the loop, in ns per step."""
    from fmpy.fmi2 import FMU2Slave

    slave = FMU2Slave(
        guid=fmu.guid, unzipDirectory=str(fmu.directory), modelIdentifier=fmu.identifier, instanceName="bench"
    )
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    do_step, outputs, inputs, values = slave.doStep, fmu.outputs, fmu.inputs, fmu.input_values
    t = 0.0
    start = time.perf_counter()
    if variant == VARIANTS[0]:
        for _ in range(STEPS):
            do_step(t, H)
            t += H
    elif variant == VARIANTS[1]:
        get_real = slave.getReal
        for _ in range(STEPS):
            do_step(t, H)
            get_real(outputs)
            t += H
    else:
        set_real = slave.setReal
        for k in range(STEPS):
            set_real(inputs, values[k & 1])
            do_step(t, H)
            t += H
    elapsed = time.perf_counter() - start
    slave.terminate()
    slave.freeInstance()
    return 1e9 * elapsed / STEPS


def measure(fixture: Fmu, plants: list[Fmu], rounds: int = ROUNDS) -> dict:
    """{(label, variant): (median ns per step, median ratio to the fixture)}, the fixture
    with as many values per call as each plant."""
    times: dict = {}
    ratios: dict = {}
    for _ in range(rounds):
        for variant in VARIANTS:
            for plant in plants:
                floor_fmu = fixture.as_many_as(plant)
                floor = run(floor_fmu, variant)
                ns = run(plant, variant)
                times.setdefault((floor_fmu.label, variant), []).append(floor)
                times.setdefault((plant.label, variant), []).append(ns)
                ratios.setdefault((plant.label, variant), []).append(ns / floor)
    return {
        key: (statistics.median(values), statistics.median(ratios.get(key, [1.0])))
        for key, values in times.items()
    }


def table(fixture: Fmu, plants: list[Fmu], figures: dict) -> str:
    header = "| FMU | values got / set per step | " + " | ".join(f"{v} [ns] | vs C" for v in VARIANTS) + " |"
    lines = [header, "|---|---:|" + "---:|---:|" * len(VARIANTS)]
    for fmu in [row for plant in plants for row in (fixture.as_many_as(plant), plant)]:
        cells = []
        for variant in VARIANTS:
            ns, ratio = figures[(fmu.label, variant)]
            cells.append(f"{ns:.0f} | {ratio:.2f}x")
        lines.append(f"| {fmu.name} | {fmu.counts()} | " + " | ".join(cells) + " |")
    load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    return (
        "\n".join(lines)
        + f"\n\n{readme_figures.measured_label()} Load average at the end of the run: {load}.\n"
    )


def main(argv: list[str]) -> int:
    root = Path(__file__).resolve().parents[2]
    fmu_dir = Path(os.environ.get("FMU_DIR", root / "target" / "fmu"))
    euler_dir = Path(os.environ.get("EULER_DIR", root / "target" / "bench" / "euler"))
    if not (euler_dir / "modelDescription.xml").is_file():
        print(f"{euler_dir}: no C fixture (cargo xtask bench builds it)", file=sys.stderr)
        return 1
    with tempfile.TemporaryDirectory() as scratch:
        plants = []
        for name in PLANTS:
            fmu = fmu_dir / f"{name}.fmu"
            if not fmu.is_file():
                print(f"{fmu} not found: run `cargo xtask package-fmus` first", file=sys.stderr)
                return 1
            unzipped = Path(scratch) / name
            with zipfile.ZipFile(fmu) as archive:
                archive.extractall(unzipped)
            plants.append(Fmu(name, unzipped))
        fixture = Fmu("C fixture (forward Euler)", euler_dir)
        text = table(fixture, plants, measure(fixture, plants))
    print(text)
    if "--update-readme" in argv:
        readme_figures.write("bench-host-loop", text)
        print(f"wrote the section figures:bench-host-loop of {readme_figures.README}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
