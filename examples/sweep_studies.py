"""Two studies with the sweep runner (``python/fmu_sweep``), on the shipped closed loops:

1. Monte Carlo of ``QuadrotorClosedLoop`` (Mellinger and Kumar's controller, tuned for the
   nominal AscTec Hummingbird): the plant's mass and principal moments of inertia each
   uniform within +/-20 % of the nominal values, and an initial attitude error (the angle of
   the rotation from hover, about a uniformly random axis) uniform up to 60 degrees; the
   loop's own task, a 1 m step in x and z at a yaw of 0.5 rad. Does it recover, how fast,
   and which cases are worst? A draw whose principal moments break the triangle inequality
   (Izz > Ixx + Iyy: no rigid body has them) is refused by the FMU itself when
   initialization ends; those draws are set aside and counted, and the runs are the first
   ``--count`` possible bodies of a Latin hypercube.
2. The region of attraction of the double inverted pendulum under ``PendulumLqr`` over the
   two initial rod angles, the cart at rest at its setpoint 0: a grid over the mean angle
   (q2 + q3) / 2 and the difference q3 - q2 (the region is a thin band along q2 = q3).

    target/venv/bin/python examples/sweep_studies.py [--count 2000] [--workers 2 | --scheduler tcp://...]

Writes ``target/sweeps/*.parquet``, ``docs/img/QuadrotorMonteCarlo.png`` and
``docs/img/PendulumRegionOfAttraction.png``, and prints the figures as Markdown (with
``--update-readme`` also into the README's marked sections; they take minutes, so no test
run compares them).
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np

import fmu_sweep
from fmu_sweep import Plan, Samples, parse_metric, run_sweep
from fmu_sweep.samples import check

ROOT = Path(__file__).resolve().parent.parent
DEG = math.pi / 180
POSITION_BAND = 0.02  # m, about the final value
ATTITUDE_BAND = 1 * DEG


def rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues' formula."""
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


def euler_zxy(r: np.ndarray) -> tuple[float, float, float]:
    """alpha, beta, gamma of R = R_z(alpha) R_x(beta) R_y(gamma), as the Quadrotor FMU reads
    them (its documentation: alpha = atan2(-R12, R22), beta = asin(R32), gamma = atan2(-R31, R33))."""
    return (math.atan2(-r[0, 1], r[1, 1]), math.atan2(r[2, 1], math.hypot(r[0, 1], r[1, 1])),
            math.atan2(-r[2, 0], r[2, 2]))


def quadrotor_samples(target, count: int, seed: int) -> tuple[Samples, int, int]:
    """The first ``count`` possible bodies of a Latin hypercube, and how many were drawn."""
    from scipy.stats import qmc

    nominal = {name: target.default(f"quadrotor.{name}") for name in ("m", "Ixx", "Iyy", "Izz")}
    yaw_ref = target.default("controller.yaw_ref")
    hover = rotation(np.array([0.0, 0.0, 1.0]), yaw_ref)
    columns = [f"quadrotor.{n}" for n in nominal] + ["quadrotor.alpha", "quadrotor.beta", "quadrotor.gamma"]
    kept, drawn, refused, rounds = [], 0, 0, 0
    while len(kept) < count:
        batch = max(64, 2 * (count - len(kept)))
        unit = qmc.LatinHypercube(7, rng=np.random.default_rng(seed + rounds)).random(batch)
        rounds += 1
        rows = []
        for u in unit:
            body = [nominal[n] * (0.8 + 0.4 * u[k]) for k, n in enumerate(nominal)]
            angle = 60 * DEG * u[4]
            z, phi = 2 * u[5] - 1, 2 * math.pi * u[6]
            axis = np.array([math.sqrt(1 - z * z) * math.cos(phi), math.sqrt(1 - z * z) * math.sin(phi), z])
            rows.append(body + list(euler_zxy(hover @ rotation(axis, angle))))
        samples = Samples(columns, np.array(rows))
        bad = {int(p.split("(sample ", 1)[1].split(")", 1)[0]) for p in check(target, samples)}
        drawn += batch
        refused += len(bad)
        kept += [rows[i] for i in range(batch) if i not in bad]
    return Samples(columns, np.array(kept[:count])), drawn, refused


