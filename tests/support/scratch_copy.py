"""A scratch copy of this repository for the exporter's tests, so that `cargo xtask new-model`
and the README's commands run as a user runs them without touching the checkout.

The copy lives in `<target>/exporter/repo` (the working tree's files, `git ls-files` with the
untracked ones, mtimes kept so that a second run rebuilds little); its `target` is
`<target>/exporter/target`, which every scratch build shares (the copy's, `cargo install` of
cargo-fmu, the crate outside the repository), so that the dependencies compile once. Its
`target/tools` (cargo-zigbuild, Zig) and `target/venv` are the checkout's (links); the copy's
`cargo xtask venv` points the environment's `fmu_sweep.pth` at the copy: it is pointed back
when the tests end.

Before the first scratch build, the compiled crates.io dependencies (nalgebra, num-dual, clap,
syn, ...) are copied from the checkout's target into the scratch target (`copy_registry_builds`),
so that the scratch builds compile only the workspace's own crates: a crates.io package is the
same source at the same path for both, so cargo takes the copied build as fresh. The
workspace's crates are never copied: cargo keeps a crate fresh across a moved workspace, and
build-fmu's `env!("CARGO_MANIFEST_DIR")` would then still name the checkout.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from conftest import REPO_ROOT

TARGET = Path(os.environ.get("CARGO_TARGET_DIR") or REPO_ROOT / "target")
SCRATCH = TARGET / "exporter"
VENV = Path(sys.prefix)

# What the outer cargo and pytest runs put into the environment, which a user's shell has not.
OUTER = ("CARGO_TARGET_DIR", "FMU_DIR", "FMU_TEST_DIR", "SSP_DIR", "README_FIGURES", "CARGO_MANIFEST_DIR",
         "CARGO_PKG_NAME", "CARGO_PRIMARY_PACKAGE", "RUSTFLAGS")


def user_environment(**extra: str) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in OUTER and not k.startswith("CARGO_PKG_")}
    env.update(extra)
    return env


@dataclass
class Scratch:
    root: Path
    target: Path
    timings: list[tuple[str, float]] = field(default_factory=list)

    def run(self, *args: str, cwd: Path | None = None, env: dict[str, str] | None = None,
            check: bool = True, timeout: float = 1800) -> subprocess.CompletedProcess:
        started = time.monotonic()
        result = subprocess.run(list(args), cwd=cwd or self.root, env=env or user_environment(),
                                capture_output=True, text=True, timeout=timeout)
        self.timings.append((" ".join(args), time.monotonic() - started))
        if check and result.returncode != 0:
            pytest.fail(f"{' '.join(args)} exited with {result.returncode}:\n{result.stdout}\n{result.stderr}",
                        pytrace=False)
        return result

    def xtask(self, *args: str, check: bool = True) -> subprocess.CompletedProcess:
        return self.run("cargo", "xtask", *args, check=check)


def tracked_files(root: Path) -> list[str]:
    listed = subprocess.run(["git", "ls-files", "-co", "--exclude-standard", "-z"], cwd=root,
                            capture_output=True, check=True).stdout.decode()
    return [f for f in listed.split("\0") if f and not f.startswith("target/") and (root / f).is_file()]


def registry_packages(lock: Path) -> set[str]:
    """The packages of `Cargo.lock` that come from a registry (a `source`), not the workspace."""
    with lock.open("rb") as f:
        return {p["name"] for p in tomllib.load(f)["package"] if "source" in p}


def copy_registry_builds(source: Path, destination: Path, packages: set[str]) -> None:
    """Copies the compiled units of `packages` from each profile folder of the target `source`
    (`debug`, `runner`, `release`, `<triple>/release`, ...) into the same place under
    `destination`, leaving what is there alone. A unit is a
    `.fingerprint/<package>-<hash>` folder with its `build/<package>-<hash>` folder and its
    `deps/*-<hash>.*` files. The fuzz builds (other flags) and the scratch itself are skipped."""
    skipped = {"exporter", "fuzz", "fuzz-asan", "tools", "venv"}
    fingerprints = [f for f in [*source.glob("*/.fingerprint"), *source.glob("*/*/.fingerprint")]
                    if f.relative_to(source).parts[0] not in skipped]
    for fingerprint in fingerprints:
        profile = fingerprint.parent
        into = destination / profile.relative_to(source)
        hashes = set()
        for unit in fingerprint.iterdir():
            package, _, unit_hash = unit.name.rpartition("-")
            if package not in packages:
                continue
            hashes.add(unit_hash)
            for folder in (unit, profile / "build" / unit.name):
                if folder.is_dir() and not (into / folder.relative_to(profile)).exists():
                    shutil.copytree(folder, into / folder.relative_to(profile), symlinks=True)
        deps = profile / "deps"
        if deps.is_dir():
            (into / "deps").mkdir(parents=True, exist_ok=True)
            for artefact in deps.iterdir():
                if artefact.name.split(".")[0].rpartition("-")[2] in hashes and not (into / "deps" / artefact.name).exists():
                    shutil.copy2(artefact, into / "deps" / artefact.name)


def copy_repository(destination: Path) -> None:
    if destination.exists():
        shutil.rmtree(destination)
    for name in tracked_files(REPO_ROOT):
        (destination / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(REPO_ROOT / name, destination / name)


@pytest.fixture(scope="session")
def scratch():
    target = SCRATCH / "target"
    target.mkdir(parents=True, exist_ok=True)
    root = SCRATCH / "repo"
    copy_repository(root)
    (root / "target").symlink_to(target, target_is_directory=True)
    copy_registry_builds(TARGET, target, registry_packages(root / "Cargo.lock"))
    # The environment and the pinned tools of the glibc 2.17 build are the checkout's.
    for link, real in [(target / "venv", VENV), (target / "tools", TARGET / "tools")]:
        if link.is_symlink():
            link.unlink()
        if real.is_dir() and not link.exists():
            link.symlink_to(real, target_is_directory=True)
    pth = Path(subprocess.run([sys.executable, "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"],
                              capture_output=True, text=True, check=True).stdout.strip()) / "fmu_sweep.pth"
    before = pth.read_text() if pth.exists() else None
    try:
        yield Scratch(root=root, target=target)
    finally:
        if before is not None:
            pth.write_text(before)
