"""fmu_sweep: parameter sweeps and Monte Carlo of FMI 2.0 Co-Simulation FMUs and of closed
loops in SSP 1.0 archives, on dask.distributed (a LocalCluster by default, any scheduler),
one Parquet row per sample.

    python -m fmu_sweep sample --fmu F.fmu --method lhs --count 100 --vary m=+-20% --out s.csv
    python -m fmu_sweep run --fmu F.fmu --samples s.csv --stop-time 10 --step 0.01 \\
        --metric "max_abs(q2)" --out results.parquet

The modules: ``description`` (what the FMU and SSP files declare), ``samples`` (reading,
checking and generating samples), ``simulate`` (one run on reused instances, the Jacobi
master of a closed loop), ``metrics`` (summary metrics), ``sweep`` (dask, Parquet, resume).
"""

from .description import Target, load
from .metrics import parse as parse_metric
from .samples import SampleError, Samples, generate, parse_vary, read_csv, write_csv
from .simulate import Plan, Runner
from .sweep import Report, SweepStopped, run_sweep

__all__ = [
    "Plan",
    "Report",
    "Runner",
    "SampleError",
    "Samples",
    "SweepStopped",
    "Target",
    "generate",
    "load",
    "parse_metric",
    "parse_vary",
    "read_csv",
    "run_sweep",
    "write_csv",
]