def attitude_error(row) -> float:
    """The angle of the initial rotation from hover, recomputed from the Euler angles."""
    def r_of(alpha, beta, gamma):
        return rotation(np.array([0, 0, 1.0]), alpha) @ rotation(np.array([1.0, 0, 0]), beta) @ rotation(np.array([0, 1.0, 0]), gamma)
    r = rotation(np.array([0, 0, 1.0]), 0.5).T @ r_of(row["quadrotor.alpha"], row["quadrotor.beta"], row["quadrotor.gamma"])
    return math.acos(max(-1.0, min(1.0, (np.trace(r) - 1) / 2)))


def quadrotor_study(args, where) -> list[str]:
    target = fmu_sweep.load(ssp=args.ssp_dir / "QuadrotorClosedLoop.ssp")
    started = time.perf_counter()
    samples, drawn, refused = quadrotor_samples(target, args.count, args.seed)
    metrics = [f"settling_time(quadrotor.{v}, {POSITION_BAND})" for v in ("x", "y", "z")]
    metrics += [f"settling_time(quadrotor.alpha, {target.default('controller.yaw_ref')}, {ATTITUDE_BAND})",
                f"settling_time(quadrotor.beta, 0, {ATTITUDE_BAND})", f"settling_time(quadrotor.gamma, 0, {ATTITUDE_BAND})"]
    metrics += ["final(quadrotor.x)", "final(quadrotor.y)", "final(quadrotor.z)", "min(quadrotor.z)",
                "min(quadrotor.R33)", "max(controller.F1)"]
    plan = Plan(10.0, 0.005, [parse_metric(m) for m in metrics])
    out = args.out_dir / "quadrotor_monte_carlo.parquet"
    report = run_sweep(target, samples, plan, out, resume=args.resume, progress=not args.no_progress, **where)
    seconds = time.perf_counter() - started
    import pyarrow.parquet as pq

    rows = pq.read_table(out).to_pylist()
    settle_columns = metrics[:6]
    for row in rows:
        times = [row[c] for c in settle_columns]
        row["settling"] = max(times) if row["status"] == "ok" and not any(math.isnan(t) for t in times) else math.nan
        row["success"] = (not math.isnan(row["settling"]) and abs(row["final(quadrotor.x)"] - 1) < POSITION_BAND
                          and abs(row["final(quadrotor.y)"]) < POSITION_BAND)
        row["error_angle"] = attitude_error(row)
        row["max_tilt"] = math.acos(max(-1.0, min(1.0, row["min(quadrotor.R33)"]))) if row["status"] == "ok" else math.nan
    ok = [r for r in rows if r["success"]]
    settling = np.array([r["settling"] for r in ok])
    kp_z, g = target.default("controller.kp_z"), target.default("quadrotor.g")
    m_ctrl = target.default("controller.m")
    sag = np.array([r["final(quadrotor.z)"] - (1 - (r["quadrotor.m"] - m_ctrl) * g / kp_z) for r in ok])
    worst = sorted(ok, key=lambda r: -r["settling"])[:5]
    _plot_quadrotor(rows, ok, settling, kp_z, g, m_ctrl, args.img_dir / "QuadrotorMonteCarlo.png")
    lines = [
        f"Quadrotor Monte Carlo: {len(rows)} runs ({report.line()}); {drawn} bodies drawn, {refused} refused by the "
        f"FMU as impossible (triangle inequality), {seconds:.0f} s in all",
        f"- success (every run's status ok, settled within {POSITION_BAND * 100:.0f} cm and {ATTITUDE_BAND / DEG:.0f} deg, "
        f"x and y on target): {len(ok)} of {len(rows)} ({100 * len(ok) / len(rows):.1f} %)",
        f"- statuses: {report.counts}",
        f"- settling time [s]: median {np.median(settling):.2f}, 5th percentile {np.percentile(settling, 5):.2f}, "
        f"95th {np.percentile(settling, 95):.2f}, max {settling.max():.2f}",
        f"- final z against the PD law's steady state 1 - (m - {m_ctrl}) g / kp_z: largest difference {np.abs(sag).max():.1e} m; "
        f"final z from {min(r['final(quadrotor.z)'] for r in ok):.3f} to {max(r['final(quadrotor.z)'] for r in ok):.3f} m",
        f"- largest tilt on the way: {max(r['max_tilt'] for r in ok) / DEG:.1f} deg; lowest altitude: "
        f"{min(r['min(quadrotor.z)'] for r in ok):.3f} m; largest rotor thrust F1: {max(r['max(controller.F1)'] for r in ok):.2f} N",
        "- worst cases (longest settling):",
        "",
        "| sample | m [kg] | Ixx | Iyy | Izz [kg m2] | initial attitude error [deg] | settling [s] | final z [m] |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in worst:
        lines.append(f"| {r['sample']} | {r['quadrotor.m']:.3f} | {r['quadrotor.Ixx']:.5f} | {r['quadrotor.Iyy']:.5f} | "
                     f"{r['quadrotor.Izz']:.5f} | {r['error_angle'] / DEG:.1f} | {r['settling']:.2f} | {r['final(quadrotor.z)']:.3f} |")
    return lines


def _plot_quadrotor(rows, ok, settling, kp_z, g, m_ctrl, path: Path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(11, 8))
    ax = axes[0, 0]
    ax.hist(settling, bins=40, color="tab:blue")
    ax.set_xlabel("settling time [s] (position 2 cm, attitude 1 deg)")
    ax.set_ylabel("runs")
    ax.set_title(f"Settling time, {len(ok)} of {len(rows)} runs successful")
    ax = axes[0, 1]
    points = ax.scatter([r["error_angle"] / DEG for r in ok], settling, c=[r["quadrotor.m"] for r in ok], s=6, cmap="viridis")
    fig.colorbar(points, ax=ax, label="plant mass [kg] (controller: 0.5)")
    ax.set_xlabel("initial attitude error [deg]")
    ax.set_ylabel("settling time [s]")
    ax.set_title("Settling time against initial attitude")
    ax = axes[1, 0]
    mass = np.array([r["quadrotor.m"] for r in ok])
    ax.scatter(mass, [r["final(quadrotor.z)"] for r in ok], s=6, label="runs at t = 10 s")
    line = np.linspace(mass.min(), mass.max(), 2)
    ax.plot(line, 1 - (line - m_ctrl) * g / kp_z, "k--", lw=1, label="1 - (m - 0.5) g / kp_z")
    ax.set_xlabel("plant mass [kg]")
    ax.set_ylabel("final z [m] (setpoint 1)")
    ax.set_title("Altitude offset of the PD law (no integral action)")
    ax.legend()
    ax = axes[1, 1]
    ax.scatter([r["error_angle"] / DEG for r in ok], [r["min(quadrotor.z)"] for r in ok], s=6,
               c=[r["max_tilt"] / DEG for r in ok], cmap="magma")
    ax.set_xlabel("initial attitude error [deg]")
    ax.set_ylabel("lowest z on the way [m] (start 0)")
    ax.set_title("Altitude lost while righting (colour: largest tilt)")
    fig.suptitle("QuadrotorClosedLoop: mass and inertia +/-20 %, initial attitude error up to 60 deg")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=90)


