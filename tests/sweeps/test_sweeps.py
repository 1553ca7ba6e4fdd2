"""The sweep runner ``python/fmu_sweep`` on the packaged FMUs and closed loops.

A LocalCluster of two worker processes against the same samples run serially in this
process (bitwise), a worker killed in the middle of a sweep, a sample that kills every
worker it runs on (in its run, or already in its check), a cluster left without workers,
samples refused before any run (row and rule), a plant that discards a step, ``--resume``,
and the closed loop's master against the ``jacobi`` master that the system tests hold to
libcosim and Ecos. Stop times are short: the point is the machinery.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
from distributed import WorkerPlugin

import fmu_sweep
from fmu_sweep import Plan, SampleError, Samples, parse_metric, run_sweep
from fmu_sweep.sweep import TIMING_COLUMNS, _chunks, local_cluster

import system_hosts
from conftest import REPO_ROOT, locate_fmu

PLAN = Plan(stop_time=1.0, step=0.005, metrics=[parse_metric(m) for m in (
    "max_abs(pendulum.q2)", "final(pendulum.q1)", "settling_time(pendulum.q2, 0, 0.01)")])


def ssp(system: str) -> Path:
    env = os.environ.get("SSP_DIR")
    path = (Path(env) if env else REPO_ROOT / "target" / "ssp") / f"{system}.ssp"
    if not path.is_file():
        pytest.fail(f"{path} not found: write the system files with `cargo xtask package-systems`", pytrace=False)
    return path


@pytest.fixture(scope="module")
def pendulum_loop():
    return fmu_sweep.load(ssp=ssp("PendulumClosedLoop"))


def pendulum_samples(target, count: int, discard_at=()) -> Samples:
    """Initial rod angles and cart masses from a Latin hypercube; rows in ``discard_at`` ask
    for rk4 at a step that needs more than the 100 000 internal steps fmi2DoStep allows."""
    ranges = [fmu_sweep.parse_vary(target, v) for v in ("pendulum.q2=-0.3:0.3", "pendulum.q3=-0.3:0.3", "pendulum.m1=+-20%")]
    samples = fmu_sweep.generate(target, "lhs", ranges, count, seed=20261215,
                                 fixed={"pendulum.solver": 2, "pendulum.fixed_step": 0.001})
    for i in discard_at:
        samples.values[i, -2:] = (3, 1e-8)
    return samples


@pytest.fixture(scope="module")
def cluster():
    """Two worker processes, the LocalCluster a sweep starts by itself. A task is given up
    (KilledWorker) after its second dead worker, so that the crash test does not wait for
    dask's default of four."""
    import dask

    with dask.config.set({"distributed.scheduler.allowed-failures": 1}), local_cluster(2) as cluster:
        yield cluster


def table(path: Path) -> dict[str, list]:
    return pq.read_table(path).to_pydict()


def assert_bitwise_equal(a: Path, b: Path):
    ta, tb = pq.read_table(a), pq.read_table(b)
    assert ta.schema.names == tb.schema.names
    for name in ta.schema.names:
        if name in TIMING_COLUMNS:
            continue
        x, y = ta.column(name).to_pylist(), tb.column(name).to_pylist()
        if isinstance(x[0], float):
            assert np.array(x).tobytes() == np.array(y).tobytes(), name
        else:
            assert x == y, name


