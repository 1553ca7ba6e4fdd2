"""A sweep: every sample run once, on dask.distributed or serially, into one Parquet file.

- Distribution: the target (the FMU bytes, the system's start values) and the plan travel
  once to every worker inside a ``WorkerPlugin``, which dask also gives to workers that join
  or are restarted later; each worker process builds one ``Runner`` from it on first use and
  reuses its instances through ``fmi2Reset``. Samples go out in chunks (one task each, two
  numpy arrays in and one pickled bytes object out), in two phases: the checks before any
  run (each sample through the FMUs' initialization), then, once every check is back and
  nothing was refused, the runs. ``local_cluster`` is the LocalCluster a sweep starts.
- Nothing lost: a run that fails is a row with its status and the FMU's log lines. A worker
  that dies loses its tasks to the scheduler, which runs them again elsewhere. The samples
  of a task whose workers keep dying (dask's ``KilledWorker``) run again at the end, one at a
  time with nothing else in flight, so that only a sample that kills its worker on its own is
  recorded as ``crashed``. Rows are kept by sample number, so
  each sample is in the output exactly once however often a task ran.
- Resume: finished rows are flushed as they arrive to ``<out>.partial/`` (one small Parquet
  file each batch) and merged into ``<out>`` at the end; ``resume=True`` reads both and runs
  only the samples missing from them, after checking that their inputs are the same.
- Never waiting forever: a cluster left without workers (its workers left, or its nannies
  closed) ends the sweep after ``no_workers_timeout`` seconds with
  ``SweepStopped``, which names the samples done; they are flushed, and ``--resume`` runs
  the rest.
"""

from __future__ import annotations

import contextlib
import functools
import json
import math
import os
import pickle
import queue
import shutil
import sys
import tempfile
import time
import zipfile
from concurrent.futures import CancelledError
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from distributed import WorkerPlugin

from .description import Target
from .samples import SampleError, Samples, check
from .simulate import Plan, Runner

# Columns whose values depend on where and how fast a sample ran, not on the sample.
TIMING_COLUMNS = ("do_step_s", "wall_time_s", "worker")
STATUSES = ("ok", "discard", "error", "fatal", "exception", "crashed", "refused")


@dataclass
class Report:
    out: Path
    counts: dict[str, int]
    ran: int
    skipped: int
    seconds: float
    workers: int
    statuses_by_sample: dict[int, str] = field(default_factory=dict)

    def line(self) -> str:
        counts = ", ".join(f"{n} {s}" for s, n in sorted(self.counts.items()))
        rate = self.ran / self.seconds if self.seconds > 0 else math.inf
        return (
            f"{self.out.name}: {sum(self.counts.values())} samples ({counts}); ran {self.ran} in "
            f"{self.seconds:.1f} s on {self.workers} worker(s) ({rate:.1f} runs/s), {self.skipped} already done"
        )


class SweepStopped(RuntimeError):
    """The sweep ended before every sample ran (its cluster can run nothing more); ``done``:
    the samples whose rows are kept (flushed, for ``--resume``)."""

    def __init__(self, text: str, done: list[int]):
        super().__init__(text)
        self.done = done


class _ClusterLost(Exception):
    """Raised by ``_Cluster``: the cluster can run none of the tasks left (the reason)."""


class SweepPlugin(WorkerPlugin):
    """Carries the target and the plan to each worker; one Runner per worker process."""

    def __init__(self, name: str, target: Target, columns: list[str], plan: Plan):
        self.name, self.target, self.columns, self.plan = name, target, columns, plan
        self._runner = None

    def setup(self, worker=None):
        self._runner = None

    def teardown(self, worker=None):
        if self._runner is not None:
            self._runner.close()
            self._runner = None

    def runner(self) -> Runner:
        if self._runner is None:
            self._runner = Runner(self.target, self.columns)
        return self._runner

    def __getstate__(self):
        state = dict(self.__dict__)
        state["_runner"] = None
        return state


def _runner(plugin_name: str) -> tuple[Runner, Plan]:
    from distributed import get_worker

    plugin = get_worker().plugins[plugin_name]
    return plugin.runner(), plugin.plan