def pendulum_study(args, where) -> list[str]:
    target = fmu_sweep.load(ssp=args.ssp_dir / "PendulumClosedLoop.ssp")
    started = time.perf_counter()
    means = np.linspace(-0.6, 0.6, args.grid)
    differences = np.linspace(-0.15, 0.15, args.grid)
    rows = [[s - d / 2, s + d / 2, 0.0] for d in differences for s in means]
    samples = Samples(["pendulum.q2", "pendulum.q3", "controller.q1_ref"], np.array(rows))
    metrics = ["final(pendulum.q2)", "final(pendulum.q3)", "final(pendulum.q1)", "max_abs(controller.tau)",
               "settling_time(pendulum.q2, 0, 0.01)", "settling_time(pendulum.q3, 0, 0.01)", "max_abs(pendulum.q1)"]
    plan = Plan(10.0, 0.005, [parse_metric(m) for m in metrics])
    out = args.out_dir / "pendulum_region_of_attraction.parquet"
    report = run_sweep(target, samples, plan, out, resume=args.resume, progress=not args.no_progress, **where)
    seconds = time.perf_counter() - started
    import pyarrow.parquet as pq

    result = pq.read_table(out).to_pydict()
    n = len(result["sample"])
    success = np.array([
        result["status"][i] == "ok" and abs(result["final(pendulum.q2)"][i]) < 1e-3
        and abs(result["final(pendulum.q3)"][i]) < 1e-3 and abs(result["final(pendulum.q1)"][i]) < 1e-2
        for i in range(n)])
    settle = np.maximum(result["settling_time(pendulum.q2, 0, 0.01)"], result["settling_time(pendulum.q3, 0, 0.01)"])
    settle = np.where(success, settle, np.nan)
    _plot_pendulum(np.array(result["pendulum.q2"]), np.array(result["pendulum.q3"]), success, settle, args.grid,
                   args.img_dir / "PendulumRegionOfAttraction.png")
    inside = [(result["pendulum.q2"][i], result["pendulum.q3"][i]) for i in range(n) if success[i]]
    widest = max((abs(q3 - q2) for q2, q3 in inside), default=math.nan)
    farthest = max((abs(q2 + q3) / 2 for q2, q3 in inside), default=math.nan)
    return [
        f"Pendulum region of attraction: {n} runs ({report.line()}), {seconds:.0f} s in all",
        f"- recovered (|q2|, |q3| < 1e-3 rad and |q1| < 1 cm at t = 10 s): {success.sum()} of {n}",
        f"- largest mean angle recovered: {farthest:.3f} rad ({farthest / DEG:.1f} deg); largest |q3 - q2| recovered: "
        f"{widest:.3f} rad ({widest / DEG:.1f} deg)",
        f"- settling time (|q2|, |q3| < 0.01 rad) of the recovered: median {np.nanmedian(settle):.2f} s, max {np.nanmax(settle):.2f} s",
    ]


