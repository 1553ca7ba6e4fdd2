"""The closed loops (plant FMU + controller FMU) through real co-simulation hosts, from the
system files ``cargo xtask package-systems`` writes into ``$SSP_DIR`` (``target/ssp``).

Hosts: libcosim (libcosimpy 0.0.6) from the OSP folder and from the SSP archive, Ecos
(ecospy 0.7.2) and fmpy's ``simulate_ssp`` from the SSP archive, and three masters written
in ``system_hosts.py`` on fmpy's ``FMU2Slave`` that isolate what the hosts do differently.

Where the hosts differ, and what the tests assert about it:

- libcosim and Ecos both run a fixed-step Jacobi master: every FMU steps from the same
  values, then outputs are exchanged; before the first step the inputs are made consistent
  with the initial outputs. The controllers have direct feedthrough, so the plant receives
  the control computed from its state one step earlier. Same algorithm, same step: the
  plant states agree within 1e-9 (they agree to about 1e-14; libcosim counts time in
  integer nanoseconds, so its step is 0.005 to the last bit, not 0.005 in binary).
- fmpy's ``simulate_ssp`` is a Jacobi master too, but it starts every connector at 0: in
  the first step the plant gets zero force (the quadrotor: no thrust at all), in the second
  the control of a plant state of all zeros. It equals the Jacobi master started from zero
  connectors within 1e-9, and differs from libcosim by figures the tests print.
- A Gauss-Seidel master (plant first, then the controller sees the new state at once) has
  no step of delay; it differs from the Jacobi hosts by figures the tests print.
- libcosim's SSP loader applies parameter sets to parameters and inputs only; the start
  values of states (the pendulum's q2, q3) and exact outputs (the quadrotor's alpha) are
  logged as "Non-input causality" and skipped, so the driver hands them over through
  libcosim's initial-value call; then the SSP run equals the OSP run.

Every host's run meets the issue's criteria (pendulum upright and cart at its reference
after 5 s, quadrotor step reached in 5 s with less than 10 % overshoot and yaw held,
manipulator setpoints reached in 3 s), and libcosim's run follows an independent scipy
reference of the closed loop (``closed_loop_reference.py``) within 1e-6.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

import closed_loop_reference as loop_reference
import hosts
import pendulum_lqr_design
import reference_quadrotor
import readme_figures
import system_hosts

REPO_ROOT = Path(__file__).resolve().parents[2]

ROTATION = [f"R{i}{j}" for i in (1, 2, 3) for j in (1, 2, 3)]

# Per system: the plant component, the plant outputs compared across hosts (all connected,
# so that fmpy, which records connectors only, has them too) and the plant inputs.
SYSTEMS = {
    "PendulumClosedLoop": {
        "plant": "pendulum",
        "states": ["q1", "q2", "q3", "dq1", "dq2", "dq3"],
        "inputs": ["tau"],
    },
    "QuadrotorClosedLoop": {
        "plant": "quadrotor",
        "states": ["x", "y", "z", "vx", "vy", "vz", *ROTATION, "omega_x", "omega_y", "omega_z"],
        "inputs": ["F1", "F2", "F3", "F4", "T1", "T2", "T3", "T4"],
    },
    "ManipulatorClosedLoop": {
        "plant": "manipulator",
        "states": ["q1", "q2", "dq1", "dq2"],
        "inputs": ["tau1", "tau2"],
    },
}
CONTROLLERS = ["PendulumLqr", "QuadrotorController", "ManipulatorPd"]
# The hosts the issue names (libcosim twice: from both file formats).
NAMED_HOSTS = ["libcosim-osp", "libcosim-ssp", "ecos-ssp", "fmpy-ssp"]
SAME_ALGORITHM_AGREEMENT = 1e-9
REFERENCE_AGREEMENT = 1e-6


def ssp_dir() -> Path:
    env = os.environ.get("SSP_DIR")
    directory = Path(env) if env else REPO_ROOT / "target" / "ssp"
    if not directory.is_dir():
        pytest.fail(f"{directory} not found: write the system files with `cargo xtask package-systems`", pytrace=False)
    return directory


def system_path(system: str, host: str) -> Path:
    return ssp_dir() / system if host == "libcosim-osp" else ssp_dir() / f"{system}.ssp"


class Run:
    """One host's run: the plant's samples at t = h, ..., T and the host's log."""

    def __init__(self, result: dict, log: str):
        self.time = np.array(result["time"])
        self.values = {k: np.array(v) for k, v in result["values"].items()}
        self.result = result
        self.log = log

    def __getitem__(self, name: str) -> np.ndarray:
        return self.values[name]

    def plant(self, system: str, names: list[str]) -> np.ndarray:
        plant = SYSTEMS[system]["plant"]
        return np.column_stack([self.values[f"{plant}.{n}"] for n in names])