def test_a_local_cluster_with_two_workers_gives_bitwise_the_serial_results(pendulum_loop, cluster, tmp_path):
    from distributed import Client

    samples = pendulum_samples(pendulum_loop, 16, discard_at=[5])
    serial = run_sweep(pendulum_loop, samples, PLAN, tmp_path / "serial.parquet", serial=True, progress=False)
    # Through the scheduler's address, as on a real cluster (the package is uploaded to it);
    # chunks of 2, so that each worker's instances see another order of samples than serially.
    with Client(cluster.scheduler_address) as client:
        workers = set(client.run(os.getpid).values())
    distributed = run_sweep(pendulum_loop, samples, PLAN, tmp_path / "dask.parquet",
                            scheduler=cluster.scheduler_address, chunk_size=2, progress=False)
    assert serial.counts == distributed.counts == {"ok": 15, "discard": 1}
    assert_bitwise_equal(tmp_path / "serial.parquet", tmp_path / "dask.parquet")
    ran_on = {int(w.rsplit(":", 1)[1]) for w in table(tmp_path / "dask.parquet")["worker"]}
    assert ran_on == workers, "both worker processes ran samples"


@pytest.mark.parametrize("samples", [1, 10, 240, 800, 2000, 100_000])
def test_default_chunks_take_every_sample_once_in_few_tasks_that_shrink(samples):
    chunks = _chunks(list(range(samples)), 2, None)
    assert [i for chunk in chunks for i in chunk] == list(range(samples))
    sizes = [len(chunk) for chunk in chunks]
    assert sizes == sorted(sizes, reverse=True) and max(sizes) <= 200
    # about 16 tasks for two workers until the 200-sample cap; the last ones are short
    assert len(chunks) <= max(16, math.ceil(samples / 200) + 16)
    assert sizes[-1] <= max(1, math.ceil(samples / 128))
    assert _chunks(list(range(samples)), 2, 7) == [list(range(k, min(k + 7, samples))) for k in range(0, samples, 7)]


def test_a_worker_killed_in_the_middle_of_a_sweep_loses_no_sample(pendulum_loop, cluster, tmp_path):
    from distributed import Client

    samples = pendulum_samples(pendulum_loop, 40, discard_at=[7, 30])
    run_sweep(pendulum_loop, samples, PLAN, tmp_path / "serial.parquet", serial=True, progress=False)
    client = Client(cluster)
    killed = []

    def kill_the_other_worker(row):
        # The first result comes from one worker while the other is busy with its own task:
        # that task dies with it.
        if not killed:
            victim = next(pid for pid in client.run(os.getpid).values() if not row["worker"].endswith(f":{pid}"))
            os.kill(victim, signal.SIGKILL)
            killed.append(victim)

    try:
        report = run_sweep(pendulum_loop, samples, PLAN, tmp_path / "dask.parquet", client=client,
                           chunk_size=1, progress=False, on_result=kill_the_other_worker)
        # The killed process is no worker any more (its nanny starts a new one, which may take
        # a while on a loaded machine: nothing here waits for it).
        assert killed and killed[0] not in client.run(os.getpid).values(), "the worker died"
    finally:
        client.close()
    rows = table(tmp_path / "dask.parquet")
    assert rows["sample"] == list(range(40)), "every sample exactly once, in order"
    assert report.counts == {"ok": 38, "discard": 2}
    assert [rows["status"][i] for i in (7, 30)] == ["discard", "discard"]
    assert_bitwise_equal(tmp_path / "serial.parquet", tmp_path / "dask.parquet")


class Poison(WorkerPlugin):
    """In each worker process it wraps the sweep's tasks named (``check_chunk``,
    ``run_chunk``) so that a task holding sample 3 kills the process, as a model that crashes
    there would, but only once the worker's nanny has finished starting it (a worker that
    dies while its nanny starts it takes another way through dask's nanny, not this test's
    subject). A worker sets its plugins up before it takes any task. Eight workers die in a
    test: with dask's lost-worker-timeout (15 s) the LocalCluster would close the nanny of a
    worker that is between restarts when the 15 s end, which ``local_cluster`` turns off."""

    name = "poison-sample-3"

    def __init__(self, tasks: tuple[str, ...]):
        self.tasks = tasks

    def setup(self, worker):
        from fmu_sweep import sweep

        self.originals = {name: getattr(sweep, name) for name in self.tasks}
        for name, task in self.originals.items():
            setattr(sweep, name, functools.partial(poisoned, task))

    def teardown(self, worker):
        from fmu_sweep import sweep

        for name, task in self.originals.items():
            setattr(sweep, name, task)