def _plot_pendulum(q2, q3, success, settle, grid, path: Path):
    """In the grid's own coordinates: the mean angle and the difference of the two rods."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    mean = ((q2 + q3) / 2).reshape(grid, grid) / DEG
    difference = (q3 - q2).reshape(grid, grid) / DEG
    fig, ax = plt.subplots(figsize=(9, 5.5))
    ax.pcolormesh(mean, difference, np.where(success, np.nan, 1.0).reshape(grid, grid), cmap="Greys", vmin=0, vmax=3,
                  shading="nearest")
    mesh = ax.pcolormesh(mean, difference, settle.reshape(grid, grid), cmap="viridis", shading="nearest")
    fig.colorbar(mesh, ax=ax, label="settling time [s] (|q2|, |q3| < 0.01 rad); grey: not recovered")
    ax.plot([0.1 / DEG], [0.0], "r+", ms=12, label="the shipped loop's start, q2 = q3 = 0.1 rad")
    ax.set_xlabel("initial mean rod angle (q2 + q3) / 2 [deg]")
    ax.set_ylabel("initial difference q3 - q2 [deg]")
    ax.set_title("PendulumLqr: region of attraction (cart at rest at 0, tau_max = 100 N)")
    ax.legend(loc="upper right")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=90)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--count", type=int, default=2000, help="quadrotor runs")
    parser.add_argument("--grid", type=int, default=41, help="pendulum grid points per axis")
    parser.add_argument("--seed", type=int, default=20261215)
    parser.add_argument("--ssp-dir", type=Path, default=ROOT / "target" / "ssp")
    parser.add_argument("--out-dir", type=Path, default=ROOT / "target" / "sweeps")
    parser.add_argument("--img-dir", type=Path, default=ROOT / "docs" / "img")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int)
    where.add_argument("--scheduler")
    where.add_argument("--serial", action="store_true")
    parser.add_argument("--resume", action="store_true")
    parser.add_argument("--no-progress", action="store_true")
    parser.add_argument("--only", choices=["quadrotor", "pendulum"])
    parser.add_argument("--update-readme", action="store_true",
                        help="write the figures into README.md's figures:sweep-monte-carlo and figures:sweep-region-of-attraction")
    args = parser.parse_args()
    args.out_dir.mkdir(parents=True, exist_ok=True)
    where = {"serial": args.serial, "workers": args.workers, "scheduler": args.scheduler}
    sections = {}
    if args.only in (None, "quadrotor"):
        sections["sweep-monte-carlo"] = quadrotor_study(args, where)
    if args.only in (None, "pendulum"):
        sections["sweep-region-of-attraction"] = pendulum_study(args, where)
    text = "\n\n".join("\n".join(lines) for lines in sections.values())
    (args.out_dir / "figures.md").write_text(text + "\n")
    print(text)
    if args.update_readme:
        import sys

        sys.path.insert(0, str(ROOT / "tests" / "support"))
        import readme_figures

        for name, lines in sections.items():
            readme_figures.write(name, "\n".join(lines) + "\n\n" + readme_figures.measured_label() + "\n")


if __name__ == "__main__":
    main()
