//! `cargo xtask test`: unit tests, packaging, then the host tests in `tests/` with a Python
//! virtual environment that this command creates from `tests/requirements.txt` (pinned).

use std::path::{Path, PathBuf};
use std::process::Command;

use sha2::{Digest, Sha256};

use crate::package::{target_dir, workspace_root};

pub(crate) fn run_command(command: &mut Command, what: &str) -> Result<(), String> {
    let status = command
        .status()
        .map_err(|e| format!("{what}: could not start: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("{what} failed ({status})"))
    }
}

pub(crate) fn cargo() -> Command {
    let mut command = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_string()));
    command.current_dir(workspace_root());
    command
}

/// `python -m pip install`, quietly.
pub(crate) fn pip_install(python: &Path) -> Command {
    let mut command = Command::new(python);
    command.args([
        "-m",
        "pip",
        "install",
        "--quiet",
        "--disable-pip-version-check",
    ]);
    command
}

/// The virtual environment, rebuilt whenever `tests/requirements.txt` changes.
pub(crate) fn python_environment(root: &Path) -> Result<PathBuf, String> {
    let requirements = root.join("tests/requirements.txt");
    let pinned =
        std::fs::read(&requirements).map_err(|e| format!("{}: {e}", requirements.display()))?;
    let stamp_value = format!("{:x}", Sha256::digest(&pinned));
    let venv = target_dir().join("venv");
    let stamp = venv.join("requirements.sha256");
    let python = venv.join("bin/python");
    if std::fs::read_to_string(&stamp).ok().as_deref() == Some(stamp_value.as_str())
        && python.exists()
    {
        return Ok(python);
    }
    println!("creating the Python test environment in {}", venv.display());
    let interpreter = std::env::var("PYTHON").unwrap_or_else(|_| "python3".to_string());
    run_command(
        Command::new(&interpreter)
            .arg("-m")
            .arg("venv")
            .arg("--clear")
            .arg(&venv),
        "python3 -m venv",
    )?;
    run_command(
        pip_install(&python).arg("-r").arg(&requirements),
        "pip install -r tests/requirements.txt",
    )?;
    std::fs::write(&stamp, stamp_value).map_err(|e| e.to_string())?;
    Ok(python)
}

pub fn run(pytest_args: &[String]) -> Result<(), String> {
    let root = workspace_root();
    run_command(
        cargo().args(["test", "--workspace", "--quiet"]),
        "cargo test --workspace",
    )?;
    let build = crate::toolchain::Build::select(false)?;
    let fmu_dir = target_dir().join("fmu");
    let all: Vec<&'static crate::models::Entry> = crate::models::MODELS.iter().collect();
    crate::package::package(&all, &fmu_dir, &build)?;
    let test_fmu_dir = target_dir().join("fmu-test");
    let test_models: Vec<&'static crate::models::Entry> =
        crate::models::TEST_MODELS.iter().collect();
    crate::package::package(&test_models, &test_fmu_dir, &build)?;
    let systems: Vec<&'static crate::systems::System> = crate::systems::SYSTEMS.iter().collect();
    let ssp_dir = target_dir().join("ssp");
    crate::write_systems(&systems, &fmu_dir, &ssp_dir)?;
    let python = python_environment(&root)?;
    let (roots_variable, roots) = crate::old_distro::prepare()?.environment();
    let mut pytest = Command::new(&python);
    if let Some(zig) = build.zig() {
        // The old-distribution test compiles its C host for glibc 2.17 with `zig cc`.
        pytest
            .env("ZIG", zig)
            .env("ZIG_GLOBAL_CACHE_DIR", crate::toolchain::zig_cache());
    }
    run_command(
        pytest
            .current_dir(&root)
            .env(roots_variable, roots)
            .env("FMU_DIR", &fmu_dir)
            .env("FMU_TEST_DIR", &test_fmu_dir)
            .env("SSP_DIR", &ssp_dir)
            .args(["-m", "pytest", "tests", "-q", "-p", "no:cacheprovider"])
            .args(pytest_args),
        "pytest tests",
    )?;
    // A bounded fuzzing run of every target; its figures join those pytest wrote.
    let reports = crate::fuzz::run(&[])?;
    let figures = target_dir().join("robustness-figures.md");
    let mut text = std::fs::read_to_string(&figures).unwrap_or_default();
    text.push_str(&crate::fuzz::figures_line(&reports));
    std::fs::write(&figures, text).map_err(|e| format!("{}: {e}", figures.display()))?;
    println!("robustness figures of this run: {}", figures.display());
    Ok(())
}

/// `cargo xtask plot`: the system files, then `examples/plot_closed_loops.py` in the test
/// environment (libcosim runs each loop; matplotlib draws it) into `docs/img/`.
pub fn plot(selected: &[&'static crate::systems::System]) -> Result<(), String> {
    let root = workspace_root();
    let all: Vec<&'static crate::systems::System> = if selected.is_empty() {
        crate::systems::SYSTEMS.iter().collect()
    } else {
        selected.to_vec()
    };
    let ssp_dir = target_dir().join("ssp");
    crate::package_systems(&all, &ssp_dir)?;
    let python = python_environment(&root)?;
    run_command(
        Command::new(&python)
            .current_dir(&root)
            .arg("examples/plot_closed_loops.py")
            .arg("--ssp-dir")
            .arg(&ssp_dir)
            .arg("--out")
            .arg(root.join("docs/img"))
            .args(all.iter().map(|s| s.name)),
        "examples/plot_closed_loops.py",
    )
}
