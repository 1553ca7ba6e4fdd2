"""Samples: one CSV row per run, one column per variable (by name), and their checks.

A sample is refused before any run when a column names no settable variable, or a value
breaks a rule: a rule the modelDescription.xml states (type, enumeration items, ``min`` and
``max`` where it declares them), or the FMU's own refusal when the value is set
(``fmi2SetReal`` and friends) or when initialization ends (rules across parameters, such as
an inertia matrix's triangle inequality). The FMU's log line is the rule quoted.

``generate`` makes samples: a full grid, a Latin hypercube or a Sobol sequence
(``scipy.stats.qmc``), or uniform or normal perturbations around the values the target
declares (the system's start value, else the modelDescription's start).
"""

from __future__ import annotations

import csv
import itertools
import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .description import Target

METHODS = ("grid", "lhs", "sobol", "uniform", "normal")


class SampleError(ValueError):
    """Every problem found, one line each, naming the row and the rule."""

    def __init__(self, problems: list[str]):
        super().__init__("refused before any run:\n" + "\n".join(problems))
        self.problems = problems


@dataclass
class Samples:
    columns: list[str]
    values: np.ndarray  # (rows, columns), float64
    source: str = "samples"

    def __len__(self) -> int:
        return self.values.shape[0]

    def row_label(self, index: int) -> str:
        # Line 1 of a CSV file is its header: sample i is on line i + 2.
        return f"{self.source} line {index + 2} (sample {index})"


def read_csv(path: Path) -> Samples:
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise SampleError([f"{path} line 1: no header (one column per variable)"])
    header = [c.strip() for c in rows[0]]
    problems, values = [], []
    for line, row in enumerate(rows[1:], start=2):
        if not row or all(not cell.strip() for cell in row):
            continue
        if len(row) != len(header):
            problems.append(f"{path} line {line}: {len(row)} values for {len(header)} columns")
            continue
        parsed = []
        for column, cell in zip(header, row):
            try:
                parsed.append(float(cell))
            except ValueError:
                problems.append(f"{path} line {line}, column '{column}' = {cell!r}: not a number")
                parsed.append(math.nan)
        values.append(parsed)
    if problems:
        raise SampleError(problems)
    return Samples(header, np.array(values, dtype=float).reshape(len(values), len(header)), str(path))


