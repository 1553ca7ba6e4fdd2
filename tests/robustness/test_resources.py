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
"""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

import hosts
from conftest import packaged_models
from packaged import load
from robustness_figures import FIGURES

MODELS = packaged_models()
HOST_SOURCE = Path(__file__).parent / "c_host" / "stress_host.c"
CYCLES = 10_000
RSS_LIMIT_KIB = 1024
THREADS = 8
STEPS = 2_000


def fmi_headers() -> Path:
    import fmpy

    return Path(fmpy.__file__).parent / "c-code"


def compile_host(out: Path, *extra: str, compiler: list[str] | None = None) -> Path:
    compiler = compiler or [os.environ.get("CC") or hosts.require_tool("cc", "gcc")]
    command = [*compiler, "-O2", "-g", "-std=c11", "-Wall", "-Wextra", "-Werror", "-pthread", *extra,
               f"-I{fmi_headers()}", str(HOST_SOURCE), "-ldl", "-o", str(out)]
    subprocess.run(command, check=True, capture_output=True, text=True)
    return out


@pytest.fixture(scope="module")
def host(tmp_path_factory) -> Path:
    return compile_host(tmp_path_factory.mktemp("c_host") / "stress_host")


@pytest.fixture(scope="module")
def counting_host(tmp_path_factory) -> Path:
    return compile_host(tmp_path_factory.mktemp("c_host") / "stress_host_alloc", "-rdynamic", "-DCOUNT_ALLOCATIONS")


def arguments(model: str) -> list[str]:
    info, _ = load(model)
    vrs = ",".join(str(v.value_reference) for v in info.of_type("Real"))
    return [str(info.library), info.guid, vrs]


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


@pytest.mark.parametrize("model", MODELS)
def test_10000_cycles_grow_the_resident_set_by_less_than_1_mib(host, model):
    report = run([str(host), *arguments(model), "cycles", str(CYCLES), "10", step_size(model)])
    warm, end = map(int, report["rss_kib"])
    FIGURES.measure(model, "RSS growth, 10 000 cycles", f"{end - warm} KiB")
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


@pytest.mark.parametrize("model", MODELS)
def test_8_threads_stepping_at_once_give_bitwise_the_trajectories_of_one_thread(host, model):
    report = run([str(host), *arguments(model), "threads", str(THREADS), str(STEPS), step_size(model), first_input(model)])
    assert report["mismatches"] == ["0"]
    if first_input(model) != "-":
        # Each thread has its own input, so a mix-up between instances would show.
        assert report["distinct_trajectories"] == [str(THREADS)]
    FIGURES.measure(model, "8 threads stepping at once", f"{STEPS:,} steps each, bitwise equal to one thread")


@pytest.mark.parametrize("model", MODELS)
def test_an_instance_created_stepped_and_freed_on_three_threads_works(host, model):
    assert run([str(host), *arguments(model), "handoff", "500", step_size(model)])["mismatches"] == ["0"]


@pytest.mark.parametrize("model", MODELS)
def test_do_step_allocates_no_heap_memory(counting_host, model):
    report = run([str(counting_host), *arguments(model), "noalloc", "1000", step_size(model)])
    assert int(report["allocations_in_instantiate"][0]) > 0, "the counting wrappers are not reached"
    assert report["allocations_in_do_step"] == ["0"]
    FIGURES.measure(model, "heap allocations in 1 000 fmi2DoStep", report["allocations_in_do_step"][0])