_RUNS: dict[tuple[str, str], Run] = {}


def run(system: str, host: str) -> Run:
    """Runs once per session; fails with the host's log when the host fails."""
    key = (system, host)
    if key not in _RUNS:
        spec = SYSTEMS[system]
        variables = [f"{spec['plant']}.{n}" for n in spec["states"] + spec["inputs"]]
        driver = Path(__file__).resolve().parents[1] / "support" / "system_hosts.py"
        done = subprocess.run(
            [sys.executable, str(driver), host, str(system_path(system, host)), json.dumps(variables)],
            capture_output=True,
            text=True,
            timeout=600,
        )
        log = done.stdout + done.stderr
        lines = [line for line in done.stdout.splitlines() if line.startswith("SYSTEM_RESULT ")]
        assert done.returncode == 0 and lines, f"{host} failed on {system}:\n{log[-4000:]}"
        _RUNS[key] = Run(json.loads(lines[-1].removeprefix("SYSTEM_RESULT ")), log)
    return _RUNS[key]


def max_difference(system: str, a: str, b: str) -> float:
    names = SYSTEMS[system]["states"]
    return float(np.max(np.abs(run(system, a).plant(system, names) - run(system, b).plant(system, names))))


def yaw(r: Run) -> np.ndarray:
    """alpha = atan2(-R12, R22) of the Z-X-Y convention."""
    return np.arctan2(-r["quadrotor.R12"], r["quadrotor.R22"])


# --------------------------------------------------------------------------
# The controller FMUs and the system files
# --------------------------------------------------------------------------


@pytest.mark.parametrize("model", CONTROLLERS)
def test_controller_passes_fmpy_validate_and_fmutool_check(fmu_path, model):
    from fmpy.validation import validate_fmu

    problems = validate_fmu(str(fmu_path(model)))
    assert problems == [], "\n".join(problems)
    done = subprocess.run(
        hosts.fmutool() + ["-input", str(fmu_path(model)), "-check"], capture_output=True, text=True, timeout=300
    )
    output = hosts.ANSI.sub("", done.stdout + done.stderr)
    assert done.returncode == 0 and "This FMU seems to be compliant with FMI-2.0." in output, output


@pytest.mark.parametrize("model", CONTROLLERS)
def test_controller_xml_declares_direct_feedthrough_and_no_states(fmu_path, model):
    from fmpy import read_model_description

    description = read_model_description(str(fmu_path(model)))
    variables = description.modelVariables
    inputs = {v.name for v in variables if v.causality == "input"}
    assert description.derivatives == [], "a controller has no states"
    for unknown in description.outputs:
        depends_on = {v.name for v in unknown.dependencies}
        assert depends_on and depends_on <= inputs, f"{unknown.variable.name} depends on {depends_on}"
    measured = {v.name for u in description.outputs for v in u.dependencies}
    setpoints = {n for n in inputs if n.endswith("_ref")}
    assert inputs - setpoints <= measured, f"inputs no output depends on: {inputs - setpoints - measured}"
    assert setpoints <= measured, "every setpoint must reach an output"