# A task takes its samples as two arrays (numbers, values) and returns its results pickled
# into one bytes object: dask then moves one frame each way, where a list of rows would be
# walked item by item (sized, and serialized value by value) in the worker, the scheduler
# and the client, which share the cores the runs need.


def run_chunk(plugin_name: str, numbers: np.ndarray, values: np.ndarray) -> bytes:
    """The task each worker runs: a few samples in a row on its reused instances; their
    rows, pickled."""
    runner, plan = _runner(plugin_name)
    rows = [runner.run(int(i), row.tolist(), plan) for i, row in zip(numbers, values)]
    return pickle.dumps(rows, protocol=pickle.HIGHEST_PROTOCOL)


def check_chunk(plugin_name: str, numbers: np.ndarray, values: np.ndarray) -> bytes:
    """The checks before any run, on the workers: the FMUs' refusal of each sample
    (``Runner.check``), in order, on the instances the runs then reuse; pickled."""
    runner, _ = _runner(plugin_name)
    return pickle.dumps([runner.check(row.tolist()) for row in values], protocol=pickle.HIGHEST_PROTOCOL)


def _schema(samples: Samples, plan: Plan):
    import pyarrow as pa

    fields = [pa.field("sample", pa.int64())]
    fields += [pa.field(c, pa.float64()) for c in samples.columns]
    fields += [pa.field("status", pa.string()), pa.field("message", pa.string()), pa.field("t_end", pa.float64())]
    fields += [pa.field(m.text, pa.float64()) for m in plan.metrics]
    if plan.trajectories:
        fields += [pa.field(f"trajectory:{n}", pa.list_(pa.float64())) for n in plan.trajectories]
        fields.append(pa.field("trajectory:time", pa.list_(pa.float64())))
    fields += [pa.field("do_step_s", pa.float64()), pa.field("wall_time_s", pa.float64()), pa.field("worker", pa.string())]
    return pa.schema(fields)


def _metadata(target: Target, plan: Plan) -> dict[bytes, bytes]:
    return {
        b"fmu_sweep": json.dumps(
            {
                "target": target.name,
                "digest": target.digest,
                "stop_time": plan.stop_time,
                "step": plan.step,
                "tolerance": plan.tolerance,
                "metrics": [m.text for m in plan.metrics],
                "trajectories": plan.trajectories,
            }
        ).encode()
    }


class _Store:
    """Rows by sample number, flushed to ``<out>.partial/`` and merged at the end."""

    def __init__(self, out: Path, samples: Samples, plan: Plan, target: Target, resume: bool):
        self.out, self.samples, self.plan = Path(out), samples, plan
        self.schema = _schema(samples, plan).with_metadata(_metadata(target, plan))
        self.partial = self.out.with_name(self.out.name + ".partial")
        self.rows: dict[int, dict] = {}
        self.pending: list[dict] = []
        self.part = 0
        if resume:
            self._read_existing()
        else:
            shutil.rmtree(self.partial, ignore_errors=True)
        self.partial.mkdir(parents=True, exist_ok=True)
        self.part = len(list(self.partial.glob("part-*.parquet")))
        self.last_flush = time.monotonic()

    def _read_existing(self):
        import pyarrow.parquet as pq

        files = ([self.out] if self.out.exists() else []) + sorted(self.partial.glob("part-*.parquet"))
        for path in files:
            table = pq.read_table(path)
            meta = json.loads((table.schema.metadata or {}).get(b"fmu_sweep", b"{}"))
            mine = json.loads(self.schema.metadata[b"fmu_sweep"])
            if meta != mine:
                raise SampleError([f"--resume: {path} was made with other settings ({meta}), not {mine}"])
            if table.schema.names != self.schema.names:
                raise SampleError([f"--resume: {path} has the columns {table.schema.names}, this sweep {self.schema.names}"])
            for row in table.to_pylist():
                i = row["sample"]
                if not 0 <= i < len(self.samples) or any(
                    np.float64(row[c]).tobytes() != self.samples.values[i, k].tobytes() for k, c in enumerate(self.samples.columns)
                ):
                    raise SampleError([f"--resume: sample {i} in {path} has other inputs than {self.samples.row_label(i)}"])
                self.rows[i] = row

    def add(self, row: dict):
        i = row["sample"]
        if i in self.rows:  # a task that ran twice (its first worker died after finishing it)
            return False
        for k, column in enumerate(self.samples.columns):
            row[column] = float(self.samples.values[i, k])
        for metric in self.plan.metrics:  # rows of runs that never got there
            row.setdefault(metric.text, math.nan)
        self.rows[i] = row
        self.pending.append(row)
        if len(self.pending) >= 256 or time.monotonic() - self.last_flush > 2.0:
            self.flush()
        return True

    def flush(self):
        import pyarrow as pa
        import pyarrow.parquet as pq

        if self.pending:
            table = pa.Table.from_pylist(self.pending, schema=self.schema)
            path = self.partial / f"part-{self.part:06d}.parquet"
            pq.write_table(table, path.with_suffix(".tmp"))
            os.replace(path.with_suffix(".tmp"), path)
            self.part += 1
            self.pending = []
        self.last_flush = time.monotonic()

    def finish(self):
        import pyarrow as pa
        import pyarrow.parquet as pq

        self.flush()
        rows = [self.rows[i] for i in sorted(self.rows)]
        table = pa.Table.from_pylist(rows, schema=self.schema)
        temporary = self.out.with_name(self.out.name + ".tmp")
        pq.write_table(table, temporary)
        os.replace(temporary, self.out)
        shutil.rmtree(self.partial, ignore_errors=True)


