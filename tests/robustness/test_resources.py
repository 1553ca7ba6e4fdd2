"""Memory, leaks and threads, through a small C host (c_host/stress_host.c) that loads each
packaged FMU's library with dlopen as a simulator does.

- 10 000 instantiate / initialize / step / free cycles in one process: the resident set
  grows by less than 1 MiB after a warm-up.
- The same loop, shortened, under valgrind memcheck, and the thread hand-off: no error and
  no definitely lost block. No suppression is used.
- 8 threads, one instance each with its own input, stepping at the same time: every
  trajectory is bitwise the one the same instance gives alone on one thread.
- One instance instantiated on one thread, stepped on a second, freed on a third.
- fmi2DoStep allocates nothing (malloc, calloc and realloc counted by the host).
- The 8-thread run under valgrind's helgrind: no data race, no lock-order violation.
- FMU states a host never frees go with fmi2FreeInstance (FMI 2.0 §2.1.6: the instance's
  resources are freed with it): 10 000 cycles of three unfreed states each grow the
  resident set by less than 1 MiB, and memcheck finds no definitely lost block.
- With floating-point traps enabled by the host (feenableexcept), an overflowing step
  (inputs of 1e308) returns fmi2Discard instead of killing the host with SIGFPE, and the
  host's traps are enabled again when the call returns.
- The cycles, the 8 threads (also under helgrind), the hand-off, the allocation count and
  the unfreed FMU states run on the FMI 3.0 FMUs too, through the same host with ``--fmi3``
  (the same library's fmi3 functions; memcheck of FMI 3.0's other functions is
  ``test_torture_fmi3.py``'s): their rows are "<Model> (FMI 3.0)".
- 10^7 steps of 1 ms of the unforced DoubleInvertedPendulum with the time accumulated by
  the host (t += h): fmi2LastSuccessfulTime is the host's time bitwise, and the energy stays
  within the bound of the 10 s test (tests/physics/test_lagrangian_theory.py).
"""

from __future__ import annotations

import functools
import os
import subprocess
import tempfile
from pathlib import Path

import pytest

import hosts
from conftest import packaged_models
from packaged import load, load_fmi3
from robustness_figures import FIGURES

MODELS = packaged_models()
STANDARDS = ("FMI 2.0", "FMI 3.0")
HOST_SOURCE = Path(__file__).parent / "c_host" / "stress_host.c"
CYCLES = 10_000
RSS_LIMIT_KIB = 1024
THREADS = 8
STEPS = 2_000


def fmi_headers() -> Path:
    import fmpy

    return Path(fmpy.__file__).parent / "c-code"


def compile_host(out: Path, *extra: str, compiler: list[str] | None = None, source: Path = HOST_SOURCE) -> Path:
    compiler = compiler or [os.environ.get("CC") or hosts.require_tool("cc", "gcc")]
    command = [*compiler, "-O2", "-g", "-std=c11", "-Wall", "-Wextra", "-Werror", "-pthread", *extra,
               f"-I{fmi_headers()}", str(source), "-ldl", "-lm", "-o", str(out)]
    subprocess.run(command, check=True, capture_output=True, text=True)
    return out


@functools.cache
def host_binary() -> Path:
    return compile_host(Path(tempfile.mkdtemp(prefix="c_host-")) / "stress_host")


@pytest.fixture(scope="module")
def host() -> Path:
    return host_binary()


@pytest.fixture(scope="module")
def counting_host(tmp_path_factory) -> Path:
    return compile_host(tmp_path_factory.mktemp("c_host") / "stress_host_alloc", "-rdynamic", "-DCOUNT_ALLOCATIONS")


def arguments(model: str, standard: str = "FMI 2.0") -> list[str]:
    """The host's arguments up to the mode: the library, its GUID or token, the values to read
    (FMI 3.0: every Float64 variable but time, an array of N elements as VRxN)."""
    if standard == "FMI 3.0":
        info, _ = load_fmi3(model)
        vrs = ",".join(f"{v.value_reference}x{v.size}" if getattr(v, "size", 1) > 1 else str(v.value_reference)
                       for v in info.of_type("Float64") if v.causality != "independent")
        return ["--fmi3", str(info.library), info.guid, vrs]
    info, _ = load(model)
    vrs = ",".join(str(v.value_reference) for v in info.of_type("Real"))
    return [str(info.library), info.guid, vrs]


