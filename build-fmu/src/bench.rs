//! `cargo xtask bench`: what the FMUs cost. Prints Markdown tables and asserts nothing
//! (`--only PART,...` runs some of the parts):
//!
//! 1. `accuracy`: per model and tolerance, right-hand-side evaluations, wall time and achieved
//!    error for 10 s simulated, through the packaged FMU in fmpy, next to scipy's DOP853 and
//!    RK45 on the same equations (`tests/support/bench_solvers.py`);
//! 2. `do-step`: nanoseconds per `fmi2DoStep` at h = 1 ms for each solver, through each
//!    model's C entry points linked from its rlib into the bench binary `benches/do_step.rs`
//!    (so that Python's call overhead is not measured); what the FMU's own floating-point
//!    environment adds to a call when the host has enabled floating-point traps; and the bare
//!    right-hand-side evaluation on the states of the native host's run;
//! 3. `native`: the native dlopen host on every library and on the C fixture (a forward-Euler
//!    FMU, the floor): stepping with evaluations per step and the runtime's share beyond them,
//!    and the lifecycle calls (`bench_native.rs`);
//! 4. `host-loop`: fmpy's `FMU2Slave` loop of 100 000 x doStep(1 ms) with each plant against
//!    the C fixture, as ratios from alternating runs (`tests/support/bench_host_loop.py`);
//! 5. `sweeps`: sweep throughput of `python/fmu_sweep`, serially and on two dask workers
//!    (`sweeps.rs`).
//!
//! With `--update-readme` the tables go into the README's generated sections (wall times:
//! not compared by the test run).

use std::collections::HashMap;
use std::process::Command;

use crate::cli::BenchPart;
use crate::models;
use crate::test_runner::{cargo, python_environment, run_command};
use crate::workspace::{target_dir, workspace_root};

pub fn run(update_readme: bool, only: &[BenchPart]) -> Result<(), String> {
    let wanted = |part: BenchPart| only.is_empty() || only.contains(&part);
    let root = workspace_root();
    let fmu_dir = target_dir().join("fmu");
    let build = fmu_packager::toolchain::Build::select(false);
    crate::package(&models::shipped(), &fmu_dir, &build)?;
    let python = python_environment(&root)?;
    if wanted(BenchPart::Accuracy) {
        println!("\nAccuracy per cost, 10 s simulated (`tests/support/bench_solvers.py`):\n");
        run_command(
            Command::new(&python)
                .current_dir(root.join("tests/support"))
                .env("FMU_DIR", &fmu_dir)
                .arg("bench_solvers.py")
                .args(update_readme.then_some("--update-readme")),
            "python tests/support/bench_solvers.py",
        )?;
    }
    let bare = if wanted(BenchPart::DoStep) {
        do_step_benches()?
    } else {
        HashMap::new()
    };
    let euler = crate::bench_native::build_euler_fmu(&python)?;
    if wanted(BenchPart::Native) {
        let tables = crate::bench_native::run(&python, &fmu_dir, &euler, &bare)?;
        let label = measured_label(&python)?;
        println!(
            "\nStepping natively (`build-fmu/bench/native_host.c`, dlopen; thread CPU time, medians; \
             the runtime's share is (fmi2DoStep - evaluations x the bare evaluation of `benches/do_step.rs`) / \
             fmi2DoStep; with fmi2SetReal, fmi2DoStep is the pair minus fmi2SetReal's own time):\n"
        );
        println!("{}", tables.stepping);
        println!("The lifecycle calls natively (same host; CPU time unless marked wall):\n");
        println!("{}\n{label}", tables.lifecycle);
        if update_readme {
            write_section(
                &python,
                "bench-native-stepping",
                &format!("{}\n{label}\n", tables.stepping),
            )?;
            write_section(
                &python,
                "bench-native-lifecycle",
                &format!("{}\n{label}\n", tables.lifecycle),
            )?;
        }
    }
    if wanted(BenchPart::HostLoop) {
        println!(
            "\nfmpy's FMU2Slave loop against the C fixture (`tests/support/bench_host_loop.py`):\n"
        );
        run_command(
            Command::new(&python)
                .current_dir(root.join("tests/support"))
                .env("FMU_DIR", &fmu_dir)
                .env("EULER_DIR", &euler)
                .arg("bench_host_loop.py")
                .args(update_readme.then_some("--update-readme")),
            "python tests/support/bench_host_loop.py",
        )?;
    }
    if wanted(BenchPart::Sweeps) {
        let ssp_dir = target_dir().join("ssp");
        let systems: Vec<&'static crate::systems::System> =
            crate::systems::SYSTEMS.iter().collect();
        crate::write_systems(&systems, &fmu_dir, &ssp_dir)?;
        crate::sweeps::bench(&root, &python, &fmu_dir, &ssp_dir, update_readme)?;
    }
    Ok(())
}

