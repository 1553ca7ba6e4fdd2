//! `cargo xtask test`: unit tests, packaging, then the host tests in `tests/` with a Python
//! virtual environment that this command creates from `tests/requirements.txt` (pinned).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use sha2::{Digest, Sha256};

use crate::workspace::{target_dir, workspace_root};

pub(crate) use fmu_packager::process::{pip_install, run_command};

pub(crate) fn cargo() -> Command {
    let mut command = Command::new(fmu_packager::process::cargo_program());
    command.current_dir(workspace_root());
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
        return crate::sweeps::install(root, python);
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
    crate::sweeps::install(root, python)
}

/// Headless Chromium for the documentation test: `$CHROMIUM`, or `chromium` on PATH, or, when
/// neither runs and this runs as root (as CI does), Debian's `chromium` installed with apt-get.
pub(crate) fn ensure_chromium() -> Result<(), String> {
    let runs = |program: &str| {
        Command::new(program)
            .arg("--version")
            .output()
            .is_ok_and(|o| o.status.success())
    };
    if let Ok(program) = std::env::var("CHROMIUM") {
        return if runs(&program) {
            Ok(())
        } else {
            Err(format!("$CHROMIUM={program} does not run"))
        };
    }
    if runs("chromium") {
        return Ok(());
    }
    let root = Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| o.stdout.starts_with(b"0\n"));
    if !root {
        return Err(
            "the documentation test needs headless Chromium: install it \
                    (`sudo apt-get install -y chromium`) or point $CHROMIUM at a Chromium binary"
                .to_string(),
        );
    }
    println!("installing chromium (apt-get) for the documentation test");
    run_command(
        Command::new("apt-get").args(["update", "-qq"]),
        "apt-get update",
    )?;
    run_command(
        Command::new("apt-get")
            .env("DEBIAN_FRONTEND", "noninteractive")
            .args(["install", "-y", "-qq", "chromium"]),
        "apt-get install chromium",
    )
}

/// What a pytest run does with the README's generated figures (`tests/support/readme_figures.py`):
/// rewrite them, compare them (a full run), or neither (a selection of tests counts less).
fn readme_figures_mode(pytest_args: &[String], update_readme: bool) -> Option<&'static str> {
    if update_readme {
        Some("update")
    } else if pytest_args.is_empty() {
        Some("check")
    } else {
        None
    }
}

/// The stages of a run and their wall times, printed when the run ends (passed or not), so that
/// a CI log says where its minutes went. A stage that runs beside others is marked so.
struct Stages(Vec<(String, Duration)>);

impl Stages {
    fn time<T>(
        &mut self,
        name: &str,
        stage: impl FnOnce() -> Result<T, String>,
    ) -> Result<T, String> {
        let started = Instant::now();
        let result = stage();
        self.0.push((name.to_string(), started.elapsed()));
        result
    }

    /// The result of a stage that ran in `handle` beside the ones in between.
    fn joined<T>(
        &mut self,
        name: &str,
        handle: std::thread::ScopedJoinHandle<'_, (Result<T, String>, Duration)>,
    ) -> Result<T, String> {
        let (result, took) = handle
            .join()
            .map_err(|_| format!("{name}: its thread panicked"))?;
        self.0.push((name.to_string(), took));
        result
    }

    fn print(&self, total: Duration) {
        println!("\ncargo xtask test, wall time per stage:");
        for (name, took) in &self.0 {
            println!("{:>8.1} s  {name}", took.as_secs_f64());
        }
        println!("{:>8.1} s  in all", total.as_secs_f64());
    }
}

fn timed<T>(stage: impl FnOnce() -> T) -> (T, Duration) {
    let started = Instant::now();
    (stage(), started.elapsed())
}

pub fn run(pytest_args: &[String], update_readme: bool) -> Result<(), String> {
    let started = Instant::now();
    let mut stages = Stages(Vec::new());
    let result = run_stages(&mut stages, pytest_args, update_readme);
    stages.print(started.elapsed());
    result
}