def test_pendulum_lqr_defaults_equal_the_lqr_design(fmu_path):
    from fmpy import read_model_description

    description = read_model_description(str(fmu_path("PendulumLqr")))
    declared = {v.name: float(v.start) for v in description.modelVariables if v.causality == "parameter"}
    designed = dict(zip(pendulum_lqr_design.GAIN_NAMES, pendulum_lqr_design.lqr_gains()))
    for name, gain in designed.items():
        assert abs(declared[name] - gain) <= 1e-9 * abs(gain), f"{name}: declared {declared[name]!r}, LQR {gain!r}"
    a, b = pendulum_lqr_design.linearisation()
    k = np.array([declared[n] for n in pendulum_lqr_design.GAIN_NAMES]).reshape(1, 6)
    slowest = float(np.max(np.linalg.eigvals(a - b @ k).real))
    print(f"slowest closed-loop pole of the declared gains: {slowest:.3f} 1/s (bound -3)")
    assert slowest < -3.0


@pytest.mark.parametrize("system", list(SYSTEMS))
def test_ssd_is_valid_ssp_1_0_with_fmus_under_resources_and_connections_both_ways(system):
    from fmpy.ssp.ssd import read_ssd

    ssp = ssp_dir() / f"{system}.ssp"
    read_ssd(str(ssp), validate=True)  # raises on a schema violation
    parsed = system_hosts.read_ssd(ssp)
    with zipfile.ZipFile(ssp) as archive:
        names = set(archive.namelist())
    for component in parsed.components:
        assert component.source.startswith("resources/") and component.source in names
    plant = SYSTEMS[system]["plant"]
    to_controller = {(s, e) for s, _, e, _ in parsed.connections if s == plant}
    to_plant = {(s, e) for s, _, e, _ in parsed.connections if e == plant}
    assert to_controller and to_plant, "a closed loop needs connections both ways"
    assert all(out == inp for _, out, _, inp in parsed.connections), "connections are by variable name"
    # Every plant input is driven by the controller.
    driven = {inp for _, _, e, inp in parsed.connections if e == plant}
    assert driven == set(SYSTEMS[system]["inputs"])


@pytest.mark.parametrize("system", list(SYSTEMS))
def test_osp_structure_uses_the_fixed_step_algorithm_and_the_ssd_connections(system):
    import xml.etree.ElementTree as ET

    folder = ssp_dir() / system
    root = ET.parse(folder / "OspSystemStructure.xml").getroot()
    ns = {"o": "http://opensimulationplatform.com/MSMI/OSPSystemStructure"}
    assert root.find("o:Algorithm", ns).text == "fixedStep"
    parsed = system_hosts.read_ssd(ssp_dir() / f"{system}.ssp")
    assert float(root.find("o:BaseStepSize", ns).text) == parsed.step
    for simulator in root.findall("o:Simulators/o:Simulator", ns):
        assert (folder / simulator.get("source")).is_file()
    osp_connections = {
        tuple((v.get("simulator"), v.get("name")) for v in c.findall("o:Variable", ns))
        for c in root.findall("o:Connections/o:VariableConnection", ns)
    }
    ssd_connections = {((s, so), (e, ei)) for s, so, e, ei in parsed.connections}
    assert osp_connections == ssd_connections


# --------------------------------------------------------------------------
# The criteria, in every host
# --------------------------------------------------------------------------


def record_criterion(system: str, host: str, result: str) -> None:
    """The README's figures:closed-loops table: what each host's run reached."""
    readme_figures.record("closed-loops", "| system | host | result |\n|---|---|---|", (system, host),
                          f"| `{system}` | {host} | {result} |")


