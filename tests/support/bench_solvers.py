"""Accuracy per cost of the solvers inside fmi2DoStep, next to scipy's DOP853 and RK45 on the
same problems (the scenarios of ``solver_cases.py``). Run by ``cargo xtask bench``; it prints
Markdown tables and asserts nothing.

For each model and tolerance: right-hand-side evaluations, wall time and achieved error
(max over states and the 1 s communication points of |x - x_ref| / nominal) for 10 s
simulated. The FMU runs through fmpy's FMU2Slave in communication steps of 1 s (the input
changes every second), so the integrator's own step-size control sets the cost; its
evaluations are the count it logs at fmi2Terminate. scipy integrates the same equations,
written in Python, one 1 s interval at a time with rtol = tolerance and atol = tolerance *
nominal, the FMU's own absolute tolerance; its wall time is mostly the Python right-hand
side, so compare evaluations across the two and wall times within each.

The evaluations and errors are deterministic: ``tests/conformance/test_readme_figures.py``
compares them with the README's table, which ``--update-readme`` rewrites (with the wall
times, in a table of their own labelled with machine and date).

    FMU_DIR=target/fmu python tests/support/bench_solvers.py [--update-readme]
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

import readme_figures
from solver_cases import ADAPTIVE, CASES, INPUT_INTERVAL, Instance, reference, scaled_error

TOLERANCES = (1e-4, 1e-6, 1e-8, 1e-10)
REPEATS = 3


def fmu_figures(case, fmu: Path, unzipped: Path, solver: int, tolerance: float, nominal, expected, repeats=REPEATS):
    walls, evaluations = [], None
    for _ in range(repeats):
        instance = Instance(fmu, unzipped, "bench")
        instance.initialize(case, tolerance, solver)
        start = time.perf_counter()
        states = instance.run(case, h=INPUT_INTERVAL, sample_every=INPUT_INTERVAL)
        walls.append(time.perf_counter() - start)
        evaluations = instance.terminate()
        instance.close()
    return evaluations, min(walls), scaled_error(case, states, expected, nominal)


def scipy_figures(case, method: str, tolerance: float, nominal, expected, repeats=REPEATS):
    walls = []
    for _ in range(repeats):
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


def measure(fmu_dir: Path, repeats: int = REPEATS) -> list[tuple]:
    """(model, tolerance, solver, RHS evaluations, wall time [s], max error / nominal) per row."""
    from fmpy import read_model_description

    rows = []
    with tempfile.TemporaryDirectory() as scratch:
        for name, case in CASES.items():
            fmu = fmu_dir / f"{name}.fmu"
            if not fmu.is_file():
                raise FileNotFoundError(f"{fmu} not found: run `cargo xtask package-fmus` first")
            unzipped = Path(scratch) / name
            with zipfile.ZipFile(fmu) as archive:
                archive.extractall(unzipped)
            variables = {v.name: v for v in read_model_description(str(fmu)).modelVariables}
            nominal = np.array([float(variables[n].nominal or 1.0) for n in case.states])
            expected = reference(name, 1e-13)[:: round(INPUT_INTERVAL / 0.1)]
            for tolerance in TOLERANCES:
                for solver, value in ADAPTIVE.items():
                    figures = fmu_figures(case, fmu, unzipped, value, tolerance, nominal, expected, repeats)
                    rows.append((name, tolerance, f"FMU {solver}", *figures))
                for method in ("DOP853", "RK45"):
                    figures = scipy_figures(case, method, tolerance, nominal, expected, repeats)
                    rows.append((name, tolerance, f"scipy {method}", *figures))
    return rows


def accuracy_table(rows) -> str:
    """The deterministic figures: evaluations and errors (the README's figures:accuracy)."""
    lines = ["| model | tolerance | solver | RHS evaluations | max error / nominal |", "|---|---|---|---:|---:|"]
    lines += [f"| {m} | {tol:g} | {label} | {ev} | {err:.1e} |" for m, tol, label, ev, _wall, err in rows]
    return "\n".join(lines) + "\n"


def error_ratios(rows) -> str:
    """How far the global error lands from the tolerance, per FMU solver (figures:accuracy-ratios)."""
    parts = []
    for label in dict.fromkeys(r[2] for r in rows if r[2].startswith("FMU ")):
        ratios = [err / tol for _m, tol, lab, _ev, _wall, err in rows if lab == label]
        low, high = (f"{float(f'{r:.2g}'):g}" for r in (min(ratios), max(ratios)))
        parts.append(f"{low} to {high} times `rtol` with `{label.removeprefix('FMU ')}`")
    return "over the 10 s scenarios below the global error came out " + " and ".join(parts) + ".\n"


def wall_time_table(rows) -> str:
    """Wall time per 10 s run, best of the repeats (the README's figures:accuracy-wall-times)."""
    models = list(dict.fromkeys(r[0] for r in rows))
    solvers = list(dict.fromkeys(r[2] for r in rows))
    walls = {(m, tol, label): wall for m, tol, label, _ev, wall, _err in rows}
    lines = [
        "| model | tolerance | " + " | ".join(f"{s} [ms]" for s in solvers) + " |",
        "|---|---|" + "---:|" * len(solvers),
    ]
    for m in models:
        for tol in TOLERANCES:
            lines.append(f"| {m} | {tol:g} | " + " | ".join(f"{1e3 * walls[(m, tol, s)]:.2f}" for s in solvers) + " |")
    return "\n".join(lines) + "\n\n" + readme_figures.measured_label() + "\n"


def main(argv: list[str]) -> int:
    fmu_dir = Path(os.environ.get("FMU_DIR", Path(__file__).resolve().parents[2] / "target" / "fmu"))
    try:
        rows = measure(fmu_dir)
    except FileNotFoundError as missing:
        print(missing, file=sys.stderr)
        return 1
    accuracy, ratios, walls = accuracy_table(rows), error_ratios(rows), wall_time_table(rows)
    print(accuracy)
    print(ratios)
    print(walls)
    if "--update-readme" in argv:
        readme_figures.write("accuracy", accuracy)
        readme_figures.write("accuracy-ratios", ratios)
        readme_figures.write("accuracy-wall-times", walls)
        print(f"wrote the sections figures:accuracy, figures:accuracy-ratios and figures:accuracy-wall-times of {readme_figures.README}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
