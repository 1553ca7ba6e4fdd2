"""Summary metrics of one run, named on the command line as ``function(variable, numbers...)``:

- ``final(v)``, ``max(v)``, ``min(v)``, ``max_abs(v)``, ``mean(v)``, ``rms(v)``: over the
  communication points t = 0, h, ..., T (mean and rms weight each point alike);
- ``settling_time(v, ref, tol)``: the first communication point from which on |v - ref| <= tol
  holds to the end of the run (0 if it always holds; NaN if it does not hold at the end);
  ``settling_time(v, tol)``: the same about the run's final value of v (the textbook band
  around the value a response settles to).

A metric's column in the results is its text as given. Nothing is evaluated as Python.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

_CALL = re.compile(r"^\s*([a-z_]+)\s*\(\s*([^,()\s]+)\s*((?:,\s*[^,()]+\s*)*)\)\s*$")
_ONE_VARIABLE = {"final", "max", "min", "max_abs", "mean", "rms"}
FUNCTIONS = sorted(_ONE_VARIABLE | {"settling_time"})


@dataclass(frozen=True)
class Metric:
    text: str
    function: str
    variable: str
    numbers: tuple[float, ...] = ()

    def evaluate(self, times: np.ndarray, values: np.ndarray) -> float:
        if self.function == "final":
            return float(values[-1])
        if self.function == "max":
            return float(values.max())
        if self.function == "min":
            return float(values.min())
        if self.function == "max_abs":
            return float(np.abs(values).max())
        if self.function == "mean":
            return float(values.mean())
        if self.function == "rms":
            return float(np.sqrt(np.mean(values * values)))
        reference, tolerance = self.numbers if len(self.numbers) == 2 else (values[-1], self.numbers[0])
        outside = np.flatnonzero(~(np.abs(values - reference) <= tolerance))
        if outside.size == 0:
            return 0.0
        last = outside[-1]
        return math.nan if last == values.size - 1 else float(times[last + 1])


def parse(text: str) -> Metric:
    match = _CALL.match(text)
    if not match:
        raise ValueError(f"metric '{text}': write function(variable[, number...]), e.g. max_abs(q2)")
    function, variable, rest = match.group(1), match.group(2), match.group(3)
    if function not in FUNCTIONS:
        raise ValueError(f"metric '{text}': unknown function '{function}'; the functions are {', '.join(FUNCTIONS)}")
    try:
        numbers = tuple(float(n) for n in rest.split(",")[1:])
    except ValueError:
        raise ValueError(f"metric '{text}': the arguments after the variable are numbers") from None
    wanted = (0,) if function in _ONE_VARIABLE else (1, 2)
    if len(numbers) not in wanted:
        usage = f"{function}(variable)" if wanted == (0,) else "settling_time(variable, [reference,] tolerance)"
        raise ValueError(f"metric '{text}': write {usage}")
    if function == "settling_time" and not (numbers[-1] >= 0 and all(map(math.isfinite, numbers))):
        raise ValueError(f"metric '{text}': the reference is finite and the tolerance finite and >= 0")
    return Metric(text.strip(), function, variable, numbers)
