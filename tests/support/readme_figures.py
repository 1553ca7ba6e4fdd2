"""The README's generated figures: marked sections that the code which measures them writes.

A section stands between ``<!-- figures:NAME ... -->`` and ``<!-- /figures:NAME -->`` lines.
Deterministic figures (evaluation counts, achieved errors, robustness counts, closed-loop
results) are compared with the README by the test run and fail it when they differ; wall
times and memory figures go to sections of their own, labelled with machine and date, and
are only written.

``README_FIGURES`` in the environment says what a test run does with them: ``check`` (the
default of ``cargo xtask test``), ``update`` (``cargo xtask test --update-readme``), or unset
(a partial run, ``pytest -k ...``: nothing is compared, since the counts are of what ran).

    python tests/support/readme_figures.py write NAME FILE   # a section from a file
"""

from __future__ import annotations

import datetime
import difflib
import os
import platform
import re
import sys
from pathlib import Path

README = Path(__file__).resolve().parents[2] / "README.md"
UPDATE_HINT = "run `cargo xtask test --update-readme` and commit README.md"

_SECTION = re.compile(
    r"(?P<open><!-- figures:(?P<name>[\w-]+)\b[^\n]*-->\n)(?P<body>.*?)(?P<close><!-- /figures:(?P=name) -->)",
    re.S,
)


def mode() -> str | None:
    """``check``, ``update`` or ``None`` (compare nothing)."""
    value = os.environ.get("README_FIGURES") or None
    if value not in (None, "check", "update"):
        raise ValueError(f"README_FIGURES={value!r}: expected check or update")
    return value


def sections(text: str) -> dict[str, str]:
    return {m["name"]: m["body"] for m in _SECTION.finditer(text)}


def replace(text: str, name: str, body: str) -> str:
    body = body if body.endswith("\n") else body + "\n"
    found = [m for m in _SECTION.finditer(text) if m["name"] == name]
    if len(found) != 1:
        raise KeyError(f"README.md has {len(found)} sections figures:{name}, expected exactly one")
    m = found[0]
    return text[: m.start("body")] + body + text[m.end("body") :]


def measured_label() -> str:
    """What wall-time and memory figures are labelled with: the machine and the day."""
    return (
        f"Measured on {platform.node() or 'an unnamed machine'} ({os.cpu_count()} cores, "
        f"{platform.machine()}, Python {platform.python_version()}) on {datetime.date.today().isoformat()}; "
        "wall times vary from run to run."
    )


def write(name: str, body: str, readme: Path = README) -> None:
    readme.write_text(replace(readme.read_text(), name, body))


def difference(name: str, body: str, readme: Path = README) -> str | None:
    """``None`` when the README's section is ``body``, else a unified diff (README -> now)."""
    body = body if body.endswith("\n") else body + "\n"
    current = sections(readme.read_text()).get(name)
    if current is None:
        return f"README.md has no section figures:{name}"
    if current == body:
        return None
    diff = difflib.unified_diff(
        current.splitlines(), body.splitlines(), f"README.md figures:{name}", "this run", lineterm="", n=1
    )
    return "\n".join(diff)


def check_or_update(name: str, body: str) -> str | None:
    """What the test run does with a deterministic section: a failure message, or ``None``."""
    action = mode()
    if action == "update":
        write(name, body)
        return None
    if action == "check":
        diff = difference(name, body)
        if diff is not None:
            return f"README.md's figures:{name} differ from what the code produces now ({UPDATE_HINT}):\n{diff}"
    return None


def compare(name: str, body: str) -> str | None:
    """For figures a test computes itself: rewritten in update mode, else compared."""
    if mode() == "update":
        write(name, body)
        return None
    diff = difference(name, body)
    return None if diff is None else f"README.md's figures:{name} differ from what the code produces now ({UPDATE_HINT}):\n{diff}"


# Rows that tests record for a section assembled at the end of the session: section ->
# (header, {key: row}).
RECORDED: dict[str, tuple[str, dict[tuple, str]]] = {}


def record(section: str, header: str, key: tuple, row: str) -> None:
    """A table row of a section that several tests fill (``| a | b |``, keyed for sorting)."""
    RECORDED.setdefault(section, (header, {}))[1][key] = row


def report(session, failure: str | None) -> None:
    """A failed comparison fails the pytest session, with its diff in the terminal."""
    if failure is None:
        return
    reporter = session.config.pluginmanager.get_plugin("terminalreporter")
    if reporter is not None:
        reporter.write_sep("=", "stale README figures", red=True)
        reporter.write_line(failure)
    session.exitstatus = 1


def pytest_sessionfinish(session):
    if mode() is None:
        return
    for section, (header, rows) in sorted(RECORDED.items()):
        body = header + "\n" + "\n".join(rows[key] for key in sorted(rows)) + "\n"
        report(session, check_or_update(section, body))


def main(argv: list[str]) -> int:
    if len(argv) != 3 or argv[0] != "write":
        print(__doc__.strip().splitlines()[-1].strip(), file=sys.stderr)
        return 2
    write(argv[1], Path(argv[2]).read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