def poisoned(task, plugin_name, numbers, values):
    if 3 in numbers:
        from distributed import get_client, get_worker

        me = get_worker().address
        while not get_client().run(lambda dask_worker: dask_worker.worker_address == me, workers=[me], nanny=True)[me]:
            time.sleep(0.05)
        os._exit(1)
    return task(plugin_name, numbers, values)


@pytest.mark.parametrize("crashes_in", [("run_chunk",), ("check_chunk", "run_chunk")], ids=["run", "check and run"])
def test_a_sample_that_kills_every_worker_it_runs_on_is_recorded_as_crashed(pendulum_loop, cluster, crashes_in, tmp_path):
    """A model that crashes in its run, or already in the check before the runs (then its
    run crashes too): the sample is ``crashed``, not refused, and the rest complete."""
    from distributed import Client

    samples = pendulum_samples(pendulum_loop, 8)
    with Client(cluster) as client:
        client.register_plugin(Poison(crashes_in), name=Poison.name)
        try:
            report = run_sweep(pendulum_loop, samples, PLAN, tmp_path / "out.parquet", client=client,
                               chunk_size=2, progress=False)
        finally:
            client.unregister_worker_plugin(Poison.name)
    rows = table(tmp_path / "out.parquet")
    assert rows["sample"] == list(range(8))
    assert report.counts == {"ok": 7, "crashed": 1}
    assert rows["status"][3] == "crashed" and "died" in rows["message"][3]
    # Sample 2 shared a task with sample 3 (in both phases: the checks are four per task
    # here); it ran on its own after the split.
    assert rows["status"][2] == "ok" and math.isfinite(rows["max_abs(pendulum.q2)"][2])


@pytest.mark.parametrize("noticed_by", ["the sweep", "the scheduler"])
def test_a_cluster_left_without_workers_ends_the_sweep_and_keeps_every_finished_row(
        pendulum_loop, cluster, noticed_by, tmp_path):
    """A cluster can lose its last worker for good (its nannies closed, its workers left),
    where dask waits forever. Here the one nanny of a cluster is closed after the third row.
    The sweep ends, within a bound, with SweepStopped naming the samples done, their rows
    flushed; noticed by the sweep itself (no worker for ``no_workers_timeout``) or by a
    scheduler whose owner set dask's ``no-workers-timeout`` (its tasks fail with
    NoWorkerError, which must not become rows). ``resume`` on a cluster with workers then
    runs the rest: the serial results, bitwise."""
    import dask
    from distributed import Client

    samples = pendulum_samples(pendulum_loop, 24, discard_at=[20])
    run_sweep(pendulum_loop, samples, PLAN, tmp_path / "serial.parquet", serial=True, progress=False)
    scheduler_timeout = {"distributed.scheduler.no-workers-timeout": "1s"} if noticed_by == "the scheduler" else {}
    out, seen, ended = tmp_path / "dask.parquet", [], []

    def lose_the_worker(row):
        seen.append(row["sample"])
        if len(seen) == 3:
            (nanny,) = lonely.workers.values()
            lonely.sync(nanny.close)

    def sweep():
        try:
            run_sweep(pendulum_loop, samples, PLAN, out, client=client, chunk_size=1, progress=False,
                      on_result=lose_the_worker, no_workers_timeout=2 if noticed_by == "the sweep" else 600)
        except fmu_sweep.SweepStopped as stopped:
            ended.append(stopped)
        else:
            ended.append(None)

    with dask.config.set(scheduler_timeout), local_cluster(1) as lonely, Client(lonely) as client:
        running = threading.Thread(target=sweep, daemon=True)
        running.start()
        running.join(timeout=60)  # 2 s without workers, checked every 0.5 s: ends in a few s
        hung = running.is_alive()
    running.join(timeout=60)  # a sweep still waiting: its tasks were cancelled with the cluster
    assert not hung, "the sweep still waited 60 s after its cluster lost its last worker"
    (stopped,) = ended
    assert stopped is not None, "the sweep ended with every sample as a row, not stopped"
    done = stopped.done
    assert done == sorted(seen) and 3 <= len(done) < 24
    text = str(stopped)
    assert ("no dask worker for 2 s" if noticed_by == "the sweep" else "scheduler gave up waiting for a worker") in text
    assert f"{len(done)} of 24 samples done" in text and "--resume" in text
    kept = pq.read_table(out.with_name(out.name + ".partial")).to_pydict()
    assert sorted(kept["sample"]) == done, "every finished row is flushed, and only those"
    with Client(cluster) as client:
        report = run_sweep(pendulum_loop, samples, PLAN, out, client=client, resume=True, progress=False)
    assert (report.skipped, report.ran) == (len(done), 24 - len(done))
    assert_bitwise_equal(tmp_path / "serial.parquet", out)


