"""The README's LQR example (examples/lqr_cart_pendulum.py) runs on the packaged FMU and keeps
both rods upright: it is run here so that it cannot rot."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "lqr_cart_pendulum.py"


def test_lqr_from_the_fmus_jacobians_keeps_both_rods_upright_in_closed_loop(fmu_path):
    run = subprocess.run(
        [sys.executable, str(EXAMPLE), str(fmu_path("DoubleInvertedPendulum"))],
        capture_output=True, text=True, timeout=300,
    )
    assert run.returncode == 0, f"the example failed ({run.returncode}):\n{run.stdout}\n{run.stderr}"
    result_lines = [line for line in run.stdout.splitlines() if line.startswith("RESULT ")]
    assert len(result_lines) == 1, run.stdout
    result = json.loads(result_lines[0].removeprefix("RESULT "))
    # The upright equilibrium is unstable without control and stable with the LQR gain ...
    assert result["open_loop_max_real"] > 1.0
    assert result["closed_loop_max_real"] < 0.0
    # ... and the nonlinear closed loop through the FMU rights both rods and the cart.
    assert result["upright"] is True
    assert result["largest_angle"] < 0.3
    assert max(abs(v) for v in result["final_state"]) < 1e-4
