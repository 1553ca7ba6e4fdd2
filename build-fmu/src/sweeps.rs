//! The sweep runner `python/fmu_sweep` in the project's Python environment, and its line in
//! `cargo xtask bench`.
//!
//! The package is pure Python and lives in the repository, so it is put on the
//! environment's path with a `.pth` file (what an editable install does, without a build
//! backend to fetch): `target/venv/bin/python -m fmu_sweep` runs the checkout's code.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::test_runner::run_command;

/// Writes `<site-packages>/fmu_sweep.pth` naming `<root>/python`; returns `python`.
pub(crate) fn install(root: &Path, python: PathBuf) -> Result<PathBuf, String> {
    let output = Command::new(&python)
        .args([
            "-c",
            "import sysconfig; print(sysconfig.get_path('purelib'))",
        ])
        .output()
        .map_err(|e| format!("{}: could not start: {e}", python.display()))?;
    if !output.status.success() {
        return Err(format!("{}: no site-packages directory", python.display()));
    }
    let site = PathBuf::from(String::from_utf8_lossy(&output.stdout).trim());
    let line = format!("{}\n", root.join("python").display());
    let pth = site.join("fmu_sweep.pth");
    if std::fs::read_to_string(&pth).ok().as_deref() != Some(line.as_str()) {
        std::fs::write(&pth, line).map_err(|e| format!("{}: {e}", pth.display()))?;
    }
    Ok(python)
}

/// `tests/sweeps/bench_sweeps.py`: runs per second serially and on a LocalCluster of two
/// worker processes, and a run's time split into integration and overhead; with
/// `update_readme` it writes them into the README's `figures:sweep-throughput`.
pub(crate) fn bench(
    root: &Path,
    python: &Path,
    fmu_dir: &Path,
    ssp_dir: &Path,
    update_readme: bool,
) -> Result<(), String> {
    println!("\nSweeps (`tests/sweeps/bench_sweeps.py`):\n");
    run_command(
        Command::new(python)
            .current_dir(root)
            .env("FMU_DIR", fmu_dir)
            .env("SSP_DIR", ssp_dir)
            .arg("tests/sweeps/bench_sweeps.py")
            .args(update_readme.then_some("--update-readme")),
        "python tests/sweeps/bench_sweeps.py",
    )
}
