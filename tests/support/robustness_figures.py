"""Counts of what the robustness suite tried, printed at the end of a pytest run.

Tests add to :data:`FIGURES`; the summary goes to the terminal and to
``target/robustness-figures.md``. The counts are deterministic (seeded): a full run compares
them with the README's section figures:robustness (see ``readme_figures.py``).
"""

from __future__ import annotations

import collections
from pathlib import Path

import readme_figures

REPO_ROOT = Path(__file__).resolve().parents[2]


class Figures:
    """What the suite tried, and what it measured per FMU."""

    COLUMNS = (
        "RSS growth, 10 000 cycles",
        "valgrind memcheck",
        "8 threads stepping at once",
        "heap allocations in 1 000 steps",
        "unfreed FMU states, 10 000 cycles",
        "overflow under the host's FP traps",
        "8 threads under helgrind",
        "10^7 steps of 1 ms",
    )

    def __init__(self):
        self.counts: collections.Counter[str] = collections.Counter()
        self.bad_kinds: collections.Counter[str] = collections.Counter()
        self.per_model: dict[str, dict[str, str]] = collections.defaultdict(dict)

    def add(self, key: str, n: int = 1):
        self.counts[key] += n

    def measure(self, model: str, column: str, value: str):
        assert column in self.COLUMNS, column
        self.per_model[model][column] = value

    def empty(self) -> bool:
        return not (self.counts or self.bad_kinds or self.per_model)

    def measured_markdown(self) -> str:
        """Memory and threads per FMU (RSS varies from run to run): figures:robustness-measured."""
        if not self.per_model:
            return ""
        lines = ["| FMU | " + " | ".join(self.COLUMNS) + " |", "|---" * (len(self.COLUMNS) + 1) + "|"]
        for model, values in sorted(self.per_model.items()):
            lines.append(f"| {model} | " + " | ".join(values.get(col, "-") for col in self.COLUMNS) + " |")
        return "\n".join(lines) + "\n\n" + readme_figures.measured_label() + "\n"

    def markdown(self) -> str:
        return counts_markdown() + "\n" + self.measured_markdown()


FIGURES = Figures()  # FMI 2.0
FIGURES3 = Figures()  # FMI 3.0's counts (its memory and thread measurements are FIGURES' "(FMI 3.0)" rows)

# Per version: its figures, and what makes its unreachable cells unreachable.
VERSIONS = {
    "FMI 2.0": (FIGURES, "stepInProgress, stepCanceled: fmi2DoStep is synchronous"),
    "FMI 3.0": (FIGURES3, "Configuration and Reconfiguration Mode: no structural parameters; Co-Simulation's "
                "Event Mode and Intermediate Update Mode: no event mode, no intermediate update"),
}


def counts_markdown() -> str:
    """What the suite tried, per FMI version: deterministic (seeded), the README's
    figures:robustness."""
    names = list(VERSIONS)
    rows = [
        ("C-API calls tried", lambda f, _u: f"{f.counts['calls']:,}"),
        ("instance lifetimes", lambda f, _u: f"{f.counts['sequences']:,}"),
        ("calls outside the states the standard allows", lambda f, _u: f"{f.counts['illegal calls']:,}"),
        ("seeded random calls, checked against the reference state table", lambda f, _u: f"{f.counts['random calls']:,}"),
        ("function x state cells checked", lambda f, _u: f"{f.counts['cells']:,}"),
        ("cells unreachable by a host", lambda f, u: f"{f.counts['unreachable cells']:,} ({u})"),
        ("bad inputs", lambda f, _u: f"{sum(f.bad_kinds.values()):,} calls of {len(f.bad_kinds)} kinds (listed below)"),
        ("model panics turned into fatal", lambda f, _u: f"{f.counts['model panics caught']:,}"),
        ("crashes", lambda _f, _u: "0 (a crash ends the run: a finished run has none)"),
    ]
    lines = ["| what | " + " | ".join(names) + " |", "|---" * (len(names) + 1) + "|"]
    for label, cell in rows:
        lines.append(f"| {label} | " + " | ".join(cell(VERSIONS[n][0], VERSIONS[n][1]) for n in names) + " |")
    lines.append("")
    for name in names:
        kinds = ", ".join(f"{kind} ({n:,})" for kind, n in sorted(VERSIONS[name][0].bad_kinds.items()))
        lines += [f"Bad inputs by kind, {name}: {kinds}.", ""]
    return "\n".join(lines)


def _empty() -> bool:
    return all(figures.empty() for figures, _unreachable in VERSIONS.values())


def pytest_terminal_summary(terminalreporter):
    if _empty():
        return
    text = FIGURES.markdown()
    terminalreporter.section("robustness figures (README, section Robustness)")
    terminalreporter.write(text)
    target = REPO_ROOT / "target"
    if target.is_dir():
        (target / "robustness-figures.md").write_text(text)


def pytest_sessionfinish(session):
    """In a full run, the README's counts must be this run's (or are rewritten with --update-readme)."""
    if _empty():
        return
    failure = readme_figures.check_or_update("robustness", counts_markdown())
    if readme_figures.mode() == "update" and FIGURES.per_model:
        readme_figures.write("robustness-measured", FIGURES.measured_markdown())
    readme_figures.report(session, failure)