def _package_zip() -> str:
    """This package as a zip, for workers of a remote cluster that do not have it."""
    here = Path(__file__).resolve().parent
    path = Path(tempfile.mkdtemp(prefix="fmu_sweep_upload_")) / "fmu_sweep.zip"
    with zipfile.ZipFile(path, "w") as archive:
        for source in sorted(here.glob("*.py")):
            archive.write(source, f"fmu_sweep/{source.name}")
    return str(path)


def _crashed_row(sample: int, error: BaseException) -> dict:
    return {
        "sample": sample,
        "status": "crashed",
        "message": f"the worker process running this sample died every time it was tried (dask: {error})",
        "t_end": math.nan,
        "do_step_s": math.nan,
        "wall_time_s": math.nan,
        "worker": "",
    }


def _exception_row(sample: int, error: BaseException) -> dict:
    row = _crashed_row(sample, error)
    row.update(status="exception", message=f"{type(error).__name__}: {error}")
    return row


def _result(future, timeout: float):
    """(the task's result, None) or (None, the exception it raised); TimeoutError while
    it has not finished (not to be confused with a TimeoutError the task raised)."""
    try:
        return future.result(timeout=timeout), None
    except TimeoutError:
        if future.status != "error":
            raise
        return None, future.exception()
    except Exception as error:  # noqa: BLE001 - given to the caller, per chunk
        return None, error


