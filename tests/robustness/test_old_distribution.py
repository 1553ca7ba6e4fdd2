"""The packaged FMUs inside an older Linux distribution, not only by inspection of their
symbol versions: every FMU is loaded and stepped 10 s inside a minimal Debian 11 root
(glibc 2.31, older than the 2.34 a plain `cargo build` here needs) by the C host
`c_host/stress_host.c`, compiled for glibc 2.17 with `zig cc`, and its trajectory is
compared with the same host run on this machine:

- bit for bit, with the results of the libm calls (sin, cos, sincos, pow, atan, atan2)
  recorded here and replayed there (`c_host/libm_replay.c`, preloaded): the FMU's own code
  computes exactly the same inside the old distribution;
- with the distribution's own libm: bit for bit when that libm returned the same results for
  every call, else within 1e-9 of max(1, |value|) (two glibc releases may round a libm result
  differently in the last bit; the test counts those results).

`cargo xtask test` builds the roots once with debootstrap (`build-fmu/src/old_distro.rs`)
and passes them in `OLD_DISTRO_ROOTS` ("suite=path,..."), or the reason it could not
(not root) in `OLD_DISTRO_SKIP`; the tests then skip with that reason.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import struct
import tempfile
from pathlib import Path

import pytest

from conftest import packaged_models
from packaged import load, load_test_model
from conftest import REPO_ROOT
from test_resources import compile_host

MODELS = packaged_models()
STEPS = 1000
STEP = 0.01  # 10 s
# The glibc of Rust's std as a plain `cargo build` links it on this machine.
NATIVE_BUILD_GLIBC = (2, 34)
# Bound on |value here - value there| / max(1, |value here|) with the distribution's own libm.
LIBM_BOUND = 1e-9
SHIM_SOURCE = Path(__file__).parent / "c_host" / "libm_replay.c"
ZIG_TARGET = ["-target", "x86_64-linux-gnu.2.17"]


def roots() -> list[tuple[str, Path]]:
    if reason := os.environ.get("OLD_DISTRO_SKIP"):
        return [pytest.param(None, marks=pytest.mark.skip(reason=reason), id="skipped")]
    listed = os.environ.get("OLD_DISTRO_ROOTS", "")
    if not listed:
        reason = "OLD_DISTRO_ROOTS is not set: `cargo xtask test` builds the Debian roots and sets it"
        return [pytest.param(None, marks=pytest.mark.skip(reason=reason), id="skipped")]
    pairs = [item.split("=", 1) for item in listed.split(",")]
    return [pytest.param((suite, Path(path)), id=suite) for suite, path in pairs]


def zig() -> str:
    path = os.environ.get("ZIG")
    if not path:
        pytest.fail("ZIG is not set: `cargo xtask test` passes the Zig it builds the FMUs with", pytrace=False)
    return path


@pytest.fixture(scope="module")
def host(tmp_path_factory) -> Path:
    return compile_host(tmp_path_factory.mktemp("c_host_2_17") / "stress_host", compiler=[zig(), "cc", *ZIG_TARGET])


@pytest.fixture(scope="module")
def shim(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("c_host_2_17") / "libm_replay.so"
    subprocess.run([zig(), "cc", *ZIG_TARGET, "-O2", "-std=c11", "-Wall", "-Wextra", "-Werror", "-fno-builtin",
                    "-shared", "-fPIC", str(SHIM_SOURCE), "-ldl", "-o", str(out)],
                   check=True, capture_output=True, text=True)
    return out


@pytest.fixture(scope="module", params=roots())
def system(request, host, shim):
    """(root, folder inside the root holding the host, the shim and the libraries, suite)."""
    suite, root = request.param
    work = Path(tempfile.mkdtemp(prefix="fmu-rs-", dir=root / "tmp"))
    shutil.copy2(host, work / "stress_host")
    shutil.copy2(shim, work / "libm_replay.so")
    figures_file(root).write_text(f"libm results and trajectories inside {suite} against this machine "
                                  f"(tests/robustness/test_old_distribution.py)\n\n| FMU | libm calls | libm results that differ "
                                  f"| trajectory with {suite}'s libm: max difference / max(1, abs value) |\n"
                                  "|---|---:|---|---|\n")
    yield root, work, suite
    shutil.rmtree(work)


def inside(root: Path, path: Path) -> str:
    return "/" + str(path.relative_to(root))


def checked(name: str, command: list[str], **options) -> subprocess.CompletedProcess:
    done = subprocess.run(command, capture_output=True, text=True, timeout=300, **options)
    assert done.returncode == 0, f"{name} run exited with {done.returncode}:\n{done.stderr[-4000:]}"
    return done


def run_both(root: Path, work: Path, host: Path, library: Path, arguments: list[str]):
    """The host on this machine and inside the root, on the same library and arguments."""
    copy = work / library.name
    shutil.copy2(library, copy)
    native = checked("native", [str(host), str(library), *arguments])
    chrooted = checked("chroot", ["chroot", str(root), inside(root, work / "stress_host"), inside(root, copy),
                                  *arguments])
    return native, chrooted


def values(output: str) -> list[list[float]]:
    rows = [line.split()[1:] for line in output.splitlines() if line[:1].isdigit()]
    return [[struct.unpack(">d", bytes.fromhex(bits))[0] for bits in row] for row in rows]


def figures_file(root: Path) -> Path:
    return REPO_ROOT / "target" / f"old-distribution-{root.name}.md"


def test_the_root_has_an_older_glibc_than_a_native_build_needs(system):
    root, _, suite = system
    banner = subprocess.run(["chroot", str(root), "/lib/x86_64-linux-gnu/libc.so.6"],
                            capture_output=True, text=True, timeout=60).stdout
    found = re.search(r"release version (\d+)\.(\d+)", banner)
    assert found, f"no glibc version in {banner!r}"
    version = (int(found.group(1)), int(found.group(2)))
    assert version < NATIVE_BUILD_GLIBC, f"{suite} has glibc {version}: the test would prove nothing"


@pytest.mark.parametrize("model", MODELS)
def test_fmu_steps_10_s_inside_the_old_distribution_as_on_this_machine(system, host, model):
    root, work, suite = system
    info, _ = load(model)
    vrs = ",".join(str(v.value_reference) for v in info.of_type("Real"))
    arguments = [info.guid, vrs, "trajectory", str(STEPS), str(STEP)]
    copy = work / info.library.name
    shutil.copy2(info.library, copy)
    recording = work / f"{model}.libm"
    here = checked("native", [str(host), str(info.library), *arguments],
                   env={**os.environ, "LD_PRELOAD": str(work / "libm_replay.so"), "LIBM_REPLAY": f"record:{recording}"})
    lines = here.stdout.splitlines()
    assert len([line for line in lines if line[:1].isdigit()]) == STEPS, here.stdout[-2000:]
    assert "unexpected_error_lines 0" in lines
    program = [inside(root, work / "stress_host"), inside(root, copy), *arguments]
    replayed = checked("chroot, libm replayed", ["chroot", str(root), "/usr/bin/env",
                                                 f"LD_PRELOAD={inside(root, work / 'libm_replay.so')}",
                                                 f"LIBM_REPLAY=replay:{inside(root, recording)}", *program])
    assert replayed.stdout == here.stdout, f"{model}: with the same libm results the trajectory inside {suite} differs"
    summary = re.search(r"libm_replay: (\d+) calls, (\d+) results differ .*", replayed.stderr)
    assert summary, replayed.stderr
    calls, differing = int(summary.group(1)), int(summary.group(2))
    own = checked("chroot", ["chroot", str(root), *program])
    worst = max((abs(a - b) / max(1.0, abs(a)) for row_here, row_there in zip(values(here.stdout), values(own.stdout))
                 for a, b in zip(row_here, row_there)), default=0.0)
    with figures_file(root).open("a") as figures:
        figures.write(f"| {model} | {calls} | {summary.group(0).split('(', 1)[-1].rstrip(')')} | "
                      f"{'bitwise equal' if own.stdout == here.stdout else f'{worst:.1e}'} |\n")
    if differing == 0:
        assert own.stdout == here.stdout, f"{model}: same libm results, yet the trajectory inside {suite} differs"
    else:
        assert len(own.stdout.splitlines()) == len(lines)
        assert worst <= LIBM_BOUND, f"{model}: {differing} libm results differ and the trajectory by {worst:.1e}"


def test_a_panic_in_the_model_becomes_fmi2fatal_inside_the_old_distribution(system, host):
    """The unwinder linked into the library (Zig's, in place of libgcc_s) catches the panic there too."""
    root, work, suite = system
    info, _ = load_test_model("PanicProbe")
    panic_in = info.by_name("panic_in").value_reference
    vrs = ",".join(str(v.value_reference) for v in info.of_type("Real"))
    native, chrooted = run_both(root, work, host, info.library,
                                [info.guid, vrs, "trajectory", "10", str(STEP), str(panic_in), "13"])
    for name, done in (("native", native), ("chroot", chrooted)):
        assert "step 0 status 4" in done.stdout.splitlines(), f"{name}: {done.stdout}"  # fmi2Fatal
        assert "derivatives panicked on request" in done.stderr, f"{name}: {done.stderr}"
    assert chrooted.stdout == native.stdout