/// Runs every model's `benches/do_step.rs` and prints its tables; returns the bare
/// right-hand-side evaluation of each model with states on the states of the native host's
/// two runs, with the inputs unchanged and set before every step (`BARE` lines), in ns.
fn do_step_benches() -> Result<HashMap<String, crate::bench_native::Bare>, String> {
    let mut rows = Vec::new();
    let mut environment_rows = Vec::new();
    let mut bare = HashMap::new();
    for model in models::shipped() {
        let output = cargo()
            .args([
                "bench",
                "--quiet",
                "--package",
                model.package,
                "--bench",
                "do_step",
            ])
            .output()
            .map_err(|e| format!("cargo bench: could not start: {e}"))?;
        if !output.status.success() {
            return Err(format!(
                "cargo bench --package {} failed ({}):\n{}",
                model.package,
                output.status,
                String::from_utf8_lossy(&output.stderr)
            ));
        }
        let stdout = String::from_utf8_lossy(&output.stdout);
        rows.extend(
            stdout
                .lines()
                .filter_map(|line| line.strip_prefix("DO_STEP "))
                .map(|fields| fields.split_whitespace().collect::<Vec<_>>().join(" | ")),
        );
        environment_rows.extend(stdout.lines().filter_map(environment_row));
        bare.extend(stdout.lines().filter_map(|line| {
            let fields: Vec<&str> = line.strip_prefix("BARE ")?.split_whitespace().collect();
            let [name, unchanged, closed_loop] = fields[..] else {
                return None;
            };
            let bare = crate::bench_native::Bare {
                unchanged: unchanged.parse().ok()?,
                closed_loop: closed_loop.parse().ok()?,
            };
            Some((name.to_string(), bare))
        }));
    }
    println!("\nOne fmi2DoStep at h = 1 ms, 10 s from the start values, median of 5 runs (`benches/do_step.rs`):\n");
    println!("| model | solver | tolerance | ns per fmi2DoStep | RHS evaluations per step |");
    println!("|---|---|---|---:|---:|");
    for row in rows {
        println!("| {row} |");
    }
    println!(
        "\nThe FMU's own floating-point environment (`fmu_core::fenv`): what it adds to a call when the \
         host has enabled floating-point traps, against one fmi2DoStep at h = 1 ms with the default solver \
         (`benches/do_step.rs`):\n"
    );
    println!("| model | ns per fmi2DoStep | ns per MXCSR read, replace and restore | its share of a step |");
    println!("|---|---:|---:|---:|");
    for row in environment_rows {
        println!("| {row} |");
    }
    Ok(bare)
}

/// The label of wall-time figures (machine, day, load), from `readme_figures.py`.
fn measured_label(python: &std::path::Path) -> Result<String, String> {
    let output = Command::new(python)
        .current_dir(workspace_root().join("tests/support"))
        .args([
            "-c",
            "import os, readme_figures; print(readme_figures.measured_label(), \
             'Load average at the end of the run: ' + ', '.join(f'{x:.1f}' for x in os.getloadavg()) + '.')",
        ])
        .output()
        .map_err(|e| format!("{}: {e}", python.display()))?;
    Ok(String::from_utf8_lossy(&output.stdout).trim().to_string())
}

/// Writes one generated section of the README (`readme_figures.py write`).
fn write_section(python: &std::path::Path, name: &str, body: &str) -> Result<(), String> {
    let file = target_dir().join(format!("bench/{name}.md"));
    std::fs::write(&file, body).map_err(|e| format!("{}: {e}", file.display()))?;
    run_command(
        Command::new(python)
            .current_dir(workspace_root().join("tests/support"))
            .arg("readme_figures.py")
            .arg("write")
            .arg(name)
            .arg(&file),
        "python tests/support/readme_figures.py write",
    )?;
    println!("wrote the section figures:{name} of README.md");
    Ok(())
}

/// A `FENV model step switch` line as a table row with the ratio.
fn environment_row(line: &str) -> Option<String> {
    let fields: Vec<&str> = line.strip_prefix("FENV ")?.split_whitespace().collect();
    let [model, step, switch] = fields[..] else {
        return None;
    };
    let (step, switch): (f64, f64) = (step.parse().ok()?, switch.parse().ok()?);
    Some(format!(
        "{model} | {step:.0} | {switch:.1} | {:.2} %",
        100.0 * switch / step
    ))
}