def run_sweep(
    target: Target,
    samples: Samples,
    plan: Plan,
    out: Path,
    *,
    serial: bool = False,
    workers: int | None = None,
    scheduler: str | None = None,
    client=None,
    chunk_size: int | None = None,
    resume: bool = False,
    skip_refused: bool = False,
    progress: bool = True,
    on_result=None,
    no_workers_timeout: float = 60.0,
) -> Report:
    """Runs every sample not yet in ``out`` and writes ``out``; raises SampleError, before
    any run, when a sample is refused (unless ``skip_refused``: then it is a ``refused`` row).

    The checks and the runs happen in the same place: serially on one Runner, or on the
    cluster in two phases (every check has come back before the first run is sent). A
    cluster without any worker for ``no_workers_timeout`` seconds ends the sweep with
    SweepStopped, the rows done so far flushed for ``resume``."""
    for metric in plan.metrics:
        if target.resolve(metric.variable) is None:
            raise SampleError([f"metric '{metric.text}': no variable '{metric.variable}' in {target.name}"])
    for name in plan.trajectories:
        if target.resolve(name) is None:
            raise SampleError([f"trajectory '{name}': no variable of that name in {target.name}"])
    if not (plan.step > 0 and plan.stop_time > 0 and math.isfinite(plan.stop_time)):
        raise SampleError([f"--stop-time {plan.stop_time} and --step {plan.step} must be positive"])
    where = _Here(target, samples, plan) if serial else _Cluster(
        target, samples, plan, workers, scheduler, client, chunk_size, no_workers_timeout)
    try:
        try:
            problems = check(target, samples, where.refusals)
        except _ClusterLost as lost:
            raise SweepStopped(f"{lost}. Stopped during the checks, before any run.", []) from None
        refused: dict[int, str] = {}
        if problems and not skip_refused:
            raise SampleError(problems)
        for line in problems:
            if "(sample " not in line:
                raise SampleError(problems)  # a header problem refuses every row
            refused[int(line.split("(sample ", 1)[1].split(")", 1)[0])] = line
        store = _Store(out, samples, plan, target, resume)
        skipped = len(store.rows)
        for i, line in refused.items():
            if i not in store.rows:
                store.add({"sample": i, "status": "refused", "message": line, "t_end": math.nan,
                           "do_step_s": math.nan, "wall_time_s": math.nan, "worker": ""})
        todo = [i for i in range(len(samples)) if i not in store.rows]
        started = time.perf_counter()
        bar = _progress(len(todo), progress)

        def take(row):
            if store.add(row):
                bar.update(1)
                if on_result is not None:
                    on_result(row)

        try:
            if todo:
                where.run(todo, take)
        except _ClusterLost as lost:
            raise SweepStopped(_stopped_text(lost, store), sorted(store.rows)) from None
        finally:
            bar.close()
            store.flush()
        seconds = time.perf_counter() - started
        workers_used = where.workers
    finally:
        where.close()
    store.finish()
    counts: dict[str, int] = {}
    for row in store.rows.values():
        counts[row["status"]] = counts.get(row["status"], 0) + 1
    return Report(Path(out), counts, len(todo), skipped, seconds, workers_used,
                  {i: r["status"] for i, r in store.rows.items()})


def _stopped_text(lost: _ClusterLost, store: _Store) -> str:
    done, total = sorted(store.rows), len(store.samples)
    return (f"{lost}. Stopped with {len(done)} of {total} samples done ({_ranges(done) or 'none'}), "
            f"kept in {store.partial}; the same command with --resume runs the other {total - len(done)}.")


def _ranges(numbers: list[int], most: int = 10) -> str:
    """Sorted numbers as runs, '0-5, 9, 12-14'; after ``most`` runs, '...'."""
    runs: list[list[int]] = []
    for n in numbers:
        if runs and n == runs[-1][1] + 1:
            runs[-1][1] = n
        else:
            runs.append([n, n])
    text = [f"{a}-{b}" if b > a else f"{a}" for a, b in runs[:most]]
    return ", ".join(text + ["..."] * (len(runs) > most))


class _Here:
    """Serially in this process: the same Runner checks every sample and then runs them."""

    workers = 1

    def __init__(self, target: Target, samples: Samples, plan: Plan):
        self.target, self.samples, self.plan = target, samples, plan
        self._runner = None

    def runner(self) -> Runner:
        if self._runner is None:
            self._runner = Runner(self.target, self.samples.columns)
        return self._runner

    def refusals(self, rows: list[int]) -> list:
        runner = self.runner()
        return [runner.check(self.samples.values[i].tolist()) for i in rows]

    def run(self, todo: list[int], take):
        runner = self.runner()
        for i in todo:
            take(runner.run(i, self.samples.values[i].tolist(), self.plan))

    def close(self):
        if self._runner is not None:
            self._runner.close()


def _progress(total: int, enabled: bool):
    from tqdm import tqdm

    return tqdm(total=total, unit="run", disable=not enabled or total == 0, file=sys.stderr, smoothing=0.1)