def refusals(target, columns, rows) -> list[str]:
    samples = Samples(columns, np.array(rows, dtype=float), "samples.csv")
    with pytest.raises(SampleError) as refused:
        run_sweep(target, samples, Plan(1.0, 0.01, []), Path("/nonexistent/never-written.parquet"), serial=True)
    return refused.value.problems


def test_bad_samples_are_refused_before_any_run_with_their_row_and_rule():
    quadrotor = fmu_sweep.load(fmu=locate_fmu("Quadrotor"))
    problems = refusals(quadrotor, ["m", "Ixx", "Izz"], [
        [0.5, 0.00365, 0.00703],
        [-0.5, 0.00365, 0.00703],     # a negative mass: refused by fmi2SetReal
        [0.5, math.nan, 0.00703],     # NaN
        [0.5, 0.00365, 0.02],         # Izz > Ixx + Iyy: refused when initialization ends
    ])
    assert len(problems) == 3, problems
    assert problems[0].startswith("samples.csv line 3 (sample 1), column 'm' = -0.5") and "must be > 0" in problems[0]
    assert problems[1].startswith("samples.csv line 4 (sample 2), column 'Ixx' = nan") and "finite" in problems[1]
    assert problems[2].startswith("samples.csv line 5 (sample 3), the row's values together")
    assert "fmi2ExitInitializationMode" in problems[2] and "triangle" in problems[2]

    (unknown,) = refusals(quadrotor, ["m", "mass"], [[0.5, 1.0]])
    assert unknown.startswith("samples.csv line 1 (header), column 'mass': no variable of that name in Quadrotor")
    (calculated,) = refusals(quadrotor, ["R11"], [[1.0]])
    assert "column 'R11'" in calculated and "section 2.2.7" in calculated
    (enumeration,) = refusals(quadrotor, ["solver"], [[7]])
    assert "sample 0), column 'solver' = 7.0: not an item of the enumeration (items 1, 2, 3, 4)" in enumeration


def test_the_command_line_refuses_bad_samples_with_exit_code_2_and_writes_nothing(tmp_path):
    csv = tmp_path / "samples.csv"
    csv.write_text("m1,l2\n1.0,0.6\n1.0,-0.6\n")
    out = tmp_path / "results.parquet"
    run = subprocess.run([sys.executable, "-m", "fmu_sweep", "run", "--fmu", str(locate_fmu("DoubleInvertedPendulum")),
                          "--samples", str(csv), "--stop-time", "1", "--step", "0.01", "--out", str(out), "--serial"],
                         capture_output=True, text=True)
    assert run.returncode == 2, run.stderr
    assert f"{csv} line 3 (sample 1), column 'l2' = -0.6: refused by the FMU" in run.stderr
    assert not out.exists()


