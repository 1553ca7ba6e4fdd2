"""Accuracy per cost of the solvers inside fmi2DoStep, next to scipy's DOP853 and RK45 on the
same problems (the scenarios of ``solver_cases.py``). Run by ``cargo xtask bench``; it prints
a Markdown table and asserts nothing.

For each model and tolerance: right-hand-side evaluations, wall time and achieved error
(max over states and the 1 s communication points of |x - x_ref| / nominal) for 10 s
simulated. The FMU runs through fmpy's FMU2Slave in communication steps of 1 s (the input
changes every second), so the integrator's own step-size control sets the cost; its
evaluations are the count it logs at fmi2Terminate. scipy integrates the same equations,
written in Python, one 1 s interval at a time with rtol = tolerance and atol = tolerance *
nominal, the FMU's own absolute tolerance; its wall time is mostly the Python right-hand
side, so compare evaluations across the two and wall times within each.

    FMU_DIR=target/fmu python tests/bench_solvers.py
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
import zipfile
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from solver_cases import ADAPTIVE, CASES, INPUT_INTERVAL, Instance, reference, scaled_error

TOLERANCES = (1e-4, 1e-6, 1e-8, 1e-10)
REPEATS = 3


def fmu_figures(case, fmu: Path, unzipped: Path, solver: int, tolerance: float, nominal, expected):
    walls, evaluations = [], None
    for _ in range(REPEATS):
        instance = Instance(fmu, unzipped, "bench")
        instance.initialize(case, tolerance, solver)
        start = time.perf_counter()
        states = instance.run(case, h=INPUT_INTERVAL, sample_every=INPUT_INTERVAL)
        walls.append(time.perf_counter() - start)
        evaluations = instance.terminate()
        instance.close()
    return evaluations, min(walls), scaled_error(case, states, expected, nominal)


def scipy_figures(case, method: str, tolerance: float, nominal, expected):
    walls = []
    for _ in range(REPEATS):
        x = np.array(case.x0, dtype=float)
        rows, evaluations = [x], 0
        start = time.perf_counter()
        for k, u in enumerate(case.schedule):
            u = np.asarray(u)
            solution = solve_ivp(
                lambda t, y: case.rhs(y, u),
                (k * INPUT_INTERVAL, (k + 1) * INPUT_INTERVAL),
                x,
                method=method,
                rtol=tolerance,
                atol=tolerance * nominal,
            )
            x = solution.y[:, -1]
            rows.append(x)
            evaluations += solution.nfev
        walls.append(time.perf_counter() - start)
    return evaluations, min(walls), scaled_error(case, np.array(rows), expected, nominal)


def main() -> int:
    fmu_dir = Path(os.environ.get("FMU_DIR", Path(__file__).resolve().parents[2] / "target" / "fmu"))
    print("| model | tolerance | solver | RHS evaluations | wall time [ms] | max error / nominal |")
    print("|---|---|---|---:|---:|---:|")
    with tempfile.TemporaryDirectory() as scratch:
        for name, case in CASES.items():
            fmu = fmu_dir / f"{name}.fmu"
            if not fmu.is_file():
                print(f"{fmu} not found: run `cargo xtask package-fmus` first", file=sys.stderr)
                return 1
            unzipped = Path(scratch) / name
            with zipfile.ZipFile(fmu) as archive:
                archive.extractall(unzipped)
            from fmpy import read_model_description

            variables = {v.name: v for v in read_model_description(str(fmu)).modelVariables}
            nominal = np.array([float(variables[n].nominal or 1.0) for n in case.states])
            expected = reference(name, 1e-13)[:: round(INPUT_INTERVAL / 0.1)]
            for tolerance in TOLERANCES:
                rows = [
                    (f"FMU {solver}", fmu_figures(case, fmu, unzipped, value, tolerance, nominal, expected))
                    for solver, value in ADAPTIVE.items()
                ] + [
                    (f"scipy {method}", scipy_figures(case, method, tolerance, nominal, expected))
                    for method in ("DOP853", "RK45")
                ]
                for label, (evaluations, wall, error) in rows:
                    print(f"| {name} | {tolerance:g} | {label} | {evaluations} | {1e3 * wall:.2f} | {error:.1e} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
