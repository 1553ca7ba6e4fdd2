"""Command line: ``python -m fmu_sweep sample ...`` and ``python -m fmu_sweep run ...``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from . import SampleError, SweepStopped, generate, load, parse_metric, parse_vary, read_csv, run_sweep, write_csv
from .samples import METHODS
from .simulate import Plan


def _target_arguments(parser):
    what = parser.add_mutually_exclusive_group(required=True)
    what.add_argument("--fmu", type=Path, help="an FMI 2.0 Co-Simulation FMU")
    what.add_argument("--ssp", type=Path, help="a closed loop as an SSP 1.0 archive (target/ssp/*.ssp)")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m fmu_sweep", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)

    sample = commands.add_parser("sample", help="write a samples CSV around the declared values")
    _target_arguments(sample)
    sample.add_argument("--method", choices=METHODS, default="lhs",
                        help="grid: full factorial; lhs, sobol: scipy.stats.qmc; uniform, normal: random")
    sample.add_argument("--vary", action="append", default=[], metavar="NAME=SPEC",
                        help="NAME=LOW:HIGH, NAME=+-20%% (of the declared value) or NAME=+-0.1; "
                        "for normal, the +- amount is one standard deviation")
    sample.add_argument("--fixed", action="append", default=[], metavar="NAME=VALUE", help="a column held constant")
    sample.add_argument("--count", type=int, default=0, help="samples (not for grid)")
    sample.add_argument("--levels", type=int, default=5, help="grid points per variable")
    sample.add_argument("--seed", type=int, default=0)
    sample.add_argument("--out", type=Path, required=True)

    run = commands.add_parser("run", help="run every sample, write one Parquet row per sample")
    _target_arguments(run)
    run.add_argument("--samples", type=Path, required=True, help="CSV, one column per variable by name")
    run.add_argument("--stop-time", type=float, help="default: the file's DefaultExperiment")
    run.add_argument("--step", type=float, help="communication step; default: the file's")
    run.add_argument("--tolerance", type=float, help="relative tolerance for fmi2SetupExperiment (default: the FMU's)")
    run.add_argument("--metric", action="append", default=[],
                     help='e.g. "max_abs(q2)", "final(x)", "settling_time(z, 1, 0.02)"')
    run.add_argument("--trajectory", action="append", default=[], metavar="VARIABLE",
                     help="keep this variable's full trajectory (a list column)")
    run.add_argument("--out", type=Path, required=True)
    where = run.add_mutually_exclusive_group()
    where.add_argument("--scheduler", help="a dask scheduler address, tcp://HOST:PORT")
    where.add_argument("--workers", type=int, help="LocalCluster worker processes (default: one per core)")
    where.add_argument("--serial", action="store_true", help="no dask: every sample in this process")
    run.add_argument("--chunk-size", type=int, help="samples per dask task (default: shrinking chunks, about a dozen tasks for two workers)")
    run.add_argument("--resume", action="store_true", help="run only the samples missing from --out")
    run.add_argument("--no-workers-timeout", type=float, default=60.0, metavar="SECONDS",
                     help="end the sweep (resumable) when the cluster has had no worker this long (default 60)")
    run.add_argument("--skip-refused", action="store_true",
                     help="record refused samples as status 'refused' and run the rest")
    run.add_argument("--no-progress", action="store_true")

    args = parser.parse_args(argv)
    try:
        target = load(fmu=args.fmu, ssp=args.ssp)
        if args.command == "sample":
            fixed = {}
            for text in args.fixed:
                name, _, value = text.partition("=")
                if target.resolve(name.strip()) is None:
                    raise ValueError(f"--fixed '{text}': no variable '{name.strip()}' in {target.name}")
                fixed[name.strip()] = float(value)
            if not args.vary:
                raise ValueError("give at least one --vary NAME=SPEC")
            if args.method != "grid" and args.count <= 0:
                raise ValueError(f"--method {args.method} needs --count N")
            samples = generate(target, args.method, [parse_vary(target, v) for v in args.vary],
                               args.count, args.levels, args.seed, fixed)
            write_csv(samples, args.out)
            print(f"wrote {len(samples)} samples of {', '.join(samples.columns)} to {args.out}")
            return 0
        plan = Plan(
            stop_time=args.stop_time if args.stop_time is not None else target.default_stop,
            step=args.step if args.step is not None else target.default_step,
            metrics=[parse_metric(m) for m in args.metric],
            trajectories=args.trajectory,
            tolerance=args.tolerance,
        )
        if plan.stop_time is None or plan.step is None:
            raise ValueError("give --stop-time and --step (the file declares no default experiment)")
        report = run_sweep(
            target, read_csv(args.samples), plan, args.out,
            serial=args.serial, workers=args.workers, scheduler=args.scheduler,
            chunk_size=args.chunk_size, resume=args.resume, skip_refused=args.skip_refused,
            progress=not args.no_progress, no_workers_timeout=args.no_workers_timeout,
        )
        print(report.line())
        return 0
    except SampleError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except SweepStopped as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    except (ValueError, OSError, KeyError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
