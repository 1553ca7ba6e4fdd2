"""Runs each closed loop from its OSP folder in libcosim and draws it: ``docs/img/<System>.png``.

    cargo xtask plot [SYSTEM ...]

(which writes the system files first and runs this in the test environment), or by hand:

    target/venv/bin/python examples/plot_closed_loops.py --ssp-dir target/ssp --out docs/img
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

DRIVER = Path(__file__).resolve().parent.parent / "tests" / "support" / "system_hosts.py"

# Per system: panels of (title, unit, [(variable, label, setpoint or None)]).
PANELS = {
    "PendulumClosedLoop": [
        ("Rod angles", "rad", [("pendulum.q2", "q2 (l2 = 0.6 m)", 0.0), ("pendulum.q3", "q3 (l3 = 0.4 m)", 0.0)]),
        ("Cart position", "m", [("pendulum.q1", "q1", 0.5)]),
        ("Force on the cart (PendulumLqr)", "N", [("pendulum.tau", "tau", None)]),
    ],
    "QuadrotorClosedLoop": [
        ("Position", "m", [("quadrotor.x", "x", 1.0), ("quadrotor.y", "y", 0.0), ("quadrotor.z", "z", 1.0)]),
        ("Yaw alpha = atan2(-R12, R22)", "rad", [("yaw", "alpha", 0.5)]),
        ("Rotor thrusts (QuadrotorController)", "N",
         [("quadrotor.F1", "F1", None), ("quadrotor.F2", "F2", None), ("quadrotor.F3", "F3", None),
          ("quadrotor.F4", "F4", None)]),
    ],
    "ManipulatorClosedLoop": [
        ("Joint angle", "rad", [("manipulator.q1", "q1", 0.8)]),
        ("Slide position", "m", [("manipulator.q2", "q2", 0.8)]),
        ("Actuation (ManipulatorPd)", "N.m, N", [("manipulator.tau1", "tau1 [N.m]", None),
                                                 ("manipulator.tau2", "tau2 [N]", None)]),
    ],
}


def run_libcosim(ssp_dir: Path, system: str, variables: list[str]) -> dict:
    done = subprocess.run(
        [sys.executable, str(DRIVER), "libcosim-osp", str(ssp_dir / system), json.dumps(variables)],
        capture_output=True, text=True, check=True,
    )
    line = [row for row in done.stdout.splitlines() if row.startswith("SYSTEM_RESULT ")][-1]
    return json.loads(line.removeprefix("SYSTEM_RESULT "))


def plot(ssp_dir: Path, system: str, out: Path) -> Path:
    panels = PANELS[system]
    variables = sorted({v for _, _, curves in panels for v, _, _ in curves if v != "yaw"})
    if system == "QuadrotorClosedLoop":
        variables += ["quadrotor.R12", "quadrotor.R22"]
    result = run_libcosim(ssp_dir, system, variables)
    time = np.array(result["time"])
    values = {k: np.array(v) for k, v in result["values"].items()}
    if "quadrotor.R12" in values:
        values["yaw"] = np.arctan2(-values["quadrotor.R12"], values["quadrotor.R22"])
    figure, axes = plt.subplots(len(panels), 1, figsize=(8, 2.6 * len(panels)), sharex=True)
    for axis, (title, unit, curves) in zip(axes, panels):
        for variable, label, setpoint in curves:
            line, = axis.plot(time, values[variable], label=label)
            if setpoint is not None:
                axis.axhline(setpoint, color=line.get_color(), linestyle=":", linewidth=1)
        axis.set_title(title, fontsize=10)
        axis.set_ylabel(unit)
        axis.grid(True, alpha=0.3)
        axis.legend(loc="best", fontsize=8)
    axes[-1].set_xlabel("time [s]")
    step = time[1] - time[0]
    figure.suptitle(f"{system}: libcosim fixed-step master, communication step {step * 1e3:g} ms "
                    "(dotted: setpoints)", fontsize=11)
    figure.tight_layout()
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"{system}.png"
    figure.savefig(path, dpi=90)
    plt.close(figure)
    return path


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ssp-dir", type=Path, required=True)
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("systems", nargs="*", default=list(PANELS))
    args = parser.parse_args()
    for system in args.systems or list(PANELS):
        print(f"wrote {plot(args.ssp_dir, system, args.out)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