def write_csv(samples: Samples, path: Path) -> None:
    with open(path, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(samples.columns)
        for row in samples.values:
            # repr of a float reads back to the same bits.
            writer.writerow([repr(float(x)) for x in row])


def check(target: Target, samples: Samples, refusals=None) -> list[str]:
    """Every problem of the samples, as lines naming row, column, value and rule; [] if none.

    Static rules first (names, types, the XML's bounds); then, for the rows that pass them,
    each row as the run would set it: ``refusals(rows)`` gives, for each row number in
    ``rows``, the FMU's refusal of that row (``simulate.Runner.check``: (column or None,
    the FMU's log line), or None), in order. A sweep computes them where it runs (its
    workers, or its own Runner); by default a Runner is made here."""
    problems = []
    if len(set(samples.columns)) != len(samples.columns):
        repeated = sorted({c for c in samples.columns if samples.columns.count(c) > 1})
        problems.append(f"{samples.source} line 1 (header): column(s) {', '.join(repeated)} given twice")
    resolved = []
    for column in samples.columns:
        found = target.resolve(column)
        if found is None:
            hint = "component.variable, e.g. " + target.settable_columns()[0] if target.is_system else "a variable of the FMU"
            problems.append(
                f"{samples.source} line 1 (header), column '{column}': no variable of that name in {target.name} ({hint})"
            )
        elif found[1].settable_rule():
            problems.append(f"{samples.source} line 1 (header), column '{column}': {found[1].settable_rule()}")
        resolved.append(found)
    if problems:
        return problems
    static_ok = []
    for i, row in enumerate(samples.values):
        bad = False
        for column, (_, variable), value in zip(samples.columns, resolved, row):
            rule = variable.value_rule(value) if math.isfinite(value) else None
            if rule:
                problems.append(f"{samples.row_label(i)}, column '{column}' = {float(value)!r}: {rule}")
                bad = True
        if not bad:
            static_ok.append(i)
    if not static_ok:
        return problems
    for i, refusal in zip(static_ok, (refusals or _refusals_here(target, samples))(static_ok)):
        if refusal is not None:
            column, text = refusal
            where = f"column '{column}' = {float(samples.values[i][samples.columns.index(column)])!r}" if column else "the row's values together"
            problems.append(f"{samples.row_label(i)}, {where}: refused by the FMU: {text}")
        elif not all(math.isfinite(x) for x in samples.values[i]):
            column = samples.columns[int(np.flatnonzero(~np.isfinite(samples.values[i]))[0])]
            problems.append(f"{samples.row_label(i)}, column '{column}': a value must be a finite number")
    return problems


def _refusals_here(target: Target, samples: Samples):
    def refusals(rows: list[int]) -> list:
        from .simulate import Runner

        runner = Runner(target, samples.columns)
        try:
            return [runner.check(samples.values[i].tolist()) for i in rows]
        finally:
            runner.close()

    return refusals


@dataclass(frozen=True)
class Range:
    column: str
    low: float
    high: float
    centre: float
    spread: float  # the +- amount: a normal perturbation's standard deviation


_RELATIVE = re.compile(r"^(?:\+-|±|\+/-)\s*([0-9.eE+-]+)\s*(%?)$")


def parse_vary(target: Target, text: str) -> Range:
    """``NAME=LOW:HIGH``, ``NAME=+-20%`` (relative to the declared value) or ``NAME=+-0.1``."""
    column, sep, spec = text.partition("=")
    column, spec = column.strip(), spec.strip()
    if not sep or target.resolve(column) is None:
        raise ValueError(f"--vary '{text}': write NAME=LOW:HIGH or NAME=+-20% with NAME a variable of {target.name}")
    match = _RELATIVE.match(spec)
    if match:
        centre = target.default(column)
        if centre is None:
            raise ValueError(f"--vary '{text}': {column} declares no start value to perturb around; give LOW:HIGH")
        amount = float(match.group(1))
        spread = abs(centre) * amount / 100 if match.group(2) else amount
        if match.group(2) and centre == 0:
            raise ValueError(f"--vary '{text}': {column} starts at 0, so a relative spread is 0; give +-VALUE or LOW:HIGH")
        return Range(column, centre - spread, centre + spread, centre, spread)
    low, colon, high = spec.partition(":")
    try:
        low_value, high_value = float(low), float(high)
    except ValueError:
        raise ValueError(f"--vary '{text}': write NAME=LOW:HIGH or NAME=+-20%") from None
    if not colon or not low_value <= high_value:
        raise ValueError(f"--vary '{text}': LOW <= HIGH")
    return Range(column, low_value, high_value, (low_value + high_value) / 2, (high_value - low_value) / 2)


def generate(
    target: Target,
    method: str,
    ranges: list[Range],
    count: int = 0,
    levels: int = 5,
    seed: int = 0,
    fixed: dict[str, float] | None = None,
) -> Samples:
    from scipy.stats import qmc

    fixed = fixed or {}
    if method not in METHODS:
        raise ValueError(f"unknown method '{method}'; the methods are {', '.join(METHODS)}")
    d = len(ranges)
    rng = np.random.default_rng(seed)
    low = np.array([r.low for r in ranges])
    high = np.array([r.high for r in ranges])
    if method == "grid":
        axes = [np.linspace(r.low, r.high, levels) for r in ranges]
        unit = None
        values = np.array(list(itertools.product(*axes)), dtype=float).reshape(-1, d)
    elif method == "normal":
        centre = np.array([r.centre for r in ranges])
        spread = np.array([r.spread for r in ranges])
        values = centre + spread * rng.standard_normal((count, d))
    else:
        if method == "lhs":
            unit = qmc.LatinHypercube(d, rng=rng).random(count)
        elif method == "sobol":
            unit = qmc.Sobol(d, rng=rng).random(count)
        else:
            unit = rng.random((count, d))
        values = low + unit * (high - low)
    columns = [r.column for r in ranges] + list(fixed)
    if fixed:
        values = np.hstack([values, np.tile(np.array(list(fixed.values()), dtype=float), (values.shape[0], 1))])
    return Samples(columns, values)