def test_a_plant_that_discards_a_step_is_recorded_as_failed_and_the_rest_complete(tmp_path):
    """On the FMU alone; the ok runs agree with fmpy's own simulate_fmu of the same values."""
    from fmpy import simulate_fmu

    fmu = locate_fmu("DoubleInvertedPendulum")
    target = fmu_sweep.load(fmu=fmu)
    columns = ["q2", "m1", "solver", "fixed_step"]
    rows = [[0.1, 1.0, 2, 0.001], [0.2, 1.0, 3, 1e-8], [0.3, 1.2, 2, 0.001], [0.05, 0.8, 1, 0.001]]
    plan = Plan(0.5, 0.01, [parse_metric("final(q2)"), parse_metric("max_abs(dq2)")])
    report = run_sweep(target, Samples(columns, np.array(rows, dtype=float)), plan, tmp_path / "out.parquet",
                       serial=True, progress=False)
    result = table(tmp_path / "out.parquet")
    assert report.counts == {"ok": 3, "discard": 1}
    assert result["status"] == ["ok", "discard", "ok", "ok"]
    assert "fmi2DoStep" in result["message"][1] and "100000 internal steps" in result["message"][1]
    assert result["t_end"][1] == 0.0 and math.isnan(result["final(q2)"][1])
    for i in (0, 2, 3):
        start = dict(zip(columns, rows[i]))
        start["solver"] = int(start["solver"])
        reference = simulate_fmu(str(fmu), stop_time=0.5, step_size=0.01, output_interval=0.01,
                                 start_values=start, output=["q2"], fmi_type="CoSimulation")
        assert result["final(q2)"][i] == pytest.approx(reference["q2"][-1], abs=1e-12)


def test_resume_runs_only_the_samples_missing_from_the_output(pendulum_loop, tmp_path):
    samples = pendulum_samples(pendulum_loop, 6)
    full = tmp_path / "full.parquet"
    run_sweep(pendulum_loop, samples, PLAN, full, serial=True, progress=False)
    partial = tmp_path / "partial.parquet"
    pq.write_table(pq.read_table(full).take([0, 2, 3]), partial)
    report = run_sweep(pendulum_loop, samples, PLAN, partial, serial=True, resume=True, progress=False)
    assert (report.skipped, report.ran) == (3, 3)
    assert_bitwise_equal(full, partial)
    # Other samples under the same output are refused, not mixed in.
    samples.values[2, 0] += 1e-3
    with pytest.raises(SampleError, match="sample 2 .* has other inputs"):
        run_sweep(pendulum_loop, samples, PLAN, partial, serial=True, resume=True, progress=False)


def test_the_closed_loop_runs_bitwise_as_the_jacobi_master_of_the_system_tests(tmp_path):
    """``tests/support/system_hosts.py``'s Jacobi master (held to libcosim and Ecos by the
    system tests) and the sweep's master on reused instances: the same trajectory."""
    path = ssp("QuadrotorClosedLoop")
    target = fmu_sweep.load(ssp=path)
    names = ["quadrotor.x", "quadrotor.z", "quadrotor.alpha", "controller.F1"]
    plan = Plan(2.0, 0.005, [], trajectories=names)
    # Twice the system's own start (alpha = 0.5): the second run is on reset instances.
    samples = Samples(["quadrotor.alpha"], np.array([[0.5], [0.5]]))
    run_sweep(target, samples, plan, tmp_path / "out.parquet", serial=True, progress=False)
    result = table(tmp_path / "out.parquet")
    system = dataclasses.replace(system_hosts.read_ssd(path), stop=2.0)
    reference = system_hosts.run_own_master(path, system, names, "jacobi")
    for name in names:
        for run in (0, 1):
            # The sweep also keeps t = 0; the master's samples start at t = h.
            assert result[f"trajectory:{name}"][run][1:] == reference["values"][name], (name, run)
    assert result["trajectory:time"][0][1:] == pytest.approx(reference["time"], abs=1e-12)
