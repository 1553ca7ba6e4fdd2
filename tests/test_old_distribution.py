"""The packaged FMUs inside an older Linux distribution, not only by inspection of their
symbol versions: every FMU is loaded and stepped inside a minimal Debian 11 root (glibc
2.31, older than the 2.34 a plain `cargo build` here needs) by the C host
`c_host/stress_host.c`, compiled for glibc 2.17 with `zig cc`, and its trajectory is
compared bit for bit with the same host run on this machine.

`cargo xtask test` builds the roots once with debootstrap (`build-fmu/src/old_distro.rs`)
and passes them in `OLD_DISTRO_ROOTS` ("suite=path,..."), or the reason it could not
(not root) in `OLD_DISTRO_SKIP`; the tests then skip with that reason.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

import pytest

from conftest import packaged_models
from packaged import load, load_test_model
from test_resources import compile_host

MODELS = packaged_models()
STEPS = 1000
STEP = 0.01  # 10 s
# The glibc of Rust's std as a plain `cargo build` links it on this machine.
NATIVE_BUILD_GLIBC = (2, 34)


def roots() -> list[tuple[str, Path]]:
    if reason := os.environ.get("OLD_DISTRO_SKIP"):
        return [pytest.param(None, marks=pytest.mark.skip(reason=reason), id="skipped")]
    listed = os.environ.get("OLD_DISTRO_ROOTS", "")
    if not listed:
        reason = "OLD_DISTRO_ROOTS is not set: `cargo xtask test` builds the Debian roots and sets it"
        return [pytest.param(None, marks=pytest.mark.skip(reason=reason), id="skipped")]
    pairs = [item.split("=", 1) for item in listed.split(",")]
    return [pytest.param((suite, Path(path)), id=suite) for suite, path in pairs]


@pytest.fixture(scope="module")
def host(tmp_path_factory) -> Path:
    zig = os.environ.get("ZIG")
    if not zig:
        pytest.fail("ZIG is not set: `cargo xtask test` passes the Zig it builds the FMUs with", pytrace=False)
    return compile_host(tmp_path_factory.mktemp("c_host_2_17") / "stress_host",
                        compiler=[zig, "cc", "-target", "x86_64-linux-gnu.2.17"])


@pytest.fixture(scope="module", params=roots())
def system(request, host):
    """(root, folder inside the root holding the host and the libraries, suite)."""
    suite, root = request.param
    work = Path(tempfile.mkdtemp(prefix="fmu-rs-", dir=root / "tmp"))
    shutil.copy2(host, work / "stress_host")
    yield root, work, suite
    shutil.rmtree(work)


def inside(root: Path, path: Path) -> str:
    return "/" + str(path.relative_to(root))


def run_both(root: Path, work: Path, host: Path, library: Path, arguments: list[str]):
    """The host on this machine and inside the root, on the same library and arguments."""
    copy = work / library.name
    shutil.copy2(library, copy)
    native = subprocess.run([str(host), str(library), *arguments], capture_output=True, text=True, timeout=300)
    chrooted = subprocess.run(["chroot", str(root), inside(root, work / "stress_host"), inside(root, copy),
                               *arguments], capture_output=True, text=True, timeout=300)
    for name, done in (("native", native), ("chroot", chrooted)):
        assert done.returncode == 0, f"{name} run exited with {done.returncode}:\n{done.stderr[-4000:]}"
    return native, chrooted


def test_the_root_has_an_older_glibc_than_a_native_build_needs(system):
    root, _, suite = system
    banner = subprocess.run(["chroot", str(root), "/lib/x86_64-linux-gnu/libc.so.6"],
                            capture_output=True, text=True, timeout=60).stdout
    found = re.search(r"release version (\d+)\.(\d+)", banner)
    assert found, f"no glibc version in {banner!r}"
    version = (int(found.group(1)), int(found.group(2)))
    assert version < NATIVE_BUILD_GLIBC, f"{suite} has glibc {version}: the test would prove nothing"


@pytest.mark.parametrize("model", MODELS)
def test_fmu_steps_10_s_inside_the_old_distribution_bitwise_as_on_this_machine(system, host, model):
    root, work, suite = system
    info, _ = load(model)
    vrs = ",".join(str(v.value_reference) for v in info.of_type("Real"))
    native, chrooted = run_both(root, work, host, info.library,
                                [info.guid, vrs, "trajectory", str(STEPS), str(STEP)])
    lines = native.stdout.splitlines()
    assert len([line for line in lines if line[:1].isdigit()]) == STEPS, native.stdout[-2000:]
    assert "unexpected_error_lines 0" in lines
    assert chrooted.stdout == native.stdout, f"{model}: the trajectory inside {suite} differs from this machine's"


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
