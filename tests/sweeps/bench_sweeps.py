"""Sweep throughput of ``python/fmu_sweep``, run by ``cargo xtask bench``; asserts nothing.

For each case the same samples are swept serially in this process and on a LocalCluster of
two worker processes (started before the clock runs), side by side in one run. Printed:
runs per second each way and their ratio, then one run's time split into the integration
work (the time inside fmi2DoStep, which includes the FMU's own bookkeeping), the host side of
the run (reset, set-up, the master's exchange and recording, in Python over ctypes), and
what the distribution adds per run (scheduling, transfer, idle workers: two workers' wall
time less the runs' own time, per run). A last line gives the fixed cost of a sweep, measured
as one of 2 samples: the checks before any run, extracting and instantiating the FMUs, the
worker plugin, Parquet.
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

import fmu_sweep
from fmu_sweep import Plan, parse_metric, run_sweep

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests" / "support"))
import readme_figures  # noqa: E402
FMU_DIR = Path(os.environ.get("FMU_DIR", ROOT / "target" / "fmu"))
SSP_DIR = Path(os.environ.get("SSP_DIR", ROOT / "target" / "ssp"))


def cases():
    loop = fmu_sweep.load(ssp=SSP_DIR / "QuadrotorClosedLoop.ssp")
    yield ("QuadrotorClosedLoop (Jacobi, 2 FMUs)", loop,
           fmu_sweep.generate(loop, "lhs", [fmu_sweep.parse_vary(loop, v) for v in (
               "quadrotor.m=+-20%", "quadrotor.beta=-1:1", "quadrotor.gamma=-1:1")], 160, seed=1),
           Plan(5.0, 0.005, [parse_metric("max_abs(quadrotor.z)"), parse_metric("final(quadrotor.x)")]))
    pendulum = fmu_sweep.load(fmu=FMU_DIR / "DoubleInvertedPendulum.fmu")
    yield ("DoubleInvertedPendulum (one FMU)", pendulum,
           fmu_sweep.generate(pendulum, "lhs", [fmu_sweep.parse_vary(pendulum, v) for v in (
               "q2=-0.5:0.5", "m1=+-20%")], 400, seed=1),
           Plan(10.0, 0.01, [parse_metric("max_abs(q2)")]))


def main() -> None:
    from distributed import Client, LocalCluster

    lines = []
    say = lines.append  # every line goes to stdout and, with --update-readme, to the README
    say("| case | runs | communication steps per run | serial [runs/s] | 2 workers [runs/s] | ratio | "
          "one run [ms] | in fmi2DoStep [ms] | host side [ms] | distribution per run [ms] |")
    say("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                      silence_logs=50) as cluster, Client(cluster) as client, tempfile.TemporaryDirectory() as tmp:
        for name, target, samples, plan in cases():
            serial_out, dask_out = Path(tmp) / "serial.parquet", Path(tmp) / "dask.parquet"
            begin = time.perf_counter()
            run_sweep(target, samples, plan, serial_out, serial=True, progress=False)
            serial = time.perf_counter() - begin
            begin = time.perf_counter()
            run_sweep(target, samples, plan, dask_out, client=client, progress=False)
            distributed = time.perf_counter() - begin
            runs = pq.read_table(serial_out).to_pydict()
            wall, do_step = np.mean(runs["wall_time_s"]), np.mean(runs["do_step_s"])
            spread = pq.read_table(dask_out).to_pydict()
            extra = (2 * distributed - np.sum(spread["wall_time_s"])) / len(samples)
            n = len(samples)
            say(f"| {name} | {n} | {plan.steps} | {n / serial:.1f} | {n / distributed:.1f} | "
                  f"{serial / distributed:.2f} | {1e3 * wall:.2f} | {1e3 * do_step:.2f} | {1e3 * (wall - do_step):.2f} | "
                  f"{1e3 * extra:.2f} |")
        fixed = {}
        for way in ("serial", "dask"):
            small = fmu_sweep.generate(target, "lhs", [fmu_sweep.parse_vary(target, "q2=-0.5:0.5")], 2, seed=1)
            short = Plan(plan.step, plan.step, plan.metrics)
            begin = time.perf_counter()
            run_sweep(target, small, short, Path(tmp) / "fixed.parquet", serial=way == "serial",
                      client=None if way == "serial" else client, progress=False)
            fixed[way] = time.perf_counter() - begin
    say("")
    say(f"Fixed cost of a sweep (2 runs of one step, DoubleInvertedPendulum): {fixed['serial']:.2f} s serially, "
          f"{fixed['dask']:.2f} s on the running cluster.")
    say("")
    say(f"2 workers on {os.cpu_count()} cores; load average at the end {os.getloadavg()[0]:.1f}. "
          + readme_figures.measured_label())
    text = "\n".join(lines) + "\n"
    sys.stdout.write(text)
    if "--update-readme" in sys.argv[1:]:
        readme_figures.write("sweep-throughput", text)


if __name__ == "__main__":
    main()
