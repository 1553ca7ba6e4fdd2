"""Shared fixtures: where the packaged FMUs are, and their unpacked contents.

The FMUs are looked up in ``$FMU_DIR`` when it is set, else in
``<repo>/target/fmu/`` (where ``cargo xtask package-fmus`` writes them).
Nothing here is specific to one model: ``fmu_path("Quadrotor")`` works the
same way as ``fmu_path("DoubleInvertedPendulum")``.
"""

from __future__ import annotations

import os
import sys
import zipfile
from pathlib import Path
from typing import Callable

import pytest

# The test files are grouped by purpose (conformance/, physics/, robustness/, systems/); the
# modules they share (hosts, reference solutions, the ctypes binding) live in support/.
sys.path.insert(0, str(Path(__file__).resolve().parent / "support"))

REPO_ROOT = Path(__file__).resolve().parent.parent
DEFAULT_FMU_DIR = REPO_ROOT / "target" / "fmu"
CHECKED_IN_DESCRIPTIONS = REPO_ROOT / "modelDescription"


def _fmu_dir() -> Path:
    env = os.environ.get("FMU_DIR")
    return Path(env).resolve() if env else DEFAULT_FMU_DIR


def locate_fmu(model: str) -> Path:
    """Path of ``<model>.fmu``; fails the test with a hint when it is missing."""
    directory = _fmu_dir()
    path = directory / f"{model}.fmu"
    if not path.is_file():
        where = "$FMU_DIR" if os.environ.get("FMU_DIR") else "<repo>/target/fmu"
        pytest.fail(
            f"{path} not found ({where}). Build the FMUs first with "
            f"`cargo xtask package-fmus` (from {REPO_ROOT}), or point FMU_DIR "
            f"at a folder holding {model}.fmu.",
            pytrace=False,
        )
    return path


@pytest.fixture(scope="session")
def repo_root() -> Path:
    return REPO_ROOT


@pytest.fixture(scope="session")
def fmu_path() -> Callable[[str], Path]:
    """Factory: ``fmu_path("DoubleInvertedPendulum")`` -> path of the packaged FMU."""
    return locate_fmu


@pytest.fixture(scope="session")
def unpacked_fmu(tmp_path_factory) -> Callable[[str], Path]:
    """Factory: extracts ``<model>.fmu`` once per session, returns the folder."""
    cache: dict[str, Path] = {}

    def unpack(model: str) -> Path:
        if model not in cache:
            target = tmp_path_factory.mktemp(f"{model}_unpacked")
            with zipfile.ZipFile(locate_fmu(model)) as archive:
                archive.extractall(target)
            cache[model] = target
        return cache[model]

    return unpack


@pytest.fixture(scope="session")
def checked_in_description() -> Callable[[str], Path]:
    """Factory: path of the checked-in ``modelDescription/<model>.xml``."""

    def path(model: str) -> Path:
        return CHECKED_IN_DESCRIPTIONS / f"{model}.xml"

    return path


def packaged_models() -> list[str]:
    """The model names of every ``.fmu`` in the FMU folder, for tests that run on all of them."""
    return sorted(path.stem for path in _fmu_dir().glob("*.fmu"))


# The robustness suite counts what it tried and prints it at the end of the run; in a full run
# both plugins compare the figures they collected with the README (readme_figures.py).
pytest_plugins = ["readme_figures", "robustness_figures"]

# Rust crates and C sources that live beside the Python tests: nothing for pytest to collect.
collect_ignore = ["fmu-host", "models", "fuzz", "robustness/c_host", "support"]
