"""Run one FMU in libcosim (through libcosimpy) and print the result as JSON.

Run as a separate process by the tests, so that everything libcosim logs
(it writes its log to this process's stdout through Boost.Log) can be
captured and searched for error-level lines.

    python libcosim_driver.py FMU STEP_NS STOP_NS JSON_INITIAL_VALUES JSON_OUTPUT_VRS

JSON_INITIAL_VALUES maps value references (as strings) to real start values.
The last stdout line is ``LIBCOSIM_RESULT <json>``; avoid the word that the
test searches for in the keys written there.
"""

from __future__ import annotations

import json
import sys


def main() -> int:
    fmu, step_ns, stop_ns, initial_json, outputs_json = sys.argv[1:6]
    initial = {int(k): float(v) for k, v in json.loads(initial_json).items()}
    outputs = [int(vr) for vr in json.loads(outputs_json)]

    from libcosimpy.CosimEnums import CosimExecutionState
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    # DEBUG: every message of FMI Library and of the FMU's logger reaches stdout.
    log_output_level(CosimLogLevel.DEBUG)

    execution = CosimExecution.from_step_size(step_size=int(step_ns))
    slave = CosimLocalSlave(fmu_path=fmu, instance_name="instance")
    index = execution.add_local_slave(slave)
    result: dict[str, object] = {"slave_index": index}
    if index < 0:
        print("LIBCOSIM_RESULT " + json.dumps(result), flush=True)
        return 3

    result["initial_values_accepted"] = {
        str(vr): bool(execution.real_initial_value(index, vr, value)) for vr, value in initial.items()
    }
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)

    result["simulate_until_ok"] = bool(execution.simulate_until(target_time=int(stop_ns)))
    status = execution.status()
    result["current_time_ns"] = int(status.current_time)
    result["state"] = CosimExecutionState(status.state).name
    result["status_code"] = int(status.error_code)  # CosimErrorCode: 0 = SUCCESS
    result["last_values"] = dict(zip(map(str, outputs), observer.last_real_values(index, outputs)))
    print("LIBCOSIM_RESULT " + json.dumps(result), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