fn run_stages(
    stages: &mut Stages,
    pytest_args: &[String],
    update_readme: bool,
) -> Result<(), String> {
    let root = workspace_root();
    stages.time("headless Chromium", ensure_chromium)?;
    // The scope joins every thread before it returns, also when a stage fails.
    std::thread::scope(|scope| {
        // Mostly downloads (pip, debootstrap on a first run): beside the cargo builds.
        let environment = scope.spawn(|| timed(|| python_environment(&root)));
        let distro = scope.spawn(|| timed(crate::old_distro::prepare));
        stages.time("cargo test --workspace", || {
            run_command(
                cargo().args(["test", "--workspace", "--quiet"]),
                "cargo test --workspace",
            )
        })?;
        let build = fmu_packager::toolchain::Build::select(false);
        let fmu_dir = target_dir().join("fmu");
        let test_fmu_dir = target_dir().join("fmu-test");
        let ssp_dir = target_dir().join("ssp");
        stages.time("packaging (models, test models, systems)", || {
            crate::package(&crate::models::shipped(), &fmu_dir, &build)?;
            crate::package(&crate::models::test_only(), &test_fmu_dir, &build)?;
            let systems: Vec<&'static crate::systems::System> =
                crate::systems::SYSTEMS.iter().collect();
            crate::write_systems(&systems, &fmu_dir, &ssp_dir)
        })?;
        let python = stages.joined("Python environment (beside the cargo builds)", environment)?;
        stages.time("header check", || crate::header_check::run(&python))?;
        let (roots_variable, roots) = stages
            .joined("Debian roots (beside the cargo builds)", distro)?
            .environment();
        // The fuzz targets compile while pytest runs, which leaves a core idle most of the time;
        // the timed fuzzing itself runs after it.
        let nightly = crate::fuzz::nightly_available();
        let fuzz_builds = scope.spawn(move || {
            timed(|| -> Result<(), String> {
                crate::fuzz::build(crate::fuzz::Build::Stable)?;
                if nightly {
                    crate::fuzz::build(crate::fuzz::Build::AddressSanitizer)?;
                }
                Ok(())
            })
        });
        let mut pytest = Command::new(&python);
        let project = crate::workspace::project();
        if let Some(zig) = build.zig(&project)? {
            // The old-distribution test compiles its C host for glibc 2.17 with `zig cc`.
            pytest
                .env("ZIG", zig)
                .env("ZIG_GLOBAL_CACHE_DIR", project.zig_cache());
        }
        pytest
            .current_dir(&root)
            .env(roots_variable, roots)
            .env("FMU_DIR", &fmu_dir)
            .env("FMU_TEST_DIR", &test_fmu_dir)
            .env("SSP_DIR", &ssp_dir)
            .env_remove("README_FIGURES")
            // -rs: every skip prints its reason.
            .args([
                "-m",
                "pytest",
                "tests",
                "-q",
                "-rs",
                "-p",
                "no:cacheprovider",
            ])
            .args(pytest_args);
        if let Some(mode) = readme_figures_mode(pytest_args, update_readme) {
            pytest.env("README_FIGURES", mode);
        }
        stages.time("pytest tests", || run_command(&mut pytest, "pytest tests"))?;
        stages.joined("fuzz target builds (beside pytest)", fuzz_builds)?;
        stages.time("fuzzing", || {
            fuzz_and_write_figures(&python, nightly, update_readme)
        })
    })
}

/// A bounded fuzzing run of every target, and one under AddressSanitizer where the nightly
/// toolchain is installed; their figures join those pytest wrote.
fn fuzz_and_write_figures(python: &Path, nightly: bool, update_readme: bool) -> Result<(), String> {
    let root = workspace_root();
    let reports = crate::fuzz::run(
        crate::fuzz::DEFAULT_SECONDS,
        crate::fuzz::TARGETS,
        crate::fuzz::Build::Stable,
    )?;
    let figures = target_dir().join("robustness-figures.md");
    let mut text = std::fs::read_to_string(&figures).unwrap_or_default();
    let mut fuzzing_lines = crate::fuzz::figures_line(&reports);
    if nightly {
        let asan = crate::fuzz::run(
            crate::fuzz::DEFAULT_SECONDS,
            crate::fuzz::TARGETS,
            crate::fuzz::Build::AddressSanitizer,
        )?;
        fuzzing_lines.push_str(&crate::fuzz::figures_line(&asan));
    } else {
        println!(
            "SKIPPED fuzzing under AddressSanitizer: no nightly toolchain \
             (rustup toolchain install nightly); the stable fuzzing run above has no sanitizer"
        );
    }
    text.push_str(&fuzzing_lines);
    std::fs::write(&figures, text).map_err(|e| format!("{}: {e}", figures.display()))?;
    println!("robustness figures of this run: {}", figures.display());
    if update_readme {
        let fuzzing = target_dir().join("fuzzing-figures.md");
        std::fs::write(&fuzzing, &fuzzing_lines)
            .map_err(|e| format!("{}: {e}", fuzzing.display()))?;
        run_command(
            Command::new(python)
                .current_dir(&root)
                .args(["tests/support/readme_figures.py", "write", "fuzzing"])
                .arg(&fuzzing),
            "tests/support/readme_figures.py write fuzzing",
        )?;
        println!("README.md's generated figures rewritten from this run");
    }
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
