"""Third-party hosts and checkers as the tests drive them, the same for every FMU:
fmutool's command line, the dynamic symbol table, and libcosim in a separate process
(``libcosim_driver.py``) with its log searched for error-level lines."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

from fmi2_ctypes import PROTOTYPES

# The 44 functions, named as in the official fmi2FunctionTypes.h (fmi2_ctypes reads it).
FMI2_FUNCTIONS = list(PROTOTYPES)

ANSI = re.compile(r"\x1b\[[0-9;]*m")


def require_tool(name: str, debian_package: str) -> str:
    """The path of a command-line tool a test needs; without it the test fails (never skips)."""
    found = shutil.which(name)
    if found is None:
        import pytest

        pytest.fail(f"`{name}` is not installed, and this test needs it (Debian: apt-get install {debian_package})",
                    pytrace=False)
    return found


def defined_dynamic_symbols(library: Path) -> set[str]:
    """The functions the library itself defines in its dynamic symbol table."""
    nm = require_tool("nm", "binutils")
    listing = subprocess.run(
        [nm, "-D", "--defined-only", str(library)], capture_output=True, text=True, check=True
    ).stdout
    symbols = set()
    for line in listing.splitlines():
        parts = line.split()
        # "<address> <type> <name>"; functions are of type T (or W, i for ifuncs).
        if len(parts) == 3 and parts[1] in ("T", "W", "i"):
            symbols.add(parts[2].split("@")[0])
    return symbols


def fmutool() -> list[str]:
    script = Path(sys.executable).with_name("fmutool")
    if script.is_file():
        return [str(script)]
    found = shutil.which("fmutool")
    if found:
        return [found]
    return [sys.executable, "-c", "from fmu_manipulation_toolbox.cli.fmutool import fmutool; fmutool()"]


# libcosim logs through Boost.Log as "[timestamp] [thread] [level]   message";
# messages that the FMU sends to its logger callback read
# "[FMI status=<status>, category=<category>] message".
_LOG_LEVEL = re.compile(r"^\[[^\]]*\]\s+\[[^\]]*\]\s+\[(trace|debug|info|warning|error|fatal)\]")


def is_error_log_line(line: str) -> bool:
    """An error-level line: level error/fatal, an FMU message with status
    error/fatal, or the word "error"/"fatal" anywhere except in trace/debug
    lines (those echo FMI call names and file paths, never a failure) -- so a
    C++ exception text or a Python traceback is caught too."""
    level = _LOG_LEVEL.match(line)
    if level and level.group(1) in ("error", "fatal"):
        return True
    if re.search(r"status=(error|fatal)", line, re.IGNORECASE):
        return True
    if level and level.group(1) in ("trace", "debug"):
        return False
    return re.search(r"error|fatal", line, re.IGNORECASE) is not None


@dataclass
class LibcosimRun:
    returncode: int
    log_lines: list[str]
    error_lines: list[str]
    result: dict | None

    def last_values(self) -> dict[int, float]:
        assert self.result is not None
        return {int(vr): v for vr, v in self.result["last_values"].items()}


def run_libcosim(fmu: Path, workdir: Path, step_ns: int, stop_ns: int,
                 initial: dict[int, float], outputs: list[int]) -> LibcosimRun:
    """One FMU in libcosim, in its own process so that all of libcosim's log is captured."""
    driver = Path(__file__).with_name("libcosim_driver.py")
    run = subprocess.run(
        [sys.executable, str(driver), str(fmu), str(step_ns), str(stop_ns),
         json.dumps({str(vr): v for vr, v in initial.items()}), json.dumps(outputs)],
        capture_output=True, text=True, timeout=600, cwd=workdir,
    )
    lines = (run.stdout + run.stderr).splitlines()
    results = [line for line in lines if line.startswith("LIBCOSIM_RESULT ")]
    log_lines = [line for line in lines if not line.startswith("LIBCOSIM_RESULT ")]
    result = json.loads(results[0].removeprefix("LIBCOSIM_RESULT ")) if len(results) == 1 else None
    return LibcosimRun(run.returncode, log_lines, [line for line in log_lines if is_error_log_line(line)], result)
