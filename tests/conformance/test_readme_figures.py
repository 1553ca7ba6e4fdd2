"""The README's deterministic figures are what the code produces now.

The accuracy table (RHS evaluations and achieved errors of the FMU's solvers and of scipy on
the scenarios of ``solver_cases.py``) is recomputed here and compared with the README's
section figures:accuracy; the robustness counts and the closed-loop results are compared at
the end of a full run by the plugins in ``robustness_figures.py`` and ``readme_figures.py``.
``cargo xtask test --update-readme`` rewrites them all.
"""

from __future__ import annotations

import bench_solvers
import readme_figures
from conftest import locate_fmu


def test_readme_accuracy_table_and_error_ratios_are_what_the_fmus_and_scipy_produce_now():
    fmu_dir = locate_fmu("DoubleInvertedPendulum").parent
    rows = bench_solvers.measure(fmu_dir, repeats=1)
    failures = [
        message
        for name, body in (
            ("accuracy", bench_solvers.accuracy_table(rows)),
            ("accuracy-ratios", bench_solvers.error_ratios(rows)),
        )
        if (message := readme_figures.compare(name, body)) is not None
    ]
    assert not failures, "\n\n".join(failures)


def test_a_changed_figure_in_a_section_is_found_and_a_rewrite_keeps_the_rest_of_the_readme(tmp_path):
    readme = tmp_path / "README.md"
    text = "intro\n<!-- figures:demo (note) -->\n| a | 611 |\n<!-- /figures:demo -->\noutro\n"
    readme.write_text(text)
    assert readme_figures.difference("demo", "| a | 611 |\n", readme) is None
    diff = readme_figures.difference("demo", "| a | 612 |\n", readme)
    assert diff is not None and "-| a | 611 |" in diff and "+| a | 612 |" in diff
    readme_figures.write("demo", "| a | 612 |", readme)
    assert readme.read_text() == text.replace("611", "612")
    assert readme_figures.difference("missing", "x", readme) == "README.md has no section figures:missing"


def test_every_generated_section_of_the_readme_has_a_writer():
    """A section nothing writes would go stale silently."""
    written = {"accuracy", "accuracy-ratios", "accuracy-wall-times", "closed-loops", "robustness",
               "robustness-measured", "fuzzing",
               # examples/sweep_studies.py --update-readme, cargo xtask bench --update-readme
               "sweep-monte-carlo", "sweep-region-of-attraction", "sweep-throughput",
               # cargo xtask bench --update-readme (bench.rs, tests/support/bench_host_loop.py)
               "bench-host-loop", "bench-native-stepping", "bench-runtime-share", "bench-native-lifecycle"}
    present = set(readme_figures.sections(readme_figures.README.read_text()))
    assert present == written, f"sections without a writer: {present - written}; missing: {written - present}"
