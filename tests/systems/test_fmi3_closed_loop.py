"""The pendulum's closed loop with FMI 3.0 plant and controller (`target/fmu/fmi3/`) under the
Jacobi master written for the tests (`system_hosts.py`, host `jacobi-fmi3`, on fmpy's
`FMU3Slave`, the system's 10 ms step): it balances as the FMI 2.0 loop does, and its
trajectory is bitwise the FMI 2.0 loop's under the same master (`jacobi`)."""

from __future__ import annotations

import numpy as np

from test_systems import run


def test_fmi3_pendulum_loop_balances_and_is_bitwise_the_fmi2_loop():
    fmi3 = run("PendulumClosedLoop", "jacobi-fmi3")
    fmi2 = run("PendulumClosedLoop", "jacobi")
    names = ["pendulum.q1", "pendulum.q2", "pendulum.q3", "pendulum.tau"]
    for name in names:
        np.testing.assert_array_equal(fmi3[name], fmi2[name], err_msg=name)
    late = fmi3.time >= 5.0 - 1e-9
    assert abs(fmi3.time[-1] - 10.0) < 1e-9
    assert np.max(np.abs(fmi3["pendulum.q2"])) > 0.1, "the run starts from q2 = 0.1 rad"
    assert float(np.max(np.abs(np.column_stack([fmi3["pendulum.q2"], fmi3["pendulum.q3"]])[late]))) <= 1e-3
    assert float(np.max(np.abs(fmi3["pendulum.q1"][late] - 0.5))) <= 1e-3