@pytest.mark.parametrize("host", NAMED_HOSTS)
def test_pendulum_rods_upright_within_1e_3_rad_and_cart_at_reference_after_5_s(host):
    r = run("PendulumClosedLoop", host)
    late = r.time >= 5.0 - 1e-9
    angle = float(np.max(np.abs(np.column_stack([r["pendulum.q2"], r["pendulum.q3"]])[late])))
    cart = float(np.max(np.abs(r["pendulum.q1"][late] - 0.5)))
    force = float(np.max(np.abs(r["pendulum.tau"])))
    result = (f"after 5 s \\|q2\\|, \\|q3\\| <= {angle:.1e} rad (bound 1e-3), \\|q1 - 0.5\\| <= {cart:.1e} m "
              f"(bound 1e-3); peak \\|tau\\| {force:.1f} N")
    print(f"{host}: {result}")
    record_criterion("PendulumClosedLoop", host, result)
    assert abs(r.time[-1] - 10.0) < 1e-9
    assert angle <= 1e-3
    assert cart <= 1e-3
    assert np.max(np.abs(r["pendulum.q2"])) > 0.1, "the run starts from q2 = 0.1 rad"


def test_pendulum_loop_rights_the_rods_in_plain_libcosim_from_the_plant_defaults():
    """libcosim's SSP loader skips the start values of q2 and q3; the plant's own defaults are
    the loop's start, so a user's plain run of the SSP file behaves like the others."""
    plain = run("PendulumClosedLoop", "libcosim-ssp-plain")
    late = plain.time >= 5.0 - 1e-9
    angle = float(np.max(np.abs(np.column_stack([plain["pendulum.q2"], plain["pendulum.q3"]])[late])))
    difference = max_difference("PendulumClosedLoop", "libcosim-ssp-plain", "libcosim-osp")
    print(f"plain libcosim SSP: after 5 s |q2|, |q3| <= {angle:.2e} rad; vs libcosim OSP {difference:.1e}")
    assert angle <= 1e-3
    assert difference <= 1e-9


@pytest.mark.parametrize("host", NAMED_HOSTS)
def test_quadrotor_reaches_1_m_steps_in_x_and_z_within_5_s_below_10_percent_overshoot_holding_yaw(host):
    r = run("QuadrotorClosedLoop", host)
    late = r.time >= 5.0 - 1e-9
    figures = {}
    for axis in ("x", "z"):
        position = r[f"quadrotor.{axis}"]
        overshoot = float(np.max(position) - 1.0)
        settled = float(np.max(np.abs(position[late] - 1.0)))
        figures[axis] = (overshoot, settled)
        assert overshoot < 0.1, f"{axis} overshoots by {overshoot:.3f} m"
        assert settled <= 0.01, f"{axis} is {settled:.4f} m from its setpoint after 5 s"
    yaw_error = float(np.max(np.abs(yaw(r) - 0.5)))
    drift = float(np.max(np.abs(r["quadrotor.y"])))
    result = (f"overshoot x {figures['x'][0]:.1e} m, z {figures['z'][0]:.1e} m (bound 0.1); after 5 s within "
              f"{figures['x'][1]:.1e} m, {figures['z'][1]:.1e} m (bound 0.01); \\|yaw - 0.5\\| <= {yaw_error:.1e} rad "
              f"(bound 0.01); \\|y\\| <= {drift:.1e} m")
    print(f"{host}: {result}")
    record_criterion("QuadrotorClosedLoop", host, result)
    assert yaw_error <= 0.01
    assert drift <= 0.01


@pytest.mark.parametrize("host", NAMED_HOSTS)
def test_manipulator_reaches_both_joint_setpoints_within_3_s(host):
    r = run("ManipulatorClosedLoop", host)
    late = r.time >= 3.0 - 1e-9
    q1 = float(np.max(np.abs(r["manipulator.q1"][late] - 0.8)))
    q2 = float(np.max(np.abs(r["manipulator.q2"][late] - 0.8)))
    result = f"after 3 s \\|q1 - 0.8\\| <= {q1:.1e} rad, \\|q2 - 0.8\\| <= {q2:.1e} m (bounds 1e-3)"
    print(f"{host}: {result}")
    record_criterion("ManipulatorClosedLoop", host, result)
    assert q1 <= 1e-3 and q2 <= 1e-3
    assert abs(r["manipulator.q2"][0] - 0.6) < 0.01, "the slide starts at 0.6 m"