def _chunks(todo: list[int], n_workers: int, size: int | None) -> list[list[int]]:
    """The samples in tasks: ``size`` each if given, else in shrinking chunks (guided
    self-scheduling): each takes half a worker's share of what is left, at most 200 samples
    and at least 1/64 of a worker's share of all, so a sweep is about 16 tasks per worker
    pair (dask costs the client some CPU per task, which the workers' cores share) while
    the last tasks are short enough for the workers to finish together (800 runs of 4 ms:
    the last tasks are 7 runs, 30 ms)."""
    if size:
        return [todo[k : k + size] for k in range(0, len(todo), size)]
    least = max(1, math.ceil(len(todo) / (64 * n_workers)))
    out, k = [], 0
    while k < len(todo):
        take = min(200, max(least, math.ceil((len(todo) - k) / (2 * n_workers))))
        out.append(todo[k : k + take])
        k += take
    return out


# dask settings for the LocalCluster a sweep starts, held while it lives. On a 2-core
# machine the workers' own event loops (the statistical profiler every 10 ms, the
# loop-health tick every 20 ms, the system and memory monitors) and the scheduler's took
# about 90 ms of CPU per second idle, 4.5 % of the cores the runs share; with these, about
# 13 ms. And a LocalCluster closes a worker's nanny for good when, 15 s after that worker
# left, no worker of its name is back (dask's lost-worker-timeout, meant for lost batch
# jobs): a worker that keeps dying (a sample that crashes it) can be between restarts then,
# and the cluster shrinks, to no worker at all.
LEAN_LOCAL_CLUSTER = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "5s",
    "distributed.worker.memory.monitor-interval": "1s",
    "distributed.deploy.lost-worker-timeout": "100 days",
}


@contextlib.contextmanager
def local_cluster(n_workers: int | None = None):
    """The LocalCluster a sweep starts when given no scheduler, while the ``with`` lasts:
    one single-threaded worker process per core (or ``n_workers``), no dashboard, the
    settings above."""
    import logging

    import dask
    from distributed import LocalCluster

    with dask.config.set(LEAN_LOCAL_CLUSTER), LocalCluster(
        n_workers=n_workers or os.cpu_count() or 1,
        threads_per_worker=1,
        processes=True,
        dashboard_address=None,
        silence_logs=logging.ERROR,
    ) as cluster:
        yield cluster