def row(model: str, standard: str) -> str:
    """The model's row of the measured table."""
    return model if standard == "FMI 2.0" else f"{model} (FMI 3.0)"


def first_input(model: str) -> str:
    info, _ = load(model)
    inputs = [v for v in info.of_type("Real") if v.causality == "input"]
    return str(inputs[0].value_reference) if inputs else "-"


def run(command: list[str], timeout: float = 300) -> dict[str, list[str]]:
    done = subprocess.run(command, capture_output=True, text=True, timeout=timeout)
    assert done.returncode == 0, f"{command[:2]} exited with {done.returncode}:\n{done.stdout}\n{done.stderr[-4000:]}"
    report: dict[str, list[str]] = {}
    for line in done.stdout.splitlines():
        key, *values = line.split()
        report[key] = values
    assert report["unexpected_error_lines"] == ["0"], done.stderr
    return report


def step_size(model: str) -> str:
    return repr(load(model)[0].step_size)


@pytest.mark.parametrize("standard", STANDARDS)
@pytest.mark.parametrize("model", MODELS)
def test_10000_cycles_grow_the_resident_set_by_less_than_1_mib(host, model, standard):
    report = run([str(host), *arguments(model, standard), "cycles", str(CYCLES), "10", step_size(model)])
    warm, end = map(int, report["rss_kib"])
    FIGURES.measure(row(model, standard), "RSS growth, 10 000 cycles", f"{end - warm} KiB")
    assert end - warm < RSS_LIMIT_KIB, f"resident set grew from {warm} KiB to {end} KiB"
    assert report["error_lines"] == [str(2 * CYCLES)], "each provoked error gives exactly one line"


def valgrind(*command: str) -> list[str]:
    hosts.require_tool("valgrind", "valgrind")
    return ["valgrind", "--tool=memcheck", "--error-exitcode=99", "--leak-check=full",
            "--show-leak-kinds=definite", "--errors-for-leak-kinds=definite", *command]


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("mode", [["cycles", "20", "20"], ["handoff", "50"], ["threads", "2", "50"]])
def test_valgrind_memcheck_finds_no_error_and_no_definite_leak(host, model, mode):
    extra = [first_input(model)] if mode[0] == "threads" else []
    run(valgrind(str(host), *arguments(model), *mode, step_size(model), *extra), timeout=600)
    FIGURES.measure(model, "valgrind memcheck", "0 errors, 0 bytes definitely lost (cycles, hand-off, 2 threads)")


@pytest.mark.parametrize("standard", STANDARDS)
@pytest.mark.parametrize("model", MODELS)
def test_8_threads_stepping_at_once_give_bitwise_the_trajectories_of_one_thread(host, model, standard):
    report = run([str(host), *arguments(model, standard), "threads", str(THREADS), str(STEPS), step_size(model),
                  first_input(model)])
    assert report["mismatches"] == ["0"]
    if first_input(model) != "-":
        # Each thread has its own input, so a mix-up between instances would show.
        assert report["distinct_trajectories"] == [str(THREADS)]
    FIGURES.measure(row(model, standard), "8 threads stepping at once",
                    f"{STEPS:,} steps each, bitwise equal to one thread")


@pytest.mark.parametrize("standard", STANDARDS)
@pytest.mark.parametrize("model", MODELS)
def test_an_instance_created_stepped_and_freed_on_three_threads_works(host, model, standard):
    assert run([str(host), *arguments(model, standard), "handoff", "500", step_size(model)])["mismatches"] == ["0"]


@pytest.mark.parametrize("standard", STANDARDS)
@pytest.mark.parametrize("model", MODELS)
def test_do_step_allocates_no_heap_memory(counting_host, model, standard):
    report = run([str(counting_host), *arguments(model, standard), "noalloc", "1000", step_size(model)])
    assert int(report["allocations_in_instantiate"][0]) > 0, "the counting wrappers are not reached"
    assert report["allocations_in_do_step"] == ["0"]
    FIGURES.measure(row(model, standard), "heap allocations in 1 000 steps", report["allocations_in_do_step"][0])