# --------------------------------------------------------------------------
# The hosts compared
# --------------------------------------------------------------------------


@pytest.mark.parametrize("system", list(SYSTEMS))
def test_jacobi_hosts_with_the_same_step_agree_within_1e_9(system):
    pairs = [("libcosim-osp", "libcosim-ssp"), ("libcosim-osp", "ecos-ssp"), ("ecos-ssp", "jacobi"),
             ("fmpy-ssp", "jacobi-zero-start")]
    for a, b in pairs:
        difference = max_difference(system, a, b)
        print(f"{system}: max |{a} - {b}| = {difference:.1e} (bound {SAME_ALGORITHM_AGREEMENT:g})")
        assert difference <= SAME_ALGORITHM_AGREEMENT, f"{a} and {b} differ by {difference:.3e}"


@pytest.mark.parametrize("system", list(SYSTEMS))
def test_fmpy_zero_start_and_gauss_seidel_differ_from_libcosim_more_than_round_off(system):
    # The differences the module docstring explains are real (far above 1e-9), and every
    # one of these runs still meets the criteria above (fmpy-ssp is among the named hosts).
    zero_start = max_difference(system, "libcosim-osp", "fmpy-ssp")
    gauss_seidel = max_difference(system, "libcosim-osp", "gauss-seidel")
    print(f"{system}: max |libcosim - fmpy simulate_ssp| = {zero_start:.2e} (zero-started connectors), "
          f"max |libcosim - Gauss-Seidel| = {gauss_seidel:.2e} (no step of delay)")
    assert zero_start > 1e-6
    assert gauss_seidel > 1e-6


@pytest.mark.parametrize("system", list(SYSTEMS))
def test_libcosim_ssp_loader_skips_start_values_of_states_and_outputs_with_a_warning(system):
    r = run(system, "libcosim-ssp")
    skipped = set(re.findall(r"Non-input causality for variable (\w+):(\w+)", r.log))
    given = r.result["start_values_given_through_the_api"]
    assert {tuple(name.split(".")) for name, _ in given} == skipped
    assert all(accepted for _, accepted in given)
    errors = [line for line in r.log.splitlines() if re.search(r"\[(error|fatal)\]", line)]
    assert errors == [], "\n".join(errors)


# --------------------------------------------------------------------------
# Against the independent reference of the closed loop
# --------------------------------------------------------------------------


def _reference(system: str, step: float, steps: int) -> np.ndarray:
    """The reference's states on the FMU's variables, at t = h, ..., steps h."""
    if system == "PendulumClosedLoop":
        return loop_reference.pendulum_loop(step, steps)[1:]
    if system == "ManipulatorClosedLoop":
        return loop_reference.manipulator_loop(step, steps)[1:]
    states = loop_reference.quadrotor_loop(step, steps)[1:]
    rotations = np.array([reference_quadrotor.rotation(*s[6:9]).ravel() for s in states])
    return np.column_stack([states[:, 0:6], rotations, states[:, 9:12]])


@pytest.mark.parametrize("system", list(SYSTEMS))
def test_libcosim_closed_loop_follows_the_scipy_reference_within_1e_6(system):
    r = run(system, "libcosim-osp")
    parsed = system_hosts.read_ssd(ssp_dir() / f"{system}.ssp")
    expected = _reference(system, parsed.step, parsed.steps)
    actual = r.plant(system, SYSTEMS[system]["states"])
    error = np.abs(actual - expected)
    worst = np.unravel_index(np.argmax(error), error.shape)
    print(f"{system}: max |libcosim - reference| = {error.max():.2e} (bound {REFERENCE_AGREEMENT:g}) in "
          f"{SYSTEMS[system]['states'][worst[1]]} at t = {r.time[worst[0]]:.3f} s")
    assert error.max() <= REFERENCE_AGREEMENT