class _Cluster:
    """On dask: started on first use (a LocalCluster, the scheduler given, or the client
    given); the checks, then the runs, each as tasks of a few samples."""

    def __init__(self, target, samples, plan, workers, scheduler, client, chunk_size, no_workers_timeout):
        self.target, self.samples, self.plan = target, samples, plan
        self.n_workers, self.scheduler, self.chunk_size = workers, scheduler, chunk_size
        self.no_workers_timeout = no_workers_timeout
        self.client, self.own_client, self.cluster = client, client is None, None
        self.own_cluster = contextlib.ExitStack()
        self.name = None
        self.workers = 1

    def _start(self):
        if self.name is not None:
            return
        from distributed import Client

        if self.client is None:
            if self.scheduler:
                self.client = Client(self.scheduler)
                self.client.upload_file(_package_zip())
            else:
                self.cluster = self.own_cluster.enter_context(local_cluster(self.n_workers))
                self.client = Client(self.cluster)
        name = f"fmu-sweep-{self.target.digest}-{os.getpid()}-{time.time_ns()}"
        self.client.register_plugin(SweepPlugin(name, self.target, self.samples.columns, self.plan), name=name)
        self.name = name
        self.workers = max(1, self.client.scheduler_info(n_workers=0)["n_workers"])

    def refusals(self, rows: list[int]) -> list:
        """Every check on the workers, one task per worker (at most 500 checks each): a
        check is an initialization, well under a millisecond, and dask costs a few
        milliseconds of CPU per task on the cores the workers share (a second task per
        worker balanced nothing: a worker takes two tasks at once); all come back before
        anything runs."""
        from distributed import KilledWorker

        self._start()
        size = min(500, math.ceil(len(rows) / self.workers))
        found = {}
        for chunk, result in self._results(check_chunk, _chunks(rows, self.workers, size), "check"):
            if isinstance(result, KilledWorker):
                # A sample that kills its worker on its own when initialized: not a refusal
                # (the FMU said nothing); its run is recorded as crashed.
                result = [None] * len(chunk)
            elif isinstance(result, BaseException):
                raise result
            found.update(zip(chunk, result))
        return [found[i] for i in rows]

    def run(self, todo: list[int], take):
        from distributed import KilledWorker

        self._start()
        for chunk, result in self._results(run_chunk, _chunks(todo, self.workers, self.chunk_size), "chunk"):
            if isinstance(result, KilledWorker):
                take(_crashed_row(chunk[0], result))
            elif isinstance(result, BaseException):
                for i in chunk:
                    take(_exception_row(i, result))
            else:
                for row in result:
                    take(row)

    def _results(self, task, chunks: list[list[int]], tag: str):
        """(chunk, what ``task`` returned or the exception it raised) for every chunk, as
        they finish. The samples of a chunk whose workers kept dying (dask's KilledWorker)
        are tried again at the end, one at a time with nothing else in flight, so that only
        a sample that kills its worker on its own gives KilledWorker (a sample that was only
        queued beside the one that crashed gives its result like any other). Raises
        _ClusterLost when the cluster can run none of them any more."""
        from distributed import KilledWorker
        from distributed.scheduler import NoValidWorkerError, NoWorkerError

        keys = {}

        def submit(chunks, kind):
            """All chunks in one message to the scheduler."""
            numbers = [np.array(chunk, dtype=np.int64) for chunk in chunks]
            futures = self.client.map(
                task, [self.name] * len(chunks), numbers, [self.samples.values[n] for n in numbers],
                key=[f"{self.name}-{kind}-{chunk[0]}-{len(chunk)}" for chunk in chunks], pure=False,
            )
            keys.update((future.key, chunk) for future, chunk in zip(futures, chunks))
            return futures

        def outcome(future):
            chunk = keys.pop(future.key)
            try:
                result, error = self._waiting(functools.partial(_result, future))
            finally:
                future.release()
            if isinstance(error, (NoWorkerError, NoValidWorkerError)):  # its no-workers-timeout
                raise _ClusterLost(f"dask's scheduler gave up waiting for a worker ({error})")
            if isinstance(error, CancelledError):
                raise _ClusterLost(f"dask cancelled the sweep's tasks ({error})")
            return chunk, error if error is not None else pickle.loads(result)

        def finished(futures):
            done = queue.SimpleQueue()
            for future in futures:
                future.add_done_callback(done.put)
            for _ in futures:
                yield self._waiting(done.get)

        suspects: list[int] = []
        for future in finished(submit(chunks, tag)):
            chunk, result = outcome(future)
            if isinstance(result, KilledWorker):
                suspects.extend(chunk)
            else:
                yield chunk, result
        for i in sorted(suspects):
            yield outcome(next(finished(submit([[i]], f"{tag}-alone"))))

    def _waiting(self, wait):
        """``wait(timeout=seconds)`` again until it returns (a future that finishes, then its
        result, fetched from the worker that ran it: if that worker dies first, dask runs the
        task again). A cluster without any worker for ``no_workers_timeout`` seconds
        meanwhile raises _ClusterLost, where dask would wait forever (its scheduler's
        ``no-workers-timeout`` is off by default, and a cluster's scheduler is its owner's to
        configure): a cluster whose workers left or whose nannies closed (a LocalCluster
        not made by ``local_cluster`` closes the nanny of a worker that keeps dying, see
        LEAN_LOCAL_CLUSTER). The scheduler is asked for its workers after each second
        without anything."""
        alone_since = None  # when the scheduler was first seen without workers
        while True:
            try:
                return wait(timeout=min(1.0, self.no_workers_timeout / 4))
            except (queue.Empty, TimeoutError):
                pass
            if self.client.scheduler_info(n_workers=0)["n_workers"]:
                alone_since = None
            elif alone_since is None:
                alone_since = time.monotonic()
            elif time.monotonic() - alone_since >= self.no_workers_timeout:
                raise _ClusterLost(f"no dask worker for {self.no_workers_timeout:g} s")

    def close(self):
        try:
            # A cluster of our own removes its plugins as its workers close.
            if self.name is not None and self.cluster is None:
                try:
                    self.client.unregister_worker_plugin(self.name)
                except Exception:  # noqa: BLE001 - workers that left already dropped it
                    pass
        finally:
            if self.own_client and self.client is not None:
                self.client.close()
            self.own_cluster.close()