@pytest.mark.parametrize("standard", STANDARDS)
def test_8_threads_under_helgrind_show_no_data_race(standard):
    """Once per standard (helgrind is slow): the pendulum, whose threads each have their own input."""
    model = "DoubleInvertedPendulum"
    if model not in MODELS:
        pytest.skip(f"{model} is not among the packaged models")
    hosts.require_tool("valgrind", "valgrind")
    command = ["valgrind", "--tool=helgrind", "--error-exitcode=99", str(host_binary()), *arguments(model, standard),
               "threads", str(THREADS), "50", step_size(model), first_input(model)]
    assert run(command, timeout=600)["mismatches"] == ["0"]
    FIGURES.measure(row(model, standard), "8 threads under helgrind", "0 races, 0 lock-order errors")


@pytest.mark.parametrize("standard", STANDARDS)
@pytest.mark.parametrize("model", MODELS)
def test_fmu_states_the_host_never_frees_go_with_the_instance(host, model, standard):
    report = run([str(host), *arguments(model, standard), "unfreed", str(CYCLES), "10", step_size(model)])
    warm, end = map(int, report["rss_kib"])
    FIGURES.measure(row(model, standard), "unfreed FMU states, 10 000 cycles", f"RSS +{end - warm} KiB")
    assert end - warm < RSS_LIMIT_KIB, f"resident set grew from {warm} KiB to {end} KiB"
    run(valgrind(str(host), *arguments(model, standard), "unfreed", "20", "10", step_size(model)), timeout=600)


@pytest.mark.parametrize("model", MODELS)
def test_an_overflowing_step_under_the_hosts_floating_point_traps_is_discarded_not_sigfpe(host, model):
    report = run([str(host), *arguments(model), "traps", step_size(model), first_input(model)])
    status = int(report["do_step_status"][0])
    # A model without states may saturate (fmi2OK) where one with states overflows.
    allowed = {0, 2} if not load(model)[0].states else {2}
    assert status in allowed, f"fmi2DoStep returned {status}"
    assert report["traps_after_call"] == ["same"], "the host's floating-point environment was not restored"
    FIGURES.measure(model, "overflow under the host's FP traps", "fmi2Discard, no SIGFPE, traps restored"
                    if status == 2 else "fmi2OK (saturates), no SIGFPE, traps restored")


LONG_RUN_STEPS = 10_000_000
ENERGY_CONSTANT_RTOL = 1e-8  # the bound of tests/physics/test_lagrangian_theory.py over 10 s
# The error-controlled steps are not limited by the 1 ms communication steps: over 10^4 s
# (1000 times the 10 s of that test) the energy drifts about in proportion to the tolerance,
# so the bound of 1e-8 needs a tolerance tighter than the model's default of 1e-8.
LONG_RUN_TOLERANCE = 1e-12


def test_ten_million_steps_of_1_ms_end_at_the_hosts_time_with_the_energy_bounded(host):
    model = "DoubleInvertedPendulum"
    if model not in MODELS:
        pytest.skip(f"{model} is not among the packaged models")
    info = load(model)[0]
    t_vr, u_vr, e_vr = (str(info.by_name(n).value_reference) for n in ("kinetic_energy", "potential_energy", "energy"))
    report = run([str(host), *arguments(model), "longrun", str(LONG_RUN_STEPS), "0.001", t_vr, u_vr, e_vr,
                  first_input(model), str(LONG_RUN_TOLERANCE)], timeout=900)
    host_time, fmu_time = (float.fromhex(v) for v in report["times"])
    assert fmu_time == host_time, f"fmi2LastSuccessfulTime {fmu_time!r}, the host's time {host_time!r}"
    assert abs(host_time - 1e4) < 1e-3, host_time
    e0, drift, max_kinetic, max_potential = map(float, report["energy"])
    scale = max(abs(e0), max_kinetic + max_potential)
    assert max_kinetic > 0.5, "the run is trivial: no energy changed form"
    FIGURES.measure(model, "10^7 steps of 1 ms", f"ends at the host's t = {host_time!r}, "
                    f"energy drift {drift / scale:.1e} of scale")
    assert drift / scale <= ENERGY_CONSTANT_RTOL, f"relative energy drift {drift / scale:.2e} over 10^4 s"
