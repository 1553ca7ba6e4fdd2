"""Sweep throughput of ``python/fmu_sweep``, run by ``cargo xtask bench``; asserts nothing.

For each case the same samples are swept serially in this process and on a LocalCluster of
two worker processes (started before the clock runs), side by side in one run: the two ways
alternate over ROUNDS rounds, and a figure is the median over the rounds (a shared machine's
load moves between rounds; the ratio of neighbours moves less). Printed: runs per second
each way and their ratio (the median of the per-round ratios), then one run's time split
into the integration work (the time inside fmi2DoStep, which includes the FMU's own bookkeeping), the host side of
the run (reset, set-up, the master's exchange and recording, in Python over ctypes), and
what the distribution adds per run (scheduling, transfer, idle workers: two workers' wall
time less the runs' own time, per run). CPU time per run, serially and in the workers and
this process (client and scheduler) on the cluster, gives the ratio two otherwise idle
cores allow, a figure the load moves less than wall time; the workers' part in dask's own
event loops (messages, heartbeats) is printed apart. A last line gives the fixed cost of a sweep, measured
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
from fmu_sweep.sweep import local_cluster

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests" / "support"))
import readme_figures  # noqa: E402
ROUNDS = 5
FMU_DIR = Path(os.environ.get("FMU_DIR", ROOT / "target" / "fmu"))
SSP_DIR = Path(os.environ.get("SSP_DIR", ROOT / "target" / "ssp"))


def cases():
    """Sweeps of about 8 s serially on the 2-core VM, 600 and 2000 runs (the issue's own
    example is 2000 runs): a sweep's fixed cost, printed on its own line, then weighs in the
    ratio about what it weighs in a real sweep (with 240 and 800 runs, sweeps of 1.8 s on two
    workers, 0.05 s of it was 3 %)."""
    loop = fmu_sweep.load(ssp=SSP_DIR / "QuadrotorClosedLoop.ssp")
    yield ("QuadrotorClosedLoop (Jacobi, 2 FMUs)", loop,
           fmu_sweep.generate(loop, "lhs", [fmu_sweep.parse_vary(loop, v) for v in (
               "quadrotor.m=+-20%", "quadrotor.beta=-1:1", "quadrotor.gamma=-1:1")], 600, seed=1),
           Plan(5.0, 0.005, [parse_metric("max_abs(quadrotor.z)"), parse_metric("final(quadrotor.x)")]))
    pendulum = fmu_sweep.load(fmu=FMU_DIR / "DoubleInvertedPendulum.fmu")
    yield ("DoubleInvertedPendulum (one FMU)", pendulum,
           fmu_sweep.generate(pendulum, "lhs", [fmu_sweep.parse_vary(pendulum, v) for v in (
               "q2=-0.5:0.5", "m1=+-20%")], 2000, seed=1),
           Plan(10.0, 0.01, [parse_metric("max_abs(q2)")]))


def main() -> None:
    from distributed import Client

    lines = []
    say = lines.append  # every line goes to stdout and, with --update-readme, to the README
    say("| case | runs | communication steps per run | serial [runs/s] | 2 workers [runs/s] | ratio | "
          "one run [ms] | in fmi2DoStep [ms] | host side [ms] | distribution per run [ms] |")
    say("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    notes = []  # CPU time, which the load moves less than wall time
    # the LocalCluster `--workers 2` starts
    with local_cluster(2) as cluster, Client(cluster) as client, tempfile.TemporaryDirectory() as tmp:
        for name, target, samples, plan in cases():
            serial_out, dask_out = Path(tmp) / "serial.parquet", Path(tmp) / "dask.parquet"
            serial, distributed, extra, cpu = [], [], [], []
            for _ in range(ROUNDS):
                begin, begin_cpu = time.perf_counter(), time.process_time()
                run_sweep(target, samples, plan, serial_out, serial=True, progress=False)
                serial.append(time.perf_counter() - begin)
                serial_cpu = time.process_time() - begin_cpu
                # client.run calls a function in the worker's event loop thread: thread_time
                # there is the CPU of dask's own work in the worker (messages, heartbeats)
                workers_before, loops_before = (sum(client.run(f).values()) for f in (time.process_time, time.thread_time))
                begin, begin_cpu = time.perf_counter(), time.process_time()
                run_sweep(target, samples, plan, dask_out, client=client, progress=False)
                distributed.append(time.perf_counter() - begin)
                here_cpu = time.process_time() - begin_cpu
                workers_cpu = sum(client.run(time.process_time).values()) - workers_before
                loops_cpu = sum(client.run(time.thread_time).values()) - loops_before
                cpu.append((serial_cpu, workers_cpu, here_cpu, loops_cpu))
                spread = pq.read_table(dask_out).to_pydict()
                extra.append((2 * distributed[-1] - np.sum(spread["wall_time_s"])) / len(samples))
            runs = pq.read_table(serial_out).to_pydict()
            wall, do_step = np.mean(runs["wall_time_s"]), np.mean(runs["do_step_s"])
            n = len(samples)
            ratio = np.median(np.array(serial) / np.array(distributed))
            say(f"| {name} | {n} | {plan.steps} | {n / np.median(serial):.1f} | {n / np.median(distributed):.1f} | "
                  f"{ratio:.2f} | {1e3 * wall:.2f} | {1e3 * do_step:.2f} | {1e3 * (wall - do_step):.2f} | "
                  f"{1e3 * np.median(extra):.2f} |")
            serial_cpu, workers_cpu, here_cpu, loops_cpu = (1e3 * np.median(column) / n for column in zip(*cpu))
            notes.append(f"{name}: CPU time per run {serial_cpu:.2f} ms serially; on the cluster {workers_cpu:.2f} ms "
                         f"in the workers (of which {loops_cpu:.2f} ms in their dask event loops) and {here_cpu:.2f} ms "
                         f"in this process (client and scheduler), so two "
                         f"otherwise idle cores allow a ratio of about "
                         f"{2 * serial_cpu / (workers_cpu + here_cpu):.2f}.")
        fixed = {}
        for way in ("serial", "dask"):
            small = fmu_sweep.generate(target, "lhs", [fmu_sweep.parse_vary(target, "q2=-0.5:0.5")], 2, seed=1)
            short = Plan(plan.step, plan.step, plan.metrics)
            begin = time.perf_counter()
            run_sweep(target, small, short, Path(tmp) / "fixed.parquet", serial=way == "serial",
                      client=None if way == "serial" else client, progress=False)
            fixed[way] = time.perf_counter() - begin
    say("")
    for line in notes:
        say(line)
        say("")
    say(f"Fixed cost of a sweep (2 runs of one step, DoubleInvertedPendulum): {fixed['serial']:.2f} s serially, "
          f"{fixed['dask']:.2f} s on the running cluster.")
    say("")
    say(f"Medians of {ROUNDS} rounds, serial and 2 workers alternating; 2 workers on {os.cpu_count()} cores; load average at the end {os.getloadavg()[0]:.1f}. "
          + readme_figures.measured_label())
    text = "\n".join(lines) + "\n"
    sys.stdout.write(text)
    if "--update-readme" in sys.argv[1:]:
        readme_figures.write("sweep-throughput", text)


if __name__ == "__main__":
    main()
